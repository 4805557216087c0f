"""Contact outputs: per-segment ``contacts``, ``contactsSelf``, ``contactForce``, per-fibre
``contactFibers`` (docs/model.md 12.5), and the contacts of a placement in
``checkFiberCloud -writeInitialState``.

References, by test:
- the fields written after one flow step (one sub-step, so that the contacts are those
  of the initial state) against the numpy reference (an independent implementation:
  ``foamfiber.reference.contacts_brute_force`` and ``contact_forces``, brute force over
  all pairs, another closest-point algorithm), computed from the positions, velocities
  and masses of the initial state that ``checkFiberCloud -writeInitialState`` wrote.
  The placement (by construction, hand-checked counts): two parallel 3-segment fibres
  along x 30 um apart (d = 50 um: each segment touches the other fibre's segments
  i - 1, i, i + 1 that it meets, 7 contacts), one fibre of another set along z
  crossing the second at 30 um (one contact, 20 um overlap), and a closed triangle of
  3 segments whose first and last segments meet at a corner (one contact of the fibre
  with itself);
- the output needs contacts: selected without them, a clear error naming
  ``output.fields``.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from foamfiber._results import initial_state_root, read_state
from foamfiber.reference import ContactLaw, contact_forces, contacts_brute_force

from cloudcase import copy_tutorial, run, set_control

pytestmark = pytest.mark.solver

D, L, RHO, KN, RANGE = 50e-6, 1e-3, 1380.0, 1.0, 2e-6
DT = 1e-5
X0, Y0, Z0 = 0.05, 0.05, 0.0505
FIELDS = "(contacts contactsSelf contactForce contactFibers)"


def _shape_file() -> str:
    """Set 'a': fibres h0, h1 (along x, 30 um apart in y) and the triangle, one line
    per segment (centre, axis)."""
    rows = []
    for dy in (0.0, 30e-6):
        for i in range(3):
            rows.append((X0 + (i - 1) * L, Y0 + dy, Z0, 1.0, 0.0, 0.0))
    a = np.array([0.03, Y0, Z0])
    dirs = [
        np.array([1.0, 0.0, 0.0]),
        np.array([-0.5, math.sqrt(3) / 2, 0.0]),
        np.array([-0.5, -math.sqrt(3) / 2, 0.0]),
    ]
    p = a
    for z in dirs:
        c = p + 0.5 * L * z
        rows.append((*c, *z))
        p = p + L * z
    return "".join(" ".join(f"{v:.17g}" for v in r) + "\n" for r in rows)


def _case(tmp: Path, name: str, *, contacts: bool = True) -> Path:
    case = copy_tutorial("imposedShear", tmp / name)
    set_control(case, endTime=f"{DT:g}", deltaT=f"{DT:g}", writeInterval=f"{DT:g}")
    (case / "constant" / "fibres.dat").write_text(_shape_file())
    props = case / "constant" / "fiberCloudProperties"
    text = props.read_text()
    text = re.sub(r"G\s+\([^)]*\);", "G (0 0 0  0 0 0  0 0 0);", text, count=1)
    text = re.sub(r"segments\s+\d+;", "segments 3;", text, count=1)
    text = re.sub(r"output\s*\{", f"output\n{{\n    fields {FIELDS};", text, count=1)
    law = (
        f"contacts {{ type frictional; kn {KN:g}; range {RANGE:g}; restitution 0.5; }}"
        if contacts
        else ""
    )
    start = text.index("fiberSets")
    text = (
        text[:start]
        + f"""{law}
fiberSets
{{
    a
    {{
        shape file;
        file "constant/fibres.dat";
    }}
    b
    {{
        shape straight;
        direction (0 0 1);
        placement {{ type points; points (({X0} {Y0 + 60e-6:.17g} {Z0})); }}
    }}
}}
"""
    )
    props.write_text(text)
    return case


@pytest.fixture(scope="module")
def placed(tmp_path_factory: pytest.TempPathFactory, foam_env: dict[str, str]) -> Path:
    case = _case(tmp_path_factory.mktemp("contactout"), "placed")
    run(["blockMesh"], case, foam_env)
    proc = run(["checkFiberCloud", "-writeInitialState"], case, foam_env)
    (case / "log.checkFiberCloud").write_text(proc.stdout + proc.stderr)
    run(["fiberIcoFoam"], case, foam_env)
    return case


def _reference(case: Path) -> dict[str, object]:
    """The numpy reference's contacts and forces at the initial state."""
    st = read_state(case, "0", root=initial_state_root(case))
    r, z, v, w, key, idx = [], [], [], [], [], []
    for si, name in enumerate(("a", "b")):
        s = st[name]
        nf, ns = s.centre.shape[:2]
        r.append(s.centre.reshape(-1, 3))
        z.append(s.axis.reshape(-1, 3))
        v.append(s.velocity.reshape(-1, 3))
        w.append(s.omega.reshape(-1, 3))
        key.append(np.repeat((si << 40) + s.fiber_id, ns))
        idx.append(np.tile(np.arange(ns), nf))
    rr, zz, vv, ww = (np.concatenate(x) for x in (r, z, v, w))
    kk, ii = np.concatenate(key), np.concatenate(idx)
    n = len(rr)
    length, d = np.full(n, L), np.full(n, D)
    m = RHO * math.pi / 4 * D * D * L * np.ones(n)
    pairs, gaps = contacts_brute_force(rr, zz, length, d, kk, ii, RANGE)
    law = ContactLaw(kn=KN, contact_range=RANGE, restitution=0.5, mu_static=0.3, mu_kinetic=0.3)
    force, _, _ = contact_forces(rr, zz, length, d, kk, ii, vv, ww, m, law, DT)
    other, own = np.zeros(n, int), np.zeros(n, int)
    touch: set[tuple[int, int]] = set()
    for a, b in pairs:
        cnt = own if kk[a] == kk[b] else other
        cnt[a] += 1
        cnt[b] += 1
        if kk[a] != kk[b]:
            touch |= {(int(kk[a]), int(kk[b])), (int(kk[b]), int(kk[a]))}
    fibres = np.array([sum(1 for p in touch if p[0] == k) for k in kk])
    return {"other": other, "own": own, "force": force, "fibres": fibres, "gaps": gaps}


def test_contact_fields_match_the_reference(placed: Path) -> None:
    ref = _reference(placed)
    # by hand: 7 contacts between h0 and h1, 1 between h1 and v, 1 of the triangle
    assert int(ref["other"].sum()) == 2 * 8 and int(ref["own"].sum()) == 2 * 1  # type: ignore[attr-defined]
    st = read_state(placed, f"{DT:g}")
    got = {
        k: np.concatenate([getattr(st[s], a).reshape(len(st[s].fiber_id), -1) for s in ("a", "b")])
        for k, a in (("other", "contacts"), ("own", "contacts_self"))
    }
    ns = 3
    np.testing.assert_array_equal(got["other"].ravel(), ref["other"])
    np.testing.assert_array_equal(got["own"].ravel(), ref["own"])
    fib = np.concatenate([st[s].contact_fibers for s in ("a", "b")])  # type: ignore[list-item]
    np.testing.assert_array_equal(fib, ref["fibres"][::ns])  # type: ignore[index]
    assert fib.tolist() == [1, 2, 0, 1]  # h0: h1; h1: h0 and v; triangle: none; v: h1
    force = np.concatenate([st[s].contact_force.reshape(-1, 3) for s in ("a", "b")])  # type: ignore[union-attr]
    fr = np.asarray(ref["force"])
    scale = np.abs(fr).max()
    assert scale > 1e-6  # the 20 um overlap: kn (range + 20 um) ~ 2.2e-5 N
    np.testing.assert_allclose(force, fr, rtol=0, atol=1e-9 * scale)
    # equal and opposite: the forces sum to zero
    assert np.abs(force.sum(axis=0)).max() < 1e-12 * scale
    # and in the VTK output
    vtp = next((placed / "VTK" / "fiberCloud").glob("*.vtp")).read_bytes()
    for name in ("contacts", "contactsSelf", "contactForce", "contactFibers"):
        assert f'Name="{name}"'.encode() in vtp, name


def test_contact_outputs_need_contacts(tmp_path: Path, foam_env: dict[str, str]) -> None:
    case = _case(tmp_path, "nocontacts", contacts=False)
    run(["blockMesh"], case, foam_env)
    for app in (["checkFiberCloud"], ["fiberIcoFoam"]):
        proc = run(app, case, foam_env, check=False)
        out = proc.stdout + proc.stderr
        assert proc.returncode != 0, out[-2000:]
        assert "output.fields" in out and "'contacts'" in out, out[-2000:]
    assert not (case / f"{DT:g}").exists()


def test_check_writes_the_contacts_of_a_placement(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """A hand-built grid (by construction): 3 rods along x at z = z0 - 1, z0, z0 + 1 mm
    (y = y0) and 4 rods along z at x = x0 - 1.2, -0.4, 0.4, 1.2 mm (y = y0 + 30 um), all
    3 mm long: every rod along z crosses every rod along x with its axis 30 um away
    (d = 50 um: gap -20 um), the rods of one direction are 0.8 mm or more apart, so
    12 overlapping pairs, each rod along x in 4, each along z in 3; no output.fields
    selected: the check writes ``contacts`` all the same."""
    case = _case(tmp_path, "grid")
    props = case / "constant" / "fiberCloudProperties"
    text = props.read_text()
    text = re.sub(r"\s*fields \([^)]*\);", "", text, count=1)
    text = re.sub(r"segments\s+\d+;", "segments 1;", text, count=1)
    text = re.sub(r"\bl\s+1e-3;", "l 3e-3;", text, count=1)
    rows = " ".join(f"({X0} {Y0} {Z0 + k * 1e-3:.17g})" for k in (-1, 0, 1))
    cols = " ".join(
        f"({X0 + x:.17g} {Y0 + 30e-6:.17g} {Z0})" for x in (-1.2e-3, -4e-4, 4e-4, 1.2e-3)
    )
    start = text.index("fiberSets")
    text = (
        text[:start]
        + f"""fiberSets
{{
    a {{ shape straight; direction (1 0 0); placement {{ type points; points ({rows}); }} }}
    b {{ shape straight; direction (0 0 1); placement {{ type points; points ({cols}); }} }}
}}
"""
    )
    props.write_text(text)
    run(["blockMesh"], case, foam_env)
    proc = run(["checkFiberCloud", "-writeInitialState"], case, foam_env)
    out = proc.stdout + proc.stderr
    m = re.search(
        r"Contacts of the placement: (\d+) segment pairs overlap \(gap < 0\), (\d+) within "
        r"the contact range \S+ m, smallest gap (\S+) m",
        out,
    )
    assert m, out[-2000:]
    assert int(m.group(1)) == 12 and int(m.group(2)) == 12, m.group(0)
    assert float(m.group(3)) == pytest.approx(30e-6 - D, rel=1e-9)
    st = read_state(case, "0", root=initial_state_root(case))
    assert st["a"].contacts is not None and st["b"].contacts is not None
    assert st["a"].contacts.ravel().tolist() == [4, 4, 4]
    assert st["b"].contacts.ravel().tolist() == [3, 3, 3, 3]
    assert st["a"].contacts_self is not None and not st["a"].contacts_self.any()


def test_statistics_series_and_info(placed: Path) -> None:
    """The series' row of each set at the written time against a hand computation from
    the written per-segment ``contacts`` (per fibre their sum; mean, variance with
    n - 1, variance/mean); ``foamfiber info`` gives the last values."""
    from foamfiber._info import case_info

    series = placed / "postProcessing" / "fiberCloud" / "contacts" / "0" / "contacts.dat"
    lines = series.read_text().splitlines()
    assert lines[1].split("\t") == [
        "# Time",
        "set",
        "fibres",
        "mean",
        "variance",
        "index",
        "contacts",
        "sliding",
        "minGap",
    ]
    rows = {r[1]: r for r in (ln.split("\t") for ln in lines[2:])}
    assert sorted(rows) == ["a", "b"] and all(r[0] == f"{DT:g}" for r in rows.values())
    st = read_state(placed, f"{DT:g}")
    for name, row in rows.items():
        per_fibre = st[name].contacts.sum(axis=1)  # type: ignore[union-attr]
        mean = per_fibre.mean()
        var = per_fibre.var(ddof=1) if per_fibre.size > 1 else 0.0
        assert int(row[2]) == per_fibre.size
        assert float(row[3]) == pytest.approx(mean, rel=1e-6)
        assert float(row[4]) == pytest.approx(var, rel=1e-6, abs=1e-12)
        assert float(row[5]) == pytest.approx(var / mean if mean else 0.0, rel=1e-6, abs=1e-12)
        assert int(row[6]) == 9 and float(row[8]) == pytest.approx(-D, rel=1e-9)
    # by hand: set a's fibres touch 7, 8 and 0 other segments: mean 5, variance 19
    assert float(rows["a"][5]) == pytest.approx(19 / 5, rel=1e-6)
    text = case_info(placed).format()
    assert re.search(
        rf"contacts at t = {DT:g} s: 5 per fibre \(variance 19, flocculation index "
        r"variance/mean 3.8, 3 fibres\)",
        text,
    ), text


def test_contact_fields_in_the_results_series(placed: Path) -> None:
    """read_results carries the contact outputs (T, F, N) and (T, F): the series' values
    are those read_state gives at each written time."""
    from foamfiber._results import read_results

    res = read_results(placed)
    st = read_state(placed, f"{DT:g}")
    for name in ("a", "b"):
        s = res[name]
        assert s.contacts is not None and s.contact_fibers is not None
        assert s.contact_force is not None and s.contact_force.shape[-1] == 3
        k = s.time_names.index(f"{DT:g}")
        np.testing.assert_array_equal(s.contacts[k], st[name].contacts)  # type: ignore[arg-type]
        np.testing.assert_array_equal(s.contact_fibers[k], st[name].contact_fibers)  # type: ignore[arg-type]
        again = s.state(k)
        np.testing.assert_array_equal(again.contacts, st[name].contacts)  # type: ignore[arg-type]
