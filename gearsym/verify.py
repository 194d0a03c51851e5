"""``gearsym verify``: every check the toolkit has, run and tabulated.

A check is a function ``() -> (passed: bool, detail: str)`` listed in the ``CHECKS`` tuple of one
of the modules named in :data:`CHECK_MODULES` as ``(name, function)``.  Modules that do not exist
yet are skipped, so each layer adds its checks without touching this file's logic.
"""

from __future__ import annotations

import importlib
import time
from dataclasses import dataclass

CHECK_MODULES = (
    "gearsym.symbolic.checks",
    "gearsym.numeric.checks",
    "gearsym.numeric.analysis_checks",
)


@dataclass(frozen=True)
class CheckResult:
    """Outcome of one check."""

    name: str
    passed: bool
    detail: str
    seconds: float


def available_checks() -> list[tuple[str, object]]:
    """All registered ``(name, function)`` pairs in a stable order."""
    out: list[tuple[str, object]] = []
    for modname in CHECK_MODULES:
        try:
            mod = importlib.import_module(modname)
        except ModuleNotFoundError as exc:
            if exc.name == modname:
                continue
            raise
        out.extend(mod.CHECKS)
    return out


def run_checks(only: list[str] | None = None) -> list[CheckResult]:
    """Run the checks (all, or those named in ``only``); an exception counts as a failure."""
    results = []
    for name, func in available_checks():
        if only and name not in only:
            continue
        t0 = time.perf_counter()
        try:
            passed, detail = func()
        except Exception as exc:  # a crashing check is a failed check, reported with its error
            passed, detail = False, f"raised {type(exc).__name__}: {exc}"
        results.append(CheckResult(name, bool(passed), str(detail), time.perf_counter() - t0))
    return results
