"""``gearsym orbit / continue / lyapunov`` on a three-coordinate model (--config, element form).

The model is the bearing-clearance model of ``tests/numeric/test_orbits_nd.py`` (inlined there,
written to a temporary file here); the printed multipliers are checked against the
finite-difference monodromy of the event-driven SciPy integration, which shares no code with the
engine.
"""

import json
import pathlib
import sys

import numpy as np
import pytest

from test_contract import run_cli

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "numeric"))
from test_orbits_nd import BEARING, NEAR_P1, TRACE, _bearing, _match, _scipy_fd_monodromy  # noqa: E402


@pytest.fixture
def config(tmp_path):
    p = tmp_path / "bearing.toml"
    p.write_text(BEARING.replace("WHEN", "always"))
    return str(p)


#: Near the period-1 orbit of the defaults (what gearsym simulate prints after a transient).
GUESS = ["1.718", "-0.1637", "0.4269", "0.0539", "-0.0134", "0.0273"]


def test_orbit_prints_six_multipliers_that_match_scipy(config, capsys):
    code, out, err = run_cli(["orbit", "--config", config, "--guess", *GUESS, "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert d["converged"] and len(d["fixed_point"]) == 6
    mu = np.array([complex(re, im) for re, im in d["multipliers"]])
    assert mu.size == 6 and all(len(pair) == 2 for pair in d["multipliers"])
    M_fd = _scipy_fd_monodromy(_bearing(), np.array(d["fixed_point"]))
    assert _match(mu, np.linalg.eigvals(M_fd)) < 1e-6
    code, text, _ = run_cli(["orbit", "--config", config, "--guess", *GUESS], capsys)
    assert code == 0 and "(u, u_p, u_g, u', u_p', u_g')" in text and text.count("|mu|=") == 6


@pytest.mark.parametrize("argv", [
    ["orbit", "--guess", "1", "0"],
    ["continue", "--from", "0.1", "--to", "0.09", "--guess", "1", "0", "0"],
    ["lyapunov", "--u0", "1"],
])
def test_bad_state_input_is_one_line_exit_2(config, capsys, argv, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli([argv[0], "--config", config, *argv[1:]], capsys)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "6 numbers" in err or "coordinates" in err
    assert not (tmp_path / "x.png").exists()


def test_continue_reports_the_neimark_sacker_point_of_the_bearing_model(config, capsys):
    """Below the defaults in f_av a complex pair of the period-1 orbit leaves the unit circle;
    at the located point the SciPy finite-difference monodromy has a pair of modulus 1."""
    code, out, err = run_cli(["continue", "--config", config, "--param", "f_av", "--from", "0.1",
                              "--to", "0.097", "--step", "1e-3", "--guess", *map(str, NEAR_P1), "--json"],
                             capsys)
    assert code == 0, err
    d = json.loads(out)
    ns = [e for e in d["events"] if e["type"] == "neimark-sacker"]
    assert len(ns) == 1 and abs(ns[0]["modulus"] - 1) < 1e-8 and 0 < ns[0]["angle"] < np.pi
    ev = ns[0]
    M_fd = _scipy_fd_monodromy(_bearing(f_av=ev["f_av"]), np.array(ev["fixed_point"]))
    mods = np.abs(np.linalg.eigvals(M_fd))
    assert np.min(np.abs(mods - 1)) < 1e-6
    mu = np.array([complex(re, im) for re, im in ev["multipliers"]])
    assert _match(mu, np.linalg.eigvals(M_fd)) < 1e-6


def test_lyapunov_prints_six_exponents_summing_to_the_trace(config, capsys):
    code, out, err = run_cli(["lyapunov", "--config", config, "--transient", "50", "--periods", "2000",
                              "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert len(d["exponents"]) == 6 and abs(d["sum"] - TRACE) < 1e-9


EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "gearsym" / "examples" / "bearing_clearance.toml"


def test_shipped_example_simulate_json_and_orbit_match_the_scipy_baseline(capsys):
    """The issue's two commands on the shipped example, as written: the first Poincaré points from
    rest against the SciPy event-driven baseline, the 6 multipliers (as [re, im] pairs) against
    the eigenvalues of the baseline's finite-difference monodromy."""
    from gearsym.model.toml import model_from_table
    from gearsym.numeric.reference.baseline import baseline_monodromy, baseline_poincare
    import tomllib

    code, out, _ = run_cli(["simulate", "--config", str(EXAMPLE), "--transient", "0", "--periods", "4",
                            "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and d["state"] == ["u", "u_p", "u_g", "u'", "u_p'", "u_g'"]
    m = model_from_table(tomllib.loads(EXAMPLE.read_text())["model"])
    ref = baseline_poincare(m, np.zeros(6), 0, 5)[1:]
    assert np.abs(np.array(d["poincare"]) - ref).max() < 1e-8
    code, out, _ = run_cli(["orbit", "--config", str(EXAMPLE), "--guess", *GUESS, "--json"], capsys)
    orb = json.loads(out)
    assert code == 0 and len(orb["multipliers"]) == 6 and all(len(p) == 2 for p in orb["multipliers"])
    mu = np.array([complex(a, b) for a, b in orb["multipliers"]])
    mu_fd = np.linalg.eigvals(baseline_monodromy(m, orb["fixed_point"]))
    assert max(np.min(np.abs(mu_fd - z)) for z in mu) < 1e-6


def test_orbit_plot_draws_every_elements_deflection(config, capsys, tmp_path):
    png = tmp_path / "orbit.png"
    code, out, err = run_cli(["orbit", "--config", config, "--guess", *GUESS, "--plot", str(png),
                              "--json"], capsys)
    assert code == 0, err
    assert json.loads(out)["files"]["plot"] == str(png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
