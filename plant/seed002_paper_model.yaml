# Seed 002's *simulation* model (§4.1, Fig 4): the rig of seed002_rig.yaml as the paper simulated
# it in Matlab/Simulink - static valves (eqs 1-6 have no dynamics) and the exact position (no ADC,
# no noise). The real rig's sensor and valve lag are in seed002_rig.yaml; the paper's simulation
# gains are meant for this model, its experimental gains for the rig.
base: seed002_rig.yaml

valve:
  spool_time_constant: {value: 0.0001, unit: s, source: "eqs 1-6 are static: 0.1 ms, two Euler steps (the kernel needs a lag > 0)"}

sensor:
  adc_bits: {value: 24, unit: "1", source: "the exact position: 24 bits over 300 mm (18 nm a count)"}
  noise: {value: 0.0, unit: in, source: "the simulation's position is exact"}
