"""``gearsym response``: the frequency response -- response measures along up/down sweeps and the
continued periodic branch, with the jumps, folds, period doublings and grazings as events.

Example::

    gearsym response --param omega --from 0.3 --to 2.2 --num 400 --sweep both --continue \\
        --plot fr.png --json

With a ``[gear]`` section in ``--config`` (physical data), ``--units physical`` draws the figure
in pinion rpm (for omega), DTE in micrometre and mesh force in newton, and the JSON gains a
``"physical"`` block with the same series in those units.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from .. import defaults as D
from ..errors import InputError
from ..params import PARAM_NAMES
from .common import add_force_option, add_model_options, add_output_option, check_writable, guard_output, emit, finite_float, nonnegative_int, params_from, positive_int


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``response`` sub-command."""
    from ..numeric.sweeps.response import MEASURES

    p = sub.add_parser("response", help="frequency response: DTE, mesh force, dynamic factor; jumps, folds, grazing")
    p.add_argument("--param", default="omega", metavar="NAME",
                   help=f"abscissa: any parameter of the model (paper: {', '.join(PARAM_NAMES)}; default omega)")
    p.add_argument("--from", dest="start", type=finite_float, required=True, metavar="A", help="first value")
    p.add_argument("--to", dest="stop", type=finite_float, required=True, metavar="B", help="last value")
    p.add_argument("--num", type=positive_int, default=200, metavar="N", help="sweep values (default 200)")
    p.add_argument("--measure", action="append", choices=MEASURES, metavar="NAME",
                   help=f"measure(s) to print and plot (repeatable; default u_p2p): {', '.join(MEASURES)}")
    p.add_argument("--sweep", choices=("both", "up", "down", "independent", "none"), default="both",
                   help="both/up/down: follow the attractor from value to value (jumps show); "
                        "independent: every value from (0, 0); none: only --continue (default both)")
    p.add_argument("--continue", dest="continued", action="store_true",
                   help="also continue the period-1 orbit from A to B (stable/unstable, folds, grazing)")
    p.add_argument("--step", type=finite_float, default=D.RESPONSE_STEP, help=f"continuation arclength step (default {D.RESPONSE_STEP:g})")
    p.add_argument("--transient", type=nonnegative_int, default=D.RESPONSE_TRANSIENT,
                   help=f"sweep periods discarded per value (default {D.RESPONSE_TRANSIENT})")
    p.add_argument("--record", type=positive_int, default=D.RESPONSE_RECORD,
                   help=f"sweep periods recorded per value (default {D.RESPONSE_RECORD})")
    p.add_argument("--units", choices=("dimensionless", "physical"), default="dimensionless",
                   help="axes of the figure and extra JSON block: physical needs a [gear] section in --config")
    add_output_option(p, "--plot", "write the response figure")
    add_output_option(p, "--out", "write the JSON result to FILE.json", (".json",))
    add_force_option(p)
    p.add_argument("--progress", action="store_true", help="show progress bars on stderr even when not a terminal")
    add_model_options(p)
    p.set_defaults(func=run)


def check_plot(path: str | None):
    """--plot must be a writable .png/.pdf/.svg path."""
    if path is None:
        return None
    p = check_writable(path, "--plot")
    if p.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise InputError(f"--plot {path!r} must end in .png, .pdf or .svg")
    return p


def check_json_out(path: str | None):
    """--out must be a writable .json path."""
    if path is None:
        return None
    p = check_writable(path, "--out")
    if p.suffix.lower() != ".json":
        raise InputError(f"--out {path!r} must end in .json")
    return p


def run(args: argparse.Namespace) -> int:
    """Run ``gearsym response``."""
    from ..fileio import atomic_write
    from ..model.convert import check_parameter
    from ..numeric.sweeps.physical import physical_block, physical_plot_options
    from ..numeric.sweeps.response import frequency_response

    base = params_from(args)
    param = check_parameter(base, args.param, "--param")
    if args.start == args.stop:
        raise InputError(f"--from {args.start} equals --to {args.stop}; give an interval")
    for v in (args.start, args.stop):
        base.with_(**{param: float(v)})
    plot_p, out_p = check_plot(args.plot), check_json_out(args.out)
    if out_p is not None:
        out_p = guard_output(out_p, "response", args.force)
    gear = getattr(args, "gear_spec", None)
    if args.units == "physical" and gear is None:
        raise InputError("--units physical needs a [gear] section (physical data) in --config")
    measures = args.measure or ["u_p2p"]
    values = np.linspace(args.start, args.stop, args.num)
    progress = True if args.progress else None
    if args.continued:
        sys.stderr.write(f"gearsym response: sweeps ({args.sweep}) of {args.num} values, then the "
                         f"continued period-1 branch {param} = {args.start:g} -> {args.stop:g}\n")
    res = frequency_response(base, param, values, sweep=args.sweep, continued=args.continued,
                             transient=args.transient, record=args.record, step=args.step,
                             progress=progress)
    d = res.to_dict()
    if gear is not None:
        d["physical"] = physical_block(res, gear)
    files = {}
    if plot_p is not None:
        from ..plotting.response import plot_response

        kw = physical_plot_options(gear, param) if args.units == "physical" else {}
        # exactly the measures asked for, one panel each, in the order given
        files["plot"] = str(plot_response(res, plot_p, measures=list(dict.fromkeys(measures)), **kw)[0])
    if out_p is not None:
        atomic_write(out_p, json.dumps({"kind": "response", **d}, indent=1, allow_nan=False) + "\n")
        files["json"] = str(out_p)
    d["files"] = files
    lines = [f"frequency response in {param} over [{args.start:g}, {args.stop:g}]: "
             + ", ".join(f"{b.kind} ({len(b.values)} points)" for b in res.branches)]
    for b in res.branches:
        for m in measures:
            s = np.asarray(b.series(m), float)
            if np.any(np.isfinite(s)):
                i = int(np.nanargmax(s))
                lines.append(f"  {b.kind:<10} max {m} = {s[i]:.6g} at {param} = {b.values[i]:.6g}")
    for e in res.events:
        extra = ""
        if e["type"] == "jump":
            extra = f" ({e['sweep']} sweep, between {e['bracket'][0]:.6g} and {e['bracket'][1]:.6g})"
        elif e["type"] == "grazing":
            extra = f" ({e.get('mapping_before') or 'no crossing'} -> {e.get('mapping_after') or 'no crossing'})"
        lines.append(f"  {e['type']:<15} {param} = {e['value']:.10g}{extra}")
    for msg in res.messages:
        lines.append("  note: " + msg)
    for k, v in files.items():
        lines.append(f"wrote {v}")
    emit(d, args.json, "\n".join(lines))
    return 0
