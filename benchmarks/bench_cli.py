"""How long the command line takes to answer when it has nothing to compute.

``python -m fracpipe`` imports only what the arguments need: the package, the model and the
multiple-scales packages load their parts on first use (``fracpipe/__init__.py``,
``fracpipe/model/__init__.py``, ``fracpipe/mms/__init__.py``), so SciPy's root finders and
integrators and numba load when a computation starts, not before the arguments are checked.

* ``cli_error_s``: ``python -m fracpipe figure 0`` (an argument the command line refuses), a
  fresh process, best of 5.
* ``cli_help_s``: ``python -m fracpipe --help``, likewise.
* ``cli_eager_error_s``: the same refused argument after importing every part the package
  imported at once before (its model with the fractional operator, the analyses with their
  slow flows, the integrators), as a user's script that imports them first would.
* ``cli_lazy_speedup``: ``cli_eager_error_s / cli_error_s``, the three timed in turn in one
  run (``timing.alternately``).

The last line is one JSON object.
"""
import subprocess
import sys

from timing import alternately, emit

EAGER = ("import fracpipe.model.fractional, fracpipe.model.linear, fracpipe.mms.primary, "
         "fracpipe.mms.subharmonic, fracpipe.mms.superharmonic, fracpipe.mms.free, fracpipe.simulate; "
         "import sys, fracpipe.cli; sys.exit(fracpipe.cli.main(['figure', '0']))")
RUNS = {
    "cli_error_s": [sys.executable, "-m", "fracpipe", "figure", "0"],
    "cli_help_s": [sys.executable, "-m", "fracpipe", "--help"],
    "cli_eager_error_s": [sys.executable, "-c", EAGER],
}


def run(name):
    r = subprocess.run(RUNS[name], capture_output=True, text=True)
    expected = 0 if name == "cli_help_s" else 2
    assert r.returncode == expected, (name, r.returncode, r.stderr[-300:])


def main():
    times = alternately(run, list(RUNS), repeat=5)
    out = {k: round(v, 3) for k, v in times.items()}
    out["cli_lazy_speedup"] = float(f"{times['cli_eager_error_s'] / times['cli_error_s']:.3g}")
    for k, v in out.items():
        print(f"{k:22s} {v}")
    emit(out)


if __name__ == "__main__":
    main()
