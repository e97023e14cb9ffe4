"""Fast Caputo integrator (BDF2 convolution quadrature, FFT-blocked memory) against
a plain O(N²) Grünwald–Letnikov scheme and the peers pycaputo and fodeint.

Run:  python -m pip install -r benchmarks/requirements.txt && python benchmarks/bench_integrator.py

Problem: D^α y = −λ y, y(0) = 1 on [0, 1] (λ = 1), exact y = E_α(−t^α) from
pymittagleffler, at α = 0.3, 0.5, 0.8.  All methods run here, in one process, one after
the other.  "Equal accuracy" compares the fast integrator at N = 2^16 with each other
method at the N it would need for the same error: that N and its time are extrapolated
from each method's measured error and time on a range of N (power-law fits, printed).
The last line is one JSON object.
"""
import json
import time

import numpy as np
import pymittagleffler as pml

from fracpipe import Model, Params
from fracpipe.cq import bdf2_weights, relaxation
from fracpipe.simulate import gl_weights, integrate_cq

LAM, T = 1.0, 1.0


def exact(alpha, t):
    return float(np.real(pml.mittag_leffler(-LAM * t**alpha, alpha, 1.0)))


def timed(fn, *a, repeat=1):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn(*a)
        best = min(best, time.perf_counter() - t0)
    return out, best


def gl_plain(alpha, N):
    """First-order Grünwald–Letnikov, full O(N²) history."""
    h = T / N
    w = gl_weights(alpha, N + 1) * h ** (-alpha)
    u = np.zeros(N + 1)
    for n in range(1, N + 1):
        hist = np.dot(w[n:0:-1], u[:n])
        u[n] = (-LAM - hist) / (w[0] + LAM)
    return 1.0 + u[-1], T


def pycaputo_trap(alpha, N):
    from pycaputo.controller import make_fixed_controller
    from pycaputo.derivatives import CaputoDerivative
    from pycaputo.fode import caputo
    from pycaputo.stepping import evolve

    m = caputo.Trapezoidal(ds=(CaputoDerivative(alpha),), control=make_fixed_controller(T / N, tstart=0.0, tfinal=T),
                           source=lambda t, y: -LAM * y, y0=(np.array([1.0]),),
                           source_jac=lambda t, y: -LAM * np.eye(1))
    last = None
    for ev in evolve(m):
        if hasattr(ev, "y"):
            last = ev
    return float(np.ravel(last.y)[0]), float(last.t)


def fodeint_euler(alpha, N):
    import fodeint

    ts = np.linspace(0.0, T, N + 1)
    y = fodeint.fodeint(alpha, lambda y, t: -LAM * y, np.array([1.0]), ts)
    return float(y[-1, 0]), T


def fit(Ns, vals):
    """v ≈ C N^p: returns (C, p)."""
    p, logc = np.polyfit(np.log(Ns), np.log(vals), 1)
    return float(np.exp(logc)), float(p)


def main():
    rows = []
    orders = {}
    speedups = {"gl_plain": [], "pycaputo": [], "fodeint": []}
    relaxation(0.5, LAM, T, 64)  # compile
    for alpha in (0.3, 0.5, 0.8):
        Ns = [2**k for k in range(10, 17)]
        errs, times = [], []
        for N in Ns:
            y, t = timed(lambda: relaxation(alpha, LAM, T, N)[-1], repeat=2)
            errs.append(abs(y - exact(alpha, T)))
            times.append(t)
        order = -fit(Ns, errs)[1]
        orders[alpha] = order
        e_ref, t_ref = errs[-1], times[-1]
        rows.append((alpha, "fracpipe CQ (BDF2, FFT)", 2**16, e_ref, t_ref, order, 1.0))
        peers = [("gl_plain", "plain GL O(N^2)", gl_plain, [2**9, 2**10, 2**11, 2**12]),
                 ("pycaputo", "pycaputo Trapezoidal", pycaputo_trap, [2**7, 2**8, 2**9, 2**10]),
                 ("fodeint", "fodeint Euler", fodeint_euler, [2**11, 2**12, 2**13, 2**14])]
        for key, label, fn, Np in peers:
            e, tt = [], []
            for N in Np:
                (y, tend), t = timed(fn, alpha, N)
                e.append(abs(y - exact(alpha, tend)))
                tt.append(t)
            Ce, pe = fit(Np, e)
            Ct, pt = fit(Np, tt)
            pt = max(pt, 1.0)  # a stepping method is at least linear in N; small-N overheads fit flatter
            if -pe < 0.5:  # no convergence measured: no extrapolation
                rows.append((alpha, label + " (no convergence)", 0, e[-1], tt[-1], -pe, float("nan")))
                continue
            N_eq = (Ce / e_ref) ** (1.0 / -pe)
            t_eq = Ct * N_eq**pt
            speedups[key].append(t_eq / t_ref)
            rows.append((alpha, label, int(min(N_eq, 1e18)), e_ref, t_eq, -pe, t_eq / t_ref))
    # the 2-mode Galerkin system at N = 2^20, and the growth per 4x N
    m = Model(Params(alpha=0.5), n_modes=2)
    integrate_cq(m, 1.0, 1e-3, F=10.0, Omega=6.8)
    tN = {}
    for k in (16, 18, 20):
        n = 2**k
        _, tN[k] = timed(lambda: integrate_cq(m, n * 0.005, 0.005, F=10.0, Omega=6.8), repeat=2)
    growth = max(tN[18] / tN[16], tN[20] / tN[18])
    print(f"{'alpha':>5s}  {'method':26s} {'N (equal accuracy)':>20s} {'error':>10s} {'time [s]':>12s} {'order':>6s} {'time / CQ':>10s}")
    for a, lab, N, e, t, o, r in rows:
        print(f"{a:5.2f}  {lab:26s} {N:20.3g} {e:10.2e} {t:12.4g} {o:6.2f} {r:10.3g}")
    print(f"2-mode Galerkin system, fracpipe CQ: N=2^16 {tN[16]:.3f} s, 2^18 {tN[18]:.3f} s, 2^20 {tN[20]:.3f} s; "
          f"growth per 4x N: {tN[18] / tN[16]:.2f}, {tN[20] / tN[18]:.2f}")
    best_peer = min(np.min(speedups["pycaputo"]), np.min(speedups["fodeint"]))
    print(json.dumps({"t_2mode_2p20_s": round(tN[20], 3), "speedup_vs_best_peer_2p16": float(f"{best_peer:.3g}"),
                      "order_min": round(min(orders.values()), 3), "growth_per_4x": round(growth, 2),
                      "orders": {str(k): round(v, 3) for k, v in orders.items()},
                      "speedup_vs_gl_plain_2p16_min": float(f"{min(speedups['gl_plain']):.3g}")}))


if __name__ == "__main__":
    main()
