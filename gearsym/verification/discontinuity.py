"""Numeric verification of the 3/2 law of the discontinuity map near grazing.

The symbolic layer (:func:`gearsym.symbolic.grazing.grazing_correction`) predicts that a D2
(free-flight) trajectory whose apex is at ``u = 1 + d`` at time ``t_g`` (``a = q(t_g) < 0``)
receives, through its short excursion into D1, the velocity correction

    Delta v = -k(t_g) (4 sqrt(2)/3) d^{3/2} / sqrt(|a|) + O(d^2).

:func:`verify_discontinuity_map` integrates, for several depths d, the reference orbit (the D2
field throughout, through the apex ``(1 + d, 0)`` at ``t_g``) and the true orbit (same state at
a time before the excursion, switching to the D1 field at ``u = 1`` and back), both with DOP853
at ``rtol = atol = 1e-13`` and exact event location; it measures ``Delta v`` at the exit time,
fits the exponent of ``|Delta v|`` against ``d`` and compares ``Delta v / d^{3/2}`` with the
symbolic coefficient.  The grazing time is where ``q`` is most negative,
``omega t_g + phi = pi``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ..store import numeric_system
from ..errors import InputError
from ..params import PAPER, GearParams

_TOL = 1e-13
DEFAULT_DEPTHS = (3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6)


@dataclass(frozen=True)
class DiscontinuityMapResult:
    """Outcome of :func:`verify_discontinuity_map`.

    Attributes
    ----------
    depths : penetration depths d.
    delta_v : measured velocity corrections at the exit from D1.
    delta_u : measured position corrections there (O(d^2)).
    exponent : least-squares slope of log|delta_v| against log d (3/2 expected).
    local_exponents : slopes between consecutive depths.
    coefficients : measured delta_v / d^{3/2}.
    coefficient_symbolic : -k(t_g) (4 sqrt 2/3)/sqrt|q(t_g)| from the symbolic layer.
    relative_errors : |coefficients / coefficient_symbolic - 1| (shrinking with d).
    t_graze, q_graze : the grazing time and q(t_g).
    passed : exponent within 0.02 of 1.5, relative errors decreasing, the smallest below 1e-2.
    """

    depths: tuple[float, ...]
    delta_v: tuple[float, ...]
    delta_u: tuple[float, ...]
    exponent: float
    local_exponents: tuple[float, ...]
    coefficients: tuple[float, ...]
    coefficient_symbolic: float
    relative_errors: tuple[float, ...]
    t_graze: float
    q_graze: float
    passed: bool

    def to_json(self) -> dict:
        """A JSON-ready dict."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


def _rhs(region: int, params: GearParams):
    f = numeric_system().fields[region]
    p = (params.xi, params.k1, params.omega, params.f_e, params.f_av, params.phi)

    def rhs(t, x):
        return f(t, x[0], x[1], *p)

    return rhs


def _boundary(t, x):
    return x[0] - 1.0


def _solve(region, params, t0, t1, x0, events=None, max_step=np.inf):
    sol = solve_ivp(
        _rhs(region, params), (t0, t1), x0, method="DOP853", rtol=_TOL, atol=_TOL, events=events,
        max_step=max_step,
    )
    if sol.status < 0:  # pragma: no cover - solver failure
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return sol


def _one_depth(d: float, t_g: float, a: float, params: GearParams) -> tuple[float, float]:
    """(delta_v, delta_u) at the exit from D1 for penetration depth d."""
    span = 2.0 * math.sqrt(2.0 * d / abs(a))  # the excursion time at leading order
    t0 = t_g - 1.5 * span
    # Reference orbit through the apex, backward to t0 (D2 field ignores the boundary).
    back = _solve(1, params, t_g, t0, [1.0 + d, 0.0])
    x0 = back.y[:, -1]
    if not x0[0] < 1.0:  # pragma: no cover - the construction guarantees it
        raise RuntimeError("start of the grazing orbit is not in D2")
    # True orbit: D2 until u = 1 (upward), D1 until u = 1 (downward).
    up = lambda t, x: _boundary(t, x)  # noqa: E731
    up.terminal, up.direction = True, 1.0
    # max_step: a short excursion above u = 1 inside one step would hide the crossing.
    s1 = _solve(1, params, t0, t_g + 3 * span, x0, events=[up], max_step=span / 8)
    if s1.status != 1:
        raise RuntimeError(f"d={d}: the orbit did not reach u = 1")
    t_in, x_in = s1.t_events[0][0], s1.y_events[0][0]
    down = lambda t, x: _boundary(t, x)  # noqa: E731
    down.terminal, down.direction = True, -1.0
    s2 = _solve(0, params, t_in, t_in + 4 * span, x_in, events=[down], max_step=span / 8)
    if s2.status != 1:
        raise RuntimeError(f"d={d}: the orbit did not return to u = 1")
    t_out, x_out = s2.t_events[0][0], s2.y_events[0][0]
    ref = _solve(1, params, t0, t_out, x0)
    xr = ref.y[:, -1]
    return float(x_out[1] - xr[1]), float(x_out[0] - xr[0])


def verify_discontinuity_map(
    params: GearParams | None = None, depths: tuple[float, ...] = DEFAULT_DEPTHS
) -> DiscontinuityMapResult:
    """Measure Delta v(d) near grazing of u = 1 from D2 and compare with the 3/2 law.

    Parameters
    ----------
    params : model parameters (default: the paper's, f_av = 0.08); q must become negative,
        i.e. ``f_av < |f_e| omega^2``.
    depths : penetration depths d (small, positive; at least two).

    Returns
    -------
    :class:`DiscontinuityMapResult`.

    >>> r = verify_discontinuity_map(depths=(1e-4, 1e-5))
    >>> abs(r.exponent - 1.5) < 0.02
    True
    """
    from ..symbolic.grazing import velocity_correction_coefficient

    params = PAPER if params is None else params
    if len(depths) < 2 or any(not (0 < d < 0.1) for d in depths):
        raise InputError(f"depths={depths!r}: give at least two depths in (0, 0.1)")
    t_g = ((math.pi - params.phi) % (2 * math.pi)) / params.omega
    a = params.f_av + params.f_e * params.omega**2 * math.cos(params.omega * t_g + params.phi)
    if not a < 0:
        raise InputError(
            f"q(t) = f_av + f_e omega^2 cos(omega t + phi) never becomes negative for these parameters "
            f"(min {a:.4g}); a D2 orbit cannot graze u = 1 from below"
        )
    coef_sym = velocity_correction_coefficient(t_g, params)
    dv, du = zip(*(_one_depth(d, t_g, a, params) for d in depths))
    logd, logv = np.log(depths), np.log(np.abs(dv))
    slope = float(np.polyfit(logd, logv, 1)[0])
    local = tuple(float((logv[i + 1] - logv[i]) / (logd[i + 1] - logd[i])) for i in range(len(depths) - 1))
    coefs = tuple(v / d**1.5 for v, d in zip(dv, depths))
    rel = tuple(abs(c / coef_sym - 1.0) for c in coefs)
    order = np.argsort(depths)[::-1]  # largest d first
    rel_sorted = [rel[i] for i in order]
    decreasing = all(rel_sorted[i + 1] <= rel_sorted[i] * 1.05 + 1e-9 for i in range(len(rel_sorted) - 1))
    passed = abs(slope - 1.5) <= 0.02 and decreasing and min(rel) < 1e-2
    return DiscontinuityMapResult(
        tuple(depths), tuple(dv), tuple(du), slope, local, coefs, coef_sym, rel, t_g, a, bool(passed)
    )
