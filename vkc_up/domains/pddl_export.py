"""PDDL export through unified-planning's ``PDDLWriter``, written atomically.

Nothing is half-written: the PDDL text is produced in memory first, written into a temporary folder
next to the destination, and only then moved into place, so a failure leaves the destination as it was.
"""

from __future__ import annotations

import os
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
    """Write ``{file name: text}`` into ``out_dir`` all or nothing
    (:func:`vkc_up.atomic_io.write_folder_atomic`, with its umask modes).

    Raises:
        PlanningError: ``out_dir`` is a file, or cannot be created or written.
    """
    from vkc_up.atomic_io import write_folder_atomic

    out = Path(out_dir)
    try:
        return write_folder_atomic(out, files)
    except NotADirectoryError:
        raise PlanningError(f"--out {out}: exists and is not a directory") from None
    except OSError as err:
        raise PlanningError(f"cannot write to {out}: {err.strerror or err}") from None


def export_pddl(problem, out_dir: str | os.PathLike) -> tuple[Path, Path]:
    """Write ``domain.pddl`` and ``problem.pddl`` of a UP problem into ``out_dir``.

    Returns:
        The two paths.
    """
    domain, prob = pddl_texts(problem)
    written = write_files_atomically(out_dir, {DOMAIN_FILE: domain, PROBLEM_FILE: prob})
    return written[DOMAIN_FILE], written[PROBLEM_FILE]
