"""The moveable sheaves' end stops (pulleys.end_stops, kernel.drive.end_stops): where they sit,
that they are a potential with a booked damper, that they are nothing inside the ratio range,
and that the stable-step estimate knows their mode (no Exudyn run needed)."""
import math

import numpy as np
import pytest

from multibody import kernel as K
from multibody.simulate import (_initial_hints, end_stop_travels, initial_coordinates, prepare,
                                step_limits)
from pushbelt.bind import belt_inputs, geometry_of
from pushbelt.case import load_case

STOPS = 'pulleys.end_stops="ratio_range"'


def _prepared(*overrides):
    case = load_case(overrides=list(overrides))
    inputs = belt_inputs(case)
    params, layout, par, drive0 = prepare(inputs)
    q, v = initial_coordinates(layout, drive0)
    return case, inputs, params, layout, par, q, v, _initial_hints(layout, params.n_band_nodes)


def _eval(par, q, v, params, hint):
    buf = K.make_buffers(par, params.n_segments, hint)
    K.belt_forces(0.0, q, v, *buf)
    return buf.f.copy(), buf.acc.copy()


def test_the_stops_sit_at_the_travel_of_the_ratio_range():
    """From i = 1 the primary closes (grows) towards ratio_min and opens towards ratio_max, the
    secondary the other way, each by about 2 tan(alpha) x its analytic radius change (eq. 1-5;
    the closing path adds the chordal and clearance corrections); a case started at a range end
    starts on that end's stops."""
    case, inputs, params, layout, *_ = _prepared(STOPS)
    p_open, p_closed, s_open, s_closed = end_stop_travels(inputs, params, layout)
    v = case.variator
    g = geometry_of(case, [v.ratio_min, 1.0, v.ratio_max])
    two_ta = 2.0 * math.tan(v.half_wedge_angle)
    assert p_closed == pytest.approx(two_ta * (g.r_primary[0] - g.r_primary[1]), rel=0.02)
    assert p_open == pytest.approx(two_ta * (g.r_primary[2] - g.r_primary[1]), rel=0.02)
    assert s_open == pytest.approx(two_ta * (g.r_secondary[0] - g.r_secondary[1]), rel=0.02)
    assert s_closed == pytest.approx(two_ta * (g.r_secondary[2] - g.r_secondary[1]), rel=0.02)
    assert p_open < 0.0 < p_closed and s_open < 0.0 < s_closed
    for ratio, zero in ((v.ratio_min, (1, 2)), (v.ratio_max, (0, 3))):
        _, inputs, params, layout, *_ = _prepared(STOPS, f"operating.ratio={ratio}",
                                                  "belt.n_elements=100")
        travels = end_stop_travels(inputs, params, layout)
        assert all(abs(travels[j]) < 1e-12 for j in zero), (ratio, travels)


def test_the_stops_are_nothing_inside_the_range_and_absent_by_default():
    """Inside the range the forces and the potential are bit for bit those without stops; the
    default case ("none") has no stop slots set."""
    *_, par_off, q, v, hint = _prepared()
    assert not par_off[[K.P["stop_k"], K.P["stop_c"], K.P["stop_p_hi"]]].any()
    _, _, params, _, par_on, q_on, v_on, hint_on = _prepared(STOPS)
    assert par_on[K.P["stop_k"]] == 1e9 and par_on[K.P["stop_c"]] > 0.0
    f_off, acc_off = _eval(par_off, q, v, params, hint)
    f_on, acc_on = _eval(par_on, q_on, v_on, params, hint_on)
    assert np.array_equal(f_on, f_off)
    assert acc_on[K.A_POTENTIAL] == acc_off[K.A_POTENTIAL]
    assert acc_on[K.A_POWER_DISS] == acc_off[K.A_POWER_DISS]


@pytest.mark.parametrize("side, slot, beyond", [("p", "stop_p_hi", 1.0), ("p", "stop_p_lo", -1.0),
                                                ("s", "stop_s_hi", 1.0), ("s", "stop_s_lo", -1.0)])
def test_a_pressed_stop_is_a_spring_potential_with_a_booked_damper(side, slot, beyond):
    """A sheave pushed d beyond a stop: its force is -k d (the gradient of 1/2 k d^2, by central
    differences), the potential holds 1/2 k d^2 more, and at a sheave speed u the damper adds
    -c u and books c u^2 as dissipation. The stop is moved to the start state's travel (0), so
    the belt's own forces are the same with and without it."""
    _, _, params, _, par, q, v, hint = _prepared(STOPS)
    par = par.copy()
    par[K.P[slot]] = 0.0
    free = par.copy()
    free[K.P["stop_k"]] = 0.0
    i_x = q.size - K.N_DRIVE + (K.D_X_P if side == "p" else K.D_X_S)
    d = beyond * 2e-6
    q = q.copy()
    q[i_x] = d
    still = np.zeros_like(v)
    f_on, acc_on = _eval(par, q, still, params, hint)
    f_off, acc_off = _eval(free, q, still, params, hint)
    k, c = par[K.P["stop_k"]], par[K.P["stop_c"]]
    assert f_on[i_x] - f_off[i_x] == pytest.approx(-k * d, rel=1e-9)
    assert acc_on[K.A_POTENTIAL] - acc_off[K.A_POTENTIAL] == pytest.approx(0.5 * k * d * d,
                                                                          rel=1e-6)
    others = np.arange(q.size) != i_x
    assert np.array_equal(f_on[others], f_off[others])

    def stop_energy(x):
        qq = q.copy()
        qq[i_x] = x
        return _eval(par, qq, still, params, hint)[1][K.A_POTENTIAL] - \
            _eval(free, qq, still, params, hint)[1][K.A_POTENTIAL]

    step = 1e-8
    gradient = (stop_energy(d + step) - stop_energy(d - step)) / (2.0 * step)
    assert f_on[i_x] - f_off[i_x] == pytest.approx(-gradient, rel=1e-5)

    moving = still.copy()
    moving[i_x] = u = -beyond * 1e-3
    f_on, acc_on = _eval(par, q, moving, params, hint)
    f_off, acc_off = _eval(free, q, moving, params, hint)
    assert f_on[i_x] - f_off[i_x] == pytest.approx(-k * d - c * u, rel=1e-9)
    assert acc_on[K.A_POWER_DISS] - acc_off[K.A_POWER_DISS] == pytest.approx(c * u * u,
                                                                            rel=1e-6)


def test_the_stable_step_estimate_knows_the_stop_mode():
    """The stop's mode with the sheave mass, sqrt(k / m), enters the modes' step limit: at the
    default stiffness it does not bind; at a stiffness whose mode is faster than the belt's it
    sets 2 / omega."""
    _, inputs, params, layout, *_ = _prepared(STOPS)
    base = step_limits(params, layout)
    m = inputs.pulleys.sheave_mass
    assert step_limits(params, layout, stop=(1e9, m)) == base
    stiff = step_limits(params, layout, stop=(1e15, m))
    assert stiff[0] == pytest.approx(2.0 / math.sqrt(1e15 / m)) and stiff[0] < base[0]
    assert stiff[1] == base[1]
