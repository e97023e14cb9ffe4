r"""Time integration of the N-mode Galerkin ODEs with the Caputo derivative: the ground truth.

One entry point, :func:`integrate` (importable as ``fracpipe.integrate``), with a method table
resolved once, in the manner of :func:`scipy.integrate.solve_ivp`:

=========  ==========================================================  ======
method     scheme                                                      cost
=========  ==========================================================  ======
``"cq"``   trapezoidal stepping, BDF2 convolution quadrature with       O(N)
           starting weights, sum-of-exponentials memory (second
           order; the default)
``"gl"``   central differences, full Grünwald–Letnikov history (the     O(N²)
           independent reference)
=========  ==========================================================  ======

Both integrate

.. math:: \ddot\psi + G\dot\psi + C_1\psi + \psi\odot(K\psi^{\odot2})
          + C_3\,{}^C_0D^\alpha\psi = \bar F\,\varepsilon\phi(\xi_0)\cos\Omega\tau

for a batch of (F̄, Ω) at once, the Caputo derivative taken from τ = 0 (the past at rest at
ψ(0)); with ``history=(w, c)`` (``"cq"``) the past is the periodic motion Re Σ_k c_k e^{ikwτ}
instead, the Liouville–Weyl start on which a harmonic-balance state is periodic
(:func:`~fracpipe.simulate.cq.periodic_history`).  :func:`steady_response` and :func:`sweep` (in
:mod:`~fracpipe.simulate.steady`) measure steady harmonics from such runs.

Modules: ``integrator`` (:func:`integrate`, the method table :data:`METHODS` of
:class:`Method` rows: stepper, step limit, options, memory estimate), ``cq`` (the fast
integrator and its weights), ``gl`` (the reference), ``steady`` (steady states and sweeps).
"""
from __future__ import annotations

from .integrator import (MAX_OMEGA_H, METHODS, IntegrationError, IntegrationResult, Method, check_run, integrate,
                         omega_max)
from .steady import SteadyState, harmonic, steady_response, sweep

__all__ = ["integrate", "check_run", "IntegrationResult", "IntegrationError", "METHODS", "Method", "steady_response",
           "sweep", "harmonic", "SteadyState", "omega_max", "MAX_OMEGA_H"]
