"""A run's outputs as one unit: staged in a private folder, moved into the output folder when complete.

A run writes every file (plan, trajectories, animation, any file added later) into its own hidden
staging folder inside the output folder (``.vkc-run-<run id>``: the same file system, so moving is a
rename). Only a run that completed moves them into place (:meth:`RunFolder.commit`), and then

- under an exclusive lock on the output folder (``flock`` on the folder itself: no lock file), so two
  runs into one folder commit one after the other, never interleaved;
- with the termination signals deferred (a SIGINT, SIGTERM or SIGHUP arriving during the commit is
  acted on right after it: :func:`vkc_up.termination.signals_deferred`), so an interruption never
  stops a commit half-way;
- the previous run's ``summary.json`` removed first, then its other files that this run does not
  replace (those its summary lists), then this run's files moved in, ``summary.json`` last: a folder
  holds one run's outputs, and a ``summary.json`` (which names the run: task, seed, run id) means
  that run completed.

An interrupted or failed run removes its staging folder and nothing else (:meth:`RunFolder.discard`):
what other runs wrote into the output folder stays.
"""

from __future__ import annotations

import fcntl
import json
import os
import secrets
import shutil
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from vkc_up.termination import signals_deferred

#: the file whose presence means a run completed; written last
SUMMARY = "summary.json"
#: the prefix of the staging folders (hidden)
STAGE_PREFIX = ".vkc-run-"


def new_run_id() -> str:
    """A run id, unique across concurrent runs: UTC time, process id and a random tag."""
    return f"{time.strftime('%Y%m%dT%H%M%SZ', time.gmtime())}-{os.getpid()}-{secrets.token_hex(3)}"


class RunFolder:
    """The staging folder of one run into the output folder ``out`` (which must exist).

    Attributes:
        out: the output folder.
        run_id: this run's id (see :func:`new_run_id`).
        stage: the staging folder, where the run writes its files.
    """

    def __init__(self, out: str | os.PathLike) -> None:
        self.out = Path(out)
        self.run_id = new_run_id()
        self.stage = self.out / f"{STAGE_PREFIX}{self.run_id}"

    def open(self) -> Path:
        """Create the staging folder; returns it."""
        self.stage.mkdir(mode=0o777)
        return self.stage

    def final(self, path: str | os.PathLike) -> Path:
        """Where the staged file ``path`` will be once committed."""
        return self.out / Path(path).name

    def commit(self) -> list[Path]:
        """Move the staged files into the output folder (see the module docstring); returns their paths."""
        names = sorted(os.listdir(self.stage))
        with signals_deferred(), _locked(self.out):
            for name in _previous_outputs(self.out, keep=set(names)):
                (self.out / name).unlink(missing_ok=True)
            for name in names:
                if name != SUMMARY:
                    os.replace(self.stage / name, self.out / name)
            if SUMMARY in names:
                os.replace(self.stage / SUMMARY, self.out / SUMMARY)
            os.rmdir(self.stage)
        return [self.out / name for name in names]

    def discard(self) -> None:
        """Remove the staging folder and what is in it (nothing else)."""
        shutil.rmtree(self.stage, ignore_errors=True)


def _previous_outputs(out: Path, keep: set[str]) -> list[str]:
    """The files of the run now in ``out`` to remove before another run's are moved in: its
    ``summary.json`` first, then the files it lists that are not in ``keep`` (names only: a summary
    naming a path elsewhere removes nothing there)."""
    summary = out / SUMMARY
    if not summary.is_file():
        return []
    try:
        listed = json.loads(summary.read_text(encoding="utf-8")).get("outputs", {})
    except (OSError, ValueError, AttributeError):
        listed = {}
    names = {Path(str(p)).name for p in listed.values()} if isinstance(listed, dict) else set()
    stale = [n for n in sorted(names - keep - {SUMMARY}) if (out / n).is_file() and not (out / n).is_symlink()]
    return [SUMMARY, *stale]


@contextmanager
def _locked(folder: Path) -> Iterator[None]:
    fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # releases the lock


@contextmanager
def staged_run(out: str | os.PathLike) -> Iterator[RunFolder]:
    """A :class:`RunFolder` for the block: committed when the block ends, discarded if it raises."""
    folder = RunFolder(out)
    try:  # created inside: a signal just after the folder is made still removes it
        folder.open()
        yield folder
    except BaseException:
        folder.discard()
        raise
    try:
        folder.commit()
    except BaseException:
        folder.discard()
        raise
