"""Make the tests, and the notebook kernels nbval starts, use the fracpipe of this checkout.

The kernels run in ``book/`` and import ``fracpipe`` from wherever the environment resolves
it; with an editable install made from another checkout they would silently test that one.
So this checkout is put first on ``PYTHONPATH`` (kernels inherit the environment), and the
session refuses to start if a kernel-like interpreter would still import another copy.
"""
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parent
# One BLAS thread in every process of the run (the tests, the kernels and subprocesses they
# start inherit it): the work is many small matrices, and with two test workers
# (pytest-xdist, the README's command) OpenBLAS's own threads would oversubscribe the cores
# (measured on the 2-core machine: a process 4x slower).  Results do not depend on it.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"
os.environ["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep)
                                                          if p and pathlib.Path(p).resolve() != ROOT])
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


def _imported_from(cwd):
    """The checkout whose fracpipe a fresh interpreter started in ``cwd`` imports."""
    out = subprocess.run([sys.executable, "-c", "import fracpipe, os; print(os.path.realpath(fracpipe.__file__))"],
                         capture_output=True, text=True, cwd=cwd, env=os.environ, timeout=120)
    if out.returncode != 0:
        return None, out.stderr.strip().splitlines()[-1] if out.stderr.strip() else "import failed"
    return pathlib.Path(out.stdout.strip()).parents[1], None


_PRECOMPILED = {}


def _parallel(config):
    """True in the controller of a run on several workers (pytest-xdist's ``-n``)."""
    n = getattr(config.option, "numprocesses", None)
    return (not hasattr(config, "workerinput") and n not in (None, 0)
            and getattr(config.option, "dist", "no") != "no")


def pytest_configure(config):
    from threadpoolctl import threadpool_limits
    threadpool_limits(limits=1)          # numpy may be loaded already: limit it in this process too
    if _parallel(config):
        # on a fresh checkout every worker and notebook kernel would compile the numba kernels
        # by itself; written once first, on every core (fracpipe.precompile), they load instead
        from fracpipe.precompile import precompile
        _PRECOMPILED.update(precompile())


def pytest_report_header(config):
    if not _PRECOMPILED:
        return None
    if _PRECOMPILED["warm"]:
        return "fracpipe kernels: numba's cache is written"
    failed = _PRECOMPILED["failed"]
    from fracpipe.precompile import is_warm
    return (f"fracpipe kernels: compiled in {_PRECOMPILED['seconds']:.1f} s before the workers start"
            + (f" (failed, left to the workers: {', '.join(failed)})" if failed else "")
            + ("" if is_warm() else "; numba's cache is still not written, so each worker compiles its own"))


def pytest_sessionstart(session):
    import fracpipe

    here = pathlib.Path(fracpipe.__file__).resolve().parents[1]
    if here != ROOT:
        raise pytest.UsageError(f"the tests import fracpipe from {here}, not from this checkout {ROOT}")
    kernel, err = _imported_from(ROOT / "book")
    if kernel != ROOT:
        raise pytest.UsageError(f"a notebook kernel started in {ROOT / 'book'} would import fracpipe from "
                                f"{kernel or err}, not from this checkout {ROOT}: nbval would test another copy")


#: The work units (files) of a run on several workers, longest first; the rest follow in the
#: order collected.  pytest-xdist's ``--dist loadfile`` hands whole files to the workers in the
#: order of the collection (``--no-loadscope-reorder`` in pyproject.toml: its own order, by the
#: number of tests in a file, started the 45 s PDF build last but one and left one worker idle
#: for 17 s at the end).  Longest first, the two workers finish close together.  The order is by
#: the seconds each file took in one run on the 2-core machine (2026-12-21: the HTML and the PDF
#: built on it, with the browser's checks, 90, the image tests 31.9, beyond 29.3, hb 24.5, ...);
#: it changes no result.
LONGEST_FIRST = (
    "tests/test_browser.py", "tests/test_figures_images.py",
    "book/beyond.ipynb", "book/hb.ipynb", "tests/test_cli.py", "book/superharmonic.ipynb",
    "tests/test_bad_input.py", "tests/test_supports.py", "tests/test_floquet.py",
    "book/subharmonic.ipynb", "tests/test_methods.py", "book/galerkin.ipynb",
    "tests/test_maps.py", "book/verification.ipynb", "book/primary.ipynb",
    "tests/test_checkout.py", "book/errata.ipynb", "book/conclusions.ipynb",
    "tests/test_core.py", "book/yourpipe.ipynb", "tests/test_hb.py", "book/linear.ipynb",
    "book/governing.ipynb", "tests/test_precompile.py",
)


def pytest_collection_modifyitems(session, config, items):
    """The files of :data:`LONGEST_FIRST` first, in its order (a stable sort: the tests and
    the cells of a notebook keep theirs)."""
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.nodeid.split("::", 1)[0], len(rank)))

