r"""Galerkin reduction of Eq. (11), Eqs. (13)–(22), on the simply supported modes and on clamped ones.

With :math:`\lambda(\xi,\tau)=\sum_{m=1}^{N}\psi_m(\tau)\phi_m(\xi)` and the
orthonormal modes :math:`\phi_m=\sqrt2\sin(m\pi\xi)` (they satisfy Eq. (12)),
projection of Eq. (11) on :math:`\phi_j` gives, for ``j = 1 … N``,

.. math::

   \ddot\psi_j + c_{j1}\psi_j + \psi_j\sum_m K_{jm}\psi_m^2 + c_{j3}D^\alpha\psi_j
   + \sum_k G_{jk}\dot\psi_k = f_j\cos\Omega\tau ,

the N-mode form of Eqs. (15)–(16).  The coefficients (derived, see the chapter
"Galerkin reduction") are

* Eq. (17): :math:`c_{j1} = \beta (j\pi)^2[\gamma (j\pi)^2 + 1 - u^2]`;
* Eqs. (18), (20): the stretching integral projects to
  :math:`K_{jm} = \tfrac12\varepsilon\chi\beta (j\pi)^2 (m\pi)^2`, so
  :math:`c_{j2} = K_{jj} = \tfrac12\varepsilon\chi\beta (j\pi)^4` and the cross
  term of the two-mode model is :math:`c_{j4} = K_{jk} = 2\varepsilon\chi\beta\pi^4`
  (:math:`j\ne k`).  The paper prints Eqs. (18) and (20) identically; read
  literally, Eq. (20) would give :math:`c_{j4}=c_{j2}`, which is wrong;
* Eq. (19): :math:`c_{j3} = \beta\eta (j\pi)^4` with :math:`\eta=\varepsilon\bar\eta`;
* Eq. (21): :math:`G_{jk} = 2\beta u\int_0^1\phi_k'\phi_j\,d\xi
  = 2\beta u\,\frac{2jk\,[1-(-1)^{j+k}]}{j^2-k^2}` (zero for ``j = k``), so
  :math:`c_{15}=G_{12}=-16\beta u/3` and :math:`c_{25}=G_{21}=+16\beta u/3`;
* Eq. (22): :math:`f_j = \varepsilon\bar F\phi_j(\xi_0)`.

**Other supports.**  With one or both ends clamped (``Model(..., supports=...)``) the trial
functions are the beam eigenfunctions of :mod:`fracpipe.model.modes` and the same projection gives

.. math::

   \ddot\psi + G\dot\psi + C_1\psi + C_3D^\alpha\psi + \kappa(\psi^TB\psi)B\psi = f\cos\Omega\tau,

with :math:`B_{jk}=\int\phi_j'\phi_k'`, :math:`C_1 = \beta[\gamma\,\mathrm{diag}(\lambda_j^4) +
(1-u^2)B]` (a full matrix), :math:`C_3 = \beta\eta\,\mathrm{diag}(\lambda_j^4)`,
:math:`G_{jk} = 2\beta u\int\phi_j\phi_k'`, :math:`\kappa = \tfrac12\varepsilon\chi\beta` and
:math:`f_j = \varepsilon\bar F\phi_j(\xi_0)`.  On pinned ends B = diag((jπ)²) and this is the
system above.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import functools
from functools import cached_property

import numpy as np

from .. import checks
from . import modes
from .params import Params, critical_velocity

__all__ = ["Model", "Stretching", "mode_shape", "MAX_MODES", "SUPPORTS"]

#: Largest Galerkin truncation accepted (the analyses and integrators scale with N², and 64
#: modes already resolve wavelengths of L/32).
MAX_MODES = 64

#: The end conditions a model accepts (:mod:`fracpipe.model.modes`).
SUPPORTS = modes.SUPPORTS


def mode_shape(n, xi, derivative=0, supports="pinned-pinned"):
    r"""The orthonormal mode φ_n(ξ) of the Galerkin basis, or its ``derivative``-th ξ-derivative.

    Simply supported (the paper): :math:`\phi_n(\xi)=\sqrt2\sin(n\pi\xi)`; clamped ends: the
    beam eigenfunctions of :mod:`fracpipe.model.modes`.

    Parameters
    ----------
    n : int
        Mode number, n ≥ 1.
    xi : array_like
        Axial coordinate(s) ξ in [0, 1].
    derivative : int
        Order of the ξ-derivative (0 … 4).
    supports : {"pinned-pinned", "clamped-pinned", "clamped-clamped"}
        The end conditions (ξ = 0 first).
    """
    if modes.check_supports(supports) != "pinned-pinned":
        return modes.shape(n, xi, derivative, supports)
    n = checks.real_array(n, "n", 1.0)
    xi = checks.real_array(xi, "xi", 0.0, 1.0)
    derivative = checks.integer(derivative, "derivative", 0, 4)
    k = n * np.pi
    phase = derivative * np.pi / 2
    return np.sqrt(2.0) * k**derivative * np.sin(k * xi + phase)


@functools.lru_cache(maxsize=None)
def _pinned_forms(n):
    """What the pinned model of ``n`` modes does not take from the parameters, built once per n
    (read-only): j, k = jπ, B = diag(k²) and ∫φ_jφ_k' (Eq. (21) without 2βu)."""
    j = np.arange(1, n + 1, dtype=float)
    k = j * np.pi
    B = np.diag(k**2)
    J, K = np.meshgrid(j, j, indexing="ij")
    with np.errstate(divide="ignore", invalid="ignore"):
        integral = np.where(J == K, 0.0, 2 * J * K * (1 - (-1.0) ** (J + K)) / (J**2 - K**2))
    for v in (j, k, B, integral):
        v.setflags(write=False)
    return j, k, B, integral


@dataclass(frozen=True)
class Stretching:
    r"""The stretching cubic of the Galerkin model, :math:`f(\psi) = \kappa\,(\psi^TB\psi)\,B\psi`
    (Eqs. (18), (20) for any supports), with :math:`B_{jk} = \int_0^1\phi_j'\phi_k'\,d\xi` and
    :math:`\kappa = \tfrac12\varepsilon\chi\beta`.

    Every method of the project that needs the cubic (the equations of motion, harmonic balance,
    the multiple scales, the integrators) takes it from here.  On pinned ends B = diag((jπ)²) and
    f_j = ψ_j Σ_m K_jm ψ_m² with :math:`K_{jm} = \kappa (j\pi)^2(m\pi)^2` (:attr:`separable`).
    """

    kappa: float
    B: np.ndarray
    _K: np.ndarray = field(init=False, repr=False, compare=False, default=None)

    def __post_init__(self):
        # B read-only on every support, as the pinned one is (shared): the compiled kernels then
        # see one array type, and are compiled once for it
        B = np.asarray(self.B, float)
        if B.flags.writeable:
            B = B.copy()
            B.setflags(write=False)
        object.__setattr__(self, "B", B)
        # on pinned ends the separable form, evaluated as Eqs. (18), (20) write it
        object.__setattr__(self, "_K", self.separable if self.diagonal else None)

    def force(self, psi):
        """f(ψ) for real states of shape (..., N)."""
        if self._K is not None:
            return psi * ((psi**2) @ self._K.T)
        Bp = psi @ self.B
        return (self.kappa * np.sum(psi * Bp, axis=-1))[..., None] * Bp

    def tangent(self, psi):
        """∂f/∂ψ = κ[(ψᵀBψ)B + 2(Bψ)(Bψ)ᵀ], shape (..., N, N)."""
        K = self._K
        if K is not None:           # 2ψ_j K_jm ψ_m + δ_jm Σ_l K_jl ψ_l²
            Jt = 2.0 * psi[..., :, None] * K * psi[..., None, :]
            n = K.shape[0]
            Jt[..., np.arange(n), np.arange(n)] += (psi**2) @ K.T
            return Jt
        Bp = psi @ self.B
        s = np.sum(psi * Bp, axis=-1)
        return self.kappa * (s[..., None, None] * self.B + 2.0 * Bp[..., :, None] * Bp[..., None, :])

    def trilinear(self, x, y, w):
        r"""The symmetric trilinear form T with T(ψ, ψ, ψ) = f(ψ), for complex (..., N) arguments:
        :math:`\tfrac\kappa3[(x^TBy)Bw + (y^TBw)Bx + (x^TBw)By]`."""
        Bx, By, Bw = x @ self.B, y @ self.B, w @ self.B
        xy, yw, xw = (np.sum(a * b, axis=-1)[..., None] for a, b in ((x, By), (y, Bw), (x, Bw)))
        return (self.kappa / 3.0) * (xy * Bw + yw * Bx + xw * By)

    def harmonic(self, z):
        r"""The e^{iωτ} component of f(ψ) for ψ = z e^{iωτ} + c.c. (z of shape (..., N)):
        :math:`3T(z, z, \bar z) = \kappa[2(\bar z^TBz)Bz + (z^TBz)B\bar z]`
        (:math:`2z_j\sum_m K_{jm}|z_m|^2 + \bar z_j\sum_m K_{jm}z_m^2` on pinned ends)."""
        z = np.asarray(z, complex)
        K = self._K
        if K is not None:
            return 2 * z * ((np.abs(z) ** 2) @ K.T) + np.conj(z) * ((z**2) @ K.T)
        Bz = z @ self.B
        s1 = np.sum(np.conj(z) * Bz, axis=-1)[..., None]
        s2 = np.sum(z * Bz, axis=-1)[..., None]
        return self.kappa * (2.0 * s1 * Bz + s2 * np.conj(Bz))

    def harmonic_derivatives(self, z):
        """Wirtinger derivatives (∂C/∂z, ∂C/∂z̄) of :meth:`harmonic`, shape (..., N, N)."""
        K = self._K
        if K is not None:
            eye = np.eye(K.shape[0])
            zj, zk = z[..., :, None], z[..., None, :]
            A = (2 * eye * ((np.abs(z) ** 2) @ K.T)[..., :, None] + 2 * zj * K * np.conj(zk)
                 + 2 * np.conj(zj) * K * zk)
            return A, 2 * zj * K * zk + eye * ((z**2) @ K.T)[..., :, None]
        Bz = z @ self.B
        Bc = np.conj(Bz)
        s1 = np.sum(np.conj(z) * Bz, axis=-1)[..., None, None]
        s2 = np.sum(z * Bz, axis=-1)[..., None, None]
        A = 2.0 * (Bz[..., :, None] * Bc[..., None, :] + Bc[..., :, None] * Bz[..., None, :]) + 2.0 * s1 * self.B
        Bm = 2.0 * Bz[..., :, None] * Bz[..., None, :] + s2 * self.B
        return self.kappa * A, self.kappa * Bm

    def secondary(self, phi, P):
        r"""The hard-excitation terms of the secondary resonances (the vectors before projection):
        :math:`X = 6T(\phi, P, \bar P)`, :math:`S = T(P, P, P)`, :math:`U = 3T(\bar\phi, \bar\phi, P)`
        (:func:`fracpipe.mms.modal.secondary_terms`), for P of shape (B, N) and φ of shape (N,)."""
        P = np.asarray(P, complex)
        phi = np.asarray(phi, complex)
        pc = np.conj(phi)
        K = self._K
        if K is not None:
            X = (2 * phi * ((np.abs(P) ** 2) @ K.T) + 2 * P * ((phi * np.conj(P)) @ K.T)
                 + 2 * np.conj(P) * ((phi * P) @ K.T))
            return X, P * ((P**2) @ K.T), P * (pc**2 @ K.T) + 2 * pc * ((pc * P) @ K.T)
        ph, pcb = np.broadcast_to(phi, P.shape), np.broadcast_to(pc, P.shape)
        return 6.0 * self.trilinear(ph, P, np.conj(P)), self.trilinear(P, P, P), 3.0 * self.trilinear(pcb, pcb, P)

    def restricted(self, idx) -> "Stretching":
        """The cubic of the coordinates ``idx`` alone (the others held at zero)."""
        idx = np.asarray(idx)
        return Stretching(self.kappa, self.B[np.ix_(idx, idx)])

    @property
    def diagonal(self) -> bool:
        """Whether B is diagonal (pinned ends): the cubic is then separable."""
        return bool(np.all(self.B == np.diag(np.diag(self.B))))

    @property
    def separable(self) -> np.ndarray:
        """K_jm = κ B_jj B_mm with f_j = ψ_j Σ_m K_jm ψ_m² (Eqs. (18), (20)); only for diagonal B."""
        if not self.diagonal:
            raise ValueError("the stretching cubic of clamped modes is not separable (B = int phi_j' phi_k' "
                             "is a full matrix): use Stretching.force / harmonic instead of K_jm")
        b = np.diag(self.B)
        return self.kappa * np.outer(b, b)


@dataclass(frozen=True)
class Model:
    """N-mode Galerkin model of the pipe, Eqs. (15)–(22), generalised to ``n_modes`` and supports.

    Parameters
    ----------
    params : Params
        Dimensionless parameters (Eq. (10)).
    n_modes : int
        Number of modes kept (the paper uses 2), 1 … 64.
    supports : {"pinned-pinned", "clamped-pinned", "clamped-clamped"}
        End conditions (ξ = 0 first).  ``"pinned-pinned"`` (the default) is the paper's simply
        supported pipe, with the closed-form coefficients of Eqs. (17)–(22); the clamped pipes
        use the beam eigenfunctions and quadrature (:mod:`fracpipe.model.modes`).

    Attributes
    ----------
    stiffness : ndarray, shape (N, N)
        Linear stiffness C_1 = β[γ diag(λ_j⁴) + (1 − u²)B] (Eq. (17): diag(c_j1) on pinned ends).
    c1 : ndarray, shape (N,)
        Its diagonal, c_j1 (Eq. (17)).
    stretching : Stretching
        The stretching cubic κ(ψᵀBψ)Bψ (Eqs. (18), (20)).
    c3 : ndarray, shape (N,)
        Fractional damping c_j3 = βηλ_j⁴, Eq. (19) (diagonal for every support).
    gyro : ndarray, shape (N, N)
        Gyroscopic matrix G_jk = 2βu∫φ_jφ_k' (Eq. (21)); c_15 = G[0, 1], c_25 = G[1, 0].
    force_shape : ndarray, shape (N,)
        Modal force per unit F̄, ε φ_j(ξ0) (Eq. (22)).
    wavenumbers : ndarray, shape (N,)
        The beam eigenvalues λ_j (jπ on pinned ends).
    """

    params: Params = field(default_factory=Params)
    n_modes: int = 2
    supports: str = "pinned-pinned"
    stiffness: np.ndarray = field(init=False, repr=False, compare=False)
    c1: np.ndarray = field(init=False, repr=False, compare=False)
    stretching: Stretching = field(init=False, repr=False, compare=False)
    c3: np.ndarray = field(init=False, repr=False, compare=False)
    gyro: np.ndarray = field(init=False, repr=False, compare=False)
    force_shape: np.ndarray = field(init=False, repr=False, compare=False)
    wavenumbers: np.ndarray = field(init=False, repr=False, compare=False)

    def __reduce__(self):
        # unpickled (in an executor's worker) it is built again from what defines it: its
        # arrays then are read-only there too (unpickled arrays would be writable, and numba
        # compiles a kernel again for each flag), and no cache travels with it
        return (type(self), (self.params, self.n_modes, self.supports))

    def __post_init__(self):
        if not isinstance(self.params, Params):
            raise ValueError(f"params must be a fracpipe.Params, got {type(self.params).__name__}")
        n = checks.integer(self.n_modes, "n_modes", 1, MAX_MODES)
        object.__setattr__(self, "n_modes", n)
        modes.check_supports(self.supports)
        p = self.params
        kappa = 0.5 * p.eps * p.chi * p.beta
        if self.supports == "pinned-pinned":           # the closed forms, Eqs. (17)–(22)
            j, k, B, integral = _pinned_forms(n)
            c1 = p.beta * k**2 * (p.gamma * k**2 + 1.0 - p.u**2)
            stiffness = np.diag(c1)
            shape = np.sqrt(2.0) * np.sin(k * p.xi0)              # mode_shape(j, ξ0); ξ0 checked by Params
        else:                                          # beam eigenfunctions, by quadrature
            k, B, integral, shape = modes.integrals(n, self.supports, p.xi0)
            stiffness = p.beta * (p.gamma * np.diag(k**4) + (1.0 - p.u**2) * B)
            c1 = np.diag(stiffness).copy()
        c3 = p.beta * p.eta * k**4
        gyro = 2.0 * p.beta * p.u * integral
        shape = np.array(shape, dtype=float)
        shape[np.abs(shape) < 1e-12] = 0.0  # exact nodes (e.g. mode 2 at mid-span)
        force_shape = p.eps * shape
        B.setflags(write=False)
        object.__setattr__(self, "stretching", Stretching(float(kappa), B))
        for name, value in dict(stiffness=stiffness, c1=c1, c3=c3, gyro=gyro, force_shape=force_shape,
                                wavenumbers=np.array(k, dtype=float)).items():
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    # ------------------------------------------------------------------ derived quantities
    @property
    def pinned(self) -> bool:
        """Whether both ends are pinned (the paper's pipe, with the closed-form coefficients)."""
        return self.supports == "pinned-pinned"

    @property
    def cubic(self) -> np.ndarray:
        """Stretching coefficients K_jm, the cubic force on mode j being ψ_j Σ_m K_jm ψ_m²
        (Eqs. (18), (20)); pinned ends only (:attr:`Stretching.separable`)."""
        return self.stretching.separable

    @property
    def c2(self) -> np.ndarray:
        """Self-stretching coefficients c_j2 = κB_jj² (the cubic of mode j alone), Eq. (18)."""
        return self.stretching.kappa * np.diag(self.stretching.B) ** 2

    @property
    def omega(self) -> np.ndarray:
        """Natural frequencies of the undamped pipe without the gyroscopic term: √ of the
        eigenvalues of :attr:`stiffness` (NaN for one past divergence).  On pinned ends these are
        ω_n = √c_n1 in the order of the modes; otherwise in ascending order."""
        ev = np.asarray(self.c1, dtype=float) if self.pinned else np.linalg.eigvalsh(self.stiffness)
        return np.sqrt(np.where(ev > 0, ev, np.nan))

    @property
    def stiffness_norm(self) -> float:
        """‖C_1‖₂, the largest |eigenvalue| of the stiffness (max |c_j1| on pinned ends)."""
        if self.pinned:
            return float(np.max(np.abs(self.c1)))
        return float(np.max(np.abs(np.linalg.eigvalsh(self.stiffness))))

    @property
    def critical_velocities(self) -> np.ndarray:
        """Divergence velocities u_cr,n, n = 1 … N: where the stiffness is singular,
        u² = 1 + γμ_n with μ_n the eigenvalues of diag(λ⁴) against B (the Euler buckling loads of
        the truncation).  On pinned ends μ_n = (nπ)², u_cr,n = √(1 + γ(nπ)²)."""
        if self.pinned:
            return critical_velocity(np.arange(1, self.n_modes + 1), self.params.gamma)
        from scipy.linalg import eigh

        mu = eigh(np.diag(self.wavenumbers**4), self.stretching.B, eigvals_only=True)
        return np.sqrt(1.0 + self.params.gamma * mu)

    @property
    def u_cr1(self) -> float:
        """First divergence velocity (√(1 + γπ²) on pinned ends)."""
        return float(self.critical_velocities[0])

    def require_pinned(self, what: str) -> None:
        """Raise ``ValueError`` unless both ends are pinned (``what`` needs the closed forms)."""
        if not self.pinned:
            raise ValueError(f"{what} is written for pinned ends (the closed-form sine-mode coefficients "
                             f"of Eqs. (17)-(22)); this model has supports={self.supports!r}: use "
                             f"convention='gyroscopic', harmonic balance or time integration")

    def require_subcritical(self) -> None:
        """Raise ``ValueError`` unless u < u_cr1 (the straight pipe is stable).

        Every nonlinear analysis about the straight configuration calls this:
        past u_cr1 the pipe has buckled and the expansion no longer applies.
        """
        if self.params.u >= self.u_cr1:
            raise ValueError(
                f"u={self.params.u:g} is not subcritical: the nonlinear analysis about the straight "
                f"pipe needs 0 <= u < u_cr1 = {self.u_cr1:.6g} (the pipe has buckled beyond it)"
            )

    def require_mode(self, mode) -> int:
        """Validate a mode number 1 ≤ mode ≤ n_modes and return it as int."""
        if isinstance(mode, (bool, np.bool_)) or not isinstance(mode, (int, np.integer)) or not 1 <= mode <= self.n_modes:
            raise ValueError(f"mode={checks.show(mode)} is outside the valid range: an integer in [1, {self.n_modes}]")
        return int(mode)

    def require_excited(self, mode) -> int:
        """Validate ``mode`` and refuse a force at one of its nodes (φ_n(ξ0) = 0: not excited)."""
        mode = self.require_mode(mode)
        if self.force_shape[mode - 1] == 0.0:
            raise ValueError(
                f"mode {mode} is not excited: xi0={checks.show(self.params.xi0)} is a node of phi_{mode} "
                f"(phi_{mode}(xi0) = 0), so the force does not drive it; move xi0 off the node")
        return mode

    def replace(self, **changes) -> "Model":
        """Rebuild the model with some ``Params`` fields changed (``n_modes`` and ``supports`` too)."""
        n = changes.pop("n_modes", self.n_modes)
        supports = changes.pop("supports", self.supports)
        return Model(self.params.replace(**changes), n_modes=n, supports=supports)

    def coefficients(self) -> dict:
        """The coefficients under the paper's names (c11, c12, …, c15, c25, f1 …); pinned ends only.

        ``c_j4`` and ``c_j5`` are listed for the two-mode pairs (j, 3 − j) only; the
        full matrices are :attr:`cubic` and :attr:`gyro`.  ``f_j`` is per unit F̄.
        """
        self.require_pinned("the paper's coefficient table c_jk")
        cubic = self.cubic
        out = {}
        for j in range(self.n_modes):
            n = j + 1
            out[f"c{n}1"] = float(self.c1[j])
            out[f"c{n}2"] = float(cubic[j, j])
            out[f"c{n}3"] = float(self.c3[j])
            if self.n_modes >= 2 and n <= 2:
                other = 1 - j
                out[f"c{n}4"] = float(cubic[j, other])
                out[f"c{n}5"] = float(self.gyro[j, other])
            out[f"f{n}"] = float(self.force_shape[j])
        return out

    # ------------------------------------------------------------------ the linear operator
    @cached_property
    def _bounds(self):
        """(‖G‖₂, max |c3|, ‖C1‖₂), built once: the constants of the Floquet certificate's ρ."""
        return (float(np.linalg.norm(np.asarray(self.gyro), 2)), float(np.max(np.abs(self.c3))),
                float(self.stiffness_norm))

    def _fractional_bound(self, r: float) -> float:
        """max |c3|·r^α = ‖C3 s^α‖₂ for every |s| = r (C3 diagonal): the size of the fractional
        term that the Floquet certificate's ρ bounds (``stability._rho``)."""
        return self._bounds[1] * r ** self.params.alpha

    @cached_property
    def _stiffness_defect(self) -> float:
        """How far C1 is from symmetric positive semi-definite, built once: ‖A‖₂ + ‖S₋‖₂ for
        C1 = S + A (symmetric and antisymmetric parts) and S₋ the negative spectral part of S
        (its most negative eigenvalue, 0 if none), with a margin for the rounding of the
        eigenvalues.  0 on a pipe below divergence; the Floquet certificate's ρ uses it."""
        C1 = np.asarray(self.stiffness, float)
        S, A = 0.5 * (C1 + C1.T), 0.5 * (C1 - C1.T)
        ev = np.linalg.eigvalsh(S)
        rounding = 1e-12 * max(float(np.max(np.abs(ev))), 1e-300)
        anti = float(np.linalg.norm(A, 2)) if np.any(A) else 0.0
        return anti + max(0.0, -float(ev[0])) + rounding

    @cached_property
    def _linear_eigenpairs(self):
        """(s, v), built once for equal models (:func:`_linear_eigenpairs_of`): the 2N roots s of
        det Q(s) = 0 (:func:`fracpipe.model.linear.eigenvalues`) and their null vectors v (columns,
        Q(s)v ≈ 0), the start of the Floquet analysis of a state with no nearby one
        (``stability._linear_start``); None if they cannot be found."""
        return _linear_eigenpairs_of(self)

    @cached_property
    def _hill_args(self):
        """(I, G, C1, C3, α) as the compiled Hill kernels take them (``fracpipe.hb.compiled``),
        built once: writable float copies, so that one compiled signature serves every model."""
        I, C1, C3 = self._matrices
        return (np.array(I, float), np.array(self.gyro, float), np.array(C1, float), np.array(C3, float),
                float(self.params.alpha))

    @cached_property
    def _matrices(self):
        """(I, C1, diag c3), built once."""
        out = (np.eye(self.n_modes), np.array(self.stiffness), np.diag(self.c3))
        for v in out:
            v.setflags(write=False)
        return out

    def fractional_stiffness(self, s):
        r"""The fractional damping term :math:`C_3 s^\alpha` (Eq. (19)), shape (..., N, N) for ``s``
        of shape (...,); on the positive imaginary axis s = iω it is :math:`C_3\omega^\alpha
        e^{i\alpha\pi/2}`, Eq. (29); elsewhere the principal branch (cut on the negative real axis).
        """
        return self._fractional(_complex(s))

    def dynamic_stiffness(self, s, derivative=False):
        r"""The dynamic stiffness :math:`Q(s) = s^2I + sG + C_1 + C_3s^\alpha` of the linearised
        Galerkin ODE (Eqs. (15)–(22); ψ = v e^{sτ} solves it where Q(s)v = 0), vectorised over
        ``s`` (finite, |s| ≤ 1e100): shape (..., N, N).  The linear analysis, the modal
        reduction, the harmonic balance (Q(ikω) on harmonic k) and Hill's method all take it from
        here.

        With ``derivative=True`` also returns :math:`Q'(s) = 2sI + G + \alpha C_3 s^{\alpha-1}`.
        """
        return self._dynamic(_complex(s), checks.flag(derivative, "derivative"))

    def _fractional(self, s):
        a = self.params.alpha
        on_axis = (s.real == 0.0) & (s.imag >= 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            axis = np.abs(s) ** a * np.exp(0.5j * np.pi * a)          # s = iω: Eq. (29)
            # every harmonic and hard operator lies on the axis: no s**a needed there
            sa = axis if on_axis.all() else np.where(on_axis, axis, s**a)
        return sa[..., None, None] * self._matrices[2]

    def _dynamic(self, s, derivative=False):
        """:meth:`dynamic_stiffness` for a complex array ``s`` the caller has checked."""
        I, C1, _ = self._matrices
        ss = s[..., None, None]
        frac = self._fractional(s)
        Q = ss * ss * I + ss * self.gyro + C1 + frac
        if not derivative:
            return Q
        with np.errstate(divide="ignore", invalid="ignore"):
            dQ = 2.0 * ss * I + self.gyro + self.params.alpha * frac / ss
        return Q, dQ

    # ------------------------------------------------------------------ equations of motion
    def cubic_force(self, psi):
        """Stretching force κ(ψᵀBψ)Bψ (ψ_j Σ_m K_jm ψ_m² on pinned ends) for states ``psi`` of
        shape (..., N) (:class:`Stretching`)."""
        psi = checks.real_array(psi, "psi")
        if psi.shape[-1:] != (self.n_modes,):
            raise ValueError(f"psi must have shape (..., {self.n_modes}) for this model, got {psi.shape}")
        return self.stretching.force(psi)


def _complex(s):
    """``s`` as a complex array if every member is a finite number of magnitude at most 1e100."""
    return checks.complex_array(s, "s")


@functools.lru_cache(maxsize=64)
def _linear_eigenpairs_of(model):
    """:attr:`Model._linear_eigenpairs`, shared by equal models (a map builds one model per row,
    with the same parameters on every row of a force or a detuning): read-only arrays."""
    from .linear import eigenvalues
    try:
        with np.errstate(all="ignore"):
            s = eigenvalues(model)
            Q = model._dynamic(np.asarray(s, complex))
            v = np.linalg.svd(Q)[2][:, -1, :].conj().T          # (N, 2N)
    except (ValueError, np.linalg.LinAlgError):
        return None
    if not (np.all(np.isfinite(s)) and np.all(np.isfinite(v))):
        return None
    s.setflags(write=False)
    v.setflags(write=False)
    return s, v
