r"""Primary resonance by the method of multiple scales, Eqs. (23)–(47).

For mode n, with Ω = ω_n + σ (ω_n = √c_n1; the coefficients carry ε as the paper prints
them, so σ here is the paper's εσ_n, as in its figures), the polar modulation equations of
Eqs. (39)–(45) are the forced Duffing slow flow of :mod:`fracpipe.mms.slowflow`,

.. math::

   \omega_e a' = -\mu a + f_e\sin\gamma,\qquad
   \omega_e a\gamma' = (\omega_e\sigma-\kappa)a - k a^3 + f_e\cos\gamma ,

with, from the mode's :class:`~fracpipe.mms.modal.Reduction`, k = n/8 (3c_n2/8 on the own mode),
κ = Re d/2 + ω_e(ω̃ − ω_n) and μ = Im d/2 (on the own mode the stiffness and damping parts of
½c_n3(iω_n)^α), and :math:`f_e` = force_factor × |φ^H f| per unit F̄.  Steady states satisfy
Eqs. (46)–(47), :math:`a^2[(p_0 - k a^2)^2 + \mu^2] = f_e^2`, p_0 = ω_eσ − κ.

The conventions (:mod:`fracpipe.mms.conventions`) differ in the mode (own or gyroscopic) and in
:math:`f_e`: the printed Eq. (46) has f_n² on the right, the secular condition of
f_n cos Ωτ = ½f_n(e^{iΩτ} + e^{−iΩτ}) gives (f_n/2)² (Eq. (36) itself writes f_1/2).
"""
from __future__ import annotations

import functools

from dataclasses import dataclass

import numpy as np

from .. import checks
from ..curves import Branches, ResponseCurve
from ..model.galerkin import Model
from ..resonances import RESONANCES
from .analysis import ResonanceAnalysis, validated
from .conventions import Convention
from .modal import Reduction
from .slowflow import DuffingFlow, steady_rows
from .validity import check_linear, collected

__all__ = ["PrimaryResonance", "primary"]


@dataclass(frozen=True)
class PrimaryResonance(ResonanceAnalysis):
    """Steady primary resonance of one mode, Ω = ω_n + σ (Eqs. (44)–(47)).

    Build it with :func:`primary`.  ``F`` is the paper's force amplitude F̄.  Besides the
    model, the mode, the convention and the ``reduction`` (the mode the analysis works on):

    Attributes
    ----------
    omega, k, kappa, mu : float
        ω_e, the cubic coefficient, the stiffness shift and the damping of the slow flow.
    f_unit : float
        Effective force f_e per unit F̄.
    """

    model: Model
    mode: int
    convention: Convention
    reduction: Reduction
    omega: float
    k: float
    kappa: float
    mu: float
    f_unit: float

    kind = "primary resonance"
    #: the row of :data:`fracpipe.resonances.RESONANCES`
    resonance = RESONANCES["primary"]

    def _flow(self, F) -> DuffingFlow:
        f = self.f_unit * F
        return DuffingFlow(self.omega, self.k, lambda s: (np.full(np.shape(s), self.kappa), np.full(np.shape(s), self.mu),
                                                          np.full(np.shape(s), f)), self.where,
                           kappa_shift=self.reduction.kappa_shift)

    def _force(self, F, name="F"):
        # the steady-state cubic of Eq. (46) has f² on its right: beyond f = 1e100 it overflows
        return checks.real(F, name, 0.0, 1e100 / max(abs(self.f_unit), 1e-300),
                           hint=" (the cubic of Eq. (46) leaves the float range beyond)")

    # ------------------------------------------------------------------ steady states
    def amplitudes(self, sigma, F):
        """All real non-negative steady amplitudes at (σ, F̄), sorted ascending (one or three)."""
        return self._flow(self._force(F)).amplitudes(self._sigma(sigma))

    def branches(self, sigma, F, name=None) -> Branches:
        """Amplitudes and stability over an array of σ (fixed F̄) or of F̄ (fixed σ)."""
        if np.ndim(F) and not np.ndim(sigma):
            F = checks.real_array(F, "F", 0.0, ndim=1)
            return self._flow(0.0).sweep(self._sigma(sigma), (self.kappa, self.mu, self.f_unit * F), F,
                                         name or "F")
        if np.ndim(F):
            raise ValueError("sweep either sigma (array) at a fixed F, or F (array) at a fixed sigma")
        sigma = self._sigma(sigma, array=True)
        return self._flow(self._force(F)).branches(np.atleast_1d(sigma), name=name or "sigma")

    def stable(self, a, sigma, F=1.0):
        """Stability of steady states (a, σ) (the determinant criterion of the slow-flow Jacobian)."""
        return self._flow(self._force(F)).stable(*self._states(a, sigma))

    def jacobian(self, a, sigma):
        """Jacobian of the slow flow (a, γ) at a steady state (a, σ), shape (..., 2, 2)."""
        return self._flow(0.0).jacobian(*self._states(a, sigma))

    def force_of(self, a, sigma):
        """F̄ that makes amplitude ``a`` a steady state at detuning σ (Eq. (46))."""
        if np.size(a) == 0:
            a = checks.real_array(a, "a", 0.0, nonempty=False)
            sigma = self._sigma(sigma, array=True)
        else:
            a, sigma = self._states(a, sigma)
        x = a * a
        P = self.omega * sigma - self.kappa - self.k * x
        F = np.sqrt(x * (P**2 + self.mu**2)) / abs(self.f_unit)
        if not np.all(np.isfinite(F)):
            raise ValueError(f"a={checks.show(a)} and sigma={checks.show(sigma)}: the force of Eq. (46) "
                             f"leaves the float range")
        return F

    # ------------------------------------------------------------------ curves and special points
    def peak(self, F):
        """(σ, a) of the peak of the frequency response at F̄: a = f_e/μ on the backbone."""
        F = self._force(F)
        if self.mu <= 0:
            raise ValueError("eta_bar=0 leaves the peak undamped (infinite); choose eta_bar > 0")
        return self._flow(F).peak()

    def backbone(self, a):
        """Backbone σ(a) = (κ + k a²)/ω_e: the free-oscillation frequency minus ω_n."""
        a = self._amplitude(a)
        return (self.kappa + self.k * a * a) / self.omega

    def frequency_folds(self, F):
        """Fold points in σ at fixed F̄: arrays (σ, a), sorted by σ (empty if none)."""
        F = self._force(F)
        if F == 0:
            return np.zeros(0), np.zeros(0)
        return self._flow(F).frequency_folds()

    def _fold_x(self, sigma):
        p0 = self.omega * sigma - self.kappa
        disc = p0 * p0 - 3.0 * self.mu**2
        if self.k == 0 or disc <= 0 or p0 <= 0:
            return np.zeros(0)
        return (2.0 * p0 + np.array([-1.0, 1.0]) * np.sqrt(disc)) / (3.0 * self.k)

    def force_folds(self, sigma):
        """Fold (jump) forces F̄ at fixed σ, ascending; empty when the curve does not fold.

        The folds are at x = a² = [2p0 ± √(p0² − 3μ²)]/(3k), which exist iff p0 > √3 μ.
        """
        sigma = self._sigma(sigma)
        return np.sort(self.force_of(np.sqrt(self._fold_x(sigma)), sigma))

    def force_fold_amplitudes(self, sigma):
        """Amplitudes at the force folds, in the order of :meth:`force_folds`."""
        sigma = self._sigma(sigma)
        a = np.sqrt(self._fold_x(sigma))
        return a[np.argsort(self.force_of(a, sigma))]

    def frequency_response(self, F, sigma_range, n=None, *, method="mms", **options) -> ResponseCurve:
        """The σ-response at fixed F̄, through its folds, by ``method`` (:mod:`fracpipe.methods`).

        Parameters
        ----------
        F : float
            Force amplitude F̄ > 0.
        sigma_range : (float, float)
        n : int, optional
            ``"mms"``: points along the curve (default 801); ``"simulate"``: detunings swept
            (default 15); not used by ``"hb"``, which places its own.
        method : {"mms", "hb", "simulate"}
            Multiple scales (this object's convention), harmonic balance (the exact periodic
            response of the model, every branch, certified stability) or time integration
            (the stable states reached sweeping up and down).
        **options
            ``"hb"``: ``ds_max``, ``max_points``, ``stability`` (default True; False traces
            the branch without Floquet verdicts, every point then undetermined, for
            :func:`fracpipe.compare.on_grid`, which certifies its own states); ``"simulate"``:
            ``settle_periods``, ``measure_periods``, ``steps_per_period``, ``integrator``,
            ``drift_tol``.

        Returns
        -------
        ResponseCurve
            Columns ``sigma, a, stable`` whatever the method (HB and simulation add the other
            harmonics as ``extra`` columns).
        """
        from .. import methods
        method = methods._resolve(self, method, options)
        F = self._force(F)
        if F == 0:
            raise ValueError("F=0 gives the trivial response only; choose F > 0")
        lo, hi = checks.real_array(sigma_range, "sigma_range", shape=(2,))
        self._sigma(lo)
        if method != "mms":
            return methods.frequency_response(self, F, (lo, hi), n, method, options)
        return self._flow(F).frequency_response((lo, hi), 801 if n is None else n)

    def force_response(self, sigma, F_max, n=None, *, method="mms", **options) -> ResponseCurve:
        """The F̄-response at fixed σ, F̄ ∈ [0, F_max], through its folds, by ``method``
        (as :meth:`frequency_response`; the multiple-scales curve is parametrised by a)."""
        from .. import methods
        method = methods._resolve(self, method, options)
        sigma = self._sigma(sigma)
        F_max = self._force(F_max, "F_max")
        if F_max == 0:
            raise ValueError("F_max=0 leaves no force range; choose F_max > 0")
        if method != "mms":
            return methods.force_response(self, sigma, F_max, n, method, options)
        n = checks.integer(801 if n is None else n, "n", 3, checks.MAX_POINTS)
        a_max = float(np.max(self.amplitudes(sigma, F_max)))
        a = np.linspace(0.0, a_max, n)
        stable = self._flow(F_max).stable(a, sigma)
        Ff, af = self.force_folds(sigma), self.force_fold_amplitudes(sigma)
        inside = Ff <= F_max
        return ResponseCurve(x=self.force_of(a, sigma), a=a, stable=stable, folds_x=Ff[inside],
                             folds_a=af[inside], name="F")

    def response_vs(self, name, values, sigma, F, *, executor=None) -> Branches:
        """Steady amplitudes at fixed (σ, F̄) versus any ``Params`` field (Figs. 6, 7).

        The model (and hence ω_n and every coefficient) is rebuilt for each value; the values
        run on ``executor`` if given (any ``concurrent.futures.Executor``; validity warnings
        raised in other processes are not shown).
        """
        name = self._param(name)
        F = self._force(F)
        sigma = checks.real(sigma, "sigma")
        setup = (self.model, self.mode, self.convention, name, sigma, F)
        with collected(f"{self.where} versus {name}"):
            return Branches.rebuilt(values, name, functools.partial(_point, setup), executor,
                                    functools.partial(_points, setup))


def _points(setup, values):
    """The rows of :meth:`PrimaryResonance.response_vs` at several values (module level, so that
    it pickles): each value's analysis, and their steady states solved together
    (:func:`~fracpipe.mms.slowflow.steady_rows`), the rows ``branches([sigma], F)`` gives."""
    model, mode, convention, name, sigma, F = setup
    flows = []
    for v in values:
        pr = primary(model.replace(**{name: v}), mode, convention=convention)
        pr._sigma(np.array([sigma]), array=True)
        flows.append(pr._flow(pr._force(F)))
    return steady_rows(flows, sigma)


def _point(setup, v):
    """One row: the one-value case of :func:`_points` (what a chunk runs when its batch fails,
    so that the failing value is named)."""
    return _points(setup, [v])[0]


def primary(model: Model, mode: int = 1, *, convention=None) -> PrimaryResonance:
    """Primary resonance Ω = ω_n + σ of mode ``mode`` (paper §2.1, Eqs. (23)–(47)).

    Parameters
    ----------
    model : Model
        Galerkin model (its other modes are inactive in the steady state, as in Eqs. (44)–(45)).
    mode : int
        The resonant mode n (1 ≤ n ≤ ``model.n_modes``).
    convention : str or Convention, optional
        ``"gyroscopic"`` (default, what the time integration confirms), ``"derived"`` or
        ``"paper"``; see :mod:`fracpipe.mms.conventions`.

    Raises
    ------
    ValueError
        If u ≥ u_cr1, the mode number is invalid, the convention is unknown, the mode is
        overdamped, or the force sits at a node of the mode (the mode is not excited).

    Examples
    --------
    >>> from fracpipe import Params, Model, primary
    >>> pr = primary(Model(Params(alpha=0.3)), mode=1, convention="paper")
    >>> [round(F, 1) for F in pr.force_folds(0.1)]
    [49.2, 65.5]
    """
    conv, mode = validated(model, mode, convention)
    red = conv.reduction(model, mode)
    f_r = abs(red.project(np.asarray(model.force_shape)))
    if f_r == 0:
        raise ValueError(f"mode {mode} is not excited: its mode shape is orthogonal to the force at "
                         f"xi0={checks.show(model.params.xi0)}")
    kappa, mu = red.d.real / 2.0 + red.kappa_shift, red.d.imag / 2.0
    res = PrimaryResonance(model=model, mode=mode, convention=conv, reduction=red, omega=red.omega_e,
                            k=red.n / 8.0, kappa=kappa, mu=mu, f_unit=conv.force_factor * f_r)
    check_linear(res.omega, red.d.real / 2.0, mu, res.where)
    return res
