"""The engine on models beyond the paper's, against the independent references.

* the mpmath Taylor-series reference (:mod:`gearsym.numeric.reference.precise`, tables derived from the
  model's own data, not from codegen): Poincaré points to 1e-12, the monodromy with saltation
  to 1e-10;
* the SciPy event-driven baseline: Floquet multipliers against a central finite-difference
  monodromy (no tangent, no saltation) to 1e-6;
* the derived Liouville invariant (:mod:`gearsym.symbolic.liouville`): det M to 1e-10, and the
  Lyapunov sum against -2 xi times the fraction of time in contact.

Models: the issue's example file ``gearsym/examples/gear_general.toml`` (two harmonics each,
back-side gap 0.6, contact damping) and a three-harmonic, asymmetric, contact-damped gear model.
"""

from __future__ import annotations

import numpy as np
import pytest
from mpmath import mp, mpf

import gearsym
from gearsym.labels import COL_CODE, COL_X
from gearsym.verification.numeric import fd_monodromy, numeric_checks
from gearsym.numeric.engine.flow import run_batch
from gearsym.numeric.maps.lyapunov import lyapunov_spectrum
from gearsym.numeric.maps.orbits import find_periodic_orbit, floquet_multipliers
from gearsym.numeric.reference.precise import precise_flow, precise_poincare

from general_models import general_model, three_harmonic_model, two_element_model

MODELS = {"gear_general.toml": general_model, "three_harmonic": three_harmonic_model,
          "two_elements": two_element_model}
#: starts whose first periods cross every boundary of the model in both directions
STARTS = {"gear_general.toml": [(1.5, 0.5), (-1.0, -1.2)], "three_harmonic": [(1.5, 0.5), (-1.0, -1.2)],
          "two_elements": [(2.5, 0.0), (-2.0, 1.0)]}
BOUNDS = {"gear_general.toml": [1.0, -0.6], "three_harmonic": [1.0, -0.6],
          "two_elements": [2.0, 1.0, -0.625, -1.5]}


def _floats(states):
    return np.array([[float(a), float(b)] for a, b in states])


def test_models_are_what_the_tests_claim():
    g = general_model()
    assert g.structure.harmonics == 2 and g.backlash_back == 0.6
    m3 = three_harmonic_model()
    assert m3.structure.harmonics == 3 and m3.backlash_back == 0.6
    assert {e.damping_when for e in m3.structure.elements} == {"contact"}


# ---------------------------------------------------------------------------------------------
# Engine vs mpmath.


@pytest.mark.parametrize("name", sorted(MODELS))
def test_poincare_points_agree_with_mpmath_to_1e12(name):
    model = MODELS[name]()
    n = 4
    for x0 in STARTS[name]:
        fast = run_batch(model, x0, n_transient=0, n_record=n, cross_capacity=200)
        ref = _floats(precise_poincare(model, x0, n, dps=30))[1:]
        codes = set(fast.rows(0)[:, COL_CODE].astype(int).tolist())
        assert codes == set(range(2 * len(BOUNDS[name])))  # every boundary, both ways
        assert np.max(np.abs(fast.poincare[0] - ref)) <= 1e-12


@pytest.mark.parametrize("name", sorted(MODELS))
def test_crossings_agree_with_mpmath(name):
    model = MODELS[name]()
    x0 = STARTS[name][1]
    with mp.workdps(40):
        T = 2 * mp.pi / mpf(model.omega)
        ref = precise_flow(model, x0, 0, [2 * T], dps=30)
    fast = run_batch(model, x0, n_transient=0, n_record=2, cross_capacity=100)
    cr = fast.rows(0)
    assert [c.code for c in ref.crossings] == cr[:, COL_CODE].astype(int).tolist()
    assert {float(c.x[0]) for c in ref.crossings} == set(BOUNDS[name])
    np.testing.assert_allclose([float(c.t) for c in ref.crossings], cr[:, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose([float(c.x[1]) for c in ref.crossings], cr[:, COL_X + 1], rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", sorted(MODELS))
def test_monodromy_with_saltation_agrees_with_mpmath_tangent(name):
    model = MODELS[name]()
    x0 = STARTS[name][1]
    fast = run_batch(model, x0, n_transient=0, n_record=2, tangent=True, cross_capacity=100)
    with mp.workdps(40):
        T = 2 * mp.pi / mpf(model.omega)
        ref = precise_flow(model, x0, 0, [2 * T], dps=30, tangent=True)
    assert len(ref.crossings) >= 4
    Y = np.array(ref.tangent[0].tolist(), dtype=float)
    assert np.max(np.abs(fast.tangent[0] - Y)) <= 1e-10 * max(1.0, np.max(np.abs(Y)))


# ---------------------------------------------------------------------------------------------
# Periodic orbits: Floquet multipliers vs SciPy finite differences, det M vs the invariant.


@pytest.mark.parametrize(("name", "f_av", "mapping"), [
    ("gear_general.toml", 0.1, "P5·P1"),           # the example file as it is: single-sided
    ("gear_general.toml", 0.06, "P4·P3·P2·P1"),    # double-sided: saltation at both boundaries
    ("three_harmonic", 0.06, "P4·P3·P2·P1"),
])
def test_floquet_multipliers_vs_scipy_finite_differences(name, f_av, mapping):
    model = MODELS[name]().with_(f_av=f_av)
    orb = find_periodic_orbit(model)
    assert orb.converged and orb.mapping == mapping
    J = fd_monodromy(model, orb.fixed_point, 1, eps=1e-5, rtol=1e-12, atol=1e-14)
    mu_fd = floquet_multipliers(J)
    assert np.max(np.abs(mu_fd - orb.multipliers)) <= 1e-6
    assert abs(orb.determinant / orb.expected_determinant - 1) <= 1e-10
    # the invariant is exp(-2 xi t_contact): time in contact from the orbit's own crossings
    cr = orb.crossings
    t = np.concatenate([cr[:, 0], [cr[0, 0] + model.period]])
    gap = sum(t[i + 1] - t[i] for i in range(len(cr)) if int(cr[i, COL_CODE]) in (0, 3))  # entered D2
    assert abs(orb.expected_determinant - np.exp(-2 * model.xi * (model.period - gap))) <= 1e-12


def test_saltation_matters_for_the_multipliers(monkeypatch):
    """With S = I forced at every crossing the mpmath tangent misses the SciPy finite
    differences by far more than the tolerance: the check above can fail."""
    import gearsym.numeric.reference.precise as P

    model = three_harmonic_model(0.06)
    orb = find_periodic_orbit(model)
    J = fd_monodromy(model, orb.fixed_point, 1)
    x0 = tuple(orb.fixed_point)
    with mp.workdps(40):
        T = 2 * mp.pi / mpf(model.omega)
        right = np.array(precise_flow(model, x0, 0, [T], dps=30, tangent=True).tangent[0].tolist(), dtype=float)
    assert np.max(np.abs(right - J)) <= 1e-6
    monkeypatch.setattr(P, "_saltation", lambda *a: P.mpmath.eye(2))
    with mp.workdps(40):
        wrong = np.array(precise_flow(model, x0, 0, [T], dps=30, tangent=True).tangent[0].tolist(), dtype=float)
    assert np.max(np.abs(wrong - J)) > 1e-2


# ---------------------------------------------------------------------------------------------
# Lyapunov sum = -2 xi * (fraction of time in contact).


def test_lyapunov_sum_is_contact_fraction_times_minus_2xi():
    model = three_harmonic_model(0.06)
    x0 = (0.3, 0.0)
    n, trans = 400, 50
    r = lyapunov_spectrum(model, x0, transient=trans, periods=n)
    # fraction of time in contact from the engine's crossings, computed here from the codes
    rec = run_batch(model, x0, n_transient=trans, n_record=n, cross_capacity=64 * n)
    cr = rec.rows(0)
    t0 = trans * model.period
    t = np.concatenate([[t0], cr[:, 0], [t0 + n * model.period]])
    in_gap = [int(cr[0, COL_CODE]) in (1, 2)] + [int(c) in (0, 3) for c in cr[:, COL_CODE]]  # before each piece
    gap = sum(t[i + 1] - t[i] for i in range(len(t) - 1) if in_gap[i])
    expected = -2 * model.xi * (1 - gap / (n * model.period))
    assert abs(r.expected_sum - expected) <= 1e-12
    assert abs(r.sum - expected) <= 1e-9
    assert abs(expected + 2 * model.xi) > 1e-3  # far from the paper's -2 xi


def test_lyapunov_expected_sum_of_the_paper_model_is_minus_2xi():
    r = lyapunov_spectrum(gearsym.PAPER.with_(f_av=0.25), (1.3, 0.0), transient=50, periods=200)
    assert r.expected_sum == -2 * 0.024 and r.to_dict()["expected_sum"] == -2 * 0.024


# ---------------------------------------------------------------------------------------------
# The checks `gearsym verify` runs for a model.


def test_numeric_checks_pass_on_the_example_model():
    results = numeric_checks(general_model())
    assert [r[0] for r in results] == ["mpmath_agreement", "tangent_vs_mpmath", "floquet_vs_scipy_fd",
                                       "monodromy_determinant", "lyapunov_sum"]
    for name, passed, detail in results:
        assert passed, f"{name}: {detail}"
        assert "e-" in detail  # every detail carries its measured error


def test_numeric_checks_report_a_crash_as_a_failure(monkeypatch):
    from gearsym.verification import numeric as checks

    def boom(model, max_period=4):
        raise RuntimeError("boom")

    monkeypatch.setattr(checks, "model_orbit", boom)
    res = checks.numeric_checks(gearsym.PAPER, only=["monodromy_determinant"])
    assert res == [("monodromy_determinant", False, "raised RuntimeError: boom")]


def test_numeric_checks_reject_an_unknown_name():
    with pytest.raises(gearsym.InputError, match="unknown check 'nope'.*lyapunov_sum"):
        numeric_checks(gearsym.PAPER, only=["nope"])
