"""Grazing conditions (19), (32) and the leading term of the discontinuity map near grazing.

Lie derivatives for a time-dependent field ``F(x, t)`` and a boundary ``h(x, t)``:

    L_F h = grad(h) . F + dh/dt,        L_F^2 h = L_F (L_F h).

A point ``(x*, t*)`` of ``h = 0`` is a grazing point of the flow of F when ``L_F h = 0`` and
``L_F^2 h != 0``; ``L_F^2 h > 0`` means h has a local minimum along the orbit, so the flow touches
the boundary from the side ``h > 0`` (region ``plus``), ``L_F^2 h < 0`` from ``h < 0``.  For the
gear pair ``h = x1 -+ 1`` gives ``L_F h = x2`` and, at ``(+-1, 0)``, ``L_F^2 h = q(t) = f_av +
f_e omega^2 cos(omega t + phi)`` in both adjacent regions.  Degenerate grazing, ``q(t) = 0``,
happens for ``phi = +-arccos(-f_av/(f_e omega^2)) - omega t`` (mod 2 pi), which exists only when
``|f_av| <= |f_e| omega^2``.

Discontinuity map (3/2 law): a D2 trajectory whose apex is at ``u = 1 + d`` (``d > 0`` small) at
``t_g`` with ``a = q(t_g) < 0`` spends ``2 sqrt(2 d/|a|)`` in D1, where the extra force
``-k(t) (u - 1)`` changes its velocity by

    Delta v = -k(t_g) (4 sqrt(2)/3) d^{3/2} / sqrt(|a|) + O(d^2),

while the position changes only by ``O(d^2)``: the square-root-type singularity (the paper's
"3/2-type") of the map near grazing.  All of this is computed by :func:`grazing_correction`.

Every function takes a ``model`` (None: the paper's) and derives from its boundaries and fields:
for an asymmetric gap the back boundary is ``u = -backlash_back``, and with several harmonics
``q(t)`` is the model's full right-hand side.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from . import paper as M


def lie_derivative(h: sp.Expr, F: sp.Matrix, state: sp.Matrix = M.STATE, time: sp.Symbol = M.t) -> sp.Expr:
    """L_F h = grad(h) . F + dh/dt for a time-dependent field (the derivative of h along the flow).

    >>> lie_derivative(M.x1 - 1, M.REGIONS[0].field)
    x2
    """
    X = sp.Matrix(state)
    return sp.expand((sp.Matrix([h]).jacobian(X) * sp.Matrix(F))[0, 0] + sp.diff(h, time))


@dataclass(frozen=True)
class GrazingConditions:
    """h, L_F h, L_F^2 h for one boundary and one region's field, and their values at the grazing point."""

    boundary: str
    region: str
    h: sp.Expr
    Lh: sp.Expr
    L2h: sp.Expr
    point: tuple[int, int]
    L2h_at_point: sp.Expr


def grazing_conditions(boundary: str, region: str, model=None) -> GrazingConditions:
    """Conditions (19)/(32) derived for a boundary of the model and an adjacent region.

    The grazing point is ``(u_b, 0)`` with ``u_b`` the boundary's value (paper: ``+1`` for D12,
    ``-1`` for D23; ``-backlash_back`` for an asymmetric gap): there ``h = 0`` and
    ``L_F h = x2 = 0``; ``L_F^2 h`` is evaluated there.  ``model``: None for the paper's.

    >>> g = grazing_conditions("D12", "D1")
    >>> g.Lh, g.L2h_at_point
    (x2, f_av + f_e*omega**2*cos(omega*t + phi))
    """
    return _grazing_conditions(boundary, region, M.resolve(model).structure)


@lru_cache(maxsize=64)
def _grazing_conditions(boundary: str, region: str, structure) -> GrazingConditions:
    sm = M.resolve(structure)
    B = sm.boundary(boundary)
    if region not in (B.plus, B.minus):
        raise ValueError(f"region {region} is not adjacent to boundary {boundary}")
    F = sm.region(region).field
    Lh = lie_derivative(B.h, F, sm.STATE, sm.t)
    L2h = lie_derivative(Lh, F, sm.STATE, sm.t)
    ub = sp.solve(B.h, sm.x[0])[0]
    ub = int(ub) if ub.is_Integer else ub
    at = sp.simplify(L2h.subs({sm.x[0]: ub, sm.x[1]: 0}))
    return GrazingConditions(boundary, region, B.h, Lh, L2h, (ub, 0), at)


def all_grazing_conditions(model=None) -> list[GrazingConditions]:
    """Every (boundary, adjacent region) pair of the model: for the paper D12 with D1, D2; D23 with D2, D3."""
    sm = M.resolve(model)
    out = []
    for B in sm.boundaries:
        for r in (B.plus, B.minus):
            out.append(grazing_conditions(B.name, r, sm))
    return out


def touching_side(boundary: str, L2h_value: float, model=None) -> str:
    """The region from which the flow touches the boundary: ``plus`` side if L_F^2 h > 0, else ``minus``.

    >>> touching_side("D12", -0.01)
    'D2'
    """
    B = M.resolve(model).boundary(boundary)
    if L2h_value == 0:
        raise ValueError("L_F^2 h = 0: degenerate grazing, higher derivatives decide")
    return B.plus if L2h_value > 0 else B.minus


def _first_forcing(model=None) -> tuple[sp.Expr, sp.Expr, sp.Symbol | None]:
    """(B, rest, phase): the forcing q(t) = rest + B cos(m omega t + phase) split at its first harmonic.

    ``phase`` is None when the model has no harmonic forcing or its first phase is not a symbol.
    """
    sm = M.resolve(model)
    s = sm.structure
    if not s.forcing:
        return sp.Integer(0), sm.forcing, None
    f = s.forcing[0]
    B = f.amplitude[0]
    term = B * sp.cos(f.order * s.omega * sm.t + f.phase)
    rest = sp.simplify(sm.forcing - term)
    return B, rest, (f.phase if isinstance(f.phase, sp.Symbol) else None)


def degenerate_grazing_phases(model=None) -> tuple[sp.Expr, ...]:
    """Solutions phi of q(t) = 0 (sorted), for the paper phi = +-arccos(-f_av/(f_e omega^2)) - omega t mod 2 pi.

    ``phi`` is the phase of the model's first forcing harmonic (empty when it has none).

    >>> sols = degenerate_grazing_phases()
    >>> all(sp.simplify(M.forcing.subs(M.phi, s)) == 0 for s in sols)
    True
    """
    return _degenerate_grazing_phases(M.resolve(model).structure)


@lru_cache(maxsize=16)
def _degenerate_grazing_phases(structure) -> tuple[sp.Expr, ...]:
    sm = M.resolve(structure)
    B, rest, phase = _first_forcing(sm)
    if phase is None:
        return ()
    f = structure.forcing[0]
    # rest + B cos(theta) = 0 with theta = m omega t + phi: theta = +-acos(-rest/B) (mod 2 pi)
    theta = f.order * structure.omega * sm.t
    root = sp.acos(-rest / B)
    sols = (root - theta, 2 * sp.pi - root - theta)
    return tuple(sorted((sp.simplify(s) for s in sols), key=sp.default_sort_key))


def degenerate_grazing_existence(model=None) -> sp.Expr:
    """The condition for the arccos of :func:`degenerate_grazing_phases` to be real.

    With ``q(t) = rest(t) + B cos(m omega t + phi)`` it is ``|rest| <= |B|`` (the range of cos);
    for the paper ``rest = f_av``, ``B = f_e omega^2``: ``|f_av| <= |f_e| omega^2``.

    >>> degenerate_grazing_existence()
    Abs(f_av) <= omega**2*Abs(f_e)
    """
    B, rest, _ = _first_forcing(model)
    return sp.Le(sp.simplify(sp.Abs(rest)), sp.simplify(sp.Abs(B)))


# ---------------------------------------------------------------------------------------------
# The general second derivative of (19): derived versus printed.


class Inner(sp.Expr):
    """An unevaluated inner product <a, b> of two vector expressions (for display)."""

    is_commutative = True

    def __new__(cls, a, b):  # noqa: D102 - a plain container
        return sp.Expr.__new__(cls, a, b)

    def _latex(self, printer):
        a, b = self.args
        return r"\left\langle %s,\, %s \right\rangle" % (printer._print(a), printer._print(b))

    def _sympystr(self, printer):
        return "<%s, %s>" % (printer._print(self.args[0]), printer._print(self.args[1]))


#: Matrix symbols of the general formula, n = 2: H_x = dH/dx (1 x 2), H_xx the Hessian,
#: F_x = dF/dx, F_t = dF/dt.
H_x = sp.MatrixSymbol("H_x", 1, 2)
H_xx = sp.MatrixSymbol("H_xx", 2, 2)
F_vec = sp.MatrixSymbol("F", 2, 1)
F_x = sp.MatrixSymbol("F_x", 2, 2)
F_t = sp.MatrixSymbol("F_t", 2, 1)


def second_derivative_printed() -> sp.Expr:
    """The paper's printed eq. (19): <grad H, (dH/dx) F_i> + <(d^2H/dx^2) F_i, F_i> (garbled).

    ``(dH/dx) F_i`` is a scalar, so the first inner product is not even defined; the derived
    formula has ``dF_i/dx`` there and a ``dF_i/dt`` term (the field depends on t).
    """
    return Inner(H_x.T, H_x * F_vec) + Inner(H_xx * F_vec, F_vec)


def second_derivative_derived() -> sp.Expr:
    """d^2/dt^2 H(phi(t)) = <grad H, F_x F + F_t> + <H_xx F, F> for H = H(x), x' = F(x, t).

    Checked against direct differentiation by :func:`check_second_derivative`.
    """
    return Inner(H_x.T, F_x * F_vec + F_t) + Inner(H_xx * F_vec, F_vec)


@lru_cache(maxsize=1)
def check_second_derivative() -> sp.Expr:
    """Differentiate H(y1(t), y2(t)) twice with y' = F(y, t) (generic H, F) and subtract the formula.

    Returns the simplified difference (0).

    >>> check_second_derivative()
    0
    """
    y1, y2 = sp.Function("y1")(M.t), sp.Function("y2")(M.t)
    s1, s2 = sp.symbols("s1 s2")
    H = sp.Function("H")
    F1, F2 = sp.Function("F1"), sp.Function("F2")
    Fy = sp.Matrix([F1(y1, y2, M.t), F2(y1, y2, M.t)])
    ode = {y1.diff(M.t): Fy[0], y2.diff(M.t): Fy[1]}
    d1 = H(y1, y2).diff(M.t).subs(ode)
    d2 = d1.diff(M.t).subs(ode)
    # The formula with explicit matrices at a point (s1, s2, r), then evaluated along the curve.
    r = sp.Symbol("r", real=True)
    S = sp.Matrix([s1, s2])
    Hs = H(s1, s2)
    Fs = sp.Matrix([F1(s1, s2, r), F2(s1, s2, r)])
    Hx = sp.Matrix([Hs]).jacobian(S)
    Hxx = sp.hessian(Hs, S)
    Fx = Fs.jacobian(S)
    Ft = Fs.diff(r)
    formula = (Hx * (Fx * Fs + Ft))[0, 0] + (Fs.T * Hxx * Fs)[0, 0]
    formula = formula.subs({s1: y1, s2: y2, r: M.t}, simultaneous=True)
    return sp.simplify(d2 - formula)


# ---------------------------------------------------------------------------------------------
# Discontinuity map near grazing: the 3/2 law.

d = sp.Symbol("d", positive=True)
a = sp.Symbol("a", negative=True)
k_g = sp.Symbol("k_g", positive=True)
s = sp.Symbol("s", real=True)
t_g = sp.Symbol("t_g", real=True)


@dataclass(frozen=True)
class GrazingCorrection:
    """Leading-order correction of a trajectory grazing D12 into D1 from D2 (see module docstring).

    Attributes
    ----------
    acceleration : u'' at the apex (1 + d, 0) and time t_g from the D2 field: q(t_g) = a.
    expansion : u(t_g + s) - 1 to second order in s: d + a s^2/2 (= d - |a| s^2/2).
    exit_times : the two roots s = -+sqrt(2 d/|a|) of the expansion.
    excursion_time : their difference 2 sqrt(2 d/|a|).
    force : the extra acceleration F^(1)_2 - F^(2)_2 = -k(t)(x1 - 1) frozen at t_g.
    delta_v : integral of the force over the excursion: -k_g (4 sqrt 2/3) d^{3/2}/sqrt|a|.
    delta_u : position correction at the exit, -(8/3) k_g d^2/|a| (higher order).
    coefficient : delta_v / d^{3/2}.
    """

    acceleration: sp.Expr
    expansion: sp.Expr
    exit_times: tuple[sp.Expr, sp.Expr]
    excursion_time: sp.Expr
    force: sp.Expr
    delta_v: sp.Expr
    delta_u: sp.Expr
    coefficient: sp.Expr


def grazing_correction(model=None) -> GrazingCorrection:
    """Derive the 3/2-law correction with sympy.integrate (symbols d > 0, a < 0, k_g = k(t_g) > 0).

    The top boundary (D12, u = b+) of the model, grazed from the gap region below it into the
    contact region above.  The extra force of contact is linear in the state,
    ``-k(t) (x1 - b+) - c x2``; along the excursion ``x1 = b+ + d + a s^2/2``, ``x2 = a s``, the
    damping part integrates to zero over the symmetric excursion, so the law is that of the paper
    for every model of the class.

    >>> g = grazing_correction()
    >>> sp.simplify(g.delta_v + k_g*4*sp.sqrt(2)/3*d**sp.Rational(3, 2)/sp.sqrt(-a))
    0
    """
    return _grazing_correction(M.resolve(model).structure)


@lru_cache(maxsize=16)
def _grazing_correction(structure) -> GrazingCorrection:
    from .saltation import gap_and_contact

    sm = M.resolve(structure)
    x1, x2 = sm.x
    B = sm.boundaries[0]
    gap, contact = gap_and_contact(B.name, sm)
    if contact != B.plus:  # pragma: no cover - the top boundary always has contact above
        raise ValueError(f"boundary {B.name}: no contact region above it")
    ub = B.value
    G2, C2 = sm.region(gap).field[1], sm.region(contact).field[1]
    apex = {x1: ub + d, x2: 0, sm.t: t_g}
    acc = sp.simplify(G2.subs(apex))  # = q(t_g)
    assert sp.simplify(acc - sm.forcing.subs(sm.t, t_g)) == 0
    # Taylor expansion of the reference (gap) orbit about the apex, with q(t_g) named a.
    expansion = (ub + d) - ub + 0 * s + a * s**2 / 2
    roots = tuple(sorted(sp.solve(sp.Eq(expansion, 0), s), key=sp.default_sort_key))
    lo, hi = min(roots, key=lambda r: float(r.subs({d: 1, a: -1}))), max(
        roots, key=lambda r: float(r.subs({d: 1, a: -1}))
    )
    duration = sp.simplify(hi - lo)
    force = sp.simplify(C2 - G2)  # -k(t)(x1 - b+) [- c x2 with contact damping]
    stiff = sp.simplify(-force.diff(x1))
    assert sp.simplify(stiff - sm.stiffness) == 0
    damp = sp.simplify(-force.diff(x2))
    assert sp.simplify(force + stiff * (x1 - ub) + damp * x2) == 0
    # Leading order: k(t) frozen at k_g = k(t_g) over the short excursion.
    force_along = -k_g * expansion - damp * sp.diff(expansion, s)
    dv = sp.simplify(sp.integrate(force_along, (s, lo, hi)))
    du = sp.simplify(sp.integrate((hi - s) * force_along, (s, lo, hi)))
    coef = sp.simplify(dv / d ** sp.Rational(3, 2))
    return GrazingCorrection(acc, expansion, (lo, hi), duration, force, dv, du, coef)


def velocity_correction_coefficient(t_graze: float, params) -> float:
    """Numeric value of delta_v / d^{3/2} = -k(t_g) (4 sqrt 2 / 3) / sqrt(|q(t_g)|) for given parameters.

    Parameters
    ----------
    t_graze : grazing time t_g (dimensionless), where q(t_g) < 0 is required.
    params : a GearParams (the paper's model) or any Model.

    Returns
    -------
    The coefficient as a float (evaluated from the SymPy expression).

    >>> from gearsym.params import GearParams
    >>> p = GearParams(f_av=0.0, f_e=1.0, k1=0.0, omega=1.0)
    >>> round(velocity_correction_coefficient(3.141592653589793, p), 6)   # k = 1, a = -1
    -1.885618
    """
    from ..model.convert import as_model

    model = as_model(params)
    sm = M.resolve(model)
    values = dict(zip(model.structure.symbols, model.values))
    kv = float(sm.stiffness.subs(values).subs(sm.t, t_graze))
    av = float(sm.forcing.subs(values).subs(sm.t, t_graze))
    if not av < 0:
        raise ValueError(f"q(t_g) = {av} must be < 0 for a gap orbit to graze the top boundary from below")
    return float(grazing_correction(model).coefficient.subs({k_g: kv, a: av}))
