"""`pushbelt simulate` under stress: signals sent to real runs, divergence, Exudyn failures,
bit-identical reruns, and sweeps that refuse what the model would refuse.

Multibody runs here are short (a few ms of simulated time on the 60-segment default belt, or
stopped by a signal or the watchdog after a few steps), so the whole file takes seconds of CPU.
Waiting is always on an event (a progress line on stderr, a process exit) with a bound that only
guards against a hang, never a fixed sleep.
"""
import json
import math
import os
import re
import signal
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

from pushbelt.case import dump_case, load_case
from pushbelt.interrupt import Interrupted, StopOnSignal
from pushbelt.store import case_from_metadata, read_npz_metadata

ROOT = Path(__file__).resolve().parents[2]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}
HANG_GUARD = 120  # s: far above what any run here needs; reaching it means a hang
# a short run whose steady window and load ramp fit in end_time (the case's cross-key checks)
SHORT = ["solver.end_time=0.005", "solver.steady_window=0.002", "operating.load_ramp_start=0",
         "operating.load_ramp_duration=0.002"]
LOG_LINE = re.compile(r"pushbelt simulate: t = (\S+) s of")


def sets(overrides):
    return [arg for o in overrides for arg in ("--set", o)]


def simulate_cli(*args):
    return [sys.executable, "-m", "pushbelt", "simulate", "--quiet", *args]


def strict_json(text):
    """JSON that must not hold NaN or Infinity (Python's json would accept them silently)."""
    def refuse(name):
        raise AssertionError(f"{name} in JSON output")
    return json.loads(text, parse_constant=refuse)


def run_cli(args, cwd, env=ENV):
    return subprocess.run(args, cwd=cwd, env=env, stdin=subprocess.DEVNULL, capture_output=True,
                          text=True, timeout=HANG_GUARD)


def start(args, cwd, env=ENV, ignore_sigint=False):
    """A run in its own session with stdin closed, as a batch job would be; optionally with
    SIGINT ignored from the start, as a job started in the background of a shell script is."""
    preexec = (lambda: signal.signal(signal.SIGINT, signal.SIG_IGN)) if ignore_sigint else None
    return subprocess.Popen(args, cwd=cwd, env=env, stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, preexec_fn=preexec)


def wait_for_line(proc, predicate):
    """Read stderr lines until one satisfies predicate (in a thread, so a run that never prints
    fails on the guard instead of hanging); returns the lines read."""
    lines, found = [], threading.Event()

    def reader():
        for line in proc.stderr:
            lines.append(line)
            if predicate(line):
                found.set()
                return
        found.set()  # stderr closed: the process ended

    threading.Thread(target=reader, daemon=True).start()
    if not found.wait(HANG_GUARD):
        proc.kill()
        pytest.fail("no progress line: " + "".join(lines[-5:]))
    assert proc.poll() is None, "the run ended before the signal: " + "".join(lines[-5:])
    return lines


def integrating(line):
    m = LOG_LINE.search(line)
    return bool(m) and float(m.group(1)) > 0.0


def finish(proc):
    try:
        out, err = proc.communicate(timeout=HANG_GUARD)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail("the run did not stop after the signal")
    return proc.returncode, out, err


def assert_partial_results(out_dir, status):
    summary = strict_json((out_dir / "summary.json").read_text())
    assert summary["status"] == status
    with np.load(out_dir / "results.npz") as data:
        t = data["time"]
        T = len(t)
        assert T >= 2 and t[-1] > 0.0 and np.all(np.diff(t) > 0)
        for name in ("scalars", "segment_pose", "segment_velocity", "segment_forces",
                     "band_position", "band_forces"):
            assert data[name].shape[0] == T, name
            assert np.isfinite(data[name]).all(), name
    assert summary["simulated_time"] == pytest.approx(t[-1])
    meta = read_npz_metadata(out_dir / "results.npz")
    assert meta["status"] == status and meta["summary"]["status"] == status
    return summary, t


# --- signals to real runs -----------------------------------------------------------------------
@pytest.mark.parametrize("sig, ignore_sigint", [(signal.SIGINT, False), (signal.SIGTERM, False),
                                                (signal.SIGINT, True)],
                         ids=["SIGINT", "SIGTERM", "SIGINT-ignored-at-start"])
def test_signal_during_a_run_keeps_the_results_so_far(tmp_path, sig, ignore_sigint):
    out = tmp_path / "run"
    proc = start(simulate_cli("--log-interval", "0", "--out", str(out),
                              "--set", "solver.end_time=0.5"), tmp_path,
                 ignore_sigint=ignore_sigint)
    wait_for_line(proc, integrating)  # a progress line with t > 0: really integrating
    proc.send_signal(sig)
    status, stdout, stderr = finish(proc)
    assert status == 128 + sig, stderr
    assert f"stopped by {signal.Signals(sig).name}" in stderr
    summary, t = assert_partial_results(out, "incomplete")
    assert t[-1] < 0.5  # stopped long before the end
    assert "interrupted at t =" in summary["message"]


def test_signal_while_building_the_model_stops_at_once(tmp_path):
    """With a cold numba cache the run spends seconds compiling its kernel before integrating;
    a signal then stops at once (nothing to keep) instead of after the compilation."""
    env = {**ENV, "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}
    out = tmp_path / "run"
    proc = start(simulate_cli("--log-interval", "0", "--out", str(out)), tmp_path, env=env)
    lines = wait_for_line(proc, lambda line: "building the model" in line)
    proc.send_signal(signal.SIGTERM)
    status, _, stderr = finish(proc)
    assert status == 143, stderr
    assert "before the integration started" in stderr
    assert "Traceback" not in stderr and not any(LOG_LINE.search(x) for x in lines)
    assert not out.exists()


def test_stop_on_signal_first_asks_then_stops_at_once():
    """In-process, real signals: before start() a signal stops at once; once running, the first
    one only asks, the second stops at once; the old handlers come back afterwards."""
    before = signal.getsignal(signal.SIGINT)
    stop = StopOnSignal()
    with stop.installed():
        with pytest.raises(Interrupted) as early:
            signal.raise_signal(signal.SIGTERM)  # the handler runs before raise_signal returns
        assert early.value.exit_status == 143 and "before the integration" in str(early.value)
    assert signal.getsignal(signal.SIGINT) is before

    stop = StopOnSignal()
    with stop.installed():
        stop.start()
        signal.raise_signal(signal.SIGINT)
        assert stop.requested and stop.reason == "SIGINT" and stop.exit_status == 130
        with pytest.raises(Interrupted) as second:
            signal.raise_signal(signal.SIGINT)
        assert second.value.exit_status == 130 and "second signal" in str(second.value)
        assert stop.interruption(RuntimeError("wrapped by a library")) is second.value


class _Signaller:
    """A clamping hook (called every interval by the runner, from inside the solver's force
    function) that sends ``count`` SIGINTs to this process once, at time ``at``."""

    interval = 1e-4

    def __init__(self, at, count):
        self.at, self.count, self.sent = at, count, False

    initial_forces = None  # observes only: the clamping of [operating] holds

    def advance(self, t, sheave_positions, sheave_velocities, pulley_speeds,
                demanded_primary_force):
        if t >= self.at and not self.sent:
            self.sent = True
            for _ in range(self.count):
                signal.raise_signal(signal.SIGINT)
        return None


def test_run_in_process_stops_cleanly_then_at_once_on_a_second_signal():
    from pushbelt.simulation import simulate

    case = load_case(None, SHORT)
    stop = StopOnSignal()
    with stop.installed():
        result = simulate(case, stop=stop, clamping=_Signaller(at=5e-4, count=1))
    # within one step of 5e-4 s: the solver's time accumulates rounding at a step that does
    # not divide it exactly
    assert (result.status == "incomplete"
            and 5e-4 - result.meta["step_size"] <= result.time[-1] < case.solver.end_time)
    assert "interrupted at t =" in result.message

    stop = StopOnSignal()
    with stop.installed():
        with pytest.raises(Interrupted):  # not swallowed by Exudyn, not taken for a divergence
            simulate(case, stop=stop, clamping=_Signaller(at=5e-4, count=2))


# --- divergence -----------------------------------------------------------------------------------
def _suggested_step(message):
    m = re.search(r"try solver\.step_size = (\S+)$", message.strip())
    assert m, message
    return float(m.group(1))


def test_too_large_step_stops_early_with_exit_3_and_a_step_that_works(tmp_path):
    out = tmp_path / "big-step"
    done = run_cli(simulate_cli("--json", "--out", str(out), "--set", "solver.step_size=8e-6"),
                   tmp_path)
    assert done.returncode == 3, done.stderr
    message = done.stderr.strip().splitlines()[-1]
    assert strict_json(done.stdout) == strict_json((out / "summary.json").read_text())
    m = re.search(r"diverged at t = (\S+) s: (.+?); likely cause: solver\.step_size = 8e-06 s",
                  message)
    assert m, message
    assert 0.0 < float(m.group(1)) < 1e-3  # caught within a few hundred steps, not at the end
    assert re.search(r"(segment|band link) \d+", m.group(2)), message
    summary = strict_json((out / "summary.json").read_text())
    assert summary["status"] == "diverged" and summary["message"] in message
    assert summary["slip"] is None and summary["efficiency"] is None  # null, never NaN
    with np.load(out / "results.npz") as data:  # only the healthy samples are kept
        assert all(np.isfinite(data[k]).all() for k in data.files if data[k].dtype.kind == "f")

    step = _suggested_step(message)
    assert step < 8e-6
    ok = run_cli(simulate_cli("--json", *sets(SHORT), "--set", f"solver.step_size={step!r}",
                              "--set", "solver.sample_period=1e-4"), tmp_path)
    assert ok.returncode == 0, ok.stderr
    summary = strict_json(ok.stdout)
    assert summary["status"] == "complete"
    assert summary["simulated_time"] == pytest.approx(0.005, abs=step)
    assert summary["slip"] is not None and math.isfinite(summary["slip"])


def test_too_stiff_contact_is_caught_by_the_penetration_watchdog(tmp_path):
    from multibody.simulate import SimulationDiverged
    from pushbelt.simulation import run_case

    # per element face: a 60-segment belt gets 8e10 / 2.6 per segment (multibody.reduction);
    # a given step: "auto" would follow the stiffer contact (and run)
    case = load_case(None, ["contact.element_stiffness=8e10", "solver.end_time=0.5",
                            "solver.step_size=6.25e-7"])
    with pytest.raises(SimulationDiverged) as err:
        run_case(case, out_dir=tmp_path)
    assert err.value.exit_status == 3
    message = str(err.value)
    # the penetration or the speed watchdog, whichever trips first at this stiffness
    assert re.search(r"diverged at t = \S+ s: (\w+ contact penetration \S+ mm|a segment speed "
                     r"ran away) at segment \d+", message), message
    assert _suggested_step(message) < case.solver.step_size
    assert strict_json((tmp_path / "summary.json").read_text())["status"] == "diverged"


def test_exudyn_failure_mid_run_exits_3_keeping_the_results(tmp_path, monkeypatch):
    """An error raised by Exudyn itself (here: the force vector of the wrong size after 1 ms)
    is a failed run: exit status 3, the time named, the samples up to then written."""
    import multibody.system as system
    from multibody.simulate import SimulationDiverged
    from pushbelt.simulation import run_case

    real_build = system.build_system

    def build_breaking(layout, params, inertias, initial_state, force_function=None,
                       pre_step_function=None, with_band=True):
        if force_function is not None:
            def force(mbs, t, item, q, q_t):
                f = force_function(mbs, t, item, q, q_t)
                return f[:-1] if t > 1e-3 else f
            return real_build(layout, params, inertias, initial_state, force_function=force,
                              with_band=with_band)

        def pre_step(mbs, t, generic):  # hand Exudyn a force vector of the wrong size
            ok = pre_step_function(mbs, t, generic)
            if t > 1e-3:
                mbs.SetObjectParameter(generic, "forceVector", [0.0])
            return ok
        return real_build(layout, params, inertias, initial_state, pre_step_function=pre_step,
                          with_band=with_band)

    monkeypatch.setattr(system, "build_system", build_breaking)
    case = load_case(None, SHORT)
    with pytest.raises(SimulationDiverged) as err:
        run_case(case, out_dir=tmp_path)
    message = str(err.value)
    t_fail = float(re.search(r"the solver failed at t = (\S+) s", message).group(1))
    assert 0.999e-3 <= t_fail <= 1.002e-3  # the step at 1 ms (printed to 6 digits)
    assert re.search(r"s: \w+Error: ", message)  # the error's own type and message
    assert "probably not the cause" in message  # the step is fine
    _, t = assert_partial_results(tmp_path, "diverged")
    assert 1e-3 - case.solver.sample_period - 1e-9 <= t[-1] <= 1e-3 + 2e-6  # up to the failure


# --- reproducibility ------------------------------------------------------------------------------
def test_same_case_twice_gives_bit_identical_results(tmp_path):
    runs = []
    for name in ("a", "b"):
        done = run_cli(simulate_cli("--json", "--out", str(tmp_path / name), *sets(SHORT)),
                       tmp_path)
        assert done.returncode == 0, done.stderr
        runs.append(tmp_path / name)
    a, b = (np.load(r / "results.npz") for r in runs)
    assert a.files == b.files and len(a.files) >= 10
    for key in a.files:
        if key == "metadata_json":
            continue
        assert a[key].dtype == b[key].dtype and a[key].shape == b[key].shape, key
        assert a[key].tobytes() == b[key].tobytes(), key  # bit for bit (NaN-safe)
    sa, sb = (strict_json((r / "summary.json").read_text()) for r in runs)
    assert {k: v for k, v in sa.items() if k != "wall_time"} == \
        {k: v for k, v in sb.items() if k != "wall_time"}
    assert sa["status"] == "complete"

    meta = read_npz_metadata(runs[0] / "results.npz")
    case = load_case(None, SHORT)
    assert meta["case_toml"] == dump_case(case, comments=False)
    assert case_from_metadata(meta) == case
    versions = meta["provenance"]["versions"]
    assert all(versions[k] for k in ("pushbelt", "exudyn", "numpy", "scipy", "numba"))
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True,
                          text=True)
    if head.returncode == 0:
        assert meta["provenance"]["git_revision"] == head.stdout.strip()
    # the step the model chose ("auto"), in the metadata and the summary
    assert meta["run"]["step_size"] == sa["step_size"] <= 0.8 * meta["run"]["stable_step"]
    assert meta["run"]["step_rule"] == "auto" and isinstance(sa["warnings"], list)


def test_sample_times_stay_on_the_grid_and_the_last_sample_is_kept():
    """The solver's time accumulates rounding over many steps; each sample must still be taken
    at the step nearest its time and the one at end_time must not be lost."""
    from multibody.simulate import _Recorder

    step, period, end = 1e-6, 1e-4, 0.5
    from multibody.kernel import N_DRIVE

    size = 3 + 2 + N_DRIVE  # one segment, one band node, the drive coordinates
    rec = _Recorder(1, 1, int(end / period) + 1, period, np.ones(size), step)
    t, k = 0.0, 0
    q = np.zeros(size)
    acc = np.zeros(40)
    while k <= round(end / step):
        t_solver = k * step * (1.0 - 2e-11)  # as Exudyn's summed time: 1e-11 s behind at 0.5 s
        if t_solver >= rec.next_time:
            rec.record(t_solver, q, q, acc, np.zeros((1, 9)), np.zeros((1, 4)))
        k += 1
    assert rec.count == 5001
    assert np.abs(rec.time[:rec.count] - np.arange(5001) * period).max() < 0.5 * step


# --- sweeps refuse what the model refuses --------------------------------------------------------
def test_multibody_sweep_refuses_a_too_coarse_point_before_anything_runs(tmp_path):
    from pushbelt.sweep import plan_points

    with pytest.raises(ValueError) as err:
        plan_points(load_case(), [{"belt.n_elements": 72}, {"belt.n_elements": 20}], "multibody")
    assert err.value.exit_status == 2
    assert "belt.n_elements = 20" in str(err.value) and "grid point 2 of 2" in str(err.value)
    assert len(plan_points(load_case(), [{"belt.n_elements": 20}], "analytic")) == 1

    out = tmp_path / "sweep"
    done = run_cli([sys.executable, "-m", "pushbelt", "sweep", "--model", "multibody",
                    "--grid", "belt.n_elements=72,20", "--out", str(out), "--no-progress"],
                   tmp_path)
    assert done.returncode == 2, done.stderr
    assert "n_elements >= " in done.stderr and len(done.stderr.strip().splitlines()) == 1
    assert not out.exists()
