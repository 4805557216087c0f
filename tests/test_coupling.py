"""Two-way coupling: ``coupling { type twoWay; implicit yes|no; }`` (docs/model.md section 13).

References, by test:
- momentum conservation (exact identity, Newton's third law): in a fully periodic box
  (no walls, no gravity) the fluid's momentum rho sum U V, the fibres' sum m v and the
  momentum in flight dt sum (UTrans - UPred) (what the next solve still owes the fluid for
  past fibre steps) add up to the initial fluid momentum at every written step, to the
  solver tolerance; and the
  log's force of the fibres on the fluid (summed over the cells) is minus that of the
  fluid on the fibres (summed over the segments), to round-off;
- known answer (momentum conservation, analytical): fluid at u0 and fibres at rest in a
  periodic box relax to the common velocity u0 rho V/(rho V + M), M the fibres' mass
  (drag is the only force: no gravity, no walls);
- stability: the thesis fibre in air (d 50 um, l 1 mm, 7 segments, rho 1380) at a mass
  loading M/(rho V) = 10 in that box, at a flow step of 50 ms (the fibre response time
  m/A is about 50 ms, the coupled one about 5 ms): the semi-implicit source relaxes
  monotonically, the explicit source stops the run (the fluid velocity is amplified
  about (1 - phi (1 - exp(-dt/tau))) per step: a one-cell model, in the docstring of
  the test); the explicit source at a ten-times smaller step relaxes too;
- known answer (hydrostatics): a uniform suspension of settling glass fibres in a closed
  box of a viscous liquid reaches the pressure difference that carries the fibres' net
  weight, Delta p = W/(A rho) between the bottom and the top rows of cells (kinematic
  pressure; all fibres between the two rows), within 2 %;
- restart: a run of 2 x 4 steps with a restart between equals one of 8 steps, bitwise;
- clear errors: a bad entry of ``coupling`` is refused naming it; coupling with a frozen
  flow and in the function object without the fvOption are refused.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from foamfiber._results import read_field

from cloudcase import HEADER, copy_tutorial, expect_clean_failure, run, set_control

pytestmark = pytest.mark.solver

D, L, NSEG, RHO_FIB = 50e-6, 1e-3, 7, 1380.0
RHO_AIR, NU_AIR = 1.2, 1.5e-5
BOX = (0.02, 0.02, 0.002)  # periodic box [m], 10 x 10 x 1 cells
U0 = 0.1  # initial fluid velocity along x [m/s]

FORCE_LINE = re.compile(
    r"coupling: force of the fibres on the fluid \(([^)]*)\) N, of the fluid on the fibres"
    r" \(([^)]*)\) N \(sum \(([^)]*)\)\)"
)


def _vec(text: str) -> np.ndarray:
    return np.array([float(x) for x in text.split()])


def _periodic_box(
    tmp: Path,
    name: str,
    *,
    n_fibres: int,
    coupling: str,
    delta_t: float,
    steps: int,
    write_every: int = 1,
    time_step: str = "type responseTime; factor 0.2;",
) -> Path:
    """A 2 x 2 x 0.2 cm box of air, periodic in x and y (10 x 10 x 1 cells), the air at
    (U0, 0, 0), ``n_fibres`` thesis fibres at rest along x placed uniformly (away from the
    periodic boundaries, which fibres do not cross); tight solver tolerances."""
    case = copy_tutorial("cavity", tmp / name, restore_zero=False)
    lx, ly, lz = BOX
    (case / "system" / "blockMeshDict").write_text(
        HEADER.replace("fiberCloudProperties", "blockMeshDict")
        + f"""
scale 1;
vertices
(
    (0 0 0) ({lx} 0 0) ({lx} {ly} 0) (0 {ly} 0)
    (0 0 {lz}) ({lx} 0 {lz}) ({lx} {ly} {lz}) (0 {ly} {lz})
);
blocks ( hex (0 1 2 3 4 5 6 7) (10 10 1) simpleGrading (1 1 1) );
edges ();
boundary
(
    left   {{ type cyclic; neighbourPatch right; faces ((0 4 7 3)); }}
    right  {{ type cyclic; neighbourPatch left;  faces ((1 2 6 5)); }}
    bottom {{ type cyclic; neighbourPatch top;   faces ((0 1 5 4)); }}
    top    {{ type cyclic; neighbourPatch bottom; faces ((3 7 6 2)); }}
    frontAndBack {{ type empty; faces ((0 3 2 1) (4 5 6 7)); }}
);
"""
    )
    zero = case / "0"
    zero.mkdir()
    for field, cls, dims, value in (
        ("U", "volVectorField", "[0 1 -1 0 0 0 0]", f"({U0} 0 0)"),
        ("p", "volScalarField", "[0 2 -2 0 0 0 0]", "0"),
    ):
        (zero / field).write_text(
            HEADER.replace("dictionary", cls).replace("fiberCloudProperties", field)
            + f"""
dimensions {dims};
internalField uniform {value};
boundaryField
{{
    left {{ type cyclic; }}
    right {{ type cyclic; }}
    bottom {{ type cyclic; }}
    top {{ type cyclic; }}
    frontAndBack {{ type empty; }}
}}
"""
        )
    (case / "constant" / "transportProperties").write_text(
        HEADER.replace("fiberCloudProperties", "transportProperties") + f"\nnu {NU_AIR};\n"
    )
    _tight_solvers(case)
    set_control(
        case,
        endTime=f"{steps * delta_t:.10g}",
        deltaT=f"{delta_t:g}",
        writeControl="timeStep",
        writeInterval=str(write_every),
        writePrecision="17",
    )
    (case / "constant" / "fiberCloudProperties").write_text(
        HEADER
        + f"""
rhoFluid {RHO_AIR};
flow {{ type interpolated; interpolationSchemes {{ U cellPoint; }} }}
timeStep {{ {time_step} }}
wallInteraction rebound;
{coupling}
output {{ vtk false; }}
fiberSets
{{
    air
    {{
        segments {NSEG};
        d {D};
        l {L};
        rho {RHO_FIB};
        forces (viscousDrag dynamicDrag strainTorque);
        cD 1;
        rotationalInertia cylinder;
        initialVelocity zero;
        shape straight;
        direction (1 0 0);
        placement
        {{
            type box;
            count {n_fibres};
            min (0.0045 0.0005 0.0002);
            max (0.0085 0.0195 0.0018);
            seed 7;
        }}
    }}
}}
"""
    )
    return case


def _tight_solvers(case: Path) -> None:
    """fvSolution with tolerances near round-off; 8 PISO correctors, so that the PISO
    iteration conserves momentum to round-off too (with 3: 1.7e-8 of it)."""
    (case / "system" / "fvSolution").write_text(
        HEADER.replace("fiberCloudProperties", "fvSolution")
        + """
solvers
{
    p { solver PCG; preconditioner DIC; tolerance 1e-15; relTol 0; maxIter 2000; }
    pFinal { $p; }
    U { solver PBiCGStab; preconditioner DILU; tolerance 1e-15; relTol 0; maxIter 2000; }
}
PISO { nCorrectors 8; nNonOrthogonalCorrectors 0; pRefCell 0; pRefValue 0; }
"""
    )


def _fibre_mass(n_fibres: int) -> float:
    return n_fibres * NSEG * RHO_FIB * math.pi / 4 * D**2 * L


def _momenta(case: Path) -> tuple[list[float], np.ndarray]:
    """Per written time t: the fluid's momentum rho sum U V, the fibres' sum m v and the
    momentum in flight dt sum (UTrans - UPred) (the part of the next source that pays
    for past fibre steps: the whole source explicit, the prediction's correction P
    semi-implicit), each [kg m/s] (x, y, z)."""
    import foamlib

    cell_volume = BOX[0] * BOX[1] * BOX[2] / 100
    m_seg = RHO_FIB * math.pi / 4 * D**2 * L
    delta_t = float(foamlib.FoamFile(case / "system" / "controlDict")["deltaT"])  # type: ignore[arg-type]
    times, rows = [], []
    for t in sorted((p for p in case.iterdir() if _is_time(p.name)), key=lambda p: float(p.name)):
        U = np.asarray(foamlib.FoamFieldFile(t / "U").internal_field)
        fluid = RHO_AIR * cell_volume * np.broadcast_to(U, (100, 3)).sum(axis=0)
        if float(t.name) == 0:
            fibres = np.zeros(3)
            flight = np.zeros(3)
        else:
            v = read_field(t / "lagrangian" / "fiberCloud" / "U")
            fibres = m_seg * np.asarray(v, dtype=float).sum(axis=0)
            ut, up = (
                np.broadcast_to(
                    np.asarray(foamlib.FoamFieldFile(t / f"fiberCloud:{f}").internal_field),
                    (100, 3),
                )
                for f in ("UTrans", "UPred")
            )
            flight = delta_t * (ut - up).sum(axis=0)
        times.append(float(t.name))
        rows.append(np.stack([fluid, fibres, flight]))
    return times, np.array(rows)


def _is_time(name: str) -> bool:
    try:
        float(name)
    except ValueError:
        return False
    return True


def _forces(log: str) -> np.ndarray:
    """Per flow step: (force on the fluid, force on the fibres, their sum as the cloud
    computed it at full precision) from the log [N]."""
    return np.array([[_vec(a), _vec(b), _vec(c)] for a, b, c in FORCE_LINE.findall(log)])


def _max_ux(case: Path) -> list[float]:
    import foamlib

    out = []
    for t in sorted((p for p in case.iterdir() if _is_time(p.name)), key=lambda p: float(p.name)):
        U = np.asarray(foamlib.FoamFieldFile(t / "U").internal_field)
        out.append(float(np.broadcast_to(U, (100, 3))[:, 0].mean()))
    return out


@pytest.mark.parametrize("implicit", ["yes", "no"])
def test_momentum_is_conserved_in_a_periodic_box(
    implicit: str, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """Newton's third law, exact: fluid + fibres + the momentum in flight (dt sum UTrans,
    given to the fluid by the next solve) stays the initial fluid momentum rho V U0 at
    every step (periodic box: no wall takes momentum; no gravity) to 1e-12 of it; the
    log's force on the fluid is minus that on the fibres to 1e-12 of their size. The
    load is small (40 fibres, M/(rho V) = 0.8) and the step short (2 ms) so that the
    explicit variant is stable too; 4 fibre sub-steps per flow step (the deposit's
    weights dt/DT)."""
    n = 40
    case = _periodic_box(
        tmp_path,
        f"periodic-{implicit}",
        n_fibres=n,
        coupling=f"coupling {{ type twoWay; implicit {implicit}; }}",
        delta_t=2e-3,
        steps=10,
        time_step="type fixed; deltaT 5e-4;",
    )
    run(["blockMesh"], case, foam_env)
    proc = run(["fiberIcoFoam"], case, foam_env)
    assert re.search(r"\(4 x 0\.000500*1? s", proc.stdout)
    forces = _forces(proc.stdout)
    assert len(forces) == 10
    scale = np.abs(forces[:, :2]).max()
    assert scale > 0
    np.testing.assert_allclose(forces[:, 0] + forces[:, 1], 0, atol=1e-5 * scale)
    np.testing.assert_allclose(forces[:, 2], 0, atol=1e-12 * scale)

    times, p = _momenta(case)
    assert len(times) == 11
    p0 = RHO_AIR * BOX[0] * BOX[1] * BOX[2] * U0
    total = p.sum(axis=1)  # per time: fluid + fibres + in flight
    np.testing.assert_allclose(total[:, 0], p0, rtol=0, atol=1e-12 * p0)
    np.testing.assert_allclose(total[:, 1:], 0, atol=1e-12 * p0)
    # The fibres did take momentum (the check is not of a still box)
    assert p[-1, 1, 0] > 0.05 * p0


def test_loading_10_relaxes_to_the_common_velocity_and_explicit_needs_a_smaller_step(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """Mass loading phi = M/(rho V) = 10 (506 thesis fibres in the 8e-7 m^3 periodic box of
    air, along x, uniform in y), the air at U0, the fibres at rest. Semi-implicit at a flow
    step of 20 ms (0.6 of the fibres' response time tau = m/a, 33 ms): the mean fluid
    velocity falls monotonically (no oscillation, never below the common velocity), and
    after 0.2 s the fibres move at the common velocity U0/(1 + phi) (momentum
    conservation, the analytical end state) within 1 %, the fluid within 5 % (the air
    between the fibres' columns is still relaxing). Explicit at that step: the run stops (a
    one-cell model, fluid mass 1 and fibres phi relaxing exactly within the step, is stable
    only below DT = 0.2 tau at phi = 10: docs/model.md 13.3). Explicit at 2 ms (0.06 tau):
    the same end state."""
    n = 506
    phi = _fibre_mass(n) / (RHO_AIR * BOX[0] * BOX[1] * BOX[2])
    assert abs(phi - 10) < 0.02
    expected = U0 / (1 + phi)

    def end_state(case: Path) -> tuple[list[float], float]:
        ux = _max_ux(case)
        last = max((p for p in case.iterdir() if _is_time(p.name)), key=lambda p: float(p.name))
        v = read_field(last / "lagrangian" / "fiberCloud" / "U")
        return ux, float(np.asarray(v, dtype=float)[:, 0].mean())

    implicit = _periodic_box(
        tmp_path,
        "implicit",
        n_fibres=n,
        coupling="coupling { type twoWay; }",
        delta_t=0.02,
        steps=10,
    )
    run(["blockMesh"], implicit, foam_env)
    run(["fiberIcoFoam"], implicit, foam_env)
    ux, vx = end_state(implicit)
    print(f"implicit, 20 ms: mean fluid u_x {ux}, fibres {vx:.6g}, U0/(1+phi) {expected:.6g}")
    assert ux[0] == pytest.approx(U0)
    assert all(b <= a + 1e-12 for a, b in zip(ux, ux[1:], strict=False)), (
        ux
    )  # monotone: no oscillation
    assert min(ux) >= expected * 0.999, ux  # no overshoot below the common velocity
    assert vx == pytest.approx(expected, rel=0.01)
    assert ux[-1] == pytest.approx(expected, rel=0.05)

    explicit = _periodic_box(
        tmp_path,
        "explicit",
        n_fibres=n,
        coupling="coupling { type twoWay; implicit no; }",
        delta_t=0.02,
        steps=10,
    )
    run(["blockMesh"], explicit, foam_env)
    proc = run(["fiberIcoFoam"], explicit, foam_env, check=False)
    assert proc.returncode != 0, "explicit coupling at loading 10 and dt 20 ms ran through"
    assert "non-physical" in proc.stdout + proc.stderr

    small = _periodic_box(
        tmp_path,
        "explicit-small",
        n_fibres=n,
        coupling="coupling { type twoWay; implicit no; }",
        delta_t=0.002,
        steps=100,
        write_every=10,
    )
    run(["blockMesh"], small, foam_env)
    run(["fiberIcoFoam"], small, foam_env)
    ux_small, vx_small = end_state(small)
    print(f"explicit, 2 ms: mean fluid u_x {ux_small}, fibres {vx_small:.6g}")
    assert vx_small == pytest.approx(expected, rel=0.01)
    assert ux_small[-1] == pytest.approx(expected, rel=0.05)


# Hydrostatics: a closed box of a viscous liquid with settling glass fibres
RHO_LIQ, NU_LIQ, RHO_GLASS = 1260.0, 1e-3, 2500.0


def _lattice() -> str:
    """Fibre centres: 4 per cell (at +-2.5 mm from its centre in x and y) in every cell of
    the rows 3 to 7 (y from 0.03 to 0.08 m), at mid-depth: 200 fibres, the same in every
    cell, so that the source is a function of y only."""
    pts = [
        f"({0.005 + 0.01 * i + dx:.4f} {0.005 + 0.01 * j + dy:.4f} 0.005)"
        for i in range(10)
        for j in range(3, 8)
        for dx in (-0.0025, 0.0025)
        for dy in (-0.0025, 0.0025)
    ]
    return " ".join(pts)


def _settling_box(tmp: Path, name: str) -> Path:
    """The cavity tutorial (0.1 x 0.1 x 0.01 m) on 10 x 10 uniform cells (on the tutorial's
    graded mesh the face interpolation of the cells' sources weighs them by the mean of the
    neighbours' heights, 1.6 % more than their own), its lid at rest, filled
    with a glycerol-like liquid (rho 1260, nu 1e-3), 200 glass fibres (rho 2500, d 50 um,
    l 1 mm, 7 segments) along z (each in one cell of the one-cell-deep mesh) on the lattice
    of ``_lattice``, gravity -y; 5 flow steps of 10 ms (the fibres' response time is below
    1e-5 s: they settle at their terminal speed, about 3e-6 m/s, from the first step)."""
    case = copy_tutorial("cavity", tmp / name)
    bm = case / "system" / "blockMeshDict"
    bm.write_text(
        bm.read_text()
        .replace("(100 100 1)", "(10 10 1)")
        .replace("simpleGrading (0.2 0.2 1)", "simpleGrading (1 1 1)")
    )
    u = case / "0" / "U"
    u.write_text(u.read_text().replace("uniform (0.1 0 0)", "uniform (0 0 0)"))
    (case / "constant" / "transportProperties").write_text(
        HEADER.replace("fiberCloudProperties", "transportProperties") + f"\nnu {NU_LIQ};\n"
    )
    _tight_solvers(case)
    set_control(case, endTime="0.05", deltaT="0.01", writeControl="timeStep", writeInterval="5")
    (case / "constant" / "fiberCloudProperties").write_text(
        HEADER
        + f"""
rhoFluid {RHO_LIQ};
g (0 -9.81 0);
flow {{ type interpolated; interpolationSchemes {{ U cellPoint; }} }}
timeStep {{ type flow; }}
wallInteraction rebound;
coupling {{ type twoWay; }}
output {{ vtk false; }}
fiberSets
{{
    glass
    {{
        segments {NSEG};
        d {D};
        l {L};
        rho {RHO_GLASS};
        forces (viscousDrag dynamicDrag strainTorque gravity);
        cD 1;
        rotationalInertia cylinder;
        initialVelocity zero;
        shape straight;
        direction (0 0 1);
        placement
        {{
            type points;
            points ({_lattice()});
        }}
    }}
}}
"""
    )
    return case


def test_settling_suspension_carries_its_weight_by_pressure(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """Hydrostatics: at steady settling the fibres' net weight W = n N (rho_s - rho_f)
    pi d^2 l/4 g is carried by the liquid's pressure, Delta p = W/(A rho_f) in kinematic
    pressure between the bottom and top rows of cells (A = 0.1 x 0.01 m^2 the box's base;
    every fibre between the two rows' centres, so the whole source lies between them; the
    suspension uniform in x, so that the liquid stays at rest and no wall shear carries a
    part), within 2 %; the log's force of the fluid on the fibres is minus their net
    weight within 1e-5 (terminal settling: drag balances weight)."""
    import foamlib

    n = 200
    case = _settling_box(tmp_path, "settling")
    run(["blockMesh"], case, foam_env)
    proc = run(["fiberIcoFoam"], case, foam_env)
    weight = n * NSEG * (RHO_GLASS - RHO_LIQ) * math.pi / 4 * D**2 * L * 9.81
    expected = weight / (0.1 * 0.01 * RHO_LIQ)
    p = np.asarray(foamlib.FoamFieldFile(case / "0.05" / "p").internal_field)
    dp = p[:10].mean() - p[-10:].mean()  # bottom row (j = 0) less top row (j = 9)
    print(f"hydrostatic dp {dp:.6g} m2/s2, W/(A rho) {expected:.6g}: ratio {dp / expected:.5f}")
    assert dp == pytest.approx(expected, rel=0.02)
    forces = _forces(proc.stdout)
    # The log prints 6 digits here (writePrecision 6)
    np.testing.assert_allclose(forces[-1, 1], [0, weight, 0], rtol=0, atol=1e-5 * weight)
    np.testing.assert_allclose(forces[:, 2], 0, atol=1e-12 * weight)
    U = np.asarray(foamlib.FoamFieldFile(case / "0.05" / "U").internal_field)
    assert np.abs(U).max() < 1e-3 * weight / (RHO_LIQ * NU_LIQ * 0.01)  # at rest


def test_restart_with_coupling_is_exact(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """Restart: the source between the fibre step and the next solve (UTrans, UCoeff) is
    written with the cloud; 4 + 4 steps with a restart between equal 8 steps bitwise
    (the flow and the fibres, writePrecision 17)."""
    import foamlib

    kw = {"n_fibres": 40, "coupling": "coupling { type twoWay; }", "delta_t": 2e-3}
    whole = _periodic_box(tmp_path, "whole", steps=8, write_every=4, **kw)  # type: ignore[arg-type]
    run(["blockMesh"], whole, foam_env)
    run(["fiberIcoFoam"], whole, foam_env)
    split = _periodic_box(tmp_path, "split", steps=4, write_every=4, **kw)  # type: ignore[arg-type]
    run(["blockMesh"], split, foam_env)
    run(["fiberIcoFoam"], split, foam_env)
    set_control(split, startFrom="latestTime", endTime="0.016")
    run(["fiberIcoFoam"], split, foam_env)
    for name in ("U", "p"):
        a = np.asarray(foamlib.FoamFieldFile(whole / "0.016" / name).internal_field)
        b = np.asarray(foamlib.FoamFieldFile(split / "0.016" / name).internal_field)
        np.testing.assert_array_equal(a, b)
    for name in ("centre", "U", "axis"):
        a = read_field(whole / "0.016" / "lagrangian" / "fiberCloud" / name)
        b = read_field(split / "0.016" / "lagrangian" / "fiberCloud" / name)
        np.testing.assert_array_equal(a, b)
    # The source was in flight at the restart (not a trivially zero state)
    ut = np.asarray(foamlib.FoamFieldFile(split / "0.008" / "fiberCloud:UTrans").internal_field)
    assert np.abs(ut).max() > 0


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ("coupling { type twoway; }", "twoway"),
        ("coupling { type twoWay; implicit maybe; }", "implicit"),
        ("coupling { type twoWay; relax 0.5; }", "relax"),
        ("coupling twoWay;", "Entry 'coupling' must be a dictionary"),
    ],
)
def test_bad_coupling_entry_is_refused(
    entry: str, message: str, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """A bad entry of ``coupling`` stops the solver and the checker naming it, nothing
    written."""
    case = _periodic_box(tmp_path, "bad", n_fibres=4, coupling=entry, delta_t=2e-3, steps=2)
    run(["blockMesh"], case, foam_env)
    expect_clean_failure(case, foam_env, message)
    proc = run(["checkFiberCloud"], case, foam_env, check=False)
    assert proc.returncode != 0
    assert message in proc.stdout + proc.stderr


def test_coupling_with_a_flow_not_solved_is_refused(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """A frozen flow cannot be acted on: coupling twoWay with frozen true is refused."""
    case = _periodic_box(
        tmp_path,
        "frozen",
        n_fibres=4,
        coupling="coupling { type twoWay; }",
        delta_t=2e-3,
        steps=2,
    )
    props = case / "constant" / "fiberCloudProperties"
    props.write_text(
        props.read_text().replace("type interpolated;", "type interpolated; frozen true;")
    )
    run(["blockMesh"], case, foam_env)
    expect_clean_failure(case, foam_env, "the flow is not solved")


FIBRES_FO = 'fibres { type fiberCloud; libs ("libfiberCloud.so"); }'
SOURCE_FV = """
fibres
{
    type        fiberCloudSource;
    libs        ("libfiberCloud.so");
}
"""


def _pimple(case: Path, *, fv_options: bool) -> None:
    """The periodic box for pimpleFoam (laminar) with the fiberCloud function object and,
    if ``fv_options``, the fvOption fiberCloudSource in system/fvOptions."""
    ctrl = case / "system" / "controlDict"
    text = ctrl.read_text().replace("fiberIcoFoam", "pimpleFoam")
    ctrl.write_text(text + f"\nfunctions {{ {FIBRES_FO} }}\n")
    tp = case / "constant" / "transportProperties"
    tp.write_text(tp.read_text() + "transportModel Newtonian;\n")
    (case / "constant" / "turbulenceProperties").write_text(
        HEADER.replace("fiberCloudProperties", "turbulenceProperties") + "simulationType laminar;\n"
    )
    sch = case / "system" / "fvSchemes"
    sch.write_text(
        sch.read_text().replace(
            "div(phi,U)      Gauss linear;",
            "div(phi,U)      Gauss linear;\n    div((nuEff*dev2(T(grad(U))))) Gauss linear;",
        )
    )
    sol = case / "system" / "fvSolution"
    sol.write_text(
        sol.read_text()
        .replace("    U {", '    "U|UFinal" {')
        .replace(
            "PISO {",
            "PIMPLE { nOuterCorrectors 1; nCorrectors 8; nNonOrthogonalCorrectors 0;"
            " pRefCell 0; pRefValue 0; }\nPISO {",
        )
    )
    if fv_options:
        (case / "system" / "fvOptions").write_text(
            HEADER.replace("fiberCloudProperties", "fvOptions") + SOURCE_FV
        )


def test_fv_option_couples_pimple_foam(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """pimpleFoam + the fiberCloud function object + the fvOption fiberCloudSource on the
    periodic box at loading 10 (as the fiberIcoFoam test): momentum conserved (fluid +
    fibres + in flight = rho V U0, every step, to 1e-6 of it: the PISO iteration of the
    first, strongly coupled step leaves 2.8e-7, as in fiberIcoFoam on this case, and 1e-7
    with 20 correctors), the mean fluid velocity falls monotonically and the fibres move at
    the common velocity U0/(1 + phi) within 1 % after 0.2 s."""
    n = 506
    phi = _fibre_mass(n) / (RHO_AIR * BOX[0] * BOX[1] * BOX[2])
    case = _periodic_box(
        tmp_path,
        "pimple",
        n_fibres=n,
        coupling="coupling { type twoWay; }",
        delta_t=0.02,
        steps=10,
    )
    _pimple(case, fv_options=True)
    run(["blockMesh"], case, foam_env)
    proc = run(["pimpleFoam"], case, foam_env)
    assert "fiberCloudSource" in proc.stdout
    times, p = _momenta(case)
    p0 = RHO_AIR * BOX[0] * BOX[1] * BOX[2] * U0
    total = p.sum(axis=1)
    np.testing.assert_allclose(total[:, 0], p0, rtol=0, atol=1e-6 * p0)
    assert p[-1, 1, 0] > 0.8 * p0  # the fibres took most of the momentum
    ux = _max_ux(case)
    assert all(b <= a + 1e-12 for a, b in zip(ux, ux[1:], strict=False)), ux
    v = read_field(case / f"{times[-1]:g}" / "lagrangian" / "fiberCloud" / "U")
    assert float(np.asarray(v, dtype=float)[:, 0].mean()) == pytest.approx(U0 / (1 + phi), rel=0.01)


@pytest.mark.parametrize("missing", ["fvOption", "coupling"])
def test_function_object_and_fv_option_must_agree(
    missing: str, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """A coupled cloud in pimpleFoam without the fvOption stops at its first fibre step (its
    reaction would be lost); the fvOption with a one-way cloud stops at the first U
    equation; each naming the cure."""
    coupling = "" if missing == "coupling" else "coupling { type twoWay; }"
    case = _periodic_box(
        tmp_path, f"no-{missing}", n_fibres=4, coupling=coupling, delta_t=2e-3, steps=2
    )
    _pimple(case, fv_options=missing == "coupling")
    run(["blockMesh"], case, foam_env)
    proc = run(["pimpleFoam"], case, foam_env, check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0, out[-2000:]
    if missing == "fvOption":
        assert "type fiberCloudSource" in out and "without the fibres' source" in out, out[-2000:]
    else:
        assert "is one-way coupled" in out, out[-2000:]


@pytest.mark.parametrize("decomposition", [(2, "simple", 2, 1), (4, "simple", 2, 2)])
def test_parallel_coupling_is_independent_of_the_decomposition(
    decomposition: tuple[int, str, int, int], tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """Parallel (docs/parallel.md 7): the deposits and the prediction of segments in another
    processor's part are sent back to it and summed there. The periodic box at loading 10,
    semi-implicit, 20 ms steps, split in x at 1 cm (and in y), where most fibres (1 to
    12 mm in x) straddle the processor boundary: the reconstructed U and the fibres agree
    with the serial run to 1e-12 of their largest values (an independent sum order), and
    the run conserves momentum as the serial one. Without the send-back the straddling
    fibres' deposits would be lost (or land in a wrong cell)."""
    import foamlib
    from test_parallel import DECOMPOSE
    from test_parallel_cloud import _mpirun

    kw = {
        "n_fibres": 506,
        "coupling": "coupling { type twoWay; }",
        "delta_t": 0.02,
        "steps": 5,
    }
    serial = _periodic_box(tmp_path, "serial", **kw)  # type: ignore[arg-type]
    run(["blockMesh"], serial, foam_env)
    run(["fiberIcoFoam"], serial, foam_env)

    par = _periodic_box(tmp_path, "parallel", **kw)  # type: ignore[arg-type]
    run(["blockMesh"], par, foam_env)
    n, method, nx, ny = decomposition
    (par / "system" / "decomposeParDict").write_text(
        DECOMPOSE.format(n=n, method=method, nx=nx, ny=ny)
    )
    run(["decomposePar", "-force"], par, foam_env)
    log = _mpirun(par, foam_env, n)
    assert "remote samples" in log
    run(["reconstructPar"], par, foam_env)
    run(["reconstructFiberCloud"], par, foam_env)

    worst = 0.0
    for t in ("0.02", "0.1"):
        a = np.asarray(foamlib.FoamFieldFile(serial / t / "U").internal_field)
        b = np.asarray(foamlib.FoamFieldFile(par / t / "U").internal_field)
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-12 * np.abs(a).max())
        worst = max(worst, float(np.abs(b - a).max() / np.abs(a).max()))
        for name in ("centre", "U"):
            x = np.asarray(read_field(serial / t / "lagrangian" / "fiberCloud" / name))
            y = np.asarray(read_field(par / t / "lagrangian" / "fiberCloud" / name))
            np.testing.assert_allclose(y, x, rtol=0, atol=1e-12 * np.abs(x).max())
            worst = max(worst, float(np.abs(y - x).max() / np.abs(x).max()))
    print(f"np {n} against serial: largest relative difference {worst:.3g}")
    forces = _forces(log)
    assert len(forces) == 5
    np.testing.assert_allclose(forces[:, 2], 0, atol=1e-12 * np.abs(forces[:, :2]).max())


def test_alpha_fibres_is_the_volume_fraction_per_cell(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """``output { fields (alphaFibres); }``: the volume fraction per cell, by construction
    on the lattice of the settling box (4 fibres of 7 segments in each cell of rows 3 to
    7, every segment in its fibre's cell): alpha = 28 pi d^2 l/4 / (1 cm)^3 = 5.50e-5 there
    and 0 elsewhere, to round-off; not asked: not written."""
    import foamlib

    case = _settling_box(tmp_path, "alpha")
    set_control(case, endTime="0.01", writeInterval="1", writePrecision="17")
    props = case / "constant" / "fiberCloudProperties"
    props.write_text(
        props.read_text().replace(
            "output { vtk false; }", "output { vtk false; fields (alphaFibres); }"
        )
    )
    run(["blockMesh"], case, foam_env)
    run(["fiberIcoFoam"], case, foam_env)
    alpha = np.asarray(
        foamlib.FoamFieldFile(case / "0.01" / "fiberCloud:alphaFibres").internal_field
    )
    expected = np.zeros((10, 10))
    expected[3:8, :] = 4 * NSEG * math.pi / 4 * D**2 * L / 1e-6
    np.testing.assert_allclose(
        np.broadcast_to(alpha, (100,)).reshape(10, 10), expected, rtol=1e-12, atol=0
    )

    plain = _settling_box(tmp_path, "plain")
    set_control(plain, endTime="0.01", writeInterval="1")
    run(["blockMesh"], plain, foam_env)
    run(["fiberIcoFoam"], plain, foam_env)
    assert not (plain / "0.01" / "fiberCloud:alphaFibres").exists()


def test_parallel_restart_with_coupling_is_exact(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """Restart in parallel: each processor writes and reads back its part of UTrans,
    UCoeff, UPred; np 2, 4 + 4 steps with a restart between equal 8 steps bitwise (the
    reconstructed U and fibres)."""
    import foamlib
    from test_parallel import DECOMPOSE
    from test_parallel_cloud import _mpirun

    kw = {"n_fibres": 506, "coupling": "coupling { type twoWay; }", "delta_t": 0.02}
    cases = {}
    for name, steps in (("whole", 8), ("split", 4)):
        case = _periodic_box(tmp_path, name, steps=steps, write_every=4, **kw)  # type: ignore[arg-type]
        run(["blockMesh"], case, foam_env)
        (case / "system" / "decomposeParDict").write_text(
            DECOMPOSE.format(n=2, method="simple", nx=2, ny=1)
        )
        run(["decomposePar", "-force"], case, foam_env)
        _mpirun(case, foam_env, 2)
        cases[name] = case
    split = cases["split"]
    set_control(split, startFrom="latestTime", endTime="0.16")
    _mpirun(split, foam_env, 2)
    for case in cases.values():
        run(["reconstructPar", "-time", "0.16"], case, foam_env)
        run(["reconstructFiberCloud", "-time", "0.16"], case, foam_env)
    a = np.asarray(foamlib.FoamFieldFile(cases["whole"] / "0.16" / "U").internal_field)
    b = np.asarray(foamlib.FoamFieldFile(split / "0.16" / "U").internal_field)
    np.testing.assert_array_equal(a, b)
    for name in ("centre", "U"):
        x = read_field(cases["whole"] / "0.16" / "lagrangian" / "fiberCloud" / name)
        y = read_field(split / "0.16" / "lagrangian" / "fiberCloud" / name)
        np.testing.assert_array_equal(x, y)
