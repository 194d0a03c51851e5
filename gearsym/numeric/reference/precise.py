"""High-precision reference integrator (mpmath, Taylor series) for short horizons.

This is the independent truth that the tests and ``gearsym verify`` compare the fast engine with.
It integrates any model of the class of :mod:`gearsym.model.spec` with n coordinates q (the
paper's eq. (20)-(22) is the one-coordinate case),

    M q'' + C q' + K q + sum_e l_e (d_e c_e l_e . q' + k_e(t) g_e(l_e . q))
        = load + sum_f a_f cos(m_f omega t + p_f),
    k_e(t) = s_0 + sum_m s_m cos(m omega t + psi_m),
    g_e(delta) = delta - b+ (delta > b+),  0 (-b- <= delta <= b+),  delta + b- (delta < -b-),

with ``d_e = 1`` always or only outside the gap (``damping_when = "contact"``), at ``dps``
significant decimal digits (default 40), state ``x = (q_1 .. q_n, q_1' .. q_n')``.  For the
paper's model ``n = 1, M = 1, C = K = 0``, one element with ``l = 1, b+- = 1, c = 2 xi`` always,
``k(t) = 1 + k1 cos wt`` and one forcing ``f_e omega^2 cos(wt + phi)`` plus the load ``f_av``:

    x1' = x2,
    x2' = -2 xi x2 - (1 + k1 cos(omega t)) f(x1) + f_av + f_e omega^2 cos(omega t + phi).

Method
------
Regions.  For n = 1 they are the intervals of u between the sorted boundary values
``b+_e / l_e`` and ``-b-_e / l_e`` of all elements, ``D1`` the top one.  For n > 1 they are the
products of the elements' branches, index ``r = sum_e b_e 3^(E-1-e)`` with ``b_e = 0`` (``+``,
delta_e > b+), 1 (gap), 2 (``-``, delta_e < -b-), named ``D_<p|0|m per element>``.  In every
region each element is on one branch ``g_e = kappa_e (l_e . q - d_e)`` (``kappa = 1, d = b+``
above its gap, ``kappa = 1, d = -b-`` below, ``kappa = 0`` inside) and the field is linear with
coefficients in the span of ``beta = (1, cos wt, sin wt, .., cos Hwt, sin Hwt)``,

    x' = A_r(t) x + b_r(t),   A_r(t) = sum_q beta_q(t) A[r, q],   b_r(t) = sum_q beta_q(t) W[r, q],

    A[r, q] = [[0, I delta_q0],
               [-M^-1 (K delta_q0 + sum_e kappa_e k_e[q] l_e l_e^T),
                -M^-1 (C + sum_e [d_e active] c_e l_e l_e^T) delta_q0]],
    W[r, q] = [0, M^-1 (load delta_q0 + a[q] + sum_e kappa_e d_e k_e[q] l_e)],

where ``k_e[q]``, ``a[q]`` are the coefficients of k_e(t) and of the forcing over ``beta``
(``s cos(m wt + psi) = s cos psi cos mwt - s sin psi sin mwt``); M^-1 is mpmath's inverse at
the working precision (for n = 1 a division by m).  The tables are derived *here* from the
model's own data -- every entry of its :class:`~gearsym.model.spec.Structure` (mass, damping,
stiffness, load, forcing, elements) evaluated at the model's values with mpmath at the working
precision (the entries are lambdified with ``modules="mpmath"``, one function per entry) --
independently of the symbolic layer's regions and of :mod:`gearsym.codegen` (the tests check
that both give the same field as ``codegen.compile_model(..).mp_fields``).
Around ``t0`` the solution is the series ``x(t0 + s) = sum_k X_k s^k`` with

    (k + 1) X_{k+1} = sum_{m=0}^{k} A_m X_{k-m} + b_k,

where ``A_m``, ``b_m`` are the Taylor coefficients of ``A_r(t0 + s)``, ``b_r(t0 + s)`` obtained from
``cos(j omega t0 + j omega s)`` and ``sin(j omega t0 + j omega s)``, j = 1 .. H.  The order is
``N = max(30, 1.5 dps)`` and the step ``h`` is chosen from the last two coefficients so that the
truncation error ``|X_N| h^N`` is below ``10^-(dps+5)`` relative to the state (the series
converges everywhere: the coefficients are entire functions of t).

Crossings of the boundaries are found exactly on the series, for every element's deflection
``delta_e(t0 + s) = l_e . q(t0 + s)`` (a polynomial in s; ``u`` itself for n = 1).  An element
whose ``delta_e`` cannot reach a face of the region within the step (the bound
``sum_{k>=1} |delta_k| h^k`` is below its distance) is skipped.  Otherwise the real roots of
``delta_e'`` in the step are isolated by Descartes' rule of signs with bisection
(Vincent-Collins-Akritas), which makes ``delta_e`` monotone between consecutive critical points;
a sign change of ``delta_e - c`` (c a face of the region) between two of them brackets a
crossing, including a short excursion across a face and back inside one step.  The crossing
time is refined by safeguarded Newton to full precision; the earliest crossing of all elements
ends the step and the integration restarts in the new region from the crossing state, so two
elements crossing inside one step are taken one after the other (at the same instant too: a
state within ``10^-(dps+3)`` of a face counts as on it, and leaves through it at once if the
flow heads out).

The variational equation ``Y' = A_r(t) Y`` (``Y(t0) = I``) is integrated with the same series.
At a crossing ``Y`` is multiplied by the saltation matrix

    S = I + (f+ - f-) grad(h)^T / (grad(h) . f-),      h = l_e . q - c,  grad(h) = (l_e, 0),

with ``f-``, ``f+`` the fields before and after the crossing at the crossing state.  For a
continuous field (the paper's model) ``S = I``; with contact damping the field jumps by
``-+ M^-1 l_e c_e l_e . q'`` in its velocity components and ``S`` is a shear (det S = 1; for
n = 1 ``S = [[1, 0], [-+ c l^2 / m, 1]]``).

Global mpmath precision is never changed: everything runs inside ``mpmath.workdps``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from itertools import product
from numbers import Real
from typing import Any, Callable, Iterable, Sequence

import operator

import mpmath
import sympy as sp
from mpmath import mp, mpf
from mpmath.libmp import from_man_exp, to_fixed

from ...errors import InputError, NumericalFault
from ...labels import BRANCH_LETTERS, CODES_PER_ELEMENT, TRANSITION_OFFSET
from ...model.convert import as_model
from ...model.spec import Model, Structure
from ...params import GearParams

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
#: g_r(x1) = kappa_r (x1 - d_r); the same branches as ``gearsym.symbolic.paper.REGIONS`` (the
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

    ``t`` is the crossing time, ``x`` the state there (2n components; for n = 1 ``(u, u')`` with
    ``u`` exactly the boundary value).  For n = 1: ``subset`` the boundary subset name ``dD_ij``
    (crossed from ``D_i`` into ``D_j``; for the paper ``'dD12'``, ``'dD21'``, ``'dD23'`` or
    ``'dD32'`` of ``gearsym.symbolic.paper.BOUNDARY_SUBSETS``), ``code`` the boundary index b
    (between D_{b+1} above and D_{b+2} below) times 2, plus 1 for an upward crossing (the
    engine's numbering).  For n > 1: ``code = 4 e + offset`` (offset 0 ``+ -> 0``, 1
    ``0 -> +``, 2 ``0 -> -``, 3 ``- -> 0``) and ``subset`` its name ``dB<e+1><p|m><from><to>``
    (the symbolic layer's).  ``element`` is the element whose branch changes (for n = 1 the
    first element with that boundary value).
    """

    t: mpf
    x: tuple
    subset: str
    code: int = -1
    element: int = -1


@dataclass(frozen=True)
class PreciseResult:
    """Result of :func:`precise_flow`.

    ``times``: the requested times (mpf); ``states``: ``x(t)`` at each of them (2n-tuples);
    ``crossings``: every boundary crossing in ``[t0, times[-1]]`` in time order; ``tangent``: the
    fundamental matrix ``Y(t) = dx(t)/dx(t0)`` (2n x 2n ``mpmath.matrix``) at each requested
    time, or ``None`` when not asked for; ``n_steps``: the number of Taylor steps taken.
    """

    times: list
    states: list
    crossings: list
    tangent: list | None
    n_steps: int = 0


@dataclass(frozen=True)
class PreciseTables:
    """The reference's coefficient tables of one model at the current mpmath precision.

    ``A[r][q]`` (2n x 2n nested lists) and ``W[r][q]`` (2n lists) over ``beta`` (module
    docstring), for region index r = 0 .. R-1 and q = 0 .. 2H; ``branches[r]`` the per-element
    ``(kappa, d)`` of region r; ``omega``; ``H``; ``directions`` the l_e (tuples of n mpf) and
    ``gaps`` the ``(b+, b-)`` of every element; ``bounds`` (n = 1 only, else empty) the R-1
    boundary values of u from the top; ``names`` the region names (``D1 ..`` for n = 1,
    ``D_<p|0|m per element>`` for n > 1).
    """

    A: list
    W: list
    bounds: list
    branches: list
    omega: mpf
    H: int
    directions: tuple = ()
    gaps: tuple = ()
    names: tuple = ()

    @property
    def regions(self) -> int:
        """R, the number of regions."""
        return len(self.A)

    @property
    def dimension(self) -> int:
        """2n, the state dimension."""
        return len(self.W[0][0])


# ---------------------------------------------------------------------------------------------
# Coefficients, from the model's own data.


@dataclass(frozen=True)
class _Entries:
    """mpmath functions of the parameters for every entry of a structure (n x n matrices as
    nested tuples of functions, vectors as tuples)."""

    mass: tuple
    damping: tuple
    stiffness: tuple
    load: tuple
    forcing: tuple
    elements: tuple


@lru_cache(maxsize=32)
def _entries(structure: Structure) -> _Entries:
    """Lambdify (mpmath) every entry the reference reads; args: the parameters in model order."""
    args = structure.symbols

    def lam(e) -> Callable:
        return sp.lambdify(args, sp.sympify(e), modules="mpmath")

    def mat(m) -> tuple:
        return tuple(tuple(lam(e) for e in row) for row in m)

    forcing = tuple((f.order, tuple(lam(a) for a in f.amplitude), lam(f.phase)) for f in structure.forcing)
    elements = tuple(
        (tuple(lam(d) for d in e.direction), lam(e.gap_drive), lam(e.gap_back), lam(e.stiffness_mean),
         tuple((h.order, lam(h.amplitude), lam(h.phase)) for h in e.stiffness),
         lam(e.damping), e.damping_when)
        for e in structure.elements
    )
    return _Entries(mat(structure.mass), mat(structure.damping), mat(structure.stiffness),
                    tuple(lam(v) for v in structure.load), forcing, elements)


def _harmonic_coefficients(mean: mpf, terms: Iterable[tuple[int, mpf, mpf]], H: int) -> list:
    """Coefficients over beta of ``mean + sum a cos(m w t + p)``: cos -> a cos p, sin -> -a sin p."""
    c = [mpf(mean)] + [mpf(0)] * (2 * H)
    for m, a, p in terms:
        c[2 * m - 1] += a * mpmath.cos(p)
        c[2 * m] -= a * mpmath.sin(p)
    return c


_LABEL = "".join(BRANCH_LETTERS)  # p (drive contact), 0 (gap), m (back side)


def precise_tables(params: Any) -> PreciseTables:
    """The linear-harmonic split of every region, derived from the model's data (module docstring).

    Entries are evaluated at the model's values (floats taken at their exact binary value) at the
    current mpmath precision.  Regions: for n = 1 the intervals of u between the distinct sorted
    boundary values ``b+_e / l_e`` and ``-b-_e / l_e`` of all elements, from the top; for n > 1
    the 3^E products of the elements' branches, ``r = sum_e b_e 3^(E-1-e)``.

    >>> from gearsym.model import gear_model
    >>> tab = precise_tables(gear_model(k=[0.06, 0.03], backlash_back=0.6, damping="contact"))
    >>> tab.regions, tab.H, [float(b) for b in tab.bounds]
    (3, 2, [1.0, -0.6])
    >>> [float(tab.A[r][0][1][1]) for r in range(3)]   # -2 xi in contact, 0 in the gap
    [-0.048, 0.0, -0.048]
    """
    model = as_model(params)
    s = model.structure
    n = s.n
    ent = _entries(s)
    p = [mpf(v) for v in model.values]
    H = s.harmonics
    Q = 2 * H + 1
    zero = mpf(0)

    def ev(m) -> list:
        return [[mpf(f(*p)) for f in row] for row in m]

    Mm, C, K = ev(ent.mass), ev(ent.damping), ev(ent.stiffness)
    if n == 1:
        m = Mm[0][0]
        if m == 0:
            raise InputError(f"model {s.name!r}: the mass is zero")

        def solve(v: list) -> list:  # M^-1 v
            return [v[0] / m]
    else:
        Minv = mpmath.inverse(mpmath.matrix(Mm))

        def solve(v: list) -> list:
            return [mpmath.fsum(Minv[i, j] * v[j] for j in range(n)) for i in range(n)]
    force = [_harmonic_coefficients(mpf(ent.load[i](*p)),
                                    [(o, mpf(a[i](*p)), mpf(ph(*p))) for o, a, ph in ent.forcing], H)
             for i in range(n)]
    elems = []
    for dirf, bpf, bmf, s0f, harm, cf, when in ent.elements:
        le, bp, bm = tuple(mpf(d(*p)) for d in dirf), mpf(bpf(*p)), mpf(bmf(*p))
        kq = _harmonic_coefficients(mpf(s0f(*p)), [(o, mpf(a(*p)), mpf(ph(*p))) for o, a, ph in harm], H)
        elems.append((le, bp, bm, kq, mpf(cf(*p)), when))

    def assemble(br: tuple) -> tuple[list, list]:
        """A_r, W_r of the region where element e is on branch br[e] = (kappa, d)."""
        k_lin = [[[K[i][j] if q == 0 else zero for j in range(n)] for i in range(n)] for q in range(Q)]
        c_lin = [list(row) for row in C]
        w = [[force[i][q] for i in range(n)] for q in range(Q)]
        for (le, bp, bm, kq, c, when), (kappa, d) in zip(elems, br):
            if kappa:
                for q in range(Q):
                    for i in range(n):
                        for j in range(n):
                            k_lin[q][i][j] += le[i] * le[j] * kq[q]
                        w[q][i] += le[i] * d * kq[q]
            if when == "always" or kappa:
                for i in range(n):
                    for j in range(n):
                        c_lin[i][j] += c * le[i] * le[j]
        # columns of M^-1 K_q and M^-1 C
        mk = [[solve([k_lin[q][i][j] for i in range(n)]) for j in range(n)] for q in range(Q)]
        mc = [solve([c_lin[i][j] for i in range(n)]) for j in range(n)]
        one = mpf(1)
        A_r = []
        for q in range(Q):
            top = [[zero] * n + [(one if (i == j and q == 0) else zero) for j in range(n)] for i in range(n)]
            low = [[-mk[q][j][i] for j in range(n)] + [(-mc[j][i] if q == 0 else zero) for j in range(n)]
                   for i in range(n)]
            A_r.append(top + low)
        W_r = [[zero] * n + solve(w[q]) for q in range(Q)]
        return A_r, W_r

    A, W, branches, names = [], [], [], []
    if n == 1:
        cand = []
        for le, bp, bm, *_ in elems:
            cand += [bp / le[0], -bm / le[0]]
        bounds = sorted(set(cand), reverse=True)
        # one interior point per region: above the top, between neighbours, below the bottom
        probes = [bounds[0] + 1] + [(a + b) / 2 for a, b in zip(bounds, bounds[1:])] + [bounds[-1] - 1]
        for u in probes:
            br = []
            for le, bp, bm, *_ in elems:
                delta = le[0] * u
                br.append((1, bp) if delta > bp else ((1, -bm) if delta < -bm else (0, zero)))
            branches.append(tuple(br))
        names = [f"D{r + 1}" for r in range(len(probes))]
    else:
        bounds = []
        for labs in product(range(3), repeat=len(elems)):
            branches.append(tuple(((1, bp), (0, zero), (1, -bm))[b] for b, (le, bp, bm, *_) in zip(labs, elems)))
            names.append("D_" + "".join(_LABEL[b] for b in labs))
    for br in branches:
        A_r, W_r = assemble(br)
        A.append(A_r)
        W.append(W_r)
    return PreciseTables(A, W, bounds, branches, mpf(model.omega), H,
                         tuple(e[0] for e in elems), tuple((e[1], e[2]) for e in elems), tuple(names))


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


def _affine(beta: list, A: list, W: list, x: Sequence[mpf], i: int) -> list:
    """The terms beta_q (A[q][i] . x + W[q][i]) of component i of the field, q = 0 .. Q-1."""
    out = []
    for q in range(len(beta)):
        row = A[q][i]
        acc = row[0] * x[0]
        for j in range(1, len(x)):
            acc += row[j] * x[j]
        out.append(beta[q] * (acc + W[q][i]))
    return out


def precise_field(params: Any, region: int, t: Any, x: Sequence[Any], *, dps: int = 40) -> tuple:
    """The field F^(r)(t, x) = A_r(t) x + b_r(t) of the reference integrator (eq. (22)), in mpf.

    ``region`` is the index 0 .. R-1 (n = 1: D1 the top region, for the paper D1, D2, D3; n > 1:
    ``sum_e b_e 3^(E-1-e)``), ``x`` the 2n-state; returns 2n mpf.  The tests compare it with
    ``codegen.compile_model(..).mp_fields``.

    >>> from gearsym import GearParams
    >>> [round(float(v), 12) for v in precise_field(GearParams(f_e=0.0, f_av=0.1), 1, 0, (0, 2))]
    [2.0, 0.004]
    """
    _check_params(params)
    dps = _check_dps(dps)
    with mp.workdps(dps + GUARD_DIGITS):
        tab = precise_tables(params)
        _check_region(region, tab.names)
        tt = _to_mpf("t", t)
        xx = _check_state("x", x, tab.dimension // 2)
        beta = _beta(tab.omega, tt, tab.H)
        A, W = tab.A[region], tab.W[region]
        out = []
        for i in range(len(xx)):
            acc = mpf(0)
            for term in _affine(beta, A, W, xx, i):
                acc += term
            out.append(acc)
        return tuple(+v for v in out)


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


def _check_state(name: str, x: Any, n: int = 1) -> tuple:
    what = "a pair (u, u')" if n == 1 else f"2n = {2 * n} numbers (q_1 .. q_{n}, q_1' .. q_{n}')"
    try:
        items = list(x)
    except TypeError:
        raise InputError(f"{name}={x!r} must be {what}") from None
    if len(items) != 2 * n:
        raise InputError(f"{name}={x!r} must be {what}, got {len(items)} components")
    return tuple(_to_mpf(f"{name}[{i}]", v) for i, v in enumerate(items))


def _check_dps(dps: Any) -> int:
    if isinstance(dps, bool) or not isinstance(dps, int) or not (15 <= dps <= 1000):
        raise InputError(f"dps={dps!r} must be an integer in [15, 1000]")
    return dps


def _check_region(region: Any, names: Sequence[str]) -> None:
    n_regions = len(names)
    if isinstance(region, bool) or not isinstance(region, int) or not 0 <= region < n_regions:
        shown = ", ".join(names) if n_regions <= 9 else f"{names[0]} .. {names[-1]}"
        raise InputError(f"region={region!r} must be an integer 0..{n_regions - 1} ({shown})")


def _check_params(params: Any) -> None:
    if not isinstance(params, (GearParams, Model)):
        raise InputError(f"params={params!r} is not a GearParams or a Model")


# ---------------------------------------------------------------------------------------------
# Series machinery.


class _Face:
    """A face of a region: inside means ``sigma (delta(x) - c) > 0``, ``delta = a . q``.

    ``unit`` is the coordinate index when ``a`` is a unit vector (delta is that coordinate;
    n = 1: u), else -1; ``key`` groups the faces of one deflection (the element for n > 1, all
    faces for n = 1, where delta = u); crossing it from its region leads to ``target`` with
    ``code``, ``subset``, ``element``.
    """

    __slots__ = ("a", "c", "sigma", "target", "code", "subset", "element", "unit", "key")

    def __init__(self, a, c, sigma, target, code, subset, element, key):
        self.a, self.c, self.sigma, self.target = tuple(a), c, sigma, target
        self.code, self.subset, self.element, self.key = code, subset, element, key
        nz = [i for i, v in enumerate(self.a) if v != 0]
        self.unit = nz[0] if len(nz) == 1 and self.a[nz[0]] == 1 else -1

    def delta(self, vec: Sequence) -> Any:
        """a . q of a state (or of a list of coefficient sequences: then coefficient-wise)."""
        if self.unit >= 0:
            return vec[self.unit]
        if isinstance(vec[0], list):
            return [mpmath.fdot([(a, X[k]) for a, X in zip(self.a, vec) if a != 0])
                    for k in range(len(vec[0]))]
        return mpmath.fdot([(a, v) for a, v in zip(self.a, vec) if a != 0])


class _Model:
    """mpf coefficient tables and per-step Taylor series of the fields (internal)."""

    def __init__(self, params: Any, dps: int, max_step: Any = DEFAULT_MAX_STEP):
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
        self.d = d = tab.dimension
        self.n = n = d // 2
        self.directions, self.gaps = tab.directions, tab.gaps
        #: region r -> its faces (_Face)
        self.region_bounds = []
        if n == 1:
            owner = {}
            for e, (le, (bp, bm)) in enumerate(zip(tab.directions, tab.gaps)):
                owner.setdefault(bp / le[0], e)
                owner.setdefault(-bm / le[0], e)
            one = (mpf(1),)
            for r in range(self.R):
                bl = []
                if r > 0:
                    c = self.bounds[r - 1]
                    bl.append(_Face(one, c, -1, r - 1, 2 * (r - 1) + 1, subset_name(r, r - 1), owner[c], 0))
                if r < self.R - 1:
                    c = self.bounds[r]
                    bl.append(_Face(one, c, +1, r + 1, 2 * r, subset_name(r, r + 1), owner[c], 0))
                self.region_bounds.append(tuple(bl))
        else:
            E = len(tab.directions)
            self.place = [3 ** (E - 1 - e) for e in range(E)]
            for r in range(self.R):
                bl = []
                for e, (le, (bp, bm)) in enumerate(zip(tab.directions, tab.gaps)):
                    b, w = (r // self.place[e]) % 3, self.place[e]
                    # the upper face (towards branch b - 1) and the lower one (towards b + 1)
                    for nb, sigma in ((b - 1, -1), (b + 1, +1)):
                        if not 0 <= nb <= 2:
                            continue
                        side = "p" if 0 in (b, nb) else "m"
                        c = bp if side == "p" else -bm
                        code = CODES_PER_ELEMENT * e + TRANSITION_OFFSET[(b, nb)]
                        name = f"dB{e + 1}{side}{_LABEL[b]}{_LABEL[nb]}"
                        bl.append(_Face(le, c, sigma, r + (nb - b) * w, code, name, e, e))
                self.region_bounds.append(tuple(bl))
        Q = self.Q
        #: fixed-point scale of the series: a coefficient c is the integer floor(c 2^fix); the
        #: bits beyond the working precision cover the growth h^k <= max_step^N of an absolute
        #: coefficient error in the evaluation at s = h
        growth = int(mpmath.ceil(self.order * mpmath.log(max(mpf(1), mpf(max_step)), 2)))
        self.fix = mp.prec + 32 + growth
        fx = self.to_fix
        # structure: which entries are constant / vanish (so the recursion skips them); per
        # region and component i, the terms (j, harmonic?, coefficient(s)) of row i of A in j
        # order, and b_i's kind with its coefficients
        self.rows, self.inh = [], []
        for r in range(self.R):
            rows, inh = [], []
            for i in range(d):
                terms = []
                for j in range(d):
                    cq = [self.A[r][q][i][j] for q in range(Q)]
                    kind = self._kind(cq)
                    if kind == "const":
                        terms.append((j, False, fx(cq[0])))
                    elif kind == "harmonic":
                        terms.append((j, True, [fx(c) for c in cq]))
                rows.append(terms)
                wq = [self.W[r][q][i] for q in range(Q)]
                inh.append((self._kind(wq), [fx(c) for c in wq]))
            self.rows.append(rows)
            self.inh.append(inh)
        # Taylor coefficients of cos(j omega s), sin(j omega s), j = 1 .. H (fixed point)
        N = self.order
        self.cos_s, self.sin_s = [None], [None]
        for j in range(1, self.H + 1):
            cs, ss = [], []
            p = mpf(1)
            w = j * self.omega
            for m in range(N + 1):
                if m > 0:
                    p = p * w / m
                cs.append(fx((p, 0, -p, 0)[m % 4]))
                ss.append(fx((0, p, 0, -p)[m % 4]))
            self.cos_s.append(cs)
            self.sin_s.append(ss)

    def to_fix(self, v: Any) -> int:
        """The fixed-point integer round(v 2^fix) of an mpf (or number)."""
        return to_fixed(mpf(v)._mpf_, self.fix)

    def to_mpf(self, c: int) -> mpf:
        """The mpf of a fixed-point integer (rounded to the working precision)."""
        return mp.make_mpf(from_man_exp(c, -self.fix, mp.prec, "n"))

    def evaluate(self, coefs: list, s: mpf) -> mpf:
        """sum_k c_k s^k of fixed-point coefficients (Horner in fixed point), as an mpf."""
        sf, P = self.to_fix(s), self.fix
        acc = 0
        for ck in reversed(coefs):
            acc = ((acc * sf) >> P) + ck
        return self.to_mpf(acc)

    def delta_coefficients(self, face: "_Face", X: list) -> list:
        """The Taylor coefficients (mpf) of delta = a . q from a series X (fixed point)."""
        if face.unit >= 0:
            return [self.to_mpf(c) for c in X[face.unit]]
        P = self.fix
        af = [(self.to_fix(a), X[j]) for j, a in enumerate(face.a) if a != 0]
        return [self.to_mpf(sum(a * Xj[k] for a, Xj in af) >> P) for k in range(len(X[0]))]

    @staticmethod
    def _kind(cq: list) -> str:
        if all(c == 0 for c in cq):
            return "zero"
        if all(c == 0 for c in cq[1:]):
            return "const"
        return "harmonic"

    def name(self, r: int) -> str:
        """The name of region r."""
        if self.n == 1:
            return f"D{r + 1}"
        return "D_" + "".join(_LABEL[(r // w) % 3] for w in self.place)

    def field(self, r: int, t: mpf, x: Sequence[mpf]) -> tuple:
        beta = _beta(self.omega, t, self.H)
        A, W = self.A[r], self.W[r]
        return tuple(mpmath.fsum(_affine(beta, A, W, x, i)) for i in range(self.d))

    def series(self, r: int, t0: mpf, vecs: list, inhomogeneous: list) -> list:
        """Taylor coefficients [[X1_k], .., [X2n_k]] (fixed-point integers, :meth:`to_fix`) for
        each initial vector in ``vecs``, k = 0 .. N.

        ``inhomogeneous[v]`` says whether b_r enters (state) or not (tangent columns).  The
        recursion runs in fixed point with ``fix = prec + 32 + N log2(max_step)`` bits: an
        absolute error ~N 2^-fix per coefficient, which stays below 2^-(prec+32) N in
        ``sum_k X_k s^k`` for ``s <= max_step`` (integer arithmetic is ~10x faster than mpf's).
        """
        N = self.order
        d = self.d
        P = self.fix
        cm, sm = [None], [None]  # Taylor coefficients of cos(j w (t0 + s)), sin(j w (t0 + s))
        for j in range(1, self.H + 1):
            C = self.to_fix(mpmath.cos(j * self.omega * t0))
            S = self.to_fix(mpmath.sin(j * self.omega * t0))
            cm.append([(C * a - S * b) >> P for a, b in zip(self.cos_s[j], self.sin_s[j])])
            sm.append([(S * a + C * b) >> P for a, b in zip(self.cos_s[j], self.sin_s[j])])

        def seq(coef):
            out = [0] * (N + 1)
            for j in range(1, self.H + 1):
                c1, c2 = coef[2 * j - 1], coef[2 * j]
                if c1 == 0 and c2 == 0:
                    continue
                cj, sj = cm[j], sm[j]
                out = [o + ((c1 * cj[m] + c2 * sj[m]) >> P) for m, o in enumerate(out)]
            out[0] += coef[0]
            return out

        rows = [[(j, harm, seq(a) if harm else a) for j, harm, a in terms] for terms in self.rows[r]]
        b = []
        for kind, wq in self.inh[r]:
            b.append(None if kind == "zero" else ([wq[0]] + [0] * N if kind == "const" else seq(wq)))
        mul = operator.mul
        result = []
        for vec, inh in zip(vecs, inhomogeneous):
            X = [[self.to_fix(v)] for v in vec]
            bb = b if inh else [None] * d
            for k in range(N):
                new = []
                for i in range(d):
                    acc = 0
                    for j, harmonic, a in rows[i]:
                        if harmonic:
                            acc += sum(map(mul, a[: k + 1], X[j][k::-1]))
                        else:
                            acc += a * X[j][k]
                    acc >>= P
                    if bb[i] is not None:
                        acc += bb[i][k]
                    new.append(acc // (k + 1))
                for i in range(d):
                    X[i].append(new[i])
            result.append(X)
        return result

    def step_size(self, series: list, cap: mpf) -> mpf:
        """h with |X_k| h^k <= tol * scale for the last two orders k = N-1, N of every series."""
        N = self.order
        h = cap
        for X in series:
            scale = 1 + self.to_mpf(max(abs(Xi[0]) for Xi in X))
            for k in (N - 1, N):
                ck = self.to_mpf(max(abs(Xi[k]) for Xi in X))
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


def _sign_variations(c: Sequence) -> int:
    signs = [1 if v > 0 else -1 for v in c if v != 0]
    return sum(1 for p, q in zip(signs, signs[1:]) if p != q)


def _descartes01(p: list) -> int:
    """Upper bound (exact when 0 or 1) on the number of roots of p in (0, 1)."""
    return _sign_variations(_taylor_shift1(list(reversed(p))))


def _isolate(p: list, a: mpf, b: mpf, depth: int, max_depth: int, out: list) -> None:
    """Intervals (a', b') each holding exactly one root of p((s - a)/(b - a)), or tiny intervals.

    ``p`` has integer coefficients: the halving ``2^deg p(z / 2)`` and the shifts are exact.
    """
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
    deg = len(p) - 1
    left = [c << (deg - k) for k, c in enumerate(p)]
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
    p, hk = [], mpf(1)
    for ck in c:
        p.append(ck * hk)
        hk *= h
    # integer coefficients carrying prec + 16 bits of the largest one (Descartes' rule is then
    # applied exactly)
    top = max(abs(v) for v in p)
    bits = mp.prec + 16 - int(mpmath.floor(mpmath.log(top, 2)))
    p = [to_fixed(v._mpf_, bits) for v in p]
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


def _initial_region(model: _Model, t: mpf, x: tuple) -> int:
    """The region of x; on a face, the one the flow heads into (:func:`_heading`)."""
    if model.n == 1:
        u = x[0]
        for b, c in enumerate(model.bounds):
            if u > c:
                return b
            if u == c:
                face = model.region_bounds[b][-1]  # region b's lower face, u = c
                return b if _heading(model, b, t, x, face) > 0 else b + 1
        return model.R - 1
    n = model.n
    q = x[:n]
    labels = []
    for le, (bp, bm) in zip(model.directions, model.gaps):
        delta = mpmath.fdot(le, q)
        labels.append(0 if delta > bp else (2 if delta < -bm else 1))
    # an element on a face: the branch the flow heads into, judged in the region on its upper side
    for e, (le, (bp, bm)) in enumerate(zip(model.directions, model.gaps)):
        delta = mpmath.fdot(le, q)
        for c, up in ((bp, 0), (-bm, 1)):
            if delta == c:
                labels[e] = up
                r_up = sum(b * w for b, w in zip(labels, model.place))
                face = next(f for f in model.region_bounds[r_up] if f.element == e and f.sigma > 0)
                labels[e] = up if _heading(model, r_up, t, x, face) > 0 else up + 1
    return sum(b * w for b, w in zip(labels, model.place))


def _heading(model: _Model, region: int, t: mpf, x: tuple, face: _Face) -> int:
    """Sign of delta(t + s) - c for small s > 0 at a point of a face: sign of delta', else of
    delta'', else of the first nonzero Taylor coefficient of delta (from the series in
    ``region``); +1 if all vanish."""
    n = model.n
    d1 = face.delta(x[n:])
    scale = 1 + abs(d1)
    if abs(d1) > model.tiny * scale:
        return 1 if d1 > 0 else -1
    a = face.delta(model.field(region, t, x)[n:])
    if abs(a) > model.tiny:
        return 1 if a > 0 else -1
    X = model.series(region, t, [x], [True])[0]
    for ck in model.delta_coefficients(face, X)[1:]:
        if abs(ck) > model.tiny:
            return 1 if ck > 0 else -1
    return 1


def _region_after(model: _Model, old: int, t: mpf, x: tuple, face: _Face) -> int:
    """Region after reaching ``face`` of region ``old``: its target if the flow heads in there."""
    side = face.target
    return side if _heading(model, side, t, x, face) == -face.sigma else old


def _saltation(model: _Model, old: int, new: int, t: mpf, x: tuple, face: _Face):
    """S = I + (f+ - f-) grad(h)^T / (grad(h) . f-), grad(h) = (l_e, 0) for h = l_e . q - c."""
    n, d = model.n, model.d
    fm = model.field(old, t, x)
    fp = model.field(new, t, x)
    grad = tuple(face.a) + (mpf(0),) * n
    denom = face.delta(fm[:n])
    diff = tuple(a - b for a, b in zip(fp, fm))
    S = mpmath.eye(d)
    if max(abs(v) for v in diff) <= model.tiny * (1 + max(abs(v) for v in fm[n:])):
        return S  # continuous field: the correction vanishes (also at a grazing point)
    if abs(denom) <= model.tiny:
        raise NumericalFault(f"grazing crossing at t={mpmath.nstr(t, 15)}: saltation matrix is unbounded")
    for i in range(d):
        for j in range(n):
            S[i, j] += diff[i] * grad[j] / denom
    return S


def _first_crossing(model: _Model, r: int, X: list, h: mpf, max_depth: int):
    """The earliest crossing (s, face) in [0, h] of a face of region r by the series X, or None."""
    n = model.n
    tiny = model.tiny
    hit = None
    faces = model.region_bounds[r]
    for key in dict.fromkeys(f.key for f in faces):
        group = [f for f in faces if f.key == key]
        D = model.delta_coefficients(group[0], X)
        reach = _horner([abs(c) for c in D[1:]], h) * h
        if all(f.sigma * (D[0] - f.c) > reach for f in group):
            continue  # delta cannot reach a face of this deflection within the step
        dD = _deriv(D)
        # critical points of the polynomial delta in (0, h): delta is monotone between them
        pts = [mpf(0)] + [s for s in _real_roots(dD, h, max_depth) if 0 < s < h] + [h]
        for f in group:
            gvals = [f.sigma * (_horner(D, s) - f.c) for s in pts]
            clamped = gvals[0] < 0 and -gvals[0] <= tiny * (1 + abs(f.c))
            if clamped:
                gvals[0] = mpf(0)  # on the face (a crossing just taken by another element)
            for i in range(1, len(pts)):
                if gvals[i] < 0 <= gvals[i - 1]:
                    if i == 1 and clamped:
                        s_star = pts[0]
                    else:
                        cu = list(D)
                        cu[0] = cu[0] - f.c
                        s_star = _newton_bracket(cu, dD, pts[i - 1], pts[i], increasing=f.sigma < 0)
                    if hit is None or s_star < hit[0]:
                        hit = (s_star, f)
                    break
    return hit


def _integrate(params, x0, t0, times, dps, tangent, max_step):
    model = _Model(params, dps, max_step)
    d = model.d
    if len(x0) != d:
        raise InputError(f"x0 has {len(x0)} components; the model's state has 2n = {d}")
    t = t0
    x = x0
    r = _initial_region(model, t, x)
    Y = mpmath.eye(d) if tangent else None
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
                vecs += [tuple(Y[i, col] for i in range(d)) for col in range(d)]
                inh += [False] * d
            ser = model.series(r, t, vecs, inh)
            h = model.step_size(ser, max_step)
            last = h >= remaining
            if last:
                h = remaining
            n_steps += 1
            hit = _first_crossing(model, r, ser[0], h, max_depth)
            if hit is None:
                x = tuple(model.evaluate(Xi, h) for Xi in ser[0])
                if tangent:
                    Y = _tangent_at(model, ser, h)
                t = target if last else t + h
                zero_advances = 0
                continue
            s_star, face = hit
            zero_advances = zero_advances + 1 if s_star == 0 else 0
            if zero_advances > 4:
                raise NumericalFault(f"no progress at a crossing near t={mpmath.nstr(t, 15)} (degenerate grazing)")
            tc = t + s_star
            xc = [model.evaluate(Xi, s_star) for Xi in ser[0]]
            if face.unit >= 0:
                xc[face.unit] = face.c  # exactly on the face
            xc = tuple(xc)
            if tangent:
                Y = _tangent_at(model, ser, s_star)
            new = _region_after(model, r, tc, xc, face)
            if new != r:
                if tangent:
                    Y = _saltation(model, r, new, tc, xc, face) * Y
                crossings.append(PreciseCrossing(tc, xc, face.subset, face.code, face.element))
                r = new
            t, x = tc, xc
        states.append(tuple(+v for v in x))
        if tangent:
            tangents.append(Y.copy())
    return states, crossings, (tangents if tangent else None), n_steps


def _tangent_at(model: _Model, ser: list, s: mpf):
    d = len(ser) - 1
    Y = mpmath.matrix(d, d)
    for col in range(d):
        Xc = ser[1 + col]
        for i in range(d):
            Y[i, col] = model.evaluate(Xc[i], s)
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
    """Integrate a model (any n) from ``x(t0) = x0`` to each of ``times`` at ``dps`` digits.

    Solves ``x' = A_r(t) x + b_r(t)`` (for the paper's eq. (20)-(22) ``x1' = x2``,
    ``x2' = -2 xi x2 - (1 + k1 cos wt) f(x1) + f_av + f_e w^2 cos(wt + phi)``) by Taylor series
    region by region, locating every boundary crossing (module docstring).

    Parameters
    ----------
    params : a GearParams (the paper's model) or any Model, n coordinates (floats are taken at
        their exact binary value).
    x0 : initial state, 2n numbers ``(q_1 .. q_n, q_1' .. q_n')`` (``(u, u')`` for n = 1); numbers
        or decimal strings (``"0.1"`` is exact to ``dps``).
    t0 : initial time.
    times : output times, finite, sorted, each ``>= t0`` (repeats allowed).
    dps : decimal digits (>= 15; the reference uses 30+); ``dps + 10`` are carried internally.
    tangent : also integrate ``Y' = A_r(t) Y``, ``Y(t0) = I``, with the saltation matrix S at
        every crossing (S = I for a continuous field, a shear for contact damping); Y is
        2n x 2n.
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
        x0m = _check_state("x0", x0, as_model(params).structure.n)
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
