"""The stability-chart section of ``gearsym reproduce`` (beyond the paper): two-parameter curves.

For the paper's model in (omega, f_av) at its f_e = 0.25, omega in [0.5, 0.8], the curves of
:func:`gearsym.numeric.maps.curves.continue_curve` that start from the one-parameter events at
omega = 0.61: the period doubling of the period-1 orbit and of the period-2 orbit (the first two
curves of the cascade) and the fold of the near-grazing no-impact branch (REPORT claim C27's
fold), each followed from omega = 0.61 to both ends.  They are drawn over a ``map2d`` period grid
of the same plane, and the section states, per map column, whether each PD curve lies within one
grid spacing of a change of the map's period from k to another; each curve's end point is checked
against a fresh one-parameter continuation in f_av at that omega.  For the bearing-clearance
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
#: (label, kind, period, search in f_av at omega = START, guess): the paper model's curves.
PAPER_CURVES = (
    ("PD of period 1", "pd", 1, (0.1, 0.07), None),
    ("PD of period 2", "pd", 2, (0.07, 0.06), None),
    ("fold of the no-impact branch", "fold", 1, (0.12, 0.05), (1.294, 0.0)),
)


def _both_ways(base, kind, period, search, guess, step, lo, hi):
    """The curve from omega = START to ``lo`` and to ``hi`` (two results)."""
    from ..numeric.maps.curves import continue_curve

    return [continue_curve(base, kind, "omega", START, end, "f_av", search, period=period,
                           step=step, guess=guess) for end in (lo, hi)]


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


def _map_agreement(m, res_list, period: int) -> dict:
    """Per map column (omega), whether the PD curve's f_av lies within one f_av spacing of a
    change of the map's period from ``period`` to another (the grid's period detection often
    sees the compressed cascade beyond a doubling as 8, 16 or no period rather than 2k)."""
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
        row = m.period[i]
        changes = [0.5 * (fa[j] + fa[j + 1]) for j in range(len(fa) - 1)
                   if (int(row[j]) == period) != (int(row[j + 1]) == period)]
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
    for label, kind, period, search, guess in PAPER_CURVES:
        pieces = _both_ways(paper, kind, period, search, guess, S.step, *OMEGA)
        curves.append({"label": label, "pieces": pieces,
                       "ends": [_end_check(paper, r) for r in pieces]})
    grid = map2d(paper, "omega", np.linspace(*OMEGA, S.grid[0]), "f_av",
                 np.linspace(*F_AV, S.grid[1]), periods=64, transient=300)
    for c, (_, kind, period, _, _) in zip(curves, PAPER_CURVES):
        if kind == "pd":
            c["map"] = _map_agreement(grid, c["pieces"], period)
    bearing = load_model(EXAMPLES / "bearing_clearance.toml")
    from ..numeric.maps.curves import continue_curve

    bfold = continue_curve(bearing, "fold", "omega", START, S.bearing_to, "f_av", (0.1, 0.12),
                           step=S.step)
    return {"paper": curves, "map": grid, "bearing": bfold, "settings": S}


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
            if e["one_parameter"] is None:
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
    b = R["bearing"]
    codim = [f"{codim2_label(d)} at omega = {d['params']['omega']:.5f}, f_av = {d['params']['f_av']:.5f}"
             for d in b.codim2]
    lines += ["", f"The bearing-clearance example (figure `figures/stability_bearing.png`): the fold "
              f"of its period-1 branch in (omega, f_av), {_range([b])}; status {b.status}; "
              "codimension-two points: " + ("; ".join(codim) if codim else "none") + "."]
    return "\n".join(lines) + "\n"
