"""Response measures against independent truths: the linear closed form (k1 = 0), a harmonic-balance
solve of the linear time-periodic system (k1 != 0, written here, sharing nothing with the engine),
the mean mesh force = static load invariant, and jumps of up/down sweeps bracketing the folds."""

import math

import numpy as np
import pytest

from gearsym import GearParams
from gearsym.labels import COL_CODE
from gearsym.numeric.maps.orbits import find_periodic_orbit
from gearsym.numeric.sweeps.response import frequency_response, response_measures, sweep_jumps


def _closed_form(xi, omega, f_e, f_av):
    """Damped linear oscillator w'' + 2 xi w' + w = f_av + f_e w^2 cos(wt + phi), u = 1 + w."""
    A = f_e * omega**2 / math.hypot(1 - omega**2, 2 * xi * omega)
    mean = 1 + f_av
    return {"u_p2p": 2 * A, "u_rms": math.sqrt(mean**2 + A**2 / 2), "u_mean": mean,
            "force_max": f_av + A * math.hypot(1, 2 * xi * omega),
            "force_rms": math.sqrt(f_av**2 + A**2 * (1 + (2 * xi * omega) ** 2) / 2)}


@pytest.mark.parametrize("omega", [0.3, 0.8, 1.3, 2.2])
def test_linear_closed_form(omega):
    p = GearParams(xi=0.03, k1=0.0, f_av=0.6, f_e=0.04, omega=omega, phi=0.4)
    orb = find_periodic_orbit(p, guess=(1.6, 0.0), tol=1e-13)
    assert orb.converged and orb.motion == "no-impact"
    m = response_measures(p, orb.fixed_point)
    truth = _closed_form(0.03, omega, 0.04, 0.6)
    for key, val in truth.items():
        assert abs(getattr(m, key) - val) < 1e-10, (key, getattr(m, key), val)
    assert m.contact_fraction == pytest.approx(1.0, abs=1e-12)
    assert m.impacts_per_period == 0
    assert abs(m.dynamic_factor - truth["force_max"] / 0.6) < 1e-10


def _harmonic_balance(xi, k1, omega, f_e, f_av, phi, N=60):
    """Complex Fourier coefficients c_n (n = -N..N) of the periodic solution w = u - 1 of
    w'' + 2 xi w' + (1 + k1 cos wt) w = f_av + f_e w^2 cos(wt + phi)."""
    n = np.arange(-N, N + 1)
    A = np.diag(-(n * omega) ** 2 + 2j * xi * n * omega + 1).astype(complex)
    A += np.diag(np.full(2 * N, k1 / 2), 1) + np.diag(np.full(2 * N, k1 / 2), -1)
    g = np.zeros(2 * N + 1, complex)
    g[N] = f_av
    g[N + 1] = f_e * omega**2 * np.exp(1j * phi) / 2
    g[N - 1] = np.conj(g[N + 1])
    return n, np.linalg.solve(A, g), g


def _trig_extrema(n, c, omega):
    """Max and min of sum c_n exp(i n w t): a fine grid, then Newton on the derivative."""
    T = 2 * math.pi / omega
    t = np.linspace(0, T, 4001)

    def d(k, tt):
        return np.real(np.exp(1j * omega * np.outer(tt, n)) @ (c * (1j * n * omega) ** k))

    y = d(0, t)
    out = []
    for i in (int(np.argmax(y)), int(np.argmin(y))):
        tt = np.array([t[i]])
        for _ in range(30):
            tt = tt - d(1, tt) / d(2, tt)
        out.append(float(d(0, tt)[0]))
    return out


@pytest.mark.parametrize("omega", [0.45, 0.9, 1.6])
def test_linear_time_periodic_against_harmonic_balance(omega):
    xi, k1, f_e, f_av, phi = 0.024, 0.2, 0.03, 0.5, 0.7
    p = GearParams(xi=xi, k1=k1, f_av=f_av, f_e=f_e, omega=omega, phi=phi)
    orb = find_periodic_orbit(p, guess=(1.5, 0.0), tol=1e-13)
    assert orb.converged and orb.motion == "no-impact"
    m = response_measures(p, orb.fixed_point)
    n, c, g = _harmonic_balance(xi, k1, omega, f_e, f_av, phi)
    assert np.max(np.abs(c[:3])) < 1e-14 and np.max(np.abs(c[-3:])) < 1e-14  # converged series
    wmax, wmin = _trig_extrema(n, c, omega)
    assert abs(m.u_max - (1 + wmax)) < 1e-10
    assert abs(m.u_min - (1 + wmin)) < 1e-10
    d = c.copy()
    d[len(n) // 2] += 1.0  # u = 1 + w
    assert abs(m.u_rms - math.sqrt(np.sum(np.abs(d) ** 2))) < 1e-10  # Parseval
    F = g + (n * omega) ** 2 * c  # mesh force = forcing - u''
    assert abs(m.force_rms - math.sqrt(np.sum(np.abs(F) ** 2))) < 1e-10
    fmax, fmin = _trig_extrema(n, F, omega)
    assert abs(m.force_max - fmax) < 1e-10 and abs(m.force_min - fmin) < 1e-10


def test_impacting_orbit_invariants():
    """Mean mesh force equals the static load for any periodic motion (u'' has zero mean, the
    forcing's harmonic has zero mean); one drive-side impact per period on the P5.P1 orbit."""
    p = GearParams()
    orb = find_periodic_orbit(p)
    assert orb.mapping == "P5·P1"
    m = response_measures(p, orb.fixed_point, orb.period)
    assert abs(m.force_mean - p.f_av) < 1e-12
    assert m.impacts == {"dD21": 1.0, "dD23": 0.0}
    # contact time from the crossing times directly
    t_out, t_in = sorted(orb.crossings[:, 0])
    codes = orb.crossings[np.argsort(orb.crossings[:, 0]), COL_CODE]
    gap = (t_in - t_out) if codes[0] == 0 else p.period - (t_in - t_out)
    assert abs(m.contact_fraction - (1 - gap / p.period)) < 1e-12


def test_sweep_jumps_bracket():
    ev = sweep_jumps([1, 2, 3, 4, 5], [0, 0.1, 0.2, 2.0, 2.1], "down")
    assert [e["bracket"] for e in ev] == [[3.0, 4.0]]


def test_jumps_bracket_continued_folds():
    """Softening primary resonance: each jump of the up and of the down sweep lies between two
    consecutive sweep values that bracket a fold of the continued period-1 branch."""
    r = frequency_response(GearParams(f_e=FOLD_CASE["f_e"]), "omega",
                           np.linspace(*FOLD_CASE["range"], FOLD_CASE["num"]), sweep="both",
                           continued=True, transient=300, record=8, step=0.02)
    folds = [e["value"] for e in r.folds()]
    jumps = r.jumps()
    assert {e["sweep"] for e in jumps} == {"up", "down"}
    for e in jumps:
        lo, hi = sorted(e["bracket"])
        assert any(lo <= f <= hi for f in folds), (e, folds)


FOLD_CASE = {"f_e": 0.05, "range": (0.5, 0.9), "num": 41}
