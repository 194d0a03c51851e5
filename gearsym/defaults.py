"""Default run lengths and tolerances shared by the Python API and the command line.

Every default that a library function and a ``gearsym`` option have in common is defined here
once: the function signature and the option definition both read the constant, so
``simulate(params)`` and ``gearsym simulate`` compute the same thing.  ``tests/cli/test_contract.py``
checks every pair.  Periods are counted in forcing periods T = 2 pi / omega.

>>> from gearsym.defaults import SIMULATE_TRANSIENT, SIMULATE_PERIODS
>>> SIMULATE_TRANSIENT > 0 and SIMULATE_PERIODS > 0
True
"""

from __future__ import annotations

#: ``simulate``: periods discarded, then recorded.
SIMULATE_TRANSIENT = 300
SIMULATE_PERIODS = 50

#: ``orbit``: period n, Newton residual tolerance, periods run from (0, 0) for the default guess.
ORBIT_PERIOD = 1
ORBIT_TOL = 1e-11
ORBIT_TRANSIENT = 300
#: From rest, when Newton from the transient's end does not converge: the periods recorded after
#: it for close returns |P^k(x) - x| and how many of the closest are tried as starts (a transient
#: that is still chaotic after ORBIT_TRANSIENT periods passes near the orbits it shadows).
ORBIT_RETURN_WINDOW = 200
ORBIT_RETURN_TRIES = 5

#: ``lyapunov``: periods discarded, then averaged.
LYAPUNOV_TRANSIENT = 500
LYAPUNOV_PERIODS = 10_000

#: ``bifurcation``: periods discarded per value, Poincaré points recorded per value.
SWEEP_TRANSIENT = 300
SWEEP_RECORD = 100

#: ``map2d``: periods averaged for the exponent, periods discarded first.
MAP2D_PERIODS = 500
MAP2D_TRANSIENT = 100

#: ``attractors``: N x N grid of initial states, their box, periods discarded and recorded.
ATTRACTORS_GRID = 40
ATTRACTORS_U_RANGE = (-3.0, 3.0)
ATTRACTORS_V_RANGE = (-2.0, 2.0)
ATTRACTORS_TRANSIENT = 500
ATTRACTORS_RECORD = 64

#: ``continue``: period of the first branch, first arclength step, branch switches.
CONTINUE_PERIOD = 1
CONTINUE_STEP = 2e-3
CONTINUE_CASCADE = 0
CONTINUE_MAX_POINTS = 2000

#: ``curve``: period k of the orbits, initial arclength step (1/4 of the largest), most points.
CURVE_PERIOD = 1
CURVE_STEP = 0.01
CURVE_MAX_POINTS = 500

#: ``response`` (and ``gearsym.frequency_response``): sweep periods discarded and recorded per
#: value, the continued branch's arclength step.
RESPONSE_TRANSIENT = 300
RESPONSE_RECORD = 64
RESPONSE_STEP = 0.02

#: ``bench --against``: rounds of the interleaved comparison (each row keeps its minimum).
BENCH_AGAINST_ROUNDS = 3

#: ``grazing``: periods integrated and |u -+ 1| at an extremum that counts as grazing.
GRAZING_PERIODS = 2
GRAZING_TOL = 0.05
