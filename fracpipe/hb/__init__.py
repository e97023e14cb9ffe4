"""Harmonic balance: the exact periodic response of the N-mode Galerkin model, every branch, its stability.

``from fracpipe import hb``.  A third method beside the multiple scales (fast, first order)
and the time integration (ground truth): the periodic states of the full Galerkin ODE
(gyroscopic coupling, fractional term as (ikω)^α on harmonic k, cubic stretching, concentrated
force), with as many harmonics as the response needs, stable and unstable, through folds.

Modules, in the order they are used
-----------------------------------
residual
    :class:`HBSystem`: the residual on harmonics 0 … H of Ω/ν (alternating frequency–time for
    the cubic term), its analytic Jacobian and derivatives.
solve
    :func:`solve`: one :class:`PeriodicState` by Newton's method, H adaptive, a guess placed on a
    harmonic and the phase found by a scan.
stability
    :func:`floquet`: Floquet exponents by Hill's method with the fractional term, a certified
    verdict (True, False, or None when undetermined).
continuation
    :func:`continue_curve`: pseudo-arclength continuation in Ω, F̄ or any ``Params`` field, folds;
    :func:`states_at`: the states of a branch at one parameter value, each with its own verdict;
    :func:`grid_states`: at many, their verdicts warm-started from value to value.
curves
    :func:`frequency_branch`, :func:`force_branch` in the book's detunings for the three
    resonances (every branch crossing the window) and :func:`curve` (their ResponseCurve):
    what ``primary(m).frequency_response(..., method="hb")`` and its siblings call;
    :func:`start_state` (Newton's method, or a continuation in F̄ from a weak force),
    :func:`switch_to_subharmonic` and :func:`subharmonic_states`.

Caveat: a Caputo system has no exactly periodic solution; the harmonic balance computes the
periodic limit that the response approaches (with the steady-state derivative of Eq. (29)),
and Hill's test detects exponential instability of that limit: "stable" means that no
perturbation grows exponentially; decay may be algebraic, as the Caputo memory fades.
"""
from .continuation import Branch, continue_curve, grid_states, states_at
from .curves import (KINDS, curve, force_branch, frequency_branch, start_state,
                     subharmonic_states, switch_to_subharmonic)
from .residual import HBSystem
from .solve import PeriodicState, solve
from .stability import Floquet, floquet

__all__ = ["solve", "start_state", "PeriodicState", "continue_curve", "Branch", "states_at", "grid_states",
           "frequency_branch", "force_branch", "curve", "switch_to_subharmonic", "subharmonic_states", "floquet",
           "Floquet", "HBSystem", "KINDS"]
