"""Sphinx extension: execute the chapters on every core, one chapter per process.

myst-nb executes a notebook while Sphinx reads it, and Sphinx reads in parallel when it is
given ``-j N``.  Jupyter Book 1.x's ``jupyter-book build`` has no such option (its
``build_sphinx`` takes ``jobs`` but the command line never passes it), so this extension sets
the number of processes when the configuration is read, before the builder is made:
``parallelread_jobs`` in ``sphinx: config:`` of ``_config.yml``, ``"auto"`` (the default) for
the cores this process may use, ``1`` for the serial build.

Sphinx cuts the documents into as many contiguous runs as it has processes (alphabetically:
one process would get the hb chapter with five others).  Here every document is its own
task, and a free process takes the next one, so the cores stay busy until the last chapter.

The longest chapters start first (``parallelread_first`` in ``sphinx: config:``, longest
first; the documents it does not name follow, in Sphinx's order), so that the last to end is
a short one.  Sphinx's ``ParallelTasks`` starts the first tasks it is given on the free
processes and then, as each process frees, the waiting task given *last* (it pops a dict);
:func:`_one_per_task` hands the tasks over in the order that makes the chapters start in the
order wanted (``tests/test_book.py`` runs Sphinx's ``ParallelTasks`` on it).  Measured on a
fresh clone (2026-12-21, two cores): in Sphinx's order the book's chapters started beyond,
then yourpipe, verification, superharmonic, … (reverse alphabetical), and one core was idle
for the last 9 s of the 108 s the chapters took, while conclusions (11.5 s) ran on the other.
The API page heads the list: its autodoc (~9 s) makes it the longest document of a build from
the stored outputs (the tests' HTML and PDF).  Sphinx's parallel write cuts its pages with the
same function, so they too are handed to the writers in this order.

On a fresh checkout the first chapters would compile fracpipe's numba kernels side by side,
each its own copy until numba's cache is written.  Compiling them once in one process before
the chapters start was measured and is slower on two cores (392 s against 366 s for the whole
build, from fresh clones one after the other): one core waits for the other.  Compiling them
in two parts side by side first (``precompile``, this book's next extension) keeps both cores
busy and compiles each kernel once: 239 s against 293 s for the whole build, fresh clones one
after the other (2026-12-18).

Each kernel gets one BLAS thread unless the environment already says otherwise: two kernels
with OpenBLAS's own threads would oversubscribe two cores (the tests do the same,
``conftest.py``).  Results do not depend on it.

Everything a chapter produces travels back to the main process as Sphinx's parallel read
always does (each process returns its environment, and every extension merges its part);
the book's own extensions declare themselves safe for it, and a cell that raises, or a
warning under ``-W``, fails the build as it does serially (the failing cell and its error
are printed from the chapter's process).  One extension that
``sphinx_external_toc`` always loads, ``sphinx_multitoc_numbering`` 0.1, declares nothing
(Sphinx would then warn and read serially); all it does is replace the section numbering,
which Sphinx runs in the main process after the read, so it is declared safe here.
"""
import os
import sys
import traceback

import sphinx.builders


def _one_per_task(docnames, nproc, maxbatch=10):
    """Every document its own task (Sphinx's ``make_chunks`` signature), handed to Sphinx's
    ``ParallelTasks`` so that they start in the order of ``docnames``: the first ``nproc`` at
    once, and the others, as processes free, in reverse order of hand-over (see the module text)."""
    tasks = [[name] for name in docnames]
    return tasks[:nproc] + tasks[:nproc - 1:-1]


def _longest_first(app, env, docnames):
    """Reorder the documents to read (``env-before-read-docs``, in place): those named in
    ``parallelread_first`` first, in its order, then the others in Sphinx's order."""
    first = app.config.parallelread_first
    if not isinstance(first, (list, tuple)) or not all(isinstance(d, str) for d in first):
        raise ValueError(f"parallelread_first must be a list of document names, got {first!r}")
    unknown = [d for d in first if d not in env.found_docs]
    if unknown:
        raise ValueError(f"parallelread_first names documents the book does not have: {', '.join(unknown)}")
    rank = {d: i for i, d in enumerate(first)}
    docnames.sort(key=lambda d: rank.get(d, len(rank)))       # stable: the rest keep their order


def _jobs(app, config):
    value = config.parallelread_jobs
    if value == "auto":
        jobs = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    elif isinstance(value, int) and not isinstance(value, bool) and value >= 1:
        jobs = value
    else:
        raise ValueError(f"parallelread_jobs must be 'auto' or an integer >= 1, got {value!r}")
    jobs = max(int(jobs or 1), app.parallel)      # an explicit sphinx-build -j N wins if larger
    app.parallel = jobs
    numbering = app.extensions.get("sphinx_multitoc_numbering")
    if numbering is not None:
        for kind in ("parallel_read_safe", "parallel_write_safe"):
            if getattr(numbering, kind, None) is None:
                setattr(numbering, kind, True)
    if jobs > 1:
        for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            os.environ.setdefault(var, "1")


def _report_failures(app):
    """A chapter that fails in a process of its own is reported by Sphinx with the notebook's
    name only (the cause stays in that process); print the whole traceback there, with the
    cell and its error, as the serial build shows it."""
    if app.parallel <= 1:
        return
    read_doc = app.builder.read_doc

    def read_doc_reporting(docname, **options):
        try:
            return read_doc(docname, **options)
        except Exception:
            print(f"\n{docname} failed:", file=sys.stderr)
            traceback.print_exc(file=sys.stderr)
            sys.stderr.flush()
            raise

    app.builder.read_doc = read_doc_reporting


def setup(app):
    app.add_config_value("parallelread_jobs", "auto", "", types=(str, int))
    app.add_config_value("parallelread_first", [], "", types=(list, tuple))
    app.connect("env-before-read-docs", _longest_first)
    app.connect("config-inited", _jobs)
    app.connect("builder-inited", _report_failures)
    sphinx.builders.make_chunks = _one_per_task
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
