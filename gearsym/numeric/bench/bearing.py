"""The bearing-clearance model's rows (n = 3, 27 regions): the model of the bench and of
``gearsym reproduce``'s section beyond the paper (:func:`bearing_model`), its orbit, diagram and
Lyapunov rows (:func:`bearing_rows`).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ...errors import InputError
from .timing import Workload, measure, say


#: The n-D model of the bench and of ``gearsym reproduce``'s section beyond the paper: the
#: pinion-gear pair with radial bearing clearances (3 coordinates, 3 clearances, 27 regions).
BEARING_MODEL_FILE = Path(__file__).resolve().parents[2] / "examples" / "bearing_clearance.toml"


#: Used while the shipped example is absent (set to None once it ships).
BEARING_MODEL_FALLBACK: Path | None = None


#: f_av range of the bearing model's bench diagram.
BEARING_FAV = (0.05, 0.25)


def bearing_model():
    """The bearing-clearance model (:data:`BEARING_MODEL_FILE`, else the fallback), or None.

    Read through the model store (as the CLI's ``--config`` is): a fresh process, and each
    process-pool worker it is sent to, restores it with no SymPy.

    >>> m = bearing_model()
    >>> m is None or m.structure.n == 3
    True
    """
    import tomllib

    from ...store import model_from_table

    for path in (BEARING_MODEL_FILE, BEARING_MODEL_FALLBACK):
        if path is not None and Path(path).is_file():
            return model_from_table(tomllib.loads(Path(path).read_text())["model"], where=Path(path).name)
    return None


def liouville_rate(model) -> float | None:
    """tr A when it is one constant over every region of the compiled tables (the sum of all 2n
    Lyapunov exponents then equals it on every trajectory), else None.

    >>> from gearsym import GearParams
    >>> liouville_rate(GearParams())
    -0.048
    """
    from ...codegen import compiled
    from ...model.convert import as_model

    m = as_model(model)
    A, _ = compiled(m).tables(m)
    tr = np.trace(A[:, 0], axis1=-2, axis2=-1)
    return float(tr[0]) if np.ptp(tr) <= 1e-14 * max(1.0, abs(tr[0])) else None


def _warm_model(model, seconds: float = 0.3) -> float:
    """Worker task: compile a model's tables and kernel in this process, then wait a little (so
    every pool worker receives one)."""
    from ..engine.flow import run_batch

    run_batch(model, np.zeros(2 * model.structure.n), n_transient=0, n_record=1)
    time.sleep(seconds)
    return seconds


def _match_multipliers(a: np.ndarray, b: np.ndarray) -> float:
    """max |a_i - b_pi(i)| over the best pairing (greedy by distance; exact for well-separated sets)."""
    a, b = list(np.asarray(a, complex)), list(np.asarray(b, complex))
    worst = 0.0
    while a:
        d = np.abs(np.subtract.outer(np.array(a), np.array(b)))
        i, j = np.unravel_index(np.argmin(d), d.shape)
        worst = max(worst, float(d[i, j]))
        a.pop(i)
        b.pop(j)
    return worst


def bearing_rows(quick: bool = False, *, progress: bool = False, workers: int = 2,
                 notes: list | None = None) -> list[Workload]:
    """The bench rows of the bearing-clearance model (n = 3, 27 regions).

    * ``bearing-bifurcation-N``: an N-point f_av diagram (1000 points, 300 + 100 periods) on
      ``workers`` processes (target <= 15 s) and its speed-up over the SciPy baseline on the same
      model, estimated from a sample of trajectory-periods (target >= 300x);
    * ``bearing-kernel-per-period``: the n-D kernel's cost per trajectory-period on 80 values of
      the diagram (100 + 50 periods, one process) and its per-phase split from the counters
      (:mod:`gearsym.numeric.bench.phases`);
    * ``bearing-lyapunov-1e4``: all 6 Lyapunov exponents over 10^4 periods (target <= 2 s), the
      sum's error against the constant Liouville rate tr A (target 1e-9);
    * ``bearing-accuracy``: Poincaré points vs the mpmath reference (target 1e-11), when
      :func:`gearsym.numeric.reference.precise.precise_poincare` takes 2n states (else a note);
    * ``bearing-multipliers``: the 6 Floquet multipliers vs a finite-difference monodromy of the
      SciPy baseline (target 1e-6), when ``baseline.baseline_monodromy`` exists (else a note);
    * ``bearing-ns-curve``: the Neimark-Sacker curve in (omega, f_av) (:func:`ns_curve_row`,
      target <= 120 s, | |mu_pair| - 1 | <= 1e-8).

    Returns [] (and a note) when the model file is absent.
    """
    from ..reference.baseline import baseline_poincare
    from ..sweeps.executors import process_executor
    from ..engine.flow import run_batch
    from ..maps.lyapunov import exponents_from_sums
    from ..engine.propagator import steps_per_period
    from ..sweeps.sweep import bifurcation_sweep

    notes = notes if notes is not None else []
    model = bearing_model()
    if model is None:
        notes.append(f"bearing model: {BEARING_MODEL_FILE} not found; its rows were skipped")
        return []
    d = 2 * model.structure.n
    x_rest = np.zeros(d)
    n_tr, n_rec = (300, 100) if not quick else (100, 50)
    nb = 1000 if not quick else 100
    nl = 10_000 if not quick else 1_000
    M = steps_per_period(model)
    W: list[Workload] = []
    vals = np.linspace(*BEARING_FAV, nb)
    say(progress, f"bearing: warm-up ({model.structure.name}, {M} sub-steps per period)")
    bifurcation_sweep(model, "f_av", vals[:2], transient=1, record=1, lyapunov=True)

    # ---- the SciPy baseline on a sample of the same work (per trajectory-period)
    b_per_period = None
    sample = [model.with_(f_av=float(f)) for f in (vals[nb // 4], vals[3 * nb // 4])]
    n_sample = 20 if not quick else 5
    starts = run_batch(sample, x_rest, n_transient=n_tr, n_record=1).poincare[:, -1]
    try:
        t0 = time.perf_counter()
        b_pts = [baseline_poincare(p, tuple(x), 0, n_sample + 1) for p, x in zip(sample, starts)]
        b_dt = time.perf_counter() - t0
    except InputError as exc:
        notes.append(f"bearing baseline skipped: the SciPy baseline does not take this model ({exc})")
    else:
        b_per_period = b_dt / (len(sample) * n_sample)
        eng = run_batch(sample, starts, n_transient=0, n_record=n_sample).poincare
        agree = float(max(np.max(np.abs(eng[i, :3] - b_pts[i][1:4])) for i in range(len(sample))))
        W.append(Workload("bearing-baseline-sample", b_dt, float("nan"), 0.0, b_dt, 1.0, agree,
                          "max |engine - scipy| over the first 3 periods of the sample",
                          size=f"{len(sample)} x {n_sample} periods after {n_tr}, f_av "
                               f"{[round(p.f_av, 4) for p in sample]}",
                          notes=f"{b_per_period * 1e3:.1f} ms per trajectory-period (reference timing)"))

    # ---- the diagram on `workers` processes
    say(progress, f"bearing-bifurcation-{nb}: {workers} worker processes")
    with process_executor(workers) as ex:
        list(ex.map(_warm_model, [model] * workers))
        s, dt, peak, rss = measure(lambda: bifurcation_sweep(model, "f_av", vals, transient=n_tr,
                                                              record=n_rec, executor=ex))
    bs = None if b_per_period is None else b_per_period * nb * (n_tr + n_rec)
    sp = None if bs is None else bs / dt
    tgt = 15.0 if not quick else None
    W.append(Workload(f"bearing-bifurcation-{nb}", dt, peak, rss, bs, sp, None, "",
                      tgt, 300.0, None,
                      met=(dt <= 15.0 and (sp is None or sp >= 300.0)) if not quick else None,
                      size=f"{nb} values of f_av in [{BEARING_FAV[0]}, {BEARING_FAV[1]}], "
                           f"{n_tr}+{n_rec} periods, {workers} workers, {model.structure.name}",
                      substeps=nb * (n_tr + n_rec) * M, workers=workers,
                      notes=("speed-up vs the SciPy baseline estimated from its sample"
                             if sp is not None else "no SciPy baseline for this model: speed-up not measured")
                            + f"; periods detected: {s.summary()['periods_detected']}"))

    # ---- the n-D kernel per period, split by phase from its counters (a sample of the diagram)
    from .phases import bearing_kernel_row

    nk = 80 if not quick else 16
    W.append(bearing_kernel_row(model, vals[:: max(1, nb // nk)][:nk], 100 if not quick else 20,
                                50 if not quick else 10, M, progress=progress))

    # ---- the Lyapunov spectrum
    say(progress, f"bearing-lyapunov: {d} exponents, {nl} periods")
    rate = liouville_rate(model)
    x_l = starts[0]
    cpu0 = time.process_time()
    res, dt, peak, rss = measure(lambda: run_batch(sample[0], x_l, n_transient=0, n_record=nl,
                                                    tangent=True, qr=True))
    cpu_l = time.process_time() - cpu0
    ex_ = exponents_from_sums(res.lyap_sums, nl, res.period)[0]
    err = None if rate is None else abs(float(ex_.sum()) - rate)
    W.append(Workload("bearing-lyapunov-1e4" if nl == 10_000 else f"bearing-lyapunov-{nl}", dt,
                      peak, rss, None if b_per_period is None else b_per_period * nl,
                      None if b_per_period is None else b_per_period * nl / dt, err,
                      "|sum of the 6 exponents - tr A|", 2.0 if not quick else None, None, 1e-9,
                      met=(dt <= 2.0 and err is not None and err <= 1e-9) if not quick else
                      (err is not None and err <= 1e-9),
                      size=f"f_av={sample[0].f_av:.4g}, {nl} periods, QR every period",
                      substeps=nl * M,
                      notes=f"{cpu_l:.2f} s CPU; exponents " + ", ".join(f"{v:+.5f}" for v in ex_)
                            + ("" if rate is not None else "; tr A not constant: no invariant check")))

    # ---- accuracy against mpmath (when the reference takes 2n states)
    say(progress, "bearing-accuracy: Poincaré points vs mpmath")
    from .peers import precise_points

    n_acc = 2
    try:
        t0 = time.perf_counter()
        ref = np.array([precise_points(p, x, n_acc, 40) for p, x in zip(sample, starts)])
        t_ref = time.perf_counter() - t0
    except InputError as exc:
        notes.append(f"bearing-accuracy skipped: the mpmath reference does not take this model ({exc})")
    else:
        eng = run_batch(sample, starts, n_transient=0, n_record=n_acc).poincare
        worst = float(np.max(np.abs(eng - ref)))
        W.append(Workload("bearing-accuracy", 0.0, 0.0, 0.0, None, None, worst,
                          "max |engine - mpmath(40 digits)|", None, None, 1e-11, met=worst <= 1e-11,
                          size=f"{len(sample)} states x {n_acc} periods",
                          notes=f"mpmath reference took {t_ref:.2f} s"))

    # ---- multipliers against a finite-difference monodromy of the SciPy baseline
    say(progress, "bearing-multipliers: vs finite-difference monodromy of the SciPy baseline")
    from ..reference import baseline as _bl

    bm = getattr(_bl, "baseline_monodromy", None)
    if bm is None:
        notes.append("bearing-multipliers skipped: gearsym.numeric.reference.baseline has no baseline_monodromy yet")
    else:
        p, x = sample[0], starts[0]
        where = "the state after the transient"
        try:
            from ..maps.orbits import find_periodic_orbit

            orb = find_periodic_orbit(p, 1, guess=x)
            if orb.converged:
                x, where = np.asarray(orb.fixed_point, float), "the period-1 fixed point"
        except InputError:
            pass
        mono = run_batch(p, x, n_transient=0, n_record=1, tangent=True).tangent[0]
        mu = np.linalg.eigvals(mono)
        try:
            fd = bm(p, tuple(float(v) for v in x))
        except InputError as exc:
            notes.append(f"bearing-multipliers skipped: baseline_monodromy refused the model ({exc})")
        else:
            fd = np.asarray(getattr(fd, "monodromy", fd), dtype=float)
            diff = _match_multipliers(mu, np.linalg.eigvals(fd))
            W.append(Workload("bearing-multipliers", 0.0, 0.0, 0.0, None, None, diff,
                              "max |multiplier - FD-monodromy multiplier of the SciPy baseline|",
                              None, None, 1e-6, met=diff <= 1e-6,
                              size=f"{d} multipliers of one period from {where}, f_av={p.f_av:.4g}",
                              notes="|mu| = " + ", ".join(f"{abs(m):.4g}" for m in mu)))
    W.append(ns_curve_row(model, quick, progress=progress))
    return W


#: The bearing model's Neimark-Sacker curve row: started from the NS of its period-1 branch in
#: f_av at omega = NS_START (near f_av = 0.0983, searched in [0.097, 0.1] from the branch's state
#: there, NS_GUESS) and followed in omega from there to both ends of NS_OMEGA (full: issue 22's
#: omega range [0.5, 0.8] of the paper's curve row; quick: 0.02 upwards) with NS_STEP.
NS_START = 0.61
NS_OMEGA = {False: (0.5, 0.8), True: (0.61, 0.63)}
NS_STEP = {False: 0.0025, True: 0.01}
NS_FAV = (0.1, 0.097)
NS_GUESS = (1.72, -0.16, 0.43, 0.05, -0.01, 0.03)
#: Issue 22: "the bearing NS/PD curve <= 120 s"; the check's tolerance.
NS_TARGET_SECONDS = 120.0
NS_TARGET_CHECK = 1e-8


def _pair_distance(mu) -> float:
    """| |mu| - 1 | of the complex pair of multipliers nearest the unit circle (inf if none)."""
    mu = np.asarray(mu, complex)
    pair = mu[np.abs(mu.imag) > 1e-12]
    return float(np.min(np.abs(np.abs(pair) - 1.0))) if len(pair) else float("inf")


def ns_curve_row(model, quick: bool = False, *, progress: bool = False) -> Workload:
    """``bearing-ns-curve``: :func:`gearsym.numeric.maps.curves.continue_curve` of kind "ns" from
    NS_START to each end of NS_OMEGA (one process, timed without tracemalloc: the corrector is
    Python-heavy); check the max over the points of | |mu_pair| - 1 | from each point's
    multipliers (the complex pair nearest the unit circle).  Met when every piece ends where the
    curve does -- at the end of its range (ok) or where the NS curve itself turns back in omega
    (turned-back; the omega range it covers is in the notes) -- with the check <= 1e-8, and
    (full run) in <= 120 s.  A piece that is lost or runs out of points is not met."""
    from ..maps.curves import continue_curve

    lo, hi = NS_OMEGA[bool(quick)]
    step = NS_STEP[bool(quick)]
    ends = [e for e in (lo, hi) if e != NS_START]
    say(progress, f"bearing-ns-curve: omega {NS_START} to " + " and to ".join(f"{e}" for e in ends) + f", step {step:g}")

    def run():
        return [continue_curve(model, "ns", "omega", NS_START, e, "f_av", NS_FAV, step=step, guess=NS_GUESS,
                               max_points=400) for e in ends]

    pieces, dt, peak, rss = measure(run, trace=False)
    points = [p for c in pieces for p in c.points]
    crit = max((_pair_distance(p.multipliers) for p in points), default=float("inf"))
    ok = all(c.status in ("ok", "turned-back") for c in pieces) and crit <= NS_TARGET_CHECK
    om = [p.params["omega"] for p in points]
    fav = [p.params["f_av"] for p in points]
    ends_text = "; ".join(f"to {e:g}: {len(c.points)} points, status {c.status}"
                          + (f" ({c.message})" if c.status != "ok" else "") for e, c in zip(ends, pieces))
    codim = sorted({d["type"] for c in pieces for d in c.codim2})
    return Workload("bearing-ns-curve", dt, peak, rss, None, None, crit,
                    "max over the points of abs(|mu_pair| - 1)",
                    None if quick else NS_TARGET_SECONDS, None, NS_TARGET_CHECK,
                    met=ok if quick else (ok and dt <= NS_TARGET_SECONDS),
                    size=f"omega from {NS_START} to [{lo}, {hi}] from the NS at f_av in [{NS_FAV[1]}, {NS_FAV[0]}], "
                         f"step {step:g}, 1 process",
                    notes=f"{len(points)} points; {ends_text}"
                          + (f"; omega covered [{min(om):.5f}, {max(om):.5f}], f_av in [{min(fav):.5f}, {max(fav):.5f}]"
                             if om else "")
                          + (f"; codimension-two points: {', '.join(codim)}" if codim else ""))

