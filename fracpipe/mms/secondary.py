r"""What the superharmonic and subharmonic resonances share: the hard excitation.

With a hard excitation the order-ε⁰ solution carries the forced response at Ω (Eqs. (49)–(54)),
:math:`q_0 = A\phi e^{i\tilde\omega T_0} + P e^{i\Omega T_0} + \mathrm{c.c.}`, where P is the
Ω-harmonic of every mode (:meth:`fracpipe.mms.conventions.Convention.hard`).  Projected on
the mode φ, the terms of the cubic stretching force resonant with it add to the linear
coefficient d a term x (a stiffness shift and a damping) and a drive: s e^{iσ̃T1}
(superharmonic, 3Ω = ω̃ + σ̃) or u Ā² e^{iσ̃T1} (subharmonic, Ω = 3ω̃ + σ̃); see
:func:`fracpipe.mms.modal.secondary_terms`.  On one mode, with P = Λ:

.. math:: x = 6c_{n2}\Lambda^2,\qquad s = c_{n2}\Lambda^3,\qquad u = 3c_{n2}\Lambda ,

i.e. Eqs. (55) and (60).  The amplitude parameter is Λ_n = |P_n| (the paper's Λ_n), held
fixed along a curve as in the paper's figures; alternatively the force F̄ is held fixed and
Λ_n(σ) follows from the convention's link (:func:`force_from_Lambda`, :func:`Lambda_from_force`).

The printed Eqs. (53)–(54) give Λ_n = f_n/(2(Ω² − ω_n²)); substituting Λe^{iΩT0} into
D0²ψ + ω²ψ = ½f e^{iΩT0} gives the opposite sign (a slip that does not change the
amplitudes, which depend on Λ² and Λ³ squared), and drops the damping and the cubic
self-interaction of the Ω component, which the harmonic balance keeps.
"""
from __future__ import annotations

import functools

from dataclasses import dataclass, field

import numpy as np

from .. import checks
from ..curves import Branches, ResponseCurve, trace_grid
from ..model.galerkin import Model
from .analysis import ResonanceAnalysis, validated
from .conventions import Convention, Hard, resolve
from .modal import Reduction, secondary_terms
from .slowflow import steady_rows
from .validity import check_hard, check_linear, collected

__all__ = ["SecondaryResonance", "force_from_Lambda", "Lambda_from_force", "excitation", "LAMBDA_LIMIT"]

#: The largest hard-excitation amplitude Λ accepted: its drive c_n2Λ³ and the cubic
#: self-interaction of the Ω response stay in the float range with a wide margin
LAMBDA_LIMIT = 1e30
_LAMBDA_HINT = " (the hard excitation's cubic terms leave the float range beyond)"


def excitation(Lambda, F):
    """Validate the amplitude parameter: exactly one of Λ ≥ 0 and a real F̄ (Λ = 1 if neither).

    F̄ may have either sign (:func:`force_from_Lambda` returns it signed): its sign is a phase
    and does not change the amplitudes.
    """
    if Lambda is not None and F is not None:
        raise ValueError("give either Lambda (held fixed along the curve) or F (held fixed), not both")
    if F is not None:
        return None, checks.real(F, "F", -checks.FLOAT_LIMIT, checks.FLOAT_LIMIT)
    if Lambda is None:
        Lambda = 1.0
    return checks.real(Lambda, "Lambda", 0.0, LAMBDA_LIMIT, hint=" (give its magnitude; the sign of Eq. (53) "
                                                                "does not change the amplitudes)"), None


def _scalar_or_array(x, like):
    x = np.asarray(x)
    return x.reshape(np.shape(like)) if np.ndim(like) else x.reshape(-1)[0].item()


def force_from_Lambda(model: Model, Lambda, Omega, mode: int = 1, convention=None):
    r"""The force amplitude F̄ that gives the hard-excitation amplitude Λ_n at frequency Ω.

    ``"paper"``: Eqs. (53)–(54) as printed, F̄ = 2Λ(Ω² − ω_n²)/(εφ_n(ξ0)) (signed).
    ``"derived"``: the harmonic balance of the Ω component of mode n alone, damping and
    cubic self-interaction included: |f_n| = Λ|2(ω_n² − Ω² + c_n3(iΩ)^α) + 6c_n2Λ²|.
    ``"gyroscopic"`` (default): the harmonic balance of the Ω component of every mode, with
    the gyroscopic coupling, such that |P_n| = Λ.  The harmonic-balance results are signed
    like ω_n² − Ω² (the sign of the undamped particular solution).
    """
    checks.instance(model, "model", Model, "a fracpipe.Model")
    conv = resolve(convention)
    mode = model.require_excited(mode)
    Lambda = checks.real_array(Lambda, "Lambda", 0.0, LAMBDA_LIMIT, hint=_LAMBDA_HINT)
    Omega = checks.real_array(Omega, "Omega", 0.0, checks.FLOAT_LIMIT, lo_open=True)
    checks.broadcast(Lambda=Lambda, Omega=Omega)
    h = conv.hard(model, mode, Omega, Lambda=Lambda)
    return _scalar_or_array(h.F, np.broadcast(Lambda, Omega))


def Lambda_from_force(model: Model, F, Omega, mode: int = 1, convention=None):
    """Inverse of :func:`force_from_Lambda`: Λ_n = |P_n| (signed for ``"paper"``, as Eq. (53))."""
    checks.instance(model, "model", Model, "a fracpipe.Model")
    conv = resolve(convention)
    mode = model.require_excited(mode)
    F = checks.real_array(F, "F", -checks.FLOAT_LIMIT, checks.FLOAT_LIMIT)
    Omega = checks.real_array(Omega, "Omega", 0.0, checks.FLOAT_LIMIT, lo_open=True)
    checks.broadcast(F=F, Omega=Omega)
    h = conv.hard(model, mode, Omega, F=F)
    return _scalar_or_array(h.Lambda, np.broadcast(F, Omega))


@dataclass(frozen=True)
class SecondaryResonance(ResonanceAnalysis):
    """Common part of :class:`~fracpipe.mms.superharmonic.SuperharmonicResonance` and
    :class:`~fracpipe.mms.subharmonic.SubharmonicResonance`.

    Attributes
    ----------
    model : Model
    mode : int
    convention : Convention
    reduction : Reduction
    Lambda : float or None
        Λ_n held fixed along the curve (the paper's figures), or None when ``F`` is.
    F : float or None
        F̄ held fixed along the curve, or None when ``Lambda`` is.
    """

    model: Model
    mode: int
    convention: Convention
    reduction: Reduction
    Lambda: float | None
    F: float | None
    _memo: dict = field(default_factory=dict, compare=False, repr=False)

    #: name shown in messages (set by the subclasses)
    kind = "secondary resonance"

    #: the slow flow's class (set by the subclasses)
    flow_class = None

    @classmethod
    def build(cls, model, mode, convention, Lambda, F, check=True):
        """The analysis without the public factory's checks at σ = 0 when ``check`` is False (the
        sweeps check at their own point)."""
        return cls._create(model, mode, Lambda, convention, F, check)

    @classmethod
    def _create(cls, model, mode, Lambda, convention, F, check):
        """The construction both factories share (validated model, mode, convention, excitation)."""
        conv, mode = validated(model, mode, convention)
        Lambda, F = excitation(Lambda, F)
        res = cls(model=model, mode=mode, convention=conv, reduction=conv.reduction(model, mode), Lambda=Lambda, F=F)
        if check:
            res._check()
        return res

    @property
    def omega(self) -> float:
        """ω_e, the frequency of the mode the slow flow works on."""
        return self.reduction.omega_e

    @property
    def k(self) -> float:
        """The cubic coefficient of the slow flow, n/8 (3c_n2/8 on one mode)."""
        return self.reduction.n / 8.0

    # ------------------------------------------------------------------ the slow flow
    def _drive(self, s, u):
        """The slow flow's drive from the two secular drives (:meth:`_terms`)."""
        raise NotImplementedError

    def _coefficients(self, sigma, **excitation):
        """(κ, μ, drive) of the slow flow at each σ."""
        D, s, u = self._terms(sigma, **excitation)
        kappa, mu = self._linear(D)
        return kappa, mu, self._drive(s, u)

    @property
    def flow(self):
        """The slow flow of this resonance (:class:`~fracpipe.mms.slowflow.DuffingFlow` or
        :class:`~fracpipe.mms.slowflow.SubharmonicFlow`)."""
        return self.flow_class(self.omega, self.k, self._coefficients, self.where, self.sigma_min,
                               self.reduction.kappa_shift)

    def amplitudes(self, sigma):
        """All real non-negative steady amplitudes of the resonant component at σ, ascending (for
        the subharmonic: 0, the trivial state, and the lower and upper nontrivial ones)."""
        return self.flow.amplitudes(self._sigma(sigma))

    def branches(self, sigma) -> Branches:
        """Amplitudes and stability over an array of σ (the subharmonic's columns: trivial, lower,
        upper branch; NaN where absent)."""
        return self.flow.branches(np.atleast_1d(self._sigma(sigma, array=True)))

    def stable(self, a, sigma):
        """Stability of steady states (a, σ)."""
        return self.flow.stable(*self._states(a, sigma))

    def frequency_folds(self, F=None):
        """Fold points (σ, a) of the σ-response, sorted by σ (empty if it does not fold): of this
        excitation, or with the force ``F`` held fixed (the primary's signature); for the
        subharmonic, the existence bound, where its two branches are born."""
        if F is None:
            return self._folds()
        F = checks.real(F, "F", -checks.FLOAT_LIMIT, checks.FLOAT_LIMIT)
        if F == self.F:
            return self._folds()
        return type(self).build(self.model, self.mode, self.convention, None, F, check=False)._folds()

    def _versus(self, sigma, name, x, **excitation):
        """Steady states at the detunings σ with the excitation given per point, over ``x``."""
        check_hard(self.hard_nonlinearity(sigma, **excitation), self.where)
        return self.flow.sweep(sigma, self._coefficients(sigma, **excitation), x, name)

    def frequency_response(self, sigma_range, n=None, *, method="mms", **options) -> ResponseCurve:
        """The σ-response traced through its folds (for the subharmonic: the nontrivial response,
        upper and lower branch joined at the existence bound), by ``method``.

        ``method`` and ``n`` as for :meth:`fracpipe.mms.primary.PrimaryResonance.frequency_response`
        (:mod:`fracpipe.methods`); ``"hb"`` and ``"simulate"`` need the force held fixed (build
        the resonance with ``F=``).  ``"hb"`` also takes ``guess`` (subharmonic: the Ω/3 amplitude
        to switch onto the branch with).
        """
        from .. import methods
        method = methods._resolve(self, method, options)
        lo, hi = checks.real_array(sigma_range, "sigma_range", shape=(2,))
        self._sigma(lo)
        if method != "mms":
            return methods.frequency_response(self, self.F, (lo, hi), n, method, options)
        return self.flow.frequency_response((lo, hi), 801 if n is None else n)

    def force_response(self, sigma, F_max, n=None, *, method="mms", **options) -> ResponseCurve:
        """The F̄-response at fixed σ, F̄ ∈ [0, F_max], through its folds, by ``method``.

        ``"mms"``: the steady states on ``n`` forces (default 801; :meth:`response_vs_force`)
        followed from one force to the next and joined at their folds, which are solved for
        (for the subharmonic: the nontrivial response, its two branches joined where they are
        born).  ``"hb"`` (superharmonic only: the subharmonic's branch is not connected to the
        response in F̄) and ``"simulate"`` as for :meth:`frequency_response`.
        """
        from scipy.optimize import brentq      # here: a command refused for its input needs no SciPy
        from .. import methods
        method = methods._resolve(self, method, options, fixed_force=False)
        sigma = self._sigma(sigma)
        F_max = checks.real(F_max, "F_max", 0.0, checks.FLOAT_LIMIT, lo_open=True)
        if method != "mms":
            return methods.force_response(self, sigma, F_max, n, method, options)
        n = checks.integer(801 if n is None else n, "n", 3, checks.MAX_POINTS)
        try:
            self._hard(np.array([sigma]), F=np.array([F_max]))
        except ValueError as e:
            raise ValueError(f"F_max={checks.show(F_max)}: {e}") from None
        F = np.linspace(0.0, F_max, n)
        b = self.response_vs_force(F, sigma)
        skip = 1 if self.resonance.name == "subharmonic" else 0      # the trivial state
        at = np.array([sigma])

        def fold(lo, hi):
            def residual(f):
                with np.errstate(divide="ignore", invalid="ignore"):
                    r = self.flow._fold_residual(at, *self._coefficients(at, F=np.array([f])))
                return float(np.nan_to_num(r[0], posinf=-1.0, neginf=-1.0))
            Ff = brentq(residual, lo, hi, xtol=1e-13 * (1.0 + F_max), rtol=1e-13)
            coeffs = (float(v[0]) for v in self._coefficients(at, F=np.array([Ff])))
            return Ff, self.flow._fold_amplitude(sigma, *coeffs)

        return trace_grid(F, b.a[:, skip:], b.stable[:, skip:], fold, "F")

    def hard(self, sigma, *, Lambda=None, F=None) -> Hard:
        """The hard-excitation response at Ω(σ) (σ a number or an array), for this object's
        excitation unless one is given (Λ or F̄, a number or an array like σ)."""
        sigma = np.atleast_1d(self._sigma(sigma, array=True))
        if Lambda is not None and F is not None:
            raise ValueError("give either Lambda or F, not both")
        if Lambda is not None:
            Lambda = checks.real_array(Lambda, "Lambda", 0.0, LAMBDA_LIMIT, hint=_LAMBDA_HINT)
            if np.ndim(Lambda):
                sigma, Lambda = checks.broadcast(sigma=sigma, Lambda=Lambda)
        if F is not None:
            F = checks.real_array(F, "F", -checks.FLOAT_LIMIT, checks.FLOAT_LIMIT)
            if np.ndim(F):
                sigma, F = checks.broadcast(sigma=sigma, F=F)
        return self._hard(sigma, Lambda=Lambda, F=F)

    def _memoised(self, what, compute, sigma, Lambda, F):
        """``compute()``, kept for a few σ (a sweep's point asks for its hard response and its
        terms more than once); the results are read-only to their callers."""
        sigma = np.asarray(sigma, float)
        if sigma.size > 8 or np.size(Lambda) > 1 or np.size(F) > 1:
            return compute()
        key = (what, sigma.shape, sigma.tobytes(), np.shape(Lambda), np.shape(F),
               None if Lambda is None else np.asarray(Lambda, float).tobytes(),
               None if F is None else np.asarray(F, float).tobytes())
        if key not in self._memo:
            if len(self._memo) > 64:
                self._memo.clear()
            self._memo[key] = compute()
        return self._memo[key]

    def _hard(self, sigma, *, Lambda=None, F=None) -> Hard:
        if Lambda is None and F is None:
            Lambda, F = self.Lambda, self.F
        sigma = np.asarray(sigma, float)
        return self._memoised("hard", lambda: self.convention.hard(self.model, self.mode, self.Omega(sigma),
                                                                   Lambda=Lambda, F=F), sigma, Lambda, F)

    def force(self, sigma):
        """F̄ that produces this excitation at detuning σ (``F`` itself when it is held fixed)."""
        sigma = self._sigma(sigma, array=True)
        return _scalar_or_array(self._hard(sigma).F, sigma)

    def Lambda_at(self, sigma):
        """Λ_n = |P_n| at detuning σ (``Lambda`` itself when it is held fixed)."""
        sigma = self._sigma(sigma, array=True)
        return _scalar_or_array(self._hard(sigma).Lambda, sigma)

    def _terms(self, sigma, **excitation):
        """(D, s, u) at each σ: D = d + x, and the two drives (:func:`~fracpipe.mms.modal.secondary_terms`)."""
        sigma = np.asarray(sigma, float)

        def compute():
            h = self._hard(sigma.ravel(), **excitation)
            x, s, u = secondary_terms(self.reduction, self.model.stretching, h.P)
            shape = np.broadcast(sigma, *(np.asarray(v) for v in excitation.values() if v is not None)).shape
            out = tuple(np.reshape(v, shape) for v in (self.reduction.d + x, s, u))
            for v in out:
                v.flags.writeable = False        # kept in the memo: shared by its callers
            return out

        Lambda, F = excitation.get("Lambda"), excitation.get("F")
        if Lambda is None and F is None:
            Lambda, F = self.Lambda, self.F
        return self._memoised("terms", compute, sigma, Lambda, F)

    def _linear(self, D):
        return D.real / 2.0 + self.reduction.kappa_shift, D.imag / 2.0

    def hard_nonlinearity(self, sigma, **excitation):
        """‖P − P_lin‖/‖P‖ at each σ: how far the cubic term moves the hard response from the linear
        response to the same force, P_lin = c Q_Ω⁻¹ f_0 (≈ 3c_n2Λ²/|ω_n² − Ω²| on one mode)."""
        h = self.hard(sigma, **excitation)
        if self.convention.printed_link:
            return np.zeros(h.P.shape[0])
        f0 = np.broadcast_to(0.5 * np.asarray(self.model.force_shape, complex), h.P.shape)
        if self.convention.gyroscopic:
            P_lin = h.c[:, None] * np.linalg.solve(h.Q, f0[..., None])[..., 0]
        else:                                # the own-mode balance keeps mode n only
            j = self.mode - 1
            P_lin = np.zeros_like(h.P)
            P_lin[:, j] = h.c * f0[:, j] / h.Q[:, 0, 0]
        norm = np.linalg.norm(h.P, axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(norm > 0, np.linalg.norm(h.P - P_lin, axis=1) / norm, 0.0)

    def _check(self, sigma=np.array([0.0]), **excitation):
        D, _, _ = self._terms(sigma, **excitation)
        kappa, mu = self._linear(D)
        check_linear(self.reduction.omega_e, D.real / 2.0, mu, self.where)
        check_hard(self.hard_nonlinearity(sigma, **excitation), self.where)

    # ------------------------------------------------------------------ sweeps
    def response_vs_Lambda(self, Lambdas, sigma) -> Branches:
        """Steady amplitudes at fixed σ versus Λ_n (Figs. 13, 18, 21, 26)."""
        Lambdas = checks.real_array(Lambdas, "Lambdas", 0.0, LAMBDA_LIMIT, ndim=1, hint=_LAMBDA_HINT)
        sigma = self._sigma(sigma)
        with collected(f"{self.where} versus Lambda"):
            return self._versus(np.full_like(Lambdas, sigma), "Lambda", Lambdas, Lambda=Lambdas)

    def response_vs_force(self, forces, sigma) -> Branches:
        """Steady amplitudes at fixed σ versus the force amplitude F̄."""
        forces = checks.real_array(forces, "forces", 0.0, checks.FLOAT_LIMIT, ndim=1)
        sigma = self._sigma(sigma)
        with collected(f"{self.where} versus F"):
            return self._versus(np.full_like(forces, sigma), "F", forces, F=forces)

    def response_vs(self, name, values, sigma, *, executor=None) -> Branches:
        """Steady amplitudes at fixed σ (and this excitation) versus a ``Params`` field (Figs. 14, 15, 22, 23).

        The values run on ``executor`` if given (any ``concurrent.futures.Executor``; validity
        warnings raised in other processes are not shown)."""
        name = self._param(name)
        sigma = checks.real(sigma, "sigma")
        setup = (type(self), self.model, self.mode, self.convention, self.Lambda, self.F, name, sigma)
        with collected(f"{self.where} versus {name}"):
            return Branches.rebuilt(values, name, functools.partial(_point, setup), executor,
                                    functools.partial(_points, setup))


def _points(setup, values):
    """The rows of :meth:`SecondaryResonance.response_vs` at several values (module level, so
    that it pickles): each value's analysis and checks, and their steady states solved together
    (:func:`~fracpipe.mms.slowflow.steady_rows`), the rows ``branches([sigma])`` gives."""
    cls, model, mode, convention, Lambda, F, name, sigma = setup
    at = np.array([sigma])
    flows = []
    for v in values:
        r = cls.build(model.replace(**{name: v}), mode, convention, Lambda, F, check=False)
        r._check(at)          # the validity checks at the swept point, not at σ = 0
        r._sigma(at, array=True)
        flows.append(r.flow)
    return steady_rows(flows, sigma)


def _point(setup, v):
    """One row: the one-value case of :func:`_points` (what a chunk runs when its batch fails,
    so that the failing value is named)."""
    return _points(setup, [v])[0]
