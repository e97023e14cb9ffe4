r"""Linear analysis of the Galerkin model (paper §3.2, Fig. 3).

The linearised N-mode system is

.. math:: \ddot\psi + G\dot\psi + \operatorname{diag}(c_{j1})\psi
          + \operatorname{diag}(c_{j3})D^\alpha\psi = 0 .

With :math:`\psi = v e^{s\tau}` (and :math:`D^\alpha e^{s\tau}=s^\alpha e^{s\tau}`,
the steady-state rule of Eq. (29)) the eigenvalues solve
:math:`\det Q(s)=0`, :math:`Q(s)=s^2I+sG+s^\alpha C_3+C_1`.  For α = 1 this is a
quadratic eigenvalue problem solved exactly by a companion linearisation; for
α < 1 each eigenvalue is continued from the α = 1 spectrum by Newton's method on
:math:`\det Q` (the branch cut of :math:`s^\alpha` on the negative real axis is
avoided because the continued eigenvalues stay off it).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import checks
from .galerkin import Model

__all__ = ["eigenvalues", "LinearSweep", "sweep_velocity", "Threshold", "instability_thresholds", "unstable_count"]


def _model(model):
    checks.instance(model, "model", Model, "a fracpipe.Model")
    return model


def _companion_eigs(model: Model, damping: np.ndarray) -> np.ndarray:
    n = model.n_modes
    C = model.gyro + damping
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -np.asarray(model.stiffness)
    A[n:, n:] = -C
    return np.linalg.eigvals(A)


def eigenvalues(model: Model, *, tol=1e-13, maxiter=50) -> np.ndarray:
    """Eigenvalues s of the linearised Galerkin system, sorted by imaginary part.

    Parameters
    ----------
    model : Model
        The Galerkin model; its ``params.alpha`` selects the damping law.

    Returns
    -------
    ndarray of complex, shape (2N,)
        ``s = Re s + i Im s``: Im s is the damped frequency, −Re s the damping
        (Re s > 0 means instability: divergence if Im s = 0, flutter otherwise).

    Notes
    -----
    For α < 1 each root is Newton's method from the viscous estimate of the companion
    linearisation (α = 1), so a root the estimates do not lead to is not among them: beyond
    divergence the real root near s = 0 (it grows like |det C1|^{1/α}), where two estimates
    may then reach one root, which appears twice.  :func:`instability_thresholds` counts the
    unstable roots with a certificate for the real ones.
    """
    _model(model)
    tol = checks.real(tol, "tol", 0.0, lo_open=True)
    maxiter = checks.integer(maxiter, "maxiter", 1, 10_000)
    alpha = model.params.alpha
    s0 = _companion_eigs(model, np.diag(model.c3))
    if alpha == 1.0:
        return s0[np.lexsort((s0.real, s0.imag))]
    out = np.empty_like(s0)
    for i, s in enumerate(s0):
        if abs(s.imag) < 1e-12 and s.real < 0:
            out[i] = s  # on the branch cut: keep the viscous estimate
            continue
        for _ in range(maxiter):
            Q, dQ = model.dynamic_stiffness(s, derivative=True)
            try:
                step = 1.0 / np.trace(np.linalg.solve(Q, dQ))
            except np.linalg.LinAlgError:
                break            # Q(s) exactly singular: Newton's method has landed on the root
            s = s - step
            if abs(step) <= tol * max(1.0, abs(s)):
                break
        out[i] = s
    return out[np.lexsort((out.real, out.imag))]


@dataclass(frozen=True)
class LinearSweep:
    """Eigenvalues along a sweep of the flow velocity (Fig. 3).

    Attributes
    ----------
    u : ndarray, shape (M,)
    s : ndarray of complex, shape (M, 2N)
        Eigenvalues at each u, sorted by imaginary part (upper half first after
        the conjugates: columns ``N …2N−1`` have Im s ≥ 0).
    n_unstable : ndarray of int, shape (M,), optional
        The number of roots with Re s > 0 at each u, certified in its real roots
        (:func:`unstable_count`: with α < 1 it counts the real root near s = 0 that ``s``
        misses just beyond divergence); :func:`sweep_velocity` fills it.
    """

    u: np.ndarray
    s: np.ndarray
    n_unstable: np.ndarray | None = None

    @property
    def frequencies(self) -> np.ndarray:
        """Im s of the N eigenvalues with Im s ≥ 0, shape (M, N)."""
        n = self.s.shape[1] // 2
        return self.s[:, n:].imag

    @property
    def dampings(self) -> np.ndarray:
        """Re s of the same N eigenvalues, shape (M, N)."""
        n = self.s.shape[1] // 2
        return self.s[:, n:].real

    def first_instability(self) -> float:
        """Smallest swept u at which some root has Re s > 0: by :attr:`n_unstable` when the
        sweep has it, otherwise by the eigenvalues ``s`` (NaN if none)."""
        if self.n_unstable is not None:
            unstable = np.asarray(self.n_unstable) > 0
        else:
            unstable = (self.s.real > 1e-12).any(axis=1)
        return float(self.u[np.argmax(unstable)]) if unstable.any() else float("nan")


def sweep_velocity(model: Model, u) -> LinearSweep:
    """Eigenvalues of ``model`` rebuilt at each flow velocity in ``u``."""
    _model(model)
    u = checks.real_array(u, "u", 0.0, ndim=1)
    checks.limit(u.size, 100_000, f"a velocity sweep of {u.size} points", "(a shorter u array; the limit)")
    models = [model.replace(u=float(ui)) for ui in u]
    s = np.array([eigenvalues(m) for m in models])
    return LinearSweep(u=u, s=s, n_unstable=np.array([unstable_count(m, si) for m, si in zip(models, s)], int))


@dataclass(frozen=True)
class Threshold:
    """A change in the number of unstable eigenvalues along a velocity sweep.

    Attributes
    ----------
    u : float
        Flow velocity of the change (bisected to ``tol``).
    kind : str
        ``"divergence"`` (a real eigenvalue crosses zero) or ``"flutter"``
        (a complex pair crosses the imaginary axis) or ``"restabilisation"``.
    n_unstable : int
        Number of eigenvalues with Re s > 0 just above ``u``.
    """

    u: float
    kind: str
    n_unstable: int


def unstable_count(model: Model, s=None) -> int:
    """The number of roots of det Q(s) with Re s > 0, certified in its real ones
    (:func:`instability_thresholds`): the distinct values of ``s`` (default
    :func:`eigenvalues`) with Re s > 0 that are roots (Q(s) singular to 1e-8 of its norm: a
    Newton iteration that did not converge, near the branch point s = 0 just before divergence,
    leaves a value that is not one), and one more where the parity of their real ones
    disagrees with the sign of det C1."""
    _model(model)
    s = eigenvalues(model) if s is None else np.asarray(s, complex)
    # each root once (two Newton runs may reach one root), then the parity of the real ones
    distinct = []
    for r in s.tolist():
        if r.real > 0 and all(abs(r - q) > 1e-9 * (1.0 + abs(r)) for q in distinct):
            sv = np.linalg.svd(model.dynamic_stiffness(r), compute_uv=False)
            if sv[-1] <= 1e-8 * sv[0]:
                distinct.append(r)
    d = np.array(distinct, complex)                   # (all with Re s > 0)
    n = d.size
    real_up = int(np.sum(np.abs(d.imag) <= 1e-9 * (1.0 + np.abs(d))))
    if (real_up % 2 == 1) != _diverged(model):
        n += 1                                       # the real root near s = 0 (instability_thresholds)
    return n


def _diverged(model: Model) -> bool:
    """det C1 < 0: an odd number of positive real roots (:func:`instability_thresholds`)."""
    sign, _ = np.linalg.slogdet(np.asarray(model.stiffness, float))
    return bool(sign < 0)


def instability_thresholds(model: Model, u_max: float, n_grid: int = 400, tol: float = 1e-10) -> list:
    """Flow velocities at which the linear stability of ``model`` changes, 0 < u < u_max.

    The number of eigenvalues with positive real part is scanned on a grid and
    each change is bisected; a change of the sign of det C1 (a real root through s = 0)
    classifies it as a divergence, otherwise the crossing eigenvalue classifies it.

    The count is certified in its real roots: det Q(s) is real for real s, equal to det C1
    at s = 0 (the fractional term vanishes there for 0 < α ≤ 1) and positive for large s,
    so det C1 < 0 if and only if the number of positive real roots is odd.  Where the roots
    that :func:`eigenvalues` finds disagree with that parity, one positive real root is
    missing from them and is counted: with α < 1, the root that divergence brings out of
    s = 0 grows like |det C1|^{1/α}, too close to 0 for Newton's method from the viscous
    estimates (α = 0.3 on the paper's pipe: counted from u = 3.2985 before 2026-12-21,
    and as a flutter, where u_cr1 = 3.2969).
    """
    _model(model)
    u_max = checks.real(u_max, "u_max", 0.0, checks.FLOAT_LIMIT, lo_open=True)
    n_grid = checks.integer(n_grid, "n_grid", 2, 100_000)
    tol = checks.real(tol, "tol", 0.0, lo_open=True)

    def n_unstable(u):
        m = model.replace(u=float(u))
        s = eigenvalues(m)
        return unstable_count(m, s), s

    grid = np.linspace(0.0, u_max, n_grid)
    # every divergence on a cell of its own: the grid takes the critical velocities (K(u)
    # singular) from both sides, so that a change close after one (a restabilisation, a flutter)
    # is not merged with it inside one cell
    cv = [float(c) for c in model.critical_velocities if 0.0 < c < u_max]
    if cv:
        near = [c * (1.0 + f) for c in cv for f in (-1e-9, 1e-9)]
        grid = np.unique(np.concatenate([grid, np.clip(near, 0.0, u_max)]))
    n_grid = grid.size
    counts = [n_unstable(u)[0] for u in grid]
    out = []
    for i in range(1, n_grid):
        if counts[i] == counts[i - 1]:
            continue
        lo, hi = grid[i - 1], grid[i]
        c_lo = counts[i - 1]
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            if not lo < mid < hi:
                break            # lo and hi adjacent floats: a tol below their spacing is met
            if n_unstable(mid)[0] == c_lo:
                lo = mid
            else:
                hi = mid
        c_hi, s = n_unstable(hi)
        crossing = s[np.argmin(np.abs(s.real))]
        if c_hi < c_lo:
            kind = "restabilisation"
        elif _diverged(model.replace(u=float(lo))) != _diverged(model.replace(u=float(hi))):
            kind = "divergence"
        else:
            kind = "divergence" if abs(crossing.imag) < 1e-6 else "flutter"
        out.append(Threshold(u=float(0.5 * (lo + hi)), kind=kind, n_unstable=c_hi))
    return out
