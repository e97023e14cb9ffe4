r"""Harmonic-balance response curves in the book's detunings, for the three resonances.

The detuning σ is the book's (Ω = √c_n1 + σ for the primary, 3Ω = √c_n1 + σ for the
superharmonic, Ω = 3√c_n1 + σ for the subharmonic resonance); the amplitude is the one the
multiple-scales analyses give, the harmonic of ψ_n at Ω, 3Ω or Ω/3.  The curves are
:class:`~fracpipe.curves.ResponseCurve` s with per-point Floquet stability and the folds, so they
overlay the MMS curves directly; their ``source`` is the :class:`~fracpipe.hb.continuation.Branch`.

The 1:3 subharmonic is not connected to the harmonic response: its two branches are born
together at a fold (the existence bound).  :func:`switch_to_subharmonic` starts from a harmonic
state, adds an Ω/3 component of a given amplitude at a scan of phases and converges onto the
subharmonic branch; ``subharmonic(model, F=F).frequency_response(..., method="hb")`` does so
where the multiple-scales analysis predicts the upper branch and continues it both ways,
through the fold.
"""
from __future__ import annotations

import dataclasses
import functools
import warnings

import numpy as np

from .. import checks
from ..curves import ResponseCurve
from ..mms.analysis import SIGMA_LIMIT
from ..model.galerkin import Model
from ..resonances import RESONANCES, resonance
from .continuation import Branch, continue_curve
from .solve import PeriodicState, solve

__all__ = ["KINDS", "frequency_branch", "force_branch", "curve", "switch_to_subharmonic", "subharmonic_states",
           "start_state"]

#: The smallest force amplitude of an exact curve (its amplitudes and their cubes stay normal
#: floating-point numbers)
F_MIN = 1e-100

#: kind -> (period ν, harmonic of Ω/ν that resonates, Ω(σ, ω_n), σ(Ω, ω_n)), read from the
#: resonance table (:data:`fracpipe.resonances.RESONANCES`)
KINDS = {name: (r.period, r.harmonic, r.Omega, r.sigma) for name, r in RESONANCES.items()}

#: harmonics of the base frequency written as extra columns of a curve (with the resonant one)
EXTRA_HARMONICS = (0, 1, 2, 3, 5)


def _kind(kind):
    r = resonance(kind)
    return r.period, r.harmonic, r.Omega, r.sigma


def switch_to_subharmonic(state: PeriodicState, a0, mode=1, n_phases=12) -> PeriodicState:
    """From a harmonic (period-1) state at Ω onto the 1:3 subharmonic state whose Ω/3 amplitude
    of ψ_mode is nearest ``a0``.

    The harmonic state is written in the period-3 basis (its harmonic k becomes 3k), an Ω/3
    component of amplitude a0 is added at ``n_phases`` phases, and Newton's method converges each;
    the state nearest a0 is returned (the trivial one, a0 ≈ 0, if the branch is not there).
    """
    if not isinstance(state, PeriodicState) or state.period != 1:
        raise ValueError("state must be a period-1 fracpipe.hb.PeriodicState (the harmonic response)")
    a0 = checks.real(a0, "a0", 0.0, checks.FLOAT_LIMIT, lo_open=True)
    return solve(state.model, state.F, state.Omega, period=3, guess=a0, mode=mode, harmonic=1, n_phases=n_phases)


def subharmonic_states(state: PeriodicState, guesses, mode=1, n_phases=8) -> tuple:
    """The distinct 1:3 subharmonic states reached from a harmonic state by switching.

    Each Ω/3 amplitude in ``guesses`` is tried with :func:`switch_to_subharmonic`; the states
    that converge away from the harmonic one are kept once each (amplitudes equal to 1e-6
    count as one), in increasing amplitude of the Ω/3 harmonic of ψ_mode.  A guess from which
    Newton's method does not converge is skipped.  At large amplitude the exact branches lie
    some per cent from the multiple-scales ones, and a guess exactly on one of them can land
    on the other: try several amplitudes around each (``fracpipe.compare.SUB_FACTORS``, as
    :func:`fracpipe.compare.subharmonic_hb_states` does).

    Returns
    -------
    tuple of PeriodicState
        Empty where no subharmonic state is reached.
    """
    if not isinstance(state, PeriodicState) or state.period != 1:
        raise ValueError("state must be a period-1 fracpipe.hb.PeriodicState (the harmonic response)")
    g = checks.real_array(guesses, "guesses", 0.0, checks.FLOAT_LIMIT, lo_open=True, ndim=1)
    a_ref = float(np.abs(state.harmonics).max())
    found = []
    for a0 in g:
        try:
            st = switch_to_subharmonic(state, float(a0), mode, n_phases=n_phases)
        except ValueError:
            continue
        a = st.amplitude(mode, 1)
        if a <= 1e-6 * max(a_ref, 1e-12):
            continue                                      # back on the harmonic state
        if any(abs(a - s.amplitude(mode, 1)) <= 1e-6 * max(a, s.amplitude(mode, 1)) for s in found):
            continue
        found.append(st)
    return tuple(sorted(found, key=lambda s: s.amplitude(mode, 1)))


def extras(states, model):
    """The extra columns of a curve: the amplitude of harmonic k of the base frequency Ω/ν of
    every mode j, named ``a{j}_{k}`` (k in :data:`EXTRA_HARMONICS`, those a state has)."""
    K = max(EXTRA_HARMONICS)
    amp = np.full((len(states), K + 1, model.n_modes), np.nan)
    for i, s in enumerate(states):
        c = np.abs(s.harmonics[:K + 1])
        amp[i, :c.shape[0]] = c
    return {f"a{j + 1}_{k}": amp[:, k, j] for j in range(model.n_modes) for k in EXTRA_HARMONICS}


def curve(branch, kind, mode, name="sigma"):
    """The ResponseCurve of a continued branch in the book's columns: the detuning σ (or F̄), the
    amplitude ``a`` of the resonant component of ψ_mode (the resonance table's harmonic), the
    stability, and every mode's harmonics as extra columns; ``source`` is the branch.  ``name``
    is ``"sigma"`` (the branch's Ω shown as the detuning of ``kind``) or the branch's own
    parameter."""
    checks.instance(branch, "branch", Branch, "a fracpipe.hb.Branch")
    r = resonance(kind)
    model = branch.states[0].model if branch.states else None
    mode = model.require_mode(mode) if model is not None else checks.integer(mode, "mode", 1)
    checks.choice(name, "name", ("sigma", branch.param))
    w = float(model.omega[mode - 1]) if model is not None else 0.0
    xmap = (lambda W: r.sigma(np.asarray(W, float), w)) if name == "sigma" else None
    c = branch.curve(mode, r.harmonic, x=xmap, name=name)
    ex = extras(branch.states, model) if model is not None else {}
    return dataclasses.replace(c, source=branch, a_name=r.component, extra=ex, resonance=r)


def start_state(model: Model, F, Omega, *, period=1, guess=None, mode=1, harmonic=1) -> PeriodicState:
    """A periodic state at (F̄, Ω) to start a continuation from: :func:`solve`, and where Newton's
    method fails from the linear response, the continuation in F̄ from a weak force (where the
    response is linear and Newton converges) up to F̄ at the same Ω."""
    checks.instance(model, "model", Model, "a fracpipe.Model")
    F = checks.real(F, "F", -checks.FLOAT_LIMIT, checks.FLOAT_LIMIT)
    Omega = checks.real(Omega, "Omega", 0.0, checks.FLOAT_LIMIT, lo_open=True)
    try:
        return solve(model, F, Omega, period=period, guess=guess, mode=mode, harmonic=harmonic)
    except ValueError as first:
        if guess is not None or F == 0:
            raise
        weak = solve(model, 1e-3 * F, Omega, period=period)
        try:
            br = continue_curve(weak, "F", F, bounds=(0.0, F) if F > 0 else (F, 0.0), max_points=4000,
                                stability=False)        # only its end is used: no verdicts on the way
        except ValueError:
            raise first from None
        last = br.states[-1]
        if abs(last.F - F) > 1e-12 * max(1.0, abs(F)):
            raise first from None
        return last


def _single_valued(model, F, Omega, period, mode, harmonic, a_big):
    """False when Newton's method from the linear response and from a large amplitude (``a_big``,
    a scan of phases) reach two different states at (F̄, Ω)."""
    try:
        small = solve(model, F, Omega, period=period)
        big = solve(model, F, Omega, period=period, guess=a_big, mode=mode, harmonic=harmonic)
    except ValueError:
        return True
    a, b = small.amplitude(mode, harmonic), big.amplitude(mode, harmonic)
    return abs(a - b) <= 1e-6 * max(a, b, 1e-300)


def mms_folds(model, kind, mode, F, convention=None):
    """The multiple-scales estimate of the folds of the frequency response at F̄ (primary or
    superharmonic): (σ of the folds, read-only and sorted; the largest amplitude at the upper
    fold, 0 without folds), both empty/0 where the analysis refuses the point.  Where the
    harmonic-balance curves start, and how far the maps' rows go; computed once for equal
    models (a map's row asks for its window and for its start), without ValidityWarnings
    (only the folds' places are used)."""
    from ..mms.conventions import resolve
    return _mms_folds(model, kind, mode, float(F), resolve(convention))


@functools.lru_cache(maxsize=256)
def _mms_folds(model, kind, mode, F, convention):
    from ..mms import primary, superharmonic
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            an = (primary(model, mode, convention=convention) if kind == "primary"
                  else superharmonic(model, mode, F=F, convention=convention))
            folds = np.array(an.frequency_folds(F)[0], float)
            a_top = float(np.max(an.amplitudes(float(np.max(folds)), F) if kind == "primary"
                                 else an.amplitudes(float(np.max(folds))))) if len(folds) else 0.0
    except ValueError:
        folds, a_top = np.zeros(0), 0.0
    folds.setflags(write=False)
    return folds, a_top


def _outside_band(model, F, kind, mode, s0, s1, w):
    """A detuning at or left of ``s0`` where the response is single-valued: ``s0`` itself when it
    lies left of the multiple-scales band of folds (default convention), otherwise left of the
    band by half its width; the start is checked by solving from a small and from a large
    amplitude there, and moved further left while they differ."""
    period, harmonic, to_Omega, _ = KINDS[kind]
    folds, a_top = mms_folds(model, kind, mode, float(F))
    if len(folds) == 0:
        return s0
    lo, hi = float(np.min(folds)), float(np.max(folds))
    margin = 0.5 * (hi - lo) + 0.02 * (s1 - s0) + 1e-6 * max(1.0, abs(w))
    start = s0 if s0 < lo else lo - margin
    for _ in range(6):
        W = to_Omega(start, w)
        if W > 0 and _single_valued(model, F, W, period, mode, harmonic, 1.5 * max(a_top, 1e-12)):
            return start
        margin *= 2.0
        start = min(s0, lo - margin)
    return start


def _cropped(branch, lo, hi):
    """The parts of a continued branch inside [lo, hi] of its parameter Ω, each ending on the
    window's edge with a state solved there; the pieces are joined with ``breaks`` where a new
    one starts (a branch started outside the window may leave and re-enter it)."""
    from .continuation import _land
    v = branch.values
    tol = 1e-12 * max(1.0, abs(lo), abs(hi))
    inside = (v >= lo - tol) & (v <= hi + tol)
    if inside.all():
        return branch
    states, values, breaks, where = [], [], [], {}
    for i, st in enumerate(branch.states):
        if i > 0 and inside[i] != inside[i - 1]:
            edge = lo if min(v[i], v[i - 1]) < lo - tol else hi
            e = _land(branch.states[i - 1], st, edge, "Omega")
            if inside[i] and states:
                breaks.append(len(states))
            if e is not None:
                states.append(e)
                values.append(edge)
        if inside[i]:
            where[i] = len(states)
            states.append(st)
            values.append(float(v[i]))
    folds, fidx = [], []
    for f, j in zip(branch.folds, branch.fold_index):
        if lo - tol <= f.Omega <= hi + tol and j in where:
            folds.append(f)
            fidx.append(where[j])
    return dataclasses.replace(branch, values=np.array(values), states=tuple(states), folds=tuple(folds),
                               fold_index=tuple(fidx), breaks=tuple(breaks))


def frequency_branch(model: Model, F, sigma_range, *, kind="primary", mode=1, ds_max=None,
                     max_points=4000, guess=None, stability=True):
    """The continued branch of the exact periodic response at fixed F̄ over ``sigma_range``,
    through its folds (a :class:`~fracpipe.hb.continuation.Branch` in Ω, or None for a
    subharmonic branch that does not exist in the range); the implementation behind
    ``primary(m).frequency_response(F, sigma_range, method="hb")`` and its siblings.

    Every branch that crosses the window is followed: the continuation starts where the
    response is single-valued (at the window's left edge, or left of it when the
    multiple-scales band of folds reaches there; the start is checked by solving from a small
    and a large amplitude), with a continuation in F̄ from a weak force where Newton's method
    does not converge, and the part inside the window is kept.

    Parameters
    ----------
    model : Model
    F : float
        Force amplitude F̄.
    sigma_range : (float, float)
        The book's detunings (module text).
    kind : {"primary", "superharmonic", "subharmonic"}
    mode : int
        The resonant mode n.
    ds_max : float, optional
        Largest continuation step (scaled arclength; smaller gives more points).
    guess : float, optional
        Subharmonic only: the Ω/3 amplitude to switch onto the branch with (default: the
        multiple-scales upper branch, default convention).
    stability : bool
        Each state's Floquet verdict along the way (the maps, which solve their own states at
        the grid values, pass False).
    """
    checks.instance(model, "model", Model, "a fracpipe.Model")
    period, harmonic, to_Omega, _ = _kind(kind)
    mode = model.require_excited(mode)
    model.require_subcritical()
    F = _exact_force(F)
    s0, s1 = checks.real_array(sigma_range, "sigma_range", -SIGMA_LIMIT, SIGMA_LIMIT, shape=(2,))
    if not s1 > s0:
        raise ValueError(f"sigma_range={checks.show(tuple(sigma_range))} must be increasing")
    w = float(model.omega[mode - 1])
    W0, W1 = to_Omega(s0, w), to_Omega(s1, w)
    if min(W0, W1) <= 0:
        raise ValueError(f"sigma_range={checks.show(tuple(sigma_range))} reaches Omega <= 0 for the {kind} resonance")
    kw = dict(max_points=max_points, stability=stability) | ({} if ds_max is None else dict(ds_max=ds_max))
    if kind != "subharmonic":
        s_start = _outside_band(model, F, kind, mode, s0, s1, w) if F != 0 else s0
        Ws = to_Omega(s_start, w)
        if Ws <= 0:
            s_start, Ws = s0, W0
        lo, hi = sorted((Ws, W1))
        start = start_state(model, F, Ws, period=period)
        br = continue_curve(start, "Omega", W1, bounds=(lo, hi), **kw)
        Wlo, Whi = sorted((W0, W1))
        return _cropped(br, Wlo, Whi)
    # the subharmonic: switch onto the branch where the multiple-scales analysis has it
    from ..mms import subharmonic
    sb = subharmonic(model, mode, F=F)
    s_min = sb.existence_sigma()[0]
    if guess is None:
        if not s_min < s1:
            return None
        s_start = max(s0, s_min) + 0.25 * (s1 - max(s0, s_min))
        guess = sb.amplitudes(s_start)[-1]
    else:
        s_start = 0.5 * (s0 + s1)
    W = to_Omega(s_start, w)
    st = switch_to_subharmonic(start_state(model, F, W, period=1), guess, mode)
    if st.amplitude(mode, 1) <= 1e-8 * max(1.0, guess):
        return None
    up = continue_curve(st, "Omega", W1, bounds=(W0, W1), **kw)
    down = continue_curve(st, "Omega", W0, bounds=(W0, W1), **kw)
    nd = len(down.states)
    joined = dataclasses.replace(up, values=np.r_[down.values[::-1], up.values[1:]],
                                 states=tuple(down.states[::-1]) + up.states[1:], folds=down.folds + up.folds,
                                 fold_index=tuple(nd - 2 - j for j in down.fold_index)
                                 + tuple(nd - 1 + j for j in up.fold_index),
                                 stop_reason=f"{down.stop_reason}; {up.stop_reason}")
    return joined


def force_branch(model: Model, sigma, F_max, *, kind="primary", mode=1, ds_max=None, max_points=4000,
                 stability=True):
    """The continued branch of the exact periodic response at fixed σ versus F̄ ∈ (0, F_max],
    through its folds (a :class:`~fracpipe.hb.continuation.Branch` in F̄); the implementation
    behind ``primary(m).force_response(sigma, F_max, method="hb")``."""
    checks.instance(model, "model", Model, "a fracpipe.Model")
    period, harmonic, to_Omega, _ = _kind(kind)
    if kind == "subharmonic":
        raise ValueError("kind='subharmonic': its F-response starts on a separate branch; use frequency_response "
                         "or continue_curve from switch_to_subharmonic")
    mode = model.require_excited(mode)
    model.require_subcritical()
    w = float(model.omega[mode - 1])
    sigma = checks.real(sigma, "sigma", -SIGMA_LIMIT, SIGMA_LIMIT)
    W = to_Omega(sigma, w)
    if W <= 0:
        raise ValueError(f"sigma={checks.show(sigma)} gives Omega <= 0 for the {kind} resonance")
    F_max = checks.real(F_max, "F_max", F_MIN, checks.FLOAT_LIMIT,
                        hint=" (below, the amplitudes underflow; beyond, the float range ends)")
    kw = dict(max_points=max_points, stability=stability) | ({} if ds_max is None else dict(ds_max=ds_max))
    try:
        start = solve(model, 1e-3 * F_max, W, period=period)
    except ValueError as e:
        raise ValueError(f"F_max={checks.show(F_max)}: the start at F = F_max/1000 fails: {e}") from None
    return continue_curve(start, "F", F_max, bounds=(0.0, F_max), **kw)


def _exact_force(F):
    """A force amplitude for an exact frequency response: F_MIN ≤ |F| ≤ FLOAT_LIMIT."""
    F = checks.real(F, "F", -checks.FLOAT_LIMIT, checks.FLOAT_LIMIT)
    if abs(F) < F_MIN:
        raise ValueError(f"F={checks.show(F)} is below {F_MIN:g} in magnitude: the response is zero or "
                         f"underflows; choose |F| >= {F_MIN:g}")
    return F


def _empty(kind):
    r = resonance(kind)
    return ResponseCurve(np.zeros(0), np.zeros(0), np.zeros(0, bool), name=r.detuning, a_name=r.component,
                         resonance=r)
