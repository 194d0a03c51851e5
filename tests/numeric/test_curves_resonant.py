"""A resonant-grazing point on the paper's model (issue 22 item 2), found in a third parameter.

The single-sided orbit's fold curve in (omega, f_av) -- the frequency response's jump where the
orbit loses contact -- has a minimum of its back-side margin (min u + 1) near omega = 0.546; in
f_e = R that minimum reaches zero, where the fold curve touches the back-side (impact onset)
grazing curve.  :func:`resonant_grazing_point` finds R* from a bracket; at R* ``continue_curve``
must report ``resonant-grazing`` on mesh:back.  Truth sharing no code with the curve solver: the
paper's equation integrated by SciPy's ``solve_ivp`` (DOP853, rtol 1e-12, terminal events at the
contact boundaries u = +-1 and an event at u' = 0) from the reported section point: the orbit
returns after one period, its minimum lies on u = -1 with zero velocity, and a finite-difference
monodromy (one-sided differences away from the boundary, second order) has a multiplier at +1.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

import gearsym as gs
from gearsym.params import GearParams

#: The fold curve (omega from 0.9 to 0.45, f_av from the orbit at 0.3 toward 2.0) and the bracket
#: of f_e: the search's only inputs.
CURVE = ("omega", 0.9, 0.45, "f_av", (0.3, 2.0))
BRACKET = (0.15, 0.25)


def _rhs(q):
    """The paper's equation: u'' + 2 xi u' + (1 + k1 cos omega t) g(u) = f_av + f_e omega^2 cos(omega t + phi),
    g the dead zone of half-width 1; ``side`` the region (+1 u > 1, 0 gap, -1 u < -1)."""
    def f(t, x, side):
        g = x[0] - side if side else 0.0
        return [x[1], -2 * q.xi * x[1] - (1 + q.k1 * math.cos(q.omega * t)) * g
                + q.f_av + q.f_e * q.omega ** 2 * math.cos(q.omega * t + q.phi)]
    return f


def _flow(q, x0, T):
    """x(T) from x(0) = x0 and the orbit's extremes (t, u, u') where u' = 0, region by region."""
    f = _rhs(q)
    t, x = 0.0, np.array(x0, float)
    side = 1 if x[0] > 1 else (-1 if x[0] < -1 else 0)
    extremes = []
    while t < T:
        faces = [c for c in (1.0, -1.0) if (side == 0) or (c == side)]
        events = []
        for c in faces:
            def ev(tt, xx, _side, c=c):
                return xx[0] - c
            ev.terminal = True
            ev.direction = (-1 if c == 1 else 1) if side else (1 if c == 1 else -1)
            events.append(ev)

        def vel(tt, xx, _side):
            return xx[1]
        sol = solve_ivp(f, (t, T), x, method="DOP853", rtol=1e-12, atol=1e-13, args=(side,),
                        events=events + [vel])
        extremes += [(float(tt), float(xx[0]), float(xx[1])) for tt, xx in zip(sol.t_events[-1], sol.y_events[-1])]
        t, x = float(sol.t[-1]), sol.y[:, -1].copy()
        hit = [i for i in range(len(faces)) if len(sol.t_events[i])]
        if not hit or t >= T:
            break
        c = faces[hit[0]]
        side = 0 if side else int(c)
        x[0] = c + (1e-14 if (side == 1 or (side == 0 and c == -1)) else -1e-14)
    return x, extremes


def test_resonant_grazing_of_the_paper_fold_curve_in_the_error_amplitude():
    base = GearParams()
    P, A, B, Q, search = CURVE
    # through the face (gs.resonant_grazing_point wraps resonant_grazing_point)
    res = gs.resonant_grazing_point(base, "mesh:back", P, A, B, Q, search, "f_e", BRACKET, step=0.01)
    assert res.status == "ok", res.message
    d = res.to_dict()   # the command's JSON: kind and parameter names first, then the result's
    assert (d["kind"], d["param"], d["param2"], d["param3"], d["period"]) == ("resonant-grazing", P, Q, "f_e", 1)
    assert d["params"] == {k: float(v) for k, v in res.params.items()} and d["margin"] == res.margin
    assert res.boundary == "mesh:back" and abs(res.margin) <= 1e-10
    mu = np.asarray(res.multipliers)
    assert np.min(np.abs(mu - 1)) < 1e-9, mu
    R = res.params["f_e"]
    assert BRACKET[0] < R < BRACKET[1]

    # the curve solver's own detector at R*: resonant-grazing on the back side, the same point
    r = gs.continue_curve(base.with_(f_e=R), "fold", P, A, B, Q, search, step=0.01)
    assert r.status == "ok", r.message
    hits = [c for c in r.codim2 if c["type"] == "resonant-grazing"]
    assert len(hits) == 1, r.codim2
    (c,) = hits
    assert [(b["element"], b["side"]) for b in c["boundaries"]] == [("mesh", "back")]
    assert abs(c["test_value"]) <= 1e-8
    for k in (P, Q):
        assert abs(c["params"][k] - res.params[k]) < 1e-7, (c["params"], res.params)

    # truth: SciPy from the reported section point at (omega*, f_av*, f_e*)
    q = base.with_(**res.params)
    T = 2 * math.pi / q.omega
    x0 = np.asarray(res.fixed_point, float)
    xT, ext = _flow(q, x0, T)
    assert np.max(np.abs(xT - x0)) < 1e-9, xT - x0
    tmin, umin, vmin = min(ext, key=lambda e: e[1])
    assert abs(umin + 1) < 1e-8 and abs(vmin) < 1e-8, (umin, vmin)
    assert abs(tmin - res.t_star) < 1e-4, (tmin, res.t_star)
    # monodromy by one-sided second-order differences, each column on the side where the
    # perturbed orbit stays off the back boundary (across it the map has its 3/2-power term)
    h = 1e-5
    Mfd = np.zeros((2, 2))
    for j in range(2):
        e = np.zeros(2)
        e[j] = h
        for sg in (1.0, -1.0):
            x1, ext1 = _flow(q, x0 + sg * e, T)
            x2, ext2 = _flow(q, x0 + 2 * sg * e, T)
            if min(u for _, u, _ in ext1) > -1 and min(u for _, u, _ in ext2) > -1:
                Mfd[:, j] = sg * (-3 * xT + 4 * x1 - x2) / (2 * h)
                break
        else:
            raise AssertionError(f"column {j}: both sides cross the back boundary")
    mu_fd = np.linalg.eigvals(Mfd)
    assert np.min(np.abs(mu_fd - 1)) < 1e-6, mu_fd
