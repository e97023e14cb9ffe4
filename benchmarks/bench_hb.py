"""Harmonic balance (fracpipe.hb) against time integration and against pyHarm.

Run:  python -m pip install -r benchmarks/requirements.txt && python benchmarks/bench_hb.py

Everything is measured here, in one process, one after the other; nothing is extrapolated.

* ``hb_curve_2mode_s``: the two-mode primary response of the HB chapter (α = 0.3, F̄ = 150,
  σ ∈ [−0.4, 0.25], the captions' other parameters), through both folds, H adaptive, with
  Floquet stability at every point, at ``ds_max = 1/40`` (the coarsest round step that still
  gives ≥ 300 points): the best of 3 wall times.  ``hb_curve_default_step_s`` is the same curve
  at the default step (1/60, more points); the simulation ratio uses that one.
* ``hb_point_us``: ``hb_curve_2mode_s`` per point of that curve, in µs: the cost of one
  continuation point with its certified Floquet verdict.
* ``hb_kernel_point_us`` and ``hb_python_point_us``: that curve again (best of 3) with every
  compiled kernel that Python calls (the dispatchers of ``fracpipe.hb.compiled`` and
  ``fracpipe.mms.compiled``) timed around its call: the time inside the kernels per point, and
  the rest (Python) per point; the three longest kernels are printed.  The kernels' share is
  the floor that trimming Python cannot go below: ``hb_curve_2mode_s`` ≤ 0.1 for 308 points is
  325 µs a point.
* ``floquet_point_us`` and ``floquet_kernel_speedup``: the certified Floquet analysis of every
  state of that curve, warm-started from the previous one as the continuation does, with the
  compiled kernels (``fracpipe.hb.compiled``, the default) and with the NumPy reference
  (``kernel="numpy"``), alternately in one run (best of 3 each): the cost per state with the
  kernels, and the ratio numpy / compiled.
* ``superharmonic_floquet_point_us`` and ``certificate_edge_speedup``: the Floquet analysis of
  every state of the hb chapter's two-mode superharmonic curve (a Hill problem of 54–66
  unknowns in a strip of height ≈ 2, where the certificate's rectangle is long and thin), per
  state, and the ratio (right edge ρ as before the stiffness left its bound) / (ρ as now),
  alternately in one run, best of 3; the verdicts are checked to be the same.
* ``certificate_batch_speedup``: the certificate's first level at every state of that curve
  (its rectangle's 28 Gauss–Kronrod nodes, d log det T at each, and the phase of det T at its
  4 corners), node by node (``compiled.dlogdet``, ``compiled.phase``) / in one batch
  (``compiled._dlog_batch``, what ``compiled.winding`` does since 2026-12-21), alternately in
  one run, best of 3; the values are checked to be the same to the last bit.
* ``certificate_point_us`` and ``certificate_first_level_states``: that batch per state, and
  the number of states whose certificate the first level settles (all four edges within the
  tolerance at once: no segment halved).  For those states the batch is the whole certificate,
  the least the quadrature's rule can evaluate, so it is the certificate's share of
  ``floquet_point_us`` that no reorganisation of the kernels removes.  ``refine_point_us``:
  the other compiled part of a warm Floquet analysis, Newton's method on the previous state's
  roots (``compiled.refine``, 30 steps at most, as ``floquet_warm`` starts), per state, timed
  in the same rounds.
* ``residual_kernel_speedup``: the residual, its Jacobian and ∂R/∂Ω at every state of that
  curve (what one corrector iteration of the continuation in Ω evaluates), NumPy reference /
  compiled kernel (``fracpipe.hb.compiled.hb_evaluate``), alternately in one run, best of 3.
* ``speedup_vs_simulation``: every *stable* state of that curve (time integration cannot hold
  an unstable one) computed again by the fast Caputo integrator, each run started on the HB
  state itself (the most favourable start) and measured after the settling time.  The settling
  time and step are the cheapest on a ladder that reach the target amplitude accuracy
  (0.1 %, checked against HB on every point of the calibration subset); the HB states are
  far more accurate (residual 1e-10, harmonics to 1e-8), so the ratio is a lower bound.  The
  ratio is (time of all those simulations) / (time of the HB curve with all its states).
* ``speedup_vs_pyharm``: the α = 1 single-mode case of the same model (the fractional term is
  then a viscous damper) traced by pyHarm's arclength continuation (Newton–Raphson corrector)
  and by fracpipe's continuation over the same Ω interval, with the same harmonics 0 … H
  (H = what fracpipe's adaptive choice settles on), the same time grid, the same residual
  tolerance, and the same number of points (pyHarm's constant step is calibrated to it first;
  the timed run is the second).  pyHarm's time excludes building the Maestro; fracpipe's
  includes the Floquet stability of every point, which pyHarm does not compute.  The
  amplitudes of the two are compared at pyHarm's Ω values.

The last line is one JSON object.
"""
import time

import numpy as np

from fracpipe import Model, Params, hb, primary
from fracpipe.simulate import steady_response
from timing import alternately, best_of, emit, kernels_timed

BASE = Params(eps=0.005, gamma=1.0, chi=1.0, eta_bar=1.0, beta=0.7, u=2.0, alpha=0.3, xi0=0.5)
F_P, SIGMA = 150.0, (-0.4, 0.25)
DS_300 = 1 / 40
TARGET = 1e-3


def simulate(model, state, settle, steps):
    y0, v0 = state.initial_state()
    r = steady_response(model, state.F, state.Omega, settle_periods=settle, measure_periods=4,
                        steps_per_period=steps, y0=y0, v0=v0)
    return float(r.amplitude[0, 0])


def bench_simulation(model, curve, t_hb):
    stable = [i for i in range(len(curve.x)) if curve.stable[i]]
    states = [curve.source.states[i] for i in stable]
    ref = np.array([curve.a[i] for i in stable])
    calib = np.linspace(0, len(states) - 1, 8).round().astype(int)
    ladder = ((40, 256), (160, 512), (320, 1024), (320, 2048), (640, 2048))
    chosen, reached = None, None
    for settle, steps in ladder:
        err = max(abs(simulate(model, states[k], settle, steps) / ref[k] - 1) for k in calib)
        print(f"  simulation ladder: settle {settle:4d} periods, {steps:4d} steps/period: "
              f"max error on the calibration subset {err:.2e}", flush=True)
        chosen, reached = (settle, steps), err
        if err <= TARGET:
            break
    else:
        print(f"  (the target {TARGET:g} is not reached on the ladder: the last rung is used and the "
              f"accuracy it reaches, {reached:.1e}, is reported)")
    settle, steps = chosen
    t0 = time.perf_counter()
    amps = np.array([simulate(model, s, settle, steps) for s in states])
    t_sim = time.perf_counter() - t0
    err = np.abs(amps / ref - 1)
    print(f"time integration of the {len(states)} stable states (settle {settle}, {steps} steps/period): "
          f"{t_sim:.2f} s; amplitude error vs HB: max {err.max():.2e}, median {np.median(err):.2e}")
    return t_sim / t_hb, dict(settle=settle, steps=steps, n=len(states), t_sim=round(t_sim, 2),
                              target=TARGET, calibration_error=float(f"{reached:.3g}"),
                              max_err=float(f"{err.max():.3g}"), median_err=float(f"{np.median(err):.3g}"))


def bench_kernel_share(model):
    """The coarse curve (best of 3) with the compiled kernels that Python calls timed around each
    call: (µs a point inside them, µs a point outside them, points)."""
    best = None
    for _ in range(3):
        with kernels_timed() as spent:
            t0 = time.perf_counter()
            c = primary(model).frequency_response(F_P, SIGMA, method="hb", ds_max=DS_300)
            t = time.perf_counter() - t0
        if best is None or t < best[0]:
            best = (t, dict(spent), len(c.x))
    t, per, n = best
    inside = sum(per.values())
    top = sorted(per.items(), key=lambda kv: -kv[1])[:3]
    print(f"the curve with its kernels timed: {t:.3f} s for {n} points, {inside / n * 1e6:.1f} µs a point "
          f"inside the compiled kernels ({', '.join(f'{k} {v / n * 1e6:.1f}' for k, v in top)}), "
          f"{(t - inside) / n * 1e6:.1f} µs a point outside them", flush=True)
    return inside / n * 1e6, (t - inside) / n * 1e6, n


def bench_floquet(curve):
    """The Floquet analysis of every state of ``curve``, warm-started along it, per kernel."""
    states = curve.source.states

    def run(kernel):
        prev = None
        for st in states:
            prev = hb.floquet(st, prev, kernel=kernel)
        return prev

    times = alternately(run, ("numba", "numpy"))
    print(f"Floquet analysis of the {len(states)} states: compiled kernels {times['numba']:.3f} s, "
          f"NumPy reference {times['numpy']:.3f} s", flush=True)
    return times["numba"] / len(states) * 1e6, times["numpy"] / times["numba"]


def bench_certificate_batch(curve):
    """The certificate's first level (28 nodes and 4 corners) at every state of ``curve``, node
    by node and in one batch, alternately; the values must be the same bits.  Also how many
    states the first level settles (``compiled.winding`` with one level: status 0 when all four
    edges pass the tolerance at once, as ``floquet_warm`` calls it otherwise), so that the batch
    is the whole of their certificate; and the Newton refinement that starts each warm analysis
    (``compiled.refine`` on the previous state's roots), timed in the same rounds: (node by node
    / batch, µs a state in one batch, states settled at the first level, µs a state refining)."""
    from fracpipe.hb import compiled, stability
    cases, starts = [], []
    first = 0
    prev = None
    for st in curve.source.states:
        P = stability._hill(st)
        start = stability._carried(prev, P)
        if start is not None:
            starts.append((start[0], np.ascontiguousarray(start[1]), P.args))
        f = prev = st.floquet
        lams = f._track[1]
        c = stability._place(P, lams)
        rho = stability._rho(P)
        eps = 0.5 * stability.MARGIN * (1.0 + P.w)
        corners = stability._corners(c, P.height, eps, rho)
        za, zb = corners, np.roll(corners, -1)
        mid, half = 0.5 * (za + zb), 0.5 * (zb - za)
        nodes = (mid[:, None] + half[:, None] * stability._GK_X[None]).ravel()
        h = P.height
        known = np.r_[lams, lams + 1j * h, lams - 1j * h]
        cases.append((nodes, corners, known, P.args))
        status, _, _ = compiled.winding(za, zb, known, stability._WIND_TOL, 1, stability._MAX_BAD, stability._GK_X,
                                        stability._GK_WK, stability._GK_WG, *P.args)
        first += status == 0
    out = {}

    def run(way):
        if way == "refine":
            for lams, V, args in starts:
                compiled.refine(lams, V, *args, 30)
            return
        res = []
        for nodes, corners, known, args in cases:
            if way == "nodes":
                g, _ = compiled.dlogdet(nodes, known, *args)
                res.append((g, compiled.phase(corners, *args)))
            else:
                g, _, sign = compiled._dlog_batch(np.r_[nodes, corners], known, *args)
                res.append((g[:nodes.size], sign[nodes.size:]))
        out[way] = res

    times = alternately(run, ("nodes", "batch", "refine"))
    assert all(np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]) for a, b in zip(out["nodes"], out["batch"]))
    print(f"certificate's first level at the {len(cases)} states: node by node {times['nodes'] * 1e3:.1f} ms, "
          f"in one batch {times['batch'] * 1e3:.1f} ms (the same bits); it settles the certificate "
          f"of {first} of them, {times['batch'] / len(cases) * 1e6:.1f} µs a state; the Newton refinement of "
          f"the previous state's roots {times['refine'] / len(starts) * 1e6:.1f} µs a state", flush=True)
    return (times["nodes"] / times["batch"], times["batch"] / len(cases) * 1e6, first,
            times["refine"] / len(starts) * 1e6)


def bench_certificate_edge():
    """The Floquet analysis of every state of the hb chapter's two-mode superharmonic curve
    (u = 3, α = 0.5, F̄ from the one-mode peak at Λ₁ = 1, σ ∈ [−0.45, 0.35]: a Hill problem of
    54–66 unknowns, a strip of height 2Ω/ν ≈ 2), warm-started along it, with the certificate's
    right edge ρ as it is (``stability._rho``) and as it was before the stiffness left the bound
    (``stability._reach``, put in its place for the run), alternately; the verdicts must agree."""
    from fracpipe import superharmonic
    from fracpipe.hb import stability
    p = BASE.replace(u=3.0, alpha=0.5)
    sh1 = superharmonic(Model(p, n_modes=1), Lambda=1.0)
    F = float(sh1.force(sh1.peak()[0]))
    states = superharmonic(Model(p, n_modes=2), F=F).frequency_response(
        (-0.45, 0.35), method="hb").source.states
    rho = stability._rho
    verdicts = {}

    def run(edge):
        stability._rho = rho if edge == "now" else stability._reach
        try:
            prev, out = None, []
            for st in states:
                prev = hb.floquet(st, prev)
                out.append((prev.stable, prev.unstable))
            verdicts[edge] = out
        finally:
            stability._rho = rho

    times = alternately(run, ("now", "before"))
    assert verdicts["now"] == verdicts["before"]
    print(f"Floquet analysis of the {len(states)} superharmonic states: right edge as now "
          f"{times['now']:.3f} s, as before {times['before']:.3f} s (the same verdicts)", flush=True)
    return times["now"] / len(states) * 1e6, times["before"] / times["now"]


def bench_residual(curve):
    """The residual, Jacobian and dR/dΩ at every state of ``curve`` (one corrector iteration
    each, as the continuation in Ω asks for them), compiled and NumPy, alternately (best of 3)."""
    from fracpipe.hb.residual import HBSystem
    states = curve.source.states
    systems = {k: {s.n_harmonics: HBSystem(s.model, s.period, s.n_harmonics, k) for s in states}
               for k in ("numba", "numpy")}

    def run(kernel):
        for s in states:
            sysm = systems[kernel][s.n_harmonics]
            sysm._cache.clear()                      # Ω changes at every corrector iteration
            sysm.evaluate_all(s.x, s.Omega, s.F)

    times = alternately(run, ("numba", "numpy"))
    print(f"residual, Jacobian and dR/dOmega at the {len(states)} states: compiled {times['numba'] * 1e3:.2f} ms, "
          f"NumPy reference {times['numpy'] * 1e3:.2f} ms", flush=True)
    return times["numpy"] / times["numba"]


def bench_pyharm():
    import pyHarm

    m1 = Model(BASE.replace(alpha=1.0), n_modes=1)
    w = float(np.sqrt(m1.c1[0]))
    c1, c3, K, f = float(m1.c1[0]), float(m1.c3[0]), float(m1.cubic[0, 0]), float(m1.force_shape[0])
    lo, hi = w + SIGMA[0], w + SIGMA[1]
    # fracpipe: its own continuation over the same interval (the first point at lo)
    primary(m1).frequency_response(F_P, SIGMA, method="hb")            # warm-up (imports, caches)
    curve, t_fp = best_of(lambda: primary(m1).frequency_response(F_P, SIGMA, method="hb"), repeat=3)
    H = max(s.n_harmonics for s in curve.source.states)
    from fracpipe.hb.residual import n_samples
    nti = n_samples(H)
    n_fp = len(curve.x)
    # the residual tolerance: fracpipe's is 1e-10 relative to the force, pyHarm's is absolute
    tol_abs = 1e-10 * F_P * abs(f)

    def maestro(ds):
        inp = {
            "analysis": {"FRF": {
                "study": "frf", "puls_inf": lo, "puls_sup": hi, "ds0": ds, "ds_min": 1e-12, "ds_max": ds,
                "sign_ds": 1, "verbose": False, "stepsizer": "constant", "predictor": "tangent",
                "corrector": "arc_length", "preconditioner": "nopreconditioner", "stopper": "bounds",
                "solver": "NewtonRaphson",
                "solver_options": {"tol_residual": tol_abs, "tol_delta_x": 1e-10}}},
            "system": {"type": "Base", "nh": H, "nti": nti},
            "substructures": {"sub1": {"matrix": {"M": np.array([[1.0]]), "C": np.array([[c3]]),
                                                   "K": np.array([[c1]]), "G": np.array([[0.0]])},
                                       "ndofs": 1}},
            "connectors": {
                "loading": {"type": "CosinusForcing", "connect": {"sub1": [0]}, "dirs": [0], "amp": F_P * f},
                "cubic": {"type": "CubicSpring", "connect": {"sub1": [0]}, "dirs": [0], "k": K}},
        }
        return pyHarm.Maestro(inp)

    def run(ds):
        M = maestro(ds)
        t0 = time.perf_counter()
        M.operate()
        t = time.perf_counter() - t0
        sols = [s for s in M.nls["FRF"].SolList if s.flag_accepted]
        return M, sols, t

    ds = 0.01
    _, sols, _ = run(ds)                                            # calibration (and JIT warm-up)
    ds *= len(sols) / n_fp
    M, sols, t_ph = run(ds)
    om = np.array([s.x[-1] for s in sols])
    # harmonic 1 of the displacement: pyHarm orders the unknowns [a0, a1, b1, a2, b2, …, Omega]
    X = np.array([s.x for s in sols])
    a_ph = np.hypot(X[:, 1], X[:, 2])
    # the same states: fracpipe's solve at five of pyHarm's Omega values, same H, started near them
    picks = np.linspace(0, len(om) - 1, 5).round().astype(int)
    dev = max(abs(hb.solve(m1, F_P, float(om[i]), n_harmonics=H, guess=float(a_ph[i])).amplitude(1, 1)
                  / a_ph[i] - 1) for i in picks)
    print(f"alpha = 1, one mode, H = {H}, n_t = {nti}: fracpipe {n_fp} points in {t_fp:.3f} s (with stability); "
          f"pyHarm {len(sols)} points in {t_ph:.3f} s; the two agree to {dev:.1e} at five of pyHarm's points")
    return (t_ph / len(sols)) / (t_fp / n_fp), dict(H=H, n_fp=n_fp, t_fp=t_fp, n_ph=len(sols), t_ph=t_ph, dev=dev)


def main():
    m2 = Model(BASE, n_modes=2)
    primary(m2).frequency_response(F_P, SIGMA, method="hb")            # warm-up
    # the default step (ds_max = 1/60) and the coarsest that still gives >= 300 points
    curve, t_hb = best_of(lambda: primary(m2).frequency_response(F_P, SIGMA, method="hb"), repeat=3)
    coarse, t_coarse = best_of(lambda: primary(m2).frequency_response(F_P, SIGMA, method="hb", ds_max=DS_300), repeat=3)
    for name, c, t in (("default step", curve, t_hb), (f"ds_max = {DS_300:.4g}", coarse, t_coarse)):
        H = max(s.n_harmonics for s in c.source.states)
        print(f"two-mode primary curve, {name}: {len(c.x)} points, folds at sigma = "
              f"{', '.join(f'{x:.5f}' for x in np.sort(c.folds_x))}, H up to {H}: {t:.3f} s "
              f"({t / len(c.x) * 1e3:.2f} ms per point, stability included)", flush=True)
    assert len(coarse.x) >= 300 and len(coarse.folds_x) == 2
    kernel_us, python_us, n_share = bench_kernel_share(m2)
    assert n_share == len(coarse.x)
    fl_us, fl_speed = bench_floquet(coarse)
    res_speed = bench_residual(coarse)
    batch_speed, cert_us, cert_first, refine_us = bench_certificate_batch(coarse)
    edge_us, edge_speed = bench_certificate_edge()
    speed_sim, sim = bench_simulation(m2, curve, t_hb)
    speed_ph, ph = bench_pyharm()
    print(f"speedup vs simulation {speed_sim:.0f}; per point vs pyHarm {speed_ph:.1f}")
    emit({"hb_curve_2mode_s": round(t_coarse, 3), "hb_curve_points": len(coarse.x),
           "hb_point_us": round(t_coarse / len(coarse.x) * 1e6, 1),
           "hb_kernel_point_us": round(kernel_us, 1), "hb_python_point_us": round(python_us, 1),
           "hb_curve_default_step_s": round(t_hb, 3), "hb_curve_default_step_points": len(curve.x),
           "floquet_point_us": round(fl_us, 1), "floquet_kernel_speedup": float(f"{fl_speed:.3g}"),
           "residual_kernel_speedup": float(f"{res_speed:.3g}"),
           "certificate_batch_speedup": float(f"{batch_speed:.3g}"),
           "certificate_point_us": round(cert_us, 1), "certificate_first_level_states": cert_first,
           "refine_point_us": round(refine_us, 1),
           "superharmonic_floquet_point_us": round(edge_us, 1),
           "certificate_edge_speedup": float(f"{edge_speed:.3g}"),
           "speedup_vs_simulation": float(f"{speed_sim:.3g}"),
           "speedup_vs_pyharm": float(f"{speed_ph:.3g}"),
           "simulation": sim, "pyharm": {k: (float(f"{v:.4g}") if isinstance(v, float) else v)
                                         for k, v in ph.items()}})


if __name__ == "__main__":
    main()
