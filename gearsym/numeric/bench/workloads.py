"""The paper-model and general-model rows and :func:`run_bench`, which runs the row groups
(:data:`ROW_GROUPS`, the one place a group is registered: ``gearsym bench --rows``).
"""

from __future__ import annotations

import math
import os
import time
from datetime import datetime, timezone

import numpy as np

from ...errors import InputError
from ...params import GearParams
from .bearing import bearing_rows
from .loads import CHAOTIC_LOAD, GENERAL_MODEL_FILE, KERNEL_TARGET_PER_PERIOD, NO_IMPACT_LOAD, PERIODIC_LOADS, general_model
from .peers import peer_rows, reference_points
from .tables import table_build_rows
from .timing import BenchReport, Workload, best_of, machine_info, measure, say, sleep_warm, timed
from .work_precision import run_work_precision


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
        bearing-clearance model's rows, :func:`bearing_rows`), "latency" (only the start-up
        latency of the CLI, :func:`gearsym.numeric.bench.latency.run_latency`; "all" includes it
        unless ``quick``) or "table-build" (the propagator tables for a new omega,
        :func:`gearsym.numeric.bench.tables.table_build_rows`; "all" includes it).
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
    from ..reference.baseline import baseline_poincare
    from ..sweeps.executors import process_executor, warm_up
    from ..engine.flow import run_batch
    from ..maps.lyapunov import lyapunov_spectrum
    from ..engine.propagator import steps_per_period
    from ..sweeps.sweep import bifurcation_sweep, detect_period, map2d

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
        say(progress, "warm-up (numeric system, numba kernel)")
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
    say(progress, "warm-up (numeric system, numba kernel)")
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
    say(progress, f"baseline: scipy solve_ivp on {len(loads)} trajectories of {n_tr}+{n_rec} periods")
    b_pts, b_times = [], []
    for p in loads:
        # baseline row j = x(t0 + (n_transient + j) T); run_batch's row k = x(t0 + (n_tr + k + 1) T)
        pts, dt, _, _ = measure(lambda p=p: baseline_poincare(p, (0.0, 0.0), n_tr + 1, n_rec), trace=False)
        b_pts.append(pts)
        b_times.append(dt)
    per_traj = float(np.mean(b_times))
    per_period = per_traj / (n_tr + n_rec)  # scipy cost of one forcing period at omega = 0.61
    W.append(Workload("baseline", float(np.sum(b_times)), 0.0, baseline_seconds=float(np.sum(b_times)),
                      speedup=1.0, size=f"{len(loads)} x ({n_tr}+{n_rec}) periods, f_av {PERIODIC_LOADS}",
                      notes=f"{per_traj:.3f} s per trajectory", check="reference timing"))

    # ---- the engine on the same work
    say(progress, "agreement: the engine on the same trajectories")
    res, dt, peak, rss = measure(lambda: run_batch(loads, (0.0, 0.0), n_transient=n_tr, n_record=n_rec))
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
    say(progress, f"bifurcation-{nb}: serial and {workers} workers")
    # timed without tracemalloc (it slows the Python around the kernel); memory from a second run
    # the best of three, as the kernel-only row (one run of half a second is at the mercy of the
    # machine's other jobs: 0.805 s in one run, 0.573 s the least of the same tree's five rounds)
    s, dt = best_of(lambda: bifurcation_sweep(base, "f_av", vals, transient=n_tr, record=n_rec))
    _, _, peak, rss = measure(lambda: bifurcation_sweep(base, "f_av", vals, transient=n_tr, record=n_rec))
    bs = scaled(nb, n_tr + n_rec)
    W.append(Workload(f"bifurcation-{nb}-serial", dt, peak, rss, bs, bs / dt, None, "",
                      3.0 if not quick else None, 1000.0, None,
                      met=(dt <= 3.0 and bs / dt >= 1000) if not quick else None,
                      size=f"{nb} values of f_av in [0.05, 0.1], {n_tr}+{n_rec} periods, 1 process",
                      substeps=nb * (n_tr + n_rec) * M0))
    # the same work straight through the compiled kernel: what the sweep machinery costs on top
    plist = [base.with_(f_av=float(v)) for v in vals]
    dt_k = best_of(lambda: run_batch(plist, (0.0, 0.0), n_transient=n_tr, n_record=n_rec))[1]
    W.append(Workload(f"bifurcation-{nb}-kernel", dt_k, float("nan"), 0.0, bs, bs / dt_k, None, "",
                      size="the same work as one run_batch call (kernel only, 1 process)",
                      notes=f"kernel share of the serial sweep: {100 * dt_k / dt:.0f} %",
                      substeps=nb * (n_tr + n_rec) * M0))
    W.append(kernel_profile(base, plist, n_tr, n_rec, dt_k, M0, progress))
    with process_executor(workers) as ex:
        list(ex.map(sleep_warm, [0.2] * workers))  # start and warm every worker first
        s2, dt, peak, rss = measure(lambda: bifurcation_sweep(base, "f_av", vals, transient=n_tr,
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
    say(progress, f"general-model-bifurcation-{nb}: {gen.structure.name}, {M_gen} sub-steps/period")
    _, dt_g, _, _ = measure(lambda: bifurcation_sweep(gen, "f_av", vals, transient=n_tr, record=n_rec),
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
    say(progress, f"lyapunov: one load, {nl} periods")
    r, dt, peak, rss = measure(lambda: lyapunov_spectrum(base.with_(f_av=CHAOTIC_LOAD), (0.0, 0.0),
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
    say(progress, f"lyapunov-sweep-{nls}")
    s, dt, peak, rss = measure(lambda: bifurcation_sweep(base, "f_av", vals, transient=n_tr,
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
    say(progress, f"map2d-{g1}x{g2}: {workers} worker processes")
    with process_executor(workers) as ex:
        list(ex.map(sleep_warm, [0.2] * workers))
        m, dt, peak, rss = measure(lambda: map2d(base, "f_av", v1, "omega", v2, periods=mp_,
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
    from ..maps.curves import continue_curve

    c_step = 0.001 if not quick else 0.005
    say(progress, f"pd-curve: omega [0.5, 0.8], step {c_step:g}")
    c, dt, peak, rss = measure(lambda: continue_curve(base.with_(omega=0.5), "pd", "omega", 0.5, 0.8, "f_av",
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
        say(progress, f"map2d-{g1}x{g2} on a Dask LocalCluster ({workers} workers)")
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
    say(progress, "accuracy: a few periods vs the mpmath reference (40 digits)")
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


def _dask_map(workers, base, v1, v2, periods, transient):
    from distributed import Client, LocalCluster

    from ..sweeps.sweep import map2d

    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        ex = client.get_executor()
        # import gearsym and warm the kernel on every worker before timing
        client.run(_warm_dask_worker)
        t0 = time.perf_counter()
        m = map2d(base, "f_av", v1, "omega", v2, periods=periods, transient=transient, executor=ex)
        return m, time.perf_counter() - t0


def _warm_dask_worker() -> float:
    from ..sweeps.executors import warm_up

    return warm_up()


def kernel_profile(base, plist, n_tr, n_rec, kernel_seconds, M, progress=False) -> Workload:
    """Row ``kernel-per-period``: the kernel's cost per trajectory-period and what it is made of.

    Measured: the diagram's kernel time per trajectory-period (best of ``kernel_seconds`` and two
    more runs, over
    ``len(plist) (n_tr + n_rec)`` periods of ``M`` sub-steps); the cost per sub-step of the same
    batch on the no-impact load ``NO_IMPACT_LOAD`` (no crossing: the fast path and the extreme
    steps only, best of 3); and the diagram's crossings per period (a run storing crossings, not
    timed).  The cost per located crossing is then (per period - M x no-crossing cost) / crossings.
    The per-phase split from the kernel's counters (``profile["phases"]``) is
    :func:`gearsym.numeric.bench.phases.phase_profile` over the diagram's chunks and two loads.
    """
    from ..engine.flow import run_batch
    from .phases import micro_unit_costs, paper_mixes, phase_profile, split_text

    B, n = len(plist), n_tr + n_rec
    say(progress, "kernel profile: no-impact batch, crossings per period")
    quiet = [base.with_(f_av=NO_IMPACT_LOAD)] * B
    x0 = (1.0 + NO_IMPACT_LOAD, 0.0)
    r = run_batch(quiet[:2], x0, n_transient=1, n_record=1, cross_capacity=8)
    t_quiet = min(timed(lambda: run_batch(quiet, x0, n_transient=n_tr, n_record=n_rec))
                  for _ in range(3))
    ns_quiet = t_quiet / (B * n * M) * 1e9
    kernel_seconds = min(kernel_seconds, *(timed(lambda: run_batch(plist, (0.0, 0.0), n_transient=n_tr,
                                                                     n_record=n_rec))
                                           for _ in range(2)))
    rc = run_batch(plist, (0.0, 0.0), n_transient=n_tr, n_record=n_rec, cross_capacity=64 * n_rec)
    cpp = float(rc.n_cross.mean()) / n_rec
    per = kernel_seconds / (B * n)
    per_cross = (per - M * ns_quiet * 1e-9) / cpp if cpp > 0 else float("nan")
    mix, diagram, no_impact = paper_mixes(base, [p.f_av for p in plist], n_tr, n_rec, progress=progress)
    phases = phase_profile(mix, diagram, B * n, quiet=no_impact)
    phases["micro_ns"] = micro_unit_costs(base)
    return Workload(
        "kernel-per-period", per, float("nan"), target_seconds=KERNEL_TARGET_PER_PERIOD,
        met=per <= KERNEL_TARGET_PER_PERIOD, check="seconds per trajectory-period (kernel)",
        size=f"paper model, the diagram's {B} values, {M} sub-steps per period",
        profile={"per_period": per, "ns_per_substep": per / M * 1e9, "ns_no_crossing": ns_quiet,
                 "crossings_per_period": cpp, "ns_per_crossing": per_cross * 1e9, "substeps": M,
                 "phases": phases},
        notes=(f"{per * 1e6:.2f} µs per period = {M} sub-steps x {per / M * 1e9:.0f} ns; with no "
               f"crossing (f_av={NO_IMPACT_LOAD}, {int(r.n_cross.max())} crossings) "
               f"{ns_quiet:.1f} ns per sub-step ({M * ns_quiet / 1e3:.2f} µs per period); the diagram "
               f"has {cpp:.2f} crossings per period (recorded periods), so each located crossing "
               f"costs about {per_cross * 1e9:.0f} ns; counters: " + split_text(phases)))

