"""Shared figure style and saving: one look for every figure, written atomically and reproducibly;
the labels and contact boundaries every figure takes from its model.

``savefig`` writes PNG, PDF or SVG (by the file's extension; and the PDF beside a PNG when asked)
through :func:`gearsym.fileio.atomic_write`, so that an interrupted run never leaves a half-written
figure, and strips creation dates and software names from the metadata so that the same data give
the same bytes.

:func:`label` is the one mapping of parameter, measure and state names to axis labels (the
paper's symbols, a model's own SymPy symbols); :func:`u_boundaries` and
:func:`draw_u_boundaries` give and draw a one-coordinate model's contact boundaries from its
elements' gaps and directions (u = +-1 only for the paper's model); :func:`fit_title` breaks a
title so that it stays inside the figure.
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

    s = as_model(params).structure
    parts = [f"${PARAM_TEX.get(k) or sp.latex(s.symbol(k))}={v:g}$"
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


# -- labels and boundaries from the model --------------------------------------------------------

#: Typeset symbols of the paper's parameter names, the one mapping every figure's labels use
#: (any other parameter is typeset as its model's own SymPy symbol, see :func:`label`).
PARAM_TEX = {"xi": r"\xi", "k1": "k_1", "omega": r"\omega", "f_e": "f_e", "f_av": r"f_{av}", "phi": r"\varphi"}

#: Labels of the response measures (:data:`gearsym.numeric.sweeps.response.MEASURES`); ``{u}``
#: is the model's coordinate, typeset.
MEASURE_LABELS = {
    "u_p2p": "peak-to-peak {u}", "u_rms": "RMS of {u}", "u_rms_ac": "RMS of {u} about its mean",
    "u_mean": "mean of {u}", "u_min": "minimum of {u}", "u_max": "maximum of {u}",
    "force_max": "maximum mesh force", "force_min": "minimum mesh force",
    "force_rms": "RMS mesh force", "force_mean": "mean mesh force",
    "dynamic_factor": "dynamic factor", "contact_fraction": "fraction of time in contact",
    "impacts_per_period": "impacts per period",
}


def _mathrm(name: str) -> str:
    """``name`` as upright mathtext (underscores kept as characters)."""
    return r"\mathrm{" + name.replace("_", r"\_") + "}"


def _coordinate_tex(name: str) -> str:
    import sympy as sp

    return sp.latex(sp.Symbol(name))


def label(name: str, model=None) -> str:
    """The axis label of a parameter, response measure or state component ``name`` of ``model``.

    The paper's parameters are their symbols (:data:`PARAM_TEX`), a model's other parameters its
    own SymPy symbols, the measures :data:`MEASURE_LABELS`, a coordinate ``q`` and its velocity
    ``q'`` the typeset coordinate and its dot; anything else is printed upright as given.

    >>> label("f_av"), label("u_p2p"), label("u'")
    ('$f_{av}$', 'peak-to-peak $u$', '$\\\\dot u$')
    """
    coords = ("u",)
    s = None
    if model is not None:
        from ..model.convert import as_model

        s = as_model(model).structure
        coords = s.coordinates
    if name in PARAM_TEX:
        return f"${PARAM_TEX[name]}$"
    if s is not None and name in s.parameters:
        import sympy as sp

        return f"${sp.latex(s.symbol(name))}$"
    if name in MEASURE_LABELS:
        return MEASURE_LABELS[name].format(u=f"${_coordinate_tex(coords[0])}$")
    base = name[:-1] if name.endswith("'") else name
    if base in coords or (s is None and base == "u"):
        if base == "u":  # the paper's coordinate: the labels its figures have always had
            return LABEL_V if name.endswith("'") else LABEL_U
        tex = _coordinate_tex(base)
        return rf"$\dot{{{tex}}}$" if name.endswith("'") else f"${tex}$"
    return f"${_mathrm(name)}$"


def deflection_label(element: str, dot: bool = False) -> str:
    """The deflection delta of the clearance element named ``element`` (or its rate), typeset.

    >>> deflection_label("bearing_g")
    '$\\\\delta_{\\\\mathrm{bearing\\\\_g}}$'
    """
    d = r"\dot\delta" if dot else r"\delta"
    return f"${d}_{{{_mathrm(element)}}}$"


def element_geometry(model) -> list[tuple[str, tuple[float, ...], float, float]]:
    """(name, direction l_e, b+, b-) of every clearance element of ``model``, as numbers.

    The deflection is delta_e = l_e . q; the element is in contact on its drive side where
    delta_e > b+ and on its back side where delta_e < -b-.  Evaluated from the model's own
    element expressions at its parameter values.

    >>> from gearsym import GearParams
    >>> element_geometry(GearParams())
    [('mesh', (1.0,), 1.0, 1.0)]
    """
    from ..model.convert import as_model

    m = as_model(model)
    s = m.structure
    at = dict(zip(s.symbols, m.values))

    def num(x) -> float:
        import sympy as sp

        return float(sp.sympify(x).subs(at))

    return [(e.name, tuple(num(c) for c in e.direction), num(e.gap_drive), num(e.gap_back))
            for e in s.elements]


def u_boundaries(model) -> list[tuple[float, str]]:
    """The contact boundaries of a one-coordinate model in its coordinate, ascending:
    (u, "<element> drive side" / "<element> back side"); u = b+/l and u = -b-/l of each element.

    >>> from gearsym import GearParams
    >>> u_boundaries(GearParams())
    [(-1.0, 'mesh back side'), (1.0, 'mesh drive side')]
    """
    out = []
    for name, (l, *rest), bp, bm in element_geometry(model):
        if rest or l == 0:
            raise ValueError("u_boundaries needs a one-coordinate model")
        out += [(bp / l, f"{name} drive side"), (-bm / l, f"{name} back side")]
    return sorted(out)


def draw_u_boundaries(model, axes_vertical=(), axes_horizontal=(), color="0.4", ls="--",
                      lw=0.8) -> None:
    """The contact boundaries of ``model`` (:func:`u_boundaries`) as lines: vertical on the
    axes whose abscissa is u, horizontal on those whose ordinate is u.  Each line's ``gid``
    names its element and side; with more than one element every line is also labelled with
    its element's name (one element: the figure shows what it always has)."""
    bounds = u_boundaries(model)
    several = len({w.rsplit(" ", 2)[0] for _, w in bounds}) > 1
    for u, what in bounds:
        for ax in axes_vertical:
            ax.axvline(u, color=color, ls=ls, lw=lw, gid=f"boundary: {what}")
            if several:
                ax.text(u, 1.0, " " + what.rsplit(" ", 2)[0], transform=ax.get_xaxis_transform(),
                        rotation=90, va="top", ha="right", fontsize=7, color="0.3")
        for ax in axes_horizontal:
            ax.axhline(u, color=color, ls=ls, lw=lw, gid=f"boundary: {what}")
            if several:
                ax.text(1.0, u, what.rsplit(" ", 2)[0] + " ", transform=ax.get_yaxis_transform(),
                        va="bottom", ha="right", fontsize=7, color="0.3")


def fit_title(fig, text, *, ax=None, fontsize=None, margin: float | None = None, **kw):
    """Set ``text`` as the title of ``ax`` (or the figure's suptitle) broken at ", " and at
    "; " so that every line fits in ``margin`` of the figure's width; returns the Text.

    Widths are measured with the figure's renderer in the title's own font, so a line that
    fits here fits in the saved file.  The default margin is 0.94 for a suptitle (centred on
    the figure) and 0.84 for an axes' title, which is centred on its axes, shifted from the
    figure's centre by the difference of the tick labels' widths left and right."""
    if margin is None:
        margin = 0.94 if ax is None else 0.84
    def make(t):
        if ax is not None:
            return ax.set_title(t, fontsize=fontsize, **kw) if fontsize else ax.set_title(t, **kw)
        return fig.suptitle(t, fontsize=fontsize, **kw) if fontsize else fig.suptitle(t, **kw)

    art = make(text)
    renderer = fig.canvas.get_renderer()
    limit = margin * fig.bbox.width

    def width(t: str) -> float:
        art.set_text(t)
        return art.get_window_extent(renderer).width

    if width(text) <= limit:
        art.set_text(text)
        return art
    lines = []
    for line in text.split("\n"):
        if width(line) <= limit:
            lines.append(line)
            continue
        parts = _split_keep(line)
        cur = ""
        for p in parts:
            trial = cur + p
            if cur and width(trial.rstrip()) > limit:
                lines.append(cur.rstrip())
                cur = p.lstrip()
            else:
                cur = trial
        lines.append(cur.rstrip())
    art.set_text("\n".join(lines))
    return art


def _split_keep(line: str) -> list[str]:
    """``line`` cut after every ", " and "; " outside $...$ (the separators kept)."""
    parts, cur, math = [], "", False
    i = 0
    while i < len(line):
        c = line[i]
        cur += c
        if c == "$":
            math = not math
        elif not math and c in ",;" and i + 1 < len(line) and line[i + 1] == " ":
            cur += " "
            i += 1
            parts.append(cur)
            cur = ""
        i += 1
    if cur:
        parts.append(cur)
    return parts
