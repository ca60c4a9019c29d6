"""Band tension, element compression and clamping forces along the belt (variator.tension),
checked against a numeric integration of the capstan ODE, the plain Euler-Eytelwein limit, the
radial (clamping) balance of both wraps by quadrature, the no-load (Q = 0) ERRATA formulas, the
closed form of the mu_b = 0 case (uniform tension, triangular/trapezoidal Q), the sliding power and
the slip-limit torque of eq. 22."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp, trapezoid

from variator.geometry import geometry
from variator.kinematics import band_sliding_velocity
from variator.tension import BandPack, GrossSlip, belt_forces
from variator.traction import slip_limit_torque

C, L, ALPHA, MU, FS = 0.26, 0.858, math.radians(13.0), 0.15, 8000.0
W = 1600 * 2 * math.pi / 60
BAND = BandPack(friction=0.09, mass_per_length=0.1814, radial_offset=1.63e-3,
                element_mass_per_length=0.818)


def forces(ratio, load=50.0, band=BAND, omega=W, n=181, **kw):
    g = geometry(ratio, C, L)
    return belt_forces(g.r_primary, g.r_secondary, g.wrap_primary, g.wrap_secondary, omega, load,
                       FS, ALPHA, MU, band, n_points=n, **kw)


@pytest.mark.parametrize("ratio", [0.8, 1.4, 2.6])
def test_tension_matches_numeric_capstan_integration(ratio):
    f = forces(ratio)
    c, mu_b = f.centrifugal_tension, BAND.friction

    def integrate(arc, t_in, sign):
        # dT/dtheta = sign mu_b (T - m'v^2) where the band slides, 0 elsewhere (ERRATA 20)
        def rhs(th, t):
            return [sign * mu_b * (t[0] - c) if th >= arc.band_active_start else 0.0]
        sol = solve_ivp(rhs, (0.0, arc.wrap), [t_in], t_eval=arc.angle, rtol=1e-11, atol=1e-9,
                        max_step=0.01)
        return sol.y[0]

    # around the loop: primary from its entry, then the secondary from the primary's exit value
    sp, ss = (-1.0, 1.0) if ratio > 1 else (1.0, -1.0)
    tp = integrate(f.primary, f.primary.tension[0], sp)
    ts = integrate(f.secondary, tp[-1], ss)
    assert np.allclose(tp, f.primary.tension, rtol=1e-8)
    assert np.allclose(ts, f.secondary.tension, rtol=1e-8)
    assert ts[-1] == pytest.approx(tp[0], rel=1e-8)  # the loop closes


def test_falls_through_driver_rises_through_driven_and_reverses_in_overdrive():
    under, over, unit = forces(2.0), forces(0.8), forces(1.0)
    assert np.all(np.diff(under.primary.tension) < 0) and np.all(np.diff(under.secondary.tension) >= 0)
    assert under.band_sliding_pulley == "primary"
    assert np.all(np.diff(over.primary.tension) >= 0) and np.all(np.diff(over.secondary.tension) < 0)
    assert over.band_sliding_pulley == "secondary"
    assert np.ptp(unit.primary.tension) == 0.0 and np.ptp(unit.secondary.tension) == 0.0


def band_free(ratio, load):
    """Closed form with mu_b = 0 (T uniform, dT = 0): Q_a = load / R_s enters the secondary's idle
    arc and falls at the rate q_s over its active arc Q_a / q_s; on the primary it rises from 0 over
    Q_a / q_p. Radial balance 2 F tan(a) = beta (T - m'v_b^2 - (m_e/t_e) v^2) - int Q gives T
    directly and F_p as the upper root of F^2 - F0 F + Q_a^2 beta_p cos(a) / (8 mu tan(a)) = 0."""
    g = geometry(ratio, C, L)
    rp, rs, bp, bs = g.r_primary[0], g.r_secondary[0], g.wrap_primary[0], g.wrap_secondary[0]
    v = W * rp
    # the band runs with the saddles of the larger-wrap pulley (the secondary for i > 1)
    vb = W * rp / rs * (rs + BAND.radial_offset) if ratio > 1 else W * (rp + BAND.radial_offset)
    centrifugal = BAND.mass_per_length * vb ** 2 + BAND.element_mass_per_length * v ** 2
    qa = load / rs
    q_s = 2 * MU * FS / (bs * math.cos(ALPHA))
    int_q_s = qa * (bs - qa / q_s) + 0.5 * qa * qa / q_s
    tension = centrifugal + (2 * FS * math.tan(ALPHA) + int_q_s) / bs
    f0 = bp * (tension - centrifugal) / (2 * math.tan(ALPHA))
    disc = f0 ** 2 - qa ** 2 * bp * math.cos(ALPHA) / (2 * MU * math.tan(ALPHA))
    fp = 0.5 * (f0 + math.sqrt(disc)) if disc >= 0 else math.nan
    return tension, fp, qa, disc


BAND_FREE = BandPack(0.0, BAND.mass_per_length, BAND.radial_offset, BAND.element_mass_per_length)


@pytest.mark.parametrize("ratio, load", [(0.8, 0.0), (1.0, 0.0), (2.6, 0.0), (0.8, 50.0), (1.0, 53.0),
                                         (2.6, 100.0)])
def test_no_band_friction_gives_uniform_tension_and_clamps_by_hand(ratio, load):
    f = forces(ratio, load=load, band=BAND_FREE)
    tension, fp, qa, _ = band_free(ratio, load)
    for arc in (f.primary, f.secondary):
        assert np.allclose(arc.tension, tension, rtol=1e-12)
    assert f.compression_strand_a == pytest.approx(qa, rel=1e-13, abs=1e-12)
    assert f.clamp_primary == pytest.approx(fp, rel=1e-10)
    if load == 0.0:  # Q = 0: the ERRATA no-load level and thrust ratio, exactly
        g = geometry(ratio, C, L)
        assert f.tension_level == pytest.approx(f.tension_level_no_load, rel=1e-13)
        assert f.thrust_ratio == pytest.approx(g.wrap_primary[0] / g.wrap_secondary[0], rel=1e-12)
        assert f.thrust_ratio == pytest.approx(f.thrust_ratio_no_load, rel=1e-12)


def test_level_at_the_load_that_cancels_the_compression_is_the_no_load_formula():
    # with band friction Q vanishes on both strands when the load equals (R_s + delta) dT_s, the
    # band's own torque: then the ERRATA level (Q = 0) holds exactly whatever mu_b
    ratio = 2.0
    probe = forces(ratio, load=0.0)
    g = geometry(ratio, C, L)
    rs = g.r_secondary[0]
    c_e = BAND.element_mass_per_length * probe.element_speed ** 2
    level0 = 2 * FS * math.tan(ALPHA) / g.wrap_secondary[0] + probe.centrifugal_tension + c_e
    assert probe.tension_level_no_load == pytest.approx(level0, rel=1e-13)
    assert probe.tension_level > level0  # band-driven compression circulates at zero load
    # the strand tensions scale with the level: dT_s at the Q = 0 level by proportion
    shape = (probe.tension_strand_b - probe.tension_strand_a) / (probe.tension_level - probe.centrifugal_tension)
    load = (rs + BAND.radial_offset) * shape * (level0 - probe.centrifugal_tension)
    f = forces(ratio, load=load, n=4001)
    assert max(f.compression_strand_a, f.compression_strand_b) < 1e-9 * FS
    assert f.tension_level == pytest.approx(level0, rel=1e-11)
    radial_p = f.primary.tension - f.centrifugal_tension - c_e
    assert f.clamp_primary == pytest.approx(trapezoid(radial_p, f.primary.angle) / (2 * math.tan(ALPHA)),
                                            rel=1e-6)


@pytest.mark.parametrize("ratio", [0.8, 2.6])
def test_standstill_gives_plain_euler_eytelwein(ratio):
    f = forces(ratio, load=0.0, omega=0.0)
    g = geometry(ratio, C, L)
    small_wrap = min(g.wrap_primary[0], g.wrap_secondary[0])
    t_hi, t_lo = max(f.tension_strand_a, f.tension_strand_b), min(f.tension_strand_a, f.tension_strand_b)
    assert f.centrifugal_tension == 0.0
    assert t_hi / t_lo == pytest.approx(math.exp(BAND.friction * small_wrap), rel=1e-13)


@pytest.mark.parametrize("ratio, load", [(0.8, 0.0), (0.8, 80.0), (1.0, 53.0), (1.7, 20.0),
                                         (2.6, 0.0), (2.6, 120.0)])
def test_both_clamps_balance_the_radial_loads_by_quadrature(ratio, load):
    # 2 F tan(alpha) = int (T - m'v_b^2 - Q - (m_e/t_e) v^2) dtheta over each wrap
    f = forces(ratio, load=load, n=20001)
    c_e = BAND.element_mass_per_length * f.element_speed ** 2
    for arc, clamp in ((f.secondary, FS), (f.primary, f.clamp_primary)):
        radial = arc.tension - f.centrifugal_tension - arc.compression - c_e
        assert trapezoid(radial, arc.angle) / (2 * math.tan(ALPHA)) == pytest.approx(clamp, rel=1e-7)
        assert trapezoid(arc.compression, arc.angle) == pytest.approx(arc.compression_integral, rel=1e-7,
                                                                       abs=1e-6)


@pytest.mark.parametrize("ratio", [0.8, 1.0, 2.6])
def test_tension_and_thrust_ratio_rise_with_the_load_at_fixed_secondary_clamp(ratio):
    # above the load where the band's own torque cancels the compression (i > 1: Q_b > 0 below
    # it, Q_a above), the pushing strand fills the driven pulley's idle arc with Q, which unloads
    # the secondary groove: at fixed F_s the band tension level rises with the load up to the
    # slip limit, and F_p / F_s rises at moderate loads
    probe = forces(ratio, load=0.0)
    g = geometry(ratio, C, L)
    cancel = max((g.r_secondary[0] + BAND.radial_offset) * (probe.tension_strand_b - probe.tension_strand_a),
                 0.0)
    limit = probe.slip_limit_load
    level = [forces(ratio, load=x).tension_level for x in np.linspace(cancel, 0.99 * limit, 8)]
    thrust = [forces(ratio, load=x).thrust_ratio for x in np.linspace(cancel, 0.4 * limit, 5)]
    assert np.all(np.diff(level) > 0.0)
    assert np.all(np.diff(thrust) > 0.0)
    assert level[-1] > 1.4 * probe.tension_level_no_load
    if ratio == 1.0:  # no band sliding: no load means Q = 0 and F_p = F_s exactly
        assert thrust[0] == pytest.approx(1.0, rel=1e-12) and thrust[-1] > 1.2


@pytest.mark.parametrize("ratio, load", [(0.8, 0.0), (0.8, 80.0), (1.5, 30.0), (2.6, 100.0)])
def test_power_loss_equals_band_sliding_power(ratio, load):
    f = forces(ratio, load=load)
    g = geometry(ratio, C, L)
    up, us = band_sliding_velocity(W, g.r_primary[0], g.r_secondary[0], g.wrap_primary[0],
                                   g.wrap_secondary[0], BAND.radial_offset)
    friction_force = abs(f.tension_strand_b - f.tension_strand_a)  # sum of mu_b (T - m'v^2) dtheta
    sliding_power = friction_force * (up if ratio > 1 else us)
    assert f.power_loss == pytest.approx(sliding_power, rel=1e-10)
    assert f.power_loss > 0.0


def test_compression_without_band_effects_by_hand():
    band = BandPack(0.0, 0.0, 0.0)
    ratio, load = 2.0, 80.0
    f = forces(ratio, load=load, band=band)
    g = geometry(ratio, C, L)
    q = 2 * MU * FS / (g.wrap_secondary[0] * math.cos(ALPHA))  # saturated sheave friction per rad
    assert f.compression_strand_a == pytest.approx(load / g.r_secondary[0], rel=1e-13)
    assert f.compression_strand_b == 0.0
    assert f.torque_primary == pytest.approx(load / ratio, rel=1e-13)
    s = f.secondary
    assert s.wrap - s.compression_active_start == pytest.approx(load / g.r_secondary[0] / q, rel=1e-10)
    active = s.angle > s.compression_active_start
    assert np.allclose(np.diff(s.compression[active]) / np.diff(s.angle[active]), -q, rtol=1e-9)


@pytest.mark.parametrize("ratio, load", [(0.8, 60.0), (1.0, 50.0), (2.6, 120.0), (2.0, 0.0)])
def test_compression_is_nonnegative_idle_then_active_within_friction(ratio, load):
    f = forces(ratio, load=load, n=4001)
    assert min(f.compression_strand_a, f.compression_strand_b) == 0.0
    for arc in (f.primary, f.secondary):
        assert np.all(arc.compression >= -1e-9)
        idle = arc.angle <= arc.compression_active_start
        assert np.ptp(arc.compression[idle]) == 0.0
        # sheave friction per radian = d(Q - T)/dtheta: at most q anywhere, = q on the active arc
        rate = np.diff(arc.compression - arc.tension) / np.diff(arc.angle)
        assert np.max(np.abs(rate)) <= arc.sheave_friction_capacity * (1 + 1e-6)
        mid = 0.5 * (arc.angle[1:] + arc.angle[:-1])
        on = mid > arc.compression_active_start
        if on.any():
            assert np.allclose(np.abs(rate[on]), arc.sheave_friction_capacity, rtol=1e-6)
    # entry and exit values match the strands
    assert f.primary.compression[-1] == pytest.approx(f.compression_strand_a, abs=1e-9)
    assert f.secondary.compression[0] == pytest.approx(f.compression_strand_a, abs=1e-9)
    assert f.secondary.compression[-1] == pytest.approx(f.compression_strand_b, abs=1e-9)


@pytest.mark.parametrize("ratio", [0.8, 1.0, 2.6])
def test_slip_limit_without_band_friction_by_hand(ratio):
    # secondary: eq. 22 at F_s (Q_a = q_s beta_s); primary: the load at which no F_p satisfies its
    # radial balance (discriminant of the mu_b = 0 quadratic) or its wrap is wholly active
    from scipy.optimize import brentq

    g = geometry(ratio, C, L)
    rs = g.r_secondary[0]
    limit_s = slip_limit_torque(MU, FS, rs, ALPHA)

    def primary_margin(load):
        _, fp, qa, disc = band_free(ratio, load)
        return min(disc / FS ** 2, (fp - qa * math.cos(ALPHA) / (2 * MU)) / FS) if disc >= 0 else disc / FS ** 2

    limit_p = brentq(primary_margin, 0.0, limit_s) if primary_margin(limit_s) < 0 else math.inf
    limit, pulley = min((limit_s, "secondary"), (limit_p, "primary"))
    f = forces(ratio, load=0.999 * limit, band=BAND_FREE)
    assert f.slip_limit_load == pytest.approx(limit, rel=1e-8)
    assert f.slip_limit_pulley == pulley
    if pulley == "secondary":
        assert f.secondary.compression_active_start < 0.01 * f.secondary.wrap  # nearly all active
    with pytest.raises(GrossSlip) as err:
        forces(ratio, load=1.001 * limit, band=BAND_FREE)
    assert err.value.pulley == pulley and err.value.limit == pytest.approx(limit, rel=1e-8)


def test_primary_slip_limit_bites_first_at_low_ratio():
    f = forces(2.6, load=50.0)
    assert f.slip_limit_pulley == "primary"
    with pytest.raises(GrossSlip, match="primary"):
        forces(2.6, load=1.01 * f.slip_limit_load)


def local_clamp(ratio, load=50.0, band=BAND):
    from variator.tension import primary_local_slip_clamp

    g = geometry(ratio, C, L)
    return primary_local_slip_clamp(g.r_primary, g.r_secondary, g.wrap_primary, g.wrap_secondary,
                                    W, load, ALPHA, MU, band)


@pytest.mark.parametrize("ratio", [0.8, 2.6])
def test_local_capacity_push_limit_matches_the_integrated_element_balance(ratio):
    """At the clamping primary_local_slip_clamp returns, integrating the elements' local balance
    d(Q - T)/dtheta = (mu / sin alpha)(T - m'v_b^2 - (m_e/t_e) v^2 - Q) over the whole primary
    wrap (the band tension of belt_forces at that clamping, which varies where the band slides)
    from the slack strand's Q = 0 gives exactly the pushing strand's Q."""
    fs = local_clamp(ratio)
    g = geometry(ratio, C, L)
    f = belt_forces(g.r_primary, g.r_secondary, g.wrap_primary, g.wrap_secondary, W, 50.0, fs,
                    ALPHA, MU, BAND, n_points=2001)
    arc, c = f.primary, f.centrifugal_tension
    ce = BAND.element_mass_per_length * f.element_speed ** 2
    k = MU / math.sin(ALPHA)
    tension = lambda th: np.interp(th, arc.angle, arc.tension)  # noqa: E731
    slope = np.gradient(arc.tension, arc.angle)
    sol = solve_ivp(lambda th, q: [np.interp(th, arc.angle, slope)
                                   + k * (tension(th) - c - ce - q[0])],
                    (0.0, arc.wrap), [0.0], rtol=1e-11, atol=1e-9, max_step=0.002)
    assert f.compression_strand_b == 0.0
    assert sol.y[0, -1] == pytest.approx(f.compression_strand_a, rel=2e-4)


def test_local_capacity_is_the_v_belt_capstan_without_band_sliding_or_mass():
    """No band offset and no masses: the tension is one level T over both wraps and the
    primary's largest push is T (1 - exp(-mu beta_p / sin alpha)), the V-belt Euler-Eytelwein
    limit; the clamping that gives it is where the pushing strand asks exactly that."""
    bare = BandPack(friction=0.09, mass_per_length=0.0, radial_offset=0.0)
    for ratio in (1.0, 2.6):
        fs = local_clamp(ratio, band=bare)
        g = geometry(ratio, C, L)
        f = belt_forces(g.r_primary, g.r_secondary, g.wrap_primary, g.wrap_secondary, W, 50.0,
                        fs, ALPHA, MU, bare)
        t = f.tension_strand_a
        assert f.tension_strand_b == pytest.approx(t, rel=1e-12)
        limit = t * (1.0 - math.exp(-MU * float(g.wrap_primary[0]) / math.sin(ALPHA)))
        assert f.compression_strand_a == pytest.approx(limit, rel=1e-9)
        # a little more clamping holds with margin, a little less cannot build the push
        more = belt_forces(g.r_primary, g.r_secondary, g.wrap_primary, g.wrap_secondary, W, 50.0,
                           1.01 * fs, ALPHA, MU, bare)
        assert more.compression_strand_a < more.tension_strand_a * (
            1.0 - math.exp(-MU * float(g.wrap_primary[0]) / math.sin(ALPHA)))


def test_local_capacity_asks_more_than_eq_22_at_the_small_driver():
    """At i = 2.6 (the small primary) the local capacity asks more clamping than eq. 22 does on
    either pulley, and more (relative to eq. 22) than at i = 1: the push there approaches the
    band tension."""
    def over_eq22(ratio):
        g = geometry(ratio, C, L)
        eq22_s = 50.0 / float(slip_limit_torque(MU, 1.0, g.r_secondary[0], ALPHA))
        return local_clamp(ratio) / eq22_s
    assert over_eq22(2.6) > over_eq22(1.0) > 1.0
