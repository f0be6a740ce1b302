"""The rig add-on: a project's `pwm:` and `rigs:` keys - PWM output modules and solenoid-valve rigs.

    pwm:
      PWM1:                          # a 1756-OB16IEF-style output module (rig/pwm.py)
        points: 3                    # Pt0..Pt2 (at most 16)
        pwm_enable: [Pt2]            # points whose output is a pulse train while Data = 1
        on_time_in_percent: [Pt2]    # their PWMOnTime is in % of PWMCycleTime (default: s)
    rigs:
      Rig:                           # a cylinder on solenoid valves (rig/module.py)
        plant: ../plant/seed001_rig.yaml
        x0_in: 0.0
        coils: {fill_blind: PWM1.Pt0, fill_rod: PWM1.Pt1, exhaust: PWM1.Pt2}

`softplc.load(..., rig_plants={"Rig": PlantParams}, rig_x0_in={"Rig": 3.9})` replaces a rig's
plant parameters or start position (the seed 001 experiment's cases).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from softplc.core.errors import ErrorCollector, SourceErrors, SourceLocation, brief
from softplc.core.module import Module
from softplc.core.resources import is_file
from softplc.core.tags import is_name
from softplc.core.yaml_source import YMap, check_keys, finite_number
from softplc.plant.params import load_plant_params
from softplc.project import registry
from softplc.project.spec import ProjectSpec
from softplc.rig.module import COIL_ROLES, SolenoidRig
from softplc.rig.pwm import MAX_POINTS, PWMOutput, PWMPoint


@dataclass
class RigConfig:
    name: str
    plant_path: Path
    coils: dict[str, tuple[str, str]]  # role -> (PWM module, point)
    x0_in: float = 0.0
    loc: SourceLocation | None = None


@dataclass
class RigSetup:
    """The rig part of a project spec (`spec.addons["rig"]`)."""

    pwm: list[PWMOutput] = field(default_factory=list)
    rigs: list[RigConfig] = field(default_factory=list)


def _mapping(value: Any, what: str, loc, errors: ErrorCollector) -> YMap | None:
    if isinstance(value, YMap) and value:
        return value
    errors.add(f"'{what}' must be a mapping of name: settings", loc)
    return None


def _point_list(entry: YMap, key: str, names: set[str], errors: ErrorCollector) -> set[str]:
    value = entry.get(key, [])
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        errors.add(f"'{key}' must be a list of point names like [Pt0, Pt2]", entry.value_loc(key))
        return set()
    bad = [v for v in value if v.casefold() not in names]
    if bad:
        errors.add(f"'{key}' names {', '.join(bad)}, not points of this module (Pt0..Pt{len(names) - 1})",
                   entry.value_loc(key))
    return {v.casefold() for v in value}


def _entries(section: YMap, what: str, keys: tuple[str, ...], required: tuple[str, ...],
             errors: ErrorCollector):
    """(name, entry) of each well-formed `name: {settings}` of a section, its keys checked."""
    for name, entry in section.items():
        if not is_name(name):
            errors.add(f"bad {what} name {brief(name)}", section.key_loc(name))
        elif not isinstance(entry, YMap):
            errors.add(f"{what} '{name}' must be a mapping of settings", section.value_loc(name))
        else:
            errors.errors.extend(check_keys(entry, (*keys, "description"), f"{what} '{name}'", required=required))
            yield str(name), entry


def _parse_pwm(section: YMap, errors: ErrorCollector) -> list[PWMOutput]:
    modules = []
    for name, entry in _entries(section, "PWM module", ("points", "pwm_enable", "on_time_in_percent"), ("points",), errors):
        n = entry.get("points")
        if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_POINTS:
            if "points" in entry:
                errors.add(f"'points' must be a whole number from 1 to {MAX_POINTS}, not {brief(n)}",
                           entry.value_loc("points"))
            continue
        names = {f"pt{i}" for i in range(n)}
        pwm = _point_list(entry, "pwm_enable", names, errors)
        percent = _point_list(entry, "on_time_in_percent", names, errors)
        modules.append(PWMOutput(name, [
            PWMPoint(f"Pt{i}", pwm_enable=f"pt{i}" in pwm, on_time_in_percent=f"pt{i}" in percent)
            for i in range(n)]))
    return modules


def _parse_rigs(section: YMap, pwm: list[PWMOutput], folder: Path, errors: ErrorCollector) -> list[RigConfig]:
    by_name = {m.name.casefold(): m for m in pwm}
    rigs = []
    for name, entry in _entries(section, "rig", ("plant", "x0_in", "coils"), ("plant", "coils"), errors):
        ok = True
        plant = entry.get("plant")
        if "plant" in entry and (not isinstance(plant, str) or not is_file(folder / plant)):
            errors.add(f"plant file {brief(plant)} not found (looked in {folder})", entry.value_loc("plant"))
            ok = False
        x0 = entry.get("x0_in", 0.0)
        if finite_number(x0) is None or x0 < 0:
            errors.add(f"'x0_in' must be a number >= 0, not {brief(x0)}", entry.value_loc("x0_in"))
            ok = False
        coils: dict[str, tuple[str, str]] = {}
        wiring = entry.get("coils")
        if "coils" in entry:
            if not isinstance(wiring, YMap):
                errors.add(f"'coils' must map {', '.join(COIL_ROLES)} to PWM points like PWM1.Pt0",
                           entry.value_loc("coils"))
                ok = False
            else:
                errors.errors.extend(check_keys(wiring, COIL_ROLES, f"rig '{name}' coils", required=COIL_ROLES))
                for role in COIL_ROLES:
                    ref = wiring.get(role)
                    if role not in wiring:
                        ok = False
                        continue
                    module, _, point = str(ref).partition(".")
                    found = by_name.get(module.casefold())
                    if found is None or found.point(point) is None:
                        errors.add(f"coil {role}: {brief(ref)} is not a point of a PWM module of this project "
                                   f"(modules: {', '.join(m.name for m in pwm) or 'none'}; write MODULE.PtN)",
                                   wiring.value_loc(role))
                        ok = False
                        continue
                    coils[role] = (found.name, found.point(point).name)
        if ok and plant is not None and wiring is not None:
            rigs.append(RigConfig(name, folder / plant, coils, float(x0), entry.loc))
    return rigs


def parse(doc: YMap, spec: ProjectSpec, errors: ErrorCollector) -> RigSetup:
    setup = RigSetup()
    if "pwm" in doc and (section := _mapping(doc["pwm"], "pwm", doc.value_loc("pwm"), errors)) is not None:
        setup.pwm = _parse_pwm(section, errors)
    if "rigs" in doc and (section := _mapping(doc["rigs"], "rigs", doc.value_loc("rigs"), errors)) is not None:
        setup.rigs = _parse_rigs(section, setup.pwm, spec.path.parent, errors)
    return setup


def build(setup: RigSetup, spec: ProjectSpec, modules: list[Module], settings: dict[str, Any]) -> list[Module]:
    """Fresh PWM modules and rigs for one controller (a spec can build many)."""
    pwm = {m.name: PWMOutput(m.name, [PWMPoint(p.name, p.pwm_enable, p.on_time_in_percent)
                                      for p in m.points.values()]) for m in setup.pwm}
    plants, starts = settings.get("rig_plants", {}), settings.get("rig_x0_in", {})
    errors = ErrorCollector()
    rigs: list[Module] = []
    for cfg in setup.rigs:
        try:
            params = plants.get(cfg.name) or load_plant_params(cfg.plant_path)
            x0 = starts.get(cfg.name, cfg.x0_in)
            if x0 > params.stroke_in:
                errors.add(f"rig '{cfg.name}': x0_in {x0} in is beyond the {params.stroke_in} in stroke", cfg.loc)
                continue
            coils = {role: (pwm[m], point) for role, (m, point) in cfg.coils.items()}
            rigs.append(SolenoidRig(cfg.name, params, coils, x0_in=x0))
        except SourceErrors as exc:
            errors.extend(exc)
        except ValueError as exc:
            errors.add(f"rig '{cfg.name}': {exc}", cfg.loc)
    errors.raise_if_any()
    return [*pwm.values(), *rigs]


registry.register(registry.Addon("rig", ("pwm", "rigs"), parse, build, settings=("rig_plants", "rig_x0_in")))
