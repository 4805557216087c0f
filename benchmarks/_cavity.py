"""The 100x100 lid-driven cavity of tutorials/cavity as a benchmark case.

A spun-up flow (Debian's icoFoam from rest to ``t_spin``, the tutorial's mesh,
schemes and time step) is made once per run and copied into each case as its
time 0; fibres are straight, 7 segments, placed `box` in the mid-plane; a
parcel case is given exactly the segment centres fiberIcoFoam writes at t = 0.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import _common as C

DT = 0.004          # the tutorial's flow time step [s]
N_SEG = 7
D, L, RHO = 50e-6, 1e-3, 1380.0
Z_MID = 0.005       # mid-plane of the one-cell-deep mesh [m]


def spin_up(
    tmp: Path,
    t_spin: float,
    *,
    cells: int | None = None,
    delta_t: float | None = None,
    name: str = "cavity-spinup",
) -> Path:
    """A cavity case whose time 0 holds the flow icoFoam reached at t_spin.

    ``cells``: the mesh refined to ``cells`` x ``cells`` (default: the tutorial's
    100 x 100); ``delta_t``: the flow time step (default: the tutorial's).
    """
    base = tmp / name
    if base.exists():
        shutil.rmtree(base)
    shutil.copytree(C.CAVITY / "system", base / "system")
    shutil.copytree(C.CAVITY / "0.orig", base / "0")
    (base / "constant").mkdir()
    shutil.copy(C.CAVITY / "constant" / "transportProperties", base / "constant")
    if cells is not None:
        bmd = base / "system" / "blockMeshDict"
        txt = bmd.read_text()
        if "(100 100 1)" not in txt:
            raise RuntimeError(f"{bmd}: no '(100 100 1)' cells entry to refine")
        bmd.write_text(txt.replace("(100 100 1)", f"({cells} {cells} 1)"))
    cd = base / "system" / "controlDict"
    if delta_t is not None:
        C.set_foam_entry(cd, "deltaT", f"{delta_t:g}")
    for k, v in (("application", "icoFoam"), ("endTime", f"{t_spin:g}"),
                 ("writeControl", "runTime"), ("writeInterval", f"{t_spin:g}"),
                 ("writeFormat", "binary"), ("writePrecision", "17")):
        C.set_foam_entry(cd, k, v)
    C.run(["blockMesh", "-case", str(base)])
    C.run(["icoFoam", "-case", str(base)])
    spun = base / f"{t_spin:g}"
    shutil.rmtree(base / "0")
    (base / "0").mkdir()
    for f in ("U", "p"):
        txt = (spun / f).read_bytes()
        (base / "0" / f).write_bytes(txt.replace(f'location    "{t_spin:g}";'.encode(),
                                                 b'location    "0";'))
    for p in base.iterdir():
        if p.is_dir() and p.name not in ("0", "constant", "system"):
            shutil.rmtree(p)
    return base


def new_case(base: Path, case: Path, n_steps: int) -> Path:
    """A copy of the spun-up case that runs n_steps flow steps and writes nothing."""
    if case.exists():
        shutil.rmtree(case)
    shutil.copytree(base, case)
    cd = case / "system" / "controlDict"
    for k, v in (("startFrom", "startTime"), ("startTime", "0"),
                 ("endTime", f"{n_steps * DT:.10g}"), ("deltaT", f"{DT:g}"),
                 ("writeControl", "timeStep"), ("writeInterval", "1000000")):
        C.set_foam_entry(cd, k, v)
    return case


def write_fibres(case: Path, n_fibres: int, *, frozen: bool, seed: int = 1,
                 initial_fluid: bool = True) -> None:
    """constant/fiberCloudProperties for fiberIcoFoam: n_fibres straight fibres
    of 7 segments, `placement box` in [0.01, 0.09]^2 of the mid-plane, along
    (1 1 0) (the same set-up for every count; a `shape file` would allow random
    directions, and was quadratic to read before commit 13ed402)."""
    flow = "type interpolated; frozen true;" if frozen else "type interpolated;"
    props = C.foam_header("dictionary", "fiberCloudProperties", "constant") + f"""
rhoFluid        1.2;
flow {{ {flow} interpolationSchemes {{ U cellPoint; }} }}
timeStep {{ type flow; }}
wallInteraction rebound;
output {{ vtk false; log true; }}
fiberSets
{{
    fibres
    {{
        segments {N_SEG}; d {D}; l {L}; rho {RHO};
        shape straight; direction (1 1 0);
        placement
        {{
            type box; count {n_fibres}; seed {seed};
            min (0.01 0.01 {Z_MID}); max (0.09 0.09 {Z_MID});
        }}
        forces (viscousDrag dynamicDrag strainTorque);
        cD 1; rotationalInertia cylinder;
        initialVelocity {"fluid" if initial_fluid else "zero"};
    }}
}}
"""
    (case / "constant" / "fiberCloudProperties").write_text(props)
