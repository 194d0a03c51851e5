"""The whole derivation as data, and its LaTeX document ``derivations/gear_pair.tex``.

:func:`build_derivation` takes a model (None: the paper's).  The paper's document is the committed
``derivations/gear_pair.tex``; any other model gets the same structure with its own equations
(its equation of motion instead of the reduction from the torsional equations, its saltation
matrices and Liouville invariant, no corrections section), written to ``<name>.tex``
(:func:`derivation_name`).

A :class:`~gearsym.symbolic.document.Derivation` is an ordered list of sections, each an ordered
list of steps: a claim (prose), the SymPy objects the code computed, and optionally the result
of a check.  Its ``to_latex`` prints every formula with (a subclass of) SymPy's LaTeX printer
(:mod:`gearsym.symbolic.document`, shared with the n-coordinate document
:mod:`gearsym.symbolic.derivation_nd`); the only hand-written LaTeX is prose and layout.  The output is deterministic: no dates,
no paths, and every set-valued SymPy result is sorted before it is printed.

>>> doc = build_derivation()
>>> [s.title for s in doc.sections][:2]
['From the torsional equations to the dimensionless model', 'The piecewise-smooth system']
"""

from __future__ import annotations

import math
import os
import re
from functools import lru_cache
from pathlib import Path

import sympy as sp

from ..fileio import atomic_write
from . import corrections as C
from . import grazing as G
from . import paper as M
from . import reduction as R
from . import saltation as S
from . import sliding as SL
from .document import (ABSTRACT_MODEL, Derivation, Raw, Section, align, display, eq, latex_name, m, model_key,
                       prose, table, tex)

def _nc(name: str) -> sp.Symbol:
    """A noncommutative symbol (a matrix in a product)."""
    return sp.Symbol(name, commutative=False)


def _nF(field_name: str) -> sp.Expr:
    """<n, F> for display."""
    return G.Inner(sp.MatrixSymbol("n", 2, 1), sp.MatrixSymbol(field_name, 2, 1))


def _zero(expr) -> bool:
    return M.is_zero(expr)


# ---------------------------------------------------------------------------------------------
# Sections.


def _reduction_section() -> Section:
    sec = Section(
        "From the torsional equations to the dimensionless model",
        "The equations of motion (3)--(4) of pinion and gear, with eq.\\ (4) corrected "
        "(see Section~\\ref{sec:corr}), are",
    )
    eq3, eq4 = R.torsional_equations()
    r = R.relative_reduction()
    t = M.t
    xt = R.x(t)
    sec.add("", eq3, eq4)
    sec.add(
        "With the relative coordinate",
        eq(xt, R.R_p * R.theta_p(t) - R.R_g * R.theta_g(t) - R.e(t)),
    )
    sec.add(
        "SymPy solves (3)--(4) for " + m(R.theta_p(t).diff(t, 2)) + " and " + m(R.theta_g(t).diff(t, 2))
        + " and forms " + m(xt.diff(t, 2)) + "; after " + m(R.theta_p(t)) + " is eliminated through the "
        "definition of " + m(xt) + " the angles disappear:",
        eq(xt.diff(t, 2), r.xdd),
        check=(r.closed, "no " + m(R.theta_p(t)) + " or " + m(R.theta_g(t)) + " is left in the expression."),
    )
    sec.add(
        "The effective mass is read off as the factor that turns the coefficient of "
        + m(xt.diff(t)) + " into " + m(R.c) + "; the transmission-error force and the mean load "
        "are the " + m(R.e(t).diff(t, 2)) + " term and the remainder, multiplied by it:",
        align([(R.m_e, r.m_e), (sp.Symbol("F_av"), r.F_av), (sp.Symbol("F_e"), r.F_e)]),
    )
    sec.add(
        "This is eq.\\ (5):",
        eq(R.m_e * xt.diff(t, 2) + R.c * xt.diff(t) + R.k(t) * R.f(xt), sp.Symbol("F_av") + sp.Symbol("F_e")),
        check=(r.residual == 0, "the derived " + m(R.m_e * xt.diff(t, 2)) + " minus the two sides of (5) simplifies to 0."),
    )
    n1 = R.nondimensional_reduction(1)
    sec.add(
        "Mesh stiffness and transmission error with the first harmonic of the mesh frequency "
        "(eq.\\ (6); " + m(R.harmonics(1).kappa[0]) + " is the paper's dimensional " + m(sp.Symbol("k_1"))
        + "; the code takes any number " + m(sp.Symbol("N")) + " of harmonics, eq.\\ (2) with the phase corrected):",
        eq(R.k(t), R.mesh_stiffness(1).subs(R.harmonics(1).psi[0], 0)),
        eq(R.e(t), R.transmission_error(1)),
    )
    sec.add(
        "Substituting " + m(eq(xt, R.b * R.U(R.omega_0 * t))) + ", " + m(eq(t, R.tau / R.omega_0))
        + " into (5) (the chain rule is applied by SymPy) and dividing by " + m(R.b * R.k0) + " gives",
        eq(n1.scaled, 0),
    )
    sec.add(
        "Here the backlash function was scaled: dividing the dead zone of half-gap " + m(R.b) + " at " + m(R.b * M.x1) + " by " + m(R.b)
        + " and solving its conditions for " + m(M.x1) + " gives the unit dead zone of eq.\\ (8):",
        eq(sp.Function("f")(M.x1), R.scaled_dead_zone()),
        check=(
            _zero(R.scaled_dead_zone() - M.dead_zone(M.x1)),
            "equal to \\texttt{model.dead\\_zone}.",
        ),
    )
    sec.add(
        "The dimensionless groups are defined by",
        align([(d.lhs, d.rhs) for d in n1.definitions]),
    )
    sec.add(
        "and after they are substituted SymPy's simplification leaves eq.\\ (7) (dimensionless "
        "time renamed " + m(t) + "): the transmission error acts as the forcing "
        + m(M.f_e * M.omega**2 * sp.cos(M.omega * t + M.phi)) + ".",
        n1.equation,
        check=(
            _zero(n1.forcing - M.forcing) and _zero(n1.stiffness - M.stiffness),
            "stiffness and forcing equal \\texttt{model.stiffness} and \\texttt{model.forcing}.",
        ),
    )
    n2 = R.nondimensional_reduction(2, paper_stiffness_phase=False)
    sec.add(
        "With " + m(eq(sp.Symbol("N"), 2)) + " harmonics and the stiffness phases kept, the same code gives",
        n2.equation,
        check=(
            n2.forcing.has(sp.cos(2 * M.omega * t + n2.harmonics.e_phase[1])),
            "the second harmonic appears in the forcing with the factor " + m(eq(sp.Symbol("m") ** 2, 4)) + ".",
        ),
    )
    ok, _ = R.fields_match_model()
    fields = R.region_fields(1)
    sec.add(
        "With " + m(eq(M.x1, R.U(t))) + ", " + m(eq(M.x2, R.U(t).diff(t))) + " and the branch of "
        "the dead zone in each region, the first-order fields (eq.\\ (22), corrected) are",
        *(eq(sp.Symbol(f"F^({i + 1})"), F) for i, F in enumerate(fields)),
        check=(ok, "each equals \\texttt{model.REGIONS[r].field} for " + m(eq(sp.Symbol("r"), sp.Tuple(1, 2, 3))) + "."),
    )
    return sec


def _bound(v) -> sp.Expr:
    """A region bound for printing: +-oo, an integer, or the symbolic gap."""
    if isinstance(v, float):
        if math.isinf(v):
            return sp.oo if v > 0 else -sp.oo
        return sp.Integer(int(v)) if v == int(v) else sp.Float(v)
    return v


def _system_section(sm=None) -> Section:
    sm = M.resolve(sm)
    paper = M.is_paper(sm)
    x1, x2 = sm.x
    sec = Section(
        "The piecewise-smooth system",
        "Regions (eq.\\ (9)), boundaries (eq.\\ (10)), boundary subsets (eq.\\ (11)) and basic "
        "mappings (eq.\\ (12)) are tables of \\texttt{gearsym.symbolic.paper}; they are printed "
        "from those tables." if paper else
        "Regions, boundaries, boundary subsets and basic mappings are derived from the model object "
        "by \\texttt{gearsym.symbolic.regions.symbolic\\_model}; they are printed from those tables.",
    )
    rows = []
    for r in sm.regions:
        lo, hi = _bound(r.lower), _bound(r.upper)
        rows.append([m(M.region_symbol(r.name)), m(sp.Interval.open(lo, hi)), m(r.branch),
                     m(sm.stiffness * r.branch)])
    first, last = sm.regions[0].name, sm.regions[-1].name
    sec.add(
        "Regions " + m(M.region_symbol(first)) + "--" + m(M.region_symbol(last)) + " (the velocity "
        + m(x2) + " is unrestricted), the dead-zone branch " + m(sp.Function("f")(x1))
        + " and the restoring term in each:",
        table(["region", m(x1), m(sp.Function("f")(x1)), m(sp.Function("k")(M.t) * sp.Function("f")(x1))],
               rows, "llll"),
    )
    rows = [[m(M.region_symbol(b.name)), m(eq(b.h, 0)), m(M.region_symbol(b.plus)),
             m(M.region_symbol(b.minus)), m(b.gradient)] for b in sm.boundaries]
    sec.add("Boundaries " + m(eq(sp.Symbol("h"), 0)) + ":",
            table(["boundary", m(eq(sp.Symbol("h"), 0)), m(sp.StrictGreaterThan(sp.Symbol("h"), 0)),
                    m(sp.StrictLessThan(sp.Symbol("h"), 0)), m(sp.Symbol("h_x"))], rows, "lllll"))
    rows = []
    for s_ in sm.subsets:
        rel = sp.StrictGreaterThan(x2, 0) if s_.sign_v > 0 else sp.StrictLessThan(x2, 0)
        rows.append([m(M.subset_symbol(s_.name)), m(eq(x1, s_.u)), m(rel),
                     m(M.region_symbol(s_.source)) + " $\\to$ " + m(M.region_symbol(s_.target))])
    s0 = sm.subsets[0]
    sec.add("Boundary subsets (eq.\\ (11)); " + m(M.subset_symbol(s0.name)) + " is crossed from "
            + m(M.region_symbol(s0.source)) + " into " + m(M.region_symbol(s0.target)) + ":",
            table(["subset", "boundary", "velocity", "crossing"], rows, "llll"))
    rows = []
    for p in sm.mappings:
        note = ""
        if paper and (p.paper_departure or p.paper_arrival):
            note = "paper: " + m(M.subset_symbol(p.paper_departure or p.departure)) + " $\\to$ " + m(
                M.subset_symbol(p.paper_arrival or p.arrival))
        row = [m(sp.Symbol(f"P_{p.name[1:]}")), m(M.subset_symbol(p.departure)),
               m(M.subset_symbol(p.arrival)), m(M.region_symbol(p.region))]
        rows.append(row + [note] if paper else row)
    sec.add(
        "Basic mappings (eq.\\ (12), $P_2$ corrected): each flows in one region from a departure "
        "subset to an arrival subset:" if paper else
        "Basic mappings: each flows in one region from a departure subset to an arrival subset:",
        table(["mapping", "departure", "arrival", "region", "note"], rows, "lllll") if paper else
        table(["mapping", "departure", "arrival", "region"], rows, "llll"),
        check=(
            all(
                sm.subset(p.departure).target == p.region == sm.subset(p.arrival).source
                for p in sm.mappings
            ),
            "for every mapping the region entered at the departure subset is the region the arrival "
            "subset is reached from.",
        ),
    )
    return sec


def _formula16() -> sp.Eq:
    """Eq. (16) for display: S = I + (f+ - f-) h_x / <h_x, f->."""
    fp = sp.MatrixSymbol("f_p+", 2, 1)
    fm = sp.MatrixSymbol("f_p-", 2, 1)
    hx = sp.MatrixSymbol("h_x", 1, 2)
    return sp.Eq(sp.MatrixSymbol("S", 2, 2), sp.Identity(2) + (fp - fm) * hx / G.Inner(hx.T, fm))


def _saltation_section(sm=None) -> Section:
    sm = M.resolve(sm)
    paper = M.is_paper(sm)
    x1 = sm.x[0]
    sec = Section(
        "Saltation matrices",
        "For a transversal crossing of " + m(eq(sp.Symbol("h"), 0)) + " from the field " + m(sp.Symbol("f_p-"))
        + " into " + m(sp.Symbol("f_p+")) + " (eq.\\ (16); " + m(sp.Symbol("h_x")) + " is the gradient of "
        + m(sp.Symbol("h")) + "):",
    )
    if paper:
        corr17 = next(c for c in C.corrections() if c.equation == "(17)")
        sec.add("", corr17.paper)
    else:
        sec.add("", _formula16())
    for s in sm.subsets:
        off = S.model_saltation(s.name, evaluate_on_boundary=False, model=sm)
        on = S.model_saltation(s.name, model=sm)
        name = sp.Symbol(f"S_{s.name[2:]}")
        if paper:
            check = (on == sp.eye(2), m(sp.Symbol(f"S_{s.name[2:]}") - sp.Symbol("I"))
                     + " simplifies to the zero matrix on the boundary.")
        else:
            fm = S.on_boundary(sm.region(s.source).field, s.name, sm)
            fp = S.on_boundary(sm.region(s.target).field, s.name, sm)
            maps = _zero(on * fm - fp)
            tangent = _zero((on - sp.eye(2)) * sp.Matrix([0, 1]))
            check = (maps and tangent,
                     m(sp.Symbol(f"S_{s.name[2:]}")) + " maps the field before the crossing to the field "
                     "after it, " + m(eq(sp.Symbol("S") * sp.Symbol("f_p-"), sp.Symbol("f_p+")))
                     + ", and is the identity on the boundary's tangent " + m(sp.Tuple(0, 1))
                     + (" (it is not the identity)." if on != sp.eye(2) else "."))
        sec.add(
            "Crossing " + m(M.subset_symbol(s.name)) + " (" + m(M.region_symbol(s.source)) + " $\\to$ "
            + m(M.region_symbol(s.target)) + "): the formula, and its value on the boundary "
            + m(eq(x1, s.u)) + ":",
            eq(name, off),
            eq(name, on),
            check=check,
        )
    jumps = [S.field_jump(s.name, sm) for s in sm.subsets]
    if paper:
        sec.add(
            "The reason: the fields of adjacent regions differ only through " + m(M.stiffness * sp.Function("f")(M.x1))
            + ", and the dead zone vanishes at " + m(eq(M.x1, 1)) + " and " + m(eq(M.x1, -1))
            + ", so the field is continuous across the boundaries; only its Jacobian jumps:",
            eq(sp.Symbol("A_1") - sp.Symbol("A_2"), S.jacobian_jump("D1", "D2")),
            Raw(display(eq(sp.Add(sp.Symbol("A_3"), -sp.Symbol("A_2"), evaluate=False), S.jacobian_jump("D3", "D2")),
                         order="none")),
            check=(all(j == sp.zeros(2, 1) for j in jumps),
                   m(sp.Symbol("f_p+") - sp.Symbol("f_p-")) + " is the zero vector on each subset."),
        )
    else:
        rows = [[m(M.subset_symbol(s.name)), m(eq(x1, s.u)), m(j.T)] for s, j in zip(sm.subsets, jumps)]
        jac = []
        for B in sm.boundaries:
            gap, contact = S.gap_and_contact(B.name, sm)
            lhs = sp.Add(sp.Symbol("A_" + contact[1:]), -sp.Symbol("A_" + gap[1:]), evaluate=False)
            jac.append(Raw(display(eq(lhs, S.jacobian_jump(contact, gap, sm)), order="none")))
        cont = all(j == sp.zeros(2, 1) for j in jumps)
        sec.add(
            "The field jump " + m(sp.Symbol("f_p+") - sp.Symbol("f_p-")) + " on each subset ("
            + ("zero: the field is continuous across the boundaries" if cont else
               "not zero: the damping acts only in contact, so the field jumps by the damping force and "
               "the saltation matrices are not the identity") + "), and the jumps of the Jacobian:",
            table(["subset", "boundary", m(sp.Symbol("f_p+") - sp.Symbol("f_p-"))], rows, "lll"),
            *jac,
            check=(all(_zero(S.model_saltation(s.name, model=sm) - sp.eye(2)) == _zero(j) for s, j in zip(sm.subsets, jumps)),
                   "on each subset " + m(eq(sp.Symbol("S"), sp.Symbol("I"))) + " exactly where the field jump vanishes."),
        )
    _, _, prod = S.inverse_relation_general()
    if paper:
        sec.add(
            "The reverse crossing has the saltation matrix below (what eq.\\ (17) should state); for "
            "generic two-dimensional fields and a generic linear boundary SymPy simplifies the product "
            "of the two to the identity, so " + m(eq(_nc("S_12"), _nc("S_21") ** -1)) + ":",
            corr17.derived,
            eq(_nc("S_12") * _nc("S_21"), prod),
            check=(prod == sp.eye(2), "the product simplifies to the identity."),
        )
    else:
        inv = S.inverse_relation_model(sm)
        pairs = []
        for key, val in inv.items():
            a_, b_ = key.split("*")
            pairs.append(eq(_nc("S_" + a_[1:]) * _nc("S_" + b_[1:]), val))
        sec.add(
            "The reverse crossing has " + m(eq(_nc("S_rev"), _nc("S") ** -1)) + " (for generic "
            "two-dimensional fields and a generic linear boundary SymPy simplifies the product of the "
            "two to the identity); for this model:",
            *pairs,
            check=(prod == sp.eye(2) and all(v == sp.eye(2) for v in inv.values()),
                   "each product simplifies to the identity."),
        )
    names = {p.name for p in sm.mappings}
    if {"P1", "P2", "P3", "P4", "P5"} <= names and len(sm.regions) == 3:
        f39, b39 = S.periodic_mapping_chain(["P1", "P5"], model=sm)
        f41, b41 = S.periodic_mapping_chain(["P1", "P2", "P3", "P4"], model=sm)
        sec.add(
            "Periodic mappings are composed from the tables: after each basic mapping comes the "
            "saltation matrix of its arrival subset. Single-sided impact (eq.\\ (39)) and "
            "double-sided impact (eq.\\ (40), corrected):",
            eq(sp.Symbol("P_T"), S.chain_symbol(f39), evaluate=False),
            eq(sp.Symbol("P_T"), S.chain_symbol(f41), evaluate=False),
            check=(not b39 and not b41, "every arrival is the next departure; with all "
                   + m(eq(sp.Symbol("S_ij"), sp.Symbol("I"))) + " these are (39) and (41).") if paper else
            (not b39 and not b41, "every arrival is the next departure; the saltation matrices above "
             "are the factors between the mappings."),
        )
    if not paper:
        _liouville_steps(sec, sm)
    return sec


def liouville_invariant(model=None) -> tuple[sp.Expr, dict[str, sp.Symbol], tuple[sp.Expr, ...], dict[str, sp.Expr]]:
    """log det M of one period from Liouville's formula with saltation, as a SymPy expression.

    ``det M = exp(int_0^T tr A(t) dt) prod_i det S_i``; in the model class here every tr A_r is
    constant in time, so ``log det M = sum_r tr(A_r) tau_r + sum_i log det S_i`` with ``tau_r``
    the time the orbit spends in region r during the period (symbols ``tau_D1 ..``).  Returns
    ``(log det M, {region: tau symbol}, tr A_r per region, det S per subset)``; tr A_r and det S
    are :func:`gearsym.symbolic.liouville.liouville`'s.

    >>> from gearsym.model import gear_model
    >>> liouville_invariant(gear_model(damping="contact"))[0]
    -2*xi*(tau_D1 + tau_D3)
    """
    from ..symbolic.liouville import liouville

    sm = M.resolve(model)
    L = liouville(sm.structure)
    taus = {r.name: sp.Symbol(f"tau_{r.name}", nonnegative=True) for r in sm.regions}
    dets = {s.name: L.det_s[s.code] for s in sm.subsets}
    if any(tr.has(sm.t) or any(tr.has(x) for x in sm.x) for tr in L.trace):
        raise NotImplementedError("tr A_r depends on t or the state; the invariant needs its integral")
    logdet = sp.factor(sum((tr * taus[r.name] for tr, r in zip(L.trace, sm.regions)), sp.Integer(0))
                       + sum((sp.log(d) for d in dets.values()), sp.Integer(0)))
    return logdet, taus, L.trace, dets


def _det(x) -> sp.Expr:
    """det(x) for display."""
    return sp.Function("det")(x)


def _tr(x) -> sp.Expr:
    """tr(x) for display."""
    return sp.Function("tr")(x)


def _liouville_steps(sec: Section, sm) -> None:
    logdet, taus, traces, dets = liouville_invariant(sm)
    Ar, Si, Ym = sp.Symbol("A_r"), sp.Symbol("S_i"), sp.Function("Y")(M.t)
    rows = [[m(M.region_symbol(r.name)), m(tr), m(taus[r.name])] for r, tr in zip(sm.regions, traces)]
    # Jacobi's formula checked where A_r is constant: det exp(A tau) = exp(tr A tau)
    tau = sp.Symbol("tau", positive=True)
    jac_ok = True
    for r, tr in zip(sm.regions, traces):
        A = r.jacobian
        if not A.has(sm.t):
            jac_ok &= _zero(sp.simplify((A * tau).exp().det()) - sp.exp(tr * tau))
    lemma_ok = all(_zero(dets[s.name] - S.saltation_determinant(s.name, sm)) for s in sm.subsets)
    hx = sp.MatrixSymbol("h_x", 1, 2)
    lemma = G.Inner(hx.T, sp.MatrixSymbol("f_p+", 2, 1)) / G.Inner(hx.T, sp.MatrixSymbol("f_p-", 2, 1))
    sec.add(
        "\\textbf{Liouville's formula with saltation.} The fundamental matrix of the tangent flow "
        "obeys " + m(eq(sp.Derivative(_det(Ym), M.t), _tr(Ar) * _det(Ym)))
        + " inside region " + m(sp.Symbol("r")) + " and is multiplied by " + m(_det(Si))
        + " at each crossing, so over one period the monodromy matrix has "
        + m(eq(_det(sp.Symbol("M")), sp.exp(sp.Integral(_tr(sp.Symbol("A")), (M.t, 0, sp.Symbol("T"))))
                * sp.Product(_det(Si), (sp.Symbol("i"), 1, sp.Symbol("N")))))
        + ". The traces (constant in time) and the time spent in each region:",
        table(["region", m(_tr(Ar)), "time in it"], rows, "lll"),
        check=(jac_ok, "where " + m(Ar) + " is constant, "
               + m(eq(_det(sp.exp(Ar * tau)), sp.exp(_tr(Ar) * tau)))
               + " holds for the derived matrices (Jacobi's formula)."),
    )
    rows = [[m(M.subset_symbol(s.name)), m(dets[s.name])] for s in sm.subsets]
    sec.add(
        "The determinants of the saltation matrices, and the invariant they give (" + m(taus[sm.regions[0].name])
        + " etc.: the time spent in each region during the period):",
        table(["subset", m(_det(sp.Symbol("S")))], rows, "ll"),
        eq(sp.log(_det(sp.Symbol("M"))), logdet),
        check=(lemma_ok, m(_det(sp.Symbol("S"))) + " equals " + m(lemma)
               + " (the matrix determinant lemma, computed without forming " + m(sp.Symbol("S")) + ") on every subset."),
    )


def _LF(order: int) -> sp.Expr:
    """The symbol L_F h or L_F^2 h (for prose)."""
    return sp.Symbol("L_F") ** order * sp.Symbol("h")


def _most_negative_forcing(model) -> float:
    """The time in [0, T) where the model's q(t) is smallest (grid of 4096 points, then refined)."""
    from scipy.optimize import minimize_scalar

    sm = M.resolve(model)
    q = sp.lambdify(sm.t, sm.forcing.subs(dict(zip(model.structure.symbols, model.values))), modules="math")
    T = model.period
    grid = [T * i / 4096 for i in range(4096)]
    t0 = min(grid, key=q)
    res = minimize_scalar(q, bounds=(t0 - T / 4096, t0 + T / 4096), method="bounded",
                          options={"xatol": 1e-12})
    return float(res.x) % T


def _grazing_section(sm=None, model=None) -> Section:
    sm = M.resolve(sm)
    paper = M.is_paper(sm)
    x1, x2 = sm.x
    sec = Section(
        "Grazing",
        "For the time-dependent field the Lie derivative is "
        + m(eq(_LF(1), G.Inner(sp.MatrixSymbol("h_x", 1, 2).T, sp.MatrixSymbol("F", 2, 1)) + sp.Symbol("h_t")))
        + " (with " + m(eq(sp.Symbol("h_t"), sp.Derivative(sp.Function("h")(M.t), M.t))) + "); a grazing point has "
        + m(eq(sp.Symbol("h"), 0)) + ", " + m(eq(_LF(1), 0)) + ", " + m(sp.Ne(_LF(2), 0))
        + ", and the sign of " + m(_LF(2)) + " tells the side from which the flow touches the "
        "boundary (" + m(sp.StrictGreaterThan(_LF(2), 0)) + ": from " + m(sp.StrictGreaterThan(sp.Symbol("h"), 0)) + ").",
    )
    rows = []
    allq = True
    for g in G.all_grazing_conditions(sm):
        rows.append([m(M.region_symbol(g.region)), m(eq(g.h, 0)), m(g.Lh),
                     m(sp.Tuple(*g.point)), m(g.L2h_at_point)])
        allq &= _zero(g.L2h_at_point - sm.forcing)
    B0 = sm.boundaries[0]
    gap0, contact0 = S.gap_and_contact(B0.name, sm)
    sec.add(
        "Derived for each boundary and adjacent region (the full " + m(_LF(2))
        + " is the second field component, e.g. in " + m(M.region_symbol(contact0)) + " "
        + m(G.grazing_conditions(B0.name, contact0, sm).L2h) + "):",
        table(["field", "boundary", m(_LF(1)), "point", m(_LF(2)) + " there"], rows, "lllll"),
        check=(allq, "at each grazing point " + m(eq(_LF(2), sp.Function("q")(M.t))) + " for every adjacent region."),
    )
    phases = G.degenerate_grazing_phases(sm)
    phase = sm.structure.forcing[0].phase if sm.structure.forcing else None
    values = " or ".join(m(eq(x1, b.value)) for b in sm.boundaries)
    sec.add(
        "So the grazing conditions (32) read " + values + ", " + m(eq(x2, 0)) + " and " + m(sp.Ne(sm.forcing, 0))
        + "; " + m(sp.StrictLessThan(sm.forcing, 0)) + " means a touch from below (from "
        + m(M.region_symbol(gap0)) + " at " + m(eq(x1, B0.value)) + "). Degenerate grazing "
        + m(eq(sm.forcing, 0)) + " occurs for the phases",
        *(eq(phase, p) for p in phases),
        check=(
            all(_zero(sm.forcing.subs(phase, p)) for p in phases),
            "each solution substituted into $q$ gives 0; they are real only when "
            + m(G.degenerate_grazing_existence(sm)) + ".",
        ),
    )
    sec.add(
        "The second derivative of a boundary function along the flow, derived by differentiating "
        + m(sp.Function("H")(sp.Function("y_1")(M.t), sp.Function("y_2")(M.t))) + " twice with "
        + m(eq(sp.Derivative(sp.Function("y")(M.t), M.t), sp.Function("F")(sp.Symbol("y"), M.t))) + " ("
        + m(sp.Symbol("H_x")) + ", " + m(sp.Symbol("H_xx")) + ": gradient and Hessian of " + m(sp.Symbol("H"))
        + "; " + m(sp.Symbol("F_x")) + ", " + m(sp.Symbol("F_t")) + ": partial derivatives of " + m(sp.Symbol("F"))
        + "), is",
        eq(sp.Symbol("Hddot"), G.second_derivative_derived()),
        check=(G.check_second_derivative() == 0, "the direct chain rule minus this formula simplifies to 0."),
    )
    gc = G.grazing_correction(sm)
    sec.add(
        "\\textbf{Discontinuity map near grazing.} Take a free-flight ($" + tex(M.region_symbol(gap0))
        + "$) orbit with its apex at " + m(sp.Tuple(B0.value + G.d, 0)) + " at time " + m(G.t_g)
        + ", so that its acceleration there is " + m(eq(sp.Symbol("a"), gc.acceleration))
        + ", taken negative. Near the apex (" + m(eq(M.t, G.t_g + G.s)) + ")",
        eq(x1 - B0.value, gc.expansion),
    )
    sec.add(
        "It lies in " + m(M.region_symbol(contact0)) + " between the roots " + m(eq(G.s, gc.exit_times[0]))
        + " and " + m(eq(G.s, gc.exit_times[1])) + ", an excursion of duration",
        eq(sp.Symbol(r"\Delta s"), gc.excursion_time),
    )
    sec.add(
        "There the true field differs from the free flight by the extra acceleration "
        + m(gc.force) + "; with " + m(eq(G.k_g, sm.stiffness.subs(M.t, G.t_g))) + " frozen over "
        "the short excursion, SymPy integrates the velocity and position corrections:",
        eq(sp.Symbol(r"\Delta v"), gc.delta_v),
        eq(sp.Symbol(r"\Delta u"), gc.delta_u),
        check=(
            _zero(gc.delta_v + G.k_g * 4 * sp.sqrt(2) / 3 * G.d ** sp.Rational(3, 2) / sp.sqrt(-G.a)),
            "the velocity correction is proportional to " + m(G.d ** sp.Rational(3, 2)) + " (the 3/2-type "
            "singularity) while the position correction is " + m(sp.O(G.d**2)) + ", of higher order.",
        ),
    )
    if paper:
        from ..params import PAPER

        tg = (math.pi - PAPER.phi) / PAPER.omega
        coef = G.velocity_correction_coefficient(tg, PAPER)
        pairs = [(s_, getattr(PAPER, s_.name)) for s_ in M.PARAMS]
        who = "the paper's parameters"
    elif model is not None:
        tg = _most_negative_forcing(model)
        qv = float(sm.forcing.subs(dict(zip(model.structure.symbols, model.values))).subs(M.t, tg))
        coef = G.velocity_correction_coefficient(tg, model) if qv < 0 else None
        pairs = list(zip(model.structure.symbols, model.values))
        who = "the model's parameters"
    else:
        coef = None
    if coef is not None:
        sec.add(
            "For " + who + " ("
            + ", ".join(m(eq(s_, sp.Float(v, 4))) for s_, v in pairs)
            + ") at the time of the most negative " + m(sp.Symbol("q")) + ", "
            + m(eq(G.t_g, sp.Float(tg, 6))) + ", the coefficient is "
            + m(eq(sp.Symbol(r"\Delta v") / G.d ** sp.Rational(3, 2), sp.Float(coef, 6)))
            + (". \\texttt{gearsym.verification.discontinuity.verify\\_discontinuity\\_map} checks the "
               "exponent " + m(sp.Rational(3, 2)) + " and this coefficient against accurate integrations."
               if paper else "."),
        )
    return sec


def _sliding_section(sm=None) -> Section:
    sm = M.resolve(sm)
    paper = M.is_paper(sm)
    x1, x2 = sm.x
    B0 = sm.boundaries[0]
    gap0, contact0 = S.gap_and_contact(B0.name, sm)
    others = [S.gap_and_contact(b.name, sm)[1] for b in sm.boundaries[1:]]
    sec = Section(
        "Sliding along the boundaries",
        "The Filippov field on a boundary with normal " + m(sp.Symbol("n")) + " is the convex "
        "combination (25), " + m(eq(sp.MatrixSymbol("F^0", 2, 1), SL.lam * sp.MatrixSymbol("F^beta", 2, 1)
                                 + (1 - SL.lam) * sp.MatrixSymbol("F^alpha", 2, 1)))
        + ", with " + m(SL.lam) + " from " + m(eq(_nF("F^0"), 0)) + " (eq.\\ (26)); the input field is "
        + m(sp.Symbol(f"F^({gap0[1:]})")) + ", the output field " + m(sp.Symbol(f"F^({contact0[1:]})"))
        + "".join(" (or " + m(sp.Symbol(f"F^({o[1:]})")) + ")" for o in others) + ".",
    )
    lam = SL.lam
    for b in sm.boundaries:
        u = SL.unperturbed_sliding(b.name, sm)
        sec.add(
            "On " + m(eq(b.h, 0)) + " with " + m(eq(sp.Symbol("n"), sp.Matrix([1, 0]).T))
            + " the numerator and the denominator of " + m(lam) + " are "
            + m(u.numerator) + " and " + m(u.denominator) + ":",
            check=(u.denominator == 0, "the denominator is identically zero, so $\\lambda$ is undefined: "
                   + m(u.value_at_x2_zero) + " ($0/0$) at $x_2 = 0$ and unbounded otherwise."),
        )
    p = SL.perturbed_sliding(B0.name, sm)
    sec.add(
        "On the perturbed boundary " + m(eq(x1 + SL.delta * x2, B0.value)) + " with "
        + m(eq(sp.Symbol("n"), p.normal.T)) + " (eq.\\ (28)):",
        eq(_nF(f"F^({gap0[1:]})"), p.nF_alpha),
        eq(_nF(f"F^({contact0[1:]})"), p.nF_beta),
        eq(lam, p.lam),
    )
    rest = [SL.perturbed_sliding(b.name, sm) for b in sm.boundaries[1:]]
    last = sm.boundaries[-1]
    sec.add(
        "The convex combination (25) with this " + m(lam) + ", evaluated on the perturbed boundary, and the "
        "field solved from " + m(eq(_nF("F^0"), 0)) + " with " + m(eq(sp.Symbol("F^0_1"), x2))
        + " agree:",
        eq(sp.Symbol("F^0"), p.F0_convex),
        eq(sp.Symbol("F^0"), p.F0),
        check=(_zero(p.F0_convex - p.F0), ("the difference simplifies to zero (also on $x_1 + \\delta x_2 = -1$)."
               if paper else "the difference simplifies to zero (also on "
               + m(eq(x1 + SL.delta * x2, last.value)) + ").")
               if all(_zero(q.F0_convex - p.F0) for q in rest) else last.name + " differs."),
    )
    Y = sp.Matrix([sp.Function("x1")(M.t), sp.Function("x2")(M.t)])
    sec.add("So the sliding dynamics is the linear system (30):",
            eq(Y.diff(M.t), sp.MatMul(p.matrix, Y, evaluate=False), evaluate=False))
    for sign in (1, -1):
        s = SL.sliding_solutions(sign, sm)
        sec.add(
            "With " + m(eq(sp.Function("x1")(0), s.sign)) + ", " + m(eq(sp.Function("x2")(0), SL.x20))
            + " \\texttt{sp.dsolve} gives",
            *s.dsolve,
            check=(
                s.dsolve_residual == sp.zeros(2, 1) and s.dsolve_initial == (s.sign, SL.x20),
                "substituted into (30) the residual is zero and the initial values are met.",
            ),
        )
        sec.add(
            "The paper's (31) for this sign," if paper else "The form of the paper's (31) on this boundary,",
            s.paper[0],
            check=(
                s.paper_residual == sp.zeros(2, 1) and not _zero(s.paper_initial[0] - s.sign)
                and s.paper_on_perturbed_boundary == 0,
                "it solves (30), but at $t = 0$ it gives " + m(eq(sp.Function("x1")(0), s.paper_initial[0]))
                + ": it is the solution starting on the perturbed boundary, and "
                + m(eq(sp.Function("x1")(M.t) + SL.delta * sp.Function("x2")(M.t) - s.sign,
                          s.paper_on_perturbed_boundary)) + " along it.",
            ),
        )
    return sec


def _corrections_section() -> Section:
    sec = Section(
        "Corrections to the source\\label{sec:corr}",
        "Each item shows what the paper prints and what the computations above give, the reason, "
        "and the check that was run.",
    )
    for c in C.corrections():
        head = f"\\subsection*{{Eq.~{c.equation}: {prose(c.title)}}}" if c.equation.startswith("(") else \
            f"\\subsection*{{{c.equation}: {prose(c.title)}}}"
        parts: list = [Raw("\\textit{Paper:}")]
        parts += _objs(c.paper)
        if c.derived is not None:
            parts.append(Raw("\\textit{Derived:}"))
            parts += _objs(c.derived)
        parts.append(Raw(prose(c.explanation)))
        check = None if c.passed is None else (c.passed, prose(c.check))
        sec.add(head, *parts, check=check)
        if c.passed is None:
            sec.steps[-1].math += (Raw("\\checkline{not checked here: " + prose(c.check) + "}"),)
    return sec


def _objs(obj) -> list:
    if isinstance(obj, sp.Tuple) and len(obj) == 2 and all(isinstance(o, sp.Symbol) for o in obj):
        return [Raw("\\begin{equation*}\n  " + tex(obj[0]) + " \\longrightarrow " + tex(obj[1]) + "\n\\end{equation*}")]
    if isinstance(obj, tuple):
        return list(obj)
    if isinstance(obj, str):
        return [Raw(prose(obj))]
    return [obj]


def _model_section(sm, model=None) -> Section:
    """The model's equation of motion, its parts and its first-order fields (replaces the reduction)."""
    st = sm.structure
    x1, x2 = sm.x
    t = M.t
    u = sp.Function("u")(t)
    if st.n != 1:  # pragma: no cover - symbolic_model refuses n > 1 first
        raise NotImplementedError("the derivation of models with more than one coordinate")
    f = sp.Function("f")
    dfun = sp.Function("d")
    lhs = st.mass[0][0] * u.diff(t, 2) + st.damping[0][0] * u.diff(t) + st.stiffness[0][0] * u
    parts = []
    for i, e in enumerate(st.elements):
        tag = "" if len(st.elements) == 1 else f"_{i + 1}"
        le = e.direction[0]
        fe, de = sp.Function("f" + tag), sp.Function("d" + tag)
        ke = sp.Function("k" + tag)(t)
        dd = de(le * u) if e.damping_when == "contact" else sp.Integer(1)
        lhs += le * (e.damping * dd * le * u.diff(t) + ke * fe(le * u))
        dz = sp.Piecewise((x1 - e.gap_drive, x1 >= e.gap_drive), (x1 + e.gap_back, x1 <= -e.gap_back), (0, True))
        parts.append(eq(ke, e.stiffness_expr(st.omega, t)))
        parts.append(eq(fe(x1), dz))
        if e.damping_when == "contact":
            parts.append(eq(de(x1), sp.Piecewise((0, (x1 > -e.gap_back) & (x1 < e.gap_drive)), (1, True))))
    q = sp.Function("q")(t)
    sec = Section(
        "The model",
        "The model object (structure " + prose(f"`{st.name}`") + ", fingerprint "
        + prose(f"`{st.fingerprint}`") + ") describes a clearance-type gear model; its equation of "
        "motion, printed from its SymPy expressions, is",
    )
    sec.add("", eq(lhs, q))
    sec.add("with the stiffness, the dead zone of the clearance"
            + (" and the damping switch (the damping acts only in contact)"
               if any(e.damping_when == "contact" for e in st.elements) else "")
            + " and the right-hand side", *parts, eq(q, sm.forcing))
    rows = []
    vals = dict(zip(st.parameters, model.values)) if model is not None else {}
    for name, sym in zip(st.parameters, st.symbols):
        rows.append([prose(f"`{name}`"), m(sym)] + ([m(sp.Float(vals[name], 6))] if vals else []))
    sec.add("Its parameters" + (" and their values" if vals else "") + ":",
            table(["name", "symbol"] + (["value"] if vals else []), rows, "lll" if vals else "ll"))
    # second construction of the fields: the branch of f (and d) substituted into the equation of motion
    ok = True
    for r in sm.regions:
        sub = {}
        for i, e in enumerate(st.elements):
            tag = "" if len(st.elements) == 1 else f"_{i + 1}"
            lab = r.branches[i]
            delta = e.direction[0] * u
            sub[sp.Function("f" + tag)(delta)] = {"+": delta - e.gap_drive, "0": 0, "-": delta + e.gap_back}[lab]
            sub[sp.Function("d" + tag)(delta)] = 0 if lab == "0" else 1
            sub[sp.Function("k" + tag)(t)] = e.stiffness_expr(st.omega, t)
        acc = sp.solve(sp.Eq(lhs.subs(sub), sm.forcing), u.diff(t, 2))[0]
        acc = acc.subs({u.diff(t): x2}).subs({u: x1})
        ok &= _zero(sp.Matrix([x2, acc]) - r.field)
    sec.add(
        "With " + m(eq(x1, u)) + ", " + m(eq(x2, u.diff(t))) + " and the branch of the dead zone in "
        "each region, the first-order fields are",
        *(eq(sp.Symbol(f"F^({r.index})"), r.field) for r in sm.regions),
        check=(ok, "each equals the equation of motion above with the region's branch of "
               + m(f(x1)) + (" and " + m(dfun(x1)) if any(e.damping_when == "contact" for e in st.elements) else "")
               + " substituted and solved for " + m(u.diff(t, 2)) + "."),
    )
    return sec


_ABSTRACT_PAPER = r"""Every formula in this document was computed by SymPy from the model of He et al.\ (Discrete Dyn.\
Nat.\ Soc.\ 2018, 3498057) and printed with \texttt{sympy.latex}; nothing is typed by hand. Each
``Check'' line reports a symbolic verification that the code performed while writing this file.
The last section lists the corrections to the paper that these computations found."""

def build_derivation(model=None) -> Derivation:
    """The full derivation of a model (None: the paper's): the paper's has reduction, system,
    saltation, grazing, sliding and corrections; any other model the same structure with its own
    equations, its saltation matrices and Liouville invariant, and no corrections section.

    ``model``: a Model (its values give the numeric example), a Structure or a SymbolicModel.
    """
    structure, values_model = model_key(model)
    if structure == M.PAPER_SYMBOLIC.structure:
        return _paper_derivation()
    if structure.n > 1:
        from .derivation_nd import nd_derivation

        return nd_derivation(values_model if values_model is not None else structure)
    return _model_derivation(structure, values_model)


@lru_cache(maxsize=1)
def _paper_derivation() -> Derivation:
    return Derivation(
        "The gear pair with backlash: a SymPy derivation",
        [
            _reduction_section(),
            _system_section(),
            _saltation_section(),
            _grazing_section(),
            _sliding_section(),
            _corrections_section(),
        ],
        abstract=_ABSTRACT_PAPER,
    )


@lru_cache(maxsize=8)
def _model_derivation(structure, model) -> Derivation:
    sm = M.resolve(structure)
    return Derivation(
        f"Model \\texttt{{{latex_name(structure.name)}}}: a SymPy derivation",
        [
            _model_section(sm, model),
            _system_section(sm),
            _saltation_section(sm),
            _grazing_section(sm, model),
            _sliding_section(sm),
        ],
        abstract=ABSTRACT_MODEL,
    )


def derivation_name(model=None) -> str:
    """The file name of a model's derivation: ``gear_pair.tex`` for the paper's, else the structure's
    name (letters, digits, ``-`` and ``_`` kept) with ``.tex``.

    >>> from gearsym.model import gear_model
    >>> derivation_name(), derivation_name(gear_model(damping="contact"))
    ('gear_pair.tex', 'gear.tex')
    """
    sm = M.resolve(model)
    if sm.structure == M.PAPER_SYMBOLIC.structure:
        return "gear_pair.tex"
    stem = re.sub(r"[^A-Za-z0-9_-]", "_", sm.structure.name) or "model"
    return ("model_" + stem if stem == "gear_pair" else stem) + ".tex"


# ---------------------------------------------------------------------------------------------
# Files.


def write_latex(out_dir: str | os.PathLike[str], name: str | None = None, model=None) -> Path:
    """Write the derivation of ``model`` (None: the paper's) to ``out_dir/name`` atomically
    (temp file + os.replace); returns the path.  ``name`` defaults to :func:`derivation_name`.

    The folder must exist and be writable (the CLI checks it with ``check_writable_dir``).
    """
    path = Path(out_dir) / (name or derivation_name(model))
    atomic_write(path, build_derivation(model).to_latex().encode("utf-8"))
    return path
