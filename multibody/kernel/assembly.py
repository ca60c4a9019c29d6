"""The kernel's one entry point: every law of the belt, evaluated once per force call.

:func:`belt_forces` reads the parameters, evaluates each law in turn (every helper is inlined,
so the split costs nothing) and leaves the generalised forces in ``f``. The order of the
evaluations is part of the result: sums are accumulated in this order, and the regression
fingerprints hold it bit for bit.
"""
from __future__ import annotations

import math

import numba

from multibody.kernel.band import (band_links, crown_forces, frames_and_crowns, saddle_forces,
                                  saddle_law_of)
from multibody.kernel.band_flow import flow_band_forces
from multibody.kernel.bookkeeping import (advance_integrals, latch_status, store_outputs,
                                          watchdog)
from multibody.kernel.drive import (end_stops, primary_drive, ratio_controller,
                                    secondary_load, sheave_clamping)
from multibody.kernel.faces import face_forces
from multibody.kernel.penalty import RAMP_PEN
from multibody.kernel.sheave import sheave_elasticity
from multibody.kernel.slots import (A_BAND_SUB_CROWN, A_BAND_SUB_DISS, A_FRICTION_ITERS, D_OPEN_P,
                                    D_OPEN_S, D_THETA_P, D_THETA_S, D_X_P, D_X_S, OK, P_ALPHA,
                                    P_BAND_H, P_C_BAND, P_C_E, P_C_W, P_CENTER_DISTANCE,
                                    P_DELTA0_P, P_DELTA0_S, P_FACE_H, P_FLANK_X, P_FLANK_Y,
                                    P_K_BAND, P_K_E, P_K_W, P_L0_BAND, P_MU, P_RG0_P, P_RG0_S,
                                    P_SEG_LEN, P_V_EPS, P_FRICTION_STEP, P_SEG_MASS,
                                    P_SEG_INERTIA, P_SHEAVE_ELASTIC, P_BAND_STEP,
                                    P_BAND_FLOW)
from multibody.kernel.wedge import (Pulley, WedgeLaw, flank_friction, groove,
                                    tangent_directions, wedge_forces)


@numba.njit(cache=True)
def belt_forces(t, q, qd, f, par, hint, acc, seg_out, band_out, scratch, flow):
    """Generalised forces f (RHS of M q'' = f) of all belt contacts, the drive and the clamping
    at time t, coordinates q and velocities qd (order: multibody.kernel.slots).

    The arrays after qd are a :class:`~multibody.kernel.slots.KernelBuffers` (call as
    ``belt_forces(t, q, qd, *buffers)``): f is overwritten; par is read; hint (the segment each
    band node rests on) and acc (integrals, watchdog, outputs) are updated; seg_out (n, 9) and
    band_out (nb, 4) receive the diagnostics; scratch (n, SC_*) holds each segment's direction,
    saddle crown and flank loads for this call; flow (n, FL_*) is the flowing band's state and
    work (kernel.band_flow; par[P_BAND_FLOW] = 1: no band coordinates, band_out per saddle)."""
    n, nb = scratch.shape[0], band_out.shape[0]
    flowing = par[P_BAND_FLOW] != 0.0
    for i in range(f.shape[0]):
        f[i] = 0.0
    ib = 3 * n              # first band coordinate
    ip = ib + (0 if flowing else 2 * nb)  # first drive coordinate
    i_xp, i_xs = ip + D_X_P, ip + D_X_S

    seg_len = par[P_SEG_LEN]
    half = 0.5 * seg_len
    alpha = par[P_ALPHA]
    sa, ta = math.sin(alpha), math.tan(alpha)
    v_eps2 = par[P_V_EPS] * par[P_V_EPS]
    cdist = par[P_CENTER_DISTANCE]
    wedge_law = WedgeLaw(par[P_FLANK_X], par[P_FLANK_Y], sa, ta,
                         2.0 * par[P_K_W] * sa * sa, 2.0 * par[P_C_W] * sa * sa,
                         par[P_MU], v_eps2, RAMP_PEN, par[P_FRICTION_STEP],
                         1.0 / (sa * math.cos(alpha)))
    # band nodes integrated by the kernel (band_substeps): their friction on their own substep
    h_band = par[P_BAND_STEP]
    saddle_law = saddle_law_of(par, h_band if h_band > 0.0 else par[P_FRICTION_STEP])

    # the grooves from the sheave travels, the tangent points of the running path
    rg_p, rgd_p, rrun_p = groove(par[P_RG0_P], par[P_DELTA0_P], q[i_xp], qd[i_xp], ta)
    rg_s, rgd_s, rrun_s = groove(par[P_RG0_S], par[P_DELTA0_S], q[i_xs], qd[i_xs], ta)
    rrun = (rrun_p, rrun_s)
    cx = (0.0, cdist)
    in_x, in_y, out_x, out_y = tangent_directions(rrun_p, rrun_s, cdist)
    # elastic sheaves: each groove's half-angle change (multibody.kernel.sheave)
    elastic = par[P_SHEAVE_ELASTIC] != 0.0
    i_dp, i_ds = ip + D_OPEN_P, ip + D_OPEN_S
    primary = Pulley(i_xp, 0.0, rg_p, rgd_p, qd[ip + D_THETA_P],
                     in_x[0], in_y[0], out_x[0], out_y[0], i_dp, elastic,
                     q[i_dp], q[i_dp + 1], q[i_dp + 2], qd[i_dp], qd[i_dp + 1], qd[i_dp + 2])
    secondary = Pulley(i_xs, cdist, rg_s, rgd_s, qd[ip + D_THETA_S],
                       in_x[1], in_y[1], out_x[1], out_y[1], i_ds, elastic,
                       q[i_ds], q[i_ds + 1], q[i_ds + 2], qd[i_ds], qd[i_ds + 1], qd[i_ds + 2])

    potential = 0.0
    p_diss = 0.0
    worst_pen = 0.0  # deepest penetration of the call, its segment and contact kind
    worst_idx = -1
    worst_kind = 0
    status = OK

    # the saddle crowns follow the running circles (band.crown_forces: without loading the
    # sheaves, their work booked)
    frames_and_crowns(q, scratch, seg_len, par[P_BAND_H], rrun, cx)
    (potential, p_diss, torque_belt_p, torque_belt_s, axial_p, axial_s, status, worst_pen,
     worst_idx, worst_kind) = wedge_forces(q, qd, f, seg_out, scratch, primary, secondary,
                                           wedge_law, potential, p_diss, status, worst_pen,
                                           worst_idx, worst_kind)
    potential, p_diss, worst_pen, worst_idx, worst_kind = face_forces(
        q, qd, f, seg_out, scratch, half, par[P_FACE_H], par[P_K_E], par[P_C_E], RAMP_PEN,
        potential, p_diss, worst_pen, worst_idx, worst_kind)

    # band pack: links, nodes on the saddles and under the ears, the crown's own forces
    p_not_band = p_diss
    if flowing:  # the band's material flowing over the saddles (kernel.band_flow)
        potential, p_diss, status, worst_strain, iters = flow_band_forces(
            q, qd, f, band_out, scratch, flow, par, par[P_FRICTION_STEP], potential, p_diss,
            status)
        p_crown = 0.0
    else:
        potential, p_diss, status, worst_strain = band_links(
            q, qd, f, band_out, ib, par[P_K_BAND], par[P_C_BAND], par[P_L0_BAND], potential,
            p_diss, status)
        potential, p_diss, worst_pen, worst_idx, worst_kind, iters = saddle_forces(
            q, qd, f, hint, band_out, scratch, ib, saddle_law, potential, p_diss, worst_pen,
            worst_idx, worst_kind)
        p_crown = crown_forces(f, scratch, rgd_p, rgd_s)
    if h_band > 0.0:
        # the band's powers over the solver's step: the substeps before this call (booked by
        # band_substeps.band_substeps) and this one, each over its substep (rectangle rule)
        h_step = par[P_FRICTION_STEP]
        p_diss = p_not_band + ((p_diss - p_not_band) * h_band + acc[A_BAND_SUB_DISS]) / h_step
        p_crown = (p_crown * h_band + acc[A_BAND_SUB_CROWN]) / h_step
        acc[A_BAND_SUB_DISS] = 0.0
        acc[A_BAND_SUB_CROWN] = 0.0
    if elastic:  # the sheaves' own springs and dampers; held coordinates stay at 0
        potential, p_diss = sheave_elasticity(q, qd, f, par, ip, potential, p_diss)
    if wedge_law.h > 0.0:  # flank friction last: with every other force on the segments known
        p_diss, torque_belt_p, torque_belt_s, it = flank_friction(
            q, qd, f, seg_out, scratch, primary, secondary, wedge_law, par[P_SEG_MASS],
            par[P_SEG_INERTIA], p_diss, torque_belt_p, torque_belt_s)
        iters += it
    acc[A_FRICTION_ITERS] = iters

    # drive, shafts and load: the belt's friction torques act on the pulleys
    f[ip + D_THETA_P] += torque_belt_p
    f[ip + D_THETA_S] += torque_belt_s
    potential, p_diss, torque_in, p_in = primary_drive(t, q, qd, f, par, ip, potential, p_diss)
    potential, p_diss, shaft_s, brake, p_out = secondary_load(t, q, qd, f, par, ip, potential,
                                                              p_diss)

    # ratio control and sheave clamping
    ratio_geo, clamp_p_des = ratio_controller(t, q[i_xp], seg_len, rrun_p, rrun_s, ta, par, acc)
    p_diss, clamp_p, clamp_s, p_clamp = sheave_clamping(f, par, i_xp, i_xs, qd[i_xp], qd[i_xs],
                                                        clamp_p_des, p_diss)
    potential, p_diss, _, _ = end_stops(f, par, i_xp, i_xs, q[i_xp], q[i_xs], qd[i_xp], qd[i_xs],
                                        potential, p_diss)
    p_clamp += p_crown  # the groove motion's work on the crowns, booked with the sheaves' work

    # watchdog and bookkeeping
    status, worst_idx = watchdog(qd, n, par, status, worst_idx, worst_pen, worst_strain)
    advance_integrals(t, acc, p_in, p_out, p_diss, p_clamp, torque_in, torque_belt_p,
                      torque_belt_s, qd[ip + D_THETA_S], clamp_p, clamp_s, qd[ip + D_THETA_P],
                      ratio_geo)
    latch_status(acc, status, worst_idx, worst_pen, worst_strain, worst_kind)
    store_outputs(acc, potential, torque_in, torque_belt_p, torque_belt_s, brake, clamp_p,
                  clamp_s, axial_p, axial_s, p_in, p_out, p_diss, p_clamp, shaft_s, ratio_geo)
