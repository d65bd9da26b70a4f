"""vkc_up: mobile-manipulation task and motion planning on the virtual kinematic chain.

The public API is re-exported here. Importing :mod:`vkc_up` registers its unified-planning engines
(``iws``, ``siw``, ``bfws`` on LAPKT) with UP's factory so that ``OneshotPlanner(name="iws")`` works.
Heavy back-ends (PyBullet, OMPL, TOPPRA, Ruckig) are imported only by the modules that need them.
"""

from vkc_up.errors import (
    KinematicsError,
    MotionError,
    PlanningError,
    TaskSpecError,
    TimingError,
    UrdfError,
    VkcError,
)
from vkc_up.planners.result import PlanResult, PlanStats
from vkc_up.domains import build_problem, get_task
from vkc_up.planners.dispatch import DEFAULT_PLANNER, solve
from vkc_up.scene import TaskSpec, load_task
from vkc_up.tasks import plan
from vkc_up.pipeline import PipelineOptions, TaskRun, run_task

__version__ = "0.1.0"

__all__ = [
    "DEFAULT_PLANNER",
    "PipelineOptions",
    "TaskRun",
    "TaskSpec",
    "build_problem",
    "get_task",
    "load_task",
    "plan",
    "run_task",
    "solve",
    "KinematicsError",
    "MotionError",
    "PlanResult",
    "PlanStats",
    "PlanningError",
    "TaskSpecError",
    "TimingError",
    "UrdfError",
    "VkcError",
    "__version__",
]


def _register_engines() -> None:
    """Register the LAPKT width-search engines (iws, siw, bfws) with unified-planning's factory."""
    from vkc_up.planners.lapkt_engine import register

    register()


_register_engines()
