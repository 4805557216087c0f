"""Placement for suspensions: ``placement box`` with ``orientation random`` and
``overlap none`` (random sequential addition), docs/model.md section 12.7.

References, by test:
- isotropy (analytical): for p uniform on the unit sphere, ``<p_i p_j> = delta_ij/3``
  and ``<p_i^4> = 1/5`` (``<p_x^(2k)> = 1/(2k + 1)``: p_x is uniform on [-1, 1],
  Archimedes); the standard error of the mean of F = 5000 fibres follows from the
  exact variances ``var(p_x^2) = 1/5 - 1/9 = 4/45``, ``var(p_x p_y) = <p_x^2 p_y^2> =
  1/15`` and ``var(p_x^4) = 1/9 - 1/25 = 16/225``; every component is checked within
  5 standard errors (a false failure has a probability below 1e-5 per component).
  The fourth moment tells an isotropic draw from one that puts the axes along the
  six directions +-x, +-y, +-z (``<p p> = I/3`` too, but ``<p_x^4> = 1/3``);
- the shape (by construction): a straight fibre keeps all its segment axes equal to
  the drawn direction and its centres on the line through them, joints closed;
- reproducibility: the same seed gives the same fibres to the last bit, another
  seed others;
- no overlap (independent implementation): every pair of segments of different
  fibres of the placed set has a capsule gap >= 0, computed with the numpy
  reference's closest distance (``segment_distance``, a closest-point algorithm
  other than the C++ one; candidate pairs from a scipy k-d tree, cross-checked
  against the all-pairs ``contacts_brute_force`` on a part) from the written
  initial state; the same draws with overlaps allowed have many (so the check
  can fail);
- independence of the processors (the serial run as reference): np 2 places the
  same fibres bitwise;
- the impossible request: a clear error naming the set, the entry and the counts
  placed and asked, a non-zero exit, nothing written (solver and checker).
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from foamfiber._results import FiberSetState, read_field, read_state
from foamfiber.reference import contacts_brute_force, segment_distance

from cloudcase import (
    HEADER,
    copy_tutorial,
    expect_clean_failure,
    initial_state,
    run,
    set_control,
)

pytestmark = pytest.mark.solver


def _props(sets: str, extra: str = "") -> str:
    return (
        HEADER
        + f"""
rhoFluid 1.2;
flow {{ type linear; U0 (0 0 0); G (0 0 0  0 0 0  0 0 0); }}
timeStep {{ type flow; }}
wallInteraction stick;
{extra}
fiberSets
{{
{sets}
}}
"""
    )


def _set(
    name: str, placement: str, *, segments: int = 3, d: float = 50e-6, length: float = 1e-3
) -> str:
    return f"""
    {name}
    {{
        segments    {segments};
        d           {d:g};
        l           {length:g};
        rho         1380;
        forces      (viscousDrag);
        shape       straight;
        direction   (1 0 0);
        placement   {{ {placement} }}
    }}"""


def _case(tmp: Path, name: str, sets: str, *, mesh: bool = True) -> Path:
    """imposedShear's 0.1 m box (10^3 cells), fluid at rest, writePrecision 17."""
    case = copy_tutorial("imposedShear", tmp / name)
    set_control(case, endTime="1e-3", deltaT="1e-3", writeInterval="1", writePrecision="17")
    (case / "constant" / "fiberCloudProperties").write_text(_props(sets))
    return case


def _state(case: Path, env: dict[str, str]) -> dict[str, FiberSetState]:
    if not (case / "constant" / "polyMesh").is_dir():
        run(["blockMesh"], case, env)
    return initial_state(case, env)


BOX = "min (0.01 0.01 0.01); max (0.09 0.09 0.09);"


@pytest.fixture(scope="module")
def random_sets(
    tmp_path_factory: pytest.TempPathFactory, foam_env: dict[str, str]
) -> dict[str, dict[str, FiberSetState]]:
    """5000 straight fibres of 3 segments, orientation random, seeds 7 (twice) and 8."""
    tmp = tmp_path_factory.mktemp("orientation")
    out = {}
    for name, seed in (("a", 7), ("b", 7), ("c", 8)):
        placement = f"type box; count 5000; {BOX} seed {seed}; orientation random;"
        case = _case(tmp, name, _set("iso", placement))
        out[name] = _state(case, foam_env)
    return out


def test_random_orientation_is_isotropic(
    random_sets: dict[str, dict[str, FiberSetState]],
) -> None:
    s = random_sets["a"]["iso"]
    p = s.axis[:, 0, :]
    n = len(p)
    assert n == 5000
    assert np.allclose(np.linalg.norm(p, axis=1), 1, atol=1e-12)
    a = p.T @ p / n
    se_diag, se_off = np.sqrt(4 / 45 / n), np.sqrt(1 / 15 / n)
    for i in range(3):
        for j in range(3):
            want, se = (1 / 3, se_diag) if i == j else (0.0, se_off)
            assert abs(a[i, j] - want) < 5 * se, (i, j, a[i, j], se)
    fourth = (p**4).mean(axis=0)
    se4 = np.sqrt(16 / 225 / n)
    assert np.all(np.abs(fourth - 1 / 5) < 5 * se4), (fourth, se4)


def test_random_orientation_keeps_the_shape(
    random_sets: dict[str, dict[str, FiberSetState]],
) -> None:
    s = random_sets["a"]["iso"]
    z, r = s.axis, s.centre
    # straight: every segment along the fibre's direction, joints closed
    assert np.abs(z - z[:, :1, :]).max() < 1e-14
    seg = s.length[0]
    ends = r[:, :-1, :] + 0.5 * seg * z[:, :-1, :]
    starts = r[:, 1:, :] - 0.5 * seg * z[:, 1:, :]
    assert np.abs(ends - starts).max() < 1e-15
    # the centres of mass in the box
    c = r.mean(axis=1)
    assert c.min() >= 0.01 and c.max() <= 0.09


def test_random_orientation_is_reproducible(
    random_sets: dict[str, dict[str, FiberSetState]],
) -> None:
    a, b, c = (random_sets[k]["iso"] for k in "abc")
    assert np.array_equal(a.axis, b.axis) and np.array_equal(a.centre, b.centre)
    assert not np.allclose(a.axis, c.axis)


def _overlaps(s: FiberSetState) -> tuple[int, float]:
    """Pairs of segments of different fibres whose capsules overlap, and the smallest
    gap between segments of different fibres [m]: the numpy reference's closest
    distance (``segment_distance``) on every pair of centres closer than l + d (a
    k-d tree of scipy: two capsules farther apart cannot touch); the brute force of
    all pairs (``contacts_brute_force``) on the first 300 fibres agrees."""
    from scipy.spatial import cKDTree

    nf, ns = s.axis.shape[:2]
    r = s.centre.reshape(-1, 3)
    z = s.axis.reshape(-1, 3)
    fibre = np.repeat(np.arange(nf), ns)
    half = 0.5 * float(s.length.max())
    d = float(s.d.max())
    pairs = cKDTree(r).query_pairs(2 * half + d, output_type="ndarray")
    pairs = pairs[fibre[pairs[:, 0]] != fibre[pairs[:, 1]]]
    a, b = pairs[:, 0], pairs[:, 1]
    e0, e1 = r - half * z, r + half * z
    gaps = segment_distance(e0[a], e1[a], e0[b], e1[b]) - d
    # the brute force on a part: the same overlaps
    m = 300 * ns
    bf, bf_gaps = contacts_brute_force(
        r[:m],
        z[:m],
        np.full(m, 2 * half),
        np.full(m, d),
        fibre[:m],
        np.tile(np.arange(ns), 300),
        0.0,
    )
    bf_other = fibre[bf[:, 0]] != fibre[bf[:, 1]]
    sub = (a < m) & (b < m) & (gaps < 0)
    assert int(bf_other.sum()) == int(sub.sum())
    return int((gaps < 0).sum()), float(gaps.min())


# 1000 fibres of 3 segments, l = 1 mm, d = 0.2 mm, centres in a 1 cm cube: the
# capsules fill about 10 % of it
DENSE = dict(segments=3, d=2e-4, length=1e-3)
DENSE_BOX = "min (0.045 0.045 0.045); max (0.055 0.055 0.055);"


def test_random_sequential_addition_places_without_overlap(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    placement = f"type box; count 1000; {DENSE_BOX} seed 3; orientation random;"
    rsa = _case(tmp_path, "rsa", _set("dense", placement + " overlap none;", **DENSE))
    free = _case(tmp_path, "free", _set("dense", placement, **DENSE))
    s = _state(rsa, foam_env)["dense"]
    assert s.axis.shape[:2] == (1000, 3)
    n_overlap, min_gap = _overlaps(s)
    assert n_overlap == 0 and min_gap >= 0, (n_overlap, min_gap)
    # random orientations still (the first segments' <p p> near I/3 within 5 SE)
    p = s.axis[:, 0, :]
    assert np.all(np.abs(np.diag(p.T @ p) / 1000 - 1 / 3) < 5 * np.sqrt(4 / 45 / 1000))
    # the same draws with overlaps allowed overlap a lot
    n_free, _ = _overlaps(_state(free, foam_env)["dense"])
    assert n_free > 100, n_free


def test_random_sequential_addition_with_fixed_orientation(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """Parallel fibres along x (orientation fixed, the default) pack too."""
    placement = f"type box; count 500; {DENSE_BOX} seed 4; overlap none;"
    s = _state(_case(tmp_path, "rsa", _set("dense", placement, **DENSE)), foam_env)["dense"]
    assert np.abs(s.axis - np.array([1.0, 0, 0])).max() == 0
    n_overlap, min_gap = _overlaps(s)
    assert n_overlap == 0 and min_gap >= 0, (n_overlap, min_gap)


def test_impossible_request_is_a_clean_error(tmp_path: Path, foam_env: dict[str, str]) -> None:
    placement = (
        f"type box; count 20000; {DENSE_BOX} seed 3; orientation random;"
        " overlap none; maxAttempts 20;"
    )
    case = _case(tmp_path, "full", _set("dense", placement, **DENSE))
    run(["blockMesh"], case, foam_env)
    pattern = re.compile(
        r"placed (\d+) of the 20000 fibres asked \(entry 'fiberSets\.dense\.placement\.count'\)"
    )
    proc = run(["checkFiberCloud"], case, foam_env, check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    m = pattern.search(out)
    assert m, out[-2000:]
    assert 0 < int(m.group(1)) < 20000
    assert "maxAttempts" in out and "Fibre set dense" in out
    expect_clean_failure(case, foam_env, "of the 20000 fibres asked", "RSA cannot place")
    assert not (case / "postProcessing").exists()


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ("orientation isotropic;", "random"),  # the allowed words are listed
        ("overlap never;", "allowed"),
        ("maxAttempts 10;", "is used with 'overlap none' only"),
        ("overlap none; maxAttempts 0;", "must be >= 1"),
    ],
)
def test_bad_placement_entries_are_refused(
    tmp_path: Path, foam_env: dict[str, str], entry: str, message: str
) -> None:
    placement = f"type box; count 10; {BOX} seed 1; {entry}"
    case = _case(tmp_path, "bad", _set("s", placement))
    proc = run(["checkFiberCloud"], case, foam_env, check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and message in out, out[-2000:]
    key = entry.split()[-2] if entry.count(";") > 1 else entry.split()[0]
    assert key in out, out[-2000:]


def test_random_placement_is_independent_of_the_processors(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """Every processor draws every fibre (the serial draws, centre then rotation, with
    the RSA rejections) and keeps those whose segment 0 it owns: np 2 (the box cut at
    x = 0.05, through the placement) gives the serial fibres, ids, centres and axes
    bitwise (fluid at rest: one step moves nothing)."""
    from test_parallel import DECOMPOSE, MPIRUN

    placement = f"type box; count 300; {DENSE_BOX} seed 5; orientation random; overlap none;"
    serial = _case(tmp_path, "serial", _set("dense", placement, **DENSE))
    set_control(serial, writeInterval="1e-3")
    run(["blockMesh"], serial, foam_env)
    par = tmp_path / "par"
    shutil.copytree(serial, par)
    run(["fiberIcoFoam"], serial, foam_env)
    (par / "system" / "decomposeParDict").write_text(
        DECOMPOSE.format(n=2, method="simple", nx=2, ny=1)
    )
    run(["decomposePar", "-force"], par, foam_env)
    proc = subprocess.run(
        [*MPIRUN, "-np", "2", "fiberIcoFoam", "-parallel", "-case", str(par)],
        env=foam_env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    run(["reconstructPar"], par, foam_env)
    a, b = read_state(serial, "0.001")["dense"], read_state(par, "0.001")["dense"]
    assert len(a.fiber_id) == 300
    np.testing.assert_array_equal(b.fiber_id, a.fiber_id)
    np.testing.assert_array_equal(b.centre, a.centre)
    np.testing.assert_array_equal(b.axis, a.axis)
    # both processors hold segments (the cut goes through the placement)
    held = [
        len(read_field(par / f"processor{p}" / "0.001" / "lagrangian" / "fiberCloud" / "fiberId"))
        for p in (0, 1)
    ]
    assert sum(held) == 900 and min(held) > 0, held


def test_random_orientation_turns_a_zigzag_rigidly(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """A zigzag of 5 segments at 60 deg, turned as a whole: every neighbouring pair of
    axes still at 60 deg (cos = 1/2), every joint closed, the plane of the zigzag (the
    normal z_0 x z_1) isotropic like the axes (its <n n> = I/3 within 5 SE of 2000)."""
    body = _set("zz", f"type box; count 2000; {BOX} seed 2; orientation random;", segments=5)
    body = body.replace("shape       straight;", "shape zigzag; angle 60; normal (0 0 1);")
    s = _state(_case(tmp_path, "zz", body), foam_env)["zz"]
    z, r = s.axis, s.centre
    cos = np.einsum("fij,fij->fi", z[:, 1:], z[:, :-1])
    assert np.abs(cos - 0.5).max() < 1e-12
    seg = s.length[0]
    gap = (r[:, 1:] - 0.5 * seg * z[:, 1:]) - (r[:, :-1] + 0.5 * seg * z[:, :-1])
    assert np.abs(gap).max() < 1e-15
    n = np.cross(z[:, 0], z[:, 1])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    a = n.T @ n / len(n)
    assert np.all(np.abs(np.diag(a) - 1 / 3) < 5 * np.sqrt(4 / 45 / len(n))), a


def test_random_sequential_addition_keeps_apart_from_the_sets_before(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """A set placed with overlap allowed ("bath", 500 fibres), then one with overlap none
    ("rsa", 500) in the same box: no capsule of rsa overlaps one of bath or of rsa
    (numpy, as above), while bath overlaps itself; np 2 gives the same fibres (every
    processor records every fibre of bath, not only those it keeps)."""
    from test_parallel import DECOMPOSE, MPIRUN

    common = f"{DENSE_BOX} orientation random;"
    sets = _set("bath", f"type box; count 500; {common} seed 1;", **DENSE) + _set(
        "rsa", f"type box; count 500; {common} seed 2; overlap none;", **DENSE
    )
    case = _case(tmp_path, "two", sets)
    set_control(case, writeInterval="1e-3")
    run(["blockMesh"], case, foam_env)
    par = tmp_path / "par"
    shutil.copytree(case, par)
    state = initial_state(case, foam_env)
    bath, rsa = state["bath"], state["rsa"]
    n_bath, _ = _overlaps(bath)
    assert n_bath > 10, n_bath
    n_rsa, gap_rsa = _overlaps(rsa)
    assert n_rsa == 0 and gap_rsa >= 0
    # rsa against bath: every pair of centres closer than l + d
    rb, zb = bath.centre.reshape(-1, 3), bath.axis.reshape(-1, 3)
    rr, zr = rsa.centre.reshape(-1, 3), rsa.axis.reshape(-1, 3)
    half, d = 0.5 * float(rsa.length.max()), float(rsa.d.max())
    from scipy.spatial import cKDTree

    near = cKDTree(rr).query_ball_tree(cKDTree(rb), 2 * half + d)
    a = np.repeat(np.arange(len(rr)), [len(x) for x in near])
    b = np.concatenate([np.asarray(x, dtype=int) for x in near])
    assert len(a) > 100  # close pairs exist
    gaps = (
        segment_distance(
            rr[a] - half * zr[a], rr[a] + half * zr[a], rb[b] - half * zb[b], rb[b] + half * zb[b]
        )
        - d
    )
    assert gaps.min() >= 0, gaps.min()
    # the same placement in parallel
    run(["fiberIcoFoam"], case, foam_env)
    (par / "system" / "decomposeParDict").write_text(
        DECOMPOSE.format(n=2, method="simple", nx=2, ny=1)
    )
    run(["decomposePar", "-force"], par, foam_env)
    proc = subprocess.run(
        [*MPIRUN, "-np", "2", "fiberIcoFoam", "-parallel", "-case", str(par)],
        env=foam_env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    run(["reconstructPar"], par, foam_env)
    for name in ("bath", "rsa"):
        s1, s2 = read_state(case, "0.001")[name], read_state(par, "0.001")[name]
        np.testing.assert_array_equal(s2.fiber_id, s1.fiber_id)
        np.testing.assert_array_equal(s2.centre, s1.centre)
        np.testing.assert_array_equal(s2.axis, s1.axis)
