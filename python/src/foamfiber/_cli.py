"""Command line ``foamfiber`` (``foamfiber --help``; python/README.md lists the commands).

Exit codes: 0 on success; 1 when the command fails, one line per problem on
stderr (``foamfiber <command>: <reason>``; a failed run adds the end of its
log); 2 for a usage error; 130 when interrupted (SIGINT or SIGTERM: a running
application is stopped cleanly first).
"""

from __future__ import annotations

import argparse
import math
import shlex
import signal
import sys
import threading
from pathlib import Path
from typing import Any

from foamfiber import __version__
from foamfiber._pictures import CAMERAS, PLOT_QUANTITIES

__all__ = ["main"]


def _new(args: argparse.Namespace) -> int:
    from foamfiber._case import new_case

    print(new_case(args.tutorial, args.dest, overwrite=args.overwrite))
    return 0


def _assignments(items: list[str]) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise _UsageError(f"'{item}' is not KEY=VALUE (e.g. flow.G=\"(0 10 0 0 0 0 0 0 0)\")")
        out[key.strip()] = value
    return out


def _positive_int(text: str) -> int:
    """Return an integer of 1 or more (argparse type: a usage error otherwise)."""
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: an integer of 1 or more")
    return n


class _UsageError(Exception):
    pass


def _warn(command: str, warnings: list[str]) -> None:
    for w in warnings:
        print(f"foamfiber {command}: warning: {w}", file=sys.stderr)


def _set(args: argparse.Namespace) -> int:
    from foamfiber._case import set_parameters
    from foamfiber._validate import InvalidParameterError

    values = _assignments(args.assignments)
    try:
        _warn("set", set_parameters(args.case, values, validate=not args.no_validate))
    except InvalidParameterError as exc:
        hint = (
            "nothing changed: the edited case is refused (fix several entries in one "
            "'foamfiber set', or write with --no-validate)"
        )
        raise InvalidParameterError([*exc.problems, hint]) from None
    return 0


def _get(args: argparse.Namespace) -> int:
    import foamlib

    from foamfiber._case import get_parameter

    value = get_parameter(args.case, args.key)
    text = foamlib.FoamFile.dumps(value, ensure_header=False).decode()  # OpenFOAM's text
    if isinstance(value, bool):
        text = "true" if value else "false"
    print(f"{{ {text} }}" if isinstance(value, dict) else text)
    return 0


def _validate(args: argparse.Namespace) -> int:
    from foamfiber._validate import InvalidParameterError, check

    errors, warnings, summary = check(args.case)
    if errors:
        raise InvalidParameterError(errors)
    _warn("validate", warnings)
    print(f"{Path(args.case)}: valid" + (f": {summary}" if summary else ""))
    return 0


def _run(args: argparse.Namespace) -> int:
    from foamfiber._run import run_application, run_case

    log_to = sys.stdout if args.log else None
    if args.app is None:
        if args.args:
            raise _UsageError("--args needs --app")
        bar = not args.no_progress
        run_case(args.case, progress=bar, log_to=log_to, np=args.np, force=args.force)
    else:
        if args.force:
            raise _UsageError("--force is for a run of the case (without --app)")
        more, bar = shlex.split(args.args or ""), not args.no_progress
        run_application(args.case, args.app, args=more, progress=bar, log_to=log_to, np=args.np)
    return 0


def _info(args: argparse.Namespace) -> int:
    from foamfiber._info import case_info

    print(case_info(args.case).format())
    return 0


def _export(args: argparse.Namespace) -> int:
    from foamfiber._export import export_fibers

    print(export_fibers(args.case, out=args.out, format=args.format))
    return 0


def _plot(args: argparse.Namespace) -> int:
    from foamfiber._pictures import plot_time_series

    quantities = args.quantity or ["energy", "end_to_end", "orientation"]
    for p in plot_time_series(args.case, quantities=quantities, out_dir=args.out):
        print(p)
    return 0


def _pictures(args: argparse.Namespace) -> int:
    from foamfiber._pictures import render_flow

    kw = {"times": args.times, "field": args.field, "out_dir": args.out, "camera": args.camera}
    kw |= {"planes": args.planes, "fiber_radius": args.tube_radius, "tube_scale": args.tube_scale}
    kw |= {"fiber_field": args.fiber_field}
    for p in render_flow(args.case, window_size=tuple(args.size), **kw):
        print(p)
    return 0


def _imposed(args: argparse.Namespace) -> int:
    from foamfiber._case import parse_value
    from foamfiber._imposed import write_imposed_flow

    u0 = parse_value(args.U0) if args.U0 else None
    g = parse_value(args.G) if args.G else None
    print(write_imposed_flow(args.case, U0=u0, G=g, freeze=args.freeze))
    return 0


def _reference(args: argparse.Namespace) -> int:
    import numpy as np

    from foamfiber._pictures import plot_time_series
    from foamfiber._refcase import run_reference
    from foamfiber._results import read_results, written_times

    res = run_reference(args.case, progress=not args.no_progress)
    have = set(written_times(args.case))
    solver = read_results(args.case, times=res.time_names) if have >= set(res.time_names) else None
    for s in res:
        line = f"{s.name}: {s.n_fibers} fibres, {s.n_times} write times"
        if solver is not None and res.time_names:
            o = solver[s.name]
            same = np.array_equal(o.fiber_id, s.fiber_id) and np.array_equal(o.present, s.present)
            diff = float(np.nanmax(np.abs(o.centre - s.centre))) if same else math.nan
            line += (
                f", largest difference to the solver's centres {diff:.3g} m"
                if same
                else ", the fibres present differ from the solver's"
            )
        print(line)
    if args.plot is not None:
        for p in plot_time_series(args.case, results=res, out_dir=args.plot):
            print(p)
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="foamfiber",
        description="Flexible fibres in OpenFOAM flows: set up, run, post-process.",
        epilog="Exit codes: 0 ok, 1 failure (one-line reason on stderr), 2 usage error.",
    )
    parser.add_argument("--version", action="version", version=f"foamfiber {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    def add(name: str, func: object, help: str, description: str, *aliases: str) -> Any:
        p = sub.add_parser(name, help=help, description=description, aliases=list(aliases))
        p.set_defaults(func=func)
        if name != "new":
            p.add_argument("case", metavar="CASE", help="case folder")
        return p.add_argument

    def out(default: str) -> None:
        arg("--out", type=Path, default=None, help=f"output folder ({default})")

    arg = add(
        "new",
        _new,
        "create a case by copying a tutorial",
        "Copy a tutorial (or any case folder) to DEST without its run output, "
        "with 0 restored from 0.orig.",
    )
    arg("tutorial", metavar="TUTORIAL", help="tutorial name (imposedShear, ...) or a case folder")
    arg("dest", metavar="DEST", help="the new case folder (must not exist)")
    arg(
        "--overwrite",
        action="store_true",
        help="replace DEST if it is a case made by foamfiber new (its .foamfiber-case marker)",
    )
    arg = add(
        "set",
        _set,
        "set entries of the case dictionaries",
        "Set entries in place (comments kept); the edit is kept only if checkFiberCloud "
        "accepts the edited case, else the files are restored. Keys: flow.G, flow.U0, "
        "fiberSets.SET.KEY, fiberDefaults.KEY, timeStep.type, rhoFluid, g, "
        "wallInteraction, controlDict.KEY, transportProperties.nu, ... "
        'Values are OpenFOAM text: 2e-5, fixed, "(0 10 0 0 0 0 0 0 0)".',
    )
    arg("assignments", metavar="KEY=VALUE", nargs="+", help="entries to set")
    arg("--no-validate", action="store_true", help="write without validating")
    arg = add(
        "get", _get, "print an entry of the case dictionaries", "Print one entry (keys as 'set')."
    )
    arg("key", metavar="KEY", help="e.g. flow.G, controlDict.endTime")
    add(
        "validate",
        _validate,
        "check a case's parameters",
        "Check the case with the solver's own checker (checkFiberCloud: the cloud's "
        "constructor, with the placement when there is a mesh) and print its errors and "
        "warnings, one per line.",
    )
    arg = add(
        "run",
        _run,
        "run the case (blockMesh if needed, then the solver) or one application",
        "Without --app: validate the case, copy 0.orig to 0 if 0 is missing, run "
        "blockMesh if there is no mesh, then the controlDict application. With --app: "
        "run that OpenFOAM application only. Logs go to CASE/log.<app>; a progress bar "
        "shows simulated time against endTime.",
    )
    arg("--app", default=None, help="the application (blockMesh, postProcess, ...)")
    arg("--args", metavar="ARGS", help='arguments of --app, one string ("-func writeCellCentres")')
    arg("--no-progress", action="store_true", help="no progress bar")
    arg("--log", action="store_true", help="also print the log on stdout (no progress bar)")
    arg(
        "--np",
        type=_positive_int,
        default=1,
        metavar="N",
        help="processors: decomposePar, mpirun -np N ... -parallel, reconstructPar "
        "(with --app: that application under mpirun on the decomposed case); times "
        "left in processor* by a stopped parallel run are reconstructed first",
    )
    arg(
        "--force",
        action="store_true",
        help="with --np: remove processor* folders even when they hold times that "
        "cannot be reconstructed for N (a decomposition for another N): they are lost",
    )
    add(
        "info",
        _info,
        "summarise a case",
        "Print the fibre sets (counts, segments, shape), the flow type, the time "
        "controls and the written times of a case.",
    )
    arg = add(
        "export",
        _export,
        "write the fibres as a meshio .vtu series (the solver writes the .vtp)",
        "Write every written time as fibers_<time>.vtu (a line cell per segment, the "
        "solver's VTK array names) with fibers.pvd and fibers.vtu.series. The solver "
        "itself writes VTK/fiberCloud/*.vtp, one polyline per fibre.",
    )
    out("CASE/VTK/fibers")
    arg("--format", choices=("vtu",), default="vtu", help="file format (vtu)")
    arg = add("plot", _plot, "plot fibre quantities against time (PNG)", "One PNG per quantity.")
    quantities = "default: energy end_to_end orientation"
    arg("--quantity", action="append", choices=PLOT_QUANTITIES, help=f"repeatable ({quantities})")
    out("CASE/images")
    arg = add(
        "pictures",
        _pictures,
        "render the flow and the fibres at written times (PNG)",
        "Render |field| on slice planes with every fibre as a tube, off screen: per plane "
        "a view along its normal (axes in metres; the fibres on both sides drawn over the "
        "plane), or one 3D view (--camera 3d). The picture says how much thicker than the "
        "fibres the tubes are drawn.",
    )
    arg("--times", type=float, nargs="+", metavar="T", help="times [s] (default: all)")
    arg("--field", default="U", help="cell field to colour by (default: U)")
    arg(
        "--planes",
        nargs="+",
        default=["z"],
        metavar="PLANE",
        help="x, y, z (through the fibres' median) or AXIS=POSITION [m], e.g. z y=0.01 "
        "(default: z)",
    )
    arg("--camera", choices=CAMERAS, default="normal", help="view (default: normal)")
    arg(
        "--tube-radius",
        type=float,
        default=None,
        metavar="R",
        help="tube radius [m] (default: the fibres' d/2, at least 2 pixels, at most "
        "1/8 of their length)",
    )
    arg("--tube-scale", type=float, default=None, metavar="S", help="tube radius = S d/2 [-]")
    arg(
        "--fiber-field",
        default="setId",
        metavar="FIELD",
        help="colour the fibres by set (setId, default) or by a segment field: U, omega,"
        " Re, jointForce, contacts (written with output { fields (contacts); })",
    )
    out("CASE/images")
    size = {"type": int, "nargs": 2, "default": (1024, 1024), "metavar": ("W", "H")}
    arg("--size", **size, help="largest picture size in pixels (default: 1024 1024)")
    arg = add(
        "imposed-flow",
        _imposed,
        "write 0/U = U0 + G x from the linear flow",
        "Write the linear flow of constant/fiberCloudProperties (or --U0/--G) into 0/U "
        "at the cell and boundary face centres (postProcess -func writeCellCentres), "
        "for a frozen interpolated flow and for the pictures.",
        "imposed",
    )
    arg("--U0", default=None, help='velocity at the origin, "(ux uy uz)" [m/s]')
    arg("--G", default=None, help="velocity gradient, 9 numbers row-major [1/s]")
    freeze = "also switch the case to flow { type interpolated; frozen true; }"
    arg("--freeze", action="store_true", help=freeze)
    arg = add(
        "reference",
        _reference,
        "run the numpy reference on an imposed linear-flow case",
        "Run the numpy model of docs/model.md from the solver's initial state "
        "(checkFiberCloud -writeInitialState, blockMesh first if there is no mesh) and "
        "print, per set, the largest difference to the solver's written centres at the "
        "same times (when the case has run).",
    )
    arg("--plot", type=Path, default=None, help="also plot the reference's series here")
    arg("--no-progress", action="store_true", help="no progress bar")
    return parser


def _terminate(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def _one_line(exc: BaseException) -> str:
    msg = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
    return " ".join(str(msg).split())


def main(argv: list[str] | None = None) -> int:
    """Run the ``foamfiber`` command line.

    Parameters
    ----------
    argv
        Arguments without the program name; ``sys.argv[1:]`` when None.

    Returns
    -------
    int
        Exit code: 0 on success, 1 on failure, 2 on a usage error.

    """
    from foamfiber._run import RunFailedError
    from foamfiber._validate import InvalidParameterError

    parser = _parser()
    args = parser.parse_args(argv)
    # SIGTERM (a batch system, a CI timeout) stops a run as Ctrl-C does: the
    # solver gets SIGTERM and finishes its step and write (foamfiber._run)
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _terminate) if main_thread else None
    try:
        return int(args.func(args))
    except _UsageError as exc:
        parser.exit(2, f"foamfiber {args.command}: error: {exc}\n")
    except RunFailedError as exc:
        print(f"foamfiber {args.command}: {_one_line(exc)}", file=sys.stderr)
        print(f"--- end of {exc.log} ---", file=sys.stderr)
        print(exc.log_tail, file=sys.stderr)
        return 1
    except InvalidParameterError as exc:  # one line per problem
        for problem in exc.problems:
            print(f"foamfiber {args.command}: {' '.join(problem.split())}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"foamfiber {args.command}: interrupted", file=sys.stderr)
        return 130
    except (OSError, KeyError, ValueError, RuntimeError) as exc:
        print(f"foamfiber {args.command}: {_one_line(exc)}", file=sys.stderr)
        return 1
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous or signal.SIG_DFL)
    return 0  # pragma: no cover


if __name__ == "__main__":
    sys.exit(main())
