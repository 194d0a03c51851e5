"""Coexisting attractors and their basins by multi-start (one batch of trajectories).

Every initial state (u, u') of an N x N grid over a box (or of a seeded random set) is integrated
in ONE :func:`~gearsym.numeric.flow.run_batch` call: ``transient`` periods discarded, ``record``
stroboscopic points kept.  Each trajectory's Poincaré set is then classified:

* period p = the smallest p <= record/2 with ``|P^{k+p} - P^k| <= 1e-6`` (:mod:`gearsym.numeric.periods`) for all
  recorded k; ``None`` (non-periodic: chaotic or not yet converged) when there is none;
* two periodic sets are the same attractor when the periods agree and every point of one is
  within ``MATCH_TOL`` of a point of the other (the sets compared as sets: the phase along the
  cycle does not matter);
* a non-periodic set belongs to the attractor of a representative when the median distance
  from its points to the representative's long Poincaré cloud (``lyapunov_periods`` points) is
  below ``CHAOS_TOL`` times the cloud's size.

For each attractor: period, motion class (regions visited over the record), basin fraction
(share of the initial states it attracts), the largest Lyapunov exponent from a tangent+QR run
(:func:`~gearsym.numeric.lyapunov.exponents_from_sums`) started on it, its Poincaré points and,
for a periodic one, the fixed point refined by shooting with its Floquet multipliers.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import defaults as D
from ..errors import InputError
from ..model.convert import check_params
from ..params import GearParams
from .flow import _check_count, motion_class, run_batch
from .lyapunov import exponents_from_sums
from .orbits import find_periodic_orbit
from .periods import detect_periods

MATCH_TOL = 1e-4
CHAOS_TOL = 0.02
#: Periods of the Lyapunov run started on each attractor.
LYAPUNOV_PERIODS = 2000


@dataclass(frozen=True)
class Attractor:
    """One attractor found by :func:`find_attractors`.

    period (None when not periodic), motion class, basin_fraction, max_lyapunov (per unit time),
    points (its Poincaré points), mapping (P_i structure of one period, periodic only),
    fixed_point and multipliers (shooting refinement, periodic only), count (initial states).
    """

    period: int | None
    motion: str
    basin_fraction: float
    max_lyapunov: float
    points: np.ndarray
    mapping: str
    fixed_point: np.ndarray | None
    multipliers: np.ndarray | None
    count: int

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {
            "period": self.period,
            "motion": self.motion,
            "basin_fraction": float(self.basin_fraction),
            "max_lyapunov": float(self.max_lyapunov),
            "points": self.points.tolist(),
            "mapping": self.mapping,
            "fixed_point": None if self.fixed_point is None else self.fixed_point.tolist(),
            "multipliers": None if self.multipliers is None else
            [[float(m.real), float(m.imag)] for m in self.multipliers],
            "count": int(self.count),
        }


@dataclass(frozen=True)
class AttractorSet:
    """Result of :func:`find_attractors`.

    attractors (sorted by decreasing basin fraction), labels (N x N ints into ``attractors`` for a
    grid, shape (N*N,) for a random set; -1: diverged or unclassified), u, v (the initial states,
    same shape as labels), params, grid N, ranges, transient, record, seed.
    """

    params: GearParams
    attractors: list
    labels: np.ndarray
    u: np.ndarray
    v: np.ndarray
    grid: int
    u_range: tuple
    v_range: tuple
    transient: int
    record: int
    seed: int | None = None
    notes: list = field(default_factory=list)

    def to_dict(self) -> dict:
        """{"attractors": [...], "grid": N, "u_range", "v_range", "transient", "record", "seed",
        "unclassified_fraction", "params"}."""
        return {
            "attractors": [a.to_dict() for a in self.attractors],
            "grid": self.grid,
            "u_range": list(self.u_range),
            "v_range": list(self.v_range),
            "transient": self.transient,
            "record": self.record,
            "seed": self.seed,
            "unclassified_fraction": float(np.mean(self.labels < 0)),
            "notes": list(self.notes),
            "params": self.params.as_dict(),
        }


def _same_cycle(a: np.ndarray, b: np.ndarray, tol: float) -> bool:
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    return bool(d.min(axis=1).max() <= tol and d.min(axis=0).max() <= tol)


def _nearest(a: np.ndarray, cloud: np.ndarray) -> np.ndarray:
    """Distance from each point of ``a`` to the nearest point of ``cloud``."""
    return np.sqrt(((a[:, None, :] - cloud[None, :, :]) ** 2).sum(axis=2)).min(axis=1)


def find_attractors(
    params: GearParams,
    grid: int = D.ATTRACTORS_GRID,
    u_range=D.ATTRACTORS_U_RANGE,
    v_range=D.ATTRACTORS_V_RANGE,
    transient: int = D.ATTRACTORS_TRANSIENT,
    record: int = D.ATTRACTORS_RECORD,
    seed: int | None = None,
    *,
    theta: float = 0.0,
    lyapunov_periods: int = LYAPUNOV_PERIODS,
) -> AttractorSet:
    """Find the coexisting attractors of the stroboscopic map and their basins.

    Parameters
    ----------
    params : the model parameters.
    grid : N; N x N initial states on a grid over u_range x v_range (or N*N random ones).
    u_range, v_range : the box of initial states (u, u') at t = theta / omega.
    transient, record : periods discarded, then recorded per trajectory.
    seed : None for the grid; an int for N*N uniformly random initial states (numpy
        default_rng(seed)).
    theta : phase of the stroboscopic section.
    lyapunov_periods : length of the tangent+QR run started on each attractor.

    Returns
    -------
    AttractorSet (module docstring for the classification).

    Example
    -------
    >>> s = find_attractors(GearParams(f_av=0.25), grid=12, transient=300, record=32)
    >>> sorted(a.motion for a in s.attractors)
    ['double-sided', 'no-impact', 'single-sided']
    """
    check_params(params)
    grid = _check_count(grid, "grid", 1)
    transient = _check_count(transient, "transient", 0)
    record = _check_count(record, "record", 2)
    lyapunov_periods = _check_count(lyapunov_periods, "lyapunov_periods", 1)
    for nm, r in (("u_range", u_range), ("v_range", v_range)):
        try:
            lo, hi = float(r[0]), float(r[1])
        except (TypeError, ValueError, IndexError):
            raise InputError(f"{nm}={r!r} must be a pair (low, high)") from None
        if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
            raise InputError(f"{nm}={r!r} must satisfy low < high, both finite")
    u_range = (float(u_range[0]), float(u_range[1]))
    v_range = (float(v_range[0]), float(v_range[1]))
    if seed is None:
        uu, vv = np.meshgrid(np.linspace(*u_range, grid), np.linspace(*v_range, grid), indexing="xy")
    else:
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
            raise InputError(f"seed={seed!r} must be an integer or None")
        rng = np.random.default_rng(int(seed))
        uu = rng.uniform(*u_range, grid * grid)
        vv = rng.uniform(*v_range, grid * grid)
    X = np.stack([uu.ravel(), vv.ravel()], axis=1)
    res = run_batch(params, X, n_transient=transient, n_record=record, theta=theta)
    pts = res.poincare
    ok = res.status == 0
    per = detect_periods(pts, max_period=pts.shape[1] // 2)
    labels = np.full(X.shape[0], -1, dtype=int)
    reps: list[dict] = []
    chaotic = []
    for i in np.flatnonzero(ok):
        p = int(per[i])
        if not p:
            chaotic.append(int(i))
            continue
        cyc = pts[i, -p:]
        for k, r in enumerate(reps):
            if r["period"] == p and _same_cycle(cyc, r["cycle"], MATCH_TOL):
                labels[i] = k
                break
        else:
            reps.append({"period": p, "cycle": cyc, "index": i})
            labels[i] = len(reps) - 1
    # non-periodic sets: compared with the long Poincaré cloud of a representative
    pending = np.array(chaotic, dtype=int)
    while pending.size:
        i = int(pending[0])
        cloud = run_batch(params, pts[i, -1], n_transient=0, n_record=lyapunov_periods,
                          theta=theta).poincare[0]
        size = float(np.max(cloud.max(axis=0) - cloud.min(axis=0))) or 1.0
        d = np.array([np.median(_nearest(pts[j], cloud)) for j in pending])
        member = d <= CHAOS_TOL * size
        member[0] = True
        reps.append({"period": 0, "index": i, "cloud": cloud})
        labels[pending[member]] = len(reps) - 1
        pending = pending[~member]
    notes = []
    if np.any(~ok):
        notes.append(f"{int(np.sum(~ok))} trajectories diverged or chattered (label -1)")
    attractors = []
    if reps:
        starts = np.array([pts[r["index"], -1] for r in reps])
        ly = run_batch(params, starts, n_transient=0, n_record=lyapunov_periods, theta=theta,
                       tangent=True, qr=True, cross_capacity=64 * max(1, max(r["period"] for r in reps)))
        lam = exponents_from_sums(ly.lyap_sums, lyapunov_periods, ly.period)[:, 0]
        for k, r in enumerate(reps):
            p = r["period"]
            count = int(np.sum(labels == k))
            fp = mu = None
            mapping = ""
            if p:
                points = r["cycle"]
                orb = find_periodic_orbit(params, p, guess=points[-1], theta=theta)
                if orb.converged:
                    fp, mu, mapping = orb.fixed_point, orb.multipliers, orb.mapping
                else:
                    notes.append(f"attractor {k}: shooting for period {p} did not converge")
            else:
                points = ly.poincare[k]
            attractors.append(Attractor(p or None, motion_class(int(ly.visited[k])),
                                        count / X.shape[0], float(lam[k]), np.array(points),
                                        mapping, fp, mu, count))
    order = sorted(range(len(attractors)), key=lambda k: -attractors[k].count)
    remap = np.full(len(attractors) + 1, -1)
    for new, old in enumerate(order):
        remap[old] = new
    labels = np.where(labels >= 0, remap[labels], -1)
    attractors = [attractors[k] for k in order]
    shape = uu.shape if seed is None else (grid * grid,)
    return AttractorSet(params, attractors, labels.reshape(shape), uu.reshape(shape),
                        vv.reshape(shape), grid, u_range, v_range, transient, record, seed, notes)

