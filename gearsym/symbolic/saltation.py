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
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from . import model as M


def saltation_matrix(
    f_minus: sp.Matrix,
    f_plus: sp.Matrix,
    h: sp.Expr,
    state: sp.Matrix | tuple[sp.Symbol, ...],
    time: sp.Symbol | None = None,
) -> sp.Matrix:
    """Saltation matrix S = I + (f+ - f-) grad h / (grad h . f- + dh/dt) of eq. (16), any dimension n.

    Parameters
    ----------
    f_minus : field (n x 1) before the crossing.
    f_plus : field (n x 1) after the crossing.
    h : scalar boundary function, the boundary is h = 0.
    state : the n state symbols.
    time : if given and ``h`` depends on it, ``dh/dt`` is added to the denominator (a moving
        boundary); the model's boundaries do not move.

    Returns
    -------
    The n x n matrix S (not simplified).

    >>> a, b1, b2 = sp.symbols("a b1 b2")
    >>> X = sp.Matrix(sp.symbols("y1 y2"))
    >>> sp.simplify(saltation_matrix(sp.Matrix([a, 0]), sp.Matrix([b1, b2]), X[0], X))
    Matrix([
    [b1/a, 0],
    [b2/a, 1]])
    """
    X = sp.Matrix(state)
    fm, fp = sp.Matrix(f_minus), sp.Matrix(f_plus)
    n = X.shape[0]
    if fm.shape != (n, 1) or fp.shape != (n, 1):
        raise ValueError(f"fields must be {n}x1 column vectors, got {fm.shape} and {fp.shape}")
    grad = sp.Matrix([h]).jacobian(X)
    denom = (grad * fm)[0, 0]
    if time is not None:
        denom += sp.diff(h, time)
    if denom == 0:
        raise ValueError("grad(h) . f- is identically zero: the crossing is not transversal")
    return sp.eye(n) + (fp - fm) * grad / denom


def on_boundary(expr, subset: str):
    """Evaluate ``expr`` on the boundary of a subset dD_ij: substitute x1 = u of that subset.

    >>> on_boundary(M.x1 - 1, "dD21")
    0
    """
    return expr.subs(M.x1, M.SUBSET_BY_NAME[subset].u)


@lru_cache(maxsize=8)
def model_saltation(subset: str, evaluate_on_boundary: bool = True) -> sp.Matrix:
    """S_ij of the model for the crossing of subset ``dD_ij`` (from D_i into D_j), eq. (37).

    The boundary is that of the subset (h = x1 - 1 or x1 + 1), ``f-`` the field of D_i and
    ``f+`` that of D_j (from :data:`~gearsym.symbolic.model.BOUNDARY_SUBSETS`).

    Parameters
    ----------
    subset : "dD12", "dD21", "dD23" or "dD32".
    evaluate_on_boundary : substitute x1 = +-1 and simplify (then S = I); False returns the
        formula off the boundary (not I: it shows why the evaluation point matters).

    >>> model_saltation("dD21")
    Matrix([
    [1, 0],
    [0, 1]])
    """
    s = M.SUBSET_BY_NAME[subset]
    fm = M.REGION_BY_NAME[s.source].field
    fp = M.REGION_BY_NAME[s.target].field
    h = M.BOUNDARY_BY_NAME[s.boundary].h
    S = saltation_matrix(fm, fp, h, M.STATE)
    if evaluate_on_boundary:
        return sp.simplify(on_boundary(S, subset))
    return sp.simplify(S)


def all_model_saltations() -> dict[str, sp.Matrix]:
    """{"S12": S_12, "S21": ..., "S23": ..., "S32": ...} on the boundary (all the identity)."""
    return {"S" + s.name[2:]: model_saltation(s.name) for s in M.BOUNDARY_SUBSETS}


def field_jump(subset: str) -> sp.Matrix:
    """f+ - f- across a subset, simplified on the boundary: the zero vector (f(+-1) = 0).

    >>> field_jump("dD12").T
    Matrix([[0, 0]])
    """
    s = M.SUBSET_BY_NAME[subset]
    jump = M.REGION_BY_NAME[s.target].field - M.REGION_BY_NAME[s.source].field
    return sp.simplify(on_boundary(jump, subset))


def jacobian_jump(region_a: str = "D1", region_b: str = "D2") -> sp.Matrix:
    """A_a - A_b, the jump of the Jacobian dF/dx between two regions.

    >>> jacobian_jump("D1", "D2")
    Matrix([
    [                   0, 0],
    [-k1*cos(omega*t) - 1, 0]])
    """
    A = M.REGION_BY_NAME[region_a].jacobian - M.REGION_BY_NAME[region_b].jacobian
    return sp.simplify(A)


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


def inverse_relation_model() -> dict[str, sp.Matrix]:
    """S_12 * S_21 and S_32 * S_23 for the model (both I)."""
    S = all_model_saltations()
    return {"S12*S21": sp.simplify(S["S12"] * S["S21"]), "S32*S23": sp.simplify(S["S32"] * S["S23"])}


# ---------------------------------------------------------------------------------------------
# Periodic mappings (39)-(41): basic mappings composed with the saltation matrix of each crossing.


def chain_breaks(sequence: list[tuple[str, str, str]]) -> list[str]:
    """Where a cyclic sequence of (name, departure, arrival) does not compose.

    A break is an arrival that differs from the next departure (cyclically), or a mapping whose
    departure subset leads into a different region than the one its arrival subset is reached
    from (``target`` of the departure != ``source`` of the arrival).

    >>> chain_breaks([("P1", "dD21", "dD12"), ("P5", "dD12", "dD21")])
    []
    """
    out = []
    for i, (name, dep, arr) in enumerate(sequence):
        nxt = sequence[(i + 1) % len(sequence)]
        if arr != nxt[1]:
            out.append(f"{name} arrives on {arr} but {nxt[0]} departs from {nxt[1]}")
        into = M.SUBSET_BY_NAME[dep].target
        from_ = M.SUBSET_BY_NAME[arr].source
        if into != from_:
            out.append(f"{name}: leaving {dep} the flow is in {into}, but {arr} is reached from {from_}")
    return out


def periodic_mapping_chain(mapping_names: list[str], paper: bool = False) -> tuple[list[str], list[str]]:
    """The periodic mapping for basic mappings applied in the given order, with saltations inserted.

    After each mapping comes the saltation matrix of its arrival subset ``dD_ij`` (the crossing
    from D_i into D_j): ``S_ij``.  Returned as the list of factors in the order they are written
    (right-most is applied first, as in the paper), and the list of :func:`chain_breaks`.

    Parameters
    ----------
    mapping_names : e.g. ["P1", "P2", "P3", "P4"] (P1 applied first).
    paper : use the paper's printed departure/arrival where it differs (P2 of eq. (12)).

    >>> periodic_mapping_chain(["P1", "P2", "P3", "P4"])
    (['S21', 'P4', 'S32', 'P3', 'S23', 'P2', 'S12', 'P1'], [])
    """
    by_name = {m.name: m for m in M.BASIC_MAPPINGS}
    seq = []
    factors: list[str] = []
    for name in mapping_names:
        m = by_name[name]
        dep = (m.paper_departure or m.departure) if paper else m.departure
        arr = (m.paper_arrival or m.arrival) if paper else m.arrival
        seq.append((name, dep, arr))
        factors = ["S" + arr[2:], name] + factors
    return factors, chain_breaks(seq)


def chain_symbol(factors: list[str]) -> sp.Expr:
    """A chain of factor names as a noncommutative SymPy product (prints as S_{21} P_{4} ...).

    >>> chain_symbol(["S12", "P1"])
    S_12*P_1
    """
    syms = [sp.Symbol(f"{f[0]}_{f[1:]}", commutative=False) for f in factors]
    return sp.Mul(*syms)
