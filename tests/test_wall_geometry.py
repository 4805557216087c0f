"""Segment-wall contact geometry of the C++ core (docs/model.md 11.2).

References, by test:
- independent implementation: the C++ closest points of a segment and a triangle
  (``fiberWallTest triangles``: the piercing point, else the least of the two ends against
  the triangle and the axis against the three edges) = the numpy reference
  ``foamfiber.reference.segment_triangle_closest`` (a different algorithm: every active
  set of the five constraints of the (s, u, v) prism solved as a KKT system), distances
  within 1e-9 of the scale on random cases, and the closest points too where they are
  unique; special layouts (parallel to the face, lying across an edge, piercing, above a
  vertex) for the degenerate branches;
- analytic: ``fiberWallTest`` alone (hand-worked triangles, a segment lying on a flat wall
  of several faces feels one contact at its middle, two in a corner, the spring kept from
  face to face, the face grid = the brute force).
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

from foamfiber.reference import segment_triangle_closest

pytestmark = pytest.mark.solver


def _cpp(env: dict[str, str], tmp_path: Path, rows: np.ndarray) -> np.ndarray:
    src, out = tmp_path / "tri.txt", tmp_path / "closest.txt"
    with src.open("w") as f:
        for row in rows:
            f.write(" ".join(f"{x:.17g}" for x in row) + "\n")
    proc = subprocess.run(
        ["fiberWallTest", "triangles", str(src), str(out)],
        env=env,
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    return np.loadtxt(out, ndmin=2)


def test_fiberWallTest_passes(foam_env: dict[str, str]) -> None:
    """The core's own unit tests of the wall geometry, search, merge rule and history."""
    proc = subprocess.run(["fiberWallTest"], env=foam_env, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr
    assert "all passed" in proc.stdout


def _random_rows(rng: np.random.Generator, n: int) -> np.ndarray:
    a0 = rng.uniform(-1, 1, size=(n, 3))
    a1 = a0 + rng.uniform(-1.5, 1.5, size=(n, 3))
    tri = rng.uniform(-1, 1, size=(n, 9))
    return np.column_stack([a0, a1, tri])


def _special_rows(rng: np.random.Generator) -> np.ndarray:
    """Degenerate layouts: parallel to the triangle above it and beyond an edge, lying
    across an edge in its plane, piercing, a point segment, ends above a vertex."""
    rows = []
    p0, p1, p2 = np.array([0.0, 0, 0]), np.array([2.0, 0, 0]), np.array([0.0, 2, 0])
    for _ in range(40):
        h = rng.uniform(0.01, 1)
        x0, y0 = rng.uniform(-1, 3, size=2)
        ang = rng.uniform(0, 2 * np.pi)
        ln = rng.uniform(0.1, 2)
        a0 = np.array([x0, y0, h])
        a1 = a0 + ln * np.array([np.cos(ang), np.sin(ang), 0])
        rows.append([*a0, *a1, *p0, *p1, *p2])  # parallel at height h
        a0z, a1z = a0.copy(), a1.copy()
        a0z[2] = a1z[2] = 0
        rows.append([*a0z, *a1z, *p0, *p1, *p2])  # in the plane, across edges
        rows.append([x0 * 0.3, y0 * 0.3, -h, x0 * 0.3, y0 * 0.3, h, *p0, *p1, *p2])
        rows.append([*a0, *a0, *p0, *p1, *p2])  # a point
        rows.append([-h, -h, h, -2 * h, -h, 2 * h, *p0, *p1, *p2])  # beyond vertex p0
    return np.array(rows)


@pytest.mark.parametrize("layout", ["random", "special"])
def test_segment_triangle_cpp_equals_numpy(
    layout: str, foam_env: dict[str, str], tmp_path: Path
) -> None:
    """C++ = numpy KKT enumeration: distance within 1e-9, and where the numpy minimum
    is unique (no other point pair within 1e-6 of it: checked by the two solutions'
    agreement) the closest points too."""
    rng = np.random.default_rng(11 if layout == "random" else 12)
    rows = _random_rows(rng, 400) if layout == "random" else _special_rows(rng)
    res = _cpp(foam_env, tmp_path, rows)
    assert res.shape == (len(rows), 5)
    n_points = 0
    for row, (s, qx, qy, qz, dist) in zip(rows, res, strict=True):
        s_np, q_np, d_np = segment_triangle_closest(
            row[0:3], row[3:6], row[6:9], row[9:12], row[12:15]
        )
        assert dist == pytest.approx(d_np, abs=1e-9), row
        # the C++ points are a closest pair: their distance is the minimum
        a0, a1 = row[0:3], row[3:6]
        p = a0 + s * (a1 - a0)
        assert np.linalg.norm(p - np.array([qx, qy, qz])) == pytest.approx(d_np, abs=1e-9)
        if layout == "random":
            # generic: the closest pair is unique
            assert s == pytest.approx(s_np, abs=1e-7)
            np.testing.assert_allclose([qx, qy, qz], q_np, atol=1e-7)
            n_points += 1
    if layout == "random":
        assert n_points == len(rows)
        # the random cases reach the branches: some pierce (distance 0), most do not
        assert 0 < int((res[:, 4] == 0).sum()) < len(rows) // 2
