"""End-to-end test of ``gearsym reproduce --quick``: files, verdicts against independent numbers."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from gearsym.cli import main
from gearsym.numeric.maps.lyapunov import lyapunov_spectrum
from gearsym.numeric.maps.orbits import find_periodic_orbit
from gearsym.params import PAPER

FIGS = ("fig07_grazing", "fig08_grazing", "fig09_grazing", "fig10_phase", "fig11_phase",
        "fig12_mapping", "fig13_phase", "fig14_mapping", "fig15_floquet", "fig16_lyapunov",
        "fig17_bifurcation", "fig18_local", "fig19_transition", "extra_branches", "extra_basins",
        "stability_paper", "stability_bearing")


# all of this module's tests run on one pytest-xdist worker (--dist loadgroup), so that
# the module-scoped fixture `run` is computed once, not once per worker
pytestmark = pytest.mark.xdist_group("report/test_reproduce")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("rep")
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["reproduce", "--quick", "--out", str(out), "--json", "--no-progress",
                   "--workers", "2"])
    assert rc == 0
    return out, json.loads(buf.getvalue()), (out / "REPORT.md").read_text()


def _row(report: str, cid: str) -> list[str]:
    line = next(l for l in report.splitlines() if l.startswith(f"| {cid} |"))
    return [c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]]


def test_every_figure_and_report(run):
    out, summary, report = run
    for f in FIGS:
        for ext in ("png", "pdf"):
            p = out / "figures" / f"{f}.{ext}"
            assert p.exists() and p.stat().st_size > 1000, p
    assert "## Claims" in report and "## Corrections" in report
    assert sum(summary["verdicts"].values()) >= 15


def test_pd_verdict_matches_independent_bracket(run):
    _, _, report = run
    row = _row(report, "C19")
    f_pd = float(re.search(r"PD at f_av = ([0-9.]+)", row[3]).group(1))
    stable = find_periodic_orbit(PAPER.with_(f_av=f_pd + 5e-4))
    unstable = find_periodic_orbit(PAPER.with_(f_av=f_pd - 5e-4), guess=stable.fixed_point)
    assert stable.converged and unstable.converged
    assert stable.stable and not unstable.stable
    assert np.min(unstable.multipliers.real) < -1
    expected = "reproduced" if abs(f_pd - 0.0785) <= 0.001 else "not reproduced"
    assert row[5] == f"**{expected}**"


def test_lyapunov_sign_at_0058(run):
    _, _, report = run
    r = lyapunov_spectrum(PAPER.with_(f_av=0.058), transient=800, periods=4000)
    assert r.exponents[0] > 2e-3
    row = _row(report, "C23")
    m = re.search(r"0\.058: not periodic \(lambda_1=([-0-9.]+)\)", row[3])
    assert m and float(m.group(1)) > 0
    assert row[5] == "**reproduced**"


def test_report_deterministic_outside_timing(run, tmp_path):
    _, _, report = run
    assert "<!-- timing: begin -->" in report
    body = report.split("<!-- timing: begin -->")[0]
    assert re.search(r"\d+\.\d s", body) is None


def test_stability_chart_names_the_boundary_each_grazing_point_grazes(run):
    """The bearing example's line names, for every grazing-type point, the element and side it
    grazes, from the example's own elements (the figure's legend uses the same label)."""
    from importlib.resources import files

    import gearsym as gs

    _, _, report = run
    line = next(l for l in report.splitlines() if l.startswith("The bearing-clearance example"))
    names = gs.load_model(str(files("gearsym") / "examples" / "bearing_clearance.toml")).structure.element_names
    found = re.findall(r"(grazing-\w+) \((\w+) (drive|back)\) at omega", line)
    assert found and len(found) == line.count("grazing-")
    assert all(e in names for _, e, _ in found)


def test_stability_chart_pd_curve_brackets_a_doubling(run):
    """The REPORT's period-1 PD curve at its end omega = 0.8: shooting (no continuation) just above
    its f_av finds a stable period-1 orbit, just below one with a multiplier below -1."""
    _, _, report = run
    assert "## Stability chart (beyond the paper)" in report
    line = next(l for l in report.splitlines() if l.startswith("- PD of period 1:"))
    assert "status ok" in line
    q = float(re.search(r"At omega = 0\.8 the curve's f_av = ([0-9.]+)", line).group(1))
    p = PAPER.with_(omega=0.8)
    stable = find_periodic_orbit(p.with_(f_av=q + 5e-4))
    unstable = find_periodic_orbit(p.with_(f_av=q - 5e-4), guess=stable.fixed_point)
    assert stable.converged and unstable.converged
    assert stable.stable and np.min(unstable.multipliers.real) < -1


def _min_u(p, x0) -> float:
    """min u over one period of the orbit through x0 (the engine's exact extremes, one run)."""
    from gearsym.numeric.engine.flow import run_batch

    return float(run_batch(p, np.asarray(x0, float), n_transient=0, n_record=1).delta_min[0, 0])


@pytest.mark.parametrize("side, boundary", [("drive", 1.0)])
def test_stability_chart_grazing_curves_separate_the_motions(run, side, boundary):
    """The REPORT's grazing curve of the mesh's contact loss, named from the model: status ok,
    and at the curve's end omega the period-1 orbits found by shooting (no continuation, not the
    curve solver) just above and just below its f_av have their least u on either side of the
    boundary."""
    _, _, report = run
    line = next(l for l in report.splitlines() if l.startswith(f"- grazing of mesh:{side}:"))
    assert "status ok" in line
    om, q = (float(v) for v in re.findall(r"At omega = ([0-9.]+) the curve's f_av = ([0-9.]+);", line)[-1])
    p = PAPER.with_(omega=om)
    # the guess: the in-contact steady state of the constant-stiffness (k1 = 0) equation
    H = p.f_e * om ** 2 / (1 - om ** 2 + 2j * p.xi * om)
    guess = (1 + q + H.real, -om * H.imag)
    hi = find_periodic_orbit(p.with_(f_av=q + 1e-4), guess=guess)
    lo = find_periodic_orbit(p.with_(f_av=q - 1e-4), guess=hi.fixed_point)
    assert hi.converged and lo.converged and hi.period == lo.period == 1
    m_hi, m_lo = _min_u(p.with_(f_av=q + 1e-4), hi.fixed_point), _min_u(p.with_(f_av=q - 1e-4), lo.fixed_point)
    assert (m_hi - boundary) * (m_lo - boundary) < 0, (m_hi, m_lo)


_SERIAL_SIDE = """\
import sys
from pathlib import Path
from gearsym.report import bearing_section as BS, response_section as RS
out = Path(sys.argv[1])
for name in sys.argv[2:]:
    mod = {"response": RS, "bearing": BS}[name]
    mod.figures(mod.compute(True), out)
"""


def test_second_process_gives_the_serial_files(run, tmp_path):
    """The sections computed in reproduce's second process (--workers 2) draw the same bytes as
    the same sections computed serially in one pinned interpreter."""
    import subprocess
    import sys

    from gearsym.report.pinning import pinned_environment
    from gearsym.report.reproduce import SIDE_SECTIONS

    out, summary, report = run
    assert "- processes: 2 (the sections response, bearing" in report
    # the response section (the cheaper of the two; both run through the same worker code)
    assert "response" in SIDE_SECTIONS
    child = subprocess.run([sys.executable, "-c", _SERIAL_SIDE, str(tmp_path), "response"],
                           env=pinned_environment(), capture_output=True, text=True, timeout=900)
    assert child.returncode == 0, child.stderr
    drawn = sorted(p.name for p in tmp_path.iterdir())
    assert len(drawn) >= 6  # response_primary, response_subharmonic, regimes: png + pdf
    for name in drawn:
        assert (out / "figures" / name).read_bytes() == (tmp_path / name).read_bytes(), name


def test_workers_below_one_is_exit_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:  # argparse's own one-line error
        main(["reproduce", "--quick", "--out", str(tmp_path), "--workers", "0"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "0" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "REPORT.md").exists()


def test_unwritable_out_is_exit_2(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["reproduce", "--quick", "--out", str(f)]) == 2
    assert "error" in capsys.readouterr().err


# ------------------------------------------------------------------ every claim's command, as written


def _command_json(cmd: str):
    """Run one ``gearsym ...`` command of the report through the CLI (adding --json); its result."""
    import contextlib
    import io
    import shlex

    argv = shlex.split(cmd)
    assert argv[0] == "gearsym"
    argv = argv[1:] + ([] if "--json" in argv else ["--json"])
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(argv)
    assert rc == 0, cmd
    return json.loads(buf.getvalue())


def _commands(report: str, cid: str) -> list[str]:
    cell = _row(report, cid)[4]
    assert cell.startswith("`") and cell.endswith("`"), cell
    return [c.strip() for c in cell.strip("`").split(" ; ")]


def _computed(report: str, cid: str) -> str:
    return _row(report, cid)[3].replace("\\|", "|")


def _near(extrema: list[dict]) -> dict:
    return {b: dict(e, distance=abs(e["u"] - b)) for b in (1, -1)
            for e in [min(extrema, key=lambda e: abs(e["u"] - b))]}


# the report's case names and the CLI's
_GRAZING_CASES = {"A": "fig7a/fig8a", "B": "fig7b", "B*": "fig7b (f_av=0.0596)", "C": "fig8b",
                  "C*": "fig8b (f_av=0.0596)"}


def test_claim_commands_grazing(run):
    """C04-C08: `gearsym grazing --periods 3 --json` gives the numbers of the claims."""
    from gearsym.report import claims as C

    _, _, report = run
    cmds = {c for cid in ("C04", "C05", "C06", "C07", "C08") for c in _commands(report, cid)}
    assert len(cmds) == 1
    out = _command_json(cmds.pop())
    by = {c["case"]: c for c in out["cases"]}
    R = {"grazing": {k: {"near": _near(by[v]["extrema"]), "motion": by[v]["motion"]}
                     for k, v in _GRAZING_CASES.items()}}
    for cid, rule in (("C04", C._c_eq32), ("C05", C._c_fig7a), ("C06", C._c_fig7b), ("C07", C._c_fig8a),
                      ("C08", C._c_fig8b)):
        assert rule(R)[0] == _computed(report, cid), cid


def test_claim_commands_attractors(run):
    """C09-C12: `gearsym attractors ...` and `gearsym simulate ...` (what (0, 0) reaches)."""
    from gearsym.report import claims as C

    _, _, report = run
    R = {"phase": {}}
    for key, fav, claim in (("fig10", 0.25, "no-impact"), ("fig11", 0.223, "single-sided"),
                            ("fig13", 0.233, "double-sided")):
        cid = {"fig10": "C09", "fig11": "C10", "fig13": "C11"}[key]
        att_cmd, sim_cmd = _commands(report, cid)
        A, z = _command_json(att_cmd), _command_json(sim_cmd)
        R["phase"][key] = {
            "attractors": [{"period": a["period"] or 0, "motion": a["motion"], "mapping": a["mapping"],
                            "basin_fraction": a["basin_fraction"]} for a in A["attractors"]],
            "from_origin": {"motion": z["motion"], "mapping": z["mapping"], "u_min": z["u_min"], "u_max": z["u_max"]},
            "claim": claim}
        assert C._c_phase(key)(R)[0] == _computed(report, cid), cid
    assert _commands(report, "C12") == _commands(report, "C10") + _commands(report, "C11")
    assert C._c_dbl_load(R)[0] == _computed(report, "C12")


def test_claim_commands_orbits(run):
    """C14, C15: `gearsym orbit ...` gives the orbit's motion, mapping and stability."""
    from types import SimpleNamespace

    from gearsym.params import GearParams
    from gearsym.report import claims as C

    _, _, report = run
    R = {"mappings": {}}
    for cid, key in (("C14", "single"), ("C15", "double")):
        (cmd,) = _commands(report, cid)
        d = _command_json(cmd)
        R["mappings"][key] = {"orbit": SimpleNamespace(params=GearParams(**d["params"]), motion=d["motion"],
                                                       mapping=d["mapping"], stable=d["stable"])}
    assert C._c_eq39(R)[0] == _computed(report, "C14")
    assert C._c_eq41(R)[0] == _computed(report, "C15")


def _cont_from_json(d):
    from types import SimpleNamespace

    def mu(m):
        return np.array([complex(a, b) for a, b in m])

    k = d["param"]
    branch = [SimpleNamespace(value=b[k], period=b["period"], multipliers=mu(b["multipliers"])) for b in d["branch"]]
    events = [SimpleNamespace(type=e["type"], value=e[k], period=e["period"], multipliers=mu(e["multipliers"]))
              for e in d["events"]]
    return SimpleNamespace(branch=branch, events=events)


def _lyap_from_json(d):
    t = d["table"]
    return {"values": np.array(t["value"]), "lyap": np.array(t["lyapunov"], dtype=float),
            "period": np.array(t["period"])}


def test_claim_commands_floquet_and_lyapunov_sweep(run):
    """C17-C22: the continuation of Fig. 15 and the Lyapunov sweep of Fig. 16, as cited."""
    from gearsym.report import claims as C
    from gearsym.report.reproduce import QUICK

    _, _, report = run
    cont_cmd, sweep_cmd = _commands(report, "C17")
    assert _commands(report, "C18") == [cont_cmd]
    cont = _cont_from_json(_command_json(cont_cmd))
    sweep = _command_json(sweep_cmd)
    L = dict(_lyap_from_json(sweep), persist=[], long_transient=10 * QUICK.lyap_transient)
    for extra in _commands(report, "C20")[1:]:
        d = _command_json(extra)
        L["persist"].append((d["table"]["value"][0], d["table"]["lyapunov"][0][0]))
    plain_sweep = sweep_cmd.removesuffix(" --json")
    assert _commands(report, "C20")[0] == plain_sweep
    pd = next(e for e in cont.events if e.type == "period-doubling")
    R = {"floquet": {"cont": cont, "pd": pd, "grid_pd": None}, "lyapunov": L, "settings": QUICK}
    assert C._c_det(R)[0] == _computed(report, "C17")
    assert C._c_stable079(R)[0] == _computed(report, "C18")
    # C19: the continuation's numbers (the grid interpolation is the run's cross-check)
    (pd_cmd,) = _commands(report, "C19")
    assert pd_cmd + " --json" == cont_cmd
    text = _computed(report, "C19")
    assert C._c_pd(R)[0] == re.sub(r"; grid interpolation [0-9.]+", "", text)
    for cid, rule in (("C20", C._c_mle_neg), ("C21", C._c_mle_pos), ("C22", C._c_consistent)):
        if cid != "C20":
            assert _commands(report, cid) == [plain_sweep]
        assert rule(R)[0] == _computed(report, cid), cid


def test_claim_commands_transition_and_cascade(run):
    """C23 (five loads: period and lambda_1), C24 (local diagram), C25 (down sweep)."""
    from types import SimpleNamespace

    from gearsym.report import claims as C
    from gearsym.report.reproduce import FIG19_LOADS, cascade_loads

    _, _, report = run
    cmds = _commands(report, "C23")
    assert len(cmds) == 2 * len(FIG19_LOADS)
    F = {}
    for f, sim, lya in zip(FIG19_LOADS, cmds[::2], cmds[1::2]):
        assert f"--f-av {f:g} " in sim and f"--f-av {f:g} " in lya
        F[f] = {"period": _command_json(sim)["period"], "lyap": _command_json(lya)["exponents"]}
    assert C._c_fig19({"fig19": F})[0] == _computed(report, "C23")
    (local,) = _commands(report, "C24")
    t = _command_json(local)["table"]
    assert C._c_route({"local": {"cascade": cascade_loads(t["value"], t["period"])}})[0] == _computed(report, "C24")
    (down,) = _commands(report, "C25")
    t = _command_json(down)["table"]
    R = {"global": {"down": SimpleNamespace(motion=np.array(t["motion"]), values=np.array(t["value"]))}}
    assert C._c_sequence(R)[0] == _computed(report, "C25")


def test_claim_commands_jump_and_fold(run):
    """C27 (the up and down sweeps, the fold) and C28 (the fold), as cited."""
    from types import SimpleNamespace

    from gearsym.report import claims as C

    _, _, report = run
    up_cmd, down_cmd, fold_cmd = _commands(report, "C27")
    assert _commands(report, "C28") == [fold_cmd]
    assert _commands(report, "C25") == [down_cmd]

    def sweep(cmd):
        t = _command_json(cmd)["table"]
        return SimpleNamespace(values=np.array(t["value"]), period=np.array(t["period"]),
                               direction=np.array(t["direction"]),
                               points=np.array(t["mean_u"], dtype=float)[:, None, None])

    cont = _command_json(fold_cmd)
    branch = SimpleNamespace(events=[SimpleNamespace(type=e["type"], period=e["period"], value=e["f_av"])
                                     for e in cont["events"]])
    R = {"global": {"up": sweep(up_cmd), "down": sweep(down_cmd)}, "branches": {"no-impact": [branch]}}
    R["jump"] = C.jump_summary(R)
    assert C._c_jump(R)[0] == _computed(report, "C27")
    assert C._c_jump_expl(R)[0] == _computed(report, "C28")
def _generated_by(report: str) -> str:
    """The command the report says generated it (its first line after the title)."""
    return re.search(r"Generated by `(gearsym [^`]*)`", report).group(1)


def test_claim_commands_reproduce(run):
    """C01, C03, C13, C16 cite the run itself: the fixture ran that command as written (into a tmp
    dir).  Their numbers are recomputed here by the Python steps of that command, and C13/C16's on
    the orbits that the C14/C15 `gearsym orbit` commands print (found without the run's attractor
    search): S - I vanishes at every crossing (one crossing per basic mapping of P5·P1 and
    P4·P3·P2·P1), and the chain-rule eigenvalues equal the commands' Floquet multipliers."""
    import sys

    from gearsym.numeric.maps.orbits import mapping_chain
    from gearsym.params import GearParams
    from gearsym.report import claims as C
    from gearsym.report.reproduce import QUICK
    from gearsym.symbolic.corrections import corrections

    RP = sys.modules["gearsym.report.reproduce"]  # the module (the package exports the function)
    _, _, report = run
    assert _generated_by(report) == "gearsym reproduce --quick"  # what the fixture ran
    for cid in ("C01", "C03", "C13", "C16"):
        assert _commands(report, cid) == ["gearsym reproduce --quick"], cid
    mappings = RP.compute_mappings(QUICK, RP.compute_phase(QUICK))
    R = {"mappings": mappings, "checks": RP.compute_checks(QUICK, mappings), "corrections": corrections()}
    for cid, rule in (("C01", C._c_32law), ("C03", C._c_sliding), ("C13", C._c_eq37), ("C16", C._c_eq42)):
        assert rule(R)[0] == _computed(report, cid), cid
    # the same claims on the orbits of the cited `gearsym orbit` commands
    orbits = {}
    for cid, key in (("C14", "single"), ("C15", "double")):
        (cmd,) = _commands(report, cid)
        d = _command_json(cmd)
        orb = find_periodic_orbit(GearParams(**d["params"]), 1, guess=d["fixed_point"])
        mu = np.sort_complex(np.array([complex(a, b) for a, b in d["multipliers"]]))
        assert d["mapping"] == orb.mapping
        assert np.max(np.abs(np.sort_complex(mapping_chain(orb).eigenvalues) - mu)) < 1e-10, cid
        orbits[key] = {"orbit": orb}
    sal = RP.compute_checks(QUICK, orbits)["saltation"]
    n_maps = sum(len(o["orbit"].mapping.split("·")) for o in orbits.values())
    assert sal["crossings"] == n_maps == 6 and sal["max_dev"] < 1e-12
    dev = float(re.search(r"max difference ([0-9.e+-]+)$", _computed(report, "C16")).group(1))
    assert dev < 1e-10


def test_claim_command_derive(run, tmp_path):
    """C02 cites `gearsym derive`: run into a tmp dir (without the PDF), the derivation's section on
    eq. (26)-(27) derives lambda with denominator 0 and its check passed, which is the claim's number."""
    from types import SimpleNamespace

    from gearsym.report import claims as C

    _, _, report = run
    (cmd,) = _commands(report, "C02")
    assert cmd == "gearsym derive"
    assert main(["derive", "--out", str(tmp_path / "derivations"), "--no-pdf"]) == 0
    tex = (tmp_path / "derivations" / "gear_pair.tex").read_text()
    sec = tex[tex.index("Eq.~(26)-(27)"):]
    sec = sec[:sec.index("\\subsection")]
    derived = sec[sec.index("\\textit{Derived:}"):]
    assert re.search(r"\\lambda = \\frac\{x_\{2\}\}\{0\}", derived), derived
    passed = re.search(r"\\checkline\{\\textbf\{(\w+)\}", sec).group(1) == "passed"
    R = {"corrections": (SimpleNamespace(equation="(26)-(27)", passed=passed),)}
    computed, verdict, _ = C._c_lambda(R)
    assert computed == _computed(report, "C02") and f"**{verdict}**" == _row(report, "C02")[5]


def test_claim_command_alternation(run):
    """C26: `gearsym simulate` prints the impacts period by period; they are the claim's numbers,
    and a count written here from the trajectory's own per-period mappings (flow.simulate's
    binning, not the impacts module) gives the same."""
    from gearsym.numeric.engine.flow import simulate
    from gearsym.report import claims as C
    from gearsym.symbolic.paper import MAPPING_BY_ENDS

    _, _, report = run
    (cmd,) = _commands(report, "C26")
    out = _command_json(cmd)
    imp = out["impacts"]
    assert C._c_alternate({"fig19": {"alternation": imp}})[0] == _computed(report, "C26")
    # independent count: a period is double-sided when one of its basic mappings starts or ends on u = -1
    back = {m.name for (dep, arr), m in MAPPING_BY_ENDS.items() if {dep, arr} & {"dD23", "dD32"}}
    argv = cmd.split()
    n = int(argv[argv.index("--periods") + 1])
    tr = simulate(PAPER.with_(f_av=float(argv[argv.index("--f-av") + 1])), (0.0, 0.0),
                  transient=int(argv[argv.index("--transient") + 1]), periods=n)
    kinds = []
    for m in tr.period_mappings:
        names = set(m.split("·")) if m else set()
        kinds.append(2 if names & back or any("dD23" in x or "dD32" in x for x in names) else (1 if names else 0))
    seq = [k for k in kinds if k]
    assert (kinds.count(1), kinds.count(2), kinds.count(0)) == (
        imp["single_periods"], imp["double_periods"], imp["no_impact_periods"])
    assert sum(a != b for a, b in zip(seq, seq[1:])) == imp["switches"] and len(kinds) == n == imp["periods"]
    assert imp["double_periods"] > 0 and imp["single_periods"] > 0


def test_frequency_response_section(run):
    """The section exists, its figures were written, and the jump intervals it states bracket the
    folds it states (both computed: sweeps and continuation share no event logic), the band
    width being the distance of the outermost folds."""
    out, _, report = run
    sec = report[report.index("## Frequency response (beyond the paper)"):]
    for f in ("response_primary", "response_subharmonic", "regimes"):
        assert (out / "figures" / f"{f}.png").stat().st_size > 1000
    folds = [float(x) for x in re.search(r"folds at omega = ([0-9., ]+)\.", sec).group(1).split(", ")]
    jumps = re.findall(r"sweep jumps between omega = ([0-9.]+) and ([0-9.]+)", sec)
    assert len(jumps) >= 2
    for lo, hi in jumps:
        assert any(float(lo) - 5e-5 <= f <= float(hi) + 5e-5 for f in folds), (lo, hi, folds)
    width = float(re.search(r"hysteresis band \(between the outermost folds\): ([0-9.]+)", sec).group(1))
    assert abs(width - (max(folds) - min(folds))) < 2e-4


def test_bearing_section(run):
    """The n-D section: its figures, and the rigid-bearing numbers it states equal the paper
    model's sweep re-run through the CLI on the same values; the exponent sums meet tr A."""
    from gearsym.numeric.bench import bearing_model
    from gearsym.report.bearing_section import FAV, QUICK

    out, summary, report = run
    sec = report[report.index("## Bearing clearances (beyond the paper)"):]
    if bearing_model() is None:
        assert "Not computed" in sec
        return
    for f in ("bearing_bifurcation", "bearing_map2d"):
        assert (out / "figures" / f"{f}.png").stat().st_size > 1000
    d = _command_json(f"gearsym bifurcation --param f_av --from {FAV[0]} --to {FAV[1]} --num {QUICK.num} "
                      f"--transient {QUICK.transient} --record {QUICK.record} --lyapunov")
    m = re.search(r"values with lambda1 > 0: (\d+) \(bearings\) vs (\d+) \(rigid bearings\)", sec)
    assert int(m.group(2)) == d["chaotic_values"]
    p1 = re.search(r"attractor is period 1: (\d+) vs (\d+)", sec)
    assert int(p1.group(2)) == d["periods_detected"].get("1", 0)
    assert float(re.search(r"max deviation ([0-9.e+-]+)\)", sec).group(1)) <= 1e-9
    for e in [x.name for x in bearing_model().structure.elements]:
        line = next(ln for ln in sec.splitlines() if ln.startswith(f"- {e}: "))
        assert sum(int(n) for n in re.findall(r" (\d+)(?:,| \()", line)) == QUICK.num
    assert "Continued period-1 branch" in sec and "Two-parameter map f_av x omega" in sec
