"""The result types every analysis returns: :class:`Branches` (all steady states on a grid)
and :class:`ResponseCurve` (one curve traced through its folds), with per-point stability.

Multiple scales (:mod:`fracpipe.mms`), harmonic balance (:mod:`fracpipe.hb`) and the maps
return these, so figures overlay them uniformly and tables come from one writer,
:meth:`Branches.to_csv` / :meth:`ResponseCurve.to_csv` (the command line uses it too).
"""
from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field, replace

import numpy as np

from . import checks
from .output import check_path, deliver

__all__ = ["Branches", "ResponseCurve", "writable_path", "trace_grid"]


def writable_path(path, name="path"):
    """Check that ``path`` can be written as a file, before any long computation
    (:func:`fracpipe.output.check_path`: regular files only; an existing file is replaced whole).

    Raises
    ------
    ValueError
        If ``path`` is empty, ends in a separator, is a directory, a FIFO or a device, its
        directory does not exist, or it cannot be written.
    """
    return check_path(path, name)


def _numbers(value, name, ndim, nan=False):
    """A float array of ``ndim`` dimensions, finite (NaN allowed with ``nan``: the padding)."""
    arr = np.asarray(value) if not isinstance(value, (str, bytes)) and value is not None else np.asarray(object())
    if arr.dtype.kind not in "iuf" or arr.ndim != ndim:
        raise ValueError(f"{name} must be a {ndim}-D array of real numbers, got {checks.show(value)}")
    arr = arr.astype(float)
    if np.any(np.isinf(arr)) or (not nan and np.any(np.isnan(arr))):
        raise ValueError(f"{name} must be finite{' (NaN only as padding)' if nan else ''}")
    return arr


def _flags(value, name):
    """A boolean array (booleans, or the integers 0 and 1)."""
    arr = np.asarray(value) if not isinstance(value, (str, bytes)) and value is not None else np.asarray(object())
    if arr.dtype.kind not in "biu" or arr.ndim == 0 or arr.dtype.kind in "iu" and np.any((arr != 0) & (arr != 1)):
        raise ValueError(f"{name} must be an array of booleans, got {checks.show(value)}")
    return arr.astype(bool)


def _conversion(xmap, a_scale, name, a_name):
    """The checked arguments of ``converted``."""
    checks.function(xmap, "xmap")
    a_scale = checks.real(a_scale, "a_scale", 0.0, checks.FLOAT_LIMIT, lo_open=True)
    checks.text(name, "name", none=False)
    checks.text(a_name, "a_name", none=False)
    return xmap, a_scale


def _mapped(xmap, x):
    """xmap(x), which must be finite and of x's shape."""
    try:
        y = np.asarray(xmap(x), float)
    except (TypeError, ValueError) as e:
        raise ValueError(f"xmap must map an array of x to numbers: {e}") from None
    if y.shape != np.shape(x) or not np.all(np.isfinite(y)):
        raise ValueError(f"xmap must return finite numbers of the shape of x, {np.shape(x)}")
    return y


def _write(rows, columns, path, header):
    checks.text(header, "header")
    buf = io.StringIO()
    for line in (header or "").splitlines():
        buf.write(f"# {line}\n")
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([f"{v:.10g}" if isinstance(v, float) else v for v in r])
    return deliver(buf.getvalue(), path)


@dataclass(frozen=True)
class Branches:
    """All steady-state amplitudes at each value of a swept variable.

    Attributes
    ----------
    x : ndarray, shape (M,)
        The swept variable (σ, F̄, β, …).
    a : ndarray, shape (M, K)
        Real non-negative amplitudes, sorted, NaN-padded.
    stable : ndarray of bool, shape (M, K)
        Stability of each amplitude (False where ``a`` is NaN).
    name : str
        Name of the swept variable (the CSV column).
    a_name : str
        Name of the amplitude (the CSV column).
    """

    x: np.ndarray
    a: np.ndarray
    stable: np.ndarray
    name: str = "sigma"
    a_name: str = "a"

    def __post_init__(self):
        x = _numbers(self.x, "x", 1)
        a = _numbers(self.a, "a", 2, nan=True)
        st = _flags(self.stable, "stable")
        if a.shape[0] != x.size:
            raise ValueError(f"a must have shape (len(x), K) = ({x.size}, K), got {a.shape} (x: {x.shape})")
        if st.shape != a.shape:
            raise ValueError(f"stable must have the shape of a, {a.shape}; got {st.shape}")
        checks.text(self.name, "name", none=False)
        checks.text(self.a_name, "a_name", none=False)
        for k, v in (("x", x), ("a", a), ("stable", st)):
            object.__setattr__(self, k, v)

    @property
    def count(self) -> np.ndarray:
        """Number of steady states at each x."""
        return np.sum(np.isfinite(self.a), axis=1)

    @property
    def stable_count(self) -> np.ndarray:
        """Number of stable steady states at each x."""
        return np.sum(self.stable & np.isfinite(self.a), axis=1)

    @classmethod
    def stack(cls, x, rows, name, a_name="a"):
        """Branches from one (amplitudes, stable) pair of 1-D arrays per x, NaN-padded."""
        rows = list(rows)
        pairs = []
        for i, r in enumerate(rows):
            try:
                ai, si = r
                ai, si = np.asarray(ai, float), np.asarray(si)
                ok = ai.ndim == 1 and si.shape == ai.shape and (si.dtype.kind in "bi" or si.size == 0)
            except (TypeError, ValueError):
                ok = False
            if not ok:
                raise ValueError(f"rows[{i}] must be a pair (amplitudes, stable) of 1-D arrays of one length, "
                                 f"the second of booleans; got {checks.show(r)}")
            pairs.append((ai, si.astype(bool)))
        width = max([len(ai) for ai, _ in pairs] + [1])
        a = np.full((len(pairs), width), np.nan)
        st = np.zeros((len(pairs), width), bool)
        for i, (ai, si) in enumerate(pairs):
            a[i, : len(ai)] = ai
            st[i, : len(ai)] = si
        return cls(x=np.asarray(x, float), a=a, stable=st, name=name, a_name=a_name)

    @classmethod
    def rebuilt(cls, values, name, point, executor=None, points=None):
        """Branches of an analysis rebuilt for each value of a swept quantity.

        ``point(v)`` returns the (amplitudes, stable) row at one value; it must be picklable
        (a ``functools.partial`` of a module-level function) when ``executor`` is given.
        ``points(vs)``, if given, returns the rows of several values at once (the same rows,
        computed together); ``point`` then only runs where it raises, to name the value.  The
        values run on ``executor`` (see :mod:`fracpipe.parallel`); the result does not depend on it.
        """
        from .parallel import map_items
        values = checks.real_array(values, name, ndim=1)
        rows = map_items(point, [float(v) for v in values], executor=executor, progress=False,
                         label=lambda v: f"{name}={v:.6g}", batch=points)
        return cls.stack(values, rows, name)

    def converted(self, xmap, a_scale, name, a_name):
        """The same states with x → ``xmap(x)`` and a → ``a_scale``·a (e.g. SI units)."""
        xmap, a_scale = _conversion(xmap, a_scale, name, a_name)
        return replace(self, x=_mapped(xmap, self.x), a=self.a * a_scale, name=name, a_name=a_name)

    def to_csv(self, path=None, header=None):
        """Write one row per steady state: ``name, branch, a_name, stable``.

        Parameters
        ----------
        path : str, path-like, file object or None
            Where to write; ``None`` returns the text.  An existing file is overwritten.
        header : str, optional
            Lines written first, each prefixed by ``"# "``.
        """
        rows = [(float(xv), j, float(self.a[i, j]), int(self.stable[i, j]))
                for i, xv in enumerate(self.x) for j in range(self.a.shape[1]) if np.isfinite(self.a[i, j])]
        return _write(rows, [self.name, "branch", self.a_name, "stable"], path, header)


@dataclass(frozen=True)
class ResponseCurve:
    """A response curve traced continuously (through its folds), with per-point stability.

    Attributes
    ----------
    x : ndarray
        Swept variable along the curve (σ, F̄, …).
    a : ndarray
        Amplitude along the curve.
    stable : ndarray of bool
        Stability of each point (True only where it is certified stable).
    folds_x, folds_a : ndarray
        Fold (jump) points on the curve.
    name, a_name : str
        Names of the swept variable and of the amplitude.
    source : object, optional
        What the curve was computed from (a harmonic-balance curve keeps its
        :class:`~fracpipe.hb.continuation.Branch`, with the periodic states).
    undetermined : ndarray of bool, optional
        Points whose stability could not be certified (harmonic balance: an exponent on the
        imaginary axis, as at a fold; see :func:`fracpipe.hb.floquet`); ``stable`` is False
        there.  Default: none.
    breaks : ndarray of int, optional
        Indices where a new piece of the curve starts (a branch that leaves the window and comes
        back into it); plotting does not join across them.  Default: one piece.
    extra : dict of str to ndarray, optional
        Further columns, one value per point (harmonic balance and time integration: the other
        harmonics and modes, ``a{mode}_{harmonic}``); written by ``to_csv(extra=True)``.
    resonance : fracpipe.resonances.Resonance, optional
        The row of :data:`fracpipe.resonances.RESONANCES` the curve belongs to (which harmonic
        ``a`` is), set by the resonances' methods.
    """

    x: np.ndarray
    a: np.ndarray
    stable: np.ndarray
    folds_x: np.ndarray = field(default_factory=lambda: np.zeros(0))
    folds_a: np.ndarray = field(default_factory=lambda: np.zeros(0))
    name: str = "sigma"
    a_name: str = "a"
    source: object = field(default=None, repr=False, compare=False)
    undetermined: np.ndarray = field(default=None, repr=False)
    breaks: np.ndarray = field(default_factory=lambda: np.zeros(0, int), repr=False)
    extra: dict = field(default_factory=dict, repr=False, compare=False)
    resonance: object = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        x = _numbers(self.x, "x", 1)
        a = _numbers(self.a, "a", 1, nan=True)
        st = _flags(self.stable, "stable")
        if a.shape != x.shape or st.shape != x.shape:
            raise ValueError(f"x, a and stable must be 1-D of one length; got {x.shape}, {a.shape}, {st.shape}")
        und = np.zeros(x.shape, bool) if self.undetermined is None else _flags(self.undetermined, "undetermined")
        if und.shape != x.shape:
            raise ValueError(f"undetermined must have the shape of x, {x.shape}; got {und.shape}")
        fx, fa = _numbers(self.folds_x, "folds_x", 1), _numbers(self.folds_a, "folds_a", 1)
        if fx.shape != fa.shape:
            raise ValueError(f"folds_x and folds_a must have one length; got {fx.shape}, {fa.shape}")
        checks.text(self.name, "name", none=False)
        checks.text(self.a_name, "a_name", none=False)
        brk = np.asarray(self.breaks) if not isinstance(self.breaks, (str, bytes)) and self.breaks is not None \
            else np.asarray(object())
        if brk.ndim != 1 or brk.dtype.kind not in "iu" and brk.size or np.any((brk < 0) | (brk > x.size)):
            raise ValueError(f"breaks={checks.show(self.breaks)} must be a 1-D array of indices in [0, {x.size}]")
        if not isinstance(self.extra, dict):
            raise ValueError(f"extra must be a dict of columns, got {type(self.extra).__name__}")
        for k, v in self.extra.items():
            if not isinstance(k, str) or np.shape(v) != x.shape:
                raise ValueError(f"extra column {k!r} must be named by a string and have the shape of x, "
                                 f"{x.shape}; got {np.shape(v)}")
        from .resonances import Resonance
        checks.instance(self.resonance, "resonance", Resonance, "a fracpipe.resonances.Resonance", none=True)
        for k, v in (("x", x), ("a", a), ("stable", st), ("undetermined", und), ("folds_x", fx), ("folds_a", fa),
                     ("breaks", brk.astype(int))):
            object.__setattr__(self, k, v)

    @property
    def peak(self):
        """(x, a) of the largest amplitude on the traced curve."""
        if self.a.size == 0:
            raise ValueError("the curve is empty: it has no peak")
        i = int(np.nanargmax(self.a))
        return float(self.x[i]), float(self.a[i])

    def segments(self):
        """Yield (x, a, stable) pieces of constant stability, for plotting."""
        if self.a.size == 0:
            return
        cut = np.flatnonzero(np.diff(self.stable.astype(int))) + 1
        brk = np.asarray(self.breaks, int)
        starts = np.unique(np.r_[0, cut, brk])
        ends = np.r_[starts[1:], self.a.size]
        for s, e in zip(starts, ends):
            # overlap one point so the line is continuous, except across a break
            e2 = e if e in brk else min(e + 1, self.a.size)
            yield self.x[s:e2], self.a[s:e2], bool(self.stable[s])

    def converted(self, xmap, a_scale, name, a_name):
        """The same curve with x → ``xmap(x)`` and a → ``a_scale``·a (e.g. SI units)."""
        xmap, a_scale = _conversion(xmap, a_scale, name, a_name)
        fx = _mapped(xmap, self.folds_x) if self.folds_x.size else self.folds_x
        return replace(self, x=_mapped(xmap, self.x), a=self.a * a_scale, folds_x=fx,
                       folds_a=self.folds_a * a_scale, name=name, a_name=a_name)

    def to_csv(self, path=None, header=None, extra=False):
        """Write one row per point of the curve, then one per fold: ``name, a_name, stable, point``.

        ``point`` is ``curve`` or ``fold``; ``stable`` is 1 or 0, and empty where the verdict is
        undetermined and on the fold rows.  The columns are the same whatever the method that
        computed the curve; ``extra=True`` appends the :attr:`extra` columns (empty on the fold
        rows).  ``path`` and ``header`` as for :meth:`Branches.to_csv`.
        """
        names = sorted(self.extra) if checks.flag(extra, "extra") else []
        cols = [np.asarray(self.extra[k], float) for k in names]
        rows = [(float(x), float(a), "" if u else int(s), "curve", *(float(c[i]) for c in cols))
                for i, (x, a, s, u) in enumerate(zip(self.x, self.a, self.stable, self.undetermined))]
        rows += [(float(x), float(a), "", "fold", *([""] * len(names))) for x, a in zip(self.folds_x, self.folds_a)]
        return _write(rows, [self.name, self.a_name, "stable", "point", *names], path, header)


def trace_grid(x, a, stable, fold, name) -> ResponseCurve:
    """A traced curve from every steady state on a grid: the states at each x (columns ascending,
    NaN-padded, as in :class:`Branches`) are followed from one x to the next, and the two states
    that are born or die together between two grid points are joined at their fold.

    Parameters
    ----------
    x : ndarray, shape (n,)
        The grid, ascending.
    a, stable : ndarray, shape (n, m)
    fold : callable
        ``fold(x_lo, x_hi) -> (x_f, a_f)``: the fold between two grid points where a pair is
        born or dies (its amplitude: the double root).
    name : str

    Returns
    -------
    ResponseCurve
        Each connected piece from one open end to the other (a new piece starts at ``breaks``);
        the folds are points of the curve (unstable, where the two states meet).
    """
    tracks, births, deaths, active = [], [], [], []

    def new():
        tracks.append([])
        return len(tracks) - 1

    def nearest(ids, vals, i):
        """The offset o of the window ids[o:o+len(vals)] (or vals[o:…]) that matches best."""
        prev = np.array([a[tracks[t][-1]] for t in ids]) if ids else np.zeros(0)
        big, small = (prev, vals) if prev.size > vals.size else (vals, prev)
        offs = (0, big.size - small.size)
        return min(offs, key=lambda o: float(np.sum(np.abs(big[o:o + small.size] - small))))

    for i in range(len(x)):
        cols = np.flatnonzero(np.isfinite(a[i]))
        vals = a[i, cols]
        m, k = len(active), cols.size
        if i == 0:
            active = [new() for _ in cols]
        elif k == m + 2:
            o = nearest(active, vals, i)
            born = [new(), new()]
            active = ([*born, *active] if o == 2 else [*active, *born]) if m else born
            births.append((born[0], born[1], i))
        elif k == m - 2:
            o = nearest(active, vals, i)
            dying = active[:2] if o == 2 else active[m - 2:]
            deaths.append((dying[0], dying[1], i))
            active = [t for t in active if t not in dying]
        elif k != m:
            continue                # a double root on the grid: the neighbours decide
        for t, j in zip(active, cols):
            tracks[t].append((i, j))
    link = {}
    for t1, t2, i in births:
        f = fold(x[i - 1], x[i])
        link[(t1, "start")], link[(t2, "start")] = (t2, "start", f), (t1, "start", f)
    for t1, t2, i in deaths:
        f = fold(x[i - 1], x[i])
        link[(t1, "end")], link[(t2, "end")] = (t2, "end", f), (t1, "end", f)
    def order(te):
        """Open starts by x, then open ends (at the grid's end) by amplitude."""
        t, end = te
        i, j = tracks[t][0] if end == "start" else tracks[t][-1]
        return (x[i] if end == "start" else np.inf, a[i, j])

    opened = sorted(((t, e) for t in range(len(tracks)) if tracks[t] for e in ("start", "end")
                     if (t, e) not in link), key=order)
    xs, as_, st, breaks, seen, folds = [], [], [], [], set(), []

    def at_fold(f):
        xs.append(f[0])
        as_.append(f[1])
        st.append(False)
        folds.append(f)

    # open pieces first, then closed loops (a pair born and dying in the window), from a birth
    for t, end in opened + [(t, "start") for t in range(len(tracks)) if tracks[t]]:
        if t in seen:
            continue
        breaks.append(len(xs))
        if (t, end) in link:
            at_fold(link[(t, end)][2])
        while t not in seen:
            seen.add(t)
            pts = tracks[t] if end == "start" else tracks[t][::-1]
            xs += [x[i] for i, _ in pts]
            as_ += [a[i, j] for i, j in pts]
            st += [bool(stable[i, j]) for i, j in pts]
            nxt = link.get((t, "end" if end == "start" else "start"))
            if nxt is None:
                break
            t, end, f = nxt
            at_fold(f)
    folds = sorted(set(folds))
    return ResponseCurve(x=np.asarray(xs, float), a=np.asarray(as_, float), stable=np.asarray(st, bool),
                         folds_x=np.array([f[0] for f in folds]), folds_a=np.array([f[1] for f in folds]),
                         name=name, breaks=np.asarray(breaks[1:], int))
