"""A short run of the flowing band (belt.band_model = "flow") on the physical belt: it runs at
its own step without band nodes, closes its energy balance, records one band point per saddle
and says in its summary that it is experimental."""
import math

import numpy as np
import pytest

from multibody.simulate import FLOW_STEP_SHARE, flow_band_step_limit, prepare, run_step
from pushbelt.bind import belt_inputs
from pushbelt.case import load_case
from multibody.result import summarize
from pushbelt.simulation import simulate

RUN = ["belt.band_model=flow", "solver.end_time=0.03", "operating.load_ramp_start=0.0",
       "operating.load_ramp_duration=0.01", "solver.steady_window=0.01"]


@pytest.fixture(scope="module")
def run():
    case = load_case(overrides=RUN + [f"belt.n_elements={load_case().physical_elements}"])
    result = simulate(case)
    return case, result, summarize(result, result.meta["wall_time"])


def test_it_runs_at_its_share_of_the_segments_step(run):
    """No band nodes: "auto" is FLOW_STEP_SHARE of the segment-on-its-spans limit, rounded to
    whole steps per sample: 1.7 x the step the band nodes take at 156 segments."""
    case, result, _ = run
    params = prepare(belt_inputs(case))[0]
    h = result.meta["step_size"]
    assert h <= FLOW_STEP_SHARE * flow_band_step_limit(params) * (1 + 1e-12)
    assert h > 0.9 * FLOW_STEP_SHARE * flow_band_step_limit(params)
    nodes = load_case(overrides=RUN[1:] + [f"belt.n_elements={params.n_segments}"])
    assert h > 1.5 * run_step(belt_inputs(nodes))[0]
    assert result.meta["band_model"] == "flow" and result.status == "complete"


def test_its_energy_balance_closes_and_it_says_it_is_experimental(run):
    """Power balance within 0.5 % (the material's flow and the friction's work booked), and
    the summary's warnings name the mode and its measured distance from the band nodes."""
    _, _, s = run
    assert abs(s["power_balance_error"]) < 5e-3
    assert any("band_model" in w and "experimental" in w for w in s["warnings"])
    assert 0.0 < s["band_tension_min"] < s["band_tension_max"]


def test_its_band_points_are_the_saddle_points(run):
    """One band row per segment; each recorded band point sits h_b above its segment's pitch
    point, outward (the saddle point the band runs through)."""
    case, result, _ = run
    params = prepare(belt_inputs(case))[0]
    pose = result.segment_pose[-1].astype(float)
    band = result.band_position[-1].astype(float)
    assert band.shape == (params.n_segments, 2)
    offset = band - pose[:, :2]
    outward = np.column_stack([np.sin(pose[:, 2]), -np.cos(pose[:, 2])])
    assert np.allclose(np.einsum("ij,ij->i", offset, outward), params.band_height, atol=1e-6)
    assert np.abs(np.einsum("ij,ij->i", offset, outward[:, ::-1] * [-1, 1])).max() < 1e-6
    assert math.isfinite(float(result.band_forces[-1][:, 0].mean()))
