"""The registry of ``gearsym verify``: every check lives in ``gearsym/verification/``, runs in one
fixed order, and a check's outcome is read the same way everywhere."""

import ast
from pathlib import Path

import gearsym
from gearsym import verification as V

ROOT = Path(gearsym.__file__).parent

#: ``gearsym verify``'s checks of the paper's model, in the order it prints them.
PAPER_CHECKS = ["reduction_eq5", "nondimensional_eq7", "saltation_identity", "grazing_conditions",
                "sliding_solution_eq31", "monodromy_determinant", "lyapunov_sum", "mpmath_agreement",
                "chain_rule_DP", "discontinuity_map_3_2", "continuation_determinant",
                "continuation_pd_vs_bisection", "continuation_grazing_vs_solver"]

#: The names that make a module a check module (the hooks the registry reads).
HOOKS = {"CHECKS", "ND_READY", "model_checks"}


def _hooks(source: str) -> set[str]:
    """The registry hooks a module defines at its top level."""
    out = set()
    for node in ast.parse(source).body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            out.add(node.name)
        elif isinstance(node, ast.Assign):
            out |= {t.id for t in node.targets if isinstance(t, ast.Name)}
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out.add(node.target.id)
    return out & HOOKS


def test_every_check_module_is_in_the_package():
    assert V.CHECK_MODULES and all(m.startswith("gearsym.verification.") for m in V.CHECK_MODULES)
    for name in V.CHECK_MODULES:
        assert (ROOT / "verification" / f"{name.rsplit('.', 1)[1]}.py").is_file(), name


def test_no_check_hooks_outside_the_package():
    """A module outside gearsym/verification/ that defines CHECKS, ND_READY or model_checks would
    be a second place of verification (and one the registry does not run)."""
    found = [f"{p.relative_to(ROOT)}: {sorted(h)}" for p in sorted(ROOT.rglob("*.py"))
             if p.relative_to(ROOT).parts[0] != "verification" and (h := _hooks(p.read_text()))]
    assert not found, "\n".join(found)


def test_the_hook_finder_sees_each_hook():
    assert _hooks("CHECKS = ()\nND_READY: bool = True\ndef model_checks(m):\n    pass\n") == HOOKS
    assert _hooks("def f():\n    CHECKS = ()\n") == set()


def test_the_paper_checks_in_their_order():
    assert [n for n, _ in V.available_checks()] == PAPER_CHECKS


def test_an_outcome_is_a_bool_or_none_and_text_and_an_exception_a_failure():
    assert V.outcome(lambda: (1, 2.5)) == (True, "2.5")
    assert V.outcome(lambda: (None, "not run: why")) == (None, "not run: why")

    def boom():
        raise ValueError("bad")

    assert V.outcome(boom) == (False, "raised ValueError: bad")
    r = V.run_checks(only=["saltation_identity"])
    assert [(c.name, c.passed) for c in r] == [("saltation_identity", True)]
