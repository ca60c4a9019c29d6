"""The binding step: a validated Case becomes each engine's own frozen inputs, in SI, once.

This is the only place that reads a case on behalf of an engine (the idea of PyBaMM's
``ParameterValues.process_model``: parameters are bound in one place, the models stay pure):

- :func:`belt_inputs` -> ``multibody.inputs.BeltInputs`` (segments, band, contacts, pulleys,
  drive, control, solver, and the analytic geometry at the operating ratio, solved once);
- :func:`circuit_params`, :func:`hydraulic_scenario` -> ``hydraulics.CircuitParams`` and
  ``hydraulics.Scenario``; :func:`clamping_provider` couples the circuit to a belt run
  (pushbelt.coupling, the provider protocol of multibody.clamping);
- the analytic operating point: :func:`geometry_of`, :func:`band_pack`, :func:`belt_forces_of`,
  :func:`slip_limit_torque`, :func:`driveline_params`, :func:`primary_speed` and
  :func:`analytic_point` (the inputs of postproc's multibody-vs-analytic comparison).

Unit conversions happen here or in the case's two SI properties (``variator.half_wedge_angle``
deg -> rad, ``operating.input_speed`` rpm -> rad/s); bar, l/min and rpm of the circuit here.
Engines are imported inside the functions: binding one engine does not load the others.
"""
from __future__ import annotations

from pushbelt.schema import CaseError


# --- multibody --------------------------------------------------------------------------------
def operating_geometry(case):
    """Analytic geometry at the operating ratio (variator.geometry, eq. 1-5), as plain floats."""
    from multibody.inputs import OperatingGeometry

    g = geometry_of(case, case.operating.ratio)
    return OperatingGeometry(r_primary=float(g.r_primary[0]), r_secondary=float(g.r_secondary[0]),
                             wrap_primary=float(g.wrap_primary[0]),
                             wrap_secondary=float(g.wrap_secondary[0]))


def belt_inputs(case):
    """The multibody model's inputs (multibody.inputs.BeltInputs) for a case ("auto" timing
    keys resolved to seconds by Case.resolved, pushbelt.case_timing)."""
    from multibody import inputs as mi

    case = case.resolved()
    v, b, c, p, o, s = (case.variator, case.belt, case.contact, case.pulleys, case.operating,
                        case.solver)
    return mi.BeltInputs(
        segments=mi.SegmentInputs(
            n_segments=b.n_elements, physical_elements=case.physical_elements,
            element_thickness=b.element_thickness, element_mass=b.element_mass,
            element_height=b.element_height, total_clearance=b.total_clearance,
            flank_offset=b.flank_offset, face_contact_height=b.face_contact_height,
            ear_clearance=b.ear_clearance, reduced_belt_limits=b.reduced_belt_limits),
        band=mi.BandInputs(
            nodes_per_segment=b.band_nodes_per_element, mass_per_length=b.band_mass_per_length,
            axial_stiffness=b.band_axial_stiffness, saddle_height=b.saddle_height,
            pack_thickness=b.band_pack_thickness, damping_ratio=c.band_damping_ratio,
            model=b.band_model),
        contacts=mi.ContactInputs(
            friction=v.friction, band_friction=b.band_friction,
            wedge_stiffness=c.wedge_stiffness, wedge_damping=c.wedge_damping,
            element_stiffness=c.element_stiffness, element_damping=c.element_damping,
            saddle_stiffness=c.saddle_stiffness, saddle_damping=c.saddle_damping,
            friction_velocity=c.friction_velocity),
        pulleys=mi.PulleyInputs(
            center_distance=v.center_distance, belt_length=v.belt_length,
            half_wedge_angle=v.half_wedge_angle, primary_inertia=p.primary_inertia,
            secondary_inertia=p.secondary_inertia, sheave_mass=p.sheave_mass,
            sheave_damping=p.sheave_damping, sheave_deformation=p.sheave_deformation,
            tilt_compliance=(p.primary_tilt_compliance, p.secondary_tilt_compliance),
            opening_compliance=(p.primary_opening_compliance, p.secondary_opening_compliance),
            deformation_damping=p.sheave_deformation_damping,
            sheave_rim_radius=v.sheave_rim_radius, **_end_stops(case)),
        drive=mi.DriveInputs(
            motor=o.drive == "motor", input_speed=o.input_speed, motor_inertia=p.motor_inertia,
            motor_speed_slope=p.motor_speed_slope, load_inertia=p.load_inertia,
            primary_shaft_stiffness=p.primary_shaft_stiffness,
            primary_shaft_damping=p.primary_shaft_damping,
            secondary_shaft_stiffness=p.secondary_shaft_stiffness,
            secondary_shaft_damping=p.secondary_shaft_damping, load_torque=o.load_torque,
            load_ramp_start=o.load_ramp_start, load_ramp_duration=o.load_ramp_duration),
        control=mi.ControlInputs(ratio=o.ratio, clamp_secondary=o.clamp_secondary,
                                 ratio_control_gain=p.ratio_control_gain,
                                 primary_control=o.primary_control,
                                 clamp_primary=o.clamp_primary,
                                 primary_force_step=o.primary_force_step,
                                 release_time=case.release_time,
                                 equilibrium_interval=o.equilibrium_interval),
        solver=mi.SolverInputs(end_time=s.end_time, step_size=s.step_size,
                               sample_period=s.sample_period, steady_window=s.steady_window,
                               integrator=s.integrator,
                               band_integration=s.band_integration),
        geometry=operating_geometry(case))


# --- hydraulics -------------------------------------------------------------------------------
def circuit_params(section):
    """hydraulics.CircuitParams from a [hydraulics] case section (bar, l/min, rpm -> SI)."""
    from hydraulics.params import BAR, LPM, RPM, CircuitParams

    s = section
    return CircuitParams(
        oil_density=s.oil_density, bulk_modulus=s.bulk_modulus,
        pump_flow=s.pump_flow_lpm * LPM, pump_speed_nominal=s.pump_speed_nominal_rpm * RPM,
        pump_teeth=s.pump_teeth, pump_ripple=s.pump_ripple, pump_leakage=s.pump_leakage,
        relief_pressure=s.relief_pressure_bar * BAR, relief_override=s.relief_override_bar * BAR,
        relief_rated_flow=s.relief_rated_flow_lpm * LPM,
        valve_rated_flow=s.valve_rated_flow_lpm * LPM,
        valve_rated_dp=s.valve_rated_dp_bar * BAR, valve_leakage=s.valve_leakage,
        spool_switch_time=s.spool_switch_time,
        choke_flow=s.choke_flow_lpm * LPM, choke_return_dp=s.choke_return_dp_bar * BAR,
        choke_forward_dp=s.choke_forward_dp_bar * BAR, choke_crack=s.choke_crack_bar * BAR,
        discharge_coefficient=s.discharge_coefficient,
        orifice_transition_dp=s.orifice_transition_bar * BAR,
        line_volume=s.line_volume, port_volume=s.port_volume,
        dead_volume_primary=s.dead_volume_primary, dead_volume_secondary=s.dead_volume_secondary,
        piston_area_primary=s.piston_area_primary, piston_area_secondary=s.piston_area_secondary,
        spring_stiffness=s.spring_stiffness, spring_preload=s.spring_preload)


def hydraulic_scenario(case):
    """hydraulics.Scenario of the case's test schedule: missing pulley speeds from the input
    speed and the ratio, a missing pump speed the nominal one, the spool's switching time."""
    from hydraulics.scenario import Scenario

    h, o = case.hydraulics, case.operating
    return Scenario.from_schedule(h.schedule, o.input_speed_rpm, o.ratio,
                                  switch_time=h.spool_switch_time,
                                  pump_speed_rpm=h.pump_speed_nominal_rpm)


def clamping_provider(case, inputs=None):
    """The coupled circuit (pushbelt.coupling.HydraulicClamping) when hydraulics.enabled, else
    None (the clamping of [operating] and the ratio controller)."""
    if not case.hydraulics.enabled:
        return None
    from pushbelt.coupling import HydraulicClamping

    inputs = belt_inputs(case) if inputs is None else inputs
    w_p = inputs.drive.input_speed
    g = inputs.geometry
    shift = {}  # "hydraulic" control: the schedule drives the spool from the release on
    if case.operating.primary_control == "hydraulic":
        shift = {"schedule": hydraulic_scenario(case), "release_time": case.release_time}
    return HydraulicClamping(circuit_params(case.hydraulics), w_p, w_p / inputs.control.ratio,
                             (g.wrap_primary, g.wrap_secondary), **shift)


# --- the analytic operating point (variator) -------------------------------------------------
def _end_stops(case) -> dict:
    """The moveable sheaves' end stops (pulleys.end_stops): at the variator's ratio range, with
    the analytic primary running radius at each end (eq. 1-5); none under "none"."""
    p, v = case.pulleys, case.variator
    if p.end_stops != "ratio_range":
        return {}
    ratios = (v.ratio_min, v.ratio_max)
    g = geometry_of(case, list(ratios))
    return {"end_stop_ratios": ratios,
            "end_stop_r_primary": tuple(float(r) for r in g.r_primary),
            "end_stop_stiffness": p.end_stop_stiffness,
            "end_stop_damping_ratio": p.end_stop_damping_ratio}


def geometry_of(case, ratio):
    """variator.geometry.BeltGeometry of the case's pulleys at one ratio or an array of them."""
    from variator.geometry import geometry

    v = case.variator
    return geometry(ratio, v.center_distance, v.belt_length)


def band_pack(case):
    """Band pack of the case: mu_b, m', delta = saddle height + half the pack thickness, m_e / t_e."""
    from variator.tension import BandPack

    b = case.belt
    return BandPack(friction=b.band_friction, mass_per_length=b.band_mass_per_length,
                    radial_offset=b.saddle_height + 0.5 * b.band_pack_thickness,
                    element_mass_per_length=b.element_mass / b.element_thickness)


def secondary_radius(case) -> float:
    """Running radius R_s [m] at the case's geometric ratio (paper eq. 1-5)."""
    return float(geometry_of(case, case.operating.ratio).r_secondary[0])


def slip_limit_torque(case) -> float:
    """Slip-limit torque on the secondary shaft at the case's clamping (eq. 22, variator)."""
    from variator.traction import slip_limit_torque as t_max

    v = case.variator
    return float(t_max(v.friction, case.operating.clamp_secondary, secondary_radius(case),
                       v.half_wedge_angle))


def driveline_params(case, traction=None, load_torque=None):
    """Driveline of the case (ERRATA 25-26) with the reference traction law at the case's mu."""
    from variator.driveline import DrivelineParams
    from variator.traction import TractionLaw

    v, o, p = case.variator, case.operating, case.pulleys
    return DrivelineParams(
        motor_inertia=p.motor_inertia, primary_inertia=p.primary_inertia,
        secondary_inertia=p.secondary_inertia, load_inertia=p.load_inertia,
        primary_shaft_stiffness=p.primary_shaft_stiffness,
        primary_shaft_damping=p.primary_shaft_damping,
        secondary_shaft_stiffness=p.secondary_shaft_stiffness,
        secondary_shaft_damping=p.secondary_shaft_damping, motor_speed_slope=p.motor_speed_slope,
        motor_set_speed=o.input_speed, ratio=o.ratio, r_secondary=secondary_radius(case),
        clamp_secondary=o.clamp_secondary, half_wedge_angle=v.half_wedge_angle,
        traction=TractionLaw(v.friction) if traction is None else traction,
        load_torque=o.load_torque if load_torque is None else load_torque)


def primary_speed(case) -> float:
    """Steady primary speed [rad/s] of the analytic point: the set speed under the speed servo;
    with operating.drive = "motor" the induction motor's steady speed under the load
    (variator.driveline.steady_state, ERRATA 25-26), the set speed where none exists (beyond the
    slip limit, which the analytic model reports itself)."""
    o = case.operating
    if o.drive != "motor":
        return o.input_speed
    from variator.driveline import steady_state

    try:
        return float(steady_state(driveline_params(case))[1])
    except ValueError:
        return o.input_speed


def belt_forces_of(case, n_points: int = 181):
    """Band tension and element compression at the case's operating point; a load beyond the
    slip limit is bad input (CaseError on operating.load_torque)."""
    from variator.tension import GrossSlip, belt_forces

    v, o = case.variator, case.operating
    g = geometry_of(case, o.ratio)
    try:
        return belt_forces(g.r_primary, g.r_secondary, g.wrap_primary, g.wrap_secondary,
                           primary_speed(case), o.load_torque, o.clamp_secondary,
                           v.half_wedge_angle, v.friction, band_pack(case), n_points=n_points)
    except GrossSlip as err:
        raise CaseError("operating.load_torque", o.load_torque,
                        f"exceeds the slip-limit torque {err.limit:.1f} N m on the secondary at "
                        f"ratio {o.ratio:g} and operating.clamp_secondary = {o.clamp_secondary:g} N "
                        f"(gross slip on the {err.pulley})") from None


def analytic_point(case, clamp_primary=None):
    """postproc.comparison.AnalyticPoint (the analytic reference's plain inputs) for a case."""
    from postproc.comparison import AnalyticPoint

    v, o = case.variator, case.operating
    bp = band_pack(case)
    return AnalyticPoint(ratio=o.ratio, center_distance=v.center_distance,
                         belt_length=v.belt_length, omega_primary=primary_speed(case),
                         load_torque=o.load_torque, clamp_secondary=o.clamp_secondary,
                         half_wedge_angle=v.half_wedge_angle, friction=v.friction,
                         band_friction=bp.friction, band_mass_per_length=bp.mass_per_length,
                         band_radial_offset=bp.radial_offset,
                         element_mass_per_length=bp.element_mass_per_length,
                         clamp_primary=clamp_primary)


# --- losses outside the variator and the circuit's supply limit (issue 16) --------------------
def loss_params(case):
    """variator.losses.LossParams of the case's [losses] section (already SI)."""
    from variator.losses import LossParams

    s = case.losses
    return LossParams(bearing_friction=s.bearing_friction, bearing_bore=s.bearing_bore,
                      pump_efficiency=s.pump_efficiency, pump_on_input=s.pump_on_input)


def line_pressure(case) -> float:
    """Steady line pressure [Pa] of the case's circuit at its nominal pump speed: relief and
    leakage take the pump's whole delivery (hydraulics.limits)."""
    from hydraulics.limits import line_pressure as p_line

    return p_line(circuit_params(case.hydraulics))
