"""Creep-mode ratio shifting: the CMM law (Carbone, Mangialardi, Mantriota).

Carbone, Mangialardi, Mantriota, "The influence of pulley deformations on the shifting mechanism
of metal belt CVT", J. Mech. Des. 127 (2005), and Carbone, Mangialardi, Bonsen, Tursi,
Veenhuizen, "CVT dynamics: theory and experiments", Mech. Mach. Theory 42 (2007) (TU/e rig: belt
703 mm, C = 168 mm, beta_0 = 11 deg, mu = 0.09): in the creep mode the belt shifts only because
the sheaves deform, at the rate

    ds/dt = omega_p D (1 + cos^2 beta_0) / sin(2 beta_0) g(s) [ln(F_p/F_s) - ln(F_p/F_s)_eq]

with s = R_p / R_s = 1 / i (the papers' ratio; i = R_s / R_p everywhere else here), omega_p the
primary speed [rad/s], beta_0 the groove half angle (alpha here), D [rad] the amplitude of the
sheave's groove-angle variation (Sattler's Delta), measured on the rig as
D = [1 + 0.02 (F_s / kN - 20)] 1e-3 rad, and (F_p/F_s)_eq the thrust ratio that holds the ratio.
The rate is proportional to the primary speed and linear in the log of the thrust ratio's
departure from equilibrium; more primary force (a positive imbalance) makes the belt climb the
primary: s rises, i falls. With rigid sheaves (D = 0) there is no creep mode.

g(s) is not in our sources. Our reading: the law gives the belt's radial creep on the primary
as a fraction of its radius per radian of rotation, (dR_p/dt) / R_p = omega_p D (1 + cos^2
beta_0) / sin(2 beta_0) [ln ...], and g(s) carries it into s at fixed belt length L and centre
distance C: g(s) = R_p ds/dR_p. With L = 2 C cos(phi) + R_p (pi - 2 phi) + R_s (pi + 2 phi)
(paper eq. 1), dL = 0 gives dR_s/dR_p = -beta_p / beta_s (the wraps; the strand terms cancel),
so g(s) = s (1 + s beta_p / beta_s): g = 2 at s = 1 (:func:`geometric_gain`, checked against
finite differences of variator.geometry in the tests). d i/dt = -i^2 ds/dt
(:func:`ratio_rate`). The D of the model's own sheaves is variator.sheave.tilt_delta (elastic
sheaves, issue 14) or the summary's sheave_delta_primary; :func:`cmm_delta` is the rig's.
"""
from __future__ import annotations

import math

import numpy as np

from variator.geometry import geometry


def cmm_delta(clamp_secondary):
    """The rig's measured deformation amplitude D [rad] at secondary clamping force F_s [N]:
    D = [1 + 0.02 (F_s / kN - 20)] 1e-3 (Carbone et al. 2007)."""
    return (1.0 + 0.02 * (np.asarray(clamp_secondary, dtype=float) / 1e3 - 20.0)) * 1e-3


def angle_factor(half_wedge_angle: float) -> float:
    """(1 + cos^2 beta_0) / sin(2 beta_0) of the CMM law (beta_0 [rad])."""
    b = float(half_wedge_angle)
    return (1.0 + math.cos(b) ** 2) / math.sin(2.0 * b)


def geometric_gain(s, center_distance: float, belt_length: float):
    """g(s) = R_p ds/dR_p at fixed belt length and centre distance (our reading, module
    docstring): s (1 + s beta_p / beta_s) with the wraps of variator.geometry at i = 1 / s."""
    s = np.asarray(s, dtype=float)
    g = geometry(1.0 / s, center_distance, belt_length)
    out = (s * (1.0 + s * g.wrap_primary.reshape(s.shape) / g.wrap_secondary.reshape(s.shape)))
    return out if out.ndim else float(out)


def log_imbalance(thrust_ratio, thrust_ratio_equilibrium):
    """ln(F_p / F_s) - ln(F_p / F_s)_eq, the driving term of the law."""
    return np.log(np.asarray(thrust_ratio, dtype=float)) - np.log(
        np.asarray(thrust_ratio_equilibrium, dtype=float))


def shift_rate_s(omega_primary, delta, half_wedge_angle, s, imbalance, center_distance,
                 belt_length):
    """ds/dt [1/s] of the CMM law (s = R_p / R_s): omega_p [rad/s], D [rad], beta_0 [rad],
    the log imbalance (:func:`log_imbalance`); vectorised over the arrays."""
    return (np.asarray(omega_primary, dtype=float) * np.asarray(delta, dtype=float)
            * angle_factor(half_wedge_angle)
            * geometric_gain(s, center_distance, belt_length) * np.asarray(imbalance, dtype=float))


def ratio_rate(omega_primary, delta, half_wedge_angle, ratio, imbalance, center_distance,
               belt_length):
    """d i / d t [1/s] of the CMM law at the ratio i = R_s / R_p: -i^2 ds/dt with s = 1 / i
    (a positive imbalance, more primary force, gives a falling i)."""
    i = np.asarray(ratio, dtype=float)
    out = -i * i * shift_rate_s(omega_primary, delta, half_wedge_angle, 1.0 / i, imbalance,
                                center_distance, belt_length)
    return out if np.ndim(out) else float(out)
