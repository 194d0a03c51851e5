"""The saltation matrices against a numerical jump of the tangent across a crossing.

For a trajectory piece ``[t0, t1]`` containing exactly one transversal crossing (time ``tc``,
state ``xc``, subset ``dD_ij``) the derivative of the flow map ``x(t0) -> x(t1)`` is

    D phi = Phi_j(t1, tc) S_ij Phi_i(tc, t0),

``Phi_r`` the fundamental matrices of the region flows ``Y' = A_r(t) Y`` and ``S_ij`` the derived
saltation matrix (:func:`gearsym.symbolic.saltation.model_saltation`) evaluated at ``(tc, xc)``.
:func:`tangent_jump` computes ``D phi`` a second way, by central finite differences of the SciPy
baseline (:func:`gearsym.numeric.baseline.baseline_trajectory`: event-driven ``solve_ivp``, no
saltation anywhere), and compares.  Without the saltation factor the two differ by
``Phi_j (S - I) Phi_i``, which is not small when S is not I (contact damping).

This module sits above both the symbolic layer and the numeric baseline (it imports both), which
is why it is not part of either; :mod:`gearsym.verify` runs it through :func:`model_checks`.
"""

from __future__ import annotations

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from .model.convert import as_model

#: Tolerances of the finite-difference runs and the region flows.
RTOL, ATOL = 1e-12, 1e-14


def _region_flow(A, t0: float, t1: float) -> np.ndarray:
    """Phi(t1, t0) of Y' = A(t) Y, Y(t0) = I (DOP853 at RTOL/ATOL)."""
    def rhs(t, y):
        return (np.asarray(A(t), dtype=float) @ y.reshape(2, 2)).ravel()

    sol = solve_ivp(rhs, (t0, t1), np.eye(2).ravel(), method="DOP853", rtol=RTOL, atol=ATOL)
    return sol.y[:, -1].reshape(2, 2)


def find_crossings(model, x0=(1.5, 0.0), periods: float = 4.0, min_speed: float = 1e-2) -> dict:
    """{subset: (tc, u, v)}: the first crossing of each subset with |u'| >= min_speed, and the
    time since the previous crossing and until the next one (``gap_before``, ``gap_after``),
    from a baseline run of ``periods`` forcing periods from ``x0`` at t = 0.

    >>> from gearsym.model import gear_model
    >>> sorted(find_crossings(gear_model(damping="contact", backlash_back=0.6)))
    ['dD12', 'dD21', 'dD23', 'dD32']
    """
    from .numeric.baseline import baseline_trajectory

    m = as_model(model)
    tr = baseline_trajectory(m, x0, 0.0, periods * m.period, rtol=RTOL, atol=ATOL)
    cr = tr["crossings"]
    out = {}
    for i, (tc, u, v, name) in enumerate(cr):
        if name in out or abs(v) < min_speed or i == 0:
            continue
        before = tc - cr[i - 1][0]
        after = (cr[i + 1][0] - tc) if i + 1 < len(cr) else np.inf
        out[name] = (tc, u, v, before, after)
    return out


def tangent_jump(model, subset: str, *, x0=(1.5, 0.0), eps: float = 1e-5, half: float | None = None) -> dict:
    """Finite-difference D phi over one crossing of ``subset`` against Phi_after S Phi_before.

    ``half`` is the half-width of the interval around the crossing (default: 0.4 times the
    distance to the neighbouring crossings, at most 0.5).  Returns a dict with ``tc``, ``xc``,
    ``S`` (the derived matrix evaluated there), ``fd`` (finite differences), ``predicted``
    (Phi_after S Phi_before), ``error`` (max abs of their difference), ``error_without_S``
    (the same with S replaced by I), ``det_fd`` (det of the finite differences) and
    ``det_expected`` (the Liouville invariant exp(sum tr A_r tau_r) prod det S over the piece).

    >>> from gearsym.model import gear_model
    >>> r = tangent_jump(gear_model(damping="contact", backlash_back=0.6), "dD21")
    >>> r["error"] < 1e-6 < r["error_without_S"]
    True
    """
    from .numeric.baseline import baseline_trajectory
    from .symbolic import model as M
    from .symbolic.derivation import liouville_invariant
    from .symbolic.saltation import model_saltation

    m = as_model(model)
    sm = M.resolve(m)
    crossings = find_crossings(m, x0)
    if subset not in crossings:
        raise ValueError(f"no transversal crossing of {subset} found from x0 = {tuple(x0)}")
    tc, u, v, before, after = crossings[subset]
    h = min(0.5, 0.4 * before, 0.4 * after) if half is None else half
    t0, t1 = tc - h, tc + h
    start = baseline_trajectory(m, x0, 0.0, t0, rtol=RTOL, atol=ATOL)["x"][-1]
    run = baseline_trajectory(m, start, t0, t1, rtol=RTOL, atol=ATOL)
    names = [c[3] for c in run["crossings"]]
    if names != [subset]:
        raise ValueError(f"the interval [{t0}, {t1}] has crossings {names}, not one {subset}")
    tc, u, v = run["crossings"][0][:3]
    fd = np.empty((2, 2))
    for j in range(2):
        e = np.zeros(2)
        e[j] = eps
        xp = baseline_trajectory(m, start + e, t0, t1, rtol=RTOL, atol=ATOL)["x"][-1]
        xm = baseline_trajectory(m, start - e, t0, t1, rtol=RTOL, atol=ATOL)["x"][-1]
        fd[:, j] = (xp - xm) / (2 * eps)
    sub = sm.subset(subset)
    vals = dict(zip(m.structure.symbols, m.values))
    args = (sm.t, *sm.x)
    A_before = sp.lambdify(sm.t, sm.region(sub.source).jacobian.subs(vals), modules="numpy")
    A_after = sp.lambdify(sm.t, sm.region(sub.target).jacobian.subs(vals), modules="numpy")
    S_fn = sp.lambdify(args, model_saltation(subset, model=sm).subs(vals), modules="numpy")
    S = np.asarray(S_fn(tc, u, v), dtype=float)
    Pb = _region_flow(A_before, t0, tc)
    Pa = _region_flow(A_after, tc, t1)
    pred = Pa @ S @ Pb
    logdet, taus, _, _ = liouville_invariant(sm)
    spent = {tau: 0.0 for tau in taus.values()}
    spent[taus[sub.source]] += tc - t0
    spent[taus[sub.target]] += t1 - tc
    det_expected = float(sp.exp(logdet.subs(vals).subs(spent)))
    return {"subset": subset, "tc": tc, "xc": (u, v), "t0": t0, "t1": t1, "S": S, "fd": fd,
            "predicted": pred, "error": float(np.abs(fd - pred).max()),
            "error_without_S": float(np.abs(fd - Pa @ Pb).max()),
            "det_fd": float(np.linalg.det(fd)), "det_expected": det_expected}


def check_tangent_jump(model) -> tuple[bool, str]:
    """Every subset's derived S against the finite-difference tangent jump of the baseline, to 1e-6,
    and det of the finite-difference Jacobian against the Liouville invariant, to 1e-6."""
    from .symbolic.model import resolve

    m = as_model(model)
    parts, ok = [], True
    crossed = find_crossings(m)
    missing = [ss.name for ss in resolve(m).subsets if ss.name not in crossed]
    ok = len(missing) < len(resolve(m).subsets)
    for s in [ss.name for ss in resolve(m).subsets if ss.name in crossed]:
        r = tangent_jump(m, s)
        dd = abs(r["det_fd"] - r["det_expected"])
        ok &= r["error"] <= 1e-6 and dd <= 1e-6
        parts.append(f"{s}: |FD - Phi S Phi| = {r['error']:.1e} (without S {r['error_without_S']:.1e}), "
                     f"|det - invariant| = {dd:.1e}")
    if missing:
        parts.append(f"not crossed from (1.5, 0): {', '.join(missing)}")
    return bool(ok), "; ".join(parts)


#: Nothing for the paper's ``gearsym verify`` (its S = I is checked symbolically).
CHECKS: tuple = ()


def model_checks(model) -> tuple[tuple[str, object], ...]:
    """The verify hook: ``(("saltation_tangent_jump", check), )`` for ``model``."""
    return (("saltation_tangent_jump", lambda: check_tangent_jump(model)),)
