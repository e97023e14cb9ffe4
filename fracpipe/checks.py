"""Input checks shared by every part of fracpipe.

Each check returns the validated value or raises :class:`ValueError` whose message
names the parameter, the value given and the valid range, e.g.
``alpha=1.0000001 is outside the valid range (0, 1]``.  Booleans are not numbers
here (``alpha=True`` is refused), non-finite values are refused, and array
arguments are checked for shape and finiteness.

The limits at the end refuse work that cannot finish on one machine (a grid of
10⁸ points, an O(N²) integration of 10⁶ steps); each names the estimate, the limit
and the keyword that raises it.
"""
from __future__ import annotations

import math
import numbers

import numpy as np

__all__ = ["show", "interval", "real", "integer", "real_array", "choice", "limit", "instance", "text",
           "function", "broadcast", "MAX_POINTS", "MAX_MEMORY", "FLOAT_LIMIT"]

#: Largest number of points a curve, grid or map may have unless the caller raises it.
MAX_POINTS = 2_000_000
#: Largest working memory (bytes) a computation may plan unless the caller raises it.
MAX_MEMORY = 4 * 2**30
#: The magnitude beyond which a parameter's squares and products leave the float range
#: (1e100² = 1e200 < 1.8e308): the upper end of every unbounded parameter
FLOAT_LIMIT = 1e100


def show(v) -> str:
    """A value as the user typed it: 1.0000001 stays 1.0000001 (never rounded to 1)."""
    if isinstance(v, (bool, np.bool_)):
        return repr(bool(v))
    if isinstance(v, (numbers.Integral, np.integer)):
        return str(int(v))
    if isinstance(v, (numbers.Real, np.floating)):
        return repr(float(v))                  # as given: 2.0 stays 2.0, 1e300 stays 1e+300
    text = repr(v)
    return text if len(text) <= 60 else text[:57] + "..."


def interval(lo=None, hi=None, lo_open=False, hi_open=False) -> str:
    """``(0, 1]``-style text of a range (None is unbounded)."""
    left = "(" if lo is None or lo_open else "["
    right = ")" if hi is None or hi_open else "]"
    lo_s = "-inf" if lo is None else _bound(lo)
    hi_s = "inf" if hi is None else _bound(hi)
    return f"{left}{lo_s}, {hi_s}{right}"


def _bound(v) -> str:
    """A range's end, compactly (0, not 0.0; the user's values are shown as given by :func:`show`)."""
    if isinstance(v, (numbers.Real, np.floating)) and not isinstance(v, (bool, np.bool_)):
        f = float(v)
        if f.is_integer() and abs(f) < 1e15:
            return str(int(f))
    return show(v)


def _text(hint):
    """A message's hint: the text, or the text a function gives (made only when it is raised)."""
    return hint() if callable(hint) else hint


def _inside(v, lo, hi, lo_open, hi_open):
    ok = True
    if lo is not None:
        ok &= (v > lo) if lo_open else (v >= lo)
    if hi is not None:
        ok &= (v < hi) if hi_open else (v <= hi)
    return ok


def real(value, name, lo=None, hi=None, *, lo_open=False, hi_open=False, hint="") -> float:
    """A finite real number in the range (``lo``, ``hi``) with the given openness.

    Raises
    ------
    ValueError
        ``name=value must be a real number`` (booleans, strings, arrays),
        ``... must be a finite number`` (NaN, ±inf) or ``... is outside the valid range``.
        ``hint`` (text, or a function giving it: made only for the message) ends it.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Real, np.floating, np.integer)):
        if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "fiu":
            value = value.item()
        else:
            raise ValueError(f"{name}={show(value)} must be a real number{_text(hint)}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name}={show(v)} must be a finite number{_text(hint)}")
    if not _inside(v, lo, hi, lo_open, hi_open):
        raise ValueError(f"{name}={show(value)} is outside the valid range {interval(lo, hi, lo_open, hi_open)}{_text(hint)}")
    return v


def integer(value, name, lo=None, hi=None) -> int:
    """An integer (not a bool, not a float) in [lo, hi]."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Integral, np.integer)):
        raise ValueError(f"{name}={show(value)} must be an integer in {interval(lo, hi)}")
    v = int(value)
    if not _inside(v, lo, hi, False, False):
        raise ValueError(f"{name}={v} is outside the valid range {interval(lo, hi)}")
    return v


def real_array(value, name, lo=None, hi=None, *, lo_open=False, hi_open=False, shape=None, ndim=None,
               nonempty=True, hint="") -> np.ndarray:
    """A float array whose every element is finite and inside the range.

    ``shape`` (tuple, ``None`` entries free) or ``ndim`` constrain the shape; an empty
    array is refused unless ``nonempty=False``; ``hint`` as in :func:`real`.
    """
    if isinstance(value, (bool, np.bool_, str, bytes)):
        raise ValueError(f"{name}={show(value)} must be a real number or an array of real numbers{_text(hint)}")
    try:
        arr = np.asarray(value)
    except Exception:  # ragged sequences and the like
        raise ValueError(f"{name}={show(value)} must be a real number or an array of real numbers{_text(hint)}") from None
    if arr.dtype == bool or arr.dtype.kind not in "fiu":
        raise ValueError(f"{name}={show(value)} must be a real number or an array of real numbers{_text(hint)}")
    arr = arr.astype(float)
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(f"{name} must have {ndim} dimension(s), got shape {arr.shape}{_text(hint)}")
    if shape is not None:
        if arr.ndim != len(shape) or any(s is not None and s != a for s, a in zip(shape, arr.shape)):
            want = "(" + ", ".join("any" if s is None else str(s) for s in shape) + ")"
            raise ValueError(f"{name} must have shape {want}, got {arr.shape}{_text(hint)}")
    if nonempty and arr.size == 0:
        raise ValueError(f"{name} is empty: give at least one value{_text(hint)}")
    ranged = lo is not None or hi is not None
    if arr.size == 1:                         # one value (a sweep's point): the same checks in Python
        v = arr.item()
        if not math.isfinite(v):
            raise ValueError(_not_finite(name, arr, 0, hint))
        if ranged and not _inside(v, lo, hi, lo_open, hi_open):
            raise ValueError(_outside(name, arr, 0, lo, hi, lo_open, hi_open, hint))
        return arr
    finite = np.isfinite(arr)
    if not finite.all():
        raise ValueError(_not_finite(name, arr, int(np.argmin(finite.ravel())), hint))
    if ranged:
        inside = _inside(arr, lo, hi, lo_open, hi_open)
        if not np.all(inside):
            raise ValueError(_outside(name, arr, int(np.argmin(np.ravel(inside))), lo, hi, lo_open, hi_open, hint))
    return arr


def _not_finite(name, arr, i, hint):
    return f"{name} must be finite, got {show(arr.flat[i])} at index {i}{_text(hint)}"


def _outside(name, arr, i, lo, hi, lo_open, hi_open, hint):
    return (f"{name}={show(arr.flat[i])} (index {i}) is outside the valid range "
            f"{interval(lo, hi, lo_open, hi_open)}{_text(hint)}")


def complex_array(value, name) -> np.ndarray:
    """A complex array whose every element is finite and of magnitude at most :data:`FLOAT_LIMIT`."""
    arr = np.asarray(value) if not isinstance(value, (str, bytes)) and value is not None else np.asarray(object())
    if arr.dtype.kind not in "iufc":
        raise ValueError(f"{name}={show(value)} must be a complex number or an array of them")
    arr = arr.astype(complex)
    if not np.all(np.isfinite(arr)) or (arr.size and np.max(np.abs(arr)) > FLOAT_LIMIT):
        raise ValueError(f"{name}={show(value)} must be finite, of magnitude at most {FLOAT_LIMIT:g}")
    return arr


def choice(value, name, options):
    """The option that ``value`` equals (one of ``options``, of its type: ``np.str_("cq")`` is
    ``"cq"``), else a ValueError listing them; an array, a list or any other value that is not
    one option is refused, never compared element by element."""
    for option in options:
        if isinstance(value, type(option)) and value == option:
            return option
    raise ValueError(f"{name}={show(value)} is not valid: choose one of {', '.join(map(repr, options))}")


def flag(value, name) -> bool:
    """``value`` as a bool if it is True or False (a NumPy bool too), else a ValueError: a
    number, a string or an array is not taken for its truth value."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise ValueError(f"{name}={show(value)} must be True or False")


def broadcast(**arrays):
    """The arrays given by name, broadcast to one shape, or a ValueError naming both shapes."""
    try:
        return np.broadcast_arrays(*(np.asarray(v) for v in arrays.values()))
    except ValueError:
        shapes = " and ".join(f"{k} (shape {np.shape(v)})" for k, v in arrays.items())
        raise ValueError(f"{shapes} do not broadcast to one shape: give arrays of one length, "
                         f"or single values") from None


def instance(value, name, cls, label=None, *, none=False):
    """``value`` if it is an instance of ``cls`` (or None with ``none=True``), else a ValueError
    naming the parameter, the type expected (``label``, default the class name) and the type given."""
    if (none and value is None) or isinstance(value, cls):
        return value
    label = label or f"a {cls.__name__}"
    raise ValueError(f"{name} must be {label}{' or None' if none else ''}, got {type(value).__name__}")


def text(value, name, *, none=True):
    """A string (or None with ``none=True``)."""
    if (none and value is None) or isinstance(value, str):
        return value
    raise ValueError(f"{name}={show(value)} must be a string{' or None' if none else ''}")


def function(value, name):
    """A callable."""
    if callable(value):
        return value
    raise ValueError(f"{name}={show(value)} must be a function")


def limit(estimate, maximum, what, keyword, unit=""):
    """Refuse a computation whose size ``estimate`` exceeds ``maximum``.

    The message gives both numbers and the keyword argument that raises the limit.
    """
    if estimate > maximum:
        def fmt(x):
            if unit == "B":
                return f"{x / 2**30:.3g} GiB"
            return f"{x:.3g}{unit}"
        raise ValueError(f"{what} needs {fmt(estimate)}, above the limit of {fmt(maximum)}; "
                         f"pass {keyword}= a larger value if you mean it")
    return estimate
