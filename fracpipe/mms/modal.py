r"""The mode a multiple-scales analysis works on, and the hard-excitation response.

**Reduction.**  At order ε⁰ the paper drops the gyroscopic coupling G (its Eqs. (30)–(31)):
mode n is then the unit vector e_n at ω_n = √c_n1 (the *own mode*).  With G kept at order
one, the linear conservative system :math:`\ddot q + G\dot q + C_1 q = 0` has the gyroscopic
normal modes :math:`q = \phi e^{i\tilde\omega\tau}`, :math:`Q(i\tilde\omega)\phi = 0`,
:math:`Q(s) = s^2I + sG + C_1`; G is skew, so the left null vector is :math:`\bar\phi`.
Projected with φ^H, the order-ε solvability condition of any resonance of this mode reads

.. math:: 2i\,\omega_e A' + d\,A + n\,A^2\bar A + (\text{forcing and hard-excitation terms}) = 0,

with :math:`2i\omega_e = \phi^H(2i\tilde\omega I + G)\phi`, :math:`d = \phi^H C_3\phi\,(i\tilde\omega)^\alpha`,
:math:`n = \phi^H C(\phi)` with C the e^{iωτ} component of the cubic (:func:`cubic_harmonic`;
:math:`C_j = \sum_m K_{jm}(2\phi_j|\phi_m|^2 + \bar\phi_j\phi_m^2)` on pinned ends).
On the own mode (φ = e_n): ω̃ = ω_e = ω_n, d = c_n3(iω_n)^α, n = 3c_n2.

**Hard excitation.**  For the secondary resonances the forced response at Ω,
q ≈ P e^{iΩτ} + c.c., solves the harmonic balance of the Ω component

.. math:: Q_\Omega P + C(P) = c\,f_0,\qquad Q_\Omega = C_1 - \Omega^2 I + i\Omega G + C_3(i\Omega)^\alpha,\quad
          f_0 = \tfrac12\varepsilon\phi(\xi_0),

with C(P) the Ω component of the stretching cubic (:func:`cubic_harmonic`; on pinned ends
:math:`C_j(P) = \sum_m K_{jm}(2P_j|P_m|^2 + \bar P_jP_m^2)`) and c = F̄
(fixed force) or P_n = Λ real, c complex (fixed Λ, |c| = F̄).  :func:`hard_harmonic` solves
either by Newton's method, batched over Ω, with the analytic Jacobian.  At a fixed force the
response can be multivalued; the state taken is the one continued from rest in the force, and
where that small state has folded away, the smallest-amplitude state the force produces (the one an
increasing force jumps to).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.galerkin import Model, Stretching

__all__ = ["Reduction", "reduce", "cubic_harmonic", "hard_harmonic", "secondary_terms"]


def cubic_harmonic(S: Stretching, z):
    r"""The e^{iωτ} component of the stretching cubic for ψ = z e^{iωτ} + c.c.
    (:meth:`~fracpipe.model.galerkin.Stretching.harmonic`; on pinned ends
    :math:`2z_j\sum_m K_{jm}|z_m|^2 + \bar z_j\sum_m K_{jm}z_m^2`, :math:`3c_2|z|^2z` on one mode).

    ``z`` has shape (..., N).
    """
    return S.harmonic(z)


@dataclass(frozen=True)
class Reduction:
    """Mode ``mode`` of a model as an analysis sees it (see the module text).

    Attributes
    ----------
    mode : int
    omega_n : float
        √c_n1, the frequency the book's detunings refer to.
    omega_t : float
        ω̃, the linear frequency of the reduced mode (= ω_n on the own mode).
    phi : ndarray of complex, shape (N,)
        Mode shape in modal coordinates, φ_n = 1.
    omega_e : float
        Effective frequency in the solvability condition 2iω_e A'.
    d : complex
        φ^H C_3 φ (iω̃)^α: twice the linear damping (imaginary part) and stiffness shift (real part).
    n : float
        φ^H N_1: the cubic coefficient (3c_n2 on the own mode).
    """

    mode: int
    omega_n: float
    omega_t: float
    phi: np.ndarray
    omega_e: float
    d: complex
    n: float

    def project(self, v):
        """φ^H v for v of shape (..., N)."""
        return np.asarray(v, complex) @ np.conj(self.phi)

    @property
    def kappa_shift(self) -> float:
        """ω_e(ω̃ − ω_n): the stiffness term that refers the detuning back to ω_n = √c_n1."""
        return self.omega_e * (self.omega_t - self.omega_n)


def reduce(model: Model, mode: int, gyroscopic: bool) -> Reduction:
    """The :class:`Reduction` of ``mode``: the own mode, or (``gyroscopic``) the gyroscopic mode.

    The gyroscopic modes are ordered by frequency; on a one-mode model both are the same.

    Raises
    ------
    ValueError
        If the gyroscopic mode has no component on φ_mode.
    """
    j = mode - 1
    N = model.n_modes
    w_n = float(model.omega[j])
    S = model.stretching
    if not gyroscopic or N == 1:
        phi = np.zeros(N, complex)
        phi[j] = 1.0
        return Reduction(mode, w_n, w_n, phi, w_n, complex(model.fractional_stiffness(1j * w_n)[j, j]),
                         float(3.0 * model.c2[j]))
    G = np.asarray(model.gyro)
    A = np.zeros((2 * N, 2 * N))
    A[:N, N:] = np.eye(N)
    A[N:, :N] = -np.asarray(model.stiffness)
    A[N:, N:] = -G
    ev, vec = np.linalg.eig(A)
    up = ev.imag > 0
    freqs, vecs = ev[up].imag, vec[:N, up]
    order = np.argsort(freqs)
    if order.size <= j:
        raise ValueError(f"mode {mode} has no oscillating gyroscopic mode at u={model.params.u:g}")
    w_t = float(freqs[order][j])
    phi = vecs[:, order][:, j]
    if abs(phi[j]) < 1e-12 * np.max(np.abs(phi)):
        raise ValueError(f"the gyroscopic mode {mode} has no component on phi_{mode}")
    phi = phi / phi[j]
    m_r = np.vdot(phi, (2j * w_t * np.eye(N) + G) @ phi)          # purely imaginary
    d_r = np.vdot(phi, model.fractional_stiffness(1j * w_t) @ phi)
    return Reduction(mode, w_n, w_t, phi, float(m_r.imag) / 2.0, complex(d_r),
                     float(np.vdot(phi, S.harmonic(phi)).real))


def hard_operator(model: Model, Omega, modes=None):
    """Q_Ω = C_1 − Ω²I + iΩG + C_3(iΩ)^α for each Ω, shape (B, N, N) (restricted to ``modes``)."""
    Omega = np.atleast_1d(np.asarray(Omega, float))
    Q = model.dynamic_stiffness(1j * Omega)
    if modes is None:
        return Q
    idx = np.asarray(modes)
    return Q[:, idx][:, :, idx]


def hard_harmonic(Q, S, f0, *, F=None, Lambda=None, mode=None, tol=1e-12, maxiter=60, kernel="numba"):
    r"""Solve :math:`Q P + C(P) = c f_0` for each member of a batch (the module text).

    Parameters
    ----------
    Q : ndarray of complex, shape (B, N, N)
        The damped linear operator at each Ω (:func:`hard_operator`).
    S : Stretching
        The stretching cubic (``model.stretching``, or its restriction to the coordinates kept).
    f0 : ndarray, shape (N,)
        Force shape ½εφ(ξ0).
    F : array_like, shape (B,) or scalar
        Fixed force amplitude F̄ (c = F̄).  Exactly one of ``F`` and ``Lambda``.
    Lambda : array_like, shape (B,) or scalar
        Fixed P_mode = Λ (real; c complex).
    mode : int
        Index (0-based) of the coordinate Λ fixes.
    kernel : {"numba", "numpy"}
        Newton's iterations compiled (:func:`fracpipe.mms.compiled.hard_newton`, the default) or
        in NumPy, the reference (they agree to rounding; tested).

    Returns
    -------
    P : ndarray of complex, shape (B, N)
    c : ndarray of complex, shape (B,)
        The complex force factor (c = F̄ for a fixed force; |c| = F̄ for a fixed Λ).

    Raises
    ------
    ValueError
        If Newton's method does not reach a scaled residual ≤ ``tol`` at some member, even by
        continuation in the amplitude from the linear solution or (fixed force) by tracing the
        response from rest in Λ (the message names the member, the amplitude and the residual).
        A state is accepted whenever the residual test passes.
    """
    if kernel not in ("numba", "numpy"):
        raise ValueError(f"kernel must be 'numba' or 'numpy', got {kernel!r}")
    Q = np.asarray(Q, complex)
    B = Q.shape[0]
    f0 = np.asarray(f0, float)
    fixed_force = Lambda is None
    amp = np.broadcast_to(np.asarray(F if fixed_force else Lambda, float), (B,)).copy()
    P, c, ok, res = _start_and_newton(Q, S, f0, amp, fixed_force, mode, tol, maxiter, kernel)
    reached = np.full(B, np.nan)                   # where the continuation in the amplitude stopped
    if not ok.all():  # continuation in the amplitude from the linear solution
        idx = np.flatnonzero(~ok)
        Qb = Q[idx]
        Pb, cb = _linear(Qb, f0, 0.02 * amp[idx], fixed_force, mode)
        alive = np.ones(idx.size, bool)
        for frac in np.linspace(0.02, 1.0, 50):
            Pb, cb = _rescale(Pb, cb, frac * amp[idx], fixed_force, mode)
            Pn, cn, okb, resb = _newton(Qb, S, f0, Pb, cb, fixed_force, mode, tol, maxiter, kernel)
            res[idx] = np.where(alive, resb, res[idx])          # (a member that fails here keeps this one)
            reached[idx[alive & ~okb]] = frac * amp[idx[alive & ~okb]]
            alive &= okb          # a member whose small state folds away on the way is left to the scan
            Pb, cb = np.where(alive[:, None], Pn, Pb), np.where(alive, cn, cb)
        P[idx[alive]], c[idx[alive]] = Pb[alive], cb[alive]
        ok[idx[alive]] = True
    if fixed_force and not ok.all():
        idx = np.flatnonzero(~ok)
        Pb, okb, resb = _smallest_state(Q[idx], S, f0, amp[idx], tol, maxiter, kernel=kernel)
        P[idx[okb]] = Pb[okb]
        ok[idx] = okb
        res[idx], reached[idx] = resb, np.nan
    if not ok.all():
        i = int(np.flatnonzero(~ok)[0])
        what = "F" if fixed_force else "Lambda"
        where = ("" if not np.isfinite(reached[i]) else
                 f" where the continuation in {what} from the linear response stopped, at {what}={reached[i]:.6g}")
        raise ValueError(f"the hard-excitation harmonic balance did not converge at member {i} "
                         f"({what}={amp[i]:.6g}): scaled residual {float(res[i]):.2e} > {tol:g}{where} (the forced "
                         "response at Omega folds there, e.g. next to another mode's natural frequency, "
                         "where the secondary-resonance expansion does not apply; use method='hb')")
    return P, c


def _smallest_state(Q, S, f0, F, tol, maxiter, n_grid=97, kernel="numba"):
    """At a fixed force whose small state has folded away (continuation from rest fails), the state
    of smallest amplitude this force produces: the response is traced from rest in Λ (where it is
    unique, the force |c|(Λ) following by linear solve), the first crossing |c| = |F̄| is bracketed
    and bisected, and the state is polished at c = F̄ (the balance is phase-equivariant, so the
    fixed-Λ state is only rotated).  This is the state an increasing force at this Ω jumps to."""
    B, N, _ = Q.shape
    X = np.linalg.solve(Q, np.broadcast_to(f0.astype(complex), (B, N))[..., None])[..., 0]
    j = int(np.argmax(np.abs(X).sum(axis=0)))                 # the coordinate that carries the response
    lam_lin = np.abs(F) * np.abs(X[:, j])
    grid = np.geomspace(1e-3, 1e3, n_grid)
    Pk, ck = _linear(Q, f0, grid[0] * lam_lin, False, j)
    lo = hi = None
    found = np.zeros(B, bool)
    lo_f, hi_f = np.zeros(B), np.full(B, np.nan)
    P_lo = Pk.copy()
    for t in grid:
        Pk, ck = _rescale(Pk, ck, t * lam_lin, False, j)
        Pk, ck, okk, _ = _newton(Q, S, f0, Pk, ck, False, j, tol, maxiter, kernel)
        cross = okk & ~found & (np.abs(ck) >= np.abs(F))
        hi_f[cross] = t
        found |= cross
        keep = ~found & okk
        lo_f[keep] = t
        P_lo[keep] = Pk[keep]
        if found.all():
            break
    # bisection in Λ between the last point below and the first above
    a, b, Pm = lo_f.copy(), hi_f.copy(), P_lo.copy()
    cm = np.ones(B, complex)
    for _ in range(40):
        mid = np.where(found, 0.5 * (a + b), a)
        Pt, ct = _rescale(Pm, cm, mid * lam_lin, False, j)
        Pt, ct, okt, _ = _newton(Q, S, f0, Pt, ct, False, j, tol, maxiter, kernel)
        below = okt & (np.abs(ct) < np.abs(F))
        a = np.where(found & below, mid, a)
        b = np.where(found & ~below, mid, b)
        Pm = np.where((found & okt)[:, None], Pt, Pm)
        cm = np.where(found & okt, ct, cm)
    Pm = Pm * (np.asarray(F, float) / np.where(cm != 0, cm, 1.0))[:, None]        # rotate onto c = F
    Pf, _, ok, res = _newton(Q, S, f0, Pm, np.asarray(F, float).astype(complex), True, None, tol, maxiter,
                            kernel)
    ok &= found
    return Pf, ok, res


def _cubic(S: Stretching):
    """The stretching cubic as the compiled kernels take it: (κ, B, K, separable), K the separable
    form on pinned ends (:attr:`~fracpipe.model.galerkin.Stretching.separable`; a placeholder
    otherwise)."""
    K = S._K if S._K is not None else np.zeros((1, 1))
    return (float(S.kappa), np.ascontiguousarray(S.B, float), np.ascontiguousarray(K, float),
            S._K is not None)


def _start_and_newton(Q, S, f0, amp, fixed_force, mode, tol, maxiter, kernel):
    """Newton's iterations from the linear solution (:func:`_linear`, :func:`_newton`): compiled in
    one call (:func:`fracpipe.mms.compiled.hard_solve`) for ``kernel="numba"``, unless a Q or a
    Jacobian is exactly singular there (then the two steps, as for ``"numpy"``)."""
    if kernel == "numba":
        from . import compiled
        out = compiled.hard_solve(np.ascontiguousarray(Q, complex), np.ascontiguousarray(f0, float),
                                  np.ascontiguousarray(amp, float), *_cubic(S), bool(fixed_force),
                                  -1 if mode is None else int(mode), float(tol), int(maxiter))
        if out[4]:
            return out[:4]
    P, c = _linear(Q, f0, amp, fixed_force, mode)
    return _newton(Q, S, f0, P, c, fixed_force, mode, tol, maxiter, kernel)


def _linear(Q, f0, amp, fixed_force, mode):
    """The linear solution P = c Q⁻¹f0 with c = amp (fixed force) or P_mode = amp."""
    B, N, _ = Q.shape
    X = np.linalg.solve(Q, np.broadcast_to(f0.astype(complex), (B, N))[..., None])[..., 0]
    c = amp.astype(complex) if fixed_force else amp / X[:, mode]
    return c[:, None] * X, c


def _rescale(P, c, amp, fixed_force, mode):
    """Predictor for the next continuation step: the state scaled to the new amplitude."""
    if fixed_force:
        return P * (amp / np.where(c.real != 0, c.real, 1.0))[:, None], amp.astype(complex)
    ratio = amp / np.where(P[:, mode].real != 0, P[:, mode].real, 1.0)
    P = P * ratio[:, None]
    P[:, mode] = amp
    return P, c * ratio


def _newton(Q, S, f0, P, c, fixed_force, mode, tol, maxiter, kernel="numba"):
    """Batched Newton iterations on the members not yet converged; returns (P, c, converged, scaled
    residual).  A member whose iterate stops being finite is dropped (residual inf).

    ``kernel="numba"`` runs the iterations compiled, member after member
    (:func:`fracpipe.mms.compiled.hard_newton`); ``"numpy"`` is the reference below, batched, which
    also takes over when a Jacobian is exactly singular (least squares)."""
    B, N, _ = Q.shape
    P, c = np.array(P, complex), np.array(c, complex)
    if kernel == "numba":
        from . import compiled
        out = compiled.hard_newton(np.ascontiguousarray(Q, complex), P, c, np.ascontiguousarray(f0, float),
                                   *_cubic(S), bool(fixed_force), -1 if mode is None else int(mode),
                                   float(tol), int(maxiter))
        if out[4]:
            return out[:4]
    fmax = float(np.max(np.abs(f0)))
    scale = np.maximum(np.max(np.abs(np.einsum("bij,bj->bi", Q, P)), axis=1), np.abs(c) * fmax)
    ok = np.zeros(B, bool)
    res = np.full(B, np.inf)
    act = np.arange(B)
    for it in range(maxiter + 1):
        Qa, Pa, ca = Q[act], P[act], c[act]
        r = np.einsum("bij,bj->bi", Qa, Pa) + S.harmonic(Pa) - ca[:, None] * f0
        scale[act] = np.maximum(scale[act], np.maximum(np.abs(ca) * fmax, 1e-300))
        res[act] = np.max(np.abs(r), axis=1) / scale[act]
        conv = res[act] <= tol
        ok[act[conv]] = True
        left = ~conv
        act, Qa, Pa, ca, r = act[left], Qa[left], Pa[left], ca[left], r[left]
        if act.size == 0 or it == maxiter:
            break
        A, Bm = S.harmonic_derivatives(Pa)
        M1, M2 = Qa + A + Bm, Qa + A - Bm
        J = np.empty((act.size, 2 * N, 2 * N))
        J[:, :N, :N], J[:, :N, N:] = M1.real, -M2.imag
        J[:, N:, :N], J[:, N:, N:] = M1.imag, M2.real
        if not fixed_force:  # the columns of Re P_mode, Im P_mode become those of Re c, Im c
            J[:, :, mode] = 0.0
            J[:, :, N + mode] = 0.0
            J[:, :N, mode] = -f0
            J[:, N:, N + mode] = -f0
        rhs = -np.concatenate([r.real, r.imag], axis=1)
        with np.errstate(all="ignore"):
            try:
                step = np.linalg.solve(J, rhs[..., None])[..., 0]
            except np.linalg.LinAlgError:
                step = np.stack([np.linalg.lstsq(Ji, ri, rcond=None)[0] for Ji, ri in zip(J, rhs)])
        if not fixed_force:
            ca = ca + step[:, mode] + 1j * step[:, N + mode]
            step[:, mode] = step[:, N + mode] = 0.0
        Pa = Pa + step[:, :N] + 1j * step[:, N:]
        finite = np.all(np.isfinite(Pa), axis=1) & np.isfinite(ca)
        P[act[~finite]], res[act[~finite]] = 0.0, np.inf
        act, Pa, ca = act[finite], Pa[finite], ca[finite]
        P[act], c[act] = Pa, ca
        if act.size == 0:
            break
    return P, c, ok, res


def secondary_terms(red: Reduction, S: Stretching, P, kernel="numba"):
    r"""The hard-excitation terms of the secondary resonances of mode ``red``, for P of shape (B, N).

    With T the symmetric trilinear form of the cubic (:meth:`~fracpipe.model.galerkin.Stretching.trilinear`),
    returns (x, s, u), each of shape (B,):

    * :math:`x = \phi^H X`, :math:`X = 6T(\phi, P, \bar P)` (the stiffness and damping the hard
      response adds to d; on pinned ends
      :math:`X_j = \sum_m K_{jm}[2\phi_j|P_m|^2 + 2\phi_m(\bar P_mP_j + P_m\bar P_j)]`);
    * :math:`s = \phi^H T(P, P, P)` (the superharmonic drive, 3Ω = ω̃ + σ̃);
    * :math:`u = \phi^H\,3T(\bar\phi, \bar\phi, P)` (the subharmonic drive, Ω = 3ω̃ + σ̃).

    On one mode (φ = 1, P = Λ) these are 6c_2Λ², c_2Λ³ and 3c_2Λ (Eqs. (55), (60)).

    ``kernel="numba"`` (the default) computes them compiled, member after member
    (:func:`fracpipe.mms.compiled.secondary_terms`); ``"numpy"`` is the reference below (they
    agree to rounding; tested).
    """
    if kernel == "numba":
        from . import compiled
        P = np.asarray(P, complex)
        flat = np.ascontiguousarray(P.reshape(-1, P.shape[-1]))
        out = compiled.secondary_terms(np.ascontiguousarray(red.phi, complex), flat, *_cubic(S))
        return tuple(v.reshape(P.shape[:-1]) for v in out)
    if kernel != "numpy":
        raise ValueError(f"kernel must be 'numba' or 'numpy', got {kernel!r}")
    X, Sd, U = S.secondary(red.phi, P)
    return red.project(X), red.project(Sd), red.project(U)
