"""The kernels' cost per phase from their counters (issue 24 item 1): the per-phase split of the
rows ``kernel-per-period`` (paper model, one-coordinate kernel) and ``bearing-kernel-per-period``
(bearing-clearance model, n-D kernel).

Method (a least-squares fit over workloads with different mixes).  Each workload is one
``run_batch`` call: chunks of the row's diagram in order of f_av (their motions, hence their mixes
of fast sub-steps, polynomial sub-steps and crossings, differ) plus, for the paper, a load without
impact and the chaotic load (the bearing model: a load without impact started on its orbit).  Each is run once with ``counters=True`` (the counting
specialisation: the counts, and its time, reported as the counting overhead) and ``rounds`` times
plain (the workloads alternate within a round; the best time is kept).  The plain time of
workload w is modelled as ``T_w = sum_p n_wp c_p`` over the phases p of :data:`PHASES`: a sub-step
(the end-value work every sub-step does), a bound test (with the polynomial build before it), a
Newton iteration (one Horner evaluation pair inside a root bracket) and a located crossing (its
restart of the virtual state, the polynomial of the early-exit test after it, its row).  Counts
that move in lockstep cannot be told apart by any fit over workloads -- polynomial builds are
bound tests plus early exits, early exits and restarts follow the crossings one for one -- so
each such group is one phase and its unit cost is the group's.  The unit costs ``c_p >= 0`` come from a non-negative least-squares fit with the
columns scaled to unit norm (:func:`fit_phase_costs`); the relative residual of the fit and the
condition number of the scaled count matrix are in the row.  When a workload without impact is
among them (both models'), the sub-step cost is taken from it alone (its time over its sub-steps,
as the bench's subtraction estimate) and only the other phases are fitted, to the times less the
sub-steps.  The workloads' mixes are alike (every chunk of a diagram has about the same Newton
iterations and bound tests per crossing), so the fit resolves the phases only when the condition
number is small: above :data:`RESOLVED_CONDITION` the row gives the measured sub-step cost and
the cost per located crossing (the rest of the time over the crossings) and says the split is
not resolved, instead of printing unit costs a fit cannot determine.  The split per period is the diagram's counts per period times the unit costs; a located
crossing costs what its restarts and the extra polynomial work of the crossing sub-steps cost,
reported as ``(T - steps c_step) / crossings`` next to the fitted figures.
"""

from __future__ import annotations

import time

import numpy as np

from .timing import Workload, say, timed

#: The phases of the cost model, names of ``BatchResult.counters``.
PHASES = ("steps", "bound_tests", "newton_iterations", "crossings")

#: Largest condition number of the scaled count matrix at which the fitted unit costs are printed.
RESOLVED_CONDITION = 30.0


def fit_phase_costs(counts, seconds) -> tuple[np.ndarray, float]:
    """Unit costs c >= 0 (seconds per count, one per column) with ``counts @ c ~ seconds``, by
    non-negative least squares on unit-norm columns; and the relative residual
    ``|counts @ c - seconds| / |seconds|``.

    >>> c, res = fit_phase_costs([[10, 1], [10, 3], [20, 1]], [12e-9, 16e-9, 22e-9])
    >>> [round(float(v) * 1e9, 6) for v in c], res < 1e-12
    ([1.0, 2.0], True)
    """
    from scipy.optimize import nnls

    A = np.asarray(counts, dtype=float)
    y = np.asarray(seconds, dtype=float)
    scale = np.linalg.norm(A, axis=0)
    scale[scale == 0.0] = 1.0
    ys = float(np.linalg.norm(y)) or 1.0
    x, _ = nnls(A / scale, y / ys)
    c = x / scale * ys
    return c, float(np.linalg.norm(A @ c - y) / ys)


def measure_mixes(batches, rounds: int = 3) -> dict:
    """Counts and times of ``batches``, a list of (label, params list, x0, n_transient, n_record).

    Returns {"labels", "counts" (W, len(PHASES)), "crossings" (W,), "all_counts" (list of the
    counter dicts), "plain" (W,) best plain seconds, "counting" (W,) seconds of the counted run}.
    """
    from ..engine.flow import run_batch

    all_counts, t_count = [], []
    # compile (or load) the counting specialisation before its run is timed
    _, plist, x0, _, _ = batches[0]
    run_batch(plist[:1], x0 if np.ndim(x0) == 1 else np.asarray(x0)[:1], n_transient=1, n_record=1,
              counters=True)
    for _, plist, x0, n_tr, n_rec in batches:
        t0 = time.perf_counter()
        r = run_batch(plist, x0, n_transient=n_tr, n_record=n_rec, counters=True)
        t_count.append(time.perf_counter() - t0)
        all_counts.append(r.counters)
    best = [np.inf] * len(batches)
    for _ in range(rounds):
        for i, (_, plist, x0, n_tr, n_rec) in enumerate(batches):
            best[i] = min(best[i], timed(lambda: run_batch(plist, x0, n_transient=n_tr, n_record=n_rec)))
    return {"labels": [b[0] for b in batches],
            "counts": np.array([[c[p] for p in PHASES] for c in all_counts], dtype=float),
            "crossings": np.array([c["crossings"] for c in all_counts], dtype=float),
            "all_counts": all_counts, "plain": np.array(best), "counting": np.array(t_count)}


def phase_profile(mix: dict, diagram: list[int], periods: float, quiet: int | None = None) -> dict:
    """The per-phase split of the workloads ``diagram`` (indices into ``mix``; their sum is the
    row's diagram) over ``periods`` trajectory-periods: unit costs (ns), ns per period per phase,
    counts per period, the fit residual and condition, the counting overhead and the cost of a
    crossing.  ``quiet``: index of a workload without impact that fixes the sub-step cost."""
    A, y = mix["counts"], mix["plain"]
    if quiet is not None:
        c0 = float(y[quiet] / A[quiet, 0])
        rows = [i for i in range(len(y)) if i != quiet]
        rest, res = fit_phase_costs(A[rows, 1:], y[rows] - A[rows, 0] * c0)
        c = np.concatenate([[c0], rest])
        fitted = A[rows, 1:]
    else:
        c, res = fit_phase_costs(A, y)
        fitted = A
    scale = np.linalg.norm(fitted, axis=0)
    scale[scale == 0.0] = 1.0
    cond = float(np.linalg.cond(fitted / scale))
    n = mix["counts"][diagram].sum(axis=0)
    T = float(mix["plain"][diagram].sum())
    cross = float(mix["crossings"][diagram].sum())
    totals = {k: sum(mix["all_counts"][i][k] for i in diagram) for k in mix["all_counts"][0]}
    return {
        "unit_ns": {p: float(v * 1e9) for p, v in zip(PHASES, c)},
        "ns_per_period": {p: float(v * k * 1e9 / periods) for p, v, k in zip(PHASES, c, n)},
        "counts_per_period": {k: v / periods for k, v in totals.items()},
        "fit_residual": res,
        "fit_condition": cond,
        "resolved": cond <= RESOLVED_CONDITION,
        "ns_step": float(c[0] * 1e9),
        "step_from": "the no-impact load" if quiet is not None else "the fit, unresolved as the rest",
        "fit_workloads": len(mix["labels"]),
        "measured_ns_per_period": T * 1e9 / periods,
        "model_ns_per_period": float(n @ c) * 1e9 / periods,
        "counting_overhead": float(mix["counting"][diagram].sum() / T),
        "ns_per_crossing_fit": float(c[PHASES.index("crossings")] * 1e9),
        "ns_polynomial_work_per_crossing": float((n[1:] @ c[1:]) * 1e9 / cross) if cross else float("nan"),
        "ns_per_crossing_subtraction": float((T - n[0] * c[0]) * 1e9 / cross) if cross else float("nan"),
    }


def micro_text(q: dict) -> str:
    """The phases timed alone (``q["micro_ns"]``, :func:`micro_unit_costs`) times the counts per
    period, against the time per period beyond the sub-steps; "" without them."""
    mu = q.get("micro_ns")
    if not mu:
        return ""
    cpp = q["counts_per_period"]
    parts = ", ".join(f"{k} {cpp[k]:.2f} x {v:.0f} ns = {cpp[k] * v:.0f} ns" for k, v in mu.items())
    beyond = q["measured_ns_per_period"] - cpp["steps"] * q["ns_step"]
    tot = sum(cpp[k] * v for k, v in mu.items())
    return (f"; timed alone (latency loops of the kernel's helpers): {parts}, together {tot:.0f} ns of "
            f"the {beyond:.0f} ns per period beyond the sub-steps (the rest: the crossing search's other "
            f"Horner evaluations, extremes, rows)")


def split_text(q: dict) -> str:
    """One line of the split for a row's notes."""
    return _split_text(q) + micro_text(q)


def _split_text(q: dict) -> str:
    per = q["ns_per_period"]
    cpp = q["counts_per_period"]
    counts = (f"counts per period: {cpp['steps']:.0f} sub-steps (fast {cpp['steps_fast']:.2f}, "
              f"polynomial without crossing {cpp['steps_poly']:.2f}, with crossing {cpp['steps_cross']:.2f}), "
              f"{cpp['poly_builds']:.2f} polynomial builds, {cpp['bound_tests']:.2f} bound tests, "
              f"{cpp['root_brackets']:.2f} root brackets, {cpp['newton_iterations']:.2f} Newton iterations, "
              f"{cpp['restarts']:.2f} restarts, {cpp['saltations']:.2f} saltations")
    head = (f"{counts}; fit over {q['fit_workloads']} workloads (condition {q['fit_condition']:.0f}, "
            f"residual {100 * q['fit_residual']:.1f} %): ")
    if not q["resolved"]:
        return (head + f"the mixes do not separate the phases, so no unit costs; a sub-step costs "
                f"{q['ns_step']:.0f} ns (from {q['step_from']}) and the rest of the time is {q['ns_per_crossing_subtraction']:.0f} ns "
                f"per located crossing ({cpp['crossings']:.2f} per period, measured "
                f"{q['measured_ns_per_period']:.0f} ns per period); counting costs "
                f"{q['counting_overhead']:.2f}x the plain run")
    parts = ", ".join(f"{p} {cpp[p]:.2f} x {q['unit_ns'][p]:.0f} ns = {per[p]:.0f} ns" for p in PHASES)
    return (head + f"{parts}; model {q['model_ns_per_period']:.0f} ns vs "
            f"measured {q['measured_ns_per_period']:.0f} ns; sub-steps fast {cpp['steps_fast']:.2f}, "
            f"polynomial without crossing {cpp['steps_poly']:.2f}, with crossing "
            f"{cpp['steps_cross']:.2f}; {cpp['crossings']:.2f} crossings per period, each "
            f"{q['ns_per_crossing_fit']:.0f} ns itself (fit) and {q['ns_per_crossing_subtraction']:.0f} ns "
            f"with all the polynomial work (time less the fitted sub-steps, per crossing); counting costs "
            f"{q['counting_overhead']:.2f}x the plain run")


def paper_mixes(base, vals, n_tr, n_rec, chunks: int = 8, progress: bool = False) -> tuple[dict, list[int], int]:
    """The paper's workloads: the diagram over ``vals`` in ``chunks`` chunks, the no-impact load
    and the chaotic load (as many trajectories as a chunk); returns (mix, the diagram's indices,
    the no-impact load's index)."""
    from .loads import CHAOTIC_LOAD, NO_IMPACT_LOAD

    say(progress, "kernel per-phase split: counted and plain runs of the diagram's chunks")
    parts = np.array_split(np.asarray(vals, dtype=float), chunks)
    batches = [(f"f_av {p[0]:.4g}..{p[-1]:.4g}", [base.with_(f_av=float(v)) for v in p], (0.0, 0.0), n_tr, n_rec)
               for p in parts]
    k = len(parts[0])
    batches.append(("no impact", [base.with_(f_av=NO_IMPACT_LOAD)] * k, (1.0 + NO_IMPACT_LOAD, 0.0), n_tr, n_rec))
    batches.append(("chaotic", [base.with_(f_av=CHAOTIC_LOAD)] * k, (0.0, 0.0), n_tr, n_rec))
    return measure_mixes(batches), list(range(chunks)), chunks


def bearing_kernel_row(model, vals, n_tr, n_rec, M, chunks: int = 8, progress: bool = False) -> Workload:
    """Row ``bearing-kernel-per-period``: the n-D kernel's cost per trajectory-period (serial,
    one process) on ``vals`` of the bearing diagram and its per-phase split (chunks of ``vals``)."""
    from ..maps.orbits import find_periodic_orbit
    from .loads import BEARING_NO_IMPACT_LOAD

    say(progress, "bearing-kernel-per-period: counted and plain runs of the diagram's chunks")
    x0 = np.zeros(2 * model.structure.n)
    parts = np.array_split(np.asarray(vals, dtype=float), chunks)
    batches = [(f"f_av {p[0]:.4g}..{p[-1]:.4g}", [model.with_(f_av=float(v)) for v in p], x0, n_tr, n_rec)
               for p in parts]
    # the no-impact load, started on its period-1 orbit: its time over its sub-steps is the
    # sub-step cost (used only if the run really crosses nothing)
    quiet_p = model.with_(f_av=BEARING_NO_IMPACT_LOAD)
    orb = find_periodic_orbit(quiet_p, 1)
    batches.append(("no impact", [quiet_p] * len(parts[0]), orb.fixed_point, n_tr, n_rec))
    mix = measure_mixes(batches)
    periods = len(vals) * (n_tr + n_rec)
    quiet = chunks if orb.converged and mix["crossings"][chunks] == 0 else None
    q = phase_profile(mix, list(range(chunks)), periods, quiet=quiet)
    q["micro_ns"] = micro_unit_costs_nd(model)
    q["elements"] = len(model.structure.element_names)
    per = q["measured_ns_per_period"] * 1e-9
    q.update(per_period=per, substeps=M)
    return Workload(
        "bearing-kernel-per-period", per, float("nan"), check="seconds per trajectory-period (n-D kernel)",
        size=f"{model.structure.name}, {len(vals)} values of f_av in [{vals[0]:.4g}, {vals[-1]:.4g}], "
             f"{n_tr}+{n_rec} periods, {M} sub-steps per period, 1 process",
        substeps=M, profile=q,  # seconds is per period: so are its sub-steps
        notes=f"{per * 1e6:.1f} µs per period = {M} sub-steps x {per / M * 1e9:.0f} ns; " + split_text(q))


def micro_unit_costs(base, n: int = 200_000) -> dict:
    """Second method for the one-coordinate kernel: the unit cost (ns) of each phase timed alone,
    the kernel's own compiled helpers in a loop whose iterations depend on each other (as the
    kernel's do: latency, not throughput), on the model's tables; the best of 3 per phase.
    ``poly_builds`` :func:`kernel._coef_rows`, ``bound_tests`` :func:`kernel._range_inside`,
    ``newton_iterations`` one :func:`kernel._gtaylor` (what an iteration of the one-coordinate
    kernel's Halley search evaluates), ``restarts``
    :func:`kernel._virtual_state`."""
    from ..engine.propagator import build_tables

    tab = build_tables(base)
    loops = _micro_loops()
    K = tab.order
    ct = np.zeros((tab.phi_t.shape[0], tab.steps, K + 1, 2))
    urow = np.zeros((tab.phi_t.shape[0], tab.steps, 3, K + 1))
    urow[:, :, :2] = tab.phi_t[:, :, :, 0, :].transpose(0, 1, 3, 2)
    uc = np.empty(K + 1)
    args = {"poly_builds": (urow, K, n, uc), "bound_tests": (uc, K, tab.h, n),
            "newton_iterations": (uc, K, tab.h, n),
            "restarts": (tab.phi_t, ct, K, tab.h, n, np.empty((2, 2)), np.empty(2))}
    return _time_loops(loops, args, n)


def micro_unit_costs_nd(model, n: int = 20_000) -> dict:
    """:func:`micro_unit_costs` for the n-D kernel on ``model``'s tables (d = 2n): ``poly_builds``
    one element's deflection polynomial :func:`kernel_nd._delta_poly` (the kernel builds one per
    element it cannot prove inside), ``bound_tests`` :func:`kernel._range_inside` (the same
    helper as the one-coordinate kernel's) and ``newton_iterations`` one :func:`kernel._gtaylor`
    pass (the n-D kernel's Newton iteration evaluates g and g' by Horner instead: the same
    dependent chain of K multiply-adds), ``restarts`` what a located crossing's restart evaluates: the crossing state
    (Phi(s*) and c(s*) of the old region, :func:`kernel_nd._mat_at`, :func:`kernel_nd._vec_at`),
    the same of the new region and the d x d solve for the new virtual state
    (:func:`kernel_nd._solve`)."""
    from ..engine.propagator import build_tables

    tab = build_tables(model)
    loops = _micro_loops_nd()
    R, M, K1, d = tab.phi_t.shape[0], tab.phi_t.shape[1], tab.phi_t.shape[2], tab.phi_t.shape[3]
    K = K1 - 1
    E = len(model.structure.element_names)
    Lp, Lc = np.zeros((R, M, E, d, K1)), np.zeros((R, M, E, K1))
    Lp[:, :, :, :, :] = tab.phi_t[:, :, None, :, 0, :].transpose(0, 1, 2, 4, 3)  # any numbers of the tables' size
    ct = np.ascontiguousarray(tab.phi_t[:, :, :, :, 0])
    dc = np.empty(K1)
    for k in range(K1):
        dc[k] = (-0.3) ** k / (k + 1)
    args = {"poly_builds": (Lp, Lc, K, n, dc),
            "bound_tests": (dc, K, tab.h, n),
            "newton_iterations": (dc, K, tab.h, n),
            "restarts": (tab.phi_t, ct, K, tab.h, n, np.empty((d, d)), np.empty(d),
                         np.empty((d, 1)), np.empty((d, d)))}
    return _time_loops(loops, args, n)


def _time_loops(loops: dict, args: dict, n: int) -> dict:
    """ns per iteration of each latency loop (``n`` iterations), compiled and warmed first, the
    best of 3."""
    out = {}
    for name, f in loops.items():
        f(*args[name])  # compile, warm
        out[name] = min(timed(lambda: f(*args[name])) for _ in range(3)) / n * 1e9
    return out


def _micro_loops_nd() -> dict:
    from numba import njit

    from ..engine.kernel_nd import _delta_poly, _mat_at, _solve, _vec_at

    shared = _micro_loops()  # the bound test and the root iteration are the same helpers

    @njit
    def poly(Lp, Lc, K, n, dc):
        M = Lp.shape[1]
        y = np.full(Lp.shape[3], 0.1)
        for i in range(n):
            _delta_poly(Lp, Lc, 1, i % M, K, y, 0, dc)
            y[0] = 0.1 + dc[K] * 1e-300
        return y[0]

    @njit
    def restart(phi_t, ct, K, h, n, P, cv, rhs, work):
        M, d = phi_t.shape[1], P.shape[0]
        u = 1.0
        for i in range(n):
            s = 0.5 * h + u * 1e-300
            _mat_at(phi_t, 1, i % M, K, s, P)
            _vec_at(ct, 1, i % M, K, s, cv)
            _mat_at(phi_t, 2, i % M, K, s, P)
            _vec_at(ct, 2, i % M, K, s, cv)
            for a in range(d):
                rhs[a, 0] = cv[a] + P[a, 0]
            _solve(P, rhs, work)
            u = rhs[0, 0]
        return u

    return {"poly_builds": poly, "bound_tests": shared["bound_tests"],
            "newton_iterations": shared["newton_iterations"], "restarts": restart}


def _micro_loops() -> dict:
    from numba import njit

    from ..engine.kernel import _coef_rows, _gtaylor, _range_inside, _virtual_state

    @njit
    def poly(urow, K, n, uc):
        y0, M = 0.1, urow.shape[1]
        for i in range(n):
            _coef_rows(urow, 1, i % M, y0, 0.2, K, uc)
            y0 = 0.1 + uc[K] * 1e-300
        return y0

    @njit
    def bound(uc, K, h, n):
        acc = 0.0
        for _ in range(n):
            if _range_inside(uc, K, 0.5 * h + acc * 1e-300, h, -1.0, 1.0):
                acc += 1.0
        return acc

    @njit
    def newton(uc, K, h, n):
        s = 0.5 * h
        for _ in range(n):
            g, g1, g2, g3 = _gtaylor(uc, K, s, 0, 0.3)
            s = 0.5 * h + (g + g1 + g2 + g3) * 1e-300
        return s

    @njit
    def restart(phi_t, ct, K, h, n, P, cv):
        u, M = 1.0, phi_t.shape[1]
        for i in range(n):
            y0, y1, det = _virtual_state(phi_t, ct, 1, i % M, K, 0.5 * h + u * 1e-300, 1.0, 0.1, P, cv)
            u = y0 + y1
        return u

    return {"poly_builds": poly, "bound_tests": bound, "newton_iterations": newton, "restarts": restart}
