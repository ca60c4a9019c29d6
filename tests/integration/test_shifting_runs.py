"""Short runs of the primary control modes (issue 14): a "force" release at the measured
equilibrium resumes bit for bit from checkpoints taken before and after the release, and its
summary carries the equilibrium it stepped from; "hydraulic" control hands the spool to the
schedule at the release (spool A: the primary pressure and force rise, the ratio falls).

Milliseconds of simulated time on the 60-segment default belt; the shift rates themselves are
the slow tests' (tests/integration/test_shifting_slow.py)."""
import math

import numpy as np
import pytest

from pushbelt.case import dump_case, load_case
from pushbelt.simulation import simulate

ARRAYS = ("time", "scalars", "segment_pose", "segment_velocity", "segment_forces",
          "band_position", "band_forces")
FORCE = ["solver.end_time=0.006", "solver.steady_window=0.002", "operating.load_ramp_start=0",
         "operating.load_ramp_duration=0.002", "solver.sample_period=1e-4",
         'operating.primary_control="force"', "operating.equilibrium_interval=0.001",
         "operating.primary_force_step=0.2"]


def test_force_release_resumes_bit_for_bit_and_reports_its_equilibrium():
    from multibody.checkpoint import Checkpointer, decode
    from multibody.result import summarize

    case = load_case(None, FORCE)
    written = []
    full = simulate(case, checkpoint=Checkpointer(
        "unused", dump_case(case, comments=False), every_steps=3600,
        write_bytes=lambda path, data: written.append(data)))
    times = [decode(w).time for w in written]
    # one checkpoint inside the equilibrium interval (2-3 ms), one after the release
    assert any(0.002 < t < 0.003 for t in times) and any(t > 0.003 for t in times), times
    meta = full.meta
    assert meta["release_time"] == pytest.approx(0.003)
    f_eq, f_set = meta["force_equilibrium_primary"], meta["clamp_primary_set"]
    assert f_set == pytest.approx(1.2 * f_eq)
    # after the release the applied primary force is the set one, before it the controller's
    clamp = full.series("clamp_p")
    after = full.time >= meta["release_time"]
    assert np.all(clamp[after] == f_set) and not np.any(clamp[~after] == f_set)
    # the equilibrium is the mean held force of the interval (to the samples' resolution)
    held = (full.time > 0.002) & (full.time < 0.003)
    assert f_eq == pytest.approx(clamp[held].mean(), rel=0.02)
    s = summarize(full, 1.0)
    assert s["thrust_ratio_equilibrium"] == pytest.approx(f_eq / meta[
        "force_equilibrium_secondary"])
    assert s["clamp_primary"] == pytest.approx(f_set) and s["ratio_end"] < s["ratio_start"] + 1e-3
    for data in written:
        resumed = simulate(case, resume=decode(data))
        for name in ARRAYS:
            assert np.array_equal(getattr(resumed, name), getattr(full, name)), name
        assert resumed.meta["clamp_primary_set"] == f_set


def test_hydraulic_control_hands_the_spool_to_the_schedule_at_the_release():
    case = load_case(None, [
        "solver.end_time=0.008", "solver.steady_window=0.003", "operating.load_ramp_start=0",
        "operating.load_ramp_duration=0.002", "solver.sample_period=1e-4",
        "hydraulics.enabled=true", 'operating.primary_control="hydraulic"',
        "operating.equilibrium_interval=0.001",
        'hydraulics.schedule=[{time = 0.0, spool = "A"}]'])
    result = simulate(case)
    from multibody.result import summarize

    s = summarize(result, 1.0)
    t_log = result.extra["hydraulics_time"]
    spool = result.extra["hydraulics_spool"]
    release = result.meta["release_time"]
    assert release == pytest.approx(0.003)
    assert np.all(np.abs(spool[t_log < release - 1e-6]) < 1.0)  # the controller's opening
    # towards A (supply edge) at the valve's switching rate from where the controller left it
    after = t_log >= release
    x0 = spool[after][0]
    rate = 1.0 / case.hydraulics.spool_switch_time
    expected = np.minimum(x0 + rate * (t_log[after] - t_log[after][0]), 1.0)
    assert spool[after] == pytest.approx(expected, abs=rate * 2.1e-5)  # a coupling interval
    assert s["thrust_ratio"] > 1.1 * s["thrust_ratio_equilibrium"]  # the primary fills
    assert s["ratio_rate"] < 0.0 and math.isfinite(s["ratio_start"])
