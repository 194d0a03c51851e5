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


def newton(evaluate, y_pred, converged, anchor=None, direction=None, ds=0.0, fixed=None,
           max_iter: int = 10, tol: float = 1e-10):
    """The corrector of every continuation: Newton on ``[F(y); direction . (y - anchor) - ds] = 0``
    (the pseudo-arclength condition), or on ``F(y) = 0`` with component ``fixed`` held.

    ``evaluate(y)`` returns ``(F, J, extra)`` (J the full Jacobian of F) or None where it fails;
    ``converged(step, F, y)`` (y after the step) decides when to stop; the converged point is
    evaluated once more and accepted when ``|F| <= tol`` there.  Returns ``(y, F, J, extra)`` of
    that last evaluation, or None (a failed evaluation, a singular or non-finite step, no
    convergence within ``max_iter``).  Used by
    :meth:`~gearsym.numeric.maps.orbit_problem.OrbitProblem.correct` (one-parameter branches) and
    the curve systems of :mod:`gearsym.numeric.maps.curves`.

    >>> sol = newton(lambda y: (np.array([y[0] ** 2 - 2.0]), np.array([[2 * y[0]]]), None), [1.0],
    ...              lambda step, F, y: abs(step[0]) < 1e-14)
    >>> round(float(sol[0][0]), 15)
    1.414213562373095
    """
    y = np.array(y_pred, float)
    free = [j for j in range(len(y)) if j != fixed]
    for _ in range(max_iter):
        ev = evaluate(y)
        if ev is None:
            return None
        F, J, _ = ev
        if direction is None:
            r, A = F, J[:, free]
        else:
            r = np.concatenate([F, [direction @ (y - anchor) - ds]])
            A = np.vstack([J, direction])
        try:
            dy = np.linalg.solve(A, -r)
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(dy)):
            return None
        step = np.zeros(len(y))
        step[free if direction is None else slice(None)] = dy
        y = y + step
        if converged(step, F, y):
            ev = evaluate(y)
            if ev is not None and np.linalg.norm(ev[0]) <= tol:
                return (y, *ev)
            return None
    return None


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
