"""Sphinx extension: fracpipe's numba kernels compiled once, on every core, before the chapters.

On a fresh checkout the chapters that execute side by side (``parallelread``) would each
compile the kernels by itself until numba's cache is written.  Here the cache is written
first, the kernels split into parts that compile in separate processes at the same time
(:func:`fracpipe.precompile.precompile`); the chapters then load it.  Where the cache is
written already (any build after the first) this costs the check only, and a build that
executes nothing (``execute_notebooks: off``, as the PDF test builds from the stored outputs)
skips it.  A part that fails is no error: its kernels compile where they are first used, as
without this extension.

Measured on the 2-core machine, fresh clones built one after the other: 293 s without it,
239 s with it (2026-12-18).
"""
import pathlib
import sys


def _precompile(app):
    from sphinx.util import logging
    if getattr(app.config, "nb_execution_mode", "off") == "off":
        return
    root = str(pathlib.Path(app.srcdir).resolve())
    if root not in sys.path:
        sys.path.insert(0, root)            # this checkout's fracpipe, as the chapters import it
    from fracpipe.precompile import precompile
    out = precompile()
    if not out["warm"]:
        failed = f" (failed: {', '.join(out['failed'])})" if out["failed"] else ""
        logging.getLogger(__name__).info(f"fracpipe kernels compiled in {out['seconds']:.1f} s before the "
                                         f"chapters{failed}")


def setup(app):
    app.connect("builder-inited", _precompile)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
