"""The two half-kicks of Velocity Verlet with the forces set once per step (multibody.simulate's
pre-step), compiled so that a step makes two calls instead of five numpy passes over every
coordinate (about 4 us per step at the default's 660 coordinates).

Velocity Verlet (Hairer, Lubich, Wanner, Geometric Numerical Integration, eq. I.1.17):
v_{n+1/2} = v_n + h/2 a_n, q_{n+1} = q_n + h v_{n+1/2}, a_{n+1} = M^-1 f(q_{n+1}),
v_{n+1} = v_{n+1/2} + h/2 a_{n+1}. Exudyn completes the step's second half-kick with the forces
it holds (the previous step's); the pre-step undoes that half-kick, evaluates the forces at the
new positions and redoes it with them.
"""
from __future__ import annotations

import numba


@numba.njit(cache=True)
def half_step_velocity(v, accel, h, first, v_half):
    """v_half = v - h/2 accel: the half-step velocity v_{n+1/2} from the velocity Exudyn
    completed with the accelerations ``accel`` it was last given (v itself before the first
    step, when nothing was completed)."""
    half = 0.5 * h
    for i in range(v.shape[0]):
        v_half[i] = v[i] if first else v[i] - half * accel[i]


@numba.njit(cache=True)
def complete_kick(f, inverse_mass, accel, v_half, h, first, v_out, accel_out):
    """accel = f M^-1 (M diagonal) at the new positions, v_out = v_half + h/2 accel (the
    completed half-kick, not before the first step) and accel_out = accel (Exudyn's
    accelerations for its next step)."""
    half = 0.5 * h
    for i in range(f.shape[0]):
        a = f[i] * inverse_mass[i]
        accel[i] = a
        accel_out[i] = a
        if not first:
            v_out[i] = v_half[i] + half * a
