"""Primary resonance: closed forms, folds, stability, conventions, time integration."""
import numpy as np
import pytest

from fracpipe import Model, Params, primary
from fracpipe.simulate import steady_response


def make(conv="paper", n_modes=2, mode=1, **kw):
    return primary(Model(Params(**kw), n_modes=n_modes), mode=mode, convention=conv)


def test_linear_limit_is_lorentzian_like():
    # chi = 0 removes the cubic term: a = f_e / sqrt((omega sigma - kappa)^2 + mu^2)
    pr = make(chi=0.0, alpha=0.4)
    m = pr.model
    w = np.sqrt(m.c1[0])
    c3 = m.c3[0]
    kappa = 0.5 * c3 * w**0.4 * np.cos(0.2 * np.pi)
    mu = 0.5 * c3 * w**0.4 * np.sin(0.2 * np.pi)
    F = 7.0
    f = 0.005 * np.sqrt(2) * np.sin(np.pi * 0.5) * F
    for sigma in (-0.3, 0.0, 0.05, 0.4):
        (a,) = pr.amplitudes(sigma, F)
        assert a == pytest.approx(f / np.hypot(w * sigma - kappa, mu), rel=1e-12)
    s_pk, a_pk = pr.peak(F)
    assert a_pk == pytest.approx(f / mu, rel=1e-12)
    assert s_pk == pytest.approx(kappa / w, rel=1e-12)


def test_alpha_one_is_viscous_duffing():
    # alpha = 1: (i omega) c3 -> kappa = 0, mu = c3 omega / 2: the viscously damped Duffing form
    pr = make(alpha=1.0)
    m = pr.model
    w = np.sqrt(m.c1[0])
    assert pr.kappa == pytest.approx(0.0, abs=1e-15)
    assert pr.mu == pytest.approx(0.5 * m.c3[0] * w, rel=1e-13)
    F, sigma = 30.0, 0.02
    f = 0.005 * np.sqrt(2) * F
    k = 3 * m.c2[0] / 8
    for a in pr.amplitudes(sigma, F):
        assert (w * sigma * a - k * a**3) ** 2 + (0.5 * m.c3[0] * w * a) ** 2 == pytest.approx(f**2, rel=1e-10)


def test_derived_is_paper_at_half_force():
    pp, pd = make("paper", alpha=0.3), make("derived", alpha=0.3)
    for sigma, F in ((0.1, 55.0), (0.0, 10.0), (0.2, 80.0)):
        np.testing.assert_allclose(pd.amplitudes(sigma, 2 * F), pp.amplitudes(sigma, F), rtol=1e-10)
    np.testing.assert_allclose(pd.force_folds(0.1), 2 * pp.force_folds(0.1), rtol=1e-12)


def test_root_counts():
    pr = make(alpha=0.3)
    assert len(pr.amplitudes(0.1, 30.0)) == 1   # below the lower fold
    assert len(pr.amplitudes(0.1, 55.0)) == 3   # between the folds
    assert len(pr.amplitudes(0.1, 80.0)) == 1   # above the upper fold
    assert len(make(alpha=1.0).amplitudes(0.1, 55.0)) == 1  # strongly damped: no fold
    assert pr.amplitudes(0.1, 0.0).tolist() == [0.0]


def test_fig8_fold_forces_within_5_percent_of_the_paper():
    F = make(alpha=0.3).force_folds(0.1)
    assert F.size == 2
    assert F[0] == pytest.approx(48.0, rel=0.05)
    assert F[1] == pytest.approx(67.0, rel=0.05)
    assert make(alpha=0.5).force_folds(0.1).size == 0


def test_force_folds_match_dense_sampling():
    pr = make(alpha=0.3)
    Fs = np.linspace(1.0, 100.0, 20001)
    count = pr.branches(0.1, Fs, name="F").count
    edges = Fs[np.flatnonzero(np.diff(count) != 0)]
    np.testing.assert_allclose(edges, pr.force_folds(0.1), atol=2 * (Fs[1] - Fs[0]))


def test_frequency_folds_match_dense_sampling():
    pr = make(alpha=0.3)
    F = 100.0
    s = np.linspace(0.0, 0.4, 40001)
    count = pr.branches(s, F).count
    edges = s[np.flatnonzero(np.diff(count) != 0)]
    fs, fa = pr.frequency_folds(F)
    np.testing.assert_allclose(edges, fs, atol=2 * (s[1] - s[0]))
    for sig, a in zip(fs, fa):
        assert pr.force_of(a, sig) == pytest.approx(F, rel=1e-9)


def test_middle_branch_unstable_and_outer_stable():
    pr = make(alpha=0.3)
    b = pr.branches(0.1, np.array([55.0, 60.0]), name="F")
    assert b.count.tolist() == [3, 3]
    assert b.stable[:, 0].all() and b.stable[:, 2].all() and not b.stable[:, 1].any()
    # Jacobian eigenvalues agree with the determinant criterion
    for a, st in zip(b.a[0], b.stable[0]):
        ev = pr.eigenvalues(a, 0.1)
        assert (np.max(ev.real) < 0) == st


def test_peak_and_backbone():
    pr = make(alpha=0.5)
    cur = pr.frequency_response(10.0, (-0.2, 0.3), n=4001)
    s_pk, a_pk = pr.peak(10.0)
    assert cur.peak[1] == pytest.approx(a_pk, rel=1e-9)
    assert cur.peak[0] == pytest.approx(s_pk, abs=1e-6)
    assert pr.backbone(a_pk) == pytest.approx(s_pk)


def test_response_vs_beta_rebuilds_model():
    pr = make(alpha=0.5)
    b = pr.response_vs("beta", [0.3, 0.7], 0.1, 10.0)
    direct = make(alpha=0.5, beta=0.3).amplitudes(0.1, 10.0)
    np.testing.assert_allclose(b.a[0, : len(direct)], direct)
    assert b.a[1, 0] == pytest.approx(pr.amplitudes(0.1, 10.0)[0])


def test_invalid_inputs():
    with pytest.raises(ValueError, match="u_cr1 = 3.29"):
        make(u=3.5)
    with pytest.raises(ValueError, match="mode 2 is not excited: xi0=0.5 is a node"):
        make(mode=2, xi0=0.5)
    with pytest.raises(ValueError, match=r"mode=3 is outside the valid range: an integer in \[1, 2\]"):
        make(mode=3)
    with pytest.raises(ValueError, match="convention"):
        make(conv="printed")
    pr = make()
    with pytest.raises(ValueError, match=r"F=-1.0 is outside the valid range \[0, "):
        pr.amplitudes(0.1, -1.0)
    with pytest.raises(ValueError, match="sigma=nan must be a finite number"):
        pr.amplitudes(np.nan, 1.0)
    with pytest.raises(ValueError, match="F_max=inf must be a finite number"):
        pr.force_response(0.1, np.inf)


def test_mode_two_primary_at_quarter_span():
    pr = make(mode=2, xi0=0.25, alpha=0.5)
    m = pr.model
    assert pr.omega == pytest.approx(np.sqrt(m.c1[1]))
    s_pk, a_pk = pr.peak(10.0)
    assert a_pk == pytest.approx(0.005 * np.sqrt(2) * 10 / pr.mu)


@pytest.mark.parametrize("alpha, F, sigma", [(0.5, 10.0, "peak"), (0.5, 100.0, 0.0), (0.3, 100.0, -0.2)])
def test_derived_convention_against_time_integration(alpha, F, sigma):
    m1 = Model(Params(alpha=alpha), n_modes=1)
    pd = primary(m1, convention="derived")
    if sigma == "peak":
        sigma = pd.peak(F)[0]
    ss = steady_response(m1, F, pd.omega + sigma, settle_periods=300, measure_periods=20, steps_per_period=128,
                         method="gl")  # the independent Grünwald-Letnikov reference
    a_sim = ss.amplitude[0, 0]
    assert ss.drift[0, 0] < 1e-3
    (a_mms,) = pd.amplitudes(sigma, F)
    assert a_mms == pytest.approx(a_sim, rel=0.05)
    # and the printed convention is measurably wrong there
    (a_paper,) = primary(m1, convention="paper").amplitudes(sigma, F)
    assert abs(a_paper / a_sim - 1) > 0.5
