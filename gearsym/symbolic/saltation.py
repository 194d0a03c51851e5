"""Saltation matrices (noncritical discontinuity mapping), eqs. (13)-(17) and (37)-(38).

For a transversal crossing of ``h(x) = 0`` from the field ``f-`` into the field ``f+``

    S = I + (f+ - f-) grad(h) / (grad(h) . f-)                                  (eq. (16))

maps a perturbation just before the crossing to one just after.  For the gear pair the fields of
adjacent regions agree *on* the boundary, since they differ only through ``k(t) f(u)`` and the
dead zone vanishes at ``u = +-1`` (``f(+-1) = 0``); hence every ``S_ij = I`` there, although the
Jacobians jump: ``A_1 - A_2 = [[0, 0], [-k(t), 0]]``.

The reverse crossing has ``S_rev = I + (f- - f+) grad(h) / (grad(h) . f+)``, and by the
Sherman-Morrison formula ``S_rev = S^{-1}`` for any fields: this is what eq. (17) should say
(``S_12 = S_21^{-1}``, as the paper's (38) does); the paper's (17) repeats (16).

Every function takes a ``model`` (None: the paper's; a Model, Structure or SymbolicModel) and
derives from its regions, boundaries and subsets.  With mesh damping only in contact
(``damping = "contact"``) the field jumps across a boundary by the damping force ``-c u'``, and
``S = I + (0, -c u')^T (1, 0) / u'`` is the shear ``[[1, 0], [-c, 1]]`` entering contact
(``[[1, 0], [c, 1]]`` leaving it), with ``det S = 1``.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from .crossing import boundary_saltation as saltation_on_boundary
from .crossing import saltation_formula
from . import paper as M


#: The general formula (eq. (16)), one implementation for every layer.
saltation_matrix = saltation_formula


def on_boundary(expr, subset: str, model=None):
    """Evaluate ``expr`` on the boundary of a subset dD_ij: substitute x1 = u of that subset.

    ``model``: any kind :func:`gearsym.symbolic.paper.resolve` takes (None: the paper's).

    >>> on_boundary(M.x1 - 1, "dD21")
    0
    """
    sm = M.resolve(model)
    return expr.subs(sm.x[0], sm.subset(subset).u)


def model_saltation(subset: str, evaluate_on_boundary: bool = True, model=None) -> sp.Matrix:
    """S_ij of a model for the crossing of subset ``dD_ij`` (from D_i into D_j), eq. (37).

    The boundary is that of the subset, ``f-`` the field of D_i and ``f+`` that of D_j (from the
    model's :class:`~gearsym.symbolic.regions.SymbolicModel`); on the boundary the matrix is
    :func:`gearsym.symbolic.crossing.boundary_saltation`.  For the paper's model every S is I; with
    damping only in contact (``damping = "contact"``) the field jumps by ``(0, -+c u')`` and S is
    the shear ``[[1, 0], [-c, 1]]`` entering contact, ``[[1, 0], [c, 1]]`` leaving it.

    Parameters
    ----------
    subset : a boundary subset name of the model, e.g. "dD12", "dD21", "dD23" or "dD32".
    evaluate_on_boundary : substitute x1 = u of the boundary and simplify; False returns the
        formula off the boundary (not I: it shows why the evaluation point matters).
    model : None for the paper's model, else a Model, Structure or SymbolicModel.

    >>> model_saltation("dD21")
    Matrix([
    [1, 0],
    [0, 1]])
    >>> from gearsym.model import gear_model
    >>> model_saltation("dD21", model=gear_model(damping="contact")).tolist()
    [[1, 0], [-2*xi, 1]]
    """
    return _model_saltation(subset, evaluate_on_boundary, M.resolve(model).structure)


@lru_cache(maxsize=64)
def _model_saltation(subset: str, evaluate_on_boundary: bool, structure) -> sp.Matrix:
    if evaluate_on_boundary:
        return saltation_on_boundary(structure, subset)
    sm = M.resolve(structure)
    s = sm.subset(subset)
    S = saltation_formula(sm.region(s.source).field, sm.region(s.target).field,
                          sm.boundary(s.boundary).h, sm.STATE)
    return sp.simplify(S)


def saltation_name(subset: str) -> str:
    """The matrix name of a subset: ``"dD21"`` -> ``"S21"``."""
    return "S" + subset[2:]


def all_model_saltations(model=None) -> dict[str, sp.Matrix]:
    """{"S12": S_12, "S21": ..., ...} on the boundary for every subset of the model (paper: all I)."""
    return {saltation_name(s.name): model_saltation(s.name, model=model) for s in M.resolve(model).subsets}


def field_jump(subset: str, model=None) -> sp.Matrix:
    """f+ - f- across a subset, simplified on the boundary: the zero vector for the paper (f(+-1) = 0).

    >>> field_jump("dD12").T
    Matrix([[0, 0]])
    """
    sm = M.resolve(model)
    s = sm.subset(subset)
    jump = sm.region(s.target).field - sm.region(s.source).field
    return sp.simplify(on_boundary(jump, subset, sm))


def jacobian_jump(region_a: str = "D1", region_b: str = "D2", model=None) -> sp.Matrix:
    """A_a - A_b, the jump of the Jacobian dF/dx between two regions.

    >>> jacobian_jump("D1", "D2")
    Matrix([
    [                   0, 0],
    [-k1*cos(omega*t) - 1, 0]])
    """
    sm = M.resolve(model)
    A = sm.region(region_a).jacobian - sm.region(region_b).jacobian
    return sp.simplify(A)


def gap_and_contact(boundary: str, model=None) -> tuple[str, str]:
    """(gap region, contact region) on the two sides of a boundary: the side where the boundary's
    element is inside its gap (branch ``0``), and the other side.

    >>> gap_and_contact("D12"), gap_and_contact("D23")
    (('D2', 'D1'), ('D2', 'D3'))
    """
    sm = M.resolve(model)
    B = sm.boundary(boundary)
    plus, minus = sm.region(B.plus), sm.region(B.minus)
    if plus.branches[B.element] == "0":
        return plus.name, minus.name
    return minus.name, plus.name


def saltation_determinant(subset: str, model=None) -> sp.Expr:
    """det S of a subset by the matrix determinant lemma: det(I + w g^T) = 1 + g.w = (g.f+)/(g.f-).

    A formula independent of the matrix (it never forms S), both normal components evaluated on
    the boundary: for every model of the class here ``g.f = x2`` on both sides, so det S = 1.

    >>> from gearsym.model import gear_model
    >>> saltation_determinant("dD21", gear_model(damping="contact"))
    1
    """
    sm = M.resolve(model)
    s = sm.subset(subset)
    g = sm.boundary(s.boundary).gradient
    fm = on_boundary(sm.region(s.source).field, subset, sm)
    fp = on_boundary(sm.region(s.target).field, subset, sm)
    return sp.simplify((g * fp)[0, 0] / (g * fm)[0, 0])


@lru_cache(maxsize=1)
def inverse_relation_general(n: int = 2) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """Prove S(f+ -> f-) = S(f- -> f+)^{-1} for generic fields and a generic linear boundary.

    Generic symbols ``a_i`` (field before), ``b_i`` (field after) and ``n_i`` (normal),
    ``h = n . x``.  Returns ``(S_forward, S_reverse, simplify(S_reverse * S_forward))``; the last
    is the identity.

    >>> inverse_relation_general()[2] == sp.eye(2)
    True
    """
    X = sp.Matrix(sp.symbols(f"y1:{n + 1}"))
    a = sp.Matrix(sp.symbols(f"a1:{n + 1}"))
    bb = sp.Matrix(sp.symbols(f"b1:{n + 1}"))
    nn = sp.Matrix(sp.symbols(f"n1:{n + 1}"))
    h = (nn.T * X)[0, 0]
    S_fwd = saltation_matrix(a, bb, h, X)
    S_rev = saltation_matrix(bb, a, h, X)
    return S_fwd, S_rev, sp.simplify(S_rev * S_fwd)


def inverse_relation_model(model=None) -> dict[str, sp.Matrix]:
    """Per boundary, S(leaving contact) * S(entering contact): for the paper S_12 * S_21 and
    S_32 * S_23 (both I); the identity for every model (S_rev = S^{-1}).

    >>> from gearsym.model import gear_model
    >>> inverse_relation_model(gear_model(damping="contact"))["S12*S21"]
    Matrix([
    [1, 0],
    [0, 1]])
    """
    sm = M.resolve(model)
    S = all_model_saltations(sm)
    out = {}
    for B in sm.boundaries:
        gap, contact = gap_and_contact(B.name, sm)
        leave = next(s.name for s in sm.subsets if s.boundary == B.name and s.source == contact)
        enter = next(s.name for s in sm.subsets if s.boundary == B.name and s.target == contact)
        a, b = saltation_name(leave), saltation_name(enter)
        out[f"{a}*{b}"] = sp.simplify(S[a] * S[b])
    return out


# ---------------------------------------------------------------------------------------------
# Periodic mappings (39)-(41): basic mappings composed with the saltation matrix of each crossing.


def chain_breaks(sequence: list[tuple[str, str, str]], model=None) -> list[str]:
    """Where a cyclic sequence of (name, departure, arrival) does not compose.

    A break is an arrival that differs from the next departure (cyclically), or a mapping whose
    departure subset leads into a different region than the one its arrival subset is reached
    from (``target`` of the departure != ``source`` of the arrival).

    >>> chain_breaks([("P1", "dD21", "dD12"), ("P5", "dD12", "dD21")])
    []
    """
    sm = M.resolve(model)
    out = []
    for i, (name, dep, arr) in enumerate(sequence):
        nxt = sequence[(i + 1) % len(sequence)]
        if arr != nxt[1]:
            out.append(f"{name} arrives on {arr} but {nxt[0]} departs from {nxt[1]}")
        into = sm.subset(dep).target
        from_ = sm.subset(arr).source
        if into != from_:
            out.append(f"{name}: leaving {dep} the flow is in {into}, but {arr} is reached from {from_}")
    return out


def periodic_mapping_chain(mapping_names: list[str], paper: bool = False,
                           model=None) -> tuple[list[str], list[str]]:
    """The periodic mapping for basic mappings applied in the given order, with saltations inserted.

    After each mapping comes the saltation matrix of its arrival subset ``dD_ij`` (the crossing
    from D_i into D_j): ``S_ij``.  Returned as the list of factors in the order they are written
    (right-most is applied first, as in the paper), and the list of :func:`chain_breaks`.

    Parameters
    ----------
    mapping_names : e.g. ["P1", "P2", "P3", "P4"] (P1 applied first).
    paper : use the paper's printed departure/arrival where it differs (P2 of eq. (12)).
    model : whose basic mappings (None: the paper's).

    >>> periodic_mapping_chain(["P1", "P2", "P3", "P4"])
    (['S21', 'P4', 'S32', 'P3', 'S23', 'P2', 'S12', 'P1'], [])
    """
    sm = M.resolve(model)
    by_name = {m.name: m for m in sm.mappings}
    seq = []
    factors: list[str] = []
    for name in mapping_names:
        m = by_name[name]
        dep = (m.paper_departure or m.departure) if paper else m.departure
        arr = (m.paper_arrival or m.arrival) if paper else m.arrival
        seq.append((name, dep, arr))
        factors = [saltation_name(arr), name] + factors
    return factors, chain_breaks(seq, sm)


def chain_symbol(factors: list[str]) -> sp.Expr:
    """A chain of factor names as a noncommutative SymPy product (prints as S_{21} P_{4} ...).

    >>> chain_symbol(["S12", "P1"])
    S_12*P_1
    """
    syms = [sp.Symbol(f"{f[0]}_{f[1:]}", commutative=False) for f in factors]
    return sp.Mul(*syms)
