"""A jump of the frequency response is where it is not single-valued (issue 23 item 4): a fold of
the continued branch in the step's bracket, or up and down sweeps that differ there; and
``sweep="both"`` starts the down sweep where the up sweep ended."""

from __future__ import annotations

import numpy as np

from gearsym.numeric.sweeps import response as R
from gearsym.params import GearParams


def test_a_steep_single_valued_resonance_is_no_jump():
    """Permanent contact (f_av = 1, small f_e, k1 = 0): the model is linear, its response unique; on a
    coarse grid through the resonance u_p2p steps by far more than 15 % of its range."""
    values = [0.6, 0.8, 0.95, 1.0, 1.05, 1.2]
    r = R.frequency_response(GearParams(f_av=1.0, f_e=0.02, k1=0.0), "omega", values, sweep="both",
                             transient=200, record=8)
    up, down = (b for b in r.branches if b.kind in ("up", "down"))
    # the linear closed form: amplitude f_e w^2 / sqrt((1 - w^2)^2 + (2 xi w)^2), no contact loss
    w = np.asarray(up.values)
    amp = 0.02 * w**2 / np.sqrt((1 - w**2) ** 2 + (2 * 0.024 * w) ** 2)
    assert np.allclose(up.series("u_p2p"), 2 * amp, rtol=0.08)
    assert R.sweep_jumps(up.values, up.series("u_p2p"), "up")  # the old rule's candidates exist
    assert r.jumps() == []


def test_the_hysteresis_band_jumps_at_the_folds():
    """The paper's primary resonance (f_av = 0.08, f_e = 0.05) is double-valued between its two
    folds: each sweep jumps once, inside the bracket of a located fold of the continued branch."""
    r = R.frequency_response(GearParams(f_av=0.08, f_e=0.05), "omega", np.linspace(0.5, 0.9, 41),
                             sweep="both", continued=True, transient=200, record=16)
    folds = [e["value"] for e in r.folds()]
    jumps = r.jumps()
    assert sorted(e["sweep"] for e in jumps) == ["down", "up"] and len(folds) == 2
    for e in jumps:
        lo, hi = sorted(e["bracket"])
        assert any(lo <= f <= hi for f in folds), (e, folds)


def test_both_starts_the_down_sweep_where_the_up_sweep_ended(monkeypatch):
    from gearsym.numeric.sweeps import sweep as S

    calls = []
    real = S.bifurcation_sweep

    def spy(*a, **k):
        out = real(*a, **k)
        calls.append((k["sweep"], k["x0"], out))
        return out

    monkeypatch.setattr(S, "bifurcation_sweep", spy)
    R.frequency_response(GearParams(f_av=0.08, f_e=0.05), "omega", [0.6, 0.7, 0.8], sweep="both",
                         transient=50, record=4)
    (k1, x1, up), (k2, x2, _) = calls
    assert (k1, x1) == ("up", (0.0, 0.0)) and k2 == "down"
    assert x2 == tuple(float(v) for v in up.points[-1, -1]) and x2 != (0.0, 0.0)
