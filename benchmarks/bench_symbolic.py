"""Time the symbolic multiple-scales derivations (single mode) and the full audit.

Run: python benchmarks/bench_symbolic.py
Prints a table and, as its last line, one JSON object.  For reference, the issue
quotes OSCILATE (sympy multiple scales, no fractional terms) at about 24 s for a
superharmonic and 35 s for a subharmonic Duffing case; that package is not
installed here, so no ratio against it is claimed.
"""
import time

from fracpipe.mms.symbolic import PRIMARY, SUBHARMONIC, SUPERHARMONIC, audit, multiple_scales
from timing import emit


def main():
    times = {}
    for r in (PRIMARY, SUPERHARMONIC, SUBHARMONIC):
        t0 = time.perf_counter()
        multiple_scales(r)
        times[r.name] = time.perf_counter() - t0
    t0 = time.perf_counter()
    multiple_scales(SUPERHARMONIC, n_modes=2, mode=1)
    times["superharmonic_2mode_cross_terms"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    audit()
    times["audit_all_printed_equations"] = time.perf_counter() - t0
    for k, v in times.items():
        print(f"{k:36s} {v:8.3f} s")
    total = times["primary"] + times["superharmonic"] + times["subharmonic"]
    print(f"{'three single-mode resonances, total':36s} {total:8.3f} s (target < 10 s)")
    emit({"t_primary_s": round(times["primary"], 3), "t_superharmonic_s": round(times["superharmonic"], 3),
           "t_subharmonic_s": round(times["subharmonic"], 3), "t_three_total_s": round(total, 3),
           "t_audit_s": round(times["audit_all_printed_equations"], 3)})


if __name__ == "__main__":
    main()
