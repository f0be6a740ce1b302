"""The seed 001 experiment's fixed protocol and the paper's numbers (Thomas, Maul, Jayawiyanto 2005).

Kept apart from the runner so the report and the tests read the same constants.
"""

from __future__ import annotations

PROJECT = "examples/seed001_pwm.yaml"
PROGRAM = "PD"
RIG = "Rig"
INTERFACE_TAGS = ("CmdMm", "DcMinExtend", "DcMinRetract", "BandMm")

KG_PER_LB_S2_IN = 175.1268  # 1 lb*s^2/in = 4.44822 N / 0.0254 m/s^2
PA_PER_PSI = 6894.757
BASE_MASS_KG = 0.20  # the rig file's moving mass without load (piston and rod, derived there)
LOAD_KG = 1.64  # the inertial load (Apparatus section, Table 3)

# Experimental Conditions: blind-end gauge pressure -> the rod-end setting that balances it
PRESSURES_KPA = {207: 227, 310: 339, 414: 453}
TARGETS_MM = (10.0, 50.0, 90.0)
EXTEND_FROM_MM = 0.0  # extension from full retraction (Figs 5-7, 9-11)
RETRACT_FROM_MM = 100.0  # retraction from 100 mm (Fig 8: "from 100 mm to 10 mm")
DURATION_S = 8.0  # "ending approximately 8 seconds after the step command"
FINAL_SAMPLES = 12  # "averaging the last 12 data points in a record"
SAMPLE_S = 1.0 / 12.0  # the controller's update (Table 2), the data points' spacing taken here
CYCLE_WINDOW_S = 2.0  # the limit-cycle amplitude: peak-to-peak over the last 2 s
BAND_MM = 0.1  # Table 2 tolerance band

# Table 8: DC_MIN (%) by blind-end pressure and payload; the vertical rig's two values
DC_MIN = {(207, 0.0): 50.0, (310, 0.0): 37.5, (414, 0.0): 30.0,
          (207, LOAD_KG): 50.0, (310, LOAD_KG): 41.0, (414, LOAD_KG): 32.0}
# Vertical: "The pressure in the blind end of the cylinder was set at 207 kPa. The pressure in the
# rod end was increased from 340 kPa to 370 kPa to account for the added weight". Table 8's
# vertical row is at 310 kPa, and 340 kPa is the horizontal balance of 310 kPa (339), 370 kPa
# that plus the 1.84 kg weight over the rod-side area (+34 kPa): the vertical runs are taken at
# 310/370 kPa, the "207" of the text read as a slip.
VERTICAL_KPA = (310, 370)
VERTICAL_DC_MIN = {"down": 25.0, "up": 36.0}  # extending = down (payload below), retracting = up
# The DC_MIN sweep (the limit cycle vs the sluggish response): no load, each pressure, all six
# moves of Tables 4-5 at each DC_MIN (one move alone is too chaotic a measure: stick-slip)
SWEEP_DC_MIN = (0.0, 20.0, 27.5, 30.0, 35.0, 37.5, 40.0, 50.0, 60.0, 80.0, 100.0)  # with Table 8's 30, 37.5, 50

# The paper's final errors (mm), Tables 4-7; the tables' column heads print 103/207/310 kPa,
# the text's pressures are 207/310/414 kPa: the columns are taken in that order.
PAPER_EXTEND_NO_LOAD = {10.0: (-0.01, 0.04, 0.10), 50.0: (-0.09, 0.03, -0.12), 90.0: (0.01, 0.11, -0.19)}
PAPER_RETRACT_NO_LOAD = {10.0: (-0.05, 0.00, 0.15), 50.0: (-0.04, 0.06, -0.03), 90.0: (-0.07, 0.03, 0.05)}
PAPER_EXTEND_LOAD = {10.0: (0.06, -0.14, -0.18), 50.0: (-0.10, -0.06, -0.02), 90.0: (-0.02, -0.10, -0.07)}
PAPER_RETRACT_LOAD = {10.0: (-0.09, -0.17, 0.05), 50.0: (0.09, 0.03, 0.05), 90.0: (0.02, 0.00, -0.08)}
PAPER_VERTICAL = {10.0: (-0.10, -0.15), 50.0: (-0.36, -0.00), 90.0: (0.10, 0.03)}  # (down, up)
PAPER_STIFFNESS_N_MM = {207: 4.66, 310: 6.98, 414: 9.32}  # eq 10, mid-stroke
