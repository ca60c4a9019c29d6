"""Smoke tests of the benchmark harness's pieces (benchmarks/run.py, benchmarks/measure.py).

Nothing here times anything or asserts a speed: the cases, the bare-engine baseline's structure,
the step rule, the slope fit, the target check, the report and the one-process-per-measurement
plumbing.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from benchmarks import measure as M
from benchmarks import run as R
from multibody import kernel as K
from pushbelt.case import load_case


def test_loglog_slope_recovers_a_power_law_exponent():
    ns = [60, 120, 240, 400]
    assert R.loglog_slope(ns, [3.0 * n ** 1.2 for n in ns]) == pytest.approx(1.2, rel=1e-12)
    assert R.loglog_slope([60], [1.0]) is None
    assert R.loglog_slope([60, 60], [1.0, 2.0]) is None


def test_slope_uses_72_to_400_and_falls_back_to_all_points():
    pts = [{"n_elements": n, "c": (100.0 if n == 30 else n ** 1.1)} for n in (30, 72, 120, 400)]
    s, rng = R.slope_of(pts, "c")
    assert rng == [72, 400] and s == pytest.approx(1.1)
    s, rng = R.slope_of(pts[:2], "c")  # only one point in range: the fit over both
    assert rng == [30, 72] and s == pytest.approx(math.log(72 ** 1.1 / 100) / math.log(72 / 30))


def test_above_the_physical_count_the_element_is_thinner_and_the_belt_mass_is_kept():
    from multibody.parameters import belt_parameters
    from pushbelt.bind import belt_inputs

    base = load_case()
    assert M.benchmark_overrides(72, base) == ["belt.n_elements=72"]
    total = {}
    for n in (72, 400):
        case = M.benchmark_case(n, 0.005, 0.01)
        total[n] = belt_parameters(belt_inputs(case)).segment_mass * n
        if n > base.physical_elements:
            assert case.belt.element_thickness == pytest.approx(base.variator.belt_length / n)
            assert case.physical_elements == n
    assert total[400] == pytest.approx(total[72], rel=1e-3)


def test_benchmark_case_reaches_the_default_load_before_the_measured_part():
    case = M.benchmark_case(72, 0.005, 0.02)
    o, s = case.operating, case.solver
    assert o.load_torque == load_case().operating.load_torque
    assert o.load_ramp_start + o.load_ramp_duration <= 0.005 + 1e-12
    assert s.end_time == pytest.approx(0.025) and s.steady_window == pytest.approx(0.02)


def test_step_rule_caps_the_step_below_the_stability_limit():
    from multibody.simulate import IMPLICIT_CHAIN_SAFETY, STEP_SAFETY

    assert M.nice_floor(1.71e-7) == pytest.approx(1.7e-7)
    assert M.nice_floor(1e-6) == pytest.approx(1e-6)
    for n in (72, 400):
        st = M.choose_step(n)  # the default "auto": the model's own step, under the estimate
        assert st["case_step_size"] == "auto"
        assert 0.7 * st["stable_step"] <= st["step_size"] <= STEP_SAFETY * st["stable_step"]
        # with the band chain implicit the saddle's limit binds, and "auto" takes its accuracy
        # share of it (multibody.simulate.IMPLICIT_CHAIN_SAFETY), below STEP_SAFETY
        imp = M.choose_step(n, extra=['solver.band_integration="implicit"'])
        cap = IMPLICIT_CHAIN_SAFETY * imp["stable_step"]
        assert 0.95 * cap <= imp["step_size"] <= cap < STEP_SAFETY * imp["stable_step"]
        assert imp["step_size"] > 1.5 * st["step_size"] if n == 400 else True
        given = M.choose_step(n, extra=["solver.step_size=1e-5"])  # a number above it: capped
        assert 0.7 * given["stable_step"] <= given["step_size"] <= 0.8 * given["stable_step"]
        assert M.choose_step(n, "case", ["solver.step_size=1e-5"])["step_size"] == 1e-5
    assert M.choose_step(400, "case")["step_size"] == M.choose_step(400)["step_size"]


def test_a_refused_segment_count_becomes_the_smallest_accepted_one():
    from pushbelt.simulation import check_segment_count

    n, message = M.admissible_n(30)
    assert n > 30 and "belt.n_elements" in message
    check_segment_count(load_case(overrides=[f"belt.n_elements={n}"]))
    with pytest.raises(ValueError):
        check_segment_count(load_case(overrides=[f"belt.n_elements={n - 1}"]))
    assert M.admissible_n(72) == (72, "")


@pytest.mark.parametrize("band, n_band", [("solver", 216), ("substeps", 0), ("implicit", 0)])
def test_baseline_has_one_relaxed_native_spring_per_neighbour_pair_and_no_user_function(
        band, n_band):
    """The model's own Exudyn bodies: 3 band nodes per reduced segment (multibody.parameters)
    when they are the solver's, none when the kernel carries them on its substeps."""
    import exudyn as exu

    from multibody.system import SOLVERS, solver_settings

    case = M.benchmark_case(72, 0.005, 0.01, [f'solver.band_integration="{band}"'])
    container, mbs, counts = M.build_baseline(case)
    n, nb = counts["segments"], counts["band_nodes"]
    assert (n, nb) == (72, n_band) and counts["springs"] == n + 2 * nb
    kinds = [mbs.GetObject(i)["objectType"] for i in range(mbs.systemData.NumberOfObjects())]
    assert kinds.count("ConnectorSpringDamper") == n + 2 * nb
    assert kinds.count("RigidBody2D") == n and kinds.count("MassPoint2D") == nb
    assert "GenericODE2" not in kinds
    assert mbs.systemData.NumberOfNodes() == n + nb + K.N_DRIVE  # drive, sheave deformation
    springs = [i for i, k in enumerate(kinds) if k == "ConnectorSpringDamper"]
    for i in springs:  # at rest in the initial state
        dist = mbs.GetObjectOutput(i, exu.OutputVariableType.Distance)
        assert dist == pytest.approx(mbs.GetObject(i)["referenceLength"], rel=1e-9, abs=1e-12)
        assert mbs.GetObject(i)["springForceUserFunction"] == 0
    mbs.SolveDynamic(solver_settings(2e-5, 1e-6), solverType=SOLVERS["VelocityVerlet"])
    assert np.all(np.isfinite(mbs.systemData.GetODE2Coordinates()))


def test_floor_is_the_models_own_system_with_the_given_force_function():
    calls = []

    def force(mbs, t, item, q, q_t):
        calls.append(len(q))
        return np.zeros(len(q))

    from multibody.system import SOLVERS, solver_settings

    case = M.benchmark_case(72, 0.005, 0.01, ['solver.band_integration="solver"'])
    container, mbs, counts = M.build_baseline(case, force)
    kinds = [mbs.GetObject(i)["objectType"] for i in range(mbs.systemData.NumberOfObjects())]
    assert kinds.count("GenericODE2") == 1 and "ConnectorSpringDamper" not in kinds
    mbs.SolveDynamic(solver_settings(1e-5, 1e-6), solverType=SOLVERS["VelocityVerlet"])
    assert calls and set(calls) == {3 * 72 + 2 * 216 + K.N_DRIVE}


def _fake_result(points, memory=None):
    result = {"machine": M.machine_info(), "date_utc": "2026-01-01T00:00:00+00:00",
              "git_revision": "abc", "quick": True, "start_time": 0.005, "measured_time": 0.01,
              "points": points, "throughput": {"geometry_ratios": 100000,
                                               "geometry_wall_s": 0.01,
                                               "geometry_ratios_per_s": 1e7,
                                               "hydraulics_wall_s": 0.5,
                                               "hydraulics_simulated_s": 1.0},
              "memory": memory}
    result["slope"], result["slope_range"] = R.slope_of(points, "wall_per_simulated_s")
    result["targets"] = R.check_targets(result)
    return result


def _point(n, cost, base):
    return {"n_elements": n, "n_requested": n, "step_size": 1e-6, "solver": "VelocityVerlet",
            "wall_per_simulated_s": cost, "baseline_wall_per_simulated_s": base,
            "ratio_to_baseline": None if cost is None else cost / base,
            "floor_wall_per_simulated_s": 1.0, "force_function_share": 0.25,
            "wrapper_overhead_share": 0.2, "peak_rss_mb": 100.0}


def test_targets_and_report_follow_the_budget():
    pts = [_point(72, 30.0, 25.0), _point(120, 70.0, 50.0), _point(400, 320.0, 200.0)]
    res = _fake_result(pts, {"n_elements": 400, "peak_rss_mb": 900.0, "end_time": 0.5,
                             "sample_period": 1e-4, "samples": 5001, "method": "equivalent"})
    t = res["targets"]
    assert t["ratio_to_baseline_72"]["met"] is True          # 1.2
    assert t["ratio_to_baseline_400"]["met"] is False        # 1.6
    assert t["wall_per_simulated_s_72"]["met"] is True
    assert t["wall_per_simulated_s_400"]["met"] is False
    assert t["slope_72_400"]["met"] is False and t["slope_72_400"]["value"] > 1.15
    assert t["peak_rss_mb_400_0.5s"]["met"] is True
    assert t["step_halving_slip_change"]["met"] is None
    text, md = R.table(res), R.markdown(res)
    for n in ("72", "120", "400"):
        assert f"| {n} |" in md and n in text
    assert res["machine"]["cpu"] in md and "NOT met" in md


def test_report_survives_a_failed_and_a_substituted_point():
    failed = _point(41, None, 50.0)
    failed.update({"n_requested": 30, "force_function_share": None, "peak_rss_mb": None,
                   "refusal": "belt.n_elements = 30: too coarse", "errors": {"model": "x | boom"}})
    res = _fake_result([failed, _point(72, 30.0, 25.0)])
    assert res["slope"] is None
    md = R.markdown(res)
    assert "41 (for 30)" in md and "boom" in md and "too coarse" in md


def test_a_measurement_runs_in_its_own_process_and_reports_its_peak_memory():
    out = R.run_measurement("throughput", {"ratios": 1000, "hydraulics": 0.01}, timeout=120)
    assert out["geometry_ratios"] == 1000 and out["hydraulics_samples"] > 1
    assert out["peak_rss_mb"] > 10.0
    assert M.peak_rss_mb() > 10.0
