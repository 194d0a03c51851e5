"""The model object: a clearance-type gear model as data (structure + parameter values).

The class of models (dimensionless, coordinates ``q`` in R^n, ``' = d/dt``)::

    M q'' + C q' + K q + sum_e l_e F_e(t, delta_e, delta_e') = load + sum_h a_h cos(m_h omega t + p_h),
    delta_e = l_e . q,     F_e = d_e c_e delta_e' + k_e(t) g_e(delta_e),
    k_e(t) = s_0 + sum_m s_m cos(m omega t + psi_m),
    g_e(delta) = delta - b+ (delta > b+),   0 (-b- <= delta <= b+),   delta + b- (delta < -b-),

with ``d_e = 1`` always (``damping_when = "always"``) or only outside the gap (``"contact"``).
Every frequency is an integer multiple of omega, so ``T = 2 pi / omega`` is the period.

A :class:`Model` is a :class:`Structure` (the equations, as SymPy expressions in named parameter
symbols -- built programmatically, never parsed from text) together with the parameter values in
the structure's fixed order.  The structure is immutable and hashable and is shared by every
parameter value of a sweep; changing a value (:meth:`Model.with_`) costs a tuple copy and the
numeric validation, no SymPy work.  The structure's :attr:`Structure.fingerprint` (sha256 of a
canonical text form) keys the code-generation cache, the propagator tables and sweep checkpoints.

SymPy is imported only where a structure is built or its expressions are read: a structure
restored from the on-disk store of compiled models (:mod:`gearsym.store`) carries its
names, fingerprint and numeric checks as data and derives its SymPy parts on first access.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any, Iterable

import numpy as np

from ..errors import InputError

if TYPE_CHECKING:
    import sympy as sp

#: How an element's damping acts: always, or only while the clearance is closed.
DAMPING_WHEN = ("always", "contact")


@dataclass(frozen=True)
class Harmonic:
    """One term ``amplitude * cos(order * omega * t + phase)`` (amplitude, phase SymPy exprs)."""

    order: int
    amplitude: sp.Expr
    phase: sp.Expr = None  # SymPy's 0 (set in __post_init__: SymPy is imported only here)

    def __post_init__(self) -> None:
        if self.phase is None:
            import sympy as sp

            object.__setattr__(self, "phase", sp.Integer(0))


@dataclass(frozen=True)
class Element:
    """A clearance element: deflection ``delta = direction . q``, gap ``[-gap_back, gap_drive]``.

    ``stiffness_mean`` is s_0, ``stiffness`` the harmonics s_m cos(m omega t + psi_m) of k_e(t);
    ``damping`` is c_e, acting always or only in contact (``damping_when``).
    """

    name: str
    direction: tuple[sp.Expr, ...]
    gap_drive: sp.Expr
    gap_back: sp.Expr
    stiffness_mean: sp.Expr
    stiffness: tuple[Harmonic, ...]
    damping: sp.Expr
    damping_when: str = "always"

    def stiffness_expr(self, omega: sp.Expr, t: sp.Symbol) -> sp.Expr:
        """k_e(t) = s_0 + sum_m s_m cos(m omega t + psi_m)."""
        import sympy as sp

        return self.stiffness_mean + sum(
            (h.amplitude * sp.cos(h.order * omega * t + h.phase) for h in self.stiffness),
            sp.Integer(0),
        )


@dataclass(frozen=True)
class Forcing:
    """A harmonic force ``amplitude_i cos(order omega t + phase)`` on coordinate i (a vector)."""

    order: int
    amplitude: tuple[sp.Expr, ...]
    phase: sp.Expr = None  # SymPy's 0, as Harmonic's

    __post_init__ = Harmonic.__post_init__


def _canon(obj: Any) -> str:
    """A canonical text of a structure part: srepr for SymPy objects, recursively for tuples."""
    import sympy as sp

    if isinstance(obj, sp.Basic):
        return sp.srepr(obj)
    if isinstance(obj, tuple):
        return "(" + ",".join(_canon(o) for o in obj) + ")"
    if isinstance(obj, (Harmonic, Element, Forcing)):
        return type(obj).__name__ + _canon(tuple(getattr(obj, f) for f in obj.__dataclass_fields__))
    return repr(obj)


@dataclass(frozen=True, eq=False)
class Structure:
    """The equations of a model, symbolic in its parameters (see the module docstring).

    Attributes
    ----------
    name : a short name (``"paper"``, ``"gear"``, the file's ``name``).
    coordinates : names of q_1 ... q_n.
    mass, damping, stiffness : n x n tuples of SymPy expressions (M, C, K).
    load : n expressions; forcing : the harmonic forces; elements : the clearance elements.
    parameters : the parameter names, in the fixed order of every generated function.
    symbols : one SymPy symbol per parameter (same order); ``omega`` must be among them.
    form : ``"gear"`` for the 1-DOF gear form (its keys are the paper's names), else ``"element"``.
    description : free text for the derivation's title.
    """

    name: str
    coordinates: tuple[str, ...]
    mass: tuple[tuple[sp.Expr, ...], ...]
    damping: tuple[tuple[sp.Expr, ...], ...]
    stiffness: tuple[tuple[sp.Expr, ...], ...]
    load: tuple[sp.Expr, ...]
    forcing: tuple[Forcing, ...]
    elements: tuple[Element, ...]
    parameters: tuple[str, ...]
    symbols: tuple[sp.Symbol, ...]
    form: str = "element"
    description: str = ""
    fingerprint: str = field(init=False, default="")

    def __post_init__(self) -> None:
        parts = (self.name, self.coordinates, self.mass, self.damping, self.stiffness, self.load,
                 self.forcing, self.elements, self.parameters, self.symbols, self.form)
        text = "|".join(_canon(p) for p in parts)
        object.__setattr__(self, "fingerprint", hashlib.sha256(text.encode()).hexdigest()[:20])

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Structure) and other.fingerprint == self.fingerprint

    def __getstate__(self) -> dict:
        # the lambdified checks (a cached property) are rebuilt where the structure is unpickled
        return {k: v for k, v in self.__dict__.items()
                if k not in ("_numeric", "harmonics", "element_names")}

    def __hash__(self) -> int:
        return hash(self.fingerprint)

    def __getattr__(self, name: str) -> Any:
        # only for a structure restored from the store (gearsym.store): its SymPy parts
        # are derived again, by the builder that made it, on first access
        d = object.__getattribute__(self, "__dict__")
        if name in SYMPY_PARTS and "_rebuild" in d:
            real = d["_rebuild"]()
            if real.fingerprint != d["fingerprint"]:  # never mix an entry with another model
                raise RuntimeError(f"the stored structure {d['fingerprint']} was rebuilt as "
                                   f"{real.fingerprint}; clear the cache (gearsym cache clear)")
            for part in SYMPY_PARTS:
                object.__setattr__(self, part, getattr(real, part))
            return d[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    @cached_property
    def element_names(self) -> tuple[str, ...]:
        """The names of the clearance elements, in order (no SymPy for a stored structure)."""
        stored = self.__dict__.get("_stored")
        if stored is not None:
            return tuple(stored["structure"]["elements"])
        return tuple(e.name for e in self.elements)

    @property
    def n(self) -> int:
        """Number of coordinates (degrees of freedom); the state has 2n components."""
        return len(self.coordinates)

    @property
    def omega(self) -> sp.Symbol:
        """The symbol of the fundamental frequency omega."""
        return self.symbols[self.parameters.index("omega")]

    @cached_property
    def harmonics(self) -> int:
        """H, the highest multiple of omega in the equations (1 at least)."""
        stored = self.__dict__.get("_stored")
        if stored is not None:  # restored from the store (also in a worker it was sent to)
            return int(stored["structure"]["harmonics"])
        orders = [f.order for f in self.forcing]
        for e in self.elements:
            orders += [h.order for h in e.stiffness]
        return max([1, *orders])

    def symbol(self, name: str) -> sp.Symbol:
        """The SymPy symbol of parameter ``name``."""
        return self.symbols[self.parameters.index(name)]

    @cached_property
    def _numeric(self) -> "_NumericChecks":
        restored = self.__dict__.get("_restore")
        if restored is not None:  # restored from the store: the checks' generated code, no SymPy
            return restored.numeric_checks()
        return _NumericChecks(self)


#: The fields of a :class:`Structure` that hold SymPy objects (derived again, on first access,
#: for a structure restored from the store).
SYMPY_PARTS = ("mass", "damping", "stiffness", "load", "forcing", "elements", "symbols")


def _leaves(obj: Any) -> list:
    import sympy as sp

    if isinstance(obj, sp.Basic):
        return [obj]
    if isinstance(obj, (tuple, list)):
        return [x for o in obj for x in _leaves(o)]
    if isinstance(obj, (Harmonic, Element)):
        return [x for f in obj.__dataclass_fields__ for x in _leaves(getattr(obj, f))]
    return []


class _NumericChecks:
    """Numbers a structure needs at given parameter values, evaluated without SymPy per call.

    Everything here is lambdified once per structure (the expressions are the structure's own,
    so nothing is parsed); the functions take the parameter values in the structure's order.
    """

    def __init__(self, s: Structure) -> None:
        import sympy as sp

        args = s.symbols
        lam = lambda e: sp.lambdify(args, e, modules="math")  # noqa: E731
        self.mass = lam([list(r) for r in s.mass])
        self.damping = lam([list(r) for r in s.damping])
        self.stiffness = lam([list(r) for r in s.stiffness])
        used = set()
        for part in (s.mass, s.damping, s.stiffness, s.elements):
            used |= set().union(*[sp.sympify(x).free_symbols for x in _leaves(part)])
        #: indices of the parameters the structural checks read
        self.relevant = tuple(i for i, sym in enumerate(args) if sym in used)
        self.elements = []
        for e in s.elements:
            self.elements.append((
                lam([*e.direction]),
                lam(e.gap_drive),
                lam(e.gap_back),
                lam(e.stiffness_mean),
                [(h.order, lam(h.amplitude), lam(h.phase)) for h in e.stiffness],
                lam(e.damping),
            ))


@dataclass(frozen=True, eq=False)
class Model:
    """A model: its :class:`Structure` and one value per parameter, validated on construction.

    Parameter values are attributes (``model.omega``, ``model.f_av`` where the model has them);
    :meth:`with_` returns a copy with some values changed (validated again).  Two models are
    equal when structure and values are; the hash follows.

    >>> from gearsym.model import paper_model
    >>> m = paper_model(f_av=0.1)
    >>> m.f_av, round(m.period, 6)
    (0.1, 10.300304)
    >>> m.with_(omega=0.0)
    Traceback (most recent call last):
    ...
    gearsym.errors.InputError: omega=0.0 must be > 0 (the fundamental frequency)
    """

    structure: Structure
    values: tuple[float, ...]
    #: The physical scaling of a model read from a ``[gear]`` table
    #: (:class:`gearsym.physical.units.PhysicalGear`: omega_0, b, k0 and the unit conversions), or
    #: None; not part of the model's identity (equality, hash), kept by :meth:`with_`.
    physical: Any = field(default=None, repr=False)

    def __post_init__(self) -> None:
        s = self.structure
        if len(self.values) != len(s.parameters):
            raise InputError(f"{len(self.values)} values for {len(s.parameters)} parameters "
                             f"({', '.join(s.parameters)})")
        vals = []
        for name, v in zip(s.parameters, self.values):
            vals.append(_real(name, v))
        object.__setattr__(self, "values", tuple(vals))
        validate_values(s, self.values)

    # -- parameter access -------------------------------------------------------------------
    def __getattr__(self, name: str) -> float:
        if name.startswith("_") or name in ("structure", "values", "physical"):
            raise AttributeError(name)
        s = object.__getattribute__(self, "structure")
        try:
            return object.__getattribute__(self, "values")[s.parameters.index(name)]
        except ValueError:
            raise AttributeError(f"model {s.name!r} has no parameter {name!r}; "
                                 f"its parameters: {', '.join(s.parameters)}") from None

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, Model) and other.structure == self.structure
                and other.values == self.values)

    def __hash__(self) -> int:
        return hash((self.structure.fingerprint, self.values))

    def __repr__(self) -> str:
        inner = ", ".join(f"{n}={v!r}" for n, v in zip(self.structure.parameters, self.values))
        return f"Model({self.structure.name}: {inner})"

    @property
    def parameters(self) -> tuple[str, ...]:
        """The parameter names in the fixed order."""
        return self.structure.parameters

    @property
    def period(self) -> float:
        """Forcing period T = 2 pi / omega."""
        return 2.0 * math.pi / self.omega

    def value(self, name: str) -> float:
        """The value of parameter ``name`` (an InputError naming the allowed ones otherwise)."""
        if name not in self.structure.parameters:
            raise InputError(_unknown_parameter(name, self.structure.parameters))
        return self.values[self.structure.parameters.index(name)]

    def with_(self, **changes: float) -> "Model":
        """A copy with some parameter values changed (validated again).

        >>> from gearsym.model import paper_model
        >>> paper_model().with_(f_av=0.2).f_av
        0.2
        """
        names = self.structure.parameters
        vals = list(self.values)
        for k, v in changes.items():
            if k not in names:
                raise InputError(_unknown_parameter(k, names))
            vals[names.index(k)] = v
        return Model(self.structure, tuple(vals), self.physical)

    def as_dict(self) -> dict[str, float]:
        """The parameter values as a plain dict (for JSON metadata)."""
        return dict(zip(self.structure.parameters, self.values))

    def model(self) -> "Model":
        """The model itself (so that params-like objects share one conversion call)."""
        return self


def _unknown_parameter(name: str, allowed: Iterable[str]) -> str:
    import difflib

    allowed = list(allowed)
    near = difflib.get_close_matches(name, allowed, n=1)
    hint = f" (did you mean {near[0]!r}?)" if near else ""
    return f"unknown parameter {name!r}{hint}; allowed: {', '.join(allowed)}"


def _real(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise InputError(f"{name}={value!r} is not a real number")
    value = float(value)
    if not math.isfinite(value):
        raise InputError(f"{name}={value} is not finite")
    return value


def stiffness_minimum(mean: float, harmonics: list[tuple[int, float, float]]) -> float:
    """min over t of ``mean + sum a cos(m theta + p)`` (theta = omega t), to ~1e-12.

    A dense grid of 64 H + 1 points in theta, then a few Newton steps on the derivative from the
    smallest grid value (the function is a trigonometric polynomial of degree H).

    >>> round(stiffness_minimum(1.0, [(1, 0.06, 0.0)]), 12)
    0.94
    """
    if not harmonics:
        return mean
    H = max(m for m, _, _ in harmonics)
    th = np.linspace(0.0, 2.0 * math.pi, 64 * H + 1)
    f = np.full_like(th, mean)
    for m, a, p in harmonics:
        f += a * np.cos(m * th + p)
    x = float(th[int(np.argmin(f))])
    for _ in range(8):
        d1 = sum(-a * m * math.sin(m * x + p) for m, a, p in harmonics)
        d2 = sum(-a * m * m * math.cos(m * x + p) for m, a, p in harmonics)
        if d2 <= 0:
            break
        x -= d1 / d2
    val = mean + sum(a * math.cos(m * x + p) for m, a, p in harmonics)
    return min(val, float(f.min()))


def validate_values(s: Structure, values: tuple[float, ...]) -> None:
    """Numeric checks of a model at its values; the first failure is an InputError.

    omega > 0; M symmetric positive definite (so it is invertible); C and each element damping
    >= 0; gaps >= 0 with a positive total; k_e(t) > 0 for every t (its minimum over a period).
    The structural checks are remembered per structure and values of the parameters they read,
    so a load sweep validates its stiffness once.
    """
    names = s.parameters
    omega = values[names.index("omega")]
    if omega <= 0:
        raise InputError(f"omega={omega} must be > 0 (the fundamental frequency)")
    if "xi" in names and values[names.index("xi")] < 0:
        raise InputError(f"xi={values[names.index('xi')]} must be >= 0 (damping ratio)")
    key = (s.fingerprint, tuple(values[i] for i in s._numeric.relevant))
    if key in _VALID:
        return
    _validate_structural(s, values)
    if len(_VALID) > 4096:
        _VALID.clear()
    _VALID.add(key)


_VALID: set[tuple] = set()


def _validate_structural(s: Structure, values: tuple[float, ...]) -> None:
    chk = s._numeric
    Mm = np.asarray(chk.mass(*values), dtype=float)
    if not np.allclose(Mm, Mm.T, rtol=0, atol=1e-14 * max(1.0, np.abs(Mm).max())):
        raise InputError(f"mass matrix {Mm.tolist()} is not symmetric")
    ev = np.linalg.eigvalsh(Mm)
    if ev.min() <= 1e-12 * max(1.0, abs(ev).max()):
        raise InputError(f"mass matrix {Mm.tolist()} is singular or not positive definite "
                         f"(eigenvalues {ev.tolist()}); every coordinate needs a positive mass")
    for k, (name, (dirf, bp, bm, s0, harm, cf)) in enumerate(zip(s.element_names, chk.elements)):
        # the element's expressions (SymPy) only to name a bad value: a stored structure derives them then
        elem = lambda: s.elements[k]  # noqa: E731
        b_drive, b_back = float(bp(*values)), float(bm(*values))
        for side, b in (("drive", b_drive), ("back", b_back)):
            if b < 0:
                raise InputError(_named(s, values, getattr(elem(), f"gap_{side}"), b, "must be >= 0", name,
                                        f"{side}-side gap"))
        if b_drive + b_back <= 0:
            raise InputError(f"element {name!r}: the gap has zero width; give a positive gap")
        c = float(cf(*values))
        if c < 0:
            raise InputError(_named(s, values, elem().damping, c, "must be >= 0", name, "damping"))
        hv = [(m, float(a(*values)), float(p(*values))) for m, a, p in harm]
        kmin = stiffness_minimum(float(s0(*values)), hv)
        if not kmin > 0:
            e = elem()
            read = _reads(s, values, e.stiffness_mean, *(x for h in e.stiffness for x in (h.amplitude, h.phase)))
            raise InputError(f"element {e.name!r}: the mesh stiffness k(t) reaches {kmin:.6g} <= 0 "
                             f"within the period{f' with {read}' if read else ''}; the stiffness "
                             "must stay positive")
        d = np.asarray(dirf(*values), dtype=float)
        if not np.any(d != 0):
            raise InputError(f"element {name!r}: direction {d.tolist()} is zero")


def _reads(s: Structure, values: tuple[float, ...], *exprs: sp.Expr) -> str:
    """``name = value, ...`` of the parameters the expressions read, in the structure's order."""
    import sympy as sp

    used = set().union(*(sp.sympify(x).free_symbols for x in exprs)) if exprs else set()
    return ", ".join(f"{n} = {v:g}" for n, sym, v in zip(s.parameters, s.symbols, values) if sym in used)


def _named(s: Structure, values: tuple[float, ...], expr: sp.Expr, value: float, rule: str,
           element: str, quantity: str) -> str:
    """The message of a bad value of an element, naming what the user wrote: the parameter when
    ``expr`` is one (``backlash_back = -0.4: must be >= 0 (...)``), else the number, or the
    expression with the parameters it reads.

    >>> from gearsym.model import gear_model
    >>> m = gear_model(backlash_back=0.5)
    >>> _named(m.structure, m.values[:-1] + (-0.4,), m.structure.elements[0].gap_back, -0.4,
    ...        "must be >= 0", "mesh", "back-side gap")
    "backlash_back = -0.4: must be >= 0 (the back-side gap of element 'mesh')"
    """
    if expr in s.symbols:
        return (f"{s.parameters[s.symbols.index(expr)]} = {value:g}: {rule} "
                f"(the {quantity} of element {element!r})")
    import sympy as sp

    shown = f"{value:g}" if sp.sympify(expr).is_number else f"{expr} = {value:g}"
    read = _reads(s, values, expr)
    return f"element {element!r}: the {quantity} {shown} {rule}" + (f" ({read})" if read else "")
