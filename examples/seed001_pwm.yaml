# Seed 001: low-cost pneumatic positioning with PWM solenoid valves (Thomas, Maul, Jayawiyanto,
# J. Manufacturing Systems 24(4), 2005). A 27 mm bore, 101.6 mm stroke cylinder on two fill
# solenoid valves and one PWM exhaust valve (plant/seed001_rig.yaml, 207 kPa, no load), a 12 Hz PD
# controller in ladder (ladder/seed001_pd.yaml), the valves on a 1756-OB16IEF-style PWM output
# module (50 Hz on the exhaust point), the position from a potentiometer's A/D counts. Run:
#   softplc run examples/seed001_pwm.yaml --for 8           # extend from 0 to the 50 mm command
#   softplc profile examples/seed001_pwm.yaml --for 8 --out out/seed001
#   softplc experiment seed001 --out out/seed001_exp        # Tables 4-8, eq 10 (docs/experiments.md)
controller:
  name: Seed001PWM
  cost_model: logix5550
pwm:
  PWM1:
    points: 3                    # Pt0 blind-end fill, Pt1 rod-end fill, Pt2 exhaust
    pwm_enable: [Pt2]
    on_time_in_percent: [Pt2]
rigs:
  Rig:
    plant: ../plant/seed001_rig.yaml
    x0_in: 0.0
    coils: {fill_blind: PWM1.Pt0, fill_rod: PWM1.Pt1, exhaust: PWM1.Pt2}
tags:
  PosCounts: {type: DINT, alias: Rig.Position, external_access: ReadOnly, description: "potentiometer A/D counts"}
  FillBlind: {type: BOOL, alias: PWM1.Pt0.Data, description: "blind-end fill valve"}
  FillRod: {type: BOOL, alias: PWM1.Pt1.Data, description: "rod-end fill valve"}
  ExhaustOn: {type: BOOL, alias: PWM1.Pt2.Data, description: "exhaust valve on (pulsing)"}
  ExhaustCycle: {type: REAL, value: 0.02, alias: PWM1.Pt2.PWMCycleTime, description: "50 Hz PWM (Table 2), s"}
  ExhaustOnTime: {type: REAL, alias: PWM1.Pt2.PWMOnTime, description: "exhaust duty, % of the cycle"}
tasks:
  - {name: Control, type: periodic, period_ms: 83.333, priority: 5, watchdog_ms: 80, programs: [PD]}
programs:
  PD:
    main: PD
    routines:
      PD: {file: ../ladder/seed001_pd.yaml}
