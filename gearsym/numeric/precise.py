"""High-precision reference integrator (mpmath, Taylor series) for short horizons.

This is the independent truth that the tests and ``gearsym verify`` compare the fast engine with.
It integrates any one-coordinate model of the class of :mod:`gearsym.model.spec` (the paper's
eq. (20)-(22) is one of them),

    m u'' + C u' + K u + sum_e l_e (d_e c_e l_e u' + k_e(t) g_e(l_e u))
        = load + sum_f a_f cos(m_f omega t + p_f),
    k_e(t) = s_0 + sum_m s_m cos(m omega t + psi_m),
    g_e(delta) = delta - b+ (delta > b+),  0 (-b- <= delta <= b+),  delta + b- (delta < -b-),

with ``d_e = 1`` always or only outside the gap (``damping_when = "contact"``), at ``dps``
significant decimal digits (default 40).  For the paper's model ``m = 1, C = K = 0``, one element
with ``l = 1, b+- = 1, c = 2 xi`` always, ``k(t) = 1 + k1 cos wt`` and one forcing
``f_e omega^2 cos(wt + phi)`` plus the load ``f_av``:

    x1' = x2,
    x2' = -2 xi x2 - (1 + k1 cos(omega t)) f(x1) + f_av + f_e omega^2 cos(omega t + phi).

Method
------
Regions are the intervals of u between the sorted boundary values ``b+_e / l_e`` and
``-b-_e / l_e`` of all elements, ``D1`` the top one.  In region ``D_r`` every element is on one
branch ``g_e = kappa_e (l_e u - d_e)`` (``kappa = 1, d = b+`` above its gap, ``kappa = 1,
d = -b-`` below, ``kappa = 0`` inside) and the field is linear with coefficients in the span of
``beta = (1, cos wt, sin wt, cos 2wt, sin 2wt, .., cos Hwt, sin Hwt)``,

    x' = A_r(t) x + b_r(t),   A_r(t) = sum_q beta_q(t) A[r, q],   b_r(t) = sum_q beta_q(t) W[r, q],

    A[r, q] = [[0, delta_q0], [-(K delta_q0 + sum_e kappa_e l_e^2 k_e[q]) / m,
                               -(C + sum_e [d_e active] c_e l_e^2) delta_q0 / m]],
    W[r, q] = [0, (load delta_q0 + a[q] + sum_e kappa_e l_e d_e k_e[q]) / m],

where ``k_e[q]``, ``a[q]`` are the coefficients of k_e(t) and of the forcing over ``beta``
(``s cos(m wt + psi) = s cos psi cos mwt - s sin psi sin mwt``).  The tables are derived *here*
from the model's own data -- every entry of its :class:`~gearsym.model.spec.Structure` (mass,
damping, stiffness, load, forcing, elements) evaluated at the model's values with mpmath at the
working precision (the entries are lambdified with ``modules="mpmath"``, one function per entry)
-- independently of the symbolic layer's regions and of :mod:`gearsym.codegen` (the tests check
that both give the same field as ``codegen.compile_model(..).mp_fields``).
Around ``t0`` the solution is the series ``x(t0 + s) = sum_k X_k s^k`` with

    (k + 1) X_{k+1} = sum_{m=0}^{k} A_m X_{k-m} + b_k,

where ``A_m``, ``b_m`` are the Taylor coefficients of ``A_r(t0 + s)``, ``b_r(t0 + s)`` obtained from
``cos(j omega t0 + j omega s)`` and ``sin(j omega t0 + j omega s)``, j = 1 .. H.  The order is
``N = max(30, 1.5 dps)`` and the step ``h`` is chosen from the last two coefficients so that the
truncation error ``|X_N| h^N`` is below ``10^-(dps+5)`` relative to the state (the series
converges everywhere: the coefficients are entire functions of t).

Crossings of the boundaries are found exactly on the series.  The real roots of the velocity
polynomial ``u'(t0 + s)`` in the step are isolated by Descartes' rule of signs with bisection
(Vincent-Collins-Akritas), which makes ``u`` monotone between consecutive critical points; a
sign change of ``u - c`` (c a boundary of the region) between two of them brackets a crossing,
including a short excursion across a boundary and back inside one step.  The crossing time is
refined by safeguarded Newton to full precision and the integration restarts in the new region
from the crossing state.

The variational equation ``Y' = A_r(t) Y`` (``Y(t0) = I``) is integrated with the same series.
At a crossing ``Y`` is multiplied by the saltation matrix

    S = I + (f+ - f-) grad(h)^T / (grad(h) . f-),      h = x1 - c,  grad(h) = (1, 0),

with ``f-``, ``f+`` the fields before and after the crossing at the crossing state.  For a
continuous field (the paper's model) ``S = I``; with contact damping the field jumps by
``-+ c l^2 u' / m`` in its second component and ``S = [[1, 0], [-+ c l^2 / m, 1]]`` (a shear).

Global mpmath precision is never changed: everything runs inside ``mpmath.workdps``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from numbers import Real
from typing import Any, Callable, Iterable, Sequence

import mpmath
import sympy as sp
from mpmath import mp, mpf

from ..errors import InputError, NumericalFault
from ..model.convert import as_model
from ..model.spec import Model, Structure
from ..params import GearParams

__all__ = [
    "PreciseCrossing",
    "PreciseResult",
    "PreciseTables",
    "precise_flow",
    "precise_poincare",
    "precise_tables",
    "region_tables",
    "precise_field",
]

#: Guard digits carried on top of the requested ``dps``.
GUARD_DIGITS = 10
#: Default step cap (dimensionless time); keeps the velocity polynomial's root count small.
DEFAULT_MAX_STEP = 4.0

#: The paper's model: dead-zone branch per region index r = 0, 1, 2 (D1, D2, D3),
#: g_r(x1) = kappa_r (x1 - d_r); the same branches as ``gearsym.symbolic.model.REGIONS`` (the
#: tests check it).  General models derive theirs in :func:`precise_tables`.
BRANCHES: tuple[tuple[int, int], ...] = ((1, 1), (0, 0), (1, -1))
REGION_NAMES = ("D1", "D2", "D3")
#: The paper's model: (region before, region after) -> boundary subset name of eq. (11).
SUBSET_OF: dict[tuple[int, int], str] = {(0, 1): "dD12", (1, 0): "dD21", (1, 2): "dD23", (2, 1): "dD32"}


def subset_name(source: int, target: int) -> str:
    """Name ``dD_ij`` of the boundary subset crossed from region index ``source`` into ``target``.

    >>> subset_name(0, 1), subset_name(2, 1)
    ('dD12', 'dD32')
    """
    return f"dD{source + 1}{target + 1}"


@dataclass(frozen=True)
class PreciseCrossing:
    """A boundary crossing located to full precision.

    ``t`` is the crossing time, ``x = (u, u')`` the state there (``u`` exactly the boundary
    value), ``subset`` the boundary subset name ``dD_ij`` (crossed from ``D_i`` into ``D_j``; for
    the paper ``'dD12'``, ``'dD21'``, ``'dD23'`` or ``'dD32'`` of
    ``gearsym.symbolic.model.BOUNDARY_SUBSETS``); ``code`` the boundary index b (between D_{b+1}
    above and D_{b+2} below) times 2, plus 1 for an upward crossing (the engine's numbering).
    """

    t: mpf
    x: tuple[mpf, mpf]
    subset: str
    code: int = -1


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


@dataclass(frozen=True)
class PreciseTables:
    """The reference's coefficient tables of one model at the current mpmath precision.

    ``A[r][q]`` (2x2 nested lists) and ``W[r][q]`` (pairs) over ``beta`` (module docstring), for
    region index r = 0 .. R-1 from the top and q = 0 .. 2H; ``bounds`` the R-1 boundary values of
    u from the top; ``branches[r]`` the per-element ``(kappa, d)`` of region r; ``omega``; ``H``.
    """

    A: list
    W: list
    bounds: list
    branches: list
    omega: mpf
    H: int

    @property
    def regions(self) -> int:
        """R, the number of regions."""
        return len(self.A)


# ---------------------------------------------------------------------------------------------
# Coefficients, from the model's own data.


@dataclass(frozen=True)
class _Entries:
    """mpmath functions of the parameters for every entry of a one-coordinate structure."""

    mass: Callable
    damping: Callable
    stiffness: Callable
    load: Callable
    forcing: tuple
    elements: tuple


@lru_cache(maxsize=32)
def _entries(structure: Structure) -> _Entries:
    """Lambdify (mpmath) every entry the reference reads; args: the parameters in model order."""
    if structure.n != 1:
        raise InputError(f"the mpmath reference integrates one-coordinate models; model "
                         f"{structure.name!r} has n = {structure.n} coordinates")
    args = structure.symbols

    def lam(e) -> Callable:
        return sp.lambdify(args, sp.sympify(e), modules="mpmath")

    forcing = tuple((f.order, lam(f.amplitude[0]), lam(f.phase)) for f in structure.forcing)
    elements = tuple(
        (lam(e.direction[0]), lam(e.gap_drive), lam(e.gap_back), lam(e.stiffness_mean),
         tuple((h.order, lam(h.amplitude), lam(h.phase)) for h in e.stiffness),
         lam(e.damping), e.damping_when)
        for e in structure.elements
    )
    return _Entries(lam(structure.mass[0][0]), lam(structure.damping[0][0]),
                    lam(structure.stiffness[0][0]), lam(structure.load[0]), forcing, elements)


def _harmonic_coefficients(mean: mpf, terms: Iterable[tuple[int, mpf, mpf]], H: int) -> list:
    """Coefficients over beta of ``mean + sum a cos(m w t + p)``: cos -> a cos p, sin -> -a sin p."""
    c = [mpf(mean)] + [mpf(0)] * (2 * H)
    for m, a, p in terms:
        c[2 * m - 1] += a * mpmath.cos(p)
        c[2 * m] -= a * mpmath.sin(p)
    return c


def precise_tables(params: Any) -> PreciseTables:
    """The linear-harmonic split of every region, derived from the model's data (module docstring).

    Entries are evaluated at the model's values (floats taken at their exact binary value) at the
    current mpmath precision.  Regions: the intervals of u between the distinct sorted boundary
    values ``b+_e / l_e`` and ``-b-_e / l_e`` of all elements, from the top.

    >>> from gearsym.model import gear_model
    >>> tab = precise_tables(gear_model(k=[0.06, 0.03], backlash_back=0.6, damping="contact"))
    >>> tab.regions, tab.H, [float(b) for b in tab.bounds]
    (3, 2, [1.0, -0.6])
    >>> [float(tab.A[r][0][1][1]) for r in range(3)]   # -2 xi in contact, 0 in the gap
    [-0.048, 0.0, -0.048]
    """
    model = as_model(params)
    s = model.structure
    ent = _entries(s)
    p = [mpf(v) for v in model.values]
    H = s.harmonics
    Q = 2 * H + 1
    m = mpf(ent.mass(*p))
    if m == 0:
        raise InputError(f"model {s.name!r}: the mass is zero")
    C, K, load = mpf(ent.damping(*p)), mpf(ent.stiffness(*p)), mpf(ent.load(*p))
    force = _harmonic_coefficients(load, [(o, mpf(a(*p)), mpf(ph(*p))) for o, a, ph in ent.forcing], H)
    elems = []
    cand = []
    for dirf, bpf, bmf, s0f, harm, cf, when in ent.elements:
        le, bp, bm = mpf(dirf(*p)), mpf(bpf(*p)), mpf(bmf(*p))
        kq = _harmonic_coefficients(mpf(s0f(*p)), [(o, mpf(a(*p)), mpf(ph(*p))) for o, a, ph in harm], H)
        elems.append((le, bp, bm, kq, mpf(cf(*p)), when))
        cand += [bp / le, -bm / le]
    bounds = sorted(set(cand), reverse=True)
    # one interior point per region: above the top, between neighbours, below the bottom
    probes = [bounds[0] + 1] + [(a + b) / 2 for a, b in zip(bounds, bounds[1:])] + [bounds[-1] - 1]
    zero = mpf(0)
    A, W, branches = [], [], []
    for u in probes:
        k_lin = [K] + [zero] * (Q - 1)
        c_lin = C
        w = list(force)
        br = []
        for le, bp, bm, kq, c, when in elems:
            delta = le * u
            kappa, d = (1, bp) if delta > bp else ((1, -bm) if delta < -bm else (0, zero))
            br.append((kappa, d))
            if kappa:
                for q in range(Q):
                    k_lin[q] += le * le * kq[q]
                    w[q] += le * d * kq[q]
            if when == "always" or kappa:
                c_lin += c * le * le
        A.append([[[zero, mpf(1) if q == 0 else zero],
                   [-k_lin[q] / m, -c_lin / m if q == 0 else zero]] for q in range(Q)])
        W.append([[zero, w[q] / m] for q in range(Q)])
        branches.append(tuple(br))
    return PreciseTables(A, W, bounds, branches, mpf(model.omega), H)


def region_tables(params: Any) -> tuple[list, list]:
    """The linear-harmonic split (A, W) as nested lists of mpf at the current mpmath precision.

    ``F^(r)(t, x) = sum_q beta_q(t) (A[r][q] x + W[r][q])`` over
    ``beta = (1, cos wt, sin wt, .., cos Hwt, sin Hwt)`` (:func:`precise_tables`).  For the
    paper's model, with the dead-zone branch ``g_r = kappa_r (x1 - d_r)`` (``BRANCHES``) and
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
    tab = precise_tables(params)
    return tab.A, tab.W


def _beta(omega: mpf, t: mpf, H: int) -> list:
    out = [mpf(1)]
    for j in range(1, H + 1):
        out += [mpmath.cos(j * omega * t), mpmath.sin(j * omega * t)]
    return out


def precise_field(params: Any, region: int, t: Any, x: Sequence[Any], *, dps: int = 40) -> tuple[mpf, mpf]:
    """The field F^(r)(t, x) = A_r(t) x + b_r(t) of the reference integrator (eq. (22)), in mpf.

    ``region`` is the index 0 .. R-1 (D1 the top region; for the paper D1, D2, D3).  The tests
    compare it with ``codegen.compile_model(..).mp_fields``.

    >>> from gearsym import GearParams
    >>> [round(float(v), 12) for v in precise_field(GearParams(f_e=0.0, f_av=0.1), 1, 0, (0, 2))]
    [2.0, 0.004]
    """
    _check_params(params)
    dps = _check_dps(dps)
    with mp.workdps(dps + GUARD_DIGITS):
        tab = precise_tables(params)
        _check_region(region, tab.regions)
        tt = _to_mpf("t", t)
        xx = _check_state("x", x)
        beta = _beta(tab.omega, tt, tab.H)
        A, W = tab.A[region], tab.W[region]
        out = []
        for i in range(2):
            acc = mpf(0)
            for q in range(len(beta)):
                acc += beta[q] * (A[q][i][0] * xx[0] + A[q][i][1] * xx[1] + W[q][i])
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


def _check_region(region: Any, n_regions: int) -> None:
    if isinstance(region, bool) or not isinstance(region, int) or not 0 <= region < n_regions:
        names = ", ".join(f"D{r + 1}" for r in range(n_regions))
        raise InputError(f"region={region!r} must be an integer 0..{n_regions - 1} ({names})")


def _check_params(params: Any) -> None:
    if not isinstance(params, (GearParams, Model)):
        raise InputError(f"params={params!r} is not a GearParams or a Model")


# ---------------------------------------------------------------------------------------------
# Series machinery.


class _Model:
    """mpf coefficient tables and per-step Taylor series of the fields (internal)."""

    def __init__(self, params: Any, dps: int):
        self.dps = dps
        self.order = max(30, int(1.5 * dps))
        self.tol = mpf(10) ** (-(dps + 5))
        self.tiny = mpf(10) ** (-(dps + 3))
        tab = precise_tables(params)
        self.omega = tab.omega
        self.H = tab.H
        self.Q = 2 * tab.H + 1
        self.A, self.W = tab.A, tab.W
        self.bounds = tab.bounds
        self.R = tab.regions
        #: region r -> ((c, sigma, b), ..): inside D_r means sigma (u - c) > 0, b the boundary index
        self.region_bounds = []
        for r in range(self.R):
            bl = []
            if r > 0:
                bl.append((self.bounds[r - 1], -1, r - 1))
            if r < self.R - 1:
                bl.append((self.bounds[r], +1, r))
            self.region_bounds.append(tuple(bl))
        Q = self.Q
        # structure: which entries are constant / vanish (so the recursion skips them)
        self.kinds = []
        for r in range(self.R):
            ka = [[self._kind([self.A[r][q][i][j] for q in range(Q)]) for j in range(2)] for i in range(2)]
            kb = [self._kind([self.W[r][q][i] for q in range(Q)]) for i in range(2)]
            self.kinds.append((ka, kb))
        # Taylor coefficients of cos(j omega s), sin(j omega s), j = 1 .. H
        N = self.order
        self.cos_s, self.sin_s = [None], [None]
        for j in range(1, self.H + 1):
            cs, ss = [], []
            p = mpf(1)
            w = j * self.omega
            for m in range(N + 1):
                if m > 0:
                    p = p * w / m
                cs.append((p, 0, -p, 0)[m % 4])
                ss.append((0, p, 0, -p)[m % 4])
            self.cos_s.append(cs)
            self.sin_s.append(ss)

    @staticmethod
    def _kind(cq: list) -> str:
        if all(c == 0 for c in cq):
            return "zero"
        if all(c == 0 for c in cq[1:]):
            return "const"
        return "harmonic"

    def field(self, r: int, t: mpf, x: Sequence[mpf]) -> tuple[mpf, mpf]:
        beta = _beta(self.omega, t, self.H)
        A, W = self.A[r], self.W[r]
        return tuple(
            mpmath.fsum(beta[q] * (A[q][i][0] * x[0] + A[q][i][1] * x[1] + W[q][i]) for q in range(self.Q))
            for i in range(2)
        )

    def series(self, r: int, t0: mpf, vecs: list, inhomogeneous: list) -> list:
        """Taylor coefficients [[X1_k], [X2_k]] for each initial vector in ``vecs``.

        ``inhomogeneous[v]`` says whether b_r enters (state) or not (tangent columns).
        """
        N = self.order
        cm, sm = [None], [None]  # Taylor coefficients of cos(j w (t0 + s)), sin(j w (t0 + s))
        for j in range(1, self.H + 1):
            C, S = mpmath.cos(j * self.omega * t0), mpmath.sin(j * self.omega * t0)
            cm.append([C * a - S * b for a, b in zip(self.cos_s[j], self.sin_s[j])])
            sm.append([S * a + C * b for a, b in zip(self.cos_s[j], self.sin_s[j])])
        A, W = self.A[r], self.W[r]
        ka, kb = self.kinds[r]

        def seq(coef):
            out = [mpf(0)] * (N + 1)
            for j in range(1, self.H + 1):
                c1, c2 = coef[2 * j - 1], coef[2 * j]
                if c1 == 0 and c2 == 0:
                    continue
                cj, sj = cm[j], sm[j]
                out = [o + c1 * cj[m] + c2 * sj[m] for m, o in enumerate(out)]
            out[0] += coef[0]
            return out

        Q = self.Q
        a = [[None, None], [None, None]]
        for i in range(2):
            for j in range(2):
                if ka[i][j] == "const":
                    a[i][j] = A[0][i][j]
                elif ka[i][j] == "harmonic":
                    a[i][j] = seq([A[q][i][j] for q in range(Q)])
        b = [None, None]
        for i in range(2):
            if kb[i] == "const":
                b[i] = [W[0][i]] + [mpf(0)] * N
            elif kb[i] == "harmonic":
                b[i] = seq([W[q][i] for q in range(Q)])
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
    for b, c in enumerate(model.bounds):
        if u > c:
            return b
        if u == c:
            return b if _heading(model, b, t, x, c) > 0 else b + 1
    return model.R - 1


def _heading(model: _Model, region: int, t: mpf, x: tuple[mpf, mpf], c: mpf) -> int:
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


def _region_after(model: _Model, old: int, t: mpf, x: tuple[mpf, mpf], b: int) -> int:
    """Region after reaching boundary b (between regions b above and b + 1 below) from ``old``."""
    plus, minus = b, b + 1
    side = plus if old == minus else minus
    return side if _heading(model, side, t, x, model.bounds[b]) == (1 if side == plus else -1) else old


def _saltation(model: _Model, old: int, new: int, t: mpf, x: tuple[mpf, mpf]):
    """S = I + (f+ - f-) grad(h)^T / (grad(h) . f-), grad(h) = (1, 0) for h = x1 - c."""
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
            hit = None  # (s, boundary index)
            for c, sigma, bi in model.region_bounds[r]:
                gvals = [sigma * (_horner(U, s) - c) for s in pts]
                for i in range(1, len(pts)):
                    if gvals[i] < 0 <= gvals[i - 1]:
                        cu = list(U)
                        cu[0] = cu[0] - c
                        s_star = _newton_bracket(cu, dU, pts[i - 1], pts[i], increasing=sigma < 0)
                        if hit is None or s_star < hit[0]:
                            hit = (s_star, bi)
                        break
            if hit is None:
                x = (_horner(U, h), _horner(V, h))
                if tangent:
                    Y = _tangent_at(ser, h)
                t = target if last else t + h
                zero_advances = 0
                continue
            s_star, bi = hit
            zero_advances = zero_advances + 1 if s_star == 0 else 0
            if zero_advances > 4:
                raise NumericalFault(f"no progress at a crossing near t={mpmath.nstr(t, 15)} (degenerate grazing)")
            tc = t + s_star
            xc = (model.bounds[bi], _horner(V, s_star))
            if tangent:
                Y = _tangent_at(ser, s_star)
            new = _region_after(model, r, tc, xc, bi)
            if new != r:
                if tangent:
                    Y = _saltation(model, r, new, tc, xc) * Y
                crossings.append(PreciseCrossing(tc, xc, subset_name(r, new), 2 * bi + (new < r)))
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
    params: GearParams | Model,
    x0: Sequence[Any],
    t0: Any,
    times: Iterable[Any],
    *,
    dps: int = 40,
    tangent: bool = False,
    max_step: Any = DEFAULT_MAX_STEP,
) -> PreciseResult:
    """Integrate a one-coordinate model from ``x(t0) = x0`` to each of ``times`` at ``dps`` digits.

    Solves ``x' = A_r(t) x + b_r(t)`` (for the paper's eq. (20)-(22) ``x1' = x2``,
    ``x2' = -2 xi x2 - (1 + k1 cos wt) f(x1) + f_av + f_e w^2 cos(wt + phi)``) by Taylor series
    region by region, locating every boundary crossing (module docstring).

    Parameters
    ----------
    params : a GearParams (the paper's model) or any one-coordinate Model (floats are taken at
        their exact binary value).
    x0 : initial state ``(u, u')``; numbers or decimal strings (``"0.1"`` is exact to ``dps``).
    t0 : initial time.
    times : output times, finite, sorted, each ``>= t0`` (repeats allowed).
    dps : decimal digits (>= 15; the reference uses 30+); ``dps + 10`` are carried internally.
    tangent : also integrate ``Y' = A_r(t) Y``, ``Y(t0) = I``, with the saltation matrix S at
        every crossing (S = I for a continuous field, a shear for contact damping).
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
    params: GearParams | Model, x0: Sequence[Any], n_periods: int, *, theta: Any = 0.0, dps: int = 40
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
