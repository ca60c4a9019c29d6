"""Elastic sheaves: the groove's half-angle change and its own elasticity (issue 14).

Each pulley carries three deformation coordinates (slots D_OPEN_*, D_TILT_A_*, D_TILT_B_*), the
groove half-angle change of both sheaves (mirror-symmetric) as a function of the polar angle phi
about the pulley centre, delta_beta(phi) = e + a cos(phi) + b sin(phi): e the uniform opening,
(a, b) the load-following tilt (Sattler 1999: beta(theta) = beta_0 + (Delta / 2)
sin(theta - theta_c + pi / 2), so Delta / 2 = sqrt(a^2 + b^2), theta_c = atan2(b, a)).

Linearised groove: the gap at radius r opens by 2 r delta_beta / cos^2(alpha), so the wedge
reference radius drops to R_g (1 - delta_beta / (sin(alpha) cos(alpha))) (:func:`groove_scale`;
the wedge law, multibody.kernel.wedge, adds the gradients). Here: the sheaves' own energy
1/2 K_e e^2 + 1/2 K_t (a^2 + b^2) per pulley and a modal damping (dissipation). A stiffness of 0
holds its coordinates at 0 (their force is zeroed; they start at rest), so rigid sheaves leave
every coordinate at exactly 0 and uncoupled.
"""
from __future__ import annotations

import numba

from multibody.kernel.slots import (D_OPEN_P, D_OPEN_S, P_C_OPEN_P, P_C_OPEN_S, P_C_TILT_P,
                                    P_C_TILT_S, P_K_OPEN_P, P_K_OPEN_S, P_K_TILT_P, P_K_TILT_S)


@numba.njit(cache=True, inline="always")
def groove_scale(e, a, b, ed, ad, bd, cphi, sphi, s_def):
    """Factor on the rigid reference radius, 1 - s delta_beta (s = 1 / (sin alpha cos alpha)),
    its time rate at a fixed polar angle, and its derivative by the polar angle phi
    (cphi, sphi = cos phi, sin phi)."""
    db = e + a * cphi + b * sphi
    dbd = ed + ad * cphi + bd * sphi
    ddb_dphi = -a * sphi + b * cphi
    return 1.0 - s_def * db, -s_def * dbd, -s_def * ddb_dphi


@numba.njit(cache=True, inline="always")
def sheave_elasticity(q, qd, f, par, ip, potential, p_diss):
    """The sheaves' modal springs and dampers on the six deformation coordinates: force
    -K c - C c' (linear elasticity, viscous modal damping), energy 1/2 K c^2 into the potential,
    C c'^2 into the dissipation. A coordinate whose stiffness is 0 is held: its force
    (the wedge's share included) is zeroed."""
    for j in range(2):
        i0 = ip + (D_OPEN_P if j == 0 else D_OPEN_S)
        k_open = par[P_K_OPEN_P + j]
        k_tilt = par[P_K_TILT_P + j]
        c_open = par[P_C_OPEN_P + j]
        c_tilt = par[P_C_TILT_P + j]
        for m in range(3):
            i = i0 + m
            k = k_open if m == 0 else k_tilt
            c = c_open if m == 0 else c_tilt
            if k <= 0.0:
                f[i] = 0.0
                continue
            x, v = q[i], qd[i]
            f[i] += -k * x - c * v
            potential += 0.5 * k * x * x
            p_diss += c * v * v
    return potential, p_diss


assert P_K_OPEN_S == P_K_OPEN_P + 1 and P_K_TILT_S == P_K_TILT_P + 1
assert P_C_OPEN_S == P_C_OPEN_P + 1 and P_C_TILT_S == P_C_TILT_P + 1
