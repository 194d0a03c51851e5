"""Every outcome an analysis reports, in one enum: kernel code, printed name and message.

A member's ``value`` is the kernel's integer code where the kernels report it (0..3, what
``info[:, 0]`` holds) and a code above those for the outcomes the analyses add; ``label`` is the
string the outputs print (``--json`` ``"status"``), ``message`` the sentence the CLI explains it
with.  The kernels (numba) need plain ints: they use the ``STATUS_*`` constants below, derived
from the enum.

>>> Status.from_code(1).label, Status.CHATTER.label
('diverged', 'chattering')
>>> Status.CROSS_OVERFLOW.is_ok, Status.CROSS_OVERFLOW.state_valid
(False, True)
"""

from __future__ import annotations

import enum


class Status(enum.IntEnum):
    """The outcomes; ``label`` is the printed name, ``message`` what it means."""

    OK = 0
    DIVERGED = 1
    CHATTER = 2
    CROSS_OVERFLOW = 3
    NOT_CONVERGED = 10
    LOST_BRANCH = 11
    TURNED_BACK = 12
    NOT_SETTLED = 13
    NO_EVENT = 14
    MAX_POINTS = 15

    @property
    def label(self) -> str:
        """The name outputs print."""
        return _INFO[self][0]

    @property
    def message(self) -> str:
        """What the outcome means, for the CLI's explanation."""
        return _INFO[self][1]

    @property
    def is_ok(self) -> bool:
        """Only OK is a complete success."""
        return self is Status.OK

    @property
    def state_valid(self) -> bool:
        """The trajectory's states (Poincaré points, final state, tangent) are right: OK, or a
        crossing record that ran out of room (the integration itself went on), or points that
        have not settled onto their orbit (no period is claimed)."""
        return self in (Status.OK, Status.CROSS_OVERFLOW, Status.NOT_SETTLED)

    @property
    def is_fault(self) -> bool:
        """The integration stopped early (no state to report beyond where it stopped)."""
        return self in (Status.DIVERGED, Status.CHATTER)

    @classmethod
    def from_code(cls, code) -> "Status":
        """The member of a kernel status code."""
        return cls(int(code))

    @classmethod
    def from_label(cls, label: str) -> "Status":
        """The member printed as ``label``."""
        for s in cls:
            if _INFO[s][0] == label:
                return s
        raise ValueError(f"unknown status {label!r}; one of {', '.join(_INFO[s][0] for s in cls)}")

    def __str__(self) -> str:
        return self.label


_INFO = {
    Status.OK: ("ok", "completed"),
    Status.DIVERGED: ("diverged", "the response grew without bound"),
    Status.CHATTER: ("chattering", "more crossings inside one step than the engine resolves (chattering)"),
    Status.CROSS_OVERFLOW: ("crossings-truncated", "more crossings than the crossing record holds: the states "
                            "are right, the list of crossings is cut"),
    Status.NOT_CONVERGED: ("not-converged", "the iteration or the running average did not converge"),
    Status.LOST_BRANCH: ("lost", "the corrector did not converge: the branch was lost"),
    Status.TURNED_BACK: ("turned-back", "the branch turned back at a fold before the end value: a "
                         "legitimate end, covering part of the range"),
    Status.NOT_SETTLED: ("not-settled", "the Poincaré points repeat but are still converging onto their "
                         "orbit: no period is reported"),
    Status.NO_EVENT: ("no-event", "the searched branch has no event of the asked kind: no curve to start from"),
    Status.MAX_POINTS: ("max-points", "the most points allowed were used before the end value: the curve "
                        "covers part of the range"),
}

#: The kernels' integer codes (plain ints, for numba).
STATUS_OK = int(Status.OK)
STATUS_DIVERGED = int(Status.DIVERGED)
STATUS_CHATTER = int(Status.CHATTER)
STATUS_CROSS_OVERFLOW = int(Status.CROSS_OVERFLOW)

#: Printed names, the constants the analyses compare with.
OK = Status.OK.label
DIVERGED = Status.DIVERGED.label
CHATTERING = Status.CHATTER.label
NOT_CONVERGED = Status.NOT_CONVERGED.label
LOST_BRANCH = Status.LOST_BRANCH.label
TURNED_BACK = Status.TURNED_BACK.label
NOT_SETTLED = Status.NOT_SETTLED.label
NO_EVENT = Status.NO_EVENT.label
MAX_POINTS = Status.MAX_POINTS.label


def status_label(code) -> str:
    """The printed name of a kernel status code."""
    return Status.from_code(code).label
