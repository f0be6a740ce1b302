"""FROZEN: the plant kernel as it was before the issue 11 redesign. Never edit this file.

This is softplc's plant stepping kernel at commit aec008b ("Layered package: ..."), the last
commit before 7af40ac ("plant: friction family"), which began the redesign of the plant into a
family of parts (friction models sim8 / stribeck / lugre, valve models mpye5 /
proportional_3_2_pair) dispatched at run time inside one numba kernel. It is the reference for
issue 11's requirements that the dissertation rig through the new path gives the same trace as
this fused kernel (1e-9 relative; tests/plant/test_kernel_legacy.py) and at least its speed
(benchmarks/bench_plants.py, both measured side by side in one run).

It is the code of these files at aec008b, concatenated in dependency order, verbatim except for
the imports (rewritten so that the module is self-contained: it uses only numpy and
`softplc.core.numeric`'s `jitable` / `compile_kernel`) and the compiled kernel's cache name:

- softplc/plant/vectors.py: the OLD state layout (5 slots: x, dx, P1, P2, spool) and parameter
  layout (43 slots), and `pack_params`, which builds the old parameter vector from a
  `PlantParams` (it reads only attributes today's `PlantParams` still has, so it is the adapter
  from today's parameters to this kernel);
- softplc/plant/valve.py: the MPYE-5 flows with tubing losses;
- softplc/plant/cylinder.py: `euler_step` with SIM8's friction (the only friction model then);
- softplc/plant/stepping.py: `advance`, `advance_record`, `PY_KERNEL`, `numba_kernel()`.

Editing it would silently move the reference the redesign is measured against: a change to the
plant belongs in softplc/plant/, and this file stays as aec008b had it. `numba_kernel()` compiles
it like softplc compiles its own kernels (`compile_kernel`: njit, cache=True,
error_model="numpy"), cached under `cache_root()/legacy-plant-kernel-aec008b`.
"""

# frozen code: the comparisons stay comparisons (max() would change how a NaN propagates)
# ruff: noqa: FURB136, PLR1730

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace
from typing import TYPE_CHECKING

import numpy as np

from softplc.core import numeric
from softplc.core.numeric import compile_kernel, jitable

if TYPE_CHECKING:
    from softplc.plant.params import PlantParams

COMMIT = "aec008b1a460b8e3868469049fe956fe4dc67d0d"


# --------------------------------------------------------------------------------------------
# aec008b:softplc/plant/vectors.py
# --------------------------------------------------------------------------------------------
# ---- state vector ----
X, DX, P1, P2, SPOOL = range(5)  # in, in/s, psia, psia, V (spool in volts of steady command)
STATE_SIZE = 5

# ---- parameter vector ----
(
    P_ATM, P_SUPPLY, TEMP, GRAV, KAPPA, R_GAS,
    A1, A2, A_ROD, STROKE, STOP, VX1, VX2,
    MASS, VISCOUS, F_STAT, F_DYN, V_STICK,
    TAU_SPOOL, SPOOL_LIMIT, CV_MIN,
    S2B_OFF, S2B_LIN, S2B_QUAD,
    B2E_OFF, B2E_LIN, B2E_QUAD,
    S2R_OFF, S2R_LIN, S2R_QUAD,
    R2E_OFF, R2E_LIN, R2E_QUAD,
    BLIND_EXH_EDGE, BLIND_SUP_EDGE, ROD_SUP_EDGE, ROD_EXH_EDGE,
    LOSS_SUPPLY, LOSS_EXHAUST, LOSS_CHAMBER,
    ISA_C, SCFM_PER_MASS, FLOW_FACTOR,
    PARAM_SIZE,
) = range(44)


def pack_params(p: PlantParams, stop_in: float) -> np.ndarray:
    """The kernel's parameter vector; `stop_in` is the extension hard stop (stroke or 4.6 in)."""
    v = np.zeros(PARAM_SIZE)
    v[P_ATM], v[P_SUPPLY], v[TEMP], v[GRAV] = (
        p.p_atm_psia, p.p_supply_psia, p.temperature_r, p.gravity_in_s2)
    v[KAPPA], v[R_GAS] = p.specific_heat_ratio, p.gas_constant_in2_s2r
    v[A1], v[A2], v[A_ROD] = p.area_blind_in2, p.area_rod_side_in2, p.area_rod_in2
    v[STROKE], v[STOP] = p.stroke_in, stop_in
    v[VX1], v[VX2] = p.dead_volume_blind_in3, p.dead_volume_rod_in3
    v[MASS], v[VISCOUS] = p.mass_lb_s2_in, p.viscous_lb_s_in
    v[F_STAT], v[F_DYN] = p.effective_stiction_lb, p.effective_coulomb_lb
    v[V_STICK] = p.stick_velocity_in_s
    v[TAU_SPOOL], v[SPOOL_LIMIT], v[CV_MIN] = p.spool_tau_s, p.spool_limit_v, p.cv_min
    for base, path in ((S2B_OFF, p.supply_to_blind), (B2E_OFF, p.blind_to_exhaust),
                       (S2R_OFF, p.supply_to_rod), (R2E_OFF, p.rod_to_exhaust)):
        v[base], v[base + 1], v[base + 2] = path.offset_v, path.linear_per_v, path.quadratic_per_v2
    v[BLIND_EXH_EDGE], v[BLIND_SUP_EDGE] = p.blind_exhaust_edge_v, p.blind_supply_edge_v
    v[ROD_SUP_EDGE], v[ROD_EXH_EDGE] = p.rod_supply_edge_v, p.rod_exhaust_edge_v
    v[LOSS_SUPPLY] = p.supply_line_loss_psi_scfm2
    v[LOSS_EXHAUST] = p.exhaust_line_loss_psi_scfm2
    v[LOSS_CHAMBER] = p.chamber_line_loss_psi_scfm2
    v[ISA_C], v[SCFM_PER_MASS], v[FLOW_FACTOR] = p.isa_constant, p.scfm_per_mass_flow, p.flow_factor
    return v


# --------------------------------------------------------------------------------------------
# aec008b:softplc/plant/valve.py
# --------------------------------------------------------------------------------------------
_NEWTON_RTOL = 1e-6  # on Q^2, per step: the step that gets under it leaves ~1e-12 (quadratic)
_MAX_ITERATIONS = 100  # Newton needs 1-4 here; the bisection fallback guarantees termination


@jitable
def path_cv(spool_abs_v: float, p, base: int) -> float:
    """Table 4 Cv of the path whose (offset, linear, quadratic) start at p[base], floored at Cv_min."""
    d = spool_abs_v - p[base]
    cv = p[base + 1] * d + p[base + 2] * d * d
    return cv if cv > p[CV_MIN] else p[CV_MIN]


@jitable
def connection_pressures(spool_v: float, p) -> tuple:
    """Pressures (psia) the valve connects chambers 1 and 2 to (Tables 7-8, SIM8 null band)."""
    pa, ps = p[P_ATM], p[P_SUPPLY]
    lo1, hi1 = -p[BLIND_EXH_EDGE], p[BLIND_SUP_EDGE]
    if spool_v <= lo1:
        p1c = pa
    elif spool_v >= hi1:
        p1c = ps
    else:
        p1c = pa + (ps - pa) * (spool_v - lo1) / (hi1 - lo1)
    lo2, hi2 = -p[ROD_SUP_EDGE], p[ROD_EXH_EDGE]
    if spool_v <= lo2:
        p2c = ps
    elif spool_v >= hi2:
        p2c = pa
    else:
        p2c = ps - (ps - pa) * (spool_v - lo2) / (hi2 - lo2)
    return p1c, p2c


@jitable
def tubing_valve_flow_scfm(p_up: float, p_dn: float, cv: float, loss_up: float,
                           loss_dn: float, isa_c: float, temp_r: float) -> float:
    """Flow (SCFM, >= 0) from line pressure p_up to p_dn through tubing + valve (see module doc)."""
    dp = p_up - p_dn
    if dp <= 0.0:
        return 0.0
    k = (isa_c * cv) ** 2 / (9.0 * temp_r)
    e0 = 2.0 * p_up + p_dn
    s_free = k * e0 * e0 * dp / p_up  # flow^2 without tubing: an upper bound
    a = loss_up + loss_dn
    if a <= 0.0:
        return math.sqrt(s_free)
    e1 = loss_dn - 2.0 * loss_up
    s_tube = dp / a  # flow^2 if the whole drop were in the tubing: the other upper bound
    lo = 0.0
    hi = min(s_free, s_tube)
    s = s_free * s_tube / (s_free + s_tube)  # series resistances: a start within a few %
    for _ in range(_MAX_ITERATIONS):
        e = e0 + e1 * s
        d = dp - a * s
        h = k * e * e * d - s * (p_up - loss_up * s)
        if h == 0.0:
            break
        if h > 0.0:
            lo = s
        else:
            hi = s
        dh = k * (2.0 * e1 * e * d - a * e * e) - (p_up - 2.0 * loss_up * s)
        if dh == 0.0:  # flat spot (never seen in practice): bisect instead
            s_next = 0.5 * (lo + hi)
        else:
            s_next = s - h / dh
        if abs(s_next - s) <= _NEWTON_RTOL * s:
            s = s_next  # quadratic convergence: the error left is ~RTOL^2
            break
        if not (lo < s_next < hi):
            s_next = 0.5 * (lo + hi)
        s = s_next
    return math.sqrt(s)


@jitable
def chamber_flow_scfm(p_chamber: float, p_port: float, cv: float, loss_port: float,
                      p) -> float:
    """Flow into one chamber (SCFM, signed) between it and the port pressure it is connected to."""
    loss_chamber = p[LOSS_CHAMBER]
    if p_port > p_chamber:
        return tubing_valve_flow_scfm(p_port, p_chamber, cv, loss_port, loss_chamber,
                                      p[ISA_C], p[TEMP])
    return -tubing_valve_flow_scfm(p_chamber, p_port, cv, loss_chamber, loss_port,
                                   p[ISA_C], p[TEMP])


@jitable
def chamber_flows_scfm(p1: float, p2: float, spool_v: float, p) -> tuple:
    """(Q1, Q2): flows into chambers 1 and 2, SCFM, with the 6.3 flow factor applied."""
    lim = p[SPOOL_LIMIT]
    spool = min(max(spool_v, -lim), lim)
    spool_abs = abs(spool)
    if spool < 0.0:  # ports 4->5 (blind to exhaust) and 1->2 (supply to rod)
        cv1, loss1 = path_cv(spool_abs, p, B2E_OFF), p[LOSS_EXHAUST]
        cv2, loss2 = path_cv(spool_abs, p, S2R_OFF), p[LOSS_SUPPLY]
    else:  # ports 1->4 (supply to blind) and 2->3 (rod to exhaust)
        cv1, loss1 = path_cv(spool_abs, p, S2B_OFF), p[LOSS_SUPPLY]
        cv2, loss2 = path_cv(spool_abs, p, R2E_OFF), p[LOSS_EXHAUST]
    p1c, p2c = connection_pressures(spool, p)
    q1 = chamber_flow_scfm(p1, p1c, cv1, loss1, p)
    q2 = chamber_flow_scfm(p2, p2c, cv2, loss2, p)
    return q1 * p[FLOW_FACTOR], q2 * p[FLOW_FACTOR]


# --------------------------------------------------------------------------------------------
# aec008b:softplc/plant/cylinder.py
# --------------------------------------------------------------------------------------------
@jitable
def sign(v: float) -> float:
    """MATLAB's sign(): -1, 0 or 1."""
    return 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)


@jitable
def net_force_lb(x: float, dx: float, p1: float, p2: float, p) -> float:
    """Eq 30 without friction: pressure, rod-side atmosphere, viscous and weight forces (lb)."""
    return (p1 * p[A1] - p2 * p[A2] - p[P_ATM] * p[A_ROD] - p[VISCOUS] * dx
            + p[MASS] * p[GRAV])


@jitable
def acceleration_in_s2(dx: float, f_sum: float, h_s: float, p) -> float:
    """Payload acceleration with SIM8's stiction / Coulomb / stick-on-reversal logic."""
    f_stat, m = p[F_STAT], p[MASS]
    if abs(dx) <= p[V_STICK]:
        if f_sum <= -f_stat:
            return (f_sum + f_stat) / m
        if f_sum >= f_stat:
            return (f_sum - f_stat) / m
        return 0.0
    d2x = (f_sum - p[F_DYN] * sign(dx)) / m
    if sign(dx + d2x * h_s) != sign(dx) and -f_stat <= f_sum <= f_stat:
        return -dx / h_s
    return d2x


@jitable
def euler_step(state, p, u_volts: float, h_s: float):
    """Advance `state` by h_s seconds under valve command u_volts.

    Returns (ok, Q1, Q2): False if the state would turn non-finite, and the chamber flows (SCFM)
    that drove the step - what SIM8 records as dm1, dm2."""
    x, dx, p1, p2, spool = state[X], state[DX], state[P1], state[P2], state[SPOOL]
    q1, q2 = chamber_flows_scfm(p1, p2, spool, p)
    rt = p[R_GAS] * p[TEMP]
    m1, m2 = q1 / p[SCFM_PER_MASS], q2 / p[SCFM_PER_MASS]
    dp1 = p[KAPPA] * (rt * m1 - p1 * p[A1] * dx) / (p[A1] * x + p[VX1])
    dp2 = p[KAPPA] * (rt * m2 + p2 * p[A2] * dx) / (p[A2] * (p[STROKE] - x) + p[VX2])
    f_sum = net_force_lb(x, dx, p1, p2, p)
    d2x = acceleration_in_s2(dx, f_sum, h_s, p)

    spool_new = spool + (u_volts - spool) / p[TAU_SPOOL] * h_s
    # floors written as comparisons (not max) so a NaN is kept and caught below
    p1_new = p1 + dp1 * h_s
    if p1_new < 0.0:
        p1_new = 0.0
    p2_new = p2 + dp2 * h_s
    if p2_new < 0.0:
        p2_new = 0.0
    x_new = x + dx * h_s + 0.5 * d2x * h_s * h_s
    dx_new = dx + d2x * h_s
    if x_new < 0.0:
        x_new, dx_new = 0.0, 0.0
    elif x_new > p[STOP]:
        x_new, dx_new = p[STOP], 0.0
    # f_sum too: the stiction branch would read a NaN force as "stuck" and hide it
    if not (math.isfinite(x_new) and math.isfinite(dx_new) and math.isfinite(p1_new)
            and math.isfinite(p2_new) and math.isfinite(spool_new) and math.isfinite(f_sum)):
        return False, q1, q2
    state[X], state[DX], state[P1], state[P2], state[SPOOL] = (
        x_new, dx_new, p1_new, p2_new, spool_new)
    return True, q1, q2


# --------------------------------------------------------------------------------------------
# aec008b:softplc/plant/stepping.py
# --------------------------------------------------------------------------------------------
@jitable
def plant_step(state, p, u_volts: float, dt_s: float, substeps: int) -> bool:
    h_s = dt_s / substeps
    for _ in range(substeps):
        ok, _, _ = euler_step(state, p, u_volts, h_s)
        if not ok:
            return False
    return True


def advance(state, p, u_volts: float, n_steps: int, dt_s: float, substeps: int) -> int:
    for k in range(n_steps):
        if not plant_step(state, p, u_volts, dt_s, substeps):
            return k
    return n_steps


def advance_record(state, p, u_volts: float, n_steps: int, dt_s: float, substeps: int, out) -> int:
    for k in range(n_steps):
        if not plant_step(state, p, u_volts, dt_s, substeps):
            return k
        for j in range(STATE_SIZE):
            out[k, j] = state[j]
    return n_steps


_ENTRIES = {
    "advance": advance,
    "advance_record": advance_record,
    "chamber_flows_scfm": chamber_flows_scfm,
    "connection_pressures": connection_pressures,
    "tubing_valve_flow_scfm": tubing_valve_flow_scfm,
}
PY_KERNEL = SimpleNamespace(**_ENTRIES)
_numba_kernel: SimpleNamespace | None = None


def numba_kernel() -> SimpleNamespace:
    """The entry points compiled by numba (the first call compiles or loads them)."""
    global _numba_kernel
    if _numba_kernel is None:
        _numba_kernel = compile_kernel(_ENTRIES, "legacy plant kernel aec008b", (Path(__file__).parent, Path(numeric.__file__).parent))
    return _numba_kernel
