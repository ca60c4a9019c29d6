"""The case: every input of a run, as validated frozen dataclasses, TOML in and TOML out.

The defaults *are* the embedded default case: paper.md Tables 1 and 2, with each value the paper
lacks chosen and justified in its field's ``doc``. ``pushbelt case --default`` prints them.
Keys and units follow CONTRACT.md: suffixes ``_deg``, ``_rpm``, ``_bar``, ``_lpm`` at the edge,
plain SI otherwise. The case holds the values as written; they become SI once, where the case
is bound to the engines (pushbelt.bind), helped by two properties here: ``half_wedge_angle``
[rad] of [variator] and ``input_speed`` [rad/s] of [operating] (bar and l/min: bind).
"""
from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hydraulics.params import RPM  # the one home of the rpm -> rad/s factor
from pushbelt.case_hydraulics import HydraulicsSection
from pushbelt.case_losses import LossesSection
from pushbelt.case_timing import Timing, resolve_timing
from pushbelt.schema import AUTO, CaseError, Section, param, spec_of, suggest


@dataclass(frozen=True)
class VariatorSection(Section):
    name = "variator"
    center_distance: float = param(0.26, "paper Table 1", "m", 0.01, 2.0)
    belt_length: float = param(
        0.858, "chosen: 156 elements of 5.5 mm; closes 0.8-2.6 at C = 0.26 m with R_p = 29.1 mm "
        "at i = 2.6", "m", 0.0, 10.0, lo_open=True)
    ratio_min: float = param(0.8, "paper Table 1 (overdrive end)", "", 0.05, 20.0)
    ratio_max: float = param(2.6, "paper Figs. 12, 21 use i = 2.6 (ERRATA)", "", 0.05, 20.0)
    half_wedge_angle_deg: float = param(13.0, "paper Table 1 (theta there, alpha here)", "deg",
                                        0.0, 45.0, lo_open=True, hi_open=True)
    friction: float = param(0.15, "paper Table 1, element-sheave", "", 0.0, 1.0, lo_open=True)
    sheave_hub_radius: float = param(
        0.025, "chosen: smallest running radius the sheave allows (shaft and hub)", "m",
        0.0, 1.0, lo_open=True)
    sheave_rim_radius: float = param(
        0.085, "chosen: largest running radius the sheave allows (outer rim less the element "
        "height)", "m", 0.0, 1.0, lo_open=True)

    @property
    def half_wedge_angle(self) -> float:
        return math.radians(self.half_wedge_angle_deg)

    def check(self):
        if self.ratio_min >= self.ratio_max:
            raise CaseError(self.key("ratio_min"), self.ratio_min,
                            f"must be below variator.ratio_max = {self.ratio_max}")
        if self.sheave_hub_radius >= self.sheave_rim_radius:
            raise CaseError(self.key("sheave_hub_radius"), self.sheave_hub_radius,
                            f"must be below variator.sheave_rim_radius = {self.sheave_rim_radius}")


@dataclass(frozen=True)
class BeltSection(Section):
    name = "belt"
    n_elements: int = param(
        72, "chosen: the coarsest reduced belt the model allows (a segment stands for at most "
        "2.17 elements: at 60 segments, 2.6 each, efficiency at 0.4 x the slip limit misses the "
        "full belt's by 1.7-2.0 points, at 72 by 1.0; docs/reduction.md)", "", 3, 5000)
    reduced_belt_limits: str = param(
        "refuse", "DESIGN: a reduced belt (n_elements below the physical count) outside the "
        "range measured within the full belt's tolerances (loaded above 0.5 x its slip limit, "
        "a segment spanning more than 0.313 rad of the smaller running radius, or elastic "
        "sheaves below i = 0.9, where its held thrust ratio is 7-18 % off) is refused "
        "with exit 2 naming the smallest count (\"refuse\"), or runs with a warning in its "
        "summary (\"warn\": benchmarks, overload studies); at 0.8 x 72 segments slip 47 % more "
        "than the full belt (docs/reduction.md)", choices=("refuse", "warn"))
    element_thickness: float = param(5.5e-3, "paper Table 1 (t_seg)", "m", 1e-4, 0.05)
    element_mass: float = param(
        4.5e-3, "chosen: steel element about 24 x 12 mm with cut-outs, 5.5 mm thick", "kg",
        0.0, 1.0, lo_open=True)
    element_height: float = param(
        0.012, "chosen: radial height of an element (sets its in-plane inertia)", "m",
        0.0, 0.1, lo_open=True)
    total_clearance: float = param(
        0.5e-3, "chosen: typical end play of a new belt, 0.2-1 mm", "m", 0.0, 0.05)
    n_bands: int = param(6, "paper Table 1 (i_p)", "", 1, 40)
    band_thickness: float = param(2.1e-4, "paper Table 1 (t_ban)", "m", 0.0, 2e-3, lo_open=True)
    band_width: float = param(
        0.018, "chosen: two packs of 9 mm wide rings, combined", "m", 0.0, 0.2, lo_open=True)
    band_friction: float = param(
        0.09, "chosen: lubricated steel on steel, band on saddle", "", 0.0, 1.0)
    band_youngs_modulus: float = param(2.0e11, "maraging steel", "Pa", 1e9, 1e12)
    band_density: float = param(8000.0, "maraging steel", "kg/m^3", 100.0, 3e4)
    saddle_height: float = param(
        1.0e-3, "chosen: saddle above the rocking edge (pitch line)", "m", 0.0, 0.02)
    flank_offset: float = param(
        2.0e-3, "chosen: centre of the flank contact band below the rocking edge", "m", 0.0, 0.03)
    flank_half_height: float = param(
        3.0e-3, "chosen: half height b of the flank contact band (eq. 7-10); the report's flank "
        "sliding profile (the multibody flank contact is two points)", "m",
        0.0, 0.03, lo_open=True)
    face_contact_height: float = param(
        5.0e-3, "DESIGN: upper element-element face point above the rocking edge", "m",
        0.0, 0.03, lo_open=True)
    ear_clearance: float = param(
        1.0e-4, "DESIGN: radial clearance between the band pack and the element ears", "m",
        0.0, 0.01, lo_open=True)
    band_nodes_per_element: int = param(
        2, "DESIGN: the band nodes per element that contact.saddle_stiffness is given for; "
        "every segment, the full belt's too, runs at least 3 sharing that support "
        "(docs/reduction.md: with 2 a segment tips in the compressed arc; i = 1, 0.8 x: the "
        "full belt slipped 4.54 % with 2, 2.70 % with 3)", "", 1, 8)
    band_model: str = param(
        "nodes", "measured (issue 13): 'nodes': the band pack a chain of band nodes on the "
        "saddles (multibody.kernel.band), whose axial wave sets the step (~1 / N); 'flow' "
        "(experimental, opt in, Velocity Verlet, the physical count unless "
        "belt.reduced_belt_limits = 'warn'): a massless band on the saddles whose material flows "
        "over them against the band-saddle friction, its mass on the segments "
        "(multibody.kernel.band_flow): no band nodes, 'auto' 1.7 x the nodes' step at 156 "
        "segments and 0.42 x their cost, but against the band nodes at 156 segments slip +21 / "
        "-3 / +42 % at i = 1 0.4 x / 0.8 x / i = 2 0.4 x, band tension +2 to +13 % (README)",
        choices=("nodes", "flow"))

    @property
    def band_pack_thickness(self) -> float:
        return self.n_bands * self.band_thickness

    @property
    def band_mass_per_length(self) -> float:
        """m' of the band pack [kg/m]."""
        return self.band_density * self.band_pack_thickness * self.band_width

    @property
    def band_axial_stiffness(self) -> float:
        """EA of the band pack [N]."""
        return self.band_youngs_modulus * self.band_pack_thickness * self.band_width


@dataclass(frozen=True)
class ContactSection(Section):
    """Contact laws, each value per PHYSICAL element: a reduced segment standing for
    r = L / (t N) elements gets them combined as the elements combine (multibody.reduction,
    docs/reduction.md): wedge and saddle in parallel (k, c times r), faces in series (/ r).
    Palmgren's steel line-contact law delta = 3.84e-5 Q^0.9 / l^0.8 (mm, N, mm; Harris,
    Rolling Bearing Analysis) gives k = Q / (0.9 delta); the defaults are within a factor of
    5 of it (see each key) and were kept: the full belt's validation was made with them."""

    name = "contact"
    wedge_stiffness: float = param(
        5e8, "DESIGN: normal stiffness of one element flank on its sheave at each of its two "
        "flank points (front, back; the flank is 2 x this); Palmgren line contact along the "
        "cone generator, l = 2 b = 6 mm, Q = F_s / (n_wrap cos alpha) = 267 N per flank "
        "(i = 1, 8 kN, 30.7 elements on the wrap): delta = 1.4 um, k = 2.1e8 per flank "
        "(1.1e8 per point); Hertz half width 0.34 mm << t, so a line contact", "N/m",
        1e3, 1e12)
    wedge_damping: float = param(
        300.0, "DESIGN: per element flank point, as the stiffness (parallel over a segment)",
        "N s/m", 0.0, 1e7)
    element_stiffness: float = param(
        2e8, "DESIGN: one element face on the next at each of its two face points (rocking "
        "edge, upper point); Palmgren line contact over the element width l = 24 mm: "
        "6.5e8 / 7.3e8 / 7.9e8 at Q = 0.3 / 1 / 2 kN per point (flatness and the oil film, "
        "not in it, make real stacks softer)", "N/m", 1e3, 1e12)
    element_damping: float = param(
        300.0, "DESIGN: per element face point, as the stiffness (series over a segment)",
        "N s/m", 0.0, 1e7)
    saddle_stiffness: float = param(
        5e8, "chosen: one element saddle (and its ears) under each band node resting on it "
        "(belt.band_nodes_per_element nodes per element); Palmgren line contact of each of "
        "the two ring packs along the saddle, l = t = 5.5 mm, Q = T0 t / (2 R) = 67 N: "
        "delta = 0.43 um, k = 1.7e8 per pack, 3.4e8 per element", "N/m", 1e3, 1e12)
    saddle_damping: float = param(
        100.0, "chosen: per element saddle and band node, as the stiffness (parallel)",
        "N s/m", 0.0, 1e7)
    friction_velocity: float = param(
        0.003, "measured (issue 13; 60 segments, i = 1, 0.4 x the slip limit, friction taken "
        "with the end-of-step velocity so v_eps no longer sets the step): slip 1.260 / 1.026 / "
        "0.956 / 0.914 % at 0.03 / 0.01 / 0.003 / 0.001 m/s, so the regularisation's creep is "
        "about 0.06 points of slip at 0.003 (below the 0.1 asked) and 0.35 at the former 0.03; "
        "72 segments: 0.892 / 0.849 / 0.832 % at 0.003 / 0.001 / 0.0003 m/s. At 0.8 x the creep "
        "is the segments' sliding dither instead (docs/reduction.md): 72 segments slip 4.42 / "
        "3.95 / 4.23 % at 0.03 / 0.003 / 0.001 m/s, so a lower v_eps buys nothing there; the "
        "cost per step is the same. Creep-mode shifting (operating.primary_control 'force' or "
        "'hydraulic' on elastic sheaves) slides radially at 0.3-4 mm/s, mostly inside this "
        "regularisation: use 0.00075 there (shift rates within 5 % of 0.0003; at 0.003 the "
        "+10 % rate is 13 % low and 36 % steeper per log imbalance at +30 %, 10 % at 0.00075; "
        "docs/shifting.md)", "m/s", 1e-5, 1.0)
    band_damping_ratio: float = param(0.05, "DESIGN: about 5 % of critical per link", "", 0.0, 2.0)


# Sattler's Delta = 1e-3 rad at 20 kN, i = 1 on the default pulleys (see primary_tilt_compliance)
TILT_COMPLIANCE = 7.3e-7


@dataclass(frozen=True)
class PulleysSection(Section):
    name = "pulleys"
    primary_inertia: float = param(
        0.01, "chosen: primary pulley with its fixed sheave and shaft", "kg m^2", 1e-6, 100.0)
    secondary_inertia: float = param(
        0.01, "chosen: secondary pulley with its fixed sheave and shaft", "kg m^2", 1e-6, 100.0)
    sheave_mass: float = param(1.5, "DESIGN: moveable sheave mass", "kg", 1e-3, 100.0)
    sheave_damping: float = param(2e4, "DESIGN: axial damping of the moveable sheave", "N s/m",
                                  0.0, 1e8)
    ratio_control_gain: float = param(
        2e7, "chosen: primary sheave position controller stiffness", "N/m", 0.0, 1e12)
    motor_inertia: float = param(
        0.12, "chosen: 25 HP, 3000 rpm induction motor rotor (paper Sec. 5.1)", "kg m^2",
        1e-6, 100.0)
    motor_speed_slope: float = param(
        6.0, "chosen: induction motor torque per rad/s below its set speed (59 N m at 3 % slip)",
        "N m s/rad", 0.0, 1e6)
    load_inertia: float = param(0.05, "chosen: brake disc and coupling", "kg m^2", 1e-6, 100.0)
    primary_shaft_stiffness: float = param(
        2e4, "chosen: flexible coupling motor-primary", "N m/rad", 1.0, 1e9)
    primary_shaft_damping: float = param(5.0, "chosen", "N m s/rad", 0.0, 1e6)
    secondary_shaft_stiffness: float = param(
        2e4, "chosen: coupling secondary-brake", "N m/rad", 1.0, 1e9)
    secondary_shaft_damping: float = param(5.0, "chosen", "N m s/rad", 0.0, 1e6)
    # elastic sheaves (issue 14; multibody.kernel.sheave, variator.sheave)
    sheave_deformation: str = param(
        "rigid", "'rigid': the grooves keep their shape; 'elastic': each groove opens and tilts "
        "under the element forces (spiral running, Sattler 1999)", choices=("rigid", "elastic"))
    primary_tilt_compliance: float = param(
        TILT_COMPLIANCE, "Sattler 1999 / Carbone, Mangialardi, Bonsen, Tursi, Veenhuizen, MMT 42 "
        "(2007): Delta = 1e-3 rad at 20 kN, i = 1 (TU/e rig; their D = [1 + 0.02 (F_s/kN - 20)] "
        "1e-3 rad); half-angle per moment of one sheave's axial load, c = (Delta/2) / M with "
        "M = F R sin(psi/2)/(psi/2) = 20 kN x 53.79 mm x 2/pi = 684.9 N m (psi = pi at i = 1): "
        "c = 5e-4 / 684.9 = 7.30e-7; linear in the load here (Delta = 0.4e-3 rad at 8 kN, where "
        "CMM's fit gives 0.76e-3)", "rad/(N m)", 0.0, 1e-5)
    secondary_tilt_compliance: float = param(
        TILT_COMPLIANCE, "as pulleys.primary_tilt_compliance (the rig's pulleys alike)",
        "rad/(N m)", 0.0, 1e-5)
    primary_opening_compliance: float = param(
        0.0, "no sourced value: Sattler's beta(theta) = beta_0 + (Delta/2) sin(...) has no "
        "load-dependent uniform part (beta_0 is variator.half_wedge_angle_deg); 0 holds the "
        "uniform opening at 0 (a uniform half-angle change per N m of F R otherwise)",
        "rad/(N m)", 0.0, 1e-5)
    secondary_opening_compliance: float = param(
        0.0, "as pulleys.primary_opening_compliance", "rad/(N m)", 0.0, 1e-5)
    end_stops: str = param(
        "none", "'ratio_range': each moveable sheave stops at its travel for variator.ratio_min "
        "and ratio_max (the variator's range is where its mechanical stops sit: a shift that "
        "reaches one halts there, the stop taking what the clamping has beyond the belt's "
        "equilibrium); 'none' (the default, every earlier result as it was): the belt may run "
        "past the range, the sheave rim the only limit (left at A the rig's DCV shifts an "
        "elastic belt on to i = 0.37)", choices=("none", "ratio_range"))
    end_stop_stiffness: float = param(
        1e9, "chosen: a steel stop on the sheave hub, stiff against the clamping (94 kN, the "
        "rig's line pressure on the primary, presses it 0.09 mm, 0.23 mm of running radius) "
        "and its mode with the sheave mass (4 kHz) far from the explicit step (it is in the "
        "stable-step estimate)", "N/m", 1e6, 1e11)
    end_stop_damping_ratio: float = param(
        0.5, "chosen: the stop's damping as a ratio of critical with the sheave mass, so a "
        "sheave that reaches it settles in a few periods (0.2 ms) without rebound", "",
        0.0, 2.0)
    sheave_deformation_damping: float = param(
        0.05, "chosen: modal damping ratio of the sheave deformation modes (bolted steel "
        "structure, a few per cent of critical); modal inertia of both sheaves as thin discs "
        "(pulleys.sheave_mass, variator.sheave_rim_radius)", "", 0.0, 2.0)


@dataclass(frozen=True)
class OperatingSection(Section):
    name = "operating"
    ratio: float = param(1.0, "chosen: medium ratio, the best resolved wraps for a reduced belt",
                         "", 0.05, 20.0)
    input_speed_rpm: float = param(1600.0, "paper Sec. 4 (1600 rpm)", "rpm", 1.0, 20000.0)
    load_torque: float = param(
        50.0, "chosen: 0.4 x the slip-limit torque at 8 kN and i = 1", "N m", 0.0, 5000.0)
    clamp_secondary: float = param(8000.0, "paper Fig. 10 (1-8 kN)", "N", 0.0, 2e5, lo_open=True)
    drive: str = param("speed", "'speed': primary at input_speed_rpm; 'motor': through the "
                       "driveline (ERRATA 25-26)", choices=("speed", "motor"))
    # "number or auto" keys: the rule is in pushbelt.case_timing (0.02 and 0.08 s at end_time 0.25)
    load_ramp_start: float = param(
        AUTO, "auto: after the start transient, min(0.02 s, 0.08 x solver.end_time)", "s",
        0.0, 1e4, auto=True)
    load_ramp_duration: float = param(
        AUTO, "auto: the ramp ends at 0.4 x solver.end_time (before a longer explicit window: at "
        "2/3 of the time before it)", "s", 0.0, 1e4, auto=True)

    # ratio shifting (issue 14): what clamps the primary
    primary_control: str = param(
        "ratio", "'ratio': the controller holds operating.ratio throughout; 'force': it holds "
        "the ratio until the load ramp has ended and over operating.equilibrium_interval after "
        "it, then the primary is clamped by operating.clamp_primary and the belt shifts freely; "
        "'hydraulic': the same hold, then hydraulics.schedule drives the spool (A / B / neutral; "
        "needs hydraulics.enabled = true)", choices=("ratio", "force", "hydraulic"))
    clamp_primary: float = param(
        AUTO, "'force' control: the primary clamping force after the release; auto: the "
        "equilibrium force F_eq (the mean primary force of the ratio-held belt over "
        "operating.equilibrium_interval before the release, measured in the run) times "
        "(1 + operating.primary_force_step), a step relative to the steady state without "
        "knowing it in advance", "N", 0.0, 2e5, lo_open=True, auto=True)
    primary_force_step: float = param(
        0.0, "'force' control with operating.clamp_primary = auto: relative step of the primary "
        "force from the equilibrium, F_p = F_eq (1 + step); the log imbalance of the shift law "
        "is ln(1 + step)", "", -0.5, 1.0)
    equilibrium_interval: float = param(
        0.01, "chosen: 'force' and 'hydraulic' control hold the ratio this long after the load "
        "ramp, at full load, and the mean primary and secondary forces over it are the "
        "equilibrium the shift starts from (measured, default run: the held primary force "
        "wanders at the belt's loop frequency, about 10 Hz, and its 10 ms means by 0.3 %, "
        "small against force steps of 10-30 %)", "s", 0.0, 10.0, lo_open=True)

    @property
    def input_speed(self) -> float:
        return self.input_speed_rpm * RPM


@dataclass(frozen=True)
class SolverSection(Section):
    name = "solver"
    end_time: float = param(
        0.25, "chosen: start transient, load ramp, settling, then a 0.1 s steady window (the "
        "\"auto\" ramp and window follow it)", "s", 0.0, 1e4, lo_open=True)
    step_size: float = param(
        AUTO, "auto: the model's stable-step estimate (multibody.simulate.step_limits) times "
        "0.8 for the contacts and the band chain (60 segments: estimate 8.7e-7 s, 0.95 x runs, "
        "1.05 x diverges; with solver.band_integration = 'substeps' the band chain allows "
        "multibody.simulate.MAX_BAND_SUBSTEPS of its own substeps per step) and, where the "
        "friction is explicit (multi-stage schemes), 0.5 for the friction regularisation "
        "(48 kN: power balance -4.3 % at 0.8, -0.05 % at 0.6), the smaller, rounded down to "
        "whole steps per sample_period (5.95e-7 s for the default case, 1.19e-6 s with the "
        "band on its substeps); a number overrides it (the band's substeps then follow it)",
        "s", 1e-10, 1e-2, auto=True)
    sample_period: float = param(1e-4, "chosen", "s", 1e-9, 10.0)
    steady_window: float = param(
        AUTO, "auto: the last 0.4 x solver.end_time (after a ramp ending later: 2/3 of the time "
        "after it); the part of the run that is averaged", "s", 0.0, 1e4, lo_open=True, auto=True)
    integrator: str = param("VelocityVerlet", "DESIGN: cheapest stable explicit solver",
                            choices=("VelocityVerlet", "RK44", "ExplicitEuler",
                                     "ExplicitMidpoint"))
    band_integration: str = param(
        "solver", "measured (issue 13): 'solver': the band nodes are the solver's bodies on its "
        "step, the model every reduced-belt rule was measured on (multi-stage integrators and a "
        "force user function always do this); 'implicit' (opt in, Velocity Verlet): the kernel "
        "carries the band nodes on the solver's step with the band chain's axial stiffness "
        "implicit (multibody.kernel.band_implicit), so the chain no longer sets the step and "
        "'auto' takes 5.95e-7 s at any count up to the physical one, the accuracy step of the "
        "implicit friction (multibody.simulate.IMPLICIT_CHAIN_SAFETY; 'solver': 2.9e-7 s at 156 "
        "segments, 1.15e-7 s at 400): at 72 segments the same belt as 'solver' (largest band "
        "tension within 0.01 %), stable up to 1.28e-6 s; not the default because a halved step "
        "moves its band tension by 2.2 % at 72 segments (2 % asked; 'solver' 1.7 %); "
        "'substeps' (opt in, Velocity Verlet): the kernel integrates the band nodes in two "
        "substeps of each solver step (multibody.kernel.band_substeps), which biases the belt "
        "by O(step); the reduced belt at i = 2.6 (95 segments) then slips 15.5 % more than the "
        "full belt against 14.5 %, over issue 12's 15 %",
        choices=("solver", "implicit", "substeps"))

    def check(self):
        if self.step_size != AUTO and self.step_size > self.sample_period:
            raise CaseError(self.key("sample_period"), self.sample_period,
                            f"must be at least solver.step_size = {self.step_size:g} s")
        # the steady window against end_time, the ramp and the sample period: Case.timing


SECTIONS = (VariatorSection, BeltSection, ContactSection, PulleysSection, OperatingSection,
            HydraulicsSection, SolverSection,
            LossesSection)


@dataclass(frozen=True)
class Case:
    """One complete, validated set of inputs. Build with :func:`load_case` or :func:`make_case`."""

    variator: VariatorSection = field(default_factory=VariatorSection)
    belt: BeltSection = field(default_factory=BeltSection)
    contact: ContactSection = field(default_factory=ContactSection)
    pulleys: PulleysSection = field(default_factory=PulleysSection)
    operating: OperatingSection = field(default_factory=OperatingSection)
    hydraulics: HydraulicsSection = field(default_factory=HydraulicsSection)
    solver: SolverSection = field(default_factory=SolverSection)
    losses: LossesSection = field(default_factory=LossesSection)

    def __post_init__(self):
        self._check_geometry_closes()
        v, o = self.variator, self.operating
        if not v.ratio_min <= o.ratio <= v.ratio_max:
            raise CaseError("operating.ratio", o.ratio,
                            f"must be in the ratio range [{v.ratio_min:g}, {v.ratio_max:g}]")
        if self.belt.n_elements > self.physical_elements:
            raise CaseError("belt.n_elements", self.belt.n_elements,
                            f"must be at most the physical count L / element_thickness = "
                            f"{self.physical_elements}")
        resolve_timing(o, self.solver)  # the ramp and the window fit the run, else CaseError
        self._check_primary_control()
        self._check_band_model()

    def _check_band_model(self):
        """belt.band_model = "flow" advances the band's material once per step: Velocity
        Verlet (forces set once per step), and the band has no nodes to integrate."""
        if self.belt.band_model != "flow":
            return
        s = self.solver
        if s.integrator != "VelocityVerlet":
            raise CaseError("solver.integrator", s.integrator,
                            "belt.band_model = 'flow' needs 'VelocityVerlet' (the band's "
                            "material advances once per step)")
        if s.band_integration != "solver":
            raise CaseError("solver.band_integration", s.band_integration,
                            "belt.band_model = 'flow' has no band nodes: leave it 'solver'")

    def _check_primary_control(self):
        """Cross-key rules of operating.primary_control (issue 14): "hydraulic" needs the
        circuit, "force" refuses it (the circuit would set the primary force the key sets), a
        relative step needs clamp_primary = "auto", and the release (the load ramp's end plus
        the equilibrium interval) comes before the steady window."""
        o, h = self.operating, self.hydraulics
        if o.primary_control == "hydraulic" and not h.enabled:
            raise CaseError("operating.primary_control", o.primary_control,
                            "'hydraulic' needs hydraulics.enabled = true (the circuit's spool "
                            "schedule drives the primary cylinder); set hydraulics.enabled = "
                            "true or operating.primary_control = 'force'")
        if o.primary_control == "force" and h.enabled:
            raise CaseError("operating.primary_control", o.primary_control,
                            "'force' sets the primary force from operating.clamp_primary, but "
                            "hydraulics.enabled = true lets the circuit set both forces; use "
                            "operating.primary_control = 'hydraulic' or hydraulics.enabled = "
                            "false")
        if o.primary_force_step != 0.0 and o.clamp_primary != AUTO:
            raise CaseError("operating.primary_force_step", o.primary_force_step,
                            f"a step relative to the equilibrium force needs "
                            f"operating.clamp_primary = 'auto' (it is {o.clamp_primary:g} N); "
                            f"set one or the other")
        if o.primary_control != "ratio":
            t = self.timing
            release = t.ramp_end + o.equilibrium_interval
            if release >= t.window_start:
                raise CaseError("operating.equilibrium_interval", o.equilibrium_interval,
                                f"the release of '{o.primary_control}' control (the load ramp's "
                                f"end {t.ramp_end:g} s plus this interval) must come before the "
                                f"steady window starts at {t.window_start:g} s; set "
                                f"operating.equilibrium_interval < "
                                f"{t.window_start - t.ramp_end:.3g} s or a longer "
                                f"solver.end_time")

    @property
    def release_time(self) -> float:
        """When "force" / "hydraulic" control lets the ratio go [s]: the load ramp's end plus
        operating.equilibrium_interval (0: never, under "ratio" control)."""
        if self.operating.primary_control == "ratio":
            return 0.0
        return self.timing.ramp_end + self.operating.equilibrium_interval

    def _check_geometry_closes(self):
        from variator.geometry import geometry

        v = self.variator
        for key, ratio in (("variator.ratio_min", v.ratio_min), ("variator.ratio_max", v.ratio_max)):
            try:
                g = geometry(ratio, v.center_distance, v.belt_length)
            except ValueError as err:
                raise CaseError("variator.belt_length", v.belt_length, f"{err}") from None
            r_small = float(min(g.r_primary[0], g.r_secondary[0]))
            r_large = float(max(g.r_primary[0], g.r_secondary[0]))
            if r_small < v.sheave_hub_radius:
                raise CaseError("variator.belt_length", v.belt_length,
                                f"too short to close at {key} = {ratio:g}: running radius "
                                f"{r_small * 1e3:.1f} mm is below variator.sheave_hub_radius = "
                                f"{v.sheave_hub_radius * 1e3:.1f} mm")
            if r_large > v.sheave_rim_radius:
                raise CaseError("variator.belt_length", v.belt_length,
                                f"too long to close at {key} = {ratio:g}: running radius "
                                f"{r_large * 1e3:.1f} mm is above variator.sheave_rim_radius = "
                                f"{v.sheave_rim_radius * 1e3:.1f} mm")

    @property
    def physical_elements(self) -> int:
        """Elements of the physical belt, L / element_thickness."""
        return int(round(self.variator.belt_length / self.belt.element_thickness))

    @property
    def timing(self) -> Timing:
        """The load ramp and steady window this case runs with, "auto" turned into seconds
        (rule: pushbelt.case_timing)."""
        return resolve_timing(self.operating, self.solver)

    def resolved(self) -> "Case":
        """This case with every "auto" timing key replaced by its number: what the engines run
        and what a results file stores. Call it where a run starts; a resolved case returns
        itself. ``solver.step_size`` stays "auto": the model chooses it from the belt's layout
        (multibody.simulate.step_size_of), and the summary and the results metadata carry the
        step it used."""
        t = self.timing
        if not t.auto:
            return self
        return dataclasses.replace(
            self, operating=dataclasses.replace(self.operating, load_ramp_start=t.load_ramp_start,
                                                load_ramp_duration=t.load_ramp_duration),
            solver=dataclasses.replace(self.solver, steady_window=t.steady_window))

    def replace(self, **sections) -> "Case":
        return dataclasses.replace(self, **sections)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        return {s.name: getattr(self, s.name).to_mapping() for s in SECTIONS}

    def with_overrides(self, overrides: dict[str, Any]) -> "Case":
        """A new case with dotted keys replaced, e.g. {'operating.ratio': 2.0}."""
        if not isinstance(overrides, dict):
            raise CaseError("overrides", overrides, "must be a dict of 'section.key': value")
        data = self.to_dict()
        for dotted, value in overrides.items():
            if not isinstance(dotted, str):
                raise CaseError(repr(dotted), value, "a case key is a string 'section.key'")
            section, key = split_key(dotted)
            data[section][key] = value
        return make_case(data)

    def with_(self, overrides: dict[str, Any]) -> "Case":
        """A new case with dotted keys replaced, validated exactly as ``--set``:
        ``case.with_({"operating.load_torque": 80.0, "solver.end_time": 0.1})``. An unknown key
        (with the closest one suggested), a value out of range or a cross-key rule broken raises
        CaseError; "auto" keys not given follow the new values."""
        return self.with_overrides(overrides)


def split_key(dotted: str) -> tuple[str, str]:
    """'section.key' -> ('section', 'key'), refusing unknown sections and keys."""
    names = {s.name: s for s in SECTIONS}
    if dotted.count(".") != 1:
        raise CaseError(dotted, None, "a case key has the form section.key"
                        f"{suggest(dotted, all_keys())}")
    section, key = dotted.split(".")
    if section not in names:
        raise CaseError(dotted, None, f"unknown section [{section}]{suggest(section, names)}")
    fields = [f.name for f in dataclasses.fields(names[section])]
    if key not in fields:
        raise CaseError(dotted, None, f"unknown key in [{section}]{suggest(key, fields)}")
    return section, key


def all_keys() -> list[str]:
    return [f"{s.name}.{f.name}" for s in SECTIONS for f in dataclasses.fields(s)]


def make_case(data: dict[str, Any]) -> Case:
    """Build a validated case from nested plain data (as read from TOML); missing keys default."""
    names = {s.name: s for s in SECTIONS}
    if not isinstance(data, dict):
        raise CaseError("case", data, "must be a table of sections")
    for section, values in data.items():
        if section not in names:
            homes = [k for k in all_keys() if k.split(".")[1] == section]
            if homes and not isinstance(values, dict):  # a key written above every [section]
                raise CaseError(section, values, f"a key outside its section; did you mean "
                                f"{homes[0]!r} (under [{homes[0].split('.')[0]}])?")
            raise CaseError(section, None, f"unknown section [{section}]{suggest(section, names)}")
        if not isinstance(values, dict):
            raise CaseError(section, values, f"[{section}] must be a table of keys")
    return Case(**{name: cls.from_mapping(data.get(name, {})) for name, cls in names.items()})


def parse_value(text: str) -> Any:
    """A --set value: a TOML value (1.5, true, "A", [1, 2]) or, failing that, a bare string."""
    try:
        parsed = tomllib.loads(f"v = {text}")
    except (ValueError, RecursionError):  # TOMLDecodeError, an int over 4300 digits, deep nesting
        return text
    # "1.5\nother = 2" parses too: only a single value counts, else it is just a string
    return parsed["v"] if len(parsed) == 1 else text


def parse_overrides(items: list[str]) -> dict[str, Any]:
    """['section.key=value', ...] -> {'section.key': value}, with a clear error on bad syntax."""
    out = {}
    for item in items:
        if "=" not in item:
            raise CaseError(item, None, "--set takes section.key=value")
        key, text = item.split("=", 1)
        key = key.strip()
        if not key:
            raise CaseError("--set", item, "takes section.key=value")
        split_key(key)
        out[key] = parse_value(text.strip())
    return out


def load_case(path: str | None = None, overrides: list[str] | dict[str, Any] | None = None) -> Case:
    """The case from a TOML file (or the embedded default), then --set overrides, validated."""
    data: dict[str, Any] = {}
    if path is not None:
        try:
            with open(path, "rb") as fh:
                # utf-8-sig: a byte-order mark (as some Windows editors write) is not an error
                data = tomllib.loads(fh.read().decode("utf-8-sig"))
        except FileNotFoundError:
            raise CaseError("--case", path, "file not found") from None
        except IsADirectoryError:
            raise CaseError("--case", path, "is a directory, not a case file") from None
        except OSError as err:
            raise CaseError("--case", path, f"cannot be read: {err}") from None
        except UnicodeDecodeError as err:
            raise CaseError("--case", path, f"is not UTF-8 text: {err}") from None
        except tomllib.TOMLDecodeError as err:
            raise CaseError("--case", path, f"is not valid TOML: {err}") from None
        except ValueError as err:  # tomllib: an integer of more than 4300 digits
            raise CaseError("--case", path, f"is not a usable TOML file: {err}") from None
        except RecursionError:
            raise CaseError("--case", path, "is not a usable TOML file: nested too deeply") from None
    case = make_case(data)
    if overrides:
        if isinstance(overrides, list):
            overrides = parse_overrides(overrides)
        case = case.with_overrides(overrides)
    return case


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + " }"
    raise TypeError(f"cannot write {value!r} to TOML")


def dump_case(case: Case, comments: bool = True) -> str:
    """The case as TOML; with comments, each key carries its unit, range and justification."""
    lines = ["# pushbelt case file. Units: SI unless the key ends in _deg, _rpm, _bar or _lpm."]
    for cls in SECTIONS:
        section = getattr(case, cls.name)
        lines += ["", f"[{cls.name}]"]
        for f in dataclasses.fields(section):
            value = getattr(section, f.name)
            text = f"{f.name} = {_toml_value(value)}"
            if comments:
                spec = spec_of(f)
                text = f"{text:<44} # {spec.describe()}: {spec.doc}"
            lines.append(text)
    return "\n".join(lines) + "\n"
