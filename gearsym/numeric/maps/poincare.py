"""Poincaré maps as discrete dynamical systems.

* :class:`StroboscopicMap` -- ``P(x) = phi_T(x)`` sampled at omega t = theta (mod 2 pi); ``P^n``
  with its Jacobian (the monodromy matrix, tangent dynamics with saltation at every crossing).
* :class:`BoundaryMap` -- the return map of the boundary subset dD21 = {u = 1, u' > 0}, in the
  coordinates (t mod T, u') of the section, with its Jacobian.

Both follow the :class:`DiscreteSystem` protocol (``dimension``, ``step(x, tangent)``,
``__call__``, ``jacobian``), so shooting (:func:`gearsym.numeric.maps.orbits.fixed_point`) accepts
either (derived systems compose: a Poincaré map is itself a discrete system).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from ...errors import InputError, NumericalFault
from ...codegen import compiled
from ...model.convert import as_model
from ...params import GearParams
from ..engine.flow import _check_count, _check_state, run_batch
from ...status import OK, status_label


@runtime_checkable
class DiscreteSystem(Protocol):
    """The contract of a discrete dynamical system x -> P(x) that the analyses iterate.

    ``dimension`` is the state size; ``step(x, tangent)`` returns ``(P(x), DP(x) or None,
    status)`` with status ``"ok"`` or the reason the map could not be evaluated ("diverged",
    "chattering"); ``__call__(x)`` is ``P(x)`` and ``jacobian(x)`` is ``DP(x)``.
    """

    dimension: int

    def step(self, x, tangent: bool = False): ...

    def __call__(self, x) -> np.ndarray: ...

    def jacobian(self, x) -> np.ndarray: ...


@dataclass(frozen=True)
class StroboscopicMap:
    """The n-th iterate of the stroboscopic map at phase ``theta``.

    ``P^n(x)`` is the state after n forcing periods T = 2 pi / omega, starting from ``x`` at
    t = theta / omega; its Jacobian is the monodromy matrix of the tangent flow, with the
    saltation matrix S = I + (f+ - f-) grad h^T / (grad h . f-) applied at every crossing.

    >>> P = StroboscopicMap(GearParams(f_av=0.25))
    >>> x = P((1.3, 0.0)); x.shape
    (2,)
    """

    params: GearParams
    theta: float = 0.0
    n: int = 1

    @property
    def dimension(self) -> int:
        """2n: the model's coordinates and their velocities."""
        return 2 * as_model(self.params).structure.n

    def __post_init__(self) -> None:
        _check_count(self.n, "n", 1)
        if not math.isfinite(self.theta):
            raise InputError(f"theta={self.theta} is not finite")

    def step(self, x, tangent: bool = False):
        """(P^n(x), DP^n(x) or None, status); x of shape (d,) or (B, d), d = 2n."""
        d = self.dimension
        x = _check_state(x, dim=d, coords=as_model(self.params).structure.coordinates)
        single = x.ndim == 1
        res = run_batch(self.params, x, n_transient=0, n_record=self.n, theta=self.theta,
                        tangent=tangent)
        out = res.final[:, :d]
        jac = res.tangent if tangent else None
        if single:
            return out[0].copy(), (jac[0].copy() if tangent else None), status_label(res.status[0])
        return out.copy(), (jac.copy() if tangent else None), [status_label(s) for s in res.status]

    def __call__(self, x) -> np.ndarray:
        """P^n(x)."""
        return self.step(x)[0]

    def jacobian(self, x) -> np.ndarray:
        """DP^n(x), the monodromy matrix over n periods."""
        return self.step(x, tangent=True)[1]


@dataclass(frozen=True)
class BoundaryMap:
    """Return map of dD21 = {u = 1, u' > 0}: (t mod T, v) -> (t' mod T, v') at the n-th return.

    The state on the section is (tau, v) with tau = t mod T.  The Jacobian is obtained from the
    tangent flow between the two crossings: a perturbation (d tau, dv) at departure is the state
    perturbation (-v d tau, dv - a d tau) at the departure time (a = u'' there); after the
    flow's tangent map Phi, the arrival-time shift is d tau' = -(dx_u)/v' and dv' = dx_v + a' d tau'.
    """

    params: GearParams
    n: int = 1
    max_periods: int = 200

    dimension = 2

    def step(self, z, tangent: bool = False):
        """((tau', v'), Jacobian or None, status) for one point z = (tau, v) with v > 0."""
        z = _check_state(z, "z")
        if z.ndim != 1:
            raise InputError("BoundaryMap.step takes one point (tau, v)")
        tau, v = float(z[0]), float(z[1])
        if v <= 0:
            raise InputError(f"v={v} must be > 0 on dD21 (u = 1, u' > 0)")
        p = self.params
        T = p.period
        cm = compiled(p)
        ub = float(cm.bounds(p)[0])
        res = run_batch(p, (ub, v), n_transient=0, n_record=self.max_periods, tangent=tangent,
                        stop_code=1, stop_count=self.n, start_time=np.array([tau]))
        status = status_label(res.status[0])
        t1 = float(res.final[0, 2])
        if status != OK or not (res.final[0, 0] == ub):
            raise NumericalFault(
                f"no return to dD21 within {self.max_periods} periods from (tau={tau}, v={v})"
            )
        v1 = float(res.final[0, 1])
        out = np.array([t1 - T * math.floor(t1 / T + 1e-15), v1])
        if not tangent:
            return out, None, status
        J = section_jacobian(res.tangent[0], v, cm.subset_accel(p, 1, tau, v, "target"), v1,
                             cm.subset_accel(p, 1, t1, v1, "source"))
        return out, J, status

    def __call__(self, z) -> np.ndarray:
        return self.step(z)[0]

    def jacobian(self, z) -> np.ndarray:
        return self.step(z, tangent=True)[1]


def section_jacobian(Phi, v0: float, a0: float, v1: float, a1: float) -> np.ndarray:
    """Jacobian of a boundary-to-boundary map in the section coordinates (t, u').

    A departure perturbation (dt, dv) on u = const is the state perturbation
    ``dx0 = (-v0 dt, dv - a0 dt)`` at the departure time; the flow's tangent ``Phi`` carries it
    to ``dx1``, and the arrival section gives ``dt1 = -dx1_u / v1``, ``dv1 = dx1_v + a1 dt1``
    (v, a: u' and u'' at departure 0 and arrival 1).

    With no flow in between (Phi = I, same point) the map is the identity:

    >>> bool(np.allclose(section_jacobian(np.eye(2), 1.0, 0.5, 1.0, 0.5), np.eye(2)))
    True
    """
    J = np.zeros((2, 2))
    for col, dx in enumerate((np.array([-v0, -a0]), np.array([0.0, 1.0]))):
        d = np.asarray(Phi) @ dx
        dt1 = -d[0] / v1
        J[0, col] = dt1
        J[1, col] = d[1] + a1 * dt1
    return J


def _accel(p, t: float, u: float, v: float) -> float:
    """u'' from the model's field in the region containing u."""
    return compiled(p).accel(p, t, u, v)
