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


#: how many characters of a user's value an error message quotes.
ECHO_LIMIT = 80


def brief(value: object, limit: int = ECHO_LIMIT) -> str:
    """``repr(value)`` cut to at most ``limit`` characters, for quoting user input in an error.

    The representation is built with :mod:`reprlib`, which stops at a few levels of nesting and a few
    items per container, so a value that is huge when expanded (a YAML alias bomb, a 3000-deep list,
    a 400-digit integer) costs a bounded amount of time and memory and never floods the terminal.
    """
    import reprlib

    r = reprlib.Repr()
    r.maxlevel, r.maxdict, r.maxlist, r.maxtuple, r.maxset = 3, 4, 6, 6, 6
    r.maxstring, r.maxother, r.maxlong = limit, limit, limit
    try:
        text = r.repr(value)
    except Exception:  # a user value whose own __repr__ fails
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[: limit - 3] + "..."
