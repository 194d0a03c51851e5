"""High-precision reference integrator (mpmath, Taylor series) for short horizons.

This is the independent truth that the tests and ``gearsym verify`` compare the fast engine with.
It integrates eq. (20)-(22) of the paper,

    x1' = x2,
    x2' = -2 xi x2 - (1 + k1 cos(omega t)) f(x1) + f_av + f_e omega^2 cos(omega t + phi),

with ``f`` the dead zone (21), at ``dps`` significant decimal digits (default 40).

Method
------
In region ``D_r`` the field is linear with coefficients in span(1, cos omega t, sin omega t),

    x' = A_r(t) x + b_r(t),   A_r(t) = sum_q beta_q(t) A[r, q],   b_r(t) = sum_q beta_q(t) W[r, q],
    beta = (1, cos omega t, sin omega t).

The tables ``A``, ``W`` are derived here *directly* from :class:`~gearsym.params.GearParams` and the
dead-zone branches ``g_r(x1) = kappa_r (x1 - d_r)`` (an independent derivation from the symbolic
layer's; the tests check that both give the same field as ``codegen.numeric_system().mp_fields``).
Around ``t0`` the solution is the series ``x(t0 + s) = sum_k X_k s^k`` with

    (k + 1) X_{k+1} = sum_{m=0}^{k} A_m X_{k-m} + b_k,

where ``A_m``, ``b_m`` are the Taylor coefficients of ``A_r(t0 + s)``, ``b_r(t0 + s)`` obtained from
``cos(omega t0 + omega s)`` and ``sin(omega t0 + omega s)``.  The order is ``N = max(30, 1.5 dps)``
and the step ``h`` is chosen from the last two coefficients so that the truncation error
``|X_N| h^N`` is below ``10^-(dps+5)`` relative to the state (the series converges everywhere:
the coefficients are entire functions of t).

Crossings of ``u = +-1`` are found exactly on the series.  The real roots of the velocity polynomial
``u'(t0 + s)`` in the step are isolated by Descartes' rule of signs with bisection
(Vincent-Collins-Akritas), which makes ``u`` monotone between consecutive critical points; a
sign change of ``u -+ 1`` between two of them brackets a crossing, including a short excursion
across a boundary and back inside one step.  The crossing time is refined by safeguarded Newton
to full precision and the integration restarts in the new region from the crossing state.

The variational equation ``Y' = A_r(t) Y`` (``Y(t0) = I``) is integrated with the same series.
At a crossing ``Y`` is multiplied by the saltation matrix

    S = I + (f+ - f-) grad(h)^T / (grad(h) . f-),      h = x1 -+ 1,

with ``f-``, ``f+`` the fields before and after the crossing at the crossing state; for this model
(continuous field) ``S = I``, but it is computed from the general formula.

Global mpmath precision is never changed: everything runs inside ``mpmath.workdps``.
"""

from __future__ import annotations

from dataclasses import dataclass
from numbers import Real
from typing import Any, Iterable, Sequence

import mpmath
from mpmath import mp, mpf

from ..errors import InputError, NumericalFault
from ..params import GearParams

__all__ = [
    "PreciseCrossing",
    "PreciseResult",
    "precise_flow",
    "precise_poincare",
    "region_tables",
    "precise_field",
]

#: Guard digits carried on top of the requested ``dps``.
GUARD_DIGITS = 10
#: Default step cap (dimensionless time); keeps the velocity polynomial's root count small.
DEFAULT_MAX_STEP = 4.0

#: Dead-zone branch per region index r = 0, 1, 2 (D1, D2, D3): g_r(x1) = kappa_r (x1 - d_r).
#: The same branches as ``gearsym.symbolic.model.REGIONS`` (the tests check it).
BRANCHES: tuple[tuple[int, int], ...] = ((1, 1), (0, 0), (1, -1))
REGION_NAMES = ("D1", "D2", "D3")
#: Boundaries of each region as (u value c, inside sign sigma): inside means sigma (u - c) > 0.
REGION_BOUNDARIES: tuple[tuple[tuple[int, int], ...], ...] = (
    ((1, +1),),
    ((1, -1), (-1, +1)),
    ((-1, -1),),
)
#: (region before, region after) -> boundary subset name of eq. (11).
SUBSET_OF: dict[tuple[int, int], str] = {(0, 1): "dD12", (1, 0): "dD21", (1, 2): "dD23", (2, 1): "dD32"}


@dataclass(frozen=True)
class PreciseCrossing:
    """A crossing of a switching boundary ``u = +-1`` located to full precision.

    ``t`` is the crossing time, ``x = (u, u')`` the state there (``u`` exactly +-1), ``subset`` the
    boundary subset ``'dD12'``, ``'dD21'``, ``'dD23'`` or ``'dD32'`` of
    ``gearsym.symbolic.model.BOUNDARY_SUBSETS`` (``dD_ij`` is crossed from ``D_i`` into ``D_j``).
    """

    t: mpf
    x: tuple[mpf, mpf]
    subset: str


@dataclass(frozen=True)
class PreciseResult:
    """Result of :func:`precise_flow`.

    ``times``: the requested times (mpf); ``states``: ``x(t)`` at each of them; ``crossings``: every
    boundary crossing in ``[t0, times[-1]]`` in time order; ``tangent``: the fundamental matrix
    ``Y(t) = dx(t)/dx(t0)`` (2x2 ``mpmath.matrix``) at each requested time, or ``None`` when not
    asked for; ``n_steps``: the number of Taylor steps taken (a diagnostic).
    """

    times: list
    states: list
    crossings: list
    tangent: list | None
    n_steps: int = 0


# ---------------------------------------------------------------------------------------------
# Coefficients.


def region_tables(params: GearParams) -> tuple[list, list]:
    """The linear-harmonic split (A, W) as nested lists of mpf at the current mpmath precision.

    ``F^(r)(t, x) = sum_q beta_q(t) (A[r][q] x + W[r][q])`` with ``beta = (1, cos wt, sin wt)``;
    with the dead-zone branch ``g_r = kappa_r (x1 - d_r)`` (``BRANCHES``) and
    ``E = f_e omega^2``:

        A[r][0] = [[0, 1], [-kappa_r, -2 xi]],  A[r][1] = [[0, 0], [-kappa_r k1, 0]],  A[r][2] = 0,
        W[r][0] = [0, kappa_r d_r + f_av],  W[r][1] = [0, kappa_r d_r k1 + E cos phi],
        W[r][2] = [0, -E sin phi].

    Parameter floats are converted exactly (binary value) to mpf.

    >>> from gearsym import PAPER
    >>> A, W = region_tables(PAPER)
    >>> [float(v) for v in A[0][0][1]], float(W[1][0][1])
    ([-1.0, -0.048], 0.08)
    """
    xi, k1, om, fe, fav, phi = (mpf(getattr(params, n)) for n in ("xi", "k1", "omega", "f_e", "f_av", "phi"))
    E = fe * om**2
    zero = mpf(0)
    A, W = [], []
    for kappa, d in BRANCHES:
        A.append(
            [
                [[zero, mpf(1)], [mpf(-kappa), -2 * xi]],
                [[zero, zero], [-kappa * k1, zero]],
                [[zero, zero], [zero, zero]],
            ]
        )
        W.append(
            [
                [zero, kappa * d + fav],
                [zero, kappa * d * k1 + E * mpmath.cos(phi)],
                [zero, -E * mpmath.sin(phi)],
            ]
        )
    return A, W


def precise_field(params: GearParams, region: int, t: Any, x: Sequence[Any], *, dps: int = 40) -> tuple[mpf, mpf]:
    """The field F^(r)(t, x) = A_r(t) x + b_r(t) of the reference integrator (eq. (22)), in mpf.

    ``region`` is the index 0, 1, 2 (D1, D2, D3).  The tests compare it with
    ``codegen.numeric_system().mp_fields``.

    >>> from gearsym import GearParams
    >>> [round(float(v), 12) for v in precise_field(GearParams(f_e=0.0, f_av=0.1), 1, 0, (0, 2))]
    [2.0, 0.004]
    """
    _check_region(region)
    dps = _check_dps(dps)
    with mp.workdps(dps + GUARD_DIGITS):
        tt = _to_mpf("t", t)
        xx = _check_state("x", x)
        A, W = region_tables(params)
        om = mpf(params.omega)
        beta = (mpf(1), mpmath.cos(om * tt), mpmath.sin(om * tt))
        out = []
        for i in range(2):
            acc = mpf(0)
            for q in range(3):
                acc += beta[q] * (A[region][q][i][0] * xx[0] + A[region][q][i][1] * xx[1] + W[region][q][i])
            out.append(acc)
        return (+out[0], +out[1])


# ---------------------------------------------------------------------------------------------
# Input validation (one-line messages naming the bad value).


def _to_mpf(name: str, value: Any) -> mpf:
    if isinstance(value, bool):
        raise InputError(f"{name}={value!r} is not a real number")
    if isinstance(value, str):
        try:
            v = mpf(value)
        except (ValueError, TypeError):
            raise InputError(f"{name}={value!r} is not a real number") from None
    elif isinstance(value, mpf):
        v = +value
    elif isinstance(value, Real):
        v = mpf(float(value)) if not isinstance(value, int) else mpf(value)
    else:
        try:
            import numpy as np

            if isinstance(value, np.floating | np.integer):
                v = mpf(float(value))
            else:
                raise TypeError
        except TypeError:
            raise InputError(f"{name}={value!r} is not a real number") from None
    if not mpmath.isfinite(v):
        raise InputError(f"{name}={value!r} is not finite")
    return v


def _check_state(name: str, x: Any) -> tuple[mpf, mpf]:
    try:
        items = list(x)
    except TypeError:
        raise InputError(f"{name}={x!r} must be a pair (u, u')") from None
    if len(items) != 2:
        raise InputError(f"{name}={x!r} must be a pair (u, u'), got {len(items)} components")
    return (_to_mpf(f"{name}[0]", items[0]), _to_mpf(f"{name}[1]", items[1]))


def _check_dps(dps: Any) -> int:
    if isinstance(dps, bool) or not isinstance(dps, int) or not (15 <= dps <= 1000):
        raise InputError(f"dps={dps!r} must be an integer in [15, 1000]")
    return dps


def _check_region(region: Any) -> None:
    if isinstance(region, bool) or region not in (0, 1, 2):
        raise InputError(f"region={region!r} must be 0, 1 or 2 (D1, D2, D3)")


def _check_params(params: Any) -> None:
    if not isinstance(params, GearParams):
        raise InputError(f"params={params!r} is not a GearParams")


# ---------------------------------------------------------------------------------------------
# Series machinery.


class _Model:
    """mpf coefficient tables and per-step Taylor series of the fields (internal)."""

    def __init__(self, params: GearParams, dps: int):
        self.dps = dps
        self.order = max(30, int(1.5 * dps))
        self.tol = mpf(10) ** (-(dps + 5))
        self.tiny = mpf(10) ** (-(dps + 3))
        self.omega = mpf(params.omega)
        self.A, self.W = region_tables(params)
        # structure: which entries are constant / vanish (so the recursion skips them)
        self.kinds = []
        for r in range(3):
            ka = [[self._kind([self.A[r][q][i][j] for q in range(3)]) for j in range(2)] for i in range(2)]
            kb = [self._kind([self.W[r][q][i] for q in range(3)]) for i in range(2)]
            self.kinds.append((ka, kb))
        # Taylor coefficients of cos(omega s), sin(omega s)
        N = self.order
        self.cos_s, self.sin_s = [], []
        p = mpf(1)
        for m in range(N + 1):
            if m > 0:
                p = p * self.omega / m
            self.cos_s.append((p, 0, -p, 0)[m % 4])
            self.sin_s.append((0, p, 0, -p)[m % 4])

    @staticmethod
    def _kind(cq: list) -> str:
        if all(c == 0 for c in cq):
            return "zero"
        if cq[1] == 0 and cq[2] == 0:
            return "const"
        return "harmonic"

    def field(self, r: int, t: mpf, x: Sequence[mpf]) -> tuple[mpf, mpf]:
        beta = (mpf(1), mpmath.cos(self.omega * t), mpmath.sin(self.omega * t))
        A, W = self.A[r], self.W[r]
        return tuple(
            mpmath.fsum(beta[q] * (A[q][i][0] * x[0] + A[q][i][1] * x[1] + W[q][i]) for q in range(3))
            for i in range(2)
        )

    def series(self, r: int, t0: mpf, vecs: list, inhomogeneous: list) -> list:
        """Taylor coefficients [[X1_k], [X2_k]] for each initial vector in ``vecs``.

        ``inhomogeneous[v]`` says whether b_r enters (state) or not (tangent columns).
        """
        N = self.order
        C, S = mpmath.cos(self.omega * t0), mpmath.sin(self.omega * t0)
        cm = [C * a - S * b for a, b in zip(self.cos_s, self.sin_s)]
        sm = [S * a + C * b for a, b in zip(self.cos_s, self.sin_s)]
        A, W = self.A[r], self.W[r]
        ka, kb = self.kinds[r]

        def seq(c0, c1, c2):
            out = [c1 * cm[m] + c2 * sm[m] for m in range(N + 1)]
            out[0] += c0
            return out

        a = [[None, None], [None, None]]
        for i in range(2):
            for j in range(2):
                if ka[i][j] == "const":
                    a[i][j] = A[0][i][j]
                elif ka[i][j] == "harmonic":
                    a[i][j] = seq(A[0][i][j], A[1][i][j], A[2][i][j])
        b = [None, None]
        for i in range(2):
            if kb[i] == "const":
                b[i] = [W[0][i]] + [mpf(0)] * N
            elif kb[i] == "harmonic":
                b[i] = seq(W[0][i], W[1][i], W[2][i])
        fdot = mpmath.fdot
        result = []
        for vec, inh in zip(vecs, inhomogeneous):
            X = [[vec[0]], [vec[1]]]
            for k in range(N):
                new = []
                for i in range(2):
                    acc = b[i][k] if (inh and b[i] is not None) else mpf(0)
                    for j in range(2):
                        kind = ka[i][j]
                        if kind == "zero":
                            continue
                        if kind == "const":
                            acc += a[i][j] * X[j][k]
                        else:
                            acc += fdot(a[i][j][: k + 1], X[j][k::-1])
                    new.append(acc / (k + 1))
                X[0].append(new[0])
                X[1].append(new[1])
            result.append(X)
        return result

    def step_size(self, series: list, cap: mpf) -> mpf:
        """h with |X_k| h^k <= tol * scale for the last two orders k = N-1, N of every series."""
        N = self.order
        h = cap
        for X in series:
            scale = 1 + max(abs(X[0][0]), abs(X[1][0]))
            for k in (N - 1, N):
                ck = max(abs(X[0][k]), abs(X[1][k]))
                if ck > 0:
                    h = min(h, mpmath.root(self.tol * scale / ck, k))
        return h * mpf("0.9")


def _horner(c: Sequence[mpf], s: mpf) -> mpf:
    acc = mpf(0)
    for ck in reversed(c):
        acc = acc * s + ck
    return acc


def _deriv(c: Sequence[mpf]) -> list:
    return [k * c[k] for k in range(1, len(c))]


def _taylor_shift1(c: list) -> list:
    """Coefficients of p(z + 1) from those of p(z)."""
    a = list(c)
    n = len(a) - 1
    for i in range(n):
        for j in range(n - 1, i - 1, -1):
            a[j] += a[j + 1]
    return a


def _sign_variations(c: Sequence[mpf]) -> int:
    signs = [1 if v > 0 else -1 for v in c if v != 0]
    return sum(1 for p, q in zip(signs, signs[1:]) if p != q)


def _descartes01(p: list) -> int:
    """Upper bound (exact when 0 or 1) on the number of roots of p in (0, 1)."""
    return _sign_variations(_taylor_shift1(list(reversed(p))))


def _isolate(p: list, a: mpf, b: mpf, depth: int, max_depth: int, out: list) -> None:
    """Intervals (a', b') each holding exactly one root of p((s - a)/(b - a)), or tiny intervals."""
    v = _descartes01(p)
    if v == 0:
        return
    if v == 1:
        out.append((a, b, True))
        return
    if depth >= max_depth:
        out.append((a, b, False))
        return
    m = (a + b) / 2
    left = [c / mpf(2) ** k for k, c in enumerate(p)]
    right = _taylor_shift1(left)
    _isolate(left, a, m, depth + 1, max_depth, out)
    if right[0] == 0:
        out.append((m, m, False))
    _isolate(right, m, b, depth + 1, max_depth, out)


def _real_roots(c: list, h: mpf, max_depth: int) -> list:
    """Points of (0, h) containing every real root of the polynomial sum c_k s^k (sorted).

    Isolated simple roots are refined; unresolved clusters contribute their midpoint (safe: extra
    points only refine the monotone partition).
    """
    while len(c) > 1 and c[-1] == 0:
        c = c[:-1]
    if len(c) <= 1:
        return []
    p = [ck * h**k for k, ck in enumerate(c)]
    intervals: list = []
    _isolate(p, mpf(0), mpf(1), 0, max_depth, intervals)
    dc = _deriv(c)
    roots = []
    for a, b, simple in intervals:
        if simple:
            roots.append(_newton_bracket(c, dc, a * h, b * h, increasing=_horner(c, b * h) > _horner(c, a * h)))
        else:
            roots.append((a + b) / 2 * h)
    return sorted(roots)


def _newton_bracket(c: list, dc: list, lo: mpf, hi: mpf, *, increasing: bool, eps: mpf | None = None) -> mpf:
    """Root of the monotone polynomial c on [lo, hi] (sign change assumed), safeguarded Newton."""
    eps = eps if eps is not None else mpf(2) ** (-mp.prec + 4) * (1 + abs(hi))
    sgn = 1 if increasing else -1

    def g(s):
        return sgn * _horner(c, s)

    glo, ghi = g(lo), g(hi)
    if glo >= 0:
        return lo
    if ghi <= 0:
        return hi
    s = (lo + hi) / 2
    for _ in range(400):
        gs = g(s)
        if gs == 0:
            return s
        if gs < 0:
            lo = s
        else:
            hi = s
        d = sgn * _horner(dc, s)
        s_new = s - gs / d if d != 0 else (lo + hi) / 2
        if not (lo < s_new < hi):
            s_new = (lo + hi) / 2
        if abs(s_new - s) <= eps or hi - lo <= eps:
            return s_new
        s = s_new
    return s  # pragma: no cover - the bracket shrinks geometrically


# ---------------------------------------------------------------------------------------------
# The integrator.


def _initial_region(model: _Model, t: mpf, x: tuple[mpf, mpf]) -> int:
    u = x[0]
    if u > 1:
        return 0
    if u < -1:
        return 2
    if -1 < u < 1:
        return 1
    c = 1 if u == 1 else -1
    plus, minus = (0, 1) if c == 1 else (1, 2)
    return plus if _heading(model, plus, t, x, c) > 0 else minus


def _heading(model: _Model, region: int, t: mpf, x: tuple[mpf, mpf], c: int) -> int:
    """Sign of u(t + s) - c for small s > 0 at a boundary point: sign of u', else of u'', else of
    the first nonzero Taylor coefficient of u (from the series in ``region``); +1 if all vanish."""
    scale = 1 + abs(x[1])
    if abs(x[1]) > model.tiny * scale:
        return 1 if x[1] > 0 else -1
    a = model.field(region, t, x)[1]
    if abs(a) > model.tiny:
        return 1 if a > 0 else -1
    X = model.series(region, t, [x], [True])[0]
    for ck in X[0][1:]:
        if abs(ck) > model.tiny:
            return 1 if ck > 0 else -1
    return 1


def _region_after(model: _Model, old: int, t: mpf, x: tuple[mpf, mpf], c: int) -> int:
    plus, minus = (0, 1) if c == 1 else (1, 2)
    side = plus if old == minus else minus
    return side if _heading(model, side, t, x, c) == (1 if side == plus else -1) else old


def _saltation(model: _Model, old: int, new: int, t: mpf, x: tuple[mpf, mpf]):
    """S = I + (f+ - f-) grad(h)^T / (grad(h) . f-), grad(h) = (1, 0) for h = x1 -+ 1."""
    fm = model.field(old, t, x)
    fp = model.field(new, t, x)
    grad = (mpf(1), mpf(0))
    denom = grad[0] * fm[0] + grad[1] * fm[1]
    diff = (fp[0] - fm[0], fp[1] - fm[1])
    S = mpmath.eye(2)
    if max(abs(diff[0]), abs(diff[1])) <= model.tiny * (1 + abs(fm[1])):
        return S  # continuous field: the correction vanishes (also at a grazing point)
    if abs(denom) <= model.tiny:
        raise NumericalFault(f"grazing crossing at t={mpmath.nstr(t, 15)}: saltation matrix is unbounded")
    for i in range(2):
        for j in range(2):
            S[i, j] += diff[i] * grad[j] / denom
    return S


def _integrate(params, x0, t0, times, dps, tangent, max_step):
    model = _Model(params, dps)
    t = t0
    x = x0
    r = _initial_region(model, t, x)
    Y = mpmath.eye(2) if tangent else None
    states, tangents, crossings = [], [], []
    n_steps = 0
    zero_advances = 0
    max_depth = int(3.4 * (dps + GUARD_DIGITS))
    for target in times:
        while True:
            remaining = target - t
            if remaining <= 0:
                break
            vecs = [x]
            inh = [True]
            if tangent:
                vecs += [(Y[0, 0], Y[1, 0]), (Y[0, 1], Y[1, 1])]
                inh += [False, False]
            ser = model.series(r, t, vecs, inh)
            h = model.step_size(ser, max_step)
            last = h >= remaining
            if last:
                h = remaining
            n_steps += 1
            U, V = ser[0][0], ser[0][1]
            dU = _deriv(U)
            # critical points of the polynomial u in (0, h): u is monotone between consecutive ones
            pts = [mpf(0)] + [s for s in _real_roots(dU, h, max_depth) if 0 < s < h] + [h]
            hit = None  # (s, c)
            for c, sigma in REGION_BOUNDARIES[r]:
                gvals = [sigma * (_horner(U, s) - c) for s in pts]
                for i in range(1, len(pts)):
                    if gvals[i] < 0 <= gvals[i - 1]:
                        cu = list(U)
                        cu[0] = cu[0] - c
                        s_star = _newton_bracket(cu, dU, pts[i - 1], pts[i], increasing=sigma < 0)
                        if hit is None or s_star < hit[0]:
                            hit = (s_star, c)
                        break
            if hit is None:
                x = (_horner(U, h), _horner(V, h))
                if tangent:
                    Y = _tangent_at(ser, h)
                t = target if last else t + h
                zero_advances = 0
                continue
            s_star, c = hit
            zero_advances = zero_advances + 1 if s_star == 0 else 0
            if zero_advances > 4:
                raise NumericalFault(f"no progress at a crossing near t={mpmath.nstr(t, 15)} (degenerate grazing)")
            tc = t + s_star
            xc = (mpf(c), _horner(V, s_star))
            if tangent:
                Y = _tangent_at(ser, s_star)
            new = _region_after(model, r, tc, xc, c)
            if new != r:
                if tangent:
                    Y = _saltation(model, r, new, tc, xc) * Y
                crossings.append(PreciseCrossing(tc, xc, SUBSET_OF[(r, new)]))
                r = new
            t, x = tc, xc
        states.append((+x[0], +x[1]))
        if tangent:
            tangents.append(Y.copy())
    return states, crossings, (tangents if tangent else None), n_steps


def _tangent_at(ser: list, s: mpf):
    Y = mpmath.matrix(2, 2)
    for col in range(2):
        Xc = ser[1 + col]
        Y[0, col] = _horner(Xc[0], s)
        Y[1, col] = _horner(Xc[1], s)
    return Y


def precise_flow(
    params: GearParams,
    x0: Sequence[Any],
    t0: Any,
    times: Iterable[Any],
    *,
    dps: int = 40,
    tangent: bool = False,
    max_step: Any = DEFAULT_MAX_STEP,
) -> PreciseResult:
    """Integrate eq. (20)-(22) from ``x(t0) = x0`` to each of ``times`` at ``dps`` digits.

    Solves ``x1' = x2``, ``x2' = -2 xi x2 - (1 + k1 cos wt) f(x1) + f_av + f_e w^2 cos(wt + phi)``
    by Taylor series region by region, locating every crossing of ``u = +-1`` (module docstring).

    Parameters
    ----------
    params : the model parameters (floats are taken at their exact binary value).
    x0 : initial state ``(u, u')``; numbers or decimal strings (``"0.1"`` is exact to ``dps``).
    t0 : initial time.
    times : output times, finite, sorted, each ``>= t0`` (repeats allowed).
    dps : decimal digits (>= 15; the reference uses 30+); ``dps + 10`` are carried internally.
    tangent : also integrate ``Y' = A_r(t) Y``, ``Y(t0) = I``, with saltation at crossings.
    max_step : largest Taylor step (time units, > 0).

    Returns
    -------
    PreciseResult with ``states[i] = x(times[i])``, all crossings, and ``tangent[i] = Y(times[i])``.

    Example
    -------
    >>> from gearsym import PAPER
    >>> res = precise_flow(PAPER, (1.2, 0), 0, [PAPER.period], dps=30)
    >>> [c.subset for c in res.crossings][:2]
    ['dD12', 'dD21']
    """
    _check_params(params)
    dps = _check_dps(dps)
    if not isinstance(tangent, bool):
        raise InputError(f"tangent={tangent!r} must be True or False")
    with mp.workdps(dps + GUARD_DIGITS):
        x0m = _check_state("x0", x0)
        t0m = _to_mpf("t0", t0)
        ms = _to_mpf("max_step", max_step)
        if ms <= 0:
            raise InputError(f"max_step={max_step!r} must be > 0")
        try:
            raw = list(times)
        except TypeError:
            raise InputError(f"times={times!r} must be a sequence of numbers") from None
        if not raw:
            raise InputError("times=[] is empty; give at least one output time")
        tm = [_to_mpf(f"times[{i}]", v) for i, v in enumerate(raw)]
        for i, v in enumerate(tm):
            if v < t0m:
                raise InputError(f"times[{i}]={raw[i]!r} is before t0={t0!r}; times must be >= t0")
            if i and v < tm[i - 1]:
                raise InputError(f"times[{i}]={raw[i]!r} is smaller than times[{i - 1}]={raw[i - 1]!r}; times must be sorted")
        states, crossings, tangents, n_steps = _integrate(params, x0m, t0m, tm, dps, tangent, ms)
        return PreciseResult(tm, states, crossings, tangents, n_steps)


def precise_poincare(
    params: GearParams, x0: Sequence[Any], n_periods: int, *, theta: Any = 0.0, dps: int = 40
) -> list:
    """Stroboscopic Poincaré points ``x(t0 + k T)``, ``k = 0, 1, ..., n_periods`` at ``dps`` digits.

    ``T = 2 pi / omega`` and ``t0 = theta / omega`` (both computed in mpf); the list has
    ``n_periods + 1`` entries, the first being ``x0`` itself (so ``result[k] = P^k(x0)``).

    >>> from gearsym import GearParams
    >>> pts = precise_poincare(GearParams(f_av=0.25), (1.25, 0), 1, dps=20)
    >>> len(pts), float(pts[0][0])
    (2, 1.25)
    """
    _check_params(params)
    dps = _check_dps(dps)
    if isinstance(n_periods, bool) or not isinstance(n_periods, int) or n_periods < 0:
        raise InputError(f"n_periods={n_periods!r} must be an integer >= 0")
    with mp.workdps(dps + GUARD_DIGITS):
        om = mpf(params.omega)
        th = _to_mpf("theta", theta)
        T = 2 * mp.pi / om
        t0 = th / om
        times = [t0 + k * T for k in range(n_periods + 1)]
        return precise_flow(params, x0, t0, times, dps=dps).states
