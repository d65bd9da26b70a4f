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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="vkc-up",
        description="Mobile-manipulation task and motion planning on the virtual kinematic chain.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    import vkc_up.commands as commands

    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"vkc_up.commands.{info.name}")
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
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
