"""The README's tutorial runs as written: its console lines through the CLI, its Python blocks in order."""

import re
import shlex
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
TUTORIAL = README[README.index("## Tutorial"):README.index("## How to cite")]
BLOCKS = re.findall(r"```(console|python)\n(.*?)```", TUTORIAL, flags=re.S)


def test_tutorial_has_both_kinds_of_block():
    kinds = {k for k, _ in BLOCKS}
    assert kinds == {"console", "python"} and len(BLOCKS) >= 12


def test_tutorial_runs_as_written(tmp_path, monkeypatch, capsys):
    from gearsym.cli import main

    monkeypatch.chdir(tmp_path)
    (tmp_path / "gearsym" / "examples").mkdir(parents=True)
    for name in ("paper.toml", "spur_gear.toml"):
        (tmp_path / "gearsym" / "examples" / name).write_text(
            (ROOT / "gearsym" / "examples" / name).read_text())
    namespace: dict = {}
    for kind, body in BLOCKS:
        if kind == "python":
            exec(compile(body, "README.md", "exec"), namespace)  # the README's own code, not user input
            continue
        for line in body.splitlines():
            if not line.startswith("$ "):
                continue
            argv = shlex.split(line[2:])
            assert argv[0] == "gearsym"
            try:
                code = main(argv[1:])
            except SystemExit as exc:  # pragma: no cover - argparse
                code = exc.code
            assert code == 0, f"{line!r} exited {code}: {capsys.readouterr().err}"
    for f in ("sweep.npz", "sweep.json", "sweep.png", "hysteresis.png", "map.png", "branch.png",
              "basins.png", "no_impact.png", "response.png", "regimes.png", "spur.png", "sweep_py.npz", "derivations/gear_pair.tex"):
        assert (tmp_path / f).is_file(), f


@pytest.mark.parametrize("line", [ln for ln in README.splitlines() if ln.startswith("| `gearsym ")])
def test_command_table_names_real_commands(line):
    from gearsym.cli import build_parser

    name = line.split("`")[1].split()[1]
    sub = next(a for a in build_parser()._actions if a.__class__.__name__ == "_SubParsersAction")
    assert name in sub.choices, name
