"""The regression harness tests the checkout it runs in.

The case that once passed silently: a copy of the repository whose package was changed, run
with the environment's fracpipe installed (editable) from another checkout.  nbval in the copy
must execute the copy's package, so the change must show as differing outputs.  The intro
chapter is the smallest that prints a number of the package (the divergence velocities).
"""
import os
import pathlib
import shutil
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
SKIP = shutil.ignore_patterns(".git", "_build", ".hypothesis", "*.egg-info", "__pycache__", ".pytest_cache")
CHANGE = '''

# --- changed in this copy: every divergence velocity moves by 1 %
_orig_critical = Model.critical_velocities


@property
def _shifted(self):
    return _orig_critical.fget(self) * 1.01


Model.critical_velocities = _shifted
'''


def _nbval(copy):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    # (the plugins a notebook's nbval run does not use stay out: they take 1.5 s to load)
    quiet = ["-p", "no:cacheprovider", "-p", "no:hypothesispytest", "-p", "no:anyio", "-p", "no:benchmark"]
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "book/intro.ipynb", *quiet],
                          cwd=copy, capture_output=True, text=True, env=env, timeout=600)


def test_nbval_in_a_changed_copy_tests_the_copy(tmp_path):
    import fracpipe
    assert pathlib.Path(fracpipe.__file__).resolve().parents[1] == ROOT      # the environment's copy is this one
    copy = tmp_path / "clone"
    shutil.copytree(ROOT, copy, ignore=SKIP)
    same = _nbval(copy)
    assert same.returncode == 0, same.stdout[-2000:]                        # unchanged copy: outputs reproduce
    with open(copy / "fracpipe" / "model" / "galerkin.py", "a") as fh:
        fh.write(CHANGE)
    changed = _nbval(copy)
    assert changed.returncode == 1, changed.stdout[-2000:]
    assert "Cell outputs differ" in changed.stdout


def test_the_longest_files_are_handed_out_first():
    """The workers' order (conftest.LONGEST_FIRST): every name is a file of the run, once; the
    sort keeps the order of the tests in a file and of the files not named; and xdist is told
    to keep it (its own reorder, by the number of tests per file, would undo it)."""
    from types import SimpleNamespace

    import tomllib
    sys.path.insert(0, str(ROOT))
    import conftest
    names = conftest.LONGEST_FIRST
    assert len(set(names)) == len(names)
    assert all((ROOT / n).is_file() for n in names), [n for n in names if not (ROOT / n).is_file()]
    items = [SimpleNamespace(nodeid=n) for n in
             ("tests/test_api.py::a", "book/beyond.ipynb::Cell 0", "tests/test_api.py::b",
              "tests/test_browser.py::x", "book/beyond.ipynb::Cell 1", "tests/test_zzz.py::c")]
    conftest.pytest_collection_modifyitems(None, None, items)
    assert [i.nodeid for i in items] == ["tests/test_browser.py::x", "book/beyond.ipynb::Cell 0",
                                         "book/beyond.ipynb::Cell 1", "tests/test_api.py::a",
                                         "tests/test_api.py::b", "tests/test_zzz.py::c"]
    opts = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"]["addopts"]
    assert "--no-loadscope-reorder" in opts.split()
