"""Branch switching at a period doubling (the module docstring of
:mod:`gearsym.numeric.maps.continuation`): the period-2n orbit shot from the PD point along the
eigenvector of the multiplier -1."""

from __future__ import annotations

import math

import numpy as np

from ..engine.flow import run_batch
from .branch import BifurcationEvent
from .orbit_problem import OrbitProblem
from .orbits import find_periodic_orbit


def switch_branch(prob_n: OrbitProblem, event: BifurcationEvent, direction: float, eps: float = 1e-4):
    """Shoot for the period-2n orbit born at a period-doubling ``event``.

    Tries p* + eps*direction first (supercritical: the 2n-orbit lies where the n-orbit is
    unstable) then the other side, and initial states x* +- a e along the eigenvector of the
    multiplier closest to -1, a in (1, 3, 6, 10, 20) * sqrt(eps).  Returns (y, M) of the
    2n-orbit or None.
    """
    n2 = 2 * prob_n.n
    M = None
    G, J, M, ok = prob_n.evaluate(np.concatenate([event.fixed_point, [event.value]]))
    w, V = np.linalg.eig(M)
    e = np.real(V[:, int(np.argmin(np.abs(w + 1)))])
    e = e / np.linalg.norm(e)
    prob2 = OrbitProblem(prob_n.base, prob_n.param, n2, prob_n.theta)
    for side in (direction, -direction):
        p = event.value + side * eps
        for amp in (3.0, 6.0, 10.0, 1.0, 20.0):
            for sgn in (1.0, -1.0):
                x0 = event.fixed_point + sgn * amp * math.sqrt(eps) * e
                orb = find_periodic_orbit(prob2.params_at(p), n2, guess=x0, theta=prob_n.theta,
                                          tol=1e-11)
                if not orb.converged:
                    continue
                # distinct from the period-n orbit
                Pn = run_batch(prob2.params_at(p), orb.fixed_point, n_record=prob_n.n,
                               theta=prob_n.theta).final[0, :prob_n.d]
                if np.linalg.norm(Pn - orb.fixed_point) < 1e-6:
                    continue
                return prob2, np.concatenate([orb.fixed_point, [p]]), orb.monodromy
    return None
