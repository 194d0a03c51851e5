"""``gearsym verify [--json] [--only NAME ...] [--config FILE]``: run every check and print a table.

Without a model file: the paper's checks.  A ``[model]`` table beyond the paper's shorthand runs
that model's checks (:func:`gearsym.verify.available_checks` with the model).
"""

from __future__ import annotations

import argparse
import json
import sys

from ..errors import InputError
from ..verify import available_checks, run_checks
from .common import add_config_option, did_you_mean


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("verify", help="run every symbolic and numeric check; exit 1 if any fails",
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog="checks (for --only):\n" + "\n".join(f"  {n}" for n, _ in available_checks()))
    p.add_argument("--json", action="store_true", help='print {"passed", "checks": [...]} as JSON')
    p.add_argument("--only", nargs="+", metavar="NAME", help="run only these checks (listed below)")
    add_config_option(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    model = getattr(args, "model_spec", None)
    if args.only:
        known = {n for n, _ in available_checks(model)}
        for name in args.only:
            if name not in known:
                raise InputError(f"unknown check {name!r}{did_you_mean(name, known)}; "
                                 f"known checks: {', '.join(sorted(known))}")
    results = run_checks(args.only, model)
    passed = all(r.passed for r in results) and bool(results)
    if args.json:
        out = {
            "passed": passed,
            "checks": [{"name": r.name, "passed": r.passed, "detail": r.detail} for r in results],
        }
        sys.stdout.write(json.dumps(out, indent=2) + "\n")
    else:
        width = max((len(r.name) for r in results), default=4)
        for r in results:
            mark = "PASS" if r.passed else "FAIL"
            sys.stdout.write(f"{mark}  {r.name:<{width}}  {r.detail}\n")
        sys.stdout.write(f"{sum(r.passed for r in results)}/{len(results)} checks passed\n")
    return 0 if passed else 1
