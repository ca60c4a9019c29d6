"""Result of a multibody run: sampled time series plus metadata, and its steady-window summary.

Arrays are sampled at the case's sample period. Per-segment series are float32 (positions to
~10 nm, forces to 1e-7 relative), scalars float64. The summary is the CONTRACT.md object
`pushbelt simulate --json`: means over the steady window at the end of the run.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import partial

import numpy as np

# scalar time series recorded at every sample (columns of BeltResult.scalars)
SCALARS = (
    "theta_p", "theta_s", "x_p", "x_s", "theta_m", "theta_l",
    "omega_p", "omega_s", "v_p", "v_s", "omega_m", "omega_l",
    "work_in", "work_out", "work_diss", "work_clamp", "potential", "kinetic",
    "torque_in", "torque_belt_p", "torque_belt_s", "torque_out", "clamp_p", "clamp_s",
    "axial_p", "axial_s", "power_in", "power_out", "power_diss", "power_clamp", "shaft_s",
    "ratio_geo", "int_torque_in", "int_torque_belt_p", "int_torque_belt_s", "int_power_belt_s",
    "int_clamp_p", "int_clamp_s", "int_omega_p", "int_omega_s", "int_ratio_geo",
)
IX = {name: i for i, name in enumerate(SCALARS)}
# BeltResult.extra key of the sheaves' deformation coordinates over time, (T, 6): e, a, b of the
# primary then of the secondary (groove half-angle changes [rad], multibody.kernel.sheave)
SHEAVE_SERIES = "sheave_deformation"


@dataclass
class BeltResult:
    """What a run computed, up to where it stopped."""

    time: np.ndarray                 # (T,)
    scalars: np.ndarray              # (T, len(SCALARS))
    segment_pose: np.ndarray         # (T, N, 3) float32: x, y, theta
    segment_velocity: np.ndarray     # (T, N, 3) float32
    segment_forces: np.ndarray       # (T, N, len(kernel.SEG_COLS)) float32
    band_position: np.ndarray        # (T, Nb, 2) float32
    band_forces: np.ndarray          # (T, Nb, len(kernel.BAND_COLS)) float32
    meta: dict = field(default_factory=dict)
    status: str = "complete"         # "complete", "incomplete" (interrupted), "diverged"
    message: str = ""
    extra: dict = field(default_factory=dict)  # e.g. the coupled circuit's series

    def series(self, name: str) -> np.ndarray:
        return self.scalars[:, IX[name]]

    def window(self, start: float, end: float) -> np.ndarray:
        return (self.time >= start - 1e-12) & (self.time <= end + 1e-12)

    def to_arrays(self) -> dict[str, np.ndarray]:
        from multibody.kernel import BAND_COLS, SEG_COLS

        out = {"time": self.time, "scalars": self.scalars, "segment_pose": self.segment_pose,
               "segment_velocity": self.segment_velocity, "segment_forces": self.segment_forces,
               "band_position": self.band_position, "band_forces": self.band_forces,
               "scalar_names": np.array(SCALARS), "segment_force_names": np.array(SEG_COLS),
               "band_force_names": np.array(BAND_COLS)}
        out.update(self.extra)
        return out


def _mean(x) -> float:
    return float(np.mean(x)) if len(x) else math.nan


# A clean result: the power balance closes to 1 % of the input energy over the window, and the
# slip does not drift by more than 0.2 percentage points over it (the straight-line fit's end
# minus start; at the default point the slip is about 1 %, and a secondary speed drifting by
# 0.2 % moves it by that much, the report's note on the speed drift). Beyond either the summary
# says so in its `warnings`.
POWER_BALANCE_LIMIT = 0.01
STEADY_SLIP_DRIFT = 2e-3
# A reduced belt (fewer segments than physical elements) near its slip limit: measured at i = 1
# (72 segments against the full belt, README "Reduced belts"), within every tolerance at 0.4 and
# 0.5 x the slip limit 2 mu F R / cos(alpha) (slip +13 / +15 %), not from 0.6 x on (slip +24 /
# +35 / +47 % at 0.6 / 0.7 / 0.8 x); at i = 0.8 the same (+14 % at 0.5 x, +18 % and 0.24
# points at 0.6 x, +34 % at 0.8 x): the segments' sliding dither
# (sliding_dither) grows past several times the friction velocity. Above this fraction of mu
# on either pulley (the largest load measured within) the summary says so; a case loaded above
# it is refused a reduced belt before the run (multibody.segment_limits).
REDUCED_TRACTION_LIMIT = 0.5
# ... and at any load where its segments are coarse for the smaller running radius R: pitch
# angle p / R (chordal action 1 - cos(p / 2R), chordal_action, grows with its square) measured
# within every tolerance at 0.4 x up to 0.312 rad (i = 2.6: 95 / 100 / 110 segments at 0.312 /
# 0.297 / 0.269 rad, slip +14.5 / +14.3 / +14.7 %; 72 at i = 1 and 0.8: 0.222, 0.251), outside
# at 0.350 rad (85 at i = 2.6: slip +18 %; +17 % at 0.2 x, where the 0.2-point floor still
# admits it: the relative excess does not fall with the load); refused before the run too
REDUCED_PITCH_ANGLE_LIMIT = 0.313
# ... and on elastic sheaves (pulleys.sheave_deformation = "elastic"), at any load: a reduced
# belt's held thrust ratio (the creep equilibrium the ratio controller finds) and its band
# tension scatter about the full belt's with N, not converging. Measured at 0.4 x (8 kN,
# 1600 rpm, 0.75 s runs, window 0.3-0.75 s) against the 156-element belt, thrust ratio:
#   i = 0.8: 72 / 100 / 120 segments -6.7 / -17.9 / -11.2 % (band tension -3 / -7 / -4 %)
#   i = 0.9: 72 / 100 / 120 segments -2.6 / -10.7 / -8.3 %
#   i = 1:   72 / 100 segments +4.4 / -6.1 %;  i = 2: 80 segments +3.7 %
# (5 % allowed; slip, secondary torque and efficiency within everywhere); on rigid sheaves at
# i = 0.8: 72 / 100 -3.2 / -4.7 %. So every elastic run of a reduced belt says so in its
# summary, and below this ratio, where the smallest belt is outside too, a case is refused one
# (multibody.segment_limits); docs/sheaves.md
ELASTIC_REDUCED_RATIO_MIN = 0.9
# the measurement below it, named by the summary's warning and the refusal before the run
ELASTIC_REDUCED_MEASURED = "at i = 0.8, 0.4 x: 72 / 100 / 120 segments -6.7 / -17.9 / -11.2 %"
# the flowing band (belt.band_model = "flow") on a reduced belt: measured against its own full
# belt (156 segments), i = 1, 0.4 x, step-converged (docs/benchmarks.md)
FLOW_REDUCED_MEASURED = ("72 segments slip 1.02 % against the full belt's 0.86 % (+18 %), "
                         "efficiency -3.2 points; the band nodes' 72-segment belt +14 %, -1.2 "
                         "points")
# the flowing band's full belt against the band nodes' (156 segments, 8 kN, 1600 rpm, 0.25 s,
# each at its "auto" step; docs/benchmarks.md): why it is experimental
FLOW_MEASURED = ("at i = 1, 0.4 x the slip limit slip +21 %, efficiency -1.0 point, band "
                 "tension +2 / +6 %; at 0.8 x slip -3 %, efficiency -0.1 point, band tension "
                 "+11 / +13 %; at i = 2, 0.4 x slip +42 %, efficiency -1.5 points, band tension "
                 "+7 / +10 %; at i = 2, 0.8 x slip -24 %, efficiency +1.2 points")


def band_model_warnings(meta: dict) -> list[str]:
    """Every run of the flowing band (belt.band_model = "flow"): it is experimental, its belt
    not yet the band nodes' (FLOW_MEASURED)."""
    if meta.get("band_model") != "flow":
        return []
    return [f"belt.band_model = \"flow\" is experimental: against the band nodes' belt "
            f"{FLOW_MEASURED}; for results use \"nodes\""]


def slip_drift(result: BeltResult, mask) -> float:
    """End minus start of the straight line fitted to the global slip s = 1 - i_geo
    omega_s / omega_p (ERRATA) over the samples in ``mask``; NaN with fewer than 3 samples."""
    t = result.time[mask]
    wp, ws = result.series("omega_p")[mask], result.series("omega_s")[mask]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = 1.0 - result.series("ratio_geo")[mask] * ws / wp
    if len(t) < 3 or not np.isfinite(s).all() or np.ptp(t) <= 0:
        return math.nan
    return float(np.polyfit(t - t[0], s, 1)[0] * np.ptp(t))


def run_warnings(meta: dict, power_balance_error, drift, window_samples: int) -> list[str]:
    """One line per reason not to take the run as a clean result (empty when clean): a step
    above the model's stable-step estimate, a power balance error above POWER_BALANCE_LIMIT,
    a window whose slip drifts by more than STEADY_SLIP_DRIFT (never became steady)."""
    out = []
    h, limit = meta.get("step_size"), meta.get("stable_step")
    if h is not None and limit is not None and h > limit:
        out.append(f"step {h:.3g} s is above the estimated stable step {limit:.3g} s "
                   f"(solver.step_size = \"auto\" stays below it)")
    if power_balance_error is not None and abs(power_balance_error) > POWER_BALANCE_LIMIT:
        out.append(f"power balance error {100 * power_balance_error:+.2f} % of the input "
                   f"energy (more than {100 * POWER_BALANCE_LIMIT:g} %): the integration is not "
                   f"accurate at this step")
    if window_samples >= 3 and not (math.isfinite(drift) and abs(drift) <= STEADY_SLIP_DRIFT):
        shown = f"by {100 * drift:+.2f} percentage points" if math.isfinite(drift) else \
            "(not finite)"
        out.append(f"not steady: slip drifts {shown} over the steady window (more than "
                   f"{100 * STEADY_SLIP_DRIFT:g}); a longer run or a later window settles it")
    return out


# a geometric ratio this far (relative) outside the variator's range counts as having left it:
# above the ratio's own wander when held at an end of the range (about 5e-4 at i = 0.8)
RATIO_RANGE_MARGIN = 5e-3


def ratio_range_warnings(result: BeltResult, ratio_min: float, ratio_max: float) -> list[str]:
    """A run whose geometric ratio left the variator's range [ratio_min, ratio_max] (a shift
    under "force" or "hydraulic" control that ran on): the real sheaves stop at their ends of
    travel; without the model's stops (pulleys.end_stops = "none", the default) what it gives
    beyond is the belt on the cones continued, not a transmission. Empty while the ratio stays
    within RATIO_RANGE_MARGIN (with the stops it stays there: at 94 kN a stop gives 0.09 mm)."""
    ratio = result.series("ratio_geo")
    ratio = ratio[np.isfinite(ratio)]
    if ratio.size == 0:
        return []
    low, high = float(ratio.min()), float(ratio.max())
    if low >= ratio_min * (1.0 - RATIO_RANGE_MARGIN) and high <= ratio_max * (
            1.0 + RATIO_RANGE_MARGIN):
        return []
    return [f"the geometric ratio reached {low:.3g} to {high:.3g}, outside the variator's range "
            f"[{ratio_min:g}, {ratio_max:g}] (variator.ratio_min / ratio_max): without sheave "
            f"end stops (pulleys.end_stops = \"none\") the belt runs on the cones continued "
            f"beyond the range"]


def end_stop_warnings(result: BeltResult, mask) -> list[str]:
    """A run whose moveable sheaves pressed an end stop (pulleys.end_stops, kernel.drive.
    end_stops) during the window: the share of the window samples each pressed one, the mean
    stop force k d there, the clamping force and the belt's own axial reaction (the wedge's,
    kernel column axial_*). The clamping force the summary reports is then partly the stop's:
    its thrust ratio is not the belt's."""
    par = result.meta.get("par") or {}
    k = par.get("stop_k", 0.0)
    if k <= 0.0 or not mask.any():
        return []
    out = []
    for side, name in (("p", "primary"), ("s", "secondary")):
        x = result.series(f"x_{side}")[mask]
        belt = result.series(f"axial_{side}")[mask]
        clamp = result.series(f"clamp_{side}")[mask]
        lo, hi = par[f"stop_{side}_lo"], par[f"stop_{side}_hi"]
        for bound, which, overlap in ((hi, "closed", x - hi), (lo, "open", lo - x)):
            pressed = overlap > 0.0
            if pressed.any():
                out.append(f"the {name} sheave pressed its {which} end stop (travel "
                           f"{1e3 * bound:.2f} mm) in {100.0 * pressed.mean():.0f} % of the "
                           f"window, with {k * overlap[pressed].mean():.0f} N on average: the "
                           f"clamping force there ({clamp[pressed].mean():.0f} N) is partly the "
                           f"stop's, the belt's own axial reaction {belt[pressed].mean():.0f} N")
    return out


def chordal_action(pitch, radius) -> float:
    """1 - cos(p / 2R): the relative speed fluctuation of a chain of rigid links of pitch p
    running onto a circle of radius R (the polygon effect of chain drives), the forcing of the
    segments' sliding dither (docs/reduction.md)."""
    return 1.0 - math.cos(0.5 * pitch / radius)


def reduction_warnings(meta: dict, traction_primary, traction_secondary,
                       ratio=None) -> list[str]:
    """A reduced belt loaded beyond REDUCED_TRACTION_LIMIT of mu on either pulley (traction
    coefficient T cos(alpha) / (2 F R), eq. 22), or whose segments are coarse for the smaller
    running radius (pitch angle above REDUCED_PITCH_ANGLE_LIMIT): its slip there is not the
    full belt's. On elastic sheaves every reduced belt: its held thrust ratio and band tension
    are not the full belt's in general (the window-mean geometric ``ratio`` below
    ELASTIC_REDUCED_RATIO_MIN named: there the smallest belt is outside too)."""
    n, physical, mu = meta.get("n_elements"), meta.get("physical_elements"), meta.get("friction")
    if not (n and physical and mu) or n >= physical:
        return []
    out = []
    pitch, radii = meta.get("pitch"), meta.get("r_running")
    if pitch and radii and pitch / min(radii) > REDUCED_PITCH_ANGLE_LIMIT:
        r = min(radii)
        out.append(f"reduced belt ({n} segments for {physical} elements): a segment spans "
                   f"{pitch / r:.3f} rad of the {1e3 * r:.1f} mm running radius (chordal action "
                   f"1 - cos(p / 2R) = {chordal_action(pitch, r):.4f}), above the "
                   f"{REDUCED_PITCH_ANGLE_LIMIT:g} rad measured within the full belt's "
                   f"tolerances (at 0.350 rad, 85 segments at i = 2.6, slip +18 % at 0.4 x, "
                   f"+17 % at 0.2 x); "
                   f"run belt.n_elements >= {math.ceil(pitch * n / (REDUCED_PITCH_ANGLE_LIMIT * r))}"
                   f" for slip on this pulley")
    used = max((abs(x) for x in (traction_primary, traction_secondary)
                if x is not None and math.isfinite(x)), default=0.0) / mu
    if used > REDUCED_TRACTION_LIMIT:
        out.append(f"reduced belt ({n} segments for {physical} elements) at {used:.2f} x the slip "
                   f"limit: beyond {REDUCED_TRACTION_LIMIT:g} x a reduced belt slips more than the "
                   f"full belt (the smallest allowed belt by 24 % at 0.6 x, 34-47 % at 0.8 x: its "
                   f"segments' sliding dither); run belt.n_elements = {physical} for slip near "
                   f"the limit")
    if (meta.get("par") or {}).get("sheave_elastic", 0.0) > 0.5:
        low = ratio is not None and ratio < ELASTIC_REDUCED_RATIO_MIN
        where = (f"at i = {ratio:.3f}, below {ELASTIC_REDUCED_RATIO_MIN:g}, every reduced belt "
                 f"measured is outside ({ELASTIC_REDUCED_MEASURED})" if low else "72 segments within at i = 0.9-2, 100 / 120 outside at i = 0.8-1")
        out.append(f"reduced belt ({n} segments for {physical} elements) on elastic sheaves: "
                   f"its held thrust ratio and band tension scatter about the full belt's with "
                   f"the segment count (thrust ratio -18 to +4 % at 0.4 x; {where}; "
                   f"docs/sheaves.md); run belt.n_elements = {physical} for the thrust ratio, "
                   f"the band tension and shift rates")
    if meta.get("band_model") == "flow":
        out.append(f"reduced belt ({n} segments for {physical} elements) with the flowing band "
                   f"(belt.band_model = \"flow\"): its reduction is not validated "
                   f"({FLOW_REDUCED_MEASURED}); run belt.n_elements = {physical}")
    return out


def summarize(result: BeltResult, wall_time: float, fluctuation=None) -> dict:
    """The CONTRACT.md summary: means over the steady window [window_start, window_end], the
    step the run used, its ``warnings`` (:func:`run_warnings`), and the EXTRA_KEYS from
    ``fluctuation`` (see :func:`fluctuations`)."""
    meta = result.meta
    t = result.time
    t_end = float(t[-1]) if len(t) else 0.0
    w_start = meta["window_start"]
    w_end = min(meta["window_end"], t_end)
    out = {"status": result.status, "n_elements": meta["n_elements"], "simulated_time": t_end,
           "wall_time": wall_time, "window_start": w_start, "window_end": w_end}
    m = result.window(w_start, w_end)
    keys = ("ratio_geometric", "speed_ratio", "slip", "torque_primary", "torque_secondary",
            "clamp_primary", "clamp_secondary", "thrust_ratio", "traction_primary",
            "traction_secondary", "efficiency", "band_tension_max", "band_tension_min",
            "gap_max", "gap_total", "power_balance_error")
    if m.sum() < 2:
        out.update({k: None for k in keys + SHIFT_KEYS})
        out.update(dict.fromkeys(SPIRAL_KEYS))
        out.update(dict.fromkeys(DITHER_KEYS))
        out["step_size"] = meta.get("step_size")
        out["warnings"] = run_warnings(meta, None, math.nan, 0)
        out["message"] = result.message or "the run stopped before the steady window"
        return out
    ti = np.flatnonzero(m)
    i0, i1 = ti[0], ti[-1]
    span = float(t[i1] - t[i0])
    d = lambda name: float(result.series(name)[i1] - result.series(name)[i0])  # noqa: E731
    mean = lambda name: d(f"int_{name}") / span  # noqa: E731  exact time mean from integrals
    omega_p, omega_s = mean("omega_p"), mean("omega_s")
    ratio_geo = mean("ratio_geo")
    torque_p = mean("torque_in")
    torque_s = mean("torque_belt_s")  # torque the belt delivers to the secondary
    clamp_p, clamp_s = mean("clamp_p"), mean("clamp_s")
    alpha = meta["half_wedge_angle"]
    r_p, r_s = meta["r_effective"]
    power_in = d("work_in") / span
    power_out = d("int_power_belt_s") / span
    from multibody.kernel.slots import B_TENSION, S_GAP

    gaps = np.clip(result.segment_forces[m][:, :, S_GAP].astype(float), 0.0, None)
    tension = result.band_forces[m][:, :, B_TENSION].astype(float)
    energy_in = d("work_in") + d("work_clamp")
    stored = d("kinetic") + d("potential")
    balance = (energy_in - d("work_out") - d("work_diss") - stored)
    out.update({
        "ratio_geometric": ratio_geo,
        "speed_ratio": omega_p / omega_s if omega_s != 0 else math.inf,
        "slip": 1.0 - ratio_geo * omega_s / omega_p,
        "torque_primary": torque_p,
        "torque_secondary": torque_s,
        "clamp_primary": clamp_p,
        "clamp_secondary": clamp_s,
        "thrust_ratio": clamp_p / clamp_s,
        "traction_primary": torque_p * math.cos(alpha) / (2.0 * clamp_p * r_p),
        "traction_secondary": torque_s * math.cos(alpha) / (2.0 * clamp_s * r_s),
        "efficiency": power_out / power_in if power_in > 0 else None,
        "band_tension_max": float(np.mean(tension.max(axis=1))),
        "band_tension_min": float(np.mean(tension.min(axis=1))),
        "gap_max": float(np.mean(gaps.max(axis=1))),
        "gap_total": float(np.mean(gaps.sum(axis=1))),
        "power_balance_error": balance / d("work_in") if d("work_in") > 0 else None,
        "step_size": meta.get("step_size"),
    })
    out["warnings"] = run_warnings(meta, out["power_balance_error"], slip_drift(result, m),
                                   int(m.sum()))
    out["warnings"] += reduction_warnings(meta, out["traction_primary"],
                                          out["traction_secondary"], out["ratio_geometric"])
    out["warnings"] += end_stop_warnings(result, m)
    out["warnings"] += band_model_warnings(meta)
    out.update(fluctuations(result, w_start, w_end, fluctuation))
    out.update(shift_keys(result, m, out["thrust_ratio"]))
    out.update(spiral_running(result, m))
    out.update(sliding_dither(result, m))
    if result.message:
        out["message"] = result.message
    return out


# spiral running (issue 14): CONTRACT.md's radius excursions and the extra measured Delta
SPIRAL_KEYS = ("radius_excursion_primary", "radius_excursion_secondary", "sheave_delta_primary",
               "sheave_delta_secondary")
# a segment counts as "in the wrap" when a flank point presses into the groove and its pitch
# point is more than this many segment pitch angles (l / R) inside both tangent points (the
# segments at the transitions run in or out of the groove); its running radius is the
# pitch-line radius its flank points in contact imply, not its pitch point's: a segment rocking
# on one flank point (with rigid sheaves near the primary's exit and the secondary's entry its
# pitch point moves radially by 20-30 um) still runs where that flank point runs. Measured
# (0.3 s runs, i = 1, 50 N m): rigid 1.1 um at 8 and 20 kN (within the contact penetration),
# elastic 53 / 51 um at 8 kN, 118 / 118 um at 20 kN; margins of 0.5 and 1 give 10 and 25 %
# less on elastic sheaves (less of the wrap), the same on rigid ones
WRAP_MARGIN_SEGMENTS = 0.25


def flank_contact(result: BeltResult, mask, pulley: int) -> tuple[np.ndarray, np.ndarray]:
    """Over the samples in ``mask``, for each segment and flank point (T, N, 2): whether it
    presses into that pulley's groove, and the running radius of the pitch line it implies,
    sqrt(r^2 - x_f^2) + y_F (r its distance from the centre). The groove is the kernel's
    (multibody.kernel.wedge): reference radius sqrt(D^2 + x_f^2), D = R_g - y_F,
    R_g = R_g0 + x / (2 tan alpha) from the sheave travel, scaled by
    1 - delta_beta(phi_i) / (sin alpha cos alpha) at the flank point's polar angle phi_i on
    elastic sheaves; the tangent-point shift, zero inside the wrap, is left out."""
    meta = result.meta
    par = meta["par"]
    side = "ps"[pulley]
    alpha = meta["half_wedge_angle"]
    fx, fy = par["flank_x"], par["flank_y"]
    pose = result.segment_pose[mask].astype(float)
    x, y, th = pose[..., 0] - (0.0 if pulley == 0 else par["center_distance"]), pose[..., 1], \
        pose[..., 2]
    rg = par[f"rg0_{side}"] + result.series(f"x_{side}")[mask][:, None] / (2.0 * math.tan(alpha))
    dfm = result.extra.get(SHEAVE_SERIES)
    elastic = dfm is not None and len(dfm) == len(result.time) and par.get("sheave_elastic", 0.0)
    if elastic:
        e, a, b = (dfm[mask][:, 3 * pulley + m][:, None] for m in range(3))
    c, s = np.cos(th), np.sin(th)
    touch = np.zeros(x.shape + (2,), dtype=bool)
    radius = np.zeros(x.shape + (2,))
    for k, off in enumerate((fx, -fx)):  # flank point P + a t - y_F u (u = (sin, -cos) outward)
        px, py = x + off * c - fy * s, y + off * s + fy * c
        r = np.hypot(px, py)
        rg_i = rg
        if elastic:  # the groove at the flank point's own polar angle
            rg_i = rg * (1.0 - (e + a * px / r + b * py / r) / (math.sin(alpha) * math.cos(alpha)))
        touch[..., k] = r < np.sqrt((rg_i - fy) ** 2 + fx * fx)
        radius[..., k] = np.sqrt(np.maximum(r * r - fx * fx, 0.0)) + fy
    return touch, radius


def wrap_radius_excursion(result: BeltResult, mask) -> tuple[float, float]:
    """Window mean over the samples in ``mask`` of max - min of the running radius [m] of the
    segments in each wrap (WRAP_MARGIN_SEGMENTS inside the tangent points, a flank point in
    contact): the pitch-line radius its flank points in contact imply (:func:`flank_contact`),
    so a segment rocking on one flank point counts where that point runs; (primary,
    secondary), NaN where no sample has two such segments."""
    from variator.sheave import radius_excursion

    meta = result.meta
    r_run = meta["r_running"]
    cdist = meta["par"]["center_distance"]
    pos = result.segment_pose[mask][:, :, :2].astype(float)
    out = []
    for j in range(2):
        margin = WRAP_MARGIN_SEGMENTS * meta["segment_length"] / r_run[j]
        touch, radius = flank_contact(result, mask, j)
        n_touch = touch.sum(axis=-1)
        with np.errstate(invalid="ignore", divide="ignore"):
            running = (radius * touch).sum(axis=-1) / n_touch
        exc = radius_excursion(pos, j, r_run, cdist, margin, n_touch > 0, radius=running)
        out.append(float(np.nanmean(exc)) if np.isfinite(exc).any() else math.nan)
    return out[0], out[1]


def spiral_running(result: BeltResult, mask) -> dict:
    """The SPIRAL_KEYS over the samples in ``mask``: the radius excursions
    (:func:`wrap_radius_excursion`) and Sattler's Delta = 2 sqrt(a^2 + b^2) of each pulley's
    tilt coordinates (window mean; 0 with rigid sheaves)."""
    meta = result.meta
    if all(k in meta for k in ("r_running", "segment_length", "par", "half_wedge_angle")):
        exc_p, exc_s = wrap_radius_excursion(result, mask)
    else:  # a result without the layout's metadata (a synthetic one): nothing to measure
        exc_p = exc_s = math.nan
    out = {"radius_excursion_primary": exc_p, "radius_excursion_secondary": exc_s}
    dfm = result.extra.get(SHEAVE_SERIES)
    for j, side in enumerate(("primary", "secondary")):
        if dfm is None or len(dfm) != len(result.time):
            out[f"sheave_delta_{side}"] = 0.0
            continue
        a, b = dfm[mask][:, 3 * j + 1], dfm[mask][:, 3 * j + 2]
        out[f"sheave_delta_{side}"] = float(np.mean(2.0 * np.hypot(a, b)))
    return out


# sliding dither (issue 12): summary keys beyond CONTRACT.md's, [m/s]
DITHER_KEYS = ("sliding_dither_primary", "sliding_dither_secondary")
# wrap-angle bins for the dither's reference (the mean sliding speed at each place in the wrap)
DITHER_BINS = 48


def sliding_dither(result: BeltResult, mask) -> dict:
    """RMS over the samples in ``mask`` of the in-wrap segments' tangential sliding speed
    against each pulley (kernel column slide, the flank points' mean) about its mean at the
    same place in the wrap (DITHER_BINS bins of wrap angle) [m/s]: the part of the sliding
    that comes and goes with the segments passing the tangent points, not the steady creep
    profile. Segments count where a flank point presses into the groove, more than one pitch
    angle l / R inside both tangent points.

    Why it is in the summary (docs/reduction.md, "What the excess is"): where this RMS is
    several times the friction velocity, the regularised Coulomb law averages over the dither
    and the mean creep that carries a given traction grows with it. Measured at i = 1, 0.8 x
    the slip limit (8 kN, 1600 rpm), on the secondary: 13 mm/s for the 156-element belt, 38 /
    44 / 48 mm/s at 120 / 100 / 72 segments, and the slip excess follows it; at 0.4 x, 1.2 and
    3.0 mm/s (156 / 72), where the reduced belt agrees. Spectrum: the harmonics of the segment
    passing frequency v / p, none at the contact modes (about 24 kHz). On a driving pulley the
    active arc's sliding moves with the segments' phase and counts too (primary: 22 / 36 mm/s
    at 0.4 x)."""
    from multibody.kernel.slots import S_SLIDE_P, S_WEDGE_P
    from variator.sheave import wrap_positions

    meta = result.meta
    out = dict.fromkeys(DITHER_KEYS, math.nan)
    if not all(k in meta for k in ("r_running", "segment_length", "par")) or mask.sum() < 2:
        return out
    r_run = meta["r_running"]
    cdist = meta["par"]["center_distance"]
    pos = result.segment_pose[mask][:, :, :2].astype(float)
    forces = result.segment_forces[mask]
    for j, key in enumerate(DITHER_KEYS):
        margin = meta["segment_length"] / r_run[j]
        angle, _, inside = wrap_positions(pos, j, r_run, cdist, margin)
        inside &= forces[:, :, S_WEDGE_P + j] > 0.0
        if inside.sum() < 2 * DITHER_BINS:
            continue
        a = angle[inside]
        v = forces[:, :, S_SLIDE_P + j][inside].astype(float)
        edges = np.linspace(a.min(), a.max() + 1e-12, DITHER_BINS + 1)
        b = np.clip(np.searchsorted(edges, a, side="right") - 1, 0, DITHER_BINS - 1)
        count = np.bincount(b, minlength=DITHER_BINS)
        bin_mean = np.bincount(b, weights=v, minlength=DITHER_BINS) / np.maximum(count, 1)
        out[key] = float(np.sqrt(np.mean((v - bin_mean[b]) ** 2)))
    return out


# summary keys beyond CONTRACT.md's: RMS about the mean (paper eq. 34-35, ERRATA: the
# fluctuation) of the clamping forces over the window, and of the circuit pressures and their
# means when the hydraulics is coupled (None otherwise)
EXTRA_KEYS = ("clamp_primary_fluctuation", "clamp_secondary_fluctuation", "p_primary_mean_bar",
              "p_secondary_mean_bar", "p_primary_fluctuation_bar", "p_secondary_fluctuation_bar")


def _of_finite_window(statistic, x) -> float:
    """statistic(x), NaN when x holds a non-finite sample."""
    x = np.asarray(x, dtype=float)
    return statistic(x) if np.isfinite(x).all() else math.nan


def fluctuations(result: BeltResult, start: float, end: float, fluctuation=None) -> dict:
    """The EXTRA_KEYS over the window [start, end].

    ``fluctuation(x) -> float`` is the RMS about the mean (paper eq. 34-35), whose one home is
    :func:`hydraulics.result.fluctuation`; multibody imports no hydraulics, so the front door
    hands it in (pushbelt.simulation.run_case). It is applied only to windows of at least two
    samples; a window holding a non-finite sample (a diverging run) gives NaN, which the front
    door writes as null, whatever the statistic does with such samples (as the summary always
    did). Without it (or with a shorter window) the fluctuation keys are None.
    """
    m = result.window(start, end)
    out = dict.fromkeys(EXTRA_KEYS)
    if fluctuation is not None:
        fluctuation = partial(_of_finite_window, fluctuation)
    if fluctuation is not None and m.sum() >= 2:
        out["clamp_primary_fluctuation"] = fluctuation(result.series("clamp_p")[m])
        out["clamp_secondary_fluctuation"] = fluctuation(result.series("clamp_s")[m])
    t = result.extra.get("hydraulics_time")
    if t is not None:
        mh = (t >= start - 1e-12) & (t <= end + 1e-12)
        if mh.sum() >= 2:
            for side in ("primary", "secondary"):
                p = result.extra[f"hydraulics_p_{side}"][mh] / 1e5  # Pa -> bar at the edge
                out[f"p_{side}_mean_bar"] = float(p.mean())
                if fluctuation is not None:
                    out[f"p_{side}_fluctuation_bar"] = fluctuation(p)
    return out


# summary keys of ratio shifting (issue 14): the geometric ratio at the window's start and end
# and its mean rate d i / d t [1/s] (i = R_s / R_p), from a straight line fitted to the
# recorded ratio over the window; and the thrust ratio F_p / F_s of the ratio-held equilibrium
# the shift starts from (multibody.release: the mean forces over the equilibrium interval
# before the release; a "ratio" run's own window mean)
SHIFT_KEYS = ("ratio_start", "ratio_end", "ratio_rate", "thrust_ratio_equilibrium")


def ratio_fit(time, ratio) -> tuple[float, float, float]:
    """(start, end, slope) of the least-squares straight line through (time, ratio): its
    values at the first and last time and its slope [1/s]; NaN with fewer than 2 samples or a
    non-finite sample."""
    t, r = np.asarray(time, dtype=float), np.asarray(ratio, dtype=float)
    if len(t) < 2 or np.ptp(t) <= 0 or not (np.isfinite(t).all() and np.isfinite(r).all()):
        return math.nan, math.nan, math.nan
    slope, intercept = np.polyfit(t - t[0], r, 1)
    return float(intercept), float(intercept + slope * (t[-1] - t[0])), float(slope)


def shift_keys(result: BeltResult, mask, thrust_ratio) -> dict:
    """The SHIFT_KEYS over the samples in ``mask``; ``thrust_ratio`` is the window's (used
    as the equilibrium of a run without a release)."""
    start, end, rate = ratio_fit(result.time[mask], result.series("ratio_geo")[mask])
    f_p = result.meta.get("force_equilibrium_primary")
    f_s = result.meta.get("force_equilibrium_secondary")
    if f_p is not None and f_s is not None:  # a release: its equilibrium (NaN: not reached)
        eq = f_p / f_s if f_s else math.nan
    else:
        eq = thrust_ratio
    return {"ratio_start": start, "ratio_end": end, "ratio_rate": rate,
            "thrust_ratio_equilibrium": eq}
