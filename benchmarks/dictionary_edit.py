"""PyFoam against foamlib on one dictionary edit: time and what survives.

Edits one entry of a tutorial dictionary in a temporary copy with each
library (and with foamfiber.set_parameters, which uses foamlib) and prints a
table: wall time of read + edit + write (median of several repetitions, the
import excluded), whether the edit succeeded, whether the banner and the
comments survived, and how many lines of the file changed (1 is ideal).

    .venv/bin/python benchmarks/dictionary_edit.py [--repeat 20]
"""

from __future__ import annotations

import argparse
import difflib
import re
import shutil
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = ROOT / "tutorials" / "imposedShear"

EDITS = [
    # file, keyword path, new value (Python), new value (OpenFOAM text), set-up
    # of the copy (a regular expression and its replacement) or None
    (
        "constant/fiberCloudProperties",
        ("flow", "G"),
        [0, 10, 0, 0, 0, 0, 0, 0, 0],
        "(0 10 0 0 0 0 0 0 0)",
        None,
    ),
    (
        "constant/fiberCloudProperties",
        ("flow", "G"),
        [0, 10, 0, 0, 0, 0, 0, 0, 0],
        "(0 10 0 0 0 0 0 0 0)",
        (r"wallInteraction\s+\w+;", "wallInteraction remove;"),
    ),
    ("system/controlDict", ("endTime",), 0.1, "0.1", None),
]


def pyfoam_edit(path: Path, keys: tuple[str, ...], value: object, text: str) -> None:
    from PyFoam.RunDictionary.ParsedParameterFile import ParsedParameterFile

    f = ParsedParameterFile(str(path))
    d = f.content
    for k in keys[:-1]:
        d = d[k]
    d[keys[-1]] = text
    f.writeFile()


def foamlib_edit(path: Path, keys: tuple[str, ...], value: object, text: str) -> None:
    import foamlib

    foamlib.FoamFile(path)[keys] = value


def foamfiber_edit(path: Path, keys: tuple[str, ...], value: object, text: str) -> None:
    import foamfiber

    case = path.parents[1]
    key = ".".join(keys) if path.name == "fiberCloudProperties" else f"{path.name}.{keys[0]}"
    foamfiber.set_parameters(case, {key: text})


def measure(
    edit: Callable[[Path, tuple[str, ...], object, str], None],
    rel: str,
    keys: tuple[str, ...],
    value: object,
    text: str,
    setup: tuple[str, str] | None,
    repeat: int,
) -> dict[str, str]:
    times: list[float] = []
    result: dict[str, str] = {}
    for i in range(repeat):
        with tempfile.TemporaryDirectory() as tmp:
            case = Path(tmp) / "case"
            shutil.copytree(TUTORIAL, case, ignore=shutil.ignore_patterns("[1-9]*", "log.*"))
            path = case / rel
            if setup is not None:
                path.write_text(re.sub(setup[0], setup[1], path.read_text()))
            before = path.read_text()
            t0 = time.perf_counter()
            try:
                edit(path, keys, value, text)
            except Exception as exc:  # noqa: BLE001 - a failure is a result here
                msg = " ".join(str(exc).split())
                msg = msg.split(" @ ", 1)[1] if " @ " in msg else msg  # PyFoam: the token
                return {
                    "ok": f"no: {type(exc).__name__} at {msg[:50]}",
                    "time": "-",
                    "banner": "-",
                    "comments": "-",
                    "changed": "-",
                }
            times.append(time.perf_counter() - t0)
            if i == 0:
                after = path.read_text()
                comments_before = [ln.strip() for ln in before.splitlines() if "//" in ln]
                kept = sum(1 for c in comments_before if c.split("//", 1)[1] in after)
                diff = [
                    ln
                    for ln in difflib.unified_diff(
                        before.splitlines(), after.splitlines(), lineterm="", n=0
                    )
                    if ln.startswith(("+", "-")) and not ln.startswith(("+++", "---"))
                ]
                result = {
                    "ok": "yes",
                    "banner": "yes" if before.splitlines()[1] in after else "no",
                    "comments": f"{kept}/{len(comments_before)}",
                    "changed": str(
                        max(
                            sum(d.startswith("+") for d in diff),
                            sum(d.startswith("-") for d in diff),
                        )
                    ),
                }
    result["time"] = f"{1e3 * statistics.median(times):.1f}"
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=20)
    args = parser.parse_args()
    # imports outside the timing
    import foamlib  # noqa: F401
    from PyFoam.RunDictionary.ParsedParameterFile import ParsedParameterFile  # noqa: F401

    import foamfiber  # noqa: F401

    rows = []
    for rel, keys, value, text, setup in EDITS:
        for name, fn in (
            ("PyFoam", pyfoam_edit),
            ("foamlib", foamlib_edit),
            ("foamfiber.set_parameters", foamfiber_edit),
        ):
            r = measure(fn, rel, keys, value, text, setup, args.repeat)
            what = f"{Path(rel).name}: {'.'.join(keys)} = {text}"
            if setup is not None:
                what += f" (with '{setup[1]}')"
            rows.append((name, what, r))
    head = (
        "library",
        "edit",
        "time [ms]",
        "edit ok",
        "banner kept",
        "comments kept",
        "lines changed",
    )
    table = [head] + [
        (n, e, r["time"], r["ok"], r["banner"], r["comments"], r["changed"]) for n, e, r in rows
    ]
    widths = [max(len(row[i]) for row in table) for i in range(len(head))]
    for k, row in enumerate(table):
        print(" | ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)))
        if k == 0:
            print("-|-".join("-" * w for w in widths))
    print(
        f"\n(median of {args.repeat} edits, read + edit + write, imports excluded; "
        "foamfiber.set_parameters also validates the case)"
    )


if __name__ == "__main__":
    main()
