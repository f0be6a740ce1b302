"""Flat float64 layouts shared by the numeric kernel: the parameter vector and the state vector.

The kernel (valve.py, cylinder.py, kernel.py) works on plain numpy arrays so numba can compile
it; these integer constants name the slots.  `pack_params` is the only place that turns a
`PlantParams` into that vector, applying the two 6.3 correction switches on the way.
"""

from __future__ import annotations

import numpy as np

from softplc.plant.params import PlantParams
from softplc.plant.valve_curves import FLOW_CURVES

# ---- state vector ----
X, DX, P1, P2, SPOOL = range(5)  # in, in/s, psia, psia, V (spool in volts of steady command)
# LuGre friction (appended; 0 and unused for the other models): bristle deflection z (in) and the
# dimensionless lubricant film thickness h (seed 002 eqs 11, 13). Both are 0 in the rest state.
Z_BRISTLE, FILM = 5, 6
# Solenoid valves (valve model solenoid_fill_exhaust, seed 001; 0 and unused otherwise), three
# slots each, valve j = SOL_FILL_BLIND, SOL_FILL_ROD, SOL_EXHAUST: the coil command (0/1, an input
# the rig module writes), the coil current (fraction of its steady value), the armature (1 pulled
# in, 0 released) and the flow opening (0..1).
SOL_FILL_BLIND, SOL_FILL_ROD, SOL_EXHAUST = 0, 1, 2
SOL_COIL, SOL_CURRENT, SOL_ARMATURE, SOL_OPEN = 7, 10, 13, 16
STATE_SIZE = 19

# ---- friction models (the FRICTION_MODEL parameter) ----
FRICTION_SIM8, FRICTION_STRIBECK, FRICTION_LUGRE = 0.0, 1.0, 2.0
FRICTION_MODELS = {"sim8": FRICTION_SIM8, "stribeck": FRICTION_STRIBECK, "lugre": FRICTION_LUGRE}

# ---- valve models (the VALVE_MODEL parameter) ----
VALVE_MPYE5, VALVE_PAIR_3_2, VALVE_SOLENOID = 0.0, 1.0, 2.0
VALVE_MODELS = {"mpye5": VALVE_MPYE5, "proportional_3_2_pair": VALVE_PAIR_3_2,
                "solenoid_fill_exhaust": VALVE_SOLENOID}

# ---- the MPYE-5's law near null (the NULL_MODEL parameter) ----
NULL_SIM8, NULL_OVERLAP_LEAKAGE = 0.0, 1.0
NULL_MODELS = {"sim8": NULL_SIM8, "overlap_leakage": NULL_OVERLAP_LEAKAGE}

# ---- position sensors (the SENSOR_MODEL parameter) ----
SENSOR_ENCODER, SENSOR_POTENTIOMETER = 0.0, 1.0
SENSOR_MODELS = {"encoder": SENSOR_ENCODER, "potentiometer": SENSOR_POTENTIOMETER}

# ---- parameter vector ----
(
    P_ATM, P_SUPPLY, TEMP, GRAV, KAPPA, R_GAS,
    A1, A2, A_ROD, STROKE, STOP, VX1, VX2,
    MASS, VISCOUS, F_STAT, F_DYN, V_STICK,
    TAU_SPOOL, SPOOL_LIMIT, CV_MIN,
    S2B_OFF, S2B_LIN, S2B_QUAD,
    B2E_OFF, B2E_LIN, B2E_QUAD,
    S2R_OFF, S2R_LIN, S2R_QUAD,
    R2E_OFF, R2E_LIN, R2E_QUAD,
    BLIND_EXH_EDGE, BLIND_SUP_EDGE, ROD_SUP_EDGE, ROD_EXH_EDGE,
    LOSS_SUPPLY, LOSS_EXHAUST, LOSS_CHAMBER,
    ISA_C, SCFM_PER_MASS, FLOW_FACTOR,
    # friction family (appended; docs/plant.md "Friction models"); unused slots are 0
    FRICTION_MODEL,            # FRICTION_SIM8 / FRICTION_STRIBECK / FRICTION_LUGRE
    V_STRIBECK, STRIBECK_EXP,  # Stribeck velocity (in/s) and exponent n (2 for `stribeck`)
    SIGMA0, SIGMA1,            # LuGre bristle stiffness (lb/in) and damping (lb*s/in)
    MASS_LUGRE,                # M + sigma2*T (lb*s^2/in): eq 10's sigma2*T*dv/dt is an added mass
    FILM_MAX, V_FILM,          # h_ss at |v| >= v_b, = 1 - Fc/Fs (eq 16); v_b (in/s)
    TAU_HP, TAU_HN, TAU_H0,    # film time constants (s): acceleration, deceleration, dwell (eq 14)
    # valve family and load orientation (appended; docs/plant.md "Valve models"); unused slots are 0
    VALVE_MODEL,               # VALVE_MPYE5 / VALVE_PAIR_3_2
    GRAV_EFFECTIVE,            # g*sin(inclination) (in/s^2), exactly GRAV at 90 deg (the weight term)
    PAIR_CENTRE,               # 3/2 pair: u1 = centre + u, u2 = centre - u (V, seed 002 eq 19)
    PAIR_U_MIN, PAIR_U_MAX,    # 3/2 pair: the valve signal range u1, u2 are clamped to (V)
    PAIR_DEAD_LO, PAIR_DEAD_HI,  # 3/2 pair: u_n, u_m, the dead zone (V)
    PAIR_GAIN_SUPPLY, PAIR_GAIN_EXHAUST,  # 3/2 pair: K_V1, K_V2 (in^2/V, eq 1)
    ORIFICE_CRITICAL, ORIFICE_CHOKED,  # 3/2 pair, solenoids: critical pressure ratio, choked flow factor (seed 002 eqs 2-3)
    # solenoid valves (appended; docs/plant.md "Valve models"); unused slots are 0
    SOL_REG_BLIND, SOL_REG_ROD,  # regulator pressures behind the blind- and rod-end fill valves (psia)
    SOL_FILL_AREA, SOL_EXHAUST_AREA,  # effective flow areas of a fill valve and the exhaust valve (in^2)
    SOL_TAU_COIL, SOL_TAU_TRAVEL,  # coil current and armature travel time constants (s)
    SOL_PULL_IN, SOL_DROP_OUT,  # armature pull-in and drop-out current (fractions of steady current)
    POLYTROPIC,                # the chambers' polytropic index n (eqs 28-29; = KAPPA unless given)
    # position sensor (appended; docs/plant.md "Sensors"); unused slots are 0
    SENSOR_MODEL,              # SENSOR_ENCODER / SENSOR_POTENTIOMETER
    POT_STEPS,                 # plant steps per A/D conversion
    POT_IN_PER_COUNT, POT_FULL_SCALE,  # the A/D's step (in) and top count (2^bits - 1)
    POT_NOISE_IN, POT_SEED,    # the reading's noise (in rms) and its seed
    # the MPYE-5 near null (appended; docs/plant.md "Valve near null"); unused slots are 0
    NULL_MODEL,                # NULL_SIM8 / NULL_OVERLAP_LEAKAGE
    OPENING_WIDTH, LAND_LEAKAGE, NULL_OFFSET,  # overlap_leakage: edge width (V), closed-path Cv, null (V)
    # the 3/2 pair as one spool with a flow curve (appended; docs/plant.md "Valve flow curves")
    PAIR_FLOW_CURVE,           # 0: the linear law; else the curve's index in plant.valve_curves.FLOW_CURVES
    PARAM_SIZE,
) = range(86)

IN2_PER_M2 = 1.0 / 0.0254 ** 2
MM2_PER_IN2 = 25.4 ** 2


def pack_params(p: PlantParams, stop_in: float) -> np.ndarray:
    """The kernel's parameter vector; `stop_in` is the extension hard stop (stroke or 4.6 in)."""
    v = np.zeros(PARAM_SIZE)
    v[P_ATM], v[P_SUPPLY], v[TEMP], v[GRAV] = (
        p.p_atm_psia, p.p_supply_psia, p.temperature_r, p.gravity_in_s2)
    v[KAPPA], v[R_GAS] = p.specific_heat_ratio, p.gas_constant_in2_s2r
    v[POLYTROPIC] = p.chamber_polytropic_index
    v[SENSOR_MODEL] = SENSOR_MODELS[p.sensor_model]
    if p.sensor_model == "potentiometer":
        v[POT_STEPS] = max(1, round(p.pot_sample_period_s / p.dt_s))
        v[POT_FULL_SCALE] = float((1 << p.pot_adc_bits) - 1)
        v[POT_IN_PER_COUNT] = p.pot_range_in / v[POT_FULL_SCALE]
        v[POT_NOISE_IN], v[POT_SEED] = p.pot_noise_in, float(p.pot_seed)
    v[A1], v[A2], v[A_ROD] = p.area_blind_in2, p.area_rod_side_in2, p.area_rod_in2
    v[STROKE], v[STOP] = p.stroke_in, stop_in
    v[VX1], v[VX2] = p.dead_volume_blind_in3, p.dead_volume_rod_in3
    v[MASS], v[VISCOUS] = p.mass_lb_s2_in, p.viscous_lb_s_in
    v[F_STAT], v[F_DYN] = p.effective_stiction_lb, p.effective_coulomb_lb
    v[V_STICK] = p.stick_velocity_in_s
    v[TAU_SPOOL], v[SPOOL_LIMIT], v[CV_MIN] = p.spool_tau_s, p.spool_limit_v, p.cv_min
    for base, path in ((S2B_OFF, p.supply_to_blind), (B2E_OFF, p.blind_to_exhaust),
                       (S2R_OFF, p.supply_to_rod), (R2E_OFF, p.rod_to_exhaust)):
        v[base], v[base + 1], v[base + 2] = path.offset_v, path.linear_per_v, path.quadratic_per_v2
    v[BLIND_EXH_EDGE], v[BLIND_SUP_EDGE] = p.blind_exhaust_edge_v, p.blind_supply_edge_v
    v[ROD_SUP_EDGE], v[ROD_EXH_EDGE] = p.rod_supply_edge_v, p.rod_exhaust_edge_v
    v[LOSS_SUPPLY] = p.supply_line_loss_psi_scfm2
    v[LOSS_EXHAUST] = p.exhaust_line_loss_psi_scfm2
    v[LOSS_CHAMBER] = p.chamber_line_loss_psi_scfm2
    v[ISA_C], v[SCFM_PER_MASS], v[FLOW_FACTOR] = p.isa_constant, p.scfm_per_mass_flow, p.flow_factor
    v[FRICTION_MODEL] = FRICTION_MODELS[p.friction_model]
    if p.friction_model != "sim8":
        v[V_STRIBECK] = p.stribeck_velocity_in_s
        v[STRIBECK_EXP] = 2.0 if p.friction_model == "stribeck" else p.stribeck_exponent
    if p.friction_model == "lugre":
        v[SIGMA0], v[SIGMA1] = p.sigma0_lb_in, p.sigma1_lb_s_in
        v[MASS_LUGRE] = p.mass_lb_s2_in + p.viscous_lb_s_in * p.fluid_time_constant_s
        v[FILM_MAX] = 1.0 - p.coulomb_lb / p.stiction_lb
        v[V_FILM] = p.film_velocity_in_s
        v[TAU_HP], v[TAU_HN], v[TAU_H0] = p.film_tau_accel_s, p.film_tau_decel_s, p.film_tau_dwell_s
    v[VALVE_MODEL] = VALVE_MODELS[p.valve_model]
    v[NULL_MODEL] = NULL_MODELS[p.valve_null_model]
    if p.valve_null_model == "overlap_leakage":
        v[OPENING_WIDTH], v[LAND_LEAKAGE], v[NULL_OFFSET] = p.opening_width_v, p.land_leakage_cv, p.null_offset_v
    v[GRAV_EFFECTIVE] = p.weight_acceleration_in_s2
    if p.valve_model == "proportional_3_2_pair":
        v[PAIR_CENTRE], v[PAIR_U_MIN], v[PAIR_U_MAX] = (
            p.pair_centre_v, p.pair_signal_min_v, p.pair_signal_max_v)
        v[PAIR_DEAD_LO], v[PAIR_DEAD_HI] = p.pair_dead_zone_low_v, p.pair_dead_zone_high_v
        v[PAIR_GAIN_SUPPLY] = p.pair_supply_gain_m2_v * IN2_PER_M2
        v[PAIR_GAIN_EXHAUST] = p.pair_exhaust_gain_m2_v * IN2_PER_M2
        v[PAIR_FLOW_CURVE] = list(FLOW_CURVES).index(p.pair_flow_curve)
    if p.valve_model != "mpye5":
        k = p.specific_heat_ratio
        v[ORIFICE_CRITICAL] = (2.0 / (k + 1.0)) ** (k / (k - 1.0))
        v[ORIFICE_CHOKED] = (2.0 / (k + 1.0)) ** ((k + 1.0) / (2.0 * (k - 1.0)))
    if p.valve_model == "solenoid_fill_exhaust":
        v[SOL_REG_BLIND], v[SOL_REG_ROD] = p.sol_regulator_blind_psia, p.sol_regulator_rod_psia
        v[SOL_FILL_AREA] = p.sol_fill_area_mm2 / MM2_PER_IN2
        v[SOL_EXHAUST_AREA] = p.sol_exhaust_area_mm2 / MM2_PER_IN2
        v[SOL_TAU_COIL], v[SOL_TAU_TRAVEL] = p.sol_coil_tau_s, p.sol_travel_tau_s
        v[SOL_PULL_IN], v[SOL_DROP_OUT] = p.sol_pull_in, p.sol_drop_out
    return v
