r"""Compiled kernels (numba) of the Floquet analysis on a continuation path: Hill's T(λ), Newton's
method on its eigenpairs, and the integrand and phase of the winding-number certificate.

They compute what :mod:`fracpipe.hb.stability` computes with NumPy, which stays the reference
(``floquet(..., kernel="numpy")``; a test checks that the two agree to 1e-12); they exist because
the problems are small (n = N·K of a few dozen) and the NumPy path spends most of its time
crossing into NumPy, a few dozen times per state.  Every loop here does, entry by entry and in
the same order, the arithmetic of the NumPy expression it replaces:

* :func:`hill_matrices` — T(λ) = Ĵ + blockdiag_k Q(λ + ikw) and T′(λ), with
  Q(s) = s²I + sG + C₁ + s^α C₃ and Q′(s) = 2sI + G + αs^α C₃/s (``Model._dynamic``; s^α on the
  principal branch, |s|^α e^{iαπ/2} on the positive imaginary axis, Eq. (29));
* :func:`refine` — Ruhe's Newton iteration on each eigenpair (``stability._refine``);
* :func:`dlogdet` — tr(T⁻¹T′) − Σ_j 1/(λ − λ_j) at the quadrature nodes (``stability._dlogdet``);
* :func:`phase` — the sign of det T (``numpy.linalg.slogdet``).

The linear algebra is a small LU factorisation with partial pivoting written here (LAPACK
through numba compiles for tens of seconds and costs more than the solve at these sizes).  An
exactly singular T (an exact root on a node) is reported, not raised: Newton's method then
falls back to the NumPy path (which takes least squares there), the certificate's integrand
is then not finite, as on the NumPy path, and the phase is 0, as ``slogdet`` gives.
"""
from __future__ import annotations

import cmath
import math

import numba as nb
import numpy as np

__all__ = ["hill_matrices", "refine", "dlogdet", "phase"]

_jit = nb.njit(cache=True, error_model="numpy")


@_jit
def _power(s, alpha):
    """s^α on the principal branch, |s|^α e^{iαπ/2} on the positive imaginary axis."""
    if s.real == 0.0 and s.imag >= 0.0:
        return abs(s) ** alpha * cmath.exp(0.5j * math.pi * alpha)
    return s ** alpha


@_jit
def _fill(T, dT, lam, k, w, J, I, G, C1, C3, alpha, deriv):
    N = I.shape[0]
    n = J.shape[0]
    for i in range(n):                 # (loops rather than slices: they compile in a fraction of the time)
        for j in range(n):
            T[i, j] = J[i, j]
    for q in range(k.size):
        s = lam + 1j * k[q] * w
        sa = _power(s, alpha)
        o = q * N
        for i in range(N):
            for j in range(N):
                frac = sa * C3[i, j]
                T[o + i, o + j] += s * s * I[i, j] + s * G[i, j] + C1[i, j] + frac
                if deriv:
                    # numba raises on a complex 0/0; NumPy gives nan + nan·i (s = 0, the branch point)
                    q_frac = alpha * frac / s if s != 0 else complex(math.nan, math.nan)
                    dT[o + i, o + j] = 2.0 * s * I[i, j] + G[i, j] + q_frac


@_jit
def _lu(A, piv):
    """LU factorisation of the square ``A`` in place, partial pivoting on |Re| + |Im| (as LAPACK's
    zgetrf); False if a pivot is exactly zero (singular)."""
    n = A.shape[0]
    for j in range(n):
        p = j
        best = abs(A[j, j].real) + abs(A[j, j].imag)
        for i in range(j + 1, n):
            v = abs(A[i, j].real) + abs(A[i, j].imag)
            if v > best:
                best, p = v, i
        piv[j] = p
        if best == 0.0:
            return False
        if p != j:
            for c in range(n):
                A[j, c], A[p, c] = A[p, c], A[j, c]
        inv = 1.0 / A[j, j]
        for i in range(j + 1, n):
            A[i, j] *= inv
            f = A[i, j]
            if f != 0:
                for c in range(j + 1, n):
                    A[i, c] -= f * A[j, c]
    return True


@_jit
def _lu_solve(LU, piv, B):
    """Solve with the factors of :func:`_lu`, the right-hand sides the columns of ``B`` (in place)."""
    n, m = B.shape
    for j in range(n):
        p = piv[j]
        if p != j:
            for c in range(m):
                B[j, c], B[p, c] = B[p, c], B[j, c]
    for i in range(n):
        for k in range(i):
            f = LU[i, k]
            for c in range(m):
                B[i, c] -= f * B[k, c]
    for i in range(n - 1, -1, -1):
        for k in range(i + 1, n):
            f = LU[i, k]
            for c in range(m):
                B[i, c] -= f * B[k, c]
        inv = 1.0 / LU[i, i]
        for c in range(m):
            B[i, c] *= inv


@_jit
def hill_matrices(lams, k, w, J, I, G, C1, C3, alpha):
    """T(λ) and T′(λ) for each λ of ``lams``: shapes (B, n, n)."""
    n = J.shape[0]
    T = np.empty((lams.size, n, n), np.complex128)
    dT = np.zeros((lams.size, n, n), np.complex128)
    for b in range(lams.size):
        _fill(T[b], dT[b], lams[b], k, w, J, I, G, C1, C3, alpha, True)
    return T, dT


@_jit
def refine(lams, V, k, w, J, I, G, C1, C3, alpha, steps):
    """Newton's method on the eigenpairs (λ_b, V[:, b]) of the exact T(λ), one pair after the
    other; returns (λ, V, converged, ok), ``ok`` False if a T was exactly singular."""
    n = J.shape[0]
    lams = lams.copy()
    V = V.copy()
    B = lams.size
    done = np.zeros(B, np.bool_)
    T = np.empty((n, n), np.complex128)
    dT = np.zeros((n, n), np.complex128)
    piv = np.empty(n, np.int64)
    rhs = np.empty((n, 1), np.complex128)
    for b in range(B):
        nrm = 0.0
        for i in range(n):
            nrm += V[i, b].real ** 2 + V[i, b].imag ** 2
        c = np.empty(n, np.complex128)
        v = np.empty(n, np.complex128)
        for i in range(n):
            c[i] = V[i, b] / math.sqrt(nrm)
            v[i] = c[i]
        lam = lams[b]
        failed = False
        for _ in range(steps):
            _fill(T, dT, lam, k, w, J, I, G, C1, C3, alpha, True)
            for i in range(n):
                acc = 0j
                for j in range(n):
                    acc += dT[i, j] * v[j]
                rhs[i, 0] = acc
            if not _lu(T, piv):
                return lams, V, done, False
            _lu_solve(T, piv, rhs)
            cu = 0j
            cv = 0j
            finite = True
            for i in range(n):
                u = rhs[i, 0]
                if not (math.isfinite(u.real) and math.isfinite(u.imag)):
                    finite = False
                cu += c[i].conjugate() * u
                cv += c[i].conjugate() * v[i]
            if cu == 0 or not finite or not (math.isfinite(cu.real) and math.isfinite(cu.imag)):
                failed = True
                break
            delta = cv / cu
            lam = lam - delta
            for i in range(n):
                v[i] = rhs[i, 0] / cu
            if not (math.isfinite(lam.real) and math.isfinite(lam.imag)):
                failed = True
                break
            if abs(delta) <= 1e-8 * (1.0 + abs(lam)):
                done[b] = True
                break
        lams[b] = lam
        for i in range(n):
            V[i, b] = v[i]
        if failed:
            done[b] = False
    return lams, V, done, True


@_jit
def dlogdet(z, known, k, w, J, I, G, C1, C3, alpha):
    """tr(T(z)⁻¹T′(z)) − Σ_j 1/(z − λ_j) for each node z; (values, ok), ``ok`` False if a T was
    exactly singular."""
    n = J.shape[0]
    out = np.empty(z.size, np.complex128)
    T = np.empty((n, n), np.complex128)
    dT = np.zeros((n, n), np.complex128)
    piv = np.empty(n, np.int64)
    for b in range(z.size):
        for i in range(n):                          # the solve below overwrote the last T′
            for j in range(n):
                dT[i, j] = 0
        _fill(T, dT, z[b], k, w, J, I, G, C1, C3, alpha, True)
        if not _lu(T, piv):
            return out, False
        _lu_solve(T, piv, dT)
        g = 0j
        for i in range(n):
            g += dT[i, i]
        for j in range(known.size):
            g -= 1.0 / (z[b] - known[j])
        out[b] = g
    return out, True


@_jit
def phase(z, k, w, J, I, G, C1, C3, alpha):
    """exp(i arg det T(z)) for each z (0 where T is exactly singular)."""
    n = J.shape[0]
    out = np.empty(z.size, np.complex128)
    T = np.empty((n, n), np.complex128)
    dT = np.zeros((n, n), np.complex128)
    piv = np.empty(n, np.int64)
    for b in range(z.size):
        _fill(T, dT, z[b], k, w, J, I, G, C1, C3, alpha, False)
        if not _lu(T, piv):
            out[b] = 0
            continue
        sign = 1.0 + 0j
        for i in range(n):
            if piv[i] != i:
                sign = -sign
            d = T[i, i]
            sign *= d / abs(d)
        out[b] = sign
    return out
