"""Smooth codimension-two points of PD and NS curves against SciPy: fold-flip, 1:2, flip-ns, fold-ns.

The fold-flip and flip-ns models are two *decoupled* linear oscillators x and y whose clearances are never reached (a
Mathieu coordinate rests on the drive side of a dead zone [-10, 0] under a constant load; a
coordinate without forcing stays at 0, inside its element's gap or with no element at all), so
the monodromy is block diagonal, ``M = diag(M_x, M_y)``, each block the monodromy of one linear
2 x 2 ODE ``z'' + c z' + (k0 + k1 cos omega t) z = 0``:

* a damped Mathieu block has a multiplier -1 on the boundary of its principal tongue
  (omega near 2 times its natural frequency);
* a block with stiffness s has a multiplier +1 at s = 0 (a fold of the unforced orbit z = 0);
* a block with damping c has det M = exp(-c T) (Liouville): its complex pair is on the unit
  circle at c = 0 (an NS set).

The codimension-two point is where one block meets one condition and the other block the other.
Independent truth: each block's monodromy from SciPy ``solve_ivp`` (DOP853, rtol 1e-12, columns
from unit initial states; no gearsym engine code), and the two conditions solved together by
``fsolve`` on those monodromies only.

fold-ns: two such blocks decoupled put the point where both parameters are round (the stiffness
s = 0 and the damping c = 0, points of the curve's step grid): a detector that reported the
nearest curve point would pass.  The fold-ns model instead holds a Mathieu coordinate at x = 1
(a load and a forcing balance its mesh exactly) with its +1 tongue boundary (omega near its
natural frequency) as the fold, and couples y to it by a stiffness, so y's pair reaches the unit
circle at a damping c != 0 that depends on omega: both coordinates of the point come from fsolve
on the full 4 x 4 SciPy monodromy.

1:2 on a PD curve: two *decoupled* PD curves cross at a semisimple double -1, where the curve's
test function ``pq`` (p.q of the null vectors of M + I, built for the generic Jordan block) stays
constant (the null vectors are the x block's throughout), so it does not fire there; the 1:2 test
couples the two Mathieu blocks weakly (an antisymmetric stiffness), where the double -1 is a
Jordan block, and the truth is the full 4 x 4 SciPy monodromy.
"""

from __future__ import annotations

import math
import tomllib

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

import gearsym as gs
from gearsym.model.toml import model_from_table

#: The mesh element of a Mathieu coordinate x: stiffness 1 + k1 cos(omega t) on the drive side of
#: the dead zone [-10, 0], where the load keeps x (never reaching 0).
MESH = """
[[model.element]]
name = "mesh"
direction = [1, 0]
gap = [0, 10]
stiffness = [1, "k1"]
"""


def _text(name, damping, stiffness, load, parameters, element):
    """A two-coordinate model file (element form, unit mass) with these matrices and parameters."""
    return f"""
[model]
name = "{name}"
coordinates = ["x", "y"]
omega = 2.0
mass = [[1, 0], [0, 1]]
linear_damping = {damping}
linear_stiffness = {stiffness}
load = {load}
[model.parameters]
{parameters}
{element}"""


#: x: the Mathieu oscillator on 1 + s + k1 cos(omega t) (the mesh plus the linear s) under a
#: load; y: unforced, stiffness s, no element (it stays at 0).
FOLD_FLIP = _text("mathieu_and_soft", '[[0.05, 0], [0, 0.1]]', '[["s", 0], [0, "s"]]', "[1, 0]",
                  "s = 0.0\nk1 = 0.3", MESH)

#: x: the Mathieu oscillator (1 + k1 cos omega t); y: unforced, stiffness 0.4, damping c.
FLIP_NS = _text("mathieu_and_free", '[[0.05, 0], [0, "c"]]', "[[0, 0], [0, 0.4]]", "[1, 0]",
                "c = 0.02\nk1 = 0.3", MESH)

#: x: a Mathieu coordinate held at x = 1 (the mesh's mean stiffness 1.2 against the load 1.2, its
#: variation k1 cos(omega t) against the forcing k1 cos(omega t): x = 1, y = 0 is the orbit for
#: every parameter value, one unit inside the mesh's drive-side contact); y: stiffness 0.6, damping
#: c, coupled to x by the symmetric stiffness 0.3 (the load 0.3 on y balances it at x = 1).  The
#: fold is x's first-order (omega near its natural frequency, multiplier +1) tongue boundary; the
#: coupling lends y's mode some of x's damping, so its pair reaches |mu| = 1 at a negative c.
COUPLED_STIFFNESS, K0_X, K0_Y, C_X = 0.3, 1.2, 0.6, 0.01
FOLD_NS = _text("mathieu_coupled", f'[[{C_X}, 0], [0, "c"]]',
                f"[[0, {COUPLED_STIFFNESS}], [{COUPLED_STIFFNESS}, {K0_Y}]]",
                f"[{K0_X}, {COUPLED_STIFFNESS}]", "c = 0.02\nk1 = 0.3", f"""
[[model.element]]
name = "mesh"
direction = [1, 0]
gap = [0, 10]
stiffness = [{K0_X}, "k1"]

[[model.forcing]]
order = 1
amplitude = ["k1", 0]
""")

#: Two Mathieu coordinates, each on its own mesh (x: damping 0.05, y: 0.08 and the extra linear
#: stiffness s), coupled by the antisymmetric stiffness [[0, e], [-e, 0]], e = 0.003: near the
#: crossing of the two blocks' tongue boundaries the two multipliers at -1 collide and leave the
#: real axis, and the PD curve passes a (generic, Jordan-block) 1:2 point.
COUPLING = 0.003
RESONANT = _text("two_mathieu", "[[0.05, 0], [0, 0.08]]", f'[[0, {COUPLING}], [{-COUPLING}, "s"]]',
                 "[1, 1]", "s = 0.0\nk1 = 0.3", MESH + MESH.replace('"mesh"', '"mesh_y"')
                 .replace("[1, 0]", "[0, 1]"))

#: RESONANT without the coupling: x's PD curve omega = const crosses y's, which moves with s, at
#: a semisimple double -1.
DECOUPLED = _text("two_mathieu_decoupled", "[[0.05, 0], [0, 0.08]]", '[[0, 0], [0, "s"]]', "[1, 1]",
                  "s = 0.0\nk1 = 0.3", MESH + MESH.replace('"mesh"', '"mesh_y"').replace("[1, 0]", "[0, 1]"))

K1 = 0.3  # the Mathieu blocks' k1 (the models' parameter)


def _model(text):
    return model_from_table(tomllib.loads(text)["model"])


def _monodromy(C, K0, K1, omega):
    """SciPy monodromy of q'' + C q' + (K0 + K1 cos omega t) q = 0 (n x n matrices) over
    T = 2 pi / omega: the state (q, q') from the 2n unit initial states, DOP853 at rtol 1e-12."""
    C, K0, K1 = (np.atleast_2d(np.asarray(X, float)) for X in (C, K0, K1))
    n = len(C)

    def f(t, z):
        Z = z.reshape(2 * n, 2 * n)
        return np.vstack([Z[n:], -(K0 + K1 * math.cos(omega * t)) @ Z[:n] - C @ Z[n:]]).ravel()

    sol = solve_ivp(f, (0.0, 2 * math.pi / omega), np.eye(2 * n).ravel(), method="DOP853",
                    rtol=1e-12, atol=1e-14)
    assert sol.success
    return sol.y[:, -1].reshape(2 * n, 2 * n)


def _block(c, k0, k1, omega):
    """The monodromy of one oscillator z'' + c z' + (k0 + k1 cos omega t) z = 0."""
    return _monodromy(c, k0, k1, omega)


def _det(M, shift):
    return float(np.linalg.det(M + shift * np.eye(len(M))))


def _solve(F, z0):
    """fsolve to its rounding floor (there it may end with ier 3 or 5, "no further improvement" /
    "not making good progress"): the residual of both conditions is the check."""
    z, _, _, msg = fsolve(F, z0, xtol=1e-14, full_output=True)
    assert np.max(np.abs(F(z))) < 1e-12, (F(z), msg)
    return z


def _match(mu, truth) -> float:
    """Largest distance from each multiplier to its nearest in ``truth`` (both ways)."""
    mu, truth = np.asarray(mu, complex), np.asarray(truth, complex)
    return max(max(np.min(np.abs(truth - m)) for m in mu), max(np.min(np.abs(mu - m)) for m in truth))


#: Tolerance of the curve's point (parameters, multipliers, NS angle) against SciPy: the
#: detector's arclength tolerance SMOOTH_CODIM2_TOL (1e-10).
TOL = 1e-10


def _check(r, typ, test, truth, blocks, critical):
    """The curve's one ``typ`` point: found by ``test``, at the parameters ``truth`` and with the
    multipliers of the SciPy ``blocks`` there (one of them ``critical``); returns the point."""
    assert r.status == "ok", r.message
    found = [c for c in r.codim2 if c["type"] == typ]
    assert len(found) == 1, r.codim2
    ev = found[0]
    mu = np.array([complex(*z) for z in ev["multipliers"]])
    assert ev["test"] == test
    for name, value in truth.items():
        assert abs(ev["params"][name] - value) < TOL, (name, ev["params"][name], value)
    assert _match(mu, np.concatenate([np.linalg.eigvals(B) for B in blocks])) < TOL
    assert np.min(np.abs(mu - critical)) < TOL
    return ev


def _ns_angle(ev, My):
    """The NS point's theta is the angle of y's pair, on the unit circle."""
    pair = np.linalg.eigvals(My)
    assert abs(abs(pair[0]) - 1) < TOL and abs(pair[0].imag) > 0.5
    assert abs(ev["theta"] - abs(np.angle(pair[0]))) < TOL


def _fold_flip_truth():
    """(s, omega) where x's Mathieu block has a multiplier -1 and y's soft block +1 (SciPy)."""
    def F(z):
        s, om = z
        return [_det(_block(0.05, 1 + s, K1, om), 1.0), _det(_block(0.1, s, 0.0, om), -1.0)]

    s_t, om_t = _solve(F, [0.001, 2.137])
    return s_t, om_t, [_block(0.05, 1 + s_t, K1, om_t), _block(0.1, s_t, 0.0, om_t)]


def test_fold_flip_on_a_pd_curve_where_the_soft_block_folds():
    """x's PD curve (its tongue boundary moves with s) meets y's fold s = 0: det(M - I) changes
    sign along the PD curve; the point has x's multiplier -1 and y's +1."""
    s_t, om_t, blocks = _fold_flip_truth()
    r = gs.continue_curve(_model(FOLD_FLIP), "pd", "s", -0.01, 0.01, "omega", (1.9, 2.2), step=0.005)
    ev = _check(r, "fold-flip", "det(M-I)", {"s": s_t, "omega": om_t}, blocks, -1.0)
    assert np.min(np.abs(np.array([complex(*z) for z in ev["multipliers"]]) - 1)) < TOL


def test_fold_flip_on_a_fold_curve_where_the_mathieu_block_doubles():
    """The same point from the other curve: y's fold curve s = 0 followed in omega across x's
    tongue boundary, where det(M + I) changes sign."""
    s_t, om_t, blocks = _fold_flip_truth()
    r = gs.continue_curve(_model(FOLD_FLIP), "fold", "omega", 2.134, 2.141, "s", (0.01, -0.01), step=0.005)
    ev = _check(r, "fold-flip", "det(M+I)", {"s": s_t, "omega": om_t}, blocks, 1.0)
    assert np.min(np.abs(np.array([complex(*z) for z in ev["multipliers"]]) + 1)) < TOL


def test_flip_ns_on_an_ns_curve_where_the_mathieu_block_doubles():
    """y's NS set c = 0 (det M_y = exp(-c T) = 1, its pair complex) meets x's tongue boundary:
    det(M + I) changes sign along the NS curve; x's multiplier is -1 there, y's pair on the unit
    circle at the angle SciPy's block gives."""
    def F(z):
        om, c = z
        return [_det(_block(0.05, 1.0, K1, om), 1.0), float(np.linalg.det(_block(c, 0.4, 0.0, om))) - 1.0]

    om_t, c_t = _solve(F, [2.137, 0.001])
    r = gs.continue_curve(_model(FLIP_NS), "ns", "omega", 2.13, 2.145, "c", (0.02, -0.02), step=0.005)
    My = _block(c_t, 0.4, 0.0, om_t)
    ev = _check(r, "flip-ns", "det(M+I)", {"omega": om_t, "c": c_t},
                [_block(0.05, 1.0, K1, om_t), My], -1.0)
    _ns_angle(ev, My)


def _coupled(om, c):
    """SciPy's 4 x 4 monodromy of FOLD_NS linearised about its orbit x = 1, y = 0."""
    K0 = [[K0_X, COUPLED_STIFFNESS], [COUPLED_STIFFNESS, K0_Y]]
    return _monodromy(np.diag([C_X, c]), K0, np.diag([K1, 0.0]), om)


def _pair(M):
    """The eigenvalue of M with the largest imaginary part (y's complex pair)."""
    w = np.linalg.eigvals(M)
    return w[np.argmax(w.imag)]


def test_fold_ns_on_an_ns_curve_of_two_coupled_oscillators():
    """The NS curve of y's mode, followed in omega, crosses x's +1 tongue boundary: det(M - I)
    changes sign there.  Neither parameter is known in closed form: fsolve on SciPy's coupled 4 x 4
    monodromy solves det(M - I) = 0 and |mu_pair|^2 = 1 together (omega* ~ 1.138, c* ~ -1.8e-3, not
    a point of the curve's step grid).  The point's parameters are checked to TOL; its multipliers
    against SciPy's monodromy at the point's own parameters (at the truth they differ by the
    location error times |d mu / d omega| ~ 8, some 2e-10), as is the NS angle; the reported
    fixed point differs from the orbit (1, 0, 0, 0) only along the null vector of M - I (at the
    fold the orbit is a line of fixed points)."""
    def F(z):
        A = _coupled(*z)
        return [_det(A, -1.0), abs(_pair(A)) ** 2 - 1.0]

    om_t, c_t = _solve(F, [1.14, 0.0])
    r = gs.continue_curve(_model(FOLD_NS), "ns", "omega", 1.13, 1.145, "c", (0.02, -0.02), step=0.005)
    assert r.status == "ok", r.message
    found = [c for c in r.codim2 if c["type"] == "fold-ns"]
    assert len(found) == 1, r.codim2
    ev = found[0]
    assert ev["test"] == "det(M-I)"
    assert abs(ev["params"]["omega"] - om_t) < TOL and abs(ev["params"]["c"] - c_t) < TOL, (ev["params"], om_t, c_t)
    M = _coupled(ev["params"]["omega"], ev["params"]["c"])
    mu = np.array([complex(*z) for z in ev["multipliers"]])
    assert _match(mu, np.linalg.eigvals(M)) < TOL
    assert abs(ev["theta"] - abs(np.angle(_pair(M)))) < TOL
    w, V = np.linalg.eig(_coupled(om_t, c_t))
    v = V[:, np.argmin(np.abs(w - 1))].real
    d = np.asarray(ev["fixed_point"]) - [1.0, 0.0, 0.0, 0.0]
    assert np.linalg.norm(d - (v @ d) / (v @ v) * v) < 1e-10, d


def test_1_2_on_a_pd_curve_of_two_coupled_mathieu_oscillators():
    """The full 4 x 4 SciPy monodromy has a double multiplier -1 where its characteristic
    polynomial p and p' both vanish at -1 (fsolve in omega, s); the PD curve's p.q of the null
    vectors of M + I changes sign there.  At a Jordan block the double multiplier is only
    sqrt-conditioned: the pair's mean is checked to TOL, each of the two to sqrt(TOL)."""
    C, K1m = np.diag([0.05, 0.08]), np.diag([K1, K1])

    def K0(s):
        return np.array([[1.0, COUPLING], [-COUPLING, 1.0 + s]])

    def F(z):
        om, s = z
        c = np.poly(_monodromy(C, K0(s), K1m, om))
        return [np.polyval(c, -1.0), np.polyval(np.polyder(c), -1.0)]

    om_t, s_t = _solve(F, [2.135, 0.01])
    r = gs.continue_curve(_model(RESONANT), "pd", "omega", 2.135, 2.1362, "s", (0.0, 0.012), step=0.001)
    assert r.status == "ok", r.message
    found = [c for c in r.codim2 if c["type"] == "1:2"]
    assert len(found) == 1, r.codim2
    ev = found[0]
    assert ev["test"] == "pq"
    assert abs(ev["params"]["omega"] - om_t) < TOL and abs(ev["params"]["s"] - s_t) < TOL
    mu = np.array([complex(*z) for z in ev["multipliers"]])
    near = mu[np.argsort(np.abs(mu + 1))]
    truth = np.linalg.eigvals(_monodromy(C, K0(s_t), K1m, om_t))
    far = truth[np.argsort(np.abs(truth + 1))][2:]
    assert abs(near[:2].mean() + 1) < TOL and np.max(np.abs(near[:2] + 1)) < math.sqrt(TOL)
    assert _match(near[2:], far) < TOL


def test_a_semisimple_double_minus_one_is_not_a_1_2_point():
    """The documented limit (gearsym.numeric.maps.curves): two decoupled Mathieu blocks, x's PD
    curve (omega = omega_x*, x does not depend on s) followed in s across y's tongue boundary.  At
    s* (SciPy: y's block has -1 at omega_x*) M + I has a two-dimensional kernel, a semisimple
    double -1.  The curve passes it: every point at omega_x* (x's SciPy block) to TOL, its
    multipliers those of the two SciPy blocks, y's leftmost above -1 before s* and below after, while
    pq (the null vectors stay x's) keeps its value, and no 1:2 is reported."""
    om_x = _solve(lambda z: [_det(_block(0.05, 1.0, K1, z[0]), 1.0)], [2.137])[0]
    s_y = _solve(lambda z: [_det(_block(0.08, 1.0 + z[0], K1, om_x), 1.0)], [0.01])[0]
    r = gs.continue_curve(_model(DECOUPLED).with_(s=-0.01), "pd", "s", -0.01, 0.03, "omega", (2.2, 2.1),
                          step=0.01)
    assert r.status == "ok", r.message
    s_pts = r.values("s")
    assert s_pts.min() < s_y < s_pts.max()
    pq = [p.tests["pq"] for p in r.points]
    for p in r.points:
        assert abs(p.params["omega"] - om_x) < TOL
        My = _block(0.08, 1.0 + p.params["s"], K1, p.params["omega"])
        w = np.linalg.eigvals(My)
        assert _match(p.multipliers, np.concatenate([np.linalg.eigvals(_block(0.05, 1.0, K1, p.params["omega"])), w])) < TOL
        assert (min(w.real) > -1) == (p.params["s"] < s_y), (p.params, w)
    assert max(pq) - min(pq) < 1e-8 and min(pq) > 0.1, pq
    assert [c for c in r.codim2 if c["type"] == "1:2"] == []
