"""`gearsym bench --against REV`: another gearsym's benchmark next to this one's, interleaved.

Timings are not asserted (speed is measured by the benchmark, not by tests).  Asserted: the
minimum/ratio arithmetic against hand-computed values, that the reference run really imports the
reference tree (not the installed gearsym), the git-revision extraction, and the bad-input
contract (one line, exit 2, nothing written).
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

import gearsym
from gearsym.errors import InputError
from gearsym.numeric.bench.against import NOISE_FLOOR, TOLERANCE, compare_against, resolve_reference, summarise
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


#: What the stand-in reference tree's ``gearsym bench --json`` prints: fixed seconds no run of
#: this tree gives, so that a row's reference seconds show which gearsym ran; one row only it has.
STAND_IN_SECONDS = {"baseline": 3.0, "bifurcation-100-serial": 0.25, "map2d-20x20": 2.0,
                    "only-in-the-reference": 1.0}
#: The options compare_against must give the reference (--quick, --no-dask; --rows paper and
#: --no-peers because the reference's help lists them).
STAND_IN_OPTIONS = ["bench", "--json", "--workers", "2", "--quick", "--no-dask", "--rows", "paper",
                    "--no-peers"]
_STAND_IN_MAIN = """
def main(argv):
    if argv == ["bench", "--help"]:
        sys.stdout.write(HELP)
        return 0
    if argv != OPTIONS:
        sys.stderr.write(f"stand-in reference: unexpected options {argv}\\n")
        return 2
    sys.stdout.write(json.dumps({"workloads": [{"name": n, "seconds": s} for n, s in SECONDS.items()]}))
    return 0
"""


def _stand_in_tree(root: Path, help_text: str) -> Path:
    """A gearsym source tree that is not this one: its ``gearsym bench --help`` prints
    ``help_text``, its ``gearsym bench`` with :data:`STAND_IN_OPTIONS` prints
    :data:`STAND_IN_SECONDS` as the bench's JSON, any other options exit 2."""
    pkg = root / "gearsym"
    (pkg / "cli").mkdir(parents=True)
    (pkg / "__init__.py").write_text('__version__ = "stand-in"\n')
    (pkg / "cli" / "__init__.py").write_text(
        f"import json, sys\nHELP = {help_text!r}\nOPTIONS = {STAND_IN_OPTIONS!r}\n"
        f"SECONDS = {STAND_IN_SECONDS!r}\n" + _STAND_IN_MAIN)
    return root


def test_comparison_runs_the_reference_tree_not_the_installed_one(tmp_path, capsys):
    """The reference is a stand-in source tree whose gearsym prints known seconds (this tree's
    own ``bench --help`` text, so compare_against picks the options from it): its rows' reference
    seconds are the stand-in's, so its code ran and not the installed gearsym's, and this tree's
    side is the real ``gearsym bench --quick --rows paper``.  (A copy of this tree as the
    reference measured nothing more and recompiled every numba kernel for its new path: ~40 s of
    the suite's 2 cores.)"""
    code, help_text, _ = run_cli(["bench", "--help"], capsys)
    assert code == 0 and "--rows" in help_text and "--no-peers" in help_text
    tree = _stand_in_tree(tmp_path / "ref", help_text)
    c = compare_against(str(tree), rounds=1, quick=True, dask=False)
    by = {r["name"]: r for r in c.rows}
    assert set(by) == {"baseline", "bifurcation-100-serial", "map2d-20x20"}  # the rows both measured
    assert c.only_reference == ["only-in-the-reference"]
    assert "bifurcation-100" in c.only_current and "map2d-20x20" not in c.only_current
    for name, r in by.items():
        assert r["reference"] == [STAND_IN_SECONDS[name]] == [r["reference_min"]]  # the stand-in ran
        assert len(r["current"]) == 1 and r["current_min"] == r["current"][0] > 0
        assert r["ratio"] == pytest.approx(r["current_min"] / STAND_IN_SECONDS[name], rel=1e-15)
        assert (r["met"] is None) == (r["target"] is None)
        if r["target"] is not None:
            assert r["met"] == (r["ratio"] <= r["target"])
    assert by["baseline"]["target"] is None  # the SciPy control row: no verdict
    assert by["bifurcation-100-serial"]["target"] == by["map2d-20x20"]["target"] == TOLERANCE
    # _run also checked that the reference interpreter imported gearsym from the stand-in
    assert c.label == f"source tree {tree.resolve()}"
    # a tree whose gearsym cannot run is a one-line error naming that tree
    (tree / "gearsym" / "cli" / "__init__.py").write_text("raise ImportError('broken tree')\n")
    with pytest.raises(InputError, match="broken tree"):
        compare_against(str(tree), rounds=1, quick=True, dask=False)
