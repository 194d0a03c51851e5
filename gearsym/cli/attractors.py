"""``gearsym attractors [--grid N]``: coexisting attractors and basins by multi-start (one batch).

For an n-coordinate model the initial states lie on a 2-D slice of the state: ``--slice A B``
names the two components varied over ``--u-range`` x ``--v-range`` (default the first
coordinate and its velocity), ``--x0`` (2n numbers) the state the others are held at (default
rest)::

    gearsym attractors --config bearing.toml --slice u_p "u_p'" --u-range -1 1 --v-range -1 1
"""

from __future__ import annotations

import argparse

from .. import defaults as D
from .common import (add_model_options, add_force_option, add_output_option, add_state_options, emit,
                     finite_float, guard_new_file, initial_state, nonnegative_int, params_from, positive_int, written)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("attractors", help="find coexisting attractors and their basins (multi-start)")
    p.add_argument("--grid", type=positive_int, default=D.ATTRACTORS_GRID,
                   help=f"N for an N x N grid of initial states (default {D.ATTRACTORS_GRID})")
    p.add_argument("--u-range", type=finite_float, nargs=2, default=D.ATTRACTORS_U_RANGE, metavar=("LO", "HI"),
                   help="range of the first slice component, u for the paper's model "
                        "(default {:g} {:g})".format(*D.ATTRACTORS_U_RANGE))
    p.add_argument("--v-range", type=finite_float, nargs=2, default=D.ATTRACTORS_V_RANGE, metavar=("LO", "HI"),
                   help="range of the second slice component, u' for the paper's model "
                        "(default {:g} {:g})".format(*D.ATTRACTORS_V_RANGE))
    p.add_argument("--slice", nargs=2, metavar=("A", "B"), default=None,
                   help="the two state components varied (e.g. u_p \"u_p'\"); default the first "
                        "coordinate and its velocity; the others are held at --x0 (default rest)")
    add_state_options(p)
    p.add_argument("--transient", type=nonnegative_int, default=D.ATTRACTORS_TRANSIENT,
                   help=f"periods discarded (default {D.ATTRACTORS_TRANSIENT})")
    p.add_argument("--record", type=positive_int, default=D.ATTRACTORS_RECORD,
                   help=f"Poincaré points recorded (default {D.ATTRACTORS_RECORD})")
    p.add_argument("--seed", type=int, default=None, help="random initial states with this seed instead of a grid")
    add_output_option(p, "--plot", "write the basin-of-attraction figure")
    add_force_option(p, results=False)
    add_model_options(p)
    p.set_defaults(func=run)


def _values(params) -> str:
    """The parameter the paper's basins are printed with (f_av), or a model's own values."""
    names = getattr(params, "parameters", ("f_av",))
    if "f_av" in names:
        return f"f_av={params.f_av}"
    return ", ".join(f"{k}={v:g}" for k, v in params.as_dict().items())


def run(args: argparse.Namespace) -> int:
    from ..numeric.maps.attractors import find_attractors

    plot = guard_new_file(args.plot, "--plot", args.force) if args.plot else None
    params = params_from(args)
    x0 = initial_state(args, params)
    s = find_attractors(params, grid=args.grid, u_range=tuple(args.u_range), v_range=tuple(args.v_range),
                        transient=args.transient, record=max(2, args.record), seed=args.seed,
                        slice=None if args.slice is None else tuple(args.slice), base_state=x0)
    d = s.to_dict()
    a_, b_ = s.slice
    others = [f"{c}={v:g}" for c, v in zip(s.state, s.base_state) if c not in s.slice]
    lines = [f"{len(s.attractors)} attractor(s) from {args.grid}x{args.grid} initial states "
             f"({a_} in {s.u_range}, {b_} in {s.v_range}"
             + (f"; {', '.join(others)}" if others else "") + f"), {_values(params)}:"]
    for i, a in enumerate(s.attractors):
        per = f"period {a.period}" if a.period else "non-periodic"
        fp = "" if a.fixed_point is None else "  x* = (" + ", ".join(f"{v:.8f}" for v in a.fixed_point) + ")"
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
