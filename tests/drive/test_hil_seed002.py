"""HIL with a composed plant: seed 002's rig (3/2 valve pair, LuGre friction, 12-bit ADC sensor)
served by `softplc plant-server` over Modbus TCP on 127.0.0.1, its PID in ladder stepping it
through the networked drive in real time, against the same project in simulation."""

from __future__ import annotations

import re
import sys

import pytest
from hil_checks import ROOT, start_process, stop_process

import softplc

pytestmark = pytest.mark.slow  # HIL: a plant-server subprocess, wall-clock real time

EXAMPLE = ROOT / "examples" / "seed002_pid.yaml"


def project(tmp_path, drive: str | None):
    text = EXAMPLE.read_text().replace("../plant/", f"{ROOT}/plant/").replace("../ladder/", f"{ROOT}/ladder/")
    if drive:
        text = text.replace("    x0_in: 0.0\n", f"    x0_in: 0.0\n    drive: {{{drive}}}\n", 1)
    path = tmp_path / ("hil.yaml" if drive else "sim.yaml")
    path.write_text(text)
    return path


def step(ctl, realtime: bool) -> float:
    ctl.write("PidGainSet", 2, program="PID")  # the experimental gains: the rig's set
    ctl.engine.realtime = realtime
    ctl.run_for(2.0)
    return float(ctl.module("M02AE").axes[0].trace()[-1, 1]) * 25.4


def test_the_seed002_pid_steps_the_rig_through_the_drive(tmp_path):
    argv = [sys.executable, "-m", "softplc", "plant-server", str(ROOT / "plant/seed002_rig.yaml"), "--modbus", "127.0.0.1:0",
            "--axis-config", str(EXAMPLE), "--watchdog-ms", "500"]
    proc, lines = start_process(argv, "plant-server: listening on")
    port = int(re.search(r"listening on 127\.0\.0\.1:(\d+)", lines[-1]).group(1))
    try:
        sim_mm = step(softplc.load(project(tmp_path, None)), realtime=False)
        ctl = softplc.load(project(tmp_path, f"modbus: 127.0.0.1:{port}, rpi_ms: 1, timeout_ms: 100"))
        axis = ctl.module("M02AE").axes[0]
        try:
            assert ctl.wait_links(10.0) == []  # every required link up
            hil_mm = step(ctl, realtime=True)
        finally:
            axis.close()
    finally:
        stop_process(proc)
    assert not ctl.faults.records and axis.state == 2 and axis.fault_bits == 0
    print(f"seed 002 step to 200 mm after 2 s: HIL {hil_mm:.2f} mm, simulation {sim_mm:.2f} mm")
    assert 190.0 < sim_mm < 202.0
    assert abs(hil_mm - sim_mm) < 3.0  # the drive's RPI and real-time pacing shift the stall point a little
