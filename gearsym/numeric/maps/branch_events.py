"""Bifurcation events between two points of a branch (the module docstring of
:mod:`gearsym.numeric.maps.continuation`): the test functions of the multipliers, their sign
changes located by Brent's method, a grazing by bisection on the crossing structure, and what was
grazed."""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from ...codegen import compiled
from ...labels import COL_ELEMENT, COL_X, boundary_label
from ...model.convert import as_model
from ..engine.flow import model_labels
from .branch import BifurcationEvent, BranchPoint
from .orbits import floquet_multipliers, orbit_structure

#: Arclength tolerance of event location (the parameter error is smaller: |dp/ds| <= 1).
EVENT_TOL = 1e-9
#: The same for a Neimark-Sacker point (the pair's modulus is then 1 to ~1e-10).
NS_TOL = 1e-12
EVENT_TYPES = ("period-doubling", "fold", "neimark-sacker", "grazing")


def multiplier_tests(M) -> dict:
    """The test functions of the module docstring at monodromy M."""
    M = np.asarray(M, dtype=float)
    mu = floquet_multipliers(M)
    if M.shape == (2, 2):
        # det(I + M), det(I - M) and |mu|^2 - 1 of the complex pair, in their 2-D forms
        tr, det = float(np.trace(M)), float(np.linalg.det(M))
        complex_pair = bool(abs(mu[0].imag) > 1e-12)
        return {
            "period-doubling": 1.0 + tr + det,
            "fold": 1.0 - tr + det,
            "neimark-sacker": (det - 1.0) if complex_pair else None,
        }
    eye = np.eye(M.shape[0])
    pairs = [m for m in mu if m.imag > 1e-12]
    ns = float(np.prod([abs(m) ** 2 - 1.0 for m in pairs])) if pairs else None
    return {
        "period-doubling": float(np.linalg.det(eye + M)),
        "fold": float(np.linalg.det(eye - M)),
        "neimark-sacker": ns,
        "complex-pairs": len(pairs),
    }


def ns_detail(mu) -> dict:
    """Modulus and angle (rad, in (0, pi)) of the complex pair closest to the unit circle."""
    pairs = [m for m in np.asarray(mu, dtype=complex) if m.imag > 1e-12]
    if not pairs:
        return {}
    m = min(pairs, key=lambda z: abs(abs(z) - 1.0))
    return {"modulus": float(abs(m)), "angle": float(np.angle(m))}


def grazing_detail(prob, y, before: str = "", after: str = "", y_after=None) -> dict:
    """Which extremum of u touches which boundary at the located grazing point (n = 1); for
    n > 1 which elements' crossings appear or disappear between the two crossing sequences
    (``elements``) and how close each of their deflections comes to the grazed boundary."""
    from .grazing_orbits import orbit_extrema

    if prob.d > 2:
        return _grazing_detail_nd(prob, y, before, after, y_after)
    q = prob.params_at(y[-1])
    ext = orbit_extrema(q, y[:-1], periods=prob.n, theta=prob.theta)
    if not ext:
        return {}
    from .grazing_orbits import boundary_value

    lab = model_labels(as_model(q).structure)
    if len(lab.elements) == 1:  # the paper's form: the top (+1) or the bottom (-1) boundary
        top, bottom = boundary_value(q, 1), boundary_value(q, -1)
        best = min(ext, key=lambda e: min(abs(e["u"] - top), abs(e["u"] - bottom)))
        b = 1 if abs(best["u"] - top) <= abs(best["u"] - bottom) else -1
        return {"boundary": b, "grazing_time": best["t"], "grazing_u": best["u"],
                "distance": best["u"] - (top if b == 1 else bottom), "acceleration": best["a"]}
    # several elements: every boundary by element and side
    named = [(f"{e}:{sd}", boundary_value(q, f"{e}:{sd}")) for e, sd in lab.boundaries]
    best, (name, ub) = min(((e, nb) for e in ext for nb in named), key=lambda p: abs(p[0]["u"] - p[1][1]))
    element, side = name.split(":")
    return {"boundary": boundary_label(element, side), "element": element, "side": side,
            "grazing_time": best["t"], "grazing_u": best["u"], "distance": best["u"] - ub,
            "acceleration": best["a"]}


def _grazing_detail_nd(prob, y, before: str, after: str, y_after=None) -> dict:
    """The grazed elements and, for each, the smallest |delta_e'| at its crossings on the side
    of the grazing with more of them (the two crossings that merge there meet with delta_e' -> 0)."""
    from collections import Counter

    model = as_model(prob.base)
    lab = model_labels(model.structure)
    cb, ca = Counter(before.split()), Counter(after.split())
    idx = sorted({lab.element_of(name) for name in (cb - ca) + (ca - cb)})
    out = {"elements": [lab.elements[e] for e in idx]}
    n = prob.d // 2
    for e in idx:
        nb = sum(c for k, c in cb.items() if lab.element_of(k) == e)
        na = sum(c for k, c in ca.items() if lab.element_of(k) == e)
        yy = y if (nb >= na or y_after is None) else y_after
        q = prob.params_at(yy[-1])
        _, cr, _, _ = orbit_structure(q, np.asarray(yy[:-1], float), prob.n, prob.theta)
        L = compiled(q).geometry(q)[0]
        rows = cr[cr[:, COL_ELEMENT].astype(int) == e]
        if len(rows):
            v = rows[:, COL_X + n:COL_X + 2 * n]
            out[f"grazing_velocity_{lab.elements[e]}"] = float(np.min(np.abs(v @ L[e])))
    return out


def locate_events(prob, y, t, ds, Ma, Mb, pa: BranchPoint, pb: BranchPoint) -> list:
    """The events between the branch points ``pa`` at y and ``pb`` at y + ds t (monodromies Ma,
    Mb), nearest first: each sign change of a test function located by Brent's method in the
    arclength (every trial a corrector solve of ``prob``), a change of ``prob.key`` by bisection."""
    ta, tb = multiplier_tests(Ma), multiplier_tests(Mb)
    out = []
    cache = {}

    def at(sig):
        if sig not in cache:
            yy, jm = prob.correct(y + sig * t, anchor=y, direction=t, ds=sig)
            cache[sig] = (yy, jm)
        return cache[sig]

    for kind in ("period-doubling", "fold", "neimark-sacker"):
        a, b = ta[kind], tb[kind]
        if a is None or b is None or a * b > 0 or a == b:
            continue
        if kind == "neimark-sacker" and ta.get("complex-pairs") != tb.get("complex-pairs"):
            continue  # a pair became real in between: the product's factors differ at the ends

        def f(sig, kind=kind):
            if sig == 0.0:
                return a
            if sig == ds:
                return b
            yy, jm = at(sig)
            if yy is None:
                raise FloatingPointError("corrector failed during event location")
            v = multiplier_tests(jm[1])[kind]
            return v if v is not None else a

        xtol = NS_TOL if kind == "neimark-sacker" else EVENT_TOL
        try:
            sig = brentq(f, 0.0, ds, xtol=xtol, rtol=1e-15, maxiter=200)
        except (FloatingPointError, ValueError):
            continue
        yy, jm = at(sig) if 0 < sig < ds else ((y, (None, Ma)) if sig == 0 else (None, None))
        if yy is None:
            continue
        mu = floquet_multipliers(jm[1])
        detail = {"monodromy_tests": multiplier_tests(jm[1])[kind]}
        if kind == "neimark-sacker":
            detail.update(ns_detail(mu))
            if not abs(detail.get("modulus", 0.0) - 1.0) <= 1e-6:
                continue  # the sign change came from a pair turning real, not from |mu| = 1
        out.append(BifurcationEvent(kind, float(yy[-1]), prob.n, np.array(yy[:-1]), mu, detail))
    if prob.key(pa.mapping) != prob.key(pb.mapping):
        lo, hi = 0.0, ds
        m_lo = pa.mapping
        ylo = y
        while hi - lo > EVENT_TOL:
            mid = 0.5 * (lo + hi)
            yy, jm = at(mid)
            if yy is None:
                break
            if prob.key(prob.structure(yy)[0]) == prob.key(m_lo):
                lo, ylo = mid, yy
            else:
                hi = mid
        yg = ylo
        jm = at(lo)[1] if lo > 0 else (None, Ma)
        ev = BifurcationEvent("grazing", float(yg[-1]), prob.n, np.array(yg[:-1]),
                              floquet_multipliers(jm[1]),
                              {"mapping_before": pa.mapping, "mapping_after": pb.mapping,
                               "motion_before": pa.motion, "motion_after": pb.motion})
        ev.detail.update(grazing_detail(prob, yg, pa.mapping, pb.mapping, at(hi)[0] if hi < ds else None))
        out.append(ev)
    out.sort(key=lambda e: abs(e.value - y[-1]))
    return out
