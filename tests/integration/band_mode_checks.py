"""Issue 13's must-hold for a band integration mode, shared by the slow tests of the modes: the
case run in the mode against the band on the solver's step at half its stable step."""
import pytest

from multibody.simulate import BAND_IN_SOLVER, run_step
from postproc.reduction import strand_tensions
from pushbelt.bind import belt_inputs
from pushbelt.simulation import run_case, write_results


def assert_physics_does_not_move(case, mode, folder):
    """Steady slip, secondary torque, band tension at the wrap ends and efficiency within 5 %
    of the single-step model at half its stable step; power balance within 0.5 %."""
    single = case.with_overrides({"solver.band_integration": BAND_IN_SOLVER})
    reference = single.with_overrides(
        {"solver.step_size": 0.5 * run_step(belt_inputs(single))[1]})
    runs = {}
    for name, c in ((mode, case.with_overrides({"solver.band_integration": mode})),
                    ("reference", reference)):
        summary, result = run_case(c, return_result=True)
        write_results(folder / name, result, summary, c)
        runs[name] = summary, strand_tensions(folder / name / "results.npz")
    (s, ts), (r, tr) = runs[mode], runs["reference"]
    assert abs(s["power_balance_error"]) < 0.005
    assert s["slip"] == pytest.approx(r["slip"], rel=0.05)
    for key in ("torque_secondary", "efficiency"):
        assert s[key] == pytest.approx(r[key], rel=0.05), key
    assert ts == pytest.approx(tr, rel=0.05)
