"""``gearsym continue --param P --from A --to B``: pseudo-arclength continuation of a period-n orbit.

Prints the located events (period doubling, fold, Neimark-Sacker, grazing), the cascade's
Feigenbaum ratios and the branch status; ``--plot FILE`` draws the branch with the multipliers'
moduli beneath (paper Figure 15).
"""

from __future__ import annotations

import argparse

from .. import defaults as D
from ..errors import InputError
from ..model.convert import check_parameter
from ..status import OK, TURNED_BACK
from .common import (add_model_options, add_range_options, add_force_option, add_output_option, add_units_option, emit, guard_new_file, finite_float, nonnegative_int,
                     params_from, positive_int, state_vector, written)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("continue", help="continue a periodic orbit in a parameter; locate PD, fold, grazing")
    add_range_options(p, "continuation parameter", "f_av", ("start value", "end value"))
    p.add_argument("--period", type=positive_int, default=D.CONTINUE_PERIOD,
                   help=f"period n of the first branch (default {D.CONTINUE_PERIOD})")
    p.add_argument("--guess", type=finite_float, nargs="+", metavar="X",
                   help="state near the orbit at A: 2n numbers (q_1 .. q_n, q_1' .. q_n'), U V for one "
                        "coordinate (default: the attractor from rest)")
    p.add_argument("--step", type=finite_float, default=D.CONTINUE_STEP,
                   help=f"initial arclength step (default {D.CONTINUE_STEP:g})")
    p.add_argument("--cascade", type=nonnegative_int, default=D.CONTINUE_CASCADE, metavar="K",
                   help=f"switch branches at K successive period doublings (default {D.CONTINUE_CASCADE})")
    p.add_argument("--max-points", type=positive_int, default=D.CONTINUE_MAX_POINTS, metavar="N",
                   help=f"most points per branch; a branch that needs more ends with status "
                        f"max-points, exit 3 (default {D.CONTINUE_MAX_POINTS})")
    add_output_option(p, "--plot", "write the branch / multiplier figure")
    add_units_option(p)
    add_force_option(p, results=False)
    add_model_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..physical.scaling import parameter_range, physical_units, scaling_of
    from ..numeric.maps.continuation import continue_orbit

    scaling = scaling_of(args)
    physical = physical_units(args, scaling)
    rng = parameter_range(scaling, args.param, args.start, args.stop,
                          lambda n: check_parameter(params_from(args), n, "--param"))
    param, start, stop = rng.param, rng.start, rng.stop
    if start == stop:
        raise InputError(f"--from {args.start} equals --to {args.stop}; give an interval")
    plot = guard_new_file(args.plot, "--plot", args.force) if args.plot else None
    base = params_from(args, **{param: start})
    guess = state_vector(base, args.guess, "--guess") if args.guess is not None else None
    res = continue_orbit(base, param, start, stop, period=args.period, guess=guess,
                         step=args.step, cascade=args.cascade, max_points=args.max_points)
    d = res.to_dict()
    lines = [f"continuation in {param} from {start} to {stop}: {len(res.branch)} points, "
             f"status {res.status}"]
    if scaling is not None:
        d["physical"] = scaling.block(
            base, branch=scaling.values_block(param, [b.value for b in res.branch], rng.input),
            events=scaling.values_block(param, [e.value for e in res.events], rng.input))
        if physical:
            lines.append(f"  = {scaling.range_text(param, start, stop, rng.input)}\n{scaling.inputs_line(base)}")
    for e in res.events:
        mu = ", ".join(f"{m.real:+.6f}{m.imag:+.6f}j" for m in e.multipliers)
        extra = ""
        if e.type == "grazing":
            extra = f" ({e.detail.get('mapping_before') or 'no crossing'} -> {e.detail.get('mapping_after') or 'no crossing'})"
        if e.type == "grazing" and e.detail.get("elements"):
            extra += " of " + ", ".join(e.detail["elements"])
        elif e.type == "grazing" and isinstance(e.detail.get("boundary"), str):  # element and side
            extra += f" at {e.detail['boundary']}"
        if e.type == "neimark-sacker":
            extra += f" (|mu| = {e.detail['modulus']:.12f}, angle {e.detail['angle']:.8f} rad)"
        if e.detail.get("outside-range"):
            extra += "  [outside the range]"
        if physical and scaling.value_text(param, e.value, rng.input):
            extra += f"  [{scaling.value_text(param, e.value, rng.input)}]"
        lines.append(f"  {e.type:<15} period {e.period:<3} {param} = {e.value:.10f}  "
                     f"x* = ({', '.join(f'{c:.8f}' for c in e.fixed_point)})  mu = {mu}{extra}")
    if not res.events:
        lines.append("  no events in the interval")
    if res.feigenbaum:
        lines.append("  Feigenbaum ratios of successive PD intervals: "
                     + ", ".join(f"{r:.4f}" for r in res.feigenbaum))
    if res.message:
        lines.append("  note: " + res.message)
    d["files"] = {}
    if plot is not None:
        from ..plotting.analysis import plot_continuation

        d["files"]["plot"] = str(plot_continuation(res, plot)[0])
        lines.append(written(d["files"]))
    emit(d, args.json, "\n".join(lines))
    # a branch that turns at a fold is a legitimate end (its status and note say so); a lost one is not
    return 0 if res.status in (OK, TURNED_BACK) else 3
