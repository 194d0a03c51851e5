"""``gearsym verify [--json] [--only NAME ...] [--config FILE]``: run every check and print a table.

Without a model file: the paper's checks.  A ``[model]`` table beyond the paper's shorthand runs
that model's checks (:func:`gearsym.verification.available_checks` with the model).
"""

from __future__ import annotations

import argparse
import json
import sys

from ..errors import InputError
from ..verification import available_checks, run_checks, verification_dict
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
    out = verification_dict(results)
    ran = [r for r in results if r.passed is not None]
    not_run, passed = out["not_run"], out["passed"]
    if args.json:
        sys.stdout.write(json.dumps(out, indent=2) + "\n")
    else:
        width = max((len(r.name) for r in results), default=4)
        for r in results:
            mark = "NOT RUN" if r.passed is None else ("PASS" if r.passed else "FAIL")
            sys.stdout.write(f"{mark:<7}  {r.name:<{width}}  {r.detail}\n" if not_run else
                             f"{mark}  {r.name:<{width}}  {r.detail}\n")
        tail = f"; {len(not_run)} not run: {', '.join(not_run)}" if not_run else ""
        sys.stdout.write(f"{sum(bool(r.passed) for r in ran)}/{len(ran)} checks passed{tail}\n")
    return 0 if passed else 1
