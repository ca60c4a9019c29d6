"""Post-processing on synthetic multibody results whose answers are known by construction: a rigid
belt on the open-belt path with a prescribed slip on the secondary, gaps only in the upper
strand, and a band tension that follows the capstan law (ERRATA 20-21) over the active arcs."""
import json
import math

import numpy as np
import pytest

from postproc.analysis import analyse_run
from postproc.loading import SCALAR_NAMES, SEGMENT_FORCE_NAMES, load_run
from postproc.path import REGIONS, BeltPath

R_P, R_S, C = 0.05, 0.075, 0.26
ALPHA = math.radians(13.0)
V = 9.0                       # belt speed [m/s]
SLIP = 0.02                   # prescribed slip, all of it on the secondary
N, NB, T = 60, 120, 41
GAP = 40e-6                   # each gap in the upper strand [m]
MU_B, T_A, CENT = 0.09, 1500.0, 60.0   # band friction, strand-a tension, m' v^2
Q_A = 500.0                   # pushing force in the lower strand


def tension_at(path, s):
    """Capstan: the secondary wrap rises over its last beta_p (idle arc at the entry), the
    primary wrap falls over all of it; strands constant (as variator.tension at i > 1)."""
    b = path.boundaries()
    bp, bs = path.wrap_primary, path.wrap_secondary
    t_b = CENT + (T_A - CENT) * math.exp(MU_B * bp)
    out = np.full_like(s, T_A)
    m = (s >= b["secondary"][0]) & (s < b["secondary"][1])
    th = (s[m] - b["secondary"][0]) / R_S
    out[m] = CENT + (T_A - CENT) * np.exp(MU_B * np.maximum(th - (bs - bp), 0.0))
    m = (s >= b["strand_b"][0]) & (s < b["strand_b"][1])
    out[m] = t_b
    m = s >= b["primary"][0]
    th = (s[m] - b["primary"][0]) / R_P
    out[m] = CENT + (t_b - CENT) * np.exp(-MU_B * th)
    return out


def tangent(path, s):
    """Unit tangent (direction of travel) and curvature radius at s (inf on the strands)."""
    x0, y0 = path.point(s - 1e-6)
    x1, y1 = path.point(s + 1e-6)
    d = np.hypot(x1 - x0, y1 - y0)
    return (x1 - x0) / d, (y1 - y0) / d


def write_synthetic_run(folder, fmt_names=None, extra=None):
    from pushbelt.store import atomic_write_npz

    path = BeltPath(R_P, R_S, C)
    L = path.length
    time = np.linspace(0.0, 0.04, T)
    omega_p = V / R_P
    omega_s = V * (1.0 - SLIP) / R_S
    pose = np.zeros((T, N, 3))
    vel = np.zeros((T, N, 3))
    seg = np.zeros((T, N, len(SEGMENT_FORCE_NAMES)))
    band_pos = np.zeros((T, NB, 2))
    band_f = np.zeros((T, NB, 4))
    b = path.boundaries()
    for i, t in enumerate(time):
        s = np.mod((np.arange(N) + 0.5) * L / N + V * t, L)
        x, y = path.point(s)
        tx, ty = tangent(path, s)
        pose[i, :, 0], pose[i, :, 1], pose[i, :, 2] = x, y, np.arctan2(ty, tx)
        vel[i, :, 0], vel[i, :, 1] = V * tx, V * ty
        in_p = s >= b["primary"][0]
        in_s = (s >= b["secondary"][0]) & (s < b["secondary"][1])
        vel[i, :, 2] = np.where(in_p, V / R_P, np.where(in_s, V / R_S, 0.0))
        s_mid = np.mod(s + 0.5 * L / N, L)
        col = {n: k for k, n in enumerate(SEGMENT_FORCE_NAMES)}
        upper = (s_mid >= b["strand_b"][0] + 0.5 * L / N) & (s_mid < b["strand_b"][1] - 0.5 * L / N)
        seg[i, :, col["gap"]] = np.where(upper, GAP, -1e-6)   # pushing pairs: small penetration
        lower = s_mid < b["strand_a"][1]
        seg[i, :, col["face_rock"]] = np.where(lower, Q_A, 0.0)
        seg[i, :, col["wedge_p"]] = np.where(in_p, 900.0, 0.0)
        seg[i, :, col["wedge_s"]] = np.where(in_s, 700.0, 0.0)
        seg[i, :, col["slide_s"]] = np.where(in_s, V - omega_s * R_S, 0.0)   # = V SLIP
        sb = np.mod((np.arange(NB) + 0.5) * L / NB + V * t, L)
        band_pos[i, :, 0], band_pos[i, :, 1] = path.point(sb)
        band_f[i, :, 0] = tension_at(path, np.mod(sb + 0.5 * L / NB, L))
    scal = {n: np.zeros(T) for n in (*SCALAR_NAMES, "torque_out")}
    scal["omega_p"][:] = omega_p
    scal["omega_s"][:] = omega_s
    scal["ratio_geo"][:] = R_S / R_P
    scal["torque_belt_s"][:] = 40.0
    scal["torque_out"][:] = 40.0
    scal["torque_in"][:] = 40.0 * R_P / R_S
    scal["clamp_s"][:] = 6000.0
    scal["clamp_p"][:] = 7200.0
    names = list(scal)
    case_toml = ("[variator]\ncenter_distance = 0.26\nbelt_length = 0.86\n[contact]\n"
                 "friction_velocity = 0.01\n[belt]\nflank_half_height = 0.003\n[operating]\n"
                 "load_ramp_start = 0.0\nratio = 1.5\n")
    meta = {"case_toml": case_toml, "status": "complete",
            "run": {"r_running": [R_P, R_S], "r_effective": [R_P, R_S],
                    "wraps": [path.wrap_primary, path.wrap_secondary],
                    "half_wedge_angle": ALPHA, "friction": 0.15, "window_start": 0.02,
                    "window_end": 0.04, "segment_length": L / N}}
    arrays = {"time": time, "scalars": np.stack([scal[n] for n in names], axis=1),
              "segment_pose": pose.astype(np.float32), "segment_velocity": vel.astype(np.float32),
              "segment_forces": seg.astype(np.float32), "band_position": band_pos.astype(np.float32),
              "band_forces": band_f.astype(np.float32),
              "scalar_names": np.array(fmt_names or names),
              "segment_force_names": np.array(SEGMENT_FORCE_NAMES),
              "band_force_names": np.array(["tension", "saddle_normal", "saddle_friction", "slide"]),
              **(extra or {})}
    atomic_write_npz(folder / "results.npz", arrays, metadata=meta)
    (folder / "summary.json").write_text(json.dumps({"status": "complete", "slip": SLIP}))
    return path


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    folder = tmp_path_factory.mktemp("synthetic")
    path = write_synthetic_run(folder)
    return path, analyse_run(load_run(folder))


def test_global_slip_and_speed_ratio_are_the_prescribed_ones(synthetic):
    _, an = synthetic
    assert an.values["slip"] == pytest.approx(SLIP, rel=1e-9)
    assert an.values["speed_ratio"] == pytest.approx((R_S / R_P) / (1 - SLIP), rel=1e-9)
    assert an.slip_steady.drift == pytest.approx(0.0, abs=1e-12)
    # only slip loses power here: eta = 1 - s (eq. 23)
    assert an.values["efficiency"] == pytest.approx(1 - SLIP, rel=1e-9)


def test_the_whole_secondary_wrap_slides_grossly_and_none_of_the_primary(synthetic):
    _, an = synthetic
    assert V * SLIP > an.sliding["secondary"].threshold
    assert an.values["gross_share_secondary"] == pytest.approx(1.0)
    assert an.values["gross_share_primary"] == pytest.approx(0.0)
    assert an.regime.name == "macro" and "secondary" in an.regime.reason
    mean = an.sliding["secondary"].mean
    assert np.nanmax(np.abs(mean - V * SLIP)) < 1e-5


def test_spin_point_follows_the_element_speed(synthetic):
    """v = omega (R + x cos a) at the spin point (ERRATA 7-10): on the secondary
    x = R_s s / (1 - s) / cos(alpha), on the primary (no slip) 0."""
    _, an = synthetic
    expected = R_S * SLIP / (1 - SLIP) / math.cos(ALPHA)
    assert an.flank["secondary"].spin_point == pytest.approx(expected, rel=2e-3)
    assert abs(an.flank["primary"].spin_point) < 2e-6
    # sliding across the band is linear with slope -omega cos(alpha) and vanishes at the spin point
    f = an.flank["secondary"]
    slope = np.polyfit(f.x, f.uniform, 1)[0]
    assert slope == pytest.approx(-V * (1 - SLIP) / R_S * math.cos(ALPHA), rel=1e-3)


def test_gaps_collect_where_they_were_put(synthetic):
    path, an = synthetic
    g = an.gaps
    assert g.share("strand_b") == pytest.approx(1.0)
    for region in REGIONS:
        if region != "strand_b":
            assert g.region_total[region] == 0.0
    # about strand length / pitch gaps of GAP each (less the two trimmed at the ends)
    pairs = g.region_total["strand_b"] / GAP
    assert abs(pairs - (path.strand_length / (path.length / N) - 1)) < 1.0
    lo, hi = path.boundaries()["strand_b"]
    inner = (g.s_centres > lo + 0.03) & (g.s_centres < hi - 0.03)
    assert np.allclose(g.mean_gap[inner], GAP, rtol=1e-5)


def test_band_tension_follows_the_capstan_profile(synthetic):
    path, an = synthetic
    prof = an.tension_wrap["secondary"]
    exact = tension_at(path, path.boundaries()["secondary"][0] + R_S * prof.angle)
    ok = np.isfinite(prof.mean)
    assert ok.sum() > 0.8 * ok.size
    assert np.max(np.abs(prof.mean[ok] - exact[ok]) / exact[ok]) < 0.015
    ends = an.values
    t_b = CENT + (T_A - CENT) * math.exp(MU_B * path.wrap_primary)
    assert ends["tension_secondary_entry"] == pytest.approx(T_A, rel=1e-6)
    assert ends["tension_secondary_exit"] == pytest.approx(t_b, rel=1e-6)
    assert ends["compression_strand_a"] == pytest.approx(Q_A, rel=1e-6)
    assert ends["compression_strand_b"] == 0.0


def test_traction_and_thrust_ratio_from_eq_22(synthetic):
    _, an = synthetic
    assert an.values["traction_secondary"] == pytest.approx(
        40.0 * math.cos(ALPHA) / (2 * 6000.0 * R_S), rel=1e-9)
    assert an.values["thrust_ratio"] == pytest.approx(1.2)
    assert an.fluctuation["clamping force F_s"][0] == pytest.approx(0.0, abs=1e-9)


def test_report_of_the_synthetic_run_draws_every_figure(tmp_path):
    from postproc.comparison import AnalyticPoint, analytic_reference
    from postproc.report import write_run_report

    write_synthetic_run(tmp_path)
    ref = analytic_reference(AnalyticPoint(
        ratio=1.5, center_distance=C, belt_length=0.86, omega_primary=V / R_P, load_torque=40.0,
        clamp_secondary=6000.0, half_wedge_angle=ALPHA, friction=0.15, band_friction=MU_B,
        band_mass_per_length=0.05, band_radial_offset=0.0016))
    out = write_run_report(load_run(tmp_path), tmp_path / "report", ref)
    assert len(out["figures"]) == 12 and "frame_strip.png" in out["figures"]
    text = (tmp_path / "report" / "report.md").read_text()
    assert "macro-slip" in text and "| speed ratio" in text and "not drawn" not in text
