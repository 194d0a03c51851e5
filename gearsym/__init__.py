"""gearsym: symbolic-numeric toolkit for the nonsmooth vibration of a gear pair with backlash.

The model is eq. (7)-(8) of He et al., Discrete Dyn. Nat. Soc. 2018, 3498057:

    u'' + 2 xi u' + (1 + k1 cos(omega t)) f(u) = f_av + f_e omega^2 cos(omega t + phi)
"""

from importlib.metadata import PackageNotFoundError, version as _version

from .errors import InputError as InputError
from .errors import NumericalFault as NumericalFault
from .params import PAPER as PAPER
from .params import GearParams as GearParams

try:
    __version__ = _version("gearsym")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0+unknown"
