"""The ``vkc-up`` command line.

Each sub-command lives in its own module under :mod:`vkc_up.commands` and exposes
``register(subparsers)``, which adds its parser and sets ``func`` to a callable taking the parsed
arguments and returning an exit code. Exit status 0 means done, 1 "not solved / an action failed",
2 bad input or an output that cannot be written (one line on stderr: errors derived from
:class:`vkc_up.errors.VkcError` and operating-system errors such as a full disk), 130 interrupted
(Ctrl-C), 128 + N ended by signal N (SIGTERM, SIGHUP: raised as an interruption, so the same cleanup
runs: temporary folders removed, child processes ended; see :mod:`vkc_up.termination`).
Nothing else is caught, so genuine bugs still show a traceback.

:func:`entry` is the program (the ``vkc-up`` script, ``python -m vkc_up.cli``); :func:`main` runs one
command and can be called in-process.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys
from contextlib import contextmanager, suppress

from vkc_up.errors import VkcError, brief
from vkc_up.termination import Terminated, termination_raises


class _Parser(argparse.ArgumentParser):
    """An argument parser whose error line quotes the user's arguments briefly (argparse echoes an
    invalid choice or every unrecognised argument in full); sub-command parsers share the class."""

    def error(self, message: str):
        self.print_usage(sys.stderr)
        self.exit(2, _error_line(self.prog, message) + "\n")


def command_names() -> list[str]:
    """The sub-commands: the public modules of :mod:`vkc_up.commands` (found without importing them)."""
    import vkc_up.commands as commands

    return sorted(m.name for m in pkgutil.iter_modules(commands.__path__) if not m.name.startswith("_"))


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The parser of ``vkc-up``; with ``argv``, only the sub-command it names is registered in full.

    A command's ``register`` may import what its arguments need (a default model path, the pipeline's
    option defaults, a benchmark script), which costs a fresh process more than ``vkc-up --help`` may
    take. So every other command is listed by its module's one-line ``HELP`` alone; its module is
    imported (cheap: the command modules import their dependencies inside functions) but its
    ``register`` is not called. Without ``argv`` every command is registered.
    """
    parser = _Parser(
        prog="vkc-up",
        description="Mobile-manipulation task and motion planning on the virtual kinematic chain.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    names = command_names()
    # the top-level parser has no options taking values, so the first positional word is the command
    named = None if argv is None else next((a for a in argv if not a.startswith("-")), None)
    for name in names:
        module = importlib.import_module(f"vkc_up.commands.{name}")
        if argv is None or name == named:
            module.register(sub)
        else:
            sub.add_parser(name, help=module.HELP)
    return parser


@contextmanager
def _stderr_silenced():
    """Point file descriptor 2 at /dev/null for the duration (C libraries print there directly)."""
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


@contextmanager
def stdout_kept_for_json():
    """Keep file descriptor 1 for the one JSON document of ``--json``: for the duration, descriptor 1
    points at stderr (C libraries print there directly: PyBullet's ``b3Warning`` lines), and
    ``sys.stdout`` writes to the real standard output."""
    try:
        writes_fd_1 = sys.stdout.fileno() == 1
    except (AttributeError, ValueError, OSError):  # io.UnsupportedOperation: a caller captures stdout
        writes_fd_1 = False
    if not writes_fd_1:  # C-level prints do not reach this stdout anyway
        yield
        return
    sys.stdout.flush()
    saved = os.dup(1)
    real, json_out = sys.stdout, open(saved, "w", encoding="utf-8", closefd=False)
    os.dup2(2, 1)
    sys.stdout = json_out
    try:
        yield
    finally:
        sys.stdout = real  # first: a failed flush below must not leave sys.stdout on the saved descriptor
        try:
            json_out.flush()  # ENOSPC on a full device surfaces here, as main's one-line OSError
        finally:
            with suppress(OSError):  # what a failed flush left buffered is dropped, not retried at exit
                json_out.close()
            os.dup2(saved, 1)
            os.close(saved)


def _run(args) -> int:
    if getattr(args, "json", False):
        with stdout_kept_for_json():
            return int(args.func(args) or 0)
    return int(args.func(args) or 0)


def import_physics_quietly() -> None:
    """Import PyBullet once without its "pybullet build time" banner, which it prints from C on
    stderr and which would otherwise precede a command's one-line error or its progress lines."""
    if "pybullet" in sys.modules:
        return
    try:
        with _stderr_silenced():
            import pybullet  # noqa: F401
    except OSError:  # no /dev/null or no descriptor 2: import it with its banner
        import pybullet  # noqa: F401


def _os_error_line(err: OSError) -> str:
    what = err.strerror or type(err).__name__
    where = err.filename if err.filename is not None else ""
    return f"{what}: {brief(str(where), 200)[1:-1]}" if where else what


#: the longest error line printed; messages quote user values briefly, this is the backstop.
MAX_ERROR_CHARS = 1000


def _error_line(prog: str, message: str) -> str:
    text = " ".join(message.split())
    if len(text) > MAX_ERROR_CHARS:
        text = text[: MAX_ERROR_CHARS - 3] + "..."
    return f"{prog}: error: {text}"


def main(argv: list[str] | None = None, *, at_exit: bool = False) -> int:
    """Run the command ``argv`` (default ``sys.argv[1:]``); returns the exit status (module docstring).

    ``at_exit``: the process ends when this returns (:func:`entry`): the termination signals are
    ignored from the end of the command on, so the exit cleanup runs whole (see
    :func:`vkc_up.termination.termination_raises`).
    """
    prog = "vkc-up"
    try:
        with termination_raises(at_exit=at_exit):  # first: a signal from here on runs the cleanup
            argv = sys.argv[1:] if argv is None else list(argv)
            args = build_parser(argv).parse_args(argv)
            prog = f"vkc-up {args.command}"
            if getattr(args, "uses_physics", False):
                import_physics_quietly()
            return _run(args)
    except VkcError as err:
        print(_error_line(prog, str(err)), file=sys.stderr)
        return 2
    except OSError as err:
        print(_error_line(prog, _os_error_line(err)), file=sys.stderr)
        return 2
    except Terminated as stop:
        print(f"{prog}: terminated ({stop})", file=sys.stderr)
        return 128 + stop.signal_number
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130


def _forget_unhandled_interrupt() -> None:
    """CPython notes a ``KeyboardInterrupt`` that leaves code run from a string (``exec("...")``, as
    SciPy's array-API shim runs ``from numpy import *``) as unhandled, even when a caller catches it
    later, and a ``python -m`` program then ends itself by SIGINT at exit whatever its status; running
    any string clears that note."""
    exec("pass")


def entry() -> None:
    """The ``vkc-up`` program: :func:`main` as the whole process; its status is the exit status."""
    code = main(at_exit=True)
    _forget_unhandled_interrupt()  # main handled every interruption: 130 is the status, not a SIGINT
    sys.exit(code)


if __name__ == "__main__":  # pragma: no cover
    entry()
