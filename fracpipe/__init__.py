"""fracpipe: an executable companion to "Primary and secondary resonances in pipes
conveying fluid with the fractional viscoelastic model" (2019).

The parts, in the order a computation goes through them
--------------------------------------------------------
:mod:`fracpipe.model`
    The model: :class:`Params` (Eq. (10)), :class:`PhysicalPipe` (a pipe in SI units and
    the way back), :class:`Model` (the Galerkin ODE, Eqs. (13)–(22)), ``linear`` (§3.2)
    and ``fractional`` (Eqs. (2), (29)).
:mod:`fracpipe.mms`
    The perturbation analyses by multiple scales: :func:`primary`, :func:`superharmonic`,
    :func:`subharmonic`, :func:`free_decay`, the Λ–F̄ link, the conventions
    (:data:`CONVENTIONS`, default ``"gyroscopic"``), :class:`ValidityWarning` and the
    symbolic engine (``fracpipe.mms.symbolic``).
:mod:`fracpipe.resonances`
    The table of the three resonances (p:q, period, resonant harmonic, Ω(σ) and σ(Ω)) that
    every method reads.
:mod:`fracpipe.hb`
    Harmonic balance: the exact periodic response of the N-mode model, every branch and
    its certified stability.
:mod:`fracpipe.simulate`
    Time integration (:func:`integrate`), steady states and sweeps: the ground truth.
:mod:`fracpipe.methods`
    One resonance, three methods: ``.frequency_response(..., method="mms" | "hb" |
    "simulate")`` and ``.force_response`` on every resonance object, with the same columns.
:mod:`fracpipe.compare`
    The methods side by side: one method's error along another's curve, states checked by
    time integration, the exact subharmonic states at a point of a multiple-scales analysis.
:mod:`fracpipe.convergence`
    How many modes? The nonlinear response of the N-mode model by harmonic balance for
    N = 1 … 8 (:func:`~fracpipe.convergence.modes_table`), one entry confirmed by time
    integration.
:mod:`fracpipe.curves`
    What every analysis returns: :class:`Branches` and :class:`ResponseCurve`, with
    stability and a CSV writer.
:mod:`fracpipe.maps`
    Maps over two parameters (numbers of stable states, existence regions) and parallel
    sweeps with any ``concurrent.futures.Executor``.
:mod:`fracpipe.figures`
    The reproduction of the paper: :func:`fracpipe.figures.paper_figure`, the conclusions,
    the plot style.
:mod:`fracpipe.cli`
    The command line, ``python -m fracpipe``.
:mod:`fracpipe.checks`
    The input checks every part shares.
:mod:`fracpipe.output`
    Files written whole or not at all, and the output-path policy.
"""
from . import checks

#: where each public name lives; it is imported on first use (``from fracpipe import Model``
#: or ``fracpipe.Model``), so ``import fracpipe`` and the command line start without SciPy's
#: integrators or numba until a computation needs them
_NAMES = {
    "Params": "model", "PhysicalPipe": "model", "Model": "model", "mode_shape": "model",
    "critical_velocity": "model", "linear": "model", "fractional": "model",
    "primary": "mms", "superharmonic": "mms", "subharmonic": "mms", "free_decay": "mms",
    "force_from_Lambda": "mms", "Lambda_from_force": "mms", "PrimaryResonance": "mms",
    "SuperharmonicResonance": "mms", "SubharmonicResonance": "mms", "CONVENTIONS": "mms",
    "DEFAULT": "mms", "Convention": "mms", "ValidityWarning": "mms",
    "integrate": "simulate", "IntegrationResult": "simulate", "IntegrationError": "simulate",
    "Branches": "curves", "ResponseCurve": "curves",
}

__all__ = [
    "Params", "PhysicalPipe", "Model", "mode_shape", "critical_velocity", "linear", "fractional",
    "primary", "superharmonic", "subharmonic", "free_decay", "force_from_Lambda", "Lambda_from_force",
    "PrimaryResonance", "SuperharmonicResonance", "SubharmonicResonance",
    "CONVENTIONS", "DEFAULT", "Convention", "ValidityWarning",
    "integrate", "IntegrationResult", "IntegrationError",
    "Branches", "ResponseCurve", "checks",
]
__version__ = "0.2.0"

_LAZY = ("figures", "hb", "maps", "cli", "mms", "model", "simulate", "curves", "methods", "resonances", "compare",
         "convergence", "output")


def _lazy(namespace, names, modules=()):
    """``(__getattr__, __dir__)`` for a package whose public ``names`` (name → submodule) and
    ``modules`` load on first use; a name, once loaded, is kept in ``namespace``."""
    import importlib
    package = namespace["__name__"]

    def __getattr__(name):
        if name in names:
            value = getattr(importlib.import_module(f".{names[name]}", package), name)
            namespace[name] = value
            return value
        if name in modules:
            return importlib.import_module(f".{name}", package)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():
        return sorted(set(namespace) | set(names) | set(modules))

    return __getattr__, __dir__


# every part loads on first use (matplotlib for figures)
__getattr__, __dir__ = _lazy(globals(), _NAMES, _LAZY)
