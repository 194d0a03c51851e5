"""Checks of the bifurcation analysis, picked up by ``gearsym verify`` (each a few seconds).

* ``continuation_determinant``: mu1 mu2 = exp(-2 xi n T) at every point of a continued branch
  (relative 1e-9);
* ``continuation_pd_vs_bisection``: the period doubling located by continuation equals the one
  found by bisection on the multiplier of :func:`~gearsym.numeric.maps.orbits.find_periodic_orbit`
  (det(M + I) = 0 in f_av, natural parameter) to 1e-7;
* ``continuation_grazing_vs_solver``: the grazing load where the mapping structure changes on the
  continued branch equals the root of u_min = 1 from :func:`~gearsym.numeric.maps.grazing_orbits.solve_grazing`
  (1e-7), and at that point u' = 0 and u'' = q(t_g).
"""

from __future__ import annotations

import numpy as np

from ..params import GearParams


def check_continuation_determinant():
    """mu1 mu2 = det M = exp(-2 xi n T) along the branch f_av 0.1 -> 0.075 (both periods)."""
    from ..numeric.maps.continuation import continue_orbit

    r = continue_orbit(GearParams(), "f_av", 0.1, 0.075, cascade=1)
    worst = 0.0
    for b in r.branch:
        expect = np.exp(-2 * r.base.xi * b.period * r.base.period)
        prod = (b.multipliers[0] * b.multipliers[1]).real
        worst = max(worst, abs(prod / expect - 1))
    return worst <= 1e-9, f"max relative error of mu1 mu2 over {len(r.branch)} points: {worst:.2e}"


def pd_by_bisection(lo: float = 0.078, hi: float = 0.079, tol: float = 1e-10) -> float:
    """f_av where det(M + I) of the period-1 orbit changes sign, by bisection with shooting."""
    from ..numeric.maps.orbits import find_periodic_orbit

    def tau(f, guess):
        o = find_periodic_orbit(GearParams(f_av=f), 1, guess=guess)
        return 1 + np.trace(o.monodromy) + np.linalg.det(o.monodromy), o.fixed_point

    t_lo, g = tau(lo, None)
    t_hi, g = tau(hi, g)
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        t_mid, g = tau(mid, g)
        if t_mid * t_lo > 0:
            lo, t_lo = mid, t_mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def check_continuation_pd_vs_bisection():
    """The PD near 0.0785: continuation event vs bisection on the multiplier."""
    from ..numeric.maps.continuation import continue_orbit

    r = continue_orbit(GearParams(), "f_av", 0.085, 0.075)
    pds = r.period_doublings()
    if not pds:
        return False, "continuation found no period doubling in [0.075, 0.085]"
    b = pd_by_bisection()
    d = abs(pds[0].value - b)
    return d <= 1e-7, f"continuation {pds[0].value:.10f}, bisection {b:.10f}, |diff| = {d:.1e}"


def check_continuation_grazing_vs_solver():
    """No-impact -> single-sided grazing: continuation event vs the root of u_min(f_av) = 1."""
    from ..numeric.maps.continuation import continue_orbit
    from ..numeric.maps.grazing_orbits import solve_grazing

    r = continue_orbit(GearParams(), "f_av", 0.2, 0.125, guess=(1.5, 0.0))
    gz = [e for e in r.events if e.type == "grazing"]
    if not gz:
        return False, "continuation found no grazing in [0.125, 0.2]"
    s = solve_grazing(GearParams(), "f_av", (0.2, 0.125), guess=(1.5, 0.0), which=1, extremum="min")
    d = abs(gz[0].value - s.value)
    pt = s.point
    ok = d <= 1e-7 and abs(pt.v) <= 1e-8 and abs(pt.u - 1) <= 1e-8 and abs(pt.a - pt.q) <= 1e-8
    return ok, (f"continuation {gz[0].value:.10f} ({gz[0].detail.get('mapping_before') or '-'} -> "
                f"{gz[0].detail.get('mapping_after')}), solver {s.value:.10f}, |diff| = {d:.1e}; "
                f"at t_g: u-1 = {pt.u - 1:.1e}, u' = {pt.v:.1e}, u''-q = {pt.a - pt.q:.1e}")


CHECKS = (
    ("continuation_determinant", check_continuation_determinant),
    ("continuation_pd_vs_bisection", check_continuation_pd_vs_bisection),
    ("continuation_grazing_vs_solver", check_continuation_grazing_vs_solver),
)
