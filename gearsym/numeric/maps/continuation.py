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

The parts, one concern each: the branch's data (:mod:`~gearsym.numeric.maps.branch`), the
problem G = P^n - x (:mod:`~gearsym.numeric.maps.orbit_problem`), the predictor-corrector loop
(:mod:`~gearsym.numeric.maps.palc`), the events (:mod:`~gearsym.numeric.maps.branch_events`) and
branch switching (:mod:`~gearsym.numeric.maps.switching`); this module is the driver.  A second
continuation problem (the two-parameter curves of :mod:`~gearsym.numeric.maps.curves`) reuses the
tangent and the test functions.
"""

from __future__ import annotations

import math

import numpy as np

from ... import defaults as D
from ...errors import InputError
from ...model.convert import as_model, check_parameter, check_params
from ...params import GearParams
from ...status import OK
from ..engine.flow import _check_count, _check_state, state_names
from .branch import BifurcationEvent, BranchPoint, ContinuationResult
from .branch_events import EVENT_TOL, EVENT_TYPES, NS_TOL, grazing_detail, locate_events, ns_detail
from .orbit_problem import FORCING_PARAMS, NEWTON_TOL, OrbitProblem, cyclic_key
from .orbits import find_periodic_orbit
from .palc import continue_branch
from .switching import switch_branch

__all__ = ["BifurcationEvent", "BranchPoint", "ContinuationResult", "EVENT_TOL", "EVENT_TYPES",
           "FORCING_PARAMS", "NEWTON_TOL", "NS_TOL", "OrbitProblem", "continue_orbit", "cyclic_key",
           "grazing_detail", "ns_detail", "switch_branch"]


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
    max_points: int = D.CONTINUE_MAX_POINTS,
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
    prob = OrbitProblem(base, param, period, theta)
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
        st, msg, ylast, Mlast, pds = continue_branch(prob, y0, M0, direction, stop, start, step,
                                                    max_points, branch, events, locate_events)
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
            st2, _, _, _, pds2 = continue_branch(prob, ylast, Mlast, direction, stop + direction * span,
                                                 float(ylast[-1]), step, max_points, [], extra_events,
                                                 locate_events)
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
