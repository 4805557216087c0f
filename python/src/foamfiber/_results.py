"""Fibre results of a case read from its files, grouped by fibre set.

The solver's ``<time>/lagrangian/<cloud>/`` fields and ``uniform/<cloud>State``
read back: one time with :func:`read_state` (shapes ``(F, N, ...)``), every
written time with :func:`read_results` (``(T, F, N, ...)``), into the data
classes of :mod:`foamfiber._fibersets` (re-exported here), which hold the derived
quantities. ``F`` is the union of the fibre identifiers over the times; a fibre
absent at a time (removed, escaped) is NaN there, ``status`` -1, ``present``
False (python/README.md, "Results"). Segments are read by (set, fibre id,
segment), whatever their order in the files (a reconstructed parallel run).
SI units, angles in radians.
"""

from __future__ import annotations

import gzip
import os
import re
import shutil
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from foamfiber._fibersets import (
    CONTACT_FIELDS,
    OPTIONAL_FIELDS,
    REQUIRED_FIELDS,
    FiberSetSeries,
    FiberSetState,
    Results,
    assemble_series,
)
from foamfiber._paths import case_path
from foamfiber._run import has_mesh, run_application
from foamfiber._validate import InvalidParameterError, check
from foamfiber.reference._vocabulary import case_keyword

__all__ = [
    "CONTACT_FIELDS",
    "OPTIONAL_FIELDS",
    "REQUIRED_FIELDS",
    "FiberSetSeries",
    "FiberSetState",
    "Results",
    "assemble_series",
    "initial_state",
    "initial_state_root",
    "read_field",
    "read_results",
    "read_state",
    "written_times",
]

_HEADER_END = re.compile(rb"^// \*.*$", re.MULTILINE)

FieldReader = Callable[[Path], "NDArray[np.float64] | NDArray[np.int64]"]


def _file(folder: Path, name: str) -> Path | None:
    """``folder/name``, or ``folder/name.gz`` (``writeCompression on``), or None."""
    for p in (folder / name, folder / f"{name}.gz"):
        if p.is_file():
            return p
    return None


def _complete(time_dir: Path, cloud: str) -> bool:
    """Whether a time folder holds a complete fibre state.

    The cloud writes its state dictionary ``uniform/<cloud>State`` last, so
    a folder with ``fiberId`` but no state dictionary is an interrupted write.
    """
    return (
        _file(time_dir / "lagrangian" / cloud, "fiberId") is not None
        and _file(time_dir / "uniform", f"{cloud}State") is not None
    )


def written_times(case: str | os.PathLike[str], cloud: str = "fiberCloud") -> list[str]:
    """Return the names of the time folders of ``case`` with a complete fibre state, by time.

    Not the start time (the solver writes none there; see :func:`initial_state_root`).
    """
    out = []
    for p in Path(case).iterdir():
        try:
            value = float(p.name)
        except ValueError:
            continue
        if _complete(p, cloud):
            out.append((value, p.name))
    return [name for _, name in sorted(out)]


def initial_state_root(case: str | os.PathLike[str], cloud: str = "fiberCloud") -> Path:
    """Return ``<case>/postProcessing/<cloud>/initialState``, for ``-writeInitialState``.

    ``checkFiberCloud`` writes there a time folder named by the start time:
    ``read_state(case, start, root=initial_state_root(case))`` reads it.
    """
    return Path(case) / "postProcessing" / cloud / "initialState"


def _split_header(raw: bytes) -> tuple[dict[str, str], bytes]:
    m = _HEADER_END.search(raw)
    if m is None:
        raise ValueError("no OpenFOAM header end line ('// * * *')")
    head = raw[: m.start()].decode(errors="replace")
    fields = dict(re.findall(r"^\s*(\w+)\s+([^;]+);", head, re.MULTILINE))
    return {k: v.strip().strip('"') for k, v in fields.items()}, raw[m.end() :]


_NCOMP = {"scalarField": 1, "labelField": 1, "vectorField": 3}
_BRACKETS = bytes.maketrans(b"()", b"  ")


def read_field(path: str | os.PathLike[str]) -> NDArray[np.float64] | NDArray[np.int64]:
    """Read a lagrangian IOField written by OpenFOAM.

    Every form the solver writes: ``writeFormat ascii`` or ``binary``,
    ``writeCompression on`` (a ``.gz`` file), and the compact uniform form
    ``N{value}``.

    Parameters
    ----------
    path
        File of class ``scalarField``, ``labelField`` or ``vectorField``
        (``.gz`` is decompressed).

    Returns
    -------
    numpy.ndarray
        Shape ``(n,)`` for scalars (float64) and labels (int64), ``(n, 3)``
        for vectors.

    Raises
    ------
    ValueError
        If the file is not such a field, naming the file.

    """
    path = Path(path)
    raw = path.read_bytes()
    if path.suffix == ".gz":
        raw = gzip.decompress(raw)
    try:
        return _parse_field(raw)
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from None


def _parse_field(raw: bytes) -> NDArray[np.float64] | NDArray[np.int64]:
    header, body = _split_header(raw)
    cls = header.get("class", "")
    ncomp = _NCOMP.get(cls)
    if ncomp is None:
        raise ValueError(f"unsupported class '{cls}' (allowed: {', '.join(_NCOMP)})")
    is_label = cls == "labelField"
    body = body.lstrip()
    # Uniform compact form: N{value}
    m = re.match(rb"(\d+)\s*\{\s*(.*?)\s*\}", body, re.DOTALL)
    if m:
        n = int(m.group(1))
        vals = np.array(m.group(2).translate(_BRACKETS).split(), dtype=float)
        arr = np.tile(vals, (n, 1)) if ncomp == 3 else np.full(n, vals[0])
        return arr.astype(np.int64) if is_label else arr
    m = re.match(rb"(\d+)\s*\(", body)
    if m is None and re.match(rb"0\s*(//|$)", body):
        # an empty list in binary form (``0`` without brackets): a processor
        # of a parallel run without segments, a cloud without fibres
        shape = (0, 3) if ncomp == 3 else (0,)
        return np.zeros(shape, np.int64) if is_label else np.zeros(shape, np.float64)
    if m is None:
        raise ValueError("no list 'N (' found")
    n = int(m.group(1))
    data = body[m.end() :]
    if header.get("format", "ascii") == "binary":
        arch = header.get("arch", "")
        label64 = "label=64" in arch
        dtype: np.dtype[Any] = np.dtype(
            (np.int64 if label64 else np.int32)
            if is_label
            else (np.float32 if "scalar=32" in arch else np.float64)
        )
        count = n * ncomp
        nbytes = count * np.dtype(dtype).itemsize
        if len(data) < nbytes:
            raise ValueError(f"binary list of {n} entries truncated")
        buf = np.frombuffer(data[:nbytes], dtype=dtype)
        arr = buf.astype(np.int64) if is_label else buf.astype(np.float64)
    else:
        text = data[: data.rfind(b")")].translate(_BRACKETS)
        if is_label:
            arr = np.array(text.split(), dtype=np.int64)
        else:
            arr = np.fromstring(text, dtype=np.float64, sep=" ")  # the C parser
    if arr.size != n * ncomp:
        raise ValueError(f"{arr.size} numbers for {n} entries of {ncomp}")
    return arr.reshape(n, 3) if ncomp == 3 else arr


def _foamlib_field(path: Path) -> NDArray[np.float64] | NDArray[np.int64]:
    """Read a field as :func:`read_field` does, through foamlib's public API (benchmark)."""
    from foamlib import FoamFile

    v = np.asarray(FoamFile(path)[None])
    return v.astype(np.int64) if v.dtype.kind in "iu" else v.astype(np.float64)


def read_state(
    case: str | os.PathLike[str],
    time: str,
    cloud: str = "fiberCloud",
    *,
    root: str | os.PathLike[str] | None = None,
) -> dict[str, FiberSetState]:
    """Read the fibre state written at one time, grouped by fibre set.

    Parameters
    ----------
    case
        Case folder.
    time
        Time folder name, e.g. ``"0.1"``.
    cloud
        Cloud name.
    root
        Folder holding the time folder; ``case`` when None. The initial state
        that ``checkFiberCloud -writeInitialState`` writes is read with
        ``root=initial_state_root(case)`` and ``time`` the start time's name.

    Returns
    -------
    dict of str to FiberSetState
        One entry per fibre set, in the order of ``fiberSets``.

    Raises
    ------
    FileNotFoundError
        If no complete fibre state is written at that time (no
        ``lagrangian/<cloud>/fiberId`` or no ``uniform/<cloud>State``, either
        possibly ``.gz``).
    ValueError
        If a field is unreadable or its size does not match ``setId``, or a
        fibre does not have the segments ``0 .. N-1`` exactly once each.

    Notes
    -----
    The segments are read by their keys (``fiberId``, ``segmentId``), not by
    their order in the files: a case reconstructed from a parallel run (whose
    fields are the processors' lists one after the other) reads as the serial
    run of the same state.

    """
    return _read_state(Path(case) if root is None else Path(root), time, cloud, read_field)


def _read_state(base: Path, time: str, cloud: str, reader: FieldReader) -> dict[str, FiberSetState]:
    folder = base / time / "lagrangian" / cloud
    state_file = _file(base / time / "uniform", f"{cloud}State")
    if _file(folder, "fiberId") is None or state_file is None:
        missing = folder / "fiberId" if state_file is not None else f"uniform/{cloud}State"
        raise FileNotFoundError(
            f"{base / time}: no complete fibre state written at time {time} (no {missing})"
        )
    names, entries = _read_state_dict(state_file)
    counters = {k: v for k, v in entries.items() if isinstance(v, Mapping)}
    f: dict[str, NDArray[Any]] = {}
    for k in REQUIRED_FIELDS:
        p = _file(folder, k)
        if p is None:
            raise FileNotFoundError(f"{folder / k}: field missing from the fibre state")
        f[k] = reader(p)
    total = f["setId"].shape[0]
    for k in REQUIRED_FIELDS:
        if f[k].shape[0] != total:
            raise ValueError(f"{folder / k}: {f[k].shape[0]} values for {total} segments (setId)")
    n_values = entries.get("nValues")
    if isinstance(n_values, int) and n_values != total:
        raise ValueError(
            f"{folder}: {total} segments in the fields, {state_file} says nValues {n_values}"
        )
    optional = {}
    for k in OPTIONAL_FIELDS:
        p = _file(folder, k)
        if p is not None:
            a = reader(p).astype(np.float64)
            if a.shape[0] != total:
                raise ValueError(f"{p}: {a.shape[0]} values for {total} segments (field setId)")
            optional[k] = a
    contact = {}
    for k in CONTACT_FIELDS:
        p = _file(folder, k)
        if p is not None:
            c = reader(p)
            if c.shape[0] != total:
                raise ValueError(f"{p}: {c.shape[0]} values for {total} segments (field setId)")
            contact[k] = c
    out: dict[str, FiberSetState] = {}
    for si, name in enumerate(names):
        sel = _set_order(f["setId"], f["fiberId"], f["segmentId"], si, name, folder)
        n_seg = int(f["segmentId"][sel[-1]]) + 1 if sel.size else 0
        n_fib = sel.size // n_seg if n_seg else 0

        def shaped(
            a: NDArray[np.float64], sel: NDArray[np.intp] = sel, nf: int = n_fib, ns: int = n_seg
        ) -> NDArray[np.float64]:
            return a[sel].reshape((nf, ns) + a.shape[1:])

        sd = counters.get(name, {})
        for key, have in (("fibers", n_fib), ("segments", n_seg)):
            want = sd.get(key)
            if isinstance(want, int) and have and want != have:
                raise ValueError(
                    f"{folder}: set {name} has {have} {key} in the fields, {want} in {state_file}"
                )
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
            n_removed=int(sd.get("nRemoved", 0)),
            n_escaped=int(sd.get("nEscaped", 0)),
            patch_counts=_patch_counts(sd.get("patches")),
            **_optional_blocks(optional, shaped, sel.size, _flags(sd)),
            **_contact_blocks(contact, sel, n_fib, n_seg),
        )
    return out


def _contact_blocks(
    contact: Mapping[str, NDArray[Any]], sel: NDArray[np.intp], n_fib: int, n_seg: int
) -> dict[str, NDArray[Any] | None]:
    """One set's blocks of the contact outputs, by attribute; None where absent.

    ``contacts``, ``contactsSelf`` shape (F, N), ``contactForce`` (F, N, 3) per segment;
    ``contactFibers`` (F,), per fibre (written on each of its segments).
    """
    out: dict[str, NDArray[Any] | None] = dict.fromkeys(CONTACT_FIELDS.values())
    for k, attr in CONTACT_FIELDS.items():
        if k not in contact:
            continue
        a = contact[k][sel]
        if k == "contactForce":
            out[attr] = a.astype(np.float64).reshape((n_fib, n_seg, 3))
        else:
            a = a.astype(np.int64).reshape((n_fib, n_seg))
            out[attr] = a[:, 0] if k == "contactFibers" else a
    return out


def _patch_counts(entry: object) -> dict[str, dict[str, int]] | None:
    """Read the ``patches`` entry of a set's state: patch -> outcome -> count (None if absent)."""
    if not isinstance(entry, Mapping):
        return None
    return {
        str(patch): {str(k): int(v) for k, v in counts.items()}
        for patch, counts in entry.items()
        if isinstance(counts, Mapping)
    }


def _set_order(
    set_id: NDArray[np.int64],
    fiber_id: NDArray[np.int64],
    segment_id: NDArray[np.int64],
    index: int,
    name: str,
    folder: Path,
) -> NDArray[np.intp]:
    """Return the indices of set ``index``'s segments in the fields, by (fiberId, segmentId).

    A serial run writes each set's segments fibre by fibre in ascending id;
    ``reconstructPar`` of a parallel run concatenates the processors' lists,
    a permutation of that. Sorting by the keys reads both alike.

    Parameters
    ----------
    set_id, fiber_id, segment_id
        The ``setId``, ``fiberId`` and ``segmentId`` fields, shape ``(S,)``.
    index
        The set's index in ``sets`` of the state dictionary.
    name
        The set's name (for messages).
    folder
        The ``lagrangian/<cloud>`` folder (for messages).

    Returns
    -------
    numpy.ndarray of intp, shape (F * N,)
        Segment ``i`` of the ``f``-th fibre (ascending id) at ``f * N + i``.

    Raises
    ------
    ValueError
        If a fibre of the set does not have the segments ``0 .. N-1`` exactly
        once each (``N`` the largest ``segmentId`` of the set plus one),
        naming the set and the first such fibre.

    """
    sel = np.flatnonzero(set_id == index)
    if not sel.size:
        return sel
    sel = sel[np.lexsort((segment_id[sel], fiber_id[sel]))]
    fib, seg = fiber_id[sel], segment_id[sel]
    n_seg = int(seg.max()) + 1
    ids, first, counts = np.unique(fib, return_index=True, return_counts=True)
    want = np.arange(n_seg)
    if np.all(counts == n_seg) and np.array_equal(
        seg.reshape(ids.size, n_seg), np.broadcast_to(want, (ids.size, n_seg))
    ):
        return sel
    for k in range(ids.size):  # the error path: find the first fibre in error
        have = seg[first[k] : first[k] + counts[k]]
        if np.array_equal(have, want):
            continue
        missing = np.setdiff1d(want, have)
        uniq, times = np.unique(have, return_counts=True)
        raise ValueError(
            f"{folder}: set {name}, fibre {int(ids[k])}: segments {_ranges(have)} in the "
            f"fields, expected 0..{n_seg - 1} once each"
            + (f"; missing {_ranges(missing)}" if missing.size else "")
            + (f"; repeated {_ranges(uniq[times > 1])}" if np.any(times > 1) else "")
        )
    raise AssertionError("unreachable: some fibre has other segments")  # pragma: no cover


def _ranges(values: NDArray[np.int64]) -> str:
    """Return ``values`` (sorted integers) as ``a..b`` runs, comma separated."""
    out: list[str] = []
    v = [int(x) for x in values]
    i = 0
    while i < len(v):
        j = i
        while j + 1 < len(v) and v[j + 1] == v[j] + 1:
            j += 1
        out.append(str(v[i]) if i == j else f"{v[i]}..{v[j]}")
        i = j + 1
    return ", ".join(out) if out else "none"


def _read_state_dict(path: Path) -> tuple[list[str], dict[str, Any]]:
    """Set names and entries of ``uniform/<cloud>State`` (``.gz`` too), through foamlib.

    The copy of the input dictionary it holds (``inputDictionary``, for the
    restart checks) is skipped: it is most of the file and of foamlib's time.
    """
    from foamlib import FoamFile

    raw = path.read_bytes()
    text = (gzip.decompress(raw) if path.suffix == ".gz" else raw).decode(errors="replace")
    m = _HEADER_TEXT_END.search(text)
    d: Any = FoamFile.loads(_without_block(text[m.end() :] if m else text, "inputDictionary"))
    names = d.get("sets")
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise ValueError(f"{path}: no 'sets' list of set names")
    return [str(n) for n in names], {str(k): v for k, v in d.items() if k is not None}


_HEADER_TEXT_END = re.compile(r"^// \*.*$", re.MULTILINE)


def _without_block(text: str, keyword: str) -> str:
    """``text`` without the sub-dictionary ``keyword { ... }`` (braces matched)."""
    m = re.search(rf"^\s*{keyword}\s*\{{", text, re.MULTILINE)
    if m is None:
        return text
    depth, i = 1, m.end()
    while depth and i < len(text):
        c = text[i]
        depth += (c == "{") - (c == "}")
        i += 1
    return text[: m.start()] + text[i:]


def _flags(sd: Mapping[str, Any]) -> dict[str, bool]:
    """Return a set's ``frames`` and ``theta0`` switches of the state dictionary (if any)."""
    return {k: bool(sd[k]) for k in ("frames", "theta0") if k in sd}


def _optional_blocks(
    optional: dict[str, NDArray[np.float64]],
    shaped: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    size: int,
    flags: dict[str, bool],
) -> dict[str, NDArray[np.float64] | None]:
    """One set's blocks of the optional fields, by attribute; None where absent.

    The fields are written for every segment of the cloud, zero on the sets
    that do not have them; the state dictionary says per set whether ``y``
    (``frames``) and ``theta0`` are its own. Without that flag (an older
    state) a set whose ``y`` block is all zero has no frames.
    """
    out: dict[str, NDArray[np.float64] | None] = dict.fromkeys(OPTIONAL_FIELDS.values())
    if not size:
        return out
    if "anchorForce" in optional:
        out["anchor_force"] = shaped(optional["anchorForce"])
    frames = False
    if "y" in optional:
        y = shaped(optional["y"])
        frames = flags.get("frames", bool(np.any(y)))
        if frames:
            out["frame_y"] = y
            if "jointMoment" in optional:
                out["joint_moment"] = shaped(optional["jointMoment"])
    if "theta0" in optional and flags.get("theta0", frames):
        out["theta0"] = shaped(optional["theta0"])
    return out


def _set_metadata(case: Path, names: Sequence[str]) -> dict[str, dict[str, Any]]:
    """Per set its densities, fluid density, gravity and inertia model, from the case."""
    path = case / "constant" / "fiberCloudProperties"
    if not path.is_file():
        return {}
    from foamfiber._case import merged_set, read_dictionary

    props = read_dictionary(path)
    out: dict[str, dict[str, Any]] = {}
    for name in names:
        try:
            entries, _ = merged_set(props, name)
        except (KeyError, TypeError):
            continue
        meta: dict[str, Any] = {
            "rho_fluid": float(props["rhoFluid"]) if "rhoFluid" in props else None,
            "rotational_inertia": str(
                entries.get("rotationalInertia", case_keyword("rotationalInertia").default)
            ),
        }
        n = int(entries.get("segments", 0) or 0)
        if "rho" in entries and n > 0:
            meta["rho"] = np.broadcast_to(np.asarray(entries["rho"], dtype=float), (n,)).copy()
        forces = entries.get("forces", [])
        forces = [forces] if isinstance(forces, str) else list(forces)
        if "gravity" in forces:
            meta["gravity"] = np.asarray(props.get("g", [0.0, 0.0, 0.0]), dtype=float).reshape(3)
        out[name] = meta
    return out


def read_results(
    case: str | os.PathLike[str],
    *,
    cloud: str = "fiberCloud",
    times: Sequence[str] | None = None,
    initial: bool = False,
    env: Mapping[str, str] | None = None,
) -> Results:
    """Read the fibre state at every written time of a case.

    The solver writes nothing at the start time; ``initial=True`` puts the
    state at the start time in front: the one ``checkFiberCloud
    -writeInitialState`` wrote to ``postProcessing/<cloud>/initialState``, or,
    when none is there, it runs that first (:func:`foamfiber.initial_state`:
    the fibres as the solver places them from the case's dictionary).

    Parameters
    ----------
    case
        Case folder.
    cloud
        Cloud name.
    times
        Time folder names to read; every time with a complete fibre state
        when None.
    initial
        Whether to begin with the state at the start time (when it is
        earlier than the first time read); written by ``checkFiberCloud`` if
        absent.
    env
        Environment of ``checkFiberCloud`` (``initial=True`` only); the
        process's when None.

    Returns
    -------
    Results
        Per fibre set a :class:`FiberSetSeries` of shape ``(T, F, N, ...)``,
        with densities, gravity and inertia from ``constant/fiberCloudProperties``.

    Raises
    ------
    FileNotFoundError
        If the case has no written fibre state (and no initial state).
    InvalidParameterError
        If ``initial=True`` and the checker refuses the case.

    Notes
    -----
    An initial state written earlier is used as it is: after editing the
    fibre dictionary, delete ``postProcessing/<cloud>/initialState`` (or call
    :func:`foamfiber.initial_state`) to have it written again.

    """
    return _read_results(
        case,
        cloud=cloud,
        times=times,
        initial=initial,
        reader=read_field,
        write_initial=initial,
        env=env,
    )


def initial_state(
    case: str | os.PathLike[str],
    *,
    env: Mapping[str, str] | None = None,
    cloud: str = "fiberCloud",
) -> tuple[str, dict[str, FiberSetState]]:
    """Return the solver's fibre state at the start time (``checkFiberCloud -writeInitialState``).

    ``blockMesh`` runs first when the case has no mesh. The state is written to
    ``postProcessing/<cloud>/initialState/<start>`` (replaced) and read back;
    ``env`` as in :func:`foamfiber.run_application`.

    Returns
    -------
    start_name : str
        Name of the start time.
    state : dict of str to FiberSetState
        The fibre sets as the cloud's constructor builds them (or reads them,
        on a restart from a written time).

    Raises
    ------
    InvalidParameterError
        If the checker refuses the case.

    """
    root = case_path(case)
    if not has_mesh(root):
        run_application(root, "blockMesh", env=env, progress=False, validate=False)
    folder = initial_state_root(root, cloud)
    shutil.rmtree(folder, ignore_errors=True)
    errors, _, _ = check(root, env=env, args=["-writeInitialState"])
    if errors:
        raise InvalidParameterError(errors)
    names = written_times(folder, cloud) if folder.is_dir() else []
    if len(names) != 1:
        wrote = names or "no state"
        raise RuntimeError(f"{folder}: checkFiberCloud -writeInitialState wrote {wrote}")
    return names[0], read_state(root, names[0], cloud, root=folder)


def _read_results(
    case: str | os.PathLike[str],
    *,
    cloud: str,
    times: Sequence[str] | None,
    initial: bool,
    reader: FieldReader,
    write_initial: bool = False,
    env: Mapping[str, str] | None = None,
) -> Results:
    """:func:`read_results`; ``write_initial``: run the checker when no initial state is written."""
    root = Path(case).resolve()
    if not root.is_dir():
        raise FileNotFoundError(f"{root}: no such case folder")
    names = list(times) if times is not None else written_times(root, cloud)
    folders = [root] * len(names)
    if initial:
        init = initial_state_root(root, cloud)
        first = written_times(init, cloud) if init.is_dir() else []
        if not first and write_initial:
            first = [initial_state(root, env=env, cloud=cloud)[0]]
        if first and (not names or float(first[0]) < float(names[0])):
            names.insert(0, first[0])
            folders.insert(0, init)
    if not names:
        raise FileNotFoundError(
            f"{root}: no fibre state written (no <time>/lagrangian/{cloud} with "
            f"uniform/{cloud}State); run the solver first"
        )
    states = [_read_state(b, t, cloud, reader) for b, t in zip(folders, names, strict=True)]
    set_names = list(states[0])
    meta = _set_metadata(root, set_names)
    sets = {
        n: assemble_series(n, names, [s[n] for s in states], **meta.get(n, {})) for n in set_names
    }
    return Results(
        case=root,
        times=np.array([float(t) for t in names]),
        time_names=tuple(names),
        sets=sets,
    )
