"""SciPy baseline: what a user would write today with ``solve_ivp`` and terminal events.

An independent cross-check of the fast engine and the benchmark it is measured against.  It
integrates any model of :mod:`gearsym.model.spec` with n coordinates, state
``x = (q_1 .. q_n, q_1' .. q_n')``; for the paper eq. (20)-(22),

    x1' = x2,
    x2' = -2 xi x2 - (1 + k1 cos(omega t)) f(x1) + f_av + f_e omega^2 cos(omega t + phi),

region by region with ``scipy.integrate.solve_ivp(method="DOP853", rtol=1e-10, atol=1e-12)`` and
the numpy fields of :func:`gearsym.codegen.compiled` (the model's equations; nothing of the
propagator engine is used).  Regions: for n = 1 the intervals of u between the model's boundary
values (D1 the top one); for n > 1 the products of the elements' branches,
``r = sum_e b_e 3^(E-1-e)`` with ``b_e`` = 0 (``+``, delta_e > b+), 1 (gap), 2 (``-``,
delta_e < -b-), ``delta_e = l_e . q``.  Each region ``D_r`` has one terminal event per face,
``sigma (delta_e - c)`` with ``c = b+`` or ``-b-`` (n = 1: ``u - c``) and ``sigma`` the sign
inside ``D_r``, ``direction = -1`` (it fires only when the trajectory leaves ``D_r``).  After a
crossing the integration restarts in the region the trajectory is heading into: the sign of
``delta_e'``, or in the degenerate grazing case ``delta_e' = 0`` the sign of ``delta_e''`` (equal
in both neighbouring fields, since ``g_e`` is continuous and a damping jump is proportional to
``delta_e'``); the initial region is found the same way from the state.

So that the event does not fire again at the restart point (``solve_ivp`` would return the
restart time itself as a root of an event that is exactly zero there), the restart state is put
``RESTART_OFFSET = 1e-14`` inside the new region, far below the tolerances (an initial state
lying exactly on a boundary is treated the same way); for a face whose l_e is a unit vector
(n = 1: u) the coordinate itself is set, else q moves along ``l_e / |l_e|^2``.  A restart state
that already lies beyond another face of its new region (n > 1: a second element crossing at
the same instant, e.g. by symmetry; its event would not fire, the state being past its root)
is switched through that face at once.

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

from ...codegen import compiled
from ...errors import InputError, NumericalFault
from ...labels import CODES_PER_ELEMENT, TRANSITION_OFFSET
from ...model.convert import as_model
from ...model.spec import Model
from ...params import GearParams

__all__ = ["baseline_poincare", "baseline_trajectory", "baseline_monodromy", "RTOL", "ATOL"]

RTOL = 1e-10
ATOL = 1e-12
METHOD = "DOP853"
#: Distance by which a restart state is moved into its new region (see module docstring).
RESTART_OFFSET = 1e-14
#: Safety limit on crossings inside one call of the advance loop.
MAX_CROSSINGS_PER_SEGMENT = 100_000

def _make_rhs(f: Callable, p: tuple[float, ...], n: int) -> Callable:
    if n == 1:
        def rhs(t, x):
            return np.array(f(t, x[0], x[1], *p), dtype=float)
    else:
        def rhs(t, x):
            return np.array(f(t, *x.tolist(), *p), dtype=float)

    return rhs


def _delta_fn(l: np.ndarray) -> Callable:
    """delta(x) = l . q, as a plain component when l is a unit vector (n = 1: x1 itself)."""
    nz = np.flatnonzero(l)
    if len(nz) == 1 and l[nz[0]] == 1.0:
        i = int(nz[0])
        return lambda x: x[i]
    n = len(l)
    return lambda x: float(l @ x[:n])


def _make_event(delta: Callable, c: float, sigma: float) -> Callable:
    def event(t, x):
        return sigma * (delta(x) - c)

    event.terminal = True
    event.direction = -1
    return event


class _Boundary:
    """A face of a region: inside means ``sigma (delta(x) - c) > 0`` with ``delta = l . q``;
    ``target`` is the region across it, ``element`` the element whose branch changes there."""

    __slots__ = ("l", "delta", "c", "sigma", "target", "element")

    def __init__(self, l, c, sigma, target, element):
        self.l = np.asarray(l, dtype=float)
        self.delta = _delta_fn(self.l)
        self.c, self.sigma, self.target, self.element = float(c), float(sigma), target, element


class _System:
    """Per-parameter rhs/event tables of a model (regions are data).

    n = 1: region r = 0 .. R-1 from the top, the intervals of u between the model's boundary
    values (for the paper D1, D2, D3), faces u = c.  n > 1: region
    r = sum_e b_e 3^(E-1-e) with b_e the branch of element e (0 '+' delta > b+, 1 '0' gap,
    2 '-' delta < -b-; a change of branch (old, new) has the subset code 4 e +
    ``TRANSITION_OFFSET[(old, new)]`` of :mod:`gearsym.labels`), faces delta_e = b+ and
    delta_e = -b- (one or two per element).
    """

    def __init__(self, params, rtol: float, atol: float, max_step: float):
        model = as_model(params)
        cm = compiled(model)
        self.n = n = model.structure.n
        self.p = model.values
        self._fields, self._rhs = cm.fields, {}
        R = cm.regions
        if n == 1:
            self.bvals = [float(b) for b in cm.bounds(model)]
            one = np.ones(1)
            self.bounds = [tuple([*([_Boundary(one, self.bvals[r], 1.0, r + 1, -1)] if r < R - 1 else []),
                                  *([_Boundary(one, self.bvals[r - 1], -1.0, r - 1, -1)] if r > 0 else [])])
                           for r in range(R)]
            names = [reg.name for reg in cm.symbolic.regions]
            self.subset = {(names.index(ss.source), names.index(ss.target)): ss.name
                           for ss in cm.symbolic.subsets}
        else:
            L, G = cm.geometry(model)
            E = len(L)
            self.L, self.G = L, G
            self.place = [3 ** (E - 1 - e) for e in range(E)]
            self.bounds = []
            for r in range(R):
                faces = []
                for e in range(E):
                    b, w = (r // self.place[e]) % 3, self.place[e]
                    if b in (1, 2):  # below b+ (gap) or below -b- (back contact): the upper face
                        c = G[e, 0] if b == 1 else -G[e, 1]
                        faces.append(_Boundary(L[e], c, -1.0, r - w, e))
                    if b in (0, 1):  # above b+ (contact) or above -b- (gap): the lower face
                        c = G[e, 0] if b == 0 else -G[e, 1]
                        faces.append(_Boundary(L[e], c, 1.0, r + w, e))
                self.bounds.append(tuple(faces))
            self.subset = {ss.code: ss.name for ss in cm.symbolic.subsets}
        self.events = [[_make_event(f.delta, f.c, f.sigma) for f in self.bounds[r]] for r in range(R)]
        self.rtol, self.atol, self.max_step = rtol, atol, max_step

    def rhs(self, r: int) -> Callable:
        """The solve_ivp right-hand side of region r (its field generated on first use)."""
        f = self._rhs.get(r)
        if f is None:
            f = self._rhs[r] = _make_rhs(self._fields[r], self.p, self.n)
        return f

    def heading(self, r: int, face: _Boundary, t: float, x: np.ndarray) -> float:
        """delta' = l . q' at x; when it is exactly 0 (grazing), delta'' (equal on both sides of
        the face there, since g_e is continuous and the damping jump is proportional to delta')."""
        n = self.n
        d1 = float(face.l @ x[n:])
        if d1 != 0:
            return d1
        return float(face.l @ self.rhs(r)(t, x)[n:])

    def region_of(self, t: float, x: Sequence[float]) -> int:
        """Region containing x; on a boundary, the one the trajectory heads into."""
        x = np.asarray(x, dtype=float)
        if self.n == 1:
            u = x[0]
            for b, c in enumerate(self.bvals):
                if u > c:
                    return b
                if u == c:
                    return b if self.heading(b + 1, self.bounds[b][0], t, x) > 0 else b + 1
            return len(self.bvals)
        n, r = self.n, 0
        delta = self.L @ x[:n]
        for e in range(len(self.L)):
            bp, bm = self.G[e]
            b = 0 if delta[e] > bp else (2 if delta[e] < -bm else 1)
            r += b * self.place[e]
        # on a face: the branch the flow heads into (delta', else delta'', in the gap's field)
        for e in range(len(self.L)):
            for c, up in ((self.G[e, 0], 0), (-self.G[e, 1], 1)):
                if delta[e] == c:
                    w = self.place[e]
                    b = up if self.heading(r, _Boundary(self.L[e], c, 1.0, -1, e), t, x) > 0 else up + 1
                    r += (b - (r // w) % 3) * w
        return r

    def put(self, x: np.ndarray, face: _Boundary, value: float) -> None:
        """Move x (in place) so that delta(x) = value: the one coordinate when l is a unit vector
        (n = 1: u itself), else along l / |l|^2."""
        n = self.n
        nz = np.flatnonzero(face.l)
        if len(nz) == 1 and face.l[nz[0]] == 1.0:
            x[int(nz[0])] = value
        else:
            x[:n] += (value - float(face.l @ x[:n])) * face.l / float(face.l @ face.l)

    def start(self, t: float, x: np.ndarray) -> tuple[int, np.ndarray]:
        """Initial region, and a state on a boundary moved RESTART_OFFSET into it."""
        r = self.region_of(t, x)
        x = np.array(x, dtype=float)
        for face in self.bounds[r]:
            if face.delta(x) == face.c:
                self.put(x, face, face.c + face.sigma * RESTART_OFFSET)
        return r, x

    def switch(self, r: int, face: _Boundary, te: float, ye: np.ndarray, crossings: list) -> int:
        """At face of region r at time te: put ye on it, choose the region the flow heads into,
        record the crossing (if any), move ye RESTART_OFFSET into that region; returns it."""
        self.put(ye, face, face.c)
        # leaving r means sigma delta decreasing; on a tie (delta' = delta'' = 0) the lower side
        h = self.heading(r, face, te, ye)
        new = face.target if ((h > 0) if face.sigma < 0 else (h <= 0)) else r
        if new != r:
            if self.n == 1:
                crossings.append((te, float(ye[0]), float(ye[1]), self.subset[(r, new)]))
            else:
                w = self.place[face.element]
                code = CODES_PER_ELEMENT * face.element + TRANSITION_OFFSET[((r // w) % 3, (new // w) % 3)]
                crossings.append((te, ye.copy(), face.element, code, self.subset[code]))
        self.put(ye, face, face.c + (face.sigma if new == r else -face.sigma) * RESTART_OFFSET)
        return new

    def advance(self, r, t, x, t_end, crossings, record=None):
        """Integrate from (t, x) in region r to t_end, switching at every event."""
        n = 0
        while t < t_end:
            sol = solve_ivp(
                self.rhs(r), (t, t_end), x, method=METHOD, rtol=self.rtol, atol=self.atol,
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
            r = self.switch(r, self.bounds[r][k], te, ye, crossings)
            # faces the restart state is already beyond (n > 1: another element crossing at the
            # same instant, e.g. by symmetry; its event would not fire, being past its root)
            while True:
                out = next((f for f in self.bounds[r] if f.sigma * (f.delta(ye) - f.c) <= 0), None)
                if out is None:
                    break
                r = self.switch(r, out, te, ye, crossings)
                n += 1
                if n > MAX_CROSSINGS_PER_SEGMENT:
                    break
            t, x = te, ye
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


def _state(name: str, x: Any, n: int = 1) -> np.ndarray:
    """The state of an n-coordinate model: 2n reals (q_1 .. q_n, q_1' .. q_n')."""
    what = "a pair (u, u')" if n == 1 else f"2n = {2 * n} numbers (q_1 .. q_{n}, q_1' .. q_{n}')"
    try:
        items = list(x)
    except TypeError:
        raise InputError(f"{name}={x!r} must be {what}") from None
    if len(items) != 2 * n:
        raise InputError(f"{name}={x!r} must be {what}, got {len(items)} components")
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


def _start_state(params: Any, x0: Any) -> np.ndarray:
    n = as_model(params).structure.n
    return np.zeros(2 * n) if x0 is None else _state("x0", x0, n)


def baseline_poincare(
    params: GearParams | Model,
    x0: Sequence[float] | None = None,
    n_transient: int = 300,
    n_record: int = 100,
    theta: float = 0.0,
    *,
    rtol: float = RTOL,
    atol: float = ATOL,
) -> np.ndarray:
    """Stroboscopic Poincaré points of a model with ``solve_ivp`` (DOP853) and events.

    Integrates ``x' = F^(r)(t, x)`` (for the paper eq. (20)-(22)) period by period from
    ``x(t0) = x0``, ``t0 = theta / omega``, ``T = 2 pi / omega``, stopping exactly at each
    ``t_k = t0 + k T`` (computed as ``t0 + k*T``, no accumulated drift); region switching as in
    the module docstring.

    Parameters
    ----------
    params : model parameters (a GearParams, or a Model with any number n of coordinates).
    x0 : initial state at ``t0``, 2n numbers ``(q_1 .. q_n, q_1' .. q_n')`` (``(u, u')`` for
        n = 1); ``None``: rest, ``x0 = 0``.
    n_transient : periods discarded first (>= 0).
    n_record : number of points returned (>= 1).
    theta : phase of the section, ``omega t0 = theta``.
    rtol, atol : solver tolerances (defaults: the baseline's 1e-10 and 1e-12).

    Returns
    -------
    ndarray of shape ``(n_record, 2n)``: row ``j`` is ``x(t0 + (n_transient + j) T)``, so
    ``n_transient + n_record - 1`` periods are integrated (row 0 is ``x0`` when n_transient = 0).

    Example
    -------
    >>> from gearsym import GearParams
    >>> pts = baseline_poincare(GearParams(f_av=0.25), (1.25, 0.0), n_transient=0, n_record=2)
    >>> pts.shape, pts[0].tolist()
    ((2, 2), [1.25, 0.0])
    """
    _check_params(params)
    x = _start_state(params, x0)
    n_transient = _count("n_transient", n_transient, 0)
    n_record = _count("n_record", n_record, 1)
    th = _real("theta", theta)
    sysm = _System(params, _tol("rtol", rtol), _tol("atol", atol), np.inf)
    T = params.period
    t0 = th / params.omega
    t = t0
    r, x_start = sysm.start(t, x)
    out = np.empty((n_record, len(x)))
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
    params: GearParams | Model,
    x0: Sequence[float],
    t0: float,
    t1: float,
    max_step: float = np.inf,
    *,
    rtol: float = RTOL,
    atol: float = ATOL,
) -> dict:
    """Trajectory of a model on ``[t0, t1]`` with ``solve_ivp`` (DOP853) and terminal events.

    Parameters
    ----------
    params : model parameters (a GearParams, or a Model with any number n of coordinates).
    x0 : state at ``t0``, 2n numbers ``(q_1 .. q_n, q_1' .. q_n')`` (``(u, u')`` for n = 1).
    t0, t1 : time interval, ``t1 >= t0``.
    max_step : largest solver step (``np.inf``: the solver's choice).
    rtol, atol : solver tolerances (defaults 1e-10, 1e-12).

    Returns
    -------
    dict with ``"t"`` (shape (m,)), ``"x"`` (shape (m, 2n)) at the solver's steps and crossing
    points, and ``"crossings"`` in time order.  For n = 1 each is ``(t, u, v, subset)`` with
    ``subset`` the name ``dD_ij`` (from ``D_i`` into ``D_j``; for the paper ``'dD12'``,
    ``'dD21'``, ``'dD23'``, ``'dD32'``).  For n > 1 each is ``(t, x, element, code, subset)``:
    ``x`` the state (2n,) on the face ``delta_e = b+`` or ``-b-`` of element ``element``,
    ``code = 4 e + offset`` (offset 0 ``+ -> 0``, 1 ``0 -> +``, 2 ``0 -> -``, 3 ``- -> 0``) and
    ``subset`` its name in :func:`gearsym.symbolic.regions.symbolic_model`.

    Example
    -------
    >>> from gearsym import PAPER
    >>> tr = baseline_trajectory(PAPER, (1.2, 0.0), 0.0, PAPER.period)
    >>> [c[3] for c in tr["crossings"]][:2], tr["x"].shape[1]
    (['dD12', 'dD21'], 2)
    """
    _check_params(params)
    x = _start_state(params, x0)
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
    return {"t": np.array(record[0]), "x": np.array(record[1]).reshape(-1, len(x)),
            "crossings": crossings}


def baseline_monodromy(
    params: GearParams | Model,
    x0: Sequence[float],
    n_periods: int = 1,
    theta: float = 0.0,
    *,
    eps: float = 1e-5,
    rtol: float = 1e-12,
    atol: float = 1e-14,
) -> np.ndarray:
    """Finite-difference monodromy: the Jacobian of the ``n_periods``-period stroboscopic map.

    Column j is the central difference ``(P^N(x0 + eps e_j) - P^N(x0 - eps e_j)) / (2 eps)`` of
    :func:`baseline_poincare` (``N = n_periods``, section phase ``theta``): no tangent equation
    and no saltation matrix, so it is a second method for the engine's monodromy and Floquet
    multipliers.  Its error is ``O(eps^2)`` from the map's curvature plus about
    ``rtol / eps`` from the solver (defaults: ~1e-7); every perturbed start must follow the
    same sequence of crossings (no grazing within ``eps``).

    Parameters
    ----------
    params : model parameters (any number n of coordinates).
    x0 : the state (2n numbers) at ``t0 = theta / omega``.
    n_periods : periods of the map (>= 1).
    theta : phase of the section.
    eps : the difference step (> 0).
    rtol, atol : solver tolerances (tighter than the baseline's defaults).

    Returns
    -------
    ndarray (2n, 2n).

    Example
    -------
    >>> import numpy as np
    >>> from gearsym import GearParams
    >>> M = baseline_monodromy(GearParams(f_av=0.25), (1.25, 0.0))
    >>> M.shape, bool(abs(np.linalg.det(M) - np.exp(-0.048 * GearParams().period)) < 1e-6)
    ((2, 2), True)
    """
    _check_params(params)
    x = _start_state(params, x0)
    n_periods = _count("n_periods", n_periods, 1)
    h = _tol("eps", eps)
    d = len(x)
    J = np.zeros((d, d))
    for j in range(d):
        e = np.zeros(d)
        e[j] = h
        yp = baseline_poincare(params, x + e, 0, n_periods + 1, theta, rtol=rtol, atol=atol)[-1]
        ym = baseline_poincare(params, x - e, 0, n_periods + 1, theta, rtol=rtol, atol=atol)[-1]
        J[:, j] = (yp - ym) / (2 * h)
    return J
