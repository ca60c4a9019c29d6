"""Checkpoints of a multibody run: what one holds, writing it atomically, reading and checking it.

A checkpoint is taken at a step boundary of the Velocity Verlet loop, at the entry of the
pre-step function (multibody.simulate), before the forces of the step about to start are
evaluated. Everything the rest of the run depends on is saved, so a run resumed from it repeats
the uninterrupted one bit for bit:

- Exudyn's ODE2 coordinates and velocities as the solver left them (the velocity still holds
  the last half-kick with the previous step's forces, which the pre-step completes), and the
  accelerations the pre-step used last (it takes that half-kick back);
- the kernel's buffers: accumulators (energies, time integrals, the PI controller's integral,
  the force-call count), band-node hints, the parameter vector (a coupled circuit writes the
  clamping forces into it), the force vector and the kernel's output and scratch arrays;
- the kernel's full state and the solver's state at the last step boundary (``q_now``,
  ``qd_now``, ``q_from``): with solver.band_integration = "substeps" the band nodes live
  there, not in Exudyn (multibody.kernel.band_substeps);
- the runner's per-run state (next coupling time), the recorder's samples so far and its next
  sample time, the clamping provider's state (``checkpoint_state()`` / ``restore_state()``);
- the solver's time at the step boundary: Exudyn accumulates its step times (t += h), so the
  resumed solve starts at exactly that time with exactly the full run's step size and meets
  the very step times of the uninterrupted run (see :func:`restore_run`);
- the case as TOML text with its sha256, a format tag and version and a tag of the model
  version (:func:`model_tag`): a checkpoint of another case or model version is refused
  (exit 2).

File layout: an uncompressed ``.npz`` (numpy's zip, no pickles) with a ``header_json`` entry
and one entry per array; the header carries a sha256 over all arrays, so a damaged file is
refused even where the zip's own checks would pass. Written to a same-folder temporary file,
fsynced and renamed (a killed writer leaves the previous checkpoint intact).
"""
from __future__ import annotations

import functools
import hashlib
import io
import json
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

FORMAT = "pushbelt-checkpoint"
VERSION = 1
FILE_NAME = "checkpoint"
# kernel buffers saved and restored in place (names of the runner's bundle)
BUFFERS = ("acc", "hint", "par", "accel", "fvec", "seg_out", "band_out", "scratch", "q_now",
           "qd_now", "q_from", "flow")
# buffers a checkpoint of an earlier version lacks: restored only where this run has them (the
# flowing band's state, belt.band_model = "flow"; empty with band nodes)
LATER_BUFFERS = ("flow",)
# recorder arrays, saved up to the samples taken
RECORDER_ARRAYS = ("time", "scalars", "pose", "vel", "seg", "band", "bandf", "deformation")


class CheckpointError(ValueError):
    """A checkpoint that cannot be used: missing, damaged or foreign (exit status 2)."""

    exit_status = 2


@functools.cache
def model_tag() -> str:
    """Tag of the model version: the checkpoint format version, the kernel's and recorder's
    slot names and the source of the model's packages (multibody with its kernel, hydraulics,
    variator). A checkpoint with another tag was written by other code, which would not
    continue the run bit for bit: it is refused."""
    from multibody import kernel as K
    from multibody.result import SCALARS

    h = hashlib.sha256(json.dumps({"version": VERSION, "par": K.PAR_NAMES, "acc": K.ACC_NAMES,
                                   "seg": K.SEG_COLS, "band": K.BAND_COLS,
                                   "scalars": SCALARS}).encode("utf-8"))
    root = Path(__file__).resolve().parent.parent
    for package in ("multibody", "hydraulics", "variator"):
        for source in sorted((root / package).rglob("*.py")):  # the kernel's modules too
            h.update(f"{source.relative_to(root).as_posix()}|".encode())
            h.update(source.read_bytes())
    return h.hexdigest()[:16]


def case_digest(case_toml: str) -> str:
    return hashlib.sha256(case_toml.encode("utf-8")).hexdigest()


def _arrays_digest(arrays: dict) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


@dataclass(frozen=True)
class Checkpoint:
    """A checkpoint read back: its header (plain data) and its arrays."""

    header: dict
    arrays: dict
    source: str = ""

    @property
    def case_toml(self) -> str:
        return self.header["case_toml"]

    @property
    def time(self) -> float:
        return float(self.header["time"])

    def check_case(self, case_toml: str, what: str) -> None:
        """Refuse (CheckpointError) when the checkpoint was made for another case than
        ``case_toml`` (``what`` says where that case comes from)."""
        if case_digest(case_toml) != self.header["case_sha256"]:
            raise CheckpointError(f"{self.source}: foreign checkpoint: it belongs to another "
                                  f"case than {what}; nothing was changed (remove it to start "
                                  f"afresh)")


def encode(header: dict, arrays: dict) -> bytes:
    """The checkpoint file's bytes."""
    header = {**header, "format": FORMAT, "version": VERSION, "model": model_tag(),
              "digest": _arrays_digest(arrays)}
    buffer = io.BytesIO()
    np.savez(buffer, header_json=np.array(json.dumps(header)), **arrays)
    return buffer.getvalue()


def decode(data: bytes, source: str = "checkpoint") -> Checkpoint:
    """Read and check a checkpoint's bytes; CheckpointError naming the problem otherwise."""
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            header = json.loads(str(npz["header_json"]))
            arrays = {k: npz[k] for k in npz.files if k != "header_json"}
    except (zipfile.BadZipFile, ValueError, KeyError, OSError, EOFError, TypeError,
            json.JSONDecodeError, zipfile.LargeZipFile) as err:
        raise CheckpointError(f"{source}: damaged checkpoint ({type(err).__name__}: {err}); "
                              f"nothing was changed") from None
    except Exception as err:  # noqa: BLE001 - zlib / struct errors of a garbled zip
        raise CheckpointError(f"{source}: damaged checkpoint ({type(err).__name__}); nothing "
                              f"was changed") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise CheckpointError(f"{source}: not a pushbelt checkpoint")
    if header.get("version") != VERSION or header.get("model") != model_tag():
        raise CheckpointError(f"{source}: foreign checkpoint: written by another model version "
                              f"(format {header.get('version')!r}, model "
                              f"{header.get('model')!r}; this one: {VERSION}, {model_tag()}); "
                              f"nothing was changed")
    if header.get("digest") != _arrays_digest(arrays):
        raise CheckpointError(f"{source}: damaged checkpoint (its arrays do not match their "
                              f"checksum); nothing was changed")
    if case_digest(header.get("case_toml", "")) != header.get("case_sha256"):
        raise CheckpointError(f"{source}: damaged checkpoint (its case does not match its "
                              f"checksum); nothing was changed")
    return Checkpoint(header=header, arrays=arrays, source=source)


def read(folder) -> Checkpoint:
    """The checkpoint in ``folder`` (file :data:`FILE_NAME`), checked."""
    path = Path(folder) / FILE_NAME
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise CheckpointError(f"{path}: no checkpoint to resume from (a run writes one with "
                              f"--checkpoint-every SECONDS)") from None
    except OSError as err:
        raise CheckpointError(f"{path}: cannot be read: {err}") from None
    return decode(data, str(path))


# --- state of a run ---------------------------------------------------------------------------
def _buffer(buffers, name: str):
    """A kernel buffer by name from the runner's bundle (a mapping or an object)."""
    return buffers[name] if isinstance(buffers, dict) else getattr(buffers, name)


def _split(prefix: str, state: dict, header: dict, arrays: dict) -> None:
    """Provider state: numpy arrays into the npz (``prefix/key``), the rest into the header."""
    plain = {}
    for key, value in state.items():
        if isinstance(value, np.ndarray):
            arrays[f"{prefix}/{key}"] = value
        else:
            plain[key] = value
    header[prefix] = plain


def _join(prefix: str, checkpoint: Checkpoint) -> dict:
    state = dict(checkpoint.header.get(prefix) or {})
    for name, value in checkpoint.arrays.items():
        if name.startswith(prefix + "/"):
            state[name[len(prefix) + 1:]] = value
    return state


def capture(data, step_size: float, q, buffers, recorder, clamping, run_state: dict,
            wall_time: float) -> tuple[dict, dict]:
    """Header and arrays of the run's state at the entry of a pre-step (``data``: Exudyn's
    ``mbs.systemData``; ``q`` its coordinates already read there)."""
    import exudyn as exu

    t_start = float(data.GetTime(exu.ConfigurationType.StartOfStep))  # the last step's end
    arrays = {"q": np.array(q, dtype=float),
              "qd": np.array(data.GetODE2Coordinates_t(), dtype=float)}
    for name in BUFFERS:
        arrays[f"buffer/{name}"] = np.array(_buffer(buffers, name), copy=True)
    c = recorder.count
    for name in RECORDER_ARRAYS:
        arrays[f"recorder/{name}"] = np.array(getattr(recorder, name)[:c], copy=True)
    header = {"time": t_start, "steps_done": int(round(t_start / step_size)),
              "step_size": float(step_size), "wall_time": float(wall_time),
              "recorder": {"count": c, "next_time": float(recorder.next_time)},
              "run_state": {k: v for k, v in run_state.items()
                            if isinstance(v, (int, float, str))}}
    if clamping is not None and hasattr(clamping, "checkpoint_state"):
        _split("clamping", clamping.checkpoint_state(), header, arrays)
    return header, arrays


def restore(checkpoint: Checkpoint, q0, qd0, buffers, recorder, clamping,
            run_state: dict) -> None:
    """Put a checkpoint's state back into a freshly prepared run of the same case: the
    coordinates into ``q0`` / ``qd0`` (the solver's initial state) and everything else in
    place. Shapes are checked: a mismatch is a foreign checkpoint."""
    arrays, header = checkpoint.arrays, checkpoint.header

    def put(target, name):
        source = arrays[name]
        if source.shape != target.shape or source.dtype != target.dtype:
            raise CheckpointError(f"{checkpoint.source}: foreign checkpoint: {name} has shape "
                                  f"{source.shape} {source.dtype}, this model "
                                  f"{target.shape} {target.dtype}")
        target[...] = source

    try:
        put(q0, "q")
        put(qd0, "qd")
        for name in BUFFERS:
            target = _buffer(buffers, name)
            if (name in LATER_BUFFERS and target.size == 0
                    and f"buffer/{name}" not in arrays):
                continue
            put(target, f"buffer/{name}")
        c = int(header["recorder"]["count"])
        for name in RECORDER_ARRAYS:
            target = getattr(recorder, name)
            if c > len(target):
                raise CheckpointError(f"{checkpoint.source}: foreign checkpoint: {c} samples, "
                                      f"this run has room for {len(target)}")
            put(target[:c], f"recorder/{name}")
        recorder.count = c
        recorder.next_time = float(header["recorder"]["next_time"])
    except KeyError as err:
        raise CheckpointError(f"{checkpoint.source}: damaged checkpoint: {err} "
                              f"missing") from None
    run_state.update(header.get("run_state") or {})
    if clamping is not None and hasattr(clamping, "restore_state"):
        clamping.restore_state(_join("clamping", checkpoint))


# --- the solver ------------------------------------------------------------------------------------
# Exudyn's fixed-step explicit solve (measured, exudyn 1.13): step size h = (end - start) / N,
# step times accumulated t += h, the last step cut to end - t. A resumed solve therefore starts
# at the saved step time (accumulated bit for bit like the uninterrupted run) and keeps the full
# run's h, which (end - t) / N_left would miss in the last bits: it is set on the solver itself.
def restore_run(checkpoint: Checkpoint, mbs, settings, q0, qd0, buffers, recorder,
                clamping, run_state: dict) -> None:
    """Everything a resumed run does before its solve: restore the state (:func:`restore`),
    make the coordinates Exudyn's initial state and start the settings at the saved time."""
    import exudyn as exu

    restore(checkpoint, q0, qd0, buffers, recorder, clamping, run_state)
    data = mbs.systemData
    initial = exu.ConfigurationType.Initial
    data.SetODE2Coordinates(coordinates=q0, configuration=initial)
    data.SetODE2Coordinates_t(coordinates=qd0, configuration=initial)
    ti = settings.timeIntegration
    left = int(ti.numberOfSteps) - int(checkpoint.header["steps_done"])
    if left < 1 or not checkpoint.time < ti.endTime:
        raise CheckpointError(f"{checkpoint.source}: nothing left to run (saved at t = "
                              f"{checkpoint.time:.6g} s of {ti.endTime:g} s)")
    ti.startTime = checkpoint.time
    ti.numberOfSteps = left


def solve_resumed(mbs, settings, solver_type, step_size: float) -> None:
    """SolveDynamic's explicit path with the step size set exactly to ``step_size``."""
    import exudyn as exu

    settings.timeIntegration.solverType = solver_type
    solver = exu.MainSolverExplicit()
    solver.InitializeSolver(mbs, settings)
    it = solver.it
    it.currentStepSize = it.maxStepSize = it.initialStepSize = step_size
    ok = solver.SolveSteps(mbs, settings)
    solver.FinalizeSolver(mbs, settings)
    if ok is False:
        raise exu.SolverError("SolveDynamic terminated")


class Checkpointer:
    """When and where a running simulation writes its checkpoint: every ``every`` seconds of
    wall time (and/or every ``every_steps`` steps, for tests), and once when a stop is
    requested. ``write_bytes(path, data)`` writes atomically: the front door hands in its one
    atomic writer (postproc.files.atomic_write_bytes, via pushbelt.store)."""

    def __init__(self, folder, case_toml: str, write_bytes, every: float | None = None,
                 every_steps: int | None = None, clock=time.monotonic):
        self.path = Path(folder) / FILE_NAME
        self.case_toml = case_toml
        self.every = every
        self.every_steps = every_steps
        self.write_bytes = write_bytes
        self.clock = clock
        self.last = clock()
        self.steps = 0
        self.written = 0
        self.stop_written = False

    def due(self, stop_requested: bool) -> bool:
        """Called once per step: is a checkpoint due now?"""
        self.steps += 1
        if stop_requested:
            return not self.stop_written
        if self.every_steps is not None and self.steps >= self.every_steps:
            return True
        return self.every is not None and self.clock() - self.last >= self.every

    def write(self, header: dict, arrays: dict, stop_requested: bool = False) -> None:
        header = {**header, "case_toml": self.case_toml,
                  "case_sha256": case_digest(self.case_toml), "every": self.every,
                  "every_steps": self.every_steps,
                  "written_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
        self.write_bytes(self.path, encode(header, arrays))
        self.written += 1
        self.steps = 0
        self.last = self.clock()
        self.stop_written = self.stop_written or stop_requested

    def remove(self) -> None:
        self.path.unlink(missing_ok=True)
