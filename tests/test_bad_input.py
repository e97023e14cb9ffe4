"""Bad input, as a careful user gives it: a table of API and CLI cases.

Every case must end in one of two ways:

* a ``ValueError`` whose message names the parameter (the fragment in the table); or
* for a valid edge case, a result that is entirely finite (no silent NaN or inf).

Anything else is counted as a failure of its class: a raw exception (another type), a silent
non-finite result, or a misleading message (a ValueError that does not name the parameter).
``python tests/test_bad_input.py`` prints the counts by class.
"""
import os
import subprocess
import sys
import warnings

import numpy as np
import pytest

from fracpipe import (Lambda_from_force, Model, Params, PhysicalPipe, critical_velocity, force_from_Lambda,
                      free_decay, hb, integrate, mode_shape, primary, subharmonic, superharmonic)
from fracpipe.curves import Branches, ResponseCurve
from fracpipe.figures import paper_figure
from fracpipe.simulate import steady_response, sweep

P = Params()
M1 = Model(P, n_modes=1)
M2 = Model(P, n_modes=2)
PR = primary(M1, 1)
SH = superharmonic(M1, 1, Lambda=0.5)
SB = subharmonic(M1, 1, Lambda=1.0)
NAN, INF = float("nan"), float("inf")


def _curve():
    return PR.frequency_response(10.0, (-1, 1), n=11)


# (id, call, fragment): fragment None means "valid: must return finite results"
API = [
    # ---- Params: ranges, types, booleans, names
    ("alpha-above-1", lambda: Params(alpha=1.0000001), "alpha=1.0000001"),
    ("alpha-zero", lambda: Params(alpha=0.0), "alpha"),
    ("alpha-bool", lambda: Params(alpha=True), "alpha"),
    ("alpha-nan", lambda: Params(alpha=NAN), "alpha"),
    ("alpha-str", lambda: Params(alpha="0.5"), "alpha"),
    ("alpha-complex", lambda: Params(alpha=0.5 + 0j), "alpha"),
    ("alpha-array", lambda: Params(alpha=np.array([0.5, 0.6])), "alpha"),
    ("eps-negative", lambda: Params(eps=-0.1), "eps"),
    ("eps-zero", lambda: Params(eps=0.0), "eps"),
    ("eps-inf", lambda: Params(eps=INF), "eps"),
    ("beta-one", lambda: Params(beta=1.0), "beta"),
    ("beta-negative", lambda: Params(beta=-0.2), "beta"),
    ("u-negative", lambda: Params(u=-1.0), "u"),
    ("u-critical", lambda: primary(Model(Params(u=critical_velocity(1, 1.0)))), "u"),
    ("u-supercritical", lambda: primary(Model(Params(u=4.0))), "u"),
    ("u-supercritical-hb", lambda: hb.solve(Model(Params(u=4.0)), 10.0, 3.0), "u"),
    # supercritical time integration is valid: the cubic stretching bounds the buckled motion
    ("u-supercritical-integrate-valid", lambda: integrate(Model(Params(u=4.0)), 20.0, 0.01, y0=[0.01, 0.0]).y,
     None),
    ("xi0-zero", lambda: Params(xi0=0.0), "xi0"),
    ("xi0-one", lambda: Params(xi0=1.0), "xi0"),
    ("xi0-node-mode2", lambda: primary(Model(Params(xi0=0.5)), 2), "xi0"),
    ("eta-negative", lambda: Params(eta_bar=-1.0), "eta_bar"),
    ("gamma-nan", lambda: Params(gamma=NAN), "gamma"),
    ("chi-negative", lambda: Params(chi=-1.0), "chi"),
    ("params-unknown", lambda: Params(alfa=0.5), "alfa"),
    ("replace-unknown", lambda: P.replace(alfa=0.5), "alfa"),
    ("replace-bad", lambda: P.replace(alpha=2.0), "alpha"),
    ("params-positional-too-many", lambda: Params(*range(1, 10)), "Params"),
    ("params-valid-edge", lambda: primary(Model(Params(alpha=1.0, eta_bar=0.0))).branches(0.0, 10.0), None),
    # ---- Model
    ("n-modes-zero", lambda: Model(P, n_modes=0), "n_modes"),
    ("n-modes-float", lambda: Model(P, n_modes=2.5), "n_modes"),
    ("n-modes-bool", lambda: Model(P, n_modes=True), "n_modes"),
    ("n-modes-huge", lambda: Model(P, n_modes=10**6), "n_modes"),
    ("model-params-dict", lambda: Model({"alpha": 0.5}), "params"),
    # ---- shapes and critical speeds
    ("mode-shape-n0", lambda: mode_shape(0, 0.5), "n"),
    ("mode-shape-xi-nan", lambda: mode_shape(1, NAN), "xi"),
    ("mode-shape-xi-out", lambda: mode_shape(1, 1.5), "xi"),
    ("critical-n0", lambda: critical_velocity(0), "n"),
    ("critical-gamma-neg", lambda: critical_velocity(1, -1.0), "gamma"),
    # ---- primary resonance
    ("primary-mode0", lambda: primary(M1, 0), "mode"),
    ("primary-mode-beyond", lambda: primary(M1, 2), "mode"),
    ("primary-mode-float", lambda: primary(M1, 1.5), "mode"),
    ("primary-model-none", lambda: primary(None), "model"),
    ("primary-convention", lambda: primary(M1, 1, convention="bogus"), "convention"),
    ("primary-convention-int", lambda: primary(M1, 1, convention=3), "convention"),
    ("fr-n0", lambda: PR.frequency_response(10.0, (-1, 1), n=0), "n"),
    ("fr-n1", lambda: PR.frequency_response(10.0, (-1, 1), n=1), "n"),
    ("fr-n-float", lambda: PR.frequency_response(10.0, (-1, 1), n=10.5), "n"),
    ("fr-n-huge", lambda: PR.frequency_response(10.0, (-1, 1), n=10**8), "n"),
    ("fr-range-reversed", lambda: PR.frequency_response(10.0, (1, -1)), "sigma_range"),
    ("fr-range-equal", lambda: PR.frequency_response(10.0, (1, 1)), "sigma_range"),
    ("fr-range-nan", lambda: PR.frequency_response(10.0, (NAN, 1)), "sigma_range"),
    ("fr-range-three", lambda: PR.frequency_response(10.0, (0, 1, 2)), "sigma_range"),
    ("fr-range-scalar", lambda: PR.frequency_response(10.0, 1.0), "sigma_range"),
    ("fr-F-nan", lambda: PR.frequency_response(NAN, (-1, 1)), "F"),
    ("fr-F-inf", lambda: PR.frequency_response(INF, (-1, 1)), "F"),
    ("fr-F-str", lambda: PR.frequency_response("10", (-1, 1)), "F"),
    ("fr-F-bool", lambda: PR.frequency_response(True, (-1, 1)), "F"),
    ("fr-omega-negative", lambda: PR.frequency_response(10.0, (-PR.omega - 5, 0)), "sigma"),
    ("branches-sigma-nan", lambda: PR.branches(np.array([0.0, NAN]), 10.0), "sigma"),
    ("branches-omega-negative", lambda: PR.branches(-PR.omega - 1.0, 10.0), "sigma"),
    ("branches-far-detuning", lambda: PR.branches(np.array([-0.9 * PR.omega, 50.0, 1e4]), 10.0), None),
    ("amplitudes-F-array-nan", lambda: PR.amplitudes(0.0, np.array([1.0, NAN])), "F"),
    ("peak-F-zero-valid", lambda: PR.peak(0.0), None),
    ("force-response-Fmax-neg", lambda: PR.force_response(0.0, -5.0), "F_max"),
    ("force-response-n0", lambda: PR.force_response(0.0, 50.0, n=0), "n"),
    ("response-vs-bogus", lambda: PR.response_vs("bogus", [0.5], 0.0, 10.0), "name"),
    ("response-vs-values-nan", lambda: PR.response_vs("alpha", [0.5, NAN], 0.0, 10.0), "alpha"),
    ("response-vs-alpha-out", lambda: PR.response_vs("alpha", [0.5, 1.5], 0.0, 10.0), "alpha"),
    ("response-vs-empty", lambda: PR.response_vs("alpha", [], 0.0, 10.0), "alpha is empty"),
    ("backbone-a-negative", lambda: PR.backbone(-1.0), "a"),
    ("stable-a-nan", lambda: PR.stable(NAN, 0.0), "a"),
    # ---- the link between Lambda and F
    ("lff-omega-negative", lambda: Lambda_from_force(M1, 100.0, -3.0), "Omega"),
    ("lff-omega-zero", lambda: Lambda_from_force(M1, 100.0, 0.0), "Omega"),
    ("lff-F-nan", lambda: Lambda_from_force(M1, NAN, 3.0), "F"),
    ("ffl-Lambda-negative", lambda: force_from_Lambda(M1, -1.0, 3.0), "Lambda"),
    ("ffl-omega-nan", lambda: force_from_Lambda(M1, 1.0, NAN), "Omega"),
    ("ffl-paper-at-resonance", lambda: force_from_Lambda(M1, 1.0, float(np.sqrt(M1.c1[0])), 1, "paper"), "Omega"),
    # ---- secondary resonances
    ("super-Lambda-negative", lambda: superharmonic(M1, 1, Lambda=-0.5), "Lambda"),
    ("super-Lambda-nan", lambda: superharmonic(M1, 1, Lambda=NAN), "Lambda"),
    ("super-Lambda-bool", lambda: superharmonic(M1, 1, Lambda=True), "Lambda"),
    ("super-both", lambda: superharmonic(M1, 1, Lambda=0.5, F=100.0), "Lambda"),
    ("super-neither-is-Lambda-1", lambda: superharmonic(M1, 1).branches(np.array([0.0])), None),
    ("super-F-inf", lambda: superharmonic(M1, 1, F=INF), "F"),
    ("super-sigma-omega-negative", lambda: SH.amplitudes(-10 * SH.omega - 100.0), "sigma"),
    ("super-fr-n0", lambda: SH.frequency_response((-1, 1), n=0), "n"),
    ("super-response-vs-bogus", lambda: SH.response_vs("bogus", [1.0], 0.0), "name"),
    ("super-response-vs-Lambda-nan", lambda: SH.response_vs_Lambda([0.5, NAN], 0.0), "Lambda"),
    ("super-response-vs-force-empty", lambda: SH.response_vs_force([], 0.0), "forces is empty"),
    ("super-far-detuning", lambda: SH.branches(np.array([-5.0, 0.0, 200.0])), None),
    ("sub-Lambda-zero-valid", lambda: SB.__class__.build(M1, 1, SB.convention, 0.0, None).branches(np.array([0.0, 5.0])),
     None),
    ("sub-Lambda-negative", lambda: subharmonic(M1, 1, Lambda=-1.0), "Lambda"),
    ("sub-sigma-omega-negative", lambda: SB.amplitudes(-1e6), "sigma"),
    ("sub-existence-Lambda-max-neg", lambda: SB.existence_Lambda(0.0, -1.0), "Lambda_max"),
    ("sub-initial-state-a-negative", lambda: SB.initial_state(1.0, -1.0), "a"),
    ("sub-far-detuning", lambda: SB.branches(np.array([-3.0, 0.0, 500.0])), None),
    ("shift-a-negative", lambda: PR.nonlinear_shift(-1.0), "a"),
    ("shift-a-nan", lambda: SB.nonlinear_shift([1.0, NAN]), "a"),
    ("shift-a-bool", lambda: SH.nonlinear_shift(True), "a"),
    ("shift-a-str", lambda: SB.nonlinear_shift("2"), "a"),
    ("shift-a-zero-valid", lambda: SB.nonlinear_shift([0.0, 2.0]), None),
    ("sub-response-vs-bogus", lambda: SB.response_vs("bogus", [1.0], 0.0), "name"),
    # ---- free decay
    ("free-a0-negative", lambda: free_decay(M1, -1.0), "a0"),
    ("free-a0-nan", lambda: free_decay(M1, NAN), "a0"),
    ("free-mode0", lambda: free_decay(M1, 1.0, 0), "mode"),
    # ---- time integration
    ("int-F-nan", lambda: integrate(M1, 1.0, 0.01, F=NAN, Omega=3.0), "F"),
    ("int-Omega-nan", lambda: integrate(M1, 1.0, 0.01, F=1.0, Omega=NAN), "Omega"),
    ("int-Omega-negative", lambda: integrate(M1, 1.0, 0.01, F=1.0, Omega=-3.0), "Omega"),
    ("int-y0-nan", lambda: integrate(M1, 1.0, 0.01, y0=[NAN]), "y0"),
    ("int-y0-shape", lambda: integrate(M1, 1.0, 0.01, y0=[1.0, 2.0, 3.0]), "y0"),
    ("int-v0-inf", lambda: integrate(M1, 1.0, 0.01, v0=[INF]), "v0"),
    ("int-dt-zero", lambda: integrate(M1, 1.0, 0.0), "dt"),
    ("int-dt-negative", lambda: integrate(M1, 1.0, -0.01), "dt"),
    ("int-dt-unstable", lambda: integrate(M2, 10.0, 1.0), "dt"),
    ("int-t-end-negative", lambda: integrate(M1, -1.0, 0.01), "t_end"),
    ("int-t-end-nan", lambda: integrate(M1, NAN, 0.01), "t_end"),
    ("int-method", lambda: integrate(M1, 1.0, 0.01, method="rk4"), "method"),
    ("int-steps-limit", lambda: integrate(M1, 1e7, 0.01), "max_steps"),
    ("int-gl-steps-limit", lambda: integrate(M1, 1e4, 0.01, method="gl"), "max_steps"),
    ("int-max-steps-bad", lambda: integrate(M1, 1.0, 0.01, max_steps=0), "max_steps"),
    ("int-unknown-option", lambda: integrate(M1, 1.0, 0.01, tolerance=1e-3), "tolerance"),
    ("int-valid", lambda: integrate(M2, 2.0, 0.01, F=10.0, Omega=6.8).y, None),
    ("steady-settle-negative", lambda: steady_response(M1, 10.0, 3.0, settle_periods=-1), "settle_periods"),
    ("steady-steps-3", lambda: steady_response(M1, 10.0, 3.0, steps_per_period=3), "steps_per_period"),
    ("steady-Omega-zero", lambda: steady_response(M1, 10.0, 0.0), "Omega"),
    ("steady-order-zero", lambda: steady_response(M1, 10.0, 3.0, order=0.0), "order"),
    ("sweep-Omegas-nan", lambda: sweep(M1, 10.0, [3.0, NAN]), "Omegas"),
    # ---- harmonic balance
    ("hb-Omega-negative", lambda: hb.solve(M1, 10.0, -1.0), "Omega"),
    ("hb-F-nan", lambda: hb.solve(M1, NAN, 3.0), "F"),
    ("hb-period-0", lambda: hb.solve(M1, 10.0, 3.0, period=0), "period"),
    ("hb-period-2-valid", lambda: hb.solve(M1, 10.0, 3.0, period=2).harmonics, None),
    ("hb-n-harmonics", lambda: hb.solve(M1, 10.0, 3.0, n_harmonics=0), "n_harmonics"),
    ("hb-guess-negative", lambda: hb.solve(M1, 10.0, 3.0, guess=-1.0), "guess"),
    ("hb-tol", lambda: hb.solve(M1, 10.0, 3.0, tol=0.0), "tol"),
    ("hb-kind", lambda: hb.frequency_branch(M1, 10.0, (-1, 1), kind="bogus"), "kind"),
    ("hb-range", lambda: hb.frequency_branch(M1, 10.0, (1, -1)), "sigma_range"),
    ("hb-model", lambda: hb.frequency_branch("M1", 10.0, (-1, 1)), "model"),
    ("hb-continue-param", lambda: hb.continue_curve(hb.solve(M1, 10.0, 3.0), "bogus", 4.0), "param"),
    ("hb-continue-state", lambda: hb.continue_curve(None, "Omega", 4.0), "state"),
    ("hb-force-response-sub", lambda: hb.force_branch(M1, 0.0, 10.0, kind="subharmonic"), "subharmonic"),
    # ---- objects and options outside the main parameters (Hardening II)
    ("free-decay-none", lambda: free_decay(None), "model"),
    ("floquet-none", lambda: hb.floquet(None), "state"),
    ("continue-direction-0", lambda: hb.continue_curve(hb.solve(M1, 10.0, 3.0), "Omega", 4.0, direction=0),
     "direction"),
    ("continue-bounds-reversed", lambda: hb.continue_curve(hb.solve(M1, 10.0, 3.0), "Omega", 4.0, bounds=(5, 2)),
     "bounds"),
    ("integrate-max-memory-str", lambda: integrate(M1, 1.0, 0.01, max_memory="1GB"), "max_memory"),
    ("integrate-max-memory-nan", lambda: integrate(M1, 1.0, 0.01, max_memory=NAN), "max_memory"),
    ("integrate-tol-str", lambda: integrate(M1, 1.0, 0.01, tol="x"), "tol"),
    ("integrate-exponents-bad", lambda: integrate(M1, 1.0, 0.01, exponents=[-1.0]), "exponents"),
    ("n-modes-float-shown-as-given", lambda: Model(Params(), n_modes=2.5), "n_modes=2.5"),
    ("primary-eigenvalues-at-rest-valid", lambda: PR.eigenvalues(0.0, 0.0), None),
    ("primary-jacobian-at-rest-finite", lambda: PR.jacobian(0.0, 0.0), None),
    ("executor-shut-down", lambda: _shut_down_map(), "executor"),
    # ---- figures, physical pipe, curves
    ("figure-0", lambda: paper_figure(0), "n"),
    ("figure-27", lambda: paper_figure(27), "n"),
    ("figure-str", lambda: paper_figure("4"), "n"),
    ("figure-params-unknown", lambda: paper_figure(4, {"alfa": 0.3}), "alfa"),
    ("figure-params-bad", lambda: paper_figure(4, {"alpha": 2.0}), "alpha"),
    ("figure-convention", lambda: paper_figure(4, convention="bogus"), "convention"),
    ("pipe-E-negative", lambda: PhysicalPipe(E=-1, E_star=1e7, alpha=0.3, I=1e-8, A=1e-4, L=1, M=0.5, m=1, U=1,
                                             T=0), "E"),
    ("pipe-alpha", lambda: PhysicalPipe(E=1e9, E_star=1e7, alpha=1.5, I=1e-8, A=1e-4, L=1, M=0.5, m=1, U=1,
                                        T=100), "alpha"),
    ("curve-csv-missing-dir", lambda: _curve().to_csv("/nonexistent-dir/x.csv"), "path"),
    ("curve-csv-is-dir", lambda: _curve().to_csv("/tmp"), "path"),
    ("branches-mismatch", lambda: Branches(np.zeros(3), np.zeros((2, 1)), np.zeros((2, 1), bool)), "a"),
    ("responsecurve-mismatch", lambda: ResponseCurve(np.zeros(3), np.zeros(2), np.zeros(2, bool)), "a"),
    # ---- a choice or a flag given as an array (compared element by element before 2026-12-21:
    # NumPy's "truth value of an array is ambiguous"), and the flags given as numbers or strings
    ("supports-array", lambda: Model(P, supports=np.array(["pinned-pinned", "clamped-pinned"])), "supports"),
    ("mode-shape-supports-array", lambda: mode_shape(1, 0.3, supports=np.array(["a", "b"])), "supports"),
    ("supports-numpy-str-valid", lambda: Model(P, n_modes=1, supports=np.str_("clamped-pinned")).omega, None),
    ("continue-param-array", lambda: hb.continue_curve(hb.solve(M1, 10.0, 3.0), np.array(["F", "u"]), 20.0),
     "param"),
    ("csv-extra-array", lambda: _curve().to_csv(extra=np.array([1, 2])), "extra"),
    ("csv-extra-str", lambda: _curve().to_csv(extra="no"), "extra"),
    ("map-progress-str", lambda: __import__("fracpipe.maps").maps.stable_count(
        "primary", ("sigma", [0.0, 0.1]), ("F", [10.0]), n_modes=1, progress="no"), "progress"),
    ("stiffness-derivative-int", lambda: M1.dynamic_stiffness(1j, derivative=1), "derivative"),
    # ---- physical pipes whose dimensionless numbers overflow or divide by an underflow
    ("pipe-L-huge", lambda: PhysicalPipe(E=1e9, E_star=1e7, alpha=0.3, I=1e-8, A=1e-4, L=1e300, M=0.5, m=1,
                                         U=1, T=100).params, "L=1e+300"),
    ("pipe-L-tiny", lambda: PhysicalPipe(E=1e9, E_star=1e7, alpha=0.3, I=1e-8, A=1e-4, L=1e-300, M=0.5, m=1,
                                         U=1, T=100).params, "L=1e-300"),
    ("pipe-curve-resonance-str", lambda: PhysicalPipe(E=1e9, E_star=1e7, alpha=0.3, I=1e-8, A=1e-4, L=1.0,
                                                      M=0.5, m=1, U=1, T=100).curve(_curve(), "primary"),
     "resonance"),
    ("pipe-curve-xi-node", lambda: PhysicalPipe(E=1e9, E_star=1e7, alpha=0.3, I=1e-8, A=1e-4, L=1.0, M=0.5,
                                                m=1, U=1, T=100).curve(_curve(), PR, xi=0.0), "xi=0.0"),
    # ---- the parameter the user gave, not the one a helper takes
    ("branch-curve-harmonic", lambda: hb.continue_curve(hb.solve(M1, 10.0, 3.0), "Omega", 3.05, max_points=5,
                                                        stability=False).curve(harmonic=99), "harmonic=99"),
    ("switch-a0-huge", lambda: hb.switch_to_subharmonic(hb.solve(M1, 300.0, 20.9), 1e300), "a0=1e+300"),
    ("thresholds-u-max-huge", lambda: __import__("fracpipe.model.linear").model.linear.instability_thresholds(
        M2, 1e300), "u_max=1e+300"),
    ("steady-cos-shapes", lambda: __import__("fracpipe.model.fractional").model.fractional.steady_cos(
        np.zeros(4), np.ones(2), 0.5), "omega (shape (2,))"),
    ("branches-row-lengths", lambda: Branches.stack([1.0], [(np.array([1.0, 2.0]), np.array([True]))], "u"),
     "rows[0]"),
    ("branches-rebuilt-point-not-a-pair", lambda: Branches.rebuilt([1.0, 2.0], "u", lambda v: v), "rows[0]"),
    ("map-plot-ax", lambda: __import__("fracpipe.maps").maps.stable_count(
        "primary", ("sigma", [0.0, 0.1]), ("F", [10.0]), n_modes=1, progress=False).plot(ax=3), "ax"),
    ("map-plot-title", lambda: __import__("fracpipe.maps").maps.stable_count(
        "primary", ("sigma", [0.0, 0.1]), ("F", [10.0]), n_modes=1, progress=False).plot(title=["a", "b"]),
     "title"),
    # ---- an undamped model at a natural frequency: the linear start is unbounded (numpy's
    # "Singular matrix" before 2026-12-21); a guess starts Newton's method instead
    ("hb-undamped-resonance", lambda: hb.solve(Model(Params(eta_bar=0.0), n_modes=1), 10.0,
                                               float(Model(Params(eta_bar=0.0), n_modes=1).omega[0])), "guess="),
    ("hb-undamped-resonance-guess-valid", lambda: hb.solve(Model(Params(eta_bar=0.0), n_modes=1), 10.0,
                                                           float(Model(Params(eta_bar=0.0), n_modes=1).omega[0]),
                                                           guess=0.5).x, None),
    ("sub-mms-undamped", lambda: subharmonic(Model(Params(eta_bar=0.0), n_modes=1), 1, F=300.0).frequency_response(
        (0.5, 2.0)), "eta_bar=0"),
    # a nearly undamped pipe (alpha = 1e-6): the MMS fold of the HB map's row is far beyond the
    # continuation's reach (an internal "stop=1.9e8 is outside the valid range" before 2026-12-21)
    ("map-hb-fold-out-of-reach", lambda: __import__("fracpipe.maps").maps.stable_count(
        "primary", ("sigma", np.linspace(-0.3, 0.3, 4)), ("F", [10.0]), params=Params(alpha=1e-6), method="hb",
        progress=False), "raise eta_bar or alpha"),
    ("pipe-replace-unknown", lambda: PhysicalPipe(E=1e9, E_star=1e7, alpha=0.3, I=1e-8, A=1e-4, L=1.0, M=0.5, m=1,
                                                  U=1, T=100).replace(LL=2.0), "'LL'"),
    ("write-text-none", lambda: __import__("fracpipe.output").output.write_text("/tmp/fracpipe-never.txt", None),
     "text"),
]


def _finite(obj):
    """True when every number reachable in ``obj`` is finite (NaN in MMS branches marks a branch that
    does not exist at that detuning and is allowed there; only inf and all-NaN results are silent)."""
    if obj is None:
        return True
    if isinstance(obj, Branches):
        a = np.asarray(obj.a, float)
        return not np.isinf(a).any() and np.isfinite(a).any(axis=1).all()
    if isinstance(obj, (float, int, np.floating)):
        return bool(np.isfinite(obj))
    if isinstance(obj, np.ndarray):
        return bool(np.isfinite(obj).all()) if obj.dtype.kind in "fc" else True
    if isinstance(obj, (tuple, list)):
        return all(_finite(o) for o in obj)
    return True


def classify(call, fragment):
    """'ok', 'raw: …', 'silent', 'misleading: …' or 'accepted' (bad input taken without error)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out = call()
    except ValueError as e:
        if fragment is None:
            return f"raw: ValueError on valid input: {e}"
        return "ok" if fragment in str(e) else f"misleading: {e}"
    except Exception as e:                                  # noqa: BLE001 - the point of the audit
        return f"raw: {type(e).__name__}: {e}"
    if fragment is not None:
        return "accepted"
    return "ok" if _finite(out) else "silent"


def _shut_down_map():
    import concurrent.futures
    ex = concurrent.futures.ThreadPoolExecutor(1)
    ex.shutdown()
    from fracpipe import maps
    return maps.stable_count("primary", ("sigma", [0.0, 0.1]), ("F", [10.0]), n_modes=1, executor=ex)


@pytest.mark.parametrize("name, call, fragment", API, ids=[c[0] for c in API])
def test_api_case(name, call, fragment):
    assert classify(call, fragment) == "ok"


# ---------------------------------------------------------------- the command line
def _cli(*args, cwd=None):
    env = dict(os.environ, PYTHONWARNINGS="ignore", MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "fracpipe", *args], capture_output=True, text=True, cwd=cwd,
                          env=env, timeout=300)


CLI = [
    # (id, argv, fragment of the one-line error)
    ("figure-out-missing-dir", ["figure", "8", "--out", "results-missing/fig8.png"], "--out"),
    ("figure-out-is-dir", ["figure", "8", "--out", "."], "--out"),
    ("figure-out-suffix", ["figure", "8", "--out", "fig.txt"], "--out"),
    ("figure-0", ["figure", "0"], "n"),
    ("figure-99", ["figure", "99"], "n"),
    ("figure-alpha", ["figure", "4", "--alpha", "1.5"], "alpha"),
    ("figure-alpha-nan", ["figure", "4", "--alpha", "nan"], "alpha"),
    ("figure-convention", ["figure", "4", "--convention", "bogus"], "convention"),
    ("figure-u-super", ["figure", "4", "--u", "4"], "u"),
    ("curve-n-huge", ["curve", "primary", "--F", "10", "--n", "100000000"], "n"),
    ("curve-n-zero", ["curve", "primary", "--F", "10", "--n", "0"], "n"),
    ("curve-F-nan", ["curve", "primary", "--F", "nan"], "F"),
    ("curve-range-reversed", ["curve", "primary", "--F", "10", "--from", "1", "--to=-1"], "--from"),
    ("curve-vs-bogus", ["curve", "primary", "--vs", "bogus"], "vs"),
    ("curve-from-nan", ["curve", "primary", "--from", "nan", "--to", "1"], "from"),
    ("curve-kind", ["curve", "bogus", "--F", "10"], "kind"),
    ("curve-csv-is-dir", ["curve", "primary", "--F", "10", "--csv", "."], "--csv"),
    ("curve-csv-missing-dir", ["curve", "primary", "--F", "10", "--csv", "nope/x.csv"], "--csv"),
    ("curve-method", ["curve", "primary", "--F", "10", "--method", "bogus"], "method"),
    ("curve-convention", ["curve", "primary", "--F", "10", "--convention", "bogus"], "convention"),
    ("curve-both", ["curve", "superharmonic", "--F", "10", "--Lambda", "1"], "Lambda"),
    ("curve-xi0-node", ["curve", "primary", "--F", "10", "--mode", "2", "--xi0", "0.5"], "xi0"),
    # a mode beyond the model's, with the exact methods (an IndexError before the mode was checked)
    ("curve-mode-3-hb", ["curve", "subharmonic", "--method", "hb", "--vs", "u", "--from", "0.5", "--to", "1",
                         "--F", "50", "--mode", "3"], "mode=3 is outside the valid range"),
    ("curve-mode-0-simulate", ["curve", "superharmonic", "--method", "simulate", "--vs", "sigma", "--n", "3",
                               "--mode", "0"], "mode=0 is outside the valid range"),
    ("simulate-F-nan", ["simulate", "--F", "nan", "--Omega", "3"], "F"),
    ("simulate-Omega-negative", ["simulate", "--F", "1", "--Omega", "-3"], "Omega"),
    ("simulate-steps-2", ["simulate", "--F", "1", "--Omega", "3", "--steps", "2"], "steps"),
    ("simulate-steps-gl-huge", ["simulate", "--F", "1", "--Omega", "3", "--steps", "1000000", "--method", "gl"],
     "max"),
    ("simulate-steps-huge", ["simulate", "--F", "1", "--Omega", "3", "--steps", "100000000000"], "max"),
    ("simulate-step-unstable", ["simulate", "--F", "1", "--Omega", "3", "--steps", "4"], "--steps >="),
    ("simulate-settle-negative", ["simulate", "--F", "1", "--Omega", "3", "--settle", "-1"], "--settle"),
    ("simulate-alpha-bool-like", ["simulate", "--F", "1", "--Omega", "3", "--alpha", "True"], "alpha"),
    ("simulate-sweep-n-huge", ["simulate", "--F", "1", "--sigma-from", "-1", "--sigma-to", "1", "--sweep-n",
                               "100000000"], "--sweep-n"),
    ("simulate-csv-is-dir", ["simulate", "--F", "1", "--Omega", "3", "--csv", "."], "--csv"),
    ("simulate-method", ["simulate", "--F", "1", "--Omega", "3", "--method", "rk4"], "method"),
    ("unknown-command", ["bogus"], "bogus"),
]


@pytest.mark.parametrize("name, argv, fragment", CLI, ids=[c[0] for c in CLI])
def test_cli_case(name, argv, fragment, tmp_path):
    r = _cli(*argv, cwd=tmp_path)
    assert r.returncode == 2, (r.returncode, r.stderr[-500:])
    err = r.stderr.strip().splitlines()
    assert "Traceback" not in r.stderr
    assert fragment in r.stderr, r.stderr
    assert len([ln for ln in err if ln.startswith("error") or "error:" in ln]) >= 1
    assert r.stdout == "" or "nan" not in r.stdout.lower()
    assert not any(tmp_path.iterdir()), "nothing is written on an error"


def test_cli_valid_runs_write_finite_numbers(tmp_path):
    r = _cli("simulate", "--F", "10", "--sigma-from", "-0.2", "--sigma-to", "0.2", "--sweep-n", "3", "--settle", "5",
             "--measure", "2", "--csv", "out.csv", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    data = np.genfromtxt(tmp_path / "out.csv", delimiter=",", names=True)
    assert data.size == 6 and all(np.isfinite(data[n]).all() for n in data.dtype.names)


if __name__ == "__main__":
    counts = {}
    for name, call, frag in API:
        verdict = classify(call, frag)
        key = verdict.split(":")[0]
        counts[key] = counts.get(key, 0) + 1
        if key != "ok":
            print(f"{name}: {verdict}")
    print(f"API: {len(API)} cases: {counts}")


@pytest.mark.parametrize("call, fragment", [
    (lambda: Model(Params(u=1e300)), "u=1e+300 is outside the valid range [0, 1e+100]"),
    (lambda: Model(Params(gamma=1e300), n_modes=64), "gamma=1e+300"),
    (lambda: primary(M1).amplitudes(0.0, 1e200), "F=1e+200 is outside"),
    (lambda: primary(M1).backbone(1e200), "a=1e+200"),
    (lambda: Params.from_physical(E=1e9, E_star=1e7, alpha=0.5, I=1e-8, A=1e-4, L=1.0, M=0.5, m=1.0, U=1.0,
                                  T=1e-310), "T=1e-310"),
])
def test_the_ends_of_the_float_range_are_refused_by_name(call, fragment):
    with pytest.raises(ValueError) as e:
        call()
    assert fragment in str(e.value)


def test_large_valid_values_give_finite_answers():
    assert np.all(np.isfinite(Model(Params(gamma=1e100), n_modes=64).c1))
    assert np.all(np.isfinite(primary(M1).amplitudes(0.0, 1e90)))


@pytest.mark.parametrize("call, names", [
    (lambda: PR.force_of([1.0, 2.0], [0.1, 0.2, 0.3]), ("a (shape (2,))", "sigma (shape (3,))")),
    (lambda: PR.jacobian([1.0, 2.0], [0.1, 0.2, 0.3]), ("a (shape (2,))", "sigma (shape (3,))")),
    (lambda: SB.stable([1.0, 2.0], [2.1, 2.2, 2.3]), ("a (shape (2,))", "sigma (shape (3,))")),
    (lambda: SH.hard([0.1, 0.2], Lambda=[1.0, 2.0, 3.0]), ("sigma (shape (2,))", "Lambda (shape (3,))")),
    (lambda: force_from_Lambda(M1, [1.0, 2.0], [6.0, 7.0, 8.0]), ("Lambda (shape (2,))", "Omega (shape (3,))")),
    (lambda: integrate(M1, 1.0, 0.01, F=[1.0, 2.0], Omega=[1.0, 2.0, 3.0]), ("F (shape (2,))", "Omega (shape (3,))")),
    (lambda: sweep(M1, [1.0, 2.0], [6.0, 7.0, 8.0]), ("F (shape (2,))", "Omegas (shape (3,))")),
])
def test_shape_mismatches_name_both_arguments(call, names):
    with pytest.raises(ValueError) as e:
        call()
    assert all(n in str(e.value) for n in names), str(e.value)


@pytest.mark.parametrize("lo_open, hi_open", [(False, False), (True, False), (False, True), (True, True)])
def test_one_value_is_checked_as_in_an_array(lo_open, hi_open):
    # checks.real_array takes a one-element array in Python (a sweep's point): the same answers
    # and the same messages as the NumPy path, which a two-element array takes
    from fracpipe import checks
    kw = dict(lo=-1.0, hi=2.0, lo_open=lo_open, hi_open=hi_open)
    for v in (-1.0, -0.5, 0.0, 2.0, 3.0, -7.0, np.nan, np.inf, -np.inf, 1, np.float32(0.5)):
        def answer(arr):
            try:
                return checks.real_array(arr, "x", **kw, hint=" (hint)")
            except ValueError as e:
                return str(e)
        one, two = answer(np.array([v])), answer(np.array([0.5, v]))
        if isinstance(two, str):
            assert isinstance(one, str) and one == two.replace("index 1", "index 0"), (v, one, two)
        else:
            assert one.dtype == float and one.shape == (1,) and one[0] == two[1], v
    made = []
    hint = lambda: made.append(1) or " (made)"                                   # noqa: E731
    assert checks.real_array([0.5], "x", **kw, hint=hint)[0] == 0.5 and not made   # text only for an error
    with pytest.raises(ValueError, match=r"x=5.0 \(index 0\) is outside the valid range .* \(made\)"):
        checks.real_array([5.0], "x", **kw, hint=hint)
    with pytest.raises(ValueError, match=r"x must be finite, got nan at index 0 \(made\)"):
        checks.real_array([np.nan], "x", hint=hint)
    assert len(made) == 2


def test_the_returned_array_is_a_copy():
    from fracpipe import checks
    for a in (np.array([0.5]), np.array([0.5, 1.0])):
        out = checks.real_array(a, "x", 0.0, 1.0)
        out[0] = 9.0
        assert a[0] == 0.5
