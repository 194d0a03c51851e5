"""The frequency-response section of ``gearsym reproduce`` (beyond the paper).

Three computations on the paper's model, each a figure, and REPORT.md sentences whose numbers are
formatted from them:

* the primary resonance at a light excitation (f_e = 0.05): up/down sweeps over the continued
  period-1 branch, the jump frequencies of the sweeps, the located folds, the hysteresis band;
* the range around omega = 2 at the paper's f_e = 0.25 (the subharmonic resonance: the
  period-1 orbit doubles);
* a regime chart (omega x f_av) with the continued grazing, period-doubling and fold loci.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..params import GearParams


@dataclass(frozen=True)
class ResponseSettings:
    """Grid sizes of the section (quick / full)."""

    primary_num: int
    sub_num: int
    chart: tuple
    loci: int
    record: int


QUICK = ResponseSettings(41, 31, (9, 5), 2, 8)
FULL = ResponseSettings(161, 121, (41, 21), 6, 32)
PRIMARY = {"f_e": 0.05, "range": (0.5, 0.9)}
SUBHARMONIC = {"range": (1.6, 2.2)}
CHART = {"f_e": 0.05, "omega": (0.5, 0.9), "f_av": (0.05, 0.15)}


def compute(quick: bool) -> dict:
    """Run the three computations (module docstring)."""
    from ..numeric.sweeps.regimes import regime_chart
    from ..numeric.sweeps.response import frequency_response

    S = QUICK if quick else FULL
    prim = frequency_response(GearParams(f_e=PRIMARY["f_e"]), "omega",
                              np.linspace(*PRIMARY["range"], S.primary_num), sweep="both",
                              continued=True, record=S.record, step=0.02)
    sub = frequency_response(GearParams(), "omega", np.linspace(*SUBHARMONIC["range"], S.sub_num),
                             sweep="both", continued=True, record=S.record, step=0.02)
    chart = regime_chart(GearParams(f_e=CHART["f_e"]), "omega", np.linspace(*CHART["omega"], S.chart[0]),
                         "f_av", np.linspace(*CHART["f_av"], S.chart[1]), periods=100, transient=200,
                         loci=S.loci)
    return {"primary": prim, "sub": sub, "chart": chart, "settings": S}


def figures(R: dict, figdir) -> list:
    """Write the three figures; returns their paths."""
    from ..plotting.response import plot_regimes, plot_response

    out = []
    out += plot_response(R["primary"], figdir / "response_primary.png", pdf=True)
    out += plot_response(R["sub"], figdir / "response_subharmonic.png", pdf=True)
    out += plot_regimes(R["chart"], figdir / "regimes.png", pdf=True)
    return out


def _fmt_list(vals) -> str:
    return ", ".join(f"{v:.4f}" for v in vals) if vals else "none"


def section(R: dict) -> str:
    """The REPORT.md section, every number from ``R``."""
    prim, sub, chart = R["primary"], R["sub"], R["chart"]
    folds = sorted(e["value"] for e in prim.folds())
    lines = ["", "## Frequency response (beyond the paper)", ""]
    lines.append(f"Primary resonance, f_e = {PRIMARY['f_e']}, omega in [{PRIMARY['range'][0]}, "
                 f"{PRIMARY['range'][1]}] ({len(prim.branches[0].values)} values per sweep; "
                 "figure `figures/response_primary.png`): the continued period-1 branch has folds at "
                 f"omega = {_fmt_list(folds)}.")
    for e in prim.jumps():
        lo, hi = sorted(e["bracket"])
        inside = [f for f in folds if lo <= f <= hi]
        lines.append(f"- The {e['sweep']} sweep jumps between omega = {lo:.4f} and {hi:.4f} (u_p2p "
                     f"{e['from']:.4f} -> {e['to']:.4f}); "
                     + (f"the fold at {inside[0]:.6f} lies in that interval." if inside
                        else "no continued fold lies in that interval."))
    if len(folds) >= 2:
        lines.append(f"- Width of the hysteresis band (between the outermost folds): "
                     f"{folds[-1] - folds[0]:.4f} in omega.")
    unstable = sum(not s for s in prim.branches[-1].stable)
    lines.append(f"- {unstable} of {len(prim.branches[-1].values)} continued points are unstable "
                 "(dashed in the figure).")
    pds = sorted(e["value"] for e in sub.events if e["type"] == "period-doubling")
    gr = sorted(e["value"] for e in sub.events if e["type"] == "grazing")
    lines.append("")
    lines.append(f"Around omega = 2 at the paper's f_e = 0.25 (figure `figures/response_subharmonic.png`): "
                 f"period doublings of the period-1 branch at omega = {_fmt_list(pds)}, grazings at "
                 f"{_fmt_list(gr)}; sweep jumps at "
                 + (", ".join(f"{e['sweep']} [{min(e['bracket']):.4f}, {max(e['bracket']):.4f}]"
                              for e in sub.jumps()) or "none") + ".")
    counts = chart.to_dict()["regime_counts"]
    lines.append("")
    lines.append(f"Regime chart omega x f_av at f_e = {CHART['f_e']} ({chart.values1.size} x "
                 f"{chart.values2.size} cells; figure `figures/regimes.png`): "
                 + ", ".join(f"{k} {v}" for k, v in counts.items())
                 + f"; {len(chart.events)} boundary points located by continuation on {R['settings'].loci} "
                 "rows of f_av.")
    return "\n".join(lines) + "\n"
