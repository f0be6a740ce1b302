# I/O map for examples/seed001_pwm.yaml on real valves: the controller as Modbus TCP client of a
# remote digital output module with PWM of its own (the pulse timing is the remote module's, as
# on a 1756-OB16IEF: a fieldbus cannot carry a 50 Hz pulse train by polling). The project's
# three valve tags go out as coils, the exhaust point's cycle and on time as REAL holding
# registers; a controller fault sends the safe values (all valves off). Run:
#   softplc run examples/seed001_pwm.yaml --io io/seed001_remote_pwm.yaml --realtime --for 30
# (the simulated rig still runs in the project; on a real rig the position comes back from an
# analog input module: map it with `point:` and alias PosCounts to it instead of Rig.Position).
description: seed 001 valves on a remote PWM output module
devices:
  valves:
    role: client
    host: 127.0.0.1          # the remote I/O module's address
    port: 1502
    unit_id: 1
    rpi_ms: 10
    timeout_ms: 30
    word_order: big
entries:
  - {tag: FillBlind, device: valves, table: coil, address: 0, direction: output, safe_value: 0}
  - {tag: FillRod, device: valves, table: coil, address: 1, direction: output, safe_value: 0}
  - {tag: ExhaustOn, device: valves, table: coil, address: 2, direction: output, safe_value: 0}
  - {tag: ExhaustCycle, device: valves, table: holding_register, address: 0, type: REAL, direction: output, safe_value: 0.02}
  - {tag: ExhaustOnTime, device: valves, table: holding_register, address: 2, type: REAL, direction: output, safe_value: 0}
