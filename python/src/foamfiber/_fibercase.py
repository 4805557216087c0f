"""The object API: :class:`FiberCase`, one case folder and what can be done with it.

It wraps a :class:`foamlib.FoamCase` (``foam``) rather than subclassing it:
foamlib's ``run`` and ``clone`` run ``Allrun``/``Allclean`` and copy the output,
which would give them two meanings. Each method is a module function.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

from foamfiber._case import case_path, get_parameter, new_case, set_parameters

if TYPE_CHECKING:
    import foamlib

    from foamfiber._info import CaseInfo
    from foamfiber._results import Results
    from foamfiber._run import RunResult

__all__ = ["FiberCase"]


class FiberCase(os.PathLike[str]):
    """A fiberIcoFoam case folder (``path``, resolved; it must have ``system/controlDict``).

    Examples
    --------
    >>> case = FiberCase.new("imposedShear", "shear")          # doctest: +SKIP
    >>> case["flow.G"] = "(0 10 0 0 0 0 0 0 0)"                 # doctest: +SKIP
    >>> case.run()                                               # doctest: +SKIP
    >>> case.results()["horizontal"].end_to_end()                # doctest: +SKIP

    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = case_path(path)

    @classmethod
    def new(
        cls,
        tutorial: str | os.PathLike[str],
        dest: str | os.PathLike[str],
        *,
        overwrite: bool = False,
    ) -> FiberCase:
        """Copy a tutorial or a case without its run output (:func:`foamfiber.new_case`)."""
        return cls(new_case(tutorial, dest, overwrite=overwrite))

    def clone(self, dest: str | os.PathLike[str], *, overwrite: bool = False) -> FiberCase:
        """Copy this case without its run output to ``dest``."""
        return FiberCase.new(self.path, dest, overwrite=overwrite)

    def __fspath__(self) -> str:
        return str(self.path)

    def __repr__(self) -> str:
        return f"FiberCase('{self.path}')"

    @property
    def foam(self) -> foamlib.FoamCase:
        """The case as a :class:`foamlib.FoamCase` (time folders, fields, files)."""
        import foamlib

        return foamlib.FoamCase(self.path)

    def __getitem__(self, key: str) -> Any:
        """Value of one entry, e.g. ``case["flow.G"]`` (:func:`foamfiber.get_parameter`)."""
        return get_parameter(self.path, key)

    def __setitem__(self, key: str, value: Any) -> None:
        """Set one entry, validated (:meth:`set`)."""
        self.set({key: value})

    def set(
        self,
        values: Mapping[str, Any],
        *,
        validate: bool = True,
        env: Mapping[str, str] | None = None,
    ) -> list[str]:
        """Set entries if the checker accepts them: warnings (:func:`foamfiber.set_parameters`)."""
        return set_parameters(self.path, values, validate=validate, env=env)

    def validate(self, *, env: Mapping[str, str] | None = None) -> list[str]:
        """Check the case with ``checkFiberCloud``: warnings (:func:`foamfiber.validate_case`)."""
        from foamfiber._validate import validate_case

        return validate_case(self.path, env=env)

    def run(
        self,
        *,
        env: Mapping[str, str] | None = None,
        progress: bool = True,
        log_to: TextIO | None = None,
        np: int = 1,
        force: bool = False,
    ) -> list[RunResult]:
        """Validate, blockMesh if needed, run on ``np`` processors (:func:`foamfiber.run_case`)."""
        from foamfiber._run import run_case

        return run_case(self.path, env=env, progress=progress, log_to=log_to, np=np, force=force)

    def reference(self, **options: Any) -> Results:
        """Run the numpy reference on the case (:func:`foamfiber.run_reference`)."""
        from foamfiber._refcase import run_reference

        return run_reference(self.path, **options)

    def results(self, **options: Any) -> Results:
        """Fibre states at the written times (:func:`foamfiber.read_results`)."""
        from foamfiber._results import read_results

        return read_results(self.path, **options)

    def info(self) -> CaseInfo:
        """Summary of sets, counts, flow, times (:func:`foamfiber.case_info`)."""
        from foamfiber._info import case_info

        return case_info(self.path)

    def plot(self, **options: Any) -> list[Path]:
        """PNG time series of fibre quantities (:func:`foamfiber.plot_time_series`)."""
        from foamfiber._pictures import plot_time_series

        return plot_time_series(self.path, **options)

    def pictures(self, **options: Any) -> list[Path]:
        """PNG renders of the flow and the fibres (:func:`foamfiber.render_flow`)."""
        from foamfiber._pictures import render_flow

        return render_flow(self.path, **options)

    def export(self, **options: Any) -> Path:
        """Fibres as VTK polylines for ParaView (:func:`foamfiber.export_fibers`)."""
        from foamfiber._export import export_fibers

        return export_fibers(self.path, **options)
