"""Maps of stable states, and sweeps on executors (serial, a process pool, a Dask LocalCluster)."""
import concurrent.futures
import warnings

import numpy as np
import pytest

from fracpipe import Model, Params, maps, primary, subharmonic
from fracpipe.parallel import map_items

P = Params(alpha=0.3)
SIG = np.linspace(-0.4, 0.4, 17)
FS = np.geomspace(20.0, 300.0, 4)


def test_mms_map_counts_the_stable_states_of_each_point():
    m = maps.stable_count("primary", ("sigma", SIG), ("F", FS), params=P)
    assert m.count.shape == (FS.size, SIG.size)
    pr = primary(Model(P, n_modes=2), 1)
    for j, F in enumerate(FS):
        for i, s in enumerate(SIG):
            b = pr.branches(np.array([s]), F)
            assert m.count[j, i] == int(b.stable_count[0])
    assert m.fraction(2) > 0 and m.fraction(1) > 0                   # hysteresis somewhere, not everywhere


def test_axes_in_either_order_give_the_transposed_map():
    a = maps.stable_count("primary", ("alpha", [0.3, 0.6, 1.0]), ("F", FS), sigma=0.1)
    b = maps.stable_count("primary", ("F", FS), ("alpha", [0.3, 0.6, 1.0]), sigma=0.1)
    assert np.array_equal(a.count, b.count.T)
    # a parameter along both axes: one model per point
    c = maps.stable_count("primary", ("alpha", [0.3, 1.0]), ("eta_bar", [0.5, 2.0]), sigma=0.1, F=200.0)
    pr = primary(Model(Params(alpha=0.3, eta_bar=0.5), n_modes=2), 1)
    assert c.count[0, 0] == int(pr.branches(np.array([0.1]), 200.0).stable_count[0])


def test_hb_map_agrees_with_the_mms_away_from_the_boundaries():
    mm = maps.stable_count("primary", ("sigma", SIG), ("F", FS), params=P)
    mh = maps.stable_count("primary", ("sigma", SIG), ("F", FS), params=P, method="hb")
    differ = mm.count != mh.count
    assert differ.mean() <= 0.05
    # where they differ, the MMS count changes within one grid step (a fold is near)
    for j, i in zip(*np.nonzero(differ)):
        row = mm.count[j]
        assert row[max(i - 1, 0):i + 2].min() != row[max(i - 1, 0):i + 2].max()


def test_hb_map_rows_step_coarse_enough_and_fine_enough(monkeypatch):
    # a map's rows are continued with steps of maps.DS_MAP (coarser than a plotted curve);
    # through the onset of bistability (a cusp: the fold pair is born within a grid step) the
    # counts are those of rows stepped four times finer, in sigma (frequency rows) and in F
    # (force rows)
    sig, Fs = np.linspace(-0.2, 0.1, 31), np.geomspace(60.0, 200.0, 8)
    kw = dict(params=P, method="hb", progress=False)
    coarse = [maps.stable_count("primary", ("sigma", sig), ("F", Fs), **kw),
              maps.stable_count("primary", ("F", Fs), ("sigma", sig[::5]), **kw)]
    monkeypatch.setattr(maps, "DS_MAP", maps.DS_MAP / 4)
    fine = [maps.stable_count("primary", ("sigma", sig), ("F", Fs), **kw),
            maps.stable_count("primary", ("F", Fs), ("sigma", sig[::5]), **kw)]
    for c, f in zip(coarse, fine):
        assert c.fraction(2) > 0 and c.fraction(1) > 0
        assert np.array_equal(c.count, f.count) and np.array_equal(c.undetermined, f.undetermined)
    assert np.array_equal(coarse[0].count[:, ::5], coarse[1].count.T)


def test_subharmonic_existence_region_and_its_exact_stability():
    x, y = ("sigma", np.linspace(-1.0, 3.0, 9)), ("Lambda", [0.6, 1.0])
    kw = dict(params=Params(alpha=0.5, u=3.0))
    mm = maps.existence_region(x, y, **kw)
    sb = subharmonic(Model(Params(alpha=0.5, u=3.0), n_modes=2), 1, Lambda=1.0)
    s_min = sb.existence_sigma()[0]
    assert np.array_equal(mm.count[1].astype(bool), x[1] > s_min)
    mh = maps.existence_region(x, y, method="hb", **kw)
    # the harmonic balance finds the stable subharmonic where the MMS has it, near the bound
    inside = (x[1] > s_min + 0.3) & (x[1] < s_min + 2.0)
    assert mh.count[1][inside].all() and not mh.count[1][x[1] < s_min - 0.3].any()


def test_subharmonic_states_warm_started_along_a_row_have_the_cold_verdicts(monkeypatch):
    # the subharmonic map's points take their verdicts warm-started from the last point's
    # states (compare.subharmonic_hb_states(..., previous)): the same verdicts as each state's
    # own cold one, with fewer global searches
    from fracpipe import compare
    from fracpipe.hb import stability
    sb = subharmonic(Model(Params(alpha=0.5, u=3.0), n_modes=2), 1, Lambda=1.0)
    searches = [0]
    search = stability._search

    def counted(*args, **kwargs):
        searches[0] += 1
        return search(*args, **kwargs)
    monkeypatch.setattr(stability, "_search", counted)
    prev, warm, n_sub = (), [], 0
    for s in np.linspace(0.5, 2.5, 5):
        states = compare.subharmonic_hb_states(sb, float(s), prev)
        assert all("floquet" in st.__dict__ for st in states) == bool(prev)   # warm: computed now
        warm.append([(st.period, st.amplitude(1, 1), st.stable, st.floquet.unstable) for st in states])
        n_sub += sum(st.period == 3 for st in states)
        prev = states
    n_warm, searches[0] = searches[0], 0
    cold = []
    for s in np.linspace(0.5, 2.5, 5):
        states = compare.subharmonic_hb_states(sb, float(s))
        assert not any("floquet" in st.__dict__ for st in states)   # each when first asked for
        cold.append([(st.period, st.amplitude(1, 1), st.stable, st.floquet.unstable) for st in states])
    assert warm == cold and n_sub >= 8 and any(st[2] for row in cold for st in row if st[0] == 3)
    assert n_warm < searches[0] // 2
    with pytest.raises(ValueError, match="previous"):
        compare.subharmonic_hb_states(sb, 1.0, previous=3)
    with pytest.raises(ValueError, match="previous"):
        compare.subharmonic_hb_states(sb, 1.0, previous=[1.0])


def _rows_map(executor=None):
    return maps.stable_count("primary", ("sigma", SIG), ("F", FS[:3]), params=P, method="hb", executor=executor)


def test_results_do_not_depend_on_the_executor():
    serial = _rows_map()
    with concurrent.futures.ProcessPoolExecutor(2) as ex:
        pool = _rows_map(ex)
    assert np.array_equal(serial.count, pool.count)
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
            distributed.Client(cl) as client:
        dask = _rows_map(client.get_executor())
    assert np.array_equal(serial.count, dask.count)


def test_a_failing_point_raises_its_own_error_naming_the_point():
    args = ("primary", ("sigma", SIG), ("u", [2.0, 3.5]))
    with pytest.raises(ValueError, match="u=3.5") as e:
        maps.stable_count(*args, F=10.0)
    assert any("u=3.5" in n for n in getattr(e.value, "__notes__", []))
    with concurrent.futures.ProcessPoolExecutor(2) as ex, pytest.raises(ValueError) as e2:
        maps.stable_count(*args, F=10.0, executor=ex)
    assert any("u=3.5" in n for n in getattr(e2.value, "__notes__", []))


@pytest.mark.parametrize("call, fragment", [
    (lambda: maps.stable_count("bogus", ("sigma", SIG), ("F", FS)), "kind"),
    (lambda: maps.stable_count("primary", ("sigma", SIG), ("F", FS), method="rk4"), "method"),
    (lambda: maps.stable_count("primary", ("sigma", SIG), ("alfa", [0.3])), "alfa"),
    (lambda: maps.stable_count("primary", ("sigma", []), ("F", FS)), "empty"),
    (lambda: maps.stable_count("primary", ("sigma", [0.0, np.nan]), ("F", FS)), "finite"),
    (lambda: maps.stable_count("primary", ("sigma", SIG), ("alpha", [0.5, 1.5]), F=10.0), "alpha"),
    (lambda: maps.stable_count("primary", ("sigma", SIG), ("F", [-1.0, 10.0])), "F"),
    (lambda: maps.stable_count("primary", ("sigma", SIG), ("sigma", SIG)), "both"),
    (lambda: maps.stable_count("primary", ("alpha", [0.5]), ("F", FS)), "sigma"),
    (lambda: maps.stable_count("primary", ("sigma", SIG), ("alpha", [0.5])), "F"),
    (lambda: maps.stable_count("primary", ("sigma", SIG), ("Lambda", [1.0])), "Lambda"),
    (lambda: maps.stable_count("subharmonic", ("F", FS), ("Lambda", [1.0]), sigma=0.0), "F and Lambda"),
    (lambda: maps.stable_count("primary", ("sigma", SIG), ("F", FS), executor=4), "executor"),
    (lambda: maps.stable_count("primary", ("sigma", SIG), "F"), "pair"),
    (lambda: maps.stable_count("primary", ("sigma", np.zeros(1000)), ("F", np.ones(1000))), "max_points"),
])
def test_bad_input(call, fragment):
    with pytest.raises(ValueError, match=fragment):
        call()


def test_map_csv_and_plot(tmp_path):
    m = maps.stable_count("primary", ("sigma", SIG), ("F", FS), params=P)
    text = m.to_csv()
    assert text.count("\n") == 2 + SIG.size * FS.size and "sigma,F,stable_states" in text
    m.to_csv(tmp_path / "m.csv")
    assert (tmp_path / "m.csv").read_text() == text
    with pytest.raises(ValueError, match="path"):
        m.to_csv(tmp_path / "missing" / "m.csv")
    ax = m.plot()
    assert ax.get_xlabel() == r"$\sigma$" and ax.get_ylabel() == r"$\bar F$"


# ---------------------------------------------------------------- the parallel helper itself
class CountingPool(concurrent.futures.ThreadPoolExecutor):
    submitted = 0

    def submit(self, *a, **k):
        CountingPool.submitted += 1
        return super().submit(*a, **k)


def _square(x):
    return x * x


def test_map_items_keeps_the_order_and_chunks():
    items = list(range(23))
    with CountingPool(2) as ex:
        CountingPool.submitted = 0
        out = map_items(_square, items, executor=ex, chunksize=5)
    assert out == [x * x for x in items] and CountingPool.submitted == 5
    assert map_items(_square, items) == out
    with CountingPool(2) as ex:
        CountingPool.submitted = 0
        map_items(_square, items, executor=ex)                       # default: about 4 chunks per worker
    assert CountingPool.submitted == 8
    with pytest.raises(ValueError, match="chunksize"):
        map_items(_square, items, chunksize=0)


def test_progress_bar(capsys):
    map_items(_square, range(10), chunksize=2, progress=True, desc="squares")
    assert "squares" in capsys.readouterr().err
    map_items(_square, range(10), chunksize=2, progress=False)
    assert capsys.readouterr().err == ""


def test_executors_on_the_sweeps():
    from fracpipe.simulate import sweep
    m = Model(Params(), n_modes=2)
    pr = primary(m, 1)
    betas = np.linspace(0.1, 0.9, 6)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        serial = pr.response_vs("beta", betas, 0.1, 10.0)
        with concurrent.futures.ProcessPoolExecutor(2) as ex:
            pooled = pr.response_vs("beta", betas, 0.1, 10.0, executor=ex)
            runs = sweep(m, 10.0, [6.7, 6.8], settle_periods=10, chain=False, executor=ex)
    assert np.array_equal(serial.a, pooled.a, equal_nan=True)
    alone = sweep(m, 10.0, [6.7, 6.8], settle_periods=10, chain=False)
    assert [r.amplitude[0, 0] for r in runs] == [r.amplitude[0, 0] for r in alone]
    with pytest.raises(ValueError, match="chain"):
        sweep(m, 10.0, [6.7], executor=concurrent.futures.ThreadPoolExecutor(1))
