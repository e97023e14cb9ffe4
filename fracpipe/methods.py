r"""One resonance, three methods: the response curves of a resonance by MMS, HB or time integration.

The resonance objects (:func:`fracpipe.primary`, :func:`fracpipe.superharmonic`,
:func:`fracpipe.subharmonic`) answer ``.frequency_response(..., method=)`` and
``.force_response(..., method=)`` through this table, resolved once per call:

==============  ==========================================  =======================================
method          what it computes                            cost
==============  ==========================================  =======================================
``"mms"``       the first-order multiple-scales steady      microseconds per point (closed forms)
                states, stable and unstable, through folds
``"hb"``        the exact periodic states of the N-mode     a few ms per continuation point
                Galerkin model by harmonic balance, every   (Newton and a certified Floquet
                branch in the window, with Floquet          verdict)
                stability (:mod:`fracpipe.hb`)
``"simulate"``  the stable states that time integration     2n runs of ``settle_periods`` +
                reaches at ``n`` values, sweeping up and    2·``measure_periods`` forcing periods,
                down (each run continued from the last)     ``steps_per_period`` steps each
==============  ==========================================  =======================================

Every method returns a :class:`~fracpipe.curves.ResponseCurve` with the same columns: the
detuning ``sigma`` (or ``F``), the amplitude ``a`` of the resonant component of ψ_n (the
harmonic of the resonance table, :mod:`fracpipe.resonances`), and the stability; harmonic
balance and time integration add every mode's harmonics as :attr:`~fracpipe.curves.ResponseCurve.extra`
columns ``a{mode}_{harmonic}`` (harmonics of the base frequency Ω/ν).

The convention (:mod:`fracpipe.mms.conventions`) belongs to the multiple scales: harmonic balance
and time integration solve the Galerkin model itself, so a resonance built with a convention
other than the default refuses them.  For a frequency response they also need the force held
fixed (a secondary resonance built with ``F=``; the paper's fixed-Λ curves are a
multiple-scales construction); a force response varies F̄ whatever the resonance holds.  The
multiple-scales force response of a secondary resonance follows its steady states over a grid
of F̄ and joins them at the folds (:func:`fracpipe.curves.trace_grid`); the 1:3 subharmonic's
is its nontrivial response, which harmonic balance cannot reach by continuation in F̄ from the
harmonic response.
A point of a simulated sweep whose amplitude still drifts by more than ``drift_tol`` between
its last two measurement windows is reported with its stability undetermined.
"""
from __future__ import annotations

import numpy as np

from . import checks
from .curves import ResponseCurve

__all__ = ["METHODS", "frequency_response", "force_response"]

METHODS = ("mms", "hb", "simulate")
#: defaults of the sweeps by time integration: forcing periods to settle at each value (the
#: Caputo memory restarts with each run and fades algebraically), and steps per forcing period
#: (the integrator is second order: on the two-mode primary resonance at alpha = 0.3, 512 steps
#: put the amplitudes within about 0.2 % of harmonic balance, 256 within 0.7 %, 128 within 2 %)
SETTLE_PERIODS = 400
STEPS_PER_PERIOD = 512

#: options each method accepts (beyond the common arguments)
OPTIONS = {
    "mms": (),
    "hb": ("ds_max", "max_points", "guess", "stability"),
    "simulate": ("settle_periods", "measure_periods", "steps_per_period", "integrator", "drift_tol"),
}


def _resolve(res, method, options, *, fixed_force=True):
    """``method`` if it is known, its options are its own and the analysis suits it (the
    convention only for the MMS; a force held fixed for an exact frequency response)."""
    checks.choice(method, "method", METHODS)
    allowed = OPTIONS[method]
    for k in options:
        if k not in allowed:
            raise ValueError(f"{k!r} is not an option of method={method!r}"
                             + (f": choose among {', '.join(allowed)}" if allowed else " (it takes none)"))
    if method != "mms":
        if not res.convention.is_default:
            raise ValueError(f"convention={res.convention.name!r} applies to the multiple-scales analysis only; "
                             f"method={method!r} solves the Galerkin model itself: build the resonance without "
                             "convention= (or use method='mms')")
        if fixed_force and getattr(res, "F", 0.0) is None:
            raise ValueError(f"method={method!r} needs the force held fixed: build the resonance with F= "
                             f"(e.g. {res.resonance.name}(model, F=...)); a fixed Lambda is a multiple-scales "
                             "construction")
    return method


def frequency_response(res, F, sigma_range, n, method, options) -> ResponseCurve:
    """The σ-response of ``res`` at fixed F̄ by ``method`` (module text)."""
    if method == "hb":
        if n is not None:
            raise ValueError("method='hb' places its own points along the branch: n is not used (pass ds_max= "
                             "for a finer continuation)")
        return _hb_frequency(res, F, sigma_range, **options)
    if method == "simulate":
        return _simulate(res, "sigma", sigma_range, F=F, n=15 if n is None else n, **options)
    raise AssertionError(method)


def force_response(res, sigma, F_max, n, method, options) -> ResponseCurve:
    """The F̄-response of ``res`` at fixed σ by ``method`` (module text)."""
    if method == "hb":
        if n is not None:
            raise ValueError("method='hb' places its own points along the branch: n is not used (pass ds_max=)")
        from .hb.curves import curve, force_branch
        if res.resonance.name == "subharmonic":
            raise ValueError("the 1:3 subharmonic is not connected to the response in F: its force response by "
                             "harmonic balance starts on a separate branch (use fracpipe.hb.continue_curve from "
                             "fracpipe.hb.switch_to_subharmonic)")
        br = force_branch(res.model, sigma, F_max, kind=res.resonance.name, mode=res.mode, **options)
        return curve(br, res.resonance.name, res.mode, "F")
    if method == "simulate":
        return _simulate(res, "F", (0.0, F_max), sigma=sigma, n=15 if n is None else n, **options)
    raise AssertionError(method)


def _hb_frequency(res, F, sigma_range, **options):
    from .hb.curves import _empty, curve, frequency_branch
    kind = res.resonance.name
    br = frequency_branch(res.model, F, sigma_range, kind=kind, mode=res.mode, **options)
    return _empty(kind) if br is None else curve(br, kind, res.mode, "sigma")


def _simulate(res, along, span, *, F=None, sigma=None, n=15, settle_periods=SETTLE_PERIODS, measure_periods=None,
              steps_per_period=STEPS_PER_PERIOD, integrator="cq", drift_tol=1e-3):
    """Sweep up and down by time integration (each run continued from the last state) and keep
    the distinct stable states reached at ``n`` values of σ (``along="sigma"``) or F̄."""
    from .simulate import sweep
    r = res.resonance
    n = checks.integer(n, "n", 2, 10_000)
    settle_periods = checks.integer(settle_periods, "settle_periods", 0)
    steps_per_period = checks.integer(steps_per_period, "steps_per_period", 8)
    drift_tol = checks.real(drift_tol, "drift_tol", 0.0, lo_open=True)
    order = r.harmonic / r.period                  # the resonant component, in multiples of Ω
    measure_periods = (12 if r.period == 3 else 10) if measure_periods is None else \
        checks.integer(measure_periods, "measure_periods", 1)
    if measure_periods % r.period:                 # each window a whole number of the response's periods
        raise ValueError(f"measure_periods={measure_periods} must be a multiple of {r.period} for the {r.name} "
                         f"resonance: its response repeats every {r.period} forcing periods")
    w = float(res.reduction.omega_n)
    lo, hi = checks.real_array(span, "sigma_range" if along == "sigma" else "F range", shape=(2,))
    if along == "sigma":
        if not hi > lo:
            raise ValueError(f"sigma_range={checks.show((lo, hi))} must be increasing")
        x = np.linspace(lo, hi, n)
        Omegas, forces = r.Omega(x, w), np.full(n, float(F))
        if np.any(Omegas <= 0):
            raise ValueError(f"sigma_range={checks.show((lo, hi))} reaches Omega <= 0 for the {r.name} resonance")
    else:
        x = np.linspace(hi / n, hi, n)
        Omegas, forces = np.full(n, float(r.Omega(sigma, w))), x
    kw = dict(settle_periods=settle_periods, measure_periods=measure_periods, steps_per_period=steps_per_period,
              order=order, method=integrator)
    up = sweep(res.model, forces, Omegas, **kw)
    y0, v0 = up[-1].y[0], up[-1].v[0]
    if r.name == "subharmonic" and along == "sigma":
        # from rest the 1:3 response stays trivial: the down sweep starts on the multiple-scales
        # upper branch at the window's top, where it exists
        try:
            a_top = res.amplitudes(hi)
            if len(a_top) > 1:
                y0, v0 = res.initial_state(hi, float(a_top[-1]))
        except ValueError:
            pass
    down = sweep(res.model, forces[::-1], Omegas[::-1], y0=y0, v0=v0, **kw)[::-1]
    j = res.mode - 1
    pts = []                                       # (x, a, settled, amplitudes of every mode, sweep)
    for i in range(n):
        both = []
        for s, ss in enumerate((up[i], down[i])):
            amp = np.asarray(ss.amplitude[0], float)
            both.append((float(x[i]), float(amp[j]), bool(ss.success and ss.drift[0, j] <= drift_tol), amp, s))
        (_, a_u, ok_u, _, _), (_, a_d, ok_d, _, _) = both
        gap = abs(a_u - a_d) / max(abs(a_u), abs(a_d), 1e-12)
        if gap <= 1e-3 or (ok_u != ok_d and gap <= 2e-2):
            # one state reached both ways (or one run still settling onto the other's state)
            pts.append(both[0] if ok_u or not ok_d else both[1])
        else:
            pts.extend(both)
    # the up sweep, then the states only the down sweep reached, as separate pieces
    pts.sort(key=lambda p: (p[4], p[0]))
    order_x = np.array([p[0] for p in pts])
    sweep_id = np.array([p[4] for p in pts])
    idx = np.searchsorted(x, order_x)
    breaks = [k for k in range(1, len(pts)) if sweep_id[k] != sweep_id[k - 1] or idx[k] != idx[k - 1] + 1]
    extra = {f"a{m + 1}_{r.harmonic}": np.array([p[3][m] for p in pts]) for m in range(res.model.n_modes)}
    settled = np.array([p[2] for p in pts], bool)
    return ResponseCurve(x=order_x, a=np.array([p[1] for p in pts]), stable=settled, name=along,
                         a_name=r.component, undetermined=~settled, breaks=np.array(breaks, int), extra=extra,
                         source=(up, down), resonance=r)
