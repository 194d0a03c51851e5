"""The one code-generation boundary: SymPy objects of the symbolic layer -> numeric callables.

Nothing else in gearsym calls :func:`sympy.lambdify`.  Every generated function has the fixed
argument order written in its docstring::

    field_r(t, x1, x2, xi, k1, omega, f_e, f_av, phi) -> (F1, F2)         region r = 1, 2, 3
    jacobian_r(t, x1, x2, xi, k1, omega, f_e, f_av, phi) -> ((J11, J12), (J21, J22))
    coefficients(xi, k1, omega, f_e, f_av, phi) -> (A, W)

where the *linear-harmonic split* ``coefficients`` is derived symbolically from the fields: in
region r,

    F^(r)(t, x) = sum_q  beta_q(t) * (A[r, q] @ x + W[r, q]),   beta = (1, cos(omega t), sin(omega t)),

``A`` of shape (3, 3, 2, 2), ``W`` of shape (3, 3, 2).  The numeric propagator engine is built on
that split (it needs the fields' dependence on t only through this basis, which the split
checks when it is generated).  Generation uses ``cse=True`` (common subexpressions once).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np
import sympy as sp

from .symbolic import model as M

ARG_ORDER = "(t, x1, x2, xi, k1, omega, f_e, f_av, phi)"
COEFF_ORDER = "(xi, k1, omega, f_e, f_av, phi)"
BASIS = (sp.Integer(1), sp.cos(M.omega * M.t), sp.sin(M.omega * M.t))


def harmonic_split(expr: sp.Expr) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """Coefficients (c0, cc, cs) with ``expr = c0 + cc cos(omega t) + cs sin(omega t)``.

    Raises ValueError when ``expr`` is not of that form (the propagator engine would be wrong).

    >>> harmonic_split(M.forcing)
    (f_av, f_e*omega**2*cos(phi), -f_e*omega**2*sin(phi))
    """
    c, s = sp.Dummy("c"), sp.Dummy("s")
    e = sp.expand(sp.expand_trig(expr))
    e = e.subs({sp.cos(M.omega * M.t): c, sp.sin(M.omega * M.t): s})
    if e.has(M.t):
        raise ValueError(f"{expr} is not in span(1, cos(omega t), sin(omega t))")
    poly = sp.Poly(e, c, s)
    if poly.total_degree() > 1:
        raise ValueError(f"{expr} is not linear in cos(omega t), sin(omega t)")
    c0 = poly.coeff_monomial(1)
    cc = poly.coeff_monomial(c)
    cs = poly.coeff_monomial(s)
    back = c0 + cc * BASIS[1] + cs * BASIS[2]
    assert sp.simplify(sp.expand_trig(back - expr)) == 0
    return sp.simplify(c0), sp.simplify(cc), sp.simplify(cs)


def linear_harmonic_tables() -> tuple[sp.Array, sp.Array]:
    """Symbolic (A, W) of the split described in the module docstring."""
    A = [[[[0, 0], [0, 0]] for _ in range(3)] for _ in range(3)]
    W = [[[0, 0] for _ in range(3)] for _ in range(3)]
    for r, region in enumerate(M.REGIONS):
        Ar, br = M.linear_split(region)
        for i in range(2):
            for j in range(2):
                for q, cq in enumerate(harmonic_split(Ar[i, j])):
                    A[r][q][i][j] = cq
            for q, cq in enumerate(harmonic_split(br[i])):
                W[r][q][i] = cq
    return sp.Array(A), sp.Array(W)


def boundary_jump_tables() -> tuple[sp.Array, sp.Array]:
    """Symbolic jump of the field across each boundary, evaluated *on* the boundary.

    For boundary ``b`` (0: u = +1 between D1 and D2; 1: u = -1 between D2 and D3) the jump
    ``F^(plus) - F^(minus)`` at ``x1 = +-1`` is written as ``sum_q beta_q(t) (JV[b,q] x2 + J0[b,q])``.
    Both tables simplify to zero for this model (the dead zone is continuous); the kernel uses
    them in the saltation formula so that a model with a discontinuous field works unchanged.
    """
    JV = [[[0, 0] for _ in range(3)] for _ in range(2)]
    J0 = [[[0, 0] for _ in range(3)] for _ in range(2)]
    pairs = ((0, 1, 1), (1, 2, -1))  # (plus region, minus region, boundary value)
    for b, (rp, rm, val) in enumerate(pairs):
        jump = (M.REGIONS[rp].field - M.REGIONS[rm].field).subs(M.x1, val)
        for i in range(2):
            e = sp.expand(jump[i])
            cv = e.coeff(M.x2)
            c0 = sp.expand(e - cv * M.x2)
            for q, cq in enumerate(harmonic_split(cv)):
                JV[b][q][i] = cq
            for q, cq in enumerate(harmonic_split(c0)):
                J0[b][q][i] = cq
    return sp.Array(JV), sp.Array(J0)


@dataclass(frozen=True)
class NumericSystem:
    """Numeric callables generated from the symbolic model (see module docstring for signatures).

    ``fields[r]`` and ``jacobians[r]`` are numpy-vectorised; ``mp_fields[r]`` evaluate with
    mpmath (for the high-precision reference); ``coefficients`` gives the (A, W) tables.
    """

    fields: tuple[Callable, ...]
    jacobians: tuple[Callable, ...]
    mp_fields: tuple[Callable, ...]
    coefficients: Callable
    jump_coefficients: Callable

    def field(self, region: int, t, x, params) -> np.ndarray:
        """F^(region)(t, x) for region index 0, 1, 2 (D1, D2, D3) and a GearParams."""
        p = (params.xi, params.k1, params.omega, params.f_e, params.f_av, params.phi)
        return np.asarray(self.fields[region](t, x[0], x[1], *p), dtype=float)

    def tables(self, params) -> tuple[np.ndarray, np.ndarray]:
        """Numeric (A, W) for a GearParams: shapes (3, 3, 2, 2) and (3, 3, 2)."""
        p = (params.xi, params.k1, params.omega, params.f_e, params.f_av, params.phi)
        A, W = self.coefficients(*p)
        return np.asarray(A, dtype=float), np.asarray(W, dtype=float)

    def jump_tables(self, params) -> tuple[np.ndarray, np.ndarray]:
        """Numeric (JV, J0) of :func:`boundary_jump_tables`: shapes (2, 3, 2) each."""
        p = (params.xi, params.k1, params.omega, params.f_e, params.f_av, params.phi)
        JV, J0 = self.jump_coefficients(*p)
        return np.asarray(JV, dtype=float), np.asarray(J0, dtype=float)


def _doc(fn: Callable, text: str) -> Callable:
    fn.__doc__ = text + "\n\n" + (fn.__doc__ or "")
    return fn


@lru_cache(maxsize=1)
def numeric_system() -> NumericSystem:
    """Generate (once per process) the :class:`NumericSystem` of the gear-pair model.

    >>> ns = numeric_system()
    >>> from gearsym import GearParams
    >>> ns.field(1, 0.0, (0.0, 0.0), GearParams(f_av=0.1, f_e=0.0)).tolist()
    [0.0, 0.1]
    """
    args = (M.t, M.x1, M.x2, *M.PARAMS)
    fields, jacs, mps = [], [], []
    for region in M.REGIONS:
        F = region.field
        J = region.jacobian
        f = sp.lambdify(args, [F[0], F[1]], modules="numpy", cse=True)
        fields.append(_doc(f, f"F^({region.index}) in {region.name}: field{ARG_ORDER} -> (F1, F2)"))
        j = sp.lambdify(args, J.tolist(), modules="numpy", cse=True)
        jacs.append(_doc(j, f"dF^({region.index})/dx: jacobian{ARG_ORDER} -> 2x2 nested list"))
        m = sp.lambdify(args, [F[0], F[1]], modules="mpmath", cse=True)
        mps.append(_doc(m, f"F^({region.index}) with mpmath: field{ARG_ORDER} -> (F1, F2)"))
    A, W = linear_harmonic_tables()
    coeff = sp.lambdify(M.PARAMS, [A.tolist(), W.tolist()], modules="numpy", cse=True)
    coeff = _doc(coeff, f"Linear-harmonic split: coefficients{COEFF_ORDER} -> (A, W)")
    JV, J0 = boundary_jump_tables()
    jump = sp.lambdify(M.PARAMS, [JV.tolist(), J0.tolist()], modules="numpy", cse=True)
    jump = _doc(jump, f"Field jump on the boundaries: jump_coefficients{COEFF_ORDER} -> (JV, J0)")
    return NumericSystem(tuple(fields), tuple(jacs), tuple(mps), coeff, jump)
