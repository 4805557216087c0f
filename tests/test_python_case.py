"""Case set-up from Python: new_case, set/get_parameters, FiberCase, validation.

References, by test:
- copy: the tutorial folder itself (same dictionaries, byte for byte);
- edits: the original file, of which exactly the edited lines may differ
  (comments, banner and alignment kept); foamlib reads the edited value back;
- validation: the solver's checker (checkFiberCloud, tests marked ``solver``);
  a refused edit leaves every file byte for byte as before. The table of bad
  inputs through the checker and the solver is tests/test_python_validate.py.
"""

from __future__ import annotations

import difflib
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


@pytest.mark.solver  # the edit is validated by checkFiberCloud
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


@pytest.mark.solver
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


# each is refused by the checker, and the edited files are restored
REFUSED = {
    "d <= 0": ({"fiberSets.horizontal.d": -1}, "-1: must be > 0"),
    "unknown wall interaction": ({"wallInteraction": "bounce"}, "bounce"),
    "an edit of two files": (
        {"controlDict.endTime": 0.5, "fiberSets.zigzag.angle": 400},
        "angle",
    ),
}


@pytest.mark.solver
@pytest.mark.parametrize("what", sorted(REFUSED))
def test_refused_edit_restores_the_files(case: Path, what: str) -> None:
    values, message = REFUSED[what]
    before = {p: p.read_bytes() for p in (case / CLOUD, case / "system" / "controlDict")}
    with pytest.raises(ff.InvalidParameterError) as err:
        ff.set_parameters(case, values)
    assert message in str(err.value), str(err.value)
    assert all("\n" not in p for p in err.value.problems)
    for p, data in before.items():
        assert p.read_bytes() == data, f"{p} changed although the value was rejected"
    assert not list(case.rglob(".*foamfiber-edit")), "temporary copies left behind"


@pytest.mark.solver
def test_validate_reports_the_checker(case: Path) -> None:
    assert ff.validate_case(case) == []
    ff.set_parameters(case, {"fiberSets.horizontal.d": -1}, validate=False)
    with pytest.raises(ff.InvalidParameterError) as err:
        ff.validate_case(case)
    assert len(err.value.problems) >= 1 and "fiberCloudProperties" in err.value.problems[0]
    fc = ff.FiberCase(case)
    with pytest.raises(ff.InvalidParameterError):
        fc.validate()
    fc["fiberSets.horizontal.d"] = 2e-5  # validated: the case is valid again
    assert fc["fiberSets.horizontal.d"] == 2e-5 and fc.validate() == []


def test_a_path_openfoam_would_mangle_is_refused(tmp_path: Path) -> None:
    case = ff.new_case("imposedShear", tmp_path / "with space")
    with pytest.raises(ff.InvalidParameterError, match="contains ' '"):
        ff.validate_case(case)


def test_fiber_case_object(tmp_path: Path) -> None:
    fc = ff.FiberCase.new("imposedShear", tmp_path / "a")
    assert fc.path == tmp_path / "a" and Path(fc) == fc.path and repr(fc).startswith("FiberCase(")
    fc.set({"controlDict.endTime": 0.3}, validate=False)
    copy = fc.clone(tmp_path / "b")
    assert copy["controlDict.endTime"] == 0.3
    assert fc.foam.path == fc.path and len(fc.foam) >= 1  # foamlib's view: time folders
    with pytest.raises(ff.CaseNotFoundError):
        ff.FiberCase(tmp_path / "missing")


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
        validate=False,
    )
    after = path.read_text()
    diff = _changed_lines(before, after)
    assert diff == [
        "-    hex (0 1 2 3 4 5 6 7) (100 100 1) simpleGrading (0.2 0.2 1)",
        "+    hex (0 1 2 3 4 5 6 7) (20 20 1) simpleGrading (0.2 0.2 1)",
    ], diff
    assert ff.get_parameter(case, "blockMeshDict.blocks")[2] == [20, 20, 1]


@pytest.mark.solver
def test_read_field_of_a_written_state(case: Path, foam_env: dict[str, str]) -> None:
    ff.set_parameters(case, {"controlDict.endTime": 0.001, "controlDict.writeInterval": 0.001})
    ff.run_case(case, env=foam_env, progress=False)
    assert not (case / "0" / "lagrangian").exists()  # no output at the start time (I3)
    folder = case / "0.001" / "lagrangian" / "fiberCloud"
    centre = ff.read_field(folder / "centre")
    assert centre.shape == (50 * 7, 3) and centre.dtype == np.float64
    ids = ff.read_field(folder / "fiberId")
    assert ids.dtype == np.int64 and ids[:8].tolist() == [0] * 7 + [1]
    with pytest.raises(ValueError, match="unsupported class 'dictionary'"):
        ff.read_field(case / "0.001" / "uniform" / "fiberCloudState")
