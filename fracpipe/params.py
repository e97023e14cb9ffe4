"""Dimensionless parameters of the pipe, Eq. (10) of the paper.

The paper's dimensionless groups are

* ``eps``     -- the bookkeeping parameter ε (it also scales the stretching stiffness, εχ = EA/T);
* ``gamma``   -- flexural rigidity γ = EI/(T L²);
* ``chi``     -- stretching stiffness χ (εχ = EA/T);
* ``eta_bar`` -- scaled retardation time η̄ = η/ε;
* ``beta``    -- mass ratio β = M/(M + m);
* ``u``       -- flow velocity;
* ``alpha``   -- order of the Caputo derivative, 0 < α ≤ 1;
* ``xi0``     -- position of the concentrated force, 0 < ξ0 < 1.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

__all__ = ["Params", "critical_velocity"]


def critical_velocity(n, gamma=1.0):
    """Divergence velocity of mode ``n`` of the straight simply supported pipe.

    The linear stiffness of Eq. (17), c_n1 = β (nπ)² [γ (nπ)² + 1 − u²], vanishes at

    .. math:: u_{cr,n} = \\sqrt{1 + γ (nπ)^2}.

    Parameters
    ----------
    n : int or array_like
        Mode number(s), n ≥ 1.
    gamma : float
        Dimensionless flexural rigidity γ.
    """
    import numpy as np

    n = np.asarray(n, dtype=float)
    return np.sqrt(1.0 + gamma * (n * np.pi) ** 2)


@dataclass(frozen=True)
class Params:
    """Dimensionless parameters of Eq. (10), with the paper's default case.

    Every field is validated on construction; an invalid value raises
    :class:`ValueError` naming the parameter, its value and the valid range.
    The flow velocity may exceed the divergence velocity (the linear analysis
    sweeps past it); the nonlinear analyses refuse ``u >= u_cr1`` themselves.

    Examples
    --------
    >>> p = Params(alpha=0.3)
    >>> p.eta
    0.005
    >>> p.replace(u=1.0).u
    1.0
    """

    eps: float = 0.005
    gamma: float = 1.0
    chi: float = 1.0
    eta_bar: float = 1.0
    beta: float = 0.7
    u: float = 2.0
    alpha: float = 0.5
    xi0: float = 0.5

    def __post_init__(self):
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                try:
                    v = float(v)
                except (TypeError, ValueError):
                    raise ValueError(f"{f.name}={v!r} must be a real number") from None
            v = float(v)
            if not math.isfinite(v):
                raise ValueError(f"{f.name}={v} must be a finite number")
            object.__setattr__(self, f.name, v)
        _check(self.alpha, "alpha", lo=0.0, hi=1.0, lo_open=True, hi_open=False)
        _check(self.beta, "beta", lo=0.0, hi=1.0, lo_open=True, hi_open=True)
        _check(self.gamma, "gamma", lo=0.0, lo_open=True)
        _check(self.eps, "eps", lo=0.0, lo_open=True)
        _check(self.xi0, "xi0", lo=0.0, hi=1.0, lo_open=True, hi_open=True)
        _check(self.chi, "chi", lo=0.0)
        _check(self.eta_bar, "eta_bar", lo=0.0)
        _check(self.u, "u", lo=0.0)

    @property
    def eta(self) -> float:
        """Retardation time η = ε η̄ (Eq. (10) with η̄ = η/ε, §3.1)."""
        return self.eps * self.eta_bar

    def replace(self, **changes) -> "Params":
        """Return a copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)


def _check(v, name, lo=None, hi=None, lo_open=False, hi_open=False):
    ok = True
    if lo is not None:
        ok &= v > lo if lo_open else v >= lo
    if hi is not None:
        ok &= v < hi if hi_open else v <= hi
    if not ok:
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        lo_s = "-inf" if lo is None else f"{lo:g}"
        hi_s = "inf" if hi is None else f"{hi:g}"
        if hi is None:
            right = ")"
        raise ValueError(f"{name}={v:g} is outside the valid range {left}{lo_s}, {hi_s}{right}")
