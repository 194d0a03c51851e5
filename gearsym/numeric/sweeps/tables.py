"""The JSON dicts of the sweep results: ``gearsym bifurcation --json`` (with its per-value table)
and ``gearsym map2d --json``, which :meth:`gearsym.face.Bifurcation.to_dict` and
:meth:`gearsym.face.Map.to_dict` return too."""

from __future__ import annotations

import numpy as np


def value_table(s, coordinate: str | None = None) -> dict[str, list]:
    """One entry per computed value (JSON-ready, NaN as null): value, direction, status, period,
    motion, the mean u of the Poincaré points and, with --lyapunov, the exponents.

    For an n-coordinate model also ``element_motion`` (per value, the class of every clearance
    element by name) and ``mean`` of the chosen ``coordinate`` (default the first) under its name.
    """
    def clean(a):
        return [None if isinstance(x, float) and not np.isfinite(x) else x for x in a]

    table = {"value": s.values.tolist(), "direction": [str(d) for d in s.direction],
             "status": [str(x) for x in s.status], "period": s.period.tolist(),
             "motion": [str(m) for m in s.motion], "mean_u": clean(s.points[:, :, 0].mean(axis=1).tolist())}
    if s.element_motion is not None:
        names = [str(e) for e in s.elements]
        table["element_motion"] = [dict(zip(names, (str(c) for c in row))) for row in s.element_motion]
        comp = coordinate or s.state[0]
        table["coordinate"] = comp
        table["mean"] = clean(s.component(comp).mean(axis=1).tolist())
    if s.lyapunov is not None:
        table["lyapunov"] = [clean(row) for row in s.lyapunov.tolist()]
    return table


def sweep_result(s, coordinate: str | None = None, files: dict | None = None) -> dict:
    """The ``gearsym bifurcation --json`` dict of a :class:`~gearsym.numeric.sweeps.results.Sweep`:
    its summary, the sweep mode, the per-value :func:`value_table`, the time and the chunk counts
    (and, when given, the ``files`` the command wrote)."""
    timing = s.meta["timing"]
    out = {**s.summary(), "sweep": s.meta["sweep"]}
    if files is not None:
        out["files"] = files
    out.update({"table": value_table(s, coordinate), "seconds": round(timing["seconds"], 4),
                "chunks": {k: timing[k] for k in ("chunks_total", "chunks_computed", "chunks_resumed",
                                                  "chunks_corrupt")}})
    return out


def map_result(m, files: dict | None = None) -> dict:
    """The ``gearsym map2d --json`` dict of a :class:`~gearsym.numeric.sweeps.results.Map2D`: its
    summary and time (and, when given, the ``files`` the command wrote)."""
    out = dict(m.summary())
    if files is not None:
        out["files"] = files
    out["seconds"] = round(m.meta["timing"]["seconds"], 4)
    return out
