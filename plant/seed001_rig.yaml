# Simulated low-cost pneumatic positioning rig of seed 001 (Thomas, Maul, Jayawiyanto, "A Novel,
# Low-Cost Pneumatic Positioning System", J. Manufacturing Systems 24(4), 2005): a 27.0 mm bore,
# 101.6 mm stroke double-acting cylinder, mounted horizontally, two regulators setting the
# blind- and rod-end pressures for force balance, two 3/2 fill solenoid valves and one exhaust
# solenoid valve driven by 50 Hz PWM (Table 1), a linear potentiometer through an A/D converter.
#
# Units and conventions as plant/festo_dng50_mpye5.yaml (the kernel works in in, lb, s, psia, R;
# the loader checks units, never converts: the paper's SI values are converted here, the SI value
# in each `source`). x is the rod extension; chamber 1 = blind end, 2 = rod end. The paper gives
# no valve, tubing or sensor data; what is derived or chosen says how in `source`
# (docs/plant.md "Seed 001 rig"). This file is the no-load rig at 207 kPa; `softplc experiment
# seed001` varies the regulators, the payload and the orientation from it.

environment:
  atmospheric_pressure: {value: 14.696, unit: psia, source: "standard atmosphere (101.3 kPa)"}
  supply_pressure: {value: 104.7, unit: psia, source: "chosen: a 620 kPa (90 psig) shop line ahead of the regulators (the highest setting is 453 kPa)"}
  temperature: {value: 530.0, unit: R, source: "chosen: 21 C laboratory air"}
  gravity: {value: 386.09, unit: in/s^2, source: "standard g (horizontal rig: payload.inclination 0)"}

air:
  specific_heat_ratio: {value: 1.4, unit: "1", source: "eqs 1-2 (adiabatic), air"}
  gas_constant: {value: 247000.0, unit: in^2/(s^2*R), source: "air, as the dissertation file"}

cylinder:
  bore_diameter: {value: 27.0, unit: mm, source: "27.0 mm (1-1/16 in) bore, Apparatus section"}
  # The paper does not give the rod. Its regulator settings balance the pressure forces
  # (P1*A1 = P2*A2 in gauge): 227/207 = 1.097, 339/310 = 1.094, 453/414 = 1.094 give
  # A1/A2 = 1.094-1.097, i.e. a 7.9-8.2 mm rod: the 5/16 in (7.94 mm) rod of a 1-1/16 in bore.
  rod_diameter: {value: 7.94, unit: mm, source: "derived: the regulator ratio A1/A2 = 1.095 (5/16 in rod)"}
  stroke: {value: 4.0, unit: in, source: "101.6 mm (4 in) stroke"}
  short_stroke_stop: {value: 4.0, unit: in, source: "no short-stroke stop: the stroke"}
  # Chosen: 1 mm of bore at each end plus 0.3 m of 4 mm bore tubing to each port (4.34 cm^3);
  # eq 10 neglects the tubing, so the stiffness figures of the paper are the no-tubing limit.
  dead_volume_blind: {value: 0.265, unit: in^3, source: "chosen: 0.57 cm^3 end volume + 0.3 m of 4 mm tube (3.77 cm^3)"}
  dead_volume_rod: {value: 0.262, unit: in^3, source: "chosen: 0.52 cm^3 end volume + 0.3 m of 4 mm tube (3.77 cm^3)"}

payload:
  # No load: the piston and rod. Derived from the discussion's resonance, 54 Hz at 90 mm and
  # 414 kPa with no load: k = P1*A1*(1/x + 1/(L - x)) (eq 9 with the gauge pressures of eq 10)
  # = 23.1 N/mm there, M = k/(2*pi*54 Hz)^2 = 0.20 kg. The 1.64 kg load adds to it.
  mass: {value: 0.001142, unit: lb*s^2/in, source: "derived: 0.20 kg from the 54 Hz resonance at 90 mm, 414 kPa, no load"}
  inclination: {value: 0.0, unit: deg, source: "mounted horizontally (the vertical runs set 90)"}

friction:
  # Table 3: Coulomb 45 N and viscous 0.02 N*s/mm (empirical, with the mass load at 414 kPa);
  # the text names stiction but gives no value: chosen 10 % above Coulomb. Used for every case
  # (the paper has no no-load friction figure).
  model: sim8
  stiction: {value: 11.13, unit: lb, source: "chosen: 1.1 x Coulomb = 49.5 N (Table 3 names stiction, gives no value)"}
  coulomb: {value: 10.12, unit: lb, source: "Table 3: 45 N"}
  viscous: {value: 0.1142, unit: lb*s/in, source: "Table 3: 0.02 N*s/mm = 20 N*s/m"}
  stick_velocity: {value: 0.001, unit: in/s, source: "as the dissertation file (SIM8's rest threshold)"}

valve:
  # Table 1's layout (docs/plant.md "Valve models"): 3/2 fill valves to the regulators, their
  # exhaust ports through one 2/2 exhaust valve on PWM.
  model: solenoid_fill_exhaust
  blind_regulator_pressure: {value: 44.72, unit: psia, source: "207 kPa gauge (30 psig), Experimental Conditions"}
  rod_regulator_pressure: {value: 47.62, unit: psia, source: "227 kPa gauge, set for force balance"}
  # Derived from Table 3's valve gain k_valve = 0.75 mm/(%*s): at 100 % duty the equilibrium
  # (and the rod) runs at 75 mm/s (the Apparatus section's "75 mm/s or less"). With the
  # exhausting chamber's flow choked, m = 0.5787*P2*A_vent*sqrt(k/(R*T)) = rho2*A2*v, so
  # A_vent = A2*v/(0.5787*sqrt(k*R*T)) = 523 mm^2*75 mm/s/(0.5787*344 m/s) = 0.197 mm^2,
  # independent of the pressure; the exhaust valve's area is that over the series factor of the
  # fill valve's exhaust port (4x larger): 0.197*sqrt(1 + 1/16) = 0.203 mm^2.
  exhaust_area: {value: 0.203, unit: mm^2, source: "derived: 75 mm/s at 100 % duty (Table 3 k_valve 0.75 mm/(%*s))"}
  fill_area: {value: 0.81, unit: mm^2, source: "chosen: 4 x the exhaust area, so a filling chamber stays near its regulator"}
  # "the mechanical position of the valve did not allow air flow when the duty cycle fell below
  # 25 % at 50 Hz": a 5 ms pull-in time = tau_coil*ln(1/(1 - pull_in)) with tau_coil 4 ms.
  coil_time_constant: {value: 0.004, unit: s, source: "chosen: 4 ms coil L/R (small 24 V DC solenoids: 2-10 ms)"}
  pull_in: {value: 0.7135, unit: "1", source: "derived: 1 - exp(-5 ms/4 ms), no flow for a 50 Hz pulse under 25 %"}
  drop_out: {value: 0.6065, unit: "1", source: "chosen: releases 2 ms after the coil drops (exp(-2 ms/4 ms))"}
  travel_time_constant: {value: 0.001, unit: s, source: "chosen: 1 ms armature travel"}

sensor:
  # "A linear potentiometer provides position feedback ... sent to an analog-to-digital signal
  # conditioner"; the paper gives neither resolution nor noise (Fig 13 shows both limit the
  # holding band). Chosen: 12 bits over the stroke (0.025 mm a count).
  model: potentiometer
  range: {value: 4.0, unit: in, source: "the stroke: 0 at full retraction, full scale at full extension"}
  adc_bits: {value: 12, unit: "1", source: "chosen: 12-bit A/D (0.0248 mm a count)"}
  noise: {value: 0.0004, unit: in, source: "chosen: 0.01 mm rms (about 0.4 count)"}
  sample_period: {value: 0.001, unit: s, source: "chosen: 1 kHz conversions"}
  seed: {value: 1, unit: "1", source: "noise seed (the same seed, the same noise)"}

flow_model:
  scfm_per_mass_flow: {value: 302900.0, unit: SCFM*in/(lb*s), source: "unit conversion, as the dissertation file (eq 37)"}

corrections:
  # The dissertation's 6.3 corrections do not apply to this rig.
  friction_pressure_scaling: false
  flow_scaling: false
  flow_scale_factor: {value: 1.0, unit: "1", source: "unused (flow_scaling false)"}

integration:
  time_step: {value: 5.0e-5, unit: s, source: "50 us explicit Euler, as the other rigs"}
  substeps: {value: 1, unit: "1", source: "Euler substeps per time step"}
