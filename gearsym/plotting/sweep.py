"""Figures of sweeps: bifurcation diagrams (with Lyapunov exponents) and 2-D heat maps.

Both take result objects of :mod:`gearsym.numeric.sweep` and save through
:func:`gearsym.plotting.style.savefig` (atomic, deterministic bytes).
"""

from __future__ import annotations

import numpy as np

from .style import COLORS, LABEL_U, figure, param_text, savefig

_TEX = {"xi": r"\xi", "k1": "k_1", "omega": r"\omega", "f_e": "f_e", "f_av": r"f_{av}", "phi": r"\varphi"}


def _label(name: str) -> str:
    return f"${_TEX.get(name, name)}$"


def _fixed(meta: dict, *swept: str) -> str:
    """The parameters held fixed in a sweep, for its title (empty when the metadata lack them)."""
    from ..params import GearParams

    values = (meta or {}).get("parameters")
    return param_text(GearParams(**values), skip=swept) if values else ""


def plot_bifurcation(sweep, path, pdf: bool = False):
    """Bifurcation diagram of a :class:`~gearsym.numeric.sweep.Sweep`: u of the Poincaré points.

    Small dots, one column per parameter value; with ``sweep="both"`` the up branch and the down
    branch in two colours (slightly offset markers so both stay visible).  When the sweep holds
    Lyapunov exponents, a second panel beneath shows lambda1 and lambda2 against the parameter.

    Parameters
    ----------
    sweep : the Sweep.
    path : PNG file to write (atomically); ``pdf`` also writes the .pdf.

    Returns
    -------
    list of written paths.

    Example
    -------
    >>> from gearsym import GearParams
    >>> from gearsym.numeric.sweep import bifurcation_sweep
    >>> s = bifurcation_sweep(GearParams(), "f_av", [0.08, 0.1], transient=10, record=5)
    >>> import tempfile, os
    >>> plot_bifurcation(s, os.path.join(tempfile.mkdtemp(), "b.png"))[0].suffix
    '.png'
    """
    lyap = sweep.lyapunov
    if lyap is not None:
        fig, axes = figure(2, 1, size=(6.8, 6.0), sharex=True, height_ratios=(2.2, 1.0))
        ax, axl = axes
    else:
        fig, ax = figure(size=(6.8, 4.2))
        axl = None
    dirs = [d for d in ("independent", "up", "down") if np.any(sweep.direction == d)]
    colours = {"independent": COLORS[0], "up": COLORS[0], "down": COLORS[1]}
    markers = {"independent": ".", "up": ".", "down": "."}
    for d in dirs:
        sel = sweep.direction == d
        vals = sweep.values[sel]
        u = sweep.points[sel, :, 0]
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
    for b in (-1, 1):
        ax.axhline(b, color="0.5", ls=":", lw=0.7)
    ax.set_ylabel(LABEL_U + " (Poincaré points)")
    meta = sweep.meta or {}
    ax.set_title(f"bifurcation diagram over {_label(sweep.param)}"
                 + (f" ({meta.get('sweep')})" if meta.get("sweep") not in (None, "independent") else "")
                 + (f"\n{_fixed(meta, sweep.param)}" if meta.get("parameters") else ""))
    if len(dirs) > 1 or "up" in dirs or "down" in dirs:
        ax.legend(loc="best", markerscale=8)
    if axl is not None:
        axl.axhline(0.0, color="0.4", lw=0.7)
        axl.set_ylabel("Lyapunov exponents")
        axl.set_xlabel(_label(sweep.param))
        axl.legend(loc="best", ncol=2)
    else:
        ax.set_xlabel(_label(sweep.param))
    return savefig(fig, path, pdf=pdf)


def plot_map2d(m, path, pdf: bool = False):
    """Heat maps of a :class:`~gearsym.numeric.sweep.Map2D`: largest Lyapunov exponent, period.

    Left: lambda1 with a diverging colour scale centred at 0 (chaos red).  Right: the detected
    period (0 = not periodic with p <= 32) on a discrete scale.

    Returns
    -------
    list of written paths.

    Example
    -------
    >>> from gearsym import GearParams
    >>> from gearsym.numeric.sweep import map2d
    >>> m = map2d(GearParams(), "f_av", [0.08, 0.1], "omega", [0.6, 0.62], periods=20, transient=10)
    >>> import tempfile, os
    >>> plot_map2d(m, os.path.join(tempfile.mkdtemp(), "m.png"))[0].suffix
    '.png'
    """
    from matplotlib.colors import BoundaryNorm, ListedColormap, TwoSlopeNorm

    fig, (a1, a2) = figure(1, 2, size=(11.0, 4.4))
    v1, v2 = m.values, m.values2

    def edges(v):
        v = np.asarray(v, dtype=float)
        if v.size == 1:
            return np.array([v[0] - 0.5, v[0] + 0.5]) if v[0] == 0 else np.array([v[0] * 0.995, v[0] * 1.005])
        mid = 0.5 * (v[1:] + v[:-1])
        return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])

    o1, o2 = np.argsort(v1, kind="stable"), np.argsort(v2, kind="stable")
    X, Y = edges(v1[o1]), edges(v2[o2])
    lam = m.lyapunov[..., 0][np.ix_(o1, o2)]
    fin = np.isfinite(lam)
    lo = float(np.min(lam[fin])) if fin.any() else -1.0
    hi = float(np.max(lam[fin])) if fin.any() else 1.0
    lo, hi = min(lo, -1e-6), max(hi, 1e-6)
    im = a1.pcolormesh(X, Y, np.ma.masked_invalid(lam).T, cmap="RdBu_r",
                       norm=TwoSlopeNorm(vcenter=0.0, vmin=lo, vmax=hi), rasterized=True)
    fig.colorbar(im, ax=a1, label=r"largest Lyapunov exponent $\lambda_1$")
    a1.set_title(r"$\lambda_1$ (per unit time)")
    per = m.period[np.ix_(o1, o2)]
    levels = sorted(set(int(p) for p in np.unique(per)))
    cmap = ListedColormap([COLORS[i % len(COLORS)] if lv else "#dddddd" for i, lv in enumerate(levels)])
    # a discrete index map keeps every detected period its own colour
    idx = np.searchsorted(np.array(levels), per)
    im2 = a2.pcolormesh(X, Y, idx.T, cmap=cmap, norm=BoundaryNorm(np.arange(len(levels) + 1) - 0.5, len(levels)),
                        rasterized=True)
    cb = fig.colorbar(im2, ax=a2, ticks=np.arange(len(levels)))
    cb.ax.set_yticklabels([str(lv) if lv else "none" for lv in levels])
    cb.set_label("detected period")
    a2.set_title("period of the Poincaré set")
    for a in (a1, a2):
        a.set_xlabel(_label(m.param))
        a.set_ylabel(_label(m.param2))
        a.grid(False)
    fixed = _fixed(m.meta, m.param, m.param2)
    if fixed:
        fig.suptitle(fixed, fontsize=10)
    return savefig(fig, path, pdf=pdf)
