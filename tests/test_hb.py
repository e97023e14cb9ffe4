"""Harmonic balance: against shooting at alpha = 1, the exact linear response, the multiple
scales as eps -> 0, and the time integration (stability verdicts)."""
import re
import sys
import warnings

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fracpipe import Model, Params, hb, primary, subharmonic, superharmonic
from fracpipe.model.fractional import harmonic_factor
from fracpipe.simulate import integrate, steady_response
from monodromy import monodromy_multipliers


def _shoot(model, F, Omega, y0, v0):
    """The periodic orbit of the alpha = 1 Galerkin ODE by shooting (Newton on the period map)."""
    c1, c3, G, K, f = (np.asarray(model.c1), np.asarray(model.c3), np.asarray(model.gyro),
                       np.asarray(model.cubic), np.asarray(model.force_shape))
    N, T = model.n_modes, 2 * np.pi / Omega

    def rhs(t, z):
        q, v = z[:N], z[N:]
        acc = F * f * np.cos(Omega * t) - c1 * q - c3 * v - G @ v - q * (K @ q**2)
        return np.r_[v, acc]

    def flow(z0, n=None):
        r = solve_ivp(rhs, (0, T), z0, method="DOP853", rtol=1e-13, atol=1e-15,
                      t_eval=None if n is None else np.linspace(0, T, n, endpoint=False))
        return r.y[:, -1] if n is None else r.y

    z = np.r_[y0, v0]
    for _ in range(12):
        g = flow(z) - z
        if np.max(np.abs(g)) < 1e-12 * np.max(np.abs(z)):
            break
        J = np.empty((2 * N, 2 * N))
        for i in range(2 * N):
            dz = np.zeros(2 * N)
            dz[i] = 1e-7 * max(1.0, abs(z[i]))
            J[:, i] = (flow(z + dz) - z - dz - g) / dz[i]
        z = z - np.linalg.solve(J, g)
    n = 256
    y = flow(z, n)[:N].T
    return np.fft.rfft(y, axis=0) / n * 2           # c_k, k >= 1, as HB's harmonics


@pytest.mark.parametrize("n_modes, F, sigma", [(1, 40.0, 0.05), (2, 300.0, 0.0)])
def test_alpha_one_matches_shooting(n_modes, F, sigma):
    m = Model(Params(alpha=1.0, eta_bar=0.5), n_modes=n_modes)
    W = float(m.omega[0]) + sigma
    st = hb.solve(m, F, W)
    ref = _shoot(m, F, W, *st.initial_state())
    H = st.n_harmonics
    c = st.harmonics[1:H + 1]
    scale = np.max(np.abs(ref))
    assert np.max(np.abs(c - ref[1:H + 1])) <= 1e-6 * scale
    assert np.max(np.abs(ref[H + 1:])) <= 1e-7 * scale     # nothing beyond the harmonics HB kept


def test_linear_limit_is_the_exact_frequency_response():
    m = Model(Params(chi=0.0, alpha=0.4, u=2.5, beta=0.6), n_modes=4)
    for W in (2.0, 5.3, 17.0, 60.0):
        st = hb.solve(m, 30.0, W)
        Q = (np.diag(m.c1) - W**2 * np.eye(4) + 1j * W * m.gyro
             + np.diag(m.c3) * harmonic_factor(W, 0.4))
        exact = np.linalg.solve(Q, 30.0 * m.force_shape)
        np.testing.assert_allclose(st.harmonics[1], exact, rtol=0, atol=1e-10 * np.max(np.abs(exact)))
        assert np.max(np.abs(st.harmonics[2:])) <= 1e-14 * np.max(np.abs(exact))


def test_a_guess_selects_the_branch():
    m = Model(Params(alpha=0.3), n_modes=2)
    pg = primary(m, 1)
    fs, _ = pg.frequency_folds(200.0)
    s = fs.mean()
    lo, mid, hi = pg.amplitudes(s, 200.0)
    got = [hb.solve(m, 200.0, float(pg.Omega(s)), guess=a).amplitude(1, 1) for a in (lo, mid, hi)]
    assert got[0] < got[1] < got[2]
    np.testing.assert_allclose(got, [lo, mid, hi], rtol=0.05)   # first-order MMS, a few percent
    st = hb.solve(m, 200.0, float(pg.Omega(s)), guess=mid)
    assert not st.stable and hb.solve(m, 200.0, float(pg.Omega(s)), guess=hi).stable


def test_frequency_response_folds_and_stability_segments():
    m = Model(Params(alpha=0.3), n_modes=2)
    pg = primary(m, 1)
    c = pg.frequency_response(200.0, (-0.4, 0.4), method="hb")
    assert c.folds_x.size == 2
    np.testing.assert_allclose(np.sort(c.folds_x), pg.frequency_folds(200.0)[0], atol=0.012)
    segs = [st for _, _, st in c.segments()]
    assert segs == [True, False, True]
    # every point is a converged state: check a few against an independent solve at its Omega
    for i in (10, len(c.x) // 2, -10):
        st = c.source.states[i]
        again = hb.solve(m, 200.0, st.Omega, guess=st.amplitude(1, 1))
        assert again.amplitude(1, 1) == pytest.approx(st.amplitude(1, 1), rel=1e-8)


def test_stability_verdicts_against_time_integration():
    m = Model(Params(alpha=0.3), n_modes=2)
    pg = primary(m, 1)
    s = pg.frequency_folds(200.0)[0].mean()
    W = float(pg.Omega(s))
    for a0 in pg.amplitudes(s, 200.0):
        st = hb.solve(m, 200.0, W, guess=a0)
        y0, v0 = st.initial_state()
        runs = [float(steady_response(m, 200.0, W, settle_periods=150, measure_periods=10, steps_per_period=n,
                                      y0=y0, v0=v0).amplitude[0, 0]) for n in (128, 256)]
        dev = abs(runs[1] / st.amplitude(1, 1) - 1)
        if st.stable:
            assert dev < 0.005, (a0, dev)                           # a stable state stays within 0.5 %
            richardson = runs[1] + (runs[1] - runs[0]) / 3.0         # the integrator is second order
            assert richardson == pytest.approx(st.amplitude(1, 1), rel=1e-3)
        else:
            assert dev > 0.2, (a0, dev)                              # an unstable one leaves


def test_subharmonic_fold_tends_to_the_mms_bound_as_eps_vanishes():
    errs = []
    for eps in (0.005, 0.0025, 0.00125):
        m = Model(Params(u=3.0, eps=eps), n_modes=1)
        sb = subharmonic(m, 1, Lambda=1.0)
        s0 = sb.existence_sigma()[0]
        F = float(sb.force(s0 + 0.3))
        c = subharmonic(m, F=F).frequency_response((s0 - 1.0, s0 + 1.5), method="hb")
        assert c.folds_x.size == 1
        errs.append(abs(c.folds_x[0] - subharmonic(m, 1, F=F).existence_sigma()[0]) / abs(s0))
    assert errs[0] > errs[1] > errs[2]
    assert errs[0] / errs[1] == pytest.approx(2.0, rel=0.2) and errs[1] / errs[2] == pytest.approx(2.0, rel=0.2)


def test_mms_error_is_first_order_in_eps():
    errs = []
    for eps in (0.01, 0.005, 0.0025):
        m = Model(Params(eps=eps, alpha=0.5), n_modes=1)
        pr = primary(m, 1)
        s_pk, a_pk = pr.peak(100.0)
        c = pr.frequency_response(100.0, (s_pk - 0.1 * eps / 0.005, s_pk + 0.1 * eps / 0.005), method="hb",
                                  ds_max=1 / 400)
        errs.append(abs(a_pk / c.peak[1] - 1))
    assert errs[0] / errs[1] == pytest.approx(2.0, rel=0.15) and errs[1] / errs[2] == pytest.approx(2.0, rel=0.15)


def test_superharmonic_and_subharmonic_states():
    m = Model(Params(u=3.0), n_modes=2)
    sh = superharmonic(m, 1, F=1668.68)
    s_pk = sh.peak()[0]
    st = hb.solve(m, 1668.68, float(sh.Omega(s_pk)))
    assert st.amplitude(1, 3) == pytest.approx(sh.amplitudes(s_pk)[-1], rel=0.03)
    sb = subharmonic(m, 1, F=34138.9)
    s = sb.existence_sigma()[0] + 0.5
    upper = sb.amplitudes(s)[-1]
    sub = hb.switch_to_subharmonic(hb.solve(m, 34138.9, float(sb.Omega(s))), upper)
    assert sub.period == 3 and sub.stable
    assert sub.amplitude(1, 1) == pytest.approx(upper, rel=0.06)
    triv = hb.solve(m, 34138.9, float(sb.Omega(s)), period=3)
    assert triv.amplitude(1, 1) < 1e-10 and triv.stable


def test_adaptive_harmonics_and_time_series():
    m = Model(Params(alpha=0.3), n_modes=2)
    st = hb.solve(m, 200.0, float(m.omega[0]) + 0.05, guess=4.5)
    c = np.abs(st.harmonics)
    assert np.max(c[-2:]) <= 1e-8 * np.max(c)
    assert st.n_harmonics >= 5 and st.residual <= 1e-10
    tau, psi = st.time_series(64)
    assert psi.shape == (64, 2) and tau[-1] < 2 * np.pi / st.Omega
    np.testing.assert_allclose(psi[0], st.initial_state()[0])


def test_continuation_in_a_parameter_and_in_force():
    m = Model(Params(alpha=0.5), n_modes=1)
    st = hb.solve(m, 20.0, float(m.omega[0]))
    br = hb.continue_curve(st, "alpha", 0.9)
    assert br.values[-1] == pytest.approx(0.9)
    direct = hb.solve(Model(Params(alpha=0.9), n_modes=1), 20.0, float(m.omega[0]))
    assert br.states[-1].amplitude() == pytest.approx(direct.amplitude(), rel=1e-9)
    with pytest.warns(RuntimeWarning, match="cannot step on at beta"):
        hb.continue_curve(hb.solve(Model(Params(beta=0.95), n_modes=1), 20.0, 6.0), "beta", 1.2)
    # stopped by the count of points: the warning says where, and what was not reached
    with pytest.warns(RuntimeWarning, match=r"max_points=5 reached at alpha=(\S+), before alpha=0.9 ") as w:
        short = hb.continue_curve(st, "alpha", 0.9, max_points=5)
    at = float(re.search(r"reached at alpha=(\S+),", str(w[0].message)).group(1))
    assert len(short.states) == 5 and short.stop_reason == str(w[0].message)
    assert at == pytest.approx(short.values[-1], rel=1e-7) and 0.5 < at < 0.9


@pytest.mark.parametrize("call, fragment", [
    (lambda m: hb.solve(m, 10.0, -1.0), "Omega=-1.0 is outside the valid range (0, 1e+100]"),
    (lambda m: hb.solve(m, np.nan, 6.0), "F=nan must be a finite number"),
    (lambda m: hb.solve(m, 10.0, 6.0, period=0), "period=0 is outside"),
    (lambda m: hb.solve(m, 10.0, 6.0, n_harmonics=0), "n_harmonics=0 is outside"),
    (lambda m: hb.solve(m, 10.0, 6.0, guess=-1.0), "guess=-1.0 is outside"),
    (lambda m: hb.solve("pipe", 10.0, 6.0), "model must be a fracpipe.Model"),
    (lambda m: hb.solve(Model(Params(u=3.4)), 10.0, 6.0), "u_cr1"),
    (lambda m: primary(m).frequency_response(10.0, (0.2, 0.1), method="hb"), "must be increasing"),
    (lambda m: hb.frequency_branch(m, 10.0, (-0.2, 0.1), kind="quasi"), "kind='quasi' is not valid"),
    (lambda m: hb.continue_curve(hb.solve(m, 10.0, 6.0), "zeta", 1.0), "param='zeta' is not valid"),
    (lambda m: hb.solve(m, 1e9, 6.9, n_harmonics=1, tol=1e-14), "Omega=6.9"),
])
def test_bad_input(call, fragment):
    m = Model(Params(), n_modes=1)
    with pytest.raises(ValueError) as e:
        call(m)
    assert fragment in str(e.value)


def _monodromy_exponents(state):
    """Real parts of the Floquet exponents of an alpha = 1 periodic state from the monodromy
    matrix (tests/monodromy.py, independent of Hill), sorted."""
    mu, T = monodromy_multipliers(state)
    return np.sort(np.log(np.abs(mu)) / T)


def _alpha1_subharmonic_pair():
    """alpha = 1, two modes, u = 3, Lambda_1 = 2 at sigma = 2: the MMS analysis and the harmonic
    state, from which a subharmonic saddle (a = 3.28) and a stable state (6.86) are reached."""
    m = Model(Params(u=3.0, alpha=1.0), n_modes=2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sb = subharmonic(m, 1, Lambda=2.0)
        F, W = float(sb.force(2.0)), float(sb.Omega(2.0))
    return sb, hb.solve(m, F, W)


def test_floquet_against_the_monodromy_matrix_on_a_subharmonic_saddle_node_pair():
    # alpha = 1: the system is an ODE and the monodromy matrix gives the exponents exactly.  The
    # lower subharmonic state is a saddle; an earlier selection of the Hill eigenvalues took two
    # copies of one exponent and called it stable (found by the subharmonic maps)
    _, harm = _alpha1_subharmonic_pair()
    lower = hb.switch_to_subharmonic(harm, 3.28)
    upper = hb.switch_to_subharmonic(harm, 6.86)
    assert lower.amplitude(1, 1) < upper.amplitude(1, 1)
    assert not lower.stable and upper.stable
    for st in (lower, upper, harm):
        ref = _monodromy_exponents(st)
        assert np.allclose(np.sort(st.floquet.exponents.real), ref, atol=2e-4 * (1 + np.abs(ref).max()))


def test_subharmonic_states_finds_both_branches_once_each_in_order():
    # alpha = 1, the pair of the monodromy test above: guesses around both, duplicated, give the
    # saddle and the stable state once each, in increasing amplitude; the harmonic state is not one
    sb, harm = _alpha1_subharmonic_pair()
    states = hb.subharmonic_states(harm, [6.86, 3.28, 6.86, 3.3])
    a = [s.amplitude(1, 1) for s in states]
    assert len(states) == 2 and a[0] < a[1]
    assert [s.stable for s in states] == [False, True]
    assert a[0] == pytest.approx(hb.switch_to_subharmonic(harm, 3.28).amplitude(1, 1), rel=1e-9)
    # below the existence bound nothing but the harmonic state is reached
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s_lo = sb.existence_sigma()[0] - 1.0
        harm_lo = hb.solve(sb.model, float(sb.force(s_lo)), float(sb.Omega(s_lo)))
    assert hb.subharmonic_states(harm_lo, [3.0, 6.0]) == ()
    for bad in ([], [0.0], [np.nan], [[1.0]]):
        with pytest.raises(ValueError, match="guesses"):
            hb.subharmonic_states(harm, bad)
    with pytest.raises(ValueError, match="period-1"):
        hb.subharmonic_states(states[0], [1.0])


def test_curves_have_one_public_route():
    # the curves go through the resonances' methods: hb keeps the implementation layer only
    for old in ("frequency_response", "force_response"):
        assert not hasattr(hb, old) and old not in hb.__all__
    m = Model(Params(alpha=0.5), n_modes=1)
    new = primary(m).frequency_response(100.0, (-0.2, 0.1), method="hb")
    br = hb.frequency_branch(m, 100.0, (-0.2, 0.1))
    np.testing.assert_array_equal(hb.curve(br, "primary", 1, "sigma").a, new.a)


def test_branch_peak_does_not_depend_on_where_the_continuation_stepped():
    # the largest amplitude among the points moves with the step; the located peak does not:
    # two step sizes give one peak, and the amplitude falls off on both sides of it
    m = Model(Params(alpha=0.3, u=2.0), n_modes=2)
    w = float(m.omega[0])
    peaks, discrete = [], []
    for ds_max in (1 / 20, 1 / 60):
        br = hb.frequency_branch(m, 150.0, (-0.4, 0.25), ds_max=ds_max, stability=False)
        top = br.peak()
        a = np.array([s.amplitude(1, 1) for s in br.states])
        assert top.amplitude(1, 1) >= a.max()
        peaks.append((top.Omega - w, top.amplitude(1, 1)))
        discrete.append((br.values[np.argmax(a)] - w, a.max()))
    assert abs(discrete[0][0] - discrete[1][0]) > 5e-5          # the points' maximum moved (1.1e-4)
    assert peaks[0][0] == pytest.approx(peaks[1][0], abs=1e-7)
    assert peaks[0][1] == pytest.approx(peaks[1][1], rel=1e-10)
    for h in (-1e-4, 1e-4):
        side = [s for s in hb.states_at(br, w + peaks[0][0] + h) if s is not None]
        assert side and max(s.amplitude(1, 1) for s in side) < peaks[0][1]
    with pytest.raises(ValueError, match="mode"):
        br.peak(mode=3)


def test_a_landed_state_shares_the_system_of_its_neighbour():
    # a state landed between two continued ones (states_at, grid_states) is solved in the
    # system the continuation built for the larger H of the two, not in a new one: its tables
    # and the Hill problem's arguments are made once per branch; the state solves a new system
    # of that H to its tolerance, and its verdict is the one a cold start certifies
    from fracpipe.hb.residual import HBSystem
    m = Model(Params(alpha=0.3), n_modes=2)
    br = hb.frequency_branch(m, 150.0, (-0.4, 0.25), ds_max=1 / 20, stability=False)
    H = np.array([s.n_harmonics for s in br.states])
    i = int(np.flatnonzero(H[1:] != H[:-1])[0])           # a step where H changes
    a, b = br.states[i], br.states[i + 1]
    (st,) = hb.states_at(br, 0.5 * (a.Omega + b.Omega))
    big = a if a.n_harmonics > b.n_harmonics else b
    assert st.n_harmonics == big.n_harmonics and st.system is big.system
    fresh = HBSystem(m, 1, st.n_harmonics)
    r = fresh.residual(st.x, st.Omega, st.F)
    assert np.max(np.abs(r)) <= 1e-10 * fresh.scale(st.x, st.Omega, st.F)
    cold = hb.floquet(hb.PeriodicState(m, st.F, st.Omega, 1, st.x, st.n_harmonics, st.residual))
    assert (st.stable, st.floquet.unstable) == (cold.stable, cold.unstable)


@pytest.mark.parametrize("n_modes, period, H, supports", [(1, 1, 7, "pinned-pinned"), (2, 1, 9, "pinned-pinned"),
                                                        (2, 3, 11, "pinned-pinned"), (3, 1, 8, "clamped-pinned")])
def test_compiled_residual_agrees_with_the_numpy_reference(n_modes, period, H, supports):
    # fracpipe.hb.compiled.hb_evaluate against HBSystem's NumPy path, at a random state: the
    # residual, its Jacobian, dR/dOmega and the scale, to 1e-12 of their size; and the Jacobian
    # and dR/dOmega against central differences of the compiled residual (an independent check)
    from fracpipe.hb.residual import HBSystem
    model = Model(Params(alpha=0.37, u=2.0), n_modes=n_modes, supports=supports)
    ref, fast = HBSystem(model, period, H, "numpy"), HBSystem(model, period, H)
    x = np.random.default_rng(7).standard_normal(ref.size)
    Omega, F = 1.3 * float(model.omega[0]) * period, 150.0
    for a, b in zip(ref.evaluate_all(x, Omega, F), fast.evaluate_all(x, Omega, F)):
        a, b = np.asarray(a), np.asarray(b)
        assert a.shape == b.shape and np.max(np.abs(a - b)) <= 1e-12 * max(np.max(np.abs(a)), 1e-300)
    R, J, scale = fast.evaluate(x, Omega, F, jacobian=False)
    assert J is None and np.array_equal(R, fast.evaluate_all(x, Omega, F)[0])
    _, J, RO, _ = fast.evaluate_all(x, Omega, F)
    h = 1e-6
    Jfd = np.stack([(fast.evaluate(x + h * e, Omega, F, False)[0] - fast.evaluate(x - h * e, Omega, F, False)[0])
                    / (2 * h) for e in np.eye(x.size)], axis=1)
    ROfd = (fast.evaluate(x, Omega + h, F, False)[0] - fast.evaluate(x, Omega - h, F, False)[0]) / (2 * h)
    assert np.max(np.abs(J - Jfd)) <= 1e-6 * np.max(np.abs(J))
    assert np.max(np.abs(RO - ROfd)) <= 1e-6 * np.max(np.abs(RO))
    with pytest.raises(ValueError, match="kernel"):
        HBSystem(model, period, H, "fortran")


@pytest.mark.parametrize("n", [12, 31, 32, 33, 90])
def test_compiled_bordered_solve_on_both_sides_of_the_lapack_size(n):
    # the continuation's bordered system [Rx xs, Rp ps; t] d = rhs: the compiled LU up to
    # LAPACK_MIN_N unknowns, LAPACK above; both against NumPy on the assembled matrix, and an
    # exactly singular system refused (False) on either side
    from fracpipe.hb import compiled
    rng = np.random.default_rng(n)
    m = n - 1
    Rx, Rp, t = rng.standard_normal((m, m)), rng.standard_normal(m), rng.standard_normal(n)
    rhs = rng.standard_normal(n)
    A = np.zeros((n, n))
    A[:m, :m], A[:m, m], A[m] = 0.7 * Rx, 3.0 * Rp, t
    d = rhs.copy()
    assert compiled._bordered_solve(Rx, Rp, 0.7, 3.0, t, d)
    np.testing.assert_allclose(d, np.linalg.solve(A, rhs), rtol=1e-9, atol=1e-12)
    assert (n > compiled.LAPACK_MIN_N) == (n >= 33)
    Rx[:, 0] = 0.0
    t[0] = 0.0                                               # a zero column: exactly singular
    assert not compiled._bordered_solve(Rx, Rp, 0.7, 3.0, t, rhs.copy())


@pytest.mark.parametrize("n_modes, period, H", [(1, 1, 7), (2, 3, 9), (3, 1, 8)])
def test_compiled_newton_agrees_with_the_numpy_iterations(n_modes, period, H):
    # fracpipe.hb.solve.newton runs compiled for kernel="numba" (one call of hb_newton, LAPACK
    # above 32 unknowns) and in NumPy for kernel="numpy": from one start both reach the same
    # state, each an HB solution to the tolerance; a start they cannot converge from fails alike
    from fracpipe.hb.residual import HBSystem
    from fracpipe.hb.solve import ConvergenceError, newton
    model = Model(Params(alpha=0.4, u=2.0), n_modes=n_modes)
    fast, ref = HBSystem(model, period, H), HBSystem(model, period, H, "numpy")
    Omega, F = 1.05 * float(model.omega[0]) * period, 60.0
    x0 = fast.linear_solution(Omega, F)
    xf, rf, _ = newton(fast, x0, Omega, F, 1e-11)
    xr, rn, _ = newton(ref, x0, Omega, F, 1e-11)
    assert rf <= 1e-11 and rn <= 1e-11
    assert np.max(np.abs(xf - xr)) <= 1e-9 * np.max(np.abs(xr))
    R, _, sc = ref.evaluate(xf, Omega, F, jacobian=False)
    assert np.max(np.abs(R)) / sc <= 1e-11
    for system in (fast, ref):
        with pytest.raises(ConvergenceError, match="did not converge"):
            newton(system, 40.0 * x0 + 1.0, Omega, F, 1e-11, maxiter=1)


def test_compiled_harmonic_tail_agrees_with_the_numpy_one():
    # the weight of the two highest harmonics, which the continuation checks at every step,
    # compiled on the kernels' systems: hypot(a_k, b_k) where NumPy takes abs(a_k - i b_k), so
    # the two agree to a few ulps; 0 when every harmonic is 0, NaN when one is, for H = 1 too
    # (where the two highest harmonics are 0 and 1)
    import importlib
    from fracpipe.hb.residual import HBSystem
    solve = importlib.import_module("fracpipe.hb.solve")
    rng = np.random.default_rng(3)
    model = Model(Params(), n_modes=2)
    for H in (1, 2, 5, 9):
        fast, ref = HBSystem(model, 1, H), HBSystem(model, 1, H, "numpy")
        for t in range(100):
            x = rng.normal(size=fast.size) * 10.0 ** rng.integers(-12, 3, size=fast.size)
            if t % 3 == 0:
                x.reshape(2, -1)[:, -2:] = 0.0                   # a top harmonic exactly zero
            a, b = solve._tail(fast, x), solve._tail(ref, x)
            assert abs(a - b) <= 1e-15 * b and 0.0 < b <= 1.0
        assert solve._tail(fast, np.zeros(fast.size)) == solve._tail(ref, np.zeros(fast.size)) == 0.0
        x[1] = np.nan
        assert np.isnan(solve._tail(fast, x)) and np.isnan(solve._tail(ref, x))


def test_compiled_harmonic_parity_agrees_with_the_numpy_one():
    # stability._hill decides whether a state has odd harmonics only (the halved Hill problem)
    # from the largest |c_k| of all and of the even k: compiled and NumPy agree to a few ulps,
    # and on the decision for states with odd harmonics, with even ones, and with even ones
    # near the 1e-12 threshold (1e-10 and 1e-14 of the largest)
    from fracpipe.hb import compiled
    rng = np.random.default_rng(5)
    for N, H in ((1, 1), (1, 5), (2, 2), (2, 9), (3, 7)):
        for t in range(60):
            X = rng.normal(size=(N, 2 * H + 1)) * 10.0 ** rng.integers(-6, 3, size=(N, 2 * H + 1))
            if t % 2:                                             # odd harmonics only
                X[:, 0] = 0.0
                X[:, 2:H + 1:2] = 0.0
                X[:, H + 2::2] = 0.0
                X[:, 0] = np.abs(X).max() * (0.0, 1e-10, 1e-14)[t % 3]
            c0 = np.max(np.abs(X[:, 0]))
            ck = np.hypot(X[:, 1:H + 1], X[:, H + 1:])
            top = max(c0, np.max(ck))
            even = max(c0, np.max(ck[:, 1::2])) if H >= 2 else c0
            a, b = compiled.harmonic_parity(X.ravel().copy(), N, H)
            assert abs(a - top) <= 4e-16 * top and abs(b - even) <= 4e-16 * max(even, 1e-300)
            assert (b <= 1e-12 * a) == (even <= 1e-12 * top)
    x = np.ones(2 * 5)
    x[3] = np.nan
    assert np.isnan(compiled.harmonic_parity(x, 2, 2)).all()


def test_statistics_on_a_grid_and_checks_at_exact_detunings_do_not_depend_on_the_steps():
    # compare.on_grid, peak_of and check_by_simulation solve their states at the given detunings:
    # two continuations with different steps give the same states (to the Newton tolerance), the
    # crossings of the bistable band in the branch's order, each an exact HB state there
    from fracpipe import compare
    m = Model(Params(alpha=0.3, u=2.0), n_modes=1)
    w = float(m.omega[0])
    grid = np.array([-0.3, 0.12, 0.16, 0.2])                # folds at 0.106 and 0.173
    got, pk = [], []
    for ds_max in (1 / 20, 1 / 60):
        c = primary(m).frequency_response(150.0, (-0.4, 0.25), method="hb", ds_max=ds_max)
        g = compare.on_grid(c, grid)
        got.append((g.x, g.a, g.stable))
        pk.append(compare.peak_of(c)[:2])
    (x0, a0, s0), (x1, a1, s1) = got
    assert np.array_equal(x0, x1) and np.array_equal(s0, s1)
    assert np.max(np.abs(a0 - a1) / a0) < 1e-8
    assert [int(np.sum(x0 == s)) for s in grid] == [1, 3, 3, 1]        # three states in the band
    assert list(s0[x0 == 0.12]) == [True, False, True]
    for s, a in zip(x0, a0):
        ref = hb.solve(m, 150.0, w + s, guess=a)
        assert ref.amplitude(1, 1) == pytest.approx(a, rel=1e-8)
    assert pk[0][0] == pytest.approx(pk[1][0], abs=1e-7) and pk[0][1] == pytest.approx(pk[1][1], rel=1e-10)
    assert pk[0][1] >= c.a.max()
    # a pair (sigma, crossing) checks that crossing only, at exactly that detuning
    (row,) = compare.check_by_simulation(c, [(0.12, 1)], settle_periods=60, steps_per_period=128)
    assert row.x == 0.12 and not row.stable and row.a == pytest.approx(a0[x0 == 0.12][1], rel=1e-8)
    assert row.confirmed                                             # the saddle is left
    with pytest.raises(ValueError, match="crossing 3"):
        compare.check_by_simulation(c, [(0.12, 3)])
    with pytest.raises(ValueError, match="harmonic-balance curve"):
        compare.on_grid(primary(m).frequency_response(150.0, (-0.4, 0.25)), grid)


_SV = sys.modules["fracpipe.hb.solve"]                  # the module (hb.solve is the function)
_H_SCAN = 11                                             # the first H of a period-3 scan


def _scan_every_start(m, F, W, a0, n_phases):
    """The period-3 scan of ``hb.solve(..., guess=a0)`` at H = 11 written out: the starts (the
    linear response with a0 at each phase on the Ω/3 harmonic of mode 1) and the state each
    start reaches when taken through the whole raise of H on its own (no merging)."""
    lin = hb.HBSystem(m, 3, _H_SCAN)
    c_lin = lin.complex_harmonics(lin.linear_solution(W, F))
    starts, every = [], []
    for ph in np.linspace(0.0, 2.0 * np.pi, n_phases, endpoint=False):
        c = c_lin.copy()
        c[1, 0] = a0 * np.exp(-1j * ph)
        starts.append(c)
        try:
            every.append(_SV._solve_adaptive(m, F, W, 3, c, _H_SCAN, True, 1e-10, _SV.HARMONIC_TOL))
        except _SV.ConvergenceError:
            pass
    return starts, every


@pytest.mark.parametrize("alpha, a0, sigma", [(0.5, 8.0, 2.0), (0.5, 3.0, 2.0), (0.3, 1.0, 4.0),
                                              (0.5, 0.5, -1.0)])
def test_a_scan_of_phases_gives_the_state_every_start_taken_to_the_end_gives(alpha, a0, sigma):
    """The phases of a guess whose Newton answers agree at the first H go on as one
    (solve._converged_at): the state is the one that the scan gives when every start is taken
    through the raise of H and the nearest to the guess is kept, to Newton's tolerance; the
    starts dropped are those that reach an answer already found.  Among states equally near
    (the time-shifted copies of one subharmonic state) the first in the order of the phases
    is returned, not the one that rounding happens to put nearest; an answer that is such a
    copy of one already found goes on as that one."""
    sv, H = _SV, _H_SCAN
    m = Model(Params(u=3.0, alpha=alpha), n_modes=2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sb = subharmonic(Model(Params(u=3.0, alpha=alpha), n_modes=1), 1, Lambda=1.0)
        F, W = float(sb.force(sigma)), float(sb.Omega(sigma))
    starts, every = _scan_every_start(m, F, W, a0, 8)
    # the nearest to a0; the three time-shifted copies of a subharmonic state have one
    # amplitude to rounding, and the first of them in the order of the phases is returned
    d = np.array([abs(s.amplitude(1, 1) - a0) for s in every])
    near = [s for s, di in zip(every, d) if di <= d.min() + 1e-9 * max(a0, max(s.amplitude(1, 1) for s in every))]
    ref = near[0]
    if (alpha, a0) == (0.5, 8.0):
        phases = {round(float(np.angle(s.harmonics[1, 0])), 6) for s in near}
        assert len(phases) >= 2                          # copies tie here: the rule is exercised
    got = hb.solve(m, F, W, period=3, guess=a0, n_phases=8)
    kept, _ = sv._converged_at(m, F, W, 3, starts, H, 1e-10)
    assert 1 <= len(kept) <= len(every)
    assert got.n_harmonics == ref.n_harmonics
    assert np.max(np.abs(got.harmonics - ref.harmonics)) <= 1e-8 * np.max(np.abs(ref.harmonics))
    # every answer of the full scan is one of those kept or a time-shifted copy of one (shifted
    # by m forcing periods: harmonic k of the base frequency Omega/3 turned by e^{2 pi i k m/3}),
    # to the same tolerance
    finals = [sv._solve_adaptive(m, F, W, 3, c0, H, True, 1e-10, sv.HARMONIC_TOL, first)
              for c0, first in kept]

    def gap(s, f, shift):
        n = min(s.n_harmonics, f.n_harmonics) + 1
        turn = np.exp(2j * np.pi * shift * np.arange(n) / 3)[:, None]
        return np.max(np.abs(s.harmonics[:n] - f.harmonics[:n] * turn))

    shifts = []
    for s in every:
        g, shift = min((gap(s, f, k), k) for f in finals for k in range(3))
        assert g <= 1e-6 * max(1.0, np.max(np.abs(s.harmonics)))
        shifts.append(shift)
    if (alpha, a0) == (0.5, 8.0):
        assert any(shifts)                               # copies were reached here, and kept once


def test_equally_near_copies_of_a_subharmonic_state_are_decided_by_the_phases():
    """The hb chapter's switch onto its 1:3 branch (u = 3, alpha = 0.5, two modes): of the
    twelve phases, the upper state's three time-shifted copies are reached, their amplitudes
    equal to 1e-15; rounding puts a later copy nearest the guess, and a rule that took the
    nearest would return whichever copy rounding favours (it did: the chapter's time
    integration from the branch moved in its 5th digit between a CI run and a local one).
    The first copy in the order of the phases is returned."""
    m = Model(Params(u=3.0, alpha=0.5), n_modes=2)
    F, W, a0 = -34138.87582724938, 12.017433891620836, 6.296979859150314
    _, every = _scan_every_start(m, F, W, a0, 12)
    a = np.array([s.amplitude(1, 1) for s in every])
    upper = [s for s in every if abs(s.amplitude(1, 1) - a.max()) <= 1e-12 * a.max()]
    phases = [float(np.angle(s.harmonics[1, 0])) for s in upper]
    assert len(upper) >= 3 and len({round(p, 6) for p in phases}) == 3   # the three copies
    got = hb.solve(m, F, W, period=3, guess=a0, n_phases=12)
    assert got.amplitude(1, 1) == pytest.approx(a.max(), rel=1e-12)
    assert np.angle(got.harmonics[1, 0]) == pytest.approx(phases[0], abs=1e-6)


def test_a_branch_traced_without_verdicts_gives_the_same_certified_grid_states():
    # frequency_response(..., method="hb", stability=False): no Floquet analysis along the
    # way, every point undetermined; compare.on_grid then certifies the states at the grid
    # values itself (hb.grid_states), with the verdicts of the branch traced with them
    from fracpipe import compare
    pr = primary(Model(Params(alpha=0.3), n_modes=2), 1)
    grid = np.linspace(-0.4, 0.25, 27)
    c1 = pr.frequency_response(150.0, (-0.4, 0.25), method="hb", ds_max=1 / 20)
    c0 = pr.frequency_response(150.0, (-0.4, 0.25), method="hb", ds_max=1 / 20, stability=False)
    assert c0.source.verdicts is False and c1.source.verdicts is True
    assert c0.undetermined.all() and not c0.stable.any()
    assert c1.stable.sum() > len(c1.x) // 2 and not c1.undetermined[1:-1].all()
    assert np.array_equal(c0.x, c1.x) and np.array_equal(c0.a, c1.a)      # the same steps
    assert not any("floquet" in s.__dict__ for s in c0.source.states)
    g1, g0 = compare.on_grid(c1, grid), compare.on_grid(c0, grid)
    assert len(g0.x) > len(grid)                                           # three crossings in the band
    assert np.array_equal(g0.x, g1.x) and np.array_equal(g0.a, g1.a)
    assert np.array_equal(g0.stable, g1.stable) and 0 < g0.stable.sum() < len(g0.x)
    per_value = hb.grid_states(c0.source, [float(pr.Omega(s)) for s in grid])
    assert all(st is not None and st.stable is not None for here in per_value for st in here)
    with pytest.raises(ValueError, match="stability"):
        pr.frequency_response(150.0, (-0.4, 0.25), method="hb", stability="no")
