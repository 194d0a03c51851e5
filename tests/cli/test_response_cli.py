"""gearsym response / regimes: bad input is one line naming it, exit 2, nothing written; the JSON
schema of the issue on a small run."""

import json

import pytest

from gearsym.cli import main


@pytest.mark.parametrize("argv, fragment", [
    (["response", "--from", "0.5", "--to", "0.5"], "--from 0.5 equals --to 0.5"),
    (["response", "--param", "k9", "--from", "0.5", "--to", "0.6"], "k9"),
    (["response", "--from", "0.5", "--to", "0.6", "--plot", "fr.txt"], ".png, .pdf or .svg"),
    (["response", "--from", "0.5", "--to", "0.6", "--out", "fr.npz"], "ending in .json"),
    (["response", "--from", "0.5", "--to", "0.6", "--units", "physical"], "[gear]"),
    (["response", "--from", "-0.5", "--to", "0.6"], "omega"),
    (["regimes", "--param", "omega", "0.5", "0.6", "3", "--param2", "omega", "0.1", "0.2", "2"], "two different"),
    (["regimes", "--param", "omega", "0.5", "0.6", "3", "--param2", "f_av", "0.1", "0.2", "2",
      "--plot", "c.jpg"], ".png, .pdf or .svg"),
])
def test_bad_input(argv, fragment, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse rejects a bad --plot/--out extension while parsing
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert fragment in err and err.count("\n") == 1 and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_response_json_schema(capsys, tmp_path):
    out = tmp_path / "fr.json"
    rc = main(["response", "--param", "f_av", "--from", "0.3", "--to", "0.32", "--num", "3",
               "--sweep", "both", "--continue", "--transient", "50", "--record", "4",
               "--out", str(out), "--json"])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert d["param"] == "f_av" and [b["kind"] for b in d["branches"]] == ["up", "down", "continued"]
    for b in d["branches"]:
        for key in ("values", "u_p2p", "u_rms", "force_max", "dynamic_factor", "contact_fraction", "stable"):
            assert len(b[key]) == len(b["values"])
    assert d["branches"][0]["values"] == [0.3, 0.31, 0.32]
    assert isinstance(d["events"], list)
    assert json.loads(out.read_text())["branches"] == d["branches"]
