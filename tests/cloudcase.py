"""Helpers for tests that run fiberIcoFoam on small cases."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np

from foamfiber._results import FiberSetState, initial_state_root, read_state

ROOT = Path(__file__).resolve().parents[1]
TUTORIALS = ROOT / "tutorials"

HEADER = """FoamFile
{
    version     2.0;
    format      ascii;
    class       dictionary;
    object      fiberCloudProperties;
}
"""

DEFAULT_SET = """
        segments        7;
        d               50e-6;
        l               1e-3;
        rho             1380;
        forces          (viscousDrag dynamicDrag strainTorque);
        rotationalInertia cylinder;
        initialVelocity fluid;
"""


def _top_level_keywords(text: str) -> set[str]:
    """Keywords of the top-level entries of a dictionary body ``text``."""
    keys: set[str] = set()
    depth, start = 0, True
    for token in text.replace("{", " { ").replace("}", " } ").replace(";", " ; ").split():
        if token == "{":
            depth += 1
        elif token == "}":
            depth -= 1
            start = depth == 0
        elif token == ";":
            start = depth == 0
        elif start and depth == 0:
            keys.add(token)
            start = False
    return keys


def without_entries(base: str, body: str) -> str:
    """``base`` without its one-line entries whose keyword ``body`` gives again (a
    duplicate keyword is an error in the cloud's dictionary)."""
    given = _top_level_keywords(body)
    return "".join(
        line + "\n"
        for line in base.splitlines()
        if not (line.split() and line.split()[0].rstrip(";") in given)
    )


def fiber_set(name: str, body: str, placement: str, *, base: str = DEFAULT_SET) -> str:
    """Text of one entry of ``fiberSets``: ``base`` with the entries that ``body``
    gives again left out (a duplicate keyword is an error in the dictionary)."""
    base = without_entries(base, body)
    return f"""
    {name}
    {{{base}{body}
        placement
        {{
{placement}
        }}
    }}
"""


def write_cloud_properties(
    case: Path,
    *,
    flow: str,
    sets: str,
    extra: str = "",
    time_step: str = "type flow;",
) -> None:
    """Write ``constant/fiberCloudProperties`` of a test scene."""
    scene = without_entries(
        f"""rhoFluid 1.2;
timeStep {{ {time_step} }}
wallInteraction remove;
""",
        extra,
    )
    text = (
        HEADER
        + f"""
flow
{{
{flow}
}}
{scene}{extra}
fiberSets
{{
{sets}
}}
"""
    )
    (case / "constant" / "fiberCloudProperties").write_text(text)


def copy_tutorial(name: str, dst: Path, *, restore_zero: bool = True) -> Path:
    """Copy a tutorial into ``dst`` without its run output; ``0`` restored from ``0.orig``."""
    case = dst / name
    shutil.copytree(
        TUTORIALS / name,
        case,
        ignore=shutil.ignore_patterns(
            "0", "0.[0-9]*", "[1-9]*", "log.*", "VTK", "images", "polyMesh", "case.foam", "runs"
        ),
    )
    if restore_zero:
        shutil.copytree(case / "0.orig", case / "0")
    return case


def coarsen_cavity(case: Path, cells: int) -> None:
    """Replace the cavity tutorial's 100x100 mesh by ``cells`` x ``cells``."""
    bm = case / "system" / "blockMeshDict"
    bm.write_text(bm.read_text().replace("(100 100 1)", f"({cells} {cells} 1)"))


def run(
    app: list[str], case: Path, env: dict[str, str], *, check: bool = True
) -> subprocess.CompletedProcess[str]:
    """Run an OpenFOAM application on ``case``; log kept in the case."""
    proc = subprocess.run(
        [*app, "-case", str(case)], env=env, capture_output=True, text=True, check=False
    )
    (case / f"log.{Path(app[0]).name}").write_text(proc.stdout + proc.stderr)
    if check and proc.returncode != 0:
        raise AssertionError(
            f"{' '.join(app)} failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n"
            f"{proc.stderr[-3000:]}"
        )
    return proc


def set_control(case: Path, **entries: str) -> None:
    """Set top-level entries of ``system/controlDict`` (text edit, keeps the rest)."""
    path = case / "system" / "controlDict"
    lines = path.read_text().splitlines()
    for key, value in entries.items():
        for i, line in enumerate(lines):
            if line.split() and line.split()[0] == key:
                lines[i] = f"{key} {value};"
                break
        else:
            lines.append(f"{key} {value};")
    path.write_text("\n".join(lines) + "\n")


def write_linear_U(case: Path, env: dict[str, str], U0: np.ndarray, G: np.ndarray) -> None:
    """Write ``0/U`` = U0 + G x at cell centres and boundary face centres.

    G is the velocity gradient, G[a, b] = du_a/dx_b; boundaries become
    fixedValue with the exact face values.
    """
    import foamlib

    run(["postProcess", "-func", "writeCellCentres", "-time", "0"], case, env)
    C = foamlib.FoamFieldFile(case / "0" / "C")
    U = foamlib.FoamFieldFile(case / "0" / "U")
    U.internal_field = U0 + np.asarray(C.internal_field) @ G.T
    for patch in list(C.boundary_field):
        xf = np.asarray(C.boundary_field[patch]["value"])
        U.boundary_field[patch] = {"type": "fixedValue", "value": U0 + xf @ G.T}
    for name in ("C", "Cx", "Cy", "Cz"):
        (case / "0" / name).unlink()


def initial_state(case: Path, env: dict[str, str]) -> dict[str, FiberSetState]:
    """The cloud as constructed at the start time, before any step.

    The solver writes nothing into the start time (OpenFOAM's convention), so the
    initial state is ``checkFiberCloud -writeInitialState``'s
    ``postProcessing/fiberCloud/initialState/<start>`` (written by the cloud's
    ``writeStateTo``, the writer of every time folder).
    """
    run(["checkFiberCloud", "-writeInitialState"], case, env)
    root = initial_state_root(case)
    (start,) = [p.name for p in root.iterdir()]
    return read_state(case, start, root=root)


def expect_clean_failure(case: Path, env: dict[str, str], message: str, label: str = "") -> None:
    """Run fiberIcoFoam on ``case`` and assert a clean failure: a non-zero exit, the
    message in the output, no new time folder and ``0/`` untouched."""
    before = sorted(p.name for p in case.iterdir())
    zero_before = sorted(p.name for p in (case / "0").iterdir())
    proc = run(["fiberIcoFoam"], case, env, check=False)
    out = proc.stdout + proc.stderr
    prefix = f"{label}: " if label else ""
    assert proc.returncode != 0, f"{prefix}exit 0\n{out[-2000:]}"
    assert message in out, f"{prefix}message {message!r} not in:\n{out[-2000:]}"
    after = sorted(p.name for p in case.iterdir() if p.name != "log.fiberIcoFoam")
    assert after == before
    assert sorted(p.name for p in (case / "0").iterdir()) == zero_before
