r"""The Caputo derivative, Eq. (2), and its action on harmonics, Eq. (29).

Eq. (29), :math:`D^\alpha e^{i\omega\tau}=(i\omega)^\alpha e^{i\omega\tau}`, is exact for
the derivative with lower terminal −∞ (the steady-state derivative).  The
Caputo derivative with lower terminal 0, which is what a system started at
τ = 0 sees, differs from it by a tail that decays algebraically.  Integrating
by parts, for f = cos ωτ the tail is :math:`-f(0)\,\tau^{-\alpha}/\Gamma(1-\alpha)
+ O(\tau^{-\alpha-1})` (see :func:`tail_leading`); for f = sin ωτ (f(0) = 0) it
is :math:`O(\tau^{-\alpha-1})`.  See the chapter "Governing equation".

Note that Eq. (2) as printed, with the d/dt outside the integral, is the
Riemann–Liouville form; the Caputo form puts the derivative inside.  They differ
by :math:`f(0)\,t^{-\alpha}/\Gamma(1-\alpha)`.
"""
from __future__ import annotations

import warnings

import numpy as np
from scipy import integrate, special

from .. import checks

__all__ = ["harmonic_factor", "caputo_cos", "steady_cos", "tail_leading"]


def harmonic_factor(omega, alpha):
    r"""Return :math:`(i\omega)^\alpha = \omega^\alpha e^{i\alpha\pi/2}`, Eq. (29) (ω ≥ 0, 0 < α ≤ 1)."""
    omega = checks.real_array(omega, "omega", 0.0)
    alpha = checks.real(alpha, "alpha", 0.0, 1.0, lo_open=True)
    return omega**alpha * np.exp(0.5j * np.pi * alpha)


def steady_cos(t, omega, alpha):
    r"""Steady-state (lower terminal −∞) derivative of cos(ωt): Re[(iω)^α e^{iωt}]."""
    t = checks.real_array(t, "t")
    omega = checks.real_array(omega, "omega", 0.0)
    t, omega = checks.broadcast(t=t, omega=omega)
    return np.real(harmonic_factor(omega, alpha) * np.exp(1j * omega * t))


def caputo_cos(t, omega, alpha):
    r"""Caputo derivative from 0 of cos(ωt), by adaptive quadrature.

    .. math:: {}^C_0D^\alpha_t\cos\omega t = \frac{1}{\Gamma(1-\alpha)}
              \int_0^t (t-s)^{-\alpha}\,(-\omega\sin\omega s)\,ds ,

    using QUADPACK's algebraic-weight rule for the end-point singularity.

    Parameters
    ----------
    t : array_like
        Times t > 0.
    omega : float
        Angular frequency.
    alpha : float
        Order, 0 < α < 1.
    """
    alpha = checks.real(alpha, "alpha", 0.0, 1.0, lo_open=True, hi_open=True,
                        hint=" (the Caputo integral of order 1 is the plain derivative)")
    omega = checks.real(omega, "omega", 0.0)
    t = np.atleast_1d(checks.real_array(t, "t", 0.0, lo_open=True))
    checks.limit(t.size, 100_000, f"{t.size} adaptive quadratures", "(fewer times t; the limit)")
    out = np.empty_like(t)
    for i, ti in enumerate(t):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", integrate.IntegrationWarning)
            val, _ = integrate.quad(lambda s: -omega * np.sin(omega * s), 0.0, ti,
                                    weight="alg", wvar=(0.0, -alpha), limit=2000,
                                    epsabs=1e-13, epsrel=1e-12)
        out[i] = val / special.gamma(1.0 - alpha)
    return out


def tail_leading(t, alpha, f0=1.0):
    r"""Leading memory tail :math:`-f(0)\,t^{-\alpha}/\Gamma(1-\alpha)` of the Caputo
    derivative from 0 relative to the steady-state derivative (integration by parts)."""
    t = checks.real_array(t, "t", 0.0, lo_open=True)
    alpha = checks.real(alpha, "alpha", 0.0, 1.0, lo_open=True, hi_open=True)
    f0 = checks.real(f0, "f0")
    return -f0 * t ** (-alpha) / special.gamma(1.0 - alpha)
