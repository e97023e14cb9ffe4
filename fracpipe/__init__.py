"""fracpipe: an executable companion to "Primary and secondary resonances in pipes
conveying fluid with the fractional viscoelastic model" (2019).

The package computes everything the book shows: the dimensionless parameters
(:class:`Params`, Eq. (10)), the Galerkin model (:class:`Model`, Eqs. (15)–(22)),
the linear analysis (:mod:`fracpipe.linear`), free vibration (:mod:`fracpipe.free`),
the primary resonance (:func:`primary`, Eqs. (23)–(47)) and a direct time
integrator (:mod:`fracpipe.simulate`).
"""
from .params import Params, critical_velocity
from .galerkin import Model, mode_shape
from .resonance import primary, PrimaryResonance, Branches, ResponseCurve, CONVENTIONS
from . import linear, fractional

__all__ = [
    "Params", "critical_velocity", "Model", "mode_shape",
    "primary", "PrimaryResonance", "Branches", "ResponseCurve", "CONVENTIONS",
    "linear", "fractional",
]
__version__ = "0.1.0"
from .secondary import (superharmonic, subharmonic, SuperharmonicResonance, SubharmonicResonance,
                        Lambda_from_force, force_from_Lambda)

__all__ += ["superharmonic", "subharmonic", "SuperharmonicResonance", "SubharmonicResonance",
            "Lambda_from_force", "force_from_Lambda"]
