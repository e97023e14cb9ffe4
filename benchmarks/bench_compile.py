"""How long fracpipe's numba kernels take to compile on a fresh checkout.

Run:  python benchmarks/bench_compile.py [--against REV]

The compiled kernels (``fracpipe.hb.compiled``, ``fracpipe.mms.compiled``,
``fracpipe.simulate.cq``, ``fracpipe.simulate.gl``) are cached by numba next to their modules:
compiled once per checkout.  On a fresh clone every process that starts before that cache is
written compiles them again (the test workers, the notebook kernels, a parallel build's
chapters), so this cost is paid more than once by the README's test and build commands.

The workload below runs small problems of every kind through the public entry points, so that
each kernel is compiled with the argument types the entry points give it: primary,
superharmonic and subharmonic resonance by multiple scales and by harmonic balance with
certified stability (a dense and a banded Hill problem), and short time integrations by both
integrators.  It runs in a fresh interpreter on a copy of the package without any cache.

* ``cold_s``: wall time of the workload on the copy with no cache (the best of ``--repeat``);
* ``warm_s``: the same workload again, now loading from the cache;
* ``signatures``: the compiled specialisations it wrote (numba's ``.nbc`` files);
  ``cold_s − warm_s`` is the compilation.
* With ``--against REV`` the package of that git revision (``git archive``) is timed the same
  way, the two alternately in each round, and ``ratio`` is its cold time over this one's.
* ``precompile_s``: on another copy with no cache, ``python -m fracpipe.precompile`` (the
  kernels in :data:`fracpipe.precompile.PARTS`, one process each, at the same time: what the
  tests and the build run first); then the workload on that copy: ``after_precompile_s``, and
  ``new_signatures_after_precompile``, the specialisations it still had to compile (0: the
  parts cover it).  ``compile_speedup`` is (cold − warm) / ``precompile_s``: the compilation
  in one process against the same compilation split over the parts.

The last line is one JSON object.
"""
import argparse
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from timing import emit, revision_package  # noqa: E402

WORKLOAD = r'''
import warnings
warnings.simplefilter("ignore")
from fracpipe import Model, Params, integrate, primary, subharmonic, superharmonic
model = Model(Params(alpha=0.3), n_modes=2)
res = primary(model)
res.frequency_response(150.0, (-0.4, 0.25))
res.frequency_response(150.0, (-0.4, 0.25), method="hb")
res.frequency_response(150.0, (-0.05, 0.05), method="simulate", n=2)
integrate(model, 2.0, 0.02, method="gl", F=150.0, Omega=float(model.omega[0]))
model = Model(Params(u=3.0, alpha=0.5), n_modes=2)
for make in (superharmonic, subharmonic):
    fixed = make(model, Lambda=1.0)
    if make is superharmonic:
        s = float(fixed.peak()[0]); window = (s - 0.4, s + 0.4)
    else:
        s = float(fixed.existence_sigma()[0]) + 1.0; window = (s - 1.5, s + 2.0)
    res = make(model, F=float(fixed.force(s)))
    res.frequency_response(window)
    res.frequency_response(window, method="hb")
'''


def _copy(dest, rev=None):
    """The package of this checkout (or of git revision ``rev``) in ``dest``, without caches."""
    if rev is None:
        shutil.copytree(ROOT / "fracpipe", dest / "fracpipe", ignore=shutil.ignore_patterns("__pycache__"))
    else:
        revision_package(rev, dest)


def _run(where):
    env = {"PYTHONPATH": str(where), "PATH": "/usr/bin:/bin", "OPENBLAS_NUM_THREADS": "1",
           "HOME": str(where)}
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", WORKLOAD], cwd=where, env=env, check=True)
    return time.perf_counter() - t0


def _cold(where, rev):
    if (where / "fracpipe").exists():
        shutil.rmtree(where / "fracpipe")
    _copy(where, rev)
    return _run(where)


def _precompiled(where):
    """A fresh copy: ``python -m fracpipe.precompile`` timed, then the workload; (seconds of
    the first, seconds of the workload, .nbc files the workload added)."""
    if (where / "fracpipe").exists():
        shutil.rmtree(where / "fracpipe")
    _copy(where, None)
    env = {"PYTHONPATH": str(where), "PATH": "/usr/bin:/bin", "OPENBLAS_NUM_THREADS": "1",
           "HOME": str(where)}
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "fracpipe.precompile", "--force"], cwd=where, env=env, check=True)
    t_pre = time.perf_counter() - t0
    before = len(list((where / "fracpipe").rglob("*.nbc")))
    t_work = _run(where)
    return t_pre, t_work, len(list((where / "fracpipe").rglob("*.nbc"))) - before


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--against", help="a git revision to time side by side (e.g. HEAD~1)")
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    revs = {"this": None} if args.against is None else {"this": None, args.against: args.against}
    cold = {name: float("inf") for name in revs}
    with tempfile.TemporaryDirectory() as tmp:
        dirs = {name: pathlib.Path(tmp) / name.replace("/", "_") for name in revs}
        pre_dir = pathlib.Path(tmp) / "precompiled"
        for d in (*dirs.values(), pre_dir):
            d.mkdir()
        pre = (float("inf"), None, None)
        for _ in range(args.repeat):
            for name, rev in revs.items():
                cold[name] = min(cold[name], _cold(dirs[name], rev))
                print(f"{name:>12}: cold {cold[name]:.1f} s", flush=True)
            run = _precompiled(pre_dir)
            print(f"  precompile: {run[0]:.1f} s, then the workload {run[1]:.1f} s "
                  f"({run[2]} new signatures)", flush=True)
            pre = min(pre, run, key=lambda r: r[0])
        here = dirs["this"]
        warm = _run(here)
        sigs = len(list((here / "fracpipe").rglob("*.nbc")))
    out = {"cold_s": round(cold["this"], 1), "warm_s": round(warm, 1), "signatures": sigs,
           "precompile_s": round(pre[0], 1), "after_precompile_s": round(pre[1], 1),
           "new_signatures_after_precompile": pre[2],
           "compile_speedup": round((cold["this"] - warm) / pre[0], 2)}
    if args.against is not None:
        out["against_cold_s"] = round(cold[args.against], 1)
        out["ratio"] = round(cold[args.against] / cold["this"], 2)
    emit(out)


if __name__ == "__main__":
    main()
