"""``gearsym curve --kind pd --param P --from A --to B --param2 Q --search Q0 Q1``: a curve of period-doubling, fold, Neimark-Sacker or grazing points in two parameters.

The curve starts at the first event of its kind on the period-k branch at P = A continued in Q
from Q0 toward Q1, and is followed by pseudo-arclength continuation of its defining system
(:mod:`gearsym.numeric.maps.curves`) until P first reaches B; its last point has P == B exactly.
A curve that turns back in P, is lost or runs out of points before B, or a search that finds no
event, ends with exit status 3 and the covered range in the message.
"""

from __future__ import annotations

import argparse
import json

from .. import defaults as D
from ..errors import InputError
from ..model.convert import check_parameter
from ..status import OK
from .common import (add_force_option, add_model_options, add_output_option, emit, finite_float,
                     guard_output, params_from, positive_int, state_vector)

#: Curve kinds the command takes (the solver's KINDS; kept here so --help imports no numerics).
KINDS = ("pd", "fold", "ns", "grazing")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("curve", help="two-parameter curve of period-doubling, fold, Neimark-Sacker or grazing points")
    p.add_argument("--kind", choices=KINDS, default="pd",
                   help="pd (a multiplier at -1), fold (+1), ns (a complex pair on the unit circle; "
                        "n >= 2 coordinates) or grazing (zero-velocity contact with a boundary; one "
                        "coordinate); default pd")
    p.add_argument("--param", required=True, metavar="P", help="first parameter: any of the model's")
    p.add_argument("--from", dest="start", type=finite_float, required=True, metavar="A",
                   help="value of P where the curve starts")
    p.add_argument("--to", dest="stop", type=finite_float, required=True, metavar="B",
                   help="value of P where it ends (its last point has P == B exactly)")
    p.add_argument("--param2", required=True, metavar="Q", help="second parameter: any of the model's")
    p.add_argument("--search", type=finite_float, nargs=2, required=True, metavar=("Q0", "Q1"),
                   help="at P = A continue the period-k orbit at Q = Q0 toward Q1; start from its first "
                        "event of this kind")
    p.add_argument("--period", type=positive_int, default=D.CURVE_PERIOD,
                   help=f"period k of the orbits (default {D.CURVE_PERIOD})")
    p.add_argument("--guess", type=finite_float, nargs="+", metavar="X",
                   help="state near the orbit at (A, Q0): 2n numbers (default: the attractor from rest)")
    p.add_argument("--element", metavar="NAME", help="grazing: the element (default: the first grazing found)")
    p.add_argument("--side", choices=("drive", "back"), help="grazing: the side of the element's gap")
    p.add_argument("--step", type=finite_float, default=D.CURVE_STEP,
                   help=f"initial (and 1/4 of the largest) arclength step (default {D.CURVE_STEP:g})")
    p.add_argument("--max-points", type=positive_int, default=D.CURVE_MAX_POINTS,
                   help=f"most points of the curve (default {D.CURVE_MAX_POINTS})")
    add_output_option(p, "--plot", "write the curve in (P, Q)")
    add_output_option(p, "--out", "write the JSON result to FILE.json", (".json",))
    add_force_option(p)
    add_model_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..fileio import atomic_write
    from ..numeric.maps.curves import continue_curve
    from .response import check_json_out, check_plot

    base = params_from(args)
    check_parameter(base, args.param, "--param")
    check_parameter(base, args.param2, "--param2")
    if args.param == args.param2:
        raise InputError(f"--param and --param2 are both {args.param!r}; give two different parameters")
    if args.start == args.stop:
        raise InputError(f"--from {args.start:g} equals --to {args.stop:g}; give an interval")
    if args.search[0] == args.search[1]:
        raise InputError(f"--search {args.search[0]:g} {args.search[1]:g}: give two different values")
    if not 0 < args.step <= 0.5:
        raise InputError(f"--step {args.step:g} must satisfy 0 < step <= 0.5")
    if args.kind != "grazing" and (args.element or args.side):
        raise InputError("--element and --side are for --kind grazing only")
    for name, v in ((args.param, args.start), (args.param, args.stop),
                    (args.param2, args.search[0]), (args.param2, args.search[1])):
        base.with_(**{name: v})  # an InputError naming the value and what is allowed
    plot_p, out_p = check_plot(args.plot, args.force), check_json_out(args.out)
    if out_p is not None:
        from ..fileio import output_kind

        # a curve's JSON names its kind (pd, fold, grazing): those files are this command's own
        out_p = guard_output(out_p, "curve", args.force, ours=output_kind(out_p) in KINDS if out_p.exists() else None)
    guess = state_vector(base, args.guess, "--guess") if args.guess is not None else None
    res = continue_curve(base, args.kind, args.param, args.start, args.stop, args.param2,
                         tuple(args.search), period=args.period, element=args.element,
                         side=args.side, step=args.step, max_points=args.max_points, guess=guess)
    d = res.to_dict()
    files = {}
    if plot_p is not None and res.points:
        from ..plotting.curves import plot_curve

        files["plot"] = str(plot_curve(res, plot_p)[0])
    if out_p is not None:
        atomic_write(out_p, json.dumps(d, indent=1, allow_nan=False) + "\n")
        files["json"] = str(out_p)
    P, Q = args.param, args.param2
    lines = [f"{args.kind} curve of period {args.period} in ({P}, {Q}): {len(res.points)} points, "
             f"status {res.status}"]
    for pt in (res.points[:1] + res.points[-1:]) if len(res.points) > 1 else res.points:
        lines.append(f"  {P} = {pt.params[P]:.10g}  {Q} = {pt.params[Q]:.10g}  mapping {pt.mapping or 'none'}")
    for c in res.codim2:
        lines.append(f"  {c['type']} at {P} = {c['params'][P]:.10g}, {Q} = {c['params'][Q]:.10g} "
                     + (f"({c['mapping_before'] or 'no crossing'} -> {c['mapping_after'] or 'no crossing'}; "
                        "continued on the far side)" if c["continued"] else
                        f"(grazes {c['element']} {c['side']}; the curve ends there)"))
    if res.message:
        lines.append("  note: " + res.message)
    for v in files.values():
        lines.append(f"wrote {v}")
    d["files"] = files
    emit(d, args.json, "\n".join(lines))
    return 0 if res.status == OK else 3
