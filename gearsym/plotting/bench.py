"""The bench's figure: the work-precision diagram of ``gearsym bench --work-precision``
(:func:`gearsym.numeric.bench.run_work_precision`'s curves).
"""

from __future__ import annotations

from pathlib import Path

from ..fileio import atomic_write


def plot_work_precision(wp: dict, path) -> Path:
    """The work-precision diagram (log-log, one curve per method) as a PNG at ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.0, 4.8))
    marks = {"gearsym": "o-", "SciPy DOP853 + events": "s--", "diffrax Dopri8": "^-.",
             "diffrax Dopri8 + events": "v:"}
    for name, pts in wp["curves"].items():  # joined in the order of the settings (tolerance)
        ax.loglog([q["seconds_per_period"] for q in pts], [max(q["error"], 1e-17) for q in pts],
                  marks.get(name, "x-"), label=name)
    ax.axhspan(1e-12, 1e-6, color="0.92", zorder=0)
    ax.set_xlabel("wall seconds per trajectory-period")
    ax.set_ylabel("max |Poincaré point - mpmath reference|")
    ax.set_title(f"work-precision, paper model: {len(wp['loads']) - 1} periodic attractors x "
                 f"{wp['periods']} periods\n+ chaotic f_av={wp['loads'][-1]:g}: "
                 f"{wp.get('chaotic_windows', 1)} windows x {wp['chaotic_periods']} periods", fontsize=9)
    ax.grid(True, which="major", alpha=0.4)
    ax.legend(fontsize=8)
    fig.tight_layout()
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=120)
    plt.close(fig)
    p = Path(path)
    atomic_write(p, buf.getvalue())
    return p

