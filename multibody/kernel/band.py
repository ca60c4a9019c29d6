"""The band pack: its links, its nodes on the crowned saddles and under the ears.

DESIGN.md (multibody, "Band pack"): a closed chain of point masses and spring-dampers (EA / l0).
Each node rests on the saddles of the segments under it, with weights w(s) that drop smoothly to
zero over a blend length at each saddle end and sum to one at a packed junction; the saddle is
crowned to the circle concentric with the pulley while the segment is in an arc (flat in the
strands, the crown fading in smoothly as the segment leaves the arc), so the band path is smooth
for any coarse pitch; ears limit the band's lift; band-saddle friction mu_b. The crown moves with
the segment and with the running radius, and those dependences carry conservative forces too
(:func:`crown_forces`), so every elastic force stays the gradient of the stored energy.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numba

from multibody.kernel.penalty import RAMP_PEN, penalty, point_velocity, smoothstep
from multibody.kernel.slots import (P_BAND_H, P_BAND_NODE_MASS, P_BLEND, P_C_SAD, P_EAR_CLEAR,
                                    P_K_SAD, P_MU_B, P_SEG_LEN, P_V_EPS,
                                    B_SADDLE_FRICTION, B_SADDLE_NORMAL, B_SLIDE, B_TENSION,
                                    BAD_NUMBER, KIND_EAR, KIND_SADDLE, SC_COS, SC_DV_DKAPPA,
                                    SC_KAPPA, SC_KAPPA_DRUN_P, SC_KAPPA_DX, SC_KAPPA_DY, SC_SIN)


class SaddleLaw(NamedTuple):
    """Constants of the band-on-saddle law in one call (built by the assembly from ``par``)."""

    half: float      # half the segment length: the saddle spans [-half, half] [m]
    blend: float     # half width of the support drop at each saddle end [m]
    bh: float        # band centre line above the pitch line [m]
    ear: float       # play under the ears [m]
    k_sad: float     # [N/m]
    c_sad: float     # [N s/m]
    mu_b: float
    v_eps2: float    # [m^2/s^2]
    ramp_pen: float  # [m]
    h: float         # step of the local implicit friction (:func:`node_friction`); 0: explicit
    m_node: float    # band node mass [kg]


@numba.njit(cache=True, inline="always")
def saddle_law_of(par, h):
    """The :class:`SaddleLaw` of ``par``, its node friction taken over the step h (0: the
    explicit law)."""
    return SaddleLaw(0.5 * par[P_SEG_LEN], par[P_BLEND], par[P_BAND_H], par[P_EAR_CLEAR],
                     par[P_K_SAD], par[P_C_SAD], par[P_MU_B], par[P_V_EPS] * par[P_V_EPS],
                     RAMP_PEN, h, par[P_BAND_NODE_MASS])


@numba.njit(cache=True, inline="always")
def frames_and_crowns(q, scratch, seg_len, bh, rrun, cx):
    """Once per segment and call: its direction (cos, sin) and its saddle crown curvature
    kappa = sum over the pulleys of (1 - w_a) / (R_run + h_b), w_a a smooth step in the distance
    past the running circle over zeta = l^2 / (8 R_run) (about half a segment's lift), with
    kappa's gradient by the segment position and by each running radius ``rrun`` (the current
    ones, from the sheave travel). Zeroes dV/dkappa."""
    for k in range(scratch.shape[0]):
        x, y, th = q[3 * k], q[3 * k + 1], q[3 * k + 2]
        scratch[k, SC_COS] = math.cos(th)
        scratch[k, SC_SIN] = math.sin(th)
        kappa = 0.0
        gkx = 0.0
        gky = 0.0
        for jj in range(2):
            ddx = x - cx[jj]
            re = math.sqrt(ddx * ddx + y * y)
            zeta = seg_len * seg_len / (8.0 * rrun[jj])
            wa, dwa = smoothstep((re - rrun[jj]) / zeta)
            rb = rrun[jj] + bh
            kappa += (1.0 - wa) / rb
            dk = -dwa / zeta / rb   # d kappa / d re
            gkx += dk * ddx / re
            gky += dk * y / re
            # d kappa / d rrun (the running circle moves with the sheave travel)
            dz = 8.0 * (re - 2.0 * rrun[jj]) / (seg_len * seg_len)
            scratch[k, SC_KAPPA_DRUN_P + jj] = -(1.0 - wa) / (rb * rb) - dwa * dz / rb
        scratch[k, SC_KAPPA] = kappa
        scratch[k, SC_KAPPA_DX] = gkx
        scratch[k, SC_KAPPA_DY] = gky
        scratch[k, SC_DV_DKAPPA] = 0.0  # summed over the band nodes below


@numba.njit(cache=True, inline="always")
def band_links(q, qd, f, band_out, ib, k_band, c_band, l0, potential, p_diss, status):
    """Every link j -> j + 1 of the closed band chain: tension T = k (l - l0) + c dl/dt along the
    link, energy 0.5 k (l - l0)^2, dissipation c (dl/dt)^2. Returns the running sums, the status
    (BAD_NUMBER on a non-finite strain) and the largest strain |l - l0| / l0."""
    nb = band_out.shape[0]
    worst_strain = 0.0
    for j in range(nb):
        j2 = j + 1 if j + 1 < nb else 0
        dx = q[ib + 2 * j2] - q[ib + 2 * j]
        dy = q[ib + 2 * j2 + 1] - q[ib + 2 * j + 1]
        ln = math.sqrt(dx * dx + dy * dy)
        ex, ey = dx / ln, dy / ln
        dvx = qd[ib + 2 * j2] - qd[ib + 2 * j]
        dvy = qd[ib + 2 * j2 + 1] - qd[ib + 2 * j + 1]
        ld = dvx * ex + dvy * ey
        stretch = ln - l0
        tension = k_band * stretch + c_band * ld
        potential += 0.5 * k_band * stretch * stretch
        p_diss += c_band * ld * ld
        f[ib + 2 * j] += tension * ex
        f[ib + 2 * j + 1] += tension * ey
        f[ib + 2 * j2] -= tension * ex
        f[ib + 2 * j2 + 1] -= tension * ey
        band_out[j, B_TENSION] = tension
        strain = abs(stretch) / l0
        if not math.isfinite(strain):
            status = BAD_NUMBER
        elif strain > worst_strain:
            worst_strain = strain
    return potential, p_diss, status, worst_strain


@numba.njit(cache=True, inline="always")
def saddle_frame(bx, by, x, y, c, s, law):
    """Band node (bx, by) in the frame of a segment at (x, y) with direction (c, s): offset
    (rx, ry), coordinate sl along the saddle and yl outward, the support weight w(sl) (a smooth
    drop over 2 blend about each saddle end) and dw / dsl."""
    rx, ry = bx - x, by - y
    sl = rx * c + ry * s          # along the segment
    yl = rx * s - ry * c          # outward
    wx = (law.half + law.blend - abs(sl)) / (2.0 * law.blend)
    wgt, dw = smoothstep(wx)
    return rx, ry, sl, yl, wgt, dw * (-1.0 if sl > 0.0 else 1.0) / (2.0 * law.blend)


@numba.njit(cache=True, inline="always")
def crowned_saddle(kappa, sl, bh):
    """Height of the crowned saddle (a circle of curvature kappa through the band line at the
    saddle centre) at sl: y = h_b - kappa sl^2 / (1 + root), root = sqrt(1 - (kappa sl)^2), its
    slope dy/dsl, and root (for dy/dkappa = -sl^2 / (root (1 + root)))."""
    ks = kappa * sl
    root = math.sqrt(max(1.0 - ks * ks, 1e-12))
    return bh - kappa * sl * sl / (1.0 + root), -ks / root, root


@numba.njit(cache=True, inline="always")
def node_on_segment(k, rx, ry, sl, yl, wgt, dw, kappa, c, s, vx, vy, w, bvx, bvy, dvk, law,
                    potential, p_diss, n_tot, fr_tot, sl_tot, worst_pen, worst_idx, worst_kind):
    """A band node on segment k's saddle (pressed in: penalty with the support weight w,
    band-saddle friction mu_b) and under its ears (lifted beyond the play); (rx, ry, sl, yl,
    w, dw) from :func:`saddle_frame`, (vx, vy, w) the segment's velocity, (bvx, bvy) the
    node's. The weight's slope gives the along-saddle force -0.5 k dw pen^2 that keeps the
    support conservative. Returns the force on the node in the saddle frame (along, outward),
    dV/dkappa (dvk) with this node's share, and the running sums updated."""
    ysad, dysad, root = crowned_saddle(kappa, sl, law.bh)
    mvx, mvy = point_velocity(vx, vy, w, rx, ry)
    rvx, rvy = bvx - mvx, bvy - mvy
    rs_ = rvx * c + rvy * s
    ry_ = rvx * s - rvy * c
    fs = 0.0
    fyl = 0.0
    fn_sad = 0.0  # saddle normal force, for the implicit friction
    pen = ysad - yl
    if pen > 0.0:  # on the saddle
        pen_d = dysad * rs_ - ry_
        fn, f_el, energy, power = penalty(law.k_sad * wgt, law.c_sad * wgt, pen, pen_d,
                                          law.ramp_pen)
        potential += energy
        p_diss += power
        fs -= 0.5 * law.k_sad * dw * pen * pen + f_el * dysad
        fyl += fn
        # the crown follows the segment's place (in arc or strand): dV/dkappa
        dvk += f_el * (-sl * sl / (root * (1.0 + root)))
        fn_sad = fn
        if law.h <= 0.0:  # else with the node's end-of-step velocity (node_friction)
            sv = math.sqrt(rs_ * rs_ + law.v_eps2)
            ffr = -law.mu_b * fn * rs_ / sv  # regularised Coulomb along the saddle
            p_diss -= ffr * rs_
            fs += ffr
            fr_tot += ffr
            sl_tot += wgt * rs_
        n_tot += fn
        if wgt * pen > worst_pen:
            worst_pen = wgt * pen
            worst_idx = k
            worst_kind = KIND_SADDLE
    pen_e = yl - (ysad + law.ear)
    if pen_e > 0.0:  # under the ears
        if wgt * pen_e > worst_pen:
            worst_pen = wgt * pen_e
            worst_idx = k
            worst_kind = KIND_EAR
        pen_d = ry_ - dysad * rs_
        fn, f_el, energy, power = penalty(law.k_sad * wgt, law.c_sad * wgt, pen_e, pen_d,
                                          law.ramp_pen)
        potential += energy
        p_diss += power
        fs += -0.5 * law.k_sad * dw * pen_e * pen_e + f_el * dysad
        fyl -= fn
        dvk -= f_el * (-sl * sl / (root * (1.0 + root)))
    return (fs, fyl, dvk, potential, p_diss, n_tot, fr_tot, sl_tot, worst_pen, worst_idx,
            worst_kind, fn_sad, mvx * c + mvy * s)


@numba.njit(cache=True, inline="always")
def node_friction(f, i, bvx, bvy, law, nfr, k0, fn0, c0, s0, rx0, ry0, vt0, wg0, k1, fn1, c1,
                  s1, rx1, ry1, vt1, wg1, p_diss, fr_tot, sl_tot):
    """Band-saddle friction of one band node on its (one or two) saddles, computed with the
    node's own end-of-step velocity (issue 13, as :func:`multibody.kernel.wedge.flank_friction`
    for the flanks): v+ = v_p + (h / m) sum t_k f_k(t_k . v+ - vt_k), v_p = v + h F / m with F
    the node's other forces (links and saddle normals, already in f), vt_k the saddle's speed
    along its direction t_k, held over the step (a segment is ten band nodes heavy). v+
    minimises the convex 0.5 m |v - v_p|^2 + h sum mu_b N_k sqrt(u_k^2 + v_eps^2): Newton with
    backtracking, stable for any h mu_b N / (v_eps m). The reaction acts on each segment at
    the node; the power books the step's mean sliding speed. Scalars only (called per node)."""
    m = law.m_node
    h = law.h
    pvx = bvx + h * f[i] / m
    pvy = bvy + h * f[i + 1] / m
    vx, vy = bvx, bvy  # the start of the step: near v+ in a steady state
    a0 = h * law.mu_b * fn0
    a1 = h * law.mu_b * fn1 if nfr > 1 else 0.0
    u0 = vx * c0 + vy * s0 - vt0
    u1 = vx * c1 + vy * s1 - vt1
    e_old = (0.5 * m * ((vx - pvx) ** 2 + (vy - pvy) ** 2) + a0 * math.sqrt(u0 * u0 + law.v_eps2)
             + a1 * math.sqrt(u1 * u1 + law.v_eps2))
    iters = 0
    for _ in range(40):
        iters += 1
        sv0 = math.sqrt(u0 * u0 + law.v_eps2)
        sv1 = math.sqrt(u1 * u1 + law.v_eps2)
        g0 = a0 * u0 / sv0
        g1 = a1 * u1 / sv1
        gx = m * (vx - pvx) + g0 * c0 + g1 * c1
        gy = m * (vy - pvy) + g0 * s0 + g1 * s1
        k0_ = a0 * law.v_eps2 / (sv0 * sv0 * sv0)
        k1_ = a1 * law.v_eps2 / (sv1 * sv1 * sv1)
        hxx = m + k0_ * c0 * c0 + k1_ * c1 * c1
        hxy = k0_ * c0 * s0 + k1_ * c1 * s1
        hyy = m + k0_ * s0 * s0 + k1_ * s1 * s1
        det = hxx * hyy - hxy * hxy
        dx = -(hyy * gx - hxy * gy) / det
        dy = -(hxx * gy - hxy * gx) / det
        slope = gx * dx + gy * dy
        step = 1.0
        for _ls in range(30):
            nx, ny = vx + step * dx, vy + step * dy
            n0 = nx * c0 + ny * s0 - vt0
            n1 = nx * c1 + ny * s1 - vt1
            e_new = (0.5 * m * ((nx - pvx) ** 2 + (ny - pvy) ** 2)
                     + a0 * math.sqrt(n0 * n0 + law.v_eps2) + a1 * math.sqrt(n1 * n1 + law.v_eps2))
            if e_new <= e_old + 1e-4 * step * slope:
                break
            step *= 0.5
        vx, vy = vx + step * dx, vy + step * dy
        u0 = vx * c0 + vy * s0 - vt0
        u1 = vx * c1 + vy * s1 - vt1
        e_old = e_new
        # converged, or a full Newton step this small (the next correction ~ change^2 / v_eps)
        if step * (abs(dx) + abs(dy)) < (1e-2 if step == 1.0 else 1e-4) * math.sqrt(law.v_eps2):
            break
    # the forces at v+, booked at the step's mean sliding speed
    u00 = bvx * c0 + bvy * s0 - vt0
    u10 = bvx * c1 + bvy * s1 - vt1
    ff0 = -law.mu_b * fn0 * u0 / math.sqrt(u0 * u0 + law.v_eps2)
    ff1 = -law.mu_b * fn1 * u1 / math.sqrt(u1 * u1 + law.v_eps2) if nfr > 1 else 0.0
    p_diss -= ff0 * 0.5 * (u0 + u00) + ff1 * 0.5 * (u1 + u10)
    fr_tot += ff0 + ff1
    sl_tot += wg0 * u0 + (wg1 * u1 if nfr > 1 else 0.0)
    for kk in range(nfr):
        if kk == 0:
            ff, c, s, rx, ry, k = ff0, c0, s0, rx0, ry0, k0
        else:
            ff, c, s, rx, ry, k = ff1, c1, s1, rx1, ry1, k1
        fwx, fwy = ff * c, ff * s
        f[i] += fwx
        f[i + 1] += fwy
        f[3 * k] -= fwx
        f[3 * k + 1] -= fwy
        f[3 * k + 2] -= rx * fwy - ry * fwx
    return p_diss, fr_tot, sl_tot, iters


@numba.njit(cache=True, inline="always")
def saddle_forces(q, qd, f, hint, band_out, scratch, ib, law,
                  potential, p_diss, worst_pen, worst_idx, worst_kind):
    """Every band node j on the saddles under it: its hinted segment and the neighbour on the
    side the node lies (a node never spans more than two saddles), each through
    :func:`node_on_segment`; the reaction acts on the segment at the node. The hint moves to the
    segment of larger support weight. Writes the nodes' saddle columns and each segment's
    dV/dkappa. With a friction step (law.h > 0) the node's friction is implicit
    (:func:`node_friction`), taken once its saddle normals are in f. Returns the running sums
    and the friction's Newton iterations."""
    n = scratch.shape[0]
    iters = 0
    for j in range(band_out.shape[0]):
        bx, by = q[ib + 2 * j], q[ib + 2 * j + 1]
        bvx, bvy = qd[ib + 2 * j], qd[ib + 2 * j + 1]
        best_w = -1.0
        best_k = hint[j]
        n_tot = 0.0
        fr_tot = 0.0
        sl_tot = 0.0
        kh = hint[j]
        nfr = 0  # saddle contacts of this node for its implicit friction
        k0 = k1 = -1
        fn0 = fn1 = 0.0
        c0 = s0 = c1 = s1 = 0.0
        rx0 = ry0 = rx1 = ry1 = 0.0
        vt0 = vt1 = 0.0
        wg0 = wg1 = 0.0
        side = 1 if ((bx - q[3 * kh]) * scratch[kh, SC_COS]
                     + (by - q[3 * kh + 1]) * scratch[kh, SC_SIN]) > 0.0 else -1
        for off in range(2):
            k = (kh + off * side) % n
            c, s = scratch[k, SC_COS], scratch[k, SC_SIN]
            rx, ry, sl, yl, wgt, dw = saddle_frame(bx, by, q[3 * k], q[3 * k + 1], c, s, law)
            if wgt > best_w:
                best_w = wgt
                best_k = k
            if wgt <= 0.0:
                continue
            (fs, fyl, scratch[k, SC_DV_DKAPPA], potential, p_diss, n_tot, fr_tot, sl_tot,
             worst_pen, worst_idx, worst_kind, fn_sad, vt_seg) = node_on_segment(
                k, rx, ry, sl, yl, wgt, dw, scratch[k, SC_KAPPA], c, s, qd[3 * k],
                qd[3 * k + 1], qd[3 * k + 2], bvx, bvy, scratch[k, SC_DV_DKAPPA], law,
                potential, p_diss, n_tot, fr_tot, sl_tot, worst_pen, worst_idx, worst_kind)
            if fn_sad > 0.0 and law.h > 0.0:
                if nfr == 0:
                    k0, fn0, c0, s0, rx0, ry0, vt0, wg0 = k, fn_sad, c, s, rx, ry, vt_seg, wgt
                else:
                    k1, fn1, c1, s1, rx1, ry1, vt1, wg1 = k, fn_sad, c, s, rx, ry, vt_seg, wgt
                nfr += 1
            if fs == 0.0 and fyl == 0.0:
                continue
            # world force on the band node; the reaction acts on the segment at the node
            fwx = fs * c + fyl * s
            fwy = fs * s - fyl * c
            f[ib + 2 * j] += fwx
            f[ib + 2 * j + 1] += fwy
            f[3 * k] -= fwx
            f[3 * k + 1] -= fwy
            f[3 * k + 2] -= rx * fwy - ry * fwx
        if nfr > 0:  # the node's other forces are all in f
            p_diss, fr_tot, sl_tot, it = node_friction(
                f, ib + 2 * j, bvx, bvy, law, nfr, k0, fn0, c0, s0, rx0, ry0, vt0, wg0, k1, fn1,
                c1, s1, rx1, ry1, vt1, wg1, p_diss, fr_tot, sl_tot)
            iters += it
        hint[j] = best_k
        band_out[j, B_SADDLE_NORMAL] = n_tot
        band_out[j, B_SADDLE_FRICTION] = fr_tot
        band_out[j, B_SLIDE] = sl_tot
    return potential, p_diss, worst_pen, worst_idx, worst_kind, iters


@numba.njit(cache=True, inline="always")
def crown_forces(f, scratch, rrun_rate_p, rrun_rate_s):
    """The crown's dependence on the segment position: f -= dV/dkappa grad(kappa)
    (conservative). The crown also follows the running circles, but it is a device that gives a
    coarse segment's saddle the arc the band runs on, not a contact with the sheaves: its
    gradient by R_run is not applied to the sheaves (applied, it put the band's saddle load on
    them: 1.9 kN closing the secondary of a 60-segment belt at 1.3 x the slip limit). Fixed at
    the start state's circles instead, it pinned the belt radially (a segment outside its circle
    loses its crown: about 30 N back per 10 um), so the ratio could not move under a force
    step. The crown is a potential that moves with the running radii (rheonomic): the power it
    exchanges, sum dV/dkappa dkappa/dR_run dR_run/dt, is returned for the energy balance."""
    p_crown = 0.0
    for k in range(scratch.shape[0]):
        dvk = scratch[k, SC_DV_DKAPPA]
        if dvk != 0.0:
            f[3 * k] -= dvk * scratch[k, SC_KAPPA_DX]
            f[3 * k + 1] -= dvk * scratch[k, SC_KAPPA_DY]
            p_crown += dvk * (scratch[k, SC_KAPPA_DRUN_P] * rrun_rate_p
                              + scratch[k, SC_KAPPA_DRUN_P + 1] * rrun_rate_s)
    return p_crown
