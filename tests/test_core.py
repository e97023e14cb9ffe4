"""Foundation: Params validation, Galerkin coefficients, linear analysis, free decay."""
import math

import numpy as np
import pytest
import sympy as sp
from scipy import integrate

from fracpipe import Model, Params, critical_velocity, mode_shape
from fracpipe import fractional, linear
from fracpipe import free_decay
from fracpipe.mms.symbolic import galerkin_coefficients, nondimensional_check


# ---------------------------------------------------------------- Params
def test_defaults_are_the_papers():
    p = Params()
    assert (p.eps, p.gamma, p.chi, p.eta_bar, p.beta, p.u, p.alpha, p.xi0) == (0.005, 1, 1, 1, 0.7, 2, 0.5, 0.5)
    assert p.eta == pytest.approx(0.005)


@pytest.mark.parametrize("field, value, fragment", [
    ("alpha", 0.0, "alpha=0.0 is outside the valid range (0, 1]"),
    ("alpha", 1.2, "alpha=1.2 is outside the valid range (0, 1]"),
    ("beta", 1.0, "beta=1.0 is outside the valid range (0, 1)"),
    ("beta", 0.0, "beta=0.0 is outside"),
    ("gamma", 0.0, "gamma=0.0 is outside the valid range (0, 1e+100]"),
    ("eps", -1e-3, "eps=-0.001 is outside"),
    ("xi0", 1.0, "xi0=1.0 is outside the valid range (0, 1)"),
    ("chi", -1.0, "chi=-1.0 is outside the valid range [0, 1e+100]"),
    ("eta_bar", -0.5, "eta_bar=-0.5 is outside"),
    ("u", -1.0, "u=-1.0 is outside the valid range [0, 1e+100]"),
    ("u", float("nan"), "u=nan must be a finite number"),
    ("alpha", float("inf"), "alpha=inf must be a finite number"),
    ("beta", "abc", "beta='abc' must be a real number"),
])
def test_invalid_params_raise_clear_errors(field, value, fragment):
    with pytest.raises(ValueError) as e:
        Params(**{field: value})
    assert fragment in str(e.value)


def test_supercritical_u_allowed_in_params_but_refused_by_nonlinear_analysis():
    m = Model(Params(u=4.0))
    assert m.c1[0] < 0  # mode 1 has diverged
    with pytest.raises(ValueError, match=r"u_cr1 = 3\.2969"):
        m.require_subcritical()
    with pytest.raises(ValueError, match="u_cr1"):
        free_decay(m)


# ---------------------------------------------------------------- Galerkin
def test_critical_velocities_exact():
    uc = Model(Params()).critical_velocities[:2]
    assert uc[0] == pytest.approx(math.sqrt(1 + math.pi**2), rel=1e-15)
    assert uc[1] == pytest.approx(math.sqrt(1 + 4 * math.pi**2), rel=1e-15)
    # c_n1 vanishes exactly at u_cr,n
    for n in (1, 2, 3):
        m = Model(Params(u=float(critical_velocity(n))), n_modes=3)
        assert abs(m.c1[n - 1]) < 1e-9 * abs(m.c1).max()


def test_two_mode_closed_forms():
    p = Params(beta=0.3, u=1.5, gamma=2.0, chi=1.7, eta_bar=0.8, xi0=0.3)
    c = Model(p).coefficients()
    pi = math.pi
    assert c["c11"] == pytest.approx(p.beta * pi**2 * (p.gamma * pi**2 + 1 - p.u**2))
    assert c["c21"] == pytest.approx(4 * p.beta * pi**2 * (4 * p.gamma * pi**2 + 1 - p.u**2))
    assert c["c12"] == pytest.approx(0.5 * p.eps * p.chi * p.beta * pi**4)
    assert c["c22"] == pytest.approx(8 * p.eps * p.chi * p.beta * pi**4)
    assert c["c14"] == pytest.approx(2 * p.eps * p.chi * p.beta * pi**4)
    assert c["c24"] == pytest.approx(c["c14"])
    assert c["c13"] == pytest.approx(p.beta * p.eta * pi**4)
    assert c["c23"] == pytest.approx(16 * p.beta * p.eta * pi**4)
    assert c["c15"] == pytest.approx(-16 * p.beta * p.u / 3)
    assert c["c25"] == pytest.approx(16 * p.beta * p.u / 3)
    assert c["f1"] == pytest.approx(p.eps * math.sqrt(2) * math.sin(pi * p.xi0))
    assert c["f2"] == pytest.approx(p.eps * math.sqrt(2) * math.sin(2 * pi * p.xi0))


@pytest.mark.parametrize("n_modes", [1, 2, 3, 4])
def test_coefficients_match_sympy_projection(n_modes):
    sym = galerkin_coefficients(n_modes)
    s = sym["symbols"]
    p = Params(beta=0.45, u=1.3, gamma=1.4, chi=0.9, eta_bar=1.7, xi0=0.37, eps=0.01)
    subs = {s["beta"]: p.beta, s["u"]: p.u, s["gamma"]: p.gamma, s["chi"]: p.chi,
            s["eta"]: p.eta, s["xi0"]: p.xi0, s["eps"]: p.eps}
    m = Model(p, n_modes=n_modes)

    def num(M):
        return np.array(sp.N(M.subs(subs)), dtype=float)

    np.testing.assert_allclose(num(sym["c1"]).ravel(), m.c1, rtol=1e-12)
    np.testing.assert_allclose(num(sym["c3"]).ravel(), m.c3, rtol=1e-12)
    np.testing.assert_allclose(num(sym["f"]).ravel(), m.force_shape, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(num(sym["K"]), m.cubic, rtol=1e-12)
    np.testing.assert_allclose(num(sym["G"]), m.gyro, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("n_modes", [1, 2, 5, 8])
def test_coefficients_match_numerical_quadrature(n_modes):
    p = Params(u=2.5, beta=0.6)
    m = Model(p, n_modes=n_modes)
    for j in range(1, n_modes + 1):
        for k in range(1, n_modes + 1):
            g = integrate.quad(lambda x: mode_shape(k, x, 1) * mode_shape(j, x), 0, 1, limit=200)[0]
            assert m.gyro[j - 1, k - 1] == pytest.approx(2 * p.beta * p.u * g, abs=1e-9)
            d2 = integrate.quad(lambda x: mode_shape(k, x, 2) * mode_shape(j, x), 0, 1, limit=200)[0]
            s = integrate.quad(lambda x: mode_shape(k, x, 1) ** 2, 0, 1, limit=200)[0]
            if j == k:  # K_jm = -1/2 eps chi beta * int(phi_j'' phi_j) * int(phi_m'^2)
                for mm in range(1, n_modes + 1):
                    sm = integrate.quad(lambda x: mode_shape(mm, x, 1) ** 2, 0, 1, limit=200)[0]
                    assert m.cubic[j - 1, mm - 1] == pytest.approx(-0.5 * p.eps * p.chi * p.beta * d2 * sm, rel=1e-9)
            assert s == pytest.approx((k * np.pi) ** 2, rel=1e-10)
    assert np.allclose(m.gyro, -m.gyro.T)


def test_n_modes_validation():
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ValueError, match="n_modes"):
            Model(Params(), n_modes=bad)
    assert Model(Params(), n_modes=1).gyro.shape == (1, 1)
    assert Model(Params(), n_modes=1).gyro[0, 0] == 0.0


def test_nondimensionalisation_symbolic():
    paper = nondimensional_check("paper")
    corrected = nondimensional_check("corrected")
    assert all(t.agrees for t in corrected)
    assert not any(t.agrees for t in paper)  # every term differs with the printed tau


# ---------------------------------------------------------------- linear analysis
def test_single_mode_viscous_eigenvalues_closed_form():
    p = Params(alpha=1.0, beta=0.2, eta_bar=1.0, u=1.0)
    m = Model(p, n_modes=1)
    s = linear.eigenvalues(m)
    c1, c3 = m.c1[0], m.c3[0]
    exact = (-c3 + np.sqrt(complex(c3**2 - 4 * c1))) / 2
    assert s[-1] == pytest.approx(exact, rel=1e-12)


def test_fractional_eigenvalue_satisfies_characteristic_equation():
    m = Model(Params(alpha=0.4), n_modes=2)
    for s in linear.eigenvalues(m):
        Q = s * s * np.eye(2) + s * m.gyro + s**0.4 * np.diag(m.c3) + np.diag(m.c1)
        assert abs(np.linalg.det(Q)) < 1e-8 * abs(np.linalg.det(np.diag(m.c1)))


def test_newton_landing_exactly_on_a_root_returns_it():
    # at this u (α = 0.3, beyond the second divergence) Newton's method from the viscous
    # estimate lands on a real root to the last bit, where Q(s) is exactly singular: numpy's
    # LinAlgError escaped before 2026-12-21, from eigenvalues and every velocity sweep through it
    m = Model(Params(alpha=0.3, u=6.37109375), n_modes=2)
    s = linear.eigenvalues(m)
    assert np.all(np.isfinite(s))
    for root in s:                                  # each a root of det Q: Q(s) numerically singular
        sv = np.linalg.svd(m.dynamic_stiffness(root), compute_uv=False)
        assert sv[-1] <= 1e-9 * sv[0]
    thr = linear.instability_thresholds(m, 7.0, n_grid=3)         # the grid of 3 bisects through it
    assert len(thr) == 2


def test_thresholds_stop_at_the_float_spacing():
    # a tol below the spacing of floats near u: the bisection stops at two adjacent floats
    # (it looped for ever before 2026-12-21) and finds the thresholds of the default tol
    m = Model(Params(alpha=1.0, beta=0.2, eta_bar=1.0), n_modes=2)
    fine = linear.instability_thresholds(m, 8.0, n_grid=40, tol=1e-300)
    ref = linear.instability_thresholds(m, 8.0, n_grid=40)
    assert [t.kind for t in fine] == [t.kind for t in ref] == ["divergence", "divergence"]
    assert [t.u for t in fine] == pytest.approx([t.u for t in ref], abs=1e-9)
    assert [t.u for t in fine] == pytest.approx(m.critical_velocities, abs=1e-9)


@pytest.mark.parametrize("supports", ["pinned-pinned", "clamped-clamped"])
def test_fractional_divergence_is_found_at_the_critical_velocities(supports):
    # with α < 1 the real root that divergence brings out of s = 0 grows like |det C1|^(1/α):
    # Newton's method from the viscous estimates missed it, and the count changed late, as a
    # "flutter" (u = 3.2985 against u_cr1 = 3.2969 at α = 0.3).  The parity of the positive real
    # roots (det C1 < 0) counts it; the reference is K(u) singular (critical_velocities)
    m = Model(Params(alpha=0.3), n_modes=2, supports=supports)
    thr = linear.instability_thresholds(m, 1.25 * m.critical_velocities[1], n_grid=60)
    assert [t.kind for t in thr] == ["divergence", "divergence"] and [t.n_unstable for t in thr] == [1, 2]
    assert [t.u for t in thr] == pytest.approx(m.critical_velocities, abs=1e-9)


@pytest.mark.parametrize("supports, n_modes, beta, eps, gamma", [
    ("clamped-pinned", 2, 0.43192536929819614, 0.005, 0.5),
    ("clamped-clamped", 3, 0.129305263954262, 0.002, 1.0)])
def test_divergences_are_found_where_newton_stalls_or_a_change_follows_close(supports, n_modes, beta, eps, gamma):
    # two models of a random audit (alpha = 0.5, eta_bar = 0.2).  Clamped-pinned: just below
    # u_cr1 Newton's method stalls near the branch point s = 0 and left 0.0377 ± 1e-4 i, not a
    # root (Q(s) singular only to 8e-5), counted as a "flutter" at 3.335091; clamped-clamped:
    # the second divergence and a restabilisation 0.0037 after it fell in one grid cell, and
    # only the restabilisation was reported.  Every divergence is at a critical velocity
    m = Model(Params(alpha=0.5, eta_bar=0.2, beta=beta, eps=eps, gamma=gamma), n_modes=n_modes, supports=supports)
    cv = m.critical_velocities
    thr = linear.instability_thresholds(m, 1.15 * cv[1], n_grid=80)
    div = [t.u for t in thr if t.kind == "divergence"]
    assert div == pytest.approx(list(cv[:2]), abs=1e-8)
    assert thr[0].kind == "divergence" and thr[0].n_unstable == 1


def test_a_velocity_sweep_finds_the_fractional_divergence_at_its_grid_point():
    # the same class as the thresholds: LinearSweep.first_instability read the eigenvalues, which
    # miss the real root near s = 0 with alpha < 1 (3.299 on this grid before 2026-12-21)
    m = Model(Params(alpha=0.3), n_modes=2)
    u = np.linspace(3.28, 3.31, 31)
    sweep = linear.sweep_velocity(m, u)
    assert sweep.first_instability() == u[np.argmax(u > m.critical_velocities[0])]
    uc1, uc2 = m.critical_velocities
    assert [linear.unstable_count(m.replace(u=v)) for v in (0.5 * uc1, 0.5 * (uc1 + uc2), 1.02 * uc2)] == [0, 1, 2]


def test_divergence_at_u_cr1():
    base = Model(Params(alpha=1.0, beta=0.2, eta_bar=1.0))
    uc = base.u_cr1
    below = linear.eigenvalues(base.replace(u=uc - 1e-3))
    above = linear.eigenvalues(base.replace(u=uc + 1e-3))
    assert np.all(below.real < 0)
    assert np.any((above.real > 0) & (np.abs(above.imag) < 1e-9))


# ---------------------------------------------------------------- free vibration, Eq. (29)
def test_free_decay_rate_viscous_limit():
    m = Model(Params(alpha=1.0, u=1.6), n_modes=1)
    fd = free_decay(m, a0=1.0)
    assert fd.nu == pytest.approx(m.c3[0] / 2)  # viscous: a = a0 exp(-c13 tau / 2)


def test_free_decay_against_gl_time_integration():
    from fracpipe import integrate
    m = Model(Params(alpha=0.5, u=1.6), n_modes=1)
    fd = free_decay(m, a0=1.0)
    sol = integrate(m, 40.0, 0.004, method="gl", y0=[1.0])
    y = sol.y[:, 0, 0]
    # envelope from local maxima in the last part vs the MMS amplitude there
    i = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])) + 1
    i = i[sol.t[i] > 20]
    np.testing.assert_allclose(y[i], fd.amplitude(sol.t[i]), rtol=0.02)


def test_eq29_tail():
    t = np.array([20.0, 80.0])
    diff = fractional.caputo_cos(t, 3.0, 0.5) - fractional.steady_cos(t, 3.0, 0.5)
    np.testing.assert_allclose(diff, fractional.tail_leading(t, 0.5), rtol=2e-3)
