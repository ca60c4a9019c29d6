"""Traction curves: load sweeps at given speeds and ratios, then traction coefficient vs slip.

The load axis is --load-fractions (default 0.1:1.3:13) times the analytic slip-limit torque
2 mu F_s R_s / cos(alpha) on the secondary shaft at each ratio (ERRATA eq. 22), crossed with
every --speed-rpm and --ratio (defaults: the case's). The points run as a sweep into DIR
(sweep.csv, points/<id>/; a rerun skips what is done) and DIR/traction_curve.png is drawn.
With the multibody model each point runs the case's belt, or where that is outside the reduced
belt's validated range (above 0.5 x the slip limit) the physical count.
"""
from __future__ import annotations

from pushbelt.commands.sweep import add_model_options, execute, print_report

DEFAULT_FRACTIONS = "0.1:1.3:13"


def add_arguments(parser):
    parser.add_argument("--speed-rpm", type=float, action="append", metavar="X",
                        help="primary speed [rpm] (repeatable; default: the case's)")
    parser.add_argument("--ratio", type=float, action="append", metavar="X",
                        help="geometric ratio (repeatable; default: the case's)")
    parser.add_argument("--load-fractions", default=DEFAULT_FRACTIONS, metavar="VALUES",
                        help="loads as fractions of the slip-limit torque: start:stop:count or "
                             f"a,b,c (default {DEFAULT_FRACTIONS})")
    add_model_options(parser)


def load_points(base, speeds, ratios, fractions) -> list[dict]:
    """Override dicts: for each ratio and speed, the loads fractions x T_max(ratio)."""
    from pushbelt.bind import slip_limit_torque
    from pushbelt.schema import CaseError

    points = []
    for ratio in ratios:
        t_max = slip_limit_torque(base.with_overrides({"operating.ratio": ratio}))
        for speed in speeds:
            for f in fractions:
                if isinstance(f, bool) or not isinstance(f, (int, float)) or not f >= 0.0:
                    raise CaseError("--load-fractions", f, "must be numbers >= 0")
                points.append({"operating.ratio": ratio, "operating.input_speed_rpm": speed,
                               "operating.load_torque": float(f"{f * t_max:.12g}")})
    return points


def with_segment_counts(base, overrides) -> list[dict]:
    """Each multibody point with the belt it runs: the case's, or the smallest that stays in the
    reduced belt's validated range at that load (above 0.5 x the slip limit the physical
    count; pushbelt.simulation.segment_count_for)."""
    from pushbelt.simulation import segment_count_for

    return [{**o, "belt.n_elements": segment_count_for(base.with_overrides(o))}
            for o in overrides]


def run(args) -> int:
    from pathlib import Path

    from postproc.traction_curves import curves_from_table, plot_traction_curves
    from pushbelt.case import load_case
    from pushbelt.sweep_grid import parse_axis_values
    from pushbelt.sweep_table import read_table

    base = load_case(args.case, args.overrides)
    speeds = args.speed_rpm or [base.operating.input_speed_rpm]
    ratios = args.ratio or [base.operating.ratio]
    fractions = parse_axis_values("--load-fractions", args.load_fractions)
    model = args.model or "multibody"
    overrides = load_points(base, speeds, ratios, fractions)
    if model == "multibody":
        overrides = with_segment_counts(base, overrides)
    report, points = execute(args, base, overrides, model)
    ids = {p.id for p in points}
    rows = [r for r in read_table(args.out) if r["point_id"] in ids]
    figures = []
    if rows:
        path = Path(args.out) / "traction_curve.png"
        title = (f"Traction curves ({model}), F_s = {base.operating.clamp_secondary:g} N, "
                 f"mu = {base.variator.friction:g}")
        plot_traction_curves(curves_from_table(rows), path, mu=base.variator.friction,
                             title=title)
        figures.append(str(path))
    print_report(args, report, {"figures": figures})
    return report.exit_status
