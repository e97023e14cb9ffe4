"""The symbolic multiple-scales engine against Nayfeh & Mook, limits, the numeric code, and the paper."""
import numpy as np
import pytest
import sympy as sp

from fracpipe import Model, Params, primary, subharmonic, superharmonic
from fracpipe.mms.symbolic import PRIMARY, SUBHARMONIC, SUPERHARMONIC, Resonance, _tidy, audit, multiple_scales


def _z(expr):
    return _tidy(expr)


@pytest.fixture(scope="module")
def derived():
    return {r.name: multiple_scales(r) for r in (PRIMARY, SUPERHARMONIC, SUBHARMONIC)}


def test_alpha_one_is_nayfeh_mook_duffing(derived):
    # Nayfeh & Mook: u'' + w^2 u + 2 eps mu u' + eps a3 u^3 = eps k cos(Omega t):
    # a' = -mu a + k/(2w) sin g,  a g' = sigma a - 3 a3 a^3/(8 w) + k/(2w) cos g
    r = derived["primary"]
    s = r.symbols
    a, g, w, sig, c2, c3, f = (s[k] for k in ("a", "gamma", "omega", "sigma", "c2", "c3", "f"))
    mu = c3 / 2
    a_dot, g_dot = (e.subs(s["alpha"], 1) for e in r.slow_flow)
    assert _z(a_dot - (-mu * a + f / (2 * w) * sp.sin(g))) == 0
    assert _z(a * g_dot - (sig * a - 3 * c2 * a**3 / (8 * w) + f / (2 * w) * sp.cos(g))) == 0


def test_alpha_zero_is_a_pure_stiffness_shift(derived):
    r = derived["primary"]
    s = r.symbols
    a_dot, g_dot = (e.subs(s["alpha"], 0) for e in r.slow_flow)
    # no damping left; the linear frequency shift is c3/(2w), the first-order term of sqrt(w^2 + c3) - w
    assert _z(a_dot.subs(s["f"], 0)) == 0
    shift = -g_dot.subs({s["f"]: 0, s["c2"]: 0, s["sigma"]: 0})
    eps = sp.symbols("eps", positive=True)
    exact = sp.series(sp.sqrt(s["omega"] ** 2 + eps * s["c3"]) - s["omega"], eps, 0, 2).removeO().subs(eps, 1)
    assert _z(shift - exact) == 0


def _rel(expr_val, scale):
    return abs(expr_val) / scale


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_numeric_primary_equals_symbolic(derived, seed):
    rng = np.random.default_rng(seed)
    p = Params(alpha=float(rng.uniform(0.1, 1.0)), u=float(rng.uniform(0, 3)), beta=float(rng.uniform(0.1, 0.9)),
               eta_bar=float(rng.uniform(0.3, 2)), xi0=float(rng.uniform(0.1, 0.9)))
    m = Model(p)
    pr = primary(m, 1, convention="derived")
    r = derived["primary"]
    G = r.lambdify(args=("a", "sigma", "omega", "c2", "c3", "alpha", "f"))
    sigma = float(rng.uniform(-0.2, 0.3))
    F = float(rng.uniform(5, 80))
    f = m.force_shape[0] * F
    for a in pr.amplitudes(sigma, F):
        val = G(a, sigma, pr.omega, m.c2[0], m.c3[0], p.alpha, f)
        assert _rel(val, (f / 2) ** 2) < 1e-12
    # and the Jacobians agree at a steady state
    s = r.symbols
    a = pr.amplitudes(sigma, F)[0]
    x = a * a
    P = pr.omega * sigma - pr.kappa - pr.k * x
    gam = np.arctan2(pr.mu * a / (abs(f) / 2), -a * P / (abs(f) / 2))
    Jf = sp.lambdify([s["a"], s["gamma"], s["sigma"], s["omega"], s["c2"], s["c3"], s["alpha"], s["f"]], r.jacobian)
    Js = np.array(Jf(a, gam, sigma, pr.omega, m.c2[0], m.c3[0], p.alpha, abs(f)), dtype=float)
    Jn = pr.jacobian(a, sigma)
    # same trace and determinant (the two use gamma with opposite sign conventions for the force phase)
    assert np.trace(Js) == pytest.approx(np.trace(Jn), rel=1e-12)
    assert np.linalg.det(Js) == pytest.approx(np.linalg.det(Jn), rel=1e-10)


@pytest.mark.parametrize("seed", [3, 4])
def test_numeric_secondary_equals_symbolic(derived, seed):
    rng = np.random.default_rng(seed)
    p = Params(alpha=float(rng.uniform(0.1, 1.0)), u=float(rng.uniform(0, 3)), eta_bar=float(rng.uniform(0.3, 2)))
    m = Model(p, n_modes=1)
    L = float(rng.uniform(0.3, 1.5))
    sh = superharmonic(m, 1, Lambda=L, convention="derived")
    G = derived["superharmonic"].lambdify(args=("a", "sigma", "omega", "c2", "c3", "alpha", "Lambda"))
    sigma = sh.peak()[0] + float(rng.uniform(-0.1, 0.1))
    for a in sh.amplitudes(sigma):
        assert _rel(G(a, sigma, sh.omega, m.c2[0], m.c3[0], p.alpha, L), (m.c2[0] * L**3) ** 2) < 1e-12
    sb = subharmonic(m, 1, Lambda=L, convention="derived")
    Gs = derived["subharmonic"].lambdify(args=("a", "sigma", "omega", "c2", "c3", "alpha", "Lambda"))
    sigma = sb.existence_sigma()[0] + float(rng.uniform(0.1, 2.0))
    amps = sb.amplitudes(sigma)
    assert len(amps) == 3
    for a in amps:
        scale = (0.75 * m.c2[0] * L * max(a, 1e-3) ** 2) ** 2 * max(a, 1e-3) ** 2
        assert _rel(Gs(a, sigma, sb.omega, m.c2[0], m.c3[0], p.alpha, L), scale) < 1e-12


def test_audit_states_which_printed_equations_differ():
    rows = {r.eq: r for r in audit()}
    assert rows["57"].confirmed and rows["60"].confirmed
    differs = sorted(k for k, r in rows.items() if not r.confirmed)
    assert differs == ["28", "36", "46", "53", "55", "62"]
    s = multiple_scales(PRIMARY).symbols
    # Eq. (46): the right-hand side is f^2 where the derivation gives (f/2)^2
    assert _z(rows["46"].difference + sp.Rational(3, 4) * s["f"] ** 2) == 0
    # Eq. (62): the factor c2 is missing on the right-hand side
    d62 = rows["62"].difference
    assert _z(d62.subs(s["c2"], 1)) == 0 and _z(d62.subs(s["c2"], 2)) != 0


def test_other_resonances_are_admitted():
    # 2 Omega ~ omega: a cubic has no secular excitation term, only the free modulation (nu = 0)
    r = multiple_scales(Resonance(2, 1, True, "2:1"))
    assert r.nu == 0 and not r.slow_flow[0].has(r.symbols["gamma"])
    # 5 Omega ~ 3 omega is no resonance of a cubic either; 1:1 soft is the primary
    assert multiple_scales(Resonance(5, 3, True)).nu == 0
    assert multiple_scales(Resonance(1, 1, False)).nu == 1


def test_cross_mode_hard_excitation_terms():
    r = multiple_scales(SUPERHARMONIC, n_modes=2, mode=1)
    s = r.symbols
    assert r.modulation.has(s["K12"]) and r.modulation.has(s["Lambda2"])
    # setting the other mode's Lambda to zero recovers the single-mode result
    single = multiple_scales(SUPERHARMONIC)
    assert _z(r.modulation.subs(s["Lambda2"], 0) - single.modulation) == 0
