"""Argument helpers shared by the sub-commands."""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator


def _whole_number(text: str, minimum: int, rule: str) -> int:
    """``text`` as an integer >= ``minimum``; argparse's error says ``rule`` otherwise."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text[:40]!r}") from None
    if value < minimum:
        raise argparse.ArgumentTypeError(f"{rule}, got {text[:40]}")
    return value


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    return _whole_number(text, 1, "must be at least 1")


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text[:40]!r}") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text[:40]}")
    return value


def emit_json(obj: Any) -> None:
    """Print one JSON document on stdout."""
    json.dump(obj, sys.stdout, indent=2, sort_keys=False)
    sys.stdout.write("\n")


def seed_int(text: str) -> int:
    """argparse type: a random seed, a whole number >= 0 (what ``numpy.random.default_rng`` takes)."""
    return _whole_number(text, 0, "must be a whole number >= 0")


@contextmanager
def outputs_removed_on_error(out: str | os.PathLike) -> Iterator[None]:
    """On any exception, remove what the block added to the folder ``out``: the entries that were not
    there before, and ``out`` itself if the block created it. Files that existed before are kept, so a
    failed run into a folder of earlier results leaves those results (a full disk, an interruption or
    a bad input then never leaves a half set of outputs)."""
    folder = Path(out)
    existed = folder.is_dir()
    before = set(os.listdir(folder)) if existed else set()
    try:
        yield
    except BaseException:
        if not existed:
            shutil.rmtree(folder, ignore_errors=True)
        elif folder.is_dir():
            for name in set(os.listdir(folder)) - before:
                path = folder / name
                if path.is_dir() and not path.is_symlink():
                    shutil.rmtree(path, ignore_errors=True)
                else:
                    path.unlink(missing_ok=True)
        raise
