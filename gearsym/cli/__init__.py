"""Command-line interface: ``gearsym <command> [options]``.

Each command lives in its own module of this package and exposes ``register(subparsers)``, which
adds a sub-parser whose ``func(args)`` returns an exit status.  The CLI is thin: it parses, calls
library functions and prints.  Any :class:`~gearsym.errors.InputError` becomes one line on
stderr and exit status 2, with no traceback and no partial output.

The contract every command follows (docs/command-line.md "The command-line contract"; checked by
``tests/cli/test_contract.py``) is :data:`CONTRACT`, printed as the epilog of ``gearsym --help``.
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys

from ..errors import EXIT_STOPPED, InputError, NumericalFault, OutputError, Stopped

#: The commands, in the order ``gearsym --help`` lists them: (name, module of this package, the
#: one-line summary the top-level help shows).  The top-level parser is built from this table
#: alone, so ``gearsym --help`` imports no command module (none of numpy, SciPy, numba, SymPy);
#: a command's module is imported, and its parser built, only when that command runs.
#: ``tests/cli/test_lazy.py`` checks each summary against the ``help=`` its module registers.
COMMANDS = (
    ("derive", "derive", "write the symbolic derivation to DIR/gear_pair.tex (another model: "
                         "DIR/NAME.tex) and compile the PDF"),
    ("verify", "verify", "run every symbolic and numeric check; exit 1 if any fails"),
    ("simulate", "simulate", "integrate one trajectory (exact switching)"),
    ("orbit", "orbit", "find a period-n orbit and its Floquet multipliers"),
    ("lyapunov", "lyapunov", "Lyapunov spectrum by QR of the tangent dynamics"),
    ("bifurcation", "bifurcation", "bifurcation diagram: batched sweep of one parameter"),
    ("map2d", "map2d", "2-D map of the largest Lyapunov exponent and the period"),
    ("continue", "continue_", "continue a periodic orbit in a parameter; locate PD, fold, grazing"),
    ("curve", "curve", "two-parameter curve of period-doubling, fold, Neimark-Sacker or grazing points"),
    ("attractors", "attractors", "find coexisting attractors and their basins (multi-start)"),
    ("grazing", "grazing", "grazing trajectories of Section 3.3 and grazing periodic orbits"),
    ("response", "response", "frequency response: DTE, mesh force, dynamic factor; jumps, folds, grazing"),
    ("regimes", "regimes", "design chart: motion class, period, lambda1; continued boundaries"),
    ("reproduce", "reproduce", "regenerate the paper's figures and REPORT.md"),
    ("bench", "bench", "benchmarks: SciPy baseline, sweeps, Lyapunov, 2-D map, accuracy"),
    ("cache", "cache", "show or clear gearsym's cache directory (compiled models, numba kernels)"),
)

#: Command modules, in the order ``gearsym --help`` lists them.
COMMAND_MODULES = tuple(module for _, module, _ in COMMANDS)

#: The command-line contract and the exit statuses (the epilog of ``gearsym --help``).
CONTRACT = """\
every command takes --config FILE.toml (any of its options, required ones included; the
command line wins) and --json when it prints a result; files are written only where --out,
--plot (png, pdf or svg; checked before any work) or a similar option says, each reported as
'wrote PATH'.

exit status:
  0  success
  1  a check failed (verify, bench), LaTeX failed (derive), or an output could not be
     written (disk full, file-size limit); no partial file is left
  2  bad input: one line on stderr naming the value and what is allowed; nothing written
  3  numerical fault: no trustworthy result (unbounded growth, shooting did not converge,
     continuation stopped); the partial result is printed
  130  interrupted (Ctrl-C): the files finished before it are kept and named (a sweep's
       chunks: --resume finishes it), none is left half-written
  143  stopped by SIGTERM after writing the chunk being computed (--resume finishes it)

Run 'gearsym COMMAND --help' for a command's options."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (``gearsym <cmd>: error: ...``), "did you mean" and exit 2."""

    def error(self, message: str) -> None:  # noqa: D401 - argparse hook
        m = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
        if m:
            from .common import did_you_mean

            message += did_you_mean(m.group(1), re.findall(r"'([^']*)'", m.group(2)))
        sys.stderr.write(f"{self.prog}: error: {message} (see '{self.prog} --help')\n")
        raise SystemExit(2)

    def unrecognized(self, extras: list[str]) -> None:
        """Reject unknown arguments, suggesting the closest option of this (sub)command."""
        from .common import did_you_mean

        opts = [o for a in self._actions for o in a.option_strings]
        hints = []
        for e in extras:
            if e.startswith("-"):
                name = e.split("=", 1)[0]
                hint = did_you_mean(name.replace("_", "-"), opts) or did_you_mean(name, opts)
                if hint:
                    hints.append(hint.strip(" ()").replace("did you mean ", f"{name}: did you mean "))
        self.error(f"unrecognized arguments: {' '.join(extras)}" + ("; " + "; ".join(hints) if hints else ""))


def _description(doc: str | None) -> str | None:
    """A sub-command's description line from its module docstring, without the reST markup."""
    if not doc:
        return None
    line = doc.strip().split("\n\n")[0].replace("\n", " ")
    line = re.sub(r"^``[^`]*``:\s*", "", line)
    line = re.sub(r"``([^`]*)``", r"\1", line)
    line = re.sub(r":\w+:`~?([^`]*)`", r"\1", line)
    return line[:1].upper() + line[1:]


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The top-level parser with every command registered (docs, tests, the CLI reference).

    With ``command`` (the name of the command being run) only that command's module is imported
    and its parser built; every other command is a placeholder carrying its summary from
    :data:`COMMANDS`, which is all ``gearsym --help`` and a "did you mean" need.
    """
    from .. import __version__

    parser = _Parser(
        prog="gearsym",
        description="Derive, verify and rerun the nonsmooth gear-pair model of He et al. (2018): "
        "u'' + 2 xi u' + (1 + k1 cos wt) f(u) = f_av + f_e w^2 cos(wt + phi).",
        epilog=CONTRACT,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"gearsym {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, module, summary in COMMANDS:
        if command is not None and name != command:
            sub.add_parser(name, help=summary, add_help=False)
            continue
        mod = importlib.import_module(f".{module}", __name__)
        before = set(sub.choices)
        mod.register(sub)
        from .common import mark_required

        for cmd in set(sub.choices) - before:
            cp = sub.choices[cmd]
            if cp.description is None:
                cp.description = _description(mod.__doc__)
            mark_required(cp)
    return parser


def _command_of(argv: list[str]) -> str | None:
    """The command named on a command line (its first word not an option), if it is one."""
    names = {name for name, _, _ in COMMANDS}
    for word in argv:
        if word == "--":
            return None
        if not word.startswith("-"):
            return word if word in names else None
    return None


_ARGV: list[str] = []


def current_argv() -> str:
    """The command line of the running command, as a shell-quoted string ``gearsym ...``."""
    import shlex

    return shlex.join(["gearsym", *_ARGV])


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``gearsym`` console script; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(_command_of(argv) or "")
    _ARGV[:] = argv
    _ignore_sigxfsz()
    command = None
    try:
        args, extras = parser.parse_known_args(argv)
        command = getattr(args, "command", None)
        from .common import _subparser, apply_config

        if extras:
            (_subparser(parser, command) if command else parser).unrecognized(extras)
        if not getattr(args, "func", None):
            parser.print_help(sys.stderr)
            return 2
        args = apply_config(parser, argv, args)
        return int(args.func(args) or 0)
    except InputError as exc:
        where = f"gearsym {command}" if command else "gearsym"
        sys.stderr.write(f"{where}: error: {exc} (see '{where} --help')\n")
        return 2
    except NumericalFault as exc:
        sys.stderr.write(f"gearsym: numerical fault: {exc}\n")
        return 3
    except OutputError as exc:
        sys.stderr.write(f"gearsym: error: {exc}\n")
        return 1
    except Stopped as exc:
        sys.stderr.write(f"gearsym: {exc}\n")
        return EXIT_STOPPED
    except KeyboardInterrupt:
        from .common import interrupted_message

        sys.stderr.write(f"gearsym: {interrupted_message()}\n")
        return 130


def _ignore_sigxfsz() -> None:
    """A file-size limit (RLIMIT_FSIZE) then fails the write (EFBIG, a one-line error) instead of
    killing the process with SIGXFSZ mid-run."""
    import signal
    import threading

    if hasattr(signal, "SIGXFSZ") and threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
