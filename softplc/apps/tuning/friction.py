"""Stribeck friction identification: fit (Fs, Fc, vs, sigma) of

    F(v) = (Fc + (Fs - Fc)*exp(-(v/vs)^2))*sgn(v) + sigma*v

(seed 003 eq 17 and seed 004 eq 10 while sliding; softplc.plant.cylinder's FRICTION_STRIBECK, whose
sliding force is the same with its viscous term), two ways:

- to a friction-velocity curve, by minimising the mean squared force residual. The curve is
  measured (a CSV of v, F) or simulated from a plant file's Stribeck friction section
  (`curve_from_plant`: in the plant's units, lb and in/s, at its nominal levels, i.e. without the
  optional pressure scaling of friction);
- to a recorded open-loop run (`read_trace`: a CSV of t, u, x), by minimising the mean squared
  position residual of the plant file's model driven by the recorded valve command with the
  candidate friction (`trace_cost`): the plant's other parameters are taken as known.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from softplc.apps.tuning.objectives import PENALTY, read_rows
from softplc.core.errors import SoftPLCError

NAMES = ("Fs", "Fc", "vs", "sigma")
#: the plant file's Stribeck fields (PlantParams), in NAMES order: lb, lb, in/s, lb*s/in
PLANT_FIELDS = ("stiction_lb", "coulomb_lb", "stribeck_velocity_in_s", "viscous_lb_s_in")
TRACE_COLUMNS = ("t", "u", "x")
#: a trace fit's default bounds: these factors times the plant file's values (chosen: the file's
#: friction is a first guess within a factor of 4)
TRACE_SPAN = (0.25, 4.0)


def stribeck(v: np.ndarray, fs: float, fc: float, vs: float, sigma: float) -> np.ndarray:
    return (fc + (fs - fc) * np.exp(-np.square(v / vs))) * np.sign(v) + sigma * v


def friction_cost(v: np.ndarray, f: np.ndarray, x) -> float:
    """Mean squared residual (force units^2) of the model with x = (Fs, Fc, vs, sigma)."""
    fs, fc, vs, sigma = (float(a) for a in x)
    if not vs > 0:
        return PENALTY
    cost = float(np.mean(np.square(stribeck(v, fs, fc, vs, sigma) - f)))
    return cost if math.isfinite(cost) else PENALTY


def default_bounds(v: np.ndarray, f: np.ndarray) -> list[tuple[float, float]]:
    """Bounds that hold any plausible fit of the data: forces up to 1.5 max|F|, vs up to max|v|,
    sigma up to 2 max|F|/max|v|."""
    fmax, vmax = float(np.max(np.abs(f))), float(np.max(np.abs(v)))
    if not (fmax > 0 and vmax > 0):
        raise SoftPLCError("softplc: identify friction: the curve needs nonzero velocities and forces")
    return [(0.0, 1.5 * fmax), (0.0, 1.5 * fmax), (vmax * 1e-4, vmax), (0.0, 2.0 * fmax / vmax)]


def stribeck_plant(path: str):
    """The plant file's parameters (PlantParams); SoftPLCError unless its friction is Stribeck."""
    from softplc.plant.params import load_plant_params

    p = load_plant_params(path)
    if p.friction_model != "stribeck":
        raise SoftPLCError(f"softplc: identify friction: {path}: its friction model is '{p.friction_model}', not 'stribeck'")
    return p


def plant_values(params) -> dict[str, float]:
    """The plant's Stribeck parameters by NAMES (lb, in/s)."""
    return {n: float(getattr(params, f)) for n, f in zip(NAMES, PLANT_FIELDS)}


def curve_from_plant(path: str, points: int = 201, span: float = 20.0) -> tuple[np.ndarray, np.ndarray, dict[str, float]]:
    """(v, F, the plant's true parameters) of the plant file's Stribeck friction, at `points`
    velocities evenly over +-span*vs (0 left out: F is not defined there)."""
    true = plant_values(stribeck_plant(path))
    v = np.linspace(-span, span, points) * true["vs"]
    v = v[v != 0.0]
    return v, stribeck(v, true["Fs"], true["Fc"], true["vs"], true["sigma"]), true


# ---- a recorded open-loop run --------------------------------------------------------------------
@dataclass(frozen=True)
class Trace:
    """A recorded open-loop run: row k at time t[k] (s) with the valve command u[k] (V, the plant's
    input: held until the next row) and the piston position x[k] (in, the plant's coordinate);
    steps[k] plant steps from row k to row k + 1 (the rows' times on the plant's step grid)."""

    t: np.ndarray
    u: np.ndarray
    x: np.ndarray
    steps: np.ndarray


def read_trace(path: str, params) -> Trace:
    """The --trace CSV (t, u, x; a header row is skipped) on `params`' plant step; SoftPLCError
    naming FILE:LINE for a time that is not at least one plant step after the row before, or a
    position outside the stroke."""
    rows, lines = read_rows(path, "--trace", TRACE_COLUMNS)
    t, u, x = rows.T
    dt = params.dt_s
    grid = np.rint((t - t[0]) / dt).astype(np.int64)
    steps = np.diff(grid)
    for k in np.flatnonzero(steps < 1)[:1]:
        raise SoftPLCError(f"{path}:{lines[k + 1]}: t = {float(t[k + 1])!r} s is not at least one plant step ({dt:g} s) "
                           f"after the row before (t = {float(t[k])!r} s)")
    for k in np.flatnonzero((x < 0.0) | (x > params.stroke_in))[:1]:
        raise SoftPLCError(f"{path}:{lines[k]}: x = {float(x[k])!r} in is outside the plant's stroke [0, {params.stroke_in:g}] in")
    return Trace(t, u, x, steps)


def simulate_trace(params, trace: Trace) -> np.ndarray:
    """The plant's position (in) at each row of `trace`, from rest at its first position, driven
    by its commands. Raises PlantFault if the integration fails."""
    from softplc.plant.model import PneumaticPlant

    plant = PneumaticPlant(params, x0_in=float(trace.x[0]))
    x = np.empty_like(trace.x)
    x[0] = plant.x_in
    for k, n in enumerate(trace.steps):
        plant.advance(float(trace.u[k]), int(n))
        x[k + 1] = plant.x_in
    return x


def with_friction(params, x):
    """`params` with the Stribeck parameters x = (Fs, Fc, vs, sigma) (lb, in/s)."""
    return dataclasses.replace(params, **{f: float(v) for f, v in zip(PLANT_FIELDS, x)})


def trace_cost(params, trace: Trace, x) -> float:
    """Mean squared position residual (in^2) of the plant with friction x over the trace's rows
    after the first; PENALTY off the model's domain (vs <= 0, a negative force) or for a failed run."""
    from softplc.plant.model import PlantFault

    if not (x[2] > 0 and min(x) >= 0):
        return PENALTY
    try:
        sim = simulate_trace(with_friction(params, x), trace)
    except PlantFault:
        return PENALTY
    cost = float(np.mean(np.square(sim[1:] - trace.x[1:])))
    return cost if math.isfinite(cost) else PENALTY


def trace_bounds(params, path: str) -> list[tuple[float, float]]:
    """TRACE_SPAN times the plant file's values; SoftPLCError for a zero value (no scale to span)."""
    lo, hi = TRACE_SPAN
    bounds = []
    for name, value in plant_values(params).items():
        if not value > 0:
            raise SoftPLCError(f"softplc: identify friction: {path}: its {name} is {value:g}: give its bounds with --params {name}=LO:HI")
        bounds.append((lo * value, hi * value))
    return bounds
