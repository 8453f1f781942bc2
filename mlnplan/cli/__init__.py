"""The `mlnplan` command line.

Each group of sub-commands lives in its own module here and exposes ``register(subparsers)``,
which adds its sub-commands with ``set_defaults(run=function)``. ``main`` turns every
:class:`~mlnplan.errors.MLNError` into a message on stderr and exit status 2, with no traceback,
and an interrupt (Ctrl-C, SIGINT) at any point of a run, start-up and imports included, into the
one line ``mlnplan COMMAND: interrupted`` and exit status 130 (what a shell reports for SIGINT).
A sub-command that reads files takes ``--max-input-bytes N`` (:func:`mlnplan.cli.options.add_input_limit`),
applied here around the command.
"""

from __future__ import annotations

import os
import sys

import _signal  # built in: nothing to load, so the start-up handler below is in place at once


def _interrupted_while_starting(signum, frame):  # pragma: no cover - runs in a subprocess
    # nothing is open or written yet: say so in one line and stop, without a traceback
    os.write(2, b"mlnplan: interrupted\n")
    os._exit(130)


def _started_as_command() -> bool:
    """True when this process is the ``mlnplan`` command (the installed script or
    ``python -m mlnplan``), not a program that imports the CLI."""
    first = sys.argv[0] if sys.argv else ""
    name = os.path.basename(first)
    return name in ("mlnplan", "mlnplan.exe") or (
        name == "__main__.py" and os.path.basename(os.path.dirname(first)) in ("mlnplan", "cli"))


if _started_as_command():
    # From here until main() takes over, Ctrl-C ends the start-up (the imports of the CLI)
    # with one line; main() then turns it back into KeyboardInterrupt, so that files being
    # written are cleaned up, and reports it itself. (An interrupt in the first milliseconds,
    # while Python itself starts, before this module runs, is Python's own.)
    try:
        _signal.signal(_signal.SIGINT, _interrupted_while_starting)
    except ValueError:  # pragma: no cover - not the main thread
        pass

import signal  # noqa: E402 - after the handler, on purpose (it imports enum, functools, ...)

from mlnplan.errors import MLNError  # noqa: E402 - after the handler, on purpose

# Sub-command modules; each imports its heavy dependencies (nltk, matplotlib...) only when
# its command runs, so `mlnplan --help` stays fast.
_GROUPS = ("engine", "learn", "language", "commands", "plans", "repl")


def build_parser(command: str | None = None):
    """The ``argparse`` parser of every sub-command; with ``command``, only of the group that
    lists it in its ``VERBS`` (when one does), so a quick verb does not pay for the others'
    imports."""
    import argparse
    import importlib

    parser = argparse.ArgumentParser(
        prog="mlnplan",
        description="Markov logic networks for grounding natural language in robot tasks.",
    )
    from mlnplan import __version__

    parser.add_argument("--version", action="version", version=f"mlnplan {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    modules = [importlib.import_module(f"mlnplan.cli.{group}") for group in _GROUPS]
    own = [m for m in modules if command is not None and command in getattr(m, "VERBS", ())]
    for module in own or modules:
        module.register(sub)
    return parser


def _parse(parser, argv):
    """``parser.parse_args(argv)``, except that arguments nobody takes are reported by the
    sub-command's own parser (its usage line, not the top level's) with the options they may be
    a misspelling of: ``mlnplan query: error: unrecognized arguments: --query (did you mean
    --queries?)``."""
    args, extras = parser.parse_known_args(argv)
    if not extras:
        return args
    sub = _subparser(parser, args)
    hints = []
    import difflib

    options = [o for a in sub._actions for o in a.option_strings if o.startswith("--")]
    for word in extras:
        if word.startswith("--"):
            close = difflib.get_close_matches(word.split("=", 1)[0], options, n=2, cutoff=0.6)
            if close:
                hints.append(f"{word.split('=', 1)[0]}: did you mean {' or '.join(close)}?")
    sub.error(f"unrecognized arguments: {' '.join(extras)}" + (f" ({'; '.join(hints)})" if hints else ""))


def _subparser(parser, args):
    """The innermost sub-command parser ``args`` went through (``mlnplan eval commands``: the
    ``commands`` target's)."""
    import argparse

    while True:
        actions = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        if not actions:
            return parser
        chosen = getattr(args, actions[0].dest, None)
        if chosen is None or chosen not in actions[0].choices:
            return parser
        parser = actions[0].choices[chosen]


_SIGINT_SEEN = False


def _raise_interrupt(signum, frame):
    """SIGINT during a run: KeyboardInterrupt, as Python's own handler, and remembered, for
    a library that turns it into another error (numpy's import: an ImportError whose cause
    is lost in its C extension)."""
    global _SIGINT_SEEN
    _SIGINT_SEEN = True
    raise KeyboardInterrupt


def _interrupt_behind(exc: BaseException) -> bool:
    """Whether a KeyboardInterrupt is among the causes or contexts of ``exc``."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


def main(argv=None) -> int:
    status = _main(argv)
    if _started_as_command():
        # The run is over and its output written: an interrupt from now on (while Python
        # exits) has nothing left to cancel, and would otherwise end the process by the
        # signal itself (status -2, no message) instead of with the status just computed.
        try:
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        except ValueError:  # pragma: no cover - not the main thread
            pass
    return status


def _main(argv=None) -> int:
    command = None
    try:
        signal.signal(signal.SIGINT, _raise_interrupt)
    except ValueError:  # pragma: no cover - main() called outside the main thread
        pass
    try:
        words = sys.argv[1:] if argv is None else list(argv)
        parser = build_parser(next((w for w in words if not w.startswith("-")), None))
        args = _parse(parser, argv)
        command = args.command
        if not getattr(args, "run", None):
            parser.print_help(sys.stderr)
            return 2
        from mlnplan.fileio import input_limit_override

        with input_limit_override(getattr(args, "max_input_bytes", None)):
            status = args.run(args)
        sys.stdout.flush()  # inside the try: a closed pipe shows up here at the latest
    except KeyboardInterrupt:
        # anywhere: building the parser (imports), reading, grounding, inference, writing
        print(f"mlnplan{' ' + command if command else ''}: interrupted", file=sys.stderr)
        return 130
    except ImportError as exc:
        # Ctrl-C inside a library's import can surface as that library's ImportError (numpy
        # turns a KeyboardInterrupt in its C extension's import into one)
        if not (_SIGINT_SEEN or _interrupt_behind(exc)):
            raise
        print(f"mlnplan{' ' + command if command else ''}: interrupted", file=sys.stderr)
        return 130
    except MLNError as exc:
        print(f"mlnplan {command}: error: {exc}", file=sys.stderr)
        return 2
    except FileNotFoundError as exc:
        print(f"mlnplan {command}: error: {exc.filename or exc}: no such file", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # The reader went away (`mlnplan senses milk | head`): stop quietly, and keep Python
        # from complaining again when it flushes stdout at exit.
        try:
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except (OSError, ValueError, AttributeError):
            pass
        return 141  # what a shell reports for a writer ended by SIGPIPE
    return int(status or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
