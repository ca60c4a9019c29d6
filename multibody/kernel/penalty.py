"""Building blocks every contact law shares: the compression-only penalty law, the smooth step
that switches supports on and off continuously, and rigid-body point velocity (DESIGN.md,
multibody: every contact range and every switch continuous)."""
from __future__ import annotations

import numba


RAMP_PEN = 1e-6  # m: contact damping fades in over the first micrometre of penetration

@numba.njit(cache=True, inline="always")
def smoothstep(x):
    """C1 step 3x^2 - 2x^3 from 0 (x <= 0) to 1 (x >= 1), and its slope."""
    if x <= 0.0:
        return 0.0, 0.0
    if x >= 1.0:
        return 1.0, 0.0
    return x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x)


@numba.njit(cache=True, inline="always")
def penalty(k, c, pen, pen_d, ramp_pen):
    """Compression-only contact: elastic k pen plus damping c pen_d faded in over the first
    ramp_pen of penetration (continuous at contact), never pulling. Returns the force, its
    elastic part, the stored energy 0.5 k pen^2 and the dissipated power (f - f_el) pen_d."""
    ramp = pen / ramp_pen if pen < ramp_pen else 1.0
    f_el = k * pen
    f = f_el + c * ramp * pen_d
    if f < 0.0:
        f = 0.0
    return f, f_el, 0.5 * k * pen * pen, (f - f_el) * pen_d


@numba.njit(cache=True, inline="always")
def point_velocity(vx, vy, w, dx, dy):
    """Velocity of a material point at offset (dx, dy) from a body point moving (vx, vy), w."""
    return vx - w * dy, vy + w * dx

