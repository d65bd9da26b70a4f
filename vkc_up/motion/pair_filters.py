"""Bullet's per-pair collision filter kept equal to the allowed-collision list.

Contacts are filtered in Python too (:meth:`~vkc_up.motion.world.World.contacts`); the Bullet filter
only spares the collision pipeline the pairs that may never count. :class:`PairFilters` remembers
which pairs it switched off, so a pair the list no longer disables is switched back on and Bullet never
hides a contact the list does not allow.
"""

from __future__ import annotations

from typing import Mapping

import pybullet as pb

from vkc_up.motion.acm import AllowedCollisions, LinkRef
from vkc_up.motion.bodies import Body

#: a filtered pair as Bullet takes it: (uid a, uid b, link a, link b)
FilterKey = tuple[int, int, int, int]


class PairFilters:
    """The pairs filtered out in Bullet for the bodies of one client ``cid``."""

    def __init__(self, cid: int) -> None:
        self.cid = cid
        self.filtered: set[FilterKey] = set()

    def sync(self, bodies: Mapping[str, Body], by_uid: Mapping[int, Body], acm: AllowedCollisions) -> None:
        """Filter out the pairs ``acm`` disables between links of ``bodies``; switch back on those it
        no longer disables."""
        c = self.cid
        where: dict[LinkRef, tuple[int, int]] = {}
        for b in bodies.values():
            for idx, r in b.link_refs.items():
                where[r] = (b.uid, idx)
        wanted: dict[FilterKey, tuple[LinkRef, LinkRef]] = {}
        for ra, rb in acm.disabled:
            if ra in where and rb in where:
                ua, la = where[ra]
                ub, lb = where[rb]
                wanted[(ua, ub, la, lb)] = (ra, rb)
        for key in list(self.filtered):
            if key not in wanted:
                ua, ub, la, lb = key
                if ua in by_uid and ub in by_uid:
                    pb.setCollisionFilterPair(ua, ub, la, lb, 1, physicsClientId=c)
                self.filtered.discard(key)
        for key in wanted:
            if key not in self.filtered:
                pb.setCollisionFilterPair(*key, 0, physicsClientId=c)
                self.filtered.add(key)

    def forget(self, uid: int) -> None:
        """Drop the records of body ``uid`` (removed from the client: its filters went with it)."""
        self.filtered = {f for f in self.filtered if uid not in (f[0], f[1])}

    def release(self, uid: int, by_uid: Mapping[int, Body]) -> set[FilterKey]:
        """Body ``uid`` leaves the scene but stays loaded: its filters against other bodies are
        switched back on; its own pairs stay filtered in Bullet and are returned, to :meth:`readmit`
        them when the body comes back."""
        own = set()
        for key in [f for f in self.filtered if uid in (f[0], f[1])]:
            ua, ub, la, lb = key
            if ua == ub:
                own.add(key)
            elif ua in by_uid and ub in by_uid:
                pb.setCollisionFilterPair(ua, ub, la, lb, 1, physicsClientId=self.cid)
            self.filtered.discard(key)
        return own

    def readmit(self, own: set[FilterKey]) -> None:
        """Put a returning body's own filtered pairs back on the books (the next :meth:`sync`
        switches on any the list no longer disables)."""
        self.filtered |= own
