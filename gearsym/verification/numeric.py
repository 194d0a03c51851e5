"""Numeric checks run by ``gearsym verify``: each ``() -> (passed, detail)`` against an independent truth.

* ``monodromy_determinant``: det M = exp(-2 xi n T) for several periodic orbits (closed form);
* ``lyapunov_sum``: lambda1 + lambda2 = -2 xi (invariant) on a chaotic and a periodic load;
* ``mpmath_agreement``: the fast engine against the 40-digit mpmath reference over 10 periods of
  a double-sided-impact trajectory;
* ``chain_rule_DP``: eq. (42), the product of basic-mapping Jacobians has the eigenvalues of the
  stroboscopic monodromy;
* ``discontinuity_map_3_2``: the grazing correction scales as d^(3/2) with the derived coefficient.

For any one-coordinate model (``gearsym verify --config FILE``) :func:`numeric_checks` runs
:func:`model_checks`: engine vs mpmath (Poincaré points 1e-12, monodromy with saltation 1e-10),
Floquet multipliers vs a SciPy finite-difference monodromy (1e-6), det M vs the derived invariant
(1e-10) and the Lyapunov sum vs the invariant's mean rate (1e-9).
"""

from __future__ import annotations

import math

import numpy as np

from ..labels import COL_CODE, COL_T, code_element
from ..params import GearParams


def check_monodromy_determinant() -> tuple[bool, str]:
    """det M = exp(-2 xi n T) on four periodic orbits (n = 1, 2), relative tolerance 1e-10."""
    from ..numeric.maps.orbits import find_periodic_orbit

    worst = 0.0
    cases = [(0.25, (1.3, 0.0), 1), (0.08, None, 1), (0.1, None, 1), (0.078, (0.13, 0.06), 2)]
    for fav, guess, n in cases:
        orb = find_periodic_orbit(GearParams(f_av=fav), n, guess)
        if not orb.converged:
            return False, f"shooting failed at f_av={fav}: {orb.message}"
        p = orb.params
        expected = math.exp(-2 * p.xi * n * p.period)
        worst = max(worst, abs(orb.determinant / expected - 1))
    return worst <= 1e-10, f"max |det M / exp(-2 xi n T) - 1| = {worst:.2e} over {len(cases)} orbits (tol 1e-10)"


def check_lyapunov_sum() -> tuple[bool, str]:
    """lambda1 + lambda2 = -2 xi to 1e-9 at a chaotic (0.058) and a periodic (0.08) load."""
    from ..numeric.maps.lyapunov import lyapunov_spectrum

    worst = 0.0
    lam = []
    for fav in (0.058, 0.08):
        r = lyapunov_spectrum(GearParams(f_av=fav), transient=300, periods=3000)
        worst = max(worst, abs(r.sum + 2 * r.params.xi))
        lam.append(r.exponents[0])
    return worst <= 1e-9, (f"max |lambda1 + lambda2 + 2 xi| = {worst:.2e} (tol 1e-9); "
                           f"lambda1 = {lam[0]:+.4f} at f_av=0.058, {lam[1]:+.4f} at 0.08")


def double_sided_start(p, n):
    """A point of the attractor whose next n periods contain a whole excursion into D3 (u < -1).

    The window is centred on the first dD23 crossing found after 200 transient periods.
    """
    from ..numeric.engine.flow import run_batch as _rb

    m = 200
    rec = _rb(p, (0.0, 0.0), n_transient=200, n_record=m, cross_capacity=40 * m)
    T = rec.period
    cr = rec.rows(0)
    down = cr[cr[:, COL_CODE] == 2, COL_T]
    if not down.size:
        raise RuntimeError(f"no excursion into D3 within {m} periods at f_av={p.f_av}")
    k = int(np.floor((down[0] - 200 * T) / T)) - n // 2
    k = min(max(k, 1), m - n)
    return rec.poincare[0, k - 1].copy()


def check_mpmath_agreement() -> tuple[bool, str]:
    """Engine vs 40-digit mpmath over 10 periods of a double-sided trajectory, tolerance 1e-9."""
    from ..numeric.engine.flow import run_batch
    from ..numeric.reference.precise import precise_poincare

    p = GearParams(f_av=0.058)
    n = 10
    start = double_sided_start(p, n)
    fast = run_batch(p, start, n_transient=0, n_record=n, cross_capacity=200)
    ref = np.array([[float(a), float(b)] for a, b in precise_poincare(p, tuple(start), n, dps=40)])[1:]
    diff = float(np.max(np.abs(fast.poincare[0] - ref)))
    codes = set(fast.rows(0)[:, COL_CODE].astype(int).tolist())
    double = 2 in codes and 3 in codes
    return diff <= 1e-9 and double, (f"max |engine - mpmath(40 digits)| = {diff:.2e} over {n} periods "
                                     f"at f_av=0.058 (tol 1e-9); reaches D3: {double}")


def check_chain_rule() -> tuple[bool, str]:
    """Eigenvalues of DP_m ... DP_1 (eq. (42)) equal the stroboscopic Floquet multipliers."""
    from ..numeric.maps.orbits import find_periodic_orbit, mapping_chain

    worst = 0.0
    names = []
    for fav in (0.08, 0.1):
        orb = find_periodic_orbit(GearParams(f_av=fav))
        ch = mapping_chain(orb)
        worst = max(worst, float(np.max(np.abs(np.sort_complex(ch.eigenvalues) - np.sort_complex(orb.multipliers)))))
        names.append("·".join(reversed(ch.names)))
    return worst <= 1e-8, f"max |eig(DP_m...DP_1) - Floquet multipliers| = {worst:.2e} (tol 1e-8) for {', '.join(names)}"


def check_discontinuity_map() -> tuple[bool, str]:
    """The grazing correction scales as d^(3/2) with the symbolically derived coefficient."""
    from .discontinuity import verify_discontinuity_map

    r = verify_discontinuity_map()
    return bool(r.passed), (f"fitted exponent {r.exponent:.4f} (local {r.local_exponents[-1]:.4f} at d="
                            f"{r.depths[-1]:.0e}); coefficient {r.coefficients[-1]:.4f} vs derived "
                            f"{r.coefficient_symbolic:.4f} (rel. error {r.relative_errors[-1]:.1e}, "
                            f"falling with d)")


CHECKS = (
    ("monodromy_determinant", check_monodromy_determinant),
    ("lyapunov_sum", check_lyapunov_sum),
    ("mpmath_agreement", check_mpmath_agreement),
    ("chain_rule_DP", check_chain_rule),
    ("discontinuity_map_3_2", check_discontinuity_map),
)


# ---------------------------------------------------------------------------------------------
# The same checks for any one-coordinate model (``gearsym verify --config FILE``).


def _energetic_starts(model) -> list[tuple[float, ...]]:
    """Starts at rest a gap width above the top boundary and below the bottom one (they swing
    through every region in the first periods).  For n coordinates: at rest with the first
    element's deflection a gap width beyond each side of its clearance (q along l_1)."""
    from ..codegen import compiled

    cm = compiled(model)
    if model.structure.n > 1:
        L, G = cm.geometry(model)
        w = float(G[0, 0] + G[0, 1])
        l1 = L[0] / float(L[0] @ L[0])
        d = 2 * model.structure.n
        out = []
        for target in (G[0, 0] + w, -G[0, 1] - w):
            x = np.zeros(d)
            x[: d // 2] = l1 * target
            out.append(tuple(float(v) for v in x))
        return out
    b = cm.bounds(model)
    w = float(b[0] - b[-1]) if b.size > 1 else 1.0
    return [(float(b[0]) + w, 0.0), (float(b[-1]) - w, 0.0)]


def attractor_point(model, transient: int = 200) -> np.ndarray:
    """The stroboscopic point reached after ``transient`` periods from rest in the gap."""
    from ..codegen import compiled
    from ..numeric.engine.flow import run_batch

    if model.structure.n > 1:
        x0 = np.zeros(2 * model.structure.n)
    else:
        b = compiled(model).bounds(model)
        x0 = (float(0.5 * (b[0] + b[-1])) if b.size > 1 else float(b[0]), 0.0)
    return run_batch(model, x0, n_transient=transient - 1, n_record=1).poincare[0, 0].copy()


def _codes(res) -> set[int]:
    """Subset codes among a one-trajectory BatchResult's crossings."""
    return set(res.rows(0)[:, COL_CODE].astype(int).tolist())


def model_mpmath_agreement(model, periods: int = 5, tol: float = 1e-12) -> tuple[bool, str]:
    """Engine vs the 40-digit mpmath reference (Taylor series, tables from the model's data):
    Poincaré points over ``periods`` periods from a point of the attractor and from two
    energetic starts, every boundary crossed in both directions among them; max |difference|
    (absolute, relative to max(1, |x|)) <= ``tol``."""
    from ..numeric.engine.flow import run_batch
    from ..numeric.reference.precise import precise_poincare

    starts = [tuple(attractor_point(model))] + _energetic_starts(model)
    worst, codes = 0.0, set()
    for x0 in starts:
        fast = run_batch(model, x0, n_transient=0, n_record=periods, cross_capacity=64 * periods)
        ref = np.array([[float(a) for a in x] for x in precise_poincare(model, x0, periods, dps=40)])[1:]
        worst = max(worst, float(np.max(np.abs(fast.poincare[0] - ref) / np.maximum(1.0, np.abs(ref)))))
        codes |= _codes(fast)
    from ..codegen import compiled

    if model.structure.n > 1:
        # every element's clearance crossed (not every one of the 4 E subsets: a bearing may
        # only ever touch one side from these starts)
        E = len(model.structure.elements)
        n_codes = 4 * E
        every = all(any(code_element(c) == e for c in codes) for e in range(E))
    else:
        n_codes = 2 * compiled(model).bounds(model).size
        every = codes == set(range(n_codes))
    return worst <= tol and every, (f"max |engine - mpmath(40 digits)| = {worst:.2e} over {periods} periods "
                                    f"from {len(starts)} starts (tol {tol:.0e}); subsets crossed "
                                    f"{len(codes)}/{n_codes}")


def model_tangent_agreement(model, periods: int = 2, tol: float = 1e-10) -> tuple[bool, str]:
    """Engine monodromy (tangent with the saltation matrix at every crossing) vs the mpmath
    tangent over ``periods`` periods from an energetic start; max |difference| / max(1, |Y|)."""
    from mpmath import mp, mpf

    from ..numeric.engine.flow import run_batch
    from ..numeric.reference.precise import precise_flow

    x0 = _energetic_starts(model)[1]
    fast = run_batch(model, x0, n_transient=0, n_record=periods, tangent=True, cross_capacity=64 * periods)
    with mp.workdps(50):
        T = 2 * mp.pi / mpf(model.omega)
        ref = precise_flow(model, x0, 0, [periods * T], dps=40, tangent=True)
    Y = np.array(ref.tangent[0].tolist(), dtype=float)
    err = float(np.max(np.abs(fast.tangent[0] - Y)) / max(1.0, float(np.max(np.abs(Y)))))
    n_cross = len(ref.crossings)
    return err <= tol and n_cross > 0, (f"max |M_engine - M_mpmath| / max(1, |M|) = {err:.2e} over "
                                        f"{periods} periods, {n_cross} crossings (tol {tol:.0e})")


def model_orbit(model, max_period: int = 4):
    """The first converged periodic orbit of period 1 .. ``max_period`` from the attractor."""
    from ..numeric.maps.orbits import find_periodic_orbit

    guess = attractor_point(model)
    orb = None
    for n in range(1, max_period + 1):
        orb = find_periodic_orbit(model, n, guess)
        if orb.converged:
            return orb
    return orb


def fd_monodromy(model, x, period: int = 1, eps: float = 1e-5, rtol: float = 1e-12,
                 atol: float = 1e-14) -> np.ndarray:
    """Central finite differences of P^period with the SciPy event-driven baseline (no tangent,
    no saltation): column j = (P(x + eps e_j) - P(x - eps e_j)) / (2 eps), any n
    (:func:`gearsym.numeric.reference.baseline.baseline_monodromy`)."""
    from ..numeric.reference.baseline import baseline_monodromy

    return baseline_monodromy(model, x, period, eps=eps, rtol=rtol, atol=atol)


def model_floquet_vs_scipy(model, tol: float = 1e-6) -> tuple[bool, str]:
    """Floquet multipliers of a periodic orbit (engine, saltation) vs the eigenvalues of a
    central finite-difference monodromy of the SciPy event-driven integration (no saltation)."""
    from ..numeric.maps.orbits import floquet_multipliers

    orb = model_orbit(model)
    if not orb.converged:
        return False, f"no periodic orbit of period 1..4 converged: {orb.message}"
    mu_fd = floquet_multipliers(fd_monodromy(model, orb.fixed_point, orb.period))
    err = float(np.max(np.abs(mu_fd - orb.multipliers)))
    mu = ", ".join(f"{m.real:+.6f}{m.imag:+.6f}i" for m in orb.multipliers)
    return err <= tol, (f"period-{orb.period} orbit ({orb.mapping or orb.motion}): mu = {mu}; "
                        f"max |mu - mu_SciPy-FD| = {err:.2e} (tol {tol:.0e})")


def model_monodromy_determinant(model, tol: float = 1e-10) -> tuple[bool, str]:
    """det M of a periodic orbit vs the derived invariant exp(int tr A dt) prod det S_i."""
    orb = model_orbit(model)
    if not orb.converged:
        return False, f"no periodic orbit of period 1..4 converged: {orb.message}"
    err = abs(orb.determinant / orb.expected_determinant - 1)
    return err <= tol, (f"period-{orb.period} orbit: det M = {orb.determinant:.15f}, invariant "
                        f"{orb.expected_determinant:.15f}, relative error {err:.2e} (tol {tol:.0e})")


def model_lyapunov_sum(model, tol: float = 1e-9) -> tuple[bool, str]:
    """lambda1 + .. + lambda_2n vs the invariant's mean rate (1 / t) (int tr A dt + sum log det S_i) on
    the attractor (for contact damping -2 xi times the fraction of time in contact)."""
    from ..numeric.maps.lyapunov import lyapunov_spectrum

    r = lyapunov_spectrum(model, attractor_point(model), transient=100, periods=3000)
    if not np.all(np.isfinite(r.exponents)):
        return False, f"the Lyapunov run stopped: {r.status}"
    err = abs(r.sum - r.expected_sum)
    return err <= tol, (f"sum of the {len(r.exponents)} exponents = {r.sum:+.12f}, derived mean rate {r.expected_sum:+.12f}, "
                        f"|diff| = {err:.2e} (tol {tol:.0e}); lambda1 = {r.exponents[0]:+.5f}")


#: The numeric checks run on n-coordinate models too (the n-D engine, references and analyses).
ND_READY = True


def model_checks(model) -> tuple[tuple[str, object], ...]:
    """The numeric checks of ``model`` as ``(name, () -> (passed, detail))`` pairs (like CHECKS).

    >>> [n for n, _ in model_checks(None)][:2]
    ['mpmath_agreement', 'tangent_vs_mpmath']
    """
    return (
        ("mpmath_agreement", lambda: model_mpmath_agreement(model)),
        ("tangent_vs_mpmath", lambda: model_tangent_agreement(model)),
        ("floquet_vs_scipy_fd", lambda: model_floquet_vs_scipy(model)),
        ("monodromy_determinant", lambda: model_monodromy_determinant(model)),
        ("lyapunov_sum", lambda: model_lyapunov_sum(model)),
    )


def numeric_checks(model, only=None) -> list[tuple[str, bool, str]]:
    """Run every numeric check on ``model`` (any Model, or a GearParams), or those
    named in ``only``: a list of ``(name, passed, detail)``; a check that raises counts as failed
    with its error.

    * ``mpmath_agreement``: engine vs 40-digit mpmath Poincaré points, <= 1e-12;
    * ``tangent_vs_mpmath``: engine monodromy (with saltation) vs the mpmath tangent, <= 1e-10;
    * ``floquet_vs_scipy_fd``: Floquet multipliers vs a SciPy finite-difference monodromy, <= 1e-6;
    * ``monodromy_determinant``: det M vs the derived invariant, relative <= 1e-10;
    * ``lyapunov_sum``: the sum of all 2n exponents vs the invariant's mean rate, <= 1e-9.

    Example (about a minute)::

        >>> from gearsym.model import gear_model
        >>> all(ok for _, ok, _ in numeric_checks(gear_model(damping="contact")))  # doctest: +SKIP
        True
    """
    from ..errors import InputError
    from ..model.convert import as_model
    from . import outcome

    model = as_model(model)
    checks = model_checks(model)
    names = [n for n, _ in checks]
    for n in only or ():
        if n not in names:
            raise InputError(f"unknown check {n!r}; known checks: {', '.join(names)}")
    out = []
    for name, fn in checks:
        if only and name not in only:
            continue
        passed, detail = outcome(fn)
        out.append((name, bool(passed), detail))
    return out
