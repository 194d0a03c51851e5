"""The public face (``import gearsym as gs``, :mod:`gearsym.face`; issue 21 item 3).

Checked against independent truths: the import is lazy (a fresh interpreter's ``sys.modules``);
``load_model`` gives the model the table's own parser gives; the face's analyses give the numbers
of the functions they wrap and their ``to_dict()`` is what the command's ``--json`` prints; the
figures are PNG files; the docstrings' examples run.
"""

from __future__ import annotations

import doctest
import json
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import gearsym as gs
from gearsym.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "gearsym" / "examples").glob("*.toml"))


def cli_json(argv, capsys) -> dict:
    """``gearsym ARGV --json`` run in-process: its exit status must be 0."""
    from gearsym.cli import main

    capsys.readouterr()
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def plain(d: dict) -> dict:
    """A dict as JSON gives it back (tuples as lists), to compare with the CLI's output."""
    return json.loads(json.dumps(d, allow_nan=False))


def test_import_is_lazy():
    """``import gearsym`` loads none of the numeric stack; the names are there all the same."""
    code = ("import sys, gearsym; v = gearsym.__version__; names = dir(gearsym); "
            "gearsym.InputError, gearsym.GearParams, gearsym.PAPER; "
            "print(sorted(m for m in ('numpy', 'scipy', 'numba', 'sympy', 'matplotlib') "
            "if m in sys.modules)); print(' '.join(names))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    loaded, names = out.stdout.splitlines()
    assert loaded == "[]", out.stdout + out.stderr
    for name in ("load_model", "periodic_orbit", "simulate", "verify", "Model", "InputError"):
        assert name in names.split()


def test_every_public_name_resolves():
    for name in gs.__all__:
        assert getattr(gs, name) is not None, name
    assert callable(gs.verify) and gs.verify.__module__ == "gearsym.face"
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        gs.nope  # noqa: B018


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_load_model_of_every_shipped_example(path):
    """The file's [model] table through its own parser (or the [gear] table's model), the
    physical scaling of a [gear] table attached; the other tables ignored."""
    from gearsym.model.toml import model_from_table
    from gearsym.physical.units import gear_from_table

    data = tomllib.loads(path.read_text())
    m = gs.load_model(str(path))
    assert m == gs.load_model(path)  # a Path as well as a str
    if "model" in data:
        assert m == model_from_table(data["model"])
    if "gear" in data:
        g = gear_from_table(data["gear"])
        assert m.physical.omega_0 == g.omega_0 and m.physical.b == g.b
        if "model" not in data:
            assert m == g.model
    else:
        assert m.physical is None


def test_load_model_ignores_run_and_command_tables(tmp_path):
    f = tmp_path / "m.toml"
    f.write_text('f_av = 0.3\n[run]\nperiods = 5\n[orbit]\nperiod = 2\n[model]\nk = [0.06, 0.03]\n'
                 'damping = "contact"\n')
    assert gs.load_model(f) == gs.gear_model(k=[0.06, 0.03], damping="contact")


def test_load_model_of_a_table():
    assert gs.load_model({"k": [0.06, 0.03], "backlash_back": 0.6}) == gs.gear_model(
        k=[0.06, 0.03], backlash_back=0.6)
    assert gs.load_model({"f_av": 0.1}) == gs.paper_model(f_av=0.1)
    assert gs.load_model(gs.GearParams(f_av=0.1)) == gs.paper_model(f_av=0.1)


@pytest.mark.parametrize("source, fragment", [
    ("no_such_file.toml", "'no_such_file.toml' does not exist"),
    ({"f_av": "high"}, "f_av = 'high' is not a number"),
    ({"k": [0.06], "wobble": 1}, "'wobble'"),
    (3, "load_model(3)"),
])
def test_load_model_bad_input_is_one_line(source, fragment):
    with pytest.raises(InputError) as exc:
        gs.load_model(source)
    assert fragment in str(exc.value) and "\n" not in str(exc.value)


@pytest.mark.parametrize("text, fragment", [
    ("[run]\nperiods = 3\n", "neither a [model] nor a [gear] table"),
    ("model = 3\n", "model = 3 must be a table"),
    ("[model\n", "is not valid TOML"),
])
def test_load_model_bad_file_is_one_line(tmp_path, text, fragment):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(InputError) as exc:
        gs.load_model(f)
    assert fragment in str(exc.value) and "\n" not in str(exc.value)


def test_with_replaces_values_and_names_unknown_ones():
    m = gs.load_model(ROOT / "gearsym" / "examples" / "gear_general.toml")
    m2 = m.with_(f_av=0.1, k2=0.01)
    assert (m2.f_av, m2.k2, m.f_av) == (0.1, 0.01, m.f_av) and m2.structure == m.structure
    with pytest.raises(InputError) as exc:
        m.with_(nope=1.0)
    msg = str(exc.value)
    assert "'nope'" in msg and all(p in msg for p in m.parameters) and "\n" not in msg
    spur = gs.load_model(ROOT / "gearsym" / "examples" / "spur_gear.toml")
    assert spur.with_(f_av=0.2).physical is spur.physical  # the scaling travels with the model


def test_periodic_orbit_is_find_periodic_orbit():
    """The face's orbit of the paper model: the numbers of the wrapped function on GearParams."""
    from gearsym.numeric.maps.orbits import find_periodic_orbit

    o = gs.periodic_orbit(gs.paper_model(f_av=0.08))
    ref = find_periodic_orbit(gs.GearParams(f_av=0.08))
    assert np.array_equal(o.fixed_point, ref.fixed_point)
    assert np.array_equal(o.multipliers, ref.multipliers)
    assert np.array_equal(o.moduli, np.abs(ref.multipliers))
    assert o.to_dict() == ref.to_dict() and o.to_dict()["moduli"] == o.moduli.tolist()


@pytest.mark.parametrize("config", [None, "gear_general.toml"])
def test_orbit_to_dict_is_the_cli_json(config, capsys):
    argv = ["orbit"] + (["--config", str(ROOT / "gearsym" / "examples" / config)] if config else [])
    model = gs.load_model(ROOT / "gearsym" / "examples" / config) if config else gs.paper_model()
    assert cli_json(argv, capsys) == {**plain(gs.periodic_orbit(model).to_dict()), "files": {}}


def test_other_to_dicts_are_the_cli_json(capsys):
    m = gs.paper_model(f_av=0.25)
    tr = gs.simulate(m, (1.5, 0.0), transient=20, periods=4)
    assert cli_json(["simulate", "--f-av", "0.25", "--u0", "1.5", "--transient", "20", "--periods", "4"],
                    capsys) == {**plain(tr.to_dict()), "files": {}}
    ly = gs.lyapunov_spectrum(m, (1.5, 0.0), transient=20, periods=50)
    assert cli_json(["lyapunov", "--f-av", "0.25", "--u0", "1.5", "--transient", "20", "--periods", "50"],
                    capsys) == {**plain(ly.to_dict()), "files": {}}
    r = gs.continue_orbit(gs.paper_model(), "f_av", 0.25, 0.24, guess=(1.3, 0.0))
    assert cli_json(["continue", "--from", "0.25", "--to", "0.24", "--guess", "1.3", "0"],
                    capsys) == {**plain(r.to_dict()), "files": {}}
    s = gs.bifurcation_sweep(gs.paper_model(), "f_av", [0.2, 0.25], transient=20, record=4)
    got = cli_json(["bifurcation", "--param", "f_av", "--from", "0.2", "--to", "0.25", "--num", "2",
                    "--transient", "20", "--record", "4"], capsys)
    want = {**plain(s.to_dict()), "files": {}}
    got.pop("seconds"), want.pop("seconds")  # wall time of each run
    assert got == want
    v = gs.verify(only=["saltation_identity"])
    assert cli_json(["verify", "--only", "saltation_identity"], capsys) == plain(v.to_dict())


def test_results_are_the_engines_with_plot(tmp_path):
    """The results keep their type (isinstance) and draw their command's figure as a PNG."""
    from gearsym.numeric.engine.flow import Trajectory
    from gearsym.numeric.maps.orbits import PeriodicOrbit

    m = gs.paper_model(f_av=0.08)
    o = gs.periodic_orbit(m)
    assert isinstance(o, PeriodicOrbit)
    png = o.plot(tmp_path / "orbit.png")
    assert png == tmp_path / "orbit.png" and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    tr = gs.simulate(m, transient=50, periods=5)
    assert isinstance(tr, Trajectory)
    p = tr.plot()  # no path: a new file in a fresh temporary folder
    assert p.name == "trajectory.png" and p.read_bytes()[:4] == b"\x89PNG"
    ly = gs.lyapunov_spectrum(m, transient=20, periods=50)
    assert ly.plot(tmp_path / "ly.svg").read_text().lstrip().startswith(("<?xml", "<svg"))
    s = gs.bifurcation_sweep(m, "f_av", [0.07, 0.08, 0.09], transient=20, record=4)
    assert s.plot(tmp_path / "s.png").stat().st_size > 0
    r = gs.continue_orbit(gs.paper_model(), "f_av", 0.25, 0.24, guess=(1.3, 0.0))
    assert r.plot(tmp_path / "c.png").stat().st_size > 0


def test_face_docstrings_run():
    """Every face function carries an example, and they run (doctest)."""
    import gearsym.face as face
    import gearsym.physical.files as files

    for name in ("load_model", "paper_model", "gear_model", "simulate", "periodic_orbit",
                 "continue_orbit", "continue_curve", "lyapunov_spectrum", "bifurcation_sweep", "map2d",
                 "frequency_response", "find_attractors", "verify", "derive", "reduction",
                 "saltation_matrices"):
        assert ">>> " in getattr(face, name).__doc__, name
    for mod in (face, files, gs):
        result = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
        assert result.failed == 0 and result.attempted > 0, mod.__name__


def test_readme_python_uses_the_face_and_runs(tmp_path, monkeypatch, capsys):
    """The README's Python blocks import only the face and run as written."""
    import re

    readme = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", readme, flags=re.S)
    assert blocks
    (tmp_path / "gearsym" / "examples").mkdir(parents=True)
    for f in EXAMPLES:
        (tmp_path / "gearsym" / "examples" / f.name).write_text(f.read_text())
    monkeypatch.chdir(tmp_path)
    for body in blocks:
        imports = re.findall(r"^\s*(?:import|from) (\S+)", body, flags=re.M)
        assert set(imports) <= {"gearsym", "numpy"}, imports
        exec(compile(body, "README.md", "exec"), {})  # the README's own code, not user input
    assert (tmp_path / "orbit.png").read_bytes()[:4] == b"\x89PNG"


def test_tutorial_python_uses_only_the_face():
    """docs/getting-started.md's Python imports gearsym as the face only (no module paths);
    tests/test_readme.py runs it."""
    import re

    page = (ROOT / "docs" / "getting-started.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", page, flags=re.S)
    assert len(blocks) >= 8
    imports = re.findall(r"^\s*(?:import|from) (\S+)", "\n".join(blocks), flags=re.M)
    assert set(imports) == {"gearsym", "numpy"}, imports
    assert "gearsym." not in "\n".join(blocks).replace("gearsym/", "")


def test_response_of_a_physical_model_is_the_cli_json(tmp_path, capsys):
    """A [gear] model's response carries the physical block the command prints, and draws in
    physical units."""
    spur = ROOT / "gearsym" / "examples" / "spur_gear.toml"
    r = gs.frequency_response(spur, "omega", np.linspace(0.5, 0.7, 3), sweep="up", transient=20, record=8)
    got = cli_json(["response", "--config", str(spur), "--from", "0.5", "--to", "0.7", "--num", "3",
                    "--sweep", "up", "--transient", "20", "--record", "8"], capsys)
    assert "physical" in got and got == {**plain(r.to_dict()), "files": {}}
    assert r.plot(tmp_path / "spur.png", units="physical").read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(InputError, match="physical scaling"):
        gs.frequency_response(gs.paper_model(), "omega", [0.5, 0.6], sweep="up", transient=5,
                              record=4).plot(tmp_path / "x.png", units="physical")


def test_plot_is_the_commands_figure(tmp_path, capsys):
    """``result.plot`` draws the figure the command's ``--plot`` writes, byte for byte (the figures
    are written without dates), the model's own boundaries and labels included."""
    general = ROOT / "gearsym" / "examples" / "gear_general.toml"
    m = gs.load_model(general)
    s = gs.bifurcation_sweep(m, "k2", np.linspace(0.0, 0.1, 4), transient=20, record=4)
    cli_json(["bifurcation", "--config", str(general), "--param", "k2", "--from", "0", "--to", "0.1",
              "--num", "4", "--transient", "20", "--record", "4", "--plot", str(tmp_path / "cli.png")], capsys)
    assert s.plot(tmp_path / "face.png").read_bytes() == (tmp_path / "cli.png").read_bytes()
    o = gs.periodic_orbit(m)
    cli_json(["orbit", "--config", str(general), "--plot", str(tmp_path / "cli_orbit.png")], capsys)
    assert o.plot(tmp_path / "orbit.png").read_bytes() == (tmp_path / "cli_orbit.png").read_bytes()
