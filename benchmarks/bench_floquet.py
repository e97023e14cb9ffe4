"""The certified Floquet analysis along a continuation: this checkout against another revision.

Run:  python benchmarks/bench_floquet.py [--against REV] [--repeat N]

In a fresh interpreter per revision (the package of the revision from ``git archive``, its own
numba cache, one BLAS thread), the revisions in turn, best of ``--repeat`` rounds:

* ``primary_us``: the Floquet analysis of every state of the two-mode primary curve of the hb
  chapter (α = 0.3, F̄ = 150, σ ∈ [−0.4, 0.25], ``ds_max = 1/40``: a Hill problem of 18
  unknowns), each warm-started from the one before as the continuation does, µs per state;
* ``superharmonic_us``: the same along the hb chapter's two-mode superharmonic curve (u = 3,
  α = 0.5, F̄ from the one-mode peak at Λ₁ = 1, σ ∈ [−0.45, 0.35]: 54–66 unknowns, banded);
* ``curve_s``: that primary curve continued with its Floquet verdict at every point (as
  ``hb_curve_2mode_s`` of ``bench_hb.py``), seconds.

The curves' states are computed with ``stability=False`` first (the harmonic balance alone),
then analysed; every verdict of the two revisions must be the same, and ``identical`` says
whether the exponents are too, to the last bit (a digest of them); where they are not,
``exponent_change`` is the largest difference of matched exponents relative to 1 + |λ| (a
revision that places the strip elsewhere refines other copies of the roots, whose truncations
differ).  With ``--against``, ``*_ratio`` is the other revision's time over this one's.  The
last line is one JSON object.
"""
import argparse
import json
import pathlib
import sys
import tempfile

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from timing import emit, fresh_runner, revision_package  # noqa: E402

RUN = r'''
import hashlib, json, time
import numpy as np
from fracpipe import Model, Params, hb, primary, superharmonic
base = Params(eps=0.005, gamma=1.0, chi=1.0, eta_bar=1.0, beta=0.7, u=2.0, alpha=0.3, xi0=0.5)
m_p = Model(base, n_modes=2)
sup = base.replace(u=3.0, alpha=0.5)
sh1 = superharmonic(Model(sup, n_modes=1), Lambda=1.0)
F_s = float(sh1.force(sh1.peak()[0]))
curves = {
    "primary": primary(m_p).frequency_response(150.0, (-0.4, 0.25), method="hb", ds_max=1 / 40,
                                               stability=False),
    "superharmonic": superharmonic(Model(sup, n_modes=2), F=F_s).frequency_response(
        (-0.45, 0.35), method="hb", stability=False),
}
digest = hashlib.sha256()
out = {}
for name, c in curves.items():
    states = c.source.states
    best = float("inf")
    for _ in range({repeat}):
        t0 = time.perf_counter()
        prev, res = None, []
        for st in states:
            prev = hb.floquet(st, prev)
            res.append(prev)
        best = min(best, time.perf_counter() - t0)
    for r in res:
        digest.update(np.ascontiguousarray(r.exponents).tobytes())
        digest.update(repr((r.stable, r.unstable)).encode())
    out[name + "_verdicts"] = [[r.stable, r.unstable] for r in res]
    out[name + "_exponents"] = [[[z.real, z.imag] for z in np.sort_complex(r.exponents)] for r in res]
    out[name + "_us"] = best / len(states) * 1e6
    out[name + "_states"] = len(states)
best = float("inf")
for _ in range({repeat}):
    t0 = time.perf_counter()
    primary(m_p).frequency_response(150.0, (-0.4, 0.25), method="hb", ds_max=1 / 40)
    best = min(best, time.perf_counter() - t0)
out["curve_s"] = best
out["digest"] = digest.hexdigest()
print(json.dumps(out))
'''


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--against", help="a git revision to time side by side (e.g. HEAD~1)")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    code = RUN.replace("{repeat}", str(max(1, args.repeat)))
    keys = ("primary_us", "superharmonic_us", "curve_s")
    with tempfile.TemporaryDirectory() as tmp:
        runs = {"this": fresh_runner(ROOT, code)}
        if args.against:
            revision_package(args.against, tmp)
            runs["against"] = fresh_runner(tmp, code)
        best, seen = {}, {}
        for _ in range(2):                                   # the revisions in turn, twice
            for k, run in runs.items():
                r = json.loads(run())
                seen.setdefault(k, r)
                best[k] = {q: min(best.get(k, {}).get(q, float("inf")), r[q]) for q in keys}
    this = seen["this"]
    out = {"primary_states": this["primary_states"], "superharmonic_states": this["superharmonic_states"],
           **{q: round(best["this"][q], 4 if q == "curve_s" else 1) for q in keys}}
    if args.against:
        other = seen["against"]
        change = 0.0
        for name in ("primary", "superharmonic"):
            assert other[name + "_verdicts"] == this[name + "_verdicts"], f"the {name} verdicts differ"
            for a, b in zip(this[name + "_exponents"], other[name + "_exponents"]):
                a, b = np.array(a) @ [1, 1j], np.array(b) @ [1, 1j]
                assert a.size == b.size, f"the {name} exponents differ in number"
                if a.size:
                    d = np.abs(a[:, None] - b[None, :]) / (1.0 + np.abs(a[:, None]))
                    change = max(change, float(np.max(np.min(d, axis=1))))
        out.update(against=args.against, identical=other["digest"] == this["digest"],
                   exponent_change=float(f"{change:.2g}"),
                   **{"against_" + q: round(best["against"][q], 4 if q == "curve_s" else 1) for q in keys},
                   **{q.rsplit("_", 1)[0] + "_ratio": round(best["against"][q] / best["this"][q], 2) for q in keys})
    emit(out)


if __name__ == "__main__":
    main()
