"""A model from a file or a table: :func:`load_model`, the one way to read a model file.

A model file is any gearsym configuration file (``gearsym/examples/*.toml``): its ``[model]``
table gives the model (:func:`gearsym.model.toml.model_from_table`: the paper's shorthand, the gear
form, the element form, a named train form; through the store of compiled models when it is
imported, :func:`gearsym.model.convert.table_model`, as the commands read it, so a model read
before needs no SymPy), and a ``[gear]`` table of physical data
(:func:`gearsym.physical.units.gear_from_table`) gives the model when there is no ``[model]`` and
in any case its physical scaling (``Model.physical``: omega_0, the half backlash b, k0 and the unit
conversions).  The options of the commands (top-level keys, ``[run]``, a table named after a
command) are not part of the model and are ignored.  Nothing in the file is evaluated.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..params import GearParams, load_toml
from ..model.convert import as_model, table_model
from ..model.spec import Model

#: The folder of the shipped model files (``gearsym/examples/*.toml``).
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def load_model(source: Any) -> Model:
    """The :class:`~gearsym.model.spec.Model` of a model file, of a ``[model]`` table, or of a model.

    Bad input (a missing file, invalid TOML, a file with neither table, a bad key or value) is an
    :class:`~gearsym.errors.InputError` of one line naming it.

    Parameters
    ----------
    source : a path (str or path-like) of a TOML file with a ``[model]`` and/or a ``[gear]``
        table; or a dict, read as the ``[model]`` table itself; or a Model (returned as it is) or a
        GearParams (the paper's model at those values).

    >>> load_model({"f_av": 0.1}).as_dict()
    {'xi': 0.024, 'k1': 0.06, 'omega': 0.61, 'f_e': 0.25, 'f_av': 0.1, 'phi': 0.0}
    >>> load_model(EXAMPLES / "spur_gear.toml").physical.pinion_teeth
    25
    >>> load_model({"f_av": "high"})
    Traceback (most recent call last):
    ...
    gearsym.errors.InputError: [model]: f_av = 'high' is not a number
    """
    if isinstance(source, Model):
        return source
    if isinstance(source, GearParams):
        return as_model(source)
    if isinstance(source, dict):
        return table_model(source, where="[model]")
    if not isinstance(source, (str, os.PathLike)):
        raise InputError(f"load_model({source!r}): give the path of a model file, a [model] table "
                         f"(dict) or a Model, not a {type(source).__name__}")
    path = os.fspath(source)
    data = load_toml(path)
    if "model" not in data and "gear" not in data:
        raise InputError(f"model file {path!r} has neither a [model] nor a [gear] table; "
                         "give a file such as gearsym/examples/gear_general.toml")
    model = None
    if "model" in data:
        table = data["model"]
        if not isinstance(table, dict):
            raise InputError(f"model file {path!r}: model = {table!r} must be a table ([model] with its keys)")
        model = table_model(table, where=f"model file {path!r} [model]")
    if "gear" in data:
        from .units import gear_from_table

        gear = gear_from_table(data["gear"], where=f"model file {path!r} [gear]")
        model = gear.model if model is None else model
        model = Model(model.structure, model.values, gear)
    return model
