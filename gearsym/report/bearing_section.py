"""The bearing-clearance section of ``gearsym reproduce`` (beyond the paper, n = 3).

The model is the pinion-gear pair with radial bearing clearances
(:func:`gearsym.numeric.bench.bearing_model`: coordinates (u, u_p, u_g), clearances mesh,
bearing_p, bearing_g, 27 regions).  Three computations, each with a figure, and REPORT.md
sentences whose numbers are formatted from them:

* a bifurcation diagram over f_av from rest, with all 6 Lyapunov exponents and the motion class
  of every clearance per value, and -- on the same values -- the rigid-bearing paper model, so
  the report can say what the bearings change;
* the continued period-1 branch over the same range with its events
  (:func:`gearsym.numeric.maps.continuation.continue_orbit`), when continuation takes the model
  (else the report says why it is missing);
* a two-parameter map f_av x omega of the largest exponent, the period and the combined motion
  class of the clearances.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..params import GearParams


@dataclass(frozen=True)
class BearingSettings:
    """Sizes of the section (quick / full)."""

    num: int
    transient: int
    record: int
    grid: tuple
    map_periods: int
    map_transient: int
    step: float


QUICK = BearingSettings(40, 150, 32, (8, 5), 40, 60, 1e-2)
FULL = BearingSettings(200, 300, 64, (24, 16), 100, 100, 5e-3)
FAV = (0.02, 0.3)
OMEGA = (0.5, 0.8)
#: The continuation starts at the top of the f_av range (period-1 orbit sought near the attractor).
CONTINUE_FROM = FAV[1]


def _continued_branch(model, S: BearingSettings, sweep) -> tuple[object | None, str]:
    """(ContinuationResult or None, why not): the period-1 branch from CONTINUE_FROM down to FAV[0].

    The Newton start is the mean of the attractor's last Poincaré points at CONTINUE_FROM (the
    period-1 orbit lies between the points of the period-2 orbit born from it).  A model the
    continuation code does not (yet) take is reported, not raised.
    """
    from ..numeric.maps.continuation import continue_orbit

    i = int(np.argmin(np.abs(sweep.values - CONTINUE_FROM)))
    p = int(sweep.period[i]) or 1
    guess = np.nanmean(sweep.points[i, -p:], axis=0)
    try:
        r = continue_orbit(model.with_(f_av=CONTINUE_FROM), "f_av", CONTINUE_FROM, FAV[0], period=1,
                           guess=guess, step=S.step, cascade=0, max_points=800)
    except (InputError, ValueError, np.linalg.LinAlgError) as exc:
        return None, f"{type(exc).__name__}: {exc}"
    return r, ""


def compute(quick: bool) -> dict:
    """Run the three computations (module docstring); None when the model file is absent."""
    from ..numeric.bench import bearing_model, liouville_rate
    from ..numeric.sweeps.sweep import bifurcation_sweep, map2d

    model = bearing_model()
    if model is None:
        return {"model": None}
    S = QUICK if quick else FULL
    vals = np.linspace(*FAV, S.num)
    sweep = bifurcation_sweep(model, "f_av", vals, transient=S.transient, record=S.record,
                              lyapunov=True)
    paper = bifurcation_sweep(GearParams(), "f_av", vals, transient=S.transient, record=S.record,
                              lyapunov=True)
    branch, why = _continued_branch(model, S, sweep)
    g1, g2 = S.grid
    m = map2d(model, "f_av", np.linspace(*FAV, g1), "omega", np.linspace(*OMEGA, g2),
              periods=S.map_periods, transient=S.map_transient)
    default = bifurcation_sweep(model, "f_av", [model.f_av], transient=S.transient,
                                record=S.record, lyapunov=True)
    # shooting from the end of that run: a slow spiral onto a stable orbit can look like another
    # period over the record, so the orbit itself is what the section reports
    from ..numeric.maps.orbits import find_periodic_orbit

    orbit = find_periodic_orbit(model, 1, default.points[0, -1])
    return {"model": model, "sweep": sweep, "paper": paper, "branch": branch, "why": why, "map": m,
            "default": default, "orbit": orbit, "rate": liouville_rate(model), "paper_rate": liouville_rate(GearParams()),
            "settings": S}


def figures(R: dict, figdir) -> list:
    """Write the section's figures; returns their paths."""
    from ..plotting.sweep import plot_bifurcation, plot_map2d

    if R.get("model") is None:
        return []
    out = []
    out += plot_bifurcation(R["sweep"], figdir / "bearing_bifurcation.png", pdf=True,
                            branch=R["branch"], model=R["model"])
    out += plot_map2d(R["map"], figdir / "bearing_map2d.png", pdf=True, model=R["model"])
    return out


def _counts(a) -> str:
    u, c = np.unique(np.asarray(a), return_counts=True)
    return ", ".join(f"{k} {n}" for k, n in zip(u.tolist(), c.tolist()))


def _last_nonperiodic(s) -> str:
    bad = s.values[s.period != 1]
    return f"{bad.max():.4f}" if bad.size else "none"


def section(R: dict) -> str:
    """The REPORT.md section, every number from ``R``."""
    lines = ["", "## Bearing clearances (beyond the paper)", ""]
    if R.get("model") is None:
        from ..numeric.bench import BEARING_MODEL_FILE

        lines.append(f"Not computed: the model file {BEARING_MODEL_FILE.name} is absent.")
        return "\n".join(lines) + "\n"
    m, s, pap, S = R["model"], R["sweep"], R["paper"], R["settings"]
    st = m.structure
    names = [e.name for e in st.elements]
    lines.append(f"Model `{st.name}`: coordinates ({', '.join(st.coordinates)}), clearances "
                 f"{', '.join(names)}, {3 ** len(names)} regions; parameters "
                 + ", ".join(f"{k} = {v:g}" for k, v in m.as_dict().items()) + ".")
    lines.append("")
    chaotic = int(np.sum(s.lyapunov[:, 0] > 0))
    chaotic_p = int(np.sum(pap.lyapunov[:, 0] > 0))
    lines.append(f"Bifurcation diagram over f_av in [{FAV[0]}, {FAV[1]}] from rest ({s.values.size} "
                 f"values, {S.transient} + {S.record} periods; figure `figures/bearing_bifurcation.png`, "
                 "u of the Poincaré points, a strip per clearance for its motion class):")
    lines.append(f"- periods detected (period: values; 0 = not periodic): "
                 + ", ".join(f"{k}: {v}" for k, v in s.summary()["periods_detected"].items())
                 + f"; lambda1 > 0 at {chaotic} of {s.values.size} values.")
    for k, e in enumerate(names):
        lines.append(f"- {e}: {_counts(s.element_motion[:, k])} (values per class).")
    err = float(np.max(np.abs(s.lyapunov.sum(axis=1) - R["rate"]))) if R["rate"] is not None else None
    lines.append(f"- the six exponents sum to the Liouville rate tr A = {R['rate']:.6g} "
                 f"(max deviation {err:.1e})." if err is not None else
                 "- tr A is not constant over the regions: no Liouville check of the exponent sums.")
    lines.append("")
    lines.append("What the bearing clearances change relative to the rigid-bearing paper model "
                 "(same f_av values, same transient and record, from rest):")
    lines.append(f"- values with lambda1 > 0: {chaotic} (bearings) vs {chaotic_p} (rigid bearings).")
    lines.append(f"- values whose attractor is period 1: {int(np.sum(s.period == 1))} vs "
                 f"{int(np.sum(pap.period == 1))}; largest f_av whose attractor is not period 1: "
                 f"{_last_nonperiodic(s)} vs {_last_nonperiodic(pap)}.")
    lines.append(f"- mesh motion classes: {_counts(s.element_motion[:, names.index('mesh')])} vs "
                 f"{_counts(pap.motion)}." if "mesh" in names else "")
    lines.append(f"- phase-volume contraction rate (sum of all exponents): {R['rate']:.6g} vs "
                 f"{R['paper_rate']:.6g} (= -2 xi).")
    d = R["default"]
    per = int(d.period[0])
    lines.append(f"- at the model's own f_av = {m.f_av:g} the Poincaré points from rest look "
                 + (f"period {per}" if per else "not periodic")
                 + f" over the record, with lambda1 = {d.lyapunov[0, 0]:+.5f}; clearances: {d.motion[0]}.")
    orb = R.get("orbit")
    if orb is not None and orb.converged:
        mu = np.abs(orb.multipliers)
        k = int(np.argmax(mu))
        ang = abs(float(np.angle(orb.multipliers[k])))
        lines.append(f"  Newton from the last of those points converges to a period-1 orbit "
                     f"({'stable' if orb.stable else 'unstable'}; largest |mu| = {mu[k]:.6f}, "
                     f"log|mu| / T = {np.log(mu[k]) / m.period:+.5f}, angle {ang:.4f} rad = "
                     f"2 pi / {2 * np.pi / ang:.3f}): "
                     + ("the trajectory is spiralling onto this orbit, and its slow rotation is "
                        "what the period detection reads as a longer period." if orb.stable and per != 1
                        else "the attractor."))
    lines.append("")
    b = R["branch"]
    if b is None:
        lines.append("Continued period-1 branch: not computed -- the continuation does not take "
                     f"this model in this version ({R['why']}).")
    else:
        stable = sum(bool(p.stable) for p in b.branch)
        vals = [float(p.value) for p in b.branch]
        ev = ", ".join(f"{e.type} at f_av = {e.value:.6f}" for e in b.events) or "none"
        lines.append(f"Continued period-1 branch (from f_av = {CONTINUE_FROM} towards {FAV[0]}, drawn "
                     f"over the diagram, solid where stable): {len(b.branch)} points over f_av in "
                     f"[{min(vals):.4f}, {max(vals):.4f}], {stable} stable; status {b.status}; "
                     f"events: {ev}.")
    lines.append("")
    mp = R["map"]
    sm = mp.summary()
    top = sorted(sm.get("motions", {}).items(), key=lambda kv: -kv[1])
    lines.append(f"Two-parameter map f_av x omega ({mp.values.size} x {mp.values2.size} cells, "
                 f"{S.map_transient} + {S.map_periods} periods from rest; figure "
                 "`figures/bearing_map2d.png`): periods (period: cells) "
                 + ", ".join(f"{k}: {v}" for k, v in sm["periods_detected"].items())
                 + f"; lambda1 > 0 in {sm['chaotic_cells']} cells; {len(top)} combinations of the "
                 "clearances' classes, the most frequent: "
                 + "; ".join(f"{k} ({v} cells)" for k, v in top[:3]) + ".")
    return "\n".join(x for x in lines) + "\n"
