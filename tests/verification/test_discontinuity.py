"""The 3/2 law of the discontinuity map near grazing, measured by accurate integration."""

import pytest

from gearsym import GearParams, InputError
from gearsym.verification.discontinuity import verify_discontinuity_map


def test_three_halves_law_paper_parameters():
    r = verify_discontinuity_map()
    assert r.passed
    assert abs(r.exponent - 1.5) < 0.02
    assert r.q_graze < 0
    # Relative error of the coefficient shrinks with d and is small at the smallest depth.
    rel = dict(zip(r.depths, r.relative_errors))
    assert rel[min(r.depths)] < 2e-3
    assert rel[min(r.depths)] < rel[max(r.depths)]
    # The position correction is of higher order: |du| / |dv| -> 0 like sqrt(d).
    small = r.depths.index(min(r.depths))
    assert abs(r.delta_u[small]) < 0.1 * abs(r.delta_v[small])


def test_no_grazing_from_below_is_an_input_error():
    with pytest.raises(InputError, match="never becomes negative"):
        verify_discontinuity_map(GearParams(f_av=0.2))


def test_bad_depths():
    with pytest.raises(InputError):
        verify_discontinuity_map(depths=(1e-4,))
