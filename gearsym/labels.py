"""The element / branch / side / crossing-code vocabulary, in one place (data, no algorithm).

A clearance element e has the deflection ``delta_e = l_e . q`` and three branches of its force:

* branch ``DRIVE`` (0, label ``+``, letter ``p``): drive-side contact, ``delta_e > b+``;
* branch ``GAP`` (1, label ``0``): inside the clearance, ``-b- < delta_e < b+``;
* branch ``BACK`` (2, label ``-``, letter ``m``): back-side contact, ``delta_e < -b-``.

It has two boundaries, its two *sides*: ``drive`` (delta_e = b+) and ``back`` (delta_e = -b-).
A crossing changes one element's branch between its gap and one side's contact; its element
code is ``CODES_PER_ELEMENT e + offset`` with the offsets of ``TRANSITION_OFFSET``

====== ============ ====== ================
offset branches     side   direction
====== ============ ====== ================
0      ``+`` -> 0   drive  out of contact
1      0 -> ``+``   drive  into contact
2      0 -> ``-``   back   into contact
3      ``-`` -> 0   back   out of contact
====== ============ ====== ================

(for the paper's gear pair the codes of its subsets dD12, dD21, dD23, dD32).  The n-D kernel
records these codes; the one-coordinate kernel records interval codes (2 b downward through
the b-th boundary from the top, 2 b + 1 upward), which
:attr:`gearsym.symbolic.regions.BoundarySubset.element_code` translates.  The visited-branch
bit of element e in branch b is ``BRANCH_BITS e + b``.

The independent references (``numeric/reference``) import these constants, and nothing else of
the engine.

>>> code_element(6), code_side(6), code_direction(6)
(1, 'back', 'into contact')
>>> element_code(1, GAP, BACK)
6
"""

from __future__ import annotations

#: Branch indices of an element's force.
DRIVE, GAP, BACK = 0, 1, 2
#: The branch labels (index order) used in region tables, and the letters in region names.
BRANCH_LABELS = ("+", "0", "-")
BRANCH_LETTERS = ("p", "0", "m")
#: The two sides of a clearance: drive (delta_e = b+) and back (delta_e = -b-).
SIDE_DRIVE, SIDE_BACK = "drive", "back"
SIDES = (SIDE_DRIVE, SIDE_BACK)
#: The letter of a side in the n-D boundary names (B<e>p, B<e>m).
SIDE_LETTERS = {SIDE_DRIVE: "p", SIDE_BACK: "m"}
#: Direction of a crossing relative to the element's contact.
INTO, OUT = "into contact", "out of contact"

#: Crossing codes per element (code = CODES_PER_ELEMENT e + offset).
CODES_PER_ELEMENT = 4
#: (old branch, new branch) -> the code offset.
TRANSITION_OFFSET: dict[tuple[int, int], int] = {(DRIVE, GAP): 0, (GAP, DRIVE): 1, (GAP, BACK): 2,
                                                 (BACK, GAP): 3}
#: offset -> (old branch, new branch).
OFFSET_TRANSITION: tuple[tuple[int, int], ...] = tuple(
    sorted(TRANSITION_OFFSET, key=TRANSITION_OFFSET.__getitem__))
#: offset -> side and direction.
OFFSET_SIDE = (SIDE_DRIVE, SIDE_DRIVE, SIDE_BACK, SIDE_BACK)
OFFSET_DIRECTION = (OUT, INTO, INTO, OUT)
#: The offsets at the back side (the paper's crossings of u = -1, dD23 and dD32).
BACK_OFFSETS = (2, 3)
#: Visited-branch bits per element (bit BRANCH_BITS e + b).
BRANCH_BITS = 3


def element_code(e: int, old: int, new: int) -> int:
    """The crossing code of element ``e`` changing from branch ``old`` to ``new``."""
    return CODES_PER_ELEMENT * int(e) + TRANSITION_OFFSET[(int(old), int(new))]


def code_element(code: int) -> int:
    """The element index of a crossing code."""
    return int(code) // CODES_PER_ELEMENT


def code_offset(code: int) -> int:
    """The offset (0..3) of a crossing code."""
    return int(code) % CODES_PER_ELEMENT


def code_side(code: int) -> str:
    """``drive`` or ``back``: the boundary of the element a crossing code is at."""
    return OFFSET_SIDE[code_offset(code)]


def code_direction(code: int) -> str:
    """``into contact`` or ``out of contact``."""
    return OFFSET_DIRECTION[code_offset(code)]


def branch_bit(e: int, branch: int) -> int:
    """The visited bit of element ``e`` in ``branch``."""
    return 1 << (BRANCH_BITS * int(e) + int(branch))


def boundary_label(element: str, side: str) -> str:
    """How outputs name a boundary: ``mesh drive``.

    >>> boundary_label("mesh", SIDE_BACK)
    'mesh back'
    """
    if side not in SIDES:
        raise ValueError(f"side {side!r} is not one of {', '.join(SIDES)}")
    return f"{element} {side}"


# --- The engine contract: the columns of a crossing row -------------------------------------
# Every crossing the engine reports, for every number of coordinates n, is one row
#   (t, element, side, direction, code, x_1 .. x_2n)
# with ``side`` 0 drive / 1 back (index into SIDES), ``direction`` 1 into contact / 0 out of
# contact, ``code`` the model's boundary-subset code (the index of the subset's name in the
# model's labels: for a one-coordinate model the interval code 2 b / 2 b + 1, for n > 1 the
# element code 4 e + offset) and x the state on the boundary.

#: Column indices of a crossing row.
COL_T, COL_ELEMENT, COL_SIDE, COL_DIRECTION, COL_CODE, COL_X = 0, 1, 2, 3, 4, 5
#: The names of the leading columns (the state follows).
CROSSING_COLUMNS = ("t", "element", "side", "direction", "code")
#: The ``direction`` column's values.
DIR_OUT, DIR_INTO = 0, 1
#: offset -> the ``side`` column's value (index into SIDES) and the ``direction`` column's value.
OFFSET_SIDE_INDEX = tuple(SIDES.index(s) for s in OFFSET_SIDE)
OFFSET_DIRECTION_INDEX = tuple(DIR_INTO if d == INTO else DIR_OUT for d in OFFSET_DIRECTION)


def crossing_width(d: int) -> int:
    """The number of columns of a crossing row of a state of dimension d = 2n.

    >>> crossing_width(2), crossing_width(6)
    (7, 11)
    """
    return COL_X + int(d)


def row_side(row) -> str:
    """``drive`` or ``back``: the side of one crossing row."""
    return SIDES[int(row[COL_SIDE])]


def row_direction(row) -> str:
    """``into contact`` or ``out of contact``: the direction of one crossing row."""
    return INTO if int(row[COL_DIRECTION]) == DIR_INTO else OUT


def codim2_label(c: dict) -> str:
    """A codimension-two point's legend text: its type and, for the nonsmooth ones, the
    boundaries it grazes as the point names them (``grazing-fold (mesh drive)``,
    ``double-grazing (bearing_p drive, bearing_g back)``).

    >>> codim2_label({"type": "grazing-fold", "element": "mesh", "side": "drive"})
    'grazing-fold (mesh drive)'
    >>> codim2_label({"type": "double-grazing", "boundaries": [
    ...     {"element": "bearing_p", "side": "drive"}, {"element": "bearing_g", "side": "back"}]})
    'double-grazing (bearing_p drive, bearing_g back)'
    >>> codim2_label({"type": "cusp"})
    'cusp'
    """
    where = [f"{b['element']} {b['side']}" for b in c.get("boundaries", [])]
    if not where and "element" in c and "side" in c:
        where = [f"{c['element']} {c['side']}"]
    return f"{c['type']} ({', '.join(where)})" if where else c["type"]
