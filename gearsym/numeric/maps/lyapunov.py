"""Lyapunov spectrum of the gear-pair flow by QR re-orthonormalisation of the tangent dynamics.

The 2n x 2n tangent map (with the saltation matrix at every crossing) is re-orthonormalised at the
end of every forcing period, ``Y = Q R``; the exponents are, per unit dimensionless time,

    lambda_i = (1 / (N T)) sum_{k=1..N} log |R_ii^(k)|,

and by Liouville's formula with saltation (:mod:`gearsym.symbolic.liouville`)
``lambda_1 + ... + lambda_2n = (1 / (N T)) (int tr A_r(t) dt + sum_i log |det S_i|)`` over the recorded
run: for the paper's model tr A_r = -2 xi in every region and S = I, so the sum is ``-2 xi``
exactly; with damping only in contact tr A = -2 xi in contact and 0 in the gap and det S = 1,
so the sum is ``-2 xi`` times the fraction of time in contact (taken from the engine's recorded
crossings).  :attr:`LyapunovResult.expected_sum` is that derived value (a check on every run).
Convergence: the running estimate of lambda_1 over the last quarter of
the run must vary by less than ``tol`` (absolute), otherwise the result's status says so.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ... import defaults as D
from ...errors import InputError
from ...model.convert import as_model, check_params
from ...symbolic.liouville import liouville
from ..engine.liouville import expected_log_det
from ...params import GearParams
from ..engine.flow import _check_count, _check_state, rest_default, run_batch, state_names
from ...status import NOT_CONVERGED, OK, STATUS_CROSS_OVERFLOW, status_label


@dataclass(frozen=True)
class LyapunovResult:
    """Lyapunov exponents (per unit time) with their convergence record.

    exponents (2n of them, decreasing; lambda1 >= lambda2 for the paper's model); history (N, 2n):
    running estimates after each period;
    times (N,); status: "ok", "not-converged" (run too short) or the integration's fault
    ("diverged", "chattering"), in which case the exponents are NaN (``None`` in JSON).
    """

    params: GearParams
    exponents: np.ndarray
    history: np.ndarray
    times: np.ndarray
    spread: float
    status: str
    expected_sum: float = float("nan")

    @property
    def sum(self) -> float:
        """lambda1 + ... + lambda_2n (equals :attr:`expected_sum`; -2 xi for the paper's model)."""
        return float(self.exponents.sum())

    def to_dict(self) -> dict:
        """The ``gearsym lyapunov --json`` schema."""
        ok = bool(np.all(np.isfinite(self.exponents)))
        return {
            "exponents": [float(e) for e in self.exponents] if ok else None,
            "sum": self.sum if ok else None,
            "expected_sum": self.expected_sum,
            "units": "per unit time",
            "periods": int(self.times.size),
            "convergence_spread": self.spread if ok else None,
            "status": self.status,
            "params": self.params.as_dict(),
        }


def exponents_from_sums(sums: np.ndarray, n_periods: int, period: float) -> np.ndarray:
    """(B, 2) Lyapunov sums -> exponents per unit time, sorted decreasing along the last axis."""
    ex = np.asarray(sums, dtype=float) / (n_periods * period)
    return -np.sort(-ex, axis=-1)


def lyapunov_spectrum(
    params: GearParams,
    x0=(0.0, 0.0),
    *,
    transient: int = D.LYAPUNOV_TRANSIENT,
    periods: int = D.LYAPUNOV_PERIODS,
    theta: float = 0.0,
    tol: float = 2e-3,
) -> LyapunovResult:
    """All 2n Lyapunov exponents of the trajectory from ``x0`` (after ``transient`` periods).

    ``x0`` is a state (q_1 .. q_n, q_1' .. q_n'); the default (0, 0) means at rest for any n.

    ``expected_sum`` is the derived mean rate of :func:`expected_mean_rate` over the recorded run.

    >>> r = lyapunov_spectrum(GearParams(f_av=0.25), (1.3, 0.0), transient=100, periods=2000)
    >>> bool(abs(r.sum + 2 * 0.024) < 1e-9), r.exponents[0] < 0, r.expected_sum
    (True, np.True_, -0.048)
    """
    check_params(params)
    transient = _check_count(transient, "transient", 0)
    periods = _check_count(periods, "periods", 1)
    s = as_model(params).structure
    d = 2 * s.n
    x0 = rest_default(x0, s)
    x = _check_state(x0, dim=d, coords=s.coordinates)
    if x.ndim != 1:
        raise InputError(f"x0 must be one state {state_names(s.coordinates)}")
    rate = constant_rate(params)
    cap = 0 if rate is not None else 8 * periods + 64
    while True:
        res = run_batch(params, x, n_transient=transient, n_record=periods, theta=theta,
                        tangent=True, qr=True, cross_capacity=cap)
        if rate is not None or int(res.status[0]) != STATUS_CROSS_OVERFLOW:
            break
        cap *= 4  # more crossings than room for them: the mean rate needs every one
    T = res.period
    hist = res.lyap_hist[0]
    status = status_label(res.status[0])
    k = np.arange(1, periods + 1)
    running = hist / (k[:, None] * T)
    running = -np.sort(-running, axis=1)
    ex = running[-1].copy()
    tail = running[int(0.75 * periods):, 0]
    spread = float(tail.max() - tail.min()) if tail.size else float("inf")
    if status == OK and (periods < 100 or spread > tol):
        status = NOT_CONVERGED
    if status not in (OK, NOT_CONVERGED):
        # the integration stopped early (unbounded growth, chattering): no exponents to report
        n_done = int(np.count_nonzero(np.any(hist != 0.0, axis=1)))
        ex = np.full(d, np.nan)
        running, k, spread = running[:n_done], k[:n_done], float("nan")
    if rate is None:
        if status in (OK, NOT_CONVERGED):
            start = run_batch(params, x, n_transient=transient, n_record=0, theta=theta).final[0, :d]
            t_start = theta / params.omega + transient * T
            rate = expected_mean_rate(params, start, t_start, periods * T,
                                      res.rows(0))
        else:
            rate = float("nan")
    return LyapunovResult(params, ex, running, k * T, spread, status, rate)


def constant_rate(params) -> float | None:
    """tr A when it is one constant in every region and every det S = 1, else None.

    Then ``lambda1 + lambda2 = tr A`` whatever the trajectory (the paper's model: ``-2 xi``).

    >>> from gearsym.model import gear_model
    >>> constant_rate(GearParams()), constant_rate(gear_model(damping="contact"))
    (-0.048, None)
    """
    model = as_model(params)
    L = liouville(model.structure)
    if L.uniform:
        return float(L.trace_fn[0](0.0, *(0.0,) * (2 * model.structure.n), *model.values))
    return None


def expected_mean_rate(params, x_start, t_start: float, duration: float, crossings) -> float:
    """The derived lambda1 + lambda2 over a run: log det Y / duration from the invariant.

    ``(1 / duration) (int tr A_r dt + sum_i log |det S_i|)`` along the trajectory from
    ``x_start`` at ``t_start`` with these crossings (the engine's crossing rows, as it records
    them), :func:`gearsym.numeric.engine.liouville.expected_log_det`; with contact damping it is
    ``-2 xi`` times the fraction of the time spent in contact.

    >>> import numpy as np
    >>> from gearsym.model import gear_model
    >>> m = gear_model(damping="contact")
    >>> row = [1.0, 0, 0, 1, 1, 1.0, 0.5]  # t, mesh, drive, into contact, dD21, u = 1, u' = 0.5
    >>> round(expected_mean_rate(m, (0.0, 0.0), 0.0, 4.0, np.array([row])), 12)  # 3/4 in D1
    -0.036
    """
    rate = constant_rate(params)
    if rate is not None:
        return rate
    return expected_log_det(params, x_start, t_start, duration, np.asarray(crossings)) / duration
