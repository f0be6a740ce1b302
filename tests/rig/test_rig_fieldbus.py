"""The PWM point's tags bound to a remote digital output module over Modbus TCP (loopback): the
valve states go out as coils, the exhaust's cycle and on time as REAL holding registers
(io/seed001_remote_pwm.yaml), and a stop sends the safe values."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from softplc import fieldbus
from softplc.core.errors import SourceErrors
from softplc.core.resources import shipped
from softplc.fieldbus.modbus_codec import Codec

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fieldbus"))
from fieldbus_helpers import FakeDevice, wait_for  # noqa: E402

MAP = Path(__file__).resolve().parents[2] / "io" / "seed001_remote_pwm.yaml"
REAL = Codec("REAL")


@pytest.fixture
def device():
    dev = FakeDevice()
    dev.start()
    yield dev
    dev.stop()


def test_the_valves_reach_the_remote_module(device, tmp_path):
    io = tmp_path / "map.yaml"
    io.write_text(MAP.read_text(encoding="utf-8").replace("port: 1502", f"port: {device.port}"), encoding="utf-8")
    ctl, bus = fieldbus.open_project(shipped("examples/seed001_pwm.yaml"), io)
    try:
        def step() -> None:
            ctl.run_for(0.1)

        # 50 mm to go: extend (blind fill on, rod fill off) with the exhaust at 100 % of 20 ms
        assert wait_for(lambda: device.tables["co"][0:3] == [True, False, True], 5.0, during=step)
        assert wait_for(lambda: REAL.decode(device.tables["hr"][2:4]) == pytest.approx(100.0), 5.0, during=step)
        assert REAL.decode(device.tables["hr"][0:2]) == pytest.approx(0.02)
    finally:
        bus.close()
    assert device.tables["co"][0:3] == [False, False, False]  # closing sends the safe values


def test_a_mirror_tag_cannot_be_written_from_the_bus(device, tmp_path):
    """An input entry would fight the I/O point the tag mirrors: refused, located."""
    io = tmp_path / "map.yaml"
    text = MAP.read_text(encoding="utf-8").replace("port: 1502", f"port: {device.port}")
    io.write_text(text.replace("{tag: FillRod, device: valves, table: coil, address: 1, direction: output, safe_value: 0}",
                               "{tag: FillRod, device: valves, table: discrete_input, address: 1}"), encoding="utf-8")
    with pytest.raises(SourceErrors) as info:
        fieldbus.open_project(shipped("examples/seed001_pwm.yaml"), io, start=False)
    line = next(i for i, li in enumerate(io.read_text().splitlines(), 1) if "tag: FillRod" in li)
    assert f"{io}:{line}:" in str(info.value) and "already mirrors I/O point PWM1.Pt1.Data" in str(info.value)
