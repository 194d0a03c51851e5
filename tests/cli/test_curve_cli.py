"""``gearsym curve`` (issue 22 item 3): the issue's command, its JSON shape, the exit statuses
0 / 2 (bad input: one line, nothing written) / 3 (no-event, turned-back), and the face."""

from __future__ import annotations

import json
import math
import os

import pytest

from test_contract import run_cli  # tests/cli/test_contract.py

import gearsym as gs

ISSUE = ["curve", "--kind", "pd", "--param", "omega", "--from", "0.61", "--to", "0.67",
         "--param2", "f_av", "--search", "0.1", "0.07"]


def test_the_issue_command(capsys, tmp_path):
    out_file = tmp_path / "pd.json"
    code, out, err = run_cli([*ISSUE, "--json", "--out", str(out_file)], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert json.loads(out_file.read_text()) == {k: v for k, v in d.items() if k != "files"}
    assert (d["kind"], d["param"], d["param2"], d["period"], d["status"]) == ("pd", "omega", "f_av", 1, "ok")
    assert d["points"][-1]["params"]["omega"] == 0.67  # exactly: the end is a solve at omega = 0.67
    assert abs(d["points"][0]["params"]["f_av"] - 0.0784315101) < 1e-8
    for p in d["points"]:
        assert set(p) == {"params", "fixed_point", "multipliers", "stable", "mapping", "tests"}
        assert min(math.hypot(re + 1, im) for re, im in p["multipliers"]) < 1e-9
    assert d["codim2"] == []
    # the same file again is this command's own output: replaced without --force
    code, _, err = run_cli([*ISSUE, "--out", str(out_file), "--to", "0.612"], capsys)
    assert code == 0, err


@pytest.mark.parametrize("extra,what", [
    (["--param", "bogus"], "bogus"), (["--to", "0.61"], "0.61"), (["--search", "0.1", "0.1"], "0.1"),
    (["--side", "drive"], "--kind grazing"), (["--kind", "ns"], "two or more coordinates"),
    (["--kind", "hopf"], "hopf"), (["--out", "c.txt"], "c.txt"),
    (["--param2", "omega"], "omega"), (["--step", "0"], "--step"),
    (["--kind", "grazing", "--element", "gear", "--side", "back"], "gear"),
])
def test_bad_input_is_one_line_and_exit_2(extra, what, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli([*ISSUE, *extra, "--plot", "c.png"], capsys)
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and what in lines[0], err
    assert os.listdir(tmp_path) == []


def test_no_event_exits_3(capsys):
    code, out, _ = run_cli([*ISSUE[:-2], "0.2", "0.19", "--json"], capsys)
    d = json.loads(out)
    assert code == 3 and d["status"] == "no-event" and d["points"] == []


def test_turned_back_exits_3_with_the_covered_range(capsys):
    """The k1 = 0 grazing curve in (f_av, omega) turns at the peak of A(w) = f_e w^2 /
    sqrt((1 - w^2)^2 + (2 xi w)^2), f_e / (2 xi sqrt(1 - xi^2)) = 5.2099."""
    code, out, _ = run_cli(["curve", "--kind", "grazing", "--param", "f_av", "--from", "0.15", "--to", "10",
                            "--param2", "omega", "--search", "0.61", "0.62", "--guess", "1.3", "0",
                            "--k1", "0", "--step", "0.05", "--json"], capsys)
    d = json.loads(out)
    assert code == 3 and d["status"] == "turned-back"
    assert "covers f_av in [0.15, 5.2" in d["message"]
    p = d["points"][0]
    assert (p["element"], p["side"]) == ("mesh", "drive") and 0 <= p["t_star"] < 2 * math.pi / p["params"]["omega"]


def test_face_curve_to_dict_and_plot(tmp_path):
    r = gs.continue_curve(gs.paper_model(), "pd", "omega", 0.61, 0.612, "f_av", (0.1, 0.07))
    d = r.to_dict()
    assert d["status"] == "ok" and d["points"][-1]["params"]["omega"] == 0.612
    path = r.plot(tmp_path / "c.png")
    assert path.read_bytes()[:4] == b"\x89PNG"
