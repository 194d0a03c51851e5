"""``gearsym derive --out DIR [--no-pdf] [--config FILE]``: write the SymPy derivation as LaTeX (and a PDF).

Without a model file (or with the paper's shorthand) it is the paper's model, written to
``DIR/gear_pair.tex``; a ``[model]`` table beyond the shorthand writes that model's derivation to
``DIR/<structure name>.tex`` (:func:`gearsym.symbolic.derivation.derivation_name`).
"""

from __future__ import annotations

import argparse
import sys

from .common import check_writable_dir


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``derive`` sub-command."""
    p = sub.add_parser(
        "derive",
        help="write the symbolic derivation to DIR/gear_pair.tex (another model: DIR/NAME.tex) and compile the PDF",
    )
    p.add_argument("--out", default="derivations", metavar="DIR", help="output folder (default: derivations)")
    p.add_argument("--no-pdf", action="store_true", help="write the .tex only, do not run LaTeX")
    p.add_argument("--config", metavar="FILE.toml", help="read options and a [model] table from a TOML file")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write the .tex (atomically) and, unless --no-pdf, compile it when a LaTeX engine exists."""
    out = check_writable_dir(args.out)
    from ..symbolic.derivation import compile_pdf, latex_engine, write_latex

    tex = write_latex(out, model=getattr(args, "model_spec", None))
    sys.stdout.write(f"wrote {tex}\n")
    if args.no_pdf:
        return 0
    if latex_engine() is None:
        sys.stdout.write("no LaTeX engine found (latexmk or pdflatex); skipped the PDF\n")
        return 0
    try:
        pdf = compile_pdf(tex)
    except RuntimeError as exc:
        sys.stderr.write(f"gearsym derive: {exc}\n")
        return 1
    sys.stdout.write(f"wrote {tex.with_suffix('.pdf') if pdf else pdf}\n")
    return 0
