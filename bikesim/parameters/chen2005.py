"""The two-wheeled vehicle of Chen, Dao & Yang (2005), Table 1, reconstructed as a Whipple
parameter set (the preset ``chen2005``), and its reference point c.

C.-K. Chen, T.-S. Dao, C.-K. Yang, "Turning dynamics and equilibrium of two-wheeled
vehicles", J. Mech. Sci. Technol. 19 (2005) 377–387 (seed
``turning_dynamics_two_wheeled_vehicles_chen2005.txt``).

Chen's vehicle has four bodies — A (vehicle body), B (rear wheel), F (fork), D (front
wheel) — in SAE axes (x forward, y right, z down: the paper's axes here too), positions of
A, B and the head point e relative to his reference point c (frame F_c), those of F and D
relative to e in the fork frame F_e, which is F_c turned by the rake ε about y.  The text of
Table 1 is garbled; what is read from it, and each choice where it is not legible:

=================  ==============================  =====================================
Table 1 entry      seed text                       reconstruction
=================  ==============================  =====================================
m_a, m_b           ``rna 11 05 (kg) m~ 2 09 (kg)``  11.05 kg (body), 2.09 kg (rear wheel)
m_d, m_f           ``ma 3 92(kg) m: 4 04 (kg)``    3.92 kg (front wheel), 4.04 kg (fork);
                                                   the wheels' I_yy ≈ m r² confirm the pairing
ρ_a (body, c)      ``Oa (0 1296, 0, 0 285)``       (0.1296, 0, 0.285) m
ρ_b (rear wheel)   ``pb (--0365, 0, 0503)``        (−0.365, 0, 0.503) m: h_c = r + z_b
                                                   = 0.828 m (Table 2's Z ≈ −h_c cos φ)
ρ_d (front wheel)  ``pa (0, 0, 0 601)``            (0, 0, 0.601) m in F_e: on the fork axis
                                                   (no fork offset), 0.581 / cos ε = 0.6015
ρ_e (head point)   ``Pe (--7 789, O, 0078)``       (0.789, 0, −0.078) m: z_e < 0 as the text
                                                   says; eq. (33)'s L_AB = −x_b + x_e +
                                                   (h_c − z_e) tan ε = w + c holds
ρ_f (fork)         ``p: (0 017, 0, 0 1083)``       (0.017, 0, 0.1083) m in F_e
r, g, ε            ``r 0 325(m)``, ``g 9 80665``,  0.325 m (both wheels), 9.80665 m/s²,
                   ``15~``                         15° (= Meijaard's steer axis tilt λ)
I_B, I_D           ``0 109 0 0 / 0218 0 / 0 109``,  diag(0.109, 0.218, 0.109),
                   ``0 204 ... 0 408 ... 0 204``   diag(0.204, 0.408, 0.204) kg m²
I_F (fork, F_e)    ``0 421 0 384 1 ... 004t``      diag(0.421, 0.384, 0.041) kg m², turned
                                                   to the paper's axes by ε
I_A (body)         ``o,o7 1 934 / o _OoO,] /       I_yy = 1.934, I_zz = 1.558 kg m² (read);
                   [ 1 558 ]``                     I_xx illegible: 0.5 kg m² (≈ 1.3 × the
                                                   flat-frame bound I_yy − I_zz = 0.376);
                                                   I_xz = 0 (illegible)
=================  ==============================  =====================================

Hence (Meijaard's symbols, origin at the rear contact): w = −x_b + x_e + (h_c − z_e − r) tan ε
(the front wheel centre where the fork axis is at height r), c = r tan ε (the axis through
the wheel centre: zero offset), the centres of mass of A and F from c and e, F's inertia
I = R_ε I_F R_εᵀ.  The steer torque and, weakly, the speeds depend on the illegible inertias
(``docs/results/chen2005_table2.md`` gives the sensitivity); radii, heights and pitch are
kinematics and depend on the geometry alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bikesim.parameters.whipple import WhippleParameters

Vector = tuple[float, float, float]


@dataclass(frozen=True)
class ChenTable1:
    """Table 1 as read (SI units, degrees for the rake; see the module docstring)."""

    m_a: float = 11.05
    m_b: float = 2.09
    m_d: float = 3.92
    m_f: float = 4.04
    rho_a: Vector = (0.1296, 0.0, 0.285)
    rho_b: Vector = (-0.365, 0.0, 0.503)
    rho_d: Vector = (0.0, 0.0, 0.601)
    rho_e: Vector = (0.789, 0.0, -0.078)
    rho_f: Vector = (0.017, 0.0, 0.1083)
    r: float = 0.325
    g: float = 9.80665
    rake_deg: float = 15.0
    I_B: Vector = (0.109, 0.218, 0.109)
    I_D: Vector = (0.204, 0.408, 0.204)
    I_F: Vector = (0.421, 0.384, 0.041)
    I_A: Vector = (0.5, 1.934, 1.558)
    I_A_xz: float = 0.0

    def point_c(self) -> Vector:
        """Chen's reference point c relative to the rear contact, upright (paper axes) [m]."""
        return (-self.rho_b[0], 0.0, -(self.r + self.rho_b[2]))

    def parameters(self) -> WhippleParameters:
        """The Whipple parameter set of this reading of Table 1."""
        eps, r = math.radians(self.rake_deg), self.r
        R = _rotation_y(eps)
        c_point = np.array(self.point_c())
        head = c_point + np.array(self.rho_e)
        w = -self.rho_b[0] + self.rho_e[0] + (-c_point[2] - self.rho_e[2] - r) * math.tan(eps)
        body = c_point + np.array(self.rho_a)
        fork = head + R @ np.array(self.rho_f)
        I_A = np.diag(self.I_A)
        I_A[0, 2] = I_A[2, 0] = self.I_A_xz
        I_F = R @ np.diag(self.I_F) @ R.T
        return WhippleParameters(
            w=float(w), c=r * math.tan(eps), lam=eps, g=self.g,
            rR=r, mR=self.m_b, IRxx=self.I_B[0], IRyy=self.I_B[1],
            xB=float(body[0]), zB=float(body[2]), mB=self.m_a,
            IBxx=float(I_A[0, 0]), IByy=float(I_A[1, 1]), IBzz=float(I_A[2, 2]), IBxz=float(I_A[0, 2]),
            xH=float(fork[0]), zH=float(fork[2]), mH=self.m_f,
            IHxx=float(I_F[0, 0]), IHyy=float(I_F[1, 1]), IHzz=float(I_F[2, 2]), IHxz=float(I_F[0, 2]),
            rF=r, mF=self.m_d, IFxx=self.I_D[0], IFyy=self.I_D[1],
        )  # fmt: skip


def _rotation_y(angle: float) -> np.ndarray:
    """F_e → F_c: the rake ε turns z (down the fork) to (sin ε, 0, cos ε)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


TABLE1 = ChenTable1()
CHEN2005: WhippleParameters = TABLE1.parameters()
"""Chen, Dao & Yang (2005) Table 1, reconstructed (module docstring)."""
#: Chen's reference point c, relative to the rear contact, upright (paper axes) [m].
POINT_C: Vector = TABLE1.point_c()
