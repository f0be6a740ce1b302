"""The PWM output module (softplc/rig/pwm.py): exact edges in simulated time, values latched per
cycle, Data off at once, plain digital outputs, the on time in % or s, clamping, any module order."""

import pytest

from softplc.core.io_image import IOImage
from softplc.core.system_objects import SystemObjects
from softplc.rig.pwm import PWMOutput, PWMPoint

MS = 1_000_000


def module(**config):
    m = PWMOutput("PWM1", [PWMPoint("Pt0", **config)])
    image = IOImage()
    m.attach(image, SystemObjects())
    edges = []
    m.listen("Pt0", lambda t, level: edges.append((t, level)))
    p = m.point("Pt0")
    return m, image.values, p, edges


def test_a_pulse_train_has_exact_edges_and_latches_each_cycle():
    m, values, p, edges = module(pwm_enable=True, on_time_in_percent=True)
    values[p.cycle], values[p.on], values[p.data] = 0.02, 30.0, 1
    m.advance(0)
    m.advance(45 * MS)
    assert edges == [(0, True), (6 * MS, False), (20 * MS, True), (26 * MS, False), (40 * MS, True)]
    values[p.on] = 50.0  # mid-cycle: takes effect at the next cycle (60 ms)
    m.advance(75 * MS)
    assert edges[5:] == [(46 * MS, False), (60 * MS, True), (70 * MS, False)]
    assert values[p.output] == 0


def test_data_off_stops_at_once_and_on_restarts_a_cycle():
    m, values, p, edges = module(pwm_enable=True)
    values[p.cycle], values[p.on], values[p.data] = 0.01, 0.004, 1  # on time in s
    m.advance(0)
    m.advance(2 * MS)
    values[p.data] = 0
    m.advance(2 * MS)
    m.advance(13 * MS)
    values[p.data] = 1
    m.advance(13 * MS)
    m.advance(18 * MS)
    assert edges == [(0, True), (2 * MS, False), (13 * MS, True), (17 * MS, False)]


def test_a_point_without_pwm_is_a_plain_output():
    m, values, p, edges = module()
    values[p.cycle], values[p.on] = 0.02, 0.001
    values[p.data] = 1
    m.advance(5 * MS)
    m.advance(100 * MS)
    assert edges == [(0, True)] and values[p.output] == 1


@pytest.mark.parametrize("cycle, on, expect", [
    (0.0, 50.0, (1 * MS, 500_000)),      # cycle below 1 ms: 1 ms
    (0.02, 150.0, (20 * MS, 20 * MS)),   # over 100 %: always on
    (0.02, -5.0, (20 * MS, 0)),          # negative: never on
    (0.02, float("nan"), (20 * MS, 0)),  # a NaN on time (a program's bad arithmetic): no pulse
    (float("inf"), 50.0, (1 * MS, 500_000)),  # a non-finite cycle: the shortest
    (1e300, 50.0, (3600_000 * MS, 1800_000 * MS)),  # beyond the range: its top
])
def test_out_of_range_values_are_clamped(cycle, on, expect):
    m, values, p, _ = module(pwm_enable=True, on_time_in_percent=True)
    values[p.cycle], values[p.on], values[p.data] = cycle, on, 1
    m.advance(0)
    assert (p.cycle_ns, p.on_ns) == expect


def test_full_and_zero_duty_give_no_edges_within_the_train():
    m, values, p, edges = module(pwm_enable=True, on_time_in_percent=True)
    values[p.cycle], values[p.on], values[p.data] = 0.02, 100.0, 1
    m.advance(0)
    m.advance(100 * MS)
    assert edges == [(0, True)]
    values[p.on] = 0.0  # written after the 100 ms cycle started: the 120 ms one is off throughout
    m.advance(121 * MS)
    assert edges == [(0, True), (120 * MS, False)]
