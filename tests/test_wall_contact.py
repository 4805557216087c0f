"""The wall model ``contact`` (docs/model.md section 11.2) in the solver.

References, by test:
- analytic (Coulomb friction on an inclined plane): a rigid fibre (one segment, 1 mm x
  50 um, cellulose) lies on the wall y = 0 of a box in air at rest, gravity at the angle
  theta to the wall's normal (g tilted, not the mesh), along the fibre's axis. Below the
  friction angle atan(mu_s) (theta = 15 deg, mu_s = 0.5: 26.6 deg) it sticks: its centre
  moves by the elastic deflection of the tangential springs, at most twice that (the
  overshoot of a suddenly loaded spring) and, damped, that within 5 % at the end (the
  plane contact acts at both axis ends: two springs, m_b g sin(theta)/(2 k_t) = 12 nm at
  15 deg). Above it (theta = 35 deg) it slides with kinetic friction mu_k = 0.4 against
  the axial Stokes drag A = 3 pi eta l X^A (X^A of the Cox spheroid, from the
  numpy reference's resistance functions): m dv/dt = m_b g (sin theta - mu_k cos theta)
  - A v, so x(t) = v_T (t - tau (1 - exp(-t/tau))) with v_T = m_b g (sin theta - mu_k cos
  theta)/A = 0.166 m/s and tau = m/A = 0.069 s: over 0.1 s the start (acceleration
  2.41 m/s^2) and the approach to the terminal velocity; within 1 % of the 7.8 mm
  travelled. The fibre crosses face boundaries of the wall (faces of 1 cm) as it slides.
  The sub-step 1e-5 s is below the law's limit T_c/10 = 1.6e-5 s (docs/model.md 12.4,
  m_eff = m/4, k_n = 1 N/m).
- analytic (restitution): a fibre thrown flat and straight at the wall at 0.5 m/s, no
  other force, rebounds at e v_n (the law's restitution e = 0.5, within 3 %; the explicit
  spring's error is O(omega dt), measured 0.459, 0.514, 0.489 at sub-steps of 1e-6,
  5e-7, 2.5e-7 s, 0.4955 at the 1e-7 s used) without spinning; one thrown tilted by
  30 deg (an end first, at the law's step 1e-6 s < T_c/10 = 1.6e-6 s for k_n = 100 N/m)
  keeps every capsule-wall gap above -2 um (4 % of d; the law's overlap
  v sqrt(m_eff/k_n) is 1.3 um) at every written time and every sub-step (the log's
  smallest gap), where the centre rule alone (``rebound``) lets its end through the
  wall by more than 0.1 mm;
- clear errors: bad entries are refused naming the patch entry and the keyword, in the
  solver and checkFiberCloud, with nothing written.
"""

from __future__ import annotations

import math
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from foamfiber._results import read_state, written_times
from foamfiber.reference._resistance import segment_resistance

from cloudcase import (
    copy_tutorial,
    expect_clean_failure,
    fiber_set,
    run,
    set_control,
    write_cloud_properties,
)

pytestmark = pytest.mark.solver

D, L, RHO = 50e-6, 1e-3, 1380.0
RHO_F, NU = 1.2, 1.5e-5
VOLUME = math.pi / 4 * D**2 * L
MASS = RHO * VOLUME
M_B = (RHO - RHO_F) * VOLUME  # buoyant mass
G = 9.81

BOX = """FoamFile { version 2.0; format ascii; class dictionary; object blockMeshDict; }
scale 0.1;
vertices ( (0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) (0 1 1) );
blocks ( hex (0 1 2 3 4 5 6 7) (10 10 10) simpleGrading (1 1 1) );
boundary
(
    floor { type wall; faces ((1 5 4 0)); }
    walls { type wall; faces ((3 7 6 2) (0 4 7 3) (2 6 5 1) (0 3 2 1) (4 5 6 7)); }
);
"""


def _box(root: Path, env: dict[str, str], *, end: str, dt: str, write: str) -> Path:
    """imposedShear's case (air, nu 1.5e-5) on a box of 10^3 cells of 1 cm: the floor
    y = 0 and the other walls."""
    case = copy_tutorial("imposedShear", root)
    (case / "system" / "blockMeshDict").write_text(BOX)
    for field in ("U", "p"):
        p = case / "0" / field
        kind = "fixedValue; value uniform (0 0 0)" if field == "U" else "zeroGradient"
        text = re.sub(
            r"boundaryField\s*\{.*\}",
            "boundaryField\n{\n"
            + "".join(f"    {n} {{ type {kind}; }}\n" for n in ("floor", "walls"))
            + "}\n",
            p.read_text(),
            flags=re.DOTALL,
        )
        p.write_text(text)
    set_control(
        case,
        endTime=end,
        deltaT=dt,
        writeControl="timeStep",
        writeInterval=write,
        writeFormat="ascii",
        writePrecision="17",
    )
    run(["blockMesh"], case, env)
    return case


def _law(kn: float, h0: float, **extra: float) -> str:
    body = " ".join(f"{k} {v:.17g};" for k, v in extra.items())
    return f"type contact; kn {kn:.17g}; range {h0:.17g}; {body}"


# ---------------------------------------------------------------------------------------
# Resting and sliding on an inclined wall

KN, H0, MU_S, MU_K = 1.0, 1e-6, 0.5, 0.4
KT = 2 / 7 * KN


def _incline(root: Path, env: dict[str, str], theta_deg: float, end: str) -> Path:
    case = _box(root, env, end=end, dt="0.01", write="1")
    th = math.radians(theta_deg)
    normal = M_B * G * math.cos(th)
    y0 = D / 2 + H0 - normal / (2 * KN)  # both ends' springs at rest: no bounce
    write_cloud_properties(
        case,
        flow="type linear; U0 (0 0 0); G (0 0 0 0 0 0 0 0 0);",
        time_step="type fixed; deltaT 1e-5; maxSubSteps 2000;",
        extra=f"rhoFluid {RHO_F};\ng ({G * math.sin(th):.17g} {-G * math.cos(th):.17g} 0);\n"
        f"patchInteraction {{ floor {{ {_law(KN, H0, muStatic=MU_S, muKinetic=MU_K)} }} }}\n",
        sets=fiber_set(
            "rod",
            f"segments 1; l {L}; d {D}; rho {RHO}; forces (viscousDrag gravity); "
            "initialVelocity zero; shape straight; direction (1 0 0);",
            f"type points; points ((0.045 {y0:.17g} 0.05));",
        ),
    )
    run(["fiberIcoFoam"], case, env)
    return case


def _track(case: Path) -> tuple[np.ndarray, np.ndarray]:
    """Written times [s] and the fibre's centre [m] at each (T, 3)."""
    times = written_times(case)
    c = np.array([read_state(case, t)["rod"].centre[0, 0] for t in times])
    return np.array([float(t) for t in times]), c


def test_incline_sticks_below_the_friction_angle(tmp_path: Path, foam_env: dict[str, str]) -> None:
    # 15 deg: the load m_b g sin(theta) stays below the static capacity even at the
    # overshoot of the suddenly loaded, lightly damped spring (damping ratio
    # zeta sqrt(k_t/k_n) = 0.11, overshoot 1.7x): tan(15 deg) = 0.27 < 0.5/1.7
    theta = math.radians(15.0)
    assert math.tan(theta) < MU_S / 1.7
    case = _incline(tmp_path / "stick", foam_env, 15.0, end="0.05")
    t, c = _track(case)
    x0 = 0.045
    # two springs in parallel: the plane contact acts at both axis ends
    deflection = M_B * G * math.sin(theta) / (2 * KT)  # 16 nm
    dx = c[:, 0] - x0
    assert np.abs(dx).max() < 2 * deflection, (dx, deflection)
    assert dx[-1] == pytest.approx(deflection, rel=0.05)
    # resting on the wall: the gap is the spring's equilibrium h0 - N/k_n, to 1 %
    gap = c[-1, 1] - D / 2
    assert gap == pytest.approx(H0 - M_B * G * math.cos(theta) / (2 * KN), rel=0.01)
    log = (case / "log.fiberIcoFoam").read_text()
    assert "Wall contacts (100 faces" in log
    assert re.search(r"wall contacts 2 \(sliding 0\)", log)


def test_incline_slides_above_the_friction_angle(tmp_path: Path, foam_env: dict[str, str]) -> None:
    theta = math.radians(35.0)
    assert math.tan(theta) > MU_S
    case = _incline(tmp_path / "slide", foam_env, 35.0, end="0.1")
    t, c = _track(case)
    eta = RHO_F * NU
    a_axial = 3 * math.pi * eta * L * float(segment_resistance(L, D).XA)
    v_t = M_B * G * (math.sin(theta) - MU_K * math.cos(theta)) / a_axial
    tau = MASS / a_axial
    x_exact = v_t * (t - tau * (1 - np.exp(-t / tau)))
    dx = c[:, 0] - 0.045
    assert dx[-1] > 7e-3  # across the face boundary x = 0.05 (faces of 1 cm)
    np.testing.assert_allclose(dx, x_exact, rtol=0, atol=0.01 * x_exact[-1])
    # it stays on the wall (gap within the range), and does not lift or sink
    gaps = c[:, 1] - D / 2
    assert np.all((gaps > 0) & (gaps < H0)), gaps
    log = (case / "log.fiberIcoFoam").read_text()
    assert re.search(r"wall contacts 2 \(sliding 2\)", log)


# ---------------------------------------------------------------------------------------
# Thrown at the wall

KN_T, H0_T, E_T = 100.0, 1e-6, 0.5
V0 = 0.5


def _throw(
    root: Path,
    env: dict[str, str],
    tilt_deg: float,
    rule: str,
    *,
    vx: float = 0.1,
    sub: str = "1e-6",
    y0: float = 0.4e-3,
    end: str = "2e-3",
    flow_dt: str = "1e-4",
) -> Path:
    case = _box(root, env, end=end, dt=flow_dt, write="1")
    tilt = math.radians(tilt_deg)
    write_cloud_properties(
        case,
        flow=f"type linear; U0 ({vx} {-V0} 0); G (0 0 0 0 0 0 0 0 0);",
        time_step=f"type fixed; deltaT {sub}; maxSubSteps 200;",
        extra=f"patchInteraction {{ floor {{ {rule} }} }}\n",
        sets=fiber_set(
            "rod",
            f"segments 1; l {L}; d {D}; rho {RHO}; forces (); initialVelocity fluid; "
            f"shape straight; direction ({math.cos(tilt):.17g} {-math.sin(tilt):.17g} 0);",
            f"type points; points ((0.05 {y0} 0.05));",
        ),
    )
    run(["fiberIcoFoam"], case, env)
    return case


def _floor_gaps(case: Path) -> np.ndarray:
    """Per written time the smallest capsule-floor gap [m]: the lower end's height minus
    d/2 (the floor is the plane y = 0, far from the other walls)."""
    gaps = []
    for t in written_times(case):
        s = read_state(case, t)["rod"]
        c, z = s.centre[0], s.axis[0]
        ends = np.concatenate([c - 0.5 * L * z, c + 0.5 * L * z])
        gaps.append(ends[:, 1].min() - D / 2)
    return np.array(gaps)


def _logged_min_gap(case: Path) -> float:
    log = (case / "log.fiberIcoFoam").read_text()
    gaps = [
        float(m.group(1))
        for m in re.finditer(r"wall contacts \d+ \(sliding \d+\), min gap (\S+) m", log)
    ]
    assert gaps, "the fibre never met the wall"
    return min(gaps)


def test_thrown_flat_rebounds_with_the_restitution(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    # straight down (no tangential velocity: no friction), 0.1 mm above the wall, at
    # sub-steps of 1e-7 s: the explicit spring's restitution error is O(omega dt)
    # (omega = sqrt(k_n/(m/2)) = 2.7e5 1/s), measured 0.459, 0.514, 0.489 at 1e-6,
    # 5e-7, 2.5e-7 s; at 1e-7 s within 3 %
    case = _throw(
        tmp_path / "flat",
        foam_env,
        0.0,
        _law(KN_T, H0_T, restitution=E_T),
        vx=0.0,
        sub="1e-7",
        y0=1e-4,
        end="4e-4",
        flow_dt="2e-5",
    )
    times = written_times(case)
    v = np.array([read_state(case, t)["rod"].velocity[0, 0] for t in times])
    assert v[0, 1] == pytest.approx(-V0, abs=1e-12)
    assert v[-1, 1] == pytest.approx(E_T * V0, rel=0.03), v[-1]
    # a flat impact does not spin the fibre
    w = np.array([read_state(case, t)["rod"].omega[0, 0] for t in times])
    assert np.abs(w).max() < 1e-6
    assert _floor_gaps(case).min() > -2e-6


def test_thrown_tilted_never_crosses_the_wall(tmp_path: Path, foam_env: dict[str, str]) -> None:
    with_contact = _throw(tmp_path / "tilted", foam_env, 30.0, _law(KN_T, H0_T, restitution=E_T))
    gaps = _floor_gaps(with_contact)
    assert gaps.min() > -2e-6, gaps
    assert _logged_min_gap(with_contact) > -2e-6
    # it bounced: moving away from the wall at the end, and spinning
    end = read_state(with_contact, written_times(with_contact)[-1])["rod"]
    assert end.velocity[0, 0, 1] > 0
    # the centre rule alone lets the lower end through the wall
    centre_rule = _throw(tmp_path / "centre", foam_env, 30.0, "type rebound; e 0.5;")
    assert _floor_gaps(centre_rule).min() < -1e-4


# ---------------------------------------------------------------------------------------
# Bad input


@pytest.mark.parametrize(
    ("rule", "extra", "message"),
    [
        ("type contact; range 1e-6;", "", "Entry 'kn' of patchInteraction.floor (type contact)"),
        (
            "type contact; kn 1; muStatic 0.2; muKinetic 0.3;",
            "",
            "Entry 'muKinetic' of patchInteraction.floor (type contact)",
        ),
        ("type contact; kn 1; restitution 0.05;", "", "exp(-2)"),
        ("type contact; kn 1; stiffness 2;", "", "stiffness"),
        ("type contact;", "contacts { type none; kn -1; }\n", "from contacts"),
    ],
)
def test_bad_entries_are_refused(
    rule: str, extra: str, message: str, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    case = _box(tmp_path / "bad", foam_env, end="1e-3", dt="1e-4", write="10")
    write_cloud_properties(
        case,
        flow="type linear; U0 (0 0 0); G (0 0 0 0 0 0 0 0 0);",
        extra=f"{extra}patchInteraction {{ floor {{ {rule} }} }}\n",
        sets=fiber_set(
            "rod",
            "segments 1; forces (viscousDrag); shape straight; direction (1 0 0);",
            "type points; points ((0.05 0.05 0.05));",
        ),
    )
    expect_clean_failure(case, foam_env, message)
    proc = run(["checkFiberCloud"], case, foam_env, check=False)
    assert proc.returncode != 0 and message in proc.stdout + proc.stderr


def test_kn_from_contacts_is_taken(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """The patch's law defaults to the cloud's contacts entries (here kn)."""
    case = _box(tmp_path / "inherit", foam_env, end="1e-3", dt="1e-4", write="10")
    write_cloud_properties(
        case,
        flow="type linear; U0 (0 0 0); G (0 0 0 0 0 0 0 0 0);",
        extra="contacts { type none; kn 3.5; }\npatchInteraction { floor { type contact; } }\n",
        sets=fiber_set(
            "rod",
            "segments 1; forces (viscousDrag); shape straight; direction (1 0 0);",
            "type points; points ((0.05 0.05 0.05));",
        ),
    )
    proc = run(["fiberIcoFoam"], case, foam_env)
    assert "floor (kn 3.5 N/m" in proc.stdout


def test_parallel_is_refused(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """Serial only so far: a decomposed run stops at start naming the entry, writing no
    time folder (a segment near a processor boundary may touch the neighbour's faces)."""
    from test_parallel import DECOMPOSE, MPIRUN

    case = _box(tmp_path / "par", foam_env, end="1e-3", dt="1e-4", write="10")
    write_cloud_properties(
        case,
        flow="type linear; U0 (0 0 0); G (0 0 0 0 0 0 0 0 0);",
        extra=f"patchInteraction {{ floor {{ {_law(1.0, 1e-6)} }} }}\n",
        sets=fiber_set(
            "rod",
            "segments 1; forces (viscousDrag); shape straight; direction (1 0 0);",
            "type points; points ((0.05 0.05 0.05));",
        ),
    )
    (case / "system" / "decomposeParDict").write_text(
        DECOMPOSE.format(n=2, method="simple", nx=2, ny=1)
    )
    run(["decomposePar", "-force"], case, foam_env)
    proc = subprocess.run(
        [*MPIRUN, "-np", "2", "fiberIcoFoam", "-parallel", "-case", str(case)],
        env=foam_env,
        capture_output=True,
        text=True,
        timeout=90,
        check=False,
    )
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0, out[-2000:]
    assert "Entry 'patchInteraction': the wall model contact runs in serial only" in out
    for proc_dir in ("processor0", "processor1"):
        assert sorted(p.name for p in (case / proc_dir).iterdir()) == ["0", "constant"]


def _drop(root: Path, env: dict[str, str], *, contacts: bool) -> Path:
    case = _box(root, env, end="0.1", dt="0.01", write="1")
    y0 = D / 2 + 2e-4
    write_cloud_properties(
        case,
        flow="type linear; U0 (0 0 0); G (0 0 0 0 0 0 0 0 0);",
        time_step="type fixed; deltaT 1e-5; maxSubSteps 2000;",
        extra=f"rhoFluid {RHO_F};\ng (0 {-G} 0);\n"
        f"patchInteraction {{ floor {{ {_law(KN, H0, muStatic=MU_S, muKinetic=MU_K)} }} }}\n"
        + ("contacts { type frictional; kn 1; range 1e-6; }\n" if contacts else ""),
        sets=fiber_set(
            "chain",
            f"segments 3; l {L}; d {D}; rho {RHO}; forces (viscousDrag gravity); "
            "initialVelocity zero; shape straight; direction (1 0 0);",
            f"type points; points ((0.03 {y0} 0.03));",
        )
        + fiber_set(
            "rod",
            f"segments 1; l {L}; d {D}; rho {RHO}; forces (viscousDrag gravity); "
            "initialVelocity zero; shape straight; direction (0 0 1);",
            f"type points; points ((0.06 {y0} 0.06));",
        ),
    )
    run(["fiberIcoFoam"], case, env)
    return case


def test_chains_of_two_sets_come_to_rest_on_the_wall(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """Two sets, a free chain of 3 segments and a single segment (the cloud's gathered
    segments of several sets and fibres of several segments), dropped flat from 0.2 mm in
    air onto the floor (gravity -y): no capsule crosses the wall by more than 2 um at any
    written time or sub-step (the undamped estimate of the depth below the range at the
    0.063 m/s impact, v sqrt((m/2)/k_n) - h0, is 1.3 um; the log's smallest gap is
    -0.43 um), all 4 segments touch it at both ends (8 contacts), and at rest every
    segment carries its own buoyant weight on its two end springs (a uniform straight
    chain has no joint force): the gap h0 - m_b g/(2 k_n) of each, within 1 %. With the
    segment contacts selected too (the fibres far apart: no segment contact) the loads
    are summed in the same interaction phase and every written centre is the same to the
    bit."""
    case = _drop(tmp_path / "walls", foam_env, contacts=False)
    times = written_times(case)
    rest = H0 - M_B * G / (2 * KN)
    for name, n in (("chain", 3), ("rod", 1)):
        for t in times:
            s = read_state(case, t)[name]
            c, z = s.centre[0], s.axis[0]
            ends = np.concatenate([c - 0.5 * L * z, c + 0.5 * L * z])
            assert ends[:, 1].min() - D / 2 > -2e-6, (name, t)
        final = read_state(case, times[-1])[name]
        assert final.centre.shape[1] == n
        np.testing.assert_allclose(final.centre[0, :, 1] - D / 2, rest, rtol=0.01)
    assert _logged_min_gap(case) > -2e-6
    log = (case / "log.fiberIcoFoam").read_text()
    assert re.findall(r"wall contacts (\d+) \(sliding", log)[-1] == "8"

    both = _drop(tmp_path / "both", foam_env, contacts=True)
    assert "Contacts: frictional" in (both / "log.fiberIcoFoam").read_text()
    assert written_times(both) == times
    for t in times:
        for name in ("chain", "rod"):
            np.testing.assert_array_equal(
                read_state(both, t)[name].centre, read_state(case, t)[name].centre
            )


def test_a_centre_that_still_crosses_is_put_back_and_stopped(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """The safety rule (docs/model.md 11.2): with a spring far too soft for the impact
    (k_n = 1e-6 N/m: the overlap v sqrt(m/k_n) would be 20 mm) the segment centre crosses
    the wall; the fibre is put back where it was before that step and its velocity towards
    the wall removed (counted rebound), the tangential velocity kept: its centre never
    leaves the domain and it ends moving along the wall."""
    case = _throw(tmp_path / "soft", foam_env, 0.0, _law(1e-6, 0.0, muStatic=0.0), vx=0.1)
    times = written_times(case)
    ys = np.array([read_state(case, t)["rod"].centre[0, 0, 1] for t in times])
    assert np.all(ys > 0), ys
    v = read_state(case, times[-1])["rod"].velocity[0, 0]
    # before the crossing the soft spring barely slowed it; after it, v_n = 0 (the
    # soft spring's push since then is below 1e-3 m/s), v_t = 0.1 kept
    assert abs(v[1]) < 1e-3, v
    assert v[0] == pytest.approx(0.1, abs=1e-9)
    log = (case / "log.fiberIcoFoam").read_text()
    assert re.search(r"patches of set rod: floor rebound 1\b", log), log[-2000:]
