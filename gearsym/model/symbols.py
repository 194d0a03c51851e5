"""The symbols every model's equations share: time ``t`` and the state ``x1 .. x_{2n}``.

The model forms (:mod:`gearsym.model.trains`) write their equations in them and the derivation of
the regions (:mod:`gearsym.symbolic.regions`) reads the fields in them, so they are one set of
SymPy symbols (SymPy symbols are equal by name and assumptions).

>>> state_symbols(1)
(x1, x2)
"""

from __future__ import annotations

import sympy as sp

#: Time, and the state symbols of a one-coordinate model.
t = sp.Symbol("t", real=True)


def state_symbols(n: int) -> tuple[sp.Symbol, ...]:
    """``x1 .. x_{2n}``: q_1 .. q_n, then q_1' .. q_n'."""
    return tuple(sp.Symbol(f"x{i}", real=True) for i in range(1, 2 * n + 1))
