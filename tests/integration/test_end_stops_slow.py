"""The moveable sheaves' end stops in a run (pulleys.end_stops = "ratio_range"; slow: two 0.45 s
runs of the default belt on elastic sheaves, about 1.5 minutes each).

Released at i = 0.83 with twice its equilibrium primary force, the belt climbs the primary
(about -0.2 1/s): without stops it runs past the variator's ratio_min = 0.8 and the summary says
it left the range; with them it halts at 0.8, the summary says the primary sheave pressed its
closed stop, and the energy balance still closes (the stop is a potential with a booked
damper)."""
import pytest

from pushbelt.case import load_case
from pushbelt.simulation import run_case

pytestmark = pytest.mark.slow

BASE = ("solver.end_time=0.45", "solver.steady_window=0.1", "operating.ratio=0.83",
        'operating.primary_control="force"', "operating.primary_force_step=1.0",
        'pulleys.sheave_deformation="elastic"',
        # below i = 0.9 a reduced belt on elastic sheaves is outside its validated range
        # (thrust ratio); here only the sheaves' travel matters
        'belt.reduced_belt_limits="warn"')


def _run(*extra):
    summary = run_case(load_case(overrides=[*BASE, *extra]))
    assert summary["status"] == "complete", summary.get("message")
    return summary


def test_the_belt_halts_at_the_end_of_the_range_on_its_stops_and_runs_past_without():
    free = _run()
    assert free["ratio_end"] < 0.8 * (1.0 - 5e-3), free["ratio_end"]
    assert any("outside the variator's range" in w for w in free["warnings"])

    stopped = _run('pulleys.end_stops="ratio_range"')
    assert stopped["ratio_end"] == pytest.approx(0.8, rel=5e-3)
    assert stopped["ratio_geometric"] == pytest.approx(0.8, rel=5e-3)
    assert not any("outside the variator's range" in w for w in stopped["warnings"])
    assert any("primary sheave pressed its closed end stop" in w for w in stopped["warnings"])
    assert abs(stopped["power_balance_error"]) < 5e-3
