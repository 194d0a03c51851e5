"""The stability-chart section of ``gearsym reproduce`` (beyond the paper): two-parameter curves.

For the paper's model in (omega, f_av) at its f_e = 0.25, omega in [0.5, 0.8], the curves of
:func:`gearsym.numeric.maps.curves.continue_curve` that start from the one-parameter events at
omega = 0.61: the period doubling of the period-1 orbit and of the period-2 orbit (the first two
curves of the cascade), the fold of the near-grazing no-impact branch (REPORT claim C27's
fold) and the grazing curve of that branch on the mesh's drive boundary (its contact loss), each
followed from omega = 0.61 to both ends; the back boundary (impact onset) is not reached by a
period-1 orbit there, which the section shows by the grazings of the period-1 branch continued in
f_av at omega = 0.61.  They are drawn over a ``map2d`` period grid of the same plane, and the
section states, per map column, whether each PD curve lies within one grid spacing of a change of
the map's period from k to another; each PD / fold curve's end point is checked against a fresh
one-parameter continuation in f_av at that omega, and the grazing curve's end points by shooting
the period-1 orbit just above and below the curve (its least deflection on either side of the
boundary).  The map, from rest, is on the impacting attractor: the no-impact branch coexists with
it, so its contact-loss curve is no edge of the map's motion classes.  For the bearing-clearance
example, the fold curve of its period-1 branch (the fold near f_av = 0.1095 of the bearing
section) in (omega, f_av), with its codimension-two points.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..labels import codim2_label
from ..params import GearParams


@dataclass(frozen=True)
class StabilitySettings:
    """Curve step and map grid of the section (quick / full)."""

    step: float
    grid: tuple
    bearing_to: float


QUICK = StabilitySettings(0.02, (13, 11), 0.63)
FULL = StabilitySettings(0.005, (31, 41), 0.70)
OMEGA = (0.5, 0.8)
START = 0.61
F_AV = (0.04, 0.14)
#: (label, kind, period, search in f_av at omega = START, guess, boundary): the paper model's
#: curves (a grazing curve's label is made from the boundary its points graze).
PAPER_CURVES = (
    ("PD of period 1", "pd", 1, (0.1, 0.07), None, None),
    ("PD of period 2", "pd", 2, (0.07, 0.06), None, None),
    ("fold of the no-impact branch", "fold", 1, (0.12, 0.05), (1.294, 0.0), None),
    (None, "grazing", 1, (0.3, 0.1), (1.3, 0.0), ("mesh", "drive")),
)
#: f_av offset of the shooting on either side of a grazing curve's end.
GRAZE_DELTA = 1e-4


def _both_ways(base, kind, period, search, guess, step, lo, hi, boundary=None):
    """The curve from omega = START to ``lo`` and to ``hi`` (two results)."""
    from ..numeric.maps.curves import continue_curve

    element, side = boundary if boundary else (None, None)
    return [continue_curve(base, kind, "omega", START, end, "f_av", search, period=period,
                           step=step, guess=guess, element=element, side=side) for end in (lo, hi)]


def _end_check(base, res) -> dict | None:
    """The curve's last point against a one-parameter continuation in f_av at its omega."""
    from ..numeric.maps.continuation import continue_orbit

    if not res.points:
        return None
    last = res.points[-1]
    om, q = float(last.params["omega"]), float(last.params["f_av"])
    kind = {"pd": "period-doubling", "fold": "fold"}[res.kind]
    b = base.with_(omega=om)
    r = continue_orbit(b, "f_av", q + 0.004, q - 0.004, period=res.period,
                       guess=last.fixed_point, step=5e-4)
    ev = [e.value for e in r.events if e.type == kind and e.period == res.period]
    if not ev:
        return {"omega": om, "curve": q, "one_parameter": None}
    near = min(ev, key=lambda v: abs(v - q))
    return {"omega": om, "curve": q, "one_parameter": float(near), "difference": abs(near - q)}


#: The period-1 branches at omega = START whose grazings the section lists: (name, f_av where the
#: branch starts, guess) -- the orbit from rest at the top of the map's range and the no-impact
#: branch of the fold curve above; each continued in f_av to 0.
BRANCHES = (("from rest", F_AV[1], None), ("no-impact", 0.3, (1.3, 0.0)))


def _event_boundary(base, e) -> str:
    """``element:side`` of a grazing event: named in its detail (several elements), else its
    boundary +1 / -1 (the paper's form), named by the model."""
    from ..numeric.maps.curves_grazing import boundary_name

    d = e.detail
    return f"{d['element']}:{d['side']}" if d.get("element") else boundary_name(base, d["boundary"])


def _grazings_at_start(base) -> list[dict]:
    """The grazings (f_av, element:side) of the period-1 branches :data:`BRANCHES` at omega =
    START continued in f_av to 0."""
    from ..numeric.maps.continuation import continue_orbit

    b = base.with_(omega=START)
    out = []
    for name, top, guess in BRANCHES:
        r = continue_orbit(b, "f_av", top, 0.0, period=1, guess=guess)
        out.append({"name": name, "status": r.status, "from": top, "to": 0.0,
                    "grazings": [(float(e.value), _event_boundary(b, e)) for e in r.events
                                 if e.type == "grazing"]})
    return out


def _end_point(base, res) -> dict | None:
    """A grazing curve's last point (omega, f_av) and, by shooting (no continuation) from its
    orbit at f_av +- GRAZE_DELTA, the least deflection of the grazed element less its boundary on
    either side."""
    from ..numeric.engine.flow import run_batch
    from ..numeric.maps.curves_grazing import boundary_geometry, resolve_boundary
    from ..numeric.maps.orbits import find_periodic_orbit

    if not res.points:
        return None
    last = res.points[-1]
    om, q = float(last.params["omega"]), float(last.params["f_av"])
    p = base.with_(omega=om)
    name = f"{last.element}:{last.side}"
    e, b = resolve_boundary(p, name)[0], boundary_geometry(p, name)[1]
    out = {"omega": om, "curve": q, "boundary": name, "sides": []}
    for dq in (GRAZE_DELTA, -GRAZE_DELTA):
        pq = p.with_(f_av=q + dq)
        o = find_periodic_orbit(pq, res.period, guess=last.fixed_point)
        if not o.converged:
            out["sides"].append(None)
            continue
        r = run_batch(pq, o.fixed_point, n_transient=0, n_record=res.period)
        # both sides' boundaries are grazed by the least deflection here
        out["sides"].append(float(r.delta_min[0, e]) - b)
    return out


def _map_agreement(m, res_list, period: int) -> dict:
    """Per map column (omega), whether the PD curve's f_av lies within one f_av spacing of a
    change of the map's period from ``period`` to another (the grid's period detection often
    sees the compressed cascade beyond a doubling as 8, 16 or no period rather than 2k)."""
    return _edge_agreement(m, res_list, lambda row: [int(v) == period for v in row])


def _edge_agreement(m, res_list, inside) -> dict:
    """Per map column (omega) the curve crosses inside the grid, whether its f_av lies within one
    f_av spacing of an edge of ``inside(row)`` (a boolean per f_av cell) along the column."""
    om, fa = np.asarray(m.values, float), np.asarray(m.values2, float)
    h = float(fa[1] - fa[0])
    pts = sorted((p.params["omega"], p.params["f_av"]) for r in res_list for p in r.points)
    xs, ys = np.array([p[0] for p in pts]), np.array([p[1] for p in pts])
    cols, hits = 0, 0
    for i, w in enumerate(om):
        if not xs.min() <= w <= xs.max():
            continue
        q = float(np.interp(w, xs, ys))
        if not fa[0] <= q <= fa[-1]:
            continue
        cols += 1
        flag = inside(m.period[i])
        changes = [0.5 * (fa[j] + fa[j + 1]) for j in range(len(fa) - 1) if flag[j] != flag[j + 1]]
        if any(abs(c - q) <= h for c in changes):
            hits += 1
    return {"columns": cols, "agree": hits, "spacing": h}


def compute(quick: bool) -> dict:
    """The curves, the map beneath them and the checks (module docstring)."""
    from ..physical.files import EXAMPLES, load_model
    from ..numeric.sweeps.sweep import map2d

    S = QUICK if quick else FULL
    paper = GearParams()
    curves = []
    for label, kind, period, search, guess, boundary in PAPER_CURVES:
        pieces = _both_ways(paper, kind, period, search, guess, S.step, *OMEGA, boundary=boundary)
        if label is None:  # a grazing curve: named by the boundary its points graze
            label = _grazed(pieces) or f"grazing of {boundary[0]}:{boundary[1]} (no point)"
        curves.append({"label": label, "pieces": pieces, "boundary": boundary,
                       "ends": [_end_point(paper, r) if kind == "grazing" else _end_check(paper, r) for r in pieces]})
    reach = _grazings_at_start(paper)
    grid = map2d(paper, "omega", np.linspace(*OMEGA, S.grid[0]), "f_av",
                 np.linspace(*F_AV, S.grid[1]), periods=64, transient=300)
    for c, (_, kind, period, _, _, boundary) in zip(curves, PAPER_CURVES):
        if kind == "pd":
            c["map"] = _map_agreement(grid, c["pieces"], period)
    bearing = load_model(EXAMPLES / "bearing_clearance.toml")
    from ..numeric.maps.curves import continue_curve

    bfold = continue_curve(bearing, "fold", "omega", START, S.bearing_to, "f_av", (0.1, 0.12),
                           step=S.step)
    from ..numeric.maps.curves_grazing import all_boundaries

    return {"paper": curves, "map": grid, "bearing": bfold, "settings": S, "reach": reach,
            "boundaries": all_boundaries(paper)}


def _grazed(pieces) -> str | None:
    """``grazing of element:side`` from the curve's points (the model's names), or None."""
    for r in pieces:
        for p in r.points:
            if getattr(p, "element", None):
                return f"grazing of {p.element}:{p.side}"
    return None


def figures(R: dict, figdir) -> list:
    """Write the paper model's chart (curves over the map) and the bearing example's curve."""
    from ..plotting.curves import plot_curve, plot_stability_chart

    g = R["map"]
    over = {"param": g.param, "values": g.values, "param2": g.param2, "values2": g.values2,
            "period": g.period}
    out = plot_stability_chart([(c["label"], c["pieces"]) for c in R["paper"]],
                               figdir / "stability_paper.png", over=over, pdf=True)
    out += plot_curve(R["bearing"], figdir / "stability_bearing.png", pdf=True)
    return out


def _range(pieces) -> str:
    vals = [p.params["f_av"] for r in pieces for p in r.points]
    om = [p.params["omega"] for r in pieces for p in r.points]
    if not vals:
        return "no points"
    return (f"{sum(len(r.points) for r in pieces)} points, omega in [{min(om):.4g}, {max(om):.4g}], "
            f"f_av in [{min(vals):.5f}, {max(vals):.5f}]")


def section(R: dict) -> str:
    """The REPORT.md section, every number from ``R``."""
    S = R["settings"]
    g = R["map"]
    lines = ["", "## Stability chart (beyond the paper)", "",
             f"The paper's model at f_e = 0.25 in (omega, f_av), omega in [{OMEGA[0]}, {OMEGA[1]}] "
             f"(figure `figures/stability_paper.png`): curves continued by `gearsym curve` (arclength "
             f"step {S.step}) from the one-parameter events at omega = {START} to both ends, drawn "
             f"over the periods of a {g.values.size} x {g.values2.size} `map2d` grid "
             f"(f_av in [{F_AV[0]}, {F_AV[1]}]).", ""]
    for c in R["paper"]:
        status = ", ".join(sorted({r.status for r in c["pieces"]}))
        codim = sorted({codim2_label(d) for r in c["pieces"] for d in r.codim2})
        line = (f"- {c['label']}: {_range(c['pieces'])}; status {status}; codimension-two points: "
                + (", ".join(codim) if codim else "none") + ".")
        for e in c["ends"]:
            if e is None:
                continue
            if "sides" in e:
                sides = " and ".join("(no orbit)" if v is None else f"{v:+.2e}" for v in e["sides"])
                line += (f" At omega = {e['omega']:.4g} the curve's f_av = {e['curve']:.8f}; the orbit "
                         f"shot at f_av {e['curve']:.6f} +- {GRAZE_DELTA:g} has its least deflection "
                         f"less the {e['boundary']} boundary {sides}.")
            elif e["one_parameter"] is None:
                line += (f" At omega = {e['omega']:.4g} a one-parameter continuation in f_av finds "
                         f"no such event near the curve's f_av = {e['curve']:.8f}.")
            else:
                line += (f" At omega = {e['omega']:.4g} the curve's f_av = {e['curve']:.8f}, a "
                         f"one-parameter continuation's {e['one_parameter']:.8f} "
                         f"(difference {e['difference']:.1e}).")
        if "map" in c:
            a = c["map"]
            line += (f" On {a['agree']} of the {a['columns']} map columns it crosses, the curve "
                     f"lies within one f_av spacing ({a['spacing']:.4f}) of a change of the map's "
                     f"period from {c['pieces'][0].period} to another.")
        lines.append(line)
    if R.get("reach"):
        drawn = {f"{c['boundary'][0]}:{c['boundary'][1]}" for c in R["paper"] if c.get("boundary")}
        parts, grazed = [], set()
        for rc in R["reach"]:
            found = ", ".join(f"{nm} at f_av = {v:.6f}" for v, nm in rc["grazings"]) or "none"
            grazed |= {nm for _, nm in rc["grazings"]}
            parts.append(f"the {rc['name']} branch from f_av = {rc['from']} (status {rc['status']}): {found}")
        missing = sorted(grazed - drawn)
        never = [nm for nm in R["boundaries"] if nm not in grazed]
        lines.append(f"- Grazings of the period-1 branches at omega = {START}, continued in f_av to 0: "
                     + "; ".join(parts) + ". "
                     + ("Each boundary they graze has its grazing curve above" if not missing else
                        "Not drawn: " + ", ".join(missing))
                     + ("; neither grazes " + " or ".join(never) + " (no period-1 grazing curve of it here)."
                        if never else "."))
    b = R["bearing"]
    codim = [f"{codim2_label(d)} at omega = {d['params']['omega']:.5f}, f_av = {d['params']['f_av']:.5f}"
             for d in b.codim2]
    lines += ["", f"The bearing-clearance example (figure `figures/stability_bearing.png`): the fold "
              f"of its period-1 branch in (omega, f_av), {_range([b])}; status {b.status}; "
              "codimension-two points: " + ("; ".join(codim) if codim else "none") + "."]
    return "\n".join(lines) + "\n"
