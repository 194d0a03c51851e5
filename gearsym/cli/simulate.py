"""``gearsym simulate``: one trajectory, its Poincaré points, motion class and mapping structure.

It also prints the impacts period by period over the recorded periods (how many periods have
single-sided impacts only, double-sided impacts, none, and the switches between single- and
double-sided: :func:`gearsym.numeric.impacts.impact_alternation`; ``--json`` key ``"impacts"``),
which ``--json``'s crossing list, cut to the last 1000, cannot give for long runs.
"""

from __future__ import annotations

import argparse
import dataclasses

from .. import defaults as D
from ..status import Status
from .common import (add_model_options, add_force_option, add_output_option, add_state_options, add_units_option, emit, guard_new_file, finite_float,
                     initial_state, nonnegative_int, params_from, positive_int, written)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("simulate", help="integrate one trajectory (exact switching)")
    add_state_options(p)
    p.add_argument("--transient", type=nonnegative_int, default=D.SIMULATE_TRANSIENT,
                   help=f"periods discarded (default {D.SIMULATE_TRANSIENT})")
    p.add_argument("--periods", type=positive_int, default=D.SIMULATE_PERIODS,
                   help=f"periods recorded (default {D.SIMULATE_PERIODS})")
    p.add_argument("--theta", type=finite_float, default=0.0, help="phase of the Poincaré section (rad)")
    add_output_option(p, "--plot", "write the phase diagram with the Poincaré points")
    add_output_option(p, "--spectrum", "write the amplitude spectrum of u over the recorded periods "
                      "(frequencies in units of omega, sub-harmonics marked)")
    add_units_option(p)
    add_force_option(p, results=False)
    add_model_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..physical.scaling import physical_units, scaling_of
    from ..numeric.engine.flow import crossing_counts, simulate, trajectory_samples
    from ..numeric.impacts import trajectory_impacts

    params = params_from(args)
    scaling = scaling_of(args)
    physical = physical_units(args, scaling)
    if args.plot:
        guard_new_file(args.plot, "--plot", args.force)
    if args.spectrum:
        guard_new_file(args.spectrum, "--spectrum", args.force)
    x0 = initial_state(args, params)
    if len(x0) > 2 and args.spectrum:
        from ..errors import InputError

        raise InputError("--spectrum is the amplitude spectrum of u of a one-coordinate model; for n "
                         "coordinates use --plot (every element's deflection) or --json")
    tr = simulate(params, x0, transient=args.transient, periods=args.periods, theta=args.theta)
    if args.plot:  # the printed trajectory, each period sampled again from its own start
        tr = dataclasses.replace(tr, samples=trajectory_samples(tr, x0, transient=args.transient))
    out = tr.to_dict()
    out["impacts"] = imp = trajectory_impacts(tr, args.transient)
    by_element = len(tr.element_classes) > 1 or tr.elements is not None
    files: dict[str, str] = {}
    if args.plot:
        from ..plotting.analysis_basic import plot_trajectory

        files["plot"] = str(plot_trajectory(tr, args.plot)[0])
    if args.spectrum and Status.from_label(tr.status).state_valid:
        from ..numeric.maps.spectrum import response_spectrum
        from ..plotting.analysis_basic import plot_spectrum

        spec = response_spectrum(params, x0, transient=args.transient,
                                 periods=args.periods, theta=args.theta)
        files["spectrum"] = str(plot_spectrum(spec, args.spectrum)[0])
        out["spectrum"] = spec.to_dict()
    out["files"] = files
    per = "; ".join(f"{k} {v['single_periods']} drive side only, {v['back_only_periods']} back side "
                    f"only, {v['double_periods'] - v['back_only_periods']} both sides, "
                    f"{v['no_impact_periods']} none" for k, v in imp.items()) if by_element else ""
    if tr.elements is not None:
        ranges = ", ".join(f"{k} in [{a:.6g}, {b:.6g}]" for k, (a, b) in tr.deflection_range.items())
        text = (f"motion: {tr.motion}\ndeflections: {ranges}\n"
                f"impacts per period over {len(tr.poincare)} periods: {per}\n"
                f"period {tr.period or 'none detected'}, "
                f"status {tr.status}\nlast Poincaré points {', '.join(out['state'])}:\n" +
                "\n".join("  " + " ".join(f"{v:.10f}" for v in x) for x in tr.poincare[-5:]))
    elif by_element:
        text = (f"motion: {tr.motion}\nmapping {tr.mapping or '(no crossing)'}, "
                f"u in [{tr.u_min:.6g}, {tr.u_max:.6g}], status {tr.status}\n"
                f"impacts per period over {len(tr.poincare)} periods: {per}\n"
                f"crossings: {crossing_counts(tr.crossing_labels)}\n"
                f"last Poincaré points (u, u'):\n" +
                "\n".join(f"  {u:.10f} {v:.10f}" for u, v in tr.poincare[-5:]))
    else:
        text = None
    text = text or (f"motion {tr.motion}, mapping {tr.mapping or '(no crossing)'}, "
            f"u in [{tr.u_min:.6g}, {tr.u_max:.6g}], status {tr.status}\n"
            f"impacts per period over {imp['periods']} periods: {imp['single_periods']} single-sided only, "
            f"{imp['double_periods']} double-sided, {imp['no_impact_periods']} none; "
            f"{imp['switches']} switches between single- and double-sided\n"
            f"last Poincaré points (u, u'):\n" +
            "\n".join(f"  {u:.10f} {v:.10f}" for u, v in tr.poincare[-5:]))
    if scaling is not None:
        out["physical"] = scaling.trajectory_block(params, tr)
        if physical:
            text += "\n" + scaling.inputs_line(params) + "\n" + scaling.trajectory_line(out["physical"])
    if tr.message:  # not settled: no period claimed, and what to do
        text += "\nnote: " + tr.message
    if files:
        text += "\n" + written(files)
    emit(out, args.json, text)
    st = Status.from_label(tr.status)
    if st.is_fault:
        import sys

        from ..numeric.engine.flow import BLOWUP

        why = (f"{st.message} (|u| or |u'| > {BLOWUP:g} by t = {tr.final_time:.6g}); "
               "with xi = 0 the forcing can be resonant: use xi > 0" if st is Status.DIVERGED else st.message)
        sys.stderr.write(f"gearsym simulate: numerical fault ({tr.status}): {why}\n")
    return 0 if st.state_valid else 3
