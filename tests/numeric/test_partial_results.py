"""Partial results are not reported as success (issue 23 item 4).

* a continued branch that turns at a fold before ``stop`` ends with status ``turned-back``, its
  covered range and how to follow the other side (before: ``ok``, "turned back past the start
  value"); a branch lost to non-convergence is ``lost`` (exit status 3);
* ``simulate`` reports a period only when the Poincaré points repeat *and* stay there: on the
  bearing example, a stable period-1 focus (|mu| = 0.949) not yet reached, the points repeat every
  ~3.1 periods and were reported as period 3, status ok; now status ``not-settled``, no period,
  and a hint.  The sweeps' detector is unchanged.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from gearsym.params import PAPER
from gearsym.numeric.maps import continuation as C
from gearsym.status import Status


def test_a_branch_that_turns_at_a_fold_says_so():
    """The paper's near-grazing no-impact branch folds at f_av = 0.1064 (REPORT claim C27): asked to
    reach 0.05 it turns back; the status says so, with the covered range of its own points."""
    r = C.continue_orbit(PAPER, "f_av", 0.12, 0.05, guess=(1.294, 0.0), step=2e-3)
    assert r.status == Status.TURNED_BACK.label == "turned-back"
    vals = [p.value for p in r.branch]
    assert min(vals) > 0.1  # the branch never reached the requested end
    folds = [e for e in r.events if e.type == "fold"]
    assert folds and abs(folds[-1].value - min(vals)) < 2e-3
    # a fold: one multiplier at +1
    assert min(abs(m - 1) for m in folds[-1].multipliers) < 1e-3
    lo, hi = map(float, re.search(r"covers f_av in \[([0-9.e-]+), ([0-9.e-]+)\]", r.message).groups())
    assert lo == pytest.approx(min(vals), abs=1e-6) and hi == pytest.approx(max(vals), abs=1e-6)
    assert "--from 0.05 --to 0.1063" in r.message


def test_a_lost_branch_is_lost(monkeypatch):
    """A corrector that never converges loses the branch: status ``lost``, the last good point kept."""
    monkeypatch.setattr(C.OrbitProblem, "correct", lambda self, y, **kw: (None, None))
    r = C.continue_orbit(PAPER, "f_av", 0.1, 0.097)
    assert r.status == Status.LOST_BRANCH.label == "lost"
    assert r.last_good is not None and r.last_good.value == pytest.approx(0.1)


def test_continue_cli_reports_the_turn(capsys):
    """``gearsym continue``: exit 0 (a fold is a legitimate end) with status turned-back and the note."""
    import json

    from gearsym.cli import main

    code = main(["continue", "--from", "0.12", "--to", "0.05", "--guess", "1.294", "0", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and d["status"] == "turned-back"
    assert "turned back at a fold" in d["message"]


def _bearing():
    import tomllib
    from pathlib import Path

    import gearsym
    from gearsym.model.toml import model_from_table

    path = Path(gearsym.__file__).parent / "examples" / "bearing_clearance.toml"
    return model_from_table(tomllib.loads(path.read_text())["model"])


def test_simulate_does_not_report_the_spiral_of_an_unreached_focus_as_a_period():
    """The bearing example's stable period-1 orbit is a focus whose complex pair turns by about
    a third of a turn per period: points spiralling onto it repeat every 3 periods to within the
    detector's tolerance long before they settle.  They start 3e-6 from the fixed point along the
    leading eigenvector (from rest the orbit is reached only after a chaotic transient whose
    length rounding decides)."""
    from gearsym import defaults as D
    from gearsym.numeric.engine.flow import simulate
    from gearsym.numeric.engine.periods import detect_period, settling
    from gearsym.numeric.maps.orbits import find_periodic_orbit
    from test_orbits_nd import NEAR_P1

    m = _bearing()
    # the truth: a stable period-1 orbit whose leading multiplier is the points' contraction
    orb = find_periodic_orbit(m, 1, guess=NEAR_P1)
    w, V = np.linalg.eig(orb.monodromy)
    lead = float(np.max(np.abs(w)))
    assert orb.converged and orb.stable and 0.94 < lead < 0.96
    v = V[:, np.argmax(np.abs(w))].real
    x0 = orb.fixed_point + 3e-6 * v / np.linalg.norm(v)
    tr = simulate(m, x0, transient=0)
    assert detect_period(tr.poincare) == 3  # the shared detector reads the spiral as 3
    assert tr.status == "not-settled" and tr.period == 0
    assert "--transient" in tr.message and "gearsym orbit" in tr.message
    assert tr.to_dict()["status"] == "not-settled" and tr.to_dict()["period"] == 0
    assert settling(tr.poincare, 3)["rho"] == pytest.approx(lead, abs=0.01)
    # long enough, the points settle onto it: period 1
    late = simulate(m, x0, transient=1000, periods=D.SIMULATE_PERIODS)
    assert late.status == "ok" and late.period == 1
    assert np.max(np.abs(late.poincare[-1] - orb.fixed_point)) < 1e-6


def test_points_still_contracting_without_a_period_are_not_settled_not_aperiodic():
    """1e-4 from the bearing example's focus the points do not repeat within the detector's
    tolerance in 50 periods, yet they converge: not "aperiodic" with status ok, but not-settled,
    with the contraction rate of the orbit's leading multiplier; a chaotic paper load (positive
    largest Lyapunov exponent) stays aperiodic and ok."""
    from gearsym.numeric.engine.flow import simulate
    from gearsym.numeric.maps.lyapunov import lyapunov_spectrum
    from gearsym.numeric.maps.orbits import find_periodic_orbit
    from test_orbits_nd import NEAR_P1

    m = _bearing()
    orb = find_periodic_orbit(m, 1, guess=NEAR_P1)
    w, V = np.linalg.eig(orb.monodromy)
    v = V[:, np.argmax(np.abs(w))].real
    tr = simulate(m, orb.fixed_point + 1e-4 * v / np.linalg.norm(v), transient=0)
    assert (tr.status, tr.period, tr.mapping) == ("not-settled", 0, "")
    rho = float(tr.message.split("shrink by ")[1].split()[0])
    assert abs(rho - np.max(np.abs(w))) < 0.01
    assert tr.to_dict()["status"] == "not-settled" and "--transient" in tr.message
    chaos = simulate(PAPER.with_(f_av=0.05))
    assert (chaos.status, chaos.period, chaos.mapping) == ("ok", 0, "aperiodic")
    assert lyapunov_spectrum(PAPER.with_(f_av=0.05), periods=2000).exponents[0] > 0.01


def test_a_settled_paper_orbit_keeps_its_period():
    from gearsym.numeric.engine.flow import simulate

    for f_av, period in ((0.08, 1), (0.078, 2)):
        tr = simulate(PAPER.with_(f_av=f_av))
        assert (tr.period, tr.status, tr.message) == (period, "ok", "")


def test_a_branch_out_of_points_is_max_points_not_ok(capsys):
    """A branch that used its max_points before the end value stopped short: status
    ``max-points``, its covered range in the message, exit 3 from the CLI (before: status ok with a
    note, exit 0)."""
    import json

    from gearsym.cli import main

    r = C.continue_orbit(PAPER, "f_av", 0.3, 0.2, step=1e-3, max_points=3)
    assert r.status == Status.MAX_POINTS.label == "max-points"
    vals = [p.value for p in r.branch]
    assert min(vals) > 0.29  # 3 steps of at most 4e-3 from 0.3 cannot reach 0.2
    assert f"{min(vals):.6g}" in r.message and "0.2" in r.message
    code = main(["continue", "--from", "0.3", "--to", "0.2", "--step", "1e-3", "--max-points", "3",
                 "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 3 and d["status"] == "max-points"
