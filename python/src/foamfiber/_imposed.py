"""Write an imposed linear flow ``u = U0 + G x`` as the velocity field ``0/U``.

At the centres of ``postProcess -func writeCellCentres``, with foamlib: every
patch with a value becomes ``fixedValue``. A frozen interpolated flow then
carries the fibres through the flow ``type linear`` imposes, and the pictures
show it.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from foamfiber._case import CLOUD_PROPERTIES, case_path, read_dictionary, set_parameters
from foamfiber._run import has_mesh, run_application

__all__ = ["linear_flow_of", "write_imposed_flow"]


def linear_flow_of(case: str | os.PathLike[str]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return ``U0`` and ``G`` of the linear flow of a case.

    Parameters
    ----------
    case
        Case folder with ``flow { type linear; U0 ...; G ...; }``.

    Returns
    -------
    U0 : ndarray, shape (3,)
        Velocity at the origin [m/s].
    G : ndarray, shape (3, 3)
        Velocity gradient, ``G[a, b] = du_a/dx_b`` [1/s].

    Raises
    ------
    ValueError
        If the flow is not linear.

    """
    root = case_path(case)
    flow = read_dictionary(root / CLOUD_PROPERTIES).get("flow", {})
    if not isinstance(flow, Mapping) or flow.get("type") != "linear":
        kind = flow.get("type") if isinstance(flow, Mapping) else None
        raise ValueError(
            f"{root}: flow.type is {kind}, not linear: give U0 and G "
            "(foamfiber imposed-flow CASE --G '(...)')"
        )
    u0 = np.asarray(flow.get("U0", [0.0, 0.0, 0.0]), dtype=np.float64).reshape(3)
    g = np.asarray(flow["G"], dtype=np.float64).reshape(3, 3)
    return u0, g


def write_imposed_flow(
    case: str | os.PathLike[str],
    *,
    U0: ArrayLike | None = None,
    G: ArrayLike | None = None,
    time: str = "0",
    freeze: bool = False,
    env: Mapping[str, str] | None = None,
) -> Path:
    """Write ``<time>/U = U0 + G x`` at the cell and boundary face centres.

    Parameters
    ----------
    case
        Case folder (its mesh is made with blockMesh first if it has none).
    U0
        Velocity at the origin [m/s], shape (3,); with ``G``, overrides the
        case's linear flow.
    G
        Velocity gradient ``G[a, b] = du_a/dx_b`` [1/s], shape (3, 3) or 9
        numbers row-major; the case's ``flow.G`` when None.
    time
        Time folder of the field.
    freeze
        Also switch the case to ``flow { type interpolated; frozen true; }``
        (U0 and G leave the dictionary).
    env
        Environment of the OpenFOAM runs (see :func:`foamfiber.run_application`).

    Returns
    -------
    Path
        The velocity file written.

    Raises
    ------
    ValueError, OpenFOAMNotFoundError
        No ``G`` given nor a linear flow; no OpenFOAM (``postProcess``).

    """
    import foamlib

    root = case_path(case)
    if G is None:
        u0, g = linear_flow_of(root)
        if U0 is not None:
            u0 = np.asarray(U0, dtype=np.float64).reshape(3)
    else:
        g = np.asarray(G, dtype=np.float64).reshape(3, 3)
        u0 = np.zeros(3) if U0 is None else np.asarray(U0, dtype=np.float64).reshape(3)
    folder = root / time
    if not (folder / "U").is_file():
        orig = root / f"{time}.orig" / "U"
        if not orig.is_file():
            raise FileNotFoundError(f"{folder / 'U'}: no velocity file to write into")
        folder.mkdir(exist_ok=True)
        for p in orig.parent.iterdir():
            if p.is_file() and not (folder / p.name).exists():
                (folder / p.name).write_bytes(p.read_bytes())
    if not has_mesh(root):
        run_application(root, "blockMesh", env=env, progress=False, validate=False)
    centres_args = ["-func", "writeCellCentres", "-time", time]
    run_application(root, "postProcess", args=centres_args, env=env, progress=False, validate=False)
    try:
        C = foamlib.FoamFieldFile(folder / "C")
        U = foamlib.FoamFieldFile(folder / "U")
        centres = np.asarray(C.internal_field, dtype=np.float64).reshape(-1, 3)
        U.internal_field = u0 + centres @ g.T
        boundary = C.boundary_field
        for patch in list(boundary):
            entry: Any = boundary[patch]
            if "value" not in entry:
                continue
            xf = np.asarray(entry["value"], dtype=np.float64)
            if xf.size == 0:
                continue
            U.boundary_field[patch] = {"type": "fixedValue", "value": u0 + xf.reshape(-1, 3) @ g.T}
    finally:
        for name in ("C", "Cx", "Cy", "Cz"):
            (folder / name).unlink(missing_ok=True)
    if freeze:
        set_parameters(root, {"flow": {"type": "interpolated", "frozen": True}})
    return folder / "U"
