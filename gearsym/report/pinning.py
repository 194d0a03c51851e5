"""The numeric environment ``gearsym reproduce`` runs in, so that its files do not depend on the CPU.

What can make two machines' runs differ, each checked on the development machine (an AVX2 / FMA
x86-64 without AVX-512) by ``tests/report/test_pinning.py`` on the bearing map and a chaotic
paper-model sweep, bit for bit:

* **numba's target.**  The kernels are compiled for the host CPU, and the host's instruction set
  changes bits: on the development machine (AMD EPYC, AVX2 + FMA) the host target and
  ``NUMBA_CPU_NAME=generic`` (baseline x86-64, no FMA) give the same trajectories, periods and
  Lyapunov exponents, but the bearing map's element classes differ in one cell of 384 (295 vs 294
  cells of its most frequent combination) and the continued branches of ``extra_branches.png``
  move at rounding level.  So reproduce compiles for the generic target (its own entries in
  numba's cache; measured no slower: CPU time host / generic 1.03, median of 3, on a
  200-value bifurcation with Lyapunov exponents).
* **BLAS.**  OpenBLAS picks its kernels by CPU; the engine's matrices are small (2n x 2n) and the
  Haswell and generic (``OPENBLAS_CORETYPE=Prescott``) kernels give the same bits (checked);
  nothing is pinned.
* **numpy's CPU dispatch.**  numpy picks a loop for its ufuncs (``sin``, ``cos``, ``exp`` on
  float64 arrays, which build the propagator tables) by CPU; the baseline and AVX2 loops give the
  same bits (checked), while on AVX-512 machines numpy dispatches float64 transcendental loops to
  another implementation (accurate to about 1 ulp, not bit-equal to the others), which this
  machine cannot check.  So reproduce disables numpy's AVX-512 targets
  (``NPY_DISABLE_CPU_FEATURES``).  Both variables must be set before numpy and numba are imported:
  the command sets them for itself, or re-runs itself in a child process with them when either is
  imported already.
* **the worker count.**  Every parallel map and sweep splits its values into chunks that do not
  depend on the number of workers, each chunk one batch (checked: 1 and 2 workers, same bits).
* **library versions** (numpy, SciPy, numba / llvmlite, the C library's ``libm``): not pinned;
  the Timing section of REPORT.md prints them, so a difference can be traced.
"""

from __future__ import annotations

import os
import subprocess
import sys

#: Set (to "1") in the environment of a pinned run.
PIN_MARK = "GEARSYM_REPRODUCE_PINNED"
NPY_VAR = "NPY_DISABLE_CPU_FEATURES"
NUMBA_VAR = "NUMBA_CPU_NAME"

_PROBE = ("import numpy\n"
          "try:\n"
          "    from numpy._core import _multiarray_umath as m\n"
          "except ImportError:\n"
          "    from numpy.core import _multiarray_umath as m\n"
          "print(' '.join(m.__cpu_dispatch__))\n")


def avx512_targets() -> list[str]:
    """numpy's AVX-512 dispatch targets of this build (names differ between numpy versions:
    ``X86_V4 AVX512_ICL ...`` in numpy 2, ``AVX512F AVX512_SKX ...`` in 1.26), read in a child
    interpreter so that this process's numpy, if any, is not involved."""
    env = {k: v for k, v in os.environ.items() if k != NPY_VAR}
    out = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True,
                         check=True).stdout.split()
    return [t for t in out if "AVX512" in t or t == "X86_V4"]


def pinned_environment(base: dict[str, str] | None = None) -> dict[str, str]:
    """``base`` (default: this process's environment) with numba's generic target, numpy's
    AVX-512 targets disabled (added to any the user disabled) and :data:`PIN_MARK` set."""
    env = dict(os.environ if base is None else base)
    have = env.get(NPY_VAR, "").split()
    env[NPY_VAR] = " ".join(dict.fromkeys(have + avx512_targets()))
    env[NUMBA_VAR] = "generic"
    env.pop("NUMBA_CPU_FEATURES", None)  # generic means numba's baseline feature set
    env[PIN_MARK] = "1"
    return env


def is_pinned(env: dict[str, str] | None = None) -> bool:
    """True when this process runs in the pinned environment."""
    return (os.environ if env is None else env).get(PIN_MARK) == "1"


def run_pinned(argv: list[str]) -> int | None:
    """Make the running ``gearsym`` command (``argv`` without the program name) run pinned.

    Already pinned: None (go on).  Neither numpy nor numba imported yet: the variables are set in
    this process and None is returned (go on).  Else the command runs again in a child process with the pinned
    environment; its standard output is copied to ``sys.stdout`` (standard error is shared) and its
    exit status returned.
    """
    if is_pinned():
        return None
    env = pinned_environment()
    if "numpy" not in sys.modules and "numba" not in sys.modules:
        os.environ.pop("NUMBA_CPU_FEATURES", None)
        os.environ.update({NPY_VAR: env[NPY_VAR], NUMBA_VAR: "generic", PIN_MARK: "1"})
        return None
    sys.stdout.flush()
    sys.stderr.flush()
    child = subprocess.run([sys.executable, "-m", "gearsym", *argv], env=env,
                           stdout=subprocess.PIPE, text=True)
    sys.stdout.write(child.stdout)
    return child.returncode


def report_lines() -> list[str]:
    """The REPORT's paragraph on the environment of this run (from this process's variables)."""
    if is_pinned():
        disabled = os.environ.get(NPY_VAR, "").strip() or "none"
        state = (f"this run was pinned: `{NUMBA_VAR}={os.environ.get(NUMBA_VAR)}`, "
                 f"`{NPY_VAR}={disabled}`")
    else:
        state = ("this run was **not** pinned (the Python function `reproduce` was called in a "
                 "process that had imported numpy); `gearsym reproduce` pins itself")
    return [
        "What can make two machines' runs of `gearsym reproduce` differ, and what is done about "
        "it (the Timing section aside; `gearsym/report/pinning.py`, `tests/report/test_pinning.py`): "
        "numba's target CPU (compiled for an AVX2 + FMA host instead of the baseline x86-64, the "
        "bearing map below puts one cell of 384 in another class combination and the continued "
        "branches of `extra_branches.png` move at rounding level; the command compiles for the "
        "generic target); OpenBLAS's kernels (the generic and the Haswell kernels give the same bits on the "
        "development machine, AVX2 without AVX-512); the worker "
        "count (every parallel sweep is chunked independently of it: 1 and 2 workers give the "
        "same bits); numpy's loops for float64 transcendental functions, chosen by CPU (the "
        "baseline and AVX2 loops give the same bits; the AVX-512 loops are another "
        "implementation, not bit-equal and not checkable on that machine, so the command "
        "disables them); and the library versions, not pinned and printed in the Timing "
        f"section; {state}.",
    ]


def versions() -> dict[str, str]:
    """The versions a difference between two machines' runs can come from."""
    import platform

    import llvmlite
    import numba
    import numpy
    import scipy
    import sympy

    libc = " ".join(platform.libc_ver()) or "unknown"
    return {"python": platform.python_version(), "numpy": numpy.__version__,
            "scipy": scipy.__version__, "numba": numba.__version__,
            "llvmlite": llvmlite.__version__, "sympy": sympy.__version__, "libc": libc,
            "machine": platform.machine()}
