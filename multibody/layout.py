"""Initial state of the belt: segments and band nodes placed on the analytic path, near equilibrium.

The belt plane has the primary centre at the origin and the secondary at (C, 0); the belt runs
counter-clockwise (both pulleys turn with omega > 0), so the lower strand leaves the driver
(pushing strand) and the upper strand returns to it. A segment is a rigid slab of length l
tangent at its pitch point P to the running circle; in an arc, packed segments touch at their
rocking edges at the angular spacing 2 atan(l / 2R), so the chain wraps like a smooth belt on
the effective radius R_eff = l / (2 atan(l / 2R)). The running radii are solved so that the
chain closes with the whole clearance placed as equal gaps in the upper (slack) strand and the
effective radii give the case's ratio and belt length (variator geometry). Band nodes sit on the
band-pack path (offset outward by the band height) at equal chords, pre-strained to the
no-load tension T0 of the clamping force.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from variator.geometry import strand_angle


@dataclass(frozen=True)
class LoopPath:
    """Two circles (primary at the origin, secondary at (C, 0)) and their outer tangents,
    parametrised by arc length s from the start of the lower strand."""

    r_primary: float
    r_secondary: float
    center_distance: float

    @property
    def phi(self) -> float:
        """Strand inclination (variator.geometry.strand_angle, eq. 4-5)."""
        return strand_angle(self.r_primary, self.r_secondary, self.center_distance)

    @property
    def strand(self) -> float:
        return self.center_distance * math.cos(self.phi)

    @property
    def wraps(self) -> tuple[float, float]:
        return math.pi - 2.0 * self.phi, math.pi + 2.0 * self.phi

    @property
    def bounds(self) -> np.ndarray:
        """Arc-length ends of: lower strand, secondary arc, upper strand, primary arc."""
        bp, bs = self.wraps
        return np.cumsum([0.0, self.strand, self.r_secondary * bs, self.strand,
                          self.r_primary * bp])

    @property
    def length(self) -> float:
        return float(self.bounds[-1])

    def region(self, s) -> np.ndarray:
        """0 lower strand, 1 secondary arc, 2 upper strand, 3 primary arc."""
        s = np.mod(np.asarray(s, dtype=float), self.length)
        return np.clip(np.searchsorted(self.bounds, s, side="right") - 1, 0, 3)

    def point(self, s):
        """Position (..., 2) and unit tangent (..., 2) at arc length s."""
        s = np.mod(np.asarray(s, dtype=float), self.length)
        b, phi, C = self.bounds, self.phi, self.center_distance
        reg = self.region(s)
        pos = np.zeros(s.shape + (2,))
        tan = np.zeros(s.shape + (2,))
        n_low = np.array([-math.sin(phi), -math.cos(phi)])
        n_up = np.array([-math.sin(phi), math.cos(phi)])
        # lower strand: from the primary's lower tangent point towards the secondary
        m = reg == 0
        t_low = np.array([math.cos(phi), -math.sin(phi)])
        pos[m] = self.r_primary * n_low + (s[m] - b[0])[:, None] * t_low
        tan[m] = t_low
        # secondary arc, counter-clockwise from angle -(pi/2 + phi)
        m = reg == 1
        ang = -(0.5 * math.pi + phi) + (s[m] - b[1]) / self.r_secondary
        pos[m] = np.stack([C + self.r_secondary * np.cos(ang), self.r_secondary * np.sin(ang)], -1)
        tan[m] = np.stack([-np.sin(ang), np.cos(ang)], -1)
        # upper strand: from the secondary's upper tangent point back to the primary
        m = reg == 2
        t_up = np.array([-math.cos(phi), -math.sin(phi)])
        pos[m] = np.array([C, 0.0]) + self.r_secondary * n_up + (s[m] - b[2])[:, None] * t_up
        tan[m] = t_up
        # primary arc, counter-clockwise from angle pi/2 + phi
        m = reg == 3
        ang = 0.5 * math.pi + phi + (s[m] - b[3]) / self.r_primary
        pos[m] = np.stack([self.r_primary * np.cos(ang), self.r_primary * np.sin(ang)], -1)
        tan[m] = np.stack([-np.sin(ang), np.cos(ang)], -1)
        return pos, tan


def effective_radius(length: float, radius):
    """Chordal effective radius of packed segments, R_eff = l / (2 atan(l / 2R))."""
    return length / (2.0 * np.arctan(length / (2.0 * np.asarray(radius))))


def running_radius(length: float, r_effective):
    """Inverse of :func:`effective_radius`: R = l / (2 tan(l / 2 R_eff))."""
    return length / (2.0 * np.tan(length / (2.0 * np.asarray(r_effective))))


def _face_penetration(p1, t1, p2, t2, half, face_height):
    """Largest penetration of segment 1's front face points into segment 2's back face."""
    u1 = np.array([t1[1], -t1[0]])
    worst = -np.inf
    for a, b in ((half, 0.0), (half, face_height)):
        x = p1 + a * t1 + b * u1
        worst = max(worst, float(np.dot(x - p2, t2) + half))
    return worst


def place_segments(path: LoopPath, n: int, length: float, gaps: np.ndarray, face_height: float):
    """Walk the path placing n segments tangent to it, neighbours touching plus gaps[k].

    Returns arc-length positions s (n,) and the closing penetration of the last segment into
    the first (zero when the chain closes exactly)."""
    half = 0.5 * length
    s = np.empty(n)
    s[0] = half
    radius = {1: path.r_secondary, 3: path.r_primary}
    for k in range(n - 1):
        reg = int(path.region(s[k]))
        step = (2.0 * radius[reg] * math.atan(half / radius[reg]) if reg in radius
                else length + gaps[k])
        if reg in radius and gaps[k] > 0.0:
            step += gaps[k]
        guess = s[k] + step
        if int(path.region(guess)) == reg and (reg not in radius or gaps[k] == 0.0):
            s[k + 1] = guess
            continue
        p1, t1 = path.point(s[k])

        def residual(sn, p1=p1, t1=t1, g=gaps[k]):
            p2, t2 = path.point(sn)
            return _face_penetration(p1, t1, p2, t2, half, face_height) + g

        s[k + 1] = brentq(residual, s[k] + 0.3 * length, s[k] + 2.0 * length + gaps[k],
                          xtol=1e-13)
    p1, t1 = path.point(s[-1])
    p2, t2 = path.point(s[0] + path.length)
    return s, _face_penetration(p1, t1, p2, t2, half, face_height) + gaps[-1]


def equal_chords(path: LoopPath, n: int, start: float = 0.0):
    """n points on a closed path with equal chords (closing exactly); returns (s, chord)."""
    radius = {1: path.r_secondary, 3: path.r_primary}

    def walk(chord):
        s = np.empty(n + 1)
        s[0] = start
        for k in range(n):
            reg = int(path.region(s[k]))
            step = 2.0 * radius[reg] * math.asin(0.5 * chord / radius[reg]) if reg in radius \
                else chord
            guess = s[k] + step
            if int(path.region(guess)) == reg:
                s[k + 1] = guess
                continue
            p1, _ = path.point(s[k])
            s[k + 1] = brentq(lambda sn: np.linalg.norm(path.point(sn)[0] - p1) - chord,
                              s[k] + 0.5 * chord, s[k] + 1.5 * chord, xtol=1e-13)
        return s

    chord = brentq(lambda c: walk(c)[-1] - (start + path.length), 0.9 * path.length / n,
                   path.length / n, xtol=1e-14)
    return walk(chord)[:-1], chord


@dataclass(frozen=True)
class BeltLayout:
    """Initial positions and velocities of segments and band nodes, and the running geometry."""

    segment_pose: np.ndarray      # (N, 3): x, y, theta of each pitch point
    segment_velocity: np.ndarray  # (N, 3)
    band_position: np.ndarray     # (Nb, 2)
    band_velocity: np.ndarray     # (Nb, 2)
    band_rest_length: float       # unstrained link length [m]
    r_running: tuple[float, float]    # pitch-point radius of packed segments (primary, secondary)
    r_effective: tuple[float, float]  # chordal effective radii (ratio = their quotient)
    wraps: tuple[float, float]        # wrap angles of the running path [rad]
    omega: tuple[float, float]        # no-slip pulley speeds [rad/s]
    belt_speed: float                 # chain speed omega_p R_eff,p [m/s]
    band_speed: float
    tension0: float                   # band-pack tension at the start [N]
    gap: float                        # gap placed at each upper-strand junction [m]


def initial_tension(clamp_secondary, wrap_secondary, alpha, mass_per_length, speed):
    """No-load band tension from the secondary clamping force (ERRATA, radial balance with the
    centrifugal term of bands and elements): T0 = 2 F tan(alpha) / beta + m_total v^2."""
    return 2.0 * clamp_secondary * math.tan(alpha) / wrap_secondary + mass_per_length * speed ** 2


def closing_path(params, center_distance, r_primary, ratio, total_clearance):
    """The loop path on which this belt's segments close at a ratio (ratio = R_eff,s / R_eff,p
    = omega_p / omega_s at no slip), with the primary's effective radius and the junction gaps:
    r_primary is the analytic running radius at that ratio (eq. 1-5), the start of the search
    for the effective radius that closes the chain. Returns (path, reff_p, gaps)."""
    n, length = params.n_segments, params.segment_length
    reff0 = float(r_primary)

    def path_for(reff_p):
        rp = float(running_radius(length, reff_p))
        rs = float(running_radius(length, ratio * reff_p))
        return LoopPath(rp, rs, center_distance)

    def gaps_for(path):
        # equal gaps at the junctions whose midpoint lies in the upper strand
        s, _ = place_segments(path, n, length, np.zeros(n), params.face_height)
        junction = path.region(s + 0.5 * length) == 2
        gaps = np.zeros(n)
        if total_clearance > 0.0 and junction.any():
            gaps[junction] = total_clearance / junction.sum()
        return gaps

    gaps = gaps_for(path_for(reff0))
    for _ in range(2):
        reff_p = brentq(lambda r: place_segments(path_for(r), n, length, gaps,
                                                 params.face_height)[1],
                        0.97 * reff0, 1.03 * reff0, xtol=1e-13)
        new_gaps = gaps_for(path_for(reff_p))
        if np.array_equal(new_gaps > 0, gaps > 0):
            break
        gaps = new_gaps
    return path_for(reff_p), reff_p, gaps


def build_layout(params, center_distance, r_primary, ratio, omega_primary, clamp_secondary,
                 total_clearance) -> BeltLayout:
    """Place the belt at a ratio on its :func:`closing_path` (r_primary: the analytic running
    radius there, eq. 1-5)."""
    n, length = params.n_segments, params.segment_length
    path, reff_p, gaps = closing_path(params, center_distance, r_primary, ratio, total_clearance)
    s, _ = place_segments(path, n, length, gaps, params.face_height)
    pos, tan = path.point(s)
    theta = np.unwrap(np.arctan2(tan[:, 1], tan[:, 0]))

    reff = (reff_p, ratio * reff_p)
    omega = (omega_primary, omega_primary / ratio)
    speed = omega_primary * reff_p
    centres = np.array([[0.0, 0.0], [center_distance, 0.0]])
    region = path.region(s)
    vel = np.zeros((n, 3))
    for j, reg in ((0, 3), (1, 1)):
        m = region == reg
        d = pos[m] - centres[j]
        vel[m, 0], vel[m, 1], vel[m, 2] = -omega[j] * d[:, 1], omega[j] * d[:, 0], omega[j]
    m = (region == 0) | (region == 2)
    vel[m, :2] = speed * tan[m]

    # band pack: offset path, equal chords, pre-strained to T0
    h = params.band_height
    band_path = LoopPath(path.r_primary + h, path.r_secondary + h, center_distance)
    sb, chord = equal_chords(band_path, params.n_band_nodes, start=s[0] - 0.5 * length)
    bpos, btan = band_path.point(sb)
    wraps = path.wraps
    # the elements' and the band's mass per length (a flowing band's rides on the segments)
    m_total = (params.band_mass_per_length
               + (params.segment_mass - params.band_lumped_mass) / params.pitch)
    t0 = initial_tension(clamp_secondary, wraps[1], params.half_wedge_angle, m_total, speed)
    rest = chord / (1.0 + t0 / params.band_axial_stiffness)
    band_speed = speed + h * (omega[0] * wraps[0] + omega[1] * wraps[1]) / (wraps[0] + wraps[1])
    # in the arcs each node presses its saddle with (T0 - m' v_b^2) times its angular spacing:
    # start it pressed in by that load over the saddle stiffness (sub-micrometre)
    band_region = band_path.region(sb)
    for reg, r_b, centre in ((3, band_path.r_primary, (0.0, 0.0)),
                             (1, band_path.r_secondary, (center_distance, 0.0))):
        m = band_region == reg
        load = (t0 - params.band_mass_per_length * band_speed ** 2) * chord / r_b
        d = bpos[m] - np.array(centre)
        bpos[m] -= (load / params.saddle_stiffness) * d / np.linalg.norm(d, axis=1)[:, None]
    return BeltLayout(
        segment_pose=np.column_stack([pos, theta]), segment_velocity=vel, band_position=bpos,
        band_velocity=band_speed * btan, band_rest_length=rest,
        r_running=(path.r_primary, path.r_secondary), r_effective=reff, wraps=wraps, omega=omega,
        belt_speed=speed, band_speed=band_speed, tension0=t0,
        gap=float(gaps.max()) if gaps.size else 0.0)
