"""The resonant-grazing point of a fold curve, solved for in a third parameter.

Along a fold curve in (P, Q) the margin m(s) of a boundary the orbit does not cross
(:mod:`gearsym.numeric.maps.curves_grazing`) generically has isolated local extrema; a
resonant grazing (the fold curve tangent to the grazing curve, ``touching_zero`` in
``continue_curve``) is such an extremum at zero, a codimension-one condition on the fold curve,
so it is met at isolated values of a third model parameter R.  :func:`resonant_grazing_point`
finds one: for a trial R it follows the fold curve (``continue_curve``, kind ``fold``), takes the
margin's local extremum m*(R) along it nearest the boundary (refined between its two neighbouring
curve points by the zero of dm/dP, each trial a fold corrector solve at that P), and solves
m*(R) = 0 on a bracket of R.  The fold curve's corrector cannot pass the grazing (the curve's
corner there: it is lost or turns back at it), so beyond R* the margin is known by its sign only:
the bracket is kept by that sign, and the next trial is the secant of the last two trials on the
near side (regula falsi once a trial beyond has a value), bisection where that leaves the
bracket; it stops where |m*| <= M_TOL.  Near the grazing the fold corrector's differences are
one-sided (``_CurveSystem.one_sided``): a central difference straddling the boundary stalls its
Newton (linear rate 0.997 at a margin of 2e-7).

On the paper's model the single-sided orbits (contact loss, no back-side impact) are exactly
homogeneous in (u - 1, f_av, f_e): the back-side margin along the fold curve in (omega, f_av) at
f_e = R is 2 + R h(omega), h independent of R, so m*(R) is linear there and R* = -2 / h*.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...errors import InputError
from ...model.convert import as_model, check_parameter
from ...status import LOST_BRANCH, NO_EVENT, NOT_CONVERGED, OK
from .curves import _CurveSystem, continue_curve
from .curves_grazing import NEAR_GRAZING, boundary_name, margin, touching_zero
from .orbits import floquet_multipliers

#: Relative step of the central difference of the margin in P (the extremum's refinement).
DP_REL = 1e-6
#: Width in R (relative) of the bracket at which the search in R stops.
R_TOL = 1e-13
#: |margin| at the extremum at which the search in R stops (the corrector's tolerance, 1e-11 on
#: the fold point, moves the margin by ~1e-11; the detector reports a touching zero below
#: RESONANT_TOL = 1e-8).
M_TOL = 1e-10
#: Most trials of the search in R.
MAX_TRIALS = 60


@dataclass(frozen=True)
class ResonantGrazing:
    """A resonant-grazing point: status, message, the three parameters, the fold orbit's point on
    the t = 0 section, its multipliers, the grazed boundary (``element:side``) and the grazing
    time t* in [0, kT), the margin there, and every trial (R, m*(R)) of the search."""

    status: str
    message: str
    params: dict = field(default_factory=dict)
    fixed_point: np.ndarray | None = None
    multipliers: np.ndarray | None = None
    boundary: str | None = None
    t_star: float | None = None
    margin: float | None = None
    trials: list = field(default_factory=list)

    def to_dict(self) -> dict:
        out = {"status": self.status, "message": self.message,
               "params": {k: float(v) for k, v in self.params.items()},
               "boundary": self.boundary, "trials": [[float(r), None if m is None else float(m)] for r, m in self.trials]}
        if self.fixed_point is not None:
            out.update(fixed_point=[float(c) for c in self.fixed_point],
                       multipliers=[[float(z.real), float(z.imag)] for z in self.multipliers],
                       t_star=float(self.t_star), margin=float(self.margin))
        return out


#: The ``kind`` of a resonant-grazing point's JSON (``gearsym curve --touch``).
RESONANT_KIND = "resonant-grazing"


def resonant_dict(res: ResonantGrazing, param: str, param2: str, param3: str, period: int) -> dict:
    """The ``gearsym curve --touch --json`` dict of ``res`` (without its ``"files"`` record): the
    kind, the curve's parameters, the one solved in, the period, then :meth:`ResonantGrazing.to_dict`."""
    return {"kind": RESONANT_KIND, "param": param, "param2": param2, "param3": param3,
            "period": int(period), **ResonantGrazing.to_dict(res)}


class _NoExtremum(Exception):
    def __init__(self, message: str, grazed: bool = False):
        super().__init__(message)
        self.grazed = grazed


def extremum_on_fold_curve(base, which, param, start, stop, param2, search, *, period=1,
                           step=0.01, max_points=400, guess=None):
    """The local extremum of the margin of ``which`` along the fold curve of ``base`` nearest
    the boundary, from the whole curve: ``(m*, y*, t*, M*, window)`` with y* = (x, P, Q) the fold
    point there (x on the t = 0 section), M* its monodromy and ``window`` = (ya, yb, beyond) the
    curve points on either side and the side of the orbit (the one at the curve's first point;
    the margin is continued through a sign change).  Raises _NoExtremum with the reason,
    ``grazed=True`` where the curve was lost at a grazing-fold point of ``which`` (the extremum
    has crossed the boundary)."""
    r = continue_curve(base, "fold", param, start, stop, param2, search, period=period, step=step,
                       max_points=max_points, guess=guess)
    name = boundary_name(base, which)
    if r.status != OK or len(r.points) < 3:
        # stopped at the boundary: a grazing-fold point of it, or (the corrector's steps shrinking
        # to the corner, turned back or lost) its last point's orbit within NEAR_GRAZING of it
        last = r.points[-1] if r.points else None
        m = None if last is None else margin(base.with_(**last.params), last.fixed_point, period, name)
        grazed = (m is not None and abs(m[0]) <= NEAR_GRAZING) or any(
            c["type"] == "grazing-fold" and f"{c['element']}:{c['side']}" == name for c in r.codim2)
        raise _NoExtremum(f"the fold curve: {r.status}: {r.message}", grazed)
    q0 = base.with_(**r.points[0].params)
    first = margin(q0, r.points[0].fixed_point, period, name)
    if first is None:
        raise _NoExtremum(f"the fold curve's first point crosses {name}")
    beyond = first[2]
    sg = 1.0 if beyond else -1.0
    vals = []
    for p in r.points:
        m = margin(base.with_(**p.params), p.fixed_point, period, name, beyond=beyond)
        vals.append(math.inf if m is None else sg * m[0])
    mins = [i for i in range(1, len(vals) - 1) if vals[i] < vals[i - 1] and vals[i] <= vals[i + 1]]
    if not mins:
        raise _NoExtremum(f"the margin of {name} has no local extremum along the fold curve")
    i = min(mins, key=lambda j: vals[j])
    pa, pb = r.points[i - 1], r.points[i + 1]
    if not (min(pa.params[param], pb.params[param]) < r.points[i].params[param]
            < max(pa.params[param], pb.params[param])):
        raise _NoExtremum(f"the fold curve turns in {param} at its extremum")
    ya, yb = (np.concatenate([p.fixed_point, [p.params[param], p.params[param2]]]) for p in (pa, pb))
    return refine_extremum(base, name, param, param2, period, ya, yb, beyond)


def refine_extremum(base, name, param, param2, period, ya, yb, beyond):
    """The extremum of the margin of ``name`` along the fold curve between its points
    ya = (x, P, Q) and yb: the zero of dm/dP (central difference, step DP_REL) by brentq
    (:func:`touching_zero`), each trial a fold corrector solve with P held, from the linear
    interpolant of ya and yb.  ``(m*, y*, t*, M*, beyond)``; raises _NoExtremum or
    FloatingPointError."""
    sysm = _CurveSystem(base, "fold", param, param2, period)
    sysm.one_sided = True  # the extremum's orbit may come within the difference step of its boundary
    Pa, Pb = float(ya[sysm.iP]), float(yb[sysm.iP])
    cache: dict = {}

    def solve(P):
        if P not in cache:
            w = (P - Pa) / (Pb - Pa)
            y0 = (1 - w) * ya + w * yb
            y0[sysm.iP] = P
            y, _, M = sysm.correct(y0, fixed=sysm.iP)
            if y is None:
                raise FloatingPointError(f"the fold corrector failed at {param}={P}")
            m = margin(sysm.params_at(y), y[:sysm.d], period, name, beyond=beyond)
            if m is None:
                raise FloatingPointError(f"no extremum of {name} at {param}={P}")
            cache[P] = (m, y, M)
        return cache[P]

    h = DP_REL * max(1.0, abs(Pa))
    lo, hi = min(Pa, Pb), max(Pa, Pb)
    hit = touching_zero(lambda P: solve(P)[0][0], lo + h, hi - h, h=h, tol=math.inf)
    if hit is None:
        raise _NoExtremum(f"the margin of {name} has no extremum between {param}={lo} and {hi}")
    m, y, M = solve(hit[0])
    return m[0], y, m[1], M, beyond


def resonant_grazing_point(base, which, param, start, stop, param2, search, param3, bracket, *,
                           period=1, step=0.01, max_points=400, guess=None) -> ResonantGrazing:
    """The resonant-grazing point of the fold curve in (``param``, ``param2``) followed from
    ``param = start`` to ``stop`` (started as ``continue_curve`` starts it, from ``search``) with
    the boundary ``which`` (``"element:side"``), in the third parameter ``param3`` within
    ``bracket`` (module docstring): the zero of the margin's extremum along the curve, m*(R), by
    the bracketed secant search of the module docstring.  Status ``no-event`` where m* does not
    cross the boundary on the bracket or the extremum is missing at an end; ``not-converged``
    where the search stops short of M_TOL; ``lost`` where a trial's curve or extremum is."""
    check_parameter(base, param3, "param3")
    if param3 in (param, param2):
        raise InputError(f"param3={param3!r} must differ from param and param2")
    r0, r1 = (float(v) for v in bracket)
    if not (math.isfinite(r0) and math.isfinite(r1)) or r0 == r1:
        raise InputError(f"bracket {bracket!r} must be two different finite values")
    name = boundary_name(as_model(base), which)
    trials: list = []  # (R, m*(R)), m* None where the curve was lost at the grazing
    best = {}

    def at(R):
        """d = the margin's distance from the boundary at the extremum (> 0 on the side of the
        orbit), or None where the curve is lost at a grazing-fold of ``name``."""
        try:
            m, y, t, M, beyond = extremum_on_fold_curve(
                base.with_(**{param3: R}), name, param, start, stop, param2, search, period=period,
                step=step, max_points=max_points, guess=guess)
        except _NoExtremum as e:
            if not e.grazed:
                raise
            trials.append((R, None))
            return None
        trials.append((R, m))
        best[R] = (m, y, t, M)
        return m if beyond else -m

    try:
        ends = [(r0, at(r0)), (r1, at(r1))]
    except _NoExtremum as e:
        return ResonantGrazing(NO_EVENT, f"at an end of the bracket: {e}", trials=trials)
    near = [(R, m_r) for R, m_r in ends if m_r is not None and m_r > 0]
    far = [(R, m_r) for R, m_r in ends if m_r is None or m_r <= 0]
    if len(near) != 1 or len(far) != 1:
        vals = ", ".join("lost at the grazing" if m_r is None else f"{m_r:.6g}" for _, m_r in ends)
        return ResonantGrazing(NO_EVENT, f"the margin's extremum of {name} along the fold curve does not "
                               f"cross the boundary on {param3} in [{r0}, {r1}] ({vals})", trials=trials)
    (a, ma), (b, mb) = near[0], far[0]
    pos = [(a, ma)]  # the trials on the side of the orbit, for the secant
    try:
        for _ in range(MAX_TRIALS):
            if ma <= M_TOL or abs(b - a) <= R_TOL * max(1.0, abs(a)):
                break
            if mb is not None:  # a bracket with both values: regula falsi
                R = a - ma * (b - a) / (mb - ma)
            elif len(pos) >= 2:  # the curve is lost beyond: the secant of the last two on this side
                (Ru, mu_), (Rv, mv) = pos[-2:]
                R = Rv - mv * (Rv - Ru) / (mv - mu_) if mv != mu_ else math.nan
            else:
                R = 0.5 * (a + b)
            if not (min(a, b) < R < max(a, b)):
                R = 0.5 * (a + b)
            m_r = at(R)
            if m_r is not None and abs(m_r) <= M_TOL:  # on the boundary (either side, by rounding)
                a, ma = R, abs(m_r)
                break
            if m_r is not None and m_r > 0:
                a, ma = R, m_r
                pos.append((R, m_r))
            else:
                b, mb = R, m_r
    except (_NoExtremum, FloatingPointError) as e:
        return ResonantGrazing(LOST_BRANCH, f"inside the bracket: {e}", trials=trials)
    if not ma <= M_TOL:
        return ResonantGrazing(NOT_CONVERGED, f"the search in {param3} stopped at {param3}={a!r} with the "
                               f"margin of {name} {ma:.3g} from its boundary", trials=trials)
    m, y, t, M = best[a]
    d = 2 * as_model(base).structure.n
    return ResonantGrazing(OK, f"{name} grazed at the margin's extremum along the fold curve",
                           {param: float(y[d]), param2: float(y[d + 1]), param3: float(a)},
                           np.array(y[:d], float), floquet_multipliers(M), name, float(t), float(m),
                           trials)
