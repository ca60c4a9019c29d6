"""The Exudyn system of the belt: bodies, one generic object carrying all contact forces, solver settings.

Segments are NodeRigidBody2D + ObjectRigidBody2D (lumped mass and inertia), band nodes
NodePoint2D + ObjectMassPoint2D, pulleys, motor and load Node1D + ObjectRotationalMass1D, the
moveable sheaves Node1D + ObjectMass1D. One ObjectGenericODE2 over all nodes (with no mass of
its own) adds the forces of :mod:`multibody.kernel` through a single force user function, so the
per-element cost is compiled code, never a Python callback per element.
"""
from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (Node1D, NodePoint2D, NodeRigidBody2D, ObjectGenericODE2,
                                  ObjectMass1D, ObjectMassPoint2D, ObjectRigidBody2D,
                                  ObjectRotationalMass1D)

SOLVERS = {
    "VelocityVerlet": exu.DynamicSolverType.VelocityVerlet,
    "RK44": exu.DynamicSolverType.RK44,
    "ExplicitEuler": exu.DynamicSolverType.ExplicitEuler,
    "ExplicitMidpoint": exu.DynamicSolverType.ExplicitMidpoint,
}


@dataclass
class BeltSystem:
    """An assembled Exudyn system and what the runner needs to drive it."""

    container: object
    mbs: object
    n_coordinates: int
    masses: np.ndarray  # diagonal mass of every coordinate (for kinetic energy)
    generic: int = -1   # the generic object carrying the belt forces


def add_bodies(mbs, layout, params, inertias: dict, initial_state: tuple,
               with_band: bool = True):
    """Add every node and body of the belt at the layout's initial state, in the kernel's
    coordinate order: segments, band nodes, then theta_p, theta_s, x_p, x_s, theta_m, theta_l
    and the sheaves' deformation (e, a, b of the primary, then of the secondary).

    inertias: primary, secondary, sheave (mass), motor, load, deformation (modal inertia).
    initial_state: (q0, v0) of the twelve drive coordinates. ``with_band`` False leaves the
    band nodes out (the kernel integrates them: multibody.kernel.band_substeps). Returns
    (nodes, segment bodies, band nodes, diagonal mass of every coordinate)."""
    nodes, segment_bodies, band_nodes, masses = [], [], [], []
    for pose, vel in zip(layout.segment_pose, layout.segment_velocity):
        node = mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[0.0, 0.0, 0.0],
                                           initialCoordinates=pose.tolist(),
                                           initialVelocities=vel.tolist()))
        segment_bodies.append(mbs.AddObject(ObjectRigidBody2D(
            nodeNumber=node, mass=params.segment_mass, inertia=params.segment_inertia)))
        nodes.append(node)
        masses += [params.segment_mass, params.segment_mass, params.segment_inertia]
    band = zip(layout.band_position, layout.band_velocity) if with_band else ()
    for pos, vel in band:
        node = mbs.AddNode(NodePoint2D(referenceCoordinates=[0.0, 0.0],
                                       initialCoordinates=pos.tolist(),
                                       initialVelocities=vel.tolist()))
        mbs.AddObject(ObjectMassPoint2D(nodeNumber=node, mass=params.band_node_mass))
        nodes.append(node)
        band_nodes.append(node)
        masses += [params.band_node_mass, params.band_node_mass]
    q0, v0 = initial_state
    # then the six deformation coordinates of the sheaves (e, a, b per pulley, half-angle
    # changes, multibody.kernel.sheave) on their modal inertia: at rest and unforced when rigid
    drive = (("rot", inertias["primary"]), ("rot", inertias["secondary"]),
             ("lin", inertias["sheave"]), ("lin", inertias["sheave"]),
             ("rot", inertias["motor"]), ("rot", inertias["load"]),
             *[("rot", inertias["deformation"])] * 6)
    for (kind, value), qi, vi in zip(drive, q0, v0):
        node = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialCoordinates=[float(qi)],
                                  initialVelocities=[float(vi)]))
        if kind == "rot":
            mbs.AddObject(ObjectRotationalMass1D(nodeNumber=node, inertia=value))
        else:
            mbs.AddObject(ObjectMass1D(nodeNumber=node, mass=value))
        nodes.append(node)
        masses.append(value)
    return nodes, segment_bodies, band_nodes, np.asarray(masses)


def build_system(layout, params, inertias: dict, initial_state: tuple, force_function=None,
                 pre_step_function=None, with_band: bool = True) -> BeltSystem:
    """The belt's bodies (:func:`add_bodies`) and the generic object carrying its forces.

    Forces come either from ``force_function`` (an Exudyn force user function, called at every
    stage) or, for the one-evaluation explicit schemes, from
    ``pre_step_function(mbs, t, generic_object)``, which sets the generic object's force vector
    once per step from the system state (Exudyn hands a user function Python lists, which cost
    more than the whole kernel; the pre-step reads the state as numpy arrays).
    """
    exu.config.printToConsole = False
    container = exu.SystemContainer()
    mbs = container.AddSystem()
    nodes, _, _, masses = add_bodies(mbs, layout, params, inertias, initial_state, with_band)
    n_coord = len(masses)
    no_mass = exu.MatrixContainer()
    no_mass.SetWithSparseMatrixCSR(n_coord, n_coord, np.zeros((0, 3)), useDenseMatrix=False)
    if force_function is not None:
        generic = mbs.AddObject(ObjectGenericODE2(nodeNumbers=nodes, massMatrix=no_mass,
                                                  forceUserFunction=force_function))
    else:
        generic = mbs.AddObject(ObjectGenericODE2(nodeNumbers=nodes, massMatrix=no_mass,
                                                  forceVector=np.zeros(n_coord)))
        mbs.SetPreStepUserFunction(lambda mbs_, t: pre_step_function(mbs_, t, generic))
    mbs.Assemble()
    return BeltSystem(container=container, mbs=mbs, n_coordinates=n_coord, masses=masses,
                      generic=generic)


def solver_settings(end_time: float, step_size: float) -> exu.SimulationSettings:
    """Explicit settings measured to work here (see the developers' notes): no solution file,
    sparse linear solver, no end-of-step accelerations, no step cutting by contacts."""
    ss = exu.SimulationSettings()
    ss.timeIntegration.endTime = end_time
    ss.timeIntegration.numberOfSteps = max(1, int(round(end_time / step_size)))
    ss.timeIntegration.verboseMode = 0
    ss.timeIntegration.explicit.computeEndOfStepAccelerations = False
    ss.timeIntegration.discontinuous.useRecommendedStepSize = False
    ss.solution.file.write = False
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ss.show.statistics = False
    return ss
