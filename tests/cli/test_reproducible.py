"""The same command gives the same bytes: JSON on stdout and .npz files (timing aside)."""

import json

from gearsym.cli import main


def _run(argv, capsys):
    code = main(argv)
    return code, capsys.readouterr().out


def test_json_outputs_repeat_exactly(capsys):
    for argv in (["simulate", "--f-av", "0.058", "--json"], ["orbit", "--f-av", "0.08", "--json"],
                 ["lyapunov", "--f-av", "0.08", "--periods", "500", "--json"]):
        a = _run(argv, capsys)
        b = _run(argv, capsys)
        assert a == b and a[0] == 0
        json.loads(a[1])


def test_sweep_files_repeat_byte_for_byte(tmp_path, capsys, monkeypatch):
    outs = []
    for sub in ("a", "b"):
        d = tmp_path / sub
        d.mkdir()
        monkeypatch.chdir(d)
        code, _ = _run(["bifurcation", "--param", "f_av", "--from", "0.05", "--to", "0.1", "--num", "12",
                        "--transient", "40", "--record", "8", "--lyapunov", "--out", "s.npz"], capsys)
        assert code == 0
        outs.append(((d / "s.npz").read_bytes(), json.loads((d / "s.json").read_text())))
    assert outs[0][0] == outs[1][0]
    # the sidecar records how the result was made; only its timing block may differ
    ja, jb = outs[0][1], outs[1][1]
    for j in (ja, jb):
        j.get("meta", {}).pop("timing", None)
    assert ja == jb
    assert ja["meta"]["gearsym_version"] and ja["meta"]["command"].startswith("gearsym bifurcation")
