"""Library peers of the engine: the paper's model written for diffrax (JAX), as a user would.

The strongest compiled, batched integrator a Python user reaches for today is diffrax on JAX.
This module writes the paper's equation (20)-(22),

    x1' = x2,
    x2' = -2 xi x2 - (1 + k1 cos(omega t)) f(x1) + f_av + f_e omega^2 cos(omega t + phi),
    f(u) = u - 1 (u > 1),  0 (|u| <= 1),  u + 1 (u < -1),

the way a competent diffrax user would: 64-bit floats (``jax_enable_x64``), ``Dopri8`` with a
``PIDController`` (rtol, atol), ``jax.jit`` of ``jax.vmap`` over the sweep's parameter values,
the batch sharded over the CPU cores (one XLA host device per core), and the stroboscopic points
saved with ``SaveAt(ts=...)``.  Two variants:

* ``diffrax`` -- one solve over the whole time span with the piecewise field as ``jnp.where``:
  the adaptive controller steps across the kinks of ``f`` at ``u = +-1`` (rejecting steps there);
* ``diffrax-events`` -- the field of one region at a time (smooth), a ``diffrax.Event`` with the
  two continuous conditions ``u_hi - u`` and ``u - u_lo`` and an ``optimistix.Newton`` root finder
  stops the solve at each crossing, and a ``lax.while_loop`` restarts it in the region the
  trajectory heads into (the sign of u'), the restart state put ``RESTART_OFFSET`` inside it as
  in :mod:`gearsym.numeric.reference.baseline`.

Compilation (``jit(...).lower(...).compile()``) is timed apart from the run.  Only the paper's
model (GearParams, or a Model with its structure) is written here.  jax, jaxlib and diffrax are
the optional extra ``gearsym[peers]``; :func:`peer_versions` says whether they are installed.

The field is written once for an array module ``xp`` (:func:`paper_field`), so the numpy form is
checked against gearsym's generated fields in the tests without JAX.
"""

from __future__ import annotations

import importlib.util
import math
import os
import sys
import time
from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from ...model.convert import as_model
from ...model.spec import Model
from ...params import PARAM_NAMES, GearParams

__all__ = ["paper_field", "region_field", "peer_versions", "PeerRun", "diffrax_poincare",
           "RESTART_OFFSET"]

#: Distance by which the event variant's restart state is put inside its new region.
RESTART_OFFSET = 1e-14
#: Largest number of diffrax steps in one solve (per trajectory).
MAX_STEPS = 1_000_000
#: The event variant gives up (NaN rows) after this many crossings per period on average.
MAX_SEGMENTS_PER_PERIOD = 64


def paper_field(t, x1, x2, p, xp=np):
    """The paper's piecewise field (eq. (20)-(22)) in array module ``xp`` (numpy or jax.numpy).

    ``p = (xi, k1, omega, f_e, f_av, phi)`` (arrays broadcast); the dead zone ``f`` is an
    ``xp.where``.  Returns ``(x1', x2')``.

    At t = 0, u = 1.5 (f = 0.5), u' = 0: ``u'' = -(1 + k1) 0.5 + f_av + f_e omega^2``.

    >>> round(float(paper_field(0.0, 1.5, 0.0, (0.024, 0.06, 0.61, 0.25, 0.08, 0.0))[1]), 9)
    -0.356975
    """
    xi, k1, om, fe, fav, ph = p
    f = xp.where(x1 > 1.0, x1 - 1.0, xp.where(x1 < -1.0, x1 + 1.0, 0.0 * x1))
    return x2, -2.0 * xi * x2 - (1.0 + k1 * xp.cos(om * t)) * f + fav + fe * om * om * xp.cos(om * t + ph)


def region_field(t, x1, x2, p, r, xp=np):
    """The smooth field of region ``r`` (0: u > 1, 1: |u| < 1, 2: u < -1), continued beyond it.

    Region 0's field continued to u = 0.5 (f = u - 1 = -0.5): ``u'' = (1 + k1) 0.5 + f_av + f_e omega^2``.

    >>> round(float(region_field(0.0, 0.5, 0.0, (0.024, 0.06, 0.61, 0.25, 0.08, 0.0), 0)[1]), 9)
    0.703025
    """
    xi, k1, om, fe, fav, ph = p
    shift = xp.where(r == 0, -1.0, xp.where(r == 2, 1.0, 0.0))
    f = xp.where(r == 1, 0.0 * x1, x1 + shift)
    return x2, -2.0 * xi * x2 - (1.0 + k1 * xp.cos(om * t)) * f + fav + fe * om * om * xp.cos(om * t + ph)


def peer_versions() -> dict | None:
    """``{"jax": .., "jaxlib": .., "diffrax": ..}`` when the peers extra is installed, else None.

    >>> v = peer_versions()
    >>> v is None or {"jax", "diffrax"} <= set(v)
    True
    """
    if any(importlib.util.find_spec(m) is None for m in ("jax", "jaxlib", "diffrax", "optimistix")):
        return None
    from importlib.metadata import version

    return {m: version(m) for m in ("jax", "jaxlib", "diffrax", "equinox", "optimistix")}


def _jax(devices: int):
    """Import jax with x64 on and ``devices`` host devices (only possible before jax's first import)."""
    if "jax" not in sys.modules:
        flags = os.environ.get("XLA_FLAGS", "")
        if "xla_force_host_platform_device_count" not in flags:
            os.environ["XLA_FLAGS"] = f"{flags} --xla_force_host_platform_device_count={devices}".strip()
    import jax

    jax.config.update("jax_enable_x64", True)
    return jax


@dataclass
class PeerRun:
    """One peer run: ``points`` (B, n_record, 2), ``compile_seconds``, ``seconds`` (run only),
    the number of devices the batch was sharded over, and the versions used."""

    points: np.ndarray
    compile_seconds: float
    seconds: float
    devices: int
    versions: dict


def _param_rows(params) -> np.ndarray:
    plist = [params] if isinstance(params, (GearParams, Model)) else list(params)
    if not plist:
        raise InputError("params is empty; give at least one GearParams")
    rows = []
    for p in plist:
        m = as_model(p)
        if tuple(m.structure.parameters) != PARAM_NAMES or m.structure != as_model(GearParams()).structure:
            raise InputError(f"the diffrax peer is written for the paper's model only, got {m.structure.name!r}")
        rows.append([float(v) for v in m.values])
    rows = np.array(rows)
    if np.ptp(rows[:, 2]) != 0.0:
        raise InputError("the diffrax peer needs one omega per batch (the save times depend on it)")
    return rows


def _solver_fns(jax, events: bool):
    """``one(p, y0, ts, tol)``: the stroboscopic points of one trajectory (vmapped by the caller).

    The save times ``ts`` and the tolerances ``tol = (rtol, atol)`` are traced arguments, so one
    compilation serves every tolerance of the work-precision sweep.
    """
    import diffrax
    import jax.numpy as jnp
    import optimistix as optx

    solver = diffrax.Dopri8()

    if not events:
        def vf(t, y, p):
            return jnp.stack(paper_field(t, y[0], y[1], p, jnp))

        term = diffrax.ODETerm(vf)

        def one(p, y0, ts, tol):
            ctrl = diffrax.PIDController(rtol=tol[0], atol=tol[1])
            sol = diffrax.diffeqsolve(term, solver, 0.0, ts[-1], None, y0, args=tuple(p),
                                      saveat=diffrax.SaveAt(ts=ts), stepsize_controller=ctrl,
                                      max_steps=MAX_STEPS, throw=False)
            ok = sol.result == diffrax.RESULTS.successful
            return jnp.where(ok, sol.ys, jnp.nan)

        return one

    def vf_r(t, y, a):
        p, r = a
        return jnp.stack(region_field(t, y[0], y[1], p, r, jnp))

    term = diffrax.ODETerm(vf_r)
    def cond_hi(t, y, args, **kw):  # > 0 below the region's upper boundary (none in region 0)
        r = args[1]
        ub = jnp.where(r == 1, 1.0, -1.0)
        return jnp.where(r == 0, 1.0, ub - y[0])

    def cond_lo(t, y, args, **kw):  # > 0 above the region's lower boundary (none in region 2)
        r = args[1]
        lb = jnp.where(r == 0, 1.0, -1.0)
        return jnp.where(r == 2, 1.0, y[0] - lb)

    root = optx.Newton(rtol=1e-14, atol=1e-14)
    event = diffrax.Event((cond_hi, cond_lo), root)

    def one(p, y0, ts, tol):
        ctrl = diffrax.PIDController(rtol=tol[0], atol=tol[1])
        p = tuple(p)
        u0 = y0[0]
        r0 = jnp.where(u0 > 1.0, 0, jnp.where(u0 < -1.0, 2, 1))
        out0 = jnp.zeros((ts.shape[0], 2))

        def segment(state):
            t, y, r, k, out, n = state
            t1 = ts[k]
            sol = diffrax.diffeqsolve(term, solver, t, t1, None, y, args=(p, r),
                                      stepsize_controller=ctrl, event=event,
                                      max_steps=MAX_STEPS, throw=False)
            tn = sol.ts[-1]
            yn = sol.ys[-1]
            hit_hi, hit_lo = sol.event_mask
            fired = jnp.logical_or(hit_hi, hit_lo)
            failed = jnp.logical_and(jnp.logical_not(fired),
                                     sol.result != diffrax.RESULTS.successful)
            # boundary crossed: upper one of region r is 1 (r = 1) or -1 (r = 2); lower 1 or -1
            bval = jnp.where(hit_hi, jnp.where(r == 1, 1.0, -1.0), jnp.where(r == 0, 1.0, -1.0))
            v = yn[1]
            # new region from the sign of u' at the crossing
            rn = jnp.where(hit_hi, r - 1, r + 1)
            rn = jnp.where(v == 0.0, r, rn)
            un = jnp.where(rn < r, bval + RESTART_OFFSET, bval - RESTART_OFFSET)
            y_ev = jnp.stack([un, v])
            y_new = jnp.where(fired, y_ev, yn)
            r_new = jnp.where(fired, rn, r)
            reached = jnp.logical_not(fired)
            out = jnp.where(reached, out.at[k].set(yn), out)
            k_new = jnp.where(reached, k + 1, k)
            # a failed solve (no event, not at t1) ends the trajectory: its remaining rows are NaN
            out = jnp.where(failed, jnp.nan, out)
            k_new = jnp.where(failed, ts.shape[0], k_new)
            return (tn, y_new, r_new, k_new, out, n + 1)

        def cont(state):
            return jnp.logical_and(state[3] < ts.shape[0], state[5] < max_segments)

        max_segments = MAX_SEGMENTS_PER_PERIOD * ts.shape[0]
        st = jax.lax.while_loop(cont, segment, (jnp.asarray(0.0), y0, r0, jnp.asarray(0), out0,
                                                jnp.asarray(0)))
        return jnp.where(st[3] < ts.shape[0], jnp.nan, st[4])

    return one


def diffrax_poincare(params, x0=(0.0, 0.0), n_transient: int = 300, n_record: int = 100, *,
                     rtol: float = 1e-10, atol: float = 1e-12, events: bool = False,
                     devices: int | None = None) -> PeerRun:
    """Stroboscopic points of the paper's model with diffrax, batched over ``params``.

    ``compile_seconds`` is 0 when a solver of the same shapes was compiled before in this process.
    Row ``k`` of ``points[b]`` is ``x((n_transient + k + 1) T)`` from ``x(0) = x0[b]`` (the same
    rows as :func:`gearsym.numeric.engine.flow.run_batch` with theta = 0).  ``devices``: host devices
    the batch is sharded over (default: the cores available; fixed at jax's first import).

    Example
    -------
    >>> from gearsym import GearParams
    >>> r = diffrax_poincare([GearParams()], (0, 0), 0, 1)   # doctest: +SKIP
    >>> r.points.shape                                        # doctest: +SKIP
    (1, 1, 2)
    """
    rows = _param_rows(params)
    versions = peer_versions()
    if versions is None:
        raise InputError("diffrax is not installed; pip install 'gearsym[peers]'")
    B = rows.shape[0]
    x = np.asarray(x0, dtype=float)
    x = np.broadcast_to(x, (B, 2)) if x.ndim == 1 else x
    if x.shape != (B, 2):
        raise InputError(f"x0 has shape {x.shape}; need (2,) or ({B}, 2)")
    ndev = devices or len(os.sched_getaffinity(0))
    jax = _jax(ndev)
    import jax.numpy as jnp
    from jax.sharding import Mesh, NamedSharding, PartitionSpec

    T = 2.0 * math.pi / rows[0, 2]
    ts = jnp.asarray([(n_transient + k + 1) * T for k in range(n_record)])
    tol = jnp.asarray([float(rtol), float(atol)])
    devs = jax.devices()[: max(1, min(ndev, len(jax.devices())))]
    nd = len(devs)
    pad = (-B) % nd
    P = np.concatenate([rows, np.repeat(rows[-1:], pad, axis=0)])
    X = np.concatenate([x, np.repeat(x[-1:], pad, axis=0)])
    sh = NamedSharding(Mesh(np.array(devs), ("b",)), PartitionSpec("b"))
    Pj = jax.device_put(jnp.asarray(P), sh)
    Xj = jax.device_put(jnp.asarray(X), sh)
    key = (events, P.shape[0], n_record, nd)
    t_c = 0.0
    compiled = _COMPILED.get(key)
    if compiled is None:
        fn = jax.jit(jax.vmap(_solver_fns(jax, events), in_axes=(0, 0, None, None)))
        t0 = time.perf_counter()
        compiled = fn.lower(Pj, Xj, ts, tol).compile()
        t_c = time.perf_counter() - t0
        _COMPILED[key] = compiled
    t0 = time.perf_counter()
    out = compiled(Pj, Xj, ts, tol)
    out.block_until_ready()
    dt = time.perf_counter() - t0
    return PeerRun(np.asarray(out)[:B], t_c, dt, nd, versions)


#: Compiled solvers by (events, padded batch, n_record, devices): a second call with the same
#: shapes (another tolerance, other start states) does not compile again (compile_seconds = 0).
_COMPILED: dict = {}
