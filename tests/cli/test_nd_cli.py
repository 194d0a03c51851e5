"""The sweep, map and attractor commands on an n-coordinate model given by --config."""

import json
import pathlib
import sys

import numpy as np

from gearsym.numeric.sweeps.sweep import Sweep

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "numeric"))
from test_sweep_nd import BEARING as MODEL  # noqa: E402  (the same model as the sweep tests)

from test_contract import run_cli as _run_cli  # noqa: E402


def run_cli(capsys, *argv):
    return _run_cli(list(argv), capsys)


def _config(tmp_path):
    p = tmp_path / "bearing.toml"
    p.write_text(MODEL)
    return str(p)


def test_bifurcation_on_a_chosen_coordinate(tmp_path, capsys):
    cfg = _config(tmp_path)
    out = tmp_path / "s.npz"
    rc, stdout, err = run_cli(capsys, "bifurcation", "--config", cfg, "--param", "f_av", "--from",
                              "0.05", "--to", "0.25", "--num", "3", "--transient", "30", "--record",
                              "8", "--coordinate", "u_p'", "--out", str(out), "--plot",
                              str(tmp_path / "s.png"), "--json")
    assert rc == 0 and err == ""
    d = json.loads(stdout)
    s = Sweep.load(out)
    assert d["table"]["coordinate"] == "u_p'"
    np.testing.assert_allclose(d["table"]["mean"], s.points[:, :, 4].mean(axis=1), rtol=0, atol=0)
    assert [set(r) for r in d["table"]["element_motion"]] == [{"mesh", "bearing_p", "bearing_g"}] * 3
    assert set(d["element_motions"]) == {"mesh", "bearing_p", "bearing_g"}
    assert (tmp_path / "s.png").stat().st_size > 0


def test_bad_coordinate_and_state_are_one_line_before_work(tmp_path, capsys):
    cfg = _config(tmp_path)
    common = ["bifurcation", "--config", cfg, "--param", "f_av", "--from", "0.05", "--to", "0.1",
              "--num", "2", "--out", str(tmp_path / "x.npz")]
    rc, out, err = run_cli(capsys, *common, "--coordinate", "u_q")
    assert rc == 2 and out == "" and "u_q" in err and "u_p'" in err and len(err.strip().splitlines()) == 1
    rc, out, err = run_cli(capsys, *common, "--x0", "1", "2")
    assert rc == 2 and "6 numbers" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.npz").exists()


def test_map2d_and_attractors_on_the_model(tmp_path, capsys):
    cfg = _config(tmp_path)
    rc, stdout, err = run_cli(capsys, "map2d", "--config", cfg, "--param", "f_av", "0.05", "0.25", "2",
                              "--param2", "kappa", "2", "6", "2", "--periods", "20", "--transient",
                              "20", "--plot", str(tmp_path / "m.png"), "--json")
    assert rc == 0 and err == ""
    d = json.loads(stdout)
    assert sum(d["motions"].values()) == 4
    rc, stdout, err = run_cli(capsys, "attractors", "--config", cfg, "--f-av", "0.25", "--grid", "2",
                              "--transient", "40", "--record", "8", "--slice", "u_g", "u_g'",
                              "--u-range", "-0.3", "0.3", "--v-range", "-0.1", "0.1", "--x0", "1.5",
                              "0", "0", "0", "0", "0", "--json")
    assert rc == 0 and err == ""
    d = json.loads(stdout)
    assert d["slice"] == ["u_g", "u_g'"] and d["base_state"] == [1.5, 0, 0, 0, 0, 0]
    assert abs(sum(a["basin_fraction"] for a in d["attractors"]) + d["unclassified_fraction"] - 1) < 1e-12
