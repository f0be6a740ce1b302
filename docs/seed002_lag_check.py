"""Why the seed 002 simulation gains oscillate on the rig: `python docs/seed002_lag_check.py` from the repo root.

A side check for README "Seed 002 experiment" (not part of `softplc experiment seed002`). The paper's
simulation gains (Kp 0.028, Ki 0.00285, Kd 0.0098; e in mm, u in V) stepping the rig from 0 to 200 mm:

1. an ideal loop: the exact position sampled every 1.3 ms (the paper's sampling time), u applied at
   once, on the plant alone (no sensor, no DAC), with the rig's 2 ms spool lag and with 0.1 ms;
2. softplc's loop (examples/seed002_pid.yaml: 1 ms task, the motion module's 1 ms position sensor)
   with spool lags of 2, 0.5 and 0.1 ms.

Neither changes the rig file or the controller; it only shows which lags the result depends on.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from softplc.apps.experiments.seed002 import build_controller, step_metrics
from softplc.motion.axis_vectors import COL, TRACE_COLUMNS
from softplc.plant import PneumaticPlant, load_plant_params

RIG = "plant/seed002_rig.yaml"
KP, KI, KD = 0.028, 0.00285, 0.0098
SHOWN = ("t90_s", "overshoot_mm", "final_error_mm", "final_ripple_mm", "settling_time_s")


def ideal(params, ts: float = 0.0013, seconds: float = 3.0) -> np.ndarray:
    plant = PneumaticPlant(params, x0_in=0.0)
    n = round(ts / params.dt_s)
    integ, e_prev, rows = 0.0, None, []
    for k in range(round(seconds / ts)):
        e = 200.0 - plant.x_in * 25.4
        e_prev = e if e_prev is None else e_prev
        integ += e * ts
        u = KP * e + KI * integ + KD * (e - e_prev) / ts
        e_prev = e
        plant.advance(max(-10.0, min(10.0, u)), n)
        rows.append(((k + 1) * n * params.dt_s, plant.x_in))
    trace = np.zeros((len(rows), len(TRACE_COLUMNS)))
    trace[:, [COL["t"], COL["x"]]] = rows
    return trace


def main() -> None:
    base = load_plant_params(RIG)
    for tau in (0.002, 0.0001):
        m = step_metrics(ideal(dataclasses.replace(base, spool_tau_s=tau)), 0.0, 200.0)
        print(f"ideal loop, 1.3 ms, spool lag {tau * 1e3:g} ms:", {k: m[k] for k in SHOWN})
    for tau in (0.002, 0.0005, 0.0001):
        ctl = build_controller("examples/seed002_pid.yaml", dataclasses.replace(base, spool_tau_s=tau), 0.0)
        ctl.run_for(3.0)
        m = step_metrics(ctl.module("M02AE").axis().trace(), 0.0, 200.0)
        print(f"softplc loop, spool lag {tau * 1e3:g} ms:", {k: m[k] for k in SHOWN})


if __name__ == "__main__":
    main()
