"""Turbulent dispersion in the cloud (issue 23, docs/model.md 15): the case entry
``dispersion { type stochastic; }``, k and epsilon of the time folder, eddies
added to the sampled flow, the eddy state in the written state.

References, by test:
- spread: a fibre that follows the eddies of the Poisson-renewal model (one eddy
  at a time, velocity ``u' = sqrt(2k/3) xi``, exponential lives of mean
  ``T_L = C_T k/epsilon``) has the autocorrelation ``(2k/3) exp(-s/T_L)``, so
  (Taylor 1921) ``<x_i^2>(t) = 2 (2k/3) T_L^2 (t/T_L - 1 + exp(-t/T_L))``, which
  tends to ``2 D t``, ``D = (2k/3) T_L``. Analytical; the fibres are tracer-like
  (d 10 um, l 100 um, density of the fluid: response time ~1e-6 s against
  T_L = 0.05 s), 1000 of them, so the sample's standard error of the mean-square
  displacement (three components) is about 2.6 % (computed from the sample and
  asserted below 3 %);
- the same eddies at dt = T_L/10 and dt = 2 T_L (keyed by fibre and eddy number,
  lives carried across steps): the displacements of every fibre agree (the core's
  property, tests/test_dispersion_core.py), here through the whole cloud;
- restart: the uninterrupted run of the same case, bitwise;
- bad input and a flow without turbulence fields: the documented error naming
  the entry, a non-zero exit, nothing written.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from foamfiber._results import read_state

from cloudcase import (
    copy_tutorial,
    expect_clean_failure,
    fiber_set,
    run,
    set_control,
    write_cloud_properties,
)

pytestmark = pytest.mark.solver

K = 1.5e-4  # m2/s2: sigma = sqrt(2k/3) = 0.01 m/s
TL = 0.05  # s
CT = 0.3
EPS = CT * K / TL  # m2/s3
T_END = 32 * TL  # 1.6 s (an even number of steps at 2 T_L: written half-way)
N_FIBERS = 1000

TRACER = """
        segments        1;
        d               10e-6;
        l               100e-6;
        rho             1.2;
        forces          (viscousDrag);
        rotationalInertia cylinder;
        initialVelocity fluid;
"""

SCALAR_FIELD = """FoamFile
{{
    version 2.0; format ascii; class volScalarField; object {name};
}}
dimensions [0 2 {t} 0 0 0 0];
internalField uniform {value:.17g};
boundaryField {{ ".*" {{ type zeroGradient; }} }}
"""

U_ZERO = """FoamFile
{
    version 2.0; format ascii; class volVectorField; object U;
}
dimensions [0 1 -1 0 0 0 0];
internalField uniform (0 0 0);
boundaryField { ".*" { type fixedValue; value uniform (0 0 0); } }
"""


def _dispersion_case(
    tmp_path: Path, env: dict[str, str], name: str, dt: float, *, dispersion: str
) -> Path:
    case = copy_tutorial("imposedShear", tmp_path / name)
    steps = round(T_END / dt)
    set_control(
        case, endTime=f"{T_END:.17g}", deltaT=f"{dt:.17g}", writeControl="timeStep",
        writeInterval=str(steps // 2), writePrecision="17",
    )  # fmt: skip
    zero = case / "0"
    (zero / "U").write_text(U_ZERO)
    (zero / "k").write_text(SCALAR_FIELD.format(name="k", t=-2, value=K))
    (zero / "epsilon").write_text(SCALAR_FIELD.format(name="epsilon", t=-3, value=EPS))
    sets = fiber_set(
        "tracers",
        f"shape straight; direction (1 0 0); dispersion {{ {dispersion} }}",
        f"type box; count {N_FIBERS}; min (0.04 0.04 0.04); max (0.06 0.06 0.06); seed 5;",
        base=TRACER,
    )
    write_cloud_properties(case, flow="type interpolated; frozen true;", sets=sets)
    run(["blockMesh"], case, env)
    return case


def _centres(case: Path, time: str) -> np.ndarray:
    """Centres of the one-segment tracers at ``time``, shape (F, 3) [m]."""
    s = read_state(case, time)["tracers"]
    return np.asarray(s.centre[:, 0, :])


def _msd_theory(t: float) -> float:
    sigma2 = 2 * K / 3
    return 2 * sigma2 * TL**2 * (t / TL - 1 + math.exp(-t / TL))


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory, foam_env: dict[str, str]) -> dict[str, Path]:
    tmp = tmp_path_factory.mktemp("dispersion")
    stoch = f"type stochastic; CT {CT}; seed 3;"
    out = {
        "fine": _dispersion_case(tmp, foam_env, "fine", TL / 10, dispersion=stoch),
        "coarse": _dispersion_case(tmp, foam_env, "coarse", 2 * TL, dispersion=stoch),
        "none": _dispersion_case(tmp, foam_env, "none", 2 * TL, dispersion="type none;"),
    }
    for case in out.values():
        run(["fiberIcoFoam"], case, foam_env)
    return out


END = f"{T_END:.6g}"  # the time folder of the end


def test_spread_has_the_model_diffusivity_at_both_steps(runs: dict[str, Path]) -> None:
    """Mean-square displacement per component against Taylor's formula (analytical)
    and 2 D t, at dt = T_L/10 and dt = 2 T_L; the standard error of the sample is
    computed and must be below 3 %."""
    x0 = _centres(runs["none"], END)  # no dispersion: not moved
    msd_exact = _msd_theory(T_END)
    msd_2Dt = 2 * (2 * K / 3) * TL * T_END
    got = {}
    for key in ("fine", "coarse"):
        dx = _centres(runs[key], END) - x0
        assert dx.shape == (N_FIBERS, 3)
        sq = (dx**2).ravel()
        msd = float(sq.mean())
        se = float(sq.std(ddof=1) / math.sqrt(sq.size)) / msd
        assert se < 0.03, f"{key}: standard error {se:.3%}"
        assert abs(msd / msd_exact - 1) < 0.10, (key, msd, msd_exact, se)
        assert abs(msd / msd_2Dt - 1) < 0.10, (key, msd, msd_2Dt, se)
        got[key] = dx
    # The same eddies at both steps: every fibre's displacement agrees (measured
    # 6.4e-8 m of an rms 3.9e-3 m: the fibres' response lag, ~1e-6 s x u')
    scale = float(np.sqrt(msd_exact))
    diff = float(np.abs(got["fine"] - got["coarse"]).max())
    assert diff < 1e-4 * scale, (diff, scale)


def test_none_does_not_move_and_writes_no_eddy_state(runs: dict[str, Path]) -> None:
    """type none: the fibres in still fluid stay where placed (to round-off) and no
    eddy field is written (default off)."""
    case = runs["none"]
    end = END
    files = {p.name for p in (case / end / "lagrangian" / "fiberCloud").iterdir()}
    assert not {"eddyVelocity", "eddyLife", "eddyNumber"} & files
    fine_files = {p.name for p in (runs["fine"] / end / "lagrangian" / "fiberCloud").iterdir()}
    assert {"eddyVelocity", "eddyLife", "eddyNumber"} <= fine_files
    s = read_state(case, end)["tracers"]
    assert float(np.abs(s.velocity).max()) < 1e-12


def test_restart_continues_the_eddies_bitwise(
    runs: dict[str, Path], tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """A restart from the half-way write continues the trajectory of the
    uninterrupted run exactly (the eddy velocity, life and number restored)."""
    full = runs["fine"]
    half = f"{T_END / 2:.6g}"
    end = END
    case = tmp_path / "restart"
    shutil.copytree(full, case, ignore=shutil.ignore_patterns(end, "log.*"))
    set_control(case, startFrom="latestTime")
    run(["fiberIcoFoam"], case, foam_env)
    assert "Restart" in (case / "log.fiberIcoFoam").read_text()
    a = read_state(full, end)["tracers"]
    b = read_state(case, end)["tracers"]
    assert np.array_equal(a.centre, b.centre)
    assert np.array_equal(a.velocity, b.velocity)
    assert half != end


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ("type random;", "stochastic"),
        ("type stochastic; CT -1;", "CT"),
        ("type stochastic; seed -2;", "dispersion.seed"),
        ("type stochastic; Ct 0.3;", "Ct"),
    ],
)
def test_bad_entry_is_a_clean_error(
    entry: str, message: str, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """A bad entry: the error names it (and the valid names), nothing written."""
    case = _dispersion_case(tmp_path, foam_env, "bad", TL, dispersion=entry)
    expect_clean_failure(case, foam_env, message)
    proc = run(["checkFiberCloud"], case, foam_env, check=False)
    assert proc.returncode != 0
    assert message in proc.stdout + proc.stderr


def test_no_turbulence_fields_is_a_clean_error(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """A flow without k and epsilon (the cavity, icoFoam-like): the error names the
    entry dispersion.type; the solver and checkFiberCloud alike."""
    case = _dispersion_case(tmp_path, foam_env, "nok", TL, dispersion="type stochastic;")
    (case / "0" / "k").unlink()
    (case / "0" / "epsilon").unlink()
    msg = "Entry 'dispersion.type' = stochastic of fibre set tracers: needs the turbulence"
    expect_clean_failure(case, foam_env, msg)
    proc = run(["checkFiberCloud"], case, foam_env, check=False)
    assert proc.returncode != 0
    assert msg in proc.stdout + proc.stderr


def test_parallel_equals_serial_bitwise(
    runs: dict[str, Path], tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """np 2 (the box split at x = 0.05 through the cloud: fibres migrate with their
    eddy state) writes the serial run's fibre states exactly (the eddies keyed by
    (seed, set and fibre id, eddy number), not by processor)."""
    from test_parallel_cloud import _decompose, _mpirun

    stoch = f"type stochastic; CT {CT}; seed 3;"
    case = _dispersion_case(tmp_path, foam_env, "par", 2 * TL, dispersion=stoch)
    _decompose(case, foam_env, (2, "simple", 2, 1))
    _mpirun(case, foam_env, 2)
    run(["reconstructPar"], case, foam_env)
    a = read_state(runs["coarse"], END)["tracers"]
    b = read_state(case, END)["tracers"]
    assert np.array_equal(a.centre, b.centre)
    assert np.array_equal(a.velocity, b.velocity)
    # The split goes through the cloud: fibres that changed processor
    x0 = _centres(runs["none"], END)[:, 0]
    x = np.asarray(a.centre[:, 0, 0])
    crossed = int(((x0 < 0.05) != (x < 0.05)).sum())
    assert crossed > 10, crossed


@pytest.mark.parametrize("variant", ["omega", "extrapolated"])
def test_omega_and_scheme_extrapolated(
    variant: str, runs: dict[str, Path], tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """omega instead of epsilon (epsilon = 0.09 k omega, the same T_L): the same
    eddies, so the trajectories of the epsilon run to round-off; scheme extrapolated
    (the eddy mean added at the half-step centres too): the same displacements
    within the tracers' response lag (1e-4 of the rms spread, as between the two
    steps). checkFiberCloud accepts the case and names the fields' source."""
    stoch = f"type stochastic; CT {CT}; seed 3;"
    case = _dispersion_case(tmp_path, foam_env, variant, 2 * TL, dispersion=stoch)
    if variant == "omega":
        (case / "0" / "epsilon").unlink()
        omega = EPS / (0.09 * K)
        (case / "0" / "omega").write_text(SCALAR_FIELD.format(name="omega", t=-1, value=omega))
    else:
        props = case / "constant" / "fiberCloudProperties"
        props.write_text(
            props.read_text().replace("dispersion {", "scheme extrapolated; dispersion {")
        )
    check = run(["checkFiberCloud"], case, foam_env).stdout
    source = "omega (epsilon = 0.09 k omega)" if variant == "omega" else "k and epsilon"
    assert "Dispersion of set tracers: stochastic eddies" in check and source in check
    run(["fiberIcoFoam"], case, foam_env)
    a = _centres(runs["coarse"], END)
    b = _centres(case, END)
    tol = 1e-12 if variant == "omega" else 1e-4 * math.sqrt(_msd_theory(T_END))
    assert float(np.abs(a - b).max()) < tol
    assert float(np.abs(b - _centres(runs["none"], END)).max()) > 1e-3  # did spread
