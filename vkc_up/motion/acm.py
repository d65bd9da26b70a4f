"""Allowed-collision rules, derived from the kinematics and the scene (never typed per scene).

A link is identified across chain rebuilds by a :class:`LinkRef` ``(owner, link)``: the owner is the
robot or an object name, the link its name in the owner's own URDF. The same physical link keeps its
``LinkRef`` whether it sits in its own PyBullet body or inside the exported VKC body after a pick.

Rules (see :class:`AllowedCollisions`):

* **rigid groups**: links joined by fixed joints only never move relative to each other, so pairs
  inside one rigid group are disabled (this covers adjacent links joined by a fixed joint);
* **adjacent** links (parent and child of any joint) are disabled, as joint geometry overlaps;
* **always-colliding** robot pairs (in contact in every sampled configuration) are disabled;
* **touching at the start**: two links that do not move relative to each other at scene build (a
  drawer case standing on a table, walls that meet) and touch there get a *tolerance*: they may stay
  in contact up to their start penetration plus ``touch_tolerance``, but not go deeper;
* **grasp**: the gripper (the rigid group of the end-effector link) and the rigid group of the attach
  link of the object being picked or held are disabled while the pick runs and while it is held.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple


class LinkRef(NamedTuple):
    """A link named by its owner (``"robot"`` or an object name) and its name in the owner's URDF."""

    owner: str
    link: str

    def __str__(self) -> str:
        return f"{self.owner}:{self.link}"


def _key(a: LinkRef, b: LinkRef) -> tuple[LinkRef, LinkRef]:
    return (a, b) if a <= b else (b, a)


@dataclass
class AllowedCollisions:
    """Pairs of links that are never checked, and pairs with a tolerated penetration.

    Attributes:
        disabled: pair -> reason ("rigid", "adjacent", "always", "grasp").
        tolerance: pair -> smallest signed distance (m, usually <= 0) still accepted for the pair.
    """

    disabled: dict[tuple[LinkRef, LinkRef], str] = field(default_factory=dict)
    tolerance: dict[tuple[LinkRef, LinkRef], float] = field(default_factory=dict)

    def disable(self, a: LinkRef, b: LinkRef, reason: str) -> None:
        """Never report contacts between ``a`` and ``b``."""
        if a != b:
            self.disabled.setdefault(_key(a, b), reason)

    def enable(self, a: LinkRef, b: LinkRef, reason: str | None = None) -> None:
        """Remove a disabled pair (only if it was disabled for ``reason`` when one is given)."""
        k = _key(a, b)
        if k in self.disabled and (reason is None or self.disabled[k] == reason):
            del self.disabled[k]

    def remove_reason(self, reason: str) -> None:
        """Drop every disabled pair that was disabled for ``reason``."""
        for k in [k for k, r in self.disabled.items() if r == reason]:
            del self.disabled[k]

    def tolerate(self, a: LinkRef, b: LinkRef, min_distance: float) -> None:
        """Accept contacts between ``a`` and ``b`` down to the signed distance ``min_distance``."""
        if a != b:
            k = _key(a, b)
            self.tolerance[k] = min(self.tolerance.get(k, min_distance), min_distance)

    def is_disabled(self, a: LinkRef, b: LinkRef) -> bool:
        """True if the pair is never checked."""
        return a == b or _key(a, b) in self.disabled

    def threshold(self, a: LinkRef, b: LinkRef, margin: float) -> float:
        """Signed distance below which the pair counts as colliding (``margin`` or its tolerance)."""
        tol = self.tolerance.get(_key(a, b))
        return margin if tol is None else min(margin, tol)

    def copy(self) -> "AllowedCollisions":
        """An independent copy."""
        return AllowedCollisions(dict(self.disabled), dict(self.tolerance))
