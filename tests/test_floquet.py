"""The certified Floquet verdicts of harmonic balance, on the fractional path (alpha < 1).

Independent references: the monodromy matrix of the variational equations at alpha = 1
(an ODE, integrated with scipy), the growth of a perturbation in a time integration of the
full fractional model, the sign of the harmonic-balance Jacobian's determinant (it changes
exactly at the folds, independently of Hill's method), and a brute-force argument-principle
count with dense phase sampling.
"""
import dataclasses
import warnings

import numpy as np
import pytest

from fracpipe import Model, Params, hb, integrate, maps, primary, subharmonic
from fracpipe.hb import stability
from monodromy import monodromy_multipliers

ALPHAS = (0.3, 0.6, 0.9, 0.99, 0.999, 0.9999)


def _pair(alpha):
    """The 1:3 subharmonic saddle (switch at a = 3.28) and the stable state (6.86) of the
    two-mode model at u = 3, Lambda_1 = 2, sigma = 2."""
    m = Model(Params(u=3.0, alpha=alpha), n_modes=2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sb = subharmonic(m, 1, Lambda=2.0)
        F, W = float(sb.force(2.0)), float(sb.Omega(2.0))
    harm = hb.solve(m, F, W)
    return hb.switch_to_subharmonic(harm, 3.28), hb.switch_to_subharmonic(harm, 6.86)


def _match(a, b):
    """Largest distance between two sets of complex numbers paired greedily."""
    a, b = list(a), list(b)
    worst = 0.0
    for x in a:
        j = int(np.argmin([abs(x - y) for y in b]))
        worst = max(worst, abs(x - b.pop(j)))
    return worst


def test_the_fractional_subharmonic_saddle_is_unstable_at_every_alpha():
    # the audit's case: at alpha = 0.999 and 0.9999 the saddle was called stable, with the
    # exponent -0.7498 listed twice; the pair keeps one unstable member at every alpha
    for al in ALPHAS:
        lower, upper = _pair(al)
        assert lower.stable is False and upper.stable is True, al
        assert lower.floquet.unstable == 1 and upper.floquet.unstable == 0
        e = lower.floquet.exponents
        assert np.min(np.abs(e[:, None] - e[None, :])[~np.eye(e.size, dtype=bool)]) > 1e-3
    lower, _ = _pair(0.999)
    assert lower.floquet.max_real == pytest.approx(0.4385, abs=2e-4)


def test_exponents_are_continuous_in_alpha_and_tend_to_themonodromy_multipliers():
    # complex multipliers, not sorted real parts (a result with every multiplier negated would
    # pass a comparison of real parts)
    ref = [monodromy_multipliers(s) for s in _pair(1.0)]
    prev = None
    for al in ALPHAS[2:]:
        pair = _pair(al)
        mult = [np.exp(s.floquet.exponents * T) for s, (_, T) in zip(pair, ref)]
        gap = max(_match(mu, r) for mu, (r, _) in zip(mult, ref))
        if prev is not None:
            assert gap <= prev + 1e-9          # closer to alpha = 1 as alpha -> 1
        prev = gap
    assert prev < 2e-3
    for s, (r, T) in zip(_pair(1.0), ref):
        assert _match(np.exp(s.floquet.exponents * T), r) < 1e-6


def _deviation(state, t_end, dt, perturbation):
    y0, v0 = state.initial_state()
    r = integrate(state.model, t_end, dt, F=state.F, Omega=state.Omega, y0=y0 + perturbation, v0=v0)
    k = np.arange(state.n_harmonics + 1)
    ref = np.real(np.exp(1j * np.outer(r.t, k) * state.Omega / state.period) @ state.harmonics)
    return r.t, np.linalg.norm(r.y[:, 0, :] - ref, axis=1)


def test_growth_rate_and_verdicts_against_time_integration():
    # alpha = 0.999 (the fractional path, with a start transient too small to matter): a 1e-4
    # perturbation of the saddle grows like exp(Re(lambda) t); on the stable state it decays
    lower, upper = _pair(0.999)
    t, d = _deviation(lower, 14.0, 5e-4, np.array([1e-4, 0.0]))
    sel = (t > 2.0) & (t < 12.0)
    rate = np.polyfit(t[sel], np.log(d[sel]), 1)[0]
    assert rate == pytest.approx(lower.floquet.max_real, rel=0.02)
    t, d = _deviation(upper, 14.0, 5e-4, np.array([1e-4, 0.0]))
    assert d[-1] < 1e-3 and np.max(d[t > 7.0]) < 2e-4
    # alpha = 0.6: the Caputo start leaves an algebraic transient, but the verdicts hold: the
    # run started on the saddle leaves it, the one started on the stable state stays near it.
    # Which way it leaves the saddle (down to the harmonic response, a = 0, or up to the stable
    # subharmonic, a = 6.86) is decided by rounding, and differs between machines (seen: both)
    lower, upper = _pair(0.6)
    for st, leaves in ((lower, True), (upper, False)):
        y0, v0 = st.initial_state()
        r = integrate(st.model, 60.0, 2e-3, F=st.F, Omega=st.Omega, y0=y0, v0=v0)
        w = st.Omega / 3
        last = r.t > 60.0 - 6 * np.pi / w                    # the last three periods of Omega/3
        a_end = 2 * abs(np.mean(r.y[last, 0, 0] * np.exp(-1j * w * r.t[last])))
        a = st.amplitude(1, 1)
        assert (abs(a_end - a) > 0.5 * a) if leaves else (abs(a_end - a) < 0.01 * a), (a, a_end)


def _middle(states):
    """The states between the folds, from the sign of det(dR/dx) of the harmonic balance (it
    changes exactly at a fold; independent of Hill's method)."""
    sign = np.array([np.linalg.slogdet(s.system.evaluate(s.x, s.Omega, s.F)[1])[0] for s in states])
    return sign != sign[0]


@pytest.mark.parametrize("alpha, F, window", [(0.6, 600.0, (-0.3, 0.6)), (0.9, 2500.0, (-0.3, 1.0)),
                                              (0.9999, 4000.0, (-0.3, 1.2))])
def test_primary_branches_no_repeated_exponent_and_exactly_the_middle_unstable(alpha, F, window):
    c = primary(Model(Params(alpha=alpha), n_modes=1)).frequency_response(F, window, method="hb")
    assert c.folds_x.size == 2
    states = c.source.states
    for s in states:
        e = s.floquet.exponents
        assert e.size == 2 and abs(e[0] - e[1]) > 1e-6
        assert s.stable is not None
    mid = _middle(states)
    assert 10 < mid.sum() < len(states) - 10
    assert [s.stable is False for s in states] == mid.tolist()
    # at the folds themselves an exponent is zero: undetermined, with the reason
    for f in c.source.folds:
        assert f.stable is None and "imaginary axis" in f.floquet.reason
        assert f.residual == pytest.approx(float(np.max(np.abs(f.system.residual(f.x, f.Omega, f.F))))
                                           / f.system.scale(f.x, f.Omega, f.F), rel=1e-6, abs=1e-14)


def _brute_count(state):
    """Roots of det T with Re > eps in the certificate's rectangle, by the phase of det T on a
    uniform grid of the contour (no quadrature, no deflation, no adaptive sampling), with the
    NumPy reference of T: the grid doubles from 10 000 points until no phase step between
    neighbours exceeds 1 rad (well below pi: a step that hides a turn would be near pi)."""
    P = stability._hill(state, "numpy")
    rho = stability._rho(P)
    eps = 0.5 * stability.MARGIN * (1 + P.w)
    c = stability._place(P, state.floquet._track[1])
    corners = np.array([eps + 1j * c, rho + 1j * c, rho + 1j * (c + P.height), eps + 1j * (c + P.height),
                        eps + 1j * c])
    n = 10_000
    while True:
        t = np.linspace(0.0, 4.0, n + 1)
        e = np.minimum(np.floor(t).astype(int), 3)
        z = corners[e] + (corners[e + 1] - corners[e]) * (t - e)
        ph = np.concatenate([stability._phase(P, z[i:i + 8000]) for i in range(0, z.size, 8000)])
        d = np.angle(ph[1:] / ph[:-1])
        if np.max(np.abs(d)) < 1.0:                   # resolved: no phase step near pi hides a turn
            return int(round(np.sum(d) / (2 * np.pi)))
        assert n < 1_280_000, "the phase is not resolved on 1.28 million points"
        n *= 2


def test_the_certificate_agrees_with_a_dense_count():
    c = primary(Model(Params(alpha=0.3), n_modes=2)).frequency_response(150.0, (-0.4, 0.25), method="hb")
    picks = [c.source.states[i] for i in range(0, len(c.x), 90)]
    picks += [s for s in c.source.states if s.stable is False][:2] + list(_pair(0.999))
    assert any(s.stable is False for s in picks) and any(s.stable for s in picks)
    for s in picks:
        assert s.floquet.unstable == _brute_count(s) == int(not s.stable)
        cold = hb.floquet(s)                          # without the warm start: the same verdict
        assert cold.stable == s.stable and cold.unstable == s.floquet.unstable


def test_every_branch_crossing_the_window_is_found():
    # the window starts inside the hysteresis band (HB folds at 0.20555 and 0.25565): the
    # upper branch (a ~ 4.5) was missing
    m = Model(Params(alpha=0.6), n_modes=1)
    c = primary(m).frequency_response(600.0, (0.22, 0.30), method="hb")
    assert c.x.min() == pytest.approx(0.22) and c.x.max() == pytest.approx(0.30)
    at = sorted(hb.states_at(c.source, float(c.source.states[0].Omega)), key=lambda s: s.amplitude(1, 1))
    assert len(at) == 3 and [s.stable for s in at] == [True, False, True]
    assert at[0].amplitude(1, 1) == pytest.approx(2.008, abs=1e-3) and at[2].amplitude(1, 1) > 4.5
    assert c.a.max() > 4.5 and c.a[c.x > 0.27].max() < 1.5
    assert c.folds_x == pytest.approx([0.25565], abs=1e-5) and len(c.breaks) == 1
    # the map row: 2 inside the band, 1 outside, never 3 next to a fold
    sig = np.r_[np.linspace(0.22, 0.30, 9), 0.205545 + np.array([-4e-4, -1e-5, 1e-5, 4e-4]),
                0.255651 + np.array([-4e-4, -1e-5, 1e-5, 4e-4])]
    mp = maps.stable_count("primary", ("sigma", sig), ("F", [600.0]), params=Params(alpha=0.6), n_modes=1,
                           method="hb")
    inside = (sig > 0.205545) & (sig < 0.255651)
    assert (mp.count[0] + mp.undetermined[0] <= 2).all()
    assert mp.count[0].tolist() == np.where(inside, 2, 1).tolist()


def test_a_start_where_newton_fails_is_reached_by_continuation_in_the_force():
    m = Model(Params(alpha=1.0), n_modes=2)
    w = float(m.omega[0])
    with pytest.raises(ValueError, match="no periodic state"):
        hb.solve(m, 4000.0, w + 0.2)                  # the plain start fails here
    st = hb.start_state(m, 4000.0, w + 0.2)
    assert st.F == 4000.0 and st.residual <= 1e-10
    c = primary(m).frequency_response(4000.0, (0.2, 0.9), method="hb")
    assert sorted(c.folds_x) == pytest.approx([0.3668, 0.7299], abs=1e-4)


def test_floquet_checks_its_input():
    with pytest.raises(ValueError, match="state"):
        hb.floquet(None)
    lower, _ = _pair(1.0)
    with pytest.raises(ValueError, match="previous"):
        hb.floquet(lower, previous=3)


def test_a_vector_with_nothing_on_the_harmonics_is_left_unrefined():
    # a warm start's vector shifted out of the strip's blocks is zero: the compiled Newton
    # iteration divided by its norm (numba's ZeroDivisionError, from a map of a heavily damped
    # pipe) before 2026-12-21; both kernels now leave it unconverged and refine the others
    st = hb.solve(Model(Params(alpha=0.3), n_modes=1), 50.0, 6.9)
    ref = hb.floquet(st)
    lams, V = ref._track[1], ref._track[2]
    for kernel in ("numba", "numpy"):
        P = stability._hill(st, kernel)
        start = np.r_[lams, lams[:1]]
        W = np.concatenate([V, np.zeros((V.shape[0], 1))], axis=1)
        out, _, done = stability._refine(P, start, W, 30)
        assert done[:-1].all() and not done[-1] and out[-1] == start[-1]
        assert np.max(np.abs(out[:-1] - lams)) <= 1e-8 * (1 + np.max(np.abs(lams)))
    # the map that raised: an overdamped pipe (eta_bar = 1e4), one stable state at each point
    mp = maps.stable_count("primary", ("sigma", np.linspace(-0.3, 0.3, 4)), ("F", [10.0]),
                           params=Params(eta_bar=1e4), method="hb", progress=False)
    assert mp.count.tolist() == [[1, 1, 1, 1]] and not mp.undetermined.any()


def test_compiled_kernels_agree_with_the_numpy_reference():
    # fracpipe.hb.compiled against the NumPy path it replaces: T and T' (on and off the
    # imaginary axis, where s^alpha has its own rule), the certificate's integrand and phase,
    # and every verdict and exponent of a two-mode curve and of the subharmonic pair
    from fracpipe.hb import compiled
    c = primary(Model(Params(alpha=0.3), n_modes=2)).frequency_response(150.0, (-0.4, 0.25), method="hb",
                                                                        ds_max=1 / 20)
    st = c.source.states[len(c.x) // 2]
    P = stability._hill(st, "numpy")
    Pc = stability._hill(st, "numba")          # the coupling from the compiled DFT, not the FFT
    assert Pc.kernel == "numba" and np.array_equal(Pc.k, P.k)
    assert np.max(np.abs(Pc.J - P.J)) <= 1e-13 * np.max(np.abs(P.J))
    lam = np.array([0.3 + 0.7j, -0.2 + 2.1j, 0.0 + 0.5j, 0.0 - 0.5j, 1e-9 + 3j, 0.0])
    T, dT = P.T(lam)
    Tc, dTc = compiled.hill_matrices(lam, *P.args)
    assert np.max(np.abs(Tc - T)) <= 1e-14 * np.max(np.abs(T))
    fin = np.isfinite(dT)
    assert np.array_equal(fin, np.isfinite(dTc)) and np.max(np.abs(dTc[fin] - dT[fin])) <= 1e-14 * np.max(np.abs(T))
    z = np.array([0.01 + 0.2j, 0.5 - 0.3j, 2.0 + 1.0j])
    known = np.array([0.1 + 0.1j])
    g, ok = compiled.dlogdet(z, known, *P.args)
    Tz, dTz = P.T(z)
    ref = np.trace(np.linalg.solve(Tz, dTz), axis1=1, axis2=2) - 1.0 / (z - known[0])
    assert ok and np.max(np.abs(g - ref) / np.abs(ref)) < 1e-12
    assert np.max(np.abs(compiled.phase(z, *P.args) - np.linalg.slogdet(Tz)[0])) < 1e-12

    def match(a, b):
        b = list(b)
        worst = 0.0
        for x in a:
            j = int(np.argmin([abs(x - y) for y in b]))
            worst = max(worst, abs(x - b.pop(j)) / (1 + abs(x)))
        return worst

    # both warm-started from the same previous result (the reference's), as on a continuation:
    # from different starts Newton's method stops anywhere within its tolerance (1e-8 steps)
    states = list(c.source.states) + list(c.source.folds) + list(_pair(0.6))
    prev = None
    for s in states:
        a, b = (stability.floquet(s, prev, kernel=k) for k in ("numpy", "numba"))
        assert (a.stable, a.unstable, a.exponents.size) == (b.stable, b.unstable, b.exponents.size)
        assert match(a.exponents, b.exponents) < 1e-12
        prev = a if s in c.source.states else prev
    with pytest.raises(ValueError, match="kernel"):
        stability.floquet(st, kernel="fortran")
    assert stability._hill(st, "numba").kernel == "numba" and P.kernel == "numpy"
    # a larger Hill problem (four modes, n = 100) whose coupling spans few of its harmonics is
    # banded: it stays compiled (the banded LU), and agrees with the NumPy path
    m4 = Model(Params(alpha=0.3), n_modes=4)
    s4 = hb.solve(m4, 150.0, float(m4.omega[0]) - 0.3)
    s5 = hb.solve(m4, 150.0, float(m4.omega[0]) - 0.29, guess=s4.amplitude(1, 1))
    P4 = stability._hill(s4, "numba")
    assert P4.n > stability.COMPILED_MAX_N and P4.kernel == "numba"
    assert compiled._bands(np.ascontiguousarray(P4.J)) == (23, 23)        # 6 blocks of 4, less one
    ref = stability.floquet(s4, kernel="numpy")
    for s in (s4, s5):
        a, b = (stability.floquet(s, ref, kernel=k) for k in ("numpy", "numba"))
        assert (a.stable, a.unstable, a.exponents.size) == (b.stable, b.unstable, b.exponents.size)
        assert a.stable is True and match(a.exponents, b.exponents) < 1e-12
    # the rule: up to COMPILED_MAX_N unknowns, and banded ones (bandwidth <= n/4) beyond
    assert stability._compiled_pays(25, 4, 5) and stability._compiled_pays(32, 2, 100)
    assert not stability._compiled_pays(33, 2, 24) and not stability._compiled_pays(25, 4, 6)


def _forbid_the_global_search(monkeypatch):
    """Make the global search fail, so that a warm start must account for every root itself."""
    def no_search(*args, **kwargs):
        raise AssertionError("the global search ran")
    monkeypatch.setattr(stability, "_search", no_search)


def test_the_hill_harmonics_built_once_per_system_are_those_of_each_state():
    # the Hill problem's harmonics k are built once per system and (K, parity) and shared, read
    # only, by its states; along a superharmonic curve one system sees several K (Omega moves):
    # each state's k, its coupling and the kernels' arguments are those of the same state in a
    # system of its own, bit for bit, and so is its Floquet analysis
    from fracpipe import superharmonic
    m = Model(Params(alpha=0.5, u=3.0), n_modes=2)
    c = superharmonic(m, F=1500.0).frequency_response((-0.45, 0.35), method="hb", ds_max=1 / 20)
    sizes = {}
    for st in c.source.states:
        P = stability._hill(st)
        sizes.setdefault(id(st.system), set()).add(P.k.size)
        alone = hb.PeriodicState(m, st.F, st.Omega, st.period, st.x, st.n_harmonics, st.residual)
        Q = stability._hill(alone)
        assert alone.system is not st.system and not P.k.flags.writeable
        assert np.array_equal(P.k, Q.k) and np.array_equal(P.J, Q.J) and P.height == Q.height
        assert all(np.array_equal(a, b) for a, b in zip(P.args, Q.args))
        assert P.args[0].dtype == np.int64 and P.args[0].flags.writeable   # one compiled signature
    assert max(len(v) for v in sizes.values()) >= 2                          # K changed in one system
    st = c.source.states[len(c.source.states) // 2]
    alone = hb.PeriodicState(m, st.F, st.Omega, st.period, st.x, st.n_harmonics, st.residual)
    a, b = hb.floquet(st), hb.floquet(alone)
    assert (a.stable, a.unstable) == (b.stable, b.unstable) and np.array_equal(a.exponents, b.exponents)


def test_a_warm_start_carries_over_another_truncation(monkeypatch):
    # along a superharmonic curve the Hill truncation K follows Omega (K >= w_max/w + 3): the
    # previous roots still start Newton's method, their vectors moved to their own harmonics,
    # so no global search runs (it is made to fail here) and the verdict is the cold one
    from fracpipe import superharmonic
    m = Model(Params(alpha=0.5, u=3.0), n_modes=2)
    c = superharmonic(m, F=1500.0).frequency_response((-0.45, 0.35), method="hb", ds_max=1 / 20)
    sts = c.source.states
    pairs = [(a, b) for a, b in zip(sts[:-1], sts[1:])
             if stability._hill(a).k.size != stability._hill(b).k.size]
    assert len(pairs) >= 2
    for a, b in pairs:
        Pa, Pb = stability._hill(a), stability._hill(b)
        lams, W = stability._carried(a.floquet, Pb)
        assert W.shape == (Pb.n, a.floquet._track[2].shape[1])
        for q, kq in enumerate(Pb.k):                  # each block at its own harmonic
            old = np.flatnonzero(Pa.k == kq)
            want = a.floquet._track[2][old[0] * 2:old[0] * 2 + 2] if old.size else 0
            assert np.array_equal(W[2 * q:2 * q + 2], np.broadcast_to(want, (2, W.shape[1])))
    cold = [hb.floquet(b) for _, b in pairs]

    _forbid_the_global_search(monkeypatch)
    for (a, b), ref in zip(pairs, cold):
        warm = hb.floquet(b, a.floquet)
        assert (warm.stable, warm.unstable) == (ref.stable, ref.unstable) and warm.stable is not None
    # the halved problem (odd harmonics only) on one side only: no warm start
    P = stability._hill(sts[0])
    full = stability._Hill(k=np.arange(-P.k[-1], P.k[-1] + 1), w=P.w, height=P.w, J=P.J, model=P.model, N=2)
    assert stability._carried(sts[0].floquet, full) is None and stability._carried(None, P) is None
    # nor from a state of another number of modes (same harmonics): the cold verdict
    monkeypatch.undo()
    one = hb.solve(Model(Params(alpha=0.5, u=3.0), n_modes=1), sts[0].F, sts[0].Omega)
    assert stability._carried(one.floquet, P) is None
    tr = sts[0].floquet._track
    half = dataclasses.replace(sts[0].floquet, _track=(tr[0], tr[1], tr[2][::2]))
    assert np.array_equal(tr[0], P.k) and stability._carried(half, P) is None
    assert hb.floquet(sts[0], one.floquet).stable == hb.floquet(sts[0]).stable is not None


def test_a_warm_start_finds_the_partner_of_two_roots_that_met(monkeypatch):
    # along the hb chapter's primary curve (F = 150) a complex pair of exponents turns into a
    # real pair between two consecutive states: both carried roots converge onto one root of
    # the new pair.  Its partner, from that root's images (stability._merged), completes the roots
    # without the global search (made to fail here); verdict and exponents are the cold ones
    c = primary(Model(Params(alpha=0.3), n_modes=2)).frequency_response(150.0, (-0.4, 0.25), method="hb")
    sts = c.source.states
    pairs = []
    for a, b in zip(sts[:-1], sts[1:]):
        P = stability._hill(b)
        guess, _ = stability._merged(P, stability._carried(a.floquet, P), 30, 1e-6)
        if guess.size:
            pairs.append((a, b))
    assert len(pairs) >= 2
    cold = [hb.floquet(b) for _, b in pairs]

    _forbid_the_global_search(monkeypatch)
    for (a, b), ref in zip(pairs, cold):
        warm = hb.floquet(b, a.floquet)
        assert (warm.stable, warm.unstable) == (ref.stable, ref.unstable) and warm.stable is not None
        assert warm.exponents.size == ref.exponents.size == 4
        # to Newton's own tolerance, |δ| ≤ 1e-8 (1 + |λ|): two real roots 7e-3 apart are
        # ill-conditioned, and the last step from the partner's guess leaves σ_min(T) ≈ 2e-8
        # at one of them (3.8e-8 from the cold answer, whose σ_min is 5e-14)
        # (λ as refined, in the strip: |λ| ≈ 6.9 here, the reported exponents are shifted by iw)
        tol = 1e-8 * (1.0 + float(np.max(np.abs(warm._track[1]))))
        assert max(np.min(np.abs(ref.exponents - e)) for e in warm.exponents) < tol
    # without the partner the carried roots fall one short: the global search is what is left
    monkeypatch.setattr(stability, "_merged", lambda *a: (np.zeros(0, complex), np.zeros((18, 0))))
    with pytest.raises(AssertionError, match="global search"):
        hb.floquet(pairs[0][1], pairs[0][0].floquet)


def test_the_strip_stays_put_along_a_curve():
    # the roots come in conjugate pairs, so the largest gap between their heights is centred on
    # Im λ = 0 or on half the strip's height, to rounding: stability._place keeps both inside
    # its range of c, and a continuation's strip stays where it was from state to state (at an
    # end of the range it fell one period lower at every other state, and every root was
    # refined twice); the carried roots are inside the new strip already
    c = primary(Model(Params(alpha=0.3), n_modes=2)).frequency_response(150.0, (-0.4, 0.25), method="hb",
                                                                          ds_max=1 / 40)
    edges, moved = [], 0
    for a, b in zip(c.source.states[:-1], c.source.states[1:]):
        P = stability._hill(b)
        lams = b.floquet._track[1]
        edges.append(stability._place(P, lams) / P.height)
        carried = a.floquet._track[1]
        moved += int(np.any(np.floor((carried.imag - edges[-1] * P.height) / P.height) != 0))
    assert len(edges) > 300 and np.max(np.abs(np.diff(edges))) < 0.05 and moved == 0


def test_grid_states_carry_the_roots_through_pairs_that_meet_and_through_folds(monkeypatch):
    # the rows of a map (bench_maps.py's HB map, alpha = 0.3): a branch continued without
    # verdicts, its states at grid detunings 0.02 apart each warm-started from its neighbour
    # along the branch.  Between two grid values a complex pair of exponents turns into a real
    # pair and back (F = 29.4), and Omega moves the pair's line of symmetry by more than the
    # pair is wide; in the bistable row (F = 138) the neighbour of the first state past a fold
    # is the last one before it: past the fold from the saddle to the stable upper branch,
    # neither root of the saddle's real pair converges, and the pair turned complex is the
    # start (stability._merged).  The first state of a row starts from the linear roots: no
    # global search at all; every verdict is the cold one
    from fracpipe.hb.continuation import grid_states
    from fracpipe.hb.curves import frequency_branch
    model = Model(Params(alpha=0.3), n_modes=2)
    w = float(model.omega[0])
    Omega = [float(maps.RESONANCES["primary"].Omega(s, w)) for s in np.linspace(-0.4, 0.4, 41)]
    search = stability._search
    for F, bistable in ((29.437764985521017, 0), (138.1669549812634, 2)):
        br = frequency_branch(model, F, (-0.42, 0.5), kind="primary", mode=1, ds_max=maps.DS_MAP,
                              stability=False)
        ran = []
        monkeypatch.setattr(stability, "_search", lambda *a, **k: ran.append(1) or search(*a, **k))
        out = grid_states(br, Omega)
        monkeypatch.undo()
        sts = [st for here in out for st in here]
        assert None not in sts and sum(len(here) == 3 for here in out) == bistable
        assert len(ran) == 0
        for st in sts:
            cold = hb.floquet(st)
            assert (st.floquet.stable, st.floquet.unstable) == (cold.stable, cold.unstable)
            assert st.floquet.stable is not None


def test_a_state_with_no_nearby_one_starts_from_the_linear_roots(monkeypatch):
    # floquet(state) without a previous result starts from the roots of det Q(s) = 0, each on
    # its nearest harmonic (stability._linear_start); where they do not account for every
    # root, the global search runs.  Against the global search alone (the linear start taken
    # away): the same verdicts and roots, on the states of a primary curve from its linear
    # start to the top of the resonance and its saddles, and on the subharmonic pair at three
    # alpha (a Hill problem of every harmonic, a saddle)
    c = primary(Model(Params(alpha=0.3), n_modes=2)).frequency_response(150.0, (-0.4, 0.25), method="hb")
    sts = list(c.source.states[::25]) + [s for al in (0.3, 0.6, 0.999) for s in _pair(al)]
    assert any(s.stable is False for s in sts) and any(s.stable for s in sts)
    search = stability._search
    ran = []
    monkeypatch.setattr(stability, "_search", lambda *a, **k: ran.append(1) or search(*a, **k))
    linear = [hb.floquet(s) for s in sts]
    assert len(ran) < len(sts) // 2                   # the linear roots mostly suffice
    ran.clear()
    monkeypatch.setattr(stability, "_linear_start", lambda P: None)
    cold = [hb.floquet(s) for s in sts]
    assert len(ran) == len(sts)
    for a, b in zip(linear, cold):
        assert (a.stable, a.unstable) == (b.stable, b.unstable) and a.stable is not None
        assert a.exponents.size == b.exponents.size
        tol = 1e-8 * (1.0 + float(np.max(np.abs(b._track[1]))))
        assert _match(a.exponents, b.exponents) < tol


def test_equal_models_share_their_linear_roots(monkeypatch):
    # a map builds one model per row with the same parameters: the linear roots of the linear
    # start are found once for equal models, and a model that differs gets its own
    from fracpipe.model import galerkin, linear
    galerkin._linear_eigenpairs_of.cache_clear()
    calls = []
    found = linear.eigenvalues
    monkeypatch.setattr(linear, "eigenvalues", lambda m: calls.append(m) or found(m))
    p = Params(alpha=0.37, u=1.3)
    a, b = Model(p, n_modes=2), Model(p, n_modes=2)
    c = Model(p.replace(alpha=0.38), n_modes=2)
    d = Model(p, n_modes=2, supports="clamped-clamped")
    assert a._linear_eigenpairs is b._linear_eigenpairs and len(calls) == 1
    for m in (c, d):
        assert m._linear_eigenpairs is not a._linear_eigenpairs
    assert len(calls) == 3
    s, v = a._linear_eigenpairs
    assert np.array_equal(s, found(a)) and not s.flags.writeable and not v.flags.writeable
    Q = a.dynamic_stiffness(s)
    assert np.max(np.abs(np.einsum("kij,jk->ik", Q, v))) < 1e-8 * a.stiffness_norm


@pytest.mark.parametrize("supports", ["pinned-pinned", "clamped-clamped", "clamped-pinned"])
def test_the_linear_start_gives_the_global_searchs_verdicts_on_every_support(supports, monkeypatch):
    # the class of the test above: one, two and three modes, alpha from 0.2 to 1 (the viscous
    # limit), a slow and a fast pipe, a weak and a strong force near the first resonance
    n = 0
    for alpha in (0.2, 1.0):
        for n_modes in (1, 3):
            for u in (0.5, 2.0):
                m = Model(Params(alpha=alpha, u=u), n_modes=n_modes, supports=supports)
                for F in (20.0, 400.0):
                    st = hb.solve(m, F, float(m.omega[0]) + 0.5)
                    with monkeypatch.context() as mp:
                        linear = hb.floquet(st)
                        mp.setattr(stability, "_linear_start", lambda P: None)
                        cold = hb.floquet(st)
                    assert (linear.stable, linear.unstable) == (cold.stable, cold.unstable)
                    n += linear.stable is not None
    assert n >= 12


def test_the_banded_lu_and_its_derivative():
    # compiled._lu keeps to the band (an exact zero outside it stays one) and its factors solve
    # as LAPACK's do; compiled._lu_dlog, the LU differentiated along, gives tr(A^-1 A') on
    # banded and on full matrices, with the row swaps of partial pivoting (a small diagonal)
    from fracpipe.hb import compiled
    rng = np.random.default_rng(7)
    for n, p in ((40, 5), (40, 39), (7, 2)):
        A = rng.normal(size=(n, n)) + 1j * rng.normal(size=(n, n))
        i, j = np.indices((n, n))
        A[np.abs(i - j) > p] = 0
        A[np.diag_indices(n)] *= 1e-3                      # pivoting swaps rows
        dA = np.where(np.abs(i - j) <= 1, rng.normal(size=(n, n)) + 0j, 0)
        assert compiled._bands(A) == (p, p)
        LU, piv = A.copy(), np.empty(n, np.int64)
        assert compiled._lu(LU, piv) and (piv != np.arange(n)).any()
        b = rng.normal(size=(n, 1)) + 0j
        x = b.copy()
        compiled._lu_solve(LU, piv, x)
        assert np.max(np.abs(x - np.linalg.solve(A, b))) < 1e-10 * np.max(np.abs(x))
        ref = np.trace(np.linalg.solve(A, dA))
        g, ok = compiled._lu_dlog(A.copy(), dA.copy(), p, p)
        assert ok and abs(g - ref) < 1e-11 * abs(ref)
        # the split factorisation (real and imaginary rows) is the complex one to the last bit
        W, piv2 = np.stack([A.real, A.imag]), np.empty(n, np.int64)
        assert compiled._lu_split(W, piv2) and np.array_equal(piv2, piv)
        assert np.array_equal(W[0] + 1j * W[1], LU)
        y = b[:, 0].copy()
        compiled._lu_solve_split(W, piv2, y)
        assert np.array_equal(y, x[:, 0])
    assert compiled._lu_dlog(np.zeros((3, 3), complex), np.zeros((3, 3), complex), 2, 2) == (0j, False)


def test_the_batched_integrand_is_the_per_node_one_to_the_last_bit():
    # compiled._dlog_batch (the certificate's nodes and its corners' phases in one batch, the
    # row updates vectorised over the nodes) against the per-node kernels it stands for
    # (compiled.dlogdet, compiled.phase): the same bits, on the paper's Hill problem (n = 18),
    # on a banded one (the union of the nodes' bands), over more nodes than one batch holds,
    # and with a node where T is exactly singular (its flag down, its phase 0, the others
    # untouched)
    from fracpipe.hb import compiled
    c = primary(Model(Params(alpha=0.3), n_modes=2)).frequency_response(150.0, (-0.4, 0.25), method="hb",
                                                                        ds_max=1 / 20)
    P = stability._hill(c.source.states[len(c.x) // 2], "numba")
    rng = np.random.default_rng(11)
    k, w, J, *rest = P.args
    n, N = J.shape[0], P.N
    i, j = np.indices((n, n))
    banded = np.where(np.abs(i - j) <= 3, J, 0)           # a coupling of one neighbour's reach
    known = np.array([0.1 + 0.2j, -0.3 + 1.1j])
    z = rng.uniform(-0.5, 12.0, 3 * compiled.BATCH_MAX + 5) + 1j * rng.uniform(-1.0, 14.0, 3 * compiled.BATCH_MAX + 5)
    z[:4] = [0.5j, 2.0j, 3.0, 5.0 - 1.0j]                  # the imaginary and real axes (s^α's own rule)
    for args in ((k, w, J, *rest), (k, w, banded, *rest)):
        if args[2] is banded:
            W = np.empty((4, n, n, 3))
            compiled._fill_batch(W, z[:3], *args)
            assert compiled._bands_batch(W) == (3, 3)
        g, ok, sign = compiled._dlog_batch(z, known, *args)
        g1, ok1 = compiled.dlogdet(z, known, *args)
        assert ok.all() and ok1 and np.array_equal(g, g1)
        assert np.array_equal(sign, compiled.phase(z, *args))
        W1 = np.empty((4, n, n))                         # one node: the phase from its own pivots
        assert all(compiled._dlog_one(W1, zq, known, *args) == (gq, True, sq)
                   for zq, gq, sq in zip(z[:6], g[:6], sign[:6]))
    # T(z0) = 0 exactly: the coupling cancels the diagonal blocks at z0
    z0 = 0.7 + 0.9j
    T0, _ = compiled.hill_matrices(np.array([z0]), k, w, np.zeros_like(J), *rest)
    args = (k, w, np.ascontiguousarray(-T0[0]), *rest)
    zz = np.r_[z[:20], z0, z[20:40]]
    g, ok, sign = compiled._dlog_batch(zz, known, *args)
    assert not ok[20] and sign[20] == 0 and ok.sum() == zz.size - 1
    assert compiled.dlogdet(zz[20:21], known, *args)[1] is False and compiled.phase(zz[20:21], *args)[0] == 0
    rest_nodes = np.r_[zz[:20], zz[21:]]
    assert np.array_equal(np.r_[g[:20], g[21:]], compiled.dlogdet(rest_nodes, known, *args)[0])
    assert np.array_equal(np.r_[sign[:20], sign[21:]], compiled.phase(rest_nodes, *args))


def test_the_certificate_halving_its_segments_counts_as_the_numpy_reference():
    # edges passed at 0.3, 0.03 and 0.003 below a root, nothing deflated: the quadrature halves
    # the segments near it, level after level (levels of one halved segment, 14 nodes, node by
    # node; larger ones in a batch; each new end's phase with the level that makes it); the
    # compiled count is the NumPy path's, and both kinds of level occurred
    from fracpipe.hb import compiled
    c = primary(Model(Params(alpha=0.3), n_modes=2)).frequency_response(150.0, (-0.4, 0.25), method="hb",
                                                                        ds_max=1 / 20)
    st = c.source.states[len(c.x) // 2]
    f = stability.floquet(st)
    Pc, Pn = stability._hill(st, "numba"), stability._hill(st, "numpy")
    rho = stability._rho(Pc)
    calls = []
    real_dlog = stability._dlogdet

    def counting(P, za, zb, known):
        calls.append(za.size * stability._GK_X.size)
        return real_dlog(P, za, zb, known)

    for lam in f._track[1]:
        for gap in (0.3, 0.03, 0.003):
            for eps in (-0.5, 1e-3):                   # the root inside the rectangle, or left of it
                cc = float(lam.imag) - gap
                a = stability._winding(Pc, cc, eps, rho)
                stability._dlogdet = counting
                try:
                    b = stability._winding(Pn, cc, eps, rho)
                finally:
                    stability._dlogdet = real_dlog
                assert a == b and a[0] is not None
    assert max(calls) > 28 and 14 in calls


def test_the_one_call_warm_start_is_the_step_by_step_path():
    # compiled.floquet_warm does in one call what floquet's warm path does in steps (refine,
    # place the strip, move into it, refine the moved, de-duplicate, wind, count): the same
    # roots, strip and count, bit for bit, on every state of a curve through both folds and on
    # the subharmonic pair (whose roots cross the strip's edges); a start that does not carry
    # over (another state's roots) says so (status 1), and floquet then finds the cold verdict
    from fracpipe.hb import compiled
    c = primary(Model(Params(alpha=0.3), n_modes=2)).frequency_response(150.0, (-0.4, 0.25), method="hb",
                                                                        ds_max=1 / 20)
    low, high = _pair(0.6)
    pairs = list(zip(c.source.states[:-1], c.source.states[1:])) + [(low, high), (high, low)]
    seen = {0: 0, 1: 0}
    for a, b in pairs:
        prev = stability.floquet(a)
        P = stability._hill(b)
        rho = stability._rho(P)
        margin = stability.MARGIN * (1.0 + P.w)
        eps = 0.5 * margin
        status, lams, V, cc, count = compiled.floquet_warm(
            prev._track[1], np.ascontiguousarray(prev._track[2]), 30, rho, P.height, eps, margin, 1e-6,
            stability._WIND_TOL, stability._MAX_LEVELS, stability._MAX_BAD, stability._GK_X, stability._GK_WK,
            stability._GK_WG, *P.args)
        seen[status] += 1
        # the steps, with the module's own helpers
        l1, V1, ok = stability._refine(P, prev._track[1], prev._track[2], 30)
        keep = ok & (l1.real < rho)
        l1, V1 = l1[keep], V1[:, keep]
        c1 = stability._place(P, l1)
        l1, V1, moved = stability._into(P, l1, V1, c1)
        if moved.any():
            l2, V2, ok2 = stability._refine(P, l1[moved], V1[:, moved], 30)
            l1[moved], V1[:, moved] = l2, V2
            keep = ~moved
            keep[moved] = ok2
            l1, V1, _ = stability._into(P, l1[keep], V1[:, keep], c1)
        l1, V1 = stability._distinct(l1, V1, 1e-6)
        n1, why = stability._winding(P, c1, eps, rho, l1)
        carried = ok.all() and l1.size == prev._track[1].size and n1 == np.sum(l1.real > margin)
        assert status == (0 if carried else 1)
        if status == 0:
            assert np.array_equal(lams, l1) and np.array_equal(V, V1) and cc == c1 and count == n1
        f = stability.floquet(b, prev)
        cold = stability.floquet(b)
        assert (f.stable, f.unstable) == (cold.stable, cold.unstable)
        assert _match(f.exponents, cold.exponents) < 1e-9
    assert seen[0] >= len(c.source.states) - 3 and seen[1] >= 2


@pytest.mark.parametrize("params, n_modes, supports", [
    (Params(alpha=0.3), 2, "pinned-pinned"),              # the paper's pipe
    (Params(alpha=1.0, u=1.0), 3, "pinned-pinned"),       # viscous damping
    (Params(alpha=0.05, eta_bar=20.0), 2, "pinned-pinned"),
    (Params(u=3.6, alpha=0.5), 2, "pinned-pinned"),       # past divergence: c_11 < 0
    (Params(u=2.0, alpha=0.3), 3, "clamped-clamped"),     # a stiffness with off-diagonal terms
])
@pytest.mark.parametrize("coupling", [0.0, 5.0, 5000.0])
def test_the_right_edge_of_the_certificate_is_a_proven_bound(params, n_modes, supports, coupling):
    """On Re λ ≥ ρ every diagonal block Q(s_k) of T has σ_min > ‖Ĵ‖₂, so T is invertible
    there (stability._rho): checked by brute force, the singular values of Q on a dense grid
    of heights (and exactly at the heights where a block resonates), at ρ and beyond.  At the
    strong coupling the inequality fails below about half of ρ, so a bound too small by a
    factor of two fails this test."""
    m = Model(params, n_modes=n_modes, supports=supports)
    N, K, w = n_modes, 6, 3.1
    rng = np.random.default_rng(7)
    Jb = rng.standard_normal(((2 * K + 1) * N,) * 2)
    Jb = 0.5 * (Jb + Jb.T)
    Jb *= coupling / max(np.linalg.norm(Jb), 1e-300)
    P = stability._Hill(k=np.arange(-K, K + 1), w=w, height=w, J=Jb, model=m, N=N, kernel="numpy")
    rho = stability._rho(P)
    assert 1.0 <= rho <= stability._reach(P)              # never wider than the old bound
    if params == Params(alpha=0.3) and coupling <= 5.0:
        assert rho < 0.4 * stability._reach(P)            # ... and much narrower on the paper's
    j2 = np.linalg.norm(Jb, 2)
    om = np.sqrt(np.abs(np.linalg.eigvalsh(0.5 * (m.stiffness + m.stiffness.T))))
    top = K * w + 3 * om.max() + 3 * rho
    y = np.r_[np.linspace(-top, top, 3001), (om[:, None] - P.k[None, :] * w).ravel(),
              (-om[:, None] - P.k[None, :] * w).ravel()]
    for re in (rho, 1.3 * rho, 4 * rho):
        s = re + 1j * y[:, None] + 1j * P.k[None, :] * w                     # (heights, K)
        Q, _ = P.Q(s.ravel())
        smin = np.linalg.svd(Q, compute_uv=False)[:, -1]
        assert smin.min() > j2, (re, smin.min(), j2)
