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

import hashlib
import math
import os
import time
from pathlib import Path

import numpy as np

from ..fileio import atomic_write
from ..labels import COL_CODE, COL_T, COL_X
from ..params import PAPER, GearParams
from ..numeric.engine.flow import motion_of, run_batch, simulate
from ..numeric.maps.lyapunov import exponents_from_sums, lyapunov_spectrum
from ..numeric.maps.orbits import find_periodic_orbit, mapping_chain
from .settings import (BOX_U, BOX_V, FIG19_LOADS, FLOQUET_RANGE, FLOQUET_STEP, FULL, GLOBAL_RANGE,  # noqa: F401
                       LOCAL_RANGE, LYAP_TOL, PHASE_CASES, QUICK, Settings, find_jumps)


# ------------------------------------------------------------------------------ helpers


def _period(points, tol: float = 1e-6, max_period: int = 32) -> int:
    try:
        from ..numeric.sweeps.sweep import detect_period

        return int(detect_period(points, tol=tol, max_period=max_period))
    except ImportError:  # pragma: no cover - the sweep module is part of the package
        pts = np.asarray(points)
        for p in range(1, min(max_period, len(pts) - 1) + 1):
            if np.max(np.abs(pts[p:] - pts[:-p])) <= tol:
                return p
        return 0


def _extrema(p: GearParams, x0, periods: int) -> list[dict]:
    """Local extrema of u on [0, periods T] of the trajectory from x(0) = x0."""
    from ..numeric.maps.grazing_orbits import orbit_extrema

    return orbit_extrema(p, x0, periods=periods, t0=0.0)


def _indep(values, transient, record, lyapunov=False, x0=(0.0, 0.0), sweep="independent"):
    from ..numeric.sweeps.sweep import bifurcation_sweep

    return bifurcation_sweep(PAPER, "f_av", np.asarray(values, dtype=float), transient=transient,
                             record=record, lyapunov=lyapunov, x0=x0, sweep=sweep)


# ------------------------------------------------------------------------------ computations


def compute_grazing(S: Settings) -> dict:
    """The paper's grazing trajectories (Figs. 7-9), as printed and with f_av = 0.0596."""
    cases = (
        ("A", 0.075, 4.47, (1.0, 0.3)),
        ("B", 0.596, 4.21, (1.0, 0.4)),
        ("B*", 0.0596, 4.21, (1.0, 0.4)),
        ("C", 0.596, 4.21, (1.0, -0.3)),
        ("C*", 0.0596, 4.21, (1.0, -0.3)),
    )
    out = {}
    for name, fav, phi, x0 in cases:
        p = PAPER.with_(f_av=fav, phi=phi)
        tr = simulate(p, x0, transient=0, periods=S.graze_periods, samples_per_period=1500)
        ex = _extrema(p, x0, S.graze_periods)
        near = {}
        for b in (1, -1):
            e = min(ex, key=lambda e: abs(e["u"] - b))
            near[b] = dict(e, distance=abs(e["u"] - b))
        out[name] = {"f_av": fav, "phi": phi, "x0": x0, "params": p, "samples": tr.samples,
                     "extrema": ex, "near": near, "motion": tr.motion}
    return out


def find_attractors_multistart(p: GearParams, n: int, transient: int, record: int = 64) -> dict:
    """Coexisting attractors from an n x n grid of initial states in BOX_U x BOX_V.

    Uses :func:`gearsym.numeric.maps.attractors.find_attractors` when available, otherwise a
    multi-start of :func:`run_batch`: the Poincaré points after ``transient`` periods are
    classified by period (cycles matched within 1e-3) or, when not periodic, as one chaotic
    attractor per motion class.  Returns {"attractors": [...], "labels": (n, n), "u", "v"};
    each attractor is a dict with period (0: not periodic), motion, basin_fraction, points,
    start (a state on it at t = 0), max_lyapunov, mapping.
    """
    try:
        from ..numeric.maps.attractors import find_attractors
    except ImportError:  # pragma: no cover - the module is part of the package
        find_attractors = None
    if find_attractors is not None:
        aset = find_attractors(p, grid=n, u_range=BOX_U, v_range=BOX_V, transient=transient,
                               record=record)
        raw = [{"period": int(a.period or 0), "motion": a.motion, "basin_fraction": float(a.basin_fraction),
                "points": np.asarray(a.points), "start": np.asarray(a.points)[-1].copy(),
                "max_lyapunov": float(a.max_lyapunov)} for a in aset.attractors]
        labels, u, v = np.asarray(aset.labels).reshape(n, n), np.asarray(aset.u), np.asarray(aset.v)
        if u.ndim == 2:
            if np.ptp(u[0]) == 0:  # u varies along axis 0: put it along the columns
                labels, u, v = labels.T, u.T, v.T
            u, v = u[0], v[:, 0]
    else:
        raw, labels, u, v = _multistart(p, n, transient, record)
    atts = []
    for a in raw:
        per = a["period"]
        tr = simulate(p, a["start"], transient=0, periods=3 * max(per, 1))
        mapping = tr.mapping if per else "aperiodic"
        atts.append(dict(a, mapping=mapping, u_min=tr.u_min, u_max=tr.u_max))
    return {"attractors": atts, "labels": labels, "u": u, "v": v, "params": p}


def _multistart(p: GearParams, n: int, transient: int, record: int):
    """Fallback multi-start classification (used when gearsym.numeric.maps.attractors is absent)."""
    u = np.linspace(*BOX_U, n)
    v = np.linspace(*BOX_V, n)
    U, V = np.meshgrid(u, v)
    x0 = np.c_[U.ravel(), V.ravel()]
    res = run_batch(p, x0, n_transient=transient, n_record=record)
    reps: list[dict] = []
    labels = np.full(x0.shape[0], -1, dtype=int)
    for i in range(x0.shape[0]):
        pts = res.poincare[i]
        if not np.all(np.isfinite(pts)) or res.status[i] != 0:
            continue
        per = _period(pts, tol=1e-6)
        motion = motion_of(p, int(res.branches[i]))[0]
        found = -1
        for j, r in enumerate(reps):
            if r["period"] == per and (per == 0 and r["motion"] == motion or per > 0 and
                                       np.min(np.max(np.abs(r["cycle"] - pts[-1]), axis=1)) < 1e-3):
                found = j
                break
        if found < 0:
            reps.append({"period": per, "motion": motion, "cycle": pts[-max(per, 1):].copy(),
                         "points": pts.copy(), "start": pts[-1].copy(), "count": 0})
            found = len(reps) - 1
        reps[found]["count"] += 1
        labels[i] = found
    order = sorted(range(len(reps)), key=lambda j: (-reps[j]["count"], reps[j]["period"]))
    remap = {old: new for new, old in enumerate(order)}
    labels = np.array([remap.get(int(k), -1) for k in labels]).reshape(n, n)
    raw = []
    for j in order:
        r = reps[j]
        lr = run_batch(p, r["start"], n_record=1000, tangent=True, qr=True)
        ex = exponents_from_sums(lr.lyap_sums, 1000, lr.period)[0]
        raw.append({"period": r["period"], "motion": r["motion"], "basin_fraction": r["count"] / x0.shape[0],
                    "points": r["points"], "start": r["start"], "max_lyapunov": float(ex[0])})
    return raw, labels, u, v


def compute_phase(S: Settings) -> dict:
    """Attractors at the loads of Figs. 10, 11, 13, and what is reached from (0, 0)."""
    out = {}
    for key, num, fav, claim in PHASE_CASES:
        p = PAPER.with_(f_av=fav)
        att = find_attractors_multistart(p, S.attractor_grid, S.attractor_transient)
        for a in att["attractors"]:
            tr = simulate(p, a["start"], transient=0, periods=max(a["period"], 1) if a["period"] else 30,
                          samples_per_period=600)
            a["samples"] = tr.samples
        z = simulate(p, (0.0, 0.0), transient=S.attractor_transient, periods=8)
        att["from_origin"] = {"motion": z.motion, "mapping": z.mapping, "u_min": z.u_min, "u_max": z.u_max}
        att["claim"] = claim
        att["figure"] = num
        out[key] = att
    return out


def _orbit_samples(orbit, n: int = 3000) -> np.ndarray:
    tr = simulate(orbit.params, orbit.fixed_point, transient=0, periods=orbit.period,
                  samples_per_period=n)
    return tr.samples


def compute_mappings(S: Settings, phase: dict) -> dict:
    """Figs. 12 and 14: the single-sided orbit at 0.223 and a double-sided P4·P3·P2·P1 orbit."""
    out = {}
    p = PAPER.with_(f_av=0.223)
    single = next((a for a in phase["fig11"]["attractors"] if a["mapping"] == "P5·P1"), None)
    guess = single["start"] if single else None
    orb = find_periodic_orbit(p, 1, guess=guess)
    ch = mapping_chain(orb)
    out["single"] = {"orbit": orb, "chain": ch, "samples": _orbit_samples(orb)}
    target = "P4·P3·P2·P1"
    dbl = next((a for a in phase["fig13"]["attractors"] if a["mapping"] == target and a["period"] == 1), None)
    fav = 0.233
    if dbl is None:  # scan upward from the paper's load
        for fav in np.round(np.arange(0.233, 0.401, 0.01), 4):
            o = find_periodic_orbit(PAPER.with_(f_av=float(fav)), 1)
            if o.converged and o.mapping == target:
                dbl = {"start": o.fixed_point}
                break
    if dbl is not None:
        orb2 = find_periodic_orbit(PAPER.with_(f_av=float(fav)), 1, guess=dbl["start"])
        out["double"] = {"orbit": orb2, "chain": mapping_chain(orb2), "samples": _orbit_samples(orb2)}
    else:
        out["double"] = None
    return out


def compute_floquet(S: Settings) -> dict:
    """Fig. 15: multipliers of the period-1 orbit over [0.075, 0.086], PD location, diagram."""
    from ..numeric.maps.continuation import continue_orbit

    vals = np.linspace(FLOQUET_RANGE[1], FLOQUET_RANGE[0], S.floquet_points)
    rows = []
    guess = None
    for v in vals:
        o = find_periodic_orbit(PAPER.with_(f_av=float(v)), 1, guess=guess)
        if o.converged:
            guess = o.fixed_point
        rows.append({"f_av": float(v), "mu": o.multipliers, "converged": o.converged,
                     "stable": o.stable, "det": o.determinant, "mapping": o.mapping,
                     "fixed_point": o.fixed_point})
    cont = continue_orbit(PAPER, "f_av", FLOQUET_RANGE[1], FLOQUET_RANGE[0], step=FLOQUET_STEP)
    pds = [e for e in cont.events if e.type == "period-doubling"]
    pd = pds[0] if pds else None
    # grid estimate: where the most negative real multiplier crosses -1
    grid_pd = None
    for a, b in zip(rows[:-1], rows[1:]):
        ra, rb = a["mu"][np.argmin(a["mu"].real)], b["mu"][np.argmin(b["mu"].real)]
        if abs(ra.imag) < 1e-12 and abs(rb.imag) < 1e-12 and (ra.real + 1) * (rb.real + 1) < 0:
            s = (ra.real + 1) / (ra.real - rb.real)
            grid_pd = a["f_av"] + s * (b["f_av"] - a["f_av"])
            break
    sweep = _indep(np.linspace(*FLOQUET_RANGE, S.fig15_values), S.local_transient, 32)
    return {"rows": rows, "cont": cont, "pd": pd, "grid_pd": grid_pd, "sweep": sweep}


def compute_lyapunov(S: Settings) -> dict:
    """Fig. 16: both exponents over the range of Fig. 17, from (0, 0) at every load."""
    vals = np.linspace(*GLOBAL_RANGE, S.lyap_values)
    sw = _indep(vals, S.lyap_transient, S.lyap_periods, lyapunov=True)
    # the period the cited command prints (the sweep's, over every recorded point), so that C22
    # is what `gearsym bifurcation ... --lyapunov` gives
    per = np.asarray(sw.period)
    # chaotic loads above the paper's threshold: is the chaos persistent (an attractor) or a
    # transient?  Rerun them after a transient ten times longer.
    above = vals[(vals > 0.06 + 1e-9) & (sw.lyapunov[:, 0] > 2e-3)]
    persist = []
    if above.size:
        long = _indep(above, 10 * S.lyap_transient, S.lyap_periods, lyapunov=True)
        persist = [(float(f), float(l)) for f, l in zip(above, long.lyapunov[:, 0])]
    return {"values": vals, "lyap": sw.lyapunov, "period": per, "sweep": sw, "persist": persist,
            "long_transient": 10 * S.lyap_transient}


def compute_global(S: Settings) -> dict:
    """Fig. 17: load up from (0, 0) at 0.05 and down from the no-impact orbit at 0.30."""
    vals = np.linspace(*GLOBAL_RANGE, S.global_values)
    up = _indep(vals, S.global_transient, S.global_record, sweep="up", x0=(0.0, 0.0))
    down = _indep(vals, S.global_transient, S.global_record, sweep="down", x0=(1.5, 0.0))
    return {"values": vals, "up": up, "down": down, "jumps": find_jumps(down)[:1]}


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
    from ..store import numeric_system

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
        for row in m["orbit"].crossings:
            t, v, code = row[COL_T], row[COL_X + 1], int(row[COL_CODE])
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

    from ..store import numeric_system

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


#: The sections computed beside the paper's figures when reproduce has a second process: the two
#: longest (together about half of a serial run) and independent of everything else.
SIDE_SECTIONS = ("response", "bearing")


def _side_section(name: str, quick: bool) -> tuple[dict, float]:
    """(result, seconds) of one of :data:`SIDE_SECTIONS`, computed in a worker process.  The
    worker inherits the pinned environment (report/pinning.py) and computes what the serial run
    computes, so the result is the same bits; its figures are drawn by the parent."""
    from . import bearing_section as BS
    from . import response_section as RS

    t0 = time.perf_counter()
    out = {"response": RS.compute, "bearing": BS.compute}[name](quick)
    return out, time.perf_counter() - t0


def default_workers() -> int:
    """2 where the machine has two CPUs or more (the side sections beside the figures), else 1."""
    return 2 if (os.cpu_count() or 1) >= 2 else 1


def _digests(figdir: Path) -> dict[str, str]:
    """SHA-256 of every figure file in ``figdir`` (name -> hex digest)."""
    return {f.name: hashlib.sha256(f.read_bytes()).hexdigest()
            for f in sorted(figdir.iterdir()) if f.is_file() and f.suffix in (".png", ".pdf")}


def reproduce(out: str | os.PathLike[str] = "reports", quick: bool = False,
              progress: bool | None = True, workers: int | None = None) -> dict:
    """Regenerate every paper figure into ``out/figures`` and write ``out/REPORT.md``.

    Parameters
    ----------
    out : output folder (created; InputError when it cannot be written).
    quick : coarser sweeps, same figures (:data:`QUICK`), else :data:`FULL`.
    progress : tqdm bar on stderr, one step per figure (None: only on a TTY).
    workers : processes; with 2 (the default on a machine with two CPUs or more) the
        :data:`SIDE_SECTIONS` are computed in a second process while this one computes the
        paper's figures -- the same files, bit for bit, as with 1 (serial).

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
    from . import stability_section as SS

    S = QUICK if quick else FULL
    workers = default_workers() if workers is None else int(workers)
    if workers < 1:
        from ..errors import InputError

        raise InputError(f"workers={workers} must be >= 1 (1 = serial)")
    outp = check_writable_dir(out)
    figdir = check_writable_dir(outp / "figures", "figures folder")
    R: dict = {"settings": S, "workers": workers}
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
        ("response", lambda: (R.__setitem__("response", side_result("response")),
                              save(RS.figures(R["response"], figdir)))),
        ("bearing", lambda: (R.__setitem__("bearing", side_result("bearing")),
                             save(BS.figures(R["bearing"], figdir)))),
        ("stability", lambda: (R.__setitem__("stability", SS.compute(quick)),
                               save(SS.figures(R["stability"], figdir)))),
        ("report", lambda: None),
    ]
    pending: dict = {}
    side_seconds: dict[str, float] = {}

    def side_result(name: str) -> dict:
        fut = pending.pop(name, None)
        if fut is None:  # serial: computed here, inside the step's own time
            return _side_section(name, quick)[0]
        t0 = time.perf_counter()
        res, seconds = fut.result()
        side_seconds[name] = seconds - (time.perf_counter() - t0)  # its computing, less the wait
        return res

    t_all = time.perf_counter()
    before = _digests(figdir)  # what this run replaces, to say in the REPORT which files changed
    pool = None
    if workers > 1:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        # one worker does the side sections in turn; spawn, so that it starts from a clean
        # interpreter with the pinned environment this process was started with
        pool = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn"))
        pending.update({name: pool.submit(_side_section, name, quick) for name in SIDE_SECTIONS})
    bar = tqdm(total=len(steps), desc="gearsym reproduce", unit="step", disable=None if progress is None else not progress, leave=True)
    try:
        for name, fn in steps:
            bar.set_postfix_str(name)
            t0 = time.perf_counter()
            if name == "report":
                now = _digests(figdir)
                mine = sorted({Path(f).name for f in files} & set(now))
                R["figure_changes"] = {
                    "changed": [f for f in mine if f in before and now[f] != before[f]],
                    "new": [f for f in mine if f not in before], "written": len(mine)}
                rows = C.evaluate_all(R)
                R["rows"] = rows
                text = C.render_report(R, rows, files, timing, time.perf_counter() - t_all)
                text += RS.section(R["response"])
                text += BS.section(R["bearing"])
                text += SS.section(R["stability"])
                atomic_write(outp / "REPORT.md", text)
            else:
                fn()
            timing[name] = time.perf_counter() - t0
            if name in side_seconds:  # computed in the second process: its time there + drawing
                timing[name] += side_seconds[name]
            bar.update(1)
    finally:
        bar.close()
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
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
