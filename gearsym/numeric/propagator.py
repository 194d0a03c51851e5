"""Precomputed region propagators: the tables the exact-switching kernel steps with.

In region ``D_r`` the model is linear with T-periodic coefficients (see :mod:`gearsym.codegen`)::

    x' = A_r(t) x + b_r(t),   A_r(t) = sum_q beta_q(t) A[r, q],   b_r(t) = sum_q beta_q(t) W[r, q],
    beta = (1, cos(omega t), sin(omega t)).

One forcing period ``T = 2 pi / omega`` starting at ``t_off`` is cut into ``M`` equal sub-steps
``[t_j, t_j + h]``.  On each sub-step the flow of region r is, for ``0 <= s <= h``,

    x(t_j + s) = Phi_{r,j}(s) y + sum_q R_{r,j,q}(s) W[r, q],

where ``Phi`` solves ``Phi' = A_r Phi, Phi(0) = I`` and ``R_q`` solves
``R_q' = A_r R_q + beta_q(t) I, R_q(0) = 0``.  Both depend on (xi, k1, omega) only — not on the
state, nor on f_av, f_e, phi, which enter through W alone — so one table serves a whole load sweep.
We store their Taylor coefficients in s (order K), obtained from the exact recursion

    (k + 1) Z_{k+1} = sum_{m<=k} A_m Z_{k-m} + F_k,

with ``A_m``, ``F_k`` the Taylor coefficients of ``A_r(t_j + s)`` and of the forcing basis.  The
polynomials give the dense output inside a step, in which crossings of u = +-1 are located; the
values at ``s = h`` are the step maps.  Why Taylor tables rather than one matrix exponential per
sub-step (DESIGN.md section 3): the coefficients are exact for this linear, trigonometric model,
and they provide the in-step interpolant that crossing location needs at no extra cost.

The step ``h`` is chosen so that ``h * scale <= H_SCALED`` with ``scale = max(1, omega,
sqrt(1 + k1), 2 xi)``; with order ``K = 14`` the step maps agree with order-22 tables to
< 2e-15 for xi <= 0.5, k1 < 0.95, 0.1 <= omega <= 3, and to ~1e-19 at the paper's parameters
(measured; ``tests/numeric/test_propagator.py``).  Order 16 costs ~40 % more per crossing step
for no gain at double precision.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..codegen import numeric_system
from ..params import GearParams

#: Largest step in units of the fastest time scale of the model.
H_SCALED = 0.3
#: Taylor order of the tables.
ORDER = 14
#: Fewest sub-steps per period.
MIN_STEPS = 16


@dataclass(frozen=True, eq=False)
class PropagatorTables:
    """Taylor tables of one (xi, k1, omega, t_off) (see module docstring).

    Attributes
    ----------
    phi_t : (3, M, K+1, 2, 2)  Taylor coefficients of Phi_{r,j}(s)
    resp_t : (3, M, K+1, 3, 2, 2)  Taylor coefficients of R_{r,j,q}(s)
    A : (3, 3, 2, 2)  the harmonic split of the Jacobians (for reference)
    h : float  sub-step length T / M
    period : float  T = 2 pi / omega
    t_off : float  time of the grid origin (the stroboscopic section is t = t_off + n T)
    """

    phi_t: np.ndarray
    resp_t: np.ndarray
    A: np.ndarray
    h: float
    period: float
    t_off: float
    key: tuple

    @property
    def steps(self) -> int:
        """M, the number of sub-steps per period."""
        return self.phi_t.shape[1]

    @property
    def order(self) -> int:
        """K, the Taylor order."""
        return self.phi_t.shape[2] - 1


def steps_per_period(params: GearParams) -> int:
    """M = max(MIN_STEPS, ceil(T * scale / H_SCALED)) for the given parameters.

    >>> steps_per_period(GearParams())
    36
    """
    scale = max(1.0, params.omega, math.sqrt(1.0 + params.k1), 2.0 * params.xi)
    return max(MIN_STEPS, math.ceil(params.period * scale / H_SCALED))


def _basis_taylor(omega: float, t_grid: np.ndarray, order: int) -> np.ndarray:
    """Taylor coefficients in s of (1, cos(omega (t_j + s)), sin(omega (t_j + s))): (M, 3, K+1)."""
    k = np.arange(order + 1)
    fact = np.array([math.factorial(int(i)) for i in k], dtype=float)
    scale = omega**k / fact
    ph = omega * t_grid[:, None] + 0.5 * math.pi * k[None, :]
    out = np.zeros((t_grid.size, 3, order + 1))
    out[:, 0, 0] = 1.0
    out[:, 1, :] = np.cos(ph) * scale
    out[:, 2, :] = np.sin(ph) * scale
    # exact zeros where cos/sin of multiples of pi/2 are meant to vanish
    return out


def build_tables(params: GearParams, t_off: float = 0.0, steps: int | None = None,
                 order: int = ORDER) -> PropagatorTables:
    """Compute the propagator tables for ``params`` (only xi, k1, omega matter).

    >>> tab = build_tables(GearParams())
    >>> tab.steps, tab.order
    (36, 14)
    """
    key = (params.xi, params.k1, params.omega, float(t_off), steps, order)
    return _build_cached(key)


@lru_cache(maxsize=64)
def _build_cached(key: tuple) -> PropagatorTables:
    xi, k1, omega, t_off, steps, order = key
    p = GearParams(xi=xi, k1=k1, omega=omega)
    A, _ = numeric_system().tables(p)
    M = steps if steps is not None else steps_per_period(p)
    T = 2.0 * math.pi / omega
    h = T / M
    t_grid = t_off + h * np.arange(M)
    B = _basis_taylor(omega, t_grid, order)  # (M, 3, K+1)
    # A_m[r, j] = sum_q B[j, q, m] A[r, q]
    Am = np.einsum("jqm,rqab->rjmab", B, A)  # (3, M, K+1, 2, 2)
    # Z = [Phi | R_0 | R_1 | R_2]: (3, M, K+1, 2, 8)
    Z = np.zeros((3, M, order + 1, 2, 8))
    Z[:, :, 0, 0, 0] = 1.0
    Z[:, :, 0, 1, 1] = 1.0
    eye = np.eye(2)
    for k in range(order):
        acc = np.einsum("rjmab,rjmbc->rjac", Am[:, :, : k + 1], Z[:, :, k::-1])
        for q in range(3):
            acc[:, :, :, 2 + 2 * q : 4 + 2 * q] += B[None, :, q, k, None, None] * eye
        Z[:, :, k + 1] = acc / (k + 1)
    phi_t = np.ascontiguousarray(Z[..., 0:2])
    resp_t = np.ascontiguousarray(
        np.stack([Z[..., 2 + 2 * q : 4 + 2 * q] for q in range(3)], axis=3)
    )
    return PropagatorTables(phi_t, resp_t, A, h, T, t_off, key)


def forcing_weights(params: GearParams) -> np.ndarray:
    """W of the harmonic split for ``params``: shape (3, 3, 2) (depends on all parameters)."""
    _, W = numeric_system().tables(params)
    return W
