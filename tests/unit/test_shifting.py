"""Ratio shifting (issue 14) without a run: the kernel's "force" switch at the release, the
equilibrium readings and step arithmetic, the ratio fit of the summary, the CMM creep law's
limits and geometry, and the case's refusals of primary_control combinations."""
import math

import numpy as np
import pytest

from multibody import kernel as K
from multibody.release import ReleaseWatch, equilibrium_forces, released_force
from multibody.result import SHIFT_KEYS, ratio_fit
from multibody.simulate import _initial_hints, initial_coordinates, prepare
from pushbelt.bind import belt_inputs
from pushbelt.case import CaseError, load_case
from variator.geometry import geometry
from variator.shifting import (angle_factor, cmm_delta, geometric_gain, log_imbalance,
                               ratio_rate, shift_rate_s)

C, L = 0.26, 0.858
ALPHA = math.radians(13.0)


def _kernel_state(overrides=()):
    case = load_case(overrides=list(overrides))
    params, layout, par, drive0 = prepare(belt_inputs(case))
    q, v = initial_coordinates(layout, drive0)
    return params, par, q, v, _initial_hints(layout, params.n_band_nodes)


def _applied_primary(par, q, v, params, hint, t):
    buf = K.make_buffers(par, params.n_segments, hint)
    K.belt_forces(t, q, v, *buf)
    return buf.acc[K.A_CLAMP_P], buf.acc


def test_force_control_switches_at_the_release_time_in_the_kernel():
    """Before P_CTRL_RELEASE the controller's force clamps the primary, from it on the set
    force; the case's "force" control puts its release there; "ratio" never releases."""
    params, par, q, v, hint = _kernel_state(['operating.primary_control="force"',
                                            "operating.clamp_primary=12345.0"])
    release = par[K.P_CTRL_RELEASE]
    case = load_case(overrides=['operating.primary_control="force"'])
    assert release == pytest.approx(case.timing.ramp_end + case.operating.equilibrium_interval)
    assert par[K.P_CLAMP_P_SET] == 12345.0
    before, _ = _applied_primary(par, q, v, params, hint, release * (1 - 1e-9))
    at, acc = _applied_primary(par, q, v, params, hint, release)
    after, _ = _applied_primary(par, q, v, params, hint, 2 * release)
    assert before == pytest.approx(par[K.P_CLAMP_P_FF], rel=1e-6)  # the t = 0 equilibrium
    assert at == after == 12345.0 and acc[K.A_CLAMP_P_DES] == 12345.0
    _, ratio_par, _, _, _ = _kernel_state()
    assert ratio_par[K.P_CTRL_RELEASE] == 0.0  # "ratio": the kernel never releases


def test_released_kernel_freezes_the_controller_integral():
    params, par, q, v, hint = _kernel_state(['operating.primary_control="force"',
                                            "operating.clamp_primary=9000.0"])
    buf = K.make_buffers(par, params.n_segments, hint)
    q = q.copy()
    q[-K.N_DRIVE + K.D_X_P] += 1e-6  # a travel error the controller would integrate
    t0 = par[K.P_CTRL_RELEASE]
    for t in (t0, t0 + 1e-3, t0 + 2e-3):
        K.belt_forces(t, q, v, *buf)
    assert buf.acc[K.A_CTRL_INT] == 0.0


def test_equilibrium_readings_and_the_relative_step():
    """The mean forces are the integrals' differences over the interval; "auto" applies
    F_eq (1 + step), a number is taken as it is; the watch sets P_CLAMP_P_SET at the release."""
    assert equilibrium_forces(100.0, 50.0, 1.0, 190.0, 130.0, 1.01) == pytest.approx(
        (9000.0, 8000.0))
    with pytest.raises(ValueError):
        equilibrium_forces(0.0, 0.0, 1.0, 1.0, 1.0, 1.0)
    assert released_force("auto", 0.1, 9000.0) == pytest.approx(9900.0)
    assert released_force("auto", -0.2, 9000.0) == pytest.approx(7200.0)
    assert released_force(12000.0, 0.0, 9000.0) == 12000.0

    class Control:
        release_time, equilibrium_interval = 0.2, 0.01
        primary_control, clamp_primary, primary_force_step = "force", "auto", 0.1

    state, par, acc = {}, np.zeros(len(K.PAR_NAMES)), np.zeros(len(K.ACC_NAMES))
    watch = ReleaseWatch(Control, state)
    f_s = 8000.0
    for t in np.arange(0.0, 0.25, 1e-3):  # a kernel integrating its call's forces backwards
        if t >= watch.next_event:
            watch(t, acc, par)
        # held at 9 kN over the interval, other forces before it and after the release
        f_p = 9000.0 if 0.19 <= t < 0.2 - 1e-9 else 20000.0
        dt = t - acc[K.A_T_LAST]
        acc[K.A_INT_CLAMP_P] += f_p * dt
        acc[K.A_INT_CLAMP_S] += f_s * dt
        acc[K.A_T_LAST] = t
    meta = watch.metadata()
    assert meta["force_equilibrium_primary"] == pytest.approx(9000.0)
    assert meta["force_equilibrium_secondary"] == pytest.approx(8000.0)
    assert par[K.P_CLAMP_P_SET] == pytest.approx(9900.0) == meta["clamp_primary_set"]
    assert watch.next_event == math.inf


def test_ratio_rate_is_the_slope_of_a_synthetic_ramp():
    t = np.linspace(0.2, 0.4, 201)
    noise = 1e-5 * np.sin(2 * np.pi * 170 * t)
    start, end, rate = ratio_fit(t, 1.0 - 0.05 * (t - 0.2) + noise)
    assert rate == pytest.approx(-0.05, rel=2e-3)
    assert start == pytest.approx(1.0, abs=2e-5) and end == pytest.approx(0.99, abs=2e-5)
    assert all(math.isnan(x) for x in ratio_fit(t[:1], t[:1]))
    assert SHIFT_KEYS == ("ratio_start", "ratio_end", "ratio_rate", "thrust_ratio_equilibrium")


def test_sweep_table_carries_the_shift_keys():
    from pushbelt.sweep import RUN_COLUMNS

    assert set(SHIFT_KEYS) <= set(RUN_COLUMNS)


# --- the CMM law -------------------------------------------------------------------------------
def _rate(omega=167.6, delta=1e-3, ratio=1.0, imbalance=0.1):
    return ratio_rate(omega, delta, ALPHA, ratio, imbalance, C, L)


def test_cmm_law_is_zero_at_equilibrium_and_signed_by_the_imbalance():
    assert _rate(imbalance=0.0) == 0.0
    assert log_imbalance(1.2, 1.2) == 0.0
    # more primary force: the belt climbs the primary, s = R_p / R_s rises, i falls
    assert _rate(imbalance=+0.1) < 0.0 < _rate(imbalance=-0.1)
    assert _rate(imbalance=0.1) == pytest.approx(-_rate(imbalance=-0.1))
    assert shift_rate_s(167.6, 1e-3, ALPHA, 1.0, 0.1, C, L) > 0.0


def test_cmm_law_is_proportional_to_speed_deformation_and_imbalance():
    base = _rate()
    assert _rate(omega=2 * 167.6) == pytest.approx(2 * base)
    assert _rate(delta=3e-3) == pytest.approx(3 * base)
    assert _rate(imbalance=0.05) == pytest.approx(0.5 * base)
    # at i = 1: d i/dt = -ds/dt = -omega D (1 + cos^2 b) / sin(2 b) g(1) x, g(1) = 2
    expected = -167.6 * 1e-3 * (1 + math.cos(ALPHA) ** 2) / math.sin(2 * ALPHA) * 2.0 * 0.1
    assert base == pytest.approx(expected, rel=1e-9)
    assert angle_factor(ALPHA) == pytest.approx(4.447, rel=1e-3)


def test_cmm_delta_is_the_rigs_measured_law():
    assert cmm_delta(20e3) == pytest.approx(1e-3)
    assert cmm_delta(8e3) == pytest.approx(0.76e-3)


@pytest.mark.parametrize("s", [0.5, 1.0, 1.25])
def test_geometric_gain_is_rp_ds_drp_at_fixed_belt_length(s):
    """g(s) = R_p ds/dR_p by central differences of variator.geometry (L, C fixed)."""
    h = 1e-6
    g_lo, g_hi = geometry([1 / (s * (1 - h)), 1 / (s * (1 + h))], C, L).r_primary
    r_p = geometry(1 / s, C, L).r_primary[0]
    fd = r_p * (2 * s * h) / (g_hi - g_lo)
    assert geometric_gain(s, C, L) == pytest.approx(fd, rel=1e-5)
    if s == 1.0:
        assert geometric_gain(1.0, C, L) == pytest.approx(2.0, rel=1e-12)


# --- case errors ------------------------------------------------------------------------------
def test_hydraulic_control_needs_the_circuit_and_names_both_keys():
    with pytest.raises(CaseError) as err:
        load_case(overrides=['operating.primary_control="hydraulic"'])
    assert "operating.primary_control" in str(err.value) and "hydraulics.enabled" in str(
        err.value)
    load_case(overrides=['operating.primary_control="hydraulic"', "hydraulics.enabled=true"])


@pytest.mark.parametrize("overrides, key", [
    (['operating.primary_control="force"', "hydraulics.enabled=true"],
     "operating.primary_control"),
    (["operating.primary_force_step=0.1", "operating.clamp_primary=9000"],
     "operating.primary_force_step"),
    (['operating.primary_control="force"', "operating.equilibrium_interval=0.2"],
     "operating.equilibrium_interval"),
    (['operating.primary_control="torque"'], "operating.primary_control"),
    (["operating.clamp_primary=-1"], "operating.clamp_primary"),
    (["operating.primary_force_step=2"], "operating.primary_force_step"),
])
def test_bad_primary_control_inputs_are_refused_naming_the_key(overrides, key):
    with pytest.raises(CaseError) as err:
        load_case(overrides=overrides)
    assert err.value.key == key


def test_ratio_control_is_the_default_and_releases_never():
    case = load_case()
    assert case.operating.primary_control == "ratio" and case.release_time == 0.0
    assert case.operating.clamp_primary == "auto" and case.operating.primary_force_step == 0.0
