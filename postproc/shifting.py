"""Figures of ratio shifting (issue 14): a run's ratio over time, a sweep's shift-rate map against
the CMM creep law, and the equilibrium thrust ratio against the traction coefficient.

Inputs are plain arrays and table rows (postproc.loading); matplotlib is imported inside each
plotting function. The CMM law is variator.shifting (our reading of its g(s) is stated there);
its D is the model's own sheave deformation when the table carries it (the summary's
sheave_delta_primary of elastic sheaves), else the rig's measured D(F_s) (Carbone et al. 2007).
"""
from __future__ import annotations

import math

import numpy as np

from postproc.loading import column
from postproc.report_parts import row_number

SPEED_KEY = "operating.input_speed_rpm"
STEP_KEYS = ("operating.primary_force_step", "operating.clamp_primary")
LOAD_KEY = "operating.load_torque"
RATIO_KEY = "operating.ratio"
EQUILIBRIUM_RATIOS = (0.8, 1.0, 2.0)  # the ratios of the equilibrium thrust-ratio figure
RPM = math.pi / 30.0


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_ratio_time(time, ratio, path, window=None, fit=None, release_time=None,
                    title="Geometric ratio over time"):
    """The geometric ratio i = R_s / R_p over time, with the steady window shaded, the
    window's straight-line fit (start, end) and the release of "force" / "hydraulic"
    control marked."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(time, ratio, lw=0.8, label="i = R_s / R_p (sheave positions)")
    if window is not None:
        ax.axvspan(window[0], window[1], color="0.9", label="steady window")
        if fit is not None and all(math.isfinite(v) for v in fit):
            ax.plot(window, fit, "r--", lw=1.5,
                    label=f"fit: d i / d t = {(fit[1] - fit[0]) / (window[1] - window[0]):.3g} 1/s")
    if release_time is not None and math.isfinite(release_time) and release_time > 0:
        ax.axvline(release_time, color="k", ls=":", label=f"release {release_time:.3g} s")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("geometric ratio i [-]")
    ax.set_title(title)
    ax.ticklabel_format(axis="y", useOffset=False)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_shift_with_pressures(time, ratio, hydraulics, path, release_time=None,
                              title="Shift under the hydraulic circuit"):
    """A coupled run's shift (hydraulics.enabled): the geometric ratio over time above, the
    circuit's primary and secondary (line) cylinder pressures [bar] below with the spool
    opening (+1 A supply edge, -1 B drain edge, 0 neutral) on its own axis. ``hydraulics``:
    the run's circuit series (postproc.loading.RunResults.hydraulics, SI)."""
    plt = _pyplot()
    fig, (ax_r, ax_p) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    ax_r.plot(time, ratio, lw=0.9, label="i = R_s / R_p (sheave positions)")
    ax_r.set_ylabel("geometric ratio i [-]")
    ax_r.set_title(title)
    t = np.asarray(hydraulics["time"], dtype=float)
    for key, label in (("p_primary", "primary cylinder"), ("p_secondary", "secondary (line)")):
        if key in hydraulics:
            ax_p.plot(t, np.asarray(hydraulics[key]) / 1e5, lw=0.9, label=label)  # Pa -> bar
    ax_p.set_ylabel("pressure [bar]")
    ax_p.set_xlabel("time [s]")
    if "spool" in hydraulics:
        ax_s = ax_p.twinx()
        ax_s.plot(t, hydraulics["spool"], color="0.4", lw=0.8, ls="--", label="spool")
        ax_s.set_ylabel("spool opening (A +1, B -1)")
        ax_s.set_ylim(-1.1, 1.1)
        ax_s.legend(fontsize=8, loc="center right")
    for ax in (ax_r, ax_p):
        if release_time is not None and math.isfinite(release_time) and release_time > 0:
            ax.axvline(release_time, color="k", ls=":", lw=0.8,
                       label=f"release {release_time:.3g} s" if ax is ax_r else None)
        ax.grid(alpha=0.3)
    ax_r.legend(fontsize=8)
    ax_p.legend(fontsize=8, loc="center")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def has_shift_axes(columns) -> bool:
    """A sweep folder the shift-rate map applies to: it varies a primary force step or
    clamp_primary and its table holds the ratio rate."""
    cols = set(columns)
    return any(k in cols for k in STEP_KEYS) and "ratio_rate" in cols


def has_equilibrium_axes(columns) -> bool:
    """A sweep over the load whose table holds the equilibrium thrust ratio."""
    cols = set(columns)
    return LOAD_KEY in cols and "thrust_ratio_equilibrium" in cols


def _speed(row, default_speed) -> float:
    """The row's primary speed [rpm]: its column, else the base case's."""
    speed = row_number(row, key=SPEED_KEY)
    return speed if math.isfinite(speed) else float(default_speed)


def shift_points(rows, default_speed=1600.0) -> dict:
    """Per primary speed [rpm] (``default_speed`` where the table lacks the column): (log
    imbalance ln(F_p/F_s) - ln(F_p/F_s)_eq, ratio rate d i/dt [1/s], ratio) of the complete
    rows with those numbers, sorted by imbalance."""
    out: dict = {}
    for r in rows:
        if r.get("status") != "complete":
            continue
        tr, eq, rate = (row_number(r, key=k) for k in ("thrust_ratio", "thrust_ratio_equilibrium",
                                                      "ratio_rate"))
        if not (tr > 0 and eq > 0 and math.isfinite(rate)):
            continue
        speed = _speed(r, default_speed)
        ratio = row_number(r, key="ratio_geometric")
        out.setdefault(speed, []).append((math.log(tr) - math.log(eq), rate, ratio))
    return {k: sorted(v) for k, v in out.items()}


def cmm_line(speed_rpm, imbalance, base, rows=()):
    """d i/dt of the CMM law (variator.shifting) at a speed over the imbalances, from the base
    case's geometry, ratio and F_s; D from the rows' sheave_delta_primary where positive, else
    the rig's D(F_s). Returns (rate, D, where D came from)."""
    from variator.shifting import cmm_delta, ratio_rate

    v, o = base.get("variator", {}), base.get("operating", {})
    deltas = [row_number(r, key="sheave_delta_primary") for r in rows]
    deltas = [d for d in deltas if math.isfinite(d) and d > 0]
    if deltas:
        delta, source = float(np.mean(deltas)), "the model's sheaves"
    else:
        delta, source = float(cmm_delta(o.get("clamp_secondary", 8000.0))), "the rig's D(F_s)"
    rate = ratio_rate(speed_rpm * RPM, delta, math.radians(v.get("half_wedge_angle_deg", 13.0)),
                      o.get("ratio", 1.0), np.asarray(imbalance, dtype=float),
                      v.get("center_distance", 0.26), v.get("belt_length", 0.858))
    return np.asarray(rate), delta, source


def less_equilibrium_drift(pts) -> tuple[np.ndarray, np.ndarray, bool]:
    """(imbalance, rate) of one speed's shift points, the rate less that of the point released
    at the equilibrium itself (imbalance 0: the drift the reading of the equilibrium leaves,
    as tests/integration/test_shifting_slow.py measures it) where the points hold one; and
    whether they did. The CMM law has no such drift, so this is the rate to set beside it."""
    x = np.array([p[0] for p in pts], dtype=float)
    y = np.array([p[1] for p in pts], dtype=float)
    at_zero = np.abs(x) < 1e-9
    if not at_zero.any():
        return x, y, False
    return x, y - y[at_zero].mean(), True


def plot_shift_map(rows, base, path):
    """Shift rate d i/dt against the log imbalance ln(F_p/F_s) - ln(F_p/F_s)_eq, one curve per
    primary speed (less its release at the equilibrium where the sweep has one,
    :func:`less_equilibrium_drift`), with the CMM law drawn in for each."""
    plt = _pyplot()
    default_speed = base.get("operating", {}).get("input_speed_rpm", 1600.0)
    points = shift_points(rows, default_speed)
    if not points:
        raise ValueError("no complete point with a ratio rate and both thrust ratios")
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for k, (speed, pts) in enumerate(sorted(points.items())):
        x, y, corrected = less_equilibrium_drift(pts)
        colour = f"C{k % 10}"
        ax.plot(x, y, "o-", color=colour, label=f"model, {speed:g} rpm"
                + (" (less its release at the equilibrium)" if corrected else ""))
        xs = np.linspace(min(x.min(), 0.0), max(x.max(), 0.0), 50)
        group = [r for r in rows if _speed(r, default_speed) == speed]
        rate, delta, source = cmm_line(speed, xs, base, group)
        ax.plot(xs, rate, "--", color=colour,
                label=f"CMM law, {speed:g} rpm (D = {delta * 1e3:.2f} mrad, {source})")
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.axvline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel("log imbalance ln(F_p/F_s) - ln(F_p/F_s)_eq [-]")
    ax.set_ylabel("shift rate d i / d t [1/s]")
    ax.set_title("Shift rate vs clamping-force imbalance (CMM creep law dashed)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def equilibrium_points(rows, ratios=EQUILIBRIUM_RATIOS, tol=1e-6) -> dict:
    """Per ratio of ``ratios`` present in the rows: (traction coefficient, equilibrium thrust
    ratio) of the complete rows, sorted by traction."""
    out: dict = {}
    for r in rows:
        if r.get("status") != "complete":
            continue
        ratio = row_number(r, key=RATIO_KEY)
        if not math.isfinite(ratio):
            ratio = row_number(r, key="ratio_geometric")
        match = [q for q in ratios if abs(ratio - q) <= max(tol, 1e-3 * q)]
        mu, tr = row_number(r, key="traction_secondary"), row_number(
            r, key="thrust_ratio_equilibrium")
        if match and math.isfinite(mu) and math.isfinite(tr):
            out.setdefault(match[0], []).append((mu, tr))
    return {k: sorted(v) for k, v in out.items()}


def analytic_thrust_curve(reference, row, loads) -> tuple[np.ndarray, np.ndarray]:
    """(traction coefficient, F_p / F_s) of the analytic model (variator.tension through
    ``reference(row)``, postproc.comparison) over the loads, at the row's other keys."""
    mu, tr = [], []
    for load in loads:
        ref = reference(dict(row, **{LOAD_KEY: float(load)}))
        if ref is None:
            continue
        v = ref.values
        if "thrust_ratio" in v and math.isfinite(v.get("traction_secondary", math.nan)):
            mu.append(v["traction_secondary"])
            tr.append(v["thrust_ratio"])
    return np.asarray(mu), np.asarray(tr)


def plot_equilibrium_thrust(rows, path, reference=None, friction=None):
    """Equilibrium thrust ratio F_p / F_s against the traction coefficient at i = 0.8, 1 and 2
    (where the sweep has them), beside the analytic one (variator.tension)."""
    plt = _pyplot()
    points = equilibrium_points(rows)
    if not points:
        raise ValueError("no complete point at i = 0.8, 1 or 2 with an equilibrium thrust ratio")
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for k, (ratio, pts) in enumerate(sorted(points.items())):
        colour = f"C{k % 10}"
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", color=colour,
                label=f"model, i = {ratio:g}")
        if reference is not None:
            group = [r for r in rows if abs(row_number(r, key=RATIO_KEY) - ratio) <= 1e-3 * ratio]
            loads = column(group, LOAD_KEY)
            loads = loads[np.isfinite(loads)]
            if group and loads.size:
                mu, tr = analytic_thrust_curve(reference, group[0],
                                               np.linspace(0.0, loads.max(), 12))
                if mu.size:
                    ax.plot(mu, tr, "--", color=colour, label=f"analytic, i = {ratio:g}")
    if friction:
        ax.axvline(friction, color="0.5", ls=":", label=f"mu = {friction:g}")
    ax.set_xlabel("traction coefficient T_s cos(alpha) / (2 F_s R_s) [-]")
    ax.set_ylabel("equilibrium thrust ratio F_p / F_s [-]")
    ax.set_title("Equilibrium thrust ratio vs traction coefficient")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
