"""Options shared by the commands: the model parameters, ``--config``, ``--json``, output paths.

A ``--config FILE.toml`` holds the same names as the options (``f_av``, ``f-av``, ``from``,
``num``...), required options included; options given on the command line override it.  Keys may
sit at the top level, in a ``[run]`` table or in a table named after the command; the model
parameters may also sit in a ``[model]`` table, which commands without model options ignore (one
file serves every command).  Unknown keys are an error naming the key, the closest allowed key
and the allowed ones.
"""

from __future__ import annotations

import argparse
import difflib
import json
import math
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import InputError
from ..fileio import check_writable, check_writable_dir, guard_new_file  # noqa: F401 (re-exported for the commands)
from ..params import PARAM_NAMES, GearParams, load_toml

if TYPE_CHECKING:  # the model layer imports SymPy: only a command that reads a model loads it
    from ..model.spec import Model

_DEFAULTS = GearParams()


def finite_float(text: str) -> float:
    """argparse type: a finite real number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not finite; give a finite number")
    return value


def value_text(text: str) -> float | str:
    """argparse type: a finite number, or a value with its unit ("100 N*m", "6000 rpm").

    A number is returned as a float, a value with a unit as its text, converted once the model
    is known (:func:`gearsym.physical.scaling.parameter_range`).

    >>> value_text("0.5"), value_text("100 N*m")
    (0.5, '100 N*m')
    """
    try:
        value = float(text)
    except ValueError:
        if not any(c.isalpha() for c in text):
            raise argparse.ArgumentTypeError(f"{text!r} is not a number or a value with a unit") from None
        return text
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not finite; give a finite number")
    return value


def add_range_options(p: argparse.ArgumentParser, what: str, default: str | None = None,
                      ends: tuple[str, str] = ("first value", "last value")) -> None:
    """--param NAME --from A --to B: a parameter of the model and its range, or with a ``[gear]``
    section a physical input with values with their units (:mod:`gearsym.physical.scaling`)."""
    p.add_argument("--param", required=default is None, default=default, metavar="NAME",
                   help=f"{what}: any parameter of the model (paper: {', '.join(PARAM_NAMES)}"
                        + (f"; default {default}" if default else "") + "), or with a [gear] section a "
                        "physical input: input_torque (f_av), speed or mesh_frequency (omega)")
    p.add_argument("--from", dest="start", type=value_text, required=True, metavar="A",
                   help=f"{ends[0]} (of a physical input with its unit: \"100 N*m\", \"6000 rpm\", \"2.5 kHz\")")
    p.add_argument("--to", dest="stop", type=value_text, required=True, metavar="B", help=ends[1])


def add_units_option(p: argparse.ArgumentParser) -> None:
    """--units auto|physical|dimensionless (the units of the text and figures) and the physical
    inputs of a ``[gear]`` model, --input-torque, --speed, --mesh-frequency."""
    g = p.add_argument_group("physical units (a [gear] section in --config)")
    g.add_argument("--units", choices=("auto", "physical", "dimensionless"), default="auto",
                   help="units of the text and figures: physical needs a [gear] section in --config "
                        "(speed in rpm, mesh frequency in Hz, torque in N*m, deflection in µm, force "
                        "in N); auto (default): physical with a [gear] section. With one, --json "
                        "always adds a \"physical\" block beside the dimensionless keys")
    for name, what in (("input_torque", "pinion torque, e.g. \"150 N*m\" (sets f_av)"),
                       ("speed", "pinion speed, e.g. \"6000 rpm\" (sets omega)"),
                       ("mesh_frequency", "mesh frequency, e.g. \"2.5 kHz\" (sets omega; Hz counts cycles)")):
        g.add_argument(f"--{name.replace('_', '-')}", dest=name, type=value_text, default=None,
                       metavar="VALUE", help=f"{what}; default the [gear] section's")


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} must be >= 1")
    return value


def nonnegative_int(text: str) -> int:
    """argparse type: an integer >= 0."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"{value} must be >= 0")
    return value


def add_model_options(p: argparse.ArgumentParser) -> None:
    """--xi --k1 --omega --f-e --f-av --phi (paper defaults), --config and --json."""
    g = p.add_argument_group("model parameters (paper defaults)")
    for name in PARAM_NAMES:
        g.add_argument(
            f"--{name.replace('_', '-')}",
            dest=name,
            type=finite_float,
            default=getattr(_DEFAULTS, name),
            metavar=name.upper(),
            help=f"{name} (default {getattr(_DEFAULTS, name)})",
        )
    add_io_options(p)


#: The figure formats every ``--plot``-like option accepts (matplotlib writes all three).
FIGURE_EXTENSIONS = (".png", ".pdf", ".svg")


class OutputFile:
    """argparse type of a file-writing option: the name must end in one of ``extensions``.

    Checked when the options are parsed (before any work), for the command line and ``--config``
    alike; the contract test reads ``extensions`` to check that every writing option has one.

    >>> OutputFile((".png", ".svg"))("fig.SVG")
    'fig.SVG'
    """

    def __init__(self, extensions: tuple[str, ...]):
        self.extensions = tuple(extensions)

    def __call__(self, text: str) -> str:
        suffix = Path(text).suffix.lower()
        if suffix not in self.extensions:
            allowed = ", ".join(self.extensions[:-1]) + (" or " if len(self.extensions) > 1 else "") + self.extensions[-1]
            got = f"ends in {suffix!r}" if suffix else "has no extension"
            raise argparse.ArgumentTypeError(f"{text!r} {got}; give a file name ending in {allowed}")
        return text


def add_output_option(p: argparse.ArgumentParser, option: str, what: str,
                      extensions: tuple[str, ...] = FIGURE_EXTENSIONS) -> None:
    """A file-writing option (``--plot``, ``--out``, ...) whose extension is validated up front."""
    metavar = "FILE" + "|".join(extensions) if len(extensions) > 1 else "FILE" + extensions[0]
    p.add_argument(option, type=OutputFile(extensions), metavar=metavar.replace("|.", "|"),
                   help=f"{what} ({', '.join(e.lstrip('.') for e in extensions)})")


def add_state_options(p: argparse.ArgumentParser) -> None:
    """--u0 and --v0: the initial state (u, u') of a one-coordinate model, default (0, 0);
    --x0: the whole initial state of any model (2n numbers)."""
    p.add_argument("--u0", type=finite_float, default=0.0, help="initial u (default 0)")
    p.add_argument("--v0", type=finite_float, default=0.0, help="initial u' (default 0)")
    p.add_argument("--x0", type=finite_float, nargs="+", metavar="X",
                   help="initial state of a model with n coordinates: 2n numbers "
                        "(q_1 .. q_n, q_1' .. q_n') in the model's coordinate order "
                        "(default: at rest; for one coordinate the same as --u0 --v0)")


def state_vector(params, values, option: str = "--x0"):
    """2n numbers for the model's state, or an InputError naming the order.

    >>> state_vector(GearParams(), [0.5, 0.0])
    (0.5, 0.0)
    """
    from ..model.convert import as_model
    from ..numeric.engine.flow import state_names

    s = as_model(params).structure
    d = 2 * s.n
    if len(values) != d:
        raise InputError(f"{option} takes {d} numbers {state_names(s.coordinates)} for model "
                         f"{s.name!r}; got {len(values)}")
    return tuple(float(v) for v in values)


def initial_state(args: argparse.Namespace, params):
    """The initial state of the parsed state options: --x0 (2n numbers), else (--u0, --v0) for a
    one-coordinate model, else rest; --u0/--v0 with an n > 1 model is refused."""
    from ..model.convert import as_model

    n = as_model(params).structure.n
    x0 = getattr(args, "x0", None)
    if x0 is not None:
        if args.u0 != 0.0 or args.v0 != 0.0:
            raise InputError("give the initial state either as --x0 or as --u0/--v0, not both")
        return state_vector(params, x0)
    if n == 1:
        return (args.u0, args.v0)
    if args.u0 != 0.0 or args.v0 != 0.0:
        raise InputError(f"--u0/--v0 set the state of a one-coordinate model; this model has {n} "
                         f"coordinates: give --x0 with {2 * n} numbers")
    return (0.0,) * (2 * n)


def add_config_option(p: argparse.ArgumentParser) -> None:
    """--config FILE.toml: every option of the command may come from it (the command line wins)."""
    p.add_argument("--config", metavar="FILE.toml",
                   help="read options from a TOML file (any option of this command, required ones "
                        "included; the command line wins)")


def add_io_options(p: argparse.ArgumentParser) -> None:
    """--config FILE.toml and --json."""
    add_config_option(p)
    p.add_argument("--json", action="store_true", help="print the result as JSON on stdout")


def linspace_range(start: float, stop: float, num: int, what: str = "--from/--to"):
    """``num`` evenly spaced values from ``start`` to ``stop``, both ends included.

    An empty range (start == stop with num > 1) and a single value from two different ends
    (num == 1 would silently drop ``stop``) are InputErrors.

    >>> linspace_range(0.0, 1.0, 3).tolist()
    [0.0, 0.5, 1.0]
    """
    import numpy as np

    if num > 1 and start == stop:
        raise InputError(f"{what}: {start} to {stop} is an empty range; give two different ends")
    if num == 1 and start != stop:
        raise InputError(f"{what}: {start} to {stop} with a count of 1 would ignore the end {stop}; "
                         "give a count >= 2, or the same value for both ends")
    return np.linspace(start, stop, num)


def written(files: dict[str, str] | list[str]) -> str:
    """The one message format for written files: one ``wrote PATH`` line per file."""
    paths = files.values() if isinstance(files, dict) else files
    return "\n".join(f"wrote {p}" for p in paths)


def params_from(args: argparse.Namespace, **override: float) -> GearParams | Model:
    """The model of the parsed options: a GearParams for the paper's model, else a Model.

    A ``[model]`` table of ``--config`` that goes beyond the paper's shorthand (harmonics,
    asymmetric backlash, contact damping, the element form) gives a :class:`Model`; the model
    options given on the command line (``--f-av`` ...) change its values.
    """
    values = {n: getattr(args, n) for n in PARAM_NAMES if hasattr(args, n)}
    model = getattr(args, "model_spec", None)
    given = {k: getattr(args, k) for k in ("input_torque", "speed", "mesh_frequency")
             if getattr(args, k, None) is not None}
    if given:  # physical inputs of a [gear] model: their dimensionless values, under ``override``
        from ..physical.scaling import input_values, scaling_of

        override = {**input_values(scaling_of(args), given, values, model), **override}
    if model is None:
        return GearParams(**{**values, **override})
    changes = {}
    for n, v in values.items():
        if n in model.parameters:
            changes[n] = v
        elif v != getattr(_DEFAULTS, n):
            raise InputError(f"--{n.replace('_', '-')} is not a parameter of model "
                             f"{model.structure.name!r}; its parameters: {', '.join(model.parameters)}")
    return model.with_(**{**changes, **override})


def _model_table(path: str, data: dict[str, Any]) -> Model | None:
    """The model of a config's ``[model]`` table when it goes beyond the paper's shorthand.

    The paper's shorthand (only xi, k1, omega, f_e, f_av, phi as numbers) stays a set of option
    defaults (None is returned); anything else is parsed by :func:`gearsym.model.toml.model_from_table`.
    """
    if "model" not in data:
        return None
    table = data["model"]
    if not isinstance(table, dict):
        raise InputError(f"config {path!r}: model = {table!r} must be a table ([model] with its keys)")
    if set(table) <= set(PARAM_NAMES) and not any(isinstance(v, (list, dict)) for v in table.values()):
        return None
    from ..store import model_from_table  # the store's: no SymPy for a model seen before

    return model_from_table(table, where=f"config {path!r} [model]")


def mark_required(sub: argparse.ArgumentParser) -> None:
    """Let required options come from ``--config``: argparse no longer enforces them, and
    :func:`check_required` does after the file is merged."""
    req = []
    for a in sub._actions:
        if a.required and a.option_strings:
            a.required = False
            a.help = (a.help or "") + " (required)"
            req.append(a)
    sub._gearsym_required = req  # type: ignore[attr-defined]


def check_required(sub: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """argparse's "required" error, after the command line and ``--config`` are merged."""
    missing = [a for a in getattr(sub, "_gearsym_required", ()) if getattr(args, a.dest, None) is None]
    if missing:
        names = ", ".join("/".join(a.option_strings) for a in missing)
        sub.error(f"the following arguments are required: {names} (on the command line or in --config)")


def option_keys(sub: argparse.ArgumentParser) -> dict[str, argparse.Action]:
    """Every name a config key may use for the options of ``sub``: dest and option names, - or _."""
    keys: dict[str, argparse.Action] = {}
    for a in sub._actions:
        if a.dest in ("help", "config", "func", "_required") or not a.option_strings:
            continue
        for name in (a.dest, *(o.lstrip("-") for o in a.option_strings)):
            keys[name.replace("-", "_")] = a
    return keys


def did_you_mean(word: str, choices) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``choices`` (difflib), or an empty string."""
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _model_keys(data: dict[str, Any]) -> dict[str, Any]:
    """The ``[model]`` table of a config file: the model parameters (GearParams fields)."""
    model = data.get("model", {})
    if not isinstance(model, dict):
        raise InputError(f"config key 'model' must be a table [model], got {model!r}")
    return dict(model)


def _config_values(data: dict[str, Any], command: str, path: str,
                   commands: set[str]) -> tuple[dict[str, Any], dict[str, Any]]:
    """(model keys, option keys) of a config file for ``command``: top level, [run], [command].

    Tables named after another of ``commands`` are skipped (one file may serve several).
    """
    model = _model_keys(data)
    opts: dict[str, Any] = {}
    for key, value in data.items():
        if key == "model":
            continue
        if isinstance(value, dict):
            if key in ("run", command):
                opts.update(value)
            elif key not in commands:
                raise InputError(f"config {path!r}: unknown table [{key}]{did_you_mean(key, [*commands, 'run', 'model'])}; "
                                 f"allowed tables: [model], [run], [{command}] (tables of other commands are skipped)")
        else:
            opts[key] = value
    return model, opts


def _convert(action: argparse.Action, key: str, value: Any, path: str) -> Any:
    """A config value converted and checked as the option's own parser would."""
    where = f"config {path!r}: {key} = {value!r}"
    if action.nargs == 0:  # a flag
        if not isinstance(value, bool):
            raise InputError(f"{where}; give true or false")
        return value
    if isinstance(action.nargs, int) or action.nargs in ("+", "*"):
        items = value if isinstance(value, list) else [value]
        if isinstance(action.nargs, int) and len(items) != action.nargs:
            raise InputError(f"{where}; give a list of {action.nargs} values")
    elif isinstance(value, (list, dict)):
        raise InputError(f"{where}; give one value")
    else:
        items = [value]
    out = []
    for v in items:
        if isinstance(v, bool) or isinstance(v, (list, dict)):
            raise InputError(f"{where}; {v!r} is not a valid value")
        if action.type is not None:
            try:
                v = action.type(str(v))
            except (argparse.ArgumentTypeError, ValueError) as exc:
                raise InputError(f"{where}: {exc}") from None
        if action.choices is not None and v not in action.choices:
            raise InputError(f"{where}; allowed: {', '.join(map(str, action.choices))}")
        out.append(v)
    return out if (isinstance(action.nargs, int) or action.nargs in ("+", "*")) else out[0]


def apply_config(
    parser: argparse.ArgumentParser, argv: list[str], args: argparse.Namespace
) -> argparse.Namespace:
    """Merge ``--config`` values under the command line: the file sets defaults, options win.

    Then check the required options (which may come from either).
    """
    from ..fileio import forget_written

    forget_written()  # the command starts here: what it writes is what a Ctrl-C says it kept
    sub = _subparser(parser, args.command)
    path = getattr(args, "config", None)
    if path:
        commands = set(_subparser(parser, None).choices)
        gear_spec = None
        data = load_toml(path)
        model_spec = _model_table(path, data)
        if "gear" in data:  # physical data (gearsym/model/units.py) give the model when [model] does not
            from ..physical.units import gear_from_table

            gear_spec = gear_from_table(data.pop("gear"), where=f"config {path!r} [gear]")
            model_spec = gear_spec.model if model_spec is None else model_spec
        if model_spec is not None:  # its paper-named values become the model options' defaults
            data = {**data, "model": {n: model_spec.value(n) for n in PARAM_NAMES
                                      if n in model_spec.parameters}}
        model, opts = _config_values(data, args.command, path, commands)
        keys = option_keys(sub)
        model_names = set(PARAM_NAMES)
        defaults: dict[str, Any] = {}
        for key, value in [*model.items(), *opts.items()]:
            name = key.replace("-", "_")
            if name not in keys:
                if key in model and name in model_names:
                    continue  # a [model] table is skipped by commands without model options
                allowed = sorted({o.lstrip("-").replace("-", "_") for a in set(keys.values()) for o in a.option_strings})
                raise InputError(f"config {path!r}: unknown key {key!r}{did_you_mean(name, allowed)}; "
                                 f"allowed keys: {', '.join(allowed)}")
            action = keys[name]
            defaults[action.dest] = _convert(action, key, value, path)
        sub.set_defaults(**defaults)
        args = parser.parse_args(argv)
        args.model_spec = model_spec
        args.gear_spec = gear_spec
    check_required(sub, args)
    return args


def _subparser(parser: argparse.ArgumentParser, command: str | None):
    """The sub-parser of ``command`` (or, with None, the sub-parsers action itself)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action if command is None else action.choices[command]
    raise InputError(f"unknown command {command!r}")  # pragma: no cover


def emit(result: dict[str, Any], as_json: bool, text: str | None = None) -> None:
    """Print a result: JSON (sorted keys, stable floats) or a human-readable text."""
    if as_json or text is None:
        sys.stdout.write(json.dumps(result, indent=2, sort_keys=False, allow_nan=False) + "\n")
    else:
        sys.stdout.write(text.rstrip("\n") + "\n")


def interrupted_message() -> str:
    """What a Ctrl-C (exit 130) says: the finished files this command wrote, or that it wrote none.

    Chunks of a sweep (in an ``<out>.chunks/`` folder) come with the way to finish the run.

    >>> from ..fileio import forget_written
    >>> forget_written(); interrupted_message()
    'interrupted; nothing was written'
    """
    from ..fileio import written_files

    files = written_files()
    if not files:
        return "interrupted; nothing was written"
    folders = sorted({str(f.parent) for f in files})
    text = (f"interrupted; finished work is kept on disk: {len(files)} file"
            f"{'s' if len(files) > 1 else ''} written, the last {str(files[-1])!r}")
    chunks = [d for d in folders if d.endswith(".chunks")]
    if chunks:
        text += f" (sweep chunks in {chunks[-1]!r}; rerun the command with --resume to finish it)"
    return text


def add_force_option(p: argparse.ArgumentParser, results: bool = True, figures: bool = True,
                     resume: bool = False) -> None:
    """--force: the one way to replace an output gearsym did not write (see :func:`guard_output`)
    or an existing figure (:func:`gearsym.fileio.guard_new_file`).

    The help names what the command writes: ``results`` (files gearsym recognises as its own),
    ``figures`` (which it cannot recognise, so an existing one always needs --force) and, for a
    command with ``--resume``, what --force does there.
    """
    what = []
    if results:
        what.append("output files that gearsym did not write (its own results of the same kind "
                    "are replaced without it)")
    if figures:
        what.append("existing figure files (gearsym cannot tell its own figures from yours)")
    text = "replace " + " and ".join(what)
    if resume:
        text += "; with --resume, start afresh when there is nothing to resume"
    p.add_argument("--force", action="store_true", help=text)


def guard_output(path: str | os.PathLike[str], kind: str, force: bool, what: str = "--out",
                 ours: bool | None = None) -> Path:
    """The never-clobber rule for a command's output (InputError naming the file, exit 2).

    ``kind`` "sweep"/"map2d": the result .npz and its .json/.csv sidecars
    (:func:`gearsym.numeric.sweeps.storage.guard_result`); any other kind ("report", "derivation",
    "benchmarks"): the one file (:func:`gearsym.fileio.guard_output`).  ``force`` allows it.
    """
    if kind in ("sweep", "map2d"):
        from ..numeric.sweeps.storage import guard_result

        return guard_result(path, kind, force, what)[0]
    from ..fileio import guard_output as guard_file

    return guard_file(path, kind, force, what, ours)


def guard_resume(out: Path, chunks: Path, resume: bool, force: bool) -> None:
    """``--resume`` with nothing to resume: say so; start afresh only if ``out`` is new or ``force``.

    Nothing to resume means no chunk file in ``chunks`` (the run's ``<out>.chunks/``).
    """
    if not resume:
        return
    if chunks.is_dir() and any(f.name.startswith("chunk-") for f in chunks.iterdir()):
        from ..fileio import remove_stale_temps
        from ..numeric.sweeps.storage import result_paths

        for f in result_paths(out):  # temporary files of a final save that was killed
            remove_stale_temps(f)
        return
    if out.exists() and not force:
        raise InputError(f"--resume: nothing to resume for {str(out)!r} (no chunks in "
                         f"{str(chunks)!r}) and {str(out)!r} exists; give --force to recompute "
                         "and replace it")
    sys.stderr.write(f"gearsym: --resume: nothing to resume in {str(chunks)!r}; starting afresh\n")
