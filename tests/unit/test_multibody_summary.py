"""The fluctuation keys of the multibody summary (paper eq. 34-35, the RMS about the mean over
the steady window): the statistic is handed in by the front door (its one home is
hydraulics.result.fluctuation; multibody imports no hydraulics)."""
import math

import numpy as np
import pytest

from hydraulics.result import fluctuation
from multibody.result import (EXTRA_KEYS, SCALARS, BeltResult, end_stop_warnings,
                              fluctuations, ratio_range_warnings)


def result_with(clamp_p, clamp_s, extra=None):
    t = np.linspace(0.0, 0.01, clamp_p.size)
    scalars = np.zeros((t.size, len(SCALARS)))
    scalars[:, SCALARS.index("clamp_p")] = clamp_p
    scalars[:, SCALARS.index("clamp_s")] = clamp_s
    empty = np.zeros((t.size, 0, 3))
    return BeltResult(t, scalars, empty, empty, empty, empty[..., :2], empty[..., :1],
                      extra=extra or {})


def test_the_fluctuation_keys_are_the_rms_about_the_mean_of_the_window():
    t = np.linspace(0.0, 0.01, 1001)
    clamp_p = 9000.0 + 40.0 * np.sin(2 * math.pi * 500 * t)   # five periods
    p = 20e5 + 0.3e5 * np.sign(np.sin(2 * math.pi * 500 * t))
    res = result_with(clamp_p, np.full_like(t, 8000.0),
                      {"hydraulics_time": t, "hydraulics_p_primary": p,
                       "hydraulics_p_secondary": 2 * p})
    out = fluctuations(res, 0.0, 0.01, fluctuation)
    assert list(out) == list(EXTRA_KEYS)
    assert out["clamp_primary_fluctuation"] == pytest.approx(40.0 / math.sqrt(2), rel=1e-3)
    assert out["clamp_secondary_fluctuation"] == 0.0
    assert out["p_primary_mean_bar"] == pytest.approx(20.0, abs=1e-3)
    assert out["p_secondary_fluctuation_bar"] == pytest.approx(0.6, rel=1e-2)


def test_without_the_statistic_or_a_window_the_fluctuation_keys_are_none():
    t = np.linspace(0.0, 0.01, 11)
    res = result_with(np.full_like(t, 9e3), np.full_like(t, 8e3))
    assert all(v is None for v in fluctuations(res, 0.0, 0.01).values())
    assert all(v is None for v in fluctuations(res, 0.02, 0.03, fluctuation).values())
    # a NaN in the window stays NaN (the front door writes it as null), as before
    clamp = np.full_like(t, 9e3)
    clamp[-1] = np.nan
    assert math.isnan(fluctuations(result_with(clamp, clamp), 0.0, 0.01,
                                   fluctuation)["clamp_primary_fluctuation"])


def test_a_ratio_that_leaves_the_variator_range_is_a_warning():
    """A shift that ran past the end of the ratio range (without the model's end stops) is not a
    clean result; a ratio held at an end of the range with its small wander is."""
    t = np.linspace(0.0, 1.0, 101)
    res = result_with(np.full_like(t, 9e3), np.full_like(t, 8e3))
    ratio = res.scalars[:, SCALARS.index("ratio_geo")]
    ratio[:] = 0.8 + 4e-4 * np.sin(40 * t)       # held at i = 0.8, the range's end
    assert ratio_range_warnings(res, 0.8, 2.6) == []
    ratio[:] = np.linspace(2.0, 0.37, t.size)     # a DCV shift left at A (measured: 0.367)
    ratio[-1] = np.nan                            # a diverged last sample is ignored
    (line,) = ratio_range_warnings(res, 0.8, 2.6)
    assert "0.386 to 2" in line and "variator.ratio_min" in line


def test_a_sheave_on_its_end_stop_is_a_warning_with_its_share_and_force():
    """With pulleys.end_stops the summary says when a moveable sheave pressed a stop in the
    window (the clamping force is then partly the stop's): the share of samples, the mean stop
    force k d, the clamping force and the belt's own axial reaction while pressed; nothing
    inside the range or without stops."""
    t = np.linspace(0.0, 0.01, 101)
    res = result_with(np.full_like(t, 9e3), np.full_like(t, 8e3))
    stops = {"stop_k": 1e9, "stop_p_lo": -0.014, "stop_p_hi": 0.0027,
             "stop_s_lo": -0.0028, "stop_s_hi": 0.0102}
    res.meta["par"] = dict(stops)
    window = np.ones(t.size, dtype=bool)
    assert end_stop_warnings(res, window) == []  # both sheaves at 0, inside the range
    x_p = res.scalars[:, SCALARS.index("x_p")]
    x_p[50:] = 0.0027 + 5e-5                       # on the closed stop for the last half
    res.scalars[:, SCALARS.index("axial_p")] = np.where(x_p > 0.0027, 4e4, 9e4)
    (line,) = end_stop_warnings(res, window)
    assert "primary sheave pressed its closed end stop" in line and "in 50 % of the window" in line
    assert "with 50000 N on average" in line and "(9000 N)" in line
    assert "axial reaction 40000 N" in line
    res.meta["par"]["stop_k"] = 0.0
    assert end_stop_warnings(res, window) == []
