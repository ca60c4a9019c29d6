"""The "auto" load ramp and steady window (pushbelt.case_timing): they follow solver.end_time by
the stated rule, give the former fixed defaults at the default end time, fit around explicit
values, and every refusal names choices that each make a valid case."""
import math
import re
import tomllib

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from pushbelt.case import Case, dump_case, load_case, make_case
from pushbelt.case_timing import TIMING_KEYS
from pushbelt.cli import main
from pushbelt.schema import CaseError

FAST = settings(max_examples=300, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
CONTRACT_AUTO_KEYS = {"solver.steady_window", "operating.load_ramp_start",
                      "operating.load_ramp_duration"}
# solver.step_size is "auto" too (CONTRACT.md), resolved by the model, not by the timing rule
CONTRACT_AUTO_STEP = {"solver.step_size"}
# operating.clamp_primary is "auto" too: the equilibrium force measured in the run (issue 14)
AUTO_IN_THE_RUN = {"operating.clamp_primary"}


def assert_run_phases(case):
    """Start transient, ramp, settling, window: in order, inside the run, window sampled."""
    t = case.timing
    T = case.solver.end_time
    assert 0.0 <= t.load_ramp_start and t.load_ramp_duration >= 0.0
    assert t.ramp_end <= t.window_start + 1e-12
    assert 0.0 < t.steady_window < T
    assert t.steady_window >= 10 * case.solver.sample_period


def test_the_auto_keys_are_the_contract_ones_and_default_to_auto():
    auto = {k for k, v in ((f"{s}.{k}", v) for s, vals in Case().to_dict().items()
                           for k, v in vals.items()) if v == "auto"}
    assert auto == CONTRACT_AUTO_KEYS | CONTRACT_AUTO_STEP | AUTO_IN_THE_RUN
    assert CONTRACT_AUTO_KEYS == set(TIMING_KEYS)


def test_at_the_default_end_time_the_rule_gives_the_former_fixed_values_exactly():
    # before "auto": ramp 0.02 s + 0.08 s, window the last 0.1 s of 0.25 s (results unchanged)
    t = Case().timing
    assert Case().solver.end_time == 0.25
    assert (t.load_ramp_start, t.load_ramp_duration, t.steady_window) == (0.02, 0.08, 0.1)
    assert t.auto == frozenset(TIMING_KEYS)


@pytest.mark.parametrize("end_time", [0.02, 0.03, 0.05, 0.1, 0.15, 0.2, 0.25, 0.5, 2.0, 100.0])
def test_auto_follows_end_time_by_the_stated_rule(end_time):
    case = Case().with_({"solver.end_time": end_time})
    t = case.timing
    assert t.steady_window == pytest.approx(0.4 * end_time)           # the last 40 %
    assert t.ramp_end == pytest.approx(0.4 * end_time)                # ramp ends at 40 %
    assert t.load_ramp_start == pytest.approx(min(0.02, 0.08 * end_time))  # start transient
    assert t.window_start - t.ramp_end == pytest.approx(0.2 * end_time)  # 20 % settle
    assert_run_phases(case)


def test_dump_case_writes_auto_and_reads_it_back():
    text = dump_case(Case())
    assert 'steady_window = "auto"' in text and 'load_ramp_start = "auto"' in text
    assert make_case(tomllib.loads(text)) == Case()


def test_resolved_has_numbers_only_and_the_same_timing():
    case = Case().with_({"solver.end_time": 0.05})
    r = case.resolved()
    for key in TIMING_KEYS:
        section, name = key.split(".")
        assert isinstance(getattr(getattr(r, section), name), float)
    assert r.timing.auto == frozenset()
    assert (r.timing.load_ramp_start, r.timing.load_ramp_duration, r.timing.steady_window) == \
        (case.timing.load_ramp_start, case.timing.load_ramp_duration, case.timing.steady_window)
    assert r.resolved() is r
    # the resolved case survives TOML (what results files store)
    assert make_case(tomllib.loads(dump_case(r))) == r


def test_an_explicit_number_overrides_and_the_auto_keys_fit_around_it():
    base = Case()
    c = base.with_({"solver.steady_window": 0.05})
    assert c.timing.steady_window == 0.05 and c.timing.ramp_end == pytest.approx(0.1)
    c = base.with_({"solver.steady_window": 0.2})  # longer than 0.4 T: the ramp ends earlier
    assert c.timing.ramp_end == pytest.approx(2 / 3 * 0.05)
    assert_run_phases(c)
    c = base.with_({"operating.load_ramp_duration": 0.13})  # ends at 0.15 > 0.4 T: window after
    assert c.timing.steady_window == pytest.approx(2 / 3 * 0.1)
    assert_run_phases(c)
    c = base.with_({"operating.load_ramp_start": 0.0})
    assert c.timing.load_ramp_start == 0.0 and c.timing.ramp_end == pytest.approx(0.1)


def test_end_time_set_alone_is_accepted_from_0_02_s_up(capsys):
    for end_time in ("0.02", "0.021", "0.05", "0.15", "1", "1e4"):
        assert main(["case", "--set", f"solver.end_time={end_time}"]) == 0, capsys.readouterr()
    capsys.readouterr()


def test_the_refusal_of_the_issue_now_runs_and_old_explicit_cases_keep_their_meaning():
    # issue 15: `--set solver.end_time=0.15` was refused with the fixed ramp and window
    assert_run_phases(load_case(None, ["solver.end_time=0.15"]))
    old = load_case(None, ["solver.end_time=0.25", "operating.load_ramp_start=0.02",
                           "operating.load_ramp_duration=0.08", "solver.steady_window=0.1"])
    assert old.resolved() == Case().resolved() and old != Case()


FIX = re.compile(r"(solver\.\w+|operating\.\w+) ([<>]=?) ([0-9.e+-]+) s")


def _fixes(message):
    tail = message.split("; set ", 1)[1] if "; set " in message else ""
    return [(k, op, float(v)) for k, op, v in FIX.findall(tail)]


def _problem(err):
    """What a refusal is about, numbers aside."""
    return err.key, re.sub(r"[0-9.e+-]+", "#", err.allowed.split("; set ")[0])


@FAST
@given(end_time=st.floats(0.002, 2.0), sample=st.sampled_from([1e-5, 1e-4, 5e-4]),
       window=st.none() | st.floats(1e-4, 2.5), start=st.none() | st.floats(0.0, 1.0),
       duration=st.none() | st.floats(0.0, 2.0))
def test_any_timing_is_consistent_or_refused_with_choices_that_each_work(end_time, sample, window,
                                                                         start, duration):
    data = {"solver.end_time": end_time, "solver.sample_period": sample}
    for key, value in zip(TIMING_KEYS, (start, duration, window)):
        if value is not None:
            data[key] = value
    try:
        case = Case().with_(data)
    except CaseError as err:
        assert err.key in CONTRACT_AUTO_KEYS | {"solver.end_time", "solver.sample_period"}
        assert len(str(err).splitlines()) == 1
        fixes = _fixes(str(err))
        assert fixes, f"no choice named: {err}"
        for key, op, value in fixes:  # each choice removes this problem (another may remain)
            changed = {**data, key: value}
            try:
                assert_run_phases(Case().with_(changed))
            except CaseError as again:
                assert _problem(again) != _problem(err), f"{err}\n-> {key} {op} {value}: {again}"
        return
    assert_run_phases(case)
    for key, value in zip(TIMING_KEYS, (start, duration, window)):
        if value is not None:  # an explicit number is used as given
            name = key.replace("operating.", "").replace("solver.", "")
            assert getattr(case.timing, name) == value


def test_auto_is_refused_where_a_key_has_no_rule(capsys):
    assert main(["case", "--set", "solver.end_time=auto"]) == 2
    err = capsys.readouterr().err
    assert "solver.end_time" in err and "must be a number" in err
    with pytest.raises(CaseError, match=r"must be 'auto' or a number in \[0, 10000\] s"):
        Case().with_({"operating.load_ramp_start": "soon"})
    with pytest.raises(CaseError, match="did you mean 'steady_window'"):
        Case().with_({"solver.steady_windw": 0.1})
    assert math.isclose(Case().with_({"solver.steady_window": "auto"}).timing.steady_window, 0.1)


def test_the_end_time_named_for_a_short_auto_window_after_an_explicit_ramp_is_enough():
    """Found by the property test above: after an explicit ramp the auto window is 2/3 of the
    time left, so the end time that gives it 10 samples is not window / 0.4; the one named
    works, and 1 % less does not."""
    data = {"solver.end_time": 0.002, "solver.sample_period": 1e-4,
            "operating.load_ramp_duration": 0.001}
    with pytest.raises(CaseError) as err:
        Case().with_(data)
    named = [v for k, _, v in _fixes(str(err.value)) if k == "solver.end_time"][0]
    assert_run_phases(Case().with_({**data, "solver.end_time": named}))
    with pytest.raises(CaseError, match="fewer than 10 samples"):
        Case().with_({**data, "solver.end_time": 0.99 * named})


def test_the_sample_period_named_for_a_short_window_is_strictly_enough():
    """Found by the property test: 0.0048 s / 10 named 0.00048 s, whose ten samples are
    0.0048000000000000004 s in floating point, more than the window; the period named now
    gives ten samples within it."""
    data = {"solver.end_time": 0.012, "solver.sample_period": 5e-4}
    with pytest.raises(CaseError) as err:
        Case().with_(data)
    named = [v for k, _, v in _fixes(str(err.value)) if k == "solver.sample_period"][0]
    assert_run_phases(Case().with_({**data, "solver.sample_period": named}))
