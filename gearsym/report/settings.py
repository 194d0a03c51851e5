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
