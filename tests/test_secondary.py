"""Superharmonic and subharmonic resonances: limits, existence bounds, stability, time integration."""
import numpy as np
import pytest

from fracpipe import (Model, Params, Lambda_from_force, force_from_Lambda, primary, subharmonic,
                      superharmonic)
from fracpipe.simulate import steady_response

M3 = Model(Params(u=3.0, alpha=0.5))


# ---------------------------------------------------------------- superharmonic
def test_superharmonic_Lambda_to_zero():
    # a / Lambda^3 -> c2 / |omega sigma - kappa + i mu| (the linear response to c2 Lambda^3), error O(Lambda^2)
    pr = primary(M3, 1, convention="derived")  # same kappa, mu
    limit = M3.c2[0] / np.hypot(pr.omega * 0.1 - pr.kappa, pr.mu)
    errs = []
    for L in (1e-2, 1e-1):
        (a,) = superharmonic(M3, 1, Lambda=L, convention="derived").amplitudes(0.1)
        errs.append(abs(a / L**3 / limit - 1))
    assert errs[0] < 1e-3 and errs[1] > errs[0]
    assert errs[1] / errs[0] == pytest.approx(100, rel=0.05)  # quadratic in Lambda
    for conv in ("paper", "derived", "gyroscopic"):
        assert superharmonic(M3, 1, Lambda=0.0, convention=conv).amplitudes(0.1).tolist() == [0.0]


def test_superharmonic_matches_printed_eq57():
    sh = superharmonic(M3, 1, Lambda=1.0, convention="paper")
    w, c2, c3, al = sh.omega, M3.c2[0], M3.c3[0], 0.5
    for sigma in (0.0, 0.2, 0.35):
        for a in sh.amplitudes(sigma):
            lhs = ((3 * c2 / w - sigma) * a + 3 * c2 * a**3 / (8 * w)
                   + c3 * a * w ** (al - 1) / 2 * np.cos(al * np.pi / 2)) ** 2 \
                + (c3 * a * w ** (al - 1) / 2 * np.sin(al * np.pi / 2)) ** 2
            assert lhs == pytest.approx((c2 / w) ** 2, rel=1e-9)
    np.testing.assert_allclose(superharmonic(M3, 1, Lambda=1.0, convention="derived").amplitudes(0.2), sh.amplitudes(0.2))


def test_superharmonic_folds_and_stability():
    sh = superharmonic(Model(Params(u=3.0, alpha=0.3, eta_bar=0.3)), 1, Lambda=1.2, convention="paper")
    fs, fa = sh.frequency_folds()
    assert fs.size == 2
    s = np.linspace(fs[0] - 0.05, fs[1] + 0.05, 20001)
    b = sh.branches(s)
    edges = s[np.flatnonzero(np.diff(b.count) != 0)]
    np.testing.assert_allclose(edges, fs, atol=2 * (s[1] - s[0]))
    mid = 0.5 * (fs[0] + fs[1])
    a = sh.amplitudes(mid)
    st = [np.max(sh.eigenvalues(x, mid).real) < 0 for x in a]
    assert st == [True, False, True]


def test_Lambda_force_link_both_ways():
    m = Model(Params(u=2.0))
    W = 2.1
    for conv in ("paper", "derived"):
        F = force_from_Lambda(m, 0.8, W, 1, conv)
        assert abs(Lambda_from_force(m, F, W, 1, conv)) == pytest.approx(0.8, rel=1e-10)
    # printed Eq. (53) has the opposite sign of the undamped particular solution f/(2(w^2 - W^2))
    Fp = force_from_Lambda(m, 0.8, W, 1, "paper")
    Fd = force_from_Lambda(m, 0.8, W, 1, "derived")
    assert np.sign(Fp) == -np.sign(Fd)
    # derived reduces to |f| / (2 |w^2 - W^2|) without damping and cubic term
    m0 = Model(Params(u=2.0, eta_bar=0.0, chi=0.0))
    L = Lambda_from_force(m0, 100.0, W, 1, "derived")
    assert L == pytest.approx(0.5 * m0.force_shape[0] * 100 / abs(m0.c1[0] - W**2), rel=1e-10)


# ---------------------------------------------------------------- subharmonic
@pytest.mark.parametrize("conv", ["paper", "derived"])
@pytest.mark.parametrize("alpha, u, L", [(0.5, 3.0, 1.0), (0.3, 2.0, 0.7), (1.0, 3.0, 1.5)])
def test_subharmonic_existence_bound_matches_root_counting(conv, alpha, u, L):
    sb = subharmonic(Model(Params(alpha=alpha, u=u)), 1, Lambda=L, convention=conv)
    s_min, s_max = sb.existence_sigma()
    assert s_max == np.inf
    s = np.linspace(s_min - 2, s_min + 6, 80001)
    b = sb.branches(s)
    has = np.isfinite(b.a[:, 1])
    assert s[np.argmax(has)] == pytest.approx(s_min, abs=2 * (s[1] - s[0]))
    assert has[s > s_min + 1e-3].all() and not has[s < s_min - 1e-3].any()


@pytest.mark.parametrize("conv", ["paper", "derived"])
def test_subharmonic_existence_in_Lambda_matches_root_counting(conv):
    sb = subharmonic(Model(Params(u=3.0, eta_bar=2.0)), 1, Lambda=1.0, convention=conv)
    ivals = sb.existence_Lambda(4.0)
    L = np.linspace(0.0, 6.0, 60001)
    b = sb.response_vs_Lambda(L, 4.0)
    has = np.isfinite(b.a[:, 1])
    inside = np.zeros_like(has)
    for lo, hi in ivals:
        inside |= (L > lo) & (L < hi)
    near = np.zeros_like(has)
    for lo, hi in ivals:
        near |= (np.abs(L - lo) < 2e-4) | (np.abs(L - hi) < 2e-4)
    assert np.array_equal(has[~near], inside[~near])
    if conv == "derived":
        assert len(ivals) == 1 and np.isfinite(ivals[0][1])  # bounded in Lambda
    else:
        assert ivals[-1][1] == np.inf  # printed Eq. (62): unbounded in Lambda


def test_subharmonic_stability():
    sb = subharmonic(M3, 1, Lambda=1.0, convention="derived")
    s_min = sb.existence_sigma()[0]
    for sigma in (s_min - 1.0, s_min - 0.01):
        assert sb.amplitudes(sigma).tolist() == [0.0]
        assert sb.stability(sigma).tolist() == [True]
    for sigma in (s_min + 0.01, s_min + 1.0, s_min + 3.0):
        assert len(sb.amplitudes(sigma)) == 3
        # trivial stable on both sides of the bound; lower branch a saddle, upper stable
        assert sb.stability(sigma).tolist() == [True, False, True]
        b = sb.branches(np.array([sigma]))
        assert b.stable[0].tolist() == [True, False, True]
    ev = sb.eigenvalues(0.0, s_min)
    assert np.all(ev.real < 0)


def test_subharmonic_derived_has_c2_on_the_right():
    sb = subharmonic(M3, 1, Lambda=1.0, convention="derived")
    w, c2, c3 = np.sqrt(M3.c1[0]), M3.c2[0], M3.c3[0]
    kappa = 0.5 * c3 * w**0.5 * np.cos(np.pi / 4)     # stiffness and damping parts of c3 (i w)^alpha / 2
    mu = 0.5 * c3 * w**0.5 * np.sin(np.pi / 4)
    sigma = sb.existence_sigma()[0] + 1.0
    for a in sb.amplitudes(sigma)[1:]:
        lhs = (sigma - 9 * c2 / w - 9 * c2 * a**2 / (8 * w) - 3 * kappa / w) ** 2 + (3 * mu / w) ** 2
        assert lhs == pytest.approx((9 * c2 * a / (4 * w)) ** 2, rel=1e-9)


def test_invalid_secondary_inputs():
    with pytest.raises(ValueError, match=r"Lambda=-1.0 is outside the valid range \[0, 1e\+30\]"):
        superharmonic(M3, 1, Lambda=-1.0)
    with pytest.raises(ValueError, match="Lambda=-0.5 is outside"):
        subharmonic(M3, 1, Lambda=-0.5)
    with pytest.raises(ValueError, match="u_cr1 = 3.29"):
        subharmonic(Model(Params(u=3.4)), 1, Lambda=1.0)
    with pytest.raises(ValueError, match="mode 2 is not excited"):
        superharmonic(Model(Params(xi0=0.5)), 2, Lambda=1.0)
    with pytest.raises(ValueError, match="Lambda=nan must be a finite number"):
        superharmonic(M3, 1, Lambda=np.nan)
    with pytest.raises(ValueError, match="convention"):
        subharmonic(M3, 1, Lambda=1.0, convention="typo")


# ---------------------------------------------------------------- time integration
@pytest.mark.parametrize("L, dsig", [(0.5, 0.0), (0.5, -0.1)])
def test_superharmonic_derived_against_time_integration(L, dsig):
    m1 = Model(Params(u=3.0, alpha=0.5), n_modes=1)
    sh = superharmonic(m1, 1, Lambda=L, convention="derived")
    sigma = sh.peak()[0] + dsig
    ss = steady_response(m1, float(sh.force(sigma)), float(sh.Omega(sigma)), settle_periods=60,
                         measure_periods=6, steps_per_period=384, order=3.0)
    (a,) = sh.amplitudes(sigma)
    assert ss.amplitude[0, 0] == pytest.approx(a, rel=0.05)


@pytest.mark.parametrize("dsig", [0.1, 0.6])
def test_subharmonic_derived_against_time_integration(dsig):
    m1 = Model(Params(u=3.0, alpha=0.5), n_modes=1)
    sb = subharmonic(m1, 1, Lambda=1.0, convention="derived")
    sigma = sb.existence_sigma()[0] + dsig
    a = sb.amplitudes(sigma)[-1]
    g = sb.phase(a, sigma)
    W = float(sb.Omega(sigma))
    y0, v0 = a * np.cos(-g / 3) + 2 * sb.Lambda, a * (W / 3) * np.sin(g / 3)
    ss = steady_response(m1, float(sb.force(sigma)), W, settle_periods=240, measure_periods=30,
                         steps_per_period=96, order=1 / 3, y0=[y0], v0=[v0])
    assert ss.amplitude[0, 0] == pytest.approx(a, rel=0.05)
    # the printed Eq. (62) is far off at the same point
    a_paper = subharmonic(m1, 1, Lambda=1.0, convention="paper").amplitudes(sigma)[-1]
    assert abs(a_paper / ss.amplitude[0, 0] - 1) > 0.3
    # and from rest the trivial solution is reached
    ss0 = steady_response(m1, float(sb.force(sigma)), W, settle_periods=240, measure_periods=30,
                          steps_per_period=96, order=1 / 3)
    assert ss0.amplitude[0, 0] < 1e-2 * a


def test_subharmonic_existence_point_is_the_double_root():
    sb = subharmonic(M3, 1, Lambda=1.0, convention="derived")
    s_min, a_min = sb.existence_point()
    lo, hi = sb.amplitudes(s_min + 1e-9)[1:]
    assert lo == pytest.approx(a_min, rel=1e-3) and hi == pytest.approx(a_min, rel=1e-3)


@pytest.mark.parametrize("conv", ["gyroscopic", "derived"])
def test_subharmonic_fixed_force_existence_bound_matches_root_counting(conv):
    # at a fixed force the coefficients depend on sigma; the bound is the root of
    # sigma - sigma_min(coefficients(sigma)), checked by counting states on a fine grid
    import warnings
    m2 = Model(Params(u=3.0, alpha=0.5), n_modes=2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sb = subharmonic(m2, 1, F=-34138.9, convention=conv)
        s_min, a_min = sb.existence_point()
        s = np.linspace(s_min - 0.05, s_min + 0.2, 2501)
        has = np.isfinite(sb.branches(s).a[:, 1])
    assert s[np.argmax(has)] == pytest.approx(s_min, abs=2 * (s[1] - s[0]))
    assert has[s > s_min + 1e-3].all() and not has[s < s_min - 1e-3].any()


def test_hard_response_at_fixed_force_past_the_small_state():
    # far below the subharmonic detuning the small hard state no longer exists at this force:
    # amplitude continuation from rest fails and the homotopy from the neighbouring detuning
    # takes over.  Independent check: the fixed-Lambda problem (linear in the force) at the
    # Lambda found must give back the same force.
    import warnings
    m2 = Model(Params(u=3.0, alpha=0.5), n_modes=2)
    F = -34138.9
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sb = subharmonic(m2, 1, F=F)
        sig = np.linspace(-8.0, 2.0, 41)
        h = sb.hard(sig)
        back = sb.convention.hard(m2, 1, sb.Omega(sig), Lambda=h.Lambda)
    assert np.all(np.isfinite(h.Lambda))
    assert np.allclose(np.abs(back.c), abs(F), rtol=1e-8)
    # continuous down to sigma ~ -4.1, where the state continued from large sigma folds (the hard
    # response is itself resonant there at this force) and the response jumps, as a sweep would
    right = sig >= -4.0
    assert np.all(np.abs(np.diff(h.Lambda[right])) < 0.2 * h.Lambda[right][1:])
    assert np.sum(np.abs(np.diff(h.Lambda)) > 0.2 * h.Lambda[1:]) == 1


def test_gyroscopic_secondary_reduces_to_derived_on_one_mode():
    m = Model(Params(u=3.0, alpha=0.5), n_modes=1)
    sh = superharmonic(m, 1, Lambda=1.0, convention="derived")
    sg = superharmonic(m, 1, Lambda=1.0, convention="gyroscopic")
    for s in (-0.2, sh.peak()[0], 0.1):
        F = float(sh.force(s))
        assert float(sg.force(s)) == pytest.approx(F, rel=1e-12)
        assert Lambda_from_force(m, F, float(sh.Omega(s)), 1, "gyroscopic") == pytest.approx(1.0, rel=1e-10)
        np.testing.assert_allclose(sg.amplitudes(s), sh.amplitudes(s), rtol=1e-9)
        # holding that force fixed gives the same state at that detuning
        np.testing.assert_allclose(superharmonic(m, 1, F=F).amplitudes(s), sh.amplitudes(s), rtol=1e-9)
    sb = subharmonic(m, 1, Lambda=1.0, convention="derived")
    s = sb.existence_sigma()[0] + 0.3
    np.testing.assert_allclose(subharmonic(m, 1, Lambda=1.0, convention="gyroscopic").amplitudes(s), sb.amplitudes(s), rtol=1e-9)
    np.testing.assert_allclose(subharmonic(m, 1, F=float(sb.force(s))).amplitudes(s), sb.amplitudes(s), rtol=1e-9)
    assert subharmonic(m, 1, Lambda=1.0, convention="gyroscopic").existence_sigma()[0] == pytest.approx(sb.existence_sigma()[0], rel=1e-10)


def test_gyroscopic_secondary_agrees_with_two_mode_simulation():
    # 2-mode model, u = 3, the default convention: the superharmonic at a fixed force (Lambda = 0.5 at the
    # single-mode peak) and the subharmonic upper branch
    m1 = Model(Params(u=3.0, alpha=0.5), n_modes=1)
    m2 = Model(Params(u=3.0, alpha=0.5), n_modes=2)
    w = float(m2.omega[0])
    sh1 = superharmonic(m1, 1, Lambda=0.5, convention="derived")
    F = float(sh1.force(sh1.peak()[0]))
    sg = superharmonic(m2, 1, F=F)
    s_pk = sg.peak()[0]
    sig = s_pk + np.array([-0.01, 0.0, 0.01])
    a_g = np.array([sg.amplitudes(s)[-1] for s in sig])
    a_sim = np.array([steady_response(m2, F, (w + s) / 3, settle_periods=80, measure_periods=6, steps_per_period=384,
                                      order=3.0).amplitude[0, 0] for s in sig])
    # 1.6 % at the peak, 2.1 % at +0.01: the O(eps Lambda^2) truncation seen on one mode too
    np.testing.assert_allclose(a_g, a_sim, rtol=0.025)
    assert np.argmax(a_sim) == 1
    # the paper's ordering (single-mode formulas on the 2-mode model) puts the peak elsewhere
    assert abs(superharmonic(m2, 1, F=F, convention="derived").peak()[0] - s_pk) > 0.1
    sb1 = subharmonic(m1, 1, Lambda=1.0, convention="derived")
    s = sb1.existence_sigma()[0] + 0.1
    Fs = float(sb1.force(s))
    sb = subharmonic(m2, 1, F=Fs)
    a = sb.amplitudes(s)[-1]
    y0, v0 = sb.initial_state(s, a)
    r = steady_response(m2, Fs, 3 * w + s, settle_periods=240, measure_periods=30, steps_per_period=96,
                        order=1 / 3, y0=y0, v0=v0)
    assert a == pytest.approx(r.amplitude[0, 0], rel=0.05)   # 3.5 %: first-order truncation at a ~ 5.7
    assert subharmonic(m2, 1, Lambda=1.0, convention="derived").amplitudes(s)[-1] < 0.6 * r.amplitude[0, 0]


@pytest.mark.parametrize("sigma", [0.999, 1.0, 1.01])
def test_two_mode_hard_response_at_the_reported_points(sigma):
    # alpha = 0.7, u = 2.5, beta = 0.3, F = 20000: once refused at sigma = 1.0 alone (the old solver
    # reported failure with the residual already at 1e-15).  Independent check: the harmonic balance
    # of the full ODE, whose Omega-harmonic is 2 P (higher harmonics move it slightly).
    import warnings
    from fracpipe import hb
    m2 = Model(Params(alpha=0.7, u=2.5, beta=0.3), n_modes=2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sb = subharmonic(m2, 1, F=20000.0)
        h = sb.hard(np.array([sigma]))
    st = hb.solve(m2, 20000.0, float(sb.Omega(sigma)))
    for j in (1, 2):
        assert abs(h.P[0, j - 1]) == pytest.approx(st.amplitude(j, 1) / 2, rel=1e-4)


@pytest.mark.parametrize("kind", ["superharmonic", "subharmonic"])
def test_hard_response_at_small_eps_and_large_force(kind):
    # eps = 0.00125, F = 20000: once "no harmonic-balance solution" on valid input
    import warnings
    from fracpipe import hb
    m = Model(Params(eps=0.00125), n_modes=1)
    make = superharmonic if kind == "superharmonic" else subharmonic
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = make(m, 1, F=20000.0)
        lam = r.Lambda_at(np.array([-1.0, 0.0, 1.0]))
        b = r.branches(np.array([-1.0, 0.0, 1.0]))
    assert np.all(np.isfinite(lam)) and np.isfinite(b.a).any(axis=1).all()
    st = hb.solve(m, 20000.0, float(r.Omega(0.0)))
    assert lam[1] == pytest.approx(st.amplitude(1, 1) / 2, rel=1e-3)


def test_nonlinear_shift_is_the_closed_form_and_the_warning_threshold():
    # one mode: 3 c12 a^2 / (8 c11) for all three resonances and conventions
    import warnings

    from fracpipe import ValidityWarning
    from fracpipe.mms.validity import LIMIT
    m = Model(Params(u=3.0, alpha=0.5), n_modes=1)
    c = m.coefficients()
    a = np.array([0.5, 2.0, 7.0])
    ref = 3 * c["c12"] * a**2 / (8 * c["c11"])
    for conv in ("paper", "derived", "gyroscopic"):
        for res in (primary(m, 1, convention=conv), superharmonic(m, 1, Lambda=1.0, convention=conv), subharmonic(m, 1, Lambda=1.0, convention=conv)):
            np.testing.assert_allclose(res.nonlinear_shift(a), ref, rtol=1e-12)
    # two modes: the ValidityWarning is raised exactly when the returned amplitudes pass LIMIT
    sb = subharmonic(Model(Params(u=3.0, alpha=0.5), n_modes=2), 1, Lambda=1.0)
    verdicts = []
    for sigma in (0.5, 4.0):
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            amps = sb.amplitudes(sigma)
        warned = any(issubclass(x.category, ValidityWarning) for x in w)
        assert warned == bool(sb.nonlinear_shift(amps.max()) > LIMIT)
        verdicts.append(warned)
    assert verdicts == [False, True]


@pytest.mark.parametrize("supports", ["pinned-pinned", "clamped-pinned"])
def test_compiled_hard_harmonic_agrees_with_the_numpy_iterations(supports):
    # fracpipe.mms.compiled.hard_newton against the batched NumPy reference of
    # mms.modal.hard_harmonic: the separable cubic (pinned) and the full B (clamped), at a
    # fixed force (with members whose small state folds away: the continuation and the
    # scan from rest) and at a fixed Lambda; each state checked against the balance itself
    from fracpipe.mms import modal
    m = Model(Params(u=3.0, alpha=0.5), n_modes=2, supports=supports)
    Omega = np.linspace(1.0, 0.45 * float(m.omega[1]), 9)
    Q = modal.hard_operator(m, Omega)
    S, f0 = m.stretching, 0.5 * m.force_shape
    for kw in (dict(F=40.0), dict(F=-34138.9), dict(Lambda=1.5, mode=0)):
        ref = modal.hard_harmonic(Q, S, f0, kernel="numpy", **kw)
        P, c = modal.hard_harmonic(Q, S, f0, **kw)
        assert np.max(np.abs(P - ref[0])) <= 1e-12 * np.max(np.abs(ref[0]))
        assert np.max(np.abs(c - ref[1])) <= 1e-12 * np.max(np.abs(ref[1]))
        r = np.einsum("bij,bj->bi", Q, P) + S.harmonic(P) - c[:, None] * f0
        assert np.max(np.abs(r)) <= 1e-10 * np.max(np.abs(c)) * np.max(np.abs(f0))
    with pytest.raises(ValueError, match="kernel"):
        modal.hard_harmonic(Q, S, f0, F=1.0, kernel="fortran")


def test_a_hard_balance_that_does_not_converge_says_where_it_stopped():
    # a fixed-Lambda balance whose continuation in the amplitude from the linear response
    # breaks off (one Newton step per value of the amplitude, to 1e-14): the error gives the
    # residual of the step that failed, not below tol, and the amplitude it stopped at, on
    # either kernel; it gave the last converged step's residual, below tol (a randomized audit
    # found "scaled residual 1.27e-16 > 1e-12" where the failed step's was 5.8e-2)
    import re
    from fracpipe.mms import modal
    m = Model(Params(u=3.0, alpha=0.5), n_modes=2)
    Q, S, f0 = modal.hard_operator(m, np.array([1.0, 3.0])), m.stretching, 0.5 * m.force_shape
    L, tol = 1.5, 1e-14
    for kernel in ("numba", "numpy"):
        with pytest.raises(ValueError, match="did not converge at member 0") as e:
            modal.hard_harmonic(Q, S, f0, Lambda=L, mode=0, tol=tol, maxiter=1, kernel=kernel)
        res = float(re.search(r"scaled residual (\S+) > 1e-14", str(e.value)).group(1))
        at = float(re.search(r"stopped, at Lambda=([0-9.e+-]+)", str(e.value)).group(1))
        assert res >= tol and 0.0 < at < L
    P, c = modal.hard_harmonic(Q, S, f0, Lambda=L, mode=0, tol=tol)     # (with its full iterations)
    assert np.allclose(P[:, 0], L)


@pytest.mark.parametrize("supports, n", [("pinned-pinned", 2), ("pinned-pinned", 4), ("clamped-pinned", 3),
                                         ("clamped-clamped", 2)])
def test_compiled_secondary_terms_agree_with_the_numpy_forms(supports, n):
    # fracpipe.mms.compiled.secondary_terms against mms.modal.secondary_terms(kernel="numpy"),
    # the vectors of Stretching.secondary projected: the separable cubic (pinned) and the full
    # B (clamped), on the own mode and on the gyroscopic mode (complex phi), for a batch of
    # hard responses P and for P of another shape; on one mode, the closed forms of
    # Eqs. (55), (60): 6c_2 L^2, c_2 L^3, 3c_2 L
    from fracpipe.mms import modal
    m = Model(Params(u=2.0, alpha=0.5), n_modes=n, supports=supports)
    rng = np.random.default_rng(n)
    P = rng.standard_normal((7, n)) + 1j * rng.standard_normal((7, n))
    for gyroscopic in (False, True):
        red = modal.reduce(m, 1, gyroscopic)
        ref = modal.secondary_terms(red, m.stretching, P, kernel="numpy")
        got = modal.secondary_terms(red, m.stretching, P)
        for a, b in zip(got, ref):
            assert a.shape == b.shape == (7,)
            assert np.max(np.abs(a - b)) <= 1e-13 * np.max(np.abs(b))
        one = modal.secondary_terms(red, m.stretching, P[:6].reshape(2, 3, n))
        assert all(np.allclose(a.ravel(), b[:6], rtol=1e-13, atol=0) for a, b in zip(one, ref))
    own = modal.reduce(Model(Params(), n_modes=1), 1, False)
    S1, L = Model(Params(), n_modes=1).stretching, 0.7
    c2 = float(Model(Params(), n_modes=1).c2[0])
    x, s, u = modal.secondary_terms(own, S1, np.array([[L]]))
    assert np.allclose([x[0], s[0], u[0]], [6 * c2 * L**2, c2 * L**3, 3 * c2 * L], rtol=1e-14, atol=0)
    with pytest.raises(ValueError, match="kernel"):
        modal.secondary_terms(own, S1, np.array([[L]]), kernel="fortran")


def test_compiled_root_polish_is_the_numpy_recurrence_bit_for_bit():
    # slowflow._polish (the Duffing cubics' Newton polish) compiled against its NumPy reference:
    # the same Horner recurrences, so the same bits, NaN roots and zero derivatives included;
    # and the polished roots are roots (independent: the cubic's value at them)
    from fracpipe.mms import slowflow
    rng = np.random.default_rng(3)
    c = rng.standard_normal((300, 4)) * np.array([1.0, 10.0, 100.0, 1000.0])
    c[0] = [1.0, -3.0, 3.0, -1.0]                       # a triple root at 1: dp = 0 there
    x = slowflow._cubic_estimates(c)
    x[0] = [1.0, np.nan, 1.0]
    a = slowflow._polish(c, x, kernel="numpy")
    b = slowflow._polish(c, x)
    assert np.array_equal(a, b, equal_nan=True) and np.isnan(b).sum() == np.isnan(x).sum()
    ok = np.isfinite(b)
    val = sum(c[:, i:i + 1] * b ** (3 - i) for i in range(4))
    size = sum(np.abs(c[:, i:i + 1] * b ** (3 - i)) for i in range(4))
    assert np.all(np.abs(val[ok]) <= 1e-12 * size[ok])
