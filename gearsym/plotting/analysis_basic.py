"""Figures of single results: a trajectory's phase diagram with its Poincaré points."""

from __future__ import annotations

from .style import COLORS, LABEL_U, LABEL_V, figure, param_text, savefig


def plot_trajectory(tr, path, pdf: bool = False):
    """Phase diagram (u, u') of a :class:`~gearsym.numeric.flow.Trajectory`, boundaries dashed."""
    fig, ax = figure(size=(5.6, 4.2))
    s = tr.samples
    if s.size:
        ax.plot(s[:, 1], s[:, 2], color=COLORS[0], lw=0.7, label="trajectory")
    ax.plot(tr.poincare[:, 0], tr.poincare[:, 1], "o", ms=3.5, color=COLORS[1], label="Poincaré points")
    for b in (-1, 1):
        ax.axvline(b, color="0.4", ls="--", lw=0.8)
    ax.set_xlabel(LABEL_U)
    ax.set_ylabel(LABEL_V)
    ax.set_title(f"{tr.motion}, {tr.mapping or 'no crossing'}\n{param_text(tr.params)}")
    ax.legend(loc="best")
    return savefig(fig, path, pdf=pdf)
