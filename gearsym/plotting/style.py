"""Shared figure style and saving: one look for every figure, written atomically and reproducibly.

``savefig`` writes PNG, PDF or SVG (by the file's extension; and the PDF beside a PNG when asked)
through :func:`gearsym.fileio.atomic_write`, so that an interrupted run never leaves a half-written
figure, and strips creation dates and software names from the metadata so that the same data give
the same bytes.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..fileio import atomic_write  # noqa: E402

RC = {
    "figure.dpi": 110,
    "savefig.dpi": 160,
    "font.size": 10,
    "axes.titlesize": 10.5,
    "axes.labelsize": 10.5,
    "legend.fontsize": 8.5,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "axes.grid": True,
    "grid.alpha": 0.25,
    "lines.linewidth": 1.0,
    "figure.constrained_layout.use": True,
    "svg.hashsalt": "gearsym",
}
COLORS = ("#1f4e9a", "#c0392b", "#2e8b57", "#8e44ad", "#d68910", "#17a589", "#555555")
LABEL_U = r"$u$"
LABEL_V = r"$\dot u$"


def figure(nrows: int = 1, ncols: int = 1, size=(6.4, 4.2), **kw):
    """A new (fig, axes) in the gearsym style."""
    with plt.rc_context(RC):
        fig, ax = plt.subplots(nrows, ncols, figsize=size, **kw)
    return fig, ax


def apply_style() -> None:
    """Make RC the current matplotlib defaults."""
    plt.rcParams.update(RC)


def param_text(params, skip=()) -> str:
    """A compact parameter line for titles, e.g. ``xi=0.024, k1=0.06, omega=0.61, f_e=0.25``."""
    import sympy as sp

    from ..model.convert import as_model

    names = {"xi": r"\xi", "k1": "k_1", "omega": r"\omega", "f_e": "f_e", "f_av": r"f_{av}", "phi": r"\varphi"}
    s = as_model(params).structure
    parts = [f"${names.get(k) or sp.latex(s.symbol(k))}={v:g}$"
             for k, v in params.as_dict().items() if k not in skip]
    return ", ".join(parts)


#: Metadata removed per format (each writer accepts only its own keys), for reproducible bytes.
_NO_METADATA = {
    "png": {"Software": None},
    "pdf": {"CreationDate": None, "Producer": None, "Creator": None},
    "svg": {"Date": None, "Creator": None},
}


def savefig(fig, path, pdf: bool = False) -> list[Path]:
    """Save ``fig`` to ``path`` (.png, .pdf or .svg) and, with ``pdf``, the same name with .pdf; close it.

    >>> import os, tempfile
    >>> fig, ax = figure()
    >>> [p.suffix for p in savefig(fig, os.path.join(tempfile.mkdtemp(), "f.svg"))]
    ['.svg']
    """
    path = Path(path)
    out = [path]
    if pdf and path.suffix.lower() != ".pdf":
        out.append(path.with_suffix(".pdf"))
    for p in out:
        fmt = p.suffix.lstrip(".").lower()
        if fmt not in _NO_METADATA:
            from ..errors import InputError

            raise InputError(f"figure {str(p)!r}: give a file name ending in .png, .pdf or .svg")
        meta = _NO_METADATA[fmt]
        with plt.rc_context(RC):
            atomic_write(p, lambda fh: fig.savefig(fh, format=fmt, metadata=meta))
    plt.close(fig)
    return out
