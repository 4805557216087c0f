"""Finite-Reynolds drag of a segment: the force term ``correlationDrag``
(docs/model.md section 14; src/fiberCloud/fiberMath/cylinderDrag.hpp,
terms/correlationDrag.hxx; numpy reference foamfiber.reference._finite_re).

References, by test:
- the cylinder correlations: the formulas as the papers print them, written
  here independently of the code (Lamb 1911 / Kaplun 1957 for the normal drag at
  small Re: C_n = (8 pi/Re) eps (1 - 0.87 eps^2), eps = 1/(1/2 - gamma - ln(Re/8));
  White, Viscous Fluid Flow 1991: C_n = 1 + 10 Re^(-2/3) for 1 < Re < 2e5; the
  boundary-layer tangential form C_t = 4 Re^(-1/2)), with C = f/(1/2 rho u^2 d);
- the Stokes limit: below the cross-over the term leaves the equivalent
  spheroid's Stokes drag unchanged, so that the C++ core writes the state of
  viscousDrag alone byte for byte, and the normal correlation tends to Lamb's
  leading term as 1 - 0.87 eps^2 (Kaplun's second-order correction);
- continuity at the joins Re = 0.5 and 1 (relative jump < 1e-12);
- terminal velocity: a segment settling broadside (Re_n about 11) and along its
  axis (Re_t about 21) in water reaches the speed v solving
  (m - rho_f V) g = eta l g(v d/nu) v, found here with a bisection on the
  independent formulas, within 1e-6 (C++ core; numpy reference the same); the
  Stokes drag alone gives a speed more than 2 times larger (the test fails
  without the term);
- C++ = numpy reference: a bent fibre of 7 segments towed through a shear flow
  at segment Reynolds numbers 2.9-20, scalar step and SIMD block step, within 1e-9,
  block = step bit for bit;
- bad input: correlationDrag without viscousDrag, or with dynamicDrag, is
  refused naming the term (core driver), and in a case by checkFiberCloud and
  the solver alike (the same FiberStepper check), naming the set and forces.
"""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

from foamfiber.reference import (
    Fluid,
    LinearFlow,
    Options,
    Scene,
    make_fibers,
    read_state,
    run,
    segment_resistance,
    write_scene,
)
from foamfiber.reference._finite_re import cylinder_normal_drag, cylinder_tangential_drag

pytestmark = pytest.mark.solver

WATER = Fluid(rho_f=1000.0, nu=1e-6)
GAMMA = 0.5772156649015329


# ---- the correlations as printed (C = f / (1/2 rho u^2 d)) ----------------------
def kaplun_cn(re: float) -> float:
    eps = 1.0 / (0.5 - GAMMA - math.log(re / 8.0))
    return 8.0 * math.pi / re * eps * (1.0 - 0.87 * eps**2)


def white_cn(re: float) -> float:
    return 1.0 + 10.0 * re ** (-2.0 / 3.0)


def boundary_layer_ct(re: float) -> float:
    return 4.0 / math.sqrt(re)


def per_length(c: float, re: float) -> float:
    """f/(eta u) = Re C / 2."""
    return 0.5 * re * c


def _driver(scene: Scene, tmp: Path, env: dict[str, str], name: str, *opts: str):
    src, out = tmp / f"{name}.txt", tmp / f"{name}.state"
    write_scene(src, scene)
    proc = subprocess.run(
        ["fiberCoreDriver", *opts, str(src), str(out)], env=env, capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    return read_state(out), out


def test_correlations_inside_their_ranges() -> None:
    """Each range equals its paper's formula to round-off."""
    for re in (1e-4, 1e-2, 0.1, 0.3, 0.5):
        assert cylinder_normal_drag(re) == pytest.approx(per_length(kaplun_cn(re), re), rel=1e-13)
    for re in (1.0, 3.0, 10.0, 50.0, 1e3, 1e5):
        assert cylinder_normal_drag(re) == pytest.approx(per_length(white_cn(re), re), rel=1e-13)
    for re in (0.5, 10.0, 100.0, 1e4):
        assert cylinder_tangential_drag(re) == pytest.approx(
            per_length(boundary_layer_ct(re), re), rel=1e-13
        )
    # Between the joins: a power law in Re (constant log-log slope) through both ends
    re = np.array([0.5, 0.6, 0.8, 1.0])
    slope = np.diff(np.log(cylinder_normal_drag(re))) / np.diff(np.log(re))
    assert np.ptp(slope) < 1e-12


def test_joins_are_continuous() -> None:
    """Relative jump across Re = 0.5 (Kaplun | power law) and 1 (power law | White)."""
    for join in (0.5, 1.0):
        lo, hi = cylinder_normal_drag([join * (1 - 1e-15), join * (1 + 1e-15)])
        assert abs(hi - lo) / lo < 1e-12, join


def test_normal_drag_tends_to_lamb() -> None:
    """Re -> 0: g_n / (Lamb's 4 pi eps) = 1 - 0.87 eps^2 -> 1 (the order stated)."""
    for re in (1e-3, 1e-6, 1e-9):
        eps = 1.0 / (0.5 - GAMMA - math.log(re / 8.0))
        ratio = float(cylinder_normal_drag(re)) / (4.0 * math.pi * eps)
        assert ratio == pytest.approx(1.0 - 0.87 * eps**2, rel=1e-13)
        assert abs(ratio - 1.0) < 0.87 * eps**2 * 1.0000001


def _segment(z: tuple[float, float, float], n_fibres: int = 1, l: float = 5e-3):  # noqa: E741
    zz = np.tile(np.array(z, dtype=float), (n_fibres, 1, 1))
    r = np.zeros_like(zz)
    r[:, 0, 0] = 0.02 * np.arange(n_fibres)
    return make_fibers(r, zz, d=5e-4, l=l, rho=1200.0)


def test_stokes_limit_is_viscous_drag_bytewise(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """At slip Reynolds numbers below the cross-over (Re_n, Re_t < 1e-3 here) the
    coefficients are viscousDrag's: the C++ state is byte-identical to viscousDrag
    alone, and the numpy reference's too."""
    fib = _segment((0.6, 0.8, 0.0), 2)
    flow = LinearFlow(np.array([1e-6, 2e-6, -1e-6]), np.array([[0, 1e-3, 0], [0, 0, 0], [0, 0, 0]]))
    base = dict(fibers=fib, flow=flow, dt=1e-3, n_steps=50, fluid=WATER)
    stokes = Scene(**base, options=Options())  # type: ignore[arg-type]
    corr = Scene(**base, options=Options(correlation_drag=True))  # type: ignore[arg-type]
    _, out_s = _driver(stokes, tmp_path, foam_env, "stokes")
    _, out_c = _driver(corr, tmp_path, foam_env, "corr")
    assert out_s.read_bytes() == out_c.read_bytes()
    ref_s, _ = run(fib, flow, 1e-3, 50, Options(), WATER)
    ref_c, _ = run(fib, flow, 1e-3, 50, Options(correlation_drag=True), WATER)
    assert np.array_equal(ref_s.r, ref_c.r) and np.array_equal(ref_s.v, ref_c.v)


def _bisect(f, a: float, b: float) -> float:  # type: ignore[no-untyped-def]
    fa = f(a)
    for _ in range(200):
        m = 0.5 * (a + b)
        if (f(m) > 0) == (fa > 0):
            a, fa = m, f(m)
        else:
            b = m
    return 0.5 * (a + b)


@pytest.mark.parametrize("direction", ["broadside", "axial"])
def test_terminal_velocity(direction: str, tmp_path: Path, foam_env: dict[str, str]) -> None:
    """A segment (d 0.5 mm, l 5 mm, 1200 kg/m3) settling in water reaches the
    speed of (m - rho_f V) g = eta l g(Re) v, g from the printed correlation."""
    d, l, rho_s = 5e-4, 5e-3, 1200.0  # noqa: E741
    z = (1.0, 0.0, 0.0) if direction == "broadside" else (0.0, 1.0, 0.0)
    fib = _segment(z, l=l)
    g = 9.81
    weight = (rho_s - WATER.rho_f) * math.pi * d**2 / 4.0 * l * g
    eta, nu = WATER.eta, WATER.nu
    corr = white_cn if direction == "broadside" else boundary_layer_ct
    v_term = _bisect(
        lambda v: weight - eta * l * per_length(corr(v * d / nu), v * d / nu) * v, 1e-4, 1.0
    )
    re = v_term * d / nu
    assert (10 < re < 13) if direction == "broadside" else (19 < re < 23), re
    # The Stokes drag of the spheroid is the smaller one there (the correlation acts)
    rf = segment_resistance(np.array([l]), np.array([d]))
    stokes = 3 * math.pi * eta * l * float((rf.YA if direction == "broadside" else rf.XA)[0])
    v_stokes = weight / stokes
    assert v_stokes > 2.0 * v_term

    opts = Options(correlation_drag=True, gravity=np.array([0.0, -g, 0.0]))
    scene = Scene(
        fibers=fib, flow=LinearFlow(np.zeros(3)), dt=1e-3, n_steps=400, options=opts, fluid=WATER
    )
    cpp, _ = _driver(scene, tmp_path, foam_env, "settle")
    vy = -float(cpp.v[0, 0, 1])
    assert vy == pytest.approx(v_term, rel=1e-6)
    assert abs(cpp.v[0, 0, 0]) < 1e-12 * v_term and abs(cpp.v[0, 0, 2]) < 1e-12 * v_term
    ref, _ = run(fib, LinearFlow(np.zeros(3)), 1e-3, 400, opts, WATER)
    assert -float(ref.v[0, 0, 1]) == pytest.approx(v_term, rel=1e-6)


def _bent_fibre(n: int, offset: float):  # type: ignore[no-untyped-def]
    l = 2e-3  # noqa: E741
    s = np.linspace(0, 1, n)
    dirs = np.stack((np.cos(1.1 * s + offset), np.sin(1.1 * s), 0.3 * np.sin(3 * s)), axis=-1)
    z = dirs / np.linalg.norm(dirs, axis=-1, keepdims=True)
    ends = np.array([0.0, offset * 1e-3, 0.0]) + np.cumsum(l * z, axis=0)
    return ends - 0.5 * l * z, z


@pytest.mark.parametrize("simd", ["default", "sse2"])
def test_cpp_agrees_with_numpy(simd: str, tmp_path: Path, foam_env: dict[str, str]) -> None:
    """Five bent fibres (7 segments, d 0.2 mm) towed at 0.1 m/s through shear
    50 1/s in water with gravity (segment Re 2.9-20 at the end), 200 steps: the C++ scalar and
    block steps equal the numpy reference within 1e-9, block = step bit for bit."""
    pairs = [_bent_fibre(7, o) for o in (0.0, 0.2, 0.4, 0.6, 0.8)]
    r = np.stack([p[0] for p in pairs])
    z = np.stack([p[1] for p in pairs])
    fib = make_fibers(r, z, d=2e-4, l=2e-3, rho=1500.0)
    flow = LinearFlow(np.array([0.1, 0.02, 0.0]), np.array([[0, 50.0, 0], [0, 0, 0], [0, 0, 5.0]]))
    opts = Options(correlation_drag=True, gravity=np.array([0.0, -9.81, 0.0]))
    scene = Scene(fibers=fib, flow=flow, dt=2e-4, n_steps=200, options=opts, fluid=WATER)
    env = dict(foam_env, FOAMFIBER_NO_AVX2="1") if simd == "sse2" else foam_env
    one, _ = _driver(scene, tmp_path, env, "step")
    blk, _ = _driver(scene, tmp_path, env, "block", "--block")
    ref, _ = run(fib, flow, 2e-4, 200, opts, WATER)
    for name, a, b in (("r", one.r, ref.r), ("z", one.z, ref.z), ("v", one.v, ref.v)):
        err = float(np.abs(a - b).max() / np.abs(b).max())
        assert err < 1e-9, f"{name}: C++ and numpy differ by {err:.3g}"
    for name in ("r", "z", "v", "w"):
        assert np.array_equal(getattr(blk, name), getattr(one, name)), name
    # Segment Reynolds numbers at the end, d |u - v|/nu: the correlations' range
    u = flow.U0 + np.einsum("ab,fnb->fna", flow.G, ref.r)
    re = 2e-4 * np.linalg.norm(u - ref.v, axis=-1) / WATER.nu
    assert 1.0 < float(re.min()) and float(re.max()) < 50.0, (re.min(), re.max())
    # The correlation acted: the Stokes-only run ends elsewhere
    stokes, _ = run(fib, flow, 2e-4, 200, Options(gravity=opts.gravity), WATER)
    assert float(np.abs(stokes.r - ref.r).max()) > 1e-5


@pytest.mark.parametrize("variant", ["extrapolated", "elastic clamped"])
def test_cpp_agrees_with_numpy_other_steps(
    variant: str, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """The same towed fibres with scheme extrapolated, and with elastic joints and a
    clamped start (the coupled system): C++ = numpy within 1e-9."""
    from foamfiber.reference import Elasticity, with_frames

    pairs = [_bent_fibre(7, o) for o in (0.0, 0.4)]
    fib = make_fibers(
        np.stack([p[0] for p in pairs]), np.stack([p[1] for p in pairs]), d=2e-4, l=2e-3, rho=1500.0
    )
    flow = LinearFlow(np.array([0.1, 0.02, 0.0]), np.array([[0, 50.0, 0], [0, 0, 0], [0, 0, 5.0]]))
    if variant == "extrapolated":
        opts = Options(
            correlation_drag=True, scheme="extrapolated", gravity=np.array([0.0, -9.81, 0.0])
        )
    else:
        fib = with_frames(fib)
        opts = Options(
            correlation_drag=True, elastic=Elasticity(young_modulus=1e8), start_end="clamped"
        )
    scene = Scene(fibers=fib, flow=flow, dt=2e-4, n_steps=100, options=opts, fluid=WATER)
    one, _ = _driver(scene, tmp_path, foam_env, "step")
    ref, _ = run(fib, flow, 2e-4, 100, opts, WATER)
    for name, a, b in (("r", one.r, ref.r), ("z", one.z, ref.z), ("v", one.v, ref.v)):
        err = float(np.abs(a - b).max() / np.abs(b).max())
        assert err < 1e-9, f"{name}: C++ and numpy differ by {err:.3g}"
    plain = Options(
        scheme=opts.scheme, gravity=opts.gravity, elastic=opts.elastic, start_end=opts.start_end
    )
    stokes, _ = run(fib, flow, 2e-4, 100, plain, WATER)
    assert float(np.abs(stokes.v - ref.v).max()) > 1e-3 * float(np.abs(ref.v).max())


@pytest.mark.parametrize(
    "forces,message",
    [
        ("forces 1 correlationDrag", "correlationDrag needs viscousDrag"),
        ("forces 3 viscousDrag correlationDrag dynamicDrag", "excludes dynamicDrag"),
    ],
)
def test_refused_combinations(
    forces: str, message: str, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """The core refuses correlationDrag without viscousDrag or with dynamicDrag."""
    scene = Scene(
        fibers=_segment((1.0, 0.0, 0.0)),
        flow=LinearFlow(np.zeros(3)),
        dt=1e-3,
        n_steps=2,
        options=Options(correlation_drag=True),
        fluid=WATER,
    )
    src = tmp_path / "bad.txt"
    write_scene(src, scene)
    text = src.read_text()
    line = next(t for t in text.splitlines() if t.startswith("forces "))
    src.write_text(text.replace(line, forces))
    proc = subprocess.run(
        ["fiberCoreDriver", str(src)], env=foam_env, capture_output=True, text=True
    )
    assert proc.returncode != 0
    assert message in proc.stderr
    with pytest.raises(ValueError, match="correlation_drag needs viscous_drag"):
        Options(correlation_drag=True, viscous_drag=False)


def test_case_refuses_correlation_with_dynamic_drag(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """In a case (the cavity with correlationDrag added to its dynamicDrag): the
    checker and the solver fail cleanly, naming the set, the term and forces."""
    from cloudcase import coarsen_cavity, copy_tutorial, expect_clean_failure, run

    case = copy_tutorial("cavity", tmp_path)
    coarsen_cavity(case, 10)
    props = case / "constant" / "fiberCloudProperties"
    text = props.read_text()
    assert "(viscousDrag dynamicDrag strainTorque)" in text
    props.write_text(
        text.replace(
            "(viscousDrag dynamicDrag strainTorque)",
            "(viscousDrag correlationDrag dynamicDrag strainTorque)",
        )
    )
    run(["blockMesh"], case, foam_env)
    proc = run(["checkFiberCloud"], case, foam_env, check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "correlationDrag needs viscousDrag and excludes dynamicDrag" in out
    assert "Fibre set " in out and "given: forces" in out
    expect_clean_failure(case, foam_env, "excludes dynamicDrag")
