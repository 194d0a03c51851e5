"""``gearsym orbit --period N [--guess U V]``: a periodic orbit by shooting, with Floquet multipliers."""

from __future__ import annotations

import argparse

from ..numeric.orbits import find_periodic_orbit
from .common import add_model_options, emit, finite_float, params_from, positive_int


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("orbit", help="find a period-n orbit and its Floquet multipliers")
    p.add_argument("--period", type=positive_int, default=1, help="period n in forcing periods (default 1)")
    p.add_argument("--guess", type=finite_float, nargs=2, metavar=("U", "V"),
                   help="initial guess (default: the attractor reached from (0, 0))")
    p.add_argument("--theta", type=finite_float, default=0.0, help="phase of the Poincaré section (rad)")
    p.add_argument("--tol", type=finite_float, default=1e-11, help="residual tolerance (default 1e-11)")
    add_model_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    params = params_from(args)
    if not args.tol > 0:
        from ..errors import InputError

        raise InputError(f"--tol {args.tol} must be > 0")
    orb = find_periodic_orbit(params, args.period, args.guess, theta=args.theta, tol=args.tol)
    d = orb.to_dict()
    mu = ", ".join(f"{m.real:+.8f}{m.imag:+.8f}j (|mu|={abs(m):.8f})" for m in orb.multipliers)
    text = (f"period-{orb.period} orbit: converged={orb.converged} (residual {orb.residual:.2e}, "
            f"{orb.iterations} Newton steps)\n"
            f"fixed point (u, u') = ({orb.fixed_point[0]:.12f}, {orb.fixed_point[1]:.12f})\n"
            f"Floquet multipliers: {mu}\n"
            f"stable: {orb.stable}; flags: {', '.join(orb.flags) or 'none'}\n"
            f"det M = {d['determinant']:.15e} (derived invariant exp(int tr A) prod det S = {d['expected_determinant']:.15e})\n"
            f"motion {orb.motion}; mapping {orb.mapping or '(no crossing)'}")
    if orb.message:
        text += "\n" + orb.message
    emit(d, args.json, text)
    return 0 if orb.converged else 3
