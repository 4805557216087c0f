"""``foamfiber reference`` against fiberIcoFoam on the imposedShear tutorial.

Reference: fiberIcoFoam itself, run on the same case (the tutorial shortened
to 200 flow steps of 1 ms, written every 50 steps). Both implement
docs/model.md, the numpy one (foamfiber.reference) with every option read from
the case files, from the solver's initial state (checkFiberCloud
-writeInitialState), so the fibre positions must agree to round-off: 1e-9
relative asserted (measured 4e-13 at worst), with the same fibres present, stuck or removed at every
written time. The variants cover the tutorial as it is (walls: stick) and
rebound, removal, fixed fibre sub-steps, gravity, thin-rod inertia, the
thesis scheme and the Tikhonov solver.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import foamfiber as ff

pytestmark = pytest.mark.solver

ROOT = Path(__file__).resolve().parents[1]

SHORT = {
    "controlDict.endTime": 0.2,
    "controlDict.deltaT": 1e-3,
    "controlDict.writeInterval": 0.05,
}

VARIANTS: dict[str, dict[str, object]] = {
    "tutorial": {},
    "rebound in 10y": {"flow.G": "(0 10 0 0 0 0 0 0 0)", "wallInteraction": "rebound"},
    "remove, sub-steps, gravity": {
        "wallInteraction": "remove",
        "timeStep": "{ type fixed; deltaT 4e-4; }",
        "g": "(0 -9.81 0)",
        "fiberDefaults.forces": "(viscousDrag dynamicDrag strainTorque gravity)",
        "fiberDefaults.initialVelocity": "zero",
        "flow.G": "(0 10 0 10 0 0 0 0 0)",
    },
    "stick, thinRod, thesis, tikhonov": {
        "flow.G": "(0 10 0 0 0 0 0 0 0)",
        "fiberDefaults.rotationalInertia": "thinRod",
        "fiberSets.zigzag.scheme": "thesis",
        "fiberSets.vertical.solver": "tikhonov",
        "fiberSets.vertical.tikhonovAlpha": 1e-10,
    },
}


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_reference_equals_solver(variant: str, tmp_path: Path, foam_env: dict[str, str]) -> None:
    case = ff.new_case("imposedShear", tmp_path / "shear")
    ff.set_parameters(case, {**SHORT, **VARIANTS[variant]})
    ff.run_case(case, env=foam_env, progress=False)
    solver = ff.read_results(case)
    # the start state is the solver's (checkFiberCloud -writeInitialState), the steps,
    # walls and writes the reference's
    reference = ff.run_reference(case)
    if variant == "tutorial":  # the command line, as a user runs it, prints the comparison
        proc = subprocess.run(
            [sys.executable, "-m", "foamfiber._cli", "reference", str(case), "--no-progress"],
            capture_output=True,
            text=True,
            check=False,
        )
        assert proc.returncode == 0, proc.stderr
        lines = proc.stdout.splitlines()
        assert [ln.split(":")[0] for ln in lines] == [s.name for s in solver]
        for ln in lines:
            assert "4 write times, largest difference to the solver's centres" in ln, ln
            assert float(ln.split()[-2]) < 1e-12, ln  # [m]; centres ~0.05 m
    assert reference.time_names == solver.time_names == ("0.05", "0.1", "0.15", "0.2")
    moved = 0.0
    for s in solver:
        r = reference[s.name]
        np.testing.assert_array_equal(r.fiber_id, s.fiber_id)
        np.testing.assert_array_equal(r.present, s.present, err_msg=f"{s.name}: fibres present")
        np.testing.assert_array_equal(r.status, s.status, err_msg=f"{s.name}: status")
        m = s.present
        scale = np.abs(s.centre[m]).max()
        err = np.abs(r.centre[m] - s.centre[m]).max() / scale
        assert err < 1e-9, f"{variant}, {s.name}: positions differ by {err:.3g} (relative)"
        err_z = np.abs(r.axis[m] - s.axis[m]).max()
        assert err_z < 1e-9, f"{variant}, {s.name}: axes differ by {err_z:.3g}"
        both = m[0] & m[-1]
        if both.any():
            moved = max(moved, float(np.abs(s.centre[-1, both] - s.centre[0, both]).max()))
    assert moved > 1e-3, "the fibres did not move: not a comparison of trajectories"


def test_reference_refuses_injection(tmp_path: Path) -> None:
    """The numpy reference models the fibres placed at the start only: a set with
    continuous injection is refused, naming the entry, before anything runs (a
    reference without the injected fibres would be compared with a run that has
    them)."""
    from cloudcase import copy_tutorial

    case = copy_tutorial("imposedShear", tmp_path)
    props = case / "constant" / "fiberCloudProperties"
    text = props.read_text()
    i = text.index("placement")
    props.write_text(
        text[:i] + "injection { type patch; patch inlet; rate 10; }\n        " + text[i:]
    )
    with pytest.raises(ValueError, match=r"fiberSets\.\w+\.injection: the reference does not"):
        ff.run_reference(case)
