"""The multibody model's own inputs: frozen plain data in SI units, bound once by the front door.

``pushbelt.bind.belt_inputs(case)`` fills these from a case (unit conversions happen there);
this package never sees a case. The groups follow the model's parts: the physical elements the
segments stand for, the band pack, the contact laws, the pulleys and their groove, the drive
(speed servo or induction motor, shafts, load), the ratio control and clamping, the solver. The
analytic geometry at the operating ratio (paper eq. 1-5) is solved once, with the inputs, and
every step of the set-up reads it from here.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SegmentInputs:
    """The belt's physical elements and how many segments stand for them."""

    n_segments: int               # N: segments of the reduced belt
    physical_elements: int        # L / t rounded: elements of the physical belt
    element_thickness: float      # t [m]
    element_mass: float           # [kg] per physical element
    element_height: float         # radial height (in-plane inertia) [m]
    total_clearance: float        # end play of the whole belt [m]
    flank_offset: float           # flank contact centre below the rocking edge [m]
    face_contact_height: float    # upper face point above the rocking edge [m]
    ear_clearance: float          # radial play of the band pack under the ears [m]
    # "refuse" or "warn": a reduced belt outside its validated range (multibody.segment_limits)
    reduced_belt_limits: str = "refuse"


@dataclass(frozen=True)
class BandInputs:
    """The band pack (its rings lumped) and its discretisation."""

    nodes_per_segment: int        # band nodes per segment
    mass_per_length: float        # m' [kg/m]
    axial_stiffness: float        # EA [N]
    saddle_height: float          # saddle above the pitch line [m]
    pack_thickness: float         # [m]
    damping_ratio: float          # of each link, fraction of critical
    model: str = "nodes"          # "nodes" (kernel.band) or "flow" (kernel.band_flow)


@dataclass(frozen=True)
class ContactInputs:
    """Penalty contact laws: stiffness, damping, Coulomb friction and its regularisation."""

    friction: float               # element-sheave mu
    band_friction: float          # band-saddle mu_b
    wedge_stiffness: float        # [N/m]
    wedge_damping: float          # [N s/m]
    element_stiffness: float      # face contact [N/m]
    element_damping: float        # [N s/m]
    saddle_stiffness: float       # band node on saddle / ear [N/m]
    saddle_damping: float         # [N s/m]
    friction_velocity: float      # regularisation velocity of every Coulomb contact [m/s]


@dataclass(frozen=True)
class PulleyInputs:
    """The two pulleys: layout, groove, inertias and the moveable sheaves."""

    center_distance: float        # C [m]
    belt_length: float            # pitch length L [m]
    half_wedge_angle: float       # alpha [rad]
    primary_inertia: float        # [kg m^2]
    secondary_inertia: float      # [kg m^2]
    sheave_mass: float            # moveable sheave [kg]
    sheave_damping: float         # axial [N s/m]
    # elastic sheaves (issue 14): defaults keep a construction without them rigid
    sheave_deformation: str = "rigid"     # "rigid" or "elastic" (multibody.kernel.sheave)
    tilt_compliance: tuple = (0.0, 0.0)   # (primary, secondary) half-angle per N m [rad/(N m)]
    opening_compliance: tuple = (0.0, 0.0)  # (primary, secondary) per N m of F R [rad/(N m)]
    deformation_damping: float = 0.05     # modal damping ratio of the deformation modes
    sheave_rim_radius: float = 0.085      # thin-disc radius of the modal inertia [m]
    # end stops of the moveable sheaves at the variator's ratio range: (ratio_min, ratio_max)
    # and the analytic primary running radius at each (eq. 1-5), or () for no stops
    end_stop_ratios: tuple = ()
    end_stop_r_primary: tuple = ()
    end_stop_stiffness: float = 0.0       # [N/m]
    end_stop_damping_ratio: float = 0.0   # of critical with the sheave mass


@dataclass(frozen=True)
class DriveInputs:
    """What turns the primary and loads the secondary (paper Sec. 5.1, ERRATA 25-26)."""

    motor: bool                   # True: induction motor through a shaft; False: speed servo
    input_speed: float            # primary set speed [rad/s]
    motor_inertia: float          # [kg m^2]
    motor_speed_slope: float      # torque per rad/s below the set speed [N m s/rad]
    load_inertia: float           # [kg m^2]
    primary_shaft_stiffness: float    # [N m/rad]
    primary_shaft_damping: float      # [N m s/rad]
    secondary_shaft_stiffness: float  # [N m/rad]
    secondary_shaft_damping: float    # [N m s/rad]
    load_torque: float            # [N m] once ramped in
    load_ramp_start: float        # [s]
    load_ramp_duration: float     # [s]


@dataclass(frozen=True)
class ControlInputs:
    """Ratio controller on the primary sheave and the prescribed secondary clamping force."""

    ratio: float                  # target geometric ratio i = R_s / R_p
    clamp_secondary: float        # F_s [N] (a clamping provider may replace it)
    ratio_control_gain: float     # primary sheave position controller stiffness [N/m]
    # issue 14, ratio shifting: "ratio" holds the ratio throughout; "force" holds it up to
    # release_time, then clamps the primary with clamp_primary [N], or with "auto": the
    # equilibrium force measured over the hold's last equilibrium_interval [s] times
    # (1 + primary_force_step); "hydraulic": the coupled circuit's schedule from release_time
    primary_control: str = "ratio"
    clamp_primary: float | str = "auto"
    primary_force_step: float = 0.0
    release_time: float = 0.0     # [s]; 0 under "ratio"
    equilibrium_interval: float = 0.0  # [s]


@dataclass(frozen=True)
class SolverInputs:
    """Run length, step and recording. ``step_size`` is a number [s] or "auto": the model
    chooses it from its own stable-step estimate (multibody.simulate.step_size_of), which needs
    the layout, so it is resolved in the model, not by the front door."""

    end_time: float               # [s]
    step_size: float | str        # [s], or "auto" (multibody.simulate.AUTO_STEP)
    sample_period: float          # [s]
    steady_window: float          # averaged last part of the run [s]
    integrator: str               # a key of multibody.system.SOLVERS
    band_integration: str = "solver"  # or "implicit", "substeps" (multibody.simulate.BAND_*)


@dataclass(frozen=True)
class OperatingGeometry:
    """Analytic open-belt geometry at the operating ratio (variator.geometry, eq. 1-5)."""

    r_primary: float              # [m]
    r_secondary: float            # [m]
    wrap_primary: float           # [rad]
    wrap_secondary: float         # [rad]


@dataclass(frozen=True)
class BeltInputs:
    """Everything one multibody run needs (see the module docstring)."""

    segments: SegmentInputs
    band: BandInputs
    contacts: ContactInputs
    pulleys: PulleyInputs
    drive: DriveInputs
    control: ControlInputs
    solver: SolverInputs
    geometry: OperatingGeometry
