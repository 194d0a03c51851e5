"""The generated derivation compiles to PDF (CI installs a LaTeX engine, so there it must run)."""

import os

import pytest

from gearsym.symbolic.derivation import write_latex
from gearsym.symbolic.document import compile_pdf, latex_engine


def _need_latex(present: bool) -> None:
    """Skip without a LaTeX engine, except on CI, which must have one."""
    if not present:
        if os.environ.get("CI") == "true":
            pytest.fail("CI must have a LaTeX engine (.ci/run installs one): the PDF is part of the product")
        pytest.skip("no LaTeX engine on this machine; CI compiles the document")


def test_derivation_compiles_to_pdf(tmp_path):
    _need_latex(latex_engine() is not None)
    tex = write_latex(tmp_path)
    pdf = compile_pdf(tex)
    data = pdf.read_bytes()
    assert data.startswith(b"%PDF") and data.rstrip().endswith(b"%%EOF") and len(data) > 50_000
    text = tex.read_text()
    for title in ("torsional", "Saltation", "Grazing", "Sliding", "Corrections"):
        assert title.lower() in text.lower(), title


def test_general_model_derivation_compiles_to_pdf(tmp_path):
    """The derivation of the example model with S != I compiles too."""
    import tomllib
    from pathlib import Path

    from gearsym.model.toml import model_from_table

    _need_latex(latex_engine() is not None)
    example = Path(__file__).resolve().parents[2] / "gearsym" / "examples" / "gear_general.toml"
    model = model_from_table(tomllib.loads(example.read_text())["model"])
    tex = write_latex(tmp_path, model=model)
    assert tex.name == "gear.tex"
    data = compile_pdf(tex).read_bytes()
    assert data.startswith(b"%PDF") and data.rstrip().endswith(b"%%EOF")


def test_two_harmonic_derivation_stays_in_the_margins(tmp_path):
    """The fields of the two-harmonic example (regions 1 and 3: a sum and a product of two
    stiffness harmonics) are broken over lines: LaTeX reports no overfull line (issue 23 item 7)."""
    import shutil
    import subprocess
    import tomllib
    from pathlib import Path

    from gearsym.model.toml import model_from_table

    _need_latex(shutil.which("pdflatex") is not None)
    example = Path(__file__).resolve().parents[2] / "gearsym" / "examples" / "gear_general.toml"
    model = model_from_table(tomllib.loads(example.read_text())["model"])
    tex = write_latex(tmp_path, model=model)
    assert "\\begin{aligned}" in tex.read_text()  # the long field entries are broken
    subprocess.run(["pdflatex", "-interaction=nonstopmode", "-halt-on-error", tex.name], cwd=tmp_path,
                   capture_output=True, timeout=300, check=True)
    log = tex.with_suffix(".log").read_text(errors="replace")
    assert "Overfull \\hbox" not in log, [ln for ln in log.splitlines() if "Overfull" in ln]
