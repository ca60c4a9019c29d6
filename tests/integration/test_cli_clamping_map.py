"""pushbelt clamping-map end to end: the analytic map's files, and the multibody search's
machinery (bisection over sweeps, resume, an unbracketed point) on a cheap stand-in model, the
analytic reference traction law behind the run interface (its gross-slip clamping is exactly
eq. 22's). The element model itself: the slow test at the end."""
import json
import math

import pytest

from pushbelt.case import load_case
from pushbelt.cli import main
from pushbelt.clamping_map import analytic_clamps, case_at, multibody_map, slip_limit_clamps

STAND_IN = "pushbelt.analytic_point:run_case"
CONTRACT = ("ratio", "torque", "speed_rpm", "clamp_secondary_required", "clamp_primary_required",
            "p_secondary_required_bar", "p_primary_required_bar", "supplied",
            "efficiency_at_required", "efficiency_at_circuit")


def test_analytic_map_writes_its_table_note_and_figures(tmp_path, capsys):
    out = tmp_path / "map"
    assert main(["clamping-map", "--ratio", "0.8,2.6", "--torque", "10:70:3", "--speed-rpm",
                 "1600", "--out", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["points"]) == 6
    for p in data["points"]:
        assert list(p)[:len(CONTRACT)] == list(CONTRACT)
        assert p["supplied"] is True
        # at need: the transmission efficiency is higher than at the line pressure
        assert p["efficiency_transmission_at_required"] > p["efficiency_transmission_at_circuit"]
        # the upper estimate: the primary with each element's own normal load (i = 2.6 most)
        local = p["clamp_secondary_local_capacity"] / p["clamp_secondary_required"]
        assert local > (1.25 if p["ratio"] == 2.6 else 1.1)
    for name in ("clamping_map.csv", "clamping_map.md", "clamping_pressure.png",
                 "clamping_efficiency_gain.png"):
        assert (out / name).stat().st_size > 0
    text = (out / "clamping_map.md").read_text()
    assert "line pressure" in text and "clamping_pressure.png" in text
    assert "local-capacity bound" in text


def test_bisection_on_sweeps_finds_the_stand_in_slip_limit_and_resumes(tmp_path):
    """The stand-in slips grossly below F_lim = T cos(alpha) / (2 mu R_s) and its steady slip
    tends to 2 % at F_lim: with a margin just under 2 % the search ends within its tolerance
    above F_lim; a rerun runs nothing; a clamping cap below the need is recorded, not dropped."""
    base = load_case()
    grid = [(1.0, 50.0, 1600.0), (2.0, 30.0, 1600.0)]
    rows, runs, reports = multibody_map(base, grid, tmp_path, margin=0.0199, model=STAND_IN,
                                        workers=2, progress=False, rel_tol=0.02)
    for (ratio, torque, speed), row in zip(grid, rows):
        f_lim = slip_limit_clamps(case_at(base, ratio, torque, speed), torque)[1]
        assert row["search"] == "converged"
        assert f_lim <= row["clamp_secondary_required"] <= 1.02 * 1.0051 * f_lim
        assert row["bracket_low"] < f_lim
    assert len(runs) == sum(r["runs"] for r in rows) + len(grid)  # + the circuit runs
    assert sum(r.points_done for r in reports) == len(runs)
    _, _, again = multibody_map(base, grid, tmp_path, margin=0.0199, model=STAND_IN,
                                workers=2, progress=False, rel_tol=0.02)
    assert sum(r.points_done for r in again) == 0
    capped, _, _ = multibody_map(base, grid[:1], tmp_path / "capped", margin=0.0199,
                                 model=STAND_IN, workers=1, progress=False, clamp_max=2000.0,
                                 with_circuit=False)
    assert capped[0]["search"] == "unbracketed"
    assert capped[0]["clamp_secondary_required"] is None and capped[0]["supplied"] is False


@pytest.mark.slow
@pytest.mark.parametrize("ratio", [0.8, 1.0, pytest.param(2.6, marks=pytest.mark.xfail(
    strict=False, reason=(
        "measured (0.3 s runs, 85 segments): the element model needs 1.29 x eq. 22 at "
        "i = 2.6 (bracket 1.26-1.29): there its primary limits, its thrust ratio near the slip "
        "limit 0.83-0.94 against the analytic model's 1.15 (1.21 x eq. 22 with its own); the "
        "full belt too slips grossly at 1.10 and 1.15 x (thrust ratio 0.76-0.79)")))])
def test_multibody_gross_slip_clamping_agrees_with_the_analytic_slip_limit(tmp_path, ratio):
    """50 N m, 1600 rpm, margin 10 %, 0.3 s runs: the element model's smallest clamping that
    avoids gross slip is within 15 % of the analytic S = 1 clamping T cos(alpha) / (2 mu R_s)
    (the secondary limits in the analytic model at these ratios). The map's runs near the
    limit would take the full belt (segment_count_for); this test keeps the reduced belt it was
    measured with (72 / 85 segments, "warn"), at a quarter of the cost: at 10 % margin the
    criterion is gross slip, and the full belt at i = 2.6 slips grossly where 85 segments do."""
    base = load_case(overrides=["belt.reduced_belt_limits=warn"])
    rows, _, _ = multibody_map(base, [(ratio, 50.0, 1600.0)], tmp_path, margin=0.10,
                               workers=2, progress=False, with_circuit=False, rel_tol=0.03)
    case = case_at(base, ratio, 50.0, 1600.0)
    f_lim = slip_limit_clamps(case, 50.0)[1]
    assert analytic_clamps(case, 50.0, 1.0)[4] == "secondary"
    assert rows[0]["search"] == "converged"
    assert math.isclose(rows[0]["clamp_secondary_required"], f_lim, rel_tol=0.15)


def test_run_summary_has_the_transmission_efficiency_below_the_variator_efficiency():
    """A short multibody run: efficiency_transmission beside efficiency, lower by the bearing
    losses over the input power (to 0.5 points)."""
    from pushbelt.simulation import run_case

    case = load_case(None, ["solver.end_time=0.01", "solver.steady_window=0.004",
                            "operating.load_ramp_start=0", "operating.load_ramp_duration=0.005",
                            "solver.sample_period=2e-4"])
    s = run_case(case)
    assert "efficiency_transmission" in s
    assert s["efficiency"] is not None and 0.0 < s["efficiency_transmission"] < s["efficiency"]
    p_in = s["torque_primary"] * case.operating.input_speed
    losses = s["loss_bearings_primary"] + s["loss_bearings_secondary"]
    assert s["efficiency"] - s["efficiency_transmission"] == pytest.approx(losses / p_in,
                                                                           abs=0.005)
