r"""A pipe in SI units, and the way between it and the dimensionless model.

The scaling is the one under which Eq. (9) becomes Eq. (11) term by term (the
chapter "Governing equation" checks it with sympy; the printed time scale of
Eq. (10) does not give Eq. (11)):

.. math::

   \xi = x/L,\quad \lambda = w/L,\quad \tau = t/t_0,\quad t_0 = L\sqrt{M/T},\quad
   u = U\sqrt{M/T},\quad \beta = \frac{M}{M+m},\quad \gamma = \frac{EI}{TL^2},\quad
   \varepsilon\chi = \frac{EA}{T},\quad \eta = \frac{E^*I}{TL^2}\,t_0^{-\alpha},\quad
   \varepsilon\bar F = \frac{\beta F_0}{T},

where F_0 is the amplitude of the concentrated force [N] and η̄ = η/ε.  Back to SI:
a dimensionless frequency Ω is Ω/(2π t_0) Hz, a flow velocity u is u√(T/M) m/s, and a
modal amplitude a of ψ_n is a displacement L·a·|φ_n(ξ)| m at ξ.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .. import checks
from .galerkin import Model, mode_shape
from .modes import check_supports, shape
from .params import Params, checked_init

__all__ = ["PhysicalPipe"]


#: derived parameter -> (its formula, the SI inputs it comes from), for messages
_DERIVED = {
    "gamma": ("E I/(T L^2)", ("E", "I", "T", "L")),
    "chi": ("E A/(eps T)", ("E", "A", "eps", "T")),
    "eta_bar": ("E* I/(T L^2) (time scale)^-alpha / eps", ("E_star", "I", "T", "L", "M", "eps")),
    "beta": ("M/(M + m)", ("M", "m")),
    "u": ("U sqrt(M/T)", ("U", "M", "T")),
}

def _peak(mode, supports):
    """max |φ_mode(ξ)| over [0, 1]: a grid, then Newton's method on φ' = 0 at the best node."""
    xi = np.linspace(0.0, 1.0, 64 * mode + 1)
    x = float(xi[np.argmax(np.abs(shape(mode, xi, 0, supports)))])
    for _ in range(8):
        x = min(max(x - shape(mode, x, 1, supports) / shape(mode, x, 2, supports), 0.0), 1.0)
    return float(abs(shape(mode, x, 0, supports)))


@dataclass(frozen=True)
class PhysicalPipe:
    """Physical properties of a pipe conveying fluid, SI units, and its supports.

    Attributes
    ----------
    E : float
        Young's modulus [Pa] (> 0).
    E_star : float
        Fractional Kelvin–Voigt coefficient [Pa·s^α] (≥ 0).
    alpha : float
        Caputo order, 0 < α ≤ 1.
    I, A : float
        Second moment of area [m⁴] and area [m²] of the wall (> 0).
    L : float
        Span [m] (> 0).
    M, m : float
        Fluid and pipe mass per unit length [kg/m] (> 0).
    U : float
        Flow speed [m/s] (≥ 0).
    T : float
        Axial tension [N] (> 0).
    eps, xi0 : float
        The bookkeeping ε and the force position ξ0 (as in :class:`Params`).
    supports : str
        The end conditions, x = 0 first: ``"pinned-pinned"`` (the paper's, default),
        ``"clamped-pinned"`` or ``"clamped-clamped"``.  The dimensionless :attr:`params` do not
        depend on them; :meth:`model`, :meth:`critical_speeds` and the displacements do.

    Examples
    --------
    >>> pipe = PhysicalPipe(E=9e8, E_star=2e6, alpha=0.3, I=3.0e-8, A=2.5e-4, L=2.0,
    ...                     M=0.52, m=0.24, U=1.5, T=300.0)
    >>> round(pipe.params.beta, 4)
    0.6842
    """

    E: float
    E_star: float
    alpha: float
    I: float
    A: float
    L: float
    M: float
    m: float
    U: float
    T: float
    eps: float = 0.005
    xi0: float = 0.5
    supports: str = "pinned-pinned"

    def __post_init__(self):
        check_supports(self.supports)
        pos = dict(lo=0.0, lo_open=True)
        spec = {"E": pos, "I": pos, "A": pos, "L": pos, "M": pos, "m": pos,
                "T": dict(lo=0.0, lo_open=True, hint=" (the scaling of Eq. (10) divides by the tension)"),
                "E_star": dict(lo=0.0), "U": dict(lo=0.0),
                "alpha": dict(lo=0.0, hi=1.0, lo_open=True), "eps": pos,
                "xi0": dict(lo=0.0, hi=1.0, lo_open=True, hi_open=True)}
        for name, kw in spec.items():
            object.__setattr__(self, name, checks.real(getattr(self, name), name, **kw))

    # ------------------------------------------------------------------ scales
    @property
    def time_scale(self) -> float:
        """t_0 = L√(M/T) [s]: τ = t/t_0."""
        return self.L * np.sqrt(self.M / self.T)

    @property
    def speed_scale(self) -> float:
        """√(T/M) [m/s]: U = u·√(T/M)."""
        return float(np.sqrt(self.T / self.M))

    @property
    def params(self) -> Params:
        """The dimensionless :class:`Params` (Eq. (10) with the corrected time scale)."""
        # in NumPy's floats: a product that overflows is inf and a quotient by one that underflows
        # is inf or NaN (where Python's floats raise), which Params refuses, naming the SI values
        E, E_star, I, A, L, M, m, U, T, eps, alpha, t0, c0 = map(np.float64, (
            self.E, self.E_star, self.I, self.A, self.L, self.M, self.m, self.U, self.T, self.eps, self.alpha,
            self.time_scale, self.speed_scale))
        with np.errstate(all="ignore"):
            beta = M / (M + m)
            gamma = E * I / (T * L**2)
            eta = E_star * I / (T * L**2) * t0 ** (-alpha)
            derived = dict(gamma=gamma, chi=E * A / (eps * T), eta_bar=eta / eps, beta=beta, u=U / c0)
        derived = {k: float(v) for k, v in derived.items()}
        try:
            return Params(eps=self.eps, alpha=self.alpha, xi0=self.xi0, **derived)
        except ValueError:
            # name what the user gave, not the derived parameter (e.g. T, not gamma)
            for name, (formula, given) in _DERIVED.items():
                try:
                    Params(**{name: derived[name]})
                except ValueError as e:
                    values = ", ".join(f"{g}={checks.show(getattr(self, g))}" for g in given)
                    raise ValueError(f"{values} give the dimensionless {name} = {formula} = {derived[name]:.4g}, "
                                     f"which is not valid ({e}): change these SI values") from None
            raise

    def model(self, n_modes: int = 2):
        """The :class:`~fracpipe.model.galerkin.Model` of this pipe with ``n_modes`` modes."""
        return Model(self.params, n_modes=n_modes, supports=self.supports)

    def replace(self, **changes) -> "PhysicalPipe":
        """A copy with some properties changed (validated again; an unknown name is a ValueError
        listing them, :func:`~fracpipe.model.params.checked_init`)."""
        return dataclasses.replace(self, **changes)

    # ------------------------------------------------------------------ SI <-> dimensionless
    def hertz(self, Omega):
        """Dimensionless angular frequency Ω → frequency in Hz, Ω/(2π t_0)."""
        return checks.real_array(Omega, "Omega") / (2.0 * np.pi * self.time_scale)

    def Omega(self, hertz):
        """Frequency in Hz → dimensionless angular frequency Ω = 2π f t_0."""
        return checks.real_array(hertz, "hertz") * 2.0 * np.pi * self.time_scale

    def flow_speed(self, u):
        """Dimensionless u → flow speed in m/s."""
        return checks.real_array(u, "u") * self.speed_scale

    def critical_speeds(self, n_modes: int = 2):
        """Divergence flow speeds of modes 1 … n_modes [m/s], from a Galerkin model of n_modes + 8
        modes (exact on pinned ends; clamped: converged to better than 1e-5)."""
        n_modes = checks.integer(n_modes, "n_modes", 1, 56)
        return self.model(n_modes + 8).critical_velocities[:n_modes] * self.speed_scale

    def amplitude_scale(self, mode: int = 1, xi=None) -> float:
        """Metres of transverse displacement at ξ per unit modal amplitude of ψ_mode: L·|φ_n(ξ)|.

        ``xi=None`` takes the largest |φ_n| over the span (an antinode: √2 on pinned ends).
        """
        mode = checks.integer(mode, "mode", 1, 10_000)
        if xi is None:
            if self.supports == "pinned-pinned":
                return float(self.L * np.sqrt(2.0))
            return float(self.L * _peak(mode, self.supports))
        xi = checks.real(xi, "xi", 0.0, 1.0)
        return float(self.L * abs(mode_shape(mode, xi, 0, self.supports)))

    def displacement(self, a, mode: int = 1, xi=None):
        """Modal amplitude a of ψ_mode → transverse displacement amplitude [m] at ξ (default an antinode)."""
        return checks.real_array(a, "a", 0.0) * self.amplitude_scale(mode, xi)

    def force_newton(self, F_bar):
        """The paper's F̄ → force amplitude F_0 [N]: F_0 = ε F̄ T/β."""
        F_bar = checks.real_array(F_bar, "F_bar")
        return self.eps * F_bar * self.T / self.params.beta

    def F_bar(self, force):
        """Force amplitude F_0 [N] → the paper's F̄ = β F_0/(ε T)."""
        force = checks.real_array(force, "force")
        return self.params.beta * force / (self.eps * self.T)

    def curve(self, curve, resonance, xi=None):
        """A :class:`~fracpipe.curves.ResponseCurve` or :class:`~fracpipe.curves.Branches` of
        ``resonance`` in SI units: frequency [Hz] against displacement amplitude [m].

        Only a curve versus the detuning σ can be converted (its x is mapped through
        ``resonance.Omega``); the amplitude is the displacement at ``xi`` (default an antinode).
        """
        from ..curves import Branches, ResponseCurve
        from ..mms.analysis import ResonanceAnalysis
        checks.instance(curve, "curve", (ResponseCurve, Branches), "a fracpipe ResponseCurve or Branches")
        checks.instance(resonance, "resonance", ResonanceAnalysis,
                        "a resonance analysis (fracpipe.primary, superharmonic or subharmonic)")
        if curve.name != "sigma":
            raise ValueError(f"curve.name={curve.name!r}: only a curve versus sigma has a frequency axis")
        scale = self.amplitude_scale(resonance.mode, xi)
        if scale == 0.0:
            raise ValueError(f"xi={checks.show(xi)} is a node of mode {resonance.mode} on {self.supports} ends: "
                             f"its displacement is zero there; choose a point where the mode moves")
        return curve.converted(lambda s: self.hertz(resonance.Omega(s)), scale,
                               name="frequency_Hz", a_name="displacement_m")


checked_init(PhysicalPipe, "property of PhysicalPipe")
