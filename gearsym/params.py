"""Model parameters of the dimensionless gear-pair equation (He et al. 2018, eq. (7)).

    u'' + 2 xi u' + (1 + k1 cos(omega t)) f(u) = f_av + f_e omega^2 cos(omega t + phi)

with ``f`` the dead zone of half-width 1 (eq. (8)).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any

from .errors import InputError

PARAM_NAMES = ("xi", "k1", "omega", "f_e", "f_av", "phi")
PARAM_DOC = {
    "xi": "damping ratio xi = c / (2 sqrt(m_e k0)), >= 0",
    "k1": "relative mesh-stiffness fluctuation, 0 <= k1 < 1",
    "omega": "dimensionless mesh frequency omega = omega_h / omega_0, > 0",
    "f_e": "transmission-error amplitude f_e = e_m / b",
    "f_av": "dimensionless mean load f_av = F_av / (b k0)",
    "phi": "phase of the transmission error (rad)",
}


def _check_real(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        try:
            import numpy as np

            if isinstance(value, np.floating | np.integer):
                value = float(value)
            else:
                raise TypeError
        except TypeError:
            raise InputError(f"{name}={value!r} is not a real number; {PARAM_DOC[name]}") from None
    value = float(value)
    if not math.isfinite(value):
        raise InputError(f"{name}={value} is not finite; {PARAM_DOC[name]}")
    return value


@dataclass(frozen=True)
class GearParams:
    """Parameters of the dimensionless model (7)-(8), validated on construction.

    Parameters
    ----------
    xi : damping ratio, ``xi >= 0`` (paper: 0.024).
    k1 : mesh-stiffness fluctuation, ``0 <= k1 < 1`` so that ``k(t) = 1 + k1 cos(omega t) > 0``
        (paper: 0.06).
    omega : mesh frequency, ``omega > 0`` (paper: 0.61).
    f_e : transmission-error amplitude (paper: 0.25).
    f_av : mean load, the parameter the paper varies (default 0.08, a load of Section 5).
    phi : phase of the transmission-error excitation in rad (paper: 0).

    Examples
    --------
    >>> p = GearParams(f_av=0.1)
    >>> round(p.period, 6)
    10.300304
    >>> GearParams(omega=0)
    Traceback (most recent call last):
    ...
    gearsym.errors.InputError: omega=0.0 must be > 0; dimensionless mesh frequency omega = omega_h / omega_0, > 0
    """

    xi: float = 0.024
    k1: float = 0.06
    omega: float = 0.61
    f_e: float = 0.25
    f_av: float = 0.08
    phi: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(self, f.name, _check_real(f.name, getattr(self, f.name)))
        if self.omega <= 0:
            raise InputError(f"omega={self.omega} must be > 0; {PARAM_DOC['omega']}")
        if self.xi < 0:
            raise InputError(f"xi={self.xi} must be >= 0; {PARAM_DOC['xi']}")
        if not (0 <= self.k1 < 1):
            raise InputError(f"k1={self.k1} must satisfy 0 <= k1 < 1; {PARAM_DOC['k1']}")

    @property
    def period(self) -> float:
        """Forcing period T = 2 pi / omega (dimensionless time)."""
        return 2.0 * math.pi / self.omega

    def with_(self, **changes: float) -> "GearParams":
        """A copy with some parameters changed (validated again).

        >>> GearParams().with_(f_av=0.2).f_av
        0.2
        """
        unknown = set(changes) - set(PARAM_NAMES)
        if unknown:
            raise InputError(
                f"unknown parameter {sorted(unknown)[0]!r}; allowed: {', '.join(PARAM_NAMES)}"
            )
        return replace(self, **changes)

    def as_dict(self) -> dict[str, float]:
        """The parameters as a plain dict (for JSON metadata)."""
        return asdict(self)


#: The paper's parameter set (Section 3.3 and 4): xi=0.024, k1=0.06, omega=0.61, f_e=0.25, phi=0.
PAPER = GearParams()


def load_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML configuration file into a dict; a missing or malformed file is an InputError.

    The file is parsed with :mod:`tomllib` (no code is evaluated).
    """
    p = Path(path)
    try:
        with p.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise InputError(f"config file {str(p)!r} does not exist; give a readable .toml file") from None
    except IsADirectoryError:
        raise InputError(f"config file {str(p)!r} is a directory; give a readable .toml file") from None
    except PermissionError:
        raise InputError(f"config file {str(p)!r} cannot be read (permission denied)") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"config file {str(p)!r} is not valid TOML: {exc}") from None
