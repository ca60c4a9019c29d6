"""Run the multibody belt: set up from the bound inputs, integrate, record, watch for divergence,
stop cleanly.

The inputs are multibody.inputs.BeltInputs (bound from a case by pushbelt.bind). One Exudyn
SolveDynamic call covers the run (:class:`_BeltRun` holds its state and the callbacks). The
single force user function (with Velocity Verlet a pre-step function) calls the compiled
kernel, records a sample when the sample time is reached, asks an optional clamping provider
(multibody.clamping.ClampingProvider) for both clamping forces every coupling interval, and
raises to stop the solver when the kernel's watchdog trips or a stop (SIGINT / SIGTERM) is
requested; whatever was recorded up to then is kept. Under "force" or "hydraulic" primary
control (issue 14) it also reads the equilibrium before the release (multibody.release).
"""
from __future__ import annotations

import contextlib
import dataclasses
import math
import os
import sys
import time
import warnings
from dataclasses import dataclass

import numpy as np

from multibody import kernel as K
from multibody.clamping import couple
from multibody.layout import build_layout, closing_path, effective_radius
from multibody.parameters import BeltInputError, belt_parameters
from multibody.result import IX, SCALARS, SHEAVE_SERIES, BeltResult
from multibody.segment_limits import (  # noqa: F401  (the model's limits, named here too)
    MAX_ELEMENTS_PER_SEGMENT, MIN_SEGMENTS_PER_WRAP, check_segment_count,
    smallest_segment_count)

# explicit schemes whose forces can be set once per step in a pre-step function (Velocity
# Verlet evaluates them once per step, at the new positions and the half-step velocities)
ONE_EVALUATION_SCHEMES = ("VelocityVerlet",)
# solver.step_size = "auto" (auto_target): a share of each part of the stable-step estimate
# (step_limits), each share measured where its part sets the step (5 ms runs, load ramped in):
# - STEP_SAFETY of the oscillation limit 2 / omega_max (band chain, contacts): the estimate sits
#   within a few per cent of the true limit. Default 60 segments (3 band nodes per segment):
#   estimate 8.69e-7 s, 0.95 x runs (power balance -0.01 %), 1.05 x diverges; 156 segments:
#   5.36e-7 s, 0.95 x completes with a power balance of -7.8 %, 1.1 x diverges; 400 segments:
#   2.14e-7 s, 0.93 x -0.10 %, 1.1 x diverges. 0.8 keeps a 20 % margin (clean at all three);
# - FRICTION_SAFETY of the friction regularisation's limit 2 m / c (c = mu N / v_eps): it is an
#   accuracy limit, not a divergence (the friction force is bounded by mu N, an explicit step
#   beyond 1 m / c flips the sliding velocity's sign each step and the friction chatters); at
#   48 kN (60 segments, 0.1 s run) the power balance error is -4.3 % at 0.8 of it, -0.05 % at
#   0.6 and -0.01 % at 0.5, with slip 0.354 / 0.313 / 0.307 %: 0.5 (the h c / m < 1 of a
#   linear damper) keeps a margin below the 0.6 that was measured clean.
AUTO_STEP = "auto"
# solver.band_integration: the band nodes on their own substeps (multibody.kernel.band_substeps),
# on the solver's step with the chain's stiffness implicit (multibody.kernel.band_implicit), or
# the solver's bodies on its step
BAND_SUBSTEPS, BAND_IMPLICIT, BAND_IN_SOLVER = "substeps", "implicit", "solver"
# at most this many band substeps per solver step: the segments take the band's force once per
# solver step, which biases the belt by O(step) (kernel.band_substeps): measured at i = 1,
# 0.4 x the slip limit against the band on the solver's step at half its stable step, 2
# substeps band tension +4.3 %, thrust ratio -3.9 % (within the 5 % the physics is held to at
# all four points of issue 13), 3: +6.5 / -6.9 %, 4: +7.9 / -9.8 %
MAX_BAND_SUBSTEPS = 2
STEP_SAFETY = 0.8
FRICTION_SAFETY = 0.5
# with the band chain implicit (solver.band_integration = "implicit") "auto" takes at most this
# share of a band node's saddle limit (band_step_limit(..., implicit_chain=True), 1.60e-6 s at
# any segment count): an accuracy limit, as FRICTION_SAFETY's. The belt runs stably up to
# STEP_SAFETY of it, but its band tension moves linearly with the step, through the implicit
# friction (its backward-Euler error grows with the regularisation's rate mu N / (v_eps m)),
# in either band mode alike. Measured (72 segments, i = 1, 0.4 x the slip limit, 0.2 s, the
# largest tension; tests/integration/test_multibody_belt.py asks < 2 % for a halved step):
#   implicit, share 0.8 / 0.65 / 0.55 / 0.4 / 0.275: 2171 / 2143 / 2122 / 2093 / 2065 N;
#   band on the solver's step, 5.95e-7 / 2.98e-7 s: 2084 / 2050 N (-1.6 %);
#   implicit, 5.95e-7 / 2.98e-7 s: 2084 / 2039 N (-2.2 %, over the 2 %: not the default);
#   with v_eps = 0.01 m/s instead of 0.003: 0.8 / 0.4: 2074 / 2048 N (-1.3 % instead of -3.6 %);
#   with the band friction at 0.02 instead of 0.09: 0.8 / 0.4: 2202 / 2118 N (the flanks' then).
# 0.375 is the step the band on the solver's step takes at 72 segments (5.95e-7 s; there the
# two modes give the same belt), the one every reduced-belt rule was measured at, at any count.
IMPLICIT_CHAIN_SAFETY = 0.375
# with the flowing band (belt.band_model = "flow", kernel.band_flow) "auto" takes at most this
# share of its stable step (flow_band_step_limit), an accuracy step as above. Measured at 156
# segments, i = 1, 0.25 s (README "The flowing band"): at 0.8 of the limit (1.61e-6 s) the slip
# was 18 % lower and the thrust ratio 8 % lower than at 0.29 of it; at 0.25 (5.03e-7 s), 0.8 x
# the slip limit, half the step moves the slip by 0.06 % and the band tension by 0.5 %
FLOW_STEP_SHARE = 0.25


class SimulationDiverged(RuntimeError):
    """The run diverged or failed (exit status 3); the result recorded so far is attached."""

    exit_status = 3

    def __init__(self, message: str, result: BeltResult | None = None):
        super().__init__(message)
        self.result = result


class _Stop(Exception):
    """Raised inside the force function to end the solve."""


@dataclass
class StopRequest:
    """Set ``requested`` (e.g. from a signal handler) to end a run cleanly at the next step."""

    requested: bool = False
    reason: str = ""


def band_step_limit(params, layout, implicit_chain: bool = False) -> float:
    """2 / omega of the band chain on its saddles, sqrt((4 EA / l0 + k_sad) / m_node): a node
    between two links at their axial wave's highest mode, on a held saddle (the step limit of
    the band nodes, on the solver's step or on their own substeps).

    With the chain implicit (kernel.band_implicit) only the saddle contact is explicit: the
    nodes of a segment (its share and the one passing a junction) against the segment's recoil,
    omega^2 = k_sad (1 / m_node + (n_b + 1) / m_seg), n_b nodes per segment, with the central
    difference's limit for a damped mode, 2 / omega (sqrt(1 + zeta^2) - zeta), zeta of c_sad.
    Measured (default case, 0.03 s, load ramped in): estimate 1.60e-6 s at 72 and 156
    segments; 1.45e-6 s runs at both, 1.52e-6 s diverges at 156 and runs at 72 with the band
    tension 21 % up (ringing)."""
    k_sad, m_b = params.saddle_stiffness, params.band_node_mass
    if implicit_chain:
        per_segment = params.n_band_nodes / params.n_segments
        omega = math.sqrt(k_sad * (1.0 / m_b + (per_segment + 1.0) / params.segment_mass))
        zeta = params.saddle_damping / (2.0 * math.sqrt(k_sad * m_b))
        return 2.0 / omega * (math.sqrt(1.0 + zeta * zeta) - zeta)
    k_band = params.band_axial_stiffness / layout.band_rest_length
    return 2.0 / math.sqrt((4.0 * k_band + k_sad) / m_b)


def flow_band_step_limit(params) -> float:
    """2 / omega of a segment between its neighbours with the flowing band
    (kernel.band_flow): where the band sticks on the saddles each span ties two segments with
    EA / p, beside the face contacts' 2 k_e, so the alternating mode of a wrap has
    omega^2 = 4 (EA / p + 2 k_e) / m (m with the band's share), with the central difference's
    limit for a damped mode, 2 / omega (sqrt(1 + zeta^2) - zeta), zeta of the span damping."""
    k_span = params.band_axial_stiffness / params.pitch
    m = params.segment_mass
    omega = 2.0 * math.sqrt((k_span + 2.0 * params.element_stiffness) / m)
    zeta = params.band_damping_ratio
    return 2.0 / omega * (math.sqrt(1.0 + zeta * zeta) - zeta)


def flow_span_damping(params) -> float:
    """The flowing band's damping per unit strain rate [N s]: band.damping_ratio of critical
    for a span EA / p between two segments (2 zeta sqrt(k m / 2) p)."""
    k_span = params.band_axial_stiffness / params.pitch
    return (params.band_damping_ratio * 2.0 * math.sqrt(k_span * 0.5 * params.segment_mass)
            * params.pitch)


def step_limits(params, layout, sheave=None, substeps: bool = False,
                stop=None, implicit_chain: bool = False) -> tuple[float, float]:
    """The two parts of the explicit step limit: 2 / omega_max for the stiffest modes (band
    chain on its saddle, :func:`band_step_limit`, MAX_BAND_SUBSTEPS times it when the band
    takes its own substeps, the saddle alone when the chain is implicit; face contacts; wedge;
    with elastic sheaves their deformation modes,
    ``sheave`` = (largest modal stiffness [N m/rad], modal inertia [kg m^2]) from
    :func:`sheave_modes`; with end stops ``stop`` = (stiffness [N/m], sheave mass [kg])), and
    2 m / c for the friction regularisation (a damper of rate
    c / m = mu N / (v_eps m))."""
    m_b, m_s = params.band_node_mass, params.segment_mass
    k_rad = 2.0 * params.wedge_stiffness * math.sin(params.half_wedge_angle) ** 2
    omegas = [2.0 * math.sqrt(2.0 * params.element_stiffness / m_s),
              math.sqrt(4.0 * k_rad / m_s)]
    if params.flowing_band:  # no band nodes: a segment on its spans (flow_band_step_limit)
        omegas.append(2.0 / flow_band_step_limit(params))
        # and its tilt on the saddle's support (kernel.band_flow.saddle_tilt): never the
        # smallest (6.3e-6 s at 72 segments, 1.0e-5 s at 156), kept for the estimate's sake
        omegas.append(math.sqrt(params.saddle_tilt_stiffness / params.segment_inertia))
    else:
        band = band_step_limit(params, layout, implicit_chain)
        omegas.append(2.0 / (band * MAX_BAND_SUBSTEPS if substeps else band))
    if stop is not None:  # an end stop pressed by its sheave: k / m_sheave
        omegas.append(math.sqrt(stop[0] / stop[1]))
    if sheave is not None and sheave[0] > 0.0:
        # a deformation coordinate on its own spring and on every flank point of the belt
        # (an upper bound: all 2 n points at the full lever), dD/dc = R_g / (sin a cos a)
        alpha = params.half_wedge_angle
        lever = max(layout.r_running) / (math.sin(alpha) * math.cos(alpha))
        k_contact = 2.0 * params.n_segments * k_rad * lever ** 2
        omegas.append(math.sqrt((sheave[0] + k_contact) / sheave[1]))
    # friction acts like a damper c = mu N / v_eps: explicit stability needs h c / m < 2; on the
    # smaller pulley a segment takes the radial load T l / R, a band node its share of it
    dphi = params.segment_length / min(layout.r_running)
    per_node = params.n_band_nodes / params.n_segments
    rate_band = (params.band_friction * layout.tension0 * dphi / per_node
                 / (params.friction_velocity * m_b))
    # two flank points, two flanks each: 2 mu N per point with N = T dphi / (4 sin(alpha))
    rate_wedge = (params.friction * layout.tension0 * dphi / math.sin(params.half_wedge_angle)
                  / (params.friction_velocity * m_s))
    return 2.0 / max(omegas), 2.0 / max(rate_band, rate_wedge)


def implicit_friction(solver, force_user_function: bool = False) -> bool:
    """Whether a run takes its friction with each contact's end-of-step velocity (kernel:
    wedge.flank_friction, band.node_friction): the one-evaluation schemes whose forces are set
    once per step. Multi-stage schemes (RK44, ...) and a force user function keep the explicit
    law, whose rate limits the step."""
    return solver.integrator in ONE_EVALUATION_SCHEMES and not force_user_function


def band_in_kernel(solver, force_user_function: bool = False) -> bool:
    """Whether the kernel integrates the band nodes itself (solver.band_integration =
    "substeps", :func:`band_substeps`, or "implicit", :func:`band_implicit`): with the
    one-evaluation schemes only, whose forces are set once per step."""
    return (implicit_friction(solver, force_user_function)
            and solver.band_integration in (BAND_SUBSTEPS, BAND_IMPLICIT))


def band_substeps(solver, force_user_function: bool = False) -> bool:
    """Whether the kernel integrates the band nodes in substeps of the solver's step
    (solver.band_integration = "substeps", multibody.kernel.band_substeps)."""
    return (band_in_kernel(solver, force_user_function)
            and solver.band_integration == BAND_SUBSTEPS)


def band_implicit(solver, force_user_function: bool = False) -> bool:
    """Whether the band chain's stiffness is implicit (solver.band_integration = "implicit",
    multibody.kernel.band_implicit): the kernel carries the band nodes on the solver's step."""
    return (band_in_kernel(solver, force_user_function)
            and solver.band_integration == BAND_IMPLICIT)


def explicit_run_limits(params, layout, inputs, force_user_function: bool = False
                        ) -> tuple[float, float]:
    """The :func:`step_limits` of a run of these inputs, the friction's as if it were
    explicit: the band chain's as it is when the band nodes are the solver's,
    MAX_BAND_SUBSTEPS times it when they take their own substeps."""
    pul = inputs.pulleys
    stop = (pul.end_stop_stiffness, pul.sheave_mass) if pul.end_stop_ratios else None
    return step_limits(params, layout, sheave_modes(inputs),
                       band_substeps(inputs.solver, force_user_function), stop,
                       band_implicit(inputs.solver, force_user_function))


def run_limits(params, layout, inputs, force_user_function: bool = False
               ) -> tuple[float, float]:
    """The :func:`explicit_run_limits` that bind a run of these inputs: the friction's only
    when it is explicit."""
    return usable_limits(explicit_run_limits(params, layout, inputs, force_user_function),
                         implicit_friction(inputs.solver, force_user_function))


def band_substep(h: float, params, layout) -> float:
    """The band's substep within a solver step h: h over the fewest whole substeps that keep
    it within STEP_SAFETY x :func:`band_step_limit` (the safety the band chain had on the
    solver's step)."""
    target = STEP_SAFETY * band_step_limit(params, layout)
    return h / max(1, math.ceil(h / target * (1.0 - 1e-12)))


def usable_limits(limits: tuple[float, float], implicit: bool) -> tuple[float, float]:
    """The :func:`step_limits` that bind a run: the friction's only when it is explicit."""
    return (limits[0], math.inf) if implicit else limits


def stable_step(params, layout, implicit: bool = True) -> float:
    """Largest explicit step: the modes' limit, and the friction's when it is explicit."""
    return min(usable_limits(step_limits(params, layout), implicit))


def auto_target(limits: tuple[float, float]) -> float:
    """The largest step "auto" allows: STEP_SAFETY x the modes' limit and FRICTION_SAFETY x
    the friction's (the measurements are at the two constants)."""
    modes, friction = limits
    return min(STEP_SAFETY * modes, FRICTION_SAFETY * friction)


def auto_step(target: float, sample_period: float, end_time: float) -> float:
    """The step of solver.step_size = "auto": the largest step up to ``target``
    (:func:`auto_target`) with a whole number of steps per sample period, so that every sample
    falls on a step and, when end_time is a whole number of sample periods, the run ends on one
    too (the solver takes round(end_time / h) steps); otherwise whole steps per run."""
    periods = end_time / sample_period
    whole = abs(periods - round(periods)) <= 1e-9 * max(1.0, periods)
    span = sample_period if whole else end_time
    h = span / math.ceil(span / target * (1.0 - 1e-12))
    # the very step the solver takes (multibody.system.solver_settings: end_time / its number of
    # steps), to the last bit: the pre-step's t - h is then exactly 0 at the first step
    return end_time / max(1, round(end_time / h))


def step_size_of(solver, limits: tuple[float, float], cap: float = math.inf) -> float:
    """The step a run uses: solver.step_size when it is a number, else :func:`auto_step` of
    the :func:`step_limits`, at most ``cap`` (:func:`accuracy_cap`)."""
    if solver.step_size == AUTO_STEP:
        return auto_step(min(auto_target(limits), cap), solver.sample_period, solver.end_time)
    return float(solver.step_size)


def accuracy_cap(params, layout, inputs, force_user_function: bool = False) -> float:
    """The largest step "auto" takes for accuracy rather than stability: with the band chain
    implicit, IMPLICIT_CHAIN_SAFETY x a band node's saddle limit; with the flowing band,
    FLOW_STEP_SHARE x its segment's limit; otherwise none (inf)."""
    if params.flowing_band:
        return FLOW_STEP_SHARE * flow_band_step_limit(params)
    if not band_implicit(inputs.solver, force_user_function):
        return math.inf
    return IMPLICIT_CHAIN_SAFETY * band_step_limit(params, layout, implicit_chain=True)


def run_step(inputs) -> tuple[float, float]:
    """(the step a run of these inputs uses, the stable-step estimate), from the set-up alone
    (no Exudyn): for a caller that needs the step before the run (a checkpoint interval in
    steps, a benchmark)."""
    params, layout, _, _ = prepare(inputs)
    limits = run_limits(params, layout, inputs)
    return (step_size_of(inputs.solver, limits, accuracy_cap(params, layout, inputs)),
            min(limits))


def sheave_modes(inputs):
    """(largest modal stiffness [N m/rad], modal inertia [kg m^2]) of the elastic sheaves'
    deformation coordinates (variator.sheave), None for rigid sheaves."""
    from variator import sheave as SH

    pul = inputs.pulleys
    if pul.sheave_deformation != "elastic":
        return None
    k = max(SH.modal_stiffness(c, pul.half_wedge_angle)
            for c in (*pul.tilt_compliance, *pul.opening_compliance))
    return k, SH.modal_inertia(pul.sheave_mass, pul.sheave_rim_radius, pul.half_wedge_angle)


def _sheave_parameters(inputs) -> dict:
    """The kernel's elastic-sheave slots (multibody.kernel.sheave): flag, modal stiffness
    K = 2 / (c cos^2 alpha) and damping 2 zeta sqrt(K J) per pulley and mode (variator.sheave);
    all 0 for rigid sheaves."""
    from variator import sheave as SH

    pul = inputs.pulleys
    if pul.sheave_deformation != "elastic":
        return {}
    alpha = pul.half_wedge_angle
    inertia = SH.modal_inertia(pul.sheave_mass, pul.sheave_rim_radius, alpha)
    out = {"sheave_elastic": 1.0}
    for j, side in enumerate("ps"):
        for mode, comp in (("open", pul.opening_compliance[j]), ("tilt", pul.tilt_compliance[j])):
            k = SH.modal_stiffness(comp, alpha)
            out[f"k_{mode}_{side}"] = k
            out[f"c_{mode}_{side}"] = SH.modal_damping(k, inertia, pul.deformation_damping)
    return out


def _initial_penetration(params, layout):
    """Radial wedge penetration of a packed arc segment in equilibrium with the band pressure
    (T0 - m' v_b^2) dphi less its own centrifugal force m v^2 / R."""
    k_rad = 2.0 * params.wedge_stiffness * math.sin(params.half_wedge_angle) ** 2
    out = []
    for r, w in zip(layout.r_running, layout.omega):
        dphi = 2.0 * math.atan(0.5 * params.segment_length / r)
        load = ((layout.tension0 - params.band_mass_per_length * layout.band_speed ** 2) * dphi
                - params.segment_mass * w * w * r)
        out.append(max(load, 0.0) / (2.0 * k_rad))
    return out


class _Recorder:
    """Preallocated sample storage, filled from the force function at each sample time."""

    def __init__(self, n, nb, n_samples, period, masses, step, band_coordinates: bool = True):
        self.period = period
        # a sample is taken at the first step within half a step of its time: the solver's
        # time accumulates rounding (1e-11 s after 5e5 steps), so an exact comparison would
        # take some samples one step late and miss the last one
        self.tolerance = 0.5 * step
        self.count = 0
        self.next_time = 0.0
        self.time = np.zeros(n_samples)
        self.scalars = np.zeros((n_samples, len(SCALARS)))
        self.pose = np.zeros((n_samples, n, 3), np.float32)
        self.vel = np.zeros((n_samples, n, 3), np.float32)
        self.seg = np.zeros((n_samples, n, len(K.SEG_COLS)), np.float32)
        self.band = np.zeros((n_samples, nb, 2), np.float32)
        self.bandf = np.zeros((n_samples, nb, len(K.BAND_COLS)), np.float32)
        self.n, self.nb = n, nb
        self.nbq = nb if band_coordinates else 0  # band nodes among the coordinates
        self.masses = masses
        self.n_rigid = len(masses) - (K.N_DRIVE - K.N_RIGID_DRIVE)  # before the deformation
        self.deformation = np.zeros((n_samples, K.N_DRIVE - K.N_RIGID_DRIVE))

    def record(self, t, q, qd, acc, seg_out, band_out, band_xy=None):
        """One sample; ``band_xy`` (nb, 2): the band points when they are not coordinates (the
        flowing band's saddle points)."""
        i = self.count
        if i >= len(self.time):
            return
        n, nb = self.n, self.nb
        self.time[i] = t
        self.pose[i] = q[:3 * n].reshape(n, 3)
        self.vel[i] = qd[:3 * n].reshape(n, 3)
        self.band[i] = (band_xy if band_xy is not None
                        else q[3 * n:3 * n + 2 * nb].reshape(nb, 2))
        self.seg[i] = seg_out
        self.bandf[i] = band_out
        d = 3 * n + 2 * self.nbq
        row = self.scalars[i]
        row[IX["theta_p"]:IX["theta_l"] + 1] = q[d:d + K.N_RIGID_DRIVE]
        row[IX["omega_p"]], row[IX["omega_s"]] = qd[d + K.D_THETA_P], qd[d + K.D_THETA_S]
        row[IX["v_p"]], row[IX["v_s"]] = qd[d + K.D_X_P], qd[d + K.D_X_S]
        row[IX["omega_m"]], row[IX["omega_l"]] = qd[d + K.D_THETA_M], qd[d + K.D_THETA_L]
        for name in ("work_in", "work_out", "work_diss", "work_clamp", "potential", "torque_in",
                     "torque_belt_p", "torque_belt_s", "torque_out", "clamp_p", "clamp_s",
                     "axial_p", "axial_s", "power_in", "power_out", "power_diss",
                     "power_clamp", "shaft_s", "ratio_geo", "int_torque_in",
                     "int_torque_belt_p", "int_torque_belt_s", "int_power_belt_s",
                     "int_clamp_p", "int_clamp_s", "int_omega_p", "int_omega_s",
                     "int_ratio_geo"):
            row[IX[name]] = acc[K.A[name]]
        # the rigid model's coordinates, then the sheaves' deformation (0 with rigid sheaves)
        r = self.n_rigid
        row[IX["kinetic"]] = 0.5 * (float(np.dot(self.masses[:r], qd[:r] * qd[:r]))
                                    + float(np.dot(self.masses[r:], qd[r:] * qd[r:])))
        self.deformation[i] = q[d + K.N_RIGID_DRIVE:d + K.N_DRIVE]
        self.count += 1
        self.next_time = self.count * self.period - self.tolerance

    def result(self, meta, status, message) -> BeltResult:
        c = self.count
        return BeltResult(time=self.time[:c].copy(), scalars=self.scalars[:c].copy(),
                          segment_pose=self.pose[:c].copy(), segment_velocity=self.vel[:c].copy(),
                          segment_forces=self.seg[:c].copy(), band_position=self.band[:c].copy(),
                          band_forces=self.bandf[:c].copy(), meta=meta, status=status,
                          message=message,
                          extra={SHEAVE_SERIES: self.deformation[:c].copy()})


@contextlib.contextmanager
def _stdout_to_stderr():
    """Exudyn's C++ core prints solver banners on stdout; keep stdout clean for --json."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def prepare(inputs):
    """Everything a run needs, derived from the bound inputs (no Exudyn yet): parameters,
    layout, kernel parameter vector and the initial drive state."""
    check_segment_count(inputs)
    params = belt_parameters(inputs)
    pul, drive, ctrl = inputs.pulleys, inputs.drive, inputs.control
    layout = build_layout(params, pul.center_distance, inputs.geometry.r_primary, ctrl.ratio,
                          drive.input_speed, ctrl.clamp_secondary,
                          inputs.segments.total_clearance)
    delta0 = _initial_penetration(params, layout)
    par = _kernel_parameters(inputs, params, layout, delta0)
    w_p, w_s = layout.omega
    q_drive = np.zeros(K.N_DRIVE)  # the sheaves' deformation coordinates start undeformed
    v_drive = np.zeros(K.N_DRIVE)
    v_drive[:K.N_RIGID_DRIVE] = [w_p, w_s, 0.0, 0.0, w_p, w_s]
    q0, v0 = initial_coordinates(layout, (q_drive, v_drive), not params.flowing_band)
    _equilibrate(params, layout, par, q0, v0, _initial_hints(layout, params.n_band_nodes),
                 ctrl.clamp_secondary)
    return params, layout, par, (q_drive, v_drive)


def _kernel_parameters(inputs, params, layout, delta0) -> np.ndarray:
    """The kernel's parameter vector (multibody.kernel.PAR_NAMES) for these inputs."""
    pul, drive, ctrl = inputs.pulleys, inputs.drive, inputs.control
    k_band = params.band_axial_stiffness / layout.band_rest_length
    m_b = params.band_node_mass
    omega_servo = 2000.0  # rad/s: speed servo bandwidth, far below 2 / h, above the shaft modes
    return K.make_par(
        seg_len=params.segment_length, flank_x=params.flank_point_offset,
        flank_y=params.flank_offset, face_h=params.face_height, band_h=params.band_height,
        ear_clear=params.ear_clearance, blend=params.saddle_blend,
        alpha=params.half_wedge_angle, mu=params.friction, mu_b=params.band_friction,
        k_w=params.wedge_stiffness, c_w=params.wedge_damping, k_e=params.element_stiffness,
        c_e=params.element_damping, k_sad=params.saddle_stiffness, c_sad=params.saddle_damping,
        v_eps=params.friction_velocity, k_band=k_band,
        c_band=params.band_damping_ratio * 2.0 * math.sqrt(k_band * 0.5 * m_b),
        l0_band=layout.band_rest_length, center_distance=pul.center_distance,
        rg0_p=layout.r_running[0] + delta0[0], rg0_s=layout.r_running[1] + delta0[1],
        delta0_p=delta0[0], delta0_s=delta0[1],
        servo_k=pul.primary_inertia * omega_servo ** 2,
        servo_d=2.0 * pul.primary_inertia * omega_servo, omega_set=drive.input_speed,
        theta_p0=0.0, drive_motor=1.0 if drive.motor else 0.0,
        motor_slope=drive.motor_speed_slope,
        shaft_k_p=drive.primary_shaft_stiffness, shaft_d_p=drive.primary_shaft_damping,
        shaft_k_s=drive.secondary_shaft_stiffness, shaft_d_s=drive.secondary_shaft_damping,
        load_torque=drive.load_torque, ramp_start=drive.load_ramp_start,
        ramp_duration=drive.load_ramp_duration, brake_omega=1.0,
        clamp_s=ctrl.clamp_secondary, ctrl_k=ctrl.ratio_control_gain,
        ctrl_i=ctrl.ratio_control_gain * 50.0, ratio_target=ctrl.ratio, ctrl_on=1.0,
        **_release_parameters(ctrl),
        sheave_damping=pul.sheave_damping, max_penetration=max(20.0 * max(delta0), 2e-4),
        max_band_strain=0.01, max_speed=20.0 * layout.belt_speed + 50.0,
        seg_mass=params.segment_mass, seg_inertia=params.segment_inertia, band_node_mass=m_b,
        friction_step=0.0, **_sheave_parameters(inputs),
        **_end_stop_parameters(inputs, params, layout), **_flow_parameters(params))


def _flow_parameters(params) -> dict:
    """The flowing band's slots (kernel.band_flow); nothing with band nodes."""
    if not params.flowing_band:
        return {}
    return {"band_flow": 1.0, "band_ea": params.band_axial_stiffness,
            "band_c_mat": flow_span_damping(params), "band_mpl": params.band_mass_per_length,
            "band_k_tilt": params.saddle_tilt_stiffness}


def make_run_buffers(params, layout, par, q, hint) -> K.KernelBuffers:
    """The kernel's buffers of a run of these parameters: with the flowing band its
    material placed on the spans at q, unstrained from the start tension T0
    (kernel.band_flow.place_band), and T0 for the first call's pressure."""
    if not params.flowing_band:
        return K.make_buffers(par, params.n_segments, hint)
    from multibody.kernel.band_flow import place_band

    buf = K.make_buffers(par, params.n_segments, hint, 1.0, layout.tension0)
    place_band(q, buf.scratch, buf.flow, params.band_height,
               layout.tension0 / params.band_axial_stiffness)
    return buf


def end_stop_travels(inputs, params, layout) -> tuple[float, float, float, float]:
    """The sheave travels [m] at the end stops (pulleys.end_stops): (primary open, primary
    closed, secondary open, secondary closed), each the travel that puts this belt's closing
    path (multibody.layout.closing_path) at the ratio of that end, from the start at x = 0:
    x = 2 tan(alpha) (R_run(end) - R_run(start)) (the groove law, kernel.wedge.groove). The
    primary closes (grows) towards ratio_min, the secondary towards ratio_max."""
    pul = inputs.pulleys
    two_ta = 2.0 * math.tan(pul.half_wedge_angle)
    radii = []
    for ratio, r_primary in zip(pul.end_stop_ratios, pul.end_stop_r_primary):
        path, _, _ = closing_path(params, pul.center_distance, r_primary, ratio,
                                  inputs.segments.total_clearance)
        radii.append((path.r_primary, path.r_secondary))
    (rp_min, rs_min), (rp_max, rs_max) = radii  # at ratio_min, at ratio_max
    rp0, rs0 = layout.r_running
    return (two_ta * (rp_max - rp0), two_ta * (rp_min - rp0),
            two_ta * (rs_min - rs0), two_ta * (rs_max - rs0))


def _end_stop_parameters(inputs, params, layout) -> dict:
    """The kernel's end-stop slots (kernel.drive.end_stops): stiffness, damping
    2 zeta sqrt(k m_sheave) and the four travels; nothing without stops."""
    pul = inputs.pulleys
    if not pul.end_stop_ratios:
        return {}
    p_lo, p_hi, s_lo, s_hi = end_stop_travels(inputs, params, layout)
    k = pul.end_stop_stiffness
    c = 2.0 * pul.end_stop_damping_ratio * math.sqrt(k * pul.sheave_mass)
    return {"stop_k": k, "stop_c": c, "stop_p_lo": p_lo, "stop_p_hi": p_hi,
            "stop_s_lo": s_lo, "stop_s_hi": s_hi}


def _release_parameters(ctrl) -> dict:
    """The kernel's "force" control slots (issue 14): the release time and the force after it
    (a number now; "auto" is set at the release by multibody.release.ReleaseWatch). Nothing
    under "ratio" or "hydraulic" control (there the circuit takes the primary over itself)."""
    if ctrl.primary_control != "force":
        return {}
    force = 0.0 if ctrl.clamp_primary == "auto" else float(ctrl.clamp_primary)
    return {"ctrl_release": ctrl.release_time, "clamp_p_set": force}


def initial_coordinates(layout, drive0, band: bool = True):
    """All coordinates and velocities at t = 0, in the kernel's order (``band`` False: the
    flowing band's, without band nodes)."""
    nb = len(layout.band_position) if band else 0
    q0 = np.concatenate([layout.segment_pose.ravel(), layout.band_position[:nb].ravel(),
                         drive0[0]])
    v0 = np.concatenate([layout.segment_velocity.ravel(), layout.band_velocity[:nb].ravel(),
                         drive0[1]])
    return q0, v0


def _initial_hints(layout, n_band_nodes):
    pose = layout.segment_pose[:, :2]
    d = np.linalg.norm(layout.band_position[:, None, :] - pose[None, :, :], axis=2)
    return np.argmin(d, axis=1).astype(np.int64)


def _equilibrate(params, layout, par, q, qd, hint, clamp_secondary):
    """Scale both pulleys' wedge pre-penetration so that the secondary's wedge reaction at t = 0
    equals the prescribed clamping force (the band keeps its no-load tension T0), and set the
    primary feed-forward force to the primary's reaction."""
    buf = make_run_buffers(params, layout, par, q, hint)
    for _ in range(30):
        buf.restart(hint)
        K.belt_forces(0.0, q, qd, *buf)
        axial_s = buf.acc[K.A_AXIAL_S]
        if axial_s <= 0.0:
            break
        factor = clamp_secondary / axial_s
        if abs(factor - 1.0) < 1e-12:
            break
        for j, key in ((1, "s"), (0, "p")):
            d0 = par[K.P[f"delta0_{key}"]]
            par[K.P[f"rg0_{key}"]] += (factor - 1.0) * d0
            par[K.P[f"delta0_{key}"]] = d0 * factor
    buf.restart(hint)
    K.belt_forces(0.0, q, qd, *buf)
    par[K.P_CLAMP_P_FF] = buf.acc[K.A_AXIAL_P]
    return buf.acc


def simulate(inputs, progress=None, stop: StopRequest | None = None, clamping=None,
             force_user_function: bool = False, checkpoint=None, resume=None) -> BeltResult:
    """Run the multibody belt of the bound inputs (multibody.inputs.BeltInputs).
    ``progress(fraction)`` is called about 200 times; ``stop.requested`` ends the run cleanly
    (status "incomplete"); ``clamping`` is an optional provider of both clamping forces
    (multibody.clamping.ClampingProvider, e.g. the hydraulic circuit the front door couples).
    ``checkpoint`` (multibody.checkpoint.Checkpointer) writes the run's state at step
    boundaries; ``resume`` (a checkpoint.Checkpoint of these inputs) continues from one.

    Raises SimulationDiverged (with the partial result) when the watchdog trips or Exudyn fails.
    """
    run = _BeltRun(inputs, progress, stop or StopRequest(), clamping, force_user_function,
                   checkpoint)
    if resume is not None:
        run.restore(resume)
    result = run.solve(resume is not None)
    if result.status == "diverged":
        raise SimulationDiverged(result.message, result)
    return result


def _state_view(getter) -> np.ndarray:
    """Exudyn's current solver state as a writable view (``copy=False``), fetched anew in each
    call, never kept: writing into it is Exudyn's SetODE2Coordinates_t / _tt without their
    element-by-element list conversion (7 us each per step at 72 segments, measured; the view
    costs 1 us), and a wrong size raises instead of corrupting the state."""
    return getter(copy=False)


class _BeltRun:
    """One run: the model built from the inputs, the kernel's buffers, the Exudyn system, the
    recorder, and the per-step work the solver calls back (:meth:`evaluate`, :meth:`pre_step`)."""

    def __init__(self, inputs, progress, stop, clamping, force_user_function, checkpoint):
        from multibody.system import build_system, solver_settings

        initial_forces = getattr(clamping, "initial_forces", None)
        if initial_forces is not None:  # the provider's secondary force sets the initial state
            inputs = dataclasses.replace(inputs, control=dataclasses.replace(
                inputs.control, clamp_secondary=float(initial_forces[1])))
        params, layout, par, drive0 = prepare(inputs)
        self.once_per_step = implicit_friction(inputs.solver, force_user_function)
        self.band_in_kernel = band_in_kernel(inputs.solver, force_user_function)
        self.implicit_chain = band_implicit(inputs.solver, force_user_function)
        explicit_limits = explicit_run_limits(params, layout, inputs, force_user_function)
        limits = usable_limits(explicit_limits, self.once_per_step)
        cap = accuracy_cap(params, layout, inputs, force_user_function)
        h = step_size_of(inputs.solver, limits, cap)  # "auto": from the model's estimate
        _warn_above_stable_step(h, limits, cap)
        if initial_forces is not None:  # a circuit sets both forces
            par[K.P_CTRL_ON] = 0.0
            par[K.P_CLAMP_P_EXT], par[K.P_CLAMP_S] = initial_forces
        self.params, self.layout, self.par = params, layout, par
        self.inputs_control = inputs.control
        self.sol = sol = inputs.solver
        self.h = h
        self.progress, self.stop, self.clamping, self.checkpoint = (progress, stop, clamping,
                                                                    checkpoint)
        self.state = {}  # why and when the solve was stopped; the next coupling time
        self.release = None  # "force" / "hydraulic" control: the equilibrium before the release
        if inputs.control.primary_control != "ratio":
            from multibody.release import ReleaseWatch

            self.release = ReleaseWatch(inputs.control, self.state)
        self.next_release = self.release.next_event if self.release is not None else math.inf
        n, nb = params.n_segments, params.n_band_nodes
        flowing = params.flowing_band
        self.q0, self.v0 = initial_coordinates(layout, drive0, not flowing)
        hints = _initial_hints(layout, nb)
        self.buf = make_run_buffers(params, layout, par, self.q0, hints)  # the run's arrays
        start = make_run_buffers(params, layout, par, self.q0, hints)  # t = 0 (metadata)
        K.belt_forces(0.0, self.q0, self.v0, *start)
        # the flowing band's saddle points, recorded as the band's points
        self.band_xy = self.buf.flow[:, K.FL_X:K.FL_Y + 1] if flowing else None
        self.next_progress = 0.0
        if self.once_per_step:  # friction with each contact's end-of-step velocity (issue 13)
            par[K.P_FRICTION_STEP] = h
        if self.implicit_chain:  # one band step per solver step, the chain implicit
            par[K.P_BAND_STEP] = h
            self.chain_work = np.zeros((nb, K.BAND_CHAIN_COLUMNS))
            self.chain_accel = np.zeros(2 * nb)
        elif self.band_in_kernel:  # the band nodes on the kernel's substeps (kernel.band_substeps)
            par[K.P_BAND_STEP] = band_substep(h, params, layout)
        if checkpoint is not None:
            self._require_step_boundaries()
        self.system = build_system(layout, params, drive_inertias(inputs), drive0,
                                   force_function=None if self.once_per_step else self.force,
                                   pre_step_function=self.pre_step if self.once_per_step
                                   else None,
                                   with_band=not (self.band_in_kernel or flowing))
        self.inverse_mass = 1.0 / self.system.masses
        masses = self.system.masses
        self.solver_index = np.arange(self.q0.size)  # the solver's coordinates in the kernel's
        self.band_part = slice(3 * n, 3 * n + 2 * nb)  # the band nodes' in the kernel's
        if self.band_in_kernel:
            ib, ip = self.band_part.start, self.band_part.stop
            self.solver_index = np.r_[0:ib, ip:self.q0.size]
            masses = np.concatenate([masses[:ib], np.full(2 * nb, params.band_node_mass),
                                     masses[ib:]])
        # the kernel's full state (band nodes included) and the solver's part of it
        self.q_now, self.qd_now = self.q0.copy(), self.v0.copy()
        self.q_to, self.q_from = self.q0.copy(), self.q0.copy()
        self.accel = np.zeros(self.solver_index.size)  # the accelerations the solver last used
        self.f_solver = np.zeros(self.solver_index.size)
        self.v_half = np.zeros(self.solver_index.size)  # the solver's half-step velocity
        self.v_new = np.zeros(self.solver_index.size)  # the completed half-kick (band in kernel)
        n_samples = int(math.floor(sol.end_time / sol.sample_period + 1e-9)) + 1
        self.recorder = _Recorder(n, nb, n_samples, sol.sample_period, masses, self.h,
                                  band_coordinates=not flowing)
        self.meta = _metadata(inputs, params, layout, par, start.acc, self.h, limits,
                              explicit_limits[1])
        self.meta["step_accuracy_cap"] = cap if math.isfinite(cap) else None
        self.settings = solver_settings(sol.end_time, self.h)
        it = self.settings.timeIntegration
        self.h_solver = it.endTime / it.numberOfSteps
        self.wall_before = 0.0  # wall time spent before a resumed run's checkpoint
        self.wall0 = time.perf_counter()

    # --- what the solver calls ------------------------------------------------------------
    def evaluate(self, t, qa, qda):
        """Kernel, watchdog, recording, stop request and clamping coupling at one state."""
        buf, acc = self.buf, self.buf.acc
        if t >= self.next_release:  # readings of the equilibrium before the release
            self.release(t, acc, self.par)
            self.next_release = self.release.next_event
        K.belt_forces(t, qa, qda, *buf)
        if acc[K.A_STATUS] != K.OK:  # before recording: keep only healthy samples
            self._stop_at(t, "diverged", "watchdog")
        if t >= self.recorder.next_time:
            self.recorder.record(t, qa, qda, acc, buf.seg_out, buf.band_out, self.band_xy)
            if self.progress is not None and t >= self.next_progress:
                self.progress(t / self.sol.end_time)
                self.next_progress = t + self.sol.end_time / 200.0
        if self.stop.requested and self.checkpoint is None:  # else at the next step boundary
            self._stop_at(t, "incomplete", "interrupted")
        if self.clamping is not None and t >= self.state.get("next_clamp", 0.0):
            couple(self.clamping, t, qa, qda, self.par, acc)
            self.state["next_clamp"] = t + self.clamping.interval
        return buf.f

    def force(self, mbs, t, item, q, q_t):
        """Force user function of the multi-stage schemes: forces at every stage."""
        return self.evaluate(t, np.asarray(q), np.asarray(q_t))

    def pre_step(self, mbs, t, generic):
        """Velocity Verlet with the forces set once per step (exactly the solver's scheme):
        Exudyn has just completed the last step's second half-kick with the previous step's
        forces; rebuild the half-step velocity, evaluate the forces at the new positions,
        complete the half-kick with them and hand them to the solver for the next step. With
        the band in the kernel (kernel.band_substeps) :meth:`_kernel_band_step` does it."""
        h, accel = self.h, self.accel
        data = mbs.systemData
        q = data.GetODE2Coordinates()
        if (self.checkpoint is not None and t <= self.sol.end_time
                and self.checkpoint.due(self.stop.requested)):
            self.save_checkpoint(t, q, data)  # at a step boundary (not after the last step)
        first = self.buf.acc[K.A_CALLS] == 0.0  # before the first step: nothing to complete
        v_half = self.v_half
        K.half_step_velocity(_state_view(data.GetODE2Coordinates_t), accel, h, first, v_half)
        if self.band_in_kernel:
            return self._kernel_band_step(mbs, t, generic, q, v_half, first)
        fvec = self.evaluate(t - h, q, v_half)  # Exudyn passes the end time of the step
        K.complete_kick(fvec, self.inverse_mass, accel, v_half, h, first,
                        _state_view(data.GetODE2Coordinates_t),
                        _state_view(data.GetODE2Coordinates_tt))
        mbs.SetObjectParameter(generic, "forceVector", fvec)
        return True

    def _kernel_band_step(self, mbs, t, generic, q_solver, v_half, first: bool):
        """:meth:`pre_step` with the band nodes in the kernel (kernel.band_substeps): the band
        catches up over the step just made (the segments and drive on the solver's drift from
        the last boundary), the kernel evaluates at the new boundary, the band takes its kick
        (half of one before the first step, as the solver's own first half-kick: f / m, or the
        implicit chain's accelerations, kernel.band_implicit) and the solver its share."""
        h, par, buf = self.h, self.par, self.buf
        q, qd = self.q_now, self.qd_now
        K.catch_up(q_solver, v_half, self.q_from, self.q_to, q, qd, *buf, first)
        fvec = self.evaluate(t - h, q, qd)
        h_band = par[K.P_BAND_STEP] * (0.5 if first else 1.0)
        if self.implicit_chain:  # the chain's modified mass (kernel.band_implicit)
            K.solve_chain(q, fvec, self.chain_accel, par, buf.band_out, self.chain_work,
                          self.band_part.start, par[K.P_BAND_STEP])
            band_accel, dt = self.chain_accel, h_band
        else:
            band_accel, dt = fvec[self.band_part], h_band / self.params.band_node_mass
        K.band_kick(fvec, band_accel, qd, self.band_part.start, dt, self.f_solver,
                    self.inverse_mass, self.accel, v_half, self.v_new, h)
        data = mbs.systemData
        if not first:
            np.copyto(_state_view(data.GetODE2Coordinates_t), self.v_new)
        np.copyto(_state_view(data.GetODE2Coordinates_tt), self.accel)
        mbs.SetObjectParameter(generic, "forceVector", self.f_solver)
        return True

    def _stop_at(self, t, reason, what):
        self.state["stop"] = reason
        self.state["time"] = t
        raise _Stop(what)

    # --- checkpoints (multibody.checkpoint) -------------------------------------------------
    @property
    def buffers(self) -> dict:
        """The arrays a checkpoint saves and restores in place (multibody.checkpoint.BUFFERS)."""
        b = self.buf
        return {"acc": b.acc, "hint": b.hint, "par": self.par, "accel": self.accel,
                "fvec": b.f, "seg_out": b.seg_out, "band_out": b.band_out, "scratch": b.scratch,
                "q_now": self.q_now, "qd_now": self.qd_now, "q_from": self.q_from,
                "flow": b.flow}

    def restore(self, resume) -> None:
        """Put a checkpoint's state in place of the initial one."""
        from multibody import checkpoint as CP

        self._require_step_boundaries()
        idx = self.solver_index  # the solver's initial state: the kernel's without the band
        CP.restore_run(resume, self.system.mbs, self.settings, self.q0[idx], self.v0[idx],
                       self.buffers, self.recorder, self.clamping, self.state)
        self.wall_before = float(resume.header.get("wall_time", 0.0))
        self.next_progress = resume.time
        self.meta["resumed_from"] = resume.time
        if self.release is not None:  # the readings restored with the run's state
            self.next_release = self.release.next_event

    def _require_step_boundaries(self) -> None:
        """Checkpoints exist only where the forces are set once per step (exit 2 otherwise)."""
        if not self.once_per_step:
            raise BeltInputError("solver.integrator", self.sol.integrator, "checkpoints are "
                                 "taken at the step boundaries of "
                                 + ", ".join(ONE_EVALUATION_SCHEMES))

    def save_checkpoint(self, t, q, data) -> None:
        from multibody import checkpoint as CP

        header, arrays = CP.capture(data, self.h_solver, q, self.buffers, self.recorder,
                                    self.clamping, self.state, self._wall())
        self.checkpoint.write(header, arrays, stop_requested=self.stop.requested)
        if self.stop.requested:  # a stop with checkpoints ends here, its state saved
            self._stop_at(t - self.h, "incomplete", "interrupted")

    def _wall(self) -> float:
        return self.wall_before + time.perf_counter() - self.wall0

    # --- the solve ----------------------------------------------------------------------------
    def solve(self, resumed: bool) -> BeltResult:
        """Integrate to the end time (or to a stop, or to a divergence); the result so far."""
        from multibody.system import SOLVERS

        mbs, solver = self.system.mbs, SOLVERS[self.sol.integrator]
        self.wall0 = time.perf_counter()
        status, message = "complete", ""
        if hasattr(self.stop, "start"):
            self.stop.start()  # from here a first signal asks for a clean stop
        try:
            with _stdout_to_stderr():
                if not resumed:
                    mbs.SolveDynamic(self.settings, solverType=solver)
                else:  # from the saved step time with the very same step size
                    from multibody import checkpoint as CP

                    CP.solve_resumed(mbs, self.settings, solver, self.h_solver)
                if self.once_per_step:  # forces, velocities and the last sample at the end
                    self.pre_step(mbs, self.sol.end_time + self.h, self.system.generic)
        except Exception as err:  # noqa: BLE001 - Exudyn wraps our _Stop in its own errors
            status, message = self._failure(err)
        acc = self.buf.acc
        self.meta["wall_time"] = self._wall()
        self.meta["force_calls"] = int(acc[K.A_CALLS])
        self.meta["primary_control"] = self.inputs_control.primary_control
        if self.release is not None:
            self.meta.update(self.release.metadata())
        result = self.recorder.result(self.meta, status, message)
        if hasattr(self.clamping, "series"):
            result.extra.update({f"hydraulics_{k}": v
                                 for k, v in self.clamping.series().items()})
            self.meta["hydraulics"] = True
        return result

    def _failure(self, err) -> tuple[str, str]:
        """Status and message of a solve that ended by an exception (a stop or a failure)."""
        cause = err.__cause__ or err.__context__
        if isinstance(cause, KeyboardInterrupt):  # raised in the force function: stop at once
            raise cause from None
        acc = self.buf.acc
        t_stop = self.state.get("time", float(acc[K.A_T_LAST]))
        if self.state.get("stop") == "incomplete":
            return "incomplete", f"interrupted at t = {t_stop:.6g} s ({self.stop.reason})"
        return "diverged", _divergence_message(acc, t_stop, self.state.get("stop"), cause or err,
                                               self.h, self.meta["stable_step"],
                                               self.buf.band_out, self.buf.hint)


def _warn_above_stable_step(h, limits, cap=math.inf) -> None:
    """A given step above the stable-step estimate runs, with this warning on stderr (and one
    in the summary's warnings, multibody.result.run_warnings)."""
    limit = min(limits)
    if h > limit:  # only a number given by the user can be above the estimate
        warnings.warn(step_warning(h, limit, min(auto_target(limits), cap)), stacklevel=4)


def _divergence_message(acc, t_stop, reason, err, h, limit, band_out, hint) -> str:
    """When, what and where the run failed, the likely cause and a step that would work;
    ``limit``: the run's own stable-step estimate (its friction scheme and sheaves included)."""
    safe = 0.5 * limit
    advice = (f"likely cause: solver.step_size = {h:g} s is too large for the contact stiffness "
              f"(stable limit about {limit:.2g} s, below which \"auto\" chooses); try "
              f"solver.step_size = {min(safe, h / 2):.2g}")
    if reason != "diverged":  # not our watchdog: an error in the solver or a user function
        text = " ".join(str(err).split())
        first = f"{type(err).__name__}: {text}" if text else type(err).__name__
        if h < limit:  # the step is inside the stable limit: do not blame it
            advice = (f"solver.step_size = {h:g} s is inside the stable limit (about "
                      f"{limit:.2g} s), so the step is probably not the cause")
        return f"the solver failed at t = {t_stop:.6g} s: {first}; {advice}"
    code = int(acc[K.A_STATUS])
    idx = int(acc[K.A_BAD_INDEX])
    value = acc[K.A_BAD_VALUE]
    what = {K.BAD_NUMBER: "a coordinate became NaN or infinite",
            K.BAD_PENETRATION: f"{K.KIND_NAMES[int(acc[K.A['bad_kind']])]} contact penetration "
                               f"{value * 1e3:.3g} mm",
            K.BAD_STRAIN: f"band strain {value:.3g}",
            K.BAD_SPEED: "a segment speed ran away"}.get(code, "unknown")
    where = f" at segment {idx}" if idx >= 0 else ""
    if code == K.BAD_STRAIN:  # bad_index is the deepest contact; name the stretched link
        tension = np.abs(band_out[:, K.B["tension"]])
        if np.isfinite(tension).all():
            j = int(np.argmax(tension))
            where = f" in band link {j} (over segment {int(hint[j])})"
    return f"diverged at t = {t_stop:.6g} s: {what}{where}; {advice}"


def drive_inertias(inputs) -> dict:
    """Inertias of the drive coordinates (multibody.system.add_bodies)."""
    from variator.sheave import modal_inertia

    pul, drive = inputs.pulleys, inputs.drive
    return {"primary": pul.primary_inertia, "secondary": pul.secondary_inertia,
            "sheave": pul.sheave_mass, "motor": drive.motor_inertia, "load": drive.load_inertia,
            "deformation": modal_inertia(pul.sheave_mass, pul.sheave_rim_radius,
                                         pul.half_wedge_angle)}


def step_warning(h: float, limit: float, auto: float) -> str:
    """The one-line warning of a given step above the stable-step estimate (on stderr)."""
    return (f"solver.step_size = {h:g} s is above the estimated stable limit {limit:.3g} s of "
            f"this belt (band chain, contacts, friction regularisation at this clamping): "
            f"expect divergence or an energy balance error; \"auto\" stays below "
            f"{auto:.2g} s")


def _metadata(inputs, params, layout, par, eq_acc, h, limits, explicit_friction_limit) -> dict:
    sol = inputs.solver
    return {
        "n_elements": params.n_segments, "n_band_nodes": params.n_band_nodes,
        "band_model": params.band_model,
        "physical_elements": inputs.segments.physical_elements, "pitch": params.pitch,
        "segment_length": params.segment_length, "segment_mass": params.segment_mass,
        "band_node_mass": params.band_node_mass, "half_wedge_angle": params.half_wedge_angle,
        "friction": params.friction, "r_running": list(layout.r_running),
        "r_effective": list(layout.r_effective), "wraps": list(layout.wraps),
        "omega0": list(layout.omega), "belt_speed": layout.belt_speed,
        "band_speed": layout.band_speed, "tension0": layout.tension0, "gap_placed": layout.gap,
        "clamp_primary0": float(eq_acc[K.A_AXIAL_P]),
        "clamp_secondary0": float(eq_acc[K.A_AXIAL_S]),
        "ratio": inputs.control.ratio, "load_torque": inputs.drive.load_torque,
        "step_size": h, "step_rule": "auto" if sol.step_size == AUTO_STEP else "given",
        "band_integration": sol.band_integration if par[K.P_BAND_STEP] > 0.0 else BAND_IN_SOLVER,
        "band_step": float(par[K.P_BAND_STEP]) or h,
        "band_step_limit": (flow_band_step_limit(params) if params.flowing_band else
                            band_step_limit(params, layout,
                                            band_implicit(sol) and par[K.P_BAND_STEP] > 0.0)),
        "stable_step_modes": limits[0], "stable_step_friction": explicit_friction_limit,
        "friction_scheme": "implicit" if math.isinf(limits[1]) else "explicit",
        "step_safety": STEP_SAFETY, "friction_safety": FRICTION_SAFETY,
        "integrator": sol.integrator,
        "sample_period": sol.sample_period,
        "end_time": sol.end_time, "window_start": sol.end_time - sol.steady_window,
        "window_end": sol.end_time, "stable_step": min(limits),
        "par": {name: float(par[i]) for i, name in enumerate(K.PAR_NAMES)},
        "r_effective_check": [float(effective_radius(params.segment_length, r))
                              for r in layout.r_running],
    }
