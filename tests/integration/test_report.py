"""`pushbelt report` on one short real multibody run, on an analytic sweep, with measured data,
and on folders it must refuse (exit 2, one line, no traceback)."""
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def cli(*argv, cwd):
    return subprocess.run([sys.executable, "-m", "pushbelt", *argv], cwd=cwd, capture_output=True,
                          text=True, env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=600)


@pytest.fixture(scope="module")
def real_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("run")
    out = tmp / "run"
    r = cli("simulate", "--quiet", "--out", str(out), "--set", "solver.end_time=0.05",
            "--set", "solver.steady_window=0.015", "--set", "operating.load_ramp_start=0.005",
            "--set", "operating.load_ramp_duration=0.025", cwd=tmp)
    assert r.returncode == 0, r.stderr
    return out


def test_report_of_a_real_run(real_run, tmp_path):
    csv = tmp_path / "rig.csv"
    csv.write_text("time_s,slip_pct,clamp_secondary_N\n0.01,0.2,8000\n0.03,0.6,8010\n"
                   "0.05,0.9,7990\n")
    r = cli("report", str(real_run), "--measured", str(csv), "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    report = real_run / "report"
    assert Path(out["report"]) == report / "report.md"
    assert len(out["figures"]) == 12 and "frame_strip.png" in out["figures"]
    for name in out["figures"]:
        assert (report / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = json.loads((real_run / "summary.json").read_text())
    v = out["values"]
    # the same window means as the run's own summary (an independent implementation)
    for key in ("slip", "speed_ratio", "traction_secondary", "thrust_ratio", "gap_total"):
        assert v[key] == pytest.approx(summary[key], rel=1e-4, abs=1e-9), key
    assert out["regime"] == "micro"
    assert v["gross_share_primary"] < 0.95 and v["gross_share_secondary"] < 0.95
    # the strand tensions lie inside the band tension range of the summary
    assert summary["band_tension_min"] - 1 <= v["tension_primary_exit"] <= v["tension_primary_entry"] \
        <= summary["band_tension_max"] + 1
    # the pushing strand (lower, primary -> secondary) carries the compression under drive
    assert v["compression_strand_a"] > 5 * v["compression_strand_b"]
    text = (report / "report.md").read_text()
    assert "| speed ratio w_p / w_s |" in text and "| band tension, primary entry |" in text
    assert "rig.csv" in text and "not drawn" not in text


def test_report_of_an_analytic_sweep(tmp_path):
    sweep = tmp_path / "sweep"
    r = cli("traction-curve", "--model", "analytic", "--ratio", "1", "--ratio", "2.6",
            "--speed-rpm", "1600", "--load-fractions", "0.2:1.2:6", "--out", str(sweep),
            "--workers", "1", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    m = tmp_path / "points.csv"
    m.write_text("load_torque_Nm,efficiency_pct,efficiency_err_pct,slip,traction_coefficient\n"
                 "40,88,2,0.004,0.03\n80,90,2,0.01,0.07\n")
    r = cli("report", str(sweep), "--measured", str(m), "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert {"traction_ratios.png", "slip_torque.png", "efficiency_load.png"} <= set(out["figures"])
    assert "traction_speeds.png" not in out["figures"]  # one speed: no Fig. 11
    text = (sweep / "report" / "report.md").read_text()
    # the sweep's slip-limit torque is the analytic 2 mu F R / cos(alpha), to the load step
    from variator.geometry import geometry

    for ratio in (1.0, 2.6):
        rs = float(geometry(ratio, 0.26, 0.858).r_secondary[0])
        t_max = 2 * 0.15 * 8000 * rs / math.cos(math.radians(13))
        row = next(line for line in text.splitlines() if line.startswith(f"| i = {ratio:g},"))
        cells = [c.strip() for c in row.split("|")]
        assert float(cells[2]) == pytest.approx(t_max, rel=1e-3)
    assert "Figs. 22-23 are not drawn" in text and "column thrust_ratio has no values" in text


def test_report_refuses_bad_folders_with_status_2(tmp_path):
    (tmp_path / "empty").mkdir()
    bad = tmp_path / "bad"
    bad.mkdir()
    np.savez(bad / "results.npz", time=np.zeros(3))
    trunc = tmp_path / "trunc"
    trunc.mkdir()
    (trunc / "results.npz").write_bytes(b"PK\x03\x04 not really")
    for folder, word in ((tmp_path / "nowhere", "no such folder"), (tmp_path / "empty", "neither"),
                         (bad, "lacks the arrays"), (trunc, "truncated")):
        r = cli("report", str(folder), cwd=tmp_path)
        assert r.returncode == 2, (folder, r.stderr)
        assert word in r.stderr and "Traceback" not in r.stderr
        assert len(r.stderr.strip().splitlines()) == 1
    r = cli("report", str(tmp_path / "empty"), "--measured", "x.csv", cwd=tmp_path)
    assert r.returncode == 2
