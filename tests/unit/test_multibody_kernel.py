"""The compiled belt kernel: forces are the gradient of its potential, momentum is balanced,
and the start state is the equilibrium the layout intends (no Exudyn run needed)."""
import numpy as np
import pytest
from kernel_checks import assert_forces_are_the_gradient, crown_share

from multibody import kernel as K
from multibody.simulate import _initial_hints, initial_coordinates, prepare
from pushbelt.bind import belt_inputs
from pushbelt.case import load_case


def _state(overrides=()):
    case = load_case(overrides=list(overrides))
    params, layout, par, drive0 = prepare(belt_inputs(case))
    q, v = initial_coordinates(layout, drive0)
    return case, params, layout, par, q, v, _initial_hints(layout, params.n_band_nodes)


def _eval(par, q, v, n, nb, hint, t=0.0):
    buf = K.make_buffers(par, n, hint)
    K.belt_forces(t, q, v, *buf)
    return buf.f, buf.acc, buf.seg_out, buf.band_out


def _conservative(par):
    """Switch off every velocity-dependent and external force, keep the elastic laws."""
    par = par.copy()
    for name in ("mu", "mu_b", "c_w", "c_e", "c_sad", "c_band", "servo_k", "servo_d",
                 "shaft_d_p", "shaft_d_s", "load_torque", "clamp_s", "clamp_p_ff", "ctrl_k",
                 "ctrl_i", "sheave_damping", "motor_slope"):
        par[K.P[name]] = 0.0
    par[K.P["mu"]] = 1e-12
    return par


@pytest.mark.parametrize("ratio, n", [(1.0, 72), (2.0, 90)])
def test_forces_are_the_gradient_of_the_potential(ratio, n):
    """f = -dV/dq by central differences at a perturbed state, transitions included: the
    contact laws conserve energy (a wrong sign or a missing term fails this)."""
    case, params, layout, par, q, v, hint = _state([f"operating.ratio={ratio}",
                                                   f"belt.n_elements={n}"])
    par = _conservative(par)
    rng = np.random.default_rng(1)
    nseg, nb = params.n_segments, params.n_band_nodes
    q = q.copy()
    q[:3 * nseg] += rng.normal(0.0, 2e-6, 3 * nseg) * np.tile([1.0, 1.0, 50.0], nseg)
    q[3 * nseg:3 * nseg + 2 * nb] += rng.normal(0.0, 1e-6, 2 * nb)
    zero = np.zeros_like(v)
    f, acc, _, _ = _eval(par, q, zero, nseg, nb, hint)
    # the crowns follow the running circles without loading the sheaves (band.crown_forces):
    # the sheave travels miss exactly that share of -dV/dx
    unapplied = crown_share(par, q, zero, nseg, hint, params.half_wedge_angle)
    # check many coordinates: segments near the transitions and in the arcs, band nodes
    idx = list(range(0, 3 * nseg)) + list(range(3 * nseg, 3 * nseg + 2 * nb, 7))
    sheaves = [q.size - K.N_DRIVE + K.D_X_P, q.size - K.N_DRIVE + K.D_X_S]
    idx += sheaves
    assert max(abs(u) for u in unapplied) > 1e-3  # the crowns do depend on the sheave travel
    assert_forces_are_the_gradient(
        f, q, idx, lambda qq: _eval(par, qq, zero, nseg, nb, hint)[1][K.A_POTENTIAL],
        lambda i: 1e-9 if (i < 3 * nseg and i % 3 == 2) else 1e-10,
        dict(zip(sheaves, unapplied)))


def test_the_crowns_work_on_a_moving_groove_is_booked():
    """With only the sheaves moving (velocities v_x, every other velocity 0, no clamping), the
    stored energy changes at dV/dt = -f_x . v_x + P_crown: the kernel books P_crown (the crowns'
    rheonomic power) with the clamping power, so the energy balance closes."""
    case, params, layout, par, q, v, hint = _state()
    par = _conservative(par)
    # flank points at the pitch point's place: the tangent-point reference shift (a device too,
    # whose dependence on the running radii through the tangent points is neither applied nor
    # booked: a few N on the sheaves) is then zero, so only the crowns' share is left
    par[K.P_FLANK_X] = 0.0
    n, nb = params.n_segments, params.n_band_nodes
    ix = [q.size - K.N_DRIVE + K.D_X_P, q.size - K.N_DRIVE + K.D_X_S]
    vel = np.zeros_like(v)
    vel[ix[0]], vel[ix[1]] = 1e-3, -2e-3
    f, acc, _, _ = _eval(par, q, vel, n, nb, hint)
    assert acc[K.A_CLAMP_P] == 0.0 and acc[K.A_CLAMP_S] == 0.0
    dt = 1e-7
    vp = _eval(par, q + dt * vel, np.zeros_like(v), n, nb, hint)[1][K.A_POTENTIAL]
    vm = _eval(par, q - dt * vel, np.zeros_like(v), n, nb, hint)[1][K.A_POTENTIAL]
    dv_dt = (vp - vm) / (2 * dt)
    applied = sum(f[i] * vel[i] for i in ix)
    p_crown = acc[K.A_POWER_CLAMP]
    assert abs(p_crown) > 1e-4  # the crowns do exchange work with a moving groove
    assert p_crown == pytest.approx(dv_dt + applied, rel=2e-3, abs=1e-6)


def test_internal_forces_balance_momentum():
    """Away from the pulleys (a belt lifted off both) the contact forces sum to zero."""
    case, params, layout, par, q, v, hint = _state()
    par = _conservative(par)
    q = q.copy()
    q[-K.N_DRIVE + K.D_X_P] = q[-K.N_DRIVE + K.D_X_S] = -0.2  # both sheaves wide open: no wedge
    f, _, _, _ = _eval(par, q, v * 0, params.n_segments, params.n_band_nodes, hint)
    n = params.n_segments
    fx = f[0:3 * n:3].sum() + f[3 * n:-K.N_DRIVE:2].sum()
    fy = f[1:3 * n:3].sum() + f[3 * n + 1:-K.N_DRIVE:2].sum()
    assert abs(fx) < 1e-6 * np.abs(f).max() and abs(fy) < 1e-6 * np.abs(f).max()


@pytest.mark.parametrize("ratio, n", [
    (1.0, 72), (2.0, 90),
    pytest.param(0.8, 60, marks=pytest.mark.xfail(strict=False, reason=(
        "issue 12: with the wedge stiffness per segment r k (2.6 x 5e8) the t = 0 primary "
        "reaction at i = 0.8 is 0.79 of the clamp, not beta_p / beta_s = 1.06 (0.96 with the "
        "per-segment values); the runs start and settle (docs/reduction.md), the start state "
        "needs a look")))])
def test_start_state_is_in_equilibrium(ratio, n):
    """At t = 0 the wedge reactions equal the clamping forces, nothing penetrates beyond the
    placed pre-load, and the band tension is the no-load tension of the clamp (ERRATA)."""
    case, params, layout, par, q, v, hint = _state([f"operating.ratio={ratio}",
                                                   f"belt.n_elements={n}"])
    f, acc, seg, band = _eval(par, q, v, params.n_segments, params.n_band_nodes, hint)
    assert acc[K.A_STATUS] == K.OK
    assert acc[K.A_AXIAL_S] == pytest.approx(case.operating.clamp_secondary, rel=1e-9)
    assert acc[K.A_AXIAL_P] == pytest.approx(par[K.P_CLAMP_P_FF], rel=1e-9)
    # every packed arc segment carries the same wedge load; the no-load thrust ratio
    # beta_p / beta_s holds within 10 % (the segments straddling a tangent point carry a
    # little extra at t = 0, unsupported by the straight band above them)
    for col in (K.S_WEDGE_P, K.S_WEDGE_S):
        loads = seg[:, col][seg[:, col] > 0]
        typical = np.median(loads)
        arc = loads[np.abs(loads - typical) < 1e-3 * typical]
        assert len(arc) >= len(loads) - 2
    beta_p, beta_s = layout.wraps
    assert acc[K.A_AXIAL_P] / acc[K.A_AXIAL_S] == pytest.approx(beta_p / beta_s, rel=0.1)
    # the band presses the saddles with its tension over the wraps, (T - m'v^2) (beta_p + beta_s)
    pressure = (band[:, K.B_TENSION].mean()
                - params.band_mass_per_length * layout.band_speed ** 2) * sum(layout.wraps)
    assert band[:, K.B_SADDLE_NORMAL].sum() == pytest.approx(pressure, rel=0.05)
    tension = band[:, K.B_TENSION]
    assert np.ptp(tension) < 0.05 * tension.mean()  # arcs' links are pressed into the saddles
    assert tension.mean() == pytest.approx(layout.tension0, rel=0.05)
    # faces touch (or hold the placed gaps), no segment pushed into its neighbour
    assert seg[:, K.S_GAP].min() > -1e-9
    assert np.clip(seg[:, K.S_GAP], 0, None).sum() == pytest.approx(case.belt.total_clearance,
                                                                    rel=1e-6)


def test_slot_tables_are_generated_from_the_slot_constants():
    """Every name table lists its constants in slot order, so a name and its number agree."""
    for table, prefix in ((K.PAR_NAMES, "P_"), (K.ACC_NAMES, "A_"), (K.SEG_COLS, "S_"),
                          (K.BAND_COLS, "B_"), (K.SCRATCH_COLS, "SC_")):
        for i, name in enumerate(table):
            assert getattr(K, prefix + name.upper()) == i
    assert K.P["clamp_p_ext"] == K.P_CLAMP_P_EXT and K.A["clamp_p_des"] == K.A_CLAMP_P_DES
    buf = K.make_buffers(K.make_par(seg_len=0.01), 5, np.arange(10))
    assert buf.f.shape == (3 * 5 + 2 * 10 + K.N_DRIVE,) and buf.par[K.P_SEG_LEN] == 0.01
    assert buf.scratch.shape == (5, len(K.SCRATCH_COLS)) and buf.band_out.shape == (10, 4)


def test_a_changed_law_module_flushes_the_compiled_kernel(tmp_path):
    """numba's cache watches only assembly.py: a stamp of every kernel source flushes it when
    an inlined law changed, and only then."""
    from multibody.kernel import _refresh_stale_cache

    stamp, flushed = tmp_path / "stamp", []
    stamp.write_text("sources of an older kernel")
    assert _refresh_stale_cache(stamp, lambda: flushed.append(1)) is True and flushed == [1]
    assert _refresh_stale_cache(stamp, lambda: flushed.append(1)) is False and flushed == [1]


@pytest.mark.parametrize("ratio, n", [(1.0, 72), (2.0, 90), (1.0, 156)])
def test_only_the_wedge_loads_the_sheaves(ratio, n):
    """The moveable sheaves feel the elements' flanks and their clamping, nothing else: with the
    wedge switched off, the axial force on each sheave is exactly its clamping force (the band's
    saddle load, the faces and the crowns put none on it; a crown that followed the sheave
    travel once put 1.9 kN there, so the belt carried more than the slip limit)."""
    case, params, layout, par, q, v, hint = _state([f"operating.ratio={ratio}",
                                                    f"belt.n_elements={n}"])
    par = par.copy()
    par[K.P_K_W] = 0.0
    par[K.P_C_W] = 0.0
    v = v.copy()
    v[-K.N_DRIVE + K.D_X_P] = v[-K.N_DRIVE + K.D_X_S] = 0.0  # sheaves at rest: no damping
    f, acc, _, band_out = _eval(par, q, v, params.n_segments, params.n_band_nodes, hint)
    assert float(np.abs(band_out[:, K.B_SADDLE_NORMAL]).sum()) > 1e3  # the band does press
    assert f[q.size - K.N_DRIVE + K.D_X_S] == pytest.approx(par[K.P_CLAMP_S], rel=1e-12)
    assert f[q.size - K.N_DRIVE + K.D_X_P] == pytest.approx(acc[K.A_CLAMP_P], rel=1e-12)


def _friction_state(h):
    """The default belt at t = 0 with sliding: every segment 0.02 m/s and 0.5 rad/s off its
    start velocity (so the flanks and saddles slide a little), friction step h."""
    case, params, layout, par, q, v, hint = _state()
    par = par.copy()
    par[K.P_FRICTION_STEP] = h
    rng = np.random.default_rng(3)
    n = params.n_segments
    v = v.copy()
    v[:3 * n] += rng.normal(0.0, 1.0, 3 * n) * np.tile([0.02, 0.02, 0.5], n)
    return params, par, q, v, hint


def test_implicit_friction_tends_to_the_explicit_law_as_the_step_vanishes():
    """Friction with the end-of-step velocity (issue 13) is the explicit regularised Coulomb
    law evaluated a step later: as h -> 0 the forces and the dissipated power agree."""
    params, par, q, v, hint = _friction_state(0.0)
    n, nb = params.n_segments, params.n_band_nodes
    f0, acc0, seg0, band0 = (x.copy() for x in _eval(par, q, v, n, nb, hint))
    for h, tol in ((1e-9, 2e-3), (1e-10, 2e-4)):
        par[K.P_FRICTION_STEP] = h
        f1, acc1, seg1, band1 = _eval(par, q, v, n, nb, hint)
        scale = np.abs(f0).max()
        assert np.abs(f1 - f0).max() < tol * scale
        assert acc1[K.A_POWER_DISS] == pytest.approx(acc0[K.A_POWER_DISS], rel=tol)
        assert acc1[K.A_TORQUE_BELT_P] == pytest.approx(acc0[K.A_TORQUE_BELT_P], rel=tol,
                                                        abs=tol)


def test_implicit_flank_friction_does_not_overshoot_at_a_large_step():
    """At a step 5 x beyond the explicit friction limit the flank friction of each segment lowers
    the friction potential sum 2 mu N sqrt(|u|^2 + v_eps^2) of its flank points from the
    velocity predicted without it to the velocity the step ends with (backward Euler of the
    gradient flow: no overshoot, so no instability), where the explicit law has h c / m > 10."""
    h = 5e-5
    params, par, q, v, hint = _friction_state(h)
    n, nb = params.n_segments, params.n_band_nodes
    par_nf = par.copy()
    par_nf[K.P_MU] = 0.0
    f_nf = _eval(par_nf, q, v, n, nb, hint)[0].copy()  # every force but the flank friction
    buf = K.make_buffers(par, n, hint)
    K.belt_forces(0.0, q, v, *buf)
    f_all, scratch = buf.f, buf.scratch
    mu, eps2 = par[K.P_MU], par[K.P_V_EPS] ** 2
    fx_, fy_ = par[K.P_FLANK_X], par[K.P_FLANK_Y]
    w_inv = np.array([1 / par[K.P_SEG_MASS], 1 / par[K.P_SEG_MASS], 1 / par[K.P_SEG_INERTIA]])
    omega = (v[-K.N_DRIVE + K.D_THETA_P], v[-K.N_DRIVE + K.D_THETA_S])
    centre = (0.0, par[K.P_CENTER_DISTANCE])
    checked = 0
    for k in range(n):
        v0 = v[3 * k:3 * k + 3]
        v_pred = v0 + h * w_inv * f_nf[3 * k:3 * k + 3]
        v_end = v0 + h * w_inv * f_all[3 * k:3 * k + 3]
        c, s = np.cos(q[3 * k + 2]), np.sin(q[3 * k + 2])

        def potential(vel):
            total = 0.0
            for j in range(2):
                for side in range(2):
                    nf = scratch[k, K.SC_N_FLANK + 2 * j + side]
                    if nf <= 0.0:
                        continue
                    a = fx_ if side == 0 else -fx_
                    ox, oy = a * c - fy_ * s, a * s + fy_ * c
                    dx, dy = q[3 * k] + ox - centre[j], q[3 * k + 1] + oy
                    ux = vel[0] - vel[2] * oy + omega[j] * dy
                    uy = vel[1] + vel[2] * ox - omega[j] * dx
                    total += 2 * mu * nf * np.sqrt(ux * ux + uy * uy + eps2)
            return total

        if potential(v_pred) > 0.0:
            checked += 1
            assert potential(v_end) <= potential(v_pred) * (1 + 1e-9)
    assert checked > n // 3  # the segments in both arcs
    # the explicit law at this step: h c / m >> 2 for the pressed segments
    rate = 2 * mu * scratch[:, K.SC_N_FLANK].max() / par[K.P_V_EPS] / par[K.P_SEG_MASS]
    assert h * rate > 10.0
