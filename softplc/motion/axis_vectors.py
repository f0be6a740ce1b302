"""Flat float64 layouts of one servo axis for the co-simulation kernel.

One state vector `S` holds everything that changes - the plant state first (so the plant's
`euler_step` works on it unchanged), then the encoder, the coarse and fine command, the servo
loop and the gains SSV writes; one parameter vector `P` holds the plant parameters first
(`plant.vectors.pack_params`), then the axis timing and the servo polarity's signs (written with
ServoPolarityBits, outside the kernel). Names say the unit.
"""

from __future__ import annotations

from softplc.plant import encoder
from softplc.plant.vectors import PARAM_SIZE as PLANT_PARAM_SIZE
from softplc.plant.vectors import STATE_SIZE as PLANT_STATE_SIZE

# ---- state vector S (plant state in slots 0..PLANT_STATE_SIZE-1: x, dx, P1, P2, spool, z, h) ----
ENC = PLANT_STATE_SIZE  # the encoder's slots (plant.encoder) start here
ENC_POS_IN = ENC + encoder.POS_IN  # its output: the feedback position
(
    X_CMD_IN, V_CMD_IN_S,                        # fine command at the last servo update
    C_X_PREV_IN, C_V_PREV_IN_S, C_X_NEXT_IN, C_V_NEXT_IN_S,  # coarse samples around now
    SEG_CURSOR,                                  # index of the current plan segment
    ERR_INT_IN_S, V_FILT_V, V_OUT_V,             # integrator, filtered PI+FF output, DAC output
    MODE, DIRECT_V,                              # MODE_* below; MDO's output volts
    POS_ERR_IN, FAULT,                           # last position error; FAULT_* below
    STOP_HITS, AT_STOP,                          # hard-stop arrivals; 1 while against a stop
    RING_POS,                                    # next write index of the feedback ring
    Q1_SCFM, Q2_SCFM,                            # chamber flows during the last plant step
    KP, KI, KVF, KS, OFFSET_V, FRICTION_V, FILTER_ALPHA, PE_TOL_IN,
    STATE_END,
) = range(ENC + encoder.ENCODER_STATE_SIZE, ENC + encoder.ENCODER_STATE_SIZE + 28)
STATE_SIZE = STATE_END

MODE_OFF, MODE_DIRECT, MODE_SERVO = 0.0, 1.0, 2.0
FAULT_NONE, FAULT_POSITION_ERROR, FAULT_OVERTRAVEL = 0.0, 1.0, 2.0

# ---- parameter vector P (plant parameters in slots 0..PLANT_PARAM_SIZE-1) ----
(
    DT_S,             # plant step (50 µs)
    SUBSTEPS,         # Euler substeps per plant step (plant `integration.substeps`)
    SERVO_STEPS,      # plant steps per servo update (200 µs / 50 µs = 4)
    ENC_STEPS,        # plant steps per encoder update (1 ms / 50 µs = 20)
    COARSE_STEPS,     # plant steps per coarse update (a multiple of SERVO_STEPS)
    SAMPLE_STEPS,     # plant steps per trace sample (1 ms)
    COUNTS_PER_IN,    # encoder counts per inch (1000)
    DAC_LSB_V,        # 20 V / 2^16; 0 = ideal output
    OUT_LIMIT_V,      # ±10 V
    REPORT_DELAY_UPDATES,  # servo updates between the feedback and the position the PLC sees
    VEL_WINDOW_UPDATES,    # servo updates over which ActualVelocity is differenced
    OVERTRAVEL_FAULTS,     # 1: arriving at a hard stop with the drive enabled faults the axis
    FEEDBACK_SIGN,         # -1: ServoPolarityBits bit 0, the encoder's counts inverted; else 1
    SERVO_SIGN,            # -1: ServoPolarityBits bit 1, the servo output voltage inverted; else 1
    PARAM_END,
) = range(PLANT_PARAM_SIZE, PLANT_PARAM_SIZE + 15)
PARAM_SIZE = PARAM_END

# ---- the trace: one row per sample (`trace.py`); this is the one place that orders its columns ----
#: t (s), x (in), dx (in/s), x_com (in), dx_com (in/s), P1, P2 (psia), Q1, Q2 (SCFM, into chambers
#: 1 and 2), V_com (servo output, V), x_plc (in, the position as the controller sees it)
TRACE_COLUMNS = ("t", "x", "dx", "x_com", "dx_com", "P1", "P2", "Q1", "Q2", "V_com", "x_plc")
TRACE_WIDTH = len(TRACE_COLUMNS)
COL = {name: i for i, name in enumerate(TRACE_COLUMNS)}
TR_T, TR_X, TR_DX, TR_X_COM, TR_DX_COM = COL["t"], COL["x"], COL["dx"], COL["x_com"], COL["dx_com"]
TR_P1, TR_P2, TR_Q1, TR_Q2, TR_V_COM, TR_X_PLC = COL["P1"], COL["P2"], COL["Q1"], COL["Q2"], COL["V_com"], COL["x_plc"]
