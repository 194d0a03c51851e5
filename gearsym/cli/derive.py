"""``gearsym derive --out DIR [--no-pdf] [--config FILE]``: write the SymPy derivation as LaTeX (and a PDF).

Without a model file (or with the paper's shorthand) it is the paper's model, written to
``DIR/gear_pair.tex``; a ``[model]`` table beyond the shorthand writes that model's derivation to
``DIR/<structure name>.tex`` (:func:`gearsym.symbolic.derivation.derivation_name`); a model without a
name of its own (``gear``, ``model``) is written to ``DIR/<config file stem>.tex``.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from .common import add_force_option, add_io_options, check_writable_dir, emit, guard_output, written


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``derive`` sub-command."""
    p = sub.add_parser(
        "derive",
        help="write the symbolic derivation to DIR/gear_pair.tex (another model: DIR/NAME.tex) and compile the PDF",
    )
    p.add_argument("--out", default="derivations", metavar="DIR", help="output folder (default: derivations)")
    p.add_argument("--no-pdf", action="store_true", help="write the .tex only, do not run LaTeX")
    add_io_options(p)
    add_force_option(p, figures=False)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write the .tex (atomically) and, unless --no-pdf, compile it when a LaTeX engine exists."""
    from ..symbolic.derivation import derivation_name, write_latex
    from ..symbolic.document import compile_pdf, latex_engine

    model = getattr(args, "model_spec", None)
    out = check_writable_dir(args.out)
    name = derivation_name(model)
    if model is not None and model.structure.name in ("gear", "model") and getattr(args, "config", None):
        # an unnamed model of a file: the file's stem keeps the derivations of several files apart
        stem = re.sub(r"[^A-Za-z0-9_-]", "_", Path(args.config).stem) or "model"
        name = ("model_" + stem if stem == "gear_pair" else stem) + ".tex"
    tex_p = guard_output(out / name, "derivation", args.force)
    if not args.no_pdf:  # the PDF is gearsym's when the .tex beside it is
        from ..fileio import output_kind

        guard_output((out / name).with_suffix(".pdf"), "derivation", args.force,
                     ours=output_kind(tex_p) == "derivation")
    files = {"tex": str(write_latex(out, name, model=model))}
    result = {"files": files, "pdf": "skipped (--no-pdf)" if args.no_pdf else "written"}
    status = 0
    if not args.no_pdf and latex_engine() is None:
        result["pdf"] = "skipped: no LaTeX engine found (latexmk or pdflatex)"
    elif not args.no_pdf:
        try:
            compile_pdf(Path(files["tex"]))
            files["pdf"] = str(Path(files["tex"]).with_suffix(".pdf"))
        except RuntimeError as exc:
            sys.stderr.write(f"gearsym derive: {exc}\n")
            result["pdf"] = "failed"
            status = 1
    text = written(files) + ("" if "pdf" in files or args.no_pdf else f"\nPDF {result['pdf']}")
    emit(result, args.json, text)
    return status
