r"""Secondary resonances by multiple scales: superharmonic (3:1) and subharmonic (1:3).

With a hard excitation the order-ε⁰ solution of mode n carries the forced term
(Eqs. (49)–(54))

.. math:: \psi_{0n} = A e^{i\omega_nT_0} + \Lambda_n e^{i\Omega T_0} + \mathrm{c.c.},\qquad
          \Lambda_n = \frac{f_n}{2(\omega_n^2-\Omega^2)} ,

where the paper's Eqs. (53)–(54) print the denominator as Ω² − ω_n² (a sign slip:
substitute Λ e^{iΩT0} into D0²ψ + ω²ψ = ½f e^{iΩT0}).  The amplitudes below depend
on Λ only through Λ² and Λ³ squared, so the sign does not change them.

Superharmonic, 3Ω = ω_n + σ (Eqs. (55)–(58)).  The secular terms of
:math:`c_{n2}\psi_0^3` are :math:`3A^2\bar A + 6\Lambda^2A + \Lambda^3e^{i\sigma T_1}`, and the
steady states satisfy

.. math:: \left[(\omega\sigma - \kappa - 3c_{n2}\Lambda^2)a - \tfrac38c_{n2}a^3\right]^2 + (\mu a)^2
          = (c_{n2}\Lambda^3)^2 ,

Eq. (57) multiplied by ω²: the derivation confirms the printed equation, so the two
conventions coincide here.  It is a forced Duffing problem with a shifted stiffness
and the effective force :math:`c_{n2}|\Lambda|^3`, solved by
:class:`fracpipe.resonance.SteadyDuffing`.

Subharmonic, Ω = 3ω_n + σ (Eqs. (60)–(63)).  The secular terms are
:math:`3A^2\bar A + 6\Lambda^2A + 3\bar A^2\Lambda e^{i\sigma T_1}`; with
γ = σT1 − 3θ the nontrivial steady states satisfy

.. math:: \left(\sigma - \frac{9c_{n2}\Lambda^2}{\omega} - \frac{9c_{n2}a^2}{8\omega}
          - \frac{3\kappa}{\omega}\right)^2 + \left(\frac{3\mu}{\omega}\right)^2
          = \left(\frac{9\,c\,\Lambda a}{4\omega}\right)^2 ,

with :math:`c = c_{n2}` ("derived") where the printed Eqs. (62)–(63) have c = 1
("paper").  a = 0 is always a steady state.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .fractional import modal_fractional_terms
from .galerkin import Model
from .resonance import (Branches, ResponseCurve, SteadyDuffing, _check_convention, _finite_array, cubic_harmonic,
                        gyroscopic_mode)

__all__ = [
    "Lambda_from_force", "force_from_Lambda",
    "SuperharmonicResonance", "superharmonic",
    "SubharmonicResonance", "subharmonic",
    "hard_response", "secondary_gyroscopic", "subharmonic_gyroscopic_state",
]


SECONDARY_CONVENTIONS = ("paper", "derived")


def _modal(model, mode):
    j = mode - 1
    w = float(model.omega[j])
    kappa, mu = modal_fractional_terms(float(model.c3[j]), w, model.params.alpha)
    return w, float(model.cubic[j, j]), kappa, mu


def _validate(model, mode, Lambda, convention):
    if not isinstance(model, Model):
        raise ValueError(f"model must be a fracpipe.Model, got {type(model).__name__}")
    mode = model.require_mode(mode)
    if convention not in SECONDARY_CONVENTIONS:
        raise ValueError(f"convention={convention!r} is not valid for a secondary resonance: "
                         f"choose one of {SECONDARY_CONVENTIONS}")
    model.require_subcritical()
    Lambda = float(_finite_array(Lambda, "Lambda"))
    if Lambda < 0:
        raise ValueError(f"Lambda={Lambda:g} is outside the valid range [0, inf) "
                         "(give its magnitude; the sign of Eq. (53) does not change the amplitudes)")
    if model.force_shape[mode - 1] == 0.0:
        raise ValueError(
            f"mode {mode} is not excited: xi0={model.params.xi0:g} is a node of phi_{mode}, "
            f"so Lambda_{mode} = 0 for any force; move xi0 off the node")
    return mode, Lambda


def _hard_denominator(model, mode, Omega):
    """D = ω_n² − Ω² + c_n3 (iΩ)^α: the damped linear operator at Ω."""
    from .fractional import harmonic_factor
    j = mode - 1
    return float(model.c1[j]) - Omega**2 + float(model.c3[j]) * harmonic_factor(Omega, model.params.alpha)


def force_from_Lambda(model: Model, Lambda, Omega, mode: int = 1, convention: str = "derived"):
    r"""The force amplitude F̄ that gives the hard-excitation amplitude Λ_n at frequency Ω.

    ``"paper"``: Eqs. (53)–(54) as printed, Λ_n = f_n / [2(Ω² − ω_n²)], so
    F̄ = 2Λ(Ω² − ω_n²)/(εφ_n(ξ0)) (signed).

    ``"derived"``: Λ_n is half the amplitude of the Ω-harmonic of ψ_n, from the
    harmonic balance of that component including what the printed formula drops,
    the fractional term and the cubic self-interaction:
    :math:`|f_n| = |\Lambda|\,|2(\omega_n^2-\Omega^2 + c_{n3}(i\Omega)^\alpha) + 6c_{n2}\Lambda^2|`.
    The result is signed like ω_n² − Ω² (the sign of the undamped particular
    solution, opposite to the printed one).
    """
    mode = model.require_mode(mode)
    _check_convention(convention)
    Lambda = _finite_array(Lambda, "Lambda")
    Omega = _finite_array(Omega, "Omega")
    fs = model.force_shape[mode - 1]
    if fs == 0.0:
        raise ValueError(f"mode {mode} is not excited at xi0={model.params.xi0:g}: no force gives Lambda != 0")
    w2 = float(model.c1[mode - 1])
    if convention == "paper":
        return 2.0 * Lambda * (Omega**2 - w2) / fs
    D = _hard_denominator(model, mode, Omega)
    c2 = float(model.cubic[mode - 1, mode - 1])
    return np.sign(w2 - Omega**2) * np.abs(Lambda) * np.abs(2.0 * D + 6.0 * c2 * Lambda**2) / abs(fs)


def Lambda_from_force(model: Model, F, Omega, mode: int = 1, convention: str = "derived"):
    """Inverse of :func:`force_from_Lambda`: Λ_n (≥ 0 for "derived", signed for "paper")."""
    from scipy.optimize import brentq

    mode = model.require_mode(mode)
    _check_convention(convention)
    F = np.asarray(_finite_array(F, "F"), float)
    Omega = np.asarray(_finite_array(Omega, "Omega"), float)
    fs = model.force_shape[mode - 1]
    w2 = float(model.c1[mode - 1])
    if np.any(Omega**2 == w2):
        raise ValueError("Omega equals omega_n: the hard-excitation term is resonant (use primary())")
    if convention == "paper":
        return 0.5 * fs * F / (Omega**2 - w2)
    out = np.empty(np.broadcast(F, Omega).shape)
    for idx, (Fi, Wi) in enumerate(zip(*(a.ravel() for a in np.broadcast_arrays(F, Omega)))):
        target = abs(Fi)
        g = lambda L: abs(force_from_Lambda(model, L, Wi, mode, "derived")) - target
        hi = 0.5 * abs(fs) * target / abs(_hard_denominator(model, mode, Wi)) * 2.0 + 1e-300
        while g(hi) < 0:
            hi *= 2.0
        out.flat[idx] = 0.0 if target == 0 else brentq(g, 0.0, hi, xtol=1e-14, rtol=1e-13)
    return out if out.ndim else float(out)


# ====================================================================== superharmonic
@dataclass(frozen=True)
class SuperharmonicResonance:
    """Superharmonic resonance 3Ω = ω_n + σ of one mode (Eqs. (48)–(58)).

    Build it with :func:`superharmonic`.  ``core`` is the equivalent forced Duffing
    problem: stiffness shift κ + 3c_n2Λ², effective force c_n2 Λ³.

    Attributes
    ----------
    model : Model
    mode : int
    Lambda : float
    convention : {"paper", "derived"}
        Both give the same amplitudes (the derivation confirms Eq. (57)).
    core : SteadyDuffing
    """

    model: Model
    mode: int
    Lambda: float
    convention: str
    core: SteadyDuffing = field(repr=False)

    @property
    def omega(self) -> float:
        return self.core.omega

    def Omega(self, sigma):
        """Forcing frequency Ω = (ω_n + σ)/3."""
        return (self.core.omega + np.asarray(sigma, float)) / 3.0

    def force(self, sigma):
        """F̄ that produces this Λ at detuning σ (:func:`force_from_Lambda`, this convention)."""
        return force_from_Lambda(self.model, self.Lambda, self.Omega(sigma), self.mode, self.convention)

    def amplitudes(self, sigma):
        """All real non-negative steady amplitudes of the ω_n (= 3Ω) response at σ."""
        return self.core.amplitudes(sigma, 1.0)

    def branches(self, sigma) -> Branches:
        """Amplitudes and stability over an array of σ."""
        return self.core.branches(_finite_array(sigma, "sigma"), 1.0, name="sigma")

    def frequency_response(self, sigma_range, n=801) -> ResponseCurve:
        """The σ-response traced through its folds (see ``SteadyDuffing``)."""
        return self.core.frequency_response(1.0, sigma_range, n)

    def frequency_folds(self):
        """Fold points (σ, a) of the σ-response."""
        return self.core.frequency_folds(1.0)

    def peak(self):
        """(σ, a) of the peak: a = c_n2Λ³/μ on the backbone."""
        return self.core.peak(1.0)

    def jacobian(self, a, sigma):
        """Slow-flow Jacobian at a steady state (same form as the primary resonance)."""
        return self.core.jacobian(a, sigma)

    def eigenvalues(self, a, sigma):
        return self.core.eigenvalues(a, sigma)

    def response_vs_Lambda(self, Lambdas, sigma) -> Branches:
        """Steady amplitudes at fixed σ versus Λ (Figs. 13, 18)."""
        Lambdas = _finite_array(Lambdas, "Lambda", nonneg=True)
        return Branches.rebuilt(Lambdas, "Lambda", lambda L: superharmonic(self.model, self.mode, L, self.convention),
                                sigma)

    def response_vs(self, name, values, sigma) -> Branches:
        """Steady amplitudes at fixed (σ, Λ) versus a ``Params`` field (Figs. 14, 15)."""
        return Branches.rebuilt(values, name, lambda v: superharmonic(self.model.replace(**{name: v}), self.mode,
                                                                      self.Lambda, self.convention), sigma)


def superharmonic(model: Model, mode: int = 1, Lambda: float = 1.0, convention: str = "paper") -> SuperharmonicResonance:
    """Superharmonic resonance 3Ω = ω_n + σ (paper §2.2, Eqs. (48)–(58)).

    Parameters
    ----------
    model : Model
    mode : int
        Resonant mode n.
    Lambda : float
        Magnitude of the hard-excitation amplitude Λ_n ≥ 0 (Eq. (53)).
    convention : {"paper", "derived"}
        Identical amplitudes: the derivation confirms Eqs. (57)–(58).

    Raises
    ------
    ValueError
        Λ < 0 or not finite, u ≥ u_cr1, invalid mode or convention, or a force at a
        node of the mode.
    """
    mode, Lambda = _validate(model, mode, Lambda, convention)
    w, c2, kappa, mu = _modal(model, mode)
    core = SteadyDuffing(omega=w, k=3.0 * c2 / 8.0, kappa=kappa + 3.0 * c2 * Lambda**2, mu=mu,
                         f_unit=c2 * Lambda**3)
    return SuperharmonicResonance(model=model, mode=mode, Lambda=Lambda, convention=convention, core=core)


def _subharmonic_x(s, q, m, r):
    """X = a² of the (lower, upper) nontrivial roots of (s − qX)² + m² = rX; NaN where absent."""
    B = 2.0 * s * q + r
    disc = B * B - 4.0 * q * q * (s * s + m * m)
    with np.errstate(invalid="ignore"):
        root = np.sqrt(np.where(disc >= 0, disc, np.nan))
    ok = (disc >= 0) & (B > 0)
    return np.where(ok, (B - root) / (2 * q * q), np.nan), np.where(ok, (B + root) / (2 * q * q), np.nan)


# ====================================================================== subharmonic
@dataclass(frozen=True)
class SubharmonicResonance:
    r"""Subharmonic resonance Ω = 3ω_n + σ of one mode (Eqs. (59)–(63)).

    Build it with :func:`subharmonic`.  With X = a², the nontrivial steady states
    solve :math:`(s - qX)^2 + m^2 = rX`, where :math:`s = \sigma - 9c_{n2}\Lambda^2/\omega - 3\kappa/\omega`,
    :math:`q = 9c_{n2}/(8\omega)`, :math:`m = 3\mu/\omega`, :math:`r = (9c\Lambda/(4\omega))^2`
    (c = c_n2 derived, 1 paper).  They exist, as a pair, iff
    :math:`s \ge s^* = qm^2/r - r/(4q)`; the upper one is stable, the lower one a saddle.
    The trivial solution a = 0 is always stable (its linearisation does not see the
    quadratic Ā²Λ term), which is why the subharmonic is not reached from rest.

    Attributes
    ----------
    model, mode, Lambda, convention
    omega, c2, kappa, mu : float
    c_rhs : float
        The coefficient c of the right-hand side (c_n2 or 1).
    """

    model: Model
    mode: int
    Lambda: float
    convention: str
    omega: float
    c2: float
    kappa: float
    mu: float
    c_rhs: float

    # ------------------------------------------------------------------ coefficients
    @property
    def q(self):
        return 9.0 * self.c2 / (8.0 * self.omega)

    @property
    def m(self):
        return 3.0 * self.mu / self.omega

    def _r(self, Lambda=None):
        L = self.Lambda if Lambda is None else Lambda
        return (9.0 * self.c_rhs * L / (4.0 * self.omega)) ** 2

    def _s(self, sigma, Lambda=None):
        L = self.Lambda if Lambda is None else Lambda
        return sigma - 9.0 * self.c2 * L**2 / self.omega - 3.0 * self.kappa / self.omega

    def Omega(self, sigma):
        """Forcing frequency Ω = 3ω_n + σ."""
        return 3.0 * self.omega + np.asarray(sigma, float)

    def force(self, sigma):
        """F̄ that produces this Λ at detuning σ (:func:`force_from_Lambda`, this convention)."""
        return force_from_Lambda(self.model, self.Lambda, self.Omega(sigma), self.mode, self.convention)

    # ------------------------------------------------------------------ steady states
    def _nontrivial_x(self, sigma):
        """X = a² of the (lower, upper) nontrivial branches; NaN where they do not exist."""
        return _subharmonic_x(self._s(np.asarray(sigma, float)), self.q, self.m, self._r())

    def amplitudes(self, sigma):
        """Steady amplitudes at σ, sorted: 0 (trivial), and the lower and upper nontrivial ones."""
        sigma = float(_finite_array(sigma, "sigma"))
        lo, hi = self._nontrivial_x(sigma)
        vals = [0.0] + [float(np.sqrt(x)) for x in (lo, hi) if np.isfinite(x)]
        return np.array(vals)

    def stability(self, sigma):
        """Stability flags in the order of :meth:`amplitudes` (from the Jacobian eigenvalues)."""
        return np.array([bool(np.max(self.eigenvalues(a, sigma).real) < 0) for a in self.amplitudes(sigma)])

    def branches(self, sigma) -> Branches:
        """Columns: trivial, lower, upper branch over an array of σ (NaN where absent)."""
        sigma = _finite_array(sigma, "sigma")
        lo, hi = self._nontrivial_x(sigma)
        a = np.stack([np.zeros_like(sigma), np.sqrt(lo), np.sqrt(hi)], axis=1)
        mid = (lo + hi) / 2.0
        stable = np.stack([np.ones_like(sigma, bool), np.zeros_like(sigma, bool),
                           np.isfinite(hi) & (hi > mid)], axis=1)
        return Branches(x=sigma, a=a, stable=stable, name="sigma")

    def existence_sigma(self):
        """(σ_min, σ_max) of the nontrivial response at this Λ; σ_max = inf (hardening)."""
        q, m, r = self.q, self.m, self._r()
        if r == 0:
            return (np.inf, np.inf)
        s_star = q * m * m / r - r / (4.0 * q)
        sigma_min = s_star + 9.0 * self.c2 * self.Lambda**2 / self.omega + 3.0 * self.kappa / self.omega
        return (float(sigma_min), float("inf"))

    def existence_point(self):
        """(σ_min, a) where the two nontrivial branches are born: X = (2 s* q + r)/(2q²)."""
        s_min = self.existence_sigma()[0]
        if not np.isfinite(s_min):
            return (s_min, float("nan"))
        x = (2.0 * self._s(s_min) * self.q + self._r()) / (2.0 * self.q**2)
        return (s_min, float(np.sqrt(x)))

    def existence_Lambda(self, sigma):
        """Intervals of Λ ≥ 0 where the nontrivial response exists at fixed σ.

        With L = Λ², ρ = (9c/(4ω))², b = 9c_n2/ω and σ' = σ − 3κ/ω, existence needs
        (ρ² − 4qρb)L² + 4qρσ'L − 4q²m² ≥ 0 and (ρ − 2qb)L + 2qσ' > 0.

        Returns
        -------
        list of (float, float)
            Each (Λ_lo, Λ_hi); Λ_hi may be inf.
        """
        sigma = float(_finite_array(sigma, "sigma"))
        q, m = self.q, self.m
        rho = (9.0 * self.c_rhs / (4.0 * self.omega)) ** 2
        b = 9.0 * self.c2 / self.omega
        sp = sigma - 3.0 * self.kappa / self.omega
        A2, A1, A0 = rho * rho - 4 * q * rho * b, 4 * q * rho * sp, -4 * q * q * m * m
        # quadratic inequality A2 L^2 + A1 L + A0 >= 0 on L >= 0 (A0 < 0)
        if A2 == 0:
            ivals = [(-A0 / A1, np.inf)] if A1 > 0 else []
        else:
            disc = A1 * A1 - 4 * A2 * A0
            if disc < 0:
                ivals = [] if A2 < 0 else [(0.0, np.inf)]
            else:
                r1, r2 = sorted([(-A1 - np.sqrt(disc)) / (2 * A2), (-A1 + np.sqrt(disc)) / (2 * A2)])
                ivals = [(r1, r2)] if A2 < 0 else [(r2, np.inf)]
        # linear condition (rho - 2qb) L + 2 q sp > 0
        c1, c0 = rho - 2 * q * b, 2 * q * sp
        out = []
        for lo, hi in ivals:
            lo = max(lo, 0.0)
            if c1 > 0:
                lo = max(lo, -c0 / c1)
            elif c1 < 0:
                hi = min(hi, -c0 / c1)
            elif c0 <= 0:
                continue
            if hi > lo:
                out.append((float(np.sqrt(lo)), float(np.sqrt(hi)) if np.isfinite(hi) else float("inf")))
        return out

    # ------------------------------------------------------------------ slow flow
    def phase(self, a, sigma):
        """Steady γ (= σT1 − 3θ) of a nontrivial state: g a sin γ = −μ, g a cos γ = R."""
        g = 0.75 * self.c_rhs * self.Lambda
        R = self.omega * sigma / 3.0 - 3.0 * self.c2 * a * a / 8.0 - 3.0 * self.c2 * self.Lambda**2 - self.kappa
        return np.arctan2(-self.mu / (g * a), R / (g * a))

    def jacobian(self, a, sigma):
        """Jacobian of the slow flow (a, γ) at a steady state; Cartesian linearisation at a = 0.

        ω a' = −μa − g a² sin γ,  γ' = σ − (3/ω)[3c_n2a²/8 + 3c_n2Λ² + κ + g a cos γ],
        g = 3cΛ/4.
        """
        a = float(a)
        w, mu = self.omega, self.mu
        if a == 0.0:
            nu = sigma / 3.0 - (3.0 * self.c2 * self.Lambda**2 + self.kappa) / w
            return np.array([[-mu / w, -nu], [nu, -mu / w]])
        g = 0.75 * self.c_rhs * self.Lambda
        gam = self.phase(a, sigma)
        k = 3.0 * self.c2 / 8.0
        return np.array([
            [(-mu - 2 * g * a * np.sin(gam)) / w, -g * a * a * np.cos(gam) / w],
            [-(3.0 / w) * (2 * k * a + g * np.cos(gam)), (3.0 / w) * g * a * np.sin(gam)],
        ])

    def eigenvalues(self, a, sigma):
        return np.linalg.eigvals(self.jacobian(a, sigma))

    # ------------------------------------------------------------------ sweeps
    def response_vs_Lambda(self, Lambdas, sigma) -> Branches:
        """Trivial, lower and upper amplitudes at fixed σ versus Λ (Figs. 21, 26)."""
        Lambdas = _finite_array(Lambdas, "Lambda", nonneg=True)
        return Branches.rebuilt(Lambdas, "Lambda", lambda L: subharmonic(self.model, self.mode, L, self.convention),
                                sigma)

    def response_vs(self, name, values, sigma) -> Branches:
        """Trivial, lower and upper amplitudes at fixed (σ, Λ) versus a ``Params`` field (Figs. 22, 23)."""
        return Branches.rebuilt(values, name, lambda v: subharmonic(self.model.replace(**{name: v}), self.mode,
                                                                    self.Lambda, self.convention), sigma)


def subharmonic(model: Model, mode: int = 1, Lambda: float = 1.0, convention: str = "paper") -> SubharmonicResonance:
    """Subharmonic resonance Ω = 3ω_n + σ (paper §2.3, Eqs. (59)–(63)).

    Parameters
    ----------
    model : Model
    mode : int
    Lambda : float
        Magnitude of the hard-excitation amplitude Λ_n ≥ 0.
    convention : {"paper", "derived"}
        ``"paper"``: Eqs. (62)–(63) as printed (right-hand side (9Λa/(4ω))²);
        ``"derived"``: the secular condition gives (9c_n2Λa/(4ω))².

    Raises
    ------
    ValueError
        Λ < 0 or not finite, u ≥ u_cr1, invalid mode or convention, force at a node.
    """
    mode, Lambda = _validate(model, mode, Lambda, convention)
    w, c2, kappa, mu = _modal(model, mode)
    return SubharmonicResonance(model=model, mode=mode, Lambda=Lambda, convention=convention,
                                omega=w, c2=c2, kappa=kappa, mu=mu,
                                c_rhs=c2 if convention == "derived" else 1.0)


# ====================================================================== N-mode, gyroscopic mode
def hard_response(model: Model, F, Omega):
    r"""The Ω-harmonic of every mode under the hard force, ψ ≈ P e^{iΩτ} + c.c. (complex P, shape (N,)).

    Harmonic balance of the Ω component of the full N-mode system, gyroscopic, fractional
    and cubic terms included (the N-mode form of the ``"derived"`` Λ link):

    .. math:: \big[C_1 - \Omega^2 I + i\Omega G + C_3(i\Omega)^\alpha\big]P
              + \Big(\sum_m K_{jm}(2P_j|P_m|^2 + \bar P_jP_m^2)\Big)_j = \tfrac12\bar F\,\varepsilon\phi(\xi_0),

    solved by Newton's method from the linear solution.  On one mode :math:`|P|` is the
    ``"derived"`` Λ of :func:`Lambda_from_force`.
    """
    from scipy.optimize import fsolve

    from .fractional import harmonic_factor

    F = float(_finite_array(F, "F"))
    Omega = float(_finite_array(Omega, "Omega"))
    if Omega <= 0:
        raise ValueError(f"Omega={Omega:g} is outside the valid range (0, inf)")
    N = model.n_modes
    Q = (np.diag(model.c1) - Omega**2 * np.eye(N) + 1j * Omega * np.asarray(model.gyro)
         + np.diag(model.c3) * harmonic_factor(Omega, model.params.alpha))
    f = 0.5 * F * np.asarray(model.force_shape, float)
    K = np.asarray(model.cubic)
    P_lin = np.linalg.solve(Q, f.astype(complex))

    def res(x):
        P = x[:N] + 1j * x[N:]
        r = Q @ P + cubic_harmonic(K, P) - f
        return np.r_[r.real, r.imag]

    x, info, ier, msg = fsolve(res, np.r_[P_lin.real, P_lin.imag], full_output=True, xtol=1e-13)
    if ier != 1 or np.max(np.abs(res(x))) > 1e-9 * max(1.0, np.max(np.abs(f))):
        raise ValueError(f"no harmonic-balance solution for F={F:g}, Omega={Omega:g}: {msg}")
    return x[:N] + 1j * x[N:]


def secondary_gyroscopic(model: Model, kind: str, F, sigma, mode: int = 1):
    r"""Steady amplitudes of a secondary resonance of an N-mode model on its gyroscopic mode, at fixed F̄.

    The ``"gyroscopic"`` counterpart of :func:`superharmonic` / :func:`subharmonic`: the
    coupling G at order one (the :class:`~fracpipe.resonance.GyroscopicMode` φ, frequency ω̃),
    and the hard-excitation term of *every* mode, q_0 = Aφe^{iω̃T_0} + P e^{iΩT_0} + c.c. with
    P from :func:`hard_response`.  Projected with φ^H, the secular condition is

    .. math:: 2i\omega_eA' + (d + x)A + nA^2\bar A + \begin{cases} s\,e^{i\tilde\sigma T_1}
              & \text{superharmonic, } 3\Omega = \tilde\omega + \tilde\sigma\\
              u\,\bar A^2e^{i\tilde\sigma T_1} & \text{subharmonic, } \Omega = 3\tilde\omega + \tilde\sigma\end{cases} = 0,

    with :math:`x = \phi^H X`, :math:`X_j = \sum_m K_{jm}[2\phi_j|P_m|^2 + 2\phi_m(\bar P_mP_j + P_m\bar P_j)]`,
    :math:`s = \phi^H(\sum_m K_{jm}P_jP_m^2)_j`, :math:`u = \phi^H(\sum_m K_{jm}(P_j\bar\phi_m^2 + 2\bar\phi_j\bar\phi_mP_m))_j`.
    On one mode (φ = 1, P = Λ) these are 6c_2Λ², c_2Λ³ and 3c_2Λ: Eqs. (57) and (62)
    with c_n2 on the right, i.e. the ``"derived"`` convention with the derived Λ link.

    Parameters
    ----------
    model : Model
    kind : {"super", "sub"}
    F : float
        Force amplitude F̄ (the same at every σ).
    sigma : array_like
        The book's detunings: 3Ω = ω_n + σ (super) or Ω = 3ω_n + σ (sub), ω_n = √c_n1.
    mode : int

    Returns
    -------
    list of ndarray
        For each σ the real non-negative amplitudes of the ψ_n component at ω̃ ≈ 3Ω or Ω/3,
        ascending (the subharmonic list starts with the trivial 0).
    """
    mode = model.require_mode(mode)
    model.require_subcritical()
    if kind not in ("super", "sub"):
        raise ValueError(f"kind={kind!r} is not valid: 'super' or 'sub'")
    if model.force_shape[mode - 1] == 0.0:
        raise ValueError(f"mode {mode} is not excited: xi0={model.params.xi0:g} is a node of phi_{mode}")
    g = gyroscopic_mode(model, mode)
    w_n = float(model.omega[mode - 1])
    out = []
    for s_ in np.atleast_1d(_finite_array(sigma, "sigma")):
        Omega = (w_n + s_) / 3.0 if kind == "super" else 3.0 * w_n + s_
        P, D, s_r, u_r = _gyro_terms(model, g, F, Omega)
        if kind == "super":
            core = SteadyDuffing(omega=g.omega_e, k=g.n / 8.0, kappa=D.real / 2.0, mu=D.imag / 2.0, f_unit=abs(s_r))
            out.append(core.amplitudes(3.0 * Omega - g.omega_t, 1.0))
        else:
            lo, hi = _subharmonic_x(Omega - 3.0 * g.omega_t - 3.0 * D.real / (2 * g.omega_e), 3.0 * g.n / (8 * g.omega_e),
                                    3.0 * D.imag / (2 * g.omega_e), (3.0 * abs(u_r) / (4 * g.omega_e)) ** 2)
            out.append(np.array([0.0] + [float(np.sqrt(x)) for x in (lo, hi) if np.isfinite(x)]))
    return out


def _gyro_terms(model, g, F, Omega):
    """P, d + x, s and u of :func:`secondary_gyroscopic` at (F̄, Ω)."""
    phi, pc, K = g.phi, np.conj(g.phi), np.asarray(model.cubic)
    P = hard_response(model, F, Omega)
    X = 2 * phi * (K @ np.abs(P) ** 2) + 2 * P * (K @ (phi * np.conj(P))) + 2 * np.conj(P) * (K @ (phi * P))
    return (P, g.d + g.project(X), g.project(P * (K @ P**2)), g.project(P * (K @ pc**2) + 2 * pc * (K @ (pc * P))))


def subharmonic_gyroscopic_state(model: Model, F, sigma, a, mode: int = 1):
    r"""(ψ(0), ψ̇(0)) on the nontrivial subharmonic steady state of amplitude ``a`` (from
    :func:`secondary_gyroscopic`): q_0 = Aφe^{iω̃τ} + Pe^{iΩτ} + c.c. at τ = 0, :math:`|A| = a/2`, with the
    phase of A from the steady secular condition.  A start for a run on that branch.
    """
    mode = model.require_mode(mode)
    a = float(_finite_array(a, "a", nonneg=True))
    if a == 0.0:
        raise ValueError("a=0 is the trivial state: give a nontrivial amplitude a > 0")
    g = gyroscopic_mode(model, mode)
    Omega = 3.0 * float(model.omega[mode - 1]) + float(_finite_array(sigma, "sigma"))
    P, D, _, u_r = _gyro_terms(model, g, F, Omega)
    z = (2.0 * g.omega_e * (Omega - 3.0 * g.omega_t) / 3.0 - D - g.n * a * a / 4.0) / (0.5 * u_r * a)  # e^{-3i theta}
    A = 0.5 * a * np.exp(-1j * np.angle(z) / 3.0)
    return 2.0 * np.real(A * g.phi + P), 2.0 * np.real(1j * g.omega_t * A * g.phi + 1j * Omega * P)
