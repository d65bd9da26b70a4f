"""Solving PDDL files a user brings, with Fast Downward's reading of them as the source of truth.

:func:`solve_files` (what ``vkc-up solve`` runs):

1. the files are read by :mod:`vkc_up.planners.pddl_text` (size, encoding, parentheses, undefined
   names, a problem for another domain, unsupported constructs: one-line errors with file and line);
2. ``fd...`` planners: Fast Downward's driver runs on the user's files themselves (translator, then
   search) in a private temporary folder — no unified-planning round trip;
   ``iws`` / ``siw`` / ``bfws``: Fast Downward's front end (parser, normaliser, relaxed exploration)
   runs in this process and its instantiated task, compiled to STRIPS (:mod:`vkc_up.planners.fd_ground`,
   then :func:`~vkc_up.planners.strips.compile_strips`), goes to the LAPKT worker;
3. every plan is replayed by :mod:`vkc_up.planners.pddl_check` on its own parse of the files, not the
   one the search used; a plan it rejects is an ``error`` result naming the step and the condition.

:func:`read_pddl` gives a unified-planning ``Problem`` of the files for API users, refusing one whose
actions UP reads differently from Fast Downward (see :func:`cross_check`).

Statuses are those of :mod:`vkc_up.planners.result`; Fast Downward's exit codes map to them as: 0-3
``solved``, 10 and 11 ``unsolvable`` (proven), 12 and 13 ``not_found`` (incomplete search), 21 and 23
``timeout``; an input error of the translator is a :class:`PlanningError`.
"""

from __future__ import annotations

import os
import signal
import subprocess
import tempfile
import time
from pathlib import Path

from vkc_up.errors import PlanningError
from vkc_up.planners.names import DEFAULT_PLANNER, WIDTH_SEARCH_VARIANTS
from vkc_up.planners.result import PlanResult, PlanStats

_FD_STATUS = {0: "solved", 1: "solved", 2: "solved", 3: "solved", 10: "unsolvable", 11: "unsolvable",
              12: "not_found", 13: "not_found", 21: "timeout", 23: "timeout", 24: "timeout"}
_FD_MESSAGE = {"unsolvable": "Fast Downward proved the problem unsolvable",
               "not_found": "Fast Downward's incomplete search stopped without a plan",
               "timeout": "Fast Downward ran out of time"}


def read_files(domain_path: str, problem_path: str):
    """Read and check a domain and problem file: ``(Domain, Problem)`` of :mod:`vkc_up.planners.pddl_text`."""
    from vkc_up.planners.pddl_text import check_pair, read_domain, read_problem

    domain = read_domain(str(domain_path))
    problem = read_problem(str(problem_path))
    check_pair(domain, problem)
    return domain, problem


def fd_front_end(domain_path: str, problem_path: str):
    """Fast Downward's normalised task and relaxed exploration of the files (see ``fd_route.fd_explore``)."""
    from vkc_up.planners.fd_route import fd_explore
    from vkc_up.planners.pddl_text import read_text

    dom = read_text(domain_path, "domain").splitlines()
    prob = read_text(problem_path, "problem").splitlines()
    try:
        return fd_explore(dom, prob)
    except SystemExit as exc:  # the translator exits on input it rejects
        raise PlanningError(f"{domain_path}: Fast Downward's front end rejects {problem_path} "
                            f"(exit {exc.code})") from None
    except Exception as exc:  # ParseError and the translator's assertions on malformed input
        text = " ".join(str(exc).split()) or type(exc).__name__
        raise PlanningError(f"{domain_path}: Fast Downward's front end rejects the files: {text}") from None


def _checker(domain, problem):
    from vkc_up.planners.pddl_check import PlanChecker

    checker = PlanChecker(domain, problem)

    def check(plan: list[str]) -> float:
        start = time.perf_counter()
        checker.check(plan)
        return time.perf_counter() - start

    return check


def solve_files(domain_path: str, problem_path: str, planner: str = DEFAULT_PLANNER, *,
                timeout_s: float | None = None) -> PlanResult:
    """Solve a PDDL domain and problem file (see the module docstring).

    Args:
        domain_path / problem_path: the files.
        planner: as for :func:`vkc_up.planners.solve` (``fd``, ``fd:PRESET``, ``fd:'SEARCH'``, ``iws``,
            ``siw``, ``bfws`` with options).
        timeout_s: wall-clock budget of grounding and search (None: no limit).

    Returns:
        A :class:`PlanResult`; ``domain`` is the PDDL domain name, ``stats.extra["problem"]`` the
        problem's, ``time_build_s`` the reading and checking of the files.

    Raises:
        PlanningError: bad or unsupported input (file and line in the message), an unknown planner, or
            a construct the chosen planner cannot take (named).
    """
    from vkc_up.planners.dispatch import check_timeout

    if not isinstance(planner, str) or not planner.strip():
        raise PlanningError(f"planner must be a non-empty string, got {planner!r}")
    check_timeout(timeout_s)
    start = time.perf_counter()
    domain, problem = read_files(domain_path, problem_path)
    check = _checker(domain, problem)
    build = time.perf_counter() - start
    head = planner.strip().split(":", 1)[0]
    if head == "fd":
        res = _solve_fd(domain_path, problem_path, planner.strip(), timeout_s, domain.name, build, check)
    elif head in WIDTH_SEARCH_VARIANTS:
        res = _solve_lapkt(domain_path, problem_path, planner.strip(), timeout_s, domain.name, build, check)
    else:
        raise PlanningError(f"unknown planner {planner!r}; expected fd, fd:PRESET, fd:'SEARCH STRING', "
                            f"{', '.join(WIDTH_SEARCH_VARIANTS)}")
    res.stats.extra["problem"] = problem.name
    return res


def _solve_lapkt(domain_path, problem_path, planner, timeout_s, label, build, check) -> PlanResult:
    from vkc_up.planners import fd_ground
    from vkc_up.planners.width_search import GroundSource, solve_ground

    start = time.perf_counter()
    task, result = fd_front_end(domain_path, problem_path)
    ground = fd_ground.ground_task(task, result)
    spent = time.perf_counter() - start
    if timeout_s is not None and spent >= timeout_s:
        return PlanResult("timeout", planner, label, stats=PlanStats(time_build_s=build, time_ground_s=spent,
                                                                      time_total_s=build + spent),
                          message=f"time limit of {timeout_s:g} s reached while grounding")
    source = GroundSource(ground, fd_ground.plan_strings, check, spent)
    remaining = None if timeout_s is None else timeout_s - spent
    return solve_ground(source, planner, timeout_s=remaining, domain=label, time_build_s=build)


def _fd_command(planner: str, domain_path: str, problem_path: str, folder: str, timeout_s) -> list[str]:
    from vkc_up.planners.fast_downward import driver_command, parse_planner

    cfg = parse_planner(planner)
    cmd = driver_command() + ["--plan-file", os.path.join(folder, "plan"),
                              "--sas-file", os.path.join(folder, "output.sas")]
    if timeout_s is not None:
        cmd += ["--overall-time-limit", f"{max(1, int(timeout_s + 0.999))}s"]
    if cfg.alias:
        cmd += ["--alias", cfg.alias]
    cmd += [str(Path(domain_path).resolve()), str(Path(problem_path).resolve())]
    if cfg.search:
        cmd += ["--search", cfg.search]
    return cmd


def _run_driver(cmd: list[str], folder: str, timeout_s) -> tuple[int | None, str, str]:
    """Run the driver in its own process group; on timeout the whole group is killed (code None)."""
    proc = subprocess.Popen(cmd, cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        out, err = proc.communicate(timeout=None if timeout_s is None else timeout_s + 2.0)
        return proc.returncode, out, err
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        return None, out, err


def _read_plan(folder: str) -> list[str] | None:
    files = sorted(Path(folder).glob("plan*"), key=lambda p: (len(p.name), p.name))
    if not files:
        return None
    return [ln.strip() for ln in files[-1].read_text().splitlines() if ln.strip() and not ln.startswith(";")]


def _solve_fd(domain_path, problem_path, planner, timeout_s, label, build, check) -> PlanResult:
    from vkc_up.planners.fast_downward import parse_log

    with tempfile.TemporaryDirectory(prefix="vkc_up_fd_") as folder:
        cmd = _fd_command(planner, domain_path, problem_path, folder, timeout_s)
        start = time.perf_counter()
        code, out, err = _run_driver(cmd, folder, timeout_s)
        elapsed = time.perf_counter() - start
        plan = _read_plan(folder) if code in (0, 1, 2, 3) else None
    nums = parse_log(out)
    ground = nums["translate_wall_s"] or 0.0
    stats = PlanStats(nodes_generated=nums["generated"], nodes_expanded=nums["expanded"], time_build_s=build,
                      time_ground_s=ground, time_search_s=max(elapsed - ground, 0.0),
                      extra={"fd_translate_s": nums["translate_wall_s"], "fd_search_s": nums["search_total_s"],
                             "fd_exit_code": code, "route": "fast-downward-files"})
    stats.time_total_s = build + stats.time_ground_s + stats.time_search_s
    status = "timeout" if code is None else _FD_STATUS.get(code, "error")
    res = PlanResult(status, planner, label, stats=stats, message=_FD_MESSAGE.get(status, ""))
    if status == "solved":
        return _checked(res, plan or [], check)
    if status == "error":
        _fd_failure(res, code, out, err, planner, domain_path)
    return res


def _fd_failure(res: PlanResult, code, out: str, err: str, planner: str, domain_path: str) -> None:
    skip = ("INFO", "Parsing", "->", "Driver aborting", "translate exit code", "search exit code", "File ")
    lines = [ln.strip() for ln in (out + "\n" + err).splitlines()
             if ln.strip() and not ln.strip().startswith(skip) and "Traceback" not in ln]
    line = " ".join(lines[:3]) if code in (30, 31) else next(
        (ln for ln in reversed(lines) if "error" in ln.lower()), lines[-1] if lines else "no output")
    if code in (30, 31):
        raise PlanningError(f"{domain_path}: Fast Downward's translator rejects the files: {line}")
    if code in (33, 36) or "Usage error" in err:
        raise PlanningError(f"Fast Downward rejected the planner {planner!r}: {line}")
    res.message = ("Fast Downward ran out of memory" if code in (20, 22)
                   else f"Fast Downward failed (exit code {code}): {line}")


def _checked(res: PlanResult, plan: list[str], check) -> PlanResult:
    res.plan = plan
    res.stats.plan_length = len(plan)
    try:
        res.stats.time_validate_s = check(plan)
    except PlanningError as exc:
        res.status = "error"
        res.message = f"the plan fails the independent check: {exc}"
    return res
