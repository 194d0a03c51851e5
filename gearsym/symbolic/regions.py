"""Clearance elements -> regions, boundaries, boundary subsets, basic mappings and fields.

From a :class:`~gearsym.model.spec.Structure` this module derives, with SymPy, the tables every
layer iterates over (methods and models are data, not branches in code):

* each element's three branches of ``g_e``: ``+`` (delta_e > b+, drive-side contact), ``0``
  (inside the gap), ``-`` (delta_e < -b-, back-side contact);
* the regions, products of the branches; for one coordinate (n = 1) they are intervals of u,
  ordered from the top (largest u) down and named ``D1, D2, ...`` (for the gear pair: D1 meshing,
  D2 separated, D3 back-side contact, as in the paper's eq. (9));
* the boundaries ``h(x) = 0`` between neighbouring regions (``h > 0`` on the upper side), the
  boundary subsets ``dD_ij`` (crossed from D_i into D_j, eq. (11)) with integer codes
  ``2 b`` (downward through boundary b) and ``2 b + 1`` (upward), and the basic mappings (for the
  three-region gear pair the paper's P1..P6 of eq. (12), P2 corrected);
* the field of each region ``F^(r)(t, x) = (x2, M^-1 (load + forcing - C x2 - K x1 -
  sum_e l_e F_e))`` with the branch of every element substituted, and its linear split
  ``F^(r) = A_r(t) x + b_r(t)``.

The state is ``x = (q_1 .. q_n, q_1' .. q_n')``; for n = 1 the symbols are ``x1, x2``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from itertools import product

import sympy as sp

from ..labels import (BRANCH_LABELS, BRANCH_LETTERS, CODES_PER_ELEMENT, OFFSET_DIRECTION, OFFSET_SIDE,
                      OFFSET_TRANSITION, SIDE_DRIVE, code_direction, code_side, element_code)
from ..model.spec import Structure
from ..model.symbols import state_symbols, t


@dataclass(frozen=True)
class Region:
    """One smooth region: a branch per element, its bounds in u (n = 1) and its field.

    ``branch`` is g_e of the (first) element in this region (the paper's g_r(x1));
    ``branches`` the branch label of every element (``+``, ``0``, ``-``).
    """

    name: str
    index: int
    lower: float
    upper: float
    branch: sp.Expr
    branches: tuple[str, ...]
    field: sp.Matrix
    state: sp.Matrix

    @property
    def jacobian(self) -> sp.Matrix:
        """A_r(t) = dF^(r)/dx."""
        return self.field.jacobian(self.state)

    @property
    def inhomogeneity(self) -> sp.Matrix:
        """b_r(t) = F^(r) - A_r x  (independent of the state)."""
        if len(self.state) > 2:
            # the field is affine in the state, so b_r = F^(r)(t, 0) exactly
            return self.field.subs({x: 0 for x in self.state})
        return sp.simplify(self.field - self.jacobian * self.state)


@dataclass(frozen=True)
class Boundary:
    """A switching boundary h(x) = 0 (eq. (10)); ``h > 0`` on the side of region ``plus``.

    ``value`` is the boundary's u (n = 1); ``element`` the index of the element whose branch
    changes across it.
    """

    name: str
    h: sp.Expr
    plus: str
    minus: str
    value: sp.Expr
    element: int
    state: sp.Matrix

    @property
    def gradient(self) -> sp.Matrix:
        """The row vector dh/dx."""
        return sp.Matrix([self.h]).jacobian(self.state)


@dataclass(frozen=True)
class BoundarySubset:
    """The points of a boundary crossed from ``source`` to ``target`` (eq. (11)).

    ``sign_v`` is the sign of u' on it; ``code`` is the integer the numeric engine records.
    ``element`` is the index of the element whose branch changes on it, ``side`` its boundary
    (``drive``: delta_e = b+, ``back``: delta_e = -b-), ``direction`` ``into contact`` or
    ``out of contact``, and ``element_code`` the crossing's element code ``4 e + offset``
    (:mod:`gearsym.labels`; for an n-coordinate model the same as ``code``).
    """

    name: str
    boundary: str
    u: sp.Expr | int
    sign_v: int
    source: str
    target: str
    code: int
    element: int = 0
    side: str = SIDE_DRIVE
    direction: str = ""
    element_code: int = -1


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


#: The paper's six basic mappings (three-region gear pair).  P2 is corrected: the paper prints
#: P2: dD21 -> dD23, impossible since a flow leaving dD21 is in D1 and must cross D12 before it
#: can reach u = -1; the periodic mappings (39)-(41) need P2: dD12 -> dD23 (in D2).
PAPER_MAPPINGS: tuple[BasicMapping, ...] = (
    BasicMapping("P1", "dD21", "dD12", "D1"),
    BasicMapping("P2", "dD12", "dD23", "D2", paper_departure="dD21"),
    BasicMapping("P3", "dD23", "dD32", "D3"),
    BasicMapping("P4", "dD32", "dD21", "D2"),
    BasicMapping("P5", "dD12", "dD21", "D2"),
    BasicMapping("P6", "dD32", "dD23", "D2"),
)


def _num(v: sp.Expr):
    """A float for a numeric bound, the expression itself for a symbolic one."""
    return float(v) if v.is_number else v


def branch_expr(label: str, delta: sp.Expr, bp: sp.Expr, bm: sp.Expr) -> sp.Expr:
    """An element's g_e on one branch: ``delta - b+`` on ``+`` (drive-side contact), 0 on ``0``
    (inside the gap), ``delta + b-`` on ``-`` (back-side contact); ``delta`` is the element's
    deflection, ``bp`` and ``bm`` its gaps b+ and b-.

    >>> u = sp.Symbol("u")
    >>> [branch_expr(b, u, 1, 1) for b in ("+", "0", "-")]
    [u - 1, 0, u + 1]
    """
    return {"+": delta - bp, "0": sp.Integer(0), "-": delta + bm}[label]


@dataclass(frozen=True, eq=False)
class SymbolicModel:
    """Every table the layers below iterate over, derived from one :class:`Structure`.

    Attributes mirror the paper's objects: ``t``, ``x`` (state symbols), ``STATE``,
    ``PARAMS`` (parameter symbols in the fixed order), ``regions``, ``boundaries``, ``subsets``,
    ``mappings``; ``stiffness`` and ``forcing`` are k(t) of the first element and the right-hand
    side q(t) of a one-coordinate model (load + forcing).
    """

    structure: Structure
    t: sp.Symbol
    x: tuple[sp.Symbol, ...]
    STATE: sp.Matrix
    PARAMS: tuple[sp.Symbol, ...]
    stiffness: sp.Expr
    forcing: sp.Expr
    regions: tuple[Region, ...]
    boundaries: tuple[Boundary, ...]
    subsets: tuple[BoundarySubset, ...]
    mappings: tuple[BasicMapping, ...]

    def region(self, name: str) -> Region:
        """The region called ``name``."""
        return next(r for r in self.regions if r.name == name)

    def boundary(self, name: str) -> Boundary:
        """The boundary called ``name``."""
        return next(b for b in self.boundaries if b.name == name)

    def subset(self, name: str) -> BoundarySubset:
        """The boundary subset called ``name``."""
        return next(s for s in self.subsets if s.name == name)

    def subset_by_code(self, code: int) -> BoundarySubset:
        """The boundary subset with engine code ``code``."""
        return next(s for s in self.subsets if s.code == code)


def _rhs(s: Structure, branches: tuple[str, ...], x: tuple[sp.Symbol, ...]) -> list[sp.Expr]:
    """The accelerations M^-1 (load + forcing - C q' - K q - sum_e l_e F_e) in one region."""
    n = s.n
    q, v = x[:n], x[n:]
    omega = s.omega
    force = [sp.Integer(0)] * n
    for i in range(n):
        force[i] = s.load[i] + sum(
            (f.amplitude[i] * sp.cos(f.order * omega * t + f.phase) for f in s.forcing),
            sp.Integer(0),
        )
        force[i] -= sum((s.damping[i][j] * v[j] + s.stiffness[i][j] * q[j] for j in range(n)),
                        sp.Integer(0))
    for e, lab in zip(s.elements, branches):
        delta = sum((e.direction[j] * q[j] for j in range(n)), sp.Integer(0))
        ddelta = sum((e.direction[j] * v[j] for j in range(n)), sp.Integer(0))
        damp = e.damping * ddelta if (e.damping_when == "always" or lab != "0") else sp.Integer(0)
        Fe = damp + e.stiffness_expr(omega, t) * branch_expr(lab, delta, e.gap_drive, e.gap_back)
        for i in range(n):
            force[i] -= e.direction[i] * Fe
    Mm = sp.Matrix(s.mass)
    if Mm == sp.eye(n):
        return force
    acc = Mm.inv() * sp.Matrix(force)
    if n > 1:
        # linear in the state: expanding is exact and keeps the 3^E regions cheap to derive
        # (simplify costs ~0.5 s per entry there)
        return [sp.expand(a) for a in acc]
    return [sp.simplify(a) for a in acc]


@lru_cache(maxsize=32)
def symbolic_model(s: Structure) -> SymbolicModel:
    """Derive the :class:`SymbolicModel` of a structure (cached per structure).

    Only one coordinate (n = 1) is supported by the region construction here: regions are the
    intervals of u between the sorted boundary values of all elements.

    >>> from gearsym.model import paper_model
    >>> sm = symbolic_model(paper_model().structure)
    >>> [r.name for r in sm.regions], [b.name for b in sm.boundaries]
    (['D1', 'D2', 'D3'], ['D12', 'D23'])
    """
    if s.n != 1:
        return _product_model(s)
    x = state_symbols(s.n)
    STATE = sp.Matrix(x)
    # boundaries in u: per element e, delta_e = l_e u, so u = b+/l_e and u = -b-/l_e
    cand = []
    for ei, e in enumerate(s.elements):
        le = e.direction[0]
        cand.append((e.gap_drive / le, ei, "+0" if le > 0 else "0+"))
        cand.append((-e.gap_back / le, ei, "0-" if le > 0 else "-0"))
    # order from the top; numeric order at a generic positive value of every symbol
    probe = {sym: sp.Rational(1, 2) + sp.Rational(i, 97) for i, sym in enumerate(s.symbols)}
    cand.sort(key=lambda c: -float(c[0].subs(probe)))
    # one region above the top boundary, one between each pair, one below
    nb = len(cand)
    regions: list[Region] = []
    omega = s.omega

    def labels_at(k: int) -> tuple[str, ...]:
        # branch of every element in the k-th interval from the top (k = 0 .. nb)
        labs = []
        for ei, e in enumerate(s.elements):
            le = e.direction[0]
            # count boundaries of element ei above the interval
            above = [c for c in cand[:k] if c[1] == ei]
            pos = len(above)  # 0: above both, 1: between, 2: below both
            order = ("+", "0", "-") if le > 0 else ("-", "0", "+")
            labs.append(order[pos])
        return tuple(labs)

    for k in range(nb + 1):
        labs = labels_at(k)
        F = sp.Matrix([x[1], *_rhs(s, labs, x)])
        e0 = s.elements[0]
        br = branch_expr(labs[0], e0.direction[0] * x[0], e0.gap_drive, e0.gap_back)
        upper = float("inf") if k == 0 else _num(cand[k - 1][0])
        lower = float("-inf") if k == nb else _num(cand[k][0])
        regions.append(Region(f"D{k + 1}", k + 1, lower, upper, br, labs, F, STATE))
    boundaries, subsets = [], []
    for b, (val, ei, _) in enumerate(cand):
        up, lo = regions[b].name, regions[b + 1].name
        bname = f"D{b + 1}{b + 2}"
        boundaries.append(Boundary(bname, x[0] - val, up, lo, val, ei, STATE))
        uval = int(val) if val.is_Integer else val
        above = BRANCH_LABELS.index(regions[b].branches[ei])
        below = BRANCH_LABELS.index(regions[b + 1].branches[ei])
        for name, sign, src, dst, code, (old, new) in (
                (f"dD{b + 1}{b + 2}", -1, up, lo, 2 * b, (above, below)),
                (f"dD{b + 2}{b + 1}", +1, lo, up, 2 * b + 1, (below, above))):
            ec = element_code(ei, old, new)
            subsets.append(BoundarySubset(name, bname, uval, sign, src, dst, code, ei,
                                          code_side(ec), code_direction(ec), ec))
    subsets.sort(key=lambda ss: ss.code)
    if len(regions) == 3 and len(s.elements) == 1:
        mappings = PAPER_MAPPINGS
    else:
        mappings = _generated_mappings(regions, subsets)
    e0 = s.elements[0]
    stiffness = e0.stiffness_expr(omega, t)
    forcing = s.load[0] + sum((f.amplitude[0] * sp.cos(f.order * omega * t + f.phase)
                               for f in s.forcing), sp.Integer(0))
    return SymbolicModel(s, t, x, STATE, s.symbols, stiffness, forcing, tuple(regions),
                         tuple(boundaries), tuple(subsets), mappings)


#: Element branch transitions and their code offsets: code = 4 e + offset (for one element the
#: paper's codes 0 dD12, 1 dD21, 2 dD23, 3 dD32; gearsym.labels).
#: (branch before, branch after, code offset) of each change of one element's branch.
TRANSITIONS = tuple((BRANCH_LABELS[o], BRANCH_LABELS[n], off) for off, (o, n) in enumerate(OFFSET_TRANSITION))
#: The letter of each branch label in region and subset names (``+`` -> ``p``).
BRANCH_LETTER = dict(zip(BRANCH_LABELS, BRANCH_LETTERS))


def _product_model(s: Structure) -> SymbolicModel:
    """Regions of an n-coordinate model: the products of the elements' branches (3^E).

    A region is named ``D_<labels>`` (``p`` drive-side contact, ``0`` gap, ``m`` back side, one
    letter per element in element order); its bounds in u are not defined (``nan``).  Element e
    has the boundaries ``delta_e = b+`` (``B<e>p``) and ``delta_e = -b-`` (``B<e>m``); a boundary
    subset is a change of one element's branch, with code ``4 e + offset`` (:data:`TRANSITIONS`).
    """
    x = state_symbols(s.n)
    STATE = sp.Matrix(x)
    n = s.n
    q = x[:n]
    regions = []
    for k, labs in enumerate(product(*[("+", "0", "-")] * len(s.elements))):
        F = sp.Matrix([*x[n:], *_rhs(s, labs, x)])
        e0 = s.elements[0]
        d0 = sum((e0.direction[j] * q[j] for j in range(n)), sp.Integer(0))
        name = "D_" + "".join(BRANCH_LETTER[c] for c in labs)
        regions.append(Region(name, k + 1, float("nan"), float("nan"),
                              branch_expr(labs[0], d0, e0.gap_drive, e0.gap_back), tuple(labs), F, STATE))
    by_labels = {r.branches: r for r in regions}
    boundaries, subsets = [], []
    for ei, e in enumerate(s.elements):
        delta = sum((e.direction[j] * q[j] for j in range(n)), sp.Integer(0))
        for side, val in (("p", e.gap_drive), ("m", -e.gap_back)):
            name = f"B{ei + 1}{side}"
            plus_lab, minus_lab = ("+", "0") if side == "p" else ("0", "-")
            # one representative pair of regions (the other elements in their gaps)
            rest = ["0"] * len(s.elements)
            rp, rm = list(rest), list(rest)
            rp[ei], rm[ei] = plus_lab, minus_lab
            boundaries.append(Boundary(name, delta - val, by_labels[tuple(rp)].name,
                                       by_labels[tuple(rm)].name, val, ei, STATE))
        for src, dst, off in TRANSITIONS:
            bname = f"B{ei + 1}{'p' if '+' in (src, dst) else 'm'}"
            bval = e.gap_drive if "+" in (src, dst) else -e.gap_back
            sign_v = -1 if (src, dst) in (("+", "0"), ("0", "-")) else +1
            code = CODES_PER_ELEMENT * ei + off
            subsets.append(BoundarySubset(f"d{bname}{BRANCH_LETTER[src]}{BRANCH_LETTER[dst]}", bname, bval,
                                          sign_v, src, dst, code, ei, OFFSET_SIDE[off],
                                          OFFSET_DIRECTION[off], code))
    e0 = s.elements[0]
    omega = s.omega
    return SymbolicModel(s, t, x, STATE, s.symbols, e0.stiffness_expr(omega, t), sp.Integer(0),
                         tuple(regions), tuple(boundaries), tuple(subsets), ())


def _generated_mappings(regions, subsets) -> tuple[BasicMapping, ...]:
    """Every (entry subset, exit subset) pair of every region, named P1, P2, ... in order."""
    out = []
    for reg in regions:
        entries = [s for s in subsets if s.target == reg.name]
        exits = [s for s in subsets if s.source == reg.name]
        for a, b in product(entries, exits):
            out.append(BasicMapping(f"P{len(out) + 1}", a.name, b.name, reg.name))
    return tuple(out)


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
    if name.startswith("dB"):  # an element crossing of an n-coordinate model (dB<e><side><from><to>)
        return sp.Symbol(r"\partial B_{%s}" % name[2:])
    if not name.startswith("dD"):
        raise ValueError(f"{name!r} is not a boundary subset name (dDij or dB...)")
    return sp.Symbol(r"\partial D_{%s}" % name[2:])
