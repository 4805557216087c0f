"""fiberCloud in OpenFOAM with elastic joints (docs/model.md section 9).

References, by test:
- bad input: the keyword spec of /work/briefs/keywords.md (``elasticJoints``,
  ``externalTorque``, ``startEnd``): each error names the entry (and the fibre
  set), exits non-zero, and nothing is written;
- restart (elastic joints with ``equilibrium initial``, a pinned set with
  ``anchorForce`` and a set without joints in one cloud): the uninterrupted run
  of the same case, bit for bit (linear flow: nothing is interpolated), and
  ``theta0`` of the restarted run equal to that of the initial shapes;
- frames: ``|y.z|`` and ``||y| - 1|`` below 1e-12 after a run (docs/model.md
  9.1); initial frames of a 9-column shape file are the given ``y``
  orthonormalised against ``z``, of a 6-column one parallel transport
  (:func:`foamfiber.reference.parallel_transport_frames`), to round-off;
- clamped cantilever under its own weight (``dt = 1 s``: each step a Newton
  step of the static problem, docs/model.md 9.4): the discrete small-deflection
  cantilever derived below, to 1e-6 (the geometric non-linearity is
  ``O(phi^2) ~ 1e-9``);
- equilibrium curvature (clamped, no load, inherited from ``fiberDefaults``):
  the joint rotations of the final shape equal ``l_joint (kappa_x, kappa_y, tau)``
  to 1e-10 rad;
- pinned fibre in a viscous liquid under gravity: hangs vertically, its start
  point fixed, the reaction ``anchorForce`` the fibre's weight less buoyancy.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from foamfiber import reference as ref
from foamfiber._results import read_field, read_state, written_times

from cloudcase import (
    copy_tutorial,
    expect_clean_failure,
    fiber_set,
    initial_state,
    run,
    set_control,
    without_entries,
    write_cloud_properties,
)

pytestmark = pytest.mark.solver

D, L, RHO = 50e-6, 1e-3, 1380.0
G_PLANAR = "(0 10 0  5 0 0  0 0 0)"
NO_FLOW = "type linear; G (0 0 0 0 0 0 0 0 0);"
CENTRE = "type points; points ((0.05 0.05 0.05));"
INTERIOR = "type box; count 3; min (0.04 0.04 0.05); max (0.06 0.06 0.05); seed 7;"

ELASTIC_BASE = f"""
        segments        5;
        d               {D};
        l               {L};
        rho             {RHO};
        rotationalInertia cylinder;
"""


@pytest.fixture()
def box(tmp_path: Path, foam_env: dict[str, str]) -> Path:
    """The imposedShear box (0.1 m) with 4 x 4 x 4 cells, meshed."""
    case = copy_tutorial("imposedShear", tmp_path)
    bm = case / "system" / "blockMeshDict"
    bm.write_text(bm.read_text().replace("(10 10 10)", "(4 4 4)"))
    set_control(case, endTime="2e-3", deltaT="1e-3", writeInterval="1e-3")
    run(["blockMesh"], case, foam_env)
    return case


def _set(name: str, body: str, placement: str = CENTRE) -> str:
    return fiber_set(name, body, placement, base=ELASTIC_BASE)


def _properties(case: Path, sets: str, *, flow: str = NO_FLOW, extra: str = "",
                rho_fluid: str = "1.2") -> None:
    write_cloud_properties(case, flow=flow, sets=sets, extra=extra)
    p = case / "constant" / "fiberCloudProperties"
    p.write_text(p.read_text().replace("rhoFluid 1.2;", f"rhoFluid {rho_fluid};"))


def _lagrangian(case: Path, time: str, field: str) -> np.ndarray:
    return np.asarray(read_field(case / time / "lagrangian" / "fiberCloud" / field))


# --------------------------------------------------------------------------- #
# bad input
# --------------------------------------------------------------------------- #
ELASTIC = "forces (viscousDrag elasticJoints);"
BAD_INPUTS = {
    "elasticJoints without the term": (
        "forces (viscousDrag); elasticJoints { E 1e9; }",
        "Entry 'elasticJoints' of fibre set bad is given but 'forces' does not select"
        " elasticJoints",
    ),
    "the term without elasticJoints": (
        ELASTIC, "Fibre set bad: 'forces' selects elasticJoints but the sub-dictionary",
    ),
    "E missing": (
        ELASTIC + " elasticJoints { G 1e9; }",
        "Entry 'E' in elasticJoints of fibre set bad is missing",
    ),
    "E < 0": (
        ELASTIC + " elasticJoints { E -1; }",
        "Entry 'E' in elasticJoints of fibre set bad = -1: must be >= 0",
    ),
    "G < 0": (
        ELASTIC + " elasticJoints { E 1e9; G -2; }",
        "Entry 'G' in elasticJoints of fibre set bad = -2: must be >= 0",
    ),
    "dampingTime < 0": (
        ELASTIC + " elasticJoints { E 1e9; dampingTime -1e-3; }",
        "Entry 'dampingTime' in elasticJoints of fibre set bad = -0.001: must be >= 0",
    ),
    "unknown elasticJoints keyword": (
        ELASTIC + " elasticJoints { E 1e9; nu 0.3; }",
        "Unknown keyword 'nu' in elasticJoints of fibre set bad",
    ),
    "unknown equilibrium": (
        ELASTIC + " elasticJoints { E 1e9; equilibrium bent; }",
        "Entry 'equilibrium' in elasticJoints of fibre set bad: unknown value 'bent'\n"
        "    Valid values: 3(straight initial curvature)",
    ),
    "unknown moments": (
        ELASTIC + " elasticJoints { E 1e9; moments semi; }",
        "Entry 'moments' in elasticJoints of fibre set bad: unknown value 'semi'\n"
        "    Valid values: 2(implicit explicit)",
    ),
    "curvature without equilibrium curvature": (
        ELASTIC + " elasticJoints { E 1e9; curvature (1 0 0); }",
        "Entry 'curvature' in elasticJoints of fibre set bad is given but 'equilibrium'"
        " is straight",
    ),
    "equilibrium curvature without curvature": (
        ELASTIC + " elasticJoints { E 1e9; equilibrium curvature; }",
        "Entry 'curvature' in elasticJoints of fibre set bad is missing",
    ),
    "unknown startEnd": (
        "startEnd welded;",
        "Entry 'startEnd' in bad: unknown value 'welded'\n"
        "    Valid values: 3(free pinned clamped)",
    ),
    "externalTorque without the term": (
        "externalTorque (0 0 1e-12);",
        "Entry 'externalTorque' of fibre set bad is given but 'forces' does not select"
        " externalTorque",
    ),
    "the term without externalTorque": (
        "forces (viscousDrag externalTorque);",
        "Entry 'externalTorque' of fibre set bad is missing: 'forces' selects externalTorque",
    ),
    "externalTorque of the wrong length": (
        "forces (viscousDrag externalTorque); externalTorque ((0 0 1) (0 0 1));",
        "Entry 'externalTorque' of fibre set bad: 2 vectors for 5 segments",
    ),
    "elasticJoints with solver tikhonov": (
        ELASTIC + " elasticJoints { E 1e9; } solver tikhonov; tikhonovAlpha 1e-8;",
        "; given: forces 2(viscousDrag elasticJoints), solver tikhonov, scheme projected,"
        " startEnd free",
    ),
    "startEnd pinned with scheme thesis": (
        "startEnd pinned; scheme thesis;",
        "; given: forces 1(viscousDrag), solver direct, scheme thesis, startEnd pinned",
    ),
    "inherited elasticJoints without the term": (
        "DEFAULTS fiberDefaults { elasticJoints { E 1e9; } }",
        "Entry 'elasticJoints' of fibre set bad is given but 'forces' does not select"
        " elasticJoints",
    ),
    "inherited E < 0": (
        ELASTIC + " elasticJoints { equilibrium initial; }"
        " DEFAULTS fiberDefaults { elasticJoints { E -5; } }",
        "Entry 'E' in elasticJoints of fibre set bad = -5: must be >= 0",
    ),
    "unknown force term lists the new ones": (
        "forces (viscousDrag bending);",
        "Valid force terms: 8(viscousDrag correlationDrag dynamicDrag strainTorque gravity"
        " externalForce elasticJoints externalTorque)",
    ),
}


@pytest.mark.parametrize("what", sorted(BAD_INPUTS))
def test_bad_elastic_input_is_a_clear_error(
    what: str, box: Path, foam_env: dict[str, str]
) -> None:
    text, message = BAD_INPUTS[what]
    body, _, extra = text.partition("DEFAULTS")
    if "forces" not in body:
        body = "forces (viscousDrag); " + body
    _properties(box, _set("bad", "shape straight; direction (1 0 0);\n        " + body),
                extra=extra)
    expect_clean_failure(box, foam_env, message)


SHAPE_FILE_ERRORS = {
    "mixed columns": (
        ["0 0 0 1 0 0 0 1 0", "0.001 0 0 1 0 0"], "line 2: 6 numbers; every line has 6"
    ),
    "7 columns": (["0 0 0 1 0 0 0"], "line 1: 7 numbers"),
    "y parallel to z": (
        ["0 0 0 1 0 0 0 1 0", "0.001 0 0 1 0 0 2 0 0"],
        "fibre 0, segment 1: frame axis y = (2 0 0) is zero or parallel to the axis z",
    ),
}


@pytest.mark.parametrize("what", sorted(SHAPE_FILE_ERRORS))
def test_bad_shape_file_is_a_clear_error(
    what: str, box: Path, foam_env: dict[str, str]
) -> None:
    rows, message = SHAPE_FILE_ERRORS[what]
    (box / "constant" / "fibres.dat").write_text("\n".join(rows) + "\n")
    body = (
        'segments 2; shape file; file "<constant>/fibres.dat";\n'
        "        forces (viscousDrag elasticJoints); elasticJoints { E 1e9; }"
    )
    sets = f"""
    bad
    {{{without_entries(ELASTIC_BASE, body)}        {body}
    }}
"""
    _properties(box, sets)
    expect_clean_failure(box, foam_env, message)


# --------------------------------------------------------------------------- #
# restart, frames
# --------------------------------------------------------------------------- #
def _restart_sets() -> str:
    flexible = _set(
        "flexible",
        "shape zigzag; direction (1 0 0); angle 60;\n"
        "        forces (viscousDrag strainTorque elasticJoints externalTorque);\n"
        "        elasticJoints { E 1e5; dampingTime 1e-4; equilibrium initial; }\n"
        "        externalTorque (1e-13 0 2e-13);",
        INTERIOR,
    )
    pinned = _set(
        "pinned",
        "shape straight; direction (0 1 1);\n"
        "        forces (viscousDrag dynamicDrag strainTorque gravity elasticJoints);\n"
        "        elasticJoints { E 1e9; G 4e8; }\n"
        "        startEnd pinned;",
        INTERIOR.replace("7;", "8;"),
    )
    rigid = _set(
        "rigid",
        "shape zigzag; direction (0 1 0); angle 60; forces (viscousDrag strainTorque);",
        INTERIOR.replace("7;", "9;"),
    )
    return flexible + pinned + rigid


def test_restart_with_elastic_joints_is_exact(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    case = copy_tutorial("imposedShear", tmp_path)
    set_control(case, endTime="0.02", deltaT="1e-3", writeInterval="0.01")
    _properties(
        case, _restart_sets(), flow=f"type linear; G {G_PLANAR};", extra="g (0 -9.81 0);"
    )
    p = case / "constant" / "fiberCloudProperties"
    p.write_text(p.read_text().replace("timeStep { type flow; }",
                                       "timeStep { type fixed; deltaT 1e-4; }"))
    run(["blockMesh"], case, foam_env)
    restarted = tmp_path / "restarted"
    shutil.copytree(case, restarted)
    run(["fiberIcoFoam"], case, foam_env)
    times = written_times(case)
    assert times == ["0.01", "0.02"], times
    log = (case / "log.fiberIcoFoam").read_text()
    assert "max frame error" in log

    shutil.copytree(case / "0.01", restarted / "0.01")
    set_control(restarted, startFrom="latestTime")
    run(["fiberIcoFoam"], restarted, foam_env)
    assert "Restart: read 9 fibres" in (restarted / "log.fiberIcoFoam").read_text()

    fields = ["centre", "axis", "U", "omega", "jointForce", "y", "jointMoment", "theta0",
              "anchorForce"]
    for field in fields:
        a = _lagrangian(case, "0.02", field)
        b = _lagrangian(restarted, "0.02", field)
        assert np.array_equal(a, b), (
            f"{field}: restart differs by {np.abs(a - b).max():.3g}"
        )

    start, end = initial_state(case, foam_env), read_state(case, "0.02")
    flex0, flex = start["flexible"], end["flexible"]
    # theta0 of the initial zigzag (60 degrees a joint), kept across the restart
    assert flex0.theta0 is not None and flex.theta0 is not None
    np.testing.assert_allclose(np.linalg.norm(flex0.theta0[:, 1:], axis=-1), np.pi / 3,
                               rtol=1e-14)
    assert np.array_equal(flex.theta0, flex0.theta0)
    # it moved and bent: not a comparison of initial states
    assert np.abs(flex.centre - flex0.centre).max() > 1e-4
    assert np.abs(flex.joint_moment[:, 1:]).max() > 0
    assert np.all(flex.joint_moment[:, 0] == 0)
    # the set without joints (setId 2) has zeros in the elastic fields
    rigid = _lagrangian(case, "0.02", "setId") == 2
    for field in ("y", "jointMoment", "theta0"):
        assert np.all(_lagrangian(case, "0.02", field)[rigid] == 0), field

    # frames orthonormal after the run (docs/model.md 9.1)
    for name in ("flexible", "pinned"):
        s = end[name]
        yz = np.abs(np.einsum("fia,fia->fi", s.frame_y, s.axis)).max()
        norm = np.abs(np.linalg.norm(s.frame_y, axis=-1) - 1).max()
        assert yz < 1e-12 and norm < 1e-12, (name, yz, norm)

    # anchorForce only on segment 0 of the pinned set; the start points fixed
    anchor = _lagrangian(case, "0.02", "anchorForce")
    set_id = _lagrangian(case, "0.02", "setId")
    seg = _lagrangian(case, "0.02", "segmentId")
    assert np.all(anchor[(set_id != 1) | (seg != 0)] == 0)
    assert np.abs(anchor[(set_id == 1) & (seg == 0)]).max() > 0
    pin0, pin = start["pinned"], end["pinned"]
    p_start = pin.centre[:, 0] - 0.5 * L * pin.axis[:, 0]
    p_start0 = pin0.centre[:, 0] - 0.5 * L * pin0.axis[:, 0]
    assert np.abs(p_start - p_start0).max() < 1e-15
    assert np.abs(pin.axis - pin0.axis).max() > 1e-3


def test_restart_without_theta0_is_an_error(box: Path, foam_env: dict[str, str]) -> None:
    # a state written with equilibrium straight (no theta0), restarted with
    # equilibrium initial (a changed entry the restart warns about and uses)
    flexible = (
        "shape zigzag; direction (1 0 0); angle 60;\n"
        "        forces (viscousDrag elasticJoints);\n"
        "        elasticJoints { E 1e5; equilibrium EQ; }"
    )
    _properties(box, _set("flexible", flexible.replace("EQ", "straight")))
    run(["fiberIcoFoam"], box, foam_env)
    shutil.rmtree(box / "0.002")
    _properties(box, _set("flexible", flexible.replace("EQ", "initial")))
    set_control(box, startFrom="latestTime")
    proc = run(["fiberIcoFoam"], box, foam_env, check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "fiberSets.flexible.elasticJoints.equilibrium: was straight, now initial" in out
    assert "fibre set flexible: 'equilibrium initial' needs the equilibrium rotations" in out
    assert not (box / "0.002").exists()


def test_restart_without_frames_uses_parallel_transport(
    box: Path, foam_env: dict[str, str]
) -> None:
    # a state written without elastic joints (no y), restarted with them
    shape = "shape zigzag; direction (1 0 0); angle 60; normal (0 1 1);\n"
    _properties(box, _set("flexible", shape + "        forces (viscousDrag);"))
    run(["fiberIcoFoam"], box, foam_env)
    shutil.rmtree(box / "0.002")
    _properties(box, _set(
        "flexible",
        shape + "        forces (viscousDrag elasticJoints); elasticJoints { E 1e8; }",
    ))
    set_control(box, startFrom="latestTime")
    run(["fiberIcoFoam"], box, foam_env)
    log = (box / "log.fiberIcoFoam").read_text()
    assert "fibre set flexible has no frames y in the state: parallel-transported" in log
    s = read_state(box, "0.002")["flexible"]
    assert np.abs(np.einsum("fia,fia->fi", s.frame_y, s.axis)).max() < 1e-12


def test_initial_frames_from_shape_files(box: Path, foam_env: dict[str, str]) -> None:
    # a bent, twisted chain of 4 segments; y given off-perpendicular
    z = np.array([[1.0, 0, 0], [0.8, 0.6, 0], [0.6, 0.6, 0.52915026221291817], [0, 1, 0]])
    z /= np.linalg.norm(z, axis=1)[:, None]
    r = np.zeros((4, 3))
    r[0] = (0.05, 0.05, 0.05)
    for i in range(3):
        r[i + 1] = r[i] + 0.5 * L * (z[i] + z[i + 1])
    y_given = np.array([[0.3, 1, 0.1], [-0.5, 1, 0.2], [0, 0, 1], [1, 0.4, 0.3]])
    rows9 = [" ".join(f"{x:.17g}" for x in (*r[i], *z[i], *y_given[i])) for i in range(4)]
    rows6 = [" ".join(f"{x:.17g}" for x in (*r[i], *z[i])) for i in range(4)]
    (box / "constant" / "nine.dat").write_text("// r z y\n" + "\n".join(rows9) + "\n")
    (box / "constant" / "six.dat").write_text("\n".join(rows6) + "\n\n")
    sets = ""
    for name, f in (("nine", "nine.dat"), ("six", "six.dat")):
        body = (
            f'segments 4; shape file; file "<constant>/{f}";\n'
            "        forces (viscousDrag elasticJoints); elasticJoints { E 1e9; }"
        )
        sets += f"\n    {name}\n    {{{without_entries(ELASTIC_BASE, body)}        {body}\n    }}\n"
    _properties(box, sets)
    run(["fiberIcoFoam"], box, foam_env)
    s = initial_state(box, foam_env)
    zr = s["nine"].axis[0]
    expected = y_given - np.einsum("ia,ia->i", y_given, zr)[:, None] * zr
    expected /= np.linalg.norm(expected, axis=1)[:, None]
    np.testing.assert_allclose(s["nine"].frame_y[0], expected, atol=1e-15)
    np.testing.assert_allclose(
        s["six"].frame_y, ref.parallel_transport_frames(s["six"].axis), atol=1e-15
    )
    end = read_state(box, "0.002")["nine"]
    assert np.abs(np.einsum("fia,fia->fi", end.frame_y, end.axis)).max() < 1e-12


# --------------------------------------------------------------------------- #
# physical checks (no flow solve, dt = 1 s: Newton steps of the static problem)
# --------------------------------------------------------------------------- #
def _static_case(box: Path, steps: int) -> None:
    set_control(box, endTime=str(steps), deltaT="1", writeInterval=str(steps))


def test_clamped_cantilever_under_gravity(box: Path, foam_env: dict[str, str]) -> None:
    """Segment 0 clamped along x, gravity -y, E = 10 GPa, N = 6.

    Segment i has its centre at x_i = i l, joint j (between j-1 and j) at
    (j - 1/2) l, the tip at (N - 1/2) l. Segment i weighs W = (rho - rho_f) (pi
    d^2/4) l g, and joint j carries the moment of the segments beyond it,
    M_j = W l sum_{i=j}^{N-1} (i - j + 1/2), which bends it by phi_j = M_j/k_b,
    k_b = E I_a/l (9.3). For small angles the tip drops by
    delta = sum_j phi_j (N - j) l.
    """
    n, E, g, rho_f = 6, 1e10, 9.81, 1e-9
    _static_case(box, 12)
    _properties(
        box,
        fiber_set(
            "cantilever",
            "shape straight; direction (1 0 0);\n"
            "        forces (gravity elasticJoints); elasticJoints { E 1e10; }\n"
            "        startEnd clamped;",
            CENTRE,
            base=ELASTIC_BASE.replace("segments        5;", f"segments        {n};"),
        ),
        extra="g (0 -9.81 0);",
        rho_fluid="1e-9",
    )
    run(["fiberIcoFoam"], box, foam_env)
    s0, s = initial_state(box, foam_env)["cantilever"], read_state(box, "12")["cantilever"]

    weight = (RHO - rho_f) * np.pi * D**2 / 4 * L * g
    kb = E * (np.pi * D**4 / 64) / L
    moments = np.array([weight * L * sum(i - j + 0.5 for i in range(j, n))
                        for j in range(1, n)])
    delta = sum(moments[j - 1] / kb * (n - j) * L for j in range(1, n))

    tip0 = s0.centre[0, -1] + 0.5 * L * s0.axis[0, -1]
    tip = s.centre[0, -1] + 0.5 * L * s.axis[0, -1]
    err = abs(-(tip[1] - tip0[1]) - delta) / delta
    assert delta / (n * L) > 1e-5  # a real deflection, yet small
    assert err < 1e-6, f"tip deflection {-(tip[1] - tip0[1]):.10g} vs {delta:.10g}: {err:.3g}"
    # the joint moments carry the weight beyond them: Y_j = -M_j e_z (+Y_j on j-1)
    np.testing.assert_allclose(s.joint_moment[0, 1:, 2], -moments, rtol=1e-6)
    # the clamped segment did not move at all
    assert np.array_equal(s.centre[0, 0], s0.centre[0, 0])
    assert np.array_equal(s.frame_y[0, 0], s0.frame_y[0, 0])


def test_equilibrium_curvature_is_reached(box: Path, foam_env: dict[str, str]) -> None:
    """Clamped, unloaded: the joints relax to theta0_j = l_joint (kappa_x, kappa_y, tau);
    E and the equilibrium inherited from fiberDefaults, curvature set per set."""
    _static_case(box, 30)
    kappa = np.array([60.0, -30.0, 40.0])
    extra = """
fiberDefaults
{
    forces          (elasticJoints);
    elasticJoints   { E 1e10; equilibrium curvature; curvature (0 0 0); }
    startEnd        clamped;
}
"""
    _properties(box, _set(
        "curl",
        "shape straight; direction (0 0 1);\n"
        f"        elasticJoints {{ curvature ({kappa[0]} {kappa[1]} {kappa[2]}); }}",
    ), extra=extra)
    run(["fiberIcoFoam"], box, foam_env)
    s = read_state(box, "30")["curl"]
    R = np.stack((np.cross(s.frame_y, s.axis), s.frame_y, s.axis), axis=-1)[0]
    theta = ref.rotation_log(np.einsum("jba,jbc->jac", R[:-1], R[1:]))
    assert np.abs(theta - L * kappa).max() < 1e-10, np.abs(theta - L * kappa).max()


def test_pinned_fibre_hangs_vertically(box: Path, foam_env: dict[str, str]) -> None:
    """Pinned at its start, released horizontal in water (eta = 1e-3 Pa s, viscous
    drag overdamps it): after 8 s it hangs along g, the start point unmoved, and
    the reaction at the pin is the weight less buoyancy, sum (m - rho_f V) g."""
    rho_f = 1000.0
    set_control(box, endTime="40", deltaT="0.1", writeInterval="40")
    tp = box / "constant" / "transportProperties"
    tp.write_text(tp.read_text().replace("1.5e-05", "1e-06"))
    _properties(
        box,
        _set(
            "pendulum",
            "shape straight; direction (1 0 0);\n"
            "        forces (viscousDrag gravity elasticJoints);\n"
            "        elasticJoints { E 1e10; }\n"
            "        startEnd pinned;",
        ),
        extra="g (0 -9.81 0);",
        rho_fluid=str(rho_f),
    )
    run(["fiberIcoFoam"], box, foam_env)
    s0, s = initial_state(box, foam_env)["pendulum"], read_state(box, "40")["pendulum"]
    np.testing.assert_allclose(s.axis[0], np.tile([0.0, -1.0, 0.0], (5, 1)), atol=1e-6)
    p0 = s0.centre[0, 0] - 0.5 * L * s0.axis[0, 0]
    p = s.centre[0, 0] - 0.5 * L * s.axis[0, 0]
    assert np.abs(p - p0).max() < 1e-15
    anchor = _lagrangian(box, "40", "anchorForce")[0]
    weight = 5 * (RHO - rho_f) * np.pi * D**2 / 4 * L * 9.81
    np.testing.assert_allclose(anchor, [0.0, -weight, 0.0], rtol=1e-6, atol=1e-6 * weight)


def test_pinned_fibre_rebounding_from_a_wall_keeps_its_pin(
    box: Path, foam_env: dict[str, str]
) -> None:
    """Reference: the pin condition of docs/model.md 9.5 (the start point never
    moves, and its velocity ``v_0 - (l_0/2) w_0 x z_0`` is zero). A fibre pinned 3 mm
    above the wall y = 0 swings down under gravity in air; its free end (5 mm away)
    reaches the wall every step from about 0.04 s on, where ``wallInteraction
    rebound`` stops it instead of reflecting its centre-of-mass velocity (a uniform
    change that would give the pinned point a velocity)."""
    set_control(box, endTime="0.1", deltaT="1e-3", writeInterval="0.1")
    _properties(
        box,
        _set(
            "pinned",
            "shape straight; direction (1 0 0);\n"
            "        forces (viscousDrag gravity elasticJoints);\n"
            "        elasticJoints { E 1e10; }\n"
            "        startEnd pinned;",
            placement="type points; points ((0.05 0.003 0.05));",
        ),
        extra="g (0 -9.81 0);\nwallInteraction rebound;",
    )
    run(["fiberIcoFoam"], box, foam_env)
    s0, s = initial_state(box, foam_env)["pinned"], read_state(box, "0.1")["pinned"]
    p0 = s0.centre[0, 0] - 0.5 * L * s0.axis[0, 0]
    p = s.centre[0, 0] - 0.5 * L * s.axis[0, 0]
    assert np.abs(p - p0).max() < 1e-15
    v_pin = s.velocity[0, 0] - 0.5 * L * np.cross(s.omega[0, 0], s.axis[0, 0])
    assert np.abs(v_pin).max() < 1e-12
    # it did reach the wall: the last centre is held just above it, tilted down
    assert 0.0 < s.centre[0, -1, 1] < 0.003
    assert s.axis[0, -1, 1] < -0.3
