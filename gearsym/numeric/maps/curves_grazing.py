"""The grazing parts of the two-parameter curves (:mod:`gearsym.numeric.maps.curves`), for any
number of coordinates: which boundary an element and side name, the grazing conditions of a
state, the extreme margin of the orbit to a boundary, and the nonsmooth codimension-two points
found from margins: ``double-grazing`` and ``resonant-grazing``; and the grazing points of PD /
fold / NS curves: ``grazing-pd``, ``grazing-fold``, ``grazing-ns``.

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

Grazing points of a PD / fold / NS curve (the curve system ``sysm`` of
:mod:`gearsym.numeric.maps.curves`, passed in: this module does not import that one).  The point
is the zero of the test determinant det A(M) (``sysm.matrix``: det(M + I), det(M - I),
det(M^[2] - I)) along the grazed boundary's grazing curve (``sysm.on_boundary``), by secant
steps from the start's projection on it until det changes sign (stepping past the secant's
last point where det's noise keeps its sign) and then brentq in its arclength
(:func:`_refine_on_grazing_curve`; the grazing corrector keeps the orbit on the boundary, where
the monodromy is one-sided and smooth), accepted where ``sysm.critical`` holds (NS: a complex
pair, not a neutral saddle).  Between two curve points whose crossing structures differ it
starts from the orbit's local extremum nearest the boundary, at the nearer end and then the
other (:func:`grazing_codim2`); from the last point of a curve whose corrector cannot pass a
grazing, from the square system of the grazing conditions and the bordered test function, or
where its Newton stalls from the extremum (:func:`grazing_point`).  At a grazing
orbit the monodromy is ill-conditioned (moving the grazing state by 1e-9 moves det(M - I) by
~2e-4 on the bearing example): the test determinant left at such a point is ~1e-8 and two
routes to one point agree to a few 1e-9 in the parameters.
"""

from __future__ import annotations

import math

import numpy as np

from ...codegen import compiled
from ...errors import InputError
from ...labels import SIDE_BACK, SIDE_DRIVE, SIDES
from ...model.convert import as_model
from ..engine.flow import model_labels, run_batch
from .branch_events import ns_detail
from .orbits import find_periodic_orbit, floquet_multipliers
from .palc import tangent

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


def sample_margins(params, S, which) -> np.ndarray:
    """``delta - b`` of the boundary ``which`` at the orbit samples S (rows (t, x))."""
    lv, b = boundary_geometry(params, which)
    return S[:, 1:1 + len(lv)] @ lv - b


def margin(params, x0, k: int, which, samples=None, theta: float = 0.0, beyond=None):
    """The margin of the period-k orbit through the state x0 on the section omega t = theta to
    the boundary ``which`` (module docstring): ``(value, t, beyond)``, or None where the orbit
    crosses the boundary (its samples on both sides) or the extremum leaves its window.
    ``beyond`` True / False tracks the minimum / maximum whatever the samples (the margin
    continued through its sign change, where the orbit has begun to cross)."""
    S = orbit_samples(params, x0, k, theta) if samples is None else samples
    dl = sample_margins(params, S, which)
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


def _one_sided(at, sysm):
    """``at`` with the corrector's differences one-sided where a central one straddles a change
    of the regions visited (``sysm.one_sided``): near a touching zero the orbit comes within the
    difference step of the boundary, where the central difference stalls Newton."""
    def one_sided(s):
        sysm.one_sided = True
        try:
            return at(s)
        finally:
            sysm.one_sided = False
    return one_sided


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
            at = _one_sided(_corrected(sysm, y, t, {}), sysm)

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


# ------------------------------------------------ grazing-pd / grazing-fold / grazing-ns points

def grazing_codim2(sysm, pa, pb, out: list) -> None:
    """The grazing-pd / grazing-fold / grazing-ns points between two PD / fold / NS points whose
    crossing structures differ (the curve is continued on the far side): one per grazed
    boundary, each solved for as the zero of the test determinant along that boundary's grazing
    curve (:func:`_refine_on_grazing_curve`), started from the orbit's extremum nearest the
    boundary at whichever end comes nearer (where that finds nothing, from the same boundary's
    extremum at the other end: on the bearing NS curve the grazing curve through the nearer end
    can run almost along ``Q``, its point at that end's ``P`` far away).  Not a bracket end: the curve's corrector often
    fails between the two points (the curve's corner at the grazing), and one step can hold two
    grazings (of two elements).  A grazing not solved for is reported at the bracket's converged
    end nearer it, with ``"refined": false``."""
    if sysm.graze:
        return
    ka, kb = sysm.key_of(pa.mapping), sysm.key_of(pb.mapping)
    if ka == kb:
        return
    qa, qb = (sysm.base.with_(**p.params) for p in (pa, pb))
    els = as_model(qa).structure.element_names
    # the elements whose crossing sequences changed (n > 1: the key is per element; n = 1 its one)
    changed = [els[e] for e in range(len(els)) if ka[e] != kb[e]] if sysm.d > 2 else list(els)
    groups: dict = {}
    for nm in all_boundaries(qa):
        if nm.split(":")[0] in changed:
            groups.setdefault(nm.split(":")[0], []).append(nm)
    base = {"mapping_before": pa.mapping, "mapping_after": pb.mapping, "continued": True}
    # each end's orbit sampled once, for the margins of every boundary
    ends = [(q, p, orbit_samples(q, p.fixed_point, sysm.k)) for q, p in ((qa, pa), (qb, pb))]
    found: list = []
    for cands in groups.values():
        starts = sorted((_local_extremum_near(q, S, sysm.k, nm) + (nm, q, p)
                         for nm in cands for q, p, S in ends), key=lambda r: abs(r[0]))
        for dist, x_t, t_ext, name, q, p in starts:  # the nearest first, then its other end
            if name != starts[0][3]:
                continue
            yg = np.concatenate([x_t, [q.omega * t_ext, p.params[sysm.P], p.params[sysm.Q]]])
            refined = _refine_on_grazing_curve(sysm, name, yg)
            if refined is not None:
                break
        if refined is None:
            dist, x_t, t_ext, name, q, p = starts[0]
            found.append({"type": f"grazing-{sysm.kind}", "params": dict(p.params),
                        "fixed_point": [float(c) for c in p.fixed_point], "element": name.split(":")[0],
                        "side": name.split(":")[1], "refined": False, **base})
            continue
        found.append(_grazing_report(sysm, name, *refined, p.fixed_point, base))
    found.sort(key=lambda c: c["params"][sysm.P] * (1 if pb.params[sysm.P] >= pa.params[sysm.P] else -1))
    out += found


def _local_extremum_near(q, S, k: int, which, extrema_only: bool = False):
    """(value, state, time) of the local extremum of ``delta - b`` nearest zero over the period-k
    orbit whose dense samples are S (:func:`orbit_samples`, taken once for all the boundaries;
    a grazing adds or removes a pair of crossings at a local extremum, not always the orbit's
    global one): the degree-8 interpolant's extremum through the samples
    (:func:`sample_extremum`), with the dense sample state there.
    Unless ``extrema_only``, the sample nearest zero when it is nearer (the start of a grazing
    between two points whose extremum the samples miss); with it (value inf, None, nan) if no
    extremum is found."""
    dl = sample_margins(q, S, which)
    v = dl[:-1]
    T = k * 2 * math.pi / q.omega
    i0 = int(np.argmin(np.abs(dl)))
    best = (math.inf, None, math.nan) if extrema_only else (float(abs(dl[i0])), S[i0, 1:], float(S[i0, 0]))
    for i in np.flatnonzero((v - np.roll(v, 1)) * (np.roll(v, -1) - v) <= 0):
        ext = sample_extremum(S, dl, int(i), T)
        if ext is not None and abs(ext[0]) < abs(best[0]):
            best = (float(ext[0]), S[int(i), 1:], float(S[int(i), 0]))
    return best


def _grazing_report(sysm, name: str, yg, residual: float, guess, extra: dict) -> dict:
    """The codim2 dict of a grazing-pd / grazing-fold / grazing-ns point yg = (x_theta, theta,
    P, Q) of the grazing curve of ``name``: parameters, the t = 0 section point, the grazing
    state's multipliers (NS: the pair's angle ``ns_angle``), t*."""
    cs = sysm.on_boundary(name)
    qg = cs.params_at(yg)
    x0 = find_periodic_orbit(qg, sysm.k, guess=guess, tol=1e-11)
    element, side = name.split(":")
    T = sysm.k * 2 * math.pi / qg.omega
    # the multipliers of the grazing state's own monodromy (section omega t = theta): the t = 0
    # section point's, by a fresh shooting run, moves them by the map's square-root term
    Mg = cs.evaluate(yg, jacobian=False)[2]
    if Mg is not None and sysm.kind == "ns":
        extra = {**extra, "ns_angle": ns_detail(floquet_multipliers(Mg)).get("angle")}
    return {"type": f"grazing-{sysm.kind}", "params": {sysm.P: float(yg[cs.iP]), sysm.Q: float(yg[cs.iQ])},
            "fixed_point": [float(c) for c in (x0.fixed_point if x0.converged else guess)],
            "multipliers": [[float(z.real), float(z.imag)] for z in floquet_multipliers(Mg)]
            if Mg is not None else [],
            "state": [float(c) for c in yg[:cs.d]], "theta": float(yg[cs.d]),
            "t_star": float(yg[cs.d] / qg.omega % T), "element": element, "side": side,
            "test_residual": residual, **extra}


#: How close (in deflection) the orbit of the last point of a lost PD / fold / NS curve must come
#: to a boundary for the grazing-pd / grazing-fold / grazing-ns point to be solved for.
NEAR_GRAZING = 1e-2


def grazing_point(sysm, y) -> dict | None:
    """The grazing-pd / grazing-fold / grazing-ns point near the last point ``y`` of a lost PD /
    fold / NS curve, if its orbit comes within NEAR_GRAZING of a boundary (of any element: the
    local extremum of ``delta - b`` nearest zero over every boundary, :func:`_local_extremum_near`;
    not a sample near a crossing, which is no grazing): the square system's Newton from the
    orbit's state at the extremum, refined on the grazing curve (:func:`_square_grazing_solve`);
    where it does not converge (on the bearing example's fold curve the square-root term gives it
    a linear rate of ~0.985) the zero of the test determinant along that boundary's grazing curve
    from the extremum's state (:func:`_refine_on_grazing_curve`).  None otherwise."""
    if sysm.graze:
        return None
    q = sysm.params_at(y)
    x = np.asarray(y[:sysm.d], float)
    S = orbit_samples(q, x, sysm.k)
    dist, x_t, t_ext, name = min((_local_extremum_near(q, S, sysm.k, nm, extrema_only=True) + (nm,)
                                  for nm in all_boundaries(q)),
                                 key=lambda r: abs(r[0]))
    if not abs(dist) <= NEAR_GRAZING:
        return None
    th = q.omega * t_ext
    orb = find_periodic_orbit(q, sysm.k, guess=x_t, theta=th, tol=1e-11)
    if not orb.converged:
        return None
    yg = np.concatenate([orb.fixed_point, [th, y[sysm.iP], y[sysm.iQ]]])
    refined = _square_grazing_solve(sysm, name, yg) or _refine_on_grazing_curve(sysm, name, yg)
    if refined is None:
        return None
    return _grazing_report(sysm, name, *refined, x, {"continued": False})


def _square_grazing_solve(sysm, name: str, yg):
    """Newton on the square system of the grazing conditions and the bordered test function
    from ``yg``, then refined on the grazing curve through its point if that brackets a zero
    from there (:func:`grazing_point`).  At the grazing the test function has its square-root
    term (the differences straddle the boundary), so convergence is linear: stopped on a step
    below 1e-9 (or after 40 steps; given up from the fourth step on where a step is over
    SQUARE_STALL times the one before), accepted with |F| <= 1e-10 in the grazing rows and
    |test| <= 1e-5 (and, not refined, where ``sysm.critical`` holds).  (y, |test|) or None."""
    cs = sysm.on_boundary(name, test=sysm.kind)
    last = math.inf
    for it in range(40):
        F, J, _ = cs.evaluate(yg)
        if F is None:
            return None
        try:
            dy = np.linalg.solve(J, -F)
        except np.linalg.LinAlgError:
            return None
        yg = yg + dy
        step = float(np.linalg.norm(dy))
        if step <= 1e-9:
            break
        if it >= 3 and step > SQUARE_STALL * last:
            return None  # no contraction: the square-root term stalls it (the fallback takes over)
        last = step
    F, _, M = cs.evaluate(yg, jacobian=False)
    if F is None or np.linalg.norm(F[:-1]) > 1e-10 or abs(F[-1]) > 1e-5 or np.linalg.norm(dy) > 1e-8:
        return None
    refined = _refine_on_grazing_curve(sysm, name, yg)
    if refined is None and not sysm.critical(floquet_multipliers(M)):
        return None  # NS: the square system's zero is a neutral saddle
    return refined or (yg, float(abs(F[-1])))


def _refine_on_grazing_curve(sysm, name: str, yg):
    """The grazing-pd / grazing-fold / grazing-ns point as the zero of det A(M) (the matrix of
    :data:`TEST_MATRIX`: det(M + I), det(M - I), det(M^[2] - I)) along the grazing curve through
    ``yg`` (the direct solve's point), checked to be the kind's bifurcation there (NS: a complex
    pair, not a neutral saddle): the grazing curve's corrector holds
    the orbit on the boundary, where the map is one-sided and its monodromy smooth, so brentq in
    its arclength converges where the square system's Newton (differences straddling the
    boundary) only gets within ~1e-6.  Returns (y, |det| there) or None (no bracket found)."""
    from scipy.optimize import brentq

    g = sysm.on_boundary(name)
    y0, J0, M0 = g.correct(yg, fixed=g.iP)
    if y0 is None:
        return None

    def det(M):
        return float(np.linalg.det(sysm.matrix(M)))

    try:
        t = tangent(J0)
    except FloatingPointError:
        return None
    a = det(M0)
    cache: dict = {}

    def at(s):
        if s not in cache:
            cache[s] = g.correct(y0 + s * t, anchor=y0, direction=t, ds=s)
        return cache[s]

    def f(s):
        yy, _, MM = at(s)
        if yy is None:
            raise FloatingPointError("corrector failed")
        return det(MM)

    # secant steps from yg's projection until det changes sign (the start may lie a curve step
    # away: a grazing between two fold / PD points), then brentq on that bracket
    try:
        sa, fa, sb = 0.0, a, 1e-6
        fb = f(sb)
        for _ in range(REFINE_SECANT_STEPS):
            if fa * fb <= 0 or fb == fa:
                break
            sn = sb - fb * (sb - sa) / (fb - fa)
            if not abs(sn) <= REFINE_REACH:
                return None
            sa, fa, sb = sb, fb, sn
            fb = f(sb)
        if fa * fb > 0:
            # the secant can close in on the zero from one side, det's noise at a grazing orbit
            # (~1e-9) keeping its sign: step past it, both ways, 1e-9 growing by 4 up to ~1e-3
            past = next(((sb + d, v) for d in REFINE_PAST for v in (f(sb + d),) if v * fb <= 0), None)
            if past is None:
                return None
            sa, fa = past
        s = brentq(f, min(sa, sb), max(sa, sb), xtol=1e-13, rtol=1e-15, maxiter=100)
    except (FloatingPointError, ValueError):
        return None
    yy, _, MM = at(s)
    if not sysm.critical(floquet_multipliers(MM)):
        return None  # NS: a neutral saddle (two real multipliers with product 1), not a pair on the circle
    return yy, abs(det(MM))


#: The ratio of two Newton steps of the square system above which it is given up as stalled
#: (measured: 0.985 on the bearing example's fold curve, at most 0.6 on the paper's PD curve
#: and 0.25 on the bearing NS curve, which converge).
SQUARE_STALL = 0.9
#: Secant steps and the largest arclength from its start of the search along a grazing curve
#: for its grazing-pd / grazing-fold / grazing-ns point (:func:`_refine_on_grazing_curve`).
REFINE_SECANT_STEPS = 12
REFINE_REACH = 0.2
#: The trial offsets from the secant's last point where it has not changed sign (on the bearing
#: NS curve from the bracket end nearer the mesh's grazing it closed in on det = +1e-9 for
#: twelve steps): +-1e-9 4^j, j = 0..10.
REFINE_PAST = tuple(sg * 1e-9 * 4.0 ** j for j in range(11) for sg in (1.0, -1.0))
