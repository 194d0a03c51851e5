"""The on-disk store of compiled models (issue 21, item 4: "compiled once").

A warm command needs no SymPy, gives the bits a cold derivation gives, and an entry that is
corrupt, of another version or not the user's is rebuilt, never used; two processes filling one
entry both get a correct one.
"""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from gearsym import store as stored
from gearsym.store import parts

PAPER = {"builder": "gear", "args": {}}


@pytest.fixture(autouse=True)
def _process_caches_put_back():
    """The tests empty this process's memos (the store's, the compiled models', the propagator
    tables') to act as a fresh process would; each memo is put back as it was afterwards, so the
    tests after these do not derive again with SymPy what the process had compiled already, nor
    depend on whether they run after or before this module (on one pytest-xdist worker or
    another)."""
    from gearsym import codegen
    from gearsym.numeric.engine import propagator

    saved = [(d, dict(d)) for d in (stored._MEMO, codegen._CACHE, propagator._TABLES)]
    yield
    for d, items in saved:
        d.clear()
        d.update(items)


def _cli(argv: list[str], cache: Path, check_sympy: bool = False) -> subprocess.CompletedProcess:
    """``gearsym ARGV`` in a fresh interpreter with GEARSYM_CACHE_DIR=cache; with ``check_sympy``
    the last stdout line says whether SymPy was imported."""
    code = ("import sys\nfrom gearsym.cli import main\nrc = main(sys.argv[1:])\n"
            + ("print('SYMPY', 'sympy' in sys.modules)\n" if check_sympy else "")
            + "raise SystemExit(rc)")
    env = {**os.environ, "GEARSYM_CACHE_DIR": str(cache)}
    env.pop("NUMBA_CACHE_DIR", None)
    if "NUMBA_CACHE_DIR" in os.environ:  # keep numba's compiled kernels: this is about the models
        env["NUMBA_CACHE_DIR"] = os.environ["NUMBA_CACHE_DIR"]
    else:
        from gearsym.cache import numba_cache_dir

        env["NUMBA_CACHE_DIR"] = str(numba_cache_dir())
    return subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True,
                          env=env, timeout=900)


def test_warm_orbit_imports_no_sympy_and_gives_the_cold_bits(tmp_path):
    argv = ["orbit", "--f-av", "0.1", "--json"]
    cold = _cli(argv, tmp_path, check_sympy=True)
    assert cold.returncode == 0, cold.stderr
    assert cold.stdout.splitlines()[-1] == "SYMPY True"  # derived: SymPy ran
    entries = list((tmp_path / "models").glob("*.json"))
    assert len(entries) == 1
    warm = _cli(argv, tmp_path, check_sympy=True)
    assert warm.returncode == 0, warm.stderr
    assert warm.stdout.splitlines()[-1] == "SYMPY False"
    # the result of the cache hit is the cold derivation's, bit for bit (every printed digit)
    assert warm.stdout.splitlines()[:-1] == cold.stdout.splitlines()[:-1]
    orbit = json.loads("\n".join(warm.stdout.splitlines()[:-1]))
    assert orbit["converged"] and orbit["motion"] == "single-sided"
    sim = ["simulate", "--f-av", "0.1", "--periods", "20", "--json"]
    a, b = _cli(sim, tmp_path, check_sympy=True), _cli(sim, tmp_path / "fresh")
    assert a.returncode == 0 and b.returncode == 0, (a.stderr, b.stderr)
    assert a.stdout.splitlines()[-1] == "SYMPY False"
    assert a.stdout.splitlines()[:-1] == b.stdout.splitlines()


def test_entry_is_user_only(tmp_path, monkeypatch):
    monkeypatch.setenv("GEARSYM_CACHE_DIR", str(tmp_path))
    stored._MEMO.clear()
    stored.paper_structure()
    path = stored.entry_path(PAPER)
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert stat.S_IMODE(path.parent.stat().st_mode) == 0o700
    assert not list(path.parent.glob(".tmp-*"))
    doc = json.loads(path.read_text())
    assert set(doc) == {"versions", "spec", "payload", "checksum"}
    assert doc["versions"]["sympy"] == __import__("sympy").__version__


@pytest.fixture
def filled(tmp_path, monkeypatch):
    """A cache with the paper's entry; a counter of the derivations (calls of the builder)."""
    monkeypatch.setenv("GEARSYM_CACHE_DIR", str(tmp_path))
    stored._MEMO.clear()
    stored.paper_structure()
    good = stored.read_entry(PAPER)
    assert good is not None
    built = []
    real = parts.structure_payload
    monkeypatch.setattr(parts, "structure_payload", lambda *a: built.append(1) or real(*a))
    stored._MEMO.clear()
    return stored.entry_path(PAPER), good, built


def _restored_result(s):
    """A simulation of the paper model on structure ``s``, compiled from the entry when ``s`` is
    a restored one (the code cache emptied first)."""
    from gearsym import codegen
    from gearsym.model.spec import Model
    from gearsym.numeric.engine import propagator
    from gearsym.numeric.engine.flow import simulate

    codegen._CACHE.clear()
    propagator._TABLES.clear()
    tr = simulate(Model(s, (0.024, 0.06, 0.61, 0.25, 0.1, 0.0)), (0.0, 0.0), transient=10, periods=10)
    return tr.poincare.tobytes(), tr.crossings.tobytes(), tr.motion, tr.mapping


def test_a_valid_entry_is_used(filled):
    _, good, built = filled
    s = stored.paper_structure()
    assert built == [] and s.__dict__.get("_stored") == good


def test_corrupt_entry_is_rebuilt_and_gives_the_uncached_result(filled):
    path, good, built = filled
    raw = bytearray(path.read_bytes())
    i = raw.index(b"_lambdifygenerated") + 2  # inside generated code: still valid JSON
    raw[i] ^= 0x01
    path.write_bytes(bytes(raw))
    assert stored.read_entry(PAPER) is None
    s = stored.paper_structure()
    assert built == [1]
    assert stored.read_entry(PAPER) == good  # written again, whole
    from gearsym.model.gear import gear_structure

    stored._MEMO.clear()
    restored = stored.paper_structure()
    assert "_stored" in restored.__dict__
    assert _restored_result(restored) == _restored_result(gear_structure()) == _restored_result(s)


def test_truncated_entry_is_rebuilt(filled):
    path, good, built = filled
    path.write_bytes(path.read_bytes()[:100])
    stored.paper_structure()
    assert built == [1] and stored.read_entry(PAPER) == good


def test_entry_of_another_version_is_rebuilt(filled):
    path, good, built = filled
    doc = json.loads(path.read_text())
    doc["versions"]["gearsym"] = "0.0.0-other"  # checksum of the payload still right
    path.write_text(json.dumps(doc))
    assert stored.read_entry(PAPER) is None
    stored.paper_structure()
    assert built == [1] and stored.read_entry(PAPER) == good


def test_entry_not_owned_by_the_user_is_rebuilt(filled, monkeypatch):
    path, good, built = filled
    monkeypatch.setattr(os, "getuid", lambda: os.stat(path).st_uid + 1)
    assert stored.read_entry(PAPER) is None
    stored.paper_structure()
    assert built == [1]


def test_entry_writable_by_others_is_rebuilt(filled):
    path, good, built = filled
    path.chmod(0o666)
    assert stored.read_entry(PAPER) is None
    stored.paper_structure()
    assert built == [1]
    assert stat.S_IMODE(path.stat().st_mode) == 0o600 and stored.read_entry(PAPER) == good


def test_two_processes_fill_one_entry(tmp_path):
    argv = ["orbit", "--f-av", "0.1", "--json"]
    code = "import sys\nfrom gearsym.cli import main\nraise SystemExit(main(sys.argv[1:]))"
    env = {**os.environ, "GEARSYM_CACHE_DIR": str(tmp_path)}
    from gearsym.cache import numba_cache_dir

    env["NUMBA_CACHE_DIR"] = os.environ.get("NUMBA_CACHE_DIR") or str(numba_cache_dir())
    procs = [subprocess.Popen([sys.executable, "-c", code, *argv], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True, env=env) for _ in range(2)]
    outs = [p.communicate(timeout=900) for p in procs]
    assert all(p.returncode == 0 for p in procs), [o[1] for o in outs]
    assert outs[0][0] == outs[1][0]
    assert not list((tmp_path / "models").glob(".tmp-*"))
    again = _cli(argv, tmp_path, check_sympy=True)
    assert again.stdout.splitlines()[-1] == "SYMPY False"
    assert again.stdout.splitlines()[:-1] == outs[0][0].splitlines()


def test_bearing_orbit_warm_needs_no_sympy(tmp_path):
    argv = ["orbit", "--config", str(Path(stored.__file__).parent.parent / "examples"
                                     / "bearing_clearance.toml"), "--json"]
    cold = _cli(argv, tmp_path)
    assert cold.returncode in (0, 3), cold.stderr
    warm = _cli(argv, tmp_path, check_sympy=True)
    assert warm.stdout.splitlines()[-1] == "SYMPY False", warm.stderr
    assert warm.stdout.splitlines()[:-1] == cold.stdout.splitlines()


def test_first_run_says_what_it_does_on_a_terminal_only(tmp_path):
    """The first run names the derivation on stderr when stderr is a terminal; a warm run and a
    run into a pipe say nothing; stdout (``--json``) carries only the result."""
    import pty

    def run(cache: Path) -> tuple[str, str]:
        master, slave = pty.openpty()
        # numba's cache of this test alone: a cache shared with the other workers' processes,
        # compiling beside it, once made the warm run announce a compilation (CI, stop 28)
        env = {**os.environ, "GEARSYM_CACHE_DIR": str(cache), "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
        p = subprocess.Popen([sys.executable, "-m", "gearsym", "orbit", "--json"], stdout=subprocess.PIPE,
                             stderr=slave, text=True, env=env)
        os.close(slave)
        err = b""
        while True:
            try:
                chunk = os.read(master, 4096)
            except OSError:
                break
            if not chunk:
                break
            err += chunk
        out, _ = p.communicate(timeout=900)
        os.close(master)
        return out, err.decode()

    out, err = run(tmp_path)
    assert "deriving model paper with SymPy (first run of this model)..." in err
    assert "compiling the numba kernels" in err
    json.loads(out)
    out2, err2 = run(tmp_path)
    assert "deriving" not in err2 and "compiling" not in err2 and out2 == out
    piped = _cli(["orbit", "--json"], tmp_path / "other")
    assert "deriving" not in piped.stderr


def test_a_restored_model_sent_to_another_process_needs_no_sympy(tmp_path, monkeypatch):
    """A process pool's worker receives the model pickled: it restores its checks and compiled
    code from the entry it carries, with SymPy blocked there, and gives the same numbers."""
    import pickle

    monkeypatch.setenv("GEARSYM_CACHE_DIR", str(tmp_path))
    stored._MEMO.clear()
    stored.paper_structure()
    stored._MEMO.clear()
    from gearsym.model.spec import Model

    m = Model(stored.paper_structure(), (0.024, 0.06, 0.61, 0.25, 0.1, 0.0))
    assert "_stored" in m.structure.__dict__
    (tmp_path / "m.pkl").write_bytes(pickle.dumps(m))  # this test's own file
    code = ("import sys, pickle\n"
            "class Block:\n"
            "    def find_spec(self, name, path=None, target=None):\n"
            "        if name == 'sympy': raise ImportError('sympy blocked')\n"
            "sys.meta_path.insert(0, Block())\n"
            "from gearsym.numeric.engine.flow import simulate\n"
            f"m = pickle.loads(open({str(tmp_path / 'm.pkl')!r}, 'rb').read())\n"
            "tr = simulate(m, (0.0, 0.0), transient=10, periods=10)\n"
            "print(tr.poincare.tobytes().hex())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=900,
                         env={**os.environ, "GEARSYM_CACHE_DIR": str(tmp_path)})
    assert out.returncode == 0, out.stderr
    from gearsym.model.gear import gear_structure
    from gearsym.numeric.engine.flow import simulate

    ref = simulate(Model(gear_structure(), m.values), (0.0, 0.0), transient=10, periods=10)
    assert out.stdout.strip() == ref.poincare.tobytes().hex()


def test_a_model_restored_from_one_cache_is_stored_in_another(tmp_path, monkeypatch, capsys):
    """A process that restored the paper's compiled model from one cache directory (here by a warm
    orbit) and then uses another still writes the entry there: a restored function carries its
    record (it has no source file to read)."""
    from gearsym import codegen
    from gearsym.cli import main

    monkeypatch.setenv("GEARSYM_CACHE_DIR", str(tmp_path / "a"))
    for _ in range(2):  # the first fills cache a, the second restores everything from it
        stored._MEMO.clear()
        codegen._CACHE.clear()
        assert main(["orbit", "--f-av", "0.08"]) == 0
    assert "_stored" in stored.paper_structure().__dict__
    monkeypatch.setenv("GEARSYM_CACHE_DIR", str(tmp_path / "b"))
    stored._MEMO.clear()
    stored.paper_structure()
    assert stored.read_entry(PAPER) is not None
    capsys.readouterr()


_UNSORTED = """\
name = "order"
coordinates = ["u"]
mass = [[2]]
omega = 0.7
parameters = {c = 0.05, a1 = 0.2}

[[element]]
name = "mesh"
direction = [1]
gap = [1.0, 0.625]
stiffness = [1.0, 0.0625]
damping = "c"
damping_when = "contact"

[[forcing]]
order = 1
amplitude = "a1"
"""

_RESTORE = """\
import json, sys, tomllib
import numpy as np
from mpmath import mp
from gearsym.codegen import compile_model
from gearsym.store import model_from_table
from gearsym.numeric.reference import precise as P
m = model_from_table(tomllib.loads(sys.argv[1]))
s = m.structure
A, _ = compile_model(s).tables(m)
with mp.workdps(30):
    ref = np.array(P.precise_tables(m).A, dtype=float)
print(json.dumps({"stored": "_stored" in s.__dict__, "parameters": list(s.parameters),
                  "symbols": [str(x) for x in s.symbols], "values": list(m.values),
                  "err": float(np.max(np.abs(A - ref)))}))
"""


def test_a_restored_table_model_keeps_its_parameter_order(tmp_path):
    """A model file whose parameters are not in alphabetical order, restored from the store in a
    fresh process: its SymPy parts (rebuilt from the entry's table) name the parameters in the
    file's order, so the compiled tables equal the SymPy tables (before: the entry's table was
    stored with sorted keys, the rebuilt structure had (omega, a1, c), the restored one
    (omega, c, a1), and c and a1 were swapped: an error of 0.075 in the damping)."""
    env = {**os.environ, "GEARSYM_CACHE_DIR": str(tmp_path)}
    runs = [subprocess.run([sys.executable, "-c", _RESTORE, _UNSORTED], capture_output=True,
                           text=True, env=env, timeout=900) for _ in range(2)]
    assert all(r.returncode == 0 for r in runs), [r.stderr for r in runs]
    cold, warm = (json.loads(r.stdout) for r in runs)
    assert not cold["stored"] and warm["stored"]  # the second process restored the entry
    for out in (cold, warm):
        assert out["parameters"] == out["symbols"] == ["omega", "c", "a1"]
        assert out["values"] == [0.7, 0.05, 0.2]
        assert out["err"] <= 1e-15


def test_tables_that_differ_in_parameter_order_have_their_own_entries(tmp_path, monkeypatch):
    import tomllib

    monkeypatch.setenv("GEARSYM_CACHE_DIR", str(tmp_path))
    stored._MEMO.clear()
    a = stored.model_from_table(tomllib.loads(_UNSORTED))
    b = stored.model_from_table(tomllib.loads(_UNSORTED.replace("{c = 0.05, a1 = 0.2}",
                                                                "{a1 = 0.2, c = 0.05}")))
    assert a.structure.parameters == ("omega", "c", "a1")
    assert b.structure.parameters == ("omega", "a1", "c")
    assert a.values == (0.7, 0.05, 0.2) and b.values == (0.7, 0.2, 0.05)
    assert len(list((tmp_path / "models").glob("*.json"))) == 2


_LOAD = """\
import sys
import gearsym as gs
m = gs.load_model(sys.argv[1])
print("_stored" in m.structure.__dict__, list(m.values))
"""


def test_load_model_reads_through_the_store(tmp_path, monkeypatch):
    """``gs.load_model`` reads a model file as the commands do, through the store: a second
    fresh process restores the model from the entry the first wrote (no SymPy derivation), with
    the same values; a file in the paper's shorthand gets the paper's entry, as a GearParams
    does (the numeric stack's import writes it), not an entry of its own."""
    env = {**os.environ, "GEARSYM_CACHE_DIR": str(tmp_path)}
    paper = tmp_path / "paper.toml"
    paper.write_text("[model]\nf_av = 0.1\nomega = 0.6\n")
    general = Path(stored.__file__).parent.parent / "examples" / "gear_general.toml"
    entries = []
    for path in (general, paper):
        runs = [subprocess.run([sys.executable, "-c", _LOAD, str(path)], capture_output=True,
                               text=True, env=env, timeout=900) for _ in range(2)]
        assert all(r.returncode == 0 for r in runs), [r.stderr for r in runs]
        (cold, cv), (warm, wv) = (r.stdout.strip().split(" ", 1) for r in runs)
        assert (cold, warm) == ("False" if path == general else "True", "True") and cv == wv
        entries.append(sorted(p.name for p in (tmp_path / "models").glob("*.json")))
    assert len(entries[0]) == 2 and entries[1] == entries[0]  # the paper's and gear_general's
    monkeypatch.setenv("GEARSYM_CACHE_DIR", str(tmp_path))
    assert stored.entry_path(PAPER).name in entries[0]
    assert json.loads(wv) == [0.024, 0.06, 0.6, 0.25, 0.1, 0.0]
