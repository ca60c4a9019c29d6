"""Reduction study: one case at several segment counts N, each compared with the largest N.

Input: rows with ``n_elements`` and the CONTRACT.md summary keys (one per N, from a sweep
table). Output: the rows of DIR/reduction.csv (the quantities and their relative difference to
the largest N), a verdict against the issue-12 tolerances, DIR/reduction.md and a figure of each
quantity against N. matplotlib is imported inside the plotting function only.
"""
from __future__ import annotations

import csv
import io
from pathlib import Path

from postproc.files import atomic_write
from postproc.report_parts import finite_or_none as _num

# the reduction table's quantities (CONTRACT.md), in column order
QUANTITIES = ("slip", "torque_secondary", "efficiency", "thrust_ratio", "band_tension_max",
              "gap_total")
# EXTRA and its reduction.md column heads. Band tension at the wrap ends: the window means over
# the tight and the slack strand (from the run's results; band_tension_max / min are means of
# the largest / smallest link tension, peak values that depend on the band chain's
# discretisation). The in-wrap segments' sliding dither (multibody.result.sliding_dither): a
# reduced belt whose dither is several times the full belt's creeps more (docs/reduction.md).
EXTRA_HEADS = {"band_tension_min": "band_tension_min [N]", "band_tension_tight": "tight strand [N]",
               "band_tension_slack": "slack strand [N]",
               "sliding_dither_primary": "sliding dither primary [mm/s]",
               "sliding_dither_secondary": "sliding dither secondary [mm/s]"}
EXTRA = tuple(EXTRA_HEADS)
COLUMNS = ("n_elements", "step_size", *QUANTITIES, "wall_time",
           *(f"{q}_rel_diff" for q in QUANTITIES),
           *(c for q in EXTRA for c in (q, f"{q}_rel_diff")), "status", "simulated_time",
           "wall_per_simulated_s")
UNITS = {"slip": "%", "torque_secondary": "N m", "efficiency": "%", "thrust_ratio": "-",
         "band_tension_max": "N", "band_tension_min": "N", "band_tension_tight": "N",
         "band_tension_slack": "N", "gap_total": "mm", "sliding_dither_primary": "mm/s",
         "sliding_dither_secondary": "mm/s"}
SCALE = {"slip": 100.0, "efficiency": 100.0, "gap_total": 1e3, "sliding_dither_primary": 1e3,
         "sliding_dither_secondary": 1e3}
# issue 12's must-holds against the physical count: (relative, absolute) - within either
TOLERANCES = {
    "slip": (0.15, 0.002),              # 15 % relative or 0.2 percentage points
    "efficiency": (None, 0.015),        # 1.5 points
    "torque_secondary": (0.01, None),   # 1 %
    "thrust_ratio": (0.05, None),       # 5 %
    "band_tension_tight": (0.05, None), # band tension at the wrap ends: tight strand ...
    "band_tension_slack": (0.05, None), # ... and slack strand
}


def relative_difference(value, reference):
    """(value - reference) / |reference|, None where either is missing or reference is 0."""
    if value is None or reference is None or reference == 0.0:
        return None
    return (value - reference) / abs(reference)


def within(quantity, value, reference) -> bool | None:
    """Whether value is within the tolerance of ``quantity`` about reference (None: unknown)."""
    if value is None or reference is None:
        return None
    rel, absolute = TOLERANCES[quantity]
    ok = False
    if rel is not None:
        ok |= abs(value - reference) <= rel * abs(reference)
    if absolute is not None:
        ok |= abs(value - reference) <= absolute
    return ok


def reduction_rows(rows) -> list[dict]:
    """One row per N (sorted), the quantities and their relative difference to the largest N
    that completed; a row that did not complete keeps its status and no differences."""
    rows = sorted(rows, key=lambda r: int(r["n_elements"]))
    done = [r for r in rows if r.get("status") == "complete"]
    ref = done[-1] if done else None
    out = []
    for r in rows:
        row = {"n_elements": int(r["n_elements"]), "step_size": _num(r.get("step_size")),
               "status": r.get("status"), "wall_time": _num(r.get("wall_time")),
               "simulated_time": _num(r.get("simulated_time"))}
        for q in (*QUANTITIES, *EXTRA):
            row[q] = _num(r.get(q))
            complete = r.get("status") == "complete" and ref is not None
            row[f"{q}_rel_diff"] = (relative_difference(row[q], _num(ref.get(q)))
                                    if complete else None)
        wall, sim = row["wall_time"], row["simulated_time"]
        row["wall_per_simulated_s"] = wall / sim if wall and sim else None
        out.append(row)
    return out


def _reference(rows):
    done = [r for r in rows if r.get("status") == "complete"]
    return done[-1] if done else None


def verdicts(rows) -> dict[int, dict[str, bool | None]]:
    """Per N: each toleranced quantity within its tolerance of the largest completed N."""
    done = [r for r in rows if r.get("status") == "complete"]
    if not done:
        return {}
    ref = done[-1]
    return {r["n_elements"]: {q: within(q, r.get(q), ref.get(q)) if r in done else None
                              for q in TOLERANCES} for r in rows}


def smallest_within(rows) -> int | None:
    """The smallest N from which every larger N (and itself) meets every tolerance."""
    v = verdicts(rows)
    best = None
    for n in sorted(v, reverse=True):
        if all(ok for ok in v[n].values()):
            best = n
        else:
            break
    return best


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def csv_text(rows) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(COLUMNS)
    for r in rows:
        writer.writerow([_cell(r.get(c)) for c in COLUMNS])
    return buffer.getvalue()


def _fmt(q, value):
    if value is None:
        return "-"
    return f"{value * SCALE.get(q, 1.0):.4g}"


def markdown(rows, title="Reduction study", notes=()) -> str:
    """The table of values, differences and verdicts (DIR/reduction.md)."""
    v = verdicts(rows)
    lines = [f"# {title}", "",
             "Each quantity is the mean over the steady window; differences are relative to the "
             "largest N (the reference). Tolerances (issue 12): slip 15 % relative or 0.2 points, "
             "efficiency 1.5 points, secondary torque 1 %, thrust ratio 5 %, band tension at the "
             "wrap ends (tight and slack strand means) 5 %.", ""]
    head = ["N", "step [s]", *(f"{q} [{UNITS[q]}]" for q in QUANTITIES),
            *(EXTRA_HEADS[q] for q in EXTRA), "wall [s]", "wall per simulated s",
            "within tolerances"]
    lines.append("| " + " | ".join(head) + " |")
    lines.append("|" + "---|" * len(head))
    for r in rows:
        verdict = v.get(r["n_elements"], {})
        bad = [q for q, ok in verdict.items() if ok is False]
        text = ("yes" if verdict and not bad and all(verdict.values())
                else ("no: " + ", ".join(bad) if bad else r.get("status") or "-"))
        if r is _reference(rows):
            text = "reference"
        cells = [str(r["n_elements"]), _fmt("", r["step_size"]),
                 *(_fmt(q, r[q]) for q in QUANTITIES),
                 *(_fmt(q, r.get(q)) for q in EXTRA),
                 _fmt("", r["wall_time"]), _fmt("", r["wall_per_simulated_s"]), text]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "Relative differences to the largest N:", ""]
    head = ["N", *QUANTITIES, *EXTRA]
    lines.append("| " + " | ".join(head) + " |")
    lines.append("|" + "---|" * len(head))
    for r in rows:
        cells = [str(r["n_elements"])]
        for q in (*QUANTITIES, *EXTRA):
            d = r.get(f"{q}_rel_diff")
            cells.append("-" if d is None else f"{100 * d:+.2f} %")
        lines.append("| " + " | ".join(cells) + " |")
    n_ok = smallest_within(rows)
    lines += ["", ("Smallest N within every tolerance (and every larger N too): "
                   f"{n_ok}." if n_ok is not None else
                   "No N below the reference meets every tolerance.")]
    lines += [f"- {note}" for note in notes]
    return "\n".join(lines) + "\n"


def plot_reduction(rows, path, title="Quantities against the number of segments"):
    """One panel per quantity against N, the reference's tolerance band shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    done = [r for r in rows if r.get("status") == "complete"]
    qs = (*QUANTITIES, "band_tension_slack", "wall_per_simulated_s")
    fig, axes = plt.subplots(2, 4, figsize=(14, 6.5))
    axes = axes.ravel()
    for ax, q in zip(axes, qs):
        n = [r["n_elements"] for r in done if r.get(q) is not None]
        y = [r[q] * SCALE.get(q, 1.0) for r in done if r.get(q) is not None]
        ax.plot(n, y, "o-", label="multibody")
        if done and q in TOLERANCES and done[-1].get(q) is not None:
            ref = done[-1][q] * SCALE.get(q, 1.0)
            rel, absolute = TOLERANCES[q]
            half = max(abs(ref) * (rel or 0.0), (absolute or 0.0) * SCALE.get(q, 1.0))
            ax.axhspan(ref - half, ref + half, color="tab:green", alpha=0.15,
                       label="tolerance about the largest N")
        unit = UNITS.get(q, "s/s")
        ax.set_xlabel("segments N")
        ax.set_ylabel(f"{q} [{unit}]")
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    for ax in axes[len(qs):]:
        ax.axis("off")
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, format="png", dpi=110))
    plt.close(fig)
    return Path(path)


def write_outputs(rows, out_dir, title="Reduction study", notes=()) -> dict:
    """DIR/reduction.csv, DIR/reduction.md and DIR/reduction.png (each written atomically)."""
    out = Path(out_dir)
    table = reduction_rows(rows)
    csv_path = atomic_write(out / "reduction.csv",
                            lambda tmp: Path(tmp).write_text(csv_text(table)))
    md_path = atomic_write(out / "reduction.md",
                           lambda tmp: Path(tmp).write_text(markdown(table, title, notes)))
    fig = plot_reduction(table, out / "reduction.png", title=title) if table else None
    return {"table": str(csv_path), "report": str(md_path),
            "figures": [str(fig)] if fig else [], "rows": table,
            "smallest_within": smallest_within(table)}


def read_reduction_csv(path) -> list[dict]:
    """DIR/reduction.csv back as rows of numbers (for `pushbelt report DIR`)."""
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    out = []
    for r in rows:
        row = {k: (_num(v) if k not in ("status",) else (v or None)) for k, v in r.items()}
        row["n_elements"] = int(float(r["n_elements"]))
        out.append(row)
    return out


def write_report(directory, out=None) -> dict:
    """`pushbelt report DIR` for a reduction folder: DIR/report/report.md and its figure."""
    directory = Path(directory)
    rows = read_reduction_csv(directory / "reduction.csv")
    out = Path(out) if out else directory / "report"
    fig = plot_reduction(rows, out / "reduction.png")
    text = markdown(rows, title=f"Reduction study: {directory.name}")
    text += "\n![quantities against N](reduction.png)\n"
    report = atomic_write(out / "report.md", lambda tmp: Path(tmp).write_text(text))
    return {"report": str(report), "figures": [str(fig)]}


def strand_tensions(results_path, margin=0.1):
    """Window means of the band tension in the two straight strands (the tension at the wrap
    ends: the tight and the slack strand), from a run's results.npz: the band links whose
    midpoints lie between the pulley centres (less ``margin`` of the centre distance at each
    end), above and below the centre line. Returns (tight, slack) [N]."""
    import json

    import numpy as np

    with np.load(results_path, allow_pickle=False) as d:
        meta = json.loads(str(d["metadata_json"]))
        t = d["time"]
        band = d["band_position"].astype(float)
        names = [str(x) for x in d["band_force_names"]]
        tension = d["band_forces"][:, :, names.index("tension")].astype(float)
    run = meta.get("run", meta)
    c = float(run["par"]["center_distance"])
    m = (t >= float(run["window_start"]) - 1e-12) & (t <= float(run["window_end"]) + 1e-12)
    mid = 0.5 * (band[m] + np.roll(band[m], -1, axis=1))
    inside = (mid[:, :, 0] > margin * c) & (mid[:, :, 0] < (1.0 - margin) * c)
    upper = inside & (mid[:, :, 1] > 0.0)
    lower = inside & (mid[:, :, 1] < 0.0)
    a, b = float(tension[m][upper].mean()), float(tension[m][lower].mean())
    return max(a, b), min(a, b)
