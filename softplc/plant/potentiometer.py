"""A linear potentiometer read by an A/D converter (seed 001's position feedback).

The converter samples the wiper every `sample_period` (s); a reading is the position at the
latest conversion instant plus Gaussian noise of standard deviation `noise` (in), quantized to
`adc_bits` over `range` (0 counts at x = 0, 2^bits - 1 at x = range) and clamped to the
converter's span. The noise of conversion k is drawn from a generator seeded with (seed, k), so a
reading depends only on the seed, the instant and the position: the same run gives the same
readings whatever the chunks it is advanced in.
"""

from __future__ import annotations

import math

import numpy as np

from softplc.plant.params import PlantParams


class Potentiometer:
    """Counts of a linear potentiometer (module doc), from a plant file's `sensor` section."""

    def __init__(self, params: PlantParams):
        if params.sensor_model != "potentiometer":
            raise ValueError(f"the plant file's sensor is '{params.sensor_model}', not a potentiometer")
        self.range_in = params.pot_range_in
        self.full_scale = (1 << params.pot_adc_bits) - 1
        self.noise_in = params.pot_noise_in
        self.sample_ns = round(params.pot_sample_period_s * 1e9)
        self.seed = params.pot_seed

    @property
    def in_per_count(self) -> float:
        return self.range_in / self.full_scale

    def last_sample_ns(self, t_ns: int) -> int:
        """The latest conversion instant at or before t_ns."""
        return t_ns - t_ns % self.sample_ns

    def counts(self, x_in: float, sample_ns: int) -> int:
        """The reading of the conversion at `sample_ns` (a conversion instant) of position x_in."""
        noise = 0.0
        if self.noise_in > 0.0:
            k = sample_ns // self.sample_ns
            noise = self.noise_in * float(np.random.default_rng((self.seed, k)).standard_normal())
        raw = (x_in + noise) / self.in_per_count
        if not math.isfinite(raw):
            return 0
        return min(max(round(raw), 0), self.full_scale)
