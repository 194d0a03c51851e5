"""The bad-input table: every wrong use of the CLI is one line on stderr, exit 2, nothing written."""

import os

import pytest

from gearsym.cli import main


def run_cli(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse errors
        code = exc.code
    cap = capsys.readouterr()
    return code, cap.out, cap.err


@pytest.fixture
def cfg(tmp_path):
    def write(text):
        p = tmp_path / "cfg.toml"
        p.write_text(text)
        return str(p)

    return write


# (argv, a fragment the one-line message must contain)
CASES = [
    (["simulate", "--f-av", "nan"], "nan"),
    (["simulate", "--f-av", "inf"], "inf"),
    (["simulate", "--xi", "-0.1"], "xi=-0.1"),
    (["simulate", "--omega", "0"], "omega=0"),
    (["simulate", "--omega", "-1"], "omega=-1"),
    (["simulate", "--k1", "1.5"], "k1=1.5"),
    (["simulate", "--periods", "0"], "0 must be >= 1"),
    (["simulate", "--periods", "-3"], "-3"),
    (["simulate", "--transient", "-1"], "-1"),
    (["simulate", "--u0", "inf"], "inf"),
    (["simulate", "--periods", "abc"], "'abc'"),
    (["simulate", "--f-av", "0.1x"], "'0.1x'"),
    (["orbit", "--period", "0"], "0 must be >= 1"),
    (["orbit", "--guess", "1"], "--guess"),
    (["orbit", "--guess", "nan", "0"], "nan"),
    (["orbit", "--tol", "0"], "--tol"),
    (["lyapunov", "--periods", "0"], "0 must be >= 1"),
    (["lyapunov", "--omega", "-0.5"], "omega=-0.5"),
    (["bifurcation", "--param", "bogus", "--from", "0.05", "--to", "0.1", "--num", "5"], "bogus"),
    (["bifurcation", "--param", "f_av", "--from", "0.1", "--to", "0.1", "--num", "5"], "0.1"),
    (["bifurcation", "--param", "f_av", "--from", "0.05", "--to", "0.1", "--num", "0"], "0"),
    (["bifurcation", "--param", "f_av", "--from", "nan", "--to", "0.1", "--num", "5"], "nan"),
    (["bifurcation", "--param", "f_av", "--from", "0.05", "--to", "0.1", "--num", "5", "--workers", "0"], "0"),
    (["bifurcation", "--param", "omega", "--from", "-1", "--to", "0.5", "--num", "5"], "omega"),
    (["bifurcation", "--param", "f_av", "--from", "0.05", "--to", "0.1", "--num", "5",
      "--out", "/nonexistent-dir/x.npz"], "/nonexistent-dir"),
    (["bifurcation", "--param", "f_av", "--from", "0.05", "--to", "0.1", "--num", "5",
      "--plot", "/nonexistent-dir/x.png"], "/nonexistent-dir"),
    (["map2d", "--param", "f_av", "0.05", "0.1", "4", "--param2", "bogus", "0.5", "0.7", "4"], "bogus"),
    (["map2d", "--param", "f_av", "0.05", "0.1", "0", "--param2", "omega", "0.5", "0.7", "4"], "0"),
    (["continue", "--param", "bogus", "--from", "0.1", "--to", "0.07"], "bogus"),
    (["continue", "--param", "f_av", "--from", "0.1", "--to", "0.1"], "0.1"),
    (["continue", "--param", "f_av", "--from", "0.1", "--to", "0.07", "--period", "-1"], "-1"),
    (["attractors", "--grid", "0"], "0"),
    (["verify", "--only", "no_such_check"], "no_such_check"),
    (["derive", "--out", "/proc/version/sub"], "/proc/version"),
    (["reproduce", "--out", "/proc/version/x"], "/proc/version/x"),
    (["derive", "--out", "/dev/null"], "/dev/null"),
    (["bench", "--bogus"], "--bogus"),
    (["attractors", "--u-range", "1", "0"], "u_range=(1.0, 0.0)"),
    (["attractors", "--v-range", "0", "0"], "v_range=(0.0, 0.0)"),
    (["grazing", "--periods", "0"], "0 must be >= 1"),
    (["bifurcation", "--param", "f_av", "--from", "0.05", "--to", "0.1", "--num", "5", "--resume"], "--resume needs --out"),
    (["simulate", "--theta", "nan"], "nan"),
    (["orbit", "--period", "2.5"], "'2.5'"),
    (["lyapunov", "--xi", "abc"], "'abc'"),
    (["no-such-command"], "no-such-command"),
    (["orbit", "--no-such-option"], "--no-such-option"),
]


@pytest.mark.parametrize("argv,fragment", CASES, ids=[" ".join(c[0])[:60] for c in CASES])
def test_bad_input_table(argv, fragment, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(argv, capsys)
    assert code == 2, (code, err)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert fragment in lines[0], lines[0]
    assert os.listdir(tmp_path) == []  # nothing half-written


CONFIG_CASES = [
    ("f_av = 0.1\nbogus = 1\n", "bogus"),
    ("f_av = [\n", "not valid TOML"),
    ("f_av = 'abc'\n", "'abc'"),
    ("omega = -2.0\n", "omega=-2"),
    ("[model]\nxi = -1\n", "xi=-1"),
]


@pytest.mark.parametrize("text,fragment", CONFIG_CASES)
def test_bad_config_table(text, fragment, cfg, capsys):
    path = cfg(text)
    code, out, err = run_cli(["orbit", "--config", path], capsys)
    assert code == 2
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and fragment in lines[0], err


def test_missing_config_file(capsys, tmp_path):
    code, out, err = run_cli(["simulate", "--config", str(tmp_path / "nope.toml")], capsys)
    assert code == 2 and "does not exist" in err and len(err.strip().splitlines()) == 1


def test_config_values_and_override(cfg, capsys):
    """The file sets values, the command line overrides them (checked on the printed result)."""
    import json

    path = cfg("[model]\nf_av = 0.1\n")
    code, out, _ = run_cli(["orbit", "--config", path, "--json"], capsys)
    assert code == 0 and json.loads(out)["params"]["f_av"] == 0.1
    code, out, _ = run_cli(["orbit", "--config", path, "--f-av", "0.08", "--json"], capsys)
    assert code == 0 and json.loads(out)["params"]["f_av"] == 0.08
