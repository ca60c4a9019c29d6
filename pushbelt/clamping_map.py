"""The clamping a torque needs, the oil pressure that gives it and the efficiency it costs.

For every (ratio, secondary load torque, primary speed):

* **analytic** (:func:`analytic_point`): the slip-limit clamping of each pulley is eq. 22
  inverted, ``F_lim = T_j cos(alpha) / (2 mu R_j)`` (variator.traction.slip_limit_torque is
  linear in F), with T_p = T_s / i (the belt's pull P gives T_j = P R_j). The primary's clamping
  follows from the secondary's through the thrust ratio F_p / F_s of the analytic tension model
  (variator.tension.belt_forces at that load and clamping; its no-load value beta_p / beta_s
  where that model finds no steady state). The secondary clamping is S times the larger of the
  two needs, ``F_s = S max(F_lim,s, F_lim,p / tau)``, iterated with tau(F_s) to a fixed point;
  the limiting pulley then holds T with exactly the safety factor S. Beside it each row gives
  ``clamp_secondary_local_capacity``: S times the clamping at which the primary carries T when
  each element takes the friction of its own normal load
  (variator.tension.primary_local_slip_clamp), an upper estimate; at 50 N m, 1600 rpm the
  element model's gross-slip clamping lies between the two (1.03-1.08 x eq. 22 against
  1.16-1.18 x at i = 0.8-1, 1.25-1.30 x against 1.31 x at i = 2.6).
* **multibody** (:func:`multibody_map`): the smallest secondary clamping at which the element
  model's steady slip (window mean) stays below the margin, by bisection in log(F) from a
  bracket grown from the analytic S = 1 value (:class:`ClampSearch`); every run goes through
  pushbelt.sweep (local pool or Dask, resumable: the search is deterministic, so a rerun finds
  its runs in the table and skips them). A search that cannot bracket (still slipping at the
  largest clamping allowed) is recorded as ``unbracketed``.

Both give the cylinder pressures (eq. 27-28 solved for p: hydraulics PulleyCylinder.
pressure_for_force, with the centrifugal term and the secondary's spring at its preload: sheave
travel measured from the operating position, as pushbelt.coupling does), whether the circuit can
supply them (hydraulics.limits: both pressures at most the line pressure at which the relief
valve and the pump's leakage take the pump's whole delivery), and the efficiency at the required
clamping beside the efficiency at the circuit's own clamping (the secondary at line pressure).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from postproc.report_parts import finite_or_none as _num
from pushbelt.schema import CaseError

MODELS = ("analytic", "multibody")
# Fixed-point iterations of F_s with the load-dependent thrust ratio (converges in 2-4).
THRUST_ITERATIONS = 20
# Default largest clamping a multibody search tries, as a multiple of the analytic S = 1 value
# (the element model asked up to 3.1 x at a 2 % slip margin, i = 2.6).
CLAMP_MAX_FACTOR = 8.0


@dataclass(frozen=True)
class Circuit:
    """What the case's circuit supplies at one operating point (SI)."""

    line_pressure: float       # [Pa] steady relief-limited line pressure
    pump_flow: float           # [m^3/s] the pump's delivery
    clamp_secondary: float     # [N] the secondary's clamping at line pressure
    clamp_primary_max: float   # [N] the primary's at line pressure


def circuit_at(case, omega_primary, omega_secondary) -> Circuit:
    from hydraulics.limits import line_pressure, pump_delivery
    from pushbelt.bind import circuit_params

    P = circuit_params(case.hydraulics)
    p = line_pressure(P)
    rho = P.oil_density
    return Circuit(line_pressure=p, pump_flow=pump_delivery(P),
                   clamp_secondary=float(P.cylinder_secondary.force(p, omega_secondary, 0.0, rho)),
                   clamp_primary_max=float(P.cylinder_primary.force(p, omega_primary, 0.0, rho)))


def pressures(case, clamp_primary, clamp_secondary, omega_primary, omega_secondary):
    """Cylinder pressures [Pa] for both clamping forces (eq. 27-28 for p), at least 0 (gauge:
    where the centrifugal and spring terms alone exceed the force, no pressure is needed)."""
    from pushbelt.bind import circuit_params

    P = circuit_params(case.hydraulics)
    rho = P.oil_density
    p_p = P.cylinder_primary.pressure_for_force(clamp_primary, omega_primary, 0.0, rho)
    p_s = P.cylinder_secondary.pressure_for_force(clamp_secondary, omega_secondary, 0.0, rho)
    return max(float(p_p), 0.0), max(float(p_s), 0.0)


def supply_check(p_primary, p_secondary, circuit: Circuit) -> tuple[bool, str]:
    """(supplied, the limit that fails or "") against the line pressure."""
    over = [name for name, p in (("secondary", p_secondary), ("primary", p_primary))
            if p > circuit.line_pressure * (1.0 + 1e-12)]
    if not over:
        return True, ""
    return False, "line pressure " + f"{circuit.line_pressure / 1e5:.2f} bar < " + " and ".join(
        f"{name} {p / 1e5:.2f} bar" for name, p in (("secondary", p_secondary),
                                                    ("primary", p_primary)) if name in over)


def case_at(base, ratio, torque, speed_rpm):
    return base.with_overrides({"operating.ratio": ratio, "operating.load_torque": torque,
                                "operating.input_speed_rpm": speed_rpm})


def _forces(case, clamp_secondary, torque):
    """variator.tension.belt_forces at a clamping and load, or None (no steady state)."""
    from pushbelt.bind import band_pack, geometry_of
    from variator.tension import belt_forces

    v, o = case.variator, case.operating
    g = geometry_of(case, o.ratio)
    try:
        return belt_forces(g.r_primary, g.r_secondary, g.wrap_primary, g.wrap_secondary,
                           o.input_speed, torque, clamp_secondary, v.half_wedge_angle,
                           v.friction, band_pack(case), n_points=31)
    except ValueError:  # GrossSlip, or band friction beyond the sheave's (no steady state)
        return None


def slip_limit_clamps(case, torque):
    """(F_lim,p, F_lim,s) [N]: each pulley's clamping at which T_j = 2 mu F R_j / cos(alpha)
    (eq. 22, variator.traction), T_s = torque, T_p = torque / i."""
    from pushbelt.bind import geometry_of
    from variator.traction import slip_limit_torque

    v, o = case.variator, case.operating
    g = geometry_of(case, o.ratio)
    r_p, r_s = float(g.r_primary[0]), float(g.r_secondary[0])
    t_p = torque * r_p / r_s
    per_newton_p = float(slip_limit_torque(v.friction, 1.0, r_p, v.half_wedge_angle))
    per_newton_s = float(slip_limit_torque(v.friction, 1.0, r_s, v.half_wedge_angle))
    return t_p / per_newton_p, torque / per_newton_s


def local_capacity_clamp(case, torque) -> float:
    """Secondary clamping [N] at which the primary carries the torque with each element's
    friction from its own normal load (variator.tension.primary_local_slip_clamp): the upper
    analytic estimate beside eq. 22's lower one."""
    from pushbelt.bind import band_pack, geometry_of
    from variator.tension import primary_local_slip_clamp

    v, o = case.variator, case.operating
    g = geometry_of(case, o.ratio)
    return primary_local_slip_clamp(g.r_primary, g.r_secondary, g.wrap_primary,
                                    g.wrap_secondary, o.input_speed, torque,
                                    v.half_wedge_angle, v.friction, band_pack(case))


def analytic_clamps(case, torque, safety):
    """(F_s, F_p, thrust ratio, its source, limiting pulley) of the analytic map (module doc)."""
    from pushbelt.bind import geometry_of

    g = geometry_of(case, case.operating.ratio)
    tau0 = float(g.wrap_primary[0] / g.wrap_secondary[0])
    f_lim_p, f_lim_s = slip_limit_clamps(case, torque)
    f_s, tau, source = safety * f_lim_s, tau0, "no_load"
    for _ in range(THRUST_ITERATIONS):
        bf = _forces(case, f_s, torque) if torque > 0.0 else None
        tau, source = (bf.thrust_ratio, "loaded") if bf is not None else (tau0, "no_load")
        new = safety * max(f_lim_s, f_lim_p / tau)
        if abs(new - f_s) <= 1e-13 * new:
            f_s = new
            break
        f_s = new
    limiting = "secondary" if f_lim_s >= f_lim_p / tau else "primary"
    return f_s, tau * f_s, tau, source, limiting


def _efficiencies(case, torque, clamp_secondary, clamp_primary, pump_pressure, circuit):
    """(variator efficiency of the analytic tension model, transmission efficiency, pump
    power) at a clamping; None where the tension model has no steady state."""
    from pushbelt.losses import transmission_of

    bf = _forces(case, clamp_secondary, torque) if torque > 0.0 else None
    if bf is None:
        return None, None, None
    summary = {"torque_primary": bf.torque_primary, "torque_secondary": bf.torque_secondary,
               "speed_ratio": bf.omega_primary / bf.omega_secondary, "efficiency": bf.efficiency,
               "clamp_primary": clamp_primary, "clamp_secondary": clamp_secondary}
    t = transmission_of(case, summary, pump_pressure=pump_pressure)
    return bf.efficiency, t["efficiency_transmission"], t["loss_pump"]


def analytic_point(base, ratio, torque, speed_rpm, safety) -> dict:
    """One row of the analytic map (CONTRACT.md keys first, then the working)."""
    from pushbelt.bind import geometry_of

    case = case_at(base, ratio, torque, speed_rpm)
    g = geometry_of(case, ratio)
    w_p = case.operating.input_speed
    w_s = w_p * float(g.r_primary[0] / g.r_secondary[0])
    circuit = circuit_at(case, w_p, w_s)
    f_s, f_p, tau, source, limiting = analytic_clamps(case, torque, safety)
    p_p, p_s = pressures(case, f_p, f_s, w_p, w_s)
    supplied, limit = supply_check(p_p, p_s, circuit)
    # clamping at need: the circuit's line held at the higher required pressure
    eta_req, eta_t_req, pump_req = _efficiencies(case, torque, f_s, f_p, max(p_p, p_s), circuit)
    f_s_c = circuit.clamp_secondary
    bf_c = _forces(case, f_s_c, torque) if torque > 0.0 else None
    f_p_c = bf_c.clamp_primary if bf_c is not None else f_s_c * float(g.wrap_primary[0]
                                                                       / g.wrap_secondary[0])
    eta_c, eta_t_c, pump_c = _efficiencies(case, torque, f_s_c, f_p_c, circuit.line_pressure,
                                           circuit)
    f_lim_p, f_lim_s = slip_limit_clamps(case, torque)
    return {"ratio": ratio, "torque": torque, "speed_rpm": speed_rpm,
            "clamp_secondary_required": f_s, "clamp_primary_required": f_p,
            "p_secondary_required_bar": p_s / 1e5, "p_primary_required_bar": p_p / 1e5,
            "supplied": supplied, "efficiency_at_required": eta_req,
            "efficiency_at_circuit": eta_c,
            "efficiency_transmission_at_required": eta_t_req,
            "efficiency_transmission_at_circuit": eta_t_c,
            "model": "analytic", "safety": safety, "limiting_pulley": limiting,
            "clamp_limit_secondary": f_lim_s, "clamp_limit_primary": f_lim_p,
            "clamp_secondary_local_capacity": safety * local_capacity_clamp(case, torque),
            "thrust_ratio": tau, "thrust_ratio_source": source,
            "clamp_secondary_circuit": f_s_c, "clamp_primary_circuit": f_p_c,
            "line_pressure_bar": circuit.line_pressure / 1e5, "supply_limit": limit,
            "pump_power_at_required": pump_req, "pump_power_at_circuit": pump_c,
            "search": "", "runs": 0}


# --- the multibody search ---------------------------------------------------------------------
@dataclass
class ClampSearch:
    """Smallest feasible clamping by bracketing, then bisection in log(F).

    Start at ``start``; while feasible step down by ``factor`` (to ``lowest``), while infeasible
    step up by ``factor`` (to ``highest``, tried once exactly), then halve the bracket in log
    until hi / lo <= 1 + rel_tol. ``result`` is the smallest feasible clamping tried; ``state``
    is "searching", "converged", "unbracketed" (infeasible at ``highest``) or "at_lowest"
    (feasible at ``lowest``: the need is below the range searched).
    """

    start: float
    lowest: float
    highest: float
    factor: float = 1.5
    rel_tol: float = 0.05
    lo: float | None = None    # largest infeasible clamping tried
    hi: float | None = None    # smallest feasible clamping tried
    state: str = "searching"
    tried: list = field(default_factory=list)

    def next(self) -> float | None:
        """The next clamping to run, or None when the search has ended."""
        if self.state != "searching":
            return None
        if not self.tried:
            return min(max(self.start, self.lowest), self.highest)
        if self.lo is not None and self.hi is not None:
            if self.hi / self.lo <= 1.0 + self.rel_tol:
                self.state = "converged"
                return None
            return math.sqrt(self.lo * self.hi)
        if self.hi is not None:  # only feasible so far: go down
            if self.hi <= self.lowest * (1.0 + 1e-12):
                self.state = "at_lowest"
                return None
            return max(self.hi / self.factor, self.lowest)
        if self.lo >= self.highest * (1.0 - 1e-12):  # only infeasible, up to the largest
            self.state = "unbracketed"
            return None
        return min(self.lo * self.factor, self.highest)

    def record(self, clamp: float, feasible: bool):
        self.tried.append((clamp, bool(feasible)))
        if feasible:
            self.hi = clamp if self.hi is None else min(self.hi, clamp)
        else:
            self.lo = clamp if self.lo is None else max(self.lo, clamp)

    @property
    def result(self) -> float | None:
        return self.hi


# The belt carries the load when its window-mean torque on the secondary is at least this
# fraction of the load torque: short of it the secondary decelerates (gross slip), whatever slip
# the window has reached yet (a short run's slip grows slowly against the load inertia). Not
# closer to 1: the secondary's torsional oscillation leaves the mean over a 0.04 s window up to
# 1-2 % off the load in micro-slip (60 segments, 1600 rpm, 50 N m), while one bisection step
# below the gross-slip clamping the belt carries 92-94 % of it (measured at i = 0.8 and 1; at
# 2.6 the slip margin decides).
CARRIED_FRACTION = 0.95


def feasible(row: dict, margin: float, load_torque: float | None = None) -> bool:
    """A run carries the torque: complete, a steady window, slip below the margin and (when
    the run reports it) the belt's torque on the secondary at least 95 % of the load."""
    slip = row.get("slip")
    if row.get("status") != "complete" or slip is None:
        return False
    try:
        slip = float(slip)
    except (TypeError, ValueError):
        return False
    if not (math.isfinite(slip) and slip < margin):
        return False
    carried = row.get("torque_secondary")
    if load_torque is not None and carried is not None:
        return float(carried) >= CARRIED_FRACTION * load_torque
    return True


def run_overrides(base, ratio, torque, speed_rpm, clamp, end_time, model) -> dict:
    """Case overrides of one model run: the point, the clamping from [operating], a short run
    with its ramp and window set explicitly, and for the multibody model the belt the model runs
    there (pushbelt.simulation.segment_count_for: 8 segments on the smaller wrap, the physical
    count above 0.5 x the slip limit) and a step inside the model's stable estimate
    (multibody.simulate.stable_step, halved as its warning advises, at most the step "auto"
    takes, rounded down to a whole number of steps per sample)."""
    ov = {"operating.ratio": ratio, "operating.load_torque": torque,
          "operating.input_speed_rpm": speed_rpm,
          "operating.clamp_secondary": float(f"{clamp:.6g}"), "hydraulics.enabled": False,
          "solver.end_time": end_time, "solver.steady_window": round(0.3 * end_time, 9),
          "operating.load_ramp_start": round(0.08 * end_time, 9),
          "operating.load_ramp_duration": round(0.45 * end_time, 9),
          "belt.n_elements": base.belt.n_elements, "solver.step_size": base.solver.step_size}
    # every run has the same keys in the same order: one sweep table holds them all
    if model != "multibody":
        return ov
    from multibody.simulate import run_step
    from pushbelt.bind import belt_inputs
    from pushbelt.simulation import segment_count_for

    case = base.with_overrides(ov)
    ov["belt.n_elements"] = segment_count_for(case)  # 8 on the wrap, the validated range
    auto, stable = run_step(belt_inputs(base.with_overrides(ov)))
    # half the stable estimate, never above the step "auto" takes (with the band chain implicit
    # that is its accuracy step, multibody.simulate.IMPLICIT_CHAIN_SAFETY)
    limit = min(0.5 * stable, auto)
    given = case.solver.step_size  # a number caps the step; "auto" leaves it to the limit
    step = limit if given == "auto" else min(float(given), limit)
    # a whole number of steps per sample period (the first sample at t = 0, as the default)
    period = float(case.solver.sample_period)
    ov["solver.step_size"] = float(f"{period / math.ceil(period / step * (1 - 1e-12)):.12g}")
    return ov


@dataclass
class MapPoint:
    ratio: float
    torque: float
    speed_rpm: float
    search: ClampSearch
    analytic_limit: float   # analytic S = 1 secondary clamping [N]
    circuit_run: dict | None = None   # the run at the circuit's clamping


def multibody_map(base, grid, out_dir, *, margin=0.02, model="multibody", workers=None,
                  scheduler=None, progress=True, end_time=0.3, clamp_max=None,
                  with_circuit=True, rel_tol=0.05, factor=1.5):
    """Run the searches of every (ratio, torque, speed) of ``grid`` in rounds, each round one
    sweep of the next clamping of every active search into ``out_dir/runs``. Returns
    (rows of the map, rows of every run, sweep reports)."""
    from pathlib import Path

    from pushbelt.sweep import check_model, plan_points, run_sweep

    check_model(model)
    out = Path(out_dir)
    runs_dir = out / "runs"
    points = []
    for ratio, torque, speed in grid:
        case = case_at(base, ratio, torque, speed)
        f_lim = max(slip_limit_clamps(case, torque)[1], 1.0)
        top = clamp_max if clamp_max is not None else min(CLAMP_MAX_FACTOR * f_lim, 2e5)
        points.append(MapPoint(ratio, torque, speed,
                               ClampSearch(start=f_lim, lowest=min(0.1 * f_lim, top),
                                           highest=top, factor=factor,
                                           rel_tol=rel_tol), f_lim))
    runs, reports = [], []

    def run_round(requests):
        """requests: [(map point, clamp, kind)] -> their table rows, in order."""
        overrides = [run_overrides(base, p.ratio, p.torque, p.speed_rpm, clamp, end_time, model)
                     for p, clamp, _ in requests]
        planned = plan_points(base, overrides, model)
        report = run_sweep(planned, runs_dir, model, workers=workers, scheduler=scheduler,
                           progress=progress)
        reports.append(report)
        if report.signal is not None:
            raise KeyboardInterrupt(report.signal)
        table = _rows_by_id(runs_dir)
        ids = {_key(p.overrides): p.id for p in planned}
        rows = []
        for (p, clamp, kind), ov in zip(requests, overrides):
            pid = ids[_key(_validated(base, ov))]
            row = dict(table.get(pid, {}))
            row.update(_losses_of(runs_dir, pid))
            row.update({"point_id": pid, "ratio": p.ratio, "torque": p.torque,
                        "speed_rpm": p.speed_rpm, "clamp": float(ov["operating.clamp_secondary"]),
                        "kind": kind, "n_elements_run": ov["belt.n_elements"],
                        "step_size_run": ov["solver.step_size"],
                        "feasible": feasible(row, margin, p.torque)})
            rows.append(row)
        runs.extend(rows)
        return rows

    while True:
        requests = []
        for p in points:
            clamp = p.search.next()
            if clamp is not None:
                requests.append((p, clamp, "search"))
        if not requests:
            break
        for (p, clamp, _), row in zip(requests, run_round(requests)):
            p.search.record(row["clamp"], row["feasible"])
    if with_circuit:
        requests = []
        for p in points:
            case = case_at(base, p.ratio, p.torque, p.speed_rpm)
            w_p = case.operating.input_speed
            w_s = w_p / p.ratio
            requests.append((p, circuit_at(case, w_p, w_s).clamp_secondary, "circuit"))
        for (p, _, _), row in zip(requests, run_round(requests)):
            p.circuit_run = row
    rows = [_map_row(base, p, runs, margin) for p in points]
    return rows, runs, reports


def _run_limits(case, p: MapPoint, best, f_s, f_p):
    """(limiting pulley, thrust ratio, eq.-22 clamping) of the element model's own run at the
    required clamping: the pulley whose traction coefficient T cos(alpha) / (2 F R) is nearer
    mu limits, and the S = 1 secondary clamping with the run's thrust ratio F_p / F_s instead
    of the analytic model's, max(F_lim,s, F_lim,p / tau) (eq. 22 on each pulley). None where
    the run has no primary clamping (a stand-in model)."""
    if not best or f_s is None or f_p is None or f_s <= 0.0:
        return None, None, None
    tau = f_p / f_s
    f_lim_p, f_lim_s = slip_limit_clamps(case, p.torque)
    traction = {k: _num(best.get(f"traction_{k}")) for k in ("primary", "secondary")}
    limiting = None
    if None not in traction.values():
        limiting = max(traction, key=lambda k: abs(traction[k]))
    return limiting, tau, max(f_lim_s, f_lim_p / tau)


def _validated(base, ov):
    """The overrides as the case holds them (plan_points stores validated values)."""
    from pushbelt.case import split_key

    case = base.with_overrides(ov)
    out = {}
    for key in ov:
        section, name = split_key(key)
        out[key] = getattr(getattr(case, section), name)
    return out


def _key(ov: dict) -> tuple:
    return tuple(sorted((k, repr(v)) for k, v in ov.items()))


def _rows_by_id(runs_dir) -> dict:
    from pushbelt.sweep_table import read_table

    return {r["point_id"]: r for r in read_table(runs_dir)}


def _losses_of(runs_dir, pid) -> dict:
    """The loss keys of a run's summary.json (the sweep table holds the contract's keys)."""
    import json

    from pushbelt.losses import LOSS_KEYS

    path = runs_dir / "points" / pid / "summary.json"
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    return {k: data.get(k) for k in LOSS_KEYS if k in data}


def _map_row(base, p: MapPoint, runs, margin) -> dict:
    case = case_at(base, p.ratio, p.torque, p.speed_rpm)
    w_p = case.operating.input_speed
    w_s = w_p / p.ratio
    circuit = circuit_at(case, w_p, w_s)
    f_s = p.search.result
    best = next((r for r in runs if r["kind"] == "search" and r["ratio"] == p.ratio
                 and r["torque"] == p.torque and r["speed_rpm"] == p.speed_rpm
                 and f_s is not None and r["clamp"] == f_s), None)
    f_p = _num(best.get("clamp_primary")) if best else None
    limiting, tau_run, f_lim_run = _run_limits(case, p, best, f_s, f_p)
    primary_source = "run"
    if f_p is None and f_s is not None:  # a model without a primary: the analytic thrust ratio
        f_p = f_s * analytic_clamps(case, p.torque, 1.0)[2]
        primary_source = "analytic thrust ratio"
    supplied, limit, p_p, p_s = None, "", None, None
    if f_s is not None and f_p is not None:
        p_p, p_s = pressures(case, f_p, f_s, w_p, w_s)
        supplied, limit = supply_check(p_p, p_s, circuit)
    elif p.search.state == "unbracketed":
        supplied, limit = False, "no clamping up to the largest allowed carries the torque"
    c = p.circuit_run or {}
    return {"ratio": p.ratio, "torque": p.torque, "speed_rpm": p.speed_rpm,
            "clamp_secondary_required": f_s, "clamp_primary_required": f_p,
            "p_secondary_required_bar": None if p_s is None else p_s / 1e5,
            "p_primary_required_bar": None if p_p is None else p_p / 1e5,
            "supplied": supplied,
            "efficiency_at_required": _num(best.get("efficiency")) if best else None,
            "efficiency_at_circuit": _num(c.get("efficiency")),
            "efficiency_transmission_at_required":
                _num(best.get("efficiency_transmission")) if best else None,
            "efficiency_transmission_at_circuit": _num(c.get("efficiency_transmission")),
            "model": "multibody", "slip_margin": margin,
            "slip_at_required": _num(best.get("slip")) if best else None,
            "slip_at_circuit": _num(c.get("slip")),
            "clamp_limit_secondary": p.analytic_limit,
            "clamp_required_over_analytic": None if f_s is None else f_s / p.analytic_limit,
            "limiting_pulley": limiting, "thrust_ratio_at_required": tau_run,
            "clamp_limit_run_thrust": f_lim_run,
            "clamp_required_over_run_thrust":
                None if f_s is None or f_lim_run is None else f_s / f_lim_run,
            "bracket_low": p.search.lo, "bracket_high": p.search.hi,
            "clamp_secondary_circuit": _num(c.get("clamp")),
            "line_pressure_bar": circuit.line_pressure / 1e5, "supply_limit": limit,
            "clamp_primary_source": primary_source,
            "search": p.search.state, "runs": len(p.search.tried)}


# --- input checks -----------------------------------------------------------------------------
def check_inputs(base, ratios, torques, speeds, model, safety, margin):
    """Refuse bad input before any work (CaseError, exit 2), naming option, value and range."""
    v = base.variator
    if model not in MODELS:
        raise CaseError("--model", model, f"must be one of {', '.join(MODELS)}")
    for r in ratios:
        if not (math.isfinite(r) and v.ratio_min <= r <= v.ratio_max):
            raise CaseError("--ratio", r, f"must be in the case's ratio range [{v.ratio_min:g}, "
                            f"{v.ratio_max:g}]")
    for t in torques:
        if not (math.isfinite(t) and 0.0 <= t <= 5000.0):
            raise CaseError("--torque", t, "must be in [0, 5000] N m")
        if model == "multibody" and t <= 0.0:
            raise CaseError("--torque", t, "must be in (0, 5000] N m for the multibody model "
                            "(no clamping is needed to carry no torque)")
    for n in speeds:
        if not (math.isfinite(n) and 1.0 <= n <= 20000.0):
            raise CaseError("--speed-rpm", n, "must be in [1, 20000] rpm")
    if not (math.isfinite(safety) and 1.0 <= safety <= 10.0):
        raise CaseError("--safety", safety, "must be in [1, 10]")
    if not (math.isfinite(margin) and 0.0 < margin < 1.0):
        raise CaseError("--slip-margin", margin, "must be in (0, 1) (a slip fraction)")
