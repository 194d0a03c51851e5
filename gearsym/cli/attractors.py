"""``gearsym attractors [--grid N]``: coexisting attractors and basins by multi-start (one batch)."""

from __future__ import annotations

import argparse

from .. import defaults as D
from .common import (add_model_options, add_output_option, check_writable, emit, finite_float, nonnegative_int,
                     params_from, positive_int, written)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("attractors", help="find coexisting attractors and their basins (multi-start)")
    p.add_argument("--grid", type=positive_int, default=D.ATTRACTORS_GRID,
                   help=f"N for an N x N grid of initial states (default {D.ATTRACTORS_GRID})")
    p.add_argument("--u-range", type=finite_float, nargs=2, default=D.ATTRACTORS_U_RANGE, metavar=("LO", "HI"),
                   help="u range of the initial states (default {:g} {:g})".format(*D.ATTRACTORS_U_RANGE))
    p.add_argument("--v-range", type=finite_float, nargs=2, default=D.ATTRACTORS_V_RANGE, metavar=("LO", "HI"),
                   help="u' range of the initial states (default {:g} {:g})".format(*D.ATTRACTORS_V_RANGE))
    p.add_argument("--transient", type=nonnegative_int, default=D.ATTRACTORS_TRANSIENT,
                   help=f"periods discarded (default {D.ATTRACTORS_TRANSIENT})")
    p.add_argument("--record", type=positive_int, default=D.ATTRACTORS_RECORD,
                   help=f"Poincaré points recorded (default {D.ATTRACTORS_RECORD})")
    p.add_argument("--seed", type=int, default=None, help="random initial states with this seed instead of a grid")
    add_output_option(p, "--plot", "write the basin-of-attraction figure")
    add_model_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..numeric.attractors import find_attractors

    plot = check_writable(args.plot, "--plot") if args.plot else None
    params = params_from(args)
    s = find_attractors(params, grid=args.grid, u_range=tuple(args.u_range), v_range=tuple(args.v_range),
                        transient=args.transient, record=max(2, args.record), seed=args.seed)
    d = s.to_dict()
    lines = [f"{len(s.attractors)} attractor(s) from {args.grid}x{args.grid} initial states "
             f"(u in {s.u_range}, u' in {s.v_range}), f_av={params.f_av}:"]
    for i, a in enumerate(s.attractors):
        per = f"period {a.period}" if a.period else "non-periodic"
        fp = "" if a.fixed_point is None else f"  x* = ({a.fixed_point[0]:.8f}, {a.fixed_point[1]:.8f})"
        lines.append(f"  [{i}] {per:<13} {a.motion:<13} basin {100 * a.basin_fraction:6.2f}%  "
                     f"lambda1 = {a.max_lyapunov:+.5f}  mapping {a.mapping or '-'}{fp}")
    for n in s.notes:
        lines.append("  note: " + n)
    d["files"] = {}
    if plot is not None:
        from ..plotting.analysis import plot_basins

        d["files"]["plot"] = str(plot_basins(s, plot)[0])
        lines.append(written(d["files"]))
    emit(d, args.json, "\n".join(lines))
    return 0
