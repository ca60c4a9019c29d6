"""The release of "force" and "hydraulic" control (issue 14): the equilibrium the shift starts from.

Under operating.primary_control = "force" (or "hydraulic") the ratio controller holds the ratio
until the load ramp has ended and over an equilibrium interval tau after it; at the release time
t_r the primary takes a constant force (the kernel's switch, multibody.kernel.drive.released) or
the circuit's schedule (pushbelt.coupling). The equilibrium is the state the belt is held in just
before t_r: the mean primary and secondary clamping forces over [t_r - tau, t_r), taken from the
kernel's exact time integrals (A_INT_CLAMP_P, A_INT_CLAMP_S: the rectangle rule at the call
times, so the mean does not depend on the sampling). With operating.clamp_primary = "auto" the
force after the release is F_p = F_eq (1 + step): a step relative to a steady state the user
need not know in advance, whose log imbalance ln(F_p / F_s) - ln(F_p / F_s)_eq is ln(1 + step)
(F_s constant). :class:`ReleaseWatch` does this from the runner, before each kernel call; its
state lives in the run's state dict, so a checkpoint carries it.
"""
from __future__ import annotations

import math

from multibody import kernel as K

AUTO = "auto"


def equilibrium_forces(int_p0: float, int_s0: float, t0: float, int_p1: float, int_s1: float,
                       t1: float) -> tuple[float, float]:
    """Mean primary and secondary clamping forces [N] between two readings (t0, t1) of the
    force integrals [N s]: (int_1 - int_0) / (t1 - t0). Refuses an empty interval."""
    span = t1 - t0
    if not span > 0.0:
        raise ValueError(f"equilibrium interval [{t0!r}, {t1!r}] s is empty")
    return (int_p1 - int_p0) / span, (int_s1 - int_s0) / span


def released_force(clamp_primary, step: float, f_equilibrium: float) -> float:
    """The primary force after the release [N]: clamp_primary when a number; with "auto"
    F_eq (1 + step) (operating.primary_force_step)."""
    if clamp_primary == AUTO:
        return f_equilibrium * (1.0 + step)
    return float(clamp_primary)


class ReleaseWatch:
    """Measures the equilibrium over [release - interval, release) and, under "force"
    control, sets the kernel's P_CLAMP_P_SET just before the first call at or after the
    release (see the module docstring). ``state`` is the run's state dict (checkpointed)."""

    def __init__(self, control, state: dict):
        self.release = float(control.release_time)
        self.start = max(self.release - float(control.equilibrium_interval), 0.0)
        self.force = control.primary_control == "force"
        self.clamp_primary, self.step = control.clamp_primary, float(control.primary_force_step)
        self.state = state

    @property
    def next_event(self) -> float:
        """Time of the next reading (inf when both are done)."""
        if "eq_t0" not in self.state:
            return self.start
        if "eq_force_p" not in self.state:
            return self.release
        return math.inf

    def __call__(self, t: float, acc, par) -> None:
        """Before the kernel call at time t: read the integrals at the interval's start, then
        at the release compute the equilibrium and (under "force") the force to apply."""
        st = self.state
        if "eq_t0" not in st and t >= self.start:
            st["eq_t0"] = float(acc[K.A_T_LAST])
            st["eq_int_p0"], st["eq_int_s0"] = float(acc[K.A_INT_CLAMP_P]), float(
                acc[K.A_INT_CLAMP_S])
        if "eq_force_p" not in st and t >= self.release:
            if acc[K.A_T_LAST] > st["eq_t0"]:
                f_p, f_s = equilibrium_forces(st["eq_int_p0"], st["eq_int_s0"], st["eq_t0"],
                                              float(acc[K.A_INT_CLAMP_P]),
                                              float(acc[K.A_INT_CLAMP_S]),
                                              float(acc[K.A_T_LAST]))
            else:  # an interval shorter than a step: the forces of the last call
                f_p, f_s = float(acc[K.A_CLAMP_P]), float(acc[K.A_CLAMP_S])
            st["eq_force_p"], st["eq_force_s"] = f_p, f_s
            if self.force:
                par[K.P_CLAMP_P_SET] = released_force(self.clamp_primary, self.step, f_p)
            st["clamp_primary_set"] = float(par[K.P_CLAMP_P_SET]) if self.force else math.nan

    def metadata(self) -> dict:
        """What the summary and the report read: the release time, the equilibrium forces and
        the force applied after the release (NaN for what was not reached)."""
        st = self.state
        return {"release_time": self.release, "equilibrium_interval": self.release - self.start,
                "force_equilibrium_primary": st.get("eq_force_p", math.nan),
                "force_equilibrium_secondary": st.get("eq_force_s", math.nan),
                "clamp_primary_set": st.get("clamp_primary_set", math.nan)}
