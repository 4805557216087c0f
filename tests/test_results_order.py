"""``read_state``/``read_results`` read segments by key, not by file order (issue 14).

``reconstructPar`` of a parallel run concatenates the processors' lagrangian
lists, so a reconstructed time holds the serial run's segments in another
order. A state of two fibre sets (one with the elastic-joint fields) is
written here by hand, once in the serial order (set, ascending fibre id,
segment) and once permuted (a random permutation, and the processor-by-
processor order of a reconstructed case), with an independent writer (no
OpenFOAM, no code of the package).

Reference: the arrays the state was written from. Asserted: every permuted
form reads exactly (bitwise) those arrays, as the serial form does; a fibre
with a missing or a repeated segment is a ValueError naming the set, the fibre
and the segments.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import foamfiber as ff

HEADER = """FoamFile
{{
    version     2.0;
    format      ascii;
    class       {cls};
    location    "{time}/lagrangian/fiberCloud";
    object      {name};
}}
// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

"""

STATE = """FoamFile
{{
    version     2.0;
    format      ascii;
    class       dictionary;
    object      fiberCloudState;
}}
// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

stateVersion    2;
sets            2 ( flexible rigid );
nValues         {n};
flexible
{{
    fibers          3;
    segments        4;
    nRemoved        2;
    nEscaped        1;
    nextId          6;
    frames          1;
    theta0          1;
}}
rigid
{{
    fibers          2;
    segments        3;
    nRemoved        0;
    nEscaped        3;
    nextId          5;
    frames          0;
    theta0          0;
}}
"""

#: (name, fibre ids, segments) of the two sets, in the order of ``sets``
SETS = (("flexible", (0, 2, 5), 4), ("rigid", (1, 4), 3))
VECTORS = ("centre", "axis", "U", "omega", "jointForce", "y", "jointMoment", "theta0",
           "anchorForce")
SCALARS = ("d", "l", "Re")


def _serial_fields() -> dict[str, np.ndarray]:
    """Per-segment fields in the serial order, distinct values everywhere."""
    rng = np.random.default_rng(14)
    set_id, fiber_id, seg_id, status = [], [], [], []
    for s, (_, ids, n) in enumerate(SETS):
        for k, fid in enumerate(ids):
            set_id += [s] * n
            fiber_id += [fid] * n
            seg_id += list(range(n))
            status += [k % 2] * n
    m = len(set_id)
    f: dict[str, np.ndarray] = {
        "setId": np.array(set_id),
        "fiberId": np.array(fiber_id),
        "segmentId": np.array(seg_id),
        "status": np.array(status),
    }
    for k in VECTORS:
        f[k] = rng.standard_normal((m, 3))
    for k in SCALARS:
        f[k] = rng.uniform(1.0, 2.0, m)
    # diameters and lengths per segment index, the same for every fibre of a set
    for k in ("d", "l"):
        f[k] = np.where(f["setId"] == 0, 1e-3, 2e-3) * (1.0 + f["segmentId"])
    return f


def _write(case: Path, time: str, f: dict[str, np.ndarray]) -> None:
    """Write the fields (17 digits, ascii) and the state dictionary of one time."""
    folder = case / time / "lagrangian" / "fiberCloud"
    folder.mkdir(parents=True)
    for name, a in f.items():
        if a.dtype.kind == "i":
            cls, rows = "labelField", [str(int(v)) for v in a]
        elif a.ndim == 1:
            cls, rows = "scalarField", [f"{v:.17g}" for v in a]
        else:
            cls, rows = "vectorField", ["(" + " ".join(f"{v:.17g}" for v in r) + ")" for r in a]
        body = f"{len(rows)}\n(\n" + "\n".join(rows) + "\n)\n"
        (folder / name).write_text(HEADER.format(cls=cls, time=time, name=name) + body)
    (case / time / "uniform").mkdir()
    (case / time / "uniform" / "fiberCloudState").write_text(STATE.format(n=len(f["setId"])))


def _permuted(f: dict[str, np.ndarray], order: np.ndarray) -> dict[str, np.ndarray]:
    return {k: v[order] for k, v in f.items()}


def _processor_order(f: dict[str, np.ndarray]) -> np.ndarray:
    """The order of a reconstructed case: the segments of two processors (x < 0 and
    x >= 0, cutting fibres), each processor's list in its own serial order."""
    cut = f["centre"][:, 0] >= 0.0
    order = np.concatenate([np.flatnonzero(~cut), np.flatnonzero(cut)])
    # some fibre really is cut (its segments on both sides)
    key = f["setId"] * 100 + f["fiberId"]
    assert any(len(set(cut[key == k])) == 2 for k in set(key.tolist()))
    return order


def _expected(f: dict[str, np.ndarray], s: int) -> dict[str, np.ndarray]:
    """Set ``s``'s arrays as (F, N, ...), straight from the serial-order fields."""
    _, ids, n = SETS[s]
    sel = f["setId"] == s
    out = {k: v[sel].reshape((len(ids), n) + v.shape[1:]) for k, v in f.items()}
    return out


ATTRS = {
    "centre": "centre", "axis": "axis", "velocity": "U", "omega": "omega",
    "joint_force": "jointForce", "reynolds": "Re", "frame_y": "y",
    "joint_moment": "jointMoment", "theta0": "theta0", "anchor_force": "anchorForce",
}


def _assert_state(state: dict[str, ff.FiberSetState], f: dict[str, np.ndarray], label: str) -> None:
    assert list(state) == ["flexible", "rigid"], label
    for s, (name, ids, _) in enumerate(SETS):
        got, want = state[name], _expected(f, s)
        np.testing.assert_array_equal(got.fiber_id, ids, err_msg=f"{label} {name} fiber_id")
        np.testing.assert_array_equal(got.status, want["status"][:, 0], err_msg=label)
        np.testing.assert_array_equal(got.d, want["d"][0], err_msg=f"{label} {name} d")
        np.testing.assert_array_equal(got.length, want["l"][0], err_msg=f"{label} {name} l")
        for attr, field in ATTRS.items():
            a = getattr(got, attr)
            if name == "rigid" and field in ("y", "jointMoment", "theta0"):
                assert a is None, f"{label} {name}.{attr}: the set has no frames"
                continue
            assert a is not None, f"{label} {name}.{attr}"
            assert a.shape == want[field].shape, f"{label} {name}.{attr}"
            np.testing.assert_array_equal(a, want[field], err_msg=f"{label} {name}.{attr}")
    assert (state["flexible"].n_removed, state["flexible"].n_escaped) == (2, 1)
    assert (state["rigid"].n_removed, state["rigid"].n_escaped) == (0, 3)


@pytest.mark.parametrize("order", ["serial", "random", "reversed", "processors"])
def test_permuted_state_reads_as_serial(tmp_path: Path, order: str) -> None:
    f = _serial_fields()
    m = len(f["setId"])
    perm = {
        "serial": np.arange(m),
        "random": np.random.default_rng(3).permutation(m),
        "reversed": np.arange(m)[::-1],
        "processors": _processor_order(f),
    }[order]
    if order != "serial":
        assert not np.array_equal(perm, np.arange(m))
    _write(tmp_path, "0.5", _permuted(f, perm))
    _assert_state(ff.read_state(tmp_path, "0.5"), f, order)
    # read_results: the same arrays at the one time
    res = ff.read_results(tmp_path)
    for s, (name, ids, _) in enumerate(SETS):
        series = res[name]
        np.testing.assert_array_equal(series.fiber_id, ids)
        np.testing.assert_array_equal(series.centre[0], _expected(f, s)["centre"])
        np.testing.assert_array_equal(series.n_removed, [(2, 0)[s]])


def test_series_over_permuted_times(tmp_path: Path) -> None:
    """Two times, each in another order (as two reconstructed times are): one series."""
    f = _serial_fields()
    g = {k: (v + 1.0 if v.dtype.kind == "f" else v) for k, v in f.items()}
    m = len(f["setId"])
    _write(tmp_path, "1", _permuted(f, np.random.default_rng(1).permutation(m)))
    _write(tmp_path, "2", _permuted(g, _processor_order(f)))
    res = ff.read_results(tmp_path)
    assert res.time_names == ("1", "2")
    for s, (name, _, _) in enumerate(SETS):
        for t, src in enumerate((f, g)):
            np.testing.assert_array_equal(res[name].centre[t], _expected(src, s)["centre"])
            np.testing.assert_array_equal(res[name].omega[t], _expected(src, s)["omega"])


def _without(f: dict[str, np.ndarray], drop: np.ndarray) -> dict[str, np.ndarray]:
    return {k: v[~drop] for k, v in f.items()}


def test_missing_segment_is_an_error(tmp_path: Path) -> None:
    f = _serial_fields()
    # fibre 2 of set flexible without its segment 1
    drop = (f["setId"] == 0) & (f["fiberId"] == 2) & (f["segmentId"] == 1)
    _write(tmp_path, "1", _without(f, drop))
    with pytest.raises(ValueError, match=r"set flexible, fibre 2: segments 0, 2\.\.3 in the "
                       r"fields, expected 0\.\.3 once each; missing 1"):
        ff.read_state(tmp_path, "1")


def test_missing_last_segment_is_an_error(tmp_path: Path) -> None:
    f = _serial_fields()
    # fibre 4 of set rigid without its last segment (2): segments 0..1 only
    drop = (f["setId"] == 1) & (f["fiberId"] == 4) & (f["segmentId"] == 2)
    _write(tmp_path, "1", _without(f, drop))
    with pytest.raises(ValueError, match=r"set rigid, fibre 4: segments 0\.\.1 in the fields, "
                       r"expected 0\.\.2 once each; missing 2"):
        ff.read_state(tmp_path, "1")


def test_repeated_segment_is_an_error(tmp_path: Path) -> None:
    f = _serial_fields()
    # segment 3 of fibre 5 (set flexible) written as segment 2 a second time
    g = {k: v.copy() for k, v in f.items()}
    g["segmentId"][(f["setId"] == 0) & (f["fiberId"] == 5) & (f["segmentId"] == 3)] = 2
    perm = np.random.default_rng(5).permutation(len(f["setId"]))
    _write(tmp_path, "1", _permuted(g, perm))
    with pytest.raises(ValueError, match=r"set flexible, fibre 5: .*expected 0\.\.3 once each; "
                       r"missing 3; repeated 2"):
        ff.read_state(tmp_path, "1")


def test_empty_binary_field_reads_as_empty(tmp_path: Path) -> None:
    """A binary empty list is written ``0`` without brackets (as OpenFOAM does for a
    processor of a parallel run that holds no segment): an empty array."""
    for cls, shape, dtype in (("labelField", (0,), np.int64), ("vectorField", (0, 3), np.float64),
                              ("scalarField", (0,), np.float64)):
        text = HEADER.format(cls=cls, time="1", name="f").replace(
            "format      ascii;", "format      binary;\n    arch        \"LSB;label=32;scalar=64\";"
        )
        path = tmp_path / cls
        path.write_text(text + "\n0\n\n\n// " + "*" * 20 + " //\n")
        a = ff.read_field(path)
        assert a.shape == shape and a.dtype == dtype, (cls, a.shape, a.dtype)
