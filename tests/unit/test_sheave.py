"""Elastic sheaves (issue 14): the deformation coordinates' forces are exact gradients of the
potential, a known axial load pattern tilts the groove by compliance x moment, rigid sheaves
leave the model as it was, and the radius excursion of a synthetic belt is what its geometry
says. No Exudyn run."""
import math

import numpy as np
import pytest
from kernel_checks import assert_forces_are_the_gradient, crown_share

from multibody import kernel as K
from multibody.simulate import _initial_hints, initial_coordinates, prepare
from pushbelt.bind import belt_inputs
from pushbelt.case import load_case
from variator import sheave as SH

ELASTIC = ['pulleys.sheave_deformation="elastic"']
DAMPERS = ("mu", "mu_b", "c_w", "c_e", "c_sad", "c_band", "servo_k", "servo_d", "shaft_d_p",
           "shaft_d_s", "load_torque", "clamp_s", "clamp_p_ff", "ctrl_k", "ctrl_i",
           "sheave_damping", "motor_slope", "c_open_p", "c_open_s", "c_tilt_p", "c_tilt_s")


def _state(overrides=()):
    case = load_case(overrides=list(overrides))
    params, layout, par, drive0 = prepare(belt_inputs(case))
    q, v = initial_coordinates(layout, drive0)
    return case, params, layout, par, q, v, _initial_hints(layout, params.n_band_nodes)


def _eval(par, q, v, n, hint):
    buf = K.make_buffers(par, n, hint)
    K.belt_forces(0.0, q, v, *buf)
    return buf.f.copy(), buf.acc.copy(), buf.seg_out.copy()


def _def_index(q, pulley):
    """Index of the first deformation coordinate (e) of a pulley in q."""
    return q.size - K.N_DRIVE + (K.D_OPEN_P if pulley == 0 else K.D_OPEN_S)


def test_elastic_forces_are_the_gradient_of_the_potential():
    """f = -dV/dq by central differences with the grooves opened and tilted (opening compliance
    switched on too), for every segment coordinate, both sheave travels and all six
    deformation coordinates: the wedge's dependence on the polar angle and on (e, a, b) and the
    sheaves' own springs conserve energy."""
    case, params, layout, par, q, v, hint = _state(
        ELASTIC + ["pulleys.primary_opening_compliance=3e-7",
                   "pulleys.secondary_opening_compliance=3e-7"])
    par = par.copy()
    for name in DAMPERS:
        par[K.P[name]] = 0.0
    par[K.P["mu"]] = 1e-12
    rng = np.random.default_rng(2)
    n = params.n_segments
    q = q.copy()
    q[:3 * n] += rng.normal(0.0, 2e-6, 3 * n) * np.tile([1.0, 1.0, 50.0], n)
    for j in range(2):  # a deformed groove: opening and a tilt of about Delta / 2 = 5e-4
        i = _def_index(q, j)
        q[i:i + 3] = [1e-4, 3e-4 * (1 - 2 * j), -4e-4]
    zero = np.zeros_like(v)
    f, _, _ = _eval(par, q, zero, n, hint)
    sheaves = [q.size - K.N_DRIVE + K.D_X_P, q.size - K.N_DRIVE + K.D_X_S]
    # the crowns follow the running circles without loading the sheaves (band.crown_forces)
    unapplied = crown_share(par, q, zero, n, hint, params.half_wedge_angle)
    idx = list(range(3 * n)) + sheaves
    idx += [_def_index(q, j) + m for j in range(2) for m in range(3)]
    assert_forces_are_the_gradient(
        f, q, idx, lambda qq: _eval(par, qq, zero, n, hint)[1][K.A_POTENTIAL],
        lambda i: 1e-9 if (i < 3 * n and i % 3 == 2) or i >= q.size - 6 else 1e-10,
        dict(zip(sheaves, unapplied)))
    # the deformation coordinates are loaded (the check above is not trivially 0 = 0)
    assert min(abs(f[_def_index(q, j) + 1]) for j in range(2)) > 10.0


def test_axial_load_tilts_the_groove_by_compliance_times_moment():
    """Static check at the start state (undeformed grooves, the packed arcs' uniform wedge
    loads): the wedge's generalised force on the tilt coordinates over the modal stiffness is
    the compliance times the moment of one sheave's axial load, M = sum N cos(alpha) R_g
    (cos phi, sin phi), and its magnitude is the closed form c F R sin(psi/2) / (psi/2) of a
    uniform load F over the wrap (variator.sheave.tilt_delta / 2) within the discretisation."""
    # the full belt (156 elements): a reduced belt's packed arc ends where its coarse pitch
    # falls, which skews the load pattern (72 segments: its centroid 0.18 rad off the bisector)
    case, params, layout, par, q, v, hint = _state(ELASTIC + ["belt.n_elements=156"])
    f, acc, seg = _eval(par, q, v, params.n_segments, hint)
    alpha = params.half_wedge_angle
    n = params.n_segments
    pos = q[:3 * n].reshape(n, 3)[:, :2]
    for j, (side, comp) in enumerate((("p", case.pulleys.primary_tilt_compliance),
                                      ("s", case.pulleys.secondary_tilt_compliance))):
        k_t = par[K.P[f"k_tilt_{side}"]]
        assert k_t == pytest.approx(SH.modal_stiffness(comp, alpha), rel=1e-12)
        i = _def_index(q, j)
        tilt = np.array([f[i + 1], f[i + 2]]) / k_t  # static a, b = force / stiffness
        cx = 0.0 if j == 0 else case.variator.center_distance
        d = pos - [cx, 0.0]
        phi = np.arctan2(d[:, 1], d[:, 0])
        rg = par[K.P[f"rg0_{side}"]]
        axial = seg[:, K.S_WEDGE_P + j] * math.cos(alpha)  # N cos(alpha) per segment
        moment = np.array([np.sum(axial * rg * np.cos(phi)), np.sum(axial * rg * np.sin(phi))])
        # each flank point sits at atan(x_f / D) from the pitch point's polar angle
        # (D = R_g - y_F), and its axial reaction is N cos(alpha) D / r_ref: (D / r_ref)^2
        dref = rg - params.flank_offset
        flank = dref * dref / (dref * dref + params.flank_point_offset ** 2)
        assert tilt == pytest.approx(comp * moment * flank, rel=2e-3, abs=1e-9)
        # the closed form of a uniform load over the wrap, the total axial reaction F
        force = acc[K.A_AXIAL_P + j]
        closed = 0.5 * SH.tilt_delta(comp, force, rg, layout.wraps[j])
        assert np.hypot(*tilt) == pytest.approx(closed, rel=0.05)
        # the tilt opens the groove most at the middle of the wrap (cos(phi - phi_c), phi_c
        # the wrap's bisector: pi on the primary, 0 on the secondary at i = 1)
        theta_c = math.atan2(tilt[1], tilt[0])
        bisector = math.pi if j == 0 else 0.0
        assert abs(math.remainder(theta_c - bisector, 2 * math.pi)) < 0.05


def test_default_tilt_compliance_gives_sattlers_delta_at_20_kN():
    """The default compliance is the reason's arithmetic: Delta = 1e-3 rad at 20 kN, i = 1."""
    case = load_case()
    from pushbelt.bind import geometry_of

    g = geometry_of(case, 1.0)
    delta = SH.tilt_delta(case.pulleys.primary_tilt_compliance, 20e3, float(g.r_primary[0]),
                          float(g.wrap_primary[0]))
    assert delta == pytest.approx(1e-3, rel=1e-3)
    assert SH.compliance_for_delta(delta, 20e3, float(g.r_primary[0]), math.pi) == \
        pytest.approx(case.pulleys.primary_tilt_compliance, rel=1e-3)


def test_rigid_sheaves_leave_the_deformation_coordinates_at_rest_and_uncoupled():
    """Rigid: no force on the six deformation coordinates and no elastic-sheave slot set.
    Elastic with the grooves undeformed: every other force is bit-identical to the rigid one
    (the deformation enters only through exact factors 1 and terms 0), the deformation
    coordinates are loaded."""
    _, params, _, par_r, q, v, hint = _state()
    _, _, _, par_e, q_e, v_e, _ = _state(ELASTIC)
    assert q.size == q_e.size and not q[-6:].any() and not v[-6:].any()
    for name in ("sheave_elastic", "k_open_p", "k_tilt_p", "k_tilt_s", "c_tilt_p"):
        assert par_r[K.P[name]] == 0.0
    f_r, acc_r, seg_r = _eval(par_r, q, v, params.n_segments, hint)
    assert not f_r[-6:].any()
    par_x = par_r.copy()  # the rigid case's parameters with the elastic slots switched on
    for name in ("sheave_elastic", "k_open_p", "k_open_s", "k_tilt_p", "k_tilt_s", "c_open_p",
                 "c_open_s", "c_tilt_p", "c_tilt_s"):
        par_x[K.P[name]] = par_e[K.P[name]]
    f_x, acc_x, seg_x = _eval(par_x, q, v, params.n_segments, hint)
    assert np.array_equal(f_x[:-6], f_r[:-6])
    assert np.array_equal(seg_x, seg_r)
    assert acc_x[K.A_POTENTIAL] == acc_r[K.A_POTENTIAL]
    assert abs(f_x[-5]) > 10.0 and f_x[-6] == 0.0  # tilt loaded; opening held (compliance 0)


def _synthetic_belt(r_p, r_s, cdist, n_wrap, bump):
    """Pitch points of an open belt: each wrap sampled at n_wrap points with the running radius
    R + bump cos(2 pi u) (u from 0 at the entry to 1 at the exit), plus points on both strands."""
    pts = []
    for j, r in enumerate((r_p, r_s)):
        entry, exit_ = SH.wrap_span(j, r_p, r_s, cdist)
        cx = 0.0 if j == 0 else cdist
        u = np.linspace(0.0, 1.0, n_wrap)
        ang = entry + u * (exit_ - entry)
        rad = r + bump * np.cos(2 * np.pi * u)
        pts.append(np.c_[cx + rad * np.cos(ang), rad * np.sin(ang)])
    # strands: straight lines between the tangent points, well outside both wraps
    pts.append(np.c_[np.linspace(0.3, 0.7, 5) * cdist, np.full(5, 0.5 * (r_p + r_s))])
    pts.append(np.c_[np.linspace(0.3, 0.7, 5) * cdist, np.full(5, -0.5 * (r_p + r_s))])
    return np.vstack(pts)


@pytest.mark.parametrize("r_p, r_s", [(0.054, 0.054), (0.04, 0.07)])
def test_radius_excursion_of_a_synthetic_belt(r_p, r_s):
    """A belt whose running radius varies by +- 0.1 mm over each wrap has an excursion of
    0.2 mm on each (the margin drops the ends, where cos(2 pi u) is near 1), a circular one 0;
    the wrap angle runs from 0 at the entry to the wrap."""
    cdist, bump = 0.26, 1e-4
    pos = _synthetic_belt(r_p, r_s, cdist, 200, bump)[None]  # one sample
    flat = _synthetic_belt(r_p, r_s, cdist, 200, 0.0)[None]
    for j in range(2):
        exc = SH.radius_excursion(pos, j, (r_p, r_s), cdist, 0.05)
        assert exc[0] == pytest.approx(2 * bump, rel=1e-2)
        assert SH.radius_excursion(flat, j, (r_p, r_s), cdist, 0.05)[0] == \
            pytest.approx(0.0, abs=1e-12)
        angle, radius, inside = SH.wrap_positions(pos[0], j, (r_p, r_s), cdist, 0.0)
        entry, exit_ = SH.wrap_span(j, r_p, r_s, cdist)
        assert angle[inside].max() == pytest.approx(exit_ - entry, abs=0.02)
        assert inside.sum() >= 195  # the other wrap and the strands are outside
        assert not inside[-10:].any()
