"""The library peers' rows (diffrax, with and without events) on the paper model's work, and the
mpmath reference points their errors are measured against.
"""

from __future__ import annotations

import time

import numpy as np
from .timing import Workload, say


def precise_points(params, x, n_periods: int, dps: int = 40) -> np.ndarray:
    """P^1(x) .. P^n(x) of :func:`gearsym.numeric.reference.precise.precise_poincare` from the
    double state ``x``, at ``dps`` digits, as an (n, d) float array."""
    from ..reference.precise import precise_poincare

    pts = precise_poincare(params, [float(v) for v in x], n_periods, dps=dps)[1:]
    return np.array([[float(c) for c in pt] for pt in pts])


def reference_points(loads, n_transient: int, n_periods: int, dps: int = 40):
    """Start points after ``n_transient`` periods from (0, 0) and the mpmath reference after them.

    Returns ``(starts (B, 2), ref (B, n_periods, 2), seconds of the reference)`` with
    ``ref[b, k] = P^{k+1}(starts[b])`` from :func:`gearsym.numeric.reference.precise.precise_poincare`.
    """
    from ..engine.flow import run_batch

    starts = run_batch(list(loads), (0.0, 0.0), n_transient=n_transient, n_record=1).poincare[:, -1]
    t0 = time.perf_counter()
    ref = np.array([precise_points(p, x, n_periods, dps) for p, x in zip(loads, starts)])
    return starts, ref, time.perf_counter() - t0


#: The peer's tolerances in the bench rows (those of the SciPy baseline).
PEER_RTOL, PEER_ATOL = 1e-10, 1e-12


PEER_VARIANTS = (("peer-diffrax", False), ("peer-diffrax-events", True))


def peer_rows(base, vals, n_tr, n_rec, loads, starts, ref, gearsym_seconds, gearsym_err,
              progress, quick, notes) -> list[Workload]:
    """Rows ``peer-diffrax-N`` and ``peer-diffrax-events-N``: the diagram with diffrax.

    ``seconds`` is the run of the ``N``-value diagram (``n_tr`` + ``n_rec`` periods, every value
    of the batch sharded over the cores), ``compile_seconds`` its compilation, ``max_abs_diff``
    the largest difference of the peer's Poincaré points on the periodic attractors ``starts``
    from the mpmath reference ``ref`` (the engine's own is ``gearsym_err``), and ``speedup`` the
    peer's seconds over gearsym's ``gearsym_seconds`` for the same diagram.  Without diffrax the
    rows say "not installed".
    """
    from ..reference.peers import diffrax_poincare, peer_versions

    n = len(vals)
    out = []
    versions = peer_versions()
    for name, ev in PEER_VARIANTS:
        row = f"{name}-{n}"
        size = f"{n} values of f_av, {n_tr}+{n_rec} periods, Dopri8 + PID rtol {PEER_RTOL:g}"
        if versions is None:
            out.append(Workload(row, float("nan"), float("nan"), size=size, check="not installed",
                                notes="not installed: pip install 'gearsym[peers]' (jax, diffrax)"))
            continue
        say(progress, f"{row}: diffrax {versions['diffrax']} on jax {versions['jax']}")
        plist = [base.with_(f_av=float(v)) for v in vals]
        try:
            run = diffrax_poincare(plist, (0.0, 0.0), n_tr, n_rec, rtol=PEER_RTOL, atol=PEER_ATOL,
                                   events=ev)
            acc = diffrax_poincare(list(loads), starts, 0, ref.shape[1], rtol=PEER_RTOL,
                                   atol=PEER_ATOL, events=ev)
        except Exception as exc:  # report, do not lose the other numbers
            notes.append(f"{row} failed: {type(exc).__name__}: {exc}")
            continue
        err = float(np.max(np.abs(acc.points - ref)))
        sp = run.seconds / gearsym_seconds
        ratio = err / gearsym_err if gearsym_err > 0 else float("inf")
        out.append(Workload(
            row, run.seconds, float("nan"), 0.0, None, sp, err,
            "max |peer - mpmath(40 digits)| on the periodic attractors",
            target_speedup=20.0, met=(sp >= 20.0 and ratio >= 1000.0) if not quick else None,
            size=size + f", jit+vmap sharded over {run.devices} CPU devices",
            compile_seconds=run.compile_seconds, workers=run.devices,
            notes=(f"speed-up of gearsym (bifurcation-{n}, {gearsym_seconds:.3f} s) over the peer: "
                   f"{sp:.1f}x (target >= 20x); peer error / gearsym error = {ratio:.3g} (target >= "
                   f"1000); compile {run.compile_seconds:.1f} s (excluded); {_variant_text(ev)}")))
    return out


def _variant_text(events: bool) -> str:
    if events:
        return "Event (u_hi - u, u - u_lo) + optimistix Newton, restart in the new region"
    return "one solve, dead zone as jnp.where"

