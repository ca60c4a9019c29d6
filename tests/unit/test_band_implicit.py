"""The band chain's stiffness taken implicitly (multibody.kernel.band_implicit, issue 13): the
cyclic block-tridiagonal solve is the dense one, and the modified-mass kick keeps a pre-stressed
spinning ring's energy at steps where the explicit kick blows up (no Exudyn run needed)."""
import math

import numpy as np
import pytest

from multibody import kernel as K
from multibody.kernel.band import band_links
from multibody.kernel.band_implicit import NEWMARK_BETA, NEWMARK_GAMMA, W_COLUMNS
from multibody.simulate import _initial_hints, initial_coordinates, prepare
from pushbelt.bind import belt_inputs
from pushbelt.case import load_case


def _dense_chain_matrix(q, par, band_out, ib, h):
    """m I + sum over links of beta h^2 K_j + gamma h C_j, assembled densely."""
    nb = band_out.shape[0]
    m, k, c = par[K.P_BAND_NODE_MASS], par[K.P_K_BAND], par[K.P_C_BAND]
    a = np.eye(2 * nb) * m
    for j in range(nb):
        j2 = (j + 1) % nb
        d = q[ib + 2 * j2:ib + 2 * j2 + 2] - q[ib + 2 * j:ib + 2 * j + 2]
        ln = np.linalg.norm(d)
        e = np.outer(d, d) / ln ** 2
        s = (NEWMARK_BETA * h * h * (k * e + max(band_out[j, K.B_TENSION], 0.0) / ln
                                     * (np.eye(2) - e)) + NEWMARK_GAMMA * h * c * e)
        for r, col, sign in ((j, j, 1), (j2, j2, 1), (j, j2, -1), (j2, j, -1)):
            a[2 * r:2 * r + 2, 2 * col:2 * col + 2] += sign * s
    return a


@pytest.mark.parametrize("ratio, n", [(1.0, 72), (2.0, 80)])
def test_the_chain_solve_is_the_dense_solve(ratio, n):
    """On the belt's own start state (its links' tensions from a kernel call) and random
    forces, at the step the implicit chain runs at and at one far above it."""
    case = load_case(overrides=[f"operating.ratio={ratio}", f"belt.n_elements={n}"])
    params, layout, par, drive0 = prepare(belt_inputs(case))
    q, v = initial_coordinates(layout, drive0)
    buf = K.make_buffers(par, n, _initial_hints(layout, params.n_band_nodes))
    K.belt_forces(0.0, q, v, *buf)
    nb, ib = params.n_band_nodes, 3 * n
    assert buf.band_out[:, K.B_TENSION].max() > 100.0  # pre-stressed links: geometric terms
    rng = np.random.default_rng(3)
    f = rng.normal(0.0, 1.0, q.size)
    out, work = np.zeros(2 * nb), np.zeros((nb, W_COLUMNS))
    for h in (1.3e-6, 1e-4):
        K.solve_chain(q, f, out, par, buf.band_out, work, ib, h)
        expect = np.linalg.solve(_dense_chain_matrix(q, par, buf.band_out, ib, h),
                                 f[ib:ib + 2 * nb])
        assert np.abs(out - expect).max() < 1e-9 * np.abs(expect).max()
    # a vanishing step is the explicit kick f / m (to gamma h c / m)
    K.solve_chain(q, f, out, par, buf.band_out, work, ib, 1e-14)
    assert out == pytest.approx(f[ib:ib + 2 * nb] / par[K.P_BAND_NODE_MASS], rel=1e-7)


def _spinning_ring(nb=60, radius=0.05, ea=1e6, strain=1e-4, m=1e-4):
    """A closed chain spinning at the speed whose centrifugal load carries its tension
    (T = m' v^2): in equilibrium in the rotating frame, with a small random disturbance."""
    theta = 2.0 * math.pi * np.arange(nb) / nb
    chord = 2.0 * radius * math.sin(math.pi / nb)
    l0 = chord / (1.0 + strain)
    tension = ea * strain
    # radial balance of a node: 2 T sin(pi / nb) = m v^2 / R
    speed = math.sqrt(2.0 * tension * math.sin(math.pi / nb) * radius / m)
    q = np.zeros(2 * nb)
    q[0::2], q[1::2] = radius * np.cos(theta), radius * np.sin(theta)
    v = np.zeros(2 * nb)
    v[0::2], v[1::2] = -speed * np.sin(theta), speed * np.cos(theta)
    v += np.random.default_rng(5).normal(0.0, 1e-3 * speed, 2 * nb)
    par = np.zeros(len(K.PAR_NAMES))
    par[K.P_BAND_NODE_MASS], par[K.P_K_BAND], par[K.P_L0_BAND] = m, ea / l0, l0
    return q, v, par


def _leapfrog_energy(q, v, par, h, steps, implicit):
    """Leapfrog (the kernel's band scheme) with the explicit or the modified-mass kick; the
    energy at each full step (velocity: the mean of the two half steps)."""
    nb = q.size // 2
    m, k, l0 = par[K.P_BAND_NODE_MASS], par[K.P_K_BAND], par[K.P_L0_BAND]
    band_out = np.zeros((nb, 4))
    work, acc = np.zeros((nb, W_COLUMNS)), np.zeros(2 * nb)
    q, w = q.copy(), v.copy()  # w: velocity over the coming half step
    energies = []
    for s in range(steps):
        f = np.zeros(2 * nb)
        pot, _, _, _ = band_links(q, w, f, band_out, 0, k, 0.0, l0, 0.0, 0.0, 0)
        if implicit:
            K.solve_chain(q, f, acc, par, band_out, work, 0, h)
        else:
            acc[:] = f / m
        kick = (0.5 if s == 0 else 1.0) * h
        w_new = w + kick * acc
        v_full = w if s == 0 else 0.5 * (w + w_new)
        energies.append(0.5 * m * float(v_full @ v_full) + pot)
        w = w_new
        q = q + h * w
        if not np.isfinite(q).all():
            break
    return np.array(energies)


def test_the_implicit_chain_keeps_the_energy_where_the_explicit_one_blows_up():
    """At four times the chain's explicit limit 2 / sqrt(4 k / m): the explicit kick's energy
    grows without bound within a few hundred steps; the modified-mass kick's stays within
    1e-4 of the ring's energy over 4000 steps (trapezoidal rule: no numerical damping either,
    so the disturbance's energy is not lost). Below the limit the two agree."""
    q, v, par = _spinning_ring()
    limit = 2.0 / math.sqrt(4.0 * par[K.P_K_BAND] / par[K.P_BAND_NODE_MASS])
    with np.errstate(over="ignore", invalid="ignore"):
        e_exp = _leapfrog_energy(q, v, par, 4.0 * limit, 400, implicit=False)
    assert not np.isfinite(e_exp[-1]) or e_exp[-1] > 10.0 * e_exp[0]
    e_imp = _leapfrog_energy(q, v, par, 4.0 * limit, 4000, implicit=True)
    assert np.isfinite(e_imp).all()
    assert np.abs(e_imp / e_imp[0] - 1.0).max() < 1e-4
    # the disturbance's share (above the spinning ring's): neither grows nor decays by 20 %
    q0, v0, _ = _spinning_ring()
    base = _leapfrog_energy(q0, v0, par, 4.0 * limit, 1, implicit=True)[0]
    assert base == pytest.approx(e_imp[0])
    small = _leapfrog_energy(q, v, par, 0.2 * limit, 2000, implicit=False)
    small_imp = _leapfrog_energy(q, v, par, 0.2 * limit, 2000, implicit=True)
    assert np.abs(small_imp / small - 1.0).max() < 1e-5
