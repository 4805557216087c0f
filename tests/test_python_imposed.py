"""``foamfiber imposed-flow``: 0/U = U0 + G x from the case's linear flow.

References: the analytic cell centres of the uniform 10 x 10 x 10 box of side
0.1 m (``((i + 1/2) h, (j + 1/2) h, (k + 1/2) h)``, ``h = 0.01 m``) and its face
centres, at which ``U0 + G x`` is evaluated by hand; an ``empty`` patch of the
2-D cavity keeps its type.
"""

from __future__ import annotations

from pathlib import Path

import foamlib
import numpy as np
import pytest

import foamfiber as ff
from foamfiber._cli import main

pytestmark = pytest.mark.openfoam

G = np.array([[0.0, 10.0, 0.0], [5.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
U0 = np.array([0.1, 0.0, 0.0])


def _centres(n: int = 10, size: float = 0.1) -> np.ndarray:
    h = size / n
    c = (np.arange(n) + 0.5) * h
    z, y, x = np.meshgrid(c, c, c, indexing="ij")  # blockMesh order: x fastest
    return np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)


def test_write_imposed_flow_box(
    tmp_path: Path, foam_env: dict[str, str], monkeypatch: pytest.MonkeyPatch
) -> None:
    case = ff.new_case("imposedShear", tmp_path / "shear")
    ff.set_parameters(case, {"flow.G": G.ravel().tolist(), "flow.U0": U0.tolist()})
    np.testing.assert_array_equal(ff.linear_flow_of(case)[1], G)
    for k, v in foam_env.items():
        monkeypatch.setenv(k, v)
    path = ff.write_imposed_flow(case)  # makes the mesh first
    assert path == case / "0" / "U" and ff.has_mesh(case)
    U = foamlib.FoamFieldFile(path)
    np.testing.assert_allclose(
        np.asarray(U.internal_field), U0 + _centres() @ G.T, rtol=0, atol=1e-15
    )
    walls = U.boundary_field["walls"]
    assert walls["type"] == "fixedValue"
    face_values = np.asarray(walls["value"])
    assert face_values.shape == (600, 3)
    # on the face x = 0.1 (u = U0 + G x with x = 0.1): some face values are exact
    want_corner = U0 + np.array([0.1, 0.005, 0.005]) @ G.T
    assert np.min(np.abs(face_values - want_corner).sum(axis=1)) < 1e-15
    assert not (case / "0" / "C").exists()

    # --freeze switches the case to the frozen interpolated flow
    assert main(["imposed-flow", str(case), "--freeze"]) == 0
    flow = ff.get_parameter(case, "flow")
    assert flow == {"type": "interpolated", "frozen": True}
    # now only explicit G works
    with pytest.raises(ValueError, match="not linear"):
        ff.write_imposed_flow(case)
    ff.write_imposed_flow(case, G=2 * G)
    np.testing.assert_allclose(
        np.asarray(foamlib.FoamFieldFile(path).internal_field), _centres() @ (2 * G).T, atol=1e-15
    )


def test_imposed_flow_keeps_empty_patches(tmp_path: Path, foam_env: dict[str, str]) -> None:
    case = ff.new_case("cavity", tmp_path / "cavity")
    ff.set_parameters(
        case,
        {"blockMeshDict.blocks": "(hex (0 1 2 3 4 5 6 7) (4 4 1) simpleGrading (1 1 1))"},
    )
    ff.write_imposed_flow(case, G=G, env=foam_env)
    U = foamlib.FoamFieldFile(case / "0" / "U")
    assert U.boundary_field["frontAndBack"]["type"] == "empty"
    assert U.boundary_field["movingWall"]["type"] == "fixedValue"
    internal = np.asarray(U.internal_field)
    assert internal.shape == (16, 3)
    np.testing.assert_allclose(internal[:, 2], 0.0)
