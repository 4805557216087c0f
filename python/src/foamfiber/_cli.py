"""Command line ``foamfiber``.

Subcommands
-----------
new
    Create a case by copying a tutorial.
set, get
    Set / print entries of the case dictionaries (``flow.G=...``).
validate
    Check a case with the solver's checker (``checkFiberCloud``).
run
    Run blockMesh (if there is no mesh) and the solver, or one application.
info
    Summarise a case: fibre sets, counts, flow, written times.
export
    Write the fibres as a meshio ``.vtu`` series with ``.pvd`` (the solver
    writes its own ``.vtp``).
plot
    Plot fibre quantities against time (PNG).
pictures
    Render the flow and the fibres at written times (PNG, off screen).
imposed-flow, imposed
    Write ``0/U = U0 + G x`` from the case's linear flow.
reference
    Run the numpy reference on an imposed linear-flow case from the solver's
    initial state.

Exit codes: 0 on success; 1 when the command fails, with a one-line reason
on stderr (``foamfiber <command>: <reason>``; one such line per problem of an
invalid case; a failed run adds the end of its log below that line); 2 for a
usage error (argparse); 130 when interrupted (SIGINT or SIGTERM: a running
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

from foamfiber import __version__
from foamfiber._pictures import PLOT_QUANTITIES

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
        run_case(args.case, progress=not args.no_progress, log_to=log_to)
    else:
        run_application(
            args.case,
            args.app,
            args=shlex.split(args.args or ""),
            progress=not args.no_progress,
            log_to=log_to,
        )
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

    paths = render_flow(
        Path(args.case),
        times=args.times,
        field=args.field,
        out_dir=args.out,
        window_size=tuple(args.size),
    )
    for p in paths:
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

    def add(name: str, help: str, description: str, *aliases: str) -> argparse.ArgumentParser:
        return sub.add_parser(name, help=help, description=description, aliases=list(aliases))

    p = add(
        "new",
        "create a case by copying a tutorial",
        "Copy a tutorial (or any case folder) to DEST without its run output, "
        "with 0 restored from 0.orig.",
    )
    p.add_argument(
        "tutorial", metavar="TUTORIAL", help="tutorial name (cavity, imposedShear) or a case folder"
    )
    p.add_argument("dest", metavar="DEST", help="the new case folder (must not exist)")
    p.add_argument("--overwrite", action="store_true", help="replace DEST if it exists")
    p.set_defaults(func=_new)

    p = add(
        "set",
        "set entries of the case dictionaries",
        "Set entries in place (comments kept); the edit is kept only if checkFiberCloud "
        "accepts the edited case, else the files are restored. Keys: flow.G, flow.U0, "
        "fiberSets.SET.KEY, fiberDefaults.KEY, timeStep.type, rhoFluid, g, "
        "wallInteraction, controlDict.KEY, transportProperties.nu, ... "
        'Values are OpenFOAM text: 2e-5, fixed, "(0 10 0 0 0 0 0 0 0)".',
    )
    p.add_argument("case", metavar="CASE", help="case folder")
    p.add_argument("assignments", metavar="KEY=VALUE", nargs="+", help="entries to set")
    p.add_argument("--no-validate", action="store_true", help="write without validating")
    p.set_defaults(func=_set)

    p = add(
        "get",
        "print an entry of the case dictionaries",
        "Print the value of one entry (keys as for 'set').",
    )
    p.add_argument("case", metavar="CASE", help="case folder")
    p.add_argument("key", metavar="KEY", help="e.g. flow.G, controlDict.endTime")
    p.set_defaults(func=_get)

    p = add(
        "validate",
        "check a case's parameters",
        "Check the case with the solver's own checker (checkFiberCloud: the cloud's "
        "constructor, with the placement when there is a mesh) and print its errors and "
        "warnings, one per line.",
    )
    p.add_argument("case", metavar="CASE", help="case folder")
    p.set_defaults(func=_validate)

    p = add(
        "run",
        "run the case (blockMesh if needed, then the solver) or one application",
        "Without --app: validate the case, copy 0.orig to 0 if 0 is missing, run "
        "blockMesh if there is no mesh, then the controlDict application. With --app: "
        "run that OpenFOAM application only. Logs go to CASE/log.<app>; a progress bar "
        "shows simulated time against endTime.",
    )
    p.add_argument("case", metavar="CASE", help="case folder")
    p.add_argument("--app", default=None, help="the application (blockMesh, postProcess, ...)")
    p.add_argument(
        "--args",
        default=None,
        metavar="ARGS",
        help='arguments of --app, one string (e.g. "-func writeCellCentres")',
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--log", action="store_true", help="also print the log on stdout (no progress bar)"
    )
    p.set_defaults(func=_run)

    p = add(
        "info",
        "summarise a case",
        "Print the fibre sets (counts, segments, shape), the flow type, the time "
        "controls and the written times of a case.",
    )
    p.add_argument("case", metavar="CASE", help="case folder")
    p.set_defaults(func=_info)

    p = add(
        "export",
        "write the fibres as a meshio .vtu series (the solver writes the .vtp)",
        "Write every written time as fibers_<time>.vtu (meshio: a line cell per "
        "segment, the solver's VTK array names: point data U, omega, axis, centre, "
        "d, l, Re, jointForce, segmentId, ...; cell data fiberId, setId, status), with "
        "fibers.pvd and fibers.vtu.series. The solver itself writes "
        "VTK/fiberCloud/*.vtp, one polyline per fibre.",
    )
    p.add_argument("case", metavar="CASE", help="case folder")
    p.add_argument("--out", type=Path, default=None, help="output folder (CASE/VTK/fibers)")
    p.add_argument("--format", choices=("vtu",), default="vtu", help="file format (vtu)")
    p.set_defaults(func=_export)

    p = add(
        "plot",
        "plot fibre quantities against time (PNG)",
        "One PNG per quantity in CASE/images (or --out).",
    )
    p.add_argument("case", metavar="CASE", help="case folder")
    p.add_argument(
        "--quantity",
        action="append",
        choices=PLOT_QUANTITIES,
        help="quantity to plot, repeatable (default: energy end_to_end orientation)",
    )
    p.add_argument("--out", type=Path, default=None, help="output folder (CASE/images)")
    p.set_defaults(func=_plot)

    p = add(
        "pictures",
        "render the flow and the fibres at written times (PNG)",
        "Render |field| on the plane of the fibres with the fibres as tubes, off screen.",
    )
    p.add_argument("case", help="case folder")
    p.add_argument("--times", type=float, nargs="+", metavar="T", help="times [s] (default: all)")
    p.add_argument("--field", default="U", help="cell field to colour by (default: U)")
    p.add_argument("--out", type=Path, default=None, help="output folder (default: CASE/images)")
    p.add_argument(
        "--size",
        type=int,
        nargs=2,
        default=(1024, 1024),
        metavar=("W", "H"),
        help="picture size in pixels (default: 1024 1024)",
    )
    p.set_defaults(func=_pictures)

    p = add(
        "imposed-flow",
        "write 0/U = U0 + G x from the linear flow",
        "Write the linear flow of constant/fiberCloudProperties (or --U0/--G) into 0/U "
        "at the cell and boundary face centres (postProcess -func writeCellCentres), "
        "for a frozen interpolated flow and for the pictures.",
        "imposed",
    )
    p.add_argument("case", metavar="CASE", help="case folder")
    p.add_argument("--U0", default=None, help='velocity at the origin, "(ux uy uz)" [m/s]')
    p.add_argument("--G", default=None, help="velocity gradient, 9 numbers row-major [1/s]")
    p.add_argument(
        "--freeze",
        action="store_true",
        help="also switch the case to flow { type interpolated; frozen true; }",
    )
    p.set_defaults(func=_imposed)

    p = add(
        "reference",
        "run the numpy reference on an imposed linear-flow case",
        "Run the numpy model of docs/model.md from the solver's initial state "
        "(checkFiberCloud -writeInitialState, blockMesh first if there is no mesh) and "
        "print, per set, the largest difference to the solver's written centres at the "
        "same times (when the case has run).",
    )
    p.add_argument("case", metavar="CASE", help="case folder with flow { type linear; }")
    p.add_argument("--plot", type=Path, default=None, help="also plot the reference's series here")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_reference)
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
