"""Anti-aliasing FIR filter for series stored every k wave steps (designed here, applied in the kernel).

Stored rate fs = 1/(k dt), Nyquist fN = fs/2.  A linear-phase (symmetric, odd length 2 half + 1)
Kaiser-window low-pass with pass band 0 .. PASS_FRACTION fN and stop band >= fN attenuated by at
least STOP_DB: sample m of the stored series is sum_i taps[i] x[n_m + half - i], centred on its
own node n_m, with x = 0 before t = 0 (the system is at rest).  k = 1 stores the nodes unfiltered.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PASS_FRACTION = 0.8     # pass band edge / stored Nyquist
STOP_DB = 80.0          # required stop-band attenuation (dB)
DESIGN_DB = 86.0        # Kaiser design target (margin over STOP_DB)


@dataclass(frozen=True)
class DecimationFilter:
    """Taps (sum 1) and the verified response of the filter for decimation factor `every`."""

    every: int
    taps: np.ndarray
    passband_hz: float       # pass band edge (Hz)
    stopband_hz: float       # stop band edge = stored Nyquist (Hz)
    passband_ripple: float   # max |H - 1| on 0 .. passband_hz (measured on a dense grid)
    stopband_db: float       # min attenuation on stopband_hz .. 1/(2 dt) (dB, measured)

    @property
    def half(self) -> int:
        return (len(self.taps) - 1) // 2


def response(taps: np.ndarray, f_over_nyq: np.ndarray) -> np.ndarray:
    """|H| of a symmetric FIR at frequencies given as fractions of the step's Nyquist 1/(2 dt)."""
    n = np.arange(len(taps)) - (len(taps) - 1) / 2
    return np.abs(np.cos(np.pi * np.outer(f_over_nyq, n)) @ taps)


def design(every: int, dt: float) -> DecimationFilter:
    """The filter for storing every `every`-th node of a run with step dt (s)."""
    from scipy import signal

    if int(every) != every or every < 1:
        raise ValueError(f"series.every = {every!r} must be an integer >= 1")
    every = int(every)
    f_nyq_step = 0.5 / dt
    stop_hz = f_nyq_step / every
    pass_hz = PASS_FRACTION * stop_hz
    if every == 1:
        return DecimationFilter(1, np.ones(1), pass_hz, stop_hz, 0.0, np.inf)
    width = (stop_hz - pass_hz) / f_nyq_step
    numtaps, beta = signal.kaiserord(DESIGN_DB, width)
    numtaps += 1 - numtaps % 2                      # odd: a centred type-I filter
    while True:
        taps = signal.firwin(numtaps, 0.5 * (pass_hz + stop_hz) / f_nyq_step, window=("kaiser", beta))
        taps /= taps.sum()
        n_grid = 1 << int(np.ceil(np.log2(32 * numtaps)))
        w, H = signal.freqz(taps, worN=n_grid)
        f = w / np.pi                                   # fraction of the step's Nyquist
        ripple = float(np.max(np.abs(np.abs(H[f <= pass_hz / f_nyq_step]) - 1.0)))
        att = float(-20 * np.log10(np.max(np.abs(H[f >= stop_hz / f_nyq_step]))))
        if att >= STOP_DB and ripple <= 1e-3:
            return DecimationFilter(every, taps, pass_hz, stop_hz, ripple, att)
        numtaps += 2 * max(1, numtaps // 20)
