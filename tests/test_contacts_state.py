"""Contacts in the cloud's state: the friction history at a restart (docs/model.md 12.6).

References, by test:
- restart exactness (by construction: the same arithmetic on the same values): two
  rigid parallel rods of 3 mm side by side (a above b, both along x, their capsules
  within the contact range) in still air, pushed against each other and sheared
  along x by equal and opposite external forces (tangential push 0.3 of the normal
  one, below muStatic 0.5: static friction), keep one sticking contact whose
  tangential spring carries the tangential push; a run
  restarted from the middle written time writes, at the last time, the same field
  files as the uninterrupted run, byte for byte (17 significant digits). Without the
  history (the state's contactHistory removed, as a state written without contacts)
  the restart starts the spring from zero and the trajectory differs: the check of
  the first test can fail;
- the history file holds each pair with both fibres, the same xi in both records (the
  form of 12.6);
- a damaged history (the two copies of a pair disagree, or a copy is missing) is
  refused at the restart naming the file, with a non-zero exit.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from cloudcase import copy_tutorial, run, set_control

pytestmark = pytest.mark.solver

FIELDS = Path("lagrangian") / "fiberCloud"
STATE = Path("uniform") / "fiberCloudState"
D, L = 50e-6, 3e-3
Y0, Z0 = 0.05, 0.0505  # z in a cell, not on a face (a centre on a face may be
# located in either cell at a restart: the display-only positions file would differ)
KN, RANGE, PRESS = 1.0, 2e-6, 1e-7
SHEAR = 0.3 * PRESS  # the tangential push, below muStatic PRESS
# each axis this far from y0: the gap is the range less the spring's compression
# under the pressing force, PRESS/KN = 0.1 um
OFFSET = 0.5 * (D + RANGE - PRESS / KN)

CONTACTS = f"""
contacts
{{
    type        frictional;
    kn          {KN:g};
    range       {RANGE:g};
    restitution 0.5;
    muStatic    0.5;
    muKinetic   0.4;
}}
"""


def _case(tmp: Path, name: str, fmt: str = "ascii") -> Path:
    """imposedShear's box in still air and two one-segment rods along x pressed
    together ('a' above y0 pushed in (+x, -y), 'b' below pushed in (-x, +y), both
    centred at x = 0.05), 20 flow steps of 1 ms, fibre sub-steps of 20 us (the law's
    T_c/10 = 20 us for kn 1 N/m), written every 10 ms."""
    case = copy_tutorial("imposedShear", tmp / name)
    set_control(case, endTime="0.02", deltaT="1e-3", writeInterval="0.01", writeFormat=fmt)
    props = case / "constant" / "fiberCloudProperties"
    text = props.read_text()
    text = re.sub(r"G\s+\([^)]*\);", "G (0 0 0  0 0 0  0 0 0);", text, count=1)
    text = re.sub(
        r"timeStep\s*\{[^}]*\}",
        "timeStep\n{\n    type fixed;\n    deltaT 2e-5;\n    maxSubSteps 1000;\n}",
        text,
        count=1,
    )
    text = re.sub(r"segments\s+\d+;", "segments 1;", text, count=1)
    text = re.sub(r"\bl\s+1e-3;", f"l {L:g};", text, count=1)
    text = re.sub(r"forces\s+\(([^)]*)\);", r"forces (\1 externalForce);", text, count=1)
    start = text.index("fiberSets")
    ya, yb = Y0 + OFFSET, Y0 - OFFSET
    text = (
        text[:start]
        + f"""{CONTACTS}
fiberSets
{{
    a
    {{
        shape straight;
        direction (1 0 0);
        externalForce ({SHEAR:g} {-PRESS:g} 0);
        placement {{ type points; points ((0.05 {ya:.17g} {Z0})); }}
    }}
    b
    {{
        shape straight;
        direction (1 0 0);
        externalForce ({-SHEAR:g} {PRESS:g} 0);
        placement {{ type points; points ((0.05 {yb:.17g} {Z0})); }}
    }}
}}
"""
    )
    props.write_text(text)
    return case


def _restart_copy(src: Path, dst: Path) -> Path:
    """A copy of the run ``src`` without its last time, set to restart from 0.01."""
    shutil.copytree(src, dst)
    shutil.rmtree(dst / "0.02")
    shutil.rmtree(dst / "VTK", ignore_errors=True)
    set_control(dst, startFrom="latestTime")
    return dst


def _files(case: Path, time: str) -> dict[str, bytes]:
    d = case / time / FIELDS
    return {p.name: p.read_bytes() for p in sorted(d.iterdir())}


def _history(case: Path, time: str) -> dict[str, list[str]]:
    """The lists of an ascii contactHistory file, each as its items' text (``n{v}``,
    OpenFOAM's list of n equal values, as n items v)."""
    text = (case / time / FIELDS / "contactHistory").read_text()
    body = text[re.search(r"^setId", text, re.M).start() :]  # type: ignore[union-attr]
    out = {}
    for m in re.finditer(r"(\w+)\s+(\d+)\s*([({])(.*?)[)}]\s*;", body, re.S):
        items = re.findall(r"\([^()]*\)|[^\s()]+", m.group(4))
        out[m.group(1)] = items * int(m.group(2)) if m.group(3) == "{" else items
    return out


@pytest.fixture(scope="module")
def pressed(tmp_path_factory: pytest.TempPathFactory, foam_env: dict[str, str]) -> Path:
    tmp = tmp_path_factory.mktemp("contactstate")
    case = _case(tmp, "whole")
    run(["blockMesh"], case, foam_env)
    run(["fiberIcoFoam"], case, foam_env)
    return case


def test_history_is_written_per_fibre_with_both_copies(pressed: Path) -> None:
    h = _history(pressed, "0.01")
    assert set(h) == {
        "setId",
        "fiberId",
        "segment",
        "partnerSetId",
        "partnerFiberId",
        "partnerSegment",
        "xi",
    }, h
    # one contact (a's segment 0 with b's), written with a (set 0) and with b (set 1)
    assert h["setId"] == ["0", "1"] and h["partnerSetId"] == ["1", "0"], h
    assert h["xi"][0] == h["xi"][1], h["xi"]
    xi = np.array([float(v) for v in h["xi"][0].strip("()").split()])
    # the spring carries the tangential push: it is not zero
    assert np.linalg.norm(xi) > 0, xi
    log = (pressed / "log.fiberIcoFoam").read_text()
    assert re.search(r"fiberCloud: contacts 1 \(sliding \d+\)", log), log[-2000:]
    state = (pressed / "0.01" / STATE).read_text()
    assert re.search(r"contactHistory\s+contactHistory;", state)


def test_restart_continues_bit_for_bit(
    pressed: Path, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    restarted = _restart_copy(pressed, tmp_path / "restarted")
    run(["fiberIcoFoam"], restarted, foam_env)
    log = (restarted / "log.fiberIcoFoam").read_text()
    assert "Restart: read the friction history of 1 contacts" in log, log[-3000:]
    a, b = _files(pressed, "0.02"), _files(restarted, "0.02")
    assert sorted(a) == sorted(b)
    for name in a:
        assert a[name] == b[name], name

    # Without the history the spring restarts from zero: another trajectory
    lost = _restart_copy(pressed, tmp_path / "lost")
    (lost / "0.01" / FIELDS / "contactHistory").unlink()
    st = lost / "0.01" / STATE
    st.write_text(re.sub(r"contactHistory\s+contactHistory;\n", "", st.read_text()))
    run(["fiberIcoFoam"], lost, foam_env)
    log = (lost / "log.fiberIcoFoam").read_text()
    assert "start with no friction history" in log, log[-3000:]
    c = _files(lost, "0.02")
    assert c["centre"] != a["centre"] or c["U"] != a["U"]


@pytest.mark.parametrize(("fmt", "compression"), [("binary", "off"), ("ascii", "on")])
def test_restart_in_binary_or_compressed_continues_bit_for_bit(
    fmt: str, compression: str, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """The same in binary writeFormat (the lists written as binary blocks), and in ascii
    with writeCompression on (contactHistory.gz; OpenFOAM v1912 compresses no binary
    file)."""
    case = _case(tmp_path, "whole", fmt=fmt)
    set_control(case, writeCompression=compression)
    run(["blockMesh"], case, foam_env)
    run(["fiberIcoFoam"], case, foam_env)
    restarted = _restart_copy(case, tmp_path / "restarted")
    run(["fiberIcoFoam"], restarted, foam_env)
    assert "friction history of 1 contacts" in (restarted / "log.fiberIcoFoam").read_text()
    a, b = _files(case, "0.02"), _files(restarted, "0.02")
    assert ("contactHistory.gz" if compression == "on" else "contactHistory") in a
    assert sorted(a) == sorted(b)
    for name in a:
        assert a[name] == b[name], name


@pytest.mark.parametrize("damage", ["disagree", "missing"])
def test_damaged_history_is_refused(
    damage: str, pressed: Path, tmp_path: Path, foam_env: dict[str, str]
) -> None:
    case = _restart_copy(pressed, tmp_path / damage)
    f = case / "0.01" / FIELDS / "contactHistory"
    text = f.read_text()
    h = _history(pressed, "0.01")
    if damage == "disagree":
        h["xi"][1] = "(1e-9 0 0)"
    else:
        h = {k: v[:1] for k, v in h.items()}  # b's copy of the pair left out
    body = "".join(f"{k} {len(v)}({' '.join(v)});\n" for k, v in h.items())
    text = text[: re.search(r"^setId", text, re.M).start()] + body  # type: ignore[union-attr]
    f.write_text(text)
    proc = run(["fiberIcoFoam"], case, foam_env, check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0, out[-2000:]
    assert "contactHistory" in out, out[-2000:]
    expected = (
        "differs from the partner's copy" if damage == "disagree" else "copy of the pair is missing"
    )
    assert expected in out, out[-2000:]
    assert not (case / "0.02").exists()


def test_fibre_folded_onto_itself_restarts_bit_for_bit(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """A 3-segment zigzag folded so that its segments 0 and 2 lie parallel 51 um apart
    (d = 50 um: gap 1 um, within the 2 um range): the pair is written twice with the
    one fibre (segment 0 with partner 2, segment 2 with partner 0), and a restart from
    the first written time continues bit for bit."""
    case = copy_tutorial("imposedShear", tmp_path / "fold")
    set_control(case, endTime="4e-5", deltaT="1e-5", writeInterval="2e-5")
    seg, s = 1e-3, 51e-6 / 1e-3
    c = np.sqrt(1 - s * s)
    a = np.array([0.0495, Y0, Z0])
    rows, p = [], a
    for z in (np.array([1.0, 0, 0]), np.array([-c, s, 0]), np.array([1.0, 0, 0])):
        rows.append((*(p + 0.5 * seg * z), *z))
        p = p + seg * z
    (case / "constant" / "fold.dat").write_text(
        "".join(" ".join(f"{v:.17g}" for v in r) + "\n" for r in rows)
    )
    props = case / "constant" / "fiberCloudProperties"
    text = props.read_text()
    text = re.sub(r"G\s+\([^)]*\);", "G (0 0 0  0 0 0  0 0 0);", text, count=1)
    text = re.sub(
        r"timeStep\s*\{[^}]*\}", "timeStep\n{\n    type fixed;\n    deltaT 1e-6;\n}", text, count=1
    )
    text = re.sub(r"segments\s+\d+;", "segments 3;", text, count=1)
    start = text.index("fiberSets")
    text = (
        text[:start]
        + CONTACTS
        + 'fiberSets\n{\n    f { shape file; file "constant/fold.dat"; }\n}\n'
    )
    props.write_text(text)
    run(["blockMesh"], case, foam_env)
    run(["fiberIcoFoam"], case, foam_env)
    h = _history(case, "2e-05")
    assert h["setId"] == ["0", "0"] and h["partnerSetId"] == ["0", "0"], h
    assert h["segment"] == ["0", "2"] and h["partnerSegment"] == ["2", "0"], h
    assert h["xi"][0] == h["xi"][1]
    restarted = tmp_path / "foldrestart"
    shutil.copytree(case, restarted)
    shutil.rmtree(restarted / "4e-05")
    set_control(restarted, startFrom="latestTime")
    run(["fiberIcoFoam"], restarted, foam_env)
    assert "friction history of 1 contacts" in (restarted / "log.fiberIcoFoam").read_text()
    x, y = _files(case, "4e-05"), _files(restarted, "4e-05")
    assert sorted(x) == sorted(y)
    for name in x:
        assert x[name] == y[name], name
