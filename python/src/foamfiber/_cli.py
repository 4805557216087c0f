"""Command line ``foamfiber``.

Subcommands
-----------
pictures
    Render the flow of a case at written times (PNG, off screen).

Exit codes: 0 on success, 1 when the command fails (a one-line reason on
stderr), 2 for a usage error.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from foamfiber import __version__

__all__ = ["main"]


def _pictures(args: argparse.Namespace) -> int:
    from foamfiber._pictures import render_flow

    paths = render_flow(Path(args.case), times=args.times, field=args.field, out_dir=args.out)
    for p in paths:
        print(p)
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="foamfiber", description="Flexible fibres in OpenFOAM flows."
    )
    parser.add_argument("--version", action="version", version=f"foamfiber {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = sub.add_parser("pictures", help="render the flow of a case at written times (PNG)")
    p.add_argument("case", help="case folder")
    p.add_argument("--times", type=float, nargs="+", metavar="T", help="times [s] (default: all)")
    p.add_argument("--field", default="U", help="cell field to colour by (default: U)")
    p.add_argument("--out", type=Path, default=None, help="output folder (default: CASE/images)")
    p.set_defaults(func=_pictures)
    return parser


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
    args = _parser().parse_args(argv)
    try:
        return int(args.func(args))
    except (FileNotFoundError, KeyError, ValueError) as exc:
        msg = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        print(f"foamfiber {args.command}: {msg}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
