"""What the benchmarks share: the best wall time of a few runs, and a revision's package run in
a fresh interpreter (for the ``--against REV`` comparisons)."""
import contextlib
import os
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]


def machine() -> str:
    """The machine a run was made on, as its last line reports it: the CPU's model name, the
    cores this process may use and the memory (``/proc`` on Linux; the platform's own words
    elsewhere)."""
    import platform
    cpu = platform.processor() or platform.machine()
    memory = ""
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next(ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name"))
        with open("/proc/meminfo") as fh:
            kb = next(int(ln.split()[1]) for ln in fh if ln.startswith("MemTotal"))
        memory = f", {kb / 2**20:.0f} GiB"
    except (OSError, StopIteration, ValueError):
        pass
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return f"{cpu}, {cores} cores{memory}"


def emit(result: dict) -> None:
    """Print a run's result as its last line: one JSON object, with the :func:`machine` added."""
    import json
    print(json.dumps({**result, "machine": machine()}))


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


@contextlib.contextmanager
def kernels_timed():
    """Inside the block, every compiled kernel that Python calls (the dispatchers of
    ``fracpipe.hb.compiled`` and ``fracpipe.mms.compiled``) is timed around its call: yields
    ``{name: seconds}``, filled as they run.  Compiled code calls its callees directly, not
    through the module, so each second is counted once."""
    import numba
    import fracpipe.hb.compiled as hb_kernels
    import fracpipe.mms.compiled as mms_kernels
    spent, saved = {}, []

    def timed(name, kernel):
        def call(*args):
            t0 = time.perf_counter()
            try:
                return kernel(*args)
            finally:
                spent[name] = spent.get(name, 0.0) + time.perf_counter() - t0
        return call

    for mod in (hb_kernels, mms_kernels):
        for name, f in list(vars(mod).items()):
            # each module's own kernels (mms.compiled imports a few of hb.compiled's)
            if isinstance(f, numba.core.registry.CPUDispatcher) and f.py_func.__module__ == mod.__name__:
                saved.append((mod, name, f))
                setattr(mod, name, timed(name, f))
    try:
        yield spent
    finally:
        for mod, name, f in saved:
            setattr(mod, name, f)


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
