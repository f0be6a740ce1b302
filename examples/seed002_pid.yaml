# Seed 002 (Tran group, "PID Control for a Pneumatic Servo System"): the paper's PID (eq 18) in
# ladder on the seed 002 rig (plant/seed002_rig.yaml: 25/10 mm cylinder, 300 mm stroke,
# horizontal, 0.5 kg, two 3/2 proportional valves, modified LuGre friction, 5 bar gauge supply).
#   softplc run examples/seed002_pid.yaml --for 2 --trace out/seed002.csv
#   softplc profile examples/seed002_pid.yaml --for 2 --out out/seed002_pid
#   softplc experiment seed002 --out out/seed002      (the paper's step, loads and pressures)
# The piston starts at rest at 0 (Fig 4); the set point is 200 mm from the first scan.
#
# How u reaches the valves. The M02AE axis is servo-on (MSO, ladder/motion.yaml, in a 10 ms
# task) with every loop gain zeroed: eq 31 then gives V = OutputOffset, unfiltered, clamped to
# +-10 V and quantised by the 16-bit DAC (0.3 mV), so the ladder's SSV(AXIS,Axis1,OutputOffset,U)
# sets the plant's valve input u, which the pair splits into u1 = 2.5 + u, u2 = 2.5 - u (eq 19).
# This is the dissertation's own way of putting a ladder-computed voltage on the valve (its VSC
# writes OutputOffset, ladder/ctrl_VSC7_1.yaml). MDO (direct drive) would do it too, but a motion
# instruction executes only on a rung's false-to-true transition, so a new voltage every period
# would need the rung toggled, one update every other period. PositionErrorTolerance is 0 (no
# check): the servo's held command stays at the start point while the piston moves 200 mm.
# (`softplc run` prints Axis1's RMS error against that held command: it measures nothing here; the
# step figures are `softplc experiment seed002`'s.) report_delay_s is 0: the paper's PC reads the
# position sensor through its ADC every period, not through a motion module's 100 ms reporting
# path (Fig 64 of the dissertation).
#
# Period: 1 ms. The paper simulated with a 1.3 ms sampling time and recorded the experiment every
# 1.1 ms; the axis's position (the Blue Ox model) updates every 1 ms, so a shorter period gains
# nothing and 1 ms is the nearest round period at or below the paper's. The logix5550 cost model
# (Table 6 times: GSV ActualPosition 160 us, SSV OutputOffset 140 us, the CPTs) charges the PID
# routine about 490 us per period: it fits the 1 ms period with half to spare (`softplc profile`
# reports it; the test checks no overlap); the motion routine (servo on and fault reset, about
# 160 us) runs every 10 ms in a lower-priority task. No scan overhead or jitter is added: the
# dissertation's calibration (examples/pi.yaml) is of its chapter 7 programs, not of this one.
controller:
  name: Seed002PID
  cost_model: logix5550
  scan_overhead_us: 0.0
plant: ../plant/seed002_rig.yaml
axes:
  Axis1:
    x0_in: 0.0
    report_delay_s: 0.0
    attributes:
      PositionProportionalGain: 0.0
      PositionIntegralGain: 0.0
      VelocityFeedforwardGain: 0.0
      FrictionCompensation: 0.0
      OutputOffset: 0.0
      PositionErrorTolerance: 0.0
tasks:
  # The PID every 1 ms; the motion routine (servo on, fault reset) every 10 ms at a lower priority.
  # As a continuous task it would rescan every ~0.2 ms of emulated time for nothing
  # (benchmarks/bench_plants.py: the closed loop at 7.9x real time that way, 25x like this).
  - {name: PidTask, type: periodic, period_ms: 1, priority: 1, watchdog_ms: 10, programs: [PID]}
  - {name: MotionTask, type: periodic, period_ms: 10, priority: 2, watchdog_ms: 50, programs: [MainProgram]}
programs:
  MainProgram:
    main: motion
    routines:
      motion: {file: ../ladder/motion.yaml}
  PID:
    main: PidRoutine
    routines:
      PidRoutine: {file: ../ladder/seed002_pid.yaml}
