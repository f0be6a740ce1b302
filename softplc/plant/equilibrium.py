"""The rest state `reset(x0)` starts from: zero velocity and a perfect pressure balance (6.3).

SIM8's initial-state block is lost.  "Perfect pressure balance" gives one equation (eq 30 with
dx = 0 and no friction): P1*A1 - P2*A2 - Pa*A_rod + M*g = 0.  The second condition we add is that
neither chamber exchanges air with the valve: each pressure equals the pressure its port is
connected to (Tables 7-8) at one common spool position, inside the null band.  The state is then
a true equilibrium of the model under that constant command (`balance_spool_v`), and the rod end
carries the payload at the higher pressure, as 6.3 describes for the real axis.  For the shipped
parameters: spool -0.277 V, P1 = 43.5 psia, P2 = 63.8 psia.

The 3/2 valve pair (docs/plant.md "Valve models") passes no air at u = 0 (both valves at the
centre, inside their dead zone), so any balanced pair of pressures is a rest state; we take the
vented one: the chamber that does not carry the weight at atmosphere, the other at atmosphere plus
the weight over its area (both at atmosphere for a horizontal payload), spool 0.

Seed 001's solenoid valves rest in Table 1's stop state, both fill valves open: each chamber at
its regulator's pressure. The regulators are set for the force balance (seed 001: 207/227 kPa
and so on); what they leave over is held by friction, as on the real rig.
"""

from __future__ import annotations

from dataclasses import dataclass

from softplc.plant.params import PlantParams
from softplc.plant.stepping import PY_KERNEL
from softplc.plant.vectors import (
    A1,
    A2,
    A_ROD,
    GRAV_EFFECTIVE,
    MASS,
    P_ATM,
    SOL_REG_BLIND,
    SOL_REG_ROD,
    SPOOL_LIMIT,
    VALVE_MODEL,
    VALVE_MPYE5,
    VALVE_SOLENOID,
    pack_params,
)

_BISECTIONS = 200  # far past double precision; the force is piecewise linear in the spool


@dataclass(frozen=True)
class RestState:
    """Chamber pressures (psia) and the spool position (V) of the balanced rest state."""

    p1_psia: float
    p2_psia: float
    balance_spool_v: float


def _force_at_spool_lb(spool_v: float, p) -> float:
    """Eq 30 force at rest with both chambers at their connection pressures."""
    p1c, p2c = PY_KERNEL.connection_pressures(spool_v, p)
    return p1c * p[A1] - p2c * p[A2] - p[P_ATM] * p[A_ROD] + p[MASS] * p[GRAV_EFFECTIVE]


def rest_state(params: PlantParams) -> RestState:
    """The balanced, flow-free rest state (independent of x0); ValueError if none exists."""
    p = pack_params(params, params.stroke_in)
    if p[VALVE_MODEL] == VALVE_SOLENOID:
        return RestState(p[SOL_REG_BLIND], p[SOL_REG_ROD], 0.0)
    if p[VALVE_MODEL] != VALVE_MPYE5:
        return _vented_rest_state(p)
    lo, hi = -p[SPOOL_LIMIT], p[SPOOL_LIMIT]
    if not _force_at_spool_lb(lo, p) <= 0.0 <= _force_at_spool_lb(hi, p):
        raise ValueError("no spool position balances the payload with these pressures")
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        if _force_at_spool_lb(mid, p) > 0.0:
            hi = mid
        else:
            lo = mid
    spool = 0.5 * (lo + hi)
    p1c, p2c = PY_KERNEL.connection_pressures(spool, p)
    return RestState(p1c, p2c, spool)


def _vented_rest_state(p) -> RestState:
    """The 3/2 pair's rest state: u = 0, the unloaded chamber at atmosphere (module doc)."""
    weight, pa = p[MASS] * p[GRAV_EFFECTIVE], p[P_ATM]
    if weight >= 0.0:  # gravity extends: the rod end carries it (Pa*A1 - Pa*A_rod = Pa*A2)
        return RestState(pa, pa + weight / p[A2], 0.0)
    return RestState(pa - weight / p[A1], pa, 0.0)
