r"""Maps over two parameters: how many stable periodic states, where the subharmonic exists.

:func:`stable_count` counts the stable periodic states of a resonance at every point of a grid
in two of: any :class:`~fracpipe.Params` field, ``"F"`` (the force F̄), ``"Lambda"`` (the hard
excitation Λ_n, secondary resonances) and ``"sigma"`` (the book's detuning: Ω = ω_n + σ,
3Ω = ω_n + σ, Ω = 3ω_n + σ).  Two methods:

* ``method="mms"``: the steady states of the multiple-scales slow flow (default convention),
  vectorised along σ, F̄ or Λ;
* ``method="hb"``: the exact periodic states of the N-mode model by harmonic balance with their
  Floquet stability (:mod:`fracpipe.hb`).  Along σ or F̄ a row is one continuation through
  the folds, and a state is counted where the branch crosses the grid value; the 1:3
  subharmonic is found at each point by switching from the harmonic state (seeded with the
  multiple-scales amplitude and a scan of amplitudes), and Λ is turned into the force that
  produces it at that point's Ω.

For the primary and the superharmonic resonance a count of 2 marks bistability (the
hysteresis region between the folds); for the subharmonic the harmonic state is always
counted, so 2 means the 1:3 subharmonic exists and is stable there (:func:`existence_region`).

The rows of a map are independent: they run on ``executor`` (any
:class:`concurrent.futures.Executor`, see :mod:`fracpipe.parallel`), with identical results.
"""
from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass, field

import numpy as np

from . import checks
from .output import deliver
from .model.galerkin import Model
from .model.modes import check_supports
from .model.params import Params
from .parallel import check_executor, map_items
from .mms.analysis import SIGMA_LIMIT
from .mms.secondary import LAMBDA_LIMIT
from .resonances import NAMES, RESONANCES

__all__ = ["Map", "stable_count", "existence_region", "KINDS", "METHODS"]

KINDS = NAMES
METHODS = ("mms", "hb")
EXCITATIONS = ("F", "Lambda", "sigma")
#: the largest map (grid points) accepted without ``max_points``
MAX_POINTS = 200_000


@dataclass(frozen=True)
class Map:
    """The number of stable periodic states over a grid.

    Attributes
    ----------
    count : ndarray of int, shape (len(y), len(x))
        Stable periodic states at (x_i, y_j) in ``count[j, i]``.
    x, y : ndarray
        The grid values.
    x_name, y_name : str
        What they are (a Params field, "F", "Lambda" or "sigma").
    kind, method : str
    fixed : dict
        Everything held fixed (the other parameters, σ, F̄ or Λ, modes, convention).
    undetermined : ndarray of int, shape of ``count``
        Periodic states whose stability could not be certified there (``method="hb"``: a state
        next to a fold, where a Floquet exponent is zero, or a crossing that could not be
        solved); they are not in ``count``.  Zero for ``method="mms"``.
    """

    count: np.ndarray
    x: np.ndarray
    y: np.ndarray
    x_name: str
    y_name: str
    kind: str
    method: str
    fixed: dict = field(default_factory=dict)
    undetermined: np.ndarray = None

    def __post_init__(self):
        u = np.zeros_like(np.asarray(self.count, int)) if self.undetermined is None else np.asarray(self.undetermined, int)
        if u.shape != np.shape(self.count):
            raise ValueError(f"undetermined must have the shape of count, {np.shape(self.count)}; got {u.shape}")
        object.__setattr__(self, "undetermined", u)

    def fraction(self, n) -> float:
        """Fraction of the grid points with exactly ``n`` stable states."""
        return float(np.mean(self.count == n))

    def region(self, n):
        """Boolean mask (shape of ``count``) of the points with ``n`` stable states."""
        return self.count == n

    def to_csv(self, path=None, header=None):
        """Rows ``x_name, y_name, count``; to ``path`` (checked before writing) or as a string."""
        lines = [] if header is None else [f"# {ln}" for ln in str(header).splitlines()]
        lines += [f"# {self.kind} resonance, method={self.method}; fixed: "
                  + ", ".join(f"{k}={v}" for k, v in self.fixed.items()),
                  f"{self.x_name},{self.y_name},stable_states,undetermined"]
        for j, yv in enumerate(self.y):
            for i, xv in enumerate(self.x):
                lines.append(f"{xv:.10g},{yv:.10g},{int(self.count[j, i])},{int(self.undetermined[j, i])}")
        return deliver("\n".join(lines) + "\n", path)

    def plot(self, ax=None, *, title=None, colorbar=True):
        """The count as coloured cells with the boundaries (fold lines, existence bounds) drawn,
        in the book's style; returns the axes."""
        from matplotlib.axes import Axes
        from .figures import style
        colorbar = checks.flag(colorbar, "colorbar")
        title = checks.text(title, "title")
        checks.instance(ax, "ax", Axes, "a matplotlib Axes", none=True)
        if ax is None:
            _, ax = style.figure()
        levels = np.arange(-0.5, max(3, int(self.count.max()) + 1) + 0.5)
        cmap = style.count_cmap(len(levels) - 1)
        im = ax.pcolormesh(self.x, self.y, self.count, shading="nearest", cmap=cmap, vmin=levels[0],
                           vmax=levels[-1])
        if self.count.min() != self.count.max() and min(self.count.shape) > 1:
            ax.contour(self.x, self.y, self.count, levels=levels[1:-1], colors="k", linewidths=0.8)
        ax.set_xlabel(style.symbol(self.x_name))
        ax.set_ylabel(style.symbol(self.y_name))
        if title:
            ax.set_title(title)
        if colorbar:
            cb = ax.figure.colorbar(im, ax=ax, ticks=np.arange(0, len(levels) - 1))
            cb.set_label("stable states")
        return ax


# ---------------------------------------------------------------------- validation
def _axis(spec, which, fields):
    if not (isinstance(spec, (tuple, list)) and len(spec) == 2):
        raise ValueError(f"{which} must be a pair (name, values), got {spec!r}")
    name, values = spec
    names = (*fields, *EXCITATIONS)
    if not isinstance(name, str) or name not in names:
        raise ValueError(f"{which} names {name!r}: choose among {', '.join(names)}")
    values = checks.real_array(values, f"{which} values ({name})", ndim=1)
    if name in fields:
        lo, hi, lo_open, hi_open = _range(name)
        values = checks.real_array(values, f"{which} values ({name})", lo, hi, lo_open=lo_open, hi_open=hi_open)
    if name in ("F", "Lambda"):
        values = checks.real_array(values, f"{which} values ({name})", 0.0, lo_open=True)
    return name, np.asarray(values, float)


def _range(name):
    from .model.params import RANGES
    return RANGES[name]


@dataclass(frozen=True)
class _Row:
    """One row of a map: y fixed, all x (picklable, for the executor)."""

    kind: str
    method: str
    params: dict
    n_modes: int
    mode: int
    convention: object
    supports: str
    x_name: str
    x: np.ndarray
    y_name: str
    y: float
    sigma: object
    F: object
    Lambda: object


def stable_count(kind, x, y, *, sigma=None, params=None, n_modes=2, method="mms", F=None, Lambda=None, mode=1,
                 convention=None, executor=None, progress=None, max_points=MAX_POINTS,
                 supports="pinned-pinned") -> Map:
    """The number of stable periodic states of a resonance over a grid (module text).

    Parameters
    ----------
    kind : {"primary", "superharmonic", "subharmonic"}
    x, y : (str, array_like)
        The axes: a :class:`~fracpipe.Params` field, ``"F"``, ``"Lambda"`` (secondary) or
        ``"sigma"``, and its values (1-D, finite, in the field's range).
    sigma : float, optional
        The detuning when it is not an axis (required then).
    params : Params or dict, optional
        The other parameters (default: the paper's).
    n_modes : int
        Galerkin modes.
    method : {"mms", "hb"}
    F, Lambda : float, optional
        The excitation when it is not an axis: the primary needs F̄; a secondary resonance
        takes Λ (default 1) or F̄.
    mode : int
        The resonant mode.
    convention : str, optional
        The multiple-scales convention (default ``"gyroscopic"``); for ``method="hb"`` it only
        converts Λ into F̄ and seeds the subharmonic.
    executor : concurrent.futures.Executor, optional
        Runs the rows (default: serial); the result does not depend on it.
    progress : bool, optional
        tqdm progress bar (default: for long runs).
    max_points : int
        Refuse larger grids (raise it if you mean it).
    supports : str
        The end conditions of the model (:data:`fracpipe.model.galerkin.SUPPORTS`).

    Returns
    -------
    Map

    Raises
    ------
    ValueError
        Unknown kind, method or axis name; empty, non-finite or out-of-range grid values; a
        missing σ or F̄; Λ for the primary; an executor that is not an Executor.  A failing
        grid point raises its own error with a note naming the point.
    """
    checks.choice(kind, "kind", KINDS)
    checks.choice(method, "method", METHODS)
    check_supports(supports)
    check_executor(executor)
    p = params if isinstance(params, Params) else Params(**(params or {}))
    fields = tuple(p.to_dict())
    xn, xv = _axis(x, "x", fields)
    yn, yv = _axis(y, "y", fields)
    if xn == yn:
        raise ValueError(f"x and y both name {xn!r}")
    n_modes = checks.integer(n_modes, "n_modes", 1)
    mode = checks.integer(mode, "mode", 1, n_modes)
    max_points = checks.integer(max_points, "max_points", 1)
    checks.limit(xv.size * yv.size, max_points, f"a {yv.size} x {xv.size} map", "max_points", unit=" points")
    axes = {xn, yn}
    if "sigma" not in axes:
        if sigma is None:
            raise ValueError("sigma is not an axis: give sigma= (the detuning of the map)")
        sigma = checks.real(sigma, "sigma", -SIGMA_LIMIT, SIGMA_LIMIT)
    elif sigma is not None:
        raise ValueError("sigma is an axis: do not give sigma= as well")
    if kind == "primary":
        if "Lambda" in axes or Lambda is not None:
            raise ValueError("Lambda is the hard excitation of the secondary resonances; the primary takes F")
        if "F" not in axes:
            if F is None:
                raise ValueError("F is not an axis: give F= (the force of the map)")
            F = checks.real(F, "F", 0.0, checks.FLOAT_LIMIT, lo_open=True)
        elif F is not None:
            raise ValueError("F is an axis: do not give F= as well")
    else:
        exc = [a for a in ("F", "Lambda") if a in axes]
        if len(exc) == 2:
            raise ValueError("F and Lambda are two names for one excitation: use one of them as an axis")
        given = [n for n, v in (("F", F), ("Lambda", Lambda)) if v is not None]
        if exc and given:
            raise ValueError(f"{exc[0]} is an axis: do not give {given[0]}= as well")
        if len(given) == 2:
            raise ValueError("give one of F and Lambda")
        if not exc and not given:
            Lambda = 1.0
        if F is not None:
            F = checks.real(F, "F", 0.0, checks.FLOAT_LIMIT, lo_open=True)
        if Lambda is not None:
            Lambda = checks.real(Lambda, "Lambda", 0.0, LAMBDA_LIMIT, lo_open=True)
    from .mms import resolve
    conv = resolve(convention).name
    # check the model once (mode shapes, subcritical flow at the base point)
    Model(p, n_modes=n_modes, supports=supports).require_excited(mode)
    # a row runs along an excitation axis when there is one (vectorised, or one continuation)
    swap = xn not in EXCITATIONS and yn in EXCITATIONS
    (an, av), (bn, bv) = ((yn, yv), (xn, xv)) if swap else ((xn, xv), (yn, yv))
    rows = [_Row(kind, method, p.to_dict(), n_modes, mode, conv, supports, an, av, bn, float(b), sigma, F, Lambda)
            for b in bv]
    out = map_items(_row, rows, executor=executor, progress=progress, desc=f"{kind} map ({method})",
                    label=lambda r: f"{r.y_name}={r.y:.6g}")
    count = np.array([o[0] for o in out], dtype=int).reshape(bv.size, av.size)
    undet = np.array([o[1] for o in out], dtype=int).reshape(bv.size, av.size)
    if swap:
        count, undet = count.T, undet.T
    fixed = {k: v for k, v in p.to_dict().items() if k not in axes}
    fixed.update({k: v for k, v in (("sigma", sigma), ("F", F), ("Lambda", Lambda)) if v is not None})
    fixed.update(n_modes=n_modes, mode=mode, convention=conv)
    if supports != "pinned-pinned":
        fixed.update(supports=supports)
    return Map(count=count, x=xv, y=yv, x_name=xn, y_name=yn, kind=kind, method=method, fixed=fixed,
               undetermined=undet)


def existence_region(x, y, *, method="mms", **kwargs) -> Map:
    """Where the 1:3 subharmonic exists as a stable state: a Map with count 1 there, 0 elsewhere
    (:func:`stable_count` of the subharmonic minus the harmonic state, which is stable throughout
    wherever this is used; the count of stable harmonic states is checked to be 1)."""
    m = stable_count("subharmonic", x, y, method=method, **kwargs)
    return dataclasses.replace(m, count=np.clip(m.count - 1, 0, None))


# ---------------------------------------------------------------------- one row
def _point_values(row, i):
    """(Params, sigma, F, Lambda) at grid point i of the row."""
    vals = {row.x_name: float(row.x[i]), row.y_name: row.y}
    p = dict(row.params)
    for k in list(vals):
        if k in p:
            p[k] = vals.pop(k)
    sigma = vals.get("sigma", row.sigma)
    F = vals.get("F", row.F)
    Lambda = vals.get("Lambda", row.Lambda)
    return Params(**p), sigma, F, Lambda


def _row(row: _Row):
    """(stable counts, undetermined counts) along the row."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")          # ValidityWarnings: the maps go far from the paper's points
        if row.method == "mms":
            c = np.asarray(_mms_row(row), int)
            return c, np.zeros_like(c)
        st, und = _hb_row(row)
        return np.asarray(st, int), np.asarray(und, int)


def _analysis(row, model, F, Lambda):
    from .mms import primary, subharmonic, superharmonic
    if row.kind == "primary":
        return primary(model, row.mode, convention=row.convention)
    make = superharmonic if row.kind == "superharmonic" else subharmonic
    return make(model, row.mode, Lambda=None if F is not None else Lambda, convention=row.convention,
                F=F if F is not None else None)


def _mms_row(row):
    n = row.x.size
    if row.x_name in EXCITATIONS:               # vectorised along x
        p, sigma, F, Lambda = _point_values(row, 0)
        model = Model(p, n_modes=row.n_modes, supports=row.supports)
        if row.kind == "primary":
            a = _analysis(row, model, None, None)
            if row.x_name == "sigma":
                return a.branches(row.x, F).stable_count.tolist()
            return a.branches(sigma, row.x).stable_count.tolist()
        if row.x_name == "sigma":
            return _analysis(row, model, F, Lambda).branches(row.x).stable_count.tolist()
        a = _analysis(row, model, None, 1.0)
        b = a.response_vs_force(row.x, sigma) if row.x_name == "F" else a.response_vs_Lambda(row.x, sigma)
        return b.stable_count.tolist()
    out = []
    for i in range(n):                          # a parameter along x: one model per point
        p, sigma, F, Lambda = _point_values(row, i)
        model = Model(p, n_modes=row.n_modes, supports=row.supports)
        if row.kind == "primary":
            b = _analysis(row, model, None, None).branches(np.array([sigma]), F)
        else:
            b = _analysis(row, model, F, Lambda).branches(np.array([sigma]))
        out.append(int(b.stable_count[0]))
    return out


def _crossings(branch, grid, to_param=None):
    """(stable, undetermined) counts of a continued branch at each grid value: every crossing
    of the branch is solved at the grid value and takes the verdict of that state itself
    (:func:`fracpipe.hb.grid_states`, warm-started from grid value to grid value); a crossing
    that cannot be solved or certified counts as undetermined."""
    from .hb.continuation import grid_states
    stable = np.zeros(len(grid), int)
    undet = np.zeros(len(grid), int)
    if branch is None or len(branch.states) == 0:
        return stable, undet
    values = [float(g) if to_param is None else float(to_param(g)) for g in grid]
    for j, here in enumerate(grid_states(branch, values)):
        for st in here:
            if st is None or st.stable is None:
                undet[j] += 1
            elif st.stable:
                stable[j] += 1
    return stable, undet


#: continuation step of the map rows (coarser than a plotted curve: only the crossings count;
#: near a fold the amplitude's share of the arclength shortens the steps in the parameter).
#: Halved from 1/30, the maps of bench_maps.py, of the beyond chapter and a 161 x 40 one
#: through the onset of bistability were the same, point for point (tests/test_maps.py)
DS_MAP = 1 / 15


def _hb_row(row):
    from .hb.curves import frequency_branch, mms_folds
    n = row.x.size
    if row.kind == "subharmonic":
        pts, prev = np.zeros((n, 2), int), ()
        for i in range(n):                  # each point's verdicts warm-started from the last one's
            pts[i, 0], pts[i, 1], prev = _hb_sub_point(row, i, prev)
        return pts[:, 0], pts[:, 1]
    p, sigma, F, Lambda = _point_values(row, 0)
    # one continuation along the row: in sigma at a fixed force, or in the force at a fixed sigma
    inner = row.x_name == "F" or (row.x_name == "sigma" and F is not None)
    if inner:
        model = Model(p, n_modes=row.n_modes, supports=row.supports)
        pad = 0.02 * (row.x.max() - row.x.min() + 1e-12)
        if row.x_name == "sigma":
            # beyond the upper fold (estimated by the MMS, with a margin), so that a branch leaving
            # the window on top comes back inside it
            hi = row.x.max() + pad
            folds = mms_folds(model, row.kind, row.mode, F, row.convention)[0]     # (frequency_branch's too)
            top = float(np.max(folds)) if len(folds) else -np.inf                # the upper fold
            if len(folds):
                hi = max(hi, top + 0.3 * abs(top - row.x.min()) + pad)
            try:
                br = frequency_branch(model, F, (row.x.min() - pad, hi), kind=row.kind, mode=row.mode,
                                      ds_max=DS_MAP, stability=False)
            except ValueError as e:
                if not top - row.x.max() > 100.0 * (row.x.max() - row.x.min() + 1e-12):
                    raise
                # stopping short of the fold would miss the branches that come back: say why instead
                raise ValueError(f"the multiple-scales estimate puts the upper fold of this row at "
                                 f"sigma={top:.6g}, far beyond the map's sigma (up to "
                                 f"{float(row.x.max()):.6g}), and the harmonic balance cannot follow the branch "
                                 f"there and back ({e}); the response is nearly undamped: raise eta_bar or "
                                 f"alpha, or take method='mms'") from None
            w = float(model.omega[row.mode - 1])
            return _crossings(br, row.x, lambda g: RESONANCES[row.kind].Omega(g, w))
        c = _force_curve(row, model, sigma, float(row.x.max()))
        return _crossings(c, row.x)
    out = np.zeros((2, n), int)
    for i in range(n):
        p, sigma, F, Lambda = _point_values(row, i)
        model = Model(p, n_modes=row.n_modes, supports=row.supports)
        if F is None:                                     # Λ → the force that produces it here
            F = abs(float(_analysis(row, model, None, Lambda).force(sigma)))
        c = _force_curve(row, model, sigma, F)
        st, und = _crossings(c, np.array([F]))
        out[:, i] = st[0], und[0]
    return out[0], out[1]


def _force_curve(row, model, sigma, F_top):
    """The HB response in F̄ at a fixed σ, continued beyond the upper force fold (estimated by the
    MMS, with a margin) so that a branch born inside the window (the upper one, at the lower
    fold) is reached by coming back."""
    from .hb.curves import force_branch
    far = 1.02 * F_top
    try:
        a = _analysis(row, model, None, None if row.kind == "primary" else 1.0)
        if row.kind == "primary":
            folds = a.force_folds(sigma)
        else:
            Fs = np.geomspace(0.05 * F_top, 20.0 * F_top, 200)
            cnt = a.response_vs_force(Fs, sigma).stable_count
            folds = Fs[cnt > 1]
        if len(folds) and np.min(folds) < F_top:
            far = max(far, 1.3 * float(np.max(folds)))
    except ValueError:
        pass
    return force_branch(model, sigma, far, kind=row.kind, mode=row.mode, ds_max=DS_MAP, stability=False)


def _hb_sub_point(row, i, previous=()):
    """Stable and undetermined states at one point of the 1:3 subharmonic map: the harmonic state
    and the subharmonic ones reached from it (:func:`fracpipe.compare.subharmonic_hb_states`),
    and those states, their verdicts warm-started from ``previous`` (the last point's states)."""
    from .compare import subharmonic_hb_states
    p, sigma, F, Lambda = _point_values(row, i)
    states = subharmonic_hb_states(_analysis(row, Model(p, n_modes=row.n_modes, supports=row.supports), F, Lambda),
                                   sigma, previous)
    return sum(s.stable is True for s in states), sum(s.stable is None for s in states), states
