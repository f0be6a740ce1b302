# Seed 001's PD positioning controller (Thomas, Maul, Jayawiyanto 2005, Table 2 and Fig 2), for
# the solenoid rig of plant/seed001_rig.yaml on a 12 Hz periodic task. Per sample:
#   position from the potentiometer's A/D counts; e = command - position (mm);
#   u = Kp*e + Kd*de/dt (% duty, signed; de/dt differenced over the sample period);
#   |e| <= band: stop (both fill valves on, exhaust off: Table 1);
#   else u > 0: extend (blind fill on, rod fill off), u <= 0: retract (the mirror), and the exhaust
#   valve pulses at duty max(DC_MIN, min(|u|, 100 %)) - Fig 2 (lost from the text) as the
#   text describes it: the minimum duty "increases the effective gain for small displacements
#   outside the positioning tolerance band". DC_MIN may differ by direction (the vertical rig's
#   asymmetric DC_MIN, Table 8: extending = down, retracting = up).
# The I/O tags (PosCounts, FillBlind, FillRod, ExhaustOn, ExhaustOnTime) alias the rig's and the
# PWM module's points in the project (examples/seed001_pwm.yaml).
description: >
  PD position control of seed 001: duty cycle of the PWM exhaust valve from the position error,
  with a tolerance band and a minimum duty DC_MIN; fill valves per Table 1.
tags:
  CmdMm: {type: REAL, value: 50.0, external_access: ReadWrite, description: "command position, mm"}
  Kp: {type: REAL, value: 12.5, description: "Table 2 proportional gain, % per mm"}
  Kd: {type: REAL, value: 0.8, description: "Table 2 derivative gain, % per mm/s"}
  BandMm: {type: REAL, value: 0.1, description: "Table 2 tolerance band, +- mm"}
  DcMinExtend: {type: REAL, value: 50.0, description: "DC_MIN while extending (vertical rig: down), % (Table 8)"}
  DcMinRetract: {type: REAL, value: 50.0, description: "DC_MIN while retracting (vertical rig: up), % (Table 8)"}
  SampleS: {type: REAL, value: 0.083333, description: "the task period, s (12 Hz controller update, Table 2)"}
  CountsPerMm: {type: REAL, value: 40.3051, description: "A/D scaling: 4095 counts over the 101.6 mm range (plant file sensor)"}
  PosMm: {type: REAL, external_access: ReadOnly, description: "position, mm"}
  ErrMm: {type: REAL, external_access: ReadOnly, description: "position error, mm"}
  ErrPrev: {type: REAL, description: "the error of the previous sample, mm"}
  DErr: {type: REAL, description: "error rate, mm/s"}
  U: {type: REAL, external_access: ReadOnly, description: "PD output, % duty (signed: > 0 extends)"}
  DcMin: {type: REAL, description: "DC_MIN for the direction of u, %"}
  Duty: {type: REAL, external_access: ReadOnly, description: "exhaust valve duty, %"}
  AbsErr: {type: REAL, description: "|e|, mm"}
  InBand: {type: BOOL, external_access: ReadOnly, description: "|e| within the tolerance band: stop"}
rungs:
  - {text: "CPT(PosMm,PosCounts/CountsPerMm);", comment: "the potentiometer's counts in mm"}
  - {text: "SUB(CmdMm,PosMm,ErrMm)XIC(S:FS)MOV(ErrMm,ErrPrev);", comment: "e = command - position (no derivative kick on the first scan)"}
  - {text: "CPT(DErr,(ErrMm-ErrPrev)/SampleS)MOV(ErrMm,ErrPrev)CPT(U,Kp*ErrMm+Kd*DErr);", comment: "PD: u = Kp*e + Kd*de/dt"}
  - {text: "ABS(ErrMm,AbsErr)LEQ(AbsErr,BandMm)OTE(InBand);", comment: "inside the tolerance band"}
  - {text: "[XIC(InBand),GRT(U,0.0)]OTE(FillBlind);", comment: "Table 1: the blind-end fill valve is on to extend and to stop"}
  - {text: "[XIC(InBand),LEQ(U,0.0)]OTE(FillRod);", comment: "Table 1: the rod-end fill valve is on to retract and to stop"}
  - {text: "XIO(InBand)OTE(ExhaustOn);", comment: "Table 1: the exhaust valve pulses outside the band, is off to stop"}
  - {text: "[GRT(U,0.0)MOV(DcMinExtend,DcMin),LEQ(U,0.0)MOV(DcMinRetract,DcMin)];", comment: "DC_MIN for the direction of motion"}
  - {text: "ABS(U,Duty)[LES(Duty,DcMin)MOV(DcMin,Duty),GRT(Duty,100.0)MOV(100.0,Duty)]MOV(Duty,ExhaustOnTime);", comment: "Fig 2: duty = max(DC_MIN, min(|u|, 100 %)) as the exhaust valve's PWM on time (%)"}
