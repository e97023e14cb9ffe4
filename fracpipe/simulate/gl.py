r"""The reference integrator: central differences and a full Grünwald–Letnikov history.

Simple, independent of the multiple-scales algebra and of the fast integrator, and O(N²)
in the number of steps.  It integrates

.. math:: \ddot\psi + G\dot\psi + C_1\psi + \psi\odot(K\psi^{\odot2})
          + C_3\,{}^C_0D^\alpha\psi = \bar F\,\varepsilon\phi(\xi_0)\cos\Omega\tau

from given ψ(0), ψ̇(0):

* ψ̈ and ψ̇ by central differences (second order, explicit except for the constant
  gyroscopic matrix, which is solved for once); stable for ω_max h < 2;
* the Caputo derivative by Grünwald–Letnikov weights applied to ψ − ψ(0),
  ``GL_n = h^{-α} Σ_k w_k (ψ_{n−k} − ψ_0)``, a second-order approximation at the shifted
  time t_n − αh/2; the shift is removed by ``D_n ≈ GL_n + (α/2)(GL_n − GL_{n−1})``, second
  order at t_n for smooth solutions (for α = 1 this is exactly the BDF2 derivative).

Use it through :func:`fracpipe.simulate.integrate` with ``method="gl"``.
"""
from __future__ import annotations

import numpy as np

from ..model.galerkin import Model

__all__ = ["gl_weights", "step_gl"]


def gl_weights(alpha, n):
    """Grünwald–Letnikov weights w_k = (−1)^k C(α, k), k = 0 … n−1."""
    w = np.empty(n)
    w[0] = 1.0
    k = np.arange(1, n)
    w[1:] = np.cumprod(1.0 - (alpha + 1.0) / k)
    return w


def _gl_steps(n_steps, h, w, half_alpha, C1, c3, Bs, kap, fsh, F, Om, Ainv, Bm, Y, dev, y_prev):
    """The explicit steps of :func:`step_gl` (compiled): returns the first step whose state is
    not finite (−1 if none).  The history sum runs in four interleaved partial sums."""
    B, N = Y.shape[1], Y.shape[2]
    D_prev = np.zeros((B, N))
    gl = np.zeros(N)
    Dn = np.zeros(N)
    q = np.empty(N)
    Bp = np.empty(N)
    for n in range(n_steps):
        tn = n * h
        for b in range(B):
            for j in range(N):
                if n == 0:
                    gl[j] = 0.0
                    Dn[j] = 0.0
                else:
                    s0 = s1 = s2 = s3 = 0.0
                    k = 0
                    while k + 3 <= n:
                        s0 += w[k] * dev[b, j, n - k]
                        s1 += w[k + 1] * dev[b, j, n - k - 1]
                        s2 += w[k + 2] * dev[b, j, n - k - 2]
                        s3 += w[k + 3] * dev[b, j, n - k - 3]
                        k += 4
                    while k <= n:
                        s0 += w[k] * dev[b, j, n - k]
                        k += 1
                    g = (s0 + s1) + (s2 + s3)
                    gl[j] = g
                    Dn[j] = g + half_alpha * (g - D_prev[b, j])
            ss = 0.0
            for j in range(N):
                acc = 0.0
                for m in range(N):
                    acc += Bs[j, m] * Y[n, b, m]
                Bp[j] = acc
                ss += Y[n, b, j] * acc
            f = F[b] * np.cos(Om[b] * tn)
            for j in range(N):
                cy = 0.0
                by = 0.0
                for m in range(N):
                    cy += C1[j, m] * Y[n, b, m]
                    by += Bm[j, m] * y_prev[b, m]
                rhs = f * fsh[j] - cy - kap * ss * Bp[j] - c3[j] * Dn[j]
                q[j] = h * h * rhs + 2.0 * Y[n, b, j] - by
            finite = True
            for j in range(N):
                acc = 0.0
                for m in range(N):
                    acc += Ainv[j, m] * q[m]
                if not np.isfinite(acc):
                    finite = False
                Y[n + 1, b, j] = acc
                dev[b, j, n + 1] = acc - Y[0, b, j]
                D_prev[b, j] = gl[j]
            for j in range(N):
                y_prev[b, j] = Y[n, b, j]
            if not finite:
                return n + 1
    return -1


_compiled = []


def _kernel():
    """:func:`_gl_steps`, compiled once per process (numba, cached on disk)."""
    if not _compiled:
        from .cq import _jit
        _compiled.append(_jit(_gl_steps))
    return _compiled[0]


def step_gl(model: Model, n_steps, h, F, Omega, y0, v0):
    """``n_steps`` steps of size ``h`` for the batch (F, Ω, y0, v0) (arrays of shape (B,), (B, N)).

    The steps run in compiled code (:func:`_gl_steps`; the first call compiles it, cached on
    disk).

    Returns (Y, v_end, bad): Y of shape (n_steps + 1, B, N), the final velocity, and the
    first step whose state is not finite (−1 if none; the run stops there).
    """
    B, N = y0.shape
    alpha = model.params.alpha
    w = gl_weights(alpha, n_steps + 2) * h ** (-alpha)
    C1, c3, G = (np.ascontiguousarray(a, dtype=float) for a in (model.stiffness, model.c3, model.gyro))
    fshape = np.ascontiguousarray(model.force_shape, dtype=float)
    I = np.eye(N)
    Ainv = np.linalg.inv(I + 0.5 * h * G)
    Bm = I - 0.5 * h * G
    F, Omega = np.ascontiguousarray(F, float), np.ascontiguousarray(Omega, float)
    Y = np.empty((n_steps + 1, B, N))
    Y[0] = y0
    dev = np.empty((B, N, n_steps + 1))  # ψ − ψ0, the Caputo history (contiguous in time)
    dev[:, :, 0] = 0.0
    a0 = F[:, None] * fshape - y0 @ C1.T - model.cubic_force(y0) - v0 @ G.T
    y_prev = np.ascontiguousarray(y0 - h * v0 + 0.5 * h * h * a0)
    Bs = np.ascontiguousarray(model.stretching.B, dtype=float)
    with np.errstate(over="ignore", invalid="ignore"):
        bad = _kernel()(n_steps, h, w, 0.5 * alpha, C1, c3, Bs, float(model.stretching.kappa), fshape,
                        F, Omega, Ainv, Bm, Y, dev, y_prev)
    if bad >= 0:
        return Y[:bad], np.full((B, N), np.nan), bad
    v_end = (3 * Y[-1] - 4 * Y[-2] + Y[-3]) / (2 * h) if n_steps >= 2 else v0
    return Y, v_end, -1
