"""Property-based tests (hypothesis) over the valid parameter box.

* every returned amplitude is a steady state of its slow flow, written here from the module
  text (Eqs. (39)-(47), (55)-(58), (60)-(63)) and not taken from the library;
* the stability flag agrees with the eigenvalues of a finite-difference Jacobian of that flow;
* every result is finite (NaN only pads branches that do not exist at that detuning);
* a ``Params`` survives a round trip through ``to_dict`` and ``replace``.
"""
import os
import warnings

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from fracpipe import Model, Params, critical_velocity, primary, subharmonic, superharmonic

# CI runs the same 100 examples every time; FRACPIPE_HYPOTHESIS_EXAMPLES=N explores N random ones
_EXPLORE = int(os.environ.get("FRACPIPE_HYPOTHESIS_EXAMPLES", "0"))
SETTINGS = dict(max_examples=_EXPLORE or 100, deadline=None, derandomize=not _EXPLORE,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


@st.composite
def params(draw):
    gamma = draw(st.floats(0.01, 5.0))
    u_cr = critical_velocity(1, gamma)
    return Params(eps=draw(st.floats(0.001, 0.05)), gamma=gamma, chi=draw(st.floats(0.1, 3.0)),
                  eta_bar=draw(st.floats(0.2, 3.0)), beta=draw(st.floats(0.05, 0.95)),
                  u=draw(st.floats(0.05, 0.9)) * u_cr, alpha=draw(st.floats(0.05, 1.0)),
                  xi0=draw(st.floats(0.05, 0.95)))


def _analysis(make, *args, **kwargs):
    """The analysis, or skip the example when the mode is overdamped (refused by design: the
    multiple-scales analysis of an oscillating mode does not apply; tested in test_api)."""
    try:
        return make(*args, **kwargs)
    except ValueError as e:
        assume("overdamped" not in str(e))
        raise


def _fd_jacobian(rhs, a, gam, h=1e-6):
    z = np.array([a, gam])
    J = np.empty((2, 2))
    for j in range(2):
        dz = np.zeros(2)
        dz[j] = h * abs(a) if j == 0 else h                      # relative in a, absolute in the phase
        J[:, j] = (rhs(*(z + dz)) - rhs(*(z - dz))) / (2 * dz[j])
    return J


def _check_duffing(omega, k, kappa, mu, f, sigma, amps, stable):
    """Steady states of  w a' = -mu a + f sin g,  w a g' = (w s - kappa) a - k a^3 + f cos g."""
    def rhs(a, g):
        return np.array([(-mu * a + f * np.sin(g)) / omega,
                         ((omega * sigma - kappa) * a - k * a**3 + f * np.cos(g)) / (omega * a)])

    for a, s in zip(amps, stable):
        P = (omega * sigma - kappa) * a - k * a**3
        scale = max(f * f, (mu * a) ** 2, P * P, 1e-300)
        assert abs((mu * a) ** 2 + P * P - f * f) <= 1e-8 * scale          # a genuine root
        g = np.arctan2(mu * a / f, -P / f)
        assert np.allclose(rhs(a, g), 0.0, atol=1e-7 * (1 + abs(omega * sigma - kappa) + k * a * a))
        J = _fd_jacobian(rhs, a, g)
        det = np.linalg.det(J)
        tr_scale = (mu / omega) ** 2 + abs(np.linalg.det(np.abs(J)))
        if abs(det) > 1e-4 * tr_scale:                                   # away from the folds
            assert bool(s) == bool(np.all(np.linalg.eigvals(J).real < 0))
    # distinct roots
    assert np.all(np.diff(np.sort(amps)) > 1e-9 * max(1.0, float(np.max(amps, initial=0.0))))


@settings(**SETTINGS)
@given(params(), st.floats(0.1, 500.0), st.floats(-0.8, 0.8))
def test_primary_states_are_roots_with_the_right_stability(p, F, t):
    pr = _analysis(primary, Model(p, n_modes=1), 1)
    sigma = t * pr.omega                                                  # Omega = omega + sigma > 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")                                   # ValidityWarning at large amplitudes
        b = pr.branches(np.array([sigma]), F)
    a = b.a[0][np.isfinite(b.a[0])]
    s = b.stable[0][np.isfinite(b.a[0])]
    assert a.size in (1, 3) and np.all(np.isfinite(a)) and np.all(a > 0)
    _check_duffing(pr.omega, pr.k, pr.kappa, pr.mu, pr.f_unit * F, sigma, a, s)


@settings(**SETTINGS)
@given(params(), st.floats(0.05, 1.5), st.floats(-0.5, 0.5))
def test_superharmonic_states_are_roots_with_the_right_stability(p, Lam, t):
    sh = _analysis(superharmonic, Model(p, n_modes=1), 1, Lambda=Lam)
    sigma = t * sh.omega                                                  # 3 Omega = omega + sigma
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        b = sh.branches(np.array([sigma]))
        kappa, mu, f = (float(np.ravel(v)[0]) for v in sh.flow.coefficients(np.array([sigma])))
    a = b.a[0][np.isfinite(b.a[0])]
    s = b.stable[0][np.isfinite(b.a[0])]
    assert a.size in (1, 3) and np.all(np.isfinite(a))
    assume(f > 0)
    _check_duffing(sh.flow.omega, sh.flow.k, kappa, mu, f, sigma, a, s)


@settings(**SETTINGS)
@given(params(), st.floats(0.1, 2.0), st.floats(-0.5, 1.5))
def test_subharmonic_states_are_roots_with_the_right_stability(p, Lam, t):
    sb = _analysis(subharmonic, Model(p, n_modes=1), 1, Lambda=Lam)
    sigma = t * sb.omega                                                  # Omega = 3 omega + sigma
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        b = sb.branches(np.array([sigma]))
        kappa, mu, g = (float(np.ravel(v)[0]) for v in sb.flow.coefficients(np.array([sigma])))
    w, k = sb.flow.omega, sb.flow.k
    a_all, s_all = b.a[0], b.stable[0]
    assert a_all[0] == 0.0 and s_all[0]                                   # the trivial state, always stable
    nontrivial = np.isfinite(a_all[1:])
    assert nontrivial.sum() in (0, 2)
    assume(nontrivial.any() and g > 0)
    a = a_all[1:][nontrivial]
    stable = s_all[1:][nontrivial]

    def rhs(a, gam):       # w a' = -mu a - g a^2 sin gam;  gam' = sigma - (3/w)[kappa + k a^2 + g a cos gam]
        return np.array([(-mu * a - g * a * a * np.sin(gam)) / w,
                         sigma - (3.0 / w) * (kappa + k * a * a + g * a * np.cos(gam))])

    for ai, si in zip(a, stable):
        R = w * sigma / 3.0 - kappa - k * ai * ai
        scale = max(mu * mu, R * R, (g * ai) ** 2)
        assert abs(mu * mu + R * R - (g * ai) ** 2) <= 1e-9 * scale       # (g a sin)^2 + (g a cos)^2 = (g a)^2
        gam = np.arctan2(-mu / (g * ai), R / (g * ai))
        assert np.allclose(rhs(ai, gam), 0.0, atol=1e-7 * (1 + abs(sigma)))
        J = _fd_jacobian(rhs, ai, gam)
        if abs(np.linalg.det(J)) > 1e-4 * (np.abs(J).max() ** 2):
            assert bool(si) == bool(np.all(np.linalg.eigvals(J).real < 0))
    assert a[0] < a[1]                                                   # two distinct branches


@settings(**SETTINGS)
@given(params(), st.floats(0.5, 300.0))
def test_frequency_response_is_finite(p, F):
    pr = _analysis(primary, Model(p, n_modes=1), 1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        c = pr.frequency_response(F, (-0.5 * pr.omega, 0.5 * pr.omega), n=101)
    assert c.x.size > 0 and np.all(np.isfinite(c.x)) and np.all(np.isfinite(c.a)) and np.all(c.a >= 0)
    assert np.all(np.isfinite(c.folds_x)) and np.all(np.isfinite(c.folds_a))
    s_pk, a_pk = pr.peak(F)
    assert np.isfinite(s_pk) and np.isfinite(a_pk) and a_pk > 0


@settings(**SETTINGS)
@given(params())
def test_params_round_trip(p):
    assert Params(**p.to_dict()) == p
    assert p.replace() == p
    q = p.replace(alpha=min(1.0, p.alpha * 0.5 + 0.1))
    assert q.replace(alpha=p.alpha) == p
    assert Params(**{k: float(v) for k, v in p.to_dict().items()}) == p
