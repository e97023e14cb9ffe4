r"""Where the first-order multiple-scales ordering holds, and a warning where it is strained.

The expansion treats the damping, the stiffness shift of the fractional term (and, in the
secondary resonances, of the hard excitation) and the nonlinear frequency shift as small
against ω_n².  The analyses check, at the points they return:

* the linear terms, ζ = μ/ω_n² (damping) and δ = |κ|/ω_n² (stiffness shift): a
  :class:`ValidityWarning` above :data:`LIMIT`; ζ ≥ 1 (an overdamped mode, e.g. near the
  divergence velocity where ω_n → 0) is refused with ``ValueError``;
* the nonlinear frequency shift 3c_n2a²/(8ω_n²) (k a²/ω_e² in general) at every returned
  amplitude: a :class:`ValidityWarning` above :data:`LIMIT`;
* in the secondary resonances, how far the cubic term moves the hard response from the linear
  response to the same force, ‖P − P_lin‖/‖P‖ (3c_n2Λ²/|ω_n² − Ω²| on one mode): the order-ε⁰
  Ω-response must be weakly nonlinear; a :class:`ValidityWarning` above :data:`LIMIT`;
* Ω ≤ 0 (a detuning below −ω_n in the primary resonance) is refused by the analyses.

Where these numbers reach a few tenths, the first-order amplitudes are off by a similar
fraction (the verification chapter measures it).
"""
from __future__ import annotations

import contextlib
import os
import sys
import warnings

import numpy as np

__all__ = ["ValidityWarning", "Where", "LIMIT", "nonlinear_shift", "warn", "check_linear", "check_hard",
           "check_amplitudes", "collected", "strength"]

#: Above this fraction of ω_n² a first-order term is no longer small.
LIMIT = 0.2


class ValidityWarning(UserWarning):
    """The first-order multiple-scales ordering is strained where this result was computed.

    Attributes
    ----------
    quantity : str
        What is not small: ``"damping"``, ``"stiffness shift"``, ``"hard nonlinearity"`` or
        ``"nonlinear frequency shift"``.
    value, limit : float
        Its value (a fraction of ω_n²) and :data:`LIMIT`.
    where : str
        The analysis (resonance, mode and convention, or the sweep).
    convention : str or None
        The convention of the analysis.
    """

    def __init__(self, message, *, quantity=None, value=float("nan"), limit=LIMIT, where="", convention=None):
        super().__init__(message)
        self.quantity, self.value, self.limit = quantity, float(value), float(limit)
        self.where, self.convention = str(where), convention


class Where(str):
    """The name of an analysis for messages, with its convention attached (not parsed from text)."""

    def __new__(cls, text, convention=None):
        obj = super().__new__(cls, text)
        obj.convention = convention
        return obj


_PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _user_level():
    """The stacklevel of the first frame outside fracpipe, so a warning points at the caller's line."""
    level, f = 1, sys._getframe(1)
    while f is not None and (os.path.abspath(f.f_code.co_filename).startswith(_PACKAGE + os.sep)
                             or f.f_code.co_filename == contextlib.__file__):
        f = f.f_back
        level += 1
    return level


def warn(message, *, quantity=None, value=float("nan"), where=""):
    """Issue a :class:`ValidityWarning` attributed to the user's code, with its fields."""
    w = ValidityWarning(message, quantity=quantity, value=value, where=where,
                        convention=getattr(where, "convention", None))
    warnings.warn(w, stacklevel=_user_level())


def check_linear(omega_e, kappa, mu, where: str):
    """Warn when μ/ω² or |κ|/ω² exceeds :data:`LIMIT`; refuse an overdamped mode (μ/ω² ≥ 1)."""
    zeta = float(np.max(np.abs(mu))) / omega_e**2
    delta = float(np.max(np.abs(kappa))) / omega_e**2
    if zeta >= 1.0:
        raise ValueError(f"{where}: the mode is overdamped (damping mu/omega^2 = {zeta:.3g} >= 1, omega = "
                         f"{omega_e:.4g}); the multiple-scales analysis of an oscillating mode does not apply "
                         f"(lower eta_bar or move u away from the divergence velocity)")
    worst = max(zeta, delta)
    if worst > LIMIT:
        which = "damping mu/omega^2" if zeta >= delta else "stiffness shift |kappa|/omega^2"
        warn(f"{where}: the {which} is {worst:.3g} (above {LIMIT:g}); the first-order expansion "
             f"assumes it small, so expect errors of that order",
             quantity="damping" if zeta >= delta else "stiffness shift", value=worst, where=where)


def check_hard(ratio, where: str):
    """Warn when the cubic term moves the hard response by more than :data:`LIMIT` of its size."""
    r = float(np.max(ratio))
    if r > LIMIT:
        warn(f"{where}: the cubic term changes the hard response at Omega by {r:.3g} of its size (above "
             f"{LIMIT:g}); the first-order expansion assumes that response weakly nonlinear",
             quantity="hard nonlinearity", value=r, where=where)


def nonlinear_shift(k, omega_e, a):
    """The relative nonlinear frequency shift k a²/ω_e² (3c_n2a²/(8ω_n²) on one mode)."""
    return k * np.asarray(a, float) ** 2 / omega_e**2


def check_amplitudes(k, omega_e, a, where: str):
    """Warn when the nonlinear frequency shift k a²/ω² at a returned amplitude exceeds :data:`LIMIT`."""
    a = np.asarray(a, float)
    if not np.any(np.isfinite(a)):
        return
    a_max = float(np.nanmax(a))
    shift = float(nonlinear_shift(k, omega_e, a_max))
    if shift > LIMIT:
        warn(f"{where}: the nonlinear frequency shift 3c_n2 a^2/(8 omega_n^2) reaches {shift:.3g} at "
             f"a = {a_max:.4g} (above {LIMIT:g}); the first-order expansion assumes it small, so "
             f"expect errors of that order", quantity="nonlinear frequency shift", value=shift, where=where)


@contextlib.contextmanager
def collected(where: str):
    """Gather the :class:`ValidityWarning` s raised inside and re-emit at most one, the strongest.

    Sweeps that rebuild an analysis many times (``response_vs``) use it, so a user sees one
    warning per sweep instead of one per point.
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ValidityWarning)
        yield
    rest = [w for w in caught if not issubclass(w.category, ValidityWarning)]
    for w in rest:
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    ours = [w for w in caught if issubclass(w.category, ValidityWarning)]
    if ours:
        worst = max(ours, key=lambda w: strength(w.message))
        text = str(worst.message).split(": ", 1)[-1]
        count = f" (the strongest of {len(ours)} warnings)" if len(ours) > 1 else ""
        conv = getattr(worst.message, "convention", None)
        warn(f"{where}{count}: {text}", quantity=getattr(worst.message, "quantity", None),
             value=strength(worst.message), where=Where(where, getattr(where, "convention", conv)))


def strength(w) -> float:
    """The value of a :class:`ValidityWarning` (for picking the strongest; NaN counts as 0)."""
    v = getattr(w, "value", float("nan"))
    return 0.0 if not np.isfinite(v) else float(v)
