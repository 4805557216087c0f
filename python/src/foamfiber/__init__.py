"""foamfiber: flexible fibres carried by OpenFOAM flows.

Set up, run and post-process fiberIcoFoam cases from Python (or from the
``foamfiber`` command line)::

    import foamfiber as ff

    case = ff.FiberCase.new("imposedShear", "shear")   # a copy of a tutorial
    case.set({"flow.G": "(0 10 0 0 0 0 0 0 0)", "controlDict.endTime": 0.2})
    case.validate()                     # the solver's own checker (checkFiberCloud)
    case.run()                          # blockMesh, fiberIcoFoam, progress bar
    res = case.results()                # (T, F, N, 3) arrays per fibre set
    res["horizontal"].end_to_end()      # (T, F) [m]
    case.plot()                         # images/energy.png, ...
    ref = case.reference()              # the numpy model from the solver's start

Units are SI (m, s, kg, N, J); angles in radians unless a name says degrees.
Each :class:`FiberCase` method is a module function of the same meaning
(``case.run()`` is ``run_case(case)``, ``case.results()`` is
``read_results(case)``, ...), importable from here for scripts.

Subpackages
-----------
reference
    Pure-numpy implementation of the fibre model of ``docs/model.md``.
"""

from __future__ import annotations

from foamfiber._case import (
    CaseNotFoundError,
    expand_path,
    get_parameter,
    list_tutorials,
    merged_set,
    new_case,
    parse_value,
    read_dictionary,
    set_parameters,
    tutorials_dir,
)
from foamfiber._export import export_fibers, read_fibres_vtk, read_vtk_series
from foamfiber._fibercase import FiberCase
from foamfiber._imposed import linear_flow_of, write_imposed_flow
from foamfiber._info import CaseInfo, SetInfo, case_info
from foamfiber._pictures import PLOT_QUANTITIES, plot_time_series, render_flow
from foamfiber._refcase import reference_case, run_reference
from foamfiber._regimes_post import (
    SetRegime,
    case_regimes,
    forgacs_mason_shape,
    regime_table,
    write_shape_file,
)
from foamfiber._results import (
    FiberSetSeries,
    FiberSetState,
    Results,
    initial_state,
    read_field,
    read_results,
    read_state,
    written_times,
)
from foamfiber._run import (
    CaseLockedError,
    OpenFOAMNotFoundError,
    RunFailedError,
    RunResult,
    SolverNotBuiltError,
    has_mesh,
    run_application,
    run_case,
)
from foamfiber._validate import InvalidParameterError, validate_case

__all__ = [
    "CaseInfo",
    "CaseLockedError",
    "CaseNotFoundError",
    "FiberCase",
    "FiberSetSeries",
    "FiberSetState",
    "InvalidParameterError",
    "OpenFOAMNotFoundError",
    "Results",
    "RunFailedError",
    "RunResult",
    "SolverNotBuiltError",
    "__version__",
    "list_tutorials",
    "read_fibres_vtk",
    "read_results",
    "read_vtk_series",
]

# module functions behind the FiberCase methods and the command line, for scripts
_functions = (
    PLOT_QUANTITIES,
    SetInfo,
    SetRegime,
    case_info,
    case_regimes,
    expand_path,
    export_fibers,
    forgacs_mason_shape,
    get_parameter,
    has_mesh,
    initial_state,
    linear_flow_of,
    merged_set,
    new_case,
    parse_value,
    plot_time_series,
    read_dictionary,
    read_field,
    read_state,
    reference_case,
    regime_table,
    render_flow,
    run_application,
    run_case,
    run_reference,
    set_parameters,
    tutorials_dir,
    validate_case,
    write_imposed_flow,
    write_shape_file,
    written_times,
)

__version__ = "0.1.0"
