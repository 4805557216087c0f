"""checkFiberCloud, the one validator (issue 12): the cloud's own reading code.

``checkFiberCloud [-case DIR] [-writeInitialState]`` runs the code of the cloud's
constructor (fiberCloudSettings, carrierFlow::check, fiberSet) on
``system/controlDict``, ``constant/transportProperties`` and
``constant/fiberCloudProperties``; without ``constant/polyMesh`` every rule that
needs no mesh, with it also the mesh, U of the start time and the real cloud.
Output on stdout, one message per line::

    checkFiberCloud: error: <message> (file "<file>", line <n>)
    checkFiberCloud: warning: <message> (file "<file>", line <n>)
    checkFiberCloud: ok: <F> fibres in <S> sets (mesh checked)
    checkFiberCloud: ok: <F> fibres in <S> sets (no mesh: placement not checked)

exit 0 when ok (warnings allowed), 1 on an error. fiberIcoFoam stops on the
same input with the same message (FatalIOError, non-zero exit, nothing written).

Rules added by issue 12 and their messages (a substring of the error line; the
solver prints the same text in its FOAM FATAL IO ERROR), for the bad-input table:

=====================================  ================================================
input                                  message
=====================================  ================================================
two fibre sets of the same name (any   ``Duplicate entry 'twin': a keyword (and so a
keyword given twice in a dictionary)   fibre set name) may be given only once``, line of
                                       the second entry
zigzag ``angle 400`` (or 180, 0, -5)   ``Entry 'fiberSets.bad.angle' = 400 deg: the
                                       zigzag angle ... must be in (0, 180) deg``
``interpolationSchemes { U             ``Entry 'flow.interpolationSchemes.U': unknown
cellPointFoo; }``                      interpolation scheme 'cellPointFoo'`` then
                                       ``Valid schemes: 6(cell ... pointMVC)``
                                       (no mesh needed)
``rho 1e308`` (beyond 1e300, which     ``ill defined primitiveEntry starting at keyword
OpenFOAM does not read as a number)    'rho'`` ... ``a number beyond 1e300``
``rho 1e300; d 100; l 1e5;``           ``the mass m = rho pi d^2 l/4 is not finite``
(constants overflow)
``timeStep { type fixed; deltaT        ``Entry 'timeStep.deltaT' = 1e-12 s: 1e+08 fibre
1e-12; }`` (flow deltaT 1e-4)          sub-steps per flow step of 0.0001 s ... more than
                                       timeStep.maxSubSteps = 10000`` and the fix
``timeStep { ...; maxSubSteps 0; }``   ``Entry 'timeStep.maxSubSteps' = 0: must be >= 1``
shape file with a bad column count     ``File <path> (shape file of fibre set bad), line
                                       <n>: 5 numbers; every line has 6``
shape file with a word                 ``File <path> (shape file of fibre set bad), line
                                       <n>: expected numbers``
a value not of its type: ``g (0 -9.81)``,  ``Entry 'g' in fiberCloudProperties = ( 0 -9.81 ):
``segments 7.5``, ``frozen maybe``,    must be a vector (x y z)`` (``an integer``, ``a
``G`` of 8 numbers                     switch ...``, ``a tensor of 9 numbers ...``)
elastic joints or pinned/clamped with  ``need solver direct and scheme projected`` (the
solver tikhonov or scheme thesis       core's rule) ``; given: forces ..., solver ...,
                                       scheme ..., startEnd ...``
=====================================  ================================================

Accepted (both paths): ``flow { fastCellPoint false; }`` (OpenFOAM's own
interpolation classes instead of the cached tetrahedra; tested equal in
test_cloud.py), shape files with ``#`` and ``//`` comment lines and blank lines
(numpy.savetxt's header). Warnings, once per set at start, exit 0: the fibre dt
exceeds the set's smallest translational response time m/A (``exceeds the set's
smallest translational response time``), and with ``elasticJoints { moments
explicit; }`` the explicit limit 2/omega_max (``exceeds the stability limit of
explicit elastic moments``).

References: the messages are the documented ones; the explicit limit is checked
against docs/model.md 9.9 (6.14e-7 s for the thesis fibre at E = 10 GPa, the
symplectic-Euler bound measured by benchmarks/elastic.py); the response time
against m/(3 pi eta l Y^A) computed here from Cox's resistance function; the
initial state against the placement (centre of mass at the given point).
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from cloudcase import (
    ROOT,
    coarsen_cavity,
    copy_tutorial,
    fiber_set,
    run,
    set_control,
    write_cloud_properties,
)

pytestmark = pytest.mark.solver

CENTRE = "type points; points ((0.05 0.05 0.05));"
LINEAR = "type linear; G (0 1 0 0 0 0 0 0 0);"
PREFIX = "checkFiberCloud: "


# --------------------------------------------------------------------------- #
# helpers
# --------------------------------------------------------------------------- #
def check(case: Path, env: dict[str, str], *args: str) -> tuple[int, list[str]]:
    """Run checkFiberCloud; exit status and its prefixed lines."""
    proc = subprocess.run(
        ["checkFiberCloud", "-case", str(case), *args],
        env=env, capture_output=True, text=True, timeout=60, check=False,
    )
    lines = [line for line in proc.stdout.splitlines() if line.startswith(PREFIX)]
    assert not [line for line in proc.stderr.splitlines() if line.startswith(PREFIX)]
    return proc.returncode, lines


def _tree(case: Path) -> list[str]:
    return sorted(str(p.relative_to(case)) for p in case.rglob("*") if "log." not in p.name)


def solver_refuses(case: Path, env: dict[str, str], message: str) -> str:
    """fiberIcoFoam stops at start: non-zero exit, the message, nothing written."""
    before = _tree(case)
    proc = subprocess.run(
        ["fiberIcoFoam", "-case", str(case)],
        env=env, capture_output=True, text=True, timeout=120, check=False,
    )
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0, out[-2000:]
    assert "FOAM FATAL" in out and message in " ".join(out.split()), out[-2000:]
    assert _tree(case) == before
    return out


def refused(
    case: Path, env: dict[str, str], message: str, *, line: int | tuple[int, ...] | None = None
) -> None:
    """The checker (without and with the mesh) and the solver refuse with `message`,
    naming the file and (one of) `line`."""
    lines_ok = (line,) if isinstance(line, int) else line
    for mesh in (False, True):
        if mesh:
            run(["blockMesh"], case, env)
        before = _tree(case)
        status, lines = check(case, env)
        where = "with" if mesh else "without"
        assert status == 1, f"{where} mesh: {lines}"
        assert len(lines) == 1 and lines[0].startswith(PREFIX + "error: "), lines
        assert message in lines[0], f"{where} mesh: {message!r} not in {lines[0]!r}"
        assert 'file "' in lines[0] and str(case) in lines[0], lines[0]
        if lines_ok is not None:
            assert any(f", line {n})" in lines[0] for n in lines_ok), (lines_ok, lines[0])
        assert _tree(case) == before, "the checker wrote something"
    solver_refuses(case, env, message)


def line_of(case: Path, text: str, nth: int = 1) -> int:
    lines = (case / "constant" / "fiberCloudProperties").read_text().splitlines()
    hits = [i + 1 for i, line in enumerate(lines) if text in line]
    return hits[nth - 1]


@pytest.fixture()
def box(tmp_path: Path) -> Path:
    """The imposedShear box (0.1 m), 4 x 4 x 4 cells, not meshed; flow step 1e-4 s."""
    case = copy_tutorial("imposedShear", tmp_path)
    bm = case / "system" / "blockMeshDict"
    bm.write_text(bm.read_text().replace("(10 10 10)", "(4 4 4)"))
    set_control(case, endTime="2e-4", deltaT="1e-4", writeInterval="1e-4")
    return case


def _straight(name: str = "bad", body: str = "", placement: str = CENTRE) -> str:
    return fiber_set(name, "shape straight; direction (1 0 0); " + body, placement)


# --------------------------------------------------------------------------- #
# each new rule: refused by both paths, one error line naming the entry
# --------------------------------------------------------------------------- #
def test_duplicate_set_name(box: Path, foam_env: dict[str, str]) -> None:
    write_cloud_properties(box, flow=LINEAR, sets=_straight("twin") + _straight("twin"))
    refused(
        box, foam_env,
        "Duplicate entry 'twin': a keyword (and so a fibre set name) may be given only once",
        # OpenFOAM's parser is at the keyword or at its '{' on the next line
        line=(line_of(box, "twin", 2), line_of(box, "twin", 2) + 1),
    )


@pytest.mark.parametrize("angle", ["400", "180", "0"])
def test_zigzag_angle_outside_0_180(angle: str, box: Path, foam_env: dict[str, str]) -> None:
    sets = fiber_set("bad", f"shape zigzag; direction (1 0 0); angle {angle};", CENTRE)
    write_cloud_properties(box, flow=LINEAR, sets=sets)
    refused(
        box, foam_env,
        f"Entry 'fiberSets.bad.angle' = {angle} deg: the zigzag angle between neighbouring"
        " segment axes must be in (0, 180) deg",
        line=line_of(box, f"angle {angle}"),
    )


def test_zigzag_angle_inside_is_accepted(box: Path, foam_env: dict[str, str]) -> None:
    sets = fiber_set("ok", "shape zigzag; direction (1 0 0); angle 179.9;", CENTRE)
    write_cloud_properties(box, flow=LINEAR, sets=sets)
    status, lines = check(box, foam_env)
    assert status == 0 and lines[-1].startswith(PREFIX + "ok: 1 fibres in 1 sets"), lines


def test_unknown_interpolation_scheme_without_mesh(box: Path, foam_env: dict[str, str]) -> None:
    write_cloud_properties(
        box, flow="type interpolated; interpolationSchemes { U cellPointFoo; }",
        sets=_straight(),
    )
    refused(
        box, foam_env,
        "Entry 'flow.interpolationSchemes.U': unknown interpolation scheme 'cellPointFoo'",
        line=line_of(box, "cellPointFoo"),
    )
    # the valid names are OpenFOAM's selection table of interpolation<vector>
    _, lines = check(box, foam_env)
    valid = re.search(r"Valid schemes: \d+\(([^)]*)\)", lines[0])
    assert valid and {"cell", "cellPoint", "cellPointFace"} <= set(valid.group(1).split())


def test_fast_cellpoint_false_is_accepted(box: Path, foam_env: dict[str, str]) -> None:
    write_cloud_properties(box, flow="type interpolated; fastCellPoint false;", sets=_straight())
    status, lines = check(box, foam_env)
    assert status == 0 and lines == [
        PREFIX + "ok: 1 fibres in 1 sets (no mesh: placement not checked)"
    ], lines


def test_rho_beyond_what_openfoam_reads(box: Path, foam_env: dict[str, str]) -> None:
    write_cloud_properties(box, flow=LINEAR, sets=_straight(body="rho 1e308;"))
    refused(
        box, foam_env, "ill defined primitiveEntry starting at keyword 'rho'",
        line=line_of(box, "rho 1e308"),
    )
    _, lines = check(box, foam_env)
    assert "a number beyond 1e300" in lines[0]


def test_overflowing_mass(box: Path, foam_env: dict[str, str]) -> None:
    write_cloud_properties(box, flow=LINEAR, sets=_straight(body="rho 1e300; d 100; l 1e5;"))
    refused(
        box, foam_env,
        "Fibre set bad, segment 0: the mass m = rho pi d^2 l/4 is not finite (inf)",
        line=line_of(box, "rho 1e300"),
    )


def test_sub_step_cap(box: Path, foam_env: dict[str, str]) -> None:
    """1e-12 s fibre steps in a 1e-4 s flow step: 1e8 sub-steps, refused at start
    (before: the solver ran 1e8 sub-steps per flow step without a word)."""
    write_cloud_properties(
        box, flow=LINEAR, sets=_straight(), time_step="type fixed; deltaT 1e-12;"
    )
    refused(
        box, foam_env,
        "Entry 'timeStep.deltaT' = 1e-12 s: 1e+08 fibre sub-steps per flow step of 0.0001 s"
        " (system/controlDict deltaT), more than timeStep.maxSubSteps = 10000.",
        line=line_of(box, "deltaT 1e-12"),
    )
    _, lines = check(box, foam_env)
    assert "Use a fibre time step of at least 1e-08 s" in lines[0], lines


@pytest.mark.parametrize("cap, ok", [("99", False), ("100", True)])
def test_max_sub_steps_boundary(cap: str, ok: bool, box: Path, foam_env: dict[str, str]) -> None:
    """deltaT 1e-6 s in a 1e-4 s flow step is exactly 100 sub-steps."""
    write_cloud_properties(
        box, flow=LINEAR, sets=_straight(),
        time_step=f"type fixed; deltaT 1e-6; maxSubSteps {cap};",
    )
    status, lines = check(box, foam_env)
    if ok:
        assert status == 0 and lines[-1].startswith(PREFIX + "ok: "), lines
    else:
        assert status == 1 and "100 fibre sub-steps" in lines[0], lines
        assert "more than timeStep.maxSubSteps = 99" in lines[0]


def test_max_sub_steps_must_be_positive(box: Path, foam_env: dict[str, str]) -> None:
    write_cloud_properties(
        box, flow=LINEAR, sets=_straight(), time_step="type flow; maxSubSteps 0;"
    )
    refused(box, foam_env, "Entry 'timeStep.maxSubSteps' = 0: must be >= 1")


@pytest.mark.parametrize(
    "entry, message",
    [
        (
            "g (0 -9.81);",
            "Entry 'g' in fiberCloudProperties = ( 0 -9.81 ): must be a vector (x y z)",
        ),
        ("SET segments 7.5;", "Entry 'segments' in bad = 7.5: must be an integer"),
    ],
)
def test_value_of_the_wrong_type(
    entry: str, message: str, box: Path, foam_env: dict[str, str]
) -> None:
    """Before: OpenFOAM's 'Wrong token type' naming neither the entry nor its value."""
    in_set = entry.startswith("SET ")
    sets = _straight(body=entry[4:] if in_set else "")
    write_cloud_properties(box, flow=LINEAR, sets=sets, extra="" if in_set else entry)
    refused(box, foam_env, message, line=line_of(box, entry[4:] if in_set else entry))


# --------------------------------------------------------------------------- #
# shape files
# --------------------------------------------------------------------------- #
def _file_set(case: Path, rows: str) -> Path:
    path = case / "constant" / "fibres.dat"
    path.write_text(rows)
    sets = """
    bad
    {
        segments 2; d 50e-6; l 1e-3; rho 1380; forces (viscousDrag);
        shape file; file "<constant>/fibres.dat";
    }
"""
    write_cloud_properties(case, flow=LINEAR, sets=sets)
    return path


def _two_segment_rows(x0: float) -> np.ndarray:
    """A straight 2-segment fibre along x, its joint at x0 (l = 1e-3 m)."""
    return np.array([
        [x0 - 5e-4, 0.05, 0.05, 1, 0, 0],
        [x0 + 5e-4, 0.05, 0.05, 1, 0, 0],
    ])


def test_shape_file_comment_lines_are_accepted(box: Path, foam_env: dict[str, str]) -> None:
    """numpy.savetxt's '#' header, a '//' line and blank lines are skipped (before: an
    error naming neither file nor line)."""
    path = box / "constant" / "fibres.dat"
    rows = np.vstack([_two_segment_rows(0.04), _two_segment_rows(0.06)])
    np.savetxt(path, rows, header="rx ry rz zx zy zz\nsecond header line")
    text = path.read_text()
    assert text.startswith("# rx")
    _file_set(box, text.replace("\n", "\n\n// a comment\n", 1) + "\n   \n")
    status, lines = check(box, foam_env)
    assert status == 0 and lines == [
        PREFIX + "ok: 2 fibres in 1 sets (no mesh: placement not checked)"
    ], lines
    run(["blockMesh"], box, foam_env)
    status, lines = check(box, foam_env)
    assert status == 0 and lines == [PREFIX + "ok: 2 fibres in 1 sets (mesh checked)"], lines
    run(["fiberIcoFoam"], box, foam_env)


@pytest.mark.parametrize(
    "bad_row, message",
    [
        ("0.05 0.05 0.05 1 0", "5 numbers; every line has 6 'rx ry rz zx zy zz' or every line 9"),
        ("0.05 0.05 0.05 1 0 zero", "expected numbers 'rx ry rz zx zy zz [yx yy yz]', got"),
    ],
)
def test_shape_file_errors_name_file_and_line(
    bad_row: str, message: str, box: Path, foam_env: dict[str, str]
) -> None:
    good = "\n".join(" ".join(f"{v:.17g}" for v in r) for r in _two_segment_rows(0.05))
    path = _file_set(box, f"# rx ry rz zx zy zz\n{good}\n\n{bad_row}\n")
    refused(box, foam_env, f"File {path} (shape file of fibre set bad), line 5: {message}")


# --------------------------------------------------------------------------- #
# the checker itself
# --------------------------------------------------------------------------- #
def test_without_mesh_placement_is_not_checked(box: Path, foam_env: dict[str, str]) -> None:
    write_cloud_properties(
        box, flow=LINEAR, sets=_straight(placement="type points; points ((0.5 0.05 0.05));")
    )
    status, lines = check(box, foam_env)
    assert status == 0 and lines == [
        PREFIX + "ok: 1 fibres in 1 sets (no mesh: placement not checked)"
    ], lines
    run(["blockMesh"], box, foam_env)
    status, lines = check(box, foam_env)
    assert status == 1 and len(lines) == 1 and "outside the mesh" in lines[0], lines


def test_warnings_once_per_set(box: Path, foam_env: dict[str, str]) -> None:
    """In a liquid (eta = 1000 kg/m3 x 1e-5 m2/s) the thesis fibre's response time is
    far below the flow step 1e-4 s; with explicit elastic moments at E = 10 GPa the
    step is 160 times the limit 2/omega_max = 6.14e-7 s of docs/model.md 9.9."""
    elastic = "forces (viscousDrag elasticJoints); elasticJoints { E 1e10; moments explicit; }"
    sets = _straight("rigid") + _straight("flexible", body=elastic)
    write_cloud_properties(box, flow=LINEAR, sets=sets)
    p = box / "constant" / "fiberCloudProperties"
    p.write_text(p.read_text().replace("rhoFluid 1.2;", "rhoFluid 1000;"))
    status, lines = check(box, foam_env)
    assert status == 0, lines
    warnings = [line for line in lines if line.startswith(PREFIX + "warning: ")]
    tau_lines = [w for w in warnings if "translational response time" in w]
    el_lines = [w for w in warnings if "explicit elastic moments" in w]
    assert len(tau_lines) == 2 and len(el_lines) == 1 and len(warnings) == 3, warnings
    assert "Fibre set rigid" in tau_lines[0] and "Fibre set flexible" in tau_lines[1]

    # m/A with A = 3 pi eta l max(X^A, Y^A): Cox's equivalent aspect ratio
    # r_e = 1.24 r/sqrt(ln r) and the prolate-spheroid Y^A (Kim & Karrila 3.3)
    nu = float(re.search(r"nu\s+([0-9.eE+-]+)", (box / "constant" / "transportProperties")
                         .read_text()).group(1))
    eta, d, seg, rho = 1000 * nu, 50e-6, 1e-3, 1380.0
    r = seg / d
    re_ = 1.24 * r / math.sqrt(math.log(r))
    e = math.sqrt(1 - 1 / re_**2)
    L = math.log((1 + e) / (1 - e))
    ya = 16 * e**3 / 3 / (2 * e + (3 * e**2 - 1) * L)
    xa = 8 * e**3 / 3 / (-2 * e + (1 + e**2) * L)
    tau = rho * math.pi * d * d / 4 * seg / (3 * math.pi * eta * seg * max(xa, ya))
    got = float(re.search(r"response time m/A = ([0-9.e+-]+) s", tau_lines[0]).group(1))
    assert got == pytest.approx(tau, rel=1e-5)
    limit = float(re.search(r"2/omega_max = ([0-9.e+-]+) s", el_lines[0]).group(1))
    assert limit == pytest.approx(6.14e-7, rel=2e-3)

    run(["blockMesh"], box, foam_env)
    status, lines = check(box, foam_env)
    assert status == 0 and len([w for w in lines if "warning" in w]) == 3, lines
    out = run(["fiberIcoFoam"], box, foam_env).stdout
    assert out.count("FOAM Warning") == 3
    assert out.count("exceeds the stability limit of explicit elastic moments") == 1


def test_write_initial_state(box: Path, foam_env: dict[str, str]) -> None:
    """The initial state at the start time: a straight fibre of N = 7 equal segments
    placed at P has its centres at P + (i - 3) l x (centre of mass at P)."""
    from foamfiber._results import read_state

    write_cloud_properties(box, flow=LINEAR, sets=_straight("s"))
    status, lines = check(box, foam_env, "-writeInitialState")
    assert status == 1 and "needs the mesh" in lines[0], lines
    run(["blockMesh"], box, foam_env)
    before = _tree(box)
    status, lines = check(box, foam_env, "-writeInitialState")
    assert status == 0, lines
    root = box / "postProcessing" / "fiberCloud" / "initialState"
    assert [p.name for p in root.iterdir()] == ["0"]
    state = read_state(box, "0", root=root)["s"]
    expected = np.array([[0.05 + (i - 3) * 1e-3, 0.05, 0.05] for i in range(7)])
    np.testing.assert_allclose(state.centre[0], expected, rtol=0, atol=1e-15)
    assert [p for p in _tree(box) if p not in before and not p.startswith("postProcessing")] == []


def test_example_dictionary_as_is(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """etc/caseDicts/fiberCloudProperties, copied as it is: accepted by the checker
    without and with the mesh and run by the solver for a few steps."""
    case = copy_tutorial("cavity", tmp_path)
    coarsen_cavity(case, 20)
    set_control(case, endTime="0.008", deltaT="0.004", writeControl="timeStep", writeInterval="2")
    shutil.copy(ROOT / "etc" / "caseDicts" / "fiberCloudProperties", case / "constant")
    status, lines = check(case, foam_env)
    assert status == 0 and lines[-1] == (
        PREFIX + "ok: 12 fibres in 3 sets (no mesh: placement not checked)"
    ), lines
    run(["blockMesh"], case, foam_env)
    status, lines = check(case, foam_env)
    assert status == 0 and lines[-1] == PREFIX + "ok: 12 fibres in 3 sets (mesh checked)", lines
    run(["fiberIcoFoam"], case, foam_env)
    from foamfiber._results import read_state

    state = read_state(case, "0.008")
    counts = {name: s.n_fibers for name, s in state.items()}
    assert counts == {"straightFibers": 10, "zigzagFibers": 1, "flexibleFibers": 1}


def test_example_dictionary_lists_every_keyword() -> None:
    """Every keyword the C++ reads (the lists of checkKeywords, the force terms, the
    elasticJoints keywords) appears in etc/caseDicts/fiberCloudProperties."""
    example = (ROOT / "etc" / "caseDicts" / "fiberCloudProperties").read_text()
    words = set(re.findall(r"[A-Za-z_(][A-Za-z0-9_()]*", example))
    src = ROOT / "src" / "fiberCloud"
    keywords: set[str] = set()
    for path in [*src.rglob("*.C")]:
        if "lnInclude" in path.parts:
            continue
        text = path.read_text()
        for block in re.findall(r"wordList\s*\(\s*\{([^}]*)\}", text):
            keywords |= set(re.findall(r'"([^"]+)"', block))
        for block in re.findall(r"(?:forceNames|elasticKeywords)\s*\(\s*\{([^}]*)\}", text):
            keywords |= set(re.findall(r'"([^"]+)"', block))
    assert {"maxSubSteps", "fastCellPoint", "angle", "elasticJoints"} <= keywords
    missing = sorted(k for k in keywords if k not in words)
    assert not missing, f"not documented in etc/caseDicts/fiberCloudProperties: {missing}"
