"""The band pack as a massless band whose material flows over the saddles (issue 13, deliver 1:
belt.band_model = "flow"): no band nodes, so the band's axial wave is not in the step.

Why: with band nodes (kernel.band), a node of a third of a pitch on its saddle and between two
stiff links sets the explicit step (7.5e-7 s at 72 segments, 3.7e-7 s at 156, 1.4e-7 s at 400:
cost ~ N^2), although the band's tension along a wrap is quasi-static: its axial wave crosses
the whole loop in 0.14 ms.

What (the band on the path, its material flowing through the saddles: Euler-Eytelwein's band
on a wrap, paper eq. 13-21, in discrete form, the band a 1-D Eulerian continuum over the
segments):

    saddle point P_k = x_k + h_b u_k on segment k (the band line, u_k outward), tangent t_k

        P_0 ----- span 0 ----- P_1 ----- span 1 ----- P_2 ...   (closed: span n-1 -> P_0)
            T_0, m_0, L_0          T_1, m_1, L_1
                    ^ w_1: material through saddle 1, from span 0 into span 1

- Path: span j is the Catmull-Rom curve from P_j to P_{j+1} (cubic Hermite with the tangents
  (P_{j+1} - P_{j-1}) / 2 and (P_{j+2} - P_j) / 2: C1 through the saddle points, its shape the
  points' own, so a segment's tilt does not bend the band; on a circular wrap its length is
  the arc's within 2e-5 at 0.2 rad a span, exact on a strand). Its length L_j(q) is a 3-point
  Gauss quadrature and its gradient that quadrature's exact derivative, so the band force on
  the segments, -T_j dL_j/dq, is conservative (tests/unit/test_band_flow.py). A first version
  with each segment's own direction as the tangent bent the band over tilted strand segments.
- Material: span j holds band of rest length m_j (the state, in ``flow``); its tension is
  T_j = EA (L_j - m_j) / m_j + (c l_0 / m_j) (dL_j/dt - dm_j/dt) (Hooke with the link damping
  of kernel.band per unit strain rate). Material moves through saddle k at the slip rate
  w_k (band relative to segment k, forward positive): dm_j/dt = w_j - w_{j+1}.
- Saddle k is massless band on the segment: T_k - T_{k-1} = F_k(w_k), the regularised Coulomb
  friction F_k = mu_b N_k w_k / sqrt(w_k^2 + v_eps^2) (the same law as kernel.band); the band's
  pressure N_k = max(0, (T_bar - m' v_k^2) beta_k), beta_k the band's turning at P_k, the sum
  over the spans through P_k of dL_j / dP_k . u_k, and m' v^2 the band's centrifugal share
  (paper eq. 13-21: the band mass rides on the segments, so the segments carry its inertia
  and the saddles see T - m' v^2). N_k takes the spans' tensions at the last call's slip
  rates (the Newton's start), so it lags the step's own friction by one step.
- Saddle support: the band presses the whole saddle, so a segment tilted by delta against the
  band's direction at its saddle point (that of P_{k+1} - P_{k-1}) is turned back by -k delta,
  V = k delta^2 / 2, k the band nodes' saddle support spread along the saddle (k_sad nodes
  l^2 / 12, multibody.parameters), its reaction on the neighbours' saddle points. Without it
  the segments rocked on the sheaves and the belt slipped 2.3 x the band nodes' at 0.8 x the
  slip limit (156 segments: 5.8 against 2.5 %); with it 2.42 %. A saturating version (the
  moment capped at N l / 3) broke the energy balance and slipped 65 % less at 0.4 x.
- Step (backward Euler in m, with each span's L at the new positions): the slip rates w solve
  r_k = T_k(w) - T_{k-1}(w) - F_k(w_k) = 0, the gradient of the convex
  Phi(w) = sum_j [a_j (w_j - w_{j+1})^2 / 2 - T0_j (w_j - w_{j+1})] + sum_k mu_b N_k
  sqrt(w_k^2 + v_eps^2), a_j = h EA / m_j + c l_0 / m_j: Newton with backtracking on Phi, each
  Newton step a cyclic tridiagonal solve (the last saddle bordered), O(n), 3-4 steps a call
  from the last call's slip rates. Stable for any h and any friction rate; the friction
  dissipates sum_k F_k w_k >= 0 and, with r = 0, sum_j T_j dL_j/dt = dV/dt + sum_k F_k w_k +
  sum_j c_j (dL_j/dt - dm_j/dt)^2 exactly.

Limits: the band is bilateral on the saddles (no lift under the ears: where the path would turn
outward the band pulls its segment out, as the ears would hold it); the band mass is lumped on
the segments at their pitch points (its 1.6 mm offset ignored); the band's bending stiffness is
left out, as in kernel.band. The segments' explicit step stays: a segment on a wrap is tied to
its neighbours by the span EA / p where the friction sticks (multibody.simulate.step_limits:
flow_band_step_limit, 5-6 x the band nodes' at 72-400 segments), and "auto" takes an accuracy
share of it (multibody.simulate.FLOW_STEP_SHARE).

Status: experimental (README "The flowing band"): on the physical belt it gives the band nodes'
slip within 3 % and their efficiency within 0.1 point at i = 1, 0.8 x, but slips 21 % more at
0.4 x, 42 % more at i = 2, 0.4 x and 24 % less at i = 2, 0.8 x, its band tension 2-13 % higher;
its reduced belts are refused (multibody.segment_limits).
"""
from __future__ import annotations

import math

import numba

from multibody.kernel.slots import (B_SADDLE_FRICTION, B_SADDLE_NORMAL, B_SLIDE, B_TENSION,
                                    BAD_NUMBER, FL_A, FL_BX, FL_BY, FL_DIAG, FL_DW, FL_G0X, FL_L,
                                    FL_LDOT, FL_MU_N, FL_R, FL_REST, FL_SLIP, FL_T0, FL_TENSION,
                                    FL_WORK_C, FL_WORK_Y, FL_WORK_Z, FL_X, FL_Y, P_BAND_C_MAT,
                                    P_BAND_EA, P_BAND_H, P_BAND_K_TILT, P_BAND_MPL, P_MU_B,
                                    P_V_EPS, SC_COS, SC_SIN)

_GAUSS_U = (0.5 - 0.5 * math.sqrt(0.6), 0.5, 0.5 + 0.5 * math.sqrt(0.6))
_GAUSS_W = (5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0)
NEWTON_MAX = 30          # Newton steps of the slip rates per call (converges in 1-3)
NEWTON_TOL = 1e-4        # converged: a Newton step below this x v_eps in every slip rate


@numba.njit(cache=True, inline="always")
def span_length(xm, ym, x0, y0, x1, y1, x2, y2):
    """Length of the Catmull-Rom span P0 -> P1 (end tangents (P1 - Pm) / 2 and (P2 - P0) / 2) by
    3-point Gauss quadrature, and its exact gradient by the four points: (L, dL/dPm, dL/dP0,
    dL/dP1, dL/dP2 as x, y pairs). c'(u) = sum_i b_i(u) P_i is linear in the points, so
    dL/dP_i = sum_g w_g b_i(u_g) c'(u_g) / |c'(u_g)|."""
    length = 0.0
    gmx = gmy = g0x = g0y = g1x = g1y = g2x = g2y = 0.0
    for g in range(3):
        u = _GAUSS_U[g]
        wg = _GAUSS_W[g]
        a01 = 6.0 * u * (1.0 - u)             # Hermite basis slopes: h01' = -h00'
        a10 = (3.0 * u - 1.0) * (u - 1.0)     # h10'
        a11 = u * (3.0 * u - 2.0)             # h11'
        bm = -0.5 * a10
        b0 = -a01 - 0.5 * a11
        b1 = a01 + 0.5 * a10
        b2 = 0.5 * a11
        cx = bm * xm + b0 * x0 + b1 * x1 + b2 * x2
        cy = bm * ym + b0 * y0 + b1 * y1 + b2 * y2
        sp = math.sqrt(cx * cx + cy * cy)
        length += wg * sp
        ex, ey = wg * cx / sp, wg * cy / sp
        gmx += bm * ex
        gmy += bm * ey
        g0x += b0 * ex
        g0y += b0 * ey
        g1x += b1 * ex
        g1y += b1 * ey
        g2x += b2 * ex
        g2y += b2 * ey
    return length, gmx, gmy, g0x, g0y, g1x, g1y, g2x, g2y


@numba.njit(cache=True, inline="always")
def span_geometry(q, qd, scratch, flow, bh):
    """The saddle points P_k = (x, y)_k + h_b u_k (FL_X, FL_Y), every span's length L_j through
    P_{j-1} .. P_{j+2}, its gradient by those four points (FL_G*), its rate dL_j/dt (the
    points move with their segments, dP/dt = v + h_b omega t) and each saddle's sum of
    gradients (FL_BX, FL_BY: the path's turning there)."""
    n = flow.shape[0]
    for k in range(n):
        c, s = scratch[k, SC_COS], scratch[k, SC_SIN]
        flow[k, FL_X] = q[3 * k] + bh * s
        flow[k, FL_Y] = q[3 * k + 1] - bh * c
        flow[k, FL_BX] = 0.0
        flow[k, FL_BY] = 0.0
    for j in range(n):
        rate = 0.0
        out = span_length(flow[(j - 1) % n, FL_X], flow[(j - 1) % n, FL_Y],
                          flow[j, FL_X], flow[j, FL_Y],
                          flow[(j + 1) % n, FL_X], flow[(j + 1) % n, FL_Y],
                          flow[(j + 2) % n, FL_X], flow[(j + 2) % n, FL_Y])
        flow[j, FL_L] = out[0]
        for i in range(4):
            k = (j - 1 + i) % n
            gx, gy = out[1 + 2 * i], out[2 + 2 * i]
            flow[j, FL_G0X + 2 * i] = gx
            flow[j, FL_G0X + 2 * i + 1] = gy
            flow[k, FL_BX] += gx
            flow[k, FL_BY] += gy
            w = qd[3 * k + 2] * bh
            rate += (gx * (qd[3 * k] + w * scratch[k, SC_COS])
                     + gy * (qd[3 * k + 1] + w * scratch[k, SC_SIN]))
        flow[j, FL_LDOT] = rate


@numba.njit(cache=True)
def place_band(q, scratch, flow, bh, strain):
    """The band's material at the start: each span's rest length, its path length at q (the
    segments' frames into ``scratch``, :func:`span_geometry`) unstrained by 1 + ``strain``
    (T0 / EA)."""
    for k in range(scratch.shape[0]):
        scratch[k, SC_COS] = math.cos(q[3 * k + 2])
        scratch[k, SC_SIN] = math.sin(q[3 * k + 2])
    span_geometry(q, q * 0.0, scratch, flow, bh)
    for j in range(flow.shape[0]):
        flow[j, FL_REST] = flow[j, FL_L] / (1.0 + strain)


@numba.njit(cache=True, inline="always")
def saddle_tilt(q, f, scratch, flow, bh, k_tilt, potential):
    """A segment tilted by delta against the band's direction at its saddle point (that of
    P_{k+1} - P_{k-1}, the Catmull-Rom tangent) is turned back by -k delta, V = k delta^2 / 2;
    the reaction turns the band on the neighbours' saddle points."""
    n = flow.shape[0]
    for k in range(n):
        kp = k + 1 if k + 1 < n else 0
        km = k - 1 if k > 0 else n - 1
        dx = flow[kp, FL_X] - flow[km, FL_X]
        dy = flow[kp, FL_Y] - flow[km, FL_Y]
        d2 = dx * dx + dy * dy
        delta = q[3 * k + 2] - math.atan2(dy, dx)
        delta = (delta + math.pi) % (2.0 * math.pi) - math.pi
        moment = k_tilt * delta
        potential += 0.5 * moment * delta
        f[3 * k + 2] -= moment
        gx, gy = moment * -dy / d2, moment * dx / d2  # -dV/dP_{k+1} = M dphi/dP_{k+1}
        f[3 * kp] += gx
        f[3 * kp + 1] += gy
        f[3 * kp + 2] += bh * (gx * scratch[kp, SC_COS] + gy * scratch[kp, SC_SIN])
        f[3 * km] -= gx
        f[3 * km + 1] -= gy
        f[3 * km + 2] -= bh * (gx * scratch[km, SC_COS] + gy * scratch[km, SC_SIN])
    return potential


@numba.njit(cache=True, inline="always")
def _evaluate(flow, col, v_eps2):
    """At the slip rates of column ``col``: Phi (returned), the residual r = -dPhi/dw into
    FL_R and the Newton matrix's diagonal d^2 Phi / dw_k^2 into FL_DIAG, in one pass. The
    diagonal carries (1 + 1e-9) on the springs: the band sliding round as a whole is held by
    friction alone, and without any (mu_b = 0) the floor keeps that mode where it is."""
    n = flow.shape[0]
    last = n - 1
    total = 0.0
    t_prev = flow[last, FL_T0] - flow[last, FL_A] * (flow[last, col] - flow[0, col])
    for k in range(n):
        k2 = k + 1 if k < last else 0
        w = flow[k, col]
        dm = w - flow[k2, col]
        a = flow[k, FL_A]
        t_k = flow[k, FL_T0] - a * dm
        sv = math.sqrt(w * w + v_eps2)
        mu_n = flow[k, FL_MU_N]
        total += (0.5 * a * dm - flow[k, FL_T0]) * dm + mu_n * sv
        flow[k, FL_R] = t_k - t_prev - mu_n * w / sv
        a_prev = flow[k - 1 if k > 0 else last, FL_A]
        flow[k, FL_DIAG] = (a_prev + a) * (1.0 + 1e-9) + mu_n * v_eps2 / (sv * sv * sv)
        t_prev = t_k
    return total


@numba.njit(cache=True, inline="always")
def _solve_cyclic(flow, n):
    """Solve A dw = r for the Newton step: A = -dr/dw, cyclic tridiagonal and symmetric,
    A_kk = FL_DIAG, A_{k,k+1} = A_{k+1,k} = -a_k (a_{n-1} couples saddle n-1 and 0); r in
    FL_R, dw into FL_DW. The last saddle is the border unknown: Thomas on saddles 0..n-2 for r
    and for the border column, then the border's own row."""
    last = n - 1
    # forward sweep over 0..n-2: right-hand sides y (r) and z (border column)
    for k in range(last):
        b = flow[k, FL_DIAG]
        z = -flow[last, FL_A] if k == 0 else 0.0
        if k == last - 1:
            z += -flow[last - 1, FL_A]
        y = flow[k, FL_R]
        if k > 0:
            lower = -flow[k - 1, FL_A]
            m = lower / flow[k - 1, FL_WORK_C]
            b -= m * (-flow[k - 1, FL_A])
            y -= m * flow[k - 1, FL_WORK_Y]
            z -= m * flow[k - 1, FL_WORK_Z]
        flow[k, FL_WORK_C] = b
        flow[k, FL_WORK_Y] = y
        flow[k, FL_WORK_Z] = z
    # back substitution
    for k in range(last - 1, -1, -1):
        y, z = flow[k, FL_WORK_Y], flow[k, FL_WORK_Z]
        if k < last - 1:
            y += flow[k, FL_A] * flow[k + 1, FL_WORK_Y]
            z += flow[k, FL_A] * flow[k + 1, FL_WORK_Z]
        flow[k, FL_WORK_Y] = y / flow[k, FL_WORK_C]
        flow[k, FL_WORK_Z] = z / flow[k, FL_WORK_C]
    # the border's row: -a_{n-1} w_0 - a_{n-2} w_{n-2} + diag w_{n-1} = r_{n-1}
    a_b, a_bm = flow[last, FL_A], flow[last - 1, FL_A]
    num = flow[last, FL_R] + a_b * flow[0, FL_WORK_Y] + a_bm * flow[last - 1, FL_WORK_Y]
    den = flow[last, FL_DIAG] + a_b * flow[0, FL_WORK_Z] + a_bm * flow[last - 1, FL_WORK_Z]
    w_last = num / den
    for k in range(last):
        flow[k, FL_DW] = flow[k, FL_WORK_Y] - flow[k, FL_WORK_Z] * w_last
    flow[last, FL_DW] = w_last


@numba.njit(cache=True, inline="always")
def flow_band_forces(q, qd, f, band_out, scratch, flow, par, h, potential, p_diss, status):
    """The flowing band of the module docstring at one call: span geometry, the saddles'
    pressure, the slip rates (implicit over the step h; h = 0, an evaluation outside the
    solver's steps, keeps the state and takes the tensions at w = 0), the span tensions and
    their forces -T_j dL_j/dq on the segments. Writes the state (FL_REST, FL_SLIP,
    FL_TENSION) and band_out per saddle / span. Returns (potential, p_diss, status,
    largest strain, Newton iterations)."""
    n = flow.shape[0]
    bh = par[P_BAND_H]
    ea = par[P_BAND_EA]
    c_mat = par[P_BAND_C_MAT]
    mpl = par[P_BAND_MPL]
    mu_b = par[P_MU_B]
    v_eps2 = par[P_V_EPS] * par[P_V_EPS]
    span_geometry(q, qd, scratch, flow, bh)
    # each span's tension at zero slip, T0_j, its slope a_j in the slip rates, and its tension
    # with the last call's slip rates (the Newton's start), for the pressure
    for j in range(n):
        j2 = j + 1 if j + 1 < n else 0
        m = flow[j, FL_REST]
        flow[j, FL_T0] = ea * (flow[j, FL_L] - m) / m + c_mat / m * flow[j, FL_LDOT]
        flow[j, FL_A] = (h * ea + c_mat) / m
        flow[j, FL_TENSION] = flow[j, FL_T0] - flow[j, FL_A] * (flow[j, FL_SLIP]
                                                                  - flow[j2, FL_SLIP])
    # each saddle's pressure from those tensions, friction capacity mu_b N
    for k in range(n):
        km = k - 1 if k > 0 else n - 1
        c, s = scratch[k, SC_COS], scratch[k, SC_SIN]
        beta = flow[k, FL_BX] * s - flow[k, FL_BY] * c  # turning: dL / dP_k . u_k
        vx, vy = qd[3 * k], qd[3 * k + 1]
        t_bar = 0.5 * (flow[km, FL_TENSION] + flow[k, FL_TENSION])
        normal = (t_bar - mpl * (vx * vx + vy * vy)) * beta
        flow[k, FL_MU_N] = mu_b * normal if normal > 0.0 else 0.0
        band_out[k, B_SADDLE_NORMAL] = normal if normal > 0.0 else 0.0
    iters = 0
    if h > 0.0:
        # Newton on Phi from the last call's slip rates (FL_SLIP), backtracking on Phi; each
        # trial point's pass gives the next Newton system too
        phi_old = _evaluate(flow, FL_SLIP, v_eps2)
        tol = NEWTON_TOL * math.sqrt(v_eps2)
        for _ in range(NEWTON_MAX):
            iters += 1
            _solve_cyclic(flow, n)  # the Newton step: Hessian(Phi) dw = r
            slope = 0.0  # dPhi . dw = -r . dw < 0
            biggest = 0.0
            for k in range(n):
                slope -= flow[k, FL_R] * flow[k, FL_DW]
                biggest = max(biggest, abs(flow[k, FL_DW]))
            if biggest < tol:  # converged: the last step, in full
                for k in range(n):
                    flow[k, FL_SLIP] += flow[k, FL_DW]
                break
            step = 1.0
            phi_new = phi_old
            for _ls in range(30):
                for k in range(n):
                    flow[k, FL_WORK_Z] = flow[k, FL_SLIP] + step * flow[k, FL_DW]
                phi_new = _evaluate(flow, FL_WORK_Z, v_eps2)
                if phi_new <= phi_old + 1e-4 * step * slope:
                    break
                step *= 0.5
            for k in range(n):
                flow[k, FL_SLIP] = flow[k, FL_WORK_Z]
            phi_old = phi_new
    else:
        for k in range(n):
            flow[k, FL_SLIP] = 0.0
    # tensions, the material's new rest lengths, forces and books
    worst_strain = 0.0
    for j in range(n):
        j2 = j + 1 if j + 1 < n else 0
        dmdt = flow[j, FL_SLIP] - flow[j2, FL_SLIP]
        tension = flow[j, FL_T0] - flow[j, FL_A] * dmdt
        m_new = flow[j, FL_REST] + h * dmdt
        m = flow[j, FL_REST]
        stretch = flow[j, FL_L] - m_new
        potential += 0.5 * ea / m * stretch * stretch
        rate = flow[j, FL_LDOT] - dmdt
        p_diss += c_mat / m * rate * rate
        flow[j, FL_REST] = m_new
        flow[j, FL_TENSION] = tension
        band_out[j, B_TENSION] = tension
        for i in range(4):  # -T_j dL_j/dq on the four segments its curve runs through
            k = (j - 1 + i) % n
            fx = -tension * flow[j, FL_G0X + 2 * i]
            fy = -tension * flow[j, FL_G0X + 2 * i + 1]
            f[3 * k] += fx
            f[3 * k + 1] += fy
            f[3 * k + 2] += bh * (fx * scratch[k, SC_COS] + fy * scratch[k, SC_SIN])
        strain = abs(stretch) / m_new
        if not math.isfinite(strain):
            status = BAD_NUMBER
        elif strain > worst_strain:
            worst_strain = strain
    if par[P_BAND_K_TILT] > 0.0:
        potential = saddle_tilt(q, f, scratch, flow, bh, par[P_BAND_K_TILT], potential)
    for k in range(n):
        w = flow[k, FL_SLIP]
        friction = flow[k, FL_MU_N] * w / math.sqrt(w * w + v_eps2)
        p_diss += friction * w
        band_out[k, B_SADDLE_FRICTION] = -friction  # on the band, along the running direction
        band_out[k, B_SLIDE] = w
    return potential, p_diss, status, worst_strain, iters
