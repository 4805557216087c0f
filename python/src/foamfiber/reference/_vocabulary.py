"""One vocabulary of the model options: :class:`Options` fields and case keywords.

:data:`CASE_OPTIONS` is the one table that maps every field of
:class:`foamfiber.reference.Options` (and of its
:class:`foamfiber.reference.Elasticity`) to the keyword of a fibre set's
dictionary in ``constant/fiberCloudProperties`` (``fiberDefaults`` and
``fiberSets.<set>``, read by ``fiberSet::readOptions`` and
``fiberSet::readElasticJoints``, src/fiberCloud/fiberSet/fiberSet.C), with the
default the C++ case reader uses when the entry is absent. The name of a field
is the case keyword in snake_case (``viscousDrag`` -> ``viscous_drag``, ``cD`` ->
``c_d``, ``startEnd`` -> ``start_end``; ``elasticJoints`` -> ``elastic``).
:meth:`Options.from_case <foamfiber.reference.Options.from_case>` and
:meth:`Options.to_case <foamfiber.reference.Options.to_case>` translate
through it, and the defaults of ``Options`` are these C++ defaults, so that
``Options()`` means what a case means without the optional entries.

``forces`` is the one entry the case requires; ``Options()`` stands for
``forces (viscousDrag strainTorque)``, the selection of the C++ core's
``ForceTerms()`` (src/fiberCloud/fiberMath/fiberTypes.hpp).

This module imports nothing of the model, so that ``_model`` can use it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

__all__ = [
    "CASE_OPTIONS",
    "DEFAULT_FORCES",
    "FORCE_TERMS",
    "REQUIRED",
    "CaseKeyword",
    "case_keyword",
]

#: How a field appears in the case:
#: ``term``: a word of ``forces`` (the field is a bool);
#: ``entry``: an entry of the set with a default;
#: ``term+entry``: a word of ``forces`` that needs an entry of the same name
#: (given exactly when the term is selected);
#: ``term+cloud``: a word of ``forces`` whose value is a top-level entry of
#: fiberCloudProperties (``gravity``: ``g``);
#: ``elastic``: an entry of the set's ``elasticJoints`` sub-dictionary.
Kind = Literal["term", "entry", "term+entry", "term+cloud", "elastic"]


class _Required:
    """Marker of an entry that the case requires (no default)."""

    def __repr__(self) -> str:
        return "REQUIRED"


#: Default of an entry the case requires.
REQUIRED = _Required()


@dataclass(frozen=True)
class CaseKeyword:
    """One row of :data:`CASE_OPTIONS`.

    Attributes
    ----------
    field : str
        Field of ``Options`` (``elastic.<name>`` for a field of ``Elasticity``).
    keyword : str
        Keyword of the set's dictionary (of ``elasticJoints`` for kind
        ``elastic``; for kind ``term+cloud`` the word of ``forces``).
    kind : {"term", "entry", "term+entry", "term+cloud", "elastic"}
        How the field appears in the case (see the module's ``Kind``).
    default : object
        What the C++ case reader takes when the entry is absent
        (:data:`REQUIRED`: the case must give it); for a term, whether the
        term is on in ``Options()`` (``forces`` itself is required).
    values : tuple of str
        The allowed words of a word entry; empty for numbers, vectors, terms.
    cloud_keyword : str
        Kind ``term+cloud``: the top-level entry of fiberCloudProperties that
        holds the value (``g`` [m/s^2], default ``(0 0 0)``); else empty.
    meaning : str
        What it is, with its unit and allowed range.

    """

    field: str
    keyword: str
    kind: Kind
    default: object
    values: tuple[str, ...] = ()
    cloud_keyword: str = ""
    meaning: str = ""


#: The words of ``forces`` (fiberSet.C ``forceNames``), in the C++ order.
FORCE_TERMS: tuple[str, ...] = (
    "viscousDrag",
    "correlationDrag",
    "dynamicDrag",
    "strainTorque",
    "gravity",
    "externalForce",
    "elasticJoints",
    "externalTorque",
)

#: The force terms of ``Options()``: those of the C++ core's ``ForceTerms()``.
DEFAULT_FORCES: tuple[str, ...] = ("viscousDrag", "strainTorque")

#: Every option of the model, as :class:`CaseKeyword` rows.
CASE_OPTIONS: tuple[CaseKeyword, ...] = (
    CaseKeyword(
        "viscous_drag", "viscousDrag", "term", True,
        meaning="Stokes drag and torque of the equivalent spheroid (2.9-2.12)",
    ),
    CaseKeyword(
        "correlation_drag", "correlationDrag", "term", False,
        meaning="finite-Reynolds drag: viscousDrag raised to the cylinder drag at the "
        "segment Reynolds numbers (docs/model.md section 14); needs viscousDrag, "
        "excludes dynamicDrag",
    ),
    CaseKeyword(
        "dynamic_drag", "dynamicDrag", "term", False,
        meaning="cross-flow (form) drag and torque (2.3.2)",
    ),
    CaseKeyword(
        "strain_torque", "strainTorque", "term", True,
        meaning="strain-rate torques (the H : E terms of 2.10 and 2.17)",
    ),
    CaseKeyword(
        "gravity", "gravity", "term+cloud", None, cloud_keyword="g",
        meaning="buoyant weight (m - rho_f V) g; g [m/s^2] is the cloud's entry g, "
        "default (0 0 0)",
    ),
    CaseKeyword(
        "external_force", "externalForce", "term+entry", None,
        meaning="constant force per segment [N]: one vector or N vectors, given "
        "exactly when forces selects externalForce",
    ),
    CaseKeyword(
        "external_torque", "externalTorque", "term+entry", None,
        meaning="constant torque per segment [N m]: one vector or N vectors, given "
        "exactly when forces selects externalTorque",
    ),
    CaseKeyword(
        "elastic", "elasticJoints", "term+entry", None,
        meaning="elastic bending and twisting joints (section 9): the sub-dictionary "
        "elasticJoints { E ...; }, given exactly when forces selects elasticJoints",
    ),
    CaseKeyword(
        "c_d", "cD", "entry", 1.0,
        meaning="cross-flow drag coefficient C_D [-] of dynamicDrag, >= 0",
    ),
    CaseKeyword(
        "rotational_inertia", "rotationalInertia", "entry", "cylinder",
        values=("cylinder", "thinRod", "none"),
        meaning="rotational inertia model (B.12-B.15, 4.3, or massless rotation)",
    ),
    CaseKeyword(
        "solver", "solver", "entry", "direct", values=("direct", "tikhonov"),
        meaning="joint-force solver: block-Thomas elimination or Tikhonov (appendix C)",
    ),
    CaseKeyword(
        "tikhonov_alpha", "tikhonovAlpha", "entry", 0.0,
        meaning="Tikhonov parameter relative to max |A_ab| [-], >= 0 (solver tikhonov)",
    ),
    CaseKeyword(
        "scheme", "scheme", "entry", "projected",
        values=("projected", "thesis", "extrapolated"),
        meaning="time step (docs/model.md section 7)",
    ),
    CaseKeyword(
        "start_end", "startEnd", "entry", "free", values=("free", "pinned", "clamped"),
        meaning="condition at the start point of segment 0 (section 9.5)",
    ),
    CaseKeyword(
        "elastic.young_modulus", "E", "elastic", REQUIRED,
        meaning="Young's modulus [Pa], >= 0",
    ),
    CaseKeyword(
        "elastic.shear_modulus", "G", "elastic", None,
        meaning="shear modulus [Pa], >= 0; absent (None): E/(2 (1 + 0.3))",
    ),
    CaseKeyword(
        "elastic.damping_time", "dampingTime", "elastic", 0.0,
        meaning="Kelvin-Voigt retardation time tau_d [s], >= 0",
    ),
    CaseKeyword(
        "elastic.moments", "moments", "elastic", "implicit", values=("implicit", "explicit"),
        meaning="joint moments implicit in the new w or explicit (section 9.4)",
    ),
    CaseKeyword(
        "elastic.equilibrium", "equilibrium", "elastic", "straight",
        values=("straight", "initial", "curvature"),
        meaning="equilibrium joint rotations theta0: zero, those of each fibre's "
        "initial shape (per fibre: not in the dictionary), or l_joint (kappa_x, "
        "kappa_y, tau) from the entry curvature",
    ),
    CaseKeyword(
        "elastic.equilibrium", "curvature", "elastic", REQUIRED,
        meaning="(kappa_x kappa_y [1/m] tau [rad/m]) of equilibrium curvature, "
        "required there and refused otherwise",
    ),
)


def case_keyword(keyword: str, *, elastic: bool = False) -> CaseKeyword:
    """Return the row of a case keyword.

    Parameters
    ----------
    keyword : str
        Keyword of a set (``cD``, ``viscousDrag``, ...) or, with ``elastic``, of
        its ``elasticJoints`` sub-dictionary (``E``, ``G``, ...).
    elastic : bool
        Look the keyword up in ``elasticJoints``.

    Returns
    -------
    CaseKeyword
        The row.

    Raises
    ------
    KeyError
        If the keyword is not in the table.

    """
    for row in CASE_OPTIONS:
        if row.keyword == keyword and (row.kind == "elastic") == elastic:
            return row
    raise KeyError(f"{keyword!r} is not a model keyword of a fibre set")
