"""Spiral running (issue 14): the belt's running radius against the wrap angle on each pulley.

On elastic sheaves the groove opens and tilts with the load (Sattler 1999), so a segment's
running radius changes along the wrap: the belt runs on a spiral. The profile here is the
window-averaged running radius (pitch point to pulley centre) of the segments in wedge contact,
binned by the wrap angle from the entry tangent point (the bin median, which a segment rocking
on one flank point near the wrap's ends does not pull); drawn for one run, or for an
elastic-sheave run beside the rigid-sheave one. The summary's single number is
``radius_excursion_*`` (multibody.result.wrap_radius_excursion).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PULLEYS = ("primary", "secondary")


@dataclass
class RadiusProfile:
    """Binned running radius over one wrap: bin centres [rad] from the entry, median radius
    minus the layout's running radius [m] (NaN in an empty bin), samples per bin."""

    angle: np.ndarray
    deviation: np.ndarray
    count: np.ndarray
    wrap: float  # the wrap angle of the layout [rad]


def running_radius_profile(run, pulley: int, bins: int = 24) -> RadiusProfile:
    """The :class:`RadiusProfile` of a run (postproc.loading.RunResults) on one pulley (0
    primary, 1 secondary) over its steady window."""
    from variator.sheave import wrap_positions, wrap_span

    r_run = [float(r) for r in run.meta["r_running"]]
    cdist = run.center_distance
    m = run.window()
    pos = run.segment_pose[m][:, :, :2]
    angle, radius, inside = wrap_positions(pos, pulley, r_run, cdist, 0.0)
    loaded = run.segment[f"wedge_{'ps'[pulley]}"][m] > 0.0
    sel = inside & loaded
    a, r = angle[sel], radius[sel] - r_run[pulley]
    entry, exit_ = wrap_span(pulley, r_run[0], r_run[1], cdist)
    wrap = exit_ - entry
    edges = np.linspace(0.0, wrap, bins + 1)
    k = np.clip(np.digitize(a, edges) - 1, 0, bins - 1)
    dev = np.full(bins, np.nan)
    count = np.bincount(k, minlength=bins)
    for i in range(bins):
        if count[i]:
            dev[i] = float(np.median(r[k == i]))
    return RadiusProfile(0.5 * (edges[1:] + edges[:-1]), dev, count, wrap)


def plot_spiral_running(path, run, rigid=None, labels=("elastic sheaves", "rigid sheaves"),
                        title="Running radius along the wraps (spiral running)"):
    """Running radius minus the layout's [um] against the wrap angle [deg] on each pulley for
    ``run`` and, when given, the ``rigid`` run beside it (same axes); the legend carries each
    run's summary excursion. Writes ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = [(run, labels[0] if rigid is not None else _label(run))]
    if rigid is not None:
        runs.append((rigid, labels[1]))
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), dpi=120, sharey=True)
    for j, ax in enumerate(axes):
        for n, (r, label) in enumerate(runs):
            prof = running_radius_profile(r, j)
            exc = (r.summary or {}).get(f"radius_excursion_{PULLEYS[j]}")
            text = f"{label}, excursion {1e6 * exc:.3g} um" if isinstance(exc, float) else label
            ax.plot(np.degrees(prof.angle), 1e6 * prof.deviation, "o-" if n == 0 else "s--",
                    ms=3, lw=1.3, color=f"C{n}", label=text)
        ax.set_title(PULLEYS[j], fontsize=9)
        ax.set_xlabel("wrap angle from the entry [deg]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7.5, loc="best")
    axes[0].set_ylabel("running radius minus the layout's [um] (bin median)")
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def _label(run) -> str:
    mode = (run.case.get("pulleys", {}) or {}).get("sheave_deformation", "rigid")
    return f"{mode} sheaves"
