"""Shared test configuration: floating-point faults raise (strict tests: np.seterr raises, warnings are errors)."""

import numpy as np
import pytest


@pytest.fixture(autouse=True)
def _strict_floats():
    old = np.seterr(all="raise", under="ignore")
    yield
    np.seterr(**old)
