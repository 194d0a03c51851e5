"""A frequency response in physical units: the axes and the JSON block of ``gearsym response``
with a ``[gear]`` section (pinion rpm, DTE in micrometre, mesh force in newton), from the
:class:`~gearsym.model.units.PhysicalGear` scales."""

from __future__ import annotations

import numpy as np


def physical_axes(gear, param: str):
    """(xmap, xlabel, ymap per measure, ylabel per measure) of a PhysicalGear."""
    if param == "omega":
        xmap, xlabel = gear.pinion_rpm, "pinion speed (rpm)"
    else:
        xmap, xlabel = (lambda x: np.asarray(x, float)), param
    ymaps = {"u_p2p": (gear.dte_um, "DTE peak-to-peak (µm)"), "u_rms": (gear.dte_um, "DTE RMS (µm)"),
             "u_rms_ac": (gear.dte_um, "DTE RMS about the mean (µm)"), "u_mean": (gear.dte_um, "mean DTE (µm)"),
             "u_min": (gear.dte_um, "DTE min (µm)"), "u_max": (gear.dte_um, "DTE max (µm)"),
             "force_max": (gear.force_n, "max mesh force (N)"), "force_min": (gear.force_n, "min mesh force (N)"),
             "force_rms": (gear.force_n, "RMS mesh force (N)"), "force_mean": (gear.force_n, "mean mesh force (N)")}
    return xmap, xlabel, ymaps


def physical_block(result, gear) -> dict:
    """The JSON block in physical units: abscissa, DTE in µm, forces in N per branch."""
    xmap, xlabel, ymaps = physical_axes(gear, result.param)
    out = {"abscissa": xlabel, "branches": []}
    for br in result.branches:
        d = {"kind": br.kind, "values": [float(v) for v in xmap(np.asarray(br.values, float))]}
        for name, (fn, label) in ymaps.items():
            d[label] = [float(v) for v in fn(np.asarray(br.series(name), float))]
        out["branches"].append(d)
    out["scales"] = {"half_backlash_m": gear.b, "mean_stiffness_N_per_m": gear.k0,
                     "natural_frequency_rad_per_s": gear.omega_0, "effective_mass_kg": gear.m_e}
    return out


def physical_plot_options(gear, param: str) -> dict:
    """The keywords of :func:`gearsym.plotting.response.plot_response` that draw the response
    along ``param`` in physical units (``--units physical``): the abscissa's map (and its label
    for omega, pinion rpm) and every measure's map and label."""
    xmap, xlabel, ymaps = physical_axes(gear, param)
    return dict(xmap=xmap, xlabel=xlabel if param == "omega" else None, ymaps=ymaps)
