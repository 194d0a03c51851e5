"""The layering of the package: the model flows down, no module reaches back up.

model/symbolic -> codegen -> numeric -> plotting -> report -> cli: a module may import only from
its own layer or the layers before it.  ``model/`` holds the model object together with its own
SymPy derivations (regions, invariants, the dimensional reduction of ``units``), so it may use
``symbolic`` and ``codegen``; nothing below the CLI may use the CLI, nothing in the engine and
analyses may use reports or plotting.  Checked on the import statements of every module (ast),
so a new upward import fails here, not in review.
"""

import ast
from pathlib import Path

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
}


def _imports(path: Path) -> set[str]:
    """Absolute gearsym sub-packages imported by a module (relative imports resolved)."""
    tree = ast.parse(path.read_text())
    pkg = path.relative_to(ROOT).parts[:-1]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = list(pkg[: len(pkg) - node.level + 1])
                parts = base + (node.module.split(".") if node.module else [])
            elif node.module and node.module.startswith("gearsym."):
                parts = node.module.split(".")[1:]
            else:
                continue
            if parts:
                out.add(parts[0])
            elif node.level and not node.module:
                out |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("gearsym."):
                    out.add(a.name.split(".")[1])
    return out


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
