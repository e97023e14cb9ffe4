r"""The two autonomous slow flows of the resonances, and their steady states and stability.

**Forced Duffing** (primary, Eqs. (39)–(47); superharmonic, Eqs. (55)–(58)):

.. math:: \omega a' = -\mu a + f\sin\gamma,\qquad
          \omega a\gamma' = (\omega\sigma - \kappa)a - k a^3 + f\cos\gamma .

Steady states: :math:`a^2[(p_0 - ka^2)^2 + \mu^2] = f^2`, :math:`p_0 = \omega\sigma - \kappa`, a
cubic in x = a²; stable iff :math:`\mu^2 + P^2 - 2kxP > 0`, :math:`P = p_0 - kx`.  Along the
curve, a = f sinγ/μ and σ = [κ + kx + μ cot γ]/ω for γ ∈ (0, π) (γ = π/2 is the peak), and a
point is stable iff :math:`h(\gamma) = 2kf^2\sin^3\gamma\cos\gamma - \mu^3 < 0`; the folds are the
roots of h.

**Subharmonic 1:3** (Eqs. (60)–(63)):

.. math:: \omega a' = -\mu a - g a^2\sin\gamma,\qquad
          \gamma' = \sigma - \tfrac{3}{\omega}\left[\kappa + k a^2 + g a\cos\gamma\right] .

a = 0 is always a stable steady state.  The nontrivial ones solve
:math:`(s - qX)^2 + m^2 = rX`, X = a², s = σ − 3κ/ω, q = 3k/ω, m = 3μ/ω, r = (3g/ω)²; along the
curve a = −μ/(g sin γ), σ = (3/ω)[κ + kμ²/(g² sin²γ) − μ cot γ] for γ ∈ (−π, 0), stable iff
cot γ > g²/(2kμ) (the upper branch).  The existence bound σ_min is the fold,
cot γ_f = g²/(2kμ): σ_min = (3/ω)[κ + kμ²/g² − g²/(4k)].

Both curves are traced by :class:`PhaseFlow` with the parameter c = cot γ ∈ ℝ, in which every
relation above is exact (sin²γ = 1/(1 + c²)), also where a strong drive puts the window
within 1e-9 of γ = π, which γ itself cannot resolve.

The coefficients κ, μ, f (or g) may depend on σ (through the hard excitation at Ω(σ));
every relation above then holds with them evaluated at the point's own σ, found by a
Newton iteration on σ (:func:`settle`; it converges in one step when they are constant).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .. import checks
from ..curves import Branches, ResponseCurve
from .validity import check_amplitudes, check_linear

__all__ = ["PhaseFlow", "DuffingFlow", "SubharmonicFlow", "duffing_states", "subharmonic_states",
           "subharmonic_bound", "settle", "steady_rows"]


def _polish(c, x, steps=4, kernel="numba"):
    """Newton steps on the polynomials with coefficients ``c`` (rows) from the roots ``x``:
    compiled (:func:`fracpipe.mms.compiled.polish`, the same recurrences, bit for bit) or, with
    ``kernel="numpy"``, the reference below."""
    if kernel == "numba" and np.isrealobj(c) and np.isrealobj(x):
        from . import compiled
        return compiled.polish(np.ascontiguousarray(c, float), np.ascontiguousarray(x, float), int(steps))
    for _ in range(steps):
        pv = np.zeros_like(x)
        dp = np.zeros_like(x)
        for i in range(c.shape[1]):
            dp = dp * x + pv
            pv = pv * x + c[:, i: i + 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(dp != 0, pv / dp, 0.0)
        x = x - np.where(np.isfinite(step), step, 0.0)
    return x


def _cubic_estimates(c):
    """Real roots of monic-able cubics given row-wise, NaN where complex, from the eigenvalues
    of the companion matrices (before :func:`_polish`)."""
    monic = c[:, 1:] / c[:, :1]
    comp = np.zeros((c.shape[0], 3, 3))
    comp[:, 0, :] = -monic
    comp[:, 1, 0] = comp[:, 2, 1] = 1.0
    r = np.linalg.eigvals(comp)
    return np.where(np.abs(r.imag) <= 1e-6 * (1.0 + np.abs(r)), r.real, np.nan)


def _cubic_roots(c):
    """Real roots of monic-able cubics given row-wise, NaN where complex, Newton-polished."""
    return _polish(c, _cubic_estimates(c))


def _x_cubic(p0, k, mu, f):
    """The steady-state cubic in x = a², k²x³ − 2kp0x² + (p0² + μ²)x − f² (module text)."""
    return k * k, -2 * k * p0, p0**2 + mu**2, -(f**2)


def duffing_states(p0, k, mu, f, tol=1e-9):
    """All steady states of the forced Duffing slow flow for arrays p0 = ωσ − κ, μ, f (module text).

    The cubic x[(p0 − kx)² + μ²] = f² is solved twice: in x, where the small root is well
    conditioned, and in P = p0 − kx, (p0 − P)(P² + μ²) = kf², where the pair of large roots is
    (they nearly coincide in x at large detuning).  Every candidate is polished in its own
    variable and kept only if its scaled residual |(p0 − P)(P² + μ²) − kf²| / ((|p0| + |P|)(P² + μ²)
    + kf²) is at most ``tol``; coinciding candidates are one state.

    ``k`` is a scalar, or one nonzero value per row (the rows of several flows solved together,
    :func:`steady_rows`; each row is then what it is alone).

    Returns (a, stable), each of shape (M, 3) (one column when k = 0), NaN-padded, ascending.
    """
    p0, mu, f = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, float)) for v in (p0, mu, f)))
    M = p0.size
    if np.ndim(k):
        k = np.broadcast_to(np.asarray(k, float), p0.shape)
        if np.any(k == 0.0):
            raise ValueError("duffing_states: a k given per row must be nonzero (a row with k = 0 has "
                             "one state: solve it with the scalar k = 0)")
        kc = k[:, None]
    else:
        kc = k
    if np.ndim(k) == 0 and k == 0.0:
        with np.errstate(divide="ignore", invalid="ignore"):
            x = (f**2 / (p0**2 + mu**2))[:, None]
        P = p0[:, None] + 0 * x
        return np.sqrt(x), np.isfinite(x) & (mu[:, None] ** 2 + P**2 > 0)
    kf2 = k * f * f
    one = np.ones_like(p0)
    # in x: k² x³ − 2k p0 x² + (p0² + μ²) x − f² = 0
    xs = _cubic_roots(np.stack([one * v for v in _x_cubic(p0, k, mu, f)], axis=1))
    Px = p0[:, None] - kc * xs
    # in P: P³ − p0 P² + μ² P + (k f² − p0 μ²) = 0
    Ps = _cubic_roots(np.stack([one, -p0, mu**2, kf2 - p0 * mu**2], axis=1))
    xP = (p0[:, None] - Ps) / kc
    X = np.concatenate([xs, xP], axis=1)
    P = np.concatenate([Px, Ps], axis=1)
    m2 = mu[:, None] ** 2
    # the residual in P, and the backward error in x: a candidate must pass both (each of the two
    # forms represents one kind of root accurately; its copy from the other form does not pass)
    res_P = np.abs((p0[:, None] - P) * (P**2 + m2) - kf2[:, None]) / \
        ((np.abs(p0[:, None]) + np.abs(P)) * (P**2 + m2) + kf2[:, None] + 1e-300)
    c = _x_cubic(p0[:, None], kc, mu[:, None], f[:, None])
    terms = (c[0] * X**3, c[1] * X**2, c[2] * X, c[3] + 0 * X)
    res_x = np.abs(sum(terms)) / (sum(np.abs(t) for t in terms) + 1e-300)
    good = np.isfinite(X) & (X >= -1e-12 * (1 + np.abs(X))) & (res_P <= tol) & (res_x <= tol)
    X = np.where(good, np.maximum(X, 0.0), np.nan)
    order = np.argsort(X, axis=1)
    X = np.take_along_axis(X, order, axis=1)
    P = np.take_along_axis(P, order, axis=1)
    # one state per root: neighbours equal in x and in P (both relatively) are one
    scale = np.abs(P) + mu[:, None] + np.sqrt(kf2 / np.maximum(np.abs(p0), 1e-300))[:, None] + 1e-300
    same = np.zeros_like(X, bool)
    same[:, 1:] = (np.abs(np.diff(X, axis=1)) <= 1e-8 * np.abs(X[:, 1:])) & \
        (np.abs(np.diff(P, axis=1)) <= 1e-6 * scale[:, 1:])
    X = np.where(same, np.nan, X)
    order = np.argsort(X, axis=1)
    X = np.take_along_axis(X, order, axis=1)[:, :3]
    P = np.take_along_axis(P, order, axis=1)[:, :3]
    zero = f == 0
    X[zero], P[zero] = np.array([0.0, np.nan, np.nan]), p0[zero, None] + np.array([0.0, np.nan, np.nan])
    stable = np.isfinite(X) & (mu[:, None] ** 2 + P**2 - 2.0 * kc * X * P > 0)
    return np.sqrt(X), stable


def settle(update, sigma0, what, tol=1e-12, maxiter=60, bounds=None, partial=False):
    """Solve σ = update(σ) elementwise, from ``sigma0``, by Newton's method on σ − update(σ).

    The derivative of ``update`` is taken by a forward difference, so the iteration converges
    where the plain fixed-point iteration would not (|update'| > 1); with coefficients that do
    not depend on σ it converges in one step.  Iterates are kept inside ``bounds``.

    Returns σ, or (σ, converged) with ``partial=True``, where the members that did not
    converge are NaN instead of raising.

    Raises
    ------
    ValueError
        If some member has not settled after ``maxiter`` iterations (and not ``partial``).
    """
    s = np.array(sigma0, float, copy=True)
    lo, hi = (-np.inf, np.inf) if bounds is None else bounds
    done = np.zeros(s.shape, bool)
    for _ in range(maxiter):
        g = np.asarray(update(s), float)
        r = s - g
        done = np.abs(r) <= tol * (1.0 + np.abs(g))
        if done.all():
            return (g, done) if partial else g
        h = 1e-7 * (1.0 + np.abs(s))
        dG = (np.asarray(update(np.clip(s + h, lo, hi)), float) - g) / h
        den = 1.0 - dG
        den = np.where(np.abs(den) < 1e-3, np.sign(den) * 1e-3 + (den == 0) * 1e-3, den)
        s = np.clip(np.where(done, g, s - r / den), lo, hi)
    if partial:
        return np.where(done, s, np.nan), done
    raise ValueError(f"{what}: the detuning did not settle (the coefficients vary too fast with sigma)")


def _subharmonic_x(s, q, m, r):
    """X = a² of the (lower, upper) nontrivial roots of (s − qX)² + m² = rX; NaN where absent."""
    B = 2.0 * s * q + r
    disc = B * B - 4.0 * q * q * (s * s + m * m)
    with np.errstate(invalid="ignore"):
        root = np.sqrt(np.where(disc >= 0, disc, np.nan))
    ok = (disc >= 0) & (B > 0)
    hi = np.where(ok, (B + root) / (2 * q * q), np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        lo = np.where(ok, (s * s + m * m) / (q * q * hi), np.nan)      # the product of the roots: no cancellation
    return lo, hi


def subharmonic_bound(omega, k, kappa, mu, g):
    """The existence bound σ_min = (3/ω)[κ + kμ²/g² − g²/(4k)] (module text); inf without drive."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return (3.0 / omega) * (kappa + k * mu**2 / g**2 - g**2 / (4.0 * k))


def subharmonic_states(sigma, omega, k, kappa, mu, g):
    """All steady states of the 1:3 slow flow for arrays σ, κ, μ, g (module text).

    Returns (a, stable), each of shape (M, 3): the trivial state (stable), the lower
    (a saddle) and the upper (stable) nontrivial state, NaN where absent.
    """
    sigma, kappa, mu, g = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, float)) for v in (sigma, kappa, mu, g)))
    lo, hi = _subharmonic_x(sigma - 3.0 * kappa / omega, 3.0 * k / omega, 3.0 * mu / omega, (3.0 * g / omega) ** 2)
    a = np.stack([np.zeros_like(sigma), np.sqrt(lo), np.sqrt(hi)], axis=1)
    stable = np.stack([np.ones_like(sigma, bool), np.zeros_like(sigma, bool), np.isfinite(hi) & (hi > lo)], axis=1)
    return a, stable


#: |cot γ| at which the resampling's angle continues linearly in cot γ (beyond the core grid)
_C0 = 1e6


def _angle(c):
    """A monotone angle of c = cot γ: arctan c (affine in γ) for |c| ≤ C0, continued linearly in c
    (with the same slope) beyond, where arctan c could not resolve it."""
    c = np.asarray(c, float)
    lin = np.sign(c) * (np.arctan(_C0) + (np.abs(c) - _C0) / (1.0 + _C0 * _C0))
    return np.where(np.abs(c) <= _C0, np.arctan(c), lin)


def _cot(u):
    """The inverse of :func:`_angle`."""
    u = np.asarray(u, float)
    edge = np.arctan(_C0)
    lin = np.sign(u) * (_C0 + (np.abs(u) - edge) * (1.0 + _C0 * _C0))
    return np.where(np.abs(u) <= edge, np.tan(u), lin)


def _arc_resample(c, x, y, n, keep):
    """n values of the parameter c, equally spaced in arc length of the normalised (x, y) curve
    (interpolated in :func:`_angle`, i.e. linearly in the phase γ on the core grid)."""
    c, x, y = c[keep], x[keep], y[keep]
    if c.size < 2:
        return c
    sx = max(np.ptp(x), 1e-300)
    sy = max(np.ptp(y), 1e-300)
    s = np.r_[0.0, np.cumsum(np.hypot(np.diff(x) / sx, np.diff(y) / sy))]
    jumps = np.flatnonzero(np.diff(np.flatnonzero(keep)) > 1)  # gaps where the curve left the window
    s_new = np.linspace(0.0, s[-1], n)
    out = _cot(np.interp(s_new, s, _angle(c)))
    return np.unique(np.concatenate([out, c[jumps], c[jumps + 1], c[:1], c[-1:]]))


def _phase_grid():
    """cot γ at 3999 phases spaced like 1 − cos over (0, π) (dense at both ends), ascending, with
    geometric tails out to |cot γ| = 1e100, where a strong drive puts the whole window."""
    t = np.linspace(0.0, 1.0, 4001)[1:-1]
    core = (1.0 / np.tan(np.pi * (0.5 - 0.5 * np.cos(np.pi * t))))[::-1]
    tail = np.geomspace(2.0 * core[-1], 1e100, 300)       # from 5.2e6, beyond C0
    return np.concatenate([-tail[::-1], core, tail])


_GRID = _phase_grid()


def _dense(c, estimate, lo, hi, count=400, rounds=8):
    """The grid ``c`` refined until every run of intervals whose ``estimate`` (a function of c)
    meets [lo, hi] holds at least ``count`` points inside [lo, hi] (so that the window is
    sampled however strong the drive), in at most ``rounds`` refinements."""
    for _ in range(rounds):
        est = estimate(c)
        inside = (est >= lo) & (est <= hi)
        e0, e1 = est[:-1], est[1:]
        hit = (np.fmax(e0, e1) >= lo) & (np.fmin(e0, e1) <= hi)
        edges = np.flatnonzero(np.diff(np.r_[0, hit.astype(int), 0]))
        extra = [np.linspace(c[i], c[j], count + 2)[1:-1] for i, j in zip(edges[::2], edges[1::2])
                 if np.count_nonzero(inside[i:j + 1]) < count]
        if not extra:
            break
        c = np.unique(np.concatenate([c, *extra]))
    return c


@dataclass(frozen=True)
class PhaseFlow:
    r"""What the two slow flows share: steady states on a grid of σ, and the curve traced by its
    phase, parametrised by c = cot γ over the real line (module text).

    c is exact where γ is not: near γ = π a strong drive puts the window at π − γ ≈ 1e-9 and
    below, which γ itself cannot resolve; sin γ = ±1/√(1 + c²) and cos γ = ±c/√(1 + c²).

    Attributes
    ----------
    omega, k : float
        ω (the effective frequency ω_e) and the cubic coefficient k = n/8 (3c_n2/8 on one mode).
    coefficients : callable
        Vectorised in σ; returns arrays (κ, μ, drive) of σ's shape, drive ≥ 0.
    where : str
        Name used in messages and warnings.
    sigma_lo : float
        The detunings where the coefficients are defined lie above it (Ω > 0).
    kappa_shift : float
        The part of κ that is the frequency of the mode the flow works on, not a stiffness
        shift (ω_e(ω̃ − ω_n)); the validity check leaves it out.
    """

    omega: float
    k: float
    coefficients: Callable
    where: str = "resonance"
    sigma_lo: float = -np.inf
    kappa_shift: float = 0.0

    # ------------------------------------------------------------------ what a flow defines
    @staticmethod
    def _steady(omega, k, sigma, kappa, mu, drive):
        """(a, stable) of every steady state at each σ with the coefficients given; ω and k
        scalars, or one per σ (:func:`steady_rows`)."""
        raise NotImplementedError

    def _solve(self, sigma, kappa, mu, drive):
        """(a, stable) of every steady state at each σ with the coefficients given."""
        return self._steady(self.omega, self.k, sigma, kappa, mu, drive)

    #: σ = (rate/ω)(κ + ka² + turn·μc) along the curve (module text)
    _rate = 1.0
    _turn = 1.0

    def _sigma_of(self, c, kappa, mu, drive):
        """σ of the curve's point with cot γ = c (the coefficients at that σ)."""
        a = self._a_of(c, kappa, mu, drive)
        return (self._rate / self.omega) * (kappa + self.k * a * a + self._turn * mu * c)

    def _rounding(self, c, kappa, mu, drive):
        """The rounding error of :meth:`_sigma_of`: its terms cancel where a strong drive puts
        the window far out on the curve."""
        a = self._a_of(c, kappa, mu, drive)
        size = (self._rate / self.omega) * (abs(kappa) + self.k * a * a + abs(mu * c))
        return 4.0 * np.finfo(float).eps * size

    def _by_detuning(self, s0, s1, n):
        """The curve on a grid of σ, where :meth:`_sigma_of` cannot resolve the window."""
        raise ValueError(f"{self.where}: the drive is so strong that the curve cannot be traced in "
                         f"sigma_range=({s0:.6g}, {s1:.6g}) in floating point; use branches() on a grid of sigma")

    def _a_of(self, c, kappa, mu, drive):
        """a of the curve's point with cot γ = c."""
        raise NotImplementedError

    def _stable_on(self, c, sigma):
        """Stability of the curve's points (c, σ)."""
        raise NotImplementedError

    def _plan(self, s0, s1, frozen):
        """(lowest estimate kept, lower bound, c of the folds, other c the curve must contain,
        (folds σ, a)) for a frequency response over (s0, s1), or None when it has no point there."""
        raise NotImplementedError

    # ------------------------------------------------------------------ steady states on a grid
    def _bounds(self, lo, hi):
        span = 1e-9 * (1.0 + abs(self.sigma_lo)) if np.isfinite(self.sigma_lo) else 0.0
        return (max(lo, self.sigma_lo + span), hi)

    def _frozen(self, sigma):
        """The coefficients (κ, μ, drive) at one σ, as floats."""
        return tuple(float(np.asarray(v).ravel()[0]) for v in self.coefficients(np.array([sigma], float)))

    def _check_linear(self, kappa, mu):
        check_linear(self.omega, np.asarray(kappa) - self.kappa_shift, mu, self.where)

    def _check_amplitudes(self, a):
        check_amplitudes(self.k, self.omega, a, self.where)

    def _checked(self, sigma, kappa, mu, drive):
        self._check_linear(kappa, mu)
        a, stable = self._solve(sigma, kappa, mu, drive)
        self._check_amplitudes(a)
        return a, stable

    def _coefficients_on(self, sigma):
        """(κ, μ, drive) at each σ of an array, each of σ's shape."""
        return tuple(np.broadcast_to(np.asarray(v, float), sigma.shape) for v in self.coefficients(sigma))

    def _states(self, sigma):
        sigma = np.atleast_1d(np.asarray(sigma, float))
        return self._checked(sigma, *self._coefficients_on(sigma))

    def amplitudes(self, sigma):
        """All real non-negative steady amplitudes at one σ, ascending."""
        a, _ = self._states(checks.real(sigma, "sigma"))
        return a[0][np.isfinite(a[0])]

    def branches(self, sigma, name="sigma") -> Branches:
        """Amplitudes and stability over an array of σ (NaN where a column has no state)."""
        sigma = checks.real_array(sigma, "sigma", ndim=1)
        a, stable = self._states(sigma)
        return Branches(x=sigma, a=a, stable=stable, name=name)

    def sweep(self, sigma, coefficients, x, name) -> Branches:
        """Steady states at the detunings ``sigma`` with the coefficients (κ, μ, drive) given at
        each point, over the swept quantity ``x`` (Λ, F̄, …)."""
        a, stable = self._checked(np.asarray(sigma, float), *coefficients)
        return Branches(x=np.asarray(x, float), a=a, stable=stable, name=name)

    # ------------------------------------------------------------------ the curve, by c = cot γ
    def point(self, c, sigma0=0.0, bounds=None):
        """(σ, a) of the steady state with cot γ = c; vectorised.

        With ``bounds`` the points that do not settle inside them come back as NaN.
        """
        c = np.asarray(c, float)

        def update(s):
            return self._sigma_of(c, *self.coefficients(s))

        s0 = np.broadcast_to(np.asarray(sigma0, float), c.shape).copy()
        if bounds is None:
            s = settle(update, s0, self.where, bounds=self._bounds(-np.inf, np.inf))
        else:
            s, ok = settle(update, s0, self.where, bounds=bounds, partial=True)
            s = np.where(ok, s, 0.5 * (bounds[0] + bounds[1]))
        a = np.broadcast_to(self._a_of(c, *self.coefficients(s)), c.shape)
        if bounds is not None:
            s, a = np.where(ok, s, np.nan), np.where(ok, a, np.nan)
        return s, a

    def frequency_response(self, sigma_range, n=801) -> ResponseCurve:
        """The σ-response over ``sigma_range``, traced through its folds, with stability.

        Points are spaced evenly along the curve (in σ and a, each normalised by its range);
        the special points of :meth:`_plan` (peak, folds) are on it exactly.
        """
        s0, s1 = checks.real_array(sigma_range, "sigma_range", shape=(2,))
        if not s1 > s0:
            raise ValueError(f"sigma_range={checks.show((float(s0), float(s1)))} must be increasing")
        n = checks.integer(n, "n", 3, checks.MAX_POINTS)
        frozen = self._frozen(0.5 * (s0 + s1))
        plan = self._plan(s0, s1, frozen)
        if plan is None:
            return ResponseCurve(np.zeros(0), np.zeros(0), np.zeros(0, bool), name="sigma")
        est_lo, lo, fold_c, special, (fx, fa) = plan
        pad = 0.1 * (s1 - s0)
        # a frozen-coefficient estimate first, so that far-off points (Ω ≤ 0 …) are never evaluated
        with np.errstate(over="ignore", invalid="ignore"):
            c = _dense(_GRID, lambda c: self._sigma_of(c, *frozen), est_lo - 3 * pad, s1 + 3 * pad)
            est = self._sigma_of(c, *frozen)
        near = (est > est_lo - 3 * pad) & (est < s1 + 3 * pad)
        bounds = self._bounds(lo - 10 * pad, s1 + 10 * pad)
        c, est = c[near], est[near]
        if c.size == 0 or np.max(self._rounding(c, *frozen)) > 1e-8 * (s1 - s0):
            return self._by_detuning(s0, s1, n)
        s, a = self.point(c, est, bounds)
        good = np.isfinite(s)
        c, s, a = c[good], s[good], a[good]
        keep = (s >= s0 - pad) & (s <= s1 + pad)
        # in decreasing c, i.e. increasing phase γ along the curve
        cc = np.unique(np.concatenate([_arc_resample(c, s, a, n, keep), fold_c, special]))[::-1]
        s, a = self.point(cc, np.interp(cc, c, s), bounds)
        inside = np.isfinite(s) & (s >= s0 - 1e-12) & (s <= s1 + 1e-12)
        s, a, cc = s[inside], a[inside], cc[inside]
        stable = self._stable_on(cc, s) & ~np.isin(cc, fold_c)      # a fold is not stable
        self._check_amplitudes(a)
        return ResponseCurve(x=s, a=a, stable=stable, folds_x=fx, folds_a=fa, name="sigma")


@dataclass(frozen=True)
class DuffingFlow(PhaseFlow):
    """The forced Duffing slow flow (module text); the drive is f, and γ ∈ (0, π) along the curve
    (c = cot γ: a = f/(μ√(1 + c²)), σ = (κ + ka² + μc)/ω)."""

    @staticmethod
    def _steady(omega, k, sigma, kappa, mu, f):
        return duffing_states(omega * sigma - kappa, k, mu, f)

    def _a_of(self, c, kappa, mu, f):
        return f / (mu * np.hypot(1.0, c))

    def _cubic(self, sigma, kappa, mu, f):
        return _x_cubic(self.omega * sigma - kappa, self.k, mu, f)

    def _fold_residual(self, sigma, kappa, mu, f):
        """The discriminant of the steady-state cubic: positive where three states exist."""
        a, b, c, d = self._cubic(sigma, kappa, mu, f)
        return 18 * a * b * c * d - 4 * b**3 * d + b * b * c * c - 4 * a * c**3 - 27 * a * a * d * d

    def _fold_amplitude(self, sigma, kappa, mu, f):
        """The amplitude of the double root where the discriminant vanishes (a fold)."""
        a, b, c, d = self._cubic(sigma, kappa, mu, f)
        return float(np.sqrt(max((9 * a * d - b * c) / (2.0 * (b * b - 3 * a * c)), 0.0)))

    def _by_detuning(self, s0, s1, n):
        """The σ-response on n detunings from the steady-state cubic (accurate in P = p0 − kx),
        when it is single valued over the window, as it is far below the folds of a strong drive."""
        sigma = np.linspace(s0, s1, n)
        a, stable = self._states(sigma)
        if np.any(np.isfinite(a).sum(axis=1) != 1):
            return PhaseFlow._by_detuning(self, s0, s1, n)
        j = np.argmax(np.isfinite(a), axis=1)
        rows = np.arange(n)
        return ResponseCurve(x=sigma, a=a[rows, j], stable=stable[rows, j], name="sigma")

    def _fold_function(self, c, sigma):
        """h = 2kf² sin³γ cos γ − μ³ (module text): negative on the stable part of the curve."""
        _, mu, f = self.coefficients(sigma)
        r = 1.0 / np.hypot(1.0, c)
        return 2.0 * self.k * f**2 * r**3 * (c * r) - mu**3

    def _stable_on(self, c, sigma):
        return self._fold_function(c, sigma) < 0

    def _plan(self, s0, s1, frozen):
        _, mc, fc = frozen
        if fc == 0:
            raise ValueError("the drive is zero: the response is trivial (choose a nonzero force or Lambda)")
        if mc <= 0:
            raise ValueError("eta_bar=0 leaves the peak undamped (infinite); choose eta_bar > 0")
        cf = self.fold_cots()
        fs, fa = self._sorted_points(cf)
        sel = (fs >= s0) & (fs <= s1)
        return s0, s0, cf, np.zeros(1), (fs[sel], fa[sel])

    def stable(self, a, sigma):
        """Stability of steady states (a, σ): det of the slow-flow Jacobian > 0 (its trace is −2μ/ω)."""
        kappa, mu, _ = self.coefficients(np.asarray(sigma, float))
        x = np.asarray(a, float) ** 2
        P = self.omega * np.asarray(sigma, float) - kappa - self.k * x
        return mu**2 + P**2 - 2.0 * self.k * x * P > 0

    def jacobian(self, a, sigma):
        """Jacobian of the slow flow (a, γ) at a steady state (a, σ), shape (..., 2, 2).

        At a = 0 (the unforced trivial state, where the polar form is singular) it is the
        Cartesian linearisation, [[−μ, −P], [P, −μ]]/ω, with the same eigenvalues (−μ ± iP)/ω.
        """
        a, sigma = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(sigma, float))
        kappa, mu, _ = self.coefficients(sigma)
        x = a * a
        P = self.omega * sigma - kappa - self.k * x
        w = self.omega
        zero = a == 0.0
        J = np.empty(a.shape + (2, 2))
        J[..., 0, 0] = -mu / w
        J[..., 0, 1] = np.where(zero, -P / w, -a * P / w)
        with np.errstate(divide="ignore", invalid="ignore"):
            J[..., 1, 0] = np.where(zero, P / w, (-2.0 * self.k * a + P / np.where(zero, 1.0, a)) / w)
        J[..., 1, 1] = -mu / w
        return J

    def peak(self):
        """(σ, a) of the peak: γ = π/2 (c = 0), a = f/μ on the backbone."""
        s, a = self.point(np.array([0.0]))
        self._check_amplitudes(a)
        return float(s[0]), float(a[0])

    def backbone(self, a):
        """Backbone σ(a) = (κ + k a²)/ω: the free-oscillation frequency minus ω_n."""
        a = checks.real_array(a, "a", 0.0)
        return settle(lambda s: (self.coefficients(s)[0] + self.k * a * a) / self.omega, np.zeros_like(a),
                      self.where)

    def fold_cots(self):
        """cot γ of the folds, γ ∈ (0, π/2): the roots of h (module text), ascending; empty if none.

        The search starts from the roots with the coefficients frozen at the peak, where
        2k f² sin³γ cos γ = μ³ has its smaller root near sin γ = (μ³/(2kf²))^{1/3}.
        """
        from scipy.optimize import brentq      # here: a command refused for its input needs no SciPy
        if self.k == 0:
            return np.zeros(0)
        s_pk, _ = self.point(np.array([0.0]))
        kc, mc, fc = self._frozen(s_pk[0])
        if fc == 0 or 2.0 * self.k * fc**2 * 0.33 < 0.5 * mc**3:   # max of sin³γ cos γ is 0.3248
            return np.zeros(0)
        g_lo = 0.5 * np.arcsin(min(1.0, (mc**3 / (2.0 * self.k * fc**2)) ** (1.0 / 3.0)))
        c = (1.0 / np.tan(np.linspace(g_lo, np.pi / 2, 401)))[::-1]
        est = self._sigma_of(c, kc, mc, fc)
        span = np.ptp(est) + 1.0
        bounds = self._bounds(est.min() - span, est.max() + span)
        s, _ = self.point(c, est, bounds)
        h = self._fold_function(c, np.where(np.isfinite(s), s, s_pk[0]))
        h = np.where(np.isfinite(s), h, np.nan)
        out = []
        for i in np.flatnonzero(np.sign(h[:-1]) * np.sign(h[1:]) < 0):
            def hh(cc, s_i=s[i]):
                ss, _ = self.point(np.array([cc]), s_i, bounds)
                return float(self._fold_function(cc, ss)[0])
            out.append(brentq(hh, c[i], c[i + 1], xtol=1e-15, rtol=1e-15))
        return np.array(out)

    def _sorted_points(self, c):
        if c.size == 0:
            return np.zeros(0), np.zeros(0)
        s, a = self.point(c)
        o = np.argsort(s)
        return s[o], a[o]

    def frequency_folds(self):
        """Fold points (σ, a) of the σ-response, sorted by σ (empty if it does not fold)."""
        return self._sorted_points(self.fold_cots())


@dataclass(frozen=True)
class SubharmonicFlow(PhaseFlow):
    """The 1:3 subharmonic slow flow (module text); the drive is g (a quarter of the |drive|), and
    γ ∈ (−π, 0) along the curve (c = cot γ: a = μ√(1 + c²)/g, σ = (3/ω)(κ + ka² − μc))."""

    where: str = "subharmonic resonance"

    @staticmethod
    def _steady(omega, k, sigma, kappa, mu, g):
        return subharmonic_states(sigma, omega, k, kappa, mu, g)

    _rate = 3.0
    _turn = -1.0

    def _a_of(self, c, kappa, mu, g):
        return mu * np.hypot(1.0, c) / g

    def _fold_cot(self, sigma):
        """cot γ_f = g²/(2kμ), the fold (module text), with the coefficients at ``sigma``."""
        _, mu, g = self.coefficients(sigma)
        return g**2 / (2.0 * self.k * mu)

    def _stable_on(self, c, sigma):
        return c > self._fold_cot(sigma)

    def _plan(self, s0, s1, frozen):
        if frozen[1] <= 0:
            # a = μ√(1 + c²)/g: without damping every c gives a = 0 and the fold is at c = ∞
            raise ValueError("eta_bar=0 leaves the subharmonic undamped: the curve traced by its phase "
                             "degenerates (a = μ√(1 + c²)/g = 0 for every phase); choose eta_bar > 0, or its "
                             "states on a grid of sigma (.branches)")
        s_min, a_min = self.existence_point()
        if not s_min < s1:
            return None
        inside = s0 <= s_min <= s1
        fx, fa = (np.array([s_min]), np.array([a_min])) if inside else (np.zeros(0), np.zeros(0))
        return -np.inf, min(s0, s_min), self._fold_cot(np.array([s_min])), np.zeros(0), (fx, fa)

    def stable(self, a, sigma):
        """Stability of steady states: a = 0 always; a nontrivial state iff R < −g²/(2k), R = ωσ/3 − κ − ka²."""
        a = np.asarray(a, float)
        kappa, mu, g = self.coefficients(np.asarray(sigma, float))
        R = self.omega * np.asarray(sigma, float) / 3.0 - kappa - self.k * a * a
        return np.where(a == 0, True, R < -(g**2) / (2.0 * self.k))

    def phase(self, a, sigma):
        """Steady γ of a nontrivial state: g a sin γ = −μ, g a cos γ = ωσ/3 − κ − ka²."""
        kappa, mu, g = self.coefficients(np.asarray(sigma, float))
        a = np.asarray(a, float)
        R = self.omega * np.asarray(sigma, float) / 3.0 - kappa - self.k * a * a
        return np.arctan2(-mu / (g * a), R / (g * a))

    def jacobian(self, a, sigma):
        """Jacobian of the slow flow (a, γ) at a steady state; Cartesian linearisation at a = 0."""
        a = float(a)
        sigma = float(sigma)
        kappa, mu, g = self._frozen(sigma)
        w = self.omega
        if a == 0.0:
            nu = sigma / 3.0 - kappa / w
            return np.array([[-mu / w, -nu], [nu, -mu / w]])
        gam = float(self.phase(a, sigma))
        return np.array([
            [(-mu - 2 * g * a * np.sin(gam)) / w, -g * a * a * np.cos(gam) / w],
            [-(3.0 / w) * (2 * self.k * a + g * np.cos(gam)), (3.0 / w) * g * a * np.sin(gam)],
        ])

    def _sigma_min(self, sigma):
        """The closed-form existence bound with the coefficients at ``sigma``."""
        kappa, mu, g = (np.asarray(v, float) for v in self.coefficients(np.atleast_1d(np.asarray(sigma, float))))
        return subharmonic_bound(self.omega, self.k, kappa, mu, g)

    def existence_point(self):
        """(σ_min, a) where the two nontrivial branches are born (the fold); (inf, nan) if they never are.

        σ_min is the smallest root of E(σ) = σ − σ_min(coefficients at σ) at which E turns positive
        (one root, the closed form, when the coefficients do not depend on σ).
        """
        from scipy.optimize import brentq      # here: a command refused for its input needs no SciPy
        lo_valid = self._bounds(-np.inf, np.inf)[0]
        s_c = float(self._sigma_min(0.0 if np.isfinite(lo_valid) and lo_valid < 0 else max(lo_valid, 0.0))[0])
        if not np.isfinite(s_c):
            return (float("inf"), float("nan"))

        def E(x):
            return float(x - self._sigma_min(x)[0])

        s_c = max(s_c, lo_valid + 1e-9 * (1 + abs(lo_valid))) if np.isfinite(lo_valid) else s_c
        if abs(E(s_c)) <= 1e-13 * (1 + abs(s_c)):
            root = s_c
        else:
            # bracket the crossing from below: E < 0 on the left, E >= 0 on the right
            step = 0.05 * (1.0 + abs(s_c))
            a = b = s_c
            Ea = Eb = E(s_c)
            for _ in range(200):
                if Ea < 0 <= Eb:
                    break
                if Eb < 0:
                    a, Ea = b, Eb
                    b = b + step
                    Eb = E(b)
                else:
                    b, Eb = a, Ea
                    a = max(a - step, lo_valid + 1e-9 * (1 + abs(lo_valid))) if np.isfinite(lo_valid) else a - step
                    Ea = E(a)
                    if np.isfinite(lo_valid) and a <= lo_valid + 1e-8 * (1 + abs(lo_valid)) and Ea >= 0:
                        root = a
                        break
                step *= 1.5
            else:
                return (float("inf"), float("nan"))
            if not (Ea < 0 <= Eb):
                return (float(root), self._fold_amplitude(root))
            root = brentq(E, a, b, xtol=1e-14, rtol=1e-14)
        return (float(root), self._fold_amplitude(root))

    def _fold_residual(self, sigma, kappa, mu, g):
        """σ − σ_min with the coefficients given: non-negative where the nontrivial pair exists."""
        return sigma - subharmonic_bound(self.omega, self.k, kappa, mu, g)

    def _fold_amplitude(self, sigma, kappa=None, mu=None, g=None):
        """The amplitude where the nontrivial pair is born (with the coefficients at σ unless given)."""
        if kappa is None:
            kappa, mu, g = self._frozen(sigma)
        w = self.omega
        q, r = 3.0 * self.k / w, (3.0 * g / w) ** 2
        s_ = sigma - 3.0 * kappa / w
        return float(np.sqrt((2.0 * s_ * q + r) / (2.0 * q * q)))

    def existence_sigma(self):
        """(σ_min, σ_max) of the nontrivial response; σ_max = inf (the curve is hardening)."""
        return (self.existence_point()[0], float("inf"))


def steady_rows(flows, sigma):
    """The rows ``flow.branches([sigma])`` gives, (a[0], stable[0]) for each flow, with the steady
    states of all the flows solved together.

    The flows are of one kind (a sweep rebuilds one analysis at each value of a parameter).
    Each is checked as :meth:`PhaseFlow.branches` checks it, and each row is what the flow gives
    alone, number for number (tested); only the solve is shared, one array operation for all
    the rows instead of one per flow (what dominates a sweep's cost per value).

    Raises
    ------
    ValueError
        As :meth:`PhaseFlow.branches`, at the first flow that refuses (an overdamped mode).
    """
    flows = list(flows)
    if not flows:
        return []
    kinds = {type(f) for f in flows}
    if len(kinds) > 1 or not issubclass(next(iter(kinds)), PhaseFlow):
        raise ValueError(f"steady_rows: the flows must be slow flows (PhaseFlow) of one kind, got "
                         f"{sorted(k.__name__ for k in kinds)}")
    at = np.array([checks.real(sigma, "sigma")], float)
    coeffs = []
    for f in flows:                                  # as PhaseFlow._checked, flow by flow
        kappa, mu, drive = f._coefficients_on(at)
        f._check_linear(kappa, mu)
        coeffs.append((kappa[0], mu[0], drive[0]))
    rows = [None] * len(flows)
    together = [i for i, f in enumerate(flows) if f.k != 0]
    for i in [i for i, f in enumerate(flows) if f.k == 0]:       # one state: a row of its own width
        a, st = flows[i]._solve(at, *(np.array([v]) for v in coeffs[i]))
        rows[i] = (a[0], st[0])
    if together:
        omega = np.array([flows[i].omega for i in together], float)
        k = np.array([flows[i].k for i in together], float)
        kappa, mu, drive = (np.array([coeffs[i][j] for i in together], float) for j in range(3))
        a, st = flows[together[0]]._steady(omega, k, np.full(len(together), at[0]), kappa, mu, drive)
        for r, i in enumerate(together):
            rows[i] = (a[r], st[r])
    for f, (a, _) in zip(flows, rows):
        f._check_amplitudes(a[None, :])
    return rows
