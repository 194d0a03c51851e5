"""The resolution and the fixed inputs of ``gearsym reproduce``: what the run computes
(:mod:`gearsym.report.reproduce`) and what the claims read back (:mod:`gearsym.report.claims`)
share this module, so neither imports the other.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Settings:
    """Resolution of every computation of the run (see :data:`FULL` and :data:`QUICK`)."""

    name: str
    graze_periods: int
    attractor_grid: int
    attractor_transient: int
    basin_grid: int
    floquet_points: int
    fig15_values: int
    lyap_values: int
    lyap_transient: int
    lyap_periods: int
    global_values: int
    global_transient: int
    global_record: int
    local_values: int
    local_transient: int
    local_record: int
    fig19_transient: int
    fig19_points: int
    fig19_lyap: int


FULL = Settings("full", 3, 30, 600, 100, 45, 221, 251, 500, 2000, 501, 300, 60, 401, 1500, 128,
                2000, 2000, 20000)
QUICK = Settings("quick", 3, 16, 400, 30, 15, 61, 61, 300, 800, 121, 200, 30, 121, 800, 64,
                 800, 600, 4000)

#: Loads of the paper's Figure 19.
FIG19_LOADS = (0.08, 0.078, 0.064, 0.0624, 0.058)
#: Loads of Figures 10, 11, 13 and the motion the paper claims there.
PHASE_CASES = (("fig10", 10, 0.25, "no-impact"), ("fig11", 11, 0.223, "single-sided"),
               ("fig13", 13, 0.233, "double-sided"))
#: The range of the global diagram (Fig. 17) and of the Lyapunov exponents (Fig. 16).
GLOBAL_RANGE = (0.05, 0.30)
LOCAL_RANGE = (0.06, 0.08)
FLOQUET_RANGE = (0.075, 0.086)
#: Arclength step of the continuation of Fig. 15 (``gearsym continue --step``).
FLOQUET_STEP = 1e-3
#: Box of initial states searched for coexisting attractors.
BOX_U = (-3.0, 4.0)
BOX_V = (-2.5, 2.5)
#: A positive largest exponent above this (per unit time) counts as chaos.
LYAP_TOL = 2e-3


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
        motion = motion_class(int(res.visited[i]))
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
    per = np.array([_period(sw.points[i, -128:]) for i in range(len(vals))])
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


def find_jumps(sw, threshold: float = 0.15) -> list[dict]:
    """Jumps of a sequential sweep: the mean Poincaré u changes by > threshold between two
    consecutive periodic states (in the sweep's order)."""
    m = sw.points[:, :, 0].mean(axis=1)
    out = []
    for i in range(len(m) - 1):
        if sw.period[i] > 0 and sw.period[i + 1] > 0 and abs(m[i + 1] - m[i]) > threshold:
            out.append({"branch": str(sw.direction[i]), "f_av": float(0.5 * (sw.values[i] + sw.values[i + 1])),
                        "u_from": float(m[i]), "u_to": float(m[i + 1])})
    return out
