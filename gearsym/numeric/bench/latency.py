"""Start-up latency of the CLI: the latency section of ``gearsym bench`` (issue 21, item 4).

Each row is one command line run as a fresh interpreter (``python -m gearsym ...``, the gearsym of
this process), timed by wall clock, best of ``repeats``, in three states of the caches:

* *warm*: both caches filled (the store of compiled models, :mod:`gearsym.store`, and
  numba's compiled kernels) -- what every run after the first costs;
* *cold*: an empty gearsym cache with a warm numba cache (a new model: the SymPy derivation);
* *first run*: both empty, as after an install (numba compiles, SymPy derives); measured once
  per row (it costs tens of seconds).

The caches are temporary directories (``GEARSYM_CACHE_DIR``, ``NUMBA_CACHE_DIR``): the user's
are neither read nor changed.  The yardstick is the import of the numeric stack,
``python -c "import numpy, scipy.integrate, scipy.optimize, numba"``, measured in the same run;
each time is also given as its ratio to it, beside the row's target ratio (warm).

Example (structure only; the times are the machine's)::

    >>> r = run_latency(repeats=1, rows=("gearsym --help",), first_run=False)  # doctest: +SKIP
    >>> sorted(r["rows"][0])                                                      # doctest: +SKIP
    ['cold', 'cold_ratio', 'command', 'first_run', 'first_run_ratio', 'target_ratio', 'warm', 'warm_ratio']
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: The gearsym package directory (its parent goes first on the timed runs' path).
_PACKAGE = Path(__file__).resolve().parents[2]

#: The numeric stack whose import is the yardstick.
STACK_IMPORT = "import numpy, scipy.integrate, scipy.optimize, numba"
#: The bearing-clearance example (n = 3) of the third row.
BEARING_FILE = _PACKAGE / "examples" / "bearing_clearance.toml"
#: (row name, arguments of ``gearsym``, target warm ratio to the stack import).
ROWS = (
    ("gearsym --help", ("--help",), 0.5),
    ("gearsym orbit --f-av 0.1", ("orbit", "--f-av", "0.1"), 2.0),
    ("gearsym orbit --config gearsym/examples/bearing_clearance.toml",
     ("orbit", "--config", str(BEARING_FILE)), 2.5),
)


def _env(gearsym_cache: str, numba_cache: str) -> dict[str, str]:
    """The environment of a timed run: this gearsym's source first on the path, the caches."""
    src = str(_PACKAGE.parent)
    path = os.environ.get("PYTHONPATH", "")
    return {**os.environ, "PYTHONPATH": src + (os.pathsep + path if path else ""),
            "GEARSYM_CACHE_DIR": gearsym_cache, "NUMBA_CACHE_DIR": numba_cache}


def _time(argv: list[str], env: dict[str, str]) -> float:
    """Wall seconds of one fresh interpreter running ``argv`` (output discarded)."""
    t0 = time.perf_counter()
    out = subprocess.run(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                         timeout=1800)
    seconds = time.perf_counter() - t0
    if out.returncode not in (0, 3):  # 3: an orbit that did not converge still timed its start
        raise RuntimeError(f"{' '.join(argv)} exited {out.returncode}: {out.stderr.decode()[-500:]}")
    return seconds


def run_latency(repeats: int = 3, rows: tuple[str, ...] | None = None, first_run: bool = True,
                progress: bool = False) -> dict:
    """Measure the latency rows (module docstring); ``rows`` selects some by name.

    Returns ``{"stack_import": s, "repeats": n, "rows": [{"command", "warm", "cold",
    "first_run", "warm_ratio", "cold_ratio", "first_run_ratio", "target_ratio"}, ...]}``
    (``first_run`` None when not measured).
    """
    chosen = [r for r in ROWS if rows is None or r[0] in rows]
    py = sys.executable
    with tempfile.TemporaryDirectory(prefix="gearsym-latency-") as work:
        def fresh(tag: str) -> str:
            return tempfile.mkdtemp(prefix=tag, dir=work)

        if progress:
            sys.stderr.write("latency: the numeric-stack import\n")
        stack = min(_time([py, "-c", STACK_IMPORT], _env(fresh("g"), fresh("n")))
                    for _ in range(repeats))
        out = []
        for name, args, target in chosen:
            if progress:
                sys.stderr.write(f"latency: {name}\n")
            argv = [py, "-m", "gearsym", *args]
            g0, n0 = fresh("g"), fresh("n")
            first = _time(argv, _env(g0, n0))  # fills both caches
            warm = min(_time(argv, _env(g0, n0)) for _ in range(repeats))
            cold = min(_time(argv, _env(fresh("g"), n0)) for _ in range(repeats))
            first_s = first if first_run else None
            out.append({"command": name, "warm": warm, "cold": cold, "first_run": first_s,
                        "warm_ratio": warm / stack, "cold_ratio": cold / stack,
                        "first_run_ratio": None if first_s is None else first_s / stack,
                        "target_ratio": target})
    return {"stack_import": stack, "repeats": repeats, "rows": out}


def latency_markdown(lat: dict) -> list[str]:
    """The latency section of ``reports/benchmarks.md`` (and of the text output)."""
    def cell(s, r) -> str:
        return "–" if s is None else f"{s:.2f} s ({r:.2f}x)"

    lines = ["## Latency", "",
             f"Fresh interpreters, best of {lat['repeats']} (first run: once); the numeric-stack "
             f"import (`python -c \"{STACK_IMPORT}\"`) took {lat['stack_import']:.2f} s in this "
             "run, and each time is followed by its ratio to it.  *warm*: both caches filled; "
             "*cold*: empty gearsym cache, warm numba cache; *first run*: both empty.", "",
             "| command | warm | cold | first run | target (warm) | met |",
             "|---|---:|---:|---:|---:|:---:|"]
    for r in lat["rows"]:
        met = "yes" if r["warm_ratio"] <= r["target_ratio"] else "**no**"
        lines.append(f"| `{r['command']}` | {cell(r['warm'], r['warm_ratio'])} "
                     f"| {cell(r['cold'], r['cold_ratio'])} "
                     f"| {cell(r['first_run'], r['first_run_ratio'])} "
                     f"| ≤ {r['target_ratio']:g}x | {met} |")
    return lines + [""]
