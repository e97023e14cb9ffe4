"""The compiled kernels built once, on every core, before the work that needs them.

numba compiles fracpipe's kernels (:mod:`fracpipe.hb.compiled`, :mod:`fracpipe.mms.compiled`,
:mod:`fracpipe.simulate.cq`, :mod:`fracpipe.simulate.gl`) on first use and caches them next to
their modules.  On a fresh checkout every process that starts before that cache is written
compiles them again by itself: the test workers, the notebook kernels, the chapters a build
executes side by side.  :func:`precompile` writes the cache first, the kernels split into
:data:`PARTS` that compile in separate processes at the same time, so that the processes that
follow load it.  The tests (the root ``conftest.py``) and the book's build
(``book/_ext/precompile.py``) call it; from the command line::

    python -m fracpipe.precompile

Each part runs small problems through the entry points that the chapters and the tests use,
so that each kernel is compiled for the argument types they give it, and no kernel is
compiled by two parts: ``"hb"`` the harmonic balance (residual, Newton's method, the
continuation's corrector and tangent), the multiple-scales hard response and the two time
integrators; ``"floquet"`` the Floquet analysis (on states that the NumPy reference solves, so
as not to compile the harmonic balance again).  A kernel a part misses is
compiled where it is first used, as before: nothing depends on this but the time.
"""
from __future__ import annotations

import os
import pathlib
import subprocess
import sys
import tempfile
import time

from . import checks

__all__ = ["PARTS", "WATCHED", "precompile", "run_part", "is_warm"]

#: the parts, each compiled in a process of its own (:func:`run_part`)
PARTS = ("hb", "floquet")


def _hb():
    import numpy as np
    from . import Model, Params, integrate, primary, subharmonic, superharmonic
    model = Model(Params(alpha=0.3), n_modes=2)
    res = primary(model)
    res.frequency_response(150.0, (-0.4, 0.25), method="hb", stability=False)
    res.force_response(0.1, 200.0, method="hb", stability=False)
    model = Model(Params(u=3.0, alpha=0.5), n_modes=2)
    fixed = superharmonic(model, Lambda=1.0)
    s = float(fixed.peak()[0])
    superharmonic(model, F=float(fixed.force(s))).frequency_response((s - 0.2, s + 0.2), method="hb",
                                                                       stability=False)
    fixed = subharmonic(model, Lambda=1.0)
    s = float(fixed.existence_sigma()[0]) + 1.0
    sub = subharmonic(model, F=float(fixed.force(s)))
    sub.frequency_response((s - 0.5, s + 0.5), method="hb", stability=False)
    np.asarray(sub.amplitudes(s))
    model = Model(Params(alpha=0.3), n_modes=2)
    Omega = float(model.omega[0])
    integrate(model, 2.0, 0.02, method="gl", F=150.0, Omega=Omega)
    integrate(model, 2.0, 0.02, method="cq", F=150.0, Omega=Omega)


def _floquet():
    import numpy as np
    from . import Model, Params, hb
    from .hb.residual import HBSystem
    from .hb.solve import newton
    for params in (Params(alpha=0.3), Params(u=3.0, alpha=0.5)):
        model = Model(params, n_modes=2)
        system = HBSystem(model, 1, 7, "numpy")              # the NumPy reference: no HB kernel
        previous = None
        for Omega in float(model.omega[0]) + np.array([0.1, 0.11]):   # a cold, then a warm start
            x0 = system.linear_solution(Omega, 150.0)
            x, rr, _ = newton(system, x0, Omega, 150.0)
            state = hb.PeriodicState(model, 150.0, Omega, 1, x, 7, rr)
            previous = hb.floquet(state, previous)
    # (compiled.phase and compiled.dlogdet, the per-node forms that only the tests and the
    # benchmarks call, are left to them: this part is the longer of the two)


_WORK = {"hb": _hb, "floquet": _floquet}


def run_part(part: str) -> None:
    """Compile the kernels of one part of :data:`PARTS` in this process (module text)."""
    if not isinstance(part, str) or part not in _WORK:
        raise ValueError(f"part must be one of {', '.join(map(repr, PARTS))}, got {part!r}")
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")                      # validity warnings of the small problems
        _WORK[part]()


#: the kernels whose cache :func:`is_warm` looks for (the entry points of the parts' work)
WATCHED = {"fracpipe.hb.compiled": ("hb_newton", "hb_correct", "hb_tangent", "hb_evaluate", "hill_coupling",
                                    "refine", "winding", "floquet_warm"),
           "fracpipe.mms.compiled": ("hard_newton", "hard_solve", "secondary_terms")}


def is_warm() -> bool:
    """Whether numba's cache holds the kernels of :data:`WATCHED` for their current source (an
    index written and not stale; a cache written on another CPU counts as warm, and its
    kernels then compile where they are first used)."""
    import importlib
    try:
        for module, names in WATCHED.items():
            mod = importlib.import_module(module)
            for name in names:
                if not getattr(mod, name)._cache._cache_file._load_index():   # {} when missing or stale
                    return False
        return True
    except Exception:                                        # (numba's internals moved: say cold)
        return False


def _command(part):
    """The command that compiles one part in a process of its own."""
    return [sys.executable, "-m", "fracpipe.precompile", "--part", part]


def precompile(parts=PARTS, *, force=False, timeout=900.0) -> dict:
    """Compile the kernels of ``parts``, each in a process of its own, all at once.

    Parameters
    ----------
    parts : sequence of str
        Among :data:`PARTS`.
    force : bool
        Run even when :func:`is_warm` says the cache is already written.
    timeout : float
        Seconds to wait for the processes (they are stopped after it).

    Returns
    -------
    dict
        ``{"warm": bool, "seconds": float, "failed": [parts whose process failed or was stopped],
        "errors": {part: the last lines it wrote}}``; ``warm`` True when the cache was written
        already (nothing ran).  A failed part is no error: its kernels compile where they are
        first used.
    """
    try:
        parts = tuple(parts) if not isinstance(parts, str) else None
    except TypeError:
        parts = None
    if parts is None or not all(isinstance(p, str) and p in PARTS for p in parts):
        raise ValueError(f"parts must be a sequence of parts among {', '.join(map(repr, PARTS))}")
    force = checks.flag(force, "force")
    if not (isinstance(timeout, (int, float)) and 0 < timeout <= 86400):
        raise ValueError(f"timeout must be a number of seconds in (0, 86400], got {timeout!r}")
    if not force and is_warm():
        return {"warm": True, "seconds": 0.0, "failed": [], "errors": {}}
    # the processes import this copy of fracpipe (its cache is the one to write), whatever the
    # environment would resolve
    here = str(pathlib.Path(__file__).resolve().parents[1])
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([here] + [p for p in os.environ.get("PYTHONPATH", "")
                                                                 .split(os.pathsep) if p and p != here]))
    t0 = time.perf_counter()
    # each part's messages to a file of its own (a pipe left unread while the other part is
    # waited for could fill and stall it); the last lines are kept for a part that fails
    logs = {p: tempfile.TemporaryFile() for p in parts}
    procs = {p: subprocess.Popen(_command(p), env=env, stdout=subprocess.DEVNULL, stderr=logs[p])
             for p in parts}
    failed, errors = [], {}
    for p, proc in procs.items():
        try:
            proc.wait(timeout=max(1.0, timeout - (time.perf_counter() - t0)))
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        if proc.returncode:
            failed.append(p)
            logs[p].seek(0)
            errors[p] = logs[p].read().decode(errors="replace").strip().splitlines()[-3:]
        logs[p].close()
    return {"warm": False, "seconds": time.perf_counter() - t0, "failed": failed, "errors": errors}


def main(argv=None):
    import argparse
    ap = argparse.ArgumentParser(prog="python -m fracpipe.precompile", description=__doc__.split("\n\n")[0])
    ap.add_argument("--part", choices=PARTS, help="compile one part in this process")
    ap.add_argument("--force", action="store_true", help="even if the cache is written")
    args = ap.parse_args(argv)
    if args.part:
        run_part(args.part)
        return 0
    out = precompile(force=args.force)
    if out["warm"]:
        print("the kernels are compiled already (numba's cache is written)")
    else:
        print(f"compiled in {out['seconds']:.1f} s"
              + (f"; failed: {', '.join(out['failed'])}" if out["failed"] else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
