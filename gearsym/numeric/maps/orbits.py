"""Periodic orbits by shooting, their Floquet multipliers, and the basic-mapping chain rule (42).

A period-n orbit is a fixed point of the n-th stroboscopic iterate: ``G(x) = P^n(x) - x = 0``.
Newton's method uses ``DG = M - I`` with the monodromy ``M = DP^n`` from the tangent dynamics
(saltation applied at every crossing); a backtracking line search on ``|G|`` makes it converge
from poor guesses.  The Floquet multipliers are the eigenvalues of M,

    mu_{1,2} = (tr M +- sqrt(tr^2 M - 4 det M)) / 2      (paper eq. (43)),

and ``mu1 mu2 = det M = exp(int tr A dt) prod det S_i`` (Liouville with saltation, derived for each
model by :mod:`gearsym.symbolic.liouville`); for the paper's model tr A_r = -2 xi in every region and
S = I, so ``det M = exp(-2 xi n T)``.

For a model with n coordinates the state is ``x = (q_1 .. q_n, q_1' .. q_n')``, M is 2n x 2n and
its 2n eigenvalues are the multipliers (their product is the same invariant, tr A_r from the
region tables along the orbit's crossings).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ... import defaults as D
from ...errors import InputError
from ...codegen import compiled
from ..engine.liouville import expected_log_det
from ...params import GearParams
from ...model.convert import as_model
from ...labels import COL_CODE, COL_T, COL_X
from ...status import NOT_CONVERGED, OK, STATUS_CROSS_OVERFLOW
from ..engine.flow import (
    _check_count,
    _check_state,
    cycle_name,
    model_labels,
    motion_of,
    run_batch,
    simulate,
    state_names,
)
from .poincare import DiscreteSystem, StroboscopicMap, section_jacobian

#: A multiplier within this distance of -1, +1 or (as a complex pair) of the unit circle is flagged.
FLAG_TOL = 2e-2


@dataclass(frozen=True)
class PeriodicOrbit:
    """A period-n orbit of the stroboscopic map (see :func:`find_periodic_orbit`).

    Attributes: period n, fixed_point (the state (q_1 .. q_n, q_1' .. q_n'); (u, u') for the
    paper's model), multipliers (2n, complex, by decreasing modulus), monodromy (2n x 2n), converged, residual |P^n(x) - x|, iterations, stable (all |mu| < 1),
    flags (subset of "period-doubling", "fold", "neimark-sacker"), mapping (P_i structure; for
    n > 1 the sequence of boundary subsets crossed), motion class (for n > 1 of every clearance
    element), crossings of one period, status ("ok", "not-converged", "diverged"),
    minimal_period: the smallest d dividing n with P^d(x*) = x* (:func:`minimal_period`); smaller
    than ``period`` when the shooting found a shorter orbit traversed n/d times.
    """

    params: GearParams
    period: int
    fixed_point: np.ndarray
    multipliers: np.ndarray
    monodromy: np.ndarray
    converged: bool
    residual: float
    iterations: int
    stable: bool
    flags: tuple[str, ...]
    mapping: str
    motion: str
    crossings: np.ndarray
    status: str
    message: str = field(default="")
    expected_determinant: float = field(default=float("nan"))
    minimal_period: int = field(default=0)

    @property
    def moduli(self) -> np.ndarray:
        """|mu| of every Floquet multiplier, decreasing (the orbit is stable when all are < 1)."""
        return np.abs(self.multipliers)

    @property
    def determinant(self) -> float:
        """det M; equals :attr:`expected_determinant` (the derived Liouville invariant)."""
        return float(np.linalg.det(self.monodromy))

    def to_dict(self) -> dict:
        """The ``gearsym orbit --json`` schema."""
        return {
            "period": self.period,
            "minimal_period": self.minimal_period or self.period,
            "converged": self.converged,
            "status": self.status,
            "residual": self.residual,
            "iterations": self.iterations,
            "fixed_point": self.fixed_point.tolist(),
            "multipliers": [[float(m.real), float(m.imag)] for m in self.multipliers],
            "moduli": [float(abs(m)) for m in self.multipliers],
            "stable": self.stable,
            "flags": list(self.flags),
            "determinant": self.determinant,
            "expected_determinant": self.expected_determinant,
            "mapping": self.mapping,
            "motion": self.motion,
            "message": self.message,
            "params": self.params.as_dict(),
            **self._element_crossings(),
        }

    def _element_crossings(self) -> dict:
        """``{"crossings": [...]}`` of one period, each with its element, side and direction,
        for a model of several elements or coordinates (the paper's form keeps its schema)."""
        model = as_model(self.params)
        lab = model_labels(model.structure)
        if lab.paper_form:
            return {}
        return {"crossings": lab.crossings(self.crossings)}


def floquet_multipliers(monodromy) -> np.ndarray:
    """Eigenvalues of a 2x2 monodromy matrix by eq. (43), sorted by decreasing modulus.

    >>> floquet_multipliers(np.diag([0.5, -2.0]))
    array([-2. +0.j,  0.5+0.j])
    """
    M = np.asarray(monodromy, dtype=float)
    if M.shape != (2, 2):
        ev = np.linalg.eigvals(M).astype(complex)
        return ev[np.lexsort((-ev.imag, -np.abs(ev)))]
    tr = M[0, 0] + M[1, 1]
    det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
    disc = complex(tr * tr - 4 * det)
    sq = np.sqrt(disc)
    mu = np.array([(tr + sq) / 2, (tr - sq) / 2], dtype=complex)
    return mu[np.argsort(-np.abs(mu), kind="stable")]


def stability_flags(mu, tol: float = FLAG_TOL) -> tuple[str, ...]:
    """Which bifurcation the multipliers are near: a real one near -1 (PD) or +1 (fold), a
    complex pair near the unit circle (NS); any number of multipliers.

    >>> stability_flags([0.99j + 0.1, -0.99j + 0.1, -0.995, 0.2])
    ('period-doubling', 'neimark-sacker')
    """
    flags = []
    mu = np.asarray(mu, dtype=complex)
    cplx = np.abs(mu.imag) > 1e-12
    real = mu[~cplx].real
    if np.any(np.abs(real + 1) < tol):
        flags.append("period-doubling")
    if np.any(np.abs(real - 1) < tol):
        flags.append("fold")
    if np.any(np.abs(np.abs(mu[cplx]) - 1) < tol):
        flags.append("neimark-sacker")
    return tuple(flags)


def fixed_point(system: DiscreteSystem, x, *, tol: float = 1e-11, max_iter: int = 60):
    """Newton with backtracking on G(x) = P(x) - x for any :class:`DiscreteSystem` P.

    DG = DP - I with DP the system's Jacobian (for a stroboscopic map the monodromy, saltation
    included); the step is halved until |G| decreases.  Returns (x, DP(x), status, |G|,
    iterations) with status "ok" when |G| <= tol, "not-converged", or the system's own fault.

    >>> from gearsym.numeric.maps.poincare import StroboscopicMap
    >>> x, M, status, res, it = fixed_point(StroboscopicMap(GearParams(f_av=0.25)), (1.3, 0.0))
    >>> status, bool(res <= 1e-11)
    ('ok', True)
    """
    x = np.asarray(x, dtype=float).copy()
    it = 0
    status = NOT_CONVERGED
    y, M, st = system.step(x, tangent=True)
    G = y - x
    res = float(np.linalg.norm(G))
    eye = np.eye(x.size)
    while it < max_iter:
        if st != OK:
            status = st
            break
        if res <= tol:
            status = OK
            break
        it += 1
        try:
            dx = np.linalg.solve(M - eye, -G)
        except np.linalg.LinAlgError:
            dx = -G
        lam = 1.0
        while True:
            xn = x + lam * dx
            yn, Mn, stn = system.step(xn, tangent=True)
            Gn = yn - xn
            rn = float(np.linalg.norm(Gn))
            if stn == OK and (rn < res * (1 - 1e-4 * lam) or lam < 1e-4):
                break
            lam *= 0.5
        x, y, M, st, G, res = xn, yn, Mn, stn, Gn, rn
    return x, M, status, res, it
def _from_close_returns(params, P, x_end, period: int, theta: float, tol: float, max_iter: int):
    """Newton from the close returns of the motion after ``x_end`` (the transient's end, where
    Newton did not converge): the ORBIT_RETURN_TRIES points x_i of the next ORBIT_RETURN_WINDOW
    Poincare points with the smallest |x_(i+period) - x_i|, nearest first (a motion still
    chaotic passes close to the periodic orbits it shadows; a settled one returns exactly).
    Returns (x, M, status, residual, iterations, i, |x_(i+period) - x_i|) of the first that
    converges, or None."""
    tr = simulate(params, x_end, transient=0, periods=D.ORBIT_RETURN_WINDOW, theta=theta)
    X = np.asarray(tr.poincare, dtype=float)
    if len(X) <= period:
        return None
    dist = np.linalg.norm(X[period:] - X[:-period], axis=1)
    for i in np.argsort(dist, kind="stable")[:D.ORBIT_RETURN_TRIES]:
        if not np.isfinite(dist[i]):
            break
        x, M, status, res, it = fixed_point(P, X[i], tol=tol, max_iter=max_iter)
        if status == OK:
            return x, M, status, res, it, int(i), float(dist[i])
    return None


def minimal_period(points, x, tol: float) -> int:
    """The smallest d with |P^d(x) - x| <= tol, from ``points[k] = P^(k+1)(x)`` (k = 0..n-1).

    Only divisors d of n = len(points) qualify (a period-n point returns after n periods); n when
    no smaller one does.

    >>> minimal_period([[2.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 0.0]], [1.0, 0.0], 1e-12)
    2
    """
    pts = np.asarray(points, dtype=float)
    x = np.asarray(x, dtype=float)
    n = len(pts)
    for d in range(1, n):
        if n % d == 0 and float(np.linalg.norm(pts[d - 1] - x)) <= tol:
            return d
    return n


def find_periodic_orbit(
    params: GearParams,
    period: int = D.ORBIT_PERIOD,
    guess=None,
    *,
    theta: float = 0.0,
    tol: float = D.ORBIT_TOL,
    max_iter: int = 60,
    transient: int = D.ORBIT_TRANSIENT,
) -> PeriodicOrbit:
    """Shoot for a period-``period`` orbit of the stroboscopic map.

    Without ``guess`` the start is the point reached after ``transient`` periods from rest (the
    zero state), and where Newton does not converge from there, the closest returns of the
    motion after it (:func:`_from_close_returns`; the message then says which start converged);
    ``guess`` is a state of 2n numbers (q_1 .. q_n, q_1' .. q_n').  The 2n Floquet
    multipliers are the eigenvalues of M, and ``expected_determinant`` is the derived Liouville
    invariant ``det M = exp(int tr A dt) prod det S_i`` along the orbit's crossings.
    Newton on G(x) = P^n(x) - x with DG = M - I and backtracking; converged when |G| <= tol.

    A converged period-n orbit whose points repeat after d | n periods has
    ``minimal_period == d`` and a message saying so.

    >>> orb = find_periodic_orbit(GearParams(f_av=0.25), guess=(1.3, 0.0))
    >>> orb.converged, orb.motion, bool(abs(orb.determinant / orb.to_dict()["expected_determinant"] - 1) < 1e-10)
    (True, 'no-impact', True)
    """
    period = _check_count(period, "period", 1)
    model = as_model(params)
    d = 2 * model.structure.n
    coords = model.structure.coordinates
    if guess is None:
        tr = simulate(params, np.zeros(d), transient=transient, periods=1, theta=theta)
        x = tr.poincare[-1].copy()
    else:
        x = _check_state(guess, "guess", dim=d, coords=coords).astype(float).copy()
        if x.ndim != 1:
            raise InputError(f"guess must be one state {state_names(coords)}")
    P = StroboscopicMap(params, theta, period)
    x_end = x
    x, M, status, res, it = fixed_point(P, x, tol=tol, max_iter=max_iter)
    note = ""
    if status != OK and guess is None:
        retry = _from_close_returns(params, P, x_end, period, theta, tol, max_iter)
        if retry is not None:
            x, M, status, res, it, i, dist = retry
            note = (f"Newton from the state after {transient} periods from rest did not converge; it "
                    f"started from the closest return of the next {D.ORBIT_RETURN_WINDOW} periods "
                    f"(|P^{period}(x) - x| = {dist:.2e}, {transient + i + 1} periods from rest)")
    converged = status == OK
    mu = floquet_multipliers(M)
    # crossings of one period, for the mapping structure and motion class
    one, cr, mapping, motion = orbit_structure(params, x, period, theta)
    msg = ""
    n_min = period
    what = "U V" if d == 2 else f"({d} numbers {state_names(coords)})"
    if converged and period > 1:
        n_min = minimal_period(one.poincare[0], x, max(1e3 * tol, 1e-9 * (1.0 + float(np.linalg.norm(x)))))
        if n_min < period:
            msg = (f"minimal period {n_min} < {period} asked: this is the period-{n_min} orbit traversed "
                   f"{period // n_min} times; give --guess {what} near a point of a period-{period} orbit "
                   f"(gearsym simulate prints the Poincaré points of an attractor)")
    if converged and note:
        msg = f"{note}; {msg}" if msg else note
    if not converged:
        msg = (f"shooting did not converge after {it} iterations (residual {res:.3e} > tol {tol:.1e}); "
               f"try --guess {what} near a point of the attractor (gearsym simulate prints some), "
               f"or another --period")
    return PeriodicOrbit(
        params=params,
        period=period,
        fixed_point=x,
        multipliers=mu,
        monodromy=M,
        converged=converged,
        residual=res,
        iterations=it,
        stable=bool(np.all(np.abs(mu) < 1)),
        flags=stability_flags(mu),
        mapping=mapping,
        motion=motion,
        crossings=cr,
        status=status,
        message=msg,
        expected_determinant=float(np.exp(expected_log_det(
            params, x, theta / params.omega, period * params.period, cr))),
        minimal_period=n_min,
    )


def orbit_structure(params, x, period: int, theta: float = 0.0):
    """(BatchResult, crossings, mapping, motion) of ``period`` forcing periods from ``x``.

    For the paper's model the mapping is the chain of basic mappings
    (:func:`~gearsym.numeric.engine.flow.mapping_structure`) and the motion its class; for n > 1 the
    mapping is the sequence of boundary subsets crossed
    (:func:`~gearsym.numeric.engine.flow.crossing_sequence`) and the motion the class of every
    clearance element (``"mesh single-sided, bearing_p no-contact, ..."``).  Every crossing is
    kept (the record grows until none is lost).

    >>> one, cr, mapping, motion = orbit_structure(GearParams(f_av=0.25), (1.3, 0.0), 1)
    >>> cr.shape, mapping, motion
    ((0, 7), '', 'no-impact')
    """
    model = as_model(params)
    cap = 64 * period
    while True:
        one = run_batch(params, x, n_transient=0, n_record=period, theta=theta, cross_capacity=cap)
        if int(one.status[0]) != STATUS_CROSS_OVERFLOW:
            break
        cap *= 4
    cr = one.rows(0).copy()
    motion = motion_of(model, int(one.branches[0]))[0]
    return one, cr, cycle_name(cr[:, COL_CODE].astype(int), model.structure), motion


@dataclass(frozen=True)
class MappingChain:
    """The basic-mapping Jacobians DP_i along an orbit (eq. (42)) and their product.

    ``names[i]`` is the basic mapping P_k from crossing i to crossing i+1, ``jacobians[i]`` its
    2x2 Jacobian in the section coordinates (t, u'); ``product`` = DP_m ... DP_1 and
    ``eigenvalues`` its eigenvalues, to be compared with the orbit's Floquet multipliers.
    """

    names: tuple[str, ...]
    jacobians: tuple[np.ndarray, ...]
    product: np.ndarray
    eigenvalues: np.ndarray


def mapping_chain(orbit: PeriodicOrbit) -> MappingChain:
    """Jacobians of the boundary-to-boundary maps along ``orbit`` and their chain-rule product.

    Each DP_i is :func:`~gearsym.numeric.maps.poincare.section_jacobian` of the flow's tangent between
    the departure and the arrival crossing of one basic mapping.

    >>> orb = find_periodic_orbit(GearParams(f_av=0.08))
    >>> ch = mapping_chain(orb)
    >>> "·".join(reversed(ch.names)) == orb.mapping
    True
    """
    if orbit.fixed_point.size != 2:
        raise InputError("the basic-mapping chain (eq. (42)) is defined for one-coordinate models; this orbit "
                         f"has {orbit.fixed_point.size} state components")
    cr = orbit.crossings
    m = cr.shape[0]
    if m == 0:
        raise InputError("the orbit has no crossings: there is no basic-mapping chain (no-impact motion)")
    p = orbit.params
    # rotate to start where mapping_structure does (a dD21 crossing, as the paper does)
    codes = cr[:, COL_CODE].astype(int).tolist()
    up = [c for c in codes if c % 2 == 1]
    start = codes.index(min(up)) if up else 0
    lab = model_labels(as_model(p).structure)
    order = [(start + i) % m for i in range(m)]
    names, jacs = [], []
    prod = np.eye(2)
    for i in range(m):
        a = cr[order[i]]
        b_idx = order[(i + 1) % m]
        b = cr[b_idx]
        ca, cb = int(a[COL_CODE]), int(b[COL_CODE])
        t0, v0 = float(a[COL_T]), float(a[COL_X + 1])
        res = run_batch(p, (a[COL_X], v0), n_transient=0, n_record=orbit.period + 1, tangent=True,
                        stop_code=cb, stop_count=1, start_time=np.array([t0]))
        t1, v1 = float(res.final[0, 2]), float(res.final[0, 1])
        cm = compiled(p)
        J = section_jacobian(res.tangent[0], v0, cm.subset_accel(p, ca, t0, v0, "target"), v1,
                             cm.subset_accel(p, cb, t1, v1, "source"))
        dep, arr = lab.subsets[ca], lab.subsets[cb]
        mp = lab.mappings.get((dep, arr))
        names.append(mp if mp else f"?({dep}->{arr})")
        jacs.append(J)
        prod = J @ prod
    ev = np.linalg.eigvals(prod)
    ev = ev[np.argsort(-np.abs(ev), kind="stable")]
    return MappingChain(tuple(names), tuple(jacs), prod, ev)
