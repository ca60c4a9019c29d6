"""Elastic sheaves in whole runs (issue 14's must-holds for spiral running).

The default suite runs one short no-load elastic run; the excursion range and its growth with
the clamping force, the power balance and the slip limit are slow (python -m pytest -m slow;
0.3-0.4 s runs of the default 60-segment belt at i = 1, 1600 rpm).
"""
import math

import numpy as np
import pytest

from multibody.result import summarize
from pushbelt.case import load_case
from pushbelt.simulation import simulate

ELASTIC = 'pulleys.sheave_deformation="elastic"'


def _run(overrides):
    case = load_case(overrides=list(overrides))
    result = simulate(case)
    return case, result, summarize(result, result.meta["wall_time"])


def _slip_limit(case):
    """2 mu F_s R_s / cos(alpha) on the secondary (ERRATA eq. 22)."""
    from pushbelt.bind import secondary_radius

    v = case.variator
    return (2.0 * v.friction * case.operating.clamp_secondary * secondary_radius(case)
            / math.cos(v.half_wedge_angle))


def test_elastic_no_load_speed_ratio_is_the_geometric_ratio():
    """No load, elastic sheaves: the speed ratio stays within 0.5 % of the geometric one and
    the clamping tilts both grooves (Delta of the order of the linear law's 0.4 mrad at 8 kN),
    the belt running on a spiral (the power balance of a no-load run is relative to a tiny
    input power: the loaded runs check it)."""
    case, result, s = _run(["solver.end_time=0.04", "solver.steady_window=0.025",
                            "operating.load_torque=0", "operating.load_ramp_start=0",
                            "operating.load_ramp_duration=0.005", ELASTIC])
    assert s["status"] == "complete"
    assert s["speed_ratio"] == pytest.approx(s["ratio_geometric"], rel=5e-3)
    for side in ("primary", "secondary"):
        assert 0.2e-3 < s[f"sheave_delta_{side}"] < 0.8e-3
        assert s[f"radius_excursion_{side}"] > 1e-5
    dfm = result.extra["sheave_deformation"]
    assert dfm.shape == (len(result.time), 6) and np.isfinite(dfm).all()
    assert np.all(dfm[:, [0, 3]] == 0.0)  # the opening is held (compliance 0 by default)


@pytest.mark.slow
def test_spiral_running_excursion_in_range_and_growing_with_clamping():
    """0.3 s runs at 50 N m: the radius excursion lies in 0.03-0.5 mm on each wrap at 8, 12 and
    20 kN and grows with the clamping force; the power balance closes within 0.5 %; rigid
    sheaves at 8 kN run on circles (excursion within the contact penetration, a few microns)."""
    exc = {}
    for fs in (8000, 12000, 20000):
        _, _, s = _run(["solver.end_time=0.3", f"operating.clamp_secondary={fs}", ELASTIC])
        # a reduced belt on elastic sheaves says so (multibody.result.reduction_warnings)
        others = [w for w in s["warnings"] if "on elastic sheaves" not in w]
        assert s["status"] == "complete" and not others, s["warnings"]
        assert len(s["warnings"]) == 1
        assert abs(s["power_balance_error"]) < 5e-3
        exc[fs] = (s["radius_excursion_primary"], s["radius_excursion_secondary"])
        for value in exc[fs]:
            assert 3e-5 <= value <= 5e-4, (fs, exc[fs])
    for j in range(2):
        assert exc[8000][j] < exc[12000][j] < exc[20000][j], exc
    _, _, rigid = _run(["solver.end_time=0.3"])
    for side in ("primary", "secondary"):
        assert rigid[f"radius_excursion_{side}"] < 5e-6
        assert rigid[f"sheave_delta_{side}"] == 0.0


@pytest.mark.slow
def test_elastic_load_ramp_finds_the_slip_limit():
    """A slow ramp to 1.3 x on elastic sheaves: the largest torque transmitted (5 ms means)
    lies within 15 % of 2 mu F R / cos(alpha), as with rigid sheaves."""
    case = load_case()
    torque = 1.3 * _slip_limit(case)
    case, result, _ = _run(["solver.end_time=0.4", "solver.steady_window=0.02",
                            f"operating.load_torque={torque}", "operating.load_ramp_start=0.01",
                            "operating.load_ramp_duration=0.36", ELASTIC,
                            "belt.reduced_belt_limits=warn"])  # a reduced belt at overload
    t = result.time
    w = 50
    integral = result.series("int_torque_belt_s")
    transmitted = (integral[w:] - integral[:-w]) / (t[w:] - t[:-w])
    assert transmitted.max() == pytest.approx(_slip_limit(case), rel=0.15)


def test_elastic_run_resumes_bit_for_bit_in_process():
    """The deformation coordinates are part of the checkpoint (Exudyn's state) and of the
    recorder's arrays: an elastic run resumed halfway gives the same arrays and series."""
    from multibody.checkpoint import Checkpointer, decode
    from pushbelt.case import dump_case

    case = load_case(None, ["solver.end_time=0.002", "solver.steady_window=0.001",
                            "operating.load_ramp_start=0", "operating.load_ramp_duration=0.001",
                            "solver.sample_period=1e-4", ELASTIC])
    written = []
    full = simulate(case, checkpoint=Checkpointer(
        "unused", dump_case(case, comments=False), every_steps=1500,
        write_bytes=lambda path, data: written.append(data)))
    assert written
    resumed = simulate(case, resume=decode(written[0]))
    for name in ("time", "scalars", "segment_pose", "segment_forces", "band_forces"):
        assert np.array_equal(getattr(resumed, name), getattr(full, name)), name
    dfm = full.extra["sheave_deformation"]
    assert np.array_equal(resumed.extra["sheave_deformation"], dfm) and np.abs(dfm).max() > 0
