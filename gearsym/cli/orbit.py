"""``gearsym orbit --period N [--guess U V]``: a periodic orbit by shooting, with Floquet multipliers."""

from __future__ import annotations

import argparse

from .. import defaults as D
from ..errors import InputError
from .common import (add_model_options, add_force_option, add_output_option, add_units_option, emit, guard_new_file, finite_float, params_from,
                     positive_int, state_vector, written)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("orbit", help="find a period-n orbit and its Floquet multipliers")
    p.add_argument("--period", type=positive_int, default=D.ORBIT_PERIOD,
                   help=f"period n in forcing periods (default {D.ORBIT_PERIOD}); the minimal period is reported")
    p.add_argument("--guess", type=finite_float, nargs="+", metavar="X",
                   help="initial guess: the state, 2n numbers (q_1 .. q_n, q_1' .. q_n') in the model's "
                        "coordinate order (U V for one coordinate; default: the attractor reached from rest)")
    p.add_argument("--theta", type=finite_float, default=0.0, help="phase of the Poincaré section (rad)")
    p.add_argument("--tol", type=finite_float, default=D.ORBIT_TOL, help=f"residual tolerance (default {D.ORBIT_TOL:g})")
    add_output_option(p, "--plot", "write the orbit's phase portrait and time history")
    add_units_option(p)
    add_force_option(p, results=False)
    add_model_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..physical.scaling import physical_units, scaling_of
    from ..numeric.maps.orbits import find_periodic_orbit
    from ..model.convert import as_model
    from ..numeric.engine.flow import crossing_counts, state_names

    params = params_from(args)
    scaling = scaling_of(args)
    physical = physical_units(args, scaling)
    if not args.tol > 0:
        raise InputError(f"--tol {args.tol} must be > 0")
    coords = as_model(params).structure.coordinates
    if args.plot:
        guard_new_file(args.plot, "--plot", args.force)
    guess = state_vector(params, args.guess, "--guess") if args.guess is not None else None
    orb = find_periodic_orbit(params, args.period, guess, theta=args.theta, tol=args.tol)
    d = orb.to_dict()
    mu = ", ".join(f"{m.real:+.8f}{m.imag:+.8f}j (|mu|={abs(m):.8f})" for m in orb.multipliers)
    n_min = d["minimal_period"]
    text = (f"period-{orb.period} orbit" + (f" (minimal period {n_min})" if n_min < orb.period else "")
            + f": converged={orb.converged} (residual {orb.residual:.2e}, "
            f"{orb.iterations} Newton steps)\n"
            f"fixed point {state_names(coords)} = ({', '.join(f'{c:.12f}' for c in orb.fixed_point)})\n"
            f"Floquet multipliers: {mu}\n"
            f"stable: {orb.stable}; flags: {', '.join(orb.flags) or 'none'}\n"
            f"det M = {d['determinant']:.15e} (derived invariant exp(int tr A) prod det S = {d['expected_determinant']:.15e})\n"
            f"motion {orb.motion}; mapping {orb.mapping or '(no crossing)'}")
    if "crossings" in d:  # a model of several elements: which boundaries, in and out of contact
        text += f"\ncrossings per period: {crossing_counts(d['crossings'])}"
    if orb.message:
        text += "\n" + orb.message
    if scaling is not None:
        d["physical"] = scaling.orbit_block(params, orb)
        if physical:
            text += "\n" + scaling.inputs_line(params) + "\n" + scaling.orbit_line(d["physical"])
    d["files"] = {}
    if args.plot and orb.converged:
        from ..numeric.engine.flow import simulate
        from ..plotting.analysis_basic import plot_orbit, plot_orbit_elements

        tr = simulate(params, orb.fixed_point, transient=0, periods=orb.period, theta=args.theta,
                      samples_per_period=400)
        draw = plot_orbit if len(coords) == 1 else plot_orbit_elements  # n > 1: per element
        d["files"]["plot"] = str(draw(orb, tr.samples, args.plot)[0])
        text += "\n" + written(d["files"])
    emit(d, args.json, text)
    return 0 if orb.converged else 3
