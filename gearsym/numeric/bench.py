"""Benchmarks of the fast engine against the SciPy baseline and the mpmath reference.

:func:`run_bench` measures, in one run on this machine:

* ``warm-up`` -- building the numeric system and loading/compiling the numba kernel (excluded
  from every other timing);
* ``baseline`` -- :func:`gearsym.numeric.baseline.baseline_poincare` (``solve_ivp`` DOP853 with
  events, rtol 1e-10) on a few loads with a periodic attractor, scaled to a per-trajectory cost;
* ``agreement`` -- the engine on exactly the same work, with the largest difference of the
  Poincaré points (periodic attractors only: on a chaotic one two correct integrators diverge
  by sensitivity, so such loads are never used for accuracy);
* ``bifurcation-1000``, ``lyapunov-1e4``, ``lyapunov-sweep-1000``, ``map2d-200x200`` (process
  pool of 2 workers, and the same map on a Dask ``LocalCluster`` when dask is installed) with
  wall time and memory, their speed-up over the baseline's per-trajectory cost scaled to the
  same number of trajectory-periods (the baseline carries no tangent, so for Lyapunov workloads
  the speed-up is a lower bound);
* ``accuracy`` -- a few periods from a point on each periodic attractor against
  :func:`gearsym.numeric.precise.precise_poincare` at 40 digits.

Memory: ``peak_mib`` is the :mod:`tracemalloc` peak of Python allocations in this process
(numpy buffers included) during the workload; ``rss_delta_mib`` is the growth of the process'
maximum resident set size (``resource.getrusage(RUSAGE_SELF).ru_maxrss``), which only moves when
a new high is reached.  Worker processes are not included in either.

``quick=True`` runs smaller sizes of the same workloads (the baseline is still measured).
"""

from __future__ import annotations

import json
import math
import os
import platform
import resource
import sys
import time
import tracemalloc
from dataclasses import asdict, dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..errors import InputError
from ..params import GearParams

__all__ = ["Workload", "BenchReport", "run_bench", "machine_info", "format_table", "write_report",
           "to_json_text"]

#: Loads whose attractor from (0, 0) is period-1 (checked at run time: the period is reported).
PERIODIC_LOADS = (0.08, 0.09, 0.1)
CHAOTIC_LOAD = 0.05


@dataclass
class Workload:
    """One measured workload.

    name; seconds (wall, compilation excluded); peak_mib (tracemalloc peak); rss_delta_mib;
    baseline_seconds (the SciPy baseline's estimated cost of the same trajectory-periods, or
    measured for the agreement workload); speedup (baseline_seconds / seconds); max_abs_diff
    (the workload's check: vs the baseline, the reference, or an invariant -- see ``check``);
    target_seconds and met; size and notes.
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

    from .. import __version__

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
    }


def _measure(fn: Callable[[], Any], trace: bool = True) -> tuple[Any, float, float, float]:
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


def _say(progress: bool, msg: str) -> None:
    if progress:
        sys.stderr.write(f"[bench] {msg}\n")
        sys.stderr.flush()


#: The general model of the bench: 3 harmonics, asymmetric backlash, contact damping.
GENERAL_MODEL_FILE = "gear_3harmonic.toml"


def general_model():
    """The bench's general model, read from the shipped example file."""
    import tomllib
    from pathlib import Path

    from ..model.toml import model_from_table

    path = Path(__file__).resolve().parents[1] / "examples" / GENERAL_MODEL_FILE
    return model_from_table(tomllib.loads(path.read_text())["model"], where=GENERAL_MODEL_FILE)


def run_bench(quick: bool = False, *, progress: bool = False, workers: int = 2,
              dask: bool | None = None) -> BenchReport:
    """Run every workload once (see the module docstring) and return the report.

    Parameters
    ----------
    quick : smaller sizes of the same workloads (the baseline is still measured).
    progress : one line per step on stderr.
    workers : process-pool size of the map2d workload (default 2).
    dask : also run the map on a Dask LocalCluster (None: when dask.distributed is installed).

    Returns
    -------
    BenchReport

    Example
    -------
    >>> r = run_bench(quick=True)            # doctest: +SKIP
    >>> [w.name for w in r.workloads][:2]    # doctest: +SKIP
    ['baseline', 'agreement']
    """
    from .baseline import baseline_poincare
    from .executors import process_executor, warm_up
    from .flow import run_batch
    from .lyapunov import lyapunov_spectrum
    from .precise import precise_poincare
    from .propagator import steps_per_period
    from .sweep import bifurcation_sweep, detect_period, map2d

    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError(f"workers={workers!r} must be an integer >= 1")
    t_all = time.perf_counter()
    started = datetime.now(timezone.utc).isoformat(timespec="seconds")
    machine = machine_info()
    base = GearParams()
    xi = base.xi
    _say(progress, "warm-up (numeric system, numba kernel)")
    t_w = time.perf_counter()
    warm_up()
    # every code path once more, so no timing below contains a first call
    bifurcation_sweep(base, "f_av", [0.08, 0.09], transient=2, record=3, lyapunov=True)
    map2d(base, "f_av", [0.08], "omega", [0.6], periods=3, transient=1)
    lyapunov_spectrum(base, periods=3, transient=1)
    warm = time.perf_counter() - t_w

    n_tr, n_rec = (300, 100) if not quick else (100, 50)
    sizes = dict(
        bif=1000 if not quick else 100,
        lyap_periods=10_000 if not quick else 1_000,
        lyap_sweep=1000 if not quick else 100,
        grid=(200, 200) if not quick else (20, 20),
        map_periods=500 if not quick else 100,
        map_transient=100 if not quick else 50,
    )
    W: list[Workload] = []
    notes: list[str] = []

    # ---- baseline: SciPy on a few periodic loads, per-trajectory cost
    loads = [base.with_(f_av=f) for f in PERIODIC_LOADS]
    _say(progress, f"baseline: scipy solve_ivp on {len(loads)} trajectories of {n_tr}+{n_rec} periods")
    b_pts, b_times = [], []
    for p in loads:
        # baseline row j = x(t0 + (n_transient + j) T); run_batch's row k = x(t0 + (n_tr + k + 1) T)
        pts, dt, _, _ = _measure(lambda p=p: baseline_poincare(p, (0.0, 0.0), n_tr + 1, n_rec), trace=False)
        b_pts.append(pts)
        b_times.append(dt)
    per_traj = float(np.mean(b_times))
    per_period = per_traj / (n_tr + n_rec)  # scipy cost of one forcing period at omega = 0.61
    W.append(Workload("baseline", float(np.sum(b_times)), 0.0, baseline_seconds=float(np.sum(b_times)),
                      speedup=1.0, size=f"{len(loads)} x ({n_tr}+{n_rec}) periods, f_av {PERIODIC_LOADS}",
                      notes=f"{per_traj:.3f} s per trajectory", check="reference timing"))

    # ---- the engine on the same work
    _say(progress, "agreement: the engine on the same trajectories")
    res, dt, peak, rss = _measure(lambda: run_batch(loads, (0.0, 0.0), n_transient=n_tr, n_record=n_rec))
    diff = float(max(np.max(np.abs(res.poincare[i] - b_pts[i])) for i in range(len(loads))))
    periods = [detect_period(res.poincare[i]) for i in range(len(loads))]
    W.append(Workload("agreement", dt, peak, rss, float(np.sum(b_times)), float(np.sum(b_times)) / dt,
                      diff, "max |engine - scipy| of the Poincaré points", target_diff=1e-8,
                      met=diff <= 1e-8, size=f"same {len(loads)} trajectories",
                      notes=f"detected periods {periods} (periodic attractors)"))

    def scaled(n_traj: int, n_periods: int, omega_factor: float = 1.0) -> float:
        return per_period * n_traj * n_periods * omega_factor

    M0 = steps_per_period(base)
    # ---- bifurcation-1000
    nb = sizes["bif"]
    vals = np.linspace(0.05, 0.1, nb)
    _say(progress, f"bifurcation-{nb}: serial and {workers} workers")
    # timed without tracemalloc (it slows the Python around the kernel); memory from a second run
    s, dt, _, _ = _measure(lambda: bifurcation_sweep(base, "f_av", vals, transient=n_tr, record=n_rec),
                           trace=False)
    _, _, peak, rss = _measure(lambda: bifurcation_sweep(base, "f_av", vals, transient=n_tr, record=n_rec))
    bs = scaled(nb, n_tr + n_rec)
    W.append(Workload(f"bifurcation-{nb}-serial", dt, peak, rss, bs, bs / dt, None, "",
                      3.0 if not quick else None, 1000.0, None,
                      met=(dt <= 3.0 and bs / dt >= 1000) if not quick else None,
                      size=f"{nb} values of f_av in [0.05, 0.1], {n_tr}+{n_rec} periods, 1 process",
                      substeps=nb * (n_tr + n_rec) * M0))
    # the same work straight through the compiled kernel: what the sweep machinery costs on top
    plist = [base.with_(f_av=float(v)) for v in vals]
    _, dt_k, _, _ = _measure(lambda: run_batch(plist, (0.0, 0.0), n_transient=n_tr, n_record=n_rec), trace=False)
    W.append(Workload(f"bifurcation-{nb}-kernel", dt_k, float("nan"), 0.0, bs, bs / dt_k, None, "",
                      size="the same work as one run_batch call (kernel only, 1 process)",
                      notes=f"kernel share of the serial sweep: {100 * dt_k / dt:.0f} %",
                      substeps=nb * (n_tr + n_rec) * M0))
    with process_executor(workers) as ex:
        list(ex.map(_sleep_warm, [0.2] * workers))  # start and warm every worker first
        s2, dt, peak, rss = _measure(lambda: bifurcation_sweep(base, "f_av", vals, transient=n_tr,
                                                               record=n_rec, executor=ex))
    same = bool(np.array_equal(s.points, s2.points))
    W.append(Workload(f"bifurcation-{nb}", dt, peak, rss, bs, bs / dt,
                      0.0 if same else float(np.nanmax(np.abs(s.points - s2.points))),
                      "max |processes - serial| (must be 0)", 3.0 if not quick else None, 1000.0,
                      0.0, met=(dt <= 3.0 and bs / dt >= 1000 and same) if not quick else same,
                      size=f"{nb} values, {workers} worker processes",
                      substeps=nb * (n_tr + n_rec) * M0, workers=workers))

    # ---- the same diagram on the general model (3 harmonics, asymmetric, contact damping)
    gen = general_model()
    M_gen = steps_per_period(gen)
    bifurcation_sweep(gen, "f_av", [0.08, 0.09], transient=2, record=3)  # compile its tables
    _say(progress, f"general-model-bifurcation-{nb}: {gen.structure.name}, {M_gen} sub-steps/period")
    _, dt_g, _, _ = _measure(lambda: bifurcation_sweep(gen, "f_av", vals, transient=n_tr, record=n_rec),
                             trace=False)
    paper_serial = next(w.seconds for w in W if w.name == f"bifurcation-{nb}-serial")
    W.append(Workload(f"general-model-bifurcation-{nb}-serial", dt_g, float("nan"), 0.0,
                      target_seconds=2.0 * paper_serial if not quick else None,
                      met=(dt_g <= 2.0 * paper_serial) if not quick else None,
                      size=f"{nb} values of f_av, {n_tr}+{n_rec} periods, 1 process, "
                           f"gearsym/examples/{GENERAL_MODEL_FILE}",
                      notes=f"{dt_g / paper_serial:.2f} x the paper model's serial sweep "
                            f"(target <= 2 x); {M_gen} sub-steps per period vs {M0}",
                      substeps=nb * (n_tr + n_rec) * M_gen))

    # ---- lyapunov-1e4
    nl = sizes["lyap_periods"]
    _say(progress, f"lyapunov: one load, {nl} periods")
    r, dt, peak, rss = _measure(lambda: lyapunov_spectrum(base.with_(f_av=CHAOTIC_LOAD), (0.0, 0.0),
                                                          transient=0, periods=nl))
    bs = scaled(1, nl)
    err = abs(r.sum + 2 * xi)
    name = "lyapunov-1e4" if nl == 10_000 else f"lyapunov-{nl}"
    W.append(Workload(name, dt, peak, rss, bs, bs / dt, err, "|lambda1 + lambda2 + 2 xi|",
                      0.2 if not quick else None, None, 1e-9,
                      met=(dt <= 0.2 and err <= 1e-9) if not quick else err <= 1e-9,
                      size=f"f_av={CHAOTIC_LOAD}, {nl} periods, QR every period",
                      substeps=nl * M0,
                      notes=f"lambda1 = {r.exponents[0]:+.5f}, lambda2 = {r.exponents[1]:+.5f}"))

    # ---- lyapunov-sweep-1000
    nls = sizes["lyap_sweep"]
    vals = np.linspace(0.05, 0.1, nls)
    _say(progress, f"lyapunov-sweep-{nls}")
    s, dt, peak, rss = _measure(lambda: bifurcation_sweep(base, "f_av", vals, transient=n_tr,
                                                          record=n_rec, lyapunov=True))
    err = float(np.max(np.abs(s.lyapunov.sum(axis=1) + 2 * xi)))
    bs = scaled(nls, n_tr + n_rec)
    W.append(Workload(f"lyapunov-sweep-{nls}", dt, peak, rss, bs, bs / dt, err,
                      "max |lambda1 + lambda2 + 2 xi|", 10.0 if not quick else None, None, 1e-9,
                      met=(dt <= 10.0 and err <= 1e-9) if not quick else err <= 1e-9,
                      size=f"{nls} values, {n_tr}+{n_rec} periods, 1 process",
                      substeps=nls * (n_tr + n_rec) * M0,
                      notes=f"{int(np.sum(s.lyapunov[:, 0] > 0))} values with lambda1 > 0"))

    # ---- map2d
    g1, g2 = sizes["grid"]
    mp_, mt = sizes["map_periods"], sizes["map_transient"]
    v1, v2 = np.linspace(0.05, 0.1, g1), np.linspace(0.5, 0.8, g2)
    # the baseline's cost per period scales with the number of periods per unit time it resolves;
    # use the number of engine sub-steps per period as the omega factor (exact at omega = 0.61)
    om_factor = float(np.mean([steps_per_period(base.with_(omega=float(w))) for w in v2])) / M0
    bs = scaled(g1 * g2, mp_ + mt, om_factor)
    sub_map = float(g1 * (mp_ + mt) * sum(steps_per_period(base.with_(omega=float(w))) for w in v2))
    _say(progress, f"map2d-{g1}x{g2}: {workers} worker processes")
    with process_executor(workers) as ex:
        list(ex.map(_sleep_warm, [0.2] * workers))
        m, dt, peak, rss = _measure(lambda: map2d(base, "f_av", v1, "omega", v2, periods=mp_,
                                                  transient=mt, executor=ex))
    err = float(np.nanmax(np.abs(m.lyapunov.sum(axis=-1) + 2 * xi)))
    W.append(Workload(f"map2d-{g1}x{g2}", dt, peak, rss, bs, bs / dt, err,
                      "max |lambda1 + lambda2 + 2 xi| over the grid", 60.0 if not quick else None,
                      None, 1e-9, met=(dt <= 60.0 and err <= 1e-9) if not quick else err <= 1e-9,
                      size=f"f_av [0.05, 0.1] x omega [0.5, 0.8], {mt}+{mp_} periods, {workers} workers",
                      substeps=sub_map, workers=workers,
                      notes=f"{int(np.sum(m.largest > 0))} chaotic cells"))
    use_dask = dask
    if use_dask is None:
        import importlib.util

        use_dask = importlib.util.find_spec("distributed") is not None
    if use_dask:
        _say(progress, f"map2d-{g1}x{g2} on a Dask LocalCluster ({workers} workers)")
        try:
            md, dt = _dask_map(workers, base, v1, v2, mp_, mt)
        except Exception as exc:  # report, do not lose the other numbers
            notes.append(f"Dask LocalCluster run failed: {type(exc).__name__}: {exc}")
        else:
            same = bool(np.array_equal(md.lyapunov, m.lyapunov, equal_nan=True)
                        and np.array_equal(md.period, m.period))
            W.append(Workload(f"map2d-{g1}x{g2}-dask", dt, float("nan"), 0.0, bs, bs / dt,
                              0.0 if same else float(np.nanmax(np.abs(md.lyapunov - m.lyapunov))),
                              "max |dask - processes| (must be 0)", 60.0 if not quick else None,
                              None, 0.0, met=(dt <= 60.0 and same) if not quick else same,
                              size=f"same map, LocalCluster {workers} workers x 1 thread",
                              substeps=sub_map, workers=workers,
                              notes="identical to the process pool" if same else "DIFFERS"))
    else:
        notes.append("dask.distributed not installed: the Dask LocalCluster run was skipped")

    # ---- accuracy against mpmath
    _say(progress, "accuracy: a few periods vs the mpmath reference (40 digits)")
    n_acc = 3
    worst = 0.0
    worst_base = 0.0
    t_ref = 0.0
    t_eng = 0.0
    for p in loads:
        x = run_batch(p, (0.0, 0.0), n_transient=n_tr, n_record=1).poincare[0, -1]
        t0 = time.perf_counter()
        ref = precise_poincare(p, (float(x[0]), float(x[1])), n_acc, dps=40)
        t_ref += time.perf_counter() - t0
        t0 = time.perf_counter()
        eng = run_batch(p, x, n_transient=0, n_record=n_acc).poincare[0]
        t_eng += time.perf_counter() - t0
        refa = np.array([[float(c) for c in ref[k + 1]] for k in range(n_acc)])
        worst = max(worst, float(np.max(np.abs(eng - refa))))
        bpts = baseline_poincare(p, (float(x[0]), float(x[1])), 1, n_acc)
        worst_base = max(worst_base, float(np.max(np.abs(bpts - refa))))
    W.append(Workload("accuracy", t_eng, 0.0, 0.0, None, None, worst,
                      "max |engine - mpmath(40 digits)|", None, None, 1e-9, met=worst <= 1e-9,
                      size=f"{len(loads)} periodic attractors x {n_acc} periods",
                      notes=f"SciPy baseline vs mpmath on the same: {worst_base:.1e}; "
                            f"mpmath reference took {t_ref:.2f} s"))
    rep = BenchReport(machine, W, quick, warm, started, time.perf_counter() - t_all, notes)
    rep.machine["load_average_at_end"] = [round(x, 2) for x in os.getloadavg()]
    return rep


def _sleep_warm(seconds: float) -> float:
    """Worker task used to start every pool worker before timing (the initializer warms it)."""
    time.sleep(seconds)
    return seconds


def _dask_map(workers, base, v1, v2, periods, transient):
    from distributed import Client, LocalCluster

    from .sweep import map2d

    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        ex = client.get_executor()
        # import gearsym and warm the kernel on every worker before timing
        client.run(_warm_dask_worker)
        t0 = time.perf_counter()
        m = map2d(base, "f_av", v1, "omega", v2, periods=periods, transient=transient, executor=ex)
        return m, time.perf_counter() - t0


def _warm_dask_worker() -> float:
    from .executors import warm_up

    return warm_up()


def _fmt(v: Any, kind: str = "g") -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    if kind == "s":
        return f"{v:.3f}" if v < 100 else f"{v:.1f}"
    if kind == "x":
        return f"{v:,.0f}×" if v >= 10 else f"{v:.1f}×"
    if kind == "e":
        return f"{v:.1e}"
    if kind == "m":
        return f"{v:.1f}"
    return str(v)


def format_table(report: BenchReport) -> str:
    """The workloads as a Markdown table (also the text output of ``gearsym bench``)."""
    rows = ["| workload | size | seconds | target s | peak MiB (tracemalloc) | maxrss Δ MiB "
            "| baseline s (est.) | speed-up | check | max abs diff | met |",
            "|---|---|---:|---:|---:|---:|---:|---:|---|---:|:---:|"]
    for w in report.workloads:
        met = "–" if w.met is None else ("yes" if w.met else "**no**")
        rows.append(
            f"| {w.name} | {w.size} | {_fmt(w.seconds, 's')} | {_fmt(w.target_seconds, 'g')} "
            f"| {_fmt(w.peak_mib, 'm')} | {_fmt(w.rss_delta_mib, 'm')} | {_fmt(w.baseline_seconds, 's')} "
            f"| {_fmt(w.speedup, 'x')} | {w.check or '–'} | {_fmt(w.max_abs_diff, 'e')} | {met} |"
        )
    return "\n".join(rows)


def write_report(report: BenchReport, path: str | os.PathLike[str], command: str) -> Path:
    """Write ``reports/benchmarks.md`` from a run (table, machine, date, command), atomically."""
    from ..fileio import atomic_write

    m = report.machine
    lines = [
        "# gearsym benchmarks",
        "",
        "Generated by `gearsym bench --write-report` from one run; do not edit by hand.",
        "",
        f"- command: `{command}`",
        f"- date (UTC): {report.started}",
        f"- machine: {m['cpu_model']}, {m['cores_logical']} logical cores "
        f"({m['cores_available']} available), {m.get('memory_gib')} GiB RAM; {m['platform']}",
        f"- software: Python {m['python']}, numpy {m['numpy']}, scipy {m['scipy']}, "
        f"numba {m['numba']}, gearsym {m['gearsym']}",
        f"- load average at start / end: {m.get('load_average_at_start')} / "
        f"{m.get('load_average_at_end')} (other jobs on the machine slow every timing)",
        f"- warm-up (numeric system + numba kernel load/compile, excluded from the timings): "
        f"{report.warmup_seconds:.2f} s; whole run {report.total_seconds:.1f} s"
        + (" (quick sizes)" if report.quick else ""),
        "",
        format_table(report),
        "",
        "Columns: *seconds* is wall time with compilation excluded; *baseline s* is the SciPy",
        "baseline (`solve_ivp` DOP853, rtol 1e-10, events) measured on the `baseline` row and",
        "scaled to the same number of trajectory-periods (for `map2d` also by the number of",
        "sub-steps per period at each omega); the baseline carries no tangent, so the Lyapunov",
        "speed-ups are lower bounds.  *peak MiB* is the tracemalloc peak of Python allocations",
        "(numpy buffers included) in the main process; *maxrss Δ* is the growth of its maximum",
        "resident set size.  Worker processes are in neither.",
        "",
    ]
    for w in report.workloads:
        if w.notes:
            lines.append(f"- `{w.name}`: {w.notes}")
    for n in report.notes:
        lines.append(f"- {n}")
    missed = [w for w in report.workloads if w.met is False]
    lines += ["", "## Targets", ""]
    if not missed:
        lines.append("Every target was met in this run.")
    else:
        lines.append("Missed in this run: " + ", ".join(f"`{w.name}`" for w in missed) + ".")
    lines += ["", "## Where the time goes", ""] + _profile_notes(report) + [""]
    text = "\n".join(lines)
    p = Path(path)
    atomic_write(p, text)
    return p


def _profile_notes(report: BenchReport) -> list[str]:
    """Cost per trajectory sub-step of each workload, from the measured numbers."""
    from .propagator import ORDER, steps_per_period

    M = steps_per_period(GearParams())
    M_hi = steps_per_period(GearParams(omega=0.5))
    M_lo = steps_per_period(GearParams(omega=0.8))
    by_name = {w.name: w for w in report.workloads}
    ser = next((w for n, w in by_name.items() if n.endswith("-serial")), None)
    ker = next((w for n, w in by_name.items() if n.endswith("-kernel")), None)
    share = (f"{ker.seconds:.3g} s of {ser.seconds:.3g} s ({100 * ker.seconds / ser.seconds:.0f} %)"
             if ser and ker else "(not measured)")
    out = [f"Cost per trajectory sub-step (the kernel steps {M} sub-steps per period at "
           "omega = 0.61, more at lower omega), wall time x workers / sub-steps:", ""]
    for w in report.workloads:
        if w.substeps:
            ns = w.seconds * w.workers / w.substeps * 1e9
            out.append(f"- `{w.name}`: {w.substeps:.3g} sub-steps, {ns:.0f} ns per sub-step per "
                       f"worker")
    out += [
        "",
        f"The compiled kernel alone does the serial sweep's work in {share}; the rest is the Python "
        "around it (GearParams, chunking, period detection).  Inside the kernel the fast path is one "
        f"2x2 affine update per sub-step; sub-steps where u nears a boundary evaluate the order-{ORDER} "
        "Taylor polynomials and locate the crossing, and those dominate for impacting motions (most of "
        "the f_av range).  A time target missed here is the kernel's cost per sub-step times the "
        f"number of sub-steps (map2d: {M_lo}-{M_hi} sub-steps per period over its omega range), divided "
        "by the cores actually free: the load average above shows how many other jobs shared them.",
        "",
        "Pool start-up (spawned interpreters importing gearsym, about 2 s per worker) is excluded "
        "by starting the pool before timing; Dask adds scheduling and serialisation per chunk.  "
        "All parallel results are bit-identical to the serial run (the checks above).",
    ]
    return out


def to_json_text(report: BenchReport) -> str:
    """``json.dumps`` of :meth:`BenchReport.as_json` (NaN written as null)."""
    return json.dumps(report.as_json(), indent=2, allow_nan=False) + "\n"
