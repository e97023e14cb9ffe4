"""Maps of stable states: the vectorised MMS, the harmonic balance, and the executors.

Run:  python benchmarks/bench_maps.py        (dask[distributed] and tqdm are in requirements.txt)

Everything is measured here, in one run, one after the other (best of ``REPEAT`` for each):

* ``mms_map_points_per_s``: a 201 x 101 map of the two-mode primary resonance over (σ, F̄) by
  the multiple-scales slow flow, vectorised along σ (grid points per second);
* ``hb_map_points_per_s``: the same resonance on a 41 x 32 grid by harmonic balance, serial
  (one continuation in σ per row, with Floquet stability), grid points per second;
* ``hb_map_kernel_s``: that serial map once more with every compiled kernel that Python calls
  timed around its call (``timing.kernels_timed``): the seconds inside the kernels, the floor
  that trimming Python cannot go below (``hb_map_points_per_s`` ≥ 1000 is 1.31 s for its
  1312 points);
* ``scaling_2_workers``: serial time / time on a ``ProcessPoolExecutor(2)`` for that HB map
  (target ≥ 1.7 on 2 cores); the pool is started before the clock, and the serial and pool
  runs alternate round by round (best of 3 each; ``hb_map_points_per_s`` is from the same
  serial runs), so that the machine's drift between minutes does not enter the ratio;
* ``dask_overhead``: time on a 2-worker ``distributed.LocalCluster`` (one thread each) /
  time on the process pool, for the same map (target ≤ 1.3); the cluster is started, and
  its workers have imported fracpipe, before the clock.

* ``hb_sub_map_s`` and ``phase_merge_speedup``: a 6 x 6 subharmonic map over (α, Λ₁) by
  harmonic balance, serial, where each grid point switches from the harmonic state at several
  guesses and phases; the seconds, and the ratio (every phase taken through the raise of H) /
  (phases merged where their Newton answers agree at the first H, or agree with a time-shifted
  copy of one, as ``hb.solve`` does),
  alternately in one run; the two maps are checked to be identical.

* ``grid_rows_speedup``: the rows of the hb chapter's error maps (ten primary curves over σ at
  F̄ from 5 to 400, 53 grid detunings; eight superharmonic ones, 33), each a continuation
  followed by its certified states at the grid values (``compare.on_grid``): continued with a
  Floquet verdict at every step / continued without verdicts (``stability=False``), the grid
  states certified from value to value (``hb.grid_states``); alternately in one run, best of
  ``REPEAT``, the grid states checked to be identical (amplitudes bit for bit, verdicts).

The three HB maps are checked to be identical.  The last line is one JSON object.
"""
import concurrent.futures
import time

import numpy as np

from fracpipe import Params, maps
from timing import alternately, best_of, emit, kernels_timed

P = Params(alpha=0.3)
REPEAT = 2


def best(fn):
    return best_of(fn, repeat=REPEAT)


def _warm(_):
    """One small HB row in a worker: imports and first-call costs before the clock."""
    maps.stable_count("primary", ("sigma", np.linspace(-0.1, 0.1, 3)), ("F", [50.0]), params=P, method="hb",
                      progress=False)
    return 0


def bench_phase_merge():
    """The beyond chapter's subharmonic map over (α, Λ₁) at σ = 2 (6 x 6, u = 3) by harmonic
    balance, serial, with the phases of each switching guess merged where their Newton answers
    agree at the first H, or one agrees with a time-shifted copy of another
    (``fracpipe.hb.solve.SAME_START``, as the package does), and with every
    phase taken through the raise of H (the threshold set to -1 for the run), alternately;
    the two maps must be identical.  Returns (ratio every / merged, seconds merged)."""
    import sys
    sv = sys.modules["fracpipe.hb.solve"]
    same_start = sv.SAME_START
    sub = Params(u=3.0, alpha=0.5)
    counts = {}

    def run(option):
        sv.SAME_START = same_start if option == "merged" else -1.0
        try:
            counts[option] = maps.stable_count("subharmonic", ("alpha", np.linspace(0.2, 1.0, 6)),
                                               ("Lambda", np.linspace(0.2, 2.0, 6)), params=sub,
                                               sigma=2.0, method="hb", progress=False).count
        finally:
            sv.SAME_START = same_start

    times = alternately(run, ("merged", "every"), repeat=REPEAT)
    assert np.array_equal(counts["merged"], counts["every"])
    print(f"HB subharmonic map 6 x 6: phases merged {times['merged']:.2f} s, every phase to the end "
          f"{times['every']:.2f} s (the same map)", flush=True)
    return times["every"] / times["merged"], times["merged"]


def bench_grid_rows():
    """The hb chapter's error-map rows with and without verdicts along the continuation (module
    text); returns the ratio with / without and the seconds without."""
    from fracpipe import Model, compare, primary, superharmonic
    m_p = Model(P.replace(u=2.0), n_modes=2)
    sig_p, F_p = np.linspace(-0.4, 0.25, 53), np.geomspace(5.0, 400.0, 10)
    sup = P.replace(u=3.0, alpha=0.5)
    m_s = Model(sup, n_modes=2)
    sh1 = superharmonic(Model(sup, n_modes=1), Lambda=1.0)
    peak = sh1.peak()[0]
    F_s = [abs(float(superharmonic(Model(sup, n_modes=1), 1, Lambda=L).force(peak)))
           for L in np.geomspace(0.1, 1.2, 8)]
    sig_s = np.linspace(-0.45, 0.35, 33)
    grids = {}

    def run(option):
        flag = option == "with"
        out = []
        for F in F_p:
            c = primary(m_p, 1).frequency_response(F, (sig_p[0], sig_p[-1]), method="hb", ds_max=1 / 40,
                                                   stability=flag)
            out.append(compare.on_grid(c, sig_p))
        for F in F_s:
            c = superharmonic(m_s, F=F).frequency_response((-0.45, 0.35), method="hb", ds_max=1 / 20,
                                                          stability=flag)
            out.append(compare.on_grid(c, sig_s))
        grids[option] = out

    times = alternately(run, ("with", "without"), repeat=REPEAT)
    for a, b in zip(grids["with"], grids["without"]):
        assert np.array_equal(a.x, b.x) and np.array_equal(a.a, b.a) and np.array_equal(a.stable, b.stable)
    print(f"error-map rows of the hb chapter: verdicts along the way {times['with']:.2f} s, "
          f"at the grid values only {times['without']:.2f} s (the same grid states)", flush=True)
    return times["with"] / times["without"], times["without"]


def main():
    sig_m, F_m = np.linspace(-0.4, 0.4, 201), np.geomspace(5.0, 400.0, 101)
    maps.stable_count("primary", ("sigma", sig_m[:5]), ("F", F_m[:2]), params=P)
    mm, t_mms = best(lambda: maps.stable_count("primary", ("sigma", sig_m), ("F", F_m), params=P))
    n_mms = mm.count.size
    print(f"MMS map {F_m.size} x {sig_m.size}: {t_mms:.3f} s, {n_mms / t_mms:.3g} points/s; "
          f"bistable on {mm.fraction(2) * 100:.1f} %", flush=True)

    sig, Fs = np.linspace(-0.4, 0.4, 41), np.geomspace(20.0, 400.0, 32)
    args = ("primary", ("sigma", sig), ("F", Fs))
    kw = dict(params=P, method="hb", progress=False)
    maps.stable_count("primary", ("sigma", sig), ("F", Fs[:1]), params=P, method="hb")     # warm-up
    # serial and on the pool in turn, round by round (best of 3 each), so that a machine whose
    # speed drifts between minutes slows both alike and the scaling compares like with like
    found = {}
    with concurrent.futures.ProcessPoolExecutor(2) as ex:
        list(ex.map(_warm, range(4), chunksize=1))

        def run(way):
            found[way] = maps.stable_count(*args, executor=ex if way == "pool" else None, **kw)

        times = alternately(run, ("serial", "pool"), repeat=3)
    serial, pool = found["serial"], found["pool"]
    t_serial, t_pool = times["serial"], times["pool"]
    n_hb = serial.count.size
    print(f"HB map {Fs.size} x {sig.size}, serial: {t_serial:.2f} s, {n_hb / t_serial:.3g} points/s; "
          f"agrees with the MMS map on {np.mean(serial.count == maps.stable_count(*args, params=P).count) * 100:.1f} %",
          flush=True)
    print(f"HB map on a ProcessPoolExecutor(2), in the same rounds: {t_pool:.2f} s, scaling {t_serial / t_pool:.2f}",
          flush=True)
    with kernels_timed() as spent:
        t0 = time.perf_counter()
        again = maps.stable_count(*args, **kw)
        t_timed = time.perf_counter() - t0
    assert np.array_equal(again.count, serial.count)
    inside = sum(spent.values())
    top = sorted(spent.items(), key=lambda kv: -kv[1])[:3]
    print(f"HB map with its kernels timed: {t_timed:.2f} s, of which {inside:.2f} s inside the compiled kernels "
          f"({', '.join(f'{k} {v:.2f}' for k, v in top)}): at most {n_hb / inside:.3g} points/s "
          f"with every line of Python free", flush=True)
    from distributed import Client, LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        client.run(_warm, 0)
        dask, t_dask = best(lambda: maps.stable_count(*args, executor=client.get_executor(), **kw))
    print(f"HB map on a 2-worker Dask LocalCluster: {t_dask:.2f} s, {t_dask / t_pool:.2f} x the process pool",
          flush=True)
    same = bool(np.array_equal(serial.count, pool.count) and np.array_equal(serial.count, dask.count))
    print(f"identical maps on the three executors: {same}")
    merge, t_sub = bench_phase_merge()
    rows, t_rows = bench_grid_rows()
    emit({"mms_map_points_per_s": float(f"{n_mms / t_mms:.3g}"),
           "hb_map_points_per_s": float(f"{n_hb / t_serial:.3g}"),
           "scaling_2_workers": round(t_serial / t_pool, 2), "dask_overhead": round(t_dask / t_pool, 2),
           "identical": same, "hb_map_serial_s": round(t_serial, 2),
           "hb_map_kernel_s": round(inside, 2), "mms_map_s": round(t_mms, 3),
           "hb_sub_map_s": round(t_sub, 2), "phase_merge_speedup": round(merge, 2),
           "grid_rows_s": round(t_rows, 2), "grid_rows_speedup": round(rows, 2)})


if __name__ == "__main__":
    main()
