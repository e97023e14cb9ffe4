"""Bad input generated from the public signatures: a table that grows by itself.

Every parameter of every public function and method (the package's ``__all__`` lists and the
public methods of the analysis objects) is given, one at a time, each generic bad value of
:data:`BAD`, the other arguments valid (from :data:`POOL` by name, or the function's own line
of :data:`BASE`).  Every case must end in one of two ways:

* a ``ValueError`` or ``TypeError`` whose message names the parameter (or one of its
  :data:`ALIASES`); or
* a result that is entirely finite (the value was valid: 1e-300 for a force, a list for an
  array, a negative zero), with NaN only as the documented padding of ``Branches`` and inf only
  where documented (:data:`MAY_BE_INF`).

Anything else is counted by class: a raw exception (another type), a misleading message (a
``ValueError``/``TypeError`` that does not name the parameter), a silent non-finite result, or
a hang (longer than :data:`TIMEOUT` seconds).  A function added later to an ``__all__`` or as a
public method is covered without a new line here, unless a required parameter has a name the
pool does not know: :func:`test_every_required_parameter_has_a_valid_value` then says which.
``python tests/test_generated_input.py`` prints the counts by class.
"""
import dataclasses
import inspect
import math
import os
import signal
import sys
import warnings

import numpy as np
import pytest

import fracpipe
from fracpipe import Model, Params, compare, convergence, hb, maps, primary, simulate, subharmonic, superharmonic
from fracpipe.curves import Branches, ResponseCurve
from fracpipe.figures import paper_figure

#: generic bad values, by kind
BAD = {
    "None": None, "str": "x", "bool": True, "nan": float("nan"), "+inf": float("inf"),
    "-inf": float("-inf"), "+1e300": 1e300, "-1e300": -1e300, "1e-300": 1e-300,
    "0-d array": np.array(0.5), "list": [0.5], "-0.0": -0.0,
}
#: seconds a case may take
TIMEOUT = 20

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    M1 = Model(Params(), n_modes=1)
    M2 = Model(Params())
    PR = primary(M2)
    SH = superharmonic(M2, Lambda=0.5)
    SB = subharmonic(M2, Lambda=1.0)
    SBF = subharmonic(Model(Params(u=3.0, alpha=0.5)), F=-40000.0)
    STATE = hb.solve(M1, 10.0, 6.8)
    # with its verdicts: the Floquet kernels compile here, not inside a timed case (on a
    # fresh clone that takes longer than TIMEOUT)
    BRANCH = hb.continue_curve(STATE, "Omega", 7.0, ds_max=0.05, max_points=6)
    CURVE = PR.frequency_response(10.0, (-0.2, 0.2), n=9)
    HBCURVE = hb.curve(BRANCH, "primary", 1, "sigma")
    BRANCHES = PR.branches(CURVE.x, 10.0)

#: a valid value for each parameter name
POOL = dict(
    model=M2, params=Params(), state=STATE, branch=BRANCH, curve=CURVE, branches=BRANCHES,
    analysis=SBF, sigma=0.1, F=10.0, Omega=6.8, Lambda=0.5, sigma_range=(-0.2, 0.2), F_max=20.0,
    a=0.5, a0=1.0, values=[0.3, 0.4], name="alpha", forces=[5.0, 10.0], Lambdas=[0.5, 1.0],
    mode=1, n_modes=2, t_end=0.05, dt=0.01, xi=0.5, guesses=[1.0], value=6.8, picks=[0.0],
    s=1j, psi=[0.1, 0.01], frequency=1.0, t=np.linspace(0, 1, 9), y=np.sin(np.linspace(0, 1, 9)),
    Omegas=[6.8, 6.9], n=1, kind="primary", x=("sigma", [0.0, 0.1]), what="this analysis",
)
#: a function's own valid arguments, where the pool's do not fit it (or would be slow)
BASE = {
    "fracpipe.PhysicalPipe": dict(L=10.0, E=1e9, I=1e-6, A=1e-3, m=10.0, M=5.0, U=1.0, T=100.0,
                                  E_star=1e7, alpha=0.5),
    "fracpipe.critical_velocity": dict(n=1),
    "fracpipe.integrate": dict(model=M1, F=10.0, Omega=6.8, t_end=0.05, dt=0.01),
    "fracpipe.simulate.check_run": dict(model=M1, t_end=0.05, dt=0.01),
    "fracpipe.simulate.steady_response": dict(model=M1, F=10.0, Omega=6.8, settle_periods=1,
                                              measure_periods=1, steps_per_period=16),
    "fracpipe.simulate.sweep": dict(model=M1, F=[10.0, 10.0], Omegas=[6.8, 6.9], settle_periods=1,
                                    measure_periods=1, steps_per_period=16),
    "fracpipe.simulate.harmonic": dict(t=np.linspace(0, 2 * np.pi, 65)[:-1],
                                       y=np.sin(np.linspace(0, 2 * np.pi, 65)[:-1]), frequency=1.0),
    "fracpipe.simulate.omega_max": dict(model=M1),
    "fracpipe.maps.stable_count": dict(kind="primary", x=("sigma", [0.0, 0.1]), y=("F", [5.0, 10.0]),
                                       params=Params(), n_modes=1),
    "fracpipe.maps.existence_region": dict(x=("sigma", [2.0, 3.0]), y=("Lambda", [0.5, 1.0]),
                                           params=Params(u=3.0, alpha=0.5), n_modes=1),
    "fracpipe.hb.solve": dict(model=M1, F=10.0, Omega=6.8),
    "fracpipe.hb.start_state": dict(model=M1, F=10.0, Omega=6.8),
    "fracpipe.hb.continue_curve": dict(state=STATE, stop=7.0, max_points=4, stability=False),
    "fracpipe.hb.frequency_branch": dict(model=M1, F=10.0, sigma_range=(-0.05, 0.05), max_points=30),
    "fracpipe.hb.force_branch": dict(model=M1, sigma=0.0, F_max=5.0, max_points=30),
    "fracpipe.hb.curve": dict(branch=BRANCH, kind="primary", mode=1, name="sigma"),
    "fracpipe.hb.switch_to_subharmonic": dict(state=STATE, a0=1.0),
    "fracpipe.hb.subharmonic_states": dict(state=STATE, guesses=[1.0]),
    "fracpipe.hb.states_at": dict(branch=BRANCH, value=float(BRANCH.values[2])),
    "fracpipe.hb.grid_states": dict(branch=BRANCH, values=[float(BRANCH.values[2]), float(BRANCH.values[3])]),
    "fracpipe.compare.check_by_simulation": dict(curve=HBCURVE, picks=[float(HBCURVE.x[2])],
                                                 settle_periods=1, measure_periods=1,
                                                 steps_per_period=16),
    "fracpipe.compare.error_along": dict(curve=CURVE, branches=BRANCHES),
    "fracpipe.compare.on_grid": dict(curve=HBCURVE, grid=[float(HBCURVE.x[2])]),
    "fracpipe.compare.peak_of": dict(curve=HBCURVE),
    "fracpipe.figures.paper_figure": dict(n=2),
    "fracpipe.mode_shape": dict(n=1, xi=0.5),
    "SB.initial_state": dict(sigma=2.0, a=1.0),
    "SB.existence_Lambda": dict(sigma=2.0),
    "SBF.frequency_response": dict(sigma_range=(2.0, 3.0), n=5),
    "PR.frequency_response": dict(F=10.0, sigma_range=(-0.2, 0.2), n=9),
    "PR.force_response": dict(sigma=0.1, F_max=20.0, n=9),
    "SH.frequency_response": dict(sigma_range=(-0.2, 0.2), n=9),
    "SH.force_response": dict(sigma=0.1, F_max=20.0, n=9),
    "SB.frequency_response": dict(sigma_range=(2.0, 3.0), n=9),
    "SB.force_response": dict(sigma=2.0, F_max=20.0, n=9),
    "PR.response_vs": dict(name="alpha", values=[0.3, 0.4], sigma=0.1, F=10.0),
    "M.replace": dict(alpha=0.4),
    "fracpipe.convergence.modes_table": dict(params=Params(), n_modes=(1,), primary=(10.0, (-0.05, 0.05))),
    "fracpipe.convergence.confirm_by_simulation": dict(params=Params(), n_modes=1, F=10.0, sigma=0.0,
                                                       settle_periods=1, measure_periods=1,
                                                       steps_per_period=64),
    "CURVE.converted": dict(xmap=lambda x: 2 * x, a_scale=2.0, name="z", a_name="b"),
    "BRANCHES.converted": dict(xmap=lambda x: 2 * x, a_scale=2.0, name="z", a_name="b"),
    "fracpipe.Branches": dict(x=[0.0, 1.0], a=[[1.0], [2.0]], stable=[[True], [False]]),
    "fracpipe.ResponseCurve": dict(x=[0.0, 1.0], a=[1.0, 2.0], stable=[True, False]),
}
#: a parameter may be named in a message by another name
ALIASES = {
    "sigma_range": ("sigma",), "x": ("x axis", "axis"), "y": ("y axis", "axis"), "values": ("alpha",),
    "kind": ("resonance",), "s": ("s ",), "a0": ("guess",), "picks": ("pick",),
}
#: (function, parameter) pairs whose answer may hold an inf, as documented
MAY_BE_INF = {"SB.existence_sigma", "SB.existence_Lambda"}
#: parameters that are not numbers or objects to validate: callbacks, progress switches
SKIP = {("fracpipe.maps.stable_count", "progress")}


def _targets():
    """(label, callable) of every public function and method."""
    out = []
    for mod in (fracpipe, hb, maps, simulate, compare, convergence):
        for n in getattr(mod, "__all__", []):
            f = getattr(mod, n, None)
            if inspect.isfunction(f) or n in ("Params", "PhysicalPipe", "Model", "Branches", "ResponseCurve"):
                out.append((f"{mod.__name__}.{n}", f))
    out.append(("fracpipe.figures.paper_figure", paper_figure))
    for label, obj in (("PR", PR), ("SH", SH), ("SB", SB), ("SBF", SBF), ("M", M2), ("CURVE", CURVE),
                       ("BRANCHES", BRANCHES)):
        for n in dir(obj):
            f = getattr(type(obj), n, None)
            if not n.startswith("_") and inspect.isfunction(f):
                out.append((f"{label}.{n}", getattr(obj, n)))
    seen, uniq = set(), []
    for label, f in out:
        key = (label.split(".")[-1], getattr(f, "__func__", f))
        if key not in seen:
            seen.add(key)
            uniq.append((label, f))
    return uniq


TARGETS = _targets()


def _params(fn):
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return []
    return [p for p in sig.parameters.values() if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]


def _base(label, fn):
    """Valid keyword arguments for ``fn``: its BASE line, the pool for the rest of the required."""
    base = dict(BASE.get(label, {}))
    for p in _params(fn):
        if p.default is p.empty and p.name not in base and p.name in POOL:
            base[p.name] = POOL[p.name]
    return base


def _finite(x, allow_inf=False):
    """Is the result entirely finite (Branches: NaN only as padding)?"""
    if isinstance(x, (bool, np.bool_, str, type(None))) or callable(x) and not hasattr(x, "__dataclass_fields__"):
        return True
    if isinstance(x, Branches):
        return bool(np.all(np.isfinite(x.x)) and not np.any(np.isinf(x.a)))
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return all(_finite(getattr(x, f.name), allow_inf) for f in dataclasses.fields(x)
                   if not f.name.startswith("_") and f.name not in ("model", "source", "params", "convention"))
    if isinstance(x, dict):
        return all(_finite(v, allow_inf) for v in x.values())
    if isinstance(x, (tuple, list)):
        return all(_finite(v, allow_inf) for v in x)
    if isinstance(x, (int, float, complex, np.number, np.ndarray)):
        arr = np.asarray(x)
        if arr.dtype.kind not in "biufc":
            return True
        bad = ~np.isfinite(arr)
        if allow_inf:
            bad &= ~np.isposinf(arr.real if arr.dtype.kind == "c" else arr)
        return not bad.any()
    return True


class _Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise _Timeout


def run_case(label, fn, pname, value):
    """The class of one case: "ok", "raw", "misleading", "silent" or "hang" (and a detail)."""
    kwargs = dict(_base(label, fn))
    kwargs[pname] = value
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(TIMEOUT)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out = fn(**kwargs)
    except _Timeout:
        return "hang", ""
    except (ValueError, TypeError) as e:
        msg = str(e)
        names = (pname, *ALIASES.get(pname, ()))
        if any(n in msg for n in names) or label.endswith(("Params", "replace")) and pname in msg:
            return "ok", ""
        return "misleading", f"{type(e).__name__}: {msg[:160]}"
    except Exception as e:                      # noqa: BLE001 - every other type is a failure
        return "raw", f"{type(e).__name__}: {str(e)[:160]}"
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    return ("ok", "") if _finite(out, label in MAY_BE_INF) else ("silent", repr(out)[:160])


def _cases(label, fn):
    return [(p.name, k) for p in _params(fn) if (label, p.name) not in SKIP for k in BAD]


def test_every_required_parameter_has_a_valid_value():
    missing = [(label, p.name) for label, fn in TARGETS for p in _params(fn)
               if p.default is p.empty and p.name not in _base(label, fn)]
    assert not missing, f"add a valid value to POOL or BASE for: {missing}"


def test_the_table_covers_the_public_api():
    labels = {lbl for lbl, _ in TARGETS}
    for must in ("fracpipe.primary", "fracpipe.hb.continue_curve", "fracpipe.maps.stable_count",
                 "PR.frequency_response", "SB.existence_Lambda", "fracpipe.integrate"):
        assert must in labels
    assert sum(len(_cases(lbl, fn)) for lbl, fn in TARGETS) > 1500


@pytest.mark.parametrize("label, fn", TARGETS, ids=[t[0] for t in TARGETS])
def test_generated_bad_input(label, fn, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)                 # a path argument writes here, not in the checkout
    failures = []
    for pname, kind in _cases(label, fn):
        cls, detail = run_case(label, fn, pname, BAD[kind])
        if cls != "ok":
            failures.append(f"{pname}={kind}: {cls} {detail}")
    assert not failures, f"{label}: {len(failures)} failures:\n" + "\n".join(failures)


if __name__ == "__main__":
    import collections
    import tempfile
    os.chdir(tempfile.mkdtemp())
    count = collections.Counter()
    for label, fn in TARGETS:
        for pname, kind in _cases(label, fn):
            cls, detail = run_case(label, fn, pname, BAD[kind])
            count[cls] += 1
            if cls != "ok":
                print(f"{cls:10s} {label}({pname}={kind}) {detail}")
    print(dict(count))
    sys.exit(0 if set(count) <= {"ok"} else 1)
