"""Command line: ``python -m fracpipe {figure,curve,simulate} …``.

Every quantity is dimensionless (Eq. (10) of the paper).  Bad arguments give a one-line
error naming the flag and its valid range, and exit status 2; output paths are checked
before any computation; an existing output file is overwritten.
"""
from __future__ import annotations

import argparse
import contextlib
import sys

import numpy as np

from . import checks
from .output import atomic, check_path
from .mms import CONVENTIONS, DEFAULT
from .model import Model, Params
from .model.modes import SUPPORTS

PARAM_FLAGS = ("eps", "gamma", "chi", "eta_bar", "beta", "u", "alpha", "xi0")


class CLIError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise CLIError(f"{self.prog}: {message}")


def _number(text):
    """A finite real number (argparse type): 'nan', 'inf' and words are refused with the value."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid float value: {text!r}") from None
    if not np.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    try:
        return int(text)                       # an integer as typed, so that messages show it as given
    except ValueError:
        return v


def _count(text):
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid int value: {text!r}") from None


def _add_params(p, defaults=True):
    title = "pipe parameters (Eq. (10); " + ("defaults are the paper's)" if defaults else "default: the figure's caption)")
    g = p.add_argument_group(title)
    d = Params()
    for name in PARAM_FLAGS:
        g.add_argument(f"--{name.replace('_', '-')}", dest=name, type=_number,
                       default=getattr(d, name) if defaults else None,
                       help=f"{name} (default {getattr(d, name):g})" if defaults else name)
    if defaults:                    # a paper figure fixes its own number of modes (its caption's)
        g.add_argument("--n-modes", type=_count, default=2, help="Galerkin modes (default 2)")
        g.add_argument("--supports", choices=SUPPORTS, default="pinned-pinned",
                       help="end conditions, x = 0 first (default pinned-pinned, the paper's)")


def _params(ns):
    return Params(**{k: getattr(ns, k) for k in PARAM_FLAGS})


def _output(path, flag):
    try:
        return check_path(path, flag)
    except ValueError as e:
        raise CLIError(str(e)) from None


def _progress(i, n, label):
    if sys.stderr.isatty():
        width = 30
        done = int(width * (i + 1) / n)
        sys.stderr.write(f"\r{label} [{'#' * done}{'.' * (width - done)}] {i + 1}/{n}")
        if i + 1 == n:
            sys.stderr.write("\n")
        sys.stderr.flush()


# ------------------------------------------------------------------ figure
def cmd_figure(ns):
    if not 2 <= ns.number <= 26:
        raise CLIError(f"figure: N={ns.number} is outside the valid range [2, 26]")
    out = f"paper-fig-{ns.number}.png" if ns.out is None else ns.out
    ext = out.rsplit(".", 1)[-1].lower() if "." in out else ""
    if ext not in ("png", "svg", "pdf"):
        raise CLIError(f"figure: --out={out!r} must end in .png, .svg or .pdf")
    _output(out, "--out")
    given = {k: getattr(ns, k) for k in PARAM_FLAGS if getattr(ns, k) is not None}
    Params().replace(**given)            # each value in its range, before the figures are imported
    import matplotlib
    matplotlib.use("Agg")
    from .figures import paper_figure

    res = paper_figure(ns.number, params=given or None, convention=ns.convention)
    res.savefig(out, dpi=150)
    print(res.summary)
    print(f"wrote {out}")


# ------------------------------------------------------------------ curve
def _grid(ns, default):
    lo = default[0] if ns.start is None else ns.start
    hi = default[1] if ns.stop is None else ns.stop
    if not hi > lo:
        raise CLIError(f"curve: --from={lo:g} must be below --to={hi:g}")
    if not 2 <= ns.n <= ns.max_points:
        raise CLIError(f"curve: --n={ns.n} is outside the valid range [2, {ns.max_points}] "
                       "(raise the upper limit with --max-points)")
    return np.linspace(lo, hi, ns.n)


def _param_default(name):
    return {"beta": (0.05, 0.95), "alpha": (0.05, 1.0), "u": (0.0, 3.2), "xi0": (0.05, 0.95),
            "eta_bar": (0.1, 3.0), "eps": (0.001, 0.02), "gamma": (0.5, 2.0), "chi": (0.0, 2.0)}[name]


def cmd_curve(ns):
    from .mms import primary, subharmonic, superharmonic

    if ns.csv is not None:
        _output(ns.csv, "--csv")
    p = _params(ns)
    model = Model(p, n_modes=ns.n_modes, supports=ns.supports)
    ns.mode = model.require_mode(ns.mode)          # (before any method indexes the modes with it)
    kind, vs = ns.kind, ns.vs
    param_vs = vs in PARAM_FLAGS
    _curve_options(ns)
    if ns.sigma is None:
        ns.sigma = 0.1
    if ns.method != "mms":
        if ns.convention != DEFAULT:
            raise CLIError(f"curve: --convention {ns.convention} applies to --method mms only; --method "
                           f"{ns.method} solves the Galerkin model itself")
        b = _exact_curve(ns, model)
    elif kind == "primary":
        if vs == "Lambda":
            raise CLIError("curve: --vs Lambda is for the secondary resonances; use --vs F for primary")
        res = primary(model, ns.mode, convention=ns.convention)
        F = 10.0 if ns.F is None else ns.F
        if vs == "sigma":
            b = res.branches(_grid(ns, (-0.3, 0.4)), F)
        elif vs == "F":
            b = res.branches(ns.sigma, _grid(ns, (0.0, 100.0)), name="F")
        elif param_vs:
            b = res.response_vs(vs, _grid(ns, _param_default(vs)), ns.sigma, F)
        else:
            raise CLIError(f"curve: --vs {vs} is not valid for primary: sigma, F or a parameter")
    else:
        make = superharmonic if kind == "superharmonic" else subharmonic
        if ns.F is not None and ns.Lambda is not None:
            raise CLIError("curve: give --Lambda (held fixed) or --F (held fixed), not both")
        res = make(model, ns.mode, Lambda=ns.Lambda, convention=ns.convention, F=ns.F)
        if vs == "sigma":
            b = res.branches(_grid(ns, (-0.5, 1.0) if kind == "superharmonic" else (-2.5, 5.0)))
        elif vs == "Lambda":
            b = res.response_vs_Lambda(_grid(ns, (0.0, 2.0)), ns.sigma)
        elif vs == "F":
            b = res.response_vs_force(_grid(ns, (0.0, 5000.0)), ns.sigma)
        elif param_vs:
            b = res.response_vs(vs, _grid(ns, _param_default(vs)), ns.sigma)
        else:
            raise CLIError(f"curve: --vs {vs} is not valid for {kind}: sigma, Lambda, F or a parameter")
    method = {"hb": "harmonic balance (exact periodic response)",
              "simulate": "time integration (stable states reached sweeping up and down)"}.get(
        ns.method, f"multiple scales, convention {ns.convention}")
    header = (f"fracpipe {kind} resonance, mode {ns.mode}, {method}; all quantities dimensionless (Eq. (10)): "
              "a = modal amplitude of psi_n, sigma = detuning, F = force amplitude F-bar, Lambda = hard-excitation "
              "amplitude\nparams: " + ", ".join(f"{k}={getattr(p, k):g}" for k in PARAM_FLAGS)
              + f"; n_modes={ns.n_modes}, supports={ns.supports}")
    if ns.csv is not None:
        b.to_csv(ns.csv, header=header)
        print(f"wrote {ns.csv} ({int(np.isfinite(b.a).sum())} points)")
    else:
        sys.stdout.write(b.to_csv(header=header))


def _unused(given, why, cmd):
    """Refuse the options in ``given`` (flag -> value, None when not given) that were given."""
    bad = [flag for flag, v in given.items() if v is not None]
    if bad:
        raise CLIError(f"{cmd}: {', '.join(bad)} {'is' if len(bad) == 1 else 'are'} not used {why}")


def _curve_options(ns):
    """Refuse the options of ``curve`` that this sweep would not use."""
    vs = ns.vs
    if vs == "sigma":
        _unused({"--sigma": ns.sigma}, "when sigma is swept (--vs sigma)", "curve")
    if ns.kind == "primary":
        _unused({"--Lambda": ns.Lambda}, "by the primary resonance (its excitation is --F)", "curve")
    if vs in ("F", "Lambda"):
        _unused({"--F": ns.F, "--Lambda": ns.Lambda} if ns.kind != "primary" else {"--F": ns.F},
                f"when the excitation is swept (--vs {vs})", "curve")


def _exact_curve(ns, model):
    """The curve of ``--method hb`` or ``simulate``: the resonance's own frequency or force
    response by that method (the same columns for both); the force F̄ drives them, and for the
    secondary resonances a ``--Lambda`` is turned into F̄ at the middle of the range by the
    default convention's link."""
    from .mms import force_from_Lambda, primary, subharmonic, superharmonic
    from .resonances import RESONANCES
    kind, vs, meth = ns.kind, ns.vs, ns.method
    r = RESONANCES[kind]
    w = float(model.omega[ns.mode - 1]) if model.c1[ns.mode - 1] > 0 else float("nan")
    n = None if meth == "hb" else ns.n
    opts = dict(ds_max=1.0 / max(ns.n, 2)) if meth == "hb" else {}

    def force(sigma):
        if ns.F is not None:
            return ns.F
        if kind == "primary":
            return 10.0
        return abs(float(force_from_Lambda(model, 1.0 if ns.Lambda is None else ns.Lambda,
                                           r.Omega(sigma, w), ns.mode)))

    if vs == "sigma":
        x = _grid(ns, {"primary": (-0.3, 0.4), "superharmonic": (-0.5, 1.0), "subharmonic": (-2.5, 5.0)}[kind])
        F = force(0.5 * (x[0] + x[-1]))
        if kind == "primary":
            return primary(model, ns.mode).frequency_response(F, (x[0], x[-1]), n, method=meth, **opts)
        make = superharmonic if kind == "superharmonic" else subharmonic
        return make(model, ns.mode, F=F).frequency_response((x[0], x[-1]), n, method=meth, **opts)
    if vs == "F":
        x = _grid(ns, (0.0, 100.0) if kind == "primary" else (0.0, 5000.0))
        res = primary(model, ns.mode) if kind == "primary" else \
            (superharmonic if kind == "superharmonic" else subharmonic)(model, ns.mode, F=float(x[-1]))
        return res.force_response(ns.sigma, float(x[-1]), n, method=meth, **opts)
    if vs in model.params.to_dict() and meth == "hb":
        from .hb import continue_curve, solve
        x = _grid(ns, _param_default(vs))
        m0 = model.replace(**{vs: float(x[0])})
        start = solve(m0, force(ns.sigma), r.Omega(ns.sigma, float(m0.omega[ns.mode - 1])), period=r.period)
        br = continue_curve(start, vs, float(x[-1]), bounds=(float(x[0]), float(x[-1])), ds_max=1.0 / max(ns.n, 2))
        return br.curve(ns.mode, r.harmonic, name=vs)
    raise CLIError(f"curve: --vs {vs} is not valid for --method {meth}: sigma, F"
                   + (" or a parameter" if meth == "hb" else "")
                   + " (the exact methods are driven by the force F, not by Lambda)")


# ------------------------------------------------------------------ simulate
def cmd_simulate(ns):
    if ns.csv is not None:
        _output(ns.csv, "--csv")
    p = _params(ns)
    model = Model(p, n_modes=ns.n_modes, supports=ns.supports)
    model.require_subcritical()
    w1 = float(model.omega[0])
    sweep = {"--sigma-from": ns.sigma_from, "--sigma-to": ns.sigma_to, "--sweep-n": ns.sweep_n,
             "--down": ns.down or None}
    if ns.Omega is not None:
        _unused(sweep, "with --Omega (one frequency, no sweep)", "simulate")
        Omegas = [ns.Omega]
    else:
        s0 = -0.1 if ns.sigma_from is None else ns.sigma_from
        s1 = 0.1 if ns.sigma_to is None else ns.sigma_to
        count = 5 if ns.sweep_n is None else ns.sweep_n
        if not 1 <= count <= 10_000:
            raise CLIError(f"simulate: --sweep-n={count} is outside the valid range [1, 10000]")
        Omegas = list(w1 + np.linspace(s0, s1, count))
        if ns.down:
            Omegas = Omegas[::-1]
    if any(W <= 0 for W in Omegas):
        raise CLIError("simulate: --Omega (or omega_1 + sigma) must be positive")
    if ns.settle < 0 or ns.measure < 1:
        raise CLIError("simulate: --settle (>= 0) and --measure (>= 1) are numbers of periods")
    if ns.steps < 4:
        raise CLIError(f"simulate: --steps={ns.steps} is outside the valid range [4, inf) (steps per period)")
    checks.real(ns.F, "--F")
    limits = {} if ns.max_steps is None else {"max_steps": ns.max_steps}
    # the run with the longest step (the lowest Omega) is checked before anything is written
    # (the integrator imported only now: the checks above need neither numba nor SciPy)
    from .simulate import MAX_OMEGA_H, check_run, omega_max, steady_response
    T = 2 * np.pi / min(Omegas)
    w_max = omega_max(model)
    if w_max * T / ns.steps > MAX_OMEGA_H:
        need = int(np.ceil(w_max * T / MAX_OMEGA_H))
        raise CLIError(f"simulate: --steps={ns.steps} per period gives dt = {T / ns.steps:.4g} at Omega = "
                       f"{min(Omegas):.6g}, outside the accurate range of the stepper (omega_max*dt = "
                       f"{w_max * T / ns.steps:.3g} > {MAX_OMEGA_H:g}, omega_max = {w_max:.4g}); use --steps >= {need}")
    try:
        check_run(model, (ns.settle + 2 * ns.measure) * T, T / ns.steps, method=ns.method, **limits)
    except ValueError as e:
        raise CLIError("simulate: " + str(e).replace("pass max_steps=", "pass --max-steps")) from None
    y0 = v0 = None
    header = "Omega,sigma(Omega-omega_1),mode,amplitude,drift,success\n"
    # to --csv: streamed into a temporary file that replaces the destination only when the whole
    # sweep has succeeded (an error or Ctrl-C leaves the old file as it was)
    with (atomic(ns.csv, "--csv") if ns.csv is not None else contextlib.nullcontext(sys.stdout)) as out:
        out.write(header)
        for i, W in enumerate(Omegas):
            ss = steady_response(model, ns.F, W, settle_periods=ns.settle, measure_periods=ns.measure,
                                 steps_per_period=ns.steps, y0=y0, v0=v0, method=ns.method, **limits)
            y0, v0 = ss.y[0], ss.v[0]  # continue the sweep from the previous state
            for j in range(model.n_modes):
                out.write(f"{W:.8g},{W - w1:.8g},{j + 1},{ss.amplitude[0, j]:.8g},{ss.drift[0, j]:.2e},"
                          f"{int(ss.success)}\n")
            out.flush()
            _progress(i, len(Omegas), "simulate")
    if ns.csv is not None:
        print(f"wrote {ns.csv}")


def build_parser():
    ap = _Parser(prog="fracpipe", description="Reproduce the paper's figures and curves from the command line.")
    sub = ap.add_subparsers(dest="cmd", required=True, parser_class=_Parser)
    conv_help = (f"multiple-scales convention: {', '.join(CONVENTIONS)} (default {DEFAULT}, the analysis the "
                 "time integration confirms; paper = the printed equations)")

    f = sub.add_parser("figure", help="regenerate paper figure N (2-26)",
                       description="Regenerate paper figure N, with its caption's parameters unless given.")
    f.add_argument("number", type=_count, metavar="N", help="figure number, 2-26")
    f.add_argument("--convention", action="append", choices=tuple(CONVENTIONS),
                   help="convention(s) to draw (repeat for several; default: the printed equations beside the "
                        "corrected analyses)")
    f.add_argument("--out", help="output file (.png, .svg or .pdf; default paper-fig-N.png; an existing file is "
                                 "overwritten)")
    _add_params(f, defaults=False)
    f.set_defaults(func=cmd_figure)

    c = sub.add_parser("curve", help="steady-state branches with stability, as CSV",
                       description="Steady-state amplitudes with stability flags (1 stable, 0 unstable) as CSV.")
    c.add_argument("kind", choices=("primary", "superharmonic", "subharmonic"))
    c.add_argument("--vs", default="sigma", help="swept variable: sigma, F, Lambda (secondary) or a "
                   "parameter (" + ", ".join(PARAM_FLAGS) + ")")
    c.add_argument("--from", dest="start", type=_number, help="start of the sweep")
    c.add_argument("--to", dest="stop", type=_number, help="end of the sweep")
    c.add_argument("--n", type=_count, default=201, help="number of sweep points (default 201)")
    c.add_argument("--max-points", type=_count, default=checks.MAX_POINTS,
                   help=f"largest --n accepted (default {checks.MAX_POINTS})")
    c.add_argument("--mode", type=_count, default=1)
    c.add_argument("--sigma", type=_number, default=None, help="detuning when sigma is not swept (default 0.1)")
    c.add_argument("--F", type=_number, default=None,
                   help="force amplitude F-bar (primary: default 10; secondary: hold F fixed instead of Lambda)")
    c.add_argument("--Lambda", type=_number, default=None,
                   help="hard-excitation amplitude held fixed (secondary; default 1)")
    c.add_argument("--convention", choices=tuple(CONVENTIONS), default=DEFAULT, help=conv_help)
    c.add_argument("--method", choices=("mms", "hb", "simulate"), default="mms",
                   help="mms: multiple scales (fast, first order; the default); hb: harmonic balance, the exact "
                        "periodic response of the Galerkin model with certified Floquet stability; simulate: the "
                        "stable states time integration reaches at --n values, sweeping up and down (--convention "
                        "is for mms only)")
    c.add_argument("--csv", help="write the CSV here instead of standard output (an existing file is overwritten)")
    _add_params(c)
    c.set_defaults(func=cmd_curve)

    s = sub.add_parser("simulate", help="steady-state amplitudes by direct time integration",
                       description="Integrate the Galerkin ODEs to steady state and measure the forcing harmonic.")
    s.add_argument("--Omega", type=_number, help="one forcing frequency")
    s.add_argument("--sigma-from", type=_number, default=None,
                   help="sweep: first sigma = Omega - omega_1 (default -0.1)")
    s.add_argument("--sigma-to", type=_number, default=None, help="sweep: last sigma (default 0.1)")
    s.add_argument("--sweep-n", type=_count, default=None, help="sweep: number of frequencies (default 5)")
    s.add_argument("--down", action="store_true", help="sweep downwards")
    s.add_argument("--F", type=_number, default=10.0)
    s.add_argument("--settle", type=_count, default=300, help="forcing periods to settle")
    s.add_argument("--measure", type=_count, default=20, help="forcing periods to measure")
    s.add_argument("--steps", type=_count, default=128, help="steps per forcing period")
    s.add_argument("--method", choices=("cq", "gl"), default="cq",
                   help="cq: the fast O(N) integrator (default); gl: the O(N^2) Grunwald-Letnikov reference")
    s.add_argument("--max-steps", type=_count, default=None, help="raise the limit on the number of steps")
    s.add_argument("--csv", help="write the CSV here instead of standard output (an existing file is overwritten)")
    _add_params(s)
    s.set_defaults(func=cmd_simulate)
    return ap


def main(argv=None):
    ap = build_parser()
    try:
        ns = ap.parse_args(argv)
        if getattr(ns, "n_modes", 1) < 1:
            raise CLIError(f"--n-modes={ns.n_modes} is outside the valid range [1, inf)")
        ns.func(ns)
    except (CLIError, ValueError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except MemoryError:
        print("error: out of memory: reduce the size of the computation", file=sys.stderr)
        return 2
    except Exception as e:  # an internal error: one line, never a traceback
        print(f"error: internal error ({type(e).__name__}): {e}", file=sys.stderr)
        return 1
    return 0
