r"""Symbolic checks with sympy: the nondimensionalisation (Eqs. (9)–(11)) and the
Galerkin projection (Eqs. (17)–(22)), independent of the closed forms in
:mod:`fracpipe.galerkin`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp
from sympy.simplify.fu import TR8

__all__ = ["galerkin_coefficients", "NondimTerm", "nondimensional_check", "Resonance", "PRIMARY",
           "SUPERHARMONIC", "SUBHARMONIC", "MMSResult", "multiple_scales", "AuditRow", "audit"]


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
    from .. import checks
    n_modes = checks.integer(n_modes, "n_modes", 1, 8)
    xi = sp.symbols("xi", real=True)
    beta, gamma, u, eps, chi, eta, xi0 = sp.symbols("beta gamma u epsilon chi eta xi0", positive=True)
    N = n_modes
    phi = [sp.sqrt(2) * sp.sin((m + 1) * sp.pi * xi) for m in range(N)]
    psi = sp.symbols(f"psi1:{N + 1}")

    def integral(expr):
        # products of sines and cosines written as sums first (TR8): sympy then integrates
        # term by term, 2.5-3x faster than on the products, and to the same expressions
        # (identical coefficients for N = 1 … 5, compared with the integrals of the products)
        return sp.integrate(sp.expand(TR8(sp.expand(expr))), (xi, 0, 1))

    def proj(expr, j):
        return integral(expr * phi[j])

    lam = sum(p * f for p, f in zip(psi, phi))
    stretch = sp.expand(sum(psi[m] * psi[k] * integral(sp.diff(phi[m], xi) * sp.diff(phi[k], xi))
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
    beta = M / (M + m)
    scalings = {  # time scale t_s, velocity u, force F-bar
        "paper": (L * sp.sqrt(m / T), U * sp.sqrt(M / (T * L)), F * m * L / (M * beta * T)),
        "corrected": (L * sp.sqrt(M / T), U * sp.sqrt(M / T), beta * F / T),
    }
    if time_scale not in scalings:
        raise ValueError(f"time_scale={time_scale!r} is not valid: choose 'paper' or 'corrected'")
    ts, u, Fbar = scalings[time_scale]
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


# ====================================================================== multiple scales
@dataclass(frozen=True)
class Resonance:
    """A resonance condition p Ω = q ω_n + εσ of the order-ε⁰ frequencies.

    Attributes
    ----------
    p, q : int
        Primary 1:1 (p = q = 1), superharmonic 3Ω ≈ ω (p = 3, q = 1), subharmonic
        Ω ≈ 3ω (p = 1, q = 3); other p:q are admitted.
    hard : bool
        Hard excitation: the force is O(1) and enters the order-ε⁰ solution as
        Λ(e^{iΩT0} + c.c.) (Eqs. (49)–(52)); soft: the force is O(ε) (Eq. (14)).
    name : str
    """

    p: int
    q: int
    hard: bool
    name: str = ""

    def __post_init__(self):
        from .. import checks
        checks.integer(self.p, "p", 1, 9)
        checks.integer(self.q, "q", 1, 9)
        checks.flag(self.hard, "hard")


def _from_table(name):
    from ..resonances import RESONANCES
    r = RESONANCES[name]
    return Resonance(r.p, r.q, r.hard, r.name)


PRIMARY = _from_table("primary")
SUPERHARMONIC = _from_table("superharmonic")
SUBHARMONIC = _from_table("subharmonic")


@dataclass(frozen=True)
class MMSResult:
    """First-order multiple-scales result for one mode (sympy expressions).

    Attributes
    ----------
    resonance : fracpipe.mms.symbolic.Resonance
    modulation : sympy.Expr
        The complex modulation equation solved for A'(T1) (Eqs. (36), (55), (60)),
        in the symbols ``A``, ``Ab`` (its conjugate) and ``Z = exp(iσT1/p)``.
    nu, l : int
        γ = lσT1/p − νθ is the autonomous phase (γ = σT1 − θ for the primary and
        superharmonic, σT1 − 3θ for the subharmonic).
    slow_flow : tuple of sympy.Expr
        (a', γ') of the autonomous polar slow flow.
    steady : sympy.Expr
        The steady-state equation with γ eliminated, written as :math:`|P|^2 - |c|^2 = 0`
        (Eqs. (46), (57), (62) in derived form).
    jacobian : sympy.Matrix
        ∂(a', γ')/∂(a, γ).
    symbols : dict
        The sympy symbols, by name.
    """

    resonance: Resonance
    modulation: sp.Expr
    nu: int
    l: int
    slow_flow: tuple
    steady: sp.Expr
    jacobian: sp.Matrix
    symbols: dict

    def lambdify(self, expr=None, args=("a", "sigma", "omega", "c2", "c3", "alpha", "f", "Lambda")):
        """``sympy.lambdify`` of ``expr`` (default: the steady equation) in the named symbols."""
        expr = self.steady if expr is None else expr
        syms = [self.symbols[n] for n in args if n in self.symbols]
        return sp.lambdify(syms, expr, "numpy")


def _tidy(expr):
    """Cheap, deterministic normal form: expand powers and products, put over a common denominator.

    ``sympy.simplify`` is avoided on purpose: its cost depends on sympy's cache
    and can explode (trigsimp), whereas this form is enough to decide equality
    of the polynomial-in-trig expressions met here.
    """
    e = sp.expand(expr, power_exp=True, power_base=True)
    e = e.replace(lambda x: x.is_Pow and isinstance(x.base, sp.sin) and x.exp.is_Integer and x.exp >= 2,
                  lambda x: sp.sin(x.base.args[0]) ** (x.exp % 2) * (1 - sp.cos(x.base.args[0]) ** 2) ** (x.exp // 2))
    return sp.cancel(sp.expand(e))


def _frac_power(lam_sign, freq, alpha):
    """(i λ)^α for λ = ±freq > 0: freq^α e^{±iαπ/2} (Eq. (29) and its conjugate)."""
    return freq**alpha * sp.exp(lam_sign * sp.I * sp.pi * alpha / 2)


def multiple_scales(resonance: Resonance, n_modes: int = 1, mode: int = 1) -> MMSResult:
    r"""First-order multiple scales of mode ``mode`` of the N-mode Galerkin ODEs.

    The mode-n equation, with symbolic coefficients and the paper's ordering,

    .. math:: \ddot\psi_n + \omega^2\psi_n + \varepsilon\Big[\psi_n\sum_m K_{nm}\psi_m^2
              + c_3 D^\alpha\psi_n + \sum_m G_{nm}\dot\psi_m\Big] = \varepsilon^{s} f\cos\Omega\tau

    (s = 1 soft, s = 0 hard; K_nn = c_2), is expanded with T0 = τ, T1 = ετ
    (Eqs. (24)–(27)) and :math:`D^\alpha = D_0^\alpha + \varepsilon\alpha D_0^{\alpha-1}D_1`
    (Eq. (28), whose D1 part multiplies an O(ε) coefficient and drops at this
    order); :math:`D_0^\alpha e^{i\lambda T_0} = (i\lambda)^\alpha e^{i\lambda T_0}` (Eq. (29)).
    The other modes are at rest except for their own hard-excitation terms
    Λ_m(e^{iΩT0} + c.c.), which enter through K_nm (and G_nm, which is never
    secular at the secondary resonances).  Terms E^k G^l (E = e^{iωT0},
    G = e^{iΩT0}) are secular when k + l q/p = 1.

    Returns
    -------
    MMSResult
    """
    from .. import checks
    checks.instance(resonance, "resonance", Resonance, "a fracpipe.mms.symbolic.Resonance")
    n_modes = checks.integer(n_modes, "n_modes", 1, 4)
    mode = checks.integer(mode, "mode", 1, n_modes)
    p, q = resonance.p, resonance.q
    omega, sigma, alpha = sp.symbols("omega sigma alpha", positive=True)
    c2, c3 = sp.symbols("c2 c3", positive=True)
    f = sp.symbols("f", real=True)
    a = sp.symbols("a", positive=True)
    gam = sp.symbols("gamma", real=True)
    da, dgam = sp.symbols("da dgamma", real=True)
    A, Ab, dA, Z, E, G = sp.symbols("A Ab dA Z E G")
    others = [m for m in range(1, n_modes + 1) if m != mode]
    Lam = sp.symbols("Lambda", real=True)
    K = {m: sp.symbols(f"K{mode}{m}", positive=True) for m in others}
    Lm = {m: sp.symbols(f"Lambda{m}", real=True) for m in others}
    Om = sp.Rational(q, p) * omega  # Ω at order ε⁰

    psi_n = A * E + Ab / E
    if resonance.hard:
        psi_n += Lam * (G + 1 / G)
    psi_m = {m: (Lm[m] * (G + 1 / G) if resonance.hard else sp.Integer(0)) for m in others}
    # order-ε right-hand side: -2 D0 D1 psi0 - cubic - c3 D0^alpha psi0 (+ soft force)
    rhs = -2 * (sp.I * omega * dA * E - sp.I * omega * sp.conjugate(dA) / E)
    cubic = c2 * psi_n**3 + sum(K[m] * psi_n * psi_m[m] ** 2 for m in others)
    rhs -= sp.expand(cubic)
    frac = A * _frac_power(1, omega, alpha) * E + Ab * _frac_power(-1, omega, alpha) / E
    if resonance.hard:
        frac += Lam * (_frac_power(1, Om, alpha) * G + _frac_power(-1, Om, alpha) / G)
    rhs -= c3 * frac
    rhs = rhs.subs(sp.conjugate(dA), sp.Symbol("dAb"))
    if not resonance.hard:
        rhs += f / 2 * (G + 1 / G)
    rhs = sp.expand(rhs)

    # collect secular terms E^k G^l with k + l q/p = 1
    secular = sp.Integer(0)
    for term in sp.Add.make_args(rhs):
        powE = term.as_powers_dict().get(E, 0)
        powG = term.as_powers_dict().get(G, 0)
        k, l = int(powE), int(powG)
        if sp.Rational(k) + sp.Rational(l * q, p) == 1:
            coeff = term / (E**k * G**l)
            secular += coeff * Z**l  # G^l E^k = E e^{i l σ T1 / p}
    secular = sp.expand(secular)
    dA_sol = sp.solve(sp.Eq(secular, 0), dA)[0]  # the modulation equation A' = ...

    # polar form: A = a/2 e^{iθ}; multiply the secular condition by e^{-iθ}
    theta, dtheta = sp.symbols("theta dtheta", real=True)
    poly = sp.Poly(secular, A, Ab, dA, Z)
    phases = set()
    pieces = []
    for (m1, m2, d, l), coeff in poly.terms():
        n_theta = m1 - m2 + d - 1
        amp = (a / 2) ** (m1 + m2) * ((da + sp.I * a * dtheta) / 2) ** d
        pieces.append((n_theta, l, coeff * amp))
        if (n_theta, l) != (0, 0):
            phases.add((n_theta, l))
    if len(phases) > 1:
        raise NotImplementedError(f"resonance {resonance} gives phase combinations {phases}: not a single gamma")
    plain = sum(c for nt, l, c in pieces if (nt, l) == (0, 0))
    excit = sum(c for nt, l, c in pieces if (nt, l) != (0, 0))
    if not phases:
        # no excitation term is secular: only the free modulation (decay and frequency shift);
        # the slow flow is returned as (a', theta') and the only steady state is a = 0
        nu, l0 = 0, 0
        full = sp.expand(plain)
        sol = sp.solve([sp.re(full), sp.im(full)], [da, dtheta], dict=True)[0]
        a_dot, g_dot = _tidy(sol[da]), _tidy(sol[dtheta])
        steady = a_dot
    else:
        (n_th, l0), = phases
        nu = -n_th  # gamma = l0 sigma T1 / p - nu theta
        # theta' = (l0 sigma / p - gamma') / nu
        th_dot = (sp.Rational(l0, p) * sigma - dgam) / nu
        full = sp.expand((plain + excit * sp.exp(sp.I * gam)).subs(dtheta, th_dot))
        re_part = _tidy(sp.re(full))
        im_part = _tidy(sp.im(full))
        sol = sp.solve([re_part, im_part], [da, dgam], dict=True)[0]
        a_dot = _tidy(sol[da])
        g_dot = _tidy(sol[dgam])
        P = sp.expand(plain.subs({da: 0, dtheta: sp.Rational(l0, p) * sigma / nu}))
        c_ex = sp.expand(excit.subs({da: 0, dtheta: 0}))
        steady = _tidy(sp.expand_complex(P * sp.conjugate(P)) - sp.expand_complex(c_ex * sp.conjugate(c_ex)))
    J = sp.Matrix([[sp.diff(a_dot, a), sp.diff(a_dot, gam)], [sp.diff(g_dot, a), sp.diff(g_dot, gam)]])
    syms = dict(omega=omega, sigma=sigma, alpha=alpha, c2=c2, c3=c3, f=f, a=a, gamma=gam, Lambda=Lam,
                A=A, Ab=Ab, Z=Z)
    syms.update({f"K{mode}{m}": K[m] for m in others})
    syms.update({f"Lambda{m}": Lm[m] for m in others})
    return MMSResult(resonance=resonance, modulation=dA_sol, nu=nu, l=l0, slow_flow=(a_dot, g_dot),
                     steady=steady, jacobian=J, symbols=syms)


# ====================================================================== audit of printed equations
@dataclass(frozen=True)
class AuditRow:
    """One printed equation compared with the machine derivation.

    Attributes
    ----------
    eq : str
        Equation number(s) in the paper.
    what : str
    printed, derived : sympy.Expr
        The printed form (transcribed) and the derived one, in the same symbols.
    difference : sympy.Expr
        ``printed − k·derived`` simplified (k a constant normalisation, see ``factor``);
        zero when the derivation confirms the printed equation.
    factor : sympy.Expr
        The normalisation k (e.g. 1/ω² for Eq. (57), which is divided by ω²).
    """

    eq: str
    what: str
    printed: sp.Expr
    derived: sp.Expr
    difference: sp.Expr
    factor: sp.Expr

    @property
    def confirmed(self) -> bool:
        return self.difference == 0


def _compare(eq, what, printed, derived, norm_var=None):
    printed = _tidy(printed)
    derived = _tidy(derived)
    k = sp.Integer(1)
    if norm_var is not None:
        (n_p, d_p), (n_d, d_d) = sp.fraction(printed), sp.fraction(derived)
        cp = sp.expand(n_p).coeff(norm_var, 2) / d_p
        cd = sp.expand(n_d).coeff(norm_var, 2) / d_d
        if cd != 0:
            k = sp.cancel(cp / cd)
    diff = sp.factor(_tidy(printed - k * derived))
    return AuditRow(eq=eq, what=what, printed=printed, derived=derived, difference=diff, factor=k)


def audit() -> list:
    """Compare the paper's printed equations of §2 with the machine derivation.

    Covered: Eq. (28) (the expansion of the fractional operator), Eq. (36) (primary
    modulation), Eq. (46) (primary steady state), Eq. (53) (the hard-excitation
    amplitude), Eq. (55) (superharmonic modulation), Eq. (57) (superharmonic steady
    state), Eq. (60) (subharmonic modulation), Eq. (62) (subharmonic steady state).
    Eqs. (37), (47), (56), (58), (61), (63) are the same expressions for mode 2 and
    share each verdict (up to the index slips listed in the book).

    Returns
    -------
    list of AuditRow
    """
    rows = []
    # Eq. (28): (D0 + eps D1)^alpha to first order
    x, y, eps, al = sp.symbols("D0 D1 epsilon alpha", positive=True)
    series = sp.series((x + eps * y) ** al, eps, 0, 2).removeO()
    rows.append(_compare("28", "first-order expansion of (D0 + εD1)^α",
                         x**al + eps * x ** (al - 1) * y, series))
    pr = multiple_scales(PRIMARY)
    s = pr.symbols
    w, sig, c2, c3, f, a, A, Ab, Z, Lam = (s[k] for k in ("omega", "sigma", "c2", "c3", "f", "a", "A", "Ab", "Z", "Lambda"))
    alpha = s["alpha"]
    ia = sp.exp(sp.I * sp.pi * alpha / 2)
    Re, Im = sp.cos(sp.pi * alpha / 2), sp.sin(sp.pi * alpha / 2)
    # Eq. (36) with a2 = 0: 2 i w A' + 3 c2 A^2 Ab + c3 (i w)^a A + f/2 e^{i sigma T1} = 0
    dA36 = -(3 * c2 * A**2 * Ab + c3 * w**alpha * ia * A + f / 2 * Z) / (2 * sp.I * w)
    rows.append(_compare("36", "primary modulation equation (mode 1, a2 = 0)", dA36, pr.modulation))
    p46 = (sig * w * a - c2 * 3 * a**3 / 8 - c3 * a * w**alpha / 2 * Re) ** 2 + (c3 * a * w**alpha / 2 * Im) ** 2 - f**2
    rows.append(_compare("46", "primary steady state", p46, pr.steady, norm_var=sig))
    # Eq. (53): Lambda from D0^2 psi + w^2 psi = f/2 e^{i Om T0}
    Om = sp.symbols("Omega", positive=True)
    lam_sym = sp.symbols("Lambda_n")
    lam_derived = sp.solve(sp.Eq(-Om**2 * lam_sym + w**2 * lam_sym, f / 2), lam_sym)[0]
    rows.append(_compare("53", "hard-excitation amplitude Λ_n", f / (2 * (Om**2 - w**2)), lam_derived))
    sup = multiple_scales(SUPERHARMONIC)
    dA55 = -(c2 * (3 * A**2 * Ab + Lam**3 + 6 * A * Lam**2) + c3 * w**alpha * ia * A) / (2 * sp.I * w)
    rows.append(_compare("55", "superharmonic modulation equation", dA55, sup.modulation))
    p57 = ((3 * Lam**2 * c2 / w - sig) * a + 3 * c2 * a**3 / (8 * w) + c3 * a * w ** (alpha - 1) / 2 * Re) ** 2 \
        + (c3 * a * w ** (alpha - 1) / 2 * Im) ** 2 - (c2 * Lam**3 / w) ** 2
    rows.append(_compare("57", "superharmonic steady state", p57, sup.steady, norm_var=sig))
    sub = multiple_scales(SUBHARMONIC)
    dA60 = -(c2 * (3 * A**2 * Ab + 3 * Ab**2 * Lam * Z + 6 * A * Lam**2) + c3 * w**alpha * ia * A) / (2 * sp.I * w)
    rows.append(_compare("60", "subharmonic modulation equation", dA60, sub.modulation))
    p62 = (sig - c2 * 9 * Lam**2 / w - c2 * 9 * a**2 / (8 * w) - 3 * c3 * w ** (alpha - 1) / 2 * Re) ** 2 \
        + (3 * c3 * w ** (alpha - 1) / 2 * Im) ** 2 - (9 * Lam * a / (4 * w)) ** 2
    rows.append(_compare("62", "subharmonic steady state (nontrivial)", p62, sp.cancel(sub.steady / a**2), norm_var=sig))
    return rows
