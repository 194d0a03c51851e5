"""The linear steady state of the bearing-clearance example in one region (the truth of the
n-D grazing-curve tests, tests/numeric/test_curves_grazing.py and tests/cli/test_curve_cli.py).

With no stiffness modulation (k1 = 0) an orbit that crosses no boundary stays in one region,
where the model is linear, ``M q'' + C_r q' + K_r q = f_r + Re(a e^{i omega t})``; its steady state
is ``q_s + Re(Q e^{i omega t})`` with ``K_r q_s = f_r`` and ``(K_r - omega^2 M + i omega C_r) Q = a``
(numpy.linalg.solve), so every deflection is ``delta_e(t) = l_e . q_s + |l_e . Q| cos(omega t +
arg(l_e . Q))``.  The matrices are read from the model's SymPy structure, not from the engine.
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp

import gearsym as gs

EXAMPLE = "gearsym/examples/bearing_clearance.toml"
#: the linear region of the loaded pair: mesh on its drive flank, the pinion bearing on the back
#: side of its clearance, the gear bearing on the drive side
REGION = ("drive", "back", "drive")
#: no modulation, a small excitation (no boundary crossed), bearings of unequal masses
VALUES = dict(k1=0.0, f_e=0.02, mu_g=0.7, f_av=0.03)


def bearing_model(**kw):
    from pathlib import Path

    root = Path(gs.__file__).parent.parent
    return gs.load_model(str(root / EXAMPLE)).with_(**{**VALUES, **kw})


def _num(model, e):
    return float(sp.sympify(e).subs(dict(zip(model.structure.symbols, model.values))))


def _linear(model, region=REGION):
    """M, C_r, K_r, f_r and the complex forcing amplitude a of the region, from the structure."""
    s = model.structure
    M = np.array([[_num(model, c) for c in r] for r in s.mass])
    C = np.array([[_num(model, c) for c in r] for r in s.damping])
    K = np.array([[_num(model, c) for c in r] for r in s.stiffness])
    f = np.array([_num(model, c) for c in s.load])
    a = np.zeros(s.n, complex)
    for fo in s.forcing:
        assert fo.order == 1
        a += np.array([_num(model, c) for c in fo.amplitude]) * np.exp(1j * _num(model, fo.phase))
    for el, br in zip(s.elements, region):
        lv = np.array([_num(model, c) for c in el.direction])
        assert all(_num(model, h.amplitude) == 0 for h in el.stiffness)
        if br != "gap" or el.damping_when == "always":
            C = C + _num(model, el.damping) * np.outer(lv, lv)
        k0 = _num(model, el.stiffness_mean)
        if br == "drive":
            K, f = K + k0 * np.outer(lv, lv), f + k0 * _num(model, el.gap_drive) * lv
        elif br == "back":
            K, f = K + k0 * np.outer(lv, lv), f - k0 * _num(model, el.gap_back) * lv
    return M, C, K, f, a


def _steady(model):
    M, C, K, f, a = _linear(model)
    w = model.omega
    return np.linalg.solve(K, f), np.linalg.solve(K - w * w * M + 1j * w * C, a)


def deflection(model, e):
    """(mean, amplitude, phase) of delta_e on the linear steady state."""
    qs, Qc = _steady(model)
    lv = np.array([_num(model, c) for c in model.structure.elements[e].direction])
    z = lv @ Qc
    return float(lv @ qs), abs(z), float(np.angle(z))


def _boundary(model, e, side):
    el = model.structure.elements[e]
    return _num(model, el.gap_drive) if side == "drive" else -_num(model, el.gap_back)


def _beyond(e, side):
    """Whether the region's delta_e lies above the boundary (its drive contact is above both
    boundaries, its back contact below both, the gap between them)."""
    return REGION[e] == "drive" or (REGION[e] == "gap" and side == "back")


def margin_cf(model, e, side):
    """min(delta_e) - b where the orbit lies beyond the boundary b (b+ or -b-), max(delta_e) - b
    where before it: the closed form of the solver's margin."""
    mean, amp, _ = deflection(model, e)
    b = _boundary(model, e, side)
    return mean - amp - b if _beyond(e, side) else mean + amp - b


def grazing_fav(model, e, side):
    """f_av where the margin is zero (the margin is affine in f_av)."""
    g0, g1 = margin_cf(model.with_(f_av=0.0), e, side), margin_cf(model.with_(f_av=1.0), e, side)
    return -g0 / (g1 - g0)


def grazing_time(model, e, side):
    """t* in [0, T): the minimum of delta_e (omega t* + psi = pi) where the orbit lies beyond the
    boundary, the maximum (omega t* + psi = 0) where before it."""
    _, _, psi = deflection(model, e)
    return ((math.pi if _beyond(e, side) else 0.0) - psi) / model.omega % model.period


def linear_guess(model):
    qs, Qc = _steady(model)
    return np.concatenate([qs + Qc.real, (1j * model.omega * Qc).real])
