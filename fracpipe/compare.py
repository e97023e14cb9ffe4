"""Comparing the methods: one method's error along another's curve, and states checked by time integration.

The chapters that set multiple scales, harmonic balance and time integration side by side use
these two helpers, so that the comparison is written once:

* :func:`error_along` — the relative error of a set of steady states (a
  :class:`~fracpipe.curves.Branches`, e.g. the MMS at the curve's detunings) against a curve
  (e.g. the exact HB one), each point compared with the state of the same stability nearest to it;
* :func:`peak_of` — the peak of a harmonic-balance curve, located between its points;
* :func:`on_grid` — the states of a harmonic-balance curve at fixed abscissae (every crossing,
  each solved there), so that statistics over a curve do not depend on the continuation's steps;
* :func:`check_by_simulation` — time integrations started on states of a harmonic-balance
  curve: a stable state must stay (within ``tol``), an unstable one must leave (by more than
  ``leave``);
* :func:`subharmonic_hb_states` — the exact states at one point of a multiple-scales 1:3
  analysis, found by switching from the harmonic state with Ω/3 amplitudes around the
  multiple-scales ones (what the maps and the HB chapter count and compare).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import checks
from .curves import Branches, ResponseCurve

__all__ = ["error_along", "peak_of", "on_grid", "check_by_simulation", "Check", "subharmonic_hb_states", "SUB_FACTORS"]

#: Ω/3 amplitudes tried around each multiple-scales amplitude (relative): the exact branches sit
#: some per cent away at large amplitude, and a start exactly on the MMS upper state can land on
#: the exact saddle, which lies near it
SUB_FACTORS = (1.0, 1.12, 1.3)


def error_along(curve: ResponseCurve, branches: Branches, skip=0) -> np.ndarray:
    """The relative error abs(a_branch/a_curve − 1) at each point of ``curve``, against the state of ``branches`` (at
    the same abscissae) that has the point's stability and is nearest to it; NaN where there
    is none.  ``skip`` leaves out the first columns of ``branches`` (e.g. the subharmonic's
    trivial state)."""
    checks.instance(curve, "curve", ResponseCurve, "a fracpipe.ResponseCurve")
    checks.instance(branches, "branches", Branches, "a fracpipe.Branches")
    if branches.a.shape[0] != curve.x.size:
        raise ValueError(f"branches must be computed at the curve's {curve.x.size} abscissae, got "
                         f"{branches.a.shape[0]}")
    skip = checks.integer(skip, "skip", 0, branches.a.shape[1])
    a, st = branches.a[:, skip:], branches.stable[:, skip:]
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.abs(a / curve.a[:, None] - 1.0)
    d = np.where((st == curve.stable[:, None]) & np.isfinite(a), d, np.inf)
    out = np.min(d, axis=1) if d.shape[1] else np.full(curve.x.size, np.inf)
    return np.where(np.isfinite(out), out, np.nan)


@dataclass(frozen=True)
class Check:
    """One state of a curve checked by time integration."""

    x: float
    a: float
    stable: bool
    a_sim: float
    deviation: float
    confirmed: bool


def _hb_curve(curve):
    """(resonance, ω_n, mode) of a harmonic-balance curve: its abscissa σ ↔ Ω (Resonance.Omega)
    and the mode whose amplitude it draws."""
    if not isinstance(curve, ResponseCurve) or curve.resonance is None or curve.source is None \
            or not hasattr(curve.source, "states") or getattr(curve.source, "param", None) != "Omega" \
            or not curve.source.states:
        raise ValueError(f"curve must be a harmonic-balance curve from a resonance's "
                         f"frequency_response(..., method='hb'), got {type(curve).__name__}")
    r = curve.resonance
    first = curve.source.states[0]
    omega_n = (r.fast * first.Omega - float(curve.x[0])) / r.scale
    mode = 1 + int(np.argmin([abs(first.amplitude(m, r.harmonic) - curve.a[0])
                              for m in range(1, first.model.n_modes + 1)]))
    return r, omega_n, mode


def peak_of(curve: ResponseCurve):
    """(σ, a, state) at the largest amplitude of a harmonic-balance curve, located between the
    continuation's points (:meth:`fracpipe.hb.Branch.peak`), so that it does not depend on where
    the continuation stepped (``curve.peak`` is the largest of the points)."""
    r, omega_n, mode = _hb_curve(curve)
    st = curve.source.peak(mode, r.harmonic)
    return float(r.sigma(st.Omega, omega_n)), float(st.amplitude(mode, r.harmonic)), st


def on_grid(curve: ResponseCurve, grid) -> ResponseCurve:
    """The states of a harmonic-balance curve at fixed abscissae: every crossing of its branch at
    each value of ``grid``, solved there with its own certified verdict
    (:func:`fracpipe.hb.states_at`); a crossing that cannot be solved or certified is left out.

    Statistics over the points of a continuation (a median error, a largest value) depend on
    where it stepped, which rounding can change from one machine to another; over these they
    depend on the branch and the grid only.  Where only these states count, the curve can be
    traced without verdicts (``frequency_response(..., method="hb", stability=False)``): the
    states here are certified all the same (:func:`fracpipe.hb.grid_states`).

    Returns
    -------
    ResponseCurve
        x (each grid value once per crossing, in the grid's order), a, stable; no folds.
    """
    from .hb.continuation import grid_states
    r, omega_n, mode = _hb_curve(curve)
    grid = checks.real_array(grid, "grid", -checks.FLOAT_LIMIT, checks.FLOAT_LIMIT, ndim=1)
    x, a, st = [], [], []
    at = grid_states(curve.source, [float(r.Omega(s, omega_n)) for s in grid])
    for s, states in zip(grid, at):
        for state in states:
            if state is None or state.stable is None:
                continue
            x.append(float(s))
            a.append(state.amplitude(mode, r.harmonic))
            st.append(bool(state.stable))
    return ResponseCurve(x=np.array(x, float), a=np.array(a, float), stable=np.array(st, bool),
                         name=curve.name, a_name=curve.a_name, resonance=r)


def check_by_simulation(curve: ResponseCurve, picks, *, settle_periods=150, measure_periods=10,
                        steps_per_period=256, tol=0.005, leave=0.05) -> list:
    """Integrate in time from the states of a harmonic-balance curve at the abscissae ``picks``
    and measure the resonant component (the curve's resonance says which harmonic).

    Each state is solved at exactly its abscissa on the curve's branch, with its own certified
    Floquet verdict (:func:`fracpipe.hb.states_at`), so that the rows depend on the branch and
    not on where the continuation stepped.

    Parameters
    ----------
    curve : ResponseCurve
        From a resonance's ``frequency_response(..., method="hb")``.
    picks : sequence
        Each an abscissa σ (every crossing of the branch there, in the branch's order), or a
        pair (σ, j): the crossing j (0, 1, …, in the branch's order) only.  A crossing that
        cannot be solved or whose verdict is undetermined is left out (a pair naming one raises).

    Returns
    -------
    list of Check
        ``confirmed``: a stable state stayed within ``tol`` (relative), an unstable one moved by
        more than ``leave``.
    """
    from .hb.continuation import states_at
    from .simulate import steady_response
    r, omega_n, mode = _hb_curve(curve)
    settle_periods = checks.integer(settle_periods, "settle_periods", 0)
    measure_periods = checks.integer(measure_periods, "measure_periods", 1)
    steps_per_period = checks.integer(steps_per_period, "steps_per_period", 4)
    tol = checks.real(tol, "tol", 0.0, 1.0, lo_open=True)
    leave = checks.real(leave, "leave", 0.0, checks.FLOAT_LIMIT, lo_open=True)
    if isinstance(picks, (str, bytes)) or not hasattr(picks, "__len__") or \
            (isinstance(picks, np.ndarray) and picks.ndim == 0):
        raise ValueError(f"picks={checks.show(picks)} must be a sequence of abscissae or (abscissa, crossing) pairs")
    branch = curve.source
    out = []
    for pick in picks:
        if np.ndim(pick) == 1 and len(pick) == 2:
            s = checks.real(pick[0], "picks (abscissa)", -checks.FLOAT_LIMIT, checks.FLOAT_LIMIT)
            j = checks.integer(pick[1], "picks (crossing)", 0)
        else:
            s, j = checks.real(pick, "picks", -checks.FLOAT_LIMIT, checks.FLOAT_LIMIT), None
        found = states_at(branch, float(r.Omega(s, omega_n)))
        if j is not None:
            if j >= len(found):
                raise ValueError(f"picks: crossing {j} at {curve.name}={s:.6g} does not exist (the branch "
                                 f"crosses there {len(found)} time(s), crossings 0 … {len(found) - 1})")
            if found[j] is None or found[j].stable is None:
                raise ValueError(f"picks: crossing {j} at {curve.name}={s:.6g} cannot be solved or its "
                                 f"verdict is undetermined")
            found = [found[j]]
        for st in found:
            if st is None or st.stable is None:
                continue
            y0, v0 = st.initial_state()
            run = steady_response(st.model, st.F, st.Omega, settle_periods=settle_periods,
                                  measure_periods=measure_periods * r.period, steps_per_period=steps_per_period,
                                  order=r.harmonic / r.period, y0=y0, v0=v0)
            a = st.amplitude(mode, r.harmonic)
            a_sim = float(run.amplitude[0, mode - 1])
            dev = a_sim / a - 1.0
            stable = bool(st.stable)
            out.append(Check(float(s), float(a), stable, a_sim, float(dev),
                             bool(abs(dev) < tol if stable else abs(dev) > leave)))
    return out


def subharmonic_hb_states(analysis, sigma, previous=()) -> tuple:
    """The harmonic-balance states at detuning σ of a multiple-scales 1:3 analysis: the harmonic
    state at Ω(σ) and the distinct subharmonic states reached from it by switching
    (:func:`fracpipe.hb.subharmonic_states`).

    The Ω/3 amplitudes tried are :data:`SUB_FACTORS` times each multiple-scales amplitude (the
    upper first), or times its amplitude at the existence bound where the MMS has none there
    (so that a subharmonic the MMS misses is found), and 0.5, 2 and 8 times the harmonic
    state's largest harmonic.

    Parameters
    ----------
    analysis : SubharmonicResonance
        The multiple-scales analysis (its model, mode and excitation, Λ or F̄ held fixed).
    sigma : float
    previous : sequence of PeriodicState, optional
        The states at a nearby point (this function's answer there, along a row of a map): each
        state's Floquet verdict is then computed now, warm-started from the state of ``previous``
        of the same period nearest in amplitude, as along a curve.  The verdict is certified
        either way (a start that does not carry over falls back to the global search); without
        ``previous`` each state computes its own, cold, when it is first asked for.

    Returns
    -------
    tuple of PeriodicState
        The harmonic state first.
    """
    from . import hb
    from .mms.subharmonic import SubharmonicResonance
    if not isinstance(analysis, SubharmonicResonance):
        raise ValueError(f"analysis must be a subharmonic resonance (fracpipe.subharmonic), got "
                         f"{type(analysis).__name__}")
    try:
        previous = () if previous is None else tuple(previous)
    except TypeError:
        previous = (None,)
    if not all(isinstance(q, hb.PeriodicState) for q in previous):
        raise ValueError("previous must be a sequence of fracpipe.hb.PeriodicState (the states at a nearby "
                         "point, from subharmonic_hb_states)")
    sigma = analysis._sigma(sigma)
    harm = hb.start_state(analysis.model, float(analysis.force(sigma)), float(analysis.Omega(sigma)), period=1)
    a_mms = analysis.amplitudes(sigma)[1:]
    if a_mms.size == 0:
        s_min = analysis.existence_sigma()[0]
        a_mms = analysis.amplitudes(s_min + 1e-6)[-1:] if np.isfinite(s_min) else np.zeros(0)
    a_ref = float(np.abs(harm.harmonics).max())
    guesses = [a * f for a in a_mms[::-1] for f in SUB_FACTORS] + list(a_ref * np.array([0.5, 2.0, 8.0]))
    states = (harm, *hb.subharmonic_states(harm, [g for g in guesses if g > 0], analysis.mode))
    if previous:
        mode = analysis.mode
        for s in states:
            if "floquet" not in s.__dict__:
                same = [q for q in previous if q.period == s.period]
                a = s.amplitude(mode, 1)
                near = min(same, key=lambda q: abs(q.amplitude(mode, 1) - a)) if same else None
                s.__dict__["floquet"] = hb.floquet(s, near.floquet if near is not None else None)
    return states
