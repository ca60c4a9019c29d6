"""Wedge contact of a segment's flanks on a pulley's sheaves, with flank friction.

DESIGN.md (multibody, "Wedge"): two flank points per segment and pulley, at (+-x_f, -y_F) in the
segment frame, each with its own reference radius sqrt((R_g - y_F)^2 + x_f^2) (a thin-element
flank conforming to the cone), R_g = R_g0 + x / (2 tan alpha) from the sheave travel x. A radial
penetration d gives a normal force N = k_w sin(alpha) d per flank, a radial push 2 N sin(alpha)
and an axial reaction on the moveable sheave; regularised Coulomb friction 2 mu N acts against
the in-plane sliding velocity relative to the sheave surface omega x r. Near a tangent point the
reference offsets shift along the strand (:func:`reference_shift`).

Elastic sheaves (issue 14, multibody.kernel.sheave): R_g is scaled by 1 - delta_beta(phi) /
(sin alpha cos alpha) at the polar angle phi of each flank point, so the energy also depends on
phi (a tangential force at the flank point) and on the deformation coordinates (their
generalised forces); the pattern is static in space, so it puts no torque on the pulley. Each
flank point takes its own angle: with one angle for both (the pitch point's), a segment on the
spiral tilts by the spiral's slope and lifts its leading flank point off its reference (at 8 kN
the leading flank points near the primary's exit stood 10 um off).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from multibody.kernel.penalty import penalty, point_velocity
from multibody.kernel.sheave import groove_scale
from multibody.kernel.slots import (BAD_NUMBER, KIND_WEDGE, S_FRIC_T_P, S_FRIC_T_S, S_SLIDE_P,
                                    S_SLIDE_S, S_WEDGE_P, S_WEDGE_S, SC_COS, SC_N_FLANK, SC_SIN)
from variator.geometry import scalar_strand_angle

# the open-belt strand angle phi = asin((R_s - R_p) / C) has its one home in variator.geometry
_strand_angle = numba.njit(inline="always")(scalar_strand_angle)


class WedgeLaw(NamedTuple):
    """Constants of the wedge law in one call (built by the assembly from ``par``)."""

    fx: float        # flank points at +- fx along the segment [m]
    fy: float        # flank points fy below the pitch line [m]
    sa: float        # sin(alpha)
    ta: float        # tan(alpha)
    k_rad: float     # radial stiffness of one flank point, both flanks: 2 k_w sin^2(alpha) [N/m]
    c_rad: float     # radial damping, 2 c_w sin^2(alpha) [N s/m]
    mu: float
    v_eps2: float    # squared friction regularisation velocity [m^2/s^2]
    ramp_pen: float  # damping fade-in penetration [m]
    h: float         # step of the local implicit friction (:func:`flank_friction`); 0: explicit
    s_def: float     # 1 / (sin(alpha) cos(alpha)): reference radius drop per half-angle change


class Pulley(NamedTuple):
    """One pulley at this call: where it is, its groove and its tangent points."""

    i_x: int         # index of its moveable sheave travel in q
    cx: float        # centre x (the primary at 0, the secondary at C) [m]
    rg: float        # wedge reference radius R_g [m]
    rgd: float       # its rate from the sheave speed [m/s]
    omega: float     # pulley speed [rad/s]
    in_x: float      # unit vector from the centre to the entry tangent point
    in_y: float
    out_x: float     # unit vector from the centre to the exit tangent point
    out_y: float
    i_def: int       # index of its first deformation coordinate (e, then a, b) in q
    elastic: bool    # elastic sheaves: the groove follows (e, a, b) (multibody.kernel.sheave)
    e: float         # groove half-angle change delta_beta = e + a cos(phi) + b sin(phi) [rad]
    a: float
    b: float
    ed: float        # their rates [rad/s]
    ad: float
    bd: float


@numba.njit(cache=True, inline="always")
def groove(rg0, delta0, x, xd, ta):
    """Wedge reference radius R_g = R_g0 + x / (2 tan alpha) of a pulley from its sheave travel
    x (closing the groove pushes the flanks' contact outward), its rate, and the running radius
    R_g - delta0 of the belt's pitch line (delta0: the radial pre-penetration)."""
    rg = rg0 + x / (2.0 * ta)
    return rg, xd / (2.0 * ta), rg - delta0


@numba.njit(cache=True, inline="always")
def clamped_strand_angle(r_primary, r_secondary, center_distance):
    """variator.geometry.strand_angle, its argument (R_s - R_p) / C clamped to [-1, 1] so a
    wildly diverging state still gives a finite angle (the watchdog then stops the run)."""
    s = (r_secondary - r_primary) / center_distance
    if -1.0 <= s <= 1.0:
        return _strand_angle(r_primary, r_secondary, center_distance)
    return math.asin(max(-1.0, min(1.0, s)))


@numba.njit(cache=True, inline="always")
def tangent_directions(rrun_p, rrun_s, center_distance):
    """Unit vectors from each pulley centre to its entry and exit tangent points of the open
    belt on the running radii (the wrap spans [entry, exit] counter-clockwise): primary entry at
    pi/2 + phi, exit at 3pi/2 - phi; secondary entry at -(pi/2 + phi), exit at pi/2 + phi.
    Returns (in_x, in_y, out_x, out_y), each a (primary, secondary) pair."""
    phi = clamped_strand_angle(rrun_p, rrun_s, center_distance)
    sphi, cphi = math.sin(phi), math.cos(phi)
    return (-sphi, -sphi), (cphi, -cphi), (-sphi, -sphi), (-cphi, cphi)


@numba.njit(cache=True, inline="always")
def reference_shift(ex_, ey_, pul, dref, fx):
    """Tangent-point reference shift D tan(gamma) of the flank points' reference offsets, and
    its derivative by the polar angle of the pitch point P (for the conservative force).

    A segment near a tangent point is expected to lie along the strand, not along the local
    tangent: gamma is the angle of P past the exit (before the entry), capped at x_f / D so that
    the shift unloads smoothly as the segment leaves (without it a rigid segment straddling the
    transition digs its trailing flank point x_f^2 / 2R into the cone). (ex_, ey_): unit vector
    from the pulley centre to P; D = R_g - y_F."""
    # angle past the exit (sin, cos by cross and dot products), or before the entry
    so = pul.out_x * ey_ - pul.out_y * ex_
    co = pul.out_x * ex_ + pul.out_y * ey_
    si = pul.in_y * ex_ - pul.in_x * ey_
    ci = pul.in_x * ex_ + pul.in_y * ey_
    cap = math.tan(fx / dref)
    shift = 0.0
    dshift = 0.0
    if so > 0.0 and co > 0.0:
        if so < co * cap:
            tg = so / co
            shift = dref * tg
            dshift = dref * (1.0 + tg * tg)
        else:
            shift = dref * cap
    elif si > 0.0 and ci > 0.0:
        if si < ci * cap:
            tg = si / ci
            shift = -dref * tg
            dshift = dref * (1.0 + tg * tg)
        else:
            shift = -dref * cap
    return shift, dshift


@numba.njit(cache=True, inline="always")
def flank_reference(a, shift, dref, rgd, ta):
    """Reference radius sqrt(D^2 + e^2) of the flank point at offset a (e = a + shift), its rate
    from the sheave speed and its derivative by the sheave travel (through D and through
    shift = D tan(gamma))."""
    e_ref = a + shift
    r_ref = math.sqrt(dref * dref + e_ref * e_ref)
    dr_ref = (dref + e_ref * shift / dref) / r_ref * rgd
    dref_dx = (dref + e_ref * shift / dref) / r_ref / (2.0 * ta)
    return e_ref, r_ref, dr_ref, dref_dx


@numba.njit(cache=True, inline="always")
def sheave_friction(pvx, pvy, dx, dy, omega, n_flank, mu, v_eps2):
    """Regularised Coulomb friction 2 mu N (two flanks) against the flank point's sliding
    velocity relative to the sheave surface omega x r, r = (dx, dy) from the pulley centre.
    Returns the force and the sliding velocity."""
    svx = pvx + omega * dy
    svy = pvy - omega * dx
    sv = math.sqrt(svx * svx + svy * svy + v_eps2)
    ffac = -2.0 * mu * n_flank / sv
    return ffac * svx, ffac * svy, svx, svy


@numba.njit(cache=True, inline="always")
def wedge_on_pulley(k, x, y, vx, vy, w, c, s, fx, fy, mz, fsheave, pul, law,
                    potential, p_diss, torque, axial, worst_pen, worst_idx, worst_kind,
                    fe, fa, fb):
    """Both flank points of segment k (pitch point (x, y), direction (c, s), velocity
    (vx, vy, w)) on one pulley. (fx, fy, mz): the force and moment on the segment so far,
    fsheave: the force on the pulley's sheave travel so far; returns them with this contact's
    share (the wedge forces, the conservative reference-shift force, the axial reaction), the
    segment's wedge columns (normal force, tangential friction, sliding speed) and the running
    sums (potential, dissipation, friction torque on the pulley, axial reaction, deepest
    penetration) updated, and the generalised forces (fe, fa, fb) on the pulley's deformation
    coordinates (elastic sheaves). Scalars only: an array handed to an inlined helper in a
    loop costs a reference count per call."""
    dref = pul.rg - law.fy
    pdx, pdy = x - pul.cx, y
    rp = math.sqrt(pdx * pdx + pdy * pdy)
    nsum = 0.0
    ftsum = 0.0
    slide = 0.0
    n_side0 = 0.0  # normal force of each flank point, for the implicit friction
    n_side1 = 0.0
    if rp > dref + law.fx + law.fy + 1e-3:  # too far out for any flank point to touch
        return (fx, fy, mz, fsheave, nsum, ftsum, slide, potential, p_diss, torque, axial,
                worst_pen, worst_idx, worst_kind, fe, fa, fb, n_side0, n_side1)
    ex_, ey_ = pdx / rp, pdy / rp
    shift, dshift = reference_shift(ex_, ey_, pul, dref, law.fx)
    for side in range(2):
        a = law.fx if side == 0 else -law.fx
        # point = P + a t - fy u
        ox = a * c - law.fy * s
        oy = a * s + law.fy * c
        px, py = x + ox, y + oy
        dx, dy = px - pul.cx, py
        r = math.sqrt(dx * dx + dy * dy)
        if pul.elastic:
            # the deformed groove at this flank point's polar angle (multibody.kernel.sheave):
            # D_i = R_g scale(phi_i) - y_F; the tangent-point shift keeps the rigid D
            cphi, sphi = dx / r, dy / r
            scale, dscale, dscale_dphi = groove_scale(pul.e, pul.a, pul.b, pul.ed, pul.ad,
                                                      pul.bd, cphi, sphi, law.s_def)
            d_i = pul.rg * scale - law.fy
            e_ref = a + shift
            r_ref = math.sqrt(d_i * d_i + e_ref * e_ref)
            g_d = d_i / r_ref                         # dr_ref / dD_i
            g_s = e_ref / r_ref * shift / dref        # dr_ref / dD through shift = D tan(gamma)
            dr_ref = g_d * (pul.rgd * scale + pul.rg * dscale) + g_s * pul.rgd
            dref_dx = (g_d * scale + g_s) / (2.0 * law.ta)
        else:
            e_ref, r_ref, dr_ref, dref_dx = flank_reference(a, shift, dref, pul.rgd, law.ta)
        pen = r_ref - r
        if pen <= 0.0:
            continue
        erx, ery = dx / r, dy / r
        pvx, pvy = point_velocity(vx, vy, w, ox, oy)
        pen_d = dr_ref - (pvx * erx + pvy * ery)
        f_rad, f_el, energy, power = penalty(law.k_rad, law.c_rad, pen, pen_d, law.ramp_pen)
        potential += energy
        p_diss += power
        n_flank = f_rad / (2.0 * law.sa)
        if law.h > 0.0:  # friction later, with its end-of-step velocity (flank_friction)
            ffx = ffy = svx = svy = 0.0
            if side == 0:
                n_side0 = n_flank
            else:
                n_side1 = n_flank
        else:
            ffx, ffy, svx, svy = sheave_friction(pvx, pvy, dx, dy, pul.omega, n_flank, law.mu,
                                                 law.v_eps2)
            p_diss -= ffx * svx + ffy * svy
        fxt = f_rad * erx + ffx
        fyt = f_rad * ery + ffy
        if pul.elastic:
            # deformation coordinates: -dV/dc = -f dr_ref/dc, dD_i/de = -R_g s_def, a and b
            # with cos(phi_i), sin(phi_i)
            fc = f_rad * g_d * pul.rg * law.s_def
            fe += fc
            fa += fc * cphi
            fb += fc * sphi
            # the groove varies with the point's polar angle: -f_el dr_ref/dphi_i / r along
            # e_phi = (-sin, cos), at the flank point (so with its moment on the segment)
            gt = -f_el * g_d * pul.rg * dscale_dphi / r
            fxt += -gt * sphi
            fyt += gt * cphi
        fx += fxt
        fy += fyt
        mz += ox * fyt - oy * fxt
        if dshift != 0.0:
            # the reference moves with P's polar angle: -dV/dP = -k pen dr_ref/dP
            gth = -f_el * (e_ref / r_ref) * dshift / rp
            fx += -gth * ey_
            fy += gth * ex_
        # reaction: friction torque on the pulley, axial force on the moveable sheave
        torque += -(dx * ffy - dy * ffx)
        fsheave -= f_rad * dref_dx
        axial += f_rad * dref_dx
        nsum += n_flank
        ftsum += ffx * (-dy / r) + ffy * (dx / r)  # tangential (direction of rotation)
        slide += (svx * (-dy / r) + svy * (dx / r))
        if pen > worst_pen:
            worst_pen = pen
            worst_idx = k
            worst_kind = KIND_WEDGE
    return (fx, fy, mz, fsheave, nsum, ftsum, 0.5 * slide, potential, p_diss, torque, axial,
            worst_pen, worst_idx, worst_kind, fe, fa, fb, n_side0, n_side1)


@numba.njit(cache=True, inline="always")
def wedge_forces(q, qd, f, seg_out, scratch, primary, secondary, law, potential, p_diss,
                 status, worst_pen, worst_idx, worst_kind):
    """Every segment on both pulleys (:func:`wedge_on_pulley`), flagging a non-finite segment
    coordinate (BAD_NUMBER). Adds the forces to f, writes the wedge columns of seg_out, and
    returns the running sums with each pulley's friction torque and axial reaction."""
    torque_p = 0.0
    torque_s = 0.0
    axial_p = 0.0
    axial_s = 0.0
    fe_p, fa_p, fb_p = 0.0, 0.0, 0.0  # on the deformation coordinates (elastic sheaves)
    fe_s, fa_s, fb_s = 0.0, 0.0, 0.0
    for k in range(scratch.shape[0]):
        x, y, th = q[3 * k], q[3 * k + 1], q[3 * k + 2]
        vx, vy, w = qd[3 * k], qd[3 * k + 1], qd[3 * k + 2]
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(th)):
            status = BAD_NUMBER
            worst_idx = k
        c, s = scratch[k, SC_COS], scratch[k, SC_SIN]
        fx, fy, mz = f[3 * k], f[3 * k + 1], f[3 * k + 2]
        (fx, fy, mz, f[primary.i_x], seg_out[k, S_WEDGE_P], seg_out[k, S_FRIC_T_P],
         seg_out[k, S_SLIDE_P], potential, p_diss, torque_p, axial_p, worst_pen, worst_idx,
         worst_kind, fe_p, fa_p, fb_p, scratch[k, SC_N_FLANK],
         scratch[k, SC_N_FLANK + 1]) = wedge_on_pulley(
            k, x, y, vx, vy, w, c, s, fx, fy, mz, f[primary.i_x], primary, law, potential,
            p_diss, torque_p, axial_p, worst_pen, worst_idx, worst_kind, fe_p, fa_p, fb_p)
        (fx, fy, mz, f[secondary.i_x], seg_out[k, S_WEDGE_S], seg_out[k, S_FRIC_T_S],
         seg_out[k, S_SLIDE_S], potential, p_diss, torque_s, axial_s, worst_pen, worst_idx,
         worst_kind, fe_s, fa_s, fb_s, scratch[k, SC_N_FLANK + 2],
         scratch[k, SC_N_FLANK + 3]) = wedge_on_pulley(
            k, x, y, vx, vy, w, c, s, fx, fy, mz, f[secondary.i_x], secondary, law, potential,
            p_diss, torque_s, axial_s, worst_pen, worst_idx, worst_kind, fe_s, fa_s, fb_s)
        f[3 * k], f[3 * k + 1], f[3 * k + 2] = fx, fy, mz
    if primary.elastic:  # the wedge's share of the deformation coordinates' forces
        f[primary.i_def] += fe_p
        f[primary.i_def + 1] += fa_p
        f[primary.i_def + 2] += fb_p
    if secondary.elastic:
        f[secondary.i_def] += fe_s
        f[secondary.i_def + 1] += fa_s
        f[secondary.i_def + 2] += fb_s
    return (potential, p_diss, torque_p, torque_s, axial_p, axial_s, status, worst_pen,
            worst_idx, worst_kind)


@numba.njit(cache=True, inline="always")
def solve_sym3(a11, a12, a13, a22, a23, a33, b1, b2, b3):
    """Solution of the symmetric 3 x 3 system A x = b (Cramer's rule; A positive definite)."""
    c11 = a22 * a33 - a23 * a23
    c12 = a13 * a23 - a12 * a33
    c13 = a12 * a23 - a13 * a22
    det = a11 * c11 + a12 * c12 + a13 * c13
    c22 = a11 * a33 - a13 * a13
    c23 = a12 * a13 - a11 * a23
    c33 = a11 * a22 - a12 * a12
    return ((c11 * b1 + c12 * b2 + c13 * b3) / det, (c12 * b1 + c22 * b2 + c23 * b3) / det,
            (c13 * b1 + c23 * b2 + c33 * b3) / det)


@numba.njit(cache=True, inline="always")
def flank_friction(q, qd, f, seg_out, scratch, primary, secondary, law, m, inertia,
                   p_diss, torque_p, torque_s):
    """Flank friction of every segment computed with the segment's own end-of-step velocity
    (issue 13: friction that does not set the explicit step).

    Velocity Verlet kicks the velocity by h M^-1 f over a step. The regularised Coulomb force
    f_i = -2 mu N_i u_i / sqrt(|u_i|^2 + v_eps^2) of a flank point acts like a damper
    2 mu N / v_eps, stable explicitly only for h c / m < 2. Here the flank points of one segment
    take their friction at the velocity v+ the segment ends the step with, v+ = v_p + h W
    sum J_i^T f_i(J_i v+), v_p = v + h W F (F: every other force on the segment, already in f;
    W: the segment's inverse mass and inertia; the sheave's speed held over the step). v+
    minimises the convex E(v) = 0.5 (v - v_p)^T W^-1 (v - v_p)
    + h sum 2 mu N_i sqrt(|u_i|^2 + eps^2)
    (backward Euler of a gradient flow), found by Newton with backtracking, so the step is
    stable for any h c / m; the steady state is the explicit law's (same f(u) at rest). The
    dissipated power books the friction at the step's mean sliding velocity (u + u+) / 2, which
    is the kinetic energy the friction impulse removes, so the energy balance closes. Adds the
    forces to f, the reaction torques to the pulleys, the friction columns to seg_out."""
    ox = np.zeros(4)
    oy = np.zeros(4)
    sx = np.zeros(4)
    sy = np.zeros(4)
    mu2 = np.zeros(4)
    dxs = np.zeros(4)
    dys = np.zeros(4)
    jp = np.zeros(4, np.int64)
    h = law.h
    v_eps2 = law.v_eps2
    iters = 0
    for k in range(scratch.shape[0]):
        n_pts = 0
        c, s = scratch[k, SC_COS], scratch[k, SC_SIN]
        x, y = q[3 * k], q[3 * k + 1]
        for j in range(2):
            pul = primary if j == 0 else secondary
            for side in range(2):
                nf = scratch[k, SC_N_FLANK + 2 * j + side]
                if nf <= 0.0:
                    continue
                a = law.fx if side == 0 else -law.fx
                oxi = a * c - law.fy * s
                oyi = a * s + law.fy * c
                dx, dy = x + oxi - pul.cx, y + oyi
                ox[n_pts], oy[n_pts] = oxi, oyi
                sx[n_pts], sy[n_pts] = -pul.omega * dy, pul.omega * dx  # sheave surface speed
                dxs[n_pts], dys[n_pts] = dx, dy
                mu2[n_pts] = 2.0 * law.mu * nf
                jp[n_pts] = j
                n_pts += 1
        if n_pts == 0:
            continue
        vx0, vy0, w0 = qd[3 * k], qd[3 * k + 1], qd[3 * k + 2]
        # predicted end-of-step velocity from every other force on the segment
        pxv = vx0 + h * f[3 * k] / m
        pyv = vy0 + h * f[3 * k + 1] / m
        pwv = w0 + h * f[3 * k + 2] / inertia
        vx, vy, w = vx0, vy0, w0  # the start of the step: near v+ in a steady state
        e_old = 0.5 * (m * ((vx - pxv) ** 2 + (vy - pyv) ** 2) + inertia * (w - pwv) ** 2)
        for i in range(n_pts):
            ux = vx - w * oy[i] - sx[i]
            uy = vy + w * ox[i] - sy[i]
            e_old += h * mu2[i] * math.sqrt(ux * ux + uy * uy + v_eps2)
        for _ in range(40):
            iters += 1
            # gradient and Hessian of E
            g1 = m * (vx - pxv)
            g2 = m * (vy - pyv)
            g3 = inertia * (w - pwv)
            a11, a12, a13, a22, a23, a33 = m, 0.0, 0.0, m, 0.0, inertia
            for i in range(n_pts):
                ux = vx - w * oy[i] - sx[i]
                uy = vy + w * ox[i] - sy[i]
                sv = math.sqrt(ux * ux + uy * uy + v_eps2)
                fac = h * mu2[i] / sv
                gx, gy = fac * ux, fac * uy
                g1 += gx
                g2 += gy
                g3 += -oy[i] * gx + ox[i] * gy
                # fac (I - u u^T / sv^2) in the point's plane, mapped by J = [[1, 0, -oy],
                # [0, 1, ox]]
                kxx = fac * (1.0 - ux * ux / (sv * sv))
                kxy = -fac * ux * uy / (sv * sv)
                kyy = fac * (1.0 - uy * uy / (sv * sv))
                a11 += kxx
                a12 += kxy
                a22 += kyy
                a13 += -oy[i] * kxx + ox[i] * kxy
                a23 += -oy[i] * kxy + ox[i] * kyy
                a33 += oy[i] * oy[i] * kxx - 2.0 * ox[i] * oy[i] * kxy + ox[i] * ox[i] * kyy
            d1, d2, d3 = solve_sym3(a11, a12, a13, a22, a23, a33, -g1, -g2, -g3)
            slope = g1 * d1 + g2 * d2 + g3 * d3
            step = 1.0
            for _ls in range(30):
                nx, ny, nw = vx + step * d1, vy + step * d2, w + step * d3
                e_new = 0.5 * (m * ((nx - pxv) ** 2 + (ny - pyv) ** 2) + inertia * (nw - pwv) ** 2)
                for i in range(n_pts):
                    ux = nx - nw * oy[i] - sx[i]
                    uy = ny + nw * ox[i] - sy[i]
                    e_new += h * mu2[i] * math.sqrt(ux * ux + uy * uy + v_eps2)
                if e_new <= e_old + 1e-4 * step * slope:
                    break
                step *= 0.5
            vx += step * d1
            vy += step * d2
            w += step * d3
            e_old = e_new
            change = abs(step) * (abs(d1) + abs(d2) + (abs(ox[0]) + abs(oy[0])) * abs(d3))
            # converged, or a full Newton step this small: the next (quadratic) correction is
            # about change^2 / v_eps, below 1e-4 v_eps
            if change < (1e-2 if step == 1.0 else 1e-4) * math.sqrt(v_eps2):
                break
        fx = 0.0
        fy = 0.0
        mz = 0.0
        for jj in range(2):
            seg_out[k, S_FRIC_T_P + jj] = 0.0
            seg_out[k, S_SLIDE_P + jj] = 0.0
        for i in range(n_pts):
            ux = vx - w * oy[i] - sx[i]
            uy = vy + w * ox[i] - sy[i]
            ffac = -mu2[i] / math.sqrt(ux * ux + uy * uy + v_eps2)
            ffx, ffy = ffac * ux, ffac * uy
            ux0 = vx0 - w0 * oy[i] - sx[i]
            uy0 = vy0 + w0 * ox[i] - sy[i]
            p_diss -= ffx * 0.5 * (ux + ux0) + ffy * 0.5 * (uy + uy0)
            fx += ffx
            fy += ffy
            mz += ox[i] * ffy - oy[i] * ffx
            dx, dy = dxs[i], dys[i]
            tq = -(dx * ffy - dy * ffx)
            if jp[i] == 0:
                torque_p += tq
            else:
                torque_s += tq
            r = math.sqrt(dx * dx + dy * dy)
            seg_out[k, S_FRIC_T_P + jp[i]] += ffx * (-dy / r) + ffy * (dx / r)
            seg_out[k, S_SLIDE_P + jp[i]] += 0.5 * (ux * (-dy / r) + uy * (dx / r))
        f[3 * k] += fx
        f[3 * k + 1] += fy
        f[3 * k + 2] += mz
    return p_diss, torque_p, torque_s, iters
