"""The timing of a run: the load ramp and the steady window, explicit or "auto" (from end_time).

A run starts unloaded, lets the start transient settle, ramps the load torque in, lets the
belt settle at full load, and averages the last part (the steady window). With the default
"auto" the three timing keys follow ``solver.end_time`` = T by one rule:

* the steady window is the last 40 % of the run: ``solver.steady_window = 0.4 T``;
* the load ramp ends at 40 % of the run, leaving 20 % of it to settle before the window;
* it starts after the start transient, 0.02 s (measured: in the unloaded default run the
  ratio controller brings the primary clamping force to within 0.3 % of its settled value by
  0.02 s), or at a fifth of its end in a shorter run:
  ``operating.load_ramp_start = min(0.02 s, 0.08 T)``.

At the default T = 0.25 s this is a ramp over 0.02-0.1 s and a window over 0.15-0.25 s. An explicit
number overrides its key, and the "auto" keys fit around it: after a ramp that ends later than
0.4 T the window is two thirds of the time left; before a window longer than 0.4 T the ramp ends at
two thirds of the time before it. Inconsistent explicit values are refused with a consistent
choice named. :func:`resolve_timing` is the one place that turns "auto" into numbers.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from pushbelt.schema import AUTO, CaseError

START_TRANSIENT = 0.02  # s: chosen, the start transient of the default run (see module doc)
RAMP_END_SHARE = 0.4    # the auto load ramp ends at this fraction of the run
WINDOW_SHARE = 0.4      # the auto steady window is this last fraction of the run
AFTER_SHARE = 2.0 / 3.0  # window share of the time after an explicit ramp (and ramp end share
#                          of the time before an explicit window): settle : window = 1 : 2
RAMP_START_DIVISOR = 5.0  # in a short run the ramp starts at 1/5 of its end (a division: exact
#                          0.02 s at the default end time, where 0.2 x 0.1 is not)
MIN_WINDOW_SAMPLES = 10  # fewer samples and the window means are of (almost) nothing

TIMING_KEYS = ("operating.load_ramp_start", "operating.load_ramp_duration",
               "solver.steady_window")


@dataclass(frozen=True)
class Timing:
    """The numbers a run uses (seconds), and which of them the auto rule derived."""

    end_time: float
    load_ramp_start: float
    load_ramp_duration: float
    steady_window: float
    auto: frozenset = frozenset()  # the TIMING_KEYS that were "auto"

    @property
    def ramp_end(self) -> float:
        return self.load_ramp_start + self.load_ramp_duration

    @property
    def window_start(self) -> float:
        return self.end_time - self.steady_window


def _up(x: float) -> str:
    """x rounded up to 3 significant digits, for a suggestion that is sure to be enough."""
    if x <= 0:
        return f"{x:g}"
    scale = 10.0 ** (math.floor(math.log10(x)) - 2)
    return f"{math.ceil(x / scale - 1e-9) * scale:.3g}"


def _down(x: float) -> str:
    """x rounded down to 3 significant digits."""
    if x <= 0:
        return f"{x:g}"
    scale = 10.0 ** (math.floor(math.log10(x)) - 2)
    return f"{math.floor(x / scale + 1e-9) * scale:.3g}"


def _end_time_for_window(need: float, start, duration) -> float:
    """The shortest end time T whose "auto" window is at least ``need``: the window is
    min(0.4 T, 2/3 (T - ramp end)) (the two branches of the rule meet where the ramp ends at
    0.4 T), so T >= need / 0.4 and, after an explicit ramp, T - s(T) - d >= 1.5 need, with the
    auto start s(T) = min(0.02 s, 0.08 T)."""
    t_share = need / WINDOW_SHARE
    if duration == AUTO:  # the auto ramp ends at 0.4 T: the window is 0.4 T
        return t_share
    rest = need / AFTER_SHARE + duration  # T - s(T) must reach this
    if start != AUTO:
        return max(t_share, rest + start)
    share = RAMP_END_SHARE / RAMP_START_DIVISOR  # s(T) = share x T while below START_TRANSIENT
    t_early = rest / (1.0 - share)
    return max(t_share, t_early if share * t_early <= START_TRANSIENT
               else rest + START_TRANSIENT)


def resolve_timing(operating, solver) -> Timing:
    """The ramp and window of a run from the [operating] and [solver] sections (see the module
    doc for the rule); raises CaseError naming a consistent choice when they do not fit."""
    T = solver.end_time
    start, duration, window = (operating.load_ramp_start, operating.load_ramp_duration,
                               solver.steady_window)
    auto = frozenset(k for k, v in zip(TIMING_KEYS, (start, duration, window)) if v == AUTO)
    if window != AUTO and window >= T:
        raise CaseError("solver.steady_window", window,
                        f"must be shorter than solver.end_time = {T:g} s; set "
                        f"solver.steady_window <= {_down(WINDOW_SHARE * T)} s (or \"auto\": "
                        f"the last 40 %) or solver.end_time >= {_up(window / WINDOW_SHARE)} s")
    # where the auto ramp ends: 0.4 T, or earlier before a long explicit window
    if window == AUTO or window <= WINDOW_SHARE * T:
        ramp_end_auto = RAMP_END_SHARE * T
    else:
        ramp_end_auto = AFTER_SHARE * (T - window)
    s = min(START_TRANSIENT, ramp_end_auto / RAMP_START_DIVISOR) if start == AUTO else start
    if duration == AUTO:
        d = ramp_end_auto - s
        if d <= 0.0:
            later = (f" or solver.end_time >= {_up(s * RAMP_START_DIVISOR / RAMP_END_SHARE)} s"
                     if window == AUTO else "")
            raise CaseError("operating.load_ramp_start", start,
                            f"must be before the end of the \"auto\" load ramp at "
                            f"{ramp_end_auto:g} s (40 % of solver.end_time, or 2/3 of the time "
                            f"before the steady window); set operating.load_ramp_start <= "
                            f"{_down(0.5 * ramp_end_auto)} s{later}, or give "
                            f"operating.load_ramp_duration")
    else:
        d = duration
    ramp_end = s + d
    if window == AUTO:
        if ramp_end <= RAMP_END_SHARE * T:
            w = WINDOW_SHARE * T
        else:
            w = AFTER_SHARE * (T - ramp_end)
        if w <= 0.0:
            explicit = duration != AUTO
            key = "operating.load_ramp_duration" if explicit else "operating.load_ramp_start"
            fix = (f"operating.load_ramp_duration <= {_down(RAMP_END_SHARE * T - s)} s or "
                   if explicit and RAMP_END_SHARE * T > s else "")
            raise CaseError(key, duration if explicit else start,
                            f"the load ramp ends at {ramp_end:g} s, not before solver.end_time "
                            f"= {T:g} s: no time is left for the steady window; set {fix}"
                            f"solver.end_time >= {_up(ramp_end / RAMP_END_SHARE)} s")
    else:
        w = window
        if ramp_end > T - w + 1e-12:
            # an "auto" start moves with the window and end_time: suggest what fits its latest
            s_most = (min(START_TRANSIENT, RAMP_END_SHARE * T / RAMP_START_DIVISOR)
                      if start == AUTO else s)
            fixes = []
            if T - s_most - d > 0:
                fixes.append(f"solver.steady_window <= {_down(T - s_most - d)} s")
            latest_start = START_TRANSIENT if start == AUTO else s  # the auto start grows with T
            fixes.append(f"solver.end_time >= {_up(latest_start + d + w)} s")
            if T - w - s > 0:
                fixes.append(f"operating.load_ramp_duration <= {_down(T - w - s)} s")
            raise CaseError("operating.load_ramp_duration", duration,
                            f"the load ramp must end (at {ramp_end:g} s) before the steady window "
                            f"starts at solver.end_time - solver.steady_window = {T - w:g} s; "
                            f"set {' or '.join(fixes)}")
    if w < MIN_WINDOW_SAMPLES * solver.sample_period:
        need = MIN_WINDOW_SAMPLES * solver.sample_period
        if window == AUTO:
            what = f"gives {w:g} s (the auto rule), fewer than"
            longer = f"solver.end_time >= {_up(_end_time_for_window(need, start, duration))} s"
        else:
            what = "must hold at least"
            longer = f"solver.steady_window >= {_up(need)} s"
        raise CaseError("solver.steady_window", window,
                        f"{what} {MIN_WINDOW_SAMPLES} samples of solver.sample_period = "
                        f"{solver.sample_period:g} s; set solver.sample_period <= "
                        f"{_down(w / MIN_WINDOW_SAMPLES * (1.0 - 1e-9))} s or {longer}")
    return Timing(end_time=T, load_ramp_start=_tidy(s, "operating.load_ramp_start" in auto),
                  load_ramp_duration=_tidy(d, "operating.load_ramp_duration" in auto),
                  steady_window=_tidy(w, "solver.steady_window" in auto), auto=auto)


def _tidy(x: float, derived: bool) -> float:
    """A value the rule derived, to 12 significant digits (0.08 x 0.05 = 0.004000000000000001
    written as the user would write it; far below any time the run resolves); a user's value
    as given."""
    return float(f"{x:.12g}") if derived else x
