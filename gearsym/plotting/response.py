"""Figures of the frequency response and of the regime chart.

* :func:`plot_response` -- a measure (default the peak-to-peak DTE) against the parameter: up and
  down sweeps as markers, continued branches as lines (stable solid, unstable dashed), folds,
  period doublings and grazings marked; the dynamic factor beneath;
* :func:`plot_regimes` -- the motion class per cell of a two-parameter chart with the continued
  grazing and period-doubling loci drawn over it.
"""

from __future__ import annotations

import numpy as np

from .style import COLORS, figure, fit_title, label, param_text, savefig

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


def plot_response(result, path, measures=("u_p2p", "dynamic_factor"), xmap=None, ymaps=None,
                  xlabel=None, pdf: bool = False):
    """Draw the response ``result`` (:class:`~gearsym.numeric.sweeps.response.ResponseResult`) to ``path``.

    One panel per name in ``measures`` (each one of
    :data:`~gearsym.numeric.sweeps.response.MEASURES`), in that order, sharing the abscissa:
    sweeps as markers, continued branches as lines (stable solid, unstable dashed), the
    continued branch's events marked and the sweeps' jumps shaded in every panel.
    ``xmap`` maps dimensionless abscissae to physical ones (labelled ``xlabel``), ``ymaps`` a
    measure's name to (map, label) of its physical values, e.g. omega to pinion rpm and u to
    DTE in micrometre.  Labels otherwise come from :func:`gearsym.plotting.style.label`.

    >>> # plot_response(frequency_response(GearParams(), "omega", grid, continued=True), "fr.png")
    """
    from ..numeric.sweeps.response import MEASURES

    measures = [measures] if isinstance(measures, str) else list(measures)
    for m in measures:
        if m not in MEASURES:
            from ..errors import InputError

            raise InputError(f"measure {m!r} is unknown; allowed: {', '.join(MEASURES)}")
    xmap = xmap or (lambda x: np.asarray(x, float))
    ymaps = ymaps or {}
    ident = (lambda y: np.asarray(y, float), None)
    k = len(measures)
    if k == 1:
        fig, ax = figure(1, 1, size=(7.0, 4.2))
        axes = [ax]
    else:
        fig, axes = figure(k, 1, size=(7.0, 6.2 + 2.2 * (k - 2)), sharex=True,
                           height_ratios=(3,) + (2,) * (k - 1))
        axes = list(axes)
    cont = [b for b in result.branches if b.kind == "continued"]
    for ax, measure in zip(axes, measures):
        ymap = ymaps.get(measure, ident)[0] or ident[0]
        top = ax is axes[0]
        for br in result.branches:
            v = xmap(np.asarray(br.values, float))
            y = ymap(np.asarray(br.series(measure), float))
            if br.kind == "continued":
                first = {True: True, False: True}
                for xs, ys, st in _split_runs(v, y, br.stable):
                    lab = ("continued, stable" if st else "continued, unstable") if first[st] and top else None
                    ax.plot(xs, ys, "-" if st else "--", color="k", lw=1.1 if top else 1.0, label=lab)
                    first[st] = False
            else:
                c, m, lab = _SWEEP_STYLE[br.kind]
                ax.plot(v, y, m, color=c, ms=3.0 if top else 2.5, alpha=0.75, label=lab if top else None,
                        mfc="none" if br.kind == "down" else c)
        seen = set()
        for e in result.events:
            if e["type"] not in _EVENT_STYLE or not cont or e.get(measure) is None:
                continue
            mk, lab = _EVENT_STYLE[e["type"]]
            ax.plot(xmap(np.array([e["value"]])), ymap(np.array([e[measure]])), mk, color=COLORS[2],
                    ms=6, mfc="none", mew=1.4, label=lab if lab not in seen and top else None)
            seen.add(lab)
        for e in result.jumps():
            ax.axvspan(*xmap(np.asarray(e["bracket"], float)), color=COLORS[4], alpha=0.25, lw=0)
        ax.set_ylabel(ymaps.get(measure, ident)[1] or label(measure, result.base))
    axes[-1].set_xlabel(xlabel or label(result.param, result.base))
    axes[0].legend(loc="best", ncol=2)
    fit_title(fig, f"frequency response: {param_text(result.base, skip=(result.param,))}", ax=axes[0],
              fontsize=9)
    return savefig(fig, path, pdf)


#: Colours of the motion classes on the regime chart.
MOTION_COLORS = {"no-impact": "#cfe3f5", "single-sided": "#f5d9a6", "double-sided": "#e59a8f",
                 "chaotic": "#6a3d7a", "other": "#dddddd"}


#: Colours of the classes of a model of several elements ("mesh no-impact, bearing_p back-side,
#: ..."), one per class that occurs, in sorted order (light: the loci stay visible over them).
ELEMENT_CLASS_COLORS = ("#cfe3f5", "#f5d9a6", "#b2df8a", "#fb9a99", "#a6cee3", "#fdbf6f",
                        "#e3c6f0", "#ffff99", "#c7eae5", "#f6c6d8")


def _regime_colors(regime) -> tuple[list, list]:
    """The classes that occur on a chart and their colours: the one-coordinate classes and
    ``chaotic`` by :data:`MOTION_COLORS`, every class of a model of several elements its own
    colour of :data:`ELEMENT_CLASS_COLORS` (cycled); the known names first, then the rest sorted.

    >>> _regime_colors(np.array([["chaotic", "mesh no-impact, stop no-contact"]]))
    (['chaotic', 'mesh no-impact, stop no-contact'], ['#6a3d7a', '#cfe3f5'])
    """
    present = {str(r) for r in np.ravel(regime)}
    known = [n for n in MOTION_COLORS if n in present]
    rest = sorted(present - set(known))
    colors = [MOTION_COLORS[n] for n in known]
    colors += [ELEMENT_CLASS_COLORS[i % len(ELEMENT_CLASS_COLORS)] for i in range(len(rest))]
    return known + rest, colors


def _class_labels(names) -> tuple[list, str]:
    """Legend labels of the classes ``names``: of the classes of a model of several elements
    ("mesh no-impact, bearing_p back-side, ..."), when two or more occur, the element classes
    they all share are left out of each label and returned as one text (the legend's title).

    >>> _class_labels(["chaotic", "mesh no-impact, stop back-side", "mesh single-sided, stop back-side"])
    (['chaotic', 'mesh no-impact', 'mesh single-sided'], 'stop back-side')
    """
    nd = [n for n in names if ", " in n]
    if len(nd) < 2:
        return list(names), ""
    parts = [n.split(", ") for n in nd]
    shared = [x for x in parts[0] if all(x in q for q in parts[1:])]
    out = [", ".join(x for x in n.split(", ") if x not in shared) if ", " in n else n for n in names]
    return out, ", ".join(shared)


def plot_regimes(chart, path, pdf: bool = False):
    """Draw a regime chart (:class:`~gearsym.numeric.sweeps.regimes.RegimeChart`) in three panels:
    the motion class per cell with the continued loci over it, the detected period per cell and
    lambda1 per cell.

    Every class that occurs has its own colour and legend entry (a model of several elements:
    each combination of its elements' classes, :func:`_regime_colors`).  A locus (grazing solid,
    period doubling dashed, fold dotted) is drawn as its located points,
    joined where the chart chains points of consecutive rows into a curve
    (:meth:`~gearsym.numeric.sweeps.regimes.RegimeChart.curves`); its legend entry shows exactly
    that (a marker, and a line only when a curve is drawn) and counts both.  The legend sits
    beneath the axes, where it covers no cell.

    >>> # plot_regimes(regime_chart(GearParams(), "omega", ..., "f_av", ...), "chart.png")
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    from .sweep import _edges, lyapunov_panel, period_panel

    names, colors = _regime_colors(chart.regime)
    fig, (ax, a2, a3) = figure(1, 3, size=(16.5, 5.4))
    v1, v2 = np.asarray(chart.values1, float), np.asarray(chart.values2, float)
    o1, o2 = np.argsort(v1, kind="stable"), np.argsort(v2, kind="stable")
    X, Y = _edges(v1[o1]), _edges(v2[o2])
    code = np.vectorize(names.index)(chart.regime)
    ax.pcolormesh(X, Y, code[np.ix_(o1, o2)].T, cmap=ListedColormap(colors),
                  vmin=-0.5, vmax=len(names) - 0.5, rasterized=True)
    from ..numeric.sweeps.regimes import CHAOS_THRESHOLD

    ax.set_title(f"motion class (chaotic: $\\lambda_1 > {CHAOS_THRESHOLD:g}$) and continued loci")
    short, common = _class_labels(names)
    handles = [Patch(color=c, label=n) for n, c in zip(short, colors)]
    styles = {"grazing": ("-", COLORS[0]), "period-doubling": ("--", COLORS[1]), "fold": (":", "k")}
    for kind, (ls, col) in styles.items():
        pts = [(e["value"], e["value2"]) for e in chart.events if e["type"] == kind]
        if not pts:
            continue
        p = np.array(pts)
        ax.plot(p[:, 0], p[:, 1], "o", ms=2.5, color=col, zorder=4,  # over a --curves curve
                gid=f"locus points: {kind}")
        curves = chart.curves(kind)
        for curve in curves:
            ax.plot(curve[:, 0], curve[:, 1], ls, color=col, lw=1.2, gid=f"locus curve: {kind}")
        what = f"{kind} (continued): {len(pts)} point{'s' if len(pts) != 1 else ''}"
        if curves:
            what += f" on {len(curves)} curve{'s' if len(curves) != 1 else ''}"
        handles.append(Line2D([], [], ls=ls if curves else "none", marker="o", ms=2.5, color=col,
                              lw=1.2, label=what))
    handles += _two_param_curves(ax, chart)
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.14), fontsize=7.5,
              ncol=1 if max(len(h.get_label()) for h in handles) > 40 else 2, frameon=False,
              title=f"every non-chaotic class: {common}" if common else None, title_fontsize=7.5)
    period_panel(fig, a2, X, Y, np.asarray(chart.period)[np.ix_(o1, o2)])
    _two_param_curves(a2, chart)  # the same curves over the period cells (their legend is the first panel's)
    lyapunov_panel(fig, a3, X, Y, np.asarray(chart.lyapunov, float)[np.ix_(o1, o2)])
    for a in (ax, a2, a3):
        a.set_xlabel(label(chart.param, chart.base))
        a.set_ylabel(label(chart.param2, chart.base))
        a.grid(False)
    fit_title(fig, f"regimes: {param_text(chart.base, skip=(chart.param, chart.param2))}", fontsize=10)
    return savefig(fig, path, pdf)


def _two_param_curves(ax, chart) -> list:
    """Draw the chart's two-parameter curves (``--curves``) on ``ax`` -- x the chart's param, y its
    param2 -- and their codimension-two points, marked and labelled by type; returns the legend
    handles, one per kind drawn (a grazing curve's naming its boundary, element:side) and one per
    codimension-two type marked."""
    from matplotlib.lines import Line2D

    from .curves import KIND_NAMES

    handles: list = []
    kinds_drawn: dict = {}
    marks: dict = {}
    for c in chart.two_param or []:
        if not c.points:
            continue
        col = f"C{(list(KIND_NAMES).index(c.kind) + 5) % 10}" if c.kind in KIND_NAMES else "C9"
        ax.plot(c.values(chart.param), c.values(chart.param2), "-", color=col, lw=2.0, alpha=0.9,
                gid=f"curve: {c.kind}")
        where = sorted({f"{q.element}:{q.side}" for q in c.points if q.element is not None})
        kinds_drawn.setdefault((c.kind, c.period, col, ", ".join(where)), []).append(c.status)
        for x in c.codim2:
            ax.plot([x["params"][chart.param]], [x["params"][chart.param2]], "s", mfc="none", color="C3", ms=7)
            ax.annotate(x["type"], (x["params"][chart.param], x["params"][chart.param2]), fontsize=7,
                        xytext=(4, 4), textcoords="offset points", color="C3")
            marks[x["type"]] = True
    for (kind, period, col, where), st in kinds_drawn.items():
        of = f" of {where}" if where else ""  # a grazing curve's boundary (element:side)
        handles.append(Line2D([], [], color=col, lw=2.0, label=f"{KIND_NAMES.get(kind, kind)} curve{of}, period "
                              f"{period}: {len(st)} ({', '.join(sorted(set(st)))})"))
    for t in marks:
        handles.append(Line2D([], [], ls="none", marker="s", mfc="none", color="C3", ms=7,
                              label=f"codimension two: {t}"))
    return handles
