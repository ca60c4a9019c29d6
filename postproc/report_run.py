"""The headings of the report of one multibody run, one function each.

Each heading takes the :class:`RunContext` (the run, its :class:`postproc.analysis.RunAnalysis`,
the analytic reference and the measured data, built once by :func:`run_context`) and returns
its markdown lines and :class:`postproc.report_parts.Figure` entries in order. The order of
the report is ``postproc.report.RUN_HEADINGS``.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import numpy as np

from postproc import plots as PL
from postproc.comparison import compare, markdown_table
from postproc.report_parts import LOSSES_ANALYTIC, LOSSES_MULTIBODY, PAPER_EFFICIENCY, Figure
from postproc.report_parts import fmt as _f


@dataclass
class RunContext:
    """What the run headings read: the run, its analysis, the analytic reference
    (:class:`postproc.comparison.AnalyticReference` or None) and the measured data (or None)."""

    run: object
    an: object
    reference: object = None
    measured: object = None

    @property
    def values(self) -> dict:
        return self.an.values

    @property
    def ref_values(self) -> dict:
        return self.reference.values if self.reference is not None else {}

    @property
    def forces(self):
        return self.reference.forces if self.reference is not None else None

    @property
    def friction(self) -> float:
        return float(self.run.meta["friction"])


def run_context(run, reference=None, measured=None) -> RunContext:
    from postproc.analysis import analyse_run

    an = analyse_run(run)
    an.values["half_wedge_angle"] = float(run.meta["half_wedge_angle"])
    return RunContext(run, an, reference, measured)


def title(ctx: RunContext) -> list:
    """The run, its operating point and step, and first of all the summary's warnings: a run
    that is not a clean result (multibody.result.run_warnings) says so before any number."""
    run, an = ctx.run, ctx.an
    o = run.case.get("operating", {})
    h, limit = run.meta.get("step_size"), run.meta.get("stable_step")
    step = (f" Step {h:.3g} s ({'chosen by the model, ' if run.meta.get('step_rule') == 'auto' else ''}"
            f"stable-step estimate {limit:.3g} s)." if h is not None and limit is not None else "")
    warned = (run.summary or {}).get("warnings") or []
    lines = [f"# Report: {run.path}", ""]
    if warned:
        lines += ["**Not a clean result.** The run's summary warns:",
                  *[f"- **{w}**" for w in warned], ""]
    return lines + [
        f"Multibody run, status **{run.status}**, {run.n_segments} segments, "
        f"{run.time[-1]:.4g} s simulated; steady window {an.window[0]:.4g}-"
        f"{an.window[1]:.4g} s.{step}",
        f"Operating point: ratio {o.get('ratio')}, {o.get('input_speed_rpm')} rpm, load "
        f"{o.get('load_torque')} N m, F_s = {o.get('clamp_secondary')} N, "
        f"mu = {ctx.friction:g}.", ""]


def notes(ctx: RunContext) -> list:
    found = ctx.an.notes + (ctx.reference.notes if ctx.reference is not None else [])
    m = ctx.measured
    if m is not None:
        found.append(f"measured data: {m.path} ({m.kind}"
                     + (f"; ignored columns {', '.join(m.ignored)}" if m.ignored else "") + ")")
    return ["## Notes", *[f"- {n}" for n in found], ""] if found else []


def slip(ctx: RunContext) -> list:
    an, v = ctx.an, ctx.values
    lim = an.slip_limit
    return ["## Slip", "",
            f"- steady slip s = {_f(v['slip'], '.4g', 100, ' %')} (RMS about the mean "
            f"{_f(an.slip_steady.fluctuation, '.3g', 100, ' %')}, drift over the window "
            f"{_f(an.slip_steady.drift, '+.3g', 100, ' %')})",
            f"- regime: **{an.regime.name}-slip** ({an.regime.reason})",
            f"- share of each wrap in gross sliding (|v| >= {an.sliding['primary'].threshold:.3g}"
            f" m/s, friction >= 0.9 mu N): primary {_f(v['gross_share_primary'], '.0f', 100, ' %')}"
            f", secondary {_f(v['gross_share_secondary'], '.0f', 100, ' %')}",
            "- slip-limit torque from the load ramp: "
            + (f"{lim.torque:.4g} N m" if lim.torque is not None else
               f"not reached (largest torque carried {_f(lim.lower)} N m)")
            + f" [{lim.method}]; analytic 2 mu F_s R_s / cos(alpha) = "
            f"{_f(ctx.ref_values.get('slip_limit_torque'))} N m", "",
            Figure("slip_time.png", "Global slip over time",
                   partial(PL.plot_slip_time, an, measured=ctx.measured)),
            Figure("wrap_sliding.png", "Element sliding along the wraps",
                   partial(PL.plot_wrap_sliding, an))]


def gaps(ctx: RunContext) -> list:
    an = ctx.an
    g, gl = an.gaps, an.gap_load
    regions = ", ".join(f"{k.replace('_', ' ')} {1e3 * t:.3g} mm ({_f(g.share(k), '.0f', 100, ' %')})"
                        for k, t in g.region_total.items())
    return ["## Gaps", "",
            f"- total gap (time-mean sum of the clearances) {_f(g.total, '.4g', 1e3, ' mm')}; "
            f"by region: {regions}",
            f"- total gap vs transmitted torque over the ramp: from {_f(gl.total[0], '.3g', 1e3)}"
            f" mm at a load of {_f(gl.torque[0], '.3g')} N m to {_f(gl.total[-1], '.3g', 1e3)} mm"
            f" at {_f(gl.torque[-1], '.3g')} N m", "",
            Figure("gap_distribution.png", "Gap distribution around the belt",
                   partial(PL.plot_gap_distribution, an)),
            Figure("gap_load.png", "Total gap vs load",
                   partial(PL.plot_gap_load, gl.torque, gl.total,
                           xlabel="load (brake) torque on the secondary [N m]"))]


def motion(ctx: RunContext) -> list:
    """A strip of frames of the belt running over the steady window (postproc.animate); the
    whole animation is ``pushbelt animate DIR``."""
    from postproc.animate import frame_strip

    return ["## The belt in motion", "",
            "Four frames over the steady window, elements coloured by their face compression "
            "(`pushbelt animate DIR` writes the whole run as a GIF).", "",
            Figure("frame_strip.png", "The belt over the steady window (face compression)",
                   partial(frame_strip, ctx.run, n_frames=4, colour="compression"))]


def profiles(ctx: RunContext) -> list:
    lines = ["## Tension and compression profiles", ""]
    if ctx.forces is None:
        lines.append("- analytic profile missing (see the notes)")
    return lines + [
        Figure("wrap_profiles.png", "Tension and compression over the wraps",
               partial(PL.plot_wrap_profiles, ctx.an, analytic=ctx.forces)),
        Figure("path_profiles.png", "Tension and compression along the belt path",
               partial(PL.plot_path_profiles, ctx.an, analytic=ctx.forces)),
        *spiral_running(ctx)]


def spiral_running(ctx: RunContext) -> list:
    """Running radius along the wraps (postproc.spiral) and the summary's excursions."""
    from postproc.spiral import plot_spiral_running

    s = ctx.run.summary or {}
    return ["", "Spiral running: radius excursion over the wrap (max - min of the running "
            f"radius, window mean) {_f(s.get('radius_excursion_primary'), '.3g', 1e6)} um on the "
            f"primary, {_f(s.get('radius_excursion_secondary'), '.3g', 1e6)} um on the "
            f"secondary; measured sheave Delta {_f(s.get('sheave_delta_primary'), '.3g', 1e3)} / "
            f"{_f(s.get('sheave_delta_secondary'), '.3g', 1e3)} mrad.", "",
            Figure("spiral_running.png", "Running radius along the wraps",
                   lambda path: plot_spiral_running(path, ctx.run))]


def flank_band(ctx: RunContext) -> list:
    from postproc.profiles import spin_offset_from_ratio

    v = ctx.values
    r_p, r_s = (float(r) for r in ctx.run.meta["r_running"])
    x_spin = spin_offset_from_ratio(r_p, r_s, v["speed_ratio"], v["half_wedge_angle"])
    return ["## Flank band and spin point", "",
            f"- spin point from the model (x where v_elem = omega (R + x cos alpha), mean over "
            f"in-wrap segments): primary {_f(v['spin_point_primary'], '+.4g', 1e3, ' mm')}, "
            f"secondary {_f(v['spin_point_secondary'], '+.4g', 1e3, ' mm')}",
            "- analytic (eq. 11) common spin offset from the model's speed ratio: "
            + (f"x_spin = {1e3 * x_spin:+.4g} mm" if x_spin is not None else
               "undefined: at i_geo near 1 equal radii cannot carry slip in eq. 11"),
            sliding_dither_line(ctx), "",
            Figure("flank_sliding.png", "Sliding across the flank band",
                   partial(PL.plot_flank_sliding, ctx.an,
                           radii={"primary": r_p, "secondary": r_s}, x_spin_analytic=x_spin))]


def sliding_dither_line(ctx: RunContext) -> str:
    """The summary's sliding dither beside the friction velocity (docs/reduction.md: where the
    dither is several times v_eps, the mean creep that carries a traction grows with it)."""
    s = ctx.run.summary or {}
    v_eps = ctx.run.case_value("contact.friction_velocity")
    return ("- sliding dither of the in-wrap segments (RMS about the mean at the same place in "
            f"the wrap): primary {_f(s.get('sliding_dither_primary'), '.3g', 1e3, ' mm/s')}, "
            f"secondary {_f(s.get('sliding_dither_secondary'), '.3g', 1e3, ' mm/s')}; friction "
            f"velocity {_f(v_eps, '.3g', 1e3, ' mm/s')}")


def thrust_ratio(ctx: RunContext) -> list:
    an, v, run = ctx.an, ctx.values, ctx.run
    m = run.time >= (run.case_value("operating.load_ramp_start") or 0.0)
    no_load = ctx.ref_values.get("thrust_ratio_no_load")
    return ["## Thrust ratio", "",
            f"- steady F_p / F_s = {_f(v['thrust_ratio'])} at traction coefficient "
            f"{_f(v['traction_secondary'])}; analytic no-load beta_p / beta_s = {_f(no_load)}", "",
            Figure("thrust_ratio.png", "Thrust ratio vs traction coefficient",
                   partial(PL.plot_thrust_ratio,
                           series=(an.smooth["traction"][m], an.smooth["thrust"][m]),
                           points=[("steady window mean", [v["traction_secondary"]],
                                    [v["thrust_ratio"]])],
                           no_load=no_load, measured=ctx.measured, friction=ctx.friction)),
            *_ratio_figure(ctx)]


def _ratio_figure(ctx: RunContext) -> list:
    """The ratio over time and the summary's ratio keys (issue 14, postproc.shifting)."""
    from postproc.shifting import plot_ratio_time

    run, summary = ctx.run, getattr(ctx.run, "summary", None) or {}
    if "ratio_geo" not in run.scalars:
        return []
    w = (float(run.meta.get("window_start", ctx.an.window[0])),
         float(run.meta.get("window_end", ctx.an.window[1])))
    fit = (summary.get("ratio_start"), summary.get("ratio_end"))
    fit = fit if all(isinstance(v, (int, float)) for v in fit) else None
    control = run.meta.get("primary_control", "ratio")
    return [f"- primary control '{control}': ratio {_f(summary.get('ratio_start'), '.6g')} -> "
            f"{_f(summary.get('ratio_end'), '.6g')} over the window, d i / d t = "
            f"{_f(summary.get('ratio_rate'), '.4g')} 1/s; equilibrium thrust ratio "
            f"{_f(summary.get('thrust_ratio_equilibrium'))}", "",
            Figure("ratio_time.png", "Geometric ratio over time",
                   partial(plot_ratio_time, run.time, run.scalars["ratio_geo"], window=w,
                           fit=fit, release_time=run.meta.get("release_time"))),
            *_pressure_figure(ctx)]


def _pressure_figure(ctx: RunContext) -> list:
    """A coupled run's ratio with the circuit's pressures and spool (hydraulics.enabled)."""
    from postproc.shifting import plot_shift_with_pressures

    run = ctx.run
    if not {"time", "p_primary", "p_secondary"} <= set(run.hydraulics):
        return []
    return [Figure("ratio_pressures.png", "Ratio, cylinder pressures and spool over time",
                   partial(plot_shift_with_pressures, run.time, run.scalars["ratio_geo"],
                           run.hydraulics, release_time=run.meta.get("release_time")))]


def efficiency(ctx: RunContext) -> list:
    an, v = ctx.an, ctx.values
    lines = ["## Efficiency, losses and fluctuation", "",
             f"- efficiency (eq. 23) {_f(v['efficiency'], '.2f', 100, ' %')}, power loss "
             f"(eq. 24) {_f(v['power_loss'], '.4g', 1e-3, ' kW')}; {PAPER_EFFICIENCY}",
             f"- {LOSSES_MULTIBODY}", f"- {LOSSES_ANALYTIC}"]
    summary = getattr(ctx.run, "summary", None) or {}
    if summary.get("efficiency_transmission") is not None:  # losses outside the variator
        lines.append(
            f"- transmission efficiency (shafts: variator, bearings, pump if driven from the "
            f"input; case [losses]) {100 * summary['efficiency_transmission']:.2f} %: bearings "
            f"{summary.get('loss_bearings_primary') or 0:.1f} W primary, "
            f"{summary.get('loss_bearings_secondary') or 0:.1f} W secondary, pump drive "
            f"{summary.get('loss_pump') or 0:.1f} W")
    for name, (fl, r, unit) in an.fluctuation.items():
        lines.append(f"- {name}: RMS about the mean (eq. 34) {fl:.4g} {unit}, plain RMS "
                     f"{r:.4g} {unit}")
    if not any(k.startswith("pressure") for k in an.fluctuation):
        lines.append("- pressures: not in these results (a run without the hydraulics coupled)")
    return lines + ["", Figure("clamping_time.png", "Clamping forces over time",
                               partial(PL.plot_clamping_time, ctx.run, an,
                                       measured=ctx.measured))]


def comparison(ctx: RunContext) -> list:
    rows = compare(ctx.values, ctx.ref_values)
    lines = ["## Multibody vs analytic", "", markdown_table(rows), ""]
    missing = [r.name for r in rows if not (np.isfinite(r.multibody) and np.isfinite(r.analytic))]
    if missing:
        lines.append("Missing on one side: " + "; ".join(missing) + ".\n")
    return lines
