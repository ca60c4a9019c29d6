"""The reduced belt's lower limits (multibody.segment_limits): where each binds, what it names,
and the commands that choose a belt per point (traction curve, clamping map, reduction)."""
import math

import pytest

from multibody.parameters import BeltInputError
from multibody.result import REDUCED_PITCH_ANGLE_LIMIT, REDUCED_TRACTION_LIMIT
from pushbelt.bind import geometry_of
from pushbelt.case import load_case
from pushbelt.simulation import check_segment_count, segment_count_for, smallest_segment_count


def at_fraction(fraction, *overrides):
    """The case with its load torque at ``fraction`` x 2 mu F_s R_s / cos(alpha) (eq. 22),
    computed here from the case's own values, not through the model."""
    case = load_case(overrides=list(overrides))
    v, o = case.variator, case.operating
    r_s = float(geometry_of(case, o.ratio).r_secondary[0])
    limit = 2.0 * v.friction * o.clamp_secondary * r_s / math.cos(v.half_wedge_angle)
    return case.with_overrides({"operating.load_torque": fraction * limit})


def refusal(case) -> str:
    with pytest.raises(BeltInputError) as err:
        check_segment_count(case)
    assert err.value.exit_status == 2 and err.value.key == "belt.n_elements"
    return str(err.value)


def named_count(message: str) -> int:
    return int(message.rsplit(">=", 1)[1].strip().split()[0])


@pytest.mark.parametrize("ratio", [0.8, 1.0])
def test_the_load_limit_sits_at_the_measured_fraction(ratio):
    below = at_fraction(0.99 * REDUCED_TRACTION_LIMIT, f"operating.ratio={ratio}")
    check_segment_count(below)  # the smallest allowed belt runs up to the limit
    assert smallest_segment_count(below) == below.belt.n_elements == 72
    above = at_fraction(1.01 * REDUCED_TRACTION_LIMIT, f"operating.ratio={ratio}")
    message = refusal(above)
    assert "validated range" in message and "belt.reduced_belt_limits" in message
    assert named_count(message) == above.physical_elements == smallest_segment_count(above)


def test_the_physical_count_is_never_refused_for_load():
    case = at_fraction(0.95, "belt.n_elements=156")
    assert case.belt.n_elements == case.physical_elements
    check_segment_count(case)


def test_warn_lifts_the_validated_range_but_not_what_the_model_cannot_run():
    loaded = at_fraction(0.8, "belt.reduced_belt_limits=warn")
    check_segment_count(loaded)
    assert smallest_segment_count(loaded) == 72
    with pytest.raises(BeltInputError, match="too coarse"):  # r <= 2.17 holds in every mode
        check_segment_count(loaded.with_overrides({"belt.n_elements": 60}))


def test_the_pitch_angle_limit_names_the_count_at_a_small_pulley():
    case = at_fraction(0.3, "operating.ratio=2.6", "belt.n_elements=85")
    r_min = float(geometry_of(case, 2.6).r_primary[0])
    expected = math.ceil(case.variator.belt_length / (REDUCED_PITCH_ANGLE_LIMIT * r_min))
    assert case.variator.belt_length / 85 / r_min > REDUCED_PITCH_ANGLE_LIMIT
    message = refusal(case)
    assert "rad of the" in message and named_count(message) == expected == 95
    check_segment_count(case.with_overrides({"belt.n_elements": expected}))
    with pytest.raises(BeltInputError):
        check_segment_count(case.with_overrides({"belt.n_elements": expected - 1}))


def test_both_rules_binding_name_the_larger_count():
    message = refusal(at_fraction(0.8, "operating.ratio=2.6", "belt.n_elements=95"))
    assert "rad of the" not in message and named_count(message) == 156
    message = refusal(at_fraction(0.8, "operating.ratio=2.6", "belt.n_elements=90"))
    assert "rad of the" in message and "slip-limit torque" in message
    assert named_count(message) == 156


def test_a_coupled_circuit_is_judged_at_its_own_clamping():
    """The rig's circuit clamps at its line pressure (about 48 kN on the secondary), so a load
    of 0.8 x the 8 kN slip limit is a small fraction of the circuit's: the reduced belt runs."""
    loaded = at_fraction(0.8)
    refusal(loaded)
    check_segment_count(loaded.with_overrides({"hydraulics.enabled": True}))


def test_commands_that_cross_the_limit_run_each_point_on_an_allowed_belt():
    from pushbelt.commands.traction_curve import load_points, with_segment_counts

    base = load_case()
    points = with_segment_counts(base, load_points(base, [1600.0], [1.0], [0.2, 0.45, 0.6, 1.2]))
    assert [p["belt.n_elements"] for p in points] == [72, 72, 156, 156]
    for p in points:
        check_segment_count(base.with_overrides(p))
    assert segment_count_for(at_fraction(0.9, "belt.n_elements=100")) == 156
    assert segment_count_for(at_fraction(0.3, "belt.n_elements=100")) == 100


def test_the_reduction_tool_measures_outside_the_validated_range():
    from pushbelt.commands.reduction import MEASURING, default_counts

    base = at_fraction(0.8).with_overrides(MEASURING)
    assert default_counts(base) == [72, 144, 156]
    assert default_counts(at_fraction(0.8)) == [156]  # without it only the full belt is left


def test_elastic_sheaves_below_i_0p9_refuse_a_reduced_belt_at_any_load():
    """On elastic sheaves below i = 0.9 every reduced belt measured leaves the full belt's held
    thrust ratio (i = 0.8, 0.4 x: 72 / 100 / 120 segments -6.7 / -17.9 / -11.2 %): the physical
    count is named even at part load; at i = 0.9 (72: -2.6 %), 1 and 2, and on rigid sheaves,
    the 72- / 80-segment belts run; "warn" lifts the rule."""
    elastic = 'pulleys.sheave_deformation="elastic"'
    low = at_fraction(0.2, "operating.ratio=0.85", elastic)
    message = refusal(low)
    assert "elastic sheaves" in message and named_count(message) == low.physical_elements
    assert smallest_segment_count(low) == low.physical_elements
    check_segment_count(low.with_overrides({"belt.n_elements": low.physical_elements}))
    check_segment_count(low.with_overrides({"belt.reduced_belt_limits": "warn"}))
    check_segment_count(at_fraction(0.2, "operating.ratio=0.8"))  # rigid
    for ratio, n in ((0.9, 72), (1.0, 72), (2.0, 80)):
        check_segment_count(at_fraction(0.4, f"operating.ratio={ratio}", f"belt.n_elements={n}",
                                        elastic))
