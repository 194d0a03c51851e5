"""Faults injected on purpose (issue 14), each ending with the bytes of an uninterrupted run.

* SIGKILL at random points of a sweep (several seeds), then ``--resume``;
* SIGTERM: a graceful stop after the chunk being computed, exit status 143, then ``--resume``;
* a file-size limit (RLIMIT_FSIZE, the stand-in for a full disk) hit while writing the result:
  one-line error, exit 1, no partial file, ``--resume`` finishes;
* a Dask worker killed mid-sweep on a LocalCluster: the sweep completes with the same bytes;
* chunk files truncated, bit-flipped, emptied or rewritten with a wrong array between runs:
  each detected (one line on stderr), recomputed, never loaded.

The truth every case is compared with is an uninterrupted in-process run of the same sweep; the
arrays of the result file are compared byte for byte (dtype, shape and bytes).  With
``GEARSYM_FAULT_LEDGER=FILE`` the module appends one JSON line per case (faults injected, runs
resumed, bytes compared, points lost) to FILE, for the issue's closing figures.
"""

import contextlib
import importlib.util
import io
import json
import os
import random
import resource
import signal
import subprocess
import sys
import threading
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

from gearsym import GearParams
from gearsym.numeric.sweeps.storage import load_npz
from gearsym.numeric.sweeps.sweep import bifurcation_sweep

HAVE_DASK = importlib.util.find_spec("distributed") is not None

# 12 chunks of 2 values, about 0.1 s of computing each: long enough to be hit mid-run.
VALUES = np.linspace(0.05, 0.1, 24)
TRANSIENT, RECORD, CHUNK = 5000, 40, 2
OPTS = ["--param", "f_av", "--from", "0.05", "--to", "0.1", "--num", str(VALUES.size),
        "--transient", str(TRANSIENT), "--record", str(RECORD), "--chunk-size", str(CHUNK)]
N_CHUNKS = VALUES.size // CHUNK
DATA = ("values", "points", "direction", "status", "period", "motion")
ENV = dict(os.environ, PYTHONWARNINGS="error")
LEDGER: list[dict] = []


# all of this module's tests run on one pytest-xdist worker (--dist loadgroup), so that
# the module-scoped fixture `reference` is computed once, not once per worker
pytestmark = pytest.mark.xdist_group("fault/test_fault_injection")


@pytest.fixture(scope="module")
def reference():
    """The uninterrupted run (in process), the truth of every case."""
    return bifurcation_sweep(GearParams(), "f_av", VALUES, transient=TRANSIENT, record=RECORD,
                             chunk_size=CHUNK)


@pytest.fixture(scope="module", autouse=True)
def _ledger():
    yield
    path = os.environ.get("GEARSYM_FAULT_LEDGER")
    if path:
        with open(path, "a") as fh:
            for row in LEDGER:
                fh.write(json.dumps(row) + "\n")


def _cmd(out, *extra):
    return [sys.executable, "-m", "gearsym", "bifurcation", *OPTS, "--out", str(out), *extra]


def _chunks(out):
    d = Path(str(out) + ".chunks")
    return sorted(d.glob("chunk-*.npz")) if d.is_dir() else []


def _temps(folder):
    return sorted(p.name for p in Path(folder).rglob("*.tmp"))


def _same_bytes(got, ref):
    """Assert each result array equals the reference's in dtype, shape and bytes; count the bytes."""
    compared = 0
    for k in DATA:
        a, b = np.asarray(got[k] if isinstance(got, dict) else getattr(got, k)), np.asarray(getattr(ref, k))
        assert a.dtype == b.dtype and a.shape == b.shape, k
        assert a.tobytes() == b.tobytes(), k
        compared += a.nbytes
    return compared


def _compare(result, ref, case, faults, resumed):
    """Byte-for-byte comparison of a result (file or Sweep) with the reference; records the ledger."""
    got = load_npz(result, "result") if isinstance(result, Path) else result  # verifies the checksum
    compared = _same_bytes(got, ref)
    points = got["points"] if isinstance(got, dict) else got.points
    lost = sum(points[i].tobytes() != ref.points[i].tobytes() for i in range(ref.values.size))
    assert lost == 0
    LEDGER.append({"case": case, "faults": faults, "resumed": resumed, "bytes": compared,
                   "points_lost": lost})


def _resume(out):
    """``gearsym bifurcation ... --resume`` (in this process: the state that matters is on disk)."""
    from gearsym.cli import main

    so, se = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(so), contextlib.redirect_stderr(se):
        rc = main(_cmd(out, "--resume", "--json")[3:])
    assert rc == 0, se.getvalue()
    return json.loads(so.getvalue())["chunks"]


def _wait_for_chunks(proc, out, n, timeout=60.0):
    deadline = time.monotonic() + timeout
    while len(_chunks(out)) < n:
        if proc.poll() is not None:
            pytest.fail(f"the sweep ended before the fault: {proc.stderr.read()!r}")
        if time.monotonic() > deadline:
            pytest.fail("the sweep wrote no chunks in time")
        time.sleep(0.005)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_sigkill_at_a_random_point_then_resume(tmp_path, reference, seed):
    rng = random.Random(seed)
    out = tmp_path / "k.npz"
    after = rng.randrange(0, N_CHUNKS - 1)  # chunks on disk before the kill ...
    delay = rng.uniform(0.0, 0.1)  # ... plus a random part of the next chunk (or of the startup)
    proc = subprocess.Popen(_cmd(out), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=ENV)
    try:
        _wait_for_chunks(proc, out, after)
        time.sleep(delay)
        assert proc.poll() is None, "finished before it was killed"
        proc.send_signal(signal.SIGKILL)
        assert proc.wait(10) == -signal.SIGKILL
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.stderr.close()
    on_disk = len(_chunks(out))
    chunks = _resume(out)
    # every chunk that was complete on disk is reused (a killed write leaves only a temp file)
    assert chunks["chunks_resumed"] == on_disk
    assert chunks["chunks_resumed"] + chunks["chunks_computed"] == N_CHUNKS
    assert _temps(tmp_path) == [] and not Path(str(out) + ".chunks").exists()
    _compare(out, reference, f"sigkill seed {seed} after {on_disk} chunks", 1, 1)


def test_sigterm_stops_after_the_current_chunk_then_resume(tmp_path, reference):
    out = tmp_path / "t.npz"
    proc = subprocess.Popen(_cmd(out), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            env=ENV, text=True)
    try:
        _wait_for_chunks(proc, out, 2)
        at_signal = len(_chunks(out))
        proc.send_signal(signal.SIGTERM)
        rc = proc.wait(30)
        err = proc.stderr.read()
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.stderr.close()
    assert rc == 143, err
    assert len(err.strip().splitlines()) == 1 and "stopped by SIGTERM" in err and "--resume" in err
    written = _chunks(out)
    # the chunk being computed when the signal came is finished and written, nothing more
    assert at_signal <= len(written) <= at_signal + 1 < N_CHUNKS
    for f in written:
        load_npz(f, "chunk")  # complete and sound
    assert _temps(tmp_path) == [] and not out.exists()
    chunks = _resume(out)
    assert chunks["chunks_resumed"] == len(written)
    _compare(out, reference, "sigterm", 1, 1)


def _limit_file_size(limit):
    def preexec():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return preexec


def test_file_size_limit_while_writing_then_resume(tmp_path, reference):
    out = tmp_path / "f.npz"
    chunk_bytes = 4096  # a chunk file is about 3 KiB, the result file about 20 KiB
    res = subprocess.run(_cmd(out), capture_output=True, text=True, env=ENV, timeout=120,
                         preexec_fn=_limit_file_size(2 * chunk_bytes))
    assert res.returncode == 1, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "f.npz" in lines[0] and "File too large" in lines[0]
    assert "Traceback" not in res.stderr
    assert not out.exists() and _temps(tmp_path) == []  # no partial result, no temp file
    assert len(_chunks(out)) == N_CHUNKS and all(f.stat().st_size < 2 * chunk_bytes
                                                 for f in _chunks(out))
    chunks = _resume(out)
    assert chunks["chunks_resumed"] == N_CHUNKS and chunks["chunks_computed"] == 0
    _compare(out, reference, "file-size limit", 1, 1)


@pytest.mark.skipif(not HAVE_DASK, reason="dask.distributed not installed")
def test_dask_worker_killed_mid_sweep(tmp_path):
    from distributed import Client, LocalCluster

    vals = np.linspace(0.05, 0.1, 8)
    kw = dict(transient=12000, record=RECORD, chunk_size=1)
    ref = bifurcation_sweep(GearParams(), "f_av", vals, **kw)
    ck = tmp_path / "ck"
    box: dict = {}
    # the scheduler's HTTP server on a free loopback port: with dashboard_address=None it
    # takes 8787, and a second cluster at the same time (another pytest-xdist worker's)
    # finds it in use and warns, an error here
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address="127.0.0.1:0",
                      scheduler_kwargs={"dashboard": False}) as cluster, Client(cluster) as client:
        pids = client.run(os.getpid)

        def sweep():
            try:
                box["s"] = bifurcation_sweep(GearParams(), "f_av", vals, executor=client.get_executor(),
                                             checkpoint_dir=ck, **kw)
            except BaseException as exc:  # pragma: no cover - reported below
                box["error"] = exc

        t = threading.Thread(target=sweep)
        t.start()
        deadline = time.monotonic() + 90
        while not list(ck.glob("chunk-*.npz")) and time.monotonic() < deadline:
            time.sleep(0.005)
        done_at_kill = len(list(ck.glob("chunk-*.npz")))
        victim = sorted(pids.values())[0]
        os.kill(victim, signal.SIGKILL)
        t.join(120)
    assert not t.is_alive() and "error" not in box, box.get("error")
    assert 1 <= done_at_kill < vals.size
    s = box["s"]
    assert s.meta["timing"]["chunks_computed"] == vals.size
    _compare(s, ref, f"dask worker killed after {done_at_kill} chunks", 1, 0)


def _truncate(p):
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])


def _flip(p):
    raw = bytearray(p.read_bytes())
    raw[len(raw) // 2] ^= 0x04
    p.write_bytes(bytes(raw))


def _empty(p):
    p.write_bytes(b"")


def _wrong_array(p):
    """A valid archive (zip CRCs right) whose points differ by one ulp from what was computed."""
    with np.load(p, allow_pickle=False) as z:
        data = {k: z[k] for k in z.files}
    data["points"] = data["points"].copy()
    data["points"][0, 0, 0] = np.nextafter(data["points"][0, 0, 0], np.inf)
    p.unlink()
    with zipfile.ZipFile(p, "w") as zf:
        for k, a in data.items():
            with zf.open(f"{k}.npy", "w") as fh:
                np.lib.format.write_array(fh, a, allow_pickle=False)


@pytest.mark.parametrize("mode", ["independent", "up"])
def test_damaged_chunks_are_detected_and_recomputed(tmp_path, capfd, mode):
    kw = dict(transient=TRANSIENT // 8, record=RECORD, chunk_size=CHUNK, sweep=mode)
    ref = bifurcation_sweep(GearParams(), "f_av", VALUES, **kw)
    ck = tmp_path / "ck"
    bifurcation_sweep(GearParams(), "f_av", VALUES, checkpoint_dir=ck, **kw)
    files = sorted(ck.glob("chunk-*.npz"))
    assert len(files) == N_CHUNKS
    damage = {files[1]: _truncate, files[4]: _flip, files[6]: _empty, files[9]: _wrong_array}
    for f, fn in damage.items():
        fn(f)
    capfd.readouterr()
    s = bifurcation_sweep(GearParams(), "f_av", VALUES, checkpoint_dir=ck, resume=True, **kw)
    err = capfd.readouterr().err.strip().splitlines()
    t = s.meta["timing"]
    if mode == "independent":  # each damaged chunk is reported and recomputed; the rest reused
        assert len(err) == 4 and t["chunks_corrupt"] == 4
        assert [Path(line.split("'")[1]) for line in err] == list(damage)
        assert (t["chunks_resumed"], t["chunks_computed"]) == (N_CHUNKS - 4, 4)
    else:  # a branch continues from its first damaged chunk, which is reported
        assert len(err) == 1 and files[1].name in err[0] and t["chunks_corrupt"] == 1
        assert (t["chunks_resumed"], t["chunks_computed"]) == (1, N_CHUNKS - 1)
    assert all("corrupt" in line and "recomputing" in line for line in err)
    _compare(s, ref, f"damaged chunks ({mode})", 4, 1)
