"""The design chart: motion class, period and lambda1 on a grid of two parameters, with the region
boundaries drawn from continued grazing, period-doubling and fold loci.

Cells come from :func:`gearsym.numeric.sweeps.sweep.map2d` (the attractor from (0, 0): its period, its
largest Lyapunov exponent lambda1 and its motion class).  A cell is ``chaotic`` when lambda1 >
:data:`CHAOS_THRESHOLD`, else its motion class (``no-impact`` / ``single-sided`` /
``double-sided``).  The boundaries are not read off the cell colours: on ``loci`` rows of the
second parameter the period-1 orbit is continued in the first
(:func:`gearsym.numeric.maps.continuation.continue_orbit`), and its located grazing, period-doubling
and fold values are the points of the boundary curves, chained row to row by nearest value.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...errors import InputError
from ...model.convert import check_parameter

#: lambda1 above this (per unit time) marks a cell chaotic.
CHAOS_THRESHOLD = 1e-3


@dataclass
class RegimeChart:
    """Result of :func:`regime_chart`: axes, per-cell regime/period/lambda1, boundary events."""

    param: str
    values1: np.ndarray
    param2: str
    values2: np.ndarray
    base: Any
    regime: np.ndarray
    period: np.ndarray
    lyapunov: np.ndarray
    events: list = field(default_factory=list)
    messages: list = field(default_factory=list)
    #: Two-parameter curves (``--curves``): CurveResult objects, each started at a boundary the
    #: first locus row located and continued in param2 across the plane; None when not asked.
    two_param: list | None = None

    def curves(self, kind: str) -> list:
        """Boundary curves of one event type: the events of consecutive rows chained by nearest
        first-parameter value (within a fifth of its range); each curve an (m, 2) array."""
        rows = sorted({e["value2"] for e in self.events if e["type"] == kind})
        span = float(np.ptp(self.values1)) or 1.0
        curves: list = []
        for v2 in rows:
            pts = sorted(e["value"] for e in self.events if e["type"] == kind and e["value2"] == v2)
            free = list(range(len(curves)))
            for p in pts:
                best = None
                for ci in free:
                    last = curves[ci][-1]
                    if last[1] != v2 and abs(last[0] - p) < 0.2 * span and (
                            best is None or abs(last[0] - p) < abs(curves[best][-1][0] - p)):
                        best = ci
                if best is None:
                    curves.append([(p, v2)])
                else:
                    curves[best].append((p, v2))
                    free.remove(best)
        return [np.array(c) for c in curves if len(c) > 1]

    def to_dict(self) -> dict:
        """JSON-ready dict: axes, the regime/period/lambda1 grids (rows = param), events."""
        from .response import _num

        names, counts = np.unique(self.regime, return_counts=True)
        return {"param": self.param, "values": self.values1.tolist(), "param2": self.param2,
                "values2": self.values2.tolist(), "regime": self.regime.tolist(),
                "period": self.period.astype(int).tolist(),
                "lambda1": [[_num(x) for x in row] for row in self.lyapunov],
                "regime_counts": {str(k): int(c) for k, c in zip(names, counts)},
                "events": self.events, "messages": self.messages,
                "params": _as_dict(self.base),
                **({"curves": [c.to_dict() for c in self.two_param]} if self.two_param is not None else {})}


def _as_dict(base) -> dict:
    from ...model.convert import as_model

    return as_model(base).as_dict()


def classify(motion: str, lambda1: float) -> str:
    """The regime of a cell: ``chaotic`` when lambda1 > CHAOS_THRESHOLD, else the motion class.

    >>> classify("single-sided", 0.02), classify("single-sided", -0.02)
    ('chaotic', 'single-sided')
    >>> classify("mesh single-sided, stop no-contact", -0.02)
    'mesh single-sided, stop no-contact'
    """
    if np.isfinite(lambda1) and lambda1 > CHAOS_THRESHOLD:
        return "chaotic"
    if " " in motion:  # a model of several elements: its classes by element, "mesh single-sided, ..."
        return motion
    return motion if motion in ("no-impact", "single-sided", "double-sided") else "other"


def regime_chart(base, param: str, values1, param2: str, values2, *, periods: int = 200,
                 transient: int = 200, loci: int = 5, step: float = 0.02, executor=None,
                 progress: bool | None = False, curves=()) -> RegimeChart:
    """Regime chart of ``base`` over (param, param2) (module docstring); ``loci`` rows of the
    second parameter carry the continued boundaries (0: none).

    ``curves`` (kinds among ``pd``, ``fold``, ``ns``, ``grazing``): at every event of such a kind
    that the first locus row (param2 = its smallest value) located, a two-parameter curve
    (:func:`gearsym.numeric.maps.curves.continue_curve`, started from that event) is continued in
    param2 up to its largest value -- the boundary exact instead of joined row by row; a curve
    that stops short keeps its status (turned-back / lost / max-points) and a message says so.

    >>> from gearsym import GearParams
    >>> c = regime_chart(GearParams(), "omega", [0.55, 0.6], "f_av", [0.6], periods=20,
    ...                  transient=50, loci=0)
    >>> c.regime.tolist()
    [['no-impact'], ['no-impact']]
    """
    from ..maps.continuation import continue_orbit
    from .sweep import map2d

    check_parameter(base, param, "--param")
    check_parameter(base, param2, "--param2")
    if param == param2:
        raise InputError(f"--param and --param2 are both {param!r}; give two different parameters")
    v1, v2 = np.asarray(values1, float), np.asarray(values2, float)
    m = map2d(base, param, v1, param2, v2, periods=periods, transient=transient, executor=executor,
              progress=progress)
    lam = m.largest
    regime = np.empty(m.period.shape, dtype=object)
    for i in range(v1.size):
        for j in range(v2.size):
            regime[i, j] = classify(str(m.motion[i, j]), float(lam[i, j]))
    from ..maps.curves import EVENT_OF_KIND, KINDS

    curves = tuple(curves or ())
    bad = [k for k in curves if k not in KINDS]
    if bad:
        raise InputError(f"--curves {','.join(bad)}: each must be one of {', '.join(KINDS)}")
    if curves and not (loci and v1.size > 1 and v2.size > 1):
        raise InputError("--curves needs --loci >= 1 and two or more values of each parameter")
    events, messages = [], []
    first_row: list = []
    if loci and v1.size > 1 and v1[0] != v1[-1]:
        rows = np.unique(np.linspace(v2.min(), v2.max(), min(int(loci), v2.size))) if v2.size > 1 else v2
        for r in rows:
            b = base.with_(**{param2: float(r), param: float(v1[0])})
            try:
                res = continue_orbit(b, param, float(v1[0]), float(v1[-1]), step=step)
            except InputError as exc:
                messages.append(f"{param2}={r:g}: {exc}")
                continue
            if res.message:
                messages.append(f"{param2}={r:g}: {res.message}")
            if r == rows[0]:
                first_row = [e for e in res.events if not e.detail.get("outside-range")]
            for e in res.events:
                if e.type in ("grazing", "period-doubling", "fold") and not e.detail.get("outside-range"):
                    d = {"type": e.type, "value": float(e.value), "value2": float(r), "period": int(e.period)}
                    if e.type == "grazing":
                        d.update(mapping_before=e.detail.get("mapping_before"),
                                 mapping_after=e.detail.get("mapping_after"))
                    events.append(d)
    two = None
    if curves:
        from ..maps.curves import continue_curve

        two = []
        r0, r1 = float(v2.min()), float(v2.max())
        for kind in curves:
            for e in (e for e in first_row if e.type == EVENT_OF_KIND[kind]):
                b = base.with_(**{param2: r0, param: float(e.value)})
                try:
                    c = continue_curve(b, kind, param2, r0, r1, param, event=e, period=e.period)
                except InputError as exc:
                    messages.append(f"{kind} curve from {param}={e.value:.6g}: {exc}")
                    continue
                if c.message:
                    messages.append(f"{kind} curve from {param}={e.value:.6g}: {c.status}: {c.message}")
                two.append(c)
    return RegimeChart(param, v1, param2, v2, base, regime.astype(str), m.period, lam, events, messages, two)
