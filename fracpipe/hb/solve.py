r"""Periodic states by harmonic balance: Newton's method, the number of harmonics, the start.

:func:`solve` finds one periodic state of the forced N-mode Galerkin ODE at (F̄, Ω).  The
number of harmonics H is raised until the highest retained harmonics carry less than
``harmonic_tol`` (1e-8) of the response, unless it is given.  With a ``guess`` a0, the
amplitude of harmonic ``harmonic`` of coordinate ``mode`` is set to a0 at a scan of phases
(the rest from the linear response) and the converged state whose amplitude is nearest a0 is
kept: a guess near a branch lands on it.  The ν time-shifted copies of a period-ν state have
one amplitude: among states equally near a0 (to :data:`SAME_DISTANCE`) the first in the order
of the phases is kept, so that the copy (its phase, and so the start of a time integration
from it) does not depend on rounding.

A Caputo system has no exactly periodic solution: its memory of the start decays
algebraically.  The harmonic balance computes the periodic limit that the response
approaches, with the steady-state derivative of Eq. (29), (ikw)^α on harmonic k.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .. import checks
from ..model.galerkin import Model
from . import compiled
from .residual import HBSystem

__all__ = ["PeriodicState", "solve", "newton", "HARMONIC_TOL", "H_MAX", "TOL_MIN"]

#: The smallest Newton tolerance accepted: the scaled residual of a double-precision state
TOL_MIN = 1e-15

#: default relative weight of the highest retained harmonics below which H is enough
HARMONIC_TOL = 1e-8
#: largest number of harmonics the adaptive choice may reach
H_MAX = 120


class ConvergenceError(ValueError):
    """Newton's method did not reach the residual tolerance."""


def newton(system: HBSystem, x, Omega, F, tol=1e-10, maxiter=40):
    """Damped Newton iterations on R(x) = 0; returns (x, scaled residual, iterations).

    With the compiled kernel (``system.kernel == "numba"``) the iterations run in one call of
    :func:`fracpipe.hb.compiled.hb_newton`; an exactly singular Jacobian there hands over to the
    NumPy iterations below, which take least squares for that step.

    Raises
    ------
    ConvergenceError
        If the scaled residual ‖R‖∞/scale is still above ``tol`` after ``maxiter`` steps.
    """
    x = np.array(x, float, copy=True)
    if system.kernel == "numba":
        status, xc, rr, it = compiled.hb_newton(x, float(Omega), float(F), float(tol), int(maxiter), *system._args)
        if status == 0:
            return xc, float(rr), int(it)
        if status == 1:
            raise _not_converged(Omega, rr, tol, maxiter)
        if status == 2:
            raise _stalled(Omega, rr)
        # status 3, an exactly singular Jacobian: the NumPy iteration below takes least squares there
    r, J, sc = system.evaluate(x, Omega, F)
    rr = float(np.max(np.abs(r))) / sc
    for it in range(maxiter):
        if rr <= tol:
            return x, rr, it
        try:
            dx = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            dx = np.linalg.lstsq(J, -r, rcond=None)[0]
        t = 1.0
        for _ in range(12):                      # backtracking on the residual norm
            xn = x + t * dx
            rn, Jn, scn = system.evaluate(xn, Omega, F)
            rrn = float(np.max(np.abs(rn))) / scn
            if np.isfinite(rrn) and (rrn < rr or rrn <= tol):
                break
            t *= 0.5
        else:                                    # no step lowers the residual: never accept a larger one
            raise _stalled(Omega, rr)
        x, r, J, rr = xn, rn, Jn, rrn
    if rr <= tol:
        return x, rr, maxiter
    raise _not_converged(Omega, rr, tol, maxiter)


def _not_converged(Omega, rr, tol, maxiter):
    return ConvergenceError(f"Newton's method did not converge at Omega={Omega:.6g}: scaled residual {rr:.2e} > "
                            f"{tol:g} after {maxiter} iterations")


def _stalled(Omega, rr):
    return ConvergenceError(f"Newton's method stalled at Omega={Omega:.6g}: no step along the Newton direction "
                            f"lowers the scaled residual {rr:.2e}")


def _tail(system, x):
    """Weight of the two highest retained harmonics relative to the largest one (compiled,
    :func:`fracpipe.hb.compiled.harmonic_tail`, on the kernels' systems: a continuation asks at
    every step)."""
    if system.kernel == "numba":
        return float(compiled.harmonic_tail(np.ascontiguousarray(x, float), system.N, system.H))
    c = np.abs(system.complex_harmonics(x))
    top = float(np.max(c)) if c.size else 0.0
    if top == 0.0:
        return 0.0
    return float(np.max(c[-2:])) / top


@dataclass(frozen=True)
class PeriodicState:
    """A periodic state of the forced Galerkin ODE, from :func:`solve` or a continuation.

    Attributes
    ----------
    model : Model
    F, Omega : float
        Force amplitude F̄ and forcing frequency Ω.
    period : int
        ν: the state repeats after ν forcing periods; its base frequency is Ω/ν.
    x : ndarray
        The real harmonic-balance unknowns (see :mod:`fracpipe.hb.residual`).
    n_harmonics : int
        H, the highest harmonic of Ω/ν retained.
    residual : float
        Scaled residual ‖R‖∞/scale of the harmonic balance.
    """

    model: Model
    F: float
    Omega: float
    period: int
    x: np.ndarray = field(repr=False)
    n_harmonics: int
    residual: float

    @cached_property
    def system(self) -> HBSystem:
        return HBSystem(self.model, self.period, self.n_harmonics)

    @cached_property
    def harmonics(self) -> np.ndarray:
        """Complex c_k (k = 0 … H, shape (H+1, N)): ψ_j(τ) = Re Σ_k c_{kj} e^{ikΩτ/ν}.  Built
        once per state (a curve asks for it per column) and read-only."""
        c = self.system.complex_harmonics(self.x)
        c.setflags(write=False)
        return c

    def amplitude(self, mode: int = 1, k: int = 1) -> float:
        """Amplitude a of harmonic k of the base frequency of ψ_mode, as in a·cos(kΩτ/ν − φ)."""
        mode = self.model.require_mode(mode)
        k = checks.integer(k, "k", 0, self.n_harmonics)
        return float(abs(self.harmonics[k, mode - 1]))

    def phase(self, mode: int = 1, k: int = 1) -> float:
        """Phase φ of that harmonic."""
        mode = self.model.require_mode(mode)
        k = checks.integer(k, "k", 0, self.n_harmonics)
        return float(-np.angle(self.harmonics[k, mode - 1]))

    def time_series(self, n_points: int = 256):
        """(τ, ψ) over one base period 2πν/Ω: τ of shape (n,), ψ of shape (n, N)."""
        n_points = checks.integer(n_points, "n_points", 2, checks.MAX_POINTS)
        T = 2.0 * np.pi * self.period / self.Omega
        tau = np.linspace(0.0, T, n_points, endpoint=False)
        k = np.arange(self.n_harmonics + 1)
        e = np.exp(1j * np.outer(tau, k) * self.Omega / self.period)
        return tau, np.real(e @ self.harmonics)

    def initial_state(self):
        """(ψ(0), ψ̇(0)), shape (N,) each: a start for a time integration on this state."""
        k = np.arange(self.n_harmonics + 1)
        c = self.harmonics
        return np.real(c.sum(axis=0)), np.real((1j * k * self.Omega / self.period)[:, None] * c).sum(axis=0)

    @cached_property
    def floquet(self):
        """The Floquet exponents of the state (:func:`fracpipe.hb.stability.floquet`)."""
        from .stability import floquet
        return floquet(self)

    @property
    def stable(self):
        """The certified verdict of :func:`fracpipe.hb.stability.floquet`: True (no Floquet exponent
        with a positive real part: no perturbation grows exponentially), False (one at least),
        or None (undetermined, e.g. at a fold; ``floquet.reason`` says why)."""
        return self.floquet.stable


def _solve_adaptive(model, F, Omega, period, x0_complex, H, adaptive, tol, harmonic_tol, first=None):
    """Newton from a start given as complex harmonics, raising H until the tail is below
    ``harmonic_tol``; ``first`` = (system, x, residual): Newton's answer at H already computed
    (:func:`_converged_at`), the loop then goes on from it."""
    while True:
        if first is not None:
            (system, x, rr), first = first, None
        else:
            system = HBSystem(model, period, H)
            x0 = system.from_complex(x0_complex)
            x, rr, _ = newton(system, x0, Omega, F, tol)
        if not adaptive or _tail(system, x) <= harmonic_tol:
            st = PeriodicState(model, float(F), float(Omega), period, x, H, rr)
            st.__dict__["system"] = system           # its cached system: the one just solved in
            return st
        if H >= H_MAX:
            raise ConvergenceError(f"{H_MAX} harmonics do not resolve the response at Omega={Omega:.6g} to "
                                   f"{harmonic_tol:g} (tail {_tail(system, x):.2e}): is it periodic?")
        x0_complex = system.complex_harmonics(x)
        H = min(H_MAX, H + max(2, H // 2))


#: two starts whose Newton answers at the first H agree to this (relative to the larger
#: coordinate, at least 1) go on as one: they are the same state to Newton's tolerance
SAME_START = 1e-7


#: states whose distances to the guess agree to this (relative to the guess or the largest
#: amplitude) count as equally near: the first in the order of the phases is returned
SAME_DISTANCE = 1e-9


def _converged_at(model, F, Omega, period, starts, H, tol):
    """Newton's method from each start at H, the starts that reach the same answer kept once:
    [(start, (system, x, residual))] in the order of the starts, the first of each set of
    equal answers, and the last ConvergenceError (None if every start converged).  What
    follows from an answer (H raised until the tail is small) depends on the answer only, so
    the starts dropped here would give the same state again, to Newton's tolerance.

    An answer equal to a time-shifted copy of one kept (a period-ν state shifted by m forcing
    periods, its harmonic k turned by e^{2πikm/ν}: the balance is unchanged by the shift) is
    the same state: what follows from it is the copy of what follows from the kept one, with
    the same amplitudes, and ``solve`` would return the first of them in the order of the
    phases (``SAME_DISTANCE``), which is the one kept."""
    system = HBSystem(model, period, H)
    turns = [np.exp(2j * np.pi * m * np.arange(H + 1) / period)[:, None] for m in range(1, period)]
    kept, copies, last = [], [], None
    for c0 in starts:
        try:
            x, rr, _ = newton(system, system.from_complex(c0), Omega, F, tol)
        except ConvergenceError as e:
            last = e
            continue
        big = max(1.0, float(np.max(np.abs(x))))
        if any(float(np.max(np.abs(x - y))) <= SAME_START * big for y in copies):
            continue
        kept.append((c0, (system, x, rr)))
        c = system.complex_harmonics(x)
        copies += [x] + [system.from_complex(c * t) for t in turns]
    return kept, last


def solve(model: Model, F, Omega, *, period=1, guess=None, mode=1, harmonic=1, n_harmonics=None, tol=1e-10,
          harmonic_tol=HARMONIC_TOL, n_phases=12) -> PeriodicState:
    r"""A periodic state of the forced N-mode Galerkin ODE by harmonic balance.

    Parameters
    ----------
    model : Model
    F : float
        Force amplitude F̄.
    Omega : float
        Forcing frequency Ω > 0.
    period : int
        ν: look for a state that repeats after ν forcing periods (1: the primary and the
        superharmonic response; 3: the 1:3 subharmonic), base frequency Ω/ν.
    guess : float, optional
        Amplitude a0 of harmonic ``harmonic`` of coordinate ``mode`` to start from; by default
        the start is the linear response.
    mode, harmonic : int
        Where the guess is placed.
    n_harmonics : int, optional
        H; by default it is raised until the two highest harmonics carry less than
        ``harmonic_tol`` of the largest one.
    tol : float
        Newton tolerance on the scaled residual.
    n_phases : int
        Phases scanned with a guess.

    Returns
    -------
    PeriodicState

    Raises
    ------
    ValueError
        For invalid input, or when no start converges (the message names Ω and the residual).

    Examples
    --------
    The 1:3 subharmonic state nearest an amplitude a0 of the Ω/3 component
    (ω_1 = √c11, as the gyroscopic analyses use it)::

        hb.solve(model, F, 3 * omega_1 + sigma, period=3, guess=a0)
    """
    checks.instance(model, "model", Model, "a fracpipe.Model")
    model.require_subcritical()
    F = checks.real(F, "F", -checks.FLOAT_LIMIT, checks.FLOAT_LIMIT)
    Omega = checks.real(Omega, "Omega", 0.0, checks.FLOAT_LIMIT, lo_open=True)
    period = checks.integer(period, "period", 1, 9)
    mode = model.require_mode(mode)
    tol = checks.real(tol, "tol", TOL_MIN, 1e-3, hint=" (below, double precision cannot reach it)")
    harmonic_tol = checks.real(harmonic_tol, "harmonic_tol", 0.0, 1e-2, lo_open=True)
    n_phases = checks.integer(n_phases, "n_phases", 1, 360)
    adaptive = n_harmonics is None
    H = max(3 * period + 2, period + 4) if adaptive else checks.integer(n_harmonics, "n_harmonics", period, H_MAX)
    if adaptive:
        harmonic = checks.integer(harmonic, "harmonic", 1, H_MAX)
        H = max(H, harmonic)
    else:
        harmonic = checks.integer(harmonic, "harmonic", 1, H)
    lin = HBSystem(model, period, H)
    try:
        c_lin = lin.complex_harmonics(lin.linear_solution(Omega, F))
    except np.linalg.LinAlgError:
        # no damping (eta_bar=0) and a harmonic of Omega/period on a natural frequency: the linear
        # response is unbounded, so it cannot start Newton's method; a guess can (the rest zero)
        if guess is None:
            raise ValueError(f"Omega={Omega!r}: a harmonic of Omega/period={Omega / period:.8g} is a natural "
                             f"frequency of the undamped model (eta_bar={model.params.eta_bar!r}), where the linear "
                             f"response that starts Newton's method is unbounded: give guess=, an amplitude of "
                             f"the resonant harmonic to start from") from None
        c_lin = lin.complex_harmonics(np.zeros(lin.fvec.size))
    if guess is None:
        starts = [c_lin]
    else:
        a0 = checks.real(guess, "guess", 0.0, checks.FLOAT_LIMIT)
        starts = []
        for ph in np.linspace(0.0, 2.0 * np.pi, n_phases, endpoint=False):
            c = c_lin.copy()
            c[harmonic, mode - 1] = a0 * np.exp(-1j * ph)
            starts.append(c)
    found, last = [], None
    if adaptive and len(starts) > 1:                 # a scan of phases: equal answers go on once
        kept, last = _converged_at(model, F, Omega, period, starts, H, tol)
        for c0, first in kept:
            try:
                found.append(_solve_adaptive(model, F, Omega, period, c0, H, adaptive, tol, harmonic_tol,
                                             first))
            except ConvergenceError as e:
                last = e
    else:
        for c0 in starts:
            try:
                found.append(_solve_adaptive(model, F, Omega, period, c0, H, adaptive, tol, harmonic_tol))
            except ConvergenceError as e:
                last = e
    if not found:
        given = "" if guess is None else f" (guess={checks.show(guess)})"
        raise ValueError(f"no periodic state found at Omega={Omega:.6g}, F={F:.6g} from "
                         f"{len(starts)} start(s){given}: {last}")
    if guess is None:
        return found[0]
    # the nearest to a0; distances equal to SAME_DISTANCE (the ν time-shifted copies of one
    # period-ν state have one amplitude, to rounding) are decided by the order of the phases,
    # not by the rounding, so that the copy returned (its phase) does not depend on the machine
    amp = [s.amplitude(mode, harmonic) for s in found]
    dist = [abs(a - a0) for a in amp]
    near = min(dist) + SAME_DISTANCE * max(a0, max(amp))
    return next(s for s, d in zip(found, dist) if d <= near)
