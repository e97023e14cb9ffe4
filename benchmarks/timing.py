"""The one timer the benchmarks share: the best wall time of a few runs."""
import time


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
