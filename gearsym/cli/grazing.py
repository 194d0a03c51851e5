"""``gearsym grazing``: the paper's grazing trajectories (Section 3.3) or a given one, and grazing orbits.

Without ``--u0/--v0`` the paper's cases (f_av = 0.075, phi = 4.47, x0 = (1, 0.3); f_av = 0.596 and
its 0.0596 reading, phi = 4.21, x0 = (1, 0.4) and (1, -0.3)) are integrated and every extremum of
u within ``--tol`` of +-1 is reported with u'' and q(t) = f_av + f_e omega^2 cos(omega t + phi).
With ``--solve-load A B`` the load at which the period-1 orbit grazes ``--which`` is solved for.
"""

from __future__ import annotations

import argparse

from .. import defaults as D
from ..errors import InputError
from ..model.convert import as_model
from .common import add_model_options, add_force_option, add_output_option, emit, guard_new_file, finite_float, params_from, positive_int, written


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("grazing", help="grazing trajectories of Section 3.3 and grazing periodic orbits")
    p.add_argument("--u0", type=finite_float, help="initial u (with --v0: integrate this state at the given params)")
    p.add_argument("--v0", type=finite_float, help="initial u'")
    p.add_argument("--periods", type=positive_int, default=D.GRAZING_PERIODS,
                   help=f"forcing periods integrated (default {D.GRAZING_PERIODS})")
    p.add_argument("--tol", type=finite_float, default=D.GRAZING_TOL,
                   help=f"|u -+ 1| at an extremum counted as grazing (default {D.GRAZING_TOL:g})")
    p.add_argument("--solve-load", type=finite_float, nargs=2, metavar=("A", "B"),
                   help="solve for the f_av in [A, B] where the period-1 orbit grazes --which")
    p.add_argument("--solve-phase", action="store_true", help="solve for phi in [0, 2 pi) instead")
    p.add_argument("--which", default="1", metavar="BOUNDARY",
                   help="the boundary: ELEMENT:SIDE (side drive or back, e.g. mesh:drive), or +1 / -1 "
                        "for the top / bottom one (the paper's u = +1 / -1; default +1)")
    p.add_argument("--extremum", choices=("max", "min"), help="which extremum of u touches (default: the closer)")
    p.add_argument("--guess", type=finite_float, nargs=2, metavar=("U", "V"), help="orbit guess for the solver")
    add_output_option(p, "--plot", "write the phase diagram of the trajectories")
    add_force_option(p, results=False)
    add_model_options(p)
    p.set_defaults(func=run)


def _boundary(b) -> str:
    """A grazed boundary as printed: the paper's ``+1`` / ``-1``, else ``mesh drive``."""
    return f"{b:+d}" if isinstance(b, int) else str(b)


def _fmt(g) -> str:
    return (f"t={g['t']:.8f} u={g['u']:.10f} u'={g['v']:.2e} u''={g['a']:+.6f} q(t)={g['q']:+.6f} "
            f"boundary {_boundary(g['boundary'])} touched from {g['side']} (sign consistent: {g['consistent']})")


def _which(params, text: str):
    """--which as the solver takes it: +1 / -1, or "element:side" checked against the model."""
    from ..numeric.engine.flow import model_labels

    key = str(text).strip()
    if key in ("1", "+1", "-1"):
        return int(key)
    labels = model_labels(as_model(params).structure)
    try:
        labels.boundary_index(key)
    except InputError as exc:
        raise InputError(f"--which {text}: {exc}") from None
    return key


def run(args: argparse.Namespace) -> int:
    from ..numeric.maps import grazing_orbits as G

    if not args.tol > 0:
        raise InputError(f"--tol {args.tol} must be > 0")
    plot = guard_new_file(args.plot, "--plot", args.force) if args.plot else None
    params = params_from(args)
    lines = []
    which = _which(params, args.which)
    if args.solve_load or args.solve_phase:
        if args.solve_phase:
            orb = G.solve_grazing_phase(params, which=which, extremum=args.extremum, guess=args.guess)
        else:
            orb = G.solve_grazing_load(params, tuple(args.solve_load), which=which,
                                       extremum=args.extremum, guess=args.guess)
        d = orb.to_dict()
        pt = orb.point
        where = f"u = {orb.boundary:+d}" if isinstance(orb.boundary, int) else \
            f"{orb.boundary} (u = {G.boundary_value(params, which):g})"
        lines.append(f"period-{orb.period} orbit grazes {where} at {orb.param} = {orb.value:.12f}: "
                     f"t_g = {pt.t:.8f}, u = {pt.u:.12f}, u' = {pt.v:.2e}, u'' = {pt.a:+.8f}, "
                     f"q(t_g) = {pt.q:+.8f}; touched from {pt.side} (consistent: {pt.consistent}); "
                     f"mapping {orb.mapping or '-'}")
        emit(d, args.json, "\n".join(lines))
        return 0
    if (args.u0 is None) != (args.v0 is None):
        raise InputError("give both --u0 and --v0, or neither (the paper's cases)")
    paper_form = {"f_av", "phi"} <= set(getattr(params, "parameters", ("f_av", "phi")))
    if args.u0 is not None and not paper_form:  # a model of its own: its own values, no f_av/phi
        return _given(G, params, (args.u0, args.v0), args, plot)
    if args.u0 is not None:
        cases = [("given", params.f_av, params.phi, (args.u0, args.v0))]
    elif not paper_form:
        raise InputError("without --u0/--v0 grazing integrates the paper's cases (Figs. 7-8: values of f_av "
                         f"and phi), which model {as_model(params).structure.name!r} does not have; "
                         "give --u0 and --v0")
    else:
        cases = [(n, f, ph, x) for n, f, ph, x in G.PAPER_CASES]
    out, figs, files = [], [], {}
    for name, fav, ph, x0 in cases:
        p = params.with_(f_av=fav, phi=ph)
        ex = G.orbit_extrema(p, x0, periods=args.periods, t0=0.0)
        gz = [g.to_dict() for g in G.trajectory_grazings(p, x0, args.periods, 0.0, args.tol)]
        closest = min(ex, key=lambda e: min(abs(e["u"] - 1), abs(e["u"] + 1))) if ex else None
        from ..numeric.engine.flow import simulate

        motion = simulate(p, x0, transient=0, periods=args.periods).motion
        out.append({"case": name, "f_av": fav, "phi": ph, "x0": list(x0), "motion": motion, "grazings": gz,
                    "closest_extremum": closest, "extrema": ex})
        lines.append(f"{name}: f_av={fav}, phi={ph}, x0={x0}, {args.periods} periods")
        for g in gz:
            lines.append("   grazing " + _fmt(g))
        if not gz and closest is not None:
            lines.append(f"   no extremum within {args.tol} of +-1; closest u={closest['u']:.6f} at t={closest['t']:.6f}")
        if plot is not None:
            tr = simulate(p, x0, transient=0, periods=args.periods, samples_per_period=400)
            figs.append((f"{name}", tr.samples, gz))
    if plot is not None:
        from ..plotting.analysis import plot_grazing

        files["plot"] = str(plot_grazing(figs, plot, model=params)[0])
        lines.append(written(files))
    emit({"cases": out, "params": params.as_dict(), "files": files}, args.json, "\n".join(lines))
    return 0


def _given(G, params, x0, args, plot) -> int:
    """One trajectory of a model of its own from (--u0, --v0): its grazings of every boundary,
    named by element and side, and the extremum of u closest to one."""
    from ..numeric.engine.flow import simulate

    ex = G.orbit_extrema(params, x0, periods=args.periods, t0=0.0)
    gz = [g.to_dict() for g in G.trajectory_grazings(params, x0, args.periods, 0.0, args.tol)]
    bounds = [G.boundary_value(params, f"{e}:{s}") for e, s in G._labels(params).boundaries]
    closest = min(ex, key=lambda e: min(abs(e["u"] - b) for b in bounds)) if ex else None
    motion = simulate(params, x0, transient=0, periods=args.periods).motion
    values = ", ".join(f"{k}={v:g}" for k, v in params.as_dict().items())
    lines = [f"given: {values}, x0={x0}, {args.periods} periods; motion {motion}"]
    lines += ["   grazing " + _fmt(g) for g in gz]
    if not gz and closest is not None:
        lines.append(f"   no extremum within {args.tol} of a boundary "
                     f"({', '.join(f'{e} {s} u = {b:g}' for (e, s), b in zip(G._labels(params).boundaries, bounds))}); "
                     f"closest u={closest['u']:.6f} at t={closest['t']:.6f}")
    files = {}
    if plot is not None:
        from ..plotting.analysis import plot_grazing

        tr = simulate(params, x0, transient=0, periods=args.periods, samples_per_period=400)
        files["plot"] = str(plot_grazing([("given", tr.samples, gz)], plot)[0])
        lines.append(written(files))
    case = {"case": "given", "x0": list(x0), "motion": motion, "grazings": gz, "closest_extremum": closest,
            "extrema": ex}
    emit({"cases": [case], "params": params.as_dict(), "files": files}, args.json, "\n".join(lines))
    return 0
