"""Every check the toolkit has, run and tabulated: ``gearsym verify``, from Python
:func:`gearsym.face.verify` (``gs.verify``).

A check is a function ``() -> (passed: bool, detail: str)`` listed in the ``CHECKS`` tuple of one
of the modules named in :data:`CHECK_MODULES` as ``(name, function)``.  Modules that do not exist
yet are skipped, so each layer adds its checks without touching this file's logic.

``CHECKS`` are the paper model's checks (``gearsym verify``).  For another model
(``gearsym verify --config FILE`` with a ``[model]`` table) a module provides the hook
``model_checks(model) -> ((name, function), ...)``: the checks of that model, built from the
Model object passed in; modules without the hook contribute nothing for such a model.  The
symbolic layer (:func:`gearsym.symbolic.checks.model_checks`), the saltation-versus-tangent-jump
cross-check (:func:`gearsym.tangent_jump.model_checks`) and, when it defines the hook, the numeric
layer (``gearsym.numeric.checks.model_checks``) plug in this way.

**n-coordinate models.**  A module's ``model_checks`` runs for a model with n > 1 coordinates only
when the module declares ``ND_READY = True`` (the symbolic layer does).  The numeric checks need
the n-D engine (``gearsym.numeric.engine.flow.run_batch`` / ``simulate`` on 2n-state models): until their
modules set ``ND_READY = True`` -- the plug-in point of the numeric n-D checks -- each of their
checks is reported as *not run* (``passed`` None, with the reason), never skipped silently.
"""

from __future__ import annotations

import importlib
import time
from dataclasses import dataclass

CHECK_MODULES = (
    "gearsym.symbolic.checks",
    "gearsym.numeric.checks",
    "gearsym.numeric.analysis_checks",
    "gearsym.tangent_jump",
)


@dataclass(frozen=True)
class CheckResult:
    """Outcome of one check."""

    name: str
    passed: bool | None  # None: not run (see the module docstring)
    detail: str
    seconds: float


def _modules():
    for modname in CHECK_MODULES:
        try:
            yield importlib.import_module(modname)
        except ModuleNotFoundError as exc:
            if exc.name == modname:
                continue
            raise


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
        try:
            passed, detail = func()
        except Exception as exc:  # a crashing check is a failed check, reported with its error
            passed, detail = False, f"raised {type(exc).__name__}: {exc}"
        results.append(CheckResult(name, None if passed is None else bool(passed), str(detail),
                                   time.perf_counter() - t0))
    return results


def verification_dict(results: list[CheckResult]) -> dict:
    """The ``gearsym verify --json`` dict of :func:`run_checks`' results: ``passed`` (every check
    that ran passed, and one did), each check's name, outcome and detail, the names not run."""
    ran = [r for r in results if r.passed is not None]
    return {
        "passed": all(r.passed for r in ran) and bool(ran),
        "checks": [{"name": r.name, "passed": r.passed, "detail": r.detail} for r in results],
        "not_run": [r.name for r in results if r.passed is None],
    }
