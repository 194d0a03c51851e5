"""The model object: structure, values, model files, and what the code generation makes of them.

Truths used: the paper's eq. (7) and the issue's gear-form equation written out here by hand;
closed forms of the rectangular-wave Fourier coefficients and an FFT of the wave; dense sampling
of k(t); the fields evaluated directly against the generated linear-harmonic split.
"""

import math
import pickle
import tomllib
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from gearsym import GearParams, InputError
from gearsym.codegen import compiled
from gearsym.model import as_model, gear_model, paper_model, rectangular_wave
from gearsym.symbolic.regions import symbolic_model
from gearsym.model.gear import F_AV, F_E, K1, OMEGA, PHI, XI
from gearsym.model.spec import stiffness_minimum
from gearsym.model.toml import model_from_table

EXAMPLES = Path(__file__).resolve().parents[2] / "gearsym" / "examples"
t, x1, x2 = sp.symbols("t x1 x2", real=True)


def general():
    return model_from_table(tomllib.loads((EXAMPLES / "gear_general.toml").read_text())["model"])


def test_paper_structure_is_eq7():
    sm = symbolic_model(paper_model().structure)
    k = 1 + K1 * sp.cos(OMEGA * t)
    q = F_AV + F_E * OMEGA**2 * sp.cos(OMEGA * t + PHI)
    expected = {"D1": x1 - 1, "D2": 0, "D3": x1 + 1}
    for r in sm.regions:
        acc = -2 * XI * x2 - k * expected[r.name] + q
        assert sp.simplify(r.field[1] - acc) == 0
        assert r.field[0] == x2
    assert [float(b.value) for b in sm.boundaries] == [1.0, -1.0]


def test_gear_form_is_the_issue_equation():
    m = general()
    s = m.structure
    sm = symbolic_model(s)
    sym = {n: s.symbol(n) for n in s.parameters}
    w = sym["omega"]
    k = (1 + sym["k1"] * sp.cos(w * t + sym["psi1"]) + sym["k2"] * sp.cos(2 * w * t + sym["psi2"]))
    q = (sym["f_av"] + w**2 * (sym["f_e"] * sp.cos(w * t + sym["phi"])
                                + 4 * sym["f_e2"] * sp.cos(2 * w * t + sym["phi2"])))
    bb = sym["backlash_back"]
    f = {"D1": x1 - 1, "D2": 0, "D3": x1 + bb}
    d = {"D1": 1, "D2": 0, "D3": 1}  # damping only in contact
    for r in sm.regions:
        acc = -2 * sym["xi"] * d[r.name] * x2 - k * f[r.name] + q
        assert sp.simplify(r.field[1] - acc) == 0
    assert compiled(m).bounds(m).tolist() == [1.0, -0.6]


@pytest.mark.parametrize("which", ["paper", "general"])
def test_harmonic_split_reproduces_the_field(which):
    m = paper_model(f_av=0.1, phi=0.4) if which == "paper" else general()
    cm = compiled(m)
    A, W = cm.tables(m)
    H = cm.harmonics
    rng = np.random.default_rng(1)
    for _ in range(20):
        tt, u, v = rng.uniform(-20, 20), rng.uniform(-3, 3), rng.uniform(-2, 2)
        beta = [1.0] + [f(mm * m.omega * tt) for mm in range(1, H + 1) for f in (math.cos, math.sin)]
        for r in range(cm.regions):
            split = sum(b * (A[r, q] @ [u, v] + W[r, q]) for q, b in enumerate(beta))
            np.testing.assert_allclose(split, cm.field(r, tt, (u, v), m), rtol=0, atol=1e-13)


def test_contact_damping_jump_tables():
    m = general()
    JV, J0 = compiled(m).jump_tables(m)
    c = 2 * m.xi
    # F(D1) - F(D2) on u = 1 is -c u' (damping switches on), F(D2) - F(D3) on u = -0.6 is +c u'
    assert JV[0, 0].tolist() == [0.0, -c] and JV[1, 0].tolist() == [0.0, c]
    assert np.all(JV[:, 1:] == 0) and np.all(J0 == 0)
    JVp, J0p = compiled(paper_model()).jump_tables(paper_model())
    assert np.all(JVp == 0) and np.all(J0p == 0)


def test_rectangular_wave_against_closed_form_and_fft():
    eps, r, N = 1.63, 1.8, 6
    k = rectangular_wave(eps, r, N)
    mean = 1 + (r - 1) * (eps - 1)
    closed = [2 * (r - 1) * math.sin(m * math.pi * (eps - 1)) / (m * math.pi) / mean
              for m in range(1, N + 1)]
    np.testing.assert_allclose(k, closed, rtol=1e-13, atol=1e-15)
    # FFT of the sampled wave (double contact for |theta| < pi (eps - 1))
    n = 1 << 16
    th = -math.pi + 2 * math.pi * np.arange(n) / n
    wave = np.where(np.abs(th) < math.pi * (eps - 1), r, 1.0) / mean
    c = np.fft.rfft(wave) / n
    fft_k = [2 * (c[m] * np.exp(-1j * m * math.pi)).real for m in range(1, N + 1)]
    np.testing.assert_allclose(k, fft_k, atol=2e-4)


def test_stiffness_minimum_against_dense_sampling():
    rng = np.random.default_rng(3)
    for _ in range(20):
        harm = [(m, rng.uniform(-0.3, 0.3), rng.uniform(0, 6.3)) for m in range(1, 4)]
        th = np.linspace(0, 2 * np.pi, 200001)
        dense = 1.0 + sum(a * np.cos(m * th + p) for m, a, p in harm)
        assert abs(stiffness_minimum(1.0, harm) - dense.min()) < 1e-9


def test_model_values_hash_pickle_and_with():
    m = general()
    assert m.k2 == 0.03 and m.backlash_back == 0.6 and m.period == 2 * math.pi / 0.61
    back = pickle.loads(pickle.dumps(m))
    assert back == m and hash(back) == hash(m)
    assert back.structure.fingerprint == m.structure.fingerprint
    assert m.with_(k2=0.05).k2 == 0.05 and m.k2 == 0.03
    with pytest.raises(InputError, match="did you mean 'backlash_back'"):
        m.with_(backlash_bak=0.1)
    with pytest.raises(InputError, match="k\\(t\\) reaches"):
        m.with_(k2=1.5)
    assert as_model(GearParams(f_av=0.1)) == paper_model(f_av=0.1)
    assert paper_model().structure == gear_model().structure  # the gear form's defaults are the paper


def test_paper_shorthand_is_the_paper_model():
    m = model_from_table({"xi": 0.03, "f_av": 0.2})
    assert m.structure == paper_model().structure and m.xi == 0.03 and m.f_av == 0.2
    one = model_from_table({"k": [0.06], "f_e": [0.25], "phi": [0.0]})
    assert one.structure == paper_model().structure


def test_every_schema_key_is_accepted_by_the_parser():
    """Each key of SCHEMA is a key the model-file parser reads (no documented key is dead)."""
    from gearsym.model import toml as T

    parsed = set(T.GEAR_KEYS) | set(T.ELEMENT_FORM_KEYS)
    parsed |= {f"stiffness.{k}" for k in T.RECT_KEYS} | {f"element.{k}" for k in T.ELEMENT_KEYS}
    parsed |= {f"forcing.{k}" for k in T.FORCING_KEYS}
    from gearsym.model.trains import TRAIN_FORMS

    parsed |= {"form"} | {k for _, keys in TRAIN_FORMS.values() for k in keys}
    assert {k for k, *_ in T.SCHEMA} <= parsed


BEARING = """
[model]
name = "bearing"
coordinates = ["u", "u_p", "u_g"]
omega = 0.61
mass = [[1, 0, 0], [0, 2, 0], [0, 0, 2]]
linear_damping = [[0, 0, 0], [0, 0.2, 0], [0, 0, 0.2]]
load = [0.1, 0, 0]
[model.parameters]
kappa = 4.0
[[model.element]]
name = "mesh"
direction = [1, 1, -1]
gap = 1
stiffness = [1, 0.06]
damping = 0.048
[[model.element]]
direction = [0, 1, 0]
gap = 0.5
stiffness = ["kappa"]
[[model.element]]
direction = [0, 0, 1]
gap = 0.5
stiffness = ["kappa"]
[[model.forcing]]
order = 1
amplitude = [0.25, 0, 0]
omega_power = 2
"""


def test_multi_coordinate_regions_are_branch_products():
    """n = 3, three clearances: 27 regions; fields against the issue's bearing equations."""
    m = model_from_table(tomllib.loads(BEARING)["model"])
    sm = symbolic_model(m.structure)
    assert len(sm.regions) == 27 and len(sm.boundaries) == 6 and len(sm.subsets) == 12
    u, up, ug, v, vp, vg = sp.symbols("x1:7", real=True)
    w, kap = m.structure.symbol("omega"), m.structure.symbol("kappa")
    g = {"+": lambda d, b: d - b, "0": lambda d, b: 0, "-": lambda d, b: d + b}
    for r in sm.regions:
        lm, lp, lg = r.branches
        delta, ddelta = u + up - ug, v + vp - vg
        Fm = sp.Rational(48, 1000) * ddelta + (1 + sp.Rational(6, 100) * sp.cos(w * t)) * g[lm](delta, 1)
        rhs = [sp.Rational(1, 10) + sp.Rational(1, 4) * w**2 * sp.cos(w * t) - Fm,
               (-sp.Rational(2, 10) * vp - kap * g[lp](up, sp.Rational(1, 2)) - Fm) / 2,
               (-sp.Rational(2, 10) * vg - kap * g[lg](ug, sp.Rational(1, 2)) + Fm) / 2]
        for i in range(3):
            assert r.field[i] == (v, vp, vg)[i]
            diff = sp.nsimplify(sp.expand(r.field[3 + i] - rhs[i]), rational=True)
            assert sp.simplify(diff) == 0, (r.name, i, diff)
    assert m.kappa == 4.0 and "kappa" in m.parameters


def test_multi_coordinate_state_of_wrong_length_is_refused_in_one_line():
    from gearsym.numeric.engine.flow import run_batch

    m = model_from_table(tomllib.loads(BEARING)["model"])
    with pytest.raises(InputError, match=r"shape \(6,\) or \(N, 6\): \(u, u_p, u_g, u', u_p', u_g'\)"):
        run_batch(m, (0.0, 0.0))
