"""Generated source as data: the text :func:`sympy.lambdify` wrote for a function and the origin
of every global it reads, so that a later process runs the same code in the same namespace and
gets the same bits (:func:`generated_source`, :func:`function_from_source`, :func:`same_function`),
and :class:`Deferred`, a value only SymPy can give, derived on first use.  Standard library only
(numpy on use): the store's entries are built from these records.
"""

from __future__ import annotations

import builtins
import importlib
from typing import Any, Callable

#: The modules whose names generated code may read (the namespaces of lambdify's "numpy" and
#: "math" printers); a function reading anything else is not stored.
_MODULES = ("numpy", "numpy.linalg", "math", "builtins")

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
