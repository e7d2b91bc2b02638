"""Entry point of the ``railss`` command line.

Every input error (a bad option value, a bad ``--set``, a malformed parameter
file) and every usage error (an unknown option, a missing argument) prints one
line on stderr, nothing on stdout, and exits with status 2.  An unknown option
is reported before the arguments it leaves missing.  ``railss --version``
prints the version.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import os
import re
import sys
import warnings

from .. import __version__
from ..errors import RailssError
from . import signals
from .common import POINT_OPTIONS, option_names
from .provenance import release_notes

__all__ = ["COMMANDS", "build_parser", "main"]

COMMANDS = (
    "comfort",
    "modes",
    "params",
    "sweep",
    "figures",
    "bode",
    "report",
    "simulate",
    "track",
    "optimize",
    "design",
    "matrices",
)
"""Command modules in :mod:`railss.cli`; each has ``HELP``, ``add_arguments`` and ``run``."""

_REQUIRED = "the following arguments are required"
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.I)


class _UsageError(Exception):
    """A command line argparse rejects; the message is the whole stderr line."""


class _MissingArguments(_UsageError):
    pass


class _StoreOnce(argparse._StoreAction):
    """A single-valued option: given twice on one command line, it is refused.

    argparse would keep the later value silently (``--track poor --track good``
    runs on the good track); options meant to repeat say so (``action="append"``).
    """

    def __call__(self, parser, namespace, values, option_string=None):
        given = namespace.__dict__.setdefault("_given_once", {})
        if option_string is not None and self.dest in given:
            earlier, option = given[self.dest]
            parser.error(
                f"{option_string} given twice ({option} {earlier!s}, then {option_string} "
                f"{values!s}): it takes one value; give it once"
            )
        given[self.dest] = (values, option_string)
        setattr(namespace, self.dest, values)


class _Parser(argparse.ArgumentParser):
    """An argument parser that raises instead of printing usage and exiting.

    A negative number in any spelling (``-1e308``, ``-.5``, ``-inf``) is a
    value, not an option: argparse's own test knows only ``-1`` and ``-1.5``.
    Every single-valued option of every command is :class:`_StoreOnce`.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER
        self.register("action", None, _StoreOnce)
        self.register("action", "store", _StoreOnce)

    def error(self, message: str):
        kind = _MissingArguments if message.startswith(_REQUIRED) else _UsageError
        raise kind(_usage_message(self.prog, message))

    def parse_args(self, args=None, namespace=None):
        namespace, extras = self.parse_known_args(args, namespace)
        if extras:  # named after the command they were given to
            prog = getattr(namespace, "_prog", self.prog)
            raise _UsageError(_usage_message(prog, f"unrecognized arguments: {' '.join(extras)}"))
        return namespace

    def parse_known_args(self, args=None, namespace=None):
        try:
            return super().parse_known_args(args, namespace)
        except _MissingArguments:
            # an unknown option is usually the cause of the missing one (a
            # misspelt --sped): report it first, as the more useful message
            extras = self._extras_without_required(args)
            if extras:
                self.error(f"unrecognized arguments: {' '.join(extras)}")
            raise

    def _extras_without_required(self, args) -> list[str]:
        required = [a for a in self._actions if a.required]
        for action in required:
            action.required = False
        try:
            _, extras = super().parse_known_args(args, None)
        except _UsageError:
            return []
        finally:
            for action in required:
                action.required = True
        return [e for e in extras if e.startswith("-")]


def _usage_message(prog: str, message: str) -> str:
    """``railss: error: comfort: MESSAGE``: the prefix once, then the command."""
    command = prog.partition(" ")[2]
    return f"railss: error: {command}: {message}" if command else f"railss: error: {message}"


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every command registered.

    Returns
    -------
    argparse.ArgumentParser
        The ``railss`` parser; its :meth:`~argparse.ArgumentParser.error`
        raises instead of exiting, so that :func:`main` prints one line.
    """
    parser = _Parser(
        prog="railss",
        description="Vertical vibration of railway vehicles and passenger comfort (N_MV).",
    )
    parser.add_argument("--version", action="version", version=f"railss {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMANDS:
        if importlib.util.find_spec(f"{__package__}.{name}") is None:
            continue
        module = importlib.import_module(f".{name}", __package__)
        cmd = sub.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(cmd)
        cmd.set_defaults(_run=module.run, _prog=cmd.prog)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after ``railss``; ``sys.argv[1:]`` by default.

    Returns
    -------
    int
        The exit status: 0 on success, 2 for any input or usage error (one
        line on stderr, nothing on stdout), 130 after Ctrl-C, 143 after SIGTERM, 129
        after SIGHUP, 1 for an internal error.
    """
    if argv is None:  # the process is the command: SIGTERM and SIGHUP clean up as Ctrl-C does
        signals.install()
    try:
        return _run(argv)
    except KeyboardInterrupt as exc:  # landed after the command ended, before settle()
        return _interrupted(exc)
    finally:
        if argv is None:  # the status is final: a signal during shutdown changes nothing
            signals.settle()


def _interrupted(exc: KeyboardInterrupt) -> int:
    # the run ends here; an object a library was building when the signal came (the
    # pyparsing grammar of matplotlib's mathtext) warns when it is collected at shutdown
    warnings.simplefilter("ignore")
    print(f"railss: {str(exc) or 'interrupted'}", file=sys.stderr)
    return signals.exit_status(exc)


def _run(argv: list[str] | None) -> int:
    """Parse and run one command; every failure becomes its exit status."""
    succeeded = False
    try:
        args = build_parser().parse_args(argv)
        with option_names(POINT_OPTIONS):  # the points every command takes
            status = int(args._run(args) or 0)
        succeeded = status not in (1, 2)  # 0, or 3: a sweep with failed cases, written
        return status
    except _UsageError as exc:
        print(_one_line(str(exc)), file=sys.stderr)
        return 2
    except RailssError as exc:
        print(_one_line(f"railss: error: {exc}"), file=sys.stderr)
        return 2
    except BrokenPipeError:
        # the reader went away (e.g. `| head`): stop quietly, as other tools do
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except OSError as exc:  # an output that cannot be written: the user's input
        if (interruption := signals.raised()) is not None:  # a write the signal broke off
            return _interrupted(interruption)
        print(_one_line(f"railss: error: {exc}"), file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        return _interrupted(exc)
    except Exception as exc:
        if (interruption := signals.raised()) is not None:  # an extension changed its type
            return _interrupted(interruption)
        if os.environ.get("RAILSS_DEBUG"):
            raise
        print(_one_line(f"railss: internal error: {type(exc).__name__}: {exc}"), file=sys.stderr)
        return 1
    finally:
        release_notes(succeeded)  # the vehicle notes; a refused command has its one line only


def _one_line(message: str) -> str:
    return " ".join(message.split())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
