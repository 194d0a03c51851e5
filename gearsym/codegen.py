"""The one code-generation boundary: a model's SymPy tables -> numeric callables.

Nothing else in gearsym calls :func:`sympy.lambdify` on model equations.  For a
:class:`~gearsym.model.Structure` with parameters ``p = (p_1 .. p_P)`` (its fixed order, for the
paper ``(xi, k1, omega, f_e, f_av, phi)``) and state ``x = (x_1 .. x_2n)`` every generated
function has the argument order written in its docstring::

    fields[r](t, x_1 .. x_2n, p_1 .. p_P) -> (F_1 .. F_2n)          region r = 0 .. R-1
    jacobians[r](t, x.., p..) -> 2n x 2n nested list
    mp_fields[r](t, x.., p..) -> the field with mpmath
    coefficients(p..) -> (A, W)              the linear-harmonic split
    jump_coefficients(p..) -> (JV, J0)       the field jump on each boundary
    boundary_values(p..) -> (b_0 .. b_{R-2})  boundary values of u, from the top (n = 1)

where the *linear-harmonic split* is derived symbolically from the fields: in region r,

    F^(r)(t, x) = sum_q beta_q(t) (A[r, q] @ x + W[r, q]),
    beta = (1, cos(omega t), sin(omega t), cos(2 omega t), sin(2 omega t), .., sin(H omega t)),

``A`` of shape (R, Q, 2n, 2n), ``W`` of shape (R, Q, 2n), Q = 2H + 1.  The numeric propagator
engine is built on that split; :func:`harmonic_split` checks it exactly when it is generated.
The jump of the field across boundary b (between region b above and b + 1 below), evaluated on
it, is ``F^(b) - F^(b+1) = sum_q beta_q(t) (JV[b, q] x2 + J0[b, q])`` (n = 1); it is zero for a
continuous field (the paper's) and gives the saltation matrices otherwise.  Generation uses
``cse=True`` (common subexpressions once).  ``table_parameters`` are the indices of the
parameters A depends on (with omega): the propagator tables depend on those alone.

The input is a model's symbolic tables (:class:`~gearsym.symbolic.regions.SymbolicModel`,
:func:`generate`); :func:`compile_model` derives them from a structure.  A structure restored from
the on-disk store of compiled models (:mod:`gearsym.store`) carries its own restorer (the
structure's ``_restore``, put there by the store), which builds the compiled model from the
generated source the entry holds, with no SymPy: this module never imports the store, the model
forms or the paper's symbols.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from .model.convert import as_model
from .model.spec import Structure

if TYPE_CHECKING:
    import sympy as sp

    from .symbolic.regions import SymbolicModel


def basis(omega: sp.Expr, t: sp.Symbol, H: int) -> tuple[sp.Expr, ...]:
    """(1, cos(omega t), sin(omega t), .., cos(H omega t), sin(H omega t))."""
    import sympy as sp

    out: list[sp.Expr] = [sp.Integer(1)]
    for m in range(1, H + 1):
        out += [sp.cos(m * omega * t), sp.sin(m * omega * t)]
    return tuple(out)


def harmonic_split(expr: sp.Expr, omega: sp.Expr, t: sp.Symbol, H: int = 1,
                   simplify: bool = True) -> tuple[sp.Expr, ...]:
    """Coefficients (c_0, c_1, s_1, .., c_H, s_H) of ``expr`` over :func:`basis`.

    Every ``cos(m omega t + beta)`` and ``sin(m omega t + beta)`` with integer ``1 <= m <= H`` is
    expanded by the addition theorem; what is left must be free of t and linear in the basis, or a
    ValueError says why (the propagator engine would be wrong).  The split is verified exactly.
    With ``simplify=False`` the coefficients are returned expanded (not simplified) and the
    check is by expansion first (what the 3^E regions of an n-coordinate model need: simplify
    costs seconds per entry there).

    >>> import sympy as sp
    >>> a, b, w, t, phi = sp.symbols("a b omega t phi")
    >>> harmonic_split(a + b * w**2 * sp.cos(w * t + phi), w, t)
    (a, b*omega**2*cos(phi), -b*omega**2*sin(phi))
    """
    import sympy as sp

    if not simplify and not sp.sympify(expr).has(t):
        # free of time: the constant term alone (most entries of a 3^E-region model)
        return (sp.expand(expr),) + (sp.Integer(0),) * (2 * H)
    C = [sp.Dummy(f"c{m}") for m in range(H + 1)]
    S = [sp.Dummy(f"s{m}") for m in range(H + 1)]
    e = sp.expand(expr)
    rep = {}
    for f in e.atoms(sp.cos, sp.sin):
        arg = sp.expand(f.args[0])
        if not arg.has(t):
            continue
        lin = sp.Poly(arg, t)
        if lin.degree() != 1:
            raise ValueError(f"{f} is not a harmonic of omega t")
        m = sp.simplify(lin.coeff_monomial(t) / omega)
        beta = lin.coeff_monomial(1)
        if m.is_number and m.is_real and float(m) == round(float(m)):
            m = sp.Integer(round(float(m)))  # a float coefficient (element form) of a whole multiple
        if not (m.is_Integer and 1 <= int(m) <= H):
            raise ValueError(f"{f}: frequency {m} omega is not a multiple 1..{H} of omega")
        m = int(m)
        if isinstance(f, sp.cos):
            rep[f] = sp.cos(beta) * C[m] - sp.sin(beta) * S[m]
        else:
            rep[f] = sp.sin(beta) * C[m] + sp.cos(beta) * S[m]
    e = sp.expand(e.xreplace(rep))
    if e.has(t):
        raise ValueError(f"{expr} is not in the span of the harmonics of omega t")
    gens = [g for m in range(1, H + 1) for g in (C[m], S[m])]
    poly = sp.Poly(e, *gens) if gens else None
    if poly is not None and poly.total_degree() > 1:
        raise ValueError(f"{expr} is not linear in the harmonics of omega t")
    out = [poly.coeff_monomial(1) if poly is not None else e]
    for g in gens:
        out.append(poly.coeff_monomial(g))
    B = basis(omega, t, H)
    back = sum((c * b for c, b in zip(out, B)), sp.Integer(0))
    if not simplify:
        diff = sp.expand(sp.expand_trig(sp.expand(back - expr)))
        assert diff == 0 or sp.simplify(diff) == 0
        return tuple(sp.expand(c) for c in out)
    assert sp.simplify(sp.expand_trig(sp.expand(back - expr))) == 0
    return tuple(sp.simplify(c) for c in out)


def _tables(sm: SymbolicModel, H: int) -> tuple[list, list]:
    """Symbolic A (R, Q, 2n, 2n) and W (R, Q, 2n) of the split (module docstring)."""
    om, t = sm.structure.omega, sm.t
    d = len(sm.x)
    Q = 2 * H + 1
    simp = d <= 2
    A = [[[[0] * d for _ in range(d)] for _ in range(Q)] for _ in sm.regions]
    W = [[[0] * d for _ in range(Q)] for _ in sm.regions]
    for r, region in enumerate(sm.regions):
        Ar, br = region.jacobian, region.inhomogeneity
        for i in range(d):
            for j in range(d):
                for q, cq in enumerate(harmonic_split(Ar[i, j], om, t, H, simp)):
                    A[r][q][i][j] = cq
            for q, cq in enumerate(harmonic_split(br[i], om, t, H, simp)):
                W[r][q][i] = cq
    return A, W


def _jumps(sm: SymbolicModel, H: int) -> tuple[list, list]:
    """Symbolic JV, J0 (R-1, Q, 2) of the field jump on each boundary (n = 1)."""
    import sympy as sp

    om, t = sm.structure.omega, sm.t
    x1, x2 = sm.x[0], sm.x[1]
    Q = 2 * H + 1
    JV = [[[0, 0] for _ in range(Q)] for _ in sm.boundaries]
    J0 = [[[0, 0] for _ in range(Q)] for _ in sm.boundaries]
    for b, bd in enumerate(sm.boundaries):
        jump = (sm.region(bd.plus).field - sm.region(bd.minus).field).subs(x1, bd.value)
        for i in range(2):
            e = sp.expand(jump[i])
            cv = e.coeff(x2)
            c0 = sp.expand(e - cv * x2)
            for q, cq in enumerate(harmonic_split(cv, om, t, H)):
                JV[b][q][i] = cq
            for q, cq in enumerate(harmonic_split(c0, om, t, H)):
                J0[b][q][i] = cq
    return JV, J0


class _Generated(tuple):
    """A tuple of generated per-region functions, each lambdified on first use.

    A model with E elements has 3^E regions; most commands use a few of their fields (the
    kernel none), so generation is deferred to the first access of each.
    """

    def __new__(cls, gen: Callable, kind: str, regions):
        self = super().__new__(cls, [None] * len(regions))
        self._gen, self._kind, self._regions, self._done = gen, kind, regions, {}
        return self

    def __getitem__(self, i):
        if isinstance(i, slice):
            return tuple(self[k] for k in range(len(self))[i])
        i = range(len(self))[i]
        if i not in self._done:
            self._done[i] = self._gen(self._kind, self._regions[i])
        return self._done[i]

    def __iter__(self):
        return (self[i] for i in range(len(self)))


def _doc(fn: Callable, text: str) -> Callable:
    fn.__doc__ = text + "\n\n" + (fn.__doc__ or "")
    return fn


@dataclass(frozen=True, eq=False)
class CompiledModel:
    """Numeric callables generated from one structure (signatures in the module docstring).

    The methods take a params-like object (a :class:`~gearsym.model.Model` of this structure or,
    for the paper's structure, a :class:`~gearsym.params.GearParams`).
    """

    structure: Structure
    symbolic: SymbolicModel
    harmonics: int
    fields: tuple[Callable, ...]
    jacobians: tuple[Callable, ...]
    mp_fields: tuple[Callable, ...]
    coefficients: Callable
    jump_coefficients: Callable
    boundary_values: Callable
    table_parameters: tuple[int, ...]
    arg_order: str
    A_symbolic: Any
    W_symbolic: Any
    geometry_values: Callable

    @property
    def dimension(self) -> int:
        """d = 2n, the state dimension."""
        return 2 * self.structure.n

    def geometry(self, params) -> tuple[np.ndarray, np.ndarray]:
        """Numeric element geometry: directions l_e (E, n) and gaps (b+, b-) (E, 2).

        Region ``r`` of an n > 1 model has the branch ``(r // 3^(E-1-e)) % 3`` of element e
        (0 ``+`` contact on the drive side, 1 ``0`` in the gap, 2 ``-`` back side), the order of
        :func:`gearsym.symbolic.regions.symbolic_model`'s product regions.
        """
        L, G = self.geometry_values(*self.values(params))
        return (np.asarray(L, dtype=float).reshape(len(self.structure.element_names), -1),
                np.asarray(G, dtype=float).reshape(-1, 2))

    @property
    def regions(self) -> int:
        """R, the number of regions."""
        return len(self.symbolic.regions)

    def values(self, params) -> tuple[float, ...]:
        """The parameter values of ``params`` in this structure's order."""
        m = as_model(params)
        if m.structure != self.structure:
            raise ValueError(f"params of model {m.structure.name!r} given to the code of "
                             f"model {self.structure.name!r}")
        return m.values

    def field(self, region: int, t, x, params) -> np.ndarray:
        """F^(region)(t, x) for a region index 0 .. R-1."""
        return np.asarray(self.fields[region](t, *x, *self.values(params)), dtype=float)

    def tables(self, params) -> tuple[np.ndarray, np.ndarray]:
        """Numeric (A, W): shapes (R, Q, 2n, 2n) and (R, Q, 2n)."""
        A, W = self.coefficients(*self.values(params))
        return np.asarray(A, dtype=float), np.asarray(W, dtype=float)

    def jump_tables(self, params) -> tuple[np.ndarray, np.ndarray]:
        """Numeric (JV, J0): shapes (R-1, Q, 2) each."""
        JV, J0 = self.jump_coefficients(*self.values(params))
        return np.asarray(JV, dtype=float), np.asarray(J0, dtype=float)

    def bounds(self, params) -> np.ndarray:
        """Boundary values of u from the top, shape (R-1,)."""
        return np.asarray(self.boundary_values(*self.values(params)), dtype=float).reshape(-1)

    def region_index(self, params, u: float) -> int:
        """The region containing u (on a boundary: the one below it)."""
        return int(np.searchsorted(-self.bounds(params), -u, side="right"))

    def accel(self, params, t: float, u: float, v: float, region: int | None = None) -> float:
        """u'' of the field of ``region`` (default: the region containing u) at (t, u, v)."""
        r = self.region_index(params, u) if region is None else region
        return float(self.field(r, t, (u, v), params)[1])

    def subset_accel(self, params, code: int, t: float, v: float, side: str) -> float:
        """u'' on boundary subset ``code`` at (t, v), in its ``"source"`` or ``"target"`` region.

        Downward code 2b goes from region b to b+1, upward 2b+1 from b+1 to b; with a
        discontinuous field (contact damping) the two sides differ.
        """
        b, up = divmod(int(code), 2)
        src, dst = (b + 1, b) if up else (b, b + 1)
        u = float(self.bounds(params)[b])
        return self.accel(params, t, u, v, src if side == "source" else dst)

    def table_key(self, params) -> tuple[float, ...]:
        """The values the propagator tables depend on (A's parameters and omega)."""
        v = self.values(params)
        return tuple(v[i] for i in self.table_parameters)


#: Alias kept for the paper's code: the compiled paper model is a ``NumericSystem``.
NumericSystem = CompiledModel

_CACHE: dict[str, CompiledModel] = {}


def compile_model(structure: Structure) -> CompiledModel:
    """Generate (once per process and structure) the :class:`CompiledModel` of a structure.

    >>> from gearsym.model import gear_model
    >>> cm = compile_model(gear_model(k=[0.06, 0.03]).structure)
    >>> cm.harmonics, cm.regions
    (2, 3)
    """
    hit = _CACHE.get(structure.fingerprint)
    if hit is not None:
        return hit
    restored = structure.__dict__.get("_restore")
    if restored is not None:  # from the store: the entry's generated source, no SymPy
        cm = restored.compiled(structure)
    else:
        cm = derive(structure)
    _CACHE[structure.fingerprint] = cm
    return cm


def derive(structure: Structure) -> CompiledModel:
    """The :class:`CompiledModel` of a structure's symbolic tables, derived with SymPy."""
    from .symbolic.regions import symbolic_model

    return generate(symbolic_model(structure))


def generate(sm: SymbolicModel) -> CompiledModel:
    """Generate the :class:`CompiledModel` of a model's symbolic tables with SymPy (module
    docstring): the symbolic model in, the callables out."""
    import sympy as sp

    structure = sm.structure
    H = structure.harmonics
    P = structure.symbols
    names = ", ".join(structure.parameters)
    xs = ", ".join(str(s) for s in sm.x)
    order = f"(t, {xs}, {names})"
    args = (sm.t, *sm.x, *P)
    def gen(kind: str, region):
        if kind == "field":
            f = sp.lambdify(args, list(region.field), modules="numpy", cse=True)
            return _doc(f, f"F^({region.index}) in {region.name}: field{order} -> (F1..)")
        if kind == "jacobian":
            f = sp.lambdify(args, region.jacobian.tolist(), modules="numpy", cse=True)
            return _doc(f, f"dF^({region.index})/dx: jacobian{order} -> nested list")
        f = sp.lambdify(args, list(region.field), modules="mpmath", cse=True)
        return _doc(f, f"F^({region.index}) with mpmath: field{order} -> (F1..)")

    fields, jacs, mps = (_Generated(gen, kind, sm.regions) for kind in ("field", "jacobian", "mp"))
    A, W = _tables(sm, H)
    coeff = _doc(sp.lambdify(P, [A, W], modules="numpy", cse=True),
                 f"Linear-harmonic split: coefficients({names}) -> (A, W)")
    if structure.n == 1:
        JV, J0 = _jumps(sm, H)
        bv = [b.value for b in sm.boundaries]
    else:
        # n > 1: the engine takes the field jump from the region tables themselves
        # (F^(r') - F^(r) at the crossing point) and the boundaries from the element geometry
        JV, J0, bv = [], [], []
    jump = _doc(sp.lambdify(P, [JV, J0], modules="numpy", cse=True),
                f"Field jump on the boundaries: jump_coefficients({names}) -> (JV, J0)")
    bvals = _doc(sp.lambdify(P, bv, modules="numpy"),
                 f"Boundary values of u from the top: boundary_values({names})")
    geo = [[list(e.direction) for e in structure.elements],
           [[e.gap_drive, e.gap_back] for e in structure.elements]]
    geom = _doc(sp.lambdify(P, geo, modules="numpy"),
                f"Element geometry: geometry({names}) -> (directions (E, n), gaps (E, 2) = (b+, b-))")
    free = set()
    for r in A:
        for q in r:
            for row in q:
                for e in row:
                    free |= sp.sympify(e).free_symbols
    free.add(structure.omega)
    tp = tuple(i for i, s in enumerate(P) if s in free)
    return CompiledModel(structure, sm, H, fields, jacs, mps, coeff, jump,
                         bvals, tp, order, A, W, geom)


def compiled(params) -> CompiledModel:
    """The :class:`CompiledModel` of a params-like object's structure."""
    return compile_model(as_model(params).structure)
