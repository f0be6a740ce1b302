"""An M02AE axis on a plant whose `sensor:` is an A/D position sensor (seed 002's 12-bit ADC):
the feedback is the conversion held, the same numbers as the rig module's potentiometer, in numba
and in Python; the encoder stays the default."""

import numpy as np
import pytest

from softplc.motion import AxisConfig, ServoAxis
from softplc.motion import axis_vectors as L
from softplc.plant.params import DEFAULT_PARAMS_PATH, load_plant_params
from softplc.plant.potentiometer import Potentiometer

SEED002 = DEFAULT_PARAMS_PATH.parent / "seed002_rig.yaml"


@pytest.fixture(scope="module")
def rig():
    return load_plant_params(SEED002)




def test_the_feedback_is_the_held_conversion(rig):
    axis = ServoAxis(AxisConfig("A", x0_in=2.0), rig)
    pot = Potentiometer(rig)
    assert axis.S[L.ENC_POS_IN] == pot.counts(2.0, 0) * pot.in_per_count
    axis.S[L.MODE], axis.S[L.DIRECT_V] = L.MODE_DIRECT, 1.0  # direct drive, 1 V: the rod moves
    rows = []
    for k in range(1, 1001):  # 50 ms in 50 µs steps
        axis.advance(k * 50_000)
        rows.append((k, float(axis.S[0]), float(axis.S[L.ENC_POS_IN])))
    for k, x, fb in rows:
        if k % 20 == 0:  # a conversion every 1 ms: the counts of the position at that step
            assert fb == pot.counts(x, k * 50_000) * pot.in_per_count
    held = [fb for k, _, fb in rows if 20 <= k < 40]
    assert len(set(held)) == 1  # held between conversions
    assert rows[-1][1] > 2.0 + 10 * pot.in_per_count  # it moved, and the feedback followed
    assert abs(rows[-1][2] - rows[-1][1]) < 0.05


def test_numba_and_python_agree_with_the_adc(rig):
    axes = [ServoAxis(AxisConfig("A", x0_in=1.0), rig, use_numba=nb) for nb in (True, False)]
    for axis in axes:
        axis.S[L.MODE], axis.S[L.DIRECT_V] = L.MODE_DIRECT, 0.8
        axis.advance(300_000_000)
    assert np.allclose(axes[0].S, axes[1].S, rtol=1e-9, atol=1e-12)
    assert np.allclose(axes[0].trace(), axes[1].trace(), rtol=1e-9, atol=1e-12)


def test_the_dissertation_plant_keeps_its_encoder():
    params = load_plant_params(DEFAULT_PARAMS_PATH)
    assert params.sensor_model == "encoder"
    axis = ServoAxis(AxisConfig("A", x0_in=0.5), params)
    assert axis.S[L.ENC_POS_IN] == 0.5  # 500 counts of 0.001 in
