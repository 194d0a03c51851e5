"""gearsym's cache directory: everything gearsym writes at run time that is not a user's output.

Nothing gearsym writes while it runs goes inside the installed package.  numba's ``cache=True``
would otherwise write its ``*.nbi`` / ``*.nbc`` files beside the installed source
(``site-packages/gearsym/numeric/engine/__pycache__``); pip's uninstall does not know those files,
and a later ``pip install -e`` into the same environment leaves them behind as a directory
``site-packages/gearsym`` that Python then imports as a namespace package (every command fails
with ``cannot import name '__version__' from 'gearsym' (unknown location)``).

The directory is, in this order:

1. ``$GEARSYM_CACHE_DIR`` when it is set and not empty;
2. the user's cache directory of the platform (``platformdirs.user_cache_dir("gearsym")``:
   ``$XDG_CACHE_HOME/gearsym`` or ``~/.cache/gearsym`` on Linux, ``~/Library/Caches/gearsym`` on
   macOS, ``%LOCALAPPDATA%\\gearsym\\Cache`` on Windows).

It is created user-only (mode 0700).  Its parts:

* ``numba/`` -- numba's compiled kernels (numba's own index and files; an explicit
  ``$NUMBA_CACHE_DIR`` of the user's wins over it);
* ``models/`` -- compiled models (:mod:`gearsym.store`: generated source, tables and the
  structure-level results of a model, JSON with a checksum, user-only files), so that a command
  on a model derived before needs no SymPy.

Example::

    >>> import os, tempfile
    >>> from gearsym.cache import cache_dir
    >>> d = tempfile.mkdtemp()
    >>> os.environ["GEARSYM_CACHE_DIR"] = d
    >>> str(cache_dir()) == d
    True
    >>> del os.environ["GEARSYM_CACHE_DIR"]
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

ENV_VAR = "GEARSYM_CACHE_DIR"
NUMBA_SUBDIR = "numba"
MODELS_SUBDIR = "models"
#: gearsym's parts of the cache directory (``gearsym cache clear`` removes these and nothing else).
PARTS = (MODELS_SUBDIR, NUMBA_SUBDIR)


def cache_dir(create: bool = True) -> Path:
    """The cache directory (see the module docstring), created user-only when ``create``."""
    override = os.environ.get(ENV_VAR, "")
    if override:
        path = Path(override).expanduser()
    else:
        import platformdirs

        path = Path(platformdirs.user_cache_dir("gearsym", appauthor=False))
    if create:
        path.mkdir(mode=0o700, parents=True, exist_ok=True)
    return path


def numba_cache_dir(create: bool = True) -> Path:
    """Where numba keeps gearsym's compiled kernels: ``$NUMBA_CACHE_DIR`` if the user set one,
    else ``cache_dir() / "numba"``."""
    explicit = os.environ.get("NUMBA_CACHE_DIR", "")
    path = Path(explicit).expanduser() if explicit else cache_dir(create) / NUMBA_SUBDIR
    if create:
        path.mkdir(mode=0o700, parents=True, exist_ok=True)
    return path


def models_dir(create: bool = True) -> Path:
    """Where the compiled models are stored: ``cache_dir() / "models"``, user-only (0700)."""
    path = cache_dir(create) / MODELS_SUBDIR
    if create:
        path.mkdir(mode=0o700, parents=True, exist_ok=True)
    return path


def configure_numba() -> None:
    """Point numba's on-disk cache at :func:`numba_cache_dir` before any kernel is decorated.

    Called by the kernel modules before their first ``@njit(cache=True)``.  numba reads
    ``NUMBA_CACHE_DIR`` when it is imported and ``numba.core.config.CACHE_DIR`` when a cached
    function is decorated, so both are set: the environment variable for worker processes that
    import numba afresh, the config value for a numba this process imported already.
    """
    path = str(numba_cache_dir())
    os.environ["NUMBA_CACHE_DIR"] = path
    from numba.core import config

    config.CACHE_DIR = path


def numba_cache_filled(source: str | os.PathLike[str]) -> bool:
    """Whether numba's cache holds compiled kernels of the module ``source`` newer than it.

    numba names its index files ``<module>.<function>-<line>.pyXY.nbi``; an index older than the
    source is stale (numba compiles again).  A heuristic for the first-run message only: numba
    itself decides what it loads.
    """
    src = Path(source)
    root = numba_cache_dir(create=False)
    if not root.is_dir():
        return False
    mtime = src.stat().st_mtime
    return any(p.stat().st_mtime >= mtime for p in root.rglob(f"{src.stem}.*.nbi"))


_ANNOUNCED: set[str] = set()


def announce(line: str) -> None:
    """Say on stderr, once per process, what a first run is doing -- when stderr is a terminal.

    A first run's derivation and compilation take tens of seconds; a user waiting at a terminal
    is told why.  Never on stdout (``--json`` output stays clean) and never into a pipe or a
    file, where the one-line error of bad input must stay the only line.
    """
    if line in _ANNOUNCED:
        return
    _ANNOUNCED.add(line)
    try:
        tty = sys.stderr.isatty()
    except (AttributeError, ValueError):
        tty = False
    if tty:
        sys.stderr.write(line + "\n")
        sys.stderr.flush()


_NUMBA_CHECKED: set[str] = set()


def announce_numba(source: str | os.PathLike[str]) -> None:
    """:func:`announce` numba's first compilation when its cache holds nothing of ``source``:
    looked up once per source and process (the kernels compile, if at all, on their first call;
    the look-up walks the cache directory, ~1 ms, which every later call would pay again)."""
    key = str(source)
    if key in _NUMBA_CHECKED:
        return
    _NUMBA_CHECKED.add(key)
    if not numba_cache_filled(source):
        announce("compiling the numba kernels (first run, ~30 s)...")


def describe() -> dict[str, object]:
    """The cache's location and size, for ``gearsym cache info``."""
    root = cache_dir(create=False)
    parts = {}
    for name in PARTS:
        sub = root / name
        files = [p for p in sub.rglob("*") if p.is_file()] if sub.is_dir() else []
        parts[name] = {"files": len(files), "bytes": sum(p.stat().st_size for p in files)}
    return {"path": str(root), "exists": root.is_dir(), "parts": parts}


def clear() -> int:
    """Remove every file gearsym keeps in its cache directory; returns how many were removed.

    Only gearsym's own parts are removed (the directory may be one the user chose with
    ``$GEARSYM_CACHE_DIR``; files there that gearsym did not write stay).
    """
    import shutil

    root = cache_dir(create=False)
    removed = 0
    for name in PARTS:
        sub = root / name
        if sub.is_dir():
            removed += sum(1 for p in sub.rglob("*") if p.is_file())
            shutil.rmtree(sub)
    return removed
