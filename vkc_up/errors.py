"""Typed errors of vkc_up.

Every error a user can cause derives from :class:`VkcError`; its message says what was wrong and
where (file, link, joint, action, object). The CLI prints ``str(err)`` on one line and exits non-zero.
"""


class VkcError(Exception):
    """Base class of every error vkc_up raises on purpose."""


class TaskSpecError(VkcError):
    """A task or scene specification is malformed or inconsistent."""


class UrdfError(VkcError):
    """A URDF file or model is malformed, incomplete or unsupported."""


class KinematicsError(VkcError):
    """A kinematic operation (inversion, attach, detach, FK, export) cannot be performed."""


class PlanningError(VkcError):
    """A task planner was misconfigured or failed in a way that is not a plain 'unsolvable'."""


class MotionError(VkcError):
    """A motion problem cannot be posed or solved (no IK, collision, timeout, constraint violated)."""


class TimingError(VkcError):
    """A path cannot be time-parameterised or a trajectory violates its limits."""


class RobotError(VkcError):
    """A robot description (robot YAML, its SRDF, or how they fit the URDF) is malformed or inconsistent."""
