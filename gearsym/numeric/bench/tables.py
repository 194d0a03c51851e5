"""The propagator-table rows: wall seconds of building the tables for a new omega (paper and
bearing models), the cost an omega sweep pays per point, with Liouville's formula as the check.
"""

from __future__ import annotations

import math
import resource
import time

import numpy as np

from ...params import GearParams
from .bearing import bearing_model, liouville_rate
from .timing import Workload, say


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
    from ..engine.propagator import build_tables

    out = []
    for name, model in (("table-build", GearParams()), ("bearing-table-build", bearing_model())):
        if model is None:
            continue
        say(progress, f"{name}: {builds} new omegas")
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
