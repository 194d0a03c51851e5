"""The Liouville invariant of a model with saltation: det M = exp(int tr A dt) * prod det S_i.

For the tangent flow of a piecewise-linear model the determinant of the fundamental matrix
obeys Liouville's formula ``d/dt det Y = tr A_r(t) det Y`` inside region r, and jumps by
``det S`` at a crossing, with the saltation matrix (general formula)

    S = I + (F+ - F-) grad(h)^T / (grad(h) . F-),

F- and F+ the fields before and after the crossing evaluated at the crossing point
(:mod:`gearsym.symbolic.crossing`).  This module derives with SymPy, for any model, ``tr A_r`` per
region and ``det S`` per boundary subset; :mod:`gearsym.numeric.engine.liouville` evaluates the
invariant along a recorded trajectory piece (its crossings).  For the paper's model
``tr A_r = -2 xi`` in every region and ``S = I``: ``det M = exp(-2 xi t)``; with damping only in
contact ``tr A = -2 xi`` in contact, 0 in the gap, and ``S`` is a shear with ``det S = 1``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, Callable

from ..model.spec import Structure
from .crossing import boundary_saltation

if TYPE_CHECKING:
    import sympy as sp


def symbolic_model(structure):
    """:func:`gearsym.symbolic.regions.symbolic_model` (imported on use: it needs SymPy)."""
    from .regions import symbolic_model as derive

    return derive(structure)


def saltation_matrix(structure: Structure, subset: str) -> sp.Matrix:
    """S of a boundary subset: for one coordinate the general formula on its boundary
    (:func:`gearsym.symbolic.crossing.boundary_saltation`); for n > 1 the element crossing's matrix
    of :func:`gearsym.symbolic.nd.crossings` (the other elements in their gaps; the jump, hence S,
    does not depend on their branches).

    >>> from gearsym.model import paper_model
    >>> saltation_matrix(paper_model().structure, "dD21")
    Matrix([
    [1, 0],
    [0, 1]])
    """
    if structure.n > 1:
        from .nd import crossings

        return next(c.S for c in crossings(structure) if c.name == subset)
    return boundary_saltation(structure, subset)


@dataclass(frozen=True)
class Liouville:
    """Derived pieces of the invariant: ``trace[r]`` = tr A_r (SymPy), ``det_s[code]`` = det S.

    ``uniform``: tr A is one constant (of the parameters) in every region and every det S = 1,
    so log det = tr A * duration; ``constant[r]``: tr A_r depends on neither t nor the state.
    """

    trace: tuple[sp.Expr, ...]
    det_s: dict[int, sp.Expr]
    trace_fn: tuple[Callable, ...]
    det_fn: dict[int, Callable]
    uniform: bool = False
    constant: tuple[bool, ...] = ()


@lru_cache(maxsize=32)
def liouville(structure: Structure) -> Liouville:
    """tr A_r per region and det S per subset code, derived and lambdified (args: t, x1 .. x2n, p).

    For n > 1, det S is taken by the matrix determinant lemma, ``det(I + u v^T) = 1 + v^T u``
    (S - I has rank one): ``det S = 1 + grad h . (F+ - F-) / (grad h . F-)``, exact, and no
    2n x 2n symbolic determinant.

    >>> from gearsym.model import gear_model
    >>> L = liouville(gear_model(damping="contact").structure)
    >>> L.trace, sorted(set(L.det_s.values()))
    ((-2*xi, 0, -2*xi), [1])
    """
    restored = structure.__dict__.get("_restore")
    if restored is not None:  # a structure from the store of compiled models: its entry has it
        return restored.liouville(structure)
    return derive_liouville(structure)


def derive_liouville(structure: Structure) -> Liouville:
    """The :class:`Liouville` pieces of ``structure`` derived with SymPy (what :func:`liouville`
    returns for a structure not restored from the store)."""
    import sympy as sp

    sm = symbolic_model(structure)
    args = (sm.t, *sm.x, *structure.symbols)
    if structure.n > 1:  # the n-D layer's (same definitions, computed per element crossing)
        from .nd import crossings, liouville_rates

        trace = liouville_rates(structure)[0]
        det_s = {c.code: c.det for c in crossings(structure)}
    else:
        trace = tuple(sp.simplify(r.jacobian.trace()) for r in sm.regions)
        det_s = {ss.code: sp.simplify(saltation_matrix(structure, ss.name).det()) for ss in sm.subsets}
    tfn = tuple(sp.lambdify(args, tr, modules="math") for tr in trace)
    dfn = {c: sp.lambdify(args, d, modules="math") for c, d in det_s.items()}
    uniform = (len(set(trace)) == 1 and not trace[0].free_symbols - set(structure.symbols)
               and all(d == 1 for d in det_s.values()))
    constant = tuple(not tr.has(sm.t) and not any(tr.has(x) for x in sm.x) for tr in trace)
    return Liouville(trace, det_s, tfn, dfn, uniform, constant)


