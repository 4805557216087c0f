"""The regime check (docs/model.md section 16; src/fiberCloud/fiberCloud/fiberCloudRegime.C).

References:
- ductContraction (pimpleFoam, air at 2 m/s, fibres of d = 20 um injected from
  0.05 s and rebounding off the walls): the segment Reynolds number
  Re_s = d |u - v|/nu passes 1 within a few flow steps of the injection (a run
  to 0.2 s reached 7.3), outside the Stokes drag of viscousDrag (Re_s << 1,
  docs/model.md 3-4): the solver warns once per set, naming correlationDrag;
- the thesis tutorials (cavity, imposedShear) stay at Re_s < 1 (0.68 at most for
  the vertical fibre in 100 1/s shear): no warning, and the regime line at the
  write time gives the Stokes number tau |E| with |E| = 100 1/s exactly (simple
  shear u = 100 y: sqrt(2 E:E) = gammadot, analytic) and
  tau = m/(3 pi eta l X^A) from the reference's resistance functions;
- checkFiberCloud reports the response times at start and says that Re_s and
  the Stokes number need the flow; ``foamfiber info`` lists the last regime line
  of each set and the warning from the solver's log.
"""

from __future__ import annotations

import math
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from foamfiber import case_info
from foamfiber.reference import segment_resistance

from cloudcase import coarsen_cavity, copy_tutorial, run, set_control

pytestmark = pytest.mark.solver

WARNING = "where the Stokes drag of viscousDrag holds"


def test_duct_contraction_warns(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """A short ductContraction run (to 0.056 s, fibres from 0.05 s): the stiff set
    (Re_s 1.4 at 0.053 s) is warned about once, no set twice."""
    case = copy_tutorial("ductContraction", tmp_path)
    set_control(case, endTime="0.056", writeInterval="0.056")
    run(["blockMesh"], case, foam_env)
    check = run(["checkFiberCloud"], case, foam_env).stdout
    assert "Regime at start of set stiff: shortest segment response time" in check
    assert "Re_s and the Stokes number need the flow" in check
    out = run(["pimpleFoam"], case, foam_env).stdout
    flat = " ".join(out.split())
    for name in ("stiff", "flexible"):
        found = re.findall(
            rf"Fibre set {name}: segment Reynolds number Re_s up to (\S+), above 1 {WARNING}", flat
        )
        assert len(found) == (1 if name == "stiff" else len(found)) and len(found) <= 1, found
        assert all(float(f.rstrip(",")) > 1.0 for f in found)
    assert "correlationDrag" in out
    # foamfiber info lists the last regime line per set and the warning
    text = case_info(case).format()
    assert "regime (log): max Re_s" in text
    assert "warning: segment Reynolds number Re_s up to" in text


def _regime_lines(out: str) -> dict[str, dict[str, float]]:
    rows = {}
    pat = (
        r"regime of set (\S+): max Re_s (\S+), Stokes number (\S+) \(tau \|E\|, tau (\S+) s, "
        r"\|E\| (\S+) 1/s\), dt/tau (\S+)"
    )
    for m in re.finditer(pat, out):
        rows[m.group(1)] = dict(
            zip(
                ("re", "st", "tau", "strain", "dt_tau"),
                (float(m.group(i)) for i in range(2, 7)),
                strict=True,
            )
        )
    return rows


def test_cavity_is_silent(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """The cavity (coarsened to 20 x 20, to 0.04 s): regime lines, no warning."""
    case = copy_tutorial("cavity", tmp_path)
    coarsen_cavity(case, 20)
    set_control(case, endTime="0.04", writeInterval="0.02", deltaT="0.004")
    run(["blockMesh"], case, foam_env)
    out = run(["fiberIcoFoam"], case, foam_env).stdout
    assert WARNING not in out
    rows = _regime_lines(out)
    assert rows and all(r["re"] < 1 for r in rows.values())


def test_imposed_shear_is_silent(tmp_path: Path, foam_env: dict[str, str]) -> None:
    """imposedShear's case in u = (100 y, 0, 0), 5 steps: no warning; |E| = 100 1/s and the Stokes
    number tau |E| with tau = m/(3 pi eta l X^A) of the thesis fibre."""
    case = copy_tutorial("imposedShear", tmp_path)
    props = case / "constant" / "fiberCloudProperties"
    for entry, value, path in (
        ("flow/G", "(0 100 0  0 0 0  0 0 0)", props),
        ("endTime", "0.01", case / "system" / "controlDict"),
        ("deltaT", "0.002", case / "system" / "controlDict"),
        ("writeInterval", "0.01", case / "system" / "controlDict"),
    ):
        subprocess.run(
            ["foamDictionary", "-entry", entry, "-set", value, str(path)],
            env=foam_env,
            check=True,
            capture_output=True,
        )
    run(["blockMesh"], case, foam_env)
    subprocess.run(
        [
            str(Path(__file__).resolve().parents[1] / ".venv" / "bin" / "foamfiber"),
            "imposed-flow",
            str(case),
        ],
        env=foam_env,
        check=True,
        capture_output=True,
    )
    out = run(["fiberIcoFoam"], case, foam_env).stdout
    assert WARNING not in out
    rows = _regime_lines(out)
    assert set(rows) >= {"horizontal", "vertical"}
    props_text = props.read_text()
    d = float(re.search(r"\bd\s+([0-9.e+-]+);", props_text).group(1))  # type: ignore[union-attr]
    l = float(re.search(r"\bl\s+([0-9.e+-]+);", props_text).group(1))  # type: ignore[union-attr]  # noqa: E741
    rho = float(re.search(r"\brho\s+([0-9.e+-]+);", props_text).group(1))  # type: ignore[union-attr]
    rho_f = float(re.search(r"rhoFluid\s+([0-9.e+-]+);", props_text).group(1))  # type: ignore[union-attr]
    tp = (case / "constant" / "transportProperties").read_text()
    nu = float(re.search(r"nu\s+(?:\[[^\]]*\]\s*)?([0-9.e+-]+);", tp).group(1))  # type: ignore[union-attr]
    rf = segment_resistance(np.array([l]), np.array([d]))
    m = rho * math.pi * d**2 / 4 * l
    tau = m / (3 * math.pi * rho_f * nu * l * float(min(rf.XA[0], rf.YA[0])))
    for r in rows.values():
        assert r["strain"] == pytest.approx(100.0, rel=1e-9)
        assert r["tau"] == pytest.approx(tau, rel=1e-6)
        assert r["st"] == pytest.approx(100.0 * tau, rel=1e-6)
        assert r["re"] < 1
