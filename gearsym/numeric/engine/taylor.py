"""The compiled Taylor recursion behind :func:`gearsym.numeric.engine.propagator.build_tables`.

For every region r and sub-step j it forms ``Z = [Phi | R_0 | .. | R_{Q-1}]`` order by order,

    A_m = sum_q B[j, q, m] A[r, q],    (k + 1) Z_{k+1} = sum_{m<=k} A_m Z_{k-m} + F_k,

``F_k`` being ``B[j, q, k]`` on the diagonal of block q (the module docstring of the propagator).
It does the same floating-point operations in the same order as the einsum recursion it
replaced (``tests/numeric/test_propagator.py`` keeps that one as a reference and asserts equal
bytes): each sum starts from +0.0 and adds its products with q, then m, then b ascending, one
rounding per product and per sum, no fused multiply-add (numba contracts nothing without
fastmath).  What it leaves out are products with a factor that is exactly zero: there a product
is +-0.0, and adding +-0.0 to a sum that started from +0.0 never changes it (such a sum is never
-0.0), so the tables keep the same bits.  The zeros are structural: A_m for m >= 1 reads only the
harmonics q >= 1 (the constant basis function has no higher Taylor coefficient), which a
clearance model has in its mesh stiffness alone, and A's upper half is the identity shift
u' = v.  On the bearing-clearance example this is ~34 M multiply-adds per new omega instead of
the einsum's 159 M, without the einsum's temporaries.
"""

from __future__ import annotations

import numpy as np

from ...cache import configure_numba

configure_numba()  # numba's cache files go to the user's cache directory, never the package

from numba import njit  # noqa: E402


@njit(cache=True)
def taylor_tables(B, A, phi_t, resp_t):  # pragma: no cover - compiled
    """Fill ``phi_t`` (R, M, K+1, d, d) and ``resp_t`` (R, M, K+1, Q, d, d) from the basis
    coefficients ``B`` (M, Q, K+1) and the harmonic split ``A`` (R, Q, d, d).

    Layout for speed (each measured on the bearing example): the recursion is run per region
    and per column block (Phi, R_0, .., R_{Q-1}; the columns of Z do not mix), so a block's
    Taylor coefficients (K+1, d, d, M) stay in the L2 cache, with the sub-steps j innermost so
    that every multiply-add is a vector operation over j with the same control flow in every
    lane; the copy into the tables' (j, k, a, c) order goes eight sub-steps (one cache line of
    the scratch) at a time.
    """
    R, Q, d = A.shape[0], A.shape[1], A.shape[2]
    M, K1 = B.shape[0], B.shape[2]
    Bt = np.empty((Q, K1, M))  # B with the sub-steps last
    for j in range(M):
        for q in range(Q):
            for m in range(K1):
                Bt[q, m, j] = B[j, q, m]
    # columns b of row a that can be nonzero: in A_0 (any harmonic) and in A_m, m >= 1 (q >= 1)
    cols = np.empty((2, d, d), dtype=np.int64)
    ncol = np.empty((2, d), dtype=np.int64)
    Am = np.empty((K1, d, d, M))
    Z = np.empty((K1, d, d, M))
    for r in range(R):
        for a in range(d):
            n0 = 0
            n1 = 0
            for b in range(d):
                first = A[r, 0, a, b] != 0.0
                later = False
                for q in range(1, Q):
                    if A[r, q, a, b] != 0.0:
                        later = True
                if first or later:
                    cols[0, a, n0] = b
                    n0 += 1
                if later:
                    cols[1, a, n1] = b
                    n1 += 1
            ncol[0, a] = n0
            ncol[1, a] = n1
        # A_m[a, b, j] = sum_q B[j, q, m] A[r, q, a, b], at the (a, b) the recursion reads
        for m in range(K1):
            p = 0 if m == 0 else 1
            for a in range(d):
                for t in range(ncol[p, a]):
                    b = cols[p, a, t]
                    for j in range(M):
                        Am[m, a, b, j] = 0.0
                    for q in range(Q):
                        aq = A[r, q, a, b]
                        for j in range(M):
                            Am[m, a, b, j] += Bt[q, m, j] * aq
        for blk in range(Q + 1):  # column block: 0 is Phi, 1 + q is R_q
            Z[0] = 0.0
            if blk == 0:
                for i in range(d):
                    Z[0, i, i, :] = 1.0
            for k in range(K1 - 1):
                for a in range(d):
                    for c in range(d):
                        for j in range(M):
                            Z[k + 1, a, c, j] = 0.0
                    for m in range(k + 1):
                        p = 0 if m == 0 else 1
                        for t in range(ncol[p, a]):
                            b = cols[p, a, t]
                            for c in range(d):
                                for j in range(M):
                                    Z[k + 1, a, c, j] += Am[m, a, b, j] * Z[k - m, b, c, j]
                    if blk > 0:  # F_k: B[j, q, k] on the diagonal of R_q
                        for j in range(M):
                            Z[k + 1, a, a, j] += Bt[blk - 1, k, j]
                    for c in range(d):
                        for j in range(M):
                            Z[k + 1, a, c, j] = Z[k + 1, a, c, j] / (k + 1)
            # (k, a, c, j) -> the tables' (j, k, a, c), a cache line of eight j at a time
            for j0 in range(0, M, 8):
                j1 = min(j0 + 8, M)
                for k in range(K1):
                    for a in range(d):
                        if blk == 0:
                            for c in range(d):
                                for j in range(j0, j1):
                                    phi_t[r, j, k, a, c] = Z[k, a, c, j]
                        else:
                            for c in range(d):
                                for j in range(j0, j1):
                                    resp_t[r, j, k, blk - 1, a, c] = Z[k, a, c, j]
