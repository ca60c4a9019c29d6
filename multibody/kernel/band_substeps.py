"""The band nodes on their own substeps of the solver's step (issue 13).

Why: with the band nodes on the solver's step, the band chain's axial wave (sqrt(EA / m') =
5.2 km/s over a link of a third of a segment pitch) and a band node on its saddle set the
explicit step: 7.5e-7 s at 72 segments, 3.7e-7 s at 156, where the segments' own contacts
allow 7.3e-6 / 3.4e-6 s (faces) and 9.4e-6 s (wedge, any N) (docs/benchmarks.md). Here the
solver carries the segments, pulleys and drive on a step H, and the kernel carries the band
nodes (a tenth of a segment's mass each) through n whole substeps h = H / n of the same
symplectic scheme (leapfrog, as Exudyn's Velocity Verlet with the runner's pre-step) within
each of the solver's steps:

    segments and drive   x(t_{k-1} + s h) = x_{k-1} + (s / n) (x_k - x_{k-1})
                         (the solver's own drift over its step: x_k = x_{k-1} + H v_{k-1/2})
    band node j          y_s = y_{s-1} + h w_{s-1/2};   w_{s+1/2} = w_{s-1/2} + (h / m) F_j(s)

F_j: the node's links, its saddles and ears, its band-saddle friction with its end-of-substep
velocity (band.node_friction), against the segments where the solver's drift puts them. The
substeps of [t_{k-1}, t_k] run once the solver has reached t_k (the segments' end positions are
known, nothing is extrapolated); the last one is the ordinary kernel call at t_k
(assembly.belt_forces), which also gives the segments the band's reactions at t_k, as on the
single step. With n = 1 this is the single-step scheme.

Energy: the band's dissipation and the crowns' work on the groove motion of the substeps are
booked here, each over its substep, and folded by belt_forces into the step's mean powers; the
band's stored and kinetic energy are state functions, recorded at the samples.

Limits, measured (72 / 80 segments, i = 1 and 2, 0.4 and 0.8 x the slip limit, against the
single-step model at half its stable step; the note of issue 13): the segments take the band's
force once per solver step, at its end, while the band takes theirs substep by substep, and that
biases the belt by O(H). At i = 1, 0.4 x: two substeps band tension +4.3 %, thrust ratio
-3.9 %; three +6.5 / -6.9 %; four +7.9 / -9.8 %. Without load it shows as a steady drift from
the start: at four substeps both moveable sheaves close about 1.4 um more in 3 ms than with the
band on the solver's step, the segments ride 3 um further out and the band tension rises 100 N
more; four times the saddle damping leaves it (so it is not the nodes ringing on their
saddles).
multibody.simulate.MAX_BAND_SUBSTEPS = 2 keeps it within the 5 % the physics is held to.
Tried and lost:
- the segments' momentum along their direction made whole (they take the band's impulse of the
  step along t): no change;
- the band's mean force over the step (momentum exact): it lags by half a step, and a leapfrog
  oscillator under a lagged force grows (characteristic roots of product 1 + (H omega)^2 / 2);
  power balance -3 %;
- a C1 segment path for the band (the last step's acceleration carried on): it carries the
  sampled force's noise; slip +34 %;
- impulse multiple time stepping (r-RESPA: the segments in the fast loop with the band, the slow
  forces as impulses): the impulses reach the band chain's axial modes, which span 0 to
  2.7e6 rad/s, so some mode sits at H omega = pi for any H above 1.2e-6 s; band tension +20 %,
  power balance -2.1 % at four substeps.
"""
from __future__ import annotations

import math

import numba

from multibody.kernel.band import (band_links, crown_forces, frames_and_crowns, saddle_forces,
                                   saddle_law_of)
from multibody.kernel.slots import (A_BAND_SUB_CROWN, A_BAND_SUB_DISS, D_X_P, D_X_S, P_ALPHA,
                                    P_BAND_H, P_BAND_NODE_MASS, P_BAND_STEP, P_C_BAND,
                                    P_CENTER_DISTANCE, P_DELTA0_P, P_DELTA0_S, P_FRICTION_STEP,
                                    P_K_BAND, P_L0_BAND, P_RG0_P, P_RG0_S, P_SEG_LEN)
from multibody.kernel.wedge import groove


@numba.njit(cache=True)
def band_substeps(q_from, q_to, q, qd, f, par, hint, acc, seg_out, band_out, scratch):
    """The band nodes of ``q`` / ``qd`` (the kernel's coordinate order, multibody.kernel.slots)
    over one solver step H = par[P_FRICTION_STEP], from the segments and drive at ``q_from``
    (t_{k-1}) to ``q_to`` (t_k), in n = round(H / h) substeps, h = par[P_BAND_STEP].

    On entry the band part of q holds the nodes at t_{k-1} and of qd their velocity over the
    first substep. Substeps 1 .. n - 1 are made here (drift, forces, kick); on return the band
    has made its last drift, so q holds every coordinate at t_k (the others = q_to), qd the
    band's velocity over its last substep and the others' drift velocity (x_k - x_{k-1}) / H.
    The caller evaluates belt_forces at t_k and gives the band its kick of h. Books the band's
    dissipation and the crowns' work of these substeps in acc. The arrays after qd are the
    kernel's buffers (multibody.kernel.slots.KernelBuffers: call as
    ``band_substeps(q_from, q_to, q, qd, *buffers)``); f is work space, seg_out untouched.
    Returns n."""
    n, nb = scratch.shape[0], band_out.shape[0]
    ib = 3 * n
    ip = ib + 2 * nb
    n_all = q.shape[0]
    h_step = par[P_FRICTION_STEP]
    h = par[P_BAND_STEP]
    n_sub = max(1, int(round(h_step / h)))
    for i in range(ib):
        qd[i] = (q_to[i] - q_from[i]) / h_step
    for i in range(ip, n_all):
        qd[i] = (q_to[i] - q_from[i]) / h_step
    ta = math.tan(par[P_ALPHA])
    seg_len = par[P_SEG_LEN]
    cx = (0.0, par[P_CENTER_DISTANCE])
    m_node = par[P_BAND_NODE_MASS]
    law = saddle_law_of(par, h)
    e_diss = 0.0
    e_crown = 0.0
    for s in range(1, n_sub):
        frac = s / n_sub
        for i in range(ib):
            q[i] = q_from[i] + frac * (q_to[i] - q_from[i])
        for i in range(ip, n_all):
            q[i] = q_from[i] + frac * (q_to[i] - q_from[i])
        for i in range(ib, ip):
            q[i] += h * qd[i]
        for i in range(n_all):
            f[i] = 0.0
        _, rgd_p, rrun_p = groove(par[P_RG0_P], par[P_DELTA0_P], q[ip + D_X_P], qd[ip + D_X_P],
                                  ta)
        _, rgd_s, rrun_s = groove(par[P_RG0_S], par[P_DELTA0_S], q[ip + D_X_S], qd[ip + D_X_S],
                                  ta)
        frames_and_crowns(q, scratch, seg_len, par[P_BAND_H], (rrun_p, rrun_s), cx)
        _, p_diss, _, _ = band_links(q, qd, f, band_out, ib, par[P_K_BAND], par[P_C_BAND],
                                     par[P_L0_BAND], 0.0, 0.0, 0)
        _, p_diss, _, _, _, _ = saddle_forces(q, qd, f, hint, band_out, scratch, ib, law, 0.0,
                                              p_diss, 0.0, -1, 0)
        e_diss += p_diss * h
        e_crown += crown_forces(f, scratch, rgd_p, rgd_s) * h
        for i in range(ib, ip):
            qd[i] += h * f[i] / m_node
    for i in range(ib):
        q[i] = q_to[i]
    for i in range(ip, n_all):
        q[i] = q_to[i]
    for i in range(ib, ip):
        q[i] += h * qd[i]
    acc[A_BAND_SUB_DISS] += e_diss
    acc[A_BAND_SUB_CROWN] += e_crown
    return n_sub


@numba.njit(cache=True)
def catch_up(q_solver, v_half, q_from, q_to, q, qd, f, par, hint, acc, seg_out, band_out,
             scratch, flow, first):
    """The kernel's full state at the solver's new step boundary (multibody.simulate's
    pre-step): the band moved over the step just made (:func:`band_substeps`, the segments and
    drive on the solver's drift from ``q_from``), then the solver's coordinates ``q_solver``
    and half-step velocities ``v_half`` (the kernel's order without the band nodes) as they
    are; q_from takes the new boundary. The buffers are the kernel's (``*buffers``; ``flow``,
    the flowing band's, is empty here: band nodes only)."""
    ib = 3 * scratch.shape[0]
    ip = ib + 2 * band_out.shape[0]
    n_all = q.shape[0]
    for i in range(ib):
        q_to[i] = q_solver[i]
    for i in range(ip, n_all):
        q_to[i] = q_solver[i - ip + ib]
    if not first:
        band_substeps(q_from, q_to, q, qd, f, par, hint, acc, seg_out, band_out, scratch)
    for i in range(n_all):
        q_from[i] = q_to[i]
    for i in range(ib):
        q[i] = q_solver[i]
        qd[i] = v_half[i]
    for i in range(ip, n_all):
        q[i] = q_solver[i - ip + ib]
        qd[i] = v_half[i - ip + ib]


@numba.njit(cache=True)
def band_kick(f, band_accel, qd, ib, dt, f_solver, inverse_mass, accel, v_half, v_new, h):
    """After the kernel's call at the step boundary: the band nodes' kick qd += dt band_accel
    (band_accel in the band's order, from ``ib`` in the kernel's), the solver's share of the
    forces f (the kernel's order without the band nodes) into f_solver, its accelerations
    f_solver * inverse_mass and the completed half-kick v_new = v_half + h / 2 accel."""
    nb2 = band_accel.shape[0]
    for i in range(nb2):
        qd[ib + i] += dt * band_accel[i]
    for i in range(ib):
        f_solver[i] = f[i]
    for i in range(ib + nb2, f.shape[0]):
        f_solver[i - nb2] = f[i]
    half = 0.5 * h
    for i in range(f_solver.shape[0]):
        accel[i] = f_solver[i] * inverse_mass[i]
        v_new[i] = v_half[i] + half * accel[i]
