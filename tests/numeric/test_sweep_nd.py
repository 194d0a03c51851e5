"""Sweeps, 2-D maps and attractors of an n-coordinate model against closed forms and geometry.

The model is the issue's pinion-gear pair with radial bearing clearances in the element form
(three coordinates, three clearances, 27 regions), inlined so that the test does not depend on
the shipped example files.  With the mesh damping acting in every region the Liouville rate is
a constant: the sum of the 2n Lyapunov exponents is ``-tr(M^-1 C)`` with
``C = diag(0, c_p, c_g) + c_m L L^T`` (L the mesh direction), i.e.
``-(c_p / m_p + c_g / m_g + c_m sum_i L_i^2 / m_i)`` -- computed here by hand from the numbers
in the TOML text, sharing nothing with the engine.
"""

import tomllib

import numpy as np
import pytest

from gearsym.errors import InputError
from gearsym.model.toml import model_from_table
from gearsym.numeric.maps.attractors import find_attractors
from gearsym.numeric.engine.flow import run_batch
from gearsym.numeric.sweeps.sweep import Map2D, Sweep, bifurcation_sweep, map2d

BEARING = """
[model]
name = "bearing_sweep_test"
coordinates = ["u", "u_p", "u_g"]
omega = 0.61
mass = [[1, 0, 0], [0, 2, 0], [0, 0, 2]]
linear_damping = [[0, 0, 0], [0, 0.2, 0], [0, 0, 0.2]]
load = ["f_av", 0, 0]
[model.parameters]
f_av = 0.1
kappa = 4.0
[[model.element]]
name = "mesh"
direction = [1, 1, -1]
gap = 1
stiffness = [1, 0.06]
damping = 0.048
[[model.element]]
name = "bearing_p"
direction = [0, 1, 0]
gap = 0.5
stiffness = ["kappa"]
[[model.element]]
name = "bearing_g"
direction = [0, 0, 1]
gap = 0.5
stiffness = ["kappa"]
[[model.forcing]]
order = 1
amplitude = [0.25, 0, 0]
omega_power = 2
"""
#: the elements' directions and gaps as written above
DIRECTIONS = {"mesh": (1, 1, -1), "bearing_p": (0, 1, 0), "bearing_g": (0, 0, 1)}
GAPS = {"mesh": 1.0, "bearing_p": 0.5, "bearing_g": 0.5}
LIOUVILLE = -(0.2 / 2 + 0.2 / 2 + 0.048 * (1 / 1 + 1 / 2 + 1 / 2))
CLASSES = {"no-impact", "single-sided", "double-sided", "no-contact", "back-side"}


# all of this module's tests run on one pytest-xdist worker (--dist loadgroup), so that
# the module-scoped fixture `sweep` is computed once, not once per worker
pytestmark = pytest.mark.xdist_group("numeric/test_sweep_nd")


@pytest.fixture(scope="module")
def model():
    return model_from_table(tomllib.loads(BEARING)["model"])


@pytest.fixture(scope="module")
def sweep(model):
    return bifurcation_sweep(model, "f_av", np.linspace(0.02, 0.3, 6), transient=60, record=24,
                             lyapunov=True, chunk_size=4)


def test_sweep_stores_full_states_and_the_liouville_sum(sweep):
    assert sweep.points.shape == (6, 24, 6)
    assert sweep.state == ["u", "u_p", "u_g", "u'", "u_p'", "u_g'"]
    assert sweep.lyapunov.shape == (6, 6)
    assert np.all(np.diff(sweep.lyapunov, axis=1) <= 0)
    np.testing.assert_allclose(sweep.lyapunov.sum(axis=1), LIOUVILLE, atol=1e-9)


def test_element_classes_agree_with_the_deflections_of_the_poincare_points(sweep):
    """A Poincaré point beyond +gap (below -gap) proves that element touched that side."""
    assert list(sweep.elements) == ["mesh", "bearing_p", "bearing_g"]
    for i in range(sweep.values.size):
        parts = []
        for k, e in enumerate(sweep.elements):
            c = str(sweep.element_motion[i, k])
            assert c in CLASSES
            delta = sweep.points[i, :, :3] @ np.array(DIRECTIONS[e], dtype=float)
            if np.any(delta > GAPS[e]):
                assert c in ("no-impact", "single-sided", "double-sided")
            if np.any(delta < -GAPS[e]):
                assert c in ("double-sided", "back-side")
            if np.any(np.abs(delta) < GAPS[e]):
                assert c != "no-impact"
            parts.append(f"{e} {c}")
        assert sweep.motion[i] == ", ".join(parts)
    summ = sweep.summary()["element_motions"]
    assert sum(summ["mesh"].values()) == sweep.values.size


def test_component_by_name_and_bad_names(sweep):
    np.testing.assert_array_equal(sweep.component("u_p'"), sweep.points[:, :, 4])
    with pytest.raises(InputError, match="u_x"):
        sweep.component("u_x")


def test_sweep_points_equal_independent_runs_from_rest(model, sweep):
    """Each value's points are those of its own run from rest (the chunk machinery adds nothing)."""
    for i in (0, 5):
        r = run_batch(model.with_(f_av=float(sweep.values[i])), np.zeros(6), n_transient=60,
                      n_record=24)
        np.testing.assert_array_equal(sweep.points[i], r.poincare[0])


def test_save_load_and_resume_are_exact(model, sweep, tmp_path):
    npz, _ = sweep.save(tmp_path / "s.npz")
    back = Sweep.load(npz)
    np.testing.assert_array_equal(back.points, sweep.points)
    np.testing.assert_array_equal(back.element_motion, sweep.element_motion)
    header = (tmp_path / "s.csv").read_text().splitlines()[0].split(",")
    assert "motion_bearing_p" in header and "u_g'_last" in header and "lambda6" in header
    d = tmp_path / "chunks"
    kw = dict(transient=60, record=24, lyapunov=True, chunk_size=4, checkpoint_dir=d)
    bifurcation_sweep(model, "f_av", np.linspace(0.02, 0.3, 6), **kw)
    (d / "chunk-i-00001.npz").unlink()
    again = bifurcation_sweep(model, "f_av", np.linspace(0.02, 0.3, 6), resume=True, **kw)
    assert again.meta["timing"]["chunks_resumed"] == 1
    np.testing.assert_array_equal(again.points, sweep.points)
    np.testing.assert_array_equal(again.lyapunov, sweep.lyapunov)


def test_hysteresis_branch_continues_the_full_state(model):
    s = bifurcation_sweep(model, "f_av", [0.1, 0.2], transient=20, record=4, sweep="up")
    r1 = run_batch(model.with_(f_av=0.1), np.zeros(6), n_transient=20, n_record=4)
    r2 = run_batch(model.with_(f_av=0.2), r1.final[0, :6], n_transient=20, n_record=4)
    np.testing.assert_array_equal(s.points[1], r2.poincare[0])


def test_wrong_state_length_is_refused(model):
    with pytest.raises(InputError, match=r"\(u, u_p, u_g, u', u_p', u_g'\)"):
        bifurcation_sweep(model, "f_av", [0.1], x0=(0.0, 0.0, 1.0), transient=1, record=1)


def test_map2d_combines_the_element_classes(model, tmp_path):
    m = map2d(model, "f_av", [0.05, 0.25], "kappa", [2.0, 6.0], periods=30, transient=30)
    assert m.lyapunov.shape == (2, 2, 6)
    np.testing.assert_allclose(m.lyapunov.sum(axis=-1), LIOUVILLE, atol=1e-9)
    assert m.element_motion.shape == (2, 2, 3)
    for i in range(2):
        for j in range(2):
            assert m.motion[i, j] == ", ".join(f"{e} {c}" for e, c in
                                               zip(m.elements, m.element_motion[i, j]))
    assert sum(m.summary()["motions"].values()) == 4
    npz, _ = m.save(tmp_path / "m.npz")
    np.testing.assert_array_equal(Map2D.load(npz).element_motion, m.element_motion)


def test_attractors_on_a_slice_of_the_state(model):
    base = np.array([1.5, 0.0, 0.0, 0.0, 0.0, 0.0])
    s = find_attractors(model.with_(f_av=0.25), grid=3, u_range=(-0.4, 0.4), v_range=(-0.2, 0.2),
                        transient=150, record=16, slice=("u_p", "u_p'"), base_state=base,
                        lyapunov_periods=50)
    assert s.slice == ("u_p", "u_p'") and s.to_dict()["base_state"] == base.tolist()
    assert s.u.shape == (3, 3) and sorted(set(s.u.ravel())) == [-0.4, 0.0, 0.4]
    # the corner cell started from the base state with u_p, u_p' replaced: its own run from there
    x = base.copy()
    x[1], x[4] = s.u[0, 0], s.v[0, 0]
    r = run_batch(model.with_(f_av=0.25), x, n_transient=150, n_record=16)
    a = s.attractors[s.labels[0, 0]]
    assert a.period  # this corner converges to a periodic attractor: compare the sets
    d = np.linalg.norm(r.poincare[0][:, None, :] - np.asarray(a.points)[None], axis=2)
    assert d.min(axis=1).max() < 1e-4
    assert set(a.elements) == {"mesh", "bearing_p", "bearing_g"}
    assert abs(sum(x.basin_fraction for x in s.attractors) + np.mean(s.labels < 0) - 1) < 1e-12
    with pytest.raises(InputError, match="slice"):
        find_attractors(model, grid=2, slice=("u", "u"))


def test_process_pool_gives_the_serial_arrays_bit_for_bit(model, sweep):
    from gearsym.numeric.sweeps.executors import process_executor

    with process_executor(2) as ex:
        par = bifurcation_sweep(model, "f_av", np.linspace(0.02, 0.3, 6), transient=60, record=24,
                                lyapunov=True, chunk_size=2, executor=ex)
    np.testing.assert_array_equal(par.points, sweep.points)
    np.testing.assert_array_equal(par.lyapunov, sweep.lyapunov)
    np.testing.assert_array_equal(par.element_motion, sweep.element_motion)
