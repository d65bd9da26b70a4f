"""vkc_up: mobile-manipulation task and motion planning on the virtual kinematic chain.

The public API is re-exported here and imported on first use (module ``__getattr__``): ``import vkc_up``
stays cheap for the ``vkc-up`` command line and for users of one part, while ``vkc_up.plan``,
``from vkc_up import run_task`` and ``dir(vkc_up)`` work as if everything were imported eagerly.
Heavy back-ends (unified-planning, PyBullet, OMPL, TOPPRA, Ruckig) are imported only by the modules
that need them.

Importing :mod:`vkc_up` registers its unified-planning engines (``iws``, ``siw``, ``bfws`` on LAPKT)
with UP's factory so that ``OneshotPlanner(name="iws")`` works; the registration is by name and
imports neither UP nor the engines (see :mod:`vkc_up.planners.up_registration`).
"""

from __future__ import annotations

from vkc_up.lazy import lazy_attributes

from vkc_up.errors import (
    KinematicsError,
    MotionError,
    PlanningError,
    TaskSpecError,
    TimingError,
    UrdfError,
    VkcError,
)
from vkc_up.planners.up_registration import install as _install_engine_registration

__version__ = "0.1.0"

#: public name -> the module that defines it (imported when the name is first used)
_LAZY = {
    "PlanResult": "vkc_up.planners.result",
    "PlanStats": "vkc_up.planners.result",
    "build_problem": "vkc_up.domains",
    "get_task": "vkc_up.scene.generators",
    "DEFAULT_PLANNER": "vkc_up.planners.names",
    "solve": "vkc_up.planners.dispatch",
    "TaskSpec": "vkc_up.scene",
    "load_task": "vkc_up.scene",
    "plan": "vkc_up.tasks",
    "PipelineOptions": "vkc_up.pipeline",
    "TaskRun": "vkc_up.pipeline",
    "run_task": "vkc_up.pipeline",
}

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

__getattr__, __dir__ = lazy_attributes(__name__, _LAZY, __all__)

_install_engine_registration()
