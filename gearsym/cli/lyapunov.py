"""``gearsym lyapunov``: all 2n Lyapunov exponents (per unit time) with saltation."""

from __future__ import annotations

import argparse

from .. import defaults as D
from ..status import NOT_CONVERGED, OK, Status
from .common import (add_model_options, add_force_option, add_output_option, add_state_options, emit, guard_new_file, initial_state,
                     nonnegative_int, params_from, positive_int, written)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("lyapunov", help="Lyapunov spectrum by QR of the tangent dynamics")
    add_state_options(p)
    p.add_argument("--transient", type=nonnegative_int, default=D.LYAPUNOV_TRANSIENT,
                   help=f"periods discarded (default {D.LYAPUNOV_TRANSIENT})")
    p.add_argument("--periods", type=positive_int, default=D.LYAPUNOV_PERIODS,
                   help=f"periods averaged (default {D.LYAPUNOV_PERIODS})")
    add_output_option(p, "--plot", "write the convergence of the exponents")
    add_force_option(p, results=False)
    add_model_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..numeric.maps.lyapunov import lyapunov_spectrum

    params = params_from(args)
    if args.plot:
        guard_new_file(args.plot, "--plot", args.force)
    r = lyapunov_spectrum(params, initial_state(args, params), transient=args.transient, periods=args.periods)
    d = r.to_dict()
    if d["exponents"] is None:
        import sys

        emit(d, args.json, f"status {r.status}: no exponents")
        st = Status.from_label(r.status)
        why = ("unbounded growth: with xi = 0 the forcing can be resonant; use xi > 0"
               if st is Status.DIVERGED else st.message)
        sys.stderr.write(f"gearsym lyapunov: numerical fault ({r.status}): the integration stopped after "
                         f"{r.times.size} periods ({why})\n")
        return 3
    text = (", ".join(f"lambda{i + 1} = {e:+.6e}" for i, e in enumerate(d["exponents"])) + " per unit time\n"
            f"sum = {d['sum']:+.12e} (derived invariant: mean tr A = {d['expected_sum']:+.12e})\n"
            f"status {r.status} (spread of lambda1 over the last quarter: {r.spread:.2e})")
    if r.status == NOT_CONVERGED:
        text += "\nthe run is too short to converge: increase --periods"
    d["files"] = {}
    if args.plot:
        from ..plotting.analysis_basic import plot_lyapunov

        d["files"]["plot"] = str(plot_lyapunov(r, args.plot)[0])
        text += "\n" + written(d["files"])
    emit(d, args.json, text)
    return 0 if r.status in (OK, NOT_CONVERGED) else 3
