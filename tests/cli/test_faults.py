"""Numerical faults are reported, not hidden: status fields, one-line messages, exit status 3."""

import json

from gearsym.cli import main

RESONANT = ["--xi", "0", "--k1", "0", "--omega", "1", "--f-e", "10", "--f-av", "2", "--u0", "2",
            "--transient", "0", "--periods", "50000"]


def test_unbounded_growth_stops_with_a_status(capsys):
    code = main(["simulate", *RESONANT, "--json"])
    cap = capsys.readouterr()
    assert code == 3
    assert json.loads(cap.out)["status"] == "diverged"
    assert len(cap.err.strip().splitlines()) == 1 and "xi > 0" in cap.err


def test_lyapunov_of_a_diverging_run_has_no_exponents(capsys):
    code = main(["lyapunov", *RESONANT, "--json"])
    cap = capsys.readouterr()
    d = json.loads(cap.out)
    assert code == 3 and d["status"] == "diverged" and d["exponents"] is None


def test_short_lyapunov_run_says_so(capsys):
    code = main(["lyapunov", "--f-av", "0.058", "--periods", "50", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and d["status"] == "not-converged"
    assert abs(d["sum"] + 0.048) < 1e-12  # the invariant holds even on a short run


def test_shooting_failure_reports_residual_and_a_hint(capsys):
    # a tolerance below rounding cannot be met: Newton stops at its iteration limit and says so
    code = main(["orbit", "--f-av", "0.08", "--tol", "1e-30", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 3 and d["converged"] is False and d["status"] == "not-converged"
    assert d["residual"] > 1e-30 and "--guess" in d["message"] and "residual" in d["message"]
