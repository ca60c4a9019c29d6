"""Reports by heading: the run and the sweep report keep every heading and figure they had
before the report was split into one function per heading (the lists below were read off the
old write_run_report / write_sweep_report), a new heading is one entry of a list, and a figure
that fails to draw is listed as not drawn instead of losing the report."""
import math
from functools import partial
from pathlib import Path

import numpy as np
import pytest

from postproc import report as REPORT
from postproc.comparison import AnalyticReference
from postproc.loading import ResultsError, SweepResults, load_run
from postproc.report_parts import Figure

# the headings of the old code, in order (plus the frame strip added since) ("Notes" only when there are notes, the point-by-point
# table only with a reference and complete points)
RUN_HEADINGS = ["# Report: ", "## Notes", "## Slip", "## Gaps", "## The belt in motion",
                "## Tension and compression profiles", "## Flank band and spin point",
                "## Thrust ratio", "## Efficiency, losses and fluctuation",
                "## Multibody vs analytic"]
SWEEP_HEADINGS = ["# Report: sweep ", "## Notes", "## Traction curves", "## Slip-limit torque",
                  "## Efficiency and power loss",
                  "## Fluctuation of clamping force and pressure (RMS about the mean, eq. 34)",
                  "## Thrust ratio and gaps", "## Multibody vs analytic, point by point"]
RUN_FIGURES = {"slip_time.png", "wrap_sliding.png", "gap_distribution.png", "gap_load.png",
               "wrap_profiles.png", "path_profiles.png", "flank_sliding.png", "thrust_ratio.png",
               "clamping_time.png", "frame_strip.png", "ratio_time.png",
               "spiral_running.png"}
# what the old write_sweep_report drew for the synthetic sweep below
SWEEP_FIGURES = {"traction_speeds.png", "traction_ratios.png", "slip_torque.png",
                 "efficiency_load.png", "efficiency_clamp.png", "power_loss_load.png",
                 "rms_f_s_load.png", "rms_f_s_speed.png", "thrust_ratio.png", "gap_load.png"}


def headings(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.startswith("#")]


def assert_headings(text, expected):
    found = headings(text)
    assert len(found) == len(expected), found
    for line, want in zip(found, expected):
        assert line.startswith(want), (line, want)


@pytest.fixture(scope="module")
def synthetic_run(tmp_path_factory):
    from tests.unit.test_postproc_synthetic import write_synthetic_run

    folder = tmp_path_factory.mktemp("run")
    write_synthetic_run(folder)
    return folder


def test_the_run_report_keeps_every_heading_and_figure(synthetic_run, tmp_path):
    run = load_run(synthetic_run)
    run.notes.append("a note, so that the Notes heading is written")
    ref = AnalyticReference(values={"slip_limit_torque": 120.0, "thrust_ratio_no_load": 1.1},
                            forces=None)
    out = REPORT.write_run_report(run, tmp_path / "report", ref)
    text = Path(out["report"]).read_text()
    assert_headings(text, RUN_HEADINGS)
    assert set(out["figures"]) == RUN_FIGURES
    assert "not drawn" not in text and "analytic profile missing" in text


def test_a_coupled_run_adds_its_ratio_with_the_pressures(tmp_path):
    """A run with the circuit's series (hydraulics.enabled) gets the shift figure with the
    cylinder pressures and the spool; the series are read back in SI as written."""
    from tests.unit.test_postproc_synthetic import write_synthetic_run

    t = np.linspace(0.0, 0.04, 201)
    write_synthetic_run(tmp_path / "run", extra={
        "hydraulics_time": t, "hydraulics_p_primary": 20e5 + 5e7 * t,
        "hydraulics_p_secondary": np.full_like(t, 47e5),
        "hydraulics_spool": np.where(t > 0.01, 1.0, 0.0)})
    run = load_run(tmp_path / "run")
    assert run.hydraulics["p_primary"][-1] == pytest.approx(40e5)
    ref = AnalyticReference(values={"slip_limit_torque": 120.0, "thrust_ratio_no_load": 1.1},
                            forces=None)
    out = REPORT.write_run_report(run, tmp_path / "report", ref)
    assert set(out["figures"]) == RUN_FIGURES | {"ratio_pressures.png"}
    assert "not drawn" not in Path(out["report"]).read_text()


def synthetic_sweep(folder) -> SweepResults:
    """A crossed sweep of speed, ratio, clamping force and load with every column the report
    reads, traction following a saturating law (tanh) so that each group has a slip limit."""
    rows, n = [], 0
    for speed in (800.0, 1600.0):
        for ratio in (1.0, 2.6):
            for clamp in (8000.0, 12000.0):
                for load in (20.0, 60.0, 100.0, 140.0):
                    t_max = 2 * 0.15 * clamp * 0.05 / math.cos(math.radians(13))
                    trac = 0.15 * min(load / t_max, 1.0)
                    slip = 0.02 * trac / 0.15 if load < t_max else 0.2
                    n += 1
                    rows.append({
                        "point_id": f"p{n:03d}", "model": "synthetic", "status": "complete",
                        "operating.input_speed_rpm": speed, "operating.ratio": ratio,
                        "operating.clamp_secondary": clamp, "operating.load_torque": load,
                        "slip": slip, "traction_secondary": trac,
                        "efficiency": 0.95 - 1e-4 * load + 1e-6 * clamp,
                        "torque_primary": load / ratio, "torque_secondary": load,
                        "speed_ratio": ratio / (1 - slip), "thrust_ratio": 1.0 + trac,
                        "gap_total": 1e-4 + 1e-6 * load, "clamp_secondary": clamp,
                        "clamp_secondary_fluctuation": 10.0 + 0.1 * load + 1e-3 * speed})
    columns = list(rows[0])
    base = {"variator": {"friction": 0.15}, "operating": {"input_speed_rpm": 1600.0}}
    return SweepResults(path=folder, rows=rows, columns=columns, case=base,
                        notes=["a note of the table"])


def test_the_sweep_report_keeps_every_heading_and_figure(tmp_path):
    sweep = synthetic_sweep(tmp_path)

    def reference(row):
        return AnalyticReference(values={"slip_limit_torque": 100.0, "slip": 0.01,
                                         "efficiency": 0.97}, forces=None)

    out = REPORT.write_sweep_report(sweep, tmp_path / "report", reference)
    text = Path(out["report"]).read_text()
    assert_headings(text, SWEEP_HEADINGS)
    assert set(out["figures"]) == SWEEP_FIGURES
    assert out["points"] == len(sweep.rows) and "not drawn" not in text
    # without a reference the point-by-point table is left out, nothing else
    text = Path(REPORT.write_sweep_report(sweep, tmp_path / "bare")["report"]).read_text()
    assert_headings(text, SWEEP_HEADINGS[:-1])


def test_a_new_heading_is_one_entry_and_a_failing_figure_is_listed(tmp_path):
    def broken(path):
        raise RuntimeError("no data")

    def extra(ctx):
        return ["## Extra", "", f"- {len(ctx.rows)} rows", Figure("extra.png", "An extra", broken),
                ("line.png", "A line", partial(np.savetxt, X=np.zeros(2)))]

    sweep = synthetic_sweep(tmp_path)
    ctx = REPORT.SWEEP.sweep_context(sweep)
    report = REPORT.assemble((*REPORT.SWEEP_HEADINGS[:2], extra), ctx, tmp_path / "r")
    text = report.read_text()
    assert headings(text)[-1] == "## Extra"
    assert "- An extra: not drawn (RuntimeError: no data)" in text
    assert "![A line](line.png)" in text and (tmp_path / "r" / "line.png").exists()


def test_the_report_lists_are_the_heading_functions_in_order():
    assert len(REPORT.RUN_HEADINGS) == len(RUN_HEADINGS)
    assert len(REPORT.SWEEP_HEADINGS) == len(SWEEP_HEADINGS)
    assert all(callable(h) for h in (*REPORT.RUN_HEADINGS, *REPORT.SWEEP_HEADINGS))


def test_the_gross_sliding_threshold_is_the_runs_own_friction_velocity(synthetic_run):
    from postproc.analysis import analyse_run
    from postproc.slip import gross_threshold

    run = load_run(synthetic_run)
    assert analyse_run(run).sliding["primary"].threshold == pytest.approx(
        gross_threshold(run.case["contact"]["friction_velocity"]), rel=1e-12)
    run.case["contact"]["friction_velocity"] = 0.03
    assert analyse_run(run).sliding["secondary"].threshold == pytest.approx(
        gross_threshold(0.03), rel=1e-12)
    del run.case["contact"]["friction_velocity"]
    with pytest.raises(ResultsError, match="contact.friction_velocity"):
        analyse_run(run)
