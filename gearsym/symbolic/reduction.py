"""From the two-gear torsional equations (3)-(4) to the dimensionless model (7)-(8), by SymPy.

Step 1 (:func:`relative_reduction`): with ``x = R_p theta_p - R_g theta_g - e(t)`` the two
equations (3)-(4) are solved for the angular accelerations and combined into
``x'' = R_p theta_p'' - R_g theta_g'' - e''``.  The result is the relative-coordinate equation (5)

    m_e x'' + c x' + k(t) f(x) = F_av + F_e,

and ``m_e``, ``F_av`` and ``F_e`` are *read off* the derived expression (they are not typed):
``m_e`` is the factor that turns the damping coefficient into ``c``, ``F_e`` collects the
``e''`` term and ``F_av`` the constant remainder.  The same step with the paper's printed eq. (4)
(``theta_p''`` instead of ``theta_p'`` inside the damping bracket) leaves ``theta_g`` in the
equation: it does not close in ``x`` (see :mod:`gearsym.symbolic.corrections`).

Step 2 (:func:`nondimensional_reduction`): mesh stiffness and transmission error with ``N``
harmonics of the mesh frequency (eq. (2), phase corrected)

    k(t) = k_0 + sum_m kappa_m cos(m omega_h t + psi_m),  e(t) = sum_m e_m cos(m omega_h t + phi_m),

the scalings ``tau = omega_0 t``, ``x = b u`` and the definitions ``omega_0 = sqrt(k_0/m_e)``,
``xi = c / (2 sqrt(m_e k_0))``, ``omega = omega_h/omega_0``, ``f_av = F_av/(b k_0)``,
``f_e,m = e_m/b``, ``k_m = kappa_m/k_0`` are substituted into (5); SymPy's simplification leaves

    u'' + 2 xi u' + (1 + sum_m k_m cos(m omega t + psi_m)) f(u) = f_av + sum_m m^2 f_e,m omega^2 cos(m omega t + phi_m),

i.e. eq. (7) for ``N = 1`` (the paper's (6) has ``psi_1 = 0``).  The dimensionless fields of the
three regions derived from it equal :data:`gearsym.symbolic.paper.REGIONS` ``[r].field``.

The dimensional time of (3)-(5) is the symbol ``t`` of :mod:`~gearsym.symbolic.paper`; the
dimensionless time is ``tau`` until the last step, where it is renamed ``t`` (the paper's
"replacing tau with t").
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from . import paper as M

# ---------------------------------------------------------------------------------------------
# Dimensional symbols of eqs. (3)-(6).
t = M.t
tau = sp.Symbol("tau", real=True)
I_p, I_g, R_p, R_g = sp.symbols("I_p I_g R_p R_g", positive=True)
T_p, T_g = sp.symbols("T_p T_g", real=True)
c = sp.Symbol("c", nonnegative=True)
theta_p = sp.Function("theta_p", real=True)
theta_g = sp.Function("theta_g", real=True)
#: Unknown functions of eqs. (3)-(5): stiffness k(t), transmission error e(t), backlash f(x).
k = sp.Function("k", real=True)
e = sp.Function("e", real=True)
f = sp.Function("f", real=True)
x = sp.Function("x", real=True)
#: Symbols of eq. (5) and of the scaling: effective mass, mean stiffness, half backlash, load.
m_e, k0, b = sp.symbols("m_e k_0 b", positive=True)
F_av = sp.Symbol("F_av", real=True)
omega_h = sp.Symbol("omega_h", positive=True)
omega_0 = sp.Symbol("omega_0", positive=True)
#: The dimensionless displacement u(tau) and the unit dead zone f(u) as an unknown function.
U = sp.Function("u", real=True)
f_hat = sp.Function("f", real=True)


def torsional_equations(printed: bool = False) -> tuple[sp.Eq, sp.Eq]:
    """The equations of motion (3) and (4) of pinion and gear.

    (3)  I_p theta_p'' + c R_p [R_p theta_p' - R_g theta_g' - e'] + k(t) R_p f(R_p theta_p - R_g theta_g - e) = T_p
    (4)  I_g theta_g'' - c R_g [R_p theta_p' - R_g theta_g' - e'] - k(t) R_g f(...) = -T_g

    Parameters
    ----------
    printed : if True, eq. (4) as the paper prints it, with ``theta_p''`` (not ``theta_p'``) in
        the damping bracket.

    Returns
    -------
    (eq3, eq4) as :class:`sympy.Eq`.

    >>> eq3, eq4 = torsional_equations()
    >>> eq4.rhs
    -T_g
    """
    rel = R_p * theta_p(t) - R_g * theta_g(t) - e(t)
    bracket3 = R_p * theta_p(t).diff(t) - R_g * theta_g(t).diff(t) - e(t).diff(t)
    first = theta_p(t).diff(t, 2) if printed else theta_p(t).diff(t)
    bracket4 = R_p * first - R_g * theta_g(t).diff(t) - e(t).diff(t)
    eq3 = sp.Eq(I_p * theta_p(t).diff(t, 2) + c * R_p * bracket3 + k(t) * R_p * f(rel), T_p)
    eq4 = sp.Eq(I_g * theta_g(t).diff(t, 2) - c * R_g * bracket4 - k(t) * R_g * f(rel), -T_g)
    return eq3, eq4


@dataclass(frozen=True)
class RelativeReduction:
    """Result of :func:`relative_reduction` (eq. (5)).

    Attributes
    ----------
    eq3, eq4 : the equations used.
    xdd : the derived expression for x'' (in x, x', f(x), k, e'' when the reduction closes).
    closed : True when ``xdd`` no longer contains theta_p or theta_g.
    m_e, F_av, F_e : derived effective mass, mean load and transmission-error force (None when
        the reduction does not close).
    equation : eq. (5) ``m_e x'' + c x' + k f(x) = F_av + F_e`` with the derived expressions.
    residual : ``m_e (x'' - xdd)`` minus ``lhs - rhs`` of (5), simplified (0 when (5) holds).
    """

    eq3: sp.Eq
    eq4: sp.Eq
    xdd: sp.Expr
    closed: bool
    m_e: sp.Expr | None
    F_av: sp.Expr | None
    F_e: sp.Expr | None
    equation: sp.Eq | None
    residual: sp.Expr | None


@lru_cache(maxsize=2)
def relative_reduction(printed: bool = False) -> RelativeReduction:
    """Derive the relative-coordinate equation (5) from (3)-(4) with x = R_p theta_p - R_g theta_g - e(t).

    (3) and (4) are solved (``sp.solve``) for theta_p'' and theta_g''; ``x'' = R_p theta_p'' -
    R_g theta_g'' - e''`` is expressed in x by substituting ``theta_p = (x + R_g theta_g + e)/R_p``.
    Then ``m_e = -c / [coefficient of x']``, ``F_e = m_e [coefficient of e''] e''`` and
    ``F_av = m_e [x-independent remainder]``.

    Parameters
    ----------
    printed : use the paper's printed eq. (4) (theta_p'' in the bracket) instead of the corrected one.

    Returns
    -------
    :class:`RelativeReduction`.

    >>> r = relative_reduction()
    >>> sp.simplify(r.m_e - I_p*I_g/(I_g*R_p**2 + I_p*R_g**2))
    0
    """
    eq3, eq4 = torsional_equations(printed)
    acc_p, acc_g = theta_p(t).diff(t, 2), theta_g(t).diff(t, 2)
    sol = sp.solve([eq3, eq4], [acc_p, acc_g], dict=True)[0]
    xdd = R_p * sol[acc_p] - R_g * sol[acc_g] - e(t).diff(t, 2)
    theta_p_of_x = (x(t) + R_g * theta_g(t) + e(t)) / R_p
    xdd = sp.expand(sp.simplify(xdd.subs(theta_p(t), theta_p_of_x).doit()))
    closed = not (xdd.has(theta_g) or xdd.has(theta_p))
    if not closed:
        return RelativeReduction(eq3, eq4, xdd, False, None, None, None, None, None)
    xd, edd, fx = x(t).diff(t), e(t).diff(t, 2), f(x(t))
    a_damp = xdd.coeff(xd)
    a_e = xdd.coeff(edd)
    mass = sp.factor(sp.simplify(-c / a_damp))
    force_e = sp.simplify(mass * a_e) * edd
    rest = sp.expand(xdd - a_damp * xd - a_e * edd - xdd.coeff(k(t) * fx) * k(t) * fx)
    load = sp.factor(sp.simplify(mass * rest))
    lhs = mass * x(t).diff(t, 2) + c * xd + k(t) * fx
    equation = sp.Eq(lhs, load + force_e)
    residual = sp.simplify(mass * (x(t).diff(t, 2) - xdd) - (lhs - load - force_e))
    return RelativeReduction(eq3, eq4, xdd, True, mass, load, force_e, equation, residual)


# ---------------------------------------------------------------------------------------------
# Step 2: harmonics, scaling, dimensionless groups.


@dataclass(frozen=True)
class Harmonics:
    """Symbols of an N-harmonic stiffness and transmission error (eq. (2)).

    ``kappa[m-1], psi[m-1]``: dimensional stiffness amplitude and phase of harmonic m;
    ``e_amp[m-1], e_phase[m-1]``: transmission-error amplitude and phase;
    ``k_dimless[m-1] = kappa_m/k_0`` and ``f_e_dimless[m-1] = e_m/b`` their dimensionless
    counterparts.  For m = 1 these are the model's ``k1``, ``f_e`` and ``phi``.
    """

    N: int
    kappa: tuple[sp.Symbol, ...]
    psi: tuple[sp.Symbol, ...]
    e_amp: tuple[sp.Symbol, ...]
    e_phase: tuple[sp.Symbol, ...]
    k_dimless: tuple[sp.Symbol, ...]
    f_e_dimless: tuple[sp.Symbol, ...]


def harmonics(N: int) -> Harmonics:
    """The symbols of :class:`Harmonics` for ``N >= 1`` harmonics.

    >>> harmonics(2).k_dimless
    (k1, k2)
    """
    if not isinstance(N, int) or isinstance(N, bool) or N < 1:
        raise ValueError(f"N={N!r}: the number of harmonics must be an integer >= 1")
    r = range(1, N + 1)
    kappa = tuple(sp.Symbol(f"kappa_{m}", nonnegative=True) for m in r)
    psi = tuple(sp.Symbol(f"psi_{m}", real=True) for m in r)
    e_amp = tuple(sp.Symbol("e_m" if m == 1 else f"e_{m}", real=True) for m in r)
    e_phase = tuple(M.phi if m == 1 else sp.Symbol(f"phi_{m}", real=True) for m in r)
    k_dl = tuple(M.k1 if m == 1 else sp.Symbol(f"k{m}", nonnegative=True) for m in r)
    f_dl = tuple(M.f_e if m == 1 else sp.Symbol(f"f_e{m}", real=True) for m in r)
    return Harmonics(N, kappa, psi, e_amp, e_phase, k_dl, f_dl)


def mesh_stiffness(N: int = 1, time: sp.Expr = t) -> sp.Expr:
    """Dimensional mesh stiffness k(t) = k_0 + sum_{m=1}^N kappa_m cos(m omega_h t + psi_m), eq. (2) corrected.

    >>> mesh_stiffness(1)
    k_0 + kappa_1*cos(omega_h*t + psi_1)
    """
    H = harmonics(N)
    return k0 + sum(H.kappa[m - 1] * sp.cos(m * omega_h * time + H.psi[m - 1]) for m in range(1, N + 1))


def transmission_error(N: int = 1, time: sp.Expr = t) -> sp.Expr:
    """Static transmission error e(t) = sum_{m=1}^N e_m cos(m omega_h t + phi_m) (eq. (6) for N = 1).

    >>> transmission_error(1)
    e_m*cos(omega_h*t + phi)
    """
    H = harmonics(N)
    return sum(H.e_amp[m - 1] * sp.cos(m * omega_h * time + H.e_phase[m - 1]) for m in range(1, N + 1))


def dimensional_dead_zone(X: sp.Expr) -> sp.Piecewise:
    """Backlash function of half-gap b: X - b for X >= b, 0 for |X| < b, X + b for X <= -b.

    >>> dimensional_dead_zone(3*b)
    2*b
    """
    return sp.Piecewise((X - b, X >= b), (X + b, X <= -b), (0, True))


def scaled_dead_zone() -> sp.Piecewise:
    """``f_b(b u) / b`` with conditions solved for u: the unit dead zone f(u) of eq. (8).

    >>> scaled_dead_zone()
    Piecewise((x1 - 1, x1 >= 1), (x1 + 1, x1 <= -1), (0, True))
    """
    u = M.x1
    s = sp.piecewise_fold(dimensional_dead_zone(b * u) / b)
    pieces = []
    for expr, cond in s.args:
        if cond is not sp.true:
            cond = sp.solve_univariate_inequality(cond, u, relational=True)
        pieces.append((sp.simplify(expr), cond))
    return sp.Piecewise(*pieces)


#: Definitions of the dimensionless groups (Section 2 of the paper), as substitutions.
def _group_substitutions(H: Harmonics) -> dict[sp.Symbol, sp.Expr]:
    subs = {
        c: 2 * M.xi * sp.sqrt(m_e * k0),
        omega_h: M.omega * sp.sqrt(k0 / m_e),
        F_av: M.f_av * b * k0,
    }
    for m in range(H.N):
        subs[H.kappa[m]] = H.k_dimless[m] * k0
        subs[H.e_amp[m]] = H.f_e_dimless[m] * b
    return subs


@dataclass(frozen=True)
class NondimensionalReduction:
    """Result of :func:`nondimensional_reduction` (eqs. (7)-(8)).

    Attributes
    ----------
    N : number of harmonics.
    harmonics : the :class:`Harmonics` symbols.
    dimensional : eq. (5) with the N-harmonic k(t), e(t) inserted (dimensional time t).
    scaled : the same after ``x = b u(tau)``, ``t = tau/omega_0`` and division by ``b k_0``.
    definitions : the group definitions used as ``Eq(group, expression)``.
    equation : the dimensionless equation ``u'' + 2 xi u' + k(t) f(u) = q(t)`` (time renamed t).
    stiffness, forcing : its k(t) and right-hand side q(t).
    uddot : u'' solved from the equation, in x1 = u, x2 = u', f(x1).
    """

    N: int
    harmonics: Harmonics
    dimensional: sp.Eq
    scaled: sp.Expr
    definitions: tuple[sp.Eq, ...]
    equation: sp.Eq
    stiffness: sp.Expr
    forcing: sp.Expr
    uddot: sp.Expr


@lru_cache(maxsize=8)
def nondimensional_reduction(N: int = 1, paper_stiffness_phase: bool = True) -> NondimensionalReduction:
    """Derive the dimensionless equation (7) with N harmonics from the derived eq. (5).

    Parameters
    ----------
    N : number of harmonics of k(t) and e(t) (eq. (2)); N = 1 is the paper's case (6).
    paper_stiffness_phase : set the stiffness phases psi_m to 0 as the paper's (6) does (the
        model's k(t) = 1 + k1 cos(omega t)); False keeps them.

    Returns
    -------
    :class:`NondimensionalReduction`; its ``forcing`` is ``f_av + sum m^2 f_e,m omega^2 cos(m omega t + phi_m)``.

    >>> r = nondimensional_reduction(1)
    >>> sp.simplify(r.forcing - M.forcing)
    0
    """
    H = harmonics(N)
    red = relative_reduction()
    F_e_per_mass = sp.simplify(red.F_e / red.m_e)  # = -e''(t)
    lhs5 = m_e * x(t).diff(t, 2) + c * x(t).diff(t) + k(t) * f(x(t))
    rhs5 = F_av + m_e * F_e_per_mass
    stiff = mesh_stiffness(N)
    if paper_stiffness_phase:
        stiff = stiff.subs({p: 0 for p in H.psi})
    err = transmission_error(N)
    dimensional = sp.Eq(
        lhs5.subs(k(t), stiff),
        rhs5.subs(e(t), err).doit(),
    )
    # x(t) = b u(omega_0 t); then t = tau / omega_0 (chain rule done by SymPy).
    expr = (dimensional.lhs - dimensional.rhs).subs(x(t), b * U(omega_0 * t)).doit()
    expr = expr.subs(t, tau / omega_0).doit()
    # f(b u) = b f(u): the dead zone of half-gap b scaled (checked by scaled_dead_zone()).
    expr = expr.subs(f(b * U(tau)), b * f_hat(U(tau)))
    scaled = sp.expand(expr / (b * k0))
    definitions = (
        sp.Eq(omega_0, sp.sqrt(k0 / m_e)),
        sp.Eq(M.xi, c / (2 * sp.sqrt(m_e * k0))),
        sp.Eq(M.omega, omega_h / omega_0),
        sp.Eq(M.f_av, F_av / (b * k0)),
        *(sp.Eq(H.f_e_dimless[m], H.e_amp[m] / b) for m in range(N)),
        *(sp.Eq(H.k_dimless[m], H.kappa[m] / k0) for m in range(N)),
    )
    dimless = sp.expand(scaled.subs(omega_0, sp.sqrt(k0 / m_e)).subs(_group_substitutions(H)))
    dimless = sp.expand(sp.simplify(dimless))
    u2 = U(tau).diff(tau, 2)
    uddot = sp.solve(dimless, u2)[0]
    fu = f_hat(U(tau))
    stiffness = sp.expand(-uddot.coeff(fu))
    rest = sp.expand(uddot + stiffness * fu)
    forcing = sp.expand(rest.subs(U(tau).diff(tau), 0))
    damping = sp.expand(rest - forcing)
    to_t = {tau: t}
    stiffness, forcing = stiffness.subs(to_t), forcing.subs(to_t)
    ud, uu = U(t).diff(t), U(t)
    equation = sp.Eq(ud.diff(t) - damping.subs(to_t).subs(U(tau).diff(tau), ud) + stiffness * f_hat(uu), forcing)
    state = {U(tau).diff(tau): M.x2}
    uddot_state = uddot.subs(state).subs(U(tau), M.x1).subs(to_t)
    return NondimensionalReduction(
        N, H, dimensional, scaled, definitions, equation, stiffness, forcing, uddot_state
    )


def region_fields(N: int = 1, paper_stiffness_phase: bool = True) -> tuple[sp.Matrix, ...]:
    """Fields F^(r) = (x2, u'') of D1, D2, D3 from the derived dimensionless equation (eq. (22)).

    In region D_r the unit dead zone f(x1) is replaced by its branch (x1 - 1, 0, x1 + 1), the
    branches of :func:`scaled_dead_zone`.

    >>> F = region_fields(1)
    >>> sp.simplify(F[1] - M.REGIONS[1].field)
    Matrix([
    [0],
    [0]])
    """
    red = nondimensional_reduction(N, paper_stiffness_phase)
    branches = [expr for expr, _ in scaled_dead_zone().args]  # (x1-1, x1+1, 0)
    by_region = (branches[0], branches[2], branches[1])
    out = []
    for br in by_region:
        acc = red.uddot.subs(f_hat(M.x1), br)
        out.append(sp.Matrix([M.x2, sp.expand(acc)]))
    return tuple(out)


def fields_match_model() -> tuple[bool, list[sp.Matrix]]:
    """Whether the derived N = 1 fields equal ``model.REGIONS[r].field`` for r = 1, 2, 3.

    Returns ``(all zero, [simplified differences])``.

    >>> fields_match_model()[0]
    True
    """
    diffs = [sp.simplify(F - R.field) for F, R in zip(region_fields(1), M.REGIONS)]
    return all(d == sp.zeros(2, 1) for d in diffs), diffs
