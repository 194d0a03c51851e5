"""Figures of sweeps: bifurcation diagrams (with Lyapunov exponents) and 2-D heat maps.

Both take result objects of :mod:`gearsym.numeric.sweeps.sweep` and save through
:func:`gearsym.plotting.style.savefig` (atomic, deterministic bytes).
"""

from __future__ import annotations

import numpy as np

from .style import COLORS, LABEL_U, LABEL_V, draw_u_boundaries, figure, fit_title, label, param_text, savefig


#: Colours of the motion classes in the per-element strips and the n-D motion maps.
MOTION_COLORS = {"no-impact": "#1f4e9a", "single-sided": "#2e8b57", "double-sided": "#c0392b",
                 "no-contact": "#d68910", "back-side": "#8e44ad", "none": "#dddddd"}


def _label(name: str, model=None) -> str:
    """The axis label of a parameter or state component (:func:`gearsym.plotting.style.label`)."""
    return label(name, model)


def _model_of(meta: dict, model=None):
    """The model a result was computed for: ``model`` when given, else the paper's model when the
    metadata's parameters are the paper's (None when they are a model's of its own)."""
    from ..params import PARAM_NAMES, GearParams

    if model is not None:
        return model
    values = (meta or {}).get("parameters")
    if values and set(values) == set(PARAM_NAMES):
        return GearParams(**values)
    return None


def _at(model, meta: dict):
    """``model`` at the parameter values of a result's metadata (those it has)."""
    from ..model.convert import as_model

    m = as_model(model)
    values = {k: v for k, v in ((meta or {}).get("parameters") or {}).items() if k in m.parameters}
    return m.with_(**values) if values else m


def _fixed(meta: dict, *swept: str, model=None) -> str:
    """The parameters held fixed in a sweep, for its title (empty when the metadata lack them),
    typeset like every other figure's parameter line."""
    values = (meta or {}).get("parameters")
    if not values:
        return ""
    m = _model_of(meta, model)
    if m is not None:
        from ..model.convert import as_model

        return param_text(_at(m, meta), skip=swept)
    parts = [f"${_label(k)[1:-1]}={v:g}$" for k, v in values.items() if k not in swept]
    return ", ".join(parts)


def _edges(v) -> np.ndarray:
    """Cell edges around sorted centres ``v`` (for pcolormesh)."""
    v = np.asarray(v, dtype=float)
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5]) if v[0] == 0 else np.array([v[0] * 0.995, v[0] * 1.005])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def _element_strips(ax, sweep, dirs) -> None:
    """One strip per clearance element (and direction): the element's motion class per value."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    classes = list(MOTION_COLORS)
    cmap = ListedColormap([MOTION_COLORS[c] for c in classes])
    norm = BoundaryNorm(np.arange(len(classes) + 1) - 0.5, len(classes))
    labels, row = [], 0
    for k, e in enumerate(sweep.elements):
        for d in dirs:
            sel = sweep.direction == d
            vals = sweep.values[sel]
            o = np.argsort(vals, kind="stable")
            idx = np.array([classes.index(str(c)) for c in sweep.element_motion[sel, k][o]])
            ax.pcolormesh(_edges(vals[o]), [row - 0.45, row + 0.45], idx[None, :], cmap=cmap,
                          norm=norm, rasterized=True)
            labels.append(str(e) if d == "independent" else f"{e} ({d})")
            row += 1
    ax.set_yticks(range(row))
    ax.set_yticklabels(labels)
    ax.set_ylim(row - 0.5, -0.5)
    ax.grid(False)
    present = sorted({str(c) for c in np.ravel(sweep.element_motion)}, key=classes.index)
    ax.legend(handles=[Patch(color=MOTION_COLORS[c], label=c) for c in present], loc="upper center",
              bbox_to_anchor=(0.5, -0.35 if row < 4 else -0.2), ncol=min(3, len(present)),
              frameon=False)


def _branch_overlay(ax, branch, col: int) -> None:
    """A continued branch (:class:`~gearsym.numeric.maps.continuation.ContinuationResult`) over a
    diagram: the fixed point's component ``col``, solid where stable, dashed where not, and its
    events as markers."""
    pts = branch.branch
    if not pts:
        return
    v = np.array([float(b.value) for b in pts])
    y = np.array([float(b.fixed_point[col]) for b in pts])
    st = np.array([bool(b.stable) for b in pts])
    start = 0
    labelled = set()
    for i in range(1, len(pts) + 1):
        if i == len(pts) or st[i] != st[start]:
            seg = slice(start, min(i + 1, len(pts)))
            lab = "period-1 branch, stable" if st[start] else "period-1 branch, unstable"
            ax.plot(v[seg], y[seg], "-" if st[start] else "--", color="k", lw=1.0,
                    label=None if lab in labelled else lab)
            labelled.add(lab)
            start = i
    marks = {"period-doubling": "s", "fold": "^", "neimark-sacker": "D", "grazing": "o"}
    for e in branch.events:
        lab = e.type
        ax.plot([e.value], [float(e.fixed_point[col])], marks.get(e.type, "x"), ms=6, mfc="none",
                color=COLORS[1], label=None if lab in labelled else lab)
        labelled.add(lab)


def plot_bifurcation(sweep, path, pdf: bool = False, coordinate: str | None = None, branch=None,
                     model=None):
    """Bifurcation diagram of a :class:`~gearsym.numeric.sweeps.results.Sweep`: u of the Poincaré points.

    Small dots, one column per parameter value; with ``sweep="both"`` the up branch and the down
    branch in two colours (slightly offset markers so both stay visible).  When the sweep holds
    Lyapunov exponents, a second panel beneath shows lambda1 and lambda2 against the parameter.
    For an n-coordinate model the dots are the chosen state component and a strip per clearance
    element beneath shows that element's motion class at every value (colour legend below).

    Parameters
    ----------
    sweep : the Sweep.
    path : PNG file to write (atomically); ``pdf`` also writes the .pdf.
    coordinate : the state component shown (e.g. ``"u_p"`` or ``"u_p'"``; default the first).
    branch : optionally a continued branch drawn over the diagram (solid stable, dashed unstable,
        its events as markers).
    model : the model swept (any of its parameter values); its contact boundaries are dotted on a
        coordinate axis and its symbols label the axes.  Default: the paper's model when the
        sweep's metadata hold the paper's parameters, else none (no boundary is drawn).

    Returns
    -------
    list of written paths.

    Example
    -------
    >>> from gearsym import GearParams
    >>> from gearsym.numeric.sweeps.sweep import bifurcation_sweep
    >>> s = bifurcation_sweep(GearParams(), "f_av", [0.08, 0.1], transient=10, record=5)
    >>> import tempfile, os
    >>> plot_bifurcation(s, os.path.join(tempfile.mkdtemp(), "b.png"))[0].suffix
    '.png'
    """
    from ..numeric.sweeps.sweep import state_index

    lyap = sweep.lyapunov
    dirs = [d for d in ("independent", "up", "down") if np.any(sweep.direction == d)]
    strips = sweep.element_motion is not None
    comp = coordinate or sweep.state[0]
    col = state_index(sweep.meta, comp)
    rows = [2.2] + ([1.0] if lyap is not None else []) + ([0.25 * len(dirs) * len(sweep.elements)]
                                                           if strips else [])
    if len(rows) > 1:
        fig, axes = figure(len(rows), 1, size=(6.8, 4.2 + 1.8 * (len(rows) - 1)), sharex=True,
                           height_ratios=rows)
        ax = axes[0]
        axl = axes[1] if lyap is not None else None
        axs = axes[-1] if strips else None
    else:
        fig, ax = figure(size=(6.8, 4.2))
        axl = axs = None
    colours = {"independent": COLORS[0], "up": COLORS[0], "down": COLORS[1]}
    markers = {"independent": ".", "up": ".", "down": "."}
    for d in dirs:
        sel = sweep.direction == d
        vals = sweep.values[sel]
        u = sweep.points[sel, :, col]
        x = np.repeat(vals, u.shape[1])
        y = u.ravel()
        ok = np.isfinite(y)
        label = {"independent": None, "up": "parameter increasing", "down": "parameter decreasing"}[d]
        ax.plot(x[ok], y[ok], markers[d], ms=1.2 if d != "down" else 0.9, color=colours[d],
                alpha=0.8 if d != "down" else 0.6, label=label, rasterized=True)
        if axl is not None:
            order = np.argsort(vals, kind="stable")
            ls = "-" if d != "down" else "--"
            axl.plot(vals[order], lyap[sel][order, 0], ls, color=colours[d], lw=0.9,
                     label=r"$\lambda_1$" + ("" if label is None else f" ({label.split()[1]})"))
            axl.plot(vals[order], lyap[sel][order, 1], ls, color=COLORS[2] if d != "down" else COLORS[3],
                     lw=0.8, label=r"$\lambda_2$" + ("" if label is None else f" ({label.split()[1]})"))
    if branch is not None:
        _branch_overlay(ax, branch, col)
    meta = sweep.meta or {}
    mod = _model_of(meta, model)
    if not strips:
        if mod is not None and col == 0:
            draw_u_boundaries(_at(mod, meta), axes_horizontal=(ax,), color="0.5", ls=":", lw=0.7)
        ax.set_ylabel(((LABEL_U if col == 0 else LABEL_V) if mod is None else _label(comp, mod))
                      + " (Poincaré points)")
    else:
        ax.set_ylabel(_label(comp, mod) + " (Poincaré points)")
    fit_title(fig, f"bifurcation diagram over {_label(sweep.param, mod)}"
              + (f" ({meta.get('sweep')})" if meta.get("sweep") not in (None, "independent") else "")
              + (f"\n{_fixed(meta, sweep.param, model=mod)}" if meta.get("parameters") else ""), ax=ax)
    if len(dirs) > 1 or "up" in dirs or "down" in dirs or branch is not None:
        ax.legend(loc="best", markerscale=8 if branch is None else 1, fontsize=7.5)
    if axl is not None:
        axl.axhline(0.0, color="0.4", lw=0.7)
        axl.set_ylabel("Lyapunov exponents")
        axl.legend(loc="best", ncol=2)
    if axs is not None:
        _element_strips(axs, sweep, dirs)
        axs.set_ylabel("motion")
    (axs if axs is not None else axl if axl is not None else ax).set_xlabel(_label(sweep.param, mod))
    return savefig(fig, path, pdf=pdf)


def lyapunov_panel(fig, ax, X, Y, lam) -> None:
    """lambda1 on cells with edges ``X``, ``Y`` (rows along X): a diverging scale centred at 0
    (chaos red), NaN blank, with its colour bar."""
    from matplotlib.colors import TwoSlopeNorm

    fin = np.isfinite(lam)
    lo = float(np.min(lam[fin])) if fin.any() else -1.0
    hi = float(np.max(lam[fin])) if fin.any() else 1.0
    lo, hi = min(lo, -1e-6), max(hi, 1e-6)
    im = ax.pcolormesh(X, Y, np.ma.masked_invalid(lam).T, cmap="RdBu_r",
                       norm=TwoSlopeNorm(vcenter=0.0, vmin=lo, vmax=hi), rasterized=True)
    fig.colorbar(im, ax=ax, label=r"largest Lyapunov exponent $\lambda_1$")
    ax.set_title(r"$\lambda_1$ (per unit time)")


def period_panel(fig, ax, X, Y, per) -> None:
    """The detected period on cells with edges ``X``, ``Y``: one colour per period that occurs
    (0 = none, grey), with its colour bar."""
    from matplotlib.colors import BoundaryNorm, ListedColormap

    levels = sorted(set(int(p) for p in np.unique(per)))
    cmap = ListedColormap([COLORS[i % len(COLORS)] if lv else "#dddddd" for i, lv in enumerate(levels)])
    # a discrete index map keeps every detected period its own colour
    idx = np.searchsorted(np.array(levels), per)
    im2 = ax.pcolormesh(X, Y, idx.T, cmap=cmap, norm=BoundaryNorm(np.arange(len(levels) + 1) - 0.5, len(levels)),
                        rasterized=True)
    cb = fig.colorbar(im2, ax=ax, ticks=np.arange(len(levels)))
    cb.ax.set_yticklabels([str(lv) if lv else "none" for lv in levels])
    cb.set_label("detected period")
    ax.set_title("period of the Poincaré set")


def _motion_panel(fig, ax, m, X, Y, o1, o2) -> None:
    """The combined motion class of an n-D :class:`~gearsym.numeric.sweeps.results.Map2D` as categories."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    em = m.element_motion[np.ix_(o1, o2)]
    names = [str(e) for e in m.elements]
    quiet = [k for k in range(len(names)) if np.all(em[..., k] == "no-contact")]
    keep = [k for k in range(len(names)) if k not in quiet]
    key = np.array([["; ".join(f"{names[k]} {em[i, j, k]}" for k in keep) or "all no-contact"
                     for j in range(em.shape[1])] for i in range(em.shape[0])])
    cats, idx = np.unique(key, return_inverse=True)
    idx = idx.reshape(key.shape)
    palette = list(COLORS) + ["#a6cee3", "#fb9a99", "#b2df8a", "#fdbf6f", "#cab2d6", "#ffff99"]
    cmap = ListedColormap([palette[i % len(palette)] for i in range(len(cats))])
    ax.pcolormesh(X, Y, idx.T, cmap=cmap, norm=BoundaryNorm(np.arange(len(cats) + 1) - 0.5, len(cats)),
                  rasterized=True)
    ax.set_title("motion class of the clearances"
                 + (f"\n({', '.join(names[k] for k in quiet)}: no-contact everywhere)" if quiet else ""))
    ax.legend(handles=[Patch(color=cmap(i), label=c) for i, c in enumerate(cats)], fontsize=7,
              loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=1, frameon=False)


def plot_map2d(m, path, pdf: bool = False, model=None):
    """Heat maps of a :class:`~gearsym.numeric.sweeps.results.Map2D`: largest Lyapunov exponent, period.

    Left: lambda1 with a diverging colour scale centred at 0 (chaos red).  Right: the detected
    period (0 = not periodic with p <= 32) on a discrete scale.  For an n-coordinate model a
    third panel shows the combined motion class of the clearance elements (one colour per
    combination that occurs, named in the legend; elements in ``no-contact`` everywhere on the
    map are left out of the names and listed in the title).  ``model``: as in
    :func:`plot_bifurcation` (the symbols of the axes and the title).

    Returns
    -------
    list of written paths.

    Example
    -------
    >>> from gearsym import GearParams
    >>> from gearsym.numeric.sweeps.sweep import map2d
    >>> m = map2d(GearParams(), "f_av", [0.08, 0.1], "omega", [0.6, 0.62], periods=20, transient=10)
    >>> import tempfile, os
    >>> plot_map2d(m, os.path.join(tempfile.mkdtemp(), "m.png"))[0].suffix
    '.png'
    """
    nd = m.element_motion is not None
    if nd:
        fig, (a1, a2, a3) = figure(1, 3, size=(16.5, 4.8))
    else:
        fig, (a1, a2) = figure(1, 2, size=(11.0, 4.4))
    v1, v2 = m.values, m.values2
    edges = _edges
    o1, o2 = np.argsort(v1, kind="stable"), np.argsort(v2, kind="stable")
    X, Y = edges(v1[o1]), edges(v2[o2])
    lyapunov_panel(fig, a1, X, Y, m.lyapunov[..., 0][np.ix_(o1, o2)])
    period_panel(fig, a2, X, Y, m.period[np.ix_(o1, o2)])
    panels = (a1, a2)
    if nd:
        _motion_panel(fig, a3, m, X, Y, o1, o2)
        panels = (a1, a2, a3)
    mod = _model_of(m.meta, model)
    for a in panels:
        a.set_xlabel(_label(m.param, mod))
        a.set_ylabel(_label(m.param2, mod))
        a.grid(False)
    fixed = _fixed(m.meta, m.param, m.param2, model=mod)
    if fixed:
        fit_title(fig, fixed, fontsize=10)
    return savefig(fig, path, pdf=pdf)
