r"""Galerkin reduction of Eq. (11) on the simply supported modes, Eqs. (13)–(22).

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
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .. import checks
from .params import Params, critical_velocity

__all__ = ["Model", "mode_shape", "MAX_MODES"]

#: Largest Galerkin truncation accepted (the coefficients are closed forms; the analyses
#: and integrators scale with N², and 64 modes already resolve wavelengths of L/32).
MAX_MODES = 64


def mode_shape(n, xi, derivative=0):
    r"""Simply supported mode :math:`\phi_n(\xi)=\sqrt2\sin(n\pi\xi)` or its derivative.

    Parameters
    ----------
    n : int
        Mode number, n ≥ 1.
    xi : array_like
        Axial coordinate(s) ξ in [0, 1].
    derivative : int
        Order of the ξ-derivative (0 … 4).
    """
    n = checks.real_array(n, "n", 1.0)
    xi = checks.real_array(xi, "xi", 0.0, 1.0)
    derivative = checks.integer(derivative, "derivative", 0, 4)
    k = n * np.pi
    phase = derivative * np.pi / 2
    return np.sqrt(2.0) * k**derivative * np.sin(k * xi + phase)


@dataclass(frozen=True)
class Model:
    """N-mode Galerkin model of the pipe, Eqs. (15)–(22), generalised to ``n_modes``.

    Parameters
    ----------
    params : Params
        Dimensionless parameters (Eq. (10)).
    n_modes : int
        Number of simply supported modes kept (the paper uses 2).

    Attributes
    ----------
    c1 : ndarray, shape (N,)
        Linear stiffness c_j1, Eq. (17).
    cubic : ndarray, shape (N, N)
        Stretching coefficients K_jm: the cubic force on mode j is
        ψ_j Σ_m K_jm ψ_m² (Eqs. (18), (20)).
    c3 : ndarray, shape (N,)
        Fractional damping c_j3, Eq. (19).
    gyro : ndarray, shape (N, N)
        Gyroscopic matrix G_jk (Eq. (21)); c_15 = G[0, 1], c_25 = G[1, 0].
    force_shape : ndarray, shape (N,)
        Modal force per unit F̄, ε φ_j(ξ0) (Eq. (22)).
    """

    params: Params = field(default_factory=Params)
    n_modes: int = 2
    c1: np.ndarray = field(init=False, repr=False, compare=False)
    cubic: np.ndarray = field(init=False, repr=False, compare=False)
    c3: np.ndarray = field(init=False, repr=False, compare=False)
    gyro: np.ndarray = field(init=False, repr=False, compare=False)
    force_shape: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        if not isinstance(self.params, Params):
            raise ValueError(f"params must be a fracpipe.Params, got {type(self.params).__name__}")
        n = checks.integer(self.n_modes, "n_modes", 1, MAX_MODES)
        object.__setattr__(self, "n_modes", n)
        p = self.params
        j = np.arange(1, n + 1, dtype=float)
        k = j * np.pi
        c1 = p.beta * k**2 * (p.gamma * k**2 + 1.0 - p.u**2)
        cubic = 0.5 * p.eps * p.chi * p.beta * np.outer(k**2, k**2)
        c3 = p.beta * p.eta * k**4
        J, K = np.meshgrid(j, j, indexing="ij")
        with np.errstate(divide="ignore", invalid="ignore"):
            integral = np.where(J == K, 0.0, 2 * J * K * (1 - (-1.0) ** (J + K)) / (J**2 - K**2))
        gyro = 2.0 * p.beta * p.u * integral
        shape = mode_shape(j, p.xi0)
        shape[np.abs(shape) < 1e-12] = 0.0  # exact nodes (e.g. mode 2 at mid-span)
        force_shape = p.eps * shape
        for name, value in dict(c1=c1, cubic=cubic, c3=c3, gyro=gyro, force_shape=force_shape).items():
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    # ------------------------------------------------------------------ derived quantities
    @property
    def c2(self) -> np.ndarray:
        """Self-stretching coefficients c_j2 = K_jj, Eq. (18)."""
        return np.diag(self.cubic).copy()

    @property
    def omega(self) -> np.ndarray:
        """Natural frequencies ω_n = √c_n1 used by the MMS (NaN for a mode past divergence)."""
        c1 = np.asarray(self.c1, dtype=float)
        return np.sqrt(np.where(c1 > 0, c1, np.nan))

    @property
    def critical_velocities(self) -> np.ndarray:
        """Divergence velocities u_cr,n = √(1 + γ (nπ)²), n = 1 … N."""
        return critical_velocity(np.arange(1, self.n_modes + 1), self.params.gamma)

    @property
    def u_cr1(self) -> float:
        """First divergence velocity u_cr1 = √(1 + γπ²)."""
        return float(critical_velocity(1, self.params.gamma))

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
        """Rebuild the model with some ``Params`` fields changed (``n_modes`` may be changed too)."""
        n = changes.pop("n_modes", self.n_modes)
        return Model(self.params.replace(**changes), n_modes=n)

    def coefficients(self) -> dict:
        """The coefficients under the paper's names (c11, c12, …, c15, c25, f1 …).

        ``c_j4`` and ``c_j5`` are listed for the two-mode pairs (j, 3 − j) only; the
        full matrices are :attr:`cubic` and :attr:`gyro`.  ``f_j`` is per unit F̄.
        """
        out = {}
        for j in range(self.n_modes):
            n = j + 1
            out[f"c{n}1"] = float(self.c1[j])
            out[f"c{n}2"] = float(self.cubic[j, j])
            out[f"c{n}3"] = float(self.c3[j])
            if self.n_modes >= 2 and n <= 2:
                other = 1 - j
                out[f"c{n}4"] = float(self.cubic[j, other])
                out[f"c{n}5"] = float(self.gyro[j, other])
            out[f"f{n}"] = float(self.force_shape[j])
        return out

    # ------------------------------------------------------------------ the linear operator
    @cached_property
    def _matrices(self):
        """(I, diag c1, diag c3), built once."""
        out = (np.eye(self.n_modes), np.diag(self.c1), np.diag(self.c3))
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
        if not isinstance(derivative, (bool, np.bool_)):
            raise ValueError(f"derivative={checks.show(derivative)} must be True or False")
        return self._dynamic(_complex(s), derivative)

    def _fractional(self, s):
        a = self.params.alpha
        with np.errstate(divide="ignore", invalid="ignore"):
            sa = s**a
            on_axis = (s.real == 0.0) & (s.imag >= 0.0)
            if on_axis.any():
                sa = np.where(on_axis, np.abs(s) ** a * np.exp(0.5j * np.pi * a), sa)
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
        """Stretching force ψ_j Σ_m K_jm ψ_m² for states ``psi`` of shape (..., N)."""
        psi = checks.real_array(psi, "psi")
        if psi.shape[-1:] != (self.n_modes,):
            raise ValueError(f"psi must have shape (..., {self.n_modes}) for this model, got {psi.shape}")
        return psi * ((psi**2) @ self.cubic.T)


def _complex(s):
    """``s`` as a complex array if every member is a finite number of magnitude at most 1e100."""
    arr = np.asarray(s) if not isinstance(s, (str, bytes)) and s is not None else np.asarray(object())
    if arr.dtype.kind not in "iufc":
        raise ValueError(f"s={checks.show(s)} must be a complex number or an array of them")
    arr = arr.astype(complex)
    if not np.all(np.isfinite(arr)) or (arr.size and np.max(np.abs(arr)) > checks.FLOAT_LIMIT):
        raise ValueError(f"s={checks.show(s)} must be finite, of magnitude at most {checks.FLOAT_LIMIT:g}")
    return arr
