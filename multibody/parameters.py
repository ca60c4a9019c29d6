"""Model parameters of the multibody belt, derived once from the bound inputs (SI units throughout).

A reduced belt of N segments stands for the L / t physical elements: each segment lumps their
mass and inertia (total mass kept) and has the pitch p = L / N; its rigid length is
p - c / N so that the unloaded chain leaves the total clearance c as gaps. The [contact]
values of the bound inputs (multibody.inputs.BeltInputs, made by pushbelt.bind) are per
physical element; each segment gets them combined over the r = L / (t N) elements it stands for
(multibody.reduction: wedge and saddle in parallel, k and c times r; faces in series, divided by
r; mass lumped), so r = 1 (the full belt) uses the case's values exactly.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from multibody.reduction import ElementContacts, reduction_factor, segment_contacts, segment_mass


class BeltInputError(ValueError):
    """Inputs that the multibody model cannot run (exit status 2, raised before any work); the
    key names the case key they came from."""

    exit_status = 2

    def __init__(self, key: str, value, allowed: str):
        super().__init__(f"{key} = {value!r}: {allowed}")
        self.key = key


@dataclass(frozen=True)
class BeltModelParameters:
    n_segments: int
    pitch: float                 # p = L / N [m]
    segment_length: float        # rigid length of a segment along the belt, p - c / N [m]
    segment_mass: float          # lumped mass of the physical elements a segment stands for [kg]
    segment_inertia: float       # in-plane inertia about the pitch point [kg m^2]
    flank_offset: float          # flank contact point below the pitch line [m]
    flank_point_offset: float    # front / back flank points at +- this along the segment [m]
    face_height: float           # upper face contact point above the rocking edge [m]
    band_height: float           # band-pack centre line above the pitch line [m]
    ear_clearance: float         # radial play of the band pack under the ears, plus the
                                 # coarse segment's crown lift l^2 / (8 R) [m]
    saddle_blend: float          # half width of the smooth support drop at a saddle end [m]
    n_band_nodes: int
    band_node_mass: float        # [kg]
    band_axial_stiffness: float  # EA [N]
    band_mass_per_length: float  # m' [kg/m]
    band_damping_ratio: float
    half_wedge_angle: float      # alpha [rad]
    friction: float              # element-sheave mu
    band_friction: float         # band-saddle mu_b
    wedge_stiffness: float       # segment's normal stiffness per flank and flank point [N/m]
    wedge_damping: float         # [N s/m]
    element_stiffness: float     # segment's face contact stiffness per face point [N/m]
    element_damping: float
    saddle_stiffness: float      # band node on the segment's saddle / ear [N/m]
    saddle_damping: float
    friction_velocity: float     # regularisation velocity of all Coulomb contacts [m/s]
    reduction_factor: float = 1.0  # r = L / (t N): physical elements per segment
    band_model: str = "nodes"    # "nodes" (band nodes, kernel.band) or "flow" (kernel.band_flow)
    band_lumped_mass: float = 0.0  # band mass each segment body carries ("flow") [kg]
    saddle_tilt_stiffness: float = 0.0  # "flow": the saddle support's tilt stiffness [N m/rad]

    @property
    def flowing_band(self) -> bool:
        """Whether the band is the flowing band (no band nodes; belt.band_model = "flow")."""
        return self.band_model == BAND_FLOW


BAND_NODES, BAND_FLOW = "nodes", "flow"  # belt.band_model

# fewest band nodes on a segment: with 2 a segment tips in the compressed arc (see below)
MIN_NODES_PER_SEGMENT = 3


def belt_parameters(inputs) -> BeltModelParameters:
    """Derive the segment and contact parameters from the bound inputs (see the module
    docstring)."""
    seg, band, c, pul = inputs.segments, inputs.band, inputs.contacts, inputs.pulleys
    n = seg.n_segments
    # Band chain: the bands run faster than the elements, so band nodes drift over the
    # saddles; with 2 nodes per segment, a segment is at times held by one node only and in
    # the compressed arc it tips and lifts (zigzag), and slips: docs/reduction.md (0.8 x the
    # slip limit: 60 segments 7.2 % slip with 2 nodes, 3.2 % with 3). The full belt's elements
    # do it too (i = 1, 0.8 x: 156 segments slip 4.54 % with 2 nodes, 2.70 % with 3, 2.76 %
    # with 4). So every segment, reduced or not, gets at least MIN_NODES_PER_SEGMENT, sharing
    # the case's saddle support (node_share).
    r = reduction_factor(pul.belt_length, seg.element_thickness, n)
    nodes = max(band.nodes_per_segment, MIN_NODES_PER_SEGMENT)
    k = segment_contacts(ElementContacts(
        wedge_stiffness=c.wedge_stiffness, wedge_damping=c.wedge_damping,
        element_stiffness=c.element_stiffness, element_damping=c.element_damping,
        saddle_stiffness=c.saddle_stiffness, saddle_damping=c.saddle_damping), r,
        node_share=band.nodes_per_segment / nodes)
    pitch = pul.belt_length / n
    length = pitch - seg.total_clearance / n
    if length <= 0.5 * pitch:
        raise BeltInputError("belt.total_clearance", seg.total_clearance,
                             f"must leave each segment at least half its pitch ({pitch:.4g} m)")
    mass = segment_mass(seg.element_mass, r)
    inertia = mass * (seg.element_height ** 2 + length ** 2) / 12.0  # slab about its centre
    n_band = nodes * n
    # A rigid segment's crowned saddle cannot follow the band where it straightens at a tangent
    # point: over half a segment the band lifts by up to l^2 / (8 R) off the crown. Thin
    # elements have no such lift; a coarse segment gets it as extra play under its ears.
    g = inputs.geometry
    r_small = float(min(g.r_primary, g.r_secondary))
    ear_play = seg.ear_clearance + length ** 2 / (8.0 * r_small)
    band_height = band.saddle_height + 0.5 * band.pack_thickness
    band_length = pul.belt_length + 2.0 * math.pi * band_height
    lumped = tilt = 0.0
    if band.model == BAND_FLOW:
        # no band nodes: one band point per saddle (the diagnostics' rows), the band's mass
        # carried by the segments (kernel.band_flow), spread over the saddle length
        n_band = n
        lumped = band.mass_per_length * band_length / n
        inertia += lumped * length ** 2 / 12.0
        # the band nodes' saddle support (k per node, nodes of them) spread along the saddle
        # resists a segment's tilt against the band: k nodes l^2 / 12 (kernel.band_flow)
        tilt = k.saddle_stiffness * nodes * length ** 2 / 12.0
    node_mass = band.mass_per_length * band_length / n_band
    return BeltModelParameters(
        n_segments=n, pitch=pitch, segment_length=length, segment_mass=mass + lumped,
        segment_inertia=inertia, flank_offset=seg.flank_offset, flank_point_offset=0.4 * length,
        face_height=seg.face_contact_height, band_height=band_height,
        ear_clearance=ear_play, saddle_blend=0.1 * length, n_band_nodes=n_band,
        band_node_mass=node_mass,
        band_axial_stiffness=band.axial_stiffness, band_mass_per_length=band.mass_per_length,
        band_damping_ratio=band.damping_ratio, half_wedge_angle=pul.half_wedge_angle,
        friction=c.friction, band_friction=c.band_friction, wedge_stiffness=k.wedge_stiffness,
        wedge_damping=k.wedge_damping, element_stiffness=k.element_stiffness,
        element_damping=k.element_damping, saddle_stiffness=k.saddle_stiffness,
        saddle_damping=k.saddle_damping, friction_velocity=c.friction_velocity,
        reduction_factor=r, band_model=band.model, band_lumped_mass=lumped,
        saddle_tilt_stiffness=tilt)
