r"""Compiled kernels (numba) of the harmonic balance and of its Floquet analysis on a continuation
path: the residual and its derivatives, the continuation's corrector and tangent, Hill's T(λ),
Newton's method on its eigenpairs, and the winding-number certificate.

They compute what :mod:`fracpipe.hb.residual`, :mod:`fracpipe.hb.continuation` and
:mod:`fracpipe.hb.stability` compute with NumPy, which stays the reference
(``HBSystem(..., kernel="numpy")``, ``floquet(..., kernel="numpy")``; tests check that the two
agree to 1e-12); they exist because the problems are small (a few dozen unknowns) and the NumPy
path spends most of its time crossing into NumPy, dozens of times per continuation point:

* :func:`hb_evaluate` — the residual R = L(Ω)x + N(x) − F̄f, ∂R/∂x and ∂R/∂Ω; the projection of
  ∂N/∂ψ(θ) is assembled from its harmonics 0 … 2H (products of cosines and sines are sums of
  cosines and sines, exact at the samples);
* :func:`hb_newton` — Newton's method at fixed (Ω, F̄) (``solve.newton``), one call;
* :func:`hb_correct`, :func:`hb_tangent` — the continuation's bordered Newton corrector (in Ω or
  in F̄) and its tangent, one call each;
* :func:`harmonic_tail` — the weight of the two highest harmonics (``solve._tail``), which the
  continuation checks at every step;
* :func:`harmonic_parity` — the largest |c_k| of all harmonics and of the even ones, from which
  ``stability._hill`` decides whether the state has odd harmonics only (the halved problem);
* :func:`hill_coupling` — Hill's coupling Ĵ_{k−l} from the state (a DFT of ∂N/∂ψ at the samples);
* :func:`hill_matrices` — T(λ) = Ĵ + blockdiag_k Q(λ + ikw) and T′(λ), with
  Q(s) = s²I + sG + C₁ + s^α C₃ and Q′(s) = 2sI + G + αs^α C₃/s (``Model._dynamic``; s^α on the
  principal branch, |s|^α e^{iαπ/2} on the positive imaginary axis, Eq. (29));
* :func:`refine` — Ruhe's Newton iteration on each eigenpair (``stability._refine``);
* :func:`dlogdet` — tr(T⁻¹T′) − Σ_j 1/(λ − λ_j) at the quadrature nodes (``stability._dlogdet``),
  as d log det T from the LU of T differentiated along (:func:`_lu_dlog`), inside the band of
  T (banded when there are many more harmonics than the coupling Ĵ spans: the secondary
  resonances, several modes);
* :func:`winding` — the certificate's adaptive quadrature and phase count (``stability._winding``);
  the nodes of a level (from :data:`BATCH_MIN` of them: the first level's 4 × 7 with its
  corners' phases) are factorised together (:func:`_dlog_batch`): the same operations on each
  node as alone, so the same bits, but the row updates vectorised over the nodes (1.33x on a
  warm-started Floquet analysis of the hb chapter's primary curve, n = 18, measured side by
  side);
* :func:`floquet_warm` — the whole warm-started analysis of a continuation step in one call
  (refinement, strip, winding and count, as ``stability.floquet`` does them in steps);
* :func:`phase` — the sign of det T (``numpy.linalg.slogdet``).

The results agree with the NumPy path to rounding, not bit for bit (another order of the sums).
The linear algebra is a small LU factorisation with partial pivoting written here, which keeps
to the band of the matrix and beats LAPACK (called through numba) at these sizes; only the real systems of the harmonic balance
above :data:`LAPACK_MIN_N` unknowns (several modes, many harmonics) go to LAPACK.  Hill's
complex matrices are factorised split into their real and imaginary parts
(:func:`_lu_split`, :func:`_lu_dlog_split`): the same operations, so the same factors to the
last bit, but on real rows, which the compiler vectorises (1.6-1.7x on the 54-66 unknowns of a
superharmonic state, the same at 18).  An
exactly singular T (an exact root on a node) is reported, not raised: Newton's method then
falls back to the NumPy path (which takes least squares there), the certificate's integrand
is then not finite, as on the NumPy path, and the phase is 0, as ``slogdet`` gives.
"""
from __future__ import annotations

import cmath
import math

import numba as nb
import numba.np.linalg as _numba_linalg
import numpy as np

__all__ = ["hb_evaluate", "hb_newton", "hb_correct", "hb_tangent", "hill_matrices", "refine", "dlogdet", "phase",
           "winding", "floquet_warm", "hill_coupling", "harmonic_tail", "harmonic_parity"]

# (not fastmath={"contract"}: fused multiply-adds made the Floquet kernels about 15 % faster in one
# measured run, but the results then depend on whether the CPU has FMA, and a stored output moved
# in its 5th digit: the hb chapter's time integration started on the upper subharmonic state)
_jit = nb.njit(cache=True, error_model="numpy")
# Compile time (a fresh checkout compiles every kernel; tests/test_precompile.py checks both):
# * a kernel called from a kernel with a literal flag (``True``) is compiled once more for that
#   literal, which numba types apart from a run-time bool; the calls pass ``bool(True)``, a
#   run-time bool, so that one compiled hb_evaluate serves every caller and Python;
# * an array assigned into a slice (``x[:] = y``) compiles numba's shape-error message (about
#   2 s a process); the kernels copy with loops.


@_jit
def _power(s, alpha):
    """s^α on the principal branch, |s|^α e^{iαπ/2} on the positive imaginary axis."""
    if s.real == 0.0 and s.imag >= 0.0:
        return abs(s) ** alpha * cmath.exp(0.5j * math.pi * alpha)
    return s ** alpha


@_jit
def _fill(T, dT, W, lam, k, w, J, I, G, C1, C3, alpha, deriv):
    """T(λ), and T′(λ) if ``deriv``, as complex matrices (:func:`hill_matrices`): :func:`_fill_batch`'s,
    the one place of the formula, at one node (the same bits); W: its workspace, shape
    (4, n, n, 1)."""
    n = J.shape[0]
    zz = np.empty(1, np.complex128)
    zz[0] = lam
    _fill_batch(W, zz, k, w, J, I, G, C1, C3, alpha)
    for i in range(n):
        for j in range(n):
            T[i, j] = complex(W[0, i, j, 0], W[1, i, j, 0])
            if deriv:
                dT[i, j] = complex(W[2, i, j, 0], W[3, i, j, 0])


@_jit
def _bands_split(Ar, Ai):
    """(lower, upper) bandwidths of the square matrix Ar + iAi: the largest i − j and j − i of an
    entry that is not exactly zero (both parts zero), the diagonals scanned from the far corners
    inwards, so that a full matrix costs a few comparisons.  :func:`_bands` is its one-matrix case."""
    n = Ar.shape[0]
    lo = 0
    for d in range(n - 1, 0, -1):
        hit = False
        for j in range(n - d):
            if Ar[j + d, j] != 0 or Ai[j + d, j] != 0:
                hit = True
                break
        if hit:
            lo = d
            break
    up = 0
    for d in range(n - 1, 0, -1):
        hit = False
        for j in range(n - d):
            if Ar[j, j + d] != 0 or Ai[j, j + d] != 0:
                hit = True
                break
        if hit:
            up = d
            break
    return lo, up


@_jit
def _bands(A):
    """(lower, upper) bandwidths of the square ``A`` (real or complex): :func:`_bands_split` of
    A alone."""
    return _bands_split(A, A)


@_jit
def _pivot(A, j, hi):
    """The pivot of column j among the rows j … hi − 1: (row, |Re| + |Im| of it), the first of
    the largest (as LAPACK's zgetrf chooses)."""
    p = j
    best = abs(A[j, j].real) + abs(A[j, j].imag)
    for i in range(j + 1, hi):
        v = abs(A[i, j].real) + abs(A[i, j].imag)
        if v > best:
            best, p = v, i
    return p, best


@_jit
def _lu(A, piv):
    """LU factorisation of the square ``A`` in place, partial pivoting on |Re| + |Im| (as LAPACK's
    zgetrf); False if a pivot is exactly zero (singular).

    The loops stay inside the band of ``A`` (lower bandwidth p, upper q: a pivot comes from the
    p rows below, U's rows reach q + p columns to the right), where every entry outside is an
    exact zero: the factors are those of the full loops (only the sign of a zero can differ).
    A Hill matrix of many more harmonics than its coupling spans is banded."""
    n = A.shape[0]
    lo, up = _bands(A)
    for j in range(n):
        hi = min(n, j + lo + 1)
        ce = min(n, j + lo + up + 1)
        p, best = _pivot(A, j, hi)
        piv[j] = p
        if best == 0.0:
            return False
        if p != j:
            for c in range(n):
                A[j, c], A[p, c] = A[p, c], A[j, c]
        inv = 1.0 / A[j, j]
        for i in range(j + 1, hi):
            A[i, j] *= inv
            f = A[i, j]
            if f != 0:
                for c in range(j + 1, ce):
                    A[i, c] -= f * A[j, c]
    return True


@_jit
def _lu_dlog(A, dA, lo, up):
    """tr(A⁻¹A′) = d log det A, from the LU factorisation of ``A`` (partial pivoting, as
    :func:`_lu`) differentiated along: A′ in ``dA`` is carried through the same eliminations
    (forward mode), and d log det A = Σ_j U′_jj / U_jj.  ``lo``, ``up``: the bandwidths of A
    (A′ inside them).  (g, ok), ``ok`` False if a pivot is exactly zero.  It costs about
    3n·p(p + q) products (three per entry of the eliminated band): about n³ on a full A, as the
    diagonal blocks of A⁻¹ do (an LU and n triangular solves), and far less on a banded one.
    The work is :func:`_lu_dlog_split`'s, on a copy split into real and imaginary parts."""
    n = A.shape[0]
    W = np.empty((4, n, n))
    for i in range(n):
        for j in range(n):
            W[0, i, j] = A[i, j].real
            W[1, i, j] = A[i, j].imag
            W[2, i, j] = dA[i, j].real
            W[3, i, j] = dA[i, j].imag
    g, ok, _ = _lu_dlog_split(W, lo, up)
    return g, ok


@_jit
def _lu_dlog_split(W, lo, up):
    """:func:`_lu_dlog` on A = W[0] + iW[1], A′ = W[2] + iW[3] (overwritten; L is not kept):
    (g, ok, sign), ``sign`` exp(i arg det A) from the same pivots, as :func:`_phase_one` takes it
    from :func:`_lu_split`'s (0 where singular).

    The same operations as on complex entries, in the same order (a complex product is
    (ac − bd) + i(ad + bc) either way, and nothing is fused), so the result is the same to the
    last bit; but the row updates, the inner loop, run on four real rows, which the compiler
    vectorises, and complex rows it does not: measured side by side on the Hill matrices of the
    hb chapter's superharmonic curve (n = 58, 62) 1.6x faster, the same at n = 18."""
    n = W.shape[1]
    Ar, Ai, dAr, dAi = W[0], W[1], W[2], W[3]
    g = 0j
    sign = 1.0 + 0j
    for j in range(n):
        hi = min(n, j + lo + 1)
        ce = min(n, j + lo + up + 1)
        p = j                                      # the pivot: the first of the largest |Re| + |Im|
        best = abs(Ar[j, j]) + abs(Ai[j, j])
        for i in range(j + 1, hi):
            v = abs(Ar[i, j]) + abs(Ai[i, j])
            if v > best:
                best, p = v, i
        if best == 0.0:
            return 0j, False, 0j
        if p != j:
            sign = -sign
            for c in range(j, ce):
                Ar[j, c], Ar[p, c] = Ar[p, c], Ar[j, c]
                Ai[j, c], Ai[p, c] = Ai[p, c], Ai[j, c]
                dAr[j, c], dAr[p, c] = dAr[p, c], dAr[j, c]
                dAi[j, c], dAi[p, c] = dAi[p, c], dAi[j, c]
        d = complex(Ar[j, j], Ai[j, j])
        sign *= d / abs(d)
        inv = 1.0 / d
        dpiv = complex(dAr[j, j], dAi[j, j])
        g += dpiv * inv
        o = j + 1
        m = ce - o
        for i in range(j + 1, hi):
            f = complex(Ar[i, j], Ai[i, j]) * inv
            df = (complex(dAr[i, j], dAi[i, j]) - f * dpiv) * inv
            if f != 0 or df != 0:
                fr, fi, dfr, dfi = f.real, f.imag, df.real, df.imag
                for c in range(m):                 # A_i −= f A_j,  A′_i −= f′ A_j + f A′_j
                    ar, ai = Ar[j, o + c], Ai[j, o + c]
                    dar, dai = dAr[j, o + c], dAi[j, o + c]
                    Ar[i, o + c] -= fr * ar - fi * ai
                    Ai[i, o + c] -= fr * ai + fi * ar
                    dAr[i, o + c] -= (dfr * ar - dfi * ai) + (fr * dar - fi * dai)
                    dAi[i, o + c] -= (dfr * ai + dfi * ar) + (fr * dai + fi * dar)
    return g, True, sign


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
def _lu_split(W, piv):
    """:func:`_lu` of the complex matrix W[0] + iW[1], in place: the same operations in the same
    order, so the same factors to the last bit, the row updates on real rows (vectorised, as in
    :func:`_lu_dlog_split`).  False if a pivot is exactly zero."""
    Ar, Ai = W[0], W[1]
    n = Ar.shape[0]
    lo, up = _bands_split(Ar, Ai)
    for j in range(n):
        hi = min(n, j + lo + 1)
        ce = min(n, j + lo + up + 1)
        p = j
        best = abs(Ar[j, j]) + abs(Ai[j, j])
        for i in range(j + 1, hi):
            v = abs(Ar[i, j]) + abs(Ai[i, j])
            if v > best:
                best, p = v, i
        piv[j] = p
        if best == 0.0:
            return False
        if p != j:
            for c in range(n):
                Ar[j, c], Ar[p, c] = Ar[p, c], Ar[j, c]
                Ai[j, c], Ai[p, c] = Ai[p, c], Ai[j, c]
        inv = 1.0 / complex(Ar[j, j], Ai[j, j])
        o = j + 1
        m = ce - o
        for i in range(j + 1, hi):
            f = complex(Ar[i, j], Ai[i, j]) * inv
            Ar[i, j], Ai[i, j] = f.real, f.imag
            if f != 0:
                fr, fi = f.real, f.imag
                for c in range(m):
                    ar, ai = Ar[j, o + c], Ai[j, o + c]
                    Ar[i, o + c] -= fr * ar - fi * ai
                    Ai[i, o + c] -= fr * ai + fi * ar
    return True


@_jit
def _lu_solve_split(W, piv, b):
    """:func:`_lu_solve` with the factors of :func:`_lu_split`, one right-hand side ``b`` (n,),
    in place (the same operations, so the same solution to the last bit)."""
    Ar, Ai = W[0], W[1]
    n = b.size
    for j in range(n):
        p = piv[j]
        if p != j:
            b[j], b[p] = b[p], b[j]
    for i in range(n):
        for k in range(i):
            b[i] -= complex(Ar[i, k], Ai[i, k]) * b[k]
    for i in range(n - 1, -1, -1):
        for k in range(i + 1, n):
            b[i] -= complex(Ar[i, k], Ai[i, k]) * b[k]
        b[i] *= 1.0 / complex(Ar[i, i], Ai[i, i])


@_jit
def hill_matrices(lams, k, w, J, I, G, C1, C3, alpha):
    """T(λ) and T′(λ) for each λ of ``lams``: shapes (B, n, n)."""
    n = J.shape[0]
    T = np.empty((lams.size, n, n), np.complex128)
    dT = np.zeros((lams.size, n, n), np.complex128)
    Wf = np.empty((4, n, n, 1))
    for b in range(lams.size):
        _fill(T[b], dT[b], Wf, lams[b], k, w, J, I, G, C1, C3, alpha, bool(True))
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
    W = np.empty((4, n, n))                # T, T′ split (_fill_batch, one node): W[:2] is the LU's
    Wb = W.reshape((4, n, n, 1))
    zz = np.empty(1, np.complex128)
    piv = np.empty(n, np.int64)
    rhs = np.empty(n, np.complex128)
    for b in range(B):
        nrm = 0.0
        for i in range(n):
            nrm += V[i, b].real ** 2 + V[i, b].imag ** 2
        if not (nrm > 0.0 and math.isfinite(nrm)):
            # a vector with nothing on these harmonics (shifted out of the strip's blocks):
            # nothing to refine, not converged (it divided by zero before 2026-12-21)
            continue
        c = np.empty(n, np.complex128)
        v = np.empty(n, np.complex128)
        for i in range(n):
            c[i] = V[i, b] / math.sqrt(nrm)
            v[i] = c[i]
        lam = lams[b]
        failed = False
        for _ in range(steps):
            zz[0] = lam
            _fill_batch(Wb, zz, k, w, J, I, G, C1, C3, alpha)
            for i in range(n):
                acc = 0j
                for j in range(n):
                    acc += complex(W[2, i, j], W[3, i, j]) * v[j]
                rhs[i] = acc
            if not _lu_split(W, piv):
                return lams, V, done, False
            _lu_solve_split(W, piv, rhs)
            cu = 0j
            cv = 0j
            finite = True
            for i in range(n):
                u = rhs[i]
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
                v[i] = rhs[i] / cu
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
def _dlog_one(W, z, known, k, w, J, I, G, C1, C3, alpha):
    """tr(T(z)⁻¹T′(z)) − Σ_j 1/(z − λ_j) at one node (W: workspace, shape (4, n, n)): (value,
    ok, sign), ``ok`` False if T is exactly singular, ``sign`` exp(i arg det T(z)) (0 there).
    The trace is d log det T, from the LU of T differentiated along (:func:`_lu_dlog_split`,
    inside the band of T): measured side by side it beats the diagonal blocks of T⁻¹ (one LU
    and n triangular solves) at every size the kernels take, by about 15 % on a full T of
    n = 62 and by far on a banded one (many more harmonics than the coupling spans: the
    secondary resonances, several modes).  T and T′ are :func:`_fill_batch`'s, one node."""
    n = J.shape[0]
    zz = np.empty(1, np.complex128)
    zz[0] = z
    _fill_batch(W.reshape((4, n, n, 1)), zz, k, w, J, I, G, C1, C3, alpha)
    lo, up = _bands_split(W[0], W[1])
    g, ok, sign = _lu_dlog_split(W, lo, up)
    if not ok:
        return 0j, False, 0j
    for j in range(known.size):
        g -= 1.0 / (z - known[j])
    return g, True, sign


#: a level of the certificate's quadrature goes through :func:`_dlog_batch` when it has at
#: least this many nodes and ends (measured side by side, per node, against one by one
#: (:func:`_dlog_one`): 32 at once 4.7 against 8.5 µs at n = 18, the hb chapter's primary
#: curve, and 1.4-1.6x at n = 54-66, its superharmonic one; but 7 or 15 at once 2-2.3x slower
#: at n = 54-66 and 1.3x at n = 18: the compiler's vector loop over the nodes pays from about 24
#: of them) …
BATCH_MIN = 24
#: … at most this many at once …
BATCH_MAX = 64
#: … and in at most this many doubles, 8 MB (4n²B: a batch holds 64 nodes of the paper's
#: n = 18, 32 of n = 90; the nodes are split into equal batches)
BATCH_WORDS = 1 << 20


@_jit
def _fill_batch(W, z, k, w, J, I, G, C1, C3, alpha):
    """T(z_b) = Ĵ + blockdiag_k Q(z_b + ikw) and T′(z_b) split into real and imaginary parts,
    W[0 … 3, :, :, b] (shape (4, n, n, B), the node last), for :func:`_lu_dlog_split` (one node,
    :func:`_dlog_one`) and :func:`_lu_dlog_batch`; :func:`_fill` makes complex matrices of it.
    The kernels' one copy of Q(s) (``Model.dynamic_stiffness`` is the reference)."""
    n = J.shape[0]
    N = I.shape[0]
    B = z.size
    for i in range(n):
        for j in range(n):
            jr = J[i, j].real
            ji = J[i, j].imag
            for b in range(B):
                W[0, i, j, b] = jr
                W[1, i, j, b] = ji
                W[2, i, j, b] = 0.0
                W[3, i, j, b] = 0.0
    for b in range(B):
        for q in range(k.size):
            s = z[b] + 1j * k[q] * w
            sa = _power(s, alpha)              # once per block, for T and for T′
            o = q * N
            for i in range(N):
                for j in range(N):
                    frac = sa * C3[i, j]
                    t = complex(W[0, o + i, o + j, b], W[1, o + i, o + j, b]) + (s * s * I[i, j] + s * G[i, j] + C1[i, j] + frac)
                    W[0, o + i, o + j, b] = t.real
                    W[1, o + i, o + j, b] = t.imag
                    # numba raises on a complex 0/0; NumPy gives nan + nan·i (s = 0, the branch point)
                    q_frac = alpha * frac / s if s != 0 else complex(math.nan, math.nan)
                    d = 2.0 * s * I[i, j] + G[i, j] + q_frac
                    W[2, o + i, o + j, b] = d.real
                    W[3, o + i, o + j, b] = d.imag


@_jit
def _bands_batch(W):
    """(lower, upper) bandwidths of the union of the B matrices W[0, :, :, b] + iW[1, :, :, b]
    (:func:`_bands_split` of each, the largest)."""
    lo = 0
    up = 0
    for b in range(W.shape[3]):
        lb, ub = _bands_split(W[0, :, :, b], W[1, :, :, b])
        lo = max(lo, lb)
        up = max(up, ub)
    return lo, up


@_jit
def _lu_dlog_batch(W, lo, up, g, ok, sign):
    """:func:`_lu_dlog_split` of the B matrices of W (shape (4, n, n, B), the node last), all at
    once: for each b the same operations in the same order as on that matrix alone (its own
    pivots), so the same g[b] to the last bit, but the row updates run over the nodes, a loop
    the compiler vectorises whatever n is.  ``lo``, ``up``: bandwidths that hold every matrix
    (:func:`_bands_batch`; the entries a matrix has outside its own band are exact zeros, which
    change nothing but possibly the sign of a zero).  ``ok[b]`` False if a pivot of matrix b is
    exactly zero (its g[b] is then meaningless); ``sign[b]`` exp(i arg det) of matrix b, as
    :func:`_phase_one` takes it from the same pivots (0 where singular)."""
    n = W.shape[1]
    B = W.shape[3]
    Ar, Ai, dAr, dAi = W[0], W[1], W[2], W[3]
    ivr = np.empty(B)
    ivi = np.empty(B)
    dpr = np.empty(B)
    dpi = np.empty(B)
    fr = np.empty(B)
    fi = np.empty(B)
    dfr = np.empty(B)
    dfi = np.empty(B)
    for b in range(B):
        g[b] = 0j
        ok[b] = True
        sign[b] = 1.0 + 0j
    for j in range(n):
        hi = min(n, j + lo + 1)
        ce = min(n, j + lo + up + 1)
        for b in range(B):
            p = j                                  # the pivot: the first of the largest |Re| + |Im|
            best = abs(Ar[j, j, b]) + abs(Ai[j, j, b])
            for i in range(j + 1, hi):
                v = abs(Ar[i, j, b]) + abs(Ai[i, j, b])
                if v > best:
                    best, p = v, i
            if best == 0.0 or not ok[b]:
                ok[b] = False
                sign[b] = 0j
                ivr[b] = 0.0
                ivi[b] = 0.0
                dpr[b] = 0.0
                dpi[b] = 0.0
                continue
            if p != j:
                sign[b] = -sign[b]
                for c in range(j, ce):
                    Ar[j, c, b], Ar[p, c, b] = Ar[p, c, b], Ar[j, c, b]
                    Ai[j, c, b], Ai[p, c, b] = Ai[p, c, b], Ai[j, c, b]
                    dAr[j, c, b], dAr[p, c, b] = dAr[p, c, b], dAr[j, c, b]
                    dAi[j, c, b], dAi[p, c, b] = dAi[p, c, b], dAi[j, c, b]
            d = complex(Ar[j, j, b], Ai[j, j, b])
            sign[b] *= d / abs(d)
            inv = 1.0 / d
            dpiv = complex(dAr[j, j, b], dAi[j, j, b])
            g[b] += dpiv * inv
            ivr[b] = inv.real
            ivi[b] = inv.imag
            dpr[b] = dpiv.real
            dpi[b] = dpiv.imag
        o = j + 1
        m = ce - o
        for i in range(j + 1, hi):
            for b in range(B):                     # f = A_ij / A_jj, f′ = (A′_ij − f A′_jj) / A_jj
                xr = Ar[i, j, b]
                xi = Ai[i, j, b]
                f_r = xr * ivr[b] - xi * ivi[b]
                f_i = xr * ivi[b] + xi * ivr[b]
                yr = dAr[i, j, b] - (f_r * dpr[b] - f_i * dpi[b])
                yi = dAi[i, j, b] - (f_r * dpi[b] + f_i * dpr[b])
                fr[b] = f_r
                fi[b] = f_i
                dfr[b] = yr * ivr[b] - yi * ivi[b]
                dfi[b] = yr * ivi[b] + yi * ivr[b]
            for c in range(m):                     # A_i −= f A_j,  A′_i −= f′ A_j + f A′_j
                for b in range(B):
                    ar, ai = Ar[j, o + c, b], Ai[j, o + c, b]
                    dar, dai = dAr[j, o + c, b], dAi[j, o + c, b]
                    Ar[i, o + c, b] -= fr[b] * ar - fi[b] * ai
                    Ai[i, o + c, b] -= fr[b] * ai + fi[b] * ar
                    dAr[i, o + c, b] -= (dfr[b] * ar - dfi[b] * ai) + (fr[b] * dar - fi[b] * dai)
                    dAi[i, o + c, b] -= (dfr[b] * ai + dfi[b] * ar) + (fr[b] * dai + fi[b] * dar)


@_jit
def _dlog_batch(z, known, k, w, J, I, G, C1, C3, alpha):
    """:func:`_dlog_one` at every node of ``z``, in batches of at most :data:`BATCH_MAX` nodes
    and :data:`BATCH_WORDS` doubles (:func:`_lu_dlog_batch`): (g, ok, sign), the same values
    to the last bit (``sign`` also :func:`_phase_one`'s)."""
    n = J.shape[0]
    M = z.size
    g = np.empty(M, np.complex128)
    ok = np.empty(M, np.bool_)
    sign = np.empty(M, np.complex128)
    cap = max(8, min(BATCH_MAX, BATCH_WORDS // (4 * n * n)))
    chunks = (M + cap - 1) // cap
    size = (M + chunks - 1) // chunks if chunks else 1     # equal batches: no small remainder
    for s0 in range(0, M, size):
        B = min(size, M - s0)
        zb = np.empty(B, np.complex128)
        for b in range(B):
            zb[b] = z[s0 + b]
        W = np.empty((4, n, n, B))
        _fill_batch(W, zb, k, w, J, I, G, C1, C3, alpha)
        lo, up = _bands_batch(W)
        gb = np.empty(B, np.complex128)
        okb = np.empty(B, np.bool_)
        sb = np.empty(B, np.complex128)
        _lu_dlog_batch(W, lo, up, gb, okb, sb)
        for b in range(B):
            v = gb[b]
            for j in range(known.size):
                v -= 1.0 / (zb[b] - known[j])
            g[s0 + b] = v
            ok[s0 + b] = okb[b]
            sign[s0 + b] = sb[b]
    return g, ok, sign


@_jit
def dlogdet(z, known, k, w, J, I, G, C1, C3, alpha):
    """tr(T(z)⁻¹T′(z)) − Σ_j 1/(z − λ_j) for each node z; (values, ok), ``ok`` False if a T was
    exactly singular."""
    n = J.shape[0]
    out = np.empty(z.size, np.complex128)
    W = np.empty((4, n, n))
    for b in range(z.size):
        g, ok, _ = _dlog_one(W, z[b], known, k, w, J, I, G, C1, C3, alpha)
        if not ok:
            return out, False
        out[b] = g
    return out, True


@_jit
def _phase_one(W, piv, z, k, w, J, I, G, C1, C3, alpha):
    """exp(i arg det T(z)) from the LU of T (:func:`_lu_split`; W, shape (4, n, n), and piv:
    workspace; T from :func:`_fill_batch`), 0 where T is exactly singular."""
    n = J.shape[0]
    zz = np.empty(1, np.complex128)
    zz[0] = z
    _fill_batch(W.reshape((4, n, n, 1)), zz, k, w, J, I, G, C1, C3, alpha)
    if not _lu_split(W, piv):
        return 0j
    sign = 1.0 + 0j
    for i in range(n):
        if piv[i] != i:
            sign = -sign
        d = complex(W[0, i, i], W[1, i, i])
        sign *= d / abs(d)
    return sign


@_jit
def _distinct_points(z, m_max):
    """The distinct values of ``z`` (exact equality), in order of first appearance; every value
    when there are more than ``m_max`` (the search is quadratic)."""
    if z.size > m_max:
        return z.copy()
    out = np.empty(z.size, np.complex128)
    n = 0
    for i in range(z.size):
        new = True
        for u in range(n):
            if out[u] == z[i]:
                new = False
                break
        if new:
            out[n] = z[i]
            n += 1
    return out[:n].copy()


@_jit
def winding(za, zb, known, tol, max_levels, max_bad, gx, gwk, gwg, k, w, J, I, G, C1, C3, alpha):
    """The winding of f = det T / Π_j (λ − λ_j) along the segments za → zb (a closed contour), as
    ``stability._winding`` computes it: adaptive Gauss–Kronrod (3, 7) on d log f (nodes ``gx``,
    weights ``gwk``, ``gwg``), a segment halved until its two estimates agree to ``tol`` (at most
    ``max_levels`` levels, at most ``max_bad`` segments halved at once), then each segment's
    phase change taken from f at its ends, the quadrature picking the multiple of 2π.

    The nodes of a level go through :func:`_dlog_batch` together (from :data:`BATCH_MIN` of
    them, on T of at most about 100 unknowns; otherwise one by one, :func:`_dlog_one`), with
    the ends whose phases it first needs (the first level's, then the midpoints of the
    segments the level before halved), the phase taken from the same pivots.  The values are those of the per-node kernels
    (:func:`_dlog_one`, :func:`_phase_one`) to the last bit.

    Returns (status, winding, estimate): status 0 for a result, 1 when the integrand is not
    finite (det T vanishes on a node), 2 when the quadrature does not converge, 3 when f is 0 or
    not finite at an end of a segment."""
    n = J.shape[0]
    W = np.empty((4, n, n))
    ng = gx.size
    a = za.copy()
    b = zb.copy()
    acc_a = np.empty(0, np.complex128)
    acc_b = np.empty(0, np.complex128)
    acc_i = np.empty(0, np.complex128)
    both = np.empty(2 * a.size, np.complex128)
    for sgm in range(a.size):
        both[2 * sgm] = a[sgm]
        both[2 * sgm + 1] = b[sgm]
    # the phases at the segments' ends, each computed with the nodes of the level that first
    # needs it: the first level's ends, then the midpoints of the segments each level halves
    fresh = _distinct_points(both, 512)
    pts = np.empty(0, np.complex128)
    vals = np.empty(0, np.complex128)
    left = a.size
    for level in range(max_levels):
        m = a.size
        n_ends = fresh.size
        zs = np.empty(m * ng + n_ends, np.complex128)
        for sgm in range(m):
            mid = 0.5 * (a[sgm] + b[sgm])
            half = 0.5 * (b[sgm] - a[sgm])
            for q in range(ng):
                zs[sgm * ng + q] = mid + half * gx[q]
        for u in range(n_ends):
            zs[m * ng + u] = fresh[u]
        if zs.size >= BATCH_MIN and 4 * n * n * BATCH_MIN <= BATCH_WORDS:
            gs, oks, signs = _dlog_batch(zs, known, k, w, J, I, G, C1, C3, alpha)
        else:
            gs = np.empty(zs.size, np.complex128)
            oks = np.empty(zs.size, np.bool_)
            signs = np.empty(zs.size, np.complex128)
            for u in range(zs.size):
                gs[u], oks[u], signs[u] = _dlog_one(W, zs[u], known, k, w, J, I, G, C1, C3, alpha)
        all_p = np.empty(pts.size + n_ends, np.complex128)
        all_v = np.empty(pts.size + n_ends, np.complex128)
        for u in range(pts.size):
            all_p[u], all_v[u] = pts[u], vals[u]
        for u in range(n_ends):
            all_p[pts.size + u], all_v[pts.size + u] = fresh[u], signs[m * ng + u]
        pts, vals = all_p, all_v
        Ik = np.empty(m, np.complex128)
        ok = np.empty(m, np.bool_)
        for sgm in range(m):
            half = 0.5 * (b[sgm] - a[sgm])
            sk = 0j
            sg = 0j
            for q in range(ng):
                if not oks[sgm * ng + q]:
                    return 1, 0.0, 0.0
                gq = gs[sgm * ng + q]
                sk += gwk[q] * gq
                sg += gwg[q] * gq
            kq = half * sk
            err = kq - half * sg
            if not (math.isfinite(kq.real) and math.isfinite(kq.imag)
                    and math.isfinite(err.real) and math.isfinite(err.imag)):
                return 1, 0.0, 0.0
            Ik[sgm] = kq
            ok[sgm] = abs(err) <= tol
        nb_ = 0
        for sgm in range(m):
            if not ok[sgm]:
                nb_ += 1
        good = m - nb_
        na = np.empty(acc_a.size + good, np.complex128)
        nbb = np.empty(acc_a.size + good, np.complex128)
        ni = np.empty(acc_a.size + good, np.complex128)
        for q in range(acc_a.size):
            na[q], nbb[q], ni[q] = acc_a[q], acc_b[q], acc_i[q]
        c = acc_a.size
        for sgm in range(m):
            if ok[sgm]:
                na[c] = a[sgm]
                nbb[c] = b[sgm]
                ni[c] = Ik[sgm]
                c += 1
        acc_a, acc_b, acc_i = na, nbb, ni
        left = nb_
        if nb_ == 0 or nb_ > max_bad:
            break
        a2 = np.empty(2 * nb_, np.complex128)
        b2 = np.empty(2 * nb_, np.complex128)
        fresh = np.empty(nb_, np.complex128)
        c = 0
        for sgm in range(m):
            if not ok[sgm]:
                zm = 0.5 * (a[sgm] + b[sgm])
                a2[c], b2[c] = a[sgm], zm
                a2[nb_ + c], b2[nb_ + c] = zm, b[sgm]
                fresh[c] = zm
                c += 1
        a, b = a2, b2
    if left > 0:
        return 2, 0.0, 0.0
    m = acc_a.size
    ends = np.empty(2 * m, np.complex128)
    for sgm in range(m):
        ends[2 * sgm] = acc_a[sgm]
        ends[2 * sgm + 1] = acc_b[sgm]
    wind = 0.0
    est = 0.0
    for sgm in range(m):
        pe = np.zeros(2, np.complex128)              # (every end is among pts)
        for e in range(2):
            zq = ends[2 * sgm + e]
            for u in range(pts.size):
                if pts[u] == zq:
                    pe[e] = vals[u]
                    break
        pa, pb = pe[0], pe[1]
        for j in range(known.size):
            ua = acc_a[sgm] - known[j]
            ub = acc_b[sgm] - known[j]
            if ua != 0:
                pa *= ua.conjugate() / abs(ua)
            if ub != 0:
                pb *= ub.conjugate() / abs(ub)
        if not (math.isfinite(pa.real) and math.isfinite(pa.imag) and math.isfinite(pb.real)
                and math.isfinite(pb.imag)) or pa == 0 or pb == 0:
            return 3, 0.0, 0.0
        d = cmath.phase(pb / pa)
        d += 2.0 * math.pi * np.round((acc_i[sgm].imag - d) / (2.0 * math.pi))
        wind += d
        est += acc_i[sgm].imag
    return 0, wind / (2.0 * math.pi), est / (2.0 * math.pi)


@_jit
def phase(z, k, w, J, I, G, C1, C3, alpha):
    """exp(i arg det T(z)) for each z (0 where T is exactly singular)."""
    n = J.shape[0]
    out = np.empty(z.size, np.complex128)
    W = np.empty((4, n, n))
    piv = np.empty(n, np.int64)
    for b in range(z.size):
        out[b] = _phase_one(W, piv, z[b], k, w, J, I, G, C1, C3, alpha)
    return out


@_jit
def _place(lams, h):
    """``stability._place``: the lower edge c of the strip, in the largest gap of the roots' heights."""
    m = lams.size
    if m == 0:
        return -0.5 * h
    y = np.empty(m)
    for i in range(m):
        y[i] = np.mod(lams[i].imag, h)
    for i in range(1, m):                  # insertion sort: a few roots (np.sort's generic
        v = y[i]                           # quicksort took seconds to compile)
        j = i - 1
        while j >= 0 and y[j] > v:
            y[j + 1] = y[j]
            j -= 1
        y[j + 1] = v
    best, i_best = -1.0, 0
    for i in range(m):
        g = (y[i + 1] if i + 1 < m else y[0] + h) - y[i]
        if g > best:
            best, i_best = g, i
    mid = y[i_best] + 0.5 * best
    return mid - h * math.ceil((mid - 0.25 * h) / h)


@_jit
def _into(lams, V, c, h, K, N):
    """``stability._into``: the roots moved into [c, c + h) by whole periods, their vectors'
    blocks shifted with them; (λ, V, moved)."""
    m = lams.size
    out = lams.copy()
    W = V.copy()
    moved = np.zeros(m, np.bool_)
    for b in range(m):
        j = int(math.floor((lams[b].imag - c) / h))
        out[b] = lams[b] - 1j * h * j
        if j != 0:
            moved[b] = True
            for i in range(K * N):
                W[i, b] = 0
            if 0 < j < K:
                for i in range((K - j) * N):
                    W[j * N + i, b] = V[i, b]
            elif -K < j < 0:
                for i in range((K + j) * N):
                    W[i, b] = V[-j * N + i, b]
    return out, W, moved


@_jit
def _pick(lams, V, mask):
    """The roots ``lams[mask]`` and their vectors ``V[:, mask]`` (copies)."""
    m = 0
    for b in range(lams.size):
        if mask[b]:
            m += 1
    out = np.empty(m, np.complex128)
    W = np.empty((V.shape[0], m), np.complex128)
    q = 0
    for b in range(lams.size):
        if mask[b]:
            out[q] = lams[b]
            for i in range(V.shape[0]):
                W[i, q] = V[i, b]
            q += 1
    return out, W


@_jit
def _distinct(lams, V, tol):
    """``stability._distinct``: roots equal to ``tol`` (relative to 1 + |λ|) counted once."""
    keep = np.zeros(lams.size, np.bool_)
    for i in range(lams.size):
        keep[i] = True
        for j in range(i):
            if keep[j] and not abs(lams[i] - lams[j]) > tol * (1.0 + abs(lams[i])):
                keep[i] = False
                break
    return _pick(lams, V, keep)


@_jit
def floquet_warm(lams0, V0, steps, rho, height, eps, margin, same, tol, max_levels, max_bad, gx, gwk, gwg,
                 k, w, J, I, G, C1, C3, alpha):
    """The warm-started Floquet analysis of ``stability.floquet`` in one call: the previous
    state's roots (λ, vectors) refined on this T, brought into the strip placed in their largest
    gap (a shifted copy refined again), counted once, and the certificate's winding on the
    rectangle [eps, rho] × [c, c + height) deflated by them (``stability._winding``, one edge
    per side, ``stability._count``).

    Returns (status, λ, V, c, count): status 0 when every root converged, none was lost and
    the certificate counts exactly the roots found with Re λ > margin (``count`` of them);
    1 when it does not (the caller runs the global search); 2 when a T was exactly singular
    (the caller takes the NumPy path, whose least squares handles it)."""
    n0 = lams0.size
    K, N = k.size, I.shape[0]
    empty = np.zeros(0, np.complex128)
    emptyV = np.zeros((J.shape[0], 0), np.complex128)
    lams, V, done, ok = refine(lams0, V0, k, w, J, I, G, C1, C3, alpha, steps)
    if not ok:
        return 2, empty, emptyV, 0.0, 0
    for b in range(n0):
        if not done[b]:
            return 1, empty, emptyV, 0.0, 0
    below = np.empty(n0, np.bool_)
    for b in range(n0):
        below[b] = lams[b].real < rho
    lk, Vk = _pick(lams, V, below)
    c = _place(lk, height)
    lk, Vk, moved = _into(lk, Vk, c, height, K, N)
    if moved.any():
        lm, Vm = _pick(lk, Vk, moved)
        l2, V2, ok2, okm = refine(lm, Vm, k, w, J, I, G, C1, C3, alpha, steps)
        if not okm:
            return 2, empty, emptyV, 0.0, 0
        keep = np.ones(lk.size, np.bool_)
        q = 0
        for b in range(lk.size):
            if moved[b]:
                lk[b] = l2[q]
                for i in range(Vk.shape[0]):
                    Vk[i, b] = V2[i, q]
                keep[b] = ok2[q]
                q += 1
        lk, Vk = _pick(lk, Vk, keep)
        lk, Vk, _ = _into(lk, Vk, c, height, K, N)
    lk, Vk = _distinct(lk, Vk, same)
    if lk.size != n0:
        return 1, empty, emptyV, 0.0, 0
    m = lk.size
    known = np.empty(3 * m, np.complex128)
    for b in range(m):
        known[b] = lk[b]
        known[m + b] = lk[b] + 1j * height
        known[2 * m + b] = lk[b] - 1j * height
    corners = np.empty(4, np.complex128)
    corners[0] = eps + 1j * c
    corners[1] = rho + 1j * c
    corners[2] = rho + 1j * (c + height)
    corners[3] = eps + 1j * (c + height)
    za = np.empty(4, np.complex128)
    zb = np.empty(4, np.complex128)
    for e in range(4):
        d = corners[(e + 1) % 4] - corners[e]
        za[e] = corners[e] + d * 0.0
        zb[e] = corners[e] + d * 1.0
    status, wind, est = winding(za, zb, known, tol, max_levels, max_bad, gx, gwk, gwg, k, w, J, I, G, C1, C3,
                                alpha)
    if status != 0:
        return 1, empty, emptyV, 0.0, 0
    inside = 0
    for b in range(3 * m):
        z = known[b]
        if z.real > eps and z.real < rho and z.imag > c and z.imag < c + height:
            inside += 1
    count = int(np.round(wind))
    if abs(wind - count) > 1e-6 or abs(est - count) > 0.5 or count + inside < 0:
        return 1, empty, emptyV, 0.0, 0
    n_up = 0
    for b in range(m):
        if lk[b].real > margin:
            n_up += 1
    if count + inside != n_up:
        return 1, empty, emptyV, 0.0, 0
    return 0, lk, Vk, c, count + inside


# ---------------------------------------------------------------------- the harmonic balance
@_jit
def _cubic_samples(x, E, kappa, B, want_J):
    """The stretching cubic κ(ψᵀBψ)Bψ at the samples ψ(θ_t) = E x (``Stretching.force``) and, if
    ``want_J``, its tangent κ[(ψᵀBψ)B + 2(Bψ)(Bψ)ᵀ] (``Stretching.tangent``): (n_t, N), (n_t, N, N)."""
    N = B.shape[0]
    nt, M = E.shape
    psi = np.zeros((nt, N))
    for t in range(nt):
        for j in range(N):
            acc = 0.0
            for q in range(M):
                acc += E[t, q] * x[j * M + q]
            psi[t, j] = acc
    f = np.empty((nt, N))
    Jt = np.empty((nt, N, N))
    Bp = np.empty(N)
    for t in range(nt):
        for l in range(N):
            acc = 0.0
            for i in range(N):
                acc += psi[t, i] * B[i, l]
            Bp[l] = acc
        st = 0.0
        for i in range(N):
            st += psi[t, i] * Bp[i]
        for i in range(N):
            f[t, i] = kappa * st * Bp[i]
            if want_J:
                for l in range(N):
                    Jt[t, i, l] = kappa * (st * B[i, l] + 2.0 * Bp[i] * Bp[l])
    return f, Jt


@_jit
def hb_evaluate(x, Omega, F, nu, E, P, trig, fvec, I, G, C1, C3, alpha, kappa, B, want_J, want_dO):
    """The harmonic-balance residual R(x) = L(Ω)x + N(x) − F̄f, its Jacobian ∂R/∂x (if
    ``want_J``), ∂R/∂Ω (if ``want_dO``) and the scale of its terms, as ``HBSystem.evaluate``
    and ``HBSystem.dlinear_dOmega`` compute them (:mod:`fracpipe.hb.residual`): returns
    (R, J, R_Ω, scale), J of shape (0, 0) and R_Ω zero when not asked for.

    ``E`` (n_t, M) and ``P`` (M, n_t) are the synthesis and analysis matrices, ``trig`` (2, 2H+1,
    n_t) the cosines and sines of the harmonics 0 … 2H at the samples, ``fvec`` (N, M)
    the force per unit F̄, ν = ``nu`` the period; the cubic is κ(ψᵀBψ)Bψ (``Stretching``)."""
    N = I.shape[0]
    nt, M = E.shape
    H = (M - 1) // 2
    n = N * M
    w = Omega / nu
    Lx = np.zeros(n)
    Rp = np.zeros(n)
    J = np.zeros((n, n)) if want_J else np.zeros((0, 0))
    for j in range(N):                                   # harmonic 0: the static stiffness
        acc = 0.0
        for m in range(N):
            acc += C1[j, m] * x[m * M]
            if want_J:
                J[j * M, m * M] = C1[j, m]
        Lx[j * M] = acc
    for kk in range(1, H + 1):
        s = 1j * kk * w
        sa = _power(s, alpha)
        for j in range(N):
            ra, rb = j * M + kk, j * M + H + kk
            for m in range(N):
                ca, cb = m * M + kk, m * M + H + kk
                frac = sa * C3[j, m]
                L = s * s * I[j, m] + s * G[j, m] + C1[j, m] + frac
                A, Bi = L.real, L.imag
                Lx[ra] += A * x[ca] + Bi * x[cb]
                Lx[rb] += -Bi * x[ca] + A * x[cb]
                if want_J:
                    J[ra, ca] = A
                    J[ra, cb] = Bi
                    J[rb, ca] = -Bi
                    J[rb, cb] = A
                if want_dO:
                    dL = (2.0 * s * I[j, m] + G[j, m] + alpha * frac / s) * (1j * kk / nu)
                    Rp[ra] += dL.real * x[ca] + dL.imag * x[cb]
                    Rp[rb] += -dL.imag * x[ca] + dL.real * x[cb]
    f, Jt = _cubic_samples(x, E, kappa, B, want_J)         # the cubic at the samples (AFT)
    R = np.empty(n)
    big_l = 0.0
    big_n = 0.0
    big_f = 0.0
    for j in range(N):
        for p in range(M):
            acc = 0.0
            for t in range(nt):
                acc += P[p, t] * f[t, j]
            r = j * M + p
            fv = F * fvec[j, p]
            R[r] = Lx[r] + acc - fv
            big_l = max(big_l, abs(Lx[r]))
            big_n = max(big_n, abs(acc))
            big_f = max(big_f, abs(fv))
    if want_J:
        # the projection of ∂N/∂ψ(θ) from its harmonics 0 … 2H (exact at the samples: products
        # of cosines and sines are sums of cosines and sines of p ± q ≤ 2H)
        Cr = np.empty(2 * H + 1)
        Sr = np.empty(2 * H + 1)
        for j in range(N):
            for m in range(N):
                for r in range(2 * H + 1):
                    ac = 0.0
                    asn = 0.0
                    for t in range(nt):
                        ac += trig[0, r, t] * Jt[t, j, m]
                        asn += trig[1, r, t] * Jt[t, j, m]
                    Cr[r] = ac / nt
                    Sr[r] = asn / nt
                o, c = j * M, m * M
                J[o, c] += Cr[0]
                for q in range(1, H + 1):
                    J[o, c + q] += Cr[q]
                    J[o, c + H + q] += Sr[q]
                    J[o + q, c] += 2.0 * Cr[q]
                    J[o + H + q, c] += 2.0 * Sr[q]
                for p in range(1, H + 1):
                    for q in range(1, H + 1):
                        d = p - q
                        cd = Cr[abs(d)]
                        sd = Sr[d] if d >= 0 else -Sr[-d]
                        J[o + p, c + q] += cd + Cr[p + q]
                        J[o + p, c + H + q] += Sr[p + q] - sd
                        J[o + H + p, c + q] += Sr[p + q] + sd
                        J[o + H + p, c + H + q] += cd - Cr[p + q]
    scale = max(big_l, big_f, big_n, 1e-300)
    return R, J, Rp, scale


#: the real systems of the harmonic balance (Newton's method, the continuation's bordered
#: systems) above this size go to LAPACK (``np.linalg.solve`` in compiled code), the smaller
#: ones to the compiled LU (time of the compiled LU over LAPACK's, one core, side by side:
#: 0.87, 1.16, 2.45, 3.29 and 7.40 at n = 16, 32, 64, 100 and 400)
LAPACK_MIN_N = 32


# LAPACK's dgesv as numba's own np.linalg.solve calls it (numba's external function, resolved
# in numba's helper library when a cached kernel loads), without the generic overload around
# it: the same factorisation on the same Fortran-ordered copy, so the same bits, and several
# seconds less to compile on a fresh checkout (benchmarks/bench_compile.py)
_xgesv = _numba_linalg._LAPACK().numba_xgesv(nb.types.float64)
_KIND_D = ord("d")


@_jit
def _lapack_solve(A, rhs):
    """``rhs[:] = np.linalg.solve(A, rhs)`` (as numba computes it) for a real square ``A`` and a
    vector ``rhs``; False where numba's solve raises (a non-finite entry, an exactly singular A)."""
    n = A.shape[0]
    for i in range(n):
        if not math.isfinite(rhs[i]):
            return False
        for j in range(n):
            if not math.isfinite(A[i, j]):
                return False
    a = np.empty((n, n)).T                   # Fortran order, as numba's solve copies it
    for i in range(n):
        for j in range(n):
            a[i, j] = A[i, j]
    b = np.empty(n)
    for i in range(n):
        b[i] = rhs[i]
    ipiv = np.empty(n, np.int32)
    r = _xgesv(_KIND_D, n, 1, a.ctypes, n, ipiv.ctypes, b.ctypes, n)
    if r != 0:
        return False
    for i in range(n):
        rhs[i] = b[i]
    return True


@_jit
def _dense_solve(A, rhs):
    """Solve A d = rhs in place in ``rhs`` (``A`` is overwritten), by LAPACK above
    :data:`LAPACK_MIN_N` unknowns and by the compiled LU below; False if A is exactly singular."""
    n = A.shape[0]
    if n > LAPACK_MIN_N:
        return _lapack_solve(A, rhs)
    piv = np.empty(n, np.int64)
    if not _lu(A, piv):
        return False
    _lu_solve(A, piv, rhs.reshape(n, 1))
    return True


@_jit
def _bordered_solve(Rx, Rp, xs, ps, last, rhs):
    """Solve [Rx·xs, Rp·ps; lastᵀ] d = rhs (the bordered system of the continuation, in the
    scaled unknowns) in place in ``rhs``; False if it is exactly singular."""
    n = Rx.shape[0]
    A = np.empty((n + 1, n + 1))
    for i in range(n):
        for j in range(n):
            A[i, j] = Rx[i, j] * xs
        A[i, n] = Rp[i] * ps
    for j in range(n + 1):
        A[n, j] = last[j]
    return _dense_solve(A, rhs)


@_jit
def hb_newton(x0, Omega, F, tol, maxiter, nu, E, P, trig, fvec, I, G, C1, C3, alpha, kappa, B):
    """Damped Newton iterations on R(x) = 0 at fixed (Ω, F̄), as ``solve.newton`` does them: the
    Newton step, halved up to 12 times until the scaled residual ‖R‖∞/scale falls (or is below
    ``tol``).  Returns (status, x, scaled residual, iterations): status 0 converged, 1 not within
    ``maxiter`` steps, 2 no step along the Newton direction lowers the residual, 3 an exactly
    singular Jacobian (the NumPy path takes least squares there)."""
    n = x0.size
    x = x0.copy()
    R, J, _, sc = hb_evaluate(x, Omega, F, nu, E, P, trig, fvec, I, G, C1, C3, alpha, kappa, B, bool(True),
                              bool(False))
    rr = _maxabs(R) / sc
    dx = np.empty(n)
    xn = np.empty(n)
    for it in range(maxiter):
        if rr <= tol:
            return 0, x, rr, it
        for i in range(n):
            dx[i] = -R[i]
        if not _dense_solve(J, dx):
            return 3, x, rr, it
        t = 1.0
        accepted = False
        for _ in range(12):
            for i in range(n):
                xn[i] = x[i] + t * dx[i]
            Rn, Jn, _, scn = hb_evaluate(xn, Omega, F, nu, E, P, trig, fvec, I, G, C1, C3, alpha, kappa, B,
                                         bool(True), bool(False))
            rrn = _maxabs(Rn) / scn
            if math.isfinite(rrn) and (rrn < rr or rrn <= tol):
                accepted = True
                break
            t *= 0.5
        if not accepted:
            return 2, x, rr, it
        for i in range(n):
            x[i] = xn[i]
        R, J, rr = Rn, Jn, rrn
    return (0 if rr <= tol else 1), x, rr, maxiter


@_jit
def _maxabs(v):
    """max |v_i|, NaN if any v_i is NaN (as NumPy's max)."""
    big = 0.0
    for i in range(v.size):
        a = abs(v[i])
        if a != a:
            return a
        if a > big:
            big = a
    return big


@_jit
def hb_correct(z_pred, t, xs, ps, tol, maxiter, in_F, Omega, F, nu, E, P, trig, fvec, I, G, C1, C3, alpha,
               kappa, B):
    """The corrector of the continuation (``continuation.continue_curve``) in Ω, or in F̄ if
    ``in_F`` (then ∂R/∂F̄ = −f): Newton's method on [R(x, p) = 0; t·(z − z_pred) = 0] in the
    scaled unknowns z = (x/xs, p/ps), from the predictor ``z_pred``, the other of (Ω, F̄) held
    at its given value.  Returns (status, z, iterations, scaled residual, ∂R/∂x, ∂R/∂p):
    status 0 converged (the derivatives at z), 1 not converged in ``maxiter`` steps, 2 a
    singular or non-finite step."""
    n = z_pred.size - 1
    z = z_pred.copy()
    x = np.empty(n)
    rr = np.inf
    rhs = np.empty(n + 1)
    for it in range(maxiter):
        for i in range(n):
            x[i] = z[i] * xs
        if in_F:
            R, J, Rp, sc = hb_evaluate(x, Omega, z[n] * ps, nu, E, P, trig, fvec, I, G, C1, C3, alpha, kappa,
                                       B, bool(True), bool(False))
            M = fvec.shape[1]
            for j in range(fvec.shape[0]):
                for q in range(M):
                    Rp[j * M + q] = -fvec[j, q]
        else:
            R, J, Rp, sc = hb_evaluate(x, z[n] * ps, F, nu, E, P, trig, fvec, I, G, C1, C3, alpha, kappa, B,
                                       bool(True), bool(True))
        rr = _maxabs(R) / sc
        g = 0.0
        for i in range(n + 1):
            g += t[i] * (z[i] - z_pred[i])
        if rr <= tol and abs(g) <= 1e-12:
            return 0, z, it, rr, J, Rp
        for i in range(n):
            rhs[i] = -R[i]
        rhs[n] = -g
        if not _bordered_solve(J, Rp, xs, ps, t, rhs):
            return 2, z, it, np.inf, J, Rp
        for i in range(n + 1):
            z[i] += rhs[i]
            if not math.isfinite(z[i]):
                return 2, z, it, np.inf, J, Rp
    return 1, z, maxiter, rr, np.zeros((0, 0)), np.zeros(0)


@_jit
def hb_tangent(Rx, Rp, xs, ps, t_prev):
    """The unit tangent of the branch at a point with derivatives (Rx, Rp): the solution of
    [Rx·xs, Rp·ps; t_prevᵀ] t = (0, …, 0, 1), normalised; (t, ok)."""
    n = Rx.shape[0]
    rhs = np.zeros(n + 1)
    rhs[n] = 1.0
    if not _bordered_solve(Rx, Rp, xs, ps, t_prev, rhs):
        return rhs, False
    nrm = 0.0
    for i in range(n + 1):
        nrm += rhs[i] * rhs[i]
    nrm = math.sqrt(nrm)
    for i in range(n + 1):
        rhs[i] /= nrm
    return rhs, True


@_jit
def _largest_harmonics(x, N, H):
    """(top, last, even) of the unknowns ``x`` (N modes, harmonics 0 … H): the largest |c_k| of
    all harmonics, of the two highest (k = H − 1 and H) and of the even k = 0, 2, 4, …; NaN, all
    three, when one is; |c_0| = |a_0|, |c_k| = hypot(a_k, b_k) (within a few ulps of
    ``numpy.abs`` of the complex c_k)."""
    M = 2 * H + 1
    top = 0.0
    last = 0.0
    even = 0.0
    for j in range(N):
        for q in range(H + 1):
            c = abs(x[j * M]) if q == 0 else math.hypot(x[j * M + q], x[j * M + H + q])
            if c != c:
                return math.nan, math.nan, math.nan
            if c > top:
                top = c
            if q >= H - 1 and c > last:
                last = c
            if q % 2 == 0 and c > even:
                even = c
    return top, last, even


@_jit
def harmonic_tail(x, N, H):
    """``solve._tail`` of the unknowns ``x`` (N modes, harmonics 0 … H): the largest |c_k| of the
    two highest harmonics (k = H − 1 and H) over the largest |c_k| of all, 0 when every one is
    0, NaN when one is (:func:`_largest_harmonics`)."""
    top, last, _ = _largest_harmonics(x, N, H)
    if top != top:
        return math.nan
    if top == 0.0:
        return 0.0
    return last / top


@_jit
def harmonic_parity(x, N, H):
    """(top, even) of the unknowns ``x``, as ``stability._hill`` tests whether a state has odd
    harmonics only: the largest |c_k| of all and of the even k (:func:`_largest_harmonics`;
    only compared with 1e-12·top); NaN, both, when one is."""
    top, _, even = _largest_harmonics(x, N, H)
    return top, even


@_jit
def hill_coupling(x, k, E, trig, kappa, B):
    """The coupling of Hill's problem, Ĵ_{k_a − k_b} in block (a, b) (zero where |k_a − k_b| > 2H),
    shape (K·N, K·N), from the harmonic-balance unknowns ``x`` (``stability._hill``): Ĵ_m are
    the harmonics of ∂N/∂ψ(ψ*(θ)) at the samples, (1/n_t)Σ_t J(θ_t) e^{−imθ_t}, as NumPy's FFT
    gives them, and Ĵ_{−m} their conjugates (J is real)."""
    N = B.shape[0]
    nt, M = E.shape
    H = (M - 1) // 2
    _, Jt = _cubic_samples(x, E, kappa, B, bool(True))
    Jm = np.empty((2 * H + 1, N, N), np.complex128)
    for m in range(2 * H + 1):
        for i in range(N):
            for l in range(N):
                acc = 0j
                for t in range(nt):
                    acc += Jt[t, i, l] * complex(trig[0, m, t], -trig[1, m, t])
                Jm[m, i, l] = acc / nt
    K = k.size
    out = np.zeros((K * N, K * N), np.complex128)
    for a in range(K):
        for b in range(K):
            d = k[a] - k[b]
            if abs(d) > 2 * H:
                continue
            for i in range(N):
                for l in range(N):
                    v = Jm[abs(d), i, l]
                    out[a * N + i, b * N + l] = v if d >= 0 else v.conjugate()
    return out
