"""Corrections to the source paper, each found and checked by a SymPy computation.

:func:`corrections` returns a tuple of :class:`Correction` records: the equation number, what
the paper prints (a SymPy object where one can be written, else a short text), what gearsym
derives, why, how it was checked and whether that check passed.  The generated LaTeX document
prints both sides with :func:`sympy.latex`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from . import grazing as G
from . import paper as M
from . import reduction as R
from . import saltation as S
from . import sliding as SL


@dataclass(frozen=True)
class Correction:
    """One correction to the paper.

    Attributes
    ----------
    equation : the paper's equation (or figure) number, e.g. "(2)" or "Fig. 7".
    title : a short name.
    paper : what the paper prints: a SymPy object, a tuple of them, or text.
    derived : what gearsym derives (same kinds); None when only noted.
    explanation : why the printed form is wrong (plain text; code names in backticks).
    check : how the derived form was checked (plain text; code names in backticks).
    passed : whether that check passed (None for a note that is not checked here).
    """

    equation: str
    title: str
    paper: object
    derived: object
    explanation: str
    check: str
    passed: bool | None


def _eq2() -> Correction:
    m = sp.Symbol("m", integer=True, positive=True)
    km, ph = sp.IndexedBase("k"), sp.IndexedBase("varphi")
    oh = R.omega_h
    printed = sp.Eq(R.k(R.t), R.k0 + sp.Sum(km[m] * sp.cos(m * oh * R.t + ph[m] * R.t), (m, 1, sp.oo)))
    derived = sp.Eq(R.k(R.t), R.k0 + sp.Sum(km[m] * sp.cos(m * oh * R.t + ph[m]), (m, 1, sp.oo)))
    T = 2 * sp.pi / oh

    def drift(expr):
        finite = expr.rhs.subs(sp.oo, 2).doit()
        return sp.simplify(sp.expand_trig(finite.subs(R.t, R.t + T) - finite))

    ok = drift(derived) == 0 and drift(printed) != 0
    return Correction(
        "(2)",
        "phase of the stiffness harmonics",
        printed,
        derived,
        "A phase multiplied by t is a frequency shift: with varphi_m t the m-th harmonic has "
        "frequency m omega_h + varphi_m and k(t) is no longer periodic with the mesh period "
        "2 pi / omega_h that eq. (1) states.",
        "k(t + 2 pi/omega_h) - k(t) simplified for the sums truncated at m = 2: zero with "
        "varphi_m, nonzero with varphi_m t.",
        ok,
    )


def _eq4() -> Correction:
    printed = R.torsional_equations(printed=True)[1]
    derived = R.torsional_equations(printed=False)[1]
    bad = R.relative_reduction(printed=True)
    good = R.relative_reduction(printed=False)
    ok = (not bad.closed) and good.closed and good.residual == 0
    return Correction(
        "(4)",
        "theta_p'' in the damping bracket of the gear equation",
        printed,
        derived,
        "The damping force acts on the relative velocity R_p theta_p' - R_g theta_g' - e', as in "
        "(3).  With the printed theta_p'' the elimination leaves theta_g' (and a c^2 term) in the "
        "equation for x'': it does not reduce to (5).",
        "Both versions reduced by `relative_reduction()`: the printed (4) leaves theta_g in x''; "
        "the corrected one gives (5) with residual 0 and m_e = I_p I_g/(I_g R_p^2 + I_p R_g^2).",
        ok,
    )


def _eq22_omega2() -> Correction:
    ft = M.f_e * sp.cos(M.omega * M.t)
    printed = sp.Matrix([M.x2, -2 * M.xi * M.x2 + M.f_av + ft])
    derived = R.region_fields(1)[1]
    diff = sp.simplify(derived - printed)
    ok = diff[1] != 0 and sp.simplify(derived - M.REGIONS[1].field) == sp.zeros(2, 1)
    return Correction(
        "(22)",
        "F^(2) lacks omega^2",
        printed,
        derived,
        "The forcing -m_e e''/(b k_0) of the transmission error is f_e omega^2 cos(omega t + phi) "
        "in every region (as printed in (7), F^(1), F^(3), (33)-(36)); F^(2) prints f_e cos(omega t).",
        "F^(2) derived from (3)-(4) by `region_fields()` equals `model.REGIONS[1].field`; its "
        "difference from the printed F^(2) is nonzero.",
        ok,
    )


def _phase_dropped() -> Correction:
    u = R.U(M.t)
    printed = sp.Eq(
        u.diff(M.t, 2) + 2 * M.xi * u.diff(M.t) + M.stiffness * (u - 1),
        M.f_av + M.f_e * M.omega**2 * sp.cos(M.omega * M.t),
    )
    red = R.nondimensional_reduction(1)
    derived = red.equation.subs(R.f_hat(u), u - 1)
    ok = sp.simplify(red.forcing - M.forcing) == 0 and sp.simplify(printed.rhs - red.forcing) != 0
    return Correction(
        "(20), (22), (33)-(36)",
        "the phase phi dropped from the forcing",
        printed,
        derived,
        "Eq. (7) has f_e omega^2 cos(omega t + phi), and Section 3.3 uses phi = 4.47 and 4.21 "
        "(Figs. 7-8), but (20), F^(1)-F^(3) of (22), (33), (34), (35) and (36) print cos(omega t).  "
        "With phi != 0 the printed fields are a different system.  Shown: (33) (D1), printed and "
        "derived.  (35) also prints x2 = for x2' =.",
        "The forcing derived by `nondimensional_reduction()` equals `model.forcing` (with phi); the "
        "printed right-hand side differs from it by a nonzero expression.",
        ok,
    )


def _eq12_P2() -> Correction:
    P2 = next(m for m in M.BASIC_MAPPINGS if m.name == "P2")
    printed = sp.Tuple(M.subset_symbol(P2.paper_departure), M.subset_symbol(P2.arrival))
    derived = sp.Tuple(M.subset_symbol(P2.departure), M.subset_symbol(P2.arrival))
    _, breaks_paper = S.periodic_mapping_chain(["P1", "P2", "P3", "P4"], paper=True)
    _, breaks = S.periodic_mapping_chain(["P1", "P2", "P3", "P4"])
    _, breaks39 = S.periodic_mapping_chain(["P1", "P5"])
    ok = bool(breaks_paper) and not breaks and not breaks39
    return Correction(
        "(12)",
        "departure of P2",
        printed,
        derived,
        "P2 is printed as dD21 -> dD23.  Leaving dD21 the flow enters D1 and must cross u = 1 "
        "again before it can reach u = -1; and in the double-sided chain (40)-(41) P2 follows P1, "
        "which arrives on dD12.  P2 is the free flight in D2 from dD12 to dD23.  Printed "
        "breaks: " + "; ".join(breaks_paper) + ".",
        "`periodic_mapping_chain` over `model.BASIC_MAPPINGS`: with the corrected P2 the chains "
        "(39) P1, P5 and (41) P1, P2, P3, P4 compose (each arrival is the next departure, and "
        "each mapping stays in one region); with the printed P2 they do not.",
        ok,
    )


def _eq17() -> Correction:
    fp = sp.MatrixSymbol("f_p+", 2, 1)
    fm = sp.MatrixSymbol("f_p-", 2, 1)
    hx = sp.MatrixSymbol("h_x", 1, 2)
    S21 = sp.MatrixSymbol("S_21", 2, 2)
    S12 = sp.MatrixSymbol("S_12", 2, 2)
    printed = sp.Eq(S21, sp.Identity(2) + (fp - fm) * hx / G.Inner(hx.T, fm))
    derived = sp.Eq(S12, sp.Identity(2) + (fm - fp) * hx / G.Inner(hx.T, fp))
    _, _, prod = S.inverse_relation_general()
    model_prod = S.inverse_relation_model()
    ok = prod == sp.eye(2) and all(v == sp.eye(2) for v in model_prod.values())
    return Correction(
        "(17)",
        "the reverse crossing",
        printed,
        derived,
        "\"If it is reversible, then\" is followed by (16) again.  The reverse crossing (from D+ "
        "back to D-) has S_12 = I + (f_p- - f_p+) grad h/(grad h . f_p+), which is S_21^{-1} (as "
        "the paper itself uses in (38)).",
        "For generic 2-D fields and a generic linear boundary, simplify(S_12 S_21) = I "
        "(`inverse_relation_general`); for the model S_12 S_21 = S_32 S_23 = I.",
        ok,
    )


def _eq19() -> Correction:
    printed = G.second_derivative_printed()
    derived = G.second_derivative_derived()
    ok = G.check_second_derivative() == 0
    return Correction(
        "(19)",
        "second derivative of H along the flow",
        printed,
        derived,
        "The printed first term <grad H, (dH/dx) F_i> pairs a vector with the scalar "
        "(dH/dx) F_i; the chain rule gives dF_i/dx there, and since the field depends on t a "
        "term dF_i/dt is added (H_x = dH/dx, H_xx its Hessian, F_x = dF/dx, F_t = dF/dt).  "
        "Grazing is decided by the sign of this second derivative, not by \"> 0\" alone: > 0 "
        "means the flow touches from H > 0, < 0 from H < 0.",
        "H(y1(t), y2(t)) with generic H and y' = F(y, t) differentiated twice by SymPy minus the "
        "derived formula simplifies to 0.",
        ok,
    )


def _eq29() -> Correction:
    p = SL.perturbed_sliding("D12")
    nF2 = G.Inner(sp.MatrixSymbol("n", 2, 1), sp.MatrixSymbol("F^(2)", 2, 1))
    printed = sp.Eq(nF2, M.x2)
    derived = sp.Eq(nF2, p.nF_alpha)
    ok = sp.simplify(p.nF_alpha - M.x2) != 0 and sp.simplify(p.nF_beta - M.x2) != 0
    return Correction(
        "(29)",
        "n^T F with the perturbed normal",
        printed,
        derived,
        "With n = (1, delta), n^T F^(r) = x2 + delta F^(r)_2, which is not x2 (that was (27), for "
        "n = (1, 0)).  (29) also writes F^(2)(x, t, mu_1) for mu_2.",
        "n^T F^(2) and n^T F^(1) with n = (1, delta) computed from the model fields; both differ "
        "from x2.",
        ok,
    )


def _eq26_lambda() -> Correction:
    u = SL.unperturbed_sliding("D12")
    printed = sp.Eq(SL.lam, sp.oo, evaluate=False)
    derived = sp.Eq(SL.lam, sp.Mul(u.numerator, sp.Pow(u.denominator, -1, evaluate=False), evaluate=False))
    ok = u.denominator == 0 and u.value_at_x2_zero is sp.nan
    return Correction(
        "(26)-(27)",
        "lambda on x1 = +-1",
        printed,
        derived,
        "For n = (1, 0) the denominator n^T (F^alpha - F^beta) is identically zero (both fields "
        "have first component x2), so lambda is undefined: 0/0 at x2 = 0, unbounded for x2 != 0.  "
        "\"lambda -> infinity\" is loose; the conclusion (no Filippov sliding for delta = 0) stands.",
        "`filippov_lambda` with the model fields: numerator x2, denominator simplifies to 0.",
        ok,
    )


def _eq31() -> Correction:
    s = SL.sliding_solutions(1)
    printed = s.paper[0]
    derived = s.dsolve[0]
    ok = (
        s.paper_residual == sp.zeros(2, 1)
        and s.dsolve_residual == sp.zeros(2, 1)
        and sp.simplify(s.paper_initial[0] - 1) != 0
        and s.dsolve_initial == (1, SL.x20)
        and sp.simplify(s.dsolve_paper_start[0].rhs - s.paper[0].rhs) == 0
    )
    return Correction(
        "(31)",
        "sliding solution and its initial condition",
        printed,
        derived,
        "The printed x1 = +-1 - delta x20 exp(-t/delta) solves (30) but has x1(0) = +-1 - delta "
        "x20, not the stated +-1: it is the solution that starts on the perturbed boundary "
        "x1 + delta x2 = +-1 and stays on it (x1 + delta x2 = +-1 for all t).  With x1(0) = +-1 "
        "the solution is x1 = +-1 + delta x20 (1 - exp(-t/delta)).  x2 = x20 exp(-t/delta) is "
        "right.  Shown for the + sign; the - sign is the same.",
        "`sp.dsolve` of (30) with x(0) = (+-1, x20) and with x(0) = (+-1 - delta x20, x20); both "
        "candidate solutions substituted into (30) (residual 0) and evaluated at t = 0.",
        ok,
    )


def _eq40() -> Correction:
    paper_factors = ["S12", "P4", "P23", "P3", "S32", "P2", "S21", "P1"]
    printed = S.chain_symbol(paper_factors)
    factors, breaks = S.periodic_mapping_chain(["P1", "P2", "P3", "P4"])
    derived = S.chain_symbol(factors)
    names = {m.name for m in M.BASIC_MAPPINGS}
    ok = (not breaks) and ("P23" not in names) and factors != paper_factors
    return Correction(
        "(40)",
        "double-sided periodic mapping",
        printed,
        derived,
        "There is no mapping P23 (the factor at that place must be the saltation matrix of the "
        "crossing dD23), and the saltation subscripts do not match the crossings: P1 arrives on "
        "dD12 (D1 -> D2), so S_12 follows P1; P2 arrives on dD23 (S_23), P3 on dD32 (S_32), P4 on "
        "dD21 (S_21).  Since all S_ij = I, (41) is unaffected.",
        "`periodic_mapping_chain(['P1', 'P2', 'P3', 'P4'])` builds the chain from `BASIC_MAPPINGS` "
        "and `BOUNDARY_SUBSETS` (each S is that of the arrival subset) and finds no breaks; the "
        "same construction reproduces (39) exactly.",
        ok,
    )


def _fig7() -> Correction:
    return Correction(
        "Fig. 7",
        "load of the second grazing trajectory",
        sp.Eq(M.f_av, sp.Float("0.596", 3)),
        sp.Eq(M.f_av, sp.Float("0.0596", 3)),
        "Every other load in the paper lies in 0.0585-0.25 and the Lyapunov discussion is about "
        "f_av near 0.06; 0.596 is probably 0.0596.  Noted only: to be checked numerically "
        "(does the trajectory from (1, 0.4) with phi = 4.21 graze (1, 0)?).",
        "not checked symbolically",
        None,
    )


@lru_cache(maxsize=1)
def corrections() -> tuple[Correction, ...]:
    """All corrections, in the order of the paper's equation numbers.

    >>> [c.equation for c in corrections()][:3]
    ['(2)', '(4)', '(12)']
    """
    return (
        _eq2(),
        _eq4(),
        _eq12_P2(),
        _eq17(),
        _eq19(),
        _phase_dropped(),
        _eq22_omega2(),
        _eq26_lambda(),
        _eq29(),
        _eq31(),
        _eq40(),
        _fig7(),
    )
