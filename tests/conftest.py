"""Shared test configuration: floating-point faults raise (DESIGN.md section 4.9)."""

import numpy as np
import pytest


@pytest.fixture(autouse=True)
def _strict_floats():
    old = np.seterr(all="raise", under="ignore")
    yield
    np.seterr(**old)
