"""The pseudo-arclength predictor-corrector loop of a one-parameter branch (the module docstring
of :mod:`gearsym.numeric.maps.continuation`): tangent, predictor, corrector with step control,
the exact end at the stop value, and the endings (turned back, lost, out of points).  The problem
(:class:`~gearsym.numeric.maps.orbit_problem.OrbitProblem`) and the event location are passed in."""

from __future__ import annotations

import numpy as np

from ...status import LOST_BRANCH, MAX_POINTS, OK, TURNED_BACK


def det(a: np.ndarray) -> float:
    """The determinant of a square matrix (the 2 x 2 one in closed form)."""
    if a.shape == (2, 2):
        return float(a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0])
    return float(np.linalg.det(a))


def tangent(J, prev=None) -> np.ndarray:
    """The unit null vector of the n x (n+1) Jacobian: the generalised cross product
    t_i = (-1)^i det(J without column i) (for n = 2 exactly the cross product of the rows)."""
    J = np.asarray(J, dtype=float)
    m = J.shape[1]
    t = np.array([(-1) ** i * det(np.delete(J, i, axis=1)) for i in range(m)])
    nrm = np.linalg.norm(t)
    if nrm == 0:
        raise FloatingPointError("singular DG: no unique tangent")
    t = t / nrm
    if prev is not None and t @ prev < 0:
        t = -t
    return t


def turned_back(prob, points: list, events: list, start: float, stop: float) -> str:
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


def continue_branch(prob, y0, M0, direction: float, stop: float, start: float,
                    step: float, max_points: int, branch: list, events: list, locate):
    """Continue one branch from the converged point y0 until the parameter passes ``stop``.

    Returns (status, message, last point y, last monodromy, list of PD events found here).
    """
    ds = abs(step)
    ds_max, ds_min = 4 * abs(step), 1e-9
    G, J, M, ok = prob.evaluate(y0)
    t = tangent(J)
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
                tn = tangent(jm[0], t)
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
        found = locate(prob, y, t, ds, Mk, Mn, pk, pn)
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
            return TURNED_BACK, turned_back(prob, branch[first:], events[first_event:], start, stop), yn, Mn, pds
        branch.append(pn)
        y, t, Mk, pk = yn, tn, Mn, pn
        ds = min(ds * 1.5, ds_max)
    vals = [float(q.value) for q in branch[first:]]
    return MAX_POINTS, (f"the period-{prob.n} branch used its max_points={max_points} points before "
                        f"reaching {prob.param}={stop:g}: it covers {prob.param} in [{min(vals):.6g}, "
                        f"{max(vals):.6g}]; give more points (--max-points) or a larger --step"), y, Mk, pds
