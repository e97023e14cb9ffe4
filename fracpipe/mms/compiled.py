r"""Compiled kernels (numba) of the multiple scales, where the NumPy code spends its time crossing
into NumPy for arrays of a few numbers, point after point of a parameter sweep:

* :func:`hard_newton` — Newton's method on the hard-excitation harmonic Q P + C(P) = c f0
  (:func:`fracpipe.mms.modal.hard_harmonic`; ``kernel="numpy"`` there is the reference), and
  :func:`hard_solve`, the same from the linear solution in one call;
* :func:`secondary_terms` — the three projected terms of the secondary resonances at every
  member (:func:`fracpipe.mms.modal.secondary_terms`; ``kernel="numpy"`` there is the reference);
* :func:`polish` — Newton steps on polynomials from their roots (``slowflow._polish``), the same
  Horner recurrences in the same order, so bit for bit the NumPy result.

The linear algebra and the compiler settings are those of :mod:`fracpipe.hb.compiled`.
"""
from __future__ import annotations

import math

import numpy as np

from ..hb.compiled import _dense_solve, _jit, _lu, _lu_solve

__all__ = ["hard_newton", "hard_solve", "polish", "secondary_terms"]


@_jit
def _hard_terms(z, kappa, B, K, separable, C, A, Bm, want):
    """The stretching cubic's e^{iωτ} harmonic C(z) (``Stretching.harmonic``) and, if ``want``,
    its Wirtinger derivatives A = ∂C/∂z, Bm = ∂C/∂z̄ (``Stretching.harmonic_derivatives``), in
    place; the separable form K_jm on pinned ends, κ(ψᵀBψ)Bψ otherwise."""
    N = z.size
    if separable:
        for j in range(N):
            a2 = 0.0
            z2 = 0j
            for m in range(N):
                a2 += K[j, m] * (z[m].real ** 2 + z[m].imag ** 2)
                z2 += K[j, m] * (z[m] * z[m])
            C[j] = 2.0 * z[j] * a2 + z[j].conjugate() * z2
            if want:
                for k in range(N):
                    A[j, k] = 2.0 * z[j] * K[j, k] * z[k].conjugate() + 2.0 * z[j].conjugate() * K[j, k] * z[k]
                    Bm[j, k] = 2.0 * z[j] * K[j, k] * z[k]
                A[j, j] += 2.0 * a2
                Bm[j, j] += z2
        return
    Bz = np.empty(N, np.complex128)
    for j in range(N):
        acc = 0j
        for i in range(N):
            acc += z[i] * B[i, j]
        Bz[j] = acc
    s1 = 0j
    s2 = 0j
    for j in range(N):
        s1 += z[j].conjugate() * Bz[j]
        s2 += z[j] * Bz[j]
    for j in range(N):
        C[j] = kappa * (2.0 * s1 * Bz[j] + s2 * Bz[j].conjugate())
        if want:
            for k in range(N):
                A[j, k] = kappa * (2.0 * (Bz[j] * Bz[k].conjugate() + Bz[j].conjugate() * Bz[k])
                                   + 2.0 * s1 * B[j, k])
                Bm[j, k] = kappa * (2.0 * Bz[j] * Bz[k] + s2 * B[j, k])


@_jit
def hard_newton(Q, P, c, f0, kappa, B, K, separable, fixed_force, mode, tol, maxiter):
    """Newton's method on the hard-excitation harmonic Q P + C(P) = c f0 of every member
    (``fracpipe.mms.modal._newton``, the NumPy reference): at a fixed force c, or at a fixed
    P_mode (c unknown); the same iterations, member after member.

    Returns (P, c, converged, scaled residual, ok): ``ok`` False if a Jacobian was exactly
    singular (the caller then takes the NumPy path, whose least squares handles it)."""
    nb_, N = P.shape
    P = P.copy()
    c = c.copy()
    fmax = 0.0
    for i in range(N):
        fmax = max(fmax, abs(f0[i]))
    conv = np.zeros(nb_, np.bool_)
    res = np.full(nb_, np.inf)
    z = np.empty(N, np.complex128)
    r = np.empty(N, np.complex128)
    C = np.empty(N, np.complex128)
    A = np.empty((N, N), np.complex128)
    Bm = np.empty((N, N), np.complex128)
    J = np.empty((2 * N, 2 * N))
    rhs = np.empty(2 * N)
    for b in range(nb_):
        for i in range(N):
            z[i] = P[b, i]
        cb = c[b]
        sc = 0.0
        for i in range(N):
            acc = 0j
            for j in range(N):
                acc += Q[b, i, j] * z[j]
            sc = max(sc, abs(acc))
        sc = max(sc, abs(cb) * fmax)
        for it in range(maxiter + 1):
            _hard_terms(z, kappa, B, K, separable, C, A, Bm, bool(False))
            worst = 0.0
            for i in range(N):
                acc = 0j
                for j in range(N):
                    acc += Q[b, i, j] * z[j]
                r[i] = acc + C[i] - cb * f0[i]
                worst = max(worst, abs(r[i]))
            sc = max(sc, max(abs(cb) * fmax, 1e-300))
            res[b] = worst / sc
            if res[b] <= tol:
                conv[b] = True
                break
            if it == maxiter:
                break
            _hard_terms(z, kappa, B, K, separable, C, A, Bm, bool(True))
            for i in range(N):
                for j in range(N):
                    m1 = Q[b, i, j] + A[i, j] + Bm[i, j]
                    m2 = Q[b, i, j] + A[i, j] - Bm[i, j]
                    J[i, j] = m1.real
                    J[i, N + j] = -m2.imag
                    J[N + i, j] = m1.imag
                    J[N + i, N + j] = m2.real
                rhs[i] = -r[i].real
                rhs[N + i] = -r[i].imag
            if not fixed_force:     # the columns of Re P_mode, Im P_mode become those of Re c, Im c
                for i in range(2 * N):
                    J[i, mode] = 0.0
                    J[i, N + mode] = 0.0
                for i in range(N):
                    J[i, mode] = -f0[i]
                    J[N + i, N + mode] = -f0[i]
            if not _dense_solve(J, rhs):
                return P, c, conv, res, False
            if not fixed_force:
                cb = cb + rhs[mode] + 1j * rhs[N + mode]
                rhs[mode] = 0.0
                rhs[N + mode] = 0.0
            finite = math.isfinite(cb.real) and math.isfinite(cb.imag)
            for i in range(N):
                z[i] = z[i] + rhs[i] + 1j * rhs[N + i]
                finite = finite and math.isfinite(z[i].real) and math.isfinite(z[i].imag)
            if not finite:          # dropped: P = 0, residual inf, c as it was
                for i in range(N):
                    P[b, i] = 0.0
                res[b] = np.inf
                break
            for i in range(N):
                P[b, i] = z[i]
            c[b] = cb
    return P, c, conv, res, True


@_jit
def hard_solve(Q, f0, amp, kappa, B, K, separable, fixed_force, mode, tol, maxiter):
    """:func:`hard_newton` from the linear solution P = c Q⁻¹f0 of every member (c = ``amp`` at a
    fixed force; P_mode = ``amp`` otherwise: ``fracpipe.mms.modal._linear``, there by LAPACK),
    in one call.  Returns what :func:`hard_newton` does; ``ok`` False also when a Q is exactly
    singular (the caller then takes the NumPy path)."""
    nb_, N = Q.shape[0], Q.shape[1]
    P = np.empty((nb_, N), np.complex128)
    c = np.empty(nb_, np.complex128)
    A = np.empty((N, N), np.complex128)
    X = np.empty((N, 1), np.complex128)
    piv = np.empty(N, np.int64)
    for b in range(nb_):
        for i in range(N):
            for j in range(N):
                A[i, j] = Q[b, i, j]
            X[i, 0] = f0[i]
        if not _lu(A, piv):
            return P, c, np.zeros(nb_, np.bool_), np.full(nb_, np.inf), False
        _lu_solve(A, piv, X)
        cb = amp[b] + 0j if fixed_force else amp[b] / X[mode, 0]
        for i in range(N):
            P[b, i] = cb * X[i, 0]
        c[b] = cb
    return hard_newton(Q, P, c, f0, kappa, B, K, separable, fixed_force, mode, tol, maxiter)


@_jit
def _bilinear(x, y, B):
    """xᵀBy for complex vectors (no conjugation)."""
    acc = 0j
    for i in range(x.size):
        row = 0j
        for j in range(x.size):
            row += B[i, j] * y[j]
        acc += x[i] * row
    return acc


@_jit
def _trilinear(x, y, w, kappa, B, out):
    """T(x, y, w) = κ/3[(xᵀBy)Bw + (yᵀBw)Bx + (xᵀBw)By] (``Stretching.trilinear``), into ``out``."""
    N = x.size
    xy, yw, xw = _bilinear(x, y, B), _bilinear(y, w, B), _bilinear(x, w, B)
    for j in range(N):
        bx = 0j
        by = 0j
        bw = 0j
        for i in range(N):
            bx += x[i] * B[i, j]
            by += y[i] * B[i, j]
            bw += w[i] * B[i, j]
        out[j] = (kappa / 3.0) * (xy * bw + yw * bx + xw * by)


@_jit
def secondary_terms(phi, P, kappa, B, K, separable):
    """(x, s, u) of every row of P (``fracpipe.mms.modal.secondary_terms``, the NumPy reference):
    φᴴ6T(φ, P, P̄), φᴴT(P, P, P) and φᴴ3T(φ̄, φ̄, P); the separable form K_jm on pinned ends."""
    nb_, N = P.shape
    x = np.empty(nb_, np.complex128)
    s = np.empty(nb_, np.complex128)
    u = np.empty(nb_, np.complex128)
    pc = np.conj(phi)
    X = np.empty(N, np.complex128)
    S = np.empty(N, np.complex128)
    U = np.empty(N, np.complex128)
    t = np.empty(N, np.complex128)
    for b in range(nb_):
        p = P[b]
        if separable:
            for j in range(N):
                a2 = 0j
                fp = 0j
                fq = 0j
                p2 = 0j
                c2 = 0j
                cp = 0j
                for m in range(N):
                    k = K[j, m]
                    a2 += k * (abs(p[m]) ** 2)
                    fp += k * (phi[m] * p[m].conjugate())
                    fq += k * (phi[m] * p[m])
                    p2 += k * (p[m] * p[m])
                    c2 += k * (pc[m] * pc[m])
                    cp += k * (pc[m] * p[m])
                X[j] = 2 * phi[j] * a2 + 2 * p[j] * fp + 2 * p[j].conjugate() * fq
                S[j] = p[j] * p2
                U[j] = p[j] * c2 + 2 * pc[j] * cp
        else:
            q = np.conj(p)
            _trilinear(phi, p, q, kappa, B, t)
            for j in range(N):
                X[j] = 6.0 * t[j]
            _trilinear(p, p, p, kappa, B, S)
            _trilinear(pc, pc, p, kappa, B, t)
            for j in range(N):
                U[j] = 3.0 * t[j]
        xb = 0j
        sb = 0j
        ub = 0j
        for j in range(N):
            xb += X[j] * pc[j]
            sb += S[j] * pc[j]
            ub += U[j] * pc[j]
        x[b], s[b], u[b] = xb, sb, ub
    return x, s, u


@_jit
def polish(c, x, steps):
    """``steps`` Newton steps on the polynomials with coefficients ``c`` (rows, highest first) from
    the roots ``x`` (rows); a step that is not finite (a NaN root, a zero derivative) is not taken."""
    M, R = x.shape
    nc = c.shape[1]
    x = x.copy()
    for _ in range(steps):
        for m in range(M):
            for q in range(R):
                xv = x[m, q]
                pv = 0.0
                dp = 0.0
                for i in range(nc):
                    dp = dp * xv + pv
                    pv = pv * xv + c[m, i]
                step = pv / dp if dp != 0 else 0.0
                if math.isfinite(step):
                    x[m, q] = xv - step
    return x
