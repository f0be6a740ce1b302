"""Two 3/2 proportional valves, one per chamber (seed 002, eqs 1-6 and 19).

The plant has one valve input u (V), the controller output of seed 002 eq 19, first-order lagged
into the SPOOL state (time constant `spool_time_constant`, the kernel's spool equation). The pair
forms its two valve signals from it,

    u1 = centre + u  (chamber 1, blind end),   u2 = centre - u  (chamber 2, rod end),

each clamped to [signal_min, signal_max] (0-5 V). A valve whose signal is at or above the dead
zone's upper edge u_m connects its chamber to supply, at or below the lower edge u_n to exhaust,
and inside (u_n, u_m) closes both ports: no flow at all. The opening metres with (u - centre), as
eq 1 prints it (so the flow area steps from 0 to K_V*(u_m - centre) at the edge), with gains K_V1
(building pressure) and K_V2 (exhausting pressure) of Table 1:

    m_dot = gamma(p_dn/p_up) * p_up * sqrt(k/(R*T)) * K_V*|u - centre|,
    gamma(r) = sqrt(2/(k-1) * (r^(2/k) - r^((k+1)/k)))   for r > r_c = (2/(k+1))^(k/(k-1)),
    gamma(r) = (2/(k+1))^((k+1)/(2(k-1)))  (= 0.58, eq 2)  for r <= r_c (choked).

With `valve.flow_curve` (plant.valve_curves) the pair is one 5/3 spool at U = centre + u: each
path that is open has the area gain x (signal_max - centre) x the curve's share at U (the same
share for both chambers' paths), in place of gain x |u - centre|.

Eqs 2-6 write gamma with (p_dn/p_up)^((k+1)/(2k)) * sqrt((p_dn/p_up)^((1-k)/k) - 1), the same
function. We take the critical ratio of eq 2 (0.528) for all four (eqs 3, 5, 6 print exponent
1/(k-1), a misprint: gamma would be discontinuous there), and the choked factor computed from k
(0.5787 for k = 1.3997; the paper rounds it to 0.58) so the flow is continuous at r_c. Flow
runs from the higher to the lower pressure (a chamber above supply pushes air back into the
supply line, one below atmosphere draws air in). Flows are returned in SCFM (x scfm_per_mass_flow),
with the flow factor of the corrections section, like the MPYE-5's.
"""

from __future__ import annotations

import math

import numpy as np

from softplc.core.numeric import jitable
from softplc.plant.valve_curves import FESTO_MPYE_2006
from softplc.plant.vectors import (
    FLOW_FACTOR,
    KAPPA,
    ORIFICE_CHOKED,
    ORIFICE_CRITICAL,
    P_ATM,
    P_SUPPLY,
    PAIR_CENTRE,
    PAIR_DEAD_HI,
    PAIR_DEAD_LO,
    PAIR_FLOW_CURVE,
    PAIR_GAIN_EXHAUST,
    PAIR_GAIN_SUPPLY,
    PAIR_U_MAX,
    PAIR_U_MIN,
    R_GAS,
    SCFM_PER_MASS,
    TEMP,
)

# the one measured curve (FLOW_CURVES index 1), as constant arrays the compiled kernel keeps
CURVE_SIGNAL_V = np.array([v for v, _ in FESTO_MPYE_2006.points])
CURVE_SHARE = np.array([q / 100.0 for _, q in FESTO_MPYE_2006.points])


@jitable
def orifice_mass_flow(p_up: float, p_dn: float, area_in2: float, p) -> float:
    """Mass flow (lb*s/in per s, >= 0) from p_up to p_dn (psia) through area_in2 (eqs 1-6)."""
    if p_up <= p_dn or area_in2 <= 0.0:
        return 0.0
    k = p[KAPPA]
    r = p_dn / p_up
    if r <= p[ORIFICE_CRITICAL]:
        gamma = p[ORIFICE_CHOKED]
    else:  # r^(2/k) - r^((k+1)/k) = a*(a - r) with a = r^(1/k): one pow, not two
        a = r ** (1.0 / k)
        gamma = math.sqrt(2.0 / (k - 1.0) * (a * (a - r)))
    return gamma * p_up * math.sqrt(k / (p[R_GAS] * p[TEMP])) * area_in2


@jitable
def valve_mass_flow(p_chamber: float, u_valve: float, p, opening_v: float = -1.0) -> float:
    """Mass flow into one chamber (signed) through its 3/2 valve at signal u_valve (V); the open
    path's area is its gain times |u_valve - centre|, or times opening_v (V) if that is >= 0."""
    u = min(max(u_valve, p[PAIR_U_MIN]), p[PAIR_U_MAX])
    centre = p[PAIR_CENTRE]
    if u >= p[PAIR_DEAD_HI]:  # building pressure: supply -> chamber
        area = p[PAIR_GAIN_SUPPLY] * (u - centre if opening_v < 0.0 else opening_v)
        ps = p[P_SUPPLY]
        if ps >= p_chamber:
            return orifice_mass_flow(ps, p_chamber, area, p)
        return -orifice_mass_flow(p_chamber, ps, area, p)
    if u <= p[PAIR_DEAD_LO]:  # exhausting pressure: chamber -> atmosphere
        area = p[PAIR_GAIN_EXHAUST] * (centre - u if opening_v < 0.0 else opening_v)
        pa = p[P_ATM]
        if p_chamber >= pa:
            return -orifice_mass_flow(p_chamber, pa, area, p)
        return orifice_mass_flow(pa, p_chamber, area, p)
    return 0.0  # dead zone: both ports closed


@jitable
def pair_flows_scfm(p1: float, p2: float, u_volts: float, p) -> tuple:
    """(Q1, Q2): flows into chambers 1 and 2 (SCFM, flow factor applied); u1 = c + u, u2 = c - u."""
    centre = p[PAIR_CENTRE]
    opening_v = -1.0
    if p[PAIR_FLOW_CURVE] > 0.0:  # one spool at centre + u: the curve's share of the full opening
        opening_v = np.interp(centre + u_volts, CURVE_SIGNAL_V, CURVE_SHARE) * (p[PAIR_U_MAX] - centre)
    m1 = valve_mass_flow(p1, centre + u_volts, p, opening_v)
    m2 = valve_mass_flow(p2, centre - u_volts, p, opening_v)
    scale = p[SCFM_PER_MASS] * p[FLOW_FACTOR]
    return m1 * scale, m2 * scale
