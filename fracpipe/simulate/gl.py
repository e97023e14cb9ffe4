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


def step_gl(model: Model, n_steps, h, F, Omega, y0, v0):
    """``n_steps`` steps of size ``h`` for the batch (F, Ω, y0, v0) (arrays of shape (B,), (B, N)).

    Returns (Y, v_end, bad): Y of shape (n_steps + 1, B, N), the final velocity, and the
    first step whose state is not finite (−1 if none; the run stops there).
    """
    B, N = y0.shape
    alpha = model.params.alpha
    w = gl_weights(alpha, n_steps + 2) * h ** (-alpha)
    C1, c3, G = np.asarray(model.stiffness), np.asarray(model.c3), np.asarray(model.gyro)
    fshape = np.asarray(model.force_shape)
    I = np.eye(N)
    Ainv = np.linalg.inv(I + 0.5 * h * G)
    Bm = I - 0.5 * h * G
    t = h * np.arange(n_steps + 1)
    Y = np.empty((n_steps + 1, B, N))
    Y[0] = y0
    dev = np.empty((n_steps + 1, B, N))  # ψ − ψ0, the Caputo history
    dev[0] = 0.0

    def rhs(n, yn, Dn):
        force = (F * np.cos(Omega * t[n]))[:, None] * fshape
        return force - yn @ C1.T - model.cubic_force(yn) - c3 * Dn

    D_prev = np.zeros((B, N))
    y_prev = y0 - h * v0 + 0.5 * h * h * (rhs(0, y0, D_prev) - v0 @ G.T)
    half_alpha = 0.5 * alpha
    for n in range(n_steps):
        yn = Y[n]
        if n == 0:
            Dn = gl = np.zeros((B, N))
        else:
            gl = np.tensordot(w[: n + 1], dev[n::-1], axes=(0, 0))
            Dn = gl + half_alpha * (gl - D_prev)
        D_prev = gl
        with np.errstate(over="ignore", invalid="ignore"):
            y_next = (h * h * rhs(n, yn, Dn) + 2.0 * yn - y_prev @ Bm.T) @ Ainv.T
        if not np.all(np.isfinite(y_next)):
            return Y[: n + 1], np.full((B, N), np.nan), n + 1
        y_prev = yn
        Y[n + 1] = y_next
        dev[n + 1] = y_next - y0
    v_end = (3 * Y[-1] - 4 * Y[-2] + Y[-3]) / (2 * h) if n_steps >= 2 else v0
    return Y, v_end, -1
