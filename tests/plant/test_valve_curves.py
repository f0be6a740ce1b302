"""`valve.flow_curve` (softplc.plant.valve_curves, docs/plant.md "Valve flow curves"): the 3/2 pair
run as one spool whose open paths follow a measured flow curve, its loader checks, and the
catalogue variant of seed 003's finger."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from softplc.core.errors import SourceErrors
from softplc.plant.model import PneumaticPlant
from softplc.plant.params import load_plant_params
from softplc.plant.valve_curves import FESTO_MPYE_2006
from softplc.plant.valve_pair import pair_flows_scfm
from softplc.plant.vectors import pack_params

ROOT = Path(__file__).resolve().parents[2]
FINGER = ROOT / "plant" / "seed003_finger.yaml"
CATALOGUE = ROOT / "plant" / "seed003_finger_catalogue.yaml"


def _share(u_v: float) -> float:
    """The curve's flow share at the spool signal 5 V + u (by hand, from its points)."""
    volts, percent = zip(*FESTO_MPYE_2006.points)
    return float(np.interp(5.0 + u_v, volts, percent)) / 100.0


@pytest.mark.parametrize("u_v", [0.05, 0.3, -0.3, 0.5, -1.2, 2.5, -3.0])
def test_each_open_path_has_the_curves_share_of_the_full_opening(u_v):
    """With the curve a command u opens each path to gain x 5 V x share(5 + u): exactly the area
    the linear law opens at 5 V x share, in the same direction (the pressures stay the file's)."""
    curve = load_plant_params(CATALOGUE)
    linear = load_plant_params(FINGER)
    p_curve, p_linear = pack_params(curve, curve.stroke_in), pack_params(linear, linear.stroke_in)
    for p1, p2 in ((40.0, 40.0), (70.0, 25.0), (20.0, 80.0)):
        equivalent = 5.0 * _share(u_v) * np.sign(u_v)
        # (equal but for the rounding of (5 + u') - 5 in the linear law)
        assert pair_flows_scfm(p1, p2, u_v, p_curve) == pytest.approx(pair_flows_scfm(p1, p2, equivalent, p_linear), rel=1e-12)


def test_the_null_region_passes_a_tenth_of_the_linear_laws_flow():
    """0.1 V off centre: the catalogue's 0.2 % of nominal against the linear law's 2 %."""
    curve, linear = load_plant_params(CATALOGUE), load_plant_params(FINGER)
    q_curve = pair_flows_scfm(40.0, 40.0, -0.09, pack_params(curve, curve.stroke_in))
    q_linear = pair_flows_scfm(40.0, 40.0, -0.09, pack_params(linear, linear.stroke_in))
    assert 0.08 < q_curve[0] / q_linear[0] < 0.14 and 0.08 < q_curve[1] / q_linear[1] < 0.14
    assert pair_flows_scfm(40.0, 40.0, 0.0, pack_params(curve, curve.stroke_in)) == (0.0, 0.0)


def test_the_compiled_and_python_kernels_agree_with_the_curve():
    params = load_plant_params(CATALOGUE)
    runs = []
    for use_numba in (True, False):
        plant = PneumaticPlant(params, x0_in=0.2, use_numba=use_numba)
        runs.append(np.vstack([plant.trace(u, 400) for u in (0.4, -0.2, 0.05)]))
    assert np.array_equal(runs[0], runs[1])


def _variant(tmp_path, text: str) -> Path:
    path = tmp_path / "variant.yaml"
    path.write_text(f"base: {FINGER}\n{text}", encoding="utf-8")
    return path


@pytest.mark.parametrize("text, where, message", [
    ("valve:\n  flow_curve: festo\n", "variant.yaml:3:15", "valve.flow_curve 'festo' is not one of linear, festo_mpye_2006"),
    ("valve:\n  flow_curve: festo_mpye_2006\n  signal_max: {value: 5.0, unit: V, source: x}\n", "variant.yaml:4:15",
     "valve.signal_max = 5 V must be 10 V with valve.flow_curve festo_mpye_2006"),
    ("valve:\n  flow_curve: festo_mpye_2006\n  dead_zone_low: {value: 4.8, unit: V, source: x}\n", "variant.yaml:4:18",
     "valve.dead_zone_low = 4.8 V must be 5 V with valve.flow_curve festo_mpye_2006"),
])
def test_curve_mistakes_are_located(tmp_path, text, where, message):
    with pytest.raises(SourceErrors) as exc:
        load_plant_params(_variant(tmp_path, text))
    out = str(exc.value)
    assert message in out and where in out, out
