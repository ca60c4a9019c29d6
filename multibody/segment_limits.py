"""How few segments the model runs: the lower limits of a reduced belt, checked before any work.

A reduced belt of N segments stands for the L / t physical elements, each segment for
r = L / (t N) of them (multibody.reduction). Below each limit here its answers leave the full
belt's by more than issue 12's tolerances (slip 15 % or 0.2 points, efficiency 1.5 points,
secondary torque 1 %, thrust ratio 5 %, strand tensions 5 %), measured against the full belt
(docs/reduction.md, README "Reduced belts"):

  rule                          limit                            measured
  8 segments on a wrap          N share of the smaller wrap >= 8  (a polygon, not a wrap)
  segment length                r <= 2.17 (N >= 72 here)         60 segments: efficiency -1.7
                                                                  to -2.0 points at 0.4 x
  pitch angle on the smaller    p / R <= 0.313 rad                i = 2.6, 0.4 x: 85 segments
  running radius                (i = 2.6: N >= 95)               slip +18 %, 95-110 +14.5 %
  load                          above 0.5 x the slip limit:      72 / 100 / 120 / 140 segments
                                the physical count               at 0.8 x (i = 1): slip +47 /
                                                                  +31 / +22 / +9 %; 140 at
                                                                  i = 0.8: thrust ratio -5.3 %
  elastic sheaves below i = 0.9 the physical count               i = 0.8, 0.4 x: 72 / 100 /
                                                                  120 segments thrust ratio
                                                                  -6.7 / -17.9 / -11.2 %
  the flowing band              the physical count               i = 1, 0.4 x: 72 segments
  (belt.band_model = "flow")                                      slip +18 %, efficiency -3.2
                                                                  points against its 156

The first two are what the model can run at all. The last four (the "validated range") say
where a reduced belt stops telling the full belt's story: belt.reduced_belt_limits = "refuse"
(the default) refuses below them with exit 2 naming the smallest N; "warn" runs the belt and
its summary's warnings say so (multibody.result.reduction_warnings, from the run's own
traction). The load is the case's: load torque over the secondary's slip-limit torque
2 mu F_s R_s / cos(alpha) (eq. 22) at the clamping the run starts with; the ratio is
operating.ratio. On elastic sheaves every reduced belt's summary carries a warning, since its
held thrust ratio scatters with N at every ratio measured (multibody.result).
"""
from __future__ import annotations

import math

from multibody.parameters import BeltInputError
from multibody.result import (ELASTIC_REDUCED_MEASURED, ELASTIC_REDUCED_RATIO_MIN,
                              FLOW_REDUCED_MEASURED, REDUCED_PITCH_ANGLE_LIMIT,
                              REDUCED_TRACTION_LIMIT)

MIN_SEGMENTS_PER_WRAP = 8
# A segment may stand for at most this many physical elements (r = L / (t N)): the efficiency at
# part load sets it (issue 12 allows 1.5 points against the full belt). Measured at 0.4 x the
# slip limit (8 kN, 1600 rpm, 0.3 s runs, the implicit friction at v_eps = 0.003 m/s): r = 2.6
# (60 segments) loses 1.99 / 1.72 points at i = 0.8 / 1, r = 2.17 (72) 1.01 / 1.01 (the coarse
# polygon's radial sliding dissipates a power set by the clamping, not the load); at 0.8 x
# r = 2.6 is within (0.91-0.97 points), r = 3.25 (48) had lost 1.9 (docs/reduction.md)
MAX_ELEMENTS_PER_SEGMENT = 2.17
# belt.reduced_belt_limits: what a reduced belt outside its validated range (pitch angle, load)
# gets
REFUSE, WARN = "refuse", "warn"
LIMIT_MODES = (REFUSE, WARN)


def load_fraction(inputs) -> float:
    """The case's load torque over the secondary's slip-limit torque 2 mu F_s R_s / cos(alpha)
    (eq. 22) at its running radius and the clamping the run starts with; the traction-curve
    axis and the reduction tables use the same fraction."""
    from variator.traction import slip_limit_torque

    limit = float(slip_limit_torque(inputs.contacts.friction, inputs.control.clamp_secondary,
                                    inputs.geometry.r_secondary, inputs.pulleys.half_wedge_angle))
    return abs(inputs.drive.load_torque) / limit if limit > 0.0 else math.inf


def _physical(inputs) -> float:
    return inputs.pulleys.belt_length / inputs.segments.element_thickness


def _wrap_share(inputs) -> float:
    """Length of the smaller wrap over the belt length."""
    g = inputs.geometry
    return min(float(g.wrap_primary * g.r_primary),
               float(g.wrap_secondary * g.r_secondary)) / inputs.pulleys.belt_length


def _wrap_limit(inputs) -> int:
    return math.ceil(MIN_SEGMENTS_PER_WRAP / _wrap_share(inputs) - 1e-9)


def _length_limit(inputs) -> int:
    return math.ceil(_physical(inputs) / MAX_ELEMENTS_PER_SEGMENT - 1e-9)


def _smaller_radius(inputs) -> float:
    g = inputs.geometry
    return min(float(g.r_primary), float(g.r_secondary))


def _pitch_limit(inputs) -> int:
    """Smallest N whose pitch p = L / N spans at most REDUCED_PITCH_ANGLE_LIMIT of the smaller
    running radius (the chordal action 1 - cos(p / 2R) grows with its square)."""
    return math.ceil(inputs.pulleys.belt_length / (REDUCED_PITCH_ANGLE_LIMIT
                                                   * _smaller_radius(inputs)) - 1e-9)


def _validated_limits(inputs) -> list[tuple[int, str]]:
    """(smallest N, why) of the validated-range rules that bind at these inputs, each capped
    at the physical count (which has no reduction error)."""
    n_phys = inputs.segments.physical_elements
    out = []
    r_min = _smaller_radius(inputs)
    n_pitch = min(_pitch_limit(inputs), n_phys)
    n = inputs.segments.n_segments
    out.append((n_pitch, f"a segment would span {inputs.pulleys.belt_length / n / r_min:.3f} "
                         f"rad of the {1e3 * r_min:.1f} mm running radius at operating.ratio = "
                         f"{inputs.control.ratio:g}; above {REDUCED_PITCH_ANGLE_LIMIT:g} rad the "
                         f"reduced belt's slip leaves the full belt's (85 segments at i = 2.6, "
                         f"0.350 rad: +18 % at 0.4 x)"))
    f = load_fraction(inputs)
    if f > REDUCED_TRACTION_LIMIT:
        out.append((n_phys, f"operating.load_torque = {inputs.drive.load_torque:g} N m is "
                            f"{f:.2f} x the slip-limit torque 2 mu F_s R_s / cos(alpha); above "
                            f"{REDUCED_TRACTION_LIMIT:g} x no reduced belt measured tells the "
                            f"full belt's story (at 0.8 x, i = 1: 72 / 100 / 120 / 140 segments "
                            f"slip +47 / +31 / +22 / +9 %; 140 at i = 0.8: thrust ratio -5.3 %; "
                            f"the segments' sliding dither, docs/reduction.md)"))
    ratio = inputs.control.ratio
    if inputs.pulleys.sheave_deformation == "elastic" and ratio < ELASTIC_REDUCED_RATIO_MIN:
        out.append((n_phys, f"operating.ratio = {ratio:g} on elastic sheaves "
                            f"(pulleys.sheave_deformation): below i = "
                            f"{ELASTIC_REDUCED_RATIO_MIN:g} every reduced belt measured leaves "
                            f"the full belt's held thrust ratio ({ELASTIC_REDUCED_MEASURED}; "
                            f"docs/sheaves.md)"))
    if inputs.band.model == "flow":
        out.append((n_phys, f"belt.band_model = 'flow': its reduced belts are not validated "
                            f"({FLOW_REDUCED_MEASURED})"))
    return out


def smallest_segment_count(inputs) -> int:
    """The smallest number of segments the model runs at these inputs: 8 segments on the
    smaller wrap, at most MAX_ELEMENTS_PER_SEGMENT physical elements per segment, and under
    belt.reduced_belt_limits = "refuse" the validated range (pitch angle, load)."""
    n = max(_wrap_limit(inputs), _length_limit(inputs))
    if inputs.segments.reduced_belt_limits == REFUSE:
        n = max([n] + [limit for limit, _ in _validated_limits(inputs)])
    return n


def check_segment_count(inputs) -> None:
    """Refuse (BeltInputError, exit 2) a belt below one of the module's limits, naming the
    smallest N that runs and why."""
    per_length = _wrap_share(inputs)
    n = inputs.segments.n_segments
    if n * per_length < MIN_SEGMENTS_PER_WRAP:
        n_min = smallest_segment_count(inputs)
        raise BeltInputError("belt.n_elements", n,
                             f"too coarse: {n * per_length:.1f} segments on the smaller wrap at "
                             f"operating.ratio = {inputs.control.ratio:g}; at least "
                             f"{MIN_SEGMENTS_PER_WRAP} are needed, so n_elements >= {n_min}")
    n_len = _length_limit(inputs)
    if n < n_len:
        r = _physical(inputs) / n
        raise BeltInputError("belt.n_elements", n,
                             f"too coarse: each segment would stand for {r:.2f} physical elements; "
                             f"at most {MAX_ELEMENTS_PER_SEGMENT:g} keep the reduced belt's slip "
                             f"and torque within the full belt's (docs/reduction.md), so "
                             f"n_elements >= {smallest_segment_count(inputs)}")
    if inputs.segments.reduced_belt_limits != REFUSE:
        return
    binding = [(limit, why) for limit, why in _validated_limits(inputs) if n < limit]
    if binding:
        limit = max(lim for lim, _ in binding)
        raise BeltInputError("belt.n_elements", n,
                             f"outside the reduced belt's validated range: "
                             f"{'; and '.join(why for _, why in binding)}; so n_elements >= "
                             f"{limit} (or belt.reduced_belt_limits = \"{WARN}\" to run it with "
                             f"a warning in its summary)")
