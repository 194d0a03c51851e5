"""``gearsym derive --out DIR [--no-pdf]``: write the SymPy derivation as LaTeX (and a PDF)."""

from __future__ import annotations

import argparse
import sys

from .common import add_force_option, check_writable_dir, guard_output


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``derive`` sub-command."""
    p = sub.add_parser(
        "derive",
        help="write the symbolic derivation to DIR/gear_pair.tex and compile DIR/gear_pair.pdf",
    )
    p.add_argument("--out", default="derivations", metavar="DIR", help="output folder (default: derivations)")
    p.add_argument("--no-pdf", action="store_true", help="write the .tex only, do not run LaTeX")
    p.add_argument("--config", metavar="FILE.toml", help="read options from a TOML file")
    add_force_option(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write the .tex (atomically) and, unless --no-pdf, compile it when a LaTeX engine exists."""
    out = check_writable_dir(args.out)
    tex_p = guard_output(out / "gear_pair.tex", "derivation", args.force)
    if not args.no_pdf:  # the PDF is gearsym's when the .tex beside it is
        from ..fileio import output_kind

        guard_output(out / "gear_pair.pdf", "derivation", args.force,
                     ours=output_kind(tex_p) == "derivation")
    from ..symbolic.derivation import compile_pdf, latex_engine, write_latex

    tex = write_latex(out)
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
