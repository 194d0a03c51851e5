"""The kernels' targets section of the bench report: the bound of a missed target is the run's
arithmetic (sub-steps at the no-impact cost, the least work of a crossing at the unit costs
timed alone), checked here on rows whose numbers are chosen so each bound has a closed form."""

from __future__ import annotations

from gearsym.numeric.bench.targets import least_crossing_ns, least_period_ns, target_lines
from gearsym.numeric.bench.timing import Workload

MICRO = {"poly_builds": 60.0, "bound_tests": 25.0, "newton_iterations": 40.0, "restarts": 150.0}


def _phases(steps, crossings, ns_step, per_crossing, elements=1):
    return {"counts_per_period": {"steps": steps, "crossings": crossings, "poly_builds": 2 * crossings,
                                  "bound_tests": crossings, "newton_iterations": 3 * crossings,
                                  "restarts": crossings},
            "ns_step": ns_step, "step_from": "the no-impact load", "micro_ns": dict(MICRO),
            "ns_per_crossing_subtraction": per_crossing, "elements": elements}


def _rows(per_crossing=500.0):
    q = _phases(36, 2.0, 20.0, per_crossing)
    per = (36 * 20.0 + 2.0 * per_crossing) * 1e-9
    kern = Workload("kernel-per-period", per, float("nan"), target_seconds=1e-6, met=per <= 1e-6,
                    profile={"phases": q})
    periods = 1000 * 400
    serial = Workload("bifurcation-1000-serial", periods * per + 0.5, 0.0, baseline_seconds=2000.0,
                      speedup=2000.0 / (periods * per + 0.5), substeps=36 * periods)
    return {w.name: w for w in (kern, serial)}


def test_least_costs_are_the_sums_of_the_unit_costs():
    q = _phases(36, 2.0, 20.0, 500.0, elements=3)
    assert least_crossing_ns(q, 3) == 3 * 60 + 40 + 150
    assert least_period_ns(q, 3) == 36 * 20 + 2 * (3 * 60 + 40 + 150)


def test_a_crossing_target_below_the_least_work_says_so():
    lines = target_lines(_rows(per_crossing=500.0))
    cross = next(line for line in lines if "located crossing" in line)
    assert "500 ns, not met" in cross and "costs 250 ns" in cross  # 60 + 40 + 150
    assert "250 ns of it is the crossing search's control flow" in cross  # 250 <= 300: reachable
    per = next(line for line in lines if line.startswith("- `kernel-per-period`"))
    # 36 x 20 = 720 ns of sub-steps leave (1000 - 720) / 2 = 140 ns per crossing < 250
    assert "take 720 ns" in per and "leaves 140 ns" in per and "below this design's reach" in per
    assert "least per period is 1220 ns" in per  # 720 + 2 x 250


def test_least_work_takes_the_counted_evaluations_and_turns():
    """With the counts that hold them, the least crossing is the counted structure: 2 evaluations
    per root search (6 iterations over 3 searches) and 0.5 turning sub-steps per crossing (1 over
    2), each a build and a bound test."""
    q = _phases(36, 2.0, 20.0, 500.0)
    q["counts_per_period"].update(root_brackets=3.0, newton_iterations=6.0, steps_poly=1.0)
    assert least_crossing_ns(q) == (1 + 0.5) * 60 + 0.5 * 25 + 2 * 40 + 150
    rows = _rows(per_crossing=500.0)
    rows["kernel-per-period"].profile["phases"]["counts_per_period"].update(
        root_brackets=3.0, newton_iterations=6.0, steps_poly=1.0)
    cross = next(line for line in target_lines(rows) if "located crossing" in line)
    assert "2.00 root evaluations" in cross and "0.50 turning sub-steps" in cross
    assert "costs 332 ns" in cross and "so the target is below" in cross  # 332.5 > 300


def test_a_speed_up_bound_splits_kernel_and_python_time():
    rows = _rows(per_crossing=500.0)
    line = next(line for line in target_lines(rows) if "bifurcation-1000-serial" in line)
    per = rows["kernel-per-period"].seconds
    kern = 400_000 * per  # 0.688 s
    best = 2000.0 / (0.5 + 400_000 * 1220e-9)
    assert f"{2000.0 / (kern + 0.5):,.0f}x, not met" in line
    assert f"takes about {kern:.3g} s" in line and "the Python around it 0.5 s" in line
    assert f"would reach {best:,.0f}x" in line


def test_met_targets_carry_no_bound():
    rows = _rows(per_crossing=100.0)
    cross = next(line for line in target_lines(rows) if "located crossing" in line)
    assert "100 ns, met." in cross and "least" not in cross


def test_a_kernel_row_of_another_mix_scales_the_run_instead():
    """When the kernel row's cost per period would make the run's periods take longer than the
    run itself (its workload is another mix of motions), the bound is the run scaled by that
    mix's least over measured cost, never a speed-up below the measured one."""
    rows = _rows(per_crossing=500.0)
    serial = rows["bifurcation-1000-serial"]
    serial.seconds = 0.4  # faster than 400,000 periods at the kernel row's 1.72 us
    serial.baseline_seconds = 800.0
    serial.speedup = 800.0 / 0.4  # 2,000x: not met
    rows["bifurcation-1000-serial"] = serial
    line = next(line for line in target_lines(rows) if "bifurcation-1000-serial" in line)
    frac = 1220.0 / (36 * 20.0 + 2 * 500.0)  # least / measured per period of the kernel row's mix
    assert "measures another mix" in line and f"({frac:.2f})" in line
    assert f"at most about {800.0 / (0.4 * frac):,.0f}x" in line
