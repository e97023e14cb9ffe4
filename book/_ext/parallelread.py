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
    """Every document its own task (Sphinx's ``make_chunks`` signature)."""
    return [[name] for name in docnames]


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
    app.connect("config-inited", _jobs)
    app.connect("builder-inited", _report_failures)
    sphinx.builders.make_chunks = _one_per_task
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
