r"""Symbolic checks with sympy: the nondimensionalisation (Eqs. (9)–(11)) and the
Galerkin projection (Eqs. (17)–(22)), independent of the closed forms in
:mod:`fracpipe.galerkin`.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

__all__ = ["galerkin_coefficients", "NondimTerm", "nondimensional_check"]


def galerkin_coefficients(n_modes: int = 2) -> dict:
    r"""Project Eq. (11) on φ_j = √2 sin(jπξ) with sympy integration.

    The stretching term :math:`-\tfrac12\varepsilon\chi\beta\,\lambda''\int_0^1\lambda'^2d\xi`
    is expanded with symbolic ψ_m and the coefficient of ψ_j ψ_m² read off, so
    the cross terms (Eq. (20)) come out of the algebra, not of a formula.

    Returns
    -------
    dict
        ``c1``, ``c3``, ``f`` (Matrix N×1), ``K``, ``G`` (Matrix N×N), and the
        symbols used (``symbols``).
    """
    if n_modes < 1:
        raise ValueError(f"n_modes={n_modes} is outside the valid range: an integer >= 1")
    xi = sp.symbols("xi", real=True)
    beta, gamma, u, eps, chi, eta, xi0 = sp.symbols("beta gamma u epsilon chi eta xi0", positive=True)
    N = n_modes
    phi = [sp.sqrt(2) * sp.sin((m + 1) * sp.pi * xi) for m in range(N)]
    psi = sp.symbols(f"psi1:{N + 1}")

    def proj(expr, j):
        return sp.integrate(sp.expand(expr * phi[j]), (xi, 0, 1))

    lam = sum(p * f for p, f in zip(psi, phi))
    stretch = sp.expand(sum(psi[m] * psi[k] * sp.integrate(sp.diff(phi[m], xi) * sp.diff(phi[k], xi), (xi, 0, 1))
                            for m in range(N) for k in range(N)))
    c1 = sp.zeros(N, 1)
    c3 = sp.zeros(N, 1)
    f = sp.zeros(N, 1)
    K = sp.zeros(N, N)
    G = sp.zeros(N, N)
    for j in range(N):
        lin = beta * (gamma * sp.diff(phi[j], xi, 4) + (u**2 - 1) * sp.diff(phi[j], xi, 2))
        c1[j] = sp.simplify(proj(lin, j))
        c3[j] = sp.simplify(proj(beta * eta * sp.diff(phi[j], xi, 4), j))
        f[j] = eps * phi[j].subs(xi, xi0)
        for k in range(N):
            G[j, k] = sp.simplify(proj(2 * beta * u * sp.diff(phi[k], xi), j))
        # cubic: project -1/2 eps chi beta lambda'' * stretch on phi_j
        lam2_j = proj(sp.diff(lam, xi, 2), j)  # linear in psi
        cubic_j = sp.expand(-sp.Rational(1, 2) * eps * chi * beta * lam2_j * stretch)
        poly = sp.Poly(cubic_j, *psi)
        for m in range(N):
            mon = [0] * N
            if m == j:
                mon[j] = 3
            else:
                mon[j], mon[m] = 1, 2
            K[j, m] = sp.simplify(poly.coeff_monomial(tuple(mon)))
    return dict(c1=c1, c3=c3, f=f, K=K, G=G,
                symbols=dict(beta=beta, gamma=gamma, u=u, eps=eps, chi=chi, eta=eta, xi0=xi0))


@dataclass(frozen=True)
class NondimTerm:
    """One term of Eq. (9) after substitution, compared with Eq. (11).

    Attributes
    ----------
    name : str
    obtained : sympy.Expr
        Coefficient of the term after dividing by the coefficient of λ_ττ.
    printed : sympy.Expr
        Coefficient Eq. (11) gives it, with the groups of Eq. (10).
    ratio : sympy.Expr
        ``obtained / printed`` simplified: 1 where Eq. (11) follows.
    """

    name: str
    obtained: sp.Expr
    printed: sp.Expr
    ratio: sp.Expr

    @property
    def agrees(self) -> bool:
        return sp.simplify(self.ratio - 1) == 0


def nondimensional_check(time_scale: str = "paper") -> list:
    r"""Substitute the scalings of Eq. (10) into Eq. (9) and compare with Eq. (11).

    Each term :math:`c\,\partial_x^p\partial_t^q w` of Eq. (9) becomes
    :math:`c\,L^{1-p}t_s^{-q}\partial_\xi^p\partial_\tau^q\lambda` under
    w = Lλ, x = Lξ, t = t_sτ (and :math:`t_s^{-\alpha}` for the fractional
    derivative, which Eq. (1) puts where Eq. (9) prints E*∂/∂t); the
    stretching integral becomes :math:`\tfrac{EA}{2L}\lambda''\int_0^1\lambda'^2d\xi`,
    and a point force F δ(x − x0) becomes (F/L) δ(ξ − ξ0).

    Parameters
    ----------
    time_scale : {"paper", "corrected"}
        ``"paper"``: τ = (t/L)(T/m)^{1/2} and u = U (M/(TL))^{1/2}, F̄ = F mL/(MβT)
        as printed in Eq. (10); ``"corrected"``: τ = (t/L)(T/M)^{1/2},
        u = U (M/T)^{1/2} and F̄ = βF/T, with which Eq. (11) follows exactly.

    Returns
    -------
    list of NondimTerm
    """
    E, I, Es, M, m, U, T, A, L, F, alpha = sp.symbols("E I E^* M m U T A L F alpha", positive=True)
    if time_scale == "paper":
        ts = L * sp.sqrt(m / T)
        u = U * sp.sqrt(M / (T * L))
        beta = M / (M + m)
        Fbar = F * m * L / (M * beta * T)
    elif time_scale == "corrected":
        ts = L * sp.sqrt(M / T)
        u = U * sp.sqrt(M / T)
        beta = M / (M + m)
        Fbar = beta * F / T
    else:
        raise ValueError(f"time_scale={time_scale!r} is not valid: choose 'paper' or 'corrected'")
    gamma = E * I / (T * L**2)
    eta = Es * I / (T * L**2) * (T / (M * L**2)) ** (alpha / 2)
    epschi = E * A / T

    def scale(p, q):
        return L ** (1 - p) * ts ** (-q)

    lead = (M + m) * scale(0, 2)
    # (name, coefficient in Eq. (9), x-order, t-order, Eq. (11) coefficient)
    terms = [
        ("EI w_xxxx", E * I * scale(4, 0), beta * gamma),
        ("E* I D^alpha w_xxxx", Es * I * L ** (-3) * ts ** (-alpha), beta * eta),
        ("2 M U w_xt", 2 * M * U * scale(1, 1), 2 * beta * u),
        ("(M U^2 - T) w_xx", (M * U**2 - T) * scale(2, 0), beta * (u**2 - 1)),
        ("-(EA/2L) w_xx int w_x^2", -E * A / (2 * L), -beta * epschi / 2),
        ("point force F delta(x - x0)", F / L, Fbar),
    ]
    out = []
    for name, coeff, printed in terms:
        obtained = sp.simplify(coeff / lead)
        out.append(NondimTerm(name, obtained, sp.simplify(printed), sp.simplify(obtained / printed)))
    return out
