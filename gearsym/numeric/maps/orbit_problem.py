"""The one-parameter problem of a continued branch: G(x, p) = P^n(x; p) - x and its Jacobian
``DG = [M - I | dP^n/dp]``, corrected by Newton with or without the arclength condition, and what
a grazing changes along it (:meth:`OrbitProblem.key`).  The driver
(:mod:`gearsym.numeric.maps.continuation`) and the predictor-corrector loop
(:mod:`gearsym.numeric.maps.palc`) use it through ``evaluate``, ``correct``, ``point``,
``structure``, ``key``, ``params_at`` and the attributes ``param``, ``n``, ``d``, ``theta``, ``base``."""

from __future__ import annotations

import numpy as np

from ...errors import InputError
from ...model.convert import as_model
from ...params import GearParams
from ..engine.flow import model_labels, run_batch
from .branch import BranchPoint
from .orbits import floquet_multipliers, orbit_structure

#: Parameters that enter only the forcing weights (one batch evaluates several values at once).
FORCING_PARAMS = ("f_av", "f_e", "phi")
#: Corrector tolerance on |G| and on the Newton step.
NEWTON_TOL = 1e-11


class OrbitProblem:
    """G(x, p) = P^n(x; p) - x with its d x (d+1) Jacobian (d = 2n state size; for the paper's
    model x = (u, v) and J is 2x3), for one parameter and period."""

    def __init__(self, base: GearParams, param: str, period: int, theta: float = 0.0):
        self.base, self.param, self.n, self.theta = base, param, period, theta
        self.d = 2 * as_model(base).structure.n

    def params_at(self, p: float) -> GearParams:
        return self.base.with_(**{self.param: float(p)})

    def evaluate(self, y):
        """(G, J (d x (d+1)), M, ok) at y = (x, p)."""
        d = self.d
        x, p = np.asarray(y[:d], float), float(y[d])
        h = 1e-6 * max(1.0, abs(p))
        try:
            plist = [self.params_at(p), self.params_at(p + h), self.params_at(p - h)]
        except InputError:
            return None, None, None, False
        if self.param in FORCING_PARAMS:
            res = run_batch(plist, np.repeat(x[None], 3, axis=0), n_record=self.n,
                            theta=self.theta, tangent=True)
            fin, tan, st = res.final[:, :d], res.tangent, res.status
        else:
            rs = [run_batch(q, x, n_record=self.n, theta=self.theta, tangent=True) for q in plist]
            fin = np.array([r.final[0, :d] for r in rs])
            tan = np.array([r.tangent[0] for r in rs])
            st = np.array([r.status[0] for r in rs])
        if np.any(st != 0) or not np.all(np.isfinite(fin)):
            return None, None, None, False
        M = tan[0]
        G = fin[0] - x
        J = np.zeros((d, d + 1))
        J[:, :d] = M - np.eye(d)
        J[:, d] = (fin[1] - fin[2]) / (2 * h)
        return G, J, M, True

    def structure(self, y) -> tuple[str, str]:
        """(mapping structure, motion class) of the n-period orbit through y
        (:func:`~gearsym.numeric.maps.orbits.orbit_structure`)."""
        q = self.params_at(y[-1])
        _, _, mapping, motion = orbit_structure(q, np.asarray(y[:-1], float), self.n, self.theta)
        return mapping, motion

    def key(self, mapping: str):
        """What a grazing changes: the mapping (n = 1, already rotated to start at dD21), or for
        n > 1 every element's own cyclic sequence of crossed subsets, up to rotation.  A crossing
        that moves through the section time only rotates a sequence, and crossings of two
        different elements that swap their order in time leave every element's sequence as it
        is: neither is a grazing (the map stays smooth); a grazing of element e adds or removes
        a pair of e's crossings."""
        if self.d == 2:
            return mapping
        lab = model_labels(as_model(self.base).structure)
        names = mapping.split()
        return tuple(cyclic_key([nm for nm in names if lab.element_of(nm) == e]) for e in range(len(lab.elements)))

    def point(self, y, M) -> BranchPoint:
        mu = floquet_multipliers(M)
        mp, mo = self.structure(y)
        return BranchPoint(float(y[-1]), np.array(y[:-1], float), mu, M.copy(),
                           bool(np.all(np.abs(mu) < 1)), mp, mo, self.n)

    def correct(self, y_pred, anchor=None, direction=None, ds=0.0, max_iter=10):
        """Newton on [G; direction.(y - anchor) - ds] = 0 (or on G at fixed p when direction is
        None): :func:`~gearsym.numeric.maps.palc.newton`, stopped on a step below NEWTON_TOL with
        |G| <= 1e-10.  Returns (y, (J, M)) or (None, None)."""
        from .palc import newton

        def evaluate(y):
            G, J, M, ok = self.evaluate(y)
            return (G, J, M) if ok else None

        def converged(step, G, y):
            return np.linalg.norm(step) <= NEWTON_TOL and np.linalg.norm(G) <= 1e-10

        sol = newton(evaluate, y_pred, converged, anchor, direction, ds,
                     fixed=None if direction is not None else self.d, max_iter=max_iter)
        return (None, None) if sol is None else (sol[0], (sol[2], sol[3]))


def cyclic_key(items) -> tuple:
    """The lexicographically smallest rotation of a cyclic sequence (its rotation-free name).

    >>> cyclic_key(["b", "c", "a"]) == cyclic_key(["a", "b", "c"])
    True
    """
    items = tuple(items)
    if not items:
        return items
    return min(items[i:] + items[:i] for i in range(len(items)))
