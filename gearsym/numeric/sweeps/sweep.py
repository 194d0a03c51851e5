"""Parameter sweeps: bifurcation diagrams, hysteresis branches and 2-D maps, over an executor.

A sweep integrates eq. (7)-(8) once per parameter value and keeps the stroboscopic Poincaré
points ``x(t0 + (transient + k) T)``, ``k = 1..record`` (``t0 = theta / omega``; the convention of
:func:`gearsym.numeric.engine.flow.run_batch` and :func:`~gearsym.numeric.engine.flow.simulate`), the period
of the recorded set, the motion class and optionally both Lyapunov exponents.

Why it is fast: the propagator tables depend on (xi, k1, omega) only (see
:mod:`gearsym.numeric.engine.propagator`), so all values of a load sweep (f_av, f_e or phi) share one
table and go through the compiled kernel as ONE :func:`~gearsym.numeric.engine.flow.run_batch` call per
chunk.  A sweep of xi, k1 or omega groups the values of a chunk by their table.

Why it is reproducible: the values are cut into chunks fixed by value index (``chunk_size``),
never by worker count, and every trajectory of a batch is integrated independently, so the
result is bit-for-bit the same on the serial executor, a process pool of any size or a Dask
cluster (:mod:`gearsym.numeric.sweeps.executors`).

Why no work is lost: with ``checkpoint_dir`` every finished chunk is written there atomically
(temporary file + ``os.replace``) together with a hash of the sweep's definition; with
``resume=True`` chunks whose hash matches are loaded and only the missing ones computed.  The
final arrays equal those of an uninterrupted run exactly.  Chunks also carry a fingerprint of the
engine source they were computed with; a chunk from different engine code (a stale worker, an
edit before ``--resume``) is refused rather than silently mixed in.  Every chunk and result file
carries a sha256 checksum of its arrays; a damaged chunk is reported and recomputed, never loaded
(the file formats live in :mod:`gearsym.numeric.sweeps.storage`).  With a checkpoint folder finished
chunks are kept on disk, not in memory, so a long sweep's memory is about the size of its result.

Modes (``sweep=``):

* ``"independent"`` -- every value starts from ``x0``.
* ``"up"`` / ``"down"`` -- hysteresis continuation: values in increasing (decreasing) order, each
  started from the final state of the previous value (after a value whose integration failed,
  the next starts from ``x0`` again).  Sequential by nature; a checkpoint chunk stores the state
  the next chunk starts from, so a resumed branch continues exactly.
* ``"both"`` -- the up branch followed by the down branch (they run concurrently), so jumps
  between coexisting attractors show as two different branches over the same values.

This module runs the sweeps (validation, chunking, scheduling, checkpoints); their results
(:class:`Sweep`, :class:`Map2D`, their summaries and files) are
:mod:`gearsym.numeric.sweeps.results`, imported here under the same names.
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import json
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from ...codegen import compiled
from ...errors import InputError, NumericalFault, Stopped
from ...model.convert import as_model, check_parameter, check_params
from ...model.spec import Model
from ...params import GearParams
from ... import defaults as D
from ...status import Status
from ..engine.flow import _check_count, _check_state, rest_default, run_batch, state_names
from ..engine.periods import detect_period, detect_periods
from ..maps.lyapunov import exponents_from_sums
from .executors import SerialExecutor
from .results import Map2D, Sweep, _motions, _state_meta, _status_names, _str_array, state_index  # noqa: F401
from .storage import CHUNK_FORMAT, Checkpoint, StoredChunk, chunk_arrays, stop_requested

__all__ = [
    "Sweep",
    "Map2D",
    "bifurcation_sweep",
    "map2d",
    "detect_period",
    "detect_periods",
    "SWEEP_MODES",
    "DEFAULT_CHUNK_SIZE",
]

SWEEP_MODES = ("independent", "up", "down", "both")
#: Parameters that change the propagator tables (a batch must share them).
TABLE_PARAMS = ("xi", "k1", "omega")
#: Values per chunk (the unit of scheduling and of checkpointing).
DEFAULT_CHUNK_SIZE = 50
#: Cells per chunk of a 2-D map.
DEFAULT_MAP_CHUNK = 200
#: A 2-D map detects the period on at most this many of the last recorded points.
MAP_PERIOD_WINDOW = 128
#: Rows per block when the period is detected on the assembled points (bounds the temporaries).
_PERIOD_BLOCK = 4096


# --------------------------------------------------------------------------- small helpers


def _compute_fingerprint() -> str:
    """sha256 of the engine's source as loaded in this process (kernels, tables, flow, codegen).

    Chunks carry it and the driver checks it, so a worker running different engine code (a
    stale install on a cluster node, a source edit between a crash and --resume) cannot mix
    results that would differ at roundoff and then, on chaotic attractors, everywhere.
    """
    from ... import codegen
    from ..engine import flow, kernel, kernel_nd, propagator, taylor

    h = hashlib.sha256()
    for mod in (kernel, kernel_nd, propagator, taylor, flow, codegen):
        try:
            h.update(Path(mod.__file__).read_bytes())
        except OSError:  # pragma: no cover - no source available
            h.update(mod.__name__.encode())
    return h.hexdigest()[:16]


ENGINE_FINGERPRINT = _compute_fingerprint()


def _values_array(values: Any, name: str) -> np.ndarray:
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a sequence of numbers") from None
    if arr.ndim == 0:
        arr = arr[None]
    if arr.ndim != 1 or arr.size == 0:
        raise InputError(f"{name} must be a non-empty 1-D sequence of numbers")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} contains a non-finite number; give finite values")
    return np.ascontiguousarray(arr)


def _check_param(base: Any, param: Any, what: str = "param") -> str:
    return check_parameter(base, param, what)


def _check_values_valid(base: GearParams | Model, param: str, values: np.ndarray) -> None:
    """Every value must give a valid model (the bad end is named).

    The model's constraints are convex in each single parameter (omega > 0, xi >= 0, gaps >= 0,
    M positive definite, min_t k(t) > 0: a minimum of affine functions), so checking the smallest
    and the largest value checks them all.
    """
    for v in (values.min(), values.max()):
        base.with_(**{param: float(v)})


def _hash(obj: dict, arrays: Sequence[np.ndarray] = ()) -> str:
    h = hashlib.sha256(json.dumps(obj, sort_keys=True).encode())
    for a in arrays:
        h.update(np.ascontiguousarray(a, dtype=float).tobytes())
    return h.hexdigest()


def _progress(total: int, enabled: bool | None, desc: str):
    """A tqdm bar on stderr (enabled: True, False, or None = only when stderr is a TTY)."""
    from tqdm import tqdm

    on = sys.stderr.isatty() if enabled is None else bool(enabled)
    return tqdm(total=total, desc=desc, unit="value", file=sys.stderr, disable=not on,
                dynamic_ncols=True, leave=False)


def _max_inflight(executor: cf.Executor) -> int:
    if isinstance(executor, SerialExecutor):
        return 1
    n = getattr(executor, "_max_workers", None)
    return 2 * int(n) if n else 64


def _base(base: dict | Model) -> GearParams | Model:
    """The fixed parameters a chunk receives: the paper's as a dict, any other model as itself."""
    return base if isinstance(base, Model) else GearParams(**base)


def _base_spec(base: GearParams | Model) -> tuple[dict, dict | Model]:
    """(what the spec hash records, what the chunks receive) for the fixed parameters."""
    if isinstance(base, Model):
        return {"model": base.structure.fingerprint, **base.as_dict()}, base
    return base.as_dict(), base.as_dict()


# --------------------------------------------------------------------------- chunk workers
# Module-level functions (picklable by reference): what a worker process runs.


def _batch_arrays(plist: list[GearParams], x0: np.ndarray, transient: int, record: int,
                  lyapunov: bool, theta: float) -> dict[str, np.ndarray]:
    """One run_batch over trajectories sharing (xi, k1, omega); failed runs get NaN points."""
    res = run_batch(plist, x0, n_transient=transient, n_record=record, theta=theta,
                    tangent=lyapunov, qr=lyapunov)
    pts = res.poincare.copy()
    d = pts.shape[2]
    status = res.status.copy()
    ok = np.array([Status.from_code(s).state_valid for s in status])
    T = res.period
    t_rec = theta / plist[0].omega + transient * T
    for b in np.flatnonzero(~ok):
        n = int(np.floor((res.final[b, d] - t_rec) / T + 1e-9))
        pts[b, max(0, min(record, n)):] = np.nan
    if lyapunov:
        lyap = exponents_from_sums(res.lyap_sums, record, T)
        lyap[~ok] = np.nan
    else:
        lyap = np.zeros((len(plist), 0))
    final = res.final[:, :d].copy()
    return {"points": pts, "lyapunov": lyap, "status": status, "branches": res.branches.copy(),
            "final": final}


def _dim(base: GearParams | Model) -> int:
    """d = 2n, the state dimension of a model (2 for the paper's)."""
    return 2 * as_model(base).structure.n


def _chunk_out(n: int, record: int, lyapunov: bool, d: int) -> dict[str, np.ndarray]:
    """The zeroed arrays of a sweep chunk of ``n`` values (state dimension ``d``)."""
    return {"points": np.zeros((n, record, d)), "lyapunov": np.zeros((n, d if lyapunov else 0)),
            "status": np.zeros(n, np.int64), "branches": np.zeros(n, np.int64),
            "final": np.zeros((n, d))}


def _groups(plist: list[GearParams]) -> list[np.ndarray]:
    """Indices of ``plist`` grouped by the values the propagator tables depend on (for the paper
    (xi, k1, omega)), groups in order of first appearance."""
    keys: dict[tuple, list[int]] = {}
    for i, p in enumerate(plist):
        keys.setdefault(compiled(p).table_key(p), []).append(i)
    return [np.array(v, dtype=np.int64) for v in keys.values()]


def _chunk_independent(base: dict, param: str, values: np.ndarray, transient: int, record: int,
                       lyapunov: bool, x0: tuple, theta: float) -> dict[str, np.ndarray]:
    """Every value from x0, one run_batch per distinct (xi, k1, omega) in the chunk."""
    b = _base(base)
    plist = [b.with_(**{param: float(v)}) for v in values]
    out = _chunk_out(len(plist), record, lyapunov, _dim(b))
    x = np.asarray(x0, dtype=float)
    for idx in _groups(plist):
        part = _batch_arrays([plist[i] for i in idx], x, transient, record, lyapunov, theta)
        for k, a in part.items():
            out[k][idx] = a
    out["engine"] = np.array(ENGINE_FINGERPRINT)
    return out


def _chunk_sequential(base: dict, param: str, values: np.ndarray, transient: int, record: int,
                      lyapunov: bool, x_start: tuple, x0: tuple, theta: float) -> dict[str, np.ndarray]:
    """Values in the given order, each from the final state of the previous one."""
    b = _base(base)
    out = _chunk_out(len(values), record, lyapunov, _dim(b))
    x = np.asarray(x_start, dtype=float)
    for i, v in enumerate(values):
        part = _batch_arrays([b.with_(**{param: float(v)})], x, transient, record, lyapunov, theta)
        for k, a in part.items():
            out[k][i] = a[0]
        ok = Status.from_code(part["status"][0]).state_valid
        x = part["final"][0] if ok else np.asarray(x0, dtype=float)
    out["engine"] = np.array(ENGINE_FINGERPRINT)
    return out


def _chunk_cells(base: dict, param: str, param2: str, cells: np.ndarray, transient: int,
                 periods: int, x0: tuple, theta: float) -> dict[str, np.ndarray]:
    """2-D map cells (n, 2) = (value, value2): Lyapunov exponents, period, status, motion bits."""
    b = _base(base)
    plist = [b.with_(**{param: float(c[0]), param2: float(c[1])}) for c in cells]
    n = len(plist)
    lyap = np.zeros((n, _dim(b)))
    period = np.zeros(n, np.int64)
    status = np.zeros(n, np.int64)
    branches = np.zeros(n, np.int64)
    x = np.asarray(x0, dtype=float)
    for idx in _groups(plist):
        part = _batch_arrays([plist[i] for i in idx], x, transient, periods, True, theta)
        lyap[idx] = part["lyapunov"]
        status[idx] = part["status"]
        branches[idx] = part["branches"]
        window = part["points"][:, -MAP_PERIOD_WINDOW:]
        period[idx] = detect_periods(window)
    return {"lyapunov": lyap, "period": period, "status": status, "branches": branches,
            "engine": np.array(ENGINE_FINGERPRINT)}


# --------------------------------------------------------------------------- the driver


@dataclass
class _Chain:
    """A sequence of chunks computed one after another (length 1 for independent chunks)."""

    name: str
    chunks: list[tuple[int, int]]  # (start, stop) slices of the chain's value order
    make_args: Callable[[int, Any], tuple]  # (position, previous result) -> task arguments
    fn: Callable[..., dict]
    sequential: bool = False  # the next chunk needs this one's result
    offset: int = 0  # checkpoint index of position 0
    results: dict[int, dict] = field(default_factory=dict)


def _run_chains(executor: cf.Executor | None, chains: list[_Chain], ckpt: Checkpoint,
                expect: Callable[[int], dict[str, tuple]], resume: bool, progress: bool | None,
                desc: str) -> dict[str, int]:
    """Compute every chunk of every chain (loading valid checkpoints first); count the work.

    With a checkpoint folder a finished chunk is written and then kept only as a
    :class:`~gearsym.numeric.sweeps.storage.StoredChunk` (memory does not grow with the run).  A chunk
    file that fails its checksum is reported and recomputed (``chunks_corrupt``).  When
    :func:`~gearsym.numeric.sweeps.storage.stop_requested` (SIGTERM inside ``graceful_stop``), no new
    chunk is started; the running ones are finished and written, then :class:`Stopped` is raised.
    """
    ex = executor if executor is not None else SerialExecutor()
    present = ckpt.scan() if resume else set()
    stats = {"chunks_total": sum(len(c.chunks) for c in chains), "chunks_resumed": 0,
             "chunks_computed": 0, "chunks_corrupt": 0}
    total = sum(b - a for c in chains for a, b in c.chunks)
    bar = _progress(total, progress, desc)

    def size(ch: _Chain, pos: int) -> int:
        return ch.chunks[pos][1] - ch.chunks[pos][0]

    # next chunk position per chain (sequential chains resume from their last consecutive chunk)
    todo: list[tuple[int, int]] = []  # (chain index, position) ready to submit
    for ci, ch in enumerate(chains):
        pos = 0
        while pos < len(ch.chunks) and (ch.name, ch.offset + pos) in present:
            idx, exp = ch.offset + pos, expect(size(ch, pos))
            if ckpt.read(ch.name, idx, exp) is None:  # corrupt: reported, recomputed from here
                break
            ch.results[pos] = ckpt.stored(ch.name, idx, exp)
            stats["chunks_resumed"] += 1
            bar.update(size(ch, pos))
            pos += 1
        if pos < len(ch.chunks):
            todo.append((ci, pos))
    stats["chunks_corrupt"] = ckpt.corrupt
    limit = _max_inflight(ex)
    inflight: dict[cf.Future, tuple[int, int]] = {}
    try:
        while todo or inflight:
            while todo and len(inflight) < limit and not stop_requested():
                ci, pos = todo.pop(0)
                ch = chains[ci]
                args = ch.make_args(pos, ch.results.get(pos - 1))
                inflight[ex.submit(ch.fn, *args)] = (ci, pos)
            if not inflight:  # stop requested before anything else started
                break
            done, _ = cf.wait(list(inflight), return_when=cf.FIRST_COMPLETED)
            for fut in sorted(done, key=lambda f: inflight[f]):
                ci, pos = inflight.pop(fut)
                ch = chains[ci]
                res = fut.result()
                eng = str(res.pop("engine", ""))
                if eng != ENGINE_FINGERPRINT:
                    raise NumericalFault(
                        f"a worker runs different gearsym engine code ({eng or 'unknown'} vs "
                        f"{ENGINE_FINGERPRINT} here); its results would not match bit for bit. "
                        "Install the same gearsym on every worker (and restart the pool)")
                ckpt.write(ch.name, ch.offset + pos, res)
                ch.results[pos] = (res if ckpt.folder is None else
                                   ckpt.stored(ch.name, ch.offset + pos, expect(size(ch, pos))))
                stats["chunks_computed"] += 1
                bar.update(size(ch, pos))
                if ch.sequential and pos + 1 < len(ch.chunks):
                    todo.append((ci, pos + 1))
    except BaseException:
        for fut in inflight:
            fut.cancel()
        raise
    finally:
        bar.close()
    if todo:
        done_n = stats["chunks_resumed"] + stats["chunks_computed"]
        where = (f"they are in {str(ckpt.folder)!r}; rerun with --resume to finish"
                 if ckpt.folder is not None else "nothing was kept (no checkpoint folder)")
        raise Stopped(f"stopped by SIGTERM after {done_n} of {stats['chunks_total']} chunks "
                      f"({stats['chunks_computed']} computed in this run); {where}")
    return stats


def _assemble(results: list, keys: Sequence[str]) -> dict[str, np.ndarray]:
    """Concatenate the chunks' arrays ``keys`` in order, one chunk in memory at a time.

    Chunks kept on disk (:class:`~gearsym.numeric.sweeps.storage.StoredChunk`) are read one after the
    other into preallocated arrays, so assembling costs the result's size, not twice it.
    """
    def rows(r) -> int:
        return r.expect[keys[0]][0] if isinstance(r, StoredChunk) else r[keys[0]].shape[0]

    total = sum(rows(r) for r in results)
    out: dict[str, np.ndarray] = {}
    row = 0
    for r in results:
        arr = chunk_arrays(r)
        n = arr[keys[0]].shape[0]
        for k in keys:
            a = arr[k]
            if k not in out:
                out[k] = np.empty((total,) + a.shape[1:], a.dtype)
            out[k][row:row + n] = a
        row += n
        del arr
    return out


# --------------------------------------------------------------------------- public drivers


def _version() -> str:
    from ... import __version__

    return __version__


def _start_state(base: GearParams | Model, x0: Any) -> tuple[float, ...]:
    """The checked initial state (2n numbers) as a tuple; ``(0, 0)`` means rest for any n."""
    s = as_model(base).structure
    x = _check_state(rest_default(x0, s), dim=2 * s.n, coords=s.coordinates)
    if x.ndim != 1:
        raise InputError(f"x0 must be one state {state_names(s.coordinates)}")
    return tuple(float(v) for v in x)


def _check_chunk_size(chunk_size: Any) -> int:
    return _check_count(chunk_size, "chunk_size", 1)


def bifurcation_sweep(
    base: GearParams,
    param: str,
    values,
    *,
    transient: int = D.SWEEP_TRANSIENT,
    record: int = D.SWEEP_RECORD,
    lyapunov: bool = False,
    x0=(0.0, 0.0),
    sweep: str = "independent",
    theta: float = 0.0,
    executor: cf.Executor | None = None,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    checkpoint_dir: str | os.PathLike[str] | None = None,
    resume: bool = False,
    progress: bool | None = False,
    command: str | None = None,
) -> Sweep:
    """Poincaré points (and optionally Lyapunov exponents) of eq. (7) for each parameter value.

    Parameters
    ----------
    base : the parameters held fixed: GearParams (the paper's model) or any Model (n coordinates).
    param : the swept parameter (a parameter of the model; for the paper's xi, k1, omega, f_e,
        f_av, phi).
    values : (N,) values of ``param`` (finite; each must give a valid model).
    transient, record : periods discarded, then recorded, per value.
    lyapunov : also compute all 2n exponents over the recorded periods (QR every period).
    x0 : initial state at t = theta / omega: (u, u') for the paper's model, 2n numbers
        (q_1 .. q_n, q_1' .. q_n') for an n-coordinate model; (0, 0) means rest for any n.
    sweep : "independent", "up", "down" or "both" (module docstring).
    theta : phase of the stroboscopic section.
    executor : a concurrent.futures.Executor (default: in-process, serial).
    chunk_size : values per chunk (scheduling and checkpoint unit; does not change results).
    checkpoint_dir : folder for chunk files (written atomically as chunks finish).
    resume : load valid chunk files from ``checkpoint_dir`` instead of recomputing them.
    progress : tqdm bar on stderr: True, False, or None (only when stderr is a TTY).
    command : the command line, recorded in ``meta``.

    Returns
    -------
    Sweep

    Example
    -------
    >>> s = bifurcation_sweep(GearParams(), "f_av", np.linspace(0.08, 0.1, 3), transient=200,
    ...                       record=16, lyapunov=True)
    >>> s.period.tolist(), bool(np.allclose(s.lyapunov.sum(axis=1), -2 * 0.024, atol=1e-9))
    ([1, 1, 1], True)
    """
    t_start = time.perf_counter()
    check_params(base, "base")
    param = _check_param(base, param)
    vals = _values_array(values, "values")
    transient = _check_count(transient, "transient", 0)
    record = _check_count(record, "record", 1)
    if not isinstance(lyapunov, bool):
        raise InputError(f"lyapunov={lyapunov!r} must be True or False")
    x0t = _start_state(base, x0)
    d = len(x0t)
    if sweep not in SWEEP_MODES:
        raise InputError(f"sweep={sweep!r}; allowed: {', '.join(SWEEP_MODES)}")
    theta = float(theta)
    if not math.isfinite(theta):
        raise InputError(f"theta={theta} is not finite")
    chunk_size = _check_chunk_size(chunk_size)
    if resume and checkpoint_dir is None:
        raise InputError("resume=True needs a checkpoint_dir (CLI: --resume needs --out)")
    _check_values_valid(base, param, vals)

    spec_base, bd = _base_spec(base)
    spec = {"kind": "sweep", "base": spec_base, "param": param, "transient": transient,
            "record": record, "lyapunov": lyapunov, "x0": list(x0t), "sweep": sweep,
            "theta": theta, "chunk_size": chunk_size, "version": _version(),
            "engine": ENGINE_FINGERPRINT, "format": CHUNK_FORMAT}
    spec_hash = _hash(spec, [vals])
    ckpt = Checkpoint(checkpoint_dir, spec_hash)
    nl = d if lyapunov else 0

    def expect(n: int) -> dict[str, tuple]:
        return {"points": (n, record, d), "lyapunov": (n, nl), "status": (n,), "branches": (n,),
                "final": (n, d)}

    def slices(n: int) -> list[tuple[int, int]]:
        return [(s, min(n, s + chunk_size)) for s in range(0, n, chunk_size)]

    chains: list[_Chain] = []
    orders: list[tuple[str, np.ndarray]] = []
    if sweep == "independent":
        orders.append(("independent", vals))
        for i, (a, b) in enumerate(slices(vals.size)):
            # one chain per chunk; the checkpoint index is the chunk index
            def mk(pos, prev, a=a, b=b):
                return (bd, param, vals[a:b], transient, record, lyapunov, x0t, theta)
            chains.append(_Chain("i", [(a, b)], mk, _chunk_independent, offset=i))
    else:
        asc = np.sort(vals, kind="stable")
        branches = {"up": asc, "down": asc[::-1].copy()}
        names = ["up", "down"] if sweep == "both" else [sweep]
        for name in names:
            order = branches[name]
            orders.append((name, order))
            sl = slices(order.size)

            def mk(pos, prev, order=order, sl=sl):
                if pos == 0:
                    start = x0t
                else:
                    last_ok = Status.from_code(prev["status"][-1]).state_valid
                    start = tuple(float(v) for v in prev["final"][-1]) if last_ok else x0t
                a, b = sl[pos]
                return (bd, param, order[a:b], transient, record, lyapunov, start, x0t, theta)
            chains.append(_Chain(name, sl, mk, _chunk_sequential, sequential=True))

    stats = _run_chains(executor, chains, ckpt, expect, resume, progress, f"sweep {param}")

    results: list = []
    all_vals, direction = [], []
    if sweep == "independent":
        results = [ch.results[0] for ch in chains]
        all_vals.append(vals)
        direction += ["independent"] * vals.size
    else:
        for (name, order), ch in zip(orders, chains):
            all_vals.append(order)
            direction += [name] * order.size
            results += [ch.results[pos] for pos in range(len(ch.chunks))]
    parts = _assemble(results, ("points", "lyapunov", "status", "branches"))
    points = parts["points"]
    lyap = parts["lyapunov"] if lyapunov else None
    status = _status_names(parts["status"])
    motion, elem_motion, elems = _motions(base, parts["branches"])
    period = np.concatenate([detect_periods(points[a:a + _PERIOD_BLOCK])
                             for a in range(0, points.shape[0], _PERIOD_BLOCK)])
    meta = {
        "kind": "sweep",
        "parameters": base.as_dict(),
        "param": param,
        "sweep": sweep,
        "transient": transient,
        "record": record,
        "lyapunov": lyapunov,
        "x0": list(x0t),
        "theta": theta,
        "chunk_size": chunk_size,
        "gearsym_version": _version(),
        "engine_fingerprint": ENGINE_FINGERPRINT,
        "spec_hash": spec_hash,
        "timing": {"seconds": time.perf_counter() - t_start, **stats},
        "executor": type(executor).__name__ if executor is not None else "SerialExecutor",
        "command": command,
        "poincare_convention": "points[k] = x(theta/omega + (transient + k + 1) T)",
        **_state_meta(base),
    }
    return Sweep(param, np.concatenate(all_vals), points, lyap, _str_array(direction), status,
                 period, motion, meta, elem_motion, elems)


def map2d(
    base: GearParams,
    param: str,
    values,
    param2: str,
    values2,
    *,
    periods: int = D.MAP2D_PERIODS,
    transient: int = D.MAP2D_TRANSIENT,
    x0=(0.0, 0.0),
    theta: float = 0.0,
    executor: cf.Executor | None = None,
    chunk_size: int = DEFAULT_MAP_CHUNK,
    checkpoint_dir: str | os.PathLike[str] | None = None,
    resume: bool = False,
    progress: bool | None = False,
    command: str | None = None,
) -> Map2D:
    """Largest Lyapunov exponent and period of the attractor from ``x0`` on a 2-D grid.

    Every cell (values[i], values2[j]) is integrated from ``x0`` for ``transient`` periods, then
    ``periods`` more with the QR tangent (:func:`gearsym.numeric.maps.lyapunov.exponents_from_sums`);
    the period is :func:`detect_period` of the last ``min(periods, 128)`` Poincaré points.
    Cells are ordered by their propagator table (xi, k1, omega), then by flat index, and cut into
    chunks of ``chunk_size``: so a chunk shares one table and runs as one batch, and the result
    is independent of the executor.

    Parameters
    ----------
    base : fixed parameters.
    param, values : first parameter and its values (rows of the map).
    param2, values2 : second parameter (different from ``param``) and its values (columns).
    periods, transient : recorded and discarded periods per cell.
    x0, theta, executor, chunk_size, checkpoint_dir, resume, progress, command : as in
        :func:`bifurcation_sweep`.

    Returns
    -------
    Map2D

    Example
    -------
    >>> m = map2d(GearParams(), "f_av", [0.09, 0.1], "omega", [0.6, 0.62], periods=50)
    >>> bool(np.allclose(m.lyapunov.sum(axis=-1), -2 * 0.024, atol=1e-9))
    True
    """
    t_start = time.perf_counter()
    check_params(base, "base")
    param = _check_param(base, param)
    param2 = _check_param(base, param2, "param2")
    if param == param2:
        raise InputError(f"param and param2 are both {param!r}; give two different parameters")
    v1 = _values_array(values, "values")
    v2 = _values_array(values2, "values2")
    periods = _check_count(periods, "periods", 1)
    transient = _check_count(transient, "transient", 0)
    x0t = _start_state(base, x0)
    d = len(x0t)
    theta = float(theta)
    if not math.isfinite(theta):
        raise InputError(f"theta={theta} is not finite")
    chunk_size = _check_chunk_size(chunk_size)
    if resume and checkpoint_dir is None:
        raise InputError("resume=True needs a checkpoint_dir (CLI: --resume needs --out)")
    _check_values_valid(base, param, v1)
    _check_values_valid(base, param2, v2)

    N1, N2 = v1.size, v2.size
    cells = np.stack(np.meshgrid(v1, v2, indexing="ij"), axis=-1).reshape(-1, 2)
    spec_base, bd = _base_spec(base)
    cm = compiled(base)

    def tkey(c):
        return cm.table_key(base.with_(**{param: float(c[0]), param2: float(c[1])}))

    order = np.array(sorted(range(cells.shape[0]), key=lambda i: (tkey(cells[i]), i)),
                     dtype=np.int64)
    spec = {"kind": "map2d", "base": spec_base, "param": param, "param2": param2, "periods": periods,
            "transient": transient, "x0": list(x0t), "theta": theta, "chunk_size": chunk_size,
            "version": _version(), "engine": ENGINE_FINGERPRINT, "format": CHUNK_FORMAT}
    spec_hash = _hash(spec, [v1, v2])
    ckpt = Checkpoint(checkpoint_dir, spec_hash)

    def expect(n: int) -> dict[str, tuple]:
        return {"lyapunov": (n, d), "period": (n,), "status": (n,), "branches": (n,)}

    chains = []
    for i, a in enumerate(range(0, order.size, chunk_size)):
        b = min(order.size, a + chunk_size)

        def mk(pos, prev, a=a, b=b):
            return (bd, param, param2, cells[order[a:b]], transient, periods, x0t, theta)
        chains.append(_Chain("m", [(a, b)], mk, _chunk_cells, offset=i))
    stats = _run_chains(executor, chains, ckpt, expect, resume, progress, f"map {param}x{param2}")

    lyap = np.zeros((N1 * N2, d))
    period = np.zeros(N1 * N2, np.int64)
    status = np.zeros(N1 * N2, np.int64)
    branches = np.zeros(N1 * N2, np.int64)
    for ch in chains:
        a, b = ch.chunks[0]
        r = chunk_arrays(ch.results[0])
        idx = order[a:b]
        lyap[idx], period[idx], status[idx], branches[idx] = (
            r["lyapunov"], r["period"], r["status"], r["branches"])
    meta = {
        "kind": "map2d", "parameters": base.as_dict(), "param": param, "param2": param2,
        "periods": periods, "transient": transient, "x0": list(x0t), "theta": theta,
        "chunk_size": chunk_size, "gearsym_version": _version(),
        "engine_fingerprint": ENGINE_FINGERPRINT, "spec_hash": spec_hash,
        "timing": {"seconds": time.perf_counter() - t_start, **stats},
        "executor": type(executor).__name__ if executor is not None else "SerialExecutor",
        "command": command,
        **_state_meta(base),
    }
    motion, elem_motion, elems = _motions(base, branches)
    return Map2D(param, v1, param2, v2, lyap.reshape(N1, N2, d), period.reshape(N1, N2),
                 _status_names(status).reshape(N1, N2), motion.reshape(N1, N2), meta,
                 None if elem_motion is None else elem_motion.reshape(N1, N2, -1), elems)
