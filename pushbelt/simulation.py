"""Run one case through the multibody model and store what it computed (the `simulate` job).

:func:`simulate` binds the case (pushbelt.bind: the belt's inputs and, with hydraulics.enabled,
the coupled circuit as clamping provider) and runs multibody.simulate.simulate. ``run_case`` is
the unit of work of the CLI and of sweeps: case in, CONTRACT.md summary out, ``summary.json``
and ``results.npz`` written atomically under ``out_dir`` whatever the outcome (complete,
interrupted or diverged), each carrying the case and provenance. With ``checkpoint_every`` the
run also keeps a checkpoint (multibody.checkpoint) in its folder, and ``resume`` continues a run
from one: the resumed run writes the same files as an uninterrupted one.
"""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from pushbelt.store import atomic_write_json, atomic_write_npz, results_metadata


def simulate(case, progress=None, stop=None, clamping=None, force_user_function: bool = False,
             checkpoint=None, resume=None):
    """The case's multibody run (multibody.simulate.simulate on the bound inputs); without a
    ``clamping`` provider of its own, the case's circuit is coupled when hydraulics.enabled
    (built as in the first run when resuming; the checkpoint then restores its state).
    Raises SimulationDiverged (exit 3, with the partial result) like the engine."""
    from multibody.simulate import simulate as run
    from pushbelt.bind import belt_inputs, clamping_provider

    inputs = belt_inputs(case)
    if clamping is None:
        clamping = clamping_provider(case, inputs)
    return run(inputs, progress=progress, stop=stop, clamping=clamping,
               force_user_function=force_user_function, checkpoint=checkpoint, resume=resume)


def _inputs_as_run(case):
    """The bound inputs with the secondary clamping the run starts with: the coupled circuit's
    (hydraulics.enabled) replaces operating.clamp_secondary, as in the run itself."""
    import dataclasses

    from pushbelt.bind import belt_inputs, clamping_provider

    inputs = belt_inputs(case)
    provider = clamping_provider(case, inputs)
    forces = getattr(provider, "initial_forces", None)
    if forces is None:
        return inputs
    return dataclasses.replace(inputs, control=dataclasses.replace(
        inputs.control, clamp_secondary=float(forces[1])))


def check_segment_count(case) -> None:
    """Refuse (BeltInputError, exit 2) a case whose belt the model would refuse (too coarse, or
    a reduced belt outside its validated range), before any work
    (multibody.segment_limits.check_segment_count on the inputs the run starts with)."""
    from multibody.segment_limits import check_segment_count as check

    check(_inputs_as_run(case))


def smallest_segment_count(case) -> int:
    """The smallest belt.n_elements the model runs for the case
    (multibody.segment_limits.smallest_segment_count on the inputs the run starts with)."""
    from multibody.segment_limits import smallest_segment_count as smallest

    return smallest(_inputs_as_run(case))


def segment_count_for(case) -> int:
    """The case's belt.n_elements raised to the smallest count the model runs for it, never
    above the physical count: for commands whose points cross the reduced belt's validated
    range (the clamping map's bisection, a traction curve's load axis), so that each point
    runs the coarsest belt that tells the full belt's story there."""
    return min(max(case.belt.n_elements, smallest_segment_count(case)), case.physical_elements)


# Creep-mode shifting needs the flank friction's regularisation below the creep's own radial
# sliding, 0.3-4 mm/s (docs/shifting.md: measured at 0.003 m/s the +10 % rate is 13 % low and
# 36 % steeper per log imbalance at +30 %; within 5 % below 1 mm/s). A "force" run on elastic
# sheaves that creeps (|d i/dt| below CREEP_RATE_MAX, the creep range measured: 0.01-0.15 1/s)
# with a coarser regularisation says so.
CREEP_FRICTION_VELOCITY = 0.00075   # m/s, what creep studies take (the slow shifting tests)
CREEP_FRICTION_VELOCITY_MAX = 1e-3  # m/s, above it a creeping "force" run warns
CREEP_RATE_MAX = 0.2                # 1/s


def creep_warnings(case, summary: dict) -> list[str]:
    """One line when a creep-mode shift ran with too coarse a friction regularisation."""
    rate, v_eps = summary.get("ratio_rate"), case.contact.friction_velocity
    if (case.operating.primary_control != "force"
            or case.pulleys.sheave_deformation != "elastic"
            or v_eps <= CREEP_FRICTION_VELOCITY_MAX
            or not isinstance(rate, (int, float)) or not math.isfinite(rate)
            or abs(rate) >= CREEP_RATE_MAX):
        return []
    return [f"creep-mode shift (d i/dt = {rate:.3g} 1/s) at contact.friction_velocity = "
            f"{v_eps:g} m/s: the creep slides the elements radially at about that speed, and "
            f"the regularisation damps it (at 0.003 m/s the +10 % rate is 13 % low); set "
            f"{CREEP_FRICTION_VELOCITY:g} m/s for creep studies (docs/shifting.md)"]


def _clean(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_results(out_dir, result, summary, case) -> None:
    """results.npz (arrays + metadata with the case and the summary) first, then summary.json,
    both atomic. A summary.json of an earlier run in the folder is removed first, so a write
    stopped midway never leaves a new results.npz next to an old summary."""
    out = Path(out_dir)
    (out / "summary.json").unlink(missing_ok=True)
    meta = results_metadata(case, run=result.meta, summary=summary, status=result.status)
    atomic_write_npz(out / "results.npz", result.to_arrays(), metadata=meta)
    atomic_write_json(out / "summary.json", summary)


def _progress_lines(end_time: float, interval: float, stream=None):
    """A progress callback printing one plain line every ``interval`` seconds of wall time
    (the first when the integration starts), for logs and batch jobs."""
    stream = stream or sys.stderr
    wall0 = time.perf_counter()
    last = [-math.inf]

    def callback(fraction):
        now = time.perf_counter()
        if now - last[0] >= interval:
            last[0] = now
            print(f"pushbelt simulate: t = {fraction * end_time:.6g} s of {end_time:g} s "
                  f"({100 * fraction:.1f} %), {now - wall0:.1f} s wall", file=stream, flush=True)

    return callback


def _with_timing(summary: dict, case) -> dict:
    """The summary with the load ramp the run used beside its window (after window_end)."""
    out = {}
    for key, value in summary.items():
        out[key] = value
        if key == "window_end":
            out["load_ramp_start"] = case.operating.load_ramp_start
            out["load_ramp_duration"] = case.operating.load_ramp_duration
    return out


def _checkpointer(case, folder, every, steps):
    """The run's checkpoint writer (None without checkpoints), written with the atomic writer
    of the result files."""
    if every is None and steps is None:
        return None
    from multibody.checkpoint import Checkpointer
    from pushbelt.case import dump_case
    from pushbelt.store import atomic_write_bytes

    if folder is None:
        from pushbelt.schema import CaseError

        raise CaseError("--checkpoint-every", every, "needs --out DIR: the checkpoint is "
                        "written into the output folder")
    return Checkpointer(folder, dump_case(case, comments=False), every=every,
                        every_steps=steps, write_bytes=atomic_write_bytes)


def run_case(case, out_dir=None, progress=False, stop=None, log_interval=None,
             return_result=False, checkpoint_every=None, resume=None, checkpoint_dir=None,
             checkpoint_steps=None, remove_checkpoint=True):
    """Simulate the case; return the summary, or ``(summary, result)`` with ``return_result``
    (the multibody.result.BeltResult). "auto" timing keys are resolved first
    (:meth:`pushbelt.case.Case.resolved`): the results store the numbers the run used. Raises
    SimulationDiverged (exit 3) after writing the partial results when the run diverges (its
    ``summary`` and ``result`` attributes hold the summary and the partial result).
    ``progress`` shows a progress bar; ``log_interval`` [s] prints a plain progress line on
    stderr that often instead. ``stop`` (e.g. pushbelt.interrupt.StopOnSignal) ends the run
    cleanly with status "incomplete".

    ``checkpoint_every`` [s of wall time] keeps a checkpoint in ``checkpoint_dir`` (default
    ``out_dir``), also written when a stop is requested (``checkpoint_steps``: every that many
    steps instead, for tests); ``resume`` (a multibody.checkpoint.Checkpoint of this case)
    continues from one. Once the run has ended (complete or diverged) and its results are
    written, the checkpoint is removed (unless ``remove_checkpoint`` is false: a sweep removes
    it once the point is in its table); a stopped run keeps it for ``--resume``."""
    from hydraulics.result import fluctuation  # eq. 34's one home, for the summary
    from multibody.result import ratio_range_warnings, summarize
    from multibody.simulate import SimulationDiverged

    case = case.resolved()

    bar = None
    callback = None
    if log_interval is not None:
        callback = _progress_lines(case.solver.end_time, log_interval)
    elif progress:
        from tqdm import tqdm

        bar = tqdm(total=1000, desc=f"simulate {case.solver.end_time:g} s", unit="‰",
                   leave=True, mininterval=0.5, bar_format="{l_bar}{bar}| {elapsed}<{remaining}")

        def callback(fraction):
            bar.update(max(0, min(1000, int(1000 * fraction)) - bar.n))

    if log_interval is not None:
        print(f"pushbelt simulate: building the model of {case.belt.n_elements} segments "
              "(the contact kernel is compiled on first use)", file=sys.stderr, flush=True)
    checkpoint = _checkpointer(case, checkpoint_dir or out_dir, checkpoint_every,
                               checkpoint_steps)
    wall0 = time.perf_counter()
    error = None
    try:
        result = simulate(case, progress=callback, stop=stop, checkpoint=checkpoint,
                          resume=resume)
    except SimulationDiverged as err:
        result, error = err.result, err
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - wall0
    if resume is not None:  # the wall time of the whole run, up to the checkpoint and since
        wall += float(resume.header.get("wall_time", 0.0))
    summary = _with_timing({k: _clean(v) for k, v in summarize(result, wall, fluctuation).items()},
                           case)
    from pushbelt.losses import transmission_of  # losses outside the variator (issue 16)

    summary.update({k: _clean(v) for k, v in transmission_of(case, summary).items()})
    summary["warnings"] = (list(summary.get("warnings") or [])
                           + ratio_range_warnings(result, case.variator.ratio_min,
                                                  case.variator.ratio_max)
                           + creep_warnings(case, summary))
    if out_dir is not None:
        write_results(out_dir, result, summary, case)
    if remove_checkpoint and result.status != "incomplete":  # results written: no resume
        if checkpoint is not None:
            checkpoint.remove()
        elif resume is not None and resume.source:
            Path(resume.source).unlink(missing_ok=True)
    if error is not None:
        error.summary = summary  # for the CLI (--json) and sweeps (the table row)
        raise error
    return (summary, result) if return_result else summary
