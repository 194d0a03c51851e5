"""The defining systems of the two-parameter curves (:mod:`gearsym.numeric.maps.curves`) as SymPy
objects, and the grazing curve of the paper's form with k1 = 0 derived from its contact field.

The documentation page on curves prints these objects (``sympy.latex``); the numeric solver does
not use them (it evaluates the same conditions on the engine's maps and monodromy matrices).

>>> sorted(defining_systems())
['fold', 'grazing', 'grazing-n', 'ns', 'pd']
>>> linear_grazing_curve()
f_e*omega**2/sqrt(4*omega**2*xi**2 + (omega**2 - 1)**2)
"""

from __future__ import annotations

import sympy as sp

from . import paper as M

#: The symbols of the defining systems: the section state, the two parameters, the period, the
#: section phase theta (grazing), the bordering vectors and the null vector.
x, v = sp.Symbol(r"\mathbf{x}"), sp.Symbol(r"\mathbf{v}")
P, Q, theta, g = sp.symbols("P Q theta g")
d = sp.Symbol("d", positive=True, integer=True)


def defining_systems(model=None) -> dict:
    """``{kind: (equations, unknowns)}`` for ``pd``, ``fold``, ``ns`` and ``grazing``: ``P^k(x) = x``
    with ``g(M + I) = 0`` / ``g(M - I) = 0`` / ``g(M^[2] - I) = 0`` (M^[2] the second compound
    matrix; g from the bordered system
    ``[[A, b], [c^T, 0]] (v, g) = (0, 1)``), or the orbit on the section ``omega t = theta``
    touching the boundary ``u = u_b`` (the model's top boundary) with zero velocity; and
    ``grazing-n``, the same for n coordinates: the state x = (q, q') at t* has the deflection
    ``sum_i l_{e,i} x_i`` of element e equal to its boundary b and its rate
    ``sum_i l_{e,i} x_{n+i}`` zero."""
    sm = M.resolve(model)
    Pk = sp.Function(r"\mathcal{P}^{k}")
    Pk_theta = sp.Function(r"\mathcal{P}^{k}_{\theta}")
    Mm, Id = sp.MatrixSymbol("M", d, d), sp.Identity(d)
    A, b, cT = sp.symbols("A b c^T", commutative=False)
    bordered = sp.Eq(sp.MatMul(sp.Matrix([[A, b], [cT, 0]]), sp.Matrix([v, g]), evaluate=False),
                     sp.Matrix([0, 1]), evaluate=False)
    orbit = sp.Eq(Pk(x, P, Q), x)
    u_b = sm.boundaries[0].value
    x1, x2 = sm.x
    ts = sp.Symbol("t^*")
    n, i = sp.Symbol("n", positive=True, integer=True), sp.Symbol("i", integer=True)
    le, xs = sp.IndexedBase("l_{e}"), sp.IndexedBase("x")
    out = {
        "pd": ([orbit, sp.Eq(sp.Symbol("A"), Mm + Id, evaluate=False), bordered, sp.Eq(g, 0)], (x, P, Q)),
        "fold": ([orbit, sp.Eq(sp.Symbol("A"), Mm - Id, evaluate=False), bordered, sp.Eq(g, 0)], (x, P, Q)),
        "ns": ([orbit, sp.Eq(sp.Symbol("A"), sp.MatrixSymbol("M^{[2]}", d * (d - 1) / 2, d * (d - 1) / 2)
                             - sp.Identity(d * (d - 1) / 2), evaluate=False),
                bordered, sp.Eq(g, 0)], (x, P, Q)),
        "grazing": ([sp.Eq(Pk_theta(x, P, Q), x), sp.Eq(x1, u_b), sp.Eq(x2, 0),
                     sp.Eq(ts, theta / sp.Symbol("omega"))], (x, theta, P, Q)),
        "grazing-n": ([sp.Eq(Pk_theta(x, P, Q), x), sp.Eq(sp.Sum(le[i] * xs[i], (i, 1, n)), sp.Symbol("b")),
                       sp.Eq(sp.Sum(le[i] * xs[n + i], (i, 1, n)), 0),
                       sp.Eq(ts, theta / sp.Symbol("omega"))], (x, theta, P, Q)),
    }
    return out


def normal_form_coefficients() -> dict:
    """The smooth codimension-two test functions as SymPy objects (the numeric solver,
    :func:`gearsym.numeric.maps.curves.normal_form_coefficient`, evaluates the same expressions with
    B and C from finite differences of the exact map): ``flip`` (Kuznetsov's c, zero at a
    generalized flip), ``fold`` (a, zero at a cusp), ``kappa`` (the NS pair's (mu_1 + mu_2)/2).

    >>> sorted(normal_form_coefficients())
    ['flip', 'fold', 'kappa']
    """
    q, p = sp.symbols("q p", commutative=False)
    B, C = sp.Function("B"), sp.Function("C")
    br = sp.Function(r"\langle p,\cdot\rangle")
    mu1, mu2 = sp.symbols("mu_1 mu_2")
    c = sp.Rational(1, 6) * br(C(q, q, q)) - sp.Rational(1, 2) * br(B(q, sp.Function(r"(M - I)^{-1}")(B(q, q))))
    return {"flip": sp.Eq(sp.Symbol("c"), c, evaluate=False),
            "fold": sp.Eq(sp.Symbol("a"), sp.Rational(1, 2) * br(B(q, q)), evaluate=False),
            "kappa": sp.Eq(sp.Symbol("kappa"), (mu1 + mu2) / 2, evaluate=False)}


def linear_grazing_curve(model=None) -> sp.Expr:
    """f_av on the grazing curve of the permanent-contact orbit with k1 = 0, from the field of the
    region above the top boundary: the linear orbit is ``u0 + Re(C e^{i omega t})`` with ``u0`` the
    static deflection and ``|C| = f_e omega^2 |H(i omega)|``; its minimum ``u0 - |C|`` reaches the
    boundary where this expression equals f_av (the paper: f_e w^2 / sqrt((1 - w^2)^2 + (2 xi w)^2))."""
    sm = M.resolve(model)
    x1, x2 = sm.x
    syms = {s.name: s for s in sm.PARAMS}
    F = sm.regions[0].field[1].subs(syms["k1"], 0)
    a_u, a_v = -sp.diff(F, x1), -sp.diff(F, x2)
    w, fe, fav = syms["omega"], syms["f_e"], syms["f_av"]
    amp = fe * w**2 / sp.sqrt((a_u - w**2) ** 2 + (a_v * w) ** 2)  # |f_e w^2 / (a_u - w^2 + i a_v w)|
    u_b = sm.boundaries[0].value
    u0 = sp.solve(sp.Eq(F.subs({x2: 0, M.t: sp.Symbol("_t")}).subs(syms["f_e"], 0), 0), x1)[0]
    return sp.simplify(sp.solve(sp.Eq(u0 - amp, u_b), fav)[0])
