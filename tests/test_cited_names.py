"""Every ``gearsym.…`` dotted name the project prints for a reader names a real module or object.

The derivation (``derivations/gear_pair.tex`` and the ``\\texttt{gearsym…}`` citations the
derivation code writes into the document of any model), the documentation site's generated pages
(``docs/generate.py``: the ``::: module`` blocks mkdocstrings expands, the package layout, the
theory page), the hand-written pages and the README cite modules by dotted name.  A name resolves
when its longest importable prefix is a module and the rest are attributes of it, and no step of
that walk lands on a module under another name (a re-export left behind at an old path is not a
resolution).  So moving a cited module without updating the citation fails here.
"""

import importlib
import re
import sys
import types
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "docs"))
import generate  # noqa: E402  (docs/generate.py)

#: ``gearsym`` followed by dotted parts, not inside a longer word or a file path (griffe_gearsym.py).
_NAME = re.compile(r"(?<![\w/.\-])gearsym(?:\.\w+)+")


def cited_names(text: str) -> set[str]:
    """The dotted ``gearsym.…`` names in ``text`` (LaTeX ``\\_`` read as ``_``; a Markdown page
    name ``gearsym.x.md`` read as the module ``gearsym.x``)."""
    text = text.replace("\\\\_", "_").replace("\\_", "_")
    return {n.removesuffix(".md") for n in _NAME.findall(text)}


def resolve(name: str) -> object:
    """The object ``name`` names: import its longest module prefix, getattr the rest.

    Raises LookupError when it does not resolve, or when a step reaches a module whose own name
    is not the dotted path that reached it (an alias, not the module's home)."""
    parts = name.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ModuleNotFoundError:
            continue
        for j in range(i, len(parts)):
            if not hasattr(obj, parts[j]):
                raise LookupError(f"{name}: {'.'.join(parts[:j])} has no attribute {parts[j]!r}")
            obj = getattr(obj, parts[j])
            if isinstance(obj, types.ModuleType) and obj.__name__ != ".".join(parts[: j + 1]):
                raise LookupError(f"{name}: {'.'.join(parts[: j + 1])} is an alias of {obj.__name__}")
        return obj
    raise LookupError(f"{name}: no importable prefix")


def _unresolved(names: set[str]) -> list[str]:
    bad = []
    for n in sorted(names):
        try:
            resolve(n)
        except LookupError as e:
            bad.append(str(e))
    return bad


def test_the_derivation_cites_real_names():
    names = cited_names((ROOT / "derivations" / "gear_pair.tex").read_text())
    assert "gearsym.verification.discontinuity.verify_discontinuity_map" in names  # the check it cites
    assert not _unresolved(names)


def test_the_derivation_code_cites_real_names():
    """The citations any model's document can carry (written by the derivation modules)."""
    names = set()
    for f in (ROOT / "gearsym" / "symbolic").glob("derivation*.py"):
        src = f.read_text()
        for m in re.finditer(r"texttt\{([^}]*)\}", src):
            names |= cited_names(m.group(1))
    assert names, "no \\texttt{gearsym...} citation found in the derivation code"
    assert not _unresolved(names)


def test_the_generated_site_pages_cite_real_names():
    names = set()
    for text in generate.pages().values():
        names |= cited_names(text)
    assert {"gearsym.numeric.maps.orbits", "gearsym.verification.discontinuity"} <= names  # theory page
    assert not _unresolved(names)


def test_the_hand_written_pages_and_readme_cite_real_names():
    files = [ROOT / "README.md", ROOT / "mkdocs.yml", *sorted((ROOT / "docs").glob("*.md"))]
    names = set()
    for f in files:
        names |= cited_names(generate.expand_markers(f.read_text()) if f.suffix == ".md" else f.read_text())
    assert not _unresolved(names)


#: The pre-split path of run_batch (spelt in parts so that a grep for stale paths finds none here).
OLD_RUN_BATCH = ".".join(["gearsym", "numeric", "flow", "run_batch"])


#: The path of the 3/2-law check before the checks moved to gearsym.verification (spelt in parts).
OLD_DISCONTINUITY = ".".join(["gearsym", "numeric", "discontinuity", "verify_discontinuity_map"])


@pytest.mark.parametrize("name", [
    OLD_RUN_BATCH,                                          # a module that moved (now numeric.engine)
    OLD_DISCONTINUITY,                                      # a module that moved (now verification)
    "gearsym.verification.discontinuity.no_such_function",  # a function that is not there
    "gearsym.nope",
])
def test_a_stale_name_does_not_resolve(name):
    with pytest.raises(LookupError):
        resolve(name)


def test_an_alias_at_an_old_path_does_not_count(monkeypatch):
    """A shim at the old path (numeric's attribute ``flow`` set to the engine's flow module)
    would make getattr succeed; it must not pass."""
    import gearsym.numeric
    import gearsym.numeric.engine.flow as flow

    monkeypatch.setattr(gearsym.numeric, "flow", flow, raising=False)
    with pytest.raises(LookupError, match="alias"):
        resolve(OLD_RUN_BATCH)
    assert resolve("gearsym.numeric.engine.flow.run_batch") is flow.run_batch


def test_names_are_read_from_latex_and_markdown():
    text = (r"\texttt{gearsym.verification.discontinuity.verify\_discontinuity\_map} and "
            "[x](api/gearsym.numeric.md#gearsym.numeric.engine) but not docs/griffe_gearsym.py")
    assert cited_names(text) == {"gearsym.verification.discontinuity.verify_discontinuity_map",
                                 "gearsym.numeric.engine"}
    assert cited_names("| [gearsym.cli](gearsym.cli.md) |") == {"gearsym.cli"}


# ------------------------------------------------------------------ names the docstrings cite

#: A snake_case name of two or more lowercase words (``model_from_config``): a function, option or
#: key, not a maths symbol such as ``u_b``, ``dD_ij`` or ``F_static``.
_CODEISH = re.compile(r"[a-z]{2,}(?:_[a-z0-9]{2,})+$")
_LITERAL = re.compile(r"``([A-Za-z_]\w*)(?:\([^`]*\))?``")
_ROLE = re.compile(r":(func|class|meth|mod|data|attr|exc):`~?([\w.]+)`")


def _docstrings_and_code_names() -> tuple[list[tuple[str, str, str]], set[str]]:
    """Every docstring of gearsym (file, owner, text) and every name its code uses: identifiers,
    attributes, arguments, imports and the words of its string literals (not of docstrings)."""
    import ast

    docs, names = [], set()
    for f in sorted((ROOT / "gearsym").rglob("*.py")):
        tree = ast.parse(f.read_text())
        doc_nodes = set()
        for node in ast.walk(tree):
            if isinstance(node, (ast.Module, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                text = ast.get_docstring(node, clean=False)
                if text:
                    doc_nodes.add(id(node.body[0].value))
                    docs.append((str(f.relative_to(ROOT)), getattr(node, "name", "module"), text))
        for node in ast.walk(tree):
            if isinstance(node, ast.Name):
                names.add(node.id)
            elif isinstance(node, ast.Attribute):
                names.add(node.attr)
            elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                names.add(node.name)
            elif isinstance(node, ast.arg):
                names.add(node.arg)
            elif isinstance(node, ast.keyword) and node.arg:
                names.add(node.arg)
            elif isinstance(node, ast.alias):
                names.update((node.asname or node.name).split("."))
            elif isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in doc_nodes:
                names.update(re.findall(r"[A-Za-z_]\w*", node.value))
    return docs, names


def test_docstrings_name_only_what_exists():
    """A function, module or key a docstring names (``model_from_config``, :func:`x`, :mod:`y`)
    exists: a name the code uses, or an importable module."""
    docs, names = _docstrings_and_code_names()
    bad = []
    for f, owner, text in docs:
        for m in _LITERAL.finditer(text):
            if _CODEISH.match(m.group(1)) and m.group(1) not in names:
                bad.append(f"{f} {owner}: {m.group(0)}")
        for role, target in _ROLE.findall(text):
            if role == "mod":
                package = ".".join(Path(f).with_suffix("").parts[:-1])  # for a relative ``.trains``
                try:
                    importlib.import_module(target, package)
                except ModuleNotFoundError:
                    bad.append(f"{f} {owner}: :mod:`{target}`")
            elif target.split(".")[-1] not in names:
                bad.append(f"{f} {owner}: :{role}:`{target}`")
    assert not bad, bad


def test_a_docstring_naming_a_missing_function_is_found():
    docs, names = _docstrings_and_code_names()
    assert "model_from_table" in names and "model_from_config" not in names
    assert _CODEISH.match("model_from_config") and not _CODEISH.match("u_b") and not _CODEISH.match("dD_ij")
