r"""Stability of a periodic state by Floquet theory in Hill's form, with the fractional term, certified.

Linearised about a periodic state ψ*(τ) of base frequency w = Ω/ν, the Galerkin ODE reads
:math:`\delta\ddot\psi + G\delta\dot\psi + C_1\delta\psi + C_3D^\alpha\delta\psi + J(\theta)\delta\psi = 0`,
J = ∂N/∂ψ(ψ*).  With the Floquet form :math:`\delta\psi = e^{\lambda\tau}\sum_k p_k e^{ik\theta}` and the
steady-state derivative :math:`D^\alpha e^{s\tau} = s^\alpha e^{s\tau}` (the principal branch), harmonic k
of the balance is

.. math:: Q(s_k)\,p_k + \sum_l \hat J_{k-l}\,p_l = 0, \qquad
          Q(s) = s^2I + sG + C_1 + C_3s^\alpha, \qquad s_k = \lambda + ikw ,

a *nonlinear* eigenvalue problem T(λ)p = 0 in the Floquet exponent λ (quadratic for α = 1).
Its roots repeat with period iw (λ + iw shifts p by one harmonic), so every exponent has one
representative in a strip S of height w.  For a state with only odd harmonics (every forced
response of this cubic model that is not symmetry-broken) J has only even harmonics and Hill's
problem splits into an even-k and an odd-k part; only the even part is solved, and its roots
repeat with period 2iw: S then has height 2w and holds each exponent once.

How the exponents are found (every step is checked, nothing is taken on trust)

1. *Truncation.* The harmonics k of the perturbation run over \|k\| ≤ K, K ≥ H and K ≥ ω_max/w + 3
   (ω_max the highest natural frequency), so that every root in S has its dominant harmonic
   well inside the window (an exponent of mode n sits where \|s_k\| ≈ ω_n).  Ĵ_m is exact for
   \|m\| ≤ 2H and zero beyond (J is quadratic in ψ*).
2. *Search.* The fractional term is linearised at s = i(y + kw) for several heights y across S,
   which makes T quadratic; the eigenvalues of each companion matrix near its height are the
   candidates, and the roots of the previous state of a continuation are candidates too.  A
   warm start skips this search when its roots account for every root: the previous state's,
   or for a state with no previous one the linear system's (det Q(s) = 0, each on its nearest
   harmonic, which the coupling Ĵ moves but little on a moderate response);
   where two of them converge onto one (a complex pair turning into a real pair, or back),
   that root's images in the lines of symmetry of the roots are tried first as the lost
   partner.
3. *Refinement.* Each candidate is refined by Newton's method on the exact T(λ) (Ruhe's
   iteration on the eigenpair); only converged roots are kept, brought into S and
   de-duplicated after refinement.  The strip S is placed with its edges in the largest gap
   between the roots, so that no root is cut in two by it.
4. *Certificate.* The number of roots of det T(λ) with Re λ > ε in S is counted independently
   by the argument principle: the winding of det T around the rectangle [ε, ρ] × S, d log det T
   integrated by adaptive Gauss–Kronrod (3, 7) quadrature (a segment halved until its two
   estimates agree), each segment's phase change then taken exactly from det T at its ends
   (the quadrature only picks the multiple of 2π).  ρ is a proven bound:
   for Re λ ≥ ρ, σ_min(Q(s_k)) > ‖Ĵ‖ for every k, so T(λ) is invertible there.  No branch cut
   of s^α crosses Re λ > 0.  When the count exceeds the roots found, a contour-integral search
   (Beyn's method on the same rectangle) looks for the missing ones and the count is redone.

The verdict :attr:`Floquet.stable` is ``True`` (no exponent with Re λ > 0) or ``False`` only when
the certificate and the refined roots agree and no root lies within ``margin`` of the imaginary
axis; otherwise it is ``None`` and :attr:`Floquet.reason` says why (at a fold an exponent is
zero: there the verdict is undetermined by construction).

What "stable" means: no perturbation grows exponentially.  A Caputo system started at τ = 0
has no exactly periodic solution: the harmonic balance computes the periodic limit that its
response approaches, and the memory of the start, like any perturbation of a stable state of
this system, may fade algebraically rather than exponentially.  The algebraic part is no
Floquet exponent and is not seen here.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import math

import numpy as np

from .. import checks
from . import compiled
from .solve import PeriodicState

__all__ = ["Floquet", "floquet", "MARGIN", "KERNELS", "COMPILED_MAX_N"]

#: where the Hill problem is evaluated (:func:`floquet`)
KERNELS = ("numba", "numpy")
#: the compiled kernels' own full LU beats LAPACK (through NumPy) up to about this many
#: unknowns n = N·K of the Hill problem (one warm-started analysis, measured side by side: 2.5
#: against 6.5 ms at n = 18, 31 against 47 ms at n = 51, 237 against 173 ms at n = 100, 6.1
#: against 2.7 s at n = 294); larger problems take the NumPy path unless T(λ) is banded
#: (:func:`_compiled_pays`), where the compiled banded LU wins (warm, side by side: 22 against
#: 48 ms at n = 51, 121 against 196 ms at n = 100, 1.0–1.5 against 2.5–2.9 s at n = 294)
COMPILED_MAX_N = 64
#: an exponent with |Re λ| below this (relative to 1 + w) leaves the verdict undetermined
MARGIN = 1e-8
#: linearisation heights across the strip
_N_CENTRES = 4
#: halvings of one contour segment at most (down to 2**-30 of an edge)
_MAX_LEVELS = 30
#: the certificate's quadrature accepts a segment whose Kronrod and Gauss estimates of
#: ∫ d log det T agree to this (its phase change is then taken exactly from det T at its ends)
_WIND_TOL = 0.2
#: segments still to halve, at most, before the certificate gives up on a level
_MAX_BAD = 2048


@dataclass(frozen=True)
class Floquet:
    """Floquet exponents of a periodic state, with a certified verdict.

    Attributes
    ----------
    exponents : ndarray of complex
        The distinct exponents found, one per class modulo iΩ/ν, represented with their
        imaginary parts in [−Ω/(2ν), Ω/(2ν)] and sorted by decreasing real part; the multipliers are
        exp(λ·2πν/Ω).  Every exponent with Re λ > 0 is among them when ``stable`` is not None
        (the certificate counts them); the stable ones listed are those the search found
        (for a second-order system 2N in all, on the principal branch of s^α).
    stable : bool or None
        True: no exponent with Re λ > 0; False: at least one; None: undetermined (``reason``).
    unstable : int or None
        The number of exponents with Re λ > 0 counted by the argument principle (None if the
        count could not be made).
    reason : str
        Empty for a certified verdict; otherwise why it is undetermined.
    """

    exponents: np.ndarray
    stable: bool | None
    unstable: int | None = None
    reason: str = ""
    _track: tuple = field(default=None, repr=False, compare=False)   # (k, raw roots in S, vectors) for warm starts

    @property
    def max_real(self) -> float:
        """The largest real part among the exponents found."""
        return float(np.max(self.exponents.real)) if self.exponents.size else -np.inf

    @property
    def certified(self) -> bool:
        """True when the verdict is certified (``stable`` is not None)."""
        return self.stable is not None


# ---------------------------------------------------------------------- the problem
@dataclass(frozen=True)
class _Hill:
    """T(λ) of one state: the harmonics k, the base frequency, the coupling and the model matrices."""

    k: np.ndarray          # harmonics of the perturbation (step 1, or 2 in the halved problem)
    w: float               # base frequency Ω/ν
    height: float          # the period of the roots in λ: w (full) or 2w (halved)
    J: np.ndarray          # the constant coupling Ĵ_{k−l}, (n, n)
    model: object
    N: int
    kernel: str = "numba"  # the compiled kernels (fracpipe.hb.compiled) or "numpy", the reference
    # k as the kernels take it (writable int64), when the caller has it already (the per-system
    # cache of ``_hill``); otherwise ``args`` makes it
    k64: np.ndarray | None = field(default=None, repr=False, compare=False)

    @property
    def n(self):
        return self.k.size * self.N

    @cached_property
    def index(self):
        return _block_index(self.k.size, self.N)

    @cached_property
    def args(self):
        """What the compiled kernels take: (k, w, Ĵ, I, G, C1, C3, α)."""
        # writable arrays: one compiled signature whatever the flags of the model's arrays
        k = np.array(self.k, np.int64) if self.k64 is None else self.k64
        return (k, float(self.w), np.ascontiguousarray(self.J, complex), *self.model._hill_args)


    def Q(self, s):
        """Q(s) and Q'(s) for s of shape (...,): shapes (..., N, N) (:meth:`Model.dynamic_stiffness`)."""
        return self.model._dynamic(np.asarray(s, complex), True)

    def T(self, lam, derivative=True):
        """T(λ) (and T'(λ)) for each λ of the array ``lam``: shapes (B, n, n)."""
        lam = np.atleast_1d(np.asarray(lam, complex))
        K, N = self.k.size, self.N
        D, dD = self.Q(lam[:, None] + 1j * self.k * self.w)          # (B, K, N, N)
        rows, cols = self.index
        B = lam.size
        T = np.repeat(self.J[None].astype(complex), B, axis=0)
        T[:, rows, cols] += D.reshape(B, -1)
        if not derivative:
            return T
        dT = np.zeros_like(T)
        dT[:, rows, cols] = dD.reshape(B, -1)
        return T, dT


def _block_index(K, N):
    """Row and column indices of the entries of K diagonal (N, N) blocks, in block order."""
    b, i, j = np.meshgrid(np.arange(K), np.arange(N), np.arange(N), indexing="ij")
    return (b * N + i).ravel(), (b * N + j).ravel()


def _compiled_pays(K, N, span):
    """Whether the compiled kernels beat the NumPy path on a Hill problem of K harmonics of N
    modes whose coupling reaches ``span`` blocks off the diagonal: up to
    :data:`COMPILED_MAX_N` unknowns, and beyond while the matrix is banded enough that the
    compiled banded LU costs at most about a third of the full one (bandwidth p ≤ n/4: about
    6np² ≤ 0.375n³ products)."""
    n = K * N
    p = min(n - 1, (span + 1) * N - 1)
    return n <= COMPILED_MAX_N or 16 * p * p <= n * n


def _hill(state, kernel="numba") -> _Hill:
    """The Hill problem of ``state``: harmonics, coupling, truncation (module text, step 1)."""
    model = state.model
    sysm = state.system
    H, N = sysm.H, sysm.N
    w = state.Omega / state.period
    w_max = math.sqrt(model._bounds[2])                  # (the stiffness norm, built once)
    K = max(H, math.ceil(w_max / w) + 3)
    # |c_k| of every harmonic (state.harmonics, not built): the even ones all but zero -> odd
    if kernel == "numba":
        top, even = compiled.harmonic_parity(np.ascontiguousarray(state.x, float), N, H)
    else:
        X = state.x.reshape(N, 2 * H + 1)
        c0 = float(np.max(np.abs(X[:, 0])))
        ck = np.hypot(X[:, 1:H + 1], X[:, H + 1:])       # k = 1 … H
        top = max(c0, float(np.max(ck))) if H else c0
        even = max(c0, float(np.max(ck[:, 1::2]))) if H >= 2 else c0
    odd = even <= 1e-12 * max(top, 1e-300)
    if odd:
        K = 2 * ((K + 1) // 2)
    # the harmonics k of (K, odd), built once per system (a continuation asks at every state,
    # and K rarely changes): k read-only, the kernels' writable int64 copy, and whether they pay
    known = sysm.__dict__.setdefault("_hill_harmonics", {})
    if (K, odd) not in known:
        k = np.arange(-K, K + 1, 2) if odd else np.arange(-K, K + 1)
        k.setflags(write=False)
        known[K, odd] = (k, np.array(k, np.int64), _compiled_pays(k.size, N, H if odd else 2 * H))
    k, k64, pays = known[K, odd]
    if not pays:
        kernel = "numpy"
    if kernel == "numba":
        Jb = compiled.hill_coupling(np.ascontiguousarray(state.x, float), k64, *sysm._coupling_args)
    else:
        Jt = sysm.tangent_matrix(state.x)                    # (n_t, N, N)
        nt = Jt.shape[0]
        Jhat = np.fft.fft(Jt, axis=0) / nt                   # Ĵ_m for m = 0 … n_t − 1 (negative m wrap)
        Jm = Jhat[np.arange(-2 * H, 2 * H + 1) % nt]          # (4H+1, N, N)
        d = k[:, None] - k[None, :]
        inside = np.abs(d) <= 2 * H
        Jb = np.where(inside[:, :, None, None], Jm[np.clip(d + 2 * H, 0, 4 * H)], 0.0)
        Jb = Jb.transpose(0, 2, 1, 3).reshape(k.size * N, k.size * N)
    return _Hill(k=k, w=float(w), height=float(2 * w if odd else w), J=Jb, model=model, N=N, kernel=kernel,
                 k64=k64)


# ---------------------------------------------------------------------- search and refinement
def _refine(P: _Hill, lams, V, newton_steps):
    """Newton's method on the eigenpairs of the exact T(λ) (Ruhe), all pairs at once: ``lams``
    (B,), eigenvectors the columns of ``V`` (n, B); returns (λ, V, converged (B,))."""
    lams = np.array(lams, complex)
    V = np.array(V, complex)
    if lams.size == 0:
        return lams, V, np.zeros(0, bool)
    if P.kernel == "numba":
        out, V1, done, ok = compiled.refine(lams, np.ascontiguousarray(V), *P.args, int(newton_steps))
        if ok:
            return out, V1, done
        # an exactly singular T: the reference path handles it (least squares)
    norms = np.linalg.norm(V, axis=0)
    empty = ~(norms > 0) | ~np.isfinite(norms)              # nothing to refine (as the kernel)
    C = V / np.where(empty, 1.0, norms)
    V = C.copy()
    done = np.zeros(lams.size, bool)
    failed = empty.copy()
    for _ in range(newton_steps):
        act = np.flatnonzero(~done & ~failed)
        if act.size == 0:
            break
        T, dT = P.T(lams[act])
        rhs = np.einsum("bij,jb->bi", dT, V[:, act])
        try:
            U = np.linalg.solve(T, rhs[..., None])[..., 0]
        except np.linalg.LinAlgError:
            U = np.stack([np.linalg.lstsq(Tb, rb, rcond=None)[0] for Tb, rb in zip(T, rhs)])
        cu = np.einsum("ib,bi->b", C[:, act].conj(), U)
        bad = (cu == 0) | ~np.isfinite(cu) | ~np.all(np.isfinite(U), axis=1)
        failed[act[bad]] = True
        ok = ~bad
        a, cu, U = act[ok], cu[ok], U[ok]
        delta = np.einsum("ib,ib->b", C[:, a].conj(), V[:, a]) / cu
        lams[a] = lams[a] - delta
        V[:, a] = (U / cu[:, None]).T
        # quadratic convergence: after a step of 1e-8 the error is ~1e-16 (relative)
        done[a[np.abs(delta) <= 1e-8 * (1.0 + np.abs(lams[a]))]] = True
        failed[~np.isfinite(lams)] = True
    return lams, V, done & ~failed


def _linearised(P: _Hill, y):
    """Eigenpairs of T with the fractional term linearised at s0_k = i(y + kw) on every block.

    With λ = iy + δ and s_k − s0_k = δ, the block is exactly Q(s0) + Q′(s0)δ + δ²I except for the
    fractional term, which this replaces by its tangent: T ≈ δ²I + δ·diag Q′(s0) + diag Q(s0) + Ĵ,
    a quadratic eigenvalue problem in δ (companion form)."""
    N, K, w = P.N, P.k.size, P.w
    s0 = 1j * (y + P.k * w)
    s0 = np.where(np.abs(s0) < 1e-3 * w, 1e-3j * w, s0)                   # off the branch point
    Q0, dQ0 = P.model._dynamic(np.asarray(s0, complex), True)              # (K, N, N)
    mu = s0 - 1j * P.k * w                                                # λ at δ = 0, per block
    # one shift for all blocks (δ measured from iy); a block moved off the branch point keeps
    # its tangent, shifted to iy: Q(s0) + Q′(s0)(iy − mu) is its value there
    Q0 = Q0 + dQ0 * (1j * y - mu)[:, None, None] + ((1j * y - mu) ** 2)[:, None, None] * np.eye(N)
    dQ0 = dQ0 + 2.0 * (1j * y - mu)[:, None, None] * np.eye(N)
    n = K * N
    A = np.zeros((2 * n, 2 * n), complex)
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -(_diag(Q0) + P.J)
    A[n:, n:] = -_diag(dQ0)
    ev, V = np.linalg.eig(A)
    return ev + 1j * y, V[:n]


def _diag(blocks):
    """Block-diagonal (n, n) matrix from blocks of shape (K, N, N)."""
    K, N, _ = blocks.shape
    out = np.zeros((K, N, K, N), complex)
    r = np.arange(K)
    out[r, :, r, :] = blocks
    return out.reshape(K * N, K * N)


def _search(P: _Hill, c0, rho):
    """Candidates from the linearisations at ``_N_CENTRES`` heights across [c0, c0 + height)."""
    h = P.height
    lams, vecs = [], []
    band = h / _N_CENTRES
    for j in range(_N_CENTRES):
        y = c0 + (j + 0.5) * band
        ev, V = _linearised(P, y)
        keep = (np.abs(ev.imag - y) <= 0.75 * band) & (ev.real > -rho) & (ev.real < rho)
        lams.append(ev[keep])
        vecs.append(V[:, keep])
    return np.concatenate(lams), np.concatenate(vecs, axis=1)


def _distinct(lams, V, tol):
    """Roots equal to ``tol`` (relative to 1 + |λ|) counted once."""
    keep = []
    for i, l in enumerate(lams):
        if all(abs(l - lams[j]) > tol * (1.0 + abs(l)) for j in keep):
            keep.append(i)
    keep = np.array(keep, int)
    return lams[keep], V[:, keep]


def _place(P: _Hill, lams):
    """The lower edge c of the strip S = [c, c + height), −3·height/4 < c ≤ height/4: the middle
    of the largest gap between the roots' heights (modulo the height), so that no root sits on an
    edge.

    The roots of a real system come in conjugate pairs (modulo the height), so the largest gap
    is usually centred on Im λ = 0 or on half the height, to rounding.  The range of c keeps
    both well inside it: at an end of the range a gap centred there would put the strip at one
    state and one period lower at the next, every root would move by a period, and each would
    be refined twice (on the paper's two-mode primary curve that happened at 255 of 307 states)."""
    h = P.height
    if lams.size == 0:
        return -0.5 * h
    y = np.sort(np.mod(lams.imag, h))
    gaps = np.diff(np.r_[y, y[0] + h])
    i = int(np.argmax(gaps))
    mid = float(y[i] + 0.5 * gaps[i])
    return mid - h * np.ceil((mid - 0.25 * h) / h)


def _into(P: _Hill, lams, V, c):
    """The roots moved into S = [c, c + height) by whole periods, their vectors shifted with
    them (λ − i·j·height moves p by j blocks; zeros enter at the edge); (λ, V, moved)."""
    h = P.height
    j = np.floor((lams.imag - c) / h).astype(int)   # periods above S
    out = lams - 1j * h * j
    W = V.copy()
    K, N = P.k.size, P.N
    for b in np.flatnonzero(j):
        blocks = V[:, b].reshape(K, N)
        new = np.zeros_like(blocks)
        s = int(j[b])
        if 0 < s < K:
            new[s:] = blocks[:-s]
        elif -K < s < 0:
            new[:s] = blocks[-s:]
        W[:, b] = new.ravel()
    return out, W, j != 0


# ---------------------------------------------------------------------- the certificate
def _rho(P: _Hill):
    r"""Re λ ≥ ρ ⇒ T(λ) invertible (module text, step 4): the right edge of the certificate.

    On Re λ ≥ ρ ≥ 1 every s = s_k = λ + ikw has Re s ≥ ρ and \|s\| ≥ ρ.  Write C1 = S₊ + E, S₊
    the positive spectral part of its symmetric part and ‖E‖₂ ≤ e (``Model._stiffness_defect``,
    0 below divergence).  s²I + S₊ is normal with singular values \|s² + ω²\| =
    \|s − iω\|·\|s + iω\| ≥ Re s·\|s\| ≥ ρ\|s\| (ω ≥ 0 real), so

    .. math:: σ_{min}(Q(s)) ≥ (ρ − ‖G‖)\,|s| − \max|c_3|\,|s|^α − e ,

    which grows with \|s\| ≥ ρ once ρ ≥ ‖G‖ + α max\|c3\| (α ≤ 1, \|s\| ≥ 1).  T = blockdiag Q(s_k) + Ĵ
    is invertible where that exceeds ‖Ĵ‖₂ ≤ ‖Ĵ‖_F: for every ρ ≥ ρ*, the root of
    ρ(ρ − ‖G‖) = max\|c3\|ρ^α + ‖Ĵ‖_F + e (approached from above by a fixed-point iteration,
    whose iterates all stay above it).  The stiffness ‖C1‖ does not enter: the bound of earlier
    versions, ρ(ρ − ‖G‖ − max\|c3\|) = ‖C1‖ + ‖Ĵ‖_F, is about 4x longer on the paper's pipe
    (41 against 9.6–10.8 along its primary curve), and a longer rectangle needs more
    quadrature nodes."""
    gyro, c3, _ = P.model._bounds
    alpha = float(P.model.params.alpha)
    e = float(np.linalg.norm(P.J)) + P.model._stiffness_defect   # Frobenius: ≥ the 2-norm
    bound = P.model._fractional_bound
    g = gyro + c3
    r = 0.5 * (g + math.sqrt(g * g + 4.0 * e))       # ≥ ρ*: c3 ρ^α ≤ c3 ρ for ρ ≥ 1
    for _ in range(6):                               # decreasing, every iterate ≥ ρ*
        if r <= 1.0:
            break
        r = 0.5 * (gyro + math.sqrt(gyro * gyro + 4.0 * (e + bound(r))))
    r = max(r, gyro + alpha * c3)
    return max(1.0, 1.05 * r + 1e-3)


def _reach(P: _Hill):
    """How far to the left the global search keeps its candidates: abs(Re λ) < this (the bound
    of earlier versions, kept so that the exponents it reports stay the same)."""
    gyro, c3, c1 = P.model._bounds
    j = float(np.linalg.norm(P.J))
    g = gyro + c3
    r = 0.5 * (g + math.sqrt(g * g + 4.0 * (c1 + j)))
    return max(1.0, 1.05 * r + 1e-3)


def _phase(P: _Hill, z):
    """exp(i arg det T(z)) for each z (log-determinant, no overflow)."""
    if P.kernel == "numba":
        return compiled.phase(np.ascontiguousarray(z, complex), *P.args)
    sign, _ = np.linalg.slogdet(P.T(z, derivative=False))
    return sign


def _corners(c, h, eps, rho):
    return np.array([eps + 1j * c, rho + 1j * c, rho + 1j * (c + h), eps + 1j * (c + h)])


# Gauss–Kronrod (3, 7) on [−1, 1]: 7 nodes, the Kronrod weights, and the Gauss weights on the 3
# nodes it shares; their difference estimates the error (the deflated integrand is smooth)
_GK_X = np.array([-0.960491268708020283423507092629080, -0.774596669241483377035853079956480,
                  -0.434243749346802558002071502844628, 0.0, 0.434243749346802558002071502844628,
                  0.774596669241483377035853079956480, 0.960491268708020283423507092629080])
_GK_WK = np.array([0.104656226026467265193823857192073, 0.268488089868333440728569280666710,
                   0.401397414775962222905051818618432, 0.450916538658474142345110087045571,
                   0.401397414775962222905051818618432, 0.268488089868333440728569280666710,
                   0.104656226026467265193823857192073])
_GK_WG = np.array([0.0, 5.0 / 9.0, 0.0, 8.0 / 9.0, 0.0, 5.0 / 9.0, 0.0])


def _dlogdet(P: _Hill, za, zb, known):
    """∫ d log f over the straight segments za → zb (arrays) by Gauss–Kronrod (3, 7), with
    f(λ) = det T(λ) / Π_j (λ − λ_j) deflated by the ``known`` roots (so that a root found near
    the contour does not make it hard to integrate): tr(T⁻¹T′) − Σ_j 1/(λ − λ_j).  Returns the
    Kronrod estimate and its difference from the Gauss one."""
    mid, half = 0.5 * (za + zb), 0.5 * (zb - za)
    z = (mid[:, None] + half[:, None] * _GK_X[None]).ravel()
    nan = np.full(za.shape, np.nan + 0j)
    if P.kernel == "numba":
        g, ok = compiled.dlogdet(z, np.ascontiguousarray(known, complex), *P.args)
        if not ok:
            return nan, nan
    else:
        T, dT = P.T(z)
        with np.errstate(all="ignore"):
            try:
                g = np.trace(np.linalg.solve(T, dT), axis1=1, axis2=2)
            except np.linalg.LinAlgError:
                return nan, nan
            g = g - np.sum(1.0 / (z[:, None] - known[None, :]), axis=1)
    g = g.reshape(za.size, _GK_X.size)
    k, gg = half * (g @ _GK_WK), half * (g @ _GK_WG)
    return k, k - gg


def _winding(P: _Hill, c, eps, rho, known=(), per_edge=1, tol=_WIND_TOL):
    """Number of roots of det T in (eps, rho) × (c, c + height) by the argument principle.

    (1/2πi)∮ d log f, f = det T / Π(λ − λ_j) deflated by the ``known`` roots and their copies
    one period up and down, is integrated by adaptive Gauss–Kronrod (3, 7) quadrature (a segment is
    accepted when its Kronrod and Gauss estimates agree to ``tol``, otherwise halved); each
    segment's phase change is then taken exactly from f at its ends (the quadrature only picks
    the multiple of 2π).  The count is that winding plus the known roots inside.  Returns
    (count, None) or (None, reason)."""
    h = P.height
    known = np.asarray(known, complex)
    known = np.r_[known, known + 1j * h, known - 1j * h]
    corners = _corners(c, h, eps, rho)
    t = np.linspace(0.0, 1.0, per_edge + 1)
    za = np.concatenate([corners[e] + (corners[(e + 1) % 4] - corners[e]) * t[:-1] for e in range(4)])
    zb = np.concatenate([corners[e] + (corners[(e + 1) % 4] - corners[e]) * t[1:] for e in range(4)])
    if P.kernel == "numba":
        status, wind, est = compiled.winding(za, zb, np.ascontiguousarray(known, complex), float(tol),
                                             _MAX_LEVELS, _MAX_BAD, _GK_X, _GK_WK, _GK_WG, *P.args)
        if status:
            return None, _WINDING_FAILS[status]
        return _count(P, known, c, eps, rho, wind, est)
    done_a, done_b, done_I = [], [], []
    bad = np.ones(za.size, bool)
    for _ in range(_MAX_LEVELS):
        I, err = _dlogdet(P, za, zb, known)
        if not (np.all(np.isfinite(I)) and np.all(np.isfinite(err))):
            return None, "det T vanishes or is not finite on the certificate's contour"
        ok = np.abs(err) <= tol
        done_a.append(za[ok]); done_b.append(zb[ok]); done_I.append(I[ok])
        bad = ~ok
        if not bad.any() or bad.sum() > _MAX_BAD:
            break
        zm = 0.5 * (za[bad] + zb[bad])
        za, zb = np.r_[za[bad], zm], np.r_[zm, zb[bad]]
    if bad.any():
        return None, "a root of det T lies on the certificate's contour (the quadrature does not converge)"
    za, zb, I = np.concatenate(done_a), np.concatenate(done_b), np.concatenate(done_I)
    pab = _phase(P, np.r_[za, zb])
    with np.errstate(all="ignore"):
        z2 = np.r_[za, zb]
        pab = pab * np.exp(-1j * np.sum(np.angle(z2[:, None] - known[None, :]), axis=1))
    pa, pb = pab[:za.size], pab[za.size:]
    if not (np.all(np.isfinite(pa)) and np.all(np.isfinite(pb))) or np.any(pa == 0) or np.any(pb == 0):
        return None, "det T vanishes or is not finite on the certificate's contour"
    d = np.angle(pb / pa)
    d = d + 2.0 * np.pi * np.round((I.imag - d) / (2.0 * np.pi))
    wind = float(np.sum(d)) / (2.0 * np.pi)
    est = float(np.sum(I.imag)) / (2.0 * np.pi)
    return _count(P, known, c, eps, rho, wind, est)


#: why the compiled winding (status 1, 2, 3) gives no count: the reasons of the NumPy path
_WINDING_FAILS = {1: "det T vanishes or is not finite on the certificate's contour",
                  2: "a root of det T lies on the certificate's contour (the quadrature does not converge)",
                  3: "det T vanishes or is not finite on the certificate's contour"}


def _count(P, known, c, eps, rho, wind, est):
    """The count from the winding ``wind`` (exact phases) and the quadrature's ``est``, plus the
    known roots inside; (count, None) or (None, reason)."""
    h = P.height
    inside = int(np.sum((known.real > eps) & (known.real < rho) & (known.imag > c) & (known.imag < c + h)))
    count = int(round(wind))
    if abs(wind - count) > 1e-6 or abs(est - count) > 0.5:
        return None, f"the winding number of det T is {est:.3f}, not an integer"
    if count + inside < 0:
        return None, f"the argument principle counts {count + inside} roots (a known root is not one)"
    return count + inside, None


def _beyn(P: _Hill, c, eps, rho, n_probe, nodes=64):
    """Roots of T inside (eps, rho) × (c, c + height) by Beyn's contour-integral method
    (Gauss–Legendre on each side of the rectangle); candidates (λ, vectors) for Newton."""
    h = P.height
    corners = np.array([eps + 1j * c, rho + 1j * c, rho + 1j * (c + h), eps + 1j * (c + h)])
    x, wt = np.polynomial.legendre.leggauss(nodes)
    z, dz = [], []
    for e in range(4):
        z0, z1 = corners[e], corners[(e + 1) % 4]
        z.append(0.5 * (z0 + z1) + 0.5 * (z1 - z0) * x)
        dz.append(0.5 * (z1 - z0) * wt)
    z, dz = np.concatenate(z), np.concatenate(dz)
    n = P.n
    L = int(min(n, max(n_probe, 1)))
    rng = np.random.default_rng(12345)
    Vh = rng.standard_normal((n, L)) + 1j * rng.standard_normal((n, L))
    X = np.linalg.solve(P.T(z, derivative=False), np.broadcast_to(Vh, (z.size, n, L)))
    A0 = np.einsum("b,bij->ij", dz, X) / (2j * np.pi)
    A1 = np.einsum("b,bij->ij", dz * z, X) / (2j * np.pi)
    U, s, Wh = np.linalg.svd(A0, full_matrices=False)
    r = int(np.sum(s > 1e-10 * max(s[0], 1e-300))) if s.size else 0
    if r == 0:
        return np.zeros(0, complex), np.zeros((n, 0), complex)
    U0, s0, W0 = U[:, :r], s[:r], Wh[:r].conj().T
    B = U0.conj().T @ A1 @ W0 / s0
    ev, Y = np.linalg.eig(B)
    return ev, U0 @ Y


# ---------------------------------------------------------------------- the result
def _reported(P: _Hill, lams):
    """The exponents for the user: one per class modulo iw, |Im λ| ≤ w/2, sorted."""
    # λ − iw·round(Im λ/w), in Python's complex arithmetic for these few roots: the same
    # operations as NumPy's, bit for bit (copysign keeps NumPy's −0.0 of a round to zero), and
    # Python's stable sort in place of np.lexsort((im, −re))
    shift = complex(0.0, P.w)
    strip = []
    for lam in lams.tolist():
        q = lam.imag / P.w
        r = math.copysign(round(q), q) if math.isfinite(q) else q
        strip.append(lam - shift * complex(r, 0.0))
    strip.sort(key=lambda z: (-z.real, z.imag))
    return np.array(strip, complex)


def _verdict(P, lams, count, why, margin):
    re = lams.real.tolist()                      # (a few roots: Python's loops beat NumPy's calls)
    marginal = [r for r in re if abs(r) <= margin]
    n_up = sum(r > margin for r in re)
    if marginal:
        return None, (f"an exponent lies within {margin:.1e} of the imaginary axis "
                      f"(Re λ = {marginal[0]:.2e}): a fold or a bifurcation")
    if count is None:
        return None, why
    if count != n_up:
        return None, (f"the argument principle counts {count} exponent(s) with Re λ > 0, "
                      f"the refined roots {n_up}")
    return count == 0, ""


def _carried(previous, P: _Hill):
    """The warm start that ``previous`` (a Floquet result or None) gives the problem ``P``:
    (roots, vectors), or None.  The roots are intrinsic to the state (modulo the strip's
    height); a vector is indexed by the harmonics k of its problem, and where the nearby state
    keeps more or fewer of them (the truncation follows Ω/ν, so it changes along a secondary
    resonance) each block goes to its own k, the new ones zero.  None when there is no track
    or the harmonics step differently (the halved problem on one side only), or the previous
    state has another number of modes."""
    if previous is None or previous._track is None:
        return None
    k0, lams, V = previous._track
    k = P.k
    if V.shape[0] != k0.size * P.N:
        return None                                      # another number of modes
    if k0 is k or (k0.shape == k.shape and bool((k0 == k).all())):
        return lams, V
    step = int(k[1] - k[0]) if k.size > 1 else 1
    if k0.size < 2 or k.size < 2 or int(k0[1] - k0[0]) != step or (int(k0[0]) - int(k[0])) % step:
        return None
    N = P.N
    W = np.zeros((k.size * N, V.shape[1]), complex)
    pos = (k - int(k0[0])) // step                       # the block of each new k in the old vector
    have = (pos >= 0) & (pos < k0.size)
    rows = (np.flatnonzero(have)[:, None] * N + np.arange(N)).ravel()
    src = (pos[have][:, None] * N + np.arange(N)).ravel()
    W[rows] = V[src]
    return lams, W


def _linear_start(P: _Hill):
    """The start for a state with no nearby result: the roots of the linear system, det Q(s) = 0
    (the exponents of the state's Hill problem without its coupling Ĵ), each as λ = s − ikw on
    the harmonic k nearest to it, with the null vector of Q(s) on that block; (roots, vectors),
    or None.  Newton's method and the certificate then decide, as for a nearby state's roots:
    where the coupling has moved the exponents too far from them, the global search runs."""
    pairs = P.model._linear_eigenpairs
    if pairs is None:
        return None
    s, v = pairs
    N, k = P.N, P.k
    lams = np.empty(s.size, complex)
    V = np.zeros((k.size * N, s.size), complex)
    for b in range(s.size):
        q = int(np.argmin(np.abs(s[b].imag - k * P.w)))
        lams[b] = s[b] - 1j * k[q] * P.w
        V[q * N:(q + 1) * N, b] = v[:, b]
    return lams, V


def _merged(P: _Hill, start, newton_steps, tol):
    """Start points for the roots that a warm start lost: where two carried roots converge onto
    one root λ* (a complex pair of exponents turning into a real pair between two states, or a
    real pair into a complex one), the other root of the new pair is near one of two images
    of λ*.  The roots are symmetric about the lines Im λ = m·height/2 (conjugate pairs, modulo
    the height), and those lines move with the state's frequency:

    * a new real pair lies on λ*'s line, its real parts about the carried pair's mean:
      (2 Re λ̄₀ − Re λ*) + i Im λ*, λ̄₀ the mean of the two carried roots;
    * a new complex pair is λ*'s mirror image in the nearest line: Re λ* + i(m·height − Im λ*).

    Where neither root of a carried pair converges (a real pair on a line, or a complex pair
    about one: the state moved through a fold, from a saddle to its stable neighbour), the
    pair turned by a right angle about its mean on the nearest line, with the same spread.

    (The reflection about the carried pair's mean, λ_i + λ_j − λ*, is the first of them only
    while the lines stay where they were: at a fixed frequency.  Between the grid values of a
    map, Ω moves them by more than the pair is wide.)  Returns (λ, vectors) of those guesses,
    each with the vector of the second carried root (none when no two carried roots meet);
    Newton's method and the certificate then decide, as for any candidate."""
    lams0, V0 = start
    lr, _, ok = _refine(P, lams0, V0, newton_steps)
    half = 0.5 * P.height

    def line(y):                                     # the line of symmetry nearest to height y
        return half * round(y / half)

    guess, cols = [], []
    for i in range(lr.size):
        for j in range(i + 1, lr.size):
            if ok[i] and ok[j] and abs(lr[i] - lr[j]) <= tol * (1.0 + abs(lr[i])):
                star = lr[i]
                mean = 0.5 * (lams0[i] + lams0[j])
                guess += [complex(2.0 * mean.real - star.real, star.imag),
                          complex(star.real, 2.0 * line(star.imag) - star.imag)]
                cols += [j, j]
            elif not (ok[i] or ok[j]):
                # neither converges: a real pair turned complex, or back, by more than Newton's
                # method follows (through a fold, from a saddle to its stable neighbour): the
                # same mean and spread, turned by a right angle about the nearest line
                a, b = lams0[i], lams0[j]
                same = 1e-6 * (1.0 + abs(a))
                if abs(a.imag - b.imag) <= same:                       # a real pair
                    m, d, y = 0.5 * (a.real + b.real), 0.5 * abs(a.real - b.real), line(a.imag)
                    guess += [complex(m, y + d), complex(m, y - d)]
                elif abs(a.real - b.real) <= same:                     # a complex pair
                    y, d = line(0.5 * (a.imag + b.imag)), 0.5 * abs(a.imag - b.imag)
                    guess += [complex(a.real + d, y), complex(a.real - d, y)]
                else:
                    continue
                cols += [i, j]
    return np.array(guess, complex), np.asarray(V0)[:, cols]


def floquet(state, previous=None, newton_steps=30, kernel="numba") -> Floquet:
    """The Floquet exponents of ``state`` (a :class:`~fracpipe.hb.solve.PeriodicState`) and a
    certified verdict (module text).

    Parameters
    ----------
    state : PeriodicState
    previous : Floquet, optional
        The result of a nearby state (the previous point of a continuation): its roots are
        refined first; the global search runs when they do not account for every root the
        certificate counts, or when they do not all converge.  Without one (or with one of
        another truncation step or number of modes) the roots of the linear system are the
        start, on the same terms.
    newton_steps : int
        Newton iterations per root.
    kernel : {"numba", "numpy"}
        Where T(λ), the Newton iterations and the certificate's integrand are evaluated: the
        compiled kernels of :mod:`fracpipe.hb.compiled` (the default) or NumPy, the reference.
        The two agree to rounding (tested to 1e-12); the global search is NumPy in both, and
        a Hill problem of more than :data:`COMPILED_MAX_N` unknowns (several modes) whose T(λ)
        is not banded takes the NumPy path either way, where LAPACK is faster.

    Returns
    -------
    Floquet
        ``stable`` True/False when certified, None (with ``reason``) otherwise.
    """
    checks.instance(state, "state", PeriodicState, "a fracpipe.hb.PeriodicState")
    if previous is not None and not isinstance(previous, Floquet):
        raise ValueError(f"previous must be a fracpipe.hb.Floquet or None, got {type(previous).__name__}")
    if not (type(newton_steps) is int and 1 <= newton_steps <= 1000):
        newton_steps = checks.integer(newton_steps, "newton_steps", 1, 1000)
    if not isinstance(kernel, str) or kernel not in KERNELS:
        raise ValueError(f"kernel must be one of {', '.join(map(repr, KERNELS))}, got {checks.show(kernel)}")
    P = _hill(state, kernel)
    rho = _rho(P)
    margin = MARGIN * (1.0 + P.w)
    eps = 0.5 * margin
    tol_same = 1e-6

    def settle(lams, V):
        lams, V, ok = _refine(P, lams, V, newton_steps)
        all_ok = bool(ok.all())
        keep = ok & (lams.real < rho)                # nothing converges beyond ρ; guard anyway
        lams, V = lams[keep], V[:, keep]
        c = _place(P, lams)
        lams, V, moved = _into(P, lams, V, c)
        if moved.any():                              # a shifted copy is refined again on the truncated T
            l2, V2, ok2 = _refine(P, lams[moved], V[:, moved], newton_steps)
            lams[moved], V[:, moved] = l2, V2
            keep = ~moved
            keep[moved] = ok2
            lams, V = lams[keep], V[:, keep]
            lams, V, _ = _into(P, lams, V, c)
        lams, V = _distinct(lams, V, tol_same)
        return lams, V, c, all_ok

    start = _carried(previous, P)
    if start is None:
        start = _linear_start(P)                   # (step 2: no nearby state)
    warm = start is not None
    lams = V = c = None
    count = why = status = None
    if warm and P.kernel == "numba":
        # the whole warm path in one compiled call (status 2, an exactly singular T: NumPy's below)
        status, l1, V1, c1, n1 = compiled.floquet_warm(
            start[0], np.ascontiguousarray(start[1]), int(newton_steps), float(rho),
            float(P.height), float(eps), float(margin), tol_same, _WIND_TOL, _MAX_LEVELS, _MAX_BAD, _GK_X, _GK_WK,
            _GK_WG, *P.args)
        if status == 0:
            stable, reason = _verdict(P, l1, n1, None, margin)
            return Floquet(exponents=_reported(P, l1), stable=stable, unstable=n1, reason=reason,
                           _track=(P.k, l1, V1))
    if warm and status != 1:                         # (status 1: the compiled call says search)
        lams, V, c, all_ok = settle(start[0], start[1])
        if all_ok and lams.size == start[0].size:
            count, why = _winding(P, c, eps, rho, lams)
            if count is None or count != int(np.sum(lams.real > margin)):
                lams = None                          # fall back to the global search
        else:
            lams = None
    if lams is None and warm:
        # two carried roots met (module text, step 2): their lost partner, before a global search
        guess, gV = _merged(P, start, newton_steps, tol_same)
        if guess.size:
            l2, V2, c2, _ = settle(np.r_[start[0], guess], np.concatenate([start[1], gV], axis=1))
            if l2.size == start[0].size:
                count, why = _winding(P, c2, eps, rho, l2)
                if count is not None and count == int(np.sum(l2.real > margin)):
                    lams, V, c = l2, V2, c2
    if lams is None:
        cand, W = _search(P, -0.5 * P.height, _reach(P))
        if warm:
            cand = np.r_[cand, start[0]]
            W = np.concatenate([W, start[1]], axis=1)
        lams, V, c, _ = settle(cand, W)
        count, why = _winding(P, c, eps, rho, lams)
        if count is not None and count > int(np.sum(lams.real > margin)):
            # the certificate counts more unstable roots than were found: Beyn on the rectangle
            bl, bV = _beyn(P, c, eps, rho, n_probe=count + 4)
            lams, V, c2, _ = settle(np.r_[lams, bl], np.concatenate([V, bV], axis=1))
            if c2 != c:
                count, why = _winding(P, c2, eps, rho, lams)
    stable, reason = _verdict(P, lams, count, why, margin)
    exps = _reported(P, lams)
    return Floquet(exponents=exps, stable=stable, unstable=count, reason=reason, _track=(P.k, lams, V))
