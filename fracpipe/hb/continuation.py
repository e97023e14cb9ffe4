r"""Pseudo-arclength continuation of periodic states in Ω, in F̄ or in any ``Params`` field.

From a converged :class:`~fracpipe.hb.solve.PeriodicState` the branch is followed in the
scaled unknowns z = (x/x_s, p/p_s) with the tangent predictor and a corrector on the plane
normal to it (the bordered system [R_x R_p; tᵀ]).  The step grows after easy corrections and
shrinks after hard or failed ones; a fold is where the parameter component of the tangent
changes sign, and is located by a secant search along the branch.  The number of harmonics is
checked at every accepted point and raised (the state re-solved) when the highest ones carry
more than ``harmonic_tol``.  Every point gets its Floquet stability.

The result is a :class:`~fracpipe.curves.ResponseCurve` of the amplitude of one harmonic of one
mode against the parameter, with per-point stability and the folds, like the multiple-scales
curves; its ``states`` hold the periodic states.
"""
from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np

from .. import checks
from ..curves import ResponseCurve
from . import compiled
from .residual import HBSystem
from .solve import HARMONIC_TOL, H_MAX, TOL_MIN, PeriodicState, _tail, newton

__all__ = ["continue_curve", "Branch", "states_at"]


class ContinuationError(ValueError):
    """The continuation could not step on."""


#: a corrector that moves farther than this fraction of the step is rejected (the step halved)
MAX_CORRECTION = 0.5
#: a step whose tangent turns by more than this angle (cosine) is rejected (the step halved)
MIN_TURN_COS = float(np.cos(np.radians(30.0)))


@dataclasses.dataclass(frozen=True)
class Branch:
    """A continued branch: the states, the parameter values, the folds.

    Attributes
    ----------
    param : str
        ``"Omega"``, ``"F"`` or a ``Params`` field.
    values : ndarray
        The parameter at each state.
    states : tuple of PeriodicState
    folds : tuple of PeriodicState
        The states at the folds of the parameter (located to the corrector tolerance).
    stop_reason : str
        Why the continuation stopped: ``"reached stop"``, ``"left the bounds"``, or, with a
        RuntimeWarning of the same text, ``"max_points=N reached at …"`` or why the parameter
        could not step on (a subharmonic branch joins its two directions' reasons with ``"; "``).
    fold_index : tuple of int
        Fold i lies on the branch between ``states[fold_index[i]]`` and the next state.
    breaks : tuple of int
        Where a new piece of the branch starts (a branch cropped to a window that it leaves
        and re-enters); empty for one continuous piece.
    verdicts : bool
        Whether the continuation gave every state its Floquet verdict along the way
        (``continue_curve(..., stability=True)``).  Without them :meth:`curve` reports every
        point undetermined; a state still computes its own verdict when asked for, and
        :func:`grid_states` solves and certifies the states at chosen values.
    """

    param: str
    values: np.ndarray
    states: tuple
    folds: tuple
    stop_reason: str
    fold_index: tuple = ()
    breaks: tuple = ()
    verdicts: bool = True

    def ordered(self):
        """The states in the order of the branch with the fold states in their places, and the
        parameter at each: (states, values, piece), ``piece`` numbering the pieces."""
        sts, vals, piece = self._ordered
        return list(sts), vals.copy(), piece.copy()

    @functools.cached_property
    def _ordered(self):
        """:meth:`ordered`, built once (every :func:`states_at` of a map row asks for it)."""
        out, vals, piece = [], [], []
        fold_at = {}
        for f, j in zip(self.folds, self.fold_index):
            fold_at.setdefault(j, []).append(f)
        brk = set(self.breaks)
        p = 0
        for i, st in enumerate(self.states):
            if i in brk:
                p += 1
            out.append(st)
            vals.append(float(self.values[i]))
            piece.append(p)
            if i + 1 not in brk:
                for f in fold_at.get(i, ()):
                    out.append(f)
                    vals.append(float(_param_of(f, self.param)))
                    piece.append(p)
        vals, piece = np.array(vals), np.array(piece, int)
        vals.setflags(write=False)
        piece.setflags(write=False)
        return tuple(out), vals, piece

    def peak(self, mode=1, harmonic=1):
        """The state of largest amplitude of ``harmonic`` of ``mode`` on the branch, located
        between the continuation's points (a branch in Ω or F̄).

        The largest amplitude among the points depends on where the continuation stepped, which
        rounding can change from one machine to another.  Here the amplitude is maximised over the
        parameter on each of the two intervals beside that point (Brent's method, each value a
        Newton solve at that parameter; consecutive states are never separated by a fold, so the
        amplitude is single-valued on each), to 1e-10 in the parameter.  A maximum at an end of
        the branch or at a fold is returned as it is.

        Returns
        -------
        PeriodicState
            Its own Floquet verdict when the branch has them.
        """
        from scipy.optimize import minimize_scalar
        if self.param not in ("Omega", "F"):
            raise ValueError(f"peak takes a branch in Omega or F, not in {self.param!r}")
        mode = checks.integer(mode, "mode", 1, self.states[0].model.n_modes if self.states else 1)
        harmonic = checks.integer(harmonic, "harmonic", 0, 10_000)
        sts, v, piece = self.ordered()
        if not sts:
            raise ValueError("the branch is empty: it has no peak")
        amp = np.array([s.amplitude(mode, harmonic) for s in sts])
        i = int(np.argmax(amp))
        best, best_a = sts[i], float(amp[i])
        folds = {id(f) for f in self.folds}
        if id(sts[i]) in folds:
            return best
        for j in (i - 1, i + 1):
            if not (0 <= j < len(sts)) or piece[j] != piece[i] or v[j] == v[i]:
                continue
            a, b = (sts[j], sts[i]) if j < i else (sts[i], sts[j])
            lo, hi = sorted((v[i], v[j]))
            found = {}

            def neg(p, a=a, b=b, found=found):
                st = _land(a, b, float(p), self.param, stability=False)
                if st is None:
                    return np.inf
                found[float(p)] = st
                return -st.amplitude(mode, harmonic)

            r = minimize_scalar(neg, bounds=(lo, hi), method="bounded",
                                options={"xatol": 1e-10 * max(1.0, abs(v[i]))})
            st = found.get(float(r.x))
            if st is not None and -r.fun > best_a:
                best, best_a = st, float(-r.fun)
        if best is not sts[i] and "floquet" in sts[i].__dict__:
            from .stability import floquet
            best.__dict__["floquet"] = floquet(best, sts[i].__dict__["floquet"]
                                               if sts[i].n_harmonics == best.n_harmonics else None)
        return best

    def curve(self, mode=1, harmonic=1, x=None, name=None) -> ResponseCurve:
        """The amplitude of ``harmonic`` of ``mode`` along the branch as a ResponseCurve.

        ``x`` maps the parameter to the curve's abscissa (e.g. Ω → σ), ``name`` labels it.
        """
        xmap = (lambda v: v) if x is None else checks.function(x, "x")
        name = checks.text(name, "name")
        if self.states:
            mode = self.states[0].model.require_mode(mode)
            # every state has the harmonics 0 … its own H (the continuation raises H where needed)
            H = min(s.n_harmonics for s in (*self.states, *self.folds))
            harmonic = checks.integer(harmonic, "harmonic", 0, H)
        a = np.array([s.amplitude(mode, harmonic) for s in self.states])
        # a branch continued without verdicts: undetermined, not computed here one by one
        verdict = [s.stable if self.verdicts else None for s in self.states]
        stable = np.array([v is True for v in verdict], bool)
        undetermined = np.array([v is None for v in verdict], bool)
        fa = np.array([s.amplitude(mode, harmonic) for s in self.folds])
        fx = np.array([_param_of(s, self.param) for s in self.folds])
        return ResponseCurve(x=np.asarray(xmap(self.values), float), a=a, stable=stable,
                             folds_x=np.asarray(xmap(fx), float) if fx.size else np.zeros(0), folds_a=fa,
                             name=name or self.param, a_name=f"a{harmonic}", undetermined=undetermined,
                             breaks=np.asarray(self.breaks, int))


def _param_of(state, param):
    if param == "Omega":
        return state.Omega
    if param == "F":
        return state.F
    return getattr(state.model.params, param)


class _Problem:
    """R(x, p) and its derivatives for the continuation parameter."""

    def __init__(self, state, param, stability=True):
        self.param = param
        self.stability = stability
        self.period = state.period
        self.F, self.Omega, self.model = state.F, state.Omega, state.model
        self._systems = {}

    def system(self, p, H):
        if self.param in ("Omega", "F"):
            model = self.model
        else:
            try:
                model = self.model.replace(**{self.param: float(p)})
            except ValueError as e:
                raise ContinuationError(f"the continuation in {self.param} cannot step on at {self.param}={p:.8g}: {e}") from None
        key = (None if self.param in ("Omega", "F") else float(p), H)
        if key not in self._systems:
            if len(self._systems) > 8:
                self._systems.clear()
            self._systems[key] = HBSystem(model, self.period, H)
        return self._systems[key]

    def args(self, p):
        Omega = p if self.param == "Omega" else self.Omega
        F = p if self.param == "F" else self.F
        return Omega, F

    def R(self, x, p, H):
        Omega, F = self.args(p)
        return self.system(p, H).evaluate(x, Omega, F, jacobian=False)[0]

    def full(self, x, p, H):
        """(R, R_x, R_p, scale)."""
        Omega, F = self.args(p)
        s = self.system(p, H)
        if self.param == "Omega":
            return s.evaluate_all(x, Omega, F)
        R, Rx, scale = s.evaluate(x, Omega, F)
        if self.param == "F":
            Rp = -s.fvec.ravel()
        else:
            h = 1e-6 * max(1.0, abs(p))
            Rp = (self.R(x, p + h, H) - self.R(x, p - h, H)) / (2 * h)
        return R, Rx, Rp, scale

    def jac(self, x, p, H):
        """(R_x, R_p)."""
        _, Rx, Rp, _ = self.full(x, p, H)
        return Rx, Rp

    def state(self, x, p, H, res, previous=None):
        """The PeriodicState at (x, p), with its Floquet exponents (warm-started from ``previous``)."""
        Omega, F = self.args(p)
        system = self.system(p, H)
        st = PeriodicState(system.model, float(F), float(Omega), self.period, np.array(x), H, float(res))
        st.__dict__["system"] = system             # the same HBSystem, built once per (model, H)
        if self.stability:
            from .stability import floquet
            warm = previous.floquet if previous is not None and "floquet" in previous.__dict__ else None
            st.__dict__["floquet"] = floquet(st, warm)
        return st


def _norm(v):
    """‖v‖₂ of a real vector with ``np.linalg.norm``'s own arithmetic (the square root of
    ``v.dot(v)``: the same bits), without its overhead (a continuation asks several times per
    step)."""
    return math.sqrt(v.dot(v))


def _land(a: PeriodicState, b: PeriodicState, value, param="Omega", stability=True):
    """The state at ``param`` = ``value`` (``"Omega"`` or ``"F"``) on the branch between the
    consecutive states ``a`` and ``b``: Newton's method at that value from the linear
    interpolation (in the larger H of the two), with its own Floquet exponents (warm-started
    from the nearer state) unless ``stability`` is False; None if Newton's method fails or
    lands farther from the interpolation than the two states are apart."""
    Ha = max(a.n_harmonics, b.n_harmonics)
    # the system of the state that has the larger H, as the continuation built it (its tables
    # and the Hill problem's arguments computed once), or a new one (the same numbers either way)
    big = next((s.system for s in (a, b) if s.n_harmonics == Ha and s.system.kernel == "numba"), None)
    if big is None:
        big = HBSystem(a.model, a.period, Ha)
    xa, xb = [s.x if s.system is big else s.system.pad(s.x, big) for s in (a, b)]
    pa, pb = _param_of(a, param), _param_of(b, param)
    frac = min(max((value - pa) / (pb - pa), 0.0), 1.0) if pb != pa else 0.5
    x0 = xa + frac * (xb - xa)
    Omega, F = (value, a.F) if param == "Omega" else (a.Omega, value)
    try:
        x, rr, _ = newton(big, x0, Omega, F, 1e-10)
    except ValueError:
        return None
    if _norm(x - x0) > max(_norm(xb - xa), 1e-12 * _norm(x0)):
        return None
    st = PeriodicState(a.model, float(F), float(Omega), a.period, x, Ha, float(rr))
    st.__dict__["system"] = big
    near = a if frac <= 0.5 else b
    if stability and "floquet" in near.__dict__:   # the branch has its verdicts: this state gets its own
        from .stability import floquet
        warm = near.__dict__["floquet"]            # (floquet carries it over another truncation)
        st.__dict__["floquet"] = floquet(st, warm)
    return st                              # (otherwise when it is first asked for, like its neighbours)


def states_at(branch, value):
    """The states of a continued branch at ``value`` of its parameter (Ω or F̄), each solved
    there with its own Floquet verdict, one per crossing of the branch (fold states in their
    places); a crossing where Newton's method fails, or two crossings that reach one state,
    give None in their places (undetermined)."""
    _check_branch(branch, "states_at")
    value = checks.real(value, "value")
    return [st for _, st in _crossings(branch, value)]


def _check_branch(branch, name):
    """A continued branch in Ω or F̄, as :func:`states_at` and :func:`grid_states` take it."""
    checks.instance(branch, "branch", Branch, "a fracpipe.hb.Branch")
    if branch.param not in ("Omega", "F"):
        raise ValueError(f"{name} takes a branch in Omega or F, not in {branch.param!r}")


def _crossings(branch, value):
    """:func:`states_at`'s crossings as (position, state): the position is the index in
    ``branch._ordered`` of the state there, or of the first of the two it was landed between."""
    return _crossings_all(branch, [value])[0]


def _crossings_all(branch, values):
    """:func:`_crossings` at each of ``values`` (floats), the masks of every value at once."""
    sts, v, piece = branch._ordered
    values = np.asarray(values, float)
    tol = 1e-12 * np.maximum(1.0, np.abs(values))[:, None]
    d = v[None, :] - values[:, None]
    at = np.abs(d) <= tol
    # a state exactly there (an edge, a fold): once, unless the previous one was too
    first = at.copy()
    first[:, 1:] &= (piece[1:] != piece[:-1])[None, :] | ~at[:, :-1]
    # a crossing between two consecutive states of one piece, neither of them exactly there
    cross = np.zeros(d.shape, bool)
    cross[:, :-1] = ~at[:, :-1] & ~at[:, 1:] & (piece[1:] == piece[:-1])[None, :] & (d[:, :-1] * d[:, 1:] < 0)
    hits = first | cross
    return [_landed(branch, sts, float(value), np.flatnonzero(hits[j]), first[j])
            for j, value in enumerate(values.tolist())]


def _landed(branch, sts, value, where, first):
    """The crossings at ``value`` (positions ``where``; ``first`` marks a state exactly there) as
    (position, state), two that reach one state set to None."""
    out = []
    for i in where.tolist():
        out.append([i, sts[i] if first[i] else _land(sts[i], sts[i + 1], value, branch.param)])
    # two crossings that reached one state cannot both be trusted
    for i in range(len(out)):
        for j in range(i + 1, len(out)):
            a, b = out[i][1], out[j][1]
            if a is None or b is None:
                continue
            big = a.system if a.n_harmonics >= b.n_harmonics else b.system   # (the larger H: pad needs only H, N)
            xa, xb = a.system.pad(a.x, big), b.system.pad(b.x, big)
            if _norm(xa - xb) <= 1e-7 * max(_norm(xa), 1e-300):
                out[i][1] = out[j][1] = None
    return [tuple(o) for o in out]


def grid_states(branch, values) -> list:
    """The states of a continued branch at each of ``values`` of its parameter, every crossing
    solved there (:func:`states_at`) with its certified Floquet verdict.

    A crossing whose state has no verdict yet (the branch was continued without them, or the
    state was landed between two without) is warm-started from its neighbour along the branch
    among the crossings at all the values (the one before it on the same piece), as a
    continuation warm-starts each state from the one before; the verdict is certified either
    way (a poor start falls back to the global search), so only the cost depends on it.
    Through a fold that neighbour is the last crossing before it, at the nearest value; taken
    value by value instead, a crossing's index changes where the number of crossings does, and
    the start would come from another branch.

    Returns
    -------
    list of list
        One list per value: its crossings in the branch's order, None where one cannot be
        solved (see :func:`states_at`).
    """
    from .stability import floquet
    _check_branch(branch, "grid_states")
    values = checks.real_array(values, "values", -checks.FLOAT_LIMIT, checks.FLOAT_LIMIT, ndim=1)
    found = _crossings_all(branch, values)
    _, v, piece = branch._ordered
    # every crossing in the branch's order: by position, and between two states by the value
    # in the direction the branch runs there
    order = []
    for a, here in enumerate(found):
        for i, st in here:
            if st is not None:
                run = v[i + 1] - v[i] if i + 1 < v.size and piece[i + 1] == piece[i] else 0.0
                order.append((i, float(values[a]) * (1.0 if run >= 0 else -1.0), st))
    order.sort(key=lambda e: (e[0], e[1]))
    prev, prev_piece = None, -1
    for i, _, st in order:
        warm = prev if piece[i] == prev_piece else None
        if "floquet" not in st.__dict__:
            st.__dict__["floquet"] = floquet(st, warm)
        prev, prev_piece = st.floquet, piece[i]
    return [[st for _, st in here] for here in found]


def _scaled_residual(prob, x, p, H):
    Omega, F = prob.args(p)
    s = prob.system(p, H)
    r = s.residual(x, Omega, F)
    return float(np.max(np.abs(r))) / s.scale(x, Omega, F)


def continue_curve(state: PeriodicState, param="Omega", stop=None, *, ds=None, ds_max=None, max_points=2000,
                   tol=1e-10, harmonic_tol=HARMONIC_TOL, bounds=None, direction=None, stability=True) -> Branch:
    """Follow the branch through ``state`` in ``param`` until ``stop`` (or ``bounds``, or ``max_points``).

    Parameters
    ----------
    state : PeriodicState
        A converged start (from :func:`fracpipe.hb.solve`).
    param : str
        ``"Omega"``, ``"F"`` or a field of :class:`~fracpipe.Params`.
    stop : float
        The parameter value to reach; the branch is followed through its folds until it passes it.
    ds, ds_max : float, optional
        First and largest step in the scaled arclength (default: 1/200 and 1/60 of the way).
    bounds : (float, float), optional
        Stop where the parameter leaves this interval (default: between the start and ``stop``,
        widened by half the distance on the start's side, so that folds behind the start are kept).
    direction : {+1, −1}, optional
        The initial direction of the parameter (default: towards ``stop``).
    stability : bool
        Compute every state's Floquet verdict along the way (warm-started from the previous
        state); with False a state computes it when it is first asked for (the maps, which
        solve their own states at the grid values, need none of the others).

    Raises
    ------
    ValueError
        For invalid input, or when the continuation cannot step on (the message says where
        and why).
    """
    checks.instance(state, "state", PeriodicState, "a fracpipe.hb.PeriodicState")
    fields = list(state.model.params.to_dict())
    checks.choice(param, "param", ("Omega", "F", *fields))
    p0 = float(_param_of(state, param))
    reach = 1e6 * max(1.0, abs(p0))
    stop = checks.real(stop, "stop", p0 - reach, p0 + reach,
                       hint=f" (within a million times the start's {param}={p0:.8g} of it)")
    if stop == p0:
        raise ValueError(f"stop={checks.show(stop)} equals the start's {param}")
    tol = checks.real(tol, "tol", TOL_MIN, 1e-3, hint=" (below, double precision cannot reach it)")
    harmonic_tol = checks.real(harmonic_tol, "harmonic_tol", 0.0, 1e-2, lo_open=True)
    max_points = checks.integer(max_points, "max_points", 2, checks.MAX_POINTS)
    span = abs(stop - p0)
    if bounds is None:
        lo, hi = sorted((p0 - 0.5 * (stop - p0), stop))
    else:
        lo, hi = checks.real_array(bounds, "bounds", -checks.FLOAT_LIMIT, checks.FLOAT_LIMIT, shape=(2,))
        if not lo < hi:
            raise ValueError(f"bounds={checks.show(tuple(bounds))} must be increasing (lo < hi)")
        if not lo <= p0 <= hi:
            raise ValueError(f"bounds={checks.show(tuple(bounds))} must contain the start's {param}={p0:.8g}")
    if param == "Omega":
        lo = max(lo, 1e-9)
    if direction is not None and checks.real(direction, "direction") not in (1.0, -1.0):
        raise ValueError(f"direction={checks.show(direction)} must be +1 or -1 (the initial direction of {param})")
    sign = np.sign(stop - p0) if direction is None else float(direction)
    prob = _Problem(state, param, checks.flag(stability, "stability"))
    H = state.n_harmonics
    x = np.array(state.x, float)
    xs = max(float(np.max(np.abs(x))), 1e-12)
    ps = span
    ds_min = 1e-9
    hint = " (a fraction of the scaled way to stop)"
    ds = 1.0 / 200.0 if ds is None else checks.real(ds, "ds", ds_min, 1.0, hint=hint)
    ds_max = 1.0 / 60.0 if ds_max is None else checks.real(ds_max, "ds_max", ds_min, 1.0, hint=hint)

    # in Ω or F̄, the corrector and the tangent run compiled (fracpipe.hb.compiled), one call each
    fast = param in ("Omega", "F") and prob.system(p0, H).kernel == "numba"

    def tangent(x, p, t_prev, jac=None):
        Rx, Rp = prob.jac(x, p, H) if jac is None else jac
        if fast:
            t, ok = compiled.hb_tangent(Rx, Rp, float(xs), float(ps), np.ascontiguousarray(t_prev, float))
            if ok:
                return t                                  # (a singular system: NumPy says so below)
        A = np.zeros((x.size + 1, x.size + 1))
        A[:-1, :-1] = Rx * xs
        A[:-1, -1] = Rp * ps
        A[-1] = t_prev
        b = np.zeros(x.size + 1)
        b[-1] = 1.0
        t = np.linalg.solve(A, b)
        return t / np.linalg.norm(t)

    # initial tangent: the parameter direction requested
    t0 = np.zeros(x.size + 1)
    t0[-1] = sign
    t = tangent(x, p0, t0)
    if np.sign(t[-1]) != sign and t[-1] != 0:
        t = -t
    states = [prob.state(x, p0, H, state.residual, state)]      # (warm if the start has its verdict)
    values = [p0]
    folds, fold_index = [], []
    p = p0
    reason = "reached stop"

    last_jac = [None]

    def correct(z_pred, t, H):
        """Newton on [R(z) = 0; t·(z − z_pred) = 0] in the scaled unknowns."""
        last_jac[0] = None
        if fast:
            status, z, it, rr, Rx, Rp = compiled.hb_correct(z_pred, np.ascontiguousarray(t, float), float(xs),
                                                            float(ps), float(tol), 12, param == "F",
                                                            float(prob.Omega), float(prob.F),
                                                            *prob.system(None, H)._args)
            if status == 0:
                last_jac[0] = (Rx, Rp, H)
                return z, it, rr
            return None, it, (rr if status == 1 else np.inf)
        z = z_pred.copy()
        for it in range(12):
            xk, pk = z[:-1] * xs, z[-1] * ps
            r, Rx, Rp, sc = prob.full(xk, pk, H)
            rr = float(np.max(np.abs(r))) / sc
            g = float(t @ (z - z_pred))
            if rr <= tol and abs(g) <= 1e-12:
                last_jac[0] = (Rx, Rp, H)          # the Jacobian at the converged point, for the tangent
                return z, it, rr
            A = np.zeros((z.size, z.size))
            A[:-1, :-1] = Rx * xs
            A[:-1, -1] = Rp * ps
            A[-1] = t
            try:
                dz = np.linalg.solve(A, -np.r_[r, g])
            except np.linalg.LinAlgError:
                return None, it, np.inf
            z = z + dz
            if not np.all(np.isfinite(z)):
                return None, it, np.inf
        return None, 12, rr

    z = np.r_[x / xs, p / ps]
    while len(states) < max_points:
        z_pred = z + ds * t
        try:
            z_new, its, rr = correct(z_pred, t, H)
        except ContinuationError as e:             # the parameter left its valid range
            if ds > 1e-4:
                ds *= 0.25
                continue
            reason = str(e)
            break
        if z_new is None:
            ds *= 0.5
            if ds < ds_min:
                raise ContinuationError(f"the continuation in {param} cannot step on at {param}={p:.8g} "
                                        f"(amplitude {states[-1].amplitude(1, 1):.6g}): the corrector does not converge "
                                        f"even with a step of {ds_min:g} (scaled residual {rr:.2e})")
            continue
        x_new, p_new = z_new[:-1] * xs, z_new[-1] * ps
        system = prob.system(p_new, H)
        if _tail(system, x_new) > harmonic_tol and H < H_MAX:
            # more harmonics: re-solve the last accepted point with them and retry the step
            H2 = min(H_MAX, H + max(2, H // 2))
            small, bigger = prob.system(p, H), prob.system(p, H2)
            x_prev, _, _ = newton(bigger, small.pad(z[:-1] * xs, bigger), *prob.args(p), tol)
            t_prev = np.r_[small.pad(t[:-1] * xs, bigger) / xs, t[-1]]
            H = H2
            z = np.r_[x_prev / xs, p / ps]
            t = tangent(x_prev, p, t_prev)
            if float(t @ t_prev) < 0:
                t = -t
            # (warm-started from the state it replaces: the same Ω and roots, fewer harmonics)
            states[-1] = prob.state(x_prev, p, H, _scaled_residual(prob, x_prev, p, H), states[-1])
            continue
        jac = last_jac[0][:2] if last_jac[0] is not None and last_jac[0][2] == H else None
        t_new = tangent(x_new, p_new, t, jac)
        if float(t_new @ t) < 0:
            t_new = -t_new
        # guards: a corrector that moved far from the predictor, or a tangent that turned
        # sharply, may have jumped to another branch: halve the step and retry
        moved = _norm(z_new - z_pred)
        turn = float(t_new @ t)
        if (moved > MAX_CORRECTION * ds or turn < MIN_TURN_COS) and ds > 16 * ds_min:
            ds *= 0.5
            continue
        if np.sign(t_new[-1]) != np.sign(t[-1]) and t[-1] != 0:       # a fold between the two points
            folds.append(_locate_fold(prob, correct, tangent, z, t, ds, xs, ps, H, states[-1]))
            fold_index.append(len(states) - 1)
        z, t, p = z_new, t_new, p_new
        amp = float(np.max(np.abs(x_new)))
        if amp > 2.0 * xs:                       # keep the scaled amplitude of order one
            z[:-1] *= xs / amp
            t = np.r_[t[:-1] * xs / amp, t[-1]]
            t /= np.linalg.norm(t)
            xs = amp
        if not lo <= p_new <= hi:                 # land on the bound: a fixed-parameter solve from the last state
            edge = lo if p_new < lo else hi
            x_prev, p_prev = states[-1].x, values[-1]
            frac = (edge - p_prev) / (p_new - p_prev) if p_new != p_prev else 1.0
            try:
                sysm = prob.system(edge, H)
                x_e, rr_e, _ = newton(sysm, x_prev + frac * (x_new - x_prev), *prob.args(edge), tol)
                states.append(prob.state(x_e, edge, H, rr_e, states[-1]))
                values.append(edge)
            except ValueError:
                states.append(prob.state(x_new, p_new, H, rr, states[-1]))
                values.append(p_new)
            reason = "reached stop" if edge == (hi if stop >= p0 else lo) or abs(edge - stop) < 1e-12 else "left the bounds"
            break
        states.append(prob.state(x_new, p_new, H, rr, states[-1]))
        values.append(p_new)
        if its <= 3:
            ds = min(ds * 1.6, ds_max)
        elif its >= 7:
            ds *= 0.6
    else:
        reason = (f"max_points={max_points} reached at {param}={p:.8g}, before {param}={stop:.8g} or the bounds "
                  f"[{lo:.8g}, {hi:.8g}]: the branch goes on (a larger max_points follows it further)")
    if reason not in ("reached stop", "left the bounds"):
        import warnings
        warnings.warn(reason, RuntimeWarning, stacklevel=2)
    return Branch(param=param, values=np.array(values), states=tuple(states), folds=tuple(folds), stop_reason=reason,
                  fold_index=tuple(fold_index), verdicts=prob.stability)


def _locate_fold(prob, correct, tangent, z, t, ds, xs, ps, H, previous=None):
    """The state where dp/ds = 0 between z and z + ds·t: a secant search on the parameter component
    of the tangent along the branch; its Floquet exponents warm-started from ``previous`` (the
    last accepted state, at z)."""
    def at(h):
        z_h, _, rr = correct(z + h * t, t, H)
        if z_h is None:
            return None, None, None
        x_h, p_h = z_h[:-1] * xs, z_h[-1] * ps
        return z_h, tangent(x_h, p_h, t)[-1], rr

    a, b = 0.0, ds
    ta = t[-1]
    zb, tb, rb = at(b)
    if zb is None:                    # the last accepted point stands for the fold, with its own residual
        x0, p0 = z[:-1] * xs, z[-1] * ps
        return prob.state(x0, p0, H, _scaled_residual(prob, x0, p0, H), previous)
    best = (zb, rb)
    for _ in range(40):
        if tb == ta:
            break
        c = b - tb * (b - a) / (tb - ta)
        if not (min(a, b) - ds <= c <= max(a, b) + ds):
            c = 0.5 * (a + b)
        zc, tc, rc = at(c)
        if zc is None:
            break
        best = (zc, rc)
        if abs(tc) <= 1e-12 or abs(c - b) <= 1e-12 * max(1.0, abs(b)):
            break
        a, ta, b, tb = b, tb, c, tc
    zf, rr = best
    return prob.state(zf[:-1] * xs, zf[-1] * ps, H, rr, previous)
