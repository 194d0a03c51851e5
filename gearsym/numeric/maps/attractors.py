"""Coexisting attractors and their basins by multi-start (one batch of trajectories).

The initial states lie on a 2-D slice of the state space: two named components (for the paper's
model u and u'; for an n-coordinate model any two of q_1 .. q_n, q_1' .. q_n', default the first
coordinate and its velocity) vary over a box, the others are held at the values of a base state
(default rest).  Every initial state of an N x N grid over the box (or of a seeded random set) is integrated
in ONE :func:`~gearsym.numeric.engine.flow.run_batch` call: ``transient`` periods discarded, ``record``
stroboscopic points kept.  Each trajectory's Poincaré set is then classified:

* period p = the smallest p <= record/2 with ``|P^{k+p} - P^k| <= 1e-6`` (:mod:`gearsym.numeric.engine.periods`) for all
  recorded k; ``None`` (non-periodic: chaotic or not yet converged) when there is none;
* two periodic sets are the same attractor when the periods agree and every point of one is
  within ``MATCH_TOL`` of a point of the other (the sets compared as sets: the phase along the
  cycle does not matter);
* a non-periodic set belongs to the attractor of a representative when the median distance
  from its points to the representative's long Poincaré cloud (``lyapunov_periods`` points) is
  below ``CHAOS_TOL`` times the cloud's size.

Periodic sets are compared in the full state (all 2n components).  For each attractor: period,
motion class (regions visited over the record; for n > 1 the class of every clearance element), basin fraction
(share of the initial states it attracts), the largest Lyapunov exponent from a tangent+QR run
(:func:`~gearsym.numeric.maps.lyapunov.exponents_from_sums`) started on it, its Poincaré points and,
for a periodic one, the fixed point refined by shooting with its Floquet multipliers.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ... import defaults as D
from ...errors import InputError
from ...model.convert import as_model, check_params
from ...params import GearParams
from ..engine.flow import _check_count, _check_state, motion_of, run_batch, state_names
from ..engine.periods import detect_periods
from .lyapunov import exponents_from_sums
from .orbits import find_periodic_orbit

MATCH_TOL = 1e-4
CHAOS_TOL = 0.02
#: Periods of the Lyapunov run started on each attractor.
LYAPUNOV_PERIODS = 2000


@dataclass(frozen=True)
class Attractor:
    """One attractor found by :func:`find_attractors`.

    period (None when not periodic), motion class (for n > 1 the combined class of the
    clearance elements, ``elements`` the class of each), basin_fraction, max_lyapunov (per unit
    time), points (its Poincaré points, full states), mapping (P_i structure of one period, periodic only),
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
    elements: dict | None = None

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        extra = {} if self.elements is None else {"elements": dict(self.elements)}
        return {
            **extra,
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
    same shape as labels), params, grid N, ranges (u_range, v_range: the box of the two slice
    components), transient, record, seed; slice (the names of the two components), base_state
    (the full state the slice passes through; its slice components are replaced by the grid),
    state (all component names).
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
    slice: tuple = ("u", "u'")
    base_state: np.ndarray | None = None
    state: tuple = ("u", "u'")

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
            "slice": list(self.slice),
            "state": list(self.state),
            "base_state": None if self.base_state is None else self.base_state.tolist(),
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
    slice: tuple[str, str] | None = None,
    base_state=None,
) -> AttractorSet:
    """Find the coexisting attractors of the stroboscopic map and their basins.

    Parameters
    ----------
    params : the model parameters (GearParams or any Model).
    grid : N; N x N initial states on a grid over u_range x v_range (or N*N random ones).
    u_range, v_range : the box of initial states at t = theta / omega: the ranges of the first
        and the second slice component.
    slice : the two state components varied (names of :func:`gearsym.numeric.engine.flow.state_names`,
        e.g. ``("u_p", "u_p'")``); default the first coordinate and its velocity.
    base_state : the full state (2n numbers) the other components are held at; default rest.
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
    model = as_model(params)
    st = model.structure
    names = tuple(state_names(st.coordinates)[1:-1].split(", "))
    sl = (names[0], names[st.n]) if slice is None else tuple(slice)
    if len(sl) != 2 or sl[0] == sl[1] or any(c not in names for c in sl):
        raise InputError(f"slice={slice!r} must name two different state components of "
                         f"{', '.join(names)}")
    i_u, i_v = names.index(sl[0]), names.index(sl[1])
    base_x = (np.zeros(2 * st.n) if base_state is None else
              _check_state(base_state, "base_state", 2 * st.n, st.coordinates).astype(float))
    if base_x.ndim != 1:
        raise InputError(f"base_state must be one state {state_names(st.coordinates)}")
    if seed is None:
        uu, vv = np.meshgrid(np.linspace(*u_range, grid), np.linspace(*v_range, grid), indexing="xy")
    else:
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
            raise InputError(f"seed={seed!r} must be an integer or None")
        rng = np.random.default_rng(int(seed))
        uu = rng.uniform(*u_range, grid * grid)
        vv = rng.uniform(*v_range, grid * grid)
    X = np.repeat(base_x[None, :], uu.size, axis=0)
    X[:, i_u], X[:, i_v] = uu.ravel(), vv.ravel()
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
                try:
                    orb = find_periodic_orbit(params, p, guess=points[-1], theta=theta)
                except InputError as exc:  # shooting not (yet) available for this model
                    notes.append(f"attractor {k}: no shooting refinement ({exc})")
                    orb = None
                if orb is not None and orb.converged:
                    fp, mu, mapping = orb.fixed_point, orb.multipliers, orb.mapping
                elif orb is not None:
                    notes.append(f"attractor {k}: shooting for period {p} did not converge")
            else:
                points = ly.poincare[k]
            motion, elems = motion_of(params, int(ly.branches[k]))
            if st.n == 1 and len(elems) == 1:
                elems = None  # the paper's form: the motion is the element's class
            attractors.append(Attractor(p or None, motion, count / X.shape[0], float(lam[k]),
                                        np.array(points), mapping, fp, mu, count, elems))
    order = sorted(range(len(attractors)), key=lambda k: -attractors[k].count)
    remap = np.full(len(attractors) + 1, -1)
    for new, old in enumerate(order):
        remap[old] = new
    labels = np.where(labels >= 0, remap[labels], -1)
    attractors = [attractors[k] for k in order]
    shape = uu.shape if seed is None else (grid * grid,)
    return AttractorSet(params, attractors, labels.reshape(shape), uu.reshape(shape),
                        vv.reshape(shape), grid, u_range, v_range, transient, record, seed, notes,
                        sl, base_x, names)

