"""``gearsym map2d``: largest Lyapunov exponent and period on a grid of two parameters.

Example::

    gearsym map2d --param f_av 0.05 0.1 200 --param2 omega 0.5 0.8 200 --periods 500 \\
        --plot runs/map.png --out runs/map.npz --workers 2
"""

from __future__ import annotations

import argparse

import numpy as np

from ..errors import InputError
from ..params import PARAM_NAMES
from .bifurcation import (
    add_executor_options,
    check_outputs,
    check_param,
    chunk_dir,
    command_line,
    write_outputs,
)
from .. import defaults as D
from .common import (add_force_option, add_model_options, add_units_option, add_output_option, add_state_options, emit, initial_state, linspace_range,
                     nonnegative_int, params_from, positive_int, value_text, written)


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``map2d`` sub-command to the ``gearsym`` parser."""
    p = sub.add_parser("map2d", help="2-D map of the largest Lyapunov exponent and the period")
    p.add_argument("--param", nargs=4, required=True, metavar=("NAME", "A", "B", "N"),
                   help=f"first parameter, range and count ({', '.join(PARAM_NAMES)}; with a [gear] "
                        "section also input_torque, speed, mesh_frequency with units: input_torque "
                        "\"100 N*m\" \"300 N*m\" 20)")
    p.add_argument("--param2", nargs=4, required=True, metavar=("NAME", "A", "B", "N"),
                   help="second parameter, range and count")
    p.add_argument("--periods", type=positive_int, default=D.MAP2D_PERIODS,
                   help=f"periods averaged for the exponent (default {D.MAP2D_PERIODS})")
    p.add_argument("--transient", type=nonnegative_int, default=D.MAP2D_TRANSIENT,
                   help=f"periods discarded first (default {D.MAP2D_TRANSIENT})")
    add_state_options(p)
    add_output_option(p, "--out", "write the map: FILE.npz (arrays), FILE.json (metadata), FILE.csv (table)",
                      (".npz",))
    add_output_option(p, "--plot", "write the two heat maps")
    add_executor_options(p)
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted run from the chunks in <out>.chunks/")
    add_force_option(p, resume=True)
    p.add_argument("--progress", action="store_true", help="progress bar on stderr even if not a TTY")
    add_units_option(p)
    add_model_options(p)
    p.set_defaults(func=run)


def _axis(spec: list[str], option: str, base=None, scaling=None, inputs: dict | None = None) -> tuple[str, np.ndarray]:
    """(parameter, values) of ``--param NAME A B N``: NAME a parameter of the model with numbers
    A, B, or with a ``[gear]`` section (``scaling``) a physical input with values with their
    units (:func:`gearsym.physical.scaling.parameter_range`); ``inputs[parameter]`` records it."""
    from ..physical.scaling import input_name, parameter_range

    try:
        a, b = value_text(spec[1]), value_text(spec[2])
    except argparse.ArgumentTypeError as exc:
        raise InputError(f"{option} {spec[0]}: {exc}") from None
    rng = parameter_range(scaling, spec[0], a, b, lambda n: check_param(n, option, base=base), option,
                          (f"{option} {spec[0]}",) * 2)
    name = rng.param
    if inputs is not None:
        inputs[name] = rng.input
    try:
        n = positive_int(spec[3])
    except argparse.ArgumentTypeError as exc:
        raise InputError(f"{option} {name}: count {exc}") from None
    return name, linspace_range(rng.start, rng.stop, n, f"{option} {name}")


def run(args: argparse.Namespace) -> int:
    """Run ``gearsym map2d`` with the parsed options; returns the exit status."""
    from ..numeric.sweeps.executors import make_executor
    from ..numeric.sweeps.storage import graceful_stop
    from ..numeric.sweeps.sweep import map2d
    from ..numeric.sweeps.tables import map_result

    from ..physical.scaling import physical_units, scaling_of

    scaling = scaling_of(args)
    physical = physical_units(args, scaling)
    inputs: dict = {}
    p1, v1 = _axis(args.param, "--param", params_from(args), scaling, inputs)
    p2, v2 = _axis(args.param2, "--param2", params_from(args), scaling, inputs)
    if p1 == p2:
        raise InputError(f"--param and --param2 are both {p1!r}; give two different parameters")
    base = params_from(args)
    for v in (v1[0], v1[-1]):
        base.with_(**{p1: float(v)})
    for v in (v2[0], v2[-1]):
        base.with_(**{p2: float(v)})
    out_p, plot_p = check_outputs(args.out, args.plot, args.resume, args.force, "map2d")
    ckpt = chunk_dir(out_p) if out_p is not None else None
    with make_executor(args.workers, args.scheduler) as ex, graceful_stop():
        m = map2d(base, p1, v1, p2, v2, periods=args.periods, transient=args.transient,
                  x0=initial_state(args, base), executor=ex, checkpoint_dir=ckpt, resume=args.resume,
                  progress=True if args.progress else None, command=command_line())
    from ..plotting.sweep import plot_map2d

    files = write_outputs(m, out_p, plot_p, ckpt, lambda r, path: plot_map2d(r, path, model=base),
                          args.force)
    summary = m.summary()
    timing = m.meta["timing"]
    result = map_result(m, files)
    lines = [
        f"{summary['grid'][0]} x {summary['grid'][1]} grid of {p1} x {p2}, {args.periods} periods "
        f"per cell, {timing['seconds']:.2f} s",
        "periods detected (period: cells; 0 = none): "
        + ", ".join(f"{k}: {v}" for k, v in summary["periods_detected"].items()),
        f"cells with lambda1 > 0: {summary['chaotic_cells']}",
    ]
    if scaling is not None:
        result["physical"] = scaling.block(base, axes={p: scaling.values_block(p, v, inputs[p])
                                                       for p, v in ((p1, v1), (p2, v2))})
        if physical:
            lines.insert(1, "  = " + " x ".join(scaling.range_text(p, v[0], v[-1], inputs[p])
                                               for p, v in ((p1, v1), (p2, v2)))
                         + "\n" + scaling.inputs_line(base))
    if "motions" in summary:
        lines.append("motions (cells): " + "; ".join(f"{k}: {v}" for k, v in summary["motions"].items()))
    if files:
        lines.append(written(files))
    emit(result, args.json, "\n".join(lines))
    return 0
