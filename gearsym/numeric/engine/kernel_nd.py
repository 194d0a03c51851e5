"""The compiled exact-switching kernel for n coordinates (state dimension d = 2n), with tangent.

The one-coordinate kernel (:mod:`gearsym.numeric.engine.kernel`) is the specialised fast path for
n = 1; this one serves every model with n > 1.  Both step with the same propagator tables
(:mod:`gearsym.numeric.engine.propagator`, d x d blocks) and the same idea: on sub-step ``j`` in region
``r`` the trajectory is a *virtual initial state* ``y`` at ``t_j`` and

    x(s) = Phi_{r,j}(s) y + c_{r,j}(s),     0 <= s <= h,

a polynomial in s.  Region ``r`` is a product of the elements' branches,
``r = sum_e b_e 3^(E-1-e)`` with ``b_e = 0`` (element e in drive-side contact,
``delta_e > b+``), ``1`` (in the gap) or ``2`` (back side, ``delta_e < -b-``), where
``delta_e = l_e . q`` (the order of :func:`gearsym.symbolic.regions.symbolic_model`).

Crossing detection is the one-coordinate kernel's, applied to every element's deflection
``delta_e(s) = l_e . q(s)`` (itself a polynomial in s): a step is taken on the fast path only
when, for every element, ``delta_e`` ends inside the element's current branch and both
``delta_e'`` and ``delta_e''`` have the same sign at both ends of the step; then ``delta_e`` is
monotone on the step and cannot cross and come back.  ``delta_e''`` is a combination of the
model's modes and harmonics, whose rates are bounded by :func:`gearsym.numeric.engine.propagator.rate_scale`;
the tables take ``h <= 0.3 / rate``, so ``delta_e''`` cannot change sign twice in a step.
Otherwise each element whose deflection is not proved inside its branch by a coefficient bound
is searched for its first crossing on the pieces between the roots of ``delta_e''`` and
``delta_e'`` (:func:`gearsym.numeric.engine.kernel._find_crossing`), and the earliest crossing over all
elements is taken.  The step then continues from the crossing in the new region, so two elements
crossing inside one step are both found, in time order; an element that sits on its boundary
while another crosses is treated like any other (its branch is the one its flow heads into).

At a crossing of element e at ``x*`` from region r into r' the tangent is mapped by the general
saltation matrix

    S = I + (F^(r')(t*, x*) - F^(r)(t*, x*)) grad(h)^T / (grad(h) . F^(r)(t*, x*)),
    grad(h) = (l_e, 0),   grad(h) . F^(r) = delta_e'(t*),

with both fields evaluated from the model's own harmonic tables A, W (the jump is zero for a
continuous field and S = I to rounding).  The new virtual state solves
``Phi_{r',j}(s*) y' = x* - c_{r',j}(s*)`` (LU with partial pivoting).

The forcing part ``c`` of the tables depends on each trajectory's load and forcing; it is
assembled for a region when the trajectory first enters it (a model with E elements has 3^E
regions and a trajectory visits few of them).

Status codes are those of the one-coordinate kernel: 0 ok, 1 unbounded growth, 2 chattering
(more than ``MAX_SEGMENTS`` crossings inside one step), 3 crossing buffer overflow.
"""

from __future__ import annotations

import math

import numpy as np
from ...cache import configure_numba

configure_numba()  # numba's cache files go to the user's cache directory, never the package

from numba import njit  # noqa: E402

from ...labels import BRANCH_BITS, CODES_PER_ELEMENT, TRANSITION_OFFSET  # noqa: E402
from ...status import STATUS_CHATTER, STATUS_CROSS_OVERFLOW, STATUS_DIVERGED, STATUS_OK  # noqa: E402
from .kernel import (  # noqa: E402
    CHEAP_MARGIN, CNT_BOUND, CNT_CHEAP, CNT_CROSS, CNT_EARLY, CNT_FAST, CNT_NONE, CNT_POLY, CNT_PROVED,
    CNT_RESTART, CNT_SALT, CNT_STEPS, MAX_SEGMENTS, _bracket_root, _count_step, _find_crossing_poly,
    _horner, _horner_d, _horner_dd, _quadratic_inside, _range_inside,
)

#: Crossing-code offset of each branch change (old, new) of one element (code = 4 e + offset),
#: -1 where no crossing changes the branch so (gearsym.labels.TRANSITION_OFFSET).
_OFFSET = np.full((3, 3), -1, dtype=np.int64)
for (_old, _new), _off in TRANSITION_OFFSET.items():
    _OFFSET[_old, _new] = _off


@njit(cache=True, inline="always")
def _branch_bounds(gaps, e, b):
    """(lo, hi) of element e's deflection in branch b (0 '+', 1 gap, 2 '-')."""
    if b == 0:
        return gaps[e, 0], np.inf
    if b == 1:
        return -gaps[e, 1], gaps[e, 0]
    return -np.inf, -gaps[e, 1]


@njit(cache=True)
def _deflection_row(L, e, src, h, out):
    """out[k] = l_e . src[k, :n] (the deflection of element e in Taylor coefficients ``src``
    (K+1, >= n)); returns (the row's delta_e'' at s = h, sum_{k>=1} |out[k]| h^k, the same sum
    over k >= 3)."""
    n = L.shape[1]
    dd = 0.0
    hk = 1.0
    dev = 0.0
    dev3 = 0.0
    hp = 1.0
    for k in range(src.shape[0]):
        acc = 0.0
        for i in range(n):
            acc += L[e, i] * src[k, i]
        out[k] = acc
        if k >= 2:
            dd += (k * (k - 1)) * hk * acc
            hk *= h
        if k >= 1:
            hp *= h
            term = abs(acc) * hp
            dev += term
            if k >= 3:
                dev3 += term
    return dd, dev, dev3


@njit(cache=True)
def _assemble_phi(phi_t, L, r, h, Lp, Lpdd, Bp):
    """Deflection rows of region r's tables: Lp[r, j, e, :, k] = l_e . (rows q of phi_t[r, j, k])
    (the order k last: a polynomial build is d passes over contiguous coefficients),
    Lpdd[r, j, e, 0] the row giving delta_e''(0) / 2 (a copy of Lp[r, j, e, :, 2]) and
    Lpdd[r, j, e, 1] the row giving delta_e''(h): the fast path's rows side by side in one
    contiguous block per sub-step; Bp[r, j, e, 0, b] = sum_{k>=1} |Lp[r, j, e, b, k]| h^k and
    Bp[r, j, e, 1, b] the same over k >= 3 (all per state component of y; they bound delta_e's
    deviation from its start and from its quadratic Taylor part, see :func:`integrate_one_nd`)."""
    M, d = phi_t.shape[1], phi_t.shape[3]
    E = L.shape[0]
    for j in range(M):
        for e in range(E):
            for b in range(d):
                dd, dev, dev3 = _deflection_row(L, e, phi_t[r, j, :, :, b], h, Lp[r, j, e, b])
                Lpdd[r, j, e, 0, b] = Lp[r, j, e, b, 2]
                Lpdd[r, j, e, 1, b] = dd
                Bp[r, j, e, 0, b] = dev
                Bp[r, j, e, 1, b] = dev3


@njit(cache=True)
def _assemble(resp_t, W, L, r, j, ct, cH, Lc, Lcdd, Bc, h):
    """Sub-step j of region r: ct[r, j] = sum_q resp_t[r, j, :, q] @ W[r, q], its value at s = h,
    and its deflections Lc[r, j, e, k] = l_e . (q rows of ct[r, j, k]), with Lcdd[r, j, e, 0] =
    Lc[r, j, e, 2] and Lcdd[r, j, e, 1] the delta_e'' part at h (as :func:`_assemble_phi`'s rows)
    and Bc[r, j, e, 0] = sum_{k>=1} |Lc[r, j, e, k]| h^k, Bc[r, j, e, 1] the same over k >= 3.

    Filled per sub-step, not per region: a trajectory visits a contact region only at the few
    sub-steps of a period where it is in contact, and each fill reads resp_t[r, j] (Q d^2 (K+1)
    numbers, 13 KiB for the bearing model; a whole region is 0.8 MiB).  The numbers are those of
    a whole-region fill (each sub-step's are computed alone either way)."""
    K1, Q, d = resp_t.shape[2], resp_t.shape[3], resp_t.shape[4]
    K = K1 - 1
    E = L.shape[0]
    # only the nonzero forcing terms (a model's forcing acts on the velocity rows, and not every
    # harmonic term carries one: 6 of 18 on the bearing model).  The same bits as the full sum:
    # acc starts at +0 and never becomes -0 (a sum that cancels exactly is +0), so adding a
    # product with a zero factor (+-0, the tables being finite) leaves it as it is.
    qs = np.empty(Q * d, dtype=np.int64)
    bs = np.empty(Q * d, dtype=np.int64)
    nz = 0
    for q in range(Q):
        for b in range(d):
            if W[r, q, b] != 0.0:
                qs[nz] = q
                bs[nz] = b
                nz += 1
    for k in range(K1):
        for a in range(d):
            acc = 0.0
            for i in range(nz):
                acc += resp_t[r, j, k, qs[i], a, bs[i]] * W[r, qs[i], bs[i]]
            ct[r, j, k, a] = acc
    for a in range(d):
        p = ct[r, j, K, a]
        for k in range(K - 1, -1, -1):
            p = p * h + ct[r, j, k, a]
        cH[r, j, a] = p
    for e in range(E):
        dd, dev, dev3 = _deflection_row(L, e, ct[r, j], h, Lc[r, j, e])
        Lcdd[r, j, e, 0] = Lc[r, j, e, 2]
        Lcdd[r, j, e, 1] = dd
        Bc[r, j, e, 0] = dev
        Bc[r, j, e, 1] = dev3


@njit(cache=True)
def end_values(phi_t, h):
    """Phi_{r,j}(h) and its s-derivative, (R, M, d, d) each (trajectory-independent)."""
    R, M, K1, d = phi_t.shape[0], phi_t.shape[1], phi_t.shape[2], phi_t.shape[3]
    K = K1 - 1
    phiH = np.zeros((R, M, d, d))
    dphiH = np.zeros((R, M, d, d))
    for r in range(R):
        for j in range(M):
            for a in range(d):
                for b in range(d):
                    p = phi_t[r, j, K, a, b]
                    dp = K * phi_t[r, j, K, a, b]
                    for k in range(K - 1, -1, -1):
                        p = p * h + phi_t[r, j, k, a, b]
                        if k >= 1:
                            dp = dp * h + k * phi_t[r, j, k, a, b]
                    phiH[r, j, a, b] = p
                    dphiH[r, j, a, b] = dp
    return phiH, dphiH


@njit(cache=True, inline="always")
def _mat_at(phi_t, r, j, K, s, out):
    """out = Phi_{r,j}(s) by Horner on the matrix Taylor coefficients.

    The d^2 Horner chains run side by side (the order loop outside, the entries inside, over the
    contiguous block ``phi_t[r, j, k]``): each entry sees the same operations in the same order
    as a chain of its own, so the bits are those of entry-by-entry Horner, but the chains no
    longer wait on each other's multiply-add latency."""
    d = out.shape[0]
    dd = d * d
    # flat views of the contiguous d x d blocks: one loop of d^2 independent chains, with no
    # 5-index address arithmetic per entry (the same operations per entry, so the same bits)
    tab = phi_t[r, j].reshape(phi_t.shape[2], dd)
    o = out.reshape(dd)
    for i in range(dd):
        o[i] = tab[K, i]
    for k in range(K - 1, -1, -1):
        for i in range(dd):
            o[i] = o[i] * s + tab[k, i]


@njit(cache=True, inline="always")
def _vec_at(ct, r, j, K, s, out):
    """out = c_{r,j}(s), its d Horner chains side by side as in :func:`_mat_at`."""
    d = out.shape[0]
    for a in range(d):
        out[a] = ct[r, j, K, a]
    for k in range(K - 1, -1, -1):
        for a in range(d):
            out[a] = out[a] * s + ct[r, j, k, a]


@njit(cache=True, inline="always")
def _solve(Am, B, work):
    """Solve Am X = B in place of B (d x m) by LU with partial pivoting; Am is copied to work."""
    d = Am.shape[0]
    m = B.shape[1]
    for a in range(d):
        for b in range(d):
            work[a, b] = Am[a, b]
    for c in range(d):
        p = c
        big = abs(work[c, c])
        for a in range(c + 1, d):
            if abs(work[a, c]) > big:
                big = abs(work[a, c])
                p = a
        if p != c:
            for b in range(d):
                tmp = work[c, b]
                work[c, b] = work[p, b]
                work[p, b] = tmp
            for b in range(m):
                tmp = B[c, b]
                B[c, b] = B[p, b]
                B[p, b] = tmp
        piv = work[c, c]
        for a in range(c + 1, d):
            f = work[a, c] / piv
            if f != 0.0:
                for b in range(c + 1, d):
                    work[a, b] -= f * work[c, b]
                for b in range(m):
                    B[a, b] -= f * B[c, b]
    for c in range(d - 1, -1, -1):
        for b in range(m):
            acc = B[c, b]
            for a in range(c + 1, d):
                acc -= work[c, a] * B[a, b]
            B[c, b] = acc / work[c, c]


@njit(cache=True)
def _field(A, W, r, t, omega, x, out):
    """F^(r)(t, x) = sum_q beta_q(t) (A[r, q] x + W[r, q]) over the harmonic basis."""
    Q, d = A.shape[1], A.shape[2]
    for a in range(d):
        out[a] = 0.0
    for q in range(Q):
        if q == 0:
            beta = 1.0
        else:
            m = (q + 1) // 2
            beta = math.cos(m * omega * t) if q % 2 == 1 else math.sin(m * omega * t)
        for a in range(d):
            acc = W[r, q, a]
            for b in range(d):
                acc += A[r, q, a, b] * x[b]
            out[a] += beta * acc


@njit(cache=True, inline="always")
def _delta_poly(Lp, Lc, r, j, K, y, e, dc):
    """Taylor coefficients of delta_e(s) = l_e . q(s) on sub-step j in region r.

    dc[k] = Lc[.., k] + sum_b Lp[.., b, k] y_b, summed in the order of b for each k; the loop over
    k is innermost (contiguous, its K + 1 sums side by side), the same operations per k as one
    sum after another, so the same bits."""
    d = y.shape[0]
    for k in range(K + 1):
        dc[k] = Lc[r, j, e, k]
    for b in range(d):
        yb = y[b]
        for k in range(K + 1):
            dc[k] += Lp[r, j, e, b, k] * yb


@njit(cache=True, inline="always")
def _ensure(phi_t, resp_t, W, L, r, j, h, ct, cH, Lc, Lcdd, Bc, ready_c, Lp, Lpdd, Bp, ready_p):
    """Fill region r's direction tables on its first use and its forcing tables of sub-step j on
    theirs (``ready_p[r]``, ``ready_c[r, j]``)."""
    if not ready_p[r]:
        _assemble_phi(phi_t, L, r, h, Lp, Lpdd, Bp)
        ready_p[r] = True
    if not ready_c[r, j]:
        _assemble(resp_t, W, L, r, j, ct, cH, Lc, Lcdd, Bc, h)
        ready_c[r, j] = True


@njit(cache=True)
def _labels_of(x, acc, L, gaps, pow3, n):
    """Region index of a state; on a boundary the branch the element's flow heads into.

    ``acc`` are the accelerations q'' (from any field that agrees on the boundary; only their
    sign along l_e matters when delta_e' = 0); a state at rest on a boundary goes to the gap.
    """
    E = L.shape[0]
    r = 0
    for e in range(E):
        dl = 0.0
        dv = 0.0
        da = 0.0
        for i in range(n):
            dl += L[e, i] * x[i]
            dv += L[e, i] * x[n + i]
            da += L[e, i] * acc[i]
        bp, bm = gaps[e, 0], gaps[e, 1]
        if dl > bp:
            b = 0
        elif dl < -bm:
            b = 2
        elif dl == bp and (dv > 0.0 or (dv == 0.0 and da > 0.0)):
            b = 0
        elif dl == -bm and (dv < 0.0 or (dv == 0.0 and da < 0.0)):
            b = 2
        else:
            b = 1
        r += b * pow3[e]
    return r


@njit(cache=True)
def _start_record(x, L, n, r, pow3, dext, R):
    """Start of recording at state x in region r: extremes of delta_e := delta_e(x); the bits
    (element-branch bits, region bits) to set."""
    eb = 0
    for e in range(L.shape[0]):
        dl = 0.0
        for i in range(n):
            dl += L[e, i] * x[i]
        dext[e, 0] = dl
        dext[e, 1] = dl
        eb |= 1 << (BRANCH_BITS * e + (r // pow3[e]) % 3)
    return eb, (1 << r) if R <= 52 else 0


@njit(cache=True)
def integrate_one_nd(
    phi_t, phiH, resp_t, A, W, L, gaps, h, omega, t_off, x0, g0, s0, n_steps, rec_from,
    tangent, qr_every_period, stop_code, stop_count, blowup,
    strobe, cross, lyap_hist, dense, out_state, out_tan, out_info, dext,
    ct, cH, Lc, Lcdd, Bc, ready_c, Lp, Lpdd, Bp, ready_p, cnt,
):
    """Integrate one trajectory of an n-coordinate model (see the module docstring).

    Arrays written: ``strobe (n_rec, d)`` states at period ends; ``cross (cap, 2 + d)`` rows
    (t, code, x*); ``dense (cap, 1 + d)`` rows (t, x) at recorded step ends; ``out_state (d + 2)``
    = (x, t, region); ``out_tan (d, d)``; ``lyap_hist (n, d)`` cumulative log R_ii;
    ``dext (E, 2)`` the exact extremes of every delta_e over the recorded part; ``out_info`` =
    (status, n_strobe, n_cross, steps done, n_dense, element-branch bits (bit 3 e + b),
    region bits (R <= 52, else 0), then the d Lyapunov sums).  The remaining arguments are work
    arrays of region tables filled on first entry (``ready_c`` (R, M) must be all False on the call,
    ``ready_p`` may carry over between trajectories with the same directions L).  ``cnt``: None
    (counting compiled out) or the counters of :mod:`gearsym.numeric.engine.kernel` (``CNT_*``);
    here the segment-loop passes CNT_FAST .. CNT_NONE and CNT_CHEAP count per element tested,
    CNT_CROSS the crossings located (the earliest element's), CNT_SALT the saltations through the
    tangent.

    On a transient sub-step (not recording), an element off the fast path -- or, after a
    crossing, any element -- whose deflection ends inside its branch is first tried with the
    bound tables (they bound all of [0, h])
    Bp[r, j, e, 0, b] = sum_{k>=1} |Lp[r, j, e, b, k]| h^k and Bc[r, j, e, 0] (the same of Lc):
    |delta_e(s) - l_e . y| <= (sum_b |y_b| Bp[r, j, e, 0, b] + Bc[r, j, e, 0]) * CHEAP_MARGIN
    proves it crossing-free with no polynomial built (CNT_CHEAP); where that fails (the
    deflection turns in the step) its quadratic Taylor part with the orders >= 3 bounded by
    Bp[.., 1, b], Bc[.., 1] is tried (:func:`gearsym.numeric.engine.kernel._quadratic_inside`).
    The outcome is the search's 'no crossing' and nothing else depends on it off the record, so
    the results are the same bits.
    """
    R, M, K1, d = phi_t.shape[0], phi_t.shape[1], phi_t.shape[2], phi_t.shape[3]
    K = K1 - 1
    n = d // 2
    E = L.shape[0]
    pow3 = np.empty(E, dtype=np.int64)
    p3 = 1
    for e in range(E - 1, -1, -1):
        pow3[e] = p3
        p3 *= 3
    y = np.empty(d)
    xe = np.empty(d)
    xs = np.empty(d)
    cv = np.empty(d)
    f_old = np.empty(d)
    f_new = np.empty(d)
    P = np.empty((d, d))
    work = np.empty((d, d))
    Yv = np.eye(d)
    T = np.empty((d, d))
    rhs = np.empty((d, d + 1))
    dc = np.empty(K1)
    blab = np.empty(E, dtype=np.int64)
    blo = np.empty(E)
    bhi = np.empty(E)

    # ---- initial region and virtual state
    j = g0 % M
    t0 = t_off + g0 * h + s0
    for a in range(d):
        xs[a] = x0[a]
    # provisional region: elements on a boundary in their gap (the fields agree there when the
    # velocity along l_e is zero, the only case where the acceleration decides)
    r = 0
    for e in range(E):
        dl = 0.0
        for i in range(n):
            dl += L[e, i] * xs[i]
        b = 0 if dl > gaps[e, 0] else (2 if dl < -gaps[e, 1] else 1)
        r += b * pow3[e]
    _field(A, W, r, t0, omega, xs, f_old)
    r = _labels_of(xs, f_old[n:], L, gaps, pow3, n)
    # each element's branch and its bounds, kept with r (changed only at a crossing): no integer
    # division per element and pass
    for e in range(E):
        blab[e] = (r // pow3[e]) % 3
        blo[e], bhi[e] = _branch_bounds(gaps, e, blab[e])
    _ensure(phi_t, resp_t, W, L, r, j, h, ct, cH, Lc, Lcdd, Bc, ready_c, Lp, Lpdd, Bp, ready_p)
    _mat_at(phi_t, r, j, K, s0, P)
    _vec_at(ct, r, j, K, s0, cv)
    for a in range(d):
        rhs[a, 0] = xs[a] - cv[a]
        for b in range(d):
            rhs[a, 1 + b] = 1.0 if a == b else 0.0
    _solve(P, rhs, work)
    for a in range(d):
        y[a] = rhs[a, 0]
        if tangent:
            for b in range(d):
                Yv[a, b] = rhs[a, 1 + b]
    s_start = s0

    status = STATUS_OK
    n_strobe = 0
    n_cross = 0
    n_stop = 0
    n_per = 0
    n_dense = 0
    cap = cross.shape[0]
    ebits = 0
    rbits = 0
    lyap = np.zeros(d)
    recording = g0 >= rec_from
    for e in range(E):
        dext[e, 0] = np.inf
        dext[e, 1] = -np.inf

    if recording:
        eb, rb = _start_record(xs, L, n, r, pow3, dext, R)
        ebits |= eb
        rbits |= rb
    done = 0
    stopped = False
    for a in range(d):
        xe[a] = xs[a]
    t_end = t0
    for step in range(n_steps):
        g = g0 + step
        if step == 0:
            j = g % M
        else:
            j += 1
            if j == M:
                j = 0
            _ensure(phi_t, resp_t, W, L, r, j, h, ct, cH, Lc, Lcdd, Bc, ready_c, Lp, Lpdd, Bp, ready_p)
        if g == rec_from and not recording:
            recording = True
            if tangent:
                for a in range(d):
                    for b in range(d):
                        Yv[a, b] = 1.0 if a == b else 0.0
            eb, rb = _start_record(y, L, n, r, pow3, dext, R)
            ebits |= eb
            rbits |= rb
        nseg = 0
        if cnt is not None:
            cnt[CNT_STEPS] += 1
            poly_used = False
        while True:
            for a in range(d):
                acc = cH[r, j, a]
                for b in range(d):
                    acc += phiH[r, j, a, b] * y[b]
                xe[a] = acc
            # earliest crossing over the elements in (s_start, h]
            s_best = -1.0
            e_best = -1
            b_best = 0
            val_best = 0.0
            for e in range(E):
                be = blab[e]
                elo = blo[e]
                ehi = bhi[e]
                de = 0.0
                for i in range(n):
                    de += L[e, i] * xe[i]
                inside = elo < de < ehi
                if inside:
                    # velocity and acceleration of delta_e at both ends of the step
                    if s_start == 0.0:
                        v0 = 0.0
                        v1 = 0.0
                        for i in range(n):
                            v0 += L[e, i] * y[n + i]
                            v1 += L[e, i] * xe[n + i]
                        a0 = Lcdd[r, j, e, 0]
                        a1 = Lcdd[r, j, e, 1]
                        for b in range(d):
                            a0 += Lpdd[r, j, e, 0, b] * y[b]
                            a1 += Lpdd[r, j, e, 1, b] * y[b]
                        if v0 * v1 > 0.0 and a0 * a1 > 0.0:
                            if cnt is not None:
                                cnt[CNT_FAST] += 1
                            if recording:
                                if de < dext[e, 0]:
                                    dext[e, 0] = de
                                if de > dext[e, 1]:
                                    dext[e, 1] = de
                            continue
                    if not recording:
                        # a transient sub-step (no extremes wanted): delta_e(0) = l_e . y
                        # (the tables' order 0 is I, the forcing's 0) and
                        # |delta_e(s) - delta_e(0)| <= sum_b |y_b| Bp_b + Bc on all of [0, h]
                        # prove most elements inside their branch without building the
                        # polynomial -- after a crossing too (s_start > 0: the bound covers
                        # [s_start, h] and y is the new region's virtual state)
                        de0 = 0.0
                        for i in range(n):
                            de0 += L[e, i] * y[i]
                        dev = Bc[r, j, e, 0]
                        for b in range(d):
                            dev += abs(y[b]) * Bp[r, j, e, 0, b]
                        dev *= CHEAP_MARGIN
                        if de0 - dev > elo and de0 + dev < ehi:
                            if cnt is not None:
                                cnt[CNT_CHEAP] += 1
                            continue
                        # where the deflection turns in the step: its quadratic part
                        # delta_e(0) + c_1 s + c_2 s^2 (the order-1 and order-2 coefficients
                        # from the deflection rows) and the orders >= 3
                        c1 = Lc[r, j, e, 1]
                        c2 = Lcdd[r, j, e, 0]
                        rest3 = Bc[r, j, e, 1]
                        for b in range(d):
                            c1 += Lp[r, j, e, b, 1] * y[b]
                            c2 += Lpdd[r, j, e, 0, b] * y[b]
                            rest3 += abs(y[b]) * Bp[r, j, e, 1, b]
                        if _quadratic_inside(de0, c1, c2, h, rest3, elo, ehi):
                            if cnt is not None:
                                cnt[CNT_CHEAP] += 1
                            continue
                if cnt is not None:
                    cnt[CNT_POLY] += 1
                    poly_used = True
                _delta_poly(Lp, Lc, r, j, K, y, e, dc)
                if inside and s_start > 0.0:
                    # just after a crossing (of this or another element): monotone to the end?
                    v_s, a_s = _horner_dd(dc, K, s_start, 1)
                    v_h, a_h = _horner_dd(dc, K, h, 1)
                    if v_s * v_h > 0.0 and a_s * a_h > 0.0:
                        if cnt is not None:
                            cnt[CNT_EARLY] += 1
                        if recording:
                            if de < dext[e, 0]:
                                dext[e, 0] = de
                            if de > dext[e, 1]:
                                dext[e, 1] = de
                        continue
                if cnt is not None:
                    cnt[CNT_BOUND] += 1
                if _range_inside(dc, K, s_start, h, elo, ehi):
                    if cnt is not None:
                        cnt[CNT_PROVED] += 1
                    if recording:
                        vp = _horner_d(dc, K, s_start, 1)
                        vq = _horner_d(dc, K, h, 1)
                        ue = de
                        if vp * vq < 0.0:
                            ue = _horner(dc, K, _bracket_root(dc, K, s_start, h, vp, 1, 0.0, vp, vq, cnt, False))
                        dext[e, 0] = min(dext[e, 0], ue, de)
                        dext[e, 1] = max(dext[e, 1], ue, de)
                    continue
                sc, bval, dirn, pmin, pmax = _find_crossing_poly(dc, K, s_start, h, elo, ehi, cnt, False)
                if cnt is not None and sc < 0.0:
                    cnt[CNT_NONE] += 1
                if recording:
                    dext[e, 0] = min(dext[e, 0], pmin)
                    dext[e, 1] = max(dext[e, 1], pmax)
                if sc >= 0.0 and (s_best < 0.0 or sc < s_best):
                    s_best = sc
                    e_best = e
                    b_best = be - 1 if dirn > 0 else be + 1
                    val_best = bval
            if s_best < 0.0:
                break
            if cnt is not None:
                cnt[CNT_CROSS] += 1
            # ---- crossing of element e_best at local time s_best through delta = val_best
            sc = s_best
            e = e_best
            _mat_at(phi_t, r, j, K, sc, P)
            _vec_at(ct, r, j, K, sc, cv)
            for a in range(d):
                acc = cv[a]
                for b in range(d):
                    acc += P[a, b] * y[b]
                xs[a] = acc
            # put delta_e exactly on its boundary (a correction of rounding size along l_e)
            dl = 0.0
            l2 = 0.0
            for i in range(n):
                dl += L[e, i] * xs[i]
                l2 += L[e, i] * L[e, i]
            corr = (val_best - dl) / l2
            for i in range(n):
                xs[i] += corr * L[e, i]
            rn = r + (b_best - blab[e]) * pow3[e]
            code = CODES_PER_ELEMENT * e + _OFFSET[blab[e], b_best]
            tc = t_off + g * h + sc
            if recording:
                if n_cross < cap:
                    cross[n_cross, 0] = tc
                    cross[n_cross, 1] = code
                    for a in range(d):
                        cross[n_cross, 2 + a] = xs[a]
                    n_cross += 1
                elif status == STATUS_OK and cap > 0:
                    status = STATUS_CROSS_OVERFLOW
                ebits |= 1 << (BRANCH_BITS * e + b_best)
                if R <= 52:
                    rbits |= 1 << rn
            if tangent:
                # T = S Phi_r(sc) Yv,  S = I + (F_new - F_old) grad(h)^T / (grad(h) . F_old)
                for a in range(d):
                    for b in range(d):
                        acc = 0.0
                        for c in range(d):
                            acc += P[a, c] * Yv[c, b]
                        T[a, b] = acc
                if cnt is not None:
                    cnt[CNT_SALT] += 1
                _field(A, W, r, tc, omega, xs, f_old)
                _field(A, W, rn, tc, omega, xs, f_new)
                gf = 0.0
                for i in range(n):
                    gf += L[e, i] * f_old[i]
                for b in range(d):
                    gt = 0.0
                    for i in range(n):
                        gt += L[e, i] * T[i, b]
                    if gt != 0.0:
                        w = gt / gf
                        for a in range(d):
                            T[a, b] += (f_new[a] - f_old[a]) * w
            r = rn
            blab[e] = b_best
            blo[e], bhi[e] = _branch_bounds(gaps, e, b_best)
            if cnt is not None:
                cnt[CNT_RESTART] += 1
            _ensure(phi_t, resp_t, W, L, r, j, h, ct, cH, Lc, Lcdd, Bc, ready_c, Lp, Lpdd, Bp, ready_p)
            _mat_at(phi_t, r, j, K, sc, P)
            _vec_at(ct, r, j, K, sc, cv)
            m = d + 1 if tangent else 1
            for a in range(d):
                rhs[a, 0] = xs[a] - cv[a]
                if tangent:
                    for b in range(d):
                        rhs[a, 1 + b] = T[a, b]
            _solve(P, rhs[:, :m], work)
            for a in range(d):
                y[a] = rhs[a, 0]
                if tangent:
                    for b in range(d):
                        Yv[a, b] = rhs[a, 1 + b]
            s_start = sc
            if recording and stop_code >= 0 and code == stop_code:
                n_stop += 1
                if n_stop >= stop_count:
                    for a in range(d):
                        xe[a] = xs[a]
                    t_end = tc
                    stopped = True
                    if tangent:
                        for a in range(d):
                            for b in range(d):
                                out_tan[a, b] = T[a, b]
                    break
            nseg += 1
            if nseg > MAX_SEGMENTS:
                status = STATUS_CHATTER
                break
        if cnt is not None:
            _count_step(cnt, nseg > 0 or stopped, poly_used)
        if stopped or status == STATUS_CHATTER:
            done = step + 1
            break
        # ---- end of step: the real state at t_{j+1}
        if tangent:
            for a in range(d):
                for b in range(d):
                    acc = 0.0
                    for c in range(d):
                        acc += phiH[r, j, a, c] * Yv[c, b]
                    T[a, b] = acc
            for a in range(d):
                for b in range(d):
                    Yv[a, b] = T[a, b]
        big = 0.0
        for a in range(d):
            y[a] = xe[a]
            if not abs(xe[a]) < blowup:
                big = 1.0
        s_start = 0.0
        t_end = t_off + (g + 1) * h
        done = step + 1
        if big > 0.0:
            status = STATUS_DIVERGED
            break
        if recording and n_dense < dense.shape[0]:
            dense[n_dense, 0] = t_end
            for a in range(d):
                dense[n_dense, 1 + a] = y[a]
            n_dense += 1
        if j == M - 1 and recording:
            if n_strobe < strobe.shape[0]:
                for a in range(d):
                    strobe[n_strobe, a] = y[a]
                n_strobe += 1
            if tangent and qr_every_period:
                # modified Gram-Schmidt QR of the tangent; log R_ii accumulate
                for c in range(d):
                    for c2 in range(c):
                        proj = 0.0
                        for a in range(d):
                            proj += Yv[a, c2] * Yv[a, c]
                        for a in range(d):
                            Yv[a, c] -= proj * Yv[a, c2]
                    nrm = 0.0
                    for a in range(d):
                        nrm += Yv[a, c] * Yv[a, c]
                    nrm = math.sqrt(nrm)
                    lyap[c] += math.log(nrm)
                    for a in range(d):
                        Yv[a, c] /= nrm
                if n_per < lyap_hist.shape[0]:
                    for c in range(d):
                        lyap_hist[n_per, c] = lyap[c]
                n_per += 1
    if tangent and not stopped:
        for a in range(d):
            for b in range(d):
                out_tan[a, b] = Yv[a, b]
    for a in range(d):
        out_state[a] = xe[a]
    out_state[d] = t_end
    out_state[d + 1] = r
    out_info[0] = status
    out_info[1] = n_strobe
    out_info[2] = n_cross
    out_info[3] = done
    out_info[4] = n_dense
    out_info[5] = ebits
    out_info[6] = rbits
    for c in range(d):
        out_info[7 + c] = lyap[c]


@njit(cache=True)
def integrate_batch_nd(
    phi_t, phiH, resp_t, A, W, L, gaps, h, omega, t_off, x0, g0, s0, n_steps, rec_from, tangent,
    qr_every_period, stop_code, stop_count, blowup,
    strobe, cross, lyap_hist, dense, out_state, out_tan, out_info, dext,
    ct, cH, Lc, Lcdd, Bc, ready_c, Lp, Lpdd, Bp, ready_p, W_fill, L_fill, cnt,
):
    """:func:`integrate_one_nd` over a batch: W (B, R, Q, d), L (B, E, n), gaps (B, E, 2),
    x0 (B, d), g0, s0, rec_from (B,); the output arrays have a leading batch axis; ``cnt`` None
    or the counters every trajectory adds to.

    ``phiH`` is :func:`end_values` of ``phi_t`` and the work tables (ct .. ready_p, see
    :func:`integrate_one_nd`) belong to the caller, who keeps them with ``phi_t`` across calls
    (:func:`workspace`): a region's tables are filled once for the W and L they were filled
    with (``W_fill``, ``L_fill``) and refilled when a trajectory brings another, so a call that
    repeats the last call's parameters -- each Newton step of a shooting or curve corrector --
    fills none (the same numbers either way: a fill is a function of phi_t, resp_t, W and L)."""
    E = L.shape[1]
    for b in range(x0.shape[0]):
        same_l = True
        for e in range(E):
            for i in range(L.shape[2]):
                if L[b, e, i] != L_fill[e, i]:
                    same_l = False
        same_w = same_l
        if same_w:
            Wb = W[b].ravel()
            Wf = W_fill.ravel()
            for i in range(Wb.shape[0]):
                if Wb[i] != Wf[i]:  # NaN differs from everything: refilled
                    same_w = False
                    break
        if not same_l:
            ready_p[:] = False
            L_fill[:, :] = L[b]
        if not same_w:
            ready_c[:] = False
            W_fill[:, :, :] = W[b]
        integrate_one_nd(
            phi_t, phiH, resp_t, A, W[b], L[b], gaps[b], h, omega, t_off, x0[b], g0[b],
            s0[b], n_steps, rec_from[b], tangent, qr_every_period, stop_code, stop_count, blowup,
            strobe[b], cross[b], lyap_hist[b], dense[b], out_state[b], out_tan[b], out_info[b],
            dext[b], ct, cH, Lc, Lcdd, Bc, ready_c, Lp, Lpdd, Bp, ready_p, cnt,
        )


class Workspace:
    """The n-D kernel's per-tables state kept across calls (:func:`workspace`): ``phiH`` and the
    region work tables of :func:`integrate_batch_nd`, with the W and L they were filled for
    (NaN / empty at first, so the first trajectory fills what it visits)."""

    def __init__(self, phi_t, h, E, Q):
        R, M, K1, d = phi_t.shape[0], phi_t.shape[1], phi_t.shape[2], phi_t.shape[3]
        self.shape = (E, Q)  # elements and harmonic terms the work tables are sized for
        self.phiH = end_values(phi_t, h)[0]
        self.arrays = (
            np.empty((R, M, K1, d)), np.empty((R, M, d)), np.empty((R, M, E, K1)),
            np.empty((R, M, E, 2)), np.empty((R, M, E, 2)), np.zeros((R, M), dtype=np.bool_),
            np.empty((R, M, E, d, K1)), np.empty((R, M, E, 2, d)), np.empty((R, M, E, 2, d)),
            np.zeros(R, dtype=np.bool_), np.full((R, Q, d), np.nan), np.full((E, d // 2), np.nan),
        )

    @property
    def nbytes(self) -> int:
        return self.phiH.nbytes + sum(a.nbytes for a in self.arrays)


def workspace(tab, E: int, Q: int) -> Workspace:
    """The :class:`Workspace` kept on the tables object ``tab`` for E elements and Q harmonic
    terms (made on first use; it lives and is evicted with the tables)."""
    ws = tab.__dict__.get("_nd_workspace")
    if ws is None or ws.shape != (E, Q):
        ws = Workspace(tab.phi_t, tab.h, E, Q)
        object.__setattr__(tab, "_nd_workspace", ws)
    return ws
