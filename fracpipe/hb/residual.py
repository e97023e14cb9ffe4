r"""The harmonic-balance residual of the N-mode Galerkin ODE, its Jacobian and its derivatives.

The periodic response with base frequency w = Ω/ν (ν = 1: the primary and the superharmonic
resonance; ν = 3: the 1:3 subharmonic) is written on the harmonics 0 … H,

.. math:: \psi_j(\tau) = a_{j0} + \sum_{k=1}^{H}\big(a_{jk}\cos k\theta + b_{jk}\sin k\theta\big),
          \qquad \theta = w\tau ,

and the Galerkin ODE :math:`\ddot\psi + G\dot\psi + C_1\psi + C_3D^\alpha\psi + N(\psi) = f\cos\Omega\tau`
is balanced harmonic by harmonic.  On harmonic k the linear part is the complex matrix

.. math:: L_k = -(kw)^2I + ikwG + C_1 + C_3(ikw)^\alpha ,

the fractional derivative acting on e^{ikwτ} as (ikw)^α (the steady-state derivative, Eq. (29);
its value on a constant is 0); in the real basis, with L_k = A + iB, the cosine and sine
coefficients transform as [a'; b'] = [[A, B], [−B, A]][a; b].  The cubic stretching force
:math:`N_j = \psi_j\sum_m K_{jm}\psi_m^2` is evaluated by the alternating frequency–time scheme:
the coefficients are synthesised on n_t ≥ 4H + 2 equispaced phases (numpy FFT sizes), the
force is computed there, and its harmonics 0 … H are read back, exactly (no aliasing for a cubic).
Its Jacobian is the Galerkin projection of :math:`\partial N/\partial\psi` on the same basis, so the
Newton iterations use the exact derivative of the discrete residual.

The unknowns of mode j are stored in row j of an (N, 2H+1) array ``[a0, a1 … aH, b1 … bH]``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import numpy as np

from . import compiled
from ..model.galerkin import Model

__all__ = ["HBSystem", "n_samples", "KERNELS"]

#: where the residual and its derivatives are computed (:class:`HBSystem`)
KERNELS = ("numba", "numpy")


def n_samples(H):
    """Phases of the time grid: a power of two ≥ 4H + 2 (the cubic's harmonics up to 3H do not alias onto 0 … H)."""
    return int(max(8, 2 ** int(np.ceil(np.log2(4 * H + 2)))))


@lru_cache(maxsize=128)
def _grid(H):
    """The time grid of harmonics 0 … H, read-only and shared by every system of that H: the
    synthesis E (n_t, 2H+1) = [1, cos kθ_t, sin kθ_t], the analysis P (2H+1, n_t) and the
    cosines and sines of rθ_t, r = 0 … 2H, shape (2, 2H+1, n_t) (the compiled Jacobian's)."""
    nt = n_samples(H)
    th = 2.0 * np.pi * np.arange(nt) / nt
    k = np.arange(1, H + 1)
    E = np.concatenate([np.ones((nt, 1)), np.cos(np.outer(th, k)), np.sin(np.outer(th, k))], axis=1)
    P = E.T * (2.0 / nt)
    P[0] /= 2.0
    rth = np.outer(np.arange(2 * H + 1), th)
    trig = np.stack([np.cos(rth), np.sin(rth)])
    for v in (E, P, trig):
        v.setflags(write=False)
    return E, P, trig


@dataclass(frozen=True)
class HBSystem:
    """The harmonic balance of ``model`` with base frequency Ω/``period`` and harmonics 0 … ``H``.

    Attributes
    ----------
    model : Model
    period : int
        ν: the response repeats after ν forcing periods (1, or 3 for the 1:3 subharmonic).
    H : int
        Highest harmonic of the base frequency.
    kernel : {"numba", "numpy"}
        Where :meth:`evaluate` and :meth:`evaluate_all` compute: the compiled kernel
        (:func:`fracpipe.hb.compiled.hb_evaluate`, the default) or NumPy, the reference (a
        test checks that the two agree to 1e-12).  Every other method is NumPy.
    """

    model: Model
    period: int
    H: int
    kernel: str = field(default="numba", compare=False)
    E: np.ndarray = field(init=False, repr=False, compare=False)      # synthesis (n_t, 2H+1)
    P: np.ndarray = field(init=False, repr=False, compare=False)      # analysis (2H+1, n_t)
    fvec: np.ndarray = field(init=False, repr=False, compare=False)   # force per unit F̄ (N, 2H+1)
    _cache: dict = field(init=False, repr=False, compare=False, default_factory=dict)

    def __post_init__(self):
        H, nu = self.H, self.period
        if not isinstance(self.kernel, str) or self.kernel not in KERNELS:
            raise ValueError(f"kernel must be one of {', '.join(map(repr, KERNELS))}, got {self.kernel!r}")
        if H < nu:
            raise ValueError(f"H={H} must be at least the forcing harmonic {nu}")
        E, P, _ = _grid(H)
        f = np.zeros((self.model.n_modes, 2 * H + 1))
        f[:, nu] = np.asarray(self.model.force_shape)          # f cos(νθ): the cosine coefficient of harmonic ν
        f.setflags(write=False)
        for name, v in (("E", E), ("P", P), ("fvec", f)):
            object.__setattr__(self, name, v)

    # ------------------------------------------------------------------ sizes and layout
    @property
    def N(self):
        return self.model.n_modes

    @property
    def M(self):
        """Coefficients per mode, 2H + 1."""
        return 2 * self.H + 1

    @property
    def size(self):
        return self.N * self.M

    def complex_harmonics(self, x):
        """c_k = a_k − i b_k (k = 0 … H), shape (H+1, N): ψ_j = Re Σ_k c_{kj} e^{ikθ}."""
        X = np.asarray(x).reshape(self.N, self.M)
        c = np.empty((self.H + 1, self.N), complex)
        c[0] = X[:, 0]
        c[1:] = (X[:, 1:self.H + 1] - 1j * X[:, self.H + 1:]).T
        return c

    def from_complex(self, c):
        """The real unknowns from c_k = a_k − i b_k, shape (H'+1, N); harmonics beyond H are dropped."""
        c = np.asarray(c, complex)
        X = np.zeros((self.N, self.M))
        n = min(c.shape[0] - 1, self.H)
        X[:, 0] = c[0].real
        X[:, 1:n + 1] = c[1:n + 1].real.T
        X[:, self.H + 1:self.H + 1 + n] = -c[1:n + 1].imag.T
        return X.ravel()

    # ------------------------------------------------------------------ the linear part
    def _L(self, Omega):
        """Complex L_k, k = 1 … H, shape (H, N, N), and the derivative dL_k/dΩ."""
        w = Omega / self.period
        k = np.arange(1, self.H + 1)
        L, dQ = self.model._dynamic(1j * k * w, True)     # Q(ikw), Q'(ikw)
        return L, dQ * (1j * k / self.period)[:, None, None]                    # dL/dΩ = Q'(ikw)·ik/ν

    def _real(self, L, diag0=None):
        """The real (N·M × N·M) matrix of the blocks L_k on the cos/sin layout (and k = 0)."""
        N, M, H = self.N, self.M, self.H
        A, B = L.real, L.imag
        out = np.zeros((N, M, N, M))
        k = np.arange(1, H + 1)
        ia, ib = k, H + k
        # out[j, ia, m, ia] = A[k, j, m] etc.
        out[:, ia, :, ia] = A
        out[:, ia, :, ib] = B
        out[:, ib, :, ia] = -B
        out[:, ib, :, ib] = A
        if diag0 is not None:
            out[:, 0, :, 0] = diag0
        return out.reshape(N * M, N * M)

    def _linear(self, Omega):
        key = float(Omega)
        hit = self._cache.get(key)
        if hit is None:
            L, dL = self._L(key)
            hit = (self._real(L, np.asarray(self.model.stiffness)), self._real(dL, np.zeros((self.N, self.N))))
            if len(self._cache) > 16:
                self._cache.clear()
            self._cache[key] = hit
        return hit

    def linear_matrix(self, Omega):
        """The real matrix of the linear part at Ω."""
        return self._linear(Omega)[0]

    def dlinear_dOmega(self, Omega):
        """d(linear matrix)/dΩ."""
        return self._linear(Omega)[1]

    # ------------------------------------------------------------------ the cubic part, AFT
    def _psi(self, x):
        return self.E @ np.asarray(x).reshape(self.N, self.M).T          # (n_t, N)

    def nonlinear(self, x):
        """Harmonics of the stretching cubic N(ψ) = κ(ψᵀBψ)Bψ (ψ_j Σ_m K_jm ψ_m² on pinned ends),
        flattened like x."""
        return (self.P @ self.model.stretching.force(self._psi(x))).T.ravel()

    def _project(self, Jt):
        """The (size × size) Galerkin projection of a matrix field Jt(θ) of shape (n_t, N, N)."""
        N, M = self.N, self.M
        W = Jt.transpose(1, 2, 0)                                 # (N, N, n_t)
        out = (self.P[None, None] * W[:, :, None, :]) @ self.E   # (N, N, M, M)
        return out.transpose(0, 2, 1, 3).reshape(N * M, N * M)

    def dnonlinear(self, x):
        """Jacobian of :meth:`nonlinear`: the projection of ∂N/∂ψ(θ) on the basis."""
        return self._project(self.tangent_matrix(x))

    def tangent_matrix(self, x):
        """∂N/∂ψ at the time samples, shape (n_t, N, N) (for the stability analysis)."""
        return self._tangent(self._psi(x))

    def _tangent(self, psi):
        return self.model.stretching.tangent(psi)

    @cached_property
    def _args(self):
        """What :func:`fracpipe.hb.compiled.hb_evaluate` takes besides (x, Ω, F̄)."""
        m = self.model
        I, C1, C3 = m._matrices
        st = m.stretching
        # writable float copies: one compiled signature whatever the flags of the model's arrays
        trig = _grid(self.H)[2]
        return (int(self.period), np.array(self.E), np.array(self.P), np.array(trig), np.array(self.fvec),
                np.array(I, float), np.array(m.gyro, float), np.array(C1, float), np.array(C3, float),
                float(m.params.alpha), float(st.kappa), np.array(st.B, float))

    @property
    def _coupling_args(self):
        """What :func:`fracpipe.hb.compiled.hill_coupling` takes besides (x, k): (E, trig, κ, B)."""
        a = self._args
        return a[1], a[3], a[10], a[11]

    def evaluate_all(self, x, Omega, F):
        """(R, ∂R/∂x, ∂R/∂Ω, scale) at once: :meth:`evaluate` with the derivative in Ω
        (:meth:`dlinear_dOmega` times x), for a continuation in Ω."""
        if self.kernel == "numba":
            return compiled.hb_evaluate(np.ascontiguousarray(x, float), float(Omega), float(F), *self._args,
                                        True, True)
        R, J, scale = self.evaluate(x, Omega, F)
        return R, J, self.dlinear_dOmega(Omega) @ x, scale

    def evaluate(self, x, Omega, F, jacobian=True):
        """(R, ∂R/∂x or None, scale) at once, sharing the work: the residual, its Jacobian and the
        size of its terms (for the scaled residual ‖R‖∞/scale)."""
        if self.kernel == "numba":
            R, J, _, scale = compiled.hb_evaluate(np.ascontiguousarray(x, float), float(Omega), float(F),
                                                  *self._args, bool(jacobian), False)
            return R, (J if jacobian else None), scale
        Lm = self.linear_matrix(Omega)
        psi = self._psi(x)
        nl = (self.P @ self.model.stretching.force(psi)).T.ravel()
        Lx = Lm @ x
        fv = F * self.fvec.ravel()
        R = Lx + nl - fv
        scale = max(float(np.max(np.abs(Lx))), float(np.max(np.abs(fv))), float(np.max(np.abs(nl))), 1e-300)
        J = Lm + self._project(self._tangent(psi)) if jacobian else None
        return R, J, scale

    # ------------------------------------------------------------------ the residual
    def residual(self, x, Omega, F):
        """R(x) = L(Ω) x + N(x) − F̄ f."""
        return self.linear_matrix(Omega) @ x + self.nonlinear(x) - F * self.fvec.ravel()

    def jacobian(self, x, Omega):
        """∂R/∂x."""
        return self.linear_matrix(Omega) + self.dnonlinear(x)

    def scale(self, x, Omega, F):
        """The size of the terms of R, to scale its norm."""
        return self.evaluate(x, Omega, F, jacobian=False)[2]

    def linear_solution(self, Omega, F):
        """The response of the linearised system (χ = 0), exact on every mode."""
        return np.linalg.solve(self.linear_matrix(Omega), F * self.fvec.ravel())

    def resized(self, H):
        """The same system with H harmonics (see :meth:`pad`)."""
        return HBSystem(self.model, self.period, int(H), self.kernel)

    def pad(self, x, other: "HBSystem"):
        """The unknowns x of this system expressed in ``other`` (harmonics added as zeros, or dropped)."""
        return other.from_complex(self.complex_harmonics(x))
