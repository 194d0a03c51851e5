"""Batched exact-switching integration of the gear-pair model; the ``Trajectory`` result.

The flow is computed by the compiled kernel of :mod:`gearsym.numeric.engine.kernel` stepping with the
precomputed propagator tables of :mod:`gearsym.numeric.engine.propagator`: every crossing of u = +-1 is
located to ~1e-15 in time, none is missed, and the 2x2 tangent (with saltation at each
crossing) comes along when asked for.

Main entry points:

* :func:`simulate` -- one trajectory with its crossings, Poincaré points, motion class and
  mapping structure, as a :class:`Trajectory`;
* :func:`run_batch` -- many trajectories sharing (xi, k1, omega), each with its own state and
  forcing (f_av, f_e, phi): the workhorse of sweeps, shooting and Lyapunov exponents.
"""

from __future__ import annotations

import operator
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Sequence

import numpy as np

from ...codegen import compile_model, compiled
from ... import defaults as D
from ...errors import InputError
from ...labels import (BRANCH_BITS, BRANCH_LABELS, CODES_PER_ELEMENT, COL_CODE, COL_DIRECTION, COL_ELEMENT,
                       COL_SIDE, COL_T, COL_X, code_direction, code_element, code_side,
                       OFFSET_DIRECTION_INDEX, OFFSET_SIDE_INDEX, branch_bit, row_direction, row_side)
from ...model.convert import as_model, check_params, model_values
from ...model.spec import Model
from ...params import GearParams
from ...status import Status
from ...cache import announce_numba
from .periods import contracting, detect_period, settling
from .propagator import PropagatorTables, build_tables
from . import kernel as _k


def _paper_tables():
    """The paper's names (regions, subsets by code, mappings by their ends) from its symbolic
    model -- through the store of compiled models, so that reading them needs no SymPy."""
    from ...store import paper_structure

    sm = compile_model(paper_structure()).symbolic
    return (tuple(s.name for s in sorted(sm.subsets, key=lambda s: s.code)),
            tuple(r.name for r in sm.regions),
            {(m.departure, m.arrival): m for m in sm.mappings})


SUBSET_NAMES, REGION_NAMES, MAPPING_BY_ENDS = _paper_tables()
announce_numba(_k.__file__)  # numba compiles the kernels on their first call
#: Kernel status code -> printed name (:class:`gearsym.status.Status`).
STATUS_NAMES = {int(s): s.label for s in Status if s.value <= _k.STATUS_CROSS_OVERFLOW}
#: |u| or |u'| beyond this is reported as unbounded growth (status "diverged").
BLOWUP = 1.0e6


def state_names(coords: Sequence[str] = ("u",)) -> str:
    """The state's components in order: ``(q_1 .. q_n, q_1' .. q_n')``.

    >>> state_names(("u", "u_p"))
    "(u, u_p, u', u_p')"
    """
    return "(" + ", ".join([*coords, *(f"{c}'" for c in coords)]) + ")"


def rest_default(x0, structure):
    """``x0``, with the one-coordinate default (0, 0) read as rest for every n (2n zeros).

    >>> from gearsym.model import paper_model
    >>> rest_default((0.0, 0.0), paper_model().structure)
    array([0., 0.])
    """
    try:
        rest = np.size(x0) == 2 and not np.any(np.asarray(x0, dtype=float))
    except (TypeError, ValueError):
        return x0  # not numbers: _check_state says so
    return np.zeros(2 * structure.n) if rest else x0


def _check_state(x0, name: str = "x0", dim: int = 2, coords: Sequence[str] = ("u",)) -> np.ndarray:
    what = state_names(coords)
    try:
        arr = np.asarray(x0, dtype=float)
    except (TypeError, ValueError):
        count = "a pair of" if dim == 2 else str(dim)
        raise InputError(f"{name}={x0!r} is not {count} numbers {what}") from None
    if arr.shape[-1:] != (dim,) or arr.ndim > 2:
        raise InputError(f"{name} must have shape ({dim},) or (N, {dim}): {what}; "
                         f"got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name}={x0!r} is not finite; give finite {what}")
    return arr


def _check_count(value, name: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InputError(f"{name}={value!r} must be an integer >= {minimum}")
    if value < minimum:
        raise InputError(f"{name}={value} must be an integer >= {minimum}")
    return int(value)


@dataclass(frozen=True)
class BatchResult:
    """Raw arrays of :func:`run_batch` (B trajectories), one layout for every model (d = 2n, E
    elements, R regions).

    poincare (B, n_record, d); crossings (B, cap, 5 + d) rows ``(t, element, side, direction,
    code, x)`` with the columns of :mod:`gearsym.labels` (``COL_T`` .. ``COL_X``; ``code`` the
    model's boundary-subset code, the index of its name in ``model_labels(s).subsets``) and
    n_cross (B,) the number of crossings (beyond ``cap`` the status is ``CROSS_OVERFLOW``);
    final (B, d + 2) = (x, t, region); tangent (B, d, d); status (B,) values of
    :class:`gearsym.status.Status` (:attr:`statuses`); delta_min, delta_max (B, E) the
    extremes of every element's deflection delta_e = l_e . q over the recorded part; branches
    (B,) element-branch bits (bit ``BRANCH_BITS e + b``); regions (B,) region bits (bit r:
    region r visited); lyap_sums (B, d); lyap_hist (B, n_record, d); dense (B, n, 1 + d) rows
    (t, x) at every recorded step end; period T; u_range (B, 2) the extremes of the coordinate
    of a one-coordinate model (its kernel tracks them: the analyses of u alone read them), None
    for n > 1; counters the kernel's work counts over the whole batch (transient included) when
    ``run_batch(..., counters=True)``, a dict from ``kernel.COUNTER_NAMES`` to ints, else None:
    sub-steps by path (``steps`` = ``steps_fast`` + ``steps_poly`` + ``steps_cross``), passes of
    the segment loop (``fast``, ``early_exit``, ``bound_proved``, ``search_none``, ``crossings``;
    for n > 1 the first four per element tested) and work per phase (``poly_builds``,
    ``bound_tests``, ``root_brackets``, ``newton_iterations``, ``restarts``, ``saltations``).
    """

    poincare: np.ndarray
    crossings: np.ndarray
    n_cross: np.ndarray
    final: np.ndarray
    tangent: np.ndarray
    status: np.ndarray
    delta_min: np.ndarray
    delta_max: np.ndarray
    branches: np.ndarray
    regions: np.ndarray
    lyap_sums: np.ndarray
    lyap_hist: np.ndarray
    dense: np.ndarray
    period: float
    u_range: np.ndarray | None = None
    counters: dict | None = None

    @property
    def statuses(self) -> list[Status]:
        """The status of every trajectory as a :class:`Status`."""
        return [Status.from_code(c) for c in self.status]

    @property
    def dimension(self) -> int:
        """d = 2n."""
        return int(self.final.shape[1]) - 2

    def rows(self, b: int) -> np.ndarray:
        """The recorded crossing rows of trajectory ``b`` (at most ``cap``)."""
        return self.crossings[b, : min(int(self.n_cross[b]), self.crossings.shape[1])]


@dataclass(frozen=True)
class _Contract:
    """Per compiled model: what turns a kernel's rows into the contract's (codes -> element,
    side, direction; region -> element-branch bits)."""

    element: np.ndarray      # (codes,) element index of every subset code
    side: np.ndarray         # (codes,) side column value
    direction: np.ndarray    # (codes,) direction column value
    region_bits: np.ndarray  # (R,) element-branch bits of every region


_CONTRACTS: dict[int, tuple] = {}


def _contract(cm) -> _Contract:
    hit = _CONTRACTS.get(id(cm))
    if hit is not None and hit[0] is cm:
        return hit[1]
    sm = cm.symbolic
    ec = np.asarray([ss.element_code for ss in sorted(sm.subsets, key=lambda ss: ss.code)], dtype=np.int64)
    off = ec % CODES_PER_ELEMENT
    rb = np.asarray([sum(branch_bit(e, BRANCH_LABELS.index(lab)) for e, lab in enumerate(r.branches))
                     for r in sm.regions], dtype=np.int64)
    c = _Contract(ec // CODES_PER_ELEMENT, np.asarray(OFFSET_SIDE_INDEX, dtype=float)[off],
                  np.asarray(OFFSET_DIRECTION_INDEX, dtype=float)[off], rb)
    _CONTRACTS[id(cm)] = (cm, c)
    return c


def _contract_rows(con: _Contract, raw: np.ndarray, code_col: int, x_from: int, d: int) -> np.ndarray:
    """Crossing rows (B, cap, 5 + d) of the contract from a kernel's (time in column 0, the code
    in ``code_col``, the state from ``x_from``)."""
    B, cap = raw.shape[:2]
    out = np.empty((B, cap, COL_X + d))
    if not cap:
        return out
    codes = raw[:, :, code_col].astype(np.int64)
    out[:, :, COL_T] = raw[:, :, 0]
    out[:, :, COL_ELEMENT] = con.element[codes]
    out[:, :, COL_SIDE] = con.side[codes]
    out[:, :, COL_DIRECTION] = con.direction[codes]
    out[:, :, COL_CODE] = raw[:, :, code_col]
    out[:, :, COL_X:] = raw[:, :, x_from:x_from + d]
    return out


def run_batch(
    params: GearParams | Sequence[GearParams],
    x0,
    *,
    n_transient: int = 0,
    n_record: int = 1,
    theta: float = 0.0,
    tangent: bool = False,
    qr: bool = False,
    cross_capacity: int = 0,
    stop_code: int = -1,
    stop_count: int = 1,
    start_time=None,
    tables: PropagatorTables | None = None,
    dense_output: bool = False,
    counters: bool = False,
) -> BatchResult:
    """Integrate a batch of trajectories for ``n_transient + n_record`` forcing periods.

    Parameters
    ----------
    params : one GearParams, or a sequence (one per trajectory) sharing xi, k1, omega.
    x0 : (2,) or (B, 2) initial states (u, u') at time ``theta / omega`` (or ``start_time``).
    n_transient, n_record : periods discarded, then recorded.
    theta : phase of the stroboscopic section, omega t = theta (mod 2 pi).
    tangent : carry the 2x2 tangent map from the start of recording (monodromy).
    qr : re-orthonormalise the tangent every period and accumulate Lyapunov sums.
    cross_capacity : how many crossings to store per trajectory (0: none).
    stop_code, stop_count : stop after the ``stop_count``-th crossing of that subset code.
    start_time : optional (B,) start times (any real); default the section time.  Periods are
        then counted as multiples of T from each trajectory's own start.
    tables : propagator tables to use (default: built for ``params`` and ``theta``).
    dense_output : also return the state at every recorded step end.
    counters : count the kernel's work (``BatchResult.counters``); this runs the kernel's counting
        specialisation (compiled on first use); without it the counting is compiled out.

    Returns
    -------
    BatchResult
    """
    n_transient = _check_count(n_transient, "n_transient", 0)
    n_record = _check_count(n_record, "n_record", 0)
    plist = [params] if isinstance(params, (GearParams, Model)) else list(params)
    if not plist:
        raise InputError("params is empty; give at least one GearParams or Model")
    base = as_model(plist[0])
    cm = compiled(base)
    W, bnd, L, gaps = _forcing_arrays(cm, base, plist)
    d = 2 * base.structure.n
    x = _check_state(x0, dim=d, coords=base.structure.coordinates)
    B = max(len(plist), x.shape[0] if x.ndim == 2 else 1)
    if len(plist) == 1:
        plist = plist * B
        # copies, writable like _forcing_arrays' stacks: a read-only view (broadcast_to with
        # B = 1) would make numba compile or load a second specialisation of the kernel
        W, bnd, L, gaps = (np.broadcast_to(a, (B, *a.shape[1:])).copy() for a in (W, bnd, L, gaps))
    if x.ndim == 1:
        x = np.repeat(x[None, :], B, axis=0)
    if x.shape[0] != B or len(plist) != B:
        raise InputError(f"{len(plist)} parameter sets but {x.shape[0]} initial states")
    t_off = float(theta) / base.omega
    tab = tables if tables is not None else build_tables(base, t_off=t_off)
    M = tab.steps
    if start_time is None:
        g0 = np.zeros(B, dtype=np.int64)
        s0 = np.zeros(B)
    else:
        st = np.broadcast_to(np.asarray(start_time, dtype=float), (B,))
        rel = (st - tab.t_off) / tab.h
        g0 = np.floor(rel).astype(np.int64)
        s0 = (st - tab.t_off) - g0 * tab.h
        s0 = np.clip(s0, 0.0, tab.h)
    n_steps = (n_transient + n_record) * M
    rec_from = g0 + int(n_transient * M)
    cnt = np.zeros(_k.N_COUNTERS, dtype=np.int64) if counters else None
    if d > 2:
        return _run_batch_nd(cm, base, L, gaps, tab, x, W, g0, s0, n_steps, rec_from, n_record,
                             tangent, qr, cross_capacity, stop_code, stop_count, dense_output, cnt)
    JV, J0 = cm.jump_tables(base)
    strobe = np.zeros((B, n_record, 2))
    cross = np.zeros((B, int(cross_capacity), 4))
    hist = np.zeros((B, n_record if qr else 0, 2))
    dense = np.zeros((B, n_record * M if dense_output else 0, 3))
    out_state = np.zeros((B, 4))
    out_tan = np.zeros((B, 2, 2))
    info = np.zeros((B, 10))
    _k.integrate_batch(
        tab.phi_t, tab.resp_t, W, JV, J0, bnd, _tie_regions(cm), tab.h, base.omega, tab.t_off, x, g0, s0, n_steps,
        rec_from, tangent, qr, stop_code, stop_count, BLOWUP, strobe, cross, hist, dense,
        out_state, out_tan, info, cnt,
    )
    con = _contract(cm)
    L = L[:, :, 0]                                             # (B, E): delta_e = l_e u
    umin, umax = info[:, 3:4], info[:, 4:5]
    regions = info[:, 5].astype(np.int64)
    rb = con.region_bits
    branches = np.zeros(B, dtype=np.int64)
    for r in range(rb.shape[0]):
        branches |= ((regions >> r) & 1) * rb[r]
    return BatchResult(
        poincare=strobe,
        crossings=_contract_rows(con, cross, 3, 1, 2),
        n_cross=info[:, 2].astype(np.int64),
        final=out_state,
        tangent=out_tan,
        status=info[:, 0].astype(np.int64),
        delta_min=np.where(L >= 0, L * umin, L * umax),
        delta_max=np.where(L >= 0, L * umax, L * umin),
        branches=branches,
        regions=regions,
        lyap_sums=info[:, 6:8].copy(),
        lyap_hist=hist,
        dense=dense[:, : int(info[:, 9].max()) if B else 0],
        period=tab.period,
        u_range=info[:, 3:5].copy(),
        counters=_counter_dict(cnt),
    )


def _counter_dict(cnt) -> dict | None:
    """The kernel's counter array as {name: int} (None when not counted)."""
    if cnt is None:
        return None
    return {name: int(v) for name, v in zip(_k.COUNTER_NAMES, cnt)}


def _run_batch_nd(cm, base, L, gaps, tab, x, W, g0, s0, n_steps, rec_from, n_record, tangent, qr,
                  cross_capacity, stop_code, stop_count, dense_output, cnt=None) -> BatchResult:
    """run_batch for n > 1 coordinates (:mod:`gearsym.numeric.engine.kernel_nd`).

    The kernel writes crossing rows (t, code, x*) with codes 4 e + offset, element-branch bits,
    region bits and every element's deflection extremes; they become the :class:`BatchResult`
    of every n here (the one-coordinate kernel's (t, u, v, code) rows, region bits and u
    extremes become it in :func:`run_batch`).
    """
    from . import kernel_nd as _kn

    announce_numba(_kn.__file__)

    B = x.shape[0]
    d = x.shape[1]
    E = len(base.structure.element_names)
    A, _ = cm.tables(base)
    M = tab.steps
    strobe = np.zeros((B, n_record, d))
    cross = np.zeros((B, int(cross_capacity), 2 + d))
    hist = np.zeros((B, n_record if qr else 0, d))
    dense = np.zeros((B, n_record * M if dense_output else 0, 1 + d))
    out_state = np.zeros((B, d + 2))
    out_tan = np.zeros((B, d, d))
    info = np.zeros((B, 7 + d))
    dext = np.zeros((B, E, 2))
    ws = _kn.workspace(tab, E, W.shape[2])
    _kn.integrate_batch_nd(
        tab.phi_t, ws.phiH, tab.resp_t, np.ascontiguousarray(A), W, L, gaps, tab.h, base.omega,
        tab.t_off, np.ascontiguousarray(x), g0, s0, n_steps, rec_from, tangent, qr, stop_code,
        stop_count, BLOWUP, strobe, cross, hist, dense, out_state, out_tan, info, dext, *ws.arrays, cnt,
    )
    return BatchResult(
        poincare=strobe,
        crossings=_contract_rows(_contract(cm), cross, 1, 2, d),
        n_cross=info[:, 2].astype(np.int64),
        final=out_state,
        tangent=out_tan,
        status=info[:, 0].astype(np.int64),
        delta_min=dext[:, :, 0].copy(),
        delta_max=dext[:, :, 1].copy(),
        branches=info[:, 5].astype(np.int64),
        regions=info[:, 6].astype(np.int64),
        lyap_sums=info[:, 7:].copy(),
        lyap_hist=hist,
        dense=dense[:, : int(info[:, 4].max()) if B else 0],
        period=tab.period,
        counters=_counter_dict(cnt),
    )


def _forcing_arrays(cm, base: Model, plist) -> tuple[np.ndarray, ...]:
    """W (B, R, Q, 2n), the boundary values bnd (B, R-1), the element directions L (B, E, n) and
    gaps (B, E, 2) of a batch, one row per parameter set.

    Every parameter set must be of ``base``'s model with its table parameters (those A reads, and
    omega), else an InputError.  The generated code runs once per distinct parameter object (a
    batch that repeats one, as shooting and the no-impact rows do, evaluates it once); the rows
    are the same numbers as ``cm.tables(p)[1]``, ``cm.bounds(p)`` and ``cm.geometry(p)``.
    """
    table_values = operator.itemgetter(*cm.table_parameters)
    key = table_values(base.values)
    seen: dict[int, tuple[np.ndarray, ...]] = {}
    E = len(base.structure.element_names)
    geo_raw = cm.geometry_values(*base.values)  # nested lists: most batches share one geometry
    geo = (np.asarray(geo_raw[0], dtype=float).reshape(E, -1), np.asarray(geo_raw[1], dtype=float).reshape(-1, 2))
    rows: list[tuple[np.ndarray, ...]] = []
    for p in plist:
        hit = seen.get(id(p))  # the objects live through the call: their ids are theirs
        if hit is None:
            s, v = model_values(p)
            if (s is not base.structure and s != base.structure) or table_values(v) != key:
                names = ", ".join(base.parameters[i] for i in cm.table_parameters)
                raise InputError(f"run_batch needs one model and one ({names}) per batch; split the batch")
            raw = cm.geometry_values(*v)
            if raw != geo_raw:
                geo_raw, geo = raw, (np.asarray(raw[0], dtype=float).reshape(E, -1),
                                     np.asarray(raw[1], dtype=float).reshape(-1, 2))
            hit = (np.asarray(cm.coefficients(*v)[1], dtype=float),
                   np.asarray(cm.boundary_values(*v), dtype=float).reshape(-1), *geo)
            seen[id(p)] = hit
        rows.append(hit)
    return tuple(np.ascontiguousarray(np.stack(col)) for col in zip(*rows))


def _tie_regions(cm) -> np.ndarray:
    """Per boundary, the region taken when a state sits on it with u' = u'' = 0: the side on
    which the boundary's element is inside its gap (for the gear pair D2 on both)."""
    sm = cm.symbolic
    out = []
    for b, bd in enumerate(sm.boundaries):
        up = sm.regions[b]
        out.append(b if up.branches[bd.element] == "0" else b + 1)
    return np.asarray(out, dtype=np.int64)


def motion_class(visited: int) -> str:
    """Motion class of one element from the bit mask of its visited branches (bit 0 ``+``
    drive-side contact, bit 1 gap, bit 2 ``-`` back side; for the paper's gear pair the regions
    D1, D2, D3).

    ``no-impact`` (only ``+``: for the paper u >= 1 always, teeth always in mesh),
    ``single-sided`` (``+`` and gap), ``double-sided`` (``+`` and ``-``: for the paper reaches
    u <= -1), ``no-contact`` (only the gap), ``back-side`` (``-`` without ``+``).  A model's
    motion is :func:`motion_of`.

    >>> motion_class(0b011)
    'single-sided'
    """
    d1, d2, d3 = bool(visited & 1), bool(visited & 2), bool(visited & 4)
    if d1 and d3:
        return "double-sided"
    if d1 and d2:
        return "single-sided"
    if d1:
        return "no-impact"
    if d3:
        return "back-side"
    if d2:
        return "no-contact"
    return "none"


def element_motions(bits: int, names: Sequence[str]) -> dict[str, str]:
    """Motion class of every clearance element from the element-branch bits of an n-D run.

    Bit ``3 e + b`` is set when element e was in branch b (0 ``+`` drive-side contact, 1 in the
    gap, 2 ``-`` back side); each element's three bits are classified like the paper's regions
    D1, D2, D3 by :func:`motion_class` (``no-impact``: always in ``+`` contact, ``single-sided``,
    ``double-sided``: both sides of the clearance touched, ``no-contact``: never leaves the gap,
    ``back-side``).

    >>> element_motions(0b010_011, ["mesh", "bearing"])
    {'mesh': 'single-sided', 'bearing': 'no-contact'}
    """
    return {name: motion_class((int(bits) >> (BRANCH_BITS * e)) & 7) for e, name in enumerate(names)}


@dataclass(frozen=True)
class ModelLabels:
    """How the outputs name the crossings and motions of one model (from its own tables).

    ``elements`` the element names; ``subsets`` the boundary subset name of every engine code
    (the ``code`` column of a crossing row; one coordinate: the region-interval names ``dD_ij``
    of the 2 b / 2 b + 1 codes; n > 1 the element names ``dB<e><side><from><to>`` of the
    4 e + offset codes); ``element_codes`` the element code 4 e + offset of every engine code
    (:mod:`gearsym.labels`); ``mappings`` (departure, arrival) -> basic mapping name.
    """

    elements: tuple[str, ...]
    subsets: tuple[str, ...]
    element_codes: tuple[int, ...]
    mappings: dict
    one_coordinate: bool

    @property
    def paper_form(self) -> bool:
        """One coordinate and one element: the paper's form, whose outputs keep their schema
        (no per-element keys)."""
        return self.one_coordinate and len(self.elements) == 1

    @property
    def boundaries(self) -> tuple[tuple[str, str], ...]:
        """(element, side) of every boundary of a one-coordinate model, from the top (boundary
        b between D_{b+1} and D_{b+2}; for the paper (mesh, drive) at u = 1, (mesh, back) at
        u = -1)."""
        return tuple((self.elements[code_element(self.element_codes[2 * b])], code_side(self.element_codes[2 * b]))
                     for b in range(len(self.subsets) // 2)) if self.one_coordinate else ()

    def boundary_index(self, which) -> int:
        """The boundary b named by ``which``: ``"mesh:drive"`` / ``"mesh drive"`` (element and
        side), or the paper's ``+1`` (top) / ``-1`` (bottom); an InputError naming the allowed
        ones otherwise."""
        names = [f"{e}:{s}" for e, s in self.boundaries]
        if isinstance(which, (int, np.integer)) and not isinstance(which, bool) and which in (1, -1):
            return 0 if which == 1 else len(names) - 1
        key = str(which).strip().replace(" ", ":")
        if key in ("1", "+1", "-1"):
            return 0 if key != "-1" else len(names) - 1
        if key in names:
            return names.index(key)
        raise InputError(f"boundary {which!r} is not one of the model's: {', '.join(names)} "
                         "(element:side), or +1 / -1 (the top / bottom one)")

    def crossings(self, rows) -> list[dict]:
        """``{"t", "element", "side", "direction", "subset"}`` of every crossing row of the
        engine contract (:mod:`gearsym.labels` columns)."""
        return [{"t": float(r[COL_T]), "element": self.elements[int(r[COL_ELEMENT])], "side": row_side(r),
                 "direction": row_direction(r), "subset": self.subsets[int(r[COL_CODE])]}
                for r in np.asarray(rows, dtype=float)]

    def element_of(self, subset: str) -> int:
        """The index of the element whose boundary the subset named ``subset`` crosses (from the
        tables of names: no SymPy)."""
        return code_element(self.element_codes[self.subsets.index(subset)])

    def crossing(self, code: int) -> dict:
        """``{"element", "side", "direction", "subset"}`` of one engine crossing code."""
        ec = self.element_codes[int(code)]
        return {"element": self.elements[code_element(ec)], "side": code_side(ec),
                "direction": code_direction(ec), "subset": self.subsets[int(code)]}


@lru_cache(maxsize=64)
def model_labels(structure) -> ModelLabels:
    """The :class:`ModelLabels` of a model structure (cached; derived by
    :func:`gearsym.symbolic.regions.symbolic_model`).

    >>> from gearsym.model import paper_model
    >>> lab = model_labels(paper_model().structure)
    >>> lab.subsets, lab.crossing(2)["side"], lab.crossing(2)["direction"]
    (('dD12', 'dD21', 'dD23', 'dD32'), 'back', 'into contact')
    """
    sm = compile_model(structure).symbolic  # its tables of names (from the store: no SymPy)
    subs = sorted(sm.subsets, key=lambda ss: ss.code)
    names = tuple(structure.element_names)
    return ModelLabels(names, tuple(ss.name for ss in subs), tuple(ss.element_code for ss in subs),
                       {(m.departure, m.arrival): m.name for m in sm.mappings}, structure.n == 1)


def motion_of(model, branches: int) -> tuple[str, dict[str, str]]:
    """The motion class of a run from its element-branch bits (``BatchResult.branches``):
    (printed, per element).

    Every element is classified by the branches it was in (:func:`element_motions`).  The
    printed class of a one-coordinate model with one element is that element's class alone (for
    the paper's gear pair ``no-impact``, ``single-sided``, ``double-sided``, ...: eq. (9)'s
    regions are the mesh's branches); otherwise ``"mesh single-sided, stop no-contact"``.

    >>> from gearsym.model import paper_model
    >>> motion_of(paper_model(), 0b011)
    ('single-sided', {'mesh': 'single-sided'})
    """
    s = as_model(model).structure
    lab = model_labels(s)
    per = element_motions(branches, lab.elements)
    if s.n == 1 and len(per) == 1:
        return next(iter(per.values())), per
    return ", ".join(f"{k} {v}" for k, v in per.items()), per


def crossing_counts(records: Sequence[dict]) -> str:
    """How often each boundary was crossed, by element, side and direction, in the order of
    first crossing (``records`` from :meth:`ModelLabels.crossings`).

    >>> crossing_counts([{"element": "mesh", "side": "drive", "direction": "into contact",
    ...                   "subset": "dD32"}] * 2)
    'mesh drive into contact (dD32): 2'
    """
    seen: dict[tuple, int] = {}
    for c in records:
        key = (c["element"], c["side"], c["direction"], c["subset"])
        seen[key] = seen.get(key, 0) + 1
    return ", ".join(f"{e} {s} {d} ({n}): {k}" for (e, s, d, n), k in seen.items()) or "none"


def crossing_sequence(codes: Sequence[int], structure) -> str:
    """The boundary subsets crossed by a motion, in time order (names of
    :func:`gearsym.symbolic.regions.symbolic_model`, e.g. ``dB1p0`` for element 1 leaving its
    ``+`` contact in an n-D model, ``dD23`` in a one-coordinate one), separated by spaces."""
    names = model_labels(structure).subsets
    return " ".join(names[int(c)] for c in codes)


def cycle_name(codes: Sequence[int], structure) -> str:
    """The name of the crossings of a motion (the ``code`` column, in time order): for a
    one-coordinate model its chain of basic mappings (:func:`mapping_structure`), for n > 1 the
    sequence of boundary subsets (:func:`crossing_sequence`)."""
    return (mapping_structure if structure.n == 1 else crossing_sequence)(codes, structure)


def mapping_structure(codes: Sequence[int], structure=None) -> str:
    """Name a closed sequence of crossings with the basic mappings of a one-coordinate model.

    ``codes`` are the subset codes crossed during one period of a periodic motion, in time
    order.  Consecutive crossings (cyclically) are joined by the basic mapping P_i whose
    departure and arrival subsets they are; the cycle is rotated to start at the first
    crossing of the lowest upward code (dD21 when the motion crosses it: the paper's choice of
    initial state, Section 4.2) and written right to left, as a composition.  ``structure``: the
    model's (default the paper's tables, eq. (12)).

    >>> mapping_structure([1, 0])          # dD21 -> dD12 -> dD21
    'P5·P1'
    >>> mapping_structure([1, 0, 2, 3])    # the double-sided impact orbit of eq. (41)
    'P4·P3·P2·P1'
    """
    codes = [int(c) for c in codes]
    if not codes:
        return ""
    if structure is None:
        subsets, by_ends = SUBSET_NAMES, {k: m.name for k, m in MAPPING_BY_ENDS.items()}
    else:
        lab = model_labels(structure)
        subsets, by_ends = lab.subsets, lab.mappings
    up = [c for c in codes if c % 2 == 1]
    if up:
        i = codes.index(min(up))
        codes = codes[i:] + codes[:i]
    names = []
    n = len(codes)
    for i in range(n):
        dep, arr = subsets[codes[i]], subsets[codes[(i + 1) % n]]
        m = by_ends.get((dep, arr))
        names.append(m if m else f"?({dep}->{arr})")
    return "·".join(reversed(names))


@dataclass(frozen=True)
class Trajectory:
    """One integrated trajectory (see :func:`simulate`).

    Attributes
    ----------
    params : the GearParams used.
    poincare : (k, d) stroboscopic points x at omega t = theta + 2 pi k after the transient.
    crossings : (m, 5 + d) crossing rows (t, element, side, direction, code, x) of the engine
        contract (:mod:`gearsym.labels` ``COL_*``); ``subsets`` names them.
    samples : (s, 1 + d) rows (t, x) of dense output over the recorded part, crossings included.
    u_min, u_max : extremes of the first element's deflection over the recorded part (for the
        paper's gear pair delta = u; exact, from the in-step polynomials).
    motion : motion class (:func:`motion_of`): for the paper's gear pair ``single-sided`` etc.,
        for a model of several elements ``"mesh single-sided, stop no-contact"``.
    mapping : mapping structure of one period of the motion (:func:`mapping_structure`) over the
        detected period; "aperiodic" when the Poincaré points do not repeat.
    period : detected period of the Poincaré points (:func:`detect_period`), 0 if none or if the
        points have not settled there (status ``not-settled``, see ``message``).
    period_mappings : the mapping structure of every recorded period, in order.
    status : "ok", "diverged" or "chattering" (:class:`gearsym.status.Status` labels).
    final_state, final_time : where the integration ended.
    element_classes : the motion class of every clearance element.
    message : why the status is not "ok" when that is not a fault (``not-settled``: the points
        repeat but are still converging, :func:`gearsym.numeric.engine.periods.settling`).
    """

    params: GearParams | Model
    theta: float
    poincare: np.ndarray
    crossings: np.ndarray
    samples: np.ndarray
    u_min: float
    u_max: float
    motion: str
    mapping: str
    period: int
    period_mappings: tuple[str, ...]
    status: str
    final_state: np.ndarray
    final_time: float
    monodromy: np.ndarray | None = field(default=None)
    elements: dict[str, str] | None = field(default=None)
    deflection_range: dict[str, tuple[float, float]] | None = field(default=None)
    element_classes: dict[str, str] | None = field(default=None)
    message: str = ""

    @property
    def dimension(self) -> int:
        """d = 2n, the state dimension."""
        return int(self.poincare.shape[1]) if self.poincare.ndim == 2 else 2

    @property
    def subsets(self) -> list[str]:
        """Names of the recorded crossings (for the paper's model dD12, dD21, dD23, dD32)."""
        return crossing_sequence(self.codes, as_model(self.params).structure).split()

    @property
    def codes(self) -> np.ndarray:
        """The engine codes of the recorded crossings (one coordinate: interval codes 2 b,
        2 b + 1; n > 1: element codes 4 e + offset)."""
        return self.crossings[:, COL_CODE].astype(np.int64)

    @property
    def crossing_labels(self) -> list[dict]:
        """Every recorded crossing's element, side (``drive``/``back``), direction (``into
        contact``/``out of contact``) and subset name."""
        lab = model_labels(as_model(self.params).structure)
        return [lab.crossing(c) for c in self.codes]

    @property
    def element_codes(self) -> np.ndarray:
        """The element codes 4 e + offset (:mod:`gearsym.labels`) of the recorded crossings."""
        lab = model_labels(as_model(self.params).structure)
        return np.asarray([lab.element_codes[c] for c in self.codes], dtype=np.int64)

    def to_dict(self, max_points: int = 1000) -> dict:
        """A JSON-ready dict (the ``gearsym simulate --json`` schema).

        For an n-coordinate model the Poincaré points are full states in the order ``state``
        (q_1 .. q_n, q_1' .. q_n'), ``motion`` is the class of every clearance element and
        ``deflection_range`` the extremes of every element's deflection; a crossing carries
        its element, subset name and state.
        """
        if self.elements is not None:
            m = as_model(self.params)
            names = list(m.structure.element_names)
            sub = self.subsets
            return {
                "state": state_names(m.structure.coordinates)[1:-1].split(", "),
                "poincare": self.poincare[-max_points:].tolist(),
                "motion": dict(self.elements),
                "deflection_range": {k: [float(a), float(b)] for k, (a, b) in self.deflection_range.items()},
                "mapping": self.mapping,
                "period": self.period,
                "n_crossings": int(self.crossings.shape[0]),
                "crossings": [
                    {"t": float(c[COL_T]), "element": names[int(c[COL_ELEMENT])], "side": row_side(c),
                     "direction": row_direction(c), "subset": sub[i], "x": [float(v) for v in c[COL_X:]]}
                    for i, c in enumerate(self.crossings) if i >= self.crossings.shape[0] - max_points
                ],
                "status": self.status,
                **({"message": self.message} if self.message else {}),
                "params": dict(zip(m.parameters, m.values)),
            }
        m = as_model(self.params)
        lab = model_labels(m.structure)
        several = len(lab.elements) > 1
        crossings = []
        for c in self.crossings[-max_points:]:
            row = {"t": float(c[COL_T]), "u": float(c[COL_X]), "v": float(c[COL_X + 1])}
            info = lab.crossing(int(c[COL_CODE]))
            if several:  # the paper's form (one element) keeps its schema
                row.update(element=info["element"], side=info["side"], direction=info["direction"])
            row["subset"] = info["subset"]
            crossings.append(row)
        out = {
            "poincare": self.poincare[-max_points:].tolist(),
            "u_min": float(self.u_min),
            "u_max": float(self.u_max),
            "motion": self.motion,
            "mapping": self.mapping,
            "period": self.period,
            "crossings": crossings,
            "status": self.status,
            **({"message": self.message} if self.message else {}),
            "params": self.params.as_dict(),
        }
        if several:
            out["element_motion"] = dict(self.element_classes or {})
        return out


def _settled_period(poincare: np.ndarray, p_det: int, st: Status) -> tuple[int, str, str]:
    """(period, status, note) of a run's Poincaré points: the detected period only when the points
    also stay there (:func:`gearsym.numeric.engine.periods.settling`), else 0 with status
    ``not-settled`` and a hint; points with no period that are still contracting
    (:func:`gearsym.numeric.engine.periods.contracting`) are ``not-settled`` too, not aperiodic.
    The sweeps keep the bare detector."""
    if not st.is_ok:
        return p_det, st.label, ""
    if not p_det:
        c = contracting(poincare)
        if not c["contracting"]:
            return 0, st.label, ""
        note = (f"the Poincaré points do not repeat, but their {c['lag']}-period steps still shrink "
                f"by {c['rho']:.3f} per period (the largest of the run's second half is "
                f"{c['ratio']:.2f} of the first half's, the last {c['distance']:.1e}): the motion is "
                "still converging onto an attractor it has not reached, so it is neither given a "
                "period nor called aperiodic; give a longer --transient, or find the orbit with "
                "'gearsym orbit'")
        return 0, Status.NOT_SETTLED.label, note
    s = settling(poincare, p_det)
    if s["settled"]:
        return p_det, st.label, ""
    note = (f"the Poincaré points repeat every {p_det} period(s) to {s['distance']:.1e} but still "
            f"contract by {s['rho']:.3f} per period (about {s['remaining']:.1e} still to travel), so "
            "they have not settled and no period is reported (the mapping shown is over those "
            f"{p_det}); give a longer --transient, or find the orbit with 'gearsym orbit'")
    return 0, Status.NOT_SETTLED.label, note


def _period_codes(crossings: np.ndarray, t_start: float, period: float, n: int) -> list[list[int]]:
    out: list[list[int]] = [[] for _ in range(n)]
    if n == 0:
        return out
    idx = np.floor((crossings[:, COL_T] - t_start) / period + 1e-12).astype(int)
    for k, c in zip(idx, crossings[:, COL_CODE]):
        if 0 <= k < n:
            out[k].append(int(c))
    return out


def simulate(
    params: GearParams,
    x0=(0.0, 0.0),
    *,
    transient: int = D.SIMULATE_TRANSIENT,
    periods: int = D.SIMULATE_PERIODS,
    theta: float = 0.0,
    samples_per_period: int = 0,
    tangent: bool = False,
) -> Trajectory:
    """Integrate one trajectory: ``transient`` periods discarded, ``periods`` recorded.

    The stroboscopic Poincaré points are the states at t = (theta + 2 pi k) / omega.  With
    ``samples_per_period > 0`` the recorded part is also sampled densely (for phase diagrams).

    >>> tr = simulate(GearParams(f_av=0.25), (1.5, 0.0), transient=100, periods=5)
    >>> tr.motion, tr.mapping
    ('no-impact', '')
    """
    check_params(params)
    transient = _check_count(transient, "transient", 0)
    periods = _check_count(periods, "periods", 1)
    samples_per_period = _check_count(samples_per_period, "samples_per_period", 0)
    model = as_model(params)
    n = model.structure.n
    x0 = rest_default(x0, model.structure)
    x = _check_state(x0, dim=2 * n, coords=model.structure.coordinates)
    if x.ndim != 1:
        raise InputError(f"simulate takes one initial state {state_names(model.structure.coordinates)}")
    cap = 64 * periods + 64
    tab = None
    if samples_per_period:
        from .propagator import steps_per_period

        steps = max(int(samples_per_period), steps_per_period(params))
        tab = build_tables(params, t_off=theta / params.omega, steps=steps)
    while True:
        res = run_batch(params, x, n_transient=transient, n_record=periods, theta=theta,
                        tangent=tangent, cross_capacity=cap, tables=tab,
                        dense_output=bool(samples_per_period))
        if int(res.status[0]) != Status.CROSS_OVERFLOW:
            break
        cap *= 4  # more crossings than room for them: the mapping needs every one
    T = res.period
    t_start = theta / params.omega + transient * T
    cr = res.rows(0).copy()
    d = x.shape[0]
    s = model.structure
    nd = n > 1  # n > 1: the per-element schema of to_dict
    st = Status.from_code(res.status[0])
    status = st.label
    poincare = res.poincare[0]
    n_ok = periods
    if not st.is_ok:
        n_ok = max(0, int(np.floor((res.final[0, d] - t_start) / T)))
        poincare = poincare[:n_ok]
    per = _period_codes(cr, t_start, T, n_ok)
    p_det = detect_period(poincare)
    if p_det:
        mapping = cycle_name([c for codes in per[-p_det:] for c in codes], s)
    else:
        mapping = "aperiodic" if n_ok and st.is_ok else ""
    p_det, status, note = _settled_period(poincare, p_det, st)
    if not p_det and status == Status.NOT_SETTLED.label:
        mapping = ""
    motion, per_element = motion_of(model, int(res.branches[0]))
    samples = np.zeros((0, 1 + d))
    if samples_per_period:
        samples = res.dense[0]
        if transient == 0:
            samples = np.concatenate([[[t_start, *x]], samples])
        if cr.size:
            samples = np.concatenate([samples, cr[:, [COL_T, *range(COL_X, COL_X + d)]]])
            samples = samples[np.argsort(samples[:, 0], kind="stable")]
    names = list(s.element_names)
    return Trajectory(
        params=params,
        theta=float(theta),
        poincare=poincare,
        crossings=cr,
        samples=samples,
        u_min=float(res.delta_min[0, 0]),
        u_max=float(res.delta_max[0, 0]),
        motion=motion,
        mapping=mapping,
        period=p_det,
        period_mappings=tuple(cycle_name(c, s) for c in per),
        status=status,
        final_state=res.final[0, :d].copy(),
        final_time=float(res.final[0, d]),
        monodromy=res.tangent[0].copy() if tangent else None,
        elements=dict(per_element) if nd else None,
        deflection_range={k: (float(res.delta_min[0, e]), float(res.delta_max[0, e]))
                          for e, k in enumerate(names)} if nd else None,
        element_classes=per_element,
        message=note,
    )


def trajectory_samples(tr: "Trajectory", x0, *, transient: int, samples_per_period: int = 200
                       ) -> np.ndarray:
    """Dense samples (t, x) of the recorded part of a :func:`simulate` run made without them.

    Every recorded period k is integrated again with ``samples_per_period`` sub-steps from the
    trajectory's own state at its start (the state after the transient for k = 0, else the
    Poincaré point k - 1), with its crossings and start point added, in time order.  The samples
    therefore follow the printed trajectory even on a chaotic one, where a whole run with finer
    sub-steps drifts away from it (by rounding differences times the sensitivity: on the
    bearing model's chaotic transient from rest 1e-13 becomes O(1) within 50 periods).

    ``x0`` and ``transient`` are those of the ``simulate`` call that made ``tr``.

    >>> tr = simulate(GearParams(f_av=0.08), (0.0, 0.0), transient=10, periods=2)
    >>> s = trajectory_samples(tr, (0.0, 0.0), transient=10, samples_per_period=50)
    >>> s.shape[1], bool(abs(s[-1, 1] - tr.poincare[-1, 0]) < 1e-12)
    (3, True)
    """
    from .propagator import build_tables, steps_per_period

    params, theta = tr.params, tr.theta
    model = as_model(params)
    d = 2 * model.structure.n
    T = model.period
    t_start = theta / model.omega + transient * T
    if transient:
        x_start = run_batch(params, x0, n_transient=transient, n_record=0, theta=theta).final[0, :d]
    else:
        x_start = np.asarray(x0, dtype=float).reshape(d)
    k = len(tr.poincare)
    if k == 0:
        return np.zeros((0, 1 + d))
    starts = np.vstack([x_start[None, :], tr.poincare[:-1]])
    times = t_start + T * np.arange(k)
    steps = max(int(samples_per_period), steps_per_period(params))
    tab = build_tables(params, t_off=theta / model.omega, steps=steps)
    res = run_batch(params, starts, n_transient=0, n_record=1, theta=theta, start_time=times,
                    tables=tab, dense_output=True, cross_capacity=64)
    cols = [COL_T, *range(COL_X, COL_X + d)]
    parts = [np.column_stack([times, starts])]
    for b in range(k):
        dense = res.dense[b]
        parts.append(dense[dense[:, 0] > times[b]])
        parts.append(res.rows(b)[:, cols])
    out = np.concatenate(parts)
    return out[np.argsort(out[:, 0], kind="stable")]
