"""The band chain's axial stiffness taken implicitly: a kick that no longer puts the band's axial
wave into the step (issue 13, solver.band_integration = "implicit").

Why: the band chain's axial wave (sqrt(EA / m') = 5.2 km/s over a link of a third of a segment
pitch) sets the explicit step, h < 2 / omega_max with omega_max = 2 sqrt(k / m), k = EA / l0:
7.5e-7 s at 72 segments, 3.7e-7 s at 156, so the cost grows as N^2, while the band's tension
profile along a wrap is quasi-static (its axial modes lie far above the belt's dynamics).

What: Newmark's average-acceleration rule (beta = 1/4, gamma = 1/2; Newmark 1959) on the links'
stiffness K and damping C only, the other forces explicit, written as the leapfrog the kernel
already takes for the band nodes (kernel.band_substeps with one substep): from

    M (y_{k+1} - 2 y_k + y_{k-1}) / h^2 = F(y_k) - K (beta y_{k+1} + (1 - 2 beta) y_k
                                                      + beta y_{k-1} - y_k)

the kick is w_{k+1/2} = w_{k-1/2} + h (M + gamma h C + beta h^2 K)^{-1} F(y_k, w): the forces
the kernel evaluates anyway, through the "modified mass" of the chain (the damping term by the
trapezoidal rule in the same way). K and C are the links' tangent stiffness at y_k:

    link j (node j -> j + 1, unit vector e, length l, tension T):
        K_j = (EA / l0) e e^T + max(T, 0) / l (I - e e^T),    C_j = c_band e e^T

  node j-1 ---- link j-1 ---- node j ---- link j ---- node j+1 ...  (closed: node nb-1 -- 0)
  A_jj = m I + S_{j-1} + S_j,   A_{j,j+1} = -S_j,   S_j = beta h^2 K_j + gamma h C_j

a cyclic block-tridiagonal system of 2 x 2 blocks, solved exactly in O(nb) (:func:`solve_chain`:
block Thomas with the last node as the border unknown).

Properties: for the linear chain the scheme is unconditionally stable (h^2 omega~^2 =
h^2 omega^2 / (1 + h^2 omega^2 / 4) < 4) and conserves the energy it was given (no numerical
damping); modes with h omega << 1 (the belt's dynamics, the tension profile along a wrap) move
by O((h omega)^2); a steady state is the same (F = 0 does not depend on the mass matrix). The
rest stays explicit: a band node on its saddle against the segment's recoil and the segments'
contacts set the stable step (multibody.simulate.band_step_limit, step_limits: 1.60e-6 s up to
the physical count, against the explicit chain's 7.5e-7 / 3.7e-7 s at 72 / 156 segments), and
"auto" takes an accuracy share of it (multibody.simulate.IMPLICIT_CHAIN_SAFETY: the implicit
friction's error, linear in the step, sets it). The band-saddle friction is computed
with the node's own mass (band.node_friction); the chain only makes a node's response heavier
(the eigenvalues of A^{-1} m lie in (0, 1]), so that implicit friction stays stable.
"""
from __future__ import annotations

import math

import numba

from multibody.kernel.slots import B_TENSION, P_BAND_NODE_MASS, P_C_BAND, P_K_BAND

NEWMARK_BETA = 0.25   # average acceleration (Newmark 1959): unconditionally stable, no damping
NEWMARK_GAMMA = 0.5   # second order; gamma > 1/2 would damp the high modes numerically

# columns of the work array (nb, W_COLUMNS) of :func:`solve_chain`
_G, _H, _Y, _P, _Q = 0, 4, 8, 10, 12
W_COLUMNS = 16


@numba.njit(cache=True, inline="always")
def _inv2(a, b, c, d):
    """Inverse of the 2 x 2 matrix [[a, b], [c, d]] as (a', b', c', d')."""
    det = a * d - b * c
    return d / det, -b / det, -c / det, a / det


@numba.njit(cache=True, inline="always")
def _link_block(q, band_out, ib, j, nb, k_band, c_band, h, tension_stiffness):
    """S_j = beta h^2 K_j + gamma h C_j of link j (node j -> j + 1) as (sxx, sxy, syy)."""
    j2 = j + 1 if j + 1 < nb else 0
    dx = q[ib + 2 * j2] - q[ib + 2 * j]
    dy = q[ib + 2 * j2 + 1] - q[ib + 2 * j + 1]
    ln = math.sqrt(dx * dx + dy * dy)
    ex, ey = dx / ln, dy / ln
    axial = NEWMARK_BETA * h * h * k_band + NEWMARK_GAMMA * h * c_band
    geo = 0.0
    if tension_stiffness:
        geo = NEWMARK_BETA * h * h * max(band_out[j, B_TENSION], 0.0) / ln
    return (axial * ex * ex + geo * (1.0 - ex * ex), (axial - geo) * ex * ey,
            axial * ey * ey + geo * (1.0 - ey * ey))


@numba.njit(cache=True)
def solve_chain(q, f, out, par, band_out, work, ib, h, tension_stiffness=True):
    """out[2 nb] = (m I + S)^{-1} f[ib : ib + 2 nb], the band nodes' accelerations of the
    implicit chain (module docstring) at positions q (kernel order), links' tensions from the
    last kernel call (band_out), step h. ``work`` is (nb, W_COLUMNS) scratch."""
    nb = band_out.shape[0]
    m = par[P_BAND_NODE_MASS]
    k_band, c_band = par[P_K_BAND], par[P_C_BAND]
    # S_{nb-1} (the closing link) and S_0
    lxx, lxy, lyy = _link_block(q, band_out, ib, nb - 1, nb, k_band, c_band, h, tension_stiffness)
    s_last = (lxx, lxy, lyy)
    pxx, pxy, pyy = lxx, lxy, lyy  # S_{j-1}
    # forward sweep over nodes 0 .. nb-2: x_j = y_j + G_j x_{j+1} + H_j x_{nb-1}
    gxx = gxy = gyx = gyy = 0.0   # G_{j-1}
    hxx = hxy = hyx = hyy = 0.0   # H_{j-1}
    yx = yy = 0.0                 # y_{j-1}
    for j in range(nb - 1):
        sxx, sxy, syy = _link_block(q, band_out, ib, j, nb, k_band, c_band, h, tension_stiffness)
        # D_j = A_jj - S_{j-1} G_{j-1}
        dxx = m + pxx + sxx - (pxx * gxx + pxy * gyx)
        dxy = pxy + sxy - (pxx * gxy + pxy * gyy)
        dyx = pxy + sxy - (pxy * gxx + pyy * gyx)
        dyy = m + pyy + syy - (pxy * gxy + pyy * gyy)
        ixx, ixy, iyx, iyy = _inv2(dxx, dxy, dyx, dyy)
        # rhs = f_j + S_{j-1} y_{j-1}
        rx = f[ib + 2 * j] + pxx * yx + pxy * yy
        ry = f[ib + 2 * j + 1] + pxy * yx + pyy * yy
        yx, yy = ixx * rx + ixy * ry, iyx * rx + iyy * ry
        # H_j = D_j^{-1} (S_{j-1} H_{j-1})  (j = 0: S_{nb-1}, the closing link); + S_j at nb-2
        if j == 0:
            axx, axy, ayx, ayy = pxx, pxy, pxy, pyy
        else:
            axx = pxx * hxx + pxy * hyx
            axy = pxx * hxy + pxy * hyy
            ayx = pxy * hxx + pyy * hyx
            ayy = pxy * hxy + pyy * hyy
        if j == nb - 2:
            axx += sxx
            axy += sxy
            ayx += sxy
            ayy += syy
            gxx = gxy = gyx = gyy = 0.0
        else:  # G_j = D_j^{-1} S_j
            gxx = ixx * sxx + ixy * sxy
            gxy = ixx * sxy + ixy * syy
            gyx = iyx * sxx + iyy * sxy
            gyy = iyx * sxy + iyy * syy
        hxx = ixx * axx + ixy * ayx
        hxy = ixx * axy + ixy * ayy
        hyx = iyx * axx + iyy * ayx
        hyy = iyx * axy + iyy * ayy
        w = work[j]
        w[_G], w[_G + 1], w[_G + 2], w[_G + 3] = gxx, gxy, gyx, gyy
        w[_H], w[_H + 1], w[_H + 2], w[_H + 3] = hxx, hxy, hyx, hyy
        w[_Y], w[_Y + 1] = yx, yy
        pxx, pxy, pyy = sxx, sxy, syy
    s_prev = (pxx, pxy, pyy)  # S_{nb-2}
    # backward: x_j = P_j + Q_j x_{nb-1}
    w = work[nb - 2]
    w[_P], w[_P + 1] = w[_Y], w[_Y + 1]
    for c in range(4):
        w[_Q + c] = w[_H + c]
    for j in range(nb - 3, -1, -1):
        w, wn = work[j], work[j + 1]
        w[_P] = w[_Y] + w[_G] * wn[_P] + w[_G + 1] * wn[_P + 1]
        w[_P + 1] = w[_Y + 1] + w[_G + 2] * wn[_P] + w[_G + 3] * wn[_P + 1]
        w[_Q] = w[_H] + w[_G] * wn[_Q] + w[_G + 1] * wn[_Q + 2]
        w[_Q + 1] = w[_H + 1] + w[_G] * wn[_Q + 1] + w[_G + 1] * wn[_Q + 3]
        w[_Q + 2] = w[_H + 2] + w[_G + 2] * wn[_Q] + w[_G + 3] * wn[_Q + 2]
        w[_Q + 3] = w[_H + 3] + w[_G + 2] * wn[_Q + 1] + w[_G + 3] * wn[_Q + 3]
    # the border node: (A - S_{nb-2} Q_{nb-2} - S_{nb-1} Q_0) x
    #                  = f + S_{nb-2} P_{nb-2} + S_{nb-1} P_0
    w0, wl = work[0], work[nb - 2]
    axx, axy, ayy = s_prev
    bxx, bxy, byy = s_last
    mxx = m + axx + bxx - (axx * wl[_Q] + axy * wl[_Q + 2]) - (bxx * w0[_Q] + bxy * w0[_Q + 2])
    mxy = (axy + bxy - (axx * wl[_Q + 1] + axy * wl[_Q + 3])
           - (bxx * w0[_Q + 1] + bxy * w0[_Q + 3]))
    myx = axy + bxy - (axy * wl[_Q] + ayy * wl[_Q + 2]) - (bxy * w0[_Q] + byy * w0[_Q + 2])
    myy = (m + ayy + byy - (axy * wl[_Q + 1] + ayy * wl[_Q + 3])
           - (bxy * w0[_Q + 1] + byy * w0[_Q + 3]))
    rx = (f[ib + 2 * (nb - 1)] + axx * wl[_P] + axy * wl[_P + 1] + bxx * w0[_P]
          + bxy * w0[_P + 1])
    ry = (f[ib + 2 * (nb - 1) + 1] + axy * wl[_P] + ayy * wl[_P + 1] + bxy * w0[_P]
          + byy * w0[_P + 1])
    ixx, ixy, iyx, iyy = _inv2(mxx, mxy, myx, myy)
    xl, yl = ixx * rx + ixy * ry, iyx * rx + iyy * ry
    out[2 * (nb - 1)] = xl
    out[2 * (nb - 1) + 1] = yl
    for j in range(nb - 1):
        w = work[j]
        out[2 * j] = w[_P] + w[_Q] * xl + w[_Q + 1] * yl
        out[2 * j + 1] = w[_P + 1] + w[_Q + 2] * xl + w[_Q + 3] * yl
