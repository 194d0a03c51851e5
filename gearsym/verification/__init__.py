"""Every check the toolkit has, in one package: run and tabulated by ``gearsym verify``, from
Python :func:`gearsym.face.verify` (``gs.verify``).

The package is one layer above what it checks (the model, the symbolic derivation, codegen, the
numeric engine, maps and references): it imports them, and nothing below imports it.  Its modules:

* :mod:`gearsym.verification.symbolic`: the SymPy checks (reduction, nondimensional fields,
  saltation, grazing, sliding; the same kinds for any model, n > 1 included);
* :mod:`gearsym.verification.numeric`: the engine against independent truths (closed forms, the
  mpmath reference, SciPy finite differences, the Liouville invariant);
* :mod:`gearsym.verification.analysis`: the bifurcation analysis (continuation against bisection
  and the grazing solver);
* :mod:`gearsym.verification.tangent_jump`: the derived saltation matrices against a
  finite-difference jump of the SciPy baseline's tangent;
* :mod:`gearsym.verification.discontinuity`: the 3/2 law of the discontinuity map near grazing
  (the ``discontinuity_map_3_2`` check).

A check is a function ``() -> (passed: bool, detail: str)`` listed in the ``CHECKS`` tuple of one
of the modules named in :data:`CHECK_MODULES` as ``(name, function)``; the checks run in the order
of that tuple, each module's in its own order.

``CHECKS`` are the paper model's checks (``gearsym verify``).  For another model
(``gearsym verify --config FILE`` with a ``[model]`` table) a module provides the hook
``model_checks(model) -> ((name, function), ...)``: the checks of that model, built from the
Model object passed in; modules without the hook contribute nothing for such a model.  The
symbolic checks (:func:`gearsym.verification.symbolic.model_checks`), the numeric ones
(:func:`gearsym.verification.numeric.model_checks`) and the saltation-versus-tangent-jump
cross-check (:func:`gearsym.verification.tangent_jump.model_checks`) plug in this way.

**n-coordinate models.**  A module's ``model_checks`` runs for a model with n > 1 coordinates only
when the module declares ``ND_READY = True`` (every module with the hook does today); the checks
of a module without it are reported as *not run* (``passed`` None, with the reason), never
skipped silently.
"""

from __future__ import annotations

import importlib
import time
from dataclasses import dataclass

#: The modules holding checks, in the order ``gearsym verify`` runs them.
CHECK_MODULES = (
    "gearsym.verification.symbolic",
    "gearsym.verification.numeric",
    "gearsym.verification.analysis",
    "gearsym.verification.tangent_jump",
)


@dataclass(frozen=True)
class CheckResult:
    """Outcome of one check."""

    name: str
    passed: bool | None  # None: not run (see the module docstring)
    detail: str
    seconds: float


def _modules():
    return (importlib.import_module(name) for name in CHECK_MODULES)


def available_checks(model=None) -> list[tuple[str, object]]:
    """All registered ``(name, function)`` pairs in a stable order.

    ``model`` None: the paper's ``CHECKS``; a Model: every module's ``model_checks(model)``.
    """
    out: list[tuple[str, object]] = []
    for mod in _modules():
        if model is None:
            out.extend(mod.CHECKS)
        elif hasattr(mod, "model_checks"):
            checks = mod.model_checks(model)
            if _n(model) > 1 and not getattr(mod, "ND_READY", False):
                why = (f"not run: {mod.__name__} needs the n-D engine for a model with "
                       f"{_n(model)} coordinates")
                checks = tuple((name, (lambda why=why: (None, why))) for name, _ in checks)
            out.extend(checks)
    return out


def _n(model) -> int:
    return getattr(getattr(model, "structure", None), "n", 1)


def run_checks(only: list[str] | None = None, model=None) -> list[CheckResult]:
    """Run the checks (all, or those named in ``only``) of the paper's model or of ``model``;
    an exception counts as a failure."""
    results = []
    for name, func in available_checks(model):
        if only and name not in only:
            continue
        t0 = time.perf_counter()
        passed, detail = outcome(func)
        results.append(CheckResult(name, passed, detail, time.perf_counter() - t0))
    return results


def outcome(func) -> tuple[bool | None, str]:
    """``(passed, detail)`` of one check ``func``: passed as a bool (None kept: not run), detail
    as text; an exception counts as a failure, reported with its error."""
    try:
        passed, detail = func()
    except Exception as exc:  # a crashing check is a failed check, reported with its error
        passed, detail = False, f"raised {type(exc).__name__}: {exc}"
    return (None if passed is None else bool(passed)), str(detail)


def verification_dict(results: list[CheckResult]) -> dict:
    """The ``gearsym verify --json`` dict of :func:`run_checks`' results: ``passed`` (every check
    that ran passed, and one did), each check's name, outcome and detail, the names not run."""
    ran = [r for r in results if r.passed is not None]
    return {
        "passed": all(r.passed for r in ran) and bool(ran),
        "checks": [{"name": r.name, "passed": r.passed, "detail": r.detail} for r in results],
        "not_run": [r.name for r in results if r.passed is None],
    }
