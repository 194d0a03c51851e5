"""Figures of the bifurcation analysis: continued branches, basins of attraction, grazing trajectories.

* :func:`plot_continuation` -- u of the fixed point against the parameter (stable solid, unstable
  dashed, one colour per period), the moduli of the Floquet multipliers beneath (paper Figure 15),
  events marked;
* :func:`plot_basins` -- the basin-of-attraction picture in the (u, u') plane with the attractors'
  Poincaré points overlaid;
* :func:`plot_grazing` -- the paper's grazing trajectories (Figures 7-9) with their grazing points.
"""

from __future__ import annotations

import numpy as np

from .style import COLORS, LABEL_U, LABEL_V, draw_u_boundaries, figure, fit_title, label, param_text, savefig

_MARK = {"period-doubling": ("o", "PD"), "fold": ("s", "fold"), "neimark-sacker": ("D", "NS"),
         "grazing": ("^", "grazing")}


def _runs(points):
    """Split a branch into runs of constant (period, stable) for line styles."""
    runs, cur = [], []
    for b in points:
        if cur and (b.period != cur[-1].period or b.stable != cur[-1].stable):
            runs.append(cur)
            cur = [cur[-1]] if b.period == cur[-1].period else []
        cur.append(b)
    if cur:
        runs.append(cur)
    return runs


def _from_doubling(run, events):
    """The PD event a period-2n run starts from (its first run), as a branch-like point, or None.

    At a period doubling of the period-n orbit the period-2n branch leaves the same fixed point,
    and its multipliers there are the squares of the period-n ones (mu = -1 -> +1).
    """
    n = run[0].period
    for e in events:
        if e.type == "period-doubling" and 2 * e.period == n:
            return e.value, e.fixed_point[0], np.abs(np.asarray(e.multipliers)) ** 2
    return None


def _plain_log_labels(ax) -> None:
    """Label a log y axis with plain numbers (0.5, 1, 2, not 5x10^-1); minor labels at 2 and 5
    only when the axis spans less than two decades."""
    from matplotlib.ticker import FuncFormatter, NullFormatter

    lo, hi = ax.get_ylim()
    ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y:g}"))
    if np.log10(hi / lo) < 2:
        def minor(y, _):
            return f"{y:g}" if round(y / 10 ** np.floor(np.log10(y))) in (2, 5) else ""
        ax.yaxis.set_minor_formatter(FuncFormatter(minor))
    else:
        ax.yaxis.set_minor_formatter(NullFormatter())


def plot_continuation(result, path, pdf: bool = False):
    """Branch u*(p) (stable solid, unstable dashed) and |mu_i|(p) beneath, events marked; saves ``path``.

    The moduli of all d = 2n multipliers are drawn (on a log scale: for the paper's model their
    product is exp(-2 xi n T), so one large modulus does not squeeze the others), with |mu| = 1;
    a branch born at a period doubling starts at its PD marker.  The upper panel shows the
    fixed point's first state component, labelled with the model's coordinate.

    >>> # plot_continuation(continue_orbit(GearParams(), "f_av", 0.1, 0.07), "branch.png")
    """
    fig, (ax, bx) = figure(2, 1, size=(6.4, 6.0), sharex=True, height_ratios=(3, 2))
    periods = sorted({b.period for b in result.branch})
    color = {n: COLORS[i % len(COLORS)] for i, n in enumerate(periods)}
    seen, started = set(), set()
    for run in _runs(result.branch):
        n = run[0].period
        ls = "-" if run[-1].stable else "--"
        lab = f"period {n}" + ("" if run[-1].stable else " (unstable)")
        x = [b.value for b in run]
        y = [b.fixed_point[0] for b in run]
        mods = np.array([np.abs(b.multipliers) for b in run])
        pd = _from_doubling(run, result.events) if n not in started else None
        started.add(n)
        if pd is not None:
            x, y = [pd[0], *x], [pd[1], *y]
            mods = np.vstack([pd[2][None, :], mods])
        ax.plot(x, y, ls, color=color[n], label=lab if lab not in seen else None)
        seen.add(lab)
        bx.plot(x, mods[:, 0], ls, color=color[n])
        for i in range(1, mods.shape[1]):
            bx.plot(x, mods[:, i], ls, color=color[n], alpha=0.6)
    seen_ev = set()
    for e in result.events:
        m, lab = _MARK.get(e.type, ("x", e.type))
        ax.plot([e.value], [e.fixed_point[0]], m, color="k", mfc="none", ms=7,
                label=lab if lab not in seen_ev else None)
        bx.axvline(e.value, color="0.5", lw=0.6, ls=":")
        seen_ev.add(lab)
    bx.axhline(1.0, color="k", lw=0.7)
    bx.set_yscale("log")
    _plain_log_labels(bx)
    from ..model.convert import as_model

    coord = as_model(result.base).structure.coordinates[0]
    d = len(result.branch[0].multipliers) if result.branch else 2
    ax.set_ylabel(("$u^*$" if coord == "u" else f"{label(coord, result.base)[:-1]}^*$")
                  + " (fixed point on the section)")
    bx.set_ylabel(rf"$|\mu_{{1,{'' if d == 2 else '...,'}{d}}}|$ (log scale)")
    bx.set_xlabel(label(result.param, result.base))
    fit_title(fig, f"continuation ({result.status})\n" + param_text(result.base, skip=(result.param,)),
              ax=ax)
    n_entries = len(seen) + len(seen_ev)
    ax.legend(loc="best", ncol=2 if n_entries > 5 else 1, fontsize=7.5 if n_entries > 5 else None)
    return savefig(fig, path, pdf)


def plot_basins(aset, path, pdf: bool = False):
    """Basins of attraction in the (u, u') plane with the attractors' Poincaré points; saves ``path``.

    For an n-coordinate model the plane is the attractor set's slice (``aset.slice``) and the
    attractors' points are drawn projected onto it; the other components' values are in the title.

    >>> # plot_basins(find_attractors(GearParams(f_av=0.25)), "basins.png")
    """
    from matplotlib.colors import ListedColormap

    fig, ax = figure(size=(6.4, 5.0))
    n = len(aset.attractors)
    cols = ["#ffffff"] + [COLORS[i % len(COLORS)] for i in range(n)]
    cmap = ListedColormap(cols)
    lab = np.asarray(aset.labels)
    if lab.ndim == 2:
        ax.pcolormesh(aset.u, aset.v, lab + 1, cmap=cmap, vmin=-0.5, vmax=n + 0.5, alpha=0.35,
                      shading="nearest")
    else:
        ax.scatter(aset.u, aset.v, c=lab + 1, cmap=cmap, vmin=-0.5, vmax=n + 0.5, s=6, alpha=0.5)
    names = list(getattr(aset, "state", ("u", "u'")))
    sl = list(getattr(aset, "slice", ("u", "u'")))
    iu, iv = names.index(sl[0]), names.index(sl[1])
    for i, a in enumerate(aset.attractors):
        pts = np.asarray(a.points)
        per = f"period {a.period}" if a.period else f"non-periodic, $\\lambda_1$={a.max_lyapunov:.3f}"
        ax.plot(pts[:, iu], pts[:, iv], "o" if a.period else ".", color=COLORS[i % len(COLORS)],
                mec="k", ms=7 if a.period else 2,
                label=f"{per}, {a.motion} ({100 * a.basin_fraction:.1f}%)")
    ax.set_xlim(*aset.u_range)
    ax.set_ylim(*aset.v_range)
    if len(names) == 2:
        draw_u_boundaries(aset.params, axes_vertical=(ax,), color="k", ls="-", lw=0.6)
        ax.set_xlabel(label(names[0], aset.params))
        ax.set_ylabel(label(names[1], aset.params))
        fit_title(fig, "basins of attraction\n" + param_text(aset.params), ax=ax)
    else:
        ax.set_xlabel(label(sl[0], aset.params))
        ax.set_ylabel(label(sl[1], aset.params))
        rest = ", ".join(f"{label(c, aset.params)}={v:g}" for c, v in zip(names, aset.base_state)
                         if c not in sl)
        fit_title(fig, f"basins of attraction on the slice ({label(sl[0], aset.params)}, "
                       f"{label(sl[1], aset.params)}); {rest}", ax=ax, fontsize=9)
    if len(names) == 2:
        ax.legend(loc="upper left", fontsize=7.5)
    else:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=7.5, frameon=False)
    return savefig(fig, path, pdf)


def plot_grazing(cases, path, pdf: bool = False, model=None):
    """Phase trajectories of grazing cases with their grazing points; ``cases`` is a list of
    (label, samples (m, 3) rows (t, u, u'), grazing points (list of dicts with u, v)); saves ``path``.
    The contact boundaries are ``model``'s (default the paper's, u = +-1).
    """
    from ..params import GearParams

    fig, ax = figure(size=(6.4, 4.8))
    for i, (name, samples, pts) in enumerate(cases):
        c = COLORS[i % len(COLORS)]
        s = np.asarray(samples)
        ax.plot(s[:, 1], s[:, 2], color=c, label=name)
        for g in pts:
            ax.plot([g["u"]], [g["v"]], "o", color=c, mec="k", ms=6)
    draw_u_boundaries(model if model is not None else GearParams(), axes_vertical=(ax,), color="k",
                      ls="-", lw=0.6)
    ax.set_xlabel(LABEL_U)
    ax.set_ylabel(LABEL_V)
    ax.set_title("grazing trajectories (Section 3.3)")
    ax.legend(fontsize=7.5)
    return savefig(fig, path, pdf)
