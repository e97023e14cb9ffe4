"""Running independent pieces of a sweep on any ``concurrent.futures.Executor``.

fracpipe has no parallel layer of its own: a sweep or a map takes ``executor=``, any
:class:`concurrent.futures.Executor`, and hands it chunks of its work.

====================================================  =========================================
``executor=None`` (default)                           serial, in this process
``concurrent.futures.ProcessPoolExecutor(2)``         the cores of this machine
``distributed.Client(...).get_executor()``            a Dask cluster (a ``LocalCluster`` or
                                                      a scheduler address), unchanged code
====================================================  =========================================

The work is cut into chunks (about four per worker, so that the scheduling overhead stays
small), interleaved: chunk c holds items c, c + n_chunks, …, so that a cost that grows along
the grid is shared and no slow chunk is left for the end.  Each chunk runs the same function
on its items, and the results are put back in the order of the items, so **the result is the
same whichever executor runs it**.  The function and the
items must be picklable for a process pool or a cluster (module-level functions and plain
data; fracpipe's own work functions are).

Each chunk runs with one BLAS thread (``threadpoolctl``): the work is many small matrices,
where OpenBLAS's threads only add overhead (an HB map: 7.8 s with one thread, 9.9 s with
two, serially), and the workers of a pool then do not compete for the cores.

A sweep whose items are cheaper computed together (the multiple-scales ``response_vs``, whose
values' steady states are solved in one array call) also gives ``batch=``, a function of a
whole chunk that returns the same results; a chunk where it raises runs again item by item.

A failing item does not disappear in a worker: the original exception is raised again here,
with a note naming the item (the grid point) that failed.  Long runs show a ``tqdm``
progress bar (in a terminal and in notebooks) counting finished chunks; ``progress=False``
turns it off, ``True`` forces it.
"""
from __future__ import annotations

import concurrent.futures
import math
import os
import sys
import time
import warnings

from . import checks

__all__ = ["map_items", "check_executor", "workers_of"]

#: chunks per worker when ``chunksize`` is not given
CHUNKS_PER_WORKER = 4
#: a run whose first chunk takes longer than this many seconds shows a progress bar (``progress=None``)
PROGRESS_AFTER = 2.0


def check_executor(executor):
    """``executor`` itself when it is None or a :class:`concurrent.futures.Executor`; a ValueError otherwise."""
    if executor is None:
        return executor
    if isinstance(executor, concurrent.futures.Executor):
        if any(getattr(executor, a, False) is True for a in ("_shutdown", "_shutdown_thread", "_broken")):
            raise ValueError(f"executor={type(executor).__name__} has been shut down (or is broken): "
                             "pass a running Executor, or None for serial")
        return executor
    raise ValueError(f"executor must be a concurrent.futures.Executor (a ProcessPoolExecutor, or Dask's "
                     f"Client.get_executor()) or None for serial, got {type(executor).__name__}")


def workers_of(executor) -> int:
    """The number of workers an executor runs (1 for serial; best effort for others)."""
    if executor is None:
        return 1
    for attr in ("_max_workers",):
        n = getattr(executor, attr, None)
        if isinstance(n, int) and n > 0:
            return n
    client = getattr(executor, "_client", None)                 # distributed's ClientExecutor
    if client is not None:
        try:
            return max(1, sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values()))
        except Exception:                                       # noqa: BLE001 - a size estimate only
            pass
    return os.cpu_count() or 1


def _run_chunk(fn, items, indices, batch=None):
    """Run ``fn`` on each item with one BLAS thread; on failure return the index and the exception
    instead of raising, so that the caller can name the item.

    With ``batch``, ``batch(items)`` runs first; its warnings are shown only when it succeeds, and
    when it raises the items run one by one through ``fn``, which names the one that fails."""
    from threadpoolctl import threadpool_limits
    out = []
    with threadpool_limits(limits=1, user_api="blas"):
        if batch is not None:
            try:
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always")
                    out = list(batch(items))
                if len(out) != len(items):
                    raise ValueError(f"batch returned {len(out)} results for {len(items)} items")
                # an "error" filter raises here as it would have item by item: the items then say which
                for w in caught:
                    warnings.warn_explicit(w.message, w.category, w.filename, w.lineno, source=w.source)
                return ("ok", indices, out)
            except Exception:                                   # noqa: BLE001 - item by item below
                out = []
        for i, item in zip(indices, items):
            try:
                out.append(fn(item))
            except Exception as e:                              # noqa: BLE001 - re-raised by the caller
                return ("error", i, e)
    return ("ok", indices, out)


def _progress_bar(total, desc, progress):
    if progress is not None:
        progress = checks.flag(progress, "progress")
    if progress is False:
        return None
    try:                                   # a widget in notebooks when ipywidgets is there, text otherwise
        import ipywidgets  # noqa: F401
        from tqdm.auto import tqdm
    except ImportError:
        from tqdm import tqdm
    return tqdm(total=total, desc=desc, unit="chunk", leave=False, file=sys.stderr,
                disable=False if progress else None)


def map_items(fn, items, *, executor=None, chunksize=None, progress=None, desc="fracpipe", label=None,
              batch=None):
    """``[fn(item) for item in items]``, in chunks on ``executor`` (see the module text).

    Parameters
    ----------
    fn : callable
        A picklable function of one item.
    items : sequence
    executor : concurrent.futures.Executor, optional
        None: serial.
    chunksize : int, optional
        Items per chunk (default: about four chunks per worker).
    progress : bool, optional
        Show a tqdm bar; None: only when the first chunk took longer than ``PROGRESS_AFTER`` s
        and more are left.
    desc : str
        The bar's label.
    label : callable, optional
        ``label(item) -> str`` naming an item in an error note (default ``repr``).
    batch : callable, optional
        ``batch(chunk) -> [fn(item) for item in chunk]``, computed together (a picklable
        function, like ``fn``).  Each chunk runs it; a chunk where it raises runs again item by
        item, so the error is the item's own and names it, and the batch's warnings are dropped.

    Raises
    ------
    ValueError
        For an executor that is not an Executor, or a bad ``chunksize``.
    Exception
        The first failing item's own exception, with a note naming it.
    """
    check_executor(executor)
    items = list(items)
    n = len(items)
    if n == 0:
        return []
    if chunksize is None:
        chunksize = max(1, math.ceil(n / (CHUNKS_PER_WORKER * workers_of(executor))))
    elif isinstance(chunksize, bool) or not isinstance(chunksize, int) or chunksize < 1:
        raise ValueError(f"chunksize={chunksize!r} must be a positive integer")
    n_chunks = math.ceil(n / chunksize)
    # interleaved: chunk c holds items c, c + n_chunks, …, so that a cost that grows along the
    # grid (a larger force, a longer continuation) is shared by all chunks
    chunks = [list(range(c, n, n_chunks)) for c in range(n_chunks)]
    results = [None] * n
    bar = None
    t0 = time.perf_counter()

    def _take(outcome):
        kind, where, payload = outcome
        if kind == "error":
            name = label(items[where]) if label is not None else repr(items[where])
            payload.add_note(f"(fracpipe: raised at item {where} of {n}: {name})")
            raise payload
        for i, r in zip(where, payload):
            results[i] = r

    def _tick(done):
        nonlocal bar
        if bar is None and (progress or (progress is None and time.perf_counter() - t0 > PROGRESS_AFTER
                                         and done < n_chunks)):
            bar = _progress_bar(n_chunks, desc, progress)
            if bar is not None:
                bar.update(done)
            return
        if bar is not None:
            bar.update(1)

    try:
        if executor is None:
            for k, idx in enumerate(chunks):
                _take(_run_chunk(fn, [items[i] for i in idx], idx, batch))
                _tick(k + 1)
        else:
            try:
                futures = [executor.submit(_run_chunk, fn, [items[i] for i in idx], idx, batch)
                           for idx in chunks]
            except RuntimeError as e:              # shut down meanwhile ("cannot schedule new futures")
                raise ValueError(f"executor={type(executor).__name__} refused the work: {e}") from None
            try:
                for k, fut in enumerate(concurrent.futures.as_completed(futures)):
                    _take(fut.result())
                    _tick(k + 1)
            except BaseException:
                for f in futures:
                    f.cancel()
                raise
    finally:
        if bar is not None:
            bar.close()
    return results
