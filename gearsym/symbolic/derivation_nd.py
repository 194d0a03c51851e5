"""The derivation document of an n-coordinate model (``gearsym derive --config`` with n > 1).

Sections, every formula printed from SymPy objects: for the shipped trains
(:mod:`gearsym.model.trains`) the dimensional equations and their reduction to the dimensionless
ones; the model (matrices, elements, parameters); the 3^E regions (a table of branch labels and
the element force on each branch, not 3^E full fields); the boundaries and crossings; the
saltation matrices (general formula, the field jump of each crossing); the grazing conditions per
element; the Liouville rate per region; Filippov sliding and the delta-perturbed system per
element (:mod:`gearsym.symbolic.nd`).

>>> from gearsym.model.trains import idler_model
>>> [s.title for s in nd_derivation(idler_model()).sections][:2]
['From the torsional equations to the dimensionless model', 'The model']
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from .regions import BRANCH_LETTER, TRANSITIONS, symbolic_model
from . import nd as N
from .document import ABSTRACT_MODEL, Derivation, Raw, Section, align, display, eq, latex_name, m, model_key, prose, table

_ABSTRACT_ND = ABSTRACT_MODEL + r"""
The model has several coordinates and several clearances; its regions are the products of the
clearances' branches."""


def _txt(s: str) -> str:
    return prose(s)


_t = sp.Symbol("t", real=True)
_e, _E, _r, _i = sp.symbols("e E r i", integer=True)
_delta_e = sp.Function("delta_e")(_t)
_l_e, _F_e, _c_e = sp.Symbol("l_e"), sp.Symbol("F_e"), sp.Symbol("c_e")
_det, _tr = sp.Function("det"), sp.Function("tr")


def _sum_e(term: sp.Expr) -> sp.Sum:
    """sum over the elements e = 1..E (for display)."""
    return sp.Sum(term, (_e, 1, _E))


def _inner(a: str, b: str, dim: int) -> sp.Expr:
    from .grazing import Inner

    return Inner(sp.MatrixSymbol(a, dim, 1), sp.MatrixSymbol(b, dim, 1))


def _gradient() -> sp.Eq:
    return eq(sp.Symbol("h_x"), sp.Tuple(sp.Symbol("l_e^T"), 0))


def _chk(c: tuple) -> tuple[bool, str]:
    return c[0], prose(c[1]) + "."


def _train_section(structure) -> Section | None:
    from ..model import trains as T

    if structure.form == "bearing_clearance":
        d = T.bearing_derivation()
        title = "From Newton's equations to the dimensionless model"
    elif structure.form == "idler":
        d = T.idler_derivation()
        title = "From the torsional equations to the dimensionless model"
    else:
        return None
    sec = Section(title, "The dimensional symbols (SI units; time " + m(T.t) + "):")
    half = (len(d.symbols) + 1) // 2
    rows = []
    for i in range(half):
        row = [m(d.symbols[i][0]), _txt(d.symbols[i][1])]
        if i + half < len(d.symbols):
            row += [m(d.symbols[i + half][0]), _txt(d.symbols[i + half][1])]
        else:
            row += ["", ""]
        rows.append(row)
    sec.add("", table(["symbol", "meaning", "symbol", "meaning"], rows, "llll"))
    sec.add("The deflections along the line of action and the element forces (" + m(T.g(sp.Symbol("s"), sp.Symbol("w")))
            + " is the dead zone of half-width " + m(sp.Symbol("w")) + "):", *d.deflections, *d.forces[len(d.deflections):])
    sec.add("Kinetic energy and virtual work:", eq(sp.Symbol("T"), d.kinetic), eq(sp.Symbol(r"\delta W"), d.work))
    sec.add("Lagrange's equations " + m(eq(sp.Derivative(sp.Derivative(sp.Symbol("T"), sp.Symbol("qdot_i"), evaluate=False), _t, evaluate=False)
                                                 - sp.Derivative(sp.Symbol("T"), sp.Symbol("q_i"), evaluate=False), sp.Symbol("Q_i"))) + " give", *d.newton)
    sec.add("The relative coordinates (the rigid-body rotation removed) obey", *d.relative,
            check=_chk(d.checks[0]))
    sec.add("with the quantities read off the derived expressions", *(eq(e.lhs, e.rhs) for e in d.read_off),
            check=_chk(d.checks[1]))
    sec.add("The dimensionless groups are defined by",
            align([(e.lhs, e.rhs) for e in d.definitions if e.lhs not in {r.lhs for r in d.read_off}]), check=_chk(d.checks[2]))
    sec.add("The dead zone scales with the gap:", eq(T.g(sp.Symbol("b") * sp.Symbol("s"), sp.Symbol("b") * sp.Symbol("w")),
                                                    sp.Symbol("b") * T.g(sp.Symbol("s"), sp.Symbol("w"))),
            check=_chk(d.checks[3]))
    sec.add("Scaling the coordinates by the gap and the time by " + m(sp.Symbol("omega_0")) + " (chain rule by SymPy), "
            "dividing by the force scale and substituting the groups leaves the dimensionless equations "
            "(time renamed " + m(T.t) + ")", *d.dimensionless, *d.mesh_forces, check=_chk(d.checks[4]))
    if d.model_form != d.dimensionless:
        sec.add("In the model class's form " + m(eq(sp.Symbol("M") * sp.Symbol("qddot") + _sum_e(_l_e * _F_e), sp.Symbol("M") * sp.Symbol("r"))) + " (" + m(eq(sp.Symbol("M"), sp.MatrixSymbol("W", 2, 2).I))
                + "):", *d.model_form)
    return sec


def _model_section(structure, model) -> Section:
    sec = Section("The model", "The structure " + prose(f"`{structure.name}`") + " (fingerprint "
                  + prose(f"`{structure.fingerprint}`") + ") is " + m(eq(sp.Symbol("M") * sp.Symbol("qddot") + sp.Symbol("C") * sp.Symbol("qdot") + sp.Symbol("K") * sp.Symbol("q")
                        + _sum_e(_l_e * _F_e), sp.Symbol("load") + sp.Symbol("forcing")))
                  + " with " + m(eq(sp.Symbol("q"), sp.Matrix([sp.Symbol(c) for c in structure.coordinates]).T))
                  + " and the state " + m(eq(sp.Symbol("x"), sp.Matrix(symbolic_model(structure).x).T)) + ":")
    sec.add("", eq(sp.Symbol("M"), sp.Matrix(structure.mass)), eq(sp.Symbol("C"), sp.Matrix(structure.damping)),
            eq(sp.Symbol("K"), sp.Matrix(structure.stiffness)),
            eq(sp.Symbol("load"), sp.Matrix(structure.load).T))
    for f in structure.forcing:
        sec.add("Forcing " + m(sp.cos(f.order * structure.omega * sp.Symbol("t") + f.phase)) + " with amplitudes",
                eq(sp.Symbol("a"), sp.Matrix(f.amplitude).T))
    rows = []
    for i, e in enumerate(structure.elements):
        rows.append([prose(f"`{e.name}`"), m(sp.Matrix(e.direction).T), m(sp.Tuple(-e.gap_back, e.gap_drive)),
                     m(e.stiffness_expr(structure.omega, sp.Symbol("t"))), m(e.damping), e.damping_when])
    sec.add("The clearance elements (" + m(eq(_delta_e, sp.Symbol("l_e^T") * sp.Symbol("q"))) + ", gap "
            + m(sp.Interval(-sp.Symbol("b_-"), sp.Symbol("b_+"))) + ", " + m(eq(_F_e, _c_e * _delta_e.diff(_t) + sp.Function("k_e")(_t) * sp.Function("g_e")(_delta_e)))
            + "):", table(["element", m(sp.Symbol("l_e")), "gap", m(sp.Function("k_e")(_t)), m(sp.Symbol("c_e")), "damping"],
                           rows, "llllll"))
    vals = dict(zip(structure.parameters, model.values)) if model is not None else {}
    rows = [[prose(f"`{n}`"), m(s)] + ([m(sp.Float(vals[n], 6))] if vals else [])
            for n, s in zip(structure.parameters, structure.symbols)]
    sec.add("Its parameters" + (" and their values" if vals else "") + ":",
            table(["name", "symbol"] + (["value"] if vals else []), rows, "lll" if vals else "ll"))
    return sec


def _regions_section(structure) -> Section:
    sm = symbolic_model(structure)
    E = len(structure.elements)
    t = sm.t
    sec = Section("Regions", "Each element has three branches of its dead zone; a region is one branch per "
                  "element, " + m(sp.Integer(3) ** E) + " regions in all, numbered "
                  + m(eq(_r, sp.Sum(sp.Symbol("b_e") * 3 ** (_E - 1 - _e), (_e, 0, _E - 1)))) + " with "
                  + m(eq(sp.Symbol("b_e"), sp.Tuple(0, 1, 2))) + " for the branches p (drive-side contact), "
                  "0 (inside the gap), m (back-side contact).")
    rows = []
    for i, e in enumerate(structure.elements):
        d, dd = N.deflection(structure, i, sm.x)
        for lab, cond, br in (("+", sp.StrictGreaterThan(d, e.gap_drive), d - e.gap_drive),
                              ("0", sp.And(sp.Le(-e.gap_back, d), sp.Le(d, e.gap_drive)), sp.Integer(0)),
                              ("-", sp.StrictLessThan(d, -e.gap_back), d + e.gap_back)):
            damped = e.damping != 0 and (e.damping_when == "always" or lab != "0")
            rows.append([prose(f"`{e.name}`"), BRANCH_LETTER[lab], m(cond), m(br), "yes" if damped else "no"])
    sec.add("The branches of every element, its dead zone " + m(sp.Function("g_e")(_delta_e)) + " on each, and whether "
            "its damping acts there (" + m(eq(_F_e, _c_e * _delta_e.diff(_t) + sp.Function("k_e")(_t) * sp.Function("g_e")(_delta_e)))
            + " with " + m(_c_e) + " and " + m(sp.Function("k_e")(_t)) + " of the element table):",
            table(["element", "branch", "where", m(sp.Function("g_e")(_delta_e)), "damping"], rows, "lllll"))
    per = 3 if len(sm.regions) > 9 else 1
    rows = []
    nr = len(sm.regions)
    h = (nr + per - 1) // per
    for i in range(h):
        row = []
        for c in range(per):
            j = i + c * h
            if j < nr:
                r = sm.regions[j]
                row += [str(j), prose(f"`{r.name}`")]
            else:
                row += ["", ""]
        rows.append(row)
    sec.add("The regions (index " + m(sp.Symbol("r")) + ", name with one letter per element in element order):",
            table(["r", "region"] * per, rows, "ll" * per))
    top = sm.regions[0]
    n = structure.n
    sec.add("In region " + prose(f"`{top.name}`") + " (every clearance in drive-side contact) the field "
            + m(eq(sp.Symbol("F"), sp.Tuple(sp.Symbol("v"), sp.Symbol("a")))) + " has the accelerations",
            *(eq(sp.Symbol(f"a_{i + 1}"), top.field[n + i]) for i in range(n)))
    return sec


def _crossing_section(structure) -> Section:
    sm = symbolic_model(structure)
    cs = N.crossings(structure)
    dim = 2 * structure.n
    sec = Section("Boundaries, crossings and saltation matrices",
                  "Element " + m(sp.Symbol("e")) + " has the boundaries " + m(eq(_delta_e, sp.Symbol("b_+")))
                  + " and " + m(eq(_delta_e, -sp.Symbol("b_-"))) + ", with " + m(_gradient())
                  + "; a crossing changes one element's branch and is recorded with the code "
                  + m(4 * _e + sp.Symbol("o")) + " (" + m(sp.Symbol("o")) + ": 0 for p $\\to$ 0, 1 for 0 $\\to$ p, 2 for 0 $\\to$ m, 3 for m $\\to$ 0)" + ". At a transversal crossing from the field "
                  + m(sp.Symbol("f-")) + " into " + m(sp.Symbol("f+")) + " the saltation matrix is")
    fp = sp.MatrixSymbol("f+", dim, 1)
    fm = sp.MatrixSymbol("f-", dim, 1)
    hx = sp.MatrixSymbol("h_x", 1, dim)
    from .grazing import Inner

    sec.add("", sp.Eq(sp.MatrixSymbol("S", dim, dim), sp.Identity(dim) + (fp - fm) * hx / Inner(hx.T, fm)))
    rows = []
    for c in cs:
        rows.append([str(c.code), prose(f"`{c.name}`"), prose(f"`{structure.elements[c.element].name}`"),
                     BRANCH_LETTER[c.before] + " $\\to$ " + BRANCH_LETTER[c.after], m(eq(c.h, 0)),
                     m(sp.Matrix(c.jump).T) if c.jump != sp.zeros(dim, 1) else "0",
                     "I" if c.S == sp.eye(dim) else "shear", m(c.det)])
    sec.add("Every crossing; " + m(sp.Symbol("f+") - sp.Symbol("f-")) + " is evaluated on the boundary, "
            "for every combination of the other elements' branches:",
            table(["code", "subset", "element", "branch", "boundary", m(sp.Symbol("f+") - sp.Symbol("f-")), "S", m(sp.Function("det")(sp.Symbol("S")))],
                   rows, "llllllll"),
            check=(all(c.uniform and c.maps and c.tangent and sp.simplify(c.det - c.lemma) == 0 for c in cs),
                   "the field jump does not depend on the other elements' branches; "
                   + m(eq(sp.Symbol("S") * sp.Symbol("f-"), sp.Symbol("f+"))) + ", " + m(sp.Symbol("S"))
                   + " is the identity on the boundary's tangent space, and " + m(sp.Function("det")(sp.Symbol("S")))
                   + " equals " + m(_inner("h_x^T", "f+", dim) / _inner("h_x^T", "f-", dim)) + " (matrix determinant lemma) on every crossing."))
    if all(c.S == sp.eye(dim) for c in cs):
        sec.add("Every element's force is continuous across its boundaries (the dead zone vanishes there and the "
                "damping acts always), so every saltation matrix is the identity; the tangent flow is continuous.")
    return sec


def _grazing_section(structure) -> Section:
    sm = symbolic_model(structure)
    gs = N.grazing(structure)
    sec = Section("Grazing", "Element " + m(sp.Symbol("e")) + " grazes its boundary where "
                  + m(eq(sp.Symbol("h"), 0)) + " (" + m(eq(_delta_e, sp.Symbol("b_+"))) + " or "
                  + m(eq(_delta_e, -sp.Symbol("b_-"))) + "), " + m(eq(sp.Symbol("L_F") * sp.Symbol("h"), _delta_e.diff(_t)))
                  + " = 0 and " + m(sp.Ne(sp.Symbol("L_F") ** 2 * sp.Symbol("h"), 0)) + ", " + m(eq(sp.Symbol("L_F") ** 2 * sp.Symbol("h"), _delta_e.diff(_t, 2)))
                  + "; at the drive-side boundary " + m(sp.StrictLessThan(_delta_e.diff(_t, 2), 0))
                  + " is a touch from inside the gap, at the back side " + m(sp.StrictGreaterThan(_delta_e.diff(_t, 2), 0))
                  + ". With the other elements in their gaps:")
    for g in gs:
        el = structure.elements[g.element]
        sec.add("Element " + prose(f"`{el.name}`") + " at " + m(eq(g.h, 0)) + ": " + m(eq(sp.Symbol("L_F") * sp.Symbol("h"), g.Lh))
                + " and", eq(_delta_e.diff(_t, 2), g.L2h_inside),
                check=(g.continuous, "the same " + m(sp.Symbol("L_F") ** 2 * sp.Symbol("h")) + " from the contact side (the field is continuous)."
                       if g.continuous else "it differs on the contact side."))
    return sec


def _liouville_section(structure) -> Section:
    sm = symbolic_model(structure)
    tr, closed = N.liouville_rates(structure)
    groups: dict = {}
    for r, v in zip(sm.regions, tr):
        groups.setdefault(v, []).append(r.name)
    rows = [[m(v), str(len(names)), prose(", ".join(f"`{x}`" for x in names[:6]) + (" ..." if len(names) > 6 else ""))]
            for v, names in groups.items()]
    cs = N.crossings(structure)
    dets = sorted({c.det for c in cs}, key=sp.default_sort_key)
    sec = Section("Liouville's formula", "The fundamental matrix of the tangent flow has "
                  + m(eq(sp.Derivative(_det(sp.Function("Y")(_t)), _t), _tr(sp.Symbol("A_r")) * _det(sp.Function("Y")(_t)))) + " in region " + m(sp.Symbol("r"))
                  + " and is multiplied by " + m(sp.Function("det")(sp.Symbol("S"))) + " at each crossing; the traces:")
    sec.add("", table([m(_tr(sp.Symbol("A_r"))), "regions", "which"], rows, "lll"),
            check=(all(sp.expand(a - b) == 0 for a, b in zip(tr, closed)),
                   "each equals " + m(-_tr(sp.Symbol("M") ** -1 * (sp.Symbol("C") + _sum_e(sp.Symbol("d_e") * _c_e * _l_e * sp.Symbol("l_e^T")))))
                   + " (" + m(sp.Symbol("d_e")) + " = 1 where the element's damping acts)" + " computed from the structure."))
    sec.add("The determinants of the saltation matrices are " + ", ".join(m(d) for d in dets) + "; so "
            + m(eq(sp.log(_det(sp.Symbol("M"))), sp.Sum(_tr(sp.Symbol("A_r")) * sp.Symbol("tau_r"), (_r, 1, sp.Symbol("R")))
                        + sp.Sum(sp.log(_det(sp.Symbol("S_i"))), (_i, 1, sp.Symbol("N"))))) + ", "
            + m(sp.Symbol("tau_r")) + " the time spent in region " + m(sp.Symbol("r")) + " during the period"
            + ("; here " + m(eq(sp.log(_det(sp.Symbol("M"))), sp.Symbol("T") * next(iter(groups)))) + " and the "
               "Lyapunov exponents sum to " + m(next(iter(groups))) + "." if len(groups) == 1 and dets == [1] else "."))
    return sec


def _sliding_section(structure) -> Section:
    sm = symbolic_model(structure)
    sl = N.sliding(structure)
    sec = Section("Sliding along the boundaries", "On " + m(eq(_delta_e, sp.Symbol("b_+")))
                  + " the Filippov multiplier " + m(eq(sp.Symbol("lambda"), _inner("n", "F^alpha", 2 * structure.n) / _inner("n", "F^alpha - F^beta", 2 * structure.n)))
                  + " (input field " + m(sp.Symbol("F^alpha")) + " in the gap, output " + m(sp.Symbol("F^beta")) + " in contact, "
                  + m(eq(sp.Symbol("n"), sp.Tuple(sp.Symbol("l_e^T"), 0))) + "):")
    for s in sl:
        el = structure.elements[s.element]
        sec.add("Element " + prose(f"`{el.name}`") + ": numerator " + m(s.numerator) + ", denominator " + m(s.denominator) + ".")
    sec.add("The denominators are identically zero: both sides have " + m(eq(_inner("n", "F", 2 * structure.n), _delta_e.diff(_t)))
            + ", so " + m(sp.Symbol("lambda")) + " is undefined and there is no sliding motion on the unperturbed boundaries "
            "(as for one coordinate). On the perturbed boundary " + m(eq(_delta_e + N.delta * _delta_e.diff(_t), sp.Symbol("b_+")))
            + " with " + m(eq(sp.Symbol("n"), sp.Tuple(sp.Symbol("l_e^T"), N.delta * sp.Symbol("l_e^T"))))
            + " the multiplier is finite; for the first element " + m(eq(sp.Symbol("lambda"), sp.Symbol("N_lambda") / sp.Symbol("D_lambda")))
            + " with", *(eq(sp.Symbol(k), v) for k, v in zip(("N_lambda", "D_lambda"), sp.fraction(sl[0].lam))))
    sec.add("and the Filippov field " + m(eq(sp.Symbol("F^0"), sp.Symbol("F^alpha") + sp.Symbol("lambda") * (sp.Symbol("F^beta") - sp.Symbol("F^alpha"))))
            + " moves the deflection along the element's normal by",
            *(eq(sp.Symbol(f"l_{s.element + 1}^T", commutative=False) * sp.Symbol("a^0", commutative=False), s.normal_acceleration) for s in sl),
            check=(all(s.ok for s in sl), "for every element " + m(eq(_delta_e.diff(_t, 2), -_delta_e.diff(_t) / N.delta))
                   + ": the paper's sliding system (30) along the normal, " + m(eq(sp.Function("delta_e")(_t), sp.Symbol("b_+") + N.delta * sp.Symbol("v_0") * (1 - sp.exp(-_t / N.delta))))
                   + " (" + m(sp.Symbol("v_0")) + " the initial " + m(_delta_e.diff(_t)) + ")"
                   + ", whatever the other coordinates do."))
    return sec


@lru_cache(maxsize=8)
def _cached(structure, model):
    secs = [s for s in (_train_section(structure),) if s is not None]
    secs += [_model_section(structure, model), _regions_section(structure), _crossing_section(structure),
             _grazing_section(structure), _liouville_section(structure), _sliding_section(structure)]
    return Derivation(f"Model \\texttt{{{latex_name(structure.name)}}}: a SymPy derivation", secs,
                      abstract=_ABSTRACT_ND)


def nd_derivation(model) -> Derivation:
    """The :class:`~gearsym.symbolic.document.Derivation` of an n-coordinate model (a Model, a
    Structure or a SymbolicModel)."""
    structure, values_model = model_key(model)
    return _cached(structure, values_model)
