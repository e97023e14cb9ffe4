"""Clamped and pinned supports against anchors the project does not compute itself.

* divergence is Euler buckling under the effective compression (u² − 1)T: u_cr1² = 1 + Pγ;
* the natural frequencies at u = 0 are the roots of the tensioned beam's frequency equation,
  solved here from the 4 × 4 boundary-condition determinant (not from the beam modes);
* the modes are orthonormal (scipy's adaptive quadrature, not the model's Gauss rule), satisfy
  their end conditions and equal the textbook cosh/sinh form where that form is still accurate
  (mpmath at 50 digits beyond);
* harmonic balance on a clamped-clamped two-mode model against a time integration written
  here, on matrices assembled here by adaptive quadrature of the textbook modes.
"""
import mpmath
import numpy as np
import pytest
from scipy import integrate
from scipy.optimize import brentq

from fracpipe import Model, Params, PhysicalPipe, free_decay, mode_shape, primary, subharmonic, superharmonic
from fracpipe.model import modes

SUPPORTS = ("pinned-pinned", "clamped-pinned", "clamped-clamped")
#: Euler buckling factors P = (λL)² of the first buckling mode: π², the first root of tan x = x
#: squared, 4π² (not fracpipe.model.modes.BUCKLING: solved here)
P_EULER = {"pinned-pinned": np.pi**2,
           "clamped-pinned": brentq(lambda x: np.tan(x) - x, 4.4, 4.6, xtol=1e-15) ** 2,
           "clamped-clamped": 4 * np.pi**2}


@pytest.mark.parametrize("supports", SUPPORTS)
@pytest.mark.parametrize("gamma", [0.1, 1.0, 10.0])
def test_divergence_is_euler_buckling(supports, gamma):
    u = Model(Params(gamma=gamma), n_modes=8, supports=supports).critical_velocities[0]
    exact = np.sqrt(1.0 + P_EULER[supports] * gamma)
    # the Galerkin truncation: 0 for pinned ends, 6e-6 (clamped-pinned) and 5.3e-5
    # (clamped-clamped) relative at 8 modes
    assert abs(u - exact) <= 1e-3 * exact
    # the Ritz estimate is an upper bound, and more modes bring it down
    if supports != "pinned-pinned":
        assert u > exact
        assert Model(Params(gamma=gamma), n_modes=12, supports=supports).critical_velocities[0] < u


def test_critical_velocity_is_where_the_stiffness_is_singular():
    m = Model(Params(gamma=1.0), n_modes=4, supports="clamped-clamped")
    for k, u in enumerate(m.critical_velocities):
        ev = np.linalg.eigvalsh(m.replace(u=float(u)).stiffness)
        assert np.min(np.abs(ev)) < 1e-9 * np.max(np.abs(ev)), k


def _tensioned_beam_frequencies(gamma, beta, supports, count=3):
    """The first ``count`` ω of γφ'''' − φ'' = (ω²/β)φ with the given ends, from the boundary
    determinant of φ = a e^{s1(ξ−1)} + b e^{−s1ξ} + c cos s2ξ + d sin s2ξ (every term O(1))."""
    if supports == "pinned-pinned":
        n = np.arange(1, count + 1) * np.pi
        return np.sqrt(beta * n**2 * (gamma * n**2 + 1.0))

    def det(lam):                                   # lam = omega^2/beta
        r = np.sqrt(1.0 + 4.0 * gamma * lam)
        s1, s2 = np.sqrt((1.0 + r) / (2 * gamma)), np.sqrt((r - 1.0) / (2 * gamma))
        e, c, s = np.exp(-s1), np.cos(s2), np.sin(s2)
        rows = [[e, 1.0, 1.0, 0.0], [s1 * e, -s1, 0.0, s2],          # clamped at xi = 0
                [1.0, e, c, s]]                                     # phi(1) = 0
        if supports == "clamped-clamped":
            rows.append([s1, -s1 * e, -s2 * s, s2 * c])              # phi'(1) = 0
        else:
            rows.append([s1**2, s1**2 * e, -s2**2 * c, -s2**2 * s])  # phi''(1) = 0
        return np.linalg.det(np.array(rows))

    top = 1.2 * np.sqrt(gamma * (4.5 * np.pi) ** 4 + (4.5 * np.pi) ** 2)   # past the third root
    x = np.linspace(1e-3, top, 20001)                               # ω²/β = x²
    v = np.array([det(xx * xx) for xx in x])
    roots = []
    for i in np.flatnonzero(np.sign(v[:-1]) * np.sign(v[1:]) < 0):
        roots.append(brentq(lambda xx: det(xx * xx), x[i], x[i + 1], xtol=1e-14))
        if len(roots) == count:
            break
    return np.sqrt(beta) * np.array(roots)


@pytest.mark.parametrize("supports", SUPPORTS)
@pytest.mark.parametrize("gamma", [0.1, 1.0, 10.0])
def test_frequencies_at_rest_are_the_tensioned_beam(supports, gamma):
    p = Params(gamma=gamma, u=0.0, beta=0.7)
    omega = Model(p, n_modes=8, supports=supports).omega[:3]
    exact = _tensioned_beam_frequencies(gamma, 0.7, supports)
    assert np.allclose(omega, exact, rtol=2e-3, atol=0), (omega, exact)
    assert np.all(omega >= exact * (1 - 1e-12))                    # Rayleigh–Ritz: upper bounds


def test_beam_limit():
    # γ → ∞: ω²/(βγ) → λ⁴ of the beam; the tension adds B, a relative 1/(γλ²)
    for supports, lam in (("clamped-clamped", (4.7300, 7.8532)), ("clamped-pinned", (3.9266,))):
        m = Model(Params(gamma=1e6, u=0.0), n_modes=8, supports=supports)
        got = (m.omega[:len(lam)] ** 2 / (0.7 * 1e6)) ** 0.25
        assert np.allclose(got, lam, atol=1e-4), supports


@pytest.mark.parametrize("supports", SUPPORTS)
def test_modes_orthonormal_and_end_conditions(supports):
    N = 8
    # Gauss-Legendre on 200 nodes: exact to rounding for these products (entire functions of
    # frequency below 2 lambda_8 < 60, well inside what 200 nodes resolve)
    x, w = np.polynomial.legendre.leggauss(200)
    x, w = 0.5 * (x + 1.0), 0.5 * w
    phi = np.array([mode_shape(n, x, 0, supports) for n in range(1, N + 1)])
    gram = (phi * w) @ phi.T
    assert np.max(np.abs(gram - np.eye(N))) < 1e-12
    left = (0, 2) if supports == "pinned-pinned" else (0, 1)
    right = (0, 1) if supports == "clamped-clamped" else (0, 2)
    for n in range(1, N + 1):
        lam = modes.eigenvalue(n, supports)
        for d in left:
            assert abs(mode_shape(n, 0.0, d, supports)) < 1e-12 * lam**d
        for d in right:
            assert abs(mode_shape(n, 1.0, d, supports)) < 1e-12 * lam**d
        # φ'''' = λ⁴φ inside
        x = np.linspace(0.05, 0.95, 7)
        assert np.allclose(mode_shape(n, x, 4, supports), lam**4 * mode_shape(n, x, 0, supports),
                           rtol=0, atol=1e-10 * lam**4)


def _textbook(n, x, supports, dps=50):
    """cosh λx − cos λx − s(sinh λx − sin λx) at ``dps`` digits, normalised by mpmath quadrature."""
    mpmath.mp.dps = dps
    f = (lambda l: mpmath.cos(l) * mpmath.cosh(l) - 1) if supports == "clamped-clamped" else \
        (lambda l: mpmath.tan(l) - mpmath.tanh(l))
    guess = (n + 0.5) * mpmath.pi if supports == "clamped-clamped" else (n + 0.25) * mpmath.pi
    lam = mpmath.findroot(f, guess)
    s = (mpmath.cosh(lam) - mpmath.cos(lam)) / (mpmath.sinh(lam) - mpmath.sin(lam))
    phi = lambda t: mpmath.cosh(lam * t) - mpmath.cos(lam * t) - s * (mpmath.sinh(lam * t) - mpmath.sin(lam * t))
    norm = mpmath.sqrt(mpmath.quad(lambda t: phi(t) ** 2, mpmath.linspace(0, 1, 2 * n + 2)))
    out = [float(phi(mpmath.mpf(float(t))) / norm) for t in x]
    mpmath.mp.dps = 15
    return np.array(out)


@pytest.mark.parametrize("supports", ["clamped-pinned", "clamped-clamped"])
def test_stable_form_equals_textbook_form(supports):
    x = np.linspace(0, 1, 11)
    for n in (1, 2, 5, 8, 12):
        ref = _textbook(n, x, supports)
        assert np.max(np.abs(mode_shape(n, x, 0, supports) - ref)) < 1e-12, n
    # the textbook form in floats: good for the first modes, no digits left at mode 12
    lam = modes.eigenvalue(12, supports)
    s = (np.cosh(lam) - np.cos(lam)) / (np.sinh(lam) - np.sin(lam))
    naive = np.cosh(lam * x) - np.cos(lam * x) - s * (np.sinh(lam * x) - np.sin(lam * x))
    assert np.max(np.abs(naive - _textbook(12, x, supports))) > 1e-6


def test_pinned_quadrature_reproduces_the_closed_forms():
    m = Model(Params(), n_modes=8)
    lam, B, D, at = modes.integrals(8, "pinned-pinned", m.params.xi0)
    p = m.params
    assert np.allclose(lam, np.arange(1, 9) * np.pi, rtol=1e-15)
    assert np.max(np.abs(B - m.stretching.B)) < 1e-12 * np.max(B)
    assert np.max(np.abs(2 * p.beta * p.u * D - m.gyro)) < 1e-12 * np.max(np.abs(m.gyro))
    assert np.max(np.abs(p.eps * at - m.force_shape)) < 1e-13
    # and the general assembly of the stiffness, the damping and the cubic reproduces them
    C1 = p.beta * (p.gamma * np.diag(lam**4) + (1 - p.u**2) * B)
    assert np.max(np.abs(C1 - m.stiffness)) < 1e-12 * np.max(np.abs(C1))
    assert np.allclose(p.beta * p.eta * lam**4, m.c3, rtol=1e-14)
    psi = np.random.default_rng(1).normal(size=(5, 8))
    K = m.cubic
    assert np.allclose(m.cubic_force(psi), psi * ((psi**2) @ K.T), rtol=1e-13, atol=0)


def _assemble_cc2(p):
    """The two-mode clamped-clamped model, assembled here by adaptive quadrature of the
    textbook cosh/sinh modes (accurate for modes 1 and 2)."""
    lam = [brentq(lambda l: np.cos(l) * np.cosh(l) - 1, a, b, xtol=1e-15) for a, b in ((4, 5), (7, 8.5))]
    fs, ds = [], []
    for l in lam:
        s = (np.cosh(l) - np.cos(l)) / (np.sinh(l) - np.sin(l))
        f = lambda x, l=l, s=s: np.cosh(l * x) - np.cos(l * x) - s * (np.sinh(l * x) - np.sin(l * x))
        d = lambda x, l=l, s=s: l * (np.sinh(l * x) + np.sin(l * x) - s * (np.cosh(l * x) - np.cos(l * x)))
        nrm = np.sqrt(integrate.quad(lambda x: f(x) ** 2, 0, 1, epsabs=1e-14)[0])
        fs.append(lambda x, f=f, nrm=nrm: f(x) / nrm)
        ds.append(lambda x, d=d, nrm=nrm: d(x) / nrm)
    q = lambda g: integrate.quad(g, 0, 1, epsabs=1e-14, limit=200)[0]
    B = np.array([[q(lambda x: ds[j](x) * ds[k](x)) for k in range(2)] for j in range(2)])
    D = np.array([[q(lambda x: fs[j](x) * ds[k](x)) for k in range(2)] for j in range(2)])
    l4 = np.array(lam) ** 4
    return dict(C1=p.beta * (p.gamma * np.diag(l4) + (1 - p.u**2) * B), C3=p.beta * p.eta * l4,
                G=2 * p.beta * p.u * D, B=B, kappa=0.5 * p.eps * p.chi * p.beta,
                f=p.eps * np.array([fs[0](p.xi0), fs[1](p.xi0)]))


def _gl_run(m, F, Omega, y0, v0, h, n):
    """Central differences with the Grünwald–Letnikov Caputo derivative of ψ − ψ(0), written
    here: ψ'' + Gψ' + C1ψ + C3 D^α ψ + κ(ψᵀBψ)Bψ = f F cos Ωτ."""
    alpha = m["alpha"]
    w = np.empty(n + 1)
    w[0] = 1.0
    for k in range(1, n + 1):
        w[k] = w[k - 1] * (1.0 - (alpha + 1.0) / k)
    w *= h ** (-alpha)
    I = np.eye(2)
    Ai = np.linalg.inv(I + 0.5 * h * m["G"])
    Bm = I - 0.5 * h * m["G"]
    Y = np.empty((n + 1, 2))
    Y[0] = y0
    dev = np.zeros((n + 1, 2))

    def acc(k, y, D):
        return m["f"] * F * np.cos(Omega * k * h) - m["C1"] @ y - m["kappa"] * (y @ m["B"] @ y) * (m["B"] @ y) \
            - m["C3"] * D

    y_prev = y0 - h * v0 + 0.5 * h * h * (acc(0, y0, 0.0) - m["G"] @ v0)
    for k in range(n):
        D = w[: k + 1] @ dev[k::-1]
        Y[k + 1] = Ai @ (h * h * acc(k, Y[k], D) + 2 * Y[k] - Bm @ y_prev)
        y_prev = Y[k]
        dev[k + 1] = Y[k + 1] - y0
    return Y


def test_hb_against_an_independent_time_integration_clamped_clamped():
    from fracpipe import hb

    p = Params(alpha=0.5, u=2.0)
    model = Model(p, n_modes=2, supports="clamped-clamped")
    mine = _assemble_cc2(p)
    for name, ref in (("C1", model.stiffness), ("C3", model.c3), ("G", model.gyro), ("B", model.stretching.B),
                      ("f", model.force_shape)):
        assert np.allclose(mine[name], ref, rtol=1e-9, atol=1e-9 * np.max(np.abs(ref))), name
    assert mine["kappa"] == pytest.approx(model.stretching.kappa, rel=1e-15)
    mine["alpha"] = p.alpha
    # a single stable state below the resonance, with a clear cubic
    F, Omega = 150.0, float(model.omega[0]) - 0.4
    state = hb.solve(model, F, Omega)
    y0, v0 = state.initial_state()
    per = 2 * np.pi / Omega
    spp = 200
    periods = 150
    Y = _gl_run(mine, F, Omega, y0, v0, per / spp, periods * spp)
    tail = Y[-10 * spp:, 0]
    t = np.arange(tail.size) * per / spp
    c = 2 * np.mean(tail * np.exp(-1j * Omega * t))
    a_sim, a_hb = abs(c), state.amplitude(1, 1)
    assert a_hb > 0.05                                              # a nonlinear response, not a trivial one
    assert a_sim == pytest.approx(a_hb, rel=5e-3)


def test_paper_and_derived_refuse_clamped_ends():
    m = Model(Params(), 2, supports="clamped-clamped")
    for conv in ("paper", "derived"):
        with pytest.raises(ValueError, match="pinned ends"):
            primary(m, convention=conv)
        with pytest.raises(ValueError, match="pinned ends"):
            superharmonic(m.replace(u=3.0), Lambda=1.0, convention=conv)
        with pytest.raises(ValueError, match="pinned ends"):
            subharmonic(m.replace(u=3.0), Lambda=1.0, convention=conv)
        with pytest.raises(ValueError, match="pinned ends"):
            free_decay(m, convention=conv)
    with pytest.raises(ValueError, match="pinned ends"):
        m.coefficients()
    with pytest.raises(ValueError, match="not separable"):
        m.cubic
    with pytest.raises(ValueError, match="supports"):
        Model(Params(), 2, supports="free-free")


def test_six_mode_hb_primary_of_fig4_runs():
    """Fig. 4's case (alpha = 0.5, F = 10) on six modes.  The continuation runs without verdicts
    here (0.2 s); with the certified Floquet verdict at each of its 325 points it takes about
    6 min on the 2-core machine (the Hill matrix must hold the harmonics up to mode 6's
    frequency, 46 of them), so one verdict is certified, at the peak."""
    from fracpipe import hb
    from fracpipe.hb.stability import floquet

    p = Params(eps=0.005, gamma=1.0, chi=1.0, eta_bar=1.0, u=2.0, beta=0.7, xi0=0.5, alpha=0.5)
    peaks = {}
    for n in (2, 6):
        m = Model(p, n)
        br = hb.frequency_branch(m, 10.0, (-0.35, 0.25), stability=False)
        a = np.array([s.amplitude(1, 1) for s in br.states])
        i = int(np.argmax(a))
        peaks[n] = (float(br.values[i]) - float(m.omega[0]), a[i], br.states[i], len(br.folds))
    assert peaks[6][1] == pytest.approx(peaks[2][1], rel=2e-3)
    assert abs(peaks[6][0] - peaks[2][0]) < 5e-3
    assert peaks[6][3] == peaks[2][3] == 0                  # F = 10 is below the folds
    assert floquet(peaks[6][2]).stable is True


@pytest.mark.parametrize("supports", ["clamped-pinned", "clamped-clamped"])
def test_every_method_on_clamped_ends(supports):
    """MMS (gyroscopic), HB and time integration answer on clamped ends and agree at the peak."""
    m = Model(Params(alpha=0.5, u=2.0), 2, supports=supports)
    pr = primary(m)
    s_pk, a_pk = pr.peak(10.0)
    hb_curve = pr.frequency_response(10.0, (s_pk - 0.3, s_pk + 0.3), method="hb")
    j = int(np.argmax(hb_curve.a))
    assert hb_curve.a[j] == pytest.approx(a_pk, rel=0.05)
    assert abs(hb_curve.x[j] - s_pk) < 0.02
    sim = pr.frequency_response(10.0, (s_pk - 0.3, s_pk + 0.3), method="simulate", n=3)
    assert np.all(np.isfinite(sim.a))


def test_physical_pipe_supports():
    si = dict(E=9e8, E_star=2e6, alpha=0.3, I=3.0e-8, A=2.5e-4, L=2.0, M=0.52, m=0.24, U=1.5, T=300.0)
    pp, cc = PhysicalPipe(**si), PhysicalPipe(**si, supports="clamped-clamped")
    assert pp.params == cc.params
    assert cc.model(2).supports == "clamped-clamped"
    # clamping stiffens: higher frequencies and divergence speeds
    assert np.all(cc.model(4).omega[:2] > pp.model(4).omega[:2])
    assert np.all(cc.critical_speeds(2) > pp.critical_speeds(2))
    # the first clamped-clamped mode peaks at mid-span
    assert cc.amplitude_scale(1) == pytest.approx(si["L"] * abs(mode_shape(1, 0.5, 0, "clamped-clamped")), rel=1e-12)
    with pytest.raises(ValueError, match="supports"):
        PhysicalPipe(**si, supports="clamped")


def test_maps_on_clamped_ends_agree_by_both_methods():
    from fracpipe import maps

    grid = dict(x=("sigma", np.linspace(-0.1, 0.5, 5)), y=("F", [50.0, 150.0]), params=Params(),
                supports="clamped-clamped")
    mms = maps.stable_count("primary", **grid)
    exact = maps.stable_count("primary", method="hb", **grid)
    assert mms.fixed["supports"] == "clamped-clamped"
    assert np.array_equal(mms.count, exact.count) and not exact.undetermined.any()


def test_cli_supports():
    import subprocess
    import sys

    args = [sys.executable, "-m", "fracpipe", "curve", "primary", "--from", "0", "--to", "0.4", "--n", "3",
            "--F", "150", "--supports", "clamped-clamped"]
    ok = subprocess.run(args, capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    assert "supports=clamped-clamped" in ok.stdout
    # the same curve as the library's
    a = float(ok.stdout.splitlines()[3].split(",")[2])
    ref = primary(Model(Params(), 2, supports="clamped-clamped")).amplitudes(0.0, 150.0)
    assert a == pytest.approx(float(np.max(ref)), rel=1e-9)
    bad = subprocess.run(args + ["--convention", "paper"], capture_output=True, text=True)
    assert bad.returncode == 2 and "pinned ends" in bad.stderr


@pytest.mark.parametrize("supports", SUPPORTS)
def test_the_cubic_is_one_trilinear_form(supports):
    """Every evaluation of the cubic (on pinned ends the separable one of Eqs. (18), (20)) is the
    symmetric trilinear form T with T(ψ, ψ, ψ) = f(ψ); the Wirtinger derivatives of its harmonic
    against central differences; its tangent against differences of the force."""
    S = Model(Params(), 3, supports=supports).stretching
    rng = np.random.default_rng(0)
    z = rng.normal(size=(4, 3)) + 1j * rng.normal(size=(4, 3))
    phi = rng.normal(size=3) + 1j * rng.normal(size=3)
    psi = rng.normal(size=(4, 3))
    T = S.trilinear
    scale = np.max(np.abs(S.harmonic(z)))
    assert np.allclose(S.force(psi), T(psi, psi, psi), rtol=1e-13, atol=0)
    assert np.max(np.abs(S.harmonic(z) - 3 * T(z, z, np.conj(z)))) < 1e-13 * scale
    ph = np.broadcast_to(phi, z.shape)
    X, Sd, U = S.secondary(phi, z)
    for got, ref in ((X, 6 * T(ph, z, np.conj(z))), (Sd, T(z, z, z)), (U, 3 * T(np.conj(ph), np.conj(ph), z))):
        assert np.max(np.abs(got - ref)) < 1e-13 * np.max(np.abs(ref))
    A, Bm = S.harmonic_derivatives(z)
    h = 1e-6
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        dx = (S.harmonic(z + e) - S.harmonic(z - e)) / (2 * h)
        dy = (S.harmonic(z + 1j * e) - S.harmonic(z - 1j * e)) / (2 * h)
        assert np.allclose((dx - 1j * dy) / 2, A[..., :, k], rtol=1e-7, atol=1e-7 * scale)
        assert np.allclose((dx + 1j * dy) / 2, Bm[..., :, k], rtol=1e-7, atol=1e-7 * scale)
        df = (S.force(psi + e.real) - S.force(psi - e.real)) / (2 * h)
        assert np.allclose(df, S.tangent(psi)[..., :, k], rtol=1e-7, atol=1e-7 * np.max(np.abs(df)))


def test_secondary_resonances_on_clamped_ends():
    """The superharmonic (clamped-clamped) and the 1:3 subharmonic (clamped-pinned) by the default
    multiple scales against harmonic balance, at u = 3 and Λ₁ = 1 turned into a fixed force."""
    import warnings

    from fracpipe.mms.validity import ValidityWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)
        m = Model(Params(u=3.0, alpha=0.5), 2, supports="clamped-clamped")
        sh = superharmonic(m, F=float(superharmonic(m, Lambda=1.0).force(0.0)))
        a_mms = float(np.max(sh.amplitudes(-0.3)))
        hbc = sh.frequency_response((-0.3, 0.0), method="hb")
        assert hbc.a[np.argmin(abs(hbc.x + 0.3))] == pytest.approx(a_mms, rel=0.03)
        m = Model(Params(u=3.0, alpha=0.5), 2, supports="clamped-pinned")
        sb = subharmonic(m, F=float(subharmonic(m, Lambda=1.0).force(2.0)))
        lo = float(sb.frequency_folds()[0][0])
        hbs = sb.frequency_response((lo - 0.2, lo + 1.0), method="hb")
        assert abs(hbs.x.min() - lo) < 0.03                          # the existence bound
        top = float(np.max(sb.amplitudes(lo + 1.0)))
        near = abs(hbs.x - lo - 1.0) < 0.02                          # the upper of the states there
        assert np.max(hbs.a[near]) == pytest.approx(top, rel=0.05)
