"""The flowing band (belt.band_model = "flow", multibody.kernel.band_flow): its path, its forces
as the gradient of its stored energy, its friction balance, the material it conserves, and the
case rules; no Exudyn run."""
import math

import numpy as np
import pytest
from kernel_checks import assert_forces_are_the_gradient

from multibody import kernel as K
from multibody.kernel.band_flow import span_length
from multibody.simulate import (_initial_hints, flow_band_step_limit, initial_coordinates,
                                make_run_buffers, prepare, step_limits)
from pushbelt.bind import belt_inputs
from pushbelt.case import load_case
from pushbelt.schema import CaseError

FLOW = "belt.band_model=flow"


def _state(overrides=()):
    """The model's set-up with the flowing band (its reduced belts run with a warning)."""
    case = load_case(overrides=[FLOW, 'belt.reduced_belt_limits="warn"', *overrides])
    params, layout, par, drive0 = prepare(belt_inputs(case))
    q, v = initial_coordinates(layout, drive0, band=False)
    return case, params, layout, par, q, v, _initial_hints(layout, params.n_band_nodes)


def _eval(params, layout, par, q, v, hint, q_rest=None, h=0.0, buf=None):
    """One kernel call; the band's material as placed at q_rest (default q)."""
    if buf is None:
        buf = make_run_buffers(params, layout, par, q if q_rest is None else q_rest, hint)
    par[K.P_FRICTION_STEP] = h
    K.belt_forces(0.0, q, v, *buf)
    return buf


def test_the_span_is_exact_on_a_strand_and_close_to_the_arc_on_a_wrap():
    """Catmull-Rom through points on a line has their distance as its length; through points
    on a circle 0.2 rad apart (72 segments on a 46 mm radius), the arc's within 3e-5."""
    pts = [(k * 0.01, 0.002 * k) for k in (-1, 0, 1, 2)]
    length = span_length(*[c for p in pts for c in p])[0]
    assert length == pytest.approx(math.hypot(0.01, 0.002), rel=1e-12)
    r, phi = 0.046, 0.2
    pts = [(r * math.cos(k * phi), r * math.sin(k * phi)) for k in (-1, 0, 1, 2)]
    assert span_length(*[c for p in pts for c in p])[0] == pytest.approx(r * phi, rel=3e-5)


def test_the_span_gradient_is_its_length_derivative():
    """span_length's gradient by its four points against central differences."""
    rng = np.random.default_rng(3)
    x = np.array([-0.01, 0.0, 0.0, 0.0, 0.01, 0.001, 0.02, 0.003]) + rng.normal(0, 5e-4, 8)
    out = span_length(*x)
    for i in range(8):
        xp, xm = x.copy(), x.copy()
        xp[i] += 1e-8
        xm[i] -= 1e-8
        fd = (span_length(*xp)[0] - span_length(*xm)[0]) / 2e-8
        assert out[1 + i] == pytest.approx(fd, rel=1e-5, abs=1e-9)


@pytest.mark.parametrize("ratio", [1.0, 2.0])
def test_forces_are_the_gradient_of_the_band_energy(ratio):
    """f = -dV/dq for every segment coordinate at a perturbed state, the band's material as
    placed (V = sum EA (L_j - m_j)^2 / (2 m_j) with the contacts'): the span lengths' gradients
    and the saddle points' lever h_b are right."""
    case, params, layout, par, q, v, hint = _state([f"operating.ratio={ratio}",
                                                   "belt.n_elements=90"])
    for name in ("mu", "mu_b", "c_w", "c_e", "band_c_mat", "servo_k", "servo_d", "clamp_s",
                 "clamp_p_ff", "ctrl_k", "ctrl_i", "sheave_damping", "load_torque"):
        par[K.P[name]] = 0.0
    n = params.n_segments
    rng = np.random.default_rng(1)
    qp = q.copy()
    qp[:3 * n] += rng.normal(0.0, 2e-6, 3 * n) * np.tile([1.0, 1.0, 50.0], n)
    zero = np.zeros_like(v)
    buf = _eval(params, layout, par, qp, zero, hint, q_rest=q)
    rest = buf.flow[:, K.FL_REST].copy()

    def potential(qq):
        b = K.make_buffers(par, n, hint, rest, layout.tension0)
        K.belt_forces(0.0, qq, zero, *b)
        return b.acc[K.A_POTENTIAL]

    assert np.abs(buf.band_out[:, K.B_TENSION] - layout.tension0).max() > 1.0  # perturbed
    assert_forces_are_the_gradient(buf.f, qp, range(3 * n), potential,
                                   lambda i: 1e-9 if i % 3 == 2 else 1e-10)


def test_the_start_state_presses_the_saddles_with_the_tension_over_the_wraps():
    """At t = 0 the spans carry T0, the saddles' pressure sums to (T0 - m'v^2) (beta_p +
    beta_s), and the wedge reactions equal the clamping forces (the start equilibrium)."""
    case, params, layout, par, q, v, hint = _state()
    buf = _eval(params, layout, par, q, v, hint)
    band = buf.band_out
    assert band.shape[0] == params.n_segments  # one row per saddle: no band nodes
    assert buf.f.size == 3 * params.n_segments + K.N_DRIVE
    assert band[:, K.B_TENSION].mean() == pytest.approx(layout.tension0, rel=1e-3)
    pressure = ((layout.tension0 - params.band_mass_per_length * layout.band_speed ** 2)
                * sum(layout.wraps))
    assert band[:, K.B_SADDLE_NORMAL].sum() == pytest.approx(pressure, rel=0.02)
    assert buf.acc[K.A_AXIAL_S] == pytest.approx(case.operating.clamp_secondary, rel=1e-9)


def test_a_step_balances_friction_and_conserves_the_band():
    """After calls with a step: at every saddle the span tensions differ by the friction
    mu_b N w / sqrt(w^2 + v_eps^2) (the Newton's residual), the friction never exceeds mu_b N,
    and the band's material (sum of the rest lengths) is conserved to round-off."""
    case, params, layout, par, q, v, hint = _state()
    buf = _eval(params, layout, par, q, v, hint)
    total = buf.flow[:, K.FL_REST].sum()
    rng = np.random.default_rng(2)
    n = params.n_segments
    qq = q.copy()
    for _ in range(20):  # segments moved on between the calls (a stretched, sliding band)
        qq[:3 * n] += rng.normal(0.0, 5e-7, 3 * n) * np.tile([1.0, 1.0, 20.0], n)
        _eval(params, layout, par, qq, v, hint, h=1e-6, buf=buf)
    t = buf.band_out[:, K.B_TENSION]
    friction = -buf.band_out[:, K.B_SADDLE_FRICTION]  # on the segments, forward
    assert np.allclose(t - np.roll(t, 1), friction, atol=1e-6 * t.max())
    mu_n = par[K.P_MU_B] * buf.band_out[:, K.B_SADDLE_NORMAL]
    assert np.all(np.abs(friction) <= mu_n + 1e-9)
    assert np.abs(friction).max() > 1.0  # the band slides with friction somewhere
    assert buf.flow[:, K.FL_REST].sum() == pytest.approx(total, rel=1e-13)


def test_its_step_is_the_segments_not_the_band_nodes():
    """The step estimate has no band chain in it: 4 EA / p and the faces on a segment, larger
    than the band nodes' at every count, and shrinking only as 1 / sqrt(stiffness / mass)."""
    for n in (72, 156):
        _, params, layout, *_ = _state([f"belt.n_elements={n}"])
        nodes = prepare(belt_inputs(load_case(overrides=[f"belt.n_elements={n}"])))
        # 4 EA / p with the segment's and the band's mass: 5-6 x the band nodes' step
        assert step_limits(params, layout)[0] == pytest.approx(flow_band_step_limit(params),
                                                               rel=1e-12)
        assert step_limits(params, layout)[0] > 5.0 * step_limits(nodes[0], nodes[1])[0]


@pytest.mark.parametrize("key, value", [("solver.integrator", "RK44"),
                                        ("solver.band_integration", "implicit")])
def test_the_flowing_band_refuses_what_it_cannot_run(key, value):
    """It advances its material once per step (Velocity Verlet) and has no nodes to integrate:
    a case asking otherwise names the key before any work."""
    with pytest.raises(CaseError) as err:
        load_case(overrides=[FLOW, f"{key}={value}"])
    assert key in str(err.value) and "band_model" in str(err.value)


def test_the_newton_pieces_are_phis_derivatives_and_the_cyclic_solve_is_exact():
    """_evaluate's residual is -dPhi/dw and its diagonal d^2 Phi / dw_k^2 (central
    differences), and _solve_cyclic solves the cyclic tridiagonal system as a dense solve does
    (the border unknown and the corner couplings included)."""
    import numba

    from multibody.kernel.band_flow import _evaluate, _solve_cyclic

    evaluate = numba.njit(lambda fl, col, e2: _evaluate(fl, col, e2))
    solve = numba.njit(lambda fl, n: _solve_cyclic(fl, n))
    rng = np.random.default_rng(4)
    n, e2 = 9, 0.003 ** 2
    flow = np.zeros((n, len(K.FLOW_COLS)))
    flow[:, K.FL_A] = rng.uniform(1.0, 3.0, n)
    flow[:, K.FL_T0] = rng.normal(0.0, 1.0, n)
    flow[:, K.FL_MU_N] = rng.uniform(0.0, 2.0, n)
    flow[:, K.FL_SLIP] = rng.normal(0.0, 0.01, n)
    evaluate(flow, K.FL_SLIP, e2)
    r, diag = flow[:, K.FL_R].copy(), flow[:, K.FL_DIAG].copy()
    for k in range(n):
        w = flow[:, K.FL_SLIP].copy()
        values = []
        for d in (-1e-6, 0.0, 1e-6):
            flow[:, K.FL_SLIP] = w
            flow[k, K.FL_SLIP] += d
            values.append(evaluate(flow, K.FL_SLIP, e2))
        flow[:, K.FL_SLIP] = w
        assert -(values[2] - values[0]) / 2e-6 == pytest.approx(r[k], rel=1e-5, abs=1e-8)
        assert (values[2] - 2 * values[1] + values[0]) / 1e-12 == pytest.approx(diag[k], rel=1e-3)
    evaluate(flow, K.FL_SLIP, e2)  # the system at w itself again
    a = flow[:, K.FL_A]
    dense = np.diag(flow[:, K.FL_DIAG])
    for k in range(n):
        dense[k, (k + 1) % n] -= a[k]
        dense[(k + 1) % n, k] -= a[k]
    solve(flow, n)
    assert np.allclose(flow[:, K.FL_DW], np.linalg.solve(dense, r), rtol=1e-10, atol=1e-14)


def test_a_reduced_flowing_belt_is_refused_unless_asked():
    """Its reduction is not validated (72 segments slip +66 % over its full belt): refused
    under the default belt.reduced_belt_limits, naming the physical count; "warn" runs it."""
    from multibody.parameters import BeltInputError

    case = load_case(overrides=[FLOW])
    with pytest.raises(BeltInputError) as err:
        prepare(belt_inputs(case))
    assert "band_model" in str(err.value) and str(case.physical_elements) in str(err.value)
    prepare(belt_inputs(load_case(overrides=[FLOW, 'belt.reduced_belt_limits="warn"'])))
    prepare(belt_inputs(load_case(overrides=[FLOW, f"belt.n_elements={case.physical_elements}"])))


def test_a_tilted_segment_is_turned_back_towards_the_band():
    """The saddle's support: a segment tilted by delta against the band's direction takes the
    moment -k delta (k = saddle_tilt_stiffness, the band nodes' support spread along the
    saddle) beside what the spans' tensions give it through the band height (the same tilt
    with k = 0)."""
    case, params, layout, par, q, v, hint = _state()
    assert params.saddle_tilt_stiffness > 0.0
    zero = np.zeros_like(v)
    k = int(np.argmax(layout.segment_pose[:, 0]))  # a segment on the secondary's wrap
    tilted = q.copy()
    tilted[3 * k + 2] += 1e-4

    def moment_change(k_tilt):
        p = par.copy()
        p[K.P_BAND_K_TILT] = k_tilt
        base = _eval(params, layout, p, q, zero, hint).f[3 * k + 2]
        return _eval(params, layout, p, tilted, zero, hint, q_rest=q).f[3 * k + 2] - base

    support = moment_change(params.saddle_tilt_stiffness) - moment_change(0.0)
    assert support == pytest.approx(-params.saddle_tilt_stiffness * 1e-4, rel=1e-3)
