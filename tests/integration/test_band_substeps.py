"""The band nodes on the kernel's own substeps (solver.band_integration = "substeps", issue 13):
one substep is the single-step scheme itself, two double the step and still close the energy
balance, multi-stage integrators keep the band on the solver's step, and (slow) the physics
stays within the issue's 5 % of the single-step model at half its stable step."""
import math

import numpy as np
import pytest
from band_mode_checks import assert_physics_does_not_move

from multibody.inputs import SolverInputs
from multibody.simulate import (BAND_IN_SOLVER, BAND_SUBSTEPS, MAX_BAND_SUBSTEPS, STEP_SAFETY,
                                band_step_limit, band_substep, band_substeps, prepare)
from pushbelt.bind import belt_inputs
from pushbelt.case import load_case
from pushbelt.simulation import run_case

SHORT = {"solver.end_time": 0.004, "solver.steady_window": 0.002,
         "operating.load_ramp_start": 0.0, "operating.load_ramp_duration": 0.002}


def run(overrides):
    return run_case(load_case(None, {**SHORT, **overrides}), return_result=True)


def test_the_substep_is_a_whole_part_of_the_step_within_the_band_limit():
    params, layout, _, _ = prepare(belt_inputs(load_case()))
    limit = STEP_SAFETY * band_step_limit(params, layout)
    for h in (0.5 * limit, limit, 1.01 * limit, 2.0 * limit, 3.7 * limit):
        sub = band_substep(h, params, layout)
        n = h / sub
        assert n == pytest.approx(round(n), abs=1e-9) and sub <= limit * (1 + 1e-12)
        assert round(n) == max(1, math.ceil(h / limit - 1e-9))  # the fewest that fit


def test_only_the_one_evaluation_scheme_takes_band_substeps():
    def solver(integrator, band):
        return SolverInputs(end_time=0.1, step_size="auto", sample_period=1e-4,
                            steady_window=0.05, integrator=integrator, band_integration=band)

    assert band_substeps(solver("VelocityVerlet", BAND_SUBSTEPS))
    assert not band_substeps(solver("VelocityVerlet", BAND_SUBSTEPS), force_user_function=True)
    assert not band_substeps(solver("RK44", BAND_SUBSTEPS))
    assert not band_substeps(solver("VelocityVerlet", BAND_IN_SOLVER))


def test_one_substep_is_the_single_step_scheme():
    """At a step the band allows on its own (one substep) the kernel's band integration is the
    solver's Velocity Verlet: the same trajectory to the recording's float32 resolution over
    the first 0.2 ms (336 steps). The two differ in the last bits (h a / 2 + h a / 2 against
    h a), and the friction's Newton iterations and the band nodes' hints turn such bits into
    micrometres within a millisecond, so the comparison stops before that."""
    step = {"solver.step_size": 5.95238095238095e-7, "solver.end_time": 2e-4,
            "solver.sample_period": 1e-5, "solver.steady_window": 1e-4,
            "operating.load_ramp_duration": 1e-4}
    _, sub = run({**step, "solver.band_integration": BAND_SUBSTEPS})
    _, ref = run({**step, "solver.band_integration": BAND_IN_SOLVER})
    assert sub.meta["band_integration"] == BAND_SUBSTEPS
    assert ref.meta["band_integration"] == BAND_IN_SOLVER
    assert sub.meta["band_step"] == pytest.approx(sub.meta["step_size"], rel=1e-12)
    for name in ("segment_pose", "segment_velocity", "band_position"):
        a, b = getattr(sub, name), getattr(ref, name)
        assert np.allclose(a, b, rtol=1e-6, atol=1e-6 * np.abs(b).max()), name
    for name in ("work_in", "work_diss", "kinetic", "potential"):
        a, b = sub.series(name), ref.series(name)
        assert np.allclose(a, b, rtol=1e-6, atol=1e-6 * np.abs(b).max()), name


def test_two_substeps_double_the_step_and_close_the_energy_balance():
    summary, sub = run({"solver.band_integration": BAND_SUBSTEPS})
    _, ref = run({"solver.band_integration": BAND_IN_SOLVER})  # the band on the solver's step
    meta = sub.meta
    assert ref.meta["band_integration"] == BAND_IN_SOLVER
    assert meta["band_integration"] == BAND_SUBSTEPS
    assert meta["step_size"] / meta["band_step"] == pytest.approx(MAX_BAND_SUBSTEPS)
    assert meta["band_step"] <= STEP_SAFETY * meta["band_step_limit"] * (1 + 1e-12)
    # the band chain set the single-step scheme's step: twice the step, whole per sample
    assert meta["step_size"] > 1.9 * ref.meta["step_size"]
    assert summary["status"] == "complete"
    assert not [w for w in summary["warnings"] if "power balance" in w or "step" in w]
    assert abs(summary["power_balance_error"]) < 0.005


@pytest.mark.slow
@pytest.mark.parametrize("ratio, fraction", [(1.0, 0.4)])
def test_the_physics_does_not_move(ratio, fraction, tmp_path):
    """Issue 13's must-hold at one of its points (the note has all four: i = 1 and 2, 0.4 and
    0.8 x): band_mode_checks.assert_physics_does_not_move."""
    from pushbelt.bind import slip_limit_torque

    base = load_case(None, {"operating.ratio": ratio, "solver.end_time": 0.3})
    torque = fraction * slip_limit_torque(base)
    assert_physics_does_not_move(base.with_overrides({"operating.load_torque": torque}),
                                 BAND_SUBSTEPS, tmp_path)

