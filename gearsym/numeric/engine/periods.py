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
