"""The kernels' speed targets read off one ``gearsym bench`` run: for each, the figure measured,
met or not, and -- for one missed -- what bounds it, from the kernels' counters and their phases
timed alone (:mod:`gearsym.numeric.bench.phases`).

The targets (issue 24): the serial 1000-value paper diagram at least 2,500x the SciPy baseline
and the bearing-clearance diagram (2 workers) at least 1,500x; a located crossing at most 300 ns
in the one-coordinate kernel and 1 µs in the n-D kernel; 1 µs per trajectory-period
(``kernel-per-period``'s own target).  The bound of each is arithmetic on the run's numbers:

* a trajectory-period costs at least its sub-steps at the no-impact cost (``M c_step``) plus,
  per located crossing, the least work a crossing does in these kernels at the unit costs timed
  alone (:func:`least_crossing_ns`): build the polynomial of the sub-step (one per element in the
  n-D kernel), the root search's evaluations (as many as the counters give per search: its stop
  needs an evaluation next to the root, so a search from the bracket's secant point takes two),
  restart the virtual state, and the sub-steps between crossings where the motion turns (u'
  changes sign there, so the fast path cannot take them: a polynomial and its bound each; the
  counters' polynomial sub-steps without a crossing);
* a speed-up is the baseline's seconds over the run's; the run's seconds are the kernel's plus
  the Python around it (the difference of the serial row and the kernel-only row), so the most
  it can reach is the baseline over (that Python time + the kernel at its least).
"""

from __future__ import annotations

import math

#: Speed-up targets over the SciPy baseline: (row, least speed-up, the kernel row of its work).
SPEEDUP_TARGETS = (("bifurcation-1000-serial", 2500.0, "kernel-per-period"),
                   ("bearing-bifurcation-1000", 1500.0, "bearing-kernel-per-period"))
#: Cost targets for a located crossing, ns: (kernel row, most ns, which kernel).
CROSSING_TARGETS_NS = (("kernel-per-period", 300.0, "one-coordinate"),
                       ("bearing-kernel-per-period", 1000.0, "n-D"))


def _phases(row) -> dict | None:
    q = (row.profile or {}) if row is not None else {}
    q = q.get("phases", q if "unit_ns" in q else None)
    return q if q and q.get("micro_ns") else None


def least_work(q: dict) -> tuple[float, float]:
    """(root evaluations per search, turning sub-steps per crossing) from the counters of ``q``:
    Newton iterations per root bracket (at least 1) and polynomial sub-steps without a crossing
    per crossing; (1, 0) where the counts do not hold them.

    >>> least_work({"counts_per_period": {"crossings": 2.0, "root_brackets": 2.5,
    ...             "newton_iterations": 5.0, "steps_poly": 1.6}})
    (2.0, 0.8)
    """
    cpp = q.get("counts_per_period", {})
    c = cpp.get("crossings", 0.0)
    it = cpp["newton_iterations"] / cpp["root_brackets"] if cpp.get("root_brackets") else 1.0
    turns = cpp["steps_poly"] / c if c and "steps_poly" in cpp else 0.0
    return max(1.0, it), turns


def least_crossing_ns(q: dict, elements: int = 1) -> float:
    """The least a located crossing costs at the unit costs timed alone: ``elements`` polynomial
    builds (the crossing sub-step's, one per element the n-D kernel cannot prove inside), the root
    search's evaluations, one restart, and per turning sub-step a polynomial build and a bound
    test (:func:`least_work`).

    >>> least_crossing_ns({"micro_ns": {"poly_builds": 60.0, "newton_iterations": 40.0,
    ...                                 "restarts": 100.0, "bound_tests": 25.0}}, elements=2)
    260.0
    """
    mu = q["micro_ns"]
    it, turns = least_work(q)
    return ((elements + turns) * mu["poly_builds"] + turns * mu["bound_tests"]
            + it * mu["newton_iterations"] + mu["restarts"])


def least_period_ns(q: dict, elements: int = 1) -> float:
    """The least a trajectory-period costs: its sub-steps at the no-impact cost and its located
    crossings at :func:`least_crossing_ns`."""
    cpp = q["counts_per_period"]
    return cpp["steps"] * q["ns_step"] + cpp["crossings"] * least_crossing_ns(q, elements)


def _per_crossing(q: dict) -> str:
    cpp, mu = q["counts_per_period"], q["micro_ns"]
    c = cpp["crossings"]
    words = {k: k.replace("_", " ") for k in mu}
    counts = ", ".join(f"{cpp[k] / c:.2f} {words[k]}" for k in mu)
    units = ", ".join(f"{words[k]} {v:.0f} ns" for k, v in mu.items())
    timed = sum(cpp[k] * v for k, v in mu.items()) / c
    return (f"per located crossing the counters give {counts}, {timed:.0f} ns at the unit costs "
            f"timed alone ({units})")


def target_lines(by_name: dict) -> list[str]:
    """Markdown lines: one bullet per target with the measured figure, met or not, and for a missed
    one what bounds it (``by_name``: the run's workloads by name)."""
    out: list[str] = []
    for name, most, kind in CROSSING_TARGETS_NS:
        q = _phases(by_name.get(name))
        if q is None:
            continue
        E = int(q.get("elements", 1))
        got = q["ns_per_crossing_subtraction"]
        least = least_crossing_ns(q, E)
        line = (f"- a located crossing of the {kind} kernel (`{name}`, by the counters: the time less "
                f"the sub-steps at {q['ns_step']:.0f} ns each, {q['step_from']}, over the crossings "
                f"counted) <= "
                f"{most:.0f} ns: {got:.0f} ns, {'met' if got <= most else 'not met'}")
        if got > most:
            it, turns = least_work(q)
            line += (f"; {_per_crossing(q)}; the least a crossing does here ({E} polynomial "
                     f"build{'s' if E > 1 else ''}, {it:.2f} root evaluations (the counters' per "
                     f"search), one restart, {turns:.2f} turning sub-steps with a build and a bound "
                     f"each) costs {least:.0f} ns"
                     + (", so the target is below what this design can reach" if least > most else
                        f", so {got - least:.0f} ns of it is the crossing search's control flow "
                        f"and extra work, not the least work (the counts above)"))
        out.append(line + ".")
    q = _phases(by_name.get("kernel-per-period"))
    row = by_name.get("kernel-per-period")
    if q is not None and row is not None and row.target_seconds:
        target = row.target_seconds * 1e9
        got = row.seconds * 1e9
        cpp = q["counts_per_period"]
        floor = cpp["steps"] * q["ns_step"]
        budget = (target - floor) / cpp["crossings"] if cpp["crossings"] else math.inf
        least = least_crossing_ns(q)
        line = (f"- `kernel-per-period` <= {target / 1e3:.1f} µs: {got / 1e3:.2f} µs, "
                f"{'met' if got <= target else 'not met'}")
        if got > target:
            line += (f"; its {cpp['steps']:.0f} sub-steps at the no-impact cost take {floor:.0f} ns, "
                     f"which leaves {budget:.0f} ns for each of its {cpp['crossings']:.2f} crossings, "
                     + (f"less than the least a crossing costs ({least:.0f} ns): below this design's "
                        f"reach (its least per period is {least_period_ns(q):.0f} ns)" if budget < least
                        else f"above the least a crossing costs ({least:.0f} ns)"))
        out.append(line + ".")
    for name, most, kname in SPEEDUP_TARGETS:
        row, krow = by_name.get(name), by_name.get(kname)
        if row is None or row.speedup is None or not math.isfinite(row.speedup):
            continue
        line = (f"- `{name}` >= {most:,.0f}x the SciPy baseline: {row.speedup:,.0f}x, "
                f"{'met' if row.speedup >= most else 'not met'}")
        q = _phases(krow)
        if row.speedup < most and q is not None and row.baseline_seconds:
            need = row.baseline_seconds / most
            periods = row.substeps / q["counts_per_period"]["steps"] if row.substeps else None
            if periods:
                workers = max(1, int(row.workers or 1))
                E = int(q.get("elements", 1))
                kern = periods * krow.seconds / workers
                least = periods * least_period_ns(q, E) * 1e-9 / workers
                line += (f"; it needs {need:.3g} s for the {periods:,.0f} trajectory-periods "
                         f"({workers} worker{'s' if workers > 1 else ''})")
                if kern <= row.seconds:
                    rest = row.seconds - kern
                    best = row.baseline_seconds / (rest + least)
                    line += (f"; the kernel at `{kname}`'s cost takes about {kern:.3g} s of the "
                             f"{row.seconds:.3g} s, the Python around it {rest:.3g} s, and with the "
                             f"kernel at its least ({least:.3g} s) the run would reach {best:,.0f}x")
                else:
                    # the kernel row's workload has another mix of motions (its cost per period
                    # would exceed the whole run): scale the run by that mix's least / measured
                    frac = least / kern
                    best = row.baseline_seconds / (row.seconds * frac)
                    line += (f"; `{kname}` measures another mix of motions (at its cost per "
                             f"period these periods would take {kern:.3g} s, more than the run's "
                             f"{row.seconds:.3g} s), so the bound scales the run by that mix's "
                             f"least over measured cost ({frac:.2f}): at most about {best:,.0f}x")
        out.append(line + ".")
    return out
