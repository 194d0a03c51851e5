"""Compiled models on disk: a model derived once is restored, in a later process, with no SymPy.

Deriving a model costs seconds of SymPy (the regions and fields, the harmonic split of
:mod:`gearsym.codegen`, the Liouville invariant of :mod:`gearsym.symbolic.liouville`), and importing
SymPy alone most of a second.  An *entry* keeps every structure-level result a command needs:

* the structure's names (coordinates, parameters, form), fingerprint and harmonic order;
* the generated source of every numeric function -- the numeric checks of
  :class:`~gearsym.model.spec.Structure`, the tables, jump tables, boundary values, geometry,
  fields and Jacobians of :class:`~gearsym.codegen.CompiledModel`, the Liouville rates -- the very
  text :func:`sympy.lambdify` generated, with the module and name of every global it reads
  (``cos`` -> ``numpy.cos``), so that it runs in the same namespace and gives the same bits;
* the tables of names: regions (name, index, bounds, branches), boundaries, boundary subsets
  (code, source, target), basic mappings; the flags of the invariant;
* for a model table, the parameter values it gave.

Its file is ``cache_dir()/models/<key>.json``, JSON (no pickle) with a sha256 checksum of its
content; directory 0700, file 0600.  The key is the sha256 of the canonical JSON of the model's
defining data (the builder and its arguments, or the ``[model]`` table as data), the source
fingerprint of gearsym (sha256 of its ``.py`` files) and the SymPy version, so an entry written
by other code is never looked up.  An entry that fails its checksum, carries other version
fields, or is not owned by the user (or writable by others) is rebuilt, never used.  Writing goes
to a temporary file in the same directory and :func:`os.replace`: two processes filling one entry
both end with a complete, correct one.

What only SymPy holds (the expressions themselves, the mpmath fields) is derived again, by the
builder that made the entry, when something asks for it.

The store sits above the code generation and below the engine: the parts of an entry and their
restoring are :mod:`gearsym.store.parts`, the generated source as data :mod:`gearsym.store.source`.
A restored structure carries its restorer for the layers below (the model's numeric checks,
:func:`gearsym.codegen.compile_model`, :func:`gearsym.symbolic.liouville.liouville`), and the
model layer is given this package when it is imported
(:func:`gearsym.model.convert.register_store`): its GearParams conversion takes
:func:`paper_structure` and its model files (:func:`gearsym.physical.files.load_model`, so
``gs.load_model``) :func:`model_from_table`, the lookup the commands use.  Nothing below imports
the store.

Example (a temporary cache directory)::

    >>> import os, tempfile
    >>> os.environ["GEARSYM_CACHE_DIR"] = tempfile.mkdtemp()
    >>> _MEMO.clear(); s = paper_structure()     # first run: derived with SymPy, stored
    >>> _MEMO.clear(); t = paper_structure()     # as a new process would: read from the store
    >>> t == s, "_stored" in t.__dict__, t.parameters
    (True, True, ('xi', 'k1', 'omega', 'f_e', 'f_av', 'phi'))
    >>> del os.environ["GEARSYM_CACHE_DIR"]
"""

from __future__ import annotations

import functools
import hashlib
import importlib
import json
import os
import sys
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

from ..model import convert as _convert

if TYPE_CHECKING:
    from ..codegen import CompiledModel

#: Version of the entry layout (an entry of another layout is rebuilt).
FORMAT = 1
#: The builders an entry may name: a key of this table, never a path taken from a file.
_BUILDERS = {
    "gear": ("gearsym.model.gear", "gear_structure"),
}

#: In-process memo: canonical spec text -> (structure, values or None).
_MEMO: dict[str, tuple[Any, Any]] = {}


# -- the store --------------------------------------------------------------------------------------
@functools.lru_cache(maxsize=1)
def source_fingerprint() -> str:
    """sha256 of gearsym's ``.py`` sources (relative path and bytes of each, in sorted order)."""
    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        h.update(str(p.relative_to(root)).encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()


@functools.lru_cache(maxsize=1)
def sympy_version() -> str:
    """The installed SymPy's version (from its metadata: SymPy is not imported)."""
    from importlib.metadata import version

    return version("sympy")


def _versions() -> dict:
    from .. import __version__

    return {"format": FORMAT, "gearsym": __version__, "source": source_fingerprint(),
            "sympy": sympy_version()}


def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=True)


def _spec_text(spec: dict) -> str:
    """The text of a spec *in its own order*: a model file's order is part of the model (its
    parameters' order is the order of every generated function's arguments and of the values),
    so two tables that differ only in order are two entries."""
    return json.dumps(spec, separators=(",", ":"), allow_nan=True)


def entry_path(spec: dict) -> Path:
    """The file of the entry of ``spec`` (the directory is created user-only)."""
    from ..cache import models_dir

    text = _spec_text(spec) + _canonical(_versions())
    key = hashlib.sha256(text.encode()).hexdigest()[:32]
    return models_dir() / f"{key}.json"


def _owned(st: os.stat_result) -> bool:
    """The file is the user's and nobody else may write it."""
    uid = os.getuid() if hasattr(os, "getuid") else st.st_uid
    return st.st_uid == uid and not st.st_mode & 0o022


def read_entry(spec: dict) -> dict | None:
    """The payload of a valid entry of ``spec``, or None (absent, corrupt, foreign, another version)."""
    path = entry_path(spec)
    try:
        with open(path, "rb") as fh:
            st = os.fstat(fh.fileno())
            raw = fh.read()
    except OSError:
        return None
    if not _owned(st):
        return None
    try:
        doc = json.loads(raw)
        payload = doc["payload"]
        ok = (doc["versions"] == _versions() and _spec_text(doc["spec"]) == _spec_text(spec)
              and doc["checksum"] == hashlib.sha256(_canonical(payload).encode()).hexdigest())
    except (ValueError, KeyError, TypeError):
        return None
    return payload if ok else None


def write_entry(spec: dict, payload: dict) -> Path | None:
    """Store ``payload`` as the entry of ``spec`` (temporary file + rename); None if it cannot."""
    try:
        path = entry_path(spec)
        doc = {"versions": _versions(), "spec": spec, "payload": payload,
               "checksum": hashlib.sha256(_canonical(payload).encode()).hexdigest()}
        text = _spec_text(doc)  # the spec keeps its order on disk
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".json")  # mode 0600
        try:
            with os.fdopen(fd, "w") as fh:
                fh.write(text)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        return path
    except OSError:
        return None  # a read-only or full cache directory costs speed, never the result


def _load(spec: dict, build: Callable[[], tuple[Any, Any]], name: str, text: str | None = None):
    """(structure, values) of ``spec``: from memory, from a valid entry, or built and stored
    (``text``: ``_spec_text(spec)`` when the caller formed it once)."""
    text = _spec_text(spec) if text is None else text
    hit = _MEMO.get(text)
    if hit is not None:
        return hit
    payload = read_entry(spec)
    if payload is not None:
        from .parts import restore_structure

        s = restore_structure(payload, functools.partial(rebuild, spec))
        values = payload.get("values")
        out = (s, tuple(values) if values is not None else None)
    else:
        from ..cache import announce
        from .parts import structure_payload

        announce(f"deriving model {name} with SymPy (first run of this model)...")
        s, values = build()
        payload = structure_payload(s, values if values is not None else _default_values(spec))
        if payload is not None:
            if values is not None:
                payload["values"] = list(values)
            write_entry(spec, payload)
        out = (s, values)
    _MEMO[text] = out
    return out


def _paper_values(table: Any) -> dict[str, float] | None:
    """The values of a table in the paper's shorthand (only the paper's parameters, each a
    finite number), else None (anything else, a bad value too, is the parser's to read)."""
    import math

    from ..params import PARAM_NAMES

    if not isinstance(table, dict) or not set(table) <= set(PARAM_NAMES):
        return None
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
               for v in table.values()):
        return None
    return {k: float(v) for k, v in table.items()}


def _default_values(spec: dict) -> tuple[float, ...]:
    from ..model.gear import PAPER_VALUES

    return tuple(PAPER_VALUES[k] for k in ("xi", "k1", "omega", "f_e", "f_av", "phi"))


def rebuild(spec: dict):
    """The structure of ``spec`` derived with SymPy (what a restored structure falls back on)."""
    if spec["builder"] == "table":
        from ..model.toml import model_from_table

        return model_from_table(spec["table"]).structure
    mod, fn = _BUILDERS[spec["builder"]]
    return getattr(importlib.import_module(mod), fn)(**spec["args"])


#: The paper structure's spec and its text (the key of :data:`_MEMO`), formed once: a batch of
#: GearParams asks for the structure once per parameter set, and a json.dumps per call was most
#: of that call's cost.
_PAPER_SPEC = {"builder": "gear", "args": {}}
_PAPER_TEXT = _spec_text(_PAPER_SPEC)


def paper_structure():
    """The paper's structure (``gear_structure()``), from the store when it was derived before."""
    return _load(_PAPER_SPEC, _build_paper, "paper", _PAPER_TEXT)[0]


def _build_paper():
    return rebuild(_PAPER_SPEC), None


def model_from_table(table: dict, where: str = "[model]"):
    """:func:`gearsym.model.toml.model_from_table` through the store: a table seen before
    (the same data, as canonical JSON) gives its model with no SymPy.  A table in the paper's
    shorthand (only its parameters, as numbers) is the paper's model at those values, its
    structure the paper's entry (:func:`paper_structure`), as a GearParams gets it."""
    from ..model.spec import Model
    from ..params import GearParams

    paper = _paper_values(table)
    if paper is not None:
        return _convert.as_model(GearParams()).with_(**paper)
    try:
        spec = {"builder": "table", "table": json.loads(_spec_text(table))}
    except (TypeError, ValueError):  # not JSON data (a bad value): the parser names it
        from ..model.toml import model_from_table as parse

        return parse(table, where)

    def build():
        from ..model.toml import model_from_table as parse

        m = parse(table, where)
        return m.structure, m.values

    name = str(table.get("name") or table.get("form") or "from the table")
    s, values = _load(spec, build, name)
    return Model(s, values)


def numeric_system() -> CompiledModel:
    """The compiled paper model (eq. (7)-(8)), its structure from the store.

    >>> ns = numeric_system()
    >>> from gearsym import GearParams
    >>> ns.field(1, 0.0, (0.0, 0.0), GearParams(f_av=0.1, f_e=0.0)).tolist()
    [0.0, 0.1]
    """
    from ..codegen import compile_model

    return compile_model(paper_structure())


_convert.register_store(sys.modules[__name__])
