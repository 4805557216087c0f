"""Fibre results of a case as numpy arrays.

fiberIcoFoam writes, at every write time, the state of every segment to
``<time>/lagrangian/<cloud>/`` (fields ``centre``, ``axis``, ``U``, ``omega``,
``jointForce``, ``setId``, ``fiberId``, ``segmentId``, ``status``, ``d``, ``l``,
``Re``, ordered fibre-major within each set) and the set names to
``<time>/uniform/<cloud>State``. This module reads them back, grouped by fibre
set, with shapes ``(F, N, ...)`` for ``F`` fibres of ``N`` segments.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

__all__ = ["FiberSetState", "read_field", "read_state", "written_times"]

_HEADER_END = re.compile(rb"^// \*.*$", re.MULTILINE)


def written_times(case: Path, cloud: str = "fiberCloud") -> list[str]:
    """Return the names of the time folders holding a fibre state, by time.

    Parameters
    ----------
    case
        Case folder.
    cloud
        Cloud name.

    Returns
    -------
    list of str
        Time folder names, ascending in time.

    """
    out = []
    for p in Path(case).iterdir():
        try:
            value = float(p.name)
        except ValueError:
            continue
        if (p / "lagrangian" / cloud / "fiberId").is_file():
            out.append((value, p.name))
    return [name for _, name in sorted(out)]


def _split_header(raw: bytes) -> tuple[dict[str, str], bytes]:
    m = _HEADER_END.search(raw)
    if m is None:
        raise ValueError("no OpenFOAM header end line ('// * * *')")
    head = raw[: m.start()].decode(errors="replace")
    fields = dict(re.findall(r"^\s*(\w+)\s+([^;]+);", head, re.MULTILINE))
    return fields, raw[m.end() :]


def read_field(path: Path) -> NDArray[np.float64] | NDArray[np.int64]:
    """Read a lagrangian IOField written by OpenFOAM (ascii or binary).

    Parameters
    ----------
    path
        File of class ``scalarField``, ``labelField`` or ``vectorField``.

    Returns
    -------
    numpy.ndarray
        Shape ``(n,)`` for scalars and labels (int64), ``(n, 3)`` for vectors.

    Raises
    ------
    ValueError
        If the file is not such a field.

    """
    raw = Path(path).read_bytes()
    header, body = _split_header(raw)
    cls = header.get("class", "")
    ncomp = {"scalarField": 1, "labelField": 1, "vectorField": 3}.get(cls)
    if ncomp is None:
        raise ValueError(f"{path}: unsupported class '{cls}'")
    is_label = cls == "labelField"
    body = body.lstrip()
    # Uniform compact form: N{value}
    m = re.match(rb"(\d+)\s*\{\s*(.*?)\s*\}", body, re.DOTALL)
    if m:
        n = int(m.group(1))
        vals = np.array(m.group(2).strip(b"()").split(), dtype=float)
        arr = np.tile(vals, (n, 1)) if ncomp == 3 else np.full(n, vals[0])
        return arr.astype(np.int64) if is_label else arr
    m = re.match(rb"(\d+)\s*\(", body)
    if m is None:
        raise ValueError(f"{path}: no list 'N (' found")
    n = int(m.group(1))
    data = body[m.end() :]
    if header.get("format", "ascii").strip() == "binary":
        dtype = np.int32 if is_label else np.float64
        count = n * ncomp
        arr = np.frombuffer(data[: count * np.dtype(dtype).itemsize], dtype=dtype)
        arr = arr.astype(np.int64) if is_label else arr.copy()
    else:
        text = data[: data.rfind(b")")].replace(b"(", b" ").replace(b")", b" ")
        arr = np.array(text.split(), dtype=np.int64 if is_label else np.float64)
    if arr.size != n * ncomp:
        raise ValueError(f"{path}: {arr.size} numbers for {n} entries of {ncomp}")
    return arr.reshape(n, 3) if ncomp == 3 else arr


@dataclass(frozen=True)
class FiberSetState:
    """State of one fibre set at one time.

    Attributes
    ----------
    name
        Set name (its keyword in ``fiberSets``).
    fiber_id
        Identifier of each fibre within the set, shape ``(F,)``.
    status
        0 free, 1 stuck at a wall, shape ``(F,)``.
    centre
        Segment centres of mass [m], shape ``(F, N, 3)``.
    axis
        Unit segment axes (start to end point), shape ``(F, N, 3)``.
    velocity
        Segment velocities [m/s], shape ``(F, N, 3)``.
    omega
        Segment angular velocities [1/s], shape ``(F, N, 3)``.
    joint_force
        Connectivity force at each segment's end point [N], shape ``(F, N, 3)``
        (zero for the last segment).
    reynolds
        Segment Reynolds number of the last step, shape ``(F, N)``.
    d
        Segment diameters [m], shape ``(N,)``.
    length
        Segment lengths [m], shape ``(N,)``.

    """

    name: str
    fiber_id: NDArray[np.int64]
    status: NDArray[np.int64]
    centre: NDArray[np.float64]
    axis: NDArray[np.float64]
    velocity: NDArray[np.float64]
    omega: NDArray[np.float64]
    joint_force: NDArray[np.float64]
    reynolds: NDArray[np.float64]
    d: NDArray[np.float64]
    length: NDArray[np.float64]

    @property
    def n_fibers(self) -> int:
        """Number of fibres ``F``."""
        return int(self.centre.shape[0])

    @property
    def n_segments(self) -> int:
        """Segments per fibre ``N``."""
        return int(self.centre.shape[1])

    def joints(self) -> NDArray[np.float64]:
        """Joint points in order along each fibre [m], shape ``(F, N + 1, 3)``.

        Point 0 is the start of segment 0, point ``N`` the end of segment
        ``N-1``; inner points are the mid-points of the end of segment ``i-1``
        and the start of segment ``i`` (they coincide when the joints close).
        """
        half = 0.5 * self.length[None, :, None] * self.axis
        start = self.centre - half
        end = self.centre + half
        inner = 0.5 * (end[:, :-1] + start[:, 1:])
        return np.concatenate([start[:, :1], inner, end[:, -1:]], axis=1)

    def joint_gaps(self) -> NDArray[np.float64]:
        """Joint gaps ``|P_{i+1} - E_i|`` [m], shape ``(F, N - 1)``."""
        half = 0.5 * self.length[None, :, None] * self.axis
        return np.linalg.norm(
            (self.centre[:, 1:] - half[:, 1:]) - (self.centre[:, :-1] + half[:, :-1]), axis=-1
        )

    def end_to_end(self) -> NDArray[np.float64]:
        """End-to-end length of each fibre [m], shape ``(F,)``."""
        j = self.joints()
        return np.linalg.norm(j[:, -1] - j[:, 0], axis=-1)


def read_state(case: Path, time: str, cloud: str = "fiberCloud") -> dict[str, FiberSetState]:
    """Read the fibre state written at one time, grouped by fibre set.

    Parameters
    ----------
    case
        Case folder.
    time
        Time folder name, e.g. ``"0.1"``.
    cloud
        Cloud name.

    Returns
    -------
    dict of str to FiberSetState
        One entry per fibre set, in the order of ``fiberSets``.

    Raises
    ------
    FileNotFoundError
        If no fibre state is written at that time.

    """
    folder = Path(case) / time / "lagrangian" / cloud
    if not (folder / "fiberId").is_file():
        raise FileNotFoundError(f"{folder}: no fibre state written at time {time}")
    names = _set_names(Path(case) / time / "uniform" / f"{cloud}State")
    f = {
        k: read_field(folder / k)
        for k in (
            "centre", "axis", "U", "omega", "jointForce", "setId", "fiberId",
            "segmentId", "status", "d", "l", "Re",
        )
    }
    out: dict[str, FiberSetState] = {}
    for si, name in enumerate(names):
        sel = np.flatnonzero(f["setId"] == si)
        seg = f["segmentId"][sel]
        n_seg = int(seg.max()) + 1 if sel.size else 0
        n_fib = sel.size // n_seg if n_seg else 0

        def shaped(
            a: NDArray[np.float64], sel: NDArray[np.intp] = sel, nf: int = n_fib, ns: int = n_seg
        ) -> NDArray[np.float64]:
            return a[sel].reshape((nf, ns) + a.shape[1:])

        out[name] = FiberSetState(
            name=name,
            fiber_id=f["fiberId"][sel][::n_seg] if n_seg else np.zeros(0, np.int64),
            status=f["status"][sel][::n_seg] if n_seg else np.zeros(0, np.int64),
            centre=shaped(f["centre"]),
            axis=shaped(f["axis"]),
            velocity=shaped(f["U"]),
            omega=shaped(f["omega"]),
            joint_force=shaped(f["jointForce"]),
            reynolds=shaped(f["Re"]),
            d=f["d"][sel][:n_seg],
            length=f["l"][sel][:n_seg],
        )
    return out


def _set_names(path: Path) -> list[str]:
    text = path.read_text()
    m = re.search(r"^sets\s+\d*\s*\(([^)]*)\)\s*;", text, re.MULTILINE)
    if m is None:
        raise ValueError(f"{path}: no 'sets' entry")
    return m.group(1).split()
