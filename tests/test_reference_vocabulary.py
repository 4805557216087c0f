"""One vocabulary of the model options (issue 20): the reference's ``Options``, the
case dictionary and the C++ defaults.

References, none of them the table under test:

- the fields of ``Options`` and ``Elasticity`` (dataclasses.fields): the table
  (``foamfiber.reference.CASE_OPTIONS``) must name each one;
- the C++ sources under src/fiberCloud: every keyword the fibre set's reader reads
  must be a row of the table or one of the set's non-model keywords (shape,
  placement, ...), and the defaults written in the reader's calls must be the
  table's;
- the checker (``checkFiberCloud``), which lists the keywords of a fibre set, the
  force terms, the keywords of ``elasticJoints`` and the values of each word entry
  when given a wrong one (every keyword it knows is a row or a non-model keyword);
- the solver (fiberIcoFoam) itself: on a case whose sets give nothing but the
  required entries, the trajectories and joint forces it writes equal those of
  the reference run with ``Options()`` (and ``Options(dynamic_drag=True)``,
  ``Options(solver="tikhonov")``, elastic joints with ``E`` only) to 1e-9. With
  acb2981's reference defaults (``dynamic_drag=True``, ``tikhonov_alpha=1e-6``)
  the plain set differs by the dynamic drag and the Tikhonov set's joint forces
  by the regularisation (1e-7 relative, 20 segments).
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import foamfiber as ff
from foamfiber import reference as ref
from foamfiber._refcase import reference_case, run_reference_case

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "fiberCloud"

#: Keywords of a fibre set that are not options of the model: its segments,
#: shape, placement, injection and initial velocity (``FiberSet`` / the case), and
#: the cloud's turbulent dispersion (per-fibre eddies added to the sampled flow,
#: docs/model.md 15; its numpy reference is ``reference._dispersion``, not Options).
NON_MODEL = {
    "segments", "d", "l", "rho", "shape", "direction", "angle", "normal", "file",
    "placement", "injection", "initialVelocity", "dispersion",
}  # fmt: skip


def _same(a: Any, b: Any) -> bool:
    """Field-by-field equality of Options / Elasticity / arrays."""
    if dataclasses.is_dataclass(a) and dataclasses.is_dataclass(b):
        return type(a) is type(b) and all(
            _same(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a)
        )
    if a is None or b is None:
        return a is b
    if isinstance(a, np.ndarray | float | int) and not isinstance(a, bool):
        return bool(np.array_equal(np.asarray(a), np.asarray(b)))
    return bool(a == b)


def _field(options: ref.Options, name: str) -> Any:
    head, _, tail = name.partition(".")
    value = getattr(options, head)
    return getattr(value, tail) if tail else value


# --------------------------------------------------------------------------- #
# the table against the dataclasses
# --------------------------------------------------------------------------- #
def test_table_names_every_field() -> None:
    fields = {f.name for f in dataclasses.fields(ref.Options)}
    fields |= {f"elastic.{f.name}" for f in dataclasses.fields(ref.Elasticity)}
    rows = {row.field for row in ref.CASE_OPTIONS}
    assert rows == fields, (sorted(fields - rows), sorted(rows - fields))
    terms = [row.keyword for row in ref.CASE_OPTIONS if row.kind.startswith("term")]
    assert sorted(terms) == sorted(ref.FORCE_TERMS)


def test_options_defaults_are_the_case_defaults() -> None:
    """``Options()`` is a case without the optional entries: each field's default is
    the table's C++ default (checked against C++ below), its terms DEFAULT_FORCES."""
    opts = ref.Options()
    for row in ref.CASE_OPTIONS:
        if row.kind == "entry":
            assert _field(opts, row.field) == row.default, row
        elif row.kind == "term":
            assert _field(opts, row.field) is (row.keyword in ref.DEFAULT_FORCES), row
        elif row.kind in ("term+entry", "term+cloud"):
            assert _field(opts, row.field) is None, row
    assert opts.to_case()["fiberDefaults.forces"] == list(ref.DEFAULT_FORCES)
    defaults = {f.name: f.default for f in dataclasses.fields(ref.Elasticity)}
    for row in ref.CASE_OPTIONS:
        if row.kind == "elastic" and row.default is not ref.REQUIRED:
            name = row.field.removeprefix("elastic.")
            expected = None if row.keyword == "equilibrium" else row.default  # straight
            assert defaults[name] == expected, row


_ROUND_TRIP = {
    "defaults": ref.Options(),
    "thesis terms": ref.Options(dynamic_drag=True, c_d=2.5, rotational_inertia="thinRod"),
    "tikhonov thesis": ref.Options(solver="tikhonov", tikhonov_alpha=1e-8, scheme="thesis"),
    "no fluid": ref.Options(
        viscous_drag=False, strain_torque=False, gravity=(0.0, 0.0, -9.81),
        external_force=np.tile([[0.0, 1e-9, 0.0], [0.0, 2e-9, 0.0]], (4, 1, 1)),
    ),
    "elastic": ref.Options(
        elastic=ref.Elasticity(young_modulus=1e9, damping_time=1e-4, moments="explicit"),
        start_end="pinned", scheme="extrapolated",
        external_torque=np.tile([[1e-12, 0.0, 0.0], [0.0, 0.0, 0.0]], (3, 1, 1)),
    ),
    "elastic G": ref.Options(
        elastic=ref.Elasticity(young_modulus=1e9, shear_modulus=2e8), start_end="clamped",
    ),
}  # fmt: skip


@pytest.mark.parametrize("name", list(_ROUND_TRIP))
def test_to_case_then_from_case(name: str) -> None:
    opts = _ROUND_TRIP[name]
    entries = opts.to_case(where="fiberSets.s")
    g = entries.pop("g", (0.0, 0.0, 0.0))
    plain = {k.removeprefix("fiberSets.s."): v for k, v in entries.items()}
    plain["segments"] = 2
    loads = [a for a in (opts.external_force, opts.external_torque) if a is not None]
    back = ref.Options.from_case(plain, g=g, n_fibers=loads[0].shape[0] if loads else 1)
    assert _same(back, opts), (back, opts)


def test_from_case_defaults_and_curvature() -> None:
    opts = ref.Options.from_case({"forces": "viscousDrag"})
    assert not opts.strain_torque and not opts.dynamic_drag and opts.tikhonov_alpha == 0.0
    el = ref.Options.from_case(
        {
            "forces": ["viscousDrag", "elasticJoints"],
            "segments": 3,
            "l": [1e-3, 2e-3, 3e-3],
            "elasticJoints": {"E": 1e9, "equilibrium": "curvature", "curvature": [10, 0, 2]},
        }
    ).elastic
    assert el is not None and el.equilibrium is not None
    np.testing.assert_array_equal(el.equilibrium, [[15e-3, 0, 3e-3], [25e-3, 0, 5e-3]])
    assert float(el.shear_modulus) == 1e9 / 2.6 and el.damping_time == 0.0  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="forces: unknown force term 'drag'; valid: viscousDrag"):
        ref.Options.from_case({"forces": ["drag"]})


def test_to_case_refuses_what_a_case_cannot_say() -> None:
    ext = np.zeros((2, 3, 3))
    ext[1, 0, 0] = 1.0
    with pytest.raises(ValueError, match="external_force: differs between fibres"):
        ref.Options(external_force=ext).to_case()
    per_joint = ref.Elasticity(young_modulus=np.array([1e9, 2e9]))
    with pytest.raises(ValueError, match="modulus per joint has no case entry"):
        ref.Options(elastic=per_joint).to_case()
    bent = ref.Elasticity(young_modulus=1e9, equilibrium=np.zeros((2, 3)))
    with pytest.raises(ValueError, match="equilibrium initial or curvature"):
        ref.Options(elastic=bent).to_case()


# --------------------------------------------------------------------------- #
# the table against the C++ sources
# --------------------------------------------------------------------------- #
_READ = re.compile(
    r'fiberInput::\w+\s*(?:<[^>]*>)?\s*\(\s*(?P<d1>\w+)\s*,\s*"(?P<k1>\w+)"'
    r'|\b(?P<d2>\w+)\.(?:found|isDict|subDict|get\w*|readEntry|readIfPresent|lookup\w*)'
    r'\s*(?:<[^>]*>)?\s*\(\s*"(?P<k2>\w+)"'
)


def _keywords_read_by_the_set() -> dict[str, set[str]]:
    """Per C++ variable (``dict``: the set, ``forces``: its list, ``ed``: its elastic
    joints), the keywords src/fiberCloud/fiberSet/ reads from it."""
    found: dict[str, set[str]] = {}
    for path in sorted((SRC / "fiberSet").glob("*.[CH]")):
        for m in _READ.finditer(path.read_text()):
            var, key = (m["d1"], m["k1"]) if m["k1"] else (m["d2"], m["k2"])
            found.setdefault(var, set()).add(key)
    return found


def test_every_keyword_the_set_reader_reads_is_in_the_table() -> None:
    found = _keywords_read_by_the_set()
    model = {row.keyword for row in ref.CASE_OPTIONS if row.kind != "elastic"}
    elastic = {row.keyword for row in ref.CASE_OPTIONS if row.kind == "elastic"}
    set_level = found.get("dict", set()) | found.get("forces", set())
    unknown = sorted(set_level - model - NON_MODEL - {"forces"})
    assert not unknown, f"read by src/fiberCloud/fiberSet but not in CASE_OPTIONS: {unknown}"
    assert not sorted(found.get("ed", set()) - elastic)
    # the scan sees the reader (a scan that finds nothing would pass)
    assert {"rotationalInertia", "solver", "tikhonovAlpha", "scheme", "startEnd"} <= set_level


def test_every_keyword_of_the_table_is_in_the_cpp_sources() -> None:
    suffixes = (".C", ".H", ".hpp", ".hxx", ".cpp")
    text = "\n".join(p.read_text() for p in SRC.rglob("*") if p.suffix in suffixes)
    literals = set(re.findall(r'"(\w+)"', text))
    # the registered terms and their coefficients are keywords by their
    # registration (terms/forceTerms.hxx: X(name, Type, default) and
    # C(term, name, default), stringified by the reader)
    literals |= set(re.findall(r"\bX\(\s*(\w+)\s*,\s*\w+\s*,", text))
    literals |= set(re.findall(r"\bC\(\s*\w+\s*,\s*(\w+)\s*,", text))
    for row in ref.CASE_OPTIONS:
        assert row.keyword in literals, row
        assert set(row.values) <= literals, row


_DEFAULTS = re.compile(
    r'readEnum\s*\(\s*dict\s*,\s*"(?P<e>\w+)"\s*,\s*\w+\s*,\s*\w+::(?P<ev>\w+)\s*\)'
    r'|readPositiveOrDefault\s*\(\s*dict\s*,\s*"(?P<p>\w+)"\s*,\s*(?P<pv>[-+.\deE]+)\s*,'
)


def test_defaults_written_in_the_reader_are_the_tables() -> None:
    found: dict[str, object] = {}
    for path in sorted((SRC / "fiberSet").glob("*.[CH]")):
        for m in _DEFAULTS.finditer(path.read_text()):
            if m["e"]:
                found[m["e"]] = m["ev"]
            else:
                found[m["p"]] = float(m["pv"])
    rows = {row.keyword: row for row in ref.CASE_OPTIONS if row.kind == "entry"}
    checked = {k: v for k, v in found.items() if k in rows}
    assert {"rotationalInertia", "solver", "tikhonovAlpha", "scheme", "startEnd"} <= set(checked)
    for key, value in checked.items():
        assert rows[key].default == value, (key, value, rows[key].default)


# --------------------------------------------------------------------------- #
# the table against the checker and the solver
# --------------------------------------------------------------------------- #
_WALLS = "(0.04 0.04 0.05)", "(0.06 0.06 0.05)"


def _set(name: str, extra: str, seed: int, segments: int = 7) -> str:
    lo, hi = _WALLS
    return f"""
    {name}
    {{
        segments    {segments};
        d           50e-6;
        l           1e-3;
        rho         1380;
        shape       straight;
        direction   (1 1 0);
        placement   {{ type box; count 3; min {lo}; max {hi}; seed {seed}; }}
        {extra}
    }}"""


_SETS = {
    # set: (its model entries: nothing optional, the reference's options)
    "plain": ("forces (viscousDrag strainTorque);", ref.Options()),
    "dynamic": (
        "forces (viscousDrag dynamicDrag strainTorque);",
        ref.Options(dynamic_drag=True),
    ),
    "tikhonov": (
        "forces (viscousDrag strainTorque); solver tikhonov;",
        ref.Options(solver="tikhonov"),
    ),
    "elastic": (
        "forces (viscousDrag strainTorque elasticJoints); elasticJoints { E 1e9; }",
        ref.Options(elastic=ref.Elasticity(young_modulus=1e9)),
    ),
}


def _minimal_case(tmp_path: Path) -> Path:
    """imposedShear with sets that give the required entries only (20 segments for
    tikhonov, where the regularisation shows)."""
    case = ff.new_case("imposedShear", tmp_path / "minimal")
    props = case / "constant" / "fiberCloudProperties"
    sets = "".join(
        _set(name, extra, seed, 20 if name == "tikhonov" else 7)
        for seed, (name, (extra, _)) in enumerate(_SETS.items(), start=1)
    )
    props.write_text(
        props.read_text().split("rhoFluid")[0]
        + "rhoFluid 1.2;\n"
        + "flow { type linear; U0 (-0.5 0 0); G (0 10 0  0 0 0  0 0 0); }\n"
        + "fiberSets\n{"
        + sets
        + "\n}\n"
    )
    ff.set_parameters(
        case,
        {
            "controlDict.endTime": 0.2,
            "controlDict.deltaT": 1e-3,
            "controlDict.writeInterval": 0.05,
            "controlDict.writePrecision": 17,
        },
    )
    return case


@pytest.mark.solver
def test_the_checker_lists_the_tables_words(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """Each word list of the table is the one the checker gives for a wrong word."""
    case = ff.new_case("imposedShear", tmp_path / "words")

    def valid(values: dict[str, object], pattern: str) -> list[str]:
        with pytest.raises(ff.InvalidParameterError) as err:
            ff.set_parameters(case, values, env=foam_env)
        text = " ".join(err.value.problems)
        m = re.search(pattern + r": \d*\(([^)]*)\)", text)
        assert m, text
        return m.group(1).split()

    s = "fiberSets.horizontal"
    assert valid({f"{s}.forces": "(wrong)"}, "Valid force terms") == list(ref.FORCE_TERMS)
    # every keyword of a set: the table's (but the cloud's g) and the non-model ones
    model = {r.keyword for r in ref.CASE_OPTIONS if r.kind in ("entry", "term+entry")}
    known = set(valid({f"{s}.wrong": 1}, "Valid keywords"))
    assert known == model | NON_MODEL | {"forces"}, (known - model - NON_MODEL, model - known)
    elastic = {
        f"{s}.forces": "(viscousDrag elasticJoints)",
        f"{s}.elasticJoints": "{ E 1e9; wrong 1; }",
    }
    rows = [r for r in ref.CASE_OPTIONS if r.kind == "elastic"]
    assert sorted(valid(elastic, "Valid keywords")) == sorted({r.keyword for r in rows})
    for row in ref.CASE_OPTIONS:
        if row.kind == "entry" and row.values:
            assert valid({f"{s}.{row.keyword}": "wrong"}, "Valid values") == list(row.values)
        elif row.kind == "elastic" and row.values:
            bad = {**elastic, f"{s}.elasticJoints": f"{{ E 1e9; {row.keyword} wrong; }}"}
            assert valid(bad, "Valid values") == list(row.values), row


@pytest.mark.solver
def test_options_mean_the_case_without_optional_entries(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    case = _minimal_case(tmp_path)
    ff.run_case(case, env=foam_env, progress=False)
    solver = ff.read_results(case)
    rc = reference_case(case, env=foam_env)
    props = ff.read_dictionary(case / "constant" / "fiberCloudProperties")
    for s in rc.sets:
        opts = _SETS[s.name][1]
        # the case's translation is these options (without the per-fibre equilibrium)
        assert _same(ref.Options.from_case(ff.merged_set(props, s.name)[0]), opts), s.name
        s.options = opts  # the reference runs the options as written, not the translation
    reference = run_reference_case(rc)
    assert reference.time_names == solver.time_names == ("0.05", "0.1", "0.15", "0.2")
    for s in solver:
        r = reference[s.name]
        np.testing.assert_array_equal(r.present, s.present)
        scale = np.abs(s.centre).max()
        err = np.abs(r.centre - s.centre).max() / scale
        assert err < 1e-9, f"{s.name}: positions differ by {err:.3g} (relative)"
        moved = np.abs(s.centre[-1] - s.centre[0]).max()
        assert moved > 1e-4, f"{s.name}: the fibres did not move ({moved:.3g} m)"
        jf = np.abs(s.joint_force).max()
        err_x = np.abs(r.joint_force - s.joint_force).max() / jf
        print(f"{s.name}: centres {err:.3g}, joint forces {err_x:.3g}, moved {moved:.2g} m")
        assert err_x < 1e-9, f"{s.name}: joint forces differ by {err_x:.3g} (relative)"


@pytest.mark.solver
def test_to_case_writes_a_case_the_checker_accepts(
    tmp_path: Path, foam_env: dict[str, str]
) -> None:
    """Options.to_case through set_parameters and the checker, read back by from_case:
    every option of the table that a case can say, on three sets."""
    case = _minimal_case(tmp_path)
    props_path = case / "constant" / "fiberCloudProperties"
    loads = np.zeros((1, 7, 3))
    loads[0, :, 2] = np.linspace(-1e-9, 1e-9, 7)
    no_fluid = ref.Options(
        viscous_drag=False, strain_torque=False, rotational_inertia="thinRod",
        gravity=(0.0, -9.81, 0.0), external_force=loads,
    )  # fmt: skip
    elastic = dataclasses.replace(_ROUND_TRIP["elastic"], external_torque=loads)
    for name, opts in (
        ("plain", _ROUND_TRIP["thesis terms"]),
        ("dynamic", no_fluid),
        ("elastic", elastic),
    ):
        warnings = ff.set_parameters(case, opts.to_case(where=f"fiberSets.{name}"), env=foam_env)
        # accepted; the one warning: moments explicit (as asked) above their step limit
        assert all("limit of explicit elastic moments" in w for w in warnings), warnings
        props = ff.read_dictionary(props_path)
        entries = ff.merged_set(props, name)[0]
        back = ref.Options.from_case(entries, g=props.get("g", (0.0, 0.0, 0.0)))
        assert _same(back, opts), name
