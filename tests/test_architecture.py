"""The layering of the package: the model flows down, no module reaches back up.

model/symbolic -> codegen -> numeric -> plotting -> report -> cli: a module may import only from
its own layer or the layers before it.  ``model/`` holds the model object together with its own
SymPy derivations (regions, invariants, the dimensional reduction of ``units``), so it may use
``symbolic`` and ``codegen``; nothing below the CLI may use the CLI, nothing in the engine and
analyses may use reports or plotting.  Checked on the import statements of every module (ast),
so a new upward import fails here, not in review.

The public face (``gearsym/face.py``, ``import gearsym as gs``) sits above the analyses and below
plotting; its results' ``plot`` methods import plotting inside the method, the one upward
reference, allowed by name (:data:`ALLOWED_UPWARD`).

Inside ``numeric/`` the same rule orders its four parts: ``engine`` (propagator tables, kernels,
flow) -> ``maps`` (Poincaré maps, orbits, continuation, Lyapunov, attractors) -> ``sweeps``
(diagrams, responses, executors, storage); ``reference`` (the SciPy baseline, the mpmath
reference, the peers) is an independent second method and imports none of the other three.  The
modules at ``numeric/`` top level (checks, analysis_checks, discontinuity, impacts, bench) combine
all four and may import any of them; none of the four imports them.
"""

import ast
from pathlib import Path

import pytest

import gearsym

ROOT = Path(gearsym.__file__).parent

#: Each package (first path component under gearsym/) and the packages it must not import.
FORBIDDEN = {
    "model": {"numeric", "report", "plotting", "cli"},
    "symbolic": {"numeric", "report", "plotting", "cli"},
    "codegen": {"numeric", "report", "plotting", "cli"},
    "numeric": {"report", "plotting", "cli"},
    "plotting": {"report", "cli"},
    "report": {"cli"},
    "face": {"report", "plotting", "cli"},
}

#: The upward references allowed by name: (module, function, package).  The face's results draw
#: themselves (``result.plot()``): their ``plot`` methods import the plotting layer inside the
#: method, so importing the face never loads matplotlib.
ALLOWED_UPWARD = {("face.py", "plot", "plotting")}


#: The parts of numeric/ (sub-packages) and the parts each must not import.
NUMERIC_FORBIDDEN = {
    "engine": {"maps", "sweeps", "reference"},
    "maps": {"sweeps"},
    "sweeps": set(),
    "reference": {"engine", "maps", "sweeps"},
}


def _targets(source: str, rel: tuple[str, ...]) -> set[tuple[str, ...]]:
    """Dotted paths under gearsym/ (as tuples) that the module at ``rel`` (its path parts under
    gearsym/, e.g. ``("numeric", "maps", "orbits.py")``) imports, relative imports resolved.

    ``from P import a, b`` gives ``P + (a,)`` and ``P + (b,)`` (a name may be a submodule)."""
    pkg = rel[:-1]
    out = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = list(pkg[: len(pkg) - node.level + 1])
                parts = base + (node.module.split(".") if node.module else [])
            elif node.module == "gearsym" or (node.module or "").startswith("gearsym."):
                parts = node.module.split(".")[1:]
            else:
                continue
            out |= {tuple(parts) + (a.name,) for a in node.names}
        elif isinstance(node, ast.Import):
            out |= {tuple(a.name.split(".")[1:]) for a in node.names if a.name.startswith("gearsym.")}
    return out


def _imports(path: Path) -> set[str]:
    """Absolute gearsym sub-packages imported by a module (relative imports resolved), without
    the imports :data:`ALLOWED_UPWARD` allows inside its functions of the allowed name."""
    rel = path.relative_to(ROOT).parts
    source = path.read_text()
    found = {t[0] for t in _targets(source, rel)}
    allowed = {pkg for mod, _, pkg in ALLOWED_UPWARD if mod == "/".join(rel)}
    for pkg in allowed & found:
        if not _imported_outside(source, rel, pkg, {f for m, f, p in ALLOWED_UPWARD
                                                    if m == "/".join(rel) and p == pkg}):
            found.discard(pkg)
    return found


def _imported_outside(source: str, rel: tuple[str, ...], pkg: str, functions: set[str]) -> bool:
    """Whether the module at ``rel`` imports gearsym.``pkg`` anywhere but inside a function whose
    name is in ``functions``."""
    tree = ast.parse(source)
    inside = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.name in functions:
            inside |= {id(n) for n in ast.walk(node)}
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)) and id(node) not in inside:
            if any(t[0] == pkg for t in _targets(ast.unparse(node), rel)):
                return True
    return False


def _numeric_top_level() -> set[str]:
    """The modules directly in numeric/ (the cross-checks and measurements)."""
    return {p.stem for p in (ROOT / "numeric").glob("*.py")} - {"__init__"}


def _numeric_violations(source: str, rel: tuple[str, ...]) -> list[str]:
    """The imports of the module at ``rel`` that break the order of numeric/'s parts."""
    if len(rel) < 3 or rel[0] != "numeric":
        return []
    part = rel[1]
    bad = []
    for t in sorted(_targets(source, rel)):
        if len(t) < 2 or t[0] != "numeric":
            continue
        if t[1] in NUMERIC_FORBIDDEN[part] | _numeric_top_level():
            bad.append(f"{'/'.join(rel)} (numeric.{part}) imports gearsym.numeric.{t[1]}")
    return bad


def test_no_module_imports_a_layer_above_it():
    bad = []
    for path in ROOT.rglob("*.py"):
        layer = path.relative_to(ROOT).parts[0].removesuffix(".py")
        for target in _imports(path) & FORBIDDEN.get(layer, set()):
            bad.append(f"{path.relative_to(ROOT)} imports gearsym.{target}")
    assert not bad, "\n".join(sorted(bad))


def test_the_checker_sees_an_upward_import(tmp_path):
    """The checker itself: a relative import two levels up into cli is found."""
    f = ROOT / "report" / "_probe_for_test.py"
    f.write_text("from ..cli.common import emit\n")
    try:
        assert "cli" in _imports(f)
    finally:
        f.unlink()


def test_the_allowance_is_by_name(tmp_path):
    """The face may import plotting inside a ``plot`` method, nowhere else (module level, another
    function); nothing else gets that allowance."""
    rel = ("face.py",)
    inside = "class R:\n    def plot(self):\n        from .plotting.sweep import plot_map2d\n"
    assert not _imported_outside(inside, rel, "plotting", {"plot"})
    for source in ("from .plotting.sweep import plot_map2d\n",
                   "def draw():\n    from .plotting import style\n",
                   inside + "import gearsym.plotting.style\n"):
        assert _imported_outside(source, rel, "plotting", {"plot"}), source
    assert ALLOWED_UPWARD == {("face.py", "plot", "plotting")}


def test_numeric_parts_are_the_known_ones():
    """Every sub-package of numeric/ has its place in the order (a new one must be given one)."""
    parts = {p.name for p in (ROOT / "numeric").iterdir() if (p / "__init__.py").is_file()}
    assert parts == set(NUMERIC_FORBIDDEN)


def test_numeric_parts_import_only_the_parts_before_them():
    bad = []
    for part in NUMERIC_FORBIDDEN:
        for path in (ROOT / "numeric" / part).rglob("*.py"):
            bad += _numeric_violations(path.read_text(), path.relative_to(ROOT).parts)
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("rel, source, target", [
    (("numeric", "engine", "flow.py"), "from ..maps.orbits import find_periodic_orbit\n", "maps"),
    (("numeric", "engine", "kernel.py"), "def f():\n    from ..sweeps import sweep\n", "sweeps"),
    (("numeric", "engine", "flow.py"), "from .. import reference\n", "reference"),
    (("numeric", "maps", "orbits.py"), "from gearsym.numeric.sweeps.sweep import map2d\n", "sweeps"),
    (("numeric", "reference", "baseline.py"), "from ..engine.flow import run_batch\n", "engine"),
    (("numeric", "reference", "precise.py"), "import gearsym.numeric.maps.orbits as O\n", "maps"),
    (("numeric", "reference", "peers.py"), "from gearsym.numeric import sweeps\n", "sweeps"),
    (("numeric", "sweeps", "sweep.py"), "from ..checks import numeric_checks\n", "checks"),
])
def test_the_checker_sees_a_numeric_part_reaching_up(rel, source, target):
    """The checker itself: each forbidden direction, relative or absolute, is reported."""
    assert _numeric_violations(source, rel) == [
        f"{'/'.join(rel)} (numeric.{rel[1]}) imports gearsym.numeric.{target}"]


@pytest.mark.parametrize("rel, source", [
    (("numeric", "maps", "orbits.py"), "from ..engine.flow import run_batch\n"),
    (("numeric", "maps", "grazing_orbits.py"), "from ..reference.precise import precise_flow\n"),
    (("numeric", "sweeps", "sweep.py"), "from ..maps.lyapunov import exponents_from_sums\n"),
    (("numeric", "checks.py"), "from .sweeps.sweep import map2d\nfrom .reference import baseline\n"),
    (("numeric", "engine", "flow.py"), "from ... import defaults as D\nfrom .kernel import ORDER\n"),
])
def test_the_checker_allows_the_downward_imports(rel, source):
    assert _numeric_violations(source, rel) == []
