"""Amplitude spectrum of the response u(t) over whole forcing periods (sub-harmonics of a PD cascade).

Over P recorded periods the response is sampled uniformly, N samples per period, and

    A_0 = mean(u),   A_k = (2 / (N P)) |sum_j (u_j - A_0) exp(-2 pi i j k / (N P))|   (k >= 1),

the amplitude of the harmonic at frequency k / P in units of omega (the forcing frequency).  A
period-n response has lines only at multiples of omega / n: the sub-harmonics omega / 2, omega / 4
... of a period-doubling cascade; with P a multiple of n there is no leakage.  Parseval:
A_0^2 + sum_k A_k^2 / 2 = mean(u^2) (up to the Nyquist term).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from ...params import GearParams
from ..engine.flow import simulate
from ...status import Status

#: Samples per forcing period of the spectrum (frequencies up to SAMPLES / 2 omega).
SAMPLES_PER_PERIOD = 256


@dataclass(frozen=True)
class Spectrum:
    """Amplitude spectrum of u: ``frequency`` (units of omega), ``amplitude`` (same units as u).

    ``period`` is the detected period of the Poincaré points (0: none), ``periods`` the number of
    forcing periods analysed; ``subharmonics`` the frequencies m / period (0 < m < period) that a
    period-``period`` response adds to the harmonics.
    """

    params: GearParams
    frequency: np.ndarray
    amplitude: np.ndarray
    period: int
    periods: int
    mapping: str

    @property
    def subharmonics(self) -> list[float]:
        """m / n for 0 < m < n (n the detected period): the lines a period-n response adds."""
        n = self.period
        return [m / n for m in range(1, n)] if n > 1 else []

    def amplitude_at(self, f: float) -> float:
        """The amplitude of the line nearest to frequency ``f`` (units of omega)."""
        return float(self.amplitude[int(np.argmin(np.abs(self.frequency - f)))])

    def to_dict(self, max_frequency: float = 4.0) -> dict:
        """The ``--json`` schema: the lines up to ``max_frequency`` and the detected period."""
        sel = self.frequency <= max_frequency
        return {"frequency_units": "omega", "periods": self.periods, "period": self.period,
                "mapping": self.mapping, "subharmonics": self.subharmonics,
                "frequency": self.frequency[sel].tolist(), "amplitude": self.amplitude[sel].tolist()}


def amplitude_spectrum(t, u, period: float) -> tuple[np.ndarray, np.ndarray]:
    """(frequency in units of 2 pi / period, amplitude) of u sampled uniformly at times ``t``.

    ``t`` must span a whole number of periods (endpoint excluded).

    >>> t = np.arange(400) * (2 * np.pi / 100)          # 4 periods of 2 pi, 100 samples each
    >>> f, a = amplitude_spectrum(t, 0.5 + 2 * np.cos(t) + 0.3 * np.sin(t / 2), 2 * np.pi)
    >>> [round(float(a[np.argmin(abs(f - x))]), 12) for x in (0, 0.5, 1)]
    [0.5, 0.3, 2.0]
    """
    t = np.asarray(t, dtype=float)
    u = np.asarray(u, dtype=float)
    m = u.size
    if m < 4:
        raise InputError(f"a spectrum needs at least 4 samples, got {m}")
    span = (t[1] - t[0]) * m / period
    mean = float(u.mean())
    c = np.fft.rfft(u - mean)
    amp = 2.0 * np.abs(c) / m
    amp[0] = abs(mean)
    if m % 2 == 0:
        amp[-1] /= 2.0
    return np.arange(amp.size) / span, amp


def response_spectrum(params: GearParams, x0=(0.0, 0.0), *, transient: int = 300, periods: int = 64,
                      theta: float = 0.0) -> Spectrum:
    """The amplitude spectrum of u(t) over ``periods`` forcing periods after ``transient``.

    The trajectory is the one :func:`gearsym.numeric.engine.flow.simulate` integrates (exact
    switching); its dense output is interpolated onto ``SAMPLES_PER_PERIOD`` uniform samples per
    period (the dense steps are at least as fine, so the interpolation error is far below the
    lines shown).

    >>> s = response_spectrum(GearParams(f_av=0.078), periods=32)
    >>> s.period, s.amplitude_at(0.5) > 1e-2, s.amplitude_at(0.25) < 1e-4
    (2, True, True)
    """
    tr = simulate(params, x0, transient=transient, periods=periods, theta=theta,
                  samples_per_period=SAMPLES_PER_PERIOD)
    if not Status.from_label(tr.status).state_valid:
        raise InputError(f"the trajectory did not finish ({tr.status}); no spectrum")
    T = params.period
    t0 = theta / params.omega + transient * T
    n = SAMPLES_PER_PERIOD * periods
    t = t0 + np.arange(n) * (T / SAMPLES_PER_PERIOD)
    s = tr.samples
    u = np.interp(t, s[:, 0], s[:, 1])
    f, a = amplitude_spectrum(t, u, T)
    return Spectrum(params=params, frequency=f, amplitude=a, period=tr.period, periods=periods,
                    mapping=tr.mapping)
