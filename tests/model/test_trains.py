"""The train models (gearsym.model.trains) against their equations typed here, independently."""

import itertools

import pytest
import sympy as sp

from gearsym.errors import InputError
from gearsym.symbolic import regions as clearance
from gearsym.model.toml import model_from_table
from gearsym.model.trains import bearing_model, idler_model

t = sp.Symbol("t", real=True)
P = lambda name, **kw: sp.Symbol(name, **kw)  # noqa: E731
xi, k1 = P("xi", nonnegative=True), P("k1", nonnegative=True)
omega = P("omega", positive=True)
f_e, f_av, phi = P("f_e", real=True), P("f_av", real=True), P("phi", real=True)


def dz(s, w, branch):
    """The dead zone g(s; w) on one branch: '+' s - w, '0' zero, '-' s + w."""
    return {"+": s - w, "0": 0, "-": s + w}[branch]


def fields_of(model):
    """{branch labels: (x', v') field} of every region of ``model``'s derived structure."""
    sm = clearance.symbolic_model(model.structure)
    return {r.branches: r.field for r in sm.regions}, sm.x


def same(a, b):
    return all(sp.simplify(p - q) == 0 for p, q in zip(a, b))


def test_bearing_fields_are_the_issue_equations():
    """u'' + F_m = f_av + f_e w^2 cos(wt + phi); u_p''/mu_p + 2 zeta_p u_p'/mu_p + (kappa_p/mu_p)
    g(u_p; beta_p) + F_m = 0; the same for u_g with -F_m; F_m = 2 xi delta' + (1 + k1 cos wt) g(delta; 1),
    delta = u + u_p - u_g -- solved for the accelerations in each of the 27 regions."""
    mu_p, mu_g = P("mu_p", positive=True), P("mu_g", positive=True)
    z_p, z_g = P("zeta_p", nonnegative=True), P("zeta_g", nonnegative=True)
    ka_p, ka_g = P("kappa_p", positive=True), P("kappa_g", positive=True)
    b_p, b_g = P("beta_p", positive=True), P("beta_g", positive=True)
    fields, x = fields_of(bearing_model())
    assert len(fields) == 27
    u, up, ug, v, vp, vg = x
    A = sp.symbols("A0:3")
    for labs in itertools.product("+0-", repeat=3):
        delta, ddelta = u + up - ug, v + vp - vg
        Fm = 2 * xi * ddelta + (1 + k1 * sp.cos(omega * t)) * dz(delta, 1, labs[0])
        eqs = [A[0] + Fm - f_av - f_e * omega**2 * sp.cos(omega * t + phi),
               A[1] / mu_p + 2 * z_p * vp / mu_p + ka_p / mu_p * dz(up, b_p, labs[1]) + Fm,
               A[2] / mu_g + 2 * z_g * vg / mu_g + ka_g / mu_g * dz(ug, b_g, labs[2]) - Fm]
        sol = sp.solve(eqs, A, dict=True)[0]
        assert same(fields[labs], [v, vp, vg, sol[A[0]], sol[A[1]], sol[A[2]]]), labs


def test_bearing_defaults_and_names():
    m = bearing_model()
    assert m.as_dict() == {"xi": 0.024, "k1": 0.06, "omega": 0.61, "f_e": 0.25, "f_av": 0.1, "phi": 0.0,
                           "mu_p": 0.5, "zeta_p": 0.05, "kappa_p": 2.0, "beta_p": 0.5,
                           "mu_g": 0.5, "zeta_g": 0.05, "kappa_g": 2.0, "beta_g": 0.5}
    assert m.structure.coordinates == ("u", "u_p", "u_g")


def test_bearing_without_clearance_is_a_linear_spring():
    """beta_p = 0: g(u_p; 0) = u_p, the bearing a linear spring kappa_p/mu_p u_p; 9 regions."""
    mu_p, ka_p, z_p = P("mu_p", positive=True), P("kappa_p", positive=True), P("zeta_p", nonnegative=True)
    m = bearing_model(beta_p=0.0)
    assert "beta_p" not in m.parameters
    fields, x = fields_of(m)
    assert len(fields) == 9
    u, up, ug, v, vp, vg = x
    for labs, F in fields.items():
        Fm = 2 * xi * (v + vp - vg) + (1 + k1 * sp.cos(omega * t)) * dz(u + up - ug, 1, labs[0])
        assert sp.simplify(F[4] - mu_p * (-2 * z_p * vp / mu_p - ka_p / mu_p * up - Fm)) == 0


def test_rigid_bearing_limit_is_the_paper_model():
    """beta = 0, kappa_p = kappa_g = 1/eps: on the slow manifold u_p = eps p1, u_g = eps g1 the order-1
    terms of the bearing equations give p1 = -mu_p F_m, g1 = mu_g F_m, and the u equation at eps = 0
    is the paper's eq. (7)-(8): u'' = -2 xi u' - (1 + k1 cos wt) f(u) + f_av + f_e w^2 cos(wt + phi)."""
    eps = sp.Symbol("epsilon", positive=True)
    m = bearing_model(beta_p=0.0, beta_g=0.0)
    fields, x = fields_of(m)
    assert len(fields) == 3
    u, up, ug, v, vp, vg = x
    s = m.structure
    mu_p, mu_g = s.symbol("mu_p"), s.symbol("mu_g")
    p1, g1, dp1, dg1, ddp1, ddg1 = sp.symbols("p1 g1 dp1 dg1 ddp1 ddg1")
    for (lab,), F in fields.items():
        sub = {s.symbol("kappa_p"): 1 / eps, s.symbol("kappa_g"): 1 / eps,
               up: eps * p1, ug: eps * g1, vp: eps * dp1, vg: eps * dg1}
        Fm0 = 2 * xi * v + (1 + k1 * sp.cos(omega * t)) * dz(u, 1, lab)
        # u_p'' = eps p1'' must equal the field: order eps^0 fixes p1 (and g1)
        res_p = sp.limit(sp.expand(F[4].subs(sub) - eps * ddp1), eps, 0)
        res_g = sp.limit(sp.expand(F[5].subs(sub) - eps * ddg1), eps, 0)
        sol = sp.solve([res_p, res_g], [p1, g1], dict=True)[0]
        assert sp.simplify(sol[p1] + mu_p * Fm0) == 0 and sp.simplify(sol[g1] - mu_g * Fm0) == 0
        u_dd = sp.limit(sp.expand(F[3].subs(sub).subs(sol)), eps, 0)
        paper = -2 * xi * v - (1 + k1 * sp.cos(omega * t)) * dz(u, 1, lab) + f_av \
            + f_e * omega**2 * sp.cos(omega * t + phi)
        assert sp.simplify(u_dd - paper) == 0, lab


def test_idler_fields_are_the_derived_equations():
    """u_1'' + F_1 - mu_i F_2 = (1 - mu_i) f_av + f_e w^2 cos(wt + phi), u_2'' - mu_i F_1 +
    (mu_i + mu_g) F_2 = mu_g f_av + f_e2 w^2 cos(wt + phi_2), F_1 = 2 xi u_1' + (1 + k1 cos wt) g(u_1; 1),
    F_2 = 2 xi_2 u_2' + kappa (1 + k1_2 cos(wt + psi)) g(u_2; beta); every region."""
    mu_i, mu_g = P("mu_i", positive=True), P("mu_g", positive=True)
    xi_2, k1_2, psi = P("xi_2", nonnegative=True), P("k1_2", nonnegative=True), P("psi", real=True)
    kappa, beta = P("kappa", positive=True), P("beta", positive=True)
    f_e2, phi_2 = P("f_e2", real=True), P("phi_2", real=True)
    fields, x = fields_of(idler_model())
    assert len(fields) == 9
    u1, u2, v1, v2 = x
    for l1, l2 in itertools.product("+0-", repeat=2):
        F1 = 2 * xi * v1 + (1 + k1 * sp.cos(omega * t)) * dz(u1, 1, l1)
        F2 = 2 * xi_2 * v2 + kappa * (1 + k1_2 * sp.cos(omega * t + psi)) * dz(u2, beta, l2)
        a1 = -F1 + mu_i * F2 + (1 - mu_i) * f_av + f_e * omega**2 * sp.cos(omega * t + phi)
        a2 = mu_i * F1 - (mu_i + mu_g) * F2 + mu_g * f_av + f_e2 * omega**2 * sp.cos(omega * t + phi_2)
        assert same(fields[(l1, l2)], [v1, v2, a1, a2]), (l1, l2)


def test_idler_is_three_torsional_equations():
    """A second route: the three torsional equations I_i theta_i'' in equivalent masses (m_i = I_i/R_i^2,
    unit base radii), numerically at the defaults, give the same relative accelerations."""
    m = idler_model()
    mu_i, mu_g = m.mu_i, m.mu_g
    # m_e = 1, so m_2 = 1/mu_i, m_3 = 1/mu_g and m_1 from m_e = m_1 m_2 / (m_1 + m_2)
    m2, m3 = 1 / mu_i, 1 / mu_g
    m1 = m2 / (m2 - 1)
    F1, F2, T = sp.symbols("F1 F2 T")
    # theta_1'' = (T - F1)/m1, theta_2'' = (F1 - F2)/m2, theta_3'' = (F2 - T)/m3 (T_1/R_1 = T_3/R_3 = T)
    a1 = (T - F1) / m1 - (F1 - F2) / m2
    a2 = (F1 - F2) / m2 - (F2 - T) / m3
    fields, x = fields_of(m)
    u1, u2, v1, v2 = x
    F = fields[("+", "+")]
    vals = dict(zip(m.structure.symbols, m.values))
    sub = {u1: 1.3, u2: 1.7, v1: 0.2, v2: -0.1, t: 0.4}
    k = lambda ph, amp: 1 + amp * sp.cos(m.omega * 0.4 + ph)  # noqa: E731
    Fv1 = 2 * m.xi * 0.2 + k(0, m.k1) * (1.3 - 1)
    Fv2 = 2 * m.xi_2 * (-0.1) + m.kappa * k(m.psi, m.k1_2) * (1.7 - m.beta)
    e1 = m.f_e * m.omega**2 * sp.cos(m.omega * 0.4 + m.phi)
    e2 = m.f_e2 * m.omega**2 * sp.cos(m.omega * 0.4 + m.phi_2)
    want = [a1.subs({F1: Fv1, F2: Fv2, T: m.f_av}) + e1, a2.subs({F1: Fv1, F2: Fv2, T: m.f_av}) + e2]
    got = [F[2].subs(vals).subs(sub), F[3].subs(vals).subs(sub)]
    assert all(abs(float(a - b)) < 1e-12 for a, b in zip(got, want))


def test_train_forms_from_a_model_table():
    m = model_from_table({"form": "bearing_clearance", "f_av": 0.12, "kappa_g": 3})
    assert m.structure.name == "bearing_clearance" and m.f_av == 0.12 and m.kappa_g == 3.0
    i = model_from_table({"form": "idler", "psi": 0.5})
    assert i.structure.name == "idler" and i.psi == 0.5 and i.structure.n == 2
    with pytest.raises(InputError, match="did you mean 'zeta_p'"):
        model_from_table({"form": "bearing_clearance", "zeta_pp": 0.1})


def test_shipped_example_files_are_the_builders_defaults():
    import tomllib
    from pathlib import Path

    ex = Path(__file__).resolve().parents[2] / "gearsym" / "examples"
    for name, builder in (("bearing_clearance", bearing_model), ("idler", idler_model)):
        table = tomllib.loads((ex / f"{name}.toml").read_text())["model"]
        assert model_from_table(table) == builder(), name
        assert set(table) - {"form"} == set(builder().parameters), name  # every parameter spelt out
