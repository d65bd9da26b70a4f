"""Argument helpers shared by the sub-commands."""

from __future__ import annotations

import argparse
import json
import os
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


def timeout_seconds(text: str) -> float:
    """argparse type: a time budget, a finite number > 0 of seconds, at most
    :data:`vkc_up.deadline.MAX_BUDGET_S` (a budget the clocks cannot arm is refused, not cut)."""
    from vkc_up.deadline import MAX_BUDGET_S

    value = positive_float(text)
    if value > MAX_BUDGET_S:
        raise argparse.ArgumentTypeError(f"must be at most {MAX_BUDGET_S:.0f} s, got {text[:40]}")
    return value


def emit_json(obj: Any) -> None:
    """Print one JSON document on stdout."""
    json.dump(obj, sys.stdout, indent=2, sort_keys=False)
    sys.stdout.write("\n")


def seed_int(text: str) -> int:
    """argparse type: a random seed, a whole number >= 0 (what ``numpy.random.default_rng`` takes)."""
    return _whole_number(text, 0, "must be a whole number >= 0")


@contextmanager
def created_folder_removed_on_error(out: str | os.PathLike) -> Iterator[None]:
    """On any exception, remove the folder ``out`` if the block created it and it is empty.

    A run's own files live in its staging folder until it completes
    (:class:`~vkc_up.pipeline.run_folder.RunFolder`), and a failed run removes that itself; so nothing
    else is removed here: what another run wrote into ``out`` meanwhile (``out`` is then not empty)
    stays, and files there from before stay."""
    folder = Path(out)
    existed = folder.is_dir()
    try:
        yield
    except BaseException:
        if not existed:
            try:
                folder.rmdir()
            except OSError:  # not empty (another run's files), or gone
                pass
        raise
