"""Fast Downward through up-fast-downward, with named presets and raw search strings.

Planner strings:

- ``fd`` — the default preset, ``lama-first`` (UP's default Fast Downward configuration);
- ``fd:PRESET`` — one of :data:`PRESETS`: ``lama-first``; ``lazy-gbfs-ff``
  (``lazy_greedy([ff()], preferred=[ff()])``, what the paper's authors run); ``astar-blind``;
  ``astar-lmcut``;
- ``fd:'SEARCH'`` — any Fast Downward search string, e.g. ``fd:'eager_greedy([add()])'``.

How a solve runs: the UP problem is written to PDDL by UP's ``PDDLWriter`` and up-fast-downward runs the
Fast Downward driver as a subprocess (translator, then search) in a private temporary folder, so
concurrent runs never share the translator's ``output.sas``. (up-fast-downward splits search strings
at spaces; we pass the string whole instead, so ``lazy_greedy([ff()], preferred=[ff()])`` works.)

What is measured (all wall-clock, inside this process):

- ``time_ground_s``: the translator's own wall time (its ``Done! [... wall-clock]`` line) — Fast
  Downward's grounding and translation to SAS+;
- ``time_search_s``: the rest of the solve call: writing PDDL, starting the driver, the search component
  and reading the plan back (``stats.extra`` splits it: ``fd_search_s`` is the search component's own
  ``Total time``, ``fd_overhead_s`` what remains — process start-up and file I/O);
- nodes: the search log's last ``Generated N state(s)`` / ``Expanded N state(s)``.
"""

from __future__ import annotations

import os
import re
import time
from dataclasses import dataclass

from vkc_up.errors import PlanningError
from vkc_up.planners.result import PlanResult, PlanStats

#: Named search configurations: preset -> (driver alias, search string); exactly one is set.
PRESETS: dict[str, tuple[str | None, str | None]] = {
    "lama-first": ("lama-first", None),
    "lazy-gbfs-ff": (None, "lazy_greedy([ff()], preferred=[ff()])"),
    "astar-blind": (None, "astar(blind())"),
    "astar-lmcut": (None, "astar(lmcut())"),
}
DEFAULT_PRESET = "lama-first"


@dataclass(frozen=True)
class FastDownwardConfig:
    """A Fast Downward configuration parsed from a planner string.

    Attributes:
        name: the planner string as the user gave it (``fd:lazy-gbfs-ff``).
        alias: a driver alias (``lama-first``) or None.
        search: a search string or None.
    """

    name: str
    alias: str | None
    search: str | None


def parse_planner(planner: str) -> FastDownwardConfig:
    """Parse ``fd``, ``fd:PRESET`` or ``fd:'SEARCH'``.

    Raises:
        PlanningError: unknown preset, empty search string, or not an ``fd`` planner string.
    """
    text = planner.strip()
    head, sep, rest = text.partition(":")
    if head != "fd":
        raise PlanningError(f"not a Fast Downward planner string: {planner!r}")
    rest = rest.strip()
    if not sep or not rest:
        alias, search = PRESETS[DEFAULT_PRESET]
        return FastDownwardConfig(text if sep else "fd", alias, search)
    if len(rest) >= 2 and rest[0] == rest[-1] and rest[0] in "'\"":
        rest = rest[1:-1].strip()
        if not rest:
            raise PlanningError(f"empty Fast Downward search string in {planner!r}")
        return FastDownwardConfig(text, None, rest)
    if rest in PRESETS:
        alias, search = PRESETS[rest]
        return FastDownwardConfig(text, alias, search)
    if "(" in rest:
        return FastDownwardConfig(text, None, rest)
    raise PlanningError(f"unknown Fast Downward preset {rest!r}; expected one of {', '.join(PRESETS)} "
                        f"or a quoted search string, e.g. fd:'astar(lmcut())'")


def driver_command() -> list[str]:
    """The command that runs the Fast Downward driver shipped by up-fast-downward
    (``[python, .../up_fast_downward/downward/fast-downward.py]``), for running it on PDDL files directly,
    e.g. ``driver_command() + ["--plan-file", "plan.txt", "--sas-file", "out.sas", "domain.pddl",
    "problem.pddl", "--search", "astar(lmcut())"]``."""
    import importlib.util
    import sys
    from pathlib import Path

    # found, not imported: the package's __init__ imports unified-planning's engines (seconds)
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise PlanningError("Fast Downward is not installed (the up-fast-downward package is missing)")
    driver = Path(list(spec.submodule_search_locations)[0]) / "downward" / "fast-downward.py"
    return [sys.executable, str(driver)]


def _engine_class():
    from up_fast_downward.fast_downward import FastDownwardPDDLPlanner

    class _FastDownward(FastDownwardPDDLPlanner):
        """up-fast-downward's engine with a private SAS file and search strings passed whole."""

        last_retval: int | None = None

        def _get_cmd(self, domain_filename, problem_filename, plan_filename):
            cmd = self._base_cmd(plan_filename)
            cmd += ["--sas-file", os.path.join(os.path.dirname(plan_filename), "output.sas")]
            if self._fd_alias:
                cmd += ["--alias", self._fd_alias]
            cmd += [domain_filename, problem_filename]
            if self._fd_search_config:
                cmd += ["--search-options", "--search", self._fd_search_config]
            return cmd

        def _result_status(self, problem, plan, retval=None, log_messages=None):
            self.last_retval = retval
            return super()._result_status(problem, plan, retval, log_messages)

    return _FastDownward


_TRANSLATE_DONE = re.compile(r"^Done! \[([\d.]+)s CPU, ([\d.]+)s wall-clock\]", re.M)
_TOTAL_TIME = re.compile(r"\] Total time: ([\d.]+)s", re.M)
_GENERATED = re.compile(r"\] Generated (\d+) state\(s\)", re.M)
_EXPANDED = re.compile(r"\] Expanded (\d+) state\(s\)", re.M)
_EVALUATED = re.compile(r"\] Evaluated (\d+) state\(s\)", re.M)


def _last(pattern: re.Pattern, text: str, group: int = 1) -> str | None:
    found = pattern.findall(text)
    if not found:
        return None
    last = found[-1]
    return last[group - 1] if isinstance(last, tuple) else last


def parse_log(log: str) -> dict[str, float | int | None]:
    """Numbers from a Fast Downward driver log (translate + search output).

    Returns:
        ``translate_wall_s``, ``search_total_s``, ``generated``, ``expanded``, ``evaluated``; None where
        the log does not have them (e.g. after a timeout).
    """
    tw = _last(_TRANSLATE_DONE, log, group=2)
    st = _last(_TOTAL_TIME, log)
    gen, exp, ev = _last(_GENERATED, log), _last(_EXPANDED, log), _last(_EVALUATED, log)
    return {
        "translate_wall_s": float(tw) if tw is not None else None,
        "search_total_s": float(st) if st is not None else None,
        "generated": int(gen) if gen is not None else None,
        "expanded": int(exp) if exp is not None else None,
        "evaluated": int(ev) if ev is not None else None,
    }


def action_string(ai) -> str:
    """``(pick-vkc ball_3 table_5 vkc)`` for a UP action instance."""
    args = " ".join(str(p) for p in ai.actual_parameters)
    return f"({ai.action.name}{' ' + args if args else ''})"


def _error_line(stderr: str, stdout: str) -> str:
    lines = [ln.strip() for ln in (stderr + "\n" + stdout).splitlines() if ln.strip()]
    for ln in reversed(lines):
        if ln.startswith(("Traceback", "File ")):
            continue
        if "error" in ln.lower() or "unsolvable" in ln.lower():
            return ln
    return lines[-1] if lines else "no output"


def solve(problem, planner: str = "fd", *, timeout_s: float | None = None, domain: str = "",
          time_build_s: float = 0.0, validate: bool = True) -> PlanResult:
    """Solve a UP problem with Fast Downward.

    Args:
        problem: a :class:`unified_planning.model.Problem` (classical; the features of both encodings).
        planner: ``fd``, ``fd:PRESET`` or ``fd:'SEARCH'``.
        timeout_s: wall-clock budget for the Fast Downward run (None: no limit).
        domain: the label stored in the result (``vkc``, ``conventional`` or a PDDL domain name).
        time_build_s: the seconds spent building ``problem``, added into ``time_total_s``.
        validate: check the plan with UP's sequential plan validator before returning it.

    Returns:
        A :class:`PlanResult`: ``solved`` (validated plan), ``unsolvable`` (proven), ``not_found``
        (an incomplete configuration gave up), ``timeout``, or ``error`` (out of memory, unsupported
        problem, or a plan the validator rejects, the failing step named) with a one-line ``message``.

    Raises:
        PlanningError: bad planner string or a search string Fast Downward rejects.
    """
    cfg = parse_planner(planner)
    engine = _engine_class()(fast_downward_alias=cfg.alias, fast_downward_search_config=cfg.search)
    kind = problem.kind
    if not engine.supports(kind):
        missing = sorted(set(kind.features) - set(engine.supported_kind().features))
        raise PlanningError(f"Fast Downward cannot solve problem {problem.name!r}: it does not support "
                            f"{', '.join(f.lower().replace('_', ' ') for f in missing) or 'this problem kind'}")
    engine.skip_checks = True  # checked above; UP would recompute the (costly) problem kind
    start = time.perf_counter()
    try:
        res = engine.solve(problem, timeout=timeout_s)
    except Exception as err:  # UP raises UPUsageError etc. for problems the engine cannot take
        raise PlanningError(f"Fast Downward cannot solve problem {problem.name!r}: {err}") from None
    elapsed = time.perf_counter() - start
    logs = res.log_messages or []
    stdout = logs[0].message if logs else ""
    stderr = logs[1].message if len(logs) > 1 else ""
    stats = _stats(parse_log(stdout), elapsed, time_build_s, engine.last_retval, cfg)
    result = PlanResult(status="error", planner=cfg.name, domain=domain, stats=stats)
    return _result(res, result, problem, cfg, engine.last_retval, timeout_s, validate, stdout, stderr)


def _stats(nums: dict, elapsed: float, time_build_s: float, exit_code, cfg) -> PlanStats:
    """The shared statistics of one Fast Downward run (translation counts as grounding)."""
    ground = nums["translate_wall_s"] or 0.0
    stats = PlanStats(
        nodes_generated=nums["generated"],
        nodes_expanded=nums["expanded"],
        time_build_s=time_build_s,
        time_ground_s=ground,
        time_search_s=max(elapsed - ground, 0.0),
        extra={
            "fd_translate_s": nums["translate_wall_s"],
            "fd_search_s": nums["search_total_s"],
            "fd_overhead_s": (elapsed - ground - nums["search_total_s"])
            if nums["search_total_s"] is not None else None,
            "fd_evaluated": nums["evaluated"],
            "fd_exit_code": exit_code,
            "fd_config": cfg.search or f"--alias {cfg.alias}",
        },
    )
    stats.time_total_s = stats.time_build_s + stats.time_ground_s + stats.time_search_s
    return stats


def _result(res, result: PlanResult, problem, cfg, exit_code, timeout_s, validate: bool, stdout: str,
            stderr: str) -> PlanResult:
    """Fill ``result`` from UP's result ``res`` (see :func:`solve` for the statuses)."""
    from unified_planning.engines import PlanGenerationResultStatus as S

    from vkc_up.planners.validate import validate_plan

    stats = result.stats
    if res.status in (S.SOLVED_SATISFICING, S.SOLVED_OPTIMALLY):
        plan = res.plan
        result.status = "solved"
        result.up_plan = plan
        result.plan = [action_string(a) for a in plan.actions]
        stats.plan_length = len(plan.actions)
        if validate:
            try:
                stats.time_validate_s = validate_plan(problem, plan)
            except PlanningError as exc:  # a planner bug: README's status `error`, the step named
                result.status, result.message = "error", str(exc)
        return result
    if res.status == S.UNSOLVABLE_PROVEN:
        result.status = "unsolvable"
        result.message = "Fast Downward proved the problem unsolvable"
        return result
    if res.status == S.UNSOLVABLE_INCOMPLETELY:
        result.status = "not_found"
        result.message = "Fast Downward's incomplete search stopped without a plan"
        return result
    if res.status == S.TIMEOUT:
        result.status = "timeout"
        result.message = f"no plan within the {timeout_s:g} s budget" if timeout_s else "timeout"
        return result
    if res.status == S.MEMOUT:
        result.message = "Fast Downward ran out of memory"
        return result
    line = _error_line(stderr, stdout)
    if exit_code in (31, 33) or "Usage error" in stderr or "Could not find" in stderr:
        what = f"search string {cfg.search!r}" if cfg.search else f"alias {cfg.alias!r}"
        raise PlanningError(f"Fast Downward rejected the {what}: {line}")
    result.message = f"Fast Downward failed (exit code {exit_code}): {line}"
    return result
