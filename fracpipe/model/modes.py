r"""Beam eigenfunctions for three supports, and the Galerkin integrals by quadrature.

The trial functions of the Galerkin reduction are the orthonormal eigenfunctions of the
Euler–Bernoulli beam :math:`\phi'''' = \lambda^4\phi` on ξ ∈ [0, 1] with the pipe's end
conditions:

=================== ======================================= ============================
supports            ends                                    frequency equation
=================== ======================================= ============================
``pinned-pinned``   φ = φ'' = 0 at ξ = 0 and ξ = 1           sin λ = 0 (λ_n = nπ)
``clamped-pinned``  φ = φ' = 0 at ξ = 0, φ = φ'' = 0 at 1    tan λ = tanh λ (λ_1 = 3.9266)
``clamped-clamped`` φ = φ' = 0 at ξ = 0 and ξ = 1            cos λ cosh λ = 1 (λ_1 = 4.7300)
=================== ======================================= ============================

The clamped modes are usually written :math:`\cosh\lambda\xi - \cos\lambda\xi -
s(\sinh\lambda\xi - \sin\lambda\xi)`, :math:`s = (\cosh\lambda - \cos\lambda)/(\sinh\lambda -
\sin\lambda)`; evaluated so, the difference of the two growing exponentials loses every digit
beyond about the sixth mode.  Here the same function is written

.. math:: \phi(\xi) = a\cos\lambda\xi + b\sin\lambda\xi + c\,e^{-\lambda\xi} + d\,e^{-\lambda(1-\xi)},

with :math:`a = -1`, :math:`b = s`, :math:`c = (1 + s)/2` and :math:`d = (1 - s)e^{\lambda}/2`,
each coefficient computed from decaying exponentials only, so every term is O(1) on [0, 1]
(:func:`coefficients`).  Its derivatives follow term by term.

Because the modes satisfy the end conditions of φ'''' = λ⁴φ, integration by parts gives
:math:`\int\phi_j''\phi_k'' = \lambda_k^4\delta_{jk}`: the bending stiffness (and the fractional
damping, which acts on the bending term) stays diagonal.  The tension, flow and stretching
terms need :math:`B_{jk} = \int\phi_j'\phi_k'`, which is a full matrix unless both ends are pinned, and the
gyroscopic term needs :math:`\int\phi_j\phi_k'`.  :func:`integrals` computes them by composite
Gauss–Legendre quadrature, accurate to rounding for every truncation the model accepts.
"""
from __future__ import annotations

import functools

import numpy as np

from .. import checks

__all__ = ["SUPPORTS", "BUCKLING", "eigenvalue", "coefficients", "shape", "integrals"]

#: The supports a model accepts (ξ = 0 first).
SUPPORTS = ("pinned-pinned", "clamped-pinned", "clamped-clamped")

#: The Euler buckling load factor P of each support: the first zero of the static stiffness,
#: P = (λL)² of the first buckling mode (π², 4.4934², 4π²).
BUCKLING = {"pinned-pinned": np.pi**2, "clamped-pinned": 4.493409457909064**2,
            "clamped-clamped": 4.0 * np.pi**2}


def check_supports(supports) -> str:
    """``supports`` if it is one of :data:`SUPPORTS` (a ValueError naming them otherwise)."""
    return checks.choice(supports, "supports", SUPPORTS)


def _frequency_equation(supports):
    if supports == "clamped-pinned":       # tan λ = tanh λ, divided by cosh λ
        return (lambda x: np.sin(x) - np.cos(x) * np.tanh(x)), (lambda n: (n * np.pi, n * np.pi + 0.5 * np.pi))
    return (lambda x: np.cos(x) - 1.0 / np.cosh(x)), (lambda n: (n * np.pi, (n + 1) * np.pi))


def eigenvalue(n, supports="pinned-pinned") -> float:
    """λ_n, the n-th root of the frequency equation of ``supports`` (module table), n ≥ 1."""
    supports = check_supports(supports)
    n = checks.integer(n, "n", 1, 10_000)
    if supports == "pinned-pinned":
        return n * np.pi
    from scipy.optimize import brentq       # here: the pinned pipe and the command line need no SciPy
    f, bracket = _frequency_equation(supports)
    return float(brentq(f, *bracket(n), xtol=1e-15, rtol=1e-15, maxiter=200))


def coefficients(lam, supports):
    """(a, b, c, d) of the clamped mode of eigenvalue ``lam`` (module text), unnormalised.

    Pinned-pinned gives (0, √2, 0, 0).
    """
    if supports == "pinned-pinned":
        return 0.0, np.sqrt(2.0), 0.0, 0.0
    e1, e2 = np.exp(-lam), np.exp(-2.0 * lam)
    den = 0.5 * (1.0 - e2) - np.sin(lam) * e1                  # (sinh λ − sin λ) e^{−λ}
    s = (0.5 * (1.0 + e2) - np.cos(lam) * e1) / den            # (cosh λ − cos λ)/(sinh λ − sin λ)
    d = 0.5 * (np.cos(lam) - np.sin(lam) - e1) / den           # (1 − s) e^{λ}/2
    return -1.0, s, 0.5 * (1.0 + s), d


def _terms(lam, coef, xi, derivative):
    """Σ of the four terms of the k-th derivative (k = ``derivative``) at ξ."""
    a, b, c, d = coef
    k = derivative
    ph = k * np.pi / 2
    lx = lam * xi
    return lam**k * (a * np.cos(lx + ph) + b * np.sin(lx + ph) + c * (-1.0) ** k * np.exp(-lx)
                     + d * np.exp(-lam * (1.0 - xi)))


def _gauss(n_modes):
    """Composite Gauss–Legendre nodes and weights on [0, 1], enough for modes 1 … n_modes."""
    panels = max(16, 2 * n_modes)
    x, w = np.polynomial.legendre.leggauss(20)
    edges = np.linspace(0.0, 1.0, panels + 1)
    mid, half = 0.5 * (edges[1:] + edges[:-1]), 0.5 * np.diff(edges)
    return (mid[:, None] + half[:, None] * x).ravel(), (half[:, None] * w).ravel()


@functools.lru_cache(maxsize=1024)
def _mode(n, supports):
    """(λ_n, its coefficients normalised to ∫φ² = 1), the same whatever the truncation."""
    lam = eigenvalue(n, supports)
    coef = np.array(coefficients(lam, supports), dtype=float)
    if supports != "pinned-pinned":
        x, w = _gauss(n)
        coef = coef / np.sqrt(np.sum(w * _terms(lam, tuple(coef), x, 0) ** 2))
    return lam, tuple(coef)


def _modes(n_modes, supports):
    """(λ_n, coefficients (N, 4)) for n = 1 … n_modes."""
    pairs = [_mode(n, supports) for n in range(1, n_modes + 1)]
    return np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])


def shape(n, xi, derivative=0, supports="pinned-pinned"):
    r"""The orthonormal mode φ_n(ξ) of ``supports``, or its ``derivative``-th ξ-derivative (0 … 4).

    ``n`` and ``xi`` broadcast; pinned-pinned is :math:`\sqrt2\sin(n\pi\xi)`.
    """
    supports = check_supports(supports)
    n = checks.real_array(n, "n", 1.0, 10_000.0)
    if np.any(n != np.round(n)):
        raise ValueError(f"n={checks.show(n)} must be whole mode numbers >= 1")
    xi = checks.real_array(xi, "xi", 0.0, 1.0)
    derivative = checks.integer(derivative, "derivative", 0, 4)
    n, xi = np.broadcast_arrays(n.astype(int), xi)
    top = int(n.max()) if n.size else 1
    lam, coefs = _modes(top, supports)
    idx = n - 1
    out = _terms(lam[idx], tuple(coefs[idx, i] for i in range(4)), xi, derivative)
    return out if np.ndim(out) else float(out)


def integrals(n_modes, supports, xi0):
    """The Galerkin integrals of modes 1 … ``n_modes`` of ``supports``.

    Returns
    -------
    lam : ndarray, shape (N,)
        λ_n; the bending integral is ∫φ_j''φ_k'' = λ_k⁴ δ_jk.
    B : ndarray, shape (N, N)
        ∫φ_j'φ_k' (tension, flow and stretching), symmetric.
    D : ndarray, shape (N, N)
        ∫φ_j φ_k' (gyroscopic), skew.
    at_xi0 : ndarray, shape (N,)
        φ_j(ξ0) (the point force).
    """
    lam, coefs = _modes(n_modes, supports)
    x, w = _gauss(n_modes)
    c = tuple(coefs[:, i, None] for i in range(4))
    phi = _terms(lam[:, None], c, x[None], 0)
    dphi = _terms(lam[:, None], c, x[None], 1)
    B = (dphi * w) @ dphi.T
    D = (phi * w) @ dphi.T
    B = 0.5 * (B + B.T)
    D = 0.5 * (D - D.T)
    at_xi0 = _terms(lam, tuple(ci[:, 0] for ci in c), np.float64(xi0), 0)
    return lam, B, D, at_xi0
