"""``gearsym cache info|clear``: show or clear gearsym's cache directory (compiled models, numba kernels).

The directory is ``$GEARSYM_CACHE_DIR`` when set, else the platform's user cache directory
(:mod:`gearsym.cache`).  ``info`` prints its path and, per part (``models/``, ``numba/``), the
number of files and their size; ``clear`` removes gearsym's parts and nothing else of the
directory (it may be one the user chose).  Example::

    $ gearsym cache info --json
    {"path": "/home/me/.cache/gearsym", "exists": true, "parts": {"models": {"files": 2, ...}}}
"""

from __future__ import annotations

import argparse
import sys

from .common import add_io_options, emit


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``cache`` sub-command (``info``, ``clear``)."""
    p = sub.add_parser("cache", help="show or clear gearsym's cache directory (compiled models, numba kernels)")
    p.add_argument("action", choices=("info", "clear"), nargs="?", default="info",
                   help="info (default): path, entries and sizes; clear: remove gearsym's parts of it")
    add_io_options(p)
    p.set_defaults(func=run)


def _size(n: int) -> str:
    for unit in ("B", "KiB", "MiB", "GiB"):
        if n < 1024 or unit == "GiB":
            return f"{n} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    return f"{n} B"  # pragma: no cover


def run(args: argparse.Namespace) -> int:
    """Print the cache's description, or clear it; returns the exit status."""
    from .. import cache

    if args.action == "clear":
        removed = cache.clear()
        info = cache.describe()
        info["removed_files"] = removed
        emit(info, args.json, f"removed {removed} files from {info['path']}")
        return 0
    info = cache.describe()
    lines = [f"cache directory {info['path']}" + ("" if info["exists"] else " (not created yet)")]
    for name, part in info["parts"].items():
        lines.append(f"  {name + '/':<8} {part['files']:>6} files  {_size(part['bytes']):>10}")
    emit(info, args.json, "\n".join(lines))
    sys.stdout.flush()
    return 0
