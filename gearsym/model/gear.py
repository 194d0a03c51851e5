"""The 1-DOF gear form of the model class, the paper's model, and the rectangular-wave stiffness.

The gear form (He et al. 2018, eq. (2) made dimensionless; eq. (7)-(8) is its one-harmonic case)::

    u'' + 2 xi d(u) u' + k(t) f(u) = f_av + omega^2 sum_m m^2 f_e,m cos(m omega t + phi_m),
    k(t) = 1 + sum_m k_m cos(m omega t + psi_m),

``f`` the dead zone on ``[-backlash_back, 1]`` and ``d(u) = 1`` (``damping = "always"``) or
``d = 0`` inside the gap (``"contact"``).  The forcing is the transmission error
``e(t) = sum_m e_m cos(m omega_h t + phi_m)`` entering through ``m_e e''(t)``, hence
``omega^2 m^2``.

Parameter names (the keys of a model file and of :meth:`Model.with_`): ``xi, omega, f_av``,
``k1 .. kH`` (stiffness harmonics), ``psi1 .. psiH`` (their phases, only when given),
``f_e, f_e2 .. `` and ``phi, phi2 ..`` (transmission-error harmonics: the first keeps the paper's
names), ``backlash_back`` (only when given).  With one harmonic of each, no phases, symmetric
backlash and ``damping = "always"`` the structure *is* the paper's, symbol for symbol.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Sequence

import sympy as sp

from ..errors import InputError
from .spec import Element, Forcing, Harmonic, Model, Structure

#: The paper's symbols (real, with the signs the derivation's simplifications rely on).
XI = sp.Symbol("xi", nonnegative=True)
K1 = sp.Symbol("k1", nonnegative=True)
OMEGA = sp.Symbol("omega", positive=True)
F_E = sp.Symbol("f_e", real=True)
F_AV = sp.Symbol("f_av", real=True)
PHI = sp.Symbol("phi", real=True)

#: The paper's parameter values (Section 3.3 and 4), f_av = 0.08 a load of Section 5.
PAPER_VALUES = {"xi": 0.024, "k1": 0.06, "omega": 0.61, "f_e": 0.25, "f_av": 0.08, "phi": 0.0}


def _sym(name: str, **assumptions) -> sp.Symbol:
    return sp.Symbol(name, **assumptions)


@lru_cache(maxsize=64)
def gear_structure(n_stiffness: int = 1, n_error: int = 1, stiffness_phase: bool = False,
                   asymmetric: bool = False, damping: str = "always") -> Structure:
    """The gear-form :class:`Structure` with the given numbers of harmonics and options.

    ``gear_structure()`` is the paper's model (eq. (7)): parameters ``(xi, k1, omega, f_e, f_av,
    phi)`` in that order.  More harmonics append ``k2 ..``, ``f_e2 ..``, ``phi2 ..`` (and
    ``psi1 ..``, ``backlash_back`` when asked for) after them.

    >>> gear_structure().parameters
    ('xi', 'k1', 'omega', 'f_e', 'f_av', 'phi')
    """
    if damping not in ("always", "contact"):
        raise InputError(f"damping = {damping!r}; allowed: 'always', 'contact'")
    if n_stiffness < 0 or n_error < 0:
        raise InputError("harmonic counts must be >= 0")
    names: list[str] = ["xi"]
    syms: list[sp.Symbol] = [XI]
    ks = []
    for m in range(1, n_stiffness + 1):
        ks.append(K1 if m == 1 else _sym(f"k{m}", real=True))
    names += [f"k{m}" for m in range(1, n_stiffness + 1)][:1]
    syms += ks[:1]
    names.append("omega")
    syms.append(OMEGA)
    fes, phis = [], []
    for m in range(1, n_error + 1):
        fes.append(F_E if m == 1 else _sym(f"f_e{m}", real=True))
        phis.append(PHI if m == 1 else _sym(f"phi{m}", real=True))
    names += ["f_e"][: min(1, n_error)]
    syms += fes[:1]
    names.append("f_av")
    syms.append(F_AV)
    names += ["phi"][: min(1, n_error)]
    syms += phis[:1]
    # the extra harmonics after the paper's six, in a fixed order
    for m in range(2, n_stiffness + 1):
        names.append(f"k{m}")
        syms.append(ks[m - 1])
    psis = []
    if stiffness_phase:
        for m in range(1, n_stiffness + 1):
            psis.append(_sym(f"psi{m}", real=True))
            names.append(f"psi{m}")
            syms.append(psis[-1])
    for m in range(2, n_error + 1):
        names += [f"f_e{m}", f"phi{m}"]
        syms += [fes[m - 1], phis[m - 1]]
    back = sp.Integer(1)
    if asymmetric:
        back = _sym("b_b", positive=True)
        names.append("backlash_back")
        syms.append(back)
    one, zero = sp.Integer(1), sp.Integer(0)
    stiff = tuple(Harmonic(m, ks[m - 1], psis[m - 1] if stiffness_phase else zero)
                  for m in range(1, n_stiffness + 1))
    mesh = Element("mesh", (one,), one, back, one, stiff, 2 * XI, damping)
    forcing = tuple(Forcing(m, (fes[m - 1] * m**2 * OMEGA**2,), phis[m - 1])
                    for m in range(1, n_error + 1))
    paper = (n_stiffness, n_error, stiffness_phase, asymmetric, damping) == (1, 1, False, False, "always")
    return Structure(
        name="paper" if paper else "gear",
        coordinates=("u",),
        mass=((one,),),
        damping=((zero,),),
        stiffness=((zero,),),
        load=(F_AV,),
        forcing=forcing,
        elements=(mesh,),
        parameters=tuple(names),
        symbols=tuple(syms),
        form="gear",
        description="1-DOF gear pair with backlash (He et al. 2018, eq. (2), (7)-(8))",
    )


def paper_model(**values: float) -> Model:
    """The paper's model (eq. (7)-(8)) at the paper's values, with any of them changed.

    >>> paper_model(f_av=0.1).as_dict()
    {'xi': 0.024, 'k1': 0.06, 'omega': 0.61, 'f_e': 0.25, 'f_av': 0.1, 'phi': 0.0}
    """
    return Model(gear_structure(), tuple(PAPER_VALUES.values())).with_(**values)


def _as_list(name: str, value, default: float | None = None) -> list[float]:
    if isinstance(value, (list, tuple)):
        if not value:
            raise InputError(f"{name} = [] is empty; give at least one value")
        return list(value)
    return [value]


def gear_model(*, xi: float = 0.024, omega: float = 0.61, f_av: float = 0.08,
               k: float | Sequence[float] = 0.06, k_phase: Sequence[float] | float | None = None,
               f_e: float | Sequence[float] = 0.25, phi: Sequence[float] | float | None = None,
               backlash_back: float | None = None, damping: str = "always") -> Model:
    """The gear form from its keys (see the module docstring); scalars mean one harmonic.

    ``k`` lists k_1, k_2, ... (``k = 0.06`` means ``[0.06]``), ``k_phase`` their phases psi_m
    (default 0), ``f_e`` and ``phi`` the transmission-error harmonics and phases, ``backlash_back``
    the back-side gap over the drive-side gap (default 1), ``damping`` ``"always"`` or
    ``"contact"``.  Bad input is an InputError naming it.

    >>> m = gear_model(k=[0.06, 0.03], f_e=[0.25, 0.04], phi=[0.0, 1.3], backlash_back=0.6,
    ...                damping="contact")
    >>> m.parameters
    ('xi', 'k1', 'omega', 'f_e', 'f_av', 'phi', 'k2', 'f_e2', 'phi2', 'backlash_back')
    """
    ks = _as_list("k", k)
    fes = _as_list("f_e", f_e)
    phis = [0.0] * len(fes) if phi is None else _as_list("phi", phi)
    if len(phis) != len(fes):
        raise InputError(f"phi has {len(phis)} values but f_e has {len(fes)}; give one phase per "
                         "transmission-error harmonic")
    psis = None if k_phase is None else _as_list("k_phase", k_phase)
    if psis is not None and len(psis) != len(ks):
        raise InputError(f"k_phase has {len(psis)} values but k has {len(ks)}; give one phase per "
                         "stiffness harmonic")
    s = gear_structure(len(ks), len(fes), psis is not None, backlash_back is not None, damping)
    vals: dict[str, float] = {"xi": xi, "omega": omega, "f_av": f_av}
    for m, v in enumerate(ks, 1):
        vals[f"k{m}"] = v
    for m, v in enumerate(fes, 1):
        vals["f_e" if m == 1 else f"f_e{m}"] = v
    for m, v in enumerate(phis, 1):
        vals["phi" if m == 1 else f"phi{m}"] = v
    for m, v in enumerate(psis or [], 1):
        vals[f"psi{m}"] = v
    if backlash_back is not None:
        vals["backlash_back"] = backlash_back
    return Model(s, tuple(vals[n] for n in s.parameters))


# ---------------------------------------------------------------------------------------------
# Rectangular-wave mesh stiffness (double/single tooth contact)

_TH = sp.Symbol("theta", real=True)
_EPS = sp.Symbol("epsilon", positive=True)
_R = sp.Symbol("r", positive=True)
_M = sp.Symbol("m", integer=True, positive=True)


@lru_cache(maxsize=1)
def rectangular_wave_series() -> tuple[sp.Expr, sp.Expr]:
    """SymPy's Fourier coefficients of the normalised rectangular-wave stiffness.

    Over one mesh cycle theta in [-pi, pi) two tooth pairs are in contact for the fraction
    ``epsilon - 1`` of the cycle (centred on theta = 0) with stiffness ``r`` times the single-pair
    stiffness, one pair for the rest.  Returns ``(mean, a_m)`` with the wave written
    ``k(theta) = mean * (1 + sum_m (a_m / mean) cos(m theta))``; the mean and the cosine
    coefficients are the integrals ``(1/2pi) int k`` and ``(1/pi) int k cos(m theta)``, computed
    by :func:`sympy.integrate` (the sine coefficients vanish by symmetry).

    >>> mean, a = rectangular_wave_series()
    >>> sp.simplify(mean - (1 + (_R - 1) * (_EPS - 1)))
    0
    """
    half = sp.pi * (_EPS - 1)  # half-width of the double-contact interval
    wave_double, wave_single = _R, sp.Integer(1)
    mean = (sp.integrate(wave_double, (_TH, -half, half))
            + sp.integrate(wave_single, (_TH, half, sp.pi))
            + sp.integrate(wave_single, (_TH, -sp.pi, -half))) / (2 * sp.pi)
    am = (sp.integrate(wave_double * sp.cos(_M * _TH), (_TH, -half, half))
          + sp.integrate(wave_single * sp.cos(_M * _TH), (_TH, half, sp.pi))
          + sp.integrate(wave_single * sp.cos(_M * _TH), (_TH, -sp.pi, -half))) / sp.pi
    return sp.simplify(mean), sp.simplify(am)


def rectangular_wave(contact_ratio: float, stiffness_ratio: float, harmonics: int) -> list[float]:
    """Relative stiffness harmonics k_1 .. k_N of the rectangular wave (mean normalised to 1).

    ``contact_ratio`` epsilon in (1, 2), ``stiffness_ratio`` r = double/single-pair stiffness > 0,
    ``harmonics`` N >= 1.  Evaluates :func:`rectangular_wave_series` (no formula retyped).

    >>> [round(v, 6) for v in rectangular_wave(1.6, 2.0, 2)]
    [0.378413, -0.116936]
    """
    if not (isinstance(contact_ratio, (int, float)) and 1.0 < contact_ratio < 2.0):
        raise InputError(f"contact_ratio = {contact_ratio!r} must lie in (1, 2)")
    if not (isinstance(stiffness_ratio, (int, float)) and stiffness_ratio > 0
            and math.isfinite(stiffness_ratio)):
        raise InputError(f"stiffness_ratio = {stiffness_ratio!r} must be a positive number")
    if isinstance(harmonics, bool) or not isinstance(harmonics, int) or not 1 <= harmonics <= 64:
        raise InputError(f"harmonics = {harmonics!r} must be an integer in 1..64")
    mean, am = rectangular_wave_series()
    sub = {_EPS: contact_ratio, _R: stiffness_ratio}
    mv = float(mean.subs(sub))
    f = sp.lambdify(_M, am.subs(sub), modules="math")
    return [float(f(m)) / mv for m in range(1, harmonics + 1)]
