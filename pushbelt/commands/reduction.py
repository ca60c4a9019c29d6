"""Run one case at several segment counts N and compare each with the largest N.

Default N: the smallest the model can run at the case's ratio (8 segments on the smaller wrap,
a segment for at most 2.17 elements), about twice that, and the physical count
L / element_thickness. This is the tool that measures reduced belts, so its runs go outside the
validated range too (belt.reduced_belt_limits = "warn" on every point; their summaries say so).
Each N runs at its own step, SAFETY x the model's stable-step estimate
(multibody.simulate.stable_step; with the band nodes in the kernel, "implicit" or "substeps",
at most the step "auto" takes, which with "implicit" is the same at every N),
rounded down to two digits, unless --step-size is given. The points run on the sweep machinery (local processes or
--scheduler; DIR/sweep.csv and DIR/points/<id>/; a rerun skips the points already done), then
DIR/reduction.csv (CONTRACT.md columns and each quantity's relative difference to the largest
N), DIR/reduction.md and DIR/reduction.png are written. `pushbelt report DIR` recognises the
folder.
"""
from __future__ import annotations

import math
import sys

from pushbelt.commands.sweep import add_model_options, execute, print_report

# Fraction of the stable-step estimate: 0.85 gives 9.9e-7 s at 60 segments and 4.5e-7 s at the
# physical 156 of the default case, the steps the README's and issue 12's measurements used
# (halving 1e-6 s at 60 segments moved slip by 0.1 %).
SAFETY = 0.85
# the points run reduced belts outside their validated range too: that is what is measured
MEASURING = {"belt.reduced_belt_limits": "warn"}


def add_arguments(parser):
    parser.add_argument("--n", type=int, action="append", metavar="N",
                        help="segment count (repeatable; default: the smallest allowed, about "
                             "twice that, and the physical count)")
    parser.add_argument("--step-size", type=float, metavar="H",
                        help="one step for every N [s] instead of each N's own stable step")
    add_model_options(parser)


def allowed_range(case) -> tuple[int, int]:
    """(smallest N the model runs at the case's ratio and load, the physical count)."""
    from pushbelt.simulation import smallest_segment_count

    return smallest_segment_count(case), case.physical_elements


def default_counts(case) -> list[int]:
    lo, hi = allowed_range(case)
    return sorted({lo, min(2 * lo, hi), hi})


def check_counts(case, counts) -> list[int]:
    from pushbelt.schema import CaseError

    lo, hi = allowed_range(case)
    for n in counts:
        if isinstance(n, bool) or not isinstance(n, int) or not lo <= n <= hi:
            raise CaseError("--n", n, f"must be in [{lo}, {hi}] at operating.ratio = "
                            f"{case.operating.ratio:g}: at least {lo} keep 8 segments on the "
                            f"smaller wrap, at most the physical count L / element_thickness")
    return sorted(set(counts))


def run_steps_of(case) -> tuple[float, float]:
    """(the step "auto" would choose, the model's stable-step estimate) for this case (no
    integration)."""
    import warnings

    from multibody.simulate import run_step
    from pushbelt.bind import belt_inputs

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return run_step(belt_inputs(case.with_overrides({"solver.step_size": "auto"})))


def stable_step_of(case) -> float:
    """The model's stable-step estimate for this case (no integration)."""
    return run_steps_of(case)[1]


def step_for(case, safety: float = SAFETY) -> float:
    """safety x the stable estimate, rounded down to two significant digits; with the band nodes
    in the kernel (solver.band_integration = "implicit" or "substeps") never above the step
    "auto" takes: beyond it the implicit friction's step error grows
    (multibody.simulate.IMPLICIT_CHAIN_SAFETY) and the band's substeps bias the belt more
    (multibody.kernel.band_substeps)."""
    auto, stable = run_steps_of(case)
    h = safety * stable
    if case.solver.band_integration != "solver":
        h = min(h, auto)
    scale = 10.0 ** (math.floor(math.log10(h)) - 1)
    return math.floor(h / scale) * scale


def plan(base, counts, step_size=None) -> list[dict]:
    points = []
    for n in counts:
        case = base.with_overrides({"belt.n_elements": n})
        h = step_size if step_size is not None else step_for(case)
        points.append({"belt.n_elements": n, "solver.step_size": float(f"{h:.6g}")})
    return points


def wrap_end_tensions(out, row) -> dict:
    """Tight and slack strand tension of a finished point, from its results.npz."""
    from pathlib import Path

    from postproc.reduction import strand_tensions

    path = Path(out) / "points" / str(row["point_id"]) / "results.npz"
    if row.get("status") != "complete" or not path.is_file():
        return {}
    try:
        tight, slack = strand_tensions(path)
    except (OSError, KeyError, ValueError) as err:
        print(f"pushbelt reduction: no strand tensions for {row['point_id']}: {err}",
              file=sys.stderr)
        return {}
    return {"band_tension_tight": tight, "band_tension_slack": slack}


def run(args) -> int:
    from postproc.reduction import write_outputs
    from pushbelt.case import load_case
    from pushbelt.sweep_table import read_table

    base = load_case(args.case, args.overrides).with_overrides(MEASURING)
    counts = check_counts(base, args.n or default_counts(base))
    model = args.model or "multibody"
    overrides = plan(base, counts, args.step_size)
    for o in overrides:
        print(f"pushbelt reduction: N = {o['belt.n_elements']}, step {o['solver.step_size']:g} s",
              file=sys.stderr)
    report, points = execute(args, base, overrides, model)
    by_id = {p.id: p for p in points}
    rows = []
    for r in read_table(args.out):
        p = by_id.get(r["point_id"])
        if p is not None:
            rows.append({**r, **wrap_end_tensions(args.out, r),
                         "n_elements": p.overrides["belt.n_elements"],
                         "step_size": p.overrides["solver.step_size"]})
    o = base.operating
    title = (f"Reduction study: i = {o.ratio:g}, {o.input_speed_rpm:g} rpm, "
             f"F_s = {o.clamp_secondary:g} N, {o.load_torque:g} N m")
    rule = f"{SAFETY} x the stable estimate"
    if base.solver.band_integration != "solver":
        rule += ", at most the step \"auto\" takes"
    notes = [f"step: {'--step-size' if args.step_size else rule}",
             f"window {base.solver.end_time - base.solver.steady_window:g}-"
             f"{base.solver.end_time:g} s"]
    out = write_outputs(rows, args.out, title=title, notes=notes) if rows else {}
    extra = {"reduction_table": out.get("table"), "figures": out.get("figures", []),
             "smallest_within": out.get("smallest_within"),
             "rows": [{k: r[k] for k in ("n_elements", "step_size", "status", "slip",
                                         "efficiency", "slip_rel_diff")}
                      for r in out.get("rows", [])]}
    print_report(args, report, extra)
    return report.exit_status
