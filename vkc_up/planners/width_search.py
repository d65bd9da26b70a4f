"""Width-based search on LAPKT: the paper's Iterated Width Search (``iws``), ``siw`` and ``bfws``.

The paper (Section V-A, after Lipovetzky & Geffner 2014) solves its domains with *Iterated Width
Search*: IW(1), IW(2), ... up to a maximum width, each a breadth-first search that prunes every state
whose novelty exceeds the width (IW(k) keeps a state only if it makes some set of at most k atoms true
for the first time); if none finds a plan, a breadth-first search without width limit runs. That is
``iws`` here, faithfully: LAPKT's ``IW_Planner`` with ``iw_bound = max_width`` runs IW(1) .. IW(max_width)
and stops at the first that solves; if none does, LAPKT's ``BRFS_Planner`` runs (``brfs=false`` skips it).
``siw`` is Serialized IW (IW on one goal atom at a time, LAPKT's ``SIW_Planner``, width cap
``max_width``); ``bfws`` is best-first width search: by default BFWS(1; #g, #r) in this process
(:mod:`vkc_up.planners.novelty_search`, within a budget of generated states), then LAPKT's 1-BFWS, then
BFWS(w, #g) within a memory budget, then k-BFWS with novelty bound ``max_width``, each only if the one
before found no plan (:data:`DUAL_SEARCH`); ``bfws:local=false`` skips the first,
``bfws:search=k-BFWS`` is k-BFWS alone.

The pipeline of :func:`solve`:

1. read the UP problem (UP compilers remove quantifiers / disjunctions if present), ground it by relaxed
   reachability (:mod:`vkc_up.planners.grounding`), compile negations and conditional effects away
   (:mod:`vkc_up.planners.strips`) -- timed as ``time_ground_s``;
2. search (stage 0 of the default ``bfws`` in this process, the rest) in a persistent LAPKT worker
   process (:mod:`vkc_up.planners.lapkt_isolation`): a crash
   becomes an ``error`` row naming the signal, a time limit kills the worker -- ``time_search_s``;
3. map the plan back to the user's problem and check it on that problem
   (:mod:`vkc_up.planners.validate`) -- ``time_validate_s``.

:func:`solve_ground` runs steps 2 and 3 on a task grounded elsewhere (Fast Downward's front end on PDDL
files, :mod:`vkc_up.planners.pddl_files`), with the caller's plan check. A search that stops without a
plan is ``unsolvable`` only when it was complete (``iws`` with its breadth-first fallback) or the goal
is relaxed-unreachable; IW / SIW with a width cap and BFWS are incomplete and report ``not_found``.

With the default ``bfws``, step 2 starts in this process (stage 0 of :data:`DUAL_SEARCH`) and the task
goes to a LAPKT worker only if that stage finds no plan. Otherwise steps 1 and 2 overlap: unless the
task has conditional effects (or ``grounder=fd``), every ground
action is compiled to STRIPS as soon as it is built and handed to the worker in chunks of 64, and the
worker loads them into LAPKT on the other core while this process
grounds the rest. ``time_ground_s`` ends when the last action has been handed over; ``time_search_s`` is
the rest of the wall time until the worker's reply (the remaining loading, LAPKT's set-up and search).
The worker's own loading time, overlapped or not, is ``stats.extra["stages"][0]["lapkt_load_s"]``; the
part of it still queued when grounding ended (counted in ``time_search_s``) is
``stats.extra["load_after_ground_s"]``; and
``stats.extra["cpu_ground_search_s"]`` counts the CPU time of both processes. ``stats.extra["streamed"]``
says which hand-over ran.

Planner strings: ``"iws"``, ``"siw"``, ``"bfws"``, optionally followed by ``:key=value,...`` with the
keys of :class:`WidthSearchOptions` (``"iws:max_width=3"``, ``"iws:brfs=false"``,
``"bfws:search=BFWS-f5"``, ``"siw:grounder=fd"``); a bare number is ``max_width`` (``"iws:3"``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, fields, replace
from typing import Any

from vkc_up.deadline import Deadline, DeadlineExceeded
from vkc_up.errors import PlanningError
from vkc_up.planners.names import DEFAULT_PLANNER, WIDTH_SEARCH_VARIANTS as VARIANTS
from vkc_up.planners.result import PlanResult, PlanStats
from vkc_up.planners.strips import encode_actions

#: The staged BFWS search (the default), each stage run only if the one before found no plan:
#:
#: 0. BFWS(1; #g, #r) of :mod:`vkc_up.planners.novelty_search`, in this process, within
#:    :data:`LOCAL_BUDGET_PER_ACTION` generated states per STRIPS action: its set-up and novelty tables
#:    grow with the task's size, where LAPKT's BFWS set-up grows with atoms x actions (m^4 on the
#:    rearrangements); when it solves, LAPKT is not needed at all;
#: 1. LAPKT's 1-BFWS (states of novelty > 1 pruned): it solves the VKC encoding with fewer nodes than
#:    k-BFWS;
#: 2. LAPKT's BFWS(w, #g), novelty of single atoms, nothing pruned, within :data:`GOALCOUNT_BUDGET_MB`:
#:    the conventional encoding's extra move / reach steps need more than novelty 1 admits, and there
#:    goal counting ranks states far better than k-BFWS's relaxed-plan counts (fewer nodes, shorter
#:    plans); on tasks with few goal atoms (IPC citycar) it is no guide and exhausts any memory, hence
#:    the budget;
#: 3. k-BFWS with novelty bound ``max_width``, the single search this one improves on.
DUAL_SEARCH = "DUAL-goalcount"

#: Memory budget of the goal-count stage of :data:`DUAL_SEARCH`, in MiB: about 7 million search nodes,
#: enough for the conventional rearrangement with 64 objects, and a few seconds on a task where goal
#: counting does not guide the search.
GOALCOUNT_BUDGET_MB = 1024

#: Generated-state budget of stage 0 of :data:`DUAL_SEARCH`, per STRIPS action of the task, and its
#: floor (counts: the task decides where the stage stops). The VKC rearrangements up to m = 256 need at
#: most about two per action; where width 1 does not suffice (the conventional encoding) the stage
#: gives way after a few passes' worth of the actions.
LOCAL_BUDGET_PER_ACTION = 8
LOCAL_BUDGET_MIN = 5_000
LOCAL_SEARCH = "BFWS(1; #g, #r)"

BFWS_SEARCHES = (DUAL_SEARCH, "k-BFWS", "BFWS-f5", "BFWS-goalcount-only", "BFWS-f5-initstate-relevant",
                 "BFWS-f5-landmarks")


@dataclass(frozen=True)
class WidthSearchOptions:
    """Options of the width-search planners.

    Attributes:
        variant: ``iws`` (IW(1..max_width), then BrFS), ``siw`` or ``bfws``. Default ``iws``.
        max_width: the largest width tried (IW / SIW) or the novelty bound (BFWS); at least 1.
            Default 2, as in the paper's recipe. In the :data:`DUAL_SEARCH` of ``bfws`` it bounds the
            last stage (k-BFWS); the first two measure the novelty of single atoms.
        brfs: run the unbounded breadth-first search when IW(1..max_width) fails (``iws`` only).
            Default True.
        search: the BFWS search (``bfws`` only), one of :data:`BFWS_SEARCHES`: :data:`DUAL_SEARCH`
            (default) or one LAPKT BFWS search alone (``k-BFWS``: novelty bound ``max_width``, ...).
        grounder: ``lifted`` (ours, default) or ``fd`` (Fast Downward's translator).
        validate: check the plan (:func:`vkc_up.planners.validate.validate_plan`). Default True.
        memory_limit_mb: address-space cap of the LAPKT worker process; 0 for none. Default 4096.
        match_tree: let LAPKT build its successor-generator match tree. On these tasks (few
            preconditions per action, many actions) it costs more to build than it saves in the
            search, so it is off by default.
        stream: hand the task to the LAPKT worker while grounding it, so that LAPKT loads it on a
            second core (see the module docstring). Default True; False hands it over once grounded
            (for one-core machines). Either way LAPKT gets the same task.
        local: ``bfws`` with :data:`DUAL_SEARCH` only: run its stage 0 (BFWS(1; #g, #r) in this
            process) before the LAPKT stages. Default True; False runs the LAPKT stages alone.
        plan_length_bound: ``bfws`` only: prune every state reached by this many actions or more
            (LAPKT's ``cost_bound`` with unit costs), so that only plans of fewer actions are found;
            0 for no bound. Default 0. The anytime ``bfws`` engine sets it to the length of its last
            plan.
    """

    variant: str = "iws"
    max_width: int = 2
    brfs: bool = True
    search: str = DUAL_SEARCH
    grounder: str = "lifted"
    validate: bool = True
    memory_limit_mb: int = 4096
    match_tree: bool = False
    stream: bool = True
    local: bool = True
    plan_length_bound: int = 0

    def __post_init__(self) -> None:
        if self.variant not in VARIANTS:
            raise PlanningError(
                f"unknown width-search variant {self.variant!r}; expected one of {', '.join(VARIANTS)}"
            )
        if isinstance(self.max_width, bool) or not isinstance(self.max_width, int) or self.max_width < 1:
            raise PlanningError(f"max_width must be a whole number >= 1, got {self.max_width!r}")
        if self.variant == "bfws" and self.max_width > 2:
            raise PlanningError(
                f"bfws supports max_width 1 or 2, got {self.max_width} (LAPKT's BFWS novelty tables "
                "hold tuples of at most 2 atoms; it exits on larger bounds)"
            )
        if self.search not in BFWS_SEARCHES:
            raise PlanningError(
                f"unknown BFWS search {self.search!r}; expected one of {', '.join(BFWS_SEARCHES)}"
            )
        from vkc_up.planners.grounding import GROUNDERS

        if self.grounder not in GROUNDERS:
            raise PlanningError(f"unknown grounder {self.grounder!r}; expected one of {', '.join(GROUNDERS)}")
        if not isinstance(self.memory_limit_mb, int) or self.memory_limit_mb < 0:
            raise PlanningError(f"memory_limit_mb must be a whole number >= 0, got {self.memory_limit_mb!r}")
        bound = self.plan_length_bound
        if isinstance(bound, bool) or not isinstance(bound, int) or bound < 0:
            raise PlanningError(f"plan_length_bound must be a whole number >= 0, got {bound!r}")
        if bound and self.variant != "bfws":
            raise PlanningError(f"plan_length_bound applies to bfws only, not to {self.variant}")


def _coerce(name: str, text: str, where: str):
    kinds = {f.name: f.type for f in fields(WidthSearchOptions)}
    if name not in kinds or name == "variant":
        keys = ", ".join(k for k in kinds if k != "variant")
        raise PlanningError(f"unknown option {name!r} in planner {where!r}; expected one of {keys}")
    kind = kinds[name]
    if kind in (int, "int"):
        try:
            return int(text)
        except ValueError:
            raise PlanningError(f"option {name!r} in planner {where!r} needs a whole number, got {text!r}") from None
    if kind in (bool, "bool"):
        low = text.strip().lower()
        if low in ("1", "true", "yes", "on"):
            return True
        if low in ("0", "false", "no", "off"):
            return False
        raise PlanningError(f"option {name!r} in planner {where!r} needs true/false, got {text!r}")
    return text.strip()


def parse_planner(planner: str) -> WidthSearchOptions:
    """Parse a planner string (see the module docstring) into options.

    Raises:
        PlanningError: unknown variant or option, malformed value, ``max_width`` < 1.
    """
    if not isinstance(planner, str) or not planner.strip():
        raise PlanningError(f"planner must be a non-empty string, got {planner!r}")
    head, _, tail = planner.strip().partition(":")
    head = head.strip().lower()
    if head not in VARIANTS:
        raise PlanningError(f"unknown width-search planner {head!r} in {planner!r}; expected one of {', '.join(VARIANTS)}")
    values: dict[str, Any] = {"variant": head}
    for item in (t for t in tail.split(",") if t.strip()) if tail else ():
        key, eq, value = item.partition("=")
        if not eq:
            if key.strip().lstrip("-").isdigit():
                key, value = "max_width", key
            else:
                raise PlanningError(f"option {item.strip()!r} in planner {planner!r} is not key=value")
        values[key.strip()] = _coerce(key.strip(), value, planner)
    return WidthSearchOptions(**values)


def _check_timeout(timeout_s) -> float | None:
    if timeout_s is None:
        return None
    if isinstance(timeout_s, bool) or not isinstance(timeout_s, (int, float)) or not math.isfinite(timeout_s) \
            or timeout_s <= 0:
        raise PlanningError(f"the time limit must be a finite number of seconds > 0, got {timeout_s!r}")
    return float(timeout_s)


def _stages(options: WidthSearchOptions) -> list[dict]:
    stages = _search_stages(options)
    for stage in stages:
        stage["match_tree"] = options.match_tree
    return stages


def _search_stages(options: WidthSearchOptions) -> list[dict]:
    if options.variant == "iws":
        stages = [{"kind": "iw", "bound": options.max_width}]
        if options.brfs:
            stages.append({"kind": "brfs"})
        return stages
    if options.variant == "siw":
        return [{"kind": "siw", "bound": options.max_width}]
    if options.search == DUAL_SEARCH:
        stages = [{"kind": "bfws", "bound": 1, "search": "1-BFWS"},
                  {"kind": "bfws", "bound": 1, "search": "BFWS-goalcount-only",
                   "memory_budget_mb": GOALCOUNT_BUDGET_MB},
                  {"kind": "bfws", "bound": options.max_width, "search": "k-BFWS"}]
    else:
        stages = [{"kind": "bfws", "bound": options.max_width, "search": options.search}]
    if options.plan_length_bound:
        for stage in stages:
            stage["cost_bound"] = options.plan_length_bound
    return stages


def _plan_string(action_instance) -> str:
    args = " ".join(str(p) for p in action_instance.actual_parameters)
    return f"({action_instance.action.name}{' ' + args if args else ''})"


def solve(problem, planner: str = DEFAULT_PLANNER, *, timeout_s: float | None = None, domain: str = "",
          time_build_s: float = 0.0, options: WidthSearchOptions | None = None) -> PlanResult:
    """Solve a unified-planning problem with a width-search planner on LAPKT.

    Args:
        problem: a classical ``unified_planning.model.Problem``.
        planner: ``iws`` / ``siw`` / ``bfws`` with optional ``:key=value`` options.
        timeout_s: wall-clock limit for grounding + search (None: no limit); the LAPKT worker is killed
            when it is reached and the result has status ``timeout``.
        domain: recorded in the result (``vkc``, ``conventional``, a PDDL domain name).
        time_build_s: time the caller spent building ``problem``, added into ``time_total_s``.
        options: overrides ``planner`` when given (the UP engines pass their parameters this way).

    Returns:
        A :class:`~vkc_up.planners.result.PlanResult`; ``error`` when LAPKT crashed (the message names
        the signal) or the validator rejected the plan.

    Raises:
        PlanningError: unknown planner or option, ``max_width`` < 1, time limit <= 0, a problem feature
            that cannot be compiled away (named in the message).
    """
    opts = options if options is not None else parse_planner(planner)
    timeout = _check_timeout(timeout_s)
    name = planner if options is None else _planner_name(opts)
    domain = domain or getattr(problem, "name", "") or ""
    run = _Run(problem, opts, timeout, name, domain, float(time_build_s))
    try:
        return run.run()
    finally:
        run.release()


@dataclass(frozen=True)
class GroundSource:
    """A task grounded elsewhere (Fast Downward's front end on PDDL files) and how to finish its plans.

    Attributes:
        task: the ground task; conditional effects are compiled as for UP problems.
        plan_strings: the PDDL strings of a plan given as its ground actions (drops helper actions).
        check: checks a plan (PDDL strings) on an independent parse; returns the seconds it took and
            raises :class:`PlanningError` naming the failing step.
        time_ground_s: the seconds the caller spent grounding, counted into ``time_ground_s``.
    """

    task: Any
    plan_strings: Any
    check: Any
    time_ground_s: float = 0.0


def solve_ground(source: GroundSource, planner: str, *, timeout_s: float | None = None, domain: str = "",
                 time_build_s: float = 0.0) -> PlanResult:
    """:func:`solve` on a task grounded elsewhere (see :class:`GroundSource`); ``up_plan`` stays None."""
    opts = parse_planner(planner)
    if not opts.validate:
        source = replace(source, check=lambda plan: 0.0)
    run = _Run(None, opts, _check_timeout(timeout_s), planner, domain, float(time_build_s), source)
    try:
        return run.run()
    finally:
        run.release()


def worker_options(opts: WidthSearchOptions):
    """The :class:`~vkc_up.planners.lapkt_isolation.WorkerOptions` a solve with ``opts`` runs in."""
    from vkc_up.planners.lapkt_isolation import WorkerOptions

    return WorkerOptions(memory_limit_mb=opts.memory_limit_mb)


def prestart(planner: str) -> None:
    """Start the LAPKT worker that a later :func:`solve` with ``planner`` takes, so that it boots
    while the caller builds its problem. A planner string that does not parse starts nothing (the
    solve reports it)."""
    from vkc_up.planners.lapkt_isolation import POOL

    try:
        opts = parse_planner(planner)
    except PlanningError:
        return
    if not _local_first(opts):  # otherwise the worker is needed only when stage 0 fails
        POOL.prestart(worker_options(opts))


def _local_first(opts: WidthSearchOptions) -> bool:
    """Whether a solve with ``opts`` starts with stage 0 of :data:`DUAL_SEARCH`, in this process."""
    return opts.variant == "bfws" and opts.search == DUAL_SEARCH and opts.local and not opts.plan_length_bound


class _Run:
    """One :func:`solve`: the LAPKT worker held, the statistics, and the pipeline's steps.

    The task goes to the worker while it is being grounded: the worker loads the first actions into
    LAPKT (on the other core) while this process builds the next ones. The worker is taken first, so
    that a new one boots (imports lapkt) while this process grounds the task; it is replaced by a
    fresh one when its static scratch sets are too small for the task, or after a crash.
    """

    def __init__(self, problem, opts: WidthSearchOptions, timeout: float | None, name: str, domain: str,
                 time_build_s: float, source: GroundSource | None = None) -> None:
        from vkc_up.planners.lapkt_isolation import POOL, StreamedTask

        self.problem, self.opts, self.timeout, self.name, self.domain = problem, opts, timeout, name, domain
        self.source = source
        self.stats = PlanStats(time_build_s=time_build_s)
        self.worker_cpu = 0.0
        self.c0 = time.process_time()  # CPU seconds of this process and of the LAPKT worker
        self.t0 = time.perf_counter()
        self.t_grounded: float | None = None  # when this process's grounding ended
        self.worker_options = worker_options(opts)
        self.handover = StreamedTask(_stages(opts))
        self.kinds = [stage["kind"] for stage in _stages(opts)]
        self.deadline = Deadline(timeout, start=self.t0)
        self.local_stage: dict | None = None
        self.local_first = _local_first(opts)
        # with stage 0 first, a worker is taken only when the LAPKT stages run (search)
        self.held = [] if self.local_first else [POOL.acquire(self.worker_options)]
        self.fresh = bool(self.held) and self.held[0].requests == 0
        if self.held:
            self.handover.attach(self.held[0])

    def release(self) -> None:
        from vkc_up.planners.lapkt_isolation import POOL

        for worker in self.held:
            POOL.release(worker)

    def finish(self, status: str, message: str = "", plan=None, up_plan=None) -> PlanResult:
        stats = self.stats
        if status == "timeout" and self.t_grounded is not None:
            # the limit covers the whole call: what followed grounding is the search's
            stats.time_search_s = max(stats.time_search_s, time.perf_counter() - self.t_grounded)
        stats.time_total_s = stats.time_build_s + stats.time_ground_s + stats.time_search_s
        if "cpu_ground_search_s" not in stats.extra:
            stats.extra["cpu_ground_search_s"] = time.process_time() - self.c0 + self.worker_cpu
        return PlanResult(status, self.name, self.domain, plan or [], stats, message, up_plan)

    def _fresh_worker(self) -> None:
        """Replace the held worker by a fresh one (it boots while grounding goes on); replays the task."""
        from vkc_up.planners.lapkt_isolation import POOL

        self.held[0].close()
        self.held[0] = POOL.acquire_fresh(self.worker_options)
        self.fresh = True
        self.handover.attach(self.held[0])

    def push(self, message: dict) -> None:
        self.deadline.check("grounding")  # between chunks, so the worker only ever gets whole frames
        if message["cmd"] == "atoms" and self.held and not self.held[0].fits(self.kinds, len(message["atoms"]), 0):
            self._fresh_worker()  # LAPKT's static scratch sets in this worker are too small for the atoms
        self.handover.push(message)

    def run(self) -> PlanResult:
        try:
            lifted, ground_task, strips = self.ground()
        except DeadlineExceeded as err:  # the worker holds a partial task: discard it
            for worker in self.held:
                worker.close()
            self.held.clear()
            self.stats.time_ground_s = time.perf_counter() - self.t0
            return self.finish("timeout", str(err))
        stats, timeout = self.stats, self.timeout
        if timeout is not None and stats.time_ground_s >= timeout:
            self.handover.abort()
            return self.finish("timeout", f"time limit of {timeout:g} s reached while grounding")
        if not ground_task.goal_reachable:
            return self._nothing_to_search("unsolvable", "the goal is unreachable even in the delete relaxation")
        if strips.goal_holds_initially():
            self.handover.abort()
            stats.nodes_generated = stats.nodes_expanded = stats.width = 0
            return self.finish_plan(lifted, ground_task, [], "")
        if not strips.actions:
            return self._nothing_to_search("unsolvable", "no action is applicable (relaxed reachability)")
        try:
            steps = self.search_local(strips)
        except DeadlineExceeded as err:
            return self.finish("timeout", str(err))
        if steps is not None:
            return self.finish_plan(lifted, ground_task, steps, "")
        if self.local_first:
            t_hand = time.perf_counter()
            try:
                self.hand_over(ground_task, strips)
            except DeadlineExceeded as err:
                return self.finish("timeout", str(err))  # which counts all that followed grounding
            stats.time_search_s += time.perf_counter() - t_hand  # it follows stage 0, as its search does
        reply = self.search(strips)
        if isinstance(reply, PlanResult):
            return reply
        steps = self.read_reply(reply, strips)
        if isinstance(steps, PlanResult):
            return steps
        return self.finish_plan(lifted, ground_task, steps, "")

    def _nothing_to_search(self, status: str, message: str) -> PlanResult:
        self.handover.abort()
        self.stats.nodes_generated = self.stats.nodes_expanded = 0
        return self.finish(status, message)

    def ground(self):
        """Read, ground and compile the task to STRIPS, handing it to the worker (timed as grounding)."""
        import gc

        from vkc_up.planners.grounding import ground
        from vkc_up.planners.strips import StripsStream, compile_strips

        opts, stats = self.opts, self.stats
        # with stage 0 first, the task goes to LAPKT only if that stage fails (see hand_over); the
        # stream then only compiles while grounding
        # deadline: a compile-only stream checks between chunks, as push does for a streamed one
        grounding = (lambda: self.deadline.check("grounding")) if self.timeout is not None else None
        sink = StripsStream(None if self.local_first else self.push, check=grounding) if opts.stream else None
        gc_was_enabled = gc.isenabled()
        gc.disable()  # grounding allocates ~10^5 small tuples and no cycles: the collector only costs
        try:
            if self.source is not None:
                lifted, ground_task = None, self.source.task
            else:
                lifted, ground_task = ground(self.problem, opts.grounder, sink=sink)
            streamed = sink is not None and sink.started and not self.local_first
            if sink is not None and sink.started:
                strips = sink.finish()
            else:  # conditional effects or the fd grounder: compile the finished task
                strips = compile_strips(ground_task)
            if not streamed and not self.local_first:
                self.hand_over(ground_task, strips)
        finally:
            if gc_was_enabled:
                gc.enable()
        self.t_grounded = time.perf_counter()
        stats.time_ground_s = self.t_grounded - self.t0 + (self.source.time_ground_s if self.source else 0.0)
        stats.extra["cpu_ground_s"] = time.process_time() - self.c0  # this process only
        stats.extra.update({"ground_actions": len(ground_task.actions), "strips_actions": len(strips.actions),
                            "atoms": len(strips.atoms), "streamed": streamed,
                            "grounder": ground_task.stats.get("grounder", opts.grounder)})
        return lifted, ground_task, strips

    def search_local(self, strips) -> list[int] | None:
        """Stage 0 of :data:`DUAL_SEARCH` (see there), in this process: the plan as ground-action
        indices, or None (the LAPKT stages follow; the worker has been loading the task meanwhile)."""
        stats = self.stats
        if not self.local_first:
            return None
        import gc

        from vkc_up.planners.novelty_search import search

        t0 = time.perf_counter()
        budget = max(LOCAL_BUDGET_MIN, LOCAL_BUDGET_PER_ACTION * len(strips.actions))
        gc_was_enabled = gc.isenabled()
        gc.disable()  # the search allocates states and tuples by the thousand and no cycles
        try:
            found = search(strips.actions, strips.init, strips.goal, budget,
                           check=lambda: self.deadline.check("the bfws search"))
        finally:
            if gc_was_enabled:
                gc.enable()
            stats.time_search_s = time.perf_counter() - t0  # a timeout result counts the stage too
        elapsed = stats.time_search_s
        self.local_stage = {"kind": "local", "bound": 1, "search": LOCAL_SEARCH, "solved": found.plan is not None,
                            "over_budget": not found.exhausted and found.plan is None,
                            "generated": found.generated, "expanded": found.expanded, "local_search_s": elapsed}
        stats.nodes_generated, stats.nodes_expanded = found.generated, found.expanded
        stats.extra["stages"] = [self.local_stage]
        if found.plan is None:
            return None
        stats.extra["solved_by"] = "local"
        stats.extra["search_plan_length"] = len(found.plan)
        return [strips.action_origin[i] for i in found.plan]

    def hand_over(self, ground_task, strips) -> None:
        """Send the whole compiled task to the worker (when it was not streamed while grounding)."""
        if ground_task.goal_reachable and strips.actions and not strips.goal_holds_initially():
            self.push({"cmd": "atoms", "atoms": strips.atoms})
            chunk = 1024
            for i in range(0, len(strips.actions), chunk):
                self.push({"cmd": "actions", "flat": encode_actions(strips.actions[i:i + chunk])})

    def search(self, strips):
        """Run the search stages in the worker: its reply, or the timeout / error result."""
        from vkc_up.planners.lapkt_isolation import POOL, LapktCrashed, LapktTimeout

        stats, timeout, opts = self.stats, self.timeout, self.opts
        t1 = time.perf_counter() - stats.time_search_s  # stage 0's time counts into the search
        fits = not self.held or self.held[0].fits(self.kinds, len(strips.atoms), len(strips.actions))
        if not self.held:  # stage 0 ran first: take a worker now
            self.held.append(POOL.acquire(self.worker_options))
            self.fresh = self.held[0].requests == 0
            fits = self.held[0].fits(self.kinds, len(strips.atoms), len(strips.actions))
            if fits:
                self.handover.attach(self.held[0])  # sends the whole task
        if not fits:
            self._fresh_worker()  # too many atoms / actions for its static scratch sets (see LapktWorker.fits)
        crashes: list[str] = []
        timed_out = f"time limit of {timeout:g} s reached during the {opts.variant} search" if timeout else ""
        # LAPKT occasionally corrupts its heap (glibc aborts with 'munmap_chunk(): invalid pointer'
        # in a later solve of the same worker), so a crash in a reused worker is retried once in a
        # fresh one; a crash in a fresh worker is the input's fault and becomes an error row.
        while True:
            remaining = None if timeout is None else timeout - (time.perf_counter() - self.t0)
            if remaining is not None and remaining <= 0:
                stats.time_search_s = time.perf_counter() - t1
                return self.finish("timeout", timed_out)
            if not self.held:
                self.held.append(POOL.acquire(self.worker_options))
                self.fresh = self.held[0].requests == 0
                self.handover.attach(self.held[0])  # replays the whole task
            try:
                reply = self.handover.finish(strips.init, strips.goal, remaining)
                break
            except LapktTimeout:
                stats.time_search_s = time.perf_counter() - t1
                return self.finish("timeout", timed_out)
            except LapktCrashed as exc:
                self.held.clear()  # the dead worker is discarded (already killed and cleaned up)
                crashes.append(str(exc))
                if self.fresh or len(crashes) > 1:
                    stats.time_search_s = time.perf_counter() - t1
                    stats.extra["crashes"] = crashes
                    return self.finish("error", str(exc))
        if crashes:
            stats.extra["crashes"] = crashes  # recovered in a fresh worker
        stats.time_search_s = time.perf_counter() - t1
        if reply.get("ok") and self.held:
            self.held[0].note_solved(self.kinds, len(strips.atoms), len(strips.actions))
        clock = reply.get("clock")
        if clock and not crashes:  # the worker's loading still queued when grounding ended
            stats.extra["load_after_ground_s"] = max(0.0, clock["end_received"] - t1)
        return reply

    def read_reply(self, reply: dict, strips):
        """The worker's statistics into :attr:`stats`; the plan as ground-action indices, or a result."""
        stats, opts = self.stats, self.opts
        if not reply.get("ok"):
            return self.finish("error", f"LAPKT failed: {reply.get('error')}")
        stages = reply["stages"]
        local = [self.local_stage] if self.local_stage else []
        self.worker_cpu = sum(st.get("cpu_s", 0.0) for st in stages)
        stats.nodes_generated = int(sum(s["stats"].get("generated", 0) for s in stages)) + \
            sum(s["generated"] for s in local)
        stats.nodes_expanded = int(sum(s["stats"].get("expanded", 0) for s in stages)) + \
            sum(s["expanded"] for s in local)
        stats.extra["stages"] = local + [
            {"kind": s["kind"], "bound": s.get("bound"), "search": s.get("search"), "solved": s["solved"],
             "over_budget": s.get("over_budget", False),
             "generated": int(s["stats"].get("generated", 0)), "expanded": int(s["stats"].get("expanded", 0)),
             "lapkt_search_s": s["stats"].get("lapkt_time"), "lapkt_load_s": s["time_load_s"],
             "lapkt_setup_solve_s": s["time_solve_s"], "cpu_s": s.get("cpu_s"), "cpu_load_s": s.get("cpu_load_s")}
            for s in stages
        ]
        last = stages[-1]
        if not last["solved"]:
            if opts.variant == "iws" and opts.brfs:
                return self.finish("unsolvable", "breadth-first search exhausted the state space")
            return self.finish("not_found", f"{_search_label(opts)} found no plan "
                                            f"(an incomplete search: the task may still be solvable)")
        if last["kind"] == "iw":
            stats.width = int(last["stats"].get("width", opts.max_width))
        elif last["kind"] == "siw":
            stats.width = int(last["stats"].get("max_ef_width", opts.max_width))
        stats.extra["solved_by"] = last["kind"]
        stats.extra["search_plan_length"] = len(last["plan"])  # before compilers' actions are mapped away
        try:
            return [strips.action_origin[int(sig[1:])] for sig in last["plan"]]
        except (ValueError, IndexError):
            return self.finish("error", f"LAPKT returned a plan with unknown actions: {last['plan'][:3]}")

    def finish_plan(self, lifted, ground_task, steps: list[int], message: str) -> PlanResult:
        """Map the ground-action indices back to the user's problem, validate, and finish."""
        stats = self.stats
        stats.extra["cpu_ground_search_s"] = time.process_time() - self.c0 + self.worker_cpu
        if self.source is not None:
            plan = self.source.plan_strings([ground_task.actions[gi] for gi in steps])
            stats.plan_length = len(plan)
            try:
                stats.time_validate_s = self.source.check(plan)
            except PlanningError as exc:
                return self.finish("error", f"the plan fails the independent check: {exc}", plan)
            return self.finish("solved", message, plan)
        up_plan = plan_in_original(lifted, [ground_task.actions[gi] for gi in steps])
        plan = [_plan_string(ai) for ai in up_plan.actions]
        stats.plan_length = len(plan)
        if self.opts.validate:
            from vkc_up.planners.validate import validate_plan

            try:
                stats.time_validate_s = validate_plan(self.problem, up_plan)
            except PlanningError as exc:
                return self.finish("error", str(exc), plan, up_plan)
        return self.finish("solved", message, plan, up_plan)


def plan_in_original(lifted, ground_actions) -> Any:
    """The ground actions (of the compiled problem ``lifted`` read) as a ``SequentialPlan`` of the
    problem the user gave."""
    from unified_planning.plans import ActionInstance, SequentialPlan

    env = lifted.problem.environment
    instances = []
    for g in ground_actions:
        schema = lifted.schemas[g.schema]
        params = [env.expression_manager.ObjectExp(lifted.objects[a]) for a in g.args]
        instances.append(ActionInstance(schema.up_action, params))
    return lifted.to_original(SequentialPlan(instances, env))


def _search_label(opts: WidthSearchOptions) -> str:
    """How a not-found message names the search: the variant and the bound or search it ran."""
    if opts.variant == "bfws" and opts.search == DUAL_SEARCH:
        return (f"bfws ({DUAL_SEARCH}: {LOCAL_SEARCH}, 1-BFWS, BFWS(w, #g), k-BFWS with "
                f"max_width={opts.max_width})")
    if opts.variant == "bfws":
        return f"bfws ({opts.search}) with max_width={opts.max_width}"
    return f"{opts.variant} with max_width={opts.max_width}"


def _planner_name(opts: WidthSearchOptions) -> str:
    default = replace(WidthSearchOptions(), variant=opts.variant)
    changed = [f"{f.name}={getattr(opts, f.name)}" for f in fields(opts)
               if f.name != "variant" and getattr(opts, f.name) != getattr(default, f.name)]
    return opts.variant + (":" + ",".join(changed) if changed else "")
