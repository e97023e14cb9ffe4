r"""Primary resonance by the method of multiple scales, Eqs. (23)–(47).

For mode n of the Galerkin model, with Ω = ω_n + σ (the coefficients carry ε as
the paper prints them, so σ here is the paper's εσ_n, as in its figures), the
polar modulation equations of Eqs. (39)–(45) are

.. math::

   \omega a' = -\mu a + f_e\sin\gamma,\qquad
   \omega a\gamma' = (\omega\sigma-\kappa)a - k a^3 + f_e\cos\gamma ,

with :math:`k = 3c_{n2}/8`, :math:`\kappa = \tfrac12 c_{n3}\omega^\alpha\cos(\alpha\pi/2)`
(the stiffness part of :math:`(i\omega)^\alpha`), :math:`\mu =
\tfrac12 c_{n3}\omega^\alpha\sin(\alpha\pi/2)` (its damping part) and an effective
force :math:`f_e`.  Steady states satisfy Eqs. (46)–(47):

.. math:: a^2\left[(p_0 - k a^2)^2 + \mu^2\right] = f_e^2,\qquad p_0 = \omega\sigma-\kappa,

a cubic in :math:`x=a^2`.  The two conventions differ only in :math:`f_e`:

* ``"paper"``: Eqs. (46)–(47) as printed, right-hand side :math:`f_n^2`, i.e.
  :math:`f_e = f_n = \varepsilon\bar F\phi_n(\xi_0)`;
* ``"derived"``: the secular condition of the forcing :math:`f_n\cos\Omega\tau =
  \tfrac12 f_n(e^{i\Omega\tau}+e^{-i\Omega\tau})` carries the factor ½ (Eq. (36)
  itself writes :math:`f_1/2`), which survives squaring as :math:`(f_n/2)^2`:
  :math:`f_e = f_n/2`.

Stability follows from the Jacobian of the autonomous slow flow (Eqs. (41)–(43)),
whose trace is :math:`-2\mu/\omega` and whose determinant is
:math:`[\mu^2 + P^2 - 2kxP]/\omega^2`, :math:`P = p_0-kx`: a steady state is
stable iff :math:`d(f_e^2)/d(a^2) > 0`, and the folds are where it vanishes.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .fractional import modal_fractional_terms
from .galerkin import Model

__all__ = ["CONVENTIONS", "Branches", "ResponseCurve", "SteadyDuffing", "PrimaryResonance", "primary",
           "GyroscopicMode", "gyroscopic_mode"]

CONVENTIONS = ("paper", "derived", "gyroscopic")


def _check_convention(convention):
    if convention not in CONVENTIONS:
        raise ValueError(f"convention={convention!r} is not valid: choose one of {CONVENTIONS}")
    return convention


def _finite_array(x, name, nonneg=False):
    arr = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {x!r}")
    if nonneg and np.any(arr < 0):
        raise ValueError(f"{name}={x!r} is outside the valid range [0, inf)")
    return arr


def _real_nonneg_roots(coeffs, tol=1e-9):
    """Real non-negative roots of polynomials given row-wise (highest degree first).

    Vectorised over rows via companion-matrix eigenvalues, each root polished by
    two Newton steps.  Returns an array (M, deg) padded with NaN, sorted.
    """
    c = np.atleast_2d(np.asarray(coeffs, dtype=float))
    m, d1 = c.shape
    deg = d1 - 1
    lead = c[:, :1]
    monic = c[:, 1:] / lead
    comp = np.zeros((m, deg, deg))
    comp[:, 0, :] = -monic
    if deg > 1:
        comp[:, np.arange(1, deg), np.arange(deg - 1)] = 1.0
    r = np.linalg.eigvals(comp)
    scale = 1.0 + np.abs(r)
    real = np.abs(r.imag) <= tol * scale * 1e3
    x = np.where(real, r.real, np.nan)
    for _ in range(2):
        pv = np.zeros_like(x)
        dp = np.zeros_like(x)
        for i in range(d1):
            dp = dp * x + pv
            pv = pv * x + c[:, i : i + 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(dp != 0, pv / dp, 0.0)
        x = x - np.where(np.isfinite(step), step, 0.0)
    x = np.where(x >= -tol * scale, np.maximum(x, 0.0), np.nan)
    return np.sort(x, axis=1)


@dataclass(frozen=True)
class Branches:
    """All steady-state amplitudes at each value of a swept variable.

    Attributes
    ----------
    x : ndarray, shape (M,)
        The swept variable (σ, F̄, β, …).
    a : ndarray, shape (M, K)
        Real non-negative amplitudes, sorted, NaN-padded.
    stable : ndarray of bool, shape (M, K)
        Stability of each amplitude (False where ``a`` is NaN).
    name : str
        Name of the swept variable.
    """

    x: np.ndarray
    a: np.ndarray
    stable: np.ndarray
    name: str = "sigma"

    @property
    def count(self) -> np.ndarray:
        """Number of steady states at each x."""
        return np.sum(np.isfinite(self.a), axis=1)

    @classmethod
    def rebuilt(cls, values, name, build, sigma, *args):
        """Branches at fixed σ (and ``args``) of an analysis rebuilt for each value.

        ``build(v)`` returns the analysis (a resonance object) for one value of the
        swept quantity; its ``branches(array([sigma]), *args)`` gives one row.
        """
        values = _finite_array(values, name)
        rows = [build(float(v)).branches(np.array([sigma]), *args) for v in values]
        width = max(b.a.shape[1] for b in rows)
        a = np.full((len(rows), width), np.nan)
        st = np.zeros((len(rows), width), bool)
        for i, b in enumerate(rows):
            a[i, : b.a.shape[1]] = b.a[0]
            st[i, : b.a.shape[1]] = b.stable[0]
        return cls(x=values, a=a, stable=st, name=name)


@dataclass(frozen=True)
class ResponseCurve:
    """A response curve traced continuously, parametrised by the amplitude.

    Attributes
    ----------
    x : ndarray
        Swept variable along the curve (σ or F̄).
    a : ndarray
        Amplitude along the curve.
    stable : ndarray of bool
        Stability of each point.
    folds_x, folds_a : ndarray
        Fold (jump) points on the curve.
    name : str
        Name of the swept variable.
    """

    x: np.ndarray
    a: np.ndarray
    stable: np.ndarray
    folds_x: np.ndarray
    folds_a: np.ndarray
    name: str = "sigma"

    @property
    def peak(self):
        """(x, a) of the largest amplitude on the traced curve."""
        i = int(np.nanargmax(self.a))
        return float(self.x[i]), float(self.a[i])

    def segments(self):
        """Yield (x, a, stable) pieces of constant stability, for plotting."""
        if self.a.size == 0:
            return
        cut = np.flatnonzero(np.diff(self.stable.astype(int))) + 1
        starts = np.r_[0, cut]
        ends = np.r_[cut, self.a.size]
        for s, e in zip(starts, ends):
            e2 = min(e + 1, self.a.size)  # overlap one point so the line is continuous
            yield self.x[s:e2], self.a[s:e2], bool(self.stable[s])


@dataclass(frozen=True)
class SteadyDuffing:
    r"""Steady states of the forced, fractionally damped Duffing slow flow.

    The common core of the primary (Eqs. (44)–(47)) and superharmonic
    (Eqs. (55)–(58)) resonances: steady states of

    .. math:: \omega a' = -\mu a + f_e\sin\gamma,\qquad
              \omega a\gamma' = (\omega\sigma-\kappa)a - k a^3 + f_e\cos\gamma ,

    with :math:`f_e` = ``f_unit`` × F.

    Attributes
    ----------
    omega, k, kappa, mu : float
        ω_n, the cubic coefficient 3c_n2/8, the stiffness shift and the damping.
    f_unit : float
        Effective force per unit of the amplitude argument ``F``.
    """

    omega: float
    k: float
    kappa: float
    mu: float
    f_unit: float

    # ------------------------------------------------------------------ core formulas
    def _p0(self, sigma):
        return self.omega * sigma - self.kappa

    def _fe(self, F):
        return np.abs(self.f_unit) * F

    def _stable(self, x, sigma):
        """det(J)·ω² = μ² + P² − 2kxP > 0 (Eqs. (39)–(43))."""
        P = self._p0(sigma) - self.k * x
        return self.mu**2 + P**2 - 2.0 * self.k * x * P > 0

    def force_of(self, a, sigma):
        """F̄ that makes amplitude ``a`` a steady state at detuning ``sigma`` (Eq. (46))."""
        a = np.asarray(a, dtype=float)
        x = a * a
        P = self._p0(sigma) - self.k * x
        return np.sqrt(x * (P**2 + self.mu**2)) / abs(self.f_unit)

    # ------------------------------------------------------------------ public API
    def amplitudes(self, sigma, F):
        """All real non-negative steady amplitudes at (σ, F̄), sorted ascending.

        Parameters
        ----------
        sigma : float
            Detuning, Ω = ω_n + σ.
        F : float
            Force amplitude F̄ ≥ 0.

        Returns
        -------
        ndarray
            One or three amplitudes (one where the curve does not fold).
        """
        sigma = float(_finite_array(sigma, "sigma"))
        F = float(_finite_array(F, "F", nonneg=True))
        row = self._roots(np.array([sigma]), np.array([F]))[0]
        return row[np.isfinite(row)]

    def _roots(self, sigma, F):
        sigma, F = np.broadcast_arrays(np.asarray(sigma, float), np.asarray(F, float))
        p0 = self._p0(sigma).ravel()
        fe2 = self._fe(F).ravel() ** 2
        if self.k == 0.0:
            with np.errstate(divide="ignore"):
                x = fe2 / (p0**2 + self.mu**2)
            return np.sqrt(x)[:, None]
        coeffs = np.stack([np.full_like(p0, self.k**2), -2 * self.k * p0, p0**2 + self.mu**2, -fe2], axis=1)
        x = _real_nonneg_roots(coeffs)
        x[fe2 == 0] = np.array([0.0, np.nan, np.nan])
        return np.sqrt(x)

    def branches(self, sigma, F, name=None) -> Branches:
        """Amplitudes and stability over an array of σ (fixed F̄) or of F̄ (fixed σ)."""
        sigma = _finite_array(sigma, "sigma")
        F = _finite_array(F, "F", nonneg=True)
        s_b, F_b = np.broadcast_arrays(sigma, F)
        a = self._roots(s_b, F_b)
        st = np.where(np.isfinite(a), self._stable(a * a, s_b.ravel()[:, None]), False)
        if name is None:
            name = "F" if np.ndim(F) and not np.ndim(sigma) else "sigma"
        x = F_b.ravel() if name == "F" else s_b.ravel()
        return Branches(x=x, a=a, stable=st, name=name)

    def jacobian(self, a, sigma):
        """Jacobian of the slow flow (a, γ) at a steady state (a, σ), shape (..., 2, 2)."""
        a = np.asarray(a, dtype=float)
        x = a * a
        P = self._p0(sigma) - self.k * x
        w = self.omega
        J = np.empty(a.shape + (2, 2))
        J[..., 0, 0] = -self.mu / w
        J[..., 0, 1] = -a * P / w
        with np.errstate(divide="ignore", invalid="ignore"):
            J[..., 1, 0] = (-2.0 * self.k * a + P / a) / w
        J[..., 1, 1] = -self.mu / w
        return J

    def eigenvalues(self, a, sigma):
        """Eigenvalues of :meth:`jacobian`; all real parts < 0 means stable."""
        return np.linalg.eigvals(self.jacobian(a, sigma))

    def peak(self, F):
        """(σ, a) of the peak of the frequency response at F̄: a = f_e/μ on the backbone."""
        F = float(_finite_array(F, "F", nonneg=True))
        a = self._fe(F) / self.mu if self.mu > 0 else np.inf
        return float(self.backbone(a)), float(a)

    def backbone(self, a):
        """Backbone σ(a) = (κ + k a²)/ω: the free-oscillation frequency minus ω_n."""
        a = np.asarray(a, dtype=float)
        return (self.kappa + self.k * a * a) / self.omega

    def frequency_folds(self, F):
        """Fold points in σ at fixed F̄: arrays (σ, a), sorted by σ (empty if none).

        At a fold P = f_e²/(2kx²) with x = a², and x solves
        4k²μ²x⁴ − 4k²f_e²x³ + f_e⁴ = 0.
        """
        F = float(_finite_array(F, "F", nonneg=True))
        fe = self._fe(F)
        if self.k == 0 or fe == 0:
            return np.array([]), np.array([])
        k, mu = self.k, self.mu
        x = _real_nonneg_roots([[4 * k * k * mu * mu, -4 * k * k * fe * fe, 0.0, 0.0, fe**4]])[0]
        x = x[np.isfinite(x) & (x > 0)]
        P = fe**2 / (2 * k * x * x)
        sigma = (P + k * x + self.kappa) / self.omega
        o = np.argsort(sigma)
        return sigma[o], np.sqrt(x[o])

    def force_folds(self, sigma):
        """Fold (jump) forces F̄ at fixed σ, ascending; empty when the curve does not fold.

        The folds are at x = [2p0 ± √(p0² − 3μ²)]/(3k), which exist iff p0 > √3 μ.
        """
        sigma = float(_finite_array(sigma, "sigma"))
        p0 = self._p0(sigma)
        disc = p0 * p0 - 3.0 * self.mu**2
        if self.k == 0 or disc <= 0 or p0 <= 0:
            return np.array([])
        x = (2.0 * p0 + np.array([-1.0, 1.0]) * np.sqrt(disc)) / (3.0 * self.k)
        return np.sort(self.force_of(np.sqrt(x), sigma))

    def force_fold_amplitudes(self, sigma):
        """Amplitudes at the force folds, in the order of :meth:`force_folds`."""
        F = self.force_folds(sigma)
        if F.size == 0:
            return F
        p0 = self._p0(sigma)
        x = (2.0 * p0 + np.array([-1.0, 1.0]) * np.sqrt(p0 * p0 - 3.0 * self.mu**2)) / (3.0 * self.k)
        a = np.sqrt(x)
        return a[np.argsort(self.force_of(a, sigma))]

    def frequency_response(self, F, sigma_range, n=801) -> ResponseCurve:
        """The σ-response at fixed F̄, traced continuously through its folds.

        Parametrised by x = a²: σ±(x) = [κ + kx ± √(f_e²/x − μ²)]/ω, the two sides of
        the peak, joined at x = f_e²/μ².
        """
        F = float(_finite_array(F, "F", nonneg=True))
        s0, s1 = map(float, _finite_array(sigma_range, "sigma_range"))
        if not s1 > s0:
            raise ValueError(f"sigma_range={sigma_range!r} must be increasing")
        fe = self._fe(F)
        if fe == 0:
            raise ValueError("F=0 gives the trivial response only; choose F > 0")
        if self.mu <= 0:
            raise ValueError("eta_bar=0 leaves the peak undamped (infinite); choose eta_bar > 0")
        a_ends = np.concatenate([self.amplitudes(s0, F), self.amplitudes(s1, F)])
        a_lo = float(np.min(a_ends))
        x_pk = (fe / self.mu) ** 2
        t = 0.5 * (1 - np.cos(np.linspace(0, np.pi, n)))
        x = (a_lo**2) * (x_pk / a_lo**2) ** t  # geometric spacing, dense at both ends
        x[-1] = x_pk
        root = np.sqrt(np.maximum(fe * fe / x - self.mu**2, 0.0))
        base = self.kappa + self.k * x
        xs = np.concatenate([x, x[::-1][1:]])
        sig = np.concatenate([(base - root) / self.omega, ((base + root) / self.omega)[::-1][1:]])
        keep = (sig >= s0 - 1e-12) & (sig <= s1 + 1e-12)
        xs, sig = xs[keep], sig[keep]
        fs, fa = self.frequency_folds(F)
        inside = (fs >= s0) & (fs <= s1)
        return ResponseCurve(x=sig, a=np.sqrt(xs), stable=self._stable(xs, sig),
                             folds_x=fs[inside], folds_a=fa[inside], name="sigma")

    def force_response(self, sigma, F_max, n=801) -> ResponseCurve:
        """The F̄-response at fixed σ, F̄ ∈ [0, F_max], traced through its folds."""
        sigma = float(_finite_array(sigma, "sigma"))
        F_max = float(_finite_array(F_max, "F_max", nonneg=True))
        a_max = float(np.max(self.amplitudes(sigma, F_max)))
        a = np.linspace(0.0, a_max, n)
        Fa = self.force_of(a, sigma)
        Ff = self.force_folds(sigma)
        af = self.force_fold_amplitudes(sigma)
        inside = Ff <= F_max
        return ResponseCurve(x=Fa, a=a, stable=self._stable(a * a, sigma),
                             folds_x=Ff[inside], folds_a=af[inside], name="F")



@dataclass(frozen=True)
class PrimaryResonance(SteadyDuffing):
    """Steady primary resonance of one mode, Ω = ω_n + σ (Eqs. (44)–(47)).

    Build it with :func:`primary`.  ``F`` is the paper's force amplitude F̄.

    Attributes
    ----------
    model : Model
    mode : int
    convention : {"paper", "derived"}
    omega, k, kappa, mu : float
        ω_n, 3c_n2/8, and the stiffness and damping parts of c_n3 (iω_n)^α / 2.
    f_unit : float
        Effective force f_e per unit F̄ (ε φ_n(ξ0) for "paper", half of it for "derived").
    """

    model: Model = None
    mode: int = 1
    convention: str = "paper"

    def response_vs(self, name, values, sigma, F) -> Branches:
        """Steady amplitudes at fixed (σ, F̄) versus any ``Params`` field (Figs. 6, 7).

        The model (and hence ω_n and every coefficient) is rebuilt for each value.
        """
        return Branches.rebuilt(values, name, lambda v: primary(self.model.replace(**{name: v}), self.mode,
                                                               self.convention), sigma, np.array([F]))


def primary(model: Model, mode: int = 1, convention: str = "paper") -> PrimaryResonance:
    """Primary resonance Ω = ω_n + σ of mode ``mode`` (paper §2.1, Eqs. (23)–(47)).

    Parameters
    ----------
    model : Model
        Galerkin model (its other modes are inactive in the steady state, as in
        Eqs. (44)–(45)).
    mode : int
        The resonant mode n (1 ≤ n ≤ ``model.n_modes``).
    convention : {"paper", "derived"}
        ``"paper"``: Eqs. (46)–(47) exactly as printed (right-hand side f_n²);
        ``"derived"``: the correct secular condition (right-hand side (f_n/2)²), with the
        paper's ordering of the gyroscopic terms at O(ε) (so ω_n = √c_n1);
        ``"gyroscopic"``: the derived analysis carried out on the gyroscopic normal mode of
        the linear N-mode system, i.e. with the coupling G at order one (see
        :func:`_gyroscopic_primary`); identical to ``"derived"`` for one mode.

    Raises
    ------
    ValueError
        If u ≥ u_cr1, the mode number is invalid, the convention is unknown, or
        the force sits at a node of the mode (the mode is not excited).

    Examples
    --------
    >>> from fracpipe import Params, Model, primary
    >>> pr = primary(Model(Params(alpha=0.3)), mode=1)
    >>> [round(F, 1) for F in pr.force_folds(0.1)]
    [49.2, 65.5]
    """
    if not isinstance(model, Model):
        raise ValueError(f"model must be a fracpipe.Model, got {type(model).__name__}")
    mode = model.require_mode(mode)
    _check_convention(convention)
    model.require_subcritical()
    phi = model.force_shape[mode - 1] / model.params.eps
    if phi == 0.0:
        raise ValueError(
            f"mode {mode} is not excited: xi0={model.params.xi0:g} is a node of phi_{mode} "
            f"(phi_{mode}(xi0) = 0), so its primary resonance is trivial; move xi0 off the node"
        )
    if convention == "gyroscopic" and model.n_modes > 1:
        return _gyroscopic_primary(model, mode)
    j = mode - 1
    w = float(model.omega[j])
    kappa, mu = modal_fractional_terms(float(model.c3[j]), w, model.params.alpha)
    half = 1.0 if convention == "paper" else 0.5
    return PrimaryResonance(omega=w, k=3.0 * float(model.cubic[j, j]) / 8.0, kappa=kappa, mu=mu,
                            f_unit=half * float(model.force_shape[j]),
                            model=model, mode=mode, convention=convention)


@dataclass(frozen=True)
class GyroscopicMode:
    r"""Gyroscopic normal mode n of the linear conservative N-mode system and its modal coefficients.

    :math:`\ddot q + G\dot q + C_1 q = 0` has modes :math:`q = \phi e^{i\tilde\omega\tau}`,
    :math:`Q(i\tilde\omega)\phi = 0`, :math:`Q(s) = s^2I + sG + C_1`; G is skew, so the left null
    vector is :math:`\bar\phi`.  φ is normalised to φ_n = 1.  Projected with φ^H, the order-ε
    secular condition of any resonance of this mode reads
    :math:`2i\,\omega_e A' + d A + n A^2\bar A + (\text{resonant terms}) = 0` with
    :math:`2i\omega_e = \phi^H(2i\tilde\omega I + G)\phi`, :math:`d = \phi^H C_3\phi\,(i\tilde\omega)^\alpha`,
    :math:`n = \phi^H N_1`, :math:`N_{1,j} = \sum_m K_{jm}(2\phi_j|\phi_m|^2 + \bar\phi_j\phi_m^2)`.
    On one mode: φ = 1, ω̃ = ω_e = ω_n, d = c_n3(iω_n)^α, n = 3c_n2.
    """

    omega_t: float
    phi: np.ndarray
    omega_e: float
    d: complex
    n: float

    def project(self, v):
        """φ^H v."""
        return complex(np.vdot(self.phi, v))


def cubic_harmonic(K, z):
    r"""The e^{iωτ} component of :math:`\psi_j\sum_m K_{jm}\psi_m^2` for ψ = z e^{iωτ} + c.c.:
    :math:`2z_j\sum_m K_{jm}|z_m|^2 + \bar z_j\sum_m K_{jm}z_m^2` (:math:`3c_2|z|^2z` on one mode)."""
    return 2 * z * (K @ np.abs(z) ** 2) + np.conj(z) * (K @ z**2)


def gyroscopic_mode(model: Model, mode: int) -> GyroscopicMode:
    """The :class:`GyroscopicMode` ``mode`` of ``model`` (ordered by frequency)."""
    j = mode - 1
    N = model.n_modes
    G = np.asarray(model.gyro)
    A = np.zeros((2 * N, 2 * N))
    A[:N, N:] = np.eye(N)
    A[N:, :N] = -np.diag(model.c1)
    A[N:, N:] = -G
    ev, vec = np.linalg.eig(A)
    up = ev.imag > 0
    freqs, vecs = ev[up].imag, vec[:N, up]
    order = np.argsort(freqs)
    w_t = float(freqs[order][j])
    phi = vecs[:, order][:, j]
    if abs(phi[j]) < 1e-12:
        raise ValueError(f"the gyroscopic mode {mode} has no component on phi_{mode}")
    phi = phi / phi[j]
    m_r = np.vdot(phi, (2j * w_t * np.eye(N) + G) @ phi)          # purely imaginary
    d_r = np.vdot(phi, np.asarray(model.c3) * phi) * (1j * w_t) ** model.params.alpha
    K = np.asarray(model.cubic)
    N1 = cubic_harmonic(K, phi)
    return GyroscopicMode(omega_t=w_t, phi=phi, omega_e=float((m_r / 1j).real) / 2.0, d=complex(d_r),
                          n=float(np.vdot(phi, N1).real))


def _gyroscopic_primary(model: Model, mode: int) -> PrimaryResonance:
    r"""Primary resonance with the gyroscopic coupling treated at order one.

    On the :class:`GyroscopicMode` φ (with :math:`q_0 = A\phi e^{i\tilde\omega T_0}` + c.c.)
    the solvability condition of the order-ε problem is

    .. math:: 2i\omega_e A' + d\,A + n\,A^2\bar A = \tfrac12\phi^H f\,e^{i\sigma T_1},

    i.e. the single-mode secular condition with 2ω → 2ω_e, c_3(iω)^α → d, 3c_2 → n and
    f → |φ^H f|, detuned from ω̃ instead of √c_n1; the returned object keeps the
    book's detuning Ω = √c_n1 + σ.
    """
    g = gyroscopic_mode(model, mode)
    f_r = g.project(np.asarray(model.force_shape))
    if abs(f_r) == 0:
        raise ValueError(f"mode {mode} is not excited: the gyroscopic mode is orthogonal to the force at "
                         f"xi0={model.params.xi0:g}")
    shift = g.omega_t - float(model.omega[mode - 1])
    return PrimaryResonance(omega=g.omega_e, k=g.n / 8.0, kappa=g.d.real / 2.0 + g.omega_e * shift,
                            mu=g.d.imag / 2.0, f_unit=0.5 * abs(f_r), model=model, mode=mode,
                            convention="gyroscopic")
