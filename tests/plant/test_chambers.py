"""The chamber part: adiabatic by default (n = k, SIM8), polytropic with `cylinder.polytropic_index`."""

import dataclasses

import numpy as np
import pytest

from softplc.core.errors import SourceErrors
from softplc.plant.cylinder import euler_step
from softplc.plant.params import DEFAULT_PARAMS_PATH, load_plant_params
from softplc.plant.vectors import DX, KAPPA, P1, P2, POLYTROPIC, STATE_SIZE, X, pack_params

SEED001 = DEFAULT_PARAMS_PATH.parent / "seed001_rig.yaml"


def test_the_index_defaults_to_the_specific_heat_ratio():
    p = load_plant_params(DEFAULT_PARAMS_PATH)
    assert p.polytropic_index is None and p.chamber_polytropic_index == p.specific_heat_ratio
    v = pack_params(p, p.stroke_in)
    assert v[POLYTROPIC] == v[KAPPA]


@pytest.mark.parametrize("n", [1.0, 1.2])
def test_the_compression_rate_scales_with_the_index(n):
    """Sealed chambers (seed 001's coils all off) under a moving piston: dP/dt = -n*P*A*v/V."""
    base = load_plant_params(SEED001)
    rates = []
    for params in (base, dataclasses.replace(base, polytropic_index=n)):
        v = pack_params(params, params.stroke_in)
        state = np.zeros(STATE_SIZE)
        state[X], state[DX], state[P1], state[P2] = 2.0, 1.0, 40.0, 40.0
        ok, q1, q2 = euler_step(state, v, 0.0, 1e-6)
        assert ok and q1 == q2 == 0.0
        rates.append((state[P1] - 40.0, state[P2] - 40.0))
    assert rates[1][0] / rates[0][0] == pytest.approx(n / base.specific_heat_ratio, rel=1e-9)
    assert rates[1][1] / rates[0][1] == pytest.approx(n / base.specific_heat_ratio, rel=1e-9)


def test_an_index_out_of_range_is_located(tmp_path):
    text = SEED001.read_text(encoding="utf-8")
    old = "  stroke: {value: 4.0"
    edited = text.replace(old, "  polytropic_index: {value: 2.0, unit: \"1\"}\n" + old, 1)
    path = tmp_path / "bad.yaml"
    path.write_text(edited, encoding="utf-8")
    with pytest.raises(SourceErrors) as info:
        load_plant_params(path)
    line = next(i for i, li in enumerate(edited.splitlines(), 1) if "polytropic_index" in li)
    assert f"{path}:{line}:" in str(info.value) and "must be from 1 (isothermal) to 1.67" in str(info.value)
