"""Fast Caputo integrator (BDF2 convolution quadrature, sum-of-exponentials memory) against
a plain O(N²) Grünwald–Letnikov scheme and the peers pycaputo and fodeint.

Run:  python -m pip install -r benchmarks/requirements.txt && python benchmarks/bench_integrator.py

Problem: D^α y = −λ y, y(0) = 1 on [0, 1] (λ = 1), exact y = E_α(−t^α) from
pymittagleffler, at α = 0.3, 0.5, 0.8.  Everything is measured here, in one process, one
after the other; nothing is extrapolated:

* order: the fast integrator at every N = 2^10 … 2^16 (least-squares slope of log error);
* equal accuracy at N = 2^16: each other method runs N = 2^16 steps (time t_p, error e_p);
  the fast integrator runs the smallest N (bisection over integers) whose error is ≤ e_p,
  time t_cq; the speedup is t_p / t_cq (best of several repeats for both);
* the 2-mode Galerkin system (α = 0.5, F̄ = 10, Ω = 6.8, h = 0.005) at N = 2^16, 2^18, 2^20,
  and the time ratio per 4× N.

The peers are given their best chance: pycaputo's Trapezoidal (Garrappa's product
trapezoidal rule) gets an exact solve of its (linear) implicit equation and
``dtinit = h`` (without it ``evolve`` estimates a first step of ~50 h, which caps the
accuracy at ~5e-6); fodeint is used as documented.  The last line is one JSON object.
"""
from dataclasses import dataclass

import numpy as np
import pymittagleffler as pml

from fracpipe import Model, Params, integrate
from fracpipe.simulate.cq import relaxation
from timing import best_of, emit
from fracpipe.simulate.gl import gl_weights

LAM, T = 1.0, 1.0
N_EQ = 2**16


def exact(alpha, t):
    return float(np.real(pml.mittag_leffler(-LAM * t**alpha, alpha, 1.0)))


def cq(alpha, N):
    return relaxation(alpha, LAM, T, N)[-1], T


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

    @dataclass(frozen=True)
    class LinearTrapezoidal(caputo.Trapezoidal):
        def solve(self, t, y0, c, r):  # y = c (−λ y) + r, solved exactly
            return r / (1.0 + c * LAM)

    m = LinearTrapezoidal(ds=(CaputoDerivative(alpha),), control=make_fixed_controller(T / N, tstart=0.0, tfinal=T),
                          source=lambda t, y: -LAM * y, y0=(np.array([1.0]),),
                          source_jac=lambda t, y: -LAM * np.eye(1))
    last = None
    for ev in evolve(m, dtinit=T / N):
        if hasattr(ev, "y"):
            last = ev
    return float(np.ravel(last.y)[0]), float(last.t)


def fodeint_euler(alpha, N):
    import fodeint

    ts = np.linspace(0.0, T, N + 1)
    y = fodeint.fodeint(alpha, lambda y, t: -LAM * y, np.array([1.0]), ts)
    return float(y[-1, 0]), T


def error(fn, alpha, N):
    y, tend = fn(alpha, N)
    return abs(y - exact(alpha, tend))


def cq_at_equal_accuracy(alpha, target):
    """Smallest N with error(cq, N) <= target (errors decrease monotonically here), and its time."""
    lo, hi = 2, 4
    while error(cq, alpha, hi) > target:
        lo, hi = hi, 2 * hi
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if error(cq, alpha, mid) <= target else (mid, hi)
    _, t = best_of(cq, alpha, hi, repeat=7)
    return hi, error(cq, alpha, hi), t


def main():
    rows, orders, speedups = [], {}, {"gl_plain": [], "pycaputo": [], "fodeint": []}
    relaxation(0.5, LAM, T, 64)  # compile
    for alpha in (0.3, 0.5, 0.8):
        Ns = [2**k for k in range(10, 17)]
        errs = [error(cq, alpha, N) for N in Ns]
        orders[alpha] = float(-np.polyfit(np.log(Ns), np.log(errs), 1)[0])
        local = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
        _, t16 = best_of(cq, alpha, N_EQ, repeat=3)
        rows.append((alpha, "fracpipe CQ", N_EQ, errs[-1], t16, N_EQ, errs[-1], t16, 1.0))
        print(f"alpha={alpha}: CQ errors {' '.join(f'{e:.3e}' for e in errs)}; fitted order {orders[alpha]:.3f}, "
              f"local orders {' '.join(f'{o:.2f}' for o in local)}", flush=True)
        for key, label, fn in (("gl_plain", "plain GL O(N^2)", gl_plain),
                               ("pycaputo", "pycaputo Trapezoidal", pycaputo_trap),
                               ("fodeint", "fodeint", fodeint_euler)):
            (y, tend), tp = best_of(fn, alpha, N_EQ)
            ep = abs(y - exact(alpha, tend))
            n_cq, e_cq, t_cq = cq_at_equal_accuracy(alpha, ep)
            speedups[key].append(tp / t_cq)
            rows.append((alpha, label, N_EQ, ep, tp, n_cq, e_cq, t_cq, tp / t_cq))
            print(f"  {label}: N=2^16 error {ep:.3e} in {tp:.3f} s; CQ reaches it at N={n_cq} in {t_cq * 1e3:.3f} ms",
                  flush=True)
    # the 2-mode Galerkin system at N = 2^20, and the growth per 4x N
    m = Model(Params(alpha=0.5), n_modes=2)
    integrate(m, 1.0, 1e-3, method="cq", F=10.0, Omega=6.8)
    tN = {}
    for k in (16, 18, 20):
        n = 2**k
        _, tN[k] = best_of(lambda: integrate(m, n * 0.005, 0.005, method="cq", F=10.0, Omega=6.8, max_steps=n + 1), repeat=3)
    growth = max(tN[18] / tN[16], tN[20] / tN[18])
    print()
    print(f"{'alpha':>5s}  {'method':22s} {'N':>7s} {'error':>10s} {'time [s]':>10s}   "
          f"{'CQ N (same error)':>17s} {'CQ error':>10s} {'CQ time [s]':>11s} {'speedup':>9s}")
    for a, lab, N, e, t, nc, ec, tc, r in rows:
        print(f"{a:5.2f}  {lab:22s} {N:7d} {e:10.3e} {t:10.4g}   {nc:17d} {ec:10.3e} {tc:11.4g} {r:9.3g}")
    print(f"2-mode Galerkin system, fracpipe CQ: N=2^16 {tN[16]:.3f} s, 2^18 {tN[18]:.3f} s, 2^20 {tN[20]:.3f} s; "
          f"growth per 4x N: {tN[18] / tN[16]:.2f}, {tN[20] / tN[18]:.2f}")
    best_peer = min(min(speedups["pycaputo"]), min(speedups["fodeint"]))
    emit({"t_2mode_2p20_s": round(tN[20], 3), "speedup_vs_best_peer_2p16": float(f"{best_peer:.3g}"),
           "order_min": round(min(orders.values()), 3), "growth_per_4x": round(growth, 2),
           "orders": {str(k): round(v, 3) for k, v in orders.items()},
           "speedup_vs_gl_plain_2p16_min": float(f"{min(speedups['gl_plain']):.3g}")})


if __name__ == "__main__":
    main()
