"""The symbolic layer on a model other than the paper's: harmonics, asymmetric gap, contact damping.

Independent truths: the closed-form shear of contact damping (derived by hand below), det S = 1,
the Lie derivatives and sliding ODE written out by hand, and the finite-difference tangent of the
SciPy baseline (no saltation in it) across one crossing.
"""

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from gearsym.cli import main
from gearsym.model import gear_model, paper_model
from gearsym.model.toml import model_from_table
from gearsym.symbolic import grazing as G
from gearsym.symbolic import paper as M
from gearsym.symbolic import saltation as S
from gearsym.symbolic import sliding as SL

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "gearsym" / "examples" / "gear_general.toml"
GENERAL = model_from_table(tomllib.loads(EXAMPLE.read_text())["model"])
SM = M.resolve(GENERAL)
x1, x2, t = SM.x[0], SM.x[1], SM.t
xi, omega, bb = (GENERAL.structure.symbol(n) for n in ("xi", "omega", "backlash_back"))


def test_contact_damping_saltation_closed_form():
    # Entering contact through u = b (from the gap, where u'' = q(t), into contact, where
    # u'' = q - c u' - k (u - b)): on the boundary the fields differ by (0, -c v), grad h = (1, 0),
    # grad h . f- = v, so S = I + (0, -c v)^T (1, 0) / v = [[1, 0], [-c, 1]]; leaving, +c.
    c = 2 * xi
    enter, leave = sp.Matrix([[1, 0], [-c, 1]]), sp.Matrix([[1, 0], [c, 1]])
    expected = {"dD21": enter, "dD23": enter, "dD12": leave, "dD32": leave}
    for name, E in expected.items():
        got = S.model_saltation(name, model=GENERAL)
        assert got == E, name
        assert got.det() == 1
        assert S.saltation_determinant(name, GENERAL) == 1


def test_saltation_is_identity_without_contact_damping():
    for model in (paper_model(), gear_model(backlash_back=0.6, k=[0.06, 0.03])):
        for s in M.resolve(model).subsets:
            assert S.model_saltation(s.name, model=model) == sp.eye(2)
            assert S.field_jump(s.name, model) == sp.zeros(2, 1)


def test_inverse_pairs_and_chains_general():
    inv = S.inverse_relation_model(GENERAL)
    assert set(inv) == {"S12*S21", "S32*S23"} and all(v == sp.eye(2) for v in inv.values())
    f, breaks = S.periodic_mapping_chain(["P1", "P2", "P3", "P4"], model=GENERAL)
    assert f == ["S21", "P4", "S32", "P3", "S23", "P2", "S12", "P1"] and not breaks


def test_grazing_at_asymmetric_boundary():
    f_e, f_e2, f_av = (GENERAL.structure.symbol(n) for n in ("f_e", "f_e2", "f_av"))
    phi, phi2 = GENERAL.structure.symbol("phi"), GENERAL.structure.symbol("phi2")
    q = f_av + f_e * omega**2 * sp.cos(omega * t + phi) + 4 * f_e2 * omega**2 * sp.cos(2 * omega * t + phi2)
    for region in ("D2", "D3"):
        g = G.grazing_conditions("D23", region, GENERAL)
        assert g.point == (-bb, 0)
        assert sp.simplify(g.h - (x1 + bb)) == 0
        assert g.Lh == x2
        assert sp.simplify(g.L2h_at_point - q) == 0
    assert float(G.grazing_conditions("D23", "D3", GENERAL).point[0].subs(bb, GENERAL.backlash_back)) == -0.6
    assert G.touching_side("D23", -0.1, GENERAL) == "D3"
    for p in G.degenerate_grazing_phases(GENERAL):
        assert sp.simplify(sp.expand(q.subs(phi, p))) == 0


def test_sliding_solution_satisfies_its_ode_general():
    delta, x20 = SL.delta, SL.x20
    for sign, ub in ((1, 1), (-1, -bb)):
        s = SL.sliding_solutions(sign, GENERAL)
        X1, X2 = s.dsolve[0].rhs, s.dsolve[1].rhs
        # (30) written out: x1' = x2, x2' = -x2/delta
        assert sp.simplify(X1.diff(t) - X2) == 0
        assert sp.simplify(X2.diff(t) + X2 / delta) == 0
        assert sp.simplify(X1.subs(t, 0) - ub) == 0 and X2.subs(t, 0) == x20
        assert sp.simplify(X1 - (ub + delta * x20 * (1 - sp.exp(-t / delta)))) == 0
    p = SL.perturbed_sliding("D23", GENERAL)
    assert p.F0 == sp.Matrix([x2, -x2 / delta])
    assert sp.simplify(p.F0_convex - p.F0) == sp.zeros(2, 1)


def test_liouville_invariant_per_model():
    from gearsym.symbolic.derivation import liouville_invariant

    logdet, taus, traces, _ = liouville_invariant(GENERAL)
    assert traces == (-2 * xi, 0, -2 * xi)
    assert sp.simplify(logdet + 2 * xi * (taus["D1"] + taus["D3"])) == 0
    logdet, taus, _, _ = liouville_invariant(paper_model())
    assert sp.simplify(logdet + 2 * M.xi * sum(taus.values())) == 0


def test_tangent_jump_matches_saltation():
    from gearsym.verification.tangent_jump import tangent_jump

    c = 2 * GENERAL.xi
    for name in ("dD21", "dD12", "dD23", "dD32"):
        r = tangent_jump(GENERAL, name)
        assert r["error"] < 1e-6, (name, r["error"])
        assert r["error_without_S"] > 1e-2  # the shear is visible in the tangent
        entering = name in ("dD21", "dD23")
        assert r["S"] == pytest.approx(np.array([[1, 0], [-c if entering else c, 1]]), abs=1e-15)
        # det of the finite-difference Jacobian: exp(-2 xi * time in contact) (Liouville, det S = 1)
        in_contact = (r["t1"] - r["tc"]) if entering else (r["tc"] - r["t0"])
        assert r["det_fd"] == pytest.approx(math.exp(-c * in_contact), abs=1e-6)


def test_general_derivation_document(tmp_path, capsys):
    from gearsym.symbolic.derivation import build_derivation, derivation_name

    doc = build_derivation(GENERAL)
    assert all(ok for _, ok, _ in doc.checks())
    titles = [s.title for s in doc.sections]
    assert titles == ["The model", "The piecewise-smooth system", "Saltation matrices", "Grazing",
                      "Sliding along the boundaries"]
    assert derivation_name(GENERAL) == "gear.tex"
    assert main(["derive", "--config", str(EXAMPLE), "--out", str(tmp_path), "--no-pdf"]) == 0
    assert not (tmp_path / "gear_pair.tex").exists()
    text = (tmp_path / "gear_general.tex").read_text()  # an unnamed model: the file's stem
    sal = text[text.index(r"\section{Saltation matrices}"):text.index(r"\section{Grazing}")]
    # the shear on the boundary, printed by SymPy: S_21 = [[1, 0], [-2 xi, 1]]
    assert r"S_{21} = \left[\begin{matrix}1 & 0\\- 2 \xi & 1\end{matrix}\right]" in sal
    assert r"\log{\left(\operatorname{det}{\left(M \right)} \right)} = - 2 \xi \left(\tau_{D1} + \tau_{D3}\right)" in sal
    assert "Corrections" not in text and "b_{b}" in text


def test_verify_with_config_runs_model_checks(capsys):
    code = main(["verify", "--config", str(EXAMPLE), "--json", "--only", "model_saltation", "model_liouville",
                 "model_sliding"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["passed"]
    assert [c["name"] for c in out["checks"]] == ["model_saltation", "model_liouville", "model_sliding"]
    assert "[-2*xi, 1]" in out["checks"][0]["detail"]


def test_verify_without_config_keeps_paper_checks():
    from gearsym.verification import available_checks

    names = [n for n, _ in available_checks()]
    assert "model_saltation" not in names and "saltation_tangent_jump" not in names
    assert names[:5] == ["reduction_eq5", "nondimensional_eq7", "saltation_identity", "grazing_conditions",
                         "sliding_solution_eq31"]


def test_element_form_model_derivation_and_checks():
    """A model written in the element form, with float coefficients and a named back gap."""
    from gearsym.verification.symbolic import model_checks
    from gearsym.symbolic.derivation import build_derivation, derivation_name

    tab = {"name": "two gaps", "coordinates": ["u"], "mass": [[1.0]], "omega": 0.8, "load": [0.1],
           "parameters": {"c": 0.05, "g": 0.5},
           "element": [{"name": "mesh", "direction": [1.0], "gap": [1.0, "g"], "stiffness": [1.0, 0.1],
                        "damping": "c", "damping_when": "contact"}],
           "forcing": [{"order": 1, "amplitude": [0.2], "phase": 0.0}]}
    model = model_from_table(tab)
    assert derivation_name(model) == "two_gaps.tex"
    assert all(ok for _, ok, _ in build_derivation(model).checks())
    for name, fn in model_checks(model):
        assert fn()[0], name
    c = model.structure.symbol("c")
    assert S.model_saltation("dD23", model=model) == sp.Matrix([[1, 0], [-c, 1]])
