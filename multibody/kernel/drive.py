"""Drive, shafts, load and sheave clamping with the ratio controller.

DESIGN.md (multibody, "Pulleys"): the primary at a prescribed speed (a stiff speed servo) or
driven by an induction motor through the primary shaft (ERRATA 25); the secondary through its
shaft to the load inertia, braked by the load torque (ERRATA 26). The moveable sheaves carry the
clamping forces: the secondary's prescribed (or from the coupled circuit), the primary's from a
PI controller that holds the target geometric ratio from the sheave positions, as a real CVT's
ratio valve does (holding the speed ratio would hide the slip). Under "force" control
(operating.primary_control, issue 14) the controller holds the ratio only up to P_CTRL_RELEASE;
from then on the primary is clamped by the constant P_CLAMP_P_SET and the belt is free to shift.
"""
from __future__ import annotations

import math

import numba

from multibody.kernel.slots import (A_CLAMP_P_DES, A_CTRL_INT, A_T_LAST, D_THETA_L, D_THETA_M,
                                    D_THETA_P, D_THETA_S, P_BRAKE_OMEGA, P_CLAMP_P_EXT,
                                    P_CLAMP_P_FF, P_CLAMP_P_SET, P_CLAMP_S, P_CTRL_I, P_CTRL_K,
                                    P_CTRL_ON, P_CTRL_RELEASE,
                                    P_DELTA0_P, P_DRIVE_MOTOR, P_LOAD_TORQUE, P_MOTOR_SLOPE,
                                    P_OMEGA_SET, P_RAMP_DURATION, P_RAMP_START, P_RATIO_TARGET,
                                    P_RG0_P, P_SERVO_D, P_SERVO_K, P_SHAFT_D_P, P_SHAFT_D_S,
                                    P_SHAFT_K_P, P_SHAFT_K_S, P_SHEAVE_DAMPING, P_STOP_C,
                                    P_STOP_K, P_STOP_P_HI, P_STOP_P_LO, P_STOP_S_HI, P_STOP_S_LO,
                                    P_THETA_P0)


@numba.njit(cache=True, inline="always")
def primary_drive(t, q, qd, f, par, ip, potential, p_diss):
    """Input torque on the primary. Motor (P_DRIVE_MOTOR): T_m = s (omega_sync - omega_m) on the
    rotor, the shaft k (theta_m - theta_p) + d (omega_m - omega_p) between rotor and primary
    (ERRATA 25, restoring signs); else a speed servo k (theta_0 + omega_set t - theta_p) +
    d (omega_set - omega_p). Returns the running sums, the torque on the primary and the input
    power (at the rotor, or at the primary for the servo)."""
    th_p, th_m = q[ip + D_THETA_P], q[ip + D_THETA_M]
    w_p, w_m = qd[ip + D_THETA_P], qd[ip + D_THETA_M]
    if par[P_DRIVE_MOTOR] > 0.5:  # induction motor through the primary shaft (ERRATA 25)
        t_motor = par[P_MOTOR_SLOPE] * (par[P_OMEGA_SET] - w_m)
        shaft = par[P_SHAFT_K_P] * (th_m - th_p) + par[P_SHAFT_D_P] * (w_m - w_p)
        potential += 0.5 * par[P_SHAFT_K_P] * (th_m - th_p) ** 2
        p_diss += par[P_SHAFT_D_P] * (w_m - w_p) ** 2
        f[ip + D_THETA_M] += t_motor - shaft
        f[ip + D_THETA_P] += shaft
        return potential, p_diss, shaft, t_motor * w_m
    # speed servo on the primary
    t_motor = (par[P_SERVO_K] * (par[P_THETA_P0] + par[P_OMEGA_SET] * t - th_p)
               + par[P_SERVO_D] * (par[P_OMEGA_SET] - w_p))
    f[ip + D_THETA_P] += t_motor
    return potential, p_diss, t_motor, t_motor * w_p


@numba.njit(cache=True, inline="always")
def load_ramp(t, start, duration):
    """Load factor in [0, 1]: a linear ramp from ``start`` over ``duration`` (a step when 0)."""
    ramp_t = 1.0
    if duration > 0.0:
        ramp_t = min(max((t - start) / duration, 0.0), 1.0)
    elif t < start:
        ramp_t = 0.0
    return ramp_t


@numba.njit(cache=True, inline="always")
def secondary_load(t, q, qd, f, par, ip, potential, p_diss):
    """Secondary shaft k (theta_s - theta_l) + d (omega_s - omega_l) to the load inertia and the
    brake T_load ramp(t) tanh(omega_l / omega_b) on the load (ERRATA 26). Returns the running
    sums, the shaft torque, the brake torque and the brake power."""
    th_s, th_l = q[ip + D_THETA_S], q[ip + D_THETA_L]
    w_s, w_l = qd[ip + D_THETA_S], qd[ip + D_THETA_L]
    shaft_s = par[P_SHAFT_K_S] * (th_s - th_l) + par[P_SHAFT_D_S] * (w_s - w_l)
    potential += 0.5 * par[P_SHAFT_K_S] * (th_s - th_l) ** 2
    p_diss += par[P_SHAFT_D_S] * (w_s - w_l) ** 2
    f[ip + D_THETA_S] -= shaft_s
    f[ip + D_THETA_L] += shaft_s
    ramp_t = load_ramp(t, par[P_RAMP_START], par[P_RAMP_DURATION])
    brake = par[P_LOAD_TORQUE] * ramp_t * math.tanh(w_l / par[P_BRAKE_OMEGA])
    f[ip + D_THETA_L] -= brake
    return potential, p_diss, shaft_s, brake, brake * w_l


@numba.njit(cache=True, inline="always")
def chordal_radius(seg_len, rrun):
    """Effective radius of packed segments of length l on the running radius R (the chordal
    polygon): R_eff = l / (2 atan(l / 2R)) (multibody.layout.effective_radius)."""
    return seg_len / (2.0 * math.atan(0.5 * seg_len / rrun))


@numba.njit(cache=True, inline="always")
def released(t, par):
    """True from the release time of "force" control on (P_CTRL_RELEASE > 0 and t at or past
    it); a release time of 0 (the default of every parameter vector) means never: "ratio"
    control throughout."""
    return par[P_CTRL_RELEASE] > 0.0 and t >= par[P_CTRL_RELEASE]


@numba.njit(cache=True, inline="always")
def ratio_controller(t, x_p, seg_len, rrun_p, rrun_s, ta, par, acc):
    """PI position control of the primary sheave towards the target geometric ratio: the travel
    x_target that puts the primary's chordal radius at R_eff,s / i_target, error e = x_target -
    x_p, demanded force F_ff + k_p e + k_i int(e dt) (never pulling; stored in A_CLAMP_P_DES,
    the integral in A_CTRL_INT). Once :func:`released` the demand is P_CLAMP_P_SET and the
    integral is frozen. Returns the geometric ratio and the demanded force."""
    half = 0.5 * seg_len
    reff_p = chordal_radius(seg_len, rrun_p)
    reff_s = chordal_radius(seg_len, rrun_s)
    ratio_geo = reff_s / reff_p
    reff_p_target = reff_s / par[P_RATIO_TARGET]
    rrun_p_target = half / math.tan(half / reff_p_target)
    x_target = (rrun_p_target + par[P_DELTA0_P] - par[P_RG0_P]) * 2.0 * ta
    err = x_target - x_p
    if released(t, par):  # "force" control: the ratio is free, the primary force constant
        acc[A_CLAMP_P_DES] = par[P_CLAMP_P_SET]
        return ratio_geo, par[P_CLAMP_P_SET]
    dt = t - acc[A_T_LAST]
    if dt > 0.0:
        acc[A_CTRL_INT] += err * dt
    clamp_p_des = par[P_CLAMP_P_FF] + par[P_CTRL_K] * err + par[P_CTRL_I] * acc[A_CTRL_INT]
    if clamp_p_des < 0.0:
        clamp_p_des = 0.0
    acc[A_CLAMP_P_DES] = clamp_p_des
    return ratio_geo, clamp_p_des


@numba.njit(cache=True, inline="always")
def sheave_clamping(f, par, i_xp, i_xs, xd_p, xd_s, clamp_p_des, p_diss):
    """Clamping forces on the moveable sheaves, less their damping: the primary's from the ratio
    controller (P_CTRL_ON; after a "force" release its constant P_CLAMP_P_SET) or from the
    external provider (P_CLAMP_P_EXT, e.g. the coupled circuit, whose spool the controller's
    demand drives), the secondary's P_CLAMP_S. Returns the dissipation, both forces and their
    power on the sheaves."""
    clamp_s = par[P_CLAMP_S]
    clamp_p = clamp_p_des if par[P_CTRL_ON] > 0.5 else par[P_CLAMP_P_EXT]
    f[i_xp] += clamp_p - par[P_SHEAVE_DAMPING] * xd_p
    f[i_xs] += clamp_s - par[P_SHEAVE_DAMPING] * xd_s
    p_diss += par[P_SHEAVE_DAMPING] * (xd_p * xd_p + xd_s * xd_s)
    return p_diss, clamp_p, clamp_s, clamp_p * xd_p + clamp_s * xd_s


@numba.njit(cache=True, inline="always")
def _stop_law(x, xd, lo, hi, k, c):
    """One sheave's stops: a linear spring-damper while its travel x is beyond [lo, hi]
    (Kelvin-Voigt penalty, force -k d - c x' on the overlap d), nothing inside. Returns the
    force, the stored energy 1/2 k d^2 and the dissipated power c x'^2."""
    if x > hi:
        d = x - hi
    elif x < lo:
        d = x - lo
    else:
        return 0.0, 0.0, 0.0
    return -k * d - c * xd, 0.5 * k * d * d, c * xd * xd


@numba.njit(cache=True, inline="always")
def end_stops(f, par, i_xp, i_xs, x_p, x_s, xd_p, xd_s, potential, p_diss):
    """The moveable sheaves' mechanical end stops at the travel of the variator's ratio range
    (P_STOP_*; none while P_STOP_K is 0): a shift that reaches i_min or i_max halts there, the
    stop carrying what the clamping force has beyond the belt's. Returns the potential, the
    dissipation and the force on each sheave (0 inside its range)."""
    k = par[P_STOP_K]
    if k <= 0.0:
        return potential, p_diss, 0.0, 0.0
    c = par[P_STOP_C]
    fp, ep, dp = _stop_law(x_p, xd_p, par[P_STOP_P_LO], par[P_STOP_P_HI], k, c)
    fs, es, ds = _stop_law(x_s, xd_s, par[P_STOP_S_LO], par[P_STOP_S_HI], k, c)
    f[i_xp] += fp
    f[i_xs] += fs
    return potential + ep + es, p_diss + dp + ds, fp, fs
