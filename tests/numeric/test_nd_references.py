"""The two references in n-D (n = 3, the bearing-clearance model with 27 regions): the SciPy
event-driven baseline (gearsym.numeric.reference.baseline) against the mpmath Taylor-series reference
(gearsym.numeric.reference.precise), which share no code, and both against the Liouville invariant
det M = exp(int tr A dt) prod det S (gearsym.symbolic.liouville, derived with SymPy).

The model is the draft pinion-gear pair with radial bearing clearances, q = (u, u_p, u_g):
mesh delta = u + u_p - u_g with gap 1, bearings delta = u_p, u_g with gaps 1/2 (``bearing_model``).
From rest its bearings move symmetrically (u_g = -u_p), so both bearings change branch at the
same instant: every such pair is two elements crossing together.
"""

from __future__ import annotations

import random

import mpmath
import numpy as np
import pytest
from mpmath import mp, mpf

from gearsym import InputError
from gearsym.codegen import compiled
from gearsym.labels import CODES_PER_ELEMENT, OFFSET_DIRECTION_INDEX, OFFSET_SIDE_INDEX
from gearsym.numeric.engine.liouville import expected_log_det
from gearsym.symbolic.liouville import liouville
from gearsym.model.toml import model_from_table
from gearsym.numeric.reference.baseline import baseline_monodromy, baseline_poincare, baseline_trajectory
from gearsym.numeric.reference.precise import precise_field, precise_flow, precise_poincare, precise_tables

BEARING = {
    "name": "bearing", "coordinates": ["u", "u_p", "u_g"], "omega": 0.61,
    "mass": [[1, 0, 0], [0, "m_p", 0], [0, 0, "m_g"]],
    "linear_damping": [[0, 0, 0], [0, "c_p", 0], [0, 0, "c_g"]], "load": ["f_av", 0, 0],
    "parameters": {"f_av": 0.1, "f_e": 0.25, "phi": 0.0, "k1": 0.06, "c_mesh": 0.048, "m_p": 2.0,
                   "m_g": 2.0, "c_p": 0.2, "c_g": 0.2, "k_p": 4.0, "k_g": 4.0, "beta_p": 0.5,
                   "beta_g": 0.5},
    "element": [
        {"name": "mesh", "direction": [1, 1, -1], "gap": 1, "stiffness": [1, "k1"], "damping": "c_mesh"},
        {"name": "bearing_p", "direction": [0, 1, 0], "gap": "beta_p", "stiffness": ["k_p"]},
        {"name": "bearing_g", "direction": [0, 0, 1], "gap": "beta_g", "stiffness": ["k_g"]},
    ],
    "forcing": [{"order": 1, "amplitude": ["f_e", 0, 0], "omega_power": 2, "phase": "phi"}],
}
#: an asymmetric start: the pinion bearing in contact, the gear's free, the mesh in contact
IMPACT_START = (1.5, 0.6, -0.3, 0.0, 0.2, 0.0)


def bearing_model(mesh_damping: str = "always"):
    """The n = 3 bearing-clearance model (module docstring); mesh damping always or in contact."""
    import copy

    table = copy.deepcopy(BEARING)
    table["element"][0]["damping_when"] = mesh_damping
    return model_from_table(table)


def _floats(states):
    return np.array([[float(v) for v in s] for s in states])


def _canonical(crossings, within=1e-7):
    """(t, code) pairs in time order, those within ``within`` of each other (crossings at the
    same instant, whose order is arbitrary) by code."""
    out, group = [], []
    for t, c in sorted(crossings):
        if group and t - group[-1][0] > within:
            out += sorted(group, key=lambda tc: tc[1])
            group = []
        group.append((t, c))
    return out + sorted(group, key=lambda tc: tc[1])


def _crossing_list(model, x0, t1):
    """Baseline crossings and 40-digit mpmath crossings on [0, t1], each as (t, code) in time
    order (:func:`_canonical`)."""
    tr = baseline_trajectory(model, x0, 0.0, float(t1), rtol=1e-12, atol=1e-14)
    with mp.workdps(40):
        ref = precise_flow(model, x0, 0, [t1], dps=30)
    base = _canonical((c[0], c[3]) for c in tr["crossings"])
    prec = _canonical((float(c.t), c.code) for c in ref.crossings)
    return tr, ref, base, prec


def test_model_is_what_the_tests_claim():
    m = bearing_model()
    cm = compiled(m)
    L, G = cm.geometry(m)
    assert m.structure.n == 3 and cm.regions == 27
    np.testing.assert_array_equal(L, [[1, 1, -1], [0, 1, 0], [0, 0, 1]])
    np.testing.assert_array_equal(G, [[1, 1], [0.5, 0.5], [0.5, 0.5]])


def test_reference_field_and_tables_equal_codegen_in_every_region():
    """Two derivations of the 27 fields: the reference's own mpmath assembly from the model's
    data (M^-1 (load + forcing - C q' - K q - sum_e l_e F_e)) and SymPy's (codegen)."""
    m = bearing_model("contact")
    cm = compiled(m)
    rng = random.Random(5)
    for r in range(cm.regions):
        t = rng.uniform(-30, 30)
        x = [rng.uniform(-2, 2) for _ in range(6)]
        mine = precise_field(m, r, t, x, dps=40)
        with mp.workdps(50):
            ref = cm.mp_fields[r](mpf(t), *(mpf(v) for v in x), *(mpf(a) for a in m.values))
            assert max(abs(a - b) / (1 + abs(b)) for a, b in zip(mine, ref)) < mpf(10) ** -35
    A, W = cm.tables(m)
    with mp.workdps(30):
        tab = precise_tables(m)
    np.testing.assert_allclose(np.array(tab.A, dtype=float), A, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(np.array(tab.W, dtype=float), W, rtol=1e-14, atol=1e-15)
    names = [reg.name for reg in cm.symbolic.regions]
    assert list(tab.names) == names


def test_reference_converges_in_its_digits():
    """dps 30 against dps 45 over two periods with impacts: the reference is good to far below
    the 1e-11 the engine is held to (1e-14 needed)."""
    m = bearing_model()
    a = _floats(precise_poincare(m, IMPACT_START, 2, dps=30))
    with mp.workdps(60):
        b30 = precise_poincare(m, IMPACT_START, 2, dps=30)
        b45 = precise_poincare(m, IMPACT_START, 2, dps=45)
        assert max(abs(u - v) for p, q in zip(b30, b45) for u, v in zip(p, q)) < mpf(10) ** -28
    assert np.all(np.isfinite(a))


@pytest.mark.parametrize("start", ["rest", "impacts"])
def test_baseline_poincare_points_agree_with_mpmath_over_4_periods(start):
    m = bearing_model()
    x0 = (0.0,) * 6 if start == "rest" else IMPACT_START
    base = baseline_poincare(m, None if start == "rest" else x0, n_transient=0, n_record=5)
    ref = _floats(precise_poincare(m, x0, 4, dps=30))
    assert base.shape == (5, 6)
    np.testing.assert_allclose(base, ref, rtol=0, atol=1e-8)
    assert np.max(np.abs(ref[-1] - ref[0])) > 0.1  # it moved


@pytest.mark.parametrize("start", ["rest", "impacts"])
def test_crossings_of_every_element_agree(start):
    m = bearing_model()
    x0 = (0.0,) * 6 if start == "rest" else IMPACT_START
    tr, ref, base, prec = _crossing_list(m, x0, 2 * m.period)
    assert [c for _, c in base] == [c for _, c in prec]
    np.testing.assert_allclose([t for t, _ in base], [t for t, _ in prec], rtol=0, atol=1e-8)
    # every element crosses, both bearings impact (codes 4 e + offset of elements 1 and 2)
    codes = {c for _, c in prec}
    assert {c // 4 for c in codes} == {0, 1, 2}
    assert {4, 5, 6, 7} & codes and {8, 9, 10, 11} & codes
    # the crossing states: delta_e on the face, the baseline's x within tolerance of mpmath's
    L, G = compiled(m).geometry(m)
    for c in ref.crossings:
        e, off = divmod(c.code, 4)
        face = G[e, 0] if off in (0, 1) else -G[e, 1]
        assert abs(float(L[e] @ np.array([float(v) for v in c.x[:3]])) - face) < 1e-25 + 1e-15
    for c in tr["crossings"]:
        e, off = divmod(c[3], 4)
        assert c[2] == e and c[4] == compiled(m).symbolic.subset_by_code(c[3]).name


def test_two_elements_crossing_together_and_within_a_short_interval():
    """From rest the bearings are symmetric (u_g = -u_p): they leave/enter contact at the same
    instant.  A small asymmetry in the start splits each pair by a short interval; both references
    must still see both crossings, in the same order, at the same times."""
    m = bearing_model()
    T = m.period
    _, ref, base, prec = _crossing_list(m, (0.0,) * 6, T)
    pairs = [(a, b) for a, b in zip(ref.crossings, ref.crossings[1:]) if {a.code // 4, b.code // 4} == {1, 2}
             and a.t == b.t]
    assert pairs, "the symmetric start has simultaneous bearing crossings"
    x0 = (0.0, 0.0, 0.0, 0.0, 1e-4, 0.0)
    _, ref, base, prec = _crossing_list(m, x0, T)
    assert [c for _, c in base] == [c for _, c in prec]
    np.testing.assert_allclose([t for t, _ in base], [t for t, _ in prec], rtol=0, atol=1e-8)
    gaps = [b[0] - a[0] for a, b in zip(prec, prec[1:]) if {a[1] // 4, b[1] // 4} == {1, 2}]
    assert min(gaps) < 1e-2 and min(gaps) > 0  # two elements within a short interval


def test_fd_monodromy_determinant_equals_liouville_always_on_damping():
    """Damping always on: tr A is the same constant in every region and det S = 1, so
    det M = exp(tr A T), tr A = -(c_p/m_p + c_g/m_g + c_mesh l^T M^-1 l) = -0.296."""
    m = bearing_model()
    L = liouville(m.structure)
    assert len(set(L.trace)) == 1 and set(L.det_s.values()) == {1}
    T = m.period
    log_det = expected_log_det(m, IMPACT_START, 0.0, T, np.zeros((0, 8)))
    assert log_det == pytest.approx(-(0.2 / 2 + 0.2 / 2 + 0.048 * (1 + 1 / 2 + 1 / 2)) * T, rel=1e-14)
    M = baseline_monodromy(m, IMPACT_START)
    assert M.shape == (6, 6)
    assert abs(np.linalg.det(M) / np.exp(log_det) - 1) < 1e-6


def test_contact_damping_monodromy_saltation_and_liouville(monkeypatch):
    """Mesh damping only in contact: tr A differs between regions and the field jumps at the mesh
    faces, so the mpmath tangent needs the general saltation matrix (a shear, det 1).  Its
    monodromy must equal the baseline's finite differences, and its determinant the invariant
    integrated along the mpmath crossings."""
    m = bearing_model("contact")
    L = liouville(m.structure)
    assert len(set(L.trace)) == 2 and set(L.det_s.values()) == {1}
    with mp.workdps(40):
        T = 2 * mp.pi / mpf(m.omega)
        ref = precise_flow(m, IMPACT_START, 0, [T], dps=30, tangent=True)
    Y = np.array(ref.tangent[0].tolist(), dtype=float)
    mesh_codes = {c.code for c in ref.crossings if c.code < 4}
    assert {0, 1} <= mesh_codes  # the mesh leaves and re-enters drive-side contact
    rows = np.array([[float(c.t), c.code // CODES_PER_ELEMENT, OFFSET_SIDE_INDEX[c.code % CODES_PER_ELEMENT],
                      OFFSET_DIRECTION_INDEX[c.code % CODES_PER_ELEMENT], c.code, *(float(v) for v in c.x)]
                     for c in ref.crossings])  # the engine's crossing rows (gearsym.labels columns)
    log_det = expected_log_det(m, IMPACT_START, 0.0, float(T), rows)
    with mp.workdps(40):
        assert abs(mpmath.log(mpmath.det(ref.tangent[0])) - log_det) < 1e-12
    M = baseline_monodromy(m, IMPACT_START)
    np.testing.assert_allclose(M, Y, rtol=0, atol=1e-6 * max(1.0, np.abs(Y).max()))
    assert np.abs(np.linalg.det(M) - np.exp(log_det)) < 1e-6
    # a real test: without the saltation matrices the mpmath tangent misses the baseline by far
    import gearsym.numeric.reference.precise as P

    monkeypatch.setattr(P, "_saltation", lambda model, *args: mpmath.eye(model.d))
    with mp.workdps(40):
        wrong = np.array(precise_flow(m, IMPACT_START, 0, [T], dps=30, tangent=True).tangent[0].tolist(),
                         dtype=float)
    assert np.abs(wrong - M).max() > 1e-3


def test_nd_state_errors():
    m = bearing_model()
    with pytest.raises(InputError, match=r"x0=\(0, 0\) must be 2n = 6 numbers"):
        baseline_poincare(m, (0, 0), 0, 1)
    with pytest.raises(InputError, match=r"x0=\[0, 0, 0\] must be 2n = 6 numbers"):
        precise_flow(m, [0, 0, 0], 0, [1.0])
    with pytest.raises(InputError, match=r"x0\[4\]=nan"):
        baseline_monodromy(m, (0, 0, 0, 0, float("nan"), 0))
    with pytest.raises(InputError, match=r"region=27 must be an integer 0..26 \(D_ppp .. D_mmm\)"):
        precise_field(m, 27, 0, (0,) * 6)
