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
import re
import sys
from collections.abc import Sequence
from typing import NoReturn

from mpadrc.errors import InputError

__all__ = ["main", "CliError", "OneLineParser"]

# Subcommand modules, in the order ``mpadrc --help`` lists them.
COMMANDS: tuple[str, ...] = ("model", "simulate", "theorem", "bench", "report", "sweep", "tune", "export")


class CliError(InputError):
    """A user error detected by the CLI itself (exit code 2)."""


#: The most characters of an error line's message (the values it quotes are cut already, to 80 each).
MESSAGE_CHARS = 400

#: A value that starts like a negative number (``-1e-3``, ``-.5``, ``-1,2``, ``-inf``, ``-nan``): argparse's own
#: rule (``-\d+`` or ``-\d*.\d+`` only) reads ``-1e-3`` as an unknown flag ("expected one argument").
NEGATIVE_VALUE = re.compile(r"^-(\.?\d|inf|nan)", re.IGNORECASE)


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line and exit code 2, and whose flags take values that start with a
    minus sign (:data:`NEGATIVE_VALUE`: the value's own check then names what is wrong, e.g. "--Ts must be > 0")."""

    def __init__(self, *args, **kwargs) -> None:
        """An :class:`argparse.ArgumentParser` with the value rule of :data:`NEGATIVE_VALUE`.

        Parameters
        ----------
        *args, **kwargs
            Those of :class:`argparse.ArgumentParser`.
        """
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NEGATIVE_VALUE

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser(only: str | None = None) -> OneLineParser:
    """The ``mpadrc`` parser with every subcommand, or only ``only`` when it names one (its module alone is
    imported: the start-up of one command does not import the others' dependencies).

    Parameters
    ----------
    only : str, optional
        A subcommand name (from :data:`COMMANDS`); anything else registers them all.
    """
    from mpadrc import __version__

    parser = OneLineParser(
        prog="mpadrc",
        description="A workbench for MIMO ADRC of mechanical plants: Theorem 1 and the exact loop, tuning, "
        "simulation, campaigns, reports, C export.",
    )
    parser.add_argument("--version", action="version", version=f"mpadrc {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    for name in (only,) if only in COMMANDS else COMMANDS:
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
    argv = list(sys.argv[1:] if argv is None else argv)
    command = _command_of(argv)
    # While the command's modules load, SIGINT only sets a flag: a KeyboardInterrupt raised inside importlib's
    # own callbacks is printed as "Exception ignored" and lost, so the interrupt is honoured once they are loaded.
    startup: list[int] = []
    previous = _set_sigint(lambda signum, frame: startup.append(signum))
    try:  # from the first import on: Ctrl-C while the command's modules load is its one line too
        import warnings

        warnings.formatwarning = _one_line_warning
        parser = build_parser(command)
        args = parser.parse_args(argv)
        if getattr(args, "_run", None) is not None:
            _preload()
        _set_sigint(previous)
        previous = None
        if startup:
            raise KeyboardInterrupt
        command = args.command or command
        if getattr(args, "_run", None) is None:
            parser.print_help(sys.stderr)
            return 2
        return int(args._run(args) or 0)
    except BrokenPipeError:
        # the reader stopped (``mpadrc theorem ... | head``): nothing more can be written; Python would complain on
        # flushing stdout at exit, so point it at devnull (the recipe of the signal module's documentation)
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except (InputError, OSError) as exc:
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        if len(msg) > MESSAGE_CHARS:  # a message quoting a huge value stays one readable line
            msg = msg[: MESSAGE_CHARS - 3] + "..."
        print(f"mpadrc {command}: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"mpadrc{' ' + command if command else ''}: interrupted", file=sys.stderr)
        return 130
    finally:
        if previous is not None:
            _set_sigint(previous)


#: The numerical stack every command but ``--help`` imports, loaded while SIGINT only sets a flag.
PRELOAD: tuple[str, ...] = ("numpy", "scipy.linalg", "scipy.integrate", "numba", "control", "sympy", "matplotlib")


def _preload() -> None:
    """Import :data:`PRELOAD` (what the command would import lazily anyway), so that the imports a Ctrl-C can land
    in happen while it is only recorded."""
    for name in PRELOAD:
        importlib.import_module(name)


def _set_sigint(handler):
    """Install ``handler`` for SIGINT and return the previous one (None: not the main thread, nothing done)."""
    import signal
    import threading

    if handler is None or threading.current_thread() is not threading.main_thread():
        return None
    return signal.signal(signal.SIGINT, handler)


def _command_of(argv: Sequence[str]) -> str | None:
    """The subcommand ``argv`` names (its first word that is not an option), if it is one of :data:`COMMANDS`."""
    for word in argv:
        if not word.startswith("-"):
            return word if word in COMMANDS else None
    return None


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
