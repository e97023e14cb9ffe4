r"""Free vibration by multiple scales (paper §3.1, Fig. 2).

Without forcing, the modulation equations of one mode (Eqs. (39)–(40) with
f_n = 0 and the other mode at rest) are

.. math:: \omega a' = -\mu a,\qquad \omega a\theta' = \kappa a + k a^3 ,

so the amplitude decays exponentially at the rate
:math:`\nu = \mu/\omega = \tfrac12 c_{n3}\,\omega_n^{\alpha-1}\sin(\alpha\pi/2)` and the
frequency is :math:`\omega_n + (\kappa + k a^2)/\omega_n`, with
:math:`k, \kappa, \mu` as in :mod:`fracpipe.mms.primary` (on the mode the convention selects).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import checks
from ..model.galerkin import Model
from .conventions import resolve

__all__ = ["FreeDecay", "free_decay"]


@dataclass(frozen=True)
class FreeDecay:
    """MMS free decay of one mode: a(τ) = a0 exp(−ν τ).

    Attributes
    ----------
    a0 : float
        Initial amplitude.
    nu : float
        Decay rate ν = μ/ω_n.
    omega : float
        Linear frequency ω_n = √c_n1.
    kappa, k : float
        Fractional-stiffness and cubic frequency corrections (see module docstring).
    """

    a0: float
    nu: float
    omega: float
    kappa: float
    k: float

    def amplitude(self, tau):
        """Envelope a(τ) = a0 e^{−ντ}."""
        return self.a0 * np.exp(-self.nu * np.asarray(tau, dtype=float))

    def frequency(self, tau):
        """Instantaneous frequency ω_n + (κ + k a(τ)²)/ω_n."""
        a = self.amplitude(tau)
        return self.omega + (self.kappa + self.k * a * a) / self.omega

    def phase(self, tau):
        """Phase θ(τ) − ω_nτ = ∫(κ + k a²)/ω dτ (θ(0) = 0)."""
        tau = np.asarray(tau, dtype=float)
        lin = self.kappa * tau / self.omega
        if self.nu == 0:
            return lin + self.k * self.a0**2 * tau / self.omega
        return lin + self.k * self.a0**2 * (1 - np.exp(-2 * self.nu * tau)) / (2 * self.nu * self.omega)

    def displacement(self, tau):
        """First-order MMS displacement ψ_n(τ) ≈ a(τ) cos(ω_nτ + θ(τ))."""
        tau = np.asarray(tau, dtype=float)
        return self.amplitude(tau) * np.cos(self.omega * tau + self.phase(tau))


def free_decay(model: Model, a0: float = 1.0, mode: int = 1, convention=None) -> FreeDecay:
    """MMS free vibration of ``mode`` started at amplitude ``a0`` (Fig. 2).

    ``convention`` selects the mode the analysis works on (:mod:`fracpipe.mms.conventions`):
    the gyroscopic mode (default) or the own mode; on a one-mode model they coincide.

    Raises
    ------
    ValueError
        If u ≥ u_cr1, the mode or convention is invalid, or a0 is negative or not finite.
    """
    conv = resolve(convention)
    checks.instance(model, "model", Model, "a fracpipe.Model")
    if not conv.gyroscopic:
        model.require_pinned(f"convention={conv.name!r}")
    mode = model.require_mode(mode)
    model.require_subcritical()
    a0 = checks.real(a0, "a0", 0.0)
    red = conv.reduction(model, mode)
    kappa, mu = red.d.real / 2.0, red.d.imag / 2.0
    return FreeDecay(a0=a0, nu=mu / red.omega_e, omega=red.omega_t, kappa=kappa * red.omega_t / red.omega_e,
                     k=red.n / 8.0 * red.omega_t / red.omega_e)
