"""Geared trains with several clearances, derived by SymPy from their dimensional equations.

Two shipped models (``gearsym/examples/bearing_clearance.toml``, ``gearsym/examples/idler.toml``):

**bearing_clearance** -- a pinion and a gear on bearings with radial clearance (Kahraman & Singh,
J. Sound Vib. 1991).  Dimensional coordinates: the rotations ``theta_p, theta_g`` (inertias
``I_p, I_g``, base radii ``R_p, R_g``) and the bearing displacements ``y_p, y_g`` along the line
of action (masses ``m_p, m_g``).  The mesh deflection along the line of action is
``p = R_p theta_p - R_g theta_g + y_p - y_g - e(t)`` (``e`` the transmission error), the mesh force
``F = c_h p' + k_h(t) g(p; b)`` (``k_h = k_m + k_a cos(omega_h t)``, backlash ``2 b``), the bearing
forces ``F_b = c_b y' + k_b g(y; b_b)`` (radial clearance ``2 b_b``), ``g(s; w)`` the dead zone of
half-width ``w``.  Lagrange's equations with these generalised forces (virtual work), the relative
coordinate ``x = R_p theta_p - R_g theta_g - e`` (the rigid-body rotation drops out), ``x = b u``,
``y = b u_p``, ``tau = omega_0 t`` with ``omega_0 = sqrt(k_m / m_e)`` and the groups

    xi = c_h / (2 sqrt(m_e k_m)),  k1 = k_a / k_m,  omega = omega_h / omega_0,  f_e = E / b,
    f_av = F_av / (b k_m),  mu = m_e / m,  zeta = c_b / (2 m omega_0),  kappa = k_b / (m omega_0^2),
    beta = b_b / b

give (SymPy's simplification; ``delta = u + u_p - u_g``)::

    u'' + F_m = f_av + f_e omega^2 cos(omega t + phi),
    u_p''/mu_p + 2 zeta_p u_p'/mu_p + (kappa_p/mu_p) g(u_p; beta_p) + F_m = 0,
    u_g''/mu_g + 2 zeta_g u_g'/mu_g + (kappa_g/mu_g) g(u_g; beta_g) - F_m = 0,
    F_m = 2 xi delta' + (1 + k1 cos(omega t)) g(delta; 1).

``beta = 0`` (no clearance) makes that bearing a linear spring ``(kappa/mu) u``; as ``kappa ->
infinity`` (rigid bearing) ``u_p, u_g = O(1/kappa)`` and the ``u`` equation becomes the paper's
eq. (7)-(8) (checked in ``tests/model/test_trains.py``).

**idler** -- pinion, idler, gear (inertias ``I_1, I_2, I_3``, base radii ``R_1, R_2, R_3``), two
meshes with backlash at the same mesh frequency: ``p_1 = R_1 theta_1 - R_2 theta_2 - e_1(t)``,
``p_2 = R_2 theta_2 - R_3 theta_3 - e_2(t)``, ``F_i = c_i p_i' + k_i(t) g(p_i; b_i)``,
``k_2(t) = k_m2 + k_a2 cos(omega_h t + psi)`` (a phase between the stiffness variations).  The
three torsional equations, the two relative (mesh) coordinates ``x_i = p_i`` (the rigid-body
rotation removed), steady mean rotation ``T_1/R_1 = T_3/R_3 = F_av``, ``x_i = b_1 u_i``, the
equivalent masses ``m_i = I_i/R_i^2``, ``m_e = m_1 m_2/(m_1 + m_2)``, ``omega_0 = sqrt(k_m1/m_e)``
and the groups ``mu_i = m_e/m_2``, ``mu_g = m_e/m_3`` (so ``m_e/m_1 = 1 - mu_i``),
``kappa = k_m2/k_m1``, ``beta = b_2/b_1``, ``xi_2 = c_2/(2 sqrt(m_e k_m1))``, ``k1_2 = k_a2/k_m2``,
``f_e2 = E_2/b_1`` give::

    u_1'' + F_1 - mu_i F_2 = (1 - mu_i) f_av + f_e omega^2 cos(omega t + phi),
    u_2'' - mu_i F_1 + (mu_i + mu_g) F_2 = mu_g f_av + f_e2 omega^2 cos(omega t + phi_2),
    F_1 = 2 xi u_1' + (1 + k1 cos(omega t)) g(u_1; 1),
    F_2 = 2 xi_2 u_2' + kappa (1 + k1_2 cos(omega t + psi)) g(u_2; beta),

i.e. ``u'' + W F = r`` and, in the model class's form, ``M = W^-1``.

Every :class:`~gearsym.model.spec.Structure` here is *read off* the derived dimensionless
equations by :func:`structure_from_equations` (mass, damping and stiffness matrices, elements,
load, forcing); nothing of it is typed.  :func:`bearing_model` and :func:`idler_model` return the
:class:`~gearsym.model.spec.Model` at the defaults with any values changed.

>>> m = bearing_model(f_av=0.12)
>>> m.structure.n, len(m.structure.elements), m.f_av
(3, 3, 0.12)
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from ..errors import InputError
from .gear import F_AV, F_E, K1, OMEGA, PHI, XI
from .spec import Element, Forcing, Harmonic, Model, Structure
from .symbols import state_symbols
from .symbols import t as _t

t = _t
tau = sp.Symbol("tau", real=True)
#: The dead zone g(s, w) of half-width w (an unknown function until a region fixes its branch).
g = sp.Function("g", real=True)


def dead_zone(s: sp.Expr, w: sp.Expr) -> sp.Piecewise:
    """g(s; w): s - w for s >= w, 0 for |s| < w, s + w for s <= -w.

    >>> dead_zone(sp.Integer(3), sp.Integer(1))
    2
    """
    return sp.Piecewise((s - w, s >= w), (s + w, s <= -w), (0, True))


def scaled_dead_zone(scale: sp.Symbol, s: sp.Symbol, w: sp.Symbol) -> tuple[sp.Piecewise, bool]:
    """``g(scale s; scale w) / scale`` with its conditions solved for s, and whether it is g(s; w).

    The homogeneity g(b s; b w) = b g(s; w) (b > 0) that turns the dimensional clearances into the
    dimensionless ones.

    >>> b, s, w = sp.Symbol("b", positive=True), sp.Symbol("s", real=True), sp.Symbol("w", positive=True)
    >>> scaled_dead_zone(b, s, w)[1]
    True
    """
    folded = sp.piecewise_fold(dead_zone(scale * s, scale * w) / scale)
    pieces = []
    for expr, cond in folded.args:
        if cond is not sp.true:
            cond = sp.solve_univariate_inequality(cond, s, relational=True)
        pieces.append((sp.simplify(expr), cond))
    out = sp.Piecewise(*pieces)
    return out, out == dead_zone(s, w)


def zero_width_dead_zone(s: sp.Symbol) -> tuple[sp.Expr, bool]:
    """g(s; 0) and whether it is s: both outer branches are s and the gap (-0, 0) is empty.

    >>> zero_width_dead_zone(sp.Symbol("s", real=True))
    (s, True)
    """
    w = sp.Symbol("w", nonnegative=True)
    (up, _), (down, _), _ = dead_zone(s, w).args
    ok = up.subs(w, 0) == s and down.subs(w, 0) == s and sp.Interval.open(-w, w).subs(w, 0) == sp.S.EmptySet
    return (s if ok else dead_zone(s, sp.Integer(0))), ok


def _scale_g(expr: sp.Expr, scale: sp.Symbol) -> sp.Expr:
    """Apply g(b s; b w) = b g(s; w) to every g whose arguments carry the factor ``scale``."""
    def rule(*args):
        a, w = (sp.expand(x / scale) for x in args)
        if a.has(scale) or w.has(scale):
            return g(*args)
        return scale * g(a, w)
    return expr.replace(g, rule)


def lagrange_equations(kinetic: sp.Expr, coords: tuple, work: sp.Expr, variations: tuple) -> list[sp.Eq]:
    """Lagrange's equations d/dt dT/dq' - dT/dq = Q, Q_i the coefficient of delta q_i in ``work``.

    ``work`` is the virtual work, linear in the variation symbols ``variations``.

    >>> q = sp.Function("q")(t); dq = sp.Symbol("dq")
    >>> lagrange_equations(q.diff(t)**2 / 2, (q,), -q * dq, (dq,))
    [Eq(Derivative(q(t), (t, 2)), -q(t))]
    """
    out = []
    for q, dq in zip(coords, variations):
        lhs = sp.diff(sp.diff(kinetic, q.diff(t)), t) - sp.diff(kinetic, q)
        out.append(sp.Eq(sp.expand(lhs), sp.expand(work).coeff(dq)))
    return out


def virtual_work(deflections: list[tuple[sp.Expr, sp.Expr]], external: list[tuple[sp.Expr, sp.Expr]],
                 coords: tuple, variations: tuple) -> sp.Expr:
    """delta W = sum external Q dq - sum_k F_k delta p_k, delta p_k = sum_i dp_k/dq_i delta q_i.

    ``deflections``: (force F_k, deflection p_k(q, t)); ``external``: (generalised force, coordinate).
    """
    syms = [sp.Dummy(f"q{i}") for i in range(len(coords))]
    to_sym = dict(zip(coords, syms))
    W = sp.Integer(0)
    for force, p in deflections:
        ps = p.subs(to_sym)
        W -= force * sum((sp.diff(ps, s) * dq for s, dq in zip(syms, variations)), sp.Integer(0))
    for force, q in external:
        W += force * variations[coords.index(q)]
    return W


# ---------------------------------------------------------------------------------------------
# The dimensionless symbols (the names; the paper's six are gearsym.model.gear's).

MU_P, MU_G = sp.symbols("mu_p mu_g", positive=True)
ZETA_P, ZETA_G = sp.symbols("zeta_p zeta_g", nonnegative=True)
KAPPA_P, KAPPA_G = sp.symbols("kappa_p kappa_g", positive=True)
BETA_P, BETA_G = sp.symbols("beta_p beta_g", positive=True)
MU_I = sp.Symbol("mu_i", positive=True)
XI_2 = sp.Symbol("xi_2", nonnegative=True)
K1_2 = sp.Symbol("k1_2", nonnegative=True)
PSI = sp.Symbol("psi", real=True)
KAPPA = sp.Symbol("kappa", positive=True)
BETA = sp.Symbol("beta", positive=True)
F_E2 = sp.Symbol("f_e2", real=True)
PHI_2 = sp.Symbol("phi_2", real=True)
#: The dimensionless mesh forces (symbols until their definitions are substituted).
F_M, F_1, F_2 = sp.symbols("F_m F_1 F_2", real=True)

#: Defaults: the paper's mesh values, f_av = 0.1 and the issue's bearing values.
BEARING_DEFAULTS = {"xi": 0.024, "k1": 0.06, "omega": 0.61, "f_e": 0.25, "f_av": 0.1, "phi": 0.0,
                    "mu_p": 0.5, "zeta_p": 0.05, "kappa_p": 2.0, "beta_p": 0.5,
                    "mu_g": 0.5, "zeta_g": 0.05, "kappa_g": 2.0, "beta_g": 0.5}
#: Defaults of the idler train: the paper's mesh values for mesh 1 but a smaller transmission
#: error f_e = 0.1, mesh 2 alike (f_e2 = 0.25) with its stiffness variation 0.5 rad later, pinion,
#: idler and gear of equal equivalent mass (mu_i = 1/2, mu_g = 1).  Chosen so that the motion from
#: rest settles on a period-1 orbit on which both meshes lose contact once per period (drive-side
#: impacts in both), as a SciPy integration of 500 periods showed when the values were chosen.
IDLER_DEFAULTS = {"xi": 0.024, "k1": 0.06, "omega": 0.61, "f_e": 0.1, "f_av": 0.1, "phi": 0.0,
                  "xi_2": 0.024, "k1_2": 0.06, "psi": 0.5, "kappa": 1.0, "beta": 1.0,
                  "f_e2": 0.25, "phi_2": 0.0, "mu_i": 0.5, "mu_g": 1.0}

#: What each parameter means (the derivation's parameter table and the model file's reference).
MEANINGS = {
    "xi": "mesh damping ratio c_h / (2 sqrt(m_e k_m))", "k1": "mesh stiffness variation k_a / k_m",
    "omega": "mesh frequency omega_h / omega_0", "f_e": "transmission error E / b",
    "f_av": "mean load F_av / (b k_m)", "phi": "transmission-error phase (rad)",
    "mu_p": "mass ratio m_e / m_p (pinion bearing)", "mu_g": "mass ratio m_e / m (gear)",
    "zeta_p": "bearing damping c_bp / (2 m_p omega_0)", "zeta_g": "bearing damping c_bg / (2 m_g omega_0)",
    "kappa_p": "bearing stiffness k_bp / (m_p omega_0^2)", "kappa_g": "bearing stiffness k_bg / (m_g omega_0^2)",
    "beta_p": "bearing clearance b_bp / b (0: no clearance, a linear spring)",
    "beta_g": "bearing clearance b_bg / b (0: no clearance, a linear spring)",
    "mu_i": "mass ratio m_e / m_2 (idler), in (0, 1)", "xi_2": "mesh-2 damping c_2 / (2 sqrt(m_e k_m1))",
    "k1_2": "mesh-2 stiffness variation k_a2 / k_m2", "psi": "phase of mesh 2's stiffness variation (rad)",
    "kappa": "mesh-2 mean stiffness k_m2 / k_m1", "beta": "mesh-2 backlash b_2 / b_1",
    "f_e2": "mesh-2 transmission error E_2 / b_1", "phi_2": "its phase (rad)",
}


@dataclass(frozen=True)
class TrainDerivation:
    """Every step of a train's derivation, as SymPy objects (printed by ``gearsym derive``).

    Attributes
    ----------
    name : the structure's name.
    symbols : (dimensional symbol, meaning) pairs.
    deflections : ``Eq(p, ...)`` mesh (and bearing) deflections along the line of action.
    kinetic, work : kinetic energy and virtual work.
    newton : Lagrange's equations of the dimensional coordinates.
    forces : ``Eq(F, ...)`` the dimensional element forces.
    relative : the equations of the relative coordinates (rigid-body rotation removed).
    read_off : ``Eq(name, value)`` quantities read off the relative equations (m_e, F_av, W ...).
    definitions : ``Eq(group, expression)`` the dimensionless groups.
    dimensionless : the dimensionless equations (time t, functions u_i(t), mesh forces F symbols).
    mesh_forces : ``Eq(F, definition)`` of the dimensionless mesh forces.
    model_form : the equations in the model class's form M q'' + ... (what the structure is read from).
    checks : (passed, what) of the derivation's own checks.
    """

    name: str
    symbols: tuple
    deflections: tuple
    kinetic: sp.Expr
    work: sp.Expr
    newton: tuple
    forces: tuple
    relative: tuple
    read_off: tuple
    definitions: tuple
    dimensionless: tuple
    mesh_forces: tuple
    model_form: tuple
    checks: tuple


def _nondimensionalise(expr: sp.Expr, scalings: dict, omega_0: sp.Symbol, scale: sp.Symbol,
                       groups: dict) -> sp.Expr:
    """x(t) = scale U(omega_0 t) for each (x, U) in ``scalings``, then t = tau/omega_0 (chain rule by
    SymPy), the dimensional parameters in terms of the groups, then g(scale s; scale w) = scale g(s; w)."""
    for x, U in scalings.items():
        expr = expr.subs(x(t), scale * U(omega_0 * t))
    expr = expr.doit().subs(t, tau / omega_0).doit()
    return _scale_g(sp.expand(expr.subs(groups)), scale)


def _tidy(expr: sp.Expr, *keep: sp.Symbol) -> sp.Expr:
    """Expand, then cancel the rational coefficient of every distinct factor in t (and ``keep``)."""
    groups: dict = {}
    for term in sp.Add.make_args(sp.expand(expr)):
        c, rest = term.as_independent(t, tau, *keep, as_Add=False)
        groups[rest] = groups.get(rest, sp.Integer(0)) + c
    return sp.Add(*[sp.factor(sp.cancel(c)) * rest for rest, c in groups.items()])


def _rename_time(expr: sp.Expr, funcs: dict) -> sp.Expr:
    """tau -> t and U(tau) -> u(t) (the paper's "replacing tau with t")."""
    for U, u in funcs.items():
        for k in (2, 1):
            expr = expr.subs(U(tau).diff(tau, k), u(t).diff(t, k))
        expr = expr.subs(U(tau), u(t))
    return expr.subs(tau, t)


@lru_cache(maxsize=2)
def bearing_derivation() -> TrainDerivation:
    """Derive the bearing-clearance model's dimensionless equations (module docstring).

    >>> d = bearing_derivation()
    >>> all(ok for ok, _ in d.checks)
    True
    """
    I_p, I_g, R_p, R_g, m_p, m_g = sp.symbols("I_p I_g R_p R_g m_p m_g", positive=True)
    T_p, T_g, F_av = sp.symbols("T_p T_g F_av", real=True)
    c_h, c_bp, c_bg = sp.symbols("c_h c_bp c_bg", nonnegative=True)
    k_m, k_bp, k_bg, b, b_bp, b_bg, omega_h, E = sp.symbols(
        "k_m k_bp k_bg b b_bp b_bg omega_h E", positive=True)
    k_a = sp.Symbol("k_a", nonnegative=True)
    m_e, omega_0 = sp.symbols("m_e omega_0", positive=True)
    F, F_bp, F_bg = sp.symbols("F F_bp F_bg", real=True)
    th_p, th_g, y_p, y_g, e, x = (sp.Function(n, real=True) for n in
                                  ("theta_p", "theta_g", "y_p", "y_g", "e", "x"))
    coords = (th_p(t), th_g(t), y_p(t), y_g(t))
    dq = sp.symbols("delta_theta_p delta_theta_g delta_y_p delta_y_g")
    p = R_p * th_p(t) - R_g * th_g(t) + y_p(t) - y_g(t) - e(t)
    kinetic = (I_p * th_p(t).diff(t) ** 2 + I_g * th_g(t).diff(t) ** 2
               + m_p * y_p(t).diff(t) ** 2 + m_g * y_g(t).diff(t) ** 2) / 2
    work = virtual_work([(F, p), (F_bp, y_p(t)), (F_bg, y_g(t))],
                        [(T_p, th_p(t)), (-T_g, th_g(t))], coords, dq)
    newton = lagrange_equations(kinetic, coords, work, dq)
    P = sp.Function("p", real=True)(t)
    k_h = k_m + k_a * sp.cos(omega_h * t)
    forces = (sp.Eq(P, p), sp.Eq(F, c_h * P.diff(t) + sp.Function("k_h")(t) * g(P, b)),
              sp.Eq(sp.Function("k_h")(t), k_h),
              sp.Eq(F_bp, c_bp * y_p(t).diff(t) + k_bp * g(y_p(t), b_bp)),
              sp.Eq(F_bg, c_bg * y_g(t).diff(t) + k_bg * g(y_g(t), b_bg)),
              sp.Eq(e(t), E * sp.cos(omega_h * t + PHI)))
    # the rigid-body rotation: x = R_p theta_p - R_g theta_g - e, x'' from the solved accelerations
    acc = sp.solve(newton, [q.diff(t, 2) for q in coords], dict=True)[0]
    xdd = sp.expand((R_p * th_p(t).diff(t, 2) - R_g * th_g(t).diff(t, 2)).subs(acc) - e(t).diff(t, 2))
    closed = not xdd.has(th_p(t)) and not xdd.has(th_g(t))
    me = sp.factor(sp.cancel(-1 / xdd.coeff(F)))
    Fav = sp.factor(sp.cancel(me * (xdd - xdd.coeff(F) * F + e(t).diff(t, 2))))
    rel_u = sp.Eq(m_e * x(t).diff(t, 2) + F, F_av - m_e * e(t).diff(t, 2))
    rel_p = sp.Eq(m_p * y_p(t).diff(t, 2) + F_bp + F, 0)
    rel_g = sp.Eq(m_g * y_g(t).diff(t, 2) + F_bg - F, 0)
    same = (sp.simplify(sp.expand(me * xdd) - (rel_u.rhs - rel_u.lhs + m_e * x(t).diff(t, 2)).subs(
        {m_e: me, F_av: Fav})) == 0
        and sp.simplify(acc[y_p(t).diff(t, 2)] - (rel_p.rhs - rel_p.lhs + m_p * y_p(t).diff(t, 2)) / m_p) == 0
        and sp.simplify(acc[y_g(t).diff(t, 2)] - (rel_g.rhs - rel_g.lhs + m_g * y_g(t).diff(t, 2)) / m_g) == 0)
    # dimensional forces in the relative coordinate (p = x + y_p - y_g) inserted
    Pd = x(t) + y_p(t) - y_g(t)
    force_subs = {F: c_h * Pd.diff(t) + k_h * g(Pd, b),
                  F_bp: c_bp * y_p(t).diff(t) + k_bp * g(y_p(t), b_bp),
                  F_bg: c_bg * y_g(t).diff(t) + k_bg * g(y_g(t), b_bg)}
    U, Up, Ug = (sp.Function(n, real=True) for n in ("U", "U_p", "U_g"))
    scal = {x: U, y_p: Up, y_g: Ug}
    e_sub = {e(t): E * sp.cos(omega_h * t + PHI)}
    groups = {omega_h: OMEGA * omega_0, k_m: m_e * omega_0 ** 2, c_h: 2 * XI * m_e * omega_0,
              k_a: K1 * m_e * omega_0 ** 2, E: F_E * b, F_av: F_AV * b * m_e * omega_0 ** 2,
              m_p: m_e / MU_P, m_g: m_e / MU_G,
              c_bp: 2 * ZETA_P * m_e * omega_0 / MU_P, c_bg: 2 * ZETA_G * m_e * omega_0 / MU_G,
              k_bp: KAPPA_P * m_e * omega_0 ** 2 / MU_P, k_bg: KAPPA_G * m_e * omega_0 ** 2 / MU_G,
              b_bp: BETA_P * b, b_bg: BETA_G * b}
    definitions = (
        sp.Eq(m_e, me), sp.Eq(F_av, Fav), sp.Eq(omega_0, sp.sqrt(k_m / m_e)),
        sp.Eq(XI, c_h / (2 * sp.sqrt(m_e * k_m))), sp.Eq(K1, k_a / k_m), sp.Eq(OMEGA, omega_h / omega_0),
        sp.Eq(F_E, E / b), sp.Eq(F_AV, F_av / (b * k_m)),
        sp.Eq(MU_P, m_e / m_p), sp.Eq(ZETA_P, c_bp / (2 * m_p * omega_0)),
        sp.Eq(KAPPA_P, k_bp / (m_p * omega_0 ** 2)), sp.Eq(BETA_P, b_bp / b),
        sp.Eq(MU_G, m_e / m_g), sp.Eq(ZETA_G, c_bg / (2 * m_g * omega_0)),
        sp.Eq(KAPPA_G, k_bg / (m_g * omega_0 ** 2)), sp.Eq(BETA_G, b_bg / b),
    )
    # the substitutions invert the definitions (checked: each definition holds after them)
    inverse_ok = all(sp.simplify(d.lhs.subs(groups) - d.rhs.subs(groups).subs(k_m, m_e * omega_0 ** 2)) == 0
                     for d in definitions[3:])
    u, up, ug = (sp.Function(n, real=True) for n in ("u", "u_p", "u_g"))
    funcs = {U: u, Up: up, Ug: ug}
    bk = b * k_m

    def dimless(eq: sp.Eq) -> sp.Expr:
        expr = (eq.lhs - eq.rhs).subs(force_subs).subs(e_sub).doit()
        expr = _nondimensionalise(expr, scal, omega_0, b, groups) / bk.subs(groups)
        return _tidy(expr, F_M)

    exprs = [dimless(eq) for eq in (rel_u, rel_p, rel_g)]
    # the dimensionless mesh force: F / (b k_m), by the same steps
    Fm_def = _rename_time(dimless(sp.Eq(F, 0)), funcs)
    exprs = [_rename_time(ex, funcs) for ex in exprs]
    delta = u(t) + up(t) - ug(t)
    # write each equation with the mesh force F_m collected: expr = rest + c F_m_def, c = +-1
    dimensionless, ok_collect = [], True
    for ex, sign in zip(exprs, (1, 1, -1)):
        rest = sp.expand(ex - sign * Fm_def)
        ok_collect &= not rest.has(g(delta, 1))
        if ex is exprs[0]:
            rhs_part = sp.expand(-rest.subs({u(t).diff(t, 2): 0}))
            dimensionless.append(sp.Eq(u(t).diff(t, 2) + F_M, rhs_part))
            ok_collect &= sp.expand(rest - (u(t).diff(t, 2) - rhs_part)) == 0
        else:
            dimensionless.append(sp.Eq(rest + sign * F_M, 0))
    mesh = (sp.Eq(F_M, Fm_def),)
    dims = dict(zip(("b", "m_e", "omega_0", "k_m"), (b, m_e, omega_0, k_m)))
    free = set().union(*[sp.sympify(e_.lhs - e_.rhs).free_symbols for e_ in dimensionless], Fm_def.free_symbols)
    no_dims = not (free & set(dims.values()))
    _, dz_ok = scaled_dead_zone(b, sp.Symbol("s", real=True), sp.Symbol("w", positive=True))
    symbols = (
        (I_p, "pinion inertia"), (I_g, "gear inertia"), (R_p, "pinion base radius"), (R_g, "gear base radius"),
        (m_p, "pinion mass (bearing motion)"), (m_g, "gear mass"), (T_p, "driving torque"), (T_g, "load torque"),
        (c_h, "mesh damping"), (k_m, "mean mesh stiffness"), (k_a, "mesh stiffness variation"),
        (omega_h, "mesh frequency"), (b, "half backlash"), (E, "transmission-error amplitude"),
        (c_bp, "pinion bearing damping"), (k_bp, "pinion bearing stiffness"), (b_bp, "pinion bearing half clearance"),
        (c_bg, "gear bearing damping"), (k_bg, "gear bearing stiffness"), (b_bg, "gear bearing half clearance"),
    )
    checks = (
        (closed, "after the rigid-body rotation is removed no theta_p or theta_g is left"),
        (same, "the relative equations equal the solved Lagrange equations"),
        (inverse_ok, "the substitutions invert the definitions of the groups"),
        (dz_ok, "g(b s; b w) = b g(s; w) for b > 0 (the dead zone scales with the gap)"),
        (no_dims and ok_collect, "b, m_e, omega_0 and k_m cancel; the mesh force enters as F_m"),
    )
    model_form = tuple(dimensionless)
    return TrainDerivation("bearing_clearance", symbols, (sp.Eq(P, p),), kinetic, work, tuple(newton),
                           forces, (rel_u, rel_p, rel_g),
                           (sp.Eq(m_e, me), sp.Eq(F_av, Fav)), definitions, tuple(dimensionless), mesh,
                           model_form, checks)


@lru_cache(maxsize=2)
def idler_derivation() -> TrainDerivation:
    """Derive the idler train's dimensionless equations (module docstring).

    >>> d = idler_derivation()
    >>> all(ok for ok, _ in d.checks)
    True
    """
    I1, I2, I3, R1, R2, R3 = sp.symbols("I_1 I_2 I_3 R_1 R_2 R_3", positive=True)
    T1, T3, F_av = sp.symbols("T_1 T_3 F_av", real=True)
    c1, c2 = sp.symbols("c_1 c_2", nonnegative=True)
    km1, km2, b1, b2, omega_h, E1, E2 = sp.symbols("k_m1 k_m2 b_1 b_2 omega_h E_1 E_2", positive=True)
    ka1, ka2 = sp.symbols("k_a1 k_a2", nonnegative=True)
    m1, m2, m3, m_e, omega_0 = sp.symbols("m_1 m_2 m_3 m_e omega_0", positive=True)
    Fd1, Fd2 = sp.symbols("F_1 F_2", real=True)
    th1, th2, th3, e1, e2, x1, x2 = (sp.Function(n, real=True) for n in
                                     ("theta_1", "theta_2", "theta_3", "e_1", "e_2", "x_1", "x_2"))
    coords = (th1(t), th2(t), th3(t))
    dq = sp.symbols("delta_theta_1 delta_theta_2 delta_theta_3")
    p1 = R1 * th1(t) - R2 * th2(t) - e1(t)
    p2 = R2 * th2(t) - R3 * th3(t) - e2(t)
    kinetic = (I1 * th1(t).diff(t) ** 2 + I2 * th2(t).diff(t) ** 2 + I3 * th3(t).diff(t) ** 2) / 2
    work = virtual_work([(Fd1, p1), (Fd2, p2)], [(T1, th1(t)), (-T3, th3(t))], coords, dq)
    newton = lagrange_equations(kinetic, coords, work, dq)
    P1, P2 = sp.Function("p_1", real=True)(t), sp.Function("p_2", real=True)(t)
    kh1 = km1 + ka1 * sp.cos(omega_h * t)
    kh2 = km2 + ka2 * sp.cos(omega_h * t + PSI)
    forces = (sp.Eq(P1, p1), sp.Eq(P2, p2),
              sp.Eq(Fd1, c1 * P1.diff(t) + sp.Function("k_1")(t) * g(P1, b1)),
              sp.Eq(Fd2, c2 * P2.diff(t) + sp.Function("k_2")(t) * g(P2, b2)),
              sp.Eq(sp.Function("k_1")(t), kh1), sp.Eq(sp.Function("k_2")(t), kh2),
              sp.Eq(e1(t), E1 * sp.cos(omega_h * t + PHI)), sp.Eq(e2(t), E2 * sp.cos(omega_h * t + PHI_2)))
    acc = sp.solve(newton, [q.diff(t, 2) for q in coords], dict=True)[0]
    xdd = [sp.expand((R1 * th1(t).diff(t, 2) - R2 * th2(t).diff(t, 2)).subs(acc) - e1(t).diff(t, 2)),
           sp.expand((R2 * th2(t).diff(t, 2) - R3 * th3(t).diff(t, 2)).subs(acc) - e2(t).diff(t, 2))]
    closed = not any(a.has(th(t)) for a in xdd for th in (th1, th2, th3))
    # read off W (x'' + W F = r) and r; equivalent masses m_i = I_i / R_i^2
    eqm = {I1: m1 * R1 ** 2, I2: m2 * R2 ** 2, I3: m3 * R3 ** 2}
    Wm = sp.Matrix(2, 2, lambda i, j: sp.simplify(-xdd[i].coeff((Fd1, Fd2)[j]).subs(eqm)))
    r = [sp.expand(sp.simplify((xdd[i] + Wm[i, 0] * Fd1 + Wm[i, 1] * Fd2).subs(eqm))) for i in range(2)]
    # steady mean rotation: T_1 / R_1 = T_3 / R_3 = F_av
    steady = {T1: R1 * F_av, T3: R3 * F_av}
    r = [sp.expand(ri.subs(steady)) for ri in r]
    rel = tuple(sp.Eq(xt.diff(t, 2) + Wm[i, 0] * Fd1 + Wm[i, 1] * Fd2, r[i]) for i, xt in
                enumerate((x1(t), x2(t))))
    static_ok = sp.simplify(Wm * sp.Matrix([F_av, F_av]) - sp.Matrix([ri.subs({e1(t).diff(t, 2): 0, e2(t).diff(t, 2): 0})
                                                                     for ri in r])) == sp.zeros(2, 1)
    me_def = m1 * m2 / (m1 + m2)
    m1_of = sp.solve(sp.Eq(m_e, me_def.subs(m2, m_e / MU_I)), m1)[0]
    groups = {omega_h: OMEGA * omega_0, km1: m_e * omega_0 ** 2, c1: 2 * XI * m_e * omega_0,
              ka1: K1 * m_e * omega_0 ** 2, km2: KAPPA * m_e * omega_0 ** 2,
              ka2: K1_2 * KAPPA * m_e * omega_0 ** 2, c2: 2 * XI_2 * m_e * omega_0,
              E1: F_E * b1, E2: F_E2 * b1, b2: BETA * b1, F_av: F_AV * b1 * m_e * omega_0 ** 2,
              m2: m_e / MU_I, m3: m_e / MU_G, m1: m1_of}
    definitions = (
        sp.Eq(m1, I1 / R1 ** 2), sp.Eq(m2, I2 / R2 ** 2), sp.Eq(m3, I3 / R3 ** 2), sp.Eq(m_e, me_def),
        sp.Eq(omega_0, sp.sqrt(km1 / m_e)), sp.Eq(XI, c1 / (2 * sp.sqrt(m_e * km1))), sp.Eq(K1, ka1 / km1),
        sp.Eq(OMEGA, omega_h / omega_0), sp.Eq(F_E, E1 / b1), sp.Eq(F_AV, F_av / (b1 * km1)),
        sp.Eq(MU_I, m_e / m2), sp.Eq(MU_G, m_e / m3), sp.Eq(KAPPA, km2 / km1), sp.Eq(BETA, b2 / b1),
        sp.Eq(XI_2, c2 / (2 * sp.sqrt(m_e * km1))), sp.Eq(K1_2, ka2 / km2), sp.Eq(F_E2, E2 / b1),
    )
    inverse_ok = all(sp.simplify(d.lhs.subs(groups) - d.rhs.subs(groups).subs(km1, m_e * omega_0 ** 2)) == 0
                     for d in definitions[5:])
    inverse_ok &= sp.simplify(me_def.subs({m2: m_e / MU_I, m1: m1_of}) - m_e) == 0
    U1, U2 = sp.Function("U_1", real=True), sp.Function("U_2", real=True)
    u1, u2 = sp.Function("u_1", real=True), sp.Function("u_2", real=True)
    funcs = {U1: u1, U2: u2}
    scal = {x1: U1, x2: U2}
    force_subs = {Fd1: c1 * x1(t).diff(t) + kh1 * g(x1(t), b1), Fd2: c2 * x2(t).diff(t) + kh2 * g(x2(t), b2)}
    e_sub = {e1(t): E1 * sp.cos(omega_h * t + PHI), e2(t): E2 * sp.cos(omega_h * t + PHI_2)}

    def dimless(expr: sp.Expr, factor: sp.Expr) -> sp.Expr:
        expr = expr.subs(force_subs).subs(e_sub).doit()
        expr = _nondimensionalise(expr, scal, omega_0, b1, groups) * factor.subs(groups)
        return _rename_time(_tidy(expr, Fd1, Fd2), funcs)

    # x'' equations times m_e / (b_1 k_m1); forces F_i / (b_1 k_m1)
    exprs = [dimless(eq.lhs - eq.rhs, m_e / (b1 * km1)) for eq in rel]
    F1_def = dimless(Fd1, 1 / (b1 * km1))
    F2_def = dimless(Fd2, 1 / (b1 * km1))
    Wt = Wm.subs(groups).applyfunc(sp.simplify) * m_e
    Wt = Wt.applyfunc(sp.simplify)
    dimensionless, ok_collect = [], True
    for i, (ex, uu) in enumerate(zip(exprs, (u1, u2))):
        rest = sp.expand(ex - Wt[i, 0] * F1_def - Wt[i, 1] * F2_def)
        ok_collect &= not rest.has(g)
        rhs = sp.expand(uu(t).diff(t, 2) - rest)
        dimensionless.append(sp.Eq(uu(t).diff(t, 2) + Wt[i, 0] * F_1 + Wt[i, 1] * F_2, rhs))
    mesh = (sp.Eq(F_1, F1_def), sp.Eq(F_2, F2_def))
    # the model class's form: M q'' + l_1 F_1 + l_2 F_2 = M r with M = W^-1
    Mm = Wt.inv().applyfunc(sp.simplify)
    qdd = sp.Matrix([u1(t).diff(t, 2), u2(t).diff(t, 2)])
    rvec = sp.Matrix([d.rhs for d in dimensionless])
    lhs = Mm * qdd + sp.Matrix([F_1, F_2])
    rhs = (Mm * rvec).applyfunc(lambda e_: sp.expand(sp.simplify(e_)))
    model_form = tuple(sp.Eq(sp.expand(lhs[i]), rhs[i]) for i in range(2))
    free = set().union(*[sp.sympify(e_.lhs - e_.rhs).free_symbols for e_ in dimensionless],
                       F1_def.free_symbols, F2_def.free_symbols)
    no_dims = not (free & {b1, m_e, omega_0, km1})
    _, dz_ok = scaled_dead_zone(b1, sp.Symbol("s", real=True), sp.Symbol("w", positive=True))
    symbols = (
        (I1, "pinion inertia"), (I2, "idler inertia"), (I3, "gear inertia"),
        (R1, "pinion base radius"), (R2, "idler base radius"), (R3, "gear base radius"),
        (T1, "driving torque"), (T3, "load torque"), (c1, "mesh-1 damping"), (c2, "mesh-2 damping"),
        (km1, "mesh-1 mean stiffness"), (ka1, "its variation"), (km2, "mesh-2 mean stiffness"),
        (ka2, "its variation"), (omega_h, "mesh frequency (both meshes)"), (b1, "mesh-1 half backlash"),
        (b2, "mesh-2 half backlash"), (E1, "mesh-1 transmission error"), (E2, "mesh-2 transmission error"),
    )
    checks = (
        (closed, "after the rigid-body rotation is removed no theta_1, theta_2, theta_3 is left"),
        (static_ok, "with T_1/R_1 = T_3/R_3 = F_av both meshes carry F_av at rest (W (F_av, F_av) = r)"),
        (inverse_ok, "the substitutions invert the definitions of the groups"),
        (dz_ok, "g(b s; b w) = b g(s; w) for b > 0 (the dead zone scales with the gap)"),
        (no_dims and ok_collect, "b_1, m_e, omega_0 and k_m1 cancel; the mesh forces enter as F_1, F_2"),
    )
    read_off = (sp.Eq(sp.Symbol("W"), Wm, evaluate=False), sp.Eq(sp.Symbol("r"), sp.Matrix(r), evaluate=False))
    return TrainDerivation("idler", symbols, (sp.Eq(P1, p1), sp.Eq(P2, p2)), kinetic, work, tuple(newton),
                           forces, rel, read_off, definitions, tuple(dimensionless), mesh, model_form, checks)


# ---------------------------------------------------------------------------------------------
# Equations -> Structure


def _harmonics(expr: sp.Expr, omega: sp.Symbol) -> tuple[sp.Expr, list[tuple[int, sp.Expr, sp.Expr]]]:
    """(mean, [(m, amplitude, phase)]) of ``mean + sum a cos(m omega t + phase)``."""
    expr = sp.expand(expr)
    terms = []
    for c in sorted(expr.atoms(sp.cos), key=sp.default_sort_key):
        if not c.has(t):
            continue
        arg = sp.expand(c.args[0])
        m = sp.simplify(arg.coeff(t) / omega)
        if not (m.is_Integer and m > 0):
            raise ValueError(f"{c} is not a whole multiple of omega")
        terms.append((int(m), expr.coeff(c), sp.expand(arg - arg.coeff(t) * t)))
    mean = sp.expand(expr - sum((a * sp.cos(m * omega * t + p) for m, a, p in terms), sp.Integer(0)))
    if mean.has(t):
        raise ValueError(f"{expr} is not a trigonometric polynomial in omega t")
    return mean, terms


def structure_from_equations(name: str, coordinates: tuple[str, ...], equations: tuple[sp.Eq, ...],
                             mesh_forces: tuple[sp.Eq, ...], mesh_names: tuple[str, ...],
                             parameters: tuple[str, ...], symbols: tuple[sp.Symbol, ...],
                             bearing_names: tuple[str, ...] = (), form: str = "element",
                             description: str = "") -> Structure:
    """Read a :class:`Structure` off equations in the model class's form (nothing is typed).

    ``equations[i]``: ``M_i q'' + C_i q' + K_i q + sum_e l_e,i F_e + (other dead zones) = load_i +
    forcing_i`` in functions ``q_i(t)`` named ``coordinates``; ``mesh_forces``: ``Eq(F_e, c_e
    delta_e' + k_e(t) g(delta_e; w_e))``.  Each dead zone ``g(l . q; w)`` left in the equations is
    an element without damping (``bearing_names``).  The element directions are the gradients of
    the dead zones' arguments, checked against the coefficients of F_e; a ValueError names any
    term that does not fit the class.
    """
    n = len(coordinates)
    fns = [sp.Function(c, real=True)(t) for c in coordinates]
    x = state_symbols(n)
    Q, V = x[:n], x[n:]
    A = sp.symbols(f"A0:{n}")
    omega = symbols[parameters.index("omega")]

    def to_state(e: sp.Expr) -> sp.Expr:
        for f, a, v, q in zip(fns, A, V, Q):
            e = e.subs(f.diff(t, 2), a).subs(f.diff(t), v).subs(f, q)
        return sp.expand(e)

    exprs = [to_state(eq.lhs - eq.rhs) for eq in equations]
    simp = lambda e: sp.factor(sp.simplify(e))  # noqa: E731 - readable coefficients
    mass = tuple(tuple(simp(ex.coeff(a)) for a in A) for ex in exprs)
    exprs = [sp.expand(ex - sum((ex.coeff(a) * a for a in A), sp.Integer(0))) for ex in exprs]
    elements = []
    for (Fsym, defn), ename in zip([(d.lhs, d.rhs) for d in mesh_forces], mesh_names):
        l_F = tuple(ex.coeff(Fsym) for ex in exprs)
        exprs = [sp.expand(ex - c * Fsym) for ex, c in zip(exprs, l_F)]
        dfn = to_state(defn)
        (gatom,) = dfn.atoms(g)
        arg, w = gatom.args
        l = tuple(sp.diff(arg, q) for q in Q)
        if tuple(sp.simplify(a - b) for a, b in zip(l, l_F)) != (0,) * n:
            raise ValueError(f"{ename}: the force enters with {l_F}, its deflection has gradient {l}")
        k_e = dfn.coeff(gatom)
        damp_vec = [dfn.coeff(v) for v in V]
        i0 = next(i for i in range(n) if l[i] != 0)
        c_e = sp.simplify(damp_vec[i0] / l[i0])
        rest = sp.expand(dfn - k_e * gatom - sum((c_e * l[i] * V[i] for i in range(n)), sp.Integer(0)))
        if rest != 0:
            raise ValueError(f"{ename}: {rest} is not of the form c delta' + k(t) g(delta)")
        s0, harm = _harmonics(k_e, omega)
        elements.append(Element(ename, l, w, w, s0, tuple(Harmonic(m, a, p) for m, a, p in harm), c_e))
    others = []  # the remaining dead zones, in the order of the equations they first appear in
    for ex in exprs:
        others += [a for a in sorted(ex.atoms(g), key=sp.default_sort_key) if a not in others]
    for gatom, ename in zip(others, bearing_names):
        arg, w = gatom.args
        l = tuple(sp.diff(arg, q) for q in Q)
        coef = [ex.coeff(gatom) for ex in exprs]
        i0 = next(i for i in range(n) if l[i] != 0)
        k_e = sp.simplify(coef[i0] / l[i0])
        if any(sp.simplify(coef[i] - l[i] * k_e) != 0 for i in range(n)):
            raise ValueError(f"{ename}: the dead zone {gatom} enters with {coef}, not along {l}")
        exprs = [sp.expand(ex - c * gatom) for ex, c in zip(exprs, coef)]
        s0, harm = _harmonics(k_e, omega)
        elements.append(Element(ename, l, w, w, s0, tuple(Harmonic(m, a, p) for m, a, p in harm),
                                sp.Integer(0)))
    if len(others) != len(bearing_names):
        raise ValueError(f"dead zones {others} for the names {bearing_names}")
    damping = tuple(tuple(simp(ex.coeff(v)) for v in V) for ex in exprs)
    stiffness = tuple(tuple(simp(ex.coeff(q)) for q in Q) for ex in exprs)
    exprs = [sp.expand(ex - sum((ex.coeff(v) * v for v in V), sp.Integer(0))
                       - sum((ex.coeff(q) * q for q in Q), sp.Integer(0))) for ex in exprs]
    if any(ex.has(*Q, *V, *A) for ex in exprs):
        raise ValueError(f"terms nonlinear in the state: {exprs}")
    load, forcing = [], {}
    for i, ex in enumerate(exprs):
        mean, harm = _harmonics(-ex, omega)
        load.append(simp(mean))
        for m, a, p in harm:
            forcing.setdefault((m, p), [sp.Integer(0)] * n)[i] = simp(a)
    forcing_t = tuple(Forcing(m, tuple(a), p) for (m, p), a in
                      sorted(forcing.items(), key=lambda kv: (kv[0][0], sp.default_sort_key(kv[0][1]))))
    return Structure(name=name, coordinates=tuple(coordinates), mass=mass, damping=damping,
                     stiffness=stiffness, load=tuple(load), forcing=forcing_t, elements=tuple(elements),
                     parameters=tuple(parameters), symbols=tuple(symbols), form=form,
                     description=description)


BEARING_PARAMETERS = tuple(BEARING_DEFAULTS)
_BEARING_SYMBOLS = (XI, K1, OMEGA, F_E, F_AV, PHI, MU_P, ZETA_P, KAPPA_P, BETA_P, MU_G, ZETA_G, KAPPA_G, BETA_G)
IDLER_PARAMETERS = tuple(IDLER_DEFAULTS)
_IDLER_SYMBOLS = (XI, K1, OMEGA, F_E, F_AV, PHI, XI_2, K1_2, PSI, KAPPA, BETA, F_E2, PHI_2, MU_I, MU_G)


@lru_cache(maxsize=8)
def bearing_structure(linear_p: bool = False, linear_g: bool = False) -> Structure:
    """The bearing-clearance :class:`Structure`, read off :func:`bearing_derivation`'s equations.

    ``linear_p`` / ``linear_g``: that bearing without clearance (beta = 0), g(u; 0) = u a linear
    spring (in the linear stiffness matrix); its beta is then not a parameter.

    >>> s = bearing_structure()
    >>> [e.name for e in s.elements], s.parameters[:6]
    (['mesh', 'bearing_p', 'bearing_g'], ('xi', 'k1', 'omega', 'f_e', 'f_av', 'phi'))
    """
    d = bearing_derivation()
    eqs = d.model_form
    drop = set()
    bearing_names = []
    for flag, beta, name, coord in ((linear_p, BETA_P, "bearing_p", "u_p"), (linear_g, BETA_G, "bearing_g", "u_g")):
        if flag:
            q = sp.Function(coord, real=True)(t)
            eqs = tuple(sp.Eq(e.lhs.subs(g(q, beta), zero_width_dead_zone(q)[0]), e.rhs) for e in eqs)
            drop.add(beta)
        else:
            bearing_names.append(name)
    params = tuple(p for p, s in zip(BEARING_PARAMETERS, _BEARING_SYMBOLS) if s not in drop)
    syms = tuple(s for s in _BEARING_SYMBOLS if s not in drop)
    return structure_from_equations(
        "bearing_clearance", ("u", "u_p", "u_g"), eqs, d.mesh_forces, ("mesh",), params, syms,
        tuple(bearing_names),
        form="bearing_clearance",
        description="pinion-gear pair with radial bearing clearances (Kahraman & Singh 1991)")


@lru_cache(maxsize=2)
def idler_structure() -> Structure:
    """The idler train's :class:`Structure`, read off :func:`idler_derivation`'s model-class form.

    >>> s = idler_structure()
    >>> s.coordinates, [e.name for e in s.elements]
    (('u_1', 'u_2'), ['mesh_1', 'mesh_2'])
    """
    d = idler_derivation()
    return structure_from_equations("idler", ("u_1", "u_2"), d.model_form, d.mesh_forces,
                                    ("mesh_1", "mesh_2"), IDLER_PARAMETERS, _IDLER_SYMBOLS, (),
                                    form="idler", description="pinion, idler and gear: two meshes with backlash")


def _check_names(values: dict, allowed: tuple[str, ...], what: str) -> None:
    for k in values:
        if k not in allowed:
            near = difflib.get_close_matches(k, allowed, n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            raise InputError(f"{what}: unknown parameter {k!r}{hint}; allowed: {', '.join(allowed)}")


def _positive(values: dict, names: tuple[str, ...], what: str, zero_ok: bool = False) -> None:
    for k in names:
        v = values[k]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(f"{what}: {k} = {v!r} is not a finite number")
        if (v < 0) if zero_ok else (v <= 0):
            raise InputError(f"{what}: {k} = {v!r} must be {'>= 0' if zero_ok else '> 0'} ({MEANINGS[k]})")


def bearing_model(**values: float) -> Model:
    """The bearing-clearance model (module docstring) at :data:`BEARING_DEFAULTS` with ``values``.

    ``beta_p = 0`` (or ``beta_g = 0``) gives that bearing no clearance: a linear spring, and the
    model has no ``beta_p`` parameter (a sweep cannot cross 0).  mu, kappa > 0; zeta, beta >= 0.

    >>> bearing_model(beta_p=0.0).parameters.count("beta_p")
    0
    >>> bearing_model(mu_p=-1)
    Traceback (most recent call last):
    ...
    gearsym.errors.InputError: bearing_clearance: mu_p = -1 must be > 0 (mass ratio m_e / m_p (pinion bearing))
    """
    what = "bearing_clearance"
    _check_names(values, BEARING_PARAMETERS, what)
    vals = {**BEARING_DEFAULTS, **values}
    _positive(vals, ("mu_p", "mu_g", "kappa_p", "kappa_g"), what)
    _positive(vals, ("zeta_p", "zeta_g", "beta_p", "beta_g"), what, zero_ok=True)
    s = bearing_structure(vals["beta_p"] == 0, vals["beta_g"] == 0)
    try:
        return Model(s, tuple(float(vals[p]) for p in s.parameters))
    except InputError as exc:
        raise InputError(f"{what}: {exc}") from None


def idler_model(**values: float) -> Model:
    """The idler train (module docstring) at :data:`IDLER_DEFAULTS` with ``values`` changed.

    0 < mu_i < 1 (m_e = m_p m_i / (m_p + m_i) < m_i), mu_g, kappa, beta > 0, xi_2 >= 0.

    >>> idler_model(psi=0.0).psi
    0.0
    >>> idler_model(mu_i=1.0)
    Traceback (most recent call last):
    ...
    gearsym.errors.InputError: idler: mu_i = 1.0 must lie in (0, 1) (mass ratio m_e / m_2 (idler), in (0, 1))
    """
    what = "idler"
    _check_names(values, IDLER_PARAMETERS, what)
    vals = {**IDLER_DEFAULTS, **values}
    _positive(vals, ("mu_i", "mu_g", "kappa", "beta"), what)
    _positive(vals, ("xi_2",), what, zero_ok=True)
    if not vals["mu_i"] < 1:
        raise InputError(f"{what}: mu_i = {vals['mu_i']!r} must lie in (0, 1) ({MEANINGS['mu_i']})")
    s = idler_structure()
    try:
        return Model(s, tuple(float(vals[p]) for p in s.parameters))
    except InputError as exc:
        raise InputError(f"{what}: {exc}") from None


#: The model-file forms of this module: ``[model] form = NAME`` selects the builder.
TRAIN_FORMS = {"bearing_clearance": (bearing_model, BEARING_PARAMETERS),
               "idler": (idler_model, IDLER_PARAMETERS)}
