"""Physical units: the ``[gear]`` section of a model file and the scales back to engineering units.

A ``[gear]`` table gives a spur pair in dimensional data, every quantity a unit string checked by
`pint <https://pint.readthedocs.io>`_ (a misspelt unit or one of the wrong dimension is an
:class:`~gearsym.errors.InputError` naming the key)::

    [gear]
    pinion_inertia = "2.5e-4 kg*m**2"      # I_p
    gear_inertia = "1.0e-3 kg*m**2"        # I_g
    pinion_base_radius = "28 mm"           # R_p
    gear_base_radius = "56 mm"             # R_g
    mesh_stiffness = "3.0e8 N/m"           # k_0, mean mesh stiffness
    stiffness_harmonics = ["1.8e7 N/m"]    # kappa_m, amplitudes of the mesh-frequency harmonics
    damping_ratio = 0.05                   # xi (or damping = "... N*s/m", the coefficient c)
    backlash = "40 um"                     # total backlash 2 b (the dead zone is [-b, b])
    error_amplitudes = ["5 um"]            # e_m, static transmission error harmonics
    error_phases = ["0 rad"]               # phi_m (optional, default 0)
    input_torque = "50 N*m"                # T_p (T_g = T_p R_g / R_p: static balance)
    pinion_speed = "3000 rpm"              # or mesh_frequency = "1500 Hz"
    pinion_teeth = 20
    gear_teeth = 40

The conversion is the SymPy reduction of eqs. (3)-(7) evaluated numerically
(:mod:`gearsym.symbolic.reduction`): the effective mass ``m_e`` and mean load ``F_av`` are the
expressions derived from (3)-(4), and the dimensionless groups are the right-hand sides of the
derived definitions (``omega_0 = sqrt(k_0/m_e)``, ``xi = c / (2 sqrt(m_e k_0))``, ``omega =
omega_h/omega_0``, ``f_av = F_av/(b k_0)``, ``f_e,m = e_m/b``, ``k_m = kappa_m/k_0``), with
``omega_h = 2 pi n_p z_p`` the mesh frequency of a pinion turning at ``n_p`` rev/s.
:func:`physical_gear` inverts the definitions (``sp.solve``) for the round trip.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

from ..errors import InputError

#: key -> (pint dimensionality, description); list-valued keys hold one entry per harmonic.
GEAR_KEYS = {
    "pinion_inertia": ("[mass] * [length] ** 2", "I_p, pinion polar moment of inertia"),
    "gear_inertia": ("[mass] * [length] ** 2", "I_g, gear polar moment of inertia"),
    "pinion_base_radius": ("[length]", "R_p, pinion base radius"),
    "gear_base_radius": ("[length]", "R_g, gear base radius"),
    "mesh_stiffness": ("[mass] / [time] ** 2", "k_0, mean mesh stiffness (N/m)"),
    "stiffness_harmonics": ("[mass] / [time] ** 2", "kappa_m, stiffness harmonic amplitudes (list)"),
    "damping_ratio": ("", "xi, mesh damping ratio (a number)"),
    "damping": ("[mass] / [time]", "c, mesh damping coefficient (N*s/m), instead of damping_ratio"),
    "backlash": ("[length]", "total backlash 2 b along the line of action"),
    "error_amplitudes": ("[length]", "e_m, transmission-error harmonic amplitudes (list)"),
    "error_phases": ("", "phi_m, transmission-error phases (list, angle units)"),
    "input_torque": ("[mass] * [length] ** 2 / [time] ** 2", "T_p, pinion torque"),
    "pinion_speed": ("1 / [time]", "n_p, pinion speed (rpm, rev/s, rad/s; Hz counts revolutions per second)"),
    "mesh_frequency": ("1 / [time]", "f_h = n_p z_p, mesh frequency (Hz: cycles per second, or rad/s), instead of pinion_speed"),
    "pinion_teeth": (None, "z_p, number of pinion teeth (an integer)"),
    "gear_teeth": (None, "z_g, number of gear teeth (an integer)"),
}
REQUIRED = ("pinion_inertia", "gear_inertia", "pinion_base_radius", "gear_base_radius",
            "mesh_stiffness", "backlash", "input_torque", "pinion_teeth")


@lru_cache(maxsize=1)
def registry():
    """The shared pint unit registry."""
    import pint

    return pint.UnitRegistry()


def quantity(where: str, key: str, text: Any, dimension: str):
    """Parse ``text`` (a unit string, or a number for a dimensionless key) into a pint Quantity of
    ``dimension``; an InputError naming the key otherwise.

    >>> round(quantity("[gear]", "backlash", "40 um", "[length]").to("m").magnitude, 12)
    4e-05
    """
    import pint

    ureg = registry()
    if isinstance(text, bool) or not isinstance(text, (str, int, float)):
        raise InputError(f"{where} {key} = {text!r} must be a quantity with its unit, e.g. \"40 um\"")
    try:
        q = ureg.Quantity(text) if isinstance(text, str) else ureg.Quantity(float(text))
    except (pint.errors.UndefinedUnitError, pint.errors.DefinitionSyntaxError, ValueError,
            AttributeError, TypeError, SyntaxError) as exc:
        raise InputError(f"{where} {key} = {text!r}: not a quantity pint understands ({exc})") from None
    if not isinstance(q, ureg.Quantity):
        q = ureg.Quantity(q)
    want = ureg.Quantity(1, "radian").dimensionality if dimension == "" else ureg.get_dimensionality(dimension)
    have = q.dimensionality
    if dimension == "":
        if have != want and have != ureg.Quantity(1).dimensionality:
            raise InputError(f"{where} {key} = {text!r} must be dimensionless (or an angle); it has "
                             f"dimension {have}")
    elif have != want:
        raise InputError(f"{where} {key} = {text!r} has dimension {have}; {key} needs {want} "
                         f"({GEAR_KEYS.get(key, ('', ''))[1]})")
    if not math.isfinite(float(q.to_base_units().magnitude)):
        raise InputError(f"{where} {key} = {text!r} is not finite")
    return q


def _si(q) -> float:
    return float(q.to_base_units().magnitude)


def angular_rate(q) -> float:
    """The angular rate (rad/s) of a quantity of dimension 1/[time]; hertz counts cycles.

    pint defines Hz as 1/s and a radian as dimensionless, so ``"50 Hz"`` alone converts to
    50 rad/s; a frequency in Hz is cycles per second, each cycle 2 pi rad, so a value whose unit
    contains hertz (Hz, kHz, ...) is 2 pi times its SI value.  rpm and rev/s are revolutions
    (2 pi rad in pint), rad/s and 1/s radians.

    >>> ureg = registry()
    >>> [round(angular_rate(ureg.Quantity(t)) / math.pi, 12) for t in ("50 Hz", "3000 rpm", "100 rad/s")]
    [100.0, 100.0, 31.830988618379]
    """
    ureg = registry()
    hertz = any(unit == "hertz" for name, _ in q.unit_items()
                for _, unit, _ in ureg.parse_unit_name(name))
    return (2 * math.pi if hertz else 1.0) * _si(q)


@dataclass(frozen=True)
class PhysicalGear:
    """The SI values of a ``[gear]`` table and the scales of the dimensionless model.

    ``omega_0`` (rad/s) the natural frequency, ``b`` (m) half the backlash, ``k0`` (N/m): the
    dimensionless time is ``omega_0 t``, displacement ``x = b u``, force ``b k0 F``.
    """

    values: dict
    m_e: float
    omega_0: float
    b: float
    k0: float
    pinion_teeth: int
    model: Any

    def dte_um(self, u):
        """DTE in micrometre of dimensionless u (x = b u)."""
        return registry().Quantity(self.b, "m").to("micrometer").magnitude * u

    def force_n(self, f):
        """Mesh force in newton of a dimensionless force (b k0 f)."""
        return self.b * self.k0 * f

    def mesh_hz(self, omega):
        """Mesh frequency (Hz) of the dimensionless omega: omega omega_0 / (2 pi)."""
        return omega * self.omega_0 / (2 * math.pi)

    def pinion_rpm(self, omega):
        """Pinion speed (rpm) of the dimensionless omega: mesh Hz / z_p * 60."""
        rev_per_s = registry().Quantity(self.mesh_hz(omega) / self.pinion_teeth, "revolution/second")
        return rev_per_s.to("rpm").magnitude


def _integer(where: str, key: str, v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < 1:
        raise InputError(f"{where} {key} = {v!r} must be a positive integer")
    return v


def _list(where: str, key: str, v: Any) -> list:
    return v if isinstance(v, list) else [v]


def dimensionless_values(si: dict, n_harmonics: int) -> dict:
    """The dimensionless parameters of SI gear data, by the derived reduction (module docstring).

    ``si`` holds I_p, I_g, R_p, R_g, k_0, c, b, T_p, omega_h and the lists kappa, e, phi.
    Returns xi, omega, f_av, k (list), f_e (list), phi (list) and m_e, omega_0.
    """
    from ..symbolic import reduction as R

    red = R.relative_reduction()
    nd = R.nondimensional_reduction(n_harmonics)
    H = nd.harmonics
    sub = {R.I_p: si["I_p"], R.I_g: si["I_g"], R.R_p: si["R_p"], R.R_g: si["R_g"],
           R.T_p: si["T_p"], R.T_g: si["T_p"] * si["R_g"] / si["R_p"]}
    m_e = float(red.m_e.subs(sub))
    F_av = float(red.F_av.subs(sub))
    defs = {d.lhs: d.rhs for d in nd.definitions}
    sub2 = {R.m_e: m_e, R.k0: si["k0"], R.c: si["c"], R.b: si["b"], R.F_av: F_av,
            R.omega_h: si["omega_h"]}
    omega_0 = float(defs[R.omega_0].subs(sub2))
    sub2[R.omega_0] = omega_0
    for m in range(n_harmonics):
        sub2[H.kappa[m]] = si["kappa"][m]
        sub2[H.e_amp[m]] = si["e"][m]
    from ..symbolic import paper as SM

    out = {"m_e": m_e, "omega_0": omega_0,
           "xi": float(defs[SM.xi].subs(sub2)), "omega": float(defs[SM.omega].subs(sub2)),
           "f_av": float(defs[SM.f_av].subs(sub2)),
           "k": [float(defs[H.k_dimless[m]].subs(sub2)) for m in range(n_harmonics)],
           "f_e": [float(defs[H.f_e_dimless[m]].subs(sub2)) for m in range(n_harmonics)],
           "phi": list(si["phi"])}
    return out


def _c_from_ratio(xi: float, m_e: float, k0: float) -> float:
    """c from the damping ratio: the derived definition of xi solved for c."""
    import sympy as sp

    from ..symbolic import paper as SM
    from ..symbolic import reduction as R

    d = {e.lhs: e.rhs for e in R.nondimensional_reduction(1).definitions}
    sol = sp.solve(sp.Eq(SM.xi, d[SM.xi]), R.c)
    return float(sol[0].subs({SM.xi: xi, R.m_e: m_e, R.k0: k0}))


def gear_from_table(table: Any, where: str = "[gear]") -> PhysicalGear:
    """Parse a ``[gear]`` table (module docstring) into a :class:`PhysicalGear` with its model.

    >>> g = gear_from_table({"pinion_inertia": "2.5e-4 kg*m**2", "gear_inertia": "1e-3 kg*m**2",
    ...     "pinion_base_radius": "28 mm", "gear_base_radius": "56 mm", "mesh_stiffness": "3e8 N/m",
    ...     "stiffness_harmonics": ["1.8e7 N/m"], "damping_ratio": 0.05, "backlash": "40 um",
    ...     "error_amplitudes": ["5 um"], "input_torque": "50 N*m", "pinion_speed": "3000 rpm",
    ...     "pinion_teeth": 20})
    >>> round(g.model.k1, 6), round(g.model.f_e, 6)
    (0.06, 0.25)
    """
    from ..model.gear import gear_model

    if not isinstance(table, dict):
        raise InputError(f"{where} must be a table of quantities")
    unknown = sorted(set(table) - set(GEAR_KEYS))
    if unknown:
        raise InputError(f"{where}: unknown key {unknown[0]!r}; allowed keys: {', '.join(GEAR_KEYS)}")
    missing = [k for k in REQUIRED if k not in table]
    if missing:
        raise InputError(f"{where}: missing key {missing[0]!r} ({GEAR_KEYS[missing[0]][1]})")
    if ("damping" in table) == ("damping_ratio" in table):
        raise InputError(f"{where}: give exactly one of damping_ratio and damping")
    if ("pinion_speed" in table) == ("mesh_frequency" in table):
        raise InputError(f"{where}: give exactly one of pinion_speed and mesh_frequency")

    def q(key):
        return _si(quantity(where, key, table[key], GEAR_KEYS[key][0]))

    def ql(key, default=None):
        if key not in table:
            return default
        return [_si(quantity(where, f"{key}[{i}]", v, GEAR_KEYS[key][0]))
                for i, v in enumerate(_list(where, key, table[key]))]

    z_p = _integer(where, "pinion_teeth", table["pinion_teeth"])
    if "gear_teeth" in table:
        _integer(where, "gear_teeth", table["gear_teeth"])
    kappa = ql("stiffness_harmonics", [0.0])
    e = ql("error_amplitudes", [0.0])
    N = max(len(kappa), len(e))
    kappa += [0.0] * (N - len(kappa))
    e += [0.0] * (N - len(e))
    phi = ql("error_phases", [0.0] * N)
    if len(phi) != N:
        raise InputError(f"{where} error_phases has {len(phi)} entries; give one per harmonic ({N})")
    si = {"I_p": q("pinion_inertia"), "I_g": q("gear_inertia"), "R_p": q("pinion_base_radius"),
          "R_g": q("gear_base_radius"), "k0": q("mesh_stiffness"), "b": 0.5 * q("backlash"),
          "T_p": q("input_torque"), "kappa": kappa, "e": e, "phi": phi}
    for key, name in (("I_p", "pinion_inertia"), ("I_g", "gear_inertia"), ("R_p", "pinion_base_radius"),
                      ("R_g", "gear_base_radius"), ("k0", "mesh_stiffness"), ("b", "backlash")):
        if not si[key] > 0:
            raise InputError(f"{where} {name} = {table[name]!r} must be > 0")
    # The mesh's angular frequency is z_p times the pinion's angular speed; a speed or a mesh
    # frequency in Hz counts cycles (angular_rate: "50 Hz" is 2 pi 50 rad/s, not 50 rad/s).
    if "pinion_speed" in table:
        si["omega_h"] = z_p * angular_rate(quantity(where, "pinion_speed", table["pinion_speed"],
                                                    GEAR_KEYS["pinion_speed"][0]))
    else:
        si["omega_h"] = angular_rate(quantity(where, "mesh_frequency", table["mesh_frequency"],
                                              GEAR_KEYS["mesh_frequency"][0]))
    from ..symbolic.reduction import relative_reduction

    m_e = float(relative_reduction().m_e.subs(_inertia_subs(si)))
    si["c"] = q("damping") if "damping" in table else _c_from_ratio(q("damping_ratio"), m_e, si["k0"])
    if si["c"] < 0:
        raise InputError(f"{where} damping must be >= 0")
    d = dimensionless_values(si, N)
    model = gear_model(xi=d["xi"], omega=d["omega"], f_av=d["f_av"], k=d["k"], f_e=d["f_e"],
                       phi=d["phi"] if any(p != 0 for p in d["phi"]) or N > 1 else None)
    return PhysicalGear(si, d["m_e"], d["omega_0"], si["b"], si["k0"], z_p, model)


def _inertia_subs(si: dict) -> dict:
    from ..symbolic import reduction as R

    return {R.I_p: si["I_p"], R.I_g: si["I_g"], R.R_p: si["R_p"], R.R_g: si["R_g"]}


def physical_gear(values: dict, *, I_p: float, I_g: float, R_p: float, R_g: float, k0: float,
                  b: float, pinion_teeth: int) -> dict:
    """A ``[gear]`` table (unit strings in SI) realising the dimensionless ``values`` (xi, omega,
    f_av, k1, f_e, phi) for chosen inertias, radii, stiffness and half backlash: the derived
    definitions solved (``sp.solve``) for c, omega_h, F_av, kappa_1, e_1, and F_av = T_p / R_p
    (the derived F_av with T_g = T_p R_g / R_p) solved for T_p.

    >>> t = physical_gear({"xi": 0.024, "omega": 0.61, "f_av": 0.08, "k1": 0.06, "f_e": 0.25,
    ...     "phi": 0.0}, I_p=2e-4, I_g=1e-3, R_p=0.03, R_g=0.06, k0=2e8, b=2e-5, pinion_teeth=25)
    >>> round(gear_from_table(t).model.omega, 12)
    0.61
    """
    import sympy as sp

    from ..symbolic import paper as SM
    from ..symbolic import reduction as R

    red = R.relative_reduction()
    nd = R.nondimensional_reduction(1)
    H = nd.harmonics
    si = {"I_p": I_p, "I_g": I_g, "R_p": R_p, "R_g": R_g}
    m_e = float(red.m_e.subs(_inertia_subs(si)))
    known = {R.m_e: m_e, R.k0: k0, R.b: b, SM.xi: values["xi"], SM.omega: values["omega"],
             SM.f_av: values["f_av"], H.k_dimless[0]: values["k1"], H.f_e_dimless[0]: values["f_e"]}
    defs = [d for d in nd.definitions]
    omega_0 = float(sp.solve(defs[0], R.omega_0)[0].subs(known))
    known[R.omega_0] = omega_0
    solved = {}
    for d, unknown in zip(defs[1:], (R.c, R.omega_h, R.F_av, H.e_amp[0], H.kappa[0])):
        solved[unknown] = float(sp.solve(d, unknown)[0].subs(known))
    T_p = sp.Symbol("T_p_unknown")
    F_expr = red.F_av.subs({R.T_p: T_p, R.T_g: T_p * R_g / R_p, **_inertia_subs(si)})
    torque = float(sp.solve(sp.Eq(F_expr, solved[R.F_av]), T_p)[0])
    speed_rad_s = solved[R.omega_h] / pinion_teeth
    return {
        "pinion_inertia": f"{I_p!r} kg*m**2", "gear_inertia": f"{I_g!r} kg*m**2",
        "pinion_base_radius": f"{R_p!r} m", "gear_base_radius": f"{R_g!r} m",
        "mesh_stiffness": f"{k0!r} N/m", "stiffness_harmonics": [f"{solved[H.kappa[0]]!r} N/m"],
        "damping": f"{solved[R.c]!r} N*s/m", "backlash": f"{2 * b!r} m",
        "error_amplitudes": [f"{solved[H.e_amp[0]]!r} m"], "error_phases": [f"{values['phi']!r} rad"],
        "input_torque": f"{torque!r} N*m", "pinion_speed": f"{speed_rad_s!r} rad/s",
        "pinion_teeth": int(pinion_teeth),
    }
