# The seed 002 PID (Tran group, "PID Control for a Pneumatic Servo System", eq 18) in ladder, for
# a periodic task: u = Kp*e + Ki*integral(e dt) + Kd*de/dt, e = x_d - x, written every period to
# the valve pair as the axis's OutputOffset (the axis runs servo-on with its own loop gains zeroed,
# examples/seed002_pid.yaml). The plant's valve input is this u: the pair forms u1 = 2.5 + u and
# u2 = 2.5 - u itself (eq 19; docs/plant.md "Valve models").
#
# Units. The paper gives none for its gains. With e in m the output would be millivolts (Kp 0.028
# x 0.2 m = 5.6 mV: the valves would never leave their dead zone), so e is in mm and u in V: a
# 200 mm error gives Kp*e = 5.6 V, u1 = 2.5 + 5.6 clamped at 5 V, as Fig 5c's "u1 about 4.5 V
# initially". The integral is in mm*s, the derivative in mm/s. The axis reports its position in
# inches (GSV ActualPosition): x_mm = 25.4 * x_in.
#
# Derivative: on the error, backward difference over one period (PidDtS, which must equal the
# task's period); on the first execution the previous error is taken equal to the current one, so
# the initial step of the set point gives no derivative kick. No clamp and no anti-windup (eq 18
# has none): the valve pair clamps u1, u2 to 0..5 V, the axis's DAC u to +-10 V.
#
# Gains (PidGainSet): 1 the paper's simulation set (Kp 0.028, Ki 0.00285, Kd 0.0098; default),
# 2 its experimental set (Kp 0.018, Ki 0.0025, Kd 0.000125), 0 whatever PidKp/PidKi/PidKd hold.
#
# Scan cost (logix5550 cost model, per period): GSV ActualPosition 160 us, SSV OutputOffset 140 us,
# four CPTs about 185 us, compares and moves a few us: about 490 us, half of a 1 ms period.
description: >
  seed 002 PID (eq 18) for a periodic task: reads Axis1's position (in), computes u (V) from the
  error in mm with the selected gain set, and writes u to the valve pair as Axis1's OutputOffset.
tags:
  PidEnable: {type: BOOL, value: 1, description: "1: run the PID; 0: u = 0 V (valves in their dead zone) and the integral cleared"}
  PidSetpointMm: {type: REAL, value: 200.0, description: "x_d, mm of rod extension (the paper's 0.2 m step)"}
  PidGainSet: {type: DINT, value: 1, description: "1 simulation gains, 2 experimental gains, 0 PidKp/PidKi/PidKd as written"}
  PidKp: {type: REAL, value: 0.028, description: "K_P in use, V/mm"}
  PidKi: {type: REAL, value: 0.00285, description: "K_I in use, V/(mm*s)"}
  PidKd: {type: REAL, value: 0.0098, description: "K_D in use, V/(mm/s)"}
  PidSimKp: {type: REAL, value: 0.028, description: "§4.1 simulation K_P"}
  PidSimKi: {type: REAL, value: 0.00285, description: "§4.1 simulation K_I"}
  PidSimKd: {type: REAL, value: 0.0098, description: "§4.1 simulation K_D"}
  PidExpKp: {type: REAL, value: 0.018, description: "§4.2 experimental K_P"}
  PidExpKi: {type: REAL, value: 0.0025, description: "§4.2 experimental K_I"}
  PidExpKd: {type: REAL, value: 0.000125, description: "§4.2 experimental K_D"}
  PidDtS: {type: REAL, value: 0.001, description: "sampling period, s: the periodic task's period_ms / 1000"}
  PidXIn: {type: REAL, description: "Axis1 ActualPosition, in"}
  PidE: {type: REAL, description: "e = x_d - x, mm"}
  PidEPrev: {type: REAL, description: "e of the previous period, mm"}
  PidInteg: {type: REAL, description: "integral of e, mm*s"}
  PidDeriv: {type: REAL, description: "de/dt, mm/s"}
  PidU: {type: REAL, description: "u of eq 18, V (valve signals u1 = 2.5 + u, u2 = 2.5 - u)"}
  PidStarted: {type: BOOL, description: "internal: the PID has run once (PidEPrev is valid)"}
rungs:
  - text: "GSV(AXIS,Axis1,ActualPosition,PidXIn)CPT(PidE,PidSetpointMm-PidXIn*25.4);"
    comment: "position (in) and the error in mm"
  - text: "EQU(PidGainSet,1)[MOV(PidSimKp,PidKp),MOV(PidSimKi,PidKi),MOV(PidSimKd,PidKd)];"
    comment: "simulation gain set (§4.1)"
  - text: "EQU(PidGainSet,2)[MOV(PidExpKp,PidKp),MOV(PidExpKi,PidKi),MOV(PidExpKd,PidKd)];"
    comment: "experimental gain set (§4.2)"
  - text: "XIO(PidStarted)[MOV(PidE,PidEPrev),OTL(PidStarted)];"
    comment: "first execution: no derivative kick from the set point's initial step"
  - text: "XIC(PidEnable)CPT(PidInteg,PidInteg+PidE*PidDtS)CPT(PidDeriv,(PidE-PidEPrev)/PidDtS)CPT(PidU,PidKp*PidE+PidKi*PidInteg+PidKd*PidDeriv);"
    comment: "eq 18: u = Kp e + Ki integral(e) + Kd de/dt (rectangle integral, backward difference)"
  - text: "XIO(PidEnable)[CLR(PidInteg),CLR(PidU)];"
    comment: "PID off: 0 V (both valves in the dead zone) and no integral"
  - text: "MOV(PidE,PidEPrev)SSV(AXIS,Axis1,OutputOffset,PidU);"
    comment: "u to the valve pair: the axis's output is its OutputOffset (loop gains zeroed), taking effect at the next 200 us servo update"
