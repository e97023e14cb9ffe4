"""The time integrator: :func:`integrate` and its method table (see :mod:`fracpipe.simulate`)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import checks
from ..model.galerkin import Model
from . import cq, gl

__all__ = ["integrate", "check_run", "IntegrationResult", "IntegrationError", "METHODS", "Method", "omega_max",
           "MAX_OMEGA_H"]


class IntegrationError(ValueError):
    """The state stopped being finite during a time integration (the step or the load is too large)."""


@dataclass(frozen=True)
class IntegrationResult:
    """Result of :func:`integrate`.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Times τ_k = k h.
    y : ndarray, shape (n_t, B, N)
        Modal coordinates ψ_j(τ_k) of each batch member.
    v : ndarray, shape (B, N)
        Velocity at the final time (to continue from).
    success : bool
        False if some implicit step did not converge to the Newton tolerance.
    message : str
        What happened, in words.
    method : str
    """

    t: np.ndarray
    y: np.ndarray
    v: np.ndarray
    success: bool
    message: str
    method: str


@dataclass(frozen=True)
class Method:
    """One row of the method table: the stepper and what :func:`integrate` needs to know of it.

    Attributes
    ----------
    run : callable
        ``run(model, n, h, F, Omega, y0, v0, **options) -> (Y, V, bad, newton)``: the states,
        the final velocity, the first non-finite step (−1 if none) and the first implicit step
        that missed its tolerance (−1 if none, or if the stepper is explicit).
    max_steps : int
        The default step limit.
    options : tuple of str
        The extra options it accepts.
    arrays_per_state : int
        Stored arrays of one state per step (for the memory estimate: 8·(n+1)·(k·B·N + 30) bytes).
    """

    run: object
    max_steps: int
    options: tuple
    arrays_per_state: int

    def memory(self, n, batch, n_modes) -> float:
        """Bytes of arrays a run of ``n`` steps of ``batch`` × ``n_modes`` states needs."""
        return 8.0 * (n + 1) * (self.arrays_per_state * int(batch) * int(n_modes) + 30)


def _run_cq(model, n, h, F, Omega, y0, v0, **options):
    if "tol" in options:
        options["tol"] = checks.real(options["tol"], "tol", 0.0, 1e-2, lo_open=True)
    if "exponents" in options and options["exponents"] is not None:
        options["exponents"] = checks.real_array(options["exponents"], "exponents", 0.0, lo_open=True, ndim=1)
    b0 = options.get("b0", 64)
    if isinstance(b0, bool) or not isinstance(b0, (int, np.integer)) or b0 < 64 or b0 & (b0 - 1):
        raise ValueError(f"b0={checks.show(b0)} must be a power of two >= 64")
    checks.choice(options.get("memory", "soe"), "memory", cq.MEMORIES)
    if options.get("history") is not None:
        options["history"] = _history(options["history"], model.n_modes)
    Y, V, status = cq.step_cq(model, n, h, F, Omega, y0, v0, **options)
    return Y, V, int(status[1]), int(status[0])


def _history(history, N):
    """``history`` checked: (w, c), a base frequency w > 0 and complex harmonics c of shape (K + 1, N)."""
    if not isinstance(history, (tuple, list)) or len(history) != 2:
        raise ValueError(f"history must be (frequency, harmonics): the past psi(t) = Re sum_k c_k exp(i k w t), "
                         f"got {checks.show(history)}")
    w = checks.real(history[0], "history frequency", 0.0, checks.FLOAT_LIMIT, lo_open=True)
    c = checks.complex_array(history[1], "history harmonics")
    if c.ndim != 2 or c.shape[1] != N or c.shape[0] < 1:
        raise ValueError(f"history harmonics must have shape (K + 1, {N}) (harmonics 0 ... K of each mode), "
                         f"got {c.shape}")
    return w, c


def _run_gl(model, n, h, F, Omega, y0, v0):
    Y, V, bad = gl.step_gl(model, n, h, F, Omega, y0, v0)
    return Y, V, int(bad), -1


#: method name -> its :class:`Method` (resolved once per call of :func:`integrate`)
METHODS = {
    "cq": Method(_run_cq, 50_000_000, ("b0", "tol", "exponents", "memory", "history"), 1),
    "gl": Method(_run_gl, 200_000, (), 2),
}

#: the stepper needs ω_max h ≤ this for accuracy (and "gl" below 2 for stability)
MAX_OMEGA_H = 1.0


def _batch(value, name, lo=None, hi=None):
    arr = checks.real_array(value, name, lo, hi)
    if arr.ndim > 1:
        raise ValueError(f"{name} must be a number or a 1-D array (one value per batch member), got shape {arr.shape}")
    return np.atleast_1d(arr)


def _state(value, name, B, N):
    if value is None:
        return np.zeros((B, N))
    arr = checks.real_array(value, name)
    if arr.shape not in ((N,), (B, N)):
        raise ValueError(f"{name} must have shape ({N},) or ({B}, {N}) for this model and batch, got {arr.shape}")
    return np.broadcast_to(arr, (B, N)).copy()


def omega_max(model: Model) -> float:
    """The largest linear frequency of the model (modulus of its undamped eigenvalues)."""
    checks.instance(model, "model", Model, "a fracpipe.Model")
    N = model.n_modes
    A = np.zeros((2 * N, 2 * N))
    A[:N, N:] = np.eye(N)
    A[N:, :N] = -np.asarray(model.stiffness)
    A[N:, N:] = -np.asarray(model.gyro)
    return float(np.max(np.abs(np.linalg.eigvals(A))))


def check_run(model: Model, t_end, dt, *, method="cq", max_steps=None, max_memory=checks.MAX_MEMORY,
              batch=1) -> int:
    """Validate a run of :func:`integrate` without doing it; return the number of steps.

    The checks :func:`integrate` makes before stepping: the model, ``method``, t_end > 0,
    0 < dt ≤ t_end, ω_max·dt ≤ 1 (the stepper's accurate range, with the largest step allowed),
    and the step and memory limits (with the estimate and the keyword that raises them), for a
    batch of ``batch`` runs.  The command line calls it before writing anything.

    Raises
    ------
    ValueError
        As :func:`integrate` would, before any computation.
    """
    checks.instance(model, "model", Model, "a fracpipe.Model")
    checks.choice(method, "method", tuple(METHODS))
    default_max = METHODS[method].max_steps
    t_end = checks.real(t_end, "t_end", 0.0, lo_open=True)
    h = checks.real(dt, "dt", 0.0, lo_open=True)
    if h > t_end:
        raise ValueError(f"dt={checks.show(h)} is larger than t_end={checks.show(t_end)}")
    w_max = omega_max(model)
    if w_max * h > MAX_OMEGA_H:
        raise ValueError(f"dt={checks.show(h)} is outside the accurate range of the stepper: omega_max*dt = "
                         f"{w_max * h:.3g} > {MAX_OMEGA_H:g} (omega_max = {w_max:.4g}, the fastest mode); "
                         f"use dt <= {MAX_OMEGA_H / w_max:.4g}")
    max_memory = checks.real(max_memory, "max_memory", 0.0, lo_open=True, hint=" (bytes)")
    batch = checks.integer(batch, "batch", 1, checks.MAX_POINTS)
    n = int(round(t_end / h))
    limit = default_max if max_steps is None else checks.integer(max_steps, "max_steps", 1)
    checks.limit(n, limit, f"t_end/dt with method={method!r}" + (" (O(N^2) in the steps)" if method == "gl" else ""),
                 "max_steps", unit=" steps")
    checks.limit(METHODS[method].memory(n, batch, model.n_modes), max_memory,
                 f"{n} steps of {int(batch)}x{model.n_modes} states", "max_memory", unit="B")
    return n


def integrate(model: Model, t_end, dt, *, method="cq", F=0.0, Omega=0.0, y0=None, v0=None,
              max_steps=None, max_memory=checks.MAX_MEMORY, **options) -> IntegrationResult:
    """Integrate the N-mode Galerkin system from τ = 0 to ``t_end`` with steps ``dt``.

    Parameters
    ----------
    model : Model
        Galerkin model (coefficients as in Eqs. (15)–(22)).
    t_end : float
        Final time, > 0.
    dt : float
        Step size h, with ω_max h ≤ 1 (ω_max the model's largest linear frequency; about
        six steps per period of its fastest mode).
    method : {"cq", "gl"}
        See the module table.
    F, Omega : float or 1-D array
        Force amplitude(s) F̄ and forcing frequency (frequencies) Ω ≥ 0; they broadcast into
        a batch integrated at once.
    y0, v0 : array_like, shape (N,) or (B, N), optional
        Initial displacement and velocity (default: rest).
    max_steps : int, optional
        Refuse more steps than this (default 5·10⁷ for ``"cq"``, 2·10⁵ for the O(N²) ``"gl"``).
    max_memory : int
        Refuse runs that would need more bytes of arrays than this (default 4 GiB).
    **options
        ``"cq"`` only: ``b0`` (direct-memory length, a power of two ≥ 64), ``tol`` (Newton
        tolerance), ``exponents`` (starting-weight exponents), ``memory`` ("soe" or "fft"),
        ``history`` (w, c): the motion before τ = 0 was ψ(τ) = Re Σ_k c_k e^{ikwτ}, c of shape
        (K + 1, N) (a periodic state's harmonics, e.g. ``(state.Omega / state.period,
        state.harmonics)`` of a harmonic-balance state, with y0, v0 its values at τ = 0): the
        Liouville–Weyl start, in which that state is exactly periodic
        (:func:`fracpipe.simulate.cq.periodic_history`); by default the past is at rest at ψ(0)
        (the Caputo derivative from τ = 0).

    Returns
    -------
    IntegrationResult

    Raises
    ------
    ValueError
        For invalid input, a step outside the stepper's accurate range (with the largest
        step allowed), or a run above the limits (with the estimate and the keyword).
    IntegrationError
        If the state stops being finite (naming the step and the time).
    """
    n = check_run(model, t_end, dt, method=method, max_steps=max_steps, max_memory=max_memory,
                  batch=max(np.size(F), np.size(Omega), 1))
    entry = METHODS[method]
    h = float(dt)
    allowed = entry.options
    for k in options:
        if k not in allowed:
            raise ValueError(f"{k!r} is not an option of method={method!r}"
                             + (f": choose among {', '.join(allowed)}" if allowed else " (it takes none)"))
    F = _batch(F, "F", -checks.FLOAT_LIMIT, checks.FLOAT_LIMIT)
    Omega = _batch(Omega, "Omega", 0.0, checks.FLOAT_LIMIT)
    if np.any(Omega < 0):
        raise ValueError(f"Omega={checks.show(float(Omega[np.argmax(Omega < 0)]))} is outside the valid range [0, inf)")
    try:
        F, Omega = np.broadcast_arrays(F, Omega)
    except ValueError:
        raise ValueError(f"F (shape {F.shape}) and Omega (shape {Omega.shape}) do not broadcast into one batch") from None
    F, Omega = F.copy(), Omega.copy()
    B, N = F.size, model.n_modes
    y0 = _state(y0, "y0", B, N)
    v0 = _state(v0, "v0", B, N)
    checks.limit(entry.memory(n, B, N), max_memory, f"{n} steps of {B}x{N} states", "max_memory", unit="B")
    Y, V, bad, newton = entry.run(model, n, h, F, Omega, y0, v0, **options)
    if bad >= 0:
        raise IntegrationError(f"the state is not finite at step {bad} (t = {bad * h:.6g}) of {n}: the response "
                               f"diverged; reduce dt (now {checks.show(h)}) or F (now up to "
                               f"{checks.show(float(np.max(np.abs(F))))})")
    t = h * np.arange(n + 1)
    A = np.max(np.abs(Y), axis=(0, 1))                      # largest |ψ_m| reached
    S = model.stretching                                     # C1 + 3κ(AᵀBA)B: c_j1 + 3Σ_m K_jm A_m² if pinned
    tangent = np.asarray(model.stiffness) + 3.0 * S.kappa * float(A @ S.B @ A) * S.B
    w_tan = float(np.sqrt(np.max(np.linalg.eigvalsh(tangent))))
    if w_tan * h > MAX_OMEGA_H:
        msg = (f"the response stiffened beyond the step: at the largest amplitude reached the tangent frequency "
               f"is {w_tan:.4g}, so omega*dt = {w_tan * h:.3g} > {MAX_OMEGA_H:g}; the result is inaccurate "
               f"(use dt <= {MAX_OMEGA_H / w_tan:.4g})")
        return IntegrationResult(t=t, y=Y, v=V, success=False, message=msg, method=method)
    if newton >= 0:
        msg = (f"the implicit step {newton} (t = {newton * h:.6g}) did not converge to tol; the run went on "
               f"(reduce dt)")
        return IntegrationResult(t=t, y=Y, v=V, success=False, message=msg, method=method)
    return IntegrationResult(t=t, y=Y, v=V, success=True,
                             message=f"{n} steps of dt = {h:.6g} to t = {n * h:.6g} ({method})", method=method)
