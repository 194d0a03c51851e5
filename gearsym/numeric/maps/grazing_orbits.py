"""Grazing trajectories and grazing periodic orbits (paper Section 3.3, Figures 7-9).

A trajectory grazes the boundary ``u = b`` (b = +-1) at ``t_g`` when it touches it with zero
normal velocity, eq. (32): ``u(t_g) = b``, ``u'(t_g) = 0``, ``u''(t_g) != 0``.  At ``(b, 0)``
the dead zone vanishes, so in both adjacent regions

    u''(t_g) = q(t_g) = f_av + f_e omega^2 cos(omega t_g + phi)

(the closed form of :mod:`gearsym.symbolic.grazing`).  ``q > 0`` makes ``t_g`` a minimum of u
(the flow touches from above: from D1 at b = +1, from D2 at b = -1); ``q < 0`` a maximum
(from D2 at b = +1, from D3 at b = -1).

Numerically, grazings are local extrema of u within a tolerance of +-1: the extrema are
bracketed by sign changes of u' in the engine's dense output and refined by Newton on
``u'(t) = 0`` (``t <- t - u'/u''``) with the state at each trial time from the mpmath reference
integrator (:func:`gearsym.numeric.reference.precise.precise_flow`) started at the nearest dense sample.

:func:`solve_grazing` solves for the phase ``phi`` (or the load ``f_av``, or any parameter) at
which the period-n orbit's extreme value of u equals +-1: a 1-D root solve (Brent) with the
orbit found by shooting at each trial value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ...codegen import compiled
from ... import defaults as D
from ...errors import InputError
from ...labels import boundary_label
from ...model.convert import as_model, check_parameter
from ...params import GearParams
from ..engine.flow import _check_count, _check_state, model_labels, run_batch
from ..engine.propagator import build_tables, steps_per_period
from ..reference.precise import precise_flow
from .orbits import find_periodic_orbit

#: Dense samples per period used to bracket the extrema of u.
SAMPLES_PER_PERIOD = 720


def q_of_t(params: GearParams, t: float, boundary: int = 0) -> float:
    """u'' at (u_b, 0) on a boundary (the symbolic grazing condition's q(t)); the fields of both
    sides agree there.  For the paper q(t) = f_av + f_e omega^2 cos(omega t + phi).

    >>> round(q_of_t(GearParams(f_av=0.1), 0.0), 6)
    0.193025
    """
    cm = compiled(params)
    return cm.accel(params, t, float(cm.bounds(params)[boundary]), 0.0, boundary + 1)


def _accel(params: GearParams, t: float, u: float, v: float) -> float:
    return compiled(params).accel(params, t, u, v)


def _state(params, ts, xs, t) -> tuple[float, float]:
    if t == ts:
        return float(xs[0]), float(xs[1])
    if t > ts:
        r = precise_flow(params, (float(xs[0]), float(xs[1])), ts, [t], dps=20)
        return float(r.states[0][0]), float(r.states[0][1])
    raise ValueError("backwards")


def orbit_extrema(params: GearParams, x0, periods: int = 1, theta: float = 0.0,
                  t0: float | None = None) -> list[dict]:
    """All local extrema of u on ``[t0, t0 + periods T]`` of the trajectory from ``x(t0) = x0``.

    Each extremum is a dict {"t", "u", "v" (~0), "a" = u''(t), "kind" ("max"/"min"),
    "q" = q(t)}; t is refined by Newton on u'(t) = 0 to ~1e-13.

    Parameters: params; x0 (u, u'); periods; theta (section phase, t0 = theta/omega by default).

    >>> ex = orbit_extrema(GearParams(f_av=0.25), (1.5, 0.0), periods=1)
    >>> len(ex) >= 2
    True
    """
    periods = _check_count(periods, "periods", 1)
    x0 = _check_state(x0)
    T = params.period
    if t0 is None:
        t0 = theta / params.omega
    steps = max(SAMPLES_PER_PERIOD, steps_per_period(params))
    tab = build_tables(params, t_off=t0, steps=steps)
    res = run_batch(params, x0, n_record=periods, start_time=np.array([t0]), tables=tab,
                    dense_output=True)
    d = np.concatenate([[[t0, x0[0], x0[1]]], res.dense[0]])
    d = d[d[:, 0] <= t0 + periods * T + 1e-9]
    out = []
    v = d[:, 2]
    for i in range(len(d) - 1):
        if v[i] == 0.0 or v[i] * v[i + 1] < 0:
            ts, xs = d[i, 0], d[i, 1:]
            t = ts if v[i] == 0 else ts - v[i] / _accel(params, ts, xs[0], xs[1])
            t = min(max(t, ts), d[i + 1, 0])
            for _ in range(30):
                u, vv = _state(params, ts, xs, t)
                a = _accel(params, t, u, vv)
                if a == 0:
                    break
                dt = -vv / a
                t = min(max(t + dt, ts), d[i + 1, 0])
                if abs(dt) < 1e-14 * max(1.0, abs(t)):
                    break
            u, vv = _state(params, ts, xs, t)
            a = _accel(params, t, u, vv)
            out.append({"t": float(t), "u": u, "v": vv, "a": a, "kind": "max" if a < 0 else "min",
                        "q": q_of_t(params, t)})
    return out


@dataclass(frozen=True)
class GrazingPoint:
    """A local extremum of u within ``tol`` of a boundary b = +-1.

    t, u, v (= u', ~0), a (= u''), q (= q(t), the closed-form u'' at (b, 0)), boundary b,
    distance u - b, side: the region the flow touches from ("D1"/"D2"/"D3"), and
    ``consistent``: the sign of q makes it a tangency from that side (q > 0 minimum, q < 0 maximum).
    """

    t: float
    u: float
    v: float
    a: float
    q: float
    boundary: int | str
    distance: float
    side: str
    consistent: bool
    element: str | None = None
    contact_side: str | None = None

    def to_dict(self) -> dict:
        """JSON-ready dict (``element`` and ``contact_side`` only for a model of several elements:
        the paper's form keeps its schema)."""
        return {k: (float(v) if isinstance(v, float) else v) for k, v in self.__dict__.items()
                if not (k in ("element", "contact_side") and v is None)}


def _labels(params):
    return model_labels(as_model(params).structure)


def boundary_value(params, which) -> float:
    """u of a boundary: ``which`` an element and side (``"mesh:drive"``), or +1 (the top
    boundary) / -1 (the bottom one); for the paper u = +1 and -1."""
    b = compiled(params).bounds(params)
    return float(b[_labels(params).boundary_index(which)])


def _side(params, b: int, kind: str) -> str:
    """The region a grazing at boundary index b touches from: above it for a minimum of u."""
    return f"D{b + 1}" if kind == "min" else f"D{b + 2}"


def _which(params, b: int):
    """How a grazing names boundary b: the paper's +1 / -1 for one element, else ``mesh drive``."""
    lab = _labels(params)
    if len(lab.elements) == 1:
        return 1 if b == 0 else -1
    return boundary_label(*lab.boundaries[b])


def trajectory_grazings(params: GearParams, x0, duration_periods: int = D.GRAZING_PERIODS, t0: float = 0.0,
                        tol: float = D.GRAZING_TOL) -> list[GrazingPoint]:
    """Where the trajectory from ``x(t0) = x0`` grazes u = +-1: extrema of u with |u -+ 1| <= tol.

    The sign of u'' there is compared with q(t) (eq. (32) and the symbolic layer): a minimum
    (u'' > 0) touches from above, a maximum from below.

    >>> g = trajectory_grazings(GearParams(f_av=0.075, phi=4.47), (1.0, 0.3), 1)
    >>> all(abs(p.v) < 1e-9 for p in g)
    True
    """
    ex = orbit_extrema(params, x0, periods=duration_periods, t0=t0)
    lab = _labels(params)
    bounds = compiled(params).bounds(params)
    # the paper's form: its two boundaries, top first; a model of several elements: every one
    order = [0, len(bounds) - 1] if len(lab.elements) == 1 else range(len(bounds))
    out = []
    for e in ex:
        for b in order:
            ub = float(bounds[b])
            if abs(e["u"] - ub) <= tol:
                side = _side(params, b, e["kind"])
                cons = (e["q"] > 0) == (e["kind"] == "min")
                extra = () if len(lab.elements) == 1 else lab.boundaries[b]
                out.append(GrazingPoint(e["t"], e["u"], e["v"], e["a"], e["q"], _which(params, b), e["u"] - ub,
                                        side, cons, *extra))
    return out


#: The initial states of the paper's Figures 7 and 8 (f_av, phi, x0), and the 0.0596 reading.
PAPER_CASES = (
    ("fig7a/fig8a", 0.075, 4.47, (1.0, 0.3)),
    ("fig7b", 0.596, 4.21, (1.0, 0.4)),
    ("fig8b", 0.596, 4.21, (1.0, -0.3)),
    ("fig7b (f_av=0.0596)", 0.0596, 4.21, (1.0, 0.4)),
    ("fig8b (f_av=0.0596)", 0.0596, 4.21, (1.0, -0.3)),
)


def paper_grazing_cases(base: GearParams | None = None, duration_periods: int = 1,
                        tol: float = 0.05) -> list[dict]:
    """Integrate the paper's grazing trajectories (Section 3.3) and report their near-grazings.

    For each case: name, f_av, phi, x0, the grazing points (|u -+ 1| <= tol at an extremum of u),
    and the extremum closest to a boundary (whatever its distance).

    >>> rows = paper_grazing_cases()
    >>> len(rows)
    5
    """
    base = base or GearParams()
    rows = []
    for name, fav, ph, x0 in PAPER_CASES:
        p = base.with_(f_av=fav, phi=ph)
        ex = orbit_extrema(p, x0, periods=duration_periods, t0=0.0)
        g = trajectory_grazings(p, x0, duration_periods, 0.0, tol)
        top, bottom = boundary_value(p, 1), boundary_value(p, -1)
        closest = min(ex, key=lambda e: min(abs(e["u"] - top), abs(e["u"] - bottom))) if ex else None
        rows.append({"case": name, "f_av": fav, "phi": ph, "x0": list(x0),
                     "grazings": [x.to_dict() for x in g], "closest_extremum": closest,
                     "extrema": ex})
    return rows


@dataclass(frozen=True)
class GrazingOrbit:
    """A periodic orbit grazing u = b, from :func:`solve_grazing`.

    param, value (the solved parameter), params (GearParams at the solution), period n,
    fixed_point, boundary b, extremum ("max"/"min"), point (the GrazingPoint: u = b, u' = 0,
    u'' = q(t_g)), residual u_ext - b, mapping and multipliers of the orbit.
    """

    param: str
    value: float
    params: GearParams
    period: int
    fixed_point: np.ndarray
    boundary: int | str
    extremum: str
    point: GrazingPoint
    residual: float
    mapping: str
    multipliers: np.ndarray

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"param": self.param, self.param: float(self.value), "period": self.period,
                "fixed_point": self.fixed_point.tolist(), "boundary": self.boundary,
                "extremum": self.extremum, "point": self.point.to_dict(),
                "residual": float(self.residual), "mapping": self.mapping,
                "multipliers": [[float(m.real), float(m.imag)] for m in self.multipliers],
                "params": self.params.as_dict()}


def _extreme(params, x, n, theta, kind):
    ex = orbit_extrema(params, x, periods=n, theta=theta)
    ex = [e for e in ex if e["kind"] == kind]
    if not ex:
        return None
    return max(ex, key=lambda e: e["u"]) if kind == "max" else min(ex, key=lambda e: e["u"])


def solve_grazing(params: GearParams, param: str = "f_av", bracket=None, period: int = 1,
                  which: int = 1, extremum: str | None = None, guess=None, theta: float = 0.0,
                  n_scan: int = 16, xtol: float = 1e-12) -> GrazingOrbit:
    """Solve for the value of ``param`` at which the period-n orbit grazes the boundary ``which``
    (an element and side, ``"mesh:drive"``, or +1 / -1: the top / bottom boundary, u = +-1 for
    the paper).

    g(p) = u_ext(p) - which, with u_ext the largest local maximum (``extremum="max"``) or the
    smallest local minimum (``"min"``) of u over the orbit found by shooting at p (guess
    carried from the previous trial).  ``bracket`` = (a, b) is scanned at ``n_scan`` points for
    a sign change, then Brent's method refines it to ``xtol``.  ``extremum`` defaults to the one
    of u_min, u_max closer to ``which`` at the first trial value.

    Returns a GrazingOrbit; raises InputError when no sign change is found in the bracket, or
    when the sign change is a jump between coexisting orbits (|u_ext - which| > 1e-6 at the root).

    >>> g = solve_grazing(GearParams(), "f_av", (0.2, 0.125), guess=(1.5, 0.0), which=1,
    ...                   extremum="min")      # the no-impact orbit touches u = 1 from above
    >>> abs(g.point.u - 1) < 1e-8 and abs(g.point.v) < 1e-8
    True
    """
    check_parameter(params, param)
    bidx = _labels(params).boundary_index(which)  # an InputError for a boundary the model lacks
    if extremum not in (None, "max", "min"):
        raise InputError(f"extremum={extremum!r} must be 'max', 'min' or None")
    period = _check_count(period, "period", 1)
    if bracket is None:
        bracket = (0.0, 2 * math.pi) if param == "phi" else None
    if bracket is None:
        raise InputError("give bracket=(a, b) for the parameter")
    a, b = float(bracket[0]), float(bracket[1])
    state = {"x": None if guess is None else np.asarray(guess, float)}

    def orbit(p):
        q = params.with_(**{param: p})
        orb = find_periodic_orbit(q, period, guess=state["x"], theta=theta)
        if not orb.converged:
            orb = find_periodic_orbit(q, period, guess=None, theta=theta)
        if not orb.converged:
            raise InputError(f"no period-{period} orbit at {param}={p}")
        state["x"] = orb.fixed_point
        return q, orb

    ub = boundary_value(params, which)
    q0, o0 = orbit(a)
    if extremum is None:
        ex = orbit_extrema(q0, o0.fixed_point, periods=period, theta=theta)
        umax = max(e["u"] for e in ex)
        umin = min(e["u"] for e in ex)
        extremum = "max" if abs(umax - ub) < abs(umin - ub) else "min"

    def g(p):
        q, o = orbit(p)
        e = _extreme(q, o.fixed_point, period, theta, extremum)
        return (e["u"] - ub) if e is not None else float("nan")

    grid = np.linspace(a, b, max(2, int(n_scan)))
    vals, guesses = [], []
    lo = hi = None
    for p in grid:
        vals.append(g(p))
        guesses.append(state["x"])
        if len(vals) > 1 and np.isfinite(vals[-1]) and np.isfinite(vals[-2]) and vals[-1] * vals[-2] <= 0:
            lo, hi = grid[len(vals) - 2], p
            break
    if lo is None:
        rng = (float(np.nanmin(vals)), float(np.nanmax(vals)))
        raise InputError(f"the orbit's {extremum} of u - ({which}) does not change sign for {param} in "
                         f"[{a}, {b}] (range {rng[0]:.4g} .. {rng[1]:.4g}): no grazing there")
    state["x"] = guesses[-2]
    root = brentq(g, min(lo, hi), max(lo, hi), xtol=xtol, rtol=1e-15, maxiter=200)
    q, o = orbit(root)
    e = _extreme(q, o.fixed_point, period, theta, extremum)
    if e is None or abs(e["u"] - ub) > 1e-6:
        raise InputError(
            f"the sign change of u_{extremum} - ({which}) in {param} near {root:.10g} is a jump of the "
            f"orbit (shooting moved to another coexisting orbit), not a grazing; give --guess and a "
            f"narrower bracket")
    lab = _labels(params)
    extra = () if len(lab.elements) == 1 else lab.boundaries[bidx]
    name = _which(params, bidx)
    pt = GrazingPoint(e["t"], e["u"], e["v"], e["a"], e["q"], name, e["u"] - ub,
                      _side(params, bidx, extremum), (e["q"] > 0) == (extremum == "min"), *extra)
    return GrazingOrbit(param, float(root), q, period, o.fixed_point, name, extremum, pt,
                        e["u"] - ub, o.mapping, o.multipliers)


def solve_grazing_phase(params: GearParams, period: int = 1, which: int = 1, **kw) -> GrazingOrbit:
    """The phase phi in [0, 2 pi) at which the period-n orbit grazes u = which (see :func:`solve_grazing`).

    Note: phi shifts the forcing against the stiffness modulation k(t) only, so the orbit's
    extremes depend on phi through k1 alone; a root often does not exist (InputError then).

    >>> try:
    ...     solve_grazing_phase(GearParams(f_av=0.1), which=-1)
    ... except InputError as exc:
    ...     print("no root")
    no root
    """
    kw.setdefault("bracket", (0.0, 2 * math.pi))
    return solve_grazing(params, "phi", period=period, which=which, **kw)


def solve_grazing_load(params: GearParams, bracket, period: int = 1, which: int = 1, **kw) -> GrazingOrbit:
    """The load f_av in ``bracket`` at which the period-n orbit grazes u = which (see :func:`solve_grazing`).

    >>> g = solve_grazing_load(GearParams(), (0.2, 0.125), guess=(1.5, 0.0), extremum="min")
    >>> round(g.value, 6)
    0.131478
    """
    return solve_grazing(params, "f_av", bracket=bracket, period=period, which=which, **kw)
