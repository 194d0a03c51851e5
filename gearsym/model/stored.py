"""Compiled models on disk: a model derived once is restored, in a later process, with no SymPy.

Deriving a model costs seconds of SymPy (the regions and fields, the harmonic split of
:mod:`gearsym.codegen`, the Liouville invariant of :mod:`gearsym.model.invariants`), and importing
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

import builtins
import functools
import hashlib
import importlib
import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any, Callable

#: Version of the entry layout (an entry of another layout is rebuilt).
FORMAT = 1
#: The modules whose names generated code may read (the namespaces of lambdify's "numpy" and
#: "math" printers); a function reading anything else is not stored.
_MODULES = ("numpy", "numpy.linalg", "math", "builtins")
#: The builders an entry may name: a key of this table, never a path taken from a file.
_BUILDERS = {
    "gear": ("gearsym.model.gear", "gear_structure"),
}

#: In-process memo: canonical spec text -> (structure, values or None).
_MEMO: dict[str, tuple[Any, Any]] = {}


# -- generated source ---------------------------------------------------------------------------
def generated_source(fn: Callable) -> dict | None:
    """The source of a lambdified function and the origin of each global it reads, or None.

    ``{"source": text, "globals": {name: [module, attribute]}}``; None when a global is not a
    name of numpy, numpy.linalg, math or the builtins (then the function is derived again when
    needed, never guessed).
    """
    import inspect

    rec = getattr(fn, "__gearsym_source__", None)
    if rec is not None:  # restored from an entry: its record is the source (no file to read)
        return rec
    try:
        src = inspect.getsource(fn)
    except (OSError, TypeError):
        return None
    code = fn.__code__
    names = set(code.co_names)
    for const in code.co_consts:
        if hasattr(const, "co_names"):
            names |= set(const.co_names)
    glob = {}
    for name in sorted(names):
        if name not in fn.__globals__:
            if hasattr(builtins, name):
                glob[name] = ["builtins", name]
                continue
            return None
        obj = fn.__globals__[name]
        for mod in _MODULES:
            m = importlib.import_module(mod)
            hit = next((a for a in ([name] + sorted(vars(m))) if getattr(m, a, None) is obj), None)
            if hit is not None:
                glob[name] = [mod, hit]
                break
        else:
            if isinstance(obj, (int, float, complex)) and not isinstance(obj, bool):
                glob[name] = ["value", repr(obj)]
                continue
            return None
    return {"source": src, "globals": glob}


def function_from_source(entry: dict, label: str) -> Callable:
    """The function of a :func:`generated_source` record, in the namespace it was generated in."""
    ns: dict[str, Any] = {"builtins": builtins}
    for name, (mod, attr) in entry["globals"].items():
        if mod == "value":
            ns[name] = complex(attr.strip("()")) if "j" in attr else float(attr)
        elif mod in _MODULES:
            ns[name] = getattr(importlib.import_module(mod), attr)
        else:
            raise ValueError(f"stored code reads {mod}.{attr}")
    exec(compile(entry["source"], f"<gearsym stored {label}>", "exec"), ns)  # noqa: S102 - our own generated code, checksummed, user-only file
    fn = ns["_lambdifygenerated"]
    fn.__gearsym_source__ = entry  # so a restored model can be stored again (another cache dir)
    return fn


def same_function(fn: Callable, rec: dict | None, args: tuple) -> bool:
    """Whether the restored function of ``rec`` gives exactly ``fn``'s result at ``args``."""
    if rec is None:
        return False
    try:
        a = fn(*args)
        b = function_from_source(rec, "check")(*args)
    except Exception:  # noqa: BLE001 - a function that does not run here is not stored
        return False
    return _bits(a) == _bits(b)


def _bits(v: Any) -> Any:
    """The exact value of a (nested) result: its shape and the bytes of every number."""
    import numpy as np

    if isinstance(v, (list, tuple)):
        return tuple(_bits(x) for x in v)
    a = np.asarray(v)
    return a.dtype.str, a.shape, a.tobytes()


class Deferred:
    """Stands for a value only SymPy can give (a structure's expressions, mpmath fields): the
    thunk runs (deriving with SymPy) on first use, and the value answers every access."""

    def __init__(self, thunk: Callable[[], Any]) -> None:
        self._thunk, self._value, self._done = thunk, None, False

    def _get(self) -> Any:
        if not self._done:
            self._value, self._done = self._thunk(), True
        return self._value

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        return getattr(self._get(), name)

    def __getitem__(self, i):
        return self._get()[i]

    def __iter__(self):
        return iter(self._get())

    def __len__(self) -> int:
        return len(self._get())

    def __eq__(self, other: object) -> bool:
        return self._get() == other

    __hash__ = None  # type: ignore[assignment]


# -- the tables of names (a SymbolicModel without SymPy) ------------------------------------------
class _Item:
    """A region, boundary, subset or mapping of a :class:`SymbolicView`: its data from the entry;
    any other attribute (``field``, ``jacobian``, ``h`` ...) from the SymPy derivation."""

    def __init__(self, data: dict, real: Callable[[], Any]) -> None:
        self.__dict__.update(data)
        self._real = real

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(self._real(), name)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name})"


class SymbolicView:
    """The names of :func:`gearsym.model.clearance.symbolic_model` read from an entry.

    ``regions``, ``boundaries``, ``subsets``, ``mappings`` and the lookups ``region(name)``,
    ``boundary(name)``, ``subset(name)``, ``subset_by_code(code)`` answer without SymPy; every
    other attribute (``t``, ``x``, the fields) comes from the symbolic model, derived on first use.
    """

    def __init__(self, data: dict, structure: Any) -> None:
        self.structure = structure
        self._sm = Deferred(lambda: _symbolic_model(structure))
        self.regions = tuple(_Item(d, functools.partial(self._part, "regions", i))
                             for i, d in enumerate(data["regions"]))
        for r in self.regions:
            r.branches = tuple(r.branches)
        self.boundaries = tuple(_Item(d, functools.partial(self._part, "boundaries", i))
                                for i, d in enumerate(data["boundaries"]))
        self.subsets = tuple(_Item(d, functools.partial(self._part, "subsets", i))
                             for i, d in enumerate(data["subsets"]))
        self.mappings = tuple(_Item(d, functools.partial(self._part, "mappings", i))
                              for i, d in enumerate(data["mappings"]))

    def _part(self, kind: str, i: int) -> Any:
        return getattr(self._sm._get(), kind)[i]

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        return getattr(self._sm._get(), name)

    def region(self, name: str):
        """The region named ``name``."""
        return next(r for r in self.regions if r.name == name)

    def boundary(self, name: str):
        """The boundary named ``name``."""
        return next(b for b in self.boundaries if b.name == name)

    def subset(self, name: str):
        """The boundary subset named ``name``."""
        return next(s for s in self.subsets if s.name == name)

    def subset_by_code(self, code: int):
        """The boundary subset of integer code ``code``."""
        return next(s for s in self.subsets if s.code == code)


def _symbolic_model(structure):
    from .clearance import symbolic_model

    return symbolic_model(structure)


def _number(v: Any) -> Any:
    """A SymPy number as a float (JSON), anything else as it is."""
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def symbolic_payload(sm) -> dict:
    """The tables of names of a symbolic model (what :class:`SymbolicView` restores)."""
    return {
        "regions": [{"name": r.name, "index": r.index, "lower": _number(r.lower),
                     "upper": _number(r.upper), "branches": list(r.branches)} for r in sm.regions],
        "boundaries": [{"name": b.name, "plus": b.plus, "minus": b.minus, "element": b.element}
                       for b in sm.boundaries],
        "subsets": [{"name": s.name, "boundary": s.boundary, "sign_v": s.sign_v, "source": s.source,
                     "target": s.target, "code": s.code, "element_code": s.element_code}
                    for s in sm.subsets],
        "mappings": [{"name": m.name, "departure": m.departure, "arrival": m.arrival,
                      "region": m.region, "paper_departure": m.paper_departure,
                      "paper_arrival": m.paper_arrival} for m in sm.mappings],
    }


# -- the structure ----------------------------------------------------------------------------------
class _StoredChecks:
    """:class:`gearsym.model.spec._NumericChecks` restored from an entry."""

    def __init__(self, data: dict) -> None:
        f = lambda rec: function_from_source(rec, "checks")  # noqa: E731
        self.mass, self.damping, self.stiffness = f(data["mass"]), f(data["damping"]), f(data["stiffness"])
        self.relevant = tuple(data["relevant"])
        self.elements = [(f(d), f(bp), f(bm), f(s0), [(o, f(a), f(p)) for o, a, p in harm], f(c))
                         for d, bp, bm, s0, harm, c in data["elements"]]


def numeric_checks(stored: dict) -> _StoredChecks:
    """The numeric checks of a stored structure (no SymPy)."""
    return _StoredChecks(stored["checks"])


def _checks_payload(s) -> dict | None:
    chk = s._numeric
    g = generated_source
    out = {"mass": g(chk.mass), "damping": g(chk.damping), "stiffness": g(chk.stiffness),
           "relevant": list(chk.relevant),
           "elements": [[g(d), g(bp), g(bm), g(s0), [[o, g(a), g(p)] for o, a, p in harm], g(c)]
                        for d, bp, bm, s0, harm, c in chk.elements]}
    return None if "null" in json.dumps(out) else out


def structure_payload(s, values: tuple[float, ...]) -> dict | None:
    """Everything an entry holds for a structure, or None when some part cannot be stored.

    Derives (with SymPy, once) the compiled model and the Liouville invariant, and checks that
    every restored function gives the same bits as the derived one at ``values``.
    """
    from ..codegen import compile_model, compiled_payload
    from .invariants import liouville, liouville_payload

    checks = _checks_payload(s)
    cm = compile_model(s)
    comp = compiled_payload(cm, values)
    inv = liouville_payload(liouville(s), s, values)
    if checks is None or comp is None or inv is None:
        return None
    if not all(same_function(a, b, values) for a, b in
               ((s._numeric.mass, checks["mass"]), (s._numeric.stiffness, checks["stiffness"]))):
        return None
    return {
        "structure": {"name": s.name, "coordinates": list(s.coordinates),
                      "parameters": list(s.parameters), "form": s.form,
                      "description": s.description, "fingerprint": s.fingerprint,
                      "harmonics": s.harmonics, "elements": list(s.element_names)},
        "checks": checks,
        "compiled": comp,
        "symbolic": symbolic_payload(cm.symbolic),
        "liouville": inv,
    }


def restore_structure(payload: dict, rebuild: Callable):
    """A :class:`~gearsym.model.spec.Structure` from an entry: names and checks as data, its
    SymPy parts derived by ``rebuild()`` on first access."""
    from .spec import Structure

    s = object.__new__(Structure)
    d = payload["structure"]
    for k in ("name", "form", "description", "fingerprint"):
        object.__setattr__(s, k, d[k])
    object.__setattr__(s, "coordinates", tuple(d["coordinates"]))
    object.__setattr__(s, "parameters", tuple(d["parameters"]))
    s.__dict__["harmonics"] = int(d["harmonics"])
    s.__dict__["_stored"] = payload
    s.__dict__["_rebuild"] = rebuild
    return s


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


def _load(spec: dict, build: Callable[[], tuple[Any, Any]], name: str):
    """(structure, values) of ``spec``: from memory, from a valid entry, or built and stored."""
    text = _spec_text(spec)
    hit = _MEMO.get(text)
    if hit is not None:
        return hit
    payload = read_entry(spec)
    if payload is not None:
        s = restore_structure(payload, functools.partial(rebuild, spec))
        values = payload.get("values")
        out = (s, tuple(values) if values is not None else None)
    else:
        from ..cache import announce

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


def _default_values(spec: dict) -> tuple[float, ...]:
    from .gear import PAPER_VALUES

    return tuple(PAPER_VALUES[k] for k in ("xi", "k1", "omega", "f_e", "f_av", "phi"))


def rebuild(spec: dict):
    """The structure of ``spec`` derived with SymPy (what a restored structure falls back on)."""
    if spec["builder"] == "table":
        from .toml import model_from_table

        return model_from_table(spec["table"]).structure
    mod, fn = _BUILDERS[spec["builder"]]
    return getattr(importlib.import_module(mod), fn)(**spec["args"])


def paper_structure():
    """The paper's structure (``gear_structure()``), from the store when it was derived before."""
    spec = {"builder": "gear", "args": {}}
    return _load(spec, lambda: (rebuild(spec), None), "paper")[0]


def model_from_table(table: dict, where: str = "[model]"):
    """:func:`gearsym.model.toml.model_from_table` through the store: a table seen before
    (the same data, as canonical JSON) gives its model with no SymPy."""
    from .spec import Model

    try:
        spec = {"builder": "table", "table": json.loads(_spec_text(table))}
    except (TypeError, ValueError):  # not JSON data (a bad value): the parser names it
        from .toml import model_from_table as parse

        return parse(table, where)

    def build():
        from .toml import model_from_table as parse

        m = parse(table, where)
        return m.structure, m.values

    name = str(table.get("name") or table.get("form") or "from the table")
    s, values = _load(spec, build, name)
    return Model(s, values)
