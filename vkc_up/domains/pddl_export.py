"""PDDL export through unified-planning's ``PDDLWriter``, written atomically.

Nothing is half-written: the PDDL text is produced in memory first, written into a temporary folder
next to the destination, and only then moved into place, so a failure leaves the destination as it was.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

from vkc_up.errors import PlanningError

DOMAIN_FILE = "domain.pddl"
PROBLEM_FILE = "problem.pddl"


def pddl_texts(problem) -> tuple[str, str]:
    """``(domain, problem)`` PDDL text of a UP problem, from UP's ``PDDLWriter``."""
    from unified_planning.io import PDDLWriter

    writer = PDDLWriter(problem)
    return writer.get_domain(), writer.get_problem()


def write_files_atomically(out_dir: str | os.PathLike, files: dict[str, str]) -> dict[str, Path]:
    """Write ``{file name: text}`` into ``out_dir`` all or nothing.

    The files are first written into a hidden temporary folder: inside ``out_dir`` if it exists (then
    each file is moved into place), else next to it (then the folder is renamed to ``out_dir``).

    Raises:
        PlanningError: ``out_dir`` is a file, or cannot be created or written.
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise PlanningError(f"--out {out}: exists and is not a directory")
    tmp = None
    try:
        if out.is_dir():
            tmp = Path(tempfile.mkdtemp(prefix=".vkc-up-export-", dir=out))
        else:
            out.resolve().parent.mkdir(parents=True, exist_ok=True)
            tmp = Path(tempfile.mkdtemp(prefix=".vkc-up-export-", dir=out.resolve().parent))
        for name, text in files.items():
            (tmp / name).write_text(text, encoding="utf-8")
        if out.is_dir():
            for name in files:
                os.replace(tmp / name, out / name)
        else:
            os.rename(tmp, out)
            tmp = None
        return {name: out / name for name in files}
    except OSError as err:
        raise PlanningError(f"cannot write to {out}: {err.strerror or err}") from None
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)


def export_pddl(problem, out_dir: str | os.PathLike) -> tuple[Path, Path]:
    """Write ``domain.pddl`` and ``problem.pddl`` of a UP problem into ``out_dir``.

    Returns:
        The two paths.
    """
    domain, prob = pddl_texts(problem)
    written = write_files_atomically(out_dir, {DOMAIN_FILE: domain, PROBLEM_FILE: prob})
    return written[DOMAIN_FILE], written[PROBLEM_FILE]
