"""Figures of the frequency response and of the regime chart.

* :func:`plot_response` -- a measure (default the peak-to-peak DTE) against the parameter: up and
  down sweeps as markers, continued branches as lines (stable solid, unstable dashed), folds,
  period doublings and grazings marked; the dynamic factor beneath;
* :func:`plot_regimes` -- the motion class per cell of a two-parameter chart with the continued
  grazing and period-doubling loci drawn over it.
"""

from __future__ import annotations

import numpy as np

from .style import COLORS, figure, param_text, savefig

_EVENT_STYLE = {"fold": ("s", "fold"), "period-doubling": ("o", "PD"), "grazing": ("^", "grazing"),
                "neimark-sacker": ("D", "NS")}
_SWEEP_STYLE = {"up": (COLORS[1], "^", "up sweep"), "down": (COLORS[0], "v", "down sweep"),
                "independent": (COLORS[6], ".", "from (0, 0)")}


def _split_runs(values, series, stable):
    """Consecutive runs of equal stability (sharing their end points) for line styles."""
    runs, start = [], 0
    for i in range(1, len(values) + 1):
        if i == len(values) or stable[i] != stable[start]:
            runs.append((values[start:i + 1], series[start:i + 1], stable[start]))
            start = i
    return runs


def plot_response(result, path, measure: str = "u_p2p", xmap=None, ymap=None, xlabel=None,
                  ylabel=None, pdf: bool = False):
    """Draw the response ``result`` (:class:`~gearsym.numeric.sweeps.response.ResponseResult`) to ``path``.

    ``xmap``/``ymap`` map dimensionless values to physical ones (with their labels), e.g. omega to
    pinion rpm and u to DTE in micrometre.

    >>> # plot_response(frequency_response(GearParams(), "omega", grid, continued=True), "fr.png")
    """
    xmap = xmap or (lambda x: np.asarray(x, float))
    ymap = ymap or (lambda y: np.asarray(y, float))
    fig, (ax, bx) = figure(2, 1, size=(7.0, 6.2), sharex=True, height_ratios=(3, 2))
    for br in result.branches:
        v = xmap(np.asarray(br.values, float))
        y = ymap(np.asarray(br.series(measure), float))
        df = np.asarray(br.series("dynamic_factor"), float)
        if br.kind == "continued":
            first = {True: True, False: True}
            for xs, ys, st in _split_runs(v, y, br.stable):
                ax.plot(xs, ys, "-" if st else "--", color="k", lw=1.1,
                        label=("continued, stable" if st else "continued, unstable") if first[st] else None)
                first[st] = False
            for xs, ys, st in _split_runs(v, df, br.stable):
                bx.plot(xs, ys, "-" if st else "--", color="k", lw=1.0)
        else:
            c, m, lab = _SWEEP_STYLE[br.kind]
            ax.plot(v, y, m, color=c, ms=3.0, alpha=0.75, label=lab, mfc="none" if br.kind == "down" else c)
            bx.plot(v, df, m, color=c, ms=2.5, alpha=0.75, mfc="none" if br.kind == "down" else c)
    cont = [b for b in result.branches if b.kind == "continued"]
    seen = set()
    for e in result.events:
        if e["type"] not in _EVENT_STYLE or not cont:
            continue
        if e.get(measure) is None:
            continue
        mk, lab = _EVENT_STYLE[e["type"]]
        ax.plot(xmap(np.array([e["value"]])), ymap(np.array([e[measure]])), mk, color=COLORS[2], ms=6,
                mfc="none", mew=1.4, label=lab if lab not in seen else None)
        seen.add(lab)
    for e in result.jumps():
        ax.axvspan(*xmap(np.asarray(e["bracket"], float)), color=COLORS[4], alpha=0.25, lw=0)
    ax.set_ylabel(ylabel or measure)
    bx.set_ylabel("dynamic factor")
    bx.set_xlabel(xlabel or result.param)
    ax.legend(loc="best", ncol=2)
    ax.set_title(f"frequency response: {param_text(result.base, skip=(result.param,))}", fontsize=9)
    return savefig(fig, path, pdf)


#: Colours of the motion classes on the regime chart.
MOTION_COLORS = {"no-impact": "#cfe3f5", "single-sided": "#f5d9a6", "double-sided": "#e59a8f",
                 "chaotic": "#6a3d7a", "other": "#dddddd"}


def plot_regimes(chart, path, pdf: bool = False):
    """Draw a regime chart (:class:`~gearsym.numeric.sweeps.regimes.RegimeChart`): cell colours by motion
    class, the continued grazing (solid) and period-doubling (dashed) loci over them.

    >>> # plot_regimes(regime_chart(GearParams(), "omega", ..., "f_av", ...), "chart.png")
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    names = list(MOTION_COLORS)
    fig, ax = figure(1, 1, size=(7.0, 5.0))
    code = np.vectorize(lambda m: names.index(m) if m in names else names.index("other"))(chart.regime)
    x, y = chart.values1, chart.values2
    ax.pcolormesh(x, y, code.T, cmap=ListedColormap([MOTION_COLORS[n] for n in names]),
                  vmin=-0.5, vmax=len(names) - 0.5, shading="nearest")
    styles = {"grazing": ("-", COLORS[0]), "period-doubling": ("--", COLORS[1]), "fold": (":", "k")}
    for kind, (ls, col) in styles.items():
        pts = [(e["value"], e["value2"]) for e in chart.events if e["type"] == kind]
        if pts:
            p = np.array(pts)
            ax.plot(p[:, 0], p[:, 1], "o", ms=2.5, color=col)
            for curve in chart.curves(kind):
                ax.plot(curve[:, 0], curve[:, 1], ls, color=col, lw=1.2)
    handles = [Patch(color=MOTION_COLORS[n], label=n) for n in names if np.any(chart.regime == n)]
    from matplotlib.lines import Line2D

    handles += [Line2D([], [], ls=ls, color=col, label=f"{kind} (continued)")
                for kind, (ls, col) in styles.items() if any(e["type"] == kind for e in chart.events)]
    ax.legend(handles=handles, loc="upper left", fontsize=7.5, framealpha=0.85)
    ax.set_xlabel(chart.param)
    ax.set_ylabel(chart.param2)
    ax.set_title(f"regimes: {param_text(chart.base, skip=(chart.param, chart.param2))}", fontsize=9)
    return savefig(fig, path, pdf)
