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
        "measured on the final model (crowns following the running circles): 72 segments, "
        "tight-strand tension -5.1 % (5 % allowed); slip -10 %, torque +0.96 %, thrust ratio "
        "-4.3 %, slack -1.7 % within; the full belt's window still drifts"))),
    (1.0, 0.4),  # within every tolerance at 72 segments since the crown fix (README)
    pytest.param(2.0, 0.4, marks=pytest.mark.xfail(strict=False, reason=(
        "not re-measured on the final model; before the crown fix 68 segments missed the strand "
        "tensions by +6.4 / +9.1 %"))),
    pytest.param(2.0, 0.8, marks=pytest.mark.xfail(strict=False, reason=(
        "measured on the final model: 72 segments, neither window steady (slip +27 %, strands "
        "-9 / -15 %)"))),
])
def test_smallest_allowed_belt_agrees_with_the_full_belt(ratio, fraction):
    base = load_case(None, {"operating.ratio": ratio, **RUN})
    base = base.with_overrides({"operating.load_torque": fraction * slip_limit_torque(base)})
    coarse = summary(base, smallest_segment_count(base))
    full = summary(base, base.physical_elements)
    assert coarse["status"] == full["status"] == "complete"
    failed = {q: (coarse[q], full[q]) for q in TOLERANCES if not within(q, coarse[q], full[q])}
    assert not failed, f"outside the tolerances (reduced, full): {failed}"
