"""The figure of a two-parameter curve (:mod:`gearsym.numeric.maps.curves`): Q against P."""

from __future__ import annotations

import numpy as np

from .style import COLORS, figure, fit_title, label, param_text, savefig

#: Curve kind -> the legend's name.
KIND_NAMES = {"pd": "period doubling", "fold": "fold", "grazing": "grazing"}


def plot_curve(result, path, pdf: bool = False):
    """The curve in the (P, Q) plane (stable orbits solid, unstable dashed), its start and end
    marked and its codimension-two points labelled by type; axis labels are the model's symbols
    of P and Q.  Returns the written paths.

    >>> # plot_curve(continue_curve(GearParams(), "pd", "omega", 0.61, 0.67, "f_av", (0.1, 0.07)), "pd.png")
    """
    P, Q = result.param, result.param2
    model = result.base
    fig, ax = figure()
    x, y = result.values(P), result.values(Q)
    stable = np.array([p.stable for p in result.points])
    name = f"{KIND_NAMES.get(result.kind, result.kind)}, period {result.period}"
    drawn = False
    i = 0
    while i < len(x):  # runs of equal stability
        j = i
        while j + 1 < len(x) and stable[j + 1] == stable[i]:
            j += 1
        seg = slice(max(i - 1, 0), j + 1)
        ax.plot(x[seg], y[seg], "-" if stable[i] else "--", color=COLORS[0],
                label=None if drawn else name)
        drawn = True
        i = j + 1
    ax.plot([x[0]], [y[0]], "o", color="k", ms=4, label="start")
    seen = set()
    for c in result.codim2:
        t = c["type"]
        ax.plot([c["params"][P]], [c["params"][Q]], "s", mfc="none", color="C3", ms=7,
                label=None if t in seen else t)
        seen.add(t)
    ax.set_xlabel(label(P, model))
    ax.set_ylabel(label(Q, model))
    ax.legend(fontsize=8)
    if model is not None:
        fit_title(fig, param_text(model, skip=(P, Q)), ax=ax)
    return savefig(fig, path, pdf=pdf)
