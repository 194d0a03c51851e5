"""The generated derivation compiles to PDF (CI installs a LaTeX engine, so there it must run)."""

import os

import pytest

from gearsym.symbolic.derivation import compile_pdf, latex_engine, write_latex


def test_derivation_compiles_to_pdf(tmp_path):
    if latex_engine() is None:
        if os.environ.get("CI") == "true":
            pytest.fail("CI must have a LaTeX engine (.ci/run installs one): the PDF is part of the product")
        pytest.skip("no LaTeX engine on this machine; CI compiles the document")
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

    if latex_engine() is None:
        if os.environ.get("CI") == "true":
            pytest.fail("CI must have a LaTeX engine (.ci/run installs one): the PDF is part of the product")
        pytest.skip("no LaTeX engine on this machine; CI compiles the document")
    example = Path(__file__).resolve().parents[2] / "gearsym" / "examples" / "gear_general.toml"
    model = model_from_table(tomllib.loads(example.read_text())["model"])
    tex = write_latex(tmp_path, model=model)
    assert tex.name == "gear.tex"
    data = compile_pdf(tex).read_bytes()
    assert data.startswith(b"%PDF") and data.rstrip().endswith(b"%%EOF")
