"""Period of a set of stroboscopic Poincaré points: the one detector every module uses.

A set ``x_0 .. x_{n-1}`` (time order) has period p when ``|x_{k+p} - x_k| <= tol`` for every k
(max over both coordinates), with at least one repeat (n > p); the smallest such p <= max_period
is reported, 0 when there is none or a point is not finite.
"""

from __future__ import annotations

import numpy as np

from ...errors import InputError

#: Largest period tried.
MAX_PERIOD = 32
#: Absolute repeat tolerance on (u, u').
PERIOD_TOL = 1e-6


def detect_periods(points: np.ndarray, tol: float = PERIOD_TOL, max_period: int = MAX_PERIOD) -> np.ndarray:
    """:func:`detect_period` of every row of an (N, n, 2) stack of point sets, vectorised.

    >>> detect_periods(np.array([[[0., 1.]] * 4, [[0., 1.], [1., 0.]] * 2])).tolist()
    [1, 2]
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 3:
        raise InputError(f"points must have shape (N, n, 2); got {pts.shape}")
    N, n = pts.shape[0], pts.shape[1]
    out = np.zeros(N, dtype=np.int64)
    todo = np.all(np.isfinite(pts), axis=(1, 2)) if n >= 2 else np.zeros(N, dtype=bool)
    for p in range(1, min(int(max_period), n - 1) + 1):
        if not todo.any():
            break
        idx = np.flatnonzero(todo)
        d = np.max(np.abs(pts[idx, p:] - pts[idx, :-p]), axis=(1, 2))
        hit = idx[d <= tol]
        out[hit] = p
        todo[hit] = False
    return out


def detect_period(points: np.ndarray, tol: float = PERIOD_TOL, max_period: int = MAX_PERIOD) -> int:
    """Smallest p <= ``max_period`` with ``|points[k + p] - points[k]| <= tol`` for every k.

    Parameters
    ----------
    points : (n, 2) recorded stroboscopic points (u, u') in time order.
    tol : absolute repeat tolerance (max over both coordinates and all k).
    max_period : largest period tried; at least one repeat (n > p) is required.

    Returns
    -------
    int: the period, or 0 when the set is not periodic with p <= max_period (or is not finite).

    Example
    -------
    >>> detect_period(np.array([[0., 1.], [2., 3.]] * 5))
    2
    >>> detect_period(np.random.default_rng(0).random((50, 2)))
    0
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[0] < 2:
        return 0
    return int(detect_periods(pts[None], tol, max_period)[0])


#: A repeat distance at or below this is rounding (the points stay put).
SETTLED_FLOOR = 5e-5 * PERIOD_TOL
#: The largest distance the points may still travel, as a fraction of the repeat tolerance.
SETTLED_FRACTION = 0.05


#: Points that do not repeat are still *contracting* when, for some lag p, their largest p-step
#: over the second half of the run is at most this fraction of the largest over the first half.
CONTRACTING_RATIO = 0.5
#: ... and the p-steps of the second half fall at a fitted rate below this per period.
CONTRACTING_RHO = 0.99


def contracting(points: np.ndarray, max_period: int = MAX_PERIOD) -> dict:
    """Whether points that :func:`detect_period` finds no period in are still converging onto
    something not yet reached (a stable orbit, a focus spiralled into only part way) rather than
    wandering on an attractor: for the smallest lag p <= ``max_period`` (and <= a quarter of the
    points), the p-steps ``d_k = |x_{k+p} - x_k|`` of the second half are at most
    :data:`CONTRACTING_RATIO` of the first half's and shrink at a fitted rate ``rho`` below
    :data:`CONTRACTING_RHO` per period.  On a chaotic or quasi-periodic attractor the two halves'
    largest steps are alike for every lag.

    Returns ``{"contracting", "lag", "rho", "ratio", "distance"}`` (``distance`` the last p-step).

    >>> mu = 0.95 * np.exp(2j * np.pi / 7.3)            # a focus turning 1/7.3 per period
    >>> z = 1e-3 * mu ** np.arange(50)
    >>> c = contracting(np.c_[z.real, z.imag]); c["contracting"], c["lag"], round(c["rho"], 2)
    (True, 1, 0.95)
    >>> contracting(np.random.default_rng(0).random((50, 2)))["contracting"]
    False
    """
    pts = np.asarray(points, dtype=float)
    no = {"contracting": False, "lag": 0, "rho": float("nan"), "ratio": float("nan"), "distance": float("nan")}
    if pts.ndim != 2 or not np.all(np.isfinite(pts)):
        return no
    for p in range(1, min(int(max_period), len(pts) // 4) + 1):
        d = np.max(np.abs(pts[p:] - pts[:-p]), axis=1)
        half = len(d) // 2
        first, second = float(d[:half].max()), float(d[half:].max())
        if not (first > 0.0 and second <= CONTRACTING_RATIO * first):
            continue
        tail = d[half:]
        pos = tail > 0
        if pos.sum() < 2:
            continue
        rho = float(np.exp(np.polyfit(np.arange(tail.size)[pos], np.log(tail[pos]), 1)[0]))
        if rho < CONTRACTING_RHO:
            return {"contracting": True, "lag": p, "rho": rho, "ratio": second / first,
                    "distance": float(d[-1])}
    return no


def settling(points: np.ndarray, period: int, tol: float = PERIOD_TOL) -> dict:
    """Whether points that repeat with ``period`` (:func:`detect_period`) stay there.

    The repeat distances ``d_k = |x_{k+p} - x_k|`` of a motion still converging onto its orbit
    shrink like ``rho^k`` (rho per forcing period: the modulus of the orbit's leading
    multiplier); the points then still travel about ``d_last rho / (1 - rho)`` (a geometric tail,
    an upper bound for a focus, whose distances shrink at the same rate).  They are *settled*
    when ``d_last`` is rounding (<= :data:`SETTLED_FLOOR`) or that remaining travel is at most
    :data:`SETTLED_FRACTION` times ``tol``, which is below the distance at which the smallest
    period would already repeat: a stable focus reached only part way, whose spiral makes the
    points repeat every ~p periods, is not reported with that spurious period.  ``rho`` is fitted
    to the logarithms of the last half of the distances.

    Returns ``{"settled", "distance" (d_last), "rho", "remaining"}``.

    >>> mu = 0.949 * np.exp(2j * np.pi / 3.1)          # a stable focus, rotating 1/3.1 per period
    >>> z = 3e-6 * mu ** np.arange(60)                 # converging onto the fixed point 0
    >>> pts = np.c_[z.real, z.imag]
    >>> p = detect_period(pts)
    >>> p, settling(pts, p)["settled"], round(settling(pts, p)["rho"], 2)
    (3, False, 0.95)
    >>> settling(np.array([[0.5, 0.1], [0.7, -0.2]] * 10), 2)["settled"]
    True
    """
    pts = np.asarray(points, dtype=float)
    p = int(period)
    if not 0 < p < len(pts):
        raise InputError(f"period={period!r} must be in 1 .. {len(pts) - 1} (the points repeat)")
    d = np.max(np.abs(pts[p:] - pts[:-p]), axis=1)
    last = float(d[-1])
    if last <= SETTLED_FLOOR:
        return {"settled": True, "distance": last, "rho": 0.0, "remaining": 0.0}
    tail = d[len(d) // 2:]
    pos = tail > 0
    if pos.sum() < 2:
        return {"settled": False, "distance": last, "rho": float("nan"), "remaining": float("inf")}
    k = np.arange(tail.size)[pos]
    rho = float(np.exp(np.polyfit(k, np.log(tail[pos]), 1)[0]))
    remaining = last * rho / (1.0 - rho) if rho < 1.0 else float("inf")
    return {"settled": remaining <= SETTLED_FRACTION * tol, "distance": last, "rho": rho,
            "remaining": remaining}
