"""``gearsym curve`` (issue 22 item 3): the issue's command, its JSON shape, the exit statuses
0 / 2 (bad input: one line, nothing written) / 3 (no-event, turned-back), and the face."""

from __future__ import annotations

import json
import math
import os

import numpy as np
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
    _one_line_exit_2([*ISSUE, *extra, "--plot", "c.png"], what, capsys, tmp_path, monkeypatch)


def _one_line_exit_2(argv, what, capsys, tmp_path, monkeypatch):
    """``gearsym argv`` in tmp_path: exit 2, one line on stderr naming ``what``, nothing written."""
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(argv, capsys)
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


def test_start_from_a_saved_continue_event(capsys, tmp_path):
    """--start: the PD saved by `gearsym continue --json` (omega = 0.61, f_av 0.1 -> 0.07) starts
    the curve at the one-parameter PD, f_av = 0.0784315101 (the paper's value) to 1e-8, with
    omega taken from the file's params."""
    code, out, err = run_cli(["continue", "--from", "0.1", "--to", "0.07", "--json"], capsys)
    assert code == 0, err
    ev_file = tmp_path / "cont.json"
    ev_file.write_text(out)
    code, out, err = run_cli(["curve", "--param", "omega", "--to", "0.612", "--param2", "f_av",
                              "--start", str(ev_file), "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert d["status"] == "ok" and d["points"][0]["params"]["omega"] == 0.61
    assert abs(d["points"][0]["params"]["f_av"] - 0.0784315101) < 1e-8
    assert d["points"][-1]["params"]["omega"] == 0.612


@pytest.mark.parametrize("content,extra,what", [
    ("{not json", [], "not JSON"),
    ('{"param": "f_e", "events": [], "params": {"omega": 0.61}}', [], "continues 'f_e'"),
    ('{"param": "f_av", "events": [], "params": {"omega": 0.61}}', [], "no period-doubling event"),
    ('{"param": "f_av", "events": [{"type": "period-doubling", "f_av": 0.07, "period": 1, '
     '"fixed_point": [1.0]}], "params": {"omega": 0.61}}', [], "fixed_point of 2"),
    ('{"param": "f_av", "events": [], "params": {"omega": 0.61, "f_e": 0.3}}', [], "f_e=0.3"),
    ('{"param": "f_av", "events": [], "params": {"omega": 0.61}}', ["--search", "0.1", "0.07"], "one of"),
    ('{"param": "f_av", "events": [], "params": {"omega": 0.61}}', ["--from", "0.62"], "--from"),
])
def test_bad_start_file_is_one_line_and_exit_2(content, extra, what, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "e.json").write_text(content)
    if extra[:1] == ["--from"]:  # a valid event, a --from that is not its omega
        (tmp_path / "e.json").write_text(json.dumps({"param": "f_av", "params": {"omega": 0.61}, "events": [
            {"type": "period-doubling", "f_av": 0.0784315101, "period": 1, "fixed_point": [1.0, 0.1]}]}))
    code, out, err = run_cli(["curve", "--param", "omega", "--to", "0.612", "--param2", "f_av",
                              "--start", "e.json", *extra, "--plot", "c.png"], capsys)
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and what in lines[0], err
    assert sorted(os.listdir(tmp_path)) == ["e.json"]


def test_over_a_saved_map_and_regimes(capsys, tmp_path):
    """--over draws the curve over a map2d .npz or regimes .json of the same plane (either order
    of the parameters); a map of another plane, or --over without --plot, is exit 2."""
    m = tmp_path / "m.npz"
    code, _, err = run_cli(["map2d", "--param", "omega", "0.605", "0.615", "3", "--param2", "f_av", "0.07",
                            "0.09", "3", "--periods", "10", "--transient", "5", "--out", str(m)], capsys)
    assert code == 0, err
    g = tmp_path / "g.json"
    code, _, err = run_cli(["regimes", "--param", "f_av", "0.07", "0.09", "3", "--param2", "omega", "0.605",
                            "0.615", "2", "--periods", "10", "--transient", "5", "--loci", "0",
                            "--out", str(g)], capsys)
    assert code == 0, err
    curve = ["curve", "--param", "omega", "--from", "0.61", "--to", "0.612", "--param2", "f_av",
             "--search", "0.1", "0.07"]
    for over in (m, g):
        png = tmp_path / f"c_{over.suffix[1:]}.png"
        code, out, err = run_cli([*curve, "--over", str(over), "--plot", str(png)], capsys)
        assert code == 0, err
        assert png.read_bytes()[:4] == b"\x89PNG"
    code, out, err = run_cli([*curve[:-5], "--param2", "f_e", "--search", "0.25", "0.3", "--over", str(m),
                              "--plot", str(tmp_path / "x.png")], capsys)
    assert code == 2 and "is a map in (omega, f_av)" in err and len(err.strip().splitlines()) == 1
    code, out, err = run_cli([*curve, "--over", str(m)], capsys)
    assert code == 2 and "--plot" in err
    assert not (tmp_path / "x.png").exists()


@pytest.mark.parametrize("extra,what", [
    (["--curves", "pd,hopf"], "hopf"), (["--curves", "pd", "--loci", "0"], "--loci"),
])
def test_regimes_bad_curves_is_one_line_and_exit_2(extra, what, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(["regimes", "--param", "f_av", "0.07", "0.09", "2", "--param2", "omega", "0.6",
                              "0.61", "2", "--periods", "5", "--transient", "5", *extra, "--plot", "r.png"], capsys)
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and what in lines[0], err
    assert os.listdir(tmp_path) == []


def test_curve_prints_a_smooth_codim2_point(capsys):
    """The text output names a smooth codimension-two point and its test function (the paper's
    fold curve in (f_e, f_av) meets a cusp near f_e = 0.1972)."""
    code, out, err = run_cli(["curve", "--kind", "fold", "--param", "f_e", "--from", "0.25", "--to", "0.19",
                              "--param2", "f_av", "--search", "0.25", "0.4", "--step", "0.02"], capsys)
    assert code == 0, err
    (line,) = [ln for ln in out.splitlines() if ln.strip().startswith("cusp at")]
    assert "f_e = 0.1972" in line and "(fold-coefficient = 0)" in line


def _linear_steady():
    """tests/numeric/linear_steady.py (the bearing model's linear steady state), by its path."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).parents[1] / "numeric" / "linear_steady.py"
    spec = importlib.util.spec_from_file_location("linear_steady", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _bearing_config(tmp_path):
    """(the module linear_steady, the model, its .toml file, the linear orbit's state as --guess)."""
    ls = _linear_steady()
    values = {**ls.VALUES, "kappa_g": 3.0}
    cfg = tmp_path / "bearing.toml"
    cfg.write_text('[model]\nform = "bearing_clearance"\n' + "".join(f"{k} = {v!r}\n" for k, v in values.items()))
    m = ls.bearing_model(kappa_g=3.0)
    return ls, m, cfg, [repr(float(c)) for c in ls.linear_guess(m)]


def _check_bearing_curve(ls, m, d, stop):
    assert d["status"] == "ok" and d["points"][-1]["params"]["omega"] == stop
    for p in (d["points"][0], d["points"][-1]):
        assert (p["element"], p["side"]) == ("bearing_p", "back")
        q = m.with_(**p["params"])
        assert abs(p["params"]["f_av"] - ls.grazing_fav(q, 1, "back")) < 1e-8


def test_grazing_curve_of_a_model_of_three_coordinates(capsys, tmp_path):
    """`gearsym curve --kind grazing --config` on the bearing model (k1 = 0): status ok, the grazed
    boundary named from the model file, the last point at omega = 0.62 exactly, and f_av at both
    ends equal to the linear steady state's grazing value to 1e-8."""
    ls, m, cfg, guess = _bearing_config(tmp_path)
    code, out, err = run_cli(["curve", "--kind", "grazing", "--config", str(cfg), "--param", "omega",
                              "--from", "0.61", "--to", "0.62", "--param2", "f_av", "--search", "0.03", "0.02",
                              "--element", "bearing_p", "--side", "back", "--guess", *guess, "--json"], capsys)
    assert code == 0, err
    _check_bearing_curve(ls, m, json.loads(out), 0.62)


def test_grazing_curve_of_three_coordinates_from_a_saved_event(capsys, tmp_path):
    """--start with the bearing model's `continue --json`: its first grazing event names the
    elements whose crossings change (bearing_p), not a side; the curve takes the boundary its
    orbit comes nearest, the pinion bearing's back side, and matches the closed form."""
    ls, m, cfg, guess = _bearing_config(tmp_path)
    code, out, err = run_cli(["continue", "--config", str(cfg), "--param", "f_av", "--from", "0.03", "--to", "0.02",
                              "--guess", *guess, "--json"], capsys)
    assert code == 0, err
    (tmp_path / "cont.json").write_text(out)
    code, out, err = run_cli(["curve", "--kind", "grazing", "--config", str(cfg), "--param", "omega",
                              "--to", "0.615", "--param2", "f_av", "--start", str(tmp_path / "cont.json"),
                              "--json"], capsys)
    assert code == 0, err
    _check_bearing_curve(ls, m, json.loads(out), 0.615)


def test_regimes_grazing_curve_of_the_bearing_model(capsys, tmp_path, monkeypatch):
    """``gearsym regimes --curves grazing`` on the three-coordinate bearing model (its bearings
    damped, zeta 0.15, so the period-1 attractor from rest stays period 1 across the bearing
    grazing): the located grazing at omega = 0.5 starts a curve continued to omega = 0.52.
    Truth, the map's own cells (simulated from rest, no curve code): on every grid row the curve's
    f_e lies between the last cell where bearing_g never leaves its drive-side contact and the
    first where it does (within one f_e spacing), the cells below it all period 1.  The JSON
    names the grazed boundary by the model's element and side; the bearings are mirror images
    (equal values: u_g = -u_p), so bearing_p's back side and bearing_g's drive side are grazed
    together all along the curve: the other's margin stays at rounding level (or the point
    counts that boundary as crossed), and no double-grazing is reported for its rounding-level
    sign changes (before MARGIN_FLOOR this curve reported three)."""
    from gearsym.labels import SIDES

    monkeypatch.chdir(tmp_path)
    text = (gs.EXAMPLES / "bearing_clearance.toml").read_text()
    assert text.count("zeta_p = 0.05") == 1 and text.count("zeta_g = 0.05") == 1
    (tmp_path / "b.toml").write_text(text.replace("zeta_p = 0.05", "zeta_p = 0.15")
                                     .replace("zeta_g = 0.05", "zeta_g = 0.15"))
    code, out, err = run_cli(["regimes", "--config", "b.toml", "--param", "f_e", "0.19", "0.25", "7",
                              "--param2", "omega", "0.5", "0.52", "3", "--loci", "1", "--periods", "60",
                              "--transient", "200", "--curves", "grazing", "--json", "--out", "r.json"],
                             capsys)
    assert code == 0, err
    d = json.loads(out)
    (c,) = d["curves"]
    assert (c["kind"], c["param"], c["param2"], c["status"], c["codim2"]) == ("grazing", "omega", "f_e", "ok", [])
    assert c["points"][0]["params"]["omega"] == 0.5 and c["points"][-1]["params"]["omega"] == 0.52
    names = gs.load_model("b.toml").structure.element_names
    pair = {("bearing_p", "back"), ("bearing_g", "drive")}
    mirrored = []  # the other bearing's margin, where the point carries it (not where its
    for p in c["points"]:  # orbit touches that boundary by a rounding-level crossing)
        assert p["element"] in names and p["side"] in SIDES and (p["element"], p["side"]) in pair, p
        (other,) = pair - {(p["element"], p["side"])}
        margins = {k for k in p["tests"] if k.startswith("margin(")}
        assert margins and all(k[len("margin("):-1].split(":")[0] in names for k in margins)
        mirrored += [p["tests"][k] for k in margins if k == f"margin({other[0]}:{other[1]})"]
    assert mirrored and max(map(abs, mirrored)) < 1e-12, mirrored
    fe, om = np.array(d["values"]), np.array(d["values2"])
    w = [p["params"]["omega"] for p in c["points"]]
    f = [p["params"]["f_e"] for p in c["points"]]
    regime, period = np.array(d["regime"]), np.array(d["period"])
    for j, o in enumerate(om):
        fc = np.interp(o, w, f)
        g = [r.split(", ")[-1] for r in regime[:, j]]
        inside = [i for i, r in enumerate(g) if r == "bearing_g no-impact"]
        assert inside == list(range(len(inside))) and g[len(inside)] == "bearing_g single-sided", (o, g)
        assert fe[inside[-1]] < fc < fe[len(inside)], (o, fc, g)
        assert np.all(period[: len(inside), j] == 1)


TOUCH = ["curve", "--kind", "fold", "--param", "omega", "--from", "0.9", "--to", "0.45", "--param2", "f_av",
         "--search", "0.3", "2.0", "--element", "mesh", "--side", "back"]


@pytest.mark.parametrize("extra,what", [
    (["--touch", "bogus", "0.15", "0.25"], "bogus"), (["--touch", "omega", "0.5", "0.6"], "omega"),
    (["--touch", "f_e", "0.2", "0.2"], "0.2"), (["--touch", "f_e", "0.1", "x"], "'x'"),
    (["--touch", "f_e", "0.15", "0.25", "--kind", "pd"], "--kind fold"),
    (["--touch", "f_e", "0.15", "0.25", "--plot", "c.png"], "--plot"),
])
def test_touch_bad_input_is_one_line_and_exit_2(extra, what, capsys, tmp_path, monkeypatch):
    _one_line_exit_2([*TOUCH, *extra, "--out", "t.json"], what, capsys, tmp_path, monkeypatch)


def test_touch_needs_the_boundary(capsys):
    code, _, err = run_cli([*TOUCH[:-4], "--touch", "f_e", "0.15", "0.25"], capsys)
    assert code == 2 and "--element" in err and len(err.strip().splitlines()) == 1


def test_touch_finds_the_resonant_grazing_and_no_event_exits_3(capsys, tmp_path):
    """--touch on the paper's single-sided fold curve: the f_e at which it touches the back-side
    grazing curve (the Python search and its SciPy check: tests/numeric/test_curves_resonant.py);
    a bracket on which the back-side margin stays positive: no-event, exit 3."""
    out_file = tmp_path / "touch.json"
    code, out, err = run_cli([*TOUCH, "--touch", "f_e", "0.15", "0.25", "--json", "--out", str(out_file)], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert json.loads(out_file.read_text()) == {k: v for k, v in d.items() if k != "files"}
    assert (d["kind"], d["param"], d["param2"], d["param3"], d["status"], d["boundary"]) == (
        "resonant-grazing", "omega", "f_av", "f_e", "ok", "mesh:back")
    assert set(d["params"]) == {"omega", "f_av", "f_e"} and 0.15 < d["params"]["f_e"] < 0.25
    assert abs(d["margin"]) <= 1e-10 and 0.0 <= d["t_star"] < 2 * math.pi / d["params"]["omega"]
    assert min(math.hypot(re - 1, im) for re, im in d["multipliers"]) < 1e-9
    assert all(len(t) == 2 for t in d["trials"]) and len(d["trials"]) >= 3
    code, out, _ = run_cli([*TOUCH, "--touch", "f_e", "0.05", "0.1", "--json"], capsys)
    d = json.loads(out)
    assert code == 3 and d["status"] == "no-event" and "fixed_point" not in d
