# Simulated servo-pneumatic plant of seed 002 ("PID Control for a Pneumatic Servo System", Tran
# group): a 25/10 mm double-acting cylinder, 300 mm stroke, fixed horizontally, its piston
# driving a 0.5 kg load that slides on a guide bar, each chamber fed by its own 3/2 proportional
# flow valve (0-5 V, centre 2.5 V, dead zone 2.3-2.8 V), friction by the modified LuGre model.
#
# Units and conventions as plant/festo_dng50_mpye5.yaml (the kernel works in in, lb, s, psia, R;
# the loader checks units, never converts - the SI values of the paper are converted here, the
# SI value in each `source`). x is the rod extension; chamber 1 = blind end, 2 = rod end. The
# plant's one valve input is the controller output u of eq 19: the valves see u1 = 2.5 + u and
# u2 = 2.5 - u (docs/plant.md "Valve models"). Where the paper gives no number the value is
# derived or chosen, and `source` says how.
#
# Not based on the dissertation file (`base:`): its MPYE-5 valve keys and tubing sections do
# not apply to this valve model.

environment:
  atmospheric_pressure: {value: 14.504, unit: psia, source: "Table 1 p_atm, printed 0.1e5 Pa, read 1.0e5 Pa"}
  supply_pressure: {value: 87.02, unit: psia, source: "2.1 / 4.1: supply 5 bar (gauge) + 1.0e5 Pa = 6.0e5 Pa"}
  temperature: {value: 531.0, unit: R, source: "Table 1 T = 295 K"}
  gravity: {value: 386.09, unit: in/s^2, source: "standard g (the payload is horizontal: payload.inclination)"}

air:
  specific_heat_ratio: {value: 1.3997, unit: "1", source: "Table 1 k"}
  gas_constant: {value: 247139.0, unit: in^2/(s^2*R), source: "Table 1 R = 287 N*m/(kg*K)"}

cylinder:
  bore_diameter: {value: 25.0, unit: mm, source: "2.1: 0.025 m (A1 = 4.9e-4 m^2, Table 1)"}
  rod_diameter: {value: 10.0, unit: mm, source: "2.1: 0.01 m (A2 = 4.12e-4 m^2, Table 1)"}
  stroke: {value: 11.811, unit: in, source: "2.1 / Table 1 L = 0.3 m"}
  short_stroke_stop: {value: 11.811, unit: in, source: "no short-stroke stop: the stroke"}
  # Table 1: V10 = 4.9e-7, V20 = 4.12e-7 m^3 = 1 mm of stroke on each side (A*0.001 m); the
  # paper's model has no tubing volume (eq 8), so neither has this file.
  dead_volume_blind: {value: 0.029902, unit: in^3, source: "Table 1 V10 = 4.9e-7 m^3"}
  dead_volume_rod: {value: 0.025142, unit: in^3, source: "Table 1 V20 = 4.12e-7 m^3"}

payload:
  mass: {value: 0.0028551, unit: lb*s^2/in, source: "Table 1 M = 0.5 kg (piston, rod and load)"}
  inclination: {value: 0.0, unit: deg, source: "2.1: cylinder fixed horizontally, load on a guide bar"}

friction:
  # Modified LuGre model (eqs 10-16). The paper gives none of its parameters; they are those of
  # plant/festo_dng50_mpye5_lugre.yaml scaled to a 25 mm cylinder (docs/plant.md "Valve models",
  # seed 002 rig): forces and viscous coefficient with the seal perimeter (25/50 = 0.5) of the
  # dissertation's unscaled Fs, Fc, sigma2 (no Ps/Pa correction here), the presliding range
  # (40 um), bristle damping ratio (0.5), added-mass share (1 %) and film speeds and times kept.
  model: lugre
  stiction: {value: 2.45, unit: lb, source: "scaled: 0.5 x 4.9 lb (DNG-50 Fs) = 10.9 N, 4.5 % of A1*5 bar"}
  coulomb: {value: 0.775, unit: lb, source: "scaled: 0.5 x 1.55 lb (DNG-50 Fc) = 3.4 N"}
  viscous: {value: 0.0625, unit: lb*s/in, source: "scaled: 0.5 x 0.125 lb*s/in (DNG-50) = 10.9 N*s/m"}
  stick_velocity: {value: 0.001, unit: in/s, source: "as the DNG-50 file (SIM8's rest threshold)"}
  stribeck_velocity: {value: 0.4, unit: in/s, source: "chosen: 10 mm/s (as the DNG-50 LuGre file)"}
  stribeck_exponent: {value: 2.0, unit: "1", source: "n of eq 12: 2 (Gaussian Stribeck curve)"}
  sigma0: {value: 1555.0, unit: lb/in, source: "chosen: presliding range Fs/sigma0 = 40 um (2.7e5 N/m)"}
  sigma1: {value: 2.1, unit: lb*s/in, source: "chosen: sqrt(sigma0*M), bristle damping ratio 0.5"}
  fluid_time_constant: {value: 0.00046, unit: s, source: "chosen: T of eq 10, added mass sigma2*T = 1 % of M"}
  film_velocity: {value: 2.0, unit: in/s, source: "chosen: v_b of eqs 15-16, 50 mm/s"}
  film_time_constant_accel: {value: 0.01, unit: s, source: "chosen: tau_hp of eq 14"}
  film_time_constant_decel: {value: 0.1, unit: s, source: "chosen: tau_hn of eq 14"}
  film_time_constant_dwell: {value: 5.0, unit: s, source: "chosen: tau_h0 of eq 14"}

valve:
  # Two 3/2 proportional valves, eqs 1-6 (docs/plant.md "Valve models").
  model: proportional_3_2_pair
  spool_time_constant: {value: 0.002, unit: s, source: "chosen: eqs 1-6 are static; 2 ms first-order lag (MPYE-5: 0.96 ms)"}
  signal_centre: {value: 2.5, unit: V, source: "2.1 / eq 19: u1 = 2.5 + u, u2 = 2.5 - u"}
  signal_min: {value: 0.0, unit: V, source: "2.1: valve inputs 0-5 V"}
  signal_max: {value: 5.0, unit: V, source: "2.1: rated voltage 5 V"}
  dead_zone_low: {value: 2.3, unit: V, source: "Table 1 u_n"}
  dead_zone_high: {value: 2.8, unit: V, source: "Table 1 u_m"}
  # Table 1 gains: K_V1*2.5 V = 1.25e-6 m^2 of opening, choked at 6 bar about 88 Nl/min, well
  # below the valves' rated 720 l/min (2.1); the simulation of the paper uses these gains.
  supply_gain: {value: 5.0e-7, unit: m^2/V, source: "Table 1 K_V1 (building pressure)"}
  exhaust_gain: {value: 6.0e-7, unit: m^2/V, source: "Table 1 K_V2 (exhausting pressure)"}

sensor:
  # 2.1: "The position signal and the pressure signals were read via a personal computer through
  # a 12bits Analog to Digital converter (ADC)"; the sensor's accuracy is "less than 0.5% F.S."
  # (a static error this model does not have); the position "was recorded at the interval of
  # 1,1ms". Not the dissertation's Blue Ox encoder: a conversion held until the next one.
  model: potentiometer
  range: {value: 11.811, unit: in, source: "the 300 mm stroke at full scale"}
  adc_bits: {value: 12, unit: "1", source: "2.1: 12-bit ADC (0.073 mm a count)"}
  noise: {value: 0.0008, unit: in, source: "chosen: 0.02 mm rms (0.3 count)"}
  sample_period: {value: 0.001, unit: s, source: "chosen: 1 kHz, the PID's period (the paper records every 1.1 ms)"}
  seed: {value: 1, unit: "1", source: "noise seed"}

flow_model:
  scfm_per_mass_flow: {value: 302900.0, unit: SCFM*in/(lb*s), source: "unit conversion, as the DNG-50 file (eq 37)"}

corrections:
  # The dissertation's 6.3 corrections do not apply to this rig.
  friction_pressure_scaling: false
  flow_scaling: false
  flow_scale_factor: {value: 1.0, unit: "1", source: "unused (flow_scaling false)"}

integration:
  time_step: {value: 5.0e-5, unit: s, source: "50 us explicit Euler (convergence: docs/plant.md)"}
  substeps: {value: 1, unit: "1", source: "Euler substeps per time step"}
