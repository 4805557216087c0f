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
``_elastic``
    Elastic joints: frames, joint rotations, bending and twisting moments
    (docs/model.md section 9, beyond the thesis).
``_regimes``
    Studies with elastic fibres: the largest stable time step and the
    Forgacs-Mason regimes in simple shear.
``_scene``
    The scene / state text files shared with the C++ driver.
``_vocabulary``
    The one table of the options: each :class:`Options` field, its keyword in
    a case's fibre set dictionary and the C++ default (:data:`CASE_OPTIONS`).
``_contact``
    Contact geometry of segments (capsule gaps, brute-force contacts, Onsager's
    excluded volume; docs/model.md section 12).
"""

from __future__ import annotations

from ._contact import (
    ContactLaw,
    capsule_excluded_volume,
    closest_parameters,
    contact_forces,
    contacts_brute_force,
    segment_distance,
    segment_triangle_closest,
)
from ._elastic import (
    Elasticity,
    JointState,
    elastic_joint_state,
    joint_stiffness,
    parallel_transport_frames,
    rotation_log,
    second_moments,
)
from ._model import (
    Energies,
    FiberSet,
    FlowAtCentres,
    Fluid,
    LinearFlow,
    Options,
    StartEnd,
    StepDiagnostics,
    elastic_energy,
    energies,
    inertia_tensor,
    joint_gaps,
    make_fibers,
    relative_rotations,
    run,
    step,
    straight_fibers,
    with_frames,
)
from ._regimes import (
    RegimeRow,
    classify_rotation,
    forgacs_mason_critical_ratio,
    forgacs_mason_shape,
    forgacs_mason_study,
    format_regime_table,
    is_stable,
    largest_stable_dt,
    stiffness_ratio,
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
from ._scene import (
    Scene,
    State,
    read_scene,
    read_state,
    read_trajectory,
    write_scene,
    write_state,
)
from ._vocabulary import (
    CASE_OPTIONS,
    DEFAULT_FORCES,
    FORCE_TERMS,
    REQUIRED,
    CaseKeyword,
    case_keyword,
)

__all__ = [
    "CASE_OPTIONS",
    "COX_MIN_ASPECT_RATIO",
    "CaseKeyword",
    "ContactLaw",
    "DEFAULT_FORCES",
    "Elasticity",
    "Energies",
    "FORCE_TERMS",
    "FiberSet",
    "FlowAtCentres",
    "Fluid",
    "JointState",
    "LinearFlow",
    "Options",
    "REQUIRED",
    "RegimeRow",
    "ResistanceFunctions",
    "Scene",
    "StartEnd",
    "State",
    "StepDiagnostics",
    "capsule_excluded_volume",
    "case_keyword",
    "check_cox_validity",
    "classify_rotation",
    "closest_parameters",
    "contact_forces",
    "contacts_brute_force",
    "cox_aspect_ratio",
    "eccentricity",
    "elastic_energy",
    "elastic_joint_state",
    "energies",
    "forgacs_mason_critical_ratio",
    "forgacs_mason_shape",
    "forgacs_mason_study",
    "format_regime_table",
    "inertia_tensor",
    "is_stable",
    "jeffery_shape_factor",
    "joint_gaps",
    "joint_stiffness",
    "largest_stable_dt",
    "make_fibers",
    "parallel_transport_frames",
    "read_scene",
    "read_state",
    "read_trajectory",
    "relative_rotations",
    "resistance_from_aspect_ratio",
    "resistance_from_eccentricity",
    "rotation_log",
    "run",
    "second_moments",
    "segment_distance",
    "segment_triangle_closest",
    "segment_resistance",
    "step",
    "stiffness_ratio",
    "straight_fibers",
    "with_frames",
    "write_scene",
    "write_state",
]
