"""Cost of the multibody belt vs N, against the bare Exudyn engine, plus hydraulics and geometry.

    python benchmarks/run.py [--quick] [--out FILE] [--markdown FILE] [--n N ...]
    python benchmarks/run.py --render benchmarks/results.json [--markdown docs/benchmarks.md]

For each N (default 72, 120, 240, 400; --quick: 72 with short runs; 72 is the coarsest reduced
belt the model allows) three
measurements, each in its own process, one at a time (benchmarks/measure.py says how each is timed):
- model: the full model (multibody.simulate) at the default operating point: the default case at
  N segments with the load ramp compressed into the start-up part, timed after the start-up;
- baseline: the same Exudyn nodes and bodies, solver and step, with exactly one native
  ObjectConnectorSpringDamper per neighbouring segment pair, band-node pair and band node /
  nearest segment, and no user function or contact law;
- floor: the model's own system (one ObjectGenericODE2 over all nodes) with a force function
  that returns zeros: what Exudyn and the user-function dispatch cost before any force law.
Then the analytic geometry (1e5 ratios) and the hydraulic circuit (1 s of its scenario), and the
peak memory of a 400-segment run holding 0.5 s of 1e-4 s samples (see measure.memory_point).
Results go to benchmarks/results.json (CONTRACT.md); a table goes to stdout, progress to stderr.
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)

FULL_N = (72, 120, 240, 400)
QUICK_N = (72,)
SLOPE_RANGE = (72, 400)
# the speed and memory budget the model is held to (2-core machine, one core per run)
TARGETS = {"ratio_max": 1.5, "ratio_at": (72, 400), "slope_max": 1.15,
           "cost_max": {72: 40.0, 400: 300.0}, "memory_max_mb": 2048.0, "step_slip_change": 0.05}


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def run_measurement(kind: str, spec: dict, timeout: float = 7200.0) -> dict:
    """One measurement in a fresh Python process (its own peak RSS, no shared numba/Exudyn
    state); its stdout (Exudyn's banners) goes to our stderr."""
    with tempfile.TemporaryDirectory() as tmp:
        result_file = os.path.join(tmp, "result.json")
        cmd = [sys.executable, os.path.join(HERE, "measure.py"), kind, json.dumps(spec),
               result_file]
        env = {**os.environ, "PYTHONPATH": ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""),
               "OMP_NUM_THREADS": "1", "NUMBA_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
               "MKL_NUM_THREADS": "1"}
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, cwd=ROOT, env=env, stdout=sys.stderr, stderr=subprocess.PIPE,
                              text=True, timeout=timeout)
        if proc.returncode != 0 or not os.path.exists(result_file):
            tail = proc.stderr.strip().splitlines()[-5:]
            raise RuntimeError(f"{kind} {spec} failed (exit {proc.returncode}): "
                               + " | ".join(tail))
        with open(result_file) as fh:
            out = json.load(fh)
        out["process_wall_s"] = time.perf_counter() - t0
        return out


def loglog_slope(ns, costs) -> float | None:
    """Least-squares slope of log(cost) against log(N); None for fewer than two points."""
    pts = [(math.log(n), math.log(c)) for n, c in zip(ns, costs) if c and c > 0]
    if len(pts) < 2:
        return None
    mx = sum(x for x, _ in pts) / len(pts)
    my = sum(y for _, y in pts) / len(pts)
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    if sxx == 0:
        return None
    return sum((x - mx) * (y - my) for x, y in pts) / sxx


def slope_of(points, key, lo=SLOPE_RANGE[0], hi=SLOPE_RANGE[1]):
    """(slope, [N_min, N_max]) over the points with lo <= N <= hi, else over all points."""
    sel = [p for p in points if lo <= p["n_elements"] <= hi and p.get(key)]
    if len(sel) < 2:
        sel = [p for p in points if p.get(key)]
    if len(sel) < 2:
        return None, None
    ns = [p["n_elements"] for p in sel]
    return loglog_slope(ns, [p[key] for p in sel]), [min(ns), max(ns)]


def check_targets(result: dict) -> dict:
    """Each target of the budget: the measured value and whether it is met (None: not
    measured)."""
    by_n = {p["n_elements"]: p for p in result["points"]}
    out = {}
    for n in TARGETS["ratio_at"]:
        r = by_n.get(n, {}).get("ratio_to_baseline")
        out[f"ratio_to_baseline_{n}"] = {"value": r, "max": TARGETS["ratio_max"],
                                         "met": None if r is None else r <= TARGETS["ratio_max"]}
    for n, limit in TARGETS["cost_max"].items():
        c = by_n.get(n, {}).get("wall_per_simulated_s")
        out[f"wall_per_simulated_s_{n}"] = {"value": c, "max": limit,
                                            "met": None if c is None else c <= limit}
    s, rng = result.get("slope"), result.get("slope_range")
    full = rng == list(SLOPE_RANGE)
    out["slope_72_400"] = {"value": s if full else None, "max": TARGETS["slope_max"],
                           "met": (s <= TARGETS["slope_max"]) if (full and s is not None) else None}
    mem = result.get("memory") or {}
    m = mem.get("peak_rss_mb") if mem.get("n_elements") == 400 else None
    out["peak_rss_mb_400_0.5s"] = {"value": m, "max": TARGETS["memory_max_mb"],
                                   "met": None if m is None else m <= TARGETS["memory_max_mb"]}
    changes = [p["step_check"]["slip_change"] for p in result["points"]
               if p.get("step_check") and p["step_check"].get("slip_change") is not None]
    worst = max(changes, key=abs) if changes else None
    out["step_halving_slip_change"] = {
        "value": worst, "max": TARGETS["step_slip_change"],
        "met": None if worst is None else abs(worst) < TARGETS["step_slip_change"]}
    return out


def plan_point(n_requested: int, args, extra) -> dict:
    """The segment count the model accepts (the smallest >= the requested one) and its step."""
    from benchmarks.measure import admissible_n, choose_step

    n, refusal = admissible_n(n_requested, extra)
    if refusal:
        log(f"N = {n_requested} refused by the model ({refusal}); measuring N = {n} instead")
    steps = dict(args.step or [])
    if n in steps:
        step = {"step_size": steps[n], "rule": "given (--step)"}
    else:
        step = choose_step(n, args.step_rule, extra)
    return {"n": n, "n_requested": n_requested, "refusal": refusal, "step": step,
            "extra": list(extra) + [f"solver.step_size={step['step_size']!r}"]}


def _attempt(kind: str, spec: dict, errors: dict) -> dict:
    """run_measurement, recording a failure in ``errors`` (the benchmark goes on)."""
    try:
        return run_measurement(kind, spec)
    except (RuntimeError, subprocess.TimeoutExpired) as err:
        errors[kind] = str(err)
        log(f"  {kind} failed: {err}")
        return {}


def _best(runs: list) -> dict:
    """The repetition with the least wall cost (the least disturbed), with every repetition's
    wall and CPU cost attached; {} when none succeeded."""
    if not runs:
        return {}
    best = dict(min(runs, key=lambda r: r["wall_per_simulated_s"]))
    best["wall_samples"] = [r["wall_per_simulated_s"] for r in runs]
    best["cpu_samples"] = [r["cpu_per_simulated_s"] for r in runs]
    best["cpu_per_simulated_s"] = min(best["cpu_samples"])
    return best


def _ratio(a, b):
    return a / b if (a is not None and b) else None


def measure_point(plan: dict, args) -> dict:
    """Model, baseline and floor at one N (and the step check when asked); a failed
    measurement leaves its numbers None and its error under "errors"."""
    n, extra = plan["n"], plan["extra"]
    spec = {"n": n, "start": args.start, "measure": args.measure, "extra": extra}
    errors = {}
    runs = {"model": [], "baseline": [], "floor": []}
    for rep in range(args.repeat):  # interleaved, so a busy spell hits all three alike
        for kind in runs:
            log(f"N = {n}, step {plan['step']['step_size']:g} s, run {rep + 1}/{args.repeat}: "
                f"{kind} ...")
            out = _attempt(kind, spec, errors)
            if out:
                runs[kind].append(out)
                log(f"  {kind}: {out['wall_per_simulated_s']:.1f} s/s wall, "
                    f"{out['cpu_per_simulated_s']:.1f} s/s CPU")
    model, base, floor = (_best(runs[k]) for k in ("model", "baseline", "floor"))
    cost = model.get("wall_per_simulated_s")
    b = base.get("wall_per_simulated_s")
    fl = floor.get("wall_per_simulated_s")
    point = {
        "n_elements": n, "n_requested": plan["n_requested"],
        "step_size": plan["step"]["step_size"], "solver": model.get("solver") or base.get("solver"),
        "wall_per_simulated_s": cost, "baseline_wall_per_simulated_s": b,
        "ratio_to_baseline": _ratio(cost, b), "peak_rss_mb": model.get("peak_rss_mb"),
        "cpu_per_simulated_s": model.get("cpu_per_simulated_s"),
        "baseline_cpu_per_simulated_s": base.get("cpu_per_simulated_s"),
        "ratio_to_baseline_cpu": _ratio(model.get("cpu_per_simulated_s"),
                                        base.get("cpu_per_simulated_s")),
        "repeats": args.repeat,
        "baseline_peak_rss_mb": base.get("peak_rss_mb"), "floor_wall_per_simulated_s": fl,
        "ratio_to_floor": _ratio(cost, fl), "floor_share": _ratio(fl, cost),
        "status": model.get("status", "failed"), "step_rule": plan["step"],
        "load_average": list(os.getloadavg()),
    }
    for key in ("force_function_share", "wrapper_overhead_share", "kernel_call_s",
                "kernel_call_best_s", "wrapper_overhead_s", "step_cost_s", "force_calls_per_step",
                "n_band_nodes", "stable_step", "element_thickness", "element_mass",
                "slip_measured_part"):
        point[key] = model.get(key)
    if model:
        point["measured_interval"] = [model["measured_from"], model["measured_to"]]
    point.update({"model": model, "baseline": base, "floor": floor})
    if plan["refusal"]:
        point["refusal"] = plan["refusal"]
    if errors:
        point["errors"] = errors
    if base.get("final_state_finite") is False:
        point["baseline_warning"] = "the baseline's final state is not finite"
    if args.step_check:
        h = plan["step"]["step_size"]
        log(f"N = {n}: step check at h = {h:g} and h / 2 (full default case) ...")
        a = _attempt("step_check", {"n": n, "step_size": h, "extra": extra}, errors)
        c = _attempt("step_check", {"n": n, "step_size": h / 2, "extra": extra}, errors)
        sa, sc = a.get("slip"), c.get("slip")
        point["step_check"] = {"slip_h": sa, "slip_half": sc,
                               "slip_change": (sc - sa) / sa if (sa and sc is not None) else None,
                               "runs": [a, c]}
    return point


def machine_and_provenance() -> tuple[dict, dict]:
    from benchmarks.measure import machine_info
    from pushbelt.store import provenance

    return machine_info(), provenance()


def run(args) -> dict:
    extra = list(args.set or [])
    ns = args.n or (QUICK_N if args.quick else FULL_N)
    machine, prov = machine_and_provenance()
    result = {"machine": machine, "date_utc": datetime.datetime.now(datetime.timezone.utc)
              .isoformat(timespec="seconds"), "git_revision": prov.get("git_revision"),
              "git_dirty": prov.get("git_dirty"), "quick": bool(args.quick),
              "overrides": extra, "start_time": args.start, "measured_time": args.measure,
              "timing": "model: wall between progress stamps after the start-up, over the "
                        "simulated time between them; baseline and floor: a SolveDynamic run of "
                        "the measured time less a 10-step run, over the time between them; "
                        "each the least of the interleaved repeats",
              "points": []}
    t_all = time.perf_counter()
    plans = [plan_point(n, args, extra) for n in ns]
    for plan in plans:
        result["points"].append(measure_point(plan, args))
    result["slope"], result["slope_range"] = slope_of(result["points"], "wall_per_simulated_s")
    result["baseline_slope"], _ = slope_of(result["points"], "baseline_wall_per_simulated_s")
    result["floor_slope"], _ = slope_of(result["points"], "floor_wall_per_simulated_s")
    log("throughput: geometry and hydraulics ...")
    result["throughput"] = run_measurement("throughput", {"ratios": 100_000, "hydraulics": 1.0})
    if not args.no_memory:
        log(f"memory: {args.memory_n} segments, 0.5 s at 1e-4 s samples "
            f"({'full run' if args.memory_full else 'equivalent sample count'}) ...")
        mem_plan = plan_point(args.memory_n, args, extra)
        result["memory"] = run_measurement("memory", {
            "n": mem_plan["n"], "end_time": 0.5, "sample_period": 1e-4,
            "extra": mem_plan["extra"],
            "equivalent": not args.memory_full})
    result["targets"] = check_targets(result)
    result["machine"]["load_average_after"] = list(os.getloadavg())
    result["benchmark_wall_s"] = time.perf_counter() - t_all
    return result


# --- reporting -------------------------------------------------------------------------------
def _f(x, fmt="{:.3g}"):
    return "-" if x is None else fmt.format(x)


def _pct(x) -> str:
    return "-" if x is None else f"{100 * x:.0f}"


def _n_label(p) -> str:
    req = p.get("n_requested", p["n_elements"])
    return str(p["n_elements"]) + ("" if req == p["n_elements"] else f" (for {req})")


def table(result: dict) -> str:
    """Plain-text table of the points and the summary lines."""
    rows = [("N", "step [s]", "model [s/s]", "baseline [s/s]", "ratio", "ratio CPU",
             "floor [s/s]", "kernel %", "wrapper %", "peak RSS [MB]")]
    for p in result["points"]:
        rows.append((_n_label(p), f"{p['step_size']:.3g}",
                     _f(p["wall_per_simulated_s"], "{:.1f}"),
                     _f(p["baseline_wall_per_simulated_s"], "{:.1f}"),
                     _f(p["ratio_to_baseline"], "{:.2f}"),
                     _f(p.get("ratio_to_baseline_cpu"), "{:.2f}"),
                     _f(p.get("floor_wall_per_simulated_s"), "{:.1f}"),
                     _pct(p.get("force_function_share")),
                     _pct(p.get("wrapper_overhead_share")),
                     _f(p["peak_rss_mb"], "{:.0f}")))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    lines += ["", *summary_lines(result)]
    return "\n".join(lines)


def summary_lines(result: dict) -> list[str]:
    solver = result["points"][0]["solver"] if result["points"] else "-"
    rng = result.get("slope_range")
    out = [f"solver {solver}; slope of cost vs N (log-log, N {rng[0]}-{rng[1]}): "
           f"{_f(result.get('slope'), '{:.2f}')} (baseline {_f(result.get('baseline_slope'), '{:.2f}')})"
           if rng else f"solver {solver}; slope: -"]
    th = result.get("throughput") or {}
    if th:
        out.append(f"analytic geometry: {th['geometry_ratios_per_s']:.3g} ratios/s "
                   f"({th['geometry_ratios']:.0e} ratios in {th['geometry_wall_s'] * 1e3:.1f} ms); "
                   f"hydraulics: {th['hydraulics_wall_s']:.2f} s wall for "
                   f"{th['hydraulics_simulated_s']:g} s of the scenario")
    mem = result.get("memory")
    if mem:
        out.append(f"peak memory, {mem['n_elements']} segments, {mem['end_time']:g} s at "
                   f"{mem['sample_period']:g} s samples ({mem['samples']} samples, "
                   f"{mem['method']} run, results.npz written): {mem['peak_rss_mb']:.0f} MB")
    m = result.get("machine") or {}
    # the benchmark's own process adds about 1 to the load average measured after it
    loads = m.get("load_average", [])[:1] + [x - 1.0 for x in m.get("load_average_after", [])[:1]]
    if loads and max(loads) > 0.5:
        out.append(f"the machine was busy (1-min load average of other work up to about "
                   f"{max(loads):.2f} on "
                   f"{m.get('cores')} cores): other work shares the cores and the times are "
                   "noisy; rerun on a quiet machine")
    for p in result["points"]:
        if p.get("refusal"):
            out.append(f"refused by the model, measured at the smallest accepted N = "
                       f"{p['n_elements']} instead: {p['refusal']}")
        for kind, err in (p.get("errors") or {}).items():
            out.append(f"N = {p['n_elements']}: {kind} failed: {err.split(' | ')[-1][:300]}")
    return out


def markdown(result: dict) -> str:
    """docs/benchmarks.md: the latest table with the machine it came from."""
    m = result["machine"]
    v = m.get("versions", {})
    quick = " (`--quick`: short runs, 2 sizes)" if result.get("quick") else ""
    lines = [
        "# Benchmarks", "",
        "Generated by `python benchmarks/run.py --markdown docs/benchmarks.md`" + quick + "; the "
        "full numbers are in `benchmarks/results.json`.", "",
        f"Machine: {m['cpu']}, {m['cores']} cores, {_f(m.get('memory_gib'), '{:g}')} GiB; "
        f"Python {m['python']}, exudyn {v.get('exudyn')}, numba {v.get('numba')}, numpy "
        f"{v.get('numpy')}; load average {', '.join(f'{x:.2f}' for x in m['load_average'])} "
        f"before, {', '.join(f'{x:.2f}' for x in m.get('load_average_after', []))} after; "
        f"{result['date_utc']}, git {(result.get('git_revision') or '-')[:10]}"
        f"{' (dirty)' if result.get('git_dirty') else ''}.", "",
        "Cost = wall seconds per simulated second, one core per run, measured over "
        f"{result['measured_time']:g} s after a {result['start_time']:g} s start-up (the default "
        "case at N segments, its load torque ramped in during the start-up), the least of "
        f"{result['points'][0].get('repeats', 1) if result['points'] else 1} interleaved "
        "repetition(s); the CPU-time ratio is less disturbed by other load on the machine. "
        "Baseline = "
        "the same Exudyn nodes, bodies, solver and step with one native "
        "`ObjectConnectorSpringDamper` per neighbouring segment pair, band-node pair and band "
        "node / nearest segment, no user function (band nodes only where the model has them "
        "in Exudyn: with solver.band_integration = \"substeps\" or \"implicit\" the kernel "
        "carries them and their cost is the model's). Floor = the model's own system with a "
        "force function returning zeros (Exudyn plus the user-function dispatch, which hands "
        "the function q and q_t as Python lists; the model, its forces set once per step from "
        "a pre-step function that works on Exudyn's arrays in place, does not pay that and can "
        "cost less than the floor). Kernel % = share of "
        "the step in the compiled force kernel (median call on the initial state); wrapper % = "
        "the Python force function around it.", "",
        "| N | step [s] | model [s/s] | baseline [s/s] | model / baseline | (CPU time) | "
        "floor [s/s] | kernel % | wrapper % | peak RSS [MB] |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for p in result["points"]:
        lines.append(
            f"| {_n_label(p)} | {p['step_size']:.3g} | "
            f"{_f(p['wall_per_simulated_s'], '{:.1f}')} | "
            f"{_f(p['baseline_wall_per_simulated_s'], '{:.1f}')} | "
            f"{_f(p['ratio_to_baseline'], '{:.2f}')} | "
            f"{_f(p.get('ratio_to_baseline_cpu'), '{:.2f}')} | "
            f"{_f(p.get('floor_wall_per_simulated_s'), '{:.1f}')} | "
            f"{_pct(p.get('force_function_share'))} | {_pct(p.get('wrapper_overhead_share'))} | "
            f"{_f(p['peak_rss_mb'], '{:.0f}')} |")
    lines += ["", *[f"- {s}" for s in summary_lines(result)]]
    lines += ["", "Targets (speed and memory budget):", ""]
    for key, t in (result.get("targets") or {}).items():
        met = {True: "met", False: "NOT met", None: "not measured"}[t["met"]]
        lines.append(f"- {key}: {_f(t['value'], '{:.3g}')} (limit {t['max']:g}): {met}")
    lines += [
        "", "Running it: `python benchmarks/run.py` (N = 72, 120, 240, 400; one measurement "
        "per process, one at a time; run it on a quiet machine), `--quick` (72, short "
        "runs), `--n N` (repeatable), `--repeat K`, `--step N=STEP` (the step for one N; "
        "otherwise the case's step capped at 0.8 x the explicit stability limit), `--set "
        "KEY=VALUE` (any case key, every run), `--step-check` (the full default case at h and "
        "h / 2 per N: steady slip change), `--memory-full` (a real 0.5 s run at 400 segments "
        "instead of a short run holding as many samples), `--render FILE --markdown OUT` "
        "(this page from a results file)."]
    return "\n".join(lines) + "\n"


def _n_step(text: str) -> tuple[int, float]:
    n, _, h = text.partition("=")
    try:
        return int(n), float(h)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected N=STEP, e.g. 400=1.5e-7") from None


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="72 segments, short runs (under 3 minutes)")
    parser.add_argument("--out", default=os.path.join(HERE, "results.json"),
                        help="results JSON (default benchmarks/results.json)")
    parser.add_argument("--markdown", metavar="FILE", help="also write the table as Markdown")
    parser.add_argument("--render", metavar="RESULTS", help="only render an existing results "
                        "JSON (table on stdout, --markdown FILE); nothing is run")
    parser.add_argument("--n", type=int, action="append", help="segment counts (repeatable)")
    parser.add_argument("--start", type=float, help="start-up time [s] (default 0.005)")
    parser.add_argument("--measure", type=float,
                        help="measured time [s] (default 0.03, --quick 0.02)")
    parser.add_argument("--step-rule", choices=("stable", "case"), default="stable",
                        help="stable (default): the case's step, capped at 0.8 x the model's "
                        "explicit stability limit (multibody.simulate.stable_step); case: as is")
    parser.add_argument("--step", type=_n_step, action="append", metavar="N=STEP",
                        help="the step for one segment count (repeatable), overrides the rule")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE",
                        help="case override for every run, e.g. solver.step_size=2e-6")
    parser.add_argument("--repeat", type=int, help="interleaved repetitions of model, baseline "
                        "and floor per N, the least wall cost kept (default 1, --quick 2)")
    parser.add_argument("--step-check", action="store_true", help="also run the full default "
                        "case at h and h / 2 per N and compare the steady slip (long)")
    parser.add_argument("--memory-n", type=int, default=400)
    parser.add_argument("--memory-full", action="store_true", help="measure the memory with a "
                        "real 0.5 s run (long) instead of the equivalent sample count")
    parser.add_argument("--no-memory", action="store_true")
    args = parser.parse_args(argv)
    if args.render:
        with open(args.render) as fh:
            result = json.load(fh)
    else:
        args.start = 0.005 if args.start is None else args.start
        args.measure = (0.02 if args.quick else 0.03) if args.measure is None else args.measure
        args.repeat = (2 if args.quick else 1) if args.repeat is None else max(1, args.repeat)
        result = run(args)
        from pushbelt.store import atomic_write_json

        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
        atomic_write_json(args.out, result)
        log(f"wrote {args.out}")
    print(table(result))
    if args.markdown:
        from pushbelt.store import atomic_write_text

        atomic_write_text(args.markdown, markdown(result))
        log(f"wrote {args.markdown}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
