"""Resumable runs: a checkpointed run killed (SIGKILL) or stopped (SIGTERM) in the middle and
resumed with `pushbelt simulate --resume DIR` gives the uninterrupted run's summary and arrays;
a damaged or foreign checkpoint is refused with exit 2 and the folder is left as it was; a
sweep point killed with its sweep resumes from its checkpoint on the rerun.

Runs are short (20 ms of simulated time on the 60-segment default belt, or less), checkpoints
are taken every N steps (the hidden --checkpoint-steps) so where they fall does not depend on the
machine's speed, and waiting is on an event (a file appearing, a progress line, an exit) with a
bound that only guards against a hang.
"""
import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from pushbelt.store import read_npz_metadata

ROOT = Path(__file__).resolve().parents[2]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}
HANG_GUARD = 120  # s: far above what any run here needs
RUN = ["solver.end_time=0.02", "solver.steady_window=0.01", "operating.load_ramp_start=0",
       "operating.load_ramp_duration=0.005"]
TINY = ["solver.end_time=0.002", "solver.steady_window=0.001", "operating.load_ramp_start=0",
        "operating.load_ramp_duration=0.001", "solver.sample_period=1e-4"]
ARRAYS = ("time", "scalars", "segment_pose", "segment_velocity", "segment_forces",
          "band_position", "band_forces")


def sets(overrides):
    return [arg for o in overrides for arg in ("--set", o)]


def cli(*args):
    return [sys.executable, "-m", "pushbelt", *args]


def run_cli(args, cwd):
    return subprocess.run(args, cwd=cwd, env=ENV, stdin=subprocess.DEVNULL, capture_output=True,
                          text=True, timeout=HANG_GUARD)


def start(args, cwd):
    return subprocess.Popen(args, cwd=cwd, env=ENV, stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def wait_for_file(proc, pattern_root: Path, pattern: str):
    """Poll until a file matching pattern exists under pattern_root while proc runs."""
    deadline = time.monotonic() + HANG_GUARD
    while time.monotonic() < deadline:
        found = sorted(pattern_root.glob(pattern))
        if found:
            return found[0]
        if proc.poll() is not None:
            pytest.fail(f"the run ended before writing a checkpoint: {proc.stderr.read()}")
        time.sleep(0.01)
    proc.kill()
    pytest.fail("no checkpoint appeared")


def compare(summary, reference, out_dir, reference_dir):
    """Summary equal to 1e-9 relative (wall time aside), every result array equal."""
    assert summary.keys() == reference.keys()
    for key, value in reference.items():
        if key == "wall_time":
            continue
        if isinstance(value, float):
            assert summary[key] == pytest.approx(value, rel=1e-9, abs=0.0), key
        else:
            assert summary[key] == value, key
    with np.load(out_dir / "results.npz") as a, np.load(reference_dir / "results.npz") as b:
        for name in ARRAYS:
            assert np.array_equal(a[name], b[name]), name


def folder_state(folder: Path) -> dict:
    return {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in sorted(folder.iterdir())}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted run of RUN: its summary and folder."""
    out = tmp_path_factory.mktemp("reference") / "run"
    done = run_cli(cli("simulate", "--quiet", "--json", "--out", str(out), *sets(RUN)), out.parent)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout), out


@pytest.fixture(scope="module")
def tiny_checkpoint(tmp_path_factory):
    """A checkpoint of the TINY case, taken in-process halfway through the run."""
    from multibody.checkpoint import Checkpointer
    from pushbelt.case import dump_case, load_case
    from pushbelt.simulation import simulate
    from pushbelt.store import atomic_write_bytes

    folder = tmp_path_factory.mktemp("tiny")
    case = load_case(None, TINY)
    from multibody.simulate import run_step
    from pushbelt.bind import belt_inputs

    steps = round(case.solver.end_time / run_step(belt_inputs(case))[0])  # the "auto" step
    simulate(case, checkpoint=Checkpointer(folder, dump_case(case, comments=False),
                                           atomic_write_bytes, every_steps=steps // 2))
    return (folder / "checkpoint").read_bytes()


# --- killed and stopped runs resume exactly ------------------------------------------------------
def test_run_killed_with_sigkill_resumes_to_the_uninterrupted_result(tmp_path, reference):
    ref_summary, ref_dir = reference
    out = tmp_path / "run"
    proc = start(cli("simulate", "--quiet", "--out", str(out), "--checkpoint-steps", "4000",
                     *sets(RUN)), tmp_path)
    wait_for_file(proc, out, "checkpoint")
    os.killpg(proc.pid, signal.SIGKILL)  # no handler, no clean stop: only the checkpoint is left
    proc.wait(HANG_GUARD)
    assert proc.returncode == -signal.SIGKILL
    assert not (out / "summary.json").exists()  # killed before its end

    done = run_cli(cli("simulate", "--quiet", "--json", "--resume", str(out)), tmp_path)
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary == json.loads((out / "summary.json").read_text())
    compare(summary, ref_summary, out, ref_dir)
    meta = read_npz_metadata(out / "results.npz")
    assert 0.0 < meta["run"]["resumed_from"] < 0.02  # really resumed, from the middle
    assert not (out / "checkpoint").exists()  # the run is done: nothing left to resume


def test_sigterm_stop_writes_a_checkpoint_and_the_resume_completes(tmp_path, reference):
    ref_summary, ref_dir = reference
    out = tmp_path / "run"
    # a checkpoint only at the stop (the interval is far longer than the run)
    proc = start(cli("simulate", "--log-interval", "0", "--quiet", "--out", str(out),
                     "--checkpoint-every", "3600", *sets(RUN)), tmp_path)
    for line in proc.stderr:  # the first progress line with t > 0: integrating
        if "pushbelt simulate: t = " in line and not line.startswith("pushbelt simulate: t = 0 "):
            break
    else:
        pytest.fail("the run ended before integrating")
    proc.send_signal(signal.SIGTERM)
    _, stderr = proc.communicate(timeout=HANG_GUARD)
    assert proc.returncode == 143, stderr
    assert f"--resume {out}" in stderr
    stopped = json.loads((out / "summary.json").read_text())
    assert stopped["status"] == "incomplete"
    assert (out / "checkpoint").is_file()

    done = run_cli(cli("simulate", "--quiet", "--json", "--resume", str(out)), tmp_path)
    assert done.returncode == 0, done.stderr
    compare(json.loads(done.stdout), ref_summary, out, ref_dir)


def test_coupled_circuit_run_resumes_bit_for_bit_in_process():
    """The hydraulic clamping provider's state (pressures, spool, pump angle, log) is part of
    the checkpoint: resumed halfway, the circuit series and the belt arrays are identical."""
    from multibody.checkpoint import Checkpointer, decode
    from pushbelt.simulation import simulate
    from pushbelt.case import dump_case, load_case

    case = load_case(None, ["solver.end_time=0.001", "solver.steady_window=0.0005",
                            "operating.load_ramp_start=0", "operating.load_ramp_duration=5e-4",
                            "solver.sample_period=5e-5", "solver.step_size=2.5e-7",
                            "hydraulics.enabled=true", "operating.drive=\"motor\""])
    written = []
    full = simulate(case, checkpoint=Checkpointer(
        "unused", dump_case(case, comments=False), every_steps=1999,
        write_bytes=lambda path, data: written.append(data)))
    assert written
    resumed = simulate(case, resume=decode(written[0]))
    for name in ARRAYS:
        assert np.array_equal(getattr(resumed, name), getattr(full, name)), name
    assert full.extra.keys() == resumed.extra.keys() and full.extra
    for name, series in full.extra.items():
        assert np.array_equal(resumed.extra[name], series), name


@pytest.mark.parametrize("band", ["substeps", "implicit"])
def test_band_in_the_kernel_resumes_bit_for_bit_in_process(band):
    """With the band nodes in the kernel (substeps, the implicit chain) their state lives in the
    runner (q_now, qd_now, q_from), not in Exudyn: the checkpoint carries it, and a run resumed
    halfway gives the same arrays to the bit."""
    from multibody.checkpoint import Checkpointer, decode
    from pushbelt.simulation import simulate
    from pushbelt.case import dump_case, load_case

    case = load_case(None, ["solver.end_time=0.002", "solver.steady_window=0.001",
                            "operating.load_ramp_start=0", "operating.load_ramp_duration=1e-3",
                            "solver.sample_period=5e-5", f'solver.band_integration="{band}"'])
    written = []
    full = simulate(case, checkpoint=Checkpointer(
        "unused", dump_case(case, comments=False), every_steps=1500,
        write_bytes=lambda path, data: written.append(data)))
    assert written and full.meta["band_integration"] == band
    resumed = simulate(case, resume=decode(written[0]))
    for name in ARRAYS:
        assert np.array_equal(getattr(resumed, name), getattr(full, name)), name


def test_the_flowing_band_resumes_bit_for_bit_in_process():
    """The flowing band's state (each span's material, the slip rates: the kernel's ``flow``
    buffer) is not Exudyn's: the checkpoint carries it, and a run resumed halfway gives the
    same arrays to the bit."""
    from multibody.checkpoint import Checkpointer, decode
    from pushbelt.simulation import simulate
    from pushbelt.case import dump_case, load_case

    case = load_case(None, ["solver.end_time=0.004", "solver.steady_window=0.002",
                            "operating.load_ramp_start=0", "operating.load_ramp_duration=1e-3",
                            "solver.sample_period=5e-5", "belt.band_model=flow",
                            'belt.reduced_belt_limits="warn"'])
    written = []
    full = simulate(case, checkpoint=Checkpointer(
        "unused", dump_case(case, comments=False), every_steps=1500,
        write_bytes=lambda path, data: written.append(data)))
    assert written and full.meta["band_model"] == "flow"
    resumed = simulate(case, resume=decode(written[0]))
    for name in ARRAYS:
        assert np.array_equal(getattr(resumed, name), getattr(full, name)), name


# --- refused checkpoints leave the folder as it was ---------------------------------------------
def _damaged(data: bytes) -> bytes:
    return data[: len(data) // 2]


def _rewritten(data: bytes, header=None, arrays=None) -> bytes:
    """The checkpoint's npz written again with a changed header or arrays (valid zip)."""
    from multibody.checkpoint import decode

    ck = decode(data)
    buffer = io.BytesIO()
    np.savez(buffer, header_json=np.array(json.dumps({**ck.header, **(header or {})})),
             **{**ck.arrays, **(arrays or {})})
    return buffer.getvalue()


def _flipped(data: bytes) -> bytes:
    """A changed number in the arrays with the zip's own checksums intact: only the
    checkpoint's digest sees it."""
    from multibody.checkpoint import decode

    q = decode(data).arrays["q"].copy()
    q[0] += 1e-9
    return _rewritten(data, arrays={"q": q})


def _other_model(data: bytes) -> bytes:
    return _rewritten(data, header={"model": "0123456789abcdef"})


@pytest.mark.parametrize("make, extra, words", [
    (_damaged, [], "damaged checkpoint"),
    (_flipped, [], "do not match their checksum"),
    (_other_model, [], "another model version"),
    (lambda d: d, sets(TINY + ["operating.load_torque=55"]), "another case"),
    (lambda d: d, "results", "another case than the results"),
], ids=["truncated", "changed-array", "other-model-version", "other-case-given",
        "other-case-in-folder"])
def test_damaged_or_foreign_checkpoint_is_refused_and_the_folder_kept(tmp_path, tiny_checkpoint,
                                                                      make, extra, words):
    out = tmp_path / "run"
    out.mkdir()
    (out / "checkpoint").write_bytes(make(tiny_checkpoint))
    if extra == "results":  # the folder holds the results of another case
        from pushbelt.case import load_case
        from pushbelt.store import atomic_write_json, atomic_write_npz, results_metadata

        other = load_case(None, TINY + ["operating.load_torque=55"])
        atomic_write_npz(out / "results.npz", {"time": np.zeros(2)},
                         metadata=results_metadata(other, status="incomplete"))
        atomic_write_json(out / "summary.json", {"status": "incomplete"})
        extra = []
    before = folder_state(out)
    done = run_cli(cli("simulate", "--quiet", "--resume", str(out), *extra), tmp_path)
    assert done.returncode == 2, done.stderr
    assert words in done.stderr and "Traceback" not in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    assert folder_state(out) == before  # nothing of the folder is lost or changed


def test_resume_refuses_a_folder_without_a_checkpoint_and_bad_options(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    done = run_cli(cli("simulate", "--quiet", "--resume", str(empty)), tmp_path)
    assert done.returncode == 2 and "no checkpoint to resume" in done.stderr
    assert list(empty.iterdir()) == []
    for args, words in ((["--checkpoint-every", "0", "--out", "x"], "must be > 0"),
                        (["--checkpoint-every", "5"], "needs --out DIR"),
                        (["--resume", str(empty), "--out", "elsewhere"], "writes its results")):
        done = run_cli(cli("simulate", "--quiet", *args), tmp_path)
        assert done.returncode == 2 and words in done.stderr, (args, done.stderr)


# --- sweeps -----------------------------------------------------------------------------------------
def test_sweep_point_killed_with_its_sweep_resumes_from_its_checkpoint(tmp_path, reference):
    """One point, the RUN case itself (the default load torque as its grid value): killed with
    its sweep, resumed on the rerun, it gives the uninterrupted run's summary and arrays."""
    ref_summary, ref_dir = reference
    grid = ["--grid", "operating.load_torque=50"]
    killed = tmp_path / "killed"
    proc = start(cli("sweep", "--no-progress", "--workers", "1", "--out", str(killed),
                     "--checkpoint-steps", "4000", *sets(RUN), *grid), tmp_path)
    wait_for_file(proc, killed, "points/*/checkpoint")
    os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its worker
    proc.wait(HANG_GUARD)
    (point,) = [p.parent for p in killed.glob("points/*/checkpoint")]
    assert not (point / "summary.json").exists()

    done = run_cli(cli("sweep", "--no-progress", "--workers", "1", "--out", str(killed),
                       "--json", *sets(RUN), *grid), tmp_path)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["points_done"] == 1
    assert read_npz_metadata(point / "results.npz")["run"]["resumed_from"] > 0.0
    assert not (point / "checkpoint").exists()  # in the table: nothing left to resume
    compare(json.loads((point / "summary.json").read_text()), ref_summary, point, ref_dir)


def test_a_resumed_run_killed_again_resumes_again_exactly(tmp_path):
    """Checkpoints written by a resumed run are as good as the first: a chain of two resumes
    ends with the uninterrupted run's arrays (in-process, the TINY case)."""
    from multibody.checkpoint import Checkpointer, decode
    from pushbelt.simulation import simulate
    from pushbelt.case import dump_case, load_case

    case = load_case(None, TINY)
    text = dump_case(case, comments=False)
    full = simulate(case)
    first, second = [], []
    simulate(case, checkpoint=Checkpointer(tmp_path, text, every_steps=700,
                                           write_bytes=lambda p, d: first.append(d)))
    one = decode(first[0])
    simulate(case, resume=one, checkpoint=Checkpointer(
        tmp_path, text, every_steps=600, write_bytes=lambda p, d: second.append(d)))
    two = decode(second[0])
    assert one.time < two.time < case.solver.end_time
    assert two.header["wall_time"] >= one.header["wall_time"]
    resumed = simulate(case, resume=two)
    assert resumed.meta["resumed_from"] == two.time
    for name in ARRAYS:
        assert np.array_equal(getattr(resumed, name), getattr(full, name)), name


def test_sweep_point_with_a_damaged_checkpoint_fails_and_keeps_it(tmp_path, tiny_checkpoint):
    from pushbelt.case import load_case
    from pushbelt.sweep import point_task

    folder = tmp_path / "points" / "p1"
    folder.mkdir(parents=True)
    (folder / "checkpoint").write_bytes(tiny_checkpoint[:1000])
    before = folder_state(folder)
    result = point_task(load_case(None, TINY).to_dict(), "multibody",
                        {"folder": str(folder), "every": None, "steps": None})
    assert result["status"] == "failed" and "damaged checkpoint" in result["error"]
    assert folder_state(folder) == before
