"""The model as data: :class:`Model` (structure + values), the gear form, the model-file forms.

``paper_model()`` is the paper's eq. (7)-(8); ``gear_model(...)`` the 1-DOF gear form with
harmonics, asymmetric backlash and contact damping; ``as_model`` turns a :class:`~gearsym.params.GearParams` (the paper-parameter
shorthand) or a Model into a Model.  Model files with their physical ``[gear]`` data are read
above the derivation, by :func:`gearsym.physical.files.load_model`.

The names are loaded on first use (PEP 562): the model forms and their derivations import SymPy,
which a model restored from the store of compiled models (:mod:`gearsym.store`) never needs.
"""

from __future__ import annotations

import importlib

#: public name -> the module of this package that defines it
_NAMES = {
    "gear_model": "gear",
    "gear_structure": "gear",
    "paper_model": "gear",
    "rectangular_wave": "gear",
    "Element": "spec",
    "Forcing": "spec",
    "Harmonic": "spec",
    "Model": "spec",
    "Structure": "spec",
    "as_model": "convert",
}

__all__ = sorted(_NAMES)


def __getattr__(name: str):
    module = _NAMES.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_NAMES))
