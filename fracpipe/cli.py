"""Command line: ``python -m fracpipe {figure,curve,simulate} …``.

Every quantity is dimensionless (Eq. (10) of the paper).  Bad arguments give a
one-line error naming the flag and its valid range, and exit status 2.
"""
from __future__ import annotations

import argparse
import csv
import io
import sys

import numpy as np

from .galerkin import Model
from .params import Params

PARAM_FLAGS = ("eps", "gamma", "chi", "eta_bar", "beta", "u", "alpha", "xi0")


class CLIError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise CLIError(f"{self.prog}: {message}")


def _add_params(p):
    g = p.add_argument_group("pipe parameters (Eq. (10); defaults are the paper's)")
    d = Params()
    for name in PARAM_FLAGS:
        g.add_argument(f"--{name.replace('_', '-')}", dest=name, type=float, default=getattr(d, name),
                       help=f"{name} (default {getattr(d, name):g})")
    g.add_argument("--n-modes", type=int, default=2, help="Galerkin modes (default 2)")


def _params(ns, **override):
    kw = {k: getattr(ns, k) for k in PARAM_FLAGS}
    kw.update(override)
    return Params(**kw)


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
    import matplotlib
    matplotlib.use("Agg")
    from .figures import paper_figure

    if not 2 <= ns.number <= 26:
        raise CLIError(f"figure: N={ns.number} is outside the valid range [2, 26]")
    out = ns.out or f"paper-fig-{ns.number}.png"
    ext = out.rsplit(".", 1)[-1].lower() if "." in out else ""
    if ext not in ("png", "svg", "pdf"):
        raise CLIError(f"figure: --out={out!r} must end in .png, .svg or .pdf")
    res = paper_figure(ns.number, ns.convention)
    res.fig.savefig(out, dpi=150)
    print(res.summary)
    print(f"wrote {out}")


# ------------------------------------------------------------------ curve
def _grid(ns, default):
    lo = default[0] if ns.start is None else ns.start
    hi = default[1] if ns.stop is None else ns.stop
    if not hi > lo:
        raise CLIError(f"curve: --from={lo:g} must be below --to={hi:g}")
    if ns.n < 2:
        raise CLIError(f"curve: --n={ns.n} is outside the valid range [2, inf)")
    return np.linspace(lo, hi, ns.n)


def cmd_curve(ns):
    from .resonance import primary
    from .secondary import subharmonic, superharmonic

    p = _params(ns)
    model = Model(p, n_modes=ns.n_modes)
    kind, vs = ns.kind, ns.vs
    param_vs = vs in PARAM_FLAGS
    if kind == "primary":
        if vs == "Lambda":
            raise CLIError("curve: --vs Lambda is for the secondary resonances; use --vs F for primary")
        res = primary(model, ns.mode, ns.convention)
        if vs == "sigma":
            x = _grid(ns, (-0.3, 0.4))
            b = res.branches(x, ns.F)
        elif vs == "F":
            x = _grid(ns, (0.0, 100.0))
            b = res.branches(ns.sigma, x, name="F")
        elif param_vs:
            b = res.response_vs(vs, _grid(ns, _param_default(vs)), ns.sigma, ns.F)
        else:
            raise CLIError(f"curve: --vs {vs} is not valid for primary: sigma, F or a parameter")
    else:
        make = superharmonic if kind == "superharmonic" else subharmonic
        res = make(model, ns.mode, ns.Lambda, ns.convention)
        if vs == "sigma":
            b = res.branches(_grid(ns, (-0.5, 1.0) if kind == "superharmonic" else (-2.5, 5.0)))
        elif vs == "Lambda":
            b = res.response_vs_Lambda(_grid(ns, (0.0, 2.0)), ns.sigma)
        elif param_vs:
            b = res.response_vs(vs, _grid(ns, _param_default(vs)), ns.sigma)
        else:
            raise CLIError(f"curve: --vs {vs} is not valid for {kind}: sigma, Lambda or a parameter")
    buf = io.StringIO()
    buf.write(f"# fracpipe {kind} resonance, mode {ns.mode}, convention {ns.convention}; all quantities dimensionless "
              "(Eq. (10)): a = modal amplitude of psi_n, sigma = detuning, F = force amplitude F-bar, "
              "Lambda = hard-excitation amplitude\n")
    buf.write("# params: " + ", ".join(f"{k}={getattr(p, k):g}" for k in PARAM_FLAGS) + "\n")
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([b.name, "branch", "a", "stable"])
    for i, xv in enumerate(b.x):
        for j in range(b.a.shape[1]):
            if np.isfinite(b.a[i, j]):
                w.writerow([f"{xv:.10g}", j, f"{b.a[i, j]:.10g}", int(b.stable[i, j])])
    if ns.csv:
        with open(ns.csv, "w") as fh:
            fh.write(buf.getvalue())
        print(f"wrote {ns.csv} ({int(np.isfinite(b.a).sum())} points)")
    else:
        sys.stdout.write(buf.getvalue())


def _param_default(name):
    return {"beta": (0.05, 0.95), "alpha": (0.05, 1.0), "u": (0.0, 3.2), "xi0": (0.05, 0.95),
            "eta_bar": (0.1, 3.0), "eps": (0.001, 0.02), "gamma": (0.5, 2.0), "chi": (0.0, 2.0)}[name]


# ------------------------------------------------------------------ simulate
def cmd_simulate(ns):
    from .simulate import steady_response

    p = _params(ns)
    model = Model(p, n_modes=ns.n_modes)
    model.require_subcritical()
    w1 = float(model.omega[0])
    if ns.Omega is not None:
        Omegas = [ns.Omega]
    else:
        if ns.sweep_n < 1:
            raise CLIError(f"simulate: --sweep-n={ns.sweep_n} is outside the valid range [1, inf)")
        Omegas = list(w1 + np.linspace(ns.sigma_from, ns.sigma_to, ns.sweep_n))
        if ns.down:
            Omegas = Omegas[::-1]
    if any(W <= 0 for W in Omegas):
        raise CLIError("simulate: --Omega must be positive")
    if ns.settle < 1 or ns.measure < 1:
        raise CLIError("simulate: --settle and --measure are numbers of periods, >= 1")
    y0 = v0 = None
    print("Omega,sigma(Omega-omega_1),mode,amplitude,drift")
    for i, W in enumerate(Omegas):
        ss = steady_response(model, ns.F, W, settle_periods=ns.settle, measure_periods=ns.measure,
                             steps_per_period=ns.steps, y0=y0, v0=v0)
        y0, v0 = ss.y[0], ss.v[0]  # continue the sweep from the previous state
        for j in range(model.n_modes):
            print(f"{W:.8g},{W - w1:.8g},{j + 1},{ss.amplitude[0, j]:.8g},{ss.drift[0, j]:.2e}")
        _progress(i, len(Omegas), "simulate")


def build_parser():
    ap = _Parser(prog="fracpipe", description="Reproduce the paper's figures and curves from the command line.")
    sub = ap.add_subparsers(dest="cmd", required=True, parser_class=_Parser)
    f = sub.add_parser("figure", help="regenerate paper figure N (2-26)", description="Regenerate paper figure N.")
    f.add_argument("number", type=int, metavar="N", help="figure number, 2-26")
    f.add_argument("--convention", choices=("both", "paper", "derived"), default="both")
    f.add_argument("--out", help="output file (.png, .svg or .pdf; default paper-fig-N.png)")
    f.set_defaults(func=cmd_figure)

    c = sub.add_parser("curve", help="steady-state branches with stability, as CSV",
                       description="Steady-state amplitudes with stability flags (1 stable, 0 unstable) as CSV.")
    c.add_argument("kind", choices=("primary", "superharmonic", "subharmonic"))
    c.add_argument("--vs", default="sigma", help="swept variable: sigma, F (primary), Lambda (secondary) or a "
                   "parameter (" + ", ".join(PARAM_FLAGS) + ")")
    c.add_argument("--from", dest="start", type=float, help="start of the sweep")
    c.add_argument("--to", dest="stop", type=float, help="end of the sweep")
    c.add_argument("--n", type=int, default=201, help="number of sweep points (default 201)")
    c.add_argument("--mode", type=int, default=1)
    c.add_argument("--sigma", type=float, default=0.1, help="detuning when sigma is not swept")
    c.add_argument("--F", type=float, default=10.0, help="force amplitude F-bar (primary)")
    c.add_argument("--Lambda", type=float, default=1.0, help="hard-excitation amplitude (secondary)")
    c.add_argument("--convention", choices=("paper", "derived", "gyroscopic"), default="paper",
                   help="gyroscopic: primary only, coupling at order one")
    c.add_argument("--csv", help="write the CSV here instead of standard output")
    _add_params(c)
    c.set_defaults(func=cmd_curve)

    s = sub.add_parser("simulate", help="steady-state amplitudes by direct time integration",
                       description="Integrate the Galerkin ODEs (Grünwald-Letnikov memory) to steady state.")
    s.add_argument("--Omega", type=float, help="one forcing frequency")
    s.add_argument("--sigma-from", type=float, default=-0.1, help="sweep: first sigma = Omega - omega_1")
    s.add_argument("--sigma-to", type=float, default=0.1, help="sweep: last sigma")
    s.add_argument("--sweep-n", type=int, default=5, help="sweep: number of frequencies")
    s.add_argument("--down", action="store_true", help="sweep downwards")
    s.add_argument("--F", type=float, default=10.0)
    s.add_argument("--settle", type=int, default=300, help="forcing periods to settle")
    s.add_argument("--measure", type=int, default=20, help="forcing periods to measure")
    s.add_argument("--steps", type=int, default=128, help="steps per forcing period")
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
    except CLIError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0
