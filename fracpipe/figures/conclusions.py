"""The paper's ten conclusions (§4), each checked on the computed figures.

Every check returns a :class:`Conclusion` with the verdict ("PASS"/"FAIL") and the
measured numbers, in a given convention (``"paper"``: the printed equations; ``"derived"``;
``"gyroscopic"``, the default analysis, which the time integration confirms).  The chapters
print them, and the "Conclusions" page tabulates them: one definition, used everywhere.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..mms import CONVENTIONS
from ..mms import resolve as resolve_convention
from .paper import ALPHAS, ETAS, LAM_SUB, SIG_SUB, US_SEC, fmt, paper_figure

__all__ = ["Conclusion", "primary_conclusions", "superharmonic_conclusions", "subharmonic_conclusions",
           "all_conclusions"]


@dataclass(frozen=True)
class Conclusion:
    """One conclusion of the paper and its computed verdict.

    Attributes
    ----------
    key : str
        e.g. ``"primary (ii)"``.
    figure : int
        The figure the paper cites for it.
    statement : str
        The paper's claim, shortened.
    convention : str
    ok : bool
    numbers : str
        The measured numbers behind the verdict.
    """

    key: str
    figure: int
    statement: str
    convention: str
    ok: bool
    numbers: str

    @property
    def verdict(self) -> str:
        return "PASS" if self.ok else "FAIL"

    def line(self) -> str:
        return f"conclusion {self.key} [{self.convention}]: {self.verdict} -- {self.numbers}"


def _minrow(b):
    return np.nanmin(b.a, axis=1)


def _fig(n, convention):
    """Paper figure n as the chapters draw it, or in ``convention`` if it does not draw that one."""
    r = paper_figure(n)
    return r if convention in r.conventions else paper_figure(n, convention=convention)


def primary_conclusions(convention=None) -> list:
    """Conclusions (i)–(iv) on primary resonance (Figs. 4, 5, 6, 9, 10)."""
    convention = resolve_convention(convention).name
    r4, r5, r6, r9, r10 = (_fig(n, convention) for n in (4, 5, 6, 9, 10))
    out = []
    pa = [r4.data["peaks"][convention, al][1] for al in ALPHAS]
    pe = [r9.data["peaks"][convention, e][1] for e in ETAS]
    out.append(Conclusion("primary (i)", 4, "decreasing alpha and the retardation time raises the peak",
                          convention, bool(np.all(np.diff(pa) < 0) and np.all(np.diff(pe) < 0)),
                          f"peak a for alpha={ALPHAS}: {fmt(pa)}; for eta_bar={ETAS}: {fmt(pe)}"))
    pk5 = r5.data["peaks"]
    ratio = pk5[1, convention][1] / pk5[2, convention][1]
    out.append(Conclusion("primary (ii)", 5, "near omega_1 the response is much larger than near omega_2",
                          convention, bool(ratio > 5), f"peak(mode 1)/peak(mode 2) = {ratio:.4g} at xi0 = 0.25"))
    cur = {al: _minrow(r6.data["curves"][convention, al]) for al in ALPHAS}
    dec = {al: bool(np.all(np.diff(c) < 0)) for al, c in cur.items()}
    rel = {al: 1 - c[-1] / c[0] for al, c in cur.items()}
    absd = {al: c[0] - c[-1] for al, c in cur.items()}
    out.append(Conclusion("primary (iii)", 6, "the response falls with beta, faster for the viscoelastic model",
                          convention, all(dec.values()) and rel[1.0] > max(rel[a] for a in ALPHAS if a < 1),
                          "monotone decrease: " + ", ".join(f"alpha={a}: {dec[a]}" for a in ALPHAS)
                          + "; relative drop over 0.05<=beta<=0.95: " + ", ".join(f"{a}: {rel[a]:.3f}" for a in ALPHAS)
                          + "; absolute drop: " + ", ".join(f"{a}: {absd[a]:.4f}" for a in ALPHAS)))
    us = np.array(r10.data["u"])
    pk = np.array([r10.data["peaks"][convention, u][1] for u in r10.data["u"]])
    slope = np.diff(pk) / np.diff(us)
    out.append(Conclusion("primary (iv)", 10, "the peak grows with u, faster near u_cr",
                          convention, bool(np.all(np.diff(pk) > 0) and np.all(np.diff(slope) > 0)),
                          f"peak a for u={tuple(float(x) for x in us)}: {fmt(pk)}; slopes between them: {fmt(slope)}"))
    return out


def superharmonic_conclusions(convention=None) -> list:
    """Conclusions (i)–(iii) on superharmonic resonance (Figs. 11, 12, 14, 16).

    As functions of Λ the ``"paper"`` and ``"derived"`` conventions give the same curves, so
    their verdicts are the same.
    """
    convention = resolve_convention(convention).name
    r11, r12, r14, r16 = (_fig(n, convention) for n in (11, 12, 14, 16))
    pa = [r11.data["peaks"][convention, al][1] for al in ALPHAS]
    sa = [r11.data["peaks"][convention, al][0] for al in ALPHAS]
    pe = [r16.data["peaks"][convention, e][1] for e in ETAS]
    se = [r16.data["peaks"][convention, e][0] for e in ETAS]
    ok_alpha = bool(np.all(np.diff(pa) < 0) and np.all(np.diff(sa) < 0))
    ok_eta_peak = bool(np.all(np.diff(pe) < 0))
    ok_eta_shift = bool(np.all(np.diff(se) < 0))
    out = [Conclusion("superharmonic (i)", 11, "decreasing alpha and the retardation time raises the peak and shifts it right",
                      convention, ok_alpha and ok_eta_peak and ok_eta_shift,
                      f"decreasing alpha {ALPHAS[::-1]}: peak a {fmt(pa[::-1])}, peak sigma {fmt(sa[::-1])} "
                      f"(higher, to the right: {ok_alpha}); decreasing eta_bar {ETAS[::-1]}: peak a {fmt(pe[::-1])} "
                      f"(higher: {ok_eta_peak}), peak sigma {fmt(se[::-1])} (to the right: {ok_eta_shift})")]
    ratio = r12.data["ratio"][convention]
    out.append(Conclusion("superharmonic (ii)", 12, "near omega_2/3 the response is much larger than near omega_1/3",
                          convention, bool(ratio > 1),
                          f"peak(mode 2)/peak(mode 1) = {ratio:.4f} with Lambda_2 = 1, Lambda_1 = sqrt(2)/2"))
    cur = {al: r14.data["curves"][convention, al] for al in ALPHAS}
    inc = {al: bool(np.all(np.diff(cur[al]) > 0)) for al in ALPHAS}
    gain = {al: cur[al][-1] / cur[al][0] for al in ALPHAS}
    out.append(Conclusion("superharmonic (iii)", 14, "the response grows with beta, faster for the fractional model",
                          convention, all(inc.values()) and gain[1.0] < min(gain[a] for a in ALPHAS if a < 1),
                          "increasing with beta: " + ", ".join(f"{a}: {inc[a]}" for a in ALPHAS)
                          + "; growth a(0.95)/a(0.05): " + ", ".join(f"{a}: {gain[a]:.3f}" for a in ALPHAS)))
    return out


def subharmonic_conclusions(convention=None) -> list:
    """Conclusions (i)–(iii) on subharmonic resonance (Figs. 19, 24, 25, 26).

    The existence region is σ ≥ σ_min, so a larger region means a smaller σ_min.
    (ii) "does not change remarkably": the region's extent inside the plotted window
    −2.5 ≤ σ ≤ 5 changes by less than 10 % over the plotted u.  (iii): the Λ-extent
    inside 0 ≤ Λ ≤ 5 at σ = 4 and both amplitudes at Λ = 1 decrease with u.
    """
    convention = resolve_convention(convention).name
    r19, r24, r25, r26 = (_fig(n, convention) for n in (19, 24, 25, 26))
    sa = [r19.data["smin"][convention, al] for al in ALPHAS]
    se = [r24.data["smin"][convention, e] for e in ETAS]
    ok = bool(np.all(np.diff(sa) > 0) and np.all(np.diff(se) > 0))
    out = [Conclusion("subharmonic (i)", 19, "decreasing alpha and the retardation time enlarges the existence region",
                      convention, ok, f"sigma_min for alpha={ALPHAS}: {fmt(sa)}; for eta_bar={ETAS}: {fmt(se)}")]
    ext = np.array([max(0.0, SIG_SUB[-1] - max(r25.data["smin"][convention, u], SIG_SUB[0])) for u in US_SEC])
    change = (ext.max() - ext.min()) / ext.max()
    out.append(Conclusion("subharmonic (ii)", 25, "the existence region hardly changes with u",
                          convention, bool(change < 0.10),
                          f"sigma_min for u={US_SEC}: {fmt([r25.data['smin'][convention, u] for u in US_SEC])}; "
                          f"extent in the window {fmt(ext)}; relative change {change:.3f} (criterion < 0.10)"))

    def lam_extent(iv):
        return sum(max(0.0, min(hi, LAM_SUB[-1]) - max(lo, 0.0)) for lo, hi in iv)

    ext = np.array([lam_extent(r26.data["ivals"][convention, u]) for u in US_SEC])
    amps = [r26.data["amps"][convention, u] for u in US_SEC]
    up = np.array([a[-1] if a.size > 1 else np.nan for a in amps])
    lo = np.array([a[1] if a.size > 1 else np.nan for a in amps])
    ok = bool(np.all(np.diff(ext) < 0) and np.all(np.diff(up) < 0) and np.all(np.diff(lo) < 0))
    out.append(Conclusion("subharmonic (iii)", 26, "with increasing u the region and the amplitudes decrease",
                          convention, ok, f"Lambda-extent in [0, 5] for u={US_SEC}: {fmt(ext)}; upper a(Lambda=1) "
                          f"{fmt(up)}; lower a(Lambda=1) {fmt(lo)}"))
    return out


def all_conclusions(conventions=tuple(CONVENTIONS)) -> list:
    """All ten conclusions: one tuple per conclusion, its :class:`Conclusion` in each of ``conventions``
    (default: gyroscopic, derived, paper)."""
    per = [[c for fn in (primary_conclusions, superharmonic_conclusions, subharmonic_conclusions) for c in fn(conv)]
           for conv in conventions]
    return list(zip(*per))


# ---------------------------------------------------------------------- away from the paper's point
#: the keys of the ten conclusions, in the paper's order
KEYS = ("primary (i)", "primary (ii)", "primary (iii)", "primary (iv)", "superharmonic (i)",
        "superharmonic (ii)", "superharmonic (iii)", "subharmonic (i)", "subharmonic (ii)", "subharmonic (iii)")


def _d(f, p, name, rel=0.05, lo=None, hi=None):
    """Central difference of f(Params) in the field ``name`` (step ``rel`` of the value, kept inside
    [lo, hi]); returns (f(p), df/dname)."""
    v = getattr(p, name)
    h = rel * max(abs(v), 1e-3)
    a, b = v - h, v + h
    if lo is not None:
        a = max(a, lo)
    if hi is not None:
        b = min(b, hi)
    fa, fb = f(p.replace(**{name: a})), f(p.replace(**{name: b}))
    return f(p), (fb - fa) / (b - a)


def local_conclusions(params, convention=None, n_modes=2) -> dict:
    """Each of the ten conclusions as a local statement at ``params``: {key: bool}.

    The paper draws each conclusion from curves at one point; here the same quantity is
    computed at ``params`` with the analysis of ``convention`` (default: gyroscopic) on
    ``n_modes`` modes, and the claimed trend is tested by central differences (steps of 5 %
    of the parameter).  The excitations and detunings are the figures' (F̄ = 10; Λ = 1;
    σ = 0.1 for the primary and 0.3 for the superharmonic versus β; ξ0 = 0.25 for the
    mode comparisons; σ = 4 for the subharmonic versus Λ):

    * primary (i): d(peak)/dα < 0 and d(peak)/dη̄ < 0;
    * primary (ii): peak(mode 1)/peak(mode 2) > 5 at ξ0 = 0.25;
    * primary (iii): da/dβ < 0 at σ = 0.1, and |d ln a/dβ| at α = 1 larger than at α;
    * primary (iv): d(peak)/du > 0 and d²(peak)/du² > 0;
    * superharmonic (i): the peak rises and moves right as α and η̄ decrease;
    * superharmonic (ii): peak(mode 2, Λ_2 = 1)/peak(mode 1, Λ_1 = √2/2) > 1 at ξ0 = 0.25;
    * superharmonic (iii): da/dβ > 0 at σ = 0.3, and |d ln a/dβ| at α = 1 smaller than at α;
    * subharmonic (i): dσ_min/dα > 0 and dσ_min/dη̄ > 0;
    * subharmonic (ii): the extent of the region in the window −2.5 ≤ σ ≤ 5 changes by less than
      10 % over Δu = 0.4 u_cr1 (the width of the book's box), to first order;
    * subharmonic (iii): at σ = 4 the Λ-extent in [0, 5] and both amplitudes at Λ = 1 decrease with u.

    Conclusions about α = 1 against α < 1 hold trivially at α = 1 (the comparison is empty).
    A conclusion whose quantities the analysis refuses at ``params`` (an overdamped mode, a
    detuning that does not settle) is ``None``: undetermined there.
    """
    import warnings

    from ..model.galerkin import Model
    from ..model.params import Params, critical_velocity
    from ..mms import primary, subharmonic, superharmonic
    p = params if isinstance(params, Params) else Params(**params)
    conv = resolve_convention(convention).name

    def M(q, xi0=None):
        return Model(q if xi0 is None else q.replace(xi0=xi0), n_modes=n_modes)

    def once(f):
        """f computed once per argument in this call (the tests below share their points:
        a central difference's centre, a peak's σ and a)."""
        seen = {}

        def g(*args):
            if args not in seen:
                seen[args] = f(*args)
            return seen[args]
        return g

    @once
    def peak_p(q, mode=1, xi0=None):
        return primary(M(q, xi0), mode, convention=conv).peak(10.0)

    @once
    def a_beta_p(q):
        return float(np.nanmin(primary(M(q), 1, convention=conv).branches(np.array([0.1]), 10.0).a[0]))

    @once
    def peak_s(q, mode=1, L=1.0, xi0=None):
        return superharmonic(M(q, xi0), mode, Lambda=L, convention=conv).peak()

    @once
    def a_beta_s(q):
        return float(np.nanmax(superharmonic(M(q), 1, Lambda=1.0, convention=conv).branches(np.array([0.3])).a[0]))

    @once
    def smin(q):
        return subharmonic(M(q), 1, Lambda=1.0, convention=conv).existence_sigma()[0]

    @once
    def lam_extent(q):
        iv = subharmonic(M(q.replace(eta_bar=q.eta_bar)), 1, Lambda=1.0, convention=conv).existence_Lambda(4.0, 5.0)
        return sum(max(0.0, min(hi, 5.0) - max(lo, 0.0)) for lo, hi in iv)

    @once
    def sub_amps(q):
        a = subharmonic(M(q), 1, Lambda=1.0, convention=conv).amplitudes(4.0)
        return (a[1], a[2]) if a.size == 3 else (np.nan, np.nan)

    u_cr = critical_velocity(1, p.gamma)
    hu = 0.02 * u_cr

    def p_i():
        _, da = _d(lambda q: peak_p(q)[1], p, "alpha", hi=1.0)
        _, de = _d(lambda q: peak_p(q)[1], p, "eta_bar")
        return da < 0 and de < 0

    def p_ii():
        return peak_p(p, 1, 0.25)[1] / peak_p(p, 2, 0.25)[1] > 5

    def p_iii():
        a0, dab = _d(a_beta_p, p, "beta", lo=1e-3, hi=0.999)
        a1, dab1 = _d(a_beta_p, p.replace(alpha=1.0), "beta", lo=1e-3, hi=0.999)
        return dab < 0 and (p.alpha == 1.0 or abs(dab1 / a1) > abs(dab / a0))

    def p_iv():
        us = np.clip(p.u + np.array([-hu, 0.0, hu]), 1e-3, 0.999 * u_cr)
        pk = [peak_p(p.replace(u=float(x)))[1] for x in us]
        return pk[2] > pk[0] and pk[2] - 2 * pk[1] + pk[0] > 0

    def s_i():
        ok = True
        for name, kw in (("alpha", dict(hi=1.0)), ("eta_bar", {})):
            _, dpa = _d(lambda q: peak_s(q)[1], p, name, **kw)
            _, dps = _d(lambda q: peak_s(q)[0], p, name, **kw)
            ok &= bool(dpa < 0 and dps < 0)
        return ok

    def s_ii():
        return peak_s(p, 2, 1.0, 0.25)[1] / peak_s(p, 1, float(np.sqrt(0.5)), 0.25)[1] > 1

    def s_iii():
        s0, dsb = _d(a_beta_s, p, "beta", lo=1e-3, hi=0.999)
        s1, dsb1 = _d(a_beta_s, p.replace(alpha=1.0), "beta", lo=1e-3, hi=0.999)
        return dsb > 0 and (p.alpha == 1.0 or abs(dsb1 / s1) < abs(dsb / s0))

    def b_i():
        _, dma = _d(smin, p, "alpha", hi=1.0)
        _, dme = _d(smin, p, "eta_bar")
        return dma > 0 and dme > 0

    def b_ii():
        m0, dmu = _d(smin, p, "u", hi=0.999 * u_cr)
        ext = max(0.0, 5.0 - max(m0, -2.5))
        dext = -dmu if -2.5 < m0 < 5.0 else 0.0
        return ext > 0 and abs(dext) * 0.4 * u_cr / ext < 0.10

    def b_iii():
        _, dlu = _d(lam_extent, p, "u", hi=0.999 * u_cr)
        lo0, up0 = sub_amps(p.replace(u=max(1e-3, p.u - hu)))
        lo1, up1 = sub_amps(p.replace(u=min(0.999 * u_cr, p.u + hu)))
        return dlu < 0 and up1 < up0 and lo1 < lo0

    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for key, test in zip(KEYS, (p_i, p_ii, p_iii, p_iv, s_i, s_ii, s_iii, b_i, b_ii, b_iii)):
            try:
                out[key] = bool(test())
            except ValueError:            # a quantity the analysis refuses here (overdamped mode, …)
                out[key] = None
    return out


def conclusions_over(points, convention=None, n_modes=2, executor=None, progress=None) -> np.ndarray:
    """:func:`local_conclusions` at each of ``points`` (Params or dicts): an int array of shape
    (len(points), 10), columns in the order of :data:`KEYS`: 1 holds, 0 fails, −1 undetermined;
    on ``executor`` if given."""
    from ..parallel import map_items
    rows = map_items(_local_row, [(p, convention, n_modes) for p in points], executor=executor,
                     progress=progress, desc="conclusions", label=lambda t: repr(t[0]))
    return np.array(rows, dtype=int).reshape(len(rows), len(KEYS))


def _local_row(task):
    p, convention, n_modes = task
    c = local_conclusions(p, convention, n_modes)
    return [-1 if c[k] is None else int(c[k]) for k in KEYS]
