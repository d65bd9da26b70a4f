"""Solving PDDL files a user brings, with Fast Downward's reading of them as the source of truth.

:func:`solve_files` (what ``vkc-up solve`` runs):

1. the files are read by :mod:`vkc_up.planners.pddl_text` (size, encoding, parentheses, undefined
   names, a problem for another domain, unsupported constructs: one-line errors with file and line);
2. ``fd...`` planners: Fast Downward's translator runs on the user's files in this process and its SAS
   task goes to Fast Downward's search binary (:mod:`vkc_up.planners.fd_direct`, the steps its driver
   takes, without the driver's two Python processes) — no unified-planning round trip;
   ``iws`` / ``siw`` / ``bfws``: Fast Downward's front end (parser, normaliser, relaxed exploration)
   runs in this process and its instantiated task, compiled to STRIPS (:mod:`vkc_up.planners.fd_ground`,
   then :func:`~vkc_up.planners.strips.compile_strips`), goes to the LAPKT worker;
3. every plan is replayed by :mod:`vkc_up.planners.pddl_check` on its own parse of the files, not the
   one the search used; a plan it rejects is an ``error`` result naming the step and the condition.

:func:`solve_texts` does the same for PDDL given as text.

:func:`read_pddl` gives a unified-planning ``Problem`` of the files for API users, refusing one whose
actions UP reads differently from Fast Downward (see :func:`cross_check`).

Statuses are those of :mod:`vkc_up.planners.result`; Fast Downward's exit codes map to them as: 0-3
``solved``, 10 and 11 ``unsolvable`` (proven), 12 and 13 ``not_found`` (incomplete search), 21, 23 and 24
``timeout``; an input error of the translator (which runs in this process) is a :class:`PlanningError`.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from vkc_up.deadline import Deadline, DeadlineExceeded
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


def fd_front_end(domain_path: str, problem_path: str, run=None):
    """Fast Downward's front end on the files, its input errors as one-line :class:`PlanningError`.

    ``run`` takes the two files' lines: by default ``fd_route.fd_explore`` (the normalised task and its
    relaxed exploration); ``fd_direct.translate`` gives the SAS task.
    """
    from vkc_up.planners.pddl_text import read_text

    if run is None:
        from vkc_up.planners.fd_route import fd_explore as run
    dom = read_text(domain_path, "domain").splitlines()
    prob = read_text(problem_path, "problem").splitlines()
    try:
        return run(dom, prob)
    except DeadlineExceeded:  # the caller's timer, not the file's fault
        raise
    except SystemExit as exc:  # the translator exits on input it rejects
        raise PlanningError(f"{domain_path}: Fast Downward's front end rejects {problem_path} "
                            f"(exit {exc.code})") from None
    except Exception as exc:  # ParseError and the translator's assertions on malformed input
        text = " ".join(str(exc).split()) or type(exc).__name__
        path = problem_path if text.startswith("Parsing problem") else domain_path
        raise PlanningError(f"{path}: Fast Downward's front end rejects the file: {text}") from None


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
        timeout_s: wall-clock budget of the whole call: reading, grounding and search (None: no
            limit). A timer stops the reading and Fast Downward's front end (in this process), and
            the search (Fast Downward's binary or the LAPKT worker, killed when it is reached) gets
            what is left.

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
    deadline = Deadline(timeout_s)
    try:  # deadline: our reader has no state to lose, so a timer may stop it
        with deadline.interrupting("reading the PDDL files"):
            domain, problem = read_files(domain_path, problem_path)
    except DeadlineExceeded as err:
        spent = time.perf_counter() - deadline.start
        return PlanResult("timeout", planner.strip(), "", stats=PlanStats(time_build_s=spent, time_total_s=spent),
                          message=str(err))
    check = _checker(domain, problem)
    build = time.perf_counter() - deadline.start
    head = planner.strip().split(":", 1)[0]
    if head == "fd":
        res = _solve_fd(domain_path, problem_path, planner.strip(), deadline, domain.name, build, check)
    elif head in WIDTH_SEARCH_VARIANTS:
        res = _solve_lapkt(domain_path, problem_path, planner.strip(), deadline, domain.name, build, check)
    else:
        raise PlanningError(f"unknown planner {planner!r}; expected fd, fd:PRESET, fd:'SEARCH STRING', "
                            f"{', '.join(WIDTH_SEARCH_VARIANTS)}")
    res.stats.extra["problem"] = problem.name
    res.stats.extra["validated_by"] = "an independent simulator of the files"
    return res


def solve_texts(domain_text: str, problem_text: str, planner: str = DEFAULT_PLANNER, *,
                timeout_s: float | None = None) -> PlanResult:
    """:func:`solve_files` on PDDL given as text (written to a private temporary folder first).

    For callers that generate PDDL (``vkc-up plan``), so that generated and user-written files take
    one route. Messages name the files ``domain.pddl`` and ``problem.pddl``, without the folder.
    """
    import tempfile

    with tempfile.TemporaryDirectory(prefix="vkc_up_pddl_") as folder:
        paths = [os.path.join(folder, name) for name in ("domain.pddl", "problem.pddl")]
        for path, text in zip(paths, (domain_text, problem_text)):
            Path(path).write_text(text, encoding="utf-8")
        try:
            return solve_files(*paths, planner, timeout_s=timeout_s)
        except PlanningError as err:
            raise PlanningError(str(err).replace(folder + os.sep, "")) from None


def _solve_lapkt(domain_path, problem_path, planner, deadline: Deadline, label, build, check) -> PlanResult:
    from vkc_up.planners import fd_ground
    from vkc_up.planners.width_search import GroundSource, parse_planner, solve_ground

    parse_planner(planner)  # a bad option is named before the grounding
    start = time.perf_counter()
    try:  # deadline: Fast Downward's front end builds fresh objects only, so a timer may stop it
        with deadline.interrupting("grounding"):
            task, result = fd_front_end(domain_path, problem_path)
            ground = fd_ground.ground_task(task, result)
    except DeadlineExceeded as err:
        return _front_end_timeout(err, planner, label, build, time.perf_counter() - start)
    spent = time.perf_counter() - start
    source = GroundSource(ground, fd_ground.plan_strings, check, spent)
    left = deadline.remaining()
    return solve_ground(source, planner, timeout_s=None if left is None else max(left, 1e-3), domain=label,
                        time_build_s=build)


def _front_end_timeout(err, planner: str, label: str, build: float, spent: float) -> PlanResult:
    """The result of a call whose deadline ran out in Fast Downward's front end (``spent`` seconds)."""
    return PlanResult("timeout", planner, label, stats=PlanStats(time_build_s=build, time_ground_s=spent,
                                                                  time_total_s=build + spent),
                      message=str(err))


def _read_plan(folder: str) -> list[str] | None:
    files = sorted(Path(folder).glob("plan*"), key=lambda p: (len(p.name), p.name))
    if not files:
        return None
    lines = [ln.strip() for ln in files[-1].read_text().splitlines() if ln.strip() and not ln.startswith(";")]
    return ["(" + " ".join(ln.strip("()").split()) + ")" for ln in lines]


def _solve_fd(domain_path, problem_path, planner, deadline: Deadline, label, build, check) -> PlanResult:
    import tempfile

    from vkc_up.planners import fd_direct
    from vkc_up.planners.fast_downward import parse_log, parse_planner

    cfg = parse_planner(planner)  # a bad preset is named before the translation
    start = time.perf_counter()
    try:  # deadline: the translator builds fresh objects only, so a timer may stop it
        with deadline.interrupting("translating"):
            sas = fd_front_end(domain_path, problem_path, fd_direct.translate)
    except DeadlineExceeded as err:
        return _front_end_timeout(err, planner, label, build, time.perf_counter() - start)
    ground = time.perf_counter() - start
    with tempfile.TemporaryDirectory(prefix="vkc_up_fd_") as folder:
        cmd = fd_direct.search_command(cfg.alias, cfg.search, os.path.join(folder, "plan"))
        start = time.perf_counter()
        code, out, err = fd_direct.run_search(cmd, sas, folder, deadline.remaining())
        elapsed = time.perf_counter() - start
        plan = _read_plan(folder) if code in (0, 1, 2, 3) else None
    nums = parse_log(out)
    stats = PlanStats(nodes_generated=nums["generated"], nodes_expanded=nums["expanded"], time_build_s=build,
                      time_ground_s=ground, time_search_s=elapsed,
                      extra={"fd_translate_s": ground, "fd_search_s": nums["search_total_s"],
                             "fd_exit_code": code, "route": "fast-downward-translator-in-process"})
    stats.time_total_s = build + stats.time_ground_s + stats.time_search_s
    status = "timeout" if code is None else _FD_STATUS.get(code, "error")
    res = PlanResult(status, planner, label, stats=stats, message=_FD_MESSAGE.get(status, ""))
    if status == "solved":
        return _checked(res, plan or [], check)
    if status == "error":
        _fd_failure(res, code, out, err, planner, domain_path)
    return res


def _fd_failure(res: PlanResult, code, out: str, err: str, planner: str, path: str) -> None:
    skip = ("INFO", "[t=", "Parsing", "->", "Driver aborting", "translate exit code", "search exit code", "File ")
    lines = [ln.strip() for ln in (out + "\n" + err).splitlines()
             if ln.strip() and not ln.strip().startswith(skip) and "Traceback" not in ln]
    line = next((ln for ln in reversed(lines) if "error" in ln.lower()), lines[-1] if lines else "no output")
    if code == 34:  # the search configuration cannot take the task (e.g. lmcut and conditional effects)
        why = next((ln for ln in lines if "does not support" in ln), line)
        raise PlanningError(f"Fast Downward's {planner!r} cannot solve {path}: {why}")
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


CROSS_CHECK_STATES = 48


def read_pddl(domain_path: str, problem_path: str):
    """A unified-planning ``Problem`` of the files, refused when UP reads them differently from Fast Downward.

    The files are checked as for :func:`solve_files`, parsed by UP's ``PDDLReader`` and compared with
    Fast Downward's reading by :func:`cross_check`.

    Raises:
        PlanningError: bad input (file and line), a file UP cannot parse (named), or an action UP reads
            differently from Fast Downward (named, with the atom on which they differ).
    """
    from unified_planning.io import PDDLReader

    from vkc_up.planners import fd_ground

    read_files(domain_path, problem_path)
    try:
        problem = PDDLReader().parse_problem(str(domain_path), str(problem_path))
    except Exception as err:  # pyparsing / UP errors of many kinds; the user gets one line
        text = " ".join(str(err).split())[:300] or type(err).__name__
        raise PlanningError(f"{domain_path}: unified-planning cannot read the files (use solve_files, "
                            f"which reads them with Fast Downward): {text}") from None
    task, result = fd_front_end(domain_path, problem_path)
    cross_check(problem, fd_ground.ground_task(task, result))
    return problem


def _fd_successor(action, state: frozenset) -> frozenset | None:
    if not all(a in state for a in action.pre) or any(a in state for a in action.neg):
        return None
    add, delete = set(action.add), set(action.delete)
    for ce in action.cond:
        if all(a in state for a in ce.pos) and not any(a in state for a in ce.neg):
            add.update(ce.add)
            delete.update(ce.delete)
    return frozenset((state - delete) | add)


class _UpView:
    """UP's simulator on ``problem``, addressed with Fast Downward's (lower-case) names."""

    def __init__(self, problem, atoms: list[str]) -> None:
        from unified_planning.engines.sequential_simulator import UPSequentialSimulator

        self.sim = UPSequentialSimulator(problem)
        self.actions = {a.name.lower(): a for a in problem.actions}
        self.objects = {o.name.lower(): o for o in problem.all_objects}
        fluents = {f.name.lower(): f for f in problem.fluents}
        em = problem.environment.expression_manager
        self.atoms: dict[int, object] = {}
        for i, text in enumerate(atoms):
            pred, *args = text.strip("()").split()
            if pred in fluents and all(a in self.objects for a in args):
                self.atoms[i] = fluents[pred](*[em.ObjectExp(self.objects[a]) for a in args])
        self.true = em.TRUE()

    def facts(self, state) -> frozenset:
        return frozenset(i for i, f in self.atoms.items() if state.get_value(f) == self.true)

    def step(self, state, name: str, args: tuple):
        act = self.actions.get(name)
        if act is None or len(act.parameters) != len(args):
            return "missing", None
        params = [self.objects[a] for a in args]
        if not self.sim.is_applicable(state, act, params):
            return "inapplicable", None
        return "ok", self.sim.apply(state, act, params)


def cross_check(problem, ground) -> None:
    """Compare UP's reading of ``problem`` with Fast Downward's ground task ``ground`` on reachable states.

    From the initial state, breadth-first over Fast Downward's successors (at most
    :data:`CROSS_CHECK_STATES` states), every ground action Fast Downward can apply must be applicable
    in UP's reading and lead to the same atoms; the initial states must agree. Actions UP could apply
    but Fast Downward's reachability analysis pruned are not compared.

    Raises:
        PlanningError: naming the action and the atom on which the two readings differ.
    """
    view = _UpView(problem, ground.atoms)
    up_init = view.sim.get_initial_state()
    fd_init = frozenset(ground.init)
    known = frozenset(view.atoms)
    _same(view, ground, fd_init, view.facts(up_init), "in the initial state")
    frontier, seen = [(fd_init, up_init)], {fd_init}
    while frontier and len(seen) < CROSS_CHECK_STATES:
        fd_state, up_state = frontier.pop(0)
        for action in ground.actions:
            nxt = _fd_successor(action, fd_state)
            if nxt is None or action.schema_name.startswith("vkc-up-"):
                continue
            verdict, up_next = view.step(up_state, action.schema_name, action.args)
            if verdict != "ok":
                raise PlanningError(f"unified-planning reads action {action.name} differently from Fast "
                                    f"Downward: {'it has no such action' if verdict == 'missing' else 'it is not applicable'} "
                                    f"where Fast Downward applies it; solve the files with solve_files instead")
            _same(view, ground, nxt & known, view.facts(up_next), f"after {action.name}")
            if nxt not in seen and len(seen) < CROSS_CHECK_STATES:
                seen.add(nxt)
                frontier.append((nxt, up_next))


def _same(view: _UpView, ground, fd_facts: frozenset, up_facts: frozenset, where: str) -> None:
    diff = sorted((fd_facts & frozenset(view.atoms)) ^ up_facts)
    if diff:
        atom = ground.atoms[diff[0]]
        up_true = diff[0] in up_facts
        raise PlanningError(f"unified-planning reads the files differently from Fast Downward {where}: "
                            f"{atom} is {'true' if up_true else 'false'} in UP's reading and "
                            f"{'false' if up_true else 'true'} in Fast Downward's; solve the files with "
                            f"solve_files instead")
