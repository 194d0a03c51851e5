"""Response measures of a steady state and the frequency response (up/down sweeps, continued branches).

A steady state (a periodic orbit, or any recorded stretch of an attractor) is propagated by the
exact-switching kernel with dense output: the state (t, u, u') at every sub-step end and at every
crossing of a boundary.  Between two consecutive nodes the motion lies in one region r, where it
is smooth, so on each segment [t_a, t_b] the displacement is represented by the two-point Hermite
polynomial of degree 9 through the jets (u, u', u'', u''', u'''') at both ends: u'' = F^(r)_2(t, u,
u') from the derived field of that region (at a crossing the side of the segment) and its total
derivatives along the flow, u''' = dF/dt + dF/du u' + dF/du' u'' and so on (SymPy).  The error
is O(h^10 / (10! 4^5)) in the sub-step h (<= 0.3 / the model's rate scale), i.e. at rounding
level: the integrals below are exact to ~1e-14.

Measures over the recorded time span [t0, t0 + n T] (n = the orbit's period for a periodic orbit):

* ``u_min``, ``u_max`` -- exact extrema of u (the kernel's in-step polynomials), ``u_p2p = u_max -
  u_min`` the peak-to-peak dynamic transmission error (DTE);
* ``u_mean = <u>``, ``u_rms = sqrt(<u^2>)`` and ``u_rms_ac = sqrt(<u^2> - <u>^2)``, with
  ``<g> = (1 / (n T)) int g dt`` by 8-point Gauss-Legendre on every segment;
* the dynamic mesh force ``F(t) = sum_e [d_e(u) c_e delta' + k_e(t) f_e(delta)]`` -- the force of
  the clearance elements (for the paper's model ``2 xi u' + (1 + k1 cos wt) f(u)``) -- with
  ``force_max``, ``force_min`` (maximised on the interpolant of the best segment by Brent's
  method), ``force_mean`` and ``force_rms``;
* the dynamic factor ``force_max / F_static``, ``F_static`` the static mesh force (the mean load:
  ``f_av`` for the gear form);
* ``contact_fraction`` -- the fraction of time in regions where an element is in contact (exact:
  sums of segment lengths between located crossings);
* ``impacts`` -- crossings per period into contact from a gap, by boundary subset (for the gear
  pair ``dD21`` drive side, ``dD23`` back side).

:func:`frequency_response` computes them along up/down sweeps (the attractor followed from value
to value, so jumps show) and along continued periodic branches with their stability and events.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Sequence

import numpy as np
import sympy as sp

from ...codegen import compiled
from ...errors import InputError
from ...symbolic.regions import branch_expr, symbolic_model
from ...model.convert import as_model, check_parameter
from ...labels import COL_CODE, COL_T, COL_X, INTO
from ...status import Status
from ..engine.flow import _check_count, _check_state, motion_of, run_batch
from ..engine.propagator import build_tables, steps_per_period

#: Sub-steps per period of the dense propagation (0: the kernel's own number, whose tables the
#: sweeps and the continuation have already built).
DENSE_STEPS = 0
#: Highest derivative of u in the jets at the segment ends (Hermite degree 2 JET_ORDER + 1).
JET_ORDER = 4
#: Gauss-Legendre nodes per segment.
GL_NODES = 8
#: Periods measured for a steady state that is not periodic (chaotic or not settled).
APERIODIC_PERIODS = 32
#: Names of the measures in the order of the JSON output.
MEASURES = ("u_p2p", "u_rms", "u_rms_ac", "u_mean", "u_min", "u_max", "force_max", "force_min",
            "force_rms", "force_mean", "dynamic_factor", "contact_fraction", "impacts_per_period")

_GL_X, _GL_W = np.polynomial.legendre.leggauss(GL_NODES)


@dataclass(frozen=True)
class ResponseMeasures:
    """The measures of one steady state (module docstring); ``impacts`` maps subset names to
    crossings into contact per period; ``periods`` is the number of forcing periods measured."""

    u_min: float
    u_max: float
    u_mean: float
    u_rms: float
    u_rms_ac: float
    force_max: float
    force_min: float
    force_mean: float
    force_rms: float
    static_force: float
    dynamic_factor: float
    contact_fraction: float
    impacts: dict
    periods: int
    motion: str
    status: str = Status.OK.label

    @property
    def u_p2p(self) -> float:
        """Peak-to-peak u: u_max - u_min."""
        return self.u_max - self.u_min

    @property
    def impacts_per_period(self) -> float:
        """All impacts (every kind) per period."""
        return float(sum(self.impacts.values()))

    def value(self, name: str) -> float:
        """The measure ``name`` (one of :data:`MEASURES`)."""
        if name not in MEASURES:
            raise InputError(f"measure {name!r} is unknown; allowed: {', '.join(MEASURES)}")
        return float(getattr(self, name))

    def to_dict(self) -> dict:
        """JSON-ready dict of every measure."""
        d = {m: float(getattr(self, m)) for m in MEASURES}
        d.update(impacts=dict(self.impacts), periods=self.periods, motion=self.motion,
                 status=self.status, static_force=self.static_force)
        return d


@dataclass(frozen=True)
class _Functions:
    jet: tuple  # per region: (u'', u''', u'''')(t, u, v, *params) along the flow
    force: tuple  # per region: mesh force(t, u, v, *params)
    contact: np.ndarray  # per region: any element in contact
    static: Any  # static mesh force(*params)
    impact_codes: dict  # code -> subset name, for crossings from a gap into contact
    subset_regions: dict  # code -> (source index, target index)


@lru_cache(maxsize=16)
def _functions(structure) -> _Functions:
    """Numeric u'' and mesh force of every region, lambdified from the derived SymPy fields."""
    if structure.n != 1:
        raise InputError(f"response measures need a one-coordinate model; {structure.name!r} has "
                         f"{structure.n} coordinates")
    sm = symbolic_model(structure)
    u, v = sm.x
    args = (sm.t, u, v, *sm.PARAMS)
    acc, frc, contact = [], [], []
    for reg in sm.regions:
        a2 = reg.field[1]
        derivs = [a2]
        for _ in range(JET_ORDER - 2):
            g = derivs[-1]
            derivs.append(sp.diff(g, sm.t) + sp.diff(g, u) * v + sp.diff(g, v) * a2)
        acc.append(sp.lambdify(args, derivs, "numpy"))
        total = sp.Integer(0)
        for e, lab in zip(structure.elements, reg.branches):
            delta = e.direction[0] * u
            damp = e.damping * e.direction[0] * v if (e.damping_when == "always" or lab != "0") else 0
            g_e = branch_expr(lab, delta, e.gap_drive, e.gap_back)
            total += damp + e.stiffness_expr(structure.omega, sm.t) * g_e
        frc.append(sp.lambdify(args, total, "numpy"))
        contact.append(any(lab != "0" for lab in reg.branches))
    static = sp.lambdify(sm.PARAMS, structure.load[0], "numpy")
    idx = {r.name: i for i, r in enumerate(sm.regions)}
    impact, sreg = {}, {}
    several = len(structure.elements) > 1
    for s in sm.subsets:
        a, b = idx[s.source], idx[s.target]
        sreg[s.code] = (a, b)
        if s.direction == INTO:  # an element comes into contact (for the paper: from D2)
            impact[s.code] = f"{structure.elements[s.element].name} {s.side} ({s.name})" if several else s.name
    return _Functions(tuple(acc), tuple(frc), np.array(contact), static, impact, sreg)


def _vectorised(fn, t, u, v, vals) -> np.ndarray:
    return np.broadcast_to(np.asarray(fn(t, u, v, *vals), dtype=float), np.shape(t))


@lru_cache(maxsize=8)
def _hermite_inverse(order: int) -> np.ndarray:
    """Inverse of the map from the coefficients of a polynomial of degree 2 order + 1 on [0, 1]
    to its derivatives 0 .. order at s = 0 and s = 1 (the two-point Hermite interpolant)."""
    n = 2 * (order + 1)
    A = np.zeros((n, n))
    for j in range(order + 1):
        for c in range(j, n):
            fall = math.factorial(c) / math.factorial(c - j)
            A[j, c] = fall if c == j else 0.0
            A[order + 1 + j, c] = fall
    return np.linalg.inv(A)


def _hermite_coefficients(ja: np.ndarray, jb: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Monomial coefficients in s (time t_a + h s, s in [0, 1]) of the two-point Hermite
    polynomials through the jets ja, jb (S, J) -- u, u', u'', ... at both ends of S segments."""
    J = ja.shape[1]
    scale = h[:, None] ** np.arange(J)[None, :]
    rhs = np.concatenate([ja * scale, jb * scale], axis=1)
    return rhs @ _hermite_inverse(J - 1).T


def _hermite(ja: np.ndarray, jb: np.ndarray, h: np.ndarray, s: np.ndarray):
    """u(s) and u'(s) at the points s (N,) of every segment: two (S, N) arrays."""
    coef = _hermite_coefficients(ja, jb, h)
    n = coef.shape[1]
    powers = s[:, None] ** np.arange(n)[None, :]
    dpow = np.zeros_like(powers)
    dpow[:, 1:] = np.arange(1, n)[None, :] * s[:, None] ** np.arange(n - 1)[None, :]
    return coef @ powers.T, (coef @ dpow.T) / h[:, None]


def response_measures(params, x0, periods: int = 1, *, theta: float = 0.0, transient: int = 0,
                      steps: int | None = None) -> ResponseMeasures:
    """The response measures of the motion from ``x0`` (at omega t = theta) over ``periods`` periods.

    For a periodic orbit give its fixed point and its period: the measures are then those of the
    orbit itself (module docstring: exact extrema, Gauss-Legendre on the quintic Hermite
    interpolant between located crossings).  ``transient`` periods are skipped first.

    >>> from gearsym import GearParams
    >>> from gearsym.numeric.maps.orbits import find_periodic_orbit
    >>> p = GearParams(k1=0.0, f_av=0.5, f_e=0.1, omega=0.5)
    >>> orb = find_periodic_orbit(p, guess=(1.5, 0.0))
    >>> m = response_measures(p, orb.fixed_point)
    >>> closed = 2 * 0.1 * 0.5**2 / math.hypot(1 - 0.5**2, 2 * 0.024 * 0.5)
    >>> abs(m.u_p2p - closed) < 1e-10, m.motion
    (True, 'no-impact')
    """
    model = as_model(params)
    periods = _check_count(periods, "periods", 1)
    transient = _check_count(transient, "transient", 0)
    x = _check_state(x0)
    if x.ndim != 1:
        raise InputError("response_measures takes one state (u, u')")
    fn = _functions(model.structure)
    cm = compiled(model)
    vals = model.values
    M = int(steps or DENSE_STEPS)
    tab = build_tables(model, t_off=theta / model.omega,
                       steps=max(M, steps_per_period(model)) if M else None)
    cap = 64 * (periods + transient) + 64
    res = run_batch(model, x, n_transient=transient, n_record=periods, theta=theta, tables=tab,
                    dense_output=True, cross_capacity=cap)
    st = Status.from_code(res.status[0])
    T = model.period
    t0 = theta / model.omega + transient * T
    nan = float("nan")
    if not st.is_ok or res.n_cross[0] > res.crossings.shape[1]:
        return ResponseMeasures(nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, {}, periods,
                                motion_of(model, int(res.branches[0]))[0], st.label)
    dense = res.dense[0]
    if transient:
        start = dense[dense[:, 0] < t0 + 1e-9 * T][-1:] if transient else None
        start_state = start[0]
        dense = dense[dense[:, 0] > t0 + 1e-9 * T]
    else:
        start_state = np.array([t0, x[0], x[1]])
    rows = res.rows(0)
    rows = rows[(rows[:, COL_T] > t0) & (rows[:, COL_T] < t0 + periods * T)]
    tuvc = rows[:, [COL_T, COL_X, COL_X + 1, COL_CODE]]  # the nodes' own layout (t, u, v, code)
    bounds = cm.bounds(model)
    # nodes: (t, u, v, code) with code -1 for a regular node
    nodes = np.concatenate([np.append(start_state, -1.0)[None, :],
                            np.column_stack([dense, -np.ones(len(dense))]), tuvc])
    nodes = nodes[np.argsort(nodes[:, 0], kind="stable")]
    a, b = nodes[:-1], nodes[1:]
    keep = b[:, 0] - a[:, 0] > 0
    a, b = a[keep], b[keep]
    region = np.empty(len(a), dtype=np.int64)
    for i in range(len(a)):
        if a[i, 3] >= 0:
            region[i] = fn.subset_regions[int(a[i, 3])][1]
        elif b[i, 3] >= 0:
            region[i] = fn.subset_regions[int(b[i, 3])][0]
        else:
            # no crossing between two regular nodes: the region of the one farther from a boundary
            ua, ub = a[i, 1], b[i, 1]
            uu = ua if np.min(np.abs(bounds - ua)) >= np.min(np.abs(bounds - ub)) else ub
            region[i] = int(np.searchsorted(-bounds, -uu, side="right"))
    h = b[:, 0] - a[:, 0]
    J = JET_ORDER + 1
    ja, jb = np.empty((len(a), J)), np.empty((len(a), J))
    ja[:, :2], jb[:, :2] = a[:, 1:3], b[:, 1:3]
    for r in range(len(fn.jet)):
        sel = region == r
        if np.any(sel):
            for k, row in enumerate(fn.jet[r](a[sel, 0], a[sel, 1], a[sel, 2], *vals)):
                ja[sel, 2 + k] = row
            for k, row in enumerate(fn.jet[r](b[sel, 0], b[sel, 1], b[sel, 2], *vals)):
                jb[sel, 2 + k] = row
    s = 0.5 * (_GL_X + 1.0)
    w = 0.5 * _GL_W
    uu, vv = _hermite(ja, jb, h, s)
    tt = a[:, 0:1] + h[:, None] * s[None, :]
    ff = np.empty_like(uu)
    fa, fb = np.empty(len(a)), np.empty(len(a))
    for r in range(len(fn.force)):
        sel = region == r
        if np.any(sel):
            ff[sel] = _vectorised(fn.force[r], tt[sel], uu[sel], vv[sel], vals)
            fa[sel] = _vectorised(fn.force[r], a[sel, 0], a[sel, 1], a[sel, 2], vals)
            fb[sel] = _vectorised(fn.force[r], b[sel, 0], b[sel, 1], b[sel, 2], vals)
    span = periods * T
    hw = h[:, None] * w[None, :]
    u_mean = float(np.sum(hw * uu) / span)
    u_sq = float(np.sum(hw * uu * uu) / span)
    f_mean = float(np.sum(hw * ff) / span)
    f_sq = float(np.sum(hw * ff * ff) / span)
    fmax = _extremum(fn, vals, region, a, ja, jb, h, np.concatenate([fa[:, None], ff, fb[:, None]], axis=1), +1)
    fmin = _extremum(fn, vals, region, a, ja, jb, h, np.concatenate([fa[:, None], ff, fb[:, None]], axis=1), -1)
    contact = float(np.sum(h[fn.contact[region]]) / span)
    codes = rows[:, COL_CODE].astype(int)
    impacts = {name: float(np.sum(codes == c)) / periods for c, name in sorted(fn.impact_codes.items())}
    static = float(fn.static(*vals))
    return ResponseMeasures(
        u_min=float(res.u_range[0, 0]), u_max=float(res.u_range[0, 1]), u_mean=u_mean, u_rms=math.sqrt(u_sq),
        u_rms_ac=math.sqrt(max(u_sq - u_mean * u_mean, 0.0)), force_max=fmax, force_min=fmin,
        force_mean=f_mean, force_rms=math.sqrt(f_sq), static_force=static,
        dynamic_factor=fmax / static if static != 0 else float("nan"), contact_fraction=contact,
        impacts=impacts, periods=periods, motion=motion_of(model, int(res.branches[0]))[0])


def _extremum(fn, vals, region, a, ja, jb, h, samples, sign) -> float:
    """max (sign +1) or min (sign -1) of the mesh force: the best sampled segment (and its
    neighbours) refined by bounded Brent on the Hermite interpolant; the sampled ends are exact
    states and stay candidates."""
    from scipy.optimize import minimize_scalar

    flat = sign * samples
    i = int(np.unravel_index(int(np.argmax(flat)), flat.shape)[0])
    best = float(samples.flat[int(np.argmax(flat))])
    for k in (i - 1, i, i + 1):
        if not 0 <= k < len(a):
            continue
        r = int(region[k])
        c = _hermite_coefficients(ja[k:k + 1], jb[k:k + 1], h[k:k + 1])[0][::-1]
        dc = np.polyder(c)

        def g(sv, k=k, r=r, c=c, dc=dc):
            return -sign * float(fn.force[r](a[k, 0] + h[k] * sv, np.polyval(c, sv),
                                             np.polyval(dc, sv) / h[k], *vals))

        opt = minimize_scalar(g, bounds=(0.0, 1.0), method="bounded", options={"xatol": 1e-12})
        val = -sign * float(opt.fun)
        if sign * val > sign * best:
            best = val
    return best


def orbit_measures(orbit) -> ResponseMeasures:
    """Measures of a converged :class:`~gearsym.numeric.maps.orbits.PeriodicOrbit` over its period.

    >>> from gearsym import GearParams
    >>> from gearsym.numeric.maps.orbits import find_periodic_orbit
    >>> orbit_measures(find_periodic_orbit(GearParams(f_av=0.25), guess=(1.3, 0.0))).contact_fraction
    1.0
    """
    return response_measures(orbit.params, orbit.fixed_point, orbit.period)


# ---------------------------------------------------------------------------------------------
# Frequency response: sweeps and continued branches.


@dataclass
class ResponseBranch:
    """One curve of a frequency response: kind ("up", "down", "continued"), the parameter values,
    the measures at each value, stability (a sweep follows attractors: all True), period and
    motion class per value."""

    kind: str
    values: list
    measures: list
    stable: list
    period: list
    motion: list

    def series(self, name: str) -> list:
        """The values of measure ``name`` along the branch."""
        return [m.value(name) for m in self.measures]

    def to_dict(self, measures: Sequence[str] = MEASURES) -> dict:
        """JSON-ready dict with one list per measure (NaN -> None)."""
        out = {"kind": self.kind, "values": [float(v) for v in self.values]}
        for name in measures:
            out[name] = [_num(x) for x in self.series(name)]
        out["stable"] = [bool(s) for s in self.stable]
        out["period"] = [int(p) for p in self.period]
        out["motion"] = list(self.motion)
        return out


def _num(x: float):
    return None if not math.isfinite(x) else float(x)


@dataclass
class ResponseResult:
    """Result of :func:`frequency_response`: the parameter, the base model, branches, events
    (dicts with "type", "value" and details), and messages."""

    param: str
    base: Any
    branches: list
    events: list
    messages: list = field(default_factory=list)

    def to_dict(self, measures: Sequence[str] = MEASURES) -> dict:
        """The ``gearsym response --json`` schema."""
        return {"param": self.param, "branches": [b.to_dict(measures) for b in self.branches],
                "events": self.events, "messages": self.messages,
                "params": as_model(self.base).as_dict()}

    def jumps(self) -> list:
        """The jump events (type "jump") found in the sweeps."""
        return [e for e in self.events if e["type"] == "jump"]

    def folds(self) -> list:
        """The fold events of the continued branches."""
        return [e for e in self.events if e["type"] == "fold"]


def sweep_jumps(values, p2p, kind: str, threshold: float = 0.15) -> list:
    """Jumps of a sweep: consecutive values where u_p2p changes by more than ``threshold`` times
    the largest change-free scale (the range of u_p2p along the sweep).  Each is an event
    ``{"type": "jump", "value": midpoint, "bracket": [v_i, v_i+1], "sweep": kind, "from", "to"}``.

    >>> sweep_jumps([0.1, 0.2, 0.3, 0.4], [1.0, 1.1, 3.0, 3.1], "up")[0]["bracket"]
    [0.2, 0.3]
    """
    v = np.asarray(values, float)
    y = np.asarray(p2p, float)
    ok = np.isfinite(y)
    if ok.sum() < 2:
        return []
    scale = float(np.nanmax(y) - np.nanmin(y))
    out = []
    for i in range(len(v) - 1):
        if not (ok[i] and ok[i + 1]):
            continue
        d = y[i + 1] - y[i]
        if scale > 0 and abs(d) > threshold * scale:
            out.append({"type": "jump", "value": float(0.5 * (v[i] + v[i + 1])),
                        "bracket": [float(v[i]), float(v[i + 1])], "sweep": kind,
                        "from": float(y[i]), "to": float(y[i + 1])})
    return out


def _sweeps(base, param, values, sweep, transient, record, executor, progress) -> list:
    """The sweeps of ``sweep``; for "both" the up sweep from rest and then the down sweep from
    where the up sweep ended (its last Poincaré point at the largest value), so that the down
    sweep continues the attractor the up sweep reached instead of starting from rest again."""
    from .sweep import bifurcation_sweep

    def run(kind, x0=(0.0, 0.0)):
        return bifurcation_sweep(base, param, values, transient=transient, record=record,
                                 sweep=kind, x0=x0, executor=executor, progress=progress)

    if sweep != "both":
        return [run(sweep)]
    up = run("up")
    end = up.points[-1, -1]  # the up branch is in increasing order: its last row is the top value
    ok = Status.from_label(str(up.status[-1])).state_valid and bool(np.all(np.isfinite(end)))
    return [up, run("down", tuple(float(v) for v in end) if ok else (0.0, 0.0))]


def _sweep_branches(base, param, values, sweep, transient, record, executor, progress):
    out = []
    for s in _sweeps(base, param, values, sweep, transient, record, executor, progress):
        out.extend(_branches_of(base, param, s))
    return out


def _branches_of(base, param, s) -> list:
    out = []
    kinds = [k for k in ("up", "down", "independent") if np.any(s.direction == k)]
    for kind in kinds:
        sel = np.flatnonzero(s.direction == kind)
        ms = []
        for i in sel:
            x = s.points[i, -1]
            per = int(s.period[i])
            model = base.with_(**{param: float(s.values[i])})
            if not np.all(np.isfinite(x)) or s.status[i] != Status.OK.label:
                ms.append(_failed(str(s.status[i])))
                continue
            ms.append(response_measures(model, x, per if per else APERIODIC_PERIODS))
        out.append(ResponseBranch("independent" if kind == "independent" else kind,
                                  [float(s.values[i]) for i in sel], ms, [True] * len(sel),
                                  [int(s.period[i]) for i in sel], [str(s.motion[i]) for i in sel]))
    return out


def _failed(status: str) -> ResponseMeasures:
    nan = float("nan")
    return ResponseMeasures(nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, {}, 0, "none", status)


def continued_branch(base, param, start, stop, *, period: int = 1, step: float = 5e-3,
                     guess=None, max_points: int = 4000):
    """Continue the period-``period`` orbit in ``param`` and measure every branch point.

    Returns (ResponseBranch of kind "continued", events as dicts, message).  Events keep the
    continuation's located values (folds, period doublings, grazing) with their type, value,
    period, stability change and, for grazing, the mappings and motions on both sides.

    >>> from gearsym import GearParams
    >>> br, ev, msg = continued_branch(GearParams(f_av=0.25), "omega", 0.3, 0.35, step=0.02)
    >>> br.kind, all(br.stable), ev
    ('continued', True, [])
    """
    from ..maps.continuation import continue_orbit

    res = continue_orbit(base, param, start, stop, period=period, guess=guess, step=step,
                         max_points=max_points)
    ms, vals, stab, per, mot = [], [], [], [], []
    for bp in res.branch:
        m = base.with_(**{param: float(bp.value)})
        ms.append(response_measures(m, bp.fixed_point, bp.period))
        vals.append(float(bp.value))
        stab.append(bool(bp.stable))
        per.append(int(bp.period))
        mot.append(bp.motion)
    events = []
    for e in res.events:
        d = {"type": e.type, "value": float(e.value), "period": int(e.period),
             "fixed_point": [float(c) for c in e.fixed_point],
             "multipliers": [[float(z.real), float(z.imag)] for z in e.multipliers]}
        for k, v in e.detail.items():
            if isinstance(v, (int, float, str, bool)):
                d[k] = v if not isinstance(v, float) else float(v)
        # the measures of the event's own orbit (so a figure marks it on the right sheet)
        em = response_measures(base.with_(**{param: float(e.value)}), e.fixed_point, e.period)
        d.update({k: _num(em.value(k)) for k in ("u_p2p", "u_rms", "dynamic_factor")})
        events.append(d)
    msg = res.message if res.status == Status.OK.label else f"{res.status}: {res.message}"
    return ResponseBranch("continued", vals, ms, stab, per, mot), events, msg


def frequency_response(base, param: str, values, *, sweep: str = "both", continued: bool = False,
                       transient: int = 300, record: int = 64, step: float = 5e-3,
                       executor=None, progress: bool | None = False) -> ResponseResult:
    """Response measures along sweeps of ``param`` over ``values`` and, with ``continued``, along
    the continued period-1 branch from the first to the last value.

    ``sweep``: "up", "down", "both" (the attractor followed from value to value; "both" runs the
    up sweep from rest, then the down sweep from where the up sweep ended) or "independent"
    (every value from (0, 0)).  A step of u_p2p between consecutive sweep values is an event of
    type "jump" (with its bracket) only where the response is not single-valued: a fold of the
    continued branch lies in the bracket, or the up and down sweeps differ at its ends
    (:func:`_is_jump`); folds, period doublings and grazings of the continued branch are events
    with their located values.

    >>> from gearsym import GearParams
    >>> r = frequency_response(GearParams(f_av=0.25), "omega", [0.3, 0.32], sweep="up",
    ...                        transient=50, record=4)
    >>> [b.kind for b in r.branches], r.branches[0].motion
    (['up'], ['no-impact', 'no-impact'])
    """
    model = base
    check_parameter(model, param, "param")
    vals = np.asarray(values, dtype=float)
    if vals.ndim != 1 or vals.size < 1 or not np.all(np.isfinite(vals)):
        raise InputError("values must be a non-empty list of finite numbers")
    if sweep not in ("up", "down", "both", "independent", "none"):
        raise InputError(f"sweep={sweep!r}; allowed: up, down, both, independent, none")
    branches, events, messages = [], [], []
    if continued and (vals.size < 2 or vals[0] == vals[-1]):
        raise InputError("continuation needs two different end values")
    if sweep != "none":
        branches = _sweep_branches(model, param, vals, sweep, transient, record, executor, progress)
    cont_events = []
    if continued:
        cont, cont_events, msg = continued_branch(model, param, float(vals[0]), float(vals[-1]), step=step)
        if msg:
            messages.append(msg)
    folds = [e["value"] for e in cont_events if e["type"] == "fold"]
    for br in branches:
        others = [o for o in branches if o is not br and o.kind in ("up", "down")]
        events.extend(j for j in sweep_jumps(br.values, br.series("u_p2p"), br.kind)
                      if _is_jump(j, folds, others))
    if continued:
        branches.append(cont)
        events.extend(cont_events)
    return ResponseResult(param, model, branches, events, messages)


def _is_jump(candidate: dict, folds, others, threshold: float = 0.15) -> bool:
    """A step of a sweep is a jump only where the response is not single-valued: a fold of the
    continued branch lies in its bracket, or the other direction's sweep differs from this one
    at a bracket end (two attractors coexist there).  A steep but single-valued stretch (a sharp
    resonance on a coarse grid) is no jump."""
    lo, hi = sorted(candidate["bracket"])
    if any(lo <= f <= hi for f in folds):
        return True
    step = abs(candidate["to"] - candidate["from"])
    for o in others:
        v = np.asarray(o.values, float)
        y = np.asarray(o.series("u_p2p"), float)
        for end, mine in ((candidate["bracket"][0], candidate["from"]),
                          (candidate["bracket"][1], candidate["to"])):
            k = np.flatnonzero(v == end)
            if k.size and np.isfinite(y[k[0]]) and abs(y[k[0]] - mine) > threshold * step:
                return True
    return False
