"""Two-parameter continuation of codimension-one points of periodic orbits: PD, fold, grazing curves.

Two model parameters ``P`` and ``Q`` (any of the model's) are free; a curve is a 1-D solution set
of a defining system ``F(y) = 0`` with one equation fewer than unknowns, followed by the same
pseudo-arclength predictor-corrector as the one-parameter branches
(:mod:`gearsym.numeric.maps.continuation`): tangent ``t`` = the null vector of ``DF``, predictor
``y_k + ds t_k``, corrector Newton on ``[F(y); t_k . (y - y_k) - ds] = 0``.

Defining systems (``x`` the 2n-state on the stroboscopic section, ``M = DP^k`` the monodromy of the
period-k orbit with saltation at every crossing, exactly as the branches compute it):

* period doubling (``kind="pd"``), unknowns ``y = (x, P, Q)``:
  ``P^k(x) - x = 0`` and ``g(M + I) = 0``;
* fold (``kind="fold"``), the same with ``g(M - I) = 0``;
* Neimark-Sacker (``kind="ns"``, n >= 2), the same with ``g(M^[2] - I) = 0``, ``M^[2]`` the
  second compound matrix (:func:`compound2`, eigenvalues mu_i mu_j): singular where a complex
  pair has |mu| = 1; the pair's angle theta in (0, pi) is reported per point (its zero set also
  holds neutral saddles, two real multipliers with product 1: their points have no theta);
* grazing (``kind="grazing"``), unknowns ``y = (x_theta, theta, P, Q)`` with ``x_theta`` the
  orbit's state on the section ``omega t = theta`` (so ``t* = theta / omega`` is the grazing time,
  an unknown): ``P^k_theta(x_theta) - x_theta = 0``, ``l_e . q(t*) - b = 0``, ``l_e . q'(t*) = 0``
  -- the deflection ``delta_e = l_e . q`` of the chosen element touches its boundary ``b``
  (``b+`` drive side, ``-b-`` back side) with zero rate (:mod:`.curves_grazing`; for any number
  of coordinates; a one-coordinate model's ``u_b`` is ``b / l_e``).  Started from a one-parameter
  grazing event of several coordinates (which names the elements whose crossings change), the
  boundary is the one of those elements the orbit comes nearest, ``t*`` its dense sample there.

``g(A)`` is the minimally augmented (bordered) test function: the last component of the solution
of ``[[A, b], [c^T, 0]] (v, g) = (0, 1)``, with ``b``, ``c`` the left and right singular vectors of
the smallest singular value of ``A`` at the last accepted point (fixed during a corrector).  It
vanishes exactly where ``A`` is singular (a multiplier at -1 for PD, +1 for fold) and, unlike
``det A``, has a regular zero whatever the other multipliers are.

Jacobians: the ``x`` block of ``P^k(x) - x`` is the exact ``M - I``; every other entry (the
derivatives in ``P``, ``Q`` and ``theta``, and the whole row of the test function, whose
derivative needs the derivative of M) is a central difference with step ``FD_REL max(1, |y_j|)``.
The differences only steer Newton: the residual, and so every converged point, is exact.

The curve from ``P = A`` to ``P = B`` ends with a corrector solve at ``P`` fixed to ``float(B)``
(so the last point's ``P`` is exactly B; from the interpolation between the two points around B,
else from the point before it: the one after may lie past a grazing, the curve's corner); if ``P`` turns back (the tangent's P component changes
sign) the curve ends with status ``turned-back``, if the corrector fails with ``lost``, if it runs
out of points with ``max-points``, each with the covered range in the message.

Codimension-two events of grazing (PD, fold and NS curves; :mod:`.curves_grazing`, for any
number of coordinates): where the orbit's crossing structure changes between two points (the
key of :meth:`orbit_problem.OrbitProblem.key`: the chain of basic mappings for one coordinate,
every element's cyclic crossing sequence for n > 1) the curve crosses a grazing curve: for each
boundary grazed (n > 1: of each element whose sequence changed; one step can hold two) the point
is solved for on that boundary's grazing curve, started from the orbit's local extremum nearest
the boundary at the nearer end, as the zero of the test determinant det A(M) of
:data:`TEST_MATRIX` -- det(M + I), det(M - I), det(M^[2] - I) -- along it (brentq in its
arclength), checked to be the curve's bifurcation there (NS: the pair with product 1 is
complex, not a neutral saddle), and reported as ``grazing-pd`` / ``grazing-fold`` /
``grazing-ns`` (``"continued": true``, with the grazing state, theta = omega t*, the multipliers
of its monodromy and for NS the pair's angle ``ns_angle``); the curve is continued on the far
side with the new crossing structure (both pieces are in ``points``).  One not solved for is
reported at the bracket's nearer end with ``"refined": false``.  Where the corrector cannot pass
the grazing (the map's square-root term gives the curve a corner: the step shrinks below 1e-9)
the point is solved for directly from the last point (the boundary whose local extremum comes
nearest, any element) -- the square system of the test function and the grazing conditions,
unknowns ``(x_theta, theta, P, Q)``, refined on the grazing curve, or where its Newton does not
converge the zero along the grazing curve from the extremum -- reported with
``"continued": false``, and the curve ends there with status ``lost`` (the far side is not
searched for).

Smooth codimension-two points (:data:`SMOOTH_CODIM2`): test functions of every curve point, stored
in its ``tests`` -- on PD curves the flip normal-form coefficient (``flip-coefficient``, a sign
change is a ``generalized-flip``; :func:`normal_form_coefficient`, the map's second and third
derivatives along the critical eigenvector by central differences of the exact Poincare map),
``det(M-I)`` (``fold-flip``) and, n >= 2, ``pq`` = p.q of the unit null vectors of M + I kept
oriented along the curve (``1:2``); on fold curves the fold coefficient (``cusp``) and
``det(M+I)`` (``fold-flip``); on NS curves kappa = (mu_1 + mu_2)/2 of the pair with product
nearest 1 (``1:1``..``1:4`` at kappa = 1, -1, -1/2, 0; a kappa that touches +-1 without crossing,
the pair passing theta = 0 or pi on the circle, by the zero of d kappa / ds) and ``det(M-+I)``
(``fold-ns``, ``flip-ns``); on grazing curves ``det(M+-I)`` (``grazing-pd``, ``grazing-fold``).
A sign change between two accepted points is located by brentq in arclength, each trial a
corrector solve (as :func:`~gearsym.numeric.maps.branch_events.locate_events` does), and reported in ``codim2`` with
its parameters, multipliers and the test value there; a jump (no zero: the test function is
discontinuous at a grazing) is not reported.

A *semisimple* double multiplier -1 on a PD curve -- M + I of rank d - 2, where a second PD
curve of the same orbit crosses this one transversally (two decoupled parts of a model, or two
mirror-image parts such as the bearing model's equal bearings, doubling at once) -- is not
reported.  It is not a ``1:2``: the 1:2 point and its normal form are those of the Jordan block
(one null vector, p.q = 0, where ``pq`` changes sign); at a semisimple -1 the curve's null
vectors stay those of its own part, ``pq`` keeps its sign, and the dynamics are two independent
flips, not a locking to twice the period.  Nor is it another type of :data:`SMOOTH_CODIM2`: in a
generic two-parameter family a double -1 is a Jordan block (the matrices with a semisimple
double -1 have codimension 4 against the Jordan case's 2), so it occurs only where the model's
structure forces it.  Along the curve it shows in the points' multipliers (a second real
multiplier passing -1); the other PD curve through it is continued from its own one-parameter
event.  (A cheap sign test exists -- the product of (mu_j + 1) over the multipliers but the
critical one changes sign at every double -1, Jordan or semisimple, and ``pq`` tells them apart --
but it would need a reported type the issue's list does not have.)

Nonsmooth codimension-two points from margins (:mod:`.curves_grazing`): the points of grazing and
fold curves carry in ``tests`` the margin ``margin(element:side)`` of every boundary their orbit
does not cross (the extreme deflection beyond or before it); on a grazing curve a margin that
changes sign is a ``double-grazing`` (two boundaries grazed at once, reported with both and
their grazing times), on a fold curve a margin touching zero without a sign change a
``resonant-grazing`` (:data:`.curves_grazing.MARGIN_CODIM2`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ... import defaults as D
from ...errors import InputError
from ...model.convert import as_model, check_parameter, check_params
from ...params import GearParams
from ...labels import SIDES
from ...status import LOST_BRANCH, MAX_POINTS, NO_EVENT, OK, TURNED_BACK
from ..engine.flow import _check_count, run_batch
from .branch_events import multiplier_tests, ns_detail
from .continuation import continue_orbit
from .curves_grazing import (all_boundaries, boundary_name, double_grazing, grazing_codim2, grazing_point,
                             grazing_rows, margin_tests, orbit_samples, resolve_boundary, resonant_grazing,
                             sample_margins)
from .orbit_problem import FORCING_PARAMS, OrbitProblem
from .orbits import find_periodic_orbit, floquet_multipliers, orbit_structure
from .palc import newton, tangent

#: Curve kinds and the one-parameter event each starts from.
KINDS = ("pd", "fold", "ns", "grazing")
EVENT_OF_KIND = {"pd": "period-doubling", "fold": "fold", "ns": "neimark-sacker", "grazing": "grazing"}
#: Relative step of the central differences.
FD_REL = 1e-6
#: Corrector tolerance on |F| and on the Newton step.
NEWTON_TOL = 1e-11
#: Arclength tolerance of codimension-two location.
CODIM2_TOL = 1e-9


@dataclass(frozen=True)
class CurvePoint:
    """One point of a curve: the two parameters, the cycle's point on the t = 0 section, its
    multipliers, stability (on a PD / fold curve: every multiplier but the critical one inside the
    unit circle), mapping structure, the test-function values; for grazing the
    grazing time ``t_star`` (in [0, kT)) and the grazed element and side."""

    params: dict
    fixed_point: np.ndarray
    multipliers: np.ndarray
    stable: bool
    mapping: str
    tests: dict
    t_star: float | None = None
    element: str | None = None
    side: str | None = None
    theta: float | None = None

    def to_dict(self) -> dict:
        out = {"params": {k: float(v) for k, v in self.params.items()},
               "fixed_point": [float(c) for c in self.fixed_point],
               "multipliers": [[float(z.real), float(z.imag)] for z in self.multipliers],
               "stable": bool(self.stable), "mapping": self.mapping,
               "tests": {k: float(v) for k, v in self.tests.items()}}
        if self.t_star is not None:
            out.update(t_star=float(self.t_star), element=self.element, side=self.side)
        if self.theta is not None:
            out["theta"] = float(self.theta)
        return out


@dataclass(frozen=True)
class CurveResult:
    """Result of :func:`continue_curve`: kind, the two parameter names, period, status (a label
    of :class:`~gearsym.status.Status`), message, points (CurvePoint, in arclength order),
    codim2 (dicts with "type", "params", ...) and the base parameters."""

    kind: str
    param: str
    param2: str
    period: int
    status: str
    message: str
    points: list
    codim2: list = field(default_factory=list)
    base: GearParams | None = None

    def to_dict(self) -> dict:
        """The ``gearsym curve --json`` dict."""
        return {"kind": self.kind, "param": self.param, "param2": self.param2,
                "period": int(self.period), "status": self.status, "message": self.message,
                "points": [p.to_dict() for p in self.points],
                "codim2": [dict(c) for c in self.codim2]}

    def values(self, name: str) -> np.ndarray:
        """The values of parameter ``name`` along the curve."""
        return np.array([p.params[name] for p in self.points])


def compound2(M) -> np.ndarray:
    """The second compound matrix of M: the 2 x 2 minors ``det M[(p, q), (r, s)]``, p < q, r < s;
    its eigenvalues are the products mu_i mu_j (i < j) of M's, so it is singular minus I where a
    complex pair has |mu| = 1 (or two real multipliers have product 1, a neutral saddle).

    >>> bool(np.allclose(sorted(np.linalg.eigvals(compound2(np.diag([2.0, 3.0, 5.0])))), [6, 10, 15]))
    True
    """
    M = np.asarray(M, float)
    idx = [(p, q) for p in range(M.shape[0]) for q in range(p + 1, M.shape[0])]
    return np.array([[M[p, r] * M[q, s] - M[p, s] * M[q, r] for (r, s) in idx] for (p, q) in idx])


def _eye_minus(A) -> np.ndarray:
    return A - np.eye(A.shape[0])


def _pair_on_circle(mu) -> bool:
    """Whether the pair of multipliers with product nearest 1 is complex (kappa = cos theta in
    (-1, 1)), not two real ones with product 1 (a neutral saddle, kappa = (mu + 1/mu)/2)."""
    k = _kappa(mu)
    return k is not None and abs(k) < 1.0


#: Per kind of the critical multipliers: the matrix A(M) singular there -- M + I (PD), M - I
#: (fold), M^[2] - I (NS; the second compound matrix, eigenvalues mu_i mu_j, i < j) -- whose
#: bordered test function defines the curve and whose determinant along a grazing curve is the
#: grazing-{kind} test (:mod:`.curves_grazing`), and the check that a zero of det A with
#: multipliers mu is that bifurcation (NS: the pair is complex, not a neutral saddle).
TEST_MATRIX = {
    "pd": (lambda M: np.asarray(M, float) + np.eye(len(M)), lambda mu: True),
    "fold": (lambda M: _eye_minus(np.asarray(M, float)), lambda mu: True),
    "ns": (lambda M: _eye_minus(compound2(M)), _pair_on_circle),
}


def _bordered(A, b, c) -> float:
    """g of the minimally augmented system [[A, b], [c^T, 0]] (v, g) = (0, 1)."""
    d = A.shape[0]
    K = np.zeros((d + 1, d + 1))
    K[:d, :d], K[:d, d], K[d, :d] = A, b, c
    rhs = np.zeros(d + 1)
    rhs[d] = 1.0
    return float(np.linalg.solve(K, rhs)[d])


class _CurveSystem:
    """F(y) and DF(y) of one defining system (module docstring)."""

    def __init__(self, base, kind: str, P: str, Q: str, period: int, which=None, test=None):
        """``test`` ("pd" / "fold") with kind "grazing": the square system of a grazing-pd /
        grazing-fold point (the grazing conditions and the test function together)."""
        self.base, self.kind, self.P, self.Q, self.k = base, kind, P, Q, period
        model = as_model(base)
        self.d = 2 * model.structure.n
        self.graze = kind == "grazing"
        self.N = self.d + 2 + (1 if self.graze else 0)
        self.iP, self.iQ = self.N - 2, self.N - 1
        self.which = boundary_name(base, which) if self.graze and which is not None else which
        self.test = kind if kind in TEST_MATRIX else test
        self.sign = 1.0 if self.test == "pd" else -1.0  # the critical multiplier -sign (PD, fold)
        self.border = None
        self.key_of = OrbitProblem(base, P, period).key
        #: one-sided differences where a central one straddles a change of the regions visited
        #: (a PD / fold / NS point whose orbit comes within the difference step of a boundary:
        #: there the monodromy has its square-root term on the crossing side and the central
        #: difference stalls Newton); set by the resonant-grazing searches
        self.one_sided = False

    def on_boundary(self, which, test=None) -> "_CurveSystem":
        """The grazing curve system of the boundary ``which`` in the same two parameters
        (``test``: the square system with that kind's test function as well)."""
        return _CurveSystem(self.base, "grazing", self.P, self.Q, self.k, which=which, test=test)

    def params_at(self, y) -> GearParams:
        return self.base.with_(**{self.P: float(y[self.iP]), self.Q: float(y[self.iQ])})

    def theta(self, y) -> float:
        return float(y[self.d]) if self.graze else 0.0

    def set_border(self, M) -> None:
        U, s, Vt = np.linalg.svd(self.matrix(M))
        self.border = (U[:, -1].copy(), Vt[-1].copy())

    def _runs(self, ys):
        """(final state, monodromy) of P^k for every unknown vector in ``ys`` (None where the
        run failed), batched over points that share the non-forcing parameters and the section."""
        groups: dict = {}
        for i, y in enumerate(ys):
            key = (None if self.P in FORCING_PARAMS else float(y[self.iP]),
                   None if self.Q in FORCING_PARAMS else float(y[self.iQ]), self.theta(y))
            groups.setdefault(key, []).append(i)
        out = [None] * len(ys)
        for key, idx in groups.items():
            try:
                plist = [self.params_at(ys[i]) for i in idx]
            except InputError:
                continue
            X = np.array([ys[i][:self.d] for i in idx], float)
            res = run_batch(plist, X, n_record=self.k, theta=key[2], tangent=True)
            for j, i in enumerate(idx):
                fin = res.final[j, :self.d]
                if res.status[j] == 0 and np.all(np.isfinite(fin)):
                    out[i] = (fin.copy(), res.tangent[j].copy(), int(res.regions[j]))
        return out

    def _residual(self, y, run) -> np.ndarray:
        fin, M = run[:2]
        x = np.asarray(y[:self.d], float)
        G = fin - x
        if self.graze:
            G = np.concatenate([G, grazing_rows(self.params_at(y), self.which, x)])
            if self.test is None:
                return G
        b, c = self.border
        return np.concatenate([G, [_bordered(self.matrix(M), b, c)]])

    def matrix(self, M) -> np.ndarray:
        """The matrix the test function borders, :data:`TEST_MATRIX` of the test's kind."""
        return TEST_MATRIX[self.test][0](M)

    def critical(self, mu) -> bool:
        """Whether a zero of det :meth:`matrix` with multipliers mu is this kind's bifurcation
        (:data:`TEST_MATRIX`; NS: not a neutral saddle)."""
        return TEST_MATRIX[self.test][1](mu)

    def evaluate(self, y, jacobian: bool = True):
        """(F, DF, M) at y, or (None, None, None) where a run fails."""
        y = np.asarray(y, float)
        if self.border is None and self.test is not None:
            r0 = self._runs([y])[0]
            if r0 is None:
                return None, None, None
            self.set_border(r0[1])
        ys = [y]
        steps = []
        if jacobian:
            for j in range(self.N):
                h = FD_REL * max(1.0, abs(y[j]))
                e = np.zeros(self.N)
                e[j] = h
                ys += [y + e, y - e]
                steps.append(h)
        runs = self._runs(ys)
        if any(r is None for r in runs):
            return None, None, None
        try:  # a singular bordered matrix (the border degenerate there) fails the evaluation
            F = self._residual(y, runs[0])
            M = runs[0][1]
            if not jacobian:
                return F, None, M
            J = np.zeros((len(F), self.N))
            one_sided = self.one_sided and not self.graze
            for j, h in enumerate(steps):
                rp, rm = runs[1 + 2 * j], runs[2 + 2 * j]
                if one_sided and rp[2] != rm[2] and runs[0][2] in (rp[2], rm[2]):
                    # the side whose orbit visits the centre's regions
                    yo, ro, sg = (ys[1 + 2 * j], rp, 1.0) if rp[2] == runs[0][2] else (ys[2 + 2 * j], rm, -1.0)
                    J[:, j] = sg * (self._residual(yo, ro) - F) / h
                    continue
                J[:, j] = (self._residual(ys[1 + 2 * j], rp) - self._residual(ys[2 + 2 * j], rm)) / (2 * h)
        except np.linalg.LinAlgError:
            return None, None, None
        J[:self.d, :self.d] = M - np.eye(self.d)
        return F, J, M

    def correct(self, y_pred, anchor=None, direction=None, ds=0.0, fixed=None, max_iter=12):
        """Newton on [F; direction.(y - anchor) - ds] = 0, or on F with component ``fixed`` held.

        Returns (y, J, M) or (None, None, None): :func:`~gearsym.numeric.maps.palc.newton`,
        stopped on a step below 10 NEWTON_TOL max(1, |y|) or |F| <= 1e-13."""
        def evaluate(y):
            F, J, M = self.evaluate(y)
            return None if F is None else (F, J, M)

        def converged(step, F, y):
            return np.linalg.norm(step) <= NEWTON_TOL * max(1.0, np.linalg.norm(y)) * 10 or np.linalg.norm(F) <= 1e-13

        sol = newton(evaluate, y_pred, converged, anchor, direction, ds, fixed, max_iter)
        return (None, None, None) if sol is None else (sol[0], sol[2], sol[3])

    # -------------------------------------------------------------------------- points

    def section_point(self, y, guess):
        """The cycle's point on the t = 0 section and its monodromy (grazing: from the state at
        theta, by shooting at t = 0 from ``guess``)."""
        if not self.graze:
            return np.array(y[:self.d], float), None
        q = self.params_at(y)
        orb = find_periodic_orbit(q, self.k, guess=guess, tol=1e-11)
        if not orb.converged:
            return None, None
        return orb.fixed_point, orb.monodromy

    def point(self, y, M, x0=None, M0=None) -> CurvePoint:
        q = self.params_at(y)
        x0 = np.array(y[:self.d], float) if x0 is None else x0
        M0 = M if M0 is None else M0
        mu = floquet_multipliers(M0)
        mapping = orbit_structure(q, x0, self.k, 0.0)[2]
        t = multiplier_tests(M0)
        tests = {"det(M+I)": t["period-doubling"], "det(M-I)": t["fold"]}
        if self.kind == "pd":
            tests["critical"] = float(np.min(np.abs(mu + 1.0)))
        elif self.kind == "fold":
            tests["critical"] = float(np.min(np.abs(mu - 1.0)))
        params = {self.P: float(y[self.iP]), self.Q: float(y[self.iQ])}
        if self.kind == "ns":
            pair = ns_detail(mu)
            i = int(np.argmin(np.abs(np.abs(mu) - 1.0) + (np.abs(mu.imag) <= 1e-12)))
            tests["critical"] = float(abs(abs(mu[i]) - 1.0))
            j = int(np.argmin(np.abs(mu - np.conj(mu[i])) + (np.arange(len(mu)) == i)))
            others = np.delete(mu, [i, j])
            return CurvePoint(params, x0, mu, bool(np.all(np.abs(others) < 1)), mapping, tests,
                              theta=pair.get("angle"))
        if not self.graze:
            # the critical multiplier is on the unit circle by definition: stable means the others inside
            others = np.delete(mu, int(np.argmin(np.abs(mu + self.sign))))
            return CurvePoint(params, x0, mu, bool(np.all(np.abs(others) < 1)), mapping, tests)
        tests["distance"], tests["velocity"] = (float(c) for c in grazing_rows(q, self.which, y[:self.d]))
        element, side = self.which.split(":")
        T = self.k * 2 * math.pi / q.omega
        return CurvePoint(params, x0, mu, bool(np.all(np.abs(mu) < 1)), mapping, tests,
                          float((self.theta(y) / q.omega) % T), element, side)


def _covered(points, P) -> str:
    vals = [p.params[P] for p in points]
    return f"[{min(vals):.10g}, {max(vals):.10g}]"


def _start_from_search(base, kind, P, A, Q, Q0, Q1, period, which, step, guess):
    """The first event of this kind on the period-k branch at P = A continued in Q from Q0 to Q1
    (the orbit as ``orbit`` finds it at Q0), or (None, message)."""
    b = base.with_(**{P: float(A), Q: float(Q0)})
    orb = find_periodic_orbit(b, period, guess=guess)
    if not orb.converged:
        raise InputError(f"no period-{period} orbit found at {P}={A}, {Q}={Q0}: {orb.message}")
    res = continue_orbit(b, Q, float(Q0), float(Q1), period=period, guess=orb.fixed_point,
                         step=step, cascade=0)
    want = EVENT_OF_KIND[kind]
    for e in res.events:
        if e.type != want or e.period != period or e.detail.get("outside-range"):
            continue
        if kind == "grazing":
            w = _event_boundary(b.with_(**{Q: float(e.value)}), e, which)
            if w is None or (which is not None and _same_boundary(b, w, which) is False):
                continue
            return (e, w), ""
        return (e, None), ""
    found = ", ".join(sorted({e.type for e in res.events})) or "none"
    return None, (f"no {want} of the period-{period} orbit at {P}={A} between {Q}={Q0} and {Q1} "
                  f"(branch status {res.status}; events found: {found})")


def start_event(data, base, kind: str, param: str, param2: str, period: int, what: str = "the start file"):
    """(P value, BifurcationEvent) of the first ``kind`` event of period ``period`` in ``data``,
    the dict ``gearsym continue --json`` prints (``param``, ``events``, ``params``), validated
    as data: the file must continue ``param2``, name ``param``'s value among its ``params`` and
    agree with ``base`` on every other parameter; the event's fixed point has 2n finite numbers.
    InputError (one line naming the bad value) otherwise."""
    from .continuation import BifurcationEvent

    if not isinstance(data, dict) or not isinstance(data.get("events"), list) or "param" not in data:
        raise InputError(f"{what} is not the JSON of gearsym continue (no 'param' and 'events')")
    if data["param"] != param2:
        raise InputError(f"{what} continues {data['param']!r}; --param2 is {param2!r}: give the same parameter")
    prm = data.get("params")
    if not isinstance(prm, dict) or not _finite(prm.get(param)):
        raise InputError(f"{what} has no value of {param!r} in its 'params'")
    for k, v in prm.items():
        if k in (param, param2) or not _finite(v) or not hasattr(base, k):
            continue
        mine = getattr(base, k)
        if _finite(mine) and float(mine) != float(v):
            raise InputError(f"{what} was computed with {k}={v!r}; this run has {k}={mine!r}: "
                             "give the same model and parameters")
    want = EVENT_OF_KIND[kind]
    types = []
    d = 2 * as_model(base).structure.n
    for e in data["events"]:
        if not isinstance(e, dict):
            continue
        types.append(f"{e.get('type')} (period {e.get('period')})")
        if e.get("type") != want or e.get("period") != period or e.get("outside-range"):
            continue
        fp, val = e.get("fixed_point"), e.get(param2)
        if not (isinstance(fp, list) and len(fp) == d and all(_finite(c) for c in fp)) or not _finite(val):
            raise InputError(f"{what}: its {want} event needs {param2} and a fixed_point of {d} finite numbers")
        detail = {k: v for k, v in e.items()
                  if k in ("grazing_time", "boundary", "element", "side") and (_finite(v) or isinstance(v, str))}
        els = e.get("elements")  # a grazing of several coordinates names the elements it changes
        if isinstance(els, list) and els and all(isinstance(x, str) for x in els):
            detail["elements"] = list(els)
        if kind == "grazing" and not (_finite(detail.get("grazing_time")) or "elements" in detail):
            raise InputError(f"{what}: its grazing event has no finite grazing_time (nor the elements it grazes)")
        mu = np.array([complex(*z) for z in e.get("multipliers", []) if isinstance(z, list) and len(z) == 2
                       and all(_finite(c) for c in z)])
        return float(prm[param]), BifurcationEvent(want, float(val), period, np.array(fp, float), mu, detail)
    raise InputError(f"{what} has no {want} event of period {period} (its events: "
                     f"{', '.join(types) or 'none'})")


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _event_boundary(q, e, which=None):
    """The boundary a one-parameter grazing event touches, as :func:`resolve_boundary` names it:
    the event's element and side (one coordinate), or of the elements whose crossings change
    there (several coordinates; ``which`` when its element is one of them) the boundary the
    orbit's samples come nearest (q: the parameters at the event)."""
    bnd = e.detail.get("boundary")
    if isinstance(bnd, (int, np.integer)):
        return int(bnd)
    if e.detail.get("element") and e.detail.get("side"):
        return f"{e.detail['element']}:{e.detail['side']}"
    els = e.detail.get("elements")
    if not isinstance(els, list) or not els:
        return None
    if which is not None:
        return which if which.split(":")[0] in els else None
    S = orbit_samples(q, e.fixed_point, e.period)
    return min((nm for nm in all_boundaries(q) if nm.split(":")[0] in els),
               key=lambda name: float(np.min(np.abs(sample_margins(q, S, name)))))


def _same_boundary(q, a, b) -> bool:
    return resolve_boundary(q, a) == resolve_boundary(q, b)


def continue_curve(
    base,
    kind: str = "pd",
    param: str = "omega",
    start: float | None = None,
    stop: float | None = None,
    param2: str = "f_av",
    search=None,
    *,
    period: int = D.CURVE_PERIOD,
    element: str | None = None,
    side: str | None = None,
    step: float = D.CURVE_STEP,
    max_points: int = D.CURVE_MAX_POINTS,
    guess=None,
    event=None,
) -> CurveResult:
    """Continue a ``kind`` curve (``"pd"``, ``"fold"``, ``"ns"``, ``"grazing"``) of period-``period``
    orbits in (``param``, ``param2``) from ``param = start`` until it first reaches ``stop``.

    The first point: at ``param = start`` the period-k orbit at ``param2 = search[0]`` (from rest
    after the transient, or ``guess``) is continued in ``param2`` toward ``search[1]`` and the
    first event of this kind on it (for grazing: of ``element``/``side`` when given) is refined by
    a corrector solve with ``param`` held at ``start``.  No such event: status ``no-event``.
    The search is ``continue_orbit`` with arclength step ``min(step, 0.01)``.  Or ``event``, a
    one-parameter event in ``param2`` at ``param = start`` (a :class:`BifurcationEvent` of this
    kind and period, e.g. read from ``gearsym continue --json``): the curve starts from it and
    ``search`` is not used.

    >>> r = continue_curve(GearParams(), "pd", "omega", 0.61, 0.612, "f_av", (0.1, 0.07))
    >>> r.status, r.points[-1].params["omega"] == 0.612
    ('ok', True)
    """
    if kind not in KINDS:
        raise InputError(f"kind={kind!r} is not one of {', '.join(KINDS)}")
    check_params(base, "base")
    check_parameter(base, param, "param")
    check_parameter(base, param2, "param2")
    if param == param2:
        raise InputError(f"param and param2 are both {param!r}: give two different parameters")
    period = _check_count(period, "period", 1)
    max_points = _check_count(max_points, "max_points", 1)
    if start is None:
        start = getattr(base, param)
    if event is not None:
        if event.type != EVENT_OF_KIND[kind] or event.period != period:
            raise InputError(f"the start event is a {event.type} of period {event.period}; kind {kind} "
                             f"of period {period} needs a {EVENT_OF_KIND[kind]} of period {period}")
        search = (float(event.value), float(event.value) + 1.0)  # not used: validated as numbers
    if search is None or len(search) != 2:
        raise InputError("search must be two values Q0 Q1 of param2")
    for nm, v in (("start", start), ("stop", stop), ("step", step), ("search", search[0]), ("search", search[1])):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(f"{nm}={v!r} must be a finite number")
    if start == stop:
        raise InputError(f"start == stop == {start}: give an interval")
    if search[0] == search[1]:
        raise InputError(f"search {search[0]} {search[1]}: give two different values")
    if not (0 < abs(step) <= 0.5):
        raise InputError(f"step={step} must satisfy 0 < |step| <= 0.5")
    model = as_model(base)
    which = None
    if kind == "grazing":
        if side is not None and side not in SIDES:
            raise InputError(f"side={side!r} must be {' or '.join(SIDES)}")
        if element is not None or side is not None:
            el = element if element is not None else model.structure.element_names[0]
            which = f"{el}:{side or SIDES[0]}"
            resolve_boundary(model, which)  # an InputError naming the model's boundaries
    elif element is not None or side is not None:
        raise InputError("element and side are for kind grazing only")
    if kind == "ns" and model.structure.n < 2:
        raise InputError("kind ns needs a model with two or more coordinates (a one-coordinate map "
                         "with damping has det M < 1: no complex pair on the unit circle)")

    if event is not None:
        at = base.with_(**{param: float(start), param2: float(event.value)})
        w = _event_boundary(at, event, which) if kind == "grazing" else None
        if kind == "grazing" and w is None:
            raise InputError("the start grazing event names no boundary (element and side)"
                             + (f" of element {which.split(':')[0]}" if which else ""))
        if kind == "grazing" and which is not None and _same_boundary(base, w, which) is False:
            raise InputError(f"the start event grazes {w}, not {which}")
        found, msg = (event, w), ""
    else:
        found, msg = _start_from_search(base, kind, param, start, param2, search[0], search[1],
                                        period, which, min(abs(step), D.CONTINUE_STEP * 5), guess)
    if found is None:
        return CurveResult(kind, param, param2, period, NO_EVENT, msg, [], [], base)
    ev, which = found
    sysm = _CurveSystem(base, kind, param, param2, period, which)
    q0 = base.with_(**{param: float(start), param2: float(ev.value)})
    if kind == "grazing" and "grazing_time" in ev.detail:
        tg = float(ev.detail["grazing_time"])
        th = q0.omega * tg
        # the orbit's state at t*: from the event's section point, tg into the period
        x_th = _state_at(q0, ev.fixed_point, tg)
        y0 = np.concatenate([x_th, [th, float(start), float(ev.value)]])
    elif kind == "grazing":  # an event of several elements: the extremum nearest the boundary
        x_th, tg = _extremum_near(q0, ev.fixed_point, period, which)
        y0 = np.concatenate([x_th, [q0.omega * tg, float(start), float(ev.value)]])
    else:
        y0 = np.concatenate([ev.fixed_point, [float(start), float(ev.value)]])
    y, J, M = sysm.correct(y0, fixed=sysm.iP)
    if y is None:
        return CurveResult(kind, param, param2, period, LOST_BRANCH,
                           f"the corrector did not converge at the start {param}={start}, "
                           f"{param2}={ev.value:.10g}", [], [], base)
    y[sysm.iP] = float(start)
    return _follow(sysm, y, J, M, float(start), float(stop), abs(step), max_points, ev.fixed_point)


def _extremum_near(q, x0, k: int, which):
    """The state and time of the dense sample of the period-k orbit through x0 nearest the
    boundary ``which`` (the corrector's start: it solves for the grazing time)."""
    S = orbit_samples(q, x0, k)
    i = int(np.argmin(np.abs(sample_margins(q, S, which))))
    return S[i, 1:], float(S[i, 0])


def _state_at(q, x0, t):
    """The orbit's state at time t (0 <= t < T) of the period-1 section point x0: the dense
    output's step end nearest t refined by shooting on the section omega t' = omega t."""
    th = q.omega * t
    # shoot for the orbit's point on the section omega t = th from a trajectory sample
    res = run_batch(q, np.asarray(x0, float), n_record=1, dense_output=True)
    dense = res.dense[0]
    i = int(np.argmin(np.abs(dense[:, 0] - t)))
    guess = dense[i, 1:3]
    orb = find_periodic_orbit(q, 1, guess=guess, theta=th, tol=1e-11)
    return orb.fixed_point if orb.converged else guess


def _follow(sysm: _CurveSystem, y, J, M, A: float, B: float, step: float, max_points: int,
            x_section) -> CurveResult:
    P, Q = sysm.P, sysm.Q
    direction = 1.0 if B > A else -1.0
    iP = sysm.iP
    x0, M0 = sysm.section_point(y, x_section)
    if sysm.graze and x0 is None:
        return CurveResult(sysm.kind, P, Q, sysm.k, LOST_BRANCH, "no t = 0 section point at the start",
                           [], [], sysm.base)
    points = [sysm.point(y, M, x0, M0)]
    codim2: list = []
    st, ref = smooth_tests(sysm, y, M)
    points[0].tests.update(st)
    tracked = sysm.graze or sysm.kind == "fold"  # margins: double- / resonant-grazing
    mg = margin_tests(sysm, y) if tracked else {}
    points[0].tests.update(mg)
    hist = [[y, None, None, mg]]
    try:
        t = tangent(J)
    except FloatingPointError:
        return CurveResult(sysm.kind, P, Q, sysm.k, LOST_BRANCH,
                           f"the extended system is singular at the start {P}={y[iP]:.10g}, "
                           f"{Q}={y[-1]:.10g}: no unique curve through it", points, [], sysm.base)
    if t[iP] * direction < 0:
        t = -t
    ds, ds_max, ds_min = step, 4 * step, 1e-9
    for _ in range(max_points):
        if sysm.test is not None:
            sysm.set_border(M)
        accepted = None
        while ds >= ds_min:
            yn, Jn, Mn = sysm.correct(y + ds * t, anchor=y, direction=t, ds=ds)
            if yn is not None:
                try:
                    tn = tangent(Jn, t)
                except FloatingPointError:  # a singular extended system: a smaller step
                    ds *= 0.5
                    continue
                if tn @ t > 0.9 or ds < 1e-6:
                    accepted = (yn, Jn, Mn, tn)
                    break
            ds *= 0.5
        if accepted is None:
            graze = grazing_point(sysm, y)
            where = ""
            if graze is not None:
                codim2.append(graze)
                where = (f" at a {graze['type']} point ({P}={graze['params'][P]:.10g}, "
                         f"{Q}={graze['params'][Q]:.10g}: the orbit grazes {graze['element']} "
                         f"{graze['side']} there and the curve has a corner; not continued beyond)")
            return CurveResult(sysm.kind, P, Q, sysm.k, LOST_BRANCH,
                               f"the corrector failed below ds={ds_min:g} at {P}={y[iP]:.10g}, "
                               f"{Q}={y[-1]:.10g}{where}: the curve covers {P} in {_covered(points, P)} of "
                               f"[{min(A, B):g}, {max(A, B):g}]", points, codim2, sysm.base)
        yn, Jn, Mn, tn = accepted
        passed = (yn[iP] - B) * direction >= 0
        stn, refn = smooth_tests(sysm, yn, Mn, ref)
        found: list = []
        _smooth_codim2(sysm, y, t, ds, st, stn, ref, found)
        mgn = margin_tests(sysm, yn) if tracked else {}
        if sysm.graze:
            double_grazing(sysm, y, t, ds, yn, mg, mgn, found)
        elif tracked:
            hist[-1][1:3] = t, ds
            hist.append([yn, None, None, mgn])
            resonant_grazing(sysm, hist[-3:], found)
        codim2 += [c for c in found if not passed or (c["params"][P] - B) * direction <= 0]
        if passed:
            w = (B - y[iP]) / (yn[iP] - y[iP]) if yn[iP] != y[iP] else 1.0
            ye = y + w * (yn - y)
            ye[iP] = B
            yf, Jf, Mf = sysm.correct(ye, fixed=iP)
            if yf is None:  # yn past a grazing (the corner): the interpolation is off the curve
                ye = y.copy()
                ye[iP] = B
                yf, Jf, Mf = sysm.correct(ye, fixed=iP)
            if yf is not None:
                yf[iP] = B
                xs, Ms = sysm.section_point(yf, points[-1].fixed_point)
                pf = sysm.point(yf, Mf, xs, Ms)
                pf.tests.update(smooth_tests(sysm, yf, Mf, ref)[0])
                pf.tests.update(margin_tests(sysm, yf) if tracked else {})
                grazing_codim2(sysm, points[-1], pf, codim2)
                points.append(pf)
                return CurveResult(sysm.kind, P, Q, sysm.k, OK, "", points, codim2, sysm.base)
            return CurveResult(sysm.kind, P, Q, sysm.k, LOST_BRANCH,
                               f"the corrector at {P}={B:g} fixed did not converge: the curve covers "
                               f"{P} in {_covered(points, P)}", points, codim2, sysm.base)
        xs, Ms = sysm.section_point(yn, points[-1].fixed_point)
        if sysm.graze and xs is None:
            return CurveResult(sysm.kind, P, Q, sysm.k, LOST_BRANCH,
                               f"no t = 0 section point at {P}={yn[iP]:.10g}: the curve covers {P} in "
                               f"{_covered(points, P)}", points, codim2, sysm.base)
        pn = sysm.point(yn, Mn, xs, Ms)
        pn.tests.update(stn)
        pn.tests.update(mgn)
        grazing_codim2(sysm, points[-1], pn, codim2)
        points.append(pn)
        if tn[iP] * direction < 0:
            return CurveResult(sysm.kind, P, Q, sysm.k, TURNED_BACK,
                               f"the curve turned back in {P} near {P}={yn[iP]:.10g} ({Q}={yn[-1]:.10g}) "
                               f"before reaching {B:g}: it covers {P} in {_covered(points, P)}",
                               points, codim2, sysm.base)
        y, t, M, st, ref, mg = yn, tn, Mn, stn, refn, mgn
        ds = min(ds * 1.5, ds_max)
    return CurveResult(sysm.kind, P, Q, sysm.k, MAX_POINTS,
                       f"max_points={max_points} used before {P}={B:g}: the curve covers {P} in "
                       f"{_covered(points, P)}", points, codim2, sysm.base)


# ------------------------------------------------------------------ smooth codimension-two points

#: Relative step of the finite differences of the exact Poincare map that give its second and
#: third derivatives along the critical eigenvector (normal-form coefficients).
NF_STEP = 1e-3
#: Arclength tolerance of a smooth codimension-two point (brentq on the test function).
SMOOTH_CODIM2_TOL = 1e-10

#: The smooth codimension-two types each curve kind detects: type -> test-function name.
SMOOTH_CODIM2 = {
    "pd": {"generalized-flip": "flip-coefficient", "fold-flip": "det(M-I)", "1:2": "pq"},
    "fold": {"cusp": "fold-coefficient", "fold-flip": "det(M+I)"},
    "grazing": {"grazing-pd": "det(M+I)", "grazing-fold": "det(M-I)"},
    "ns": {"1:1": "kappa-1", "1:2": "kappa+1", "1:3": "kappa+1/2", "1:4": "kappa",
           "fold-ns": "det(M-I)", "flip-ns": "det(M+I)"},
}


def _null_pair(A):
    """Unit right and left null vectors (q, p) of the nearly singular A (smallest singular value)."""
    U, _, Vt = np.linalg.svd(A)
    return Vt[-1].copy(), U[:, -1].copy()


def _map_images(sysm: "_CurveSystem", y, X) -> np.ndarray | None:
    """P^k of every row of X at the parameters of y (None if a run fails)."""
    X = np.atleast_2d(np.asarray(X, float))
    res = run_batch([sysm.params_at(y)] * len(X), X, n_record=sysm.k)
    fin = res.final[:, :sysm.d]
    if np.any(res.status != 0) or not np.all(np.isfinite(fin)):
        return None
    return np.array(fin)


def normal_form_coefficient(sysm: "_CurveSystem", y, M, q=None, p=None) -> float | None:
    """The normal-form coefficient of the period-k map at the PD / fold point y.

    Flip (M q = -q, M^T p = -p, p.q = 1): ``c = <p, C(q,q,q)>/6 - <p, B(q, (M - I)^-1 B(q,q))>/2``
    (Kuznetsov, Elements of Applied Bifurcation Theory, sec. 5.4): the map on its centre manifold is
    ``eta -> -eta + c eta^3``, and c changes sign at a generalized flip.  Fold (M q = q,
    M^T p = p): ``a = <p, B(q,q)>/2``, zero at a cusp.  B and C, the second and third derivatives
    of P^k, are central differences of the exact Poincare map (each image a run of the same
    engine) with step ``h = NF_STEP max(1, |x|)``: B(q,q) from x +- h q, C(q,q,q) from x +- h q,
    x +- 2 h q, B(q,w) = sum_j w_j B(q, e_j) by polarisation from x +- h (q +- e_j) (all in one
    batch of runs) -- truncation O(h^2), rounding O(eps / h^3).  ``q``, ``p`` default to the null vectors of M + I (M - I for fold)."""
    x = np.asarray(y[:sysm.d], float)
    A = sysm.matrix(M)
    if q is None:
        q, p = _null_pair(A)
    if abs(p @ q) < 1e-12:
        return None
    p = p / (p @ q)
    h = NF_STEP * max(1.0, float(np.linalg.norm(x)))
    X = [x, x + h * q, x - h * q, x + 2 * h * q, x - 2 * h * q]
    if sysm.kind == "pd":  # B(q, e_j) by polarisation, in the same batch (one engine call)
        E = np.eye(sysm.d)
        X += [x + s1 * h * (q + s2 * E[j]) for j in range(sysm.d) for s1 in (1, -1) for s2 in (1, -1)]
    img = _map_images(sysm, y, X)
    if img is None:
        return None
    f0, fp, fm, fp2, fm2 = img[:5]
    Bqq = (fp - 2 * f0 + fm) / h**2
    if sysm.kind == "fold":
        return 0.5 * float(p @ Bqq)
    Cqqq = (fp2 - 2 * fp + 2 * fm - fm2) / (2 * h**3)
    try:
        w = np.linalg.solve(M - np.eye(sysm.d), Bqq)
    except np.linalg.LinAlgError:
        return None
    pol = img[5:].reshape(sysm.d, 4, sysm.d)  # (j; ++, +-, -+, --) with x + s1 h (q + s2 e_j)
    # B(q+e, q+e) - B(q-e, q-e) = 4 B(q, e): [F(++) + F(-+) - F(+-) - F(--)] / (4 h^2)
    Bqe = (pol[:, 0] + pol[:, 2] - pol[:, 1] - pol[:, 3]) / (4 * h**2)  # row j: B(q, e_j)
    Bqw = w @ Bqe
    return float(p @ Cqqq) / 6.0 - 0.5 * float(p @ Bqw)


def _kappa(mu) -> float | None:
    """kappa = (mu_i + mu_j) / 2 of the pair whose product is nearest 1 (the NS pair: cos theta on
    the unit circle, (mu + 1/mu)/2 for a neutral saddle): kappa = 1, -1, -1/2, 0 at the strong
    resonances 1:1, 1:2, 1:3, 1:4."""
    mu = np.asarray(mu)
    best = None
    for i in range(len(mu)):
        for j in range(i + 1, len(mu)):
            d = abs(mu[i] * mu[j] - 1.0)
            if best is None or d < best[0]:
                best = (d, 0.5 * float((mu[i] + mu[j]).real))
    return None if best is None else best[1]


def smooth_tests(sysm: "_CurveSystem", y, M, ref=None) -> tuple[dict, tuple]:
    """The smooth codimension-two test functions at a curve point (names of SMOOTH_CODIM2), and
    the oriented null vectors (q, p) (kept continuous along the curve by ``ref``, the previous
    point's; a cusp's coefficient and p.q depend on their orientation)."""
    out: dict = {}
    d = sysm.d
    out["det(M-I)"] = float(np.linalg.det(M - np.eye(d)))
    out["det(M+I)"] = float(np.linalg.det(M + np.eye(d)))
    if sysm.graze:
        return out, None
    if sysm.kind == "ns":
        k = _kappa(np.linalg.eigvals(M))
        if k is not None:
            out.update({"kappa-1": k - 1.0, "kappa+1": k + 1.0, "kappa+1/2": k + 0.5, "kappa": k})
        return out, None
    q, p = _null_pair(sysm.matrix(M))
    if ref is not None:
        q = q if q @ ref[0] >= 0 else -q
        p = p if p @ ref[1] >= 0 else -p
    if d >= 4 and sysm.kind == "pd":
        out["pq"] = float(p @ q)
    c = normal_form_coefficient(sysm, y, M, q, p)
    if c is not None:
        out["flip-coefficient" if sysm.kind == "pd" else "fold-coefficient"] = c
    return out, (q, p)


def _smooth_codim2(sysm: "_CurveSystem", y, t, ds, ta: dict, tb: dict, ref, out: list) -> None:
    """Locate every smooth codimension-two point between two accepted points (arclength 0 and ds
    from y along t) whose test function changes sign: brentq in arclength, each trial a corrector
    solve -- the event location of the one-parameter continuation."""
    cache: dict = {}

    def at(s):
        if s not in cache:
            yy, _, MM = sysm.correct(y + s * t, anchor=y, direction=t, ds=s)
            cache[s] = (yy, MM, None if yy is None else smooth_tests(sysm, yy, MM, ref)[0])
        return cache[s]

    from scipy.optimize import brentq

    for typ, name in SMOOTH_CODIM2.get(sysm.kind, {}).items():
        a, b = ta.get(name), tb.get(name)
        if a is None or b is None or a * b > 0 or a == b:
            continue
        if sysm.kind == "ns" and typ in ("fold-ns", "flip-ns") and not (
                abs(ta.get("kappa", 9)) < 1 and abs(tb.get("kappa", 9)) < 1):
            continue  # a neutral saddle's factor (mu+-1)(1/mu+-1), not a multiplier at +-1

        def f(s, name=name, a=a, b=b):
            if s == 0.0:
                return a
            if s == ds:
                return b
            yy, _, tt = at(s)
            if yy is None or tt.get(name) is None:
                raise FloatingPointError("corrector failed during codimension-two location")
            return tt[name]

        try:
            s = brentq(f, 0.0, ds, xtol=SMOOTH_CODIM2_TOL, rtol=1e-15, maxiter=100)
        except (FloatingPointError, ValueError):
            continue
        if not 0.0 < s < ds:
            continue
        yy, MM, tt = at(s)
        if abs(tt[name]) > 1e-5 * max(abs(a), abs(b)):
            continue  # a jump (the test function is discontinuous at a grazing), not a zero
        _report(sysm, typ, name, yy, MM, tt, out)
    if sysm.kind == "ns":
        _touching_resonance(sysm, y, t, ds, ta, tb, at, out)


def _kappa_slope(sysm, y, t, h=1e-6):
    """d kappa / ds along the direction t at y (central difference of the monodromy's kappa)."""
    runs = sysm._runs([y + h * t, y - h * t])
    if any(r is None for r in runs):
        return None
    ka, kb = (_kappa(np.linalg.eigvals(r[1])) for r in runs)
    return None if ka is None or kb is None else (ka - kb) / (2 * h)


def _touching_resonance(sysm, y, t, ds, ta, tb, at, out) -> None:
    """A 1:1 / 1:2 point where kappa touches +-1 without crossing (the pair passes through
    theta = 0 / pi on the unit circle, a semisimple double multiplier): the zero of d kappa / ds
    between the two points by brentq, reported when |kappa -+ 1| <= 1e-9 there."""
    from scipy.optimize import brentq

    for typ, name, sgn in (("1:1", "kappa-1", 1.0), ("1:2", "kappa+1", -1.0)):
        a, b = ta.get(name), tb.get(name)
        if a is None or b is None or a * b <= 0 or min(abs(a), abs(b)) > 0.5:
            continue
        ga, gb = _kappa_slope(sysm, y, t), None
        yb = at(ds)[0]
        if yb is not None:
            gb = _kappa_slope(sysm, yb, t)
        if ga is None or gb is None or ga * gb > 0 or ga * sgn < 0:
            continue  # kappa must move toward +-1 and then away

        def g(s):
            yy = at(s)[0]
            v = None if yy is None else _kappa_slope(sysm, yy, t)
            if v is None:
                raise FloatingPointError("corrector failed during codimension-two location")
            return v

        try:
            s = brentq(g, 0.0, ds, xtol=SMOOTH_CODIM2_TOL, rtol=1e-15, maxiter=100)
        except (FloatingPointError, ValueError):
            continue
        yy, MM, tt = at(s)
        if yy is not None and abs(tt[name]) <= 1e-9:
            _report(sysm, typ, name, yy, MM, tt, out)


def _report(sysm, typ, name, yy, MM, tt, out) -> None:
    """Append a located smooth codimension-two point: parameters, section point, multipliers, the
    test function and its value there (NS: the pair's angle theta)."""
    mu = floquet_multipliers(MM)
    ev = {"type": typ, "params": {sysm.P: float(yy[sysm.iP]), sysm.Q: float(yy[sysm.iQ])},
          "fixed_point": [float(c) for c in yy[:sysm.d]],
          "multipliers": [[float(z.real), float(z.imag)] for z in mu],
          "test": name, "test_value": float(tt[name])}
    if sysm.kind == "ns":
        ev["theta"] = ns_detail(mu).get("angle")
    out.append(ev)
