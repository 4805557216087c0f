"""Pictures: pyvista renders of flow and fibres, matplotlib time series.

Reference: the requested picture size in pixels, and non-blank content (the
pixel variance of a blank picture is 0; a flow with fibres and axes is not).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib import image

import foamfiber as ff
from foamfiber._cli import main


def _check_png(path: Path, width: int, height: int) -> None:
    assert path.suffix == ".png" and path.is_file(), path
    pixels = image.imread(path)
    assert pixels.shape[:2] == (height, width), f"{path}: {pixels.shape}"
    assert float(np.var(pixels[..., :3])) > 1e-4, f"{path} is blank"


def test_time_series_plots(tmp_path: Path) -> None:
    case = ff.new_case("imposedShear", tmp_path / "shear")
    ff.set_parameters(
        case,
        {
            "controlDict.endTime": 0.05,
            "controlDict.writeInterval": 0.01,
            "flow.G": "(0 10 0 0 0 0 0 0 0)",
        },
    )
    res = ff.run_reference(case)
    paths = ff.plot_time_series(
        res.case, quantities=ff.PLOT_QUANTITIES, out_dir=tmp_path / "plots", size=(640, 480)
    )
    assert [p.name for p in paths] == [f"{q}.png" for q in ff.PLOT_QUANTITIES]
    for p in paths:
        _check_png(p, 640, 480)
    with pytest.raises(ValueError, match="unknown quantity speed; allowed: energy"):
        ff.plot_time_series(res.case, quantities=["speed"])
    # the command line: default quantities into CASE/images
    assert main(["plot", str(res.case), "--quantity", "orientation"]) == 0
    _check_png(res.case / "images" / "orientation.png", 900, 600)


@pytest.mark.solver
def test_flow_and_fibres_of_the_cavity(
    tmp_path: Path, foam_env: dict[str, str], capsys: pytest.CaptureFixture[str]
) -> None:
    case = ff.new_case("cavity", tmp_path / "cavity")
    ff.set_parameters(
        case,
        {
            "blockMeshDict.blocks": "(hex (0 1 2 3 4 5 6 7) (20 20 1) simpleGrading (0.2 0.2 1))",
            "controlDict.endTime": 0.2,
            "controlDict.writeInterval": 0.1,
        },
    )
    ff.run_case(case, env=foam_env, progress=False)
    paths = ff.render_flow(case, times=[0, 0.2], window_size=(480, 360))
    assert [p.name for p in paths] == ["U_t0.png", "U_t0.2.png"]
    for p in paths:
        _check_png(p, 480, 360)
    # without the cloud's VTK output the fibres come from the lagrangian state
    import shutil

    shutil.rmtree(case / "VTK")
    assert (
        main(
            [
                "pictures",
                str(case),
                "--times",
                "0.2",
                "--size",
                "320",
                "240",
                "--out",
                str(tmp_path / "pics"),
            ]
        )
        == 0
    )
    out = Path(capsys.readouterr().out.strip())
    _check_png(out, 320, 240)
