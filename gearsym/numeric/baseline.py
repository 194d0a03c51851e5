"""SciPy baseline: what a user would write today with ``solve_ivp`` and terminal events.

An independent cross-check of the fast engine and the benchmark it is measured against.  It
integrates eq. (20)-(22),

    x1' = x2,
    x2' = -2 xi x2 - (1 + k1 cos(omega t)) f(x1) + f_av + f_e omega^2 cos(omega t + phi),

region by region with ``scipy.integrate.solve_ivp(method="DOP853", rtol=1e-10, atol=1e-12)`` and
the numpy fields of :func:`gearsym.codegen.numeric_system`.  Each region ``D_r`` has one terminal
event per boundary, ``sigma (x1 - c)`` with ``c = +-1`` and ``sigma`` the sign inside ``D_r``,
``direction = -1`` (it fires only when the trajectory leaves ``D_r``).  After a crossing the
integration restarts in the region the trajectory is heading into: the sign of ``u'``, or in the
degenerate grazing case ``u' = 0`` the sign of ``u''`` (equal in both neighbouring fields, since
``f(+-1) = 0``).

So that the event does not fire again at the restart point (``solve_ivp`` would return the
restart time itself as a root of an event that is exactly zero there), the restart state is put
``RESTART_OFFSET = 1e-14`` inside the new region, far below the tolerances (an initial state
lying exactly on a boundary is treated the same way).

Known limits (deliberately kept: this is the baseline): events are detected from the sign at step
ends only, so an excursion across a boundary and back inside one DOP853 step is missed
(``max_step`` in :func:`baseline_trajectory` reduces the risk); crossing times are as accurate
as the dense output, about the tolerance.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Sequence

import numpy as np
from scipy.integrate import solve_ivp

from ..codegen import compiled
from ..errors import InputError, NumericalFault
from ..model.convert import as_model
from ..model.spec import Model
from ..params import GearParams

__all__ = ["baseline_poincare", "baseline_trajectory", "RTOL", "ATOL"]

RTOL = 1e-10
ATOL = 1e-12
METHOD = "DOP853"
#: Distance by which a restart state is moved into its new region (see module docstring).
RESTART_OFFSET = 1e-14
#: Safety limit on crossings inside one call of the advance loop.
MAX_CROSSINGS_PER_SEGMENT = 100_000

def _make_rhs(f: Callable, p: tuple[float, ...]) -> Callable:
    def rhs(t, x):
        return np.array(f(t, x[0], x[1], *p), dtype=float)

    return rhs


def _make_event(c: float, sigma: float) -> Callable:
    def event(t, x):
        return sigma * (x[0] - c)

    event.terminal = True
    event.direction = -1
    return event


class _System:
    """Per-parameter rhs/event tables of a model (regions are data: index r = 0 .. R-1 from the
    top, the intervals of u between the model's boundary values; for the paper D1, D2, D3)."""

    def __init__(self, params, rtol: float, atol: float, max_step: float):
        model = as_model(params)
        cm = compiled(model)
        self.p = model.values
        self.rhs = [_make_rhs(f, self.p) for f in cm.fields]
        self.bvals = [float(b) for b in cm.bounds(model)]
        R = len(cm.fields)
        #: region r -> ((c, sigma), ..): inside D_r means sigma (x1 - c) > 0
        self.bounds = [tuple([*([(self.bvals[r], 1.0)] if r < R - 1 else []),
                              *([(self.bvals[r - 1], -1.0)] if r > 0 else [])]) for r in range(R)]
        self.events = [[_make_event(c, s) for c, s in self.bounds[r]] for r in range(R)]
        names = [reg.name for reg in cm.symbolic.regions]
        self.subset = {(names.index(ss.source), names.index(ss.target)): ss.name
                       for ss in cm.symbolic.subsets}
        self.rtol, self.atol, self.max_step = rtol, atol, max_step

    def region_of(self, t: float, x: Sequence[float]) -> int:
        """Region containing x; on a boundary, the one the trajectory heads into."""
        u = x[0]
        for b, c in enumerate(self.bvals):
            if u > c:
                return b
            if u == c:
                heading = x[1]
                if heading == 0:  # grazing: u' = 0 exactly, use u'' (equal on both sides there)
                    heading = self.rhs[b + 1](t, x)[1]
                return b if heading > 0 else b + 1
        return len(self.bvals)

    def start(self, t: float, x: np.ndarray) -> tuple[int, np.ndarray]:
        """Initial region, and a state on a boundary moved RESTART_OFFSET into it."""
        r = self.region_of(t, x)
        x = np.array(x, dtype=float)
        for c, sigma in self.bounds[r]:
            if x[0] == c:
                x[0] = c + sigma * RESTART_OFFSET
        return r, x

    def advance(self, r, t, x, t_end, crossings, record=None):
        """Integrate from (t, x) in region r to t_end, switching at every event."""
        n = 0
        while t < t_end:
            sol = solve_ivp(
                self.rhs[r], (t, t_end), x, method=METHOD, rtol=self.rtol, atol=self.atol,
                events=self.events[r], max_step=self.max_step,
            )
            if sol.status == -1:
                raise NumericalFault(f"solve_ivp failed at t={t:.17g}: {sol.message}")
            if record is not None:
                start = 1 if record[0] else 0
                record[0].extend(sol.t[start:].tolist())
                record[1].extend(sol.y[:, start:].T.tolist())
            if sol.status == 0:
                x = sol.y[:, -1]
                t = t_end
                break
            k = next(i for i, te in enumerate(sol.t_events) if len(te))
            te, ye = float(sol.t_events[k][0]), np.array(sol.y_events[k][0], dtype=float)
            c = self.bounds[r][k][0]
            ye[0] = c
            new = self.region_of(te, ye)
            if new != r:
                crossings.append((te, float(ye[0]), float(ye[1]), self.subset[(r, new)]))
            sigma_new = next(s for cc, s in self.bounds[new] if cc == c)
            ye[0] = c + sigma_new * RESTART_OFFSET
            r, t, x = new, te, ye
            n += 1
            if n > MAX_CROSSINGS_PER_SEGMENT:
                raise NumericalFault(f"more than {MAX_CROSSINGS_PER_SEGMENT} crossings before t={t_end:.17g}")
        if not np.all(np.isfinite(x)):
            raise NumericalFault(f"state is not finite at t={t:.17g}")
        return r, t, np.asarray(x, dtype=float)


def _check_params(params: Any) -> None:
    if not isinstance(params, (GearParams, Model)):
        raise InputError(f"params={params!r} is not a GearParams or a Model")


def _real(name: str, v: Any, *, allow_inf: bool = False) -> float:
    if isinstance(v, bool):
        raise InputError(f"{name}={v!r} is not a real number")
    try:
        f = float(v)
    except (TypeError, ValueError):
        raise InputError(f"{name}={v!r} is not a real number") from None
    if math.isnan(f) or (math.isinf(f) and not allow_inf):
        raise InputError(f"{name}={v!r} is not finite")
    return f


def _state(name: str, x: Any) -> np.ndarray:
    try:
        items = list(x)
    except TypeError:
        raise InputError(f"{name}={x!r} must be a pair (u, u')") from None
    if len(items) != 2:
        raise InputError(f"{name}={x!r} must be a pair (u, u'), got {len(items)} components")
    return np.array([_real(f"{name}[{i}]", v) for i, v in enumerate(items)], dtype=float)


def _tol(name: str, v: Any) -> float:
    f = _real(name, v)
    if f <= 0:
        raise InputError(f"{name}={v!r} must be > 0")
    return f


def _count(name: str, v: Any, minimum: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < minimum:
        raise InputError(f"{name}={v!r} must be an integer >= {minimum}")
    return int(v)


def baseline_poincare(
    params: GearParams,
    x0: Sequence[float] = (0.0, 0.0),
    n_transient: int = 300,
    n_record: int = 100,
    theta: float = 0.0,
    *,
    rtol: float = RTOL,
    atol: float = ATOL,
) -> np.ndarray:
    """Stroboscopic Poincaré points of eq. (20)-(22) with ``solve_ivp`` (DOP853) and events.

    Integrates period by period from ``x(t0) = x0``, ``t0 = theta / omega``, ``T = 2 pi / omega``,
    stopping exactly at each ``t_k = t0 + k T`` (computed as ``t0 + k*T``, no accumulated drift).

    Parameters
    ----------
    params : model parameters.
    x0 : initial state ``(u, u')`` at ``t0``.
    n_transient : periods discarded first (>= 0).
    n_record : number of points returned (>= 1).
    theta : phase of the section, ``omega t0 = theta``.
    rtol, atol : solver tolerances (defaults: the baseline's 1e-10 and 1e-12).

    Returns
    -------
    ndarray of shape ``(n_record, 2)``: row ``j`` is ``x(t0 + (n_transient + j) T)``, so
    ``n_transient + n_record - 1`` periods are integrated (row 0 is ``x0`` when n_transient = 0).

    Example
    -------
    >>> from gearsym import GearParams
    >>> pts = baseline_poincare(GearParams(f_av=0.25), (1.25, 0.0), n_transient=0, n_record=2)
    >>> pts.shape, pts[0].tolist()
    ((2, 2), [1.25, 0.0])
    """
    _check_params(params)
    x = _state("x0", x0)
    n_transient = _count("n_transient", n_transient, 0)
    n_record = _count("n_record", n_record, 1)
    th = _real("theta", theta)
    sysm = _System(params, _tol("rtol", rtol), _tol("atol", atol), np.inf)
    T = params.period
    t0 = th / params.omega
    t = t0
    r, x_start = sysm.start(t, x)
    out = np.empty((n_record, 2))
    crossings: list = []
    for k in range(n_transient + n_record):
        if k >= n_transient:
            out[k - n_transient] = x
        if k == n_transient + n_record - 1:
            break
        r, t, x = sysm.advance(r, t, x_start if k == 0 else x, t0 + (k + 1) * T, crossings)
        crossings.clear()
    return out


def baseline_trajectory(
    params: GearParams,
    x0: Sequence[float],
    t0: float,
    t1: float,
    max_step: float = np.inf,
    *,
    rtol: float = RTOL,
    atol: float = ATOL,
) -> dict:
    """Trajectory of eq. (20)-(22) on ``[t0, t1]`` with ``solve_ivp`` (DOP853) and terminal events.

    Parameters
    ----------
    params : model parameters.
    x0 : state ``(u, u')`` at ``t0``.
    t0, t1 : time interval, ``t1 >= t0``.
    max_step : largest solver step (``np.inf``: the solver's choice).
    rtol, atol : solver tolerances (defaults 1e-10, 1e-12).

    Returns
    -------
    dict with ``"t"`` (shape (n,)), ``"x"`` (shape (n, 2)) at the solver's steps and crossing points,
    and ``"crossings"``: a list of ``(t, u, v, subset)`` with ``subset`` one of ``'dD12'``,
    ``'dD21'``, ``'dD23'``, ``'dD32'`` (``dD_ij``: from ``D_i`` into ``D_j``).

    Example
    -------
    >>> from gearsym import PAPER
    >>> tr = baseline_trajectory(PAPER, (1.2, 0.0), 0.0, PAPER.period)
    >>> [c[3] for c in tr["crossings"]][:2], tr["x"].shape[1]
    (['dD12', 'dD21'], 2)
    """
    _check_params(params)
    x = _state("x0", x0)
    a = _real("t0", t0)
    b = _real("t1", t1)
    if b < a:
        raise InputError(f"t1={t1!r} is before t0={t0!r}; need t1 >= t0")
    ms = _real("max_step", max_step, allow_inf=True)
    if ms <= 0:
        raise InputError(f"max_step={max_step!r} must be > 0")
    sysm = _System(params, _tol("rtol", rtol), _tol("atol", atol), ms)
    record: tuple[list, list] = ([a], [x.tolist()])
    crossings: list = []
    r, x_start = sysm.start(a, x)
    sysm.advance(r, a, x_start, b, crossings, record)
    return {"t": np.array(record[0]), "x": np.array(record[1]).reshape(-1, 2), "crossings": crossings}
