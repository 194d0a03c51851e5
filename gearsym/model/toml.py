"""Model files: the ``[model]`` table of a TOML file -> a validated :class:`Model`.

Three spellings of one model class (every value is data: numbers, lists, names; no string is
ever parsed as an expression):

* **the paper's shorthand** -- only the keys ``xi, k1, omega, f_e, f_av, phi`` (scalars): the
  paper's model, eq. (7)-(8);
* **the gear form** -- the shorthand plus any of ``k`` (list of stiffness harmonics k_m; ``k1``
  still means ``[k1]``), ``k_phase``, ``f_e`` and ``phi`` as lists, ``backlash_back``, ``damping``
  (``"always"`` | ``"contact"``), or ``[model.stiffness]`` with ``form = "rectangular"``,
  ``contact_ratio``, ``stiffness_ratio``, ``harmonics`` (the rectangular wave, SymPy's Fourier
  series) -- see :mod:`gearsym.model.gear`;
* **a train form** -- ``form = "bearing_clearance"`` or ``form = "idler"`` and that model's
  parameters as keys (named values only; every one has a default): the multi-clearance models
  derived in :mod:`gearsym.model.trains`;
* **the element form** -- ``coordinates``, ``mass``, ``linear_damping``, ``linear_stiffness``,
  ``load``, ``omega``, ``[model.parameters]`` (named values), ``[[model.element]]`` tables
  (``name, direction, gap, stiffness, stiffness_phase, damping, damping_when``) and
  ``[[model.forcing]]`` tables (``order, amplitude, phase, omega_power``).  A number anywhere may
  be replaced by the name of a declared parameter, which makes it a parameter of the model
  (sweepable, continuable).

Every bad input is an :class:`~gearsym.errors.InputError` with one line naming the key, the bad
value and what is allowed (with a "did you mean" for misspelt keys).
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from typing import Any

import sympy as sp

from ..errors import InputError
from .gear import PAPER_VALUES, gear_model, paper_model, rectangular_wave
from .spec import DAMPING_WHEN, Element, Forcing, Harmonic, Model, Structure

PAPER_KEYS = tuple(PAPER_VALUES)
GEAR_KEYS = ("xi", "omega", "f_av", "k", "k1", "k_phase", "f_e", "phi", "backlash_back",
             "damping", "stiffness", "name")
RECT_KEYS = ("form", "contact_ratio", "stiffness_ratio", "harmonics")
ELEMENT_FORM_KEYS = ("name", "description", "coordinates", "mass", "linear_damping",
                     "linear_stiffness", "load", "omega", "parameters", "element", "forcing")
ELEMENT_KEYS = ("name", "direction", "gap", "stiffness", "stiffness_phase", "damping",
                "damping_when")
FORCING_KEYS = ("order", "amplitude", "phase", "omega_power")

#: Meaning, type, default and allowed range of every model-file key (the reference the docs' model
#: page prints).  (key, where, type, default, meaning)
SCHEMA: tuple[tuple[str, str, str, str, str], ...] = (
    ("xi", "gear", "float >= 0", "0.024", "damping ratio xi = c / (2 sqrt(m_e k0))"),
    ("omega", "gear, element", "float > 0", "0.61", "mesh frequency omega_h / omega_0"),
    ("f_av", "gear", "float", "0.08", "mean load F_av / (b k0)"),
    ("k", "gear", "float or list of floats", "[0.06]",
     "stiffness harmonics k_m of k(t) = 1 + sum k_m cos(m omega t + psi_m); k(t) > 0 required"),
    ("k1", "gear", "float", "0.06", "the paper's name for k = [k1]"),
    ("k_phase", "gear", "list of floats (rad)", "all 0", "phases psi_m, one per k_m"),
    ("f_e", "gear", "float or list of floats", "[0.25]", "transmission-error harmonics e_m / b"),
    ("phi", "gear", "float or list of floats (rad)", "all 0", "their phases, one per f_e"),
    ("backlash_back", "gear", "float >= 0", "1", "back-side gap / drive-side gap"),
    ("damping", "gear", "'always' | 'contact'", "'always'",
     "mesh damping always (the paper) or only while the teeth touch"),
    ("stiffness.form", "gear", "'rectangular'", "-", "rectangular-wave mesh stiffness"),
    ("stiffness.contact_ratio", "gear", "float in (1, 2)", "-", "contact ratio epsilon"),
    ("stiffness.stiffness_ratio", "gear", "float > 0", "-", "double / single pair stiffness"),
    ("stiffness.harmonics", "gear", "int in 1..64", "-", "Fourier harmonics kept"),
    ("name", "gear, element", "string", "'gear' / 'model'", "a name for the derivation"),
    ("description", "element", "string", "''", "free text for the derivation's title"),
    ("coordinates", "element", "list of names", "-", "q_1 .. q_n"),
    ("mass", "element", "n x n list", "-", "mass matrix M (symmetric positive definite)"),
    ("linear_damping", "element", "n x n list", "zeros", "linear damping matrix C"),
    ("linear_stiffness", "element", "n x n list", "zeros", "linear stiffness matrix K"),
    ("load", "element", "list of n", "zeros", "constant load"),
    ("parameters", "element", "table name = float", "{}",
     "named parameters; their names may replace any number"),
    ("element.name", "element", "string", "'e1', 'e2', ..", "the element's name"),
    ("element.direction", "element", "list of n", "-", "l_e: delta_e = l_e . q"),
    ("element.gap", "element", "float or [drive, back]", "-", "b+ and b- (>= 0, width > 0)"),
    ("element.stiffness", "element", "list [s_0, s_1, ..]", "-",
     "k_e(t) = s_0 + sum s_m cos(m omega t + psi_m) > 0"),
    ("element.stiffness_phase", "element", "list [psi_1, ..]", "all 0", "phases psi_m"),
    ("element.damping", "element", "float >= 0", "0", "c_e"),
    ("element.damping_when", "element", "'always' | 'contact'", "'always'", "when c_e acts"),
    ("forcing.order", "element", "int >= 1", "-", "m: the force's frequency is m omega"),
    ("forcing.amplitude", "element", "float or list of n", "-", "a (on each coordinate)"),
    ("forcing.phase", "element", "float (rad)", "0", "p"),
    ("forcing.omega_power", "element", "int >= 0", "0", "amplitude times (m omega)^power"),
)


def _with_train_rows(schema):
    """SCHEMA with the derived multi-coordinate forms (:mod:`gearsym.model.trains`): a ``form``
    row, the forms added to the rows of the keys they share with the gear form (their own
    defaults in brackets where they differ), and a row for every other named value."""
    from .trains import BEARING_DEFAULTS, IDLER_DEFAULTS, MEANINGS, TRAIN_FORMS

    defaults = {"bearing_clearance": BEARING_DEFAULTS, "idler": IDLER_DEFAULTS}
    forms_of = {}
    for f in TRAIN_FORMS:
        for k in TRAIN_FORMS[f][1]:
            forms_of.setdefault(k, []).append(f)
    rows = []
    for key, where, ty, dflt, meaning in schema:
        if key in forms_of:
            fs = forms_of.pop(key)
            own = [f"{f}: {defaults[f][key]:g}" for f in fs if f"{defaults[f][key]:g}" != dflt]
            where = ", ".join([where, *fs])
            dflt = dflt + (f" ({'; '.join(own)})" if own else "")
        rows.append((key, where, ty, dflt, meaning))
    rows.append(("form", ", ".join(TRAIN_FORMS), " | ".join(repr(f) for f in TRAIN_FORMS), "-",
                 "a multi-coordinate model derived from its dimensional equations"))
    for k, fs in forms_of.items():
        dflt = " / ".join(f"{defaults[f][k]:g}" for f in fs)
        rows.append((k, ", ".join(fs), "float", dflt, MEANINGS[k]))
    return tuple(rows)


SCHEMA = _with_train_rows(SCHEMA)


def _hint(key: str, allowed: tuple[str, ...]) -> str:
    near = difflib.get_close_matches(key, allowed, n=1)
    return f" (did you mean {near[0]!r}?)" if near else ""


def _unknown(where: str, keys, allowed: tuple[str, ...]) -> None:
    for k in keys:
        if k not in allowed:
            raise InputError(f"{where}: unknown key {k!r}{_hint(k, allowed)}; allowed: "
                             f"{', '.join(allowed)}")


def _number(where: str, key: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise InputError(f"{where}: {key} = {v!r} is not a number")
    if not math.isfinite(float(v)):
        raise InputError(f"{where}: {key} = {v!r} is not finite")
    return float(v)


def _numbers(where: str, key: str, v: Any) -> float | list[float]:
    if isinstance(v, list):
        if not v:
            raise InputError(f"{where}: {key} = [] is empty; give at least one value")
        return [_number(where, f"{key}[{i}]", x) for i, x in enumerate(v)]
    return _number(where, key, v)


def model_from_table(table: Any, where: str = "[model]") -> Model:
    """The :class:`Model` that a ``[model]`` table describes (module docstring).

    >>> model_from_table({"f_av": 0.1}).structure.name
    'paper'
    >>> model_from_table({"k": [0.06, 0.03], "damping": "contact"}).parameters[-1]
    'k2'
    """
    if not isinstance(table, dict):
        raise InputError(f"{where} must be a table of keys, got {table!r}")
    if "element" in table or "coordinates" in table or "mass" in table:
        return _element_form(table, where)
    if "form" in table:
        return _train_form(table, where)
    keys = set(table)
    if keys <= set(PAPER_KEYS) and all(not isinstance(v, (list, dict)) for v in table.values()):
        vals = {k: _number(where, k, v) for k, v in table.items()}
        return paper_model(**vals)
    _unknown(where, table, GEAR_KEYS)
    kw: dict[str, Any] = {}
    for k in ("xi", "omega", "f_av", "backlash_back"):
        if k in table:
            kw[k] = _number(where, k, table[k])
    if "k" in table and "k1" in table:
        raise InputError(f"{where}: give k or k1, not both (k1 = x means k = [x])")
    if "stiffness" in table:
        if "k" in table or "k1" in table:
            raise InputError(f"{where}: give [model.stiffness] or k, not both")
        st = table["stiffness"]
        if not isinstance(st, dict):
            raise InputError(f"{where}: stiffness must be a table ([model.stiffness])")
        _unknown(f"{where} stiffness", st, RECT_KEYS)
        if st.get("form") != "rectangular":
            raise InputError(f"{where}: stiffness.form = {st.get('form')!r}; allowed: 'rectangular'")
        for k in ("contact_ratio", "stiffness_ratio", "harmonics"):
            if k not in st:
                raise InputError(f"{where}: stiffness.{k} is missing (rectangular wave needs "
                                 "contact_ratio, stiffness_ratio, harmonics)")
        h = st["harmonics"]
        if isinstance(h, bool) or not isinstance(h, int):
            raise InputError(f"{where}: stiffness.harmonics = {h!r} must be an integer in 1..64")
        kw["k"] = rectangular_wave(_number(where, "stiffness.contact_ratio", st["contact_ratio"]),
                                   _number(where, "stiffness.stiffness_ratio", st["stiffness_ratio"]),
                                   h)
    elif "k" in table:
        kw["k"] = _numbers(where, "k", table["k"])
    elif "k1" in table:
        kw["k"] = _number(where, "k1", table["k1"])
    for k in ("k_phase", "f_e", "phi"):
        if k in table:
            kw[k] = _numbers(where, k, table[k])
    if "damping" in table:
        d = table["damping"]
        if d not in DAMPING_WHEN:
            raise InputError(f"{where}: damping = {d!r}; allowed: {', '.join(map(repr, DAMPING_WHEN))}")
        kw["damping"] = d
    try:
        model = gear_model(**kw)
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None
    if "name" in table:  # the file's name for its model (the derivation's title and file name)
        name = table["name"]
        if not isinstance(name, str) or not name:
            raise InputError(f"{where}: name = {name!r} must be a non-empty string")
        model = Model(dataclasses.replace(model.structure, name=name), model.values)
    return model


def _train_form(table: dict, where: str) -> Model:
    """``form = "bearing_clearance" | "idler"`` and named parameter values (:mod:`.trains`)."""
    from .trains import TRAIN_FORMS

    form = table["form"]
    if form not in TRAIN_FORMS:
        raise InputError(f"{where}: form = {form!r}{_hint(str(form), tuple(TRAIN_FORMS))}; allowed: "
                         f"{', '.join(map(repr, TRAIN_FORMS))}")
    builder, names = TRAIN_FORMS[form]
    keys = ("form", *names)
    _unknown(where, table, keys)
    vals = {k: _number(where, k, v) for k, v in table.items() if k != "form"}
    try:
        return builder(**vals)
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None


# ---------------------------------------------------------------------------------------------
# the element form


class _Entries:
    """Numbers or declared parameter names -> SymPy entries; collects the parameters used."""

    def __init__(self, where: str, declared: dict[str, float]):
        self.where = where
        self.declared = declared
        self.symbols: dict[str, sp.Symbol] = {}

    def sym(self, name: str) -> sp.Symbol:
        if name not in self.symbols:
            self.symbols[name] = sp.Symbol(name, positive=True) if name == "omega" else sp.Symbol(name, real=True)
        return self.symbols[name]

    def entry(self, key: str, v: Any) -> sp.Expr:
        if isinstance(v, str):
            if v not in self.declared:
                raise InputError(f"{self.where}: {key} = {v!r} names no declared parameter; "
                                 f"declared: {', '.join(self.declared) or 'none'} "
                                 "(declare it in [model.parameters])")
            return self.sym(v)
        x = _number(self.where, key, v)
        return sp.Integer(int(x)) if x == int(x) and abs(x) < 2**53 else sp.Float(x)

    def vector(self, key: str, v: Any, n: int, default: float | None = None) -> tuple[sp.Expr, ...]:
        if v is None:
            if default is None:
                raise InputError(f"{self.where}: {key} is missing")
            return tuple(sp.Integer(int(default)) for _ in range(n))
        if not isinstance(v, list):
            if n == 1:
                v = [v]
            else:
                raise InputError(f"{self.where}: {key} = {v!r} must be a list of {n} values")
        if len(v) != n:
            raise InputError(f"{self.where}: {key} has {len(v)} values; the model has {n} "
                             "coordinates")
        return tuple(self.entry(f"{key}[{i}]", x) for i, x in enumerate(v))

    def matrix(self, key: str, v: Any, n: int, default_zero: bool) -> tuple[tuple[sp.Expr, ...], ...]:
        if v is None:
            if not default_zero:
                raise InputError(f"{self.where}: {key} is missing")
            return tuple(tuple(sp.Integer(0) for _ in range(n)) for _ in range(n))
        if n == 1 and not isinstance(v, list):
            v = [[v]]
        if not (isinstance(v, list) and len(v) == n and all(isinstance(r, list) and len(r) == n for r in v)):
            raise InputError(f"{self.where}: {key} must be a {n} x {n} list of lists "
                             f"(the model has {n} coordinates)")
        return tuple(tuple(self.entry(f"{key}[{i}][{j}]", x) for j, x in enumerate(r))
                     for i, r in enumerate(v))


def _order(where: str, v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or v != int(v) or int(v) < 1:
        raise InputError(f"{where}: order = {v!r}; every frequency must be a whole multiple "
                         "m >= 1 of omega")
    return int(v)


def _element_form(table: dict, where: str) -> Model:
    _unknown(where, table, ELEMENT_FORM_KEYS)
    coords = table.get("coordinates")
    if not (isinstance(coords, list) and coords and all(isinstance(c, str) and c.isidentifier()
                                                       for c in coords)):
        raise InputError(f"{where}: coordinates = {coords!r} must be a non-empty list of names")
    if len(set(coords)) != len(coords):
        raise InputError(f"{where}: coordinates {coords!r} repeat a name")
    n = len(coords)
    declared = table.get("parameters", {})
    if not isinstance(declared, dict):
        raise InputError(f"{where}: parameters must be a table name = value")
    for k, v in declared.items():
        if not k.isidentifier():
            raise InputError(f"{where}: parameter name {k!r} is not an identifier")
        _number(where, f"parameters.{k}", v)
    if "omega" not in table:
        raise InputError(f"{where}: omega is missing (the fundamental frequency)")
    declared = {**declared}
    if isinstance(table["omega"], str):
        raise InputError(f"{where}: omega must be a number (it is always the parameter 'omega')")
    if "omega" in declared:
        raise InputError(f"{where}: declare omega as the key omega, not in [model.parameters]")
    declared["omega"] = _number(where, "omega", table["omega"])
    E = _Entries(where, declared)
    omega = E.sym("omega")
    mass = E.matrix("mass", table.get("mass"), n, False)
    C = E.matrix("linear_damping", table.get("linear_damping"), n, True)
    K = E.matrix("linear_stiffness", table.get("linear_stiffness"), n, True)
    load = E.vector("load", table.get("load"), n, default=0)
    elements = []
    raw = table.get("element", [])
    if not isinstance(raw, list) or not raw:
        raise InputError(f"{where}: give at least one [[model.element]] (a clearance)")
    for i, el in enumerate(raw):
        w = f"{where} element {i + 1}"
        if not isinstance(el, dict):
            raise InputError(f"{w} must be a table")
        _unknown(w, el, ELEMENT_KEYS)
        Ew = _Entries(w, declared)
        Ew.symbols = E.symbols
        name = el.get("name", f"e{i + 1}")
        if not isinstance(name, str) or not name.isidentifier():
            raise InputError(f"{w}: name = {name!r} must be an identifier")
        d = Ew.vector("direction", el.get("direction"), n)
        gap = el.get("gap")
        if gap is None:
            raise InputError(f"{w}: gap is missing (a number, or [drive, back])")
        gp = gap if isinstance(gap, list) else [gap, gap]
        if len(gp) != 2:
            raise InputError(f"{w}: gap = {gap!r} must be a number or [drive, back]")
        bp, bm = Ew.entry("gap[0]", gp[0]), Ew.entry("gap[1]", gp[1])
        for side, v in (("drive", gp[0]), ("back", gp[1])):
            if not isinstance(v, str) and v < 0:  # a named parameter is checked at its value
                raise InputError(f"{w}: gap = {gap!r}: the {side} side {v!r} must be >= 0 "
                                 "(gap = [drive, back], both >= 0, or one number for both)")
        st = el.get("stiffness")
        if not isinstance(st, list) or not st:
            raise InputError(f"{w}: stiffness must be a list [s_0, s_1, ...] (s_0 the mean)")
        st = [Ew.entry(f"stiffness[{j}]", x) for j, x in enumerate(st)]
        ph = el.get("stiffness_phase")
        if ph is None:
            ph = [0] * (len(st) - 1)
        if not isinstance(ph, list) or len(ph) != len(st) - 1:
            raise InputError(f"{w}: stiffness_phase needs {len(st) - 1} values (one per harmonic "
                             "s_1 ..), got {ph!r}")
        ph = [Ew.entry(f"stiffness_phase[{j}]", x) for j, x in enumerate(ph)]
        harm = tuple(Harmonic(m, st[m], ph[m - 1]) for m in range(1, len(st)))
        c = Ew.entry("damping", el.get("damping", 0))
        when = el.get("damping_when", "always")
        if when not in DAMPING_WHEN:
            raise InputError(f"{w}: damping_when = {when!r}; allowed: "
                             f"{', '.join(map(repr, DAMPING_WHEN))}")
        elements.append(Element(name, d, bp, bm, st[0], harm, c, when))
    if len({e.name for e in elements}) != len(elements):
        raise InputError(f"{where}: element names repeat")
    forcing = []
    rawf = table.get("forcing", [])
    if not isinstance(rawf, list):
        raise InputError(f"{where}: forcing must be [[model.forcing]] tables")
    for i, fo in enumerate(rawf):
        w = f"{where} forcing {i + 1}"
        if not isinstance(fo, dict):
            raise InputError(f"{w} must be a table")
        _unknown(w, fo, FORCING_KEYS)
        Ew = _Entries(w, declared)
        Ew.symbols = E.symbols
        m = _order(w, fo.get("order"))
        amp = Ew.vector("amplitude", fo.get("amplitude"), n)
        pw = fo.get("omega_power", 0)
        if isinstance(pw, bool) or not isinstance(pw, int) or pw < 0:
            raise InputError(f"{w}: omega_power = {pw!r} must be an integer >= 0")
        amp = tuple(a * (m * omega) ** pw for a in amp)
        forcing.append(Forcing(m, amp, Ew.entry("phase", fo.get("phase", 0))))
    used = [k for k in declared if k in E.symbols]
    names = ["omega"] + [k for k in used if k != "omega"]
    name = table.get("name", "model")
    if not isinstance(name, str):
        raise InputError(f"{where}: name = {name!r} must be a string")
    desc = table.get("description", "")
    s = Structure(name=name, coordinates=tuple(coords), mass=mass, damping=C, stiffness=K,
                  load=load, forcing=tuple(forcing), elements=tuple(elements),
                  parameters=tuple(names), symbols=tuple(E.sym(k) for k in names),
                  form="element", description=str(desc))
    try:
        return Model(s, tuple(declared[k] for k in names))
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None
