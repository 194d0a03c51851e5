"""``gearsym regimes``: the design chart -- motion class (no impact / single-sided / double-sided /
chaotic), period and lambda1 per cell of a two-parameter grid, with the boundaries drawn from the
continued grazing, period-doubling and fold loci.

Example::

    gearsym regimes --param omega 0.5 1.2 40 --param2 f_av 0.05 0.3 30 --plot chart.png --json
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from ..errors import InputError
from .common import add_force_option, add_model_options, add_units_option, add_output_option, emit, guard_output, finite_float, nonnegative_int, params_from, positive_int
from .map2d import _axis
from .response import check_json_out, check_plot


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``regimes`` sub-command."""
    p = sub.add_parser("regimes", help="design chart: motion class, period, lambda1; continued boundaries")
    p.add_argument("--param", nargs=4, required=True, metavar=("NAME", "A", "B", "N"),
                   help="first parameter (abscissa), range and count; with a [gear] section also "
                        "input_torque, speed, mesh_frequency with units (speed \"6000 rpm\" \"9000 rpm\" 20)")
    p.add_argument("--param2", nargs=4, required=True, metavar=("NAME", "A", "B", "N"),
                   help="second parameter (ordinate), range and count")
    p.add_argument("--periods", type=positive_int, default=200, help="periods for lambda1 and the period (default 200)")
    p.add_argument("--transient", type=nonnegative_int, default=200, help="periods discarded first (default 200)")
    p.add_argument("--loci", type=nonnegative_int, default=5,
                   help="rows of param2 on which the period-1 orbit is continued for the boundaries (default 5; 0: none)")
    p.add_argument("--step", type=finite_float, default=0.02, help="continuation step (default 0.02)")
    p.add_argument("--curves", metavar="KINDS",
                   help="comma list of pd, fold, ns, grazing: at each such boundary located on the first "
                        "locus row start a two-parameter curve and continue it in --param2 across the plane "
                        "(drawn over the chart with its codimension-two points)")
    add_output_option(p, "--plot", "write the chart: motion class with the continued loci, period, lambda1 (three panels)")
    add_output_option(p, "--out", "write the JSON result to FILE.json", (".json",))
    add_force_option(p)
    p.add_argument("--progress", action="store_true", help="progress bar on stderr even if not a TTY")
    add_units_option(p)
    add_model_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``gearsym regimes``."""
    from ..fileio import atomic_write
    from ..numeric.sweeps.regimes import regime_chart

    from ..physical.scaling import physical_units, scaling_of

    base = params_from(args)
    scaling = scaling_of(args)
    physical = physical_units(args, scaling)
    inputs: dict = {}
    p1, v1 = _axis(args.param, "--param", base, scaling, inputs)
    p2, v2 = _axis(args.param2, "--param2", base, scaling, inputs)
    if p1 == p2:
        raise InputError(f"--param and --param2 are both {p1!r}; give two different parameters")
    for name, vals in ((p1, v1), (p2, v2)):
        for v in (vals[0], vals[-1]):
            base.with_(**{name: float(v)})
    curves = ()
    if args.curves is not None:
        curves = tuple(k.strip() for k in args.curves.split(","))
        bad = [k for k in curves if k not in ("pd", "fold", "ns", "grazing")]
        if bad or not curves:
            raise InputError(f"--curves {args.curves!r}: give a comma list of pd, fold, ns, grazing")
        if args.loci == 0 or v1.size < 2 or v2.size < 2:
            raise InputError("--curves needs --loci >= 1 and N >= 2 for both parameters")
    plot_p, out_p = check_plot(args.plot, args.force), check_json_out(args.out)
    if out_p is not None:
        out_p = guard_output(out_p, "regimes", args.force)
    chart = regime_chart(base, p1, v1, p2, v2, periods=args.periods, transient=args.transient,
                         loci=args.loci, step=args.step, progress=True if args.progress else None,
                         curves=curves)
    d = chart.to_dict()
    files = {}
    if plot_p is not None:
        from ..plotting.response import plot_regimes

        files["plot"] = str(plot_regimes(chart, plot_p)[0])
    if out_p is not None:
        atomic_write(out_p, json.dumps({"kind": "regimes", **d}, indent=1, allow_nan=False) + "\n")
        files["json"] = str(out_p)
    d["files"] = files
    lines = [f"regime chart {p1} x {p2}: {v1.size} x {v2.size} cells: "
             + ", ".join(f"{k} {n}" for k, n in d["regime_counts"].items())]
    if scaling is not None:
        d["physical"] = scaling.block(base, axes={p: scaling.values_block(p, v, inputs[p])
                                                  for p, v in ((p1, v1), (p2, v2))})
        if physical:
            lines.append("  = " + " x ".join(scaling.range_text(p, v[0], v[-1], inputs[p])
                                             for p, v in ((p1, v1), (p2, v2)))
                         + "\n" + scaling.inputs_line(base))
    kinds = sorted({e["type"] for e in chart.events})
    for k in kinds:
        lines.append(f"  {k}: {sum(e['type'] == k for e in chart.events)} located points on "
                     f"{len(chart.curves(k))} curves")
    for c in chart.two_param or []:
        lines.append(f"  {c.kind} curve (period {c.period}): {len(c.points)} points, status {c.status}"
                     + "".join(f"; {x['type']} at {p2} = {x['params'][p2]:.8g}, {p1} = {x['params'][p1]:.8g}"
                               for x in c.codim2))
    for m in chart.messages:
        lines.append("  note: " + m)
    for v in files.values():
        lines.append(f"wrote {v}")
    emit(d, args.json, "\n".join(lines))
    return 0
