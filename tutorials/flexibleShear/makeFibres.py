"""Write the shape file of every fibre set of constant/fiberCloudProperties.

Each set holds one fibre of N segments (``segments``, ``l`` of the dictionary):
the initial fibre of docs/model.md 9.10 (foamfiber.reference.forgacs_mason_study),
0.2 rad into the compressional quadrant of u = (gammadot y, 0, 0) with its last
three joints bent by 0.03 rad each, centred at x = y = 0; set k (in the order
of fiberSets) at z = 1 mm + k 2 mm. Six columns per segment (rx ry rz zx zy zz):
the solver makes the frames by parallel transport, as the study does.

Usage: python makeFibres.py [CASE]
"""

from __future__ import annotations

import sys
from pathlib import Path

from foamfiber import (
    expand_path,
    forgacs_mason_shape,
    merged_set,
    read_dictionary,
    write_shape_file,
)

Z0, DZ = 1e-3, 2e-3  # [m]


def main(case: Path) -> int:
    """Write the shape files; print one line per set."""
    props = read_dictionary(case / "constant" / "fiberCloudProperties")
    for k, name in enumerate(props["fiberSets"]):
        entries, _ = merged_set(props, name)
        n, seg = int(entries["segments"]), float(entries["l"])
        r, z = forgacs_mason_shape(n, seg, centre=(0.0, 0.0, Z0 + k * DZ))
        path = write_shape_file(expand_path(str(entries["file"]), case), r, z)
        print(f"{name:8s} z = {1e3 * (Z0 + k * DZ):4.1f} mm  {path.relative_to(case)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()))
