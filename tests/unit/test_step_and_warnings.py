"""solver.step_size = "auto" and the summary's warnings, without running the model.

The auto step is the stated share of the stable-step estimate, on whole steps per sample period
(and per run); a number overrides it. The warnings say when a run is not a clean result: a step
above the estimate, a power balance beyond 1 %, a slip still drifting over the window. Sweep
tables carry them in a new folder and keep an older folder's header."""
import math

import numpy as np
import pytest

from multibody.result import (POWER_BALANCE_LIMIT, REDUCED_TRACTION_LIMIT, SCALARS,
                              STEADY_SLIP_DRIFT, BeltResult, reduction_warnings, run_warnings,
                              slip_drift, summarize)
from multibody.simulate import (AUTO_STEP, FRICTION_SAFETY, STEP_SAFETY, auto_step, auto_target,
                                step_size_of)
from multibody.inputs import SolverInputs
from pushbelt.case import CaseError, load_case


@pytest.mark.parametrize("limit", [1.32e-6, 5.36e-7, 2.1e-7, 3.3e-5])
@pytest.mark.parametrize("sample_period, end_time", [(1e-4, 0.25), (2e-4, 0.004), (1e-4, 0.0101)])
def test_auto_step_is_below_the_safety_share_on_whole_steps(limit, sample_period, end_time):
    target = STEP_SAFETY * limit
    h = auto_step(target, sample_period, end_time)
    assert h <= target * (1.0 + 1e-12)
    periods = end_time / sample_period
    span = sample_period if abs(periods - round(periods)) < 1e-9 else end_time
    k = span / h
    assert abs(k - round(k)) < 1e-9 * k  # a whole number of steps
    assert span / (round(k) - 1) > target or round(k) == 1  # the largest such step
    steps = end_time / h
    if span == sample_period:  # the run ends on a step too
        assert abs(steps - round(steps)) < 1e-6


def test_a_number_overrides_auto():
    sol = SolverInputs(end_time=0.25, step_size=7e-7, sample_period=1e-4, steady_window=0.1,
                       integrator="VelocityVerlet")
    assert step_size_of(sol, (1e-6, 1e-6)) == 7e-7
    sol = SolverInputs(end_time=0.25, step_size=AUTO_STEP, sample_period=1e-4,
                       steady_window=0.1, integrator="VelocityVerlet")
    assert step_size_of(sol, (1.32e-6, 3.3e-6)) == pytest.approx(1e-4 / 95)  # the modes set it


def test_the_accuracy_cap_bounds_auto_but_not_a_number():
    """With the band chain implicit "auto" takes at most the accuracy cap (a share of the
    saddle's limit, multibody.simulate.accuracy_cap); a given number is left as it is, and a
    number above the stable limit is warned about with the cap as what "auto" stays below."""
    import warnings

    from multibody.simulate import _warn_above_stable_step

    sol = SolverInputs(end_time=0.25, step_size=AUTO_STEP, sample_period=1e-4,
                       steady_window=0.1, integrator="VelocityVerlet")
    limits = (1.6e-6, math.inf)
    assert step_size_of(sol, limits) == pytest.approx(1e-4 / 79)  # 0.8 x 1.6e-6
    assert step_size_of(sol, limits, cap=6e-7) == pytest.approx(1e-4 / 167)  # the cap binds
    given = SolverInputs(end_time=0.25, step_size=1.2e-6, sample_period=1e-4,
                         steady_window=0.1, integrator="VelocityVerlet")
    assert step_size_of(given, limits, cap=6e-7) == 1.2e-6
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        _warn_above_stable_step(2e-6, limits, 6e-7)
        _warn_above_stable_step(1.2e-6, limits, 6e-7)  # stable: no warning
    assert len(caught) == 1 and "6e-07" in str(caught[0].message)


def test_each_part_of_the_estimate_has_its_own_share():
    assert auto_target((1.32e-6, 3.3e-6)) == pytest.approx(STEP_SAFETY * 1.32e-6)
    assert auto_target((1.32e-6, 5.52e-7)) == pytest.approx(FRICTION_SAFETY * 5.52e-7)  # 48 kN
    assert STEP_SAFETY == 0.8 and FRICTION_SAFETY == 0.5


def test_the_case_key_takes_auto_or_a_number():
    from pushbelt.case import dump_case

    assert load_case().solver.step_size == "auto"
    assert 'step_size = "auto"' in dump_case(load_case())  # pushbelt case --default
    assert load_case().resolved().solver.step_size == "auto"  # the model resolves it
    assert load_case(None, ["solver.step_size=5e-7"]).solver.step_size == 5e-7
    assert load_case(None, ["solver.sample_period=1e-6"]).solver.sample_period == 1e-6  # auto
    with pytest.raises(CaseError, match="solver.step_size.*'auto' or"):
        load_case(None, ["solver.step_size=\"fast\""])
    with pytest.raises(CaseError, match="solver.sample_period"):
        load_case(None, ["solver.step_size=1e-3", "solver.sample_period=1e-4"])


def synthetic(slip_of_t, n=201, end=0.02, balance=0.0):
    """A result with the given global slip over time (omega_p = 100 rad/s, i_geo = 1) and a
    power balance error ``balance`` of the input energy over any window."""
    t = np.linspace(0.0, end, n)
    sc = np.zeros((n, len(SCALARS)))
    col = {name: i for i, name in enumerate(SCALARS)}
    sc[:, col["omega_p"]] = 100.0
    sc[:, col["omega_s"]] = 100.0 * (1.0 - slip_of_t(t))
    sc[:, col["ratio_geo"]] = 1.0
    for name, value in (("int_omega_p", 100.0), ("int_ratio_geo", 1.0)):
        sc[:, col[name]] = value * t
    sc[:, col["int_omega_s"]] = np.concatenate([[0.0], np.cumsum(
        0.5 * (sc[1:, col["omega_s"]] + sc[:-1, col["omega_s"]]) * np.diff(t))])
    power = 1000.0
    sc[:, col["work_in"]] = power * t
    sc[:, col["work_out"]] = (1.0 - balance) * power * t
    sc[:, col["int_power_belt_s"]] = 0.97 * power * t
    for name in ("clamp_p", "clamp_s", "int_clamp_p", "int_clamp_s"):
        sc[:, col[name]] = 8000.0 if not name.startswith("int") else 8000.0 * t
    seg = np.zeros((n, 4, 12), np.float32)
    band = np.zeros((n, 8, 8), np.float32)
    meta = {"n_elements": 4, "window_start": 0.6 * end, "window_end": end,
            "half_wedge_angle": 0.19, "r_effective": [0.05, 0.05], "step_size": 1e-6,
            "stable_step": 1.3e-6, "step_safety": STEP_SAFETY}
    return BeltResult(t, sc, seg[..., :3], seg[..., :3], seg, band[..., :2], band, meta=meta)


def test_a_clean_run_has_no_warnings_and_carries_its_step():
    s = summarize(synthetic(lambda t: 0.01 + 0.0 * t), 1.0)
    assert s["warnings"] == [] and s["step_size"] == 1e-6
    assert s["slip"] == pytest.approx(0.01, rel=1e-6)
    assert abs(s["power_balance_error"]) < 1e-12


def test_each_reason_gives_its_warning():
    drifting = summarize(synthetic(lambda t: 0.01 + 0.5 * t), 1.0)  # 0.4 pp over the window
    assert len(drifting["warnings"]) == 1 and "not steady" in drifting["warnings"][0]
    lossy = summarize(synthetic(lambda t: 0.01 + 0.0 * t, balance=-0.051), 1.0)
    assert lossy["power_balance_error"] == pytest.approx(-0.051, rel=1e-9)
    assert len(lossy["warnings"]) == 1 and "power balance error -5.10 %" in lossy["warnings"][0]
    res = synthetic(lambda t: 0.01 + 0.0 * t)
    res.meta["step_size"] = 2e-6
    assert "above the estimated stable step" in summarize(res, 1.0)["warnings"][0]
    assert all("\n" not in w for s in (drifting, lossy) for w in s["warnings"])


def test_slip_drift_is_the_fitted_change_over_the_window():
    res = synthetic(lambda t: 0.01 + 0.05 * t + 1e-4 * np.sin(3e3 * t))
    m = res.window(0.012, 0.02)
    assert slip_drift(res, m) == pytest.approx(0.05 * 0.008, rel=0.1)  # through the ripple
    assert math.isnan(slip_drift(res, res.window(0.02, 0.02)))


def test_the_limits_are_the_stated_ones():
    assert POWER_BALANCE_LIMIT == 0.01 and STEADY_SLIP_DRIFT == 2e-3
    meta = {"step_size": 1e-6, "stable_step": 1.3e-6}
    assert run_warnings(meta, 0.0099, 0.0019, 100) == []
    assert len(run_warnings(meta, -0.0101, -0.0021, 100)) == 2
    assert len(run_warnings(meta, None, math.nan, 100)) == 1  # a drift that cannot be fitted
    assert run_warnings(meta, None, math.nan, 0) == []  # no window: no steadiness to judge


def test_a_reduced_belt_near_its_slip_limit_is_flagged_the_full_belt_not():
    """Beyond 0.5 x mu of traction on either pulley a reduced belt's slip is not the full
    belt's (measured at i = 1: 0.4 and 0.5 x within, 0.6 x +24 %, 0.8 x +47 %): the summary
    says so, naming the count."""
    assert REDUCED_TRACTION_LIMIT == 0.5
    meta = {"n_elements": 72, "physical_elements": 156, "friction": 0.15}
    assert reduction_warnings(meta, 0.05, -0.0749) == []  # 0.499 x: the 0.5 x run's secondary
    assert len(reduction_warnings(meta, 0.072, 0.0901)) == 1  # the 0.6 x run's, 0.601 x
    (line,) = reduction_warnings(meta, 0.05, -0.12)  # 0.8 x on the secondary
    assert "0.80 x the slip limit" in line and "belt.n_elements = 156" in line
    assert len(reduction_warnings(meta, 0.13, 0.02)) == 1  # the primary's counts too
    assert reduction_warnings({**meta, "n_elements": 156}, 0.13, 0.14) == []
    assert reduction_warnings(meta, None, math.nan) == []


def test_every_reduced_belt_on_elastic_sheaves_is_flagged_the_rigid_and_full_not():
    """On elastic sheaves a reduced belt's held thrust ratio scatters about the full belt's with
    N (0.4 x: -18 to +4 % over 72-120 segments and i = 0.8-2): every such run says so, at any
    load, and one whose window ratio is below 0.9 (where the 72-segment belt is outside too)
    names that; rigid sheaves and the full belt never."""
    from multibody.result import ELASTIC_REDUCED_RATIO_MIN

    assert ELASTIC_REDUCED_RATIO_MIN == 0.9
    elastic = {"n_elements": 72, "physical_elements": 156, "friction": 0.15,
               "par": {"sheave_elastic": 1.0}}
    (line,) = reduction_warnings(elastic, 0.02, 0.02, 0.812)  # the DCV shift's end
    assert "on elastic sheaves" in line and "at i = 0.812, below 0.9" in line
    assert "belt.n_elements = 156" in line
    for ratio in (1.0, 2.0, None):
        (line,) = reduction_warnings(elastic, 0.02, 0.02, ratio)
        assert "on elastic sheaves" in line and "below 0.9" not in line
    assert reduction_warnings({**elastic, "par": {"sheave_elastic": 0.0}}, 0.02, 0.02, 0.8) == []
    assert reduction_warnings({**elastic, "n_elements": 156}, 0.02, 0.02, 0.8) == []
    assert len(reduction_warnings(elastic, 0.05, -0.12, 1.0)) == 2  # and the load's own


def test_a_reduced_belt_coarse_for_the_small_pulley_is_flagged_at_any_load():
    """A segment spanning more than 0.313 rad of the smaller running radius (measured at
    i = 2.6, 0.4 x: 95 segments, 0.312 rad, within the full belt's tolerances; 85 segments,
    0.350 rad, slip +18 %) is flagged whatever the load, naming the count that is not."""
    from multibody.result import REDUCED_PITCH_ANGLE_LIMIT, chordal_action

    assert REDUCED_PITCH_ANGLE_LIMIT == 0.313
    assert chordal_action(0.0119, 0.0536) == pytest.approx(1 - math.cos(0.0119 / 0.1072))
    belt = 0.858
    meta = {"n_elements": 85, "physical_elements": 156, "friction": 0.15,
            "pitch": belt / 85, "r_running": (0.0289, 0.0752)}
    (line,) = reduction_warnings(meta, 0.02, 0.02)  # 0.13 x: no load warning
    assert "0.349 rad of the 28.9 mm running radius" in line
    assert "belt.n_elements >= 95" in line
    assert reduction_warnings({**meta, "n_elements": 95, "pitch": belt / 95}, 0.02, 0.02) == []
    # i = 1 and 0.8 with the smallest allowed belt (0.222 and 0.251 rad): no warning
    assert reduction_warnings({**meta, "n_elements": 72, "pitch": belt / 72,
                               "r_running": (0.0536, 0.0536)}, 0.02, 0.02) == []
    assert reduction_warnings({**meta, "n_elements": 72, "pitch": belt / 72,
                               "r_running": (0.0595, 0.0475)}, 0.02, 0.02) == []
    # the full belt at i = 2.6 (0.19 rad) never warns as a reduced belt
    assert reduction_warnings({**meta, "n_elements": 156, "pitch": belt / 156}, 0.02, 0.02) == []

# --- the sweep table -------------------------------------------------------------------------
def test_warnings_are_one_cell_and_an_older_table_keeps_its_header(tmp_path):
    from pushbelt.sweep_table import SweepTable, format_value, read_table

    assert format_value([]) == "" and format_value(["a, b", "c"]) == "a, b; c"
    old_columns = ["point_id", "model", "status", "error", "wall_time", "slip"]
    new_columns = old_columns + ["step_size", "warnings"]
    row = {"point_id": "p1", "model": "multibody", "status": "complete", "error": None,
           "wall_time": 1.0, "slip": 0.01, "step_size": 1e-6,
           "warnings": ["power balance error -5.1 %", 'x "quoted"']}
    with SweepTable(tmp_path / "old", old_columns) as table:
        table.append(row)
    with SweepTable(tmp_path / "old", new_columns, added=("step_size", "warnings")) as table:
        assert table.columns == old_columns  # the older folder resumes with its own header
        table.append({**row, "point_id": "p2"})
    assert [r["point_id"] for r in read_table(tmp_path / "old")] == ["p1", "p2"]
    assert "warnings" not in read_table(tmp_path / "old")[1]
    with SweepTable(tmp_path / "new", new_columns, added=("step_size", "warnings")) as table:
        table.append(row)
        table.append({**row, "point_id": "p2", "warnings": []})
    rows = read_table(tmp_path / "new")
    assert rows[0]["warnings"] == 'power balance error -5.1 %; x "quoted"'
    assert rows[1]["warnings"] is None and rows[0]["step_size"] == 1e-6
    with pytest.raises(CaseError, match="different sweep"):  # any other header is still refused
        SweepTable(tmp_path / "old", new_columns[:-1] + ["other"], added=("warnings",)).open()


def test_a_table_started_between_two_versions_resumes(tmp_path):
    """A folder whose table has some of the added columns (a version that had step_size and
    warnings, but not the spiral keys added since) keeps its header; one with an added
    column out of order, or with a column the sweep does not have, is refused."""
    from pushbelt.sweep import RUN_COLUMNS, table_columns
    from pushbelt.sweep_table import SweepTable

    new_columns = table_columns([], "multibody")
    middle = [c for c in new_columns if c not in ("radius_excursion_primary",
                                                  "radius_excursion_secondary")]
    with SweepTable(tmp_path / "mid", middle) as table:
        table.append({"point_id": "p1", "model": "multibody", "status": "complete"})
    with SweepTable(tmp_path / "mid", new_columns, added=RUN_COLUMNS) as table:
        assert table.columns == middle and table.done_ids == {"p1"}
    swapped = list(middle)
    i, j = swapped.index("step_size"), swapped.index("warnings")
    swapped[i], swapped[j] = swapped[j], swapped[i]
    for k, header in enumerate((swapped, middle + ["other"])):
        with SweepTable(tmp_path / f"bad{k}", header) as table:
            pass
        with pytest.raises(CaseError, match="different sweep"):
            SweepTable(tmp_path / f"bad{k}", new_columns, added=RUN_COLUMNS).open()


def test_multibody_sweep_columns_hold_the_step_and_the_warnings():
    from pushbelt.sweep import table_columns

    mb = table_columns([], "multibody")
    assert mb.index("power_balance_error") < mb.index("step_size") < mb.index("warnings")
    assert "warnings" not in table_columns([], "analytic")
    from multibody.result import SPIRAL_KEYS

    assert set(SPIRAL_KEYS) | {"efficiency_transmission"} <= set(mb)  # every summary key


# --- the report ------------------------------------------------------------------------------
def test_the_report_shows_the_warnings_before_anything_else(tmp_path):
    import json

    from postproc.loading import load_run
    from postproc.report import write_run_report
    from tests.unit.test_postproc_synthetic import write_synthetic_run

    write_synthetic_run(tmp_path)
    warning = "power balance error -5.10 % of the input energy (more than 1 %)"
    (tmp_path / "summary.json").write_text(json.dumps({"status": "complete", "slip": 0.01,
                                                       "warnings": [warning]}))
    out = write_run_report(load_run(tmp_path), tmp_path / "report")
    lines = open(out["report"]).read().splitlines()
    assert lines[0].startswith("# Report")
    assert "Not a clean result" in lines[2] and warning in lines[3]


def test_the_sweep_report_notes_the_points_that_warn(tmp_path):
    from postproc.report_sweep import notes, sweep_context
    from tests.unit.test_report_headings import synthetic_sweep

    sweep = synthetic_sweep(tmp_path)
    clean = "\n".join(notes(sweep_context(sweep)))
    assert "not clean" not in clean
    sweep.rows[0]["warnings"] = "power balance error -5.10 % of the input energy"
    text = "\n".join(notes(sweep_context(sweep)))
    assert f"1 of {len(sweep.rows)} points are not clean results" in text
    assert "power balance error -5.10 %" in text


def test_a_creeping_force_run_with_a_coarse_regularisation_says_so():
    """'force' control on elastic sheaves whose ratio creeps warns at the default v_eps (the
    regularisation damps the creep, docs/shifting.md), not at the creep studies' value, not on
    rigid sheaves, not under 'ratio' control and not for a fast (slip-mode) shift."""
    from pushbelt.simulation import CREEP_FRICTION_VELOCITY, creep_warnings

    force = ['operating.primary_control="force"', 'pulleys.sheave_deformation="elastic"']
    creeping = {"ratio_rate": -0.0249}
    (line,) = creep_warnings(load_case(overrides=force), creeping)
    assert "contact.friction_velocity = 0.003" in line and str(CREEP_FRICTION_VELOCITY) in line
    fine = force + [f"contact.friction_velocity={CREEP_FRICTION_VELOCITY!r}"]
    assert creep_warnings(load_case(overrides=fine), creeping) == []
    assert creep_warnings(load_case(overrides=force[:1]), creeping) == []       # rigid
    assert creep_warnings(load_case(overrides=force[1:]), creeping) == []       # "ratio"
    assert creep_warnings(load_case(overrides=force), {"ratio_rate": -1.1}) == []  # a DCV shift
    assert creep_warnings(load_case(overrides=force), {"ratio_rate": None}) == []
