"""Faults of the Python runner and case commands (issue 25 items 1-4, issue 24 item 5).

References, by test: the files and folders outside the case (a planted symlink's
target, a home folder, another folder) must be byte for byte as before; the case
is where the user named it (a leading ``~`` is expanded as a shell would, nowhere
else); a rerun after an interrupted parallel run continues from the times that
run computed (their files are kept, the solver's log starts after them); two runs
on one case: the second is refused naming the first, which finishes alone.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import foamfiber as ff
from foamfiber._case import case_path

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture()
def case(tmp_path: Path) -> Path:
    return ff.new_case("imposedShear", tmp_path / "shear")


# ---------------------------------------------------------------- item 2: temporary files


@pytest.mark.parametrize(
    ("key", "value", "rel"),
    [
        ("controlDict.endTime", 0.3, "system/controlDict"),
        # a dictionary value with an entry removed: the scratch copy of _edit
        ("flow", "{ type linear; G (0 1 0 0 0 0 0 0 0); }", "constant/fiberCloudProperties"),
    ],
)
def test_set_does_not_follow_a_planted_symlink(
    case: Path, tmp_path: Path, key: str, value: object, rel: str
) -> None:
    """``set`` writes no file through a symlink at the old predictable scratch name."""
    victim = tmp_path / "victim"
    victim.write_text("precious\n")
    path = case / rel
    planted = path.with_name(f".{path.name}.foamfiber-edit")
    planted.symlink_to(victim)
    mode = path.stat().st_mode
    ff.set_parameters(case, {key: value}, validate=False)
    assert victim.read_text() == "precious\n", "the symlink's target was overwritten"
    assert planted.is_symlink() and os.readlink(planted) == str(victim)
    assert path.stat().st_mode == mode, "the edited file's permissions changed"
    assert ff.get_parameter(case, key) is not None
    # no temporary file left behind besides the planted link
    assert [p for p in case.rglob(".*foamfiber-edit") if p != planted] == []


# ---------------------------------------------------------------- item 3: ~ and overwrite


def test_tilde_is_expanded_only_where_a_shell_expands_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    home, work = tmp_path / "home", tmp_path / "work"
    home.mkdir()
    work.mkdir()
    monkeypatch.setenv("HOME", str(home))
    monkeypatch.chdir(work)
    made = ff.new_case("imposedShear", "./~")
    assert made == work / "~" and (work / "~" / "system" / "controlDict").is_file()
    assert list(home.iterdir()) == [], "the case was written into the home folder"
    assert case_path("./~") == work / "~"
    # a leading ~ is the home folder, as in a shell
    assert ff.new_case("imposedShear", "~/c") == home / "c"
    assert case_path("~/c") == home / "c"
    # ~user is expanded only at the start: ./~nobody is a folder named ~nobody here
    made = ff.new_case("imposedShear", "./~nobody")
    assert made == work / "~nobody" and (made / "system" / "controlDict").is_file()


def test_overwrite_replaces_only_a_case_made_by_new(case: Path, tmp_path: Path) -> None:
    other = tmp_path / "other"
    (other / "system").mkdir(parents=True)
    (other / "system" / "controlDict").write_text("my own case\n")
    (other / "results.dat").write_text("a week of computing\n")
    with pytest.raises(FileExistsError, match=r"not made by 'foamfiber new'.*\.foamfiber-case"):
        ff.new_case("imposedShear", other, overwrite=True)
    assert (other / "results.dat").read_text() == "a week of computing\n"
    assert (other / "system" / "controlDict").read_text() == "my own case\n"
    # a case made by new is replaced (its marker says so)
    (case / "junk").write_text("x")
    again = ff.new_case("imposedShear", case, overwrite=True)
    assert again == case and not (case / "junk").exists()
    assert (case / ".foamfiber-case").is_file()
    # a symlink to a case made by new: the link is not followed
    link = tmp_path / "link"
    link.symlink_to(case)
    with pytest.raises(FileExistsError, match="symbolic link"):
        ff.new_case("imposedShear", link, overwrite=True)
    assert (case / "system" / "controlDict").is_file()
    # the source itself, or a folder holding it
    with pytest.raises(FileExistsError, match="source"):
        ff.new_case(case, case, overwrite=True)
    inner = ff.new_case("imposedShear", tmp_path / "outer")
    nested = ff.new_case("imposedShear", inner / "nested")
    with pytest.raises(FileExistsError, match="source"):
        ff.new_case(nested, inner, overwrite=True)
    assert (nested / "system" / "controlDict").is_file()


def test_new_cli_refuses_to_overwrite_a_foreign_folder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from foamfiber._cli import main

    other = tmp_path / "other"
    other.mkdir()
    (other / "keep").write_text("keep\n")
    assert main(["new", "imposedShear", str(other), "--overwrite"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("foamfiber new: ") and "not made by 'foamfiber new'" in err
    assert (other / "keep").read_text() == "keep\n"
