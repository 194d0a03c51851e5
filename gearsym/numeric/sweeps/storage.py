"""Storage of sweeps and maps: checksummed ``.npz`` files, result sidecars, checkpoint chunks.

Every array file gearsym writes (a result ``.npz`` and each checkpoint chunk) carries a member
``checksum``: the sha256 of its other arrays, each fed as name, dtype, shape and bytes, in sorted
name order (:func:`array_checksum`).  A reader recomputes it; a file that fails (a bit flip, a
truncation, a zero-length file left by a crash, any unreadable archive) raises
:class:`CorruptFile`.  A checkpoint chunk that fails is reported on stderr and recomputed, never
loaded; a result file that fails is an :class:`~gearsym.errors.InputError` naming the file.

A result ``path.npz`` brings two sidecars: ``path.json`` (metadata and timing) and ``path.csv``
(one row per value).  :func:`guard_result` applies the never-clobber rule of
:func:`gearsym.fileio.guard_output` to all three: the ``.npz`` and ``.json`` must be gearsym
results of the same kind, and the ``.csv`` must hash to the ``csv_sha256`` the existing result
recorded when it wrote it (a user's own ``path.csv`` is never replaced without ``force``).

:func:`graceful_stop` turns SIGTERM into a clean stop: the chunk being computed is finished and
written, then the run raises :class:`~gearsym.errors.Stopped`.
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io
import json
import os
import re
import signal
import sys
import threading
import zipfile
from pathlib import Path
from typing import Any, Iterator, Sequence

import numpy as np

from ...errors import InputError
from ...fileio import RESULT_FORMAT, atomic_write, guard_output, output_kind, remove_stale_temps

__all__ = [
    "CorruptFile",
    "array_checksum",
    "save_npz",
    "load_npz",
    "result_paths",
    "guard_result",
    "save_result",
    "load_result",
    "Checkpoint",
    "StoredChunk",
    "graceful_stop",
    "stop_requested",
    "CHUNK_FORMAT",
]

#: Format of checkpoint chunks (2: with a checksum of their arrays).
CHUNK_FORMAT = 2
_CHUNK_RE = re.compile(r"^chunk-(i|up|down|m)-(\d{5})\.npz$")


class CorruptFile(InputError):
    """An array file that cannot be trusted: unreadable archive, bad CRC, or checksum mismatch."""


# --------------------------------------------------------------------------- checksummed npz


def array_checksum(arrays: dict[str, np.ndarray]) -> str:
    """sha256 (hex) of the arrays: name, dtype, shape and bytes of each, in sorted name order.

    A member named ``checksum`` is left out (it holds this value).  Contiguous arrays are hashed
    in place (no copy), so checksumming a large result costs no extra memory.

    >>> a = {"x": np.arange(3.0), "kind": np.array("sweep")}
    >>> array_checksum(a) == array_checksum(dict(reversed(list(a.items()))))
    True
    >>> array_checksum(a) == array_checksum({**a, "x": np.array([0.0, 1.0, 2.0000000000000004])})
    False
    """
    h = hashlib.sha256()
    for name in sorted(arrays):
        if name == "checksum":
            continue
        a = np.ascontiguousarray(np.asanyarray(arrays[name]))
        h.update(f"{name}\0{a.dtype.str}\0{a.shape}\0".encode())
        h.update(memoryview(a.reshape(-1)).cast("B") if a.size else b"")
    return h.hexdigest()


def _write_npz(fh, arrays: dict[str, np.ndarray]) -> None:
    """An .npz (the format np.load reads) with fixed zip timestamps, so equal data give equal bytes.

    ``np.savez`` stamps every member with the current time; this writer uses 1980-01-01 instead,
    in sorted member order.
    """
    with zipfile.ZipFile(fh, "w", compression=zipfile.ZIP_STORED, allowZip64=True) as zf:
        for name in sorted(arrays):
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.external_attr = 0o644 << 16
            with zf.open(info, "w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.asanyarray(arrays[name]), allow_pickle=False)


def save_npz(path: str | os.PathLike[str], arrays: dict[str, np.ndarray]) -> Path:
    """Write ``arrays`` plus their ``checksum`` member to ``path`` atomically (no object arrays).

    >>> import tempfile, os
    >>> p = save_npz(os.path.join(tempfile.mkdtemp(), "a.npz"), {"x": np.arange(4)})
    >>> load_npz(p, "file")["x"].tolist()
    [0, 1, 2, 3]
    """
    data = {}
    for k, a in arrays.items():
        a = np.asanyarray(a)
        if a.dtype == object:  # pragma: no cover - guarded by construction
            raise TypeError(f"array {k!r} has dtype object; refusing to save")
        data[k] = a
    data["checksum"] = np.array(array_checksum(data))
    return atomic_write(path, lambda fh: _write_npz(fh, data))


def load_npz(path: str | os.PathLike[str], what: str, verify: bool = True) -> dict[str, np.ndarray]:
    """Read every array of an .npz without pickle and check its ``checksum`` member.

    Raises :class:`CorruptFile` (an InputError naming the file) when the archive is unreadable,
    truncated, fails a CRC, or its arrays do not hash to the stored checksum; InputError when it
    does not exist or cannot be opened.  A file without a ``checksum`` member (format 1, before
    checksums) is read unverified.

    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "z.npz"); _ = atomic_write(p, b"")
    >>> load_npz(p, "chunk")
    Traceback (most recent call last):
    ...
    gearsym.numeric.sweeps.storage.CorruptFile: chunk '...z.npz' is corrupt (empty file)
    """
    path = Path(path)
    try:
        if path.is_file() and path.stat().st_size == 0:
            raise CorruptFile(f"{what} {str(path)!r} is corrupt (empty file)")
        if path.is_file() and not zipfile.is_zipfile(path):
            raise CorruptFile(f"{what} {str(path)!r} is corrupt (not a readable .npz file: not a "
                              "zip archive)")
        with np.load(path, allow_pickle=False) as z:
            if not isinstance(z, np.lib.npyio.NpzFile):
                raise ValueError("not an .npz archive")
            data = {k: z[k] for k in z.files}
    except CorruptFile:
        raise
    except FileNotFoundError:
        raise InputError(f"{what} {str(path)!r} does not exist") from None
    except IsADirectoryError:
        raise InputError(f"{what} {str(path)!r} is a directory, not an .npz file") from None
    except PermissionError:
        raise InputError(f"{what} {str(path)!r} cannot be read (permission denied)") from None
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        raise CorruptFile(f"{what} {str(path)!r} is corrupt (not a readable .npz file: {exc})") from None
    if verify and "checksum" in data:
        if str(data["checksum"]) != array_checksum(data):
            raise CorruptFile(f"{what} {str(path)!r} is corrupt (its arrays do not match their "
                              "checksum)")
    return data


# --------------------------------------------------------------------------- results + sidecars


def result_paths(path: str | os.PathLike[str]) -> tuple[Path, Path, Path]:
    """``x`` or ``x.npz`` -> (x.npz, x.json, x.csv).

    >>> [p.name for p in result_paths("runs/fav.npz")]
    ['fav.npz', 'fav.json', 'fav.csv']
    """
    p = Path(path)
    if p.suffix == ".npz":
        p = p.with_suffix("")
    return tuple(p.with_name(p.name + ext) for ext in (".npz", ".json", ".csv"))  # type: ignore[return-value]


def _file_sha256(path: Path) -> str | None:
    try:
        h = hashlib.sha256()
        with path.open("rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
        return h.hexdigest()
    except OSError:
        return None


def _recorded_csv_sha(npz: Path) -> str | None:
    """The ``csv_sha256`` member of an existing gearsym result (None if absent/unreadable)."""
    try:
        with zipfile.ZipFile(npz) as zf, zf.open("csv_sha256.npy") as fh:
            return str(np.lib.format.read_array(fh, allow_pickle=False))
    except (OSError, KeyError, ValueError, zipfile.BadZipFile, EOFError):
        return None


def guard_result(path: str | os.PathLike[str], kind: str, force: bool = False,
                 what: str = "output") -> tuple[Path, Path, Path]:
    """Check that the result ``path`` (.npz, .json, .csv) may be written; returns the three paths.

    Each file that exists must be gearsym's: the .npz and .json of the same ``kind``, the .csv the
    one the existing .npz recorded (its sha256).  Otherwise InputError naming the file, unless
    ``force``.

    >>> import tempfile, os
    >>> d = tempfile.mkdtemp(); _ = atomic_write(os.path.join(d, "r.csv"), "my,own\\n1,2\\n")
    >>> guard_result(os.path.join(d, "r.npz"), "sweep")
    Traceback (most recent call last):
    ...
    gearsym.errors.InputError: output '...r.csv' exists and was not written by gearsym as a sweep; refusing to replace it (give --force to replace it, or choose another name)
    """
    npz, js, cs = result_paths(path)
    guard_output(npz, kind, force, what)
    guard_output(js, kind, force, what)
    if cs.exists() and not force:
        rec = _recorded_csv_sha(npz) if output_kind(npz) == kind else None
        guard_output(cs, kind, force, what, ours=rec is not None and rec == _file_sha256(cs))
    return npz, js, cs


def _csv_bytes(header: list[str], columns: list) -> bytes:
    """A CSV table (one row per entry of the columns), floats with repr precision."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    cols = [np.asarray(c) for c in columns]
    for i in range(cols[0].shape[0]):
        w.writerow([repr(float(c[i])) if c.dtype.kind == "f" else str(c[i]) for c in cols])
    return buf.getvalue().encode()


def save_result(path: str | os.PathLike[str], kind: str, arrays: dict[str, np.ndarray],
                sidecar: dict[str, Any], table: tuple[list[str], list], force: bool = False
                ) -> tuple[Path, Path]:
    """Write a result: ``.npz`` (arrays + kind, format, csv_sha256, checksum), ``.json``, ``.csv``.

    The never-clobber rule (:func:`guard_result`) is checked first.  The .npz is written first,
    so a crash after it leaves a result that still recognises its old sidecars.  Returns
    (npz, json).
    """
    npz, js, cs = guard_result(path, kind, force)
    table_bytes = _csv_bytes(*table)
    data = dict(arrays)
    data.update(kind=np.array(kind), format=np.array(RESULT_FORMAT),
                csv_sha256=np.array(hashlib.sha256(table_bytes).hexdigest()))
    save_npz(npz, data)
    text = json.dumps({"kind": kind, "format": RESULT_FORMAT, **sidecar}, indent=2,
                      sort_keys=True, default=str) + "\n"
    atomic_write(js, text)
    atomic_write(cs, table_bytes)
    return npz, js


def load_result(path: str | os.PathLike[str], kind: str, required: Sequence[str], what: str,
                label: str) -> tuple[dict[str, np.ndarray], dict]:
    """Read and verify a result written by :func:`save_result`; returns (arrays, meta).

    InputError naming the file when it is missing, corrupt (checksum), not a ``kind`` result
    (``label`` says what it should be) or has unreadable metadata.  The meta gets the ``timing``
    of the .json sidecar when that is readable (timing is not stored in the .npz, so equal runs
    give equal .npz bytes).
    """
    npz, js, _ = result_paths(path)
    data = load_npz(npz, what)
    missing = [k for k in (*required, "meta_json") if k not in data]
    if missing or str(data.get("kind", "")) != kind:
        raise InputError(f"{what} {str(npz)!r} is not {label} (missing "
                         f"{', '.join(missing) or 'kind=' + kind})")
    try:
        meta = json.loads(str(data["meta_json"]))
    except json.JSONDecodeError:
        raise InputError(f"{what} {str(npz)!r} has corrupt metadata") from None
    try:
        timing = json.loads(js.read_text()).get("meta", {}).get("timing")
    except (OSError, ValueError, AttributeError):
        timing = None
    return data, ({**meta, "timing": timing} if timing is not None else meta)


# --------------------------------------------------------------------------- checkpoints


class StoredChunk:
    """A finished chunk kept on disk instead of in memory: ``chunk[name]`` or ``chunk.load()``.

    Long sweeps with a checkpoint folder keep only these handles, so memory does not grow with
    the number of chunks; the result is assembled one chunk at a time.
    """

    def __init__(self, ckpt: "Checkpoint", branch: str, index: int, expect: dict[str, tuple]):
        self.ckpt, self.branch, self.index, self.expect = ckpt, branch, index, expect

    def load(self) -> dict[str, np.ndarray]:
        """The chunk's arrays (read and verified again; InputError if it went bad meanwhile)."""
        data = self.ckpt.read(self.branch, self.index, self.expect, report=False)
        if data is None:
            raise CorruptFile(f"checkpoint chunk {str(self.ckpt.path(self.branch, self.index))!r} "
                              "was damaged during the run; rerun with --resume to recompute it")
        return data

    def __getitem__(self, name: str) -> np.ndarray:
        return self.load()[name]


def chunk_arrays(result: "dict[str, np.ndarray] | StoredChunk") -> dict[str, np.ndarray]:
    """The arrays of a chunk result, in memory or on disk.

    >>> chunk_arrays({"x": np.zeros(1)})["x"].tolist()
    [0.0]
    """
    return result.load() if isinstance(result, StoredChunk) else result


class Checkpoint:
    """Chunk files ``chunk-<branch>-<index>.npz`` in one folder, each tagged with a key.

    Each chunk carries ``chunk_key`` (sha256 of the sweep's definition hash, branch and index),
    ``chunk_format`` and ``checksum``.  :meth:`read` returns None for a chunk that fails its
    checksum or cannot be read (after one line on stderr), and raises InputError for a sound
    chunk of a different sweep.
    """

    def __init__(self, folder: str | os.PathLike[str] | None, spec_hash: str):
        self.folder = None if folder is None else Path(folder)
        self.spec_hash = spec_hash
        self.corrupt = 0
        if self.folder is not None:
            if self.folder.exists() and not self.folder.is_dir():
                raise InputError(f"checkpoint folder {str(self.folder)!r} exists and is not a folder")
            try:
                self.folder.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise InputError(f"checkpoint folder {str(self.folder)!r} cannot be created: "
                                 f"{exc.strerror}") from None
            if not os.access(self.folder, os.W_OK):
                raise InputError(f"checkpoint folder {str(self.folder)!r} is not writable")

    def key(self, branch: str, index: int) -> str:
        """The tag a chunk of this sweep at (branch, index) must carry."""
        return hashlib.sha256(f"{self.spec_hash}:{branch}:{index}".encode()).hexdigest()

    def path(self, branch: str, index: int) -> Path:
        """The chunk file of (branch, index)."""
        assert self.folder is not None
        return self.folder / f"chunk-{branch}-{index:05d}.npz"

    def write(self, branch: str, index: int, arrays: dict[str, np.ndarray]) -> None:
        """Write one finished chunk atomically (nothing without a folder)."""
        if self.folder is None:
            return
        data = dict(arrays)
        data["chunk_key"] = np.array(self.key(branch, index))
        data["chunk_format"] = np.array(CHUNK_FORMAT)
        save_npz(self.path(branch, index), data)

    def scan(self) -> set[tuple[str, int]]:
        """Chunk files present (their names only; contents are checked by :meth:`read`).

        Temporary files of chunk writes killed midway are removed.
        """
        if self.folder is None or not self.folder.is_dir():
            return set()
        out = set()
        for f in self.folder.iterdir():
            m = _CHUNK_RE.match(f.name)
            if m:
                out.add((m.group(1), int(m.group(2))))
                remove_stale_temps(f)
            elif f.name.startswith(".chunk-") and f.suffix == ".tmp":
                f.unlink(missing_ok=True)
        return out

    def read(self, branch: str, index: int, expect: dict[str, tuple],
             report: bool = True) -> dict[str, np.ndarray] | None:
        """The chunk's arrays, or None (reported on stderr) if it is corrupt and must be recomputed.

        InputError when the chunk is sound but belongs to a different sweep.
        """
        p = self.path(branch, index)
        try:
            data = load_npz(p, "checkpoint chunk")
            bad = [k for k, shape in expect.items() if k not in data or data[k].shape != shape]
            if "checksum" not in data or bad:
                raise CorruptFile(f"checkpoint chunk {str(p)!r} is corrupt (" + (
                    f"array {bad[0]!r} missing or of the wrong shape" if bad else "no checksum")
                    + ")")
        except CorruptFile as exc:
            if report:
                self.corrupt += 1
                sys.stderr.write(f"gearsym: {exc}; recomputing it\n")
                sys.stderr.flush()
            return None
        if "chunk_key" not in data or str(data["chunk_key"]) != self.key(branch, index):
            raise InputError(f"checkpoint chunk {str(p)!r} belongs to a different sweep "
                             "(parameters differ); delete it (or the folder) or run without --resume")
        return {k: data[k] for k in expect}

    def stored(self, branch: str, index: int, expect: dict[str, tuple]) -> StoredChunk:
        """A handle on the written chunk (branch, index)."""
        return StoredChunk(self, branch, index, expect)


# --------------------------------------------------------------------------- graceful stop

_STOP = threading.Event()


def stop_requested() -> bool:
    """True once SIGTERM arrived inside :func:`graceful_stop` (the sweep driver polls it).

    >>> stop_requested()
    False
    """
    return _STOP.is_set()


@contextlib.contextmanager
def graceful_stop() -> Iterator[None]:
    """Within this block SIGTERM asks the running sweep to stop after its current chunk.

    The sweep driver finishes and writes the chunks being computed, then raises
    :class:`~gearsym.errors.Stopped`; the CLI exits with
    :data:`~gearsym.errors.EXIT_STOPPED`.  Outside the main thread this does nothing (signals
    can only be handled there).

    >>> with graceful_stop():
    ...     stop_requested()
    False
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _STOP.clear()
    old = signal.signal(signal.SIGTERM, lambda signum, frame: _STOP.set())
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)
        _STOP.clear()
