"""Case set-up from Python: new_case, set/get_parameters, validation (no OpenFOAM).

References, by test:
- copy: the tutorial folder itself (same dictionaries, byte for byte);
- edits: the original file, of which exactly the edited lines may differ
  (comments, banner and alignment kept);
- validation: the rules fiberIcoFoam applies (src/fiberCloud: fiberSet.C,
  fiberCloud.C), each message naming the entry and the allowed values;
- Cox limit: exp(1.24^2) = 4.6534 (docs/model.md section 3).
"""

from __future__ import annotations

import difflib
import math
from pathlib import Path

import numpy as np
import pytest

import foamfiber as ff
from foamfiber._case import resolve_key

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = ROOT / "tutorials" / "imposedShear"
CLOUD = "constant/fiberCloudProperties"


@pytest.fixture()
def case(tmp_path: Path) -> Path:
    return ff.new_case("imposedShear", tmp_path / "shear")


def _changed_lines(before: str, after: str) -> list[str]:
    return [
        ln
        for ln in difflib.unified_diff(before.splitlines(), after.splitlines(), lineterm="", n=0)
        if ln.startswith(("+", "-")) and not ln.startswith(("+++", "---"))
    ]


def test_list_tutorials_has_both() -> None:
    assert {"cavity", "imposedShear"} <= set(ff.list_tutorials())
    assert ff.tutorials_dir().is_dir()


def test_new_case_copies_dictionaries_and_restores_0(case: Path, tmp_path: Path) -> None:
    for rel in (CLOUD, "system/controlDict", "system/blockMeshDict", "0.orig/U"):
        assert (case / rel).read_bytes() == (TUTORIAL / rel).read_bytes(), rel
    assert (case / "0" / "U").read_bytes() == (TUTORIAL / "0.orig" / "U").read_bytes()
    assert not (case / "constant" / "polyMesh").exists()
    # an existing destination is refused unless overwrite
    with pytest.raises(FileExistsError):
        ff.new_case("imposedShear", case)
    again = ff.new_case(case, case.parent / "copy")  # a case folder as the source
    assert (again / CLOUD).read_bytes() == (case / CLOUD).read_bytes()
    with pytest.raises(ff.CaseNotFoundError, match="tutorials: .*imposedShear"):
        ff.new_case("noSuchTutorial", tmp_path / "x")


def test_set_parameters_edits_in_place(case: Path) -> None:
    cloud = (case / CLOUD).read_text()
    control = (case / "system" / "controlDict").read_text()
    ff.set_parameters(
        case,
        {
            "flow.G": "(0 10 0 0 0 0 0 0 0)",
            "fiberSets.horizontal.direction": (1, 1, 0),
            "controlDict.endTime": 0.1,
        },
    )
    assert list(ff.get_parameter(case, "flow.G")) == [0, 10, 0, 0, 0, 0, 0, 0, 0]
    assert ff.get_parameter(case, "controlDict.endTime") == 0.1
    assert list(ff.get_parameter(case, "fiberSets.horizontal.direction")) == [1, 1, 0]
    new_cloud = (case / CLOUD).read_text()
    diff = _changed_lines(cloud, new_cloud)
    assert len(diff) == 4, diff  # two lines replaced, nothing else touched
    # the comment after G and the alignment of the value stay
    g_line = next(ln for ln in new_cloud.splitlines() if ln.strip().startswith("G "))
    old_g = next(ln for ln in cloud.splitlines() if ln.strip().startswith("G "))
    assert g_line.index("(") == old_g.index("(")
    assert g_line.split("//")[1] == old_g.split("//")[1]
    assert len(_changed_lines(control, (case / "system" / "controlDict").read_text())) == 2
    # every comment of the file is still there
    for line in cloud.splitlines():
        if "//" in line:
            assert line.split("//", 1)[1] in new_cloud


def test_set_parameters_adds_entries_and_subdictionaries(case: Path) -> None:
    ff.set_parameters(
        case,
        {
            "fiberSets.horizontal.d": 2e-5,  # new in the set (was a default)
            "g": [0, -9.81, 0],
            "fiberDefaults.forces": ["viscousDrag", "dynamicDrag", "strainTorque", "gravity"],
            "timeStep": "{ type fixed; deltaT 1e-4; }",
        },
    )
    props = ff.read_dictionary(case / CLOUD)
    assert props["fiberSets"]["horizontal"]["d"] == 2e-5
    assert props["fiberDefaults"]["d"] == 5e-5
    assert list(props["g"]) == [0, -9.81, 0]
    assert props["timeStep"] == {"type": "fixed", "deltaT": 1e-4}
    assert "gravity" in props["fiberDefaults"]["forces"]
    assert not list(case.rglob(".*foamfiber-edit")), "temporary copies left behind"
    ff.validate_case(case)


# (assignment, part of the message) -- each is rejected before anything is written
INVALID = {
    "d <= 0": ({"fiberSets.horizontal.d": -1}, "fiberSets.horizontal.d = -1: must be > 0"),
    "d per segment": (
        {"fiberSets.vertical.d": "(5e-5 5e-5 0 5e-5 5e-5 5e-5 5e-5)"},
        "fiberSets.vertical.d[2] = 0: must be > 0",
    ),
    "segments < 1": (
        {"fiberDefaults.segments": 0},
        "fiberDefaults.segments (fibre set horizontal) = 0: must be an integer >= 1",
    ),
    "l/d below the Cox limit": (
        {"fiberSets.zigzag.d": 5e-4},
        "l/d = 2 < exp(1.24^2) = 4.6534",
    ),
    "endTime <= 0": ({"controlDict.endTime": 0}, "controlDict.endTime = 0: must be > 0"),
    "deltaT <= 0": ({"controlDict.deltaT": -1e-3}, "controlDict.deltaT = -0.001: must be > 0"),
    "unknown force": (
        {"fiberSets.horizontal.forces": "(viscousDrag lift)"},
        "unknown force term 'lift'; allowed: viscousDrag, dynamicDrag, strainTorque, "
        "gravity, externalForce",
    ),
    "unknown flow type": (
        {"flow.type": "potential"},
        "flow.type = potential: unknown; allowed: interpolated, linear",
    ),
    "G of 8 numbers": (
        {"flow.G": "(0 1 0 0 0 0 0 0)"},
        "flow.G = (0 1 0 0 0 0 0 0): must be 9 numbers",
    ),
    "unknown wall interaction": (
        {"wallInteraction": "bounce"},
        "wallInteraction = bounce: unknown; allowed: rebound, stick, remove",
    ),
    "unknown time step type": (
        {"timeStep.type": "adaptive"},
        "timeStep.type = adaptive: unknown; allowed: flow, fixed, responseTime",
    ),
    "unknown set keyword": (
        {"fiberSets.horizontal.colour": "red"},
        "fiberSets.horizontal: unknown keyword 'colour'",
    ),
    "negative count": (
        {"fiberSets.horizontal.placement.count": -3},
        "fiberSets.horizontal.placement.count = -3: must be an integer >= 0",
    ),
    "inertia none without viscous drag": (
        {"fiberSets.vertical.rotationalInertia": "none", "fiberSets.vertical.forces": "(gravity)"},
        "rotationalInertia = none: needs viscousDrag",
    ),
}


@pytest.mark.parametrize("what", sorted(INVALID))
def test_invalid_parameter_is_rejected_and_nothing_written(case: Path, what: str) -> None:
    values, message = INVALID[what]
    before = {p: p.read_bytes() for p in (case / CLOUD, case / "system" / "controlDict")}
    with pytest.raises(ff.InvalidParameterError) as err:
        ff.set_parameters(case, values)
    assert message in str(err.value), str(err.value)
    assert "\n" not in str(err.value)
    for p, data in before.items():
        assert p.read_bytes() == data, f"{p} changed although the value was rejected"


def test_cox_limit_value() -> None:
    from foamfiber._validate import COX_LIMIT

    assert COX_LIMIT == pytest.approx(math.exp(1.24**2))
    assert f"{COX_LIMIT:.4f}" == "4.6534"


def test_validate_lists_every_problem(case: Path) -> None:
    ff.set_parameters(
        case, {"fiberSets.horizontal.d": -1, "controlDict.endTime": -1}, validate=False
    )
    with pytest.raises(ff.InvalidParameterError) as err:
        ff.validate_case(case)
    assert len(err.value.problems) == 2, err.value.problems


def test_keys_and_values() -> None:
    assert resolve_key("flow.G") == (CLOUD, ("flow", "G"))
    assert resolve_key("controlDict.endTime") == ("system/controlDict", ("endTime",))
    assert resolve_key("transportProperties.nu") == ("constant/transportProperties", ("nu",))
    with pytest.raises(KeyError, match="unknown first component 'flw'"):
        resolve_key("flw.G")
    assert ff.parse_value("2e-5") == 2e-5
    assert ff.parse_value("fixed") == "fixed"
    assert ff.parse_value("(viscousDrag gravity)") == ["viscousDrag", "gravity"]
    np.testing.assert_array_equal(ff.parse_value("(0 10 0)"), [0, 10, 0])
    assert ff.parse_value("{ type fixed; deltaT 1e-4; }") == {"type": "fixed", "deltaT": 1e-4}
    with pytest.raises(ValueError):
        ff.parse_value("")


def test_get_parameter_errors(case: Path, tmp_path: Path) -> None:
    with pytest.raises(KeyError, match="no entry 'colour'"):
        ff.get_parameter(case, "fiberSets.horizontal.colour")
    with pytest.raises(ff.CaseNotFoundError, match="no such case folder"):
        ff.get_parameter(tmp_path / "missing", "flow.G")
    (tmp_path / "empty").mkdir()
    with pytest.raises(ff.CaseNotFoundError, match="not an OpenFOAM case"):
        ff.set_parameters(tmp_path / "empty", {"flow.G": "(0 1 0 0 0 0 0 0 0)"})


def test_comments_inside_a_replaced_list_are_kept(tmp_path: Path) -> None:
    case = ff.new_case("cavity", tmp_path / "cavity")
    path = case / "system" / "blockMeshDict"
    before = path.read_text()
    ff.set_parameters(
        case,
        {"blockMeshDict.blocks": "(hex (0 1 2 3 4 5 6 7) (20 20 1) simpleGrading (0.2 0.2 1))"},
    )
    after = path.read_text()
    diff = _changed_lines(before, after)
    assert diff == [
        "-    hex (0 1 2 3 4 5 6 7) (100 100 1) simpleGrading (0.2 0.2 1)",
        "+    hex (0 1 2 3 4 5 6 7) (20 20 1) simpleGrading (0.2 0.2 1)",
    ], diff
    assert ff.get_parameter(case, "blockMeshDict.blocks")[2] == [20, 20, 1]


def test_check_functions_on_parsed_dictionaries(case: Path) -> None:
    props = ff.read_dictionary(case / CLOUD)
    assert ff.check_cloud_properties(props, case=case) == []
    props["fiberSets"]["horizontal"]["segments"] = 2.5
    props["flow"]["frozen"] = True  # not a keyword of the linear flow
    problems = ff.check_cloud_properties(props)
    assert problems == [
        "flow: unknown keyword 'frozen'; allowed: type, U0, G",
        "fiberSets.horizontal.segments = 2.5: must be an integer >= 1 (a fibre has at least "
        "1 segment)",
    ], problems
    control = ff.read_dictionary(case / "system" / "controlDict")
    assert ff.check_control_dict(control) == []
    control.update(startTime=2, endTime=1, writeControl="timeStep", writeInterval=0.5)
    assert ff.check_control_dict(control) == [
        "controlDict.endTime = 1: must be > controlDict.startTime = 2",
        "controlDict.writeInterval = 0.5: must be a whole number of steps with writeControl "
        "timeStep",
    ]


def test_read_field_of_a_written_state(case: Path) -> None:
    ff.set_parameters(case, {"controlDict.endTime": 0.001, "controlDict.writeInterval": 0.001})
    ff.run_reference(case)
    folder = case / "reference" / "0" / "lagrangian" / "fiberCloud"
    centre = ff.read_field(folder / "centre")
    assert centre.shape == (50 * 7, 3) and centre.dtype == np.float64
    ids = ff.read_field(folder / "fiberId")
    assert ids.dtype == np.int64 and ids[:8].tolist() == [0] * 7 + [1]
    with pytest.raises(ValueError, match="unsupported class 'dictionary'"):
        ff.read_field(case / "reference" / "0" / "uniform" / "fiberCloudState")
