"""Every analysis on a one-coordinate model with two clearance elements, given as a model file
(issue 21 item 1): no traceback, and the outputs name the model's elements, sides and
directions, never the paper's single-mesh classes.

Before, ``simulate`` called the from-rest motion of this model (which touches only the mesh's
drive side) ``back-side`` and counted 50 "double-sided" periods, ``simulate --x0 -3 0`` ended in
an IndexError, ``attractors`` and ``grazing --u0 --v0`` in an AttributeError (``f_av``).
"""

import json
import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "numeric"))
from general_models import TWO_ELEMENT_TOML  # noqa: E402

from test_contract import run_cli as _run_cli  # noqa: E402

NAMES = ("mesh", "stop")


@pytest.fixture()
def cfg(tmp_path):
    p = tmp_path / "two.toml"
    p.write_text(TWO_ELEMENT_TOML)
    return str(p)


def run(capsys, cfg, *argv):
    code, out, err = _run_cli([*argv, "--config", cfg], capsys)
    assert "Traceback" not in out + err
    return code, out, err


def test_simulate_from_rest_names_the_mesh_drive_side(cfg, capsys):
    code, out, err = run(capsys, cfg, "simulate", "--json")
    assert code == 0 and err == ""
    d = json.loads(out)
    assert d["motion"] == "mesh single-sided, stop no-contact"
    assert d["element_motion"] == {"mesh": "single-sided", "stop": "no-contact"}
    assert {(c["element"], c["side"]) for c in d["crossings"]} == {("mesh", "drive")}
    assert {c["direction"] for c in d["crossings"]} == {"into contact", "out of contact"}
    # impacts per element: every period of the mesh at its drive side only, the stop never
    assert d["impacts"]["mesh"]["single_periods"] == 50 and d["impacts"]["mesh"]["double_periods"] == 0
    assert d["impacts"]["stop"]["no_impact_periods"] == 50
    code, out, err = run(capsys, cfg, "simulate")
    assert code == 0
    assert "motion: mesh single-sided, stop no-contact" in out
    assert "double-sided" not in out and "back-side" not in out
    assert "mesh drive into contact (dD32)" in out and "mesh drive out of contact (dD23)" in out


def test_simulate_from_beyond_both_stops(cfg, capsys):
    """The issue's IndexError: every boundary crossed, each named."""
    code, out, err = run(capsys, cfg, "simulate", "--x0", "-3", "0", "--transient", "0", "--periods", "5",
                         "--json")
    assert code == 0 and err == ""
    d = json.loads(out)
    assert d["element_motion"] == {"mesh": "double-sided", "stop": "double-sided"}
    assert {(c["element"], c["side"]) for c in d["crossings"]} == {
        (e, s) for e in NAMES for s in ("drive", "back")}


@pytest.mark.parametrize("argv", [
    ["orbit"],
    ["lyapunov", "--periods", "50", "--transient", "5"],
    ["bifurcation", "--param", "a1", "--from", "0.1", "--to", "0.3", "--num", "4", "--transient", "5",
     "--record", "8"],
    ["map2d", "--param", "a1", "0.1", "0.3", "3", "--param2", "c", "0.04", "0.06", "2", "--periods", "20",
     "--transient", "5"],
    ["continue", "--param", "a1", "--from", "0.2", "--to", "0.25"],
    ["attractors", "--grid", "3", "--transient", "10", "--record", "16"],
    ["grazing", "--u0", "0.5", "--v0", "0.1", "--periods", "2"],
    ["response", "--param", "omega", "--from", "0.6", "--to", "0.8", "--num", "4", "--transient", "5",
     "--record", "8"],
    ["regimes", "--param", "a1", "0.1", "0.3", "3", "--param2", "c", "0.04", "0.06", "2", "--periods", "20",
     "--transient", "5", "--loci", "0"],
], ids=lambda a: a[0])
def test_every_analysis_runs_and_speaks_the_model(cfg, capsys, argv):
    code, out, err = run(capsys, cfg, *argv, "--json")
    assert code == 0, err
    d = json.loads(out)
    text = json.dumps(d)
    # no paper-only class for the model as a whole: every class printed is an element's
    for cls in ("single-sided", "double-sided", "no-impact", "no-contact", "back-side"):
        for m in _motions(d):
            assert m != cls, f"{argv[0]} prints the bare class {cls!r} for a two-element model"
    if argv[0] not in ("lyapunov", "continue", "response"):  # these print no motion class
        assert "mesh" in text and "stop" in text, argv[0]


def _motions(d):
    """Every value of a key "motion" in a JSON document."""
    if isinstance(d, dict):
        for k, v in d.items():
            if k == "motion" and isinstance(v, str):
                yield v
            else:
                yield from _motions(v)
    elif isinstance(d, list):
        for v in d:
            yield from _motions(v)


def test_grazing_names_boundaries_by_element_and_side(cfg, capsys):
    code, out, err = run(capsys, cfg, "grazing", "--which", "stop:sideways", "--solve-load", "0", "1")
    assert code == 2 and "mesh:drive" in err and "stop:back" in err
    code, out, err = run(capsys, cfg, "grazing", "--periods", "2")
    assert code == 2 and "--u0" in err
    # a trajectory started on the mesh's drive boundary at rest grazes it there
    code, out, err = run(capsys, cfg, "grazing", "--u0", "1", "--v0", "0", "--periods", "1", "--json")
    assert code == 0
    gz = json.loads(out)["cases"][0]["grazings"]
    assert gz and all(g["boundary"] in ("mesh drive", "mesh back", "stop drive", "stop back") for g in gz)
    assert any(g["element"] == "mesh" and g["contact_side"] == "drive" for g in gz)
