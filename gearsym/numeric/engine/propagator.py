"""Precomputed region propagators: the tables the exact-switching kernel steps with.

In region ``D_r`` the model is linear with T-periodic coefficients (see :mod:`gearsym.codegen`)::

    x' = A_r(t) x + b_r(t),   A_r(t) = sum_q beta_q(t) A[r, q],   b_r(t) = sum_q beta_q(t) W[r, q],
    beta = (1, cos(omega t), sin(omega t), .., cos(H omega t), sin(H omega t)).

One forcing period ``T = 2 pi / omega`` starting at ``t_off`` is cut into ``M`` equal sub-steps
``[t_j, t_j + h]``.  On each sub-step the flow of region r is, for ``0 <= s <= h``,

    x(t_j + s) = Phi_{r,j}(s) y + sum_q R_{r,j,q}(s) W[r, q],

where ``Phi`` solves ``Phi' = A_r Phi, Phi(0) = I`` and ``R_q`` solves
``R_q' = A_r R_q + beta_q(t) I, R_q(0) = 0``.  Both depend only on the parameters that A reads
(for the paper's model xi, k1, omega) — not on the state, nor on the load and forcing, which enter
through W alone — so one table serves a whole load sweep.
We store their Taylor coefficients in s (order K), obtained from the exact recursion

    (k + 1) Z_{k+1} = sum_{m<=k} A_m Z_{k-m} + F_k,

with ``A_m``, ``F_k`` the Taylor coefficients of ``A_r(t_j + s)`` and of the forcing basis (run by
the compiled kernel of :mod:`gearsym.numeric.engine.taylor`, which gives the bytes of the einsum
recursion it replaced; the bench's ``table-build`` row times it per new omega).  The
polynomials give the dense output inside a step, in which crossings of u = +-1 are located; the
values at ``s = h`` are the step maps.  Why Taylor tables rather than one matrix exponential per
sub-step: the coefficients are exact for this linear, trigonometric model,
and they provide the in-step interpolant that crossing location needs at no extra cost.

The step ``h`` is chosen so that ``h * scale <= H_SCALED`` with ``scale`` the model's fastest rate
(:func:`rate_scale`: ``max(1, H omega, sqrt(k_max / m), c / m)``, for the paper
``max(1, omega, sqrt(1 + k1), 2 xi)``); with order ``K = 14`` the step maps agree with order-22 tables to
< 2e-15 for xi <= 0.5, k1 < 0.95, 0.1 <= omega <= 3, and to ~1e-19 at the paper's parameters
(measured; ``tests/numeric/test_propagator.py``).  Order 16 costs ~40 % more per crossing step
for no gain at double precision.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...codegen import compiled
from ...model.convert import as_model

#: Largest step in units of the fastest time scale of the model.
H_SCALED = 0.3
#: Taylor order of the tables.
ORDER = 14
#: Fewest sub-steps per period.
MIN_STEPS = 16


@dataclass(frozen=True, eq=False)
class PropagatorTables:
    """Taylor tables of one model's table parameters and grid origin t_off (module docstring).

    Attributes
    ----------
    phi_t : (R, M, K+1, d, d)  Taylor coefficients of Phi_{r,j}(s), d = 2n
    resp_t : (R, M, K+1, Q, d, d)  Taylor coefficients of R_{r,j,q}(s)
    A : (R, Q, d, d)  the harmonic split of the Jacobians (for reference)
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


def steps_per_period(params) -> int:
    """M = max(MIN_STEPS, ceil(T * scale / H_SCALED)) for the given parameters.

    >>> from gearsym import GearParams
    >>> steps_per_period(GearParams())
    36
    """
    model = as_model(params)
    return max(MIN_STEPS, math.ceil(model.period * rate_scale(model) / H_SCALED))


def _basis_taylor(omega: float, t_grid: np.ndarray, order: int, H: int = 1) -> np.ndarray:
    """Taylor coefficients in s of the basis beta(t_j + s) (codegen.basis): (M, 2H+1, K+1)."""
    k = np.arange(order + 1)
    fact = np.array([math.factorial(int(i)) for i in k], dtype=float)
    out = np.zeros((t_grid.size, 2 * H + 1, order + 1))
    out[:, 0, 0] = 1.0
    for m in range(1, H + 1):
        w = m * omega
        scale = w**k / fact
        ph = w * t_grid[:, None] + 0.5 * math.pi * k[None, :]
        out[:, 2 * m - 1, :] = np.cos(ph) * scale
        out[:, 2 * m, :] = np.sin(ph) * scale
    return out


def build_tables(params, t_off: float = 0.0, steps: int | None = None,
                 order: int = ORDER) -> PropagatorTables:
    """Compute the propagator tables for ``params`` (only A's parameters and omega matter).

    >>> from gearsym import GearParams
    >>> tab = build_tables(GearParams())
    >>> tab.steps, tab.order
    (36, 14)
    """
    model = as_model(params)
    cm = compiled(model)
    key = (model.structure.fingerprint, cm.table_key(model), float(t_off), steps, order)
    hit = _TABLES.get(key)
    if hit is None:
        hit = _build(model, key)
        _TABLES[key] = hit
        while len(_TABLES) > 1 and (len(_TABLES) > CACHE_ENTRIES or _cached_bytes() > CACHE_BYTES):
            _TABLES.pop(next(iter(_TABLES)))  # the oldest first
    return hit


#: The tables of this process by (fingerprint, table key, t_off, steps, order), oldest first.
_TABLES: dict[tuple, PropagatorTables] = {}
#: Bounds of ``_TABLES``: entries, and bytes of phi_t, resp_t and the n-D work tables kept with
#: them.  A bearing-example entry holds 30 MB (27 regions x 65 sub-steps), so 64 of them held
#: 1.9 GB; under the byte bound an omega sweep's new tables reuse the memory of evicted ones
#: instead of faulting in fresh pages, which cost more than the recursion itself (measured:
#: 25-50 ms of a bearing build on this machine).
CACHE_ENTRIES = 64
CACHE_BYTES = 256 * 2**20


def _cached_bytes() -> int:
    """Bytes held by the cached tables: phi_t, resp_t and the n-D kernel's work tables kept
    with them (:func:`gearsym.numeric.engine.kernel_nd.workspace`)."""
    return sum(t.phi_t.nbytes + t.resp_t.nbytes + getattr(t.__dict__.get("_nd_workspace"), "nbytes", 0)
               for t in _TABLES.values())


def _build(model, key: tuple) -> PropagatorTables:
    _, _, t_off, steps, order = key
    cm = compiled(model)
    A, _ = cm.tables(model)
    R, Q, d = A.shape[0], A.shape[1], A.shape[2]
    H = (Q - 1) // 2
    M = steps if steps is not None else steps_per_period(model)
    omega = model.omega
    T = 2.0 * math.pi / omega
    h = T / M
    t_grid = t_off + h * np.arange(M)
    B = _basis_taylor(omega, t_grid, order, H)  # (M, Q, K+1)
    from .taylor import taylor_tables

    phi_t = np.empty((R, M, order + 1, d, d))
    resp_t = np.empty((R, M, order + 1, Q, d, d))
    taylor_tables(B, np.ascontiguousarray(A), phi_t, resp_t)
    return PropagatorTables(phi_t, resp_t, A, h, T, t_off, key)


def forcing_weights(params) -> np.ndarray:
    """W of the harmonic split for ``params``: shape (R, Q, 2n) (depends on all parameters)."""
    _, W = compiled(params).tables(params)
    return W


def rate_scale(model) -> float:
    """The fastest rate of the model: max(1, H omega, sqrt(k_max / m), c_max / m) (n = 1).

    k_max bounds the restoring stiffness (K + sum_e l_e^2 (s_0 + sum_m |s_m|)), c_max the damping
    (C + sum_e l_e^2 c_e), m the mass; the propagator's step is chosen as a fraction of 1 / rate.
    For n > 1 the stiffness and damping bounds are divided by the smallest eigenvalue of M.

    >>> from gearsym.model import paper_model
    >>> round(rate_scale(paper_model()), 12) == round((1 + 0.06) ** 0.5, 12)
    True
    """
    s = model.structure
    chk = s._numeric
    v = model.values
    Mm = np.atleast_2d(np.asarray(chk.mass(*v), dtype=float))
    Km = np.atleast_2d(np.asarray(chk.stiffness(*v), dtype=float))
    Cm = np.atleast_2d(np.asarray(chk.damping(*v), dtype=float))
    kmax = float(np.abs(Km).sum(axis=1).max()) if Km.size else 0.0
    cmax = float(np.abs(Cm).sum(axis=1).max()) if Cm.size else 0.0
    for (dirf, _bp, _bm, s0, harm, cf) in chk.elements:
        d = np.asarray(dirf(*v), dtype=float)
        l2 = float(d @ d)
        kmax += l2 * (float(s0(*v)) + sum(abs(float(a(*v))) for _, a, _ in harm))
        cmax += l2 * float(cf(*v))
    mmin = float(np.linalg.eigvalsh(Mm).min())
    omega = model.omega
    if s.n > 1:
        return max(1.0, s.harmonics * omega, _spectral_rate(model))
    return max(1.0, s.harmonics * omega, math.sqrt(kmax / mmin), cmax / mmin)


def _spectral_rate(model, samples: int = 48) -> float:
    """Largest modulus of an eigenvalue of any region's frozen-time A_r(t) over one period.

    For one coordinate this is the bound :func:`rate_scale` writes in closed form
    (sqrt(k / m) underdamped, up to c / m overdamped); for n coordinates the row-sum bound on
    K over-estimates the fastest mode (for the bearing model 3.3 against 1.9), which would cost
    that factor in steps.  The times sample the period at ``samples`` points and at the extremes
    of every harmonic (a harmonic's coefficient then takes its largest modulus).
    """
    A, _ = compiled(model).tables(model)
    R, Q, d = A.shape[0], A.shape[1], A.shape[2]
    H = (Q - 1) // 2
    w = model.omega
    ts = np.linspace(0.0, 2.0 * math.pi / w, samples, endpoint=False)
    beta = np.ones((samples, Q))
    for i, t in enumerate(ts):
        for m in range(1, H + 1):
            beta[i, 2 * m - 1] = math.cos(m * w * t)
            beta[i, 2 * m] = math.sin(m * w * t)
    At = np.ascontiguousarray(np.einsum("tq,rqab->trab", beta, A).reshape(samples * R, d, d))
    # One eigenvalue problem per distinct matrix (by its bytes): a region whose coefficients do
    # not vary in time (the mesh out of contact) gives the same matrix at every sample.
    _, first = np.unique(At.reshape(samples * R, -1).view(np.dtype((np.void, 8 * d * d))), return_index=True)
    return float(np.abs(np.linalg.eigvals(At[np.sort(first)])).max())
