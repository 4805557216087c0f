"""Pure-numpy reference implementation of the foamfiber fibre model.

The model is specified in ``docs/model.md`` (Andric 2012, with the corrections
listed there): chains of rigid cylindrical segments in a flow, with viscous
(Kim & Karrila, Cox equivalent spheroid) and dynamic drag, strain-rate torques,
gravity and external forces, rotational inertia, joint forces from the velocity
form of the connectivity constraint, and a projected position update that keeps
the joints closed and the axes unit.

Modules
-------
``_resistance``
    Equivalent spheroid and resistance functions (thesis 2.7-2.8, 2.3.1).
``_model``
    State, options, the time step and diagnostics (thesis 2.1-2.31, B, ch. 4).
``_scene``
    The scene / state text files shared with the C++ driver.
"""

from __future__ import annotations

from ._model import (
    Energies,
    FiberSet,
    FlowAtCentres,
    Fluid,
    LinearFlow,
    Options,
    StepDiagnostics,
    energies,
    inertia_tensor,
    joint_gaps,
    make_fibers,
    run,
    step,
    straight_fibers,
)
from ._resistance import (
    COX_MIN_ASPECT_RATIO,
    ResistanceFunctions,
    check_cox_validity,
    cox_aspect_ratio,
    eccentricity,
    jeffery_shape_factor,
    resistance_from_aspect_ratio,
    resistance_from_eccentricity,
    segment_resistance,
)
from ._scene import Scene, State, read_scene, read_state, write_scene, write_state

__all__ = [
    "COX_MIN_ASPECT_RATIO",
    "Energies",
    "FiberSet",
    "FlowAtCentres",
    "Fluid",
    "LinearFlow",
    "Options",
    "ResistanceFunctions",
    "Scene",
    "State",
    "StepDiagnostics",
    "check_cox_validity",
    "cox_aspect_ratio",
    "eccentricity",
    "energies",
    "inertia_tensor",
    "jeffery_shape_factor",
    "joint_gaps",
    "make_fibers",
    "read_scene",
    "read_state",
    "resistance_from_aspect_ratio",
    "resistance_from_eccentricity",
    "run",
    "segment_resistance",
    "step",
    "straight_fibers",
    "write_scene",
    "write_state",
]
