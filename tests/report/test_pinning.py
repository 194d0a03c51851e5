"""reproduce's numbers do not depend on numpy's dispatch, BLAS's kernels or the worker count, and its
environment pins numba's target (gearsym/report/pinning.py): each source switched in a child
interpreter, the bits and classes of a bearing map and of a chaotic paper-model sweep with its
Lyapunov exponents compared."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import warnings

import numpy as np
import pytest

from gearsym.report import pinning

WORK = r"""
import hashlib, json, sys
import numpy as np
from gearsym.report import bearing_section as BS
from gearsym.numeric.bench import bearing_model
from gearsym.numeric.sweeps.sweep import bifurcation_sweep, map2d
from gearsym.params import GearParams

def digest(*arrays):
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()

S = BS.QUICK
m = map2d(bearing_model(), "f_av", np.linspace(*BS.FAV, 6), "omega", np.linspace(*BS.OMEGA, 3),
          periods=20, transient=30)
executor = None
if len(sys.argv) > 1:
    import concurrent.futures as cf
    executor = cf.ProcessPoolExecutor(int(sys.argv[1]))
s = bifurcation_sweep(GearParams(), "f_av", np.linspace(0.2, 0.3, 8), transient=100, record=30,
                      lyapunov=True, executor=executor, chunk_size=3)
classes = [str(c) for c in np.ravel(m.motion)] + [str(c) for c in np.ravel(m.element_motion)]
print(json.dumps({"map": digest(m.period, m.largest, m.lyapunov, m.status.astype(str)), "classes": classes,
                  "sweep": digest(s.points, s.lyapunov), "sweep_classes": [str(c) for c in s.motion]}))
"""


def _run(env_extra: dict[str, str], *args: str) -> dict:
    env = {k: v for k, v in os.environ.items()
           if k not in ("NUMBA_CPU_NAME", "NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE")}
    env.update(env_extra)
    r = subprocess.run([sys.executable, "-c", WORK, *args], env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def _dispatch_targets() -> list[str]:
    try:
        from numpy._core import _multiarray_umath as m
    except ImportError:  # numpy < 2
        from numpy.core import _multiarray_umath as m
    return list(m.__cpu_dispatch__)


# all of this module's tests run on one pytest-xdist worker (--dist loadgroup), so that
# the module-scoped fixture `reference` is computed once, not once per worker
pytestmark = pytest.mark.xdist_group("report/test_pinning")


@pytest.fixture(scope="module")
def reference():
    return _run({})


def test_numpy_baseline_loops_give_the_same_bits(reference):
    targets = _dispatch_targets()
    if not targets:
        pytest.skip("this numpy build dispatches nothing beyond its baseline")
    assert _run({"NPY_DISABLE_CPU_FEATURES": " ".join(targets)}) == reference


def test_generic_blas_kernels_give_the_same_bits(reference):
    assert _run({"OPENBLAS_CORETYPE": "Prescott"}) == reference


def test_one_and_two_workers_give_the_same_bits(reference):
    one, two = _run({}, "1"), _run({}, "2")
    assert one == two and one == reference


def test_the_pinned_environment_disables_exactly_the_avx512_targets():
    env = pinning.pinned_environment({"NPY_DISABLE_CPU_FEATURES": "", "NUMBA_CPU_FEATURES": "+avx2"})
    want = [t for t in _dispatch_targets() if "AVX512" in t or t == "X86_V4"]
    assert env["NPY_DISABLE_CPU_FEATURES"].split() == want and pinning.is_pinned(env)
    # numba compiles for the baseline x86-64 (the host's FMA changes a bearing-map cell's class)
    assert env["NUMBA_CPU_NAME"] == "generic" and "NUMBA_CPU_FEATURES" not in env
    # numpy accepts the variable: not one warning on import with it
    r = subprocess.run([sys.executable, "-W", "error", "-c", "import numpy"], env=env,
                       capture_output=True, text=True)
    assert r.returncode == 0 and r.stderr == "", r.stderr
    assert not pinning.is_pinned({})


def test_reproduce_runs_pinned_and_says_so(monkeypatch, tmp_path, capsys):
    """The CLI re-runs itself pinned when numpy is imported already (as here); the child sees the
    mark and runs in-process."""
    calls = []

    def fake_run(cmd, env, stdout, text):
        calls.append((cmd, env))
        return subprocess.CompletedProcess(cmd, 0, stdout='{"pinned": true}\n')

    monkeypatch.delenv(pinning.PIN_MARK, raising=False)
    monkeypatch.setattr(pinning.subprocess, "run", fake_run)
    monkeypatch.setattr(pinning, "avx512_targets", lambda: ["X86_V4"])
    from gearsym.cli import main

    assert main(["reproduce", "--quick", "--out", str(tmp_path / "r")]) == 0
    (cmd, env), = calls
    assert cmd[1:] == ["-m", "gearsym", "reproduce", "--quick", "--out", str(tmp_path / "r")]
    assert env[pinning.PIN_MARK] == "1" and "X86_V4" in env["NPY_DISABLE_CPU_FEATURES"].split()
    assert capsys.readouterr().out == '{"pinned": true}\n'
    assert not (tmp_path / "r" / "REPORT.md").exists()  # the parent computed nothing
