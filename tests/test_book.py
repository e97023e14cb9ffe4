"""The stored chapters as a reader gets them: executed, without errors, readable in a browser."""
import json
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "book").glob("*.ipynb"))
#: code cells are read in the rendered book without sideways scrolling
WIDTH = 88


def _code_cells(path):
    nb = json.loads(path.read_text())
    return [(i, c) for i, c in enumerate(nb["cells"])
            if c["cell_type"] == "code" and "".join(c["source"]).strip()]


def test_every_chapter_is_in_the_table_of_contents():
    listed = set(re.findall(r"file:\s*(book/\S+)", (ROOT / "_toc.yml").read_text()))
    listed |= set(re.findall(r"root:\s*(book/\S+)", (ROOT / "_toc.yml").read_text()))
    assert NOTEBOOKS and {f"book/{p.stem}" for p in NOTEBOOKS} <= listed


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_stored_outputs_are_complete(path):
    # nbval skips a cell stored unexecuted, so its outputs would never be compared
    cells = _code_cells(path)
    unrun = [i for i, c in cells if c.get("execution_count") is None]
    errors = [i for i, c in cells for o in c.get("outputs", []) if o["output_type"] == "error"]
    assert not unrun, f"{path.name}: cells {unrun} stored unexecuted"
    assert not errors, f"{path.name}: cells {errors} stored with an error"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_code_cells_fit_the_page(path):
    long = [(i, len(line)) for i, c in _code_cells(path)
            for line in "".join(c["source"]).splitlines() if len(line) > WIDTH]
    assert not long, f"{path.name}: lines wider than {WIDTH} columns (cell, width): {long}"


#: a chapter's code cell is read at a glance; longer work belongs in fracpipe
CELL_LINES = 25


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_code_cells_are_short(path):
    long = [(i, n) for i, c in _code_cells(path)
            if (n := len("".join(c["source"]).splitlines())) > CELL_LINES]
    assert not long, f"{path.name}: cells longer than {CELL_LINES} lines (cell, lines): {long}"


def _glued_numbers(path):
    out = []
    for i, c in _code_cells(path):
        for o in c.get("outputs", []):
            text = o.get("data", {}).get("application/papermill.record/text/plain")
            if text is None:
                continue
            text = "".join(text) if isinstance(text, list) else text
            try:
                out.append((i, text, float(text)))
            except ValueError:
                pass
    return out


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_glued_numbers_carry_no_rounding_noise(path):
    # nbval compares a glued number as text: its last digits must not be the rounding noise
    # of a long computation, which differs between machines (fracpipe.figures.prose.glue)
    from fracpipe.figures.prose import DIGITS, number
    noisy = [(i, t) for i, t, v in _glued_numbers(path) if number(v, DIGITS) != v]
    assert not noisy, f"{path.name}: glued numbers with more than {DIGITS} digits (cell, value): {noisy}"


def test_glue_rounds_numbers_only():
    from fracpipe.figures.prose import number
    assert number(0.36969634952529473) == 0.369696
    assert number(-12.719587626562578) == -12.7196
    assert number(3.4987617162059115e-7) == 3.49876e-7
    assert number(2.0884245572935445, 3) == 2.09
    for bad in ("1", None, True, 1 + 2j):
        with pytest.raises(ValueError, match="value"):
            number(bad)
    for bad in (0, 18, 2.5, True):
        with pytest.raises(ValueError, match="digits"):
            number(1.0, bad)


_GLUE_RECORDS = r"""
import json, sys
import matplotlib
matplotlib.use("agg")
import matplotlib.pyplot as plt
from IPython.core.interactiveshell import InteractiveShell
from IPython.core.pylabtools import select_figure_formats
from IPython.utils.capture import capture_output
shell = InteractiveShell.instance()
select_figure_formats(shell, {"png"})
from fracpipe.figures import prose
fig, ax = plt.subplots(figsize=(2, 1.5))
ax.plot([0, 1], [1, 0])
values = [("f", 0.36969634952529473), ("i", 7), ("b", True), ("s", "text"), ("fig", fig)]

def records(glue):
    out = []
    for display in (False, True):
        for name, v in values:
            with capture_output() as c:
                glue(name, v, display=display)
            out += [(o.data, o.metadata) for o in c.outputs]
    return out

mine = records(prose.glue)
light = "nbformat" not in sys.modules
# myst_nb's glue imports nbformat; jsonschema then skips the IRI format checker whose grammar
# takes 3 s to build (the glue itself does not validate anything)
sys.modules["rfc3987_syntax"] = None
import myst_nb
theirs = records(lambda name, v, display: myst_nb.glue(name, prose.number(v) if name == "f" else v, display))
print(json.dumps(dict(light=light, same=mine == theirs, n=len(mine),
                      png=any("application/papermill.record/image/png" in d for d, _ in mine))))
"""


def test_glue_writes_myst_nbs_record_without_importing_nbformat():
    # fracpipe.figures.prose.glue makes the record itself: myst_nb.ext.glue imports nbformat's
    # validator (about 3 s in every chapter's kernel); the record must stay the one myst-nb reads
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-c", _GLUE_RECORDS], capture_output=True, text=True, cwd=ROOT,
                       timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out == dict(light=True, same=True, n=10, png=True), out


def test_the_build_executes_one_chapter_per_task_on_the_cores_it_is_given(monkeypatch):
    # book/_ext/parallelread.py: Jupyter Book's command has no -j; the extension sets it
    import importlib.util
    import os
    spec = importlib.util.spec_from_file_location("parallelread", ROOT / "book" / "_ext" / "parallelread.py")
    ext = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ext)
    assert ext._one_per_task(["book/hb", "book/intro", "index"], 2) == [["book/hb"], ["book/intro"], ["index"]]
    assert ext._one_per_task(list("abcde"), 2) == [["a"], ["b"], ["e"], ["d"], ["c"]]

    class Numbering:
        name = "sphinx_multitoc_numbering"

    class App:
        def __init__(self):
            self.parallel, self.extensions = 1, {"sphinx_multitoc_numbering": Numbering()}

    class Config:
        def __init__(self, jobs):
            self.parallelread_jobs = jobs

    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    app = App()
    ext._jobs(app, Config(3))
    assert app.parallel == 3 and os.environ["OPENBLAS_NUM_THREADS"] == "1"
    assert app.extensions["sphinx_multitoc_numbering"].parallel_read_safe is True
    app = App()
    ext._jobs(app, Config("auto"))
    assert app.parallel == len(os.sched_getaffinity(0))
    for bad in (0, -2, "two", True, 1.5, None):
        with pytest.raises(ValueError, match="parallelread_jobs must be 'auto' or an integer >= 1"):
            ext._jobs(App(), Config(bad))
    cfg = (ROOT / "_config.yml").read_text()
    assert "parallelread: book/_ext" in cfg and "parallelread_jobs: auto" in cfg


# how long each stand-in document takes: the starts of the waiting ones then fall >= 0.2 s
# apart (0.2, 0.55, 0.9, 1.25 s), whatever the machine's load does to a fork's latency
_TAKES = {"book/hb": 0.2, "book/primary": 0.55, "book/beyond": 0.7, "book/api": 0.7, "book/errata": 0.7,
          "book/intro": 0.1}


def _started(chunk):
    import time
    t = time.monotonic()
    time.sleep(_TAKES[chunk[0]])
    return chunk[0], t


def test_the_longest_chapters_start_first_in_sphinxs_parallel_tasks():
    # book/_ext/parallelread.py: the documents ordered by parallelread_first, and handed to
    # Sphinx's own ParallelTasks (as its parallel read does) so that they start in that order
    import importlib.util
    import types
    from sphinx.util.parallel import ParallelTasks
    spec = importlib.util.spec_from_file_location("parallelread", ROOT / "book" / "_ext" / "parallelread.py")
    ext = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ext)
    docs = ["book/api", "book/beyond", "book/errata", "book/hb", "book/intro", "book/primary"]
    app = types.SimpleNamespace(config=types.SimpleNamespace(parallelread_first=["book/hb", "book/primary",
                                                                                  "book/beyond"]))
    env = types.SimpleNamespace(found_docs=set(docs))
    order = list(docs)
    ext._longest_first(app, env, order)
    assert order == ["book/hb", "book/primary", "book/beyond", "book/api", "book/errata", "book/intro"]
    started = []
    tasks = ParallelTasks(2)
    for chunk in ext._one_per_task(order, 2):
        tasks.add_task(_started, chunk, lambda arg, result: started.append(result))
    tasks.join()
    by_start = [name for name, _ in sorted(started, key=lambda r: r[1])]
    assert set(by_start[:2]) == set(order[:2]) and by_start[2:] == order[2:], started
    for bad in (["book/nothere"], "book/hb", [1]):
        app.config.parallelread_first = bad
        with pytest.raises(ValueError, match="parallelread_first"):
            ext._longest_first(app, env, list(docs))
    # the configuration names chapters the book has (a stale name is an error at build time)
    import yaml
    cfg = yaml.safe_load((ROOT / "_config.yml").read_text())["sphinx"]["config"]["parallelread_first"]
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    files = {toc["root"]} | {c["file"] for part in toc["parts"] for c in part["chapters"]}
    assert cfg and set(cfg) <= files and len(set(cfg)) == len(cfg), cfg


@pytest.mark.parametrize("jobs", [1, 2, "auto"])
def test_the_parallel_read_setting_is_taken_without_a_warning(tmp_path, jobs):
    # the README's "parallelread_jobs: 1" for a serial build must not be a type warning (-W)
    import os
    import sys
    from sphinx.application import Sphinx
    from sphinx.util.docutils import docutils_namespace
    (tmp_path / "index.rst").write_text("Title\n=====\n\nText.\n")
    (tmp_path / "conf.py").write_text(f"import sys\nsys.path.insert(0, {str(ROOT / 'book' / '_ext')!r})\n"
                                      f"extensions = ['parallelread']\nparallelread_jobs = {jobs!r}\n")
    with docutils_namespace():           # a Sphinx application per test, as jupyter-book makes one
        app = Sphinx(str(tmp_path), str(tmp_path), str(tmp_path / "out"), str(tmp_path / "doctrees"), "html",
                     status=None, warning=sys.stderr, warningiserror=True)
        assert app.parallel == (len(os.sched_getaffinity(0)) if jobs == "auto" else jobs)
        app.build()
    assert (tmp_path / "out" / "index.html").exists()
