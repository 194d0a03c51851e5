"""Command-line interface: ``gearsym <command> [options]``.

Each command lives in its own module of this package and exposes ``register(subparsers)``, which
adds a sub-parser whose ``func(args)`` returns an exit status.  The CLI is thin: it parses, calls
library functions and prints.  Any :class:`~gearsym.errors.InputError` becomes one line on
stderr and exit status 2, with no traceback and no partial output.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from ..errors import InputError, NumericalFault

#: Command modules, in the order ``gearsym --help`` lists them.
COMMAND_MODULES = (
    "derive",
    "verify",
    "simulate",
    "orbit",
    "lyapunov",
    "bifurcation",
    "map2d",
    "continue_",
    "attractors",
    "grazing",
    "response",
    "regimes",
    "reproduce",
    "bench",
)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (``gearsym <cmd>: error: ...``) and exit status 2."""

    def error(self, message: str) -> None:  # noqa: D401 - argparse hook
        sys.stderr.write(f"{self.prog}: error: {message} (see '{self.prog} --help')\n")
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every available command registered."""
    from .. import __version__

    parser = _Parser(
        prog="gearsym",
        description="Derive, verify and rerun the nonsmooth gear-pair model of He et al. (2018): "
        "u'' + 2 xi u' + (1 + k1 cos wt) f(u) = f_av + f_e w^2 cos(wt + phi).",
        epilog="Run 'gearsym COMMAND --help' for a command's options.",
    )
    parser.add_argument("--version", action="version", version=f"gearsym {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMAND_MODULES:
        try:
            mod = importlib.import_module(f".{name}", __name__)
        except ModuleNotFoundError as exc:  # a command not yet written is simply absent
            if exc.name == f"{__name__}.{name}":
                continue
            raise
        mod.register(sub)
    return parser


_ARGV: list[str] = []


def current_argv() -> str:
    """The command line of the running command, as a shell-quoted string ``gearsym ...``."""
    import shlex

    return shlex.join(["gearsym", *_ARGV])


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``gearsym`` console script; returns the exit status."""
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    _ARGV[:] = argv
    try:
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            parser.print_help(sys.stderr)
            return 2
        from .common import apply_config

        args = apply_config(parser, argv, args)
        return int(args.func(args) or 0)
    except InputError as exc:
        sys.stderr.write(f"gearsym: error: {exc}\n")
        return 2
    except NumericalFault as exc:
        sys.stderr.write(f"gearsym: numerical fault: {exc}\n")
        return 3
    except KeyboardInterrupt:
        sys.stderr.write("gearsym: interrupted; finished work is kept on disk\n")
        return 130


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
