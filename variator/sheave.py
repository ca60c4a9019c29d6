"""Elastic sheaves in closed form: the tilt a clamping force gives, the modal constants of the
multibody model's deformation coordinates, and the running radius of the belt around a wrap.

Sattler (1999) writes the groove half-angle around a deformed pulley as
beta(theta) = beta_0 + (Delta / 2) sin(theta - theta_c + pi / 2). A tilt compliance c [rad/(N m)]
is here the half-angle amplitude Delta / 2 per unit moment of one sheave's axial load about the
pulley's tilt axis; a uniform axial load F spread over the wrap psi at radius R has the moment
M = F R sin(psi / 2) / (psi / 2) (the resultant of a uniform arc load sits at R sin(psi/2) /
(psi/2) from the centre), so Delta = 2 c M (:func:`tilt_delta`). An opening compliance is the
uniform half-angle change per unit F R.

The multibody model (multibody.kernel.sheave) opens the gap at radius r by
2 r delta_beta / cos^2(alpha) (both sheaves, mirror-symmetric): the wedge pushes its coordinate
with (2 / cos^2 alpha) x the moment of one sheave's axial load, so a modal stiffness
K = 2 / (c cos^2 alpha) gives delta_beta = c M in static equilibrium (:func:`modal_stiffness`).
No exudyn, no display.
"""
from __future__ import annotations

import math

import numpy as np


def load_moment(axial_force, radius, wrap):
    """Moment M = F R sin(psi/2) / (psi/2) [N m] of a uniform axial load F [N] spread over the
    wrap psi [rad] at radius R [m], about the tilt axis through the centre (perpendicular to
    the wrap's bisector)."""
    half = 0.5 * np.asarray(wrap, dtype=float)
    return axial_force * radius * np.sin(half) / half


def tilt_delta(tilt_compliance, axial_force, radius, wrap):
    """Sattler's Delta [rad] (peak-to-peak half-angle variation around the pulley): twice the
    tilt c M that a uniform axial load F [N] over the wrap psi [rad] at radius R [m] gives with
    the tilt compliance c [rad/(N m)]."""
    return 2.0 * tilt_compliance * load_moment(axial_force, radius, wrap)


def compliance_for_delta(delta, axial_force, radius, wrap):
    """The tilt compliance [rad/(N m)] that gives Sattler's Delta at that load (the inverse of
    :func:`tilt_delta`)."""
    return 0.5 * delta / load_moment(axial_force, radius, wrap)


def modal_stiffness(compliance, half_wedge_angle) -> float:
    """Stiffness K = 2 / (c cos^2 alpha) [N m/rad] of a deformation coordinate (half-angle
    change) of compliance c [rad/(N m)]; 0 (the coordinate held at 0) for c = 0."""
    if compliance <= 0.0:
        return 0.0
    return 2.0 / (compliance * math.cos(half_wedge_angle) ** 2)


def modal_inertia(sheave_mass, rim_radius, half_wedge_angle) -> float:
    """Inertia [kg m^2] of a half-angle coordinate: both sheaves of a pulley (each a thin disc of
    mass m and radius r, diametral inertia m r^2 / 4) tilting by delta_beta / cos^2 alpha each,
    T = 2 x 1/2 (m r^2 / 4) (delta_beta' / cos^2 alpha)^2."""
    return 2.0 * sheave_mass * rim_radius ** 2 / 4.0 / math.cos(half_wedge_angle) ** 4


def modal_damping(stiffness, inertia, ratio) -> float:
    """Viscous damping 2 zeta sqrt(K J) [N m s/rad] of a mode at the damping ratio zeta."""
    return 2.0 * ratio * math.sqrt(max(stiffness, 0.0) * inertia)


# --- the running radius around a wrap ---------------------------------------------------------
def wrap_span(pulley: int, r_primary, r_secondary, center_distance):
    """(entry, exit) polar angles [rad] of the open belt's tangent points on a pulley
    (0 primary at x = 0, 1 secondary at x = C; the belt runs counter-clockwise): primary
    pi/2 + phi .. 3 pi/2 - phi, secondary -(pi/2 + phi) .. pi/2 + phi, phi = asin((R_s - R_p)/C)
    (variator.geometry, eq. 1)."""
    phi = math.asin(max(-1.0, min(1.0, (r_secondary - r_primary) / center_distance)))
    if pulley == 0:
        return 0.5 * math.pi + phi, 1.5 * math.pi - phi
    return -(0.5 * math.pi + phi), 0.5 * math.pi + phi


def wrap_positions(positions, pulley: int, r_running, center_distance, margin):
    """Wrap angle [rad] (from the entry tangent point, along the running direction) and running
    radius [m] (distance of the pitch point from the pulley centre) of every point of
    ``positions`` (..., 2), and a mask of those inside the wrap more than ``margin`` [rad] from
    both tangent points."""
    p = np.asarray(positions, dtype=float)
    cx = 0.0 if pulley == 0 else center_distance
    dx, dy = p[..., 0] - cx, p[..., 1]
    radius = np.hypot(dx, dy)
    entry, exit_ = wrap_span(pulley, r_running[0], r_running[1], center_distance)
    angle = np.mod(np.arctan2(dy, dx) - entry, 2.0 * math.pi)
    inside = (angle > margin) & (angle < (exit_ - entry) - margin)
    return angle, radius, inside


def radius_excursion(positions, pulley: int, r_running, center_distance, margin, loaded=None,
                     radius=None):
    """Max minus min of the running radius [m] of the segments inside the wrap (away from the
    tangent points by ``margin``, and where ``loaded`` (same shape, bool) says so, e.g. in
    wedge contact), for each sample of ``positions`` (T, N, 2); NaN for a sample with fewer
    than 2 such segments. The running radius is the points' distance from the pulley centre,
    or ``radius`` (same shape) when given."""
    _, dist, inside = wrap_positions(positions, pulley, r_running, center_distance, margin)
    radius = dist if radius is None else np.asarray(radius, dtype=float)
    if loaded is not None:
        inside = inside & np.asarray(loaded, dtype=bool)
    big = np.where(inside, radius, -np.inf).max(axis=-1)
    small = np.where(inside, radius, np.inf).min(axis=-1)
    out = big - small
    return np.where(inside.sum(axis=-1) >= 2, out, np.nan)
