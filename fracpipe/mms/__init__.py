"""The perturbation analyses: first-order multiple scales with the fractional derivative.

Modules, in the order an analysis uses them
-------------------------------------------
conventions
    The policy: ``"gyroscopic"`` (default), ``"derived"``, ``"paper"``; one object each.
modal
    The mode an analysis works on (own or gyroscopic) and the hard-excitation harmonic balance.
slowflow
    The forced-Duffing and 1:3 slow flows: steady states, stability, curves through folds.
validity
    :class:`ValidityWarning` where the first-order ordering is strained.
primary, secondary, superharmonic, subharmonic
    The three resonances (Eqs. (23)–(63)) and the Λ–F̄ link.
free
    Free vibration (Fig. 2).
symbolic
    The symbolic engine: the derivation itself, and the audit of the printed equations.
"""
import sys
import types

from .. import _lazy

#: where each name lives, imported on first use: the command line needs the conventions only,
#: not SciPy's root finders or the compiled kernels of the slow flows
_NAMES = {"CONVENTIONS": "conventions", "DEFAULT": "conventions", "Convention": "conventions",
          "resolve": "conventions", "FreeDecay": "free", "free_decay": "free",
          "PrimaryResonance": "primary", "primary": "primary", "Lambda_from_force": "secondary",
          "force_from_Lambda": "secondary", "SubharmonicResonance": "subharmonic",
          "subharmonic": "subharmonic", "SuperharmonicResonance": "superharmonic",
          "superharmonic": "superharmonic", "ValidityWarning": "validity"}

__all__ = ["primary", "superharmonic", "subharmonic", "free_decay", "force_from_Lambda", "Lambda_from_force",
           "PrimaryResonance", "SuperharmonicResonance", "SubharmonicResonance", "FreeDecay",
           "Convention", "CONVENTIONS", "DEFAULT", "resolve", "ValidityWarning"]


__getattr__, __dir__ = _lazy(globals(), _NAMES)


class _Package(types.ModuleType):
    """``fracpipe.mms.primary`` (and ``superharmonic``, ``subharmonic``) is the analysis, as it
    was when this package imported everything at once, although its module has the same name:
    the import system binds a submodule to its package when it is first imported, and that
    binding is declined here (the module stays in ``sys.modules``)."""

    def __setattr__(self, name, value):
        if isinstance(value, types.ModuleType) and name in _NAMES and name == _NAMES[name]:
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
