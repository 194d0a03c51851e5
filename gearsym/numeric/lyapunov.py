"""Lyapunov spectrum of the gear-pair flow by QR re-orthonormalisation of the tangent dynamics.

The 2x2 tangent map (with the saltation matrix at every crossing) is re-orthonormalised at the
end of every forcing period, ``Y = Q R``; the exponents are, per unit dimensionless time,

    lambda_i = (1 / (N T)) sum_{k=1..N} log |R_ii^(k)|,

and since tr A_r = -2 xi in every region and S = I, ``lambda_1 + lambda_2 = -2 xi`` exactly
(a check on every run).  Convergence: the running estimate of lambda_1 over the last quarter of
the run must vary by less than ``tol`` (absolute), otherwise the result's status says so.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import defaults as D
from ..errors import InputError
from ..model.convert import check_params
from ..params import GearParams
from .flow import STATUS_NAMES, _check_count, _check_state, run_batch


@dataclass(frozen=True)
class LyapunovResult:
    """Lyapunov exponents (per unit time) with their convergence record.

    exponents (lambda1 >= lambda2); history (N, 2): running estimates after each period;
    times (N,); status: "ok", "not-converged" (run too short) or the integration's fault
    ("diverged", "chattering"), in which case the exponents are NaN (``None`` in JSON).
    """

    params: GearParams
    exponents: np.ndarray
    history: np.ndarray
    times: np.ndarray
    spread: float
    status: str

    @property
    def sum(self) -> float:
        """lambda1 + lambda2 (equals -2 xi)."""
        return float(self.exponents.sum())

    def to_dict(self) -> dict:
        """The ``gearsym lyapunov --json`` schema."""
        ok = bool(np.all(np.isfinite(self.exponents)))
        return {
            "exponents": [float(e) for e in self.exponents] if ok else None,
            "sum": self.sum if ok else None,
            "expected_sum": -2.0 * self.params.xi,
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
    """Both Lyapunov exponents of the trajectory from ``x0`` (after ``transient`` periods).

    >>> r = lyapunov_spectrum(GearParams(f_av=0.25), (1.3, 0.0), transient=100, periods=2000)
    >>> bool(abs(r.sum + 2 * 0.024) < 1e-9), r.exponents[0] < 0
    (True, np.True_)
    """
    check_params(params)
    transient = _check_count(transient, "transient", 0)
    periods = _check_count(periods, "periods", 1)
    x = _check_state(x0)
    res = run_batch(params, x, n_transient=transient, n_record=periods, theta=theta,
                    tangent=True, qr=True)
    T = res.period
    hist = res.lyap_hist[0]
    status = STATUS_NAMES[int(res.status[0])]
    k = np.arange(1, periods + 1)
    running = hist / (k[:, None] * T)
    running = -np.sort(-running, axis=1)
    ex = running[-1].copy()
    tail = running[int(0.75 * periods):, 0]
    spread = float(tail.max() - tail.min()) if tail.size else float("inf")
    if status == "ok" and (periods < 100 or spread > tol):
        status = "not-converged"
    if status not in ("ok", "not-converged"):
        # the integration stopped early (unbounded growth, chattering): no exponents to report
        n_done = int(np.count_nonzero(np.any(hist != 0.0, axis=1)))
        ex = np.full(2, np.nan)
        running, k, spread = running[:n_done], k[:n_done], float("nan")
    return LyapunovResult(params, ex, running, k * T, spread, status)
