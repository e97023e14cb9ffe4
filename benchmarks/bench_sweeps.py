"""The multiple-scales sweeps over a model parameter: the values of a chunk solved together.

Run:  python benchmarks/bench_sweeps.py [--against REV] [--repeat N]

``response_vs`` rebuilds the analysis at each value of a parameter (Figs. 6, 7, 14, 15, 22 and
23 sweep β over 181 or 931 values, for every mode and convention drawn).  The steady states of
a chunk's values are solved together (:func:`fracpipe.mms.slowflow.steady_rows`), and each
value asks for its hard response and its terms once.

* ``points``: the values of the workload below (the six figures' sweeps, two conventions);
* ``batched_s``: the workload through ``response_vs``;
* ``per_value_s``: the same rows one value at a time (the module's ``_point``, what a chunk
  runs when its batch fails), timed alternately with it in this process; ``batch_speedup`` is
  their ratio, and the rows are checked equal bit for bit;
* with ``--against REV``, the figures themselves (``paper_figure``, data and drawing, the
  cache cleared) in a fresh interpreter on this checkout and on the package of that git
  revision (``git archive``), alternately: ``figures_s``, ``against_figures_s`` and ``ratio``;
  and the same for :func:`fracpipe.figures.conclusions.local_conclusions` at 16 Sobol points
  of the beyond chapter's box (``conclusions_s_per_point``, ``against_conclusions_s_per_point``,
  ``conclusions_ratio``), whose verdicts are checked equal; and the hard response at one
  detuning (``Convention.hard``, the superharmonic of Fig. 14's model at Λ = 1) and the slow
  flow's coefficients built from it (``_coefficients``, its memo cleared), in µs a call:
  ``one_detuning_hard_us``, ``one_detuning_coefficients_us`` and their ``against_`` values.

The last line is one JSON object.
"""
import argparse
import importlib
import json
import pathlib
import sys
import tempfile
import warnings

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from timing import alternately, emit, fresh_runner, revision_package  # noqa: E402

FIGURES = (6, 7, 14, 15, 22, 23)
FIGURE_RUN = r'''
import sys, time, warnings
import matplotlib
matplotlib.use("Agg")
from fracpipe.figures import paper_figure
from fracpipe.figures.paper import _cached
t = time.perf_counter()
for n in {figures}:
    paper_figure(n, convention=("paper", "gyroscopic"))
_cached.cache_clear()
print(time.perf_counter() - t)
'''


CONCLUSIONS_RUN = r'''
import json, time
import numpy as np
from scipy.stats import qmc
from fracpipe import Params, critical_velocity
from fracpipe.figures.conclusions import local_conclusions
base = Params(eps=0.005, gamma=1.0, chi=1.0, eta_bar=1.0, beta=0.7, u=2.0, alpha=0.3, xi0=0.5)
u = critical_velocity(1, 1.0)
box = dict(alpha=(0.2, 1.0), u=(0.5 * u, 0.9 * u), beta=(0.1, 0.9), eta_bar=(0.5, 2.0))
lo, hi = (np.array([v[i] for v in box.values()]) for i in (0, 1))
rows = lo + qmc.Sobol(d=4, scramble=True, seed=7).random(16) * (hi - lo)
points = [base.replace(**dict(zip(box, map(float, r)))) for r in rows]
local_conclusions(base)
t = time.perf_counter()
verdicts = [list(local_conclusions(p).values()) for p in points]
print(json.dumps([(time.perf_counter() - t) / len(points), verdicts]))
'''


DETUNING_RUN = r'''
import json, timeit
import numpy as np
from fracpipe import Model, Params, superharmonic
from fracpipe.mms.conventions import resolve
m = Model(Params(eps=0.005, gamma=1.0, chi=1.0, eta_bar=1.0, beta=0.7, u=2.0, alpha=0.3, xi0=0.5))
c, Om = resolve("gyroscopic"), np.array([1.3])
r = superharmonic(m, 1, Lambda=1.0)


def coefficients():
    r._memo.clear()
    r._coefficients(np.array([0.1]))


c.hard(m, 1, Om, Lambda=1.0)
coefficients()
n = 2000
hard = min(timeit.repeat(lambda: c.hard(m, 1, Om, Lambda=1.0), number=n, repeat=3)) / n
coef = min(timeit.repeat(coefficients, number=n, repeat=3)) / n
print(json.dumps([1e6 * hard, 1e6 * coef]))
'''


def _sweeps():
    """(module, setup, values) of the figures' sweeps: what their ``response_vs`` calls run."""
    from fracpipe import Model, primary, subharmonic, superharmonic
    from fracpipe.figures.paper import FIGURES as SPECS
    prim = importlib.import_module("fracpipe.mms.primary")
    sec = importlib.import_module("fracpipe.mms.secondary")
    beta_p, beta_s = np.linspace(0.05, 0.95, 181), np.linspace(0.02, 0.95, 931)
    out = []
    for conv in ("paper", "gyroscopic"):
        p = SPECS[7].base
        for n in (1, 2):                                       # Fig. 7's two modes
            r = primary(Model(p), n, convention=conv)
            out.append((prim, (r.model, r.mode, r.convention, "beta", 0.1, 10.0), beta_p))
        p = SPECS[15].base
        for n, L in ((1, 2 ** 0.5), (2, 1.0)):                 # Fig. 15's two modes
            r = superharmonic(Model(p), n, Lambda=L, convention=conv)
            out.append((sec, (type(r), r.model, r.mode, r.convention, r.Lambda, r.F, "beta", 0.3), beta_s))
        p = SPECS[22].base
        r = subharmonic(Model(p), 1, Lambda=1.0, convention=conv)
        out.append((sec, (type(r), r.model, r.mode, r.convention, r.Lambda, r.F, "beta", 2.0), beta_p))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--against", help="a git revision whose figures to time side by side (e.g. HEAD~1)")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    sweeps = _sweeps()
    points = sum(len(v) for _, _, v in sweeps)

    def batched():
        return [m._points(setup, [float(x) for x in v]) for m, setup, v in sweeps]

    def per_value():
        return [[m._point(setup, float(x)) for x in v] for m, setup, v in sweeps]

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for rows, ref in zip(batched(), per_value()):
            for (a, st), (a0, st0) in zip(rows, ref):
                assert np.array_equal(a, a0, equal_nan=True) and np.array_equal(st, st0)
        t = alternately(lambda which: (batched if which == "b" else per_value)(), ("b", "v"), args.repeat)
    out = {"points": points, "batched_s": round(t["b"], 3), "per_value_s": round(t["v"], 3),
           "batched_ms_per_point": round(1e3 * t["b"] / points, 3),
           "per_value_ms_per_point": round(1e3 * t["v"] / points, 3),
           "batch_speedup": round(t["v"] / t["b"], 2)}
    if args.against:
        with tempfile.TemporaryDirectory() as tmp:
            revision_package(args.against, tmp)
            code = FIGURE_RUN.format(figures=FIGURES)
            runs = {"this": fresh_runner(ROOT, code), "against": fresh_runner(tmp, code)}
            conc = {"this": fresh_runner(ROOT, CONCLUSIONS_RUN), "against": fresh_runner(tmp, CONCLUSIONS_RUN)}
            one = {"this": fresh_runner(ROOT, DETUNING_RUN), "against": fresh_runner(tmp, DETUNING_RUN)}
            times = {k: float("inf") for k in runs}
            per_point = {k: float("inf") for k in conc}
            detuning = {k: [float("inf")] * 2 for k in one}
            verdicts = {}
            for _ in range(args.repeat):
                for k in runs:
                    times[k] = min(times[k], float(runs[k]()))
                    t, verdicts[k] = json.loads(conc[k]())
                    per_point[k] = min(per_point[k], t)
                    detuning[k] = [min(a, b) for a, b in zip(detuning[k], json.loads(one[k]()))]
        assert verdicts["this"] == verdicts["against"], "local_conclusions: the verdicts differ"
        out.update(figures=list(FIGURES), figures_s=round(times["this"], 2),
                   against=args.against, against_figures_s=round(times["against"], 2),
                   ratio=round(times["against"] / times["this"], 2),
                   conclusions_s_per_point=round(per_point["this"], 3),
                   against_conclusions_s_per_point=round(per_point["against"], 3),
                   conclusions_ratio=round(per_point["against"] / per_point["this"], 2),
                   one_detuning_hard_us=round(detuning["this"][0], 1),
                   against_one_detuning_hard_us=round(detuning["against"][0], 1),
                   one_detuning_coefficients_us=round(detuning["this"][1], 1),
                   against_one_detuning_coefficients_us=round(detuning["against"][1], 1))
    emit(out)


if __name__ == "__main__":
    main()
