"""``gearsym bifurcation``: a batched parameter sweep of the Poincaré points (and exponents).

Example::

    gearsym bifurcation --param f_av --from 0.05 --to 0.1 --num 1000 --lyapunov \\
        --out runs/fav.npz --plot runs/fav.png --workers 2

With ``--out`` every finished chunk is kept in ``<out>.chunks/`` until the result file is
written, so an interrupted run continues with ``--resume`` and gives exactly the same arrays.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from .. import defaults as D
from ..errors import InputError
from ..params import GearParams
from .common import (
    add_force_option,
    add_state_options,
    add_model_options, add_range_options,
    add_units_option,
    add_output_option,
    check_writable,
    emit,
    guard_new_file,
    guard_output,
    guard_resume,
    initial_state,
    linspace_range,
    nonnegative_int,
    params_from,
    positive_int,
    written,
)


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``bifurcation`` sub-command to the ``gearsym`` parser."""
    p = sub.add_parser("bifurcation", help="bifurcation diagram: batched sweep of one parameter")
    add_range_options(p, "parameter to sweep")
    p.add_argument("--num", type=positive_int, required=True, metavar="N",
                   help="number of values (evenly spaced, both ends included)")
    p.add_argument("--transient", type=nonnegative_int, default=D.SWEEP_TRANSIENT,
                   help=f"periods discarded per value (default {D.SWEEP_TRANSIENT})")
    p.add_argument("--record", type=positive_int, default=D.SWEEP_RECORD,
                   help=f"Poincaré points recorded per value (default {D.SWEEP_RECORD})")
    p.add_argument("--lyapunov", action="store_true",
                   help="also compute both Lyapunov exponents over the recorded periods")
    p.add_argument("--sweep", choices=("independent", "up", "down", "both"), default="independent",
                   help="independent: every value from the initial state; up/down/both: continue the "
                        "attractor from the previous value (hysteresis)")
    add_state_options(p)
    add_coordinate_option(p)
    add_output_option(p, "--out", "write the sweep: FILE.npz (arrays), FILE.json (metadata), FILE.csv (table)",
                      (".npz",))
    add_output_option(p, "--plot", "write the bifurcation diagram")
    add_executor_options(p)
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted run from the chunks in <out>.chunks/")
    add_force_option(p, resume=True)
    add_units_option(p)
    p.add_argument("--chunk-size", type=positive_int, default=None, metavar="N",
                   help="values per chunk (scheduling/checkpoint unit; default 50)")
    p.add_argument("--progress", action="store_true",
                   help="show a progress bar on stderr even when it is not a terminal")
    add_model_options(p)
    p.set_defaults(func=run)


def add_coordinate_option(p: argparse.ArgumentParser) -> None:
    """--coordinate NAME: the state component shown in the diagram and the table."""
    p.add_argument("--coordinate", metavar="NAME", default=None,
                   help="state component plotted and tabulated: a coordinate of the model (e.g. "
                        "u_p) or its velocity (u_p'); default the first coordinate")


def add_executor_options(p: argparse.ArgumentParser) -> None:
    """--workers K and --scheduler ADDRESS."""
    p.add_argument("--workers", type=positive_int, default=None, metavar="K",
                   help="worker processes (default 1: in-process)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="Dask scheduler address, e.g. tcp://host:8786 (needs gearsym[distributed])")


def check_param(name: str, option: str = "--param", base=None) -> str:
    """InputError unless ``name`` is a parameter of the model (default: the paper's)."""
    from ..model.convert import check_parameter

    return check_parameter(GearParams() if base is None else base, name, option)


def check_outputs(out: str | None, plot: str | None, resume: bool, force: bool = False,
                  kind: str = "sweep") -> tuple[Path | None, Path | None]:
    """Validate --out (a .npz in a writable folder, never another file), --plot (never an
    existing file without ``force``) and --resume."""
    out_p = plot_p = None
    if out is not None:
        out_p = check_writable(out, "--out")
        if out_p.suffix != ".npz":
            raise InputError(f"--out {out!r} must end in .npz (the metadata goes to the .json beside it)")
    if plot is not None:
        plot_p = guard_new_file(plot, "--plot", force)
        if plot_p.suffix.lower() not in (".png", ".pdf", ".svg"):
            raise InputError(f"--plot {plot!r} must end in .png, .pdf or .svg")
    if resume and out_p is None:
        raise InputError("--resume needs --out (the chunks are kept in <out>.chunks/)")
    if out_p is not None:
        guard_output(out_p, kind, force)
        guard_resume(out_p, chunk_dir(out_p), resume, force)
    return out_p, plot_p


def write_outputs(result, out_p: Path | None, plot_p: Path | None, ckpt: Path | None, plotter,
                  force: bool = False) -> dict[str, str]:
    """Save ``result`` (.npz/.json/.csv) to ``out_p`` and its figure to ``plot_p``; drop the chunks.

    Returns the written files by kind, for the command's summary.
    """
    files: dict[str, str] = {}
    if out_p is not None:
        npz, js = result.save(out_p, force=force)
        files.update(npz=str(npz), json=str(js), csv=str(npz.with_suffix(".csv")))
        remove_chunks(ckpt)
    if plot_p is not None:
        files["plot"] = str(plotter(result, plot_p)[0])
    return files


def chunk_dir(out: Path) -> Path:
    """The checkpoint folder of an --out file: ``<out>.chunks/``."""
    return out.with_name(out.name + ".chunks")


def remove_chunks(folder: Path) -> None:
    """Delete a finished run's chunk files (only ours) and the folder if it is then empty."""
    if not folder.is_dir():
        return
    for f in folder.iterdir():
        if f.name.startswith(("chunk-", ".chunk-")) and f.suffix in (".npz", ".tmp"):
            f.unlink()
    try:
        folder.rmdir()
    except OSError:
        pass


def command_line() -> str:
    """The command line as given to :func:`gearsym.cli.main` (for the result's metadata)."""
    from . import current_argv

    return current_argv()


def run(args: argparse.Namespace) -> int:
    """Run ``gearsym bifurcation`` with the parsed options; returns the exit status."""
    from ..numeric.sweeps.executors import make_executor
    from ..numeric.sweeps.storage import graceful_stop
    from ..numeric.sweeps.sweep import DEFAULT_CHUNK_SIZE, bifurcation_sweep

    from ..numeric.sweeps.sweep import state_index
    from ..numeric.sweeps.tables import sweep_result

    from ..physical.scaling import parameter_range, physical_units, scaling_of

    base = params_from(args)
    scaling = scaling_of(args)
    physical = physical_units(args, scaling)
    rng = parameter_range(scaling, args.param, args.start, args.stop, lambda n: check_param(n, base=base))
    param = rng.param
    x0 = initial_state(args, base)
    if args.coordinate is not None:
        state_index(base, args.coordinate)  # a bad name fails here, before work
    values = linspace_range(rng.start, rng.stop, args.num, "--from/--to/--num")
    for v in (rng.start, rng.stop):
        base.with_(**{param: float(v)})  # an invalid end of the range fails here, before work
    out_p, plot_p = check_outputs(args.out, args.plot, args.resume, args.force)
    ckpt = chunk_dir(out_p) if out_p is not None else None
    with make_executor(args.workers, args.scheduler) as ex, graceful_stop():
        s = bifurcation_sweep(
            base, param, values, transient=args.transient, record=args.record,
            lyapunov=args.lyapunov, x0=x0, sweep=args.sweep, executor=ex,
            chunk_size=args.chunk_size or DEFAULT_CHUNK_SIZE, checkpoint_dir=ckpt,
            resume=args.resume, progress=True if args.progress else None,
            command=command_line(),
        )
    from ..plotting.sweep import plot_bifurcation

    def plotter(sw, path):
        return plot_bifurcation(sw, path, coordinate=args.coordinate, model=base)

    files = write_outputs(s, out_p, plot_p, ckpt, plotter, args.force)
    summary = s.summary()
    timing = s.meta["timing"]
    result = sweep_result(s, args.coordinate, files)
    per = ", ".join(f"{k}: {v}" for k, v in summary["periods_detected"].items())
    lines = [
        f"{summary['values']} values of {param} in [{summary['range'][0]:g}, {summary['range'][1]:g}]"
        f" ({args.sweep}), {summary['record']} Poincaré points each, {timing['seconds']:.2f} s",
        f"periods detected (period: count; 0 = not periodic): {per}",
        "motions: " + ", ".join(f"{k}: {v}" for k, v in summary["motions"].items()),
    ]
    if scaling is not None:
        result["physical"] = scaling.block(base, values=scaling.values_block(param, values, rng.input),
                                           mean_deflection={"value": [None if v is None else float(scaling.deflection_um(v))
                                                                      for v in result["table"]["mean_u"]], "unit": "um"})
        if physical:
            lines.insert(1, f"  = {scaling.range_text(param, values[0], values[-1], rng.input)}\n"
                            + scaling.inputs_line(base))
    for e, c in summary.get("element_motions", {}).items():
        lines.append(f"  {e}: " + ", ".join(f"{k}: {v}" for k, v in c.items()))
    if "largest_lyapunov_max" in summary:
        lines.append(f"values with lambda1 > 0: {summary['chaotic_values']}")
    if timing["chunks_resumed"]:
        lines.append(f"resumed {timing['chunks_resumed']} of {timing['chunks_total']} chunks")
    if files:
        lines.append(written(files))
    emit(result, args.json, "\n".join(lines))
    return 0
