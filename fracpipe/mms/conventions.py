r"""The conventions of the multiple-scales analyses: one policy object each, resolved once.

Every analysis (:func:`~fracpipe.mms.primary`, :func:`~fracpipe.mms.superharmonic`,
:func:`~fracpipe.mms.subharmonic`, :func:`~fracpipe.mms.free_decay`, the Λ–F̄ link) takes
``convention=`` as a name of :data:`CONVENTIONS` or a :class:`Convention`, and asks the
resolved object for whatever differs; no analysis compares convention names.

* ``"gyroscopic"`` (the default): the derivation with the gyroscopic coupling G at order
  one, on the gyroscopic normal mode, with the hard-excitation response of every mode from a
  harmonic balance of the full N-mode system.  It is what the two-mode time integration
  confirms (chapter "Numerical verification"); on one mode it is identical to ``"derived"``.
* ``"derived"``: the corrected first-order derivation with the paper's ordering (G at
  order ε, so mode n is the unit vector at ω_n = √c_n1 and only its own hard response
  enters): the paper's equations with the errata applied.
* ``"paper"``: the equations as printed, to reproduce the published figures: Eq. (46)
  with f_n² on the right (instead of (f_n/2)²), Eq. (62) without c_n2 in the drive, and
  the printed link Λ_n = f_n/(2(Ω² − ω_n²)) of Eq. (53).

What differs, per object: :attr:`Convention.gyroscopic` (the reduction and the hard
response), :attr:`Convention.force_factor` (the primary's effective force),
:meth:`Convention.subharmonic_drive` (the right-hand side of Eqs. (62)–(63)) and
:meth:`Convention.hard` (the Λ ↔ F̄ link).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import checks
from ..model.galerkin import Model
from .modal import Reduction, hard_harmonic, hard_operator, reduce

__all__ = ["Convention", "CONVENTIONS", "DEFAULT", "resolve", "Hard"]


@dataclass(frozen=True)
class Hard:
    """The hard-excitation response at each Ω of a batch.

    Attributes
    ----------
    Omega : ndarray, shape (B,)
    P : ndarray of complex, shape (B, N)
        Ω-harmonic of every mode, q ≈ P e^{iΩτ} + c.c. (zero off the resonant mode
        unless the convention keeps the coupling).
    Lambda : ndarray, shape (B,)
        Λ_n = |P_n| (signed as Eq. (53) prints it in the ``"paper"`` convention).
    F : ndarray, shape (B,)
        The force amplitude F̄ that produces it, signed like ω_n² − Ω² (as printed in ``"paper"``).
    c : ndarray of complex, shape (B,)
        The complex force factor of the harmonic balance, Q_ΩP + C(P) = c f_0 (|c| = F̄).
    Q : ndarray of complex, shape (B, M, M), or None
        The operator Q_Ω of that balance (:func:`~fracpipe.mms.modal.hard_operator`) on the M
        coordinates it keeps: every mode, or the resonant one alone (M = 1) in the conventions
        without the coupling; None for the printed link, which solves no balance.
    """

    Omega: np.ndarray
    P: np.ndarray
    Lambda: np.ndarray
    F: np.ndarray
    c: np.ndarray
    Q: np.ndarray | None = None


@dataclass(frozen=True)
class Convention:
    """One convention of the multiple-scales analyses (see the module text).

    Attributes
    ----------
    name : str
    summary : str
        One line for tables and figure titles.
    gyroscopic : bool
        Work on the gyroscopic normal mode, with the hard response of all modes.
    force_factor : float
        The primary resonance's effective force per modal force: 1 (Eq. (46) as printed)
        or ½ (the secular condition of f cos Ωτ = ½f(e^{iΩτ} + e^{-iΩτ})).
    printed_subharmonic : bool
        Eq. (62) as printed: the subharmonic drive without its factor c_n2.
    printed_link : bool
        Λ_n = f_n/(2(Ω² − ω_n²)) (Eq. (53) as printed) instead of a harmonic balance.
    printed : bool
        The paper's equations as printed (the reproduction of its figures).
    title : str
        Short name for figure panels.
    """

    name: str
    summary: str
    gyroscopic: bool
    force_factor: float
    printed_subharmonic: bool
    printed_link: bool
    printed: bool = False
    title: str = ""

    @property
    def is_default(self) -> bool:
        """True for :data:`DEFAULT`, the convention every analysis uses unless told otherwise."""
        return self.name == DEFAULT

    def reduction(self, model: Model, mode: int) -> Reduction:
        """The mode the analysis works on (:func:`fracpipe.mms.modal.reduce`)."""
        return reduce(model, mode, self.gyroscopic)

    def subharmonic_drive(self, u, c2):
        """The coefficient of Ā²e^{iσT1} in the subharmonic secular condition (3c_n2Λ on one mode);
        divided by c_n2 as printed in Eq. (62)."""
        return u / c2 if self.printed_subharmonic else u

    def hard(self, model: Model, mode: int, Omega, *, Lambda=None, F=None) -> Hard:
        """The hard-excitation response at frequencies ``Omega`` for a fixed Λ_n or a fixed F̄.

        Exactly one of ``Lambda`` and ``F`` is given (scalars or arrays broadcasting with Omega).

        Raises
        ------
        ValueError
            Ω ≤ 0, Ω at ω_n with the printed link (its Eq. (53) divides by Ω² − ω_n²),
            or a harmonic balance that does not converge.
        """
        if (Lambda is None) == (F is None):
            raise ValueError("give exactly one of Lambda and F")
        Omega = checks.real_array(Omega, "Omega", 0.0, lo_open=True)
        j = mode - 1
        N = model.n_modes
        fs = float(model.force_shape[j])
        amp = np.asarray(Lambda if F is None else F, float)
        Omega, amp = np.broadcast_arrays(np.atleast_1d(Omega), np.atleast_1d(amp))
        Omega, amp = Omega.ravel(), amp.ravel()
        sign = np.sign(float(model.c1[j]) - Omega**2)
        if self.printed_link:
            den = 2.0 * (Omega**2 - float(model.c1[j]))
            if np.any(den == 0):
                raise ValueError(f"Omega={checks.show(float(Omega[np.argmin(abs(den))]))} equals omega_{mode}: "
                                 "the printed Eq. (53) divides by Omega^2 - omega_n^2 (use primary())")
            Lam = amp if F is None else fs * amp / den
            Fv = den * amp / fs if F is None else amp
            P = np.zeros((Omega.size, N), complex)
            P[:, j] = Lam
            return Hard(Omega, P, Lam, Fv, np.abs(Fv).astype(complex))
        modes = None if self.gyroscopic else [j]
        Q = hard_operator(model, Omega, modes)
        S = model.stretching
        f0 = 0.5 * np.asarray(model.force_shape)
        if not self.gyroscopic:
            S, f0 = S.restricted([j]), f0[j:j + 1]
        jj = j if self.gyroscopic else 0
        if F is None:
            Psub, c = hard_harmonic(Q, S, f0, Lambda=np.abs(amp), mode=jj)
        else:
            Psub, c = hard_harmonic(Q, S, f0, F=amp)
        if self.gyroscopic:
            P = Psub
        else:
            P = np.zeros((Omega.size, N), complex)
            P[:, j] = Psub[:, 0]
        return Hard(Omega, P, np.abs(P[:, j]), amp if F is not None else sign * np.abs(c), c, Q)


CONVENTIONS = {
    "gyroscopic": Convention(
        "gyroscopic", "coupling at order one, on the gyroscopic mode (confirmed by time integration)",
        gyroscopic=True, force_factor=0.5, printed_subharmonic=False, printed_link=False, title="gyroscopic"),
    "derived": Convention(
        "derived", "corrected derivation with the paper's ordering of the coupling",
        gyroscopic=False, force_factor=0.5, printed_subharmonic=False, printed_link=False, title="derived"),
    "paper": Convention(
        "paper", "the printed equations (reproduces the published figures)",
        gyroscopic=False, force_factor=1.0, printed_subharmonic=True, printed_link=True, printed=True,
        title="printed equations"),
}

#: The default convention of every analysis: the one the time integration confirms.
DEFAULT = "gyroscopic"


def resolve(convention=None) -> Convention:
    """The :class:`Convention` for a name (None: :data:`DEFAULT`) or a Convention itself.

    Raises
    ------
    ValueError
        For any other value, listing the accepted names.
    """
    if convention is None:
        return CONVENTIONS[DEFAULT]
    if isinstance(convention, Convention):
        return convention
    if isinstance(convention, str) and convention in CONVENTIONS:
        return CONVENTIONS[convention]
    raise ValueError(f"convention={checks.show(convention)} is not valid: choose one of "
                     f"{', '.join(map(repr, CONVENTIONS))}")
