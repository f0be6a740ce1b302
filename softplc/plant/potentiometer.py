"""A position sensor read by an A/D converter: a linear potentiometer (seed 001) or any analog
position sensor (seed 002's, through a 12-bit ADC).

The converter samples every `sample_period` (s); a reading is the position at the latest
conversion instant plus Gaussian noise of standard deviation `noise` (in), quantized to
`adc_bits` over `range` (0 counts at x = 0, 2^bits - 1 at x = range) and clamped to the
converter's span, then held until the next conversion (no interpolation: what a PLC or PC reads
from an analog input card).

The noise of conversion k is a function of (seed, k) only - a counter-based hash (integer mixing
kept under 2^62, exact in Python and in numba) turned normal by Box-Muller - so a reading depends
on the seed, the instant and the position, never on how a run is chunked.

One model, two users (as `encoder`): `pot_step` works on the sensor slots of a state vector from
`base` on, one plant step at a time, with its numbers in the plant's parameter vector (`POT_*`,
`vectors.pack_params`); the M02AE's co-simulation kernel runs it on an axis whose plant file
names a potentiometer, and `Potentiometer` wraps it for a rig module.
"""

from __future__ import annotations

import math

from softplc.core.numeric import jitable, round_half_away
from softplc.plant.encoder import POS_IN
from softplc.plant.params import PlantParams
from softplc.plant.vectors import (
    POT_FULL_SCALE,
    POT_IN_PER_COUNT,
    POT_NOISE_IN,
    POT_SEED,
    POT_STEPS,
    pack_params,
)

_M31 = 2147483648  # 2^31: every product below stays under 2^62


@jitable
def _mix(h: int) -> int:
    """A 31-bit integer hash (xorshift-multiply rounds)."""
    h = (h ^ (h >> 16)) % _M31
    h = (h * 73244475) % _M31
    h = (h ^ (h >> 15)) % _M31
    h = (h * 1911520717) % _M31
    return (h ^ (h >> 16)) % _M31


@jitable
def normal_noise(seed: int, k: int) -> float:
    """A standard normal number for conversion k of the sensor seeded `seed` (Box-Muller)."""
    h1 = _mix((seed * 1000003 + 2 * k) % _M31)
    h2 = _mix((seed * 1000003 + 2 * k + 1 + h1) % _M31)
    u1 = (h1 + 0.5) / _M31
    u2 = (h2 + 0.5) / _M31
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@jitable
def pot_counts(x_in: float, k: int, p) -> float:
    """The counts of conversion k of position x_in (in)."""
    noise = 0.0
    if p[POT_NOISE_IN] > 0.0:
        noise = p[POT_NOISE_IN] * normal_noise(int(p[POT_SEED]), k)
    raw = (x_in + noise) / p[POT_IN_PER_COUNT]
    if not (raw > 0.0):  # also NaN: the converter's bottom
        return 0.0
    return min(round_half_away(raw), p[POT_FULL_SCALE])


@jitable
def pot_reset(S, base: int, x0_in: float, n0: int, p) -> None:
    """The sensor at rest at x0_in, holding the conversion at or before plant step n0."""
    S[base + POS_IN] = pot_counts(x0_in, n0 // int(p[POT_STEPS]), p) * p[POT_IN_PER_COUNT]


@jitable
def pot_step(S, base: int, x_in: float, n: int, p) -> None:
    """Plant step n (`x_in`: the position after it): a conversion every POT_STEPS steps."""
    steps = int(p[POT_STEPS])
    if n % steps == 0:
        S[base + POS_IN] = pot_counts(x_in, n // steps, p) * p[POT_IN_PER_COUNT]


class Potentiometer:
    """The A/D sensor of a plant file's `sensor: {model: potentiometer}` (module doc)."""

    def __init__(self, params: PlantParams):
        if params.sensor_model != "potentiometer":
            raise ValueError(f"the plant file's sensor is '{params.sensor_model}', not a potentiometer")
        self._p = pack_params(params, params.stroke_in)
        self.full_scale = int(self._p[POT_FULL_SCALE])
        self.sample_ns = round(params.pot_sample_period_s * 1e9)

    @property
    def in_per_count(self) -> float:
        return float(self._p[POT_IN_PER_COUNT])

    def last_sample_ns(self, t_ns: int) -> int:
        """The latest conversion instant at or before t_ns."""
        return t_ns - t_ns % self.sample_ns

    def counts(self, x_in: float, sample_ns: int) -> int:
        """The reading of the conversion at `sample_ns` (a conversion instant) of position x_in."""
        return int(pot_counts(x_in, sample_ns // self.sample_ns, self._p))
