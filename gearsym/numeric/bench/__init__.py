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
* ``bearing-ns-curve`` -- the same for the bearing-clearance model's Neimark-Sacker curve in
  (omega, f_av), from omega = 0.61 to both ends of [0.5, 0.8]
  (:func:`gearsym.numeric.bench.bearing.ns_curve_row`), its check the complex pair's distance
  from the unit circle;
* ``accuracy`` -- a few periods from a point on each periodic attractor against
  :func:`gearsym.numeric.reference.precise.precise_poincare` at 40 digits.

Memory: ``peak_mib`` is the :mod:`tracemalloc` peak of Python allocations in this process
(numpy buffers included) during the workload; ``rss_delta_mib`` is the growth of the process'
maximum resident set size (``resource.getrusage(RUSAGE_SELF).ru_maxrss``), which only moves when
a new high is reached.  Worker processes are not included in either.

``quick=True`` runs smaller sizes of the same workloads (the baseline is still measured).

The package by concern: :mod:`~gearsym.numeric.bench.workloads` (the paper and general-model rows
and :func:`run_bench`, with the row groups in one table, :data:`ROW_GROUPS`),
:mod:`~gearsym.numeric.bench.loads` (the models and loads), :mod:`~gearsym.numeric.bench.bearing`
(the bearing-clearance model's rows), :mod:`~gearsym.numeric.bench.peers` (the library peers),
:mod:`~gearsym.numeric.bench.work_precision`, :mod:`~gearsym.numeric.bench.tables` (the propagator-table
builds), :mod:`~gearsym.numeric.bench.timing` (rows, report,
machine info, measuring one workload) and :mod:`~gearsym.numeric.bench.report` (table, JSON,
Markdown).  The work-precision figure is :func:`gearsym.plotting.bench.plot_work_precision`.
"""

from __future__ import annotations

from .bearing import BEARING_MODEL_FILE, bearing_model, bearing_rows, liouville_rate
from .loads import GENERAL_MODEL_FILE, general_model
from .peers import peer_rows
from .report import format_table, to_json_text, write_report
from .tables import table_build_rows
from .timing import BenchReport, Workload, machine_info
from .work_precision import run_work_precision, work_precision_verdict
from .workloads import ROW_GROUPS, run_bench

__all__ = ["Workload", "BenchReport", "run_bench", "machine_info", "format_table", "write_report",
           "to_json_text", "ROW_GROUPS", "general_model", "GENERAL_MODEL_FILE", "bearing_model",
           "bearing_rows", "BEARING_MODEL_FILE", "liouville_rate", "peer_rows", "run_work_precision",
           "work_precision_verdict", "table_build_rows"]
