"""One resonance, three methods behind one call, with the same columns.

References: harmonic balance (hb.solve) for the states that time integration reaches; the
multiple-scales curves for the columns.
"""
import subprocess
import sys
import warnings

import numpy as np
import pytest

from fracpipe import Model, Params, hb, primary, subharmonic, superharmonic
from fracpipe.resonances import RESONANCES, resonance

M2 = Model(Params(alpha=0.3), n_modes=2)


@pytest.fixture(scope="module")
def three():
    pr = primary(M2)
    return {m: pr.frequency_response(150.0, (-0.4, 0.25), method=m, **({"n": 7} if m == "simulate" else {}))
            for m in ("mms", "hb", "simulate")}


def test_one_call_three_methods_same_columns(three):
    heads = {m: c.to_csv().splitlines()[0] for m, c in three.items()}
    assert len(set(heads.values())) == 1 and heads["mms"] == "sigma,a,stable,point"
    for c in three.values():
        assert c.name == "sigma" and c.a_name == "a" and c.x.size > 5
    # HB and the simulation carry the other harmonics and modes as extra columns
    assert {"a1_1", "a2_1", "a1_3"} <= set(three["hb"].extra)
    assert {"a1_1", "a2_1"} <= set(three["simulate"].extra)
    np.testing.assert_allclose(three["hb"].extra["a1_1"], three["hb"].a)
    assert three["hb"].to_csv(extra=True).splitlines()[0].startswith("sigma,a,stable,point,a1_0,")


def test_simulated_states_agree_with_harmonic_balance(three):
    sim = three["simulate"]
    pr = primary(M2)
    settled = np.flatnonzero(sim.stable)
    assert settled.size >= 6
    for i in settled:
        st = hb.solve(M2, 150.0, float(pr.Omega(sim.x[i])), guess=float(sim.a[i]))
        assert st.stable is True
        assert sim.a[i] == pytest.approx(st.amplitude(1, 1), rel=5e-3)
    # both branches of the hysteresis are reached: two states at one detuning
    xs, counts = np.unique(np.round(sim.x, 9), return_counts=True)
    assert counts.max() == 2
    # and the exact curve has both there as stable states
    at = hb.states_at(three["hb"].source, float(pr.Omega(xs[np.argmax(counts)])))
    assert sum(s.stable is True for s in at) == 2


@pytest.mark.parametrize("make", [superharmonic, subharmonic])
def test_secondary_resonances_same_columns_for_mms_and_hb(make):
    m = Model(Params(u=3.0, alpha=0.5), n_modes=2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fixed_L = make(m, Lambda=1.0)
        s_ref = fixed_L.peak()[0] if make is superharmonic else fixed_L.existence_sigma()[0] + 1.0
        F = float(fixed_L.force(s_ref))
        res = make(m, F=F)
        window = (s_ref - 0.4, s_ref + 0.4) if make is superharmonic else (s_ref - 1.5, s_ref + 2.0)
        c_mms = res.frequency_response(window)
        c_hb = res.frequency_response(window, method="hb")
    assert c_mms.to_csv().splitlines()[0] == c_hb.to_csv().splitlines()[0] == "sigma,a,stable,point"
    assert c_hb.x.size > 10 and c_mms.x.size > 10
    r = resonance(make.__name__)
    assert res.resonance is r
    k = r.harmonic
    np.testing.assert_allclose(c_hb.extra[f"a1_{k}"], c_hb.a)
    # the two methods describe one response: the superharmonic peaks within 10 %, the
    # subharmonic existence bounds (the fold of the exact branch) within 0.05 of each other
    if make is superharmonic:
        assert c_hb.a.max() == pytest.approx(c_mms.a.max(), rel=0.1)
    else:
        assert c_hb.folds_x.size == 1
        assert c_hb.folds_x[0] == pytest.approx(res.existence_sigma()[0], abs=0.05)


def test_the_convention_and_a_fixed_Lambda_belong_to_the_multiple_scales():
    with pytest.raises(ValueError, match="multiple-scales analysis only"):
        primary(M2, convention="paper").frequency_response(150.0, (-0.4, 0.25), method="hb")
    primary(M2, convention="gyroscopic").frequency_response(150.0, (-0.4, -0.3), method="hb")   # the default
    with pytest.raises(ValueError, match="force held fixed"):
        superharmonic(M2, Lambda=1.0).frequency_response((-0.5, 0.5), method="simulate")
    with pytest.raises(ValueError, match="method"):
        primary(M2).frequency_response(150.0, (-0.4, 0.25), method="exact")
    with pytest.raises(ValueError, match="not an option"):
        primary(M2).frequency_response(150.0, (-0.4, 0.25), method="hb", settle_periods=3)
    with pytest.raises(ValueError, match="n is not used"):
        primary(M2).frequency_response(150.0, (-0.4, 0.25), 7, method="hb")
    # a measuring window of the 1:3 subharmonic is whole periods of its response, before any run
    # (it named an inner "order=0.333" that the call never had)
    sb = subharmonic(Model(Params(u=3.0, alpha=0.5), n_modes=2), F=2000.0)
    for call in (lambda: sb.frequency_response((2.0, 3.0), method="simulate", measure_periods=5),
                 lambda: sb.force_response(2.0, 3000.0, method="simulate", measure_periods=10)):
        with pytest.raises(ValueError, match="measure_periods=(5|10) must be a multiple of 3 for the subharmonic"):
            call()


def test_factories_take_keywords_after_mode():
    # the trap of the old signatures: subharmonic(m, 1, "paper") passed "paper" as Lambda
    for make in (primary, superharmonic, subharmonic):
        with pytest.raises(TypeError):
            make(M2, 1, "paper")
    assert subharmonic(M2, 1, convention="paper").convention.name == "paper"
    with pytest.raises(TypeError):
        primary(M2, 1, _check=False)


def test_the_table_is_what_every_method_reads():
    w = float(M2.omega[0])
    for name, r in RESONANCES.items():
        s = np.array([-0.3, 0.0, 0.4])
        np.testing.assert_allclose(r.sigma(r.Omega(s, w), w), s, atol=1e-12)
        assert hb.KINDS[name][:2] == (r.period, r.harmonic)
    assert RESONANCES["primary"].Omega(0.1, w) == w + 0.1
    assert RESONANCES["superharmonic"].Omega(0.1, w) == (w + 0.1) / 3
    assert RESONANCES["subharmonic"].Omega(0.1, w) == 3 * w + 0.1
    assert [r.label for r in RESONANCES.values()] == ["1:1", "3:1", "1:3"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for make in (primary, superharmonic, subharmonic):
            res = make(M2)
            assert res.Omega(0.2) == res.resonance.Omega(0.2, float(M2.omega[0]))


def test_the_command_line_takes_the_three_methods(tmp_path):
    heads = {}
    for meth in ("hb", "simulate"):
        out = tmp_path / f"{meth}.csv"
        r = subprocess.run([sys.executable, "-m", "fracpipe", "curve", "primary", "--method", meth, "--from", "-0.3",
                            "--to", "-0.2", "--n", "3", "--alpha", "0.5", "--csv", str(out)],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        heads[meth] = [ln for ln in out.read_text().splitlines() if not ln.startswith("#")][0]
    assert heads["hb"] == heads["simulate"] == "sigma,a,stable,point"
    r = subprocess.run([sys.executable, "-m", "fracpipe", "curve", "primary", "--method", "hb", "--convention",
                        "paper"], capture_output=True, text=True)
    assert r.returncode == 2 and "mms only" in r.stderr


def test_compare_helpers():
    from fracpipe import Branches, ResponseCurve, compare
    c = ResponseCurve(x=np.array([0.0, 1.0, 2.0]), a=np.array([1.0, 2.0, 4.0]), stable=np.array([True, False, True]))
    b = Branches(x=c.x, a=np.array([[1.1, 3.0], [1.0, 2.2], [np.nan, np.nan]]),
                 stable=np.array([[True, False], [True, False], [False, False]]))
    np.testing.assert_allclose(compare.error_along(c, b), [0.1, 0.1, np.nan])
    with pytest.raises(ValueError, match="abscissae"):
        compare.error_along(c, Branches(x=c.x[:2], a=b.a[:2], stable=b.stable[:2]))
    with pytest.raises(ValueError, match="harmonic-balance curve"):
        compare.check_by_simulation(c, [0.0])
    # a superharmonic HB curve: the resonant component is 3 Omega (from the curve's resonance)
    m = Model(Params(u=3.0, alpha=0.5), n_modes=1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        F = float(superharmonic(m, Lambda=0.5).force(0.0))
    curve = superharmonic(m, F=F).frequency_response((-0.3, 0.3), method="hb")
    (row,) = compare.check_by_simulation(curve, [0.0], settle_periods=60, steps_per_period=1024)
    assert row.stable and row.confirmed and abs(row.deviation) < 0.005


def test_mms_force_response_of_the_secondaries_is_traced_through_its_folds():
    m = Model(Params(alpha=0.5, u=3.0))
    sh = superharmonic(m, Lambda=1.0)
    c = sh.force_response(0.3, 8000.0)
    # two folds, each a double root of the steady-state cubic: the grid's states on either side
    assert c.folds_x.size == 2 and np.all(np.diff(c.folds_x) > 0)
    for Ff, af in zip(c.folds_x, c.folds_a):
        near = sh.response_vs_force(np.array([Ff * (1 - 1e-6), Ff * (1 + 1e-6)]), 0.3).a
        assert np.nanmin(np.abs(near - af)) / af < 1e-2
    # every other point is a steady state at its force, with the stability of that state
    pts = ~np.isin(c.x, c.folds_x)
    b = sh.response_vs_force(c.x[pts], 0.3)
    j = np.nanargmin(np.abs(b.a - c.a[pts, None]), axis=1)
    rows = np.arange(j.size)
    assert np.allclose(b.a[rows, j], c.a[pts], rtol=1e-12)
    assert np.array_equal(b.stable[rows, j], c.stable[pts])
    # the curve passes each fold once, and the jump up is where the lower branch ends
    assert np.count_nonzero(np.isin(c.x, c.folds_x)) == 2
    # the 1:3 subharmonic at a fixed detuning: a closed loop of the nontrivial pair, born and
    # dying where sigma equals the existence bound; the same interval as existence_Lambda
    sb = subharmonic(m, Lambda=1.0)
    c = sb.force_response(2.0, 2e5)
    lo, hi = sb.existence_Lambda(2.0)[0]
    L = [abs(float(subharmonic(m, F=F).Lambda_at(2.0))) for F in c.folds_x]
    assert c.folds_x.size == 2 and np.allclose(L, [lo, hi], rtol=1e-6)
    assert c.x[0] == c.x[-1] == c.folds_x[0]                  # a loop from its birth
    assert c.stable.any() and not c.stable.all()
    assert c.to_csv(None).splitlines()[0] == "F,a,stable,point"


def test_frequency_folds_has_one_signature():
    # frequency_folds(F) on every resonance: the folds with the force F held fixed
    m = Model(Params(alpha=0.5, u=3.0))
    sh = superharmonic(m, Lambda=1.0)
    F = abs(float(sh.force(0.0)))
    direct = superharmonic(m, F=F).frequency_folds()
    for a, b in zip(sh.frequency_folds(F), direct):
        np.testing.assert_array_equal(a, b)
    Fb = abs(float(subharmonic(m, Lambda=1.0).force(2.0)))
    sb = subharmonic(m, Lambda=1.0)
    s, a = sb.frequency_folds(Fb)
    sb = subharmonic(m, F=Fb)
    assert s.size == 1 and s[0] == sb.existence_point()[0] and a[0] == sb.existence_point()[1]
    pr = primary(Model(Params(alpha=0.3)))
    assert pr.frequency_folds(150.0)[0].size == 2
