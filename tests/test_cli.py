"""The command line, run as a user would: a subprocess."""
import csv
import subprocess
import sys

import pytest


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "fracpipe", *args], capture_output=True, text=True, cwd=cwd)


def test_help_for_each_subcommand():
    for sub in ([], ["figure"], ["curve"], ["simulate"]):
        r = run(*sub, "--help")
        assert r.returncode == 0 and "usage" in r.stdout


@pytest.mark.parametrize("ext", ["png", "svg", "pdf"])
def test_figure_written(tmp_path, ext):
    out = tmp_path / f"f8.{ext}"
    r = run("figure", "8", "--convention", "paper", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert out.exists() and out.stat().st_size > 1000
    assert "fold forces F = [49.2, 65.47]" in r.stdout


def test_curve_csv_columns_and_values(tmp_path):
    out = tmp_path / "c.csv"
    r = run("curve", "primary", "--vs", "F", "--alpha", "0.3", "--sigma", "0.1", "--from", "50", "--to", "60",
            "--n", "3", "--convention", "paper", "--csv", str(out))
    assert r.returncode == 0, r.stderr
    lines = out.read_text().splitlines()
    assert lines[0].startswith("#") and "dimensionless" in lines[0]
    rows = list(csv.DictReader(l for l in lines if not l.startswith("#")))
    assert list(rows[0].keys()) == ["F", "branch", "a", "stable"]
    at50 = [r_ for r_ in rows if float(r_["F"]) == 50.0]
    assert len(at50) == 3 and [r_["stable"] for r_ in at50] == ["1", "0", "1"]  # hysteresis between the folds
    from fracpipe import Model, Params, primary
    ref = primary(Model(Params(alpha=0.3)), convention="paper").amplitudes(0.1, 50.0)
    assert [float(r_["a"]) for r_ in at50] == pytest.approx(list(ref), rel=1e-9)


def test_curve_secondary_vs_beta_to_stdout():
    r = run("curve", "subharmonic", "--vs", "beta", "--u", "2", "--sigma", "3", "--n", "4", "--convention", "derived")
    assert r.returncode == 0, r.stderr
    header = [l for l in r.stdout.splitlines() if not l.startswith("#")][0]
    assert header == "beta,branch,a,stable"


@pytest.mark.parametrize("args, fragment", [
    (["curve", "primary", "--alpha", "1.5"], "alpha=1.5 is outside the valid range (0, 1]"),
    (["curve", "primary", "--u", "3.5"], "u_cr1 = 3.29691"),
    (["curve", "primary", "--vs", "Lambda"], "--vs Lambda is for the secondary resonances"),
    (["curve", "superharmonic", "--Lambda", "-1"], "Lambda=-1 is outside the valid range [0, 1e+30]"),
    (["curve", "primary", "--mode", "2"], "mode 2 is not excited"),
    (["figure", "30"], "N=30 is outside the valid range [2, 26]"),
    (["figure", "4", "--out", "x.gif"], "must end in .png, .svg or .pdf"),
    (["curve", "primary", "--n", "1"], "--n=1 is outside the valid range [2, 2000000]"),
    (["curve", "primary", "--alpha", "abc"], "invalid float value: 'abc'"),
    # every option is used by the subcommand or refused
    (["curve", "primary", "--sigma", "0.2"], "--sigma is not used when sigma is swept"),
    (["curve", "primary", "--Lambda", "1"], "--Lambda is not used by the primary resonance"),
    (["curve", "superharmonic", "--vs", "F", "--F", "3"], "--F is not used when the excitation is swept"),
    (["curve", "subharmonic", "--vs", "Lambda", "--Lambda", "1"], "--Lambda is not used when the excitation"),
    (["simulate", "--Omega", "6", "--sweep-n", "3", "--down"], "--sweep-n, --down are not used with --Omega"),
])
def test_bad_arguments_give_one_line_errors(args, fragment):
    r = run(*args)
    assert r.returncode == 2
    assert fragment in r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_simulate_single_frequency():
    r = run("simulate", "--n-modes", "1", "--Omega", "6.9", "--settle", "100", "--measure", "10", "--steps", "64")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.strip().splitlines()
    assert lines[0] == "Omega,sigma(Omega-omega_1),mode,amplitude,drift,success"
    amp = float(lines[1].split(",")[3])
    from fracpipe import Model, Params, primary
    pr = primary(Model(Params(), n_modes=1), convention="derived")
    (a_mms,) = pr.amplitudes(6.9 - pr.omega, 10.0)
    assert amp == pytest.approx(a_mms, rel=0.1)


def test_a_refused_argument_is_answered_before_the_heavy_parts_load():
    # the packages load their parts on first use: the arguments are checked without SciPy's
    # root finders and integrators, numba or matplotlib (benchmarks/bench_cli.py times it),
    # a figure's parameters each in its range before the figures are imported
    code = ("import sys, fracpipe.cli\n"
            "assert fracpipe.cli.main(['curve', 'primary', '--F', 'nan']) == 2\n"
            "assert fracpipe.cli.main(['figure', '0']) == 2\n"
            "assert fracpipe.cli.main(['figure', '4', '--alpha', '1.5']) == 2\n"
            "heavy = ('numba', 'scipy.optimize', 'scipy.integrate', 'scipy.special', 'matplotlib')\n"
            "print(sorted(m for m in heavy if m in sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-1000:]
    assert r.stdout.strip() == "[]", r.stdout
    assert "--F" in r.stderr and "N=0" in r.stderr
    assert "alpha=1.5 is outside the valid range (0, 1]" in r.stderr


def test_the_lazy_packages_give_the_same_names_in_any_import_order():
    # the analyses share their modules' names: fracpipe.mms.primary is the function however
    # the module was first imported, and every public name resolves
    code = ("import fracpipe.mms.primary, fracpipe.mms.subharmonic\n"
            "from fracpipe.mms.superharmonic import SuperharmonicResonance\n"
            "import fracpipe, fracpipe.mms as mms, fracpipe.model as model\n"
            "assert callable(mms.primary) and mms.primary.__module__ == 'fracpipe.mms.primary'\n"
            "assert callable(mms.superharmonic) and callable(fracpipe.subharmonic)\n"
            "from fracpipe.mms import primary\n"
            "assert primary is fracpipe.primary is mms.primary\n"
            "assert fracpipe.linear is model.linear and model.fractional.__name__ == 'fracpipe.model.fractional'\n"
            "assert set(fracpipe.__all__) <= set(dir(fracpipe)) and set(mms.__all__) <= set(dir(mms))\n"
            "ns = {}\n"
            "exec('from fracpipe import *', ns)\n"
            "assert all(n in ns for n in fracpipe.__all__)\n"
            "print('ok')")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr[-1500:]
