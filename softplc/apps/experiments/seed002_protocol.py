"""The seed 002 experiment's protocol (Tran group, "PID Control for a Pneumatic Servo System",
§4): the controller project, gain sets, cases and metric choices the runner (`seed002`) and its
report (`seed002_report`) share.
"""

from __future__ import annotations

PROJECT = "examples/seed002_pid.yaml"
#: the plant each gain set is run on without --plant: the simulation gains on the paper's own
#: simulation model (static valves, exact position: §4.1), the experimental ones on the rig file
#: the project names (its valve lag and 12-bit ADC: §2.1, §4.2)
PAPER_MODEL = "plant/seed002_paper_model.yaml"
PROGRAM = "PID"
TASK = "PidTask"
INTERFACE_TAGS = ("PidGainSet", "PidSetpointMm", "PidKp", "PidKi", "PidKd")

#: the paper's gain sets (§4.1 simulation, §4.2 experiment): Kp V/mm, Ki V/(mm*s), Kd V/(mm/s)
GAINS = {"simulation": (0.028, 0.00285, 0.0098), "experimental": (0.018, 0.0025, 0.000125)}
GAIN_SET_TAG = {"simulation": 1, "experimental": 2}  # PidGainSet
X0_MM = {"simulation": 0.0, "experimental": 20.0}   # Fig 4 starts at 0 m, Fig 5 at 0.02 m
TARGET_MM = 200.0
PAPER_MOVE_MM = 200.0      # "0.1 % of the maximum moving distance" (0.2 m): the % base
BASE_LOAD_KG, BASE_SUPPLY_BAR = 0.5, 5.0
LOADS_KG = (0.5, 2.5, 5.0)        # Fig 6
SUPPLIES_BAR = (3.0, 4.0, 6.0)    # Fig 7 (and the base 5 bar)
DURATION_S = 3.0
BAND_FRACTION = 0.02              # settling band: 2 % of the move (3.6-4 mm)
FINAL_WINDOW_S = 0.2              # final error and ripple: the run's last 0.2 s
KG_PER_LB_S2_IN = 4.4482216152605 / 0.0254   # 1 lb*s^2/in = 175.127 kg
PA_PER_PSI = 6894.757293168

RESULT_KEYS = ("gains", "kp", "ki", "kd", "load_kg", "supply_bar", "x0_mm", "target_mm", "final_error_mm",
               "final_error_pct", "overshoot_mm", "rise_time_s", "time_to_band_s", "settling_time_s")
