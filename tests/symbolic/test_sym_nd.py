"""The symbolic layer on n-coordinate models (gearsym.symbolic.nd, derive and verify with --config).

Independent truths: the closed-form shear of contact damping in n-D (S = I + [[0, 0], [-c M^-1 l
l^T, 0]], derived by hand below), the Liouville rate -2 (zeta_p + zeta_g) - 2 xi (1 + mu_p + mu_g)
of the bearing model and the grazing acceleration of the idler's first mesh, both written out here.
"""

import json
from pathlib import Path

import sympy as sp

from gearsym.cli import main
from gearsym.model.toml import model_from_table
from gearsym.model.trains import bearing_model, idler_model
from gearsym.symbolic import nd

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "gearsym" / "examples"


def test_contact_damping_shear_in_two_coordinates():
    """Entering contact (0 -> p) with damping only in contact: S = I + [[0, 0], [-c M^-1 l l^T, 0]]."""
    tab = {"name": "two", "coordinates": ["a", "b"], "mass": [[1, 0], [0, 2]], "omega": 0.7,
           "load": [0.1, 0], "linear_stiffness": [[0, 0], [0, 1]],
           "element": [{"name": "mesh", "direction": [1, -1], "gap": 1, "stiffness": [1, 0.1],
                        "damping": 0.3, "damping_when": "contact"}],
           "forcing": [{"order": 1, "amplitude": [0.2, 0]}]}
    model = model_from_table(tab)
    cs = {c.code: c for c in nd.crossings(model.structure)}
    l = sp.Matrix([1, -1])
    Minv = sp.Matrix([[1, 0], [0, sp.Rational(1, 2)]])
    block = -sp.Rational(3, 10) * Minv * l * l.T
    want = sp.eye(4) + sp.Matrix(sp.BlockMatrix([[sp.zeros(2), sp.zeros(2)], [block, sp.zeros(2)]]))
    assert (cs[1].S - want).applyfunc(lambda e: sp.nsimplify(sp.simplify(e))) == sp.zeros(4)
    assert sp.simplify(cs[1].det - 1) == 0 and cs[1].maps and cs[1].tangent and cs[1].uniform
    # leaving contact (p -> 0) is the inverse shear
    assert (cs[0].S * cs[1].S - sp.eye(4)).applyfunc(sp.simplify) == sp.zeros(4)


def test_bearing_liouville_rate_closed_form():
    s = bearing_model().structure
    tr, closed = nd.liouville_rates(s)
    xi, mp, mg, zp, zg = (s.symbol(n) for n in ("xi", "mu_p", "mu_g", "zeta_p", "zeta_g"))
    want = -2 * (zp + zg) - 2 * xi * (1 + mp + mg)
    assert len(tr) == 27 and all(sp.expand(x - want) == 0 for x in tr)
    assert all(c.S == sp.eye(6) for c in nd.crossings(s))


def test_idler_grazing_acceleration():
    """Mesh 1 at u_1 = 1, u_1' = 0 with mesh 2 in its gap: u_1'' = (1 - mu_i) f_av + f_e w^2 cos(wt + phi)
    + mu_i 2 xi_2 u_2' (F_1 = 0 there, F_2 its damping only)."""
    s = idler_model().structure
    g = nd.grazing(s)[0]
    x1, x2, v1, v2 = sp.symbols("x1:5", real=True)
    t = sp.Symbol("t", real=True)
    f_av, f_e, omega, phi, mu_i, xi_2 = (s.symbol(n) for n in ("f_av", "f_e", "omega", "phi", "mu_i", "xi_2"))
    want = (1 - mu_i) * f_av + f_e * omega**2 * sp.cos(omega * t + phi) + mu_i * 2 * xi_2 * v2
    assert g.Lh == v1
    assert sp.simplify(g.L2h_inside.subs(v1, 0) - want) == 0 and g.continuous


def test_nd_sliding_normal_dynamics():
    for s in (idler_model().structure, bearing_model().structure):
        for sl in nd.sliding(s):
            assert sl.denominator == 0 and sl.ok


def test_derive_nd_examples(tmp_path, capsys):
    for name, regions in (("bearing_clearance", 27), ("idler", 9)):
        assert main(["derive", "--config", str(EXAMPLES / f"{name}.toml"), "--out", str(tmp_path), "--no-pdf"]) == 0
        text = (tmp_path / f"{name}.tex").read_text()
        assert "FAILED" not in text and text.count(r"\textbf{passed}") >= 10
        for sec in ("to the dimensionless model", "The model", "Regions", "saltation matrices", "Grazing",
                    "Liouville", "Sliding"):
            assert sec in text, sec
        # every region is listed once in the region table
        sm_names = [r.name for r in __import__("gearsym.symbolic.regions", fromlist=["x"]).symbolic_model(
            (bearing_model() if name == "bearing_clearance" else idler_model()).structure).regions]
        assert len(sm_names) == regions
        assert all(f"\\texttt{{{n.replace('_', chr(92) + '_')}}}" in text for n in sm_names)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bearing_clearance.tex", "idler.tex"]


def test_verify_nd_runs_every_check(capsys):
    """verify --config on an n-D example: the symbolic n-D checks and every numeric check run
    (none reported not run) and pass."""
    code = main(["verify", "--config", str(EXAMPLES / "idler.toml"), "--json"])
    out = json.loads(capsys.readouterr().out)
    names = [c["name"] for c in out["checks"]]
    assert code == 0 and out["passed"] and not out.get("not_run")
    assert names[:5] == ["nd_fields", "nd_saltation", "nd_grazing", "nd_liouville", "nd_sliding"]
    assert {"mpmath_agreement", "tangent_vs_mpmath", "floquet_vs_scipy_fd", "monodromy_determinant",
            "lyapunov_sum", "saltation_tangent_jump"} <= set(names)
    assert all(c["passed"] is True for c in out["checks"])
