"""The layering of the package: the model flows down, no module reaches back up.

model (data) -> symbolic (derivation) -> physical (``[gear]`` data in SI units made dimensionless by
the derivation, and the model files that carry it) -> codegen (symbolic model in, callables out) -> store (the
compiled models on disk) -> numeric (engine -> maps -> sweeps) -> verification (every check of
``gearsym verify``) -> face -> plotting -> report -> cli: a module may import only from its own
layer or the layers before it.  ``model/`` is the
model object and its forms (gear, model-file tables, trains); ``symbolic/`` derives from it (regions,
saltation, the Liouville invariant, the documents); ``codegen`` turns a symbolic model into
callables and never imports the model forms or the paper's symbols (:data:`CODEGEN_FORBIDDEN`);
the store sits above it (a restored structure carries its restorer down, and the model layer is
given the store by registration, its paper structure and its model tables, so nothing below
imports it).  Checked on the
import statements of every module (ast, module- and function-level), so a new upward import
fails here, not in review; and there is no import cycle among gearsym's modules.

The public face (``gearsym/face.py``, ``import gearsym as gs``) sits above the analyses and below
plotting; its results' ``plot`` methods import plotting inside the method, the one upward
reference, allowed by name (:data:`ALLOWED_UPWARD`).

Inside ``numeric/`` the same rule orders its four parts: ``engine`` (propagator tables, kernels,
flow) -> ``maps`` (Poincaré maps, orbits, continuation, Lyapunov, attractors) -> ``sweeps``
(diagrams, responses, executors, storage); ``reference`` (the SciPy baseline, the mpmath
reference, the peers) is an independent second method and imports none of the other three.  The
module at ``numeric/`` top level (impacts) and the ``bench`` package combine all four and may
import any of them; none of the four imports them.  The checks of all of them sit in the
verification layer above (``gearsym/verification/``), which nothing below imports.
"""

import ast
import shutil
import sys
from pathlib import Path

import pytest

import gearsym

ROOT = Path(gearsym.__file__).parent

#: Each package (first path component under gearsym/) and the packages it must not import.
#: The layers from the bottom up; each must not import any layer after it.
LAYERS = ("model", "symbolic", "physical", "codegen", "store", "numeric", "verification", "face", "plotting",
          "report", "cli")
FORBIDDEN = {layer: set(LAYERS[i + 1:]) for i, layer in enumerate(LAYERS)}
#: plotting draws results and may not use the face (the face's ``plot`` methods use plotting)
FORBIDDEN["plotting"] |= {"face"}

#: Modules codegen must not import (beyond the layers above it): the model forms and the paper's
#: symbols; it takes a symbolic model (:func:`gearsym.codegen.generate`).
CODEGEN_FORBIDDEN = {("model", "gear"), ("model", "toml"), ("model", "trains"), ("physical", "files"),
                     ("physical", "scaling"), ("physical", "units"), ("symbolic", "paper")}

#: The upward references allowed by name: (module, function, package), each with its reason.
#: The face's results draw themselves (``result.plot()``): their ``plot`` methods import the
#: plotting layer inside the method, so importing the face never loads matplotlib.
ALLOWED_UPWARD = {("face.py", "plot", "plotting")}


#: The parts of numeric/ (sub-packages) and the parts each must not import.
NUMERIC_FORBIDDEN = {
    "engine": {"maps", "sweeps", "reference", "bench"},
    "maps": {"sweeps", "bench"},
    "sweeps": {"bench"},
    "reference": {"engine", "maps", "sweeps", "bench"},
    # the measurements (workloads, timing, report writer): like the top-level cross-checks, they
    # combine all four parts, and none of the four imports them
    "bench": set(),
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
    return _source_imports(path.read_text(), path.relative_to(ROOT).parts)


def _source_imports(source: str, rel: tuple[str, ...]) -> set[str]:
    """:func:`_imports` of the source of the module at ``rel``."""
    found = {t[0].removesuffix(".py") for t in _targets(source, rel)}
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


def _layer_violations(source: str, rel: tuple[str, ...]) -> list[str]:
    """The imports of the module at ``rel`` that reach a layer above its own (:data:`FORBIDDEN`,
    less :data:`ALLOWED_UPWARD`), and for codegen the modules of :data:`CODEGEN_FORBIDDEN`."""
    layer = rel[0].removesuffix(".py")
    bad = [f"{'/'.join(rel)} imports gearsym.{t}"
           for t in sorted(_source_imports(source, rel) & FORBIDDEN.get(layer, set()))]
    if layer == "codegen":
        bad += [f"{'/'.join(rel)} imports gearsym.{'.'.join(t[:2])}"
                for t in sorted(_targets(source, rel)) if t[:2] in CODEGEN_FORBIDDEN]
    return bad


def test_no_module_imports_a_layer_above_it():
    bad = []
    for path in ROOT.rglob("*.py"):
        bad += _layer_violations(path.read_text(), path.relative_to(ROOT).parts)
    assert not bad, "\n".join(sorted(bad))


@pytest.mark.parametrize("rel, source, target", [
    (("model", "spec.py"), "def f():\n    from ..symbolic.regions import symbolic_model\n", "symbolic"),
    (("model", "toml.py"), "def f():\n    from ..physical.units import gear_from_table\n", "physical"),
    (("symbolic", "reduction.py"), "from ..physical.scaling import Scaling\n", "physical"),
    (("physical", "files.py"), "def f():\n    from ..store import paper_structure\n", "store"),
    (("model", "convert.py"), "from .. import store\n", "store"),
    (("model", "gear.py"), "from ..codegen import compiled\n", "codegen"),
    (("symbolic", "liouville.py"), "def f():\n    from ..codegen import compiled\n", "codegen"),
    (("symbolic", "regions.py"), "import gearsym.store.parts\n", "store"),
    (("symbolic", "nd.py"), "from ..numeric.engine.flow import simulate\n", "numeric"),
    (("codegen.py",), "def f():\n    from .store import paper_structure\n", "store"),
    (("codegen.py",), "from .numeric.engine import kernel\n", "numeric"),
    (("codegen.py",), "def f():\n    from .model.gear import gear_structure\n", "model.gear"),
    (("codegen.py",), "from .model import trains\n", "model.trains"),
    (("codegen.py",), "from .symbolic import paper as M\n", "symbolic.paper"),
    (("store", "parts.py"), "from ..numeric.engine.flow import simulate\n", "numeric"),
    (("store", "__init__.py"), "def f():\n    from ..face import simulate\n", "face"),
    (("numeric", "engine", "flow.py"), "from ...face import simulate\n", "face"),
    (("numeric", "maps", "orbits.py"), "def f():\n    from ...verification import run_checks\n", "verification"),
    (("symbolic", "derivation.py"), "from ..verification.discontinuity import verify_discontinuity_map\n",
     "verification"),
    (("verification", "numeric.py"), "from ..face import simulate\n", "face"),
    (("plotting", "sweep.py"), "from ..face import Sweep\n", "face"),
])
def test_the_checker_sees_each_layer_reaching_up(rel, source, target):
    """The checker itself: a planted upward import in each layer (module or function level,
    relative or absolute) is reported."""
    assert f"{'/'.join(rel)} imports gearsym.{target}" in _layer_violations(source, rel)


@pytest.mark.parametrize("rel, source", [
    (("symbolic", "liouville.py"), "from ..model.spec import Structure\n"),
    (("codegen.py",), "from .model.spec import Structure\nfrom .symbolic.regions import SymbolicModel\n"),
    (("store", "parts.py"), "from ..codegen import compile_model\nfrom ..symbolic import liouville\n"),
    (("numeric", "engine", "flow.py"), "from ...store import paper_structure\n"),
    (("verification", "tangent_jump.py"), "from ..numeric.reference.baseline import baseline_trajectory\n"
                                          "from ..symbolic.saltation import model_saltation\n"),
    (("physical", "units.py"), "def physical_gear():\n    from ..symbolic import reduction as R\n"),
    (("physical", "files.py"), "from ..model.convert import table_model\n"),
])
def test_the_checker_allows_the_downward_imports_of_the_layers(rel, source):
    assert _layer_violations(source, rel) == []


def _module_name(path: Path) -> str:
    parts = ("gearsym",) + path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _import_graph() -> dict[str, set[str]]:
    """Every gearsym module -> the gearsym modules it imports, at module level or inside a
    function (``from P import a``: the module ``P.a`` when it is one, else ``P``)."""
    paths = {_module_name(p): p for p in ROOT.rglob("*.py")}
    graph = {}
    for name, path in paths.items():
        rel = path.relative_to(ROOT).parts
        out = set()
        for t in _targets(path.read_text(), rel):
            dotted = ".".join(("gearsym",) + t)
            while dotted not in paths and "." in dotted:
                dotted = dotted.rsplit(".", 1)[0]
            if dotted in paths and dotted not in (name, "gearsym"):
                out.add(dotted)
        graph[name] = out
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    found = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_no_import_cycle_among_the_modules():
    """No circle of imports, module- or function-level: each module's imports form a DAG."""
    cycles = _cycles(_import_graph())
    assert not cycles, "\n".join(" <-> ".join(c) for c in cycles)


def _package_copy(tmp_path: Path, monkeypatch) -> Path:
    """A copy of gearsym's sources under ``tmp_path``, made this module's :data:`ROOT`: probes
    are planted there, never in the package itself, where the other tests (run at the same time
    by pytest-xdist) would read them (the module list of the docs, the wheel built from the tree,
    this file's own walks)."""
    pkg = tmp_path / "gearsym"
    shutil.copytree(ROOT, pkg, ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    monkeypatch.setattr(sys.modules[__name__], "ROOT", pkg)
    return pkg


def test_the_cycle_finder_sees_a_planted_circle(tmp_path, monkeypatch):
    """The finder itself: a circle of three modules is found, a chain is not; two planted modules
    importing each other (one inside a function) are found in the package's graph."""
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": set()}) == []
    pkg = _package_copy(tmp_path, monkeypatch)
    assert _cycles(_import_graph()) == []  # the copy is the package: no circle before the plant
    (pkg / "model" / "_probe_a_for_test.py").write_text("def f():\n    from ..symbolic import _probe_b_for_test\n")
    (pkg / "symbolic" / "_probe_b_for_test.py").write_text("from ..model._probe_a_for_test import f\n")
    assert ["gearsym.model._probe_a_for_test", "gearsym.symbolic._probe_b_for_test"] in _cycles(_import_graph())


def test_the_checker_sees_an_upward_import(tmp_path, monkeypatch):
    """The checker itself: a relative import two levels up into cli is found."""
    f = _package_copy(tmp_path, monkeypatch) / "report" / "_probe_for_test.py"
    f.write_text("from ..cli.common import emit\n")
    assert "cli" in _imports(f)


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
    assert ALLOWED_UPWARD == {("face.py", "plot", "plotting")}  # the one upward reference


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
    (("numeric", "sweeps", "sweep.py"), "from ..impacts import trajectory_impacts\n", "impacts"),
    (("numeric", "maps", "orbits.py"), "def f():\n    from ..bench.loads import general_model\n", "bench"),
])
def test_the_checker_sees_a_numeric_part_reaching_up(rel, source, target):
    """The checker itself: each forbidden direction, relative or absolute, is reported."""
    assert _numeric_violations(source, rel) == [
        f"{'/'.join(rel)} (numeric.{rel[1]}) imports gearsym.numeric.{target}"]


@pytest.mark.parametrize("rel, source", [
    (("numeric", "maps", "orbits.py"), "from ..engine.flow import run_batch\n"),
    (("numeric", "maps", "grazing_orbits.py"), "from ..reference.precise import precise_flow\n"),
    (("numeric", "sweeps", "sweep.py"), "from ..maps.lyapunov import exponents_from_sums\n"),
    (("numeric", "impacts.py"), "from .sweeps.sweep import map2d\nfrom .reference import baseline\n"),
    (("numeric", "engine", "flow.py"), "from ... import defaults as D\nfrom .kernel import ORDER\n"),
    (("numeric", "bench", "workloads.py"), "from ..sweeps.sweep import map2d\nfrom ..reference import peers\n"),
])
def test_the_checker_allows_the_downward_imports(rel, source):
    assert _numeric_violations(source, rel) == []


# =============================================================================================
# Dimension branches (issue 21 item 2, the engine contract; the "contract" helper's block).
#
# ``run_batch`` answers in one layout for every number of coordinates n (crossing rows with the
# named columns of ``gearsym.labels``, per-element extremes, element-branch bits, Status values),
# so the analyses need not ask which engine ran.  A branch on the dimension outside the engine
# is allowed only where it is listed here by (module, function), with why it stays.  Scanned:
# every module above the engine (maps, sweeps, the numeric top level, verification, reports,
# plotting, CLI, face ...); not scanned: the engine itself, the derivation layers under it (``model/``,
# ``symbolic/``, ``codegen.py``: the SymPy model is built per n) and the independent references
# (``numeric/reference/``: a second method with its own state handling).

#: Path prefixes (under gearsym/) the dimension-branch check does not scan, and why above.
DIMENSION_UNSCANNED = ("numeric/engine/", "model/", "symbolic/", "numeric/reference/", "codegen.py")

#: (module, function) -> why the dimension branch stays.
DIMENSION_ALLOWED = {
    ("cli/common.py", "initial_state"): "--u0/--v0 exist for one-coordinate models only",
    ("cli/common.py", "state_vector"): "the count of --x0 numbers is checked against 2n",
    ("cli/orbit.py", "run"): "one coordinate draws the phase portrait, n > 1 one panel per element",
    ("face.py", "Orbit.plot"): "the same choice of figure as cli/orbit.py",
    ("verification/numeric.py", "_energetic_starts"): "starts beyond the boundary values of u vs along l_1",
    ("verification/numeric.py", "attractor_point"): "the gap centre of u vs rest",
    ("verification/numeric.py", "model_mpmath_agreement"): "every subset crossed (n = 1) vs every element (n > 1)",
    ("numeric/maps/attractors.py", "find_attractors"): "the paper's form (one element, one coordinate) "
                                                      "keeps its schema",
    ("numeric/maps/orbit_problem.py", "OrbitProblem.key"): "a one-coordinate grazing changes the basic-mapping "
                                                      "chain, n > 1 one element's crossing sequence",
    ("numeric/maps/branch_events.py", "grazing_detail"): "the extremum of u at a boundary value vs per element",
    ("numeric/maps/curves.py", "continue_curve"): "input check: NS needs n >= 2 (det M < 1 for n = 1)",
    ("numeric/maps/curves.py", "start_event"): "an event file's fixed_point must have 2n numbers",
    ("numeric/maps/curves_grazing.py", "grazing_codim2"): "the elements whose crossings change at a "
                                                         "grazing-pd / grazing-fold / grazing-ns: per "
                                                         "element from the key for n > 1, the one "
                                                         "element for n = 1",
    ("numeric/maps/curves.py", "smooth_tests"): "the 1:2 test p.q exists only with four or more states",
    ("numeric/maps/orbits.py", "PeriodicOrbit._element_crossings"): "the paper's form keeps its schema",
    ("numeric/maps/orbits.py", "find_periodic_orbit"): "the hint names --guess U V for one coordinate",
    ("numeric/maps/orbits.py", "mapping_chain"): "eq. (42)'s chain is defined for one coordinate",
    ("numeric/sweeps/response.py", "_functions"): "the response measures of u are one-coordinate",
    ("numeric/sweeps/results.py", "_motions"): "the paper's form keeps its schema (no per-element arrays)",
    ("numeric/sweeps/results.py", "_state_meta"): "n > 1 results name their state components",
    ("verification/tangent_jump.py", "check_tangent_jump"): "the finite-difference check of the baseline, per n",
}

_DIM_ATTRS = {"dimension", "one_coordinate", "paper_form"}
_STRUCT_NAMES = {"s", "st", "structure", "struct"}
_ROW_NAMES = {"cr", "crossings", "rows"}


def _is_dim_source(node) -> bool:
    """``<structure>.n``, ``.dimension``, ``.one_coordinate``, ``.paper_form``, ``self.d`` /
    ``prob.d`` (the state size kept on an object), ``len(<...>.coordinates)``."""
    if isinstance(node, ast.Attribute):
        if node.attr in _DIM_ATTRS:
            return True
        if node.attr == "n":
            v = node.value
            return (isinstance(v, ast.Attribute) and v.attr == "structure") or (
                isinstance(v, ast.Name) and v.id in _STRUCT_NAMES)
        if node.attr == "d" and isinstance(node.value, ast.Name):
            return True
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "len" and node.args:
        a = node.args[0]
        return (isinstance(a, ast.Attribute) and a.attr == "coordinates") or (
            isinstance(a, ast.Name) and a.id == "coords")
    return False


def _dim_expr(node, names) -> bool:
    """An expression that is the dimension: a source, a name holding it, or arithmetic of them
    with constants (``d = 2 * s.n``, ``n = d // 2``)."""
    if _is_dim_source(node) or (isinstance(node, ast.Name) and node.id in names):
        return True
    if isinstance(node, ast.BinOp):
        sides = (node.left, node.right)
        return any(_dim_expr(x, names) for x in sides) and all(
            _dim_expr(x, names) or isinstance(x, ast.Constant) for x in sides)
    if isinstance(node, ast.UnaryOp):
        return _dim_expr(node.operand, names)
    return False


def _shape_test(node) -> bool:
    """``x.size == 2``, ``x.shape[k] == 4``: a dimension read off an array's shape."""
    if not isinstance(node, ast.Compare) or not all(isinstance(op, (ast.Eq, ast.NotEq)) for op in node.ops):
        return False
    sides = [node.left, *node.comparators]
    const = any(isinstance(s, ast.Constant) and s.value in (2, 4) for s in sides)
    shaped = any((isinstance(s, ast.Attribute) and s.attr == "size") or
                 (isinstance(s, ast.Subscript) and isinstance(s.value, ast.Attribute) and s.value.attr == "shape")
                 for s in sides)
    return const and shaped


def _column_literal(node) -> bool:
    """``cr[:, 3]``, ``res.crossings[0, :, 1]``: a crossing column by position."""
    if not isinstance(node, ast.Subscript):
        return False
    v = node.value
    named = (isinstance(v, ast.Name) and v.id in _ROW_NAMES) or (isinstance(v, ast.Attribute) and v.attr == "crossings")
    sl = node.slice
    return named and isinstance(sl, ast.Tuple) and isinstance(sl.elts[-1], ast.Constant) and isinstance(sl.elts[-1].value, int)


def dimension_branches(source: str) -> list[tuple[str, int]]:
    """(qualified function name, line) of every dimension branch in a module's source: a
    comparison involving the model's dimension (directly or through a local name assigned
    from it), a shape test against 2 or 4, a read of ``one_coordinate`` / ``paper_form``,
    or a crossing column indexed by position."""
    tree = ast.parse(source)
    out = []

    def visit(node, qual):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                visit(child, f"{qual}.{child.name}" if qual else child.name)
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Module)) and qual:
            if isinstance(node, ast.ClassDef):
                return
        names: set[str] = set()
        body = [n for n in _own_nodes(node)]
        for _ in range(2):
            for n in body:
                if isinstance(n, (ast.Assign, ast.AnnAssign)) and n.value is not None and _dim_expr(n.value, names):
                    for t in (n.targets if isinstance(n, ast.Assign) else [n.target]):
                        for m in ast.walk(t):
                            if isinstance(m, ast.Name):
                                names.add(m.id)
        for n in body:
            hit = ((isinstance(n, ast.Compare) and any(_dim_expr(x, names) for x in (n.left, *n.comparators)))
                   or _shape_test(n) or _column_literal(n)
                   or (isinstance(n, ast.Attribute) and n.attr in ("one_coordinate", "paper_form")))
            if hit:
                out.append((qual or "<module>", n.lineno))

    visit(tree, "")
    return sorted(set(out))


def _own_nodes(node):
    """The nodes of ``node``'s body, not descending into nested functions or classes."""
    stack = list(ast.iter_child_nodes(node))
    while stack:
        n = stack.pop()
        if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)):
            continue
        yield n
        stack.extend(ast.iter_child_nodes(n))


def _dimension_hits() -> dict[tuple[str, str], list[int]]:
    hits: dict[tuple[str, str], list[int]] = {}
    for path in sorted(ROOT.rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        if rel.startswith(DIMENSION_UNSCANNED):
            continue
        for qual, line in dimension_branches(path.read_text(encoding="utf-8")):
            hits.setdefault((rel, qual), []).append(line)
    return hits


def test_dimension_branches_only_where_allowed():
    hits = _dimension_hits()
    extra = {k: v for k, v in hits.items() if k not in DIMENSION_ALLOWED}
    assert not extra, ("dimension branches outside the engine that DIMENSION_ALLOWED does not list "
                       f"(module, function): lines {extra}; read the engine contract instead, or "
                       "list it with why it stays")


def test_every_allowed_dimension_branch_still_exists():
    """A stale allowance would let a new branch in under an old name."""
    stale = set(DIMENSION_ALLOWED) - set(_dimension_hits())
    assert not stale, f"DIMENSION_ALLOWED lists functions without a dimension branch: {sorted(stale)}"


@pytest.mark.parametrize("source, expected", [
    ("def f(m):\n    if m.structure.n == 1:\n        return 0\n", [("f", 2)]),
    ("def f(m):\n    d = 2 * m.structure.n\n    return 1 if d > 2 else 0\n", [("f", 3)]),
    ("class A:\n    def g(self, s):\n        n = s.n\n        if n != 1:\n            pass\n",
     [("A.g", 4)]),
    ("def f(res):\n    return res.crossings[0, :, 3]\n", [("f", 2)]),
    ("def f(cr):\n    return cr[:, 1]\n", [("f", 2)]),
    ("def f(x):\n    return x.shape[1] == 4\n", [("f", 2)]),
    ("def f(lab):\n    return {} if lab.one_coordinate else {1: 2}\n", [("f", 2)]),
    ("def f(coords):\n    return len(coords) == 1\n", [("f", 2)]),
    # not dimension branches: a worker count, an index by the dimension, a named column
    ("def f(workers):\n    n = workers\n    return n == 1\n", []),
    ("def f(m, x):\n    d = 2 * m.structure.n\n    return abs(x[d // 2]) < 1\n", []),
    ("def f(cr, COL_CODE):\n    return cr[:, COL_CODE]\n", []),
])
def test_the_dimension_detector(source, expected):
    assert dimension_branches(source) == expected


def test_the_dimension_check_catches_a_planted_branch(monkeypatch, tmp_path):
    """A module above the engine that branches on n fails the check."""
    pkg = tmp_path / "gearsym"
    (pkg / "numeric" / "maps").mkdir(parents=True)
    (pkg / "numeric" / "maps" / "planted.py").write_text(
        "def analyse(model, res):\n    if model.structure.n > 1:\n        return res.crossings[0, :, 1]\n"
        "    return res.crossings[0, :, 3]\n")
    monkeypatch.setattr(sys.modules[__name__], "ROOT", pkg)
    hits = _dimension_hits()
    assert hits == {("numeric/maps/planted.py", "analyse"): [2, 3, 4]}
    with pytest.raises(AssertionError, match="planted.py"):
        test_dimension_branches_only_where_allowed()
