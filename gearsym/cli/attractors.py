"""``gearsym attractors [--grid N]``: coexisting attractors and basins by multi-start (one batch)."""

from __future__ import annotations

import argparse

from .common import add_model_options, check_writable, emit, finite_float, nonnegative_int, params_from, positive_int


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("attractors", help="find coexisting attractors and their basins (multi-start)")
    p.add_argument("--grid", type=positive_int, default=40, help="N for an N x N grid of initial states (default 40)")
    p.add_argument("--u-range", type=finite_float, nargs=2, default=(-3.0, 3.0), metavar=("LO", "HI"),
                   help="u range of the initial states (default -3 3)")
    p.add_argument("--v-range", type=finite_float, nargs=2, default=(-2.0, 2.0), metavar=("LO", "HI"),
                   help="u' range of the initial states (default -2 2)")
    p.add_argument("--transient", type=nonnegative_int, default=500, help="periods discarded (default 500)")
    p.add_argument("--record", type=positive_int, default=64, help="Poincaré points recorded (default 64)")
    p.add_argument("--seed", type=int, default=None, help="random initial states with this seed instead of a grid")
    p.add_argument("--plot", metavar="FILE.png", help="write the basin-of-attraction figure")
    add_model_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..numeric.attractors import find_attractors

    plot = check_writable(args.plot, "plot") if args.plot else None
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
    if plot is not None:
        from ..plotting.analysis import plot_basins

        plot_basins(s, plot)
        lines.append(f"  figure: {plot}")
    emit(d, args.json, "\n".join(lines))
    return 0
