"""An independent reference for Floquet multipliers at alpha = 1 (the system is then an ODE):
the monodromy matrix of the variational equations, integrated in time over the state's period
with scipy, without any part of Hill's method.  Shared by tests/test_hb.py and test_floquet.py."""
import numpy as np
from scipy.integrate import solve_ivp


def monodromy_multipliers(state):
    """(complex Floquet multipliers, period T) of an alpha = 1 periodic state."""
    model = state.model
    c1, c3, G, K, f = (np.asarray(model.c1), np.asarray(model.c3), np.asarray(model.gyro),
                       np.asarray(model.cubic), np.asarray(model.force_shape))
    N, W, F = model.n_modes, state.Omega, state.F
    T = 2 * np.pi * state.period / W

    def rhs(t, z):
        q, v, Phi = z[:N], z[N:2 * N], z[2 * N:].reshape(2 * N, 2 * N)
        acc = F * f * np.cos(W * t) - c1 * q - c3 * v - G @ v - q * (K @ q**2)
        Jn = np.diag(K @ q**2) + 2 * q[:, None] * K * q[None, :]        # d(q_j sum_m K_jm q_m^2)/dq
        A = np.block([[np.zeros((N, N)), np.eye(N)], [-np.diag(c1) - Jn, -np.diag(c3) - G]])
        return np.r_[v, acc, (A @ Phi).ravel()]

    y0, v0 = state.initial_state()
    r = solve_ivp(rhs, (0, T), np.r_[y0, v0, np.eye(2 * N).ravel()], method="DOP853", rtol=1e-11, atol=1e-13)
    return np.linalg.eigvals(r.y[2 * N:, -1].reshape(2 * N, 2 * N)), T
