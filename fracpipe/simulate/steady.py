"""Steady states measured from time integrations: harmonics, settled amplitudes, sweeps."""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from .. import checks
from ..model.galerkin import Model

__all__ = ["harmonic", "SteadyState", "steady_response", "sweep"]


def harmonic(t, y, frequency):
    """Complex amplitude c of the component Re(c e^{iΩt}) over the samples given.

    The samples must span whole periods of ``frequency`` on a uniform grid (then the
    rectangle rule is exact for the harmonics of Ω).

    Returns
    -------
    ndarray of complex, shape y.shape[1:]
        ``abs(c)`` is the amplitude, ``angle(c)`` the phase.
    """
    t = checks.real_array(t, "t", ndim=1)
    y = np.asarray(y)
    if y.shape[:1] != t.shape:
        raise ValueError(f"y must have one row per time: {t.size} times, y of shape {y.shape}")
    if not np.all(np.isfinite(y)):
        raise ValueError("y must be finite")
    frequency = checks.real(frequency, "frequency", 0.0)
    e = np.exp(-1j * frequency * t)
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
        Relative change of the amplitude between the last two measurement windows: an
        estimate of how settled the response is.
    y, v : ndarray, shape (B, N)
        Final state, to continue a sweep from.
    success : bool
        Every implicit step converged.
    """

    amplitude: np.ndarray
    phase: np.ndarray
    drift: np.ndarray
    y: np.ndarray
    v: np.ndarray
    success: bool = True


def _check_step(model, Omega, steps_per_period, name):
    """Refuse a forcing period whose steps are too long for the model's fastest mode, naming
    ``name`` (the frequency argument) and the steps per period that would do."""
    from .integrator import MAX_OMEGA_H, omega_max
    w_max = omega_max(model)
    if 2 * np.pi / (Omega * steps_per_period) * w_max > MAX_OMEGA_H:
        raise ValueError(f"{name}={checks.show(Omega)} with steps_per_period={steps_per_period} gives a step "
                         f"too long for the fastest mode (omega_max = {w_max:.4g}): use steps_per_period >= "
                         f"{int(np.ceil(2 * np.pi * w_max / (Omega * MAX_OMEGA_H)))}")


def steady_response(model: Model, F, Omega, *, settle_periods=300, measure_periods=20, steps_per_period=128,
                    order=1.0, y0=None, v0=None, method="cq", **limits) -> SteadyState:
    """Integrate to steady state and measure the ``order``·Ω harmonic.

    The step is Ω-periodic (``steps_per_period`` per forcing period) so each measurement
    window covers whole periods.  Only a scalar Ω > 0 is accepted here (the step depends on
    it); F may be a batch.  ``method`` is that of :func:`fracpipe.simulate.integrate` (the
    default, ``"cq"``, is the fast integrator); ``limits`` (``max_steps``, ``max_memory``)
    are passed on.

    Memory transients of the Caputo derivative decay algebraically (like τ^{−α} times the
    history mismatch), not exponentially, so ``drift`` should be inspected rather than
    trusted to vanish after a few damping times.
    """
    from . import integrate

    Omega = checks.real(Omega, "Omega", 0.0, checks.FLOAT_LIMIT, lo_open=True)
    settle_periods = checks.integer(settle_periods, "settle_periods", 0)
    measure_periods = checks.integer(measure_periods, "measure_periods", 1)
    steps_per_period = checks.integer(steps_per_period, "steps_per_period", 4)
    _check_step(model, Omega, steps_per_period, "Omega")
    order = checks.real(order, "order", 0.0, lo_open=True)
    if abs(order * measure_periods - round(order * measure_periods)) > 1e-9:
        raise ValueError(f"order={checks.show(order)} times measure_periods={measure_periods} must be a whole "
                         "number of cycles of the measured harmonic")
    T = 2 * np.pi / Omega
    h = T / steps_per_period
    total = settle_periods + 2 * measure_periods
    sol = integrate(model, total * T, h, method=method, F=F, Omega=Omega, y0=y0, v0=v0, **limits)
    m = measure_periods * steps_per_period
    last = slice(-m - 1, -1)
    prev = slice(-2 * m - 1, -m - 1)
    c_last = harmonic(sol.t[last], sol.y[last], order * Omega)
    c_prev = harmonic(sol.t[prev], sol.y[prev], order * Omega)
    amp = np.abs(c_last)
    change = np.abs(amp - np.abs(c_prev))
    with np.errstate(divide="ignore", invalid="ignore"):
        drift = np.where(change == 0, 0.0, change / amp)          # a response that stays zero is settled
    return SteadyState(amplitude=amp, phase=np.angle(c_last), drift=drift, y=sol.y[-1], v=sol.v,
                       success=sol.success)


def sweep(model: Model, F, Omegas, *, settle_periods=200, measure_periods=10, steps_per_period=128,
          order=1.0, y0=None, v0=None, method="cq", chain=True, executor=None, **limits):
    """Steady amplitudes along a sequence of (F, Ω).

    With ``chain=True`` (default) each run continues from the previous state: sweep up or
    down by passing the sequence in that order; a jump shows as a discontinuity of the
    returned amplitudes.  The memory of the Caputo derivative restarts at each point (its
    history is not carried over), so ``settle_periods`` must cover the algebraic transient.
    With ``chain=False`` every run starts from (y0, v0) and the runs are independent: they go
    to ``executor`` if given (any ``concurrent.futures.Executor``, see
    :mod:`fracpipe.parallel`), with the same results as serially.  A chained sweep is
    sequential by nature, so ``executor`` with ``chain=True`` is refused.

    Returns
    -------
    list of SteadyState
    """
    from ..parallel import check_executor, map_items
    F = checks.real_array(F, "F", -checks.FLOAT_LIMIT, checks.FLOAT_LIMIT)
    Omegas = checks.real_array(Omegas, "Omegas", 0.0, checks.FLOAT_LIMIT, lo_open=True)
    try:
        F, Omegas = np.broadcast_arrays(np.atleast_1d(F), np.atleast_1d(Omegas))
    except ValueError:
        raise ValueError(f"F (shape {np.shape(F)}) and Omegas (shape {np.shape(Omegas)}) must have one "
                         f"length (or one be a single value)") from None
    if F.ndim != 1:
        raise ValueError(f"F and Omegas must be numbers or 1-D arrays, got shape {F.shape}")
    _check_step(model, float(Omegas.min()), checks.integer(steps_per_period, "steps_per_period", 4), "Omegas")
    check_executor(executor)
    chain = checks.flag(chain, "chain")
    if chain and executor is not None:
        raise ValueError("chain=True continues each run from the previous one, so it cannot run on an executor: "
                         "pass chain=False for independent runs")
    kw = dict(settle_periods=settle_periods, measure_periods=measure_periods, steps_per_period=steps_per_period,
              order=order, method=method, **limits)
    if not chain:
        run = functools.partial(_independent, (model, y0, v0, kw))
        return map_items(run, list(zip(F.tolist(), Omegas.tolist())), executor=executor,
                         label=lambda fw: f"F={fw[0]:.6g}, Omega={fw[1]:.6g}")
    out = []
    for Fi, Wi in zip(F, Omegas):
        ss = steady_response(model, float(Fi), float(Wi), y0=y0, v0=v0, **kw)
        y0, v0 = ss.y[0], ss.v[0]
        out.append(ss)
    return out


def _independent(setup, FW):
    model, y0, v0, kw = setup
    return steady_response(model, FW[0], FW[1], y0=y0, v0=v0, **kw)
