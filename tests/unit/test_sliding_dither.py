"""The summary's sliding dither (multibody.result.sliding_dither): the RMS of the in-wrap
segments' sliding speed about its mean at the same place in the wrap. A steady creep profile
along the wrap is not dither; a fluctuation that comes and goes in time is, at its own RMS."""
import math

import numpy as np
import pytest

from multibody.kernel.slots import S_SLIDE_P, S_WEDGE_P, SEG_COLS
from multibody.result import DITHER_KEYS, SCALARS, BeltResult, sliding_dither

R, C, N = 0.05, 0.26, 40
PITCH = math.pi * R / (N / 2)  # N / 2 segments over each half turn


def belt(slide_primary, slide_secondary, samples=400):
    """N / 2 segments on each wrap of an i = 1 belt (the primary's from pi/2 to 3 pi/2, the
    secondary's from -pi/2 to pi/2), turning by a fraction of a pitch per sample; slide_j(t,
    wrap angle) sets their sliding speeds [m/s]."""
    t = np.linspace(0.0, 0.02, samples)
    half = N // 2
    pose = np.zeros((samples, N, 3), dtype=np.float32)
    forces = np.zeros((samples, N, len(SEG_COLS)), dtype=np.float32)
    step = 2.0 * math.pi / N  # the wrap angle between segments
    for i, ti in enumerate(t):
        shift = (0.37 * i * step) % step  # moves on, the same place revisited at other phases
        wrap = shift + step * np.arange(half) + 0.5 * step
        for j, (cx, entry, slide) in enumerate(((0.0, 0.5 * math.pi, slide_primary),
                                               (C, -0.5 * math.pi, slide_secondary))):
            k = slice(j * half, (j + 1) * half)
            pose[i, k, 0] = cx + R * np.cos(entry + wrap)
            pose[i, k, 1] = R * np.sin(entry + wrap)
            forces[i, k, S_WEDGE_P + j] = 100.0
            forces[i, k, S_SLIDE_P + j] = slide(ti, wrap)
    meta = {"r_running": (R, R), "segment_length": PITCH, "par": {"center_distance": C}}
    empty = np.zeros((samples, 0, 2), dtype=np.float32)
    return BeltResult(t, np.zeros((samples, len(SCALARS))), pose, np.zeros_like(pose), forces,
                      empty, empty[..., :1], meta=meta)


def steady(t, wrap):
    """A creep profile rising along the wrap, as on a driven pulley [m/s]."""
    return 0.004 + 0.02 * (wrap / math.pi) ** 2 + 0.0 * t


def test_a_steady_creep_profile_is_no_dither():
    res = belt(steady, lambda t, a: -steady(t, a))
    out = sliding_dither(res, np.ones(res.time.size, dtype=bool))
    assert list(out) == list(DITHER_KEYS)
    # what is left is the profile's variation inside a bin (48 bins): well below 1 mm/s
    assert out["sliding_dither_primary"] < 2e-4
    assert out["sliding_dither_secondary"] < 2e-4


@pytest.mark.parametrize("amplitude", [0.005, 0.05])
def test_a_fluctuation_in_time_is_dither_at_its_rms(amplitude):
    f = 775.0  # about the segment passing frequency of a coarse belt

    def dithered(t, wrap):
        return steady(t, wrap) + amplitude * np.sin(2.0 * math.pi * f * t + 3.0 * wrap)

    res = belt(dithered, steady)
    out = sliding_dither(res, np.ones(res.time.size, dtype=bool))
    assert out["sliding_dither_primary"] == pytest.approx(amplitude / math.sqrt(2.0), rel=0.05)
    assert out["sliding_dither_secondary"] < 2e-4


def test_segments_out_of_contact_or_at_the_tangent_points_do_not_count():
    # a segment running in (within one pitch angle l / R = 0.157 rad of the entry) slides fast
    res = belt(lambda t, a: steady(t, a) + 0.5 * (a < 0.15), steady)
    # and one out of contact (no flank force) in mid-wrap reads anything
    loose = res.segment_forces[::7, 5]
    loose[:, S_WEDGE_P] = 0.0
    loose[:, S_SLIDE_P] = 9.0
    res.segment_forces[::7, 5] = loose
    out = sliding_dither(res, np.ones(res.time.size, dtype=bool))
    assert out["sliding_dither_primary"] < 2e-4


def test_without_the_layout_or_a_window_the_dither_is_nan():
    res = belt(steady, steady)
    assert all(math.isnan(v) for v in sliding_dither(res, np.zeros(res.time.size, bool)).values())
    res.meta = {}
    assert all(math.isnan(v) for v in sliding_dither(res, np.ones(res.time.size, bool)).values())
