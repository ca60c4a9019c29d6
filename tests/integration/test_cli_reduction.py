"""`pushbelt reduction` end to end on tiny runs: the table and its columns, each N at its own
stable step, a rerun that skips the points done, `pushbelt report` on the folder, bad --n."""
import csv
import json

import pytest

from pushbelt.cli import main

TINY = ["--set", "solver.end_time=0.002", "--set", "solver.steady_window=0.001",
        "--set", "operating.load_ramp_start=0", "--set", "operating.load_ramp_duration=0.001",
        "--set", "solver.sample_period=1e-4"]
CONTRACT = ["n_elements", "step_size", "slip", "torque_secondary", "efficiency", "thrust_ratio",
            "band_tension_max", "gap_total", "wall_time"]


def test_reduction_table_resume_and_report(tmp_path, capsys):
    out = tmp_path / "red"
    args = ["reduction", "--n", "80", "--n", "72", *TINY, "--workers", "1", "--no-progress",
            "--out", str(out), "--json"]
    assert main(args) == 0
    first = json.loads(capsys.readouterr().out)
    assert (first["points_done"], first["points_skipped"]) == (2, 0)
    with open(out / "reduction.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    header = list(rows[0])
    assert header[:len(CONTRACT)] == CONTRACT
    for q in ("slip", "torque_secondary", "efficiency", "thrust_ratio", "band_tension_max",
              "gap_total"):
        assert f"{q}_rel_diff" in header
    assert [int(r["n_elements"]) for r in rows] == [72, 80]
    # each N at its own step: the coarser belt allows the larger one
    assert float(rows[0]["step_size"]) > float(rows[1]["step_size"])
    # with the band chain implicit: the step "auto" takes, the saddle's accuracy step at any N
    from pushbelt.case import load_case
    from pushbelt.commands.reduction import run_steps_of, step_for

    imp = load_case(None, {"belt.n_elements": 72, "solver.band_integration": "implicit"})
    assert step_for(imp) <= run_steps_of(imp)[0] * (1 + 1e-12)
    assert step_for(imp) == step_for(imp.with_overrides({"belt.n_elements": 80}))
    # the largest N is the reference: its differences are zero
    assert all(float(rows[1][f"{q}_rel_diff"]) == 0.0 for q in ("slip", "efficiency"))
    assert (out / "reduction.md").is_file() and (out / "reduction.png").is_file()

    assert main(args) == 0  # rerun: nothing left to do, the table is rebuilt
    again = json.loads(capsys.readouterr().out)
    assert (again["points_done"], again["points_skipped"]) == (0, 2)
    with open(out / "reduction.csv", newline="") as fh:
        assert [r["slip"] for r in csv.DictReader(fh)] == [r["slip"] for r in rows]

    assert main(["report", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["report"].endswith("report.md")


@pytest.mark.parametrize("n", ["71", "157"])
def test_bad_segment_count_is_refused_naming_the_range(tmp_path, capsys, n):
    status = main(["reduction", "--n", n, "--out", str(tmp_path / "bad")])
    err = capsys.readouterr().err
    assert status == 2
    assert "--n" in err and "[72, 156]" in err
    assert not (tmp_path / "bad").exists()
