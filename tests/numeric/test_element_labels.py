"""A one-coordinate model with two clearance elements speaks its own labels (issue 21 item 1).

``two_element_model``: a mesh (direction +1, gap [-0.625, 1]) and a reversed stop (direction -1,
gap [-2, 1.5] in its own deflection, so it engages at u < -1.5 and u > 2).  Its regions are the
five intervals of u between the four boundary values; every crossing names its element, side
(``drive``: delta_e = b+, ``back``: delta_e = -b-) and direction, and its motion is classified
per element.  The expectations are written here from the model's table alone (the element
directions and gaps below), and the trajectory's classification is checked against an
independent one: the SciPy event-driven baseline integrated over every recorded period from the
engine's Poincaré point (its own crossings, classified by their u value and the sign of u'),
and thresholds of u sampled densely along the trajectory.
"""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from gearsym import defaults as D
from gearsym.model import paper_model
from gearsym.symbolic.regions import symbolic_model
from gearsym.numeric.engine.flow import (model_labels, motion_class, motion_of, run_batch, simulate,
                                         trajectory_samples)
from gearsym.numeric.reference.baseline import baseline_trajectory
from gearsym.status import STATUS_CROSS_OVERFLOW, Status

from general_models import two_element_model

#: The model file's elements as written: direction l, drive gap b+, back gap b-.
ELEMENTS = {"mesh": (1.0, 1.0, 0.625), "stop": (-1.0, 1.5, 2.0)}


def _branch(name: str, u):
    """'+' drive-side contact, '0' gap, '-' back side of an element at displacement u."""
    l, bp, bm = ELEMENTS[name]
    d = l * np.asarray(u, dtype=float)
    return np.where(d > bp, "+", np.where(d < -bm, "-", "0"))


def _label(u: float, v: float) -> tuple[str, str, str]:
    """(element, side, direction) of a crossing at (u, u') from the element table alone."""
    for name, (l, bp, bm) in ELEMENTS.items():
        for side, b in (("drive", bp), ("back", -bm)):
            if abs(l * u - b) < 1e-9:
                rate = l * v  # delta_e'
                into = rate > 0 if side == "drive" else rate < 0
                return name, side, "into contact" if into else "out of contact"
    raise AssertionError(f"u = {u} is on no boundary of the model")


def _classes(branches: set[str]) -> str:
    """The issue's per-element motion classes from the branches an element was in."""
    if "+" in branches and "-" in branches:
        return "double-sided"
    if branches == {"+"}:
        return "no-impact"
    if branches == {"+", "0"}:
        return "single-sided"
    if branches == {"0"}:
        return "no-contact"
    return "back-side"


def test_regions_and_crossings_table_of_the_two_element_model():
    """Five intervals from the top (u = 2, 1, -0.625, -1.5); each crossing's element, side and
    direction as the element table gives them."""
    s = two_element_model().structure
    sm = symbolic_model(s)
    values = sorted(((l * b, name) for name, (l, bp, bm) in ELEMENTS.items()
                     for b in (bp, -bm)), reverse=True)
    assert [float(b.value) for b in sm.boundaries] == [v for v, _ in values] == [2.0, 1.0, -0.625, -1.5]
    mids = [3.0, 1.5, 0.0, -1.0, -2.0]
    expected = [tuple(str(_branch(name, u)) for name in ELEMENTS) for u in mids]
    assert [r.branches for r in sm.regions] == expected == [
        ("+", "-"), ("+", "0"), ("0", "0"), ("-", "0"), ("-", "+")]
    lab = model_labels(s)
    table = {}
    for ss in sm.subsets:
        u = float(ss.u)
        table[ss.name] = _label(u, ss.sign_v)
        got = lab.crossing(ss.code)
        assert (got["element"], got["side"], got["direction"]) == table[ss.name]
        assert got["subset"] == ss.name
    assert table == {
        "dD12": ("stop", "back", "out of contact"), "dD21": ("stop", "back", "into contact"),
        "dD23": ("mesh", "drive", "out of contact"), "dD32": ("mesh", "drive", "into contact"),
        "dD34": ("mesh", "back", "into contact"), "dD43": ("mesh", "back", "out of contact"),
        "dD45": ("stop", "drive", "into contact"), "dD54": ("stop", "drive", "out of contact")}


def _period_labels_baseline(model, tr, x_start, t_start):
    """(element, side, direction) counts of every recorded period by the SciPy baseline, each
    period integrated from the engine's state at its start."""
    T = model.period
    starts = np.vstack([x_start[None, :], tr.poincare[:-1]])
    out = []
    for k, x in enumerate(starts):
        t0 = t_start + k * T
        bl = baseline_trajectory(model, x, t0, t0 + T)
        out.append(Counter(_label(c[1], c[2]) for c in bl["crossings"]))
    return out


def _period_labels_engine(tr, t_start, T):
    out = [Counter() for _ in range(len(tr.poincare))]
    for c, row in zip(tr.crossing_labels, tr.crossings):
        k = int(np.floor((row[0] - t_start) / T))
        out[k][(c["element"], c["side"], c["direction"])] += 1
    return out


def _check_against_independent(model, tr, x0, transient):
    T = model.period
    t_start = transient * T
    x_start = (run_batch(model, x0, n_transient=transient, n_record=0).final[0, :2]
               if transient else np.asarray(x0, dtype=float))
    assert _period_labels_engine(tr, t_start, T) == _period_labels_baseline(model, tr, x_start, t_start)
    # the per-element classes from thresholds of u sampled densely along the trajectory
    u = trajectory_samples(tr, x0, transient=transient, samples_per_period=400)[:, 1]
    dense = {name: _classes(set(_branch(name, u).tolist())) for name in ELEMENTS}
    assert tr.element_classes == dense
    return dense


def test_two_element_model_from_rest_touches_only_the_mesh_drive_side():
    """The issue's case: ``gearsym simulate --config two.toml`` called this ``back-side`` and counted
    50 double-sided periods; from rest only the mesh's drive side is crossed."""
    model = two_element_model()
    tr = simulate(model, (0.0, 0.0))
    dense = _check_against_independent(model, tr, (0.0, 0.0), D.SIMULATE_TRANSIENT)
    assert dense == {"mesh": "single-sided", "stop": "no-contact"}
    assert tr.motion == "mesh single-sided, stop no-contact"
    assert {(c["element"], c["side"]) for c in tr.crossing_labels} == {("mesh", "drive")}
    # the motion is chaotic (largest Lyapunov exponent ~ +0.04), so how many crossings the recorded
    # periods hold is rounding-dependent; what is not: each drive contact entered is left again
    # (single-sided: the mesh never reaches the back side) and the engine's crossings per period are
    # those of the SciPy event-driven integration (checked above by _check_against_independent)
    directions = Counter(c["direction"] for c in tr.crossing_labels)
    assert set(directions) == {"into contact", "out of contact"}
    assert abs(directions["into contact"] - directions["out of contact"]) <= 1 and directions["into contact"] > 10
    # the basic mappings between successive crossings: through D2 (mesh in drive contact) and D3
    # (both elements in their gaps), by the model's own names
    sm = symbolic_model(model.structure)
    by_ends = {(m.departure, m.arrival): m for m in sm.mappings}
    steps = list(zip(tr.subsets, tr.subsets[1:]))
    assert {by_ends[e].region for e in steps} == {"D2", "D3"}
    assert {by_ends[e].name for e in steps} == {by_ends["dD32", "dD23"].name, by_ends["dD23", "dD32"].name}
    assert tr.mapping == "aperiodic" and tr.period == 0
    d = tr.to_dict()
    assert d["element_motion"] == {"mesh": "single-sided", "stop": "no-contact"}
    assert {(c["element"], c["side"]) for c in d["crossings"]} == {("mesh", "drive")}


def test_two_element_model_from_outside_both_stops():
    """From u = -3 (beyond the stop's drive side) every boundary is crossed: before, the paper's
    four-subset table ended in ``IndexError`` in mapping_structure."""
    model = two_element_model()
    tr = simulate(model, (-3.0, 0.0), transient=0, periods=5)
    dense = _check_against_independent(model, tr, (-3.0, 0.0), 0)
    assert dense == {"mesh": "double-sided", "stop": "double-sided"}
    assert tr.motion == "mesh double-sided, stop double-sided"
    by_ends = {(m.departure, m.arrival): m.name for m in symbolic_model(model.structure).mappings}
    assert all(e in by_ends for e in zip(tr.subsets, tr.subsets[1:]))  # every step a basic mapping
    assert {(c["element"], c["side"]) for c in tr.crossing_labels} == {
        (e, s) for e in ELEMENTS for s in ("drive", "back")}


def test_paper_model_keeps_its_names():
    """One element: the region bits are the mesh's branch bits, the codes its element codes."""
    s = paper_model().structure
    lab = model_labels(s)
    assert lab.subsets == ("dD12", "dD21", "dD23", "dD32")
    assert lab.element_codes == (0, 1, 2, 3)
    assert [(lab.crossing(c)["side"], lab.crossing(c)["direction"]) for c in range(4)] == [
        ("drive", "out of contact"), ("drive", "into contact"), ("back", "into contact"),
        ("back", "out of contact")]
    for bits in range(1, 8):
        assert motion_of(paper_model(), bits)[0] == motion_class(bits)


def test_a_full_crossing_record_is_not_ok():
    """STATUS_CROSS_OVERFLOW was printed as "ok"."""
    from gearsym.numeric.engine.flow import STATUS_NAMES

    res = run_batch(paper_model().with_(f_av=0.1), (0.0, 0.0), n_transient=0, n_record=20, cross_capacity=2)
    assert int(res.status[0]) == STATUS_CROSS_OVERFLOW
    st = Status.from_code(res.status[0])
    assert STATUS_NAMES[int(res.status[0])] != "ok" and not st.is_ok and st.state_valid
    assert Status.from_label(st.label) is st
