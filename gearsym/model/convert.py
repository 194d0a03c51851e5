"""One conversion from a params-like object (GearParams or Model) to a :class:`Model`."""

from __future__ import annotations

from typing import Any

from ..errors import InputError
from ..params import GearParams
from .spec import Model


#: The store of compiled models (:mod:`gearsym.store`), registered when it is imported: the one
#: source of the structures this layer gives out, the paper's (a GearParams) and a ``[model]``
#: table's (a model file), so that a model derived before needs no SymPy.  This layer must not
#: import the store, which sits above the code generation; until it is registered, the
#: structures are derived here (:func:`gearsym.model.gear.gear_structure`,
#: :func:`gearsym.model.toml.model_from_table`).
_STORE: list[Any] = []


def register_store(store: Any) -> None:
    """Register the store: an object with ``paper_structure()`` and ``model_from_table(table,
    where)`` (the module :mod:`gearsym.store` registers itself when it is imported)."""
    _STORE[:] = [store]


def paper_structure() -> Any:
    """The paper's structure: from the registered store, else derived.

    >>> paper_structure().parameters
    ('xi', 'k1', 'omega', 'f_e', 'f_av', 'phi')
    """
    if _STORE:
        return _STORE[0].paper_structure()
    from .gear import gear_structure

    return gear_structure()


def table_model(table: Any, where: str = "[model]") -> Model:
    """The :class:`Model` of a ``[model]`` table: from the registered store, else parsed
    (:func:`gearsym.model.toml.model_from_table`).

    >>> table_model({"k": [0.06, 0.03]}).parameters[-1]
    'k2'
    """
    if _STORE:
        return _STORE[0].model_from_table(table, where)
    from .toml import model_from_table

    return model_from_table(table, where)


def as_model(params: Any) -> Model:
    """The :class:`Model` of ``params``: a Model itself, or a GearParams as the paper's model.

    >>> from gearsym import GearParams
    >>> as_model(GearParams(f_av=0.1)).f_av
    0.1
    """
    if isinstance(params, Model):
        return params
    return Model(*model_values(params))


def model_values(params: Any) -> tuple[Any, tuple[float, ...]]:
    """``(structure, values)`` of :func:`as_model`'s Model, without building (and validating
    again) a Model for a GearParams, which validated its values itself; for batches of many
    parameter sets.

    >>> from gearsym import GearParams
    >>> model_values(GearParams(f_av=0.1))[1]
    (0.024, 0.06, 0.61, 0.25, 0.1, 0.0)
    """
    if isinstance(params, Model):
        return params.structure, params.values
    if isinstance(params, GearParams):
        return paper_structure(), (params.xi, params.k1, params.omega, params.f_e, params.f_av,
                                  params.phi)
    raise InputError(f"params must be a GearParams or a Model, got {type(params).__name__}")


def check_params(params: Any, what: str = "params") -> Any:
    """``params`` itself when it is a GearParams or a Model; an InputError naming it otherwise.

    >>> from gearsym import GearParams
    >>> check_params(GearParams()).f_av
    0.08
    """
    if isinstance(params, (GearParams, Model)):
        return params
    raise InputError(f"{what} must be a GearParams or a Model, got {type(params).__name__}")


def parameter_names(params: Any) -> tuple[str, ...]:
    """The names of the parameters of ``params``'s model, in its fixed order."""
    return as_model(params).parameters


def check_parameter(params: Any, name: Any, what: str = "parameter") -> str:
    """``name`` when it is a parameter of ``params``'s model; one-line InputError otherwise."""
    import difflib

    names = parameter_names(params)
    if not isinstance(name, str) or name not in names:
        near = difflib.get_close_matches(str(name), names, n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        raise InputError(f"unknown {what} {name!r}{hint}; allowed: {', '.join(names)}")
    return name
