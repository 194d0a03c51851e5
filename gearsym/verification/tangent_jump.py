"""The saltation matrices against a numerical jump of the tangent across a crossing.

For a trajectory piece ``[t0, t1]`` containing exactly one transversal crossing (time ``tc``,
state ``xc``, subset ``dD_ij``) the derivative of the flow map ``x(t0) -> x(t1)`` is

    D phi = Phi_j(t1, tc) S_ij Phi_i(tc, t0),

``Phi_r`` the fundamental matrices of the region flows ``Y' = A_r(t) Y`` and ``S_ij`` the derived
saltation matrix (:func:`gearsym.symbolic.saltation.model_saltation`) evaluated at ``(tc, xc)``.
:func:`tangent_jump` computes ``D phi`` a second way, by central finite differences of the SciPy
baseline (:func:`gearsym.numeric.reference.baseline.baseline_trajectory`: event-driven ``solve_ivp``, no
saltation anywhere), and compares.  Without the saltation factor the two differ by
``Phi_j (S - I) Phi_i``, which is not small when S is not I (contact damping).

It imports both the symbolic layer and the numeric baseline, so it is part of neither: like every
check it lives in :mod:`gearsym.verification`, above both, which runs it through :func:`model_checks`.
"""

from __future__ import annotations

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from ..labels import BRANCH_LABELS, OFFSET_TRANSITION, code_offset
from ..model.convert import as_model

#: Tolerances of the finite-difference runs and the region flows.
RTOL, ATOL = 1e-12, 1e-14


def _region_flow(A, t0: float, t1: float) -> np.ndarray:
    """Phi(t1, t0) of Y' = A(t) Y, Y(t0) = I (DOP853 at RTOL/ATOL)."""
    def rhs(t, y):
        return (np.asarray(A(t), dtype=float) @ y.reshape(2, 2)).ravel()

    sol = solve_ivp(rhs, (t0, t1), np.eye(2).ravel(), method="DOP853", rtol=RTOL, atol=ATOL)
    return sol.y[:, -1].reshape(2, 2)


def find_crossings(model, x0=(1.5, 0.0), periods: float = 4.0, min_speed: float = 1e-2) -> dict:
    """{subset: (tc, u, v, before, after)}: the first crossing of each subset with |u'| >=
    min_speed, the time since the previous crossing (``before``) and until the next one
    (``after``, inf for the last), from a baseline run of ``periods`` forcing periods from ``x0`` at t = 0.

    >>> from gearsym.model import gear_model
    >>> sorted(find_crossings(gear_model(damping="contact", backlash_back=0.6)))
    ['dD12', 'dD21', 'dD23', 'dD32']
    """
    from ..numeric.reference.baseline import baseline_trajectory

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
    from ..numeric.reference.baseline import baseline_trajectory
    from ..symbolic import paper as M
    from ..symbolic.derivation import liouville_invariant
    from ..symbolic.saltation import model_saltation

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


def _region_flow_nd(A, t0: float, t1: float, d: int) -> np.ndarray:
    """Phi(t1, t0) of Y' = A(t) Y for a d x d Jacobian callable (DOP853 at RTOL/ATOL)."""
    def rhs(t, y):
        return (np.asarray(A(t), dtype=float) @ y.reshape(d, d)).ravel()

    sol = solve_ivp(rhs, (t0, t1), np.eye(d).ravel(), method="DOP853", rtol=RTOL, atol=ATOL)
    return sol.y[:, -1].reshape(d, d)


def tangent_jump_nd(model, *, x0=None, periods: float = 3.0, eps: float = 1e-5,
                    min_speed: float = 1e-2) -> list[dict]:
    """n coordinates: for the first well-separated crossing of every subset code met in a
    baseline run from ``x0`` (default: the first element a gap width beyond its drive-side
    boundary, at rest), finite differences of the baseline's flow map over an interval around it
    against Phi_after S Phi_before, S the derived matrix of :func:`gearsym.symbolic.nd.crossings`
    (the regions before and after from the crossing's own branches).  One dict per crossing with
    ``code``, ``name``, ``error``, ``error_without_S``."""
    from ..codegen import compiled
    from ..numeric.reference.baseline import baseline_trajectory
    from ..symbolic.nd import crossings as nd_crossings

    m = as_model(model)
    cm = compiled(m)
    sm = cm.symbolic
    d = 2 * m.structure.n
    E = len(m.structure.elements)
    L, G = cm.geometry(m)
    if x0 is None:
        x0 = np.zeros(d)
        x0[: d // 2] = L[0] / float(L[0] @ L[0]) * (2 * G[0, 0] + G[0, 1])
    tr = baseline_trajectory(m, x0, 0.0, periods * m.period, rtol=RTOL, atol=ATOL)
    cr = tr["crossings"]
    vals = dict(zip(m.structure.symbols, m.values))
    S_of = {c.code: c.S for c in nd_crossings(m.structure)}
    out, seen = [], set()
    for i in range(1, len(cr) - 1):
        tc, xc, e, code, name = cr[i]
        if code in seen or abs(float(L[e] @ np.asarray(xc)[d // 2:])) < min_speed:
            continue
        h = min(0.5, 0.4 * (tc - cr[i - 1][0]), 0.4 * (cr[i + 1][0] - tc))
        t0, t1 = tc - h, tc + h
        start = baseline_trajectory(m, x0, 0.0, t0, rtol=RTOL, atol=ATOL)["x"][-1]
        run = baseline_trajectory(m, start, t0, t1, rtol=RTOL, atol=ATOL)
        if [c[3] for c in run["crossings"]] != [code]:
            continue
        tc, xc = run["crossings"][0][0], np.asarray(run["crossings"][0][1])
        fd = np.empty((d, d))
        for j in range(d):
            dx = np.zeros(d)
            dx[j] = eps
            xp = baseline_trajectory(m, start + dx, t0, t1, rtol=RTOL, atol=ATOL)["x"][-1]
            xm = baseline_trajectory(m, start - dx, t0, t1, rtol=RTOL, atol=ATOL)["x"][-1]
            fd[:, j] = (xp - xm) / (2 * eps)
        # the regions before and after: every element's branch at the crossing state
        delta = L @ xc[: d // 2]
        labs = ["+" if de > G[k, 0] else ("-" if de < -G[k, 1] else "0") for k, de in enumerate(delta)]
        before, after = (BRANCH_LABELS[b] for b in OFFSET_TRANSITION[code_offset(code)])
        labs_b = tuple(before if k == e else labs[k] for k in range(E))
        labs_a = tuple(after if k == e else labs[k] for k in range(E))
        by = {r.branches: r for r in sm.regions}
        A_b = sp.lambdify(sm.t, by[labs_b].jacobian.subs(vals), modules="numpy")
        A_a = sp.lambdify(sm.t, by[labs_a].jacobian.subs(vals), modules="numpy")
        S = np.asarray(sp.lambdify((sm.t, *sm.x), S_of[code].subs(vals), modules="numpy")(tc, *xc),
                       dtype=float)
        Pb, Pa = _region_flow_nd(A_b, t0, tc, d), _region_flow_nd(A_a, tc, t1, d)
        seen.add(code)
        out.append({"code": code, "name": name, "error": float(np.abs(fd - Pa @ S @ Pb).max()),
                    "error_without_S": float(np.abs(fd - Pa @ Pb).max())})
    return out


def check_tangent_jump(model) -> tuple[bool, str]:
    """Every subset's derived S against the finite-difference tangent jump of the baseline, to 1e-6,
    and det of the finite-difference Jacobian against the Liouville invariant, to 1e-6 (for n
    coordinates: every subset crossed from the energetic start, S against the jump, to 1e-6)."""
    from ..symbolic.paper import resolve

    m = as_model(model)
    if m.structure.n > 1:
        from ..codegen import compiled

        L, G = compiled(m).geometry(m)
        d = 2 * m.structure.n
        rs, codes = [], set()
        for e in range(len(L)):  # one start per element: at rest, a gap width beyond its '+' side
            x0 = np.zeros(d)
            x0[: d // 2] = L[e] / float(L[e] @ L[e]) * (2 * G[e, 0] + G[e, 1])
            for r in tangent_jump_nd(m, x0=x0):
                if r["code"] not in codes:
                    codes.add(r["code"])
                    rs.append(r)
        ok = bool(rs) and all(r["error"] <= 1e-6 for r in rs)
        worst = max((r["error"] for r in rs), default=float("nan"))
        n_codes = 4 * len(m.structure.elements)
        return ok, (f"{len(rs)}/{n_codes} subsets crossed from one start per element; max |FD - "
                    f"Phi S Phi| = {worst:.1e} (tol 1e-6): " +
                    ", ".join(f"{r['name']} {r['error']:.1e} (without S {r['error_without_S']:.1e})"
                              for r in rs))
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


#: The check runs on n-coordinate models too (:func:`tangent_jump_nd`).
ND_READY = True


def model_checks(model) -> tuple[tuple[str, object], ...]:
    """The verify hook: ``(("saltation_tangent_jump", check), )`` for ``model``."""
    return (("saltation_tangent_jump", lambda: check_tangent_jump(model)),)
