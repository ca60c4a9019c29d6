"""The headings of the report of a sweep folder, one function each.

Each heading takes the :class:`SweepContext` (the table, the base case, the analytic reference
per row and the measured data, with the keys derived from the table once by
:func:`sweep_context`) and returns its markdown lines and
:class:`postproc.report_parts.Figure` entries in order. The order of the report is
``postproc.report.SWEEP_HEADINGS``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial

import numpy as np

from postproc import plots as PL
from postproc import traction as TR
from postproc.loading import column
from postproc.report_parts import LOSSES_ANALYTIC, LOSSES_MULTIBODY, PAPER_EFFICIENCY, Figure
from postproc.report_parts import fmt as _f
from postproc.report_parts import num as _num
from postproc.report_parts import row_number
from postproc.slip import slip_limit_from_sweep
from postproc.traction_curves import figure_sets, format_group_value, plot_traction_curves

# sweep.csv columns the report reads; each one absent or empty is listed in the notes
WANTED_COLUMNS = ("slip", "traction_secondary", "efficiency", "torque_primary",
                  "torque_secondary", "thrust_ratio", "gap_total", "clamp_secondary")
# paper Fig. 11 (several speeds at one ratio) and Fig. 12 (several ratios at one speed):
# figure_sets key, file, what varies, the fixed value, the paper's values, tolerance, figure
TRACTION_FIGURES = (
    ("speeds", "traction_speeds.png", "speeds", "i = {:g}", (800, 1600, 3000), 1e-3, 11),
    ("ratios", "traction_ratios.png", "ratios", "{:g} rpm", (0.8, 1.0, 2.6), 1e-6, 12))
# efficiency figures (paper Figs. 21, 24): x key (None: the load key), x label, file, caption,
# the measured column on the x axis, figure number
EFFICIENCY_FIGURES = (
    (None, "load torque on the secondary [N m]", "efficiency_load.png", "Efficiency vs load",
     "load_torque_nm", "21"),
    ("operating.clamp_secondary", "secondary clamping force F_s [kN]", "efficiency_clamp.png",
     "Efficiency vs clamping force", "clamp_secondary_n", "24"))
PAPER_LINES = [("paper: simulated maximum 94 % (i = 2.6, 1600 rpm)", 94.0)]
PAPER_BAND = [("paper: measured 90 +- 2 %", 88.0, 92.0)]
# fluctuation column of sweep.csv -> the measured column of the same quantity
MEASURED_RMS = {"clamp_secondary_fluctuation": "clamp_secondary_rms_n",
                "clamp_primary_fluctuation": "clamp_primary_rms_n",
                "p_secondary_fluctuation_bar": "p_secondary_rms_bar",
                "p_primary_fluctuation_bar": "p_primary_rms_bar"}
MAX_LISTED_POINTS = 60


def label(group) -> str:
    """A curve label from its group ((key, value), ...)."""
    return ", ".join(format_group_value(k, v) for k, v in group) or "sweep"


@dataclass
class SweepContext:
    """What the sweep headings read; the derived keys are computed once by sweep_context."""

    sweep: object
    base: dict
    reference: object       # row -> postproc.comparison.AnalyticReference or None; or None
    measured: object
    rows: list
    cols: set
    complete: list          # rows with status "complete"
    models: list
    mu: float               # friction coefficient of the base case (NaN when it lacks one)
    load_key: str
    swept: list             # the swept columns (dotted case keys)
    group_keys: list        # every swept key but the load

    @property
    def mu_line(self):
        """mu for a figure's reference line, None when unknown."""
        return self.mu if math.isfinite(self.mu) else None

    def efficiency_pct(self, row) -> float:
        return 100.0 * TR.efficiency_of_row(row, self.base)

    def power_loss_kw(self, row) -> float:
        return 1e-3 * TR.power_loss_of_row(row, self.base)

    def curves(self, rows, x_key, y_of, group_keys) -> list:
        """postproc.traction.curves of y_of(row) against the number in column x_key."""
        return TR.curves(rows, partial(row_number, key=x_key), y_of, group_keys, label)


def sweep_context(sweep, reference=None, measured=None, base=None) -> SweepContext:
    base = base or sweep.case
    rows = sweep.rows
    cols = set(sweep.columns)
    load_key = "operating.load_torque" if "operating.load_torque" in cols else "load_torque"
    swept = [c for c in sweep.columns if "." in c]
    return SweepContext(
        sweep=sweep, base=base, reference=reference, measured=measured, rows=rows, cols=cols,
        complete=[r for r in rows if r.get("status") == "complete"],
        models=sorted({str(r.get("model")) for r in rows}),
        mu=_num(base.get("variator", {}).get("friction")), load_key=load_key, swept=swept,
        group_keys=[k for k in swept if k != load_key])


def title(ctx: SweepContext) -> list:
    status: dict = {}
    for r in ctx.rows:
        status[r.get("status")] = status.get(r.get("status"), 0) + 1
    return [f"# Report: sweep {ctx.sweep.path}", "",
            f"{len(ctx.rows)} points (" + ", ".join(f"{n} {s}" for s, n in status.items())
            + f"), model {', '.join(ctx.models) or 'unknown'}; swept columns: "
            + ", ".join(ctx.swept), ""]


def notes(ctx: SweepContext) -> list:
    found = list(ctx.sweep.notes)
    for k in WANTED_COLUMNS:
        if k not in ctx.cols:
            found.append(f"column {k} missing from sweep.csv")
        elif not np.isfinite(column(ctx.rows, k)).any():
            found.append(f"column {k} has no values")
    if ctx.measured is not None:
        found.append(f"measured data: {ctx.measured.path} ({ctx.measured.kind})")
    warned = [r for r in ctx.rows if r.get("warnings")]  # the runs' own warnings (a new table)
    if warned:
        found.append(f"**{len(warned)} of {len(ctx.rows)} points are not clean results** (their "
                     f"summary warns): " + "; ".join(f"{r.get('point_id')}: {r['warnings']}"
                                                    for r in warned[:5])
                     + (" ..." if len(warned) > 5 else ""))
    return ["## Notes", *[f"- {n}" for n in found], ""] if found else []


def traction_curves(ctx: SweepContext) -> list:
    """Traction coefficient vs slip (paper Figs. 11-12), or one figure per group when the
    sweep does not vary both speed and ratio."""
    lines = ["## Traction curves", ""]
    m = ctx.measured
    m_tr = []
    if m is not None and m.has("slip", "traction_coefficient"):
        m_tr = [(m.label, m.get("slip"), m.get("traction_coefficient"))]
    sets = figure_sets(ctx.rows)
    for key, name, what, fixed, paper, tol, fig in TRACTION_FIGURES:
        if key not in sets:
            continue
        value, curves = sets[key]
        lines.append(Figure(name, f"Traction vs slip at several {what}", partial(
            plot_traction_curves, curves, mu=ctx.mu_line, measured=m_tr,
            title=f"Traction coefficient vs slip, {fixed.format(value)} (paper Fig. {fig})")))
        have = sorted({c.group[0][1] for c in curves})
        lack = [w for w in paper if not any(abs(w - h) < tol for h in have)]
        if lack:
            unit = " [rpm]" if key == "speeds" else ""
            lines.append(f"- paper {what}{unit} not in the sweep: {', '.join(map(str, lack))}")
    if not sets:
        from postproc.traction_curves import curves_from_table

        cv = curves_from_table(ctx.rows, group_keys=ctx.group_keys or ("operating.ratio",))
        lines.append(Figure("traction_curve.png", "Traction vs slip", partial(
            plot_traction_curves, cv, mu=ctx.mu_line, measured=m_tr)))
        lines.append("- the sweep does not vary both speed and ratio: one curve per value of "
                     + (", ".join(ctx.group_keys) or "the sweep"))
    lines.append(f"\n- dashed line: analytic limit, the friction coefficient mu = {_f(ctx.mu)} "
                 f"(eq. 22 at gross slip)\n")
    return lines


def _analytic_slip_limit(ctx: SweepContext, row) -> float:
    """The analytic slip-limit torque of a row: the reference's, else the table's column."""
    ana = math.nan
    if ctx.reference is not None:
        ref = ctx.reference(row)
        ana = ref.values.get("slip_limit_torque", math.nan) if ref is not None else math.nan
    if not math.isfinite(ana):
        ana = _num(row.get("torque_limit_secondary"))
    return ana


def slip_limit(ctx: SweepContext) -> list:
    """Per group of the swept keys but the load: the slip-limit torque found in the load sweep
    against 2 mu F R / cos(alpha) (eq. 22), and slip vs transmitted torque."""
    lines = ["## Slip-limit torque", "",
             f"| group | slip-limit torque of the sweep ({', '.join(ctx.models)}) [N m] | bracket "
             "[N m] | analytic 2 mu F R / cos(alpha) [N m] | difference |",
             "| --- | ---: | --- | ---: | ---: |"]
    groups: dict = {}
    for r in ctx.rows:
        groups.setdefault(tuple((k, r.get(k)) for k in ctx.group_keys), []).append(r)
    slip_curves = []
    for gk in sorted(groups, key=lambda g: tuple(v if v is not None else 0 for _, v in g)):
        members = sorted(groups[gk], key=partial(row_number, key=ctx.load_key))
        load = column(members, ctx.load_key)
        tq = column(members, "torque_secondary")
        tq = np.where(np.isfinite(tq), tq, load)
        ok = [r.get("status") == "complete" and r.get("slip") is not None for r in members]
        lim = slip_limit_from_sweep(tq, column(members, "slip"),
                                    column(members, "traction_secondary"), ctx.mu_line, ok)
        ana = _analytic_slip_limit(ctx, members[0])
        mb = lim.torque
        diff = f"{100 * (mb - ana) / ana:+.1f} %" if mb is not None and math.isfinite(ana) else "-"
        lines.append(f"| {label(gk)} | {_f(mb) if mb is not None else 'not reached'} | "
                     f"{_f(lim.lower)} - {_f(lim.upper)} | {_f(ana)} | {diff} |")
        s = column(members, "slip")
        keep = np.isfinite(s) & np.isfinite(tq)
        if keep.any():
            slip_curves.append(TR.Curve(label(gk), tq[keep], s[keep], gk))
    lines.append("")
    if slip_curves:
        lines.append(Figure("slip_torque.png", "Slip vs transmitted torque", partial(
            PL.plot_xy_curves, slip_curves, xlabel="transmitted torque on the secondary [N m]",
            ylabel="slip [%]", title="Slip vs torque (load sweep)", yscale=100.0)))
    return lines


def _measured_efficiency(ctx: SweepContext) -> list:
    """(measured x column, x, efficiency [%], error) of the measured data, per x column."""
    m = ctx.measured
    out = []
    if m is not None and m.has("efficiency"):
        err = m.get("efficiency_err_pct")
        for key in ("load_torque_nm", "clamp_secondary_n"):
            if m.has(key):
                out.append((key, m.get(key), 100 * m.get("efficiency"), err))
    return out


def _best_efficiency_rows(ctx: SweepContext, xk, others) -> list:
    """Fig. 24: per clamping force (and the other swept keys), the complete row with the largest
    efficiency over the loads, with that efficiency [%] under "_eta"."""
    best: dict = {}
    for r in ctx.complete:
        key = (tuple((k, r.get(k)) for k in others), _num(r.get(xk)))
        eta = ctx.efficiency_pct(r)
        if math.isfinite(eta) and (key not in best or eta > best[key][1]):
            best[key] = (r, eta)
    return [dict(r, _eta=e) for r, e in best.values()]


def _transmission_curves(ctx: SweepContext, xk, others) -> list:
    """Transmission efficiency [%] (variator and the bearings of [losses], postproc.losses) vs
    the load, or its largest value over the loads vs the clamping force; [] without [losses]."""
    from postproc.losses import transmission_efficiency_of_row

    def eta_t(row):
        return 100.0 * transmission_efficiency_of_row(row, ctx.base)

    if xk == ctx.load_key:
        out = ctx.curves(ctx.complete, xk, eta_t, others)
    else:
        best: dict = {}
        for r in ctx.complete:
            key = (tuple((k, r.get(k)) for k in others), _num(r.get(xk)))
            e = eta_t(r)
            if math.isfinite(e) and (key not in best or e > best[key][1]):
                best[key] = (r, e)
        out = ctx.curves([dict(r, _eta_t=e) for r, e in best.values()], xk,
                         partial(row_number, key="_eta_t"), others)
    import dataclasses

    return [dataclasses.replace(c, label=f"{c.label} (transmission)" if c.label
                                else "transmission") for c in out]


def _efficiency_figure(ctx: SweepContext, spec, m_eta) -> list:
    """One efficiency figure (Fig. 21 vs load, Fig. 24 vs clamping force), or why it is not
    drawn."""
    x_key, xlabel, fname, caption, mkey, fig_no = spec
    x_key = x_key or ctx.load_key
    if x_key not in ctx.cols and not (x_key == "operating.clamp_secondary"
                                      and "clamp_secondary" in ctx.cols):
        return [f"- {caption}: the sweep does not vary {x_key}\n"]
    xk = x_key if x_key in ctx.cols else "clamp_secondary"
    others = [k for k in ctx.swept if k != xk and k != ctx.load_key]
    if xk == ctx.load_key:
        cvs = ctx.curves(ctx.complete, xk, ctx.efficiency_pct, others)
    else:  # Fig. 24: the largest efficiency over the loads at each clamping force
        cvs = ctx.curves(_best_efficiency_rows(ctx, xk, others), xk,
                         partial(row_number, key="_eta"), others)
        caption = "Largest efficiency over the loads vs clamping force"
    xs = 1e-3 if "clamp" in xk else 1.0
    cvs = cvs + _transmission_curves(ctx, xk, others)  # the losses outside the variator too
    if len({float(x) for c in cvs for x in c.x}) < 2:
        return [f"- {caption}: fewer than two values of {xk} with an efficiency\n"]
    meas = [(ctx.measured.label, xs * x, y, e) for key, x, y, e in m_eta if key == mkey]
    return [Figure(fname, caption, partial(
        PL.plot_xy_curves, cvs, xlabel=xlabel, ylabel="efficiency eta = w_s T_s / (w_p T_p) [%]",
        title=f"{caption} (paper Fig. {fig_no})", measured=meas, xscale=xs, hlines=PAPER_LINES,
        bands=PAPER_BAND))]


def _power_loss_figure(ctx: SweepContext) -> list:
    """Power loss vs load (eq. 24) per group."""
    if ctx.load_key not in ctx.cols:
        return []
    loss = ctx.curves(ctx.complete, ctx.load_key, ctx.power_loss_kw,
                      [k for k in ctx.group_keys if k != ctx.load_key])
    if not loss:
        return []
    m = ctx.measured
    meas = []
    if m is not None and m.has("load_torque_nm", "power_loss_kw"):
        meas = [(m.label, m.get("load_torque_nm"), m.get("power_loss_kw"), None)]
    return [Figure("power_loss_load.png", "Power loss vs load", partial(
        PL.plot_xy_curves, loss, xlabel="load torque on the secondary [N m]",
        ylabel="power loss P_in - P_out (eq. 24) [kW]", title="Power loss vs load",
        measured=meas))]


def efficiency(ctx: SweepContext) -> list:
    """Efficiency vs load and vs clamping force (paper Figs. 21, 24), power loss vs load."""
    lines = ["## Efficiency and power loss", "", f"- {PAPER_EFFICIENCY}",
             f"- {LOSSES_MULTIBODY}", f"- {LOSSES_ANALYTIC}", ""]
    m_eta = _measured_efficiency(ctx)
    for spec in EFFICIENCY_FIGURES:
        lines += _efficiency_figure(ctx, spec, m_eta)
    return lines + _power_loss_figure(ctx) + [""]


def fluctuation(ctx: SweepContext) -> list:
    """RMS about the mean of the clamping forces and pressures vs load and speed (paper Figs.
    22-23), from the sweep's fluctuation columns."""
    lines = ["## Fluctuation of clamping force and pressure (RMS about the mean, eq. 34)", ""]
    fl_cols = [k for k in TR.FLUCTUATION_COLUMNS
               if k in ctx.cols and np.isfinite(column(ctx.rows, k)).any()]
    if not fl_cols:
        lines.append("- no fluctuation columns (" + ", ".join(TR.FLUCTUATION_COLUMNS)
                     + ") in sweep.csv: the sweep ran without the hydraulics coupled; Figs. "
                       "22-23 are not drawn")
    m = ctx.measured
    for fk in fl_cols:
        name, unit = TR.FLUCTUATION_COLUMNS[fk]
        for x_key, xlabel, tag in ((ctx.load_key, "load torque [N m]", "load"),
                                   ("operating.input_speed_rpm", "input speed [rpm]", "speed")):
            if x_key not in ctx.cols:
                continue
            cvs = ctx.curves(ctx.complete, x_key, partial(row_number, key=fk),
                             [g for g in ctx.swept if g != x_key])
            mx = "load_torque_nm" if tag == "load" else "input_speed_rpm"
            meas = []
            if m is not None and m.has(mx, MEASURED_RMS[fk]):
                meas = [(m.label, m.get(mx), m.get(MEASURED_RMS[fk]), None)]
            if cvs:
                lines.append(Figure(f"rms_{name.lower()}_{tag}.png", f"RMS of {name} vs {tag}",
                                    partial(PL.plot_xy_curves, cvs, xlabel=xlabel,
                                            ylabel=f"RMS about the mean of {name} [{unit}]",
                                            title=f"Fluctuation of {name} vs {tag} "
                                                  "(paper Figs. 22-23)", measured=meas)))
    return lines + [""]


def thrust_and_gaps(ctx: SweepContext) -> list:
    """Thrust ratio vs traction coefficient and total gap vs torque, per group."""
    lines = ["## Thrust ratio and gaps", ""]
    groups = [k for k in ctx.group_keys if k != ctx.load_key]
    tr_cv = ctx.curves(ctx.complete, "traction_secondary", partial(row_number, key="thrust_ratio"),
                       groups)
    if tr_cv:
        lines.append(Figure("thrust_ratio.png", "Thrust ratio vs traction coefficient", partial(
            PL.plot_thrust_ratio, points=[(c.label, c.x, c.y) for c in tr_cv],
            measured=ctx.measured, friction=ctx.mu_line)))
    else:
        lines.append("- thrust ratio: no values in the table (the analytic sweep model leaves it "
                     "null)")
    lines += _shift_figures(ctx)
    gp = ctx.curves(ctx.complete, "torque_secondary", partial(row_number, key="gap_total"), groups)
    if gp:
        lines.append(Figure("gap_load.png", "Total gap vs load", partial(
            PL.plot_xy_curves, gp, xlabel="transmitted torque on the secondary [N m]",
            ylabel="total gap [mm]", title="Total gap vs load (sweep)", yscale=1e3)))
    else:
        lines.append("- total gap: no values in the table")
    return lines + [""]


def _shift_figures(ctx: SweepContext) -> list:
    """Issue 14 (postproc.shifting): the shift-rate map against the CMM law for a sweep over
    the primary force step (and the speed), the equilibrium thrust ratio vs traction at
    i = 0.8, 1, 2 beside the analytic one for a sweep over the load; each only when the sweep
    has its axes."""
    from postproc import shifting as SH

    out = []
    if SH.has_shift_axes(ctx.cols):
        out.append(Figure("shift_rate_map.png", "Shift rate vs clamping-force imbalance",
                          partial(SH.plot_shift_map, ctx.complete, ctx.base)))
    if SH.has_equilibrium_axes(ctx.cols) and SH.equilibrium_points(ctx.complete):
        out.append(Figure("thrust_ratio_equilibrium.png",
                          "Equilibrium thrust ratio vs traction coefficient",
                          partial(SH.plot_equilibrium_thrust, ctx.complete,
                                  reference=ctx.reference, friction=ctx.mu_line)))
    return out


def point_comparison(ctx: SweepContext) -> list:
    """Multibody against analytic for each complete point (at most MAX_LISTED_POINTS)."""
    if ctx.reference is None or not ctx.complete:
        return []
    lines = ["## Multibody vs analytic, point by point", "",
             "| point | load [N m] | slip mb / an [%] | traction mb / an | efficiency mb / an "
             "[%] | speed ratio mb / an |", "| --- | ---: | ---: | ---: | ---: | ---: |"]
    for r in ctx.complete[:MAX_LISTED_POINTS]:
        ref = ctx.reference(r)
        a = ref.values if ref is not None else {}
        lines.append(
            f"| {r.get('point_id')} | {_f(_num(r.get(ctx.load_key)))} | "
            f"{_f(_num(r.get('slip')), '.3g', 100)} / {_f(a.get('slip'), '.3g', 100)} | "
            f"{_f(_num(r.get('traction_secondary')))} / {_f(a.get('traction_secondary'))} | "
            f"{_f(TR.efficiency_of_row(r, ctx.base), '.4g', 100)} / "
            f"{_f(a.get('efficiency'), '.4g', 100)} | "
            f"{_f(_num(r.get('speed_ratio')))} / {_f(a.get('speed_ratio'))} |")
    if len(ctx.complete) > MAX_LISTED_POINTS:
        lines.append(f"\n({len(ctx.complete) - MAX_LISTED_POINTS} more points not listed)")
    return lines + [""]
