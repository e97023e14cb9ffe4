"""The public API: conventions as one policy, one route per resonance, figures with your own
parameters, the pipe in SI units, the CSV writer, validity warnings, integrate, the module map."""
import csv
import inspect
import io
import pathlib
import re
import warnings

import numpy as np
import pytest

import fracpipe
from fracpipe import (CONVENTIONS, Lambda_from_force, Model, Params, PhysicalPipe, ValidityWarning, force_from_Lambda,
                      free_decay, integrate, primary, subharmonic, superharmonic)
from fracpipe.simulate import steady_response, sweep

ROOT = pathlib.Path(__file__).resolve().parents[1]
M2 = Model(Params(u=3.0), n_modes=2)
M1 = Model(Params(u=3.0), n_modes=1)


# ---------------------------------------------------------------- conventions
def _analyses(conv):
    yield primary(M2, 1, convention=conv)
    yield superharmonic(M2, 1, Lambda=0.5, convention=conv)
    yield subharmonic(M2, 1, Lambda=1.0, convention=conv)
    yield free_decay(M2, 1.0, 1, conv)


@pytest.mark.parametrize("conv", list(CONVENTIONS) + [CONVENTIONS["derived"]])
def test_every_analysis_accepts_every_convention(conv):
    for res in _analyses(conv):
        assert res is not None
    assert np.isfinite(force_from_Lambda(M2, 0.5, 1.2, 1, conv))
    assert np.isfinite(Lambda_from_force(M2, 1000.0, 1.2, 1, conv))


@pytest.mark.parametrize("bad", ["printed", "Paper", "", None.__class__, 3, "both"])
def test_unknown_convention_lists_the_accepted_ones(bad):
    for make in (lambda c: primary(M2, 1, convention=c), lambda c: superharmonic(M2, 1, Lambda=1.0, convention=c),
                 lambda c: subharmonic(M2, 1, Lambda=1.0, convention=c), lambda c: force_from_Lambda(M2, 1.0, 1.2, 1, c),
                 lambda c: free_decay(M2, 1.0, 1, c)):
        with pytest.raises(ValueError, match="'gyroscopic', 'derived', 'paper'"):
            make(bad)


def test_the_default_is_gyroscopic_everywhere():
    assert fracpipe.DEFAULT == "gyroscopic"
    assert primary(M2, 1).peak(10.0) == primary(M2, 1, convention="gyroscopic").peak(10.0)
    assert superharmonic(M2, 1, Lambda=0.5).peak() == superharmonic(M2, 1, Lambda=0.5, convention="gyroscopic").peak()
    assert subharmonic(M2).existence_sigma() == subharmonic(M2, 1, Lambda=1.0, convention="gyroscopic").existence_sigma()
    assert force_from_Lambda(M2, 0.5, 1.2) == force_from_Lambda(M2, 0.5, 1.2, 1, "gyroscopic")
    assert Lambda_from_force(M2, 900.0, 1.2) == Lambda_from_force(M2, 900.0, 1.2, 1, "gyroscopic")
    # and it really differs from the paper's ordering on two modes
    assert force_from_Lambda(M2, 0.5, 1.2) != force_from_Lambda(M2, 0.5, 1.2, 1, "derived")
    for fn in (primary, superharmonic, subharmonic, free_decay, force_from_Lambda, Lambda_from_force, steady_response,
               sweep, integrate):
        sig = inspect.signature(fn)
        if "convention" in sig.parameters:
            assert sig.parameters["convention"].default is None, fn.__name__
        if "method" in sig.parameters:
            assert sig.parameters["method"].default == "cq", fn.__name__


def test_gyroscopic_is_derived_on_one_mode():
    for F, s in ((10.0, 0.02), (60.0, 0.1)):
        np.testing.assert_allclose(primary(M1, 1).amplitudes(s, F), primary(M1, 1, convention="derived").amplitudes(s, F),
                                   rtol=1e-12)
    np.testing.assert_allclose(superharmonic(M1, 1, Lambda=1.0).peak(), superharmonic(M1, 1, Lambda=1.0, convention="derived").peak(),
                               rtol=1e-10)
    np.testing.assert_allclose(subharmonic(M1, 1, Lambda=1.0).existence_point(),
                               subharmonic(M1, 1, Lambda=1.0, convention="derived").existence_point(), rtol=1e-10)


def test_no_convention_string_is_compared_outside_the_policy():
    pat = re.compile(r"""(==|!=)\s*["'](paper|derived|gyroscopic)["']|["'](paper|derived|gyroscopic)["']\s*(==|!=)|"""
                     r"""in \(["'](paper|derived|gyroscopic)["']""")
    offenders = []
    for path in (ROOT / "fracpipe").rglob("*.py"):
        if path.name == "conventions.py":
            continue
        for i, line in enumerate(path.read_text().splitlines(), 1):
            if pat.search(line):
                offenders.append(f"{path.relative_to(ROOT)}:{i}: {line.strip()}")
    assert offenders == []


# ---------------------------------------------------------------- the held-out point of the issue
def test_default_primary_agrees_with_two_mode_simulation_at_a_held_out_point():
    # alpha = 0.7, u = 2.5, beta = 0.3, F = 230 (not a parameter point of the book); an up-sweep
    m2 = Model(Params(alpha=0.7, u=2.5, beta=0.3), n_modes=2)
    F = 230.0
    pg = primary(m2, 1)
    sig = pg.peak(F)[0] + np.array([-0.1, -0.04, 0.04, 0.1])
    runs = sweep(m2, F, pg.Omega(sig), settle_periods=300, measure_periods=20)
    err = {c: [] for c in CONVENTIONS}
    for s, r in zip(sig, runs):
        a = float(r.amplitude[0, 0])
        for c in CONVENTIONS:
            amps = primary(m2, 1, convention=c).amplitudes(s, F)
            err[c].append(abs(amps[np.argmin(abs(amps - a))] / a - 1))
    assert max(err["gyroscopic"]) < 0.05          # first-order truncation: 0.1 ... 4.6 %
    assert max(err["derived"]) > 0.15 and max(err["paper"]) > 0.5


# ---------------------------------------------------------------- one route per resonance
def test_fixed_force_and_fixed_Lambda_are_one_route():
    sh = superharmonic(M2, 1, Lambda=0.5)
    for s in (-0.2, -0.1, 0.05):
        F = float(sh.force(s))
        assert float(superharmonic(M2, 1, F=F).Lambda_at(s)) == pytest.approx(0.5, rel=1e-9)
        np.testing.assert_allclose(superharmonic(M2, 1, F=F).amplitudes(s), sh.amplitudes(s), rtol=1e-9)
    sb = subharmonic(M2, 1, Lambda=1.0)
    s = sb.existence_sigma()[0] + 0.5
    np.testing.assert_allclose(subharmonic(M2, 1, F=float(sb.force(s))).amplitudes(s), sb.amplitudes(s), rtol=1e-9)
    with pytest.raises(ValueError, match="not both"):
        superharmonic(M2, 1, Lambda=0.5, F=100.0)
    assert not hasattr(fracpipe.mms, "secondary_gyroscopic")


@pytest.mark.parametrize("kind", [superharmonic, subharmonic])
def test_secondary_results_have_the_same_types(kind):
    r = kind(M2, 1, Lambda=1.0)
    s = r.existence_sigma()[0] + 0.5 if kind is subharmonic else r.peak()[0]
    assert isinstance(r.branches(np.linspace(s - 0.2, s + 0.2, 5)), fracpipe.Branches)
    assert isinstance(r.frequency_response((s - 0.3, s + 0.3)), fracpipe.ResponseCurve)
    assert isinstance(r.response_vs_Lambda([0.5, 1.0], s), fracpipe.Branches)
    assert isinstance(r.response_vs("beta", [0.5, 0.7], s), fracpipe.Branches)


def test_subharmonic_curve_joins_the_branches_at_the_existence_bound():
    sb = subharmonic(M2, 1, Lambda=1.0)
    s_min, a_min = sb.existence_point()
    c = sb.frequency_response((s_min - 0.5, s_min + 3.0))
    assert c.folds_x[0] == pytest.approx(s_min) and c.x.min() == pytest.approx(s_min, abs=1e-9)
    # every point of the curve is a steady state with the stability of the branch it is on
    for x, a, st in zip(c.x[::50], c.a[::50], c.stable[::50]):
        amps = sb.amplitudes(x)[1:]
        j = int(np.argmin(abs(amps - a)))
        assert amps[j] == pytest.approx(a, rel=1e-6)
        assert st == (j == len(amps) - 1)


# ---------------------------------------------------------------- figures with your own numbers
def test_paper_figure_takes_params():
    from fracpipe.figures import paper_figure
    from fracpipe.figures.paper import BASE
    base = paper_figure(4)
    assert paper_figure(4, params=Params(u=1.5)).summary != base.summary
    assert paper_figure(4, params=BASE).summary == base.summary
    r = paper_figure(4, params={"u": 1.5, "F": 20.0}, convention="paper")
    assert r.params.u == 1.5 and r.fixed["F"] == 20.0 and r.conventions == ("paper",)
    # the swept parameter still varies
    assert "alpha=0.30" in r.summary and "alpha=1.00" in r.summary
    with pytest.raises(ValueError, match="'Lambda'"):
        paper_figure(4, params={"Lambda": 2.0})
    with pytest.raises(ValueError, match="convention"):
        paper_figure(4, convention="both")


# ---------------------------------------------------------------- a pipe in SI units
def _pipe(**kw):
    d = dict(E=9e8, E_star=2e7, alpha=0.3, I=2.8e-8, A=2.65e-4, L=1.5, M=0.54, m=0.25, U=2.0, T=500.0)
    d.update(kw)
    return PhysicalPipe(**d)


def test_from_physical_groups_and_the_way_back():
    pipe = _pipe()
    p = Params.from_physical(E=9e8, E_star=2e7, alpha=0.3, I=2.8e-8, A=2.65e-4, L=1.5, M=0.54, m=0.25, U=2.0, T=500.0)
    assert p == pipe.params
    t0 = 1.5 * np.sqrt(0.54 / 500.0)
    assert p.beta == pytest.approx(0.54 / 0.79)
    assert p.gamma == pytest.approx(9e8 * 2.8e-8 / (500.0 * 1.5**2))
    assert p.u == pytest.approx(2.0 * np.sqrt(0.54 / 500.0))
    assert p.eps * p.chi == pytest.approx(9e8 * 2.65e-4 / 500.0)
    assert p.eta == pytest.approx(2e7 * 2.8e-8 / (500.0 * 1.5**2) * t0 ** -0.3)
    # the classical frequency of a tensioned beam conveying fluid, mode n (no damping, no coupling):
    # (M + m) w^2 = EI k^4 + (T - M U^2) k^2, k = n pi / L
    m = Model(p, n_modes=2)
    for n in (1, 2):
        k = n * np.pi / 1.5
        w = np.sqrt((9e8 * 2.8e-8 * k**4 + (500.0 - 0.54 * 4.0) * k**2) / 0.79)
        assert float(pipe.hertz(m.omega[n - 1])) == pytest.approx(w / (2 * np.pi), rel=1e-12)
    assert float(pipe.Omega(pipe.hertz(3.7))) == pytest.approx(3.7)
    assert float(pipe.force_newton(pipe.F_bar(2.5))) == pytest.approx(2.5)
    assert float(pipe.F_bar(1.0)) == pytest.approx(p.beta / (p.eps * 500.0))
    # divergence speed: T - M U^2 + EI k^2 = 0
    assert pipe.critical_speeds(1)[0] == pytest.approx(np.sqrt((500.0 + 9e8 * 2.8e-8 * (np.pi / 1.5) ** 2) / 0.54))
    assert float(pipe.displacement(0.01)) == pytest.approx(1.5 * 0.01 * np.sqrt(2))
    assert float(pipe.displacement(0.01, mode=1, xi=0.25)) == pytest.approx(1.5 * 0.01)


@pytest.mark.parametrize("field, value, fragment", [
    ("T", 0.0, "T=0.0 is outside the valid range (0, inf) (the scaling of Eq. (10) divides by the tension)"),
    ("T", -5.0, "T=-5.0 is outside"), ("E", 0.0, "E=0.0 is outside"), ("M", -1.0, "M=-1.0 is outside"),
    ("L", float("nan"), "L=nan must be a finite number"), ("I", True, "I=True must be a real number"),
    ("E_star", -1.0, "E_star=-1.0 is outside the valid range [0, inf)"), ("U", -2.0, "U=-2.0 is outside"),
])
def test_from_physical_refuses_bad_properties(field, value, fragment):
    with pytest.raises(ValueError) as e:
        _pipe(**{field: value})
    assert fragment in str(e.value)


def test_curves_in_si_units_and_csv():
    pipe = _pipe()
    pr = primary(Model(pipe.params), 1)
    Fb = float(pipe.F_bar(0.3))
    c = pr.frequency_response(Fb, (-0.3, 0.6))
    si = pipe.curve(c, pr)
    np.testing.assert_allclose(si.x, pipe.hertz(pr.Omega(c.x)))
    np.testing.assert_allclose(si.a, c.a * 1.5 * np.sqrt(2))
    rows = list(csv.DictReader(l for l in si.to_csv().splitlines() if not l.startswith("#")))
    assert list(rows[0]) == ["frequency_Hz", "displacement_m", "stable", "point"]
    assert sum(r["point"] == "curve" for r in rows) == len(c.x)
    assert sum(r["point"] == "fold" for r in rows) == len(c.folds_x)
    b = pr.branches(np.linspace(-0.2, 0.6, 9), Fb)
    rows = list(csv.DictReader(io.StringIO(b.to_csv())))
    assert list(rows[0]) == ["sigma", "branch", "a", "stable"]
    assert len(rows) == int(np.isfinite(b.a).sum())
    for r in rows:
        i = int(np.argmin(abs(b.x - float(r["sigma"]))))
        assert float(r["a"]) == pytest.approx(b.a[i, int(r["branch"])], rel=1e-9)
        assert int(r["stable"]) == int(b.stable[i, int(r["branch"])])


def test_csv_writer_checks_the_path(tmp_path):
    b = primary(M1, 1).branches(np.linspace(-0.1, 0.1, 3), 10.0)
    with pytest.raises(ValueError, match="is a directory"):
        b.to_csv(tmp_path)
    with pytest.raises(ValueError, match="does not exist"):
        b.to_csv(tmp_path / "nope" / "x.csv")
    out = tmp_path / "x.csv"
    out.write_text("old")
    b.to_csv(out, header="two\nlines")
    text = out.read_text()
    assert text.startswith("# two\n# lines\nsigma,branch,a,stable\n")   # an existing file is overwritten


# ---------------------------------------------------------------- validity
def test_no_validity_warning_at_the_papers_primary_parameters():
    with warnings.catch_warnings():
        warnings.simplefilter("error", ValidityWarning)
        pr = primary(Model(Params()), 1)
        pr.frequency_response(10.0, (-0.3, 0.25))
        pr.force_response(0.1, 200.0)


def test_validity_warnings_name_what_fails():
    sb = subharmonic(M1, 1, Lambda=1.0, convention="derived")
    with pytest.warns(ValidityWarning, match=r"nonlinear frequency shift 3c_n2 a\^2/\(8 omega_n\^2\) reaches 0\.4"):
        sb.amplitudes(4.0)
    with pytest.warns(ValidityWarning, match="damping mu/omega"):
        primary(Model(Params(eta_bar=40.0, alpha=0.8), n_modes=1), 1)
    with pytest.warns(ValidityWarning, match="stiffness shift"):
        superharmonic(M1, 1, Lambda=2.5)
    with pytest.warns(ValidityWarning, match="hard response"):
        superharmonic(Model(Params(u=3.0, xi0=0.25, alpha=0.3), n_modes=2), 2, Lambda=1.0)


def test_overdamped_and_negative_frequency_are_refused():
    with pytest.raises(ValueError, match="overdamped"):
        primary(Model(Params(eta_bar=400.0), n_modes=1), 1)
    pr = primary(M1, 1)
    with pytest.raises(ValueError, match=r"sigma=-5.0 is outside the valid range \(-3\.59"):
        pr.amplitudes(-5.0, 10.0)
    with pytest.raises(ValueError, match="Omega must be positive"):
        superharmonic(M1, 1, Lambda=1.0).amplitudes(-4.0)


# ---------------------------------------------------------------- integrate
def test_integrate_is_one_entry_point_with_a_result_object():
    assert fracpipe.integrate is fracpipe.simulate.integrate
    r = integrate(M2, 5.0, 0.01, F=50.0, Omega=3.6)
    assert r.success and r.method == "cq" and "500 steps" in r.message
    assert r.t.shape == (501,) and r.y.shape == (501, 1, 2) and r.v.shape == (1, 2)
    g = integrate(M2, 5.0, 0.01, F=50.0, Omega=3.6, method="gl")
    np.testing.assert_allclose(g.y[-1], r.y[-1], atol=2e-3 * np.abs(r.y).max())
    with pytest.raises(ValueError, match="method='rk4' is not valid: choose one of 'cq', 'gl'"):
        integrate(M2, 5.0, 0.01, method="rk4")
    with pytest.raises(ValueError, match="'memory' is not an option of method='gl'"):
        integrate(M2, 5.0, 0.01, method="gl", memory="fft")


# ---------------------------------------------------------------- the curated API and the README
def test_curated_api_and_its_docstring():
    for name in fracpipe.__all__:
        assert hasattr(fracpipe, name), name
    for part in ("model", "mms", "hb", "simulate", "curves", "maps", "figures", "cli", "checks"):
        assert f"fracpipe.{part}" in fracpipe.__doc__, part


def test_readme_names_only_what_exists():
    text = (ROOT / "README.md").read_text()
    names = set(re.findall(r"`(fracpipe(?:\.[A-Za-z_][A-Za-z0-9_]*)+)", text))
    assert len(names) > 10
    import importlib
    for dotted in sorted(names):
        parts = dotted.split(".")
        obj = None
        for i in range(len(parts), 0, -1):
            try:
                obj = importlib.import_module(".".join(parts[:i]))
            except ImportError:
                continue
            for attr in parts[i:]:
                obj = getattr(obj, attr)
            break
        assert obj is not None, dotted
    # every module of the package is in the map
    modules = {".".join(p.relative_to(ROOT).with_suffix("").parts) for p in (ROOT / "fracpipe").rglob("*.py")
               if p.name not in ("__init__.py", "__main__.py")}
    missing = [m for m in sorted(modules) if f"`{m}`" not in text]
    assert missing == []


def test_benchmarks_import_only_what_exists():
    # the benchmarks are run by hand, not by CI: their fracpipe imports are checked here so a
    # renamed entry point cannot break them silently
    import ast
    import importlib
    bench = sorted((ROOT / "benchmarks").glob("*.py"))
    assert bench
    for path in bench:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("fracpipe"):
                mod = importlib.import_module(node.module)
                for alias in node.names:
                    assert hasattr(mod, alias.name), f"{path.name}: {node.module}.{alias.name}"
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.startswith("fracpipe"):
                        importlib.import_module(alias.name)
