"""The parts of a store entry: what each layer's result becomes as data, and back.

* the tables of names of a symbolic model (:class:`SymbolicView`: regions, boundaries, subsets,
  mappings without SymPy);
* a structure's numeric checks (:class:`~gearsym.model.spec.Structure`);
* a compiled model (:class:`~gearsym.codegen.CompiledModel`: the generated source of its tables,
  boundary values, geometry, fields and Jacobians);
* the Liouville pieces (:class:`~gearsym.symbolic.liouville.Liouville`: its functions and flags);
* :func:`structure_payload` (everything, checked bit for bit) and :func:`restore_structure`, whose
  structure carries a :class:`Restorer` for the layers below (they never import the store).
"""

from __future__ import annotations

import functools
import json
from typing import Any, Callable

from ..codegen import CompiledModel, _Generated, compile_model, derive
from ..model.spec import Structure
from ..symbolic.liouville import Liouville, derive_liouville, liouville
from .source import Deferred, function_from_source, generated_source, same_function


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
    """The names of :func:`gearsym.symbolic.regions.symbolic_model` read from an entry.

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
    from ..symbolic.regions import symbolic_model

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


class _StoredChecks:
    """``gearsym.model.spec._NumericChecks`` restored from an entry."""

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
    s = object.__new__(Structure)
    d = payload["structure"]
    for k in ("name", "form", "description", "fingerprint"):
        object.__setattr__(s, k, d[k])
    object.__setattr__(s, "coordinates", tuple(d["coordinates"]))
    object.__setattr__(s, "parameters", tuple(d["parameters"]))
    s.__dict__["harmonics"] = int(d["harmonics"])
    s.__dict__["_stored"] = payload
    s.__dict__["_rebuild"] = rebuild
    s.__dict__["_restore"] = Restorer(payload)
    return s


class Restorer:
    """What a restored structure carries for the layers below the store (its ``_restore``): the
    numeric checks (:class:`~gearsym.model.spec.Structure`), the compiled model
    (:func:`gearsym.codegen.compile_model`) and the Liouville pieces
    (:func:`gearsym.symbolic.liouville.liouville`) from its entry, with no SymPy.  Those layers
    call it and never import the store; it travels with the structure (pickled by reference to
    this class, the entry as its data) to a worker process."""

    def __init__(self, payload: dict) -> None:
        self.payload = payload

    def numeric_checks(self) -> _StoredChecks:
        """The structure's numeric checks (:func:`numeric_checks`)."""
        return numeric_checks(self.payload)

    def compiled(self, structure) -> CompiledModel:
        """The structure's compiled model from the entry's generated source."""
        return _from_payload(structure, self.payload["compiled"])

    def liouville(self, structure) -> Liouville:
        """The structure's Liouville pieces from the entry (expressions derived on first use)."""
        return _restore_liouville(structure, self.payload["liouville"])


# -- the compiled model ----------------------------------------------------------------------
#: Most regions whose fields and Jacobians an entry of the store holds (3^E regions grow fast;
#: beyond this the fields are derived on first use, as they are without a store).
STORED_REGIONS = 27


def compiled_payload(cm: CompiledModel, values: tuple[float, ...]) -> dict | None:
    """The part of a store entry (:mod:`gearsym.store`) that restores ``cm`` without SymPy:
    the generated source of each numeric function, the argument order and table parameters.

    Each function is checked: restored from its source it gives the same bits as ``cm``'s at
    ``values`` (and the fields at a sample state); None when one does not (nothing is stored).
    """
    out = {"harmonics": cm.harmonics, "arg_order": cm.arg_order,
           "table_parameters": list(cm.table_parameters)}
    for name in ("coefficients", "jump_coefficients", "boundary_values", "geometry_values"):
        fn = getattr(cm, name)
        rec = generated_source(fn)
        if not same_function(fn, rec, values):
            return None
        out[name] = rec
    state = tuple(0.1 * (k + 1) for k in range(cm.dimension))
    for kind in ("fields", "jacobians"):
        recs = []
        if cm.regions <= STORED_REGIONS:
            for fn in getattr(cm, kind):
                rec = generated_source(fn)
                if not same_function(fn, rec, (0.3, *state, *values)):
                    return None
                recs.append(rec)
        out[kind] = recs
    return out


def _restored(records: list, derived: Callable[[], tuple], label: str, count: int) -> _Generated:
    """Per-region functions of a restored compiled model: from the entry's source when it holds
    them, else (or for the mpmath fields) from the SymPy derivation, on first access."""
    def gen(label: str, i: int) -> Callable:
        if i < len(records):
            return function_from_source(records[i], f"{label}[{i}]")
        return derived()[i]

    return _Generated(gen, label, range(count))


def _derived(structure: Structure) -> CompiledModel:
    """The compiled model of ``structure`` derived with SymPy (what a restored one falls back on)."""
    hit = _DERIVED.get(structure.fingerprint)
    if hit is None:
        hit = _DERIVED[structure.fingerprint] = derive(structure)
    return hit


_DERIVED: dict[str, CompiledModel] = {}


def _from_payload(structure: Structure, data: dict) -> CompiledModel:
    """A :class:`CompiledModel` from a store entry (no SymPy until a symbolic part is read)."""
    name = structure.name
    fn = lambda k: function_from_source(data[k], f"{name}.{k}")  # noqa: E731
    view = SymbolicView(structure.__dict__["_stored"]["symbolic"], structure)
    R = len(view.regions)
    real = Deferred(lambda: _derived(structure))
    fields = _restored(data["fields"], lambda: real.fields, f"{name}.fields", R)
    jacs = _restored(data["jacobians"], lambda: real.jacobians, f"{name}.jacobians", R)
    mps = _restored([], lambda: real.mp_fields, f"{name}.mp_fields", R)
    return CompiledModel(structure, view, int(data["harmonics"]), fields, jacs, mps,
                         fn("coefficients"), fn("jump_coefficients"), fn("boundary_values"),
                         tuple(data["table_parameters"]), data["arg_order"],
                         Deferred(lambda: real.A_symbolic), Deferred(lambda: real.W_symbolic),
                         fn("geometry_values"))


# -- the Liouville invariant -----------------------------------------------------------------
class _StoredLiouville(Liouville):
    """A :class:`Liouville` from a store entry: functions and flags as data; ``trace`` and
    ``det_s`` (SymPy expressions) derived on first access."""

    def __getattr__(self, name: str):
        d = object.__getattribute__(self, "__dict__")
        if name in ("trace", "det_s") and "_structure" in d:
            real = derive_liouville(d["_structure"])
            object.__setattr__(self, "trace", real.trace)
            object.__setattr__(self, "det_s", real.det_s)
            return d[name]
        raise AttributeError(name)


def liouville_payload(L: Liouville, structure: Structure, values: tuple[float, ...]) -> dict | None:
    """The part of a store entry (:mod:`gearsym.store`) that restores ``L`` without SymPy;
    None when a restored function would not give the same bits at ``values``."""
    args = (0.3, *(0.1 * (k + 1) for k in range(2 * structure.n)), *values)
    trace = [generated_source(f) for f in L.trace_fn]
    det = {str(c): generated_source(f) for c, f in L.det_fn.items()}
    if not all(same_function(f, r, args) for f, r in zip(L.trace_fn, trace)):
        return None
    if not all(same_function(L.det_fn[int(c)], r, args) for c, r in det.items()):
        return None
    return {"trace_fn": trace, "det_fn": det, "uniform": L.uniform, "constant": list(L.constant)}


def _restore_liouville(structure: Structure, data: dict) -> Liouville:
    L = object.__new__(_StoredLiouville)
    object.__setattr__(L, "trace_fn", tuple(function_from_source(r, "trace") for r in data["trace_fn"]))
    object.__setattr__(L, "det_fn", {int(c): function_from_source(r, "det S") for c, r in data["det_fn"].items()})
    object.__setattr__(L, "uniform", bool(data["uniform"]))
    object.__setattr__(L, "constant", tuple(bool(c) for c in data["constant"]))
    L.__dict__["_structure"] = structure
    return L
