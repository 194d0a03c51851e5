"""Benchmarks of the fast engine against the SciPy baseline and the mpmath reference.

:func:`run_bench` measures, in one run on this machine:

* ``warm-up`` -- building the numeric system and loading/compiling the numba kernel (excluded
  from every other timing);
* ``baseline`` -- :func:`gearsym.numeric.reference.baseline.baseline_poincare` (``solve_ivp`` DOP853 with
  events, rtol 1e-10) on a few loads with a periodic attractor, scaled to a per-trajectory cost;
* ``agreement`` -- the engine on exactly the same work, with the largest difference of the
  Poincaré points (periodic attractors only: on a chaotic one two correct integrators diverge
  by sensitivity, so such loads are never used for accuracy);
* ``bifurcation-1000``, ``lyapunov-1e4``, ``lyapunov-sweep-1000``, ``map2d-200x200`` (process
  pool of 2 workers, and the same map on a Dask ``LocalCluster`` when dask is installed) with
  wall time and memory, their speed-up over the baseline's per-trajectory cost scaled to the
  same number of trajectory-periods (the baseline carries no tangent, so for Lyapunov workloads
  the speed-up is a lower bound);
* ``pd-curve-N`` -- :func:`gearsym.numeric.maps.curves.continue_curve`: the period-1 PD curve
  of the paper's model over omega in [0.5, 0.8] (the map2d plane), N points, its check the
  critical multiplier's distance from -1;
* ``accuracy`` -- a few periods from a point on each periodic attractor against
  :func:`gearsym.numeric.reference.precise.precise_poincare` at 40 digits.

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
        **_peer_version_info(),
    }


def _peer_version_info() -> dict:
    from .reference.peers import peer_versions

    v = peer_versions()
    if v is None:
        return {"jax": "not installed", "diffrax": "not installed"}
    return {k: v[k] for k in ("jax", "jaxlib", "diffrax", "equinox", "optimistix")}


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


#: Row groups of :func:`run_bench` (``gearsym bench --rows``).
ROW_GROUPS = ("all", "paper", "bearing", "latency", "table-build")


def run_bench(quick: bool = False, *, progress: bool = False, workers: int = 2,
              dask: bool | None = None, work_precision: bool = False,
              rows: str = "all", peers: bool = True) -> BenchReport:
    """Run every workload once (see the module docstring) and return the report.

    Parameters
    ----------
    quick : smaller sizes of the same workloads (the baseline is still measured).
    progress : one line per step on stderr.
    workers : process-pool size of the map2d workload (default 2).
    dask : also run the map on a Dask LocalCluster (None: when dask.distributed is installed).
    work_precision : also run :func:`run_work_precision` (``report.work_precision``).
    rows : "all", "paper" (the paper-model and general-model rows), "bearing" (only the
        bearing-clearance model's rows, :func:`bearing_rows`) or "latency" (only the start-up
        latency of the CLI, :func:`gearsym.numeric.latency.run_latency`; "all" includes it
        unless ``quick``).
    peers : also run the library peers' rows (:func:`peer_rows`; they say "not installed"
        without the ``peers`` extra).

    Returns
    -------
    BenchReport

    Example
    -------
    >>> r = run_bench(quick=True)            # doctest: +SKIP
    >>> [w.name for w in r.workloads][:2]    # doctest: +SKIP
    ['baseline', 'agreement']
    """
    from .reference.baseline import baseline_poincare
    from .sweeps.executors import process_executor, warm_up
    from .engine.flow import run_batch
    from .maps.lyapunov import lyapunov_spectrum
    from .reference.precise import precise_poincare
    from .engine.propagator import steps_per_period
    from .sweeps.sweep import bifurcation_sweep, detect_period, map2d

    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError(f"workers={workers!r} must be an integer >= 1")
    if rows not in ROW_GROUPS:
        raise InputError(f"rows={rows!r}; allowed: {', '.join(ROW_GROUPS)}")
    t_all = time.perf_counter()
    started = datetime.now(timezone.utc).isoformat(timespec="seconds")
    machine = machine_info()
    if rows == "latency":
        from .latency import run_latency

        rep_l = BenchReport(machine, [], quick, 0.0, started, 0.0, [],
                            latency=run_latency(progress=progress))
        rep_l.total_seconds = time.perf_counter() - t_all
        rep_l.machine["load_average_at_end"] = [round(x, 2) for x in os.getloadavg()]
        return rep_l
    if rows == "table-build":
        rep_t = BenchReport(machine, table_build_rows(progress=progress), quick, 0.0, started)
        rep_t.total_seconds = time.perf_counter() - t_all
        rep_t.machine["load_average_at_end"] = [round(x, 2) for x in os.getloadavg()]
        return rep_t
    if rows == "bearing":
        _say(progress, "warm-up (numeric system, numba kernel)")
        t_w = time.perf_counter()
        warm_up()
        warm = time.perf_counter() - t_w
        notes_b: list[str] = []
        W_b = bearing_rows(quick, progress=progress, workers=workers, notes=notes_b)
        rep_b = BenchReport(machine, W_b, quick, warm, started, time.perf_counter() - t_all, notes_b)
        rep_b.machine["load_average_at_end"] = [round(x, 2) for x in os.getloadavg()]
        return rep_b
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
    W.append(kernel_profile(base, plist, n_tr, n_rec, dt_k, M0, progress))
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
    dt_map = dt
    err = float(np.nanmax(np.abs(m.lyapunov.sum(axis=-1) + 2 * xi)))
    W.append(Workload(f"map2d-{g1}x{g2}", dt, peak, rss, bs, bs / dt, err,
                      "max |lambda1 + lambda2 + 2 xi| over the grid", 60.0 if not quick else None,
                      None, 1e-9, met=(dt <= 60.0 and err <= 1e-9) if not quick else err <= 1e-9,
                      size=f"f_av [0.05, 0.1] x omega [0.5, 0.8], {mt}+{mp_} periods, {workers} workers",
                      substeps=sub_map, workers=workers,
                      notes=f"{int(np.sum(m.largest > 0))} chaotic cells"))
    # ---- pd-curve: the period-doubling curve across the same plane (issue 22: >= 100 points in
    # <= 20 s); timed without tracemalloc: the corrector is Python-heavy (as the baseline)
    from .maps.curves import continue_curve

    c_step = 0.001 if not quick else 0.005
    _say(progress, f"pd-curve: omega [0.5, 0.8], step {c_step:g}")
    c, dt, peak, rss = _measure(lambda: continue_curve(base.with_(omega=0.5), "pd", "omega", 0.5, 0.8, "f_av",
                                                       (0.1, 0.03), step=c_step), trace=False)
    crit = float(max(np.min(np.abs(p.multipliers + 1.0)) for p in c.points)) if c.points else math.inf
    full = not quick
    ok_c = c.status == "ok" and crit <= 1e-9 and c.points[-1].params["omega"] == 0.8
    W.append(Workload(f"pd-curve-{len(c.points)}", dt, peak, rss, None, None, crit,
                      "max over the points of min |mu + 1|", 20.0 if full else None, None, 1e-9,
                      met=(dt <= 20.0 and len(c.points) >= 100 and ok_c) if full else ok_c,
                      size=f"omega [0.5, 0.8] from the PD at f_av in [0.03, 0.1], step {c_step:g}, 1 process",
                      notes=f"{len(c.points)} points (target >= 100), status {c.status}; "
                            f"map2d-{g1}x{g2} of the same plane: {dt_map:.1f} s"))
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
        notes.append("the Dask LocalCluster run was skipped (--no-dask)" if dask is False else
                     "dask.distributed not installed: the Dask LocalCluster run was skipped")

    # ---- accuracy against mpmath
    _say(progress, "accuracy: a few periods vs the mpmath reference (40 digits)")
    n_acc = 3
    starts, refa, t_ref = reference_points(loads, n_tr, n_acc)
    t0 = time.perf_counter()
    eng = run_batch(loads, starts, n_transient=0, n_record=n_acc).poincare
    t_eng = time.perf_counter() - t0
    worst = float(np.max(np.abs(eng - refa)))
    worst_base = max(float(np.max(np.abs(baseline_poincare(p, tuple(x), 1, n_acc) - refa[i])))
                     for i, (p, x) in enumerate(zip(loads, starts)))
    W.append(Workload("accuracy", t_eng, 0.0, 0.0, None, None, worst,
                      "max |engine - mpmath(40 digits)|", None, None, 1e-9, met=worst <= 1e-9,
                      size=f"{len(loads)} periodic attractors x {n_acc} periods",
                      notes=f"SciPy baseline vs mpmath on the same: {worst_base:.1e}; "
                            f"mpmath reference took {t_ref:.2f} s"))

    # ---- library peer: diffrax (JAX) on the same diagram, same Poincaré points
    par = next(w for w in W if w.name == f"bifurcation-{nb}")
    if peers:
        W += peer_rows(base, np.linspace(0.05, 0.1, nb), n_tr, n_rec, loads, starts, refa,
                       par.seconds, worst, progress, quick, notes)
    if rows == "all":
        W += bearing_rows(quick, progress=progress, workers=workers, notes=notes)
        W += table_build_rows(progress=progress)
    wp = None
    if work_precision:
        wp = run_work_precision(quick=quick, progress=progress)
    lat = None
    if rows == "all" and not quick:
        from .latency import run_latency

        lat = run_latency(progress=progress)
    rep = BenchReport(machine, W, quick, warm, started, time.perf_counter() - t_all, notes, wp,
                      latency=lat)
    rep.machine["load_average_at_end"] = [round(x, 2) for x in os.getloadavg()]
    return rep


#: Fresh omegas per model of the table-build rows, and their targets (issue 24 item 3), seconds.
TABLE_BUILDS = 12
TABLE_BUILD_TARGETS = {"table-build": 0.002, "bearing-table-build": 0.030}


def table_build_rows(progress: bool = False, builds: int = TABLE_BUILDS) -> list[Workload]:
    """``table-build`` (paper model) and ``bearing-table-build``: wall seconds of
    :func:`~gearsym.numeric.engine.propagator.build_tables` for a new omega, best of ``builds``
    omegas never built before in this process (as in an omega sweep: the in-process cache keeps
    its bounds, so a new table may reuse an evicted one's memory), after one warm build (numba
    loaded).  Check: Liouville's formula det Phi_{r,j}(h) = exp(h tr A) over every region and
    sub-step of the last table, where tr A is one constant (:func:`liouville_rate`)."""
    from .engine.propagator import build_tables

    out = []
    for name, model in (("table-build", GearParams()), ("bearing-table-build", bearing_model())):
        if model is None:
            continue
        _say(progress, f"{name}: {builds} new omegas")
        build_tables(model)
        wall, cpu, faults = [], [], []
        for i in range(builds):
            fresh = model.with_(omega=model.omega * (1.0 + 1e-3 * (i + 1) + 1e-6 * math.pi))  # odd values
            f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
            t0, c0 = time.perf_counter(), time.process_time()
            tab = build_tables(fresh)
            wall.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
            faults.append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0)
        pages = (tab.phi_t.nbytes + tab.resp_t.nbytes) / resource.getpagesize()
        paged = [w for w, f in zip(wall, faults) if f > pages / 8]  # the table's memory was new, not reused
        tr = liouville_rate(fresh)
        diff = None
        if tr is not None:
            phi = np.einsum("k,rjkab->rjab", tab.h ** np.arange(tab.order + 1), tab.phi_t)
            diff = float(np.max(np.abs(np.linalg.det(phi) / math.exp(tr * tab.h) - 1.0)))
        target = TABLE_BUILD_TARGETS[name]
        R, M, K1, d = tab.phi_t.shape[:4]
        out.append(Workload(name, min(wall), float("nan"), target_seconds=target, met=min(wall) <= target,
                            max_abs_diff=diff, check="det Phi(h) e^(-h tr A) - 1" if tr is not None else "",
                            size=f"R={R} regions x M={M} sub-steps, K={K1 - 1}, d={d}; best of {builds} new omega",
                            notes=f"wall median {np.median(wall) * 1e3:.2f} ms; CPU best {min(cpu) * 1e3:.2f} ms, "
                                  f"median {np.median(cpu) * 1e3:.2f} ms; {len(paged)} of {builds} builds "
                                  f"faulted in fresh pages for their table (no evicted table's memory to reuse)"
                                  + (f", their median {np.median(paged) * 1e3:.2f} ms" if paged else "")))
    return out


def _sleep_warm(seconds: float) -> float:
    """Worker task used to start every pool worker before timing (the initializer warms it)."""
    time.sleep(seconds)
    return seconds


def _dask_map(workers, base, v1, v2, periods, transient):
    from distributed import Client, LocalCluster

    from .sweeps.sweep import map2d

    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        ex = client.get_executor()
        # import gearsym and warm the kernel on every worker before timing
        client.run(_warm_dask_worker)
        t0 = time.perf_counter()
        m = map2d(base, "f_av", v1, "omega", v2, periods=periods, transient=transient, executor=ex)
        return m, time.perf_counter() - t0


def _warm_dask_worker() -> float:
    from .sweeps.executors import warm_up

    return warm_up()


def _fmt(v: Any, kind: str = "g") -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    if kind == "s":
        if 0 < v < 1e-3:
            return f"{v:.2e}"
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


def write_report(report: BenchReport, path: str | os.PathLike[str], command: str,
                 figure: str | os.PathLike[str] | None = None) -> Path:
    """Write ``reports/benchmarks.md`` from a run (table, machine, date, command), atomically.

    With a work-precision run in the report its section is added, linking ``figure`` (the PNG
    of :func:`plot_work_precision`) relative to the report.
    """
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
        f"numba {m['numba']}, gearsym {m['gearsym']}; peers: jax {m.get('jax')}, "
        f"diffrax {m.get('diffrax')}",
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
    if report.work_precision is not None:
        rel = None
        if figure is not None:
            rel = os.path.relpath(Path(figure).resolve(), Path(path).resolve().parent)
        lines += work_precision_markdown(report.work_precision, rel)
    if report.comparison is not None:
        from .against import comparison_markdown

        lines += comparison_markdown(report.comparison)
    if report.latency is not None:
        from .latency import latency_markdown

        lines += latency_markdown(report.latency)
    text = "\n".join(lines)
    p = Path(path)
    atomic_write(p, text)
    return p


def _profile_notes(report: BenchReport) -> list[str]:
    """Cost per trajectory sub-step of each workload, from the measured numbers."""
    from .engine.propagator import ORDER, steps_per_period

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
    ] + _bound_notes(by_name.get("kernel-per-period")) + [
        "",
        "Pool start-up (spawned interpreters importing gearsym, about 2 s per worker) is excluded "
        "by starting the pool before timing; Dask adds scheduling and serialisation per chunk.  "
        "All parallel results are bit-identical to the serial run (the checks above).",
    ]
    return out


def to_json_text(report: BenchReport) -> str:
    """``json.dumps`` of :meth:`BenchReport.as_json` (NaN written as null)."""
    return json.dumps(report.as_json(), indent=2, allow_nan=False) + "\n"


def reference_points(loads, n_transient: int, n_periods: int, dps: int = 40):
    """Start points after ``n_transient`` periods from (0, 0) and the mpmath reference after them.

    Returns ``(starts (B, 2), ref (B, n_periods, 2), seconds of the reference)`` with
    ``ref[b, k] = P^{k+1}(starts[b])`` from :func:`gearsym.numeric.reference.precise.precise_poincare`.
    """
    from .engine.flow import run_batch
    from .reference.precise import precise_poincare

    starts = run_batch(list(loads), (0.0, 0.0), n_transient=n_transient, n_record=1).poincare[:, -1]
    t0 = time.perf_counter()
    ref = np.array([[[float(c) for c in pt] for pt in
                     precise_poincare(p, (float(x[0]), float(x[1])), n_periods, dps=dps)[1:]]
                    for p, x in zip(loads, starts)])
    return starts, ref, time.perf_counter() - t0


#: The peer's tolerances in the bench rows (those of the SciPy baseline).
PEER_RTOL, PEER_ATOL = 1e-10, 1e-12
PEER_VARIANTS = (("peer-diffrax", False), ("peer-diffrax-events", True))


def peer_rows(base, vals, n_tr, n_rec, loads, starts, ref, gearsym_seconds, gearsym_err,
              progress, quick, notes) -> list[Workload]:
    """Rows ``peer-diffrax-N`` and ``peer-diffrax-events-N``: the diagram with diffrax.

    ``seconds`` is the run of the ``N``-value diagram (``n_tr`` + ``n_rec`` periods, every value
    of the batch sharded over the cores), ``compile_seconds`` its compilation, ``max_abs_diff``
    the largest difference of the peer's Poincaré points on the periodic attractors ``starts``
    from the mpmath reference ``ref`` (the engine's own is ``gearsym_err``), and ``speedup`` the
    peer's seconds over gearsym's ``gearsym_seconds`` for the same diagram.  Without diffrax the
    rows say "not installed".
    """
    from .reference.peers import diffrax_poincare, peer_versions

    n = len(vals)
    out = []
    versions = peer_versions()
    for name, ev in PEER_VARIANTS:
        row = f"{name}-{n}"
        size = f"{n} values of f_av, {n_tr}+{n_rec} periods, Dopri8 + PID rtol {PEER_RTOL:g}"
        if versions is None:
            out.append(Workload(row, float("nan"), float("nan"), size=size, check="not installed",
                                notes="not installed: pip install 'gearsym[peers]' (jax, diffrax)"))
            continue
        _say(progress, f"{row}: diffrax {versions['diffrax']} on jax {versions['jax']}")
        plist = [base.with_(f_av=float(v)) for v in vals]
        try:
            run = diffrax_poincare(plist, (0.0, 0.0), n_tr, n_rec, rtol=PEER_RTOL, atol=PEER_ATOL,
                                   events=ev)
            acc = diffrax_poincare(list(loads), starts, 0, ref.shape[1], rtol=PEER_RTOL,
                                   atol=PEER_ATOL, events=ev)
        except Exception as exc:  # report, do not lose the other numbers
            notes.append(f"{row} failed: {type(exc).__name__}: {exc}")
            continue
        err = float(np.max(np.abs(acc.points - ref)))
        sp = run.seconds / gearsym_seconds
        ratio = err / gearsym_err if gearsym_err > 0 else float("inf")
        out.append(Workload(
            row, run.seconds, float("nan"), 0.0, None, sp, err,
            "max |peer - mpmath(40 digits)| on the periodic attractors",
            target_speedup=20.0, met=(sp >= 20.0 and ratio >= 1000.0) if not quick else None,
            size=size + f", jit+vmap sharded over {run.devices} CPU devices",
            compile_seconds=run.compile_seconds, workers=run.devices,
            notes=(f"speed-up of gearsym (bifurcation-{n}, {gearsym_seconds:.3f} s) over the peer: "
                   f"{sp:.1f}x (target >= 20x); peer error / gearsym error = {ratio:.3g} (target >= "
                   f"1000); compile {run.compile_seconds:.1f} s (excluded); {_variant_text(ev)}")))
    return out


def _variant_text(events: bool) -> str:
    if events:
        return "Event (u_hi - u, u - u_lo) + optimistix Newton, restart in the new region"
    return "one solve, dead zone as jnp.where"


#: Work-precision settings.  gearsym: (sub-steps per period M, Taylor order K), M >= the
#: default so that the never-miss argument holds; the peers: rtol (atol = rtol / 100).
WP_GEARSYM = ((36, 4), (36, 6), (36, 8), (36, 10), (36, 12), (36, 14), (48, 14))
WP_RTOLS = (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12)
WP_PERIODS = 10
#: Horizon on the chaotic attractor: errors there grow by sensitivity (not the method's), so a
#: short fixed horizon.
WP_CHAOTIC_PERIODS = 3
WP_COPIES = 50


def run_work_precision(quick: bool = False, progress: bool = False, dps: int = 40) -> dict:
    """Error against the mpmath reference vs seconds per trajectory-period, for every method.

    Workload: the three periodic attractors of the bench (f_av 0.08, 0.09, 0.1, start points
    after 300 periods) and the chaotic load f_av = 0.05 (start after 300 periods), each
    integrated ``WP_PERIODS`` periods; the error of a method is the largest difference of its
    Poincaré points from :func:`gearsym.numeric.reference.precise.precise_poincare` at ``dps`` digits: all
    ``WP_PERIODS`` on the periodic attractors (``error_periodic``), the first
    ``WP_CHAOTIC_PERIODS`` on the chaotic one (``error_chaotic``), ``error`` the larger.  Cost: wall seconds
    per trajectory-period, the batched methods (gearsym, diffrax) timed on ``WP_COPIES`` copies of
    the four trajectories (best of 3 for gearsym), SciPy on the four.

    Returns ``{"curves": {method: [{"setting", "error", "seconds_per_period"}, ..]}, ...}``.
    """
    from .reference.baseline import baseline_poincare
    from .engine.flow import run_batch
    from .reference.peers import diffrax_poincare, peer_versions
    from .engine.propagator import build_tables

    base = GearParams()
    rtols = WP_RTOLS[::2] if quick else WP_RTOLS
    copies = 10 if quick else WP_COPIES
    n = WP_PERIODS
    loads = [base.with_(f_av=f) for f in (*PERIODIC_LOADS, CHAOTIC_LOAD)]
    _say(progress, f"work-precision: mpmath reference, {len(loads)} trajectories x {n} periods")
    starts, ref, t_ref = reference_points(loads, 300, n, dps)
    many = loads * copies
    xs = np.tile(starts, (copies, 1))
    per = len(many) * n
    nc = WP_CHAOTIC_PERIODS

    def errors(pts) -> dict:
        d = np.abs(pts[: len(loads)] - ref)
        ep, ec = float(np.max(d[:-1])), float(np.max(d[-1, :nc]))
        return {"error": max(ep, ec), "error_periodic": ep, "error_chaotic": ec}

    curves: dict[str, list] = {}
    for M, K in WP_GEARSYM:
        tab = build_tables(base, steps=M, order=K)
        pts = run_batch(loads, starts, n_transient=0, n_record=n, tables=tab).poincare
        run_batch(many, xs, n_transient=0, n_record=n, tables=tab)  # warm
        best = min(_timed(lambda: run_batch(many, xs, n_transient=0, n_record=n, tables=tab))
                   for _ in range(3))
        curves.setdefault("gearsym", []).append(
            {"setting": f"M={M}, K={K}", **errors(pts), "seconds_per_period": best / per})
    _say(progress, "work-precision: SciPy DOP853 + events")
    for rt in rtols:
        t0 = time.perf_counter()
        pts = np.array([baseline_poincare(p, tuple(x), 1, n, rtol=rt, atol=rt / 100)
                        for p, x in zip(loads, starts)])
        dt = time.perf_counter() - t0
        curves.setdefault("SciPy DOP853 + events", []).append(
            {"setting": f"rtol={rt:g}", **errors(pts), "seconds_per_period": dt / (len(loads) * n)})
    missing = []
    if peer_versions() is None:
        missing = ["diffrax (not installed)"]
    else:
        for label, ev in (("diffrax Dopri8", False), ("diffrax Dopri8 + events", True)):
            _say(progress, f"work-precision: {label}")
            for rt in rtols:
                run = diffrax_poincare(many, xs, 0, n, rtol=rt, atol=rt / 100, events=ev)
                curves.setdefault(label, []).append(
                    {"setting": f"rtol={rt:g}", **errors(run.points),
                     "seconds_per_period": run.seconds / per,
                     "compile_seconds": run.compile_seconds})
    return {"curves": curves, "periods": n, "chaotic_periods": nc, "trajectories": len(loads), "copies": copies,
            "reference_dps": dps, "reference_seconds": t_ref, "missing": missing,
            "loads": [p.f_av for p in loads]}


def _timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def work_precision_verdict(wp: dict, lo: float = 1e-12, hi: float = 1e-6) -> dict:
    """Per peer: at how many of its points with error in [lo, hi] gearsym is cheaper.

    gearsym's cost at a peer point of error e is its cheapest setting with error <= e.

    >>> wp = {"curves": {"gearsym": [{"error": 1e-14, "seconds_per_period": 1e-6}],
    ...                  "p": [{"error": 1e-8, "seconds_per_period": 1e-3}]}}
    >>> work_precision_verdict(wp)["p"]
    {'points': 1, 'gearsym_cheaper': 1}
    """
    g = wp["curves"].get("gearsym", [])
    out = {}
    for name, pts in wp["curves"].items():
        if name == "gearsym":
            continue
        inside = [q for q in pts if lo <= q["error"] <= hi]
        cheaper = 0
        for q in inside:
            costs = [c["seconds_per_period"] for c in g if c["error"] <= q["error"]]
            if costs and min(costs) < q["seconds_per_period"]:
                cheaper += 1
        out[name] = {"points": len(inside), "gearsym_cheaper": cheaper}
    return out


def plot_work_precision(wp: dict, path) -> Path:
    """The work-precision diagram (log-log, one curve per method) as a PNG at ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..fileio import atomic_write

    fig, ax = plt.subplots(figsize=(7.0, 4.8))
    marks = {"gearsym": "o-", "SciPy DOP853 + events": "s--", "diffrax Dopri8": "^-.",
             "diffrax Dopri8 + events": "v:"}
    for name, pts in wp["curves"].items():  # joined in the order of the settings (tolerance)
        ax.loglog([q["seconds_per_period"] for q in pts], [max(q["error"], 1e-17) for q in pts],
                  marks.get(name, "x-"), label=name)
    ax.axhspan(1e-12, 1e-6, color="0.92", zorder=0)
    ax.set_xlabel("wall seconds per trajectory-period")
    ax.set_ylabel("max |Poincaré point - mpmath reference|")
    ax.set_title(f"work-precision, paper model: 3 periodic attractors x {wp['periods']} periods"
                 f" + chaotic f_av={wp['loads'][-1]:g} x {wp['chaotic_periods']} periods", fontsize=9)
    ax.grid(True, which="major", alpha=0.4)
    ax.legend(fontsize=8)
    fig.tight_layout()
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=120)
    plt.close(fig)
    p = Path(path)
    atomic_write(p, buf.getvalue())
    return p


def work_precision_markdown(wp: dict, figure: str | None) -> list[str]:
    """The work-precision section of ``reports/benchmarks.md``: table and what it shows."""
    lines = ["## Work-precision", ""]
    if figure:
        lines += [f"![work-precision diagram]({figure})", ""]
    lines += [f"Error: the largest difference of the Poincaré points from the mpmath reference "
              f"({wp['reference_dps']} digits, {wp['reference_seconds']:.1f} s): "
              f"{wp['periods']} periods on each periodic attractor (f_av "
              f"{', '.join(f'{v:g}' for v in wp['loads'][:-1])}) and the first "
              f"{wp['chaotic_periods']} periods on the chaotic one (f_av {wp['loads'][-1]:g}; "
              f"there errors grow by sensitivity, so the horizon is short and fixed); *error* is the "
              f"larger of the two.  Cost: wall seconds per trajectory-period (the batched "
              f"methods on {wp['copies']} copies of the trajectories, compilation excluded).", "",
              "| method | setting | error | periodic | chaotic | seconds per period |",
              "|---|---|---:|---:|---:|---:|"]
    for name, pts in wp["curves"].items():
        for q in pts:
            lines.append(f"| {name} | {q['setting']} | {q['error']:.2e} | {q['error_periodic']:.2e} "
                         f"| {q['error_chaotic']:.2e} | {q['seconds_per_period']:.3g} |")
    lines.append("")
    for m in wp.get("missing", []):
        lines.append(f"- {m}: no curve")
    g = wp["curves"].get("gearsym", [])
    if g:
        best = min(g, key=lambda q: q["error"])
        lines.append(f"- gearsym: error {min(q['error'] for q in g):.1e} at best ({best['setting']}, "
                     f"{best['seconds_per_period'] * 1e6:.2f} µs per period); from "
                     f"{max(q['error'] for q in g):.1e} at the lowest order.")
    for name, pts in wp["curves"].items():
        if name == "gearsym":
            continue
        best = min(pts, key=lambda q: q["error"])
        lines.append(f"- {name}: smallest error {best['error']:.1e} ({best['setting']}, "
                     f"{best['seconds_per_period'] * 1e6:.0f} µs per period); cheapest "
                     f"{min(q['seconds_per_period'] for q in pts) * 1e6:.0f} µs per period.")
    for name, v in work_precision_verdict(wp).items():
        ok = v["points"] > 0 and v["gearsym_cheaper"] == v["points"]
        lines.append(f"- gearsym vs {name} over errors 1e-12 ... 1e-6: cheaper at "
                     f"{v['gearsym_cheaper']} of the peer's {v['points']} points in that range"
                     + (" (gearsym's curve is below)" if ok else ""))
    lines.append("")
    return lines


#: A load whose motion never leaves the contact region D1 (u > 1, no crossing at all).
NO_IMPACT_LOAD = 0.3
#: Target kernel cost per trajectory-period of the paper model.
KERNEL_TARGET_PER_PERIOD = 1.0e-6


def kernel_profile(base, plist, n_tr, n_rec, kernel_seconds, M, progress=False) -> Workload:
    """Row ``kernel-per-period``: the kernel's cost per trajectory-period and what it is made of.

    Measured: the diagram's kernel time per trajectory-period (best of ``kernel_seconds`` and two
    more runs, over
    ``len(plist) (n_tr + n_rec)`` periods of ``M`` sub-steps); the cost per sub-step of the same
    batch on the no-impact load ``NO_IMPACT_LOAD`` (no crossing: the fast path and the extreme
    steps only, best of 3); and the diagram's crossings per period (a run storing crossings, not
    timed).  The cost per located crossing is then (per period - M x no-crossing cost) / crossings.
    """
    from .engine.flow import run_batch

    B, n = len(plist), n_tr + n_rec
    _say(progress, "kernel profile: no-impact batch, crossings per period")
    quiet = [base.with_(f_av=NO_IMPACT_LOAD)] * B
    x0 = (1.0 + NO_IMPACT_LOAD, 0.0)
    r = run_batch(quiet[:2], x0, n_transient=1, n_record=1, cross_capacity=8)
    t_quiet = min(_timed(lambda: run_batch(quiet, x0, n_transient=n_tr, n_record=n_rec))
                  for _ in range(3))
    ns_quiet = t_quiet / (B * n * M) * 1e9
    kernel_seconds = min(kernel_seconds, *(_timed(lambda: run_batch(plist, (0.0, 0.0), n_transient=n_tr,
                                                                     n_record=n_rec))
                                           for _ in range(2)))
    rc = run_batch(plist, (0.0, 0.0), n_transient=n_tr, n_record=n_rec, cross_capacity=64 * n_rec)
    cpp = float(rc.n_cross.mean()) / n_rec
    per = kernel_seconds / (B * n)
    per_cross = (per - M * ns_quiet * 1e-9) / cpp if cpp > 0 else float("nan")
    return Workload(
        "kernel-per-period", per, float("nan"), target_seconds=KERNEL_TARGET_PER_PERIOD,
        met=per <= KERNEL_TARGET_PER_PERIOD, check="seconds per trajectory-period (kernel)",
        size=f"paper model, the diagram's {B} values, {M} sub-steps per period",
        profile={"per_period": per, "ns_per_substep": per / M * 1e9, "ns_no_crossing": ns_quiet,
                 "crossings_per_period": cpp, "ns_per_crossing": per_cross * 1e9, "substeps": M},
        notes=(f"{per * 1e6:.2f} µs per period = {M} sub-steps x {per / M * 1e9:.0f} ns; with no "
               f"crossing (f_av={NO_IMPACT_LOAD}, {int(r.n_cross.max())} crossings) "
               f"{ns_quiet:.1f} ns per sub-step ({M * ns_quiet / 1e3:.2f} µs per period); the diagram "
               f"has {cpp:.2f} crossings per period (recorded periods), so each located crossing "
               f"costs about {per_cross * 1e9:.0f} ns"))


def _bound_notes(row: Workload | None) -> list[str]:
    """What bounds the kernel's cost per sub-step and per period (an estimate from the code's
    arithmetic, with the row's measured numbers)."""
    from .engine.propagator import ORDER

    if row is None or not row.profile:
        return []
    q = row.profile
    K, M = ORDER, q["substeps"]
    fast_share = M * q["ns_no_crossing"] / (q["per_period"] * 1e9)
    table_kib = 3 * M * (K + 1) * 6 * 8 / 1024
    end_kib = 3 * M * 12 * 8 / 1024
    return [
        "",
        "### The bound",
        "",
        f"Measured (`kernel-per-period`): {q['per_period'] * 1e6:.2f} µs per trajectory-period = "
        f"{M} sub-steps x {q['ns_per_substep']:.0f} ns (target <= "
        f"{KERNEL_TARGET_PER_PERIOD * 1e6:.1f} µs: {'met' if row.met else 'not met'}).  With no "
        f"crossing the same batch costs {q['ns_no_crossing']:.1f} ns per sub-step; the diagram has "
        f"{q['crossings_per_period']:.2f} crossings per period, so a located crossing costs about "
        f"{q['ns_per_crossing']:.0f} ns and the crossings are {100 * (1 - fast_share):.0f} % of the "
        "kernel's time.",
        "",
        "Estimate from the arithmetic.  A fast-path sub-step is one 2x2 affine map (the end state), "
        "two 2-term dot products (u'' at both ends) and three comparisons: about 20 flops on 12 "
        f"doubles of the end-value tables ({end_kib:.0f} KiB for all regions and sub-steps, "
        "L1-resident), with a dependency chain of two fused multiply-adds per sub-step through the "
        "state, i.e. a few ns; what the no-crossing figure adds on top are the sub-steps holding an "
        "extreme of u (u' changes sign, the fast test fails), where the order-"
        f"{K} polynomial is built (4(K+1) = {4 * (K + 1)} multiply-adds from {table_kib:.0f} KiB of "
        "Taylor tables) and bounded.  A crossing sub-step builds the polynomial, brackets the roots "
        "of u'' and u' and of u - boundary by safeguarded Newton (each iteration two Horner "
        f"evaluations of degree {K}, a dependent chain of about 2K multiply-add latencies, "
        "~100 cycles) and restarts the virtual state (Phi(s*), c(s*) by Horner, 6(K+1) "
        "multiply-adds): several hundred ns.  Memory traffic is not the bound (every table a "
        "trajectory touches stays in L1/L2 across the batch); the latency of these dependent "
        "polynomial evaluations at the crossings is.  Cost per period ~ M x (fast) + crossings x "
        "(crossing): halving M would only halve the first term; the 1 µs target needs the crossing "
        "cost itself cut (fewer Newton iterations from a better start, a lower-degree local "
        "polynomial for the root search).",
    ]


# --------------------------------------------------------------------------- the bearing model
#: The n-D model of the bench and of ``gearsym reproduce``'s section beyond the paper: the
#: pinion-gear pair with radial bearing clearances (3 coordinates, 3 clearances, 27 regions).
BEARING_MODEL_FILE = Path(__file__).resolve().parents[1] / "examples" / "bearing_clearance.toml"
#: Used while the shipped example is absent (set to None once it ships).
BEARING_MODEL_FALLBACK: Path | None = None
#: f_av range of the bearing model's bench diagram.
BEARING_FAV = (0.05, 0.25)


def bearing_model():
    """The bearing-clearance model (:data:`BEARING_MODEL_FILE`, else the fallback), or None.

    >>> m = bearing_model()
    >>> m is None or m.structure.n == 3
    True
    """
    import tomllib

    from ..model.toml import model_from_table

    for path in (BEARING_MODEL_FILE, BEARING_MODEL_FALLBACK):
        if path is not None and Path(path).is_file():
            return model_from_table(tomllib.loads(Path(path).read_text())["model"], where=Path(path).name)
    return None


def liouville_rate(model) -> float | None:
    """tr A when it is one constant over every region of the compiled tables (the sum of all 2n
    Lyapunov exponents then equals it on every trajectory), else None.

    >>> liouville_rate(GearParams())
    -0.048
    """
    from ..codegen import compiled
    from ..model.convert import as_model

    m = as_model(model)
    A, _ = compiled(m).tables(m)
    tr = np.trace(A[:, 0], axis1=-2, axis2=-1)
    return float(tr[0]) if np.ptp(tr) <= 1e-14 * max(1.0, abs(tr[0])) else None


def _warm_model(model, seconds: float = 0.3) -> float:
    """Worker task: compile a model's tables and kernel in this process, then wait a little (so
    every pool worker receives one)."""
    from .engine.flow import run_batch

    run_batch(model, np.zeros(2 * model.structure.n), n_transient=0, n_record=1)
    time.sleep(seconds)
    return seconds


def _match_multipliers(a: np.ndarray, b: np.ndarray) -> float:
    """max |a_i - b_pi(i)| over the best pairing (greedy by distance; exact for well-separated sets)."""
    a, b = list(np.asarray(a, complex)), list(np.asarray(b, complex))
    worst = 0.0
    while a:
        d = np.abs(np.subtract.outer(np.array(a), np.array(b)))
        i, j = np.unravel_index(np.argmin(d), d.shape)
        worst = max(worst, float(d[i, j]))
        a.pop(i)
        b.pop(j)
    return worst


def bearing_rows(quick: bool = False, *, progress: bool = False, workers: int = 2,
                 notes: list | None = None) -> list[Workload]:
    """The bench rows of the bearing-clearance model (n = 3, 27 regions).

    * ``bearing-bifurcation-N``: an N-point f_av diagram (1000 points, 300 + 100 periods) on
      ``workers`` processes (target <= 15 s) and its speed-up over the SciPy baseline on the same
      model, estimated from a sample of trajectory-periods (target >= 300x);
    * ``bearing-lyapunov-1e4``: all 6 Lyapunov exponents over 10^4 periods (target <= 2 s), the
      sum's error against the constant Liouville rate tr A (target 1e-9);
    * ``bearing-accuracy``: Poincaré points vs the mpmath reference (target 1e-11), when
      :func:`gearsym.numeric.reference.precise.precise_poincare` takes 2n states (else a note);
    * ``bearing-multipliers``: the 6 Floquet multipliers vs a finite-difference monodromy of the
      SciPy baseline (target 1e-6), when ``baseline.baseline_monodromy`` exists (else a note).

    Returns [] (and a note) when the model file is absent.
    """
    from .reference.baseline import baseline_poincare
    from .sweeps.executors import process_executor
    from .engine.flow import run_batch
    from .maps.lyapunov import exponents_from_sums
    from .engine.propagator import steps_per_period
    from .sweeps.sweep import bifurcation_sweep

    notes = notes if notes is not None else []
    model = bearing_model()
    if model is None:
        notes.append(f"bearing model: {BEARING_MODEL_FILE} not found; its rows were skipped")
        return []
    d = 2 * model.structure.n
    x_rest = np.zeros(d)
    n_tr, n_rec = (300, 100) if not quick else (100, 50)
    nb = 1000 if not quick else 100
    nl = 10_000 if not quick else 1_000
    M = steps_per_period(model)
    W: list[Workload] = []
    vals = np.linspace(*BEARING_FAV, nb)
    _say(progress, f"bearing: warm-up ({model.structure.name}, {M} sub-steps per period)")
    bifurcation_sweep(model, "f_av", vals[:2], transient=1, record=1, lyapunov=True)

    # ---- the SciPy baseline on a sample of the same work (per trajectory-period)
    b_per_period = None
    sample = [model.with_(f_av=float(f)) for f in (vals[nb // 4], vals[3 * nb // 4])]
    n_sample = 20 if not quick else 5
    starts = run_batch(sample, x_rest, n_transient=n_tr, n_record=1).poincare[:, -1]
    try:
        t0 = time.perf_counter()
        b_pts = [baseline_poincare(p, tuple(x), 0, n_sample + 1) for p, x in zip(sample, starts)]
        b_dt = time.perf_counter() - t0
    except InputError as exc:
        notes.append(f"bearing baseline skipped: the SciPy baseline does not take this model ({exc})")
    else:
        b_per_period = b_dt / (len(sample) * n_sample)
        eng = run_batch(sample, starts, n_transient=0, n_record=n_sample).poincare
        agree = float(max(np.max(np.abs(eng[i, :3] - b_pts[i][1:4])) for i in range(len(sample))))
        W.append(Workload("bearing-baseline-sample", b_dt, float("nan"), 0.0, b_dt, 1.0, agree,
                          "max |engine - scipy| over the first 3 periods of the sample",
                          size=f"{len(sample)} x {n_sample} periods after {n_tr}, f_av "
                               f"{[round(p.f_av, 4) for p in sample]}",
                          notes=f"{b_per_period * 1e3:.1f} ms per trajectory-period (reference timing)"))

    # ---- the diagram on `workers` processes
    _say(progress, f"bearing-bifurcation-{nb}: {workers} worker processes")
    with process_executor(workers) as ex:
        list(ex.map(_warm_model, [model] * workers))
        s, dt, peak, rss = _measure(lambda: bifurcation_sweep(model, "f_av", vals, transient=n_tr,
                                                              record=n_rec, executor=ex))
    bs = None if b_per_period is None else b_per_period * nb * (n_tr + n_rec)
    sp = None if bs is None else bs / dt
    tgt = 15.0 if not quick else None
    W.append(Workload(f"bearing-bifurcation-{nb}", dt, peak, rss, bs, sp, None, "",
                      tgt, 300.0, None,
                      met=(dt <= 15.0 and (sp is None or sp >= 300.0)) if not quick else None,
                      size=f"{nb} values of f_av in [{BEARING_FAV[0]}, {BEARING_FAV[1]}], "
                           f"{n_tr}+{n_rec} periods, {workers} workers, {model.structure.name}",
                      substeps=nb * (n_tr + n_rec) * M, workers=workers,
                      notes=("speed-up vs the SciPy baseline estimated from its sample"
                             if sp is not None else "no SciPy baseline for this model: speed-up not measured")
                            + f"; periods detected: {s.summary()['periods_detected']}"))

    # ---- the Lyapunov spectrum
    _say(progress, f"bearing-lyapunov: {d} exponents, {nl} periods")
    rate = liouville_rate(model)
    x_l = starts[0]
    cpu0 = time.process_time()
    res, dt, peak, rss = _measure(lambda: run_batch(sample[0], x_l, n_transient=0, n_record=nl,
                                                    tangent=True, qr=True))
    cpu_l = time.process_time() - cpu0
    ex_ = exponents_from_sums(res.lyap_sums, nl, res.period)[0]
    err = None if rate is None else abs(float(ex_.sum()) - rate)
    W.append(Workload("bearing-lyapunov-1e4" if nl == 10_000 else f"bearing-lyapunov-{nl}", dt,
                      peak, rss, None if b_per_period is None else b_per_period * nl,
                      None if b_per_period is None else b_per_period * nl / dt, err,
                      "|sum of the 6 exponents - tr A|", 2.0 if not quick else None, None, 1e-9,
                      met=(dt <= 2.0 and err is not None and err <= 1e-9) if not quick else
                      (err is not None and err <= 1e-9),
                      size=f"f_av={sample[0].f_av:.4g}, {nl} periods, QR every period",
                      substeps=nl * M,
                      notes=f"{cpu_l:.2f} s CPU; exponents " + ", ".join(f"{v:+.5f}" for v in ex_)
                            + ("" if rate is not None else "; tr A not constant: no invariant check")))

    # ---- accuracy against mpmath (when the reference takes 2n states)
    _say(progress, "bearing-accuracy: Poincaré points vs mpmath")
    from .reference.precise import precise_poincare

    n_acc = 2
    try:
        t0 = time.perf_counter()
        ref = np.array([[[float(c) for c in pt] for pt in
                         precise_poincare(p, [float(v) for v in x], n_acc, dps=40)[1:]]
                        for p, x in zip(sample, starts)])
        t_ref = time.perf_counter() - t0
    except InputError as exc:
        notes.append(f"bearing-accuracy skipped: the mpmath reference does not take this model ({exc})")
    else:
        eng = run_batch(sample, starts, n_transient=0, n_record=n_acc).poincare
        worst = float(np.max(np.abs(eng - ref)))
        W.append(Workload("bearing-accuracy", 0.0, 0.0, 0.0, None, None, worst,
                          "max |engine - mpmath(40 digits)|", None, None, 1e-11, met=worst <= 1e-11,
                          size=f"{len(sample)} states x {n_acc} periods",
                          notes=f"mpmath reference took {t_ref:.2f} s"))

    # ---- multipliers against a finite-difference monodromy of the SciPy baseline
    _say(progress, "bearing-multipliers: vs finite-difference monodromy of the SciPy baseline")
    from .reference import baseline as _bl

    bm = getattr(_bl, "baseline_monodromy", None)
    if bm is None:
        notes.append("bearing-multipliers skipped: gearsym.numeric.reference.baseline has no baseline_monodromy yet")
    else:
        p, x = sample[0], starts[0]
        where = "the state after the transient"
        try:
            from .maps.orbits import find_periodic_orbit

            orb = find_periodic_orbit(p, 1, guess=x)
            if orb.converged:
                x, where = np.asarray(orb.fixed_point, float), "the period-1 fixed point"
        except InputError:
            pass
        mono = run_batch(p, x, n_transient=0, n_record=1, tangent=True).tangent[0]
        mu = np.linalg.eigvals(mono)
        try:
            fd = bm(p, tuple(float(v) for v in x))
        except InputError as exc:
            notes.append(f"bearing-multipliers skipped: baseline_monodromy refused the model ({exc})")
        else:
            fd = np.asarray(getattr(fd, "monodromy", fd), dtype=float)
            diff = _match_multipliers(mu, np.linalg.eigvals(fd))
            W.append(Workload("bearing-multipliers", 0.0, 0.0, 0.0, None, None, diff,
                              "max |multiplier - FD-monodromy multiplier of the SciPy baseline|",
                              None, None, 1e-6, met=diff <= 1e-6,
                              size=f"{d} multipliers of one period from {where}, f_av={p.f_av:.4g}",
                              notes="|mu| = " + ", ".join(f"{abs(m):.4g}" for m in mu)))
    return W
