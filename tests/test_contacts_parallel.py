"""Contacts under domain decomposition equal the serial run (issue 21, docs/model.md 12.9).

Reference: the serial run of the same case. In a linear flow the fibre step's arithmetic
is the serial one, and the contact forces of a segment are summed in the order of the
pairs' global keys whatever processor computes them (a pair of segments owned by two
processors is computed by both, from the same copies: the referred segments), so the
reconstructed states are asserted **bitwise** equal to the serial ones at every written
time (``test_parallel_cloud._check_parallel``: ids, status, counters and every
per-segment field), at np 2, 3 and 4 (simple 2x1, hierarchical 3x1, simple 2x2: cuts at
x = 0.05, and at y = 0.05 for np 4, through the cluster of fibres).

The scene: 60 fibres of three 1 mm segments, d = 0.2 mm (heavy: their response time is
about 0.2 s, so they keep their velocities and collide), placed at random in an 8 mm cube
(overlaps allowed: the placement's overlaps push apart), drifting in
u = (-1 + 10 y) e_x from x = 0.06 to 0.03 across the cuts, with frictional, cohesive
contacts (kn 0.01 N/m, range 50 um, cohesion 2e-7 N, mu 0.5/0.4: colliding fibres stay
together, as in a floc, so that contacts live across migrations; the law's step limit
T_c/10 = 0.46 ms for these segments, the fibre step 0.1 ms). Asserted, so that the
equality is not empty: the serial run has contacts (8 open at once for most of it), some
sliding; the parallel runs have referred segments (pairs across processors) and fibres
whose owner changes. The friction history migrates with the fibres: with the call of
``migrateHistory`` taken out, the runs differ from the serial one by 1.9e-6 (np 2, np 4)
and 1.1e-8 (np 3) relative in the centres (measured when the test was written).
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest
from test_parallel_cloud import (
    HIER3,
    SIMPLE2,
    SIMPLE4,
    _box,
    _check_parallel,
    _compare,
    _decompose,
    _mpirun,
    _owner_changes,
    _run_parallel,
    _run_serial,
)

from foamfiber._results import written_times

from cloudcase import fiber_set, run, set_control, write_cloud_properties

pytestmark = pytest.mark.solver

CONTACTS = """
contacts
{
    type        frictional;
    kn          0.01;
    range       50e-6;
    restitution 0.5;
    muStatic    0.5;
    muKinetic   0.4;
    cohesion    2e-7;
}
"""

SETS = fiber_set(
    "a",
    "segments 3; d 0.2e-3; shape straight; direction (1 0 0);",
    "type box; count 30; min (0.056 0.046 0.046); max (0.064 0.054 0.054); seed 11;",
) + fiber_set(
    "b",
    "segments 3; d 0.2e-3; shape straight; direction (0 1 1);",
    "type box; count 30; min (0.056 0.046 0.046); max (0.064 0.054 0.054); seed 12;",
)


def _log_totals(log: str) -> tuple[int, int, int]:
    """Over a run's log: the most contacts and the most sliding ones of a flow step, and
    the most referred segments (0 in serial)."""
    n = s = r = 0
    for m in re.finditer(
        r"fiberCloud: contacts (\d+) \(sliding (\d+)\), min gap (?:\S+ m|- \(no contact\))"
        r"(?:, referred segments (\d+))?",
        log,
    ):
        n, s = max(n, int(m.group(1))), max(s, int(m.group(2)))
        r = max(r, int(m.group(3) or 0))
    return n, s, r


@pytest.fixture(scope="module")
def contacts_shear(
    tmp_path_factory: pytest.TempPathFactory, foam_env: dict[str, str]
) -> tuple[Path, tuple[Path, str]]:
    root = tmp_path_factory.mktemp("contacts_shear")
    template = _box(root / "template", foam_env, outlet=False)
    set_control(template, endTime="0.06", writeInterval="0.005")
    write_cloud_properties(
        template,
        flow="type linear; U0 (-1.0 0 0); G (0 10 0 0 0 0 0 0 0);",
        sets=SETS,
        extra=CONTACTS,
        time_step="type fixed; deltaT 1e-4; maxSubSteps 100;",
    )
    serial = _run_serial(template, root / "serial", foam_env)
    n, s, _ = _log_totals(serial[1])
    assert n >= 5 and 0 < s < n, f"serial run: most contacts {n}, sliding {s}"
    return template, serial


@pytest.mark.parametrize("decomposition", [SIMPLE2, HIER3, SIMPLE4], ids=["np2", "np3", "np4"])
def test_contacts_equal_serial(
    contacts_shear: tuple[Path, tuple[Path, str]],
    tmp_path: Path,
    foam_env: dict[str, str],
    decomposition: tuple[int, str, int, int],
) -> None:
    template, serial = contacts_shear
    par = _run_parallel(template, tmp_path / "par", foam_env, decomposition)
    label = f"contacts np {decomposition[0]}"
    _check_parallel(serial, par, label, vtk=False, bitwise=True)
    # the contact log lines: the same contacts and sliding as in serial, and
    # pairs across the processors
    assert _log_totals(par[1])[:2] == _log_totals(serial[1])[:2], label
    assert _log_totals(par[1])[2] > 0, f"{label}: no referred segments"
    assert _owner_changes(par[0]) > 0, f"{label}: no fibre changed processor"


def test_parallel_restart_keeps_the_friction_history(
    contacts_shear: tuple[Path, tuple[Path, str]],
    tmp_path: Path,
    foam_env: dict[str, str],
) -> None:
    """np 2 to t = 0.03 s, then restarted at np 2 from the processors' folders of that
    time to the end: equal to the serial run bitwise at every later time (the friction
    history of each processor's fibres is read back, docs/model.md 12.6, with pairs across
    processors kept once on each side). Reference: the serial run."""
    template, serial = contacts_shear
    case = shutil.copytree(template, tmp_path / "case")
    set_control(case, endTime="0.03")
    _decompose(case, foam_env, SIMPLE2)
    _mpirun(case, foam_env, 2)
    set_control(case, endTime="0.06", startFrom="latestTime")
    log = _mpirun(case, foam_env, 2)
    m = re.search(r"Restart: read the friction history of (\d+) contacts", log)
    assert m and int(m[1]) > 0, "the restart read no friction history"
    run(["reconstructPar", "-newTimes"], case, foam_env)
    later = [t for t in written_times(serial[0]) if float(t) > 0.03]
    assert later
    worst = _compare(serial[0], case, "contacts np 2 restart", later)
    assert worst == 0, f"restart: {worst:.3g} relative, not bitwise"
