"""Pseudo-arclength continuation of period-n orbits of the stroboscopic map, with bifurcation events.

Unknowns ``y = (x, p)``: a state x on the stroboscopic section (d = 2n numbers (q_1 .. q_n,
q_1' .. q_n'); (u, v) for the paper's model) and the continuation parameter ``p`` (any parameter
of the model, ``f_av`` by default).  A period-n orbit is a zero of

    G(x, p) = P^n(x; p) - x,        DG = [M - I | dP^n/dp],

with ``M = DP^n`` the monodromy matrix (tangent dynamics with saltation at every crossing) and
``dP^n/dp`` by a central difference.  The branch is a curve ``y(s)`` in R^(d+1) parametrised by
arclength: the tangent ``t`` spans the null space of the d x (d+1) matrix ``DG`` (its generalised
cross product; for d = 2 the cross product of the rows), the predictor is ``y_k + ds t_k`` and the
corrector is Newton on

    G(y) = 0,        t_k . (y - y_k) - ds = 0,

which stays well posed where ``M - I`` is singular, so the branch turns around a fold.

Events between consecutive points, from sign changes of test functions of the multipliers:

* period doubling: ``det(M + I) = prod (1 + mu_i)`` -- changes sign only when a real
  multiplier passes through -1 (a complex pair contributes ``|1 + mu|^2 > 0``);
* fold (saddle-node): ``det(M - I) = prod (1 - mu_i)`` -- a real multiplier through +1; the
  parameter has an extremum along the arclength there;
* Neimark-Sacker: a complex pair through the unit circle, test function
  ``prod over complex pairs (|mu|^2 - 1)``, compared only between points with the same number
  of complex pairs and kept only when the located point has a pair with ``||mu| - 1| <= 1e-6``
  (so a pair turning real is not reported).  For the paper's model ``det M = exp(-2 xi n T)``
  for every orbit, so a complex pair always has ``|mu| = exp(-xi n T) < 1`` and the bifurcation
  cannot occur; among the 2n multipliers of an n-coordinate model one pair can cross.  The event
  carries the pair's ``modulus`` and ``angle`` (rad);
* grazing: the crossing structure changes between consecutive points -- for the paper's model
  the chain of basic mappings P_i of one period, located where the orbit's local extremum of u
  touches u = +-1 with zero velocity; for n > 1 the cyclic sequence of one element's crossings
  (of ANY element's delta_e), up to rotation, reported with the grazed ``elements`` and the
  smallest |delta_e'| of their crossings at the located point (it tends to 0 there).  Crossings
  of two elements that swap their order in time are not a grazing and are not reported.

Each event is located to ``EVENT_TOL`` (1e-9) in the arclength between the two points, i.e.
better than 1e-7 in the parameter, by Brent's method (sign-change events) or bisection (grazing),
each trial point being a corrector solve at that arclength.

Branch switching at a period doubling: from the PD point ``(x*, p*)`` a period-2n orbit is shot
at ``p* + eps`` (past the PD, on the side where the n-orbit is unstable, or the other side for a
subcritical PD) from ``x* +- a e`` with ``e`` the eigenvector of ``mu = -1``; then the 2n-branch
is continued.  ``cascade=K`` does this K times, and the ratios of successive PD intervals
``(p_k - p_{k-1}) / (p_{k+1} - p_k)`` are the Feigenbaum-like estimates of delta (4.669...).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from ... import defaults as D
from ...errors import InputError
from ...codegen import compiled
from ...model.convert import as_model, check_parameter, check_params
from ...params import GearParams
from ..engine.flow import _check_count, _check_state, model_labels, run_batch, state_names
from .orbits import find_periodic_orbit, floquet_multipliers, orbit_structure
from ...labels import COL_ELEMENT, COL_X, boundary_label, code_element
from ...status import LOST_BRANCH, OK, TURNED_BACK

#: Parameters that enter only the forcing weights (one batch evaluates several values at once).
FORCING_PARAMS = ("f_av", "f_e", "phi")
#: Corrector tolerance on |G| and on the Newton step.
NEWTON_TOL = 1e-11
#: Arclength tolerance of event location (the parameter error is smaller: |dp/ds| <= 1).
EVENT_TOL = 1e-9
#: The same for a Neimark-Sacker point (the pair's modulus is then 1 to ~1e-10).
NS_TOL = 1e-12
EVENT_TYPES = ("period-doubling", "fold", "neimark-sacker", "grazing")


@dataclass(frozen=True)
class BranchPoint:
    """One point of a continued branch.

    Attributes: value (the parameter), fixed_point (the 2n-state on the section; (u, u') for the
    paper's model), multipliers (complex, decreasing modulus), monodromy (2n x 2n), stable (all |mu| < 1), mapping (P_i structure of one
    n-period), motion class, period n.
    """

    value: float
    fixed_point: np.ndarray
    multipliers: np.ndarray
    monodromy: np.ndarray
    stable: bool
    mapping: str
    motion: str
    period: int


@dataclass(frozen=True)
class BifurcationEvent:
    """A located event: type (one of EVENT_TYPES), parameter value, period n, fixed point,
    multipliers there, and a detail dict (e.g. the mappings on both sides of a grazing)."""

    type: str
    value: float
    period: int
    fixed_point: np.ndarray
    multipliers: np.ndarray
    detail: dict = field(default_factory=dict)


@dataclass(frozen=True)
class ContinuationResult:
    """Result of :func:`continue_orbit`.

    Attributes
    ----------
    param : name of the continuation parameter.
    base : the GearParams the other parameters are taken from.
    branch : list of BranchPoint (all branches of a cascade, in the order computed).
    events : list of BifurcationEvent, in the order found.
    status : "ok", "turned-back" (the branch turned at a fold before ``stop``; ``message`` gives
        the covered range and how to follow the other side) or "lost" (the corrector failed;
        ``last_good`` is the last converged point).
    message : what happened, in words.
    feigenbaum : ratios of successive period-doubling intervals (cascade).
    """

    param: str
    base: GearParams
    branch: list
    events: list
    status: str
    message: str = ""
    last_good: BranchPoint | None = None
    feigenbaum: list = field(default_factory=list)

    def period_doublings(self) -> list:
        """The period-doubling events, in the order found."""
        return [e for e in self.events if e.type == "period-doubling"]

    def to_dict(self) -> dict:
        """JSON-ready dict: {"branch": [...], "events": [...], "status", ...}; the parameter's
        name is the key of its value in every point and event."""
        k = self.param

        def mu(m):
            return [[float(z.real), float(z.imag)] for z in m]

        out = {
            "param": k,
            "branch": [
                {k: float(b.value), "fixed_point": [float(c) for c in b.fixed_point],
                 "multipliers": mu(b.multipliers), "stable": bool(b.stable), "mapping": b.mapping,
                 "period": int(b.period)}
                for b in self.branch
            ],
            "events": [
                {"type": e.type, k: float(e.value), "period": int(e.period),
                 "fixed_point": [float(c) for c in e.fixed_point], "multipliers": mu(e.multipliers),
                 **{key: val for key, val in e.detail.items()}}
                for e in self.events
            ],
            "status": self.status,
            "message": self.message,
            "feigenbaum_ratios": [float(r) for r in self.feigenbaum],
            "params": self.base.as_dict(),
        }
        if self.last_good is not None:
            out["last_good"] = {k: float(self.last_good.value),
                                "fixed_point": [float(c) for c in self.last_good.fixed_point]}
        return out


class _Problem:
    """G(x, p) = P^n(x; p) - x with its d x (d+1) Jacobian (d = 2n state size; for the paper's
    model x = (u, v) and J is 2x3), for one parameter and period."""

    def __init__(self, base: GearParams, param: str, period: int, theta: float = 0.0):
        self.base, self.param, self.n, self.theta = base, param, period, theta
        self.d = 2 * as_model(base).structure.n

    def params_at(self, p: float) -> GearParams:
        return self.base.with_(**{self.param: float(p)})

    def evaluate(self, y):
        """(G, J (d x (d+1)), M, ok) at y = (x, p)."""
        d = self.d
        x, p = np.asarray(y[:d], float), float(y[d])
        h = 1e-6 * max(1.0, abs(p))
        try:
            plist = [self.params_at(p), self.params_at(p + h), self.params_at(p - h)]
        except InputError:
            return None, None, None, False
        if self.param in FORCING_PARAMS:
            res = run_batch(plist, np.repeat(x[None], 3, axis=0), n_record=self.n,
                            theta=self.theta, tangent=True)
            fin, tan, st = res.final[:, :d], res.tangent, res.status
        else:
            rs = [run_batch(q, x, n_record=self.n, theta=self.theta, tangent=True) for q in plist]
            fin = np.array([r.final[0, :d] for r in rs])
            tan = np.array([r.tangent[0] for r in rs])
            st = np.array([r.status[0] for r in rs])
        if np.any(st != 0) or not np.all(np.isfinite(fin)):
            return None, None, None, False
        M = tan[0]
        G = fin[0] - x
        J = np.zeros((d, d + 1))
        J[:, :d] = M - np.eye(d)
        J[:, d] = (fin[1] - fin[2]) / (2 * h)
        return G, J, M, True

    def structure(self, y) -> tuple[str, str]:
        """(mapping structure, motion class) of the n-period orbit through y
        (:func:`~gearsym.numeric.maps.orbits.orbit_structure`)."""
        q = self.params_at(y[-1])
        _, _, mapping, motion = orbit_structure(q, np.asarray(y[:-1], float), self.n, self.theta)
        return mapping, motion

    def key(self, mapping: str):
        """What a grazing changes: the mapping (n = 1, already rotated to start at dD21), or for
        n > 1 every element's own cyclic sequence of crossed subsets, up to rotation.  A crossing
        that moves through the section time only rotates a sequence, and crossings of two
        different elements that swap their order in time leave every element's sequence as it
        is: neither is a grazing (the map stays smooth); a grazing of element e adds or removes
        a pair of e's crossings."""
        if self.d == 2:
            return mapping
        from ...symbolic.regions import symbolic_model

        sm = symbolic_model(as_model(self.base).structure)
        names = mapping.split()
        E = len(sm.structure.elements)
        return tuple(cyclic_key([nm for nm in names if code_element(sm.subset(nm).code) == e]) for e in range(E))

    def point(self, y, M) -> BranchPoint:
        mu = floquet_multipliers(M)
        mp, mo = self.structure(y)
        return BranchPoint(float(y[-1]), np.array(y[:-1], float), mu, M.copy(),
                           bool(np.all(np.abs(mu) < 1)), mp, mo, self.n)

    def correct(self, y_pred, anchor=None, direction=None, ds=0.0, max_iter=10):
        """Newton on [G; direction.(y - anchor) - ds] = 0 (or on G at fixed p when direction is None)."""
        y = np.array(y_pred, float)
        for _ in range(max_iter):
            G, J, M, ok = self.evaluate(y)
            if not ok:
                return None, None
            if direction is None:
                r = G
                A = J[:, :-1]
            else:
                r = np.concatenate([G, [direction @ (y - anchor) - ds]])
                A = np.vstack([J, direction])
            try:
                dy = np.linalg.solve(A, -r)
            except np.linalg.LinAlgError:
                return None, None
            if direction is None:
                dy = np.concatenate([dy, [0.0]])
            y = y + dy
            if np.linalg.norm(dy) <= NEWTON_TOL and np.linalg.norm(G) <= 1e-10:
                G, J, M, ok = self.evaluate(y)
                if ok and np.linalg.norm(G) <= 1e-10:
                    return y, (J, M)
                return None, None
        return None, None


def _det(a: np.ndarray) -> float:
    if a.shape == (2, 2):
        return float(a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0])
    return float(np.linalg.det(a))


def _tangent(J, prev=None) -> np.ndarray:
    """The unit null vector of the n x (n+1) Jacobian: the generalised cross product
    t_i = (-1)^i det(J without column i) (for n = 2 exactly the cross product of the rows)."""
    J = np.asarray(J, dtype=float)
    m = J.shape[1]
    t = np.array([(-1) ** i * _det(np.delete(J, i, axis=1)) for i in range(m)])
    nrm = np.linalg.norm(t)
    if nrm == 0:
        raise FloatingPointError("singular DG: no unique tangent")
    t = t / nrm
    if prev is not None and t @ prev < 0:
        t = -t
    return t


def _tests(M) -> dict:
    """The test functions of the module docstring at monodromy M."""
    M = np.asarray(M, dtype=float)
    mu = floquet_multipliers(M)
    if M.shape == (2, 2):
        # det(I + M), det(I - M) and |mu|^2 - 1 of the complex pair, in their 2-D forms
        tr, det = float(np.trace(M)), float(np.linalg.det(M))
        complex_pair = bool(abs(mu[0].imag) > 1e-12)
        return {
            "period-doubling": 1.0 + tr + det,
            "fold": 1.0 - tr + det,
            "neimark-sacker": (det - 1.0) if complex_pair else None,
        }
    eye = np.eye(M.shape[0])
    pairs = [m for m in mu if m.imag > 1e-12]
    ns = float(np.prod([abs(m) ** 2 - 1.0 for m in pairs])) if pairs else None
    return {
        "period-doubling": float(np.linalg.det(eye + M)),
        "fold": float(np.linalg.det(eye - M)),
        "neimark-sacker": ns,
        "complex-pairs": len(pairs),
    }


def cyclic_key(items) -> tuple:
    """The lexicographically smallest rotation of a cyclic sequence (its rotation-free name).

    >>> cyclic_key(["b", "c", "a"]) == cyclic_key(["a", "b", "c"])
    True
    """
    items = tuple(items)
    if not items:
        return items
    return min(items[i:] + items[:i] for i in range(len(items)))


def ns_detail(mu) -> dict:
    """Modulus and angle (rad, in (0, pi)) of the complex pair closest to the unit circle."""
    pairs = [m for m in np.asarray(mu, dtype=complex) if m.imag > 1e-12]
    if not pairs:
        return {}
    m = min(pairs, key=lambda z: abs(abs(z) - 1.0))
    return {"modulus": float(abs(m)), "angle": float(np.angle(m))}


def _turned_back(prob: _Problem, points: list, events: list, start: float, stop: float) -> str:
    """What a branch that turned back covered, where it turned, and how to go on beyond."""
    vals = [float(p.value) for p in points]
    folds = [e.value for e in events if e.type == "fold"]
    far = max(vals) if stop > start else min(vals)
    turn = folds[-1] if folds else far
    name = prob.param
    return (f"the period-{prob.n} branch turned back at a fold near {name}={turn:.6g} before reaching "
            f"{stop:g}: it covers {name} in [{min(vals):.6g}, {max(vals):.6g}] of the requested "
            f"[{min(start, stop):g}, {max(start, stop):g}]; beyond the fold the orbit is another one: "
            f"follow it from the other end (--from {stop:g} --to {turn:.6g}), or find it with "
            f"'gearsym orbit' or 'simulate' at {name}={stop:g}")


def _grazing_detail(prob: _Problem, y, before: str = "", after: str = "", y_after=None) -> dict:
    """Which extremum of u touches which boundary at the located grazing point (n = 1); for
    n > 1 which elements' crossings appear or disappear between the two crossing sequences
    (``elements``) and how close each of their deflections comes to the grazed boundary."""
    from .grazing_orbits import orbit_extrema

    if prob.d > 2:
        return _grazing_detail_nd(prob, y, before, after, y_after)
    q = prob.params_at(y[-1])
    ext = orbit_extrema(q, y[:-1], periods=prob.n, theta=prob.theta)
    if not ext:
        return {}
    from .grazing_orbits import boundary_value

    lab = model_labels(as_model(q).structure)
    if len(lab.elements) == 1:  # the paper's form: the top (+1) or the bottom (-1) boundary
        top, bottom = boundary_value(q, 1), boundary_value(q, -1)
        best = min(ext, key=lambda e: min(abs(e["u"] - top), abs(e["u"] - bottom)))
        b = 1 if abs(best["u"] - top) <= abs(best["u"] - bottom) else -1
        return {"boundary": b, "grazing_time": best["t"], "grazing_u": best["u"],
                "distance": best["u"] - (top if b == 1 else bottom), "acceleration": best["a"]}
    # several elements: every boundary by element and side
    named = [(f"{e}:{sd}", boundary_value(q, f"{e}:{sd}")) for e, sd in lab.boundaries]
    best, (name, ub) = min(((e, nb) for e in ext for nb in named), key=lambda p: abs(p[0]["u"] - p[1][1]))
    element, side = name.split(":")
    return {"boundary": boundary_label(element, side), "element": element, "side": side,
            "grazing_time": best["t"], "grazing_u": best["u"], "distance": best["u"] - ub,
            "acceleration": best["a"]}


def _grazing_detail_nd(prob: _Problem, y, before: str, after: str, y_after=None) -> dict:
    """The grazed elements and, for each, the smallest |delta_e'| at its crossings on the side
    of the grazing with more of them (the two crossings that merge there meet with delta_e' -> 0)."""
    from collections import Counter

    from ...symbolic.regions import symbolic_model

    model = as_model(prob.base)
    elements = model.structure.elements
    sm = symbolic_model(model.structure)
    cb, ca = Counter(before.split()), Counter(after.split())
    idx = sorted({code_element(sm.subset(name).code) for name in (cb - ca) + (ca - cb)})
    out = {"elements": [elements[e].name for e in idx]}
    n = prob.d // 2
    for e in idx:
        nb = sum(c for k, c in cb.items() if code_element(sm.subset(k).code) == e)
        na = sum(c for k, c in ca.items() if code_element(sm.subset(k).code) == e)
        yy = y if (nb >= na or y_after is None) else y_after
        q = prob.params_at(yy[-1])
        _, cr, _, _ = orbit_structure(q, np.asarray(yy[:-1], float), prob.n, prob.theta)
        L = compiled(q).geometry(q)[0]
        rows = cr[cr[:, COL_ELEMENT].astype(int) == e]
        if len(rows):
            v = rows[:, COL_X + n:COL_X + 2 * n]
            out[f"grazing_velocity_{elements[e].name}"] = float(np.min(np.abs(v @ L[e])))
    return out


def _continue_branch(prob: _Problem, y0, M0, direction: float, stop: float, start: float,
                     step: float, max_points: int, branch: list, events: list):
    """Continue one branch from the converged point y0 until the parameter passes ``stop``.

    Returns (status, message, last point y, last monodromy, list of PD events found here).
    """
    ds = abs(step)
    ds_max, ds_min = 4 * abs(step), 1e-9
    G, J, M, ok = prob.evaluate(y0)
    t = _tangent(J)
    if t[-1] * direction < 0:
        t = -t
    y, Mk = np.array(y0, float), M
    pk = prob.point(y, Mk)
    first, first_event = len(branch), len(events)
    branch.append(pk)
    pds = []
    for _ in range(max_points):
        # clip the last step so that the parameter ends exactly at stop
        accepted = None
        while ds >= ds_min:
            yp = y + ds * t
            yn, jm = prob.correct(yp, anchor=y, direction=t, ds=ds)
            if yn is not None:
                tn = _tangent(jm[0], t)
                if tn @ t > 0.9 or ds < 1e-5:
                    accepted = (yn, jm, tn)
                    break
            ds *= 0.5
        if accepted is None:
            return LOST_BRANCH, (f"corrector failed below ds={ds_min:g} at {prob.param}="
                                   f"{y[-1]:.10g} (period {prob.n})"), y, Mk, pds
        yn, (Jn, Mn), tn = accepted
        pn = prob.point(yn, Mn)
        # events between y and yn
        found = _locate_events(prob, y, t, ds, Mk, Mn, pk, pn)
        for ev in found:
            events.append(ev)
            if ev.type == "period-doubling":
                pds.append(ev)
        passed = (yn[-1] - stop) * direction >= 0
        if passed:
            # finish exactly at the stop value (natural-parameter Newton from interpolation)
            w = (stop - y[-1]) / (yn[-1] - y[-1]) if yn[-1] != y[-1] else 1.0
            ye = y + w * (yn - y)
            ye[-1] = stop
            yf, jm = prob.correct(ye)
            if yf is not None:
                branch.append(prob.point(yf, jm[1]))
                return OK, "", yf, jm[1], pds
            branch.append(pn)
            return OK, "", yn, Mn, pds
        if (yn[-1] - start) * direction < -abs(step):
            branch.append(pn)
            return TURNED_BACK, _turned_back(prob, branch[first:], events[first_event:], start, stop), yn, Mn, pds
        branch.append(pn)
        y, t, Mk, pk = yn, tn, Mn, pn
        ds = min(ds * 1.5, ds_max)
    return OK, f"stopped after max_points={max_points} points (period {prob.n})", y, Mk, pds


def _locate_events(prob: _Problem, y, t, ds, Ma, Mb, pa: BranchPoint, pb: BranchPoint) -> list:
    ta, tb = _tests(Ma), _tests(Mb)
    out = []
    cache = {}

    def at(sig):
        if sig not in cache:
            yy, jm = prob.correct(y + sig * t, anchor=y, direction=t, ds=sig)
            cache[sig] = (yy, jm)
        return cache[sig]

    for kind in ("period-doubling", "fold", "neimark-sacker"):
        a, b = ta[kind], tb[kind]
        if a is None or b is None or a * b > 0 or a == b:
            continue
        if kind == "neimark-sacker" and ta.get("complex-pairs") != tb.get("complex-pairs"):
            continue  # a pair became real in between: the product's factors differ at the ends

        def f(sig, kind=kind):
            if sig == 0.0:
                return a
            if sig == ds:
                return b
            yy, jm = at(sig)
            if yy is None:
                raise FloatingPointError("corrector failed during event location")
            v = _tests(jm[1])[kind]
            return v if v is not None else a

        xtol = NS_TOL if kind == "neimark-sacker" else EVENT_TOL
        try:
            sig = brentq(f, 0.0, ds, xtol=xtol, rtol=1e-15, maxiter=200)
        except (FloatingPointError, ValueError):
            continue
        yy, jm = at(sig) if 0 < sig < ds else ((y, (None, Ma)) if sig == 0 else (None, None))
        if yy is None:
            continue
        mu = floquet_multipliers(jm[1])
        detail = {"monodromy_tests": _tests(jm[1])[kind]}
        if kind == "neimark-sacker":
            detail.update(ns_detail(mu))
            if not abs(detail.get("modulus", 0.0) - 1.0) <= 1e-6:
                continue  # the sign change came from a pair turning real, not from |mu| = 1
        out.append(BifurcationEvent(kind, float(yy[-1]), prob.n, np.array(yy[:-1]), mu, detail))
    if prob.key(pa.mapping) != prob.key(pb.mapping):
        lo, hi = 0.0, ds
        m_lo = pa.mapping
        ylo = y
        while hi - lo > EVENT_TOL:
            mid = 0.5 * (lo + hi)
            yy, jm = at(mid)
            if yy is None:
                break
            if prob.key(prob.structure(yy)[0]) == prob.key(m_lo):
                lo, ylo = mid, yy
            else:
                hi = mid
        yg = ylo
        jm = at(lo)[1] if lo > 0 else (None, Ma)
        ev = BifurcationEvent("grazing", float(yg[-1]), prob.n, np.array(yg[:-1]),
                              floquet_multipliers(jm[1]),
                              {"mapping_before": pa.mapping, "mapping_after": pb.mapping,
                               "motion_before": pa.motion, "motion_after": pb.motion})
        ev.detail.update(_grazing_detail(prob, yg, pa.mapping, pb.mapping, at(hi)[0] if hi < ds else None))
        out.append(ev)
    out.sort(key=lambda e: abs(e.value - y[-1]))
    return out


def switch_branch(prob_n: _Problem, event: BifurcationEvent, direction: float, eps: float = 1e-4):
    """Shoot for the period-2n orbit born at a period-doubling ``event``.

    Tries p* + eps*direction first (supercritical: the 2n-orbit lies where the n-orbit is
    unstable) then the other side, and initial states x* +- a e along the eigenvector of the
    multiplier closest to -1, a in (1, 3, 6, 10, 20) * sqrt(eps).  Returns (y, M) of the
    2n-orbit or None.
    """
    n2 = 2 * prob_n.n
    M = None
    G, J, M, ok = prob_n.evaluate(np.concatenate([event.fixed_point, [event.value]]))
    w, V = np.linalg.eig(M)
    e = np.real(V[:, int(np.argmin(np.abs(w + 1)))])
    e = e / np.linalg.norm(e)
    prob2 = _Problem(prob_n.base, prob_n.param, n2, prob_n.theta)
    for side in (direction, -direction):
        p = event.value + side * eps
        for amp in (3.0, 6.0, 10.0, 1.0, 20.0):
            for sgn in (1.0, -1.0):
                x0 = event.fixed_point + sgn * amp * math.sqrt(eps) * e
                orb = find_periodic_orbit(prob2.params_at(p), n2, guess=x0, theta=prob_n.theta,
                                          tol=1e-11)
                if not orb.converged:
                    continue
                # distinct from the period-n orbit
                Pn = run_batch(prob2.params_at(p), orb.fixed_point, n_record=prob_n.n,
                               theta=prob_n.theta).final[0, :prob_n.d]
                if np.linalg.norm(Pn - orb.fixed_point) < 1e-6:
                    continue
                return prob2, np.concatenate([orb.fixed_point, [p]]), orb.monodromy
    return None


def continue_orbit(
    base: GearParams,
    param: str = "f_av",
    start: float | None = None,
    stop: float | None = None,
    period: int = D.CONTINUE_PERIOD,
    guess=None,
    step: float = D.CONTINUE_STEP,
    cascade: int = D.CONTINUE_CASCADE,
    *,
    theta: float = 0.0,
    max_points: int = 2000,
    transient: int = 300,
) -> ContinuationResult:
    """Continue a period-``period`` orbit of the stroboscopic map in ``param`` from start to stop.

    The branch solves ``P^n(x; p) = x`` (pseudo-arclength, module docstring), with the Floquet
    multipliers at every point (for the paper's model ``mu1 mu2 = det M = exp(-2 xi n T)``);
    period-doubling, fold, Neimark-Sacker (none for the paper's model with xi > 0; possible for
    n > 1) and grazing (of any element) events are located between consecutive points.
    With ``cascade=K`` the branch is switched at the first period doubling of each branch onto
    the period-2n branch, K times (so up to K+1 doublings are located).

    Parameters
    ----------
    base : the other parameters (``param``'s value in it is replaced by ``start``).
    param : a GearParams field name (default "f_av").
    start, stop : parameter interval (start defaults to base's value; stop is required).
    period : n of the first branch.
    guess : a state (2n numbers; (u, u') for the paper's model) near the orbit at ``start``;
        default: the attractor from rest after
        ``transient`` periods.
    step : initial (and 1/4 of the largest) arclength step in (x, p).
    cascade : number of branch switches at period doublings.
    theta : phase of the stroboscopic section.
    max_points : most points per branch.

    Returns
    -------
    ContinuationResult (status "lost" with ``last_good`` when the corrector fails, "turned-back"
    when the branch turns at a fold before ``stop``).

    Example
    -------
    >>> r = continue_orbit(GearParams(), "f_av", 0.085, 0.075, step=2e-3)
    >>> [round(e.value, 4) for e in r.events if e.type == "period-doubling"]
    [0.0784]
    """
    check_parameter(base, param)
    period = _check_count(period, "period", 1)
    cascade = _check_count(cascade, "cascade", 0)
    max_points = _check_count(max_points, "max_points", 1)
    check_params(base, "base")
    if start is None:
        start = getattr(base, param)
    if stop is None:
        raise InputError("stop is required: the parameter value where continuation ends")
    for nm, v in (("start", start), ("stop", stop), ("step", step)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(f"{nm}={v!r} must be a finite number")
    if start == stop:
        raise InputError(f"start == stop == {start}: give an interval")
    if not (0 < abs(step) <= 0.5):
        raise InputError(f"step={step} must satisfy 0 < |step| <= 0.5")
    direction = 1.0 if stop > start else -1.0
    prob = _Problem(base, param, period, theta)
    p0 = prob.params_at(start)
    if guess is not None:
        coords = as_model(base).structure.coordinates
        g = _check_state(guess, "guess", dim=prob.d, coords=coords)
        if g.ndim != 1:
            raise InputError(f"guess must be one state {state_names(coords)}")
    orb = find_periodic_orbit(p0, period, guess=guess, theta=theta, transient=transient)
    if not orb.converged:
        raise InputError(f"no period-{period} orbit found at {param}={start}: {orb.message}")
    branch, events = [], []
    y0, M0 = np.concatenate([orb.fixed_point, [start]]), orb.monodromy
    status, last = OK, None
    messages = []
    for level in range(cascade + 1):
        st, msg, ylast, Mlast, pds = _continue_branch(prob, y0, M0, direction, stop, start, step,
                                                     max_points, branch, events)
        if msg:
            messages.append(msg)
        if st != OK:
            status, last = st, branch[-1] if branch else None
            break
        if level == cascade:
            break
        if not pds:
            # look past the range so the user learns where the next doubling is (reported as an
            # event with detail "outside-range"; the branch points found there are not kept)
            span = abs(stop - start)
            extra_events: list = []
            st2, _, _, _, pds2 = _continue_branch(prob, ylast, Mlast, direction, stop + direction * span,
                                                  float(ylast[-1]), step, max_points, [], extra_events)
            if pds2:
                ev = pds2[0]
                events.append(BifurcationEvent(ev.type, ev.value, ev.period, ev.fixed_point,
                                               ev.multipliers, {**ev.detail, "outside-range": True}))
                messages.append(
                    f"the period-{prob.n} branch stays stable to {param}={stop:g}; its doubling "
                    f"lies outside the range, at {param}={ev.value:.10g} (found by continuing past "
                    f"the end; extend --to to follow the cascade further)")
            else:
                messages.append(f"no period doubling on the period-{prob.n} branch in range: cascade stops")
            break
        sw = switch_branch(prob, pds[0], direction, eps=max(1e-5, 1e-3 * abs(step) * 50))
        if sw is None:
            messages.append(f"branch switching at the period-{prob.n} doubling "
                            f"{param}={pds[0].value:.9g} failed")
            break
        prob, y0, M0 = sw
        start = float(y0[-1])
    pd_vals = [e.value for e in events if e.type == "period-doubling"]
    # the first PD of each branch, in cascade order
    firsts = []
    seen = set()
    for e in events:
        if e.type == "period-doubling" and e.period not in seen:
            seen.add(e.period)
            firsts.append(e.value)
    ratios = []
    for i in range(len(firsts) - 2):
        d1, d2 = firsts[i + 1] - firsts[i], firsts[i + 2] - firsts[i + 1]
        if d2 != 0:
            ratios.append(d1 / d2)
    del pd_vals
    return ContinuationResult(param, base, branch, events, status, "; ".join(messages), last, ratios)
