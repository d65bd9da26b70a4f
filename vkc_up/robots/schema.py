"""Reading the robot YAML file: known keys, types and numbers, each failure one line naming the key.

The checks here are about the file alone (is ``tool.xyz`` three numbers, is ``group`` a name or a
list of names); how the values fit the URDF is checked in :mod:`vkc_up.robots.description`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from vkc_up.errors import RobotError, brief

#: Top-level keys of a robot file.
TOP_KEYS = ("name", "urdf", "srdf", "group", "ee_link", "tool", "base", "home", "start",
            "configurations", "collision", "limits", "layout", "hand", "mimic")
HAND_KEYS = ("end_effector", "joints", "open", "closed", "contact", "width")
TOOL_KEYS = ("xyz", "rpy", "approach", "closing")
#: ``mimic`` entry keys: the URDF ``<mimic>`` element's attributes.
MIMIC_KEYS = ("joint", "multiplier", "offset")
BASE_KEYS = ("link", "z", "replaces")
SHAPE_KEYS = ("box", "cylinder", "sphere", "xyz", "rpy", "visual")
LIMIT_KEYS = ("velocity", "acceleration", "jerk")
#: ``layout`` keys: task generators' table height and base standoff, whole-body IK's base seed
#: radius (:mod:`vkc_up.robots.layout`).
LAYOUT_KEYS = ("table_height", "standoff", "seed_radius")
#: The ``layout`` keys of generated tables (:func:`vkc_up.robots.layout.table_layout`).
TABLE_KEYS = ("table_height", "standoff")
#: ``limits`` entry that applies to every group joint without its own value.
DEFAULT_LIMITS = "default"


class Where:
    """A position in the robot file (``file: key.sub``) for messages."""

    def __init__(self, source: str, path: str = "") -> None:
        self.source = source
        self.path = path

    def __truediv__(self, key: str) -> "Where":
        return Where(self.source, f"{self.path}.{key}" if self.path else str(key))

    def error(self, message: str) -> RobotError:
        """A :class:`RobotError` for this position."""
        return RobotError(f"{self.source}: {self.path}: {message}" if self.path else f"{self.source}: {message}")


def mapping(value: Any, where: Where, known: Sequence[str] | None = None) -> Mapping[str, Any]:
    """``value`` as a mapping with string keys, each in ``known`` when given."""
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise where.error(f"expected a mapping, got {brief(value)}")
    for key in value:
        if not isinstance(key, str):
            raise where.error(f"key {brief(key)} is not a string")
        if known is not None and key not in known:
            raise where.error(f"unknown key {brief(key)} (known: {', '.join(known)})")
    return value


def number(value: Any, where: Where, positive: bool = False) -> float:
    """``value`` as a finite float (> 0 when ``positive``)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise where.error(f"expected a finite number, got {brief(value)}")
    if positive and not value > 0:
        raise where.error(f"must be > 0, got {brief(value)}")
    return float(value)


def vector(value: Any, where: Where, n: int = 3) -> tuple[float, ...]:
    """``value`` as ``n`` finite floats."""
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise where.error(f"expected a list of {n} numbers, got {brief(value)}")
    return tuple(number(v, where) for v in value)


def string(value: Any, where: Where) -> str:
    """``value`` as a non-empty string."""
    if not isinstance(value, str) or not value:
        raise where.error(f"expected a non-empty string, got {brief(value)}")
    return value


def flag(value: Any, where: Where) -> bool:
    """``value`` as a boolean (``true`` / ``false``)."""
    if not isinstance(value, bool):
        raise where.error(f"expected true or false, got {brief(value)}")
    return value


def names(value: Any, where: Where) -> tuple[str, ...]:
    """``value`` as a list of distinct non-empty strings."""
    if not isinstance(value, (list, tuple)):
        raise where.error(f"expected a list of names, got {brief(value)}")
    out = tuple(string(v, where) for v in value)
    dup = sorted({n for n in out if out.count(n) > 1})
    if dup:
        raise where.error(f"{brief(dup[0])} is listed twice")
    return out


def joint_values(value: Any, where: Where) -> dict[str, float]:
    """``{joint: number}``."""
    return {k: number(v, where / k) for k, v in mapping(value, where).items()}


def unit(value: Any, where: Where) -> tuple[float, float, float]:
    """Three numbers normalised to a unit vector."""
    v = vector(value, where)
    n = math.sqrt(sum(c * c for c in v))
    if not n > 1e-9:
        raise where.error("is a zero vector")
    return (v[0] / n, v[1] / n, v[2] / n)


def layout_values(value: Any, where: Where) -> dict[str, float]:
    """The ``layout`` section: ``{key: number > 0}`` for keys of :data:`LAYOUT_KEYS`."""
    return {k: number(v, where / k, positive=True) for k, v in mapping(value, where, LAYOUT_KEYS).items()}
