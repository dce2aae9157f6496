"""The ``mpadrc`` command line: thin subcommands over the library.

Every subcommand lives in its own module of this package and exposes
``add_parser(subparsers)`` and ``run(args) -> int``.  Bad input never shows a
traceback: :class:`mpadrc.errors.InputError` raised by the library at its
boundary, :class:`CliError` raised here, and file-system errors become one
line on stderr and exit code 2.  Any other exception is a bug in mpadrc and is
left to surface with its traceback (exit code 1), never disguised as bad input.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from mpadrc.errors import InputError

__all__ = ["main", "CliError", "OneLineParser"]

# Subcommand modules, in the order ``mpadrc --help`` lists them.
COMMANDS: tuple[str, ...] = ("model", "simulate", "theorem", "bench", "report", "sweep", "tune", "export")


class CliError(InputError):
    """A user error detected by the CLI itself (exit code 2)."""


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> OneLineParser:
    from mpadrc import __version__

    parser = OneLineParser(
        prog="mpadrc",
        description="MIMO Modified-Plant ADRC workbench (ornithopter wing).",
    )
    parser.add_argument("--version", action="version", version=f"mpadrc {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    for name in COMMANDS:
        module = importlib.import_module(f"mpadrc.cli.{name}")
        p = module.add_parser(sub)
        p.set_defaults(_run=module.run)
    return parser


def _one_line_warning(message, category, filename, lineno, line=None) -> str:
    """Warnings on the command line are one line each (``mpadrc: warning: ...``), without a source line."""
    return f"mpadrc: warning: {category.__name__}: {str(message).strip().splitlines()[0]}\n"


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``mpadrc`` command with the arguments ``argv`` (default ``sys.argv[1:]``); return its exit code
    (0 done, 2 bad input, 130 interrupted; a bug raises)."""
    import warnings

    warnings.formatwarning = _one_line_warning
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "_run", None) is None:
        parser.print_help(sys.stderr)
        return 2
    try:
        return int(args._run(args) or 0)
    except (InputError, OSError) as exc:
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        print(f"mpadrc {args.command}: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"mpadrc {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
