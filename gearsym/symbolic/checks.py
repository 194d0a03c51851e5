"""Symbolic checks run by ``gearsym verify`` (each ``() -> (passed, detail)``).

``CHECKS`` is picked up by :mod:`gearsym.verify`; every check recomputes its objects with SymPy
and simplifies a difference to zero (nothing is compared as text).
"""

from __future__ import annotations

import sympy as sp

from . import grazing as G
from . import model as M
from . import reduction as R
from . import saltation as S
from . import sliding as SL


def check_reduction_eq5() -> tuple[bool, str]:
    """(3)-(4) with x = R_p theta_p - R_g theta_g - e reduce to (5) with the expected m_e, F_av, F_e.

    >>> check_reduction_eq5()[0]
    True
    """
    r = R.relative_reduction()
    expected_m = R.I_p * R.I_g / (R.I_g * R.R_p**2 + R.I_p * R.R_g**2)
    expected_F = expected_m * (R.R_p * R.T_p / R.I_p + R.R_g * R.T_g / R.I_g)
    ok = (
        r.closed
        and r.residual == 0
        and sp.simplify(r.m_e - expected_m) == 0
        and sp.simplify(r.F_av - expected_F) == 0
        and sp.simplify(r.F_e + expected_m * R.e(R.t).diff(R.t, 2)) == 0
    )
    printed = R.relative_reduction(printed=True)
    ok = ok and not printed.closed
    return ok, (
        f"m_e = {r.m_e}; residual of (5) = {r.residual}; the printed eq. (4) "
        f"{'does not close' if not printed.closed else 'closes (unexpected)'}"
    )


def check_nondimensional_eq7() -> tuple[bool, str]:
    """The dimensionless fields derived for N = 1 equal model.REGIONS[r].field; N = 2 has the 2nd harmonic."""
    ok, diffs = R.fields_match_model()
    n1 = R.nondimensional_reduction(1)
    forcing_ok = sp.simplify(n1.forcing - M.forcing) == 0
    n2 = R.nondimensional_reduction(2)
    second = n2.forcing.has(sp.cos(2 * M.omega * M.t + n2.harmonics.e_phase[1]))
    return ok and forcing_ok and second, (
        f"fields D1-D3 equal model.REGIONS: {ok}; forcing {n1.forcing}; N=2 second harmonic: {second}"
    )


def check_saltation_identity() -> tuple[bool, str]:
    """S_12, S_21, S_23, S_32 simplify to I on their boundaries; S_rev S = I for generic fields."""
    sal = S.all_model_saltations()
    ident = all(v == sp.eye(2) for v in sal.values())
    _, _, prod = S.inverse_relation_general()
    jump = S.jacobian_jump("D1", "D2")
    jump_ok = sp.simplify(jump - sp.Matrix([[0, 0], [-M.stiffness, 0]])) == sp.zeros(2, 2)
    ok = ident and prod == sp.eye(2) and jump_ok
    return ok, f"{', '.join(sorted(sal))} = I: {ident}; S_rev S = I (generic): {prod == sp.eye(2)}; A1-A2 = [[0,0],[-k,0]]: {jump_ok}"


def check_grazing_conditions() -> tuple[bool, str]:
    """L_F h = x2 and L_F^2 h = q(t) at (+-1, 0) for every adjacent region; q = 0 phases; 3/2 law."""
    conds = G.all_grazing_conditions()
    ok = all(g.Lh == M.x2 and sp.simplify(g.L2h_at_point - M.forcing) == 0 for g in conds)
    phases = G.degenerate_grazing_phases()
    ok_phi = len(phases) == 2 and all(sp.simplify(M.forcing.subs(M.phi, p)) == 0 for p in phases)
    gc = G.grazing_correction()
    expected = -G.k_g * 4 * sp.sqrt(2) / 3 * G.d ** sp.Rational(3, 2) / sp.sqrt(-G.a)
    ok_dv = sp.simplify(gc.delta_v - expected) == 0
    ok_2nd = G.check_second_derivative() == 0
    return ok and ok_phi and ok_dv and ok_2nd, (
        f"{len(conds)} boundary/region pairs give L2h = q(t): {ok}; degenerate phases: {ok_phi}; "
        f"delta_v = {gc.delta_v}: {ok_dv}; second-derivative formula: {ok_2nd}"
    )


def check_sliding_solution_eq31() -> tuple[bool, str]:
    """(30) derived; dsolve with x(0) = (+-1, x20) checked; the paper's (31) starts at +-1 - delta x20."""
    parts = []
    ok = True
    for b in ("D12", "D23"):
        p = SL.perturbed_sliding(b)
        ok &= sp.simplify(p.F0_convex - p.F0) == sp.zeros(2, 1)
        ok &= p.F0 == sp.Matrix([M.x2, -M.x2 / SL.delta])
        ok &= SL.unperturbed_sliding(b).denominator == 0
    for sign in (1, -1):
        s = SL.sliding_solutions(sign)
        ok &= s.dsolve_residual == sp.zeros(2, 1) and s.dsolve_initial == (sign, SL.x20)
        ok &= s.paper_residual == sp.zeros(2, 1)
        ok &= sp.simplify(s.paper_initial[0] - (sign - SL.delta * SL.x20)) == 0
        ok &= s.paper_on_perturbed_boundary == 0
        parts.append(f"x1(0)={sign}: x1 = {s.dsolve[0].rhs}")
    return bool(ok), "; ".join(parts) + "; paper's (31) has x1(0) = +-1 - delta*x_20"


CHECKS = (
    ("reduction_eq5", check_reduction_eq5),
    ("nondimensional_eq7", check_nondimensional_eq7),
    ("saltation_identity", check_saltation_identity),
    ("grazing_conditions", check_grazing_conditions),
    ("sliding_solution_eq31", check_sliding_solution_eq31),
)
