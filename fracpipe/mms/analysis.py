"""What the three multiple-scales analyses share, whatever the resonance.

:class:`ResonanceAnalysis` is the common base of
:class:`~fracpipe.mms.primary.PrimaryResonance` and
:class:`~fracpipe.mms.secondary.SecondaryResonance`: the validated construction (model, mode,
convention), the name used in messages, the detuning's range and the forcing frequency Ω(σ)
from the row of :data:`fracpipe.resonances.RESONANCES`, and the slow flow's eigenvalues.
"""
from __future__ import annotations

import numpy as np

from .. import checks
from ..model.galerkin import Model
from .conventions import resolve
from .validity import Where, nonlinear_shift

__all__ = ["ResonanceAnalysis", "validated", "SIGMA_LIMIT", "A_LIMIT"]

#: The largest detuning and amplitude accepted: the slow flows' products (a⁶, σ²a², the
#: hard response at Ω(σ)) stay in the float range
SIGMA_LIMIT = 1e50
A_LIMIT = 1e50


def validated(model, mode, convention):
    """(convention, mode) after the checks every analysis makes: a Model below divergence, an
    excited mode, a known convention."""
    checks.instance(model, "model", Model, "a fracpipe.Model")
    conv = resolve(convention)
    if not conv.gyroscopic:      # "paper" and "derived" drop G on the sine modes
        model.require_pinned(f"convention={conv.name!r}")
    mode = model.require_excited(mode)
    model.require_subcritical()
    return conv, mode


class ResonanceAnalysis:
    """Mixin of the analyses; they define ``model``, ``mode``, ``convention``, ``reduction``,
    ``omega``, ``k``, ``kind`` and ``resonance`` (the table's row)."""

    @property
    def where(self) -> Where:
        """The analysis's name in messages and warnings, with its convention attached."""
        return Where(f"{self.kind} of mode {self.mode} ({self.convention.name})", self.convention.name)

    @property
    def sigma_min(self) -> float:
        """The detuning at which Ω = 0."""
        return self.resonance.sigma_min(self.reduction.omega_n)

    def Omega(self, sigma):
        """The forcing frequency at detuning σ (the resonance table's Ω(σ): Ω = ω_n + σ,
        3Ω = ω_n + σ or Ω = 3ω_n + σ)."""
        return self.resonance.Omega(self._sigma(sigma, array=True), self.reduction.omega_n)

    def _sigma(self, sigma, array=False):
        lo = self.sigma_min

        def hint():                        # the message's text, made only when it is raised
            return (f" (Omega must be positive: sigma > {lo:.6g}, omega_{self.mode} = "
                    f"{self.reduction.omega_n:.6g}; beyond {SIGMA_LIMIT:g} the float range ends)")
        if array:
            return checks.real_array(sigma, "sigma", lo, SIGMA_LIMIT, lo_open=True, hint=hint)
        return checks.real(sigma, "sigma", lo, SIGMA_LIMIT, lo_open=True, hint=hint)

    def _amplitude(self, a, lo_open=False, scalar=False):
        """Validated amplitude(s) a of the resonant component, 0 ≤ a ≤ A_LIMIT."""
        hint = " (the slow flow's products leave the float range beyond)"
        if scalar:
            return checks.real(a, "a", 0.0, A_LIMIT, lo_open=lo_open, hint=hint)
        return checks.real_array(a, "a", 0.0, A_LIMIT, lo_open=lo_open, hint=hint)

    def _states(self, a, sigma, lo_open=False):
        """Validated amplitude(s) a and detuning(s) σ of steady states, broadcast to one shape."""
        return checks.broadcast(a=self._amplitude(a, lo_open=lo_open), sigma=self._sigma(sigma, array=True))

    def nonlinear_shift(self, a):
        """The relative nonlinear frequency shift k a²/ω_e² at amplitude(s) ``a``: the number the
        first-order expansion assumes small (a ValidityWarning above ``validity.LIMIT``)."""
        return nonlinear_shift(self.k, self.omega, self._amplitude(a))

    def eigenvalues(self, a, sigma):
        """Eigenvalues of :meth:`jacobian`; all real parts < 0 means stable."""
        return np.linalg.eigvals(self.jacobian(a, sigma))

    def _param(self, name):
        """``name`` if it is a field of the model's ``Params`` (a ``response_vs`` sweep)."""
        fields = list(self.model.params.to_dict())
        if not isinstance(name, str) or name not in fields:
            raise ValueError(f"name={checks.show(name)} is not a parameter: choose among {', '.join(fields)}")
        return name
