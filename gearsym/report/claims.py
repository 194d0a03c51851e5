"""The paper's claims as data, each with the rule that decides its verdict from the run's numbers.

The rules are the private ``_c_*`` functions below (one per claim). A :class:`Claim` has an id, its place in the paper, the claim in one line, the ``gearsym``
command that recomputes the number, and ``evaluate(R) -> (computed, verdict, reason)`` where
``R`` is the results dict of :func:`gearsym.report.reproduce.reproduce`.  Verdicts are one of
:data:`VERDICTS` and are decided by code, never typed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

REPRODUCED = "reproduced"
CORRECTED = "reproduced with a correction"
NOT_REPRODUCED = "not reproduced"
NOT_CHECKABLE = "not checkable"
VERDICTS = (REPRODUCED, CORRECTED, NOT_REPRODUCED, NOT_CHECKABLE)
#: Distance of an extremum of u from +-1 that counts as grazing.
GRAZE_TOL = 0.02
#: Tolerance on the period-doubling load.
PD_TOL = 0.001
LYAP_TOL = 2e-3
#: Tolerance on the load where chaos sets in (the paper's 0.06).
ONSET_TOL = 0.0025


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and the rule that checks it."""

    id: str
    place: str
    text: str
    command: str | Callable[[dict], str]
    evaluate: Callable[[dict], tuple[str, str, str]]

    def command_for(self, R: dict) -> str:
        """The runnable command that gives this claim's number, filled from the run's settings."""
        return self.command(R) if callable(self.command) else self.command


def _att_summary(A: dict) -> str:
    return "; ".join(f"{a['motion']} P{a['period'] or '-'} {a['mapping']} ({100 * a['basin_fraction']:.0f}%)"
                     for a in A["attractors"])


def _graze(R, case, b):
    return R["grazing"][case]["near"][b]


def _c_fig7a(R):
    e = _graze(R, "A", 1)
    v = REPRODUCED if e["distance"] <= GRAZE_TOL else NOT_REPRODUCED
    return (f"extremum of u at ({e['u']:.4f}, {e['v']:.1e}), t={e['t']:.3f}; |u-1|={e['distance']:.4f}",
            v, f"grazing if |u-1| <= {GRAZE_TOL} at an extremum within 3 periods")


def _c_fig7b(R):
    e, f = _graze(R, "B", 1), _graze(R, "B*", 1)
    ok_p, ok_c = e["distance"] <= GRAZE_TOL, f["distance"] <= GRAZE_TOL
    v = REPRODUCED if ok_p else (CORRECTED if ok_c else NOT_REPRODUCED)
    return (f"f_av=0.596: nearest extremum u={e['u']:.4f} (|u-1|={e['distance']:.4f}, motion "
            f"{R['grazing']['B']['motion']}); f_av=0.0596: u={f['u']:.4f} (|u-1|={f['distance']:.4f})",
            v, "0.596 is read as 0.0596" if v == CORRECTED else f"tolerance {GRAZE_TOL}")


def _c_fig8a(R):
    e = _graze(R, "A", -1)
    v = REPRODUCED if e["distance"] <= GRAZE_TOL else NOT_REPRODUCED
    return (f"extremum nearest u=-1 within 3 periods: u={e['u']:.4f} (|u+1|={e['distance']:.4f}); "
            f"this trajectory grazes (1,0) instead (|u-1|={_graze(R, 'A', 1)['distance']:.4f})",
            v, "the same initial state as Fig. 7 cannot graze both points; it grazes (1, 0)"
            if v == NOT_REPRODUCED else f"tolerance {GRAZE_TOL}")


def _c_fig8b(R):
    e, f = _graze(R, "C", 1), _graze(R, "C*", 1)
    ok_p, ok_c = e["distance"] <= GRAZE_TOL, f["distance"] <= GRAZE_TOL
    v = REPRODUCED if ok_p else (CORRECTED if ok_c else NOT_REPRODUCED)
    return (f"f_av=0.596: u={e['u']:.4f} (|u-1|={e['distance']:.4f}); f_av=0.0596: u={f['u']:.4f} "
            f"(|u-1|={f['distance']:.4f})", v, f"tolerance {GRAZE_TOL}; both readings graze (1, 0)"
            if ok_p and ok_c else f"tolerance {GRAZE_TOL}")


def _c_eq32(R):
    pts = [_graze(R, k, 1) for k in ("A", "B*", "C")]
    vmax = max(abs(p["v"]) for p in pts)
    amin = min(abs(p["a"]) for p in pts)
    qdev = max(abs(p["a"] - p["q"]) for p in pts)
    v = REPRODUCED if vmax < 1e-8 and amin > 1e-3 else NOT_REPRODUCED
    return (f"at the grazing points |x2| <= {vmax:.1e}, |x2'| >= {amin:.4f}, |x2' - q(t)| <= {qdev:.1e} "
            f"(q = f_av + f_e w^2 cos(w t + phi))", v, "x2 = 0 and x2' != 0 at the tangency")


def _c_phase(key):
    def f(R):
        A = R["phase"][key]
        found = [a for a in A["attractors"] if a["motion"] == A["claim"]]
        o = A["from_origin"]
        frac = sum(a["basin_fraction"] for a in found)
        v = REPRODUCED if found else NOT_REPRODUCED
        return (f"attractors: {_att_summary(A)}; from (0,0): {o['motion']} {o['mapping']}",
                v, (f"a {A['claim']} attractor exists (basin {100 * frac:.0f}% of the box) but coexists "
                    f"with {len(A['attractors']) - len(found)} other(s); the paper does not say it is not unique"
                    if found else f"no {A['claim']} attractor among those found"))
    return f


def _c_eq37(R):
    s = R["checks"]["saltation"]
    v = REPRODUCED if s["max_dev"] < 1e-12 and s["crossings"] > 0 else NOT_REPRODUCED
    return (f"max |S - I| = {s['max_dev']:.1e} over {s['crossings']} crossings of the orbits of Figs. 12, 14",
            v, "S computed from the general formula (16) with the model fields")


def _c_eq39(R):
    o = R["mappings"]["single"]["orbit"]
    v = REPRODUCED if o.mapping == "P5·P1" else NOT_REPRODUCED
    return (f"orbit at f_av={o.params.f_av:g}: {o.motion}, P_T = {o.mapping}", v,
            "mapping structure read off the orbit's crossings")


def _c_eq41(R):
    d = R["mappings"]["double"]
    if d is None:
        return ("no P4·P3·P2·P1 orbit found", NOT_REPRODUCED, "none in the scanned loads")
    o = d["orbit"]
    ok = o.mapping == "P4·P3·P2·P1"
    v = CORRECTED if ok else NOT_REPRODUCED
    return (f"orbit at f_av={o.params.f_av:g}: {o.motion}, P_T = {o.mapping}, stable={o.stable}", v,
            "structure as in (41) but P2 departs from dD12, not dD21 (eq. (12)), and (40) has no P23; "
            "see Corrections" if ok else "structure differs")


def _c_eq42(R):
    devs = []
    for k in ("single", "double"):
        m = R["mappings"].get(k)
        if m:
            o, ch = m["orbit"], m["chain"]
            devs.append(float(np.max(np.abs(np.sort_complex(ch.eigenvalues) - np.sort_complex(o.multipliers)))))
    dev = max(devs) if devs else float("nan")
    v = REPRODUCED if devs and dev < 1e-6 else NOT_REPRODUCED
    return (f"eigenvalues of DP_m···DP_1 vs Floquet multipliers: max difference {dev:.1e}", v,
            "chain rule over the basic mappings in section coordinates")


def _c_stable079(R):
    pts = [b for b in R["floquet"]["cont"].branch if b.period == 1 and b.value >= 0.079 - 1e-12]
    mx = max(float(np.max(np.abs(b.multipliers))) for b in pts)
    v = REPRODUCED if mx < 1 else NOT_REPRODUCED
    return (f"max |lambda| over the {len(pts)} continued period-1 orbits in [0.079, 0.086]: {mx:.4f}", v,
            "stable iff both |lambda| < 1")


def _c_pd(R):
    F = R["floquet"]
    pd = F["pd"]
    if pd is None:
        return ("no period doubling located", NOT_REPRODUCED, "continuation found no PD event")
    other = float(np.min(np.abs(pd.multipliers)))
    v = REPRODUCED if abs(pd.value - 0.0785) <= PD_TOL and other < 1 else NOT_REPRODUCED
    g = F["grid_pd"]
    gtxt = f"; grid interpolation {g:.5f}" if g is not None else ""
    return (f"PD at f_av = {pd.value:.5f} (continuation){gtxt}; the other multiplier |lambda| = {other:.4f}",
            v, f"|f_PD - 0.0785| = {abs(pd.value - 0.0785):.5f} (tolerance {PD_TOL})")


def _lyap(R):
    L = R["lyapunov"]
    return L["values"], L["lyap"][:, 0]


def _c_mle_neg(R):
    x, l1 = _lyap(R)
    sel = x > 0.06 + 1e-9
    bad = x[sel & (l1 > LYAP_TOL)]
    frac = float(np.mean(l1[sel] <= LYAP_TOL))
    v = REPRODUCED if bad.size == 0 or float(bad.max()) <= 0.06 + ONSET_TOL else NOT_REPRODUCED
    txt = f"lambda_1 <= {LYAP_TOL} at {100 * frac:.1f}% of {int(sel.sum())} loads in (0.06, 0.30]"
    if bad.size:
        txt += f"; lambda_1 > 0 at {bad.size} loads in [{bad.min():.4f}, {bad.max():.4f}]"
        per = R["lyapunov"].get("persist", [])
        if per:
            still = [f for f, l in per if l > LYAP_TOL]
            txt += (f"; after {R['lyapunov']['long_transient']} transient periods lambda_1 > 0 still at "
                    f"{len(still)} of {len(per)} (" + ", ".join(f"{f:.4f}: {l:+.4f}" for f, l in per) + ")"
                    + (": persistent chaos, a chaotic attractor" if still else ": transients only"))
    return (txt, v, f"from (0,0) at every load, {R['settings'].lyap_periods} periods; chaos above 0.06 "
            f"tolerated up to 0.06 + {ONSET_TOL} (the paper's threshold is read off a plot)")


def _c_mle_pos(R):
    x, l1 = _lyap(R)
    sel = x <= 0.06 + 1e-9
    frac = float(np.mean(l1[sel] > LYAP_TOL))
    onset = float(x[l1 > LYAP_TOL].max()) if np.any(l1 > LYAP_TOL) else float("nan")
    v = REPRODUCED if frac >= 0.75 else NOT_REPRODUCED
    return (f"lambda_1 > {LYAP_TOL} at {100 * frac:.0f}% of {int(sel.sum())} loads in [0.05, 0.06]; "
            f"largest chaotic load {onset:.4f}", v,
            "reproduced if >= 75% of the loads are chaotic (periodic windows allowed)")


def _c_fig19(R):
    F = R["fig19"]
    from .settings import FIG19_LOADS

    per = [F[f]["period"] for f in FIG19_LOADS]
    l1 = [F[f]["lyap"][0] for f in FIG19_LOADS]
    txt = ", ".join(f"{f:g}: " + (f"P{p}" if p else "not periodic") + f" (lambda_1={l:.4f})"
                    for f, p, l in zip(FIG19_LOADS, per, l1))
    ok = per[:4] == [1, 2, 4, 8] and per[4] == 0 and l1[4] > LYAP_TOL
    return (txt, REPRODUCED if ok else NOT_REPRODUCED,
            "expected period 1, 2, 4, 8 and chaos (the paper shows the sections but does not state the periods)")


def _c_route(R):
    c = R["local"]["cascade"]
    names = {2: "1→2", 4: "2→4", 8: "4→8", 0: "chaos"}
    txt = ", ".join(f"{names[k]} at {c[k]:.4f}" for k in (2, 4, 8, 0) if k in c)
    txt = "largest load with period 2, 4, 8, and chaos below: " + txt
    ok = all(k in c for k in (2, 4, 8, 0)) and c[2] > c[4] > c[8] > c[0]
    extra = ""
    if ok:
        r = (c[2] - c[4]) / (c[4] - c[8])
        extra = f"; (f_1→2 - f_2→4)/(f_2→4 - f_4→8) = {r:.2f} (Feigenbaum 4.67)"
    return (txt + extra, REPRODUCED if ok else NOT_REPRODUCED, "periods of the local diagram, load decreasing")


def _c_consistent(R):
    L = R["lyapunov"]
    l1, per = L["lyap"][:, 0], L["period"]
    agree = np.mean((l1 > LYAP_TOL) == (per == 0))
    v = REPRODUCED if agree >= 0.95 else NOT_REPRODUCED
    return (f"chaos by lambda_1 and no period <= 32 in the section agree at {100 * agree:.1f}% of loads", v,
            "reproduced if >= 95% agree (disagreements sit at bifurcation points)")


def _c_sequence(R):
    d = R["global"]["down"]
    mot = [str(m) for m in d.motion]
    vals = d.values
    first = {}
    for m, v in zip(mot, vals):  # down branch: values decreasing
        first.setdefault(m, float(v))
    ok = all(k in first for k in ("no-impact", "single-sided", "double-sided")) and \
        first["no-impact"] > first["single-sided"] > first["double-sided"]
    txt = ", ".join(f"{k} first at {first[k]:.4f}" for k in ("no-impact", "single-sided", "double-sided") if k in first)
    return ("load decreasing from the no-impact orbit at 0.30: " + txt, REPRODUCED if ok else NOT_REPRODUCED,
            "order of the motion classes along the down sweep")


def _c_alternate(R):
    a = R["fig19"]["alternation"]
    ok = a["double_periods"] > 0 and a["single_periods"] > 0 and a["switches"] >= 10
    return (f"f_av=0.058, {a['periods']} periods: {a['single_periods']} periods with single-sided impacts only, "
            f"{a['double_periods']} with double-sided impacts, {a['switches']} switches between them",
            REPRODUCED if ok else NOT_REPRODUCED, "period-by-period classification of the crossings")


def _c_jump(R):
    J = R["jump"]
    if not J["jumps"]:
        return ("no jump found", NOT_REPRODUCED, "")
    j = J["jumps"][0]
    txt = (f"down sweep jumps at f_av = {j['f_av']:.4f} (u from {j['u_from']:.3f} to {j['u_to']:.3f}); "
           f"up and down branches differ over [{J['hyst'][0]:.4f}, {J['hyst'][1]:.4f}]")
    if J["fold"] is not None:
        txt += f"; fold of the near-grazing branch at {J['fold']:.4f}"
    return (txt, REPRODUCED, "jump = end of a coexisting branch (fold), see 'The jump phenomenon'")


def _c_jump_expl(R):
    J = R["jump"]
    fold = f"gearsym: fold at {J['fold']:.4f}" if J["fold"] is not None else "gearsym: no fold located"
    return (fold + "; the paper's text contains no explanation", NOT_CHECKABLE,
            "the explanation is announced in the abstract and Sec. 6 but never given")


def _c_sliding(R):
    c = R["checks"]
    ev = c["sliding"]
    ratio = c["sliding_ratio"]
    ok = ratio[1] < 1 < ratio[-1]
    cor = _correction(R, "(31)")
    v = CORRECTED if ok and cor is not None and cor.passed else (REPRODUCED if ok else NOT_REPRODUCED)
    return (f"eigenvalues of (30): delta=+{c['sliding_delta']}: {ev[1][0]:.0f}, {ev[1][1]:.0f}; "
            f"delta=-{c['sliding_delta']}: {ev[-1][0]:.0f}, {ev[-1][1]:.0f}; x2(5|delta|)/x20 = "
            f"{ratio[1]:.4f} / {ratio[-1]:.1f}", v,
            "approach for delta>0, escape for delta<0 (one eigenvalue is 0: 'saddle-like', not a saddle); "
            "(31) has the wrong initial condition (see Corrections)")


def _c_lambda(R):
    cor = _correction(R, "(26)-(27)")
    if cor is None:
        return ("correction record not available", NOT_CHECKABLE, "")
    return ("n^T (F^alpha - F^beta) = 0 identically on x1 = +-1 (symbolic)",
            CORRECTED if cor.passed else NOT_REPRODUCED, "lambda is undefined (0/0), not infinite; conclusion stands")


def _c_32law(R):
    t = R["checks"]["three_halves"]
    ok = abs(t["slope"] - 1.5) < 0.05 and abs(t["coef"] / t["coef_pred"] - 1) < 0.05
    return (f"velocity defect ~ d^{t['slope']:.3f}; coefficient {t['coef']:.4f} vs predicted {t['coef_pred']:.4f}",
            REPRODUCED if ok else NOT_REPRODUCED, "d from 1e-6 to 1e-3; the paper gives no derivation")


def _branch_dets(cont) -> np.ndarray:
    """det M = mu_1 mu_2 at every point of a continued branch."""
    return np.array([float(np.real(np.prod(b.multipliers))) for b in cont.branch])


def _c_det(R):
    from ..params import PAPER

    cont = R["floquet"]["cont"]
    n = np.array([b.period for b in cont.branch])
    dev = float(np.max(np.abs(_branch_dets(cont) / np.exp(-2 * PAPER.xi * n * PAPER.period) - 1)))
    ls = R["lyapunov"]["lyap"].sum(axis=1)
    sdev = float(np.max(np.abs(ls + 2 * PAPER.xi)))
    return (f"|det DP / exp(-2 xi n T) - 1| <= {dev:.1e} over the {len(cont.branch)} continued orbits; "
            f"|lambda_1 + lambda_2 + 2 xi| <= {sdev:.1e} over the {len(ls)} loads of the Lyapunov sweep",
            REPRODUCED if dev < 1e-8 and sdev < 1e-8 else NOT_REPRODUCED,
            "trace of every region's matrix is -2 xi and S = I")


def _c_dbl_load(R):
    """Sec. 4.2 presents single-sided (0.223) and double-sided (0.233) motion as set by the load."""
    s11, s13 = R["phase"]["fig11"], R["phase"]["fig13"]
    m11 = sorted({a["motion"] for a in s11["attractors"]})
    m13 = sorted({a["motion"] for a in s13["attractors"]})
    o11, o13 = s11["from_origin"], s13["from_origin"]
    selects = ("double-sided" not in m11 and "double-sided" in m13) or \
        (o11["motion"] == "single-sided" and o13["motion"] == "double-sided")
    txt = (f"attractors at 0.223: {', '.join(m11)}; at 0.233: {', '.join(m13)}; from (0,0): "
           f"{o11['motion']} at 0.223, {o13['motion']} at 0.233 (u in [{o13['u_min']:.3f}, {o13['u_max']:.3f}])")
    return (txt, REPRODUCED if selects else NOT_REPRODUCED,
            "the load does not select the motion here: the same attractors coexist at both loads, and the "
            "initial state decides which one is seen" if not selects else "the load selects the motion")


def _correction(R, eq):
    for c in R.get("corrections", ()):
        if c.equation == eq:
            return c
    return None


def _S(R):
    return R["settings"]


def _cmd_attractors(fav):
    def f(R):
        from .settings import BOX_U, BOX_V

        S = _S(R)
        return (f"gearsym attractors --f-av {fav} --grid {S.attractor_grid} --u-range {BOX_U[0]:g} {BOX_U[1]:g} "
                f"--v-range {BOX_V[0]:g} {BOX_V[1]:g} --transient {S.attractor_transient} ; "
                f"gearsym simulate --f-av {fav} --transient {S.attractor_transient} --periods 8")
    return f


def _cmd_lyap_sweep(R):
    from .settings import GLOBAL_RANGE

    S = _S(R)
    return (f"gearsym bifurcation --param f_av --from {GLOBAL_RANGE[0]:g} --to {GLOBAL_RANGE[1]:g} "
            f"--num {S.lyap_values} --transient {S.lyap_transient} --record {S.lyap_periods} --lyapunov")


def _cmd_lyap_persist(R):
    """The sweep, then each chaotic load above 0.06 again after the ten times longer transient."""
    S = _S(R)
    L = R.get("lyapunov", {})
    cmds = [_cmd_lyap_sweep(R)]
    for f, _ in L.get("persist", []):
        cmds.append(f"gearsym bifurcation --param f_av --from {f:g} --to {f:g} --num 1 "
                    f"--transient {L['long_transient']} --record {S.lyap_periods} --lyapunov")
    return " ; ".join(cmds)


def _cmd_local(R):
    from .settings import LOCAL_RANGE

    S = _S(R)
    return (f"gearsym bifurcation --param f_av --from {LOCAL_RANGE[1]:g} --to {LOCAL_RANGE[0]:g} "
            f"--num {S.local_values} --transient {S.local_transient} --record {S.local_record}")


def _cmd_global(direction, u0):
    def f(R):
        from .settings import GLOBAL_RANGE

        S = _S(R)
        return (f"gearsym bifurcation --param f_av --from {GLOBAL_RANGE[0]:g} --to {GLOBAL_RANGE[1]:g} "
                f"--num {S.global_values} --transient {S.global_transient} --record {S.global_record} "
                f"--sweep {direction} --u0 {u0:g}")
    return f


def _cmd_fold(R):
    """The continuation of the no-impact branch that locates the fold (started on its first orbit)."""
    from .settings import GLOBAL_RANGE

    runs = R.get("branches", {}).get("no-impact", [])
    if not runs or not runs[0].branch:
        return "gearsym reproduce"
    x = runs[0].branch[0].fixed_point
    return (f"gearsym continue --param f_av --from {GLOBAL_RANGE[1]:g} --to {GLOBAL_RANGE[0]:g} "
            f"--guess {x[0]:.6f} {x[1]:.6f}")


def _cmd_jump(R):
    return _cmd_global("up", 0.0)(R) + " ; " + _cmd_global("down", 1.5)(R) + " ; " + _cmd_fold(R)


def _cmd_double_orbit(R):
    d = R["mappings"]["double"]
    if d is None:
        return "gearsym orbit --f-av 0.233"
    o = d["orbit"]
    return f"gearsym orbit --f-av {o.params.f_av:g} --guess {o.fixed_point[0]:.6f} {o.fixed_point[1]:.6f}"


def _cmd_fig19(R):
    from .settings import FIG19_LOADS

    S = _S(R)
    return " ; ".join(f"gearsym simulate --f-av {f:g} --transient {S.fig19_transient} --periods {S.fig19_points} "
                      f"--json ; gearsym lyapunov --f-av {f:g} --transient {S.fig19_transient + S.fig19_points} "
                      f"--periods {S.fig19_lyap}" for f in FIG19_LOADS)


def _cmd_grazing(R):
    return f"gearsym grazing --periods {_S(R).graze_periods} --json"


def _cmd_floquet(R, json: bool = False):
    from .settings import FLOQUET_RANGE, FLOQUET_STEP

    return (f"gearsym continue --param f_av --from {FLOQUET_RANGE[1]:g} --to {FLOQUET_RANGE[0]:g} "
            f"--step {FLOQUET_STEP:g}" + (" --json" if json else ""))


def _cmd_reproduce(R):
    """The run itself (its REPORT.md row is the number), with the run's settings flag."""
    return "gearsym reproduce" + (" --quick" if _S(R).name == "quick" else "")


def _cmd_alternate(R):
    a = R["fig19"]["alternation"]
    S = _S(R)
    return f"gearsym simulate --f-av 0.058 --transient {S.fig19_transient} --periods {a['periods']}"


CLAIMS: tuple[Claim, ...] = (
    Claim("C01", "Sec. 3.2", "the local map near a grazing point has a 3/2-type singularity",
          _cmd_reproduce, _c_32law),
    Claim("C02", "Sec. 3.3, (26)-(27)", "on x1 = +-1, lambda -> infinity: no Filippov sliding for delta = 0",
          "gearsym derive", _c_lambda),
    Claim("C03", "Sec. 3.3, (30)-(31), Fig. 5", "sliding solution (31); (+-1, 0) attract for delta->0+, repel for delta->0-: saddle-like",
          _cmd_reproduce, _c_sliding),
    Claim("C04", "Sec. 3.3, (32)", "grazing condition x2 = 0, x2' != 0 on x1 = +-1",
          _cmd_grazing, _c_eq32),
    Claim("C05", "Sec. 3.3, Fig. 7", "f_av=0.075, phi=4.47, x0=(1,0.3) grazes (1,0)",
          _cmd_grazing, _c_fig7a),
    Claim("C06", "Sec. 3.3, Fig. 7", "f_av=0.596, phi=4.21, x0=(1,0.4) grazes (1,0)",
          _cmd_grazing, _c_fig7b),
    Claim("C07", "Sec. 3.3, Fig. 8", "f_av=0.075, phi=4.47, x0=(1,0.3) grazes (-1,0)",
          _cmd_grazing, _c_fig8a),
    Claim("C08", "Sec. 3.3, Fig. 8", "f_av=0.596, phi=4.21, x0=(1,-0.3) grazes (1,0)",
          _cmd_grazing, _c_fig8b),
    Claim("C09", "Sec. 4.1, Fig. 10", "f_av=0.25: no-impact (meshing) motion, u >= 1 always",
          _cmd_attractors(0.25), _c_phase("fig10")),
    Claim("C10", "Sec. 4.2.1, Fig. 11", "f_av=0.223: single-sided impact periodic motion",
          _cmd_attractors(0.223), _c_phase("fig11")),
    Claim("C11", "Sec. 4.2.2, Fig. 13", "f_av=0.233: double-sided impact periodic motion (min u < -1)",
          _cmd_attractors(0.233), _c_phase("fig13")),
    Claim("C12", "Sec. 4.2.1-4.2.2", "raising the load from 0.223 to 0.233 changes single-sided into double-sided motion",
          lambda R: _cmd_attractors(0.223)(R) + " ; " + _cmd_attractors(0.233)(R), _c_dbl_load),
    Claim("C13", "Sec. 4.2, (37)-(38)", "S_21 = S_12 = I (and S_23 = S_32 = I)",
          _cmd_reproduce, _c_eq37),
    Claim("C14", "Sec. 4.2.1, (39), Fig. 12", "single-sided periodic mapping P_T = P5·P1",
          "gearsym orbit --f-av 0.223", _c_eq39),
    Claim("C15", "Sec. 4.2.2, (40)-(41), Fig. 14", "double-sided periodic mapping P_T = P4·P3·P2·P1",
          _cmd_double_orbit, _c_eq41),
    Claim("C16", "Sec. 5, (42)", "DP = DP4·DP3·DP2·DP1 (chain rule over the basic mappings)",
          _cmd_reproduce, _c_eq42),
    Claim("C17", "Sec. 5, (43)", "multipliers from Tr and Det of DP; Det fixed by the damping",
          lambda R: _cmd_floquet(R, json=True) + " ; " + _cmd_lyap_sweep(R) + " --json", _c_det),
    Claim("C18", "Sec. 5, Fig. 15", "the period-1 orbit is stable for f_av >= 0.079",
          lambda R: _cmd_floquet(R, json=True), _c_stable079),
    Claim("C19", "Sec. 5, Fig. 15", "period doubling near f_av = 0.0785, the other multiplier inside the unit circle",
          _cmd_floquet, _c_pd),
    Claim("C20", "Sec. 5, Fig. 16", "largest Lyapunov exponent negative for f_av >= 0.06",
          _cmd_lyap_persist, _c_mle_neg),
    Claim("C21", "Sec. 5, Fig. 16", "largest Lyapunov exponent positive for f_av <= 0.06 (chaos)",
          _cmd_lyap_sweep, _c_mle_pos),
    Claim("C22", "Sec. 5, Figs. 16-18", "Lyapunov exponents consistent with the bifurcation diagram and sections",
          _cmd_lyap_sweep, _c_consistent),
    Claim("C23", "Sec. 5, Fig. 19", "transition at f_av = 0.08, 0.078, 0.064, 0.0624, 0.058",
          _cmd_fig19, _c_fig19),
    Claim("C24", "Sec. 6", "period-doubling route to chaos as the load decreases",
          _cmd_local, _c_route),
    Claim("C25", "Sec. 6", "load decreasing: full meshing -> single-sided -> double-sided impacts",
          _cmd_global("down", 1.5), _c_sequence),
    Claim("C26", "Sec. 6", "single- and double-sided impacts occur alternately",
          _cmd_alternate, _c_alternate),
    Claim("C27", "Abstract, Sec. 6, Fig. 17", "a jump phenomenon in the bifurcation diagram (explained)",
          _cmd_jump, _c_jump),
    Claim("C28", "Abstract, Sec. 6", "'a reasonable explanation is given for the jump phenomenon'",
          _cmd_fold, _c_jump_expl),
)


def evaluate_all(R: dict) -> list[dict]:
    """Evaluate every claim on the run's results: list of dicts (id, place, text, computed, verdict, reason, command)."""
    if "corrections" not in R:
        try:
            from ..symbolic.corrections import corrections

            R["corrections"] = corrections()
        except ImportError:  # pragma: no cover
            R["corrections"] = ()
    R["jump"] = jump_summary(R)
    rows = []
    for c in CLAIMS:
        computed, verdict, reason = c.evaluate(R)
        assert verdict in VERDICTS
        rows.append({"id": c.id, "place": c.place, "text": c.text, "computed": computed,
                     "verdict": verdict, "reason": reason, "command": c.command_for(R)})
    return rows


def jump_summary(R: dict) -> dict:
    """Jumps of the up/down sweeps between periodic states, the hysteresis interval, the fold."""
    from .settings import find_jumps

    G = R["global"]
    jumps = find_jumps(G["down"]) + find_jumps(G["up"])
    up, dn = G["up"], G["down"]
    mu = {round(float(v), 10): float(np.mean(up.points[i, :, 0])) for i, v in enumerate(up.values)}
    pu = {round(float(v), 10): int(up.period[i]) for i, v in enumerate(up.values)}
    diff = [float(v) for i, v in enumerate(dn.values)
            if dn.period[i] > 0 and pu.get(round(float(v), 10), 0) > 0 and abs(np.mean(dn.points[i, :, 0]) - mu.get(round(float(v), 10), np.nan)) > 0.05]
    hyst = (min(diff), max(diff)) if diff else (float("nan"), float("nan"))
    fold = None
    for r in R.get("branches", {}).get("no-impact", []):
        f = [e.value for e in r.events if e.type == "fold" and e.period == 1]
        if f:
            fold = float(f[0])
    return {"jumps": jumps, "hyst": hyst, "fold": fold}


def _cell(x) -> str:
    return str(x).replace("|", "\\|").replace("\n", " ")


def render_report(R: dict, rows: list[dict], files: list[str], timing: dict, total: float) -> str:
    """REPORT.md text: claims table, verdict counts, corrections, jump explanation, timing."""
    from ..params import PAPER
    from .settings import PHASE_CASES

    S = R["settings"]
    L = []
    w = L.append
    w("# Reproduction of He et al., *Nonsmooth vibration characteristic of gear pair system with periodic stiffness and backlash*")
    w("")
    w("Generated by `gearsym reproduce" + (" --quick" if S.name == "quick" else "") + "`; do not edit by hand.  "
      "Every number below is formatted from a computed result.")
    w("")
    w(f"Parameters (paper, Sec. 3.3/4): xi = {PAPER.xi:g}, k1 = {PAPER.k1:g}, omega = {PAPER.omega:g}, "
      f"f_e = {PAPER.f_e:g}, phi = {PAPER.phi:g} unless stated.  Settings: `{S.name}`.")
    w("")
    counts = {v: sum(r["verdict"] == v for r in rows) for v in VERDICTS}
    w("## Verdicts")
    w("")
    w("| verdict | claims |")
    w("|---|---|")
    for v in VERDICTS:
        w(f"| {v} | {counts[v]} |")
    w(f"| total | {len(rows)} |")
    w("")
    w("## Claims")
    w("")
    w("| id | place | claim | gearsym computed | command | verdict | reason |")
    w("|---|---|---|---|---|---|---|")
    for r in rows:
        w(f"| {r['id']} | {_cell(r['place'])} | {_cell(r['text'])} | {_cell(r['computed'])} | "
          f"`{_cell(r['command'])}` | **{r['verdict']}** | {_cell(r['reason'])} |")
    w("")
    w("## Coexisting attractors at the loads of Figs. 10, 11, 13")
    w("")
    w("| figure | f_av | paper | attractor | period | mapping | u range | basin | lambda_1 |")
    w("|---|---|---|---|---|---|---|---|---|")
    for key, num, fav, claim in PHASE_CASES:
        A = R["phase"][key]
        for a in A["attractors"]:
            w(f"| {num} | {fav:g} | {claim} | {a['motion']} | {a['period'] or 'none'} | {_cell(a['mapping'])} | "
              f"[{a['u_min']:.3f}, {a['u_max']:.3f}] | {100 * a['basin_fraction']:.1f}% | {a['max_lyapunov']:.4f} |")
    w("")
    from .settings import BOX_U, BOX_V, PHASE_CASES

    rest = {R["phase"][key]["params"].f_av: R["phase"][key]["from_origin"]["motion"] for key, *_ in PHASE_CASES}
    same = len(set(rest.values())) == 1
    rest_txt = (f"every one of these loads reaches the {next(iter(rest.values()))} orbit" if same else
                "; ".join(f"f_av = {f:g} reaches the {m} orbit" for f, m in rest.items()))
    w(f"Basins from a {S.attractor_grid}×{S.attractor_grid} grid of initial states at t = 0 in "
      f"u ∈ [{BOX_U[0]:g}, {BOX_U[1]:g}], u' ∈ [{BOX_V[0]:g}, {BOX_V[1]:g}].  From rest, (0, 0), {rest_txt}.")
    w("")
    J = R["jump"]
    w("## The jump phenomenon")
    w("")
    br = R.get("branches", {})
    ev_txt = []
    for name, res in br.items():
        for r in res:
            for e in r.events:
                if e.period == 1:
                    ev_txt.append(f"{e.type} at f_av = {e.value:.4f} ({name} branch)")
    jt = "; ".join(f"{j['branch']} sweep at f_av = {j['f_av']:.4f} (mean u {j['u_from']:.3f} → {j['u_to']:.3f})"
                   for j in J["jumps"]) or "none"
    w(f"Jumps between periodic states in Fig. 17: {jt}.  The branches of the load-up and load-down "
      f"sweeps differ over f_av ∈ [{J['hyst'][0]:.4f}, {J['hyst'][1]:.4f}]: there, several attractors "
      "coexist (table above, and the basin figure), and which one the system is on depends on its history.")
    w("")
    w("Continuation of the period-1 branches (extra figure `extra_branches`) locates: " + "; ".join(ev_txt) + ".")
    w("")
    if J["fold"] is not None:
        fold = J["fold"]
        alive = []  # branches stable at the fold load: where the state can go
        for name, res in br.items():
            pts = [b for r in res for b in r.branch if b.period == 1]
            if not pts:
                continue
            near = min(pts, key=lambda b: abs(b.value - fold))
            if abs(near.value - fold) < 0.01 and near.stable and name != "no-impact":
                alive.append((name, float(near.fixed_point[0])))
        land = ""
        if J["jumps"] and alive:
            u_to = J["jumps"][0]["u_to"]
            name, u = min(alive, key=lambda a: abs(a[1] - u_to))
            land = f"; the down sweep lands on the {name} orbit (fixed point u = {u:.3f})"
        others = ", ".join(f"{n} (u = {u:.3f})" for n, u in alive) or "none found"
        w(f"Explanation: decreasing the load from the no-impact orbit, the orbit grazes u = 1, becomes a small "
          f"single-sided impact orbit, and this branch ends in a fold (saddle-node) at f_av = {fold:.4f}, "
          "where it meets its unstable twin.  Below the fold the state must leave for another attractor: the "
          f"continued period-1 branches stable at that load are {others}{land}.  That is the jump.  "
          "Increasing the load again, the system stays on the orbit it jumped to (hysteresis).  The paper "
          "announces 'a reasonable explanation' but its text gives none, so that explanation is not checkable.")
        w("")
    w("## Corrections to the paper's equations")
    w("")
    w("From `gearsym.symbolic.corrections` (each checked by a SymPy computation).")
    w("")
    w("| equation | title | paper | derived | explanation | check passed |")
    w("|---|---|---|---|---|---|")
    for c in R.get("corrections", ()):
        passed = {True: "yes", False: "NO", None: "not checked"}[c.passed]
        w(f"| {_cell(c.equation)} | {_cell(c.title)} | `{_cell(c.paper)}` | `{_cell(c.derived)}` | "
          f"{_cell(c.explanation)} | {passed} |")
    w("")
    g = R["grazing"]
    w(f"Numerically (claims C06, C08): from x0 = (1, 0.4), phi = 4.21, f_av = 0.596 stays in "
      f"{g['B']['motion']} motion with its nearest extremum at u = {g['B']['near'][1]['u']:.4f}, while f_av = 0.0596 "
      f"grazes (1, 0) to |u - 1| = {g['B*']['near'][1]['distance']:.4f}.")
    w("")
    w("## Figures")
    w("")
    for f in files:
        w(f"- `{f}`")
    w("")
    from .pinning import report_lines, versions

    w("## Reproducibility")
    w("")
    for line in report_lines():
        w(line)
    w("")
    w("## Timing (the only section that differs between runs)")
    w("")
    w("<!-- timing: begin -->")
    for k, v in timing.items():
        w(f"- {k}: {v:.1f} s")
    w(f"- total: {total:.1f} s")
    if R.get("workers", 1) > 1:
        w(f"- processes: {R['workers']} (the sections response, bearing computed in the second, "
          "the same bits as serial)")
    w("- versions: " + ", ".join(f"{k} {v}" for k, v in versions().items()))
    ch = R.get("figure_changes")
    if ch is not None:
        names = ", ".join(ch["changed"]) if ch["changed"] else "none"
        w(f"- figure files that differ from the ones this run replaced: {len(ch['changed'])} of "
          f"{ch['written']} ({names})" + (f"; new: {', '.join(ch['new'])}" if ch["new"] else ""))
    w("<!-- timing: end -->")
    w("")
    return "\n".join(L)
