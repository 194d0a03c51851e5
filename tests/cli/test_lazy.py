"""The CLI imports a command's modules only when that command runs (issue 21, item 4).

``gearsym --help`` and ``gearsym --version`` are built from :data:`gearsym.cli.COMMANDS` alone:
no numpy, SciPy, numba or SymPy is imported.  The table's summaries are the ``help=`` each command
module registers (what the full parser, the docs and the CLI reference show), so they cannot drift.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

import pytest

from gearsym.cli import COMMANDS, build_parser

HEAVY = ("numpy", "scipy", "numba", "sympy")


def _subparsers(parser: argparse.ArgumentParser) -> argparse._SubParsersAction:
    return next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))


def test_table_matches_the_registered_commands():
    full = _subparsers(build_parser())
    assert [name for name, _, _ in COMMANDS] == list(full.choices)
    helps = {a.dest: a.help for a in full._choices_actions}
    for name, _, summary in COMMANDS:
        assert summary == helps[name], name


def test_lazy_parser_builds_only_the_command_run():
    lazy = _subparsers(build_parser("orbit"))
    full = _subparsers(build_parser())
    assert lazy.choices["orbit"].format_help() == full.choices["orbit"].format_help()
    # the others are placeholders: no options of theirs
    assert "--param" not in lazy.choices["bifurcation"].format_help()
    top = build_parser("").format_help()
    assert top == build_parser().format_help()


def _run(code: str, env: dict | None = None) -> str:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                         env={**os.environ, **(env or {})})
    assert out.returncode == 0, out.stderr
    return out.stdout


@pytest.mark.parametrize("argv", [["--help"], ["--version"], [], ["orbt"], ["cache", "info"]])
def test_help_and_version_import_no_numeric_stack(argv, tmp_path):
    code = ("import sys, contextlib, io\nfrom gearsym.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):\n"
            f"    try: main({argv!r})\n    except SystemExit: pass\n"
            f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))")
    assert _run(code, {"GEARSYM_CACHE_DIR": str(tmp_path)}).strip() == "[]"


def test_cache_info_and_clear(tmp_path):
    from gearsym.cli import main

    root = tmp_path / "c"
    (root / "models").mkdir(parents=True)
    (root / "models" / "x.json").write_text("{}")
    (root / "numba").mkdir()
    (root / "numba" / "k.nbi").write_bytes(b"123")
    (root / "mine.txt").write_text("the user's")
    env = {"GEARSYM_CACHE_DIR": str(root)}
    info = json.loads(_run("from gearsym.cli import main; raise SystemExit(main(['cache', 'info', '--json']))", env))
    assert info["path"] == str(root)
    assert info["parts"]["models"] == {"files": 1, "bytes": 2}
    assert info["parts"]["numba"] == {"files": 1, "bytes": 3}
    text = _run("from gearsym.cli import main; raise SystemExit(main(['cache', 'info']))", env)
    assert str(root) in text and "models/" in text
    _run("from gearsym.cli import main; raise SystemExit(main(['cache', 'clear']))", env)
    assert not (root / "models").exists() and not (root / "numba").exists()
    assert (root / "mine.txt").read_text() == "the user's"
