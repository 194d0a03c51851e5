"""The reproduction figures of the paper (Figs. 7-19) and the two it lacks (branches, basins).

Each ``fig_*`` function takes the computed results of :mod:`gearsym.report.reproduce`, draws
one figure titled with the paper's figure number and the parameters used, saves PNG and PDF
atomically into ``figdir`` and returns the written paths.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..labels import COL_CODE, COL_T, COL_X
from ..params import PAPER
from .style import COLORS, LABEL_U, LABEL_V, figure, param_text, savefig

FAV = r"$f_{av}$"
BASE = param_text(PAPER, skip=("f_av", "phi"))
MOTION_COLOR = {"no-impact": COLORS[2], "single-sided": COLORS[0], "double-sided": COLORS[1],
                "no-contact": COLORS[3], "back-side": COLORS[4], "none": COLORS[6]}


def _bounds(ax, lo=-1.0, hi=1.0):
    for b in (lo, hi):
        ax.axvline(b, color="0.35", lw=0.8, ls="--", zorder=0)


def _save(fig, figdir, stem):
    return savefig(fig, Path(figdir) / f"{stem}.png", pdf=True)


def _label_case(c) -> str:
    return (rf"$f_{{av}}={c['f_av']:g}$, $\varphi={c['phi']:g}$, "
            rf"$x_0=({c['x0'][0]:g},{c['x0'][1]:g})$")


def fig_grazing(G: dict, number: int, figdir) -> list[Path]:
    """Figs. 7, 8, 9: the paper's grazing trajectories with the extrema nearest (+-1, 0)."""
    if number == 7:
        cases, targets = ("A", "B", "B*"), {"A": 1, "B": 1, "B*": 1}
        title = "Fig. 7: grazing trajectories at (1, 0)"
        zooms = [1]
    elif number == 8:
        cases, targets = ("A", "C", "C*"), {"A": -1, "C": 1, "C*": 1}
        title = "Fig. 8: grazing trajectories at (-1, 0) and (1, 0)"
        zooms = [-1, 1]
    else:
        cases, targets = ("A", "B*", "C", "C*"), {"A": 1, "B*": 1, "C": 1, "C*": 1}
        title = "Fig. 9: combination of grazing trajectories"
        zooms = [1]
    ncol = 1 + len(zooms)
    fig, axes = figure(1, ncol, size=(4.6 * ncol, 4.4), gridspec_kw={"width_ratios": [1.6] + [1] * len(zooms)})
    ax0 = axes[0]
    colors = {"A": COLORS[0], "B": COLORS[6], "B*": COLORS[1], "C": COLORS[4], "C*": COLORS[2]}
    for k in cases:
        c = G[k]
        s = c["samples"]
        s = s[np.isfinite(s[:, 1])]
        lab = _label_case(c) + ("  (as printed)" if k in ("B", "C") else
                                "  (0.596 read as 0.0596)" if k.endswith("*") else "")
        for ax in axes:
            ax.plot(s[:, 1], s[:, 2], color=colors[k], lw=0.9, label=lab if ax is ax0 else None)
        for ax in axes:
            ax.plot([c["x0"][0]], [c["x0"][1]], "o", color=colors[k], ms=4)
        for b in ([targets[k]] if number != 8 else [targets[k]]):
            e = c["near"][b]
            for ax in axes:
                ax.plot([e["u"]], [0.0], marker="*", ms=11, color=colors[k], mec="k", mew=0.6, zorder=5)
    ax0.set_xlabel(LABEL_U)
    ax0.set_ylabel(LABEL_V)
    _bounds(ax0)
    ax0.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=1, frameon=False, fontsize=8)
    ax0.set_title(title + "\n" + BASE + ", 3 forcing periods; ★ extremum nearest the target", fontsize=9.5, pad=72)
    for ax, b in zip(axes[1:], zooms):
        ax.set_xlim(b - 0.08, b + 0.08)
        ax.set_ylim(-0.12, 0.12)
        ax.axvline(b, color="0.35", lw=0.8, ls="--")
        ax.axhline(0, color="0.6", lw=0.6)
        ax.set_xlabel(LABEL_U)
        ax.set_ylabel(LABEL_V)
        lines = []
        for k in cases:
            if targets[k] == b:
                e = G[k]["near"][b]
                lines.append(f"{k}: u={e['u']:.4f}, |u-({b:+d})|={e['distance']:.4f}")
        ax.set_title(f"zoom near ({b:+d}, 0)\n" + "\n".join(lines), fontsize=8.5)
        near = [G[k]["near"][b] for k in cases if targets[k] == b]
        if near and min(e["distance"] for e in near) > 0.08:
            ax.text(0.5, 0.5, "no trajectory passes near\n" + f"({b:+d}, 0) in 3 periods",
                    transform=ax.transAxes, ha="center", va="center", fontsize=9, color="0.3")
    return _save(fig, figdir, f"fig{number:02d}_grazing")


def _att_label(a: dict) -> str:
    """'double-sided, period 1, P4·P3·P2·P1' (or 'not periodic', 'no crossing')."""
    per = f"period {a['period']}" if a["period"] else "not periodic"
    return f"{a['motion']}, {per}, {a['mapping'] or 'no crossing'}"


def fig_phase(A: dict, figdir) -> list[Path]:
    """Figs. 10, 11, 13: every attractor found at the load, coloured by motion class."""
    p = A["params"]
    num = A["figure"]
    fig, ax = figure(1, 1, size=(7.0, 5.0))
    for i, a in enumerate(A["attractors"]):
        s = a["samples"]
        s = s[np.isfinite(s[:, 1])]
        col = MOTION_COLOR.get(a["motion"], COLORS[6])
        ls = ["-", "--", ":", "-."][i % 4]
        ax.plot(s[:, 1], s[:, 2], color=col, lw=1.1, ls=ls,
                label=f"{_att_label(a)}, basin {100 * a['basin_fraction']:.0f}%")
        pts = a["points"][-64:]
        ax.plot(pts[:, 0], pts[:, 1], "o", color=col, ms=5, mec="k", mew=0.5)
    _bounds(ax)
    ax.set_xlabel(LABEL_U)
    ax.set_ylabel(LABEL_V)
    o = A["from_origin"]
    ax.set_title(f"Fig. {num}: paper claims a {A['claim']} motion; attractors found "
                 f"({len(A['attractors'])})\n{param_text(p)}; from (0,0): {o['motion']} {o['mapping']}",
                 fontsize=9.5)
    ax.legend(loc="upper left", fontsize=8, framealpha=0.9)
    ax.margins(y=0.25)
    return _save(fig, figdir, f"fig{num:02d}_phase")


def fig_mapping(M: dict | None, number: int, figdir) -> list[Path]:
    """Figs. 12, 14: the orbit, its crossing points and the basic mapping P_i along each arc."""
    fig, ax = figure(1, 1, size=(7.0, 5.0))
    if M is None:
        ax.text(0.5, 0.5, "no orbit with this mapping structure found", ha="center", transform=ax.transAxes)
        ax.set_title(f"Fig. {number}: mapping structure (not found)")
        return _save(fig, figdir, f"fig{number:02d}_mapping")
    orb, ch, s = M["orbit"], M["chain"], M["samples"]
    s = s[np.isfinite(s[:, 1])]
    cr = orb.crossings
    codes = cr[:, COL_CODE].astype(int).tolist()
    start = codes.index(1) if 1 in codes else 0
    order = [(start + i) % len(codes) for i in range(len(codes))]
    T = orb.params.period
    names = {0: r"$\partial D_{12}$", 1: r"$\partial D_{21}$", 2: r"$\partial D_{23}$", 3: r"$\partial D_{32}$"}
    t_all = s[:, 0]
    for i, j in enumerate(order):
        ta = cr[j, COL_T]
        tb = cr[order[(i + 1) % len(order)], COL_T]
        if tb <= ta:
            tb += T
        # the arc, in the orbit's own time (samples cover one period from the fixed point)
        tt = (t_all - t_all[0]) % T + t_all[0]
        ta_m = (ta - t_all[0]) % T + t_all[0]
        tb_m = ta_m + (tb - ta)
        sel = ((tt >= ta_m) & (tt <= tb_m)) | ((tt + T >= ta_m) & (tt + T <= tb_m))
        arc = s[sel]
        arc_t = np.where(tt[sel] >= ta_m, tt[sel], tt[sel] + T)
        arc = arc[np.argsort(arc_t)]
        col = COLORS[i % len(COLORS)]
        ax.plot(arc[:, 1], arc[:, 2], color=col, lw=1.8)
        mid = arc[len(arc) // 2]
        ax.annotate(f"$P_{{{ch.names[i][1:]}}}$", (mid[1], mid[2]), textcoords="offset points",
                    xytext=(8, 6), color=col, fontsize=13, fontweight="bold")
    for j in order:
        u, v, code = cr[j, COL_X], cr[j, COL_X + 1], cr[j, COL_CODE]
        ax.plot([u], [v], "o", color="k", ms=6, zorder=5)
        ax.annotate(names[int(code)], (u, v), textcoords="offset points",
                    xytext=(-38 if u > 0 else 8, 8 if v > 0 else -16), fontsize=10)
    _bounds(ax)
    ax.set_xlabel(LABEL_U)
    ax.set_ylabel(LABEL_V)
    mu = orb.multipliers
    chain = "·".join(reversed(ch.names))
    ax.set_title(f"Fig. {number}: mapping structure $P_T$ = {chain}  ({orb.motion}, period 1)\n"
                 f"{param_text(orb.params)}; |μ| = {abs(mu[0]):.4f}, {abs(mu[1]):.4f}", fontsize=9.5)
    ax.margins(0.12)
    return _save(fig, figdir, f"fig{number:02d}_mapping")


def fig_floquet(F: dict, figdir) -> list[Path]:
    """Fig. 15: multiplier moduli vs f_av, the multipliers in the complex plane, the diagram."""
    fig, axes = figure(1, 3, size=(14.0, 4.6))
    rows = [r for r in F["rows"] if r["converged"]]
    x = np.array([r["f_av"] for r in rows])
    mu = np.array([r["mu"] for r in rows])
    ax = axes[0]
    ax.plot(x, np.abs(mu[:, 0]), "o-", ms=3, color=COLORS[0], label=r"$|\lambda_1|$")
    ax.plot(x, np.abs(mu[:, 1]), "s-", ms=3, color=COLORS[1], label=r"$|\lambda_2|$")
    ax.axhline(1, color="k", lw=0.8)
    pd = F["pd"]
    if pd is not None:
        for a in axes[0::2]:
            a.axvline(pd.value, color=COLORS[3], ls="--", lw=1)
        ax.annotate(f"PD at {FAV}={pd.value:.5f}", (pd.value, 1.02), xytext=(6, 8),
                    textcoords="offset points", color=COLORS[3], fontsize=8.5)
    ax.set_xlabel(FAV)
    ax.set_ylabel(r"$|\lambda_i|$")
    ax.legend(loc="upper right")
    ax.set_title("(a) moduli of the Floquet multipliers", fontsize=9.5)
    ax = axes[1]
    th = np.linspace(0, 2 * np.pi, 400)
    ax.plot(np.cos(th), np.sin(th), color="k", lw=0.8)
    sc = ax.scatter(mu[:, 0].real, mu[:, 0].imag, c=x, cmap="viridis", s=14, marker="o")
    ax.scatter(mu[:, 1].real, mu[:, 1].imag, c=x, cmap="viridis", s=14, marker="s")
    fig.colorbar(sc, ax=ax, label=FAV)
    ax.set_aspect("equal")
    ax.set_xlabel(r"Re $\lambda$")
    ax.set_ylabel(r"Im $\lambda$")
    ax.set_title("(b) multipliers and the unit circle", fontsize=9.5)
    ax = axes[2]
    sw = F["sweep"]
    xv = np.repeat(sw.values, sw.points.shape[1])
    ax.plot(xv, sw.points[:, :, 0].ravel(), ",", color=COLORS[0], alpha=0.8)
    ax.plot(xv, sw.points[:, :, 0].ravel(), ".", ms=1.2, color=COLORS[0])
    ax.set_xlabel(FAV)
    ax.set_ylabel(r"$u$ (Poincaré section)")
    ax.set_title("(c) bifurcation diagram, from (0, 0)", fontsize=9.5)
    fig.suptitle(f"Fig. 15: Floquet multipliers of the period-1 orbit and bifurcation diagram, "
                 f"{FAV} ∈ [0.075, 0.086]; {BASE}", fontsize=10)
    return _save(fig, figdir, "fig15_floquet")


def fig_lyapunov(L: dict, figdir) -> list[Path]:
    """Fig. 16: lambda_1, lambda_2 and their sum over the range of Fig. 17."""
    fig, axes = figure(2, 1, size=(8.0, 6.0), sharex=True)
    x, ly = L["values"], L["lyap"]
    ax = axes[0]
    ax.plot(x, ly[:, 0], color=COLORS[0], lw=1.0, label=r"$\lambda_1$ (largest)")
    ax.axhline(0, color="k", lw=0.8)
    ax.axvline(0.06, color=COLORS[3], ls="--", lw=0.9, label=f"{FAV} = 0.06 (paper)")
    pos = ly[:, 0] > 2e-3
    ax.plot(x[pos], ly[pos, 0], "o", ms=3, color=COLORS[1], label=r"$\lambda_1 > 0$ (chaos)")
    ax.set_ylabel(r"$\lambda_1$")
    ax.legend(loc="upper right")
    ax = axes[1]
    ax.plot(x, ly[:, 1], color=COLORS[2], label=r"$\lambda_2$")
    ax.plot(x, ly.sum(axis=1), color=COLORS[4], ls="--", label=r"$\lambda_1+\lambda_2$")
    ax.axhline(-2 * PAPER.xi, color="k", lw=0.6, ls=":", label=r"$-2\xi$")
    ax.set_xlabel(FAV)
    ax.set_ylabel(r"$\lambda_2$, sum")
    ax.legend(loc="lower right", ncol=3)
    axes[0].set_title(f"Fig. 16: Lyapunov exponents (per unit time), from (0, 0) at every load; {BASE}",
                      fontsize=9.5)
    return _save(fig, figdir, "fig16_lyapunov")


def _diagram(ax, sw, color, label, size=1.0):
    xv = np.repeat(sw.values, sw.points.shape[1])
    ax.plot(xv, sw.points[:, :, 0].ravel(), ".", ms=size, color=color, label=label, rasterized=True)


def fig_global(Gd: dict, figdir) -> list[Path]:
    """Fig. 17: the global diagram with the load increased and decreased (hysteresis)."""
    fig, ax = figure(1, 1, size=(9.0, 5.2))
    _diagram(ax, Gd["down"], COLORS[1], "load decreased (start (1.5, 0) at 0.30)", 3.0)
    _diagram(ax, Gd["up"], COLORS[0], "load increased (start (0, 0) at 0.05)", 1.2)
    for j in Gd.get("jumps", []):
        ax.annotate(f"jump at {j['f_av']:.4f}", (j["f_av"], j["u_to"]), xytext=(15, -25),
                    textcoords="offset points", arrowprops={"arrowstyle": "->"}, fontsize=8.5)
    ax.axhline(1, color="0.4", lw=0.6, ls="--")
    ax.axhline(-1, color="0.4", lw=0.6, ls="--")
    ax.set_xlabel(FAV)
    ax.set_ylabel(r"$u$ (Poincaré section)")
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], ls="", marker="o", ms=6, color=COLORS[1],
                      label="load decreased (start (1.5, 0) at 0.30)"),
               Line2D([], [], ls="", marker="o", ms=4, color=COLORS[0],
                      label="load increased (start (0, 0) at 0.05)")]
    leg = ax.legend(handles=handles, loc="lower right")
    leg.set_zorder(10)
    ax.set_title(f"Fig. 17: bifurcation diagram over {FAV} ∈ [0.05, 0.30], load up and down; {BASE}",
                 fontsize=9.5)
    return _save(fig, figdir, "fig17_bifurcation")


def fig_local(Ld: dict, figdir) -> list[Path]:
    """Fig. 18: the local diagram over [0.06, 0.08] with the loads of Fig. 19 marked."""
    fig, ax = figure(1, 1, size=(9.0, 5.0))
    _diagram(ax, Ld["sweep"], COLORS[0], None, 1.2)
    for f in (0.08, 0.078, 0.064, 0.0624, 0.058):
        if 0.06 <= f <= 0.08:
            ax.axvline(f, color=COLORS[3], lw=0.7, ls=":")
    top = float(np.nanmax(Ld["sweep"].points[:, :, 0]))
    for i, (k, f) in enumerate(sorted(Ld["cascade"].items(), key=lambda kv: -kv[1])):
        lab = {2: "P2", 4: "P4", 8: "P8", 0: "chaos"}[k]
        # labels of close loads (the cascade accumulates) are staggered so they never overlap
        ax.annotate(lab, (f, top), xytext=(0, 6 + 11 * (i % 3)), textcoords="offset points",
                    fontsize=8, color=COLORS[1], ha="center")
    ax.margins(y=0.1)
    ax.set_xlabel(FAV)
    ax.set_ylabel(r"$u$ (Poincaré section)")
    ax.set_title(f"Fig. 18: local bifurcation diagram, {FAV} ∈ [0.06, 0.08], from (0, 0); dotted: loads of "
                 f"Fig. 19\n{BASE}", fontsize=9.5)
    return _save(fig, figdir, "fig18_local")


def fig_19(F: dict, figdir) -> list[Path]:
    """Fig. 19: phase diagram (top) and Poincaré section (bottom) at the five loads."""
    loads = [k for k in F if isinstance(k, float)]
    fig, axes = figure(2, len(loads), size=(3.2 * len(loads), 6.4))
    for i, f in enumerate(loads):
        c = F[f]
        s = c["samples"]
        s = s[np.isfinite(s[:, 1])]
        ax = axes[0, i]
        ax.plot(s[:, 1], s[:, 2], color=COLORS[0], lw=0.5)
        _bounds(ax)
        per = f"period {c['period']}" if c["period"] else "not periodic"
        ax.set_title(f"{FAV}={f:g}: {per}\n" + rf"$\lambda_1$={c['lyap'][0]:.4f}", fontsize=9)
        ax.set_xlabel(LABEL_U)
        ax.set_ylabel(LABEL_V)
        ax = axes[1, i]
        pts = c["poincare"]
        ax.plot(pts[:, 0], pts[:, 1], ".", ms=1.8 if c["period"] == 0 else 6, color=COLORS[1])
        if c["period"]:
            for lim, col in ((ax.set_xlim, pts[:, 0]), (ax.set_ylim, pts[:, 1])):
                mid, half = 0.5 * (col.max() + col.min()), max(0.6 * (col.max() - col.min()), 0.05)
                lim(mid - half, mid + half)
        ax.ticklabel_format(useOffset=False)
        ax.set_xlabel(LABEL_U)
        ax.set_ylabel(LABEL_V)
        ax.set_title(f"Poincaré section ({len(pts)} pts)", fontsize=9)
    fig.suptitle(f"Fig. 19: phase diagrams and Poincaré sections, from (0, 0); {BASE}", fontsize=10)
    return _save(fig, figdir, "fig19_transition")


def fig_branches(B: dict, Gd: dict, figdir) -> list[Path]:
    """The continued period-1 branches (solid stable, dashed unstable) with their events."""
    fig, ax = figure(1, 1, size=(9.0, 5.4))
    _diagram(ax, Gd["up"], "0.8", None, 1.0)
    _diagram(ax, Gd["down"], "0.8", None, 1.0)
    colors = {"single-sided": COLORS[0], "no-impact": COLORS[2], "double-sided": COLORS[1]}
    marks = {"period-doubling": ("D", COLORS[3]), "fold": ("s", "k"), "grazing": ("^", COLORS[4]),
             "neimark-sacker": ("v", COLORS[5])}
    seen = set()
    for name, results in B.items():
        for r in results:
            br = [b for b in r.branch if b.period == 1]
            if not br:
                continue
            x = np.array([b.value for b in br])
            y = np.array([b.fixed_point[0] for b in br])
            st = np.array([b.stable for b in br])
            k = 0
            while k < len(br) - 1:  # contiguous runs of one stability, drawn as one line
                j = k
                while j + 1 < len(br) and st[j + 1] == st[k]:
                    j += 1
                ax.plot(x[k:j + 2], y[k:j + 2], color=colors[name], lw=1.6, ls="-" if st[k] else "--",
                        label=f"{name} branch" if name not in seen else None)
                seen.add(name)
                k = j + 1
            for e in r.events:
                if e.period != 1:
                    continue
                m, c = marks.get(e.type, ("x", "k"))
                lab = e.type if e.type not in seen else None
                seen.add(e.type)
                ax.plot([e.value], [e.fixed_point[0]], m, color=c, ms=7, mec="k", label=lab, zorder=5)
    ax.plot([], [], color="k", ls="-", label="stable")
    ax.plot([], [], color="k", ls="--", label="unstable")
    ax.set_xlabel(FAV)
    ax.set_ylabel(r"$u$ of the fixed point (Poincaré section)")
    ax.legend(loc="lower right", fontsize=8, ncol=2)
    ax.set_title("Not in the paper: continued period-1 branches (pseudo-arclength) over the diagram of Fig. 17"
                 f"\n{BASE}", fontsize=9.5)
    return _save(fig, figdir, "extra_branches")


def fig_basins(A: dict, figdir) -> list[Path]:
    """Basins of attraction of the coexisting attractors (not in the paper)."""
    from matplotlib.colors import ListedColormap

    fig, ax = figure(1, 1, size=(7.6, 5.4))
    atts = A["attractors"]
    cols = [MOTION_COLOR.get(a["motion"], COLORS[6]) for a in atts]
    shade = []
    for i, c in enumerate(cols):
        shade.append(c if cols.index(c) == i else COLORS[(3 + i) % len(COLORS)])
    cmap = ListedColormap(["white"] + shade)
    lab = A["labels"] + 1
    u, v = A["u"], A["v"]
    ax.imshow(lab, origin="lower", extent=(u[0], u[-1], v[0], v[-1]), cmap=cmap, vmin=-0.5,
              vmax=len(atts) + 0.5, aspect="auto", interpolation="nearest", alpha=0.55)
    for i, a in enumerate(atts):
        pts = a["points"][-64:]
        ax.plot(pts[:, 0], pts[:, 1], "o", color=shade[i], mec="k", ms=7,
                label=f"{_att_label(a)}: basin {100 * a['basin_fraction']:.1f}%")
    _bounds(ax)
    ax.set_xlabel(r"$u(0)$")
    ax.set_ylabel(r"$\dot u(0)$")
    ax.legend(loc="upper left", fontsize=8, framealpha=0.9)
    ax.set_title(f"Not in the paper: basins of attraction ({len(u)}×{len(v)} initial states at t = 0)\n"
                 f"{param_text(A['params'])}; markers: Poincaré points", fontsize=9.5)
    return _save(fig, figdir, "extra_basins")
