"""One conversion from a params-like object (GearParams or Model) to a :class:`Model`."""

from __future__ import annotations

from typing import Any, Callable

from ..errors import InputError
from ..params import GearParams
from .spec import Model


#: Where a GearParams' structure comes from: the store of compiled models (:mod:`gearsym.store`)
#: gives its ``paper_structure`` (no SymPy once it was derived) when it is imported; until then
#: the paper's structure is derived here (:func:`gearsym.model.gear.gear_structure`).
_PAPER_STRUCTURE: list[Callable[[], Any]] = []


def set_paper_structure(source: Callable[[], Any]) -> None:
    """Register the function that gives the paper's structure (the store's: this layer must not
    import the store, which sits above the code generation)."""
    _PAPER_STRUCTURE[:] = [source]


def paper_structure() -> Any:
    """The paper's structure: from the registered source (the store), else derived.

    >>> paper_structure().parameters
    ('xi', 'k1', 'omega', 'f_e', 'f_av', 'phi')
    """
    if _PAPER_STRUCTURE:
        return _PAPER_STRUCTURE[0]()
    from .gear import gear_structure

    return gear_structure()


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
