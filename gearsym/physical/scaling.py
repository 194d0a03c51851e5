"""Physical inputs and outputs of a ``[gear]`` model: the one place the commands convert units.

A model given by a ``[gear]`` section (:mod:`gearsym.physical.units`) is computed dimensionless;
this module turns the user's physical values into the dimensionless parameters and the results
back, with the scales of the derived reduction (:mod:`gearsym.symbolic.reduction`)::

    time      tau = omega_0 t,   omega_0 = sqrt(k_0 / m_e)      (rad/s)
    length    x = b u,           b = half the backlash            (m, printed in µm)
    velocity  x' = b omega_0 u'                                   (m/s)
    force     F = b k_0 f                                         (N)

The physical inputs a sweep or a continuation may run in, and the dimensionless parameter each
one is (both maps are linear, so evenly spaced physical values are evenly spaced parameter
values; the factors are the derived definitions evaluated at unit input):

=================  ========  ==========================================================
input              is        unit
=================  ========  ==========================================================
``input_torque``   ``f_av``  a torque: ``"100 N*m"``; f_av = F_av(T_p) / (b k_0)
``speed``          ``omega`` the pinion speed: ``"8000 rpm"``, ``"rev/s"``, ``"rad/s"``;
                             omega = z_p Omega_p / omega_0
``mesh_frequency`` ``omega`` the mesh frequency: ``"3 kHz"``, or ``"rad/s"``;
                             omega = omega_h / omega_0
=================  ========  ==========================================================

A frequency in Hz is cycles per second: ``"50 Hz"`` is ``2 pi 50 rad/s`` (pint alone would read
Hz as 1/s, i.e. as 50 rad/s; :func:`gearsym.physical.units.angular_rate` says why not); ``rpm`` is
revolutions per minute, 2 pi rad each.  A value with the wrong dimension, a misspelt unit or a
number without its unit is an :class:`~gearsym.errors.InputError` naming the option.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..errors import InputError
from .units import PhysicalGear, angular_rate, dimensionless_values, quantity, registry

#: physical input -> (dimensionless parameter, key of GEAR_KEYS for its unit check, printed unit)
INPUTS = {
    "input_torque": ("f_av", "input_torque", "N*m"),
    "speed": ("omega", "pinion_speed", "rpm"),
    "mesh_frequency": ("omega", "mesh_frequency", "Hz"),
}
#: other names accepted for an input (the [gear] keys)
ALIASES = {"pinion_speed": "speed", "torque": "input_torque"}
#: the units the figures and texts print, as pint spells them -> as printed
UNIT_TEXT = {"N*m": "N·m", "rpm": "rpm", "Hz": "Hz", "um": "µm", "N": "N", "m/s": "m/s", "kg": "kg",
             "rad/s": "rad/s", "m": "m", "s": "s"}


def input_name(name: str) -> str | None:
    """The physical input ``name`` stands for (an alias resolved), or None for any other name.

    >>> input_name("pinion_speed"), input_name("f_av")
    ('speed', None)
    """
    name = ALIASES.get(name, name)
    return name if name in INPUTS else None


@dataclass(frozen=True)
class Scaling:
    """The scales of a :class:`~gearsym.physical.units.PhysicalGear` and its input factors.

    ``f_av_per_torque`` is the f_av of a pinion torque of 1 N*m and ``omega_per_mesh_rate`` the
    omega of a mesh angular frequency of 1 rad/s, both from the derived reduction.
    """

    gear: PhysicalGear
    f_av_per_torque: float
    omega_per_mesh_rate: float

    @classmethod
    def of(cls, gear: PhysicalGear) -> "Scaling":
        """The scaling of ``gear``: the reduction evaluated at unit torque and unit mesh rate."""
        si = gear.values
        n = len(si["kappa"])
        return cls(gear, dimensionless_values({**si, "T_p": 1.0}, n)["f_av"],
                   dimensionless_values({**si, "omega_h": 1.0}, n)["omega"])

    # dimensionless -> physical -------------------------------------------------------------
    def torque(self, f_av):
        """Pinion torque (N*m) of a dimensionless mean load."""
        return f_av / self.f_av_per_torque

    def mesh_rate(self, omega):
        """Mesh angular frequency omega_h (rad/s) of the dimensionless omega."""
        return omega / self.omega_per_mesh_rate

    def mesh_hz(self, omega):
        """Mesh frequency (Hz: cycles per second) of the dimensionless omega."""
        return self.mesh_rate(omega) / (2 * math.pi)

    def speed_rpm(self, omega):
        """Pinion speed (rpm) of the dimensionless omega: the mesh rate over z_p, in rpm."""
        rad_s = self.mesh_rate(omega) / self.gear.pinion_teeth
        return registry().Quantity(rad_s, "rad/s").to("rpm").magnitude

    def deflection_um(self, u):
        """Deflection (DTE) in µm of the dimensionless u: x = b u."""
        return self.gear.dte_um(u)

    def velocity(self, v):
        """Relative velocity (m/s) of the dimensionless u': x' = b omega_0 u'."""
        return self.gear.b * self.gear.omega_0 * v

    def force(self, f):
        """Mesh force (N) of a dimensionless force: F = b k_0 f."""
        return self.gear.force_n(f)

    def seconds(self, tau):
        """Time (s) of a dimensionless time: t = tau / omega_0."""
        return tau / self.gear.omega_0

    def of_input(self, name: str, value):
        """The physical value (in INPUTS' printed unit) of input ``name`` at parameter ``value``."""
        return {"input_torque": self.torque, "speed": self.speed_rpm,
                "mesh_frequency": self.mesh_hz}[name](value)

    # physical -> dimensionless -------------------------------------------------------------
    def parameter(self, name: str, text: Any, option: str) -> float:
        """The dimensionless parameter value of ``text`` (a value with its unit) of input ``name``.

        >>> from gearsym.physical.units import gear_from_table
        >>> s = Scaling.of(gear_from_table({"pinion_inertia": "2.5e-4 kg*m**2",
        ...     "gear_inertia": "1e-3 kg*m**2", "pinion_base_radius": "28 mm",
        ...     "gear_base_radius": "56 mm", "mesh_stiffness": "3e8 N/m", "damping_ratio": 0.05,
        ...     "backlash": "40 um", "input_torque": "50 N*m", "pinion_speed": "3000 rpm",
        ...     "pinion_teeth": 20}))
        >>> round(s.parameter("speed", "3000 rpm", "--from") / s.parameter("mesh_frequency", "1 kHz", "--from"), 12)
        1.0
        """
        from .units import GEAR_KEYS

        _, key, unit = INPUTS[name]
        if isinstance(text, str):
            try:
                text = float(text)
            except ValueError:
                pass
        if not isinstance(text, str):
            raise InputError(f"{option} {text:g}: {name} needs a value with its unit, e.g. "
                             f"\"{text:g} {unit}\" (a number alone is ambiguous)")
        q = quantity(option, key, text, GEAR_KEYS[key][0])
        if name == "input_torque":
            return float(q.to_base_units().magnitude) * self.f_av_per_torque
        rate = angular_rate(q)
        if name == "speed":
            rate *= self.gear.pinion_teeth
        return rate * self.omega_per_mesh_rate

    # blocks of the JSON output -------------------------------------------------------------
    def scaling_block(self) -> dict:
        """The scales, each ``{"value", "unit"}`` in SI, with what it scales."""
        g = self.gear
        return {
            "m_e": {"value": g.m_e, "unit": "kg", "meaning": "effective mass"},
            "omega_0": {"value": g.omega_0, "unit": "rad/s", "meaning": "omega_0 = sqrt(k_0/m_e): t = tau/omega_0"},
            "length": {"value": g.b, "unit": "m", "meaning": "half backlash b: x = b u"},
            "force": {"value": g.b * g.k0, "unit": "N", "meaning": "b k_0: F = b k_0 f"},
            "velocity": {"value": g.b * g.omega_0, "unit": "m/s", "meaning": "b omega_0: x' = b omega_0 u'"},
        }

    def inputs_block(self, params) -> dict:
        """The physical inputs of the model values ``params`` (a Model or GearParams) with the
        dimensionless parameter each one is."""
        out = {}
        for name, (param, _, unit) in INPUTS.items():
            value = _value(params, param)
            out[name] = {"value": float(self.of_input(name, value)), "unit": unit,
                         "parameter": param, "parameter_value": float(value)}
        return out

    def block(self, params, **extra) -> dict:
        """The ``"physical"`` block of a command's JSON: scaling, inputs and ``extra`` results."""
        return {"scaling": self.scaling_block(), "inputs": self.inputs_block(params), **extra}

    def inputs_line(self, params) -> str:
        """Two lines of text: the scales and the physical inputs of ``params``."""
        g = self.gear
        inp = self.inputs_block(params)
        return (f"physical scaling: m_e = {g.m_e:.6g} kg, omega_0 = {g.omega_0:.6g} rad/s "
                f"({g.omega_0 / (2 * math.pi):.6g} Hz), length b = {self.deflection_um(1.0):.6g} µm, "
                f"force b k_0 = {self.force(1.0):.6g} N\n"
                f"physical inputs: torque {inp['input_torque']['value']:.6g} N·m "
                f"(f_av = {inp['input_torque']['parameter_value']:.6g}), speed "
                f"{inp['speed']['value']:.6g} rpm, mesh {inp['mesh_frequency']['value']:.6g} Hz "
                f"(omega = {inp['speed']['parameter_value']:.6g})")

    def state_block(self, x) -> dict:
        """A state (q_1 .. q_n, q_1' .. q_n') in physical units: deflections (µm), velocities (m/s)."""
        n = len(x) // 2
        return {"deflection": {"value": [float(self.deflection_um(c)) for c in x[:n]], "unit": "um"},
                "velocity": {"value": [float(self.velocity(c)) for c in x[n:]], "unit": "m/s"}}

    def forcing_period(self, params) -> float:
        """One forcing (mesh) period in seconds: 2 pi / omega in tau, over omega_0."""
        return self.seconds(2 * math.pi / _value(params, "omega"))

    def orbit_block(self, params, orbit) -> dict:
        """The ``"physical"`` block of ``gearsym orbit``: scaling, inputs, the fixed point and
        the orbit's period in seconds."""
        return self.block(params, fixed_point=self.state_block(orbit.fixed_point),
                          period={"value": orbit.period * self.forcing_period(params), "unit": "s"})

    def orbit_line(self, block: dict) -> str:
        """One line of text of :meth:`orbit_block`."""
        fp = block["fixed_point"]
        return (f"fixed point: deflection {', '.join(f'{v:.6g}' for v in fp['deflection']['value'])} µm, "
                f"velocity {', '.join(f'{v:.6g}' for v in fp['velocity']['value'])} m/s; "
                f"period {block['period']['value']:.6g} s")

    def trajectory_block(self, params, trajectory) -> dict:
        """The ``"physical"`` block of ``gearsym simulate``: scaling, inputs, the deflection range
        (µm) and the last Poincaré point."""
        extra = {"forcing_period": {"value": self.forcing_period(params), "unit": "s"}}
        if trajectory.elements is None:
            extra["deflection"] = {"min": float(self.deflection_um(trajectory.u_min)),
                                   "max": float(self.deflection_um(trajectory.u_max)), "unit": "um"}
        if len(trajectory.poincare):
            extra["last_poincare_point"] = self.state_block(list(trajectory.poincare[-1]))
        return self.block(params, **extra)

    def trajectory_line(self, block: dict) -> str:
        """One line of text of :meth:`trajectory_block`."""
        d = block.get("deflection")
        rng = f"deflection in [{d['min']:.6g}, {d['max']:.6g}] µm, " if d else ""
        return f"{rng}mesh period {block['forcing_period']['value']:.6g} s"

    def value_text(self, param: str, value: float, name: str | None = None) -> str | None:
        """``"123.4 N·m"``: a value of ``param`` in physical units (None without a physical input)."""
        fn, unit, _ = self.axis(param, name)
        return None if fn is None else f"{float(fn(value)):.8g} {UNIT_TEXT[unit]}"

    def range_text(self, param: str, start: float, stop: float, name: str | None = None) -> str:
        """``"input_torque 100 to 300 N·m (f_av 0.02 to 0.06)"`` for a range of ``param``."""
        fn, unit, label = self.axis(param, name)
        if fn is None:
            return f"{param} {start:g} to {stop:g}"
        inp = name or {"omega": "speed", "f_av": "input_torque"}[param]
        return (f"{inp} {float(fn(start)):.6g} to {float(fn(stop)):.6g} {UNIT_TEXT[unit]} "
                f"({param} {start:.6g} to {stop:.6g})")

    def axis(self, param: str, name: str | None = None):
        """(map, unit, label) of a parameter axis in physical units: the input ``name`` when
        given, else the one of ``param`` (omega in rpm, f_av as torque); (None, None, param) for
        a parameter with no physical input."""
        if name is None:
            name = {"omega": "speed", "f_av": "input_torque"}.get(param)
        if name is None:
            return None, None, param
        unit = INPUTS[name][2]
        label = {"input_torque": "pinion torque", "speed": "pinion speed",
                 "mesh_frequency": "mesh frequency"}[name]
        return (lambda x: self.of_input(name, x)), unit, f"{label} ({UNIT_TEXT[unit]})"

    def values_block(self, param: str, values, name: str | None = None) -> dict | None:
        """``{"input", "unit", "parameter", "values"}`` of parameter values in physical units
        (None for a parameter with no physical input)."""
        import numpy as np

        fn, unit, _ = self.axis(param, name)
        if fn is None:
            return None
        inp = name or {"omega": "speed", "f_av": "input_torque"}[param]
        return {"input": inp, "unit": unit, "parameter": param,
                "values": [float(v) for v in fn(np.asarray(values, float))]}


def _value(params, name: str) -> float:
    """The value of parameter ``name`` of a Model or a GearParams."""
    return float(params.value(name) if hasattr(params, "value") else getattr(params, name))


@dataclass(frozen=True)
class Range:
    """A parameter range read from the command line: the dimensionless ``param`` from ``start``
    to ``stop``, and the physical ``input`` it was given in (None: given dimensionless)."""

    param: str
    start: float
    stop: float
    input: str | None


def parameter_range(scaling: Scaling | None, param: str, start, stop, check, option: str = "--param",
                    ends: tuple[str, str] = ("--from", "--to")) -> Range:
    """The dimensionless range of ``--param NAME --from A --to B``.

    ``param`` is a parameter of the model (checked by ``check(name)``, which raises the usual
    "unknown parameter") and A, B numbers, or ``param`` is a physical input (``input_torque``,
    ``speed``, ``mesh_frequency``) and A, B values with their units, converted by ``scaling``.
    """
    name = input_name(param)
    if name is None:
        param = check(param)
        for opt, v in zip(ends, (start, stop)):
            if isinstance(v, str):
                hint = {"omega": "speed or mesh_frequency", "f_av": "input_torque"}.get(param)
                raise InputError(f"{opt} {v!r}: a value with a unit needs a physical input as {option}"
                                 + (f" ({hint})" if hint and scaling is not None else
                                    f" ({', '.join(INPUTS)}, with a [gear] section in --config)")
                                 + f"; {param} is dimensionless: give a number")
        return Range(param, float(start), float(stop), None)
    if scaling is None:
        raise InputError(f"{option} {param}: a physical input needs a [gear] section (physical "
                         "data) in --config; without one give a parameter of the model")
    target = INPUTS[name][0]
    check(target)
    return Range(target, scaling.parameter(name, start, ends[0]), scaling.parameter(name, stop, ends[1]), name)


def input_values(scaling: Scaling | None, given: dict, options: dict, model) -> dict:
    """The parameter values of the physical inputs ``given`` (``{"input_torque": "150 N*m"}``,
    from --input-torque, --speed, --mesh-frequency) of a ``[gear]`` model.

    An InputError without a ``[gear]`` section, for two inputs of one parameter (--speed and
    --mesh-frequency), and for an input given with its parameter's own option set to another
    value than the model's (``options``: the parsed model options, ``model``: the config's model).
    """
    out: dict[str, float] = {}
    for name, text in given.items():
        flag = f"--{name.replace('_', '-')}"
        if scaling is None:
            raise InputError(f"{flag} {text!r} needs a [gear] section (physical data) in --config")
        param = INPUTS[name][0]
        if param in out:
            other = next(n for n in given if n != name and INPUTS[n][0] == param)
            raise InputError(f"{flag} and --{other.replace('_', '-')} both set {param}; give one")
        if param in options and model is not None and options[param] != model.value(param):
            raise InputError(f"{flag} and --{param.replace('_', '-')} both set {param}; give one")
        out[param] = scaling.parameter(name, text, flag)
    return out


def scaling_of(args) -> Scaling | None:
    """The :class:`Scaling` of the ``[gear]`` section of the parsed options, or None."""
    gear = getattr(args, "gear_spec", None)
    return None if gear is None else Scaling.of(gear)


def physical_units(args, scaling: Scaling | None) -> bool:
    """Whether the text and figures are in physical units: ``--units physical``, or ``auto``
    (the default) with a ``[gear]`` section; ``--units physical`` without one is an InputError."""
    units = getattr(args, "units", "auto")
    if units == "physical" and scaling is None:
        raise InputError("--units physical needs a [gear] section (physical data) in --config")
    return scaling is not None and units != "dimensionless"


#: response measures -> the scale of their unit
_MEASURE_SCALES = {"u_p2p": ("deflection", "DTE peak-to-peak"), "u_rms": ("deflection", "DTE RMS"),
                   "u_rms_ac": ("deflection", "DTE RMS about the mean"), "u_mean": ("deflection", "mean DTE"),
                   "u_min": ("deflection", "DTE min"), "u_max": ("deflection", "DTE max"),
                   "force_max": ("force", "max mesh force"), "force_min": ("force", "min mesh force"),
                   "force_rms": ("force", "RMS mesh force"), "force_mean": ("force", "mean mesh force")}


def measure_axes(scaling: Scaling) -> dict:
    """measure -> (map to physical, label with unit) of the response measures with a unit."""
    fns = {"deflection": (scaling.deflection_um, "µm"), "force": (scaling.force, "N")}
    return {m: (fns[kind][0], f"{label} ({fns[kind][1]})") for m, (kind, label) in _MEASURE_SCALES.items()}


def measure_text(scaling: Scaling, measure: str, value: float) -> str | None:
    """``"DTE peak-to-peak 12.3 µm"``: a response measure in physical units (None without a unit)."""
    if measure not in _MEASURE_SCALES:
        return None
    kind, label = _MEASURE_SCALES[measure]
    fn, unit = {"deflection": (scaling.deflection_um, "µm"), "force": (scaling.force, "N")}[kind]
    return f"{label} {float(fn(value)):.6g} {unit}"


def response_block(scaling: Scaling, result, params, input: str | None = None) -> dict:
    """The ``"physical"`` block of ``gearsym response``: the scaling and inputs, the abscissa in
    physical units and, per branch, every measure with a unit (DTE in µm, forces in N)."""
    import numpy as np

    fn, unit, xlabel = scaling.axis(result.param, input)
    branches = []
    for br in result.branches:
        x = np.asarray(br.values, float)
        d = {"kind": br.kind, "values": [float(v) for v in (fn(x) if fn else x)]}
        if result.param == "omega":
            d["mesh_frequency_Hz"] = [float(v) for v in scaling.mesh_hz(x)]
        for name, (mfn, label) in measure_axes(scaling).items():
            d[label] = [float(v) for v in mfn(np.asarray(br.series(name), float))]
        branches.append(d)
    return scaling.block(params, abscissa=xlabel, abscissa_unit=unit, branches=branches)


def response_plot_options(scaling: Scaling, param: str, input: str | None = None) -> dict:
    """The keywords of :func:`gearsym.plotting.response.plot_response` that draw a response along
    ``param`` in physical units: the abscissa's map and label (when it has a unit) and every
    measure's map and label."""
    xmap, _, xlabel = scaling.axis(param, input)
    return dict(xmap=xmap, xlabel=xlabel if xmap is not None else None, ymaps=measure_axes(scaling))
