"""``gearsym curve --kind pd --param P --from A --to B --param2 Q --search Q0 Q1``: a curve of period-doubling, fold, Neimark-Sacker or grazing points in two parameters.

The curve starts at the first event of its kind on the period-k branch at P = A continued in Q
from Q0 toward Q1, and is followed by pseudo-arclength continuation of its defining system
(:mod:`gearsym.numeric.maps.curves`) until P first reaches B; its last point has P == B exactly.
A curve that turns back in P, is lost or runs out of points before B, or a search that finds no
event, ends with exit status 3 and the covered range in the message.

``--kind fold --element E --side S --touch R R0 R1``: instead of one curve, the resonant-grazing
point -- the value of a third parameter R in [R0, R1] at which that fold curve touches the grazing
curve of E's side S (:func:`gearsym.numeric.maps.curves_resonant.resonant_grazing_point`); exit 3
when the search finds none.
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
                        "n >= 2 coordinates) or grazing (an element's deflection touches a boundary "
                        "of its gap with zero rate); default pd")
    p.add_argument("--param", required=True, metavar="P", help="first parameter: any of the model's")
    p.add_argument("--from", dest="start", type=finite_float, metavar="A",
                   help="value of P where the curve starts (with --start: the event file's, by default)")
    p.add_argument("--to", dest="stop", type=finite_float, required=True, metavar="B",
                   help="value of P where it ends (its last point has P == B exactly)")
    p.add_argument("--param2", required=True, metavar="Q", help="second parameter: any of the model's")
    p.add_argument("--search", type=finite_float, nargs=2, metavar=("Q0", "Q1"),
                   help="at P = A continue the period-k orbit at Q = Q0 toward Q1; start from its first "
                        "event of this kind")
    p.add_argument("--start", dest="start_file", metavar="EVENT.json",
                   help="instead of --search: start from the first event of this kind in a file written "
                        "by `gearsym continue --json` continuing Q (P = its value there)")
    p.add_argument("--over", metavar="FILE",
                   help="with --plot: draw the curve over the period grid of a saved `map2d --out` .npz "
                        "or `regimes --out` .json of the same two parameters")
    p.add_argument("--period", type=positive_int, default=D.CURVE_PERIOD,
                   help=f"period k of the orbits (default {D.CURVE_PERIOD})")
    p.add_argument("--guess", type=finite_float, nargs="+", metavar="X",
                   help="state near the orbit at (A, Q0): 2n numbers (default: the attractor from rest)")
    p.add_argument("--element", metavar="NAME", help="grazing: the element (default: the first grazing found); "
                   "with --touch the element whose boundary the fold curve touches")
    p.add_argument("--side", choices=("drive", "back"), help="grazing, --touch: the side of the element's gap")
    p.add_argument("--touch", nargs=3, metavar=("R", "R0", "R1"),
                   help="fold: instead of the curve, the resonant-grazing point, the value of a third "
                        "parameter R in [R0, R1] at which the fold curve touches the grazing curve of "
                        "--element's --side (exit 3 when there is none)")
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
    event = None
    if (args.search is None) == (args.start_file is None):
        raise InputError("give one of --search Q0 Q1 and --start EVENT.json")
    if args.start_file is not None:
        from ..numeric.maps.curves import start_event

        a, event = start_event(_read_json(args.start_file, "--start"), base, args.kind, args.param,
                               args.param2, args.period, f"--start {args.start_file!r}")
        if args.start is not None and args.start != a:
            raise InputError(f"--from {args.start:g} differs from {args.param}={a!r} of --start "
                             f"{args.start_file!r}: omit --from or give {a!r}")
        args.start = a
        args.search = [event.value, event.value + 1.0]  # not used with an event
    elif args.start is None:
        raise InputError("--from A is required with --search")
    over = None
    if args.over is not None:
        if args.plot is None:
            raise InputError("--over draws under the --plot figure: give --plot FILE too")
        over = read_over(args.over, args.param, args.param2)
    if args.start == args.stop:
        raise InputError(f"--from {args.start:g} equals --to {args.stop:g}; give an interval")
    if args.search[0] == args.search[1]:
        raise InputError(f"--search {args.search[0]:g} {args.search[1]:g}: give two different values")
    if not 0 < args.step <= 0.5:
        raise InputError(f"--step {args.step:g} must satisfy 0 < step <= 0.5")
    touch = _touch(args, base) if args.touch is not None else None
    if args.kind != "grazing" and touch is None and (args.element or args.side):
        raise InputError("--element and --side are for --kind grazing (or --touch) only")
    for name, v in ((args.param, args.start), (args.param, args.stop),
                    (args.param2, args.search[0]), (args.param2, args.search[1])):
        base.with_(**{name: v})  # an InputError naming the value and what is allowed
    plot_p, out_p = check_plot(args.plot, args.force), check_json_out(args.out)
    if out_p is not None:
        from ..fileio import output_kind
        from ..numeric.maps.curves_resonant import RESONANT_KIND

        # a curve's JSON names its kind (pd, fold, grazing, resonant-grazing): those files are
        # this command's own
        out_p = guard_output(out_p, "curve", args.force,
                             ours=output_kind(out_p) in (*KINDS, RESONANT_KIND) if out_p.exists() else None)
    guess = state_vector(base, args.guess, "--guess") if args.guess is not None else None
    if touch is not None:
        return _run_touch(args, base, touch, guess, out_p)
    res = continue_curve(base, args.kind, args.param, args.start, args.stop, args.param2,
                         tuple(args.search), period=args.period, element=args.element,
                         side=args.side, step=args.step, max_points=args.max_points, guess=guess,
                         event=event)
    d = res.to_dict()
    files = {}
    if plot_p is not None and res.points:
        from ..plotting.curves import plot_curve

        files["plot"] = str(plot_curve(res, plot_p, over=over)[0])
    if out_p is not None:
        atomic_write(out_p, json.dumps(d, indent=1, allow_nan=False) + "\n")
        files["json"] = str(out_p)
    P, Q = args.param, args.param2
    lines = [f"{args.kind} curve of period {args.period} in ({P}, {Q}): {len(res.points)} points, "
             f"status {res.status}"]
    for pt in (res.points[:1] + res.points[-1:]) if len(res.points) > 1 else res.points:
        lines.append(f"  {P} = {pt.params[P]:.10g}  {Q} = {pt.params[Q]:.10g}  mapping {pt.mapping or 'none'}")
    for c in res.codim2:
        if "boundaries" in c:  # double- / resonant-grazing: the boundaries touched there
            how = "(grazes " + " and ".join(f"{x['element']} {x['side']} at t* = {x['t_star']:.6g}"
                                            for x in c["boundaries"]) + ")"
        elif "continued" not in c:  # a smooth codimension-two point: its test function is zero there
            how = f"({c['test']} = 0)"
        elif c["continued"]:
            where = f"grazes {c['element']} {c['side']}; " if "element" in c else ""
            how = (f"({where}{c['mapping_before'] or 'no crossing'} -> {c['mapping_after'] or 'no crossing'}; "
                   "continued on the far side)")
        else:
            how = f"(grazes {c['element']} {c['side']}; the curve ends there)"
        lines.append(f"  {c['type']} at {P} = {c['params'][P]:.10g}, {Q} = {c['params'][Q]:.10g} {how}")
    if res.message:
        lines.append("  note: " + res.message)
    for v in files.values():
        lines.append(f"wrote {v}")
    d["files"] = files
    emit(d, args.json, "\n".join(lines))
    return 0 if res.status == OK else 3


def _touch(args, base) -> tuple[str, float, float]:
    """--touch R R0 R1 checked: (R, R0, R1), R a parameter of the model other than P and Q; the
    options it needs and excludes."""
    name, r0, r1 = args.touch
    try:
        lo, hi = finite_float(r0), finite_float(r1)
    except argparse.ArgumentTypeError as e:
        raise InputError(f"--touch {name} {r0} {r1}: {e}") from None
    check_parameter(base, name, "--touch")
    if name in (args.param, args.param2):
        raise InputError(f"--touch {name}: the third parameter must differ from --param {args.param} "
                         f"and --param2 {args.param2}")
    if lo == hi:
        raise InputError(f"--touch {name} {r0} {r1}: give two different values")
    if args.kind != "fold":
        raise InputError(f"--touch is for --kind fold (a fold curve touching a grazing curve), not {args.kind}")
    if args.element is None or args.side is None:
        raise InputError("--touch needs --element NAME and --side drive|back: the boundary touched")
    if args.start_file is not None:
        raise InputError("--touch starts each fold curve from --search, not from --start")
    if args.plot is not None:
        raise InputError("--plot draws a curve; to see the touching, run the fold curve with "
                         f"--{name.replace('_', '-')} at the value --touch prints and --plot")
    for v in (lo, hi):
        base.with_(**{name: v})  # an InputError naming the value and what is allowed
    return name, lo, hi


def _run_touch(args, base, touch, guess, out_p) -> int:
    from ..fileio import atomic_write
    from ..numeric.maps.curves_resonant import resonant_dict, resonant_grazing_point

    R, lo, hi = touch
    res = resonant_grazing_point(base, f"{args.element}:{args.side}", args.param, args.start, args.stop,
                                 args.param2, tuple(args.search), R, (lo, hi), period=args.period,
                                 step=args.step, max_points=args.max_points, guess=guess)
    d = resonant_dict(res, args.param, args.param2, R, args.period)
    files = {}
    if out_p is not None:
        atomic_write(out_p, json.dumps(d, indent=1, allow_nan=False) + "\n")
        files["json"] = str(out_p)
    lines = [f"resonant-grazing of {args.element} {args.side} on the period-{args.period} fold curve in "
             f"({args.param}, {args.param2}), solved in {R} on [{lo:g}, {hi:g}]: status {res.status}"]
    if res.fixed_point is not None:
        lines.append("  " + "  ".join(f"{k} = {v:.12g}" for k, v in res.params.items()))
        mu = ", ".join(f"{z.real:.10g}" + (f"{z.imag:+.3g}j" if z.imag else "") for z in res.multipliers)
        lines.append(f"  t* = {res.t_star:.10g}, margin {res.margin:.3g}, multipliers {mu}")
    lines.append(f"  {len(res.trials)} fold curves followed; {res.message}")
    for v in files.values():
        lines.append(f"wrote {v}")
    d["files"] = files
    emit(d, args.json, "\n".join(lines))
    return 0 if res.status == OK else 3


def _read_json(path: str, flag: str):
    """The JSON of a file, read as data (json.loads): InputError naming the file otherwise."""
    try:
        with open(path, encoding="utf-8") as fh:
            return json.loads(fh.read())
    except OSError as e:
        raise InputError(f"{flag} {path!r} cannot be read ({e.strerror or e})") from None
    except (UnicodeDecodeError, ValueError) as e:
        raise InputError(f"{flag} {path!r} is not JSON ({str(e).splitlines()[0]})") from None


def read_over(path: str, P: str, Q: str) -> dict:
    """The period grid of a saved map to draw under a curve: ``{"param", "values", "param2",
    "values2", "period"}`` from a ``map2d --out`` .npz (read without pickle by Map2D.load) or a
    ``regimes --out`` .json (read with json), its two parameters {P, Q}.  InputError otherwise."""
    import numpy as np

    if str(path).lower().endswith(".npz"):
        from ..numeric.sweeps.sweep import Map2D

        m = Map2D.load(path)
        d = {"param": m.param, "values": np.asarray(m.values, float), "param2": m.param2,
             "values2": np.asarray(m.values2, float), "period": np.asarray(m.period, int)}
    elif str(path).lower().endswith(".json"):
        raw = _read_json(path, "--over")
        try:
            if raw.get("kind") != "regimes":
                raise ValueError
            d = {"param": str(raw["param"]), "values": np.asarray(raw["values"], float),
                 "param2": str(raw["param2"]), "values2": np.asarray(raw["values2"], float),
                 "period": np.asarray(raw["period"], int)}
        except (AttributeError, KeyError, TypeError, ValueError):
            raise InputError(f"--over {path!r} is not the JSON of gearsym regimes --out") from None
    else:
        raise InputError(f"--over {path!r} must be a map2d .npz or a regimes .json")
    if d["period"].shape != (d["values"].size, d["values2"].size) or not (
            np.all(np.isfinite(d["values"])) and np.all(np.isfinite(d["values2"]))):
        raise InputError(f"--over {path!r}: its period grid does not match its axes")
    if {d["param"], d["param2"]} != {P, Q}:
        raise InputError(f"--over {path!r} is a map in ({d['param']}, {d['param2']}); the curve is in ({P}, {Q})")
    return d
