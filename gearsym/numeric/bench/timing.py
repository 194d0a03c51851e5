"""The bench's measurements: a row (:class:`Workload`), the report (:class:`BenchReport`), the
machine it ran on (:func:`machine_info`) and the timing of one workload (wall time, memory).
"""

from __future__ import annotations

import math
import os
import platform
import resource
import sys
import time
import tracemalloc
from dataclasses import asdict, dataclass, field
from typing import Any, Callable

import numpy as np


@dataclass
class Workload:
    """One measured workload.

    name; seconds (wall, compilation excluded); peak_mib (tracemalloc peak); rss_delta_mib;
    baseline_seconds (the SciPy baseline's estimated cost of the same trajectory-periods, or
    measured for the agreement workload); speedup (baseline_seconds / seconds); max_abs_diff
    (the workload's check: vs the baseline, the reference, or an invariant -- see ``check``);
    target_seconds and met; size and notes; compile_seconds (library peers: JIT compilation,
    excluded from seconds); profile (the kernel-per-period row's measured decomposition).
    """

    name: str
    seconds: float
    peak_mib: float
    rss_delta_mib: float = 0.0
    baseline_seconds: float | None = None
    speedup: float | None = None
    max_abs_diff: float | None = None
    check: str = ""
    target_seconds: float | None = None
    target_speedup: float | None = None
    target_diff: float | None = None
    met: bool | None = None
    size: str = ""
    notes: str = ""
    substeps: float | None = None
    workers: int = 1
    compile_seconds: float | None = None
    profile: dict | None = None

    def as_json(self) -> dict:
        """The ``gearsym bench --json`` record of this workload."""
        d = asdict(self)
        for k, v in d.items():
            if isinstance(v, float) and not math.isfinite(v):
                d[k] = None
        return d


@dataclass
class BenchReport:
    """All workloads of one :func:`run_bench` run with the machine they ran on."""

    machine: dict
    workloads: list[Workload]
    quick: bool
    warmup_seconds: float
    started: str
    total_seconds: float = 0.0
    notes: list[str] = field(default_factory=list)
    work_precision: dict | None = None
    comparison: dict | None = None
    latency: dict | None = None

    def as_json(self) -> dict:
        """``{"machine": {...}, "workloads": [...]}`` plus run information."""
        return {
            "machine": self.machine,
            "workloads": [w.as_json() for w in self.workloads],
            "quick": self.quick,
            "warmup_seconds": self.warmup_seconds,
            "started": self.started,
            "total_seconds": self.total_seconds,
            "notes": self.notes,
            "work_precision": self.work_precision,
            "comparison": self.comparison,
            "latency": self.latency,
        }


def machine_info() -> dict:
    """CPU model, core counts, load average, Python and library versions of this machine.

    >>> sorted(machine_info())[:3]
    ['cores_available', 'cores_logical', 'cpu_model']
    """
    cpu = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        avail = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        avail = os.cpu_count()
    import numba
    import scipy

    from ... import __version__

    try:
        load = [round(x, 2) for x in os.getloadavg()]
    except OSError:  # pragma: no cover
        load = None
    mem = None
    try:
        mem = round(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30, 1)
    except (ValueError, OSError, AttributeError):  # pragma: no cover
        pass
    return {
        "cpu_model": cpu,
        "cores_logical": os.cpu_count(),
        "cores_available": avail,
        "memory_gib": mem,
        "load_average_at_start": load,
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "gearsym": __version__,
        **_peer_version_info(),
    }


def _peer_version_info() -> dict:
    from ..reference.peers import peer_versions

    v = peer_versions()
    if v is None:
        return {"jax": "not installed", "diffrax": "not installed"}
    return {k: v[k] for k in ("jax", "jaxlib", "diffrax", "equinox", "optimistix")}


def measure(fn: Callable[[], Any], trace: bool = True) -> tuple[Any, float, float, float]:
    """(result, seconds, tracemalloc peak MiB, maxrss growth MiB) of ``fn()``.

    ``trace=False`` times without tracemalloc (peak reported as NaN): tracemalloc hooks every
    Python allocation and slows Python-heavy code such as the SciPy baseline several-fold, which
    would inflate the speed-ups; the compiled engine allocates little and is not affected.
    """
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    peak = float("nan")
    if trace:
        tracemalloc.start()
    try:
        t0 = time.perf_counter()
        out = fn()
        dt = time.perf_counter() - t0
        if trace:
            _, peak = tracemalloc.get_traced_memory()
    finally:
        if trace:
            tracemalloc.stop()
    rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return out, dt, peak / 2**20, (rss1 - rss0) / 1024.0  # ru_maxrss is in KiB on Linux


def say(progress: bool, msg: str) -> None:
    """One progress line ``[bench] msg`` on stderr when ``progress``."""
    if progress:
        sys.stderr.write(f"[bench] {msg}\n")
        sys.stderr.flush()


def sleep_warm(seconds: float) -> float:
    """Worker task used to start every pool worker before timing (the initializer warms it)."""
    time.sleep(seconds)
    return seconds


def timed(fn) -> float:
    """Wall seconds of one call of ``fn()`` (its result dropped)."""
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def best_of(fn, n: int = 3) -> tuple[Any, float]:
    """(the first call's result, the least wall seconds of ``n`` calls of ``fn()``): a run of a
    fraction of a second is at the mercy of the machine's other jobs, its least is not."""
    t0 = time.perf_counter()
    out = fn()
    best = time.perf_counter() - t0
    for _ in range(n - 1):
        best = min(best, timed(fn))
    return out, best

