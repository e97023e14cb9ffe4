"""The multiple-scales sweeps over a model parameter (``response_vs``, Figs. 6, 7, 14, 15, 22, 23):
the values of a chunk are solved together, and every row, warning and error is the one the
value gives alone."""
import importlib
import warnings

import numpy as np
import pytest

from fracpipe import Model, Params, critical_velocity, primary, subharmonic, superharmonic
from fracpipe.mms.slowflow import DuffingFlow, duffing_states, steady_rows
from fracpipe.parallel import map_items

# the modules (the package's names primary, subharmonic, … are the factories)
primary_module = importlib.import_module("fracpipe.mms.primary")
secondary_module = importlib.import_module("fracpipe.mms.secondary")
BASE = Params(eps=0.005, gamma=1.0, chi=1.0, eta_bar=1.0, u=3.0, beta=0.7, xi0=0.5, alpha=0.5)
BETA = np.linspace(0.02, 0.95, 47)


def _recorded(fn, *args):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = fn(*args)
    return out, sorted(str(w.message) for w in caught)


def _same_rows(rows, ref):
    assert len(rows) == len(ref)
    for (a, st), (a0, st0) in zip(rows, ref):
        np.testing.assert_array_equal(a, a0)             # bit for bit, NaN where NaN
        np.testing.assert_array_equal(st, st0)


def _setups():
    sup = BASE.replace(xi0=0.25, alpha=0.7, u=2.0)
    for conv in ("paper", "derived", "gyroscopic"):
        for mode, L in ((1, 2 ** 0.5), (2, 1.0)):
            r = superharmonic(Model(sup), mode, Lambda=L, convention=conv)
            yield (secondary_module, (type(r), r.model, r.mode, r.convention, r.Lambda, r.F, "beta", 0.3))
        r = subharmonic(Model(BASE), 1, Lambda=1.0, convention=conv)
        yield (secondary_module, (type(r), r.model, r.mode, r.convention, r.Lambda, r.F, "beta", 2.0))
        r = superharmonic(Model(sup), 1, F=30.0, convention=conv)       # a fixed force, another field
        yield (secondary_module, (type(r), r.model, r.mode, r.convention, r.Lambda, r.F, "xi0", 0.3))
        p = primary(Model(BASE.replace(u=2.0, alpha=0.3)), 1, convention=conv)
        yield (primary_module, (p.model, p.mode, p.convention, "beta", 0.1, 10.0))


def _alone(module, setup, v):
    """The row of one value by the analysis's own public path (what a sweep ran before)."""
    if module is primary_module:
        model, mode, convention, name, sigma, F = setup
        b = primary(model.replace(**{name: v}), mode, convention=convention).branches(np.array([sigma]), F)
    else:
        cls, model, mode, convention, Lambda, F, name, sigma = setup
        r = cls.build(model.replace(**{name: v}), mode, convention, Lambda, F, check=False)
        r._check(np.array([sigma]))
        b = r.branches(np.array([sigma]))
    return b.a[0], b.stable[0]


@pytest.mark.parametrize("module, setup", list(_setups()))
def test_rows_solved_together_are_the_rows_alone(module, setup):
    values = [float(v) for v in (BETA if "beta" in setup else np.linspace(0.1, 0.9, 17))]
    rows, warned = _recorded(module._points, setup, values)
    ref, warned0 = _recorded(lambda: [_alone(module, setup, v) for v in values])
    _same_rows(rows, ref)
    assert warned == warned0                     # the same warnings, as many (a sweep counts them)


def test_response_vs_is_the_sweep_of_the_rows_alone():
    # the public sweep, serial and on another chunking, against a loop of one-value analyses
    r = superharmonic(Model(BASE.replace(u=2.0)), 1, Lambda=1.0)
    b = r.response_vs("beta", BETA, 0.3)
    for i, v in enumerate(BETA[::9]):
        one = superharmonic(Model(BASE.replace(u=2.0, beta=float(v))), 1, Lambda=1.0).branches([0.3])
        np.testing.assert_array_equal(b.a[9 * i, :one.a.shape[1]], one.a[0])
        np.testing.assert_array_equal(b.stable[9 * i, :one.a.shape[1]], one.stable[0])


def test_a_failing_value_is_named_as_before():
    # u at the divergence velocity: the primary analysis refuses it; the sweep names the value
    u_cr = critical_velocity(1, BASE.gamma)
    pr = primary(Model(BASE.replace(u=2.0)), 1)
    setup = (pr.model, pr.mode, pr.convention, "u", 0.1, 10.0)
    values = [2.0, 2.5, float(u_cr)]
    with pytest.raises(ValueError):
        primary_module._points(setup, values)             # the batch itself raises …
    with pytest.raises(ValueError) as err:
        pr.response_vs("u", values, 0.1, 10.0)             # … and the sweep says where
    assert "raised at item 2 of 3: u=" in "".join(getattr(err.value, "__notes__", []))


def test_duffing_states_with_one_k_per_row():
    rng = np.random.default_rng(3)
    p0, mu, f = rng.normal(size=40) * 3, rng.uniform(0.05, 1, 40), rng.uniform(0, 2, 40)
    k = rng.uniform(0.1, 2, 40) * rng.choice([-1, 1], 40)
    a, st = duffing_states(p0, k, mu, f)
    for i in range(40):
        ai, si = duffing_states(p0[i:i + 1], float(k[i]), mu[i:i + 1], f[i:i + 1])
        np.testing.assert_array_equal(a[i], ai[0])
        np.testing.assert_array_equal(st[i], si[0])
    with pytest.raises(ValueError, match="nonzero"):
        duffing_states(p0, np.r_[k[:-1], 0.0], mu, f)


def test_steady_rows_with_a_flow_without_cubic():
    # k = 0 (no stretching): one state, a row of its own width, beside flows with three
    def flow(k, kappa):
        return DuffingFlow(2.0, k, lambda s: (np.full(np.shape(s), kappa), np.full(np.shape(s), 0.1),
                                             np.full(np.shape(s), 0.5)))
    flows = [flow(0.3, 0.0), flow(0.0, 0.2), flow(1.2, -0.4)]
    rows = steady_rows(flows, 0.4)
    for f, (a, st) in zip(flows, rows):
        b = f.branches(np.array([0.4]))
        np.testing.assert_array_equal(a, b.a[0])
        np.testing.assert_array_equal(st, b.stable[0])
    assert [len(r[0]) for r in rows] == [3, 1, 3]
    with pytest.raises(ValueError, match="one kind"):
        steady_rows([flows[0], object()], 0.4)
    with pytest.raises(ValueError, match="PhaseFlow"):
        steady_rows([object()], 0.4)
    with pytest.raises(ValueError, match="sigma"):
        steady_rows(flows, float("nan"))


def _square(x):
    return x * x


def _squares_warned(xs):
    warnings.warn("batch", UserWarning)
    if 7 in xs:
        raise ArithmeticError("seven")
    return [x * x for x in xs]


def _square_no7(x):
    if x == 7:
        raise ArithmeticError("seven, alone")
    return x * x


def test_map_items_batch_and_its_fallback():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert map_items(_square, range(6), chunksize=3, batch=_squares_warned) == [x * x for x in range(6)]
    assert [str(w.message) for w in caught] == ["batch", "batch"]        # one per chunk that succeeded
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        # the chunk holding 7 fails as a batch: its items run alone; 7 then fails by itself
        with pytest.raises(ArithmeticError, match="seven, alone") as err:
            map_items(_square_no7, range(10), chunksize=5, batch=_squares_warned)
    assert "raised at item 7 of 10" in "".join(err.value.__notes__)
    # the failed batch's warning is dropped; at most the other chunk's is kept
    assert [str(w.message) for w in caught].count("batch") <= 1
    # a batch that fails where the items do not: the result is the items'
    assert map_items(_square, range(10), chunksize=5, batch=_squares_warned) == [x * x for x in range(10)]
