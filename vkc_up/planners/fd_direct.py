"""Fast Downward on PDDL text without its driver: the translator in this process, the search binary after it.

Fast Downward's driver (``fast-downward.py``) is a Python process that starts a second Python process for
the translator, which imports the translator's modules again and writes ``output.sas``, before the
search binary runs. Here the translator (the same ``fast_downward.translate`` package the driver runs,
shipped by up-fast-downward) runs in the caller's process, and its SAS task goes straight to the
``downward`` binary's standard input: two interpreter start-ups fewer, and no translator imports paid
twice. The search binary gets the arguments the driver would give it: a driver alias is expanded with
the driver's own alias table, a search string is passed as ``--search``, and the plan goes to
``--internal-plan-file``.
"""

from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
from pathlib import Path

from vkc_up import child_processes
from vkc_up.errors import PlanningError


def translate(domain_lines, problem_lines) -> str:
    """The SAS task Fast Downward's translator makes of the PDDL texts, as the text ``output.sas`` holds.

    Args:
        domain_lines / problem_lines: the PDDL texts as iterables of lines.

    Raises:
        fast_downward.translate.pddl_parser.ParseError (or SystemExit from the translator's own input
        checks); callers name the file.
    """
    from fast_downward.translate.main import pddl_to_sas

    from vkc_up.planners.fd_route import fd_translator

    def to_sas_text(task) -> str:
        out = io.StringIO()
        pddl_to_sas(task).output(out)
        return out.getvalue()

    return fd_translator(domain_lines, problem_lines, to_sas_text)[1]


def _downward_dir() -> Path:
    import importlib.util

    # found, not imported: the package's __init__ imports unified-planning's engines (seconds)
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise PlanningError("Fast Downward is not installed (the up-fast-downward package is missing)")
    return Path(list(spec.submodule_search_locations)[0]) / "downward"


def search_binary() -> Path:
    """The ``downward`` search binary shipped by up-fast-downward."""
    path = _downward_dir() / "builds" / "release" / "bin" / "downward"
    if not path.is_file():
        raise PlanningError(f"Fast Downward's search binary is missing: {path}")
    return path


def alias_options(alias: str) -> list[str]:
    """The search arguments the driver gives the binary for ``--alias alias`` (from the driver's table).

    Raises:
        PlanningError: the driver has no such alias.
    """
    import importlib
    import importlib.util

    name = "vkc_up_fd_driver"  # the driver's package under a private name: no top-level ``driver`` shadowed
    if name not in sys.modules:
        folder = _downward_dir() / "driver"
        spec = importlib.util.spec_from_file_location(name, folder / "__init__.py",
                                                      submodule_search_locations=[str(folder)])
        if spec is None or spec.loader is None:
            raise PlanningError(f"Fast Downward's driver is missing: {folder}")
        package = importlib.util.module_from_spec(spec)
        sys.modules[name] = package
        spec.loader.exec_module(package)
    aliases = importlib.import_module(f"{name}.aliases").ALIASES
    if alias not in aliases:
        raise PlanningError(f"Fast Downward's driver has no alias {alias!r}")
    return list(aliases[alias])


def search_command(alias: str | None, search: str | None, plan_path: str) -> list[str]:
    """The search binary's command line for a configuration (an alias or a search string)."""
    options = alias_options(alias) if alias else ["--search", search or ""]
    return [str(search_binary()), *options, "--internal-plan-file", plan_path]


#: The search binary's address-space limit, MiB (as the LAPKT worker's): an exploding search ends with
#: Fast Downward's out-of-memory exit code instead of swapping the machine.
SEARCH_MEMORY_LIMIT_MB = 4096


def run_search(cmd: list[str], sas_text: str, folder: str, timeout_s: float | None) -> tuple[int | None, str, str]:
    """Run the search binary on a SAS task in ``folder``, as a child that ends with this process
    (:func:`vkc_up.child_processes.spawn`: its own process group, the parent-death signal, a memory limit).

    Returns:
        ``(exit code, stdout, stderr)``; the code is None when ``timeout_s`` ran out and the process
        group was killed. An exception while waiting (``KeyboardInterrupt``, SIGTERM) kills the group too.
    """
    proc = child_processes.spawn(cmd, memory_limit_mb=SEARCH_MEMORY_LIMIT_MB, cwd=folder,
                                 stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                 text=True)
    try:
        out, err = proc.communicate(sas_text, timeout=timeout_s)
        return proc.returncode, out, err
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        return None, out, err
    finally:  # Ctrl-C, SIGTERM or a caller's timer: its own group would outlive us otherwise
        child_processes.end(proc)
