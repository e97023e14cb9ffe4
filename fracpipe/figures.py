"""The paper's Figs. 2–26, each computed from the captions' parameters.

``paper_figure(n, convention)`` returns a :class:`FigureResult` with the matplotlib
figure, a fixed-format text summary of its key numbers (what nbval regresses) and
the underlying numbers in ``data``.  The chapters, the gallery and the command line
all draw their figures from here, so each figure is defined once.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from . import linear, plotting
from .free import free_decay
from .galerkin import Model
from .params import Params
from .resonance import primary
from .secondary import subharmonic, superharmonic

__all__ = ["FigureResult", "FIGURES", "paper_figure", "BASE"]

C = plotting.COLORS
BASE = Params(eps=0.005, gamma=1.0, chi=1.0, eta_bar=1.0, u=2.0, beta=0.7, xi0=0.5, alpha=0.5)
ALPHAS = (0.3, 0.5, 0.7, 1.0)
ETAS = (0.5, 1.0, 1.5, 2.0)
SQ2 = np.sqrt(2) / 2


@dataclass(frozen=True)
class FigureResult:
    """A computed paper figure.

    Attributes
    ----------
    number : int
    fig : matplotlib.figure.Figure
    summary : str
        Key numbers, one per line, fixed significant digits.
    data : dict
        The numbers behind the summary (peaks, folds, bounds …).
    convention : str
        ``"paper"``, ``"derived"``, ``"both"``, or ``"same"`` where they coincide.
    """

    number: int
    fig: object
    summary: str
    data: dict = field(default_factory=dict)
    convention: str = "both"


def fmt(x):
    """Fixed-format list of numbers (4 significant digits)."""
    return "[" + ", ".join(f"{v:.4g}" for v in np.atleast_1d(x)) + "]"


def _convs(convention):
    if convention == "both":
        return ("paper", "derived")
    if convention in ("paper", "derived"):
        return (convention,)
    raise ValueError(f"convention={convention!r} is not valid: choose 'paper', 'derived' or 'both'")


def _panels(convs):
    fig, axes = plotting.figure(ncols=len(convs))
    return fig, np.atleast_1d(axes)


def _title(conv, many):
    return f'convention="{conv}"' if many else None


# ------------------------------------------------------------------ linear analysis and validation
def fig2(convention="both"):
    from .simulate import integrate
    p2 = BASE.replace(u=1.6)
    fig, ax = plotting.figure()
    lines = ["alpha   nu (MMS)     a(10) MMS   a(10) sim   a(end) MMS  a(end) sim  max rel. err (tau>5)"]
    data = {}
    for i, al in enumerate((0.25, 0.5, 0.75, 1.0)):
        m1 = Model(p2.replace(alpha=al), n_modes=1)
        fd = free_decay(m1, a0=1.0)
        sol = integrate(m1, 40.0, 0.004, y0=[1.0])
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
    plotting.finish(ax, r"$\tau$", "response amplitude $a$")
    ax.set_xlim(0, 40)
    return FigureResult(2, fig, "\n".join(lines), data, "same")


def fig3(convention="both"):
    p3 = Params(alpha=1.0, chi=1.0, beta=0.2, eps=0.005, eta_bar=1.0, gamma=1.0)
    m3 = Model(p3, n_modes=2)
    u = np.linspace(0.0, 8.0, 801)
    sw = linear.sweep_velocity(m3, u)
    thr = linear.instability_thresholds(m3, 8.0)
    fig, (ax1, ax2) = plotting.figure(ncols=2)
    for j in range(2):
        ax1.plot(u, sw.frequencies[:, j], color=C[j], label=f"branch {j + 1}")
        ax2.plot(u, sw.dampings[:, j], color=C[j], label=f"branch {j + 1}")
        ax2.plot(u, sw.s[:, j].real, color=C[j], lw=0.8, ls=":")
    for t in thr:
        for ax in (ax1, ax2):
            ax.axvline(t.u, color="0.5", lw=0.6, ls="--")
    plotting.finish(ax1, "$u$", r"frequency Im $s$")
    plotting.finish(ax2, "$u$", r"damping Re $s$")
    ax2.set_ylim(-3, 3)
    lines = ["instability thresholds (bisected):"]
    lines += [f"  u = {t.u:.6f}  {t.kind:16s} unstable eigenvalues above: {t.n_unstable}" for t in thr]
    lines.append("closed form u_cr,n = sqrt(1 + gamma (n pi)^2): " + ", ".join(f"{x:.6f}" for x in m3.critical_velocities))
    for uu in (0.0, 2.0, 3.0):
        i = int(np.argmin(abs(u - uu)))
        lines.append(f"  u = {uu:3.1f}: Im s = {sw.frequencies[i, 0]:.5f}, {sw.frequencies[i, 1]:.5f};"
                     f" Re s = {sw.dampings[i, 0]:.5f}, {sw.dampings[i, 1]:.5f}")
    return FigureResult(3, fig, "\n".join(lines), dict(thresholds=[t.u for t in thr]), "same")


# ------------------------------------------------------------------ primary resonance
def fig4(convention="both"):
    convs = _convs(convention)
    fig, axes = _panels(convs)
    peaks = {}
    for conv, ax in zip(convs, axes):
        for i, al in enumerate(ALPHAS):
            pr = primary(Model(BASE.replace(alpha=al)), 1, conv)
            plotting.plot_curve(ax, pr.frequency_response(10.0, (-0.15, 0.25)), C[i], fr"$\alpha={al}$")
            peaks[conv, al] = pr.peak(10.0)
        plotting.finish(ax, r"$\sigma$", "$a$", title=_title(conv, len(convs) > 1))
    lines = [f"alpha={al:4.2f} {conv:8s}: sigma_peak = {s:.5f}, a_peak = {a:.5f}" for (conv, al), (s, a) in peaks.items()]
    return FigureResult(4, fig, "\n".join(lines), dict(peaks=peaks), convention)


def fig5(convention="both"):
    convs = _convs(convention)
    p5 = BASE.replace(xi0=0.25, alpha=0.5)
    fig, axes = plotting.figure(ncols=2)
    pk = {}
    for n, ax in zip((1, 2), axes):
        for conv in convs:
            pr = primary(Model(p5), n, conv)
            s_pk = pr.peak(10.0)[0]
            w = 0.15 if n == 1 else 1.2
            plotting.plot_curve(ax, pr.frequency_response(10.0, (s_pk - w, s_pk + w)), C[n - 1], f"mode {n}, {conv}",
                                alpha=1.0 if conv == "paper" or len(convs) == 1 else 0.45)
            pk[n, conv] = pr.peak(10.0)
        plotting.finish(ax, r"$\sigma$", "$a$", title=fr"$\Omega = \omega_{n} + \sigma$")
    lines = [f"mode {n} {conv:8s}: sigma_peak = {s:.5f}, a_peak = {a:.5g}" for (n, conv), (s, a) in pk.items()]
    ratio = pk[1, convs[0]][1] / pk[2, convs[0]][1]
    lines.append(f"peak ratio mode1/mode2 = {ratio:.4g} (same in both conventions)")
    return FigureResult(5, fig, "\n".join(lines), dict(peaks=pk, ratio=ratio), convention)


def _beta_grid():
    return np.linspace(0.05, 0.95, 181)


def fig6(convention="both"):
    convs = _convs(convention)
    beta = _beta_grid()
    fig, axes = _panels(convs)
    curves = {}
    lines = ["alpha conv     a(0.05)   a(0.5)    a(0.95)   max #roots  beta-range with 3 roots"]
    for conv, ax in zip(convs, axes):
        for i, al in enumerate(ALPHAS):
            b = primary(Model(BASE.replace(alpha=al)), 1, conv).response_vs("beta", beta, 0.1, 10.0)
            plotting.plot_branches(ax, b, C[i], fr"$\alpha={al}$")
            curves[conv, al] = b
            lo = np.nanmin(b.a, axis=1)
            three = b.x[b.count == 3]
            rng = f"[{three.min():.3f}, {three.max():.3f}]" if three.size else "none"
            lines.append(f"{al:4.1f} {conv:8s} {lo[0]:8.5f} {lo[90]:9.5f} {lo[-1]:9.5f} {b.count.max():6d}       {rng}")
        plotting.finish(ax, r"$\beta$", "$a$", title=_title(conv, len(convs) > 1))
    return FigureResult(6, fig, "\n".join(lines), dict(curves=curves, beta=beta), convention)


def fig7(convention="both"):
    convs = _convs(convention)
    beta = _beta_grid()
    p7 = BASE.replace(alpha=0.3, xi0=0.25)
    fig, ax = plotting.figure()
    lines = []
    for n in (1, 2):
        for conv in convs:
            b = primary(Model(p7), n, conv).response_vs("beta", beta, 0.1, 10.0)
            plotting.plot_branches(ax, b, C[n - 1], f"mode {n}, {conv}", lw=1.6 if conv == "paper" else 0.8)
            lo = np.nanmin(b.a, axis=1)
            lines.append(f"mode {n} {conv:8s}: a(0.05) = {lo[0]:.5f}, a(0.5) = {lo[90]:.5f}, a(0.95) = {lo[-1]:.5f}, "
                         f"decreasing: {bool(np.all(np.diff(lo) < 0))}")
    plotting.finish(ax, r"$\beta$", "$a$")
    return FigureResult(7, fig, "\n".join(lines), {}, convention)


def fig8(convention="both"):
    convs = _convs(convention)
    fig, axes = _panels(convs)
    folds = {}
    for conv, ax in zip(convs, axes):
        Fmax = 100.0 if conv == "paper" else 200.0
        for i, al in enumerate(ALPHAS):
            pr = primary(Model(BASE.replace(alpha=al)), 1, conv)
            plotting.plot_curve(ax, pr.force_response(0.1, Fmax), C[i], fr"$\alpha={al}$")
            Ff, af = pr.force_folds(0.1), pr.force_fold_amplitudes(0.1)
            folds[conv, al] = (Ff, af)
            if Ff.size == 2:
                plotting.jump_arrow(ax, Ff[1], af[1], pr.amplitudes(0.1, Ff[1] * 1.0001).max(), C[i])
                plotting.jump_arrow(ax, Ff[0], af[0], pr.amplitudes(0.1, Ff[0] * 0.9999).min(), C[i])
        plotting.finish(ax, r"$\bar F$", "$a$", title=_title(conv, len(convs) > 1))
    lines = [f"alpha={al:.1f} {conv:8s}: fold forces F = {fmt(Ff)}, amplitudes at folds a = {fmt(af)}"
             for (conv, al), (Ff, af) in folds.items()]
    if "paper" in convs:
        Fp = folds["paper", 0.3][0]
        err = np.abs(Fp / np.array([48.0, 67.0]) - 1)
        lines.append(f"paper convention vs the text's 48 and 67: relative errors {err[0]*100:.2f} % and {err[1]*100:.2f} %; "
                     f"within 5 %: {bool(np.all(err < 0.05))}")
    return FigureResult(8, fig, "\n".join(lines), dict(folds=folds), convention)


def fig9(convention="both"):
    convs = _convs(convention)
    fig, ax = plotting.figure()
    pk = {}
    for i, e in enumerate(ETAS):
        for conv in convs:
            pr = primary(Model(BASE.replace(alpha=0.5, eta_bar=e)), 1, conv)
            plotting.plot_curve(ax, pr.frequency_response(10.0, (-0.15, 0.3)), C[i],
                                fr"$\bar\eta={e}$" if conv == convs[0] else None,
                                lw=1.6 if conv == "paper" or len(convs) == 1 else 0.8)
            pk[conv, e] = pr.peak(10.0)
    plotting.finish(ax, r"$\sigma$", "$a$")
    lines = [f"eta_bar={e:3.1f} {conv:8s}: sigma_peak = {s:.5f}, a_peak = {a:.5f}" for (conv, e), (s, a) in pk.items()]
    return FigureResult(9, fig, "\n".join(lines), dict(peaks=pk), convention)


def fig10(convention="paper"):
    conv = "paper" if convention == "both" else _convs(convention)[0]
    US = (0.0, 1.0, 2.0, 2.5, 3.0, 3.2)
    fig, ax = plotting.figure()
    pk = {}
    for i, uu in enumerate(US):
        pr = primary(Model(BASE.replace(alpha=0.5, u=uu)), 1, conv)
        plotting.plot_curve(ax, pr.frequency_response(10.0, (-0.15, 0.3)), C[i], f"$u={uu}$")
        pk[uu] = pr.peak(10.0)
    plotting.finish(ax, r"$\sigma$", "$a$")
    lines = [f"u_cr1 = {Model(BASE).u_cr1:.5f}"]
    lines += [f"u={uu:3.1f}: sigma_peak = {s:.5f}, a_peak = {a:.5f} ({conv})" for uu, (s, a) in pk.items()]
    return FigureResult(10, fig, "\n".join(lines), dict(peaks=pk, u=US), conv)


# ------------------------------------------------------------------ superharmonic resonance
SUP = BASE.replace(u=3.0)


def _sup_sigma(ax, sh, rng, color, label):
    plotting.plot_curve(ax, sh.frequency_response(rng), color, label)


def fig11(convention="both"):
    fig, ax = plotting.figure()
    pk, lines = {}, []
    for i, al in enumerate(ALPHAS):
        sh = superharmonic(Model(SUP.replace(alpha=al)), 1, 1.0)
        _sup_sigma(ax, sh, (-0.4, 0.8), C[i], fr"$\alpha={al}$")
        pk[al] = sh.peak()
        lines.append(f"alpha={al:.1f}: peak sigma = {pk[al][0]:.5f}, a = {pk[al][1]:.5f}; folds sigma = {fmt(sh.frequency_folds()[0])}")
    plotting.finish(ax, r"$\sigma$", "$a$")
    return FigureResult(11, fig, "\n".join(lines), dict(peaks=pk), "same")


def fig12(convention="both"):
    p12 = SUP.replace(xi0=0.25, alpha=0.3)
    fig, ax = plotting.figure()
    pk, lines = {}, []
    for n, L in ((1, SQ2), (2, 1.0)):
        sh = superharmonic(Model(p12), n, L)
        pk[n] = sh.peak()
        _sup_sigma(ax, sh, (pk[n][0] - 0.8, pk[n][0] + 0.8), C[n - 1], fr"mode {n}, $\Lambda_{n}={L:.4g}$")
        lines.append(f"mode {n}: Lambda = {L:.5f}, peak sigma = {pk[n][0]:.5f}, a = {pk[n][1]:.5f}, "
                     f"folds = {fmt(sh.frequency_folds()[0])}")
    ratio = pk[2][1] / pk[1][1]
    lines.append(f"peak ratio mode2/mode1 = {ratio:.4f}; peak shift mode2 - mode1 = {pk[2][0] - pk[1][0]:.4f}")
    plotting.finish(ax, r"$\sigma$", "$a$")
    return FigureResult(12, fig, "\n".join(lines), dict(peaks=pk, ratio=ratio), "same")


LAM_SUP = np.linspace(0.0, 2.0, 401)


def _sup_vs_lambda(n, values, key):
    fig, ax = plotting.figure()
    lines = [f"{key:5s}  a(L=0.5)   a(L=1)    a(L=1.5)   a(L=2)   max over Lambda<=2"]
    for i, v in enumerate(values):
        p = SUP.replace(eta_bar=2.0, **{key: v})
        b = superharmonic(Model(p), 1, 1.0).response_vs_Lambda(LAM_SUP, 0.5)
        label = fr"$\alpha={v}$" if key == "alpha" else f"${key}={v}$"
        plotting.plot_branches(ax, b, C[i], label)
        lo = np.nanmin(b.a, axis=1)
        lines.append(f"{v:4.1f} {lo[100]:9.5f} {lo[200]:9.5f} {lo[300]:9.5f} {lo[400]:9.5f} {np.nanmax(b.a):9.5f}")
    plotting.finish(ax, r"$\Lambda_1$", "$a$")
    return FigureResult(n, fig, "\n".join(lines), {}, "same")


def fig13(convention="both"):
    return _sup_vs_lambda(13, ALPHAS, "alpha")


def fig14(convention="both"):
    beta = _beta_grid()
    fig, ax = plotting.figure()
    curves, lines = {}, []
    for i, al in enumerate(ALPHAS):
        b = superharmonic(Model(BASE.replace(alpha=al, u=2.0)), 1, 1.0).response_vs("beta", beta, 0.3)
        plotting.plot_branches(ax, b, C[i], fr"$\alpha={al}$")
        curves[al] = np.nanmin(b.a, axis=1)
        lines.append(f"alpha={al:.1f}: a(0.05) = {curves[al][0]:.5f}, a(0.5) = {curves[al][90]:.5f}, "
                     f"a(0.95) = {curves[al][-1]:.5f}, max #roots = {b.count.max()}")
    plotting.finish(ax, r"$\beta$", "$a$")
    return FigureResult(14, fig, "\n".join(lines), dict(curves=curves), "same")


def fig15(convention="both"):
    p15 = BASE.replace(xi0=0.25, alpha=0.7, u=2.0)
    beta = np.linspace(0.02, 0.95, 931)
    fig, ax = plotting.figure()
    cur = {}
    for n, L in ((1, SQ2), (2, 1.0)):
        b = superharmonic(Model(p15), n, L).response_vs("beta", beta, 0.3)
        plotting.plot_branches(ax, b, C[n - 1], f"mode {n}")
        cur[n] = np.nanmin(b.a, axis=1)
    i2 = int(np.argmax(cur[2]))
    turn = float(beta[i2])
    ax.axvline(turn, color=C[1], lw=0.6, ls=":")
    plotting.finish(ax, r"$\beta$", "$a$")
    lines = [f"mode 1: increasing over the whole range: {bool(np.all(np.diff(cur[1]) > 0))}; "
             f"a(0.05) = {np.interp(0.05, beta, cur[1]):.5f}, a(0.95) = {cur[1][-1]:.5f}",
             f"mode 2: maximum a = {cur[2][i2]:.5f} at beta = {turn:.3f}; decreasing beyond it: "
             f"{bool(np.all(np.diff(cur[2][i2:]) < 0))}"]
    return FigureResult(15, fig, "\n".join(lines), dict(turn=turn), "same")


def _sup_sigma_family(n, key, values):
    fig, ax = plotting.figure()
    pk, lines = {}, []
    for i, v in enumerate(values):
        sh = superharmonic(Model(SUP.replace(**{key: v})), 1, 1.0)
        label = fr"$\bar\eta={v}$" if key == "eta_bar" else f"$u={v}$"
        _sup_sigma(ax, sh, (-0.4, 0.8), C[i], label)
        pk[v] = sh.peak()
        lines.append(f"{key}={v:.1f}: peak sigma = {pk[v][0]:.5f}, a = {pk[v][1]:.5f}")
    plotting.finish(ax, r"$\sigma$", "$a$")
    return FigureResult(n, fig, "\n".join(lines), dict(peaks=pk), "same")


US_SEC = (1.0, 2.0, 2.5, 3.0)


def fig16(convention="both"):
    return _sup_sigma_family(16, "eta_bar", ETAS)


def fig17(convention="both"):
    return _sup_sigma_family(17, "u", US_SEC)


def fig18(convention="both"):
    return _sup_vs_lambda(18, US_SEC, "u")


# ------------------------------------------------------------------ subharmonic resonance
SIG_SUB = np.linspace(-2.5, 5.0, 1501)
LAM_SUB = np.linspace(0.0, 5.0, 1001)


def _sub_sigma_panel(ax, sb, color, label):
    plotting.plot_branches(ax, sb.branches(SIG_SUB), color, label)
    s_min, a_min = sb.existence_point()
    if SIG_SUB[0] <= s_min <= SIG_SUB[-1]:
        plotting.mark_folds(ax, [s_min], [a_min], color)
    return s_min


def _sub_sigma_family(n, convention, key, values, base=None, mode_lambda=None):
    convs = _convs(convention)
    fig, axes = _panels(convs)
    smin, amps, lines = {}, {}, []
    base = SUP if base is None else base
    for conv, ax in zip(convs, axes):
        if mode_lambda:
            for mode, L in mode_lambda:
                sb = subharmonic(Model(base), mode, L, conv)
                smin[conv, mode] = _sub_sigma_panel(ax, sb, C[mode - 1], f"mode {mode}")
                lines.append(f"{conv:8s} mode {mode} (Lambda={L:.4f}): sigma_min = {smin[conv, mode]:.5f}")
        else:
            for i, v in enumerate(values):
                sb = subharmonic(Model(base.replace(**{key: v})), 1, 1.0, conv)
                lab = {"alpha": fr"$\alpha={v}$", "eta_bar": fr"$\bar\eta={v}$", "u": f"$u={v}$"}[key]
                smin[conv, v] = _sub_sigma_panel(ax, sb, C[i], lab)
                amps[conv, v] = sb.amplitudes(4.0)
                lines.append(f"{conv:8s} {key}={v:.1f}: sigma_min = {smin[conv, v]:.5f}; a(sigma=4) = {fmt(amps[conv, v])}")
        plotting.finish(ax, r"$\sigma$", "$a$", title=_title(conv, len(convs) > 1))
    return FigureResult(n, fig, "\n".join(lines), dict(smin=smin, amps=amps), convention)


def _ivals(iv):
    return ", ".join(f"[{lo:.4g}, {hi:.4g}]" for lo, hi in iv) or "none"


def _sub_vs_lambda(n, convention, key, values):
    convs = _convs(convention)
    fig, axes = _panels(convs)
    iv, amps, lines = {}, {}, []
    for conv, ax in zip(convs, axes):
        for i, v in enumerate(values):
            sb = subharmonic(Model(SUP.replace(eta_bar=2.0, **{key: v})), 1, 1.0, conv)
            b = sb.response_vs_Lambda(LAM_SUB, 4.0)
            lab = fr"$\alpha={v}$" if key == "alpha" else f"$u={v}$"
            plotting.plot_branches(ax, b, C[i], lab)
            iv[conv, v] = sb.existence_Lambda(4.0)
            amps[conv, v] = sb.amplitudes(4.0)
            lines.append(f"{conv:8s} {key}={v:.1f}: nontrivial for Lambda in {_ivals(iv[conv, v])}; "
                         f"a(Lambda=1) = {fmt(amps[conv, v])}")
        plotting.finish(ax, r"$\Lambda_1$", "$a$", title=_title(conv, len(convs) > 1))
    return FigureResult(n, fig, "\n".join(lines), dict(ivals=iv, amps=amps), convention)


def fig19(convention="both"):
    return _sub_sigma_family(19, convention, "alpha", ALPHAS)


def fig20(convention="both"):
    return _sub_sigma_family(20, convention, None, None, base=SUP.replace(xi0=0.25, alpha=0.3),
                             mode_lambda=((1, SQ2), (2, 1.0)))


def fig21(convention="both"):
    return _sub_vs_lambda(21, convention, "alpha", ALPHAS)


def _sub_vs_beta(n, convention, families):
    convs = _convs(convention)
    beta = _beta_grid()
    fig, axes = _panels(convs)
    lines = []
    for conv, ax in zip(convs, axes):
        for i, (label, mode, L, p) in enumerate(families):
            b = subharmonic(Model(p), mode, L, conv).response_vs("beta", beta, 0.3)
            plotting.plot_branches(ax, b, C[i], label)
            has = beta[np.isfinite(b.a[:, 1])]
            rng = f"[{has.min():.3f}, {has.max():.3f}]" if has.size else "none"
            lines.append(f"{conv:8s} {label}: nontrivial for beta in {rng}")
        plotting.finish(ax, r"$\beta$", "$a$", title=_title(conv, len(convs) > 1))
    return FigureResult(n, fig, "\n".join(lines), {}, convention)


def fig22(convention="both"):
    fam = [(f"alpha={al}", 1, 1.0, BASE.replace(alpha=al, u=2.0)) for al in ALPHAS]
    return _sub_vs_beta(22, convention, fam)


def fig23(convention="both"):
    p23 = BASE.replace(xi0=0.25, alpha=0.3, u=2.0)
    return _sub_vs_beta(23, convention, [("mode 1", 1, SQ2, p23), ("mode 2", 2, 1.0, p23)])


def fig24(convention="both"):
    return _sub_sigma_family(24, convention, "eta_bar", ETAS)


def fig25(convention="both"):
    return _sub_sigma_family(25, convention, "u", US_SEC)


def fig26(convention="both"):
    return _sub_vs_lambda(26, convention, "u", US_SEC)


#: figure number -> (function, chapter document, short caption)
FIGURES = {
    2: (fig2, "linear", "free-vibration decay for several alpha"),
    3: (fig3, "linear", "eigenvalues versus flow velocity"),
    4: (fig4, "primary", "primary response, several alpha"),
    5: (fig5, "primary", "primary response, modes 1 and 2"),
    6: (fig6, "primary", "primary response versus beta, several alpha"),
    7: (fig7, "primary", "primary response versus beta, modes 1 and 2"),
    8: (fig8, "primary", "primary response versus force: hysteresis"),
    9: (fig9, "primary", "primary response, several eta_bar"),
    10: (fig10, "primary", "primary response, several u"),
    11: (fig11, "superharmonic", "superharmonic response, several alpha"),
    12: (fig12, "superharmonic", "superharmonic response, modes 1 and 2"),
    13: (fig13, "superharmonic", "superharmonic response versus Lambda, several alpha"),
    14: (fig14, "superharmonic", "superharmonic response versus beta"),
    15: (fig15, "superharmonic", "superharmonic response versus beta, modes 1 and 2"),
    16: (fig16, "superharmonic", "superharmonic response, several eta_bar"),
    17: (fig17, "superharmonic", "superharmonic response, several u"),
    18: (fig18, "superharmonic", "superharmonic response versus Lambda, several u"),
    19: (fig19, "subharmonic", "subharmonic response, several alpha"),
    20: (fig20, "subharmonic", "subharmonic response, modes 1 and 2"),
    21: (fig21, "subharmonic", "subharmonic response versus Lambda, several alpha"),
    22: (fig22, "subharmonic", "subharmonic response versus beta, several alpha"),
    23: (fig23, "subharmonic", "subharmonic response versus beta, modes 1 and 2"),
    24: (fig24, "subharmonic", "subharmonic response, several eta_bar"),
    25: (fig25, "subharmonic", "subharmonic response, several u"),
    26: (fig26, "subharmonic", "subharmonic response versus Lambda, several u"),
}


@lru_cache(maxsize=64)
def _cached(n, convention):
    return FIGURES[n][0](convention)


def paper_figure(n: int, convention: str = "both") -> FigureResult:
    """Compute paper figure ``n`` (2 … 26).

    Parameters
    ----------
    n : int
        Figure number of the paper.
    convention : {"both", "paper", "derived"}
        Which convention(s) to draw where they differ (Figs. 2, 3 and the
        superharmonic figures are the same in both).

    Results are cached per (n, convention): do not modify the returned figure
    in place if you call again.

    Raises
    ------
    ValueError
        For a figure number outside 2 … 26 or an unknown convention.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n not in FIGURES:
        raise ValueError(f"figure number {n!r} is outside the valid range: an integer in [2, 26]")
    _convs(convention)
    return _cached(int(n), convention)
