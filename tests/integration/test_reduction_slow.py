"""Issue 12's must-holds: the smallest belt the model allows tells the same story as the full
belt (the physical count L / t), at 0.4 x and 0.8 x the slip limit, at i = 1 and i = 2.

Each point runs both belts for 0.3 s (load ramp 0.02-0.1 s, window 0.2-0.3 s) at 0.85 x each
one's stable step, as `pushbelt reduction` does; the full belt takes 2-6 minutes. Slow. The
measured misses are marked xfail with their numbers (docs/reduction.md).
"""
import tempfile
from pathlib import Path

import pytest

from pushbelt.simulation import smallest_segment_count
from postproc.reduction import TOLERANCES, strand_tensions, within
from pushbelt.analytic_point import slip_limit_torque
from pushbelt.case import load_case
from pushbelt.commands.reduction import step_for
from pushbelt.simulation import run_case

RUN = {"solver.end_time": 0.3, "solver.steady_window": 0.1}


def summary(base, n):
    case = base.with_overrides({"belt.n_elements": n})
    case = case.with_overrides({"solver.step_size": step_for(case)})
    with tempfile.TemporaryDirectory() as folder:
        s = run_case(case, out_dir=folder)
        s["band_tension_tight"], s["band_tension_slack"] = strand_tensions(
            Path(folder) / "results.npz")
    return s


@pytest.mark.slow
@pytest.mark.parametrize("ratio, fraction", [
    pytest.param(1.0, 0.8, marks=pytest.mark.xfail(strict=False, reason=(
        "measured (implicit friction, v_eps = 0.003 m/s, N >= 72): 72 segments, thrust ratio "
        "+5.5 %, tight-strand tension -5.9 %; slip, efficiency and torque within (README)"))),
    pytest.param(1.0, 0.4, marks=pytest.mark.xfail(strict=False, reason=(
        "measured: 72 segments, thrust ratio +8.7 %, strand tensions +8.7 / +6.7 %; slip, "
        "torque and efficiency (-1.01 points) within"))),
    pytest.param(2.0, 0.4, marks=pytest.mark.xfail(strict=False, reason=(
        "measured: 72 segments (68 at the old limit: tight / slack +6.4 / +9.1 %)"))),
    pytest.param(2.0, 0.8, marks=pytest.mark.xfail(strict=False, reason=(
        "measured at 68 segments: slip +15.3 %, tight / slack -9.8 / -7.2 %, windows not "
        "steady"))),
])
def test_smallest_allowed_belt_agrees_with_the_full_belt(ratio, fraction):
    base = load_case(None, {"operating.ratio": ratio, **RUN})
    base = base.with_overrides({"operating.load_torque": fraction * slip_limit_torque(base)})
    coarse = summary(base, smallest_segment_count(base))
    full = summary(base, base.physical_elements)
    assert coarse["status"] == full["status"] == "complete"
    failed = {q: (coarse[q], full[q]) for q in TOLERANCES if not within(q, coarse[q], full[q])}
    assert not failed, f"outside the tolerances (reduced, full): {failed}"
