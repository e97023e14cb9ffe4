r"""Superharmonic resonance 3Ω = ω_n + σ by multiple scales, Eqs. (48)–(58).

The secular terms of the cubic force with the hard excitation (:mod:`fracpipe.mms.secondary`)
give the forced Duffing slow flow of :mod:`fracpipe.mms.slowflow` with

.. math:: \kappa = \tfrac12\mathrm{Re}(d + x) + \omega_e(\tilde\omega - \omega_n),\qquad
          \mu = \tfrac12\mathrm{Im}(d + x),\qquad f = |s| ;

on one mode :math:`\kappa = \kappa_n + 3c_{n2}\Lambda^2`, μ = μ_n and f = c_n2Λ³, and the steady states

.. math:: \left[(\omega\sigma - \kappa_n - 3c_{n2}\Lambda^2)a - \tfrac38c_{n2}a^3\right]^2 + (\mu_n a)^2
          = (c_{n2}\Lambda^3)^2 ,

which is Eq. (57) multiplied by ω²: the derivation confirms the printed equation, so at a
given Λ the ``"paper"`` and ``"derived"`` conventions coincide (they differ in the Λ–F̄ link).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import checks
from ..model.galerkin import Model
from ..resonances import RESONANCES
from .secondary import SecondaryResonance
from .slowflow import DuffingFlow

__all__ = ["SuperharmonicResonance", "superharmonic"]


@dataclass(frozen=True)
class SuperharmonicResonance(SecondaryResonance):
    """Superharmonic resonance 3Ω = ω_n + σ of one mode (Eqs. (48)–(58)).

    Build it with :func:`superharmonic`.  The response is the ψ_n component at 3Ω; the
    attributes are those of :class:`~fracpipe.mms.secondary.SecondaryResonance`.
    """

    kind = "superharmonic resonance"
    #: the row of :data:`fracpipe.resonances.RESONANCES`
    resonance = RESONANCES["superharmonic"]

    flow_class = DuffingFlow

    def _drive(self, s, u):
        return np.abs(s)

    def _folds(self):
        return self.flow.frequency_folds()

    # ------------------------------------------------------------------ steady states
    def jacobian(self, a, sigma):
        """Slow-flow Jacobian at a steady state (same form as the primary resonance)."""
        return self.flow.jacobian(*self._states(a, sigma))

    def peak(self):
        """(σ, a) of the peak: a = f/μ on the backbone (c_n2Λ³/μ_n on one mode)."""
        return self.flow.peak()

    def backbone(self, a):
        """Backbone σ(a) = (κ + k a²)/ω_e: the free-oscillation frequency minus ω_n."""
        return self.flow.backbone(self._amplitude(a))


def superharmonic(model: Model, mode: int = 1, *, Lambda=None, F=None, convention=None) -> SuperharmonicResonance:
    """Superharmonic resonance 3Ω = ω_n + σ (paper §2.2, Eqs. (48)–(58)).

    Parameters
    ----------
    model : Model
    mode : int
        Resonant mode n.
    Lambda : float, optional
        Λ_n ≥ 0, the hard-excitation amplitude of mode n (Eq. (53)), held fixed along the
        curve as in the paper's figures (default 1 when ``F`` is not given).
    convention : str or Convention, optional
        ``"gyroscopic"`` (default), ``"derived"`` or ``"paper"``
        (:mod:`fracpipe.mms.conventions`).
    F : float, optional
        Hold the force amplitude F̄ fixed instead; Λ_n(σ) then follows from the
        convention's link.

    Raises
    ------
    ValueError
        As :func:`~fracpipe.mms.subharmonic.subharmonic` (an invalid excitation, model, mode
        or convention).
    """
    return SuperharmonicResonance._create(model, mode, Lambda, convention, F, True)
