"""Forgacs-Mason regimes of a flexible-shear case (the ``flexibleShear`` tutorial).

One fibre set per bending ratio ``S = E I_a/(eta gammadot L^4)`` through one
flip in simple shear (docs/model.md 9.10): :func:`forgacs_mason_shape` and
:func:`write_shape_file` make the initial fibres, :func:`case_regimes` gives
``R/L`` over time (``R`` end to end, ``L = sum l``) and the regime per set,
:func:`regime_table` sets it against :func:`foamfiber.reference.forgacs_mason_study`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from foamfiber import reference as ref
from foamfiber._case import case_path, merged_set, read_dictionary
from foamfiber._results import Results, read_results
from foamfiber.reference import forgacs_mason_shape

__all__ = ["SetRegime", "case_regimes", "forgacs_mason_shape", "regime_table", "write_shape_file"]

FloatArray = NDArray[np.float64]


def write_shape_file(
    path: str | os.PathLike[str],
    r: ArrayLike,
    z: ArrayLike,
    y: ArrayLike | None = None,
) -> Path:
    """Write a shape file of fibre sets with ``shape file``.

    Parameters
    ----------
    path
        File to write (parent folders are made).
    r : array_like, shape (F, N, 3) or (N, 3)
        Segment centres [m].
    z : array_like, same shape as ``r``
        Segment axes [-].
    y : array_like, same shape as ``r``, optional
        Frame axes [-]: 9 columns ``rx ry rz zx zy zz yx yy yz``; without them 6
        columns (the solver then makes untwisted frames by parallel transport).

    Returns
    -------
    Path
        The file, one segment per line, 17 significant digits.

    """
    ra = np.asarray(r, dtype=np.float64).reshape(-1, 3)
    za = np.asarray(z, dtype=np.float64).reshape(-1, 3)
    cols = [ra, za] if y is None else [ra, za, np.asarray(y, dtype=np.float64).reshape(-1, 3)]
    rows = np.concatenate(cols, axis=1)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    lines = [" ".join(f"{v:.17g}" for v in row) for row in rows]
    out.write_text("\n".join(lines) + "\n")
    return out


@dataclass(frozen=True)
class SetRegime:
    """The flip of one fibre set (its first fibre).

    Attributes
    ----------
    name : str
        Fibre set.
    young_modulus, stiffness_ratio : float
        ``elasticJoints.E`` [Pa]; ``S = E I_a/(eta gammadot L^4)`` [-].
    strain, end_to_end : ndarray, shape (T,)
        ``gammadot t`` and ``R/L`` at the written times [-].
    min_end_to_end, strain_at_min, final_end_to_end : float
        ``min R/L``, ``gammadot t`` at it, ``R/L`` at the last time [-].
    regime : str
        ``rigid rotation``, ``springy rotation`` or ``snake turn``
        (:func:`foamfiber.reference.classify_rotation` of ``R/L`` after the start).

    """

    name: str
    young_modulus: float
    stiffness_ratio: float
    strain: FloatArray
    end_to_end: FloatArray
    min_end_to_end: float
    strain_at_min: float
    final_end_to_end: float
    regime: str


def _shear_rate(props: dict[str, object]) -> float:
    flow = props["flow"]
    assert isinstance(flow, dict)
    g = np.asarray(flow["G"], dtype=np.float64).reshape(3, 3)
    rest = g.copy()
    rest[0, 1] = 0.0
    if flow.get("type") != "linear" or np.any(rest != 0.0) or not g[0, 1] > 0:
        raise ValueError(
            "the case needs a simple shear, flow { type linear; G (0 gammadot 0  0 0 0  0 0 0); }"
        )
    return float(g[0, 1])


def case_regimes(
    case: str | os.PathLike[str],
    *,
    results: Results | None = None,
    cloud: str = "fiberCloud",
) -> list[SetRegime]:
    """Regime of every fibre set with elastic joints of a simple-shear case.

    Parameters
    ----------
    case
        Case folder with ``flow { type linear; }`` and ``G`` a simple shear
        ``du_x/dy = gammadot > 0``; its ``constant/fiberCloudProperties`` gives
        ``E`` per set and ``rhoFluid``, ``constant/transportProperties`` ``nu``.
    results
        The run's results (or :func:`foamfiber.run_reference`'s); read when None.
    cloud
        Cloud name.

    Returns
    -------
    list of SetRegime
        In the order of ``fiberSets``, sets with elastic joints only; minimum
        and regime over the written times; strain ``gammadot (t - startTime)``.

    Raises
    ------
    ValueError
        If the flow is not a simple shear.

    """
    root = case_path(case)
    props = read_dictionary(root / "constant" / f"{cloud}Properties")
    shear = _shear_rate(props)
    nu = read_dictionary(root / "constant" / "transportProperties")["nu"]
    eta = float(props["rhoFluid"]) * float(getattr(nu, "value", nu))
    res = results if results is not None else read_results(root, cloud=cloud)
    start = float(read_dictionary(root / "system" / "controlDict").get("startTime", 0))
    out = []
    for name in props["fiberSets"]:
        entries, _ = merged_set(props, name)
        forces = entries["forces"]
        forces = [forces] if isinstance(forces, str) else list(forces)
        if "elasticJoints" not in forces:
            continue
        e_mod = float(entries["elasticJoints"]["E"])
        s = res[name]
        d = float(s.d[0])
        contour = s.contour_length
        ratio = float(ref.stiffness_ratio(e_mod, d, contour, eta, shear))
        rl = s.end_to_end()[:, 0] / contour
        strain = shear * (s.times - start)  # the written times: all after the start
        k = int(np.argmin(rl))
        regime = ref.classify_rotation(rl)
        at = float(rl[k]), float(strain[k]), float(rl[-1])
        out.append(SetRegime(name, e_mod, ratio, strain, rl, *at, regime))
    return out


def regime_table(
    regimes: Sequence[SetRegime],
    reference: Sequence[ref.RegimeRow] | None = None,
    *,
    title: str = "fiberIcoFoam",
) -> str:
    """Markdown table of the regimes, with the reference study alongside.

    Parameters
    ----------
    regimes : sequence of SetRegime
        The run (:func:`case_regimes`).
    reference : sequence of foamfiber.reference.RegimeRow, optional
        :func:`foamfiber.reference.forgacs_mason_study` for the same ``S``, one
        row per regime in the same order.
    title : str
        Name of the run in the column headings.

    Returns
    -------
    str
        One line per set: ``S``, ``E`` [Pa], then for run and reference ``min
        R/L``, ``gammadot t`` at it (``-`` if ``min R/L >= 0.9995``), ``R/L`` at
        the end, the regime; ``agree`` whether the regimes are the same.

    Raises
    ------
    ValueError
        If ``reference`` does not have one row per regime with the same ``S``.

    """
    if reference is not None:
        if len(reference) != len(regimes) or any(
            not math.isclose(a.stiffness_ratio, b.stiffness_ratio, rel_tol=1e-9)
            for a, b in zip(regimes, reference, strict=True)
        ):
            raise ValueError("the reference rows must have the S of the regimes, in order")

    def at_min(r_min: float, strain: float) -> str:
        return "-" if r_min >= 0.9995 else f"{strain:.2f}"

    head = ["set", "S", "E [Pa]", f"min R/L ({title})", "gammadot t at min", "R/L at end", "regime"]
    if reference is not None:
        head += ["min R/L (reference)", "gammadot t at min (reference)", "regime (reference)"]
        head += ["agree"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for k, g in enumerate(regimes):
        row = [g.name, f"{g.stiffness_ratio:.3g}", f"{g.young_modulus:.3g}"]
        row += [f"{g.min_end_to_end:.4f}", at_min(g.min_end_to_end, g.strain_at_min)]
        row += [f"{g.final_end_to_end:.4f}", g.regime]
        if reference is not None:
            r = reference[k]
            row += [f"{r.min_end_to_end:.4f}", at_min(r.min_end_to_end, r.strain_at_min)]
            row += [r.regime, "yes" if r.regime == g.regime else "no"]
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"
