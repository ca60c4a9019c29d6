"""The shift figures (postproc.shifting) on synthetic sweep tables: the points they read, the
CMM line they draw in, and the sweep report drawing each figure only when the sweep has its
axes."""
import math
from pathlib import Path

import numpy as np
import pytest

from postproc import report as REPORT
from postproc import shifting as SH
from postproc.comparison import AnalyticReference
from postproc.loading import SweepResults
from variator.shifting import cmm_delta, ratio_rate

BASE = {"variator": {"friction": 0.15, "half_wedge_angle_deg": 13.0, "center_distance": 0.26,
                     "belt_length": 0.858},
        "operating": {"input_speed_rpm": 1600.0, "ratio": 1.0, "clamp_secondary": 8000.0}}


def shift_rows(with_delta=False):
    """A force-step sweep over two speeds whose rates follow the CMM law at half its size."""
    rows, n = [], 0
    for speed in (800.0, 3000.0):
        for step in (-0.1, 0.0, 0.1, 0.3):
            x = math.log(1 + step)
            rate = 0.5 * ratio_rate(speed * math.pi / 30, 1e-3, math.radians(13), 1.0, x, 0.26,
                                    0.858)
            n += 1
            row = {"point_id": f"p{n}", "status": "complete",
                   "operating.input_speed_rpm": speed, "operating.primary_force_step": step,
                   "thrust_ratio": 1.1 * (1 + step), "thrust_ratio_equilibrium": 1.1,
                   "ratio_rate": rate, "ratio_geometric": 1.0, "traction_secondary": 0.05}
            if with_delta:
                row["sheave_delta_primary"] = 1e-3
            rows.append(row)
    return rows


def test_shift_points_are_the_log_imbalance_and_the_rate_per_speed():
    pts = SH.shift_points(shift_rows())
    assert sorted(pts) == [800.0, 3000.0]
    x = [p[0] for p in pts[800.0]]
    assert x == pytest.approx(sorted(math.log(1 + s) for s in (-0.1, 0.0, 0.1, 0.3)))
    # a table without the speed column: the base case's speed
    rows = [{k: v for k, v in r.items() if k != "operating.input_speed_rpm"}
            for r in shift_rows()[:4]]
    assert list(SH.shift_points(rows, 1234.0)) == [1234.0]


def test_cmm_line_takes_the_models_delta_when_the_table_has_it():
    rate, delta, source = SH.cmm_line(1600.0, [0.1], BASE, shift_rows(with_delta=True))
    assert delta == 1e-3 and "model" in source
    rate_rig, delta_rig, source_rig = SH.cmm_line(1600.0, [0.1], BASE, shift_rows())
    assert delta_rig == pytest.approx(float(cmm_delta(8000.0))) and "rig" in source_rig
    assert rate[0] == pytest.approx(rate_rig[0] * delta / delta_rig) and rate[0] < 0


def test_the_sweep_report_draws_the_shift_figures_only_with_their_axes(tmp_path):
    rows = shift_rows()
    sweep = SweepResults(path=tmp_path, rows=rows, columns=list(rows[0]), case=BASE)
    out = REPORT.write_sweep_report(sweep, tmp_path / "r")
    assert "shift_rate_map.png" in out["figures"]
    assert "thrust_ratio_equilibrium.png" not in out["figures"]  # no load axis
    # a load sweep at i = 0.8, 1 and 2 (and one at 2.6, left out) with the analytic curves
    load_rows = []
    for ratio in (0.8, 1.0, 2.0, 2.6):
        for load in (10.0, 50.0, 90.0):
            load_rows.append({"point_id": f"q{ratio}-{load}", "status": "complete",
                              "operating.ratio": ratio, "operating.load_torque": load,
                              "traction_secondary": load / 1000, "thrust_ratio": 1.0,
                              "thrust_ratio_equilibrium": 1.0 + load / 500, "slip": 0.01,
                              "torque_secondary": load})
    assert sorted(SH.equilibrium_points(load_rows)) == [0.8, 1.0, 2.0]
    seen = []

    def reference(row):
        seen.append(row["operating.load_torque"])
        return AnalyticReference(values={"traction_secondary": row["operating.load_torque"] / 900,
                                         "thrust_ratio": 1.1}, forces=None)

    sweep = SweepResults(path=tmp_path, rows=load_rows, columns=list(load_rows[0]), case=BASE)
    out = REPORT.write_sweep_report(sweep, tmp_path / "q", reference)
    assert "thrust_ratio_equilibrium.png" in out["figures"]
    assert "shift_rate_map.png" not in out["figures"]
    assert max(seen) == pytest.approx(90.0) and min(seen) == 0.0
    assert "Equilibrium thrust ratio vs traction coefficient: not drawn" not in Path(
        out["report"]).read_text()


def test_ratio_time_figure_is_drawn(tmp_path):
    t = np.linspace(0, 0.4, 401)
    SH.plot_ratio_time(t, 1 - 0.01 * t, tmp_path / "r.png", window=(0.24, 0.4),
                       fit=(1 - 0.0024, 1 - 0.004), release_time=0.17)
    assert (tmp_path / "r.png").stat().st_size > 1000


def test_the_shift_map_sets_the_rate_less_the_equilibrium_drift_beside_the_law():
    """The point released at the equilibrium (imbalance 0) carries the drift the reading of
    the equilibrium leaves; it is taken off every point of that speed, and only where present."""
    x, y, corrected = SH.less_equilibrium_drift([(-0.1, 0.03), (0.0, 0.01), (0.1, -0.01)])
    assert corrected and y == pytest.approx([0.02, 0.0, -0.02])
    x, y, corrected = SH.less_equilibrium_drift([(0.1, -0.01), (0.3, -0.05)])
    assert not corrected and y == pytest.approx([-0.01, -0.05])
