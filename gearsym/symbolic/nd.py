"""Saltation, grazing, Liouville rate and sliding of an n-coordinate model, per clearance element.

State ``x = (q, v)``, ``q, v`` in R^n; element e has ``delta_e = l_e . q``, boundaries
``h = delta_e - b+ = 0`` and ``h = delta_e + b- = 0``, ``grad h = (l_e, 0)``.  In region r the field
is ``F^(r) = (v, a^(r))``, ``a^(r) = M^-1 (load + forcing - C v - K q - sum_e l_e F_e^(b_e))``.

* **saltation** (general formula) ``S = I + (f+ - f-) grad(h)^T / (grad(h) . f-)``, with
  ``grad(h) . f- = delta_e'``.  ``f+ - f- = (0, -M^-1 l_e (F_e^after - F_e^before))``: it depends
  only on element e's own branches (checked for every combination of the others' branches), and
  vanishes on the boundary when the element's force is continuous there (damping acting always),
  so ``S = I``; with contact-only damping ``S`` is a rank-one shear with ``det S = grad h . f+ /
  grad h . f-`` (matrix determinant lemma).
* **grazing** of element e: ``h = 0``, ``L_F h = delta_e' = 0``, ``L_F^2 h = delta_e'' = l_e . a^(r)
  != 0``; its sign tells the side the flow touches from.
* **Liouville rate** ``tr A_r = -tr(M^-1 (C + sum_e d_e c_e l_e l_e^T))`` (``d_e`` the damping
  switch of the region), so ``log det`` of the monodromy is ``sum_r tr A_r tau_r + sum log det S``.
* **sliding**: on ``h = 0`` both sides have ``grad h . F = delta_e'``: the Filippov denominator is
  identically zero (as for one coordinate); on the perturbed boundary ``delta_e + delta delta_e' =
  b+`` (normal ``(l_e, delta l_e)``) lambda is finite and the Filippov field has ``l_e . a^0 =
  -delta_e' / delta``: the deflection obeys ``delta_e'' = -delta_e'/delta`` (the paper's (30)
  along the element's normal) whatever the other coordinates do.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from itertools import product

import sympy as sp

from ..labels import BRANCH_LABELS, BRANCH_LETTERS, CODES_PER_ELEMENT
from .regions import TRANSITIONS, symbolic_model
from ..model.spec import Structure

delta = sp.Symbol("delta", positive=True)


def _sm(model):
    from . import paper as M

    return M.resolve(model)


def deflection(structure: Structure, e: int, x) -> tuple[sp.Expr, sp.Expr]:
    """(delta_e, delta_e') in the state symbols ``x``."""
    n = structure.n
    el = structure.elements[e]
    return (sum((el.direction[j] * x[j] for j in range(n)), sp.Integer(0)),
            sum((el.direction[j] * x[n + j] for j in range(n)), sp.Integer(0)))


def on_boundary(structure: Structure, e: int, value: sp.Expr, x) -> dict:
    """A substitution putting the state on delta_e = value (solved for the first coordinate in l_e)."""
    n = structure.n
    el = structure.elements[e]
    j = next(i for i in range(n) if el.direction[i] != 0)
    rest = sum((el.direction[i] * x[i] for i in range(n) if i != j), sp.Integer(0))
    return {x[j]: (value - rest) / el.direction[j]}


def _chop(m: sp.Matrix) -> sp.Matrix:
    """Expanded entries with float coefficients below 1e-12 dropped (a model file's numbers are floats)."""
    def one(e):
        e = sp.expand(e)
        return e.xreplace({f: 0 for f in e.atoms(sp.Float) if abs(f) < 1e-12})
    return m.applyfunc(one)


def _tables(structure: Structure):
    """(symbolic model, state symbols, n, number of elements, {branch labels: region})."""
    sm = symbolic_model(structure)
    return sm, sm.x, structure.n, len(structure.elements), {r.branches: r for r in sm.regions}


@dataclass(frozen=True)
class Crossing:
    """One element crossing (a boundary subset): code 4 e + offset, branches before -> after.

    ``jumps``: f+ - f- on the boundary for every combination of the other elements' branches
    (expanded); ``uniform``: they are all the same; ``S``: the saltation matrix (for the
    representative combination, the others in their gaps); ``det``/``lemma``: det S and
    grad h . f+ / grad h . f-.
    """

    element: int
    code: int
    name: str
    before: str
    after: str
    value: sp.Expr
    h: sp.Expr
    gradient: sp.Matrix
    jump: sp.Matrix
    uniform: bool
    S: sp.Matrix
    det: sp.Expr
    lemma: sp.Expr
    maps: bool
    tangent: bool


@lru_cache(maxsize=8)
def crossings(structure: Structure) -> tuple[Crossing, ...]:
    """Every element crossing of an n-coordinate model with its saltation matrix (module docstring).

    >>> from gearsym.model.trains import idler_model
    >>> cs = crossings(idler_model().structure)
    >>> len(cs), all(c.S == sp.eye(4) for c in cs)
    (8, True)
    """
    from .crossing import saltation_formula

    sm, x, n, E, by = _tables(structure)
    out = []
    for e, el in enumerate(structure.elements):
        d, dd = deflection(structure, e, x)
        for before, after, off in TRANSITIONS:
            value = el.gap_drive if "+" in (before, after) else -el.gap_back
            sub = on_boundary(structure, e, value, x)
            jumps = []
            for others in product("+0-", repeat=E - 1):
                labs_b = list(others[:e]) + [before] + list(others[e:])
                labs_a = list(others[:e]) + [after] + list(others[e:])
                fm, fp = by[tuple(labs_b)].field, by[tuple(labs_a)].field
                jumps.append(_chop((fp - fm).subs(sub)))
            rep = tuple("0" if i != e else before for i in range(E)), tuple("0" if i != e else after for i in range(E))
            fm = _chop(by[rep[0]].field.subs(sub))
            fp = _chop(by[rep[1]].field.subs(sub))
            h = d - value
            grad = sp.Matrix([h]).jacobian(sm.STATE)
            jump = jumps[list(product("+0-", repeat=E - 1)).index(tuple("0" * (E - 1)))]
            if jump == sp.zeros(2 * n, 1):
                S = sp.eye(2 * n)
            else:
                S = _chop(saltation_formula(fm, fp, h, sm.STATE).applyfunc(sp.simplify)).applyfunc(sp.simplify)
            det = sp.simplify(S.det())
            lemma = sp.simplify((grad * fp)[0, 0] / (grad * fm)[0, 0])
            maps = _chop((S * fm - fp).applyfunc(sp.simplify)).applyfunc(sp.simplify) == sp.zeros(2 * n, 1)
            # tangent vectors of h = 0: (w, z) with l . w = 0 -- a basis
            tangent = True
            for k in range(2 * n):
                w = sp.zeros(2 * n, 1)
                w[k] = 1
                if k < n and el.direction[k] != 0:
                    j0 = next(i for i in range(n) if el.direction[i] != 0)
                    if k == j0:
                        continue
                    w[j0] = -el.direction[k] / el.direction[j0]
                tangent &= _chop(((S - sp.eye(2 * n)) * w).applyfunc(sp.simplify)) == sp.zeros(2 * n, 1)
            bname = f"B{e + 1}{'p' if '+' in (before, after) else 'm'}"
            lab = dict(zip(BRANCH_LABELS, BRANCH_LETTERS))
            out.append(Crossing(e, CODES_PER_ELEMENT * e + off, f"d{bname}{lab[before]}{lab[after]}", before, after, value,
                                h, grad, jump, all(j == jump for j in jumps), S, det, lemma, maps, tangent))
    return tuple(out)


@dataclass(frozen=True)
class ElementGrazing:
    """Grazing of element e on one boundary: L_F h = delta_e', delta_e'' on each adjacent side."""

    element: int
    value: sp.Expr
    h: sp.Expr
    Lh: sp.Expr
    L2h_inside: sp.Expr
    L2h_outside: sp.Expr
    continuous: bool


@lru_cache(maxsize=8)
def grazing(structure: Structure) -> tuple[ElementGrazing, ...]:
    """The grazing conditions of every element boundary (the other elements in their gaps).

    >>> from gearsym.model.trains import idler_model
    >>> g = grazing(idler_model().structure)
    >>> len(g), all(x.continuous for x in g)
    (4, True)
    """
    from .grazing import lie_derivative

    sm, x, n, E, by = _tables(structure)
    out = []
    for e, el in enumerate(structure.elements):
        d, dd = deflection(structure, e, x)
        for value, outside in ((el.gap_drive, "+"), (-el.gap_back, "-")):
            h = d - value
            gap = by[tuple("0" for _ in range(E))]
            con = by[tuple(outside if i == e else "0" for i in range(E))]
            Lh = sp.expand(lie_derivative(h, gap.field, sm.STATE, sm.t))
            sub = on_boundary(structure, e, value, x)
            L2 = [sp.expand(lie_derivative(Lh, r.field, sm.STATE, sm.t).subs(sub)) for r in (gap, con)]
            out.append(ElementGrazing(e, value, h, Lh, L2[0], L2[1], sp.expand(L2[0] - L2[1]) == 0))
    return tuple(out)


def liouville_rates(structure: Structure) -> tuple[tuple[sp.Expr, ...], tuple[sp.Expr, ...]]:
    """(tr A_r of each region's Jacobian, the closed form -tr(M^-1 (C + sum_e d_e c_e l_e l_e^T))).

    >>> from gearsym.model.trains import bearing_model
    >>> tr, closed = liouville_rates(bearing_model().structure)
    >>> sp.factor(tr[0])
    -2*(mu_g*xi + mu_p*xi + xi + zeta_g + zeta_p)
    """
    sm = symbolic_model(structure)
    n = structure.n
    Minv = sp.Matrix(structure.mass).inv()
    C = sp.Matrix(structure.damping)
    traces, closed = [], []
    for r in sm.regions:
        traces.append(sp.factor(sp.expand(r.jacobian.trace())))
        D = C
        for el, lab in zip(structure.elements, r.branches):
            if el.damping_when == "always" or lab != "0":
                lv = sp.Matrix(el.direction)
                D = D + el.damping * lv * lv.T
        closed.append(sp.factor(sp.expand(-(Minv * D).trace())))
    return tuple(traces), tuple(closed)


@dataclass(frozen=True)
class ElementSliding:
    """Filippov sliding on element e's drive-side boundary (gap side alpha, contact side beta)."""

    element: int
    numerator: sp.Expr
    denominator: sp.Expr
    lam: sp.Expr
    normal_acceleration: sp.Expr
    ok: bool


@lru_cache(maxsize=8)
def sliding(structure: Structure) -> tuple[ElementSliding, ...]:
    """Unperturbed and delta-perturbed sliding of every element (module docstring).

    ``numerator``/``denominator``: of lambda on h = 0 with grad h (the denominator is 0);
    ``lam``: lambda on the perturbed boundary; ``normal_acceleration``: l_e . a^0 there, which is
    ``-delta_e'/delta`` (``ok``).

    >>> from gearsym.model.trains import idler_model
    >>> [s.denominator for s in sliding(idler_model().structure)], all(s.ok for s in sliding(idler_model().structure))
    ([0, 0], True)
    """
    from .sliding import filippov_field

    sm, x, n, E, by = _tables(structure)
    out = []
    for e, el in enumerate(structure.elements):
        d, dd = deflection(structure, e, x)
        Fa = by[tuple("0" for _ in range(E))].field
        Fb = by[tuple("+" if i == e else "0" for i in range(E))].field
        lv = list(el.direction)
        nrm = sp.Matrix(lv + [0] * n)
        sub = on_boundary(structure, e, el.gap_drive, x)
        fa, fb = Fa.subs(sub), Fb.subs(sub)
        num = sp.expand((nrm.T * fa)[0, 0])
        den = sp.expand((nrm.T * (fa - fb))[0, 0])
        # perturbed boundary delta_e + delta delta_e' = b+: solve for the first coordinate in l_e
        psub = on_boundary(structure, e, el.gap_drive - delta * dd, x)
        npert = sp.Matrix(lv + [delta * c for c in lv])
        fa, fb = Fa.subs(psub), Fb.subs(psub)
        lam = sp.cancel(sp.expand((npert.T * fa)[0, 0]) / sp.expand((npert.T * (fa - fb))[0, 0]))
        F0 = filippov_field(lam, fa, fb)
        acc = sp.cancel(sp.together(sum((lv[j] * F0[n + j] for j in range(n)), sp.Integer(0))))
        ok = sp.cancel(acc + dd / delta) == 0 and den == 0
        out.append(ElementSliding(e, num, den, lam, acc, ok))
    return tuple(out)
