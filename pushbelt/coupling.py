"""Clamping from the hydraulic circuit (hydraulics.enabled = true), coupled to the belt run.

The front door builds this provider (multibody.clamping.ClampingProvider) and hands it to the
multibody run, so neither engine knows the other. The circuit (hydraulics.ClampingCircuit) is
advanced every ``interval`` seconds of belt time (tens of belt steps) with the sheave travel,
sheave speeds and pulley speeds of the belt, and returns both clamping forces (paper eq. 27-28),
which the kernel applies until the next call. The ratio controller's demanded primary force
drives the spool valve (supply edge when the primary needs more force, drain edge when less), as
a CVT's ratio valve does. The run starts from the circuit's steady hold: the line and secondary
at the relief-limited pressure with the spool in neutral, the primary at the pressure of the
no-load thrust ratio. Under operating.primary_control = "hydraulic" (issue 14) the controller's
demand drives the spool only until the release (the load ramp's end plus the equilibrium
interval); from then on the case's schedule does, as on the rig: its spool position (A / B /
neutral, reached at the valve's switching rate from where the spool is) and its pump speed at
each belt time (the schedule's pulley speeds and sheave travel are the belt's own here).
"""
from __future__ import annotations

import numpy as np


class HydraulicClamping:
    """Provider of clamping forces from the circuit; see the module docstring."""

    def __init__(self, params, omega_primary: float, omega_secondary: float,
                 wraps: tuple[float, float], interval: float = 2e-5,
                 spool_pressure_span: float = 2e5, settle_time: float = 0.5,
                 schedule=None, release_time: float = 0.0):
        """params: hydraulics.CircuitParams (SI); speeds [rad/s]; wraps [rad] of the primary
        and secondary at the operating ratio; spool_pressure_span [Pa] of primary force error
        (over the piston area) that opens the spool fully; settle_time [s] of the steady hold;
        schedule (a hydraulics.Scenario, or None) drives spool and pump from release_time [s]
        on ("hydraulic" control)."""
        from hydraulics.forces import clamping_pair
        from hydraulics.params import RPM
        from hydraulics.scenario import constant_scenario
        from hydraulics.simulate import simulate_scenario
        from hydraulics.stepper import ClampingCircuit

        self.params = P = params
        self.interval = float(interval)
        hold = constant_scenario("neutral", pump_speed_rpm=P.pump_speed_nominal / RPM,
                                 primary_speed_rpm=omega_primary / RPM,
                                 secondary_speed_rpm=omega_secondary / RPM)
        p_s, p_line, _, _ = simulate_scenario(P, hold, t_end=settle_time).final_pressures
        f_s = clamping_pair(P, 0.0, p_s, omega_primary, omega_secondary, 0.0, 0.0)[1]
        cp = P.cylinder_primary
        f_p = f_s * wraps[0] / wraps[1]  # no-load thrust ratio (ERRATA)
        p_p = cp.pressure_for_force(f_p, omega_primary, 0.0, P.oil_density)  # eq. 27 for p
        self.circuit = ClampingCircuit(P, scenario=hold, pressures=(p_s, p_line, p_p, p_p))
        self.initial_forces = clamping_pair(P, p_p, p_s, omega_primary, omega_secondary, 0.0, 0.0)
        self._applied_primary = self.initial_forces[0]
        # spool opening per newton of primary force error: fully open at spool_pressure_span
        self.spool_gain = 1.0 / (cp.area * spool_pressure_span)
        self.t_last = 0.0
        self.log: list[tuple] = []
        self.schedule, self.release_time = schedule, float(release_time)

    def advance(self, t, sheave_positions, sheave_velocities, pulley_speeds,
                demanded_primary_force):
        """Set the spool from the primary force error (from the release on: spool and pump
        from the schedule), advance the circuit to t; the forces."""
        if self.schedule is not None and t >= self.release_time:
            self.circuit.set_spool(float(self.schedule.spool_opening(t)))
            self.circuit.set_pump_speed(float(self.schedule.pump_speed_at(t)))
        else:
            error = demanded_primary_force - self._applied_primary
            self.circuit.set_spool(float(np.clip(self.spool_gain * error, -1.0, 1.0)))
        dt = t - self.t_last
        if dt > 0.0:
            f_p, f_s = self.circuit.advance(dt, sheave_positions, sheave_velocities,
                                            pulley_speeds)
            self.t_last = t
        else:
            f_p, f_s = self.initial_forces
        self._applied_primary = f_p
        p = self.circuit.p
        self.log.append((t, p[0], p[1], p[2], p[3], self.circuit.spool, f_p, f_s))
        return f_p, f_s

    def checkpoint_state(self) -> dict:
        """What a resumed run needs (multibody.checkpoint): the circuit's state, the time of
        the last coupling step, the primary force last applied and the log so far."""
        return {"t_last": self.t_last, "applied_primary": self._applied_primary,
                "circuit": self.circuit.checkpoint_state(),
                "log": np.array(self.log, dtype=float).reshape(-1, 8)}

    def restore_state(self, state: dict) -> None:
        """Inverse of :meth:`checkpoint_state`."""
        self.t_last = float(state["t_last"])
        self._applied_primary = float(state["applied_primary"])
        self.circuit.restore_state(state["circuit"])
        self.log = [tuple(float(v) for v in row) for row in state["log"]]

    def series(self) -> dict[str, np.ndarray]:
        """Pressures [Pa], spool opening and clamping forces [N] at every coupling step."""
        names = ("time", "p_secondary", "p_supply", "p_port", "p_primary", "spool",
                 "clamp_primary", "clamp_secondary")
        data = np.array(self.log, dtype=float).reshape(-1, len(names))
        return {name: data[:, i] for i, name in enumerate(names)}
