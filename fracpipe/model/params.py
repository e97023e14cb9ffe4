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

:meth:`Params.from_physical` builds them from SI properties (see
:mod:`fracpipe.model.physical`, which also converts results back).
"""
from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numpy as np

from .. import checks

__all__ = ["Params", "critical_velocity", "RANGES"]

#: The largest stiffness-like parameter accepted (γ, χ, η̄, u): the coefficients of Eq. (17)–(21)
#: grow like (nπ)⁴ times them, and stay finite for every Galerkin truncation allowed (64 modes).
FLOAT_LIMIT = checks.FLOAT_LIMIT

#: Valid range of every field: (lo, hi, lo_open, hi_open).  ε is a bookkeeping small parameter
#: (at most 1); the upper ends of the others are where the float range ends (FLOAT_LIMIT).
RANGES = {
    "eps": (0.0, 1.0, True, False),
    "gamma": (0.0, FLOAT_LIMIT, True, False),
    "chi": (0.0, FLOAT_LIMIT, False, False),
    "eta_bar": (0.0, FLOAT_LIMIT, False, False),
    "beta": (0.0, 1.0, True, True),
    "u": (0.0, FLOAT_LIMIT, False, False),
    "alpha": (0.0, 1.0, True, False),
    "xi0": (0.0, 1.0, True, True),
}


def critical_velocity(n, gamma=1.0):
    """Divergence velocity of mode ``n`` of the straight simply supported pipe.

    The linear stiffness of Eq. (17), c_n1 = β (nπ)² [γ (nπ)² + 1 − u²], vanishes at

    .. math:: u_{cr,n} = \\sqrt{1 + γ (nπ)^2}.

    Parameters
    ----------
    n : int or array_like
        Mode number(s), n ≥ 1.
    gamma : float
        Dimensionless flexural rigidity γ > 0.
    """
    n = checks.real_array(n, "n", 1.0, 1e6, hint=" (mode numbers up to a million)")
    gamma = checks.real(gamma, "gamma", 0.0, FLOAT_LIMIT, lo_open=True)
    out = np.sqrt(1.0 + gamma * (n * np.pi) ** 2)
    return out if out.ndim else float(out)


@dataclass(frozen=True)
class Params:
    """Dimensionless parameters of Eq. (10), with the paper's default case.

    Every field is validated on construction; an invalid value raises
    :class:`ValueError` naming the parameter, its value and the valid range
    (:data:`RANGES`).  Booleans are refused.  The flow velocity may exceed the
    divergence velocity (the linear analysis sweeps past it); the nonlinear analyses
    refuse ``u >= u_cr1`` themselves.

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
            lo, hi, lo_open, hi_open = RANGES[f.name]
            v = checks.real(getattr(self, f.name), f.name, lo, hi, lo_open=lo_open, hi_open=hi_open)
            object.__setattr__(self, f.name, v)

    @property
    def eta(self) -> float:
        """Retardation time η = ε η̄ (Eq. (10) with η̄ = η/ε, §3.1)."""
        return self.eps * self.eta_bar

    def replace(self, **changes) -> "Params":
        """Return a copy with some fields changed (validated again).

        Raises
        ------
        ValueError
            For a name that is not a field of :class:`Params` (:func:`checked_init`).
        """
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        """The fields as a plain dict (``Params(**p.to_dict()) == p``)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_physical(cls, *, E, E_star, alpha, I, A, L, M, m, U, T, eps=0.005, xi0=0.5) -> "Params":
        """The dimensionless parameters of a pipe given in SI units (Eq. (10), corrected).

        Parameters
        ----------
        E : float
            Young's modulus [Pa].
        E_star : float
            Coefficient of the fractional Kelvin–Voigt law σ = E(ε + (E*/E) D^α ε) [Pa·s^α], ≥ 0.
        alpha : float
            Order of the Caputo derivative, 0 < α ≤ 1.
        I : float
            Second moment of area of the wall [m⁴].
        A : float
            Cross-sectional area of the wall [m²].
        L : float
            Span [m].
        M, m : float
            Fluid and pipe mass per unit length [kg/m], as in Eq. (9).
        U : float
            Flow speed [m/s], ≥ 0.
        T : float
            Axial tension [N], > 0 (the scaling divides by it).
        eps : float
            The bookkeeping ε of Eq. (10) (εχ = EA/T fixes χ).
        xi0 : float
            Position of the force, ξ0 = x0/L.

        Notes
        -----
        The scaling is the one under which Eq. (9) becomes Eq. (11) term by term,
        τ = (t/L)(T/M)^{1/2} and u = U(M/T)^{1/2}; the printed τ = (t/L)(T/m)^{1/2} and
        u = U(M/(TL))^{1/2} do not give Eq. (11) (chapter "Governing equation").  Use
        :class:`fracpipe.model.physical.PhysicalPipe` to convert results back to SI units.
        """
        from .physical import PhysicalPipe

        return PhysicalPipe(E=E, E_star=E_star, alpha=alpha, I=I, A=A, L=L, M=M, m=m, U=U, T=T,
                            eps=eps, xi0=xi0).params


def checked_init(cls, what):
    """Give the dataclass ``cls`` an ``__init__`` (and so a ``dataclasses.replace``) where an
    unknown keyword is a ValueError naming it and the fields (``what``: "is not a …"), and too
    many values one naming the fields, not the generated TypeError."""
    names = [f.name for f in dataclasses.fields(cls)]
    init = cls.__init__

    @functools.wraps(init)
    def __init__(self, *args, **kwargs):
        unknown = [k for k in kwargs if k not in names]
        if unknown:
            raise ValueError(f"{unknown[0]!r} is not a {what}: choose among {', '.join(names)}")
        if len(args) > len(names):
            raise ValueError(f"{cls.__name__} takes at most {len(names)} values ({', '.join(names)}), "
                             f"got {len(args)}")
        init(self, *args, **kwargs)
    cls.__init__ = __init__
    return cls


checked_init(Params, "parameter")
