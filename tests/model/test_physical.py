"""Physical units on the command line (issue 23 item 5): with a ``[gear]`` section every command
reads physical inputs (torque, speed, mesh frequency) and prints the scaling and physical values.

The truths are hand computations from the TOML numbers with plain math (no gearsym code):
m_e = I_p I_g / (I_g R_p^2 + I_p R_g^2), omega_0 = sqrt(k_0 / m_e), b = backlash / 2,
F_av = T_p / R_p (the static balance T_g = T_p R_g / R_p), f_av = F_av / (b k_0),
omega = omega_h / omega_0 with omega_h = z_p 2 pi n_p (n_p in rev/s) or 2 pi f_h (f_h in Hz).
"""

import json
import math
import tomllib
from importlib import resources
from pathlib import Path

import pytest

from gearsym.cli import main

CFG = str(resources.files("gearsym").joinpath("examples/spur_gear.toml"))
#: SI factors of the units the example file writes (plain numbers, not pint)
_UNIT = {"mm": 1e-3, "um": 1e-6, "kg*m**2": 1.0, "N/m": 1.0, "N*m": 1.0, "rpm": 1 / 60}


def _si(text: str) -> float:
    number, unit = text.split(" ", 1)
    return float(number) * _UNIT[unit]


@pytest.fixture(scope="module")
def hand():
    """The scales of spur_gear.toml by hand."""
    g = tomllib.loads(Path(CFG).read_text())["gear"]
    I_p, I_g = _si(g["pinion_inertia"]), _si(g["gear_inertia"])
    R_p, R_g = _si(g["pinion_base_radius"]), _si(g["gear_base_radius"])
    k0, b = _si(g["mesh_stiffness"]), _si(g["backlash"]) / 2
    m_e = I_p * I_g / (I_g * R_p**2 + I_p * R_g**2)
    w0 = math.sqrt(k0 / m_e)
    z_p = g["pinion_teeth"]
    return dict(m_e=m_e, w0=w0, b=b, k0=k0, R_p=R_p, z_p=z_p, T=_si(g["input_torque"]),
                rev_s=_si(g["pinion_speed"]))


def _run(capsys, argv):
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_orbit_json_prints_scaling(capsys, hand):
    rc, out, _ = _run(capsys, ["orbit", "--config", CFG, "--json"])
    assert rc == 0
    d = json.loads(out)
    sc = d["physical"]["scaling"]
    assert sc["m_e"]["unit"] == "kg" and sc["m_e"]["value"] == pytest.approx(hand["m_e"], rel=1e-12)
    assert sc["omega_0"]["unit"] == "rad/s" and sc["omega_0"]["value"] == pytest.approx(hand["w0"], rel=1e-12)
    assert sc["length"]["value"] == pytest.approx(hand["b"], rel=1e-12)
    assert sc["force"]["value"] == pytest.approx(hand["b"] * hand["k0"], rel=1e-12)
    inp = d["physical"]["inputs"]
    assert inp["input_torque"]["value"] == pytest.approx(hand["T"], rel=1e-12)
    assert inp["input_torque"]["parameter"] == "f_av"
    assert inp["speed"]["value"] == pytest.approx(hand["rev_s"] * 60, rel=1e-12)
    # the dimensionless keys are unchanged beside it; the fixed point in µm is b u
    u = d["fixed_point"][0]
    assert d["physical"]["fixed_point"]["deflection"]["value"][0] == pytest.approx(hand["b"] * 1e6 * u, rel=1e-12)


def test_orbit_units_physical_accepted(capsys, hand):
    rc, out, err = _run(capsys, ["orbit", "--config", CFG, "--units", "physical"])
    assert rc == 0, err
    assert f"m_e = {hand['m_e']:.6g} kg" in out and "µm" in out and "rpm" in out
    rc, out, _ = _run(capsys, ["orbit", "--config", CFG, "--units", "dimensionless"])
    assert rc == 0 and "µm" not in out


def test_response_in_rpm_and_hz(capsys, hand):
    common = ["response", "--config", CFG, "--num", "3", "--sweep", "up", "--transient", "30",
              "--record", "4", "--json"]
    rc, out, _ = _run(capsys, common + ["--param", "speed", "--from", "7000 rpm", "--to", "9000 rpm"])
    assert rc == 0
    d = json.loads(out)
    br, phys = d["branches"][0], d["physical"]["branches"][0]
    want = [hand["z_p"] * 2 * math.pi * rpm / 60 / hand["w0"] for rpm in (7000, 8000, 9000)]
    assert br["values"] == pytest.approx(want, rel=1e-12)
    assert phys["values"] == pytest.approx([7000, 8000, 9000], rel=1e-12)
    assert phys["DTE peak-to-peak (µm)"] == pytest.approx([hand["b"] * 1e6 * v for v in br["u_p2p"]], rel=1e-12)
    assert phys["max mesh force (N)"] == pytest.approx([hand["b"] * hand["k0"] * v for v in br["force_max"]],
                                                       rel=1e-12)
    # the same sweep as mesh frequencies in Hz: 50 Hz is 2 pi 50 rad/s, not 50 rad/s
    rc, out, _ = _run(capsys, common + ["--param", "mesh_frequency", "--from", "50 Hz", "--to", "3 kHz"])
    assert rc == 0
    d = json.loads(out)
    assert d["branches"][0]["values"] == pytest.approx(
        [2 * math.pi * f / hand["w0"] for f in (50, 1525, 3000)], rel=1e-12)
    assert d["physical"]["branches"][0]["mesh_frequency_Hz"] == pytest.approx([50, 1525, 3000], rel=1e-12)


def test_response_text_is_physical(capsys):
    rc, out, _ = _run(capsys, ["response", "--config", CFG, "--param", "speed", "--from", "7000 rpm",
                               "--to", "9000 rpm", "--num", "3", "--sweep", "up", "--transient", "30",
                               "--record", "4"])
    assert rc == 0
    assert "speed 7000 to 9000 rpm (omega" in out and "DTE peak-to-peak" in out and "µm at" in out


def test_gear_pinion_speed_in_hz_counts_revolutions():
    """pinion_speed = "50 Hz" is 50 rev/s = 3000 rpm (pint alone reads Hz as 1/s = rad/s)."""
    from gearsym.physical.units import gear_from_table

    g = tomllib.loads(Path(CFG).read_text())["gear"]
    in_hz = gear_from_table({**g, "pinion_speed": "50 Hz"}).model.omega
    in_rpm = gear_from_table({**g, "pinion_speed": "3000 rpm"}).model.omega
    assert in_hz == pytest.approx(in_rpm, rel=1e-13)
    mesh = gear_from_table({**{k: v for k, v in g.items() if k != "pinion_speed"},
                            "mesh_frequency": f"{2 * math.pi * 50 * g['pinion_teeth']!r} rad/s"}).model.omega
    assert mesh == pytest.approx(in_rpm, rel=1e-13)


def test_bifurcation_in_input_torque_lands_at_f_av(capsys, hand):
    rc, out, _ = _run(capsys, ["bifurcation", "--config", CFG, "--param", "input_torque", "--from",
                               "100 N*m", "--to", "300 N*m", "--num", "3", "--transient", "20",
                               "--record", "2", "--json"])
    assert rc == 0
    d = json.loads(out)
    want = [T / hand["R_p"] / (hand["b"] * hand["k0"]) for T in (100, 200, 300)]
    assert d["table"]["value"] == pytest.approx(want, rel=1e-12)
    assert d["physical"]["values"]["input"] == "input_torque"
    assert d["physical"]["values"]["values"] == pytest.approx([100, 200, 300], rel=1e-12)


def test_continue_in_input_torque(capsys, hand):
    rc, out, _ = _run(capsys, ["continue", "--config", CFG, "--param", "input_torque", "--from",
                               "100 N*m", "--to", "105 N*m", "--json"])
    d = json.loads(out)
    assert d["param"] == "f_av"
    assert d["branch"][0]["f_av"] == pytest.approx(100 / hand["R_p"] / (hand["b"] * hand["k0"]), rel=1e-12)
    assert d["physical"]["branch"]["values"][0] == pytest.approx(100, rel=1e-12)


def test_regimes_axes_in_physical_inputs(capsys, hand):
    rc, out, _ = _run(capsys, ["regimes", "--config", CFG, "--param", "speed", "7000 rpm", "9000 rpm", "2",
                               "--param2", "input_torque", "80 N*m", "120 N*m", "2", "--loci", "0",
                               "--periods", "10", "--transient", "10", "--json"])
    assert rc == 0
    d = json.loads(out)
    axes = d["physical"]["axes"]
    assert axes["omega"]["values"] == pytest.approx([7000, 9000], rel=1e-12)
    assert axes["f_av"]["values"] == pytest.approx([80, 120], rel=1e-12)


@pytest.mark.parametrize("argv, fragment", [
    (["--param", "input_torque", "--from", "100 m", "--to", "300 N*m"], "'100 m' has dimension [length]"),
    (["--param", "input_torque", "--from", "100", "--to", "300 N*m"], "needs a value with its unit"),
    (["--param", "input_torque", "--from", "100 N*m", "--to", "300 N*mx"], "not a quantity pint understands"),
    (["--param", "f_av", "--from", "100 N*m", "--to", "300 N*m"], "input_torque"),
    (["--param", "speed", "--from", "1000 rpm", "--to", "2000 kg"], "--to"),
])
def test_bad_physical_input_is_one_line(capsys, tmp_path, argv, fragment):
    plot = tmp_path / "b.png"
    rc, out, err = _run(capsys, ["bifurcation", "--config", CFG, "--num", "3", "--plot", str(plot), *argv])
    assert rc == 2 and fragment in err and err.count("\n") == 1 and "Traceback" not in err
    assert not plot.exists()


def test_physical_input_needs_gear(capsys):
    rc, _, err = _run(capsys, ["response", "--param", "speed", "--from", "7000 rpm", "--to", "9000 rpm"])
    assert rc == 2 and "[gear]" in err and err.count("\n") == 1
    rc, _, err = _run(capsys, ["orbit", "--units", "physical"])
    assert rc == 2 and "[gear]" in err and err.count("\n") == 1


def test_physical_model_options(capsys, hand):
    """--input-torque and --speed set f_av and omega; "50 Hz" as a speed is 50 rev/s."""
    rc, out, _ = _run(capsys, ["simulate", "--config", CFG, "--input-torque", "150 N*m", "--speed", "50 Hz",
                               "--transient", "5", "--periods", "3", "--json"])
    assert rc == 0
    p = json.loads(out)["params"]
    assert p["f_av"] == pytest.approx(150 / hand["R_p"] / (hand["b"] * hand["k0"]), rel=1e-12)
    assert p["omega"] == pytest.approx(hand["z_p"] * 2 * math.pi * 50 / hand["w0"], rel=1e-12)
    for argv, fragment in ((["--speed", "5000 rpm", "--omega", "0.5"], "both set omega"),
                           (["--speed", "5000 rpm", "--mesh-frequency", "1 kHz"], "both set omega"),
                           (["--input-torque", "150 m"], "--input-torque")):
        rc, _, err = _run(capsys, ["simulate", "--config", CFG, *argv])
        assert rc == 2 and fragment in err and err.count("\n") == 1
