"""The model: parameters (Eq. (10)), the Galerkin reduction (Eqs. (13)–(22)), the
linear analysis (§3.2), the fractional operator (Eqs. (2), (29)) and the pipe in SI units.

Modules
-------
params
    :class:`Params`, the dimensionless groups of Eq. (10), validated.
physical
    :class:`PhysicalPipe`: SI properties → :class:`Params`, and results back to Hz, m/s, m, N.
galerkin
    :class:`Model`, the N-mode Galerkin ODE and its coefficients (``Model.coefficients()``).
linear
    Eigenvalues of the linearised model, velocity sweeps, divergence and flutter thresholds.
fractional
    The Caputo derivative and its action on harmonics.
"""
from .. import _lazy

#: where each name lives, imported on first use (the fractional operator needs SciPy's
#: integrators, which the parameters and the command line do not)
_NAMES = {"Model": "galerkin", "mode_shape": "galerkin", "Params": "params",
          "critical_velocity": "params", "PhysicalPipe": "physical"}
_MODULES = ("fractional", "linear", "galerkin", "params", "physical", "modes")

__all__ = ["Params", "Model", "PhysicalPipe", "mode_shape", "critical_velocity", "linear", "fractional"]


__getattr__, __dir__ = _lazy(globals(), _NAMES, _MODULES)
