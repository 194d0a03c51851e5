"""The paper's piecewise-smooth gear-pair model as SymPy objects and tables.

State ``x = (x1, x2) = (u, u')``, dimensionless time ``t``.  In region ``D_r`` the field is

    F^(r)(t, x) = ( x2,  -2 xi x2 - k(t) g_r(x1) + q(t) ),
    k(t) = 1 + k1 cos(omega t),   q(t) = f_av + f_e omega^2 cos(omega t + phi),

with ``g_1 = x1 - 1`` (D1, u > 1), ``g_2 = 0`` (D2, |u| < 1), ``g_3 = x1 + 1`` (D3, u < -1):
the branches of the dead zone f(u) of eq. (8).  Every field is linear in the state,
``F^(r) = A_r(t) x + b_r(t)``; the numeric propagator engine is built on that split.

Nothing here is typed by hand any more: every table is the
:class:`~gearsym.symbolic.regions.SymbolicModel` that :func:`gearsym.symbolic.regions.symbolic_model`
derives from the paper's model object (:func:`gearsym.model.paper_model`); this module names its
parts the way the paper does, for the derivation and the checks (the derivation of any model's
regions is :mod:`gearsym.symbolic.regions`).  Any other model's tables come from ``symbolic_model(model.structure)``;
:func:`resolve` is the one place where the symbolic modules turn a ``model`` argument (None for the
paper, a Model, a Structure, a SymbolicModel or a GearParams) into its SymbolicModel.
"""

from __future__ import annotations

import sympy as sp

from .regions import BasicMapping as BasicMapping
from .regions import Boundary as Boundary
from .regions import BoundarySubset as BoundarySubset
from .regions import Region as Region
from .regions import region_symbol as region_symbol
from .regions import subset_symbol as subset_symbol
from .regions import SymbolicModel
from .regions import symbolic_model
from ..model.gear import F_AV as f_av
from ..model.gear import F_E as f_e
from ..model.gear import K1 as k1
from ..model.gear import OMEGA as omega
from ..model.gear import PHI as phi
from ..model.gear import XI as xi
from ..model.gear import gear_structure
from ..model.spec import Structure

PAPER_SYMBOLIC = symbolic_model(gear_structure())

t = PAPER_SYMBOLIC.t
x1, x2 = PAPER_SYMBOLIC.x
STATE = PAPER_SYMBOLIC.STATE
#: Parameter symbols in the fixed order used by code generation.
PARAMS = PAPER_SYMBOLIC.PARAMS

#: Mesh stiffness k(t) (eq. (6) made dimensionless) and the right-hand side q(t) of eq. (7).
stiffness = PAPER_SYMBOLIC.stiffness
forcing = PAPER_SYMBOLIC.forcing


def resolve(model=None) -> "SymbolicModel":
    """The :class:`~gearsym.symbolic.regions.SymbolicModel` of ``model``; None means the paper's model.

    Accepts a SymbolicModel (returned as is), a :class:`~gearsym.model.Structure`, a
    :class:`~gearsym.model.Model` or a :class:`~gearsym.params.GearParams`.

    >>> resolve() is PAPER_SYMBOLIC
    True
    >>> from gearsym.model import gear_model
    >>> [b.value for b in resolve(gear_model(backlash_back=0.6)).boundaries]
    [1, -b_b]
    """
    if model is None:
        return PAPER_SYMBOLIC
    if isinstance(model, SymbolicModel):
        return model
    if isinstance(model, Structure):
        return symbolic_model(model)
    from ..model.convert import as_model

    return symbolic_model(as_model(model).structure)


def is_paper(model=None) -> bool:
    """True when ``model`` (any kind :func:`resolve` takes) has the paper's structure, eq. (7)-(8).

    >>> from gearsym.model import gear_model
    >>> is_paper(), is_paper(gear_model(f_av=0.3)), is_paper(gear_model(damping="contact"))
    (True, True, False)
    """
    return resolve(model).structure == PAPER_SYMBOLIC.structure


def is_zero(expr) -> bool:
    """True when ``expr`` (a scalar or a matrix) simplifies to zero, up to the rounding of float
    coefficients (|c| < 1e-12): a model file's numbers enter the expressions as floats.

    >>> is_zero(sp.Float(0.1) * 3 - sp.Float(0.3)), is_zero(x1 - 1)
    (True, False)
    """
    items = list(expr) if isinstance(expr, sp.MatrixBase) else [expr]
    for e in items:
        e = sp.simplify(e)
        if e == 0:
            continue
        e = e.xreplace({f: 0 for f in e.atoms(sp.Float) if abs(f) < 1e-12})
        if sp.simplify(e) != 0:
            return False
    return True


def dead_zone(u: sp.Expr) -> sp.Piecewise:
    """The backlash function f(u) of eq. (8): u-1 for u>=1, 0 for |u|<=1, u+1 for u<=-1.

    >>> dead_zone(sp.Integer(3))
    2
    """
    return sp.Piecewise((u - 1, u >= 1), (u + 1, u <= -1), (0, True))


#: D1 = {u > 1} (meshing), D2 = {|u| < 1} (separated, free flight), D3 = {u < -1} (back side).
REGIONS: tuple[Region, ...] = PAPER_SYMBOLIC.regions
REGION_BY_NAME = {r.name: r for r in REGIONS}

#: D12 = {u = 1} separates D1 (h>0) from D2; D23 = {u = -1} separates D2 (h>0) from D3.
BOUNDARIES: tuple[Boundary, ...] = PAPER_SYMBOLIC.boundaries
BOUNDARY_BY_NAME = {b.name: b for b in BOUNDARIES}

#: eq. (11).  dD_ij is crossed from D_i into D_j.
BOUNDARY_SUBSETS: tuple[BoundarySubset, ...] = PAPER_SYMBOLIC.subsets
SUBSET_BY_NAME = {s.name: s for s in BOUNDARY_SUBSETS}
SUBSET_BY_CODE = {s.code: s for s in BOUNDARY_SUBSETS}

#: The six basic mappings (eq. (12), P2 corrected; see gearsym.symbolic.regions.PAPER_MAPPINGS).
BASIC_MAPPINGS: tuple[BasicMapping, ...] = PAPER_SYMBOLIC.mappings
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
