"""The contract, kept (issue 23 item 6): figures never clobber a file without ``--force``, the
``--force`` help promises only what the command has, and Ctrl-C (exit 130) says what it kept.

The figure rule is checked on every figure-writing option of every command, found by walking the
parsers (a command added later with a ``--plot`` is in the table or the walk test fails).
"""

from __future__ import annotations

import os

import pytest
from test_contract import run_cli, subparsers  # tests/cli/test_contract.py: the parser walk

from gearsym.cli import CONTRACT
from gearsym.cli.common import FIGURE_EXTENSIONS, OutputFile


#: The smallest valid required options of every command with a figure option (cheap if it ran).
MINIMAL = {
    "simulate": ["--transient", "10", "--periods", "5"],
    "orbit": [],
    "lyapunov": ["--transient", "10", "--periods", "50"],
    "bifurcation": ["--param", "f_av", "--from", "0.08", "--to", "0.09", "--num", "2", "--transient", "5",
                    "--record", "4"],
    "map2d": ["--param", "f_av", "0.08", "0.09", "2", "--param2", "omega", "0.6", "0.62", "2",
              "--periods", "10", "--transient", "5"],
    "continue": ["--from", "0.1", "--to", "0.097"],
    "curve": ["--param", "omega", "--from", "0.61", "--to", "0.612", "--param2", "f_av", "--search", "0.1", "0.07"],
    "attractors": ["--grid", "3", "--transient", "20", "--record", "8"],
    "grazing": [],
    "response": ["--param", "omega", "--from", "0.6", "--to", "0.62", "--num", "2", "--transient", "5",
                 "--record", "4"],
    "regimes": ["--param", "f_av", "0.08", "0.09", "2", "--param2", "omega", "0.6", "0.62", "2",
                "--periods", "5", "--transient", "5", "--loci", "0"],
    "bench": ["--quick", "--no-dask", "--no-peers"],
}


def figure_options() -> list[tuple[str, str]]:
    """(command, option) of every option that writes a figure."""
    out = []
    for cmd, sub in sorted(subparsers().items()):
        for a in sub._actions:
            figure = isinstance(a.type, OutputFile) and a.type.extensions == FIGURE_EXTENSIONS
            if figure or a.metavar == "FILE.png":  # bench --work-precision FILE.png
                out.append((cmd, a.option_strings[-1]))
    return out


FIGURES = figure_options()


def test_every_figure_option_is_in_the_table():
    assert {c for c, _ in FIGURES} == set(MINIMAL)
    assert ("simulate", "--spectrum") in FIGURES and ("bench", "--work-precision") in FIGURES


@pytest.mark.parametrize("cmd,opt", FIGURES, ids=[f"{c}{o}" for c, o in FIGURES])
def test_existing_figure_is_refused_without_force(cmd, opt, capsys, tmp_path):
    """The user's file is kept: exit 2, one line naming it and --force, nothing computed."""
    mine = tmp_path / "mine.png"
    mine.write_bytes(b"my own figure")
    code, out, err = run_cli([cmd, *MINIMAL[cmd], opt, str(mine)], capsys)
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and str(mine) in lines[0] and "--force" in lines[0], err
    assert out == ""  # nothing computed, nothing printed
    assert mine.read_bytes() == b"my own figure"
    assert os.listdir(tmp_path) == ["mine.png"]


@pytest.mark.parametrize("argv", [["orbit"], ["bifurcation", *MINIMAL["bifurcation"]]],
                         ids=["orbit", "bifurcation"])
def test_force_replaces_an_existing_figure(argv, capsys, tmp_path):
    mine = tmp_path / "mine.png"
    mine.write_bytes(b"my own figure")
    code, out, err = run_cli([*argv, "--plot", str(mine), "--force"], capsys)
    assert code == 0, err
    assert mine.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f"wrote {mine}" in out.splitlines()


def test_a_new_figure_needs_no_force(capsys, tmp_path):
    fig = tmp_path / "new.svg"
    code, out, err = run_cli(["orbit", "--plot", str(fig)], capsys)
    assert code == 0 and err == "" and "<svg" in fig.read_text()


@pytest.mark.parametrize("cmd", sorted(subparsers()))
def test_force_help_promises_only_what_the_command_has(cmd):
    """--force's help mentions --resume only where --resume exists, figures only where a figure
    option exists; every command that writes a file has --force."""
    sub = subparsers()[cmd]
    opts = {o: a for a in sub._actions for o in a.option_strings}
    writes = any(a.dest in ("out", "plot", "spectrum", "write_report", "work_precision")
                 for a in sub._actions)
    if not writes:
        assert "--force" not in opts
        return
    assert "--force" in opts, cmd
    text = " ".join(opts["--force"].help.split())
    assert ("--resume" in text) == ("--resume" in opts), (cmd, text)
    assert ("figure" in text) == (cmd in MINIMAL), (cmd, text)


# ---------------------------------------------------------------------------- Ctrl-C: exit 130


def test_130_is_documented_in_help_and_readme():
    from pathlib import Path

    assert "\n  130  interrupted (Ctrl-C)" in CONTRACT
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    assert "| 130 | interrupted (Ctrl-C)" in readme


def test_ctrl_c_before_anything_was_written_says_so(capsys, tmp_path, monkeypatch):
    import gearsym.numeric.maps.orbits as orbits  # the orbit command imports it when it runs

    def interrupt(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(orbits, "find_periodic_orbit", interrupt, raising=True)
    code, out, err = run_cli(["orbit", "--plot", str(tmp_path / "o.png")], capsys)
    assert code == 130 and out == ""
    assert err.strip().splitlines() == ["gearsym: interrupted; nothing was written"]
    assert os.listdir(tmp_path) == []


def test_ctrl_c_in_a_chunked_sweep_names_the_finished_chunks(capsys, tmp_path, monkeypatch):
    """Interrupted after the first chunk is written: the message names it and --resume, and
    --resume then finishes the run with the uninterrupted result."""
    from gearsym.numeric.sweeps import storage
    from gearsym.numeric.sweeps.sweep import Sweep

    argv = ["bifurcation", "--param", "f_av", "--from", "0.06", "--to", "0.09", "--num", "3",
            "--transient", "5", "--record", "3", "--chunk-size", "1"]
    write = storage.Checkpoint.write

    def write_then_interrupt(self, branch, index, arrays):
        write(self, branch, index, arrays)
        raise KeyboardInterrupt

    monkeypatch.setattr(storage.Checkpoint, "write", write_then_interrupt)
    out_p = tmp_path / "s.npz"
    code, out, err = run_cli([*argv, "--out", str(out_p)], capsys)
    chunks = sorted(os.listdir(tmp_path / "s.npz.chunks"))
    assert code == 130 and out == "" and len(chunks) == 1
    (line,) = err.strip().splitlines()
    assert "finished work is kept on disk: 1 file written" in line
    assert chunks[0] in line and "--resume" in line
    monkeypatch.setattr(storage.Checkpoint, "write", write)
    assert run_cli([*argv, "--out", str(out_p), "--resume"], capsys)[0] == 0
    assert run_cli([*argv, "--out", str(tmp_path / "whole.npz")], capsys)[0] == 0
    a, b = Sweep.load(out_p), Sweep.load(tmp_path / "whole.npz")
    assert (a.points.tobytes(), a.period.tolist()) == (b.points.tobytes(), b.period.tolist())


def test_ctrl_c_after_a_command_that_wrote_files_does_not_count_them(capsys, tmp_path, monkeypatch):
    """The record starts with each command: an earlier command's files are not 'kept' by this one."""
    import gearsym.numeric.maps.orbits as orbits  # the orbit command imports it when it runs

    assert run_cli(["orbit", "--plot", str(tmp_path / "first.png")], capsys)[0] == 0

    def interrupt(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(orbits, "find_periodic_orbit", interrupt, raising=True)
    code, _, err = run_cli(["orbit"], capsys)
    assert code == 130 and "nothing was written" in err
