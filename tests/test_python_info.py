"""``foamfiber info`` / case_info, and the set-up commands new, set, get.

References: the tutorial's own dictionaries (counts of the placements, N,
flow), the written times of a solver run, and removed/escaped counters set
by hand in a state dictionary.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import foamfiber as ff
from foamfiber._cli import main


def test_case_info_of_a_fresh_and_a_run_case(tmp_path: Path, foam_env: dict[str, str]) -> None:
    case = ff.new_case("imposedShear", tmp_path / "shear")
    info = ff.case_info(case)
    assert info.application == "fiberIcoFoam" and info.flow_type == "linear"
    assert not info.has_mesh and info.written_times == ()
    assert [
        (s.name, s.n_fibers_initial, s.n_segments, s.shape, s.placement) for s in info.sets
    ] == [
        ("horizontal", 17, 7, "straight", "box"),
        ("vertical", 17, 7, "straight", "box"),
        ("zigzag", 16, 7, "zigzag", "box"),
    ]
    ff.set_parameters(
        case,
        {
            "controlDict.endTime": 0.02,
            "controlDict.writeInterval": 0.01,
            "fiberSets.vertical.placement": "{ type points; points ((0.05 0.05 0.05)); }",
        },
    )
    ff.run_case(case, env=foam_env, progress=False)
    ran = ff.case_info(case)
    assert ran.written_times == ("0.01", "0.02")  # nothing written at the start time
    assert {s.name: s.n_fibers_last for s in ran.sets} == {
        "horizontal": 17,
        "vertical": 1,
        "zigzag": 16,
    }
    text = ran.format()
    assert "flow         linear, U0 (0 0 0), G (0 1 0 0 0 0 0 0 0)" in text
    assert "vertical     1 fibres x 7 segments, straight, placement points" in text
    assert "written      2 times with fibres: 0.01 0.02" in text


def test_cli_new_set_get_info(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    dest = tmp_path / "c"
    assert main(["new", "imposedShear", str(dest)]) == 0
    assert capsys.readouterr().out.strip() == str(dest)
    assert main(["new", "imposedShear", str(dest)]) == 1
    assert "exists" in capsys.readouterr().err
    assert (
        main(
            [
                "set",
                str(dest),
                "flow.G=(0 10 0 0 0 0 0 0 0)",
                "fiberSets.horizontal.d=2e-5",
                "controlDict.endTime=0.1",
            ]
        )
        == 0
    )
    assert main(["get", str(dest), "flow.G"]) == 0
    assert capsys.readouterr().out.strip() == "(0 10 0 0 0 0 0 0 0)"
    assert main(["get", str(dest), "fiberSets.horizontal.d"]) == 0
    assert capsys.readouterr().out.strip() == "2e-05"
    assert main(["validate", str(dest)]) == 0
    assert main(["info", str(dest)]) == 0
    out = capsys.readouterr().out
    assert "G (0 10 0 0 0 0 0 0 0)" in out and "time         0 .. 0.1 s" in out


def test_info_shows_removed_and_escaped_counts(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """The counters of the last state dictionary, here set by hand."""
    case = ff.new_case("imposedShear", tmp_path / "shear")
    ff.set_parameters(case, {"controlDict.endTime": 0.02, "controlDict.writeInterval": 0.01})
    fresh = ff.case_info(case)
    ff.run_case(case, env=foam_env, progress=False)
    out = case
    last = ff.written_times(out)[-1]
    state = out / last / "uniform" / "fiberCloudState"
    text = state.read_text()
    head, sep, tail = text.partition("horizontal")
    tail = re.sub(r"nRemoved\s+0;", "nRemoved 3;", tail, count=1)
    tail = re.sub(r"nEscaped\s+0;", "nEscaped 2;", tail, count=1)
    state.write_text(head + sep + tail)
    assert "nRemoved 3;" in state.read_text() and "nEscaped 2;" in state.read_text()
    info = ff.case_info(out)
    by_name = {s.name: s for s in info.sets}
    assert (by_name["horizontal"].n_removed, by_name["horizontal"].n_escaped) == (3, 2)
    assert (by_name["vertical"].n_removed, by_name["vertical"].n_escaped) == (0, 0)
    text = info.format()
    assert "17 at the last write (3 removed, 2 escaped)" in text
    assert "17 at the last write (0 removed, 0 escaped)" in text
    # nothing written: no counts
    assert all(s.n_removed is None and s.n_escaped is None for s in fresh.sets)


def test_initial_count_of_a_shape_file_with_hash_comments(tmp_path: Path) -> None:
    """Two fibres of 7 segments below 7 '#' lines (a numpy.savetxt header; the solver skips it)."""
    case = ff.new_case("imposedShear", tmp_path / "shear")
    rows = [f"{0.01 * k} 0.05 0.05 1 0 0" for k in range(14)]
    header = [f"# header line {k}" for k in range(7)]
    (case / "constant" / "two.dat").write_text("\n".join(header + rows) + "\n")
    ff.set_parameters(
        case,
        {"fiberSets.zigzag": '{ shape file; file "<constant>/two.dat"; }'},
        validate=False,
    )
    by_name = {s.name: s for s in ff.case_info(case).sets}
    assert by_name["zigzag"].n_fibers_initial == 2  # 3 when '#' lines count as segments
