"""The ``vkc-up`` command line.

Each sub-command lives in its own module under :mod:`vkc_up.commands` and exposes
``register(subparsers)``, which adds its parser and sets ``func`` to a callable taking the parsed
arguments and returning an exit code. Errors derived from :class:`vkc_up.errors.VkcError` are printed
as one line on stderr with exit code 2; nothing else is caught, so genuine bugs still show a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

from vkc_up.errors import VkcError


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
    parser = argparse.ArgumentParser(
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


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except VkcError as err:
        print(f"vkc-up {args.command}: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"vkc-up {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
