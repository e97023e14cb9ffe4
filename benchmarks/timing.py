"""What the benchmarks share: the best wall time of a few runs, and a revision's package run in
a fresh interpreter (for the ``--against REV`` comparisons)."""
import os
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]


def best_of(fn, *args, repeat=1):
    """``(fn(*args), seconds)``: the result of the last run and the shortest of ``repeat`` runs."""
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn(*args)
        best = min(best, time.perf_counter() - t0)
    return out, best


def alternately(fn, options, repeat=3):
    """``{option: seconds}``: the shortest of ``repeat`` runs of ``fn(option)`` for each option,
    the options run in turn within each round (so that a machine that drifts slows all alike)."""
    times = {o: float("inf") for o in options}
    for _ in range(repeat):
        for o in options:
            times[o] = min(times[o], best_of(fn, o)[1])
    return times


def revision_package(rev, dest):
    """The package ``fracpipe`` of git revision ``rev`` extracted into the folder ``dest``
    (``git archive``: no caches, so numba compiles it afresh)."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "fracpipe"], check=True,
                             capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=archive, check=True)


def fresh_runner(path, code):
    """A function running ``code`` in a fresh interpreter on the package at ``path`` (one BLAS
    thread), returning the last line it prints; run once first (numba's cache for that copy)."""
    env = {**os.environ, "PYTHONPATH": str(path), "OPENBLAS_NUM_THREADS": "1"}

    def run():
        r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True,
                           cwd=tempfile.gettempdir())
        return r.stdout.strip().splitlines()[-1]
    run()
    return run
