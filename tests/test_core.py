"""The C++/Eigen fibre core (src/fiberCloud/fiberMath), through its drivers.

References, by test:
- fiberMathTest: the core's own unit tests (analytic values, dense LU, a literal
  transcription of docs/model.md); it must report 0 failed checks;
- agreement: the independent numpy implementation foamfiber.reference on the
  same scene file, 1000 steps, positions and orientations within 1e-9 relative;
  the same for several fibres stepped together (``--block``: FiberStepper::
  stepBlock on its AVX2 and SSE2 paths), which must also equal the fibre-by-fibre
  step bit for bit;
- pendulum (thesis chapter 4): the exact finite-amplitude period of a rod pivoted
  at its end, T = 4 sqrt(2l/(3g)) K(sin(theta0/2)), within 0.2 %, and the initial
  total energy within 0.5 % over 50 periods, at dt = 1e-4 s;
- hard cases: the invariants of the brief (no NaN, ||z|-1| < 1e-12, joint gaps
  < 1e-6 l), in the C++ core as in the reference;
- elastic joints, fixed start ends, external torques (docs/model.md section 9):
  the numpy reference on version-2 scene files, within 1e-9 relative.
"""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

from foamfiber.reference import (
    Elasticity,
    FiberSet,
    Fluid,
    LinearFlow,
    Options,
    Scene,
    make_fibers,
    read_state,
    read_trajectory,
    run,
    straight_fibers,
    with_frames,
    write_scene,
)

pytestmark = pytest.mark.solver

AIR = Fluid(rho_f=1.2, nu=1.5e-5)
D, L, RHO = 50e-6, 1e-3, 1380.0


def _driver(
    scene: Scene, tmp_path: Path, env: dict[str, str], name: str = "scene",
    options: tuple[str, ...] = (),
):
    src = tmp_path / f"{name}.txt"
    out = tmp_path / f"{name}.state"
    write_scene(src, scene)
    proc = subprocess.run(
        ["fiberCoreDriver", *options, str(src), str(out)], env=env, capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    return read_state(out)


def _bent(n: int = 7, offset: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    s = np.linspace(0, 1, n)
    dirs = np.stack((np.cos(1.2 * s + offset), np.sin(1.2 * s), 0.4 * np.sin(3 * s)), axis=-1)
    z = dirs / np.linalg.norm(dirs, axis=-1, keepdims=True)
    ends = np.array([-0.5 * n * L, 1e-3 + offset * 1e-3, 0.0]) + np.cumsum(L * z, axis=0)
    return ends - 0.5 * L * z, z


@pytest.mark.parametrize("simd", ["default", "sse2"])
def test_fiberMathTest_passes(simd: str, foam_env: dict[str, str]) -> None:
    """Every check; with ``sse2`` FiberStepper::stepBlock takes its SSE2 path
    where the CPU would take AVX2 (both must equal step bit for bit)."""
    env = dict(foam_env, FOAMFIBER_NO_AVX2="1") if simd == "sse2" else foam_env
    proc = subprocess.run(["fiberMathTest"], env=env, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr
    assert " 0 failed" in proc.stdout


@pytest.mark.parametrize(
    "inertia,scheme,gravity",
    [("cylinder", "projected", True), ("thinRod", "projected", False), ("none", "thesis", False)],
)
def test_cpp_agrees_with_numpy_reference(
    inertia: str, scheme: str, gravity: bool, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """Three bent fibres of 7 segments in u = (100 y, 20 x, 0) + (0.1, 0, 0), 1000 steps."""
    pairs = [_bent(offset=o) for o in (0.0, 0.3, 0.7)]
    r = np.stack([p[0] for p in pairs])
    z = np.stack([p[1] for p in pairs])
    fibers = make_fibers(r, z, d=D, l=L, rho=RHO)
    G = np.array([[0.0, 100.0, 0.0], [20.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    flow = LinearFlow(np.array([0.1, 0.0, 0.0]), G)
    opts = Options(
        dynamic_drag=True,
        rotational_inertia=inertia,  # type: ignore[arg-type]
        scheme=scheme,  # type: ignore[arg-type]
        gravity=np.array([0.0, -9.81, 0.0]) if gravity else None,
    )
    dt, n = 1e-4, 1000
    scene = Scene(fibers=fibers, flow=flow, dt=dt, n_steps=n, options=opts, fluid=AIR)
    cpp = _driver(scene, tmp_path, foam_env)
    ref, _ = run(fibers, flow, dt, n, opts, AIR)
    for name, a, b in (("r", cpp.r, ref.r), ("z", cpp.z, ref.z)):
        err = float(np.abs(a - b).max() / np.abs(b).max())
        assert err < 1e-9, f"{name}: C++ and numpy differ by {err:.3g} (relative)"
    # Not two unmoved states
    assert float(np.abs(ref.r - r).max()) > 1e-4


@pytest.mark.parametrize("simd", ["default", "sse2"])
def test_block_step_agrees_with_numpy_reference(
    simd: str, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """Seven bent fibres (a group of 4, a pair, one alone) stepped together by
    stepBlock, 1000 steps, the default terms and gravity: numpy within 1e-9, step
    bit for bit."""
    pairs = [_bent(offset=o) for o in (0.0, 0.1, 0.25, 0.4, 0.55, 0.7, 0.85)]
    r = np.stack([p[0] for p in pairs])
    z = np.stack([p[1] for p in pairs])
    fibers = make_fibers(r, z, d=D, l=L, rho=RHO)
    G = np.array([[0.0, 100.0, 0.0], [20.0, 0.0, 5.0], [0.0, -3.0, 0.0]])
    flow = LinearFlow(np.array([0.1, 0.0, 0.0]), G)
    opts = Options(dynamic_drag=True, gravity=np.array([0.0, -9.81, 0.0]))
    dt, n = 1e-4, 1000
    scene = Scene(fibers=fibers, flow=flow, dt=dt, n_steps=n, options=opts, fluid=AIR)
    env = dict(foam_env, FOAMFIBER_NO_AVX2="1") if simd == "sse2" else foam_env
    blk = _driver(scene, tmp_path, env, "block", ("--block",))
    one = _driver(scene, tmp_path, env, "step")
    ref, _ = run(fibers, flow, dt, n, opts, AIR)
    for name, a, b in (("r", blk.r, ref.r), ("z", blk.z, ref.z)):
        err = float(np.abs(a - b).max() / np.abs(b).max())
        assert err < 1e-9, f"{name}: stepBlock and numpy differ by {err:.3g} (relative)"
    for name, a, b in (("r", blk.r, one.r), ("z", blk.z, one.z), ("v", blk.v, one.v),
                       ("w", blk.w, one.w)):
        assert np.array_equal(a, b), f"{name}: stepBlock is not step bit for bit"
    assert float(np.abs(ref.r - r).max()) > 1e-4


def test_block_step_refuses_what_it_cannot_step(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """--block with fibres of different segments: an error naming the rule."""
    pairs = [_bent(offset=o) for o in (0.0, 0.3)]
    fibers = make_fibers(np.stack([p[0] for p in pairs]), np.stack([p[1] for p in pairs]),
                         d=np.array([[D] * 7, [2 * D] * 7]), l=L, rho=RHO)
    scene = Scene(fibers=fibers, flow=LinearFlow(np.zeros(3)), dt=1e-4, n_steps=2,
                  options=Options(dynamic_drag=True), fluid=AIR)
    src = tmp_path / "bad.txt"
    write_scene(src, scene)
    proc = subprocess.run(["fiberCoreDriver", "--block", str(src)], env=foam_env,
                          capture_output=True, text=True)
    assert proc.returncode == 1
    assert "--block needs fibres of the same segments" in proc.stderr


def _ellipk(k: float) -> float:
    a, b = 1.0, math.sqrt(1.0 - k * k)
    while abs(a - b) > 1e-16 * a:
        a, b = 0.5 * (a + b), math.sqrt(a * b)
    return math.pi / (2.0 * a)


def test_pendulum_period_and_energy(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """Thesis chapter 4: m = 1 kg, l = 1 m, g = 9.81, theta0 = 0.3 rad, dt = 1e-4 s.

    51 periods (84 s, 840000 steps) in the C++ core, the state every 100 steps.
    """
    m, length, g, theta0 = 1.0, 1.0, 9.81, 0.3
    d = 0.01
    rho = m / (math.pi * d * d / 4 * length)
    axis = np.array([math.sin(theta0), -math.cos(theta0), 0.0])
    fib = straight_fibers(np.zeros(3), axis, 2, d=d, l=length, rho=rho)
    force = np.array([[[0.0, m * g, 0.0], [0.0, -m * g, 0.0]]])
    opts = Options(
        viscous_drag=False,
        dynamic_drag=False,
        strain_torque=False,
        rotational_inertia="thinRod",
        external_force=force,
    )
    dt, every, n = 1e-4, 100, 840000
    scene = Scene(
        fibers=fib,
        flow=LinearFlow(np.zeros(3)),
        dt=dt,
        n_steps=n,
        options=opts,
        fluid=Fluid(rho_f=0.0, nu=1.5e-5),
    )
    src, out = tmp_path / "pendulum.txt", tmp_path / "pendulum.traj"
    write_scene(src, scene)
    proc = subprocess.run(
        ["fiberCoreDriver", "--every", str(every), str(src), str(out)],
        env=foam_env,
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    blocks = read_trajectory(out)
    # (T, 2, 12): r, z, v, w of the one fibre
    traj = np.array([np.concatenate((b.r, b.z, b.v, b.w), axis=-1)[0] for b in blocks])
    assert traj.shape[0] == n // every + 1
    t = np.arange(traj.shape[0]) * every * dt
    r, z, v, w = traj[..., 0:3], traj[..., 3:6], traj[..., 6:9], traj[..., 9:12]

    # Energy (eqs. 4.12-4.15, both rods): E_p = m g l/2 (1 - cos theta) per rod
    theta = np.arctan2(z[:, 1, 0], -z[:, 1, 1])
    e_p = 2 * m * g * length / 2 * (1 - np.cos(theta))
    e_k = 0.5 * m * np.sum(v * v, axis=(1, 2)) + 0.5 * m * length**2 / 12 * np.sum(
        w * w, axis=(1, 2)
    )
    e = e_p + e_k
    drift = float(np.abs(e / e[0] - 1).max())
    exact = 4 * math.sqrt(2 * length / (3 * g)) * _ellipk(math.sin(theta0 / 2))
    assert t[-1] > 50 * exact
    print(f"pendulum: energy within {100 * drift:.3f} % over {t[-1] / exact:.1f} periods")
    assert drift < 5e-3

    # Period from the downward zero crossings of theta (linear interpolation;
    # theta'' = 0 at a crossing, so its error is O(dt_out^3))
    i = np.flatnonzero((theta[:-1] > 0) & (theta[1:] <= 0))
    cross = t[i] - theta[i] * (t[i + 1] - t[i]) / (theta[i + 1] - theta[i])
    period = float(np.mean(np.diff(cross)))
    print(f"pendulum: period {period:.7f} s, exact {exact:.7f} s")
    assert abs(period / exact - 1) < 2e-3

    # The pivot stays at the origin (to the round-off accumulated by the
    # centre-of-mass update over 840000 steps)
    joint = r[:, 1] - 0.5 * length * z[:, 1]
    assert float(np.linalg.norm(joint, axis=-1).max()) < 1e-9


HARD = {
    "shear 100, thesis fibre": dict(flow=LinearFlow.shear(100.0), dt=1e-4, n=500),
    "dt = 10 response times": dict(flow=LinearFlow.shear(100.0), dt=0.46, n=50),
    "uniform flow": dict(flow=LinearFlow(np.array([1.0, 0.5, 0.0])), dt=1e-4, n=1000),
    "settling in still air": dict(flow=LinearFlow(np.zeros(3)), dt=1e-4, n=500, gravity=True),
}


@pytest.mark.parametrize("case", sorted(HARD))
@pytest.mark.parametrize("n_seg,aspect", [(7, 20.0), (50, 20.0), (7, 5.0), (7, 1000.0)])
def test_hard_cases_cpp(
    case: str, n_seg: int, aspect: float, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """The brief's hard cases in the C++ core: no NaN, ||z|-1| < 1e-12, gaps < 1e-6 l."""
    spec = HARD[case]
    r, z = _bent(n_seg)
    fibers = make_fibers(r[None], z[None], d=L / aspect, l=L, rho=RHO)
    opts = Options(
        dynamic_drag=True, gravity=np.array([0.0, 0.0, -9.81]) if spec.get("gravity") else None
    )
    scene = Scene(
        fibers=fibers,
        flow=spec["flow"],
        dt=spec["dt"],
        n_steps=spec["n"],
        options=opts,
        fluid=AIR,
    )
    s = _driver(scene, tmp_path, foam_env)
    for a in (s.r, s.z, s.v, s.w):
        assert np.isfinite(a).all()
    assert s.max_axis_error < 1e-12
    assert s.max_joint_gap < 1e-6
    # Bounded rotation (the gyroscopic term of model.md section 5 is stable)
    assert float(np.abs(s.w).max()) < 1e4


# --------------------------------------------------------------------------- #
# elastic joints, fixed start ends, external torques (docs/model.md section 9)
# --------------------------------------------------------------------------- #
def _bent_twisted_set(n: int = 7) -> FiberSet:
    """Three non-planar bent fibres with frames twisted by 0.1 rad per joint."""
    fibs = []
    for off in (0.0, 0.3, 0.7):
        s = np.arange(n)
        dirs = np.stack((np.cos(0.15 * s + off), np.sin(0.15 * s), 0.3 * np.sin(0.5 * s)), axis=-1)
        z = dirs / np.linalg.norm(dirs, axis=-1, keepdims=True)
        ends = np.cumsum(L * z, axis=0)
        fibs.append((ends - 0.5 * L * z, z))
    fib = with_frames(
        make_fibers(
            np.stack([f[0] for f in fibs]), np.stack([f[1] for f in fibs]), d=D, l=L, rho=RHO
        )
    )
    assert fib.y is not None
    x = np.cross(fib.y, fib.z)
    a = 0.1 * np.arange(n)[None, :, None]
    return fib.replace(y=np.cos(a) * fib.y - np.sin(a) * x)


ELASTIC = {
    "elastic, free": ("cylinder", dict(elastic=Elasticity(young_modulus=1e9))),
    "elastic, damped, intrinsic shape": (
        "cylinder",
        dict(
            elastic=Elasticity(
                young_modulus=1e9, damping_time=1e-4, equilibrium=np.array([0.01, -0.02, 0.03])
            )
        ),
    ),
    "elastic, explicit moments": (
        "thinRod",
        dict(elastic=Elasticity(young_modulus=1e5, moments="explicit", damping_time=1e-6)),
    ),
    "elastic, pinned": ("thinRod", dict(elastic=Elasticity(young_modulus=1e9), start_end="pinned")),
    "elastic, clamped, given G": (
        "none",
        dict(elastic=Elasticity(young_modulus=1e9, shear_modulus=1e8), start_end="clamped"),
    ),
    "free chain, pinned": ("cylinder", dict(start_end="pinned")),
    "elastic, external torque": (
        "none",
        dict(external_torque=np.full((3, 7, 3), 1e-12), elastic=Elasticity(young_modulus=1e9)),
    ),
    "external torque only": ("thinRod", dict(external_torque=np.full((3, 7, 3), 1e-13))),
}


@pytest.mark.parametrize("case", sorted(ELASTIC))
def test_cpp_agrees_with_numpy_reference_elastic(
    case: str, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """Reference: foamfiber.reference (independent numpy implementation of docs/model.md 9).

    Three bent, twisted fibres of 7 segments in u = (100 y, 20 x, 0) + (0.1, 0, 0) with
    dynamic drag and gravity, 300 steps of 1e-4 s, through a version-2 scene file:
    r, z, v, w and the frames y within 1e-9 relative (measured 1e-10 at worst; the
    per-step difference is round-off, 1e-14).
    """
    inertia, extra = ELASTIC[case]
    fib = _bent_twisted_set()
    G = np.array([[0.0, 100.0, 0.0], [20.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    flow = LinearFlow(np.array([0.1, 0.0, 0.0]), G)
    opts = Options(
        rotational_inertia=inertia,  # type: ignore[arg-type]
        dynamic_drag=True,
        gravity=np.array([0.0, -9.81, 0.0]),
        **extra,  # type: ignore[arg-type]
    )
    dt, n = 1e-4, 300
    scene = Scene(fibers=fib, flow=flow, dt=dt, n_steps=n, options=opts, fluid=AIR)
    cpp = _driver(scene, tmp_path, foam_env)
    ref, diags = run(fib, flow, dt, n, opts, AIR)
    assert cpp.y is not None and ref.y is not None
    for name, a, b in (
        ("r", cpp.r, ref.r),
        ("z", cpp.z, ref.z),
        ("v", cpp.v, ref.v),
        ("w", cpp.w, ref.w),
        ("y", cpp.y, ref.y),
    ):
        err = float(np.abs(a - b).max() / np.abs(b).max())
        assert err < 1e-9, f"{name}: C++ and numpy differ by {err:.3g} (relative)"
    assert cpp.max_frame_error < 1e-14
    assert cpp.max_joint_gap < 1e-12
    # Not two unmoved states
    assert float(np.abs(ref.r - fib.r).max()) > 1e-5


def test_bent_fibre_straightens_in_cpp(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """Reference: a dissipative gradient system (docs/model.md 9.11), in the C++ core.

    A bent and twisted fibre of 7 thesis segments (straight equilibrium, E = 10 GPa)
    released at rest in a still viscous liquid (eta = 1 Pa s, overdamped), dt = 1e-4 s,
    300 steps: the elastic energy U = sum 1/2 dtheta^T K dtheta, evaluated from the
    C++ trajectory's frames with the reference's formula, decreases at every step and
    by more than 1e3 overall, and the joints straighten to < 1e-2 rad.
    """
    from foamfiber.reference import elastic_energy, relative_rotations

    fib = _bent_twisted_set()
    fib = fib.replace(r=fib.r[:1], z=fib.z[:1], y=fib.y[:1], v=fib.v[:1], w=fib.w[:1],
                      d=fib.d[:1], l=fib.l[:1], rho=fib.rho[:1])  # fmt: skip
    opts = Options(dynamic_drag=True, elastic=Elasticity(young_modulus=1e10))
    syrup = Fluid(rho_f=1000.0, nu=1e-3)
    scene = Scene(fibers=fib, flow=LinearFlow(np.zeros(3)), dt=1e-4, n_steps=300,
                  options=opts, fluid=syrup)  # fmt: skip
    src, out = tmp_path / "bent.txt", tmp_path / "bent.traj"
    write_scene(src, scene)
    proc = subprocess.run(
        ["fiberCoreDriver", "--every", "1", str(src), str(out)],
        env=foam_env,
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    traj = read_trajectory(out)
    assert len(traj) == 301
    u = []
    for b in traj:
        state = fib.replace(r=b.r, z=b.z, y=b.y)
        u.append(float(elastic_energy(state, opts).sum()))
    du = np.diff(u)
    assert np.all(du < 0), float(np.max(du))
    assert u[-1] < 1e-3 * u[0]
    last = fib.replace(r=traj[-1].r, z=traj[-1].z, y=traj[-1].y)
    assert float(np.max(np.abs(relative_rotations(last)))) < 1e-2


# --- Scene version 3: the force terms by the names of the C++ registry ---


def test_scene_terms_are_the_registry(foam_env: dict[str, str]) -> None:
    """The scene writer's term and coefficient names are the C++ registration list
    (terms/forceTerms.hxx), as ``fiberCoreDriver --terms`` prints it."""
    from foamfiber.reference import _scene

    proc = subprocess.run(
        ["fiberCoreDriver", "--terms"], env=foam_env, capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    lines = dict(line.split(maxsplit=1) for line in proc.stdout.splitlines())
    assert tuple(lines["forces"].split()) == _scene._FORCE_TERMS
    assert tuple(lines["coefficients"].split()) == _scene._TERM_COEFFICIENTS


def _v3_scenes() -> dict[str, Scene]:
    r, z = _bent()
    rng = np.random.default_rng(3)
    fib = make_fibers(r[None], z[None], d=D, l=L, rho=RHO)
    framed = with_frames(fib)
    shear = LinearFlow(np.array([0.1, 0.0, 0.0]), np.array([[0, 50.0, 0], [0, 0, 0], [0, 0, 0]]))
    return {
        "all terms, gravity, external force": Scene(
            fibers=fib, flow=shear, dt=1e-4, n_steps=20, fluid=AIR,
            options=Options(
                c_d=1.3, gravity=np.array([0.0, -9.81, 0.0]),
                external_force=1e-9 * rng.standard_normal((1, 7, 3)),
            ),
        ),
        "dynamic drag only, thesis": Scene(
            fibers=fib, flow=shear, dt=1e-4, n_steps=20, fluid=AIR,
            options=Options(
                viscous_drag=False, dynamic_drag=True, strain_torque=False, scheme="thesis"
            ),
        ),
        "elastic, external torque, clamped": Scene(
            fibers=framed, flow=shear, dt=1e-4, n_steps=20, fluid=AIR,
            options=Options(
                elastic=Elasticity(young_modulus=1e9, damping_time=1e-4),
                external_torque=1e-13 * rng.standard_normal((1, 7, 3)),
                start_end="clamped",
            ),
        ),
    }


@pytest.mark.parametrize("case", list(_v3_scenes()))
def test_scene_version3_by_name(case: str, tmp_path: Path, foam_env: dict[str, str]) -> None:
    """A version 3 scene (terms by name) reads back to the same options and the
    driver writes the same state, byte for byte, as from the positional version."""
    from foamfiber.reference import read_scene

    scene = _v3_scenes()[case]
    old, new = tmp_path / "old.txt", tmp_path / "new.txt"
    write_scene(old, scene)
    write_scene(new, scene, version=3)
    assert new.read_text().splitlines()[0] == "foamfiberScene 3"
    back = read_scene(new)
    for name in ("viscous_drag", "dynamic_drag", "c_d", "strain_torque", "scheme", "start_end"):
        assert getattr(back.options, name) == getattr(scene.options, name), name
    for name in ("gravity", "external_force", "external_torque"):
        a, b = getattr(back.options, name), getattr(scene.options, name)
        assert (a is None and b is None) or np.array_equal(a, b), name
    outs = []
    for src in (old, new):
        out = src.with_suffix(".state")
        proc = subprocess.run(
            ["fiberCoreDriver", str(src), str(out)], env=foam_env, capture_output=True, text=True
        )
        assert proc.returncode == 0, proc.stderr
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]


def test_scene_version3_unknown_term(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """An unknown term name in a version 3 scene: exit 1, the message names it and
    the registered terms."""
    scene = _v3_scenes()["dynamic drag only, thesis"]
    src = tmp_path / "bad.txt"
    write_scene(src, scene, version=3)
    text = src.read_text().replace("forces 1 dynamicDrag", "forces 1 lift")
    assert "forces 1 lift" in text
    src.write_text(text)
    proc = subprocess.run(["fiberCoreDriver", str(src)], env=foam_env, capture_output=True,
                          text=True)
    assert proc.returncode == 1
    assert "unknown force term 'lift'" in proc.stderr
    assert (
        "viscousDrag, correlationDrag, dynamicDrag, strainTorque, gravity, externalForce or "
        "externalTorque"
    ) in (
        proc.stderr
    )
