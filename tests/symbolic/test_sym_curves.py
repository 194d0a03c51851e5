"""The symbolic side of the curves (gearsym.symbolic.curves): the k1 = 0 grazing curve derived
from the contact field is the issue's closed form; a stiffer contact changes it as the linear
oscillator's amplitude says."""

import math

import sympy as sp

from gearsym.model import gear_model
from gearsym.symbolic.curves import defining_systems, linear_grazing_curve


def test_linear_grazing_curve_is_the_closed_form():
    expr = linear_grazing_curve()
    f = sp.lambdify([sp.Symbol("omega"), sp.Symbol("xi"), sp.Symbol("f_e")],
                    expr.subs({s: sp.Symbol(s.name) for s in expr.free_symbols}))
    for w in (0.3, 0.61, 0.99, 1.7):
        for xi, fe in ((0.024, 0.25), (0.1, 0.05)):
            closed = fe * w * w / math.sqrt((1 - w * w) ** 2 + (2 * xi * w) ** 2)
            assert abs(f(w, xi, fe) - closed) < 1e-14 * closed


def test_defining_systems_count():
    """One equation fewer than unknowns (in scalars: the d-vector x counts d, M and P^k are d x d
    and d-valued): PD and fold d + 1 equations in d + 2 unknowns, grazing d + 2 in d + 3."""
    s = defining_systems()
    assert [len(u) for _, u in (s["pd"], s["fold"], s["grazing"])] == [3, 3, 4]
    # the grazing conditions are the model's top boundary and zero velocity
    eqs = s["grazing"][0]
    assert eqs[1].rhs == 1 and eqs[2].rhs == 0
    back = defining_systems(gear_model(backlash_back=0.6))["grazing"][0]
    assert back[1].rhs == 1  # the top (drive) boundary is u = 1 for any back clearance
