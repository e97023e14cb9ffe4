"""How many modes? The Galerkin convergence of the nonlinear response, by harmonic balance.

The paper keeps two modes (Eq. (14)).  :func:`modes_table` follows the exact periodic response
of the N-mode model (:mod:`fracpipe.hb`, every branch in the window) for N = 1, 2, …, and
reports what the figures show: the primary resonance's peak and folds, the superharmonic peak
and the 1:3 subharmonic's existence bound (the fold where its branches are born), with the
second mode's share of the primary peak's response.  :func:`confirm_by_simulation` checks one
entry by time integration of the same N-mode model, started on the exact state.

One mode misses the gyroscopic coupling entirely (G is skew-symmetric: its diagonal is zero), so
its frequencies are those of the pipe without Coriolis forces; from two modes on, the coupling
is in, and what is left converges with the higher modes' small share.  Near the divergence
velocity ω_1 → 0 and the coupling carries more of the response into mode 2.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from . import checks
from .model.galerkin import Model
from .model.modes import check_supports
from .mms.validity import ValidityWarning
from .model.params import Params
from .resonances import RESONANCES

__all__ = ["ModesRow", "modes_table", "confirm_by_simulation"]


@dataclass(frozen=True)
class ModesRow:
    """One line of :func:`modes_table` (None where a resonance was not asked for or not found).

    Attributes
    ----------
    n_modes : int
    peak_sigma, peak_a : float
        The largest Ω-amplitude of ψ_1 on the primary curve and its detuning σ = Ω − ω_1,
        located between the continuation's points (:meth:`fracpipe.hb.Branch.peak`).
    folds : tuple of float
        The detunings of the primary curve's folds, ascending.
    share : float
        The ratio of the Ω amplitudes of ψ_2 and ψ_1 at the primary peak (0 for one mode).
    super_sigma, super_a : float
        The superharmonic peak: the 3Ω-amplitude of ψ_1 and σ = 3Ω − ω_1 (located likewise).
    sub_bound : float
        The 1:3 subharmonic's existence bound: the smallest σ = Ω − 3ω_1 of its branch, its
        fold states included.
    """

    n_modes: int
    peak_sigma: float | None = None
    peak_a: float | None = None
    folds: tuple = ()
    share: float | None = None
    super_sigma: float | None = None
    super_a: float | None = None
    sub_bound: float | None = None


def _case(case, name):
    if case is None:
        return None
    if not isinstance(case, (tuple, list)) or len(case) != 2:
        raise ValueError(f"{name} must be (F, (sigma_lo, sigma_hi)) or None, got {checks.show(case)}")
    F = checks.real(case[0], f"{name} force", -checks.FLOAT_LIMIT, checks.FLOAT_LIMIT)
    lo, hi = checks.real_array(case[1], f"{name} sigma range", shape=(2,))
    if not hi > lo:
        raise ValueError(f"{name} sigma range ({lo:g}, {hi:g}) must be increasing")
    return F, (float(lo), float(hi))


#: the continuation step of the table's branches (a coarser one than a plotted curve's 1/60): the
#: table reads only the peak, the folds and the bound, each located to the corrector's tolerance
#: between the points, so the step does not show in them (the galerkin chapter's tables are the
#: same to every digit printed at 1/60, 1/30 and 1/20), and it halves the time
DS_TABLE = 1 / 30


def _branch(model, kind, case):
    from .hb import frequency_branch
    F, window = case
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)    # the MMS only seeds the exact branch
        return frequency_branch(model, F, window, kind=kind, stability=False, ds_max=DS_TABLE)


def modes_table(params, n_modes=(1, 2, 3, 4, 6, 8), *, primary=None, superharmonic=None, subharmonic=None,
                supports="pinned-pinned") -> list:
    """The nonlinear response of the N-mode model for each N in ``n_modes`` (module text).

    Parameters
    ----------
    params : Params
    n_modes : sequence of int
        Truncations, each 1 … 16.
    primary, superharmonic, subharmonic : (F, (sigma_lo, sigma_hi)), optional
        The force held fixed and the window of each resonance asked for (at least one).
    supports : str
        The end conditions (:data:`fracpipe.model.galerkin.SUPPORTS`).

    Returns
    -------
    list of ModesRow
    """
    checks.instance(params, "params", Params, "a fracpipe.Params")
    check_supports(supports)
    ns = [checks.integer(n, "n_modes", 1, 16) for n in np.atleast_1d(np.asarray(n_modes, dtype=object))]
    cases = {"primary": _case(primary, "primary"), "superharmonic": _case(superharmonic, "superharmonic"),
             "subharmonic": _case(subharmonic, "subharmonic")}
    if all(c is None for c in cases.values()):
        raise ValueError("give at least one of primary, superharmonic, subharmonic: (F, (sigma_lo, sigma_hi))")
    rows = []
    for n in ns:
        model = Model(params, n_modes=n, supports=supports)
        w = float(model.omega[0])
        extra = {}
        if cases["primary"] is not None:
            br = _branch(model, "primary", cases["primary"])
            top = br.peak(1, 1)
            a = top.amplitude(1, 1)
            extra.update(peak_sigma=float(top.Omega) - w, peak_a=float(a),
                         folds=tuple(sorted(float(s.Omega) - w for s in br.folds)),
                         share=float(top.amplitude(2, 1) / a) if n > 1 else 0.0)
        if cases["superharmonic"] is not None:
            r = RESONANCES["superharmonic"]
            bs = _branch(model, "superharmonic", cases["superharmonic"])
            top = bs.peak(1, r.harmonic)
            extra.update(super_sigma=float(r.sigma(top.Omega, w)), super_a=float(top.amplitude(1, r.harmonic)))
        if cases["subharmonic"] is not None:
            r = RESONANCES["subharmonic"]
            bb = _branch(model, "subharmonic", cases["subharmonic"])
            if bb is not None and bb.states:
                # the fold states too: the bound is a fold, located to the corrector tolerance
                extra.update(sub_bound=float(np.min(r.sigma(bb.ordered()[1], w))))
        rows.append(ModesRow(n, **extra))
    return rows


def confirm_by_simulation(params, n_modes, F, sigma, *, settle_periods=100, measure_periods=5,
                          steps_per_period=512, supports="pinned-pinned"):
    """Time integration of the N-mode model started on the stable upper primary state at σ.

    Returns
    -------
    (float, float)
        The Ω-amplitude of ψ_1 by harmonic balance and by time integration (the steps per
        period raised where the fastest mode needs it).
    """
    from .hb import states_at
    from .simulate import omega_max, steady_response
    checks.instance(params, "params", Params, "a fracpipe.Params")
    model = Model(params, n_modes=checks.integer(n_modes, "n_modes", 1, 16), supports=check_supports(supports))
    F = checks.real(F, "F", -checks.FLOAT_LIMIT, checks.FLOAT_LIMIT)
    sigma = checks.real(sigma, "sigma", -1e6, 1e6)
    W = float(model.omega[0]) + sigma
    br = _branch(model, "primary", (F, (sigma - 0.05, sigma + 0.05)))
    states = states_at(br, W) if br is not None else ()
    if not states:
        raise ValueError(f"no harmonic-balance state at sigma={checks.show(sigma)}")
    top = max(states, key=lambda s: s.amplitude(1, 1))
    y0, v0 = top.initial_state()
    steps = max(checks.integer(steps_per_period, "steps_per_period", 4),
                int(np.ceil(2 * np.pi * omega_max(model) / W * 1.05)))
    run = steady_response(model, F, W, settle_periods=settle_periods, measure_periods=measure_periods,
                          steps_per_period=steps, y0=y0, v0=v0)
    return float(top.amplitude(1, 1)), float(run.amplitude[0, 0])
