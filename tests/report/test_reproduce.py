"""End-to-end test of ``gearsym reproduce --quick``: files, verdicts against independent numbers."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from gearsym.cli import main
from gearsym.numeric.lyapunov import lyapunov_spectrum
from gearsym.numeric.orbits import find_periodic_orbit
from gearsym.params import PAPER

FIGS = ("fig07_grazing", "fig08_grazing", "fig09_grazing", "fig10_phase", "fig11_phase",
        "fig12_mapping", "fig13_phase", "fig14_mapping", "fig15_floquet", "fig16_lyapunov",
        "fig17_bifurcation", "fig18_local", "fig19_transition", "extra_branches", "extra_basins")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("rep")
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["reproduce", "--quick", "--out", str(out), "--json", "--no-progress"])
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
