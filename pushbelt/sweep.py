"""Parameter sweeps: run one case per grid point on a process pool or a Dask cluster.

* :func:`run_point` runs one point from plain data (a nested case dict is rebuilt with
  :func:`pushbelt.case.make_case` in the worker: Exudyn systems with user functions do not
  pickle, so each worker builds its own model).
* :func:`plan_points` validates every point before anything runs (bad key or value: CaseError,
  exit 2) and gives each a stable id: a hash of the point's full case and the model, so a rerun
  of the same sweep recognises the points already in the table.
* :func:`run_sweep` maps the points over a ``concurrent.futures`` executor: a spawn-context
  process pool (one single-threaded worker per core by default) or, with ``scheduler``,
  ``distributed.Client(address).get_executor()``. Workers return summaries and their result
  files as bytes; only this (parent) process writes, so the workers need no shared disk. Each
  finished point is appended at once to DIR/sweep.csv (see :mod:`pushbelt.sweep_table`) with
  its files under DIR/points/<id>/. A failed or diverged point is recorded with its error and
  the sweep goes on. SIGINT / SIGTERM stop submitting, cancel what has not started, record what
  has finished and end the running workers (their points run again on a rerun).
* Checkpoints (multibody model): with ``checkpoint_every`` each running point keeps a
  checkpoint in DIR/points/<id>/checkpoint (the worker writes it there: a local pool, or a
  folder the cluster's workers share); a point killed with its sweep resumes from it on the
  rerun, and its checkpoint is removed once the point is in the table.
"""
from __future__ import annotations

import concurrent.futures as cf
import contextlib
import hashlib
import importlib
import importlib.util
import json
import math
import os
import signal
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from pushbelt.schema import CaseError

MODELS = ("multibody", "analytic")
# One thread per worker: a pool of N single-threaded processes, not N processes of N threads.
THREAD_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
              "NUMBA_NUM_THREADS", "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")
FIXED_COLUMNS = ("point_id", "model")
RESULT_COLUMNS = ("status", "error", "wall_time")
# summary keys of a multibody run added after the first sweep tables: the step the run used and
# its warnings, the ratio shifting keys (multibody.result.SHIFT_KEYS, issue 14), the sliding
# dither (multibody.result.DITHER_KEYS, issue 12), the transmission efficiency ([losses]) and
# the spiral running (multibody.result.SPIRAL_KEYS, issue 14) (an older folder keeps its header
# without them, see SweepTable's ``added``)
RUN_COLUMNS = ("step_size", "warnings", "ratio_start", "ratio_end", "ratio_rate",
               "thrust_ratio_equilibrium", "sliding_dither_primary", "sliding_dither_secondary",
               "efficiency_transmission", "radius_excursion_primary",
               "radius_excursion_secondary", "sheave_delta_primary", "sheave_delta_secondary")


# --- one point ------------------------------------------------------------------------------------
def _model_function(model: str):
    """The ``run_case(case, out_dir=None, progress=False) -> summary`` of a model name."""
    if model == "analytic":
        from pushbelt.analytic_point import run_case
        return run_case
    if model == "multibody":
        from pushbelt.simulation import run_case  # lazy: the multibody model is heavy
        return run_case
    module_name, _, name = model.partition(":")
    return getattr(importlib.import_module(module_name), name)


def check_model(model: str) -> None:
    """Refuse (CaseError, exit 2) a model that cannot run here, before anything runs."""
    if model == "analytic":
        return
    if model == "multibody":
        if importlib.util.find_spec("pushbelt.simulation") is None:
            raise CaseError("--model", model, "the multibody model (pushbelt.simulation) is not "
                            "in this installation; use --model analytic")
        return
    if ":" not in model:
        raise CaseError("--model", model, f"must be one of {', '.join(MODELS)} or "
                        "package.module:function")
    try:
        fn = _model_function(model)
    except (ImportError, AttributeError) as err:
        raise CaseError("--model", model, f"cannot be loaded: {err}") from None
    if not callable(fn):
        raise CaseError("--model", model, "is not a function")


def run_point(case, out_dir=None, model: str = "multibody", progress: bool = False,
              checkpoint: dict | None = None) -> dict:
    """Run one point: ``case`` is a Case or its nested dict (rebuilt here, in the worker).
    Returns the model's summary dict; raises what the model raises. ``checkpoint`` (multibody
    only): ``{"folder", "every", "steps"}``; a checkpoint already in the folder is resumed
    (refused, CheckpointError, when it belongs to another case)."""
    from pushbelt.case import Case, make_case

    if not isinstance(case, Case):
        case = make_case(case)
    case = case.resolved()  # "auto" ramp and window -> the seconds this point runs with
    if checkpoint is None or model != "multibody":
        return _model_function(model)(case, out_dir=out_dir, progress=progress)
    from multibody.checkpoint import FILE_NAME, read
    from pushbelt.case import dump_case

    folder = Path(checkpoint["folder"])
    every, steps, resume = checkpoint.get("every"), checkpoint.get("steps"), None
    if (folder / FILE_NAME).is_file():
        resume = read(folder)
        resume.check_case(dump_case(case, comments=False), "this sweep point")
        if every is None and steps is None:  # keep the interval the point was started with
            every, steps = resume.header.get("every"), resume.header.get("every_steps")
    return _model_function(model)(case, out_dir=out_dir, progress=progress,
                                  checkpoint_every=every, checkpoint_steps=steps,
                                  checkpoint_dir=folder, resume=resume, remove_checkpoint=False)


def _plain(value):
    """JSON-safe plain data: NaN/inf -> None, numpy scalars -> Python numbers."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        try:
            value = value.item()
        except (TypeError, ValueError):
            return str(value)
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return str(value)


def point_task(case_data: dict, model: str, checkpoint: dict | None = None) -> dict:
    """What a worker runs: one point into a private temporary folder, every failure caught.

    Returns plain data only (exceptions of the models need not unpickle in the parent):
    ``{"summary", "status", "error", "wall_time", "files": {relative path: bytes}}``.
    """
    start = time.perf_counter()
    files, error = {}, None
    try:
        with tempfile.TemporaryDirectory(prefix="pushbelt-point-") as tmp:
            summary = run_point(case_data, out_dir=tmp, model=model, checkpoint=checkpoint)
            for path in sorted(Path(tmp).rglob("*")):
                if path.is_file():
                    files[path.relative_to(tmp).as_posix()] = path.read_bytes()
        summary = _plain(dict(summary))
        status = summary.get("status") or "complete"
    except Exception as err:  # noqa: BLE001 - recorded in the table, the sweep goes on
        summary = _plain(dict(getattr(err, "summary", None) or {}))
        status = "diverged" if getattr(err, "exit_status", None) == 3 else "failed"
        error = f"{type(err).__name__}: {err}"
    return {"summary": summary, "status": status, "error": error,
            "wall_time": time.perf_counter() - start, "files": files}


def _worker_init():
    """Pool worker start: single-threaded numerics; SIGINT is the parent's to handle."""
    for name in THREAD_ENV:
        os.environ[name] = "1"
    signal.signal(signal.SIGINT, signal.SIG_IGN)


# --- planning ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Point:
    """One grid point: its id, its overrides (validated values) and its full case as plain data."""

    id: str
    overrides: dict
    case_data: dict


def point_id(case_data: dict, model: str) -> str:
    """Stable id of a point: sha256 of its full case (base and overrides) and the model."""
    text = json.dumps({"model": model, "case": case_data}, sort_keys=True,
                      separators=(",", ":"), default=list)
    return "p" + hashlib.sha256(text.encode("utf-8")).hexdigest()[:15]


def _describe(overrides: dict) -> str:
    return ", ".join(f"{k}={v!r}" for k, v in overrides.items()) or "the base case"


def plan_points(base_case, overrides_list, model: str) -> list[Point]:
    """Build and validate every point's case up front; a bad value raises CaseError naming the
    key and the point. For the multibody model a point the model would refuse (too few
    segments on a wrap: BeltInputError, exit 2) is refused here too, before anything runs.
    Points with the same case (duplicate grid values) are kept once."""
    from pushbelt.case import split_key

    model_check = None
    if model == "multibody":
        from pushbelt.simulation import check_segment_count as model_check

    points, seen = [], set()
    total = len(overrides_list)
    for n, overrides in enumerate(overrides_list, start=1):
        try:
            case = base_case.with_overrides(overrides)
            if model_check is not None:
                model_check(case)
        except CaseError as err:
            raise CaseError(err.key, err.value, f"{err.allowed} (grid point {n} of {total}: "
                            f"{_describe(overrides)})") from None
        except ValueError as err:  # the model's own refusal (BeltInputError): name the point
            if getattr(err, "exit_status", None) != 2:
                raise
            err.args = (f"{err} (grid point {n} of {total}: {_describe(overrides)})",)
            raise
        values = {}
        for key in overrides:
            section, name = split_key(key)
            values[key] = getattr(getattr(case, section), name)
        data = case.resolved().to_dict()  # the numbers it runs with: "auto" follows end_time
        pid = point_id(data, model)
        if pid in seen:
            continue
        seen.add(pid)
        points.append(Point(pid, values, data))
    return points


def table_columns(points, model: str) -> list[str]:
    """point_id, model, the swept keys, status, error, wall_time, the summary keys."""
    from pushbelt.analytic_point import EXTRA_KEYS, SUMMARY_KEYS

    keys = []
    for p in points:
        keys += [k for k in p.overrides if k not in keys]
    if model == "analytic":
        extra = EXTRA_KEYS
    elif model == "multibody":
        from multibody.result import EXTRA_KEYS

        extra = (*RUN_COLUMNS, *EXTRA_KEYS)
    else:
        extra = ()
    summary = [k for k in (*SUMMARY_KEYS, *extra) if k not in RESULT_COLUMNS and k != "model"]
    return [*FIXED_COLUMNS, *keys, *RESULT_COLUMNS, *summary]


# --- executors --------------------------------------------------------------------------------------
def default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover
        return os.cpu_count() or 1


@contextlib.contextmanager
def _single_threaded_env():
    """Children spawned meanwhile start with one BLAS/OpenMP/numba thread each."""
    saved = {k: os.environ.get(k) for k in THREAD_ENV}
    os.environ.update({k: "1" for k in THREAD_ENV})
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


class LocalPool:
    """A spawn-context ProcessPoolExecutor of single-threaded workers that can be restarted (a
    worker that dies breaks the pool) and ended at once (SIGINT)."""

    def __init__(self, workers: int):
        import multiprocessing

        self.capacity = workers
        self._context = multiprocessing.get_context("spawn")
        self.executor = None
        self.restart()

    def restart(self):
        if self.executor is not None:
            self.executor.shutdown(wait=True, cancel_futures=True)
        self.executor = cf.ProcessPoolExecutor(max_workers=self.capacity, mp_context=self._context,
                                               initializer=_worker_init)

    def submit(self, fn, *args):
        return self.executor.submit(fn, *args)

    def terminate(self):
        """End the workers now (what they were running is lost and runs again on a rerun)."""
        for proc in list((getattr(self.executor, "_processes", None) or {}).values()):
            if proc.is_alive():
                proc.terminate()
        self.executor.shutdown(wait=True, cancel_futures=True)

    def close(self):
        self.executor.shutdown(wait=True, cancel_futures=True)  # a no-op once shut down


class DaskPool:
    """An existing Dask distributed cluster through ``Client(address).get_executor()``."""

    def __init__(self, address: str, workers: int | None = None, timeout: float = 10.0):
        try:
            from distributed import Client
        except ImportError:
            raise CaseError("--scheduler", address, "needs the dask distributed package: "
                            "pip install 'pushbelt[dist]'") from None
        if "://" not in address:
            raise CaseError("--scheduler", address, "must be an address such as "
                            "tcp://HOST:PORT")
        try:
            self.client = Client(address, timeout=timeout)
        except (OSError, TimeoutError) as err:
            raise CaseError("--scheduler", address, f"cannot connect: {err}") from None
        threads = sum(self.client.nthreads().values()) or 1
        self.capacity = min(workers, threads) if workers else threads
        self.executor = self.client.get_executor(pure=False)

    def submit(self, fn, *args):
        return self.executor.submit(fn, *args)

    def terminate(self):
        self.executor.shutdown(wait=False)  # cancels the futures on the cluster

    def close(self):
        if self.client.status not in ("closed", "closing"):
            self.executor.shutdown(wait=False)
            self.client.close()


# --- progress ---------------------------------------------------------------------------------------
class Progress:
    """Points done, failed and the estimated time left on stderr: a tqdm bar on a terminal, one
    line per point otherwise (batch logs)."""

    def __init__(self, total: int, skipped: int, enabled: bool = True, stream=None):
        self.total, self.done, self.failed = total, 0, 0
        self.stream = stream or sys.stderr
        self.enabled = enabled and total > 0
        self.start = time.monotonic()
        self.bar = None
        if self.enabled and skipped:
            print(f"pushbelt sweep: {skipped} point(s) already in the table, skipped",
                  file=self.stream)
        if self.enabled and getattr(self.stream, "isatty", lambda: False)():
            from tqdm import tqdm

            self.bar = tqdm(total=total, file=self.stream, unit="point", desc="sweep",
                            dynamic_ncols=True, mininterval=0.5)

    def update(self, point_id: str, status: str, wall_time: float):
        self.done += 1
        self.failed += status != "complete"
        if not self.enabled:
            return
        if self.bar is not None:
            self.bar.set_postfix(failed=self.failed, refresh=False)
            self.bar.update(1)
            return
        elapsed = time.monotonic() - self.start
        left = elapsed / self.done * (self.total - self.done)
        print(f"[{self.done}/{self.total}] {point_id} {status} in {wall_time:.2f} s; "
              f"{self.failed} failed; about {left:.0f} s left", file=self.stream, flush=True)

    def close(self):
        if self.bar is not None:
            self.bar.close()


# --- the sweep --------------------------------------------------------------------------------------
@dataclass
class SweepReport:
    """What a sweep did: the counts of CONTRACT.md's --json object, and why it stopped."""

    points_total: int
    points_skipped: int
    points_done: int = 0
    points_failed: int = 0
    table: str = ""
    signal: int | None = None  # signal number that stopped the sweep, if any
    failed_ids: list = field(default_factory=list)

    @property
    def exit_status(self) -> int:
        if self.signal is not None:
            return 128 + self.signal  # 130 after SIGINT, 143 after SIGTERM (CONTRACT.md)
        return 0

    def to_json(self) -> dict:
        return {"points_total": self.points_total, "points_done": self.points_done,
                "points_skipped": self.points_skipped, "points_failed": self.points_failed,
                "points_remaining": (self.points_total - self.points_skipped - self.points_done),
                "table": self.table, "interrupted": self.signal is not None}


@contextlib.contextmanager
def _stop_on_signals(stop: threading.Event, box: list):
    """SIGINT/SIGTERM set ``stop`` (installed explicitly: a background job may start with SIGINT
    ignored). Only possible from the main thread; elsewhere the caller's handlers stay."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        if not box:
            box.append(signum)
        stop.set()

    saved = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in saved.items():
            signal.signal(s, h)


def _write_point_files(directory: Path, point: Point, files: dict):
    from pushbelt.case import dump_case, make_case
    from pushbelt.store import atomic_write_bytes, atomic_write_text

    folder = directory / "points" / point.id
    for name, data in files.items():
        atomic_write_bytes(folder / name, data)
    atomic_write_text(folder / "case.toml", dump_case(make_case(point.case_data), comments=False))


def run_sweep(points, out_dir, model: str = "multibody", *, workers: int | None = None,
              scheduler: str | None = None, progress: bool = True, retry_failed: bool = False,
              pool=None, checkpoint_every: float | None = None,
              checkpoint_steps: int | None = None) -> SweepReport:
    """Run the points not yet in DIR/sweep.csv and append each as it finishes.

    ``checkpoint_every`` [s of wall time] (``checkpoint_steps``: steps, for tests): each
    multibody point keeps a checkpoint in its folder; a point with a checkpoint there resumes
    from it in any case.

    ``pool``: an object with ``submit``, ``capacity``, ``terminate``, ``close`` (and optionally
    ``restart``); by default a :class:`LocalPool` of ``workers`` processes (one per core), or a
    :class:`DaskPool` on ``scheduler``. Returns a :class:`SweepReport` (its ``exit_status`` is
    130 / 143 when a signal stopped the sweep).
    """
    from pushbelt.sweep_table import SweepTable

    out = Path(out_dir)
    points = list(points)
    columns = table_columns(points, model)
    own_pool = pool is None
    if own_pool and scheduler:
        pool = DaskPool(scheduler, workers)  # connect first: a bad address writes nothing
    try:
        with SweepTable(out, columns, added=RUN_COLUMNS) as table:
            if retry_failed:
                table.drop({r["point_id"] for r in table.rows if r["status"] != "complete"})
            done = table.done_ids
            todo = [p for p in points if p.id not in done]
            report = SweepReport(points_total=len(points),
                                 points_skipped=len(points) - len(todo), table=str(table.path))
            checkpoints = None
            if model == "multibody":
                checkpoints = {"every": checkpoint_every, "steps": checkpoint_steps}
            if todo:
                _run_todo(pool, todo, model, out, table, report, workers, progress,
                          checkpoints)
    finally:
        if own_pool and pool is not None:
            pool.close()
    return report


def _run_todo(pool, todo, model, out, table, report, workers, progress, checkpoints=None):
    """Drive the points through the pool (a local one made here unless given) with the signal
    handlers in place; on a signal, end the workers and note it in the report."""
    stop, box = threading.Event(), []
    bar = Progress(len(todo), report.points_skipped, enabled=progress)
    local = pool is None
    with _stop_on_signals(stop, box), (_single_threaded_env() if local
                                       else contextlib.nullcontext()):
        if local:
            pool = LocalPool(workers or default_workers())
        try:
            _drive(pool, todo, model, out, table, report, bar, stop, checkpoints)
            if stop.is_set():
                report.signal = box[0] if box else signal.SIGINT
                pool.terminate()
        except BaseException:
            pool.terminate()
            raise
        finally:
            bar.close()
            if local:
                pool.close()


def _drive(pool, todo, model, out, table, report, bar, stop, checkpoints=None):
    """The submit / record loop (parent only). A worker that dies breaks a process pool and
    every point in flight with it: those points are run again one at a time, and a point that
    breaks the pool when running alone is recorded as failed."""
    queue = list(reversed(todo))   # pop() from the end: grid order
    suspects: list = []            # points in flight when a worker died
    inflight: dict = {}            # future -> (point, ran alone)

    def record(point, result):
        _write_point_files(out, point, result["files"])  # files first: a row implies its folder
        row = {**result["summary"], **point.overrides, "point_id": point.id, "model": model,
               "status": result["status"], "error": result["error"],
               "wall_time": result["wall_time"]}
        table.append(row)
        if result["status"] in ("complete", "diverged"):  # in the table: nothing to resume
            (out / "points" / point.id / "checkpoint").unlink(missing_ok=True)
        report.points_done += 1
        if result["status"] != "complete":
            report.points_failed += 1
            report.failed_ids.append(point.id)
        bar.update(point.id, result["status"], result["wall_time"])

    def failure(message):
        return {"summary": {}, "status": "failed", "error": message, "wall_time": None,
                "files": {}}

    while (queue or suspects or inflight) and not stop.is_set():
        limit = 1 if suspects else 2 * pool.capacity  # a short queue: cancel stays cheap
        while len(inflight) < limit and (suspects or queue) and not stop.is_set():
            alone = bool(suspects)
            source = suspects if alone else queue
            point = source.pop()
            try:
                options = None if checkpoints is None else {
                    **checkpoints, "folder": str(out / "points" / point.id)}
                inflight[pool.submit(point_task, point.case_data, model, options)] = (point,
                                                                                      alone)
            except cf.process.BrokenProcessPool:
                source.append(point)  # not started: the futures in flight report the break
                if not inflight:
                    pool.restart()
                break
        finished, _ = cf.wait(list(inflight), timeout=0.25, return_when=cf.FIRST_COMPLETED)
        broken = []
        for future in finished:
            point, alone = inflight.pop(future)
            if future.cancelled():
                queue.append(point)
                continue
            err = future.exception()
            if err is None:
                record(point, future.result())
            elif isinstance(err, cf.process.BrokenProcessPool) and hasattr(pool, "restart"):
                broken.append((point, alone))
            else:
                record(point, failure(f"{type(err).__name__}: {err}"))
        if broken:
            broken += list(inflight.values())  # the pool is gone: these are lost too
            inflight.clear()
            pool.restart()
            if len(broken) == 1 and broken[0][1]:
                record(broken[0][0], failure("the worker process died while running this point"))
            else:
                suspects.extend(point for point, _ in broken)
    for future, (point, _) in list(inflight.items()):  # a signal: keep what finished meanwhile
        if future.done() and not future.cancelled() and future.exception() is None:
            record(point, future.result())
        else:
            future.cancel()
