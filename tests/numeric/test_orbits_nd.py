"""Shooting, Lyapunov spectrum and continuation for n-coordinate models (issue 11, item 2).

The bearing model is the issue's pinion-gear pair with radial bearing clearances (three
coordinates, 27 regions), inlined in the element form so that these tests do not depend on the
shipped example files.  Independent truths: the finite-difference monodromy of the event-driven
SciPy integration of ``test_kernel_nd`` (no tangent, no saltation, no engine code), the closed-form
trace of the linear field (Liouville), the eigenvalues of a linear system, and the paper model's
period-doubling value (REPORT claim C19).
"""

import math
import tomllib

import numpy as np
import pytest
from scipy.optimize import brentq

from gearsym.model.toml import model_from_table
from gearsym.labels import COL_CODE, COL_ELEMENT, COL_T
from gearsym.numeric.maps.continuation import continue_orbit
from gearsym.numeric.engine.flow import run_batch, simulate
from gearsym.numeric.maps.lyapunov import lyapunov_spectrum
from gearsym.numeric.maps.orbits import find_periodic_orbit, floquet_multipliers, orbit_structure
from test_kernel_nd import _scipy_strobe

#: The issue's bearing-clearance model: mu_p = mu_g = 0.5 (masses 1/mu = 2), zeta = 0.05
#: (c = 2 zeta / mu = 0.2), kappa = 2 (k = kappa / mu = 4), beta = 0.5, the paper's mesh.
BEARING = """
[model]
name = "bearing"
coordinates = ["u", "u_p", "u_g"]
omega = 0.61
mass = [[1, 0, 0], [0, "m_p", 0], [0, 0, "m_g"]]
linear_damping = [[0, 0, 0], [0, "c_p", 0], [0, 0, "c_g"]]
load = ["f_av", 0, 0]
[model.parameters]
f_av = 0.1
c_mesh = 0.048
m_p = 2.0
m_g = 2.0
c_p = 0.2
c_g = 0.2
k_p = 4.0
k_g = 4.0
beta_p = 0.5
beta_g = 0.5
[[model.element]]
name = "mesh"
direction = [1, 1, -1]
gap = 1
stiffness = [1, 0.06]
damping = "c_mesh"
damping_when = "WHEN"
[[model.element]]
name = "bearing_p"
direction = [0, 1, 0]
gap = "beta_p"
stiffness = ["k_p"]
[[model.element]]
name = "bearing_g"
direction = [0, 0, 1]
gap = "beta_g"
stiffness = ["k_g"]
[[model.forcing]]
order = 1
amplitude = [0.25, 0, 0]
omega_power = 2
"""

#: tr A of the bearing model, by hand: tr(M^-1 C) with C = diag(0, c_p, c_g) + c_mesh l l^T,
#: l = (1, 1, -1), M = diag(1, m_p, m_g); the same in every region when the mesh damps always.
TRACE = -(0.2 / 2 + 0.2 / 2 + 0.048 * (1 + 1 / 2 + 1 / 2))
TRACE_GAP = -(0.2 / 2 + 0.2 / 2)  # mesh damping only in contact, mesh open


def _bearing(when="always", **changes):
    m = model_from_table(tomllib.loads(BEARING.replace("WHEN", when))["model"])
    return m.with_(**changes) if changes else m


def _scipy_fd_monodromy(m, x, eps=1e-5):
    """Central differences of one stroboscopic period of the SciPy event-driven integration."""
    cols = []
    for j in range(x.size):
        d = np.zeros(x.size)
        d[j] = eps
        cols.append((_scipy_strobe(m, x + d, 1)[-1] - _scipy_strobe(m, x - d, 1)[-1]) / (2 * eps))
    return np.array(cols).T


def _match(a, b) -> float:
    """Largest distance from a multiplier of one set to the nearest of the other (both ways)."""
    a, b = np.asarray(a), np.asarray(b)
    return max(np.abs(a[:, None] - b[None, :]).min(axis=1).max(),
               np.abs(a[:, None] - b[None, :]).min(axis=0).max())


#: A state near a stable period-1 orbit at the defaults (f_av = 0.1), two decimals of its fixed
#: point.  The model has two such orbits, mirror images with u_p and u_g exchanged (the same
#: multipliers; this one grazes bearing_g up in f_av, the other bearing_p).  From rest the motion
#: reaches one of them only after a chaotic transient (hundreds to thousands of periods, which
#: one and when set by rounding: a change of the root search at 1e-16 moves it), so the tests
#: that need this orbit start next to it instead of from rest.
NEAR_P1 = (1.72, -0.16, 0.43, 0.05, -0.01, 0.03)


def test_stable_period_one_orbit_multipliers_match_scipy_finite_differences():
    """At the defaults (f_av = 0.1) a stable period-1 orbit with bearing impacts."""
    m = _bearing()
    orb = find_periodic_orbit(m, 1, guess=NEAR_P1)
    assert orb.converged and orb.residual <= 1e-11 and orb.minimal_period == 1
    assert orb.fixed_point.shape == (6,) and orb.multipliers.shape == (6,)
    assert orb.stable
    T = 2 * math.pi / 0.61
    assert abs(orb.determinant / math.exp(TRACE * T) - 1) < 1e-12
    assert abs(orb.expected_determinant / math.exp(TRACE * T) - 1) < 1e-12
    assert orb.crossings.shape[0] >= 2  # bearing impacts on the orbit
    M_fd = _scipy_fd_monodromy(m, orb.fixed_point)
    assert np.abs(orb.monodromy - M_fd).max() < 1e-6
    assert _match(orb.multipliers, np.linalg.eigvals(M_fd)) < 1e-6
    # the SciPy integration returns to the fixed point
    assert np.abs(_scipy_strobe(m, orb.fixed_point, 1)[-1] - orb.fixed_point).max() < 1e-9


@pytest.mark.parametrize("transient, f_av", [(300, 0.11), (80, 0.1), (40, 0.09)])
def test_orbit_from_rest_after_a_transient_that_has_not_settled(transient, f_av):
    """From rest, where the motion is still chaotic when the transient ends (Newton from that
    state alone did not converge at these loads and lengths), the shooting starts again from
    the motion's closest returns: it converges, and the SciPy event-driven integration returns
    to the fixed point after one period."""
    m = _bearing(f_av=f_av)
    orb = find_periodic_orbit(m, 1, transient=transient)
    assert orb.converged, orb.message
    assert np.abs(_scipy_strobe(m, orb.fixed_point, 1)[-1] - orb.fixed_point).max() < 1e-9


def test_unstable_period_one_orbit_by_newton_from_the_period_two_attractor():
    """At f_av = 0.12 the attractor is of period 2; Newton from one of its points finds the
    unstable period-1 orbit, whose flip instability (a real multiplier < -1) the period-2
    attractor is born from; multipliers checked against SciPy."""
    m = _bearing(f_av=0.12)
    tr = simulate(m, np.zeros(6), transient=1000, periods=8)
    assert tr.period == 2
    orb = find_periodic_orbit(m, 1, guess=tr.poincare[-1])
    assert orb.converged and not orb.stable
    mu = orb.multipliers
    assert abs(mu[0].imag) == 0 and mu[0].real < -1
    M_fd = _scipy_fd_monodromy(m, orb.fixed_point)
    assert _match(mu, np.linalg.eigvals(M_fd)) < 1e-6


def test_lyapunov_spectrum_sum_is_the_trace_over_ten_thousand_periods():
    r = lyapunov_spectrum(_bearing(), transient=100, periods=10_000)
    assert r.exponents.shape == (6,) and np.all(np.diff(r.exponents) <= 0)
    assert abs(r.expected_sum - TRACE) < 1e-14
    assert abs(r.sum - TRACE) < 1e-9


def test_lyapunov_sum_with_contact_damping_is_the_time_weighted_trace():
    """Mesh damping only in contact: tr A = TRACE in mesh contact, TRACE_GAP with the mesh open;
    the expected rate from the invariant is checked against the fraction of time the mesh is open
    counted here from the crossings."""
    m = _bearing("contact")
    x0 = run_batch(m, np.zeros(6), n_transient=50, n_record=0).final[0, :6]
    N = 2000
    r = lyapunov_spectrum(m, x0, transient=0, periods=N)
    res = run_batch(m, x0, n_record=N, cross_capacity=40 * N)
    cr = res.rows(0)
    T = res.period
    open_now = -1.0 <= x0[0] + x0[1] - x0[2] <= 1.0
    t_prev, t_open = 0.0, 0.0
    for t, code in cr[cr[:, COL_ELEMENT] == 0][:, [COL_T, COL_CODE]]:
        if open_now:
            t_open += t - t_prev
        open_now = int(code) in (0, 3)
        t_prev = t
    if open_now:
        t_open += N * T - t_prev
    assert 0 < t_open < N * T
    rate = (TRACE_GAP * t_open + TRACE * (N * T - t_open)) / (N * T)
    assert abs(r.expected_sum - rate) < 1e-12
    assert abs(r.sum - r.expected_sum) < 1e-9


def test_continuation_locates_the_grazing_of_a_bearing():
    """From the defaults up in f_av the period-1 orbit's crossings of the gear bearing change:
    a grazing of bearing_g, located where the merging crossings have zero velocity."""
    m = _bearing()
    r = continue_orbit(m, "f_av", 0.1, 0.1052, guess=NEAR_P1, step=2e-3)
    g = [e for e in r.events if e.type == "grazing"]
    assert len(g) == 1 and g[0].detail["elements"] == ["bearing_g"]
    assert 0.1 < g[0].value < 0.1052
    assert g[0].detail["grazing_velocity_bearing_g"] < 1e-3
    # on either side of it the bearing's crossing counts differ by two (a pair appears)
    counts = []
    for dp in (-1e-4, 1e-4):
        orb = find_periodic_orbit(m.with_(f_av=g[0].value + dp), 1, guess=g[0].fixed_point)
        counts.append(int(np.sum(orb.crossings[:, COL_ELEMENT] == 2)))
    assert abs(counts[0] - counts[1]) == 2


NS_MODEL = """
[model]
name = "two_oscillators"
coordinates = ["x", "y"]
omega = 0.61
mass = [[1, 0], [0, 1]]
linear_damping = [["c", 0.02], [0.02, 0.1]]
linear_stiffness = [[1, -0.2], [-0.2, 2]]
load = [0, 0]
[model.parameters]
c = 0.05
[[model.element]]
name = "stop"
direction = [1, -1]
gap = 100
stiffness = [1]
[[model.forcing]]
order = 1
amplitude = [0.1, 0]
omega_power = 0
"""


def _linear_A(c):
    K = np.array([[1.0, -0.2], [-0.2, 2.0]])
    C = np.array([[c, 0.02], [0.02, 0.1]])
    return np.block([[np.zeros((2, 2)), np.eye(2)], [-K, -C]])


def test_neimark_sacker_of_two_coupled_oscillators_at_the_eigenvalue_prediction():
    """Two weakly coupled forced oscillators, the first with damping c: the orbit never reaches
    the stop's clearance, so M = exp(A T) and a complex pair crosses |mu| = 1 where the largest
    real part of eig(A(c)) is zero (found here by brentq on numpy's eigenvalues)."""
    m = model_from_table(tomllib.loads(NS_MODEL)["model"])
    c_star = brentq(lambda c: np.linalg.eigvals(_linear_A(c)).real.max(), -0.05, 0.05, xtol=1e-15)
    r = continue_orbit(m, "c", 0.05, -0.02, step=5e-3)
    ns = [e for e in r.events if e.type == "neimark-sacker"]
    assert r.status == "ok" and len(ns) == 1
    ev = ns[0]
    assert abs(ev.value - c_star) < 1e-9
    mods = np.sort(np.abs(ev.multipliers))
    assert abs(mods[-1] - 1) < 1e-8 and abs(mods[-2] - 1) < 1e-8 and mods[1] < 0.9
    assert abs(ev.detail["modulus"] - 1) < 1e-8
    T = 2 * math.pi / 0.61
    lam = np.linalg.eigvals(_linear_A(c_star))
    crit = lam[np.argmax(lam.real)]
    ang = abs(crit.imag) * T % (2 * math.pi)
    ang = min(ang, 2 * math.pi - ang)  # the pair's angle in (0, pi)
    assert abs(ev.detail["angle"] - ang) < 1e-8
    assert _match(ev.multipliers, np.exp(lam * T)) < 1e-8
    one = run_batch(m.with_(c=ev.value), ev.fixed_point, n_record=1, cross_capacity=8)
    assert one.n_cross[0] == 0  # the clearance is never reached: the linear closed form holds


#: Mesh clearance with LINEAR bearing springs (beta = 0): k = kappa / mu = 2 kappa, the bearing
#: model's masses and damping.  As kappa -> infinity, u_p, u_g -> 0 and delta -> u: the paper's model.
RIGID = """
[model]
name = "rigid_bearing"
coordinates = ["u", "u_p", "u_g"]
omega = 0.61
mass = [[1, 0, 0], [0, 2, 0], [0, 0, 2]]
linear_damping = [[0, 0, 0], [0, 0.2, 0], [0, 0, 0.2]]
linear_stiffness = [[0, 0, 0], [0, "k", 0], [0, 0, "k"]]
load = ["f_av", 0, 0]
[model.parameters]
f_av = 0.085
k = 20.0
[[model.element]]
name = "mesh"
direction = [1, 1, -1]
gap = 1
stiffness = [1, 0.06]
damping = 0.048
[[model.forcing]]
order = 1
amplitude = [0.25, 0, 0]
omega_power = 2
"""


def _first_pd(model):
    r = continue_orbit(model, "f_av", 0.085, 0.075, step=2e-3)
    pd = [e.value for e in r.events if e.type == "period-doubling"]
    assert r.status == "ok" and pd
    return pd[0]


def test_rigid_bearing_limit_period_doubling_converges_to_the_paper_model():
    """The PD of the period-1 orbit of the 3-coordinate model tends to the paper model's PD
    (0.0784315, REPORT claim C19; here the 1-coordinate engine's located value) as kappa grows.

    Tolerance: the error is bounded by a 1/kappa envelope, C / kappa with C = 0.05 (the bearing
    compliance 1/kappa in series with the mesh is the leading perturbation; the measured
    kappa |error| is 0.040 at kappa = 30 and 100 and decreases after), and |error| decreases
    monotonically with kappa; at kappa = 1000 that is 5e-5.
    """
    from gearsym.params import GearParams

    ref = _first_pd(GearParams())
    assert round(ref, 7) == 0.0784315
    m = model_from_table(tomllib.loads(RIGID)["model"])
    errs = []
    for kappa in (30.0, 100.0, 300.0, 1000.0):
        errs.append(abs(_first_pd(m.with_(k=2 * kappa)) - ref))
        assert errs[-1] <= 0.05 / kappa
    assert all(b < a for a, b in zip(errs, errs[1:]))
    assert errs[-1] <= 5e-5


def test_branch_switching_at_the_period_doubling_in_three_coordinates():
    """cascade=1 on the stiff-bearing model (kappa = 1000) switches onto the period-2 branch born
    at the PD; its end point at f_av = 0.077 is a genuine period-2 orbit (P(x) != x, P^2(x) = x)
    whose (u, u') is the paper model's period-2 orbit there: the period-2 amplitude grows like
    sqrt(f_PD - f_av), so a PD shift of <= 5e-5 (the test above) moves the point by at most
    5e-5 / (2 sqrt(0.0014)) < 1e-3; the bearings' deflections are O(1 / kappa)."""
    from gearsym.params import GearParams

    m = model_from_table(tomllib.loads(RIGID)["model"]).with_(k=2000.0)
    r = continue_orbit(m, "f_av", 0.085, 0.077, step=2e-3, cascade=1)
    two = [b for b in r.branch if b.period == 2]
    assert r.status == "ok" and two and two[-1].value == 0.077
    x = two[-1].fixed_point
    P = run_batch(m.with_(f_av=0.077), x, n_record=2).poincare[0]
    assert np.linalg.norm(P[0] - x) > 0.1 and np.linalg.norm(P[1] - x) < 1e-10
    paper = find_periodic_orbit(GearParams(f_av=0.077), 2, guess=x[[0, 3]])
    assert paper.converged and paper.minimal_period == 2
    assert np.abs(paper.fixed_point - x[[0, 3]]).max() < 1e-3
    assert np.abs(x[[1, 2, 4, 5]]).max() < 1e-3
