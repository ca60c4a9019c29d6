"""A case that asks for more segments or more clamping runs without the user touching the step
(solver.step_size = "auto", the default), and a run whose power balance misses 1 % says so in
its summary's warnings (issue 13). Short runs (5 ms, the load ramped in over 2 ms)."""
import pytest

from pushbelt.case import load_case
from pushbelt.simulation import run_case

SHORT = ["solver.end_time=0.005", "solver.steady_window=0.002", "operating.load_ramp_start=0",
         "operating.load_ramp_duration=0.002"]


def run(overrides):
    summary, result = run_case(load_case(None, SHORT + overrides), return_result=True)
    return summary, result.meta


@pytest.mark.parametrize("overrides", [["belt.n_elements=156"],
                                       ["operating.clamp_secondary=48000"]],
                         ids=["156 segments", "48 kN"])
def test_more_segments_or_more_clamping_run_at_the_chosen_step(overrides):
    summary, meta = run(overrides)
    assert summary["status"] == "complete"
    assert summary["simulated_time"] == pytest.approx(0.005, abs=summary["step_size"])
    assert summary["step_size"] == meta["step_size"] < meta["stable_step"]
    assert meta["step_rule"] == "auto"
    assert not any("step" in w and "stable" in w for w in summary["warnings"])
    assert abs(summary["power_balance_error"]) < 0.01  # a clean energy balance at that step


def test_the_former_default_step_runs_clean_at_48_kN_with_the_implicit_friction():
    """The issue's example: 60 segments at 48 kN with the former fixed default 6.25e-7 s missed
    its power balance by 16 % while the friction was explicit (its rate mu N / (v_eps m) grows
    with the clamping). Velocity Verlet now takes each contact's friction with its end-of-step
    velocity: the same step is under the estimate and the balance closes."""
    summary, meta = run(["operating.clamp_secondary=48000", "solver.step_size=6.25e-7"])
    assert summary["status"] == "complete" and meta["friction_scheme"] == "implicit"
    assert summary["step_size"] == 6.25e-7 < meta["stable_step"]
    assert abs(summary["power_balance_error"]) < 0.01 and summary["warnings"] == []


def test_a_step_too_large_for_explicit_friction_is_flagged_in_the_summary():
    """A multi-stage scheme keeps the explicit friction law: RK44 at 48 kN and 4.4e-7 s is far
    above the friction's limit (5.5e-8 s at v_eps = 0.003 m/s); the run completes, its power
    balance misses by far more than 1 %, and the summary says both instead of passing as
    clean."""
    summary, meta = run(["operating.clamp_secondary=48000", "solver.step_size=4.4e-7",
                         "solver.integrator=RK44"])
    assert summary["status"] == "complete" and meta["friction_scheme"] == "explicit"
    assert summary["step_size"] > meta["stable_step"]
    assert abs(summary["power_balance_error"]) > 0.01
    text = " ".join(summary["warnings"])
    assert "power balance error" in text and "above the estimated stable step" in text
