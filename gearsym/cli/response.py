"""``gearsym response``: the frequency response -- response measures along up/down sweeps and the
continued periodic branch, with the jumps, folds, period doublings and grazings as events.

Example::

    gearsym response --param omega --from 0.3 --to 2.2 --num 400 --sweep both --continue \\
        --plot fr.png --json

With a ``[gear]`` section in ``--config`` (physical data) the sweep may run in a physical input,
``--param speed --from "6000 rpm" --to "9000 rpm"`` (or ``mesh_frequency`` in Hz, ``input_torque``
in N*m: :mod:`gearsym.physical.scaling`); the text and figure are in pinion rpm (for omega), torque
(for f_av), DTE in micrometre and mesh force in newton (``--units``, default physical with a
``[gear]`` section), and the JSON gains a ``"physical"`` block with the scaling and the same
series in those units beside the dimensionless keys.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from .. import defaults as D
from ..errors import InputError
from .common import add_force_option, add_model_options, add_range_options, add_output_option, add_units_option, check_writable, guard_new_file, guard_output, emit, finite_float, nonnegative_int, params_from, positive_int


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``response`` sub-command."""
    from ..numeric.sweeps.response import MEASURES

    p = sub.add_parser("response", help="frequency response: DTE, mesh force, dynamic factor; jumps, folds, grazing")
    add_range_options(p, "abscissa", "omega")
    p.add_argument("--num", type=positive_int, default=200, metavar="N", help="sweep values (default 200)")
    p.add_argument("--measure", action="append", choices=MEASURES, metavar="NAME",
                   help=f"measure(s) to print and plot (repeatable; default u_p2p): {', '.join(MEASURES)}")
    p.add_argument("--sweep", choices=("both", "up", "down", "independent", "none"), default="both",
                   help="both/up/down: follow the attractor from value to value (both: up from rest, "
                        "then down from where the up sweep ended; a jump is marked where the up and "
                        "down sweeps differ or a fold of --continue lies); "
                        "independent: every value from (0, 0); none: only --continue (default both)")
    p.add_argument("--continue", dest="continued", action="store_true",
                   help="also continue the period-1 orbit from A to B (stable/unstable, folds, grazing)")
    p.add_argument("--step", type=finite_float, default=D.RESPONSE_STEP, help=f"continuation arclength step (default {D.RESPONSE_STEP:g})")
    p.add_argument("--transient", type=nonnegative_int, default=D.RESPONSE_TRANSIENT,
                   help=f"sweep periods discarded per value (default {D.RESPONSE_TRANSIENT})")
    p.add_argument("--record", type=positive_int, default=D.RESPONSE_RECORD,
                   help=f"sweep periods recorded per value (default {D.RESPONSE_RECORD})")
    add_units_option(p)
    add_output_option(p, "--plot", "write the response figure")
    add_output_option(p, "--out", "write the JSON result to FILE.json", (".json",))
    add_force_option(p)
    p.add_argument("--progress", action="store_true", help="show progress bars on stderr even when not a terminal")
    add_model_options(p)
    p.set_defaults(func=run)


def check_plot(path: str | None, force: bool = False):
    """--plot must be a writable .png/.pdf/.svg path, not an existing file unless ``force``."""
    if path is None:
        return None
    p = guard_new_file(path, "--plot", force)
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
    from ..physical.scaling import (measure_text, parameter_range, physical_units, response_block,
                                  response_plot_options, scaling_of)
    from ..numeric.sweeps.response import frequency_response

    base = params_from(args)
    scaling = scaling_of(args)
    physical = physical_units(args, scaling)
    rng = parameter_range(scaling, args.param, args.start, args.stop,
                          lambda n: check_parameter(base, n, "--param"))
    param, start, stop = rng.param, rng.start, rng.stop
    if start == stop:
        raise InputError(f"--from {args.start} equals --to {args.stop}; give an interval")
    for v in (start, stop):
        base.with_(**{param: float(v)})
    plot_p, out_p = check_plot(args.plot, args.force), check_json_out(args.out)
    if out_p is not None:
        out_p = guard_output(out_p, "response", args.force)
    measures = args.measure or ["u_p2p"]
    values = np.linspace(start, stop, args.num)
    progress = True if args.progress else None
    if args.continued:
        sys.stderr.write(f"gearsym response: sweeps ({args.sweep}) of {args.num} values, then the "
                         f"continued period-1 branch {param} = {start:g} -> {stop:g}\n")
    res = frequency_response(base, param, values, sweep=args.sweep, continued=args.continued,
                             transient=args.transient, record=args.record, step=args.step,
                             progress=progress)
    d = res.to_dict()
    if scaling is not None:
        d["physical"] = response_block(scaling, res, base, rng.input)
    files = {}
    if plot_p is not None:
        from ..plotting.response import plot_response

        kw = response_plot_options(scaling, param, rng.input) if physical else {}
        # exactly the measures asked for, one panel each, in the order given
        files["plot"] = str(plot_response(res, plot_p, measures=list(dict.fromkeys(measures)), **kw)[0])
    if out_p is not None:
        atomic_write(out_p, json.dumps({"kind": "response", **d}, indent=1, allow_nan=False) + "\n")
        files["json"] = str(out_p)
    d["files"] = files
    lines = [f"frequency response in {param} over [{start:g}, {stop:g}]: "
             + ", ".join(f"{b.kind} ({len(b.values)} points)" for b in res.branches)]
    if physical:
        lines.append(f"  = {scaling.range_text(param, start, stop, rng.input)}\n{scaling.inputs_line(base)}")
    for b in res.branches:
        for m in measures:
            s = np.asarray(b.series(m), float)
            if np.any(np.isfinite(s)):
                i = int(np.nanargmax(s))
                line = f"  {b.kind:<10} max {m} = {s[i]:.6g} at {param} = {b.values[i]:.6g}"
                if physical and measure_text(scaling, m, s[i]):
                    where = scaling.value_text(param, b.values[i], rng.input)
                    line += f"  [{measure_text(scaling, m, s[i])}" + (f" at {where}]" if where else "]")
                lines.append(line)
    for e in res.events:
        extra = ""
        if e["type"] == "jump":
            extra = f" ({e['sweep']} sweep, between {e['bracket'][0]:.6g} and {e['bracket'][1]:.6g})"
        elif e["type"] == "grazing":
            extra = f" ({e.get('mapping_before') or 'no crossing'} -> {e.get('mapping_after') or 'no crossing'})"
        if physical and scaling.value_text(param, e["value"], rng.input):
            extra += f"  [{scaling.value_text(param, e['value'], rng.input)}]"
        lines.append(f"  {e['type']:<15} {param} = {e['value']:.10g}{extra}")
    for msg in res.messages:
        lines.append("  note: " + msg)
    for k, v in files.items():
        lines.append(f"wrote {v}")
    emit(d, args.json, "\n".join(lines))
    return 0
