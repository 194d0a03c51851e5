"""The n-coordinate kernel against invariants and against an event-driven SciPy integration.

The model is the issue's pinion-gear pair with radial bearing clearances (three coordinates,
three clearances, 27 regions), written in the element form so that this test does not depend
on the shipped example files.
"""

import math
import tomllib

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gearsym.codegen import compiled
from gearsym.labels import COL_CODE, COL_ELEMENT, COL_T, COL_X
from gearsym.model.toml import model_from_table
from gearsym.numeric.engine.flow import run_batch

BEARING = """
[model]
name = "bearing_test"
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
damping_when = "WHEN"
[[model.element]]
direction = [0, 1, 0]
gap = 0.5
stiffness = ["kappa"]
[[model.element]]
direction = [0, 0, 1]
gap = [0.5, 0.4]
stiffness = ["kappa"]
[[model.forcing]]
order = 1
amplitude = [0.25, 0, 0]
omega_power = 2
"""


def _model(when="always"):
    return model_from_table(tomllib.loads(BEARING.replace("WHEN", when))["model"])


def _scipy_strobe(m, x0, periods):
    """Region-by-region DOP853 with one terminal event per boundary (no engine code shared)."""
    cm = compiled(m)
    L, G = cm.geometry(m)
    v = m.values
    T = 2 * math.pi / m.omega

    def branch(dl, vel, e):
        if dl > G[e, 0] or (dl == G[e, 0] and vel > 0):
            return 0
        if dl < -G[e, 1] or (dl == -G[e, 1] and vel < 0):
            return 2
        return 1

    def region(x):
        return sum(branch(L[e] @ x[:3], L[e] @ x[3:], e) * 3 ** (2 - e) for e in range(3))

    events = []
    for e in range(3):
        for bv in (G[e, 0], -G[e, 1]):
            def ev(t, x, r, e=e, bv=bv):
                return L[e] @ x[:3] - bv
            ev.terminal = True
            events.append(ev)
    x, t, out = np.asarray(x0, float), 0.0, []
    for k in range(periods):
        while True:
            r = region(x)
            sol = solve_ivp(lambda t, x, r: np.array(cm.fields[r](t, *x, *v), float), (t, (k + 1) * T),
                            x, args=(r,), method="DOP853", rtol=1e-12, atol=1e-13, events=events)
            hits = [(te[0], i) for i, te in enumerate(sol.t_events) if len(te) and te[0] > t]
            if sol.status == 1:
                assert hits, "an event fired at the restart point"
                t, i = min(hits)
                x = sol.y_events[i][0].copy()
                for e in range(3):  # step every element on a boundary into the side it heads to
                    dl = L[e] @ x[:3]
                    if min(abs(dl - G[e, 0]), abs(dl + G[e, 1])) < 1e-11:
                        x[:3] += L[e] / (L[e] @ L[e]) * 1e-13 * np.sign(L[e] @ x[3:])
            else:
                x, t = sol.y[:, -1], (k + 1) * T
                break
        out.append(x.copy())
    return np.array(out)


def test_poincare_points_from_rest_match_event_driven_scipy():
    m = _model()
    res = run_batch(m, np.zeros(6), n_transient=0, n_record=4, cross_capacity=100)
    assert res.status[0] == 0 and res.n_cross[0] >= 10  # bearing impacts and tooth impacts
    codes = set(res.rows(0)[:, COL_CODE].astype(int))
    assert codes & {4, 5, 6, 7} and codes & {8, 9, 10, 11}  # both bearings' clearances crossed
    ref = _scipy_strobe(m, np.zeros(6), 4)
    assert np.abs(res.poincare[0] - ref).max() < 1e-9


def test_region_tables_kept_across_calls_follow_each_load():
    """The kernel keeps its region tables with the propagator tables across calls and refills
    them for another load: runs at f_av 0.1, 0.14, 0.1 one after another, and the three in one
    batch, each match the event-driven SciPy integration of its own load (a table left from the
    other load would not), and the repeated run repeats the first bit for bit."""
    m = _model()
    loads = (0.1, 0.14, 0.1)
    runs = [run_batch(m.with_(f_av=f), np.zeros(6), n_transient=0, n_record=3).poincare[0] for f in loads]
    batch = run_batch([m.with_(f_av=f) for f in loads], np.zeros(6), n_transient=0, n_record=3).poincare
    for f, alone, inside in zip(loads, runs, batch):
        ref = _scipy_strobe(m.with_(f_av=f), np.zeros(6), 3)
        assert np.abs(alone - ref).max() < 1e-9 and np.abs(inside - ref).max() < 1e-9
    assert np.abs(runs[0] - runs[1]).max() > 1e-3  # the two loads' motions differ
    assert np.array_equal(runs[0], runs[2]) and np.array_equal(batch[0], runs[0])


def _fd_monodromy(m, x0, eps=1e-6):
    cols = []
    for i in range(6):
        dx = np.zeros(6)
        dx[i] = eps
        p = run_batch(m, np.stack([x0 + dx, x0 - dx]), n_transient=0, n_record=1).poincare[:, 0]
        cols.append((p[0] - p[1]) / (2 * eps))
    return np.array(cols).T


@pytest.mark.parametrize("when", ["always", "contact"])
def test_monodromy_obeys_liouville_with_saltation_and_matches_differences(when):
    """det M = exp(int tr A dt) (det S = 1 for these jumps); M against central differences."""
    m = _model(when)
    x0 = run_batch(m, np.zeros(6), n_transient=40, n_record=1).poincare[0, 0]
    res = run_batch(m, x0, n_transient=0, n_record=1, tangent=True, cross_capacity=200)
    Mo = res.tangent[0]
    A, _ = compiled(m).tables(m)
    tr = np.trace(A[:, 0], axis1=1, axis2=2)  # constant per region (no time-varying damping)
    # time spent with the mesh open (trace differs there for contact damping) from the crossings
    cr = res.rows(0)
    T = res.period
    mesh = cr[cr[:, COL_ELEMENT] == 0]
    d0 = x0[0] + x0[1] - x0[2]
    open_now = -1.0 <= d0 <= 1.0
    t_prev, t_open = 0.0, 0.0
    for t, code in mesh[:, [COL_T, COL_CODE]]:
        if open_now:
            t_open += t - t_prev
        open_now = int(code) in (0, 3)  # '+' -> gap or '-' -> gap
        t_prev = t
    if open_now:
        t_open += T - t_prev
    tr_gap, tr_contact = tr[13], tr[4]  # D_000 (all in gaps) and D_p00 (mesh in contact)
    expected = math.exp(tr_gap * t_open + tr_contact * (T - t_open))
    assert (tr_gap != tr_contact) == (when == "contact")
    assert abs(np.linalg.det(Mo) / expected - 1) < 1e-11
    assert np.abs(Mo - _fd_monodromy(m, x0)).max() < 1e-6


def test_lyapunov_sums_equal_the_liouville_rate():
    m = _model()
    res = run_batch(m, np.zeros(6), n_transient=20, n_record=200, tangent=True, qr=True)
    A, _ = compiled(m).tables(m)
    rate = np.trace(A[0, 0])
    total = res.lyap_sums[0].sum() / (200 * res.period)
    assert abs(total - rate) < 1e-12


def test_two_elements_crossing_in_one_step_are_both_found():
    """Symmetric bearings: u_p = -u_g by symmetry, so both clearances open at the same instant.

    The two crossing times come from two root searches on two polynomials that are equal by the
    symmetry up to rounding, so they agree to rounding (a few ulps of t ~ 10), not bit for bit;
    between two distinct crossings of one trajectory lie at least the ~1e-2 of a sub-step."""
    m = model_from_table(tomllib.loads(BEARING.replace("WHEN", "always")
                                       .replace("gap = [0.5, 0.4]", "gap = 0.5"))["model"])
    res = run_batch(m, np.zeros(6), n_transient=0, n_record=3, cross_capacity=100)
    cr = res.rows(0)
    ulp = np.spacing(cr[:, COL_T].max())
    pairs = [(a, b) for a, b in zip(cr[:-1], cr[1:]) if abs(a[COL_T] - b[COL_T]) <= 64 * ulp]
    gaps = np.diff(cr[:, COL_T])
    assert np.all((gaps <= 64 * ulp) | (gaps > 1e-3))  # simultaneous, or clearly apart
    assert pairs, "expected simultaneous crossings of the two bearings"
    for a, b in pairs:
        assert {int(a[COL_ELEMENT]), int(b[COL_ELEMENT])} == {1, 2}
        assert abs(a[COL_X + 1] + a[COL_X + 2]) < 1e-12  # u_p = -u_g at the crossing
    ref = _scipy_strobe(m, np.zeros(6), 3)
    assert np.abs(res.poincare[0] - ref).max() < 1e-9


DECOUPLED = """
[model]
name = "two_pairs"
coordinates = ["u", "w"]
omega = 0.61
mass = [[1, 0], [0, 1]]
linear_damping = [[0.048, 0], [0, "c_w"]]
load = [0.1, "load_w"]
[model.parameters]
c_w = 0.03
load_w = 0.0
[[model.element]]
name = "mesh"
direction = [1, 0]
gap = 1
stiffness = [1, 0.06]
[[model.element]]
name = "second"
direction = [0, 1]
gap = [0.7, 0.5]
stiffness = [1.5]
[[model.forcing]]
order = 1
amplitude = [0.25, "f_w"]
omega_power = 2
"""


def _decoupled(load_w, f_w):
    text = DECOUPLED.replace('load_w = 0.0', f'load_w = {load_w}')
    text = text.replace('c_w = 0.03', f'c_w = 0.03\nf_w = {f_w}')
    return model_from_table(tomllib.loads(text)["model"])


def test_element_resting_on_its_boundary_while_another_crosses():
    """q2 at rest exactly on its boundary, no force on it: it must stay there (no spurious
    crossing), while q1 is the paper's gear pair and matches the one-coordinate engine."""
    from gearsym import GearParams

    m = _decoupled(0.0, 0.0)
    res = run_batch(m, (1.2, 0.7, 0.0, 0.0), n_transient=0, n_record=30, cross_capacity=400)
    cr = res.rows(0)
    assert res.status[0] == 0 and len(cr) > 20
    assert set(cr[:, COL_CODE].astype(int)) <= {0, 1, 2, 3}  # only the mesh crossed
    assert set(cr[:, COL_ELEMENT].astype(int)) == {0}
    assert np.all(res.poincare[0, :, 1] == 0.7) and np.all(res.poincare[0, :, 3] == 0.0)
    one = run_batch(GearParams(f_av=0.1), (1.2, 0.0), n_transient=0, n_record=30)
    assert np.abs(res.poincare[0][:, [0, 2]] - one.poincare[0]).max() < 1e-11


def test_two_independent_clearances_match_one_coordinate_runs():
    """Decoupled coordinates, both impacting: each equals its own one-coordinate model."""
    from gearsym import GearParams

    m = _decoupled(0.05, 0.3)
    x0 = (1.2, -0.4, 0.0, 0.3)
    res = run_batch(m, x0, n_transient=0, n_record=30, cross_capacity=1000)
    codes = res.rows(0)[:, COL_CODE].astype(int)
    assert {c // 4 for c in codes} == {0, 1}
    one = run_batch(GearParams(f_av=0.1), (1.2, 0.0), n_transient=0, n_record=30)
    second = model_from_table(tomllib.loads("""
[model]
coordinates = ["w"]
omega = 0.61
mass = [[1]]
linear_damping = [[0.03]]
load = [0.05]
[[model.element]]
direction = [1]
gap = [0.7, 0.5]
stiffness = [1.5]
[[model.forcing]]
order = 1
amplitude = [0.3]
omega_power = 2
""")["model"])
    two = run_batch(second, (-0.4, 0.3), n_transient=0, n_record=30, cross_capacity=1000)
    assert two.n_cross[0] > 10
    assert np.abs(res.poincare[0][:, [0, 2]] - one.poincare[0]).max() < 1e-11
    assert np.abs(res.poincare[0][:, [1, 3]] - two.poincare[0]).max() < 1e-11


@pytest.mark.parametrize("x0", [(0.0,) * 6, (1.5, 0.6, -0.3, 0.0, 0.2, 0.0)])
def test_poincare_points_match_the_mpmath_reference(x0):
    """Engine vs the 30-digit Taylor-series reference (shares no code with the engine)."""
    from gearsym.numeric.reference.precise import precise_poincare

    m = _model("contact")
    fast = run_batch(m, x0, n_transient=0, n_record=5, cross_capacity=400)
    assert fast.n_cross[0] > 20
    ref = np.array([[float(a) for a in x] for x in precise_poincare(m, x0, 5, dps=30)])[1:]
    assert np.abs(fast.poincare[0] - ref).max() < 1e-12


def test_derived_saltation_matches_the_tangent_jump_of_the_scipy_baseline():
    """Contact-damped mesh: every subset's derived S against finite differences of the event-driven
    baseline across one crossing; without S the mesh crossings miss by far more."""
    from gearsym.verification.tangent_jump import check_tangent_jump, tangent_jump_nd

    m = _model("contact")
    ok, detail = check_tangent_jump(m)
    assert ok, detail
    mesh = tangent_jump_nd(m)  # the default start: the mesh a gap width beyond its drive side
    assert {r["code"] for r in mesh} >= {0, 1}
    for r in mesh:
        if r["code"] < 4:
            assert r["error"] < 1e-8 and r["error_without_S"] > 1e-3
