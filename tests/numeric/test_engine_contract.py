"""One engine contract for every n (issue 21 item 2): ``run_batch`` answers in one layout.

Crossing rows ``(t, element, side, direction, code, x)`` with the columns of
:mod:`gearsym.labels`, per-element deflection extremes, element-branch bits, region bits and
Status values -- the same for the one-coordinate fast path (the paper, a one-coordinate model of
two elements) and the n-D kernel (three coordinates, three clearances).  The truths here come
from each model file's own table (element directions and gaps, written below as data), not from
the engine's tables: a crossing's state lies on the boundary its columns name, its direction is
the sign of that element's deflection rate, the extremes bound densely sampled deflections, the
branch bits are those of the sampled states.
"""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

from gearsym.labels import (COL_CODE, COL_DIRECTION, COL_ELEMENT, COL_SIDE, COL_T, COL_X, CROSSING_COLUMNS,
                            DIR_INTO, SIDES, crossing_width)
from gearsym.model import paper_model
from gearsym.model.toml import model_from_table
from gearsym.numeric.engine.flow import model_labels, run_batch
from gearsym.numeric.engine.propagator import build_tables
from gearsym.status import Status

from general_models import TWO_ELEMENT_TOML

THREE = """
[model]
name = "three_clearances"
coordinates = ["u", "u_p", "u_g"]
omega = 0.61
mass = [[1, 0, 0], [0, 2, 0], [0, 0, 2]]
linear_damping = [[0.048, 0, 0], [0, 0.2, 0], [0, 0, 0.2]]
load = [0.1, 0, 0]
[[model.element]]
name = "mesh"
direction = [1, 1, -1]
gap = 1
stiffness = [1, 0.06]
[[model.element]]
name = "bearing_p"
direction = [0, 1, 0]
gap = 0.5
stiffness = [4.0]
[[model.element]]
name = "bearing_g"
direction = [0, 0, 1]
gap = [0.5, 0.4]
stiffness = [4.0]
[[model.forcing]]
order = 1
amplitude = [0.25, 0, 0]
omega_power = 2
"""


def _geometry(toml: str):
    """Element directions (E, n) and gaps (b+, b-) (E, 2) as the model file writes them."""
    els = tomllib.loads(toml)["model"]["element"]
    L = np.array([e["direction"] for e in els], dtype=float)
    G = np.array([e["gap"] if isinstance(e["gap"], list) else [e["gap"], e["gap"]] for e in els], dtype=float)
    return L, G


PAPER_TOML = """
[model]
[[model.element]]
direction = [1]
gap = 1
"""

CASES = {
    # name: (model, geometry from its table, start)
    "paper": (lambda: paper_model().with_(f_av=0.1), _geometry(PAPER_TOML), (0.0, 0.0)),
    "two_elements": (lambda: model_from_table(tomllib.loads(TWO_ELEMENT_TOML)["model"]),
                     _geometry(TWO_ELEMENT_TOML), (-3.0, 0.0)),
    "three_coordinates": (lambda: model_from_table(tomllib.loads(THREE)["model"]), _geometry(THREE),
                          (0.0,) * 6),
}


def _branch(delta, bp, bm):
    """0 drive-side contact, 1 gap, 2 back-side contact of a deflection."""
    return np.where(delta > bp, 0, np.where(delta < -bm, 2, 1))


@pytest.mark.parametrize("name", sorted(CASES))
def test_one_layout_for_every_n(name):
    make, (L, G), x0 = CASES[name]
    m = make()
    n = L.shape[1]
    d = 2 * n
    E = L.shape[0]
    res = run_batch(m, x0, n_transient=0, n_record=12, cross_capacity=400, dense_output=True)
    assert res.dimension == d and res.crossings.shape == (1, 400, crossing_width(d)) == (1, 400, 5 + d)
    assert res.delta_min.shape == res.delta_max.shape == (1, E)
    assert res.statuses == [Status.OK]
    rows = res.rows(0)
    assert len(rows) == res.n_cross[0] > 4
    assert CROSSING_COLUMNS == ("t", "element", "side", "direction", "code") and COL_X == len(CROSSING_COLUMNS)
    # every crossing: its state on the named element's named side, moving the named way
    for r in rows:
        e, side = int(r[COL_ELEMENT]), SIDES[int(r[COL_SIDE])]
        q, qd = r[COL_X:COL_X + n], r[COL_X + n:]
        delta, rate = float(L[e] @ q), float(L[e] @ qd)
        bound = G[e, 0] if side == "drive" else -G[e, 1]
        assert abs(delta - bound) < 1e-9, (name, r)
        into = rate > 0 if side == "drive" else rate < 0
        assert (int(r[COL_DIRECTION]) == DIR_INTO) == into, (name, r)
    # the code column names the same crossing in the model's labels
    lab = model_labels(m.structure)
    for r in rows:
        c = lab.crossing(int(r[COL_CODE]))
        assert (c["element"], c["side"]) == (lab.elements[int(r[COL_ELEMENT])], SIDES[int(r[COL_SIDE])])
    assert np.all(np.diff(rows[:, COL_T]) >= 0)
    # extremes and branch bits against the densely sampled deflections (crossing states included)
    samples = np.concatenate([res.dense[0][:, 1:1 + n], rows[:, COL_X:COL_X + n]])
    delta = samples @ L.T  # (S, E)
    lo, hi = delta.min(axis=0), delta.max(axis=0)
    assert np.all(res.delta_min[0] <= lo + 1e-12) and np.all(res.delta_max[0] >= hi - 1e-12)
    assert np.all(res.delta_min[0] > lo - 0.05) and np.all(res.delta_max[0] < hi + 0.05)
    inner = res.dense[0][:, 1:1 + n] @ L.T
    bits = 0
    for e in range(E):
        for b in np.unique(_branch(inner[:, e], G[e, 0], G[e, 1])):
            bits |= 1 << (3 * e + int(b))
    assert int(res.branches[0]) == bits
    # region bits: some region for every visited combination, none beyond the model's regions
    assert 0 < int(res.regions[0]) < (1 << (3 ** E))


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_full_crossing_record_is_cross_overflow(name):
    """More crossings than the record holds: CROSS_OVERFLOW (states right, list cut), never ok."""
    make, _, x0 = CASES[name]
    m = make()
    full = run_batch(m, x0, n_transient=0, n_record=12, cross_capacity=400)
    cut = run_batch(m, x0, n_transient=0, n_record=12, cross_capacity=2)
    assert full.statuses == [Status.OK] and full.n_cross[0] > 2
    assert cut.statuses == [Status.CROSS_OVERFLOW] and not cut.statuses[0].is_ok
    assert cut.statuses[0].state_valid
    assert len(cut.rows(0)) == 2 and np.array_equal(cut.rows(0), full.rows(0)[:2])
    assert np.array_equal(cut.poincare, full.poincare)


def test_the_paper_rows_are_its_crossings_of_u_pm1():
    """For the paper the element is the mesh, drive at u = 1 (dD12, dD21), back at u = -1."""
    m = paper_model().with_(f_av=0.058)
    # chaotic, single- and double-sided impacts alternating (C26: about one period in six has a
    # back-side impact): 400 periods hold both sides whatever the rounding of the trajectory
    res = run_batch(m, (0.0, 0.0), n_transient=100, n_record=400, cross_capacity=10000)
    rows = res.rows(0)
    assert set(rows[:, COL_CODE].astype(int)) == {0, 1, 2, 3}
    assert np.all(rows[:, COL_ELEMENT] == 0)
    u = rows[:, COL_X]
    back = rows[:, COL_SIDE] == 1
    assert np.all(u[back] == -1.0) and np.all(u[~back] == 1.0)
    assert np.all((rows[:, COL_CODE] >= 2) == back)
    # delta_min/delta_max are the kernel's exact extremes of u = delta for the paper
    assert res.delta_min[0, 0] == res.u_range[0, 0] and res.delta_max[0, 0] == res.u_range[0, 1]


def test_a_reversed_element_swaps_the_extremes():
    """The stop of the two-element model has direction -1: delta = -u, so its extremes are the
    negated extremes of u, swapped."""
    m = model_from_table(tomllib.loads(TWO_ELEMENT_TOML)["model"])
    tab = build_tables(m, t_off=0.0, steps=400)
    res = run_batch(m, (-3.0, 0.0), n_transient=0, n_record=6, tables=tab, dense_output=True)
    u = res.dense[0][:, 1]
    assert res.delta_min[0, 1] == -res.u_range[0, 1] and res.delta_max[0, 1] == -res.u_range[0, 0]
    assert res.u_range[0, 0] <= u.min() and res.u_range[0, 1] >= u.max()
