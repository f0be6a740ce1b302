"""Air-spring stiffness and the open-loop poles (5.2, 5.4: eqs 67 and 88, Table 9, Fig 32).

Two stiffnesses are computed here, and docs/plant.md shows both beside Table 9:

- `eq67_stiffness_lb_in`: the dissertation's eq 67, k = c1/(x + x_T1)^2 + c2/(L - x + x_T2)^2
  with c_i = R*T*m_i held constant over the stroke.  Its shape fixes the dead lengths
  x_T = V_X/A (eqs 44-45); `fit_eq67` back-solves c1, c2, x_T1, x_T2 from Table 9.
- `adiabatic_stiffness_lb_in`: the stiffness of *our* model (eqs 28-29 with no flow):
  k = kappa*(P1*A1^2/V1 + P2*A2^2/V2), the spring the simulated payload actually feels.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from softplc.plant.params import PlantParams

# Table 9 (x in, k lb/in, imaginary part of the complex pole pair rad/s; real part -0.995).
TABLE9_X_IN = np.array([0.5, 2.0, 3.5, 5.0, 6.5])
TABLE9_K_LB_IN = np.array([142.22, 18.38, 11.09, 20.53, 147.18])
TABLE9_POLE_IMAG = np.array([47.6, 17.1, 13.3, 18.1, 48.4])
TABLE9_POLE_REAL = -0.995


@dataclass(frozen=True)
class Eq67Fit:
    """Eq 67 constants: c = R*T*m per chamber (lb*in) and dead lengths x_T (in)."""

    c1_lb_in: float
    c2_lb_in: float
    xt1_in: float
    xt2_in: float

    def dead_volumes_in3(self, params: PlantParams) -> tuple[float, float]:
        """V_X1 = A1*x_T1, V_X2 = A2*x_T2 (eqs 44-45)."""
        return params.area_blind_in2 * self.xt1_in, params.area_rod_side_in2 * self.xt2_in


def eq67_stiffness_lb_in(x_in: np.ndarray | float, fit: Eq67Fit, stroke_in: float) -> np.ndarray:
    """Eq 67 (stiffness at zero displacement from equilibrium), lb/in."""
    x = np.asarray(x_in, dtype=float)
    return fit.c1_lb_in / (x + fit.xt1_in) ** 2 + fit.c2_lb_in / (stroke_in - x + fit.xt2_in) ** 2


def _best_c(x: np.ndarray, k: np.ndarray, xt1: np.ndarray, xt2: np.ndarray, stroke: float):
    """For each (x_T1, x_T2) pair: c1, c2 minimizing sum((k_model/k - 1)^2), and that sum."""
    g1 = 1.0 / ((x[None, :] + xt1[:, None]) ** 2 * k[None, :])
    g2 = 1.0 / ((stroke - x[None, :] + xt2[:, None]) ** 2 * k[None, :])
    s11, s12, s22 = (g1 * g1).sum(1), (g1 * g2).sum(1), (g2 * g2).sum(1)
    b1, b2 = g1.sum(1), g2.sum(1)
    det = s11 * s22 - s12 * s12
    c1 = (b1 * s22 - b2 * s12) / det
    c2 = (b2 * s11 - b1 * s12) / det
    resid = ((c1[:, None] * g1 + c2[:, None] * g2 - 1.0) ** 2).sum(1)
    return c1, c2, resid


def fit_eq67(x_in: np.ndarray = TABLE9_X_IN, k_lb_in: np.ndarray = TABLE9_K_LB_IN,
             stroke_in: float = 7.0) -> Eq67Fit:
    """Least-squares (relative error) fit of eq 67 to stiffness data: grid over x_T1, x_T2
    (c1, c2 solved linearly at each point), refined around the best cell."""
    x, k = np.asarray(x_in, float), np.asarray(k_lb_in, float)
    center, half, n = np.array([0.5, 0.5]), 0.49, 99
    for _ in range(4):
        a = np.linspace(center[0] - half, center[0] + half, n)
        b = np.linspace(center[1] - half, center[1] + half, n)
        xt1, xt2 = (m.ravel() for m in np.meshgrid(a, b, indexing="ij"))
        c1, c2, resid = _best_c(x, k, xt1, xt2, stroke_in)
        i = int(np.argmin(resid))
        center, half = np.array([xt1[i], xt2[i]]), half * 4.0 / n
    return Eq67Fit(float(c1[i]), float(c2[i]), float(xt1[i]), float(xt2[i]))


def adiabatic_stiffness_lb_in(params: PlantParams, x_in: float, p1_psia: float,
                              p2_psia: float) -> float:
    """-dF/dx of our model with the air masses held (eqs 28-29 with m_dot = 0), lb/in; the
    chambers' polytropic index n (k when adiabatic) times the isothermal stiffness."""
    a1, a2 = params.area_blind_in2, params.area_rod_side_in2
    v1 = a1 * x_in + params.dead_volume_blind_in3
    v2 = a2 * (params.stroke_in - x_in) + params.dead_volume_rod_in3
    return params.chamber_polytropic_index * (p1_psia * a1 * a1 / v1 + p2_psia * a2 * a2 / v2)


def eq88_poles(k_lb_in: float, mass_lb_s2_in: float, viscous_lb_s_in: float) -> complex:
    """The upper complex pole of eq 88: -b/2M + i*sqrt(k/M - (b/2M)^2) (the other is 0)."""
    sigma = viscous_lb_s_in / (2.0 * mass_lb_s2_in)
    return complex(-sigma, np.sqrt(k_lb_in / mass_lb_s2_in - sigma * sigma))
