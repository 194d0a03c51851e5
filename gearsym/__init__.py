"""gearsym: symbolic-numeric toolkit for the nonsmooth vibration of a gear pair with backlash.

The model is eq. (7)-(8) of He et al., Discrete Dyn. Nat. Soc. 2018, 3498057:

    u'' + 2 xi u' + (1 + k1 cos(omega t)) f(u) = f_av + f_e omega^2 cos(omega t + phi)

and every member of its class of clearance models (model files, ``gearsym/examples/*.toml``).
``import gearsym as gs`` gives the public face (:mod:`gearsym.face`): ``gs.load_model``,
``gs.paper_model``, ``gs.periodic_orbit``, ``gs.simulate``, ...; the names are resolved on first
use (PEP 562), so importing gearsym loads neither NumPy, SciPy, numba nor SymPy.

>>> import gearsym as gs
>>> m = gs.load_model(gs.EXAMPLES / "gear_general.toml")
>>> m.with_(f_av=0.1).f_av
0.1
"""

from importlib import import_module as _import_module
from importlib.metadata import PackageNotFoundError as _PackageNotFoundError
from importlib.metadata import version as _version

try:
    __version__ = _version("gearsym")
except _PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0+unknown"

#: Every public name -> the module that defines it (imported on first use).
_LAZY = {
    "InputError": "gearsym.errors",
    "NumericalFault": "gearsym.errors",
    "PAPER": "gearsym.params",
    "GearParams": "gearsym.params",
    **{name: "gearsym.face" for name in (
        "EXAMPLES", "Model", "load_model", "paper_model", "gear_model",
        "simulate", "periodic_orbit", "continue_orbit", "continue_curve", "resonant_grazing_point",
        "lyapunov_spectrum", "bifurcation_sweep", "map2d", "frequency_response", "find_attractors",
        "verify", "derive", "reduction", "saltation_matrices", "Simulation", "Orbit", "Continuation",
        "Curve", "ResonantPoint", "Lyapunov", "Bifurcation", "Map", "Response", "Attractors",
        "Verification")},
}

__all__ = ["__version__", *_LAZY]


def __getattr__(name: str):
    """The public name ``name`` from its module (:data:`_LAZY`), kept once looked up."""
    try:
        module = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module 'gearsym' has no attribute {name!r}") from None
    value = getattr(_import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY})
