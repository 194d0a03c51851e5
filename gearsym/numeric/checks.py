"""Numeric checks run by ``gearsym verify``: each ``() -> (passed, detail)`` against an independent truth.

* ``monodromy_determinant``: det M = exp(-2 xi n T) for several periodic orbits (closed form);
* ``lyapunov_sum``: lambda1 + lambda2 = -2 xi (invariant) on a chaotic and a periodic load;
* ``mpmath_agreement``: the fast engine against the 40-digit mpmath reference over 10 periods of
  a double-sided-impact trajectory;
* ``chain_rule_DP``: eq. (42), the product of basic-mapping Jacobians has the eigenvalues of the
  stroboscopic monodromy;
* ``discontinuity_map_3_2``: the grazing correction scales as d^(3/2) with the derived coefficient.
"""

from __future__ import annotations

import math

import numpy as np

from ..params import GearParams


def check_monodromy_determinant() -> tuple[bool, str]:
    """det M = exp(-2 xi n T) on four periodic orbits (n = 1, 2), relative tolerance 1e-10."""
    from .orbits import find_periodic_orbit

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
    from .lyapunov import lyapunov_spectrum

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
    from .flow import run_batch as _rb

    m = 200
    rec = _rb(p, (0.0, 0.0), n_transient=200, n_record=m, cross_capacity=40 * m)
    T = rec.period
    cr = rec.crossings[0, : rec.n_cross[0]]
    down = cr[cr[:, 3] == 2, 0]
    if not down.size:
        raise RuntimeError(f"no excursion into D3 within {m} periods at f_av={p.f_av}")
    k = int(np.floor((down[0] - 200 * T) / T)) - n // 2
    k = min(max(k, 1), m - n)
    return rec.poincare[0, k - 1].copy()


def check_mpmath_agreement() -> tuple[bool, str]:
    """Engine vs 40-digit mpmath over 10 periods of a double-sided trajectory, tolerance 1e-9."""
    from .flow import run_batch
    from .precise import precise_poincare

    p = GearParams(f_av=0.058)
    n = 10
    start = double_sided_start(p, n)
    fast = run_batch(p, start, n_transient=0, n_record=n, cross_capacity=200)
    ref = np.array([[float(a), float(b)] for a, b in precise_poincare(p, tuple(start), n, dps=40)])[1:]
    diff = float(np.max(np.abs(fast.poincare[0] - ref)))
    codes = set(fast.crossings[0, : fast.n_cross[0], 3].astype(int).tolist())
    double = 2 in codes and 3 in codes
    return diff <= 1e-9 and double, (f"max |engine - mpmath(40 digits)| = {diff:.2e} over {n} periods "
                                     f"at f_av=0.058 (tol 1e-9); reaches D3: {double}")


def check_chain_rule() -> tuple[bool, str]:
    """Eigenvalues of DP_m ... DP_1 (eq. (42)) equal the stroboscopic Floquet multipliers."""
    from .orbits import find_periodic_orbit, mapping_chain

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
