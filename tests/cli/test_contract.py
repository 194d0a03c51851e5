"""The command-line contract, checked on every sub-command's parser, and the newcomer's defects.

The contract (docs/command-line.md "The command-line contract", ``gearsym --help``): every
command takes ``--config`` (any option, required ones included) and ``--json``; every file-writing option
checks its extension before any work (png, pdf and svg for figures); written files are reported
as ``wrote PATH``; exit statuses 0/1/2/3 are documented.  The numbered tests refer to the defects
of issue 15.
"""

from __future__ import annotations

import argparse
import inspect
import json
import os

import numpy as np
import pytest

from gearsym.cli import CONTRACT, build_parser, main
from gearsym.cli.common import FIGURE_EXTENSIONS, OutputFile, option_keys
from gearsym.params import PARAM_NAMES, GearParams

PAPER_TOML = os.path.join(os.path.dirname(__file__), "..", "..", "gearsym", "examples", "paper.toml")


def subparsers() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def run_cli(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    cap = capsys.readouterr()
    return code, cap.out, cap.err


COMMANDS = sorted(subparsers())
#: Options that write a file (or, with metavar DIR, a folder).
WRITING = ("out", "plot", "spectrum", "write_report")
#: The smallest valid required options of each command (the rest is cheap).
MINIMAL = {
    "bifurcation": ["--param", "f_av", "--from", "0.08", "--to", "0.09", "--num", "2", "--transient", "5",
                    "--record", "4"],
    "map2d": ["--param", "f_av", "0.08", "0.09", "2", "--param2", "omega", "0.6", "0.62", "2",
              "--periods", "10", "--transient", "5"],
    "continue": ["--from", "0.1", "--to", "0.097"],
    "curve": ["--param", "omega", "--from", "0.61", "--to", "0.612", "--param2", "f_av", "--search", "0.1", "0.07"],
    "simulate": ["--transient", "10", "--periods", "5"],
    "lyapunov": ["--transient", "10", "--periods", "50"],
    "attractors": ["--grid", "3", "--transient", "20", "--record", "8"],
    "orbit": [],
    "grazing": [],
}


# ---------------------------------------------------------------------------- the parser walk


@pytest.mark.parametrize("cmd", COMMANDS)
def test_contract_every_command(cmd):
    sub = subparsers()[cmd]
    opts = {o: a for a in sub._actions for o in a.option_strings}
    assert "--config" in opts and "--json" in opts, cmd
    # a description line without reST markup, every option documented
    assert sub.description and "``" not in sub.description, cmd
    for a in sub._actions:
        if a.option_strings and a.dest != "help":
            assert a.help, (cmd, a.option_strings)
        # nothing is enforced by argparse alone: required options may come from --config
        assert not a.required, (cmd, a.option_strings)
    # every option may be given as a config key under its option name
    keys = option_keys(sub)
    for a in sub._actions:
        for o in a.option_strings:
            if o not in ("-h", "--help", "--config"):
                assert o.lstrip("-").replace("-", "_") in keys, (cmd, o)
    # model options come all together
    has_model = [n for n in PARAM_NAMES if f"--{n.replace('_', '-')}" in opts]
    assert has_model in ([], list(PARAM_NAMES)), cmd
    # every writing option validates its extension (or is a folder)
    for a in sub._actions:
        if a.dest in WRITING:
            if a.metavar == "DIR":
                continue
            assert isinstance(a.type, OutputFile), (cmd, a.dest)
            if a.dest in ("plot", "spectrum"):
                assert a.type.extensions == FIGURE_EXTENSIONS


def test_contract_epilog_documents_exit_codes(capsys):
    code, out, _ = run_cli(["--help"], capsys)
    assert code == 0
    for status in ("0  success", "1  a check failed", "2  bad input", "3  numerical fault"):
        assert status in out
    assert CONTRACT.splitlines()[0] in out


# (CLI command, option dest, library function, keyword) sharing one default
DEFAULT_PAIRS = [
    ("simulate", "transient", "gearsym.numeric.engine.flow:simulate", "transient"),
    ("simulate", "periods", "gearsym.numeric.engine.flow:simulate", "periods"),
    ("orbit", "period", "gearsym.numeric.maps.orbits:find_periodic_orbit", "period"),
    ("orbit", "tol", "gearsym.numeric.maps.orbits:find_periodic_orbit", "tol"),
    ("lyapunov", "transient", "gearsym.numeric.maps.lyapunov:lyapunov_spectrum", "transient"),
    ("lyapunov", "periods", "gearsym.numeric.maps.lyapunov:lyapunov_spectrum", "periods"),
    ("bifurcation", "transient", "gearsym.numeric.sweeps.sweep:bifurcation_sweep", "transient"),
    ("bifurcation", "record", "gearsym.numeric.sweeps.sweep:bifurcation_sweep", "record"),
    ("map2d", "periods", "gearsym.numeric.sweeps.sweep:map2d", "periods"),
    ("map2d", "transient", "gearsym.numeric.sweeps.sweep:map2d", "transient"),
    ("attractors", "grid", "gearsym.numeric.maps.attractors:find_attractors", "grid"),
    ("attractors", "u_range", "gearsym.numeric.maps.attractors:find_attractors", "u_range"),
    ("attractors", "v_range", "gearsym.numeric.maps.attractors:find_attractors", "v_range"),
    ("attractors", "transient", "gearsym.numeric.maps.attractors:find_attractors", "transient"),
    ("attractors", "record", "gearsym.numeric.maps.attractors:find_attractors", "record"),
    ("continue", "period", "gearsym.numeric.maps.continuation:continue_orbit", "period"),
    ("continue", "step", "gearsym.numeric.maps.continuation:continue_orbit", "step"),
    ("continue", "cascade", "gearsym.numeric.maps.continuation:continue_orbit", "cascade"),
    *[("curve", dest, "gearsym.numeric.maps.curves:continue_curve", kw) for dest, kw in (
        ("kind", "kind"), ("period", "period"), ("step", "step"), ("max_points", "max_points"))],
    ("grazing", "periods", "gearsym.numeric.maps.grazing_orbits:trajectory_grazings", "duration_periods"),
    ("grazing", "tol", "gearsym.numeric.maps.grazing_orbits:trajectory_grazings", "tol"),
    ("bench", "rounds", "gearsym.numeric.bench.against:compare_against", "rounds"),
    # the public face (gearsym.face) runs the commands
    *[(cmd, dest, f"gearsym.face:{func}", dest) for cmd, func, dests in (
        ("simulate", "simulate", ("transient", "periods")),
        ("orbit", "periodic_orbit", ("period", "tol")),
        ("lyapunov", "lyapunov_spectrum", ("transient", "periods")),
        ("bifurcation", "bifurcation_sweep", ("transient", "record", "sweep")),
        ("map2d", "map2d", ("periods", "transient")),
        ("attractors", "find_attractors", ("grid",)),
        ("continue", "continue_orbit", ("param", "period", "step", "cascade")),
        ("curve", "continue_curve", ("kind", "period", "step", "max_points")),
        ("response", "frequency_response", ("sweep", "transient", "record", "step")),
    ) for dest in dests],
]


@pytest.mark.parametrize("cmd,dest,func,kw", DEFAULT_PAIRS, ids=[f"{c}-{d}" for c, d, _, _ in DEFAULT_PAIRS])
def test_cli_and_api_share_defaults(cmd, dest, func, kw):
    import importlib

    mod, name = func.split(":")
    f = getattr(importlib.import_module(mod), name)
    api = inspect.signature(f).parameters[kw].default
    cli = subparsers()[cmd].get_default(dest)
    assert tuple(np.atleast_1d(cli)) == tuple(np.atleast_1d(api)), (cmd, dest, cli, api)


def test_model_defaults_are_the_papers():
    sub = subparsers()["orbit"]
    for n in PARAM_NAMES:
        assert sub.get_default(n) == getattr(GearParams(), n)


# ---------------------------------------------------------------------------- defect 1 (+8: messages)

FIGURE_RUNS = [
    ("simulate", "--plot"), ("simulate", "--spectrum"), ("orbit", "--plot"), ("lyapunov", "--plot"),
    ("bifurcation", "--plot"), ("map2d", "--plot"), ("continue", "--plot"), ("curve", "--plot"), ("attractors", "--plot"),
    ("grazing", "--plot"),
]


@pytest.mark.parametrize("cmd,opt", FIGURE_RUNS, ids=[f"{c}{o}" for c, o in FIGURE_RUNS])
def test_defect1_svg_figures_written_and_reported(cmd, opt, capsys, tmp_path):
    path = tmp_path / "fig.svg"
    code, out, err = run_cli([cmd, *MINIMAL[cmd], opt, str(path)], capsys)
    assert code == 0, err
    text = path.read_text()
    assert "<svg" in text and "</svg>" in text
    assert "CreationDate" not in text and "<dc:date>" not in text  # reproducible bytes
    assert f"wrote {path}" in out.splitlines()  # the one message format
    assert sorted(os.listdir(tmp_path)) == ["fig.svg"]


@pytest.mark.parametrize("cmd", [c for c in MINIMAL])
@pytest.mark.parametrize("bad", ["out.txt", "noext", "fig.jpeg"])
def test_defect1_bad_figure_names_rejected_up_front(cmd, bad, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli([cmd, *MINIMAL[cmd], "--plot", bad], capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and bad in lines[0] and ".png, .pdf or .svg" in lines[0]
    assert f"'gearsym {cmd} --help'" in lines[0]
    assert os.listdir(tmp_path) == []


def test_defect1_out_extension_checked(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli(["bifurcation", *MINIMAL["bifurcation"], "--out", "sweep.csv"], capsys)
    assert code == 2 and ".npz" in err and os.listdir(tmp_path) == []


# ---------------------------------------------------------------------------- defect 3


def test_defect3_orbit_reports_minimal_period(capsys):
    from gearsym.numeric.maps.orbits import find_periodic_orbit

    code, out, _ = run_cli(["orbit", "--period", "3", "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and d["period"] == 3 and d["converged"]
    assert d["minimal_period"] == 1 and "minimal period 1 < 3" in d["message"]
    # independent truth: it is the period-1 orbit (one forcing period maps it onto itself)
    one = find_periodic_orbit(GearParams(), 1)
    assert np.allclose(d["fixed_point"], one.fixed_point, atol=1e-8)
    code, out, _ = run_cli(["orbit", "--period", "3"], capsys)
    assert "(minimal period 1)" in out.splitlines()[0]


def test_defect3_true_period_two_is_kept(capsys):
    from gearsym.numeric.engine.flow import simulate

    code, out, _ = run_cli(["orbit", "--f-av", "0.078", "--period", "2", "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and d["minimal_period"] == 2 and d["message"] == ""
    tr = simulate(GearParams(f_av=0.078), d["fixed_point"], transient=0, periods=2)
    assert np.linalg.norm(tr.poincare[0] - d["fixed_point"]) > 1e-3  # not a fixed point of P
    assert np.linalg.norm(tr.poincare[1] - d["fixed_point"]) < 1e-8  # but of P^2


# ---------------------------------------------------------------------------- defect 4


def test_defect4_required_options_from_config(capsys, tmp_path):
    cfg = tmp_path / "sweep.toml"
    cfg.write_text('[model]\nxi = 0.03\n\n[run]\nparam = "f_av"\nfrom = 0.08\nto = 0.1\nnum = 3\n'
                   'record = 4\ntransient = 5\n\n[orbit]\nperiod = 2\n')
    code, out, err = run_cli(["bifurcation", "--config", str(cfg), "--to", "0.09", "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert np.allclose(d["table"]["value"], [0.08, 0.085, 0.09])  # from the file, --to from the command line
    assert d["record"] == 4
    code, out, err = run_cli(["bifurcation", "--json"], capsys)
    assert code == 2 and "--from" in err and "--config" in err


def test_defect4_config_list_and_flag_values(capsys, tmp_path):
    cfg = tmp_path / "o.toml"
    cfg.write_text("guess = [0.13, 0.06]\njson = true\n")
    code, out, err = run_cli(["orbit", "--config", str(cfg)], capsys)
    assert code == 0, err
    assert json.loads(out)["converged"]
    cfg.write_text("guess = [0.13]\n")
    code, out, err = run_cli(["orbit", "--config", str(cfg)], capsys)
    # --guess takes 2n numbers (any model): the count is checked against the model's state
    assert code == 2 and "--guess takes 2 numbers (u, u')" in err and "got 1" in err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("argv", [
    ["verify", "--only", "reduction_eq5", "--json"],
    ["derive", "--no-pdf", "--json"],
])
def test_defect4_commands_without_model_take_the_example_config(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli([*argv, "--config", PAPER_TOML], capsys)
    assert code == 0, err
    json.loads(out)


def test_defect4_reproduce_accepts_the_example_config(capsys):
    code, out, err = run_cli(["reproduce", "--config", PAPER_TOML, "--out", "/proc/version/x"], capsys)
    assert code == 2 and "config" not in err and "/proc/version/x" in err


# ---------------------------------------------------------------------------- defect 5


def test_defect5_num_one_with_two_ends_rejected(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli(["bifurcation", "--param", "f_av", "--num", "1", "--from", "0.05", "--to", "0.1"], capsys)
    assert code == 2 and "0.1" in err and "count" in err
    code, _, err = run_cli(["map2d", "--param", "f_av", "0.05", "0.1", "1", "--param2", "omega", "0.5", "0.6", "2"],
                           capsys)
    assert code == 2 and "0.1" in err
    code, out, err = run_cli(["bifurcation", "--param", "f_av", "--num", "1", "--from", "0.05", "--to", "0.05",
                              "--transient", "5", "--record", "3", "--json"], capsys)
    assert code == 0 and json.loads(out)["table"]["value"] == [0.05]


def test_defect5_cli_and_python_simulate_agree(capsys):
    from gearsym.numeric.engine.flow import simulate

    code, out, _ = run_cli(["simulate", "--f-av", "0.064", "--json"], capsys)
    tr = simulate(GearParams(f_av=0.064))
    assert np.array_equal(np.array(json.loads(out)["poincare"]), tr.poincare)


# ---------------------------------------------------------------------------- defect 7


def test_defect7_mistyped_option_suggests_and_points_to_subcommand(capsys):
    code, _, err = run_cli(["simulate", "--f_av", "0.1"], capsys)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1
    assert "did you mean '--f-av'" in lines[0] and "'gearsym simulate --help'" in lines[0]


def test_defect7_mistyped_config_key_and_command(capsys, tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[model]\nf_avv = 0.1\n")
    code, _, err = run_cli(["orbit", "--config", str(cfg)], capsys)
    assert code == 2 and "did you mean 'f_av'" in err and "'gearsym orbit --help'" in err
    cfg.write_text("[orbitt]\nperiod = 2\n")
    code, _, err = run_cli(["orbit", "--config", str(cfg)], capsys)
    assert code == 2 and "did you mean 'orbit'" in err
    code, _, err = run_cli(["simulat"], capsys)
    assert code == 2 and "did you mean 'simulate'" in err


def test_defect7_param_name_suggestion(capsys):
    code, _, err = run_cli(["bifurcation", "--param", "fav", "--from", "0.05", "--to", "0.1", "--num", "2"], capsys)
    assert code == 2 and "did you mean 'f_av'" in err


# ---------------------------------------------------------------------------- defect 8


def test_defect8_help_texts(capsys):
    from gearsym.verification import available_checks

    code, out, _ = run_cli(["verify", "--help"], capsys)
    for name, _ in available_checks():
        assert name in out
    code, out, _ = run_cli(["reproduce", "--help"], capsys)
    assert "``" not in out
    code, out, _ = run_cli(["bifurcation", "--help"], capsys)
    assert "FILE.csv" in " ".join(out.split())


def test_defect8_unwritable_out_message(capsys):
    code, _, err = run_cli(["bifurcation", *MINIMAL["bifurcation"], "--out", "/proc/x.npz"], capsys)
    assert code == 2 and "checkpoint" not in err and "'/proc' is not writable" in err


# ---------------------------------------------------------------------------- defect 9: figures


def _capture(monkeypatch, module):
    figs = []

    def keep(fig, path, pdf=False):
        figs.append(fig)
        return [path]

    monkeypatch.setattr(module, "savefig", keep)
    return figs


def test_defect9_continuation_plot(monkeypatch):
    from gearsym.numeric.maps.continuation import continue_orbit
    from gearsym.plotting import analysis

    res = continue_orbit(GearParams(), "f_av", 0.082, 0.074, cascade=1)
    pd = next(e for e in res.events if e.type == "period-doubling" and e.period == 1)
    figs = _capture(monkeypatch, analysis)
    analysis.plot_continuation(res, "x.png")
    ax, bx = figs[0].axes[:2]
    assert bx.get_yscale() == "log"
    # the period-2 branch starts at its PD marker; its multipliers there are the squares
    p2 = [ln for ln in ax.get_lines() if ln.get_label() == "period 2"]
    assert p2 and p2[0].get_xdata()[0] == pd.value and p2[0].get_ydata()[0] == pd.fixed_point[0]
    mods = sorted(np.abs(pd.multipliers) ** 2)
    firsts = sorted(ln.get_ydata()[0] for ln in bx.get_lines() if len(ln.get_xdata()) > 2
                    and ln.get_xdata()[0] == pd.value)
    assert np.allclose(firsts, mods)


def test_defect9_sweep_titles_give_the_fixed_parameters(monkeypatch):
    from gearsym.numeric.sweeps.sweep import bifurcation_sweep, map2d
    from gearsym.plotting import sweep as ps

    figs = _capture(monkeypatch, ps)
    base = GearParams(xi=0.03, k1=0.05)
    ps.plot_bifurcation(bifurcation_sweep(base, "f_av", [0.08, 0.09], transient=5, record=3), "b.png")
    title = figs[0].axes[0].get_title()
    assert r"\xi=0.03" in title and "k_1=0.05" in title and "f_{av}" not in title.split("\n")[1]
    ps.plot_map2d(map2d(base, "f_av", [0.08, 0.09], "omega", [0.6, 0.61], periods=5, transient=2), "m.png")
    sup = figs[1]._suptitle.get_text()
    assert r"\xi=0.03" in sup and r"\omega" not in sup and "f_{av}" not in sup


# ---------------------------------------------------------------------------- defect 10: spectrum


def test_defect10_spectrum_of_linear_response_is_the_closed_form():
    """k1 = 0 and no impact: u'' + 2 xi u' + u - 1 = f_av + f_e w^2 cos wt, a linear oscillator."""
    from gearsym.numeric.maps.spectrum import response_spectrum

    p = GearParams(f_av=0.25, k1=0.0)
    s = response_spectrum(p, (1.5, 0.0), transient=800, periods=16)
    w = p.omega
    assert s.amplitude_at(1.0) == pytest.approx(p.f_e * w * w / np.hypot(1 - w * w, 2 * p.xi * w), rel=1e-5)
    assert s.amplitude_at(0.0) == pytest.approx(1 + p.f_av, rel=1e-6)
    assert s.amplitude_at(2.0) < 1e-6 and s.amplitude_at(0.5) < 1e-6


def test_defect10_spectrum_shows_the_subharmonic_of_a_period_doubled_orbit(capsys, tmp_path):
    path = tmp_path / "s.png"
    code, out, _ = run_cli(["simulate", "--f-av", "0.064", "--periods", "32", "--spectrum", str(path), "--json"],
                           capsys)
    d = json.loads(out)["spectrum"]
    f, a = np.array(d["frequency"]), np.array(d["amplitude"])
    assert d["period"] == 4 and d["subharmonics"] == [0.25, 0.5, 0.75]
    # a period-4 response has lines at multiples of 1/4 only; Parseval against the time series
    on = np.isclose((f * 4) % 1, 0) | np.isclose((f * 4) % 1, 1)
    assert a[~on].max() < 1e-4 * a[on].max()
    assert a[np.isclose(f, 0.25)][0] > 1e-3 and path.stat().st_size > 1000


def test_defect10_lyapunov_plot_and_orbit_plot(capsys, tmp_path):
    for cmd in (["lyapunov", "--periods", "100"], ["orbit", "--f-av", "0.078", "--period", "2"]):
        path = tmp_path / f"{cmd[0]}.png"
        code, out, _ = run_cli([*cmd, "--plot", str(path), "--json"], capsys)
        assert code == 0 and json.loads(out)["files"]["plot"] == str(path)
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
