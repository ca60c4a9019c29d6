"""One benchmark measurement per process: the model, the bare-engine baseline, the empty-callback
floor, the kernel alone, hydraulics and geometry throughput, peak memory.

``benchmarks/run.py`` starts this file once per measurement (``python benchmarks/measure.py KIND
SPEC_JSON RESULT_FILE``) so that each has its own peak RSS (VmHWM) and no numba / Exudyn state
leaks between points. The functions are importable for the smoke test.

Timing conventions (wall seconds per simulated second, "cost"):
- model: one ``simulate`` run of ``start + measure`` seconds; the progress callback (called at
  sample times) stamps the wall clock, and the cost is the wall time between the first stamp at
  or after ``start`` and the last stamp, over the simulated time between them (and the same
  with the process CPU time, which a busy machine inflates less). Set-up, the numba
  cache load, Exudyn's assembly and the start-up transient are excluded.
- baseline and floor: one SolveDynamic call of ``measure`` seconds from the initial state, less
  a 10-step call (the solver's set-up), over ``measure`` less 10 steps. There is no contact, so
  no start-up transient to skip; ``start`` only sets the case's load ramp.
"""
from __future__ import annotations

import json
import math
import os
import platform
import resource
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

PAPER_ELEMENT_THICKNESS = 5.5e-3  # m, paper Table 1: the mass per element is for this thickness


# --- cases -----------------------------------------------------------------------------------
def benchmark_overrides(n_elements: int, base_case=None) -> list[str]:
    """Overrides that give an N-segment belt; above the case's physical count the element is a
    production-style one of thickness L / N with its mass scaled by the thickness (total belt
    mass kept)."""
    from pushbelt.case import load_case

    case = base_case or load_case()
    out = [f"belt.n_elements={n_elements}"]
    if n_elements > case.physical_elements:
        thickness = case.variator.belt_length / n_elements
        mass = case.belt.element_mass * thickness / case.belt.element_thickness
        out += [f"belt.element_thickness={thickness!r}", f"belt.element_mass={mass!r}"]
    return out


def benchmark_case(n_elements: int, start: float, measure: float, extra=(), sample_period=None):
    """The default case at N segments, run for start + measure seconds. The load ramp of the
    default case (0.02 s + 0.08 s) is compressed into [0, start] so that the measured part runs
    at the default operating point (full load torque) after the start-up; the steady window is
    the measured part. ``extra``: more KEY=VALUE overrides (applied last)."""
    from pushbelt.case import load_case

    base = load_case(overrides=list(extra))
    end = start + measure
    sp = sample_period if sample_period is not None else min(base.solver.sample_period,
                                                             measure / 20.0)
    over = benchmark_overrides(n_elements, base) + [
        f"operating.load_ramp_start=0.0", f"operating.load_ramp_duration={start!r}",
        f"solver.end_time={end!r}", f"solver.steady_window={measure!r}",
        f"solver.sample_period={sp!r}"]
    return load_case(overrides=over + list(extra))


def admissible_n(n_elements: int, extra=()) -> tuple[int, str]:
    """The smallest N >= n_elements the model accepts (it refuses fewer than 8 segments on the
    smaller wrap), and the refusal message for n_elements ("" when it is accepted)."""
    from pushbelt.case import load_case
    from pushbelt.simulation import check_segment_count

    base = load_case(overrides=list(extra))
    message = ""
    for n in range(n_elements, base.physical_elements * 10):
        case = load_case(overrides=list(extra) + benchmark_overrides(n, base))
        try:
            check_segment_count(case)
            return n, message
        except ValueError as err:
            message = message or str(err)
    raise ValueError(f"no admissible segment count from {n_elements}: {message}")


def nice_floor(x: float) -> float:
    """x rounded down to two significant digits (a step size one can write down)."""
    e = math.floor(math.log10(x)) - 1
    return float(f"{math.floor(x / 10.0 ** e + 1e-9)}e{e}")


def choose_step(n_elements: int, rule: str = "stable", extra=(), safety: float = 0.8) -> dict:
    """The step for N segments. With solver.step_size = "auto" (the default) both rules give
    the step the model chooses itself (multibody.simulate.step_size_of). With a number: rule
    "case" = that number; "stable" = that number, unless it exceeds ``safety`` x the model's
    explicit stability limit (multibody.simulate.run_limits), then that limit rounded down to
    two digits."""
    from multibody.simulate import AUTO_STEP, accuracy_cap, prepare, run_limits, step_size_of
    from pushbelt.bind import belt_inputs
    from pushbelt.case import load_case

    base = load_case(overrides=list(extra))
    case = load_case(overrides=list(extra) + benchmark_overrides(n_elements, base))
    h_case = case.solver.step_size
    inputs = belt_inputs(case)
    params, layout, _, _ = prepare(inputs)
    limits = run_limits(params, layout, inputs)  # the run's own: band substeps, friction
    limit = min(limits)
    if h_case == AUTO_STEP:
        h = step_size_of(case.solver, limits, accuracy_cap(params, layout, inputs))
    elif rule == "case" or h_case <= safety * limit:
        h = h_case
    else:
        h = nice_floor(safety * limit)
    return {"step_size": h, "case_step_size": h_case, "stable_step": limit, "rule": rule}


# --- process facts ---------------------------------------------------------------------------
def peak_rss_mb() -> float:
    """Peak resident set size of this process [MiB] (VmHWM, else ru_maxrss)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def machine_info() -> dict:
    """CPU model, cores, memory, Python, exudyn/numba/numpy versions, load average."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    mem_gib = None
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemTotal:"):
                    mem_gib = round(int(line.split()[1]) / 1024.0 ** 2, 1)
    except OSError:
        pass
    from importlib import metadata

    versions = {}
    for name in ("exudyn", "numba", "numpy", "scipy"):
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return {"cpu": cpu, "cores": os.cpu_count(), "memory_gib": mem_gib,
            "python": platform.python_version(), "platform": platform.platform(),
            "versions": versions, "load_average": list(os.getloadavg())}


# --- the model ------------------------------------------------------------------------------
def nearest_segments(layout):
    """Index of the segment pitch point nearest to each band node (the kernel's start hint)."""
    import numpy as np

    pose = layout.segment_pose[:, :2]
    d = np.linalg.norm(layout.band_position[:, None, :] - pose[None, :, :], axis=2)
    return np.argmin(d, axis=1).astype(np.int64)


def kernel_timing(case, calls: int = 1000, repeats: int = 15) -> dict:
    """Wall time of one ``belt_forces`` call on the initial state (median and best of the
    repeats), and of the same call wrapped like the runner's force function (np.asarray of the
    coordinates, status and stop checks) given Python lists, as Exudyn (1.13) passes q and q_t
    to a force user function; the wrapper overhead is the difference of the best times (robust
    on a loaded machine). ``wrapper_array_*``: the same wrapper given numpy arrays."""
    import numpy as np

    from multibody import kernel as K
    from multibody.simulate import initial_coordinates, make_run_buffers, prepare
    from pushbelt.bind import belt_inputs

    params, layout, par, drive0 = prepare(belt_inputs(case))
    q, qd = initial_coordinates(layout, drive0, not params.flowing_band)
    hint = nearest_segments(layout)
    buf = make_run_buffers(params, layout, par, q, hint)
    f, acc = buf.f, buf.acc
    kernel = K.belt_forces
    kernel(0.0, q, qd, *buf)  # compile / cache
    state, stop, next_time = {}, [False], [1e30]
    ql, qdl = q.tolist(), qd.tolist()  # Exudyn hands a user function Python lists

    def wrapper(mbs, t, item, qq, qq_t):  # the shape of multibody.simulate's force function
        qa = np.asarray(qq)
        qda = np.asarray(qq_t)
        kernel(t, qa, qda, *buf)
        if t >= next_time[0]:
            pass
        if acc[K.A_STATUS] != K.OK:
            state["stop"] = "diverged"
        if stop[0]:
            state["stop"] = "incomplete"
        return f

    def per_call(fn):
        """(best, median) over the repeats of the mean time per call."""
        samples = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            for _ in range(calls):
                fn()
            samples.append((time.perf_counter() - t0) / calls)
        return min(samples), statistics.median(samples)

    k_best, k_med = per_call(lambda: kernel(1e-3, q, qd, *buf))
    w_best, w_med = per_call(lambda: wrapper(None, 1e-3, 0, q, qd))
    l_best, l_med = per_call(lambda: wrapper(None, 1e-3, 0, ql, qdl))
    # Velocity Verlet runs set the forces from a pre-step function that reads the state as
    # numpy arrays (multibody.simulate): the array wrapper is the model's path there; the
    # list wrapper is the force-user-function path (multi-stage schemes such as RK44)
    return {"kernel_call_s": k_med, "kernel_call_best_s": k_best,
            "wrapper_call_s": w_med, "wrapper_call_best_s": w_best,
            "wrapper_overhead_s": max(w_best - k_best, 0.0),
            "wrapper_list_call_best_s": l_best,
            "wrapper_list_overhead_s": max(l_best - k_best, 0.0),
            "wrapper_array_call_best_s": w_best,
            "wrapper_array_overhead_s": max(w_best - k_best, 0.0),
            "calls_timed": calls * repeats}


def model_point(n_elements: int, start: float, measure: float, extra=()) -> dict:
    """Cost of the full model (see the module docstring), its force-call count and the kernel
    timing on the initial state."""
    from multibody.simulate import SimulationDiverged
    from pushbelt.simulation import simulate

    case = benchmark_case(n_elements, start, measure, extra)
    stamps = []

    def progress(fraction):
        stamps.append((fraction * case.solver.end_time, time.perf_counter(), time.process_time()))

    wall0 = time.perf_counter()
    status, message = "complete", ""
    try:
        result = simulate(case, progress=progress)
    except SimulationDiverged as err:
        result, status, message = err.result, "diverged", str(err)
    wall_total = time.perf_counter() - wall0
    after = [st for st in stamps if st[0] >= start - 1e-12]
    if len(after) < 2:
        raise RuntimeError(f"model run at N = {n_elements} stopped before the measured part "
                           f"({status}: {message})")
    (t_a, w_a, c_a), (t_b, w_b, c_b) = after[0], after[-1]
    cost = (w_b - w_a) / (t_b - t_a)
    cpu_cost = (c_b - c_a) / (t_b - t_a)
    meta = result.meta
    h = case.solver.step_size
    steps = case.solver.end_time / h
    slip = None
    try:
        from multibody.result import summarize

        slip = summarize(result, wall_total).get("slip")
    except Exception:  # noqa: BLE001 - slip is a by-product here
        pass
    out = {"n_elements": n_elements, "step_size": h, "solver": case.solver.integrator,
           "status": status, "message": message, "start": start,
           "measured_from": t_a, "measured_to": t_b, "wall_measured": w_b - w_a,
           "wall_total": wall_total, "wall_per_simulated_s": cost,
           "cpu_per_simulated_s": cpu_cost,
           "force_calls": meta.get("force_calls"),
           "force_calls_per_step": (meta["force_calls"] / steps) if meta.get("force_calls")
           else None,
           "n_band_nodes": meta.get("n_band_nodes"), "stable_step": meta.get("stable_step"),
           "physical_elements": case.physical_elements,
           "element_thickness": case.belt.element_thickness,
           "element_mass": case.belt.element_mass, "slip_measured_part": slip,
           "wall_curve": [[t, w - w_a] for t, w, _ in after[:: max(1, len(after) // 50)]]}
    out.update(kernel_timing(case))
    step_cost = cost * h
    calls = out["force_calls_per_step"] or 1.0
    out["step_cost_s"] = step_cost
    out["force_function_share"] = calls * out["kernel_call_s"] / step_cost
    out["wrapper_overhead_share"] = calls * out["wrapper_overhead_s"] / step_cost
    return out


# --- the bare-engine baseline and the empty-callback floor ----------------------------------
def build_baseline(case, force_function=None):
    """The model's nodes and bodies (multibody/system.py) at the same layout, with exactly one
    native ObjectConnectorSpringDamper between each pair of neighbouring segments, each pair of
    neighbouring band nodes, and each band node and its nearest segment (at rest at the initial
    state); no user function, no contact law. The band nodes and their springs only where they
    are Exudyn's bodies in the model (solver.band_integration = "solver"; with "substeps" or
    "implicit" the kernel carries them, and their cost is the model's; the flowing band,
    belt.band_model = "flow", has none). With
    ``force_function`` instead: the model's own system (build_system) with that force
    function and no springs (the empty-callback floor;
    Exudyn hands a force function q and q_t as lists, which the model's pre-step path does not
    pay, so the model can cost less than this floor).
    Returns (container, mbs, counts)."""
    import exudyn as exu
    import numpy as np
    from exudyn.itemInterface import (MarkerBodyPosition, MarkerNodePosition,
                                      ObjectConnectorSpringDamper)

    from multibody.simulate import band_in_kernel, drive_inertias, prepare
    from pushbelt.bind import belt_inputs

    inputs = belt_inputs(case)
    params, layout, par, drive0 = prepare(inputs)
    inertias = drive_inertias(inputs)
    # the model's own Exudyn bodies: no band nodes where the kernel carries them or where the
    # band has none (belt.band_model = "flow")
    with_band = not (band_in_kernel(inputs.solver) or params.flowing_band)
    if force_function is not None:
        from multibody.system import build_system

        system = build_system(layout, params, inertias, drive0, force_function,
                              with_band=with_band)
        return system.container, system.mbs, {"generic_ode2": 1, "springs": 0}

    exu.config.printToConsole = False
    container = exu.SystemContainer()
    mbs = container.AddSystem()
    from multibody.system import add_bodies

    _, bodies, band_nodes, _ = add_bodies(mbs, layout, params, inertias, drive0, with_band)
    seg_markers = [mbs.AddMarker(MarkerBodyPosition(bodyNumber=b, localPosition=[0.0, 0.0, 0.0]))
                   for b in bodies]
    band_markers = [mbs.AddMarker(MarkerNodePosition(nodeNumber=nd)) for nd in band_nodes]
    seg_xy = layout.segment_pose[:, :2]
    band_xy = layout.band_position
    k_band = params.band_axial_stiffness / layout.band_rest_length
    c_band = params.band_damping_ratio * 2.0 * math.sqrt(k_band * 0.5 * params.band_node_mass)

    def spring(m0, m1, p0, p1, k, c):
        mbs.AddObject(ObjectConnectorSpringDamper(
            markerNumbers=[m0, m1], referenceLength=float(np.linalg.norm(p1 - p0)),
            stiffness=k, damping=c))

    n, nb = len(seg_markers), len(band_markers)
    for k in range(n):  # neighbouring segments (closed loop)
        spring(seg_markers[k], seg_markers[(k + 1) % n], seg_xy[k], seg_xy[(k + 1) % n],
               params.element_stiffness, params.element_damping)
    for j in range(nb):  # neighbouring band nodes (closed chain)
        spring(band_markers[j], band_markers[(j + 1) % nb], band_xy[j], band_xy[(j + 1) % nb],
               k_band, c_band)
    for j, k in enumerate(nearest_segments(layout)[:nb]):  # band node on its nearest segment
        spring(band_markers[j], seg_markers[k], band_xy[j], seg_xy[k],
               params.saddle_stiffness, params.saddle_damping)
    mbs.Assemble()
    return container, mbs, {"springs": n + 2 * nb, "segments": n, "band_nodes": nb}


def _solve(mbs, end_time, step_size, integrator):
    from multibody.system import SOLVERS, solver_settings

    settings = solver_settings(end_time, step_size)
    t0, c0 = time.perf_counter(), time.process_time()
    mbs.SolveDynamic(settings, solverType=SOLVERS[integrator])
    return time.perf_counter() - t0, time.process_time() - c0


def engine_point(kind: str, n_elements: int, start: float, measure: float, extra=()) -> dict:
    """Cost of the bare-engine baseline (kind "baseline") or of the model's own system with a
    force function that returns zeros (kind "floor": Exudyn plus the user-function dispatch)."""
    import numpy as np

    import exudyn as exu

    exu.config.printToConsole = False
    case = benchmark_case(n_elements, start, measure, extra)
    sol = case.solver
    force = None
    if kind == "floor":
        zeros = [None]

        def force(mbs, t, item, q, q_t):
            if zeros[0] is None:
                zeros[0] = np.zeros(len(q))
            return zeros[0]
    container, mbs, counts = build_baseline(case, force)
    h = sol.step_size
    short = 10 * h  # the solver's own start-up cost, subtracted
    w_short, c_short = _solve(mbs, short, h, sol.integrator)
    w_long, c_long = _solve(mbs, measure, h, sol.integrator)
    q = np.asarray(mbs.systemData.GetODE2Coordinates())
    return {"kind": kind, "n_elements": n_elements, "step_size": sol.step_size,
            "solver": sol.integrator, "wall_short": w_short, "wall_long": w_long,
            "wall_per_simulated_s": (w_long - w_short) / (measure - short),
            "cpu_per_simulated_s": (c_long - c_short) / (measure - short),
            "final_state_finite": bool(np.all(np.isfinite(q))), **counts}


# --- other throughput ------------------------------------------------------------------------
def throughput_point(n_ratios: int = 100_000, hydraulics_time: float = 1.0) -> dict:
    """Analytic geometry (ratios per second, median of 7) and the hydraulic circuit (wall
    seconds for the case's scenario over ``hydraulics_time``)."""
    import numpy as np

    from hydraulics import simulate_scenario
    from pushbelt.bind import circuit_params, hydraulic_scenario
    from pushbelt.case import load_case
    from variator.geometry import geometry

    case = load_case()
    v = case.variator
    ratios = np.linspace(v.ratio_min, v.ratio_max, n_ratios)
    geometry(ratios[:10], v.center_distance, v.belt_length)
    samples = []
    for _ in range(7):
        t0 = time.perf_counter()
        geometry(ratios, v.center_distance, v.belt_length)
        samples.append(time.perf_counter() - t0)
    geo = statistics.median(samples)
    h = case.hydraulics
    params = circuit_params(h)
    scenario = hydraulic_scenario(case)
    t0 = time.perf_counter()
    res = simulate_scenario(params, scenario, hydraulics_time, sample_period=h.sample_period,
                            rtol=h.rtol)
    hyd = time.perf_counter() - t0
    return {"geometry_ratios": n_ratios, "geometry_wall_s": geo,
            "geometry_ratios_per_s": n_ratios / geo,
            "hydraulics_simulated_s": hydraulics_time, "hydraulics_wall_s": hyd,
            "hydraulics_wall_per_simulated_s": hyd / hydraulics_time,
            "hydraulics_samples": int(len(res.time))}


def memory_point(n_elements: int, end_time: float, sample_period: float, extra=(),
                 equivalent: bool = True) -> dict:
    """Peak RSS of a run at N segments holding ``end_time / sample_period`` samples, written as
    results.npz + summary.json (pushbelt.simulation.run_case) to a temporary directory.

    equivalent=True keeps the sample count but records every step (a short run with
    sample_period = step_size): the stored arrays, their copies and the written file are the
    same size as in the long run, only the time axis is shorter (nothing else in a run grows
    with its length: no solution file is written)."""
    import tempfile

    from pushbelt.case import load_case
    from pushbelt.simulation import run_case

    base = load_case(overrides=list(extra))
    samples = int(math.floor(end_time / sample_period + 1e-9)) + 1
    if equivalent:
        sp = choose_step(n_elements, "case", extra)["step_size"]
        run_end = (samples - 1) * sp
    else:
        sp, run_end = sample_period, end_time
    start = 0.2 * run_end
    case = benchmark_case(n_elements, start, run_end - start, extra, sample_period=sp)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        status = "complete"
        try:
            run_case(case, out_dir=tmp)
        except Exception as err:  # noqa: BLE001 - a diverged run still wrote its arrays
            status = f"{type(err).__name__}: {str(err).splitlines()[0] if str(err) else ''}"
        wall = time.perf_counter() - t0
        size = os.path.getsize(os.path.join(tmp, "results.npz")) if os.path.exists(
            os.path.join(tmp, "results.npz")) else None
    return {"n_elements": n_elements, "end_time": end_time, "sample_period": sample_period,
            "samples": samples, "method": "equivalent" if equivalent else "full",
            "run_end_time": run_end, "run_sample_period": sp, "wall_s": wall,
            "status": status, "results_npz_mb": size / 2 ** 20 if size else None}


def step_check_point(n_elements: int, step_size: float, extra=()) -> dict:
    """Steady slip of the default case (its own end time, ramp and window) at N segments and
    the given step (the step-halving check)."""
    from pushbelt.case import load_case
    from pushbelt.simulation import run_case

    base = load_case(overrides=list(extra))
    case = load_case(overrides=benchmark_overrides(n_elements, base) + list(extra)
                     + [f"solver.step_size={step_size!r}"])
    t0 = time.perf_counter()
    try:
        summary = run_case(case)
        status = summary.get("status")
        slip = summary.get("slip")
    except Exception as err:  # noqa: BLE001
        status, slip = f"{type(err).__name__}: {err}", None
    return {"n_elements": n_elements, "step_size": step_size, "slip": slip, "status": status,
            "end_time": case.solver.end_time, "wall_s": time.perf_counter() - t0}


KINDS = {
    "model": lambda s: model_point(s["n"], s["start"], s["measure"], s.get("extra", ())),
    "baseline": lambda s: engine_point("baseline", s["n"], s["start"], s["measure"],
                                       s.get("extra", ())),
    "floor": lambda s: engine_point("floor", s["n"], s["start"], s["measure"],
                                    s.get("extra", ())),
    "throughput": lambda s: throughput_point(s.get("ratios", 100_000), s.get("hydraulics", 1.0)),
    "memory": lambda s: memory_point(s["n"], s["end_time"], s["sample_period"],
                                     s.get("extra", ()), s.get("equivalent", True)),
    "step_check": lambda s: step_check_point(s["n"], s["step_size"], s.get("extra", ())),
}


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    kind, spec, result_file = argv[0], json.loads(argv[1]), argv[2]
    # Exudyn's C++ core writes to stdout; keep the parent's pipe for our JSON only
    out = KINDS[kind](spec)
    out["peak_rss_mb"] = peak_rss_mb()
    with open(result_file, "w") as fh:
        json.dump(out, fh)
    return 0


if __name__ == "__main__":
    sys.exit(main())
