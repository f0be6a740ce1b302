"""Seed 001's solenoid valves (docs/plant.md "Valve models"), the potentiometer sensor part and the
seed 001 rig file: no flow below 25 % duty at 50 Hz, 75 mm/s at 100 %, the stop state, numba =
Python, eq 10, and located errors for the new parameters."""

import dataclasses

import numpy as np
import pytest

from softplc.apps.experiments.seed001_report import stiffness_rows
from softplc.core.errors import SourceErrors
from softplc.plant import PneumaticPlant
from softplc.plant.params import DEFAULT_PARAMS_PATH, load_plant_params
from softplc.plant.potentiometer import Potentiometer
from softplc.plant.valve_solenoid import series_area

SEED001 = DEFAULT_PARAMS_PATH.parent / "seed001_rig.yaml"
TEXT = SEED001.read_text(encoding="utf-8")
CYCLE_STEPS = 400  # 20 ms of 50 us steps: 50 Hz


@pytest.fixture(scope="module")
def rig():
    return load_plant_params(SEED001)


def pulse_train(plant, duty: float, cycles: int, extend: bool = True) -> list[float]:
    """Extend (or retract) with the exhaust valve on 50 Hz PWM; the exhaust opening every step."""
    on = round(duty * CYCLE_STEPS)
    opening = []
    for _ in range(cycles):
        for coil, steps in ((True, on), (False, CYCLE_STEPS - on)):
            plant.set_coils(extend, not extend, coil and on > 0)
            for _ in range(steps):
                plant.advance(0.0, 1)
                opening.append(plant.valve_openings[2])
    return opening


@pytest.mark.parametrize("duty", [0.10, 0.20, 0.24])
def test_no_air_passes_below_a_quarter_duty_at_50_hz(rig, duty):
    plant = PneumaticPlant(rig, x0_in=2.0, use_numba=False)
    p2 = plant.p2_psia
    opening = pulse_train(plant, duty, 10)
    assert max(opening) == 0.0  # the armature never pulls in: the pulse is shorter than 5 ms
    assert plant.p2_psia == pytest.approx(p2, abs=1e-9) and plant.x_in == 2.0


def test_the_opening_grows_with_duty_and_is_full_at_100(rig):
    means = []
    for duty in (0.3, 0.5, 0.8, 1.0):
        plant = PneumaticPlant(rig, x0_in=1.0)
        means.append(float(np.mean(pulse_train(plant, duty, 20)[-4 * CYCLE_STEPS:])))
    assert 0.0 < means[0] < means[1] < means[2] < means[3]
    assert means[3] == pytest.approx(1.0, abs=1e-6)


def test_full_duty_runs_the_rod_at_the_derived_75_mm_per_s(rig):
    """The exhaust area is derived from Table 3's k_valve: 0.75 mm/(%*s) x 100 % = 75 mm/s."""
    plant = PneumaticPlant(rig, x0_in=0.2)
    plant.set_coils(True, False, True)
    plant.advance(0.0, 10_000)  # 0.5 s: breakaway and the run-up
    x0 = plant.x_in
    plant.advance(0.0, 5_000)
    speed_mm_s = (plant.x_in - x0) / 0.25 * 25.4
    assert speed_mm_s == pytest.approx(75.0, rel=0.03)


def test_the_stop_state_holds_each_chamber_at_its_regulator(rig):
    plant = PneumaticPlant(rig, x0_in=2.0)
    assert plant.coils == (True, True, False)  # reset: Table 1's stop, the valves settled
    plant.advance(0.0, 20_000)
    assert plant.x_in == 2.0
    assert plant.p1_psia == pytest.approx(rig.sol_regulator_blind_psia, abs=1e-6)
    assert plant.p2_psia == pytest.approx(rig.sol_regulator_rod_psia, abs=1e-6)
    assert plant.valve_openings == pytest.approx((1.0, 1.0, 0.0))


def test_numba_and_python_agree_on_a_pulse_train(rig):
    fast, slow = PneumaticPlant(rig, x0_in=0.5), PneumaticPlant(rig, x0_in=0.5, use_numba=False)
    for plant in (fast, slow):
        pulse_train(plant, 0.6, 15)
        pulse_train(plant, 0.9, 10, extend=False)
    assert np.allclose(fast.full_state, slow.full_state, rtol=1e-9, atol=1e-12)


def test_series_orifices():
    assert series_area(0.0, 1.0) == 0.0 and series_area(1.0, 0.0) == 0.0
    assert series_area(1.0, 1.0) == pytest.approx(2 ** -0.5)
    assert series_area(1.0, 1e9) == pytest.approx(1.0)


def test_eq10_from_the_rigs_numbers_is_the_papers(rig):
    for _, paper, eq10, isothermal, adiabatic in stiffness_rows(rig):
        assert eq10 == pytest.approx(paper, rel=0.005)
        assert adiabatic == pytest.approx(isothermal * rig.chamber_polytropic_index)


def test_derived_rig_values(rig):
    # the rod from the regulators' force balance: 227/207 ~ A1/A2
    assert rig.area_blind_in2 / rig.area_rod_side_in2 == pytest.approx(227 / 207, rel=0.003)
    # the no-load mass from the 54 Hz resonance at 90 mm, 414 kPa (eq 9, gauge)
    a1 = rig.area_blind_in2 * 0.0254 ** 2
    k = 414e3 * a1 * (1 / 0.090 + 1 / (0.1016 - 0.090))
    assert rig.mass_lb_s2_in * 175.1268 == pytest.approx(k / (2 * np.pi * 54.0) ** 2, rel=0.01)


# ---- the potentiometer ----

def test_potentiometer_counts_quantize_clamp_and_repeat(rig):
    quiet = Potentiometer(dataclasses.replace(rig, pot_noise_in=0.0))
    assert quiet.full_scale == 4095
    assert quiet.counts(0.0, 0) == 0 and quiet.counts(rig.stroke_in, 0) == 4095
    assert quiet.counts(-1.0, 0) == 0 and quiet.counts(9.0, 0) == 4095
    assert quiet.counts(2.0, 0) == round(2.0 / quiet.in_per_count)
    noisy = Potentiometer(rig)
    readings = [noisy.counts(2.0, k * noisy.sample_ns) for k in range(400)]
    assert readings == [noisy.counts(2.0, k * noisy.sample_ns) for k in range(400)]  # seeded by instant
    q = noisy.in_per_count  # the noise plus the quantization's q^2/12
    assert np.std(np.array(readings) * q) == pytest.approx((rig.pot_noise_in ** 2 + q * q / 12) ** 0.5, rel=0.15)
    other = Potentiometer(dataclasses.replace(rig, pot_seed=2))
    assert readings != [other.counts(2.0, k * other.sample_ns) for k in range(400)]
    assert noisy.last_sample_ns(2_500_000) == 2_000_000


def test_an_encoder_plant_has_no_potentiometer():
    with pytest.raises(ValueError, match="not a potentiometer"):
        Potentiometer(load_plant_params(DEFAULT_PARAMS_PATH))


# ---- located errors ----

def _errors(tmp_path, old, new):
    assert old in TEXT, old
    edited = TEXT.replace(old, new, 1)
    path = tmp_path / "bad.yaml"
    path.write_text(edited, encoding="utf-8")
    with pytest.raises(SourceErrors) as info:
        load_plant_params(path)
    return str(path), str(info.value), edited


@pytest.mark.parametrize("old, new, needle, message", [
    ("exhaust_area: {value: 0.203, unit: mm^2", "exhaust_area: {value: 0.203, unit: in^2", "exhaust_area:",
     "valve.exhaust_area has unit 'in^2', expected 'mm^2'"),
    ("drop_out: {value: 0.6065", "drop_out: {value: 0.8", "drop_out:",
     "valve.drop_out = 0.8 must be below valve.pull_in = 0.7135"),
    ("pull_in: {value: 0.7135", "pull_in: {value: 1.5", "pull_in:", "valve.pull_in = 1.5 must be between 0 and 1"),
    ("rod_regulator_pressure: {value: 47.62", "rod_regulator_pressure: {value: 120.0", "rod_regulator_pressure:",
     "valve.rod_regulator_pressure = 120 psia must lie above atmospheric pressure and at most the supply pressure"),
    ("model: potentiometer", "model: lvdt", "model: lvdt", "sensor.model 'lvdt' is not one of encoder, potentiometer"),
    ("adc_bits: {value: 12", "adc_bits: {value: 12.5", "adc_bits:", "sensor.adc_bits = 12.5 must be a whole number of bits"),
    ("  noise: {value: 0.0004", "  nosie: {value: 0.0004", "nosie:", "unknown key 'nosie' in section 'sensor' (model potentiometer)"),
    ("model: solenoid_fill_exhaust", "model: solenoid", "model: solenoid",
     "valve.model 'solenoid' is not one of mpye5, proportional_3_2_pair, solenoid_fill_exhaust"),
])
def test_seed001_file_mistakes_are_located(tmp_path, old, new, needle, message):
    path, text, edited = _errors(tmp_path, old, new)
    line = next(i for i, li in enumerate(edited.splitlines(), 1) if needle in li)
    assert f"{path}:{line}:" in text and message in text, text


def test_a_missing_solenoid_parameter_is_named(tmp_path):
    line = next(li for li in TEXT.splitlines() if "travel_time_constant:" in li)
    _, text, _ = _errors(tmp_path, line + "\n", "")
    assert "section 'valve' (model solenoid_fill_exhaust) needs the key 'travel_time_constant'" in text
