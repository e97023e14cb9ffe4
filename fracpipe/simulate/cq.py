r"""The fast integrator: convolution quadrature for the Caputo derivative (Lubich), with
starting weights and a fast evaluation of the memory, and trapezoidal stepping of the
N-mode Galerkin system (:func:`step_cq`; use it through :func:`fracpipe.simulate.integrate`).

The Caputo derivative of u = y − y(0) at t_n = nh is approximated by

.. math:: D^\alpha u(t_n) \approx h^{-\alpha}\Big[\sum_{k=0}^{n}\omega_{n-k}u_k
          + \sum_{j=1}^{s} \tilde w_{n,j}\,u_j\Big],

with the BDF2 weights :math:`\sum_k\omega_k\zeta^k = \big(\tfrac32 - 2\zeta + \tfrac12\zeta^2\big)^\alpha`
(second order for smooth u, :cite:p:`lubich1986`) and starting weights
:math:`\tilde w_{n,j}` that make the rule exact for :math:`u = t^{\gamma_i}`, i = 1 … s, the
non-smooth terms of the solution near t = 0 (for D^α y = −λy these are
γ ∈ {kα + j} < 2).  Without them the order drops to about 1 + α.

The history :math:`\sum_{k<n}\omega_{n-k}u_k` is split by lag.  Lags below ``b0``
are summed directly at every step.  The far lags d ≥ b0 use the exact integral
representation of the BDF2 weights (deform the Cauchy integral of δ(ζ)^α onto its branch
cut [1, 3]; the cut [3, ∞) contributes O(3^{-d}), below round-off for d ≥ 64),

.. math:: \omega_d = -\frac{\sin\pi\alpha}{2^\alpha\pi}\int_0^{\ln 3}
          \big[(e^{s}-1)(3-e^{s})\big]^\alpha e^{-sd}\,ds,

discretised by the trapezoidal rule in ln s: ω_d ≈ Σ_k c_k e^{−s_k d} for b0 ≤ d ≤ N
(:class:`SumOfExponentials`, 130–170 terms for a relative error ~1e-13).  Each
exponential carries its own running sum, updated once per step, so the memory costs
O(N K) time and O(K) storage, i.e. linear in N (:cite:p:`lubich2002fast` use the same
idea with Talbot contours).  The FFT-blocked evaluation of the same far sum
(:class:`FarMemory`, O(N log² N)) is kept as an independent check (``memory="fft"``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import fft, special

from .. import checks

__all__ = ["bdf2_weights", "starting_exponents", "starting_weights", "SumOfExponentials", "FarMemory", "relaxation",
           "step_cq", "periodic_history", "MEMORIES"]


def bdf2_weights(alpha: float, n: int) -> np.ndarray:
    """First ``n`` BDF2 convolution-quadrature weights of D^α (without the h^{-α} factor)."""
    alpha = checks.real(alpha, "alpha", 0.0, 1.0, lo_open=True)
    n = checks.integer(n, "n", 1, 10**9)
    k = np.arange(1, n)
    b = np.empty(n)
    b[0] = 1.0
    b[1:] = np.cumprod((k - 1 - alpha) / k)  # (1 - z)^alpha
    m = min(n, 80)  # (1 - z/3)^alpha: coefficients fall like 3^-k
    c = b[:m] / 3.0 ** np.arange(m)
    return (1.5**alpha) * np.convolve(b, c)[:n]


def starting_exponents(alpha: float, order: float = 2.0, kind: str = "relaxation", max_terms: int = 12):
    """Exponents γ < ``order`` of the non-smooth terms u ~ t^γ near t = 0.

    ``kind="relaxation"`` (D^α y = −λy): γ ∈ {kα}; ``kind="oscillator"``
    (y'' + c D^α y + … = f): γ ∈ {1} ∪ {j + k(2 − α)}, k ≥ 1.
    """
    alpha = checks.real(alpha, "alpha", 0.0, 1.0, lo_open=True)
    order = checks.real(order, "order", 0.0, 4.0, lo_open=True)
    max_terms = checks.integer(max_terms, "max_terms", 0, 40)
    checks.choice(kind, "kind", ("relaxation", "oscillator"))
    g = set()
    if kind == "relaxation":
        # y = sum_k c_k t^{k alpha} for D^alpha y = -lambda y (constant forcing)
        for k in range(1, 40):
            v = k * alpha
            if v < order - 1e-9:
                g.add(round(v, 12))
    elif kind == "oscillator":
        g.add(1.0)
        for k in range(1, 10):
            for j in range(0, 3):
                v = j + k * (2 - alpha)
                if 0 < v < order - 1e-9:
                    g.add(round(v, 12))
    else:
        raise ValueError(f"kind={kind!r} is not valid: 'relaxation' or 'oscillator'")
    g = sorted(g)
    if alpha == 1.0:
        g = [x for x in g if abs(x - round(x)) > 1e-9]  # BDF2 needs no correction for polynomials
    return np.array(g[:max_terms])


def starting_weights(alpha: float, n: int, exponents, weights=None) -> np.ndarray:
    """Starting weights w̃_{m,j}, m = 0 … n−1, j = 1 … s (array (n, s), no h^{-α} factor).

    They solve Σ_j w̃_{m,j} j^{γ_i} = Γ(γ_i+1)/Γ(γ_i+1−α) m^{γ_i−α} − Σ_k ω_{m−k} k^{γ_i}.
    """
    alpha = checks.real(alpha, "alpha", 0.0, 1.0, lo_open=True)
    n = checks.integer(n, "n", 1, 10**9)
    g = np.atleast_1d(checks.real_array(exponents, "exponents", 0.0, lo_open=True, nonempty=False))
    s = g.size
    if s == 0:
        return np.zeros((n, 0))
    w = bdf2_weights(alpha, n) if weights is None else weights[:n]
    k = np.arange(n, dtype=float)
    rhs = np.empty((n, s))
    nfft = fft.next_fast_len(2 * n - 1, real=True)
    workers = 2 if n >= 2**16 else 1
    W = fft.rfft(w, nfft, workers=workers)  # transformed once for all exponents
    kg = k[None, :] ** g[:, None]
    conv = fft.irfft(W * fft.rfft(kg, nfft, axis=1, workers=workers), nfft, axis=1, workers=workers)[:, :n]
    for i, gi in enumerate(g):
        exact = special.gamma(gi + 1) / special.gamma(gi + 1 - alpha) * k ** (gi - alpha)
        rhs[:, i] = exact - conv[i]
    rhs[0] = 0.0
    V = np.arange(1, s + 1, dtype=float)[None, :] ** g[:, None]  # V[i, j] = j^{gamma_i}
    return np.linalg.solve(V, rhs.T).T


@dataclass(frozen=True)
class SumOfExponentials:
    r"""ω_d ≈ Σ_k c_k e^{−s_k d} for b0 ≤ d ≤ n_max (the far BDF2 weights, see the module text).

    Build it with :meth:`build`.  ``decay`` = e^{−s_k} advances a running sum by one
    step, ``entry`` = e^{−s_k b0} weights the value that enters the far band.
    """

    s: np.ndarray
    c: np.ndarray
    b0: int

    @property
    def decay(self):
        return np.exp(-self.s)

    @property
    def entry(self):
        return np.exp(-self.s * self.b0)

    def weights(self, d):
        """The approximated weights ω_d at lags ``d`` (for checking against :func:`bdf2_weights`)."""
        d = np.asarray(d, float)
        return np.exp(-np.multiply.outer(d, self.s)) @ self.c

    @classmethod
    def build(cls, alpha: float, b0: int, n_max: int, *, h_tau: float = 0.25, tol: float = 1e-13):
        """Nodes s_k = e^{τ_k}, τ_k equispaced by ``h_tau`` from ln(s_min) up to ln(40/b0)
        (beyond it e^{−s d} < e^{−40} for every d ≥ b0); trapezoidal weights.

        The truncation at s_min changes ω_d by ~ (s_min d)^{1+α} relative, so
        s_min = tol^{1/(1+α)}/n_max; the step h_tau = 0.25 contributes ~1e-13
        (tested against :func:`bdf2_weights`).  About 130–170 terms.
        """
        if not 0 < alpha <= 1:
            raise ValueError(f"alpha={alpha} is outside the valid range (0, 1]")
        if b0 < 64:
            raise ValueError(f"b0={b0} must be >= 64 (the branch cut [3, inf) is neglected)")
        if alpha == 1.0:  # omega(z) = delta(z) is a polynomial: no far memory at all
            return cls(s=np.zeros(0), c=np.zeros(0), b0=b0)
        s_max = min(40.0 / b0, np.log(3.0) - 1e-9)
        tau = np.arange(np.log(tol ** (1.0 / (1.0 + alpha)) / max(n_max, b0)), np.log(s_max), h_tau)
        s = np.exp(tau)
        x = np.exp(s)
        rho = -np.sin(np.pi * alpha) / np.pi * 2.0 ** (-alpha) * ((x - 1.0) * (3.0 - x)) ** alpha
        return cls(s=s, c=h_tau * rho * s, b0=b0)


# ====================================================================== steppers (compiled)
try:  # numba is a hard dependency of the fast integrator; import lazily so the rest works without it
    import numba as _nb
except ImportError:  # pragma: no cover
    _nb = None


def _jit(f):
    if _nb is None:
        raise ImportError("the fast CQ integrator needs numba (pip install numba)")
    return _nb.njit(cache=True)(f)


def _local_relax(t_lo, t_hi, ha, lam, w, b0, hist, use_hist, Sk, ck, ek, gk, u, Wst, s, f0):
    """Scalar D^α y = −λ y, u = y − y0: outputs t in [t_lo, t_hi).

    Far memory: ``hist[t]`` (FFT path, ``use_hist``) or the running sums ``Sk`` of the
    sum-of-exponentials (``ck``, decay ``ek``, entry ``gk``; empty on the FFT path).
    """
    nk = ck.size
    for t in range(t_lo, t_hi):
        r = hist[t] if use_hist else 0.0
        m = t - b0
        um = u[m] if m >= 0 else 0.0
        for k in range(nk):
            Sk[k] = ek[k] * Sk[k] + gk[k] * um
            r += ck[k] * Sk[k]
        dmax = min(b0 - 1, t)
        for d in range(1, dmax + 1):
            r += w[d] * u[t - d]
        for q in range(s):
            r += Wst[t, q] * u[q + 1]
        # ha*(w0 u_t + r) = -lam (f0 + u_t)
        u[t] = (-lam * f0 - ha * r) / (ha * w[0] + lam)


def _gauss_py(J, b, N):
    """In-place Gaussian elimination with partial pivoting for a small N×N system."""
    for k in range(N):
        p = k
        for i in range(k + 1, N):
            if abs(J[i, k]) > abs(J[p, k]):
                p = i
        if p != k:
            for j in range(N):
                J[k, j], J[p, j] = J[p, j], J[k, j]
            b[k], b[p] = b[p], b[k]
        for i in range(k + 1, N):
            f = J[i, k] / J[k, k]
            for j in range(k, N):
                J[i, j] -= f * J[k, j]
            b[i] -= f * b[k]
    for k in range(N - 1, -1, -1):
        acc = b[k]
        for j in range(k + 1, N):
            acc -= J[k, j] * b[j]
        b[k] = acc / J[k, k]


def _local_osc(t_lo, t_hi, h, ha, w, b0, hist, use_hist, Sk, ck, ek, gk, Y, V, A, Y0, Wst, s,
               C1, C3, Bs, kap, G, fsh, F, Om, tol, status):
    """Trapezoidal (Newmark average-acceleration) steps of the N-mode Galerkin system.

    Far memory as in :func:`_local_relax`; ``Sk`` has shape (B, N, K).  The stiffness ``C1`` is
    an (N, N) matrix, the damping ``C3`` its diagonal, the cubic κ(ψᵀBψ)Bψ is given by ``Bs`` = B
    and ``kap`` = κ (:class:`~fracpipe.model.galerkin.Stretching`).  ``status[0]`` records
    the first step whose Newton iteration did not converge, ``status[1]`` the first step whose
    state is not finite (the kernel returns there); −1 if none.
    """
    B, N = Y.shape[1], Y.shape[2]
    nk = ck.size
    R = np.empty(N)
    Yk = np.empty(N)
    res = np.empty(N)
    Bp = np.empty(N)
    J = np.empty((N, N))
    for t in range(t_lo, t_hi):
        tt = t * h
        for b in range(B):
            for j in range(N):
                r = hist[t, b, j] if use_hist else 0.0
                m = t - b0
                um = Y[m, b, j] - Y0[b, j] if m >= 0 else 0.0
                for k in range(nk):
                    Sk[b, j, k] = ek[k] * Sk[b, j, k] + gk[k] * um
                    r += ck[k] * Sk[b, j, k]
                dmax = min(b0 - 1, t)
                for d in range(1, dmax + 1):
                    r += w[d] * (Y[t - d, b, j] - Y0[b, j])
                for q in range(s):
                    r += Wst[t, q] * (Y[q + 1, b, j] - Y0[b, j])
                R[j] = r
            f = F[b] * np.cos(Om[b] * tt)
            for j in range(N):
                Yk[j] = Y[t - 1, b, j] + h * V[b, j] + 0.5 * h * h * A[b, j]
            converged = False
            for it in range(30):
                ss = 0.0
                for j in range(N):
                    bp = 0.0
                    for m in range(N):
                        bp += Bs[j, m] * Yk[m]
                    Bp[j] = bp
                    ss += Yk[j] * bp
                for j in range(N):
                    g = 0.0
                    cy = 0.0
                    for m in range(N):
                        g += G[j, m] * (2.0 * (Yk[m] - Y[t - 1, b, m]) / h - V[b, m])
                        cy += C1[j, m] * Yk[m]
                    res[j] = (4.0 / (h * h)) * (Yk[j] - Y[t - 1, b, j]) - (4.0 / h) * V[b, j] - A[b, j] \
                        - f * fsh[j] + g + cy + kap * ss * Bp[j] + C3[j] * ha * (w[0] * (Yk[j] - Y0[b, j]) + R[j])
                    for m in range(N):
                        J[j, m] = (2.0 / h) * G[j, m] + C1[j, m] + kap * (ss * Bs[j, m] + 2.0 * Bp[j] * Bp[m])
                    J[j, j] += 4.0 / (h * h) + C3[j] * ha * w[0]
                _gauss(J, res, N)  # res <- J^{-1} res
                dY = res
                err = 0.0
                for j in range(N):
                    Yk[j] -= dY[j]
                    err = max(err, abs(dY[j]))
                scale = 1.0
                for j in range(N):
                    scale = max(scale, abs(Yk[j]))
                if err <= tol * scale:
                    converged = True
                    break
            finite = True
            for j in range(N):
                if not np.isfinite(Yk[j]):
                    finite = False
            if not finite:
                if status[1] < 0:
                    status[1] = t
                return
            if not converged and status[0] < 0:
                status[0] = t
            for j in range(N):
                yn = Y[t - 1, b, j]
                vn = V[b, j]
                an = A[b, j]
                Y[t, b, j] = Yk[j]
                V[b, j] = 2.0 * (Yk[j] - yn) / h - vn
                A[b, j] = (4.0 / (h * h)) * (Yk[j] - yn) - (4.0 / h) * vn - an


_compiled = {}
_gauss = _gauss_py  # the name _local_osc calls; replaced by its compiled version before _local_osc is compiled


def _kernel(name):
    """The compiled stepping kernel ``name`` ("relax" or "osc"), compiled once per process (cached on disk)."""
    global _gauss
    if name not in _compiled:
        if name == "osc" and _gauss is _gauss_py:
            _gauss = _jit(_gauss_py)
        _compiled[name] = _jit({"relax": _local_relax, "osc": _local_osc}[name])
    return _compiled[name]


MEMORIES = ("soe", "fft")


def far_memory(memory, alpha, w, b0, n, shape):
    """The far-memory arguments of the stepping kernels for ``n`` steps of a state of ``shape``.

    Returns ``(hist, use_hist, Sk, ck, ek, gk, far)``: for ``memory="soe"`` the running sums
    and coefficients of :class:`SumOfExponentials` (``far`` is None); for ``"fft"`` the
    history array that :class:`FarMemory` ``far`` fills block by block.
    """
    if memory == "soe":
        e = SumOfExponentials.build(alpha, b0, n)
        return (np.zeros((1,) + shape), False, np.zeros(shape + (e.s.size,)), e.c, e.decay, e.entry, None)
    if memory == "fft":
        z = np.zeros(0)
        return (np.zeros((n + 1,) + shape), True, np.zeros(shape + (0,)), z, z, z, FarMemory(w, b0))
    raise ValueError(f"memory={memory!r} is not valid: one of {MEMORIES}")


def blocks(t, n, b0, blocked):
    """Step ranges [lo, hi) covering t … n: one range, or (``blocked``) ranges aligned to b0."""
    while t <= n:
        hi = min((t // b0 + 1) * b0, n + 1) if blocked else n + 1
        yield t, hi
        t = hi


def relaxation(alpha, lam, T, N, *, y0=1.0, exponents=None, b0=64, memory="soe"):
    """Solve D^α y = −λ y, y(0) = y0 on [0, T] with N steps (the Mittag-Leffler test problem).

    Returns the array y_0 … y_N.  ``exponents`` default to :func:`starting_exponents`
    (kind "relaxation", at most 4 terms: more are ill-conditioned in double precision).
    ``memory`` is "soe" (sum of exponentials, O(N)) or "fft" (blocked FFT, O(N log² N)).
    """
    alpha = checks.real(alpha, "alpha", 0.0, 1.0, lo_open=True)
    lam = checks.real(lam, "lam", 0.0)
    T = checks.real(T, "T", 0.0, lo_open=True)
    N = checks.integer(N, "N", 2, 50_000_000)
    y0 = checks.real(y0, "y0")
    checks.choice(memory, "memory", MEMORIES)
    if isinstance(b0, bool) or not isinstance(b0, (int, np.integer)) or b0 < 64 or b0 & (b0 - 1):
        raise ValueError(f"b0={checks.show(b0)} must be a power of two >= 64")
    h = T / N
    w = bdf2_weights(alpha, N + 1)
    g = starting_exponents(alpha, kind="relaxation", max_terms=4) if exponents is None else np.asarray(exponents)
    Wst = starting_weights(alpha, N + 1, g, w)
    s = len(g)
    ha = h ** (-alpha)
    u = np.zeros(N + 1)
    step = _kernel("relax")
    # starting block: u_1..u_s enter every step through the starting weights -> solve exactly (linear)
    if s:
        Am = np.zeros((s, s))
        bv = np.full(s, -lam * y0)
        for n in range(1, s + 1):
            for k in range(1, n + 1):
                Am[n - 1, k - 1] += ha * w[n - k]
            Am[n - 1, :] += ha * Wst[n, :s]
            Am[n - 1, n - 1] += lam
        u[1:s + 1] = np.linalg.solve(Am, bv)
    hist, use_hist, Sk, ck, ek, gk, far = far_memory(memory, alpha, w, b0, N, ())
    for lo, hi in blocks(s + 1, N, b0, far is not None):
        if far is not None and lo % b0 == 0:
            far.update(hist[:, None], u[:, None], lo)
        step(lo, hi, ha, lam, w, b0, hist, use_hist, Sk, ck, ek, gk, u, Wst, s, y0)
    return y0 + u


class FarMemory:
    """The far memory: lag bands [L, 2L), L = b0·2^j, added blockwise by FFT.

    ``update(hist, U, t0)`` adds, for every band with t0 % L == 0, the contribution
    Σ_{d=L}^{2L−1} ω_d U[t − d] to ``hist[t]`` for t in [t0, t0 + L); all its inputs
    (t < t0) are known at t0.  Each band's kernel ω[L:2L] is transformed once, so an
    update costs one forward and one inverse real FFT.
    """

    def __init__(self, w, b0):
        from scipy import fft as _fft

        self._fft = _fft
        self.w = w
        self.b0 = b0
        self.spec = {}

    def _kernel(self, L):
        if L not in self.spec:
            nfft = self._fft.next_fast_len(3 * L - 1, real=True)
            ker = self.w[L:2 * L]
            if ker.size < L:
                ker = np.concatenate([ker, np.zeros(L - ker.size)])
            self.spec[L] = (nfft, self._fft.rfft(ker, nfft))
        return self.spec[L]

    def update(self, hist, U, t0):
        T = hist.shape[0]
        L = self.b0
        M = int(np.prod(U.shape[1:]))
        while t0 % L == 0 and L <= t0:
            nfft, K = self._kernel(L)
            lo = t0 - 2 * L + 1
            seg = U[max(lo, 0):t0].reshape(-1, M)
            if lo < 0:
                seg = np.concatenate([np.zeros((-lo, M)), seg], axis=0)
            workers = 2 if L >= 4096 and M > 1 else 1
            X = self._fft.rfft(seg, nfft, axis=0, workers=workers)
            y = self._fft.irfft(X * K[:, None], nfft, axis=0, workers=workers)[L - 1:2 * L - 1]
            hi = min(t0 + L, T)
            hist[t0:hi] += y[: hi - t0].reshape((hi - t0,) + U.shape[1:])
            L *= 2


def periodic_history(alpha, w, h, n, y0, frequency, harmonics):
    r"""The share of a periodic past in the memory sums of :func:`step_cq`, shape (n + 1, B, N).

    If ψ(t) = p(t) = Re Σ_k c_k e^{ikwt} for t < 0 (``frequency`` w, ``harmonics`` c of shape
    (K + 1, N)), the BDF2 rule of the derivative at step j, h^{−α} Σ_{m ≥ 0} ω_m (ψ_{j−m} − ψ_0),
    has the terms m > j from the past.  Their sum is
    :math:`e_j = W_j - \sum_{m=0}^{j}\omega_m(p_{j-m} - \psi_0)`, where
    :math:`W_j = \mathrm{Re}\sum_k c_k\,\delta(e^{-ikwh})^\alpha e^{ikwt_j}` is the whole rule on the
    periodic samples (δ(ζ) = 3/2 − 2ζ + ζ²/2, the weights' generating function; Σ ω_m = 0, so
    the constant ψ_0 drops out of it), and the finite sum is one FFT convolution.  With this
    past a state that is periodic under the Liouville–Weyl derivative (the harmonic balance's)
    stays periodic up to the discretisation error instead of carrying the algebraically fading
    transient of a Caputo start at t = 0.  ``w`` holds the BDF2 weights ω_0 … ω_n of D^α.
    """
    c = np.asarray(harmonics, complex)
    k = np.arange(c.shape[0])
    theta = k * frequency * h
    z = np.exp(-1j * theta)
    mult = np.zeros(k.size, complex)
    mult[1:] = (1.5 - 2.0 * z[1:] + 0.5 * z[1:] ** 2) ** alpha          # δ(1)^α = 0 for k = 0
    t = h * np.arange(n + 1)
    p = np.zeros((n + 1, c.shape[1]))                                  # one harmonic at a time:
    W = np.zeros((n + 1, c.shape[1]))                                  # O(n N) memory, not O(n K)
    for q in range(k.size):
        e = np.exp(1j * (q * frequency) * t)[:, None]
        p += (e * c[q]).real
        W += (e * (mult[q] * c[q])).real
    y0 = np.asarray(y0, float)                                         # (B, N)
    nfft = fft.next_fast_len(2 * (n + 1), real=True)
    sw = fft.rfft(w[: n + 1], nfft)
    out = np.empty((n + 1,) + y0.shape)
    for b in range(y0.shape[0]):
        conv = fft.irfft(sw[:, None] * fft.rfft(p - y0[b], nfft, axis=0), nfft, axis=0)[: n + 1]
        out[:, b] = W - conv
    return out


def step_cq(model, n, h, F, Omega, y0, v0, *, b0=64, tol=1e-12, exponents=None, memory="soe", history=None):
    r"""``n`` trapezoidal steps of size ``h`` of the N-mode Galerkin system (inputs validated).

    * ψ̈, ψ̇: the trapezoidal rule (Newmark average acceleration: no numerical damping of
      the oscillation), implicit, solved by Newton's method at each step;
    * D^α: BDF2 convolution quadrature with starting weights for the non-smooth terms
      t^γ, γ ∈ {1, 2 − α, …} < 2 of ψ − ψ(0);
    * the memory: lags below ``b0`` summed directly in compiled code, longer lags by a sum
      of exponentials of the exact BDF2 weights (``memory="soe"``, O(N) time, error ~1e-13
      relative) or added blockwise by FFT convolution (``memory="fft"``, O(N log² N), exact up
      to round-off; kept as a check);
    * ``history`` (w, c): the motion before t = 0 is the periodic ψ(t) = Re Σ_k c_k e^{ikwt}
      (the Liouville–Weyl start, :func:`periodic_history`), otherwise ψ ≡ ψ(0) there (Caputo).

    The first call compiles the stepping kernel (numba, cached on disk).

    Returns
    -------
    Y : ndarray, shape (n + 1, B, N)
    V : ndarray, shape (B, N)
        Final velocity.
    status : ndarray of int, shape (2,)
        First step whose Newton iteration did not converge, first step whose state is not
        finite (the run stops there); −1 if none.
    """
    F, Omega = np.ascontiguousarray(F, float), np.ascontiguousarray(Omega, float)
    B, N = y0.shape
    alpha = model.params.alpha
    w = bdf2_weights(alpha, n + 1)
    g = starting_exponents(alpha, kind="oscillator") if exponents is None else np.asarray(exponents, float)
    s = len(g)
    Wst = np.ascontiguousarray(starting_weights(alpha, n + 1, g, w)) if s else np.zeros((n + 1, 0))
    C1 = np.ascontiguousarray(model.stiffness, dtype=float)
    C3 = np.ascontiguousarray(model.c3, dtype=float)
    Bs = np.ascontiguousarray(model.stretching.B, dtype=float)
    kap = float(model.stretching.kappa)
    G = np.ascontiguousarray(model.gyro, dtype=float)
    fsh = np.ascontiguousarray(model.force_shape, dtype=float)
    y0 = np.ascontiguousarray(y0, float)
    a0 = F[:, None] * fsh - v0 @ G.T - y0 @ C1.T - model.cubic_force(y0)
    past = None if history is None else periodic_history(alpha, w, h, n, y0, *history)
    if past is not None:
        a0 = a0 - C3 * h ** (-alpha) * past[0]          # the fractional force of the past at t = 0
    Y = np.empty((n + 1, B, N))
    Y[0] = y0
    Y[1:s + 1] = y0
    step = _kernel("osc")
    ha = h ** (-alpha)
    status = np.full(2, -1, dtype=np.int64)
    hist, use_hist, Sk, ck, ek, gk, far = far_memory(memory, alpha, w, b0, n, (B, N))
    if past is not None:            # the past's share of every step's memory sum, added to the far memory
        hist = past + (hist if use_hist else 0.0)
        use_hist = True
    mem = (hist, use_hist, Sk, ck, ek, gk)
    ns = min(s, n)
    # starting block: the first s values enter every step through the starting weights;
    # iterate the first s steps to a fixed point (ns < b0: the far memory is still empty)
    for _ in range(4 if s else 1):
        V, A = np.ascontiguousarray(v0, float).copy(), a0.copy()
        status[0] = -1  # only the last pass counts
        step(1, ns + 1, h, ha, w, b0, *mem, Y, V, A, y0, Wst, s, C1, C3, Bs, kap, G, fsh, F, Omega, tol, status)
        if status[1] >= 0:
            return Y[: status[1]], V, status
    U = None
    if far is not None:
        U = np.zeros_like(Y)  # psi - psi0, the input of the FFT far memory
        U[: ns + 1] = Y[: ns + 1] - y0
    for lo, hi in blocks(ns + 1, n, b0, far is not None):
        if far is not None and lo % b0 == 0:
            far.update(hist, U, lo)
        step(lo, hi, h, ha, w, b0, *mem, Y, V, A, y0, Wst, s, C1, C3, Bs, kap, G, fsh, F, Omega, tol, status)
        if status[1] >= 0:
            return Y[: status[1]], V, status
        if far is not None:
            U[lo:hi] = Y[lo:hi] - y0
    return Y, V, status
