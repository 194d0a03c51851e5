"""Physical units: the round trip dimensionless -> physical gear -> dimensionless (1e-12), pint's
checks of every unit (exit 2 naming the key), and the shipped example."""

import math
import subprocess
import sys
import tomllib
from importlib import resources

import pytest

from gearsym.cli import main
from gearsym.errors import InputError
from gearsym.physical.units import gear_from_table, physical_gear

PAPER = {"xi": 0.024, "k1": 0.06, "omega": 0.61, "f_e": 0.25, "f_av": 0.08, "phi": 0.3}


@pytest.mark.parametrize("gear", [
    dict(I_p=4.9e-4, I_g=7.8e-3, R_p=0.03524, R_g=0.07048, k0=4e8, b=4e-5, pinion_teeth=25),
    dict(I_p=2.0e-2, I_g=3.0e-1, R_p=0.1, R_g=0.25, k0=1.5e9, b=1e-4, pinion_teeth=31),
])
def test_round_trip(gear):
    table = physical_gear(PAPER, **gear)
    back = gear_from_table(table).model
    for k, v in PAPER.items():
        assert abs(getattr(back, k) - v) <= 1e-12 * max(1.0, abs(v)), (k, getattr(back, k), v)


def test_rpm_and_scales_by_pint_and_definitions():
    """3000 rpm of a 20-tooth pinion is a 1000 Hz mesh: omega = 2 pi 1000 / omega_0, and the
    figure's axis maps omega back to 3000 rpm; x = b u, F = b k0 f."""
    t = {"pinion_inertia": "2.5e-4 kg*m**2", "gear_inertia": "1e-3 kg*m**2",
         "pinion_base_radius": "28 mm", "gear_base_radius": "56 mm", "mesh_stiffness": "3e8 N/m",
         "damping_ratio": 0.05, "backlash": "40 um", "input_torque": "50 N*m",
         "pinion_speed": "3000 rpm", "pinion_teeth": 20}
    g = gear_from_table(t)
    m_e = 2.5e-4 * 1e-3 / (1e-3 * 0.028**2 + 2.5e-4 * 0.056**2)
    w0 = math.sqrt(3e8 / m_e)
    assert g.model.omega == pytest.approx(2 * math.pi * 1000 / w0, rel=1e-13)
    assert g.pinion_rpm(g.model.omega) == pytest.approx(3000, rel=1e-13)
    assert g.model.f_av == pytest.approx((50 / 0.028) / (20e-6 * 3e8), rel=1e-13)
    assert g.dte_um(1.0) == pytest.approx(20.0, rel=1e-13)
    g2 = gear_from_table({**{k: v for k, v in t.items() if k != "pinion_speed"}, "mesh_frequency": "1 kHz"})
    assert g2.model.omega == pytest.approx(g.model.omega, rel=1e-13)


@pytest.mark.parametrize("key, value, word", [
    ("backlash", "40 umm", "backlash"),
    ("backlash", "40 kg", "backlash"),
    ("mesh_stiffness", "3e8 N", "mesh_stiffness"),
    ("pinion_speed", "3000 m", "pinion_speed"),
    ("damping_ratio", "0.05 s", "damping_ratio"),
    ("pinion_teeth", 20.5, "pinion_teeth"),
    ("input_torque", [1], "input_torque"),
])
def test_bad_units_exit_2(tmp_path, capsys, key, value, word):
    ex = tomllib.loads(resources.files("gearsym").joinpath("examples/spur_gear.toml").read_text())
    ex["gear"][key] = value
    lines = ["[gear]"] + [f"{k} = {_toml(v)}" for k, v in ex["gear"].items()]
    cfg = tmp_path / "bad.toml"
    cfg.write_text("\n".join(lines) + "\n")
    rc = main(["orbit", "--config", str(cfg)])
    err = capsys.readouterr().err
    assert rc == 2 and word in err and "Traceback" not in err and err.count("\n") == 1


def _toml(v):
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    return repr(v)


def test_missing_and_unknown_keys():
    with pytest.raises(InputError, match="missing key 'backlash'"):
        gear_from_table({"pinion_inertia": "1 kg*m**2", "gear_inertia": "1 kg*m**2",
                             "pinion_base_radius": "1 m", "gear_base_radius": "1 m",
                             "mesh_stiffness": "1 N/m", "input_torque": "1 N*m", "pinion_teeth": 3})
    with pytest.raises(InputError, match="unknown key 'backlsh'"):
        gear_from_table({"backlsh": "1 m"})


def test_example_runs_physical(tmp_path):
    cfg = resources.files("gearsym").joinpath("examples/spur_gear.toml")
    out = subprocess.run([sys.executable, "-m", "gearsym", "response", "--config", str(cfg),
                          "--from", "0.5", "--to", "0.6", "--num", "3", "--sweep", "up",
                          "--transient", "50", "--record", "4", "--units", "physical", "--json"],
                         capture_output=True, text=True, check=True)
    import json

    d = json.loads(out.stdout)
    phys = d["physical"]["branches"][0]
    g = gear_from_table(tomllib.loads(cfg.read_text())["gear"])
    assert phys["values"] == pytest.approx([g.pinion_rpm(v) for v in d["branches"][0]["values"]], rel=1e-12)
    assert phys["DTE peak-to-peak (µm)"] == pytest.approx([g.dte_um(v) for v in d["branches"][0]["u_p2p"]], rel=1e-12)
