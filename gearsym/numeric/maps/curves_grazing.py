"""The grazing parts of the two-parameter curves (:mod:`gearsym.numeric.maps.curves`), for any
number of coordinates: which boundary an element and side name, the grazing conditions of a
state, the extreme margin of the orbit to a boundary, and the nonsmooth codimension-two points
found from margins: ``double-grazing`` and ``resonant-grazing``.

A clearance element e has the deflection ``delta_e = l_e . q`` (:mod:`gearsym.labels`) and two
boundaries, its sides: ``drive`` at ``delta_e = b+`` and ``back`` at ``delta_e = -b-``
(the model's geometry, ``compiled(params).geometry``).  A state ``x = (q, q')`` grazes the
boundary when ``l_e . q - b = 0`` and ``l_e . q' = 0`` (:func:`grazing_rows`).

Margins.  For a boundary (f, side) the orbit does not cross, its *margin* is the extreme of
``delta_f - b`` over the orbit that is nearest the boundary: the minimum if the orbit lies
beyond it (``delta_f > b``), the maximum if before it.  The orbit's states at the engine's step
ends (its dense output, exact states of the map) give ``delta_f`` there; the extremum is that of
the degree-8 interpolant through the nine step ends around the extreme sample
(:func:`sample_extremum`; on a linear orbit it agrees with the closed form to ~1e-15, see
``tests/numeric/test_curves_grazing.py``).  A margin changes sign where the orbit starts to cross
that boundary; the side of the orbit is kept from the point where it does not cross, so the
margin is continued through its zero.

* ``double-grazing``: along a grazing curve of one boundary, the margin of a second boundary
  (another element's, or the other side of the same gap) changes sign between two points:
  located by brentq in arclength (each trial a corrector solve of the grazing curve) and
  reported with both boundaries and their grazing times.  A margin below ``MARGIN_FLOOR`` at
  both ends of the step is grazed all along it (a curve of double grazings, e.g. the mirrored
  bearings of a symmetric bearing model): its sign is rounding and nothing is reported.
* ``resonant-grazing``: along a fold curve, a margin touches zero without changing sign (the
  fold curve tangent to the grazing curve): three consecutive points whose margin has a local
  minimum of |margin| between them, its arclength located as the zero of the margin's derivative
  (brentq on a central difference), reported when ``|margin| <= RESONANT_TOL`` there
  (:func:`touching_zero`).
"""

from __future__ import annotations

import math

import numpy as np

from ...codegen import compiled
from ...errors import InputError
from ...labels import SIDE_BACK, SIDE_DRIVE, SIDES
from ...model.convert import as_model
from ..engine.flow import model_labels, run_batch
from .orbits import floquet_multipliers

#: Samples of the interpolant whose extremum gives a margin.
EXTREMUM_POINTS = 9
#: Arclength tolerance of a double-grazing / resonant-grazing point.
MARGIN_CODIM2_TOL = 1e-10
#: |margin| at both ends of a grazing-curve step below which its sign is rounding, not a
#: crossing: the two boundaries are grazed together along the step (the bearing model's two
#: bearings, mirror images when their values are equal, u_g = -u_p), no isolated double-grazing.
MARGIN_FLOOR = 1e-12
#: |margin| at a located touching zero below which it is reported as resonant-grazing.
RESONANT_TOL = 1e-8
#: The codimension-two types the margins give: type -> the curve kind they are found on.
MARGIN_CODIM2 = {"double-grazing": "grazing", "resonant-grazing": "fold"}


def resolve_boundary(params, which) -> tuple[int, str]:
    """(element index, side) of the boundary ``which``: ``"name:side"`` / ``"name side"`` (an
    element of the model and drive / back), or for a one-coordinate model the paper's ``+1`` /
    ``-1`` (its top / bottom boundary).  An InputError naming the model's boundaries otherwise."""
    s = as_model(params).structure
    names = tuple(s.element_names)
    if isinstance(which, (tuple, list)) and len(which) == 2:
        which = f"{which[0]}:{which[1]}"
    key = str(which).strip().replace(" ", ":")
    if ":" in key:
        el, _, side = key.partition(":")
        if el in names and side in SIDES:
            return names.index(el), side
    lab = model_labels(s)
    if lab.boundaries:  # one coordinate: +1 / -1 and the boundaries from the top
        el, side = lab.boundaries[lab.boundary_index(which)]
        return names.index(el), side
    allowed = ", ".join(f"{e}:{sd}" for e in names for sd in SIDES)
    raise InputError(f"boundary {which!r} is not one of the model's: {allowed} (element:side)")


def boundary_name(params, which) -> str:
    """``"name:side"`` of a boundary."""
    e, side = resolve_boundary(params, which)
    return f"{as_model(params).structure.element_names[e]}:{side}"


def boundary_geometry(params, which) -> tuple[np.ndarray, float]:
    """(l_e, b): the element's direction and the boundary's deflection (b+ or -b-)."""
    e, side = resolve_boundary(params, which)
    L, gaps = compiled(params).geometry(params)
    return np.asarray(L[e], float), float(gaps[e, 0] if side == SIDE_DRIVE else -gaps[e, 1])


def all_boundaries(params) -> list[str]:
    """Every boundary of the model, ``"name:side"``, element by element (drive first)."""
    return [f"{e}:{sd}" for e in as_model(params).structure.element_names for sd in (SIDE_DRIVE, SIDE_BACK)]


def grazing_rows(params, which, x) -> np.ndarray:
    """``(l_e . q - b, l_e . q')`` of the state x = (q, q'): both zero where x grazes."""
    lv, b = boundary_geometry(params, which)
    n = len(lv)
    x = np.asarray(x, float)
    return np.array([lv @ x[:n] - b, lv @ x[n:2 * n]])


def orbit_samples(params, x0, k: int, theta: float = 0.0) -> np.ndarray:
    """Rows (t, x) of the period-k orbit through the state x0 on the section omega t = theta:
    the start and the engine's dense output at every step end (exact states of the map)."""
    x0 = np.asarray(x0, float)
    res = run_batch(params, x0, n_record=k, dense_output=True, theta=float(theta))
    t0 = float(theta) / as_model(params).omega
    return np.vstack([np.concatenate([[t0], x0]), res.dense[0]])


def sample_extremum(S, values, i: int, T: float, width: int = EXTREMUM_POINTS):
    """(value, time) of the extremum of the degree ``width - 1`` interpolant of ``values`` (one
    per row of the orbit samples S, periodic with period T) through the ``width`` samples around
    index i, by Newton on its derivative from the sample; None if it leaves the window."""
    t = S[:-1, 0]
    v = np.asarray(values, float)[:-1]
    N = len(t)
    j = np.arange(i - width // 2, i - width // 2 + width)
    tt = t[j % N] + T * (j // N)
    vv = v[j % N]
    c = float(t[i % N] + T * (i // N))
    h = float(np.mean(np.diff(tt)))
    poly = np.polynomial.Polynomial.fit((tt - c) / h, vv, width - 1, domain=[-1, 1], window=[-1, 1])
    d1, d2 = poly.deriv(), poly.deriv(2)
    s = 0.0
    for _ in range(30):
        step = d1(s) / d2(s) if d2(s) != 0 else 0.0
        s -= step
        if abs(step) < 1e-15:
            break
    if not abs(s) <= 1.0:
        return None
    return float(poly(s)), float((c + s * h) % T)


def margin(params, x0, k: int, which, samples=None, theta: float = 0.0, beyond=None):
    """The margin of the period-k orbit through the state x0 on the section omega t = theta to
    the boundary ``which`` (module docstring): ``(value, t, beyond)``, or None where the orbit
    crosses the boundary (its samples on both sides) or the extremum leaves its window.
    ``beyond`` True / False tracks the minimum / maximum whatever the samples (the margin
    continued through its sign change, where the orbit has begun to cross)."""
    lv, b = boundary_geometry(params, which)
    n = len(lv)
    S = orbit_samples(params, x0, k, theta) if samples is None else samples
    dl = S[:, 1:1 + n] @ lv - b
    if beyond is None:
        if not (np.all(dl > 0) or np.all(dl < 0)):
            return None
        beyond = bool(dl[0] > 0)
    i = int(np.argmin(dl[:-1])) if beyond else int(np.argmax(dl[:-1]))
    ext = sample_extremum(S, dl, i, k * 2 * math.pi / as_model(params).omega)
    return None if ext is None else (ext[0], ext[1], beyond)


def margins(params, x0, k: int, skip=(), theta: float = 0.0) -> dict:
    """``{"margin(name:side)": value}`` for every boundary the orbit through x0 on the section
    omega t = theta does not cross (but those in ``skip``), from one set of orbit samples."""
    S = orbit_samples(params, x0, k, theta)
    out = {}
    for nm in all_boundaries(params):
        if nm in skip:
            continue
        m = margin(params, x0, k, nm, S)
        if m is not None:
            out[f"margin({nm})"] = m[0]
    return out


def touching_zero(f, s0: float, s2: float, df=None, h: float = 1e-6, tol: float = RESONANT_TOL):
    """The arclength s in (s0, s2) where f, of one sign on the interval, has a minimum of |f|
    touching zero: the zero of f' (``df``, default a central difference of f with step h) by
    brentq, returned with f there when ``|f(s)| <= tol``; else None (no touching zero: f' keeps
    its sign, or the minimum of |f| stays away from zero)."""
    from scipy.optimize import brentq

    def g(s):
        if df is not None:
            return df(s)
        return (f(s + h) - f(s - h)) / (2 * h)

    try:
        ga, gb = g(s0), g(s2)
        if ga * gb > 0:
            return None
        s = brentq(g, s0, s2, xtol=MARGIN_CODIM2_TOL, rtol=1e-15, maxiter=100)
        v = f(s)
    except (FloatingPointError, ValueError):
        return None
    return (float(s), float(v)) if abs(v) <= tol else None


#: |margin| below which a local minimum of |margin| along a fold curve is located (a touching
#: zero is searched for only there: each trial of the search is two corrector solves).
NEAR_MARGIN = 0.05


def margin_tests(sysm, y) -> dict:
    """The margins of a curve point y (every boundary its orbit does not cross; a grazing
    curve's own boundary left out), keyed ``margin(name:side)``."""
    q = sysm.params_at(y)
    skip = (boundary_name(q, sysm.which),) if sysm.graze else ()
    return margins(q, y[:sysm.d], sysm.k, skip, theta=sysm.theta(y))


def _margin_at(sysm, y, key: str, beyond: bool):
    """The margin ``key`` (``margin(name:side)``) of the curve point y, its side kept."""
    name = key[len("margin("):-1]
    q = sysm.params_at(y)
    return margin(q, y[:sysm.d], sysm.k, name, theta=sysm.theta(y), beyond=beyond)


def _corrected(sysm, y, t, cache):
    def at(s):
        if s not in cache:
            cache[s] = sysm.correct(y + s * t, anchor=y, direction=t, ds=s)
        return cache[s]
    return at


def double_grazing(sysm, y, t, ds, yb, ma: dict, mb: dict, out: list) -> None:
    """Every boundary whose margin changes sign between the grazing-curve points y and
    yb = y + ds t (after correction): brentq in arclength on the margin (the side of the orbit
    kept from the end where it does not cross), each trial a corrector solve; appended to ``out``
    as ``double-grazing`` with both boundaries and their grazing times."""
    from scipy.optimize import brentq

    cache: dict = {}
    at = _corrected(sysm, y, t, cache)
    for name in sorted(set(ma) | set(mb)):
        a, b = ma.get(name), mb.get(name)
        if a is None and b is None:
            continue
        beyond = (a if a is not None else b) > 0
        if a is None:
            r = _margin_at(sysm, y, name, beyond)
            a = None if r is None else r[0]
        if b is None:
            r = _margin_at(sysm, yb, name, beyond)
            b = None if r is None else r[0]
        if a is None or b is None or a * b > 0 or a == b:
            continue
        if max(abs(a), abs(b)) < MARGIN_FLOOR:
            continue  # grazed at both ends: the two boundaries are grazed together all along

        def f(s, name=name, beyond=beyond, a=a, b=b):
            if s == 0.0:
                return a
            if s == ds:
                return b
            yy = at(s)[0]
            r = None if yy is None else _margin_at(sysm, yy, name, beyond)
            if r is None:
                raise FloatingPointError("corrector or extremum solve failed")
            return r[0]

        try:
            s = brentq(f, 0.0, ds, xtol=MARGIN_CODIM2_TOL, rtol=1e-15, maxiter=100)
        except (FloatingPointError, ValueError):
            continue
        yy, _, MM = at(s) if 0.0 < s < ds else (None, None, None)
        if yy is None:
            continue
        r = _margin_at(sysm, yy, name, beyond)
        if r is None or abs(r[0]) > 1e-8:
            continue  # a jump of the extremum (another one took over), not a grazing
        out.append(_event(sysm, "double-grazing", yy, MM, name, r, [
            _boundary(sysm, yy, boundary_name(sysm.params_at(yy), sysm.which),
                      sysm.theta(yy) / sysm.params_at(yy).omega),
            _boundary(sysm, yy, name[len("margin("):-1], r[1])]))


def resonant_grazing(sysm, hist: list, out: list) -> None:
    """A touching zero of a margin along a fold curve (module docstring): ``hist`` the last
    three accepted points as (y, t, ds, margins), ds and t the step that leaves each; a local
    minimum of |margin| at the middle one, below NEAR_MARGIN, is searched for on both steps
    around it by :func:`touching_zero` (f the margin at the corrected point)."""
    if len(hist) < 3:
        return
    (y0, t0, ds0, m0), (y1, t1, ds1, m1), (_, _, _, m2) = hist[-3:]
    for name, v in m1.items():
        a, c = m0.get(name), m2.get(name)
        if a is None or c is None or not (abs(v) < min(abs(a), abs(c)) and abs(v) < NEAR_MARGIN):
            continue
        if a * v <= 0 or c * v <= 0:
            continue  # a sign change: a grazing-fold, found by the crossing structure
        beyond = v > 0
        for y, t, ds in ((y0, t0, ds0), (y1, t1, ds1)):
            at = _corrected(sysm, y, t, {})

            def f(s, at=at, name=name, beyond=beyond):
                yy = at(s)[0]
                r = None if yy is None else _margin_at(sysm, yy, name, beyond)
                if r is None:
                    raise FloatingPointError("corrector or extremum solve failed")
                return r[0]

            hit = touching_zero(f, 1e-6, ds - 1e-6)
            if hit is None:
                continue
            yy, _, MM = at(hit[0])
            r = _margin_at(sysm, yy, name, beyond)
            out.append(_event(sysm, "resonant-grazing", yy, MM, name, r,
                              [_boundary(sysm, yy, name[len("margin("):-1], r[1])]))
            break


def _boundary(sysm, y, name: str, t: float) -> dict:
    q = sysm.params_at(y)
    e, side = resolve_boundary(q, name)
    T = sysm.k * 2 * math.pi / q.omega
    return {"element": as_model(q).structure.element_names[e], "side": side, "t_star": float(t % T)}


def _event(sysm, typ, yy, MM, name, r, boundaries) -> dict:
    mu = floquet_multipliers(MM)
    return {"type": typ, "params": {sysm.P: float(yy[sysm.iP]), sysm.Q: float(yy[sysm.iQ])},
            "state": [float(c) for c in yy[:sysm.d]],
            "multipliers": [[float(z.real), float(z.imag)] for z in mu],
            "boundaries": boundaries, "test": name, "test_value": float(r[0])}
