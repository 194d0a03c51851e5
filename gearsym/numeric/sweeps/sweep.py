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
from ...status import Status, status_label
from ..engine.flow import _check_count, _check_state, motion_of, run_batch, state_names
from ..engine.periods import detect_period, detect_periods
from ..maps.lyapunov import exponents_from_sums
from .executors import SerialExecutor
from .storage import CHUNK_FORMAT, Checkpoint, StoredChunk, chunk_arrays, load_result, save_result, stop_requested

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


def _str_array(items: Sequence[str]) -> np.ndarray:
    return np.array(list(items), dtype=f"<U{max([1] + [len(s) for s in items])}")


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
    return {"points": pts, "lyapunov": lyap, "status": status, "visited": res.visited.copy(),
            "final": final}


def _dim(base: GearParams | Model) -> int:
    """d = 2n, the state dimension of a model (2 for the paper's)."""
    return 2 * as_model(base).structure.n


def _chunk_out(n: int, record: int, lyapunov: bool, d: int) -> dict[str, np.ndarray]:
    """The zeroed arrays of a sweep chunk of ``n`` values (state dimension ``d``)."""
    return {"points": np.zeros((n, record, d)), "lyapunov": np.zeros((n, d if lyapunov else 0)),
            "status": np.zeros(n, np.int64), "visited": np.zeros(n, np.int64),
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
    visited = np.zeros(n, np.int64)
    x = np.asarray(x0, dtype=float)
    for idx in _groups(plist):
        part = _batch_arrays([plist[i] for i in idx], x, transient, periods, True, theta)
        lyap[idx] = part["lyapunov"]
        status[idx] = part["status"]
        visited[idx] = part["visited"]
        window = part["points"][:, -MAP_PERIOD_WINDOW:]
        period[idx] = detect_periods(window)
    return {"lyapunov": lyap, "period": period, "status": status, "visited": visited,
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


# --------------------------------------------------------------------------- results


def _meta_json(meta: dict) -> str:
    """Metadata stored inside the .npz: everything but the timing, so equal runs give equal bytes.

    The timing is kept in the .json sidecar (the only part of a run's output that may differ).
    """
    return json.dumps({k: v for k, v in meta.items() if k != "timing"}, sort_keys=True,
                      allow_nan=False, default=str)


@dataclass(frozen=True, eq=False)
class Sweep:
    """Result of :func:`bifurcation_sweep` (one row per computed parameter value).

    Attributes
    ----------
    param : name of the swept parameter (a GearParams field).
    values : (N,) parameter value of each row (for ``sweep="both"``: the up branch, increasing,
        then the down branch, decreasing, so N is twice the number of values).
    points : (N, record, d) stroboscopic points after the transient (NaN after a failure): full
        states (q_1 .. q_n, q_1' .. q_n'), d = 2n; (u, u') for the paper's model.
    lyapunov : (N, d) Lyapunov exponents per unit time, decreasing, or None.
    direction : (N,) "independent", "up" or "down".
    status : (N,) "ok", "diverged" or "chattering".
    period : (N,) detected period of the recorded points (:func:`detect_period`; 0 = none).
    motion : (N,) motion class (:func:`gearsym.numeric.engine.flow.motion_of`); for n > 1 the
        combined class of the clearance elements, "mesh single-sided, bearing_p no-contact, ...".
    meta : parameters, mode, sizes, gearsym version, timing, command; for n > 1 also ``state``
        (the component names) and ``elements``.
    element_motion : (N, E) motion class of every clearance element (n > 1; None for n = 1).
    elements : (E,) the elements' names (n > 1; None for n = 1).

    Example
    -------
    >>> s = bifurcation_sweep(GearParams(), "f_av", [0.09, 0.2], transient=300, record=8)
    >>> s.points.shape, s.period.tolist()
    ((2, 8, 2), [1, 1])
    """

    param: str
    values: np.ndarray
    points: np.ndarray
    lyapunov: np.ndarray | None
    direction: np.ndarray
    status: np.ndarray
    period: np.ndarray
    motion: np.ndarray
    meta: dict = field(default_factory=dict)
    element_motion: np.ndarray | None = None
    elements: np.ndarray | None = None

    _ARRAYS = ("values", "points", "direction", "status", "period", "motion")

    @property
    def state(self) -> list[str]:
        """Names of the state components, in the order of ``points[..., i]``.

        >>> bifurcation_sweep(GearParams(), "f_av", [0.2], transient=5, record=2).state
        ['u', "u'"]
        """
        return list(self.meta.get("state") or ["u", "u'"])

    def component(self, name: str | None = None) -> np.ndarray:
        """(N, record) Poincaré values of one state component (default the first, q_1).

        >>> bifurcation_sweep(GearParams(), "f_av", [0.2], transient=5, record=2).component("u'").shape
        (1, 2)
        """
        return self.points[:, :, 0 if name is None else state_index(self.meta, name)]

    def branch(self, direction: str) -> "Sweep":
        """The rows of one direction ("up", "down" or "independent") as a Sweep.

        >>> s = bifurcation_sweep(GearParams(), "f_av", [0.1, 0.2], transient=5, record=2,
        ...                       sweep="both")
        >>> s.branch("down").values.tolist()
        [0.2, 0.1]
        """
        sel = self.direction == direction
        if not np.any(sel):
            raise InputError(f"this sweep has no {direction!r} branch; it has "
                             f"{sorted(set(self.direction.tolist()))}")
        return Sweep(self.param, self.values[sel], self.points[sel],
                     None if self.lyapunov is None else self.lyapunov[sel], self.direction[sel],
                     self.status[sel], self.period[sel], self.motion[sel], dict(self.meta),
                     None if self.element_motion is None else self.element_motion[sel],
                     self.elements)

    def summary(self) -> dict:
        """A JSON-ready summary (no point cloud): counts of periods, motions and statuses.

        >>> bifurcation_sweep(GearParams(), "f_av", [0.2], transient=5, record=4).summary()["values"]
        1
        """
        def counts(a):
            u, c = np.unique(a, return_counts=True)
            return {str(k): int(n) for k, n in zip(u.tolist(), c.tolist())}

        out = {
            "param": self.param,
            "values": int(self.values.size),
            "range": [float(self.values.min()), float(self.values.max())],
            "record": int(self.points.shape[1]),
            "directions": counts(self.direction),
            "periods_detected": counts(self.period),
            "motions": counts(self.motion),
            "status": counts(self.status),
        }
        if self.element_motion is not None:
            out["element_motions"] = {str(e): counts(self.element_motion[:, k])
                                      for k, e in enumerate(self.elements)}
        if self.lyapunov is not None:
            fin = np.isfinite(self.lyapunov[:, 0])
            out["largest_lyapunov_max"] = float(self.lyapunov[fin, 0].max()) if fin.any() else None
            out["chaotic_values"] = int(np.sum(self.lyapunov[fin, 0] > 0))
        return out

    def save(self, path: str | os.PathLike[str], force: bool = False) -> tuple[Path, Path]:
        """Write ``path.npz`` (arrays, no object arrays), ``path.json`` (meta) and ``path.csv``
        (one row per value: status, period, motion, last point, exponents), atomically.

        ``path`` may end in ``.npz`` or have no suffix.  The .npz carries a sha256 checksum of
        its arrays (checked by :meth:`load`).  An existing file that is not a gearsym sweep (or,
        for the .csv, not the one this sweep's earlier save wrote) is never replaced: InputError
        unless ``force`` (:func:`gearsym.numeric.sweeps.storage.guard_result`).  Returns the .npz and
        .json paths.

        >>> import tempfile, os
        >>> s = bifurcation_sweep(GearParams(), "f_av", [0.2], transient=5, record=4)
        >>> d = tempfile.mkdtemp(); npz, js = s.save(os.path.join(d, "s.npz"))
        >>> Sweep.load(npz).points.shape
        (1, 4, 2)
        """
        arrays = {k: getattr(self, k) for k in self._ARRAYS}
        arrays["param"] = np.array(self.param)
        arrays["meta_json"] = np.array(_meta_json(self.meta))
        if self.lyapunov is not None:
            arrays["lyapunov"] = self.lyapunov
        header = [self.param, "direction", "status", "period", "motion"]
        cols = [self.values, self.direction, self.status, self.period, self.motion]
        if self.element_motion is None:
            header += ["u_last", "du_last"]
            cols += [self.points[:, -1, 0], self.points[:, -1, 1]]
        else:
            arrays.update(element_motion=self.element_motion, elements=self.elements)
            header += [f"motion_{e}" for e in self.elements] + [f"{c}_last" for c in self.state]
            cols += [self.element_motion[:, k] for k in range(len(self.elements))]
            cols += [self.points[:, -1, i] for i in range(self.points.shape[2])]
        if self.lyapunov is not None:
            header += [f"lambda{i + 1}" for i in range(self.lyapunov.shape[1])]
            cols += [self.lyapunov[:, i] for i in range(self.lyapunov.shape[1])]
        side = {"param": self.param, "summary": self.summary(), "meta": self.meta}
        return save_result(path, "sweep", arrays, side, (header, cols), force)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> "Sweep":
        """Read a sweep written by :meth:`save` (``allow_pickle=False``); InputError if unusable.

        A file whose arrays fail their checksum (bit flip, truncation) is an InputError naming it.

        >>> Sweep.load("/nonexistent.npz")
        Traceback (most recent call last):
        ...
        gearsym.errors.InputError: sweep file '/nonexistent.npz' does not exist
        """
        data, meta = load_result(path, "sweep", (*cls._ARRAYS, "param"), "sweep file",
                                 "a gearsym sweep")
        n = data["values"].shape[0]
        if data["points"].ndim != 3 or data["points"].shape[0] != n:
            raise InputError(f"sweep file {str(path)!r} is inconsistent (points vs values)")
        return cls(str(data["param"]), data["values"], data["points"], data.get("lyapunov"),
                   data["direction"], data["status"], data["period"], data["motion"], meta,
                   data.get("element_motion"), data.get("elements"))

    def to_dataframe(self):
        """A long pandas DataFrame: one row per Poincaré point (needs pandas).

        Columns: the parameter name, direction, index (row of the sweep), k (point number), u,
        du, period, motion, status, and lambda1, lambda2 when computed.

        >>> s = bifurcation_sweep(GearParams(), "f_av", [0.2], transient=5, record=4)
        >>> s.to_dataframe().shape  # doctest: +SKIP
        (4, 9)
        """
        try:
            import pandas as pd
        except ImportError:
            raise InputError("Sweep.to_dataframe needs pandas; pip install 'gearsym[pandas]'") from None
        N, R, _ = self.points.shape
        rep = lambda a: np.repeat(np.asarray(a), R)  # noqa: E731
        comps = (["u", "du"] if self.element_motion is None else self.state)
        cols = {
            self.param: rep(self.values),
            "direction": rep(self.direction),
            "index": rep(np.arange(N)),
            "k": np.tile(np.arange(1, R + 1), N),
            **{c: self.points[:, :, i].ravel() for i, c in enumerate(comps)},
            "period": rep(self.period),
            "motion": rep(self.motion),
            "status": rep(self.status),
        }
        if self.element_motion is not None:
            cols.update({f"motion_{e}": rep(self.element_motion[:, k])
                         for k, e in enumerate(self.elements)})
        if self.lyapunov is not None:
            cols.update({f"lambda{i + 1}": rep(self.lyapunov[:, i])
                         for i in range(self.lyapunov.shape[1])})
        return pd.DataFrame(cols)


@dataclass(frozen=True, eq=False)
class Map2D:
    """Result of :func:`map2d`: Lyapunov exponents and period on a (param, param2) grid.

    Attributes
    ----------
    param, values : first parameter and its (N1,) values (rows).
    param2, values2 : second parameter and its (N2,) values (columns).
    lyapunov : (N1, N2, d) exponents per unit time (decreasing; NaN where failed), d = 2n.
    period : (N1, N2) detected period (0 = not periodic with p <= 32).
    status, motion : (N1, N2) strings as in :class:`Sweep` (for n > 1 ``motion`` combines the
        classes of all clearance elements: one category per combination).
    meta : parameters, sizes, version, timing.
    element_motion : (N1, N2, E) class of every element (n > 1; None for n = 1).
    elements : (E,) the elements' names (n > 1; None for n = 1).

    Example
    -------
    >>> m = map2d(GearParams(), "f_av", [0.1, 0.2], "omega", [0.6], periods=20, transient=20)
    >>> m.lyapunov.shape, m.period.shape
    ((2, 1, 2), (2, 1))
    """

    param: str
    values: np.ndarray
    param2: str
    values2: np.ndarray
    lyapunov: np.ndarray
    period: np.ndarray
    status: np.ndarray
    motion: np.ndarray
    meta: dict = field(default_factory=dict)
    element_motion: np.ndarray | None = None
    elements: np.ndarray | None = None

    _ARRAYS = ("values", "values2", "lyapunov", "period", "status", "motion")

    @property
    def largest(self) -> np.ndarray:
        """(N1, N2) largest Lyapunov exponent."""
        return self.lyapunov[..., 0]

    def summary(self) -> dict:
        """A JSON-ready summary of the map (grid, period counts, chaotic cells).

        >>> map2d(GearParams(), "f_av", [0.2], "omega", [0.6], periods=10, transient=10).summary()["cells"]
        1
        """
        u, c = np.unique(self.period, return_counts=True)
        fin = np.isfinite(self.largest)
        return {
            "param": self.param, "param2": self.param2,
            "grid": [int(self.values.size), int(self.values2.size)],
            "cells": int(self.period.size),
            "periods_detected": {str(int(k)): int(n) for k, n in zip(u, c)},
            "chaotic_cells": int(np.sum(self.largest[fin] > 0)),
            "largest_lyapunov_range": ([float(self.largest[fin].min()), float(self.largest[fin].max())]
                                       if fin.any() else None),
            **({} if self.element_motion is None else {"motions": {
                str(k): int(n) for k, n in zip(*np.unique(self.motion, return_counts=True))}}),
        }

    def save(self, path: str | os.PathLike[str], force: bool = False) -> tuple[Path, Path]:
        """Write ``path.npz``, ``path.json`` and ``path.csv`` atomically (as :meth:`Sweep.save`)."""
        arrays = {k: getattr(self, k) for k in self._ARRAYS}
        arrays.update(param=np.array(self.param), param2=np.array(self.param2),
                      meta_json=np.array(_meta_json(self.meta)))
        I, J = np.meshgrid(np.arange(self.values.size), np.arange(self.values2.size), indexing="ij")
        table = ([self.param, self.param2, "lambda1", "period", "status", "motion"],
                 [self.values[I.ravel()], self.values2[J.ravel()], self.lyapunov[..., 0].ravel(),
                  self.period.ravel(), self.status.ravel(), self.motion.ravel()])
        if self.element_motion is not None:
            arrays.update(element_motion=self.element_motion, elements=self.elements)
            table[0].extend(f"motion_{e}" for e in self.elements)
            table[1].extend(self.element_motion[..., k].ravel() for k in range(len(self.elements)))
        return save_result(path, "map2d", arrays, {"summary": self.summary(), "meta": self.meta},
                           table, force)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> "Map2D":
        """Read a map written by :meth:`save` (``allow_pickle=False``); InputError if unusable."""
        data, meta = load_result(path, "map2d", (*cls._ARRAYS, "param", "param2"), "map file",
                                 "a gearsym 2-D map")
        return cls(str(data["param"]), data["values"], str(data["param2"]), data["values2"],
                   data["lyapunov"], data["period"], data["status"], data["motion"], meta,
                   data.get("element_motion"), data.get("elements"))


# --------------------------------------------------------------------------- public drivers


def _version() -> str:
    from ... import __version__

    return __version__


def _status_names(codes: np.ndarray) -> np.ndarray:
    return _str_array([status_label(c) for c in np.ravel(codes)]).reshape(np.shape(codes))


def _motion_names(base, bits: np.ndarray) -> np.ndarray:
    flat = np.ravel(np.asarray(bits, dtype=np.int64))
    kinds, inv = np.unique(flat, return_inverse=True)  # a map has few distinct bit sets
    names = [motion_of(base, int(b))[0] for b in kinds]
    return _str_array([names[i] for i in inv]).reshape(np.shape(bits))


def _motions(base: GearParams | Model, bits: np.ndarray):
    """(motion, element_motion, elements) of the visited bits of a sweep or map.

    For one coordinate: the paper's motion class of the region bits, no per-element arrays.  For
    n > 1 (element-branch bits, :func:`gearsym.numeric.engine.flow.element_motions`): ``motion`` the
    combined class "mesh single-sided, bearing_p no-contact, ..." (one category per combination
    of the elements' classes), ``element_motion`` (..., E) the class of every element.
    """
    s = as_model(base).structure
    if s.n == 1 and len(s.elements) == 1:
        return _motion_names(base, bits), None, None
    names = [e.name for e in s.elements]
    flat = np.ravel(bits)
    kinds, inv = np.unique(flat.astype(np.int64), return_inverse=True)
    seen = [motion_of(base, int(b))[1] for b in kinds]
    per = [seen[i] for i in inv]
    elem = _str_array([c for m in per for c in m.values()]).reshape(np.shape(bits) + (len(names),))
    combined = _str_array([", ".join(f"{k} {v}" for k, v in m.items()) for m in per])
    return combined.reshape(np.shape(bits)), elem, _str_array(names)


def _state_meta(base: GearParams | Model) -> dict:
    """The state's component names and the clearance elements, for the result's metadata."""
    s = as_model(base).structure
    if s.n == 1:
        return {}
    return {"state": state_names(s.coordinates)[1:-1].split(", "),
            "elements": [e.name for e in s.elements]}


def _start_state(base: GearParams | Model, x0: Any) -> tuple[float, ...]:
    """The checked initial state (2n numbers) as a tuple; ``(0, 0)`` means rest for any n."""
    s = as_model(base).structure
    d = 2 * s.n
    if d > 2 and np.size(x0) == 2 and not np.any(np.asarray(x0, dtype=float)):
        x0 = np.zeros(d)
    x = _check_state(x0, dim=d, coords=s.coordinates)
    if x.ndim != 1:
        raise InputError(f"x0 must be one state {state_names(s.coordinates)}")
    return tuple(float(v) for v in x)


def state_index(meta_or_base: Any, name: str) -> int:
    """Index of the state component ``name`` (a coordinate ``q`` or its velocity ``q'``).

    ``meta_or_base``: a model / GearParams, or a result's ``meta`` (its ``"state"`` list; a
    one-coordinate result has ``(u, u')``).  InputError naming the allowed names otherwise.

    >>> state_index(GearParams(), "u'")
    1
    """
    if isinstance(meta_or_base, dict):
        names = list(meta_or_base.get("state") or ["u", "u'"])
    else:
        names = state_names(as_model(meta_or_base).structure.coordinates)[1:-1].split(", ")
    if name not in names:
        raise InputError(f"state component {name!r} is not one of this model's: {', '.join(names)}")
    return names.index(name)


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
        return {"points": (n, record, d), "lyapunov": (n, nl), "status": (n,), "visited": (n,),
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
    parts = _assemble(results, ("points", "lyapunov", "status", "visited"))
    points = parts["points"]
    lyap = parts["lyapunov"] if lyapunov else None
    status = _status_names(parts["status"])
    motion, elem_motion, elems = _motions(base, parts["visited"])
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
        return {"lyapunov": (n, d), "period": (n,), "status": (n,), "visited": (n,)}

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
    visited = np.zeros(N1 * N2, np.int64)
    for ch in chains:
        a, b = ch.chunks[0]
        r = chunk_arrays(ch.results[0])
        idx = order[a:b]
        lyap[idx], period[idx], status[idx], visited[idx] = (
            r["lyapunov"], r["period"], r["status"], r["visited"])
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
    motion, elem_motion, elems = _motions(base, visited)
    return Map2D(param, v1, param2, v2, lyap.reshape(N1, N2, d), period.reshape(N1, N2),
                 _status_names(status).reshape(N1, N2), motion.reshape(N1, N2), meta,
                 None if elem_motion is None else elem_motion.reshape(N1, N2, -1), elems)
