"""The figure of a two-parameter curve (:mod:`gearsym.numeric.maps.curves`): Q against P."""

from __future__ import annotations

import numpy as np

from ..labels import codim2_label
from .style import COLORS, figure, fit_title, label, param_text, savefig

#: Curve kind -> the legend's name.
KIND_NAMES = {"pd": "period doubling", "fold": "fold", "ns": "Neimark-Sacker", "grazing": "grazing"}


def plot_curve(result, path, pdf: bool = False, over=None):
    """The curve in the (P, Q) plane (stable orbits solid, unstable dashed), its start and end
    marked and its codimension-two points labelled by type; axis labels are the model's symbols
    of P and Q.  ``over``: a saved map's period grid (``{"param", "values", "param2", "values2",
    "period"}``, either order of the two parameters) drawn beneath, its periods in the legend
    ("no period found" for period 0).  Returns the written paths.

    >>> # plot_curve(continue_curve(GearParams(), "pd", "omega", 0.61, 0.67, "f_av", (0.1, 0.07)), "pd.png")
    """
    P, Q = result.param, result.param2
    model = result.base
    fig, ax = figure()
    patches = _draw_over(ax, over, P) if over is not None else []
    x, y = result.values(P), result.values(Q)
    stable = np.array([p.stable for p in result.points])
    name = f"{KIND_NAMES.get(result.kind, result.kind)}, period {result.period}"
    first = result.points[0] if result.points else None
    if first is not None and first.element is not None:  # a grazing curve: the boundary it follows
        name = f"{KIND_NAMES.get(result.kind, result.kind)} of {first.element}:{first.side}, period {result.period}"
    _draw_runs(ax, x, y, stable, COLORS[0], name)
    ax.plot([x[0]], [y[0]], "o", color="k", ms=4, label="start")
    seen = set()
    for c in result.codim2:
        t = codim2_label(c)
        ax.plot([c["params"][P]], [c["params"][Q]], "s", mfc="none", color="C3", ms=7,
                label=None if t in seen else t)
        seen.add(t)
    return _finish(fig, ax, model, P, Q, patches, path, pdf, fontsize=8)


def _draw_runs(ax, x, y, stable, color, name) -> None:
    """The curve as runs of equal stability (stable solid, unstable dashed), labelled once."""
    i = 0
    while i < len(x):
        j = i
        while j + 1 < len(x) and stable[j + 1] == stable[i]:
            j += 1
        seg = slice(max(i - 1, 0), j + 1)
        ax.plot(x[seg], y[seg], "-" if stable[i] else "--", color=color, label=name)
        name = None
        i = j + 1


def plot_stability_chart(curves, path, over=None, pdf: bool = False):
    """Several curves in one (P, Q) plane: ``curves`` is a list of (label, [CurveResult, ...]),
    the pieces of one curve drawn in one colour (stable solid, unstable dashed), every
    codimension-two point marked and labelled by type, ``over`` (as in :func:`plot_curve`)
    beneath.  Axis labels are the model's symbols of P and Q.  Returns the written paths."""
    first = next(r for _, pieces in curves for r in pieces)
    P, Q = first.param, first.param2
    model = first.base
    fig, ax = figure()
    patches = _draw_over(ax, over, P) if over is not None else []
    marks = ("s", "D", "^", "v", "P", "X")
    types: dict[str, str] = {}
    for k, (name, pieces) in enumerate(curves):
        color = COLORS[k % len(COLORS)]
        drawn = False
        for r in pieces:
            if not r.points:
                continue
            x, y = r.values(P), r.values(Q)
            stable = np.array([p.stable for p in r.points])
            _draw_runs(ax, x, y, stable, color, None if drawn else name)
            drawn = True
            for c in r.codim2:
                t = codim2_label(c)
                new = t not in types
                types.setdefault(t, marks[len(types) % len(marks)])
                ax.plot([c["params"][P]], [c["params"][Q]], types[t], mfc="none", color="k", ms=7,
                        label=t if new else None)
    return _finish(fig, ax, model, P, Q, patches, path, pdf, fontsize=7)


def _finish(fig, ax, model, P, Q, patches, path, pdf, fontsize) -> list:
    """The (P, Q) figure's tail: axis labels from the model's symbols, the legend (the drawn
    handles, then the map's period patches), the title of the other parameters; saves it and
    returns the written paths."""
    ax.set_xlabel(label(P, model))
    ax.set_ylabel(label(Q, model))
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=handles + patches, fontsize=fontsize)
    if model is not None:
        fit_title(fig, param_text(model, skip=(P, Q)), ax=ax)
    return savefig(fig, path, pdf=pdf)


def _draw_over(ax, over, P) -> list:
    """The period grid as coloured cells, one colour per period present; returns their legend patches."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    per = np.asarray(over["period"])
    xs, ys = np.asarray(over["values"], float), np.asarray(over["values2"], float)
    if over["param"] != P:  # rows are Q: put P on x
        xs, ys, per = ys, xs, per.T
    kinds = sorted(set(int(v) for v in per.ravel()))
    idx = np.vectorize({k: i for i, k in enumerate(kinds)}.get)(per)
    cmap = ListedColormap([f"C{(i + 4) % 10}" for i in range(len(kinds))])
    ax.pcolormesh(xs, ys, idx.T, cmap=cmap, vmin=-0.5, vmax=len(kinds) - 0.5, alpha=0.35,
                  shading="nearest", zorder=0)
    return [Patch(color=cmap(i), alpha=0.35, label=f"map: period {k}" if k else "map: no period found")
            for i, k in enumerate(kinds)]
