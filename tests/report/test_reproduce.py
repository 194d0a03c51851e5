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
