"""Reproduce the paper end to end: every figure with numerical content, and REPORT.md.

:func:`reproduce` runs one step per figure (a tqdm bar on stderr counts them), writes each
figure atomically as soon as it is done (PNG and PDF, :func:`gearsym.plotting.style.savefig`),
evaluates the paper's claims (:mod:`gearsym.report.claims`) on the numbers computed, and writes
``OUT/REPORT.md``.  Every number in the report is formatted from a computed result; only the
lines of the "Timing" section differ between runs.

Settings (:mod:`gearsym.report.settings`): ``FULL`` (the default, <= 5 min on two cores) and ``QUICK`` (coarser sweeps,
the same figures, <= 60 s).
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import numpy as np

from ..fileio import atomic_write
from ..params import PAPER, GearParams
from ..numeric.engine.flow import motion_class, run_batch, simulate
from ..numeric.maps.lyapunov import exponents_from_sums, lyapunov_spectrum
from ..numeric.maps.orbits import find_periodic_orbit, mapping_chain
from .settings import (BOX_U, BOX_V, FIG19_LOADS, FLOQUET_RANGE, FLOQUET_STEP, FULL, GLOBAL_RANGE,  # noqa: F401
                       LOCAL_RANGE, LYAP_TOL, PHASE_CASES, QUICK, Settings, find_jumps)


# ------------------------------------------------------------------------------ helpers


def compute_local(S: Settings) -> dict:
    """Fig. 18: the local diagram over [0.06, 0.08] from (0, 0) at every load; cascade points."""
    vals = np.linspace(*LOCAL_RANGE, S.local_values)
    sw = _indep(vals, S.local_transient, S.local_record)
    per = np.array([_period(sw.points[i]) for i in range(len(vals))])
    return {"values": vals, "sweep": sw, "period": per, "cascade": cascade_loads(vals, per)}


def cascade_loads(values, periods) -> dict[int, float]:
    """Onset of period 2, 4, 8 (the largest load with that period) and of chaos (the largest
    non-periodic load below the onset of period 8), keyed 2, 4, 8 and 0.

    >>> cascade_loads([0.06, 0.061, 0.062, 0.063, 0.07], [0, 8, 8, 4, 2])
    {2: 0.07, 4: 0.063, 8: 0.062, 0: 0.06}
    """
    vals, per = np.asarray(values, dtype=float), np.asarray(periods)
    first: dict[int, float] = {}
    for target in (2, 4, 8):
        sel = vals[per == target]
        if sel.size:
            first[target] = float(sel.max())
    if 8 in first:
        sel = vals[(per == 0) & (vals < first[8])]
        if sel.size:
            first[0] = float(sel.max())
    return first


def compute_fig19(S: Settings) -> dict:
    """Fig. 19: phase diagrams, Poincaré sections, period and largest exponent at five loads."""
    out = {}
    for fav in FIG19_LOADS:
        p = PAPER.with_(f_av=fav)
        tr = simulate(p, (0.0, 0.0), transient=S.fig19_transient, periods=S.fig19_points)
        ph = simulate(p, tr.final_state, transient=0, periods=40, samples_per_period=400)
        per = _period(tr.poincare[-128:])
        # the exponents continue the same trajectory (as `gearsym lyapunov --transient T+P` does)
        ex = lyapunov_spectrum(p, (0.0, 0.0), transient=S.fig19_transient + S.fig19_points,
                               periods=S.fig19_lyap).exponents
        out[fav] = {"poincare": tr.poincare, "samples": ph.samples, "period": per,
                    "lyap": ex, "motion": tr.motion, "u_min": tr.u_min, "u_max": tr.u_max,
                    "crossings": tr.crossings, "period_mappings": tr.period_mappings}
    # alternation of single- and double-sided impacts period by period at the chaotic load
    # (what `gearsym simulate` prints as "impacts per period")
    from ..numeric.impacts import impact_alternation

    cr = out[FIG19_LOADS[-1]]["crossings"]
    out["alternation"] = impact_alternation(cr, S.fig19_transient * PAPER.period, PAPER.period, S.fig19_points)
    return out


def compute_branches(S: Settings) -> dict:
    """The continued period-1 branches over [0.05, 0.30] with their events (not in the paper)."""
    from ..numeric.maps.continuation import continue_orbit

    lo, hi = GLOBAL_RANGE
    out = {}
    g = simulate(PAPER.with_(f_av=0.2), (0.0, 0.0), transient=300, periods=1).poincare[-1]
    out["single-sided"] = [continue_orbit(PAPER, "f_av", 0.2, lo, guess=g, step=2e-3),
                           continue_orbit(PAPER, "f_av", 0.2, hi, guess=g, step=2e-3)]
    g = simulate(PAPER.with_(f_av=hi), (1.5, 0.0), transient=300, periods=1).poincare[-1]
    out["no-impact"] = [continue_orbit(PAPER, "f_av", hi, lo, guess=g, step=2e-3)]
    g = simulate(PAPER.with_(f_av=hi), (0.0, 0.0), transient=300, periods=1).poincare[-1]
    out["double-sided"] = [continue_orbit(PAPER, "f_av", hi, lo, guess=g, step=2e-3)]
    return out


def compute_basins(S: Settings) -> dict:
    """Basins of the coexisting attractors at f_av = 0.233 (the paper's double-sided load)."""
    return find_attractors_multistart(PAPER.with_(f_av=0.233), S.basin_grid, S.attractor_transient)


def compute_checks(S: Settings, mappings: dict) -> dict:
    """Saltation S_ij at the crossings, the 3/2 law of grazing, the sliding system (30)-(31)."""
    from ..codegen import numeric_system

    ns = numeric_system()
    out = {}
    # S = I + (f+ - f-) grad h / (grad h . f-) at every crossing of the two mapping orbits
    dev = 0.0
    count = 0
    for key in ("single", "double"):
        m = mappings.get(key)
        if not m:
            continue
        p = m["orbit"].params
        for t, u, v, code in m["orbit"].crossings:
            code = int(code)
            b = 1.0 if code in (0, 1) else -1.0
            inside = 0 if b > 0 else 2
            before, after = (1, inside) if code in (1, 2) else (inside, 1)
            fm = ns.field(before, t, (b, v), p)
            fp = ns.field(after, t, (b, v), p)
            gh = np.array([1.0, 0.0])
            Smat = np.eye(2) + np.outer(fp - fm, gh) / float(gh @ fm)
            dev = max(dev, float(np.max(np.abs(Smat - np.eye(2)))))
            count += 1
    out["saltation"] = {"max_dev": dev, "crossings": count}
    out["three_halves"] = _three_halves()
    delta = 0.01
    A = {s: np.array([[0.0, 1.0], [0.0, -1.0 / (s * delta)]]) for s in (1, -1)}
    out["sliding"] = {s: sorted(np.linalg.eigvals(A[s]).real.tolist()) for s in (1, -1)}
    out["sliding_delta"] = delta
    # x2(t) of (31) after t = 5 |delta| relative to x20
    out["sliding_ratio"] = {s: math.exp(-5 * abs(delta) / (s * delta)) for s in (1, -1)}
    return out


def _three_halves() -> dict:
    """Velocity defect of the true flow against the D2 flow across a shallow excursion into D1.

    A D2 orbit with apex (1 + d, 0) at t_g (q(t_g) < 0) is started before the excursion; the
    engine's flow (which switches to D1 inside u > 1) and the D2 flow (scipy, rtol 1e-13) are
    compared at the exit crossing.  The defect scales as d^{3/2}: the slope of log|dv| vs log d.
    """
    from scipy.integrate import solve_ivp

    from ..codegen import numeric_system

    ns = numeric_system()
    p = PAPER.with_(f_av=0.075)
    tg = math.pi / p.omega
    a = p.f_av + p.f_e * p.omega**2 * math.cos(p.omega * tg + p.phi)
    ds = np.logspace(-6, -3, 7)
    dvs = []
    for d in ds:
        half = math.sqrt(2 * d / abs(a))
        f2 = lambda t, x: ns.field(1, t, x, p)  # noqa: E731 - the D2 field, no switching
        back = solve_ivp(f2, (tg, tg - 3 * half), [1 + d, 0.0], method="DOP853", rtol=1e-13, atol=1e-16)
        t0, x0 = back.t[-1], back.y[:, -1]
        r = run_batch(p, x0, n_record=1, start_time=np.array([t0]), stop_code=0, stop_count=1)
        te, ve = float(r.final[0, 2]), float(r.final[0, 1])
        fwd = solve_ivp(f2, (tg, te), [1 + d, 0.0], method="DOP853", rtol=1e-13, atol=1e-16)
        dvs.append(ve - fwd.y[1, -1])
    dvs = np.array(dvs)
    slope = float(np.polyfit(np.log(ds), np.log(np.abs(dvs)), 1)[0])
    k = 1 + p.k1 * math.cos(p.omega * tg)
    coef_pred = -k * 4 * math.sqrt(2) / 3 / math.sqrt(abs(a))
    return {"slope": slope, "coef": float(dvs[0] / ds[0] ** 1.5), "coef_pred": coef_pred,
            "d": ds.tolist(), "dv": dvs.tolist()}


# ------------------------------------------------------------------------------ driver


def reproduce(out: str | os.PathLike[str] = "reports", quick: bool = False,
              progress: bool | None = True) -> dict:
    """Regenerate every paper figure into ``out/figures`` and write ``out/REPORT.md``.

    Parameters
    ----------
    out : output folder (created; InputError when it cannot be written).
    quick : coarser sweeps, same figures (:data:`QUICK`), else :data:`FULL`.
    progress : tqdm bar on stderr, one step per figure (None: only on a TTY).

    Returns
    -------
    dict: a JSON-ready summary {"figures": [...], "report", "verdicts": {verdict: count},
    "claims": [{"id", "verdict", "computed"}], "timing": {step: seconds}, "settings"}.
    """
    from tqdm import tqdm

    from ..fileio import check_writable_dir
    from ..plotting import paper as P
    from . import claims as C
    from . import bearing_section as BS
    from . import response_section as RS

    S = QUICK if quick else FULL
    outp = check_writable_dir(out)
    figdir = check_writable_dir(outp / "figures", "figures folder")
    R: dict = {"settings": S}
    timing: dict[str, float] = {}
    files: list[str] = []

    def save(paths):
        files.extend(str(Path(x).relative_to(outp)) for x in paths)

    steps = [
        ("fig07", lambda: (R.__setitem__("grazing", compute_grazing(S)),
                           save(P.fig_grazing(R["grazing"], 7, figdir)))),
        ("fig08", lambda: save(P.fig_grazing(R["grazing"], 8, figdir))),
        ("fig09", lambda: save(P.fig_grazing(R["grazing"], 9, figdir))),
        ("fig10", lambda: (R.__setitem__("phase", compute_phase(S)),
                           save(P.fig_phase(R["phase"]["fig10"], figdir)))),
        ("fig11", lambda: save(P.fig_phase(R["phase"]["fig11"], figdir))),
        ("fig13", lambda: save(P.fig_phase(R["phase"]["fig13"], figdir))),
        ("fig12", lambda: (R.__setitem__("mappings", compute_mappings(S, R["phase"])),
                           save(P.fig_mapping(R["mappings"]["single"], 12, figdir)))),
        ("fig14", lambda: save(P.fig_mapping(R["mappings"]["double"], 14, figdir))),
        ("fig15", lambda: (R.__setitem__("floquet", compute_floquet(S)),
                           save(P.fig_floquet(R["floquet"], figdir)))),
        ("fig16", lambda: (R.__setitem__("lyapunov", compute_lyapunov(S)),
                           save(P.fig_lyapunov(R["lyapunov"], figdir)))),
        ("fig17", lambda: (R.__setitem__("global", compute_global(S)),
                           save(P.fig_global(R["global"], figdir)))),
        ("fig18", lambda: (R.__setitem__("local", compute_local(S)),
                           save(P.fig_local(R["local"], figdir)))),
        ("fig19", lambda: (R.__setitem__("fig19", compute_fig19(S)),
                           save(P.fig_19(R["fig19"], figdir)))),
        ("branches", lambda: (R.__setitem__("branches", compute_branches(S)),
                              save(P.fig_branches(R["branches"], R["global"], figdir)))),
        ("basins", lambda: (R.__setitem__("basins", compute_basins(S)),
                            save(P.fig_basins(R["basins"], figdir)))),
        ("checks", lambda: R.__setitem__("checks", compute_checks(S, R["mappings"]))),
        ("response", lambda: (R.__setitem__("response", RS.compute(quick)),
                              save(RS.figures(R["response"], figdir)))),
        ("bearing", lambda: (R.__setitem__("bearing", BS.compute(quick)),
                             save(BS.figures(R["bearing"], figdir)))),
        ("report", lambda: None),
    ]
    t_all = time.perf_counter()
    bar = tqdm(total=len(steps), desc="gearsym reproduce", unit="step", disable=None if progress is None else not progress, leave=True)
    try:
        for name, fn in steps:
            bar.set_postfix_str(name)
            t0 = time.perf_counter()
            if name == "report":
                rows = C.evaluate_all(R)
                R["rows"] = rows
                text = C.render_report(R, rows, files, timing, time.perf_counter() - t_all)
                text += RS.section(R["response"])
                text += BS.section(R["bearing"])
                atomic_write(outp / "REPORT.md", text)
            else:
                fn()
            timing[name] = time.perf_counter() - t0
            bar.update(1)
    finally:
        bar.close()
    counts: dict[str, int] = {}
    for r in R["rows"]:
        counts[r["verdict"]] = counts.get(r["verdict"], 0) + 1
    return {
        "report": "REPORT.md",
        "figures": files,
        "verdicts": counts,
        "claims": [{"id": r["id"], "verdict": r["verdict"], "computed": r["computed"]} for r in R["rows"]],
        "timing": {k: round(v, 3) for k, v in timing.items()},
        "total_seconds": round(time.perf_counter() - t_all, 3),
        "settings": S.name,
    }
