"""unified-planning engines for the LAPKT width-search planners: ``iws``, ``siw``, ``bfws``.

Importing :mod:`vkc_up` registers them with UP's factory (by name, without importing this module or
UP; see :mod:`vkc_up.planners.up_registration`), so any UP user can write::

    import vkc_up
    from unified_planning.shortcuts import OneshotPlanner

    with OneshotPlanner(name="iws", params={"max_width": 2}) as planner:
        result = planner.solve(problem, timeout=10.0)

``params`` are the fields of :class:`~vkc_up.planners.width_search.WidthSearchOptions` except
``variant`` (``max_width``, ``brfs``, ``search``, ``grounder``, ``validate``, ``memory_limit_mb``,
``match_tree``, ``stream``, ``plan_length_bound``). The result's ``metrics`` carry the shared statistics
(times, nodes, width) as strings. ``bfws`` is also an ``AnytimePlanner`` (successively shorter plans).

What the engines accept (:meth:`_WidthSearchEngine.supported_kind`) is what the compilation chain
brings to STRIPS: UP's object-fluent, quantifier and disjunction removers, then our grounder (Boolean fluents,
(in)equalities of objects, negative and conditional conditions) and :mod:`vkc_up.planners.strips`.
A failure inside ``solve()`` is an ``INTERNAL_ERROR`` result with a log message, never an exception.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import IO, Callable, Iterator, Optional

import unified_planning as up
from unified_planning.engines import Credits, Engine, PlanGenerationResult, PlanGenerationResultStatus
from unified_planning.engines.results import LogLevel, LogMessage
from unified_planning.engines.mixins.anytime_planner import AnytimeGuarantee, AnytimePlannerMixin
from unified_planning.engines.mixins.oneshot_planner import OneshotPlannerMixin, OptimalityGuarantee
from unified_planning.model import ProblemKind

from vkc_up.errors import PlanningError
from vkc_up.planners.up_registration import ENGINES, add_to_factory
from vkc_up.planners.width_search import WidthSearchOptions, solve

__all__ = ["BFWSEngine", "ENGINES", "IWSEngine", "SIWEngine", "register"]

_CREDITS = Credits(
    "LAPKT width search (vkc_up)",
    "Nir Lipovetzky, Miquel Ramirez, Anubhav Singh and contributors (LAPKT); vkc_up (integration)",
    "",
    "https://github.com/LAPKT-dev/LAPKT-public",
    "MIT (LAPKT)",
    "Iterated, serialized and best-first width search on LAPKT, grounded by relaxed reachability.",
    "Iterated Width Search (Lipovetzky & Geffner 2014) and its relatives, run in an isolated worker.",
)


class _WidthSearchEngine(Engine, OneshotPlannerMixin):
    """Base class: a width-search variant as a UP one-shot planner."""

    VARIANT = "iws"

    def __init__(self, **params) -> None:
        Engine.__init__(self)
        OneshotPlannerMixin.__init__(self)
        if "variant" in params:
            raise PlanningError(f"the {self.VARIANT} engine does not take a 'variant' parameter")
        known = {f for f in WidthSearchOptions.__dataclass_fields__ if f != "variant"}
        unknown = sorted(set(params) - known)
        if unknown:
            raise PlanningError(
                f"unknown parameter(s) {', '.join(unknown)} for the {self.VARIANT} engine; "
                f"expected some of {', '.join(sorted(known))}"
            )
        self._options = WidthSearchOptions(variant=self.VARIANT, **params)

    @property
    def name(self) -> str:
        return self.VARIANT

    @staticmethod
    def get_credits(**kwargs) -> Optional[Credits]:
        return _CREDITS

    @staticmethod
    def supported_kind() -> ProblemKind:
        """Exactly what the compilation chain brings to STRIPS (``test_up_conformance`` holds it to that).

        Object-valued fluents go through ``up_usertype_fluents_remover``, quantified conditions and
        ``forall`` effects through ``up_quantifiers_remover``, disjunctions (also implications) through
        ``up_disjunctive_conditions_remover``; equalities, negative conditions and conditional effects
        are read by the grounder. Not claimed: numeric fluents, assignments of fluent values,
        action costs (the search does not minimise them), durative actions, state invariants and
        trajectory constraints.
        """
        kind = ProblemKind(version=2)
        kind.set_problem_class("ACTION_BASED")
        kind.set_typing("FLAT_TYPING")
        kind.set_typing("HIERARCHICAL_TYPING")
        for feature in ("NEGATIVE_CONDITIONS", "DISJUNCTIVE_CONDITIONS", "EQUALITIES",
                        "EXISTENTIAL_CONDITIONS", "UNIVERSAL_CONDITIONS"):
            kind.set_conditions_kind(feature)
        kind.set_effects_kind("CONDITIONAL_EFFECTS")
        kind.set_effects_kind("FORALL_EFFECTS")
        kind.set_fluents_type("OBJECT_FLUENTS")
        kind.set_quality_metrics("PLAN_LENGTH")
        return kind

    @staticmethod
    def supports(problem_kind: ProblemKind) -> bool:
        return problem_kind <= _WidthSearchEngine.supported_kind()

    @staticmethod
    def satisfies(optimality_guarantee: OptimalityGuarantee) -> bool:
        return optimality_guarantee == OptimalityGuarantee.SATISFICING

    def _solve(
        self,
        problem: "up.model.AbstractProblem",
        heuristic: Optional[Callable[["up.model.state.State"], Optional[float]]] = None,
        timeout: Optional[float] = None,
        output_stream: Optional[IO[str]] = None,
    ) -> PlanGenerationResult:
        return self._result(problem, self._options, timeout, output_stream)[0]

    def _result(self, problem, options: WidthSearchOptions, timeout: Optional[float],
                output_stream: Optional[IO[str]]) -> tuple[PlanGenerationResult, Optional[int]]:
        """One solve as UP's result, and the length of the plan LAPKT found (None: no plan)."""
        try:
            result = solve(problem, self.VARIANT, timeout_s=timeout, options=options)
        except Exception as exc:  # noqa: BLE001 - a UP engine reports its failures as a result
            # UP's engines never raise from solve() on a problem they support: the failure becomes an
            # INTERNAL_ERROR result whose log names it, like a crash of the LAPKT worker does below.
            message = f"{self.name} failed: {type(exc).__name__}: {exc}"
            if output_stream is not None:
                output_stream.write(message + "\n")
            return PlanGenerationResult(PlanGenerationResultStatus.INTERNAL_ERROR, None, self.name,
                                        log_messages=[LogMessage(LogLevel.ERROR, message)]), None
        logs = []
        if result.message:
            logs.append(LogMessage(LogLevel.ERROR if result.status == "error" else LogLevel.INFO,
                                   result.message))
        if output_stream is not None and result.message:
            output_stream.write(result.message + "\n")
        up_result = PlanGenerationResult(self._status(result), result.up_plan if result.solved else None,
                                         self.name, metrics=_metrics(result.stats), log_messages=logs or None)
        return up_result, result.stats.extra.get("search_plan_length") if result.solved else None

    def _status(self, result) -> PlanGenerationResultStatus:
        """UP's status for a :class:`~vkc_up.planners.result.PlanResult` of this engine.

        ``unsolvable`` is proven (the search was complete -- IW then breadth-first search -- or the
        goal is not even relaxed-reachable); ``not_found`` is an incomplete search that found none.
        """
        if result.status == "solved":
            return PlanGenerationResultStatus.SOLVED_SATISFICING
        if result.status == "timeout":
            return PlanGenerationResultStatus.TIMEOUT
        if result.status == "unsolvable":
            return PlanGenerationResultStatus.UNSOLVABLE_PROVEN
        if result.status == "not_found":
            return PlanGenerationResultStatus.UNSOLVABLE_INCOMPLETELY
        return PlanGenerationResultStatus.INTERNAL_ERROR


def _metrics(s) -> dict[str, str]:
    """The shared statistics as UP's string-valued metrics."""
    return {
        "time_total_s": f"{s.time_total_s:.6f}",
        "time_ground_s": f"{s.time_ground_s:.6f}",
        "time_search_s": f"{s.time_search_s:.6f}",
        "time_validate_s": f"{s.time_validate_s:.6f}",
        "nodes_generated": str(s.nodes_generated),
        "nodes_expanded": str(s.nodes_expanded),
        "width": str(s.width),
        "plan_length": str(s.plan_length),
    }


class IWSEngine(_WidthSearchEngine):
    """Iterated Width Search, the paper's recipe: IW(1) .. IW(max_width), then breadth-first search."""

    VARIANT = "iws"


class SIWEngine(_WidthSearchEngine):
    """Serialized Iterated Width: IW on one goal atom at a time."""

    VARIANT = "siw"


class BFWSEngine(_WidthSearchEngine, AnytimePlannerMixin):
    """Best-First Width Search (by default 1-BFWS, then BFWS(w, #g), then k-BFWS); also an anytime planner.

    As an anytime planner it solves the problem, then again with every state reached by as many
    actions as the last plan pruned (LAPKT's ``cost_bound`` with unit costs), and yields each plan
    found: each is strictly shorter than the one before. It stops when a bounded search finds none,
    the plan is empty, or the time is up. Only increasing quality is guaranteed, not optimality: the
    engines count a ``bfws`` search that finds nothing as incomplete, so the last plan is not claimed
    to be the shortest. Each round grounds the problem again and runs a new search.
    """

    VARIANT = "bfws"

    def __init__(self, **params) -> None:
        _WidthSearchEngine.__init__(self, **params)
        AnytimePlannerMixin.__init__(self)

    @staticmethod
    def ensures(anytime_guarantee: AnytimeGuarantee) -> bool:
        return anytime_guarantee == AnytimeGuarantee.INCREASING_QUALITY

    def _get_solutions(
        self,
        problem: "up.model.AbstractProblem",
        timeout: Optional[float] = None,
        output_stream: Optional[IO[str]] = None,
    ) -> Iterator[PlanGenerationResult]:
        deadline = None if timeout is None else time.monotonic() + timeout
        options = self._options
        while True:
            remaining = None if deadline is None else deadline - time.monotonic()
            if remaining is not None and remaining <= 0:
                return
            result, length = self._result(problem, options, remaining, output_stream)
            if result.status != PlanGenerationResultStatus.SOLVED_SATISFICING:
                if result.status == PlanGenerationResultStatus.INTERNAL_ERROR:
                    yield result
                return
            yield PlanGenerationResult(PlanGenerationResultStatus.INTERMEDIATE, result.plan, self.name,
                                       metrics=result.metrics, log_messages=result.log_messages)
            if not length:
                return  # the empty plan: nothing is shorter
            options = replace(options, plan_length_bound=length)


def register(environment=None) -> None:
    """Register the engines with the factory of ``environment`` (default UP's global one); idempotent.

    ``import vkc_up`` already makes them part of every factory (:mod:`vkc_up.planners.up_registration`);
    this is for an environment constructed before that.
    """
    from unified_planning.environment import get_environment

    add_to_factory((environment or get_environment()).factory)
