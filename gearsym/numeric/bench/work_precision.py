"""The work-precision rows: gearsym's (M, K) settings against the peers' tolerances on the same
work, and the verdict over the error range (:func:`run_work_precision`).
"""

from __future__ import annotations

import time

import numpy as np

from ...params import GearParams
from .loads import CHAOTIC_LOAD, PERIODIC_LOADS
from .peers import reference_points
from .timing import say, timed


#: Work-precision settings.  gearsym: (sub-steps per period M, Taylor order K), M >= the
#: default so that the never-miss argument holds; the peers: rtol (atol = rtol / 100).
WP_GEARSYM = ((36, 4), (36, 6), (36, 8), (36, 10), (36, 12), (36, 14), (48, 14))


WP_RTOLS = (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12)


WP_PERIODS = 10


#: Horizon on the chaotic attractor: errors there grow by sensitivity (not the method's), so a
#: short fixed horizon.
WP_CHAOTIC_PERIODS = 3


WP_COPIES = 50


def run_work_precision(quick: bool = False, progress: bool = False, dps: int = 40) -> dict:
    """Error against the mpmath reference vs seconds per trajectory-period, for every method.

    Workload: the three periodic attractors of the bench (f_av 0.08, 0.09, 0.1, start points
    after 300 periods) and the chaotic load f_av = 0.05 (start after 300 periods), each
    integrated ``WP_PERIODS`` periods; the error of a method is the largest difference of its
    Poincaré points from :func:`gearsym.numeric.reference.precise.precise_poincare` at ``dps`` digits: all
    ``WP_PERIODS`` on the periodic attractors (``error_periodic``), the first
    ``WP_CHAOTIC_PERIODS`` on the chaotic one (``error_chaotic``), ``error`` the larger.  Cost: wall seconds
    per trajectory-period, the batched methods (gearsym, diffrax) timed on ``WP_COPIES`` copies of
    the four trajectories (best of 3 for gearsym), SciPy on the four.

    Returns ``{"curves": {method: [{"setting", "error", "seconds_per_period"}, ..]}, ...}``.
    """
    from ..reference.baseline import baseline_poincare
    from ..engine.flow import run_batch
    from ..reference.peers import diffrax_poincare, peer_versions
    from ..engine.propagator import build_tables

    base = GearParams()
    rtols = WP_RTOLS[::2] if quick else WP_RTOLS
    copies = 10 if quick else WP_COPIES
    n = WP_PERIODS
    loads = [base.with_(f_av=f) for f in (*PERIODIC_LOADS, CHAOTIC_LOAD)]
    say(progress, f"work-precision: mpmath reference, {len(loads)} trajectories x {n} periods")
    starts, ref, t_ref = reference_points(loads, 300, n, dps)
    many = loads * copies
    xs = np.tile(starts, (copies, 1))
    per = len(many) * n
    nc = WP_CHAOTIC_PERIODS

    def errors(pts) -> dict:
        d = np.abs(pts[: len(loads)] - ref)
        ep, ec = float(np.max(d[:-1])), float(np.max(d[-1, :nc]))
        return {"error": max(ep, ec), "error_periodic": ep, "error_chaotic": ec}

    curves: dict[str, list] = {}
    for M, K in WP_GEARSYM:
        tab = build_tables(base, steps=M, order=K)
        pts = run_batch(loads, starts, n_transient=0, n_record=n, tables=tab).poincare
        run_batch(many, xs, n_transient=0, n_record=n, tables=tab)  # warm
        best = min(timed(lambda: run_batch(many, xs, n_transient=0, n_record=n, tables=tab))
                   for _ in range(3))
        curves.setdefault("gearsym", []).append(
            {"setting": f"M={M}, K={K}", **errors(pts), "seconds_per_period": best / per})
    say(progress, "work-precision: SciPy DOP853 + events")
    for rt in rtols:
        t0 = time.perf_counter()
        pts = np.array([baseline_poincare(p, tuple(x), 1, n, rtol=rt, atol=rt / 100)
                        for p, x in zip(loads, starts)])
        dt = time.perf_counter() - t0
        curves.setdefault("SciPy DOP853 + events", []).append(
            {"setting": f"rtol={rt:g}", **errors(pts), "seconds_per_period": dt / (len(loads) * n)})
    missing = []
    if peer_versions() is None:
        missing = ["diffrax (not installed)"]
    else:
        for label, ev in (("diffrax Dopri8", False), ("diffrax Dopri8 + events", True)):
            say(progress, f"work-precision: {label}")
            for rt in rtols:
                run = diffrax_poincare(many, xs, 0, n, rtol=rt, atol=rt / 100, events=ev)
                curves.setdefault(label, []).append(
                    {"setting": f"rtol={rt:g}", **errors(run.points),
                     "seconds_per_period": run.seconds / per,
                     "compile_seconds": run.compile_seconds})
    return {"curves": curves, "periods": n, "chaotic_periods": nc, "trajectories": len(loads), "copies": copies,
            "reference_dps": dps, "reference_seconds": t_ref, "missing": missing,
            "loads": [p.f_av for p in loads]}


def work_precision_verdict(wp: dict, lo: float = 1e-12, hi: float = 1e-6) -> dict:
    """Per peer: at how many of its points with error in [lo, hi] gearsym is cheaper.

    gearsym's cost at a peer point of error e is its cheapest setting with error <= e.

    >>> wp = {"curves": {"gearsym": [{"error": 1e-14, "seconds_per_period": 1e-6}],
    ...                  "p": [{"error": 1e-8, "seconds_per_period": 1e-3}]}}
    >>> work_precision_verdict(wp)["p"]
    {'points': 1, 'gearsym_cheaper': 1}
    """
    g = wp["curves"].get("gearsym", [])
    out = {}
    for name, pts in wp["curves"].items():
        if name == "gearsym":
            continue
        inside = [q for q in pts if lo <= q["error"] <= hi]
        cheaper = 0
        for q in inside:
            costs = [c["seconds_per_period"] for c in g if c["error"] <= q["error"]]
            if costs and min(costs) < q["seconds_per_period"]:
                cheaper += 1
        out[name] = {"points": len(inside), "gearsym_cheaper": cheaper}
    return out

