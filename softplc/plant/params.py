"""Plant parameters: the typed `PlantParams` record and its loader from a located YAML file.

Every parameter in the file is written `{value: NUMBER, unit: "UNIT", source: "..."}`; the unit
must be exactly the one listed in `_SCHEMA` (the loader checks, it never converts).  Switches
(`corrections.friction_pressure_scaling`, `corrections.flow_scaling`) are plain booleans.  All
mistakes are collected and raised together as `SourceErrors` naming FILE:LINE:COL.

The `friction` section may name its model, `model: sim8 | stribeck | lugre` (sim8 when absent);
each model has its own parameter set (`_FRICTION_SCHEMA`, docs/plant.md "Friction models").
So may the `valve` section, `model: mpye5 | proportional_3_2_pair | solenoid_fill_exhaust` (mpye5
when absent, `_VALVE_SCHEMA`, docs/plant.md "Valve models"); the `plumbing` section and
`flow_model.isa_constant` belong to the mpye5 only.  The optional `sensor` section is `model:
encoder` (the default: the axis's Blue Ox encoder) or `potentiometer` (an A/D position sensor,
`_SENSOR_SCHEMA`).  `payload.inclination` (deg, optional, 90 = vertical with the payload below
the rod when absent) scales the weight term; `cylinder.polytropic_index` (optional, the specific
heat ratio when absent: adiabatic) is the chambers' n.

The MPYE-5 names its law near null with `valve.null_model: sim8 | overlap_leakage` (sim8 when
absent, `_MPYE5_NULL_SCHEMA`), and the optional `reset` section the start state, `state:
null_equilibrium | pressure_balance` (docs/plant.md "Valve near null", "Start state").

`base: OTHER.yaml` (relative to the file) composes a rig from another file: its sections are
laid on the base's key by key, so a variant states only what differs, and `key: null` drops a
base's key (docs/plant.md).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from softplc.core.errors import (
    ErrorCollector,
    SourceError,
    SourceErrors,
    SourceLocation,
    brief,
)
from softplc.core.resources import shipped
from softplc.core.yaml_source import YMap, check_keys, finite_number, load_yaml
from softplc.plant.valve_curves import FLOW_CURVES

MM_PER_IN = 25.4


@dataclass(frozen=True)
class FlowPath:
    """One Table 4 flow-coefficient model: Cv = linear*d + quadratic*d^2, d = |x_spool| - offset."""

    offset_v: float
    linear_per_v: float
    quadratic_per_v2: float


@dataclass(frozen=True)
class PlantParams:
    """All plant constants, in the units their names say (in, lb, s, psia, degrees Rankine, V)."""

    p_atm_psia: float
    p_supply_psia: float
    temperature_r: float
    gravity_in_s2: float
    specific_heat_ratio: float
    gas_constant_in2_s2r: float
    bore_diameter_mm: float
    rod_diameter_mm: float
    stroke_in: float
    short_stroke_stop_in: float
    dead_volume_blind_in3: float
    dead_volume_rod_in3: float
    mass_lb_s2_in: float
    stiction_lb: float
    coulomb_lb: float
    viscous_lb_s_in: float
    stick_velocity_in_s: float
    spool_tau_s: float
    spool_limit_v: float
    cv_min: float
    supply_to_blind: FlowPath
    blind_to_exhaust: FlowPath
    supply_to_rod: FlowPath
    rod_to_exhaust: FlowPath
    blind_exhaust_edge_v: float
    blind_supply_edge_v: float
    rod_supply_edge_v: float
    rod_exhaust_edge_v: float
    supply_line_loss_psi_scfm2: float
    exhaust_line_loss_psi_scfm2: float
    chamber_line_loss_psi_scfm2: float
    isa_constant: float
    scfm_per_mass_flow: float
    friction_pressure_scaling: bool
    flow_scaling: bool
    flow_scale_factor: float
    dt_s: float
    substeps: int
    # friction family (docs/plant.md "Friction models"); the defaults are SIM8's model
    friction_model: str = "sim8"  # "sim8", "stribeck" or "lugre"
    stribeck_velocity_in_s: float = 0.0  # stribeck, lugre: v_s
    stribeck_exponent: float = 2.0  # lugre: n of eq 12 (stribeck: always 2)
    sigma0_lb_in: float = 0.0  # lugre: bristle stiffness
    sigma1_lb_s_in: float = 0.0  # lugre: bristle (micro-viscous) damping
    fluid_time_constant_s: float = 0.0  # lugre: T of eq 10
    film_velocity_in_s: float = 0.0  # lugre: v_b of eqs 15-16
    film_tau_accel_s: float = 0.0  # lugre: tau_hp of eq 14
    film_tau_decel_s: float = 0.0  # lugre: tau_hn
    film_tau_dwell_s: float = 0.0  # lugre: tau_h0
    # chambers: the polytropic index of eqs 28-29 (None: the specific heat ratio, adiabatic)
    polytropic_index: float | None = None
    # load orientation: 90 = vertical, payload below the rod (gravity extends), 0 = horizontal
    inclination_deg: float = 90.0
    # valve family (docs/plant.md "Valve models"); the defaults are the MPYE-5
    valve_model: str = "mpye5"  # "mpye5" or "proportional_3_2_pair"
    pair_centre_v: float = 0.0  # pair: u1 = centre + u, u2 = centre - u (seed 002 eq 19)
    pair_signal_min_v: float = 0.0  # pair: valve signal range (u1, u2 clamped)
    pair_signal_max_v: float = 0.0
    pair_dead_zone_low_v: float = 0.0  # pair: u_n
    pair_dead_zone_high_v: float = 0.0  # pair: u_m
    pair_supply_gain_m2_v: float = 0.0  # pair: K_V1 (building pressure)
    pair_exhaust_gain_m2_v: float = 0.0  # pair: K_V2 (exhausting pressure)
    pair_flow_curve: str = "linear"  # pair: "linear" (eq 1's K_V*|u - centre|) or a spool curve (plant.valve_curves)
    sol_regulator_blind_psia: float = 0.0  # solenoids: regulator behind the blind-end fill valve
    sol_regulator_rod_psia: float = 0.0  # solenoids: regulator behind the rod-end fill valve
    sol_fill_area_mm2: float = 0.0  # solenoids: effective flow area of one fill valve
    sol_exhaust_area_mm2: float = 0.0  # solenoids: effective flow area of the exhaust valve
    sol_coil_tau_s: float = 0.0  # solenoids: coil L/R time constant
    sol_travel_tau_s: float = 0.0  # solenoids: armature travel time constant
    sol_pull_in: float = 0.0  # solenoids: pull-in current (fraction of the steady current)
    sol_drop_out: float = 0.0  # solenoids: drop-out current (fraction)
    # position sensor (docs/plant.md "Sensors"): "encoder" (the axis's, configured there) or
    # "potentiometer" (a linear potentiometer read by an A/D converter, for rig modules)
    sensor_model: str = "encoder"
    # the MPYE-5 near null (docs/plant.md "Valve near null"): "sim8" (Cv_min, interpolated port
    # pressures) or "overlap_leakage" (both ports of a chamber open at once, smoothed edges, leakage)
    valve_null_model: str = "sim8"
    opening_width_v: float = 0.0  # overlap_leakage: softplus width of each path's opening edge
    land_leakage_cv: float = 0.0  # overlap_leakage: Cv of each path when closed (leakage past the lands)
    null_offset_v: float = 0.0  # overlap_leakage: spool position of the valve's flow null
    # start state (docs/plant.md "Start state"): "null_equilibrium" (a flow-free equilibrium at
    # the balancing spool) or "pressure_balance" (6.3: force balance at the spool reset_spool_v)
    reset_state: str = "null_equilibrium"
    reset_spool_v: float = 0.0  # pressure_balance: the spool's start position (the servo's 0 V)
    reset_blind_pressure_psia: float | None = None  # pressure_balance: P1 (None: its leak equilibrium)
    pot_range_in: float = 0.0  # potentiometer: travel from 0 to full-scale counts
    pot_adc_bits: int = 0  # potentiometer: A/D resolution (counts = 2^bits - 1 at full scale)
    pot_noise_in: float = 0.0  # potentiometer: standard deviation of the reading's noise
    pot_sample_period_s: float = 0.0  # potentiometer: A/D conversion period
    pot_seed: int = 0  # potentiometer: noise seed (the same seed, the same noise)
    # output linkage (docs/plant.md "Transmissions"): "linear" (the rod is the output), "wedge"
    # (seed 003: piston travel = ratio x finger travel) or "rack_pinion" (seed 004: piston travel
    # = pitch radius x table angle)
    transmission_model: str = "linear"
    wedge_ratio: float = 1.0  # wedge: piston travel per finger travel
    pitch_diameter_mm: float = 0.0  # rack_pinion: pinion pitch diameter

    @property
    def chamber_polytropic_index(self) -> float:
        """n of the chamber equations: `cylinder.polytropic_index`, else k (adiabatic, SIM8)."""
        return self.specific_heat_ratio if self.polytropic_index is None else self.polytropic_index

    @property
    def weight_acceleration_in_s2(self) -> float:
        """g*sin(inclination), the acceleration of the weight term along x; exactly g at 90 deg."""
        if self.inclination_deg == 90.0:
            return self.gravity_in_s2
        return self.gravity_in_s2 * math.sin(math.radians(self.inclination_deg))

    @property
    def area_blind_in2(self) -> float:
        """A1: piston area on the blind side (in^2)."""
        return math.pi / 4.0 * (self.bore_diameter_mm / MM_PER_IN) ** 2

    @property
    def area_rod_in2(self) -> float:
        """A_rod: rod cross-section (in^2), on which atmospheric pressure acts (eq 30)."""
        return math.pi / 4.0 * (self.rod_diameter_mm / MM_PER_IN) ** 2

    @property
    def area_rod_side_in2(self) -> float:
        """A2: annular piston area on the rod side (in^2)."""
        return self.area_blind_in2 - self.area_rod_in2

    @property
    def friction_scale(self) -> float:
        """Ps/Pa when the 6.3 friction correction is on, else 1."""
        return self.p_supply_psia / self.p_atm_psia if self.friction_pressure_scaling else 1.0

    @property
    def effective_stiction_lb(self) -> float:
        return self.stiction_lb * self.friction_scale

    @property
    def effective_coulomb_lb(self) -> float:
        return self.coulomb_lb * self.friction_scale

    @property
    def flow_factor(self) -> float:
        """Multiplier on every valve flow (6.3 correction, 0.75), 1 when switched off."""
        return self.flow_scale_factor if self.flow_scaling else 1.0


# ---- schema -------------------------------------------------------------------------------------

Check = Callable[[float], str | None]


def _positive(v: float) -> str | None:
    return None if v > 0 else "must be > 0"


def _nonnegative(v: float) -> str | None:
    return None if v >= 0 else "must be >= 0"


def _negative_or_zero(v: float) -> str | None:
    return None if v <= 0 else "must be <= 0 (the Table 4 quadratic terms bend the Cv curve down)"


def _substeps(v: float) -> str | None:
    return None if float(v).is_integer() and 1 <= v <= MAX_SUBSTEPS else f"must be a whole number from 1 to {MAX_SUBSTEPS}"


def _time_step(v: float) -> str | None:
    lo, hi = TIME_STEP_S
    return None if lo <= v <= hi else f"must be from {lo:g} to {hi:g} s (the servo and sample periods are whole numbers of steps)"


def _exponent(v: float) -> str | None:
    return None if 0.0 < v <= 10.0 else "must be > 0 and <= 10"


def _fraction(v: float) -> str | None:
    return None if 0.0 < v < 1.0 else "must be between 0 and 1 (a fraction of the steady coil current)"


def _adc_bits(v: float) -> str | None:
    return None if float(v).is_integer() and 1 <= v <= 24 else "must be a whole number of bits from 1 to 24"


def _seed(v: float) -> str | None:
    return None if float(v).is_integer() and 0 <= v < 2**31 else "must be a whole number from 0 to 2147483647"


def _polytropic(v: float) -> str | None:
    return None if 1.0 <= v <= 1.67 else "must be from 1 (isothermal) to 1.67"


def _opening_width(v: float) -> str | None:
    return None if 0.0 < v <= 1.0 else "must be > 0 and <= 1 V (the smoothing of a path's opening edge)"


def _within_2_volts(v: float) -> str | None:
    return None if -2.0 <= v <= 2.0 else "must be from -2 to 2 V"


def _inclination(v: float) -> str | None:
    return None if -90.0 <= v <= 90.0 else "must be from -90 to 90 deg (90: vertical, payload below the rod)"


# Integration limits: a plant step of 1 µs to 1 ms (SIM8's is 50 µs; the axis counts time in whole
# ns of steps, so a step far below 1 µs would round to nothing), at most 1000 Euler substeps each.
TIME_STEP_S = (1e-6, 1e-3)
MAX_SUBSTEPS = 1000


# section -> parameter -> (expected unit, check)
_SCHEMA: dict[str, dict[str, tuple[str, Check]]] = {
    "environment": {
        "atmospheric_pressure": ("psia", _positive),
        "supply_pressure": ("psia", _positive),
        "temperature": ("R", _positive),
        "gravity": ("in/s^2", _nonnegative),
    },
    "air": {
        "specific_heat_ratio": ("1", _positive),
        "gas_constant": ("in^2/(s^2*R)", _positive),
    },
    "cylinder": {
        "bore_diameter": ("mm", _positive),
        "rod_diameter": ("mm", _nonnegative),  # 0: no rod (a double rack, seed 004)
        "stroke": ("in", _positive),
        "short_stroke_stop": ("in", _positive),
        "dead_volume_blind": ("in^3", _positive),
        "dead_volume_rod": ("in^3", _positive),
    },
    "payload": {"mass": ("lb*s^2/in", _positive)},
    "friction": {},  # per model: _FRICTION_SCHEMA
    "valve": {},  # per model: _VALVE_SCHEMA (sensor, optional: _SENSOR_SCHEMA)
    "plumbing": {
        "supply_line_loss": ("psi/SCFM^2", _nonnegative),
        "exhaust_line_loss": ("psi/SCFM^2", _nonnegative),
        "chamber_line_loss": ("psi/SCFM^2", _nonnegative),
    },
    "flow_model": {
        "isa_constant": ("SCFM*R^0.5/psia", _positive),
        "scfm_per_mass_flow": ("SCFM*in/(lb*s)", _positive),
    },
    "corrections": {"flow_scale_factor": ("1", _positive)},
    "integration": {"time_step": ("s", _time_step), "substeps": ("1", _substeps)},
}
_MPYE5_VALVE: dict[str, tuple[str, Check]] = {
    "spool_time_constant": ("s", _positive),
    "spool_limit": ("V", _positive),
    **{
        f"{path}_{term}": (unit, check)
        for path in ("supply_to_blind", "blind_to_exhaust", "supply_to_rod", "rod_to_exhaust")
        for term, unit, check in (
            ("offset", "V", _nonnegative),
            ("linear", "1/V", _positive),
            ("quadratic", "1/V^2", _negative_or_zero),
        )
    },
}
# the MPYE-5's law near null (`valve.null_model`, sim8 when absent; docs/plant.md "Valve near null")
# -> its parameters: SIM8's null band (Cv_min, interpolated port pressures) or the overlap/leakage law
_MPYE5_NULL_SCHEMA: dict[str, dict[str, tuple[str, Check]]] = {
    "sim8": {
        "min_flow_coefficient": ("1", _nonnegative),
        "blind_exhaust_edge": ("V", _nonnegative),
        "blind_supply_edge": ("V", _nonnegative),
        "rod_supply_edge": ("V", _nonnegative),
        "rod_exhaust_edge": ("V", _nonnegative),
    },
    "overlap_leakage": {
        "opening_width": ("V", _opening_width),
        "land_leakage": ("1", _nonnegative),
        "null_offset": ("V", _within_2_volts),
    },
}
# valve model -> its parameters (the `model` key itself is a plain word, mpye5 when absent)
_VALVE_SCHEMA: dict[str, dict[str, tuple[str, Check]]] = {
    "mpye5": _MPYE5_VALVE,
    "proportional_3_2_pair": {
        "spool_time_constant": ("s", _positive),
        "signal_centre": ("V", _nonnegative),
        "signal_min": ("V", _nonnegative),
        "signal_max": ("V", _positive),
        "dead_zone_low": ("V", _nonnegative),
        "dead_zone_high": ("V", _nonnegative),
        "supply_gain": ("m^2/V", _positive),
        "exhaust_gain": ("m^2/V", _positive),
    },
    "solenoid_fill_exhaust": {
        "blind_regulator_pressure": ("psia", _positive),
        "rod_regulator_pressure": ("psia", _positive),
        "fill_area": ("mm^2", _positive),
        "exhaust_area": ("mm^2", _positive),
        "coil_time_constant": ("s", _positive),
        "travel_time_constant": ("s", _positive),
        "pull_in": ("1", _fraction),
        "drop_out": ("1", _fraction),
    },
}
# sensor model -> its parameters (an optional section: the axis's encoder when absent)
_SENSOR_SCHEMA: dict[str, dict[str, tuple[str, Check]]] = {
    "encoder": {},
    "potentiometer": {
        "range": ("in", _positive),
        "adc_bits": ("1", _adc_bits),
        "noise": ("in", _nonnegative),
        "sample_period": ("s", _positive),
        "seed": ("1", _seed),
    },
}
# start state `reset` (optional section; docs/plant.md "Start state") -> its parameters
_RESET_SCHEMA: dict[str, dict[str, tuple[str, Check]]] = {
    "null_equilibrium": {},
    "pressure_balance": {},
}
_RESET_OPTIONAL: dict[str, tuple[str, Check]] = {
    "spool": ("V", _within_2_volts),
    "blind_pressure": ("psia", _positive),
}
# output linkage (optional section; docs/plant.md "Transmissions") -> its parameters: the kernel
# moves the piston, the linkage maps its travel to what the rig's sensor and controller call position
_TRANSMISSION_SCHEMA: dict[str, dict[str, tuple[str, Check]]] = {
    "linear": {},
    "wedge": {"ratio": ("1", _positive)},
    "rack_pinion": {"pitch_diameter": ("mm", _positive)},
}
_OPTIONAL_SECTIONS = ("sensor", "reset", "transmission")
# sections and parameters only the MPYE-5 model reads (its tubing losses and ISA flow)
_MPYE5_ONLY = {"plumbing": None, "flow_model": ("isa_constant",)}
# optional parameters: section -> name -> (unit, check); PlantParams holds their defaults
_OPTIONAL: dict[str, dict[str, tuple[str, Check]]] = {
    "payload": {"inclination": ("deg", _inclination)},
    "cylinder": {"polytropic_index": ("1", _polytropic)},
}
_SIM8_FRICTION: dict[str, tuple[str, Check]] = {
    "stiction": ("lb", _nonnegative),
    "coulomb": ("lb", _nonnegative),
    "viscous": ("lb*s/in", _nonnegative),
    "stick_velocity": ("in/s", _positive),
}
# friction model -> its parameters (the `model` key itself is a plain word, sim8 when absent)
_FRICTION_SCHEMA: dict[str, dict[str, tuple[str, Check]]] = {
    "sim8": _SIM8_FRICTION,
    "stribeck": {**_SIM8_FRICTION, "stribeck_velocity": ("in/s", _positive)},
    "lugre": {
        "stiction": ("lb", _positive),
        "coulomb": ("lb", _positive),
        "viscous": ("lb*s/in", _nonnegative),
        "stick_velocity": ("in/s", _positive),
        "stribeck_velocity": ("in/s", _positive),
        "stribeck_exponent": ("1", _exponent),
        "sigma0": ("lb/in", _positive),
        "sigma1": ("lb*s/in", _nonnegative),
        "fluid_time_constant": ("s", _nonnegative),
        "film_velocity": ("in/s", _positive),
        "film_time_constant_accel": ("s", _positive),
        "film_time_constant_decel": ("s", _positive),
        "film_time_constant_dwell": ("s", _positive),
    },
}
_SWITCHES = {"corrections": ("friction_pressure_scaling", "flow_scaling")}
_ENTRY_KEYS = ("value", "unit", "source")


def _normalized_unit(text: str) -> str:
    return "".join(text.split())


def _read_number(entry: Any, where: str, loc: SourceLocation, unit: str, check: Check,
                 errors: ErrorCollector) -> float | None:
    """The checked value of one `{value, unit}` entry, or None after recording the errors."""
    if not isinstance(entry, YMap):
        errors.add(f"{where} must be a mapping {{value: ..., unit: \"{unit}\"}}", loc)
        return None
    key_errors = check_keys(entry, _ENTRY_KEYS, where, required=("value", "unit"))
    errors.errors.extend(key_errors)
    if key_errors:
        return None
    value, given_unit = entry["value"], entry["unit"]
    ok = True
    if not isinstance(given_unit, str) or _normalized_unit(given_unit) != _normalized_unit(unit):
        hint = "" if isinstance(given_unit, str) else f" (YAML reads an unquoted {given_unit} as a number: write unit: \"{unit}\")"
        errors.add(f"{where} has unit '{given_unit}', expected '{unit}'{hint}", entry.value_loc("unit"))
        ok = False
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        hint = " (YAML reads 1e-3 as text: write 1.0e-3)" if isinstance(value, str) else ""
        errors.add(f"{where} value {brief(str(value), 60)} is not a number{hint}", entry.value_loc("value"))
        return None
    number = finite_number(value)  # None for .nan, .inf and integers beyond a float (10**400)
    if number is None:
        errors.add(f"{where} value must be finite", entry.value_loc("value"))
        return None
    problem = check(number)
    if problem:
        errors.add(f"{where} = {value} {problem}", entry.value_loc("value"))
        ok = False
    return number if ok else None


def _section_model(body: YMap, section: str, models: dict, default: str,
                   errors: ErrorCollector, key: str = "model") -> str | None:
    """The `SECTION.KEY` word (`default` when absent), or None after recording the error."""
    if key not in body:
        return default
    model = body[key]
    if isinstance(model, str) and model in models:
        return model
    errors.add(f"{section}.{key} {brief(str(model), 40)} is not one of "
               f"{', '.join(models)}", body.value_loc(key))
    return None


# section -> (its models' parameters, the default model, the key that names it)
_MODEL_SECTIONS = {"friction": (_FRICTION_SCHEMA, "sim8", "model"), "valve": (_VALVE_SCHEMA, "mpye5", "model"),
                   "sensor": (_SENSOR_SCHEMA, "encoder", "model"),
                   "reset": (_RESET_SCHEMA, "null_equilibrium", "state"),
                   "transmission": (_TRANSMISSION_SCHEMA, "linear", "model")}


def _valve_model(doc: YMap) -> str:
    """The valve model the file names (the default when absent or unreadable: errors come later)."""
    body = doc.get("valve")
    choices, default, _ = _MODEL_SECTIONS["valve"]
    if isinstance(body, YMap) and isinstance(body.get("model"), str) and body["model"] in choices:
        return body["model"]
    return default


def _read_sections(doc: YMap, errors: ErrorCollector) -> tuple[dict[str, float], dict[str, bool], dict[str, str]]:
    """Flat `section.name -> value` numbers, switches and the models (`friction`, `valve`);
    errors go to `errors`."""
    numbers: dict[str, float] = {}
    switches: dict[str, bool] = {}
    models = {section: default for section, (_, default, _) in _MODEL_SECTIONS.items()}
    models["valve_null"] = "sim8"
    models["valve_curve"] = "linear"
    valve_model = _valve_model(doc)
    schema = dict(_SCHEMA)
    if valve_model != "mpye5":  # the tubing losses and ISA constant are the MPYE-5's
        for section, names in _MPYE5_ONLY.items():
            if names is None:
                del schema[section]
                if section in doc:
                    errors.add(f"section '{section}' is read only by valve model mpye5, not "
                               f"{valve_model}", doc.key_loc(section))
            else:
                schema[section] = {k: v for k, v in schema[section].items() if k not in names}
    errors.errors.extend(check_keys(doc, (*schema, *_MPYE5_ONLY, *_OPTIONAL_SECTIONS), "the plant file",
                                    required=schema))
    schema.update({section: {} for section in _OPTIONAL_SECTIONS})
    for section, fields in schema.items():
        if section not in doc:
            continue
        body = doc[section]
        if not isinstance(body, YMap):
            errors.add(f"section '{section}' must be a mapping", doc.value_loc(section))
            continue
        extra: tuple[str, ...] = ()
        what = f"section '{section}'"
        optional = _OPTIONAL.get(section, {})
        if section in _MODEL_SECTIONS:
            choices, default, key = _MODEL_SECTIONS[section]
            model = _section_model(body, section, choices, default, errors, key)
            if model is None:
                continue  # its parameters cannot be checked against an unknown model
            models[section], fields, extra = model, choices[model], (key,)
            what = f"section '{section}' ({key} {model})"
            if section == "valve" and model == "mpye5":
                null = _section_model(body, section, _MPYE5_NULL_SCHEMA, "sim8", errors, "null_model")
                if null is None:
                    continue
                models["valve_null"], fields = null, {**fields, **_MPYE5_NULL_SCHEMA[null]}
                extra = (key, "null_model")
                if null != "sim8":
                    what = f"section '{section}' (model {model}, null_model {null})"
            if section == "valve" and model == "proportional_3_2_pair":
                curve = _section_model(body, section, FLOW_CURVES, "linear", errors, "flow_curve")
                if curve is None:
                    continue
                models["valve_curve"], extra = curve, (key, "flow_curve")
            if section == "reset" and model == "pressure_balance":
                optional = _RESET_OPTIONAL
        allowed = (*fields, *_SWITCHES.get(section, ()))
        required = allowed
        allowed = (*allowed, *extra, *optional)
        errors.errors.extend(check_keys(body, allowed, what, required=required))
        for name, (unit, check) in {**fields, **optional}.items():
            if name in body:
                value = _read_number(body[name], f"{section}.{name}", body.value_loc(name), unit,
                                     check, errors)
                if value is not None:
                    numbers[f"{section}.{name}"] = value
        for name in _SWITCHES.get(section, ()):
            if name in body:
                if isinstance(body[name], bool):
                    switches[name] = body[name]
                else:
                    errors.add(f"{section}.{name} must be true or false", body.value_loc(name))
    if models["valve_curve"] != "linear":
        _check_flow_curve(doc, numbers, models["valve_curve"], errors)
    # the 3/2 pair passes no air at u = 0: any balance is a rest state, so it needs P1 given
    pair_given = valve_model == "proportional_3_2_pair" and "reset.blind_pressure" in numbers
    if models["reset"] == "pressure_balance" and valve_model != "mpye5" and not pair_given:
        pair = " without reset.blind_pressure" if valve_model == "proportional_3_2_pair" else ""
        errors.add(f"reset.state pressure_balance is for valve model mpye5, not {valve_model}{pair} "
                   "(its rest state is fixed: docs/plant.md)", doc["reset"].value_loc("state"))
    return numbers, switches, models


def _check_flow_curve(doc: YMap, n: dict[str, float], name: str, errors: ErrorCollector) -> None:
    """A spool curve is measured over its own signal range and centre, and brings its own null
    region: the pair's signals must be the curve's and its dead zone none (at the centre)."""
    curve = FLOW_CURVES[name]
    body = doc["valve"]
    wanted = {"signal_min": curve.signal_min_v, "signal_centre": curve.signal_centre_v, "signal_max": curve.signal_max_v,
              "dead_zone_low": curve.signal_centre_v, "dead_zone_high": curve.signal_centre_v}
    for key, value in wanted.items():
        if f"valve.{key}" in n and n[f"valve.{key}"] != value:
            errors.add(f"valve.{key} = {n[f'valve.{key}']:g} V must be {value:g} V with valve.flow_curve {name} "
                       "(the curve's signal range and centre; its null region replaces a dead zone)", body.value_loc(key))


def _cross_checks(doc: YMap, n: dict[str, float], errors: ErrorCollector) -> None:
    """Relations between parameters (only when both sides loaded)."""

    def loc(section: str, name: str) -> SourceLocation:
        return doc[section].value_loc(name)

    if {"cylinder.rod_diameter", "cylinder.bore_diameter"} <= n.keys():
        if n["cylinder.rod_diameter"] >= n["cylinder.bore_diameter"]:
            errors.add("cylinder.rod_diameter must be smaller than cylinder.bore_diameter",
                       loc("cylinder", "rod_diameter"))
    if {"cylinder.short_stroke_stop", "cylinder.stroke"} <= n.keys():
        if n["cylinder.short_stroke_stop"] > n["cylinder.stroke"]:
            errors.add("cylinder.short_stroke_stop must not exceed cylinder.stroke",
                       loc("cylinder", "short_stroke_stop"))
    if {"environment.supply_pressure", "environment.atmospheric_pressure"} <= n.keys():
        if n["environment.supply_pressure"] <= n["environment.atmospheric_pressure"]:
            errors.add("environment.supply_pressure must exceed environment.atmospheric_pressure",
                       loc("environment", "supply_pressure"))
    friction = {"friction.stribeck_velocity", "friction.coulomb", "friction.stiction"}
    if friction <= n.keys() and n["friction.coulomb"] > n["friction.stiction"]:  # Stribeck / LuGre: Fc <= Fs
        errors.add("friction.coulomb must not exceed friction.stiction (the Stribeck curve falls "
                       "from the static to the Coulomb force)", loc("friction", "coulomb"))
    if {"sensor.sample_period", "integration.time_step"} <= n.keys():
        steps = n["sensor.sample_period"] / n["integration.time_step"]
        if steps < 1.0 - 1e-9 or abs(steps - round(steps)) > 1e-6:
            errors.add(f"sensor.sample_period = {n['sensor.sample_period']:g} s must be a whole number of "
                       f"integration.time_step ({n['integration.time_step']:g} s)", loc("sensor", "sample_period"))
    # solenoids: drop-out below pull-in; regulators between atmosphere and supply
    if {"valve.pull_in", "valve.drop_out"} <= n.keys() and n["valve.drop_out"] >= n["valve.pull_in"]:
        errors.add(f"valve.drop_out = {n['valve.drop_out']:g} must be below valve.pull_in = "
                   f"{n['valve.pull_in']:g} (a solenoid releases at a lower current than it pulls in)",
                   loc("valve", "drop_out"))
    for reg in ("blind_regulator_pressure", "rod_regulator_pressure"):
        known = {f"valve.{reg}", "environment.supply_pressure", "environment.atmospheric_pressure"} <= n.keys()
        if known and not n["environment.atmospheric_pressure"] < n[f"valve.{reg}"] <= n["environment.supply_pressure"]:
            errors.add(f"valve.{reg} = {n[f'valve.{reg}']:g} psia must lie above atmospheric "
                       "pressure and at most the supply pressure", loc("valve", reg))
    # the 3/2 pair: signal_min < dead_zone_low <= signal_centre <= dead_zone_high < signal_max
    order = ("signal_min", "dead_zone_low", "signal_centre", "dead_zone_high", "signal_max")
    if all(f"valve.{name}" in n for name in order):
        v = [n[f"valve.{name}"] for name in order]
        for i, (lo, hi) in enumerate(itertools.pairwise(v)):
            strict = i in (0, 3)
            if hi < lo or (strict and hi == lo):
                errors.add(f"valve.{order[i + 1]} = {hi:g} V must be {'above' if strict else 'at least'} "
                           f"valve.{order[i]} = {lo:g} V (signal_min < dead_zone_low <= signal_centre "
                           "<= dead_zone_high < signal_max)", loc("valve", order[i + 1]))
                break


def _build(n: dict[str, float], s: dict[str, bool], models: dict[str, str]) -> PlantParams:
    def opt(name: str, default: float) -> float:
        return n.get(f"friction.{name}", default)

    def valve(name: str) -> float:  # an MPYE-5 number (0 for the other valve models)
        return n.get(f"valve.{name}", 0.0)

    def mpye_path(path: str) -> FlowPath:
        return FlowPath(valve(f"{path}_offset"), valve(f"{path}_linear"), valve(f"{path}_quadratic"))

    return PlantParams(
        p_atm_psia=n["environment.atmospheric_pressure"],
        p_supply_psia=n["environment.supply_pressure"],
        temperature_r=n["environment.temperature"],
        gravity_in_s2=n["environment.gravity"],
        specific_heat_ratio=n["air.specific_heat_ratio"],
        gas_constant_in2_s2r=n["air.gas_constant"],
        bore_diameter_mm=n["cylinder.bore_diameter"],
        rod_diameter_mm=n["cylinder.rod_diameter"],
        stroke_in=n["cylinder.stroke"],
        short_stroke_stop_in=n["cylinder.short_stroke_stop"],
        dead_volume_blind_in3=n["cylinder.dead_volume_blind"],
        dead_volume_rod_in3=n["cylinder.dead_volume_rod"],
        mass_lb_s2_in=n["payload.mass"],
        stiction_lb=n["friction.stiction"],
        coulomb_lb=n["friction.coulomb"],
        viscous_lb_s_in=n["friction.viscous"],
        stick_velocity_in_s=n["friction.stick_velocity"],
        # solenoid valves have no spool: the unused SPOOL state then lags u with 1 s
        spool_tau_s=n.get("valve.spool_time_constant", 1.0),
        spool_limit_v=valve("spool_limit"),
        cv_min=valve("min_flow_coefficient"),
        supply_to_blind=mpye_path("supply_to_blind"),
        blind_to_exhaust=mpye_path("blind_to_exhaust"),
        supply_to_rod=mpye_path("supply_to_rod"),
        rod_to_exhaust=mpye_path("rod_to_exhaust"),
        blind_exhaust_edge_v=valve("blind_exhaust_edge"),
        blind_supply_edge_v=valve("blind_supply_edge"),
        rod_supply_edge_v=valve("rod_supply_edge"),
        rod_exhaust_edge_v=valve("rod_exhaust_edge"),
        supply_line_loss_psi_scfm2=n.get("plumbing.supply_line_loss", 0.0),
        exhaust_line_loss_psi_scfm2=n.get("plumbing.exhaust_line_loss", 0.0),
        chamber_line_loss_psi_scfm2=n.get("plumbing.chamber_line_loss", 0.0),
        isa_constant=n.get("flow_model.isa_constant", 0.0),
        scfm_per_mass_flow=n["flow_model.scfm_per_mass_flow"],
        friction_pressure_scaling=s["friction_pressure_scaling"],
        flow_scaling=s["flow_scaling"],
        flow_scale_factor=n["corrections.flow_scale_factor"],
        dt_s=n["integration.time_step"],
        substeps=int(n["integration.substeps"]),
        friction_model=models["friction"],
        stribeck_velocity_in_s=opt("stribeck_velocity", 0.0),
        stribeck_exponent=opt("stribeck_exponent", 2.0),
        sigma0_lb_in=opt("sigma0", 0.0),
        sigma1_lb_s_in=opt("sigma1", 0.0),
        fluid_time_constant_s=opt("fluid_time_constant", 0.0),
        film_velocity_in_s=opt("film_velocity", 0.0),
        film_tau_accel_s=opt("film_time_constant_accel", 0.0),
        film_tau_decel_s=opt("film_time_constant_decel", 0.0),
        film_tau_dwell_s=opt("film_time_constant_dwell", 0.0),
        inclination_deg=n.get("payload.inclination", 90.0),
        polytropic_index=n.get("cylinder.polytropic_index"),
        valve_model=models["valve"],
        pair_centre_v=valve("signal_centre"),
        pair_signal_min_v=valve("signal_min"),
        pair_signal_max_v=valve("signal_max"),
        pair_dead_zone_low_v=valve("dead_zone_low"),
        pair_dead_zone_high_v=valve("dead_zone_high"),
        pair_supply_gain_m2_v=valve("supply_gain"),
        pair_exhaust_gain_m2_v=valve("exhaust_gain"),
        sol_regulator_blind_psia=valve("blind_regulator_pressure"),
        sol_regulator_rod_psia=valve("rod_regulator_pressure"),
        sol_fill_area_mm2=valve("fill_area"),
        sol_exhaust_area_mm2=valve("exhaust_area"),
        sol_coil_tau_s=valve("coil_time_constant"),
        sol_travel_tau_s=valve("travel_time_constant"),
        sol_pull_in=valve("pull_in"),
        sol_drop_out=valve("drop_out"),
        sensor_model=models["sensor"],
        pot_range_in=n.get("sensor.range", 0.0),
        pot_adc_bits=int(n.get("sensor.adc_bits", 0)),
        pot_noise_in=n.get("sensor.noise", 0.0),
        pot_sample_period_s=n.get("sensor.sample_period", 0.0),
        pot_seed=int(n.get("sensor.seed", 0)),
        valve_null_model=models["valve_null"],
        pair_flow_curve=models["valve_curve"],
        opening_width_v=valve("opening_width"),
        land_leakage_cv=valve("land_leakage"),
        null_offset_v=valve("null_offset"),
        reset_state=models["reset"],
        reset_spool_v=n.get("reset.spool", 0.0),
        reset_blind_pressure_psia=n.get("reset.blind_pressure"),
        transmission_model=models["transmission"],
        wedge_ratio=n.get("transmission.ratio", 1.0),
        pitch_diameter_mm=n.get("transmission.pitch_diameter", 0.0),
    )


MAX_BASE_DEPTH = 8  # base: chains deeper than this are refused (a cycle is refused at once)


def _load_doc(path: Path, chain: tuple[Path, ...] = (), where: SourceLocation | None = None, ref: str = "") -> YMap:
    """The plant file at `path` with its `base:` chain applied (SourceError, located); `where`
    and `ref`: the `base:` value that named it, if any."""
    try:
        doc = load_yaml(path)
    except SourceError as exc:
        if where is not None and exc.loc is not None and exc.loc.line == 0:  # the base file itself cannot be read
            raise SourceError(f"base {ref}: {exc.message} ({path})", where) from None
        raise
    if not isinstance(doc, YMap):
        raise SourceError("a plant file must be a mapping of sections", SourceLocation(str(path), 1, 1))
    if "base" not in doc:
        return doc
    at = doc.value_loc("base")
    ref = doc["base"]
    if not isinstance(ref, str) or not ref.strip():
        raise SourceError(f"base must be the path of another plant file (relative to this one), not {brief(ref)}", at)
    base = (path.parent / ref).resolve()
    if base in chain or base == path.resolve():
        raise SourceError(f"base {ref} leads back to {path.name}: a plant file cannot be its own base", at)
    if len(chain) >= MAX_BASE_DEPTH:
        raise SourceError(f"base chains end after {MAX_BASE_DEPTH} files", at)
    return _overlay(_load_doc(base, (*chain, path.resolve()), at, ref), doc)


def _overlay(base: YMap, over: YMap) -> YMap:
    """`base` with the sections of `over` laid on it, key by key (a parameter given in `over`
    replaces the base's; a switch too; `key: null` removes the base's key); every value keeps
    the location of the file it came from."""
    out = _ymap_like(base)
    for section, body in over.items():
        if section == "base":
            continue
        below = base.get(section)
        if isinstance(body, YMap) and isinstance(below, YMap):
            merged = _ymap_like(below)
            for key, value in body.items():
                if value is None:  # `key: null` drops the base's key (e.g. a model's parameter)
                    merged.pop(key, None)
                    merged.key_locs.pop(key, None)
                    merged.value_locs.pop(key, None)
                    continue
                merged[key] = value
                merged.key_locs[key], merged.value_locs[key] = body.key_loc(key), body.value_loc(key)
            merged.loc = body.loc
            body = merged
        out[section] = body
        out.key_locs[section], out.value_locs[section] = over.key_loc(section), over.value_loc(section)
    out.loc = over.loc
    return out


def _ymap_like(m: YMap) -> YMap:
    out = YMap(m)
    out.loc, out.key_locs, out.value_locs = m.loc, dict(m.key_locs), dict(m.value_locs)
    return out


def load_plant_params(path: str | Path) -> PlantParams:
    """Load and check a plant parameter file (and the files its `base:` names); raises
    `SourceErrors` (FILE:LINE:COL) on any mistake."""
    try:
        doc = _load_doc(Path(path))
    except SourceError as exc:
        raise SourceErrors([exc]) from None
    errors = ErrorCollector()
    numbers, switches, models = _read_sections(doc, errors)
    errors.raise_if_any()
    _cross_checks(doc, numbers, errors)
    errors.raise_if_any()
    return _build(numbers, switches, models)


DEFAULT_PARAMS_PATH = shipped("plant/festo_dng50_mpye5.yaml")  # package data in a wheel (core.resources)


def load_default_params() -> PlantParams:
    """The Festo DNG-50-200 / MPYE-5 parameters shipped in `plant/festo_dng50_mpye5.yaml`."""
    return load_plant_params(DEFAULT_PARAMS_PATH)
