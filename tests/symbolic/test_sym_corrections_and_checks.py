"""Corrections list and the verify checks."""

from gearsym.verification.symbolic import CHECKS
from gearsym.symbolic.corrections import corrections


def test_corrections_found_and_checked():
    cs = corrections()
    eqs = [c.equation for c in cs]
    for needed in ("(2)", "(4)", "(12)", "(17)", "(22)", "(29)", "(31)", "(40)", "Fig. 7"):
        assert needed in eqs
    assert any("(33)" in e for e in eqs)
    for c in cs:
        assert c.passed in (True, None), c.equation
        assert c.paper is not None and c.explanation and c.check


def test_checks_pass():
    names = [n for n, _ in CHECKS]
    assert names == [
        "reduction_eq5", "nondimensional_eq7", "saltation_identity", "grazing_conditions", "sliding_solution_eq31",
    ]
    for name, fn in CHECKS:
        ok, detail = fn()
        assert ok, (name, detail)
        assert isinstance(detail, str)
