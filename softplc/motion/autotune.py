"""MRAT / MAAT: the M02AE's axis auto-tune (docs/motion.md "Auto-tune: MRAT and MAAT").

MRAT runs the tuning move with the servo loop open (MOTION-RM002H p315: "one or more
acceleration and deceleration ramps induced by applying fixed voltages to the servo's drive
output"), at each 1 ms encoder sample (`TuningMove.sample`):

1. accelerate: +V (TuningTorque % of the output limit, in the TuningDirection) until the
   velocity reaches TuningSpeed (TuneAccelerationTime); an axis that moves the other way instead
   (POLARITY_TRAVEL_IN) has its ServoPolarityBits set incorrectly: the move ends (TuneStatus 6);
2. run on at V to half the TuningTravelLimit: the mean velocity there, per volt, is the drive's
   speed scaling at the tuning speed (TuneSpeedScaling, mV per in/s = mV/KCPS at 1000 counts/in);
3. decelerate: -V until the velocity is back to 0 (TuneDecelerationTime); then the output is 0.

Rockwell's module does not publish how it turns these measurements into gains. softplc treats
the valve and cylinder as an external velocity servo drive (a voltage sets a flow, a flow a
speed) of first order: its time constant is the rise time to 63.2 % of the cruise's mean speed
(TuneRiseTime), its bandwidth 1 / (2π · TuneRiseTime) (TuneVelocityBandwidth). From there the
formulas are Rockwell's (1784-UM003A p347, MOTION-RM003I p260), with the ratios configurable:

    PositionServoBandwidth = position_ratio / Z² · TuneVelocityBandwidth      (0.25: Rockwell's maximum)
    integrator bandwidth   = integrator_ratio / Z² · PositionServoBandwidth   (0.25, CIP's rule; 0: Logix's
                                                                               velocity-drive MAAT, no I)

and MAAT sets the eq 31 gains so that the loop has that bandwidth: with S = TuneSpeedScaling
(V per in/s) and Ks = OutputScaling, the loop gain 4·Kp·Ks / S (1/s) is 2π·PositionServoBandwidth,
the PI zero Ki / Kp is 2π times the integrator bandwidth, and the velocity feedforward is 100 %
of the drive's speed scaling (Kvf/100 · Ks / 250 = S, eq 31's 1/250). Logix writes OutputScaling
and VFF = 100 % instead; softplc keeps the configured OutputScaling and puts the same volts per
in/s into VelocityFeedforwardGain: the servo output is identical (eq 31 scales every term by Ks),
and the gains read beside Table 10's directly. MaximumSpeed is the TuningSpeed,
MaximumAcceleration / MaximumDeceleration the TuneAcceleration / TuneDeceleration (M2-p309).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

# TuneStatus (1784-UM003A p370, the Logix enumeration)
TUNE_SUCCESS, TUNE_IN_PROGRESS, TUNE_ABORTED, TUNE_TIMEOUT, TUNE_DRIVE_FAULT, TUNE_TRAVEL_LIMIT = range(6)
TUNE_POLARITY, TUNE_MEASUREMENT, TUNE_CONFIGURATION = 6, 7, 8  # 6: axis polarity set incorrectly

#: the MRAT inputs (AXIS attributes, SSV and the project's `attributes:`); PositionServoBandwidth
#: is MRAT's output too, which an SSV may lower before MAAT ("softened", 1784-UM003A p347)
INPUTS: dict[str, float] = {
    "TuningTravelLimit": 3.0,  # in
    "TuningSpeed": 10.0,  # in/s
    "TuningTorque": 30.0,  # % of the output limit: 3 V of 10
    "TuningDirection": 0.0,  # 0 forward (extend), 1 reverse
    "DampingFactor": 0.8,  # Z; Logix's range 0.5-2.0 (MOTION-RM003I p260)
    "PositionServoBandwidth": 0.0,  # Hz
}
#: what MRAT measures (GSV), in order
RESULTS = ("TuneAccelerationTime", "TuneDecelerationTime", "TuneAcceleration", "TuneDeceleration",
           "TuneSpeedScaling", "TuneRiseTime", "TuneVelocityBandwidth")
VELOCITY_WINDOW = 4  # encoder samples (1 ms) a velocity is differenced over: 0.25 in/s per count
#: in (10 encoder counts): travel against the tuning direction, while accelerating, beyond which
#: the move ends with TUNE_POLARITY (a correctly polarized axis starting from rest shows no count back)
POLARITY_TRAVEL_IN = 0.01
_ACCEL, _CRUISE, _DECEL = range(3)


@dataclass(frozen=True)
class TuneSettings:
    travel_in: float
    speed_in_s: float
    volts: float  # signed: the direction
    damping: float
    timeout_s: float


def settings(gains: dict[str, float], output_limit_v: float, timeout_s: float) -> TuneSettings | None:
    """The MRAT inputs, or None if one is out of range (TuneStatus 8, configuration fault)."""
    travel, speed, torque = gains["TuningTravelLimit"], gains["TuningSpeed"], gains["TuningTorque"]
    direction, z = gains["TuningDirection"], gains["DampingFactor"]
    if not (travel > 0.0 and speed > 0.0 and 0.0 < torque <= 100.0 and direction in (0.0, 1.0) and 0.5 <= z <= 2.0):
        return None
    volts = torque / 100.0 * output_limit_v
    return TuneSettings(travel, speed, -volts if direction else volts, z, timeout_s)


class TuningMove:
    """The tuning move's state, fed one encoder sample per ms (`sample`)."""

    def __init__(self, s: TuneSettings, t0_s: float, x0_in: float):
        self.s, self.t0, self.x0 = s, t0_s, x0_in
        self.sign = 1.0 if s.volts > 0 else -1.0
        self.phase = _ACCEL
        self.window: deque[float] = deque([0.0], maxlen=VELOCITY_WINDOW + 1)  # travel of the last samples
        self.speeds: list[tuple[float, float]] = []  # (s since the step, in/s)
        self.accel_s = self.decel_s = self.v_decel0 = self.v_mean = self.rise_s = math.nan
        self.cruise0: tuple[float, float] = (0.0, 0.0)  # (t, travel) where the cruise starts
        self.decel0_s = 0.0

    def sample(self, t_s: float, x_in: float) -> tuple[float, int | None]:
        """(the output volts from now, None) while the move goes on; (0, TuneStatus) at its end."""
        s, t = self.s, t_s - self.t0
        d = self.sign * (x_in - self.x0)  # travel in the tuning direction
        w = self.window
        w.append(d)
        v = (d - w[0]) / ((len(w) - 1) * 1e-3)
        self.speeds.append((t, v))
        if t > s.timeout_s:
            return 0.0, TUNE_TIMEOUT
        if self.phase == _ACCEL:
            if d < -POLARITY_TRAVEL_IN:  # +V moves the axis the other way: the polarity is wrong
                return 0.0, TUNE_POLARITY
            if v >= s.speed_in_s:
                self.accel_s, self.phase, self.cruise0 = t, _CRUISE, (t, d)
            elif d >= s.travel_in / 2:  # the profile cannot complete within the limit (1784-UM003A p344)
                return 0.0, TUNE_TRAVEL_LIMIT
            return s.volts, None
        if self.phase == _CRUISE:
            if d < s.travel_in / 2:
                return s.volts, None
            t_c, d_c = self.cruise0
            self.v_mean = (d - d_c) / (t - t_c)
            # the rise time: from the step to 63.2 % of the cruise's mean speed
            self.rise_s = next((t_v for t_v, v_v in self.speeds if v_v >= (1.0 - math.exp(-1.0)) * self.v_mean), math.nan)
            if not (self.v_mean > 0.0 and self.rise_s > 0.0):
                return 0.0, TUNE_MEASUREMENT
            self.phase, self.decel0_s, self.v_decel0 = _DECEL, t, v
            return -s.volts, None
        if v <= 0.0:
            self.decel_s = t - self.decel0_s
            return 0.0, TUNE_SUCCESS if self.decel_s > 0.0 and self.v_decel0 > 0.0 else TUNE_MEASUREMENT
        if d > s.travel_in:
            return 0.0, TUNE_TRAVEL_LIMIT
        return -s.volts, None

    def results(self, position_ratio: float) -> dict[str, float]:
        """The measured attributes (RESULTS) and the PositionServoBandwidth, after TUNE_SUCCESS."""
        s, rise = self.s, self.rise_s
        bandwidth = 1.0 / (2.0 * math.pi * rise)
        return {
            "TuneAccelerationTime": self.accel_s,
            "TuneDecelerationTime": self.decel_s,
            "TuneAcceleration": s.speed_in_s / self.accel_s,
            "TuneDeceleration": self.v_decel0 / self.decel_s,
            "TuneSpeedScaling": 1000.0 * abs(s.volts) / self.v_mean,  # mV per in/s
            "TuneRiseTime": rise,
            "TuneVelocityBandwidth": bandwidth,
            "PositionServoBandwidth": position_ratio / s.damping**2 * bandwidth,
        }


def tuned_gains(results: dict[str, float], gains: dict[str, float], integrator_ratio: float) -> dict[str, float]:
    """MAAT: the AXIS attributes from the MRAT results and the current DampingFactor,
    PositionServoBandwidth and OutputScaling (formulas in the module docstring)."""
    volts_per_speed = results["TuneSpeedScaling"] / 1000.0
    ks, z = gains["OutputScaling"], gains["DampingFactor"]
    w_position = 2.0 * math.pi * gains["PositionServoBandwidth"]
    kp = w_position * volts_per_speed / (4.0 * ks)
    return {
        "PositionProportionalGain": kp,
        "PositionIntegralGain": kp * integrator_ratio / z**2 * w_position,
        "VelocityFeedforwardGain": 100.0 * 250.0 * volts_per_speed / ks,
        "MaximumSpeed": gains["TuningSpeed"],
        "MaximumAcceleration": results["TuneAcceleration"],
        "MaximumDeceleration": results["TuneDeceleration"],
    }
