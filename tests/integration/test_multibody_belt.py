"""The multibody belt against the physics it must reproduce (issue 4's must-holds).

The default run keeps to short reduced-belt runs; the load, convergence and long stability
checks are marked slow (python -m pytest -m slow).
"""
import math

import numpy as np
import pytest

from multibody.kernel import S_GAP
from multibody.layout import LoopPath
from multibody.parameters import BeltInputError
from multibody.result import summarize
from pushbelt.case import load_case
from pushbelt.simulation import check_segment_count, simulate

SHORT = ["solver.end_time=0.04", "solver.steady_window=0.025", "operating.load_torque=0",
         "operating.load_ramp_start=0", "operating.load_ramp_duration=0.005"]
# the overload runs ask how a reduced belt meets its slip limit, outside the range where its
# slip is the full belt's (multibody.segment_limits), so they say "warn"
REDUCED_OVERLOAD = "belt.reduced_belt_limits=warn"


def slip_limit_torque(case):
    """2 mu F_s R_s / cos(alpha) on the secondary (ERRATA eq. 22)."""
    from variator.geometry import geometry

    v = case.variator
    g = geometry(case.operating.ratio, v.center_distance, v.belt_length)
    return (2.0 * v.friction * case.operating.clamp_secondary * float(g.r_secondary[0])
            / math.cos(v.half_wedge_angle))


def loaded(fraction, *extra, ratio=1.0, n=72, end=0.2, window=0.08):
    case = load_case(overrides=[f"operating.ratio={ratio}", f"belt.n_elements={n}"])
    torque = fraction * slip_limit_torque(case)
    return [f"operating.ratio={ratio}", f"belt.n_elements={n}", f"solver.end_time={end}",
            f"solver.steady_window={window}", f"operating.load_torque={torque}",
            "operating.load_ramp_start=0.01", f"operating.load_ramp_duration={end - window - 0.02}",
            *extra]


def run(overrides):
    case = load_case(overrides=list(overrides))
    result = simulate(case)
    return case, result, summarize(result, result.meta["wall_time"])


def belt_path_errors(case, result):
    """Largest distance of any segment's pitch point from the running path [m], largest tilt
    against the path tangent [rad] and deepest face penetration [m] over the run."""
    meta = result.meta
    path = LoopPath(*meta["r_running"], case.variator.center_distance)
    s = np.linspace(0.0, path.length, 40000, endpoint=False)
    pts, tan = path.point(s)
    worst_off, worst_tilt = 0.0, 0.0
    for frame in range(0, len(result.time), max(1, len(result.time) // 40)):
        pose = result.segment_pose[frame].astype(float)
        d = np.linalg.norm(pose[:, None, :2] - pts[None, :, :], axis=2)
        near = d.argmin(axis=1)
        worst_off = max(worst_off, float(d[np.arange(len(pose)), near].max()))
        ang = np.arctan2(tan[near, 1], tan[near, 0])
        tilt = np.angle(np.exp(1j * (pose[:, 2] - ang)))
        worst_tilt = max(worst_tilt, float(np.abs(tilt).max()))
    penetration = float(-result.segment_forces[:, :, S_GAP].min())
    return worst_off, worst_tilt, penetration


def test_no_load_speed_ratio_is_the_geometric_ratio():
    """No load: the mean speed ratio equals the geometric ratio of the sheave positions with
    the chordal effective radii of the pitch, within 0.5 %; the belt stays on its path."""
    case, result, summary = run(SHORT)
    assert summary["status"] == "complete"
    assert summary["speed_ratio"] == pytest.approx(summary["ratio_geometric"], rel=5e-3)
    assert summary["ratio_geometric"] == pytest.approx(case.operating.ratio, rel=5e-3)
    off, tilt, penetration = belt_path_errors(case, result)
    assert off < 1e-3 and tilt < math.radians(5.0) and penetration < 50e-6
    assert np.isfinite(result.scalars).all()


@pytest.mark.slow
def test_full_belt_no_load_speed_ratio_is_the_geometric_ratio():
    """The physical count (156 elements, each with the model's 3 band nodes): the no-load speed
    ratio within 0.5 % of the geometric one (issue 12: the full belt still agrees with the
    analytic model), the belt on its path."""
    case, result, summary = run([*SHORT, f"belt.n_elements={load_case().physical_elements}"])
    assert summary["status"] == "complete"
    assert summary["speed_ratio"] == pytest.approx(summary["ratio_geometric"], rel=5e-3)
    off, tilt, penetration = belt_path_errors(case, result)
    assert off < 1e-3 and tilt < math.radians(5.0) and penetration < 50e-6


def test_too_coarse_a_belt_is_refused_naming_the_smallest_count():
    case = load_case(overrides=["operating.ratio=2.6", "belt.n_elements=60"])
    with pytest.raises(BeltInputError) as err:
        check_segment_count(case)
    message = str(err.value)
    assert "belt.n_elements" in message and "n_elements >=" in message
    n_min = int(message.rsplit(">=", 1)[1].strip().split()[0])
    check_segment_count(load_case(overrides=["operating.ratio=2.6", f"belt.n_elements={n_min}"]))
    with pytest.raises(BeltInputError):
        check_segment_count(load_case(overrides=["operating.ratio=2.6",
                                                 f"belt.n_elements={n_min - 1}"]))


@pytest.mark.slow
def test_moderate_load_micro_slip_torque_and_power_balance():
    """0.4 x the slip-limit torque: micro-slip between 0 and 2 %, the secondary carries the load
    within 2 %, the energy balance closes within 1 % of the input, the play stays bounded."""
    case, result, s = run(loaded(0.4))
    assert s["status"] == "complete"
    assert 0.0 < s["slip"] < 0.02
    assert s["torque_secondary"] == pytest.approx(case.operating.load_torque, rel=0.02)
    assert abs(s["power_balance_error"]) < 0.01
    assert s["gap_total"] < 3.0 * case.belt.total_clearance
    assert 0.85 < s["efficiency"] < 1.0


@pytest.mark.slow
def test_overload_slips_grossly():
    """1.3 x the slip-limit torque: gross slip (slip above 5 % or the secondary stalls)."""
    case, result, s = run(loaded(1.3, REDUCED_OVERLOAD))
    stalled = result.series("omega_s")[-1] < 0.2 * result.series("omega_s")[0]
    assert stalled or s["slip"] > 0.05
    # the transmitted torque saturates near the slip limit
    assert s["torque_secondary"] < 1.05 * slip_limit_torque(case)


@pytest.mark.slow
def test_halving_the_step_changes_slip_and_tension_little():
    """Convergence: halving the step changes steady slip by < 5 % (or 0.05 percentage points)
    and the band tension by < 2 % (with the band on the solver's step, the default; with
    solver.band_integration = "substeps" halving takes the band from two substeps to one and
    moves the band tension by 3.7 %, the substeps' O(step) bias: kernel.band_substeps)."""
    from multibody.simulate import run_step
    from pushbelt.bind import belt_inputs

    h = run_step(belt_inputs(load_case(overrides=loaded(0.4))))[0]  # the "auto" step
    _, _, a = run(loaded(0.4))
    _, _, b = run(loaded(0.4, f"solver.step_size={h / 2!r}"))
    assert abs(a["slip"] - b["slip"]) < max(0.05 * abs(b["slip"]), 5e-4)
    for key in ("band_tension_max", "band_tension_min"):
        assert a[key] == pytest.approx(b[key], rel=0.02)


@pytest.mark.slow
@pytest.mark.parametrize("rpm", [800, 1600, 3000])
def test_segments_stay_on_the_belt_at_speed(rpm):
    """0.5 s at 800, 1600 and 3000 rpm under moderate load: tilt below 5 deg, no face
    penetration above 50 um, no segment more than 1 mm off the belt path."""
    case, result, s = run(loaded(0.3, f"operating.input_speed_rpm={rpm}", end=0.5, window=0.2))
    assert s["status"] == "complete"
    off, tilt, penetration = belt_path_errors(case, result)
    assert off < 1e-3 and tilt < math.radians(5.0) and penetration < 50e-6


def _tension_against_analytic(ratio, n, step):
    """Time-averaged band tension over each wrap against variator.tension (the analytic model
    with the element compression in the clamping balance): the largest relative deviation over
    the active arcs, where the analytic tension changes or the compression builds up."""
    import tempfile

    from postproc.analysis import analyse_run
    from postproc.comparison import analytic_reference
    from postproc.loading import load
    from pushbelt.bind import analytic_point
    from pushbelt.simulation import run_case

    case = load_case(overrides=loaded(0.35, f"solver.step_size={step}", ratio=ratio, n=n))
    with tempfile.TemporaryDirectory() as folder:
        run_case(case, out_dir=folder)
        analysis = analyse_run(load(folder))
    reference = analytic_reference(analytic_point(case))
    worst = 0.0
    for pulley in ("primary", "secondary"):
        model = analysis.tension_wrap[pulley]
        arc = getattr(reference.forces, pulley)
        analytic = np.interp(model.angle, arc.angle, arc.tension)
        compression = np.interp(model.angle, arc.angle, arc.compression)
        varying = np.abs(np.gradient(analytic)) > 1e-9 * analytic.max()
        active = varying | (np.gradient(compression) != 0.0)
        ok = np.isfinite(model.mean) & active
        worst = max(worst, float(np.max(np.abs(model.mean[ok] / analytic[ok] - 1.0))))
    return worst


@pytest.mark.slow
@pytest.mark.parametrize("ratio, n, step", [
    pytest.param(1.0, 72, 5.5e-7, marks=pytest.mark.xfail(strict=False, reason=(
        "at exactly i = 1 the analytic band model has no band sliding (flat tension), while the "
        "belt's ~1 % slip makes the primary saddles run faster and the band slides over the "
        "driver's idle arc: measured max deviation 15.4 % over the active arcs"))),
    (2.0, 80, 5e-7)])
def test_band_tension_follows_the_analytic_profile(ratio, n, step):
    assert _tension_against_analytic(ratio, n, step) < 0.15


@pytest.mark.slow
def test_load_ramp_finds_the_slip_limit():
    """A slow ramp to 1.3 x: the largest torque the belt transmits (5 ms means) lies within
    15 % of the analytic slip limit 2 mu F R / cos(alpha). Measured 1.090 x (the full belt
    1.101 x; with the band on its substeps 1.158 x and 1.064 x: kernel.band_substeps)."""
    case, result, _ = run(loaded(1.3, REDUCED_OVERLOAD, end=0.4, window=0.02))
    t = result.time
    w = 50
    integral = result.series("int_torque_belt_s")
    transmitted = (integral[w:] - integral[:-w]) / (t[w:] - t[:-w])
    assert transmitted.max() == pytest.approx(slip_limit_torque(case), rel=0.15)


@pytest.mark.slow
def test_velocity_verlet_agrees_with_rk44():
    """VelocityVerlet is marked experimental in Exudyn: the same case with RK44 (4 stages,
    forces at every stage) gives the same steady slip and torque. RK44 keeps the explicit
    friction law, whose step limit falls with v_eps (at the default 0.003 m/s RK44 would need
    about 1.6e-7 s): both run at 0.03 m/s, so the test also checks that Velocity Verlet's
    implicit friction and RK44's explicit one agree."""
    veps = "contact.friction_velocity=0.03"
    _, _, vv = run(loaded(0.4, veps))
    _, _, rk = run(loaded(0.4, veps, "solver.integrator=RK44"))
    assert vv["slip"] == pytest.approx(rk["slip"], rel=0.05)
    assert vv["torque_secondary"] == pytest.approx(rk["torque_secondary"], rel=0.01)


@pytest.mark.slow
def test_motor_driveline_settles_to_its_hand_steady_state():
    """Primary driven through the driveline (ERRATA 25): the induction motor settles where its
    torque slope (omega_set - omega_m) carries the shaft torque, and the energy balance holds."""
    # the motor's slip settles with J / slope ~ 0.03 s: a short ramp and a late window
    case, result, s = run(loaded(0.3, "operating.drive=motor", "operating.load_ramp_duration=0.05",
                                 end=0.25))
    m = result.window(s["window_start"], s["window_end"])
    omega_set = case.operating.input_speed
    torque = float(np.mean(result.series("torque_in")[m]))
    expected = omega_set - torque / case.pulleys.motor_speed_slope
    assert float(np.mean(result.series("omega_m")[m])) == pytest.approx(expected, rel=5e-3)
    assert s["torque_secondary"] == pytest.approx(case.operating.load_torque, rel=0.02)
    assert abs(s["power_balance_error"]) < 0.01
