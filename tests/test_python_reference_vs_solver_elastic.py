"""fiberIcoFoam against the numpy reference on flexible fibres (elastic joints).

Reference: the numpy model of docs/model.md section 9 (``foamfiber.reference``,
the implementation the C++ core is ported from and compared with step by step
in ``tests/test_core.py``), run from the same case files by
:func:`foamfiber.run_reference`. The case: an imposed linear flow that is not
planar (shear plus a rotation and a strain out of the xy plane, so the frames
turn and the joints twist) in air, 300 fibre steps of 1 ms, written every 50,
thin-rod inertia (and, in a second variant, cylinder inertia), with four fibre
sets in one cloud:

- a curled fibre from a 9-column shape file (twisted frames), ``equilibrium
  initial``, ``G``, Kelvin-Voigt damping, ``startEnd clamped``, one external
  torque for every segment;
- a curled fibre from a 6-column shape file (frames by parallel transport),
  ``equilibrium curvature``, damping, ``startEnd pinned``, an external torque
  per segment;
- two zig-zag fibres (bent 30 degrees at every joint) with a straight
  equilibrium, dynamic drag on, free ends: they spring straight;
- a rigid set without elastic joints (fields zero there, no frames).

Centres agree to 1e-9 relative and axes to 1e-9 (the two implementations agree
to round-off per step; measured 8e-14 with thin-rod and 2.4e-11 with
cylinder inertia), frames to 1e-9 (measured 1.3e-12) with thin-rod inertia and
to 1e-7 with cylinder inertia (measured 9e-9: the pinned fibre spins about its
axis, where the cylinder's inertia is 2/(1 + l^2/(3 R^2)) = 4e-3 of the
transverse one, and that fast spin amplifies round-off in the frames), joint
moments to 1e-7 relative to their largest value (measured 1e-9), theta0 to
1e-12 rad. A restart of fiberIcoFoam from the middle write time must end where
the uninterrupted run ends, to the last bit (frames and theta0 read back).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import foamfiber as ff
from foamfiber import reference as ref

pytestmark = pytest.mark.solver

N = 6
SEG = 1e-3
G = "(0 10 0  -2 0 3  0 -4 1)"  # [1/s]: shear, rotation and strain out of the plane

CLOUD = """
FoamFile {{ version 2.0; format ascii; class dictionary; object fiberCloudProperties; }}
rhoFluid 1.2;
flow {{ type linear; U0 (0 0 0); G {flow}; }}
timeStep {{ type flow; }}
wallInteraction rebound;
output {{ vtk false; log false; }}
fiberDefaults
{{
    segments {n}; d 50e-6; l {seg}; rho 1380;
    forces (viscousDrag strainTorque elasticJoints);
    rotationalInertia {inertia};
    initialVelocity fluid;
}}
fiberSets
{{
    initialClamped
    {{
        shape file; file "<constant>/curl9.dat";
        forces (viscousDrag dynamicDrag strainTorque elasticJoints externalTorque);
        externalTorque (0 2e-12 1e-12);
        elasticJoints {{ E 2e9; G 8e8; dampingTime 1e-4; equilibrium initial; }}
        startEnd clamped;
    }}
    curvaturePinned
    {{
        shape file; file "<constant>/curl6.dat";
        forces (viscousDrag strainTorque elasticJoints externalTorque);
        externalTorque ((0 0 1e-12) (0 0 0) (1e-12 0 0) (0 0 0) (0 0 0) (0 -1e-12 0));
        elasticJoints {{ E 1e9; dampingTime 2e-4; equilibrium curvature; curvature (20 5 3); }}
        startEnd pinned;
    }}
    zigzagStraight
    {{
        shape zigzag; direction (1 0 0); normal (0 0 1); angle 150;
        forces (viscousDrag dynamicDrag strainTorque elasticJoints);
        elasticJoints {{ E 5e8; }}
        placement {{ type box; count 2; min (0.04 0.04 0.045); max (0.06 0.06 0.055); seed 4; }}
    }}
    rigid
    {{
        shape straight; direction (0 1 0); forces (viscousDrag strainTorque);
        placement {{ type points; points ((0.05 0.03 0.05)); }}
    }}
}}
"""


def _curl(centre: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A fibre curling in and out of the xy plane, and twisted frames."""
    k = np.arange(N)
    a, b = 0.3 + 0.08 * k, 0.05 * k
    z = np.stack([np.cos(a) * np.cos(b), np.sin(a) * np.cos(b), np.sin(b)], axis=-1)
    ends = np.cumsum(SEG * z, axis=0)
    ends -= ends.mean(axis=0)
    r = ends - 0.5 * SEG * z + centre
    y = ref.parallel_transport_frames(z[None])[0]
    x = np.cross(y, z)
    t = 0.04 * k[:, None]
    return r, z, np.cos(t) * y - np.sin(t) * x


def _flexible_case(path: Path, inertia: str = "thinRod") -> Path:
    case = ff.new_case("imposedShear", path)
    r, z, y = _curl(np.array([0.05, 0.05, 0.05]))
    ff.write_shape_file(case / "constant" / "curl9.dat", r, z, y)
    r6, z6, _ = _curl(np.array([0.05, 0.07, 0.05]))
    ff.write_shape_file(case / "constant" / "curl6.dat", r6, z6)
    (case / "constant" / "fiberCloudProperties").write_text(
        CLOUD.format(flow=G, n=N, seg=SEG, inertia=inertia)
    )
    ff.set_parameters(
        case,
        {
            "controlDict.endTime": 0.3,
            "controlDict.deltaT": 1e-3,
            "controlDict.writeControl": "timeStep",
            "controlDict.writeInterval": 50,
            "controlDict.writePrecision": 17,
        },
    )
    return case


def _compare(
    solver: ff.Results, reference: ff.Results, label: str, frame_tol: float = 1e-9
) -> None:
    assert reference.time_names == solver.time_names, label
    for s in solver:
        r = reference[s.name]
        np.testing.assert_array_equal(r.present, s.present, err_msg=f"{label}, {s.name}")
        scale = np.abs(s.centre).max()
        err = np.abs(r.centre - s.centre).max() / scale
        assert err < 1e-9, f"{label}, {s.name}: positions differ by {err:.3g} (relative)"
        err_z = np.abs(r.axis - s.axis).max()
        assert err_z < 1e-9, f"{label}, {s.name}: axes differ by {err_z:.3g}"
        if s.name == "rigid":
            assert s.frame_y is None and r.frame_y is None, label
            continue
        assert s.frame_y is not None and r.frame_y is not None, f"{label}, {s.name}: no y"
        err_y = np.abs(r.frame_y - s.frame_y).max()
        assert err_y < frame_tol, f"{label}, {s.name}: frames differ by {err_y:.3g}"
        assert s.joint_moment is not None and r.joint_moment is not None
        # after the first step (the solver's initial moments are not compared)
        ym = np.abs(s.joint_moment[1:]).max()
        err_m = np.abs(r.joint_moment[1:] - s.joint_moment[1:]).max() / ym
        assert ym > 0 and err_m < 1e-7, f"{label}, {s.name}: joint moments differ by {err_m:.3g}"
    s, r = solver["initialClamped"], reference["initialClamped"]
    assert s.theta0 is not None and r.theta0 is not None, label
    assert np.abs(s.theta0 - r.theta0).max() < 1e-12, label
    assert np.abs(s.theta0).max() > 0.05, label  # the curl and the twist of the file


@pytest.fixture(params=["thinRod", "cylinder"])
def flexible_run(
    request: pytest.FixtureRequest, tmp_path: Path, foam_env: dict[str, str]
) -> tuple[Path, ff.Results]:
    case = _flexible_case(tmp_path / "flexible", request.param)
    ff.run_case(case, env=foam_env, progress=False)
    return case, ff.read_results(case)


FRAME_TOL = {"thinRod": 1e-9, "cylinder": 1e-7}


def _inertia(case: Path) -> str:
    return str(ff.get_parameter(case, "fiberDefaults.rotationalInertia"))


def test_reference_equals_solver_elastic(flexible_run: tuple[Path, ff.Results]) -> None:
    case, solver = flexible_run
    reference = ff.run_reference(case)
    assert solver.time_names == ("0.05", "0.1", "0.15", "0.2", "0.25", "0.3")
    inertia = _inertia(case)
    _compare(solver, reference, inertia, FRAME_TOL[inertia])
    # the fibres moved and bent from the start state: a comparison of trajectories,
    # not of rest states (the start is the solver's, checkFiberCloud -writeInitialState)
    _, start = ff.initial_state(case)
    zig = solver["zigzagStraight"]
    straight_end = zig.end_to_end()[-1] / zig.contour_length
    assert np.all(straight_end > start["zigzagStraight"].end_to_end() / zig.contour_length + 0.01)
    curl, c0 = solver["initialClamped"], start["initialClamped"].centre
    np.testing.assert_array_equal(
        curl.centre[:, :, 0], np.broadcast_to(c0[:, 0], (6, *c0[:, 0].shape))
    )
    assert np.abs(curl.centre[-1] - c0).max() > 1e-6  # bent by the flow
    pin = solver["curvaturePinned"]
    p0 = pin.centre[:, :, 0] - 0.5 * SEG * pin.axis[:, :, 0]
    assert np.abs(p0 - p0[0]).max() < 1e-15
    assert pin.anchor_force is not None and np.abs(pin.anchor_force[-1, :, 0]).max() > 0


def test_solver_restart_keeps_frames_and_equilibrium(
    flexible_run: tuple[Path, ff.Results], tmp_path: Path, foam_env: dict[str, str]
) -> None:
    case, solver = flexible_run
    restart = tmp_path / "restart"
    shutil.copytree(case, restart)
    for t in ("0.2", "0.25", "0.3"):
        shutil.rmtree(restart / t)
    for log in restart.glob("log.*"):
        log.unlink()
    ff.set_parameters(restart, {"controlDict.startFrom": "latestTime"})
    ff.run_case(restart, env=foam_env, progress=False)
    again = ff.read_results(restart)
    inertia = _inertia(case)
    reference = ff.run_reference(case)
    _compare(again, reference, f"restart, {inertia}", FRAME_TOL[inertia])
    for s in again:
        full = solver[s.name]
        np.testing.assert_array_equal(s.centre, full.centre, err_msg=s.name)
        if full.frame_y is not None:
            np.testing.assert_array_equal(s.frame_y, full.frame_y, err_msg=s.name)


def test_reference_equals_solver_at_a_wall(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """A pinned and a clamped fibre swinging down onto the wall y = 0 under gravity
    (``wallInteraction rebound``: a fibre with a fixed start is stopped where it was)
    and a free elastic fibre rebounding from it: the same to 1e-9 relative."""
    case = ff.new_case("imposedShear", tmp_path / "wall")
    (case / "constant" / "fiberCloudProperties").write_text(
        """
FoamFile { version 2.0; format ascii; class dictionary; object fiberCloudProperties; }
rhoFluid 1.2;
g (0 -9.81 0);
flow { type linear; U0 (0 0 0); G (0 0 0  0 0 0  0 0 0); }
wallInteraction rebound;
output { vtk false; log false; }
fiberDefaults
{
    segments 5; d 50e-6; l 1e-3; rho 1380;
    forces (viscousDrag gravity elasticJoints);
    elasticJoints { E 1e10; }
    shape straight; direction (1 0 0);
}
fiberSets
{
    pinned { startEnd pinned; placement { type points; points ((0.05 0.003 0.05)); } }
    clamped
    {
        startEnd clamped; elasticJoints { E 2e6; }
        placement { type points; points ((0.05 0.002 0.04)); }
    }
    falling
    {
        direction (1 0 1); elasticJoints { E 1e8; } initialVelocity zero;
        placement { type points; points ((0.05 0.001 0.03)); }
    }
}
"""
    )
    ff.set_parameters(
        case,
        {
            "controlDict.endTime": 0.1,
            "controlDict.deltaT": 1e-3,
            "controlDict.writeControl": "timeStep",
            "controlDict.writeInterval": 20,
            "controlDict.writePrecision": 17,
        },
    )
    ff.run_case(case, env=foam_env, progress=False)
    solver = ff.read_results(case)
    reference = ff.run_reference(case)
    assert reference.time_names == solver.time_names
    for s in solver:
        r = reference[s.name]
        err = np.abs(r.centre - s.centre).max() / np.abs(s.centre).max()
        assert err < 1e-9, f"{s.name}: positions differ by {err:.3g} (relative)"
        assert np.abs(r.axis - s.axis).max() < 1e-9, s.name
        assert np.abs(r.velocity - s.velocity).max() < 1e-9, s.name
        # every fibre reached the wall (a segment centre held just above it)
        assert s.centre[-1, 0, :, 1].min() < 1e-3, s.name
