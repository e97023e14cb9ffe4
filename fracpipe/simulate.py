r"""Direct time integration of the Galerkin ODEs with the Caputo derivative.

This is the *reference* integrator: simple, independent of the multiple-scales
algebra, and O(N²) in the number of steps (a full Grünwald–Letnikov history).
It integrates

.. math:: \ddot\psi + G\dot\psi + C_1\psi + \psi\odot(K\psi^{\odot2})
          + C_3\,{}^C_0D^\alpha\psi = \bar F\,\varepsilon\phi(\xi_0)\cos\Omega\tau

from given ψ(0), ψ̇(0).  Discretisation:

* ψ̈ and ψ̇ by central differences (second order, explicit except for the
  constant gyroscopic matrix, which is solved for once);
* the Caputo derivative by Grünwald–Letnikov weights applied to ψ − ψ(0),
  ``GL_n = h^{-α} Σ_k w_k (ψ_{n−k} − ψ_0)``, which is a second-order
  approximation at the shifted time t_n − αh/2; the shift is removed by
  ``D_n ≈ GL_n + (α/2)(GL_n − GL_{n−1})``, second order at t_n for smooth
  solutions (for α = 1 this is exactly the BDF2 derivative).

The fast, second-order convolution-quadrature integrator is :func:`integrate_cq`;
:func:`integrate` stays as the independent O(N²) reference.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .galerkin import Model

__all__ = ["gl_weights", "Solution", "integrate", "integrate_cq", "harmonic", "SteadyState", "steady_response", "sweep"]


def gl_weights(alpha, n):
    """Grünwald–Letnikov weights w_k = (−1)^k C(α, k), k = 0 … n−1."""
    w = np.empty(n)
    w[0] = 1.0
    k = np.arange(1, n)
    w[1:] = np.cumprod(1.0 - (alpha + 1.0) / k)
    return w


@dataclass(frozen=True)
class Solution:
    """Result of :func:`integrate`.

    Attributes
    ----------
    t : ndarray, shape (n_steps + 1,)
    y : ndarray, shape (n_steps + 1, B, N)
        Modal coordinates ψ_j for each batch member.
    v : ndarray, shape (B, N)
        Velocity at the final time (for continuation).
    """

    t: np.ndarray
    y: np.ndarray
    v: np.ndarray


def integrate(model: Model, t_end, dt, *, F=0.0, Omega=0.0, y0=None, v0=None) -> Solution:
    """Integrate the N-mode Galerkin system from τ = 0 to ``t_end``.

    Parameters
    ----------
    model : Model
        Galerkin model (coefficients as in Eqs. (15)–(22)).
    t_end : float
        Final time.
    dt : float
        Step size h (take ω_max h ≲ 0.2 for accuracy; stability needs ω_max h < 2).
    F : float or array_like, shape (B,)
        Force amplitude(s) F̄; a batch is formed by broadcasting F and Omega.
    Omega : float or array_like, shape (B,)
        Forcing frequency (frequencies) Ω.
    y0, v0 : array_like, shape (N,) or (B, N), optional
        Initial displacement and velocity (default: rest).

    Returns
    -------
    Solution
    """
    if not (np.isfinite(t_end) and np.isfinite(dt) and dt > 0 and t_end > 0):
        raise ValueError(f"t_end={t_end!r} and dt={dt!r} must be finite and positive")
    F, Omega = np.broadcast_arrays(np.atleast_1d(np.asarray(F, float)), np.atleast_1d(np.asarray(Omega, float)))
    B, N = F.size, model.n_modes
    h = float(dt)
    n_steps = int(round(t_end / h))
    y0 = np.broadcast_to(np.zeros(N) if y0 is None else np.asarray(y0, float), (B, N)).copy()
    v0 = np.broadcast_to(np.zeros(N) if v0 is None else np.asarray(v0, float), (B, N)).copy()
    alpha = model.params.alpha
    w = gl_weights(alpha, n_steps + 2) * h ** (-alpha)
    c1, c3, G = np.asarray(model.c1), np.asarray(model.c3), np.asarray(model.gyro)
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
        return force - c1 * yn - model.cubic_force(yn) - c3 * Dn

    D_prev = np.zeros((B, N))
    r0 = rhs(0, y0, D_prev)
    y_prev = y0 - h * v0 + 0.5 * h * h * (r0 - v0 @ G.T)
    half_alpha = 0.5 * alpha
    for n in range(n_steps):
        yn = Y[n]
        if n == 0:
            Dn = np.zeros((B, N))
            gl = Dn
        else:
            gl = np.tensordot(w[: n + 1], dev[n::-1], axes=(0, 0))
            Dn = gl + half_alpha * (gl - D_prev)
        D_prev = gl
        r = rhs(n, yn, Dn)
        y_next = (h * h * r + 2.0 * yn - y_prev @ Bm.T) @ Ainv.T
        y_prev = yn
        Y[n + 1] = y_next
        dev[n + 1] = y_next - y0
    # final velocity by a one-sided second-order difference
    v_end = (3 * Y[-1] - 4 * Y[-2] + Y[-3]) / (2 * h) if n_steps >= 2 else v0
    return Solution(t=t, y=Y, v=v_end)


def harmonic(t, y, frequency):
    """Complex amplitude c of the component Re(c e^{iΩt}) over the samples given.

    The samples must span whole periods of ``frequency`` on a uniform grid
    (then the rectangle rule is exact for the harmonics of Ω).

    Returns
    -------
    ndarray of complex, shape y.shape[1:]
        ``abs(c)`` is the amplitude, ``angle(c)`` the phase.
    """
    y = np.asarray(y)
    e = np.exp(-1j * float(frequency) * np.asarray(t, dtype=float))
    return 2.0 * np.mean(y * e.reshape((-1,) + (1,) * (y.ndim - 1)), axis=0)


@dataclass(frozen=True)
class SteadyState:
    """Steady-state harmonic content measured from a simulation.

    Attributes
    ----------
    amplitude : ndarray, shape (B, N)
        Modulus of the measured harmonic (``order``·Ω) of each mode.
    phase : ndarray, shape (B, N)
    drift : ndarray, shape (B, N)
        Relative change of the amplitude between the last two measurement
        windows: an estimate of how settled the response is.
    y, v : ndarray, shape (B, N)
        Final state, to continue a sweep from.
    """

    amplitude: np.ndarray
    phase: np.ndarray
    drift: np.ndarray
    y: np.ndarray
    v: np.ndarray


def steady_response(model: Model, F, Omega, *, settle_periods=300, measure_periods=20,
                    steps_per_period=128, order=1.0, y0=None, v0=None, method="gl") -> SteadyState:
    """Integrate to steady state and measure the ``order``·Ω harmonic.

    The step is Ω-periodic (``steps_per_period`` per forcing period) so each
    measurement window covers whole periods.  Only scalar Ω is accepted here
    (the step depends on it); F may be a batch.

    Memory transients of the Caputo derivative decay algebraically (like
    τ^{−α} times the history mismatch), not exponentially, so ``drift`` should
    be inspected rather than trusted to vanish after a few damping times.

    ``method``: ``"gl"`` (the O(N²) reference, :func:`integrate`) or ``"cq"`` (the
    fast second-order integrator, :func:`integrate_cq`).
    """
    Omega = float(Omega)
    if not Omega > 0:
        raise ValueError(f"Omega={Omega!r} must be positive")
    T = 2 * np.pi / Omega
    h = T / steps_per_period
    total = settle_periods + 2 * measure_periods
    if method not in ("gl", "cq"):
        raise ValueError(f"method={method!r} is not valid: 'gl' or 'cq'")
    run = integrate if method == "gl" else integrate_cq
    sol = run(model, total * T, h, F=F, Omega=Omega, y0=y0, v0=v0)
    m = measure_periods * steps_per_period
    last = slice(-m - 1, -1)
    prev = slice(-2 * m - 1, -m - 1)
    c_last = harmonic(sol.t[last], sol.y[last], order * Omega)
    c_prev = harmonic(sol.t[prev], sol.y[prev], order * Omega)
    amp = np.abs(c_last)
    with np.errstate(divide="ignore", invalid="ignore"):
        drift = np.abs(amp - np.abs(c_prev)) / amp
    return SteadyState(amplitude=amp, phase=np.angle(c_last), drift=drift, y=sol.y[-1], v=sol.v)


def integrate_cq(model: Model, t_end, dt, *, F=0.0, Omega=0.0, y0=None, v0=None, b0=64, tol=1e-12,
                 exponents=None, memory="soe") -> Solution:
    r"""Fast second-order integration of the N-mode Galerkin system (same problem as :func:`integrate`).

    * ψ̈, ψ̇: the trapezoidal rule (Newmark average acceleration: no numerical damping
      of the oscillation), implicit, solved by Newton's method at each step;
    * D^α: BDF2 convolution quadrature with starting weights for the non-smooth
      terms t^γ, γ ∈ {1, 2 − α, …} < 2 of ψ − ψ(0) (:mod:`fracpipe.cq`);
    * the memory: lags below ``b0`` summed directly in compiled code, longer lags by a
      sum of exponentials of the exact BDF2 weights (``memory="soe"``, O(N) time, error
      ~1e-13 relative) or added blockwise by FFT convolution (``memory="fft"``,
      O(N log² N), exact up to round-off; kept as a check).

    The first call compiles the stepping kernel (numba, cached on disk).

    Parameters
    ----------
    model, t_end, dt, F, Omega, y0, v0
        As for :func:`integrate`; F and Omega broadcast to a batch.
    b0 : int
        Lags below ``b0`` are summed directly (a power of two, at least 64).
    tol : float
        Newton tolerance (relative to the larger of 1 and the largest modal coordinate).
    exponents : array_like, optional
        Starting-weight exponents (default :func:`fracpipe.cq.starting_exponents`).
    memory : {"soe", "fft"}
        Evaluation of the far memory (see :mod:`fracpipe.cq`).

    Returns
    -------
    Solution
    """
    from . import cq

    if not (np.isfinite(t_end) and np.isfinite(dt) and dt > 0 and t_end > 0):
        raise ValueError(f"t_end={t_end!r} and dt={dt!r} must be finite and positive")
    if b0 < 64 or b0 & (b0 - 1):
        raise ValueError(f"b0={b0} must be a power of two >= 64")
    F, Omega = np.broadcast_arrays(np.atleast_1d(np.asarray(F, float)), np.atleast_1d(np.asarray(Omega, float)))
    F, Omega = np.ascontiguousarray(F), np.ascontiguousarray(Omega)
    B, N = F.size, model.n_modes
    h = float(dt)
    n = int(round(t_end / h))
    alpha = model.params.alpha
    y0 = np.broadcast_to(np.zeros(N) if y0 is None else np.asarray(y0, float), (B, N)).copy()
    v0 = np.broadcast_to(np.zeros(N) if v0 is None else np.asarray(v0, float), (B, N)).copy()
    w = cq.bdf2_weights(alpha, n + 1)
    g = cq.starting_exponents(alpha, kind="oscillator") if exponents is None else np.asarray(exponents, float)
    s = len(g)
    Wst = np.ascontiguousarray(cq.starting_weights(alpha, n + 1, g, w)) if s else np.zeros((n + 1, 0))
    C1 = np.ascontiguousarray(model.c1, dtype=float)
    C3 = np.ascontiguousarray(model.c3, dtype=float)
    K = np.ascontiguousarray(model.cubic, dtype=float)
    G = np.ascontiguousarray(model.gyro, dtype=float)
    fsh = np.ascontiguousarray(model.force_shape, dtype=float)
    a0 = F[:, None] * fsh - v0 @ G.T - C1 * y0 - model.cubic_force(y0)
    Y = np.empty((n + 1, B, N))
    Y[0] = y0
    Y[1:s + 1] = y0
    step = cq._kernel("osc")
    ha = h ** (-alpha)
    hist, use_hist, Sk, ck, ek, gk, far = cq.far_memory(memory, alpha, w, b0, n, (B, N))
    mem = (hist, use_hist, Sk, ck, ek, gk)
    ns = min(s, n)
    # starting block: the first s values enter every step through the starting weights;
    # iterate the first s steps to a fixed point (ns < b0: the far memory is still empty)
    for _ in range(4 if s else 1):
        V, A = v0.copy(), a0.copy()
        step(1, ns + 1, h, ha, w, b0, *mem, Y, V, A, y0, Wst, s, C1, C3, K, G, fsh, F, Omega, tol)
    U = None
    if far is not None:
        U = np.zeros_like(Y)  # psi - psi0, the input of the FFT far memory
        U[: ns + 1] = Y[: ns + 1] - y0
    for lo, hi in cq.blocks(ns + 1, n, b0, far is not None):
        if far is not None and lo % b0 == 0:
            far.update(hist, U, lo)
        step(lo, hi, h, ha, w, b0, *mem, Y, V, A, y0, Wst, s, C1, C3, K, G, fsh, F, Omega, tol)
        if far is not None:
            U[lo:hi] = Y[lo:hi] - y0
    return Solution(t=h * np.arange(n + 1), y=Y, v=V)



def sweep(model: Model, F, Omegas, *, settle_periods=200, measure_periods=10, steps_per_period=128,
          order=1.0, y0=None, v0=None, method="cq"):
    """Steady amplitudes along a sequence of (F, Ω), each run continuing from the previous state.

    Sweep up or down by passing the sequence in that order; a jump shows as a
    discontinuity of the returned amplitudes.  ``F`` and ``Omegas`` broadcast.
    The memory of the Caputo derivative restarts at each point (its history is
    not carried over), so ``settle_periods`` must cover the algebraic transient.

    Returns
    -------
    list of SteadyState
    """
    F, Omegas = np.broadcast_arrays(np.atleast_1d(np.asarray(F, float)), np.atleast_1d(np.asarray(Omegas, float)))
    out = []
    for Fi, Wi in zip(F, Omegas):
        ss = steady_response(model, Fi, Wi, settle_periods=settle_periods, measure_periods=measure_periods,
                             steps_per_period=steps_per_period, order=order, y0=y0, v0=v0, method=method)
        y0, v0 = ss.y[0], ss.v[0]
        out.append(ss)
    return out
