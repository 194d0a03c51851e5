"""The piecewise-smooth gear-pair model as SymPy objects and tables.

State ``x = (x1, x2) = (u, u')``, dimensionless time ``t``.  In region ``D_r`` the field is

    F^(r)(t, x) = ( x2,  -2 xi x2 - k(t) g_r(x1) + q(t) ),
    k(t) = 1 + k1 cos(omega t),   q(t) = f_av + f_e omega^2 cos(omega t + phi),

with ``g_1 = x1 - 1`` (D1, u > 1), ``g_2 = 0`` (D2, |u| < 1), ``g_3 = x1 + 1`` (D3, u < -1):
the branches of the dead zone f(u) of eq. (8).  Every field is linear in the state,
``F^(r) = A_r(t) x + b_r(t)``; the numeric propagator engine is built on that split.

Regions, boundaries, boundary subsets and basic mappings are data (tables the numeric driver
iterates over), not branches in code.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

# ---------------------------------------------------------------------------------------------
# Symbols.  Real symbols so that simplification does not carry complex branches.
t = sp.Symbol("t", real=True)
x1, x2 = sp.symbols("x1 x2", real=True)
xi = sp.Symbol("xi", nonnegative=True)
k1 = sp.Symbol("k1", nonnegative=True)
omega = sp.Symbol("omega", positive=True)
f_e = sp.Symbol("f_e", real=True)
f_av = sp.Symbol("f_av", real=True)
phi = sp.Symbol("phi", real=True)

STATE = sp.Matrix([x1, x2])
#: Parameter symbols in the fixed order used by code generation.
PARAMS = (xi, k1, omega, f_e, f_av, phi)

#: Mesh stiffness k(t) (eq. (6) made dimensionless) and the right-hand side q(t) of eq. (7).
stiffness = 1 + k1 * sp.cos(omega * t)
forcing = f_av + f_e * omega**2 * sp.cos(omega * t + phi)


def dead_zone(u: sp.Expr) -> sp.Piecewise:
    """The backlash function f(u) of eq. (8): u-1 for u>=1, 0 for |u|<=1, u+1 for u<=-1.

    >>> dead_zone(sp.Integer(3))
    2
    """
    return sp.Piecewise((u - 1, u >= 1), (u + 1, u <= -1), (0, True))


@dataclass(frozen=True)
class Region:
    """One smooth region D_r of the phase space (eq. (9)).

    ``branch`` is the dead-zone branch g_r(x1) used in this region; ``lower``/``upper`` bound u.
    """

    name: str
    index: int
    lower: float
    upper: float
    branch: sp.Expr

    @property
    def field(self) -> sp.Matrix:
        """F^(r)(t, x) of eq. (22), derived from the branch (not typed)."""
        return sp.Matrix([x2, -2 * xi * x2 - stiffness * self.branch + forcing])

    @property
    def jacobian(self) -> sp.Matrix:
        """A_r(t) = dF^(r)/dx."""
        return self.field.jacobian(STATE)

    @property
    def inhomogeneity(self) -> sp.Matrix:
        """b_r(t) = F^(r) - A_r x  (independent of the state)."""
        return sp.simplify(self.field - self.jacobian * STATE)


#: D1 = {u > 1} (meshing), D2 = {|u| < 1} (separated, free flight), D3 = {u < -1} (back side).
REGIONS: tuple[Region, ...] = (
    Region("D1", 1, 1.0, float("inf"), x1 - 1),
    Region("D2", 2, -1.0, 1.0, sp.Integer(0)),
    Region("D3", 3, float("-inf"), -1.0, x1 + 1),
)
REGION_BY_NAME = {r.name: r for r in REGIONS}


@dataclass(frozen=True)
class Boundary:
    """A switching boundary h(x) = 0 (eq. (10)); ``h > 0`` on the side of region ``plus``."""

    name: str
    h: sp.Expr
    plus: str
    minus: str

    @property
    def gradient(self) -> sp.Matrix:
        """The row vector dh/dx."""
        return sp.Matrix([self.h]).jacobian(STATE)


#: D12 = {u = 1} separates D1 (h>0) from D2; D23 = {u = -1} separates D2 (h>0) from D3.
BOUNDARIES: tuple[Boundary, ...] = (
    Boundary("D12", x1 - 1, plus="D1", minus="D2"),
    Boundary("D23", x1 + 1, plus="D2", minus="D3"),
)
BOUNDARY_BY_NAME = {b.name: b for b in BOUNDARIES}


@dataclass(frozen=True)
class BoundarySubset:
    """A boundary subset of eq. (11): the points of a boundary crossed from ``source`` to ``target``.

    ``sign_v`` is the sign of u' on it; ``code`` is the integer the numeric engine records.
    """

    name: str
    boundary: str
    u: int
    sign_v: int
    source: str
    target: str
    code: int


#: eq. (11).  dD_ij is crossed from D_i into D_j.
BOUNDARY_SUBSETS: tuple[BoundarySubset, ...] = (
    BoundarySubset("dD12", "D12", +1, -1, "D1", "D2", 0),
    BoundarySubset("dD21", "D12", +1, +1, "D2", "D1", 1),
    BoundarySubset("dD23", "D23", -1, -1, "D2", "D3", 2),
    BoundarySubset("dD32", "D23", -1, +1, "D3", "D2", 3),
)
SUBSET_BY_NAME = {s.name: s for s in BOUNDARY_SUBSETS}
SUBSET_BY_CODE = {s.code: s for s in BOUNDARY_SUBSETS}


@dataclass(frozen=True)
class BasicMapping:
    """A basic mapping P_i (eq. (12)): from a departure subset, through one region, to an arrival.

    ``paper_departure``/``paper_arrival`` record what the paper printed where it differs.
    """

    name: str
    departure: str
    arrival: str
    region: str
    paper_departure: str | None = None
    paper_arrival: str | None = None


#: The six basic mappings.  Each flows in the region its departure subset leads into
#: (``region_after``).  P2 is corrected: the paper prints P2: dD21 -> dD23, impossible since a
#: flow leaving dD21 is in D1 and must cross D12 before it can reach u = -1; the periodic
#: mappings (39)-(41) need P2: dD12 -> dD23 (in D2).
BASIC_MAPPINGS: tuple[BasicMapping, ...] = (
    BasicMapping("P1", "dD21", "dD12", "D1"),
    BasicMapping("P2", "dD12", "dD23", "D2", paper_departure="dD21"),
    BasicMapping("P3", "dD23", "dD32", "D3"),
    BasicMapping("P4", "dD32", "dD21", "D2"),
    BasicMapping("P5", "dD12", "dD21", "D2"),
    BasicMapping("P6", "dD32", "dD23", "D2"),
)
MAPPING_BY_ENDS = {(m.departure, m.arrival): m for m in BASIC_MAPPINGS}


def region_after(subset: str) -> str:
    """The region a trajectory enters through a boundary subset (its ``target``)."""
    return SUBSET_BY_NAME[subset].target


def linear_split(region: Region) -> tuple[sp.Matrix, sp.Matrix]:
    """(A_r(t), b_r(t)) with F^(r) = A_r x + b_r, both simplified.

    >>> A, b = linear_split(REGIONS[1])
    >>> A
    Matrix([
    [0,     1],
    [0, -2*xi]])
    """
    return region.jacobian, region.inhomogeneity


# ---------------------------------------------------------------------------------------------
# Display symbols (for the generated LaTeX): names of regions and boundary subsets as SymPy
# symbols, so that tables and chains are printed by sympy.latex like everything else.


def region_symbol(name: str) -> sp.Symbol:
    """The region name as a printable symbol: ``region_symbol("D1")`` prints as ``D_{1}``.

    >>> sp.latex(region_symbol("D1"))
    'D_{1}'
    """
    return sp.Symbol(f"D_{name[1:]}")


def subset_symbol(name: str) -> sp.Symbol:
    """A boundary subset (eq. (11)) as a printable symbol: ``dD12`` prints as ``\\partial D_{12}``.

    >>> sp.latex(subset_symbol("dD12"))
    '\\\\partial D_{12}'
    """
    if not name.startswith("dD"):
        raise ValueError(f"{name!r} is not a boundary subset name (dDij)")
    return sp.Symbol(r"\partial D_{%s}" % name[2:])
