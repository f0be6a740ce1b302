"""Loading plant/festo_dng50_mpye5.yaml, and the located errors bad files produce."""

import math
import re

import pytest

from softplc.core.errors import SourceErrors
from softplc.plant import DEFAULT_PARAMS_PATH, load_plant_params

TEXT = DEFAULT_PARAMS_PATH.read_text(encoding="utf-8")


def test_default_file_loads_with_table5_geometry(params):
    # Table 5: 50 mm bore, 25 mm rod; 6.3 quotes the rod-end volume A2*L as 16.0 in^3
    assert params.area_blind_in2 == pytest.approx(math.pi / 4 * (50 / 25.4) ** 2)
    assert params.area_rod_side_in2 * params.stroke_in == pytest.approx(16.0, abs=0.05)
    assert params.effective_stiction_lb == pytest.approx(4.9 * 94.7 / 14.7)
    assert params.flow_factor == 0.75 and params.dt_s == 50e-6 and params.substeps == 1


def _load_edited(tmp_path, old: str, new: str):
    assert old in TEXT
    path = tmp_path / "bad.yaml"
    path.write_text(TEXT.replace(old, new, 1), encoding="utf-8")
    with pytest.raises(SourceErrors) as info:
        load_plant_params(path)
    return path, str(info.value)


def _line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


@pytest.mark.parametrize(
    "old, new, message",
    [
        ("mass: {value: 0.0628", "mass: {value: -0.0628", "payload.mass = -0.0628 must be > 0"),
        ("  stiction: {value: 4.9", "  stickshun: {value: 4.9", "unknown key 'stickshun'"),
        ("viscous: {value: 0.125, unit: lb*s/in,", "viscous: {value: 0.125,",
         "needs the key 'unit'"),
        ("stroke: {value: 7.0, unit: in,", "stroke: {value: 7.0, unit: mm,",
         "has unit 'mm', expected 'in'"),
        ("gravity: {value: 386.09", "gravity: {value: fast", "value 'fast' is not a number"),
        ("time_step: {value: 5.0e-5", "time_step: {value: 5e-5", "write 1.0e-3"),
        ("flow_scaling: true", "flow_scaling: 0.75", "must be true or false"),
        ("substeps: {value: 1,", "substeps: {value: 2.5,", "whole number"),
        ('substeps: {value: 1, unit: "1"', "substeps: {value: 1, unit: 1", 'write unit: "1"'),
    ],
)
def test_bad_entries_are_reported_at_their_line(tmp_path, old, new, message):
    path, text = _load_edited(tmp_path, old, new)
    edited = TEXT.replace(old, new, 1)
    line = _line_of(edited, new)
    assert re.search(rf"^{re.escape(str(path))}:{line}:\d+: .*{re.escape(message)}", text, re.M), text


def test_several_errors_are_reported_together(tmp_path):
    edited = TEXT.replace("mass: {value: 0.0628", "mass: {value: 0").replace(
        "stroke: {value: 7.0, unit: in,", "stroke: {value: 7.0, unit: ft,")
    path = tmp_path / "two.yaml"
    path.write_text(edited, encoding="utf-8")
    with pytest.raises(SourceErrors) as info:
        load_plant_params(path)
    assert len(info.value.errors) == 2


def test_missing_section_and_cross_checks(tmp_path):
    _, text = _load_edited(tmp_path, "payload:\n  mass:", "payloads:\n  mass:")
    assert "unknown key 'payloads'" in text and "needs the key 'payload'" in text
    _, text = _load_edited(tmp_path, "rod_diameter: {value: 25.0", "rod_diameter: {value: 55.0")
    assert "must be smaller than cylinder.bore_diameter" in text


def test_malformed_yaml_and_missing_file_are_source_errors(tmp_path):
    _, text = _load_edited(tmp_path, "environment:\n", "environment: [\n")
    assert "malformed YAML" in text
    with pytest.raises(SourceErrors, match="cannot read file"):
        load_plant_params(tmp_path / "nope.yaml")
