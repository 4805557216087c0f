"""Contacts of random placements in the cloud (docs/model.md section 12.7).

References, by test:
- Onsager counts (analytical, with an exact edge correction evaluated by Monte Carlo
  with the numpy reference): F capsules of cylinder length L and diameter d (1-segment
  fibres), centres uniform and independent in a box of sides B_k (volume V), axes
  isotropic and independent (``placement box; orientation random;``). The number of
  others one overlaps has the expectation
  ``(F - 1)/V int f(s) prod_k (1 - |s_k|/B_k) ds`` exactly, where ``f(s)`` is the
  probability over the two orientations that capsules with centres s apart overlap
  (``int int 1_box(x) 1_box(x + s) dx = prod_k (B_k - |s_k|)``), and
  ``int f(s) ds = <V_ex> = (pi/2) d L^2 + 2 pi d^2 L + (4 pi/3) d^3`` (Onsager 1949,
  docs/model.md 12.2). So the expectation is ``(F - 1) <V_ex>/V c_edge`` with
  ``c_edge`` the mean of ``prod_k (1 - |s_k|/B_k)`` over the excluded volume, drawn
  here with numpy (pairs at s uniform in the ball of radius L + d, isotropic axes,
  kept where the numpy reference's segment_distance is below d; the same draws
  check ``<V_ex>`` itself). The box is 12 L wide, c_edge about 0.94: without the
  correction the check fails. The cloud's log gives the mean over the fibres of the
  contacts with other fibres (``contacts { type frictional; range 0; }``, counted at
  the placement, before the first step moves anything). Its standard error: the sum
  of the counts is twice the number P of overlapping pairs; ``var P = E P + F
  var_x(m(x))`` (pairs sharing a fibre are correlated only through the spread of the
  expected count m(x) between fibres near the faces and the others), so ``SE =
  sqrt((2 m + 4 var_x(m(x)))/F)`` for the mean m, with ``var_x(m(x)) = (index - 1) m``
  from the logged variance/mean ``index``; the check is within 5 SE (with the Monte
  Carlo error of c_edge added). The index is 1 for Poisson plus ``var_x(m(x))/m`` (a
  few %): checked within [0.95, 1.15]. Measured (20 seeds other than the test's, L/d
  = 10): mean 1.9390 +- 0.0034 against 1.9365, the seed-to-seed scatter 0.0150
  against this SE of 0.0143.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from foamfiber._results import FiberSetState, read_state
from foamfiber.reference import (
    capsule_excluded_volume,
    contacts_brute_force,
    segment_distance,
)

from cloudcase import HEADER, copy_tutorial, expect_clean_failure, initial_state, run, set_control

pytestmark = pytest.mark.solver


def _props(sets: str, contacts: str, *, time_step: str = "type flow;") -> str:
    return (
        HEADER
        + f"""
rhoFluid 1000;
flow {{ type linear; U0 (0 0 0); G (0 0 0  0 0 0  0 0 0); }}
timeStep {{ {time_step} }}
wallInteraction stick;
{contacts}
fiberSets
{{
{sets}
}}
"""
    )


def _case(tmp: Path, name: str, props: str, env: dict[str, str], **control: str) -> Path:
    """imposedShear's 0.1 m box (10^3 cells), fluid at rest."""
    case = copy_tutorial("imposedShear", tmp / name)
    set_control(case, **control)
    (case / "constant" / "fiberCloudProperties").write_text(props)
    run(["blockMesh"], case, env)
    return case


# Onsager: 20000 rods at a mean of about 2 contacts each, L/d = 10 (13 mm cube) and
# L/d = 5 (9 mm cube; the drag law needs l/d >= 4.65)
ONSAGER = [(1e-3, 1e-4, 20000, 0.013), (5e-4, 1e-4, 20000, 0.009)]


def _edge_factor(
    length: float, d: float, box: np.ndarray, n: int, seed: int
) -> tuple[float, float, float, float]:
    """Monte Carlo over pairs at s uniform in the ball of radius L + d, isotropic axes:
    (<V_ex> estimate, its SE, c_edge, its SE)."""
    rng = np.random.default_rng(seed)
    radius = length + d

    def unit(k: int) -> np.ndarray:
        v = rng.normal(size=(k, 3))
        out: np.ndarray = v / np.linalg.norm(v, axis=1, keepdims=True)
        return out

    s = unit(n) * radius * rng.random(n)[:, None] ** (1 / 3)
    p, q = unit(n) * length / 2, unit(n) * length / 2
    hit = segment_distance(-p, p, s - q, s + q) < d
    v_ball = 4 / 3 * math.pi * radius**3
    frac = hit.mean()
    g = np.prod(1 - np.abs(s[hit]) / box, axis=1)
    return (
        v_ball * frac,
        v_ball * math.sqrt(frac * (1 - frac) / n),
        float(g.mean()),
        float(g.std() / math.sqrt(hit.sum())),
    )


@pytest.mark.parametrize(("length", "d", "count", "side"), ONSAGER)
def test_onsager_contact_counts_of_a_random_placement(
    tmp_path: Path, foam_env: dict[str, str], length: float, d: float, count: int, side: float
) -> None:
    lo = 0.05 - side / 2
    hi = 0.05 + side / 2
    sets = f"""
    rods
    {{
        segments 1; d {d:g}; l {length:g}; rho 1380; forces (viscousDrag);
        shape straight; direction (1 0 0);
        placement
        {{
            type box; count {count}; seed 5; orientation random;
            min ({lo:.9g} {lo:.9g} {lo:.9g}); max ({hi:.9g} {hi:.9g} {hi:.9g});
        }}
    }}"""
    contacts = "contacts { type frictional; kn 1e-9; range 0; }"
    case = _case(
        tmp_path,
        "onsager",
        _props(sets, contacts),
        foam_env,
        endTime="1e-3",
        deltaT="1e-3",
        writeInterval="1",
    )
    run(["fiberIcoFoam"], case, foam_env)
    log = (case / "log.fiberIcoFoam").read_text()
    m = re.search(r"; rods: (\S+) per fibre, variance/mean (\S+)", log)
    assert m, log[-2000:]
    mean, index = float(m.group(1)), float(m.group(2))

    vex = capsule_excluded_volume(length, d)
    box = np.full(3, side)
    vex_mc, vex_se, edge, edge_se = _edge_factor(length, d, box, 400_000, 11)
    assert abs(vex_mc - vex) < 5 * vex_se, (vex_mc, vex, vex_se)
    want = (count - 1) * vex / side**3 * edge
    spread = max(index - 1, 0.0) * want  # var_x(m(x))
    se = math.hypot(math.sqrt((2 * want + 4 * spread) / count), want * edge_se / edge)
    print(mean, want, se, edge, index)
    assert abs(mean - want) < 5 * se, (mean, want, se, edge)
    # without the edge correction the check fails (the correction is > 5 SE)
    assert abs(mean - want / edge) > 5 * se
    assert 0.95 < index < 1.15, index


# Dense pack: 200 rods of l = 1 mm, d = 0.1 mm (m = rho pi d^2 l/4 = 1.08e-8 kg) with
# centres in a 2.2 mm cube (capsule volume 16 % of it; about 4 overlaps per rod), in a
# fluid at rest of mu = rho nu = 1000 x 1.5e-5 = 0.015 Pa s
D_P, L_P, F_P, B_P = 1e-4, 1e-3, 200, 2.2e-3
KN = 0.1


def _pack_state(case: Path, time: str, env: dict[str, str]) -> FiberSetState:
    if time == "initial":
        return initial_state(case, env)["pack"]
    return read_state(case, time)["pack"]


def _gaps(s: FiberSetState) -> np.ndarray:
    """The capsule gaps of every pair of segments that may touch (of different fibres,
    or of one fibre at least two apart) [m] (numpy brute force)."""
    nf, ns = s.axis.shape[:2]
    r, z = s.centre.reshape(-1, 3), s.axis.reshape(-1, 3)
    fibre, index = np.repeat(np.arange(nf), ns), np.tile(np.arange(ns), nf)
    _, gaps = contacts_brute_force(r, z, np.tile(s.length, nf), np.tile(s.d, nf), fibre, index, 1.0)
    assert len(gaps) == len(r) * (len(r) - 1) // 2 - nf * (ns - 1)
    return gaps


def _kinetic_energy(s: FiberSetState) -> float:
    """Translational plus rotational kinetic energy of the segments [J] (a segment's
    mass rho pi d^2 l/4, its moment of inertia about a diameter m l^2/12)."""
    m = (1380 * math.pi * s.d**2 * s.length / 4)[None, :]
    v, w, z = s.velocity, s.omega, s.axis
    w_perp = w - np.einsum("fij,fij->fi", w, z)[..., None] * z
    inertia = m * s.length[None, :] ** 2 / 12
    return float(
        0.5 * (m * (v**2).sum(axis=2)).sum() + 0.5 * (inertia * (w_perp**2).sum(axis=2)).sum()
    )


def _pack_case(
    tmp: Path,
    name: str,
    env: dict[str, str],
    time_step: str,
    contacts: str = "",
    *,
    segments: int = 1,
    length: float = L_P,
) -> Path:
    lo, hi = 0.05 - B_P / 2, 0.05 + B_P / 2
    sets = f"""
    pack
    {{
        segments {segments}; d {D_P:g}; l {length:g}; rho 1380; forces (viscousDrag);
        shape straight; direction (1 0 0);
        placement
        {{
            type box; count {F_P}; seed 9; orientation random;
            min ({lo:.9g} {lo:.9g} {lo:.9g}); max ({hi:.9g} {hi:.9g} {hi:.9g});
        }}
    }}"""
    contacts = (
        contacts
        or f"""contacts
{{
    type frictional; kn {KN:g}; range 0; restitution 0.5; muStatic 0.3; muKinetic 0.2;
}}"""
    )
    return _case(
        tmp,
        name,
        _props(sets, contacts, time_step=time_step),
        env,
        endTime="0.03",
        deltaT="1e-3",
        writeInterval="0.005",
        writePrecision="17",
    )


def _check_relaxed(case: Path, env: dict[str, str]) -> None:
    """The written states of a pack's run: finite, none lost, gaps >= -1 % of d at the
    end, the kinetic energy decayed."""
    times = ["0.005", "0.01", "0.015", "0.02", "0.025", "0.03"]
    states = [_pack_state(case, t, env) for t in times]
    energy = np.array([_kinetic_energy(s) for s in states])
    end = states[-1]
    print(energy, [_gaps(s).min() for s in states])
    assert all(np.isfinite(s.centre).all() and np.isfinite(s.velocity).all() for s in states)
    assert len(end.fiber_id) == F_P and not end.status.any()
    assert end.n_removed == 0 and end.n_escaped == 0
    # the pack spread, but stayed well inside the 0.1 m box
    c = end.centre
    assert np.abs(c - 0.05).max() < 0.01, np.abs(c - 0.05).max()
    assert _gaps(end).min() > -0.01 * D_P, _gaps(end).min()
    # the log's smallest gap over the sub-steps of the last flow step
    log = (case / "log.fiberIcoFoam").read_text()
    last = re.findall(r"fiberCloud: contacts (\d+) \(sliding \d+\), min gap (\S+)", log)[-1]
    assert last[1] == "-" or float(last[1]) > -0.01 * D_P, last
    # the kinetic energy decays: at the end below 1e-4 of its largest written value
    assert energy[-1] < 1e-4 * energy.max(), energy


def test_dense_random_pack_relaxes(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """Tolerance from the law: at rest no force but the contacts acts (no gravity, fluid
    at rest), so the static overlap is zero; a rod still moving at v against a
    neighbour overlaps by the drag it carries over k_n, zeta v/k_n, with zeta about
    3 pi mu l/ln(l/d) = 6e-5 N s/m: 6e-8 m (0.06 % of d) at 0.1 mm/s. The check is
    gaps >= -1 % of d (1 um) at the end, where the start overlaps by up to half of d.
    Sub-steps of 5e-5 s, below the explicit law's limit T_c/10 = 0.2 pi sqrt(m/8/kn) =
    7.3e-5 s."""
    case = _pack_case(tmp_path, "pack", foam_env, "type fixed; deltaT 5e-5;")
    s0 = _pack_state(case, "initial", foam_env)
    g0 = _gaps(s0)
    assert (g0 < 0).sum() > 200 and g0.min() < -0.3 * D_P, ((g0 < 0).sum(), g0.min())
    run(["fiberIcoFoam"], case, foam_env)
    _check_relaxed(case, foam_env)


def _contact_limit() -> float:
    """T_c/10 = (2 pi/10) sqrt(m_eff/k_n), m_eff = m/8 (docs/model.md 12.4) [s], for the
    pack's rods: m = rho pi d^2 l/4."""
    m = 1380 * math.pi * D_P**2 * L_P / 4
    return 0.2 * math.pi * math.sqrt(m / 8 / KN)


@pytest.mark.parametrize(("factor", "entry"), [(1.0, ""), (0.5, "factor 0.5;")])
def test_contact_time_step_sets_the_sub_steps(
    tmp_path: Path, foam_env: dict[str, str], factor: float, entry: str
) -> None:
    """``timeStep { type contact; }``: sub-steps of factor x T_c/10 (analytical, 12.4:
    7.31e-5 s, so 14 sub-steps of the 1 ms flow step at factor 1, 28 at 0.5), no
    warning of the step limit, and the pack of test_dense_random_pack_relaxes
    relaxes the same way."""
    case = _pack_case(tmp_path, "auto", foam_env, f"type contact; {entry}")
    run(["fiberIcoFoam"], case, foam_env)
    log = (case / "log.fiberIcoFoam").read_text()
    n = math.ceil(1e-3 / (factor * _contact_limit()))
    assert n == (14 if factor == 1 else 28)
    steps = re.findall(r"fibre step \S+ s \((\d+) x (\S+) s", log)
    assert steps and all(int(k) == n for k, _ in steps), (n, steps[:3])
    assert abs(float(steps[0][1]) - 1e-3 / n) < 1e-9 * 1e-3 / n
    assert "step limit T_c/10" not in log
    _check_relaxed(case, foam_env)


@pytest.mark.parametrize(
    ("time_step", "contacts", "message"),
    [
        ("type contact;", "contacts { type none; }", "needs contacts"),
        ("type contact;", "", "needs contacts"),
        ("type contact; factor 2;", None, "factor in (0, 1]"),
    ],
)
def test_contact_time_step_bad_input(
    tmp_path: Path, foam_env: dict[str, str], time_step: str, contacts: str | None, message: str
) -> None:
    case = _pack_case(tmp_path, "bad", foam_env, time_step, contacts or "")
    if contacts == "":
        props = case / "constant" / "fiberCloudProperties"
        props.write_text(re.sub(r"contacts\s*\{[^}]*\}", "", props.read_text()))
    proc = run(["checkFiberCloud"], case, foam_env, check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and message in out and "timeStep" in out, out[-2000:]
    expect_clean_failure(case, foam_env, message, time_step)


def test_dense_pack_of_jointed_fibres_relaxes(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """As test_dense_random_pack_relaxes for 200 chains of 3 free-jointed segments (l =
    0.5 mm, d = 0.1 mm; about 800 overlapping pairs at the start, the deepest near d),
    with timeStep type contact: the joints transmit forces, so a tangle can keep a
    small prestress (overlaps balanced by joint forces) that decays slowly; the
    tolerance is the same 1 % of d, reached with margin (3e-8 m at 0.03 s), the joints
    stay closed (the log's max joint gap below 1e-9 l)."""
    case = _pack_case(tmp_path, "chains", foam_env, "type contact;", segments=3, length=5e-4)
    g0 = _gaps(_pack_state(case, "initial", foam_env))
    assert (g0 < 0).sum() > 500 and g0.min() < -0.5 * D_P, ((g0 < 0).sum(), g0.min())
    run(["fiberIcoFoam"], case, foam_env)
    _check_relaxed(case, foam_env)
    log = (case / "log.fiberIcoFoam").read_text()
    joint = [float(x) for x in re.findall(r"max joint gap (\S+) l", log)]
    assert joint and max(joint) < 1e-9, max(joint)
