"""Velocity Verlet's two half-kicks as the runner does them around Exudyn's own step
(multibody.kernel.verlet, multibody.simulate._BeltRun.pre_step), on a linear oscillator with a
damper: the drift is Exudyn's (v_{n+1/2} = v_n + h/2 a_n, q_{n+1} = q_n + h v_{n+1/2}, then its
second half-kick with the accelerations it holds); the pre-step undoes that half-kick and redoes
it with the forces at the new positions. The result must be the textbook scheme: second order
in the step, and for the undamped oscillator a bounded energy error (symplectic)."""
import math

import numpy as np

from multibody.kernel.verlet import complete_kick, half_step_velocity


def _run(h, t_end, k=(4.0e4, 9.0e4), c=(0.0, 0.0), m=(0.5, 2.0)):
    """Two uncoupled oscillators x'' = -(k x + c x') / m from x = 1, v = 0, integrated the way
    the runner and Exudyn share the work. Returns x, v at t_end and the largest relative
    energy error."""
    k, c, m = map(np.asarray, (k, c, m))
    inverse_mass = 1.0 / m
    x, v = np.ones(2), np.zeros(2)
    accel, v_half = np.zeros(2), np.zeros(2)
    exudyn_accel = np.zeros(2)  # the accelerations Exudyn holds (its ODE2 coordinates_tt)
    e0 = 0.5 * float(np.sum(k * x * x))
    worst = 0.0
    n = int(round(t_end / h))
    for step in range(n + 1):
        first = step == 0
        # the pre-step at a boundary: rebuild v_{n+1/2}, forces at q, complete the kick
        half_step_velocity(v, accel, h, first, v_half)
        f = -k * x - c * v_half
        complete_kick(f, inverse_mass, accel, v_half, h, first, v, exudyn_accel)
        energy = 0.5 * float(np.sum(m * v * v + k * x * x))
        worst = max(worst, abs(energy - e0) / e0)
        if step == n:
            break
        # Exudyn's step: half-kick, drift, half-kick with the accelerations it holds
        v += 0.5 * h * exudyn_accel
        x += h * v
        v += 0.5 * h * exudyn_accel
    return x, v, worst


def _exact(t, k=(4.0e4, 9.0e4), m=(0.5, 2.0)):
    w = np.sqrt(np.asarray(k) / np.asarray(m))
    return np.cos(w * t), -w * np.sin(w * t)


def test_the_shared_scheme_is_second_order():
    t_end = 0.05
    errors = []
    for h in (2e-5, 1e-5, 5e-6):
        x, v, _ = _run(h, t_end)
        xe, ve = _exact(t_end)
        errors.append(float(np.max(np.abs(x - xe))))
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    assert all(1.9 < p < 2.1 for p in orders), (errors, orders)


def test_the_undamped_energy_error_stays_bounded_and_shrinks_as_h_squared():
    # over 45 periods of the faster oscillator: a symplectic scheme's error does not grow
    _, _, worst_h = _run(2e-5, 1.0)
    _, _, worst_h2 = _run(1e-5, 1.0)
    assert worst_h < 1e-4  # about (h omega)^2 / 8
    assert 3.5 < worst_h / worst_h2 < 4.5, (worst_h, worst_h2)


def test_a_damper_removes_energy_at_its_rate():
    """With damping the energy decays as exp(-c t / m) on average (light damping)."""
    c = (2.0, 8.0)
    t_end = 0.2
    x, v, _ = _run(1e-5, t_end, c=c)
    k, m = np.array([4.0e4, 9.0e4]), np.array([0.5, 2.0])
    energy = 0.5 * (m * v * v + k * x * x)
    expected = 0.5 * k * np.exp(-np.asarray(c) / m * t_end)
    np.testing.assert_allclose(energy, expected, rtol=0.05)
