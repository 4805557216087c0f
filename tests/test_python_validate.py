"""One table of bad (and borderline good) inputs through ``foamfiber validate`` and the solver.

Reference: fiberIcoFoam itself. Every row is fed, on a meshed copy of a small
case, once through the command line ``foamfiber validate`` (which asks
``checkFiberCloud``, I1 of issue 12) and once through ``fiberIcoFoam`` (two
flow steps); both must give the same verdict: accepted by both (exit 0), or
refused by both (exit non-zero) with the same message (the checker's one-line
message, flattened, is in the solver's FOAM FATAL error). Where the issue or
the project brief fixes the verdict (issue 12's "why" list, the rules of
``tests/test_check.py``), the row says so and that is asserted too: ``OK``, or
the entry path the message must name.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from foamlib import FoamFile

import foamfiber as ff
from foamfiber._cli import main

pytestmark = pytest.mark.solver

CLOUD = "constant/fiberCloudProperties"
OK = "ok"
Edit = Callable[[Path], None]


def _duplicate_set(case: Path) -> None:
    """Write the set ``vertical`` a second time at the end of ``fiberSets``."""
    path = case / CLOUD
    text = path.read_text()
    start = text.index("\n    vertical\n")
    depth, i = 0, text.index("{", start)
    while True:
        depth += {"{": 1, "}": -1}.get(text[i], 0)
        if depth == 0:
            break
        i += 1
    block = text[start : i + 1]
    end = text.rindex("}", 0, text.rindex("// ****") if "// ****" in text else len(text))
    path.write_text(text[:end] + block + "\n" + text[end:])


def _duplicate_keyword(case: Path) -> None:
    """Give the set ``vertical`` its ``d`` twice."""
    path = case / CLOUD
    text = path.read_text()
    start = text.index("{", text.index("\n    vertical\n")) + 1
    path.write_text(text[:start] + "\n        d 5e-5;\n        d 6e-5;" + text[start:])


def _shape_file(header: bool, columns: int = 6, comment: str = "# ", word: bool = False) -> Edit:
    """A file-shaped set ``horizontal``: one straight fibre of 7 segments along x."""

    def edit(case: Path) -> None:
        n, seg = 7, 1e-3
        r = np.array([[0.03 + (i + 0.5) * seg, 0.05, 0.05] for i in range(n)])
        z = np.tile([1.0, 0.0, 0.0], (n, 1))
        rows = np.hstack([r, z])[:, :columns]
        path = case / "constant" / "fibre.dat"
        np.savetxt(path, rows, header="rx ry rz zx zy zz" * header, comments=comment)
        if word:
            lines = path.read_text().splitlines()
            lines[-1] = "abc " + lines[-1].split(" ", 1)[1]  # a word for rx of the last line
            path.write_text("\n".join(lines) + "\n")
        with FoamFile(case / CLOUD) as props:
            del props["fiberSets", "horizontal", "placement"]  # the file gives the centres
            props["fiberSets", "horizontal", "shape"] = "file"
            props["fiberSets", "horizontal", "file"] = '"<constant>/fibre.dat"'

    return edit


def _set(case: Path, values: dict[str, Any]) -> None:
    ff.set_parameters(case, values, validate=False)


def _values(values: dict[str, Any]) -> Edit:
    return lambda case: _set(case, values)


ELASTIC = {
    "fiberSets.horizontal.forces": "(viscousDrag strainTorque elasticJoints)",
    "fiberSets.horizontal.elasticJoints": "{ E 1e9; }",
    "fiberSets.horizontal.initialVelocity": "zero",
}

# id: (base case, edit, expected verdict: OK, "warn:<pattern>" (accepted with a
# warning matching it, by both), a pattern (regular expression) of the entry the
# message names, or None when only the agreement of the two paths is asserted)
ROWS: dict[str, tuple[str, Edit, str | None]] = {
    # issue 12, "why": the rows that drifted
    "fastCellPoint false": ("cavity", _values({"flow.fastCellPoint": False}), OK),
    "interpolation cellPointFoo": (
        "cavity",
        _values({"flow.interpolationSchemes.U": "cellPointFoo"}),
        "interpolationSchemes",
    ),
    "rho 1e308": ("shear", _values({"fiberSets.horizontal.rho": 1e308}), "rho"),
    "duplicate set name": ("shear", _duplicate_set, "vertical"),
    "zigzag angle 400": ("shear", _values({"fiberSets.zigzag.angle": 400}), "angle"),
    "zigzag angle 180": ("shear", _values({"fiberSets.zigzag.angle": 180}), "angle"),
    "zigzag angle 0": ("shear", _values({"fiberSets.zigzag.angle": 0}), "angle"),
    "zigzag angle 179": ("shear", _values({"fiberSets.zigzag.angle": 179}), OK),
    "shape file with # header": ("shear", _shape_file(header=True), OK),
    "shape file without header": ("shear", _shape_file(header=False), OK),
    "shape file of 5 columns": ("shear", _shape_file(header=True, columns=5), "fibre.dat"),
    "deltaT 1e-12 (sub-step cap)": (
        "shear",
        _values({"timeStep": "{ type fixed; deltaT 1e-12; }"}),
        "timeStep",
    ),
    "elastic joints, direct": ("shear", _values(ELASTIC), OK),
    "segment constants overflow (m not finite)": (
        "shear",
        _values(
            {
                "fiberSets.horizontal.rho": 1e300,
                "fiberSets.horizontal.d": 100,
                "fiberSets.horizontal.l": 1e5,
            }
        ),
        "not finite",
    ),
    "maxSubSteps 0": (
        "shear",
        _values({"timeStep": "{ type fixed; deltaT 1e-4; maxSubSteps 0; }"}),
        "maxSubSteps",
    ),
    "shape file with a word": ("shear", _shape_file(header=True, word=True), "fibre.dat"),
    "elastic joints, tikhonov": (
        "shear",
        _values({**ELASTIC, "fiberSets.horizontal.solver": "tikhonov"}),
        "solver",
    ),
    "elastic joints, thesis scheme": (
        "shear",
        _values({**ELASTIC, "fiberSets.horizontal.scheme": "thesis"}),
        "scheme",
    ),
    "pinned start, tikhonov": (
        "shear",
        _values(
            {"fiberSets.horizontal.startEnd": "pinned", "fiberSets.horizontal.solver": "tikhonov"}
        ),
        "solver",
    ),
    "dt above the response time (warning only)": (
        "shear",
        _values(  # m/A is about 0.04 s for these fibres in air
            {
                "controlDict.deltaT": 0.1,
                "controlDict.endTime": 0.2,
                "controlDict.writeInterval": 0.2,
            }
        ),
        "warn:response time",
    ),
    "explicit elastic moments past their limit (warning only)": (
        "shear",
        _values({**ELASTIC, "fiberSets.horizontal.elasticJoints": "{ E 1e10; moments explicit; }"}),
        "warn:explicit elastic moments",
    ),
    # placement for suspensions and the contact time step (docs/model.md 12.4, 12.7)
    "random orientations placed without overlaps": (
        "shear",
        _values(
            {
                "fiberSets.horizontal.placement": "{ type box; count 17; min (0.005 0.015 0.05);"
                " max (0.02 0.085 0.05); seed 1; orientation random; overlap none; }"
            }
        ),
        OK,
    ),
    "placement without overlaps cannot place the count": (
        "shear",
        _values(
            {
                "fiberSets.horizontal.placement": "{ type box; count 100000; min (0.005 0.015 "
                "0.05); max (0.02 0.085 0.05); overlap none; maxAttempts 5; }"
            }
        ),
        r"placement\.count",
    ),
    "timeStep contact without contacts": (
        "shear",
        _values({"timeStep": "{ type contact; }"}),
        r"timeStep\.type",
    ),
    "sub-step cap with responseTime": (
        "shear",
        _values({"timeStep": "{ type responseTime; factor 1e-9; }"}),
        "timeStep|sub-steps",
    ),
    "duplicate keyword in a set": ("shear", _duplicate_keyword, r"\bd\b"),
    "shape file with // comments": ("shear", _shape_file(header=True, comment="//"), OK),
    # elastic joints, startEnd, externalTorque (docs/model.md 9.8)
    "valid flexible set": (
        "shear",
        _values(
            {
                **ELASTIC,
                "fiberSets.horizontal.forces": "(viscousDrag strainTorque elasticJoints "
                "externalTorque)",
                # moments implicit: explicit moments at dt = 1670 x their stability
                # limit blow up (a non-physical state the solver stops, issue 25)
                "fiberSets.horizontal.elasticJoints": "{ E 1e10; G 3.85e9; dampingTime 0; "
                "equilibrium curvature; curvature (10 0 1); moments implicit; }",
                "fiberSets.horizontal.externalTorque": "(0 0 1e-12)",
                "fiberSets.horizontal.startEnd": "clamped",
            }
        ),
        OK,
    ),
    "elasticJoints selected, no dictionary": (
        "shear",
        _values({"fiberSets.horizontal.forces": ELASTIC["fiberSets.horizontal.forces"]}),
        "elasticJoints",
    ),
    "elasticJoints given, not selected": (
        "shear",
        _values({"fiberSets.horizontal.elasticJoints": "{ E 1e9; }"}),
        None,
    ),
    "elasticJoints not a dictionary": (
        "shear",
        _values({**ELASTIC, "fiberSets.horizontal.elasticJoints": 1e9}),
        "elasticJoints",
    ),
    "elastic E missing": (
        "shear",
        _values({**ELASTIC, "fiberSets.horizontal.elasticJoints": "{ G 1e9; }"}),
        r"\bE\b",
    ),
    "elastic E negative": (
        "shear",
        _values({**ELASTIC, "fiberSets.horizontal.elasticJoints": "{ E -1; }"}),
        r"\bE\b",
    ),
    "elastic G negative": (
        "shear",
        _values({**ELASTIC, "fiberSets.horizontal.elasticJoints": "{ E 1; G -2; }"}),
        r"\bG\b",
    ),
    "elastic dampingTime negative": (
        "shear",
        _values({**ELASTIC, "fiberSets.horizontal.elasticJoints": "{ E 1; dampingTime -1e-3; }"}),
        "dampingTime",
    ),
    "elastic unknown entry": (
        "shear",
        _values({**ELASTIC, "fiberSets.horizontal.elasticJoints": "{ E 1; nu 0.3; }"}),
        None,
    ),
    "elastic unknown equilibrium": (
        "shear",
        _values({**ELASTIC, "fiberSets.horizontal.elasticJoints": "{ E 1; equilibrium bent; }"}),
        "equilibrium",
    ),
    "elastic unknown moments": (
        "shear",
        _values({**ELASTIC, "fiberSets.horizontal.elasticJoints": "{ E 1; moments semi; }"}),
        "moments",
    ),
    "elastic curvature missing": (
        "shear",
        _values(
            {**ELASTIC, "fiberSets.horizontal.elasticJoints": "{ E 1; equilibrium curvature; }"}
        ),
        "curvature",
    ),
    "elastic curvature of 2 numbers": (
        "shear",
        _values(
            {
                **ELASTIC,
                "fiberSets.horizontal.elasticJoints": "{ E 1; equilibrium curvature; "
                "curvature (1 2); }",
            }
        ),
        "curvature",
    ),
    "elastic curvature without equilibrium curvature": (
        "shear",
        _values({**ELASTIC, "fiberSets.horizontal.elasticJoints": "{ E 1; curvature (1 0 0); }"}),
        None,
    ),
    "pinned start, thesis scheme": (
        "shear",
        _values(
            {"fiberSets.horizontal.startEnd": "pinned", "fiberSets.horizontal.scheme": "thesis"}
        ),
        "scheme",
    ),
    "externalTorque selected, missing": (
        "shear",
        _values({"fiberSets.horizontal.forces": "(viscousDrag externalTorque)"}),
        "externalTorque",
    ),
    "externalTorque given, not selected": (
        "shear",
        _values({"fiberSets.horizontal.externalTorque": "(0 0 1)"}),
        None,
    ),
    "externalTorque of 4 vectors for 7 segments": (
        "shear",
        _values(
            {
                "fiberSets.horizontal.forces": "(viscousDrag externalTorque)",
                "fiberSets.horizontal.externalTorque": "((0 0 1) (0 0 1) (0 0 1) (0 0 1))",
            }
        ),
        "externalTorque",
    ),
    # the rules the Python validator had (each is a rule of the solver too)
    "d <= 0": ("shear", _values({"fiberSets.horizontal.d": -1}), "d"),
    "d per segment with a 0": (
        "shear",
        _values({"fiberSets.vertical.d": "(5e-5 5e-5 0 5e-5 5e-5 5e-5 5e-5)"}),
        "d",
    ),
    "d of 3 values for 7 segments": (
        "shear",
        _values({"fiberSets.vertical.d": "(5e-5 5e-5 5e-5)"}),
        "d",
    ),
    "segments 0": ("shear", _values({"fiberDefaults.segments": 0}), "segments"),
    "l/d below the Cox limit": ("shear", _values({"fiberSets.zigzag.d": 5e-4}), None),
    "unknown force": (
        "shear",
        _values({"fiberSets.horizontal.forces": "(viscousDrag lift)"}),
        "forces",
    ),
    "unknown flow type": ("shear", _values({"flow.type": "potential"}), "type"),
    "G of 8 numbers": ("shear", _values({"flow.G": "(0 1 0 0 0 0 0 0)"}), r"\bG\b"),
    "unknown wall interaction": (
        "shear",
        _values({"wallInteraction": "bounce"}),
        "wallInteraction",
    ),
    "unknown time step type": ("shear", _values({"timeStep.type": "adaptive"}), "type"),
    "unknown shape": ("shear", _values({"fiberSets.horizontal.shape": "spiral"}), "shape"),
    "unknown set keyword": ("shear", _values({"fiberSets.horizontal.colour": "red"}), None),
    "negative count": ("shear", _values({"fiberSets.horizontal.placement.count": -3}), "count"),
    "placement outside the mesh": (
        "shear",
        _values(
            {
                "fiberSets.horizontal.placement.min": "(2 2 2)",
                "fiberSets.horizontal.placement.max": "(3 3 3)",
            }
        ),
        None,
    ),
    "inertia none without viscous drag": (
        "shear",
        _values(
            {
                "fiberSets.vertical.rotationalInertia": "none",
                "fiberSets.vertical.forces": "(gravity)",
            }
        ),
        "[Rr]otational ?[Ii]nertia",
    ),
    "cD negative": ("shear", _values({"fiberDefaults.cD": -1}), "cD"),
    "rhoFluid negative": ("shear", _values({"rhoFluid": -1}), "rhoFluid"),
    "g of 2 numbers": ("shear", _values({"g": "(0 -9.81)"}), r"\bg\b"),
    "unknown startEnd": ("shear", _values({"fiberSets.horizontal.startEnd": "glued"}), "startEnd"),
    "endTime 0 (controlDict)": ("shear", _values({"controlDict.endTime": 0}), None),
}


def _meshed(name: str, root: Path) -> Path:
    """A small meshed case, two flow steps, written at the end."""
    if name == "shear":
        case = ff.new_case("imposedShear", root / name)
        _set(case, {"controlDict.endTime": 2e-3, "controlDict.writeInterval": 2e-3})
    else:
        case = ff.new_case("cavity", root / name)
        _set(
            case,
            {
                "blockMeshDict.blocks": "(hex (0 1 2 3 4 5 6 7) (20 20 1) simpleGrading (1 1 1))",
                "controlDict.endTime": 8e-3,
                "controlDict.writeInterval": 8e-3,
            },
        )
    ff.run_application(case, "blockMesh", progress=False)
    return case


@pytest.fixture(scope="module")
def bases(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("bases")
    return {name: _meshed(name, root) for name in ("shear", "cavity")}


def _time_name(name: str) -> bool:
    try:
        float(name)
    except ValueError:
        return False
    return True


def _flat(text: str) -> str:
    return " ".join(text.split())


def _solver(case: Path) -> tuple[int, str]:
    proc = subprocess.run(
        ["fiberIcoFoam", "-case", str(case)],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    return proc.returncode, proc.stdout + proc.stderr


@pytest.mark.parametrize("row", list(ROWS))
def test_same_verdict_from_validate_and_solver(
    row: str, bases: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    base, edit, expected = ROWS[row]
    case = tmp_path / base
    shutil.copytree(bases[base], case, symlinks=True)
    edit(case)
    capsys.readouterr()
    checker_rc = main(["validate", str(case)])
    err = capsys.readouterr().err
    messages = [
        ln.removeprefix("foamfiber validate: ")
        for ln in err.splitlines()
        if ln.startswith("foamfiber validate: ") and "warning: " not in ln
    ]
    warnings = [
        ln.removeprefix("foamfiber validate: warning: ")
        for ln in err.splitlines()
        if ln.startswith("foamfiber validate: warning: ")
    ]
    solver_rc, log = _solver(case)
    verdicts = (
        "accepted" if checker_rc == 0 else "refused",
        "accepted" if solver_rc == 0 else "refused",
    )
    assert verdicts[0] == verdicts[1], (
        f"{row}: validate {verdicts[0]} ({messages}), fiberIcoFoam {verdicts[1]}:\n{log[-1500:]}"
    )
    if checker_rc != 0:
        assert len(messages) >= 1, err
        # the same message: the checker's line (without the location it appends) is
        # in the solver's FOAM FATAL error, white space flattened
        core = re.sub(r"\s*\(file .*$", "", messages[0])
        assert _flat(core) in _flat(log), f"{row}: {core!r} not in the solver's log:\n{log[-1500:]}"
        written = [p.name for p in case.iterdir() if _time_name(p.name) and p.name != "0"]
        assert written == [], f"{row}: the refused run wrote {written}"
    if expected == OK:
        assert checker_rc == 0, f"{row}: refused: {messages}"
    elif expected is not None and expected.startswith("warn:"):
        assert checker_rc == 0, f"{row}: refused: {messages}"
        hits = [w for w in warnings if re.search(expected[5:], w)]
        assert hits, f"{row}: no warning matching {expected[5:]!r}: {warnings}"
        # the solver warns the same (its warning lines flattened)
        core = re.sub(r"\s*\(file .*$", "", hits[0])
        assert _flat(core) in _flat(log), f"{row}: {core!r} not in the solver's log"
    elif expected is not None:
        assert checker_rc != 0, f"{row}: accepted, expected an error naming {expected}"
        assert re.search(expected, messages[0]), (
            f"{row}: {messages[0]!r} does not name {expected!r}"
        )
