"""The work-precision rows: gearsym's (M, K) settings against the peers' tolerances on the same
work, and the verdict over the error range (:func:`run_work_precision`).
"""

from __future__ import annotations

import time

import numpy as np

from ...params import GearParams
from .loads import CHAOTIC_LOAD, PERIODIC_LOADS
from .timing import say, timed


#: Work-precision settings.  gearsym: (sub-steps per period M, Taylor order K), M >= the
#: default so that the never-miss argument holds; the peers: rtol (atol = rtol / 100).
WP_GEARSYM = ((36, 4), (36, 6), (36, 8), (36, 10), (36, 12), (36, 14), (48, 14))


WP_RTOLS = (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12)


WP_PERIODS = 10


#: Horizon on the chaotic attractor: errors there grow by sensitivity (not the method's), so a
#: short fixed horizon.
WP_CHAOTIC_PERIODS = 3


#: Windows of ``WP_CHAOTIC_PERIODS`` periods along one chaotic orbit: one window's error is a
#: sample of a few crossings, the largest over several is a stable figure of a method.
WP_CHAOTIC_WINDOWS = 8


#: Periods of the SciPy baseline (DOP853 and events at ``WP_START_RTOL``) from rest to every
#: start point: the starts do not depend on the engine, so every revision of it is measured
#: from the same points (a start after the engine's own transient lands elsewhere on the
#: chaotic attractor whenever a rounding changes).
WP_TRANSIENT = 300


WP_START_RTOL = 1e-12


#: Trajectories per timed batch of the batched methods (copies of the work-precision
#: trajectories, rounded up to whole copies).
WP_BATCH = 200


def wp_starts(quick: bool = False, dps: int = 40) -> dict:
    """The work-precision trajectories, their start points and the mpmath reference after them.

    The three periodic attractors of the bench (f_av 0.08, 0.09, 0.1), each from the SciPy
    baseline's state after ``WP_TRANSIENT`` periods from rest, with ``WP_PERIODS`` reference
    points; and ``WP_CHAOTIC_WINDOWS`` windows (half of them if ``quick``) along the chaotic
    orbit of f_av = 0.05: the first starts at the baseline's state after the transient, each
    next one at the last reference point of the one before (rounded to double; its reference
    is computed from that double), each with ``WP_CHAOTIC_PERIODS`` reference points.
    Returns ``{"loads", "starts" (B, 2), "periodic_ref" (3, n, 2), "chaotic_ref" (C, nc, 2),
    "seconds"}`` (the seconds of the mpmath reference) with the periodic trajectories first.
    """
    from ..reference.baseline import baseline_poincare
    from .peers import precise_points

    base = GearParams()
    n, nc = WP_PERIODS, WP_CHAOTIC_PERIODS
    windows = max(1, WP_CHAOTIC_WINDOWS // 2) if quick else WP_CHAOTIC_WINDOWS

    def start(p):
        return baseline_poincare(p, (0.0, 0.0), WP_TRANSIENT, 1, rtol=WP_START_RTOL,
                                 atol=WP_START_RTOL / 100)[-1]

    periodic = [base.with_(f_av=f) for f in PERIODIC_LOADS]
    chaotic = base.with_(f_av=CHAOTIC_LOAD)
    starts = [start(p) for p in periodic]
    x = start(chaotic)
    t0 = time.perf_counter()
    pref = np.array([precise_points(p, s0, n, dps) for p, s0 in zip(periodic, starts)])
    cref = []
    for _ in range(windows):
        starts.append(x)
        cref.append(precise_points(chaotic, x, nc, dps))
        x = cref[-1][-1]
    return {"loads": periodic + [chaotic] * windows, "starts": np.array(starts),
            "periodic_ref": pref, "chaotic_ref": np.array(cref), "seconds": time.perf_counter() - t0}


def run_work_precision(quick: bool = False, progress: bool = False, dps: int = 40) -> dict:
    """Error against the mpmath reference vs seconds per trajectory-period, for every method.

    Workload (:func:`wp_starts`, start points from the SciPy baseline, not from the engine):
    the three periodic attractors of the bench, ``WP_PERIODS`` periods each, and
    ``WP_CHAOTIC_WINDOWS`` windows of ``WP_CHAOTIC_PERIODS`` periods along one orbit of the
    chaotic load f_av = 0.05 (integrated ``WP_PERIODS`` periods like the others).  The error of
    a method is the largest difference of its Poincaré points from
    :func:`gearsym.numeric.reference.precise.precise_poincare` at ``dps`` digits: over the
    periodic attractors (``error_periodic``), over the chaotic windows (``error_chaotic``),
    ``error`` the larger.  Cost: wall seconds per trajectory-period, the batched methods
    (gearsym, diffrax) timed on copies of the trajectories, ``WP_BATCH`` in all (best of 3 for
    gearsym), SciPy on one copy.

    Returns ``{"curves": {method: [{"setting", "error", "seconds_per_period"}, ..]}, ...}``.
    """
    from ..reference.baseline import baseline_poincare
    from ..engine.flow import run_batch
    from ..reference.peers import diffrax_poincare, peer_versions
    from ..engine.propagator import build_tables

    base = GearParams()
    rtols = WP_RTOLS[::2] if quick else WP_RTOLS
    n, nc = WP_PERIODS, WP_CHAOTIC_PERIODS
    say(progress, f"work-precision: start points (SciPy, {WP_TRANSIENT} periods) and the mpmath reference")
    w = wp_starts(quick, dps)
    loads, starts, pref, cref = w["loads"], w["starts"], w["periodic_ref"], w["chaotic_ref"]
    copies = -(-(40 if quick else WP_BATCH) // len(loads))
    n_per = len(pref)
    many = loads * copies
    xs = np.tile(starts, (copies, 1))
    per = len(many) * n

    def errors(pts) -> dict:
        pts = pts[: len(loads)]
        ep = float(np.max(np.abs(pts[:n_per] - pref)))
        ec = float(np.max(np.abs(pts[n_per:, :nc] - cref)))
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
    return {"curves": curves, "periods": n, "chaotic_periods": nc, "chaotic_windows": len(cref),
            "trajectories": len(loads), "copies": copies, "reference_dps": dps,
            "reference_seconds": w["seconds"], "missing": missing, "start_transient": WP_TRANSIENT,
            "start_rtol": WP_START_RTOL, "loads": [p.f_av for p in loads[:n_per + 1]]}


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

