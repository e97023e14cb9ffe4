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
