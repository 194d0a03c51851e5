"""Nothing gearsym writes at run time goes inside the installed package (issue: the README's two
Quick start commands broke each other).

A non-editable install into a temporary virtual environment (no network: ``--no-build-isolation``
and ``--no-deps``, this interpreter's packages made visible by a ``.pth`` file), one command that
compiles the kernels, and then: not one file added under the installed ``gearsym/``, numba's
cache files in ``$GEARSYM_CACHE_DIR/numba``, and the console entry still imports.
"""

from __future__ import annotations

import os
import shutil
import site
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _tree(path: Path) -> set[str]:
    return {str(p.relative_to(path)) for p in path.rglob("*") if p.is_file()}


# all of this module's tests run on one pytest-xdist worker (--dist loadgroup), so that
# the module-scoped fixture `installed` is computed once, not once per worker
pytestmark = pytest.mark.xdist_group("install/test_cache_outside_package")


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("install")
    src = tmp / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    shutil.copytree(ROOT / "gearsym", src / "gearsym",
                    ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    py = venv / ("Scripts/python.exe" if os.name == "nt" else "bin/python")
    purelib = Path(subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                                  check=True, capture_output=True, text=True).stdout.strip())
    outer = [*site.getsitepackages(), sysconfig.get_path("purelib")]
    (purelib / "_outer_packages.pth").write_text("\n".join(dict.fromkeys(outer)) + "\n")
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "NUMBA_CACHE_DIR", "GEARSYM_CACHE_DIR", "PYTHONDONTWRITEBYTECODE")}
    env["GEARSYM_CACHE_DIR"] = str(tmp / "cache")
    r = subprocess.run([str(py), "-m", "pip", "install", "--no-deps", "--no-build-isolation",
                        "--no-index", "--ignore-installed", "-q", str(src)],
                       cwd=tmp, env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    pkg = purelib / "gearsym"
    assert (pkg / "__init__.py").is_file()
    return {"tmp": tmp, "py": py, "env": env, "pkg": pkg, "before": _tree(pkg)}


def test_compiling_the_kernels_adds_no_file_inside_the_installed_package(installed):
    tmp, py, env, pkg = installed["tmp"], installed["py"], installed["env"], installed["pkg"]
    r = subprocess.run([str(py), "-m", "gearsym", "simulate", "--periods", "3", "--transient", "0",
                        "--json"], cwd=tmp, env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    added = _tree(pkg) - installed["before"]
    assert added == set(), f"written inside the installed package: {sorted(added)}"
    numba_files = _tree(tmp / "cache" / "numba")
    assert any(f.endswith(".nbi") for f in numba_files) and any(f.endswith(".nbc") for f in numba_files)
    assert (tmp / "cache").stat().st_mode & 0o077 == 0  # user-only
    v = subprocess.run([str(py), "-m", "gearsym", "--version"], cwd=tmp, env=env,
                       capture_output=True, text=True)
    assert v.returncode == 0 and v.stdout.startswith("gearsym "), v.stderr
