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


EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "gearsym" / "examples"


def test_simulate_counts_impacts_per_element_consistently_with_its_motion(tmp_path, capsys):
    """Per element, the periods classified from its crossing codes (4 e + offset) agree with
    its motion class from the kernel's branch bits: a back-side element's crossings are all at
    its back boundary, a no-impact (always in contact) or no-contact one has none."""
    for name in ("bearing_clearance.toml", "idler.toml"):
        png = tmp_path / f"{name}.png"
        rc, stdout, err = run_cli(capsys, "simulate", "--config", str(EXAMPLES / name),
                                  "--transient", "100", "--periods", "30", "--plot", str(png), "--json")
        assert rc == 0, err
        d = json.loads(stdout)
        assert png.read_bytes()[:4] == b"\x89PNG"
        rc, plain, _ = run_cli(capsys, "simulate", "--config", str(EXAMPLES / name),
                               "--transient", "100", "--periods", "30", "--json")
        assert json.loads(plain)["poincare"] == d["poincare"]   # --plot does not change the run
        assert list(d["impacts"]) == list(d["motion"])
        for el, motion in d["motion"].items():
            imp = d["impacts"][el]
            assert imp["periods"] == 30
            assert imp["single_periods"] + imp["double_periods"] + imp["no_impact_periods"] == 30
            if motion in ("no-impact", "no-contact"):
                assert imp["no_impact_periods"] == 30, (name, el)
            if motion == "back-side":
                assert imp["back_only_periods"] == imp["double_periods"] and imp["single_periods"] == 0
            if motion == "single-sided":
                assert imp["double_periods"] == 0
