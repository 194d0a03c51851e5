"""The compiled exact-switching kernel (numba): one trajectory, step by step, with its tangent.

Data it steps with are the tables of :mod:`gearsym.numeric.engine.propagator`.  A trajectory in region
``r`` over sub-step ``j`` is held as a *virtual initial state* ``y``: the state at ``t_j`` from
which region r's flow passes through the current state.  Then for ``0 <= s <= h``::

    x(s) = Phi_{r,j}(s) y + c_{r,j}(s),     c_{r,j}(s) = sum_q R_{r,j,q}(s) W[r, q],

a polynomial in s known to ~1e-16.  After a crossing at ``s*`` into region ``r'`` the virtual
state becomes ``y' = Phi_{r',j}(s*)^{-1} (x* - c_{r',j}(s*))`` and the same step continues; the
tangent is carried the same way, ``Yv' = Phi_{r'}(s*)^{-1} S Phi_r(s*) Yv``, with the saltation
matrix ``S = I + (f+ - f-) grad(h)^T / (grad(h) . f-)`` whose field jump ``f+ - f-`` comes from
the symbolically derived jump tables (identically zero for the paper's model, so ``S = I``
exactly; with damping only in contact the jump is ``-+ c u'`` and S is a shear).

The regions are the intervals of u between the model's boundary values (any number of them,
from any number of clearance elements on the one coordinate); region r is ``lo < u < hi`` with
``(lo, hi) = _region_bounds(bnd, r)``, two scalars the kernel holds while the trajectory is in r.

Crossing detection never misses a crossing: a step is taken on the fast
path only when its end lies in the same region, the velocity u' has the same sign at both ends
and the acceleration u'' has the same sign at both ends.  Then u' is monotone on the step, so u'
has no root and u is monotone: no crossing can hide inside.  That u'' keeps its sign rests on the
step length: inside a region u'' is a combination of the state (which moves at the model's
natural rate sqrt(k_max / m) and damping rate c / m) and of the forcing and stiffness harmonics
(rates up to H omega); the tables take ``h <= 0.3 / rho`` with rho the largest of these
(:func:`gearsym.numeric.engine.propagator.rate_scale`, derived from each model's own coefficients), so u'' turns
by at most 0.3 rad of its fastest oscillation within a step and cannot change sign twice.
Every other step is split at the roots of u'' and u' (found on the Taylor polynomial) into
pieces on which u is monotone, and each piece is tested for a sign change of u minus the
region's bounds; this is what catches a short excursion across a boundary and back inside one
step.  Crossing times are found on the polynomial to ~1e-16 in s by a bracketed root search:
Halley's iteration from one Horner pass with derivatives (this kernel; about two evaluations
per root), Newton's for the n-D kernel (:func:`_bracket_root`).  Transient sub-steps that the
fast test rejects are first offered to a coefficient bound from the end-value tables
(``CHEAP_MARGIN``), which proves most of them crossing-free without building the polynomial.

Status codes: 0 ok, 1 unbounded growth (|u| or |u'| beyond ``blowup``), 2 more than
``MAX_SEGMENTS`` crossings inside one step (chattering), 3 crossing buffer overflow (the
trajectory is fine; some crossings were not stored).
"""

from __future__ import annotations

import math

import numpy as np
from ...cache import configure_numba

configure_numba()  # numba's cache files go to the user's cache directory, never the package

from numba import njit  # noqa: E402

# Helpers marked inline="always" are inlined into their callers in numba's IR.  A call from a
# numba function that passes arrays marshals each array's whole struct (seven words) through the
# stack and checks an error status on return; on the crossing path, which calls a helper at
# every phase, that was a large part of a crossing's cost (the paper model's diagram: 1,015 ns
# per trajectory-period with the calls, 917 ns inlined; the n-D kernel, with kernel_nd's helpers
# inlined too: 32.0 us -> 25.8 us per period of the bearing model).  The operations and their
# order are unchanged (no fast-math, no contraction), so the results are the same bits.  Only
# helpers with one or two call sites are inlined: _bracket_root and the Horner helpers, called
# from many sites, stay calls (inlining them too gained nothing measurable and added ~15 s to
# the first compilation; as marked, it is ~6 s more).

from ...status import STATUS_CHATTER, STATUS_CROSS_OVERFLOW, STATUS_DIVERGED, STATUS_OK  # noqa: E402,F401

MAX_SEGMENTS = 16

# In-kernel counters (issue 24 item 1).  Every kernel entry point takes a last argument ``cnt``:
# ``None`` compiles the counting out (numba prunes the ``cnt is not None`` branches of a NoneType
# argument before typing, so that specialisation is today's code), an int64 array of
# ``N_COUNTERS`` entries compiles the counting specialisation, which adds to it.  Work, not
# recording: everything from the first step is counted, transient included.
#   sub-steps by path: CNT_STEPS all; CNT_STEP_FAST proved crossing-free from the end values
#   alone; CNT_STEP_POLY needed a polynomial but had no crossing; CNT_STEP_CROSS had >= 1.
#   passes of the segment loop (one per sub-step plus one per crossing): CNT_FAST the end-value
#   test (for n-D: per element); CNT_EARLY the monotone test just after a crossing; CNT_PROVED
#   the coefficient bound; CNT_NONE a crossing search that found none; CNT_CROSS a located
#   crossing.  work: CNT_POLY polynomial builds; CNT_BOUND bound tests; CNT_BRACKET bracketed
#   root searches; CNT_NEWTON their iterations; CNT_RESTART virtual-state restarts after a
#   crossing; CNT_SALT saltation matrices applied to the tangent (S != I).  CNT_CHEAP: passes of
#   the segment loop (transient sub-steps; for n-D: per element) proved crossing-free by the
#   end-value tables' bound alone (n-D: the deflection bound tables'), with no polynomial built.
#   root searches by what they look for, beside the crossings: CNT_SPLIT_A a root of u'' (a
#   crossing search splitting its step), CNT_SPLIT_V a root of u' (the same), CNT_EXTREME the
#   exact extreme of a recorded step proved crossing-free.
CNT_STEPS = 0
CNT_STEP_FAST = 1
CNT_STEP_POLY = 2
CNT_STEP_CROSS = 3
CNT_FAST = 4
CNT_EARLY = 5
CNT_PROVED = 6
CNT_NONE = 7
CNT_CROSS = 8
CNT_POLY = 9
CNT_BOUND = 10
CNT_BRACKET = 11
CNT_NEWTON = 12
CNT_RESTART = 13
CNT_SALT = 14
CNT_CHEAP = 15
CNT_SPLIT_A = 16
CNT_SPLIT_V = 17
CNT_EXTREME = 18
N_COUNTERS = 19
COUNTER_NAMES = (
    "steps", "steps_fast", "steps_poly", "steps_cross",
    "fast", "early_exit", "bound_proved", "search_none", "crossings",
    "poly_builds", "bound_tests", "root_brackets", "newton_iterations", "restarts", "saltations",
    "cheap_proved", "split_a", "split_v", "extreme_roots",
)

# Regions are the intervals of u between the boundary values ``bnd`` (descending, R-1 of them):
# region r is (bnd[r], bnd[r-1]) with bnd[-1] = +inf, bnd[R-1] = -inf (for the paper: 0 = D1, u > 1;
# 1 = D2, |u| < 1; 2 = D3, u < -1).  Crossing boundary b downward (region b -> b+1) has code 2b,
# upward (b+1 -> b) code 2b+1 (as gearsym.symbolic.regions: 0 dD12, 1 dD21, 2 dD23, 3 dD32).


@njit(cache=True)
def _count_step(cnt, crossed, poly_used):
    """Count a finished sub-step by its path: a crossing located, else a polynomial built, else fast."""
    if crossed:
        cnt[CNT_STEP_CROSS] += 1
    elif poly_used:
        cnt[CNT_STEP_POLY] += 1
    else:
        cnt[CNT_STEP_FAST] += 1


@njit(cache=True)
def region_of(u, v, a, bnd, tie):
    """Region index of a state; on a boundary, the region the flow is heading into.

    ``tie[b]`` is the region taken on boundary b when u' = u'' = 0 (the gap side).
    """
    r = 0
    for b in range(bnd.shape[0]):
        if u < bnd[b]:
            r = b + 1
        elif u == bnd[b]:
            if v > 0.0 or (v == 0.0 and a > 0.0):
                return b
            if v < 0.0 or (v == 0.0 and a < 0.0):
                return b + 1
            return tie[b]
        else:
            break
    return r


@njit(cache=True, inline="always")
def _power(s, k):
    """s**k for an integer k >= 0 by repeated squaring (a fixed sequence of multiplications)."""
    p = 1.0
    q = s
    while k > 0:
        if k & 1:
            p *= q
        q *= q
        k >>= 1
    return p


@njit(cache=True)
def _horner(c, K, s):
    p = c[K]
    for k in range(K - 1, -1, -1):
        p = p * s + c[k]
    return p


@njit(cache=True)
def _horner_d(c, K, s, d):
    """d-th derivative (d = 1, 2, 3) of the polynomial with coefficients c at s."""
    p = 0.0
    if d == 1:
        for k in range(K, 0, -1):
            p = p * s + k * c[k]
    elif d == 2:
        for k in range(K, 1, -1):
            p = p * s + (k * (k - 1)) * c[k]
    else:
        for k in range(K, 2, -1):
            p = p * s + (k * (k - 1) * (k - 2)) * c[k]
    return p


@njit(cache=True)
def _gtaylor(c, K, s, d, target):
    """(G0, G1, G2, G3): the Taylor coefficients at s of g = (u - target, u' or u'') / d!
    (d = 0, 1, 2), g(s + e) = G0 + G1 e + G2 e^2 + G3 e^3 + ..., from one Horner pass with
    derivatives (the chains p_m = u^(m)(s) / m! side by side: synthetic division)."""
    p0 = c[K]
    p1 = 0.0
    p2 = 0.0
    p3 = 0.0
    p4 = 0.0
    p5 = 0.0
    if d == 0:
        for k in range(K - 1, -1, -1):
            p3 = p3 * s + p2
            p2 = p2 * s + p1
            p1 = p1 * s + p0
            p0 = p0 * s + c[k]
        return p0 - target, p1, p2, p3
    # d = 1, 2: the chains to p5 (for d = 1 the last one is not needed; its cost is one
    # independent multiply-add per order beside the others)
    for k in range(K - 1, -1, -1):
        p5 = p5 * s + p4
        p4 = p4 * s + p3
        p3 = p3 * s + p2
        p2 = p2 * s + p1
        p1 = p1 * s + p0
        p0 = p0 * s + c[k]
    if d == 1:
        return p1, 2.0 * p2, 3.0 * p3, 4.0 * p4
    return p2, 3.0 * p3, 6.0 * p4, 10.0 * p5


# Halley's step is taken only while |G0 G2 / G1^2| is below this (else Newton's), and the
# iteration stops on its own error estimate |c2^2 - c3| |step|^3 (c_k = G_k / G1, the cubic
# convergence constant) once the step is below HALLEY_SMALL_STEP and the estimate below
# ROOT_TOL (x max(1, |s|)): far below the rounding of g's evaluation, so what it returns is as
# accurate as the bracket's bisection limit, one evaluation sooner.
HALLEY_RATIO = 0.5
HALLEY_SMALL_STEP = 1.0e-5
ROOT_TOL = 1.0e-17


# Several Horner chains of one polynomial at one point, in one loop: each chain is exactly the
# arithmetic of :func:`_horner` / :func:`_horner_d` (the same operations in the same order, so
# the same bits), but they no longer wait on each other's multiply-add latency.


@njit(cache=True)
def _horner01(c, K, s):
    """(:func:`_horner`, :func:`_horner_d` d = 1) at s, side by side."""
    p0 = c[K]
    p1 = 0.0
    p1 = p1 * s + K * c[K]
    for k in range(K - 1, 0, -1):
        p0 = p0 * s + c[k]
        p1 = p1 * s + k * c[k]
    p0 = p0 * s + c[0]
    return p0, p1


@njit(cache=True)
def _falling(k, d):
    """k (k - 1) ... (k - d + 1), the integer :func:`_horner_d` multiplies c[k] by."""
    f = 1
    for i in range(d):
        f *= k - i
    return f


@njit(cache=True)
def _horner_dd(c, K, s, d):
    """(:func:`_horner_d` d, d + 1) at s for d >= 1, side by side."""
    p = 0.0
    q = 0.0
    for k in range(K, d, -1):
        p = p * s + _falling(k, d) * c[k]
        q = q * s + _falling(k, d + 1) * c[k]
    p = p * s + _falling(d, d) * c[d]
    return p, q


@njit(cache=True)
def _horner012(c, K, s):
    """(:func:`_horner`, :func:`_horner_d` d = 1, d = 2) at s, side by side."""
    p0 = c[K]
    p1 = 0.0
    p1 = p1 * s + K * c[K]
    p2 = 0.0
    p2 = p2 * s + (K * (K - 1)) * c[K]
    for k in range(K - 1, 1, -1):
        p0 = p0 * s + c[k]
        p1 = p1 * s + k * c[k]
        p2 = p2 * s + (k * (k - 1)) * c[k]
    p0 = p0 * s + c[1]
    p1 = p1 * s + 1 * c[1]
    p0 = p0 * s + c[0]
    return p0, p1, p2


@njit(cache=True)
def _fval(c, K, s, d, target):
    """(g, g') for g = u - target (d = 0), u' (d = 1) or u'' (d = 2): two Horner chains side by
    side (the bits of two passes)."""
    if d == 0:
        g, g1 = _horner01(c, K, s)
        return g - target, g1
    return _horner_dd(c, K, s, d)


@njit(cache=True, inline="always")
def _root_start(lo, hi, g_lo, g_hi):
    """A bracketed root search's first point: the secant point of (g_lo, g_hi) when they have
    opposite signs and it lies inside (lo, hi), else the midpoint."""
    s = 0.5 * (lo + hi)
    if g_lo * g_hi < 0.0:
        s = lo + (hi - lo) * g_lo / (g_lo - g_hi)
        if not (lo < s < hi):
            s = 0.5 * (lo + hi)
    return s


@njit(cache=True, inline="always")
def _root_step(s, g, g1, g2, g3, lo, hi, sign_lo, halley):
    """One iteration of a bracketed root search from g and its Taylor coefficients at s:
    (stop, point, lo, hi) -- the root when ``stop``, else the next point -- after narrowing the
    bracket by the sign of g (see :func:`_bracket_root`)."""
    if g == 0.0:
        return True, s, lo, hi
    if (g > 0.0) == (sign_lo > 0.0):
        lo = s
    else:
        hi = s
    if hi - lo <= 4.0e-16 * max(1.0, abs(hi)):
        return True, 0.5 * (lo + hi), lo, hi
    use_h = False
    step = 0.0
    if g1 != 0.0:
        # Halley's step g / (g1 (1 - t)), t = g g2 / g1^2, written with one division
        # (g g1 / (g1^2 - g g2)) and its test |t| < HALLEY_RATIO without one
        g11 = g1 * g1
        gg2 = g * g2
        use_h = halley and abs(gg2) < HALLEY_RATIO * g11
        step = g * g1 / (g11 - gg2) if use_h else g / g1
        sn = s - step
    else:
        sn = 0.5 * (lo + hi)
    if not (lo < sn < hi):
        sn = 0.5 * (lo + hi)
        use_h = False
    scale = max(1.0, abs(s))
    if abs(sn - s) <= 2.0e-16 * scale:
        return True, sn, lo, hi
    if use_h and abs(step) <= HALLEY_SMALL_STEP:
        # the error estimate |c2^2 - c3 / c1| |step|^3 (c_k = g_k / g1 ...) times g1^2, no division
        a3 = abs(step)
        if abs(g2 * g2 - g3 * g1) * (a3 * a3 * a3) <= ROOT_TOL * scale * g11:
            return True, sn, lo, hi
    return False, sn, lo, hi


@njit(cache=True)
def _bracket_root(c, K, lo, hi, sign_lo, d, target, g_lo, g_hi, cnt, halley):
    """Root of g in [lo, hi], g having sign ``sign_lo`` at lo and the other at hi.

    It starts from the secant point of (g_lo, g_hi) when they are given (both nonzero, opposite
    signs) and falls back to bisection whenever a step leaves the bracket.  ``halley`` True
    (the one-coordinate kernel): Halley's step from one evaluation of g, g', g'' (:func:`_gtaylor`;
    Newton's where Halley's denominator is small), stopped by its own error estimate.  False (the
    n-D kernel, whose results stay those of the earlier kernel): Newton on :func:`_fval`, until
    the step is below 2e-16.
    """
    if cnt is not None:
        cnt[CNT_BRACKET] += 1
    s = _root_start(lo, hi, g_lo, g_hi)
    for _ in range(200):
        if cnt is not None:
            cnt[CNT_NEWTON] += 1
        if halley:
            g, g1, g2, g3 = _gtaylor(c, K, s, d, target)
        else:
            g, g1 = _fval(c, K, s, d, target)
            g2 = 0.0
            g3 = 0.0
        stop, s, lo, hi = _root_step(s, g, g1, g2, g3, lo, hi, sign_lo, halley)
        if stop:
            return s
    return s


@njit(cache=True, inline="always")
def _gtaylor4(c, K, s):
    """(u(s), u'(s), u''(s)/2, u^(3)(s)/6, u^(4)(s)/24): the Taylor coefficients at s of the
    polynomial with coefficients c to order 4, from one Horner pass (the chains side by side)."""
    p0 = c[K]
    p1 = 0.0
    p2 = 0.0
    p3 = 0.0
    p4 = 0.0
    for k in range(K - 1, -1, -1):
        p4 = p4 * s + p3
        p3 = p3 * s + p2
        p2 = p2 * s + p1
        p1 = p1 * s + p0
        p0 = p0 * s + c[k]
    return p0, p1, p2, p3, p4


# The crossing time's u' and u'' come from the Taylor coefficients at the root search's last
# evaluation point when the root is nearer it than this (x max(1, |s|)); farther (a search that
# ran out of iterations) they are evaluated at the root.
TAYLOR_REACH = 1.0e-5


@njit(cache=True, inline="always")
def _inverse_hermite_start(lo, hi, g_lo, g_hi, v_lo, v_hi, a_lo, a_hi):
    """A crossing search's first point, in closed form: the inverse function s(g) of the monotone
    piece interpolated by the quintic Hermite polynomial in g on [g_lo, g_hi] from s, ds/dg = 1/g'
    and d2s/dg2 = -g''/g'^3 at both ends (g, g' = u', g'' = u'' there, which the one-coordinate
    kernel holds before it builds the polynomial), evaluated at g = 0.

    With the ends' u' away from zero its error is of the order of the interpolant's, far below
    1e-6 of a sub-step on the paper model, so the first Halley step from here meets the search's
    own error estimate: one pass over the degree-K polynomial instead of two.  Only the start
    changes (the caller falls back to the secant point when this one is not inside (lo, hi), and
    -1 is returned where u' at the ends does not have one sign); the root is still the
    polynomial's, to the search's tolerance."""
    if not v_lo * v_hi > 0.0:
        return -1.0  # u' vanishes at an end (a start at rest, a grazing): the secant point
    X = g_hi - g_lo
    t = -g_lo / X
    i0 = 1.0 / v_lo
    i1 = 1.0 / v_hi
    L = hi - lo
    d0 = X * i0
    d1 = X * i1
    e0 = -X * X * a_lo * i0 * i0 * i0
    e1 = -X * X * a_hi * i1 * i1 * i1
    t2 = t * t
    t3 = t2 * t
    omt = 1.0 - t
    # quintic Hermite basis on [0, 1] (values, first and second derivatives at both ends)
    h1 = t3 * (10.0 - 15.0 * t + 6.0 * t2)                 # value at 1 (value at 0: 1 - h1)
    hd0 = t * omt * omt * omt * (1.0 + 3.0 * t)            # t - 6t^3 + 8t^4 - 3t^5
    hd1 = -t3 * (4.0 - 7.0 * t + 3.0 * t2)                 # -4t^3 + 7t^4 - 3t^5
    he0 = 0.5 * t2 * omt * omt * omt                       # (t^2 - 3t^3 + 3t^4 - t^5) / 2
    he1 = 0.5 * t3 * omt * omt                             # (t^3 - 2t^4 + t^5) / 2
    return lo + L * h1 + d0 * hd0 + d1 * hd1 + e0 * he0 + e1 * he1


@njit(cache=True, inline="always")
def _search4(c, K, lo, hi, sign_lo, s, slope, target, cnt):
    """The Halley search of :func:`_bracket_root` from s with one :func:`_gtaylor4` per iteration,
    on g = u - target (``slope`` False) or g = u' (True: its Taylor coefficients 2 p2, 3 p3, 4 p4
    are :func:`_gtaylor`'s for d = 1, the same chains); returns (root, the last evaluation's
    point, its p0 .. p4) for the caller's values at the root."""
    if cnt is not None:
        cnt[CNT_BRACKET] += 1
    p0 = 0.0
    p1 = 0.0
    p2 = 0.0
    p3 = 0.0
    p4 = 0.0
    se = s
    for _ in range(200):
        if cnt is not None:
            cnt[CNT_NEWTON] += 1
        p0, p1, p2, p3, p4 = _gtaylor4(c, K, s)
        se = s
        if slope:
            stop, s, lo, hi = _root_step(s, p1, 2.0 * p2, 3.0 * p3, 4.0 * p4, lo, hi, sign_lo, True)
        else:
            stop, s, lo, hi = _root_step(s, p0 - target, p1, p2, p3, lo, hi, sign_lo, True)
        if stop:
            break
    return s, se, p0, p1, p2, p3, p4


@njit(cache=True, inline="always")
def _crossing_root(c, K, lo, hi, sign_lo, target, g_lo, g_hi, cnt, tay, s0=-1.0):
    """:func:`_bracket_root` (``d = 0``, ``halley``) for the root s* of u - target, started at
    ``s0`` when it lies in (lo, hi) (:func:`_inverse_hermite_start`), else at the secant point as
    :func:`_bracket_root` starts (then its iterates and its root).  It also writes tay[0] = u'(s*)
    and tay[1] = u''(s*), from the Taylor coefficients to order 4 that its last evaluation
    computed at a point s, |s* - s| below TAYLOR_REACH (the search stops when its step is tiny),
    so the terms left out are below |s* - s|^4 |u^(5)| / 24 -- the rounding of u' -- and no
    further pass over the polynomial is made.  tay[0] is the derivative of the order-K
    polynomial c, one order less than the tables' velocity row: the kernel adds that row's
    order-K term to it for the crossing state's u', and takes u'' from here for the signs that
    decide the rest of the step."""
    s = s0 if lo < s0 < hi else _root_start(lo, hi, g_lo, g_hi)
    root, se, _, g1, g2, g3, g4 = _search4(c, K, lo, hi, sign_lo, s, False, target, cnt)
    e = root - se
    if abs(e) <= TAYLOR_REACH * max(1.0, abs(root)):
        tay[0] = g1 + e * (2.0 * g2 + e * (3.0 * g3 + e * (4.0 * g4)))
        tay[1] = 2.0 * g2 + e * (6.0 * g3 + e * (12.0 * g4))
    else:
        tay[0] = _horner_d(c, K, root, 1)
        tay[1] = _horner_d(c, K, root, 2)
    return root


@njit(cache=True)
def _extreme_root(c, K, lo, hi, sign_lo, g_lo, g_hi, cnt):
    """(s*, u(s*)) at the root s* of u' in [lo, hi]: :func:`_bracket_root` (``d = 1``,
    ``halley``; the same iterates, so the same root: :func:`_gtaylor4`'s chains p1 .. p4 are
    :func:`_gtaylor`'s) with the extreme value u(s*) from the Taylor coefficients of its last
    evaluation (its chain p0 is computed anyway), as :func:`_crossing_root` does for u' and u'':
    no further pass over the polynomial."""
    s, se, p0, p1, p2, p3, p4 = _search4(c, K, lo, hi, sign_lo, _root_start(lo, hi, g_lo, g_hi),
                                         True, 0.0, cnt)
    e = s - se
    if abs(e) <= TAYLOR_REACH * max(1.0, abs(s)):
        return s, p0 + e * (p1 + e * (p2 + e * (p3 + e * p4)))
    return s, _horner(c, K, s)


@njit(cache=True, inline="always")
def _coef_rows(urow, r, j, y0, y1, K, uc):
    """uc = the Taylor coefficients of u(s) = (Phi_{r,j}(s) y + c_{r,j}(s))_0, from the rows
    ``urow[r, j]`` (:func:`_u_rows_into`): per coefficient Phi_k,00 y0 + Phi_k,01 y1 + c_k,0,
    over three contiguous rows."""
    for k in range(K + 1):
        uc[k] = urow[r, j, 0, k] * y0 + urow[r, j, 1, k] * y1 + urow[r, j, 2, k]


@njit(cache=True)
def _u_rows_into(phi_t, ct, urow, tables):
    """urow[r, j] = (Phi_{r,j,k,00}, Phi_{r,j,k,01}, c_{r,j,k,0}) over k, order innermost: the
    coefficients a polynomial build reads, contiguous (the tables hold them 4 and 2 numbers apart).
    ``tables``: write the rows of Phi (once per batch) as well as the forcing's (per trajectory)."""
    R, M, K1 = phi_t.shape[0], phi_t.shape[1], phi_t.shape[2]
    for r in range(R):
        for j in range(M):
            for k in range(K1):
                if tables:
                    urow[r, j, 0, k] = phi_t[r, j, k, 0, 0]
                    urow[r, j, 1, k] = phi_t[r, j, k, 0, 1]
                urow[r, j, 2, k] = ct[r, j, k, 0]


@njit(cache=True, inline="always")
def _row_at(phi_t, ct, r, j, K, y0, y1, s, a, d):
    """d-th derivative (d = 0, 1, 2) at s of row ``a`` of Phi_{r,j}(s) y + c_{r,j}(s), by Horner
    on its coefficients formed on the fly: the same numbers, term by term, as :func:`_horner` /
    :func:`_horner_d` on the built coefficients, without building them."""
    p = 0.0
    for k in range(K, d - 1, -1):
        ck = phi_t[r, j, k, a, 0] * y0 + phi_t[r, j, k, a, 1] * y1 + ct[r, j, k, a]
        if d == 0:
            p = ck if k == K else p * s + ck
        elif d == 1:
            p = p * s + k * ck
        else:
            p = p * s + (k * (k - 1)) * ck
    return p


@njit(cache=True)
def _phi_at(phi_t, r, j, K, s, out):
    """out = Phi_{r,j}(s) (2x2) by Horner on the matrix Taylor coefficients (the four chains in
    one loop, side by side)."""
    p00 = phi_t[r, j, K, 0, 0]
    p01 = phi_t[r, j, K, 0, 1]
    p10 = phi_t[r, j, K, 1, 0]
    p11 = phi_t[r, j, K, 1, 1]
    for k in range(K - 1, -1, -1):
        p00 = p00 * s + phi_t[r, j, k, 0, 0]
        p01 = p01 * s + phi_t[r, j, k, 0, 1]
        p10 = p10 * s + phi_t[r, j, k, 1, 0]
        p11 = p11 * s + phi_t[r, j, k, 1, 1]
    out[0, 0] = p00
    out[0, 1] = p01
    out[1, 0] = p10
    out[1, 1] = p11


@njit(cache=True, inline="always")
def _virtual_state(phi_t, ct, r, j, K, s, u, v, P, cv):
    """(y0, y1, det): the state at t_j from which region r's flow passes (u, v) at local time s.

    y = Phi_{r,j}(s)^{-1} ((u, v) - c_{r,j}(s)); leaves Phi_{r,j}(s) in P for the tangent update.
    """
    # the six Horner chains of Phi(s) and c(s) in one loop (independent chains side by side
    # instead of one after another; each chain's arithmetic is Horner's, as in _phi_at)
    p00 = phi_t[r, j, K, 0, 0]
    p01 = phi_t[r, j, K, 0, 1]
    p10 = phi_t[r, j, K, 1, 0]
    p11 = phi_t[r, j, K, 1, 1]
    c0 = ct[r, j, K, 0]
    c1 = ct[r, j, K, 1]
    for k in range(K - 1, -1, -1):
        p00 = p00 * s + phi_t[r, j, k, 0, 0]
        p01 = p01 * s + phi_t[r, j, k, 0, 1]
        p10 = p10 * s + phi_t[r, j, k, 1, 0]
        p11 = p11 * s + phi_t[r, j, k, 1, 1]
        c0 = c0 * s + ct[r, j, k, 0]
        c1 = c1 * s + ct[r, j, k, 1]
    P[0, 0] = p00
    P[0, 1] = p01
    P[1, 0] = p10
    P[1, 1] = p11
    cv[0] = c0
    cv[1] = c1
    det = P[0, 0] * P[1, 1] - P[0, 1] * P[1, 0]
    d0, d1 = u - cv[0], v - cv[1]
    return (P[1, 1] * d0 - P[0, 1] * d1) / det, (-P[1, 0] * d0 + P[0, 0] * d1) / det, det


@njit(cache=True)
def combine_forcing(resp_t, W):
    """ct[r, j, k, :] = sum_q resp_t[r, j, k, q] @ W[r, q]  (Taylor coefficients of c_{r,j})."""
    R, M, K1 = resp_t.shape[0], resp_t.shape[1], resp_t.shape[2]
    ct = np.zeros((R, M, K1, 2))
    _combine_forcing_into(resp_t, W, ct)
    return ct


@njit(cache=True)
def _combine_forcing_into(resp_t, W, ct):
    """:func:`combine_forcing` written into ``ct`` (R, M, K+1, 2) (no allocation per trajectory).

    Each entry is the same sum as in :func:`combine_forcing`, term q after term q from +0.0,
    with the products by a zero of W left out, which leaves the same bits: a sum that starts at
    +0 is never -0 (a sum that cancels exactly is +0), so adding a zero changes nothing, and
    the term t0 w0 + t1 w1 with w0 = 0 is t0 w0 = +-0 plus t1 w1, which is t1 w1 itself or, when
    that is a zero too, a zero (the tables being finite).  A model's forcing acts on the velocity
    row (W[r, q, 0] = 0) and not every harmonic term carries one (the paper's sin term at
    phi = 0), so on the paper model this is 2 products of the 12.  The terms are added q after q
    over all entries (each entry's sum in the same order).  Formed once per trajectory of a batch
    whose forcing differs (a diagram in f_av: every trajectory): 5 us instead of 9 on the paper
    model.
    """
    R, M, K1, Q = resp_t.shape[0], resp_t.shape[1], resp_t.shape[2], resp_t.shape[3]
    for r in range(R):
        for j in range(M):
            for k in range(K1):
                ct[r, j, k, 0] = 0.0
                ct[r, j, k, 1] = 0.0
        for q in range(Q):
            w0 = W[r, q, 0]
            w1 = W[r, q, 1]
            if w0 != 0.0 and w1 != 0.0:
                for j in range(M):
                    for k in range(K1):
                        ct[r, j, k, 0] += resp_t[r, j, k, q, 0, 0] * w0 + resp_t[r, j, k, q, 0, 1] * w1
                        ct[r, j, k, 1] += resp_t[r, j, k, q, 1, 0] * w0 + resp_t[r, j, k, q, 1, 1] * w1
            elif w0 != 0.0 or w1 != 0.0:  # one product per row: column b of the 2 x 2 block
                b = 0 if w0 != 0.0 else 1
                w = W[r, q, b]
                for j in range(M):
                    for k in range(K1):
                        ct[r, j, k, 0] += resp_t[r, j, k, q, 0, b] * w
                        ct[r, j, k, 1] += resp_t[r, j, k, q, 1, b] * w


# What a sub-step reads, packed in one row ``ends[r, j, :]`` per region and sub-step (one cache
# line and a half, one index computation): the end values at s = h of the state map
# x(h) = Phi(h) y + c(h) (slots 0-5, row by row: Phi_00, Phi_01, c_0, Phi_10, Phi_11, c_1), of
# u''(h) = Phi'_10(h) y0 + Phi'_11(h) y1 + c'_1(h) (slots 6-8) and of u''(0) (slots 9-11, the
# Taylor coefficients of order 1 of the second row), and the bound of the first row's deviation
# from its start, sum_{k>=1} |Phi_k,00| h^k, |Phi_k,01| h^k (slots 12, 13) and |c_k,0| h^k (slot
# 14): |u(s) - u(0)| <= |y0| B12 + |y1| B13 + B14 for 0 <= s <= h; the same sums from order 3
# (slots 15, 16, 17) bound u's deviation from its quadratic Taylor part y0 + y1 s + u''(0) s^2 / 2
# (for a second-order model the order-1 coefficients of the first row are (0, 1) and the order-2
# ones half the second row's order 1; where the tables differ from that, the difference of
# orders 1 and 2 is added to these slots, so the bound holds for any tables).  Slots 0, 1, 3, 4,
# 6, 7, 9, 10, 12, 13, 15, 16 come from the tables (once per batch), 2, 5, 8, 11, 14, 17 from the
# trajectory's forcing coefficients ct.
END_SLOTS = 18

# The end-value bound is multiplied by this before it is compared (it is a sum of 3(K+1)
# rounded products: a relative margin far above their rounding keeps it an upper bound).
CHEAP_MARGIN = 1.0 + 1.0e-12


@njit(cache=True, inline="always")
def _quadratic_inside(y0, y1, c2, h, rest, lo, hi):
    """True when a polynomial g stays strictly inside (lo, hi) on [0, h], proved from its
    quadratic Taylor part q(s) = y0 + y1 s + c2 s^2, whose range on [0, h] is exact (its ends and
    its vertex), and a bound ``rest`` >= |g(s) - q(s)| of its orders >= 3 on [0, h].  Where the
    motion turns inside the step (g' changes sign) the first-order bound counts |y1| h and
    |c2| h^2 on both sides; this one only where q goes.  The slack covers the rounding of q's few
    operations and of c2 against the tables' order-2 coefficients (CHEAP_MARGIN's relative size
    on every term)."""
    qh = y0 + h * (y1 + h * c2)
    qmin = min(y0, qh)
    qmax = max(y0, qh)
    if c2 != 0.0:
        sv = -y1 / (2.0 * c2)
        if 0.0 < sv < h:
            qv = y0 + sv * (y1 + sv * c2)
            qmin = min(qmin, qv)
            qmax = max(qmax, qv)
    slack = rest + (CHEAP_MARGIN - 1.0) * (abs(y0) + abs(y1) * h + abs(c2) * h * h + rest)
    return qmin - slack > lo and qmax + slack < hi


@njit(cache=True)
def _phi_end_values_into(phi_t, h, K, ends):
    """The tables' slots of ``ends`` (R, M, END_SLOTS): Phi_{r,j}(h), Phi'_{r,j}(h) by Horner and
    the order-1 coefficients; the same for every trajectory of a batch.  The Horner steps run
    over all sub-steps j at once (independent chains; each entry's arithmetic is unchanged)."""
    R, M = phi_t.shape[0], phi_t.shape[1]
    for r in range(R):
        for a in range(2):
            for b in range(2):
                for j in range(M):
                    ends[r, j, 3 * a + b] = phi_t[r, j, K, a, b]
                    if a == 1:
                        ends[r, j, 6 + b] = K * phi_t[r, j, K, a, b]
                for k in range(K - 1, -1, -1):
                    for j in range(M):
                        ends[r, j, 3 * a + b] = ends[r, j, 3 * a + b] * h + phi_t[r, j, k, a, b]
                        if a == 1 and k >= 1:
                            ends[r, j, 6 + b] = ends[r, j, 6 + b] * h + k * phi_t[r, j, k, a, b]
        for j in range(M):
            ends[r, j, 9] = phi_t[r, j, 1, 1, 0]
            ends[r, j, 10] = phi_t[r, j, 1, 1, 1]
            for b in range(2):
                dev = 0.0
                dev3 = 0.0
                hk = 1.0
                for k in range(1, K + 1):
                    hk *= h
                    term = abs(phi_t[r, j, k, 0, b]) * hk
                    dev += term
                    if k >= 3:
                        dev3 += term
                ends[r, j, 12 + b] = dev
                # what the quadratic part y0 + y1 s + u''(0) s^2 / 2 leaves out of orders 1 and 2
                # where the tables are not exactly u' = v (zero for a second-order model: the
                # order-1 row is (0, 1) and the order-2 row half the second row's order 1)
                off1 = abs(phi_t[r, j, 1, 0, b] - (1.0 if b == 1 else 0.0)) * h
                off2 = abs(phi_t[r, j, 2, 0, b] - 0.5 * phi_t[r, j, 1, 1, b]) * h * h
                ends[r, j, 15 + b] = dev3 + off1 + off2


@njit(cache=True)
def _c_end_values_into(ct, h, K, ends):
    """The forcing's slots of ``ends``: c_{r,j}(h), c'_{r,j}(h) and ct[r, j, 1, 1] (per
    trajectory), by Horner over all sub-steps at once as in :func:`_phi_end_values_into`."""
    R, M = ct.shape[0], ct.shape[1]
    for r in range(R):
        for a in range(2):
            for j in range(M):
                ends[r, j, 3 * a + 2] = ct[r, j, K, a]
                if a == 1:
                    ends[r, j, 8] = K * ct[r, j, K, a]
            for k in range(K - 1, -1, -1):
                for j in range(M):
                    ends[r, j, 3 * a + 2] = ends[r, j, 3 * a + 2] * h + ct[r, j, k, a]
                    if a == 1 and k >= 1:
                        ends[r, j, 8] = ends[r, j, 8] * h + k * ct[r, j, k, a]
        for j in range(M):
            ends[r, j, 11] = ct[r, j, 1, 1]
            dev = 0.0
            dev3 = 0.0
            hk = 1.0
            for k in range(1, K + 1):
                hk *= h
                term = abs(ct[r, j, k, 0]) * hk
                dev += term
                if k >= 3:
                    dev3 += term
            ends[r, j, 14] = dev
            ends[r, j, 17] = dev3 + abs(ct[r, j, 1, 0]) * h + abs(ct[r, j, 2, 0] - 0.5 * ct[r, j, 1, 1]) * h * h


@njit(cache=True)
def _jump(JV, J0, bnd, t, omega, v, out):
    """Field jump F(plus) - F(minus) on boundary ``bnd`` at time t and velocity v.

    The jump tables are over the harmonic basis (1, cos(omega t), sin(omega t), .., sin(H omega t)).
    """
    Q = JV.shape[1]
    cv0, cv1 = JV[bnd, 0, 0], JV[bnd, 0, 1]
    c00, c01 = J0[bnd, 0, 0], J0[bnd, 0, 1]
    for m in range(1, (Q - 1) // 2 + 1):
        bc = math.cos(m * omega * t)
        bs = math.sin(m * omega * t)
        cv0 += JV[bnd, 2 * m - 1, 0] * bc + JV[bnd, 2 * m, 0] * bs
        cv1 += JV[bnd, 2 * m - 1, 1] * bc + JV[bnd, 2 * m, 1] * bs
        c00 += J0[bnd, 2 * m - 1, 0] * bc + J0[bnd, 2 * m, 0] * bs
        c01 += J0[bnd, 2 * m - 1, 1] * bc + J0[bnd, 2 * m, 1] * bs
    out[0] = cv0 * v + c00
    out[1] = cv1 * v + c01


@njit(cache=True)
def _any_nonzero(a):
    """True when some entry of ``a`` is not 0 (decides once per batch whether S can differ from I)."""
    for x in a.ravel():
        if x != 0.0:
            return True
    return False


@njit(cache=True)
def _same_numbers(a, b):
    """True when arrays a and b of one shape hold the same numbers, signs of zeros included."""
    fa = a.ravel()
    fb = b.ravel()
    for i in range(fa.shape[0]):
        if fa[i] != fb[i] or math.copysign(1.0, fa[i]) != math.copysign(1.0, fb[i]):
            return False
    return True


@njit(cache=True, inline="always")
def _region_bounds(bnd, r):
    """(lo, hi): region r is lo < u < hi between the descending boundary values ``bnd``."""
    R1 = bnd.shape[0]
    lo = bnd[r] if r < R1 else -np.inf
    hi = bnd[r - 1] if r > 0 else np.inf
    return lo, hi


@njit(cache=True, inline="always")
def _piece_crossing(uc, K, p, q, lo, hi, cnt, up, uq, halley, tay, known, vp, ap, vq, aq):
    """Crossing on a piece [p, q] where u is monotone, u(p) = ``up`` inside the region (lo, hi)
    and u(q) = ``uq``.

    Returns (s_cross or -1, boundary value, direction +1 up / -1 down); with ``halley`` (the
    one-coordinate kernel) u' and u'' at the crossing in ``tay`` (:func:`_crossing_root`), its
    search started from :func:`_inverse_hermite_start` when ``known`` says u', u'' at p and q are
    given (``vp, ap, vq, aq``).
    """
    if uq > hi:
        if halley:
            s0 = _inverse_hermite_start(p, q, up - hi, uq - hi, vp, vq, ap, aq) if known else -1.0
            return _crossing_root(uc, K, p, q, -1.0, hi, up - hi, uq - hi, cnt, tay, s0), hi, 1
        return _bracket_root(uc, K, p, q, -1.0, 0, hi, up - hi, uq - hi, cnt, halley), hi, 1
    if uq < lo:
        if halley:
            s0 = _inverse_hermite_start(p, q, up - lo, uq - lo, vp, vq, ap, aq) if known else -1.0
            return _crossing_root(uc, K, p, q, 1.0, lo, up - lo, uq - lo, cnt, tay, s0), lo, -1
        return _bracket_root(uc, K, p, q, 1.0, 0, lo, up - lo, uq - lo, cnt, halley), lo, -1
    return -1.0, 0.0, 0


# Relative slack of the slope certificate over everything it adds (rounding of its 3(K-1)
# products, and u'(s_start) given by the caller rather than evaluated on the polynomial).
SLOPE_SLACK = 1.0e-12


@njit(cache=True, inline="always")
def _slope_keeps_sign(uc, K, s_start, h, v_s):
    """True when a coefficient bound proves u' keeps the sign of ``v_s`` = u'(s_start) on
    [s_start, h].

    u'(s) - u'(s_start) = sum_{k>=2} k c_k (s^(k-1) - s_start^(k-1)): the k = 2 term is linear
    in s (its extremes at the ends of the interval), the others together are at most
    sum_{k>=3} k |c_k| (h^(k-1) - s_start^(k-1)) in size.  (A crossing search splits the step at
    the root of u'' only to find the roots of u'; with this proved there are none, and the step is
    one piece on which u is monotone.)
    """
    lin = 2.0 * uc[2] * (h - s_start)
    dev = 0.0
    hk = h
    sk = s_start
    for k in range(3, K + 1):
        hk *= h
        sk *= s_start
        dev += k * abs(uc[k]) * (hk - sk)
    slack = SLOPE_SLACK * (abs(v_s) + abs(lin) + dev)
    if v_s > 0.0:
        return v_s + min(0.0, lin) - dev > slack
    if v_s < 0.0:
        return v_s + max(0.0, lin) + dev < -slack
    return False


@njit(cache=True)
def _find_crossing(uc, K, s_start, h, lo, hi, cnt, u_s, v_s, a_s, u_h, v_h, a_h, halley, tay):
    """First crossing of a boundary out of the region (lo, hi) in (s_start, h].

    ``u_s, v_s, a_s`` are u, u', u'' at s_start and ``u_h, v_h, a_h`` at h, as the caller
    already holds them (the state, the end-value tables).  The step is split at the root of u''
    (if u'' changes sign, unless :func:`_slope_keeps_sign` proves u' keeps its sign: then the
    split finds no root of u' and is not made) and then at the roots of u' into at most three
    pieces on which u is monotone; each is tested in time order.  Returns (s_cross, boundary value, direction, umin,
    umax), s_cross = -1 when there is none; umin and umax are the exact extremes of u over the
    part examined.
    """
    sa = -1.0
    if a_s * a_h < 0.0 and not (v_s * v_h > 0.0 and _slope_keeps_sign(uc, K, s_start, h, v_s)):
        if cnt is not None:
            cnt[CNT_SPLIT_A] += 1
        sa = _bracket_root(uc, K, s_start, h, a_s, 2, 0.0, a_s, a_h, cnt, halley)
    e1 = -1.0
    e2 = -1.0
    if sa > s_start:
        vq = _horner_d(uc, K, sa, 1)
        if v_s * vq < 0.0:
            if cnt is not None:
                cnt[CNT_SPLIT_V] += 1
            e1 = _bracket_root(uc, K, s_start, sa, v_s, 1, 0.0, v_s, vq, cnt, halley)
        if vq * v_h < 0.0:
            if cnt is not None:
                cnt[CNT_SPLIT_V] += 1
            e2 = _bracket_root(uc, K, sa, h, vq, 1, 0.0, vq, v_h, cnt, halley)
    elif v_s * v_h < 0.0:
        if cnt is not None:
            cnt[CNT_SPLIT_V] += 1
        e1 = _bracket_root(uc, K, s_start, h, v_s, 1, 0.0, v_s, v_h, cnt, halley)
    umin = u_s
    umax = u_s
    p = s_start
    up = u_s
    for k in range(3):
        if k == 0:
            q = e1 if e1 > p else (e2 if e2 > p else h)
        elif k == 1:
            q = e2 if e2 > p else h
        else:
            q = h
        if q > p:
            uq = u_h if q >= h else _horner(uc, K, q)
            # the whole step is one piece (no root of u' inside): u', u'' at both ends are the
            # caller's, for the search's start
            whole = p == s_start and q >= h
            sc, bval, dirn = _piece_crossing(uc, K, p, q, lo, hi, cnt, up, uq, halley, tay,
                                             whole, v_s, a_s, v_h, a_h)
            if sc >= 0.0:
                if bval < umin:
                    umin = bval
                if bval > umax:
                    umax = bval
                return sc, bval, dirn, umin, umax
            if uq < umin:
                umin = uq
            if uq > umax:
                umax = uq
            up = uq
        p = q
        if p >= h:
            break
    return -1.0, 0.0, 0, umin, umax


@njit(cache=True)
def _find_crossing_poly(uc, K, s_start, h, lo, hi, cnt, halley):
    """:func:`_find_crossing` with the end values taken from the polynomial itself (the n-D
    kernel's: ``halley`` False, no u', u'' at the crossing wanted)."""
    u_s, v_s, a_s = _horner012(uc, K, s_start)
    u_h, v_h, a_h = _horner012(uc, K, h)
    return _find_crossing(uc, K, s_start, h, lo, hi, cnt, u_s, v_s, a_s, u_h, v_h, a_h, halley, uc[0:0])


@njit(cache=True, inline="always")
def _range_inside(uc, K, s_start, h, lo, hi):
    """True when a coefficient bound proves u stays strictly inside (lo, hi) on [s_start, h].

    With sigma = s - s_start, u = sum_k d_k sigma^k on [0, h - s_start] (the polynomial re-centred
    by Horner-free bound: |u(s) - u(s_start)| <= sum_{k>=1} |c_k| (s^k - s_start^k) for s >= 0).
    """
    u0 = _horner(uc, K, s_start)
    dev = 0.0
    hk = h
    sk = s_start
    for k in range(1, K + 1):
        dev += abs(uc[k]) * (hk - sk)
        hk *= h
        sk *= s_start
    return u0 - dev > lo and u0 + dev < hi


@njit(cache=True)
def integrate_one(
    phi_t, ct, urow, ends, JV, J0, has_jump, bnd, tie, h, omega, t_off, x0, g0, s0,
    n_steps, rec_from, tangent, qr_every_period,
    stop_code, stop_count, blowup,
    strobe, cross, lyap_hist, dense, out_state, out_tan, out_info, cnt,
):
    """Integrate one trajectory from global step ``g0`` (local time ``s0``) for ``n_steps`` steps.

    Global step g covers [t_off + g h, t_off + (g + 1) h] and uses table row j = g mod M.
    Recording (strobe points at period ends, crossings, extremes, visited regions, tangent) starts
    at global step ``rec_from``.  With ``tangent`` the 2x2 tangent map from the start of recording
    is carried along; with ``qr_every_period`` it is re-orthonormalised (QR) at every period end
    and ``lyap_hist[n] = cumulative (log|R11|, log|R22|)``.  ``stop_code >= 0`` stops right after
    the ``stop_count``-th recorded crossing of that subset code.

    Outputs are written into the arrays passed in: ``strobe (n, 2)``, ``cross (cap, 4)`` rows
    (t, u, v, code), ``out_state = (u, v, t, region)``, ``out_tan (2, 2)`` and ``out_info`` =
    (status, n_strobe, n_cross, umin, umax, visited-bits, lyap1, lyap2, steps done, n_dense);
    ``dense (cap, 3)`` receives (t, u, v) at every recorded step end.

    ``ends`` holds the end values of these tables and this trajectory's ``ct`` (``END_SLOTS``); ``has_jump`` False says the jump tables JV, J0 are identically zero (the
    field is continuous, S = I: the saltation work is skipped).  Region r is the interval
    ``_region_bounds(bnd, r)``; its bounds are held in two scalars while the trajectory is in it.
    ``cnt``: None, or the ``N_COUNTERS`` counters to add to (see ``CNT_STEPS``).
    """
    M, K1 = phi_t.shape[1], phi_t.shape[2]
    K = K1 - 1
    uc = np.empty(K1)
    tay = np.empty(2)
    a_known = False
    a_at = 0.0
    P = np.empty((2, 2))
    Pn = np.empty((2, 2))
    cv = np.empty(2)
    jmp = np.empty(2)
    Yv = np.eye(2)
    T = np.empty((2, 2))

    # ---- initial virtual state in the starting region
    j = g0 % M
    u0, v0 = x0[0], x0[1]
    # on a boundary with u' = 0 the fields of both sides agree: take u'' from region 1's (the
    # gap's, for the gear pair) polynomial through x0
    rref = 1 if phi_t.shape[0] > 1 else 0
    y0, y1, det = _virtual_state(phi_t, ct, rref, j, K, s0, u0, v0, P, cv)
    r = region_of(u0, v0, _row_at(phi_t, ct, rref, j, K, y0, y1, s0, 0, 2), bnd, tie)
    lo, hi = _region_bounds(bnd, r)
    y0, y1, det = _virtual_state(phi_t, ct, r, j, K, s0, u0, v0, P, cv)
    if tangent:
        # Yv = P^{-1} (tangent at the start is the identity)
        Yv[0, 0] = P[1, 1] / det
        Yv[0, 1] = -P[0, 1] / det
        Yv[1, 0] = -P[1, 0] / det
        Yv[1, 1] = P[0, 0] / det
    s_start = s0

    status = STATUS_OK
    n_strobe = 0
    n_cross = 0
    n_stop = 0
    umin = np.inf
    umax = -np.inf
    visited = 0
    lyap1 = 0.0
    lyap2 = 0.0
    n_per = 0
    cap = cross.shape[0]
    n_dense = 0
    recording = g0 >= rec_from
    if recording:
        umin = u0
        umax = u0
        visited |= 1 << r
    done = 0
    stopped = False
    xe0 = u0
    xe1 = v0
    u_at = u0
    v_at = v0
    t_end = t_off + g0 * h + s0
    for step in range(n_steps):
        g = g0 + step
        if step == 0:
            j = g % M
        else:
            j += 1
            if j == M:
                j = 0
        if g == rec_from and not recording:
            recording = True
            if tangent:
                # restart the tangent at identity at the start of recording (s_start == 0 here)
                Yv[0, 0] = 1.0
                Yv[0, 1] = 0.0
                Yv[1, 0] = 0.0
                Yv[1, 1] = 1.0
            umin = y0
            umax = y0
            visited |= 1 << r
        nseg = 0
        if cnt is not None:
            cnt[CNT_STEPS] += 1
            poly_used = False
        while True:
            # end of the step in region r
            xe0 = ends[r, j, 0] * y0 + ends[r, j, 1] * y1 + ends[r, j, 2]
            xe1 = ends[r, j, 3] * y0 + ends[r, j, 4] * y1 + ends[r, j, 5]
            fast = False
            if s_start == 0.0:
                ae = ends[r, j, 6] * y0 + ends[r, j, 7] * y1 + ends[r, j, 8]
                a0 = ends[r, j, 9] * y0 + ends[r, j, 10] * y1 + ends[r, j, 11]
                inside = lo < xe0 < hi
                fast = inside and (y1 * xe1 > 0.0) and (a0 * ae > 0.0)
            if fast:
                if cnt is not None:
                    cnt[CNT_FAST] += 1
                if recording:
                    if xe0 < umin:
                        umin = xe0
                    if xe0 > umax:
                        umax = xe0
                break
            if s_start == 0.0 and not recording:
                # a transient sub-step (no extreme wanted): the end-value tables' bound
                # |u(s) - y0| <= sum_k>=1 |c_k| h^k <= |y0| B0 + |y1| B1 + B2 proves most of
                # them crossing-free without building the polynomial
                dev = (abs(y0) * ends[r, j, 12] + abs(y1) * ends[r, j, 13] + ends[r, j, 14]) * CHEAP_MARGIN
                if y0 - dev > lo and y0 + dev < hi:
                    if cnt is not None:
                        cnt[CNT_CHEAP] += 1
                    break
                # where the motion turns in the step: the quadratic part and the orders >= 3
                rest3 = abs(y0) * ends[r, j, 15] + abs(y1) * ends[r, j, 16] + ends[r, j, 17]
                if _quadratic_inside(y0, y1, 0.5 * a0, h, rest3, lo, hi):
                    if cnt is not None:
                        cnt[CNT_CHEAP] += 1
                    break
            if s_start == 0.0:
                u_s = y0
                v_s = y1
                a_s = a0
            else:
                # just after a crossing (or a start inside the step): u, u' there are the state
                # the virtual state was made for, u'' comes from the tables' rows on the fly
                u_s = u_at
                v_s = v_at
                a_s = a_at if a_known else _row_at(phi_t, ct, r, j, K, y0, y1, s_start, 0, 2)
                ae = ends[r, j, 6] * y0 + ends[r, j, 7] * y1 + ends[r, j, 8]
                # u starts on the boundary moving inward; when u' and u'' keep their signs to
                # the step end, u is monotone and cannot come back (no polynomial built)
                if lo < xe0 < hi:
                    if v_s * xe1 > 0.0 and a_s * ae > 0.0:
                        if cnt is not None:
                            cnt[CNT_EARLY] += 1
                        if recording:
                            umin = min(umin, xe0)
                            umax = max(umax, xe0)
                        break
            if cnt is not None:
                cnt[CNT_POLY] += 1
                poly_used = True
            _coef_rows(urow, r, j, y0, y1, K, uc)
            # with u(h) outside the region a crossing is certain: no bound to test
            end_inside = lo < xe0 < hi
            if cnt is not None and end_inside:
                cnt[CNT_BOUND] += 1
            if end_inside and _range_inside(uc, K, s_start, h, lo, hi):
                # no crossing is possible; only the exact extreme of u is still wanted
                if cnt is not None:
                    cnt[CNT_PROVED] += 1
                if recording:
                    ue = xe0
                    if v_s * xe1 < 0.0:
                        if cnt is not None:
                            cnt[CNT_EXTREME] += 1
                        ue = _extreme_root(uc, K, s_start, h, v_s, v_s, xe1, cnt)[1]
                    umin = min(umin, ue, xe0)
                    umax = max(umax, ue, xe0)
                break
            sc, bval, dirn, pmin, pmax = _find_crossing(uc, K, s_start, h, lo, hi, cnt,
                                                        u_s, v_s, a_s, xe0, xe1, ae, True, tay)
            if recording:
                umin = min(umin, pmin)
                umax = max(umax, pmax)
            if sc < 0.0:
                if cnt is not None:
                    cnt[CNT_NONE] += 1
                break
            if cnt is not None:
                cnt[CNT_CROSS] += 1
            # ---- a crossing at local time sc through u = bval
            # u' at the crossing: the root search's last evaluation gives the derivative of the
            # order-K position polynomial (tay[0]), which is the tables' velocity row but for
            # its order-K term (v_k = (k + 1) u_{k+1} for k < K); with v_K s^K added, u' has
            # the velocity row's truncation, not one order less (a factor ~ (K + 1) / h in the
            # error at low orders)
            vk = phi_t[r, j, K, 1, 0] * y0 + phi_t[r, j, K, 1, 1] * y1 + ct[r, j, K, 1]
            vstar = tay[0] + vk * _power(sc, K)
            u_at = bval
            v_at = vstar
            # u'' just after the crossing: the field is continuous across the boundary when it
            # has no jump, so it is u'' just before (from the root search); else the new
            # region's, evaluated on its tables below
            a_known = not has_jump
            a_at = tay[1]
            if dirn > 0:
                ib = r - 1
                code = 2 * ib + 1
                rn = ib
            else:
                ib = r
                code = 2 * ib
                rn = r + 1
            tc = t_off + g * h + sc
            if recording:
                if n_cross < cap:
                    cross[n_cross, 0] = tc
                    cross[n_cross, 1] = bval
                    cross[n_cross, 2] = vstar
                    cross[n_cross, 3] = code
                    n_cross += 1
                elif status == STATUS_OK and cap > 0:
                    status = STATUS_CROSS_OVERFLOW
                visited |= 1 << rn
            # tangent through the crossing: T = S Phi_r(sc) Yv
            if tangent:
                _phi_at(phi_t, r, j, K, sc, P)
                for a in range(2):
                    for b in range(2):
                        T[a, b] = P[a, 0] * Yv[0, b] + P[a, 1] * Yv[1, b]
                # saltation S = I + (f+ - f-) e1^T / (e1 . f-), f- . e1 = vstar, jump from tables
                # (with identically zero tables S = I and T stays as it is)
                jmp[0] = 0.0
                jmp[1] = 0.0
                if has_jump:
                    _jump(JV, J0, ib, tc, omega, vstar, jmp)
                    if dirn < 0:  # leaving the plus side: f+ - f- = -(jump)
                        jmp[0] = -jmp[0]
                        jmp[1] = -jmp[1]
                if jmp[0] != 0.0 or jmp[1] != 0.0:
                    if cnt is not None:
                        cnt[CNT_SALT] += 1
                    for b in range(2):
                        t0b = T[0, b]
                        T[0, b] += jmp[0] * t0b / vstar
                        T[1, b] += jmp[1] * t0b / vstar
            # new virtual state in region rn
            r = rn
            lo, hi = _region_bounds(bnd, r)
            if cnt is not None:
                cnt[CNT_RESTART] += 1
            y0, y1, det = _virtual_state(phi_t, ct, r, j, K, sc, bval, vstar, Pn, cv)
            if tangent:
                for b in range(2):
                    Yv[0, b] = (Pn[1, 1] * T[0, b] - Pn[0, 1] * T[1, b]) / det
                    Yv[1, b] = (-Pn[1, 0] * T[0, b] + Pn[0, 0] * T[1, b]) / det
            s_start = sc
            if recording and stop_code >= 0 and code == stop_code:
                n_stop += 1
                if n_stop >= stop_count:
                    xe0, xe1 = bval, vstar
                    t_end = tc
                    stopped = True
                    if tangent:
                        _phi_at(phi_t, r, j, K, sc, P)
                        for a in range(2):
                            for b in range(2):
                                out_tan[a, b] = P[a, 0] * Yv[0, b] + P[a, 1] * Yv[1, b]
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
            for a in range(2):
                for b in range(2):
                    T[a, b] = ends[r, j, 3 * a] * Yv[0, b] + ends[r, j, 3 * a + 1] * Yv[1, b]
            for a in range(2):
                for b in range(2):
                    Yv[a, b] = T[a, b]
        y0 = xe0
        y1 = xe1
        s_start = 0.0
        t_end = t_off + (g + 1) * h
        done = step + 1
        if not (abs(y0) < blowup and abs(y1) < blowup):
            status = STATUS_DIVERGED
            break
        if recording and n_dense < dense.shape[0]:
            dense[n_dense, 0] = t_end
            dense[n_dense, 1] = y0
            dense[n_dense, 2] = y1
            n_dense += 1
        if j == M - 1 and recording:
            if n_strobe < strobe.shape[0]:
                strobe[n_strobe, 0] = y0
                strobe[n_strobe, 1] = y1
                n_strobe += 1
            if tangent and qr_every_period:
                # Gram-Schmidt QR of the 2x2 tangent
                n1 = math.sqrt(Yv[0, 0] ** 2 + Yv[1, 0] ** 2)
                q00, q10 = Yv[0, 0] / n1, Yv[1, 0] / n1
                r12 = q00 * Yv[0, 1] + q10 * Yv[1, 1]
                w0, w1 = Yv[0, 1] - r12 * q00, Yv[1, 1] - r12 * q10
                n2 = math.sqrt(w0 * w0 + w1 * w1)
                lyap1 += math.log(n1)
                lyap2 += math.log(n2)
                Yv[0, 0], Yv[1, 0] = q00, q10
                Yv[0, 1], Yv[1, 1] = w0 / n2, w1 / n2
                if n_per < lyap_hist.shape[0]:
                    lyap_hist[n_per, 0] = lyap1
                    lyap_hist[n_per, 1] = lyap2
                n_per += 1
    if tangent and not stopped:
        for a in range(2):
            for b in range(2):
                out_tan[a, b] = Yv[a, b]
    out_state[0] = xe0
    out_state[1] = xe1
    out_state[2] = t_end
    out_state[3] = r
    out_info[0] = status
    out_info[1] = n_strobe
    out_info[2] = n_cross
    out_info[3] = umin
    out_info[4] = umax
    out_info[5] = visited
    out_info[6] = lyap1
    out_info[7] = lyap2
    out_info[8] = done
    out_info[9] = n_dense


@njit(cache=True)
def integrate_batch(
    phi_t, resp_t, W, JV, J0, bnd, tie, h, omega, t_off, x0, g0, s0, n_steps, rec_from, tangent,
    qr_every_period, stop_code, stop_count, blowup,
    strobe, cross, lyap_hist, dense, out_state, out_tan, out_info, cnt,
):
    """:func:`integrate_one` over a batch; W (B, R, Q, 2), bnd (B, R-1), x0 (B, 2), g0, s0, rec_from (B,).

    ``bnd[b]`` are trajectory b's boundary values from the top (they may depend on its
    parameters), ``tie`` the regions taken on a boundary when u' = u'' = 0.  Done once per
    batch: the tables' end values Phi(h), Phi'(h) and whether the jump tables are zero; per
    trajectory: its forcing coefficients ``ct`` and their end values, skipped when its W is the
    previous trajectory's (the same numbers).  ``cnt``: None (no counting, compiled out) or the
    ``N_COUNTERS`` counters every trajectory adds to.
    """
    B = x0.shape[0]
    R, M, K1 = phi_t.shape[0], phi_t.shape[1], phi_t.shape[2]
    K = K1 - 1
    ends = np.empty((R, M, END_SLOTS))
    _phi_end_values_into(phi_t, h, K, ends)
    has_jump = _any_nonzero(JV) or _any_nonzero(J0)
    ct = np.empty((R, M, K1, 2))
    urow = np.empty((R, M, 3, K1))
    for b in range(B):
        if b == 0 or not _same_numbers(W[b], W[b - 1]):
            _combine_forcing_into(resp_t, W[b], ct)
            _c_end_values_into(ct, h, K, ends)
            _u_rows_into(phi_t, ct, urow, b == 0)
        integrate_one(
            phi_t, ct, urow, ends, JV, J0, has_jump, bnd[b], tie, h, omega, t_off, x0[b],
            g0[b], s0[b], n_steps, rec_from[b], tangent,
            qr_every_period, stop_code, stop_count, blowup,
            strobe[b], cross[b], lyap_hist[b], dense[b], out_state[b], out_tan[b], out_info[b], cnt,
        )
