"""``gearsym simulate``: one trajectory, its Poincaré points, motion class and mapping structure."""

from __future__ import annotations

import argparse

from ..numeric.flow import simulate
from .common import add_model_options, add_state_options, check_writable, emit, finite_float, nonnegative_int, params_from, positive_int


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("simulate", help="integrate one trajectory (exact switching)")
    add_state_options(p)
    p.add_argument("--transient", type=nonnegative_int, default=300, help="periods discarded (default 300)")
    p.add_argument("--periods", type=positive_int, default=50, help="periods recorded (default 50)")
    p.add_argument("--theta", type=finite_float, default=0.0, help="phase of the Poincaré section (rad)")
    p.add_argument("--plot", metavar="FILE.png", help="phase diagram with the Poincaré points")
    add_model_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    params = params_from(args)
    if args.plot:
        check_writable(args.plot, "--plot")
    tr = simulate(params, (args.u0, args.v0), transient=args.transient, periods=args.periods,
                  theta=args.theta, samples_per_period=200 if args.plot else 0)
    out = tr.to_dict()
    if args.plot:
        from ..plotting.analysis_basic import plot_trajectory

        plot_trajectory(tr, args.plot)
        out["plot"] = args.plot
    text = (f"motion {tr.motion}, mapping {tr.mapping or '(no crossing)'}, "
            f"u in [{tr.u_min:.6g}, {tr.u_max:.6g}], status {tr.status}\n"
            f"last Poincaré points (u, u'):\n" +
            "\n".join(f"  {u:.10f} {v:.10f}" for u, v in tr.poincare[-5:]))
    emit(out, args.json, text)
    if tr.status != "ok":
        import sys

        from ..numeric.flow import BLOWUP

        why = (f"the response grew without bound (|u| or |u'| > {BLOWUP:g} by t = {tr.final_time:.6g}); "
               "with xi = 0 the forcing can be resonant: use xi > 0" if tr.status == "diverged" else
               "more crossings inside one step than the engine resolves (chattering)")
        sys.stderr.write(f"gearsym simulate: numerical fault ({tr.status}): {why}\n")
    return 0 if tr.status == "ok" else 3
