"""Issue 12's must-holds: the smallest belt the model allows tells the same story as the full
belt (the physical count L / t, every element with the model's 3 band nodes), at i = 1 and
away from 1 (i = 0.8, 2.6).

The smallest allowed belt depends on the load (multibody.segment_limits): up to 0.5 x the slip
limit 2 mu F_s R_s / cos(alpha) the coarsest the model runs (72 segments; at i = 2.6 the pitch
angle asks 95), above it the physical count, because no reduced belt measured up to 140
segments stays within at 0.8 x (README, "Reduced belts"): at 0.8 x the must-hold holds by the
limit itself (tests/unit/test_segment_limits.py), so only the 0.4 x points run here.

Each point runs both belts for 0.45 s (load ramp 0.02-0.1 s, window 0.3-0.45 s) at 0.85 x each
one's stable step, as `pushbelt reduction` does; the full belt takes 10-25 minutes. Slow.
"""
import tempfile
from pathlib import Path

import pytest

from postproc.reduction import TOLERANCES, strand_tensions, within
from pushbelt.analytic_point import slip_limit_torque
from pushbelt.case import load_case
from pushbelt.commands.reduction import step_for
from pushbelt.simulation import run_case, smallest_segment_count

RUN = {"solver.end_time": 0.45, "solver.steady_window": 0.15, "operating.load_ramp_start": 0.02,
       "operating.load_ramp_duration": 0.08}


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
    (1.0, 0.4),  # 72 segments within every tolerance (README, "Reduced belts")
    (0.8, 0.4),  # 72 segments within every tolerance
    (2.6, 0.4),  # 95 segments (the pitch-angle limit): slip +14.5 %, the rest within
])
def test_smallest_allowed_belt_agrees_with_the_full_belt(ratio, fraction):
    base = load_case(None, {"operating.ratio": ratio, **RUN})
    base = base.with_overrides({"operating.load_torque": fraction * slip_limit_torque(base)})
    coarse = summary(base, smallest_segment_count(base))
    full = summary(base, base.physical_elements)
    assert coarse["status"] == full["status"] == "complete"
    assert abs(full["power_balance_error"]) < 0.01  # the full belt's balance (issue 12)
    failed = {q: (coarse[q], full[q]) for q in TOLERANCES if not within(q, coarse[q], full[q])}
    assert not failed, f"outside the tolerances (reduced, full): {failed}"
