"""The numbers the chapters glue into their prose, rounded to the digits the regression compares.

A glued value is stored in the notebook with its full ``repr`` and nbval compares it as text.
A float of a long computation (a continuation, a time integration) carries rounding noise
in its last digits that differs between machines (another BLAS kernel, another CPU), so the
chapters glue every number through :func:`glue`, which keeps :data:`DIGITS` significant
digits: more than any chapter prints, and far above that noise (about 1e-10 relative).
"""
from __future__ import annotations

import numbers

import numpy as np

__all__ = ["DIGITS", "GLUE_PREFIX", "number", "glue"]

#: significant digits of a glued number
DIGITS = 6


def number(value, digits=DIGITS):
    """``value`` (a real number) rounded to ``digits`` significant digits, as a Python float.

    Raises
    ------
    ValueError
        ``value`` is not a real number, or ``digits`` is not an integer 1 … 17.
    """
    if isinstance(digits, bool) or not isinstance(digits, numbers.Integral) or not 1 <= digits <= 17:
        raise ValueError(f"digits must be an integer 1 … 17, got {digits!r}")
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError(f"value must be a real number, got {type(value).__name__}")
    return float(f"{float(value):.{int(digits)}g}")


#: the prefix of a glued value's MIME types when it is not displayed (``myst_nb.ext.glue.GLUE_PREFIX``)
GLUE_PREFIX = "application/papermill.record/"


def glue(name, value, display=False):
    """:func:`myst_nb.glue` with real numbers rounded by :func:`number` (figures, integers,
    booleans and text pass unchanged).

    The record is the one ``myst_nb.glue`` writes (its display data, the MIME types prefixed by
    :data:`GLUE_PREFIX` unless displayed, and ``metadata["scrapbook"]``: tested against it), made
    here with IPython alone: ``myst_nb.ext.glue`` imports nbformat, whose validator imports
    jsonschema's format checkers, and one of them (``rfc3987_syntax``) builds a grammar on import,
    2–3 s of every chapter's kernel.
    """
    need = "fracpipe.figures.prose.glue needs myst-nb and IPython: pip install 'fracpipe[notebook]'"
    try:
        import myst_nb  # noqa: F401  (the book's dependency, not the package's; reads the record)
    except ImportError as e:
        raise ImportError(need) from e
    try:
        import IPython.display  # noqa: F401  (writes the record)
    except ImportError as e:
        raise ImportError(need) from e
    from IPython.core.formatters import format_display_data
    from IPython.display import display as ipy_display
    if isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_, numbers.Integral)):
        value = number(value)
    bundle, metadata = format_display_data(value)
    prefix = "" if display else GLUE_PREFIX
    metadata["scrapbook"] = dict(name=name, mime_prefix=prefix)
    ipy_display({prefix + k: v for k, v in bundle.items()}, raw=True, metadata=metadata)
