"""The Python API (pushbelt.api) against the CLI it wraps: the same summary, the same files, the
same report, the same refusals, on very short real runs; and `import pushbelt` stays light."""
import json
import os
import re
import signal
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import pushbelt
from pushbelt.cli import main

ROOT = Path(__file__).resolve().parents[2]
SHORT = {"solver.end_time": 0.01}


def cli(*argv, cwd):
    return subprocess.run([sys.executable, "-m", "pushbelt", *argv], cwd=cwd, capture_output=True,
                          text=True, env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=600)


def without_wall_time(summary):
    return {k: v for k, v in summary.items() if k != "wall_time"}


@pytest.fixture(scope="module")
def api_run():
    return pushbelt.simulate(pushbelt.default_case().with_(SHORT))


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("cli")
    r = cli("simulate", "--quiet", "--json", "--out", str(tmp / "run"),
            "--set", f"solver.end_time={SHORT['solver.end_time']}", cwd=tmp)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout), tmp / "run"


def test_import_pushbelt_is_light():
    code = ("import sys, pushbelt; pushbelt.default_case().with_({'solver.end_time': 0.1}); "
            "heavy = [m for m in ('exudyn', 'numba', 'matplotlib', 'multibody', 'scipy') "
            "if m in sys.modules]; print(heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=120)
    assert out.stdout.strip() == "[]", out.stdout


def test_the_api_surface_is_at_the_package_top():
    for name in ("default_case", "load_case", "simulate", "load", "sweep", "Run", "Sweep",
                 "Case", "CaseError", "ResultsError", "SimulationDiverged"):
        assert hasattr(pushbelt, name), name
    assert pushbelt.SimulationDiverged.__name__ == "SimulationDiverged"
    assert pushbelt.default_case() == pushbelt.load_case(None)


@pytest.mark.parametrize("override", ["operating.load_torqe=80", "solver.end_time=-1",
                                      "solver.steady_window=0.3", "belt.n_elements=2.5",
                                      "operating.load_ramp_start=0.3"])
def test_with_refuses_exactly_as_set(override, capsys):
    from pushbelt.case import parse_overrides

    key, _ = override.split("=")
    assert main(["case", "--set", override]) == 2
    cli_message = capsys.readouterr().err.strip()
    with pytest.raises(pushbelt.CaseError) as err:
        pushbelt.default_case().with_(parse_overrides([override]))
    assert err.value.exit_status == 2
    assert cli_message == f"pushbelt case: {err.value}"


def test_with_suggests_the_closest_key():
    with pytest.raises(pushbelt.CaseError, match="did you mean 'load_torque'"):
        pushbelt.default_case().with_({"operating.load_torqe": 80.0})


def test_simulate_summary_is_the_cli_json(api_run, cli_run):
    summary, _ = cli_run
    assert without_wall_time(api_run.summary) == without_wall_time(summary)
    assert api_run.status == "complete"
    t = api_run.case.timing  # the ramp and window it chose are in the summary
    assert api_run.summary["load_ramp_start"] == t.load_ramp_start
    assert api_run.summary["load_ramp_duration"] == t.load_ramp_duration
    assert api_run.summary["window_start"] == pytest.approx(t.window_start)


def test_save_writes_the_files_of_simulate_out(api_run, cli_run, tmp_path):
    _, cli_dir = cli_run
    folder = api_run.save(tmp_path / "a")
    assert sorted(p.name for p in folder.iterdir()) == sorted(p.name for p in cli_dir.iterdir())
    with np.load(folder / "results.npz") as mine, np.load(cli_dir / "results.npz") as theirs:
        assert sorted(mine.files) == sorted(theirs.files)
        for key in mine.files:
            if key != "metadata_json":
                assert np.array_equal(mine[key], theirs[key]), key
        meta = json.loads(str(mine["metadata_json"]))
    stored = tomllib.loads(meta["case_toml"])  # the numbers the run used, not "auto"
    assert stored["solver"]["steady_window"] == pytest.approx(0.4 * SHORT["solver.end_time"])
    assert without_wall_time(json.loads((folder / "summary.json").read_text())) == \
        without_wall_time(api_run.summary)
    assert not [p for p in folder.iterdir() if p.name.startswith(".")]  # no temporary left


def test_load_gives_back_the_run(api_run, tmp_path):
    folder = api_run.save(tmp_path / "b")
    loaded = pushbelt.load(folder)
    assert isinstance(loaded, pushbelt.Run) and loaded.path == folder
    assert loaded.summary == api_run.summary
    assert loaded.case == api_run.case.resolved()
    fresh, back = api_run.results, loaded.results
    assert np.array_equal(fresh.time, back.time)
    for name in fresh.scalars:
        assert np.array_equal(fresh.scalars[name], back.scalars[name]), name
    assert np.array_equal(fresh.segment_pose, back.segment_pose)


def test_report_is_the_report_command_and_an_unsaved_run_is_saved_beside_it(api_run, tmp_path):
    unsaved = pushbelt.Run(api_run.case, api_run.summary, api_run._result)  # as simulate() gives
    written = unsaved.report(tmp_path / "r")
    assert unsaved.path == tmp_path / "r" and (tmp_path / "r" / "results.npz").is_file()
    assert Path(written["report"]) == tmp_path / "r" / "report.md"
    r = cli("report", str(tmp_path / "r"), "--out", str(tmp_path / "cli"), "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    theirs = json.loads(r.stdout)
    assert sorted(written["figures"]) == sorted(theirs["figures"])
    assert written["values"] == theirs["values"]


def test_divergence_raises_with_the_partial_run(tmp_path):
    case = pushbelt.default_case().with_({"solver.end_time": 0.02, "solver.step_size": 8e-6})
    with pytest.raises(pushbelt.SimulationDiverged) as err:
        pushbelt.simulate(case)
    assert err.value.exit_status == 3
    assert err.value.summary["status"] == "diverged" and err.value.run.status == "diverged"
    err.value.run.save(tmp_path / "d")
    assert json.loads((tmp_path / "d" / "summary.json").read_text())["status"] == "diverged"


def test_bad_input_is_refused_before_any_work(tmp_path):
    with pytest.raises(pushbelt.CaseError):
        pushbelt.simulate({"solver.end_time": 0.01})
    with pytest.raises(ValueError, match="belt.n_elements") as coarse:  # the model's refusal
        pushbelt.simulate(pushbelt.default_case().with_({"belt.n_elements": 4}))
    assert coarse.value.exit_status == 2
    with pytest.raises(pushbelt.ResultsError) as err:
        pushbelt.load(tmp_path / "nothing")
    assert err.value.exit_status == 2
    with pytest.raises(pushbelt.CaseError, match="did you mean"):
        pushbelt.sweep(grid={"operating.load_torqe": [1]}, out=tmp_path / "s")
    with pytest.raises(pushbelt.CaseError, match="operating.load_torque"):
        pushbelt.sweep(grid={"operating.load_torque": [10, -5]}, out=tmp_path / "s")
    assert not (tmp_path / "s").exists()


def test_sweep_returns_the_table_and_a_rerun_skips(tmp_path):
    case = pushbelt.default_case()
    grid = {"operating.load_torque": np.array([20.0, 40.0])}
    table = pushbelt.sweep(case, grid=grid, out=tmp_path / "s", model="analytic", workers=1)
    assert len(table) == 2 and table.counts["points_done"] == 2
    assert list(table.column("operating.load_torque")) == [20.0, 40.0]
    assert all(row["status"] == "complete" for row in table)
    slip = table.column("slip")
    assert slip[1] > slip[0] > 0  # more load, more slip
    again = pushbelt.sweep(case, grid=grid, out=tmp_path / "s", model="analytic", workers=1)
    assert again.counts["points_skipped"] == 2 and again.counts["points_done"] == 0
    loaded = pushbelt.load(tmp_path / "s")
    assert isinstance(loaded, pushbelt.Sweep) and loaded.rows == again.rows
    written = loaded.report(tmp_path / "report")  # the sweep report of `pushbelt report`
    assert Path(written["report"]) == tmp_path / "report" / "report.md" and written["figures"]


def test_a_sweep_over_end_time_plans_ramps_and_windows_that_follow():
    from pushbelt.case import make_case
    from pushbelt.sweep import plan_points

    points = plan_points(pushbelt.default_case(), [{"solver.end_time": t} for t in (0.02, 0.5)],
                         "multibody")
    for point, end_time in zip(points, (0.02, 0.5)):
        case = make_case(point.case_data)
        assert case.solver.steady_window == pytest.approx(0.4 * end_time)
        assert case.timing.ramp_end == pytest.approx(0.4 * end_time)


@pytest.mark.parametrize("end_time", [0.02, 0.05])
def test_simulate_set_end_time_alone_runs_with_the_ramp_and_window_it_chose(end_time, tmp_path):
    r = cli("simulate", "--quiet", "--json", "--set", f"solver.end_time={end_time}",
            cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["status"] == "complete" and s["simulated_time"] == pytest.approx(end_time)
    # the auto rule: ramp from min(0.02 s, 8 %) to 40 % of the run, window the last 40 %
    assert s["load_ramp_start"] == pytest.approx(min(0.02, 0.08 * end_time))
    assert s["load_ramp_start"] + s["load_ramp_duration"] == pytest.approx(0.4 * end_time)
    assert s["window_start"] == pytest.approx(0.6 * end_time)
    assert s["window_end"] == pytest.approx(end_time)
    assert s["slip"] > 0 and 0.5 < s["efficiency"] <= 1.0


def test_ctrl_c_stops_the_run_cleanly_and_hands_it_back(tmp_path):
    script = (
        "import pushbelt\n"
        "case = pushbelt.default_case().with_({'solver.end_time': 0.5})\n"
        "try:\n"
        "    pushbelt.simulate(case, out='run', log_interval=0)\n"
        "except KeyboardInterrupt as err:\n"
        "    print(err.run.status, err.exit_status, err.run.summary['simulated_time'])\n")
    proc = subprocess.Popen([sys.executable, "-c", script], cwd=tmp_path, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    try:
        for line in proc.stderr:  # wait for a progress line with t > 0: really integrating
            m = re.search(r"pushbelt simulate: t = (\S+) s of", line)
            if m and float(m.group(1)) > 0:
                break
        else:
            pytest.fail("no progress line")
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=300)
    finally:
        proc.kill()
    status, exit_status, t = out.split()
    assert (status, exit_status) == ("incomplete", "130") and 0 < float(t) < 0.5
    saved = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert saved["status"] == "incomplete"
