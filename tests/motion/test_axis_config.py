"""The project's `plant:` and `axes:` keys: a good configuration reaches the axis, and every
mistake is a `SourceErrors` naming FILE:LINE(:COL), which `softplc check` prints (exit 2, no
traceback)."""

from __future__ import annotations

import pytest

import softplc
from softplc.apps.cli import main
from softplc.core.errors import SourceErrors
from softplc.motion.axis import DEFAULT_GAINS

MI = "MOTION_INSTRUCTION"
RUNGS = ["MSO(Axis1,S);", "GSV(AXIS,Axis1,PositionProportionalGain,Kp)GSV(AXIS,Axis1,OutputFilterBandwidth,Bw);"]
TAGS = {"S": MI, "Kp": "REAL", "Bw": "REAL"}


def test_configuration_reaches_the_axis(motion_plc):
    ctl = motion_plc(RUNGS, TAGS, axis={
        "x0_in": 2.0, "coarse_update_us": 1000, "report_delay_s": 0.05, "output_filter": "euler", "dac_bits": 12,
        "stop_in": 5.0, "description": "vertical axis",
        "attributes": {"positionproportionalgain": 0.001, "OutputFilterBandwidth": 200.0},  # names are case-insensitive
    })
    ax = ctl.module("M02AE").axis("axis1")
    cfg = ax.config
    assert (cfg.x0_in, cfg.coarse_update_us, cfg.report_delay_s, cfg.output_filter, cfg.dac_bits, cfg.stop_in) == (
        2.0, 1000, 0.05, "euler", 12, 5.0)
    assert ax.coarse_steps == 20 and ax.delay_updates == 250
    assert cfg.gains == dict(DEFAULT_GAINS, PositionProportionalGain=0.001, OutputFilterBandwidth=200.0)
    ctl.run_for(0.01)
    assert ctl.read("Kp") == pytest.approx(0.001) and ctl.read("Bw") == 200.0
    assert ax.trace()[0, 1] == 2.0  # the payload starts at x0_in


def test_default_plant_is_the_shipped_file(motion_project, tmp_path):
    path = motion_project(RUNGS, TAGS)
    text = path.read_text().splitlines()
    path.write_text("\n".join(line for line in text if not line.startswith("plant:")) + "\n")
    ctl = softplc.load(path)
    assert ctl.module("M02AE").axis().plant.stroke_in == 7.0


def _located(err, path, needle: str | None):
    """The error names `path` and the line where `needle` is written, its column at `needle`
    itself or at the value written after `needle:`."""
    assert err.loc is not None and err.loc.file == str(path) and err.loc.line > 0
    line = path.read_text().splitlines()[err.loc.line - 1]
    if needle is not None:
        assert needle in line, f"{err} points at {line!r}"
        if err.loc.col:
            col = err.loc.col - 1
            assert line[col:].startswith(needle) or line[:col].rstrip().endswith(needle + ":"), \
                f"{err}: column {err.loc.col} of {line!r}"
    return line


# (axis settings, what the message says, text on the line the error points at)
AXIS_MISTAKES = [
    ({"x0": 1.0}, "unknown key 'x0' in axis 'Axis1'", "x0:"),
    ({"x0_in": -0.5}, "'x0_in' must be a number >= 0", "x0_in"),
    ({"dac_bits": 15.5}, "'dac_bits' must be an integer >= 0", "dac_bits"),
    ({"attributes": {"PositionGain": 1.0}}, "unknown AXIS attribute 'PositionGain'", "PositionGain"),
    ({"attributes": {"PositionIntegralGain": -0.0006}}, "PositionIntegralGain must be a finite number >= 0", "PositionIntegralGain"),
    ({"attributes": {"OutputFilterBandwidth": 0.0}}, "OutputFilterBandwidth must be > 0 Hz", "OutputFilterBandwidth"),
    ({"attributes": [1, 2]}, "'attributes' must be a mapping", "- 1"),  # block style: the value is the next line
    ({"output_filter": "eular"}, "output_filter must be one of exact, euler, not 'eular'", "output_filter"),
    ({"coarse_update_us": 300}, "coarse_update_us must be a whole number of servo periods", None),
    ({"coarse_update_us": 2010}, "coarse_update_us must be a whole number", None),
    ({"x0_in": 8.0}, "must lie in the 7.0 in stroke", None),
    ({"x0_in": 3.0, "stop_in": 2.0}, "x0_in (3.0 in) is beyond stop_in (2.0 in)", "x0_in"),
    ({"tune_position_ratio": 0.0}, "'tune_position_ratio' must be a number > 0", "tune_position_ratio"),
    ({"tune_timeout_s": 100.0}, "'tune_timeout_s' must be a number > 0 and <= 60.0", "tune_timeout_s"),
    ({"attributes": {"DampingFactor": -0.8}}, "DampingFactor must be a finite number >= 0", "DampingFactor"),
    ({"attributes": {"ServoPolarityBits": 4}}, "ServoPolarityBits must be 0-3 (bit 0 feedback", "ServoPolarityBits"),
    ({"attributes": {"ServoPolarityBits": 1.5}}, "ServoPolarityBits must be 0-3", "ServoPolarityBits"),
]


@pytest.mark.parametrize("axis, message, needle", AXIS_MISTAKES)
def test_axis_mistakes_are_source_errors(motion_project, capsys, axis, message, needle):
    path = motion_project(RUNGS, TAGS, axis=axis)
    with pytest.raises(SourceErrors) as info:
        softplc.load(path)
    errors = info.value.errors
    assert len(errors) == 1, str(info.value)
    assert message in errors[0].message
    _located(errors[0], path, needle)
    assert str(info.value).startswith(f"{path}:{errors[0].loc.line}")
    assert main(["check", str(path)]) == 2
    out = capsys.readouterr()
    assert out.err.strip() == str(info.value) and "Traceback" not in out.err + out.out


def test_several_axis_mistakes_are_reported_together(motion_project):
    path = motion_project(RUNGS, TAGS, axes={
        "Axis1": {"x0_in": -1.0, "output_filter": "fast"},
        "Axis2": {"attributes": {"OutputScaling": -1.0}, "colour": "red"},
    })
    with pytest.raises(SourceErrors) as info:
        softplc.load(path)
    text = str(info.value)
    assert len(info.value.errors) == 4
    for needle in ("x0_in", "output_filter", "OutputScaling", "colour"):
        assert needle in text
    assert all(e.loc.file == str(path) and e.loc.line > 0 for e in info.value.errors)


def test_axes_must_be_a_mapping(motion_project):
    path = motion_project(RUNGS, TAGS, axes=["Axis1"])
    with pytest.raises(SourceErrors) as info:
        softplc.load(path)
    (err,) = [e for e in info.value.errors if "'axes' must be a mapping" in e.message]
    _located(err, path, None)


def test_missing_plant_file(motion_project, capsys):
    path = motion_project(RUNGS, TAGS, plant="no_such_plant.yaml")
    with pytest.raises(SourceErrors) as info:
        softplc.load(path)
    (err,) = info.value.errors
    assert "plant file 'no_such_plant.yaml' not found" in err.message
    _located(err, path, "no_such_plant.yaml")
    assert main(["check", str(path)]) == 2
    out = capsys.readouterr()
    assert f"{path}:{err.loc.line}" in out.err and "Traceback" not in out.err


def test_plant_file_with_a_negative_mass(motion_project, plant_file, tmp_path, capsys):
    text = plant_file.read_text()
    bad = text.replace("mass: {value: 0.0628", "mass: {value: -0.0628")
    assert bad != text
    plant = tmp_path / "negative_mass.yaml"
    plant.write_text(bad)
    path = motion_project(RUNGS, TAGS, plant="negative_mass.yaml")
    with pytest.raises(SourceErrors) as info:
        softplc.load(path)
    (err,) = info.value.errors
    assert "payload.mass" in err.message and "must be > 0" in err.message
    # the error is in the plant file, at the mass line
    assert err.loc.file == str(plant)
    assert "mass: {value: -0.0628" in bad.splitlines()[err.loc.line - 1]
    assert main(["check", str(path)]) == 2
    out = capsys.readouterr()
    assert out.err.strip() == str(err) and "Traceback" not in out.err


@pytest.mark.parametrize("axis, needle", [
    ({"report_delay_s": 0.1, "coarse_update_us": 300}, "coarse_update_us"),
    ({"report_delay_s": 0.1, "x0_in": 8.0}, "x0_in"),
])
def test_build_errors_point_at_the_offending_key(motion_project, axis, needle):
    path = motion_project(RUNGS, TAGS, axis=axis)
    with pytest.raises(SourceErrors) as info:
        softplc.load(path)
    (err,) = info.value.errors
    _located(err, path, needle)


@pytest.mark.parametrize("axis", [{"report_delay_s": "soon"}, {"x0_in": None}])
def test_non_numeric_axis_value_is_a_source_error(motion_project, axis):
    path = motion_project(RUNGS, TAGS, axis=axis)
    with pytest.raises(SourceErrors) as info:
        softplc.load(path)
    (err,) = info.value.errors
    assert "must be a number" in err.message
    _located(err, path, next(iter(axis)))
