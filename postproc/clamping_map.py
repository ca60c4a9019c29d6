"""Tables, note and figures of a clamping map (pushbelt clamping-map): clamping_map.csv,
clamping_runs.csv, clamping_map.md, clamping_pressure.png, clamping_efficiency_gain.png.

Rows are plain dicts (the command's --json points plus their working); matplotlib is imported
inside the plotting functions only.
"""
from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from postproc.files import atomic_write, atomic_write_bytes

MAP_COLUMNS = ("ratio", "torque", "speed_rpm", "clamp_secondary_required",
               "clamp_primary_required", "p_secondary_required_bar", "p_primary_required_bar",
               "supplied", "efficiency_at_required", "efficiency_at_circuit",
               "efficiency_transmission_at_required", "efficiency_transmission_at_circuit")
RUN_COLUMNS = ("point_id", "kind", "ratio", "torque", "speed_rpm", "clamp", "status", "slip",
               "feasible", "efficiency", "efficiency_transmission", "clamp_primary",
               "torque_secondary", "n_elements_run", "step_size_run", "wall_time",
               "power_balance_error", "error")


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "" if not math.isfinite(value) else f"{value:.10g}"
    return str(value)


def write_csv(rows, path, first=MAP_COLUMNS) -> Path:
    """rows as CSV (the given columns first, then every other key in first-seen order)."""
    columns = list(first)
    for r in rows:
        columns += [k for k in r if k not in columns]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([_cell(r.get(c)) for c in columns])
    return atomic_write_bytes(path, buf.getvalue().encode("utf-8"))


def _f(x, fmt):
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, fmt)


def _pct(x):
    return "-" if x is None else f"{100.0 * x:.2f}"


def markdown(rows, meta: dict, figures) -> str:
    """The note: what was computed, with which limits, and the table."""
    model = meta["model"]
    lines = [f"# Clamping map ({model})", ""]
    if model == "analytic":
        lines += [f"Secondary clamping = S x the slip-limit clamping T cos(alpha) / (2 mu R) of "
                  f"the limiting pulley (eq. 22, variator.traction), S = {meta['safety']:g}, "
                  f"mu = {meta['friction']:g}; the primary's from the thrust ratio of the "
                  "analytic tension model (variator.tension; its no-load value beta_p / beta_s "
                  "where that model has no steady state). Efficiencies: the tension model's "
                  "variator efficiency (band sliding) and the transmission efficiency with the "
                  "bearing and pump losses of [losses]."]
    else:
        lines += [f"Secondary clamping = the smallest at which the element model's steady slip "
                  f"(window mean) stays below {100 * meta['slip_margin']:g} %, bisected in "
                  f"log(F) to {100 * meta['rel_tol']:g} % from a bracket grown by x"
                  f"{meta['factor']:g} around the analytic S = 1 value; a run counts as carrying "
                  "the torque when, besides, the belt's mean torque on the secondary is at least "
                  "95 % of the load (short of it the secondary decelerates: gross slip, whatever "
                  "slip a short run has reached). The primary's clamping is the "
                  "run's mean (the ratio controller holds the ratio); the note column also "
                  "gives eq. 22 with that run's own thrust ratio (the pulley whose traction "
                  "coefficient is nearer mu limits), which separates the element model's "
                  "friction capacity from its thrust ratio. Runs of "
                  f"{meta['end_time']:g} s (load ramp and window scaled to it), every run in "
                  "clamping_runs.csv and runs/sweep.csv. Efficiencies: the run's variator "
                  "efficiency at the required clamping and at the circuit's."]
    lines += ["", "Cylinder pressures: eq. 27-28 solved for p (PulleyCylinder.pressure_for_force: "
              "centrifugal term of the rotating oil, secondary spring at its preload), at least "
              "0. Supply limit: the circuit's steady line pressure "
              f"{meta['line_pressure_bar']:.2f} bar, at which the relief valve (cracking "
              f"{meta['relief_bar']:g} bar, +{meta['override_bar']:g} bar at rated flow) and the "
              f"pump's leakage take the pump's whole {meta['pump_lpm']:g} l/min; a point is "
              "supplied when both cylinder pressures are at most that. (The pump flow bounds "
              "how fast a cylinder fills, not a steady clamping, which costs only the spool's "
              f"leakage, {meta['holding_leak_lpm']:.3g} l/min at line pressure.) The circuit's "
              f"own clamping is the secondary at line pressure ({meta['clamp_circuit_kN']}).",
              ""]
    head = ("| i | T [N m] | n [rpm] | F_s req [kN] | F_p req [kN] | p_s [bar] | p_p [bar] | "
            "supplied | eta_v req [%] | eta_v circuit [%] | eta_T req [%] | eta_T circuit [%] "
            "| note |")
    lines += [head, "|" + " --- |" * 13]
    for r in rows:
        note = r.get("search") or ""
        if r.get("supply_limit"):
            note = (note + "; " if note else "") + r["supply_limit"]
        if model == "analytic":
            local = r.get("clamp_secondary_local_capacity")
            bound = ("" if local is None or not r.get("clamp_secondary_required") else
                     f"; local-capacity bound {local / 1e3:.3f} kN "
                     f"({local / r['clamp_secondary_required']:.2f} x)")
            note = f"{r['limiting_pulley']} limits{bound}" + (f"; {note}" if note else "")
        elif r.get("clamp_required_over_analytic") is not None:
            own = ""
            if r.get("clamp_required_over_run_thrust") is not None:
                own = (f"{r['clamp_required_over_run_thrust']:.2f} x eq. 22 with the run's "
                       f"thrust ratio {r['thrust_ratio_at_required']:.3f} "
                       f"({r['limiting_pulley'] or '-'} nearer mu); ")
            note = (f"{r['clamp_required_over_analytic']:.2f} x analytic S = 1 "
                    f"({r['clamp_limit_secondary'] / 1e3:.2f} kN); {own}slip "
                    f"{_pct(r.get('slip_at_required'))} %; " + note)
        lines.append(
            f"| {r['ratio']:g} | {r['torque']:g} | {r['speed_rpm']:g} | "
            f"{_f(None if r['clamp_secondary_required'] is None else r['clamp_secondary_required'] / 1e3, '.3f')} | "
            f"{_f(None if r['clamp_primary_required'] is None else r['clamp_primary_required'] / 1e3, '.3f')} | "
            f"{_f(r['p_secondary_required_bar'], '.2f')} | {_f(r['p_primary_required_bar'], '.2f')} | "
            f"{'-' if r['supplied'] is None else ('yes' if r['supplied'] else 'NO')} | "
            f"{_pct(r['efficiency_at_required'])} | {_pct(r['efficiency_at_circuit'])} | "
            f"{_pct(r.get('efficiency_transmission_at_required'))} | "
            f"{_pct(r.get('efficiency_transmission_at_circuit'))} | {note} |")
    lines.append("")
    for title, name in figures:
        lines += [f"![{title}]({Path(name).name})", ""]
    return "\n".join(lines)


def write_markdown(rows, meta, figures, path) -> Path:
    text = markdown(rows, meta, figures)

    def write(tmp):
        Path(tmp).write_text(text)

    return atomic_write(path, write)


def _series(rows, key):
    """{(ratio, speed): ([torque], [value])} sorted by torque, None values skipped."""
    out = {}
    for r in sorted(rows, key=lambda r: (r["ratio"], r["speed_rpm"], r["torque"])):
        v = r.get(key)
        if v is None:
            continue
        xs, ys = out.setdefault((r["ratio"], r["speed_rpm"]), ([], []))
        xs.append(r["torque"])
        ys.append(v)
    return out


def _panels(rows):
    """A figure with one panel per primary speed; (fig, {speed: axes}, colour of a ratio)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    speeds = sorted({r["speed_rpm"] for r in rows})
    ratios = sorted({r["ratio"] for r in rows})
    fig, axes = plt.subplots(1, len(speeds), figsize=(3.6 * len(speeds) + 1.0, 4.2),
                             sharey=True, squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    colour = {r: colours[k % len(colours)] for k, r in enumerate(ratios)}
    return fig, dict(zip(speeds, axes[0])), colour


def _save(fig, path):
    import matplotlib.pyplot as plt

    def write(tmp):
        fig.savefig(tmp, dpi=110, format="png")

    try:
        return atomic_write(path, write)
    finally:
        plt.close(fig)


def plot_pressure(rows, path, line_pressure_bar: float, title: str) -> Path:
    """Required secondary (solid) and primary (dashed) cylinder pressure vs torque, one panel
    per speed, one colour per ratio, the circuit's line pressure drawn; unsupplied points
    ringed."""
    fig, axes, colour = _panels(rows)
    sec, pri = _series(rows, "p_secondary_required_bar"), _series(rows, "p_primary_required_bar")
    for speed, ax in axes.items():
        for (ratio, n), (xs, ys) in sec.items():
            if n != speed:
                continue
            ax.plot(xs, ys, "-o", color=colour[ratio], ms=3, label=f"i = {ratio:g}: p_s")
            if (ratio, n) in pri:
                ax.plot(*pri[(ratio, n)], "--", color=colour[ratio], lw=1,
                        label=f"i = {ratio:g}: p_p")
        bad = [r for r in rows if r["speed_rpm"] == speed and r.get("supplied") is False
               and r.get("p_secondary_required_bar") is not None]
        if bad:
            ax.plot([r["torque"] for r in bad],
                    [max(r["p_secondary_required_bar"], r["p_primary_required_bar"] or 0.0)
                     for r in bad], "o", mfc="none", mec="k", ms=9, label="not supplied")
        ax.axhline(line_pressure_bar, color="k", lw=1.5, ls=":",
                   label=f"line pressure {line_pressure_bar:.1f} bar")
        ax.set_title(f"{speed:g} rpm", fontsize=9)
        ax.set_xlabel("secondary load torque [N m]")
        ax.grid(alpha=0.3)
    first = next(iter(axes.values()))
    first.set_ylabel("required cylinder pressure [bar]")
    first.legend(fontsize=6, ncol=2, loc="center left")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def plot_efficiency_gain(rows, path, title: str) -> Path:
    """Efficiency at the required clamping minus at the circuit's [percentage points] vs torque,
    one panel per speed: variator (solid) and transmission (dashed) where known."""
    def gain(r, a, b):
        if r.get(a) is None or r.get(b) is None:
            return None
        return 100.0 * (r[a] - r[b])

    rows_v = [{**r, "gain": gain(r, "efficiency_at_required", "efficiency_at_circuit")}
              for r in rows]
    rows_t = [{**r, "gain": gain(r, "efficiency_transmission_at_required",
                                 "efficiency_transmission_at_circuit")} for r in rows]
    fig, axes, colour = _panels(rows)
    sv, st = _series(rows_v, "gain"), _series(rows_t, "gain")
    for speed, ax in axes.items():
        for (ratio, n), (xs, ys) in sorted(sv.items()):
            if n == speed:
                ax.plot(xs, ys, "-o", color=colour[ratio], ms=3, label=f"i = {ratio:g}: variator")
        for (ratio, n), (xs, ys) in sorted(st.items()):
            if n == speed:
                ax.plot(xs, ys, "--s", color=colour[ratio], ms=3, lw=1,
                        label=f"i = {ratio:g}: transmission")
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_title(f"{speed:g} rpm", fontsize=9)
        ax.set_xlabel("secondary load torque [N m]")
        ax.grid(alpha=0.3)
    first = next(iter(axes.values()))
    first.set_ylabel("efficiency at need - at line pressure [points]")
    if sv or st:
        first.legend(fontsize=6, ncol=2)
    else:
        first.text(0.5, 0.5, "no efficiency at the circuit's clamping", ha="center",
                   transform=first.transAxes)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def plot_efficiency_vs_clamp(runs, rows, path, title: str) -> Path:
    """Variator efficiency of every multibody run vs its secondary clamping, one colour per
    (ratio, torque, speed): runs that carry the torque filled, those that do not open; the
    required clamping and the circuit's marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.6))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    keys = sorted({(r["ratio"], r["torque"], r["speed_rpm"]) for r in runs})
    for k, key in enumerate(keys):
        c = colours[k % len(colours)]
        mine = sorted((r for r in runs if (r["ratio"], r["torque"], r["speed_rpm"]) == key
                       and r.get("efficiency") is not None), key=lambda r: r["clamp"])
        if not mine:
            continue
        ax.plot([r["clamp"] / 1e3 for r in mine], [100 * r["efficiency"] for r in mine], "-",
                color=c, lw=0.8, label=f"i = {key[0]:g}, {key[1]:g} N m, {key[2]:g} rpm")
        for r in mine:
            ax.plot(r["clamp"] / 1e3, 100 * r["efficiency"], "o", color=c, ms=4,
                    mfc=c if r.get("feasible") else "none")
        row = next((x for x in rows if (x["ratio"], x["torque"], x["speed_rpm"]) == key), None)
        if row and row.get("clamp_secondary_required") and row.get("efficiency_at_required"):
            ax.plot(row["clamp_secondary_required"] / 1e3, 100 * row["efficiency_at_required"],
                    "*", color=c, ms=12, mec="k")
    ax.set_xscale("log")
    from matplotlib.ticker import FixedLocator, NullFormatter, ScalarFormatter

    ax.xaxis.set_major_locator(FixedLocator([1, 2, 3, 4, 5, 6, 8, 10, 15, 20, 30, 50, 100]))
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("secondary clamping force F_s [kN] (log)")
    ax.set_ylabel("variator efficiency [%]")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, title="filled: carries the torque; star: required", title_fontsize=7)
    fig.tight_layout()
    return _save(fig, path)
