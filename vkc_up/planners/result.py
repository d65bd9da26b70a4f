"""The result schema shared by every task planner of vkc_up (Fast Downward presets, LAPKT width search).

One :class:`PlanResult` per solve. ``to_dict()`` gives the JSON object the CLI prints with ``--json``::

    {"status": "solved", "planner": "fd:lazy-gbfs-ff", "domain": "vkc",
     "plan": ["(pick-vkc ball_3 table_5 vkc)", ...],
     "stats": {"plan_length": 18, "nodes_generated": 726, "nodes_expanded": 40,
               "time_total_s": ..., "time_build_s": ..., "time_ground_s": ...,
               "time_search_s": ..., "time_validate_s": ..., "width": null},
     "message": ""}

``time_total_s`` = build + ground + search, measured inside the process (interpreter start-up is not
counted); validation is timed apart in ``time_validate_s``.

Statuses (:data:`STATUSES`) say only what the planner established:

- ``solved``: a plan, checked by a validator (for PDDL files, on an independent parse);
- ``unsolvable``: no plan exists, proven — by a complete search (Fast Downward's, or ``iws`` with its
  breadth-first fallback exhausting the state space) or because the goal is unreachable even in the
  delete relaxation;
- ``not_found``: an incomplete search (IW or SIW with a width cap, BFWS with a novelty bound, Fast
  Downward's incomplete configurations) stopped without a plan; the task may still be solvable, and
  ``message`` says which search gave up;
- ``timeout``: the time budget ran out;
- ``error``: the planner failed (crash, out of memory) or its plan failed the check; ``message`` says why.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from typing import Any

STATUSES = ("solved", "unsolvable", "not_found", "timeout", "error")


@dataclass
class PlanStats:
    """Numbers of one solve. ``None`` where a planner does not report a quantity."""

    plan_length: int | None = None
    nodes_generated: int | None = None
    nodes_expanded: int | None = None
    time_total_s: float = 0.0
    time_build_s: float = 0.0
    time_ground_s: float = 0.0
    time_search_s: float = 0.0
    time_validate_s: float = 0.0
    width: int | None = None
    extra: dict[str, Any] = field(default_factory=dict)


@dataclass
class PlanResult:
    """Outcome of one task-planning run.

    Attributes:
        status: one of :data:`STATUSES` (see the module docstring).
        planner: the planner as the user named it (``fd:lama-first``, ``iws``, ...).
        domain: ``vkc``, ``conventional`` or the PDDL domain name for user files.
        plan: the actions as PDDL strings, e.g. ``"(pick-vkc ball_3 table_5 vkc)"``.
        stats: timings and search statistics.
        message: a one-line reason when the status is not ``solved``.
        up_plan: the unified-planning plan object (not serialised).
    """

    status: str
    planner: str
    domain: str
    plan: list[str] = field(default_factory=list)
    stats: PlanStats = field(default_factory=PlanStats)
    message: str = ""
    up_plan: Any = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"unknown plan status {self.status!r}; expected one of {STATUSES}")

    @property
    def solved(self) -> bool:
        return self.status == "solved"

    def to_dict(self) -> dict[str, Any]:
        return {
            "status": self.status,
            "planner": self.planner,
            "domain": self.domain,
            "plan": list(self.plan),
            "stats": asdict(self.stats),
            "message": self.message,
        }

    def to_json(self, **kwargs: Any) -> str:
        return json.dumps(self.to_dict(), **kwargs)
