r"""Subharmonic resonance Ω = 3ω_n + σ by multiple scales, Eqs. (59)–(63).

The secular terms of the cubic force with the hard excitation (:mod:`fracpipe.mms.secondary`)
give the 1:3 slow flow of :mod:`fracpipe.mms.slowflow` with κ and μ as for the superharmonic
resonance and the drive g = |u|/4 (u = 3c_n2Λ on one mode).  With X = a² the nontrivial
steady states solve

.. math:: \left(\sigma - \frac{9c_{n2}\Lambda^2}{\omega} - \frac{9c_{n2}a^2}{8\omega}
          - \frac{3\kappa}{\omega}\right)^2 + \left(\frac{3\mu}{\omega}\right)^2
          = \left(\frac{9\,c\,\Lambda a}{4\omega}\right)^2

on one mode, with c = c_n2 where the printed Eqs. (62)–(63) have c = 1 (``"paper"``).
a = 0 is always a stable steady state: its linearisation does not see the Ā²Λ term.  The
nontrivial pair exists for σ ≥ σ_min; the upper branch is stable, the lower one a saddle.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import checks
from ..model.galerkin import Model
from ..resonances import RESONANCES
from .modal import secondary_terms
from .secondary import LAMBDA_LIMIT, SecondaryResonance
from .slowflow import SubharmonicFlow, subharmonic_bound

__all__ = ["SubharmonicResonance", "subharmonic"]


@dataclass(frozen=True)
class SubharmonicResonance(SecondaryResonance):
    """Subharmonic resonance Ω = 3ω_n + σ of one mode (Eqs. (59)–(63)).

    Build it with :func:`subharmonic`.  The response is the ψ_n component at Ω/3; the
    attributes are those of :class:`~fracpipe.mms.secondary.SecondaryResonance`.
    """

    kind = "subharmonic resonance"
    #: the row of :data:`fracpipe.resonances.RESONANCES`
    resonance = RESONANCES["subharmonic"]

    flow_class = SubharmonicFlow

    def _drive(self, s, u):
        c2 = float(self.model.c2[self.mode - 1])
        return np.abs(self.convention.subharmonic_drive(u, c2)) / 4.0

    # ------------------------------------------------------------------ steady states
    def stability(self, sigma):
        """Stability flags in the order of :meth:`amplitudes` (from the Jacobian eigenvalues)."""
        return np.array([bool(np.max(self.eigenvalues(a, sigma).real) < 0) for a in self.amplitudes(sigma)])

    def phase(self, a, sigma):
        """Steady γ of a nontrivial state (g a sin γ = −μ, g a cos γ = ωσ/3 − κ − ka²)."""
        return self.flow.phase(*self._states(a, sigma, lo_open=True))

    def jacobian(self, a, sigma):
        """Jacobian of the slow flow (a, γ) at a steady state; Cartesian linearisation at a = 0."""
        return self.flow.jacobian(self._amplitude(a, scalar=True), self._sigma(sigma))

    # ------------------------------------------------------------------ existence
    def existence_sigma(self):
        """(σ_min, σ_max) of the nontrivial response; σ_max = inf (hardening)."""
        return self.flow.existence_sigma()

    def existence_point(self):
        """(σ_min, a) where the two nontrivial branches are born (the fold of the curve)."""
        return self.flow.existence_point()

    def _folds(self):
        s, a = self.existence_point()
        return (np.array([s]), np.array([a])) if np.isfinite(s) else (np.zeros(0), np.zeros(0))

    def _exists(self, sigma, Lambda):
        """s − s* at fixed σ for an array of Λ (≥ 0 where the nontrivial response exists)."""
        kappa, mu, g = self._coefficients(np.full_like(Lambda, sigma), Lambda=Lambda)
        return sigma - subharmonic_bound(self.omega, self.k, kappa, mu, g)

    def existence_Lambda(self, sigma, Lambda_max=None):
        """Intervals of Λ ≥ 0 where the nontrivial response exists at fixed σ.

        Found by scanning Λ up to ``Lambda_max`` (default: where the stiffness shift of the
        hard excitation reaches ten times ω_n², far beyond the expansion's validity) and
        refining each crossing by Brent's method; an interval still open there is reported
        as reaching infinity.

        Returns
        -------
        list of (float, float)
        """
        from scipy.optimize import brentq      # here: a command refused for its input needs no SciPy
        sigma = self._sigma(sigma)
        if Lambda_max is None:
            Lambda_max = self.omega * np.sqrt(10.0 / max(self.reduction.n, 1e-300)) * np.sqrt(3.0)
        Lambda_max = checks.real(Lambda_max, "Lambda_max", 0.0, LAMBDA_LIMIT, lo_open=True)
        L = np.concatenate([np.geomspace(1e-6 * Lambda_max, Lambda_max, 1200)])
        e = self._exists(sigma, L)
        e = np.where(np.isfinite(e), e, -np.inf)
        inside = e >= 0
        out = []
        edges = np.flatnonzero(np.diff(inside.astype(int)))

        def root(i):
            return brentq(lambda x: float(self._exists(sigma, np.array([x]))[0]), L[i], L[i + 1],
                          xtol=1e-14, rtol=1e-13)

        lo = 0.0 if inside[0] else None
        for i in edges:
            if not inside[i]:
                lo = root(i)
            else:
                out.append((float(lo), float(root(i))))
                lo = None
        if lo is not None:
            out.append((float(lo), float("inf")))
        return out

    # ------------------------------------------------------------------ a start on the branch
    def initial_state(self, sigma, a):
        r"""(ψ(0), ψ̇(0)) on the nontrivial steady state of amplitude ``a`` at σ, for a time integration:
        q = Aφe^{iΩτ/3} + Pe^{iΩτ} + c.c. at τ = 0, |A| = a/2, with the phase of A from the steady
        secular condition.
        """
        sigma = self._sigma(sigma)
        a = self._amplitude(a, lo_open=True, scalar=True)
        red = self.reduction
        h = self._hard(np.array([sigma]))
        P = h.P[0] * (h.F[0] / h.c[0])     # the response to the real force F̄ cos Ωτ that a simulation applies
        x, _, u = secondary_terms(red, self.model.stretching, P[None])
        D = red.d + x[0]
        c2 = float(self.model.c2[self.mode - 1])
        u = self.convention.subharmonic_drive(u[0], c2)
        W = float(self.Omega(sigma))
        z = (2.0 * red.omega_e * (W - 3.0 * red.omega_t) / 3.0 - D - red.n * a * a / 4.0) / (0.5 * u * a)
        A = 0.5 * a * np.exp(-1j * np.angle(z) / 3.0)
        return 2.0 * np.real(A * red.phi + P), 2.0 * np.real(1j * (W / 3.0) * A * red.phi + 1j * W * P)


def subharmonic(model: Model, mode: int = 1, *, Lambda=None, F=None, convention=None) -> SubharmonicResonance:
    """Subharmonic resonance Ω = 3ω_n + σ (paper §2.3, Eqs. (59)–(63)).

    Parameters
    ----------
    model : Model
    mode : int
    Lambda : float, optional
        Λ_n ≥ 0 held fixed along the curve (default 1 when ``F`` is not given).
    convention : str or Convention, optional
        ``"gyroscopic"`` (default), ``"derived"`` or ``"paper"`` (Eqs. (62)–(63) as printed).
    F : float, optional
        Hold the force amplitude F̄ fixed instead.

    Raises
    ------
    ValueError
        Λ or F̄ negative or not finite, both given, u ≥ u_cr1, invalid mode or convention,
        an overdamped mode, or a force at a node of the mode.
    """
    return SubharmonicResonance._create(model, mode, Lambda, convention, F, True)
