"""Options shared by the commands: the model parameters, ``--config``, ``--json``, output paths.

A ``--config FILE.toml`` holds the same names as the options (``f_av`` or ``f-av``); options given
on the command line override it.  Unknown keys are an error naming the key and the allowed ones.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..model.spec import Model
from ..model.toml import model_from_table
from ..params import PARAM_NAMES, GearParams, load_toml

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


def add_state_options(p: argparse.ArgumentParser) -> None:
    """--u0 and --v0: the initial state (u, u'), default (0, 0)."""
    p.add_argument("--u0", type=finite_float, default=0.0, help="initial u (default 0)")
    p.add_argument("--v0", type=finite_float, default=0.0, help="initial u' (default 0)")


def add_io_options(p: argparse.ArgumentParser) -> None:
    """--config FILE.toml and --json."""
    p.add_argument("--config", metavar="FILE.toml", help="read options from a TOML file")
    p.add_argument("--json", action="store_true", help="print the result as JSON on stdout")


def params_from(args: argparse.Namespace, **override: float) -> GearParams | Model:
    """The model of the parsed options: a GearParams for the paper's model, else a Model.

    A ``[model]`` table of ``--config`` that goes beyond the paper's shorthand (harmonics,
    asymmetric backlash, contact damping, the element form) gives a :class:`Model`; the model
    options given on the command line (``--f-av`` ...) change its values.
    """
    values = {n: getattr(args, n) for n in PARAM_NAMES if hasattr(args, n)}
    model = getattr(args, "model_spec", None)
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
    return model_from_table(table, where=f"config {path!r} [model]")


def apply_config(
    parser: argparse.ArgumentParser, argv: list[str], args: argparse.Namespace
) -> argparse.Namespace:
    """Merge ``--config`` values under the command line: the file sets defaults, options win."""
    path = getattr(args, "config", None)
    if not path:
        return args
    data = load_toml(path)
    model = _model_table(path, data)
    gear = None
    if "gear" in data:  # physical data (gearsym/model/units.py) give the model when [model] does not
        from ..model.units import gear_from_table

        gear = gear_from_table(data.pop("gear"), where=f"config {path!r} [gear]")
        model = gear.model if model is None else model
    sub = _subparser(parser, args.command)
    allowed = {a.dest: a for a in sub._actions if a.dest not in ("help", "config")}
    defaults: dict[str, Any] = {}
    if model is not None:
        data = {k: v for k, v in data.items() if k != "model"}
        defaults.update({n: model.value(n) for n in PARAM_NAMES
                         if n in model.parameters and n in allowed})
    for key, value in _flatten(data).items():
        dest = key.replace("-", "_")
        if dest not in allowed:
            names = ", ".join(sorted(k for k in allowed if k not in ("func", "command")))
            raise InputError(f"config {path!r}: unknown key {key!r}; allowed keys: {names}")
        action = allowed[dest]
        if action.type is not None and not isinstance(value, list | bool):
            try:
                value = action.type(str(value))
            except (argparse.ArgumentTypeError, ValueError) as exc:
                raise InputError(f"config {path!r}: {key} = {value!r}: {exc}") from None
        if action.choices is not None and value not in action.choices:
            raise InputError(f"config {path!r}: {key} = {value!r}; allowed: {list(action.choices)}")
        defaults[dest] = value
    sub.set_defaults(**defaults)
    out = parser.parse_args(argv)
    out.model_spec = model
    out.gear_spec = gear
    return out


def _flatten(data: dict[str, Any]) -> dict[str, Any]:
    """Accept either flat keys or one ``[model]``/``[command]`` table level."""
    out: dict[str, Any] = {}
    for key, value in data.items():
        if isinstance(value, dict):
            out.update(value)
        else:
            out[key] = value
    return out


def _subparser(parser: argparse.ArgumentParser, command: str) -> argparse.ArgumentParser:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices[command]
    raise InputError(f"unknown command {command!r}")  # pragma: no cover


def emit(result: dict[str, Any], as_json: bool, text: str | None = None) -> None:
    """Print a result: JSON (sorted keys, stable floats) or a human-readable text."""
    if as_json or text is None:
        sys.stdout.write(json.dumps(result, indent=2, sort_keys=False, allow_nan=False) + "\n")
    else:
        sys.stdout.write(text.rstrip("\n") + "\n")


def check_writable(path: str | os.PathLike[str], what: str = "output") -> Path:
    """Fail early (InputError) when ``path`` cannot be written; returns it as a Path."""
    p = Path(path)
    parent = p.parent if p.parent != Path("") else Path(".")
    if p.exists() and p.is_dir():
        raise InputError(f"{what} {str(p)!r} is a directory; give a file name")
    if not parent.exists():
        raise InputError(f"{what} folder {str(parent)!r} does not exist; create it first")
    if not os.access(parent, os.W_OK):
        raise InputError(f"{what} folder {str(parent)!r} is not writable")
    return p


def check_writable_dir(path: str | os.PathLike[str], what: str = "output folder") -> Path:
    """Create ``path`` if needed and fail (InputError) when it cannot be written."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InputError(f"{what} {str(p)!r} exists and is not a folder")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{what} {str(p)!r} cannot be created: {exc.strerror}") from None
    if not os.access(p, os.W_OK):
        raise InputError(f"{what} {str(p)!r} is not writable")
    return p
