"""The README and the docs' tutorial run as written.

* The tutorial (``docs/getting-started.md``, section "Tutorial"): its console lines through the
  CLI, its Python blocks in order.
* The README's first run and the command of each paragraph of its "Examples" section, and that
  section has a paragraph for every shipped ``gearsym/examples/*.toml``.
* The README's test command is the one ``.ci/run`` runs; the command table of
  ``docs/command-line.md`` names real commands.
"""

import re
import shlex
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
GETTING_STARTED = (ROOT / "docs" / "getting-started.md").read_text()
COMMAND_LINE = (ROOT / "docs" / "command-line.md").read_text()


def section(text: str, title_prefix: str) -> str:
    """The ``## <title_prefix>...`` section of ``text``, up to the next ``## `` heading."""
    start = text.index("\n## " + title_prefix)
    end = text.find("\n## ", start + 4)
    return text[start:] if end < 0 else text[start:end]


TUTORIAL = section(GETTING_STARTED, "Tutorial")
BLOCKS = re.findall(r"```(console|python)\n(.*?)```", TUTORIAL, flags=re.S)


def run_line(line: str, capsys) -> None:
    """One ``gearsym ...`` command line through the CLI; it must exit 0."""
    from gearsym.cli import main

    argv = shlex.split(line)
    assert argv[0] == "gearsym"
    try:
        code = main(argv[1:])
    except SystemExit as exc:  # pragma: no cover - argparse
        code = exc.code
    assert code == 0, f"{line!r} exited {code}: {capsys.readouterr().err}"


def copy_examples(tmp_path: Path) -> None:
    (tmp_path / "gearsym" / "examples").mkdir(parents=True)
    for f in (ROOT / "gearsym" / "examples").glob("*.toml"):
        (tmp_path / "gearsym" / "examples" / f.name).write_text(f.read_text())


def test_tutorial_has_both_kinds_of_block():
    kinds = {k for k, _ in BLOCKS}
    assert kinds == {"console", "python"} and len(BLOCKS) >= 12


def test_tutorial_runs_as_written(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    copy_examples(tmp_path)
    namespace: dict = {}
    for kind, body in BLOCKS:
        if kind == "python":
            exec(compile(body, "getting-started.md", "exec"), namespace)  # the docs' own code, not user input
            continue
        for line in body.splitlines():
            if line.startswith("$ "):
                run_line(line[2:], capsys)
    for f in ("sweep.npz", "sweep.json", "sweep.png", "hysteresis.png", "map.png", "branch.png",
              "basins.png", "no_impact.png", "response.png", "regimes.png", "spur.png", "sweep_py.npz", "derivations/gear_pair.tex"):
        assert (tmp_path / f).is_file(), f


def test_readme_first_run_and_examples_run(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    copy_examples(tmp_path)
    (first,) = re.findall(r"```console\n(.*?)```", section(README, "A first run"), flags=re.S)
    lines = [ln[2:] for ln in first.splitlines() if ln.startswith("$ ")]
    assert len(lines) >= 1
    examples = section(README, "Examples")
    paragraphs = re.split(r"\n- ", examples)[1:]
    for p in paragraphs:
        cmds = re.findall(r"`(gearsym [^`]*)`", p)
        assert cmds, p
        lines += cmds
    for line in lines:
        run_line(line, capsys)
    assert (tmp_path / "sweep.png").is_file()
    # one paragraph per shipped example, each naming its file and running it
    shipped = sorted(f.name for f in (ROOT / "gearsym" / "examples").glob("*.toml"))
    named = sorted(re.match(r"`gearsym/examples/([^`]+)`", p).group(1) for p in paragraphs)
    assert named == shipped
    for p in paragraphs:
        name = re.match(r"`(gearsym/examples/[^`]+)`", p).group(1)
        assert f"--config {name}" in p, name


def test_readme_test_command_is_what_ci_runs():
    quick = re.findall(r"```bash\n(.*?)```", section(README, "Quick start"), flags=re.S)[0].splitlines()
    test_cmd = next(ln for ln in quick if "pytest" in ln)
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert test_cmd in ci


def test_readme_links_the_docs():
    docs = section(README, "Documentation")
    assert "mkdocs serve" in docs and "mkdocs build --strict" in docs
    for target in re.findall(r"\]\(([^)]+)\)", README):
        assert (ROOT / target).is_file(), target


@pytest.mark.parametrize("line", [ln for ln in COMMAND_LINE.splitlines() if ln.startswith("| `gearsym ")])
def test_command_table_names_real_commands(line):
    from gearsym.cli import build_parser

    name = line.split("`")[1].split()[1]
    sub = next(a for a in build_parser()._actions if a.__class__.__name__ == "_SubParsersAction")
    assert name in sub.choices, name


def test_command_table_lists_every_command():
    from gearsym.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.__class__.__name__ == "_SubParsersAction")
    listed = {ln.split("`")[1].split()[1] for ln in COMMAND_LINE.splitlines() if ln.startswith("| `gearsym ")}
    assert listed == set(sub.choices)


def test_readme_exit_statuses_are_those_of_help():
    """The README's exit-status table lists the statuses ``gearsym --help`` prints (CONTRACT)."""
    from gearsym.cli import CONTRACT

    table = re.findall(r"^\| (\d+) \|", section(README, "Exit status"), flags=re.M)
    helped = re.findall(r"^  (\d+)  ", CONTRACT.split("exit status:")[1], flags=re.M)
    assert table == helped and {"0", "1", "2", "3"} <= set(table)
