"""`gearsym bench --against REV`: another gearsym's benchmark next to this one's, interleaved.

Timings are not asserted (speed is measured by the benchmark, not by tests).  Asserted: the
minimum/ratio arithmetic against hand-computed values, that the reference run really imports the
reference tree (not the installed gearsym), the git-revision extraction, and the bad-input
contract (one line, exit 2, nothing written).
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

import gearsym
from gearsym.errors import InputError
from gearsym.numeric.bench.against import NOISE_FLOOR, compare_against, resolve_reference, summarise
from test_contract import run_cli

SOURCE = Path(gearsym.__file__).resolve().parents[1]


def test_summarise_takes_each_rows_minimum_and_judges_only_engine_rows():
    ref = [{"baseline": 4.0, "sweep": 1.0, "tiny": 0.002, "old": 3.0},
           {"baseline": 4.4, "sweep": 0.8, "tiny": 0.001, "old": 2.0}]
    cur = [{"baseline": 4.2, "sweep": 0.95, "tiny": 0.004, "new": 1.0},
           {"baseline": 4.1, "sweep": 0.90, "tiny": 0.003, "new": 1.1}]
    rows, only_ref, only_cur = summarise(ref, cur, tolerance=1.1)
    by = {r["name"]: r for r in rows}
    assert list(by) == ["baseline", "sweep", "tiny"]
    assert by["sweep"]["reference_min"] == 0.8 and by["sweep"]["current_min"] == 0.90
    assert by["sweep"]["ratio"] == pytest.approx(0.90 / 0.8, rel=1e-15)
    assert by["sweep"]["met"] is False                 # 1.125 > 1.1
    assert by["baseline"]["met"] is None               # the SciPy control row: no verdict
    assert by["baseline"]["ratio"] == pytest.approx(4.1 / 4.0, rel=1e-15)
    assert by["tiny"]["reference_min"] < NOISE_FLOOR and by["tiny"]["met"] is None
    assert only_ref == ["old"] and only_cur == ["new"]
    rows, _, _ = summarise(ref, cur, tolerance=1.15)
    assert {r["name"]: r["met"] for r in rows}["sweep"] is True


def test_bad_reference_is_one_line_exit_2_and_nothing_written(capsys, tmp_path):
    out = tmp_path / "b.md"
    for argv, bad in ((["bench", "--against", "no-such-revision-xyz", "--write-report", str(out)],
                       "no-such-revision-xyz"),
                      (["bench", "--against", str(tmp_path), "--write-report", str(out)], str(tmp_path)),
                      (["bench", "--rounds", "2"], "--rounds 2"),
                      (["bench", "--against", "HEAD", "--rounds", "0"], "0")):
        code, stdout, err = run_cli(argv, capsys)
        assert code == 2, argv
        assert len(err.strip().splitlines()) == 1 and bad in err and "Traceback" not in err
        assert stdout == ""
        assert not out.exists()


def test_git_revision_is_extracted_into_the_work_directory(tmp_path):
    top = subprocess.run(["git", "-C", str(SOURCE), "rev-parse", "--show-toplevel"],
                         capture_output=True, text=True)
    if top.returncode != 0:
        pytest.skip("gearsym is not running from a git clone")
    sha = subprocess.run(["git", "-C", str(SOURCE), "rev-parse", "HEAD"], capture_output=True,
                         text=True, check=True).stdout.strip()
    path, label = resolve_reference("HEAD", tmp_path)
    assert path.parent == tmp_path and label.startswith(sha[:7])
    committed = subprocess.run(["git", "-C", str(SOURCE), "show", "HEAD:gearsym/__init__.py"],
                               capture_output=True, text=True, check=True).stdout
    assert (path / "gearsym" / "__init__.py").read_text() == committed
    with pytest.raises(InputError, match="neither a gearsym source tree nor a git revision"):
        resolve_reference("no-such-revision-xyz", tmp_path)


def test_comparison_runs_the_reference_tree_not_the_installed_one(tmp_path):
    tree = tmp_path / "ref"
    shutil.copytree(SOURCE / "gearsym", tree / "gearsym",
                    ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    c = compare_against(str(tree), rounds=1, quick=True, dask=False)
    names = [r["name"] for r in c.rows]
    assert {"baseline", "bifurcation-100-serial", "map2d-20x20"} <= set(names)
    for r in c.rows:
        assert len(r["reference"]) == len(r["current"]) == 1
        assert r["ratio"] == pytest.approx(r["current_min"] / r["reference_min"], rel=1e-15)
        assert (r["met"] is None) == (r["target"] is None)
    # _run checked that the reference interpreter imported gearsym from the copy
    assert c.label == f"source tree {tree.resolve()}"
    # a tree whose gearsym cannot run is a one-line error naming that tree
    (tree / "gearsym" / "cli" / "__init__.py").write_text("raise ImportError('broken tree')\n")
    with pytest.raises(InputError, match="broken tree"):
        compare_against(str(tree), rounds=1, quick=True, dask=False)
