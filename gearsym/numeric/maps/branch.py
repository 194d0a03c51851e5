"""The points, events and result of a continued branch of periodic orbits
(:func:`gearsym.numeric.maps.continuation.continue_orbit`): data, no computation."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...params import GearParams


@dataclass(frozen=True)
class BranchPoint:
    """One point of a continued branch.

    Attributes: value (the parameter), fixed_point (the 2n-state on the section; (u, u') for the
    paper's model), multipliers (complex, decreasing modulus), monodromy (2n x 2n), stable (all |mu| < 1), mapping (P_i structure of one
    n-period), motion class, period n.
    """

    value: float
    fixed_point: np.ndarray
    multipliers: np.ndarray
    monodromy: np.ndarray
    stable: bool
    mapping: str
    motion: str
    period: int


@dataclass(frozen=True)
class BifurcationEvent:
    """A located event: type (one of EVENT_TYPES), parameter value, period n, fixed point,
    multipliers there, and a detail dict (e.g. the mappings on both sides of a grazing)."""

    type: str
    value: float
    period: int
    fixed_point: np.ndarray
    multipliers: np.ndarray
    detail: dict = field(default_factory=dict)


@dataclass(frozen=True)
class ContinuationResult:
    """Result of :func:`continue_orbit`.

    Attributes
    ----------
    param : name of the continuation parameter.
    base : the GearParams the other parameters are taken from.
    branch : list of BranchPoint (all branches of a cascade, in the order computed).
    events : list of BifurcationEvent, in the order found.
    status : "ok", "turned-back" (the branch turned at a fold before ``stop``; ``message`` gives
        the covered range and how to follow the other side) or "lost" (the corrector failed;
        ``last_good`` is the last converged point).
    message : what happened, in words.
    feigenbaum : ratios of successive period-doubling intervals (cascade).
    """

    param: str
    base: GearParams
    branch: list
    events: list
    status: str
    message: str = ""
    last_good: BranchPoint | None = None
    feigenbaum: list = field(default_factory=list)

    def period_doublings(self) -> list:
        """The period-doubling events, in the order found."""
        return [e for e in self.events if e.type == "period-doubling"]

    def to_dict(self) -> dict:
        """JSON-ready dict: {"branch": [...], "events": [...], "status", ...}; the parameter's
        name is the key of its value in every point and event."""
        k = self.param

        def mu(m):
            return [[float(z.real), float(z.imag)] for z in m]

        out = {
            "param": k,
            "branch": [
                {k: float(b.value), "fixed_point": [float(c) for c in b.fixed_point],
                 "multipliers": mu(b.multipliers), "stable": bool(b.stable), "mapping": b.mapping,
                 "period": int(b.period)}
                for b in self.branch
            ],
            "events": [
                {"type": e.type, k: float(e.value), "period": int(e.period),
                 "fixed_point": [float(c) for c in e.fixed_point], "multipliers": mu(e.multipliers),
                 **{key: val for key, val in e.detail.items()}}
                for e in self.events
            ],
            "status": self.status,
            "message": self.message,
            "feigenbaum_ratios": [float(r) for r in self.feigenbaum],
            "params": self.base.as_dict(),
        }
        if self.last_good is not None:
            out["last_good"] = {k: float(self.last_good.value),
                                "fixed_point": [float(c) for c in self.last_good.fixed_point]}
        return out
