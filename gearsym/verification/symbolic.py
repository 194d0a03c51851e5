"""Symbolic checks run by ``gearsym verify`` (each ``() -> (passed, detail)``).

``CHECKS`` is picked up by :mod:`gearsym.verification`; every check recomputes its objects with SymPy
and simplifies a difference to zero (nothing is compared as text).  ``CHECKS`` are the paper's
model's; :func:`model_checks` gives the same kinds of check for any model (the hook that
``gearsym verify --config FILE`` calls).
"""

from __future__ import annotations

import sympy as sp

from ..symbolic import grazing as G
from ..symbolic import paper as M
from ..symbolic import reduction as R
from ..symbolic import saltation as S
from ..symbolic import sliding as SL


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


# ---------------------------------------------------------------------------------------------
# The same checks for any model (``gearsym verify --config FILE``).


def check_model_fields(model) -> tuple[bool, str]:
    """Every region's field equals the equation of motion with that region's branch substituted.

    A second construction, sharing nothing with :mod:`gearsym.symbolic.regions` but the structure:
    the dead zone and the damping switch are written as Piecewise functions of u, evaluated at a
    point strictly inside each region, and the result is compared with the region's field.
    """
    sm = M.resolve(model)
    st = sm.structure
    x1, x2 = sm.x
    t = sm.t
    bad = []
    for r in sm.regions:
        lo = r.lower if not isinstance(r.lower, float) or abs(r.lower) != float("inf") else None
        hi = r.upper if not isinstance(r.upper, float) or abs(r.upper) != float("inf") else None
        probe = {sym: sp.Rational(1, 2) + sp.Rational(i, 97) for i, sym in enumerate(st.symbols)}
        lo_v = None if lo is None else sp.sympify(lo).subs(probe)
        hi_v = None if hi is None else sp.sympify(hi).subs(probe)
        u_in = (lo_v + hi_v) / 2 if lo_v is not None and hi_v is not None else \
            (hi_v - 1 if lo_v is None else lo_v + 1)
        acc = st.load[0] + sum((f.amplitude[0] * sp.cos(f.order * st.omega * t + f.phase) for f in st.forcing),
                               sp.Integer(0))
        acc -= st.damping[0][0] * x2 + st.stiffness[0][0] * x1
        for e in st.elements:
            le = e.direction[0]
            dl = le * x1
            dz = sp.Piecewise((dl - e.gap_drive, dl >= e.gap_drive), (dl + e.gap_back, dl <= -e.gap_back), (0, True))
            on = sp.Piecewise((0, (dl > -e.gap_back) & (dl < e.gap_drive)), (1, True)) \
                if e.damping_when == "contact" else sp.Integer(1)
            acc -= le * (e.damping * on * le * x2 + e.stiffness_expr(st.omega, t) * dz)
        acc = acc / st.mass[0][0]
        # the branch is the one at the probe point inside the region
        at = {x1: u_in, **probe}
        expected = sp.piecewise_fold(acc).subs(at)
        got = r.field[1].subs(at)
        if not M.is_zero(expected - got) or r.field[0] != x2:
            bad.append(r.name)
    return not bad, (f"{len(sm.regions)} region fields equal the equation of motion with the region's branch"
                     if not bad else f"fields differ in {', '.join(bad)}")


def check_model_saltation(model) -> tuple[bool, str]:
    """S of every subset: S f- = f+, S = I on the boundary's tangent, det S by the determinant lemma,
    S_rev S = I; S = I exactly where the field is continuous."""
    from ..symbolic.liouville import liouville

    sm = M.resolve(model)
    L = liouville(sm.structure)
    parts, ok = [], True
    for s in sm.subsets:
        Sm = S.model_saltation(s.name, model=sm)
        fm = S.on_boundary(sm.region(s.source).field, s.name, sm)
        fp = S.on_boundary(sm.region(s.target).field, s.name, sm)
        maps = M.is_zero(Sm * fm - fp)
        tangent = M.is_zero((Sm - sp.eye(2)) * sp.Matrix([0, 1]))
        det = M.is_zero(Sm.det() - S.saltation_determinant(s.name, sm)) and M.is_zero(Sm.det() - L.det_s[s.code])
        ident = Sm == sp.eye(2)
        cont = S.field_jump(s.name, sm) == sp.zeros(2, 1)
        ok &= maps and tangent and det and ident == cont
        parts.append(f"{S.saltation_name(s.name)} = {Sm.tolist()}")
    inv = S.inverse_relation_model(sm)
    ok &= all(v == sp.eye(2) for v in inv.values())
    return bool(ok), "; ".join(parts) + f"; S f- = f+, det S = lemma, {', '.join(inv)} = I: {bool(ok)}"


def check_model_liouville(model) -> tuple[bool, str]:
    """The Liouville invariant log det M = sum_r tr(A_r) tau_r + sum log det S_i, derived; tr A_r equal
    to the trace of each region's Jacobian, det S_i the determinant of each saltation matrix and, where
    A_r is constant, det exp(A_r tau) = exp(tr A_r tau) (Jacobi's formula)."""
    from ..symbolic.derivation import liouville_invariant

    sm = M.resolve(model)
    logdet, taus, traces, dets = liouville_invariant(sm)
    tau = sp.Symbol("tau", positive=True)
    ok = all(M.is_zero(tr - r.jacobian.trace()) for tr, r in zip(traces, sm.regions))
    for r, tr in zip(sm.regions, traces):
        if not r.jacobian.has(sm.t):
            ok &= M.is_zero((r.jacobian * tau).exp().det() - sp.exp(tr * tau))
    ok &= all(M.is_zero(dets[s.name] - S.model_saltation(s.name, model=sm).det()) for s in sm.subsets)
    return bool(ok), f"log det M = {logdet}; tr A = {list(traces)}; det S = {sorted(set(dets.values()), key=str)}"


def check_model_grazing(model) -> tuple[bool, str]:
    """L_F h = x2 and L_F^2 h = q(t) at (u_b, 0) for every boundary (asymmetric ones included) and
    adjacent region; degenerate phases zero q; the 3/2 law of the top boundary."""
    sm = M.resolve(model)
    conds = G.all_grazing_conditions(sm)
    ok = all(g.Lh == sm.x[1] and M.is_zero(g.L2h_at_point - sm.forcing) for g in conds)
    ok &= all(g.h.subs(sm.x[0], g.point[0]) == 0 for g in conds)
    phases = G.degenerate_grazing_phases(sm)
    phase = sm.structure.forcing[0].phase if sm.structure.forcing else None
    ok_phi = all(M.is_zero(sp.expand(sm.forcing.subs(phase, p))) for p in phases)
    gc = G.grazing_correction(sm)
    expected = -G.k_g * 4 * sp.sqrt(2) / 3 * G.d ** sp.Rational(3, 2) / sp.sqrt(-G.a)
    ok_dv = sp.simplify(gc.delta_v - expected) == 0
    points = sorted({str(g.point) for g in conds})
    return bool(ok and ok_phi and ok_dv), (
        f"{len(conds)} boundary/region pairs at {', '.join(points)} give L2h = q(t): {ok}; "
        f"degenerate phases: {ok_phi}; delta_v = {gc.delta_v}: {ok_dv}"
    )


def check_model_sliding(model) -> tuple[bool, str]:
    """On every boundary x1 + delta x2 = u_b: F0 = (x2, -x2/delta) from (25) and from n.F0 = 0; the
    dsolve solution from (u_b, x20) satisfies (30) and its initial values."""
    sm = M.resolve(model)
    ok = True
    parts = []
    for B in sm.boundaries:
        p = SL.perturbed_sliding(B.name, sm)
        ok &= M.is_zero(p.F0_convex - p.F0)
        ok &= p.F0 == sp.Matrix([sm.x[1], -sm.x[1] / SL.delta])
        ok &= SL.unperturbed_sliding(B.name, sm).denominator == 0
    for sign in (1, -1):
        s = SL.sliding_solutions(sign, sm)
        ok &= s.dsolve_residual == sp.zeros(2, 1) and s.dsolve_initial == (s.sign, SL.x20)
        parts.append(f"x1(0)={s.sign}: x1 = {s.dsolve[0].rhs}")
    return bool(ok), "; ".join(parts)


# ---------------------------------------------------------------------------------------------
# n-coordinate models (gearsym.symbolic.nd)


def check_nd_fields(model) -> tuple[bool, str]:
    """Every region's field solves M a + C v + K q + sum_e l_e F_e^(b_e) = load + forcing (the
    equations multiplied back, not inverted), with the velocities as the first n components."""
    sm = M.resolve(model)
    st = sm.structure
    n = st.n
    q, v = sm.x[:n], sm.x[n:]
    Mm, C, K = sp.Matrix(st.mass), sp.Matrix(st.damping), sp.Matrix(st.stiffness)
    rhs = sp.Matrix(st.load)
    for f in st.forcing:
        rhs += sp.Matrix(f.amplitude) * sp.cos(f.order * st.omega * sm.t + f.phase)
    bad = []
    for r in sm.regions:
        res = Mm * r.field[n:, 0] + C * sp.Matrix(v) + K * sp.Matrix(q) - rhs
        for e, lab in zip(st.elements, r.branches):
            d = sum((e.direction[j] * q[j] for j in range(n)), sp.Integer(0))
            dd = sum((e.direction[j] * v[j] for j in range(n)), sp.Integer(0))
            g = {"+": d - e.gap_drive, "0": 0, "-": d + e.gap_back}[lab]
            damp = e.damping * dd if (e.damping_when == "always" or lab != "0") else 0
            res += sp.Matrix(e.direction) * (damp + e.stiffness_expr(st.omega, sm.t) * g)
        if any(sp.simplify(sp.expand(x)) != 0 for x in res) or list(r.field[:n, 0]) != list(v):
            bad.append(r.name)
    return not bad, (f"{len(sm.regions)} region fields solve the equations of motion with the region's branches"
                     if not bad else f"fields differ in {', '.join(bad)}")


def check_nd_saltation(model) -> tuple[bool, str]:
    """Every element crossing: S = I + (f+ - f-) grad h / (grad h . f-) maps f- to f+, is I on the
    boundary's tangent space, det S = grad h . f+ / grad h . f-; the jump is the same for every
    branch of the other elements; S = I exactly where the jump vanishes."""
    from ..symbolic import nd

    sm = M.resolve(model)
    dim = 2 * sm.structure.n
    cs = nd.crossings(sm.structure)
    ok = all(c.uniform and c.maps and c.tangent and sp.simplify(c.det - c.lemma) == 0
             and ((c.S == sp.eye(dim)) == (c.jump == sp.zeros(dim, 1))) for c in cs)
    ident = sum(c.S == sp.eye(dim) for c in cs)
    return bool(ok), f"{len(cs)} crossings ({ident} with S = I); det S = {sorted({str(c.det) for c in cs})}"


def check_nd_grazing(model) -> tuple[bool, str]:
    """Every element boundary h = delta_e - b: L_F h = delta_e' = l_e . v and L_F^2 h (= delta_e'')
    the same from the gap and from contact (a continuous field)."""
    from ..symbolic import nd

    sm = M.resolve(model)
    st = sm.structure
    n = st.n
    gs = nd.grazing(st)
    ok = all(sp.expand(g.Lh - sum((st.elements[g.element].direction[j] * sm.x[n + j] for j in range(n)),
                                  sp.Integer(0))) == 0 for g in gs)
    cont = all(g.continuous for g in gs)
    cont_expected = all(e.damping_when == "always" or e.damping == 0 for e in st.elements)
    return bool(ok and cont == cont_expected), (f"{len(gs)} element boundaries: L_F h = delta_e'; "
                                                f"L_F^2 h continuous: {cont}")


def check_nd_liouville(model) -> tuple[bool, str]:
    """tr A_r of every region equals -tr(M^-1 (C + sum_e d_e c_e l_e l_e^T)) (the damping that acts there)."""
    from ..symbolic import nd

    sm = M.resolve(model)
    tr, closed = nd.liouville_rates(sm.structure)
    ok = all(sp.expand(a - b) == 0 for a, b in zip(tr, closed))
    return bool(ok), f"tr A_r over {len(tr)} regions: {sorted({str(x) for x in tr})}"


def check_nd_sliding(model) -> tuple[bool, str]:
    """On every element's boundary the Filippov denominator is identically 0; on the perturbed
    boundary delta_e + delta delta_e' = b+ the Filippov field has delta_e'' = -delta_e'/delta."""
    from ..symbolic import nd

    sm = M.resolve(model)
    sl = nd.sliding(sm.structure)
    return all(s.ok for s in sl), "; ".join(f"l_{s.element + 1}.a0 = {s.normal_acceleration}" for s in sl)


#: The symbolic checks of :func:`model_checks` run for every model, n > 1 included.
ND_READY = True


def model_checks(model) -> tuple[tuple[str, object], ...]:
    """The symbolic checks of ``model`` as ``(name, () -> (passed, detail))`` pairs (the verify hook).

    :mod:`gearsym.verification` calls ``model_checks(model)`` of every check module that defines it when
    ``gearsym verify --config FILE`` names a model; ``CHECKS`` stays the paper's list.  A model with
    several coordinates gets the n-D checks (fields, saltation, grazing, Liouville rate, sliding).
    """
    if model is not None and getattr(getattr(model, "structure", None), "n", 1) > 1:
        return tuple((name, (lambda fn=fn: fn(model))) for name, fn in (
            ("nd_fields", check_nd_fields),
            ("nd_saltation", check_nd_saltation),
            ("nd_grazing", check_nd_grazing),
            ("nd_liouville", check_nd_liouville),
            ("nd_sliding", check_nd_sliding),
        ))
    return tuple((name, (lambda fn=fn: fn(model))) for name, fn in (
        ("model_fields", check_model_fields),
        ("model_saltation", check_model_saltation),
        ("model_liouville", check_model_liouville),
        ("model_grazing", check_model_grazing),
        ("model_sliding", check_model_sliding),
    ))
