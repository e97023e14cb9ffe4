"""The fast Caputo integrator (fracpipe.simulate.cq, integrate(method="cq")): accuracy and consistency."""
import numpy as np
import pymittagleffler as pml
import pytest
from scipy.integrate import solve_ivp

from fracpipe import Model, Params
from fracpipe.simulate.cq import SumOfExponentials, bdf2_weights, relaxation, starting_weights
from fracpipe.simulate import integrate, steady_response


def _order(Ns, errs):
    return -np.polyfit(np.log2(Ns), np.log2(errs), 1)[0]


@pytest.mark.parametrize("alpha", [0.3, 0.5, 0.8])
def test_mittag_leffler_order(alpha):
    # D^a y = -y, y(0) = 1 on [0, 1]: y = E_a(-t^a), every N = 2^10 ... 2^16.
    # At alpha = 0.3 the error is A h^2 + B h^(2+alpha) with B/A ~ -4 (a least-squares fit of
    # the seven errors has 1 % residual), so the local order rises 1.79 -> 1.98 and the fitted
    # order over the whole range is 1.88: the 1.9 is met from 2^12 on, not from 2^10.
    Ns = [2**k for k in range(10, 17)]
    exact = float(np.real(pml.mittag_leffler(-1.0, alpha, 1.0)))
    errs = np.array([abs(relaxation(alpha, 1.0, 1.0, N)[-1] - exact) for N in Ns])
    local = np.log2(errs[:-1] / errs[1:])
    assert _order(Ns, errs) >= (1.88 if alpha == 0.3 else 1.98)
    assert _order(Ns[2:], errs[2:]) >= 1.9
    assert np.all(np.diff(local) > -0.05) and local[-1] >= 1.95  # approaching 2 from below, no round-off floor
    assert errs[-1] < 2e-11


@pytest.mark.parametrize("alpha", [0.1, 0.3, 0.5, 0.8, 0.99])
def test_sum_of_exponentials_reproduces_the_far_weights(alpha):
    n, b0 = 2**20, 64
    w = bdf2_weights(alpha, n + 1)
    soe = SumOfExponentials.build(alpha, b0, n)
    d = np.unique(np.geomspace(b0, n, 300).astype(int))
    # the reference weights themselves carry 2e-11 - 5e-11 relative round-off at d ~ 1e6 (a cumulative product)
    np.testing.assert_allclose(soe.weights(d), w[d], rtol=1e-10)
    np.testing.assert_allclose(soe.weights(d[d < 5000]), w[d[d < 5000]], rtol=1e-12)
    assert soe.s.size < 180


def test_soe_and_fft_memory_agree():
    m = Model(Params(alpha=0.4), n_modes=2)
    kw = dict(F=40.0, Omega=np.array([6.6, 7.0]), y0=[0.2, 0.01])
    a = integrate(m, 100.0, 0.004, memory="soe", **kw).y
    b = integrate(m, 100.0, 0.004, memory="fft", **kw).y
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * np.abs(b).max())
    assert np.abs(a - b).max() > 0  # two different evaluations, not one code path
    ra, rb = relaxation(0.3, 2.0, 5.0, 5000, memory="soe"), relaxation(0.3, 2.0, 5.0, 5000, memory="fft")
    np.testing.assert_allclose(ra, rb, rtol=0, atol=3e-12)
    with pytest.raises(ValueError, match="memory"):
        relaxation(0.3, 1.0, 1.0, 100, memory="direct")


def test_bdf2_weights_generating_function():
    # sum_k w_k z^k = (3/2 - 2 z + z^2/2)^alpha at a point inside the unit disc
    a, z = 0.37, 0.3
    w = bdf2_weights(a, 200)
    assert np.sum(w * z ** np.arange(200)) == pytest.approx((1.5 - 2 * z + 0.5 * z * z) ** a, rel=1e-13)


def test_starting_weights_make_the_rule_exact():
    a, n = 0.4, 300
    g = np.array([0.4, 0.8, 1.0])
    w = bdf2_weights(a, n)
    W = starting_weights(a, n, g, w)
    from scipy.special import gamma
    k = np.arange(n, dtype=float)
    for gi in g:
        approx = np.convolve(w, k**gi)[:n] + W @ (np.arange(1, len(g) + 1) ** gi)
        exact = gamma(gi + 1) / gamma(gi + 1 - a) * k ** (gi - a)
        np.testing.assert_allclose(approx[1:], exact[1:], rtol=1e-9, atol=1e-9)


def test_alpha_one_against_solve_ivp_duffing():
    m = Model(Params(alpha=1.0), n_modes=1)
    c1, c2, c3 = m.c1[0], m.c2[0], m.c3[0]
    f = m.force_shape[0] * 50.0
    W, T = 7.0, 20.0
    ref = solve_ivp(lambda t, z: [z[1], f * np.cos(W * t) - c1 * z[0] - c2 * z[0] ** 3 - c3 * z[1]],
                    (0, T), [0.5, 0.0], rtol=1e-12, atol=1e-13, method="DOP853").y[0, -1]
    errs = [abs(integrate(m, T, T / n, F=50.0, Omega=W, y0=[0.5]).y[-1, 0, 0] - ref) for n in (2**12, 2**13, 2**14)]
    assert errs[-1] < 5e-5
    assert errs[0] / errs[1] == pytest.approx(4, rel=0.1) and errs[1] / errs[2] == pytest.approx(4, rel=0.1)


def test_two_mode_fractional_self_convergence_and_gl_agreement():
    m = Model(Params(alpha=0.5), n_modes=2)
    ys = [integrate(m, 20.0, 20.0 / n, F=100.0, Omega=6.8, y0=[0.3, 0.0]).y[-1, 0] for n in (2**12, 2**13, 2**14)]
    d1, d2 = np.abs(ys[0] - ys[1]).max(), np.abs(ys[1] - ys[2]).max()
    assert d1 / d2 == pytest.approx(4, rel=0.15)
    gl = integrate(m, 20.0, 20.0 / 2**14, method="gl", F=100.0, Omega=6.8, y0=[0.3, 0.0]).y[-1, 0]
    np.testing.assert_allclose(gl, ys[-1], atol=2e-3)


def test_gl_converges_at_second_order_on_coupled_modes_and_batches():
    # the compiled reference integrator: two modes with the gyroscopic coupling and the cubic,
    # a batch of two forcings; its error against a fine CQ run falls fourfold per halving,
    # and each batch member equals its own run
    m = Model(Params(alpha=0.4, u=2.5), n_modes=2, supports="clamped-pinned")
    F, W, T = np.array([80.0, 20.0]), np.array([6.0, 9.0]), 8.0
    y0, v0 = [[0.3, -0.05], [0.1, 0.02]], [[0.0, 0.4], [-0.3, 0.0]]
    ref = integrate(m, T, T / 2**15, F=F, Omega=W, y0=y0, v0=v0).y[-1]
    runs = [integrate(m, T, T / n, method="gl", F=F, Omega=W, y0=y0, v0=v0).y[-1]
            for n in (2**10, 2**11, 2**12)]
    errs = [np.abs(y - ref).max() for y in runs]
    assert errs[-1] < 1e-3
    assert errs[0] / errs[1] == pytest.approx(4, rel=0.25) and errs[1] / errs[2] == pytest.approx(4, rel=0.25)
    for b in range(2):
        one = integrate(m, T, T / 2**12, method="gl", F=F[b], Omega=W[b], y0=[y0[b]], v0=[v0[b]]).y[-1, 0]
        np.testing.assert_allclose(runs[-1][b], one, rtol=1e-12, atol=1e-14)


def test_a_periodic_history_start_removes_the_memory_transient():
    # started on an HB state with its own past (the Liouville-Weyl start, history=), the run's
    # first ten periods carry no memory transient: they are off the HB amplitude by the
    # discretisation only (second order in the step), where a Caputo start from the same state
    # (the past at rest) is off by an h-independent 0.27 %; later both reach the same discrete
    # steady state; the FFT far memory gives the same run
    from fracpipe import hb
    from fracpipe.simulate.steady import harmonic
    m = Model(Params(alpha=0.5), n_modes=1)
    st = hb.solve(m, 100.0, float(m.omega[0]) + 0.05)
    y0, v0 = st.initial_state()
    T, a_hb, past = 2 * np.pi / st.Omega, st.amplitude(1, 1), (st.Omega / st.period, st.harmonics)

    def run(spp, periods, **kw):
        sol = integrate(m, periods * T, T / spp, F=100.0, Omega=st.Omega, y0=[y0], v0=[v0], **kw)
        first = harmonic(sol.t[:10 * spp], sol.y[:10 * spp, 0, 0], st.Omega)
        last = harmonic(sol.t[-10 * spp - 1:-1], sol.y[-10 * spp - 1:-1, 0, 0], st.Omega)
        return abs(first) / a_hb - 1, abs(last) / a_hb - 1, sol.y[:, 0, 0]

    e128, _, _ = run(128, 10, history=past)
    e256, end_h, y_h = run(256, 300, history=past)
    rest, end_r, _ = run(256, 300)
    assert abs(e256) < 1e-4 and abs(e128 / e256) > 3.0
    assert abs(rest) > 20 * abs(e256) and abs(rest) > 2e-3
    assert abs(end_h - end_r) < 1e-5 * (1 + abs(end_r))
    y_fft = run(256, 300, history=past, memory="fft")[2]
    np.testing.assert_allclose(y_fft, y_h, rtol=0, atol=1e-9 * np.max(np.abs(y_h)))
    for bad in ((0.0, st.harmonics), (st.Omega, st.harmonics[:, :0]), "past", (st.Omega, [[np.nan]])):
        with pytest.raises(ValueError, match="history"):
            integrate(m, T, T / 64, F=100.0, Omega=st.Omega, history=bad)


def test_batch_equals_individual_runs():
    m = Model(Params(alpha=0.6), n_modes=2)
    W = np.array([6.5, 6.9, 7.3])
    batch = integrate(m, 10.0, 0.005, F=30.0, Omega=W).y[-1]
    for i, w in enumerate(W):
        single = integrate(m, 10.0, 0.005, F=30.0, Omega=w).y[-1, 0]
        np.testing.assert_allclose(batch[i], single, rtol=1e-12, atol=1e-14)


def test_steady_state_cq_matches_gl_reference():
    m = Model(Params(alpha=0.5), n_modes=1)
    a_gl = steady_response(m, 10.0, 6.93, method="gl").amplitude[0, 0]
    a_cq = steady_response(m, 10.0, 6.93, method="cq").amplitude[0, 0]
    assert a_cq == pytest.approx(a_gl, rel=5e-3)


def test_energy_balance_free_undamped():
    # eta_bar = 0: no damping; the trapezoidal rule conserves the energy of the linear oscillator
    m = Model(Params(eta_bar=0.0, chi=0.0), n_modes=1)
    sol = integrate(m, 50.0, 0.01, y0=[1.0])
    y = sol.y[:, 0, 0]
    assert np.max(np.abs(y)) == pytest.approx(1.0, rel=1e-6)


def test_gyroscopic_primary_agrees_with_two_mode_simulation():
    # the derived analysis on the gyroscopic normal mode vs the full 2-mode Galerkin system
    from fracpipe import primary
    from fracpipe.simulate import sweep
    m2 = Model(Params(alpha=0.5), n_modes=2)
    pg = primary(m2, 1, convention="gyroscopic")
    s_pk, a_pk = pg.peak(10.0)
    sig = s_pk + np.array([-0.02, 0.0, 0.02])
    runs = sweep(m2, 10.0, float(m2.omega[0]) + sig, settle_periods=300, measure_periods=20)
    a_sim = np.array([r.amplitude[0, 0] for r in runs])
    a_mms = np.array([pg.amplitudes(s, 10.0)[0] for s in sig])
    np.testing.assert_allclose(a_mms, a_sim, rtol=0.02)
    assert np.argmax(a_sim) == 1  # the simulated peak sits where the gyroscopic analysis puts it
    # the paper's ordering misplaces it by the gyroscopic frequency shift
    pd = primary(m2, 1, convention="derived")
    assert abs(pd.peak(10.0)[0] - s_pk) > 0.1
    # and on one mode the two coincide
    m1 = Model(Params(alpha=0.5), n_modes=1)
    assert primary(m1, 1, convention="gyroscopic").peak(10.0) == pytest.approx(primary(m1, 1, convention="derived").peak(10.0))
