"""The project's `axes:` section: one entry per servo axis, checked with file:line errors.

    plant: ../plant/festo_dng50_mpye5.yaml   # the simulated cylinder every axis drives
    axes:
      Axis1:
        x0_in: 0.5                 # payload at rest here at t = 0
        coarse_update_us: 2000     # motion planner period (multiple of the 200 µs servo update)
        report_delay_s: 0.1        # positions reach the controller this late (Fig 64)
        attributes:                # initial AXIS attribute values (default: Table 10)
          PositionProportionalGain: 0.00086

See docs/project-format.md for every key.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields
from typing import Any

from softplc.core.errors import ErrorCollector, SourceErrors, brief
from softplc.core.tags import is_name
from softplc.core.yaml_source import YMap, check_keys, finite_number
from softplc.motion.axis import DEFAULT_GAINS, AxisConfig, ServoAxis
from softplc.motion.m02ae import M02AE
from softplc.plant.params import DEFAULT_PARAMS_PATH, PlantParams, load_plant_params
from softplc.project.registry import Registry

# key: (type, minimum, exclusive minimum, maximum or None). The maxima keep a build small and
# quick: the axis allocates its position ring for report_delay_s plus a 60 s averaging window (a
# 10 s delay at the shortest, 50 µs, servo period is 200 000 rows), the DAC's step is 2**-dac_bits
# of its range, and a period beyond a second is no servo module's (the M02AE's is 200 µs).
_NUMBERS: dict[str, tuple[type, float, bool, float | None]] = {
    "x0_in": (float, 0.0, False, None),  # both within the plant's stroke (build_module)
    "stop_in": (float, 0.0, True, None),
    "servo_period_us": (int, 0, True, 1_000_000),
    "coarse_update_us": (int, 0, True, 1_000_000),
    "sample_period_us": (int, 0, True, 1_000_000),
    "report_delay_s": (float, 0.0, False, 10.0),
    "velocity_window_s": (float, 0.0, True, 60.0),
    "dac_bits": (int, 0, False, 32),
    "output_limit_v": (float, 0.0, True, None),
    "home_position_in": (float, 0.0, False, None),
    "home_speed_in_s": (float, 0.0, True, None),
    "tune_position_ratio": (float, 0.0, True, None),  # MRAT / MAAT constants (softplc.motion.autotune)
    "tune_integrator_ratio": (float, 0.0, False, None),
    "tune_timeout_s": (float, 0.0, True, 60.0),
}
_FILTERS = ("exact", "euler")
_SIGNED_GAINS = {"OutputOffset", "FrictionCompensation"}
_POLARITY_VALUES = (0, 1, 2, 3)  # ServoPolarityBits: its two bits (softplc.motion.axis POLARITY_*)
AXIS_KEYS = set(_NUMBERS) | {"output_filter", "overtravel_fault", "attributes", "description"}  # + AXIS_BACKENDS
assert AXIS_KEYS - {"attributes", "description"} <= {f.name for f in fields(AxisConfig)}


def _number(entry: YMap, key: str, errors: ErrorCollector) -> Any:
    kind, minimum, exclusive, maximum = _NUMBERS[key]
    v = entry[key]
    ok = finite_number(v) is not None and (isinstance(v, int) if kind is int else True)  # 10**400: not finite
    if not ok or (v <= minimum if exclusive else v < minimum) or (maximum is not None and v > maximum):
        what = "an integer" if kind is int else "a number"
        upper = f" and <= {maximum!r}" if maximum is not None else ""
        errors.add(f"'{key}' must be {what} {'>' if exclusive else '>='} {minimum:g}{upper}, not {brief(v, 60)}", entry.value_loc(key))
        return None
    return kind(v)


def _attributes(section: Any, errors: ErrorCollector, where) -> dict[str, float]:
    gains = dict(DEFAULT_GAINS)
    if not isinstance(section, YMap):
        errors.add("'attributes' must be a mapping of AXIS attribute: value", where)
        return gains
    known = {k.casefold(): k for k in DEFAULT_GAINS}
    for key, v in section.items():
        name = known.get(str(key).casefold())
        if name is None:
            errors.add(f"unknown AXIS attribute '{key}' (settable: {', '.join(DEFAULT_GAINS)})", section.key_loc(key))
            continue
        if finite_number(v) is None or (v < 0 and name not in _SIGNED_GAINS):
            sign = "a finite number" if name in _SIGNED_GAINS else "a finite number >= 0"
            errors.add(f"{name} must be {sign}, not {v!r}", section.value_loc(key))
            continue
        if name == "OutputFilterBandwidth" and v <= 0:
            errors.add(f"OutputFilterBandwidth must be > 0 Hz, not {v!r}", section.value_loc(key))
            continue
        if name == "ServoPolarityBits" and v not in _POLARITY_VALUES:
            errors.add(f"ServoPolarityBits must be 0-3 (bit 0 feedback, bit 1 servo output negative), not {v!r}", section.value_loc(key))
            continue
        gains[name] = float(v)
    return gains


@dataclass
class AxisBackend:
    """Something other than the simulated plant that runs an axis, selected by an axis key (the
    drive add-on's `drive:`: a networked drive). `parse(value, errors, loc)` checks the key's
    value (None if wrong); `make_axis(config, plant)` builds the axis."""

    parse: Callable[[Any, ErrorCollector, Any], dict | None]
    make_axis: Callable[[AxisConfig, PlantParams], ServoAxis]


AXIS_BACKENDS: Registry[AxisBackend] = Registry("axis key")


def parse_axes(section: Any, errors: ErrorCollector, where) -> list[AxisConfig]:
    """Axis configurations of an `axes:` mapping; every mistake goes to `errors`."""
    if not isinstance(section, YMap) or not section:
        errors.add("'axes' must be a mapping of axis name: settings", where)
        return []
    axes = []
    for name, entry in section.items():
        if not is_name(name):
            errors.add(f"bad axis name {name!r} (letters, digits and _, starting with a letter or _, at most 40)", section.key_loc(name))
            continue
        if entry is None:
            entry = YMap()
            entry.loc, entry.key_locs, entry.value_locs = section.value_loc(name), {}, {}
        if not isinstance(entry, YMap):
            errors.add(f"axis '{name}' must be a mapping of settings", section.value_loc(name))
            continue
        backends = {}
        for key in entry:
            backend = AXIS_BACKENDS.get(str(key)) if key not in AXIS_KEYS else None
            if backend is not None:
                backends[str(key)] = backend
        allowed = AXIS_KEYS | (set(AXIS_BACKENDS.names()) if set(entry) - AXIS_KEYS - set(backends) else set(backends))
        for e in check_keys(entry, allowed, f"axis '{name}'"):
            errors.extend(e)
        if len(backends) > 1:
            errors.add(f"axis '{name}' can run on one of {', '.join(backends)}, not all", entry.loc)
        cfg = AxisConfig(str(name))
        for key in _NUMBERS:
            if key in entry:
                v = _number(entry, key, errors)
                if v is not None:
                    setattr(cfg, key, v)
        if "output_filter" in entry:
            if entry["output_filter"] not in _FILTERS:
                errors.add(f"output_filter must be one of {', '.join(_FILTERS)}, not {entry['output_filter']!r}", entry.value_loc("output_filter"))
            else:
                cfg.output_filter = str(entry["output_filter"])
        if "overtravel_fault" in entry:
            if not isinstance(entry["overtravel_fault"], bool):
                errors.add(f"overtravel_fault must be true or false, not {entry['overtravel_fault']!r}", entry.value_loc("overtravel_fault"))
            else:
                cfg.overtravel_fault = entry["overtravel_fault"]
        for key, backend in backends.items():
            settings = backend.parse(entry[key], errors, entry.value_loc(key))
            if settings is not None:
                cfg.backend = (key, settings)
        if "attributes" in entry:
            cfg.gains = _attributes(entry["attributes"], errors, entry.value_loc("attributes"))
        if cfg.stop_in is not None and cfg.x0_in > cfg.stop_in:
            errors.add(f"x0_in ({cfg.x0_in} in) is beyond stop_in ({cfg.stop_in} in)", entry.value_loc("x0_in") if "x0_in" in entry else entry.loc)
        cfg.loc = entry.loc
        cfg.value_locs = {str(k): entry.value_loc(k) for k in entry}
        axes.append(cfg)
    return axes


def build_module(axes: list[AxisConfig], plant_path, use_numba: bool | None = None) -> M02AE:
    """The M02AE with one simulated axis per config, all driving the plant of `plant_path`
    (None: the built-in Festo DNG-50-200 / MPYE-5 file), or `plant_path` itself when it is
    already `PlantParams` (a variant made with `dataclasses.replace`, e.g. by an experiment); an
    axis with a backend key (`AXIS_BACKENDS`) is built by its backend. Raises SourceErrors."""
    params = plant_path if isinstance(plant_path, PlantParams) else load_plant_params(plant_path or DEFAULT_PARAMS_PATH)
    errors = ErrorCollector()
    built = []
    for cfg in axes:
        stop = params.stroke_in if cfg.stop_in is None else cfg.stop_in
        if stop > params.stroke_in or cfg.x0_in > stop:
            key = "stop_in" if stop > params.stroke_in else "x0_in"
            errors.add(f"axis '{cfg.name}': x0_in {cfg.x0_in} in and stop_in {stop} in must lie in the {params.stroke_in} in stroke", cfg.value_locs.get(key, cfg.loc))
            continue
        try:
            if cfg.backend is not None:
                built.append(AXIS_BACKENDS.get(cfg.backend[0]).make_axis(cfg, params))
            else:
                built.append(ServoAxis(cfg, params, use_numba=use_numba))
        except ValueError as exc:  # its message starts with the offending key
            errors.add(f"axis '{cfg.name}': {exc}", cfg.value_locs.get(str(exc).split()[0], cfg.loc))
    if errors.errors:
        raise SourceErrors(errors.errors)
    return M02AE(built)
