"""The generated LaTeX: deterministic, up to date with the committed file, CLI behaviour."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from gearsym.cli import main
from gearsym.symbolic.derivation import build_derivation
from gearsym.symbolic.document import prose

REPO = Path(__file__).resolve().parents[2]
COMMITTED = REPO / "derivations" / "gear_pair.tex"


def test_all_steps_checked_pass():
    assert all(ok for _, ok, _ in build_derivation().checks())


def test_tex_matches_committed(tmp_path):
    assert main(["derive", "--out", str(tmp_path), "--no-pdf"]) == 0
    new = (tmp_path / "gear_pair.tex").read_bytes()
    assert COMMITTED.exists(), "derivations/gear_pair.tex is not committed"
    assert new == COMMITTED.read_bytes(), "derivations/gear_pair.tex is stale: run gearsym derive --out derivations"


def test_tex_deterministic_across_hash_seeds(tmp_path):
    """A process with another string-hash seed writes the same bytes as the committed file."""
    env = dict(os.environ, PYTHONHASHSEED="12345")
    code = f"from gearsym.cli import main; raise SystemExit(main(['derive', '--out', {str(tmp_path)!r}, '--no-pdf']))"
    subprocess.run([sys.executable, "-c", code], check=True, env=env, capture_output=True)
    out = (tmp_path / "gear_pair.tex").read_bytes()
    assert out == COMMITTED.read_bytes()
    text = out.decode()
    assert "\\date{}" in text and "\\documentclass" in text and str(tmp_path) not in text


def test_unwritable_dir(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["derive", "--out", str(f), "--no-pdf"]) == 2
    assert "not a folder" in capsys.readouterr().err


def test_prose_escapes():
    assert prose("50% & #") == r"50\% \& \#"
    assert prose("`a_b`") == r"\texttt{a\_b}"


@pytest.mark.parametrize("word", ["the", "is", "a"])
def test_prose_leaves_words(word):
    assert prose(word) == word
