"""The paper's Figs. 2–26, each computed from its caption's parameters, or from yours.

``paper_figure(n, params=None, convention=None)`` returns a :class:`FigureResult` with the
matplotlib figure, a fixed-format text summary of its key numbers (what nbval regresses) and
the numbers behind it in ``data``.  The chapters, the gallery and the command line all draw
their figures from here, so each figure is defined once (:data:`FIGURES`).

``params`` replaces the caption's common parameters: a :class:`~fracpipe.Params` replaces
them all, a dict replaces some (it may also hold the figure's excitation numbers, e.g.
``{"u": 1.5, "F": 20}``); the figure's swept parameter still varies.  ``convention`` is a
name or a sequence of names of :data:`fracpipe.mms.CONVENTIONS`; by default a figure draws
the printed equations (``"paper"``, the reproduction) beside the corrected analyses
(``"gyroscopic"``, which the time integration confirms, and ``"derived"`` where it differs).
"""
from __future__ import annotations

import os

import dataclasses
import warnings
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Callable

import numpy as np

from .. import checks
from ..mms import free_decay, primary, subharmonic, superharmonic
from ..mms import resolve as resolve_convention
from ..mms.validity import ValidityWarning, strength
from ..model import Model, Params, linear
from ..simulate import integrate
from . import style

__all__ = ["FigureResult", "FigureSpec", "FIGURES", "paper_figure", "BASE", "fmt"]

C = style.COLORS
#: the paper's common parameters (§3.3: ε = 0.005, γ = χ = 1)
BASE = Params(eps=0.005, gamma=1.0, chi=1.0, eta_bar=1.0, u=2.0, beta=0.7, xi0=0.5, alpha=0.5)
SUP = BASE.replace(u=3.0)
ALPHAS = (0.3, 0.5, 0.7, 1.0)
ETAS = (0.5, 1.0, 1.5, 2.0)
US_PRIMARY = (0.0, 1.0, 2.0, 2.5, 3.0, 3.2)
US_SEC = (1.0, 2.0, 2.5, 3.0)
SQ2 = np.sqrt(2) / 2
LAM_SUP = np.linspace(0.0, 2.0, 401)
SIG_SUB = np.linspace(-2.5, 5.0, 1501)
LAM_SUB = np.linspace(0.0, 5.0, 1001)
ALL = ("paper", "derived", "gyroscopic")       # the printed equations beside the corrected analyses
SECONDARY_DEFAULT = ("paper", "gyroscopic")   # at a fixed Λ "derived" draws the same curves as "paper"


@dataclass(frozen=True)
class FigureResult:
    """A computed paper figure.

    Attributes
    ----------
    number : int
    fig : matplotlib.figure.Figure
    summary : str
        Key numbers, one per line, fixed significant digits; a last ``validity:`` line
        reports the strongest :class:`~fracpipe.ValidityWarning` the figure raised.
    data : dict
        The numbers behind the summary (peaks, folds, bounds …), keyed by convention.
    conventions : tuple of str
        The conventions drawn.
    params : Params
        The common parameters used.
    fixed : dict
        The excitation numbers used (F̄, σ, Λ …).
    """

    number: int
    fig: object
    summary: str
    data: dict = field(default_factory=dict)
    conventions: tuple = ()
    params: Params = None
    fixed: dict = field(default_factory=dict)

    @property
    def convention(self) -> str:
        """The conventions drawn, as one label ("same" where the figure does not depend on them)."""
        return ", ".join(self.conventions) if self.conventions else "same"

    def savefig(self, path, **kwargs):
        """Write the figure (png, svg, pdf …) rendered under the book's style, whatever the user's
        matplotlibrc; a file is replaced whole or not at all (:mod:`fracpipe.output`)."""
        from ..output import atomic
        if hasattr(path, "write"):
            with style.context():
                self.fig.savefig(path, **kwargs)
            return
        fmt = kwargs.pop("format", None) or os.path.splitext(os.fspath(path))[1].lstrip(".").lower() or "png"
        with atomic(path, "path", binary=True) as fh, style.context():
            self.fig.savefig(fh, format=fmt, **kwargs)


@dataclass(frozen=True)
class FigureSpec:
    """How one figure is made: ``build(params, conventions, **fixed) -> (fig, lines, data)``.

    ``base`` holds the caption's parameters, ``fixed`` its other numbers, ``conventions``
    what it draws by default (empty where the figure does not depend on the convention).
    """

    build: Callable
    chapter: str
    short: str
    base: Params
    fixed: dict = field(default_factory=dict)
    conventions: tuple = ALL


def fmt(x):
    """Fixed-format list of numbers (4 significant digits)."""
    return "[" + ", ".join(f"{v:.4g}" for v in np.atleast_1d(x)) + "]"


def _label(conv, convs):
    return f"{conv:8s}"


# ------------------------------------------------------------------ linear analysis and validation
def fig2(p, convs):
    fig, ax = style.figure()
    lines = ["alpha   nu (MMS)     a(10) MMS   a(10) sim   a(end) MMS  a(end) sim  max rel. err (tau>5)"]
    data = {}
    for i, al in enumerate((0.25, 0.5, 0.75, 1.0)):
        m1 = Model(p.replace(alpha=al), n_modes=1)
        fd = free_decay(m1, a0=1.0)
        sol = integrate(m1, 40.0, 0.004, method="gl", y0=[1.0])
        y = sol.y[:, 0, 0]
        pk = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])) + 1
        tp, ap = sol.t[pk], y[pk]
        ax.plot(sol.t, y, color=C[i], lw=0.3, alpha=0.5)
        ax.plot(tp, ap, "o", ms=2, color=C[i])
        ax.plot(sol.t, fd.amplitude(sol.t), color=C[i], lw=1.6, label=fr"$\alpha={al}$")
        late = tp > 5
        err = float(np.max(np.abs(ap[late] / fd.amplitude(tp[late]) - 1)))
        data[al] = dict(nu=fd.nu, err=err)
        lines.append(f"{al:5.2f} {fd.nu:11.5f} {float(fd.amplitude(10.0)):11.5f} {np.interp(10, tp, ap):11.5f} "
                     f"{float(fd.amplitude(tp[-1])):11.5f} {ap[-1]:11.5f} {err:12.4f}")
    style.finish(ax, r"$\tau$", "response amplitude $a$")
    ax.set_xlim(0, 40)
    return fig, lines, data


def fig3(p, convs):
    m3 = Model(p, n_modes=2)
    u = np.linspace(0.0, 8.0, 801)
    sw = linear.sweep_velocity(m3, u)
    thr = linear.instability_thresholds(m3, 8.0)
    fig, (ax1, ax2) = style.figure(ncols=2)
    for j in range(2):
        ax1.plot(u, sw.frequencies[:, j], color=C[j], label=f"branch {j + 1}")
        ax2.plot(u, sw.dampings[:, j], color=C[j], label=f"branch {j + 1}")
        ax2.plot(u, sw.s[:, j].real, color=C[j], lw=0.8, ls=":")
    for t in thr:
        for ax in (ax1, ax2):
            ax.axvline(t.u, color="0.5", lw=0.6, ls="--")
    style.finish(ax1, "$u$", r"frequency Im $s$")
    style.finish(ax2, "$u$", r"damping Re $s$")
    ax2.set_ylim(-3, 3)
    lines = ["instability thresholds (bisected):"]
    lines += [f"  u = {t.u:.6f}  {t.kind:16s} unstable eigenvalues above: {t.n_unstable}" for t in thr]
    lines.append("closed form u_cr,n = sqrt(1 + gamma (n pi)^2): " + ", ".join(f"{x:.6f}" for x in m3.critical_velocities))
    for uu in (0.0, 2.0, 3.0):
        i = int(np.argmin(abs(u - uu)))
        lines.append(f"  u = {uu:3.1f}: Im s = {sw.frequencies[i, 0]:.5f}, {sw.frequencies[i, 1]:.5f};"
                     f" Re s = {sw.dampings[i, 0]:.5f}, {sw.dampings[i, 1]:.5f}")
    return fig, lines, dict(thresholds=[t.u for t in thr])


# ------------------------------------------------------------------ primary resonance
def _primary_family(p, convs, key, values, F, window, labels):
    """Frequency responses at F̄ for a family of one parameter, panels by convention group."""
    fig, panels = style.convention_panels(convs)
    peaks = {}
    for ax, group in panels:
        # the corrected analyses resonate lower on the two-mode model: a wider window on the left
        lo, hi = window if all(resolve_convention(c).printed for c in group) else (window[0] - 0.2, window[1])
        for conv in group:
            for i, v in enumerate(values):
                pr = primary(Model(p.replace(**{key: v})), 1, convention=conv)
                st = style.line_style(conv, group)
                plotting_label = labels(v) if conv == group[-1] else None
                style.plot_curve(ax, pr.frequency_response(F, (lo, hi)), C[i], plotting_label, **st)
                peaks[conv, v] = pr.peak(F)
        style.finish(ax, r"$\sigma$", "$a$")
    return fig, peaks


def _peaks_figure(p, convs, key, values, F, window, labels, fmt):
    """A family of primary curves and one line per peak, ``fmt`` formatting the swept value."""
    fig, peaks = _primary_family(p, convs, key, values, F, window, labels)
    lines = [f"{key}={format(v, fmt)} {_label(conv, convs)}: sigma_peak = {s:.5f}, a_peak = {a:.5f}"
             for (conv, v), (s, a) in peaks.items()]
    return fig, lines, dict(peaks=peaks)


def fig4(p, convs, F=10.0):
    return _peaks_figure(p, convs, "alpha", ALPHAS, F, (-0.15, 0.25), lambda v: fr"$\alpha={v}$", "4.2f")


def fig5(p, convs, F=10.0):
    fig, axes = style.figure(ncols=2)
    pk = {}
    for n, ax in zip((1, 2), axes):
        for k, conv in enumerate(convs):
            pr = primary(Model(p), n, convention=conv)
            s_pk = pr.peak(F)[0]
            w = 0.15 if n == 1 else 1.2
            style.plot_curve(ax, pr.frequency_response(F, (s_pk - w, s_pk + w)), C[k], f"{conv}")
            pk[n, conv] = pr.peak(F)
        style.finish(ax, r"$\sigma$", "$a$", title=fr"mode {n}: $\Omega = \omega_{n} + \sigma$")
    lines = [f"mode {n} {_label(conv, convs)}: sigma_peak = {s:.5f}, a_peak = {a:.5g}" for (n, conv), (s, a) in pk.items()]
    ratio = {conv: pk[1, conv][1] / pk[2, conv][1] for conv in convs}
    lines.append("peak ratio mode1/mode2 = " + ", ".join(f"{ratio[c]:.4g} ({c})" for c in convs))
    return fig, lines, dict(peaks=pk, ratio=ratio)


def _beta_grid():
    return np.linspace(0.05, 0.95, 181)


def fig6(p, convs, sigma=0.1, F=10.0):
    beta = _beta_grid()
    fig, panels = style.convention_panels(convs)
    curves = {}
    lines = ["alpha conv     a(0.05)   a(0.5)    a(0.95)   max #roots  beta-range with 3 roots"]
    for ax, group in panels:
        for conv in group:
            for i, al in enumerate(ALPHAS):
                b = primary(Model(p.replace(alpha=al)), 1, convention=conv).response_vs("beta", beta, sigma, F)
                style.plot_branches(ax, b, C[i], fr"$\alpha={al}$" if conv == group[-1] else None,
                                    **style.line_style(conv, group))
                curves[conv, al] = b
                lo = np.nanmin(b.a, axis=1)
                three = b.x[b.count == 3]
                rng = f"[{three.min():.3f}, {three.max():.3f}]" if three.size else "none"
                lines.append(f"{al:4.1f} {conv:8s} {lo[0]:8.5f} {lo[90]:9.5f} {lo[-1]:9.5f} {b.count.max():6d}       {rng}")
        style.finish(ax, r"$\beta$", "$a$")
    return fig, lines, dict(curves=curves, beta=beta)


def fig7(p, convs, sigma=0.1, F=10.0):
    beta = _beta_grid()
    fig, axes = style.figure(ncols=2)
    lines = []
    for n, ax in zip((1, 2), axes):
        for k, conv in enumerate(convs):
            b = primary(Model(p), n, convention=conv).response_vs("beta", beta, sigma, F)
            style.plot_branches(ax, b, C[k], conv)
            lo = np.nanmin(b.a, axis=1)
            lines.append(f"mode {n} {conv:8s}: a(0.05) = {lo[0]:.5f}, a(0.5) = {lo[90]:.5f}, a(0.95) = {lo[-1]:.5f}, "
                         f"decreasing: {bool(np.all(np.diff(lo) < 0))}")
        style.finish(ax, r"$\beta$", "$a$", title=f"mode {n}")
    return fig, lines, {}


def fig8(p, convs, sigma=0.1):
    fig, panels = style.convention_panels(convs)
    folds = {}
    for ax, group in panels:
        for conv in group:
            Fmax = 100.0 / resolve_convention(conv).force_factor   # the same curves, whatever the force factor
            st = style.line_style(conv, group)
            for i, al in enumerate(ALPHAS):
                pr = primary(Model(p.replace(alpha=al)), 1, convention=conv)
                style.plot_curve(ax, pr.force_response(sigma, Fmax), C[i], fr"$\alpha={al}$" if conv == group[-1]
                                 else None, **st)
                Ff, af = pr.force_folds(sigma), pr.force_fold_amplitudes(sigma)
                folds[conv, al] = (Ff, af)
                if Ff.size == 2 and st["alpha"] == 1.0:
                    style.jump_arrow(ax, Ff[1], af[1], pr.amplitudes(sigma, Ff[1] * 1.0001).max(), C[i])
                    style.jump_arrow(ax, Ff[0], af[0], pr.amplitudes(sigma, Ff[0] * 0.9999).min(), C[i])
        style.finish(ax, r"$\bar F$", "$a$")
    lines = [f"alpha={al:.1f} {_label(conv, convs)}: fold forces F = {fmt(Ff)}, amplitudes at folds a = {fmt(af)}"
             for (conv, al), (Ff, af) in folds.items()]
    printed = [c for c in convs if resolve_convention(c).printed]
    if printed and (printed[0], 0.3) in folds and folds[printed[0], 0.3][0].size == 2:
        Fp = folds[printed[0], 0.3][0]
        err = np.abs(Fp / np.array([48.0, 67.0]) - 1)
        lines.append(f"{printed[0]} convention vs the text's 48 and 67: relative errors {err[0]*100:.2f} % and "
                     f"{err[1]*100:.2f} %; within 5 %: {bool(np.all(err < 0.05))}")
    return fig, lines, dict(folds=folds)


def fig9(p, convs, F=10.0):
    return _peaks_figure(p, convs, "eta_bar", ETAS, F, (-0.15, 0.3), lambda v: fr"$\bar\eta={v}$", "3.1f")


def fig10(p, convs, F=10.0):
    fig, peaks = _primary_family(p, convs, "u", US_PRIMARY, F, (-0.15, 0.3), lambda v: f"$u={v}$")
    lines = [f"u_cr1 = {Model(p).u_cr1:.5f}"]
    lines += [f"u={uu:3.1f}: sigma_peak = {s:.5f}, a_peak = {a:.5f} ({conv})" for (conv, uu), (s, a) in peaks.items()]
    return fig, lines, dict(peaks=peaks, u=US_PRIMARY)


# ------------------------------------------------------------------ superharmonic resonance
def _prefix(conv, convs):
    """At a fixed Λ the own-mode conventions coincide: the first of them keeps the paper's
    (convention-free) summary line, the others are labelled."""
    first = next((c for c in convs if not resolve_convention(c).gyroscopic), None)
    return "" if conv == first else f"{conv}: "


def _sup_sigma_family(p, convs, key, values, Lambda, labels, window=(-0.4, 0.8)):
    fig, panels = style.convention_panels(convs)
    pk, lines = {}, []
    for ax, group in panels:
        for conv in group:
            for i, v in enumerate(values):
                sh = superharmonic(Model(p.replace(**{key: v})), 1, Lambda=Lambda, convention=conv)
                style.plot_curve(ax, sh.frequency_response(window), C[i], labels(v) if conv == group[-1] else None,
                                 **style.line_style(conv, group))
                pk[conv, v] = sh.peak()
                lines.append(f"{_prefix(conv, convs)}{key}={v:.1f}: peak sigma = {pk[conv, v][0]:.5f}, "
                             f"a = {pk[conv, v][1]:.5f}" + (f"; folds sigma = {fmt(sh.frequency_folds()[0])}"
                                                            if key == "alpha" else ""))
        style.finish(ax, r"$\sigma$", "$a$")
    return fig, lines, dict(peaks=pk)


def fig11(p, convs, Lambda=1.0):
    return _sup_sigma_family(p, convs, "alpha", ALPHAS, Lambda, lambda v: fr"$\alpha={v}$")


def fig12(p, convs, Lambda1=SQ2, Lambda2=1.0):
    fig, panels = style.convention_panels(convs)
    pk, lines, ratio = {}, [], {}
    for ax, group in panels:
        for conv in group:
            for n, L in ((1, Lambda1), (2, Lambda2)):
                sh = superharmonic(Model(p), n, Lambda=L, convention=conv)
                pk[conv, n] = sh.peak()
                style.plot_curve(ax, sh.frequency_response((pk[conv, n][0] - 0.8, pk[conv, n][0] + 0.8)), C[n - 1],
                                 fr"mode {n}, $\Lambda_{n}={L:.4g}$" if conv == group[-1] else None,
                                 **style.line_style(conv, group))
                lines.append(f"{_prefix(conv, convs)}mode {n}: Lambda = {L:.5f}, peak sigma = {pk[conv, n][0]:.5f}, "
                             f"a = {pk[conv, n][1]:.5f}, folds = {fmt(sh.frequency_folds()[0])}")
            ratio[conv] = pk[conv, 2][1] / pk[conv, 1][1]
            lines.append(f"{_prefix(conv, convs)}peak ratio mode2/mode1 = {ratio[conv]:.4f}; peak shift mode2 - mode1 = "
                         f"{pk[conv, 2][0] - pk[conv, 1][0]:.4f}")
        style.finish(ax, r"$\sigma$", "$a$")
    return fig, lines, dict(peaks=pk, ratio=ratio)


def _sup_vs_lambda(p, convs, key, values, sigma):
    fig, panels = style.convention_panels(convs)
    lines = [f"{key:5s}  a(L=0.5)   a(L=1)    a(L=1.5)   a(L=2)   max over Lambda<=2"]
    for ax, group in panels:
        for conv in group:
            for i, v in enumerate(values):
                b = superharmonic(Model(p.replace(**{key: v})), 1, Lambda=1.0, convention=conv).response_vs_Lambda(LAM_SUP, sigma)
                label = (fr"$\alpha={v}$" if key == "alpha" else f"${key}={v}$") if conv == group[-1] else None
                style.plot_branches(ax, b, C[i], label, **style.line_style(conv, group))
                lo = np.nanmin(b.a, axis=1)
                lines.append(f"{_prefix(conv, convs)}{v:4.1f} {lo[100]:9.5f} {lo[200]:9.5f} {lo[300]:9.5f} "
                             f"{lo[400]:9.5f} {np.nanmax(b.a):9.5f}")
        style.finish(ax, r"$\Lambda_1$", "$a$")
    return fig, lines, {}


def fig13(p, convs, sigma=0.5):
    return _sup_vs_lambda(p, convs, "alpha", ALPHAS, sigma)


def fig14(p, convs, sigma=0.3, Lambda=1.0):
    beta = _beta_grid()
    fig, panels = style.convention_panels(convs)
    curves, lines = {}, []
    for ax, group in panels:
        for conv in group:
            for i, al in enumerate(ALPHAS):
                b = superharmonic(Model(p.replace(alpha=al)), 1, Lambda=Lambda, convention=conv).response_vs("beta", beta, sigma)
                style.plot_branches(ax, b, C[i], fr"$\alpha={al}$" if conv == group[-1] else None,
                                    **style.line_style(conv, group))
                curves[conv, al] = np.nanmin(b.a, axis=1)
                c = curves[conv, al]
                lines.append(f"{_prefix(conv, convs)}alpha={al:.1f}: a(0.05) = {c[0]:.5f}, a(0.5) = {c[90]:.5f}, "
                             f"a(0.95) = {c[-1]:.5f}, max #roots = {b.count.max()}")
        style.finish(ax, r"$\beta$", "$a$")
    return fig, lines, dict(curves=curves)


def fig15(p, convs, sigma=0.3, Lambda1=SQ2, Lambda2=1.0):
    beta = np.linspace(0.02, 0.95, 931)
    fig, panels = style.convention_panels(convs)
    lines, turns = [], {}
    for ax, group in panels:
        for conv in group:
            cur = {}
            for n, L in ((1, Lambda1), (2, Lambda2)):
                b = superharmonic(Model(p), n, Lambda=L, convention=conv).response_vs("beta", beta, sigma)
                style.plot_branches(ax, b, C[n - 1], f"mode {n}" if conv == group[-1] else None,
                                    **style.line_style(conv, group))
                cur[n] = np.nanmin(b.a, axis=1)
            i2 = int(np.argmax(cur[2]))
            turns[conv] = float(beta[i2])
            ax.axvline(turns[conv], color=C[1], lw=0.6, ls=":")
            pre = _prefix(conv, convs)
            lines += [f"{pre}mode 1: increasing over the whole range: {bool(np.all(np.diff(cur[1]) > 0))}; "
                      f"a(0.05) = {np.interp(0.05, beta, cur[1]):.5f}, a(0.95) = {cur[1][-1]:.5f}",
                      f"{pre}mode 2: maximum a = {cur[2][i2]:.5f} at beta = {turns[conv]:.3f}; decreasing beyond it: "
                      f"{bool(np.all(np.diff(cur[2][i2:]) < 0))}"]
        style.finish(ax, r"$\beta$", "$a$")
    return fig, lines, dict(turn=turns)


def fig16(p, convs, Lambda=1.0):
    return _sup_sigma_family(p, convs, "eta_bar", ETAS, Lambda, lambda v: fr"$\bar\eta={v}$")


def fig17(p, convs, Lambda=1.0):
    return _sup_sigma_family(p, convs, "u", US_SEC, Lambda, lambda v: f"$u={v}$")


def fig18(p, convs, sigma=0.5):
    return _sup_vs_lambda(p, convs, "u", US_SEC, sigma)


# ------------------------------------------------------------------ subharmonic resonance
def _sub_sigma_panel(ax, sb, color, label, st):
    style.plot_branches(ax, sb.branches(SIG_SUB), color, label, **st)
    s_min, a_min = sb.existence_point()
    if SIG_SUB[0] <= s_min <= SIG_SUB[-1]:
        style.mark_folds(ax, [s_min], [a_min], color)
    return s_min


def _sub_sigma_family(p, convs, key, values, Lambda, sigma_at=4.0, mode_lambda=None):
    fig, panels = style.convention_panels(convs)
    smin, amps, lines = {}, {}, []
    for ax, group in panels:
        for conv in group:
            st = style.line_style(conv, group)
            if mode_lambda:
                for mode, L in mode_lambda:
                    sb = subharmonic(Model(p), mode, Lambda=L, convention=conv)
                    smin[conv, mode] = _sub_sigma_panel(ax, sb, C[mode - 1], f"mode {mode}" if conv == group[-1]
                                                        else None, st)
                    lines.append(f"{conv:8s} mode {mode} (Lambda={L:.4f}): sigma_min = {smin[conv, mode]:.5f}")
            else:
                for i, v in enumerate(values):
                    sb = subharmonic(Model(p.replace(**{key: v})), 1, Lambda=Lambda, convention=conv)
                    lab = {"alpha": fr"$\alpha={v}$", "eta_bar": fr"$\bar\eta={v}$", "u": f"$u={v}$"}[key]
                    smin[conv, v] = _sub_sigma_panel(ax, sb, C[i], lab if conv == group[-1] else None, st)
                    amps[conv, v] = sb.amplitudes(sigma_at)
                    lines.append(f"{conv:8s} {key}={v:.1f}: sigma_min = {smin[conv, v]:.5f}; "
                                 f"a(sigma={sigma_at:g}) = {fmt(amps[conv, v])}")
        style.finish(ax, r"$\sigma$", "$a$")
    return fig, lines, dict(smin=smin, amps=amps)


def _ivals(iv):
    return ", ".join(f"[{lo:.4g}, {hi:.4g}]" for lo, hi in iv) or "none"


def _sub_vs_lambda(p, convs, key, values, sigma):
    fig, panels = style.convention_panels(convs)
    iv, amps, lines = {}, {}, []
    for ax, group in panels:
        for conv in group:
            for i, v in enumerate(values):
                sb = subharmonic(Model(p.replace(**{key: v})), 1, Lambda=1.0, convention=conv)
                b = sb.response_vs_Lambda(LAM_SUB, sigma)
                lab = (fr"$\alpha={v}$" if key == "alpha" else f"$u={v}$") if conv == group[-1] else None
                style.plot_branches(ax, b, C[i], lab, **style.line_style(conv, group))
                iv[conv, v] = sb.existence_Lambda(sigma)
                amps[conv, v] = sb.amplitudes(sigma)
                lines.append(f"{conv:8s} {key}={v:.1f}: nontrivial for Lambda in {_ivals(iv[conv, v])}; "
                             f"a(Lambda=1) = {fmt(amps[conv, v])}")
        style.finish(ax, r"$\Lambda_1$", "$a$")
    return fig, lines, dict(ivals=iv, amps=amps)


def fig19(p, convs, Lambda=1.0):
    return _sub_sigma_family(p, convs, "alpha", ALPHAS, Lambda)


def fig20(p, convs, Lambda1=SQ2, Lambda2=1.0):
    return _sub_sigma_family(p, convs, None, None, None, mode_lambda=((1, Lambda1), (2, Lambda2)))


def fig21(p, convs, sigma=4.0):
    return _sub_vs_lambda(p, convs, "alpha", ALPHAS, sigma)


def _sub_vs_beta(p, convs, families, sigma):
    beta = _beta_grid()
    fig, panels = style.convention_panels(convs)
    lines = []
    for ax, group in panels:
        for conv in group:
            for i, (label, mode, L, pp) in enumerate(families):
                b = subharmonic(Model(pp), mode, Lambda=L, convention=conv).response_vs("beta", beta, sigma)
                style.plot_branches(ax, b, C[i], label if conv == group[-1] else None, **style.line_style(conv, group))
                has = beta[np.isfinite(b.a[:, 1])]
                rng = f"[{has.min():.3f}, {has.max():.3f}]" if has.size else "none"
                lines.append(f"{conv:8s} {label}: nontrivial for beta in {rng}")
        style.finish(ax, r"$\beta$", "$a$")
    return fig, lines, {}


def fig22(p, convs, sigma=0.3, Lambda=1.0):
    return _sub_vs_beta(p, convs, [(f"alpha={al}", 1, Lambda, p.replace(alpha=al)) for al in ALPHAS], sigma)


def fig23(p, convs, sigma=0.3, Lambda1=SQ2, Lambda2=1.0):
    return _sub_vs_beta(p, convs, [("mode 1", 1, Lambda1, p), ("mode 2", 2, Lambda2, p)], sigma)


def fig24(p, convs, Lambda=1.0):
    return _sub_sigma_family(p, convs, "eta_bar", ETAS, Lambda)


def fig25(p, convs, Lambda=1.0):
    return _sub_sigma_family(p, convs, "u", US_SEC, Lambda)


def fig26(p, convs, sigma=4.0):
    return _sub_vs_lambda(p, convs, "u", US_SEC, sigma)


_S = SECONDARY_DEFAULT
#: figure number -> how it is made (builder, chapter, short caption, caption parameters, numbers, conventions)
FIGURES = {
    2: FigureSpec(fig2, "linear", "free-vibration decay for several alpha", BASE.replace(u=1.6), {}, ()),
    3: FigureSpec(fig3, "linear", "eigenvalues versus flow velocity",
                  Params(alpha=1.0, chi=1.0, beta=0.2, eps=0.005, eta_bar=1.0, gamma=1.0), {}, ()),
    4: FigureSpec(fig4, "primary", "primary response, several alpha", BASE, {"F": 10.0}),
    5: FigureSpec(fig5, "primary", "primary response, modes 1 and 2", BASE.replace(xi0=0.25, alpha=0.5), {"F": 10.0}),
    6: FigureSpec(fig6, "primary", "primary response versus beta, several alpha", BASE, {"sigma": 0.1, "F": 10.0}),
    7: FigureSpec(fig7, "primary", "primary response versus beta, modes 1 and 2", BASE.replace(alpha=0.3, xi0=0.25),
                  {"sigma": 0.1, "F": 10.0}),
    8: FigureSpec(fig8, "primary", "primary response versus force: hysteresis", BASE, {"sigma": 0.1}),
    9: FigureSpec(fig9, "primary", "primary response, several eta_bar", BASE.replace(alpha=0.5), {"F": 10.0}),
    10: FigureSpec(fig10, "primary", "primary response, several u", BASE.replace(alpha=0.5), {"F": 10.0}),
    11: FigureSpec(fig11, "superharmonic", "superharmonic response, several alpha", SUP, {"Lambda": 1.0}, _S),
    12: FigureSpec(fig12, "superharmonic", "superharmonic response, modes 1 and 2", SUP.replace(xi0=0.25, alpha=0.3),
                   {"Lambda1": SQ2, "Lambda2": 1.0}, _S),
    13: FigureSpec(fig13, "superharmonic", "superharmonic response versus Lambda, several alpha",
                   SUP.replace(eta_bar=2.0), {"sigma": 0.5}, _S),
    14: FigureSpec(fig14, "superharmonic", "superharmonic response versus beta", BASE.replace(u=2.0),
                   {"sigma": 0.3, "Lambda": 1.0}, _S),
    15: FigureSpec(fig15, "superharmonic", "superharmonic response versus beta, modes 1 and 2",
                   BASE.replace(xi0=0.25, alpha=0.7, u=2.0), {"sigma": 0.3, "Lambda1": SQ2, "Lambda2": 1.0}, _S),
    16: FigureSpec(fig16, "superharmonic", "superharmonic response, several eta_bar", SUP, {"Lambda": 1.0}, _S),
    17: FigureSpec(fig17, "superharmonic", "superharmonic response, several u", SUP, {"Lambda": 1.0}, _S),
    18: FigureSpec(fig18, "superharmonic", "superharmonic response versus Lambda, several u", SUP.replace(eta_bar=2.0),
                   {"sigma": 0.5}, _S),
    19: FigureSpec(fig19, "subharmonic", "subharmonic response, several alpha", SUP, {"Lambda": 1.0}),
    20: FigureSpec(fig20, "subharmonic", "subharmonic response, modes 1 and 2", SUP.replace(xi0=0.25, alpha=0.3),
                   {"Lambda1": SQ2, "Lambda2": 1.0}),
    21: FigureSpec(fig21, "subharmonic", "subharmonic response versus Lambda, several alpha", SUP.replace(eta_bar=2.0),
                   {"sigma": 4.0}),
    22: FigureSpec(fig22, "subharmonic", "subharmonic response versus beta, several alpha", BASE.replace(u=2.0),
                   {"sigma": 0.3, "Lambda": 1.0}),
    23: FigureSpec(fig23, "subharmonic", "subharmonic response versus beta, modes 1 and 2",
                   BASE.replace(xi0=0.25, alpha=0.3, u=2.0), {"sigma": 0.3, "Lambda1": SQ2, "Lambda2": 1.0}),
    24: FigureSpec(fig24, "subharmonic", "subharmonic response, several eta_bar", SUP, {"Lambda": 1.0}),
    25: FigureSpec(fig25, "subharmonic", "subharmonic response, several u", SUP, {"Lambda": 1.0}),
    26: FigureSpec(fig26, "subharmonic", "subharmonic response versus Lambda, several u", SUP.replace(eta_bar=2.0),
                   {"sigma": 4.0}),
}


def _merge(spec, params):
    """The figure's (Params, fixed numbers) with the user's ``params`` applied."""
    if params is None:
        return spec.base, dict(spec.fixed)
    if isinstance(params, Params):
        return params, dict(spec.fixed)
    if isinstance(params, dict):
        fields = set(spec.base.to_dict())
        extra = set(params) - fields - set(spec.fixed)
        if extra:
            raise ValueError(f"params has {', '.join(sorted(map(repr, extra)))}, which this figure does not use: "
                             f"give Params fields ({', '.join(sorted(fields))}) or the figure's numbers "
                             f"({', '.join(sorted(spec.fixed)) or 'none'})")
        fixed = dict(spec.fixed)
        for k in set(params) & set(spec.fixed):
            fixed[k] = checks.real(params[k], k)
        return spec.base.replace(**{k: v for k, v in params.items() if k in fields}), fixed
    raise ValueError(f"params must be a fracpipe.Params, a dict of its fields, or None; got {type(params).__name__}")


def _conventions(spec, convention):
    if not spec.conventions:
        if convention is not None:
            resolve_convention(convention)  # still refuse a bad name
        return ()
    if convention is None:
        return spec.conventions
    items = [convention] if isinstance(convention, str) or not np.iterable(convention) else list(convention)
    if not items:
        raise ValueError("convention=() is empty: give a name or a sequence of names")
    names = []
    for c in items:
        name = resolve_convention(c).name
        if name not in names:
            names.append(name)
    return tuple(names)


@lru_cache(maxsize=64)
def _cached(n, p, convs, fixed_items):
    spec = FIGURES[n]
    fixed = dict(fixed_items)
    with style.context(), warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ValidityWarning)
        fig, lines, data = spec.build(p, convs, **fixed)
    ours = [w for w in caught if issubclass(w.category, ValidityWarning)]
    for w in caught:
        if not issubclass(w.category, ValidityWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    lines = list(lines)
    for conv in convs or (None,):  # the strongest warning of each convention
        mine = [w for w in ours if conv is None or getattr(w.message, "convention", None) == conv]
        if mine:
            worst = max(mine, key=lambda w: strength(w.message))
            lines.append(f"validity [{conv or 'all'}]: {worst.message}")
    return FigureResult(n, fig, "\n".join(lines), data, convs, p, fixed)


def paper_figure(n: int, params=None, convention=None) -> FigureResult:
    """Compute paper figure ``n`` (2 … 26).

    Parameters
    ----------
    n : int
        Figure number of the paper.
    params : Params or dict, optional
        Replaces the caption's common parameters (a dict replaces only the fields it names,
        and may also set the figure's numbers, e.g. ``"F"``, ``"sigma"``, ``"Lambda"``); the
        figure's swept parameter still varies.  Default: the caption's.
    convention : str or sequence of str, optional
        The conventions to draw (:data:`fracpipe.mms.CONVENTIONS`).  Default: the printed
        equations beside the corrected analyses (see the module text); Figs. 2 and 3 do not
        depend on it.

    Results are cached per (n, params, convention): do not modify the returned figure in
    place if you call again.  ValidityWarnings raised while computing are summarised in the
    last line of ``summary`` instead of being emitted.

    Raises
    ------
    ValueError
        For a figure number outside 2 … 26, an unknown convention, or params the figure
        cannot use.
    """
    if isinstance(n, (bool, np.bool_)) or not isinstance(n, (int, np.integer)) or n not in FIGURES:
        raise ValueError(f"figure number {checks.show(n)} is outside the valid range: an integer in [2, 26]")
    spec = FIGURES[int(n)]
    p, fixed = _merge(spec, params)
    return _cached(int(n), p, _conventions(spec, convention), tuple(sorted(fixed.items())))
