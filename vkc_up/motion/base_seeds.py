"""Whole-body IK seeds for a mobile base: where the arm reaches the target, clear of the obstacles.

Uniform seeds in a box around the target put most bases inside the table the target lies on, or
too far for the arm, and each such seed costs a full damped-least-squares run before its collision
shows. :class:`BaseSeeder` seeds instead from the robot's reach, computed once per robot and cached
(:func:`vkc_up.robots.reach.robot_reach`):

* the *reach samples* whose tool orientation matches the target's up to a turn about the vertical
  give whole postures - base and arm - that put the tool (almost) on the target; those with the
  base outside every obstacle's footprint (its world AABB padded by the base's radius) seed first.
  They also bound how far the arm reaches *with the target's approach* (a top-down grasp reaches
  far less than the arm at any orientation), which is what decides whether a base beside a table
  can reach a point on it. The cone of tilts overstates that reach by centimetres, so it is found
  by continuation from the farthest samples (:mod:`vkc_up.motion.approach_reach`);
* then bases on the ring of distances from which the tool gets to the target's height within that
  reach, drawn only where a bearing leaves the footprints, facing the target, with the arm where
  the solver's last iterations ended (it reaches towards the target).

A seed is kept only if the whole posture is collision-free, so the iterations start from postures
that can become solutions; and while iterating, :meth:`BaseSeeder.projection` keeps the base out of
the footprints (the arm's error would otherwise pull it straight into the table).

When nothing can be reached, :func:`~vkc_up.motion.footprints.closest_free` measures how close to the target a
collision-free base can stand, for a one-line reason ("no collision-free base pose reaches ...
within 0.70 m: closest 0.77 m").
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from vkc_up.errors import RobotError
from vkc_up.motion.approach_reach import approach_reach
from vkc_up.motion.footprints import PUSH_EPS, Footprints, closest_free
from vkc_up.motion.results import SeedReport

#: how far (m, m, rad) the iterations may move a seeded base: it already stands where the arm
#: reaches, clear of the obstacles; a free base would be pulled straight at the target, into the
#: table the target lies on.
BASE_SLACK = (0.4, 0.4, 3.2)
#: tries for one seed before the seeder gives up on it (each a footprint test, most a collision test).
SEED_TRIES = 40
#: largest tilt (rad) between a reach sample's tool orientation and the target's for the sample to
#: seed the IK: the iterations remove the rest, and a wider cone leaves more bases to choose from.
SAMPLE_TILT = math.radians(20.0)
#: largest TCP height difference (m) between a reach sample and the target.
SAMPLE_DZ = 0.06
#: turns (rad) about the target's vertical applied to each matching sample (see
#: :meth:`BaseSeeder._match`): 5 degree steps up to 30 (a larger turn leaves the DLS an orientation
#: error it seldom removes), nearest first.
SAMPLE_TURNS = tuple(sorted((math.radians(d) for d in range(-30, 35, 5)), key=abs))
#: every this many ring seeds, one takes a matching reach sample's arm instead of the last
#: iterate's: the chain of last iterates stays in one arm branch (the wrist flipped or not), and
#: when that branch needs a joint past its limit at every free bearing only another one converges.
RESEED_EVERY = 16
#: largest turn (rad) of a ring seed's base away from facing the target.
FACING_SPREAD = math.pi / 4
#: matching samples below which the approach's reach is not trusted (too few to bound it).
MIN_MATCHES = 20
#: added to the largest reach of the matching samples before a target is called out of reach: the
#: samples' largest distance falls short of the arm's true limit by about their spacing.
REACH_MARGIN = 0.03
#: added to the reach found by continuation (:mod:`vkc_up.motion.approach_reach`): its last
#: bisection step and the solver's tolerance.
EXACT_MARGIN = 0.01


@dataclass
class SeedStats:
    """What the seeder did: seeds handed out and candidates rejected, by reason; and, once the
    reach was checked, the reach with the target's approach and the closest collision-free base
    distance it was compared with (the latter only a distance within reach when there is one)."""

    seeds: int = 0
    rejected: Counter = field(default_factory=Counter)
    reach_m: float | None = None
    closest_m: float | None = None

    def report(self) -> SeedReport:
        """What the seeder did so far, for the record."""
        return SeedReport(self.seeds, dict(self.rejected), self.reach_m, self.closest_m)


class BaseSeeder:
    """Seeds for whole-body IK of ``joints`` towards ``target_xyz`` (see the module docstring).

    Args:
        session: the :class:`~vkc_up.motion.session.MotionSession`.
        joints: the solved joints (base joints first or anywhere; the arm's among them).
        target: the IK target (:class:`~vkc_up.motion.ik.IKTarget`): the ring is the reach model's
            at the tool centre point's height when the target is the end effector's pose, else
            widened by the TCP offset (a held object's root is about as far from the hand).
        bounds: optional per-joint boxes the base must also stay in.

    Raises:
        RobotError: the target's height is outside the robot's reach.
    """

    def __init__(self, session, joints: Sequence[str], target,
                 bounds: Mapping[str, tuple[float, float]] | None = None) -> None:
        from vkc_up.kinematics.se3 import quat_to_matrix
        from vkc_up.robots.reach import base_ring, robot_reach

        self.s = session
        self.joints = list(joints)
        # the posture the IK starts from (the solver leaves the world at its last iterate between
        # seeds): the candidates are ordered by their distance from it, the closest free base is
        # measured with it
        self.start = session.world.get_q(session.body, self.joints)
        known = robot_reach(session.robot)
        reach, samples, tcp = known.model, known.samples, np.array(session.robot.tool.tcp, float)
        #: the robot's reach model (:class:`~vkc_up.robots.reach.ReachModel`)
        self.reach = reach
        pos = np.asarray(target.position, float)
        rot = quat_to_matrix(target.orientation)
        if target.link == session.ee_link:
            self.target, slack = pos + rot @ tcp[:3, 3], 0.0
        else:
            self.target, slack = pos, float(np.linalg.norm(tcp[:3, 3]))
        r_lo, r_hi = base_ring(self.target, reach)
        self.r_lo, self.r_hi = max(0.0, r_lo - slack), r_hi + slack
        self.bounds = dict(bounds or {})
        #: where the base cannot stand (:class:`~vkc_up.motion.footprints.Footprints`)
        self.footprints = Footprints(session)
        self.radius = self.footprints.radius
        self.stats = SeedStats()
        self.slack = dict(zip(session.base_joints, BASE_SLACK))
        self.candidates: list[tuple[float, np.ndarray, np.ndarray]] = []
        self.arm_names = samples.names
        self.arm_pool: list[dict[str, float]] = []
        if target.link == session.ee_link and target.free_axis is None:
            self._match(samples, tcp, rot @ tcp[:3, :3])
        self._shuffled = False
        self._next = 0
        self.ring = True

    def _match(self, samples, tcp: np.ndarray, tcp_rot: np.ndarray) -> None:
        """The reach samples that put the TCP on the target (:class:`ReachSamples`), each also
        turned about the target's vertical by the angles of :data:`SAMPLE_TURNS`, with their base
        inside the seed box and outside the footprints, as :attr:`candidates`. A turned sample
        misses the target's orientation by the turn only (a top-down grasp's wrist takes it up),
        and turning is what brings a sample whose base lands in the table round to the free side
        of it. With enough matches, the ring's outer radius becomes the reach *with this
        approach* (:func:`~vkc_up.motion.approach_reach.approach_reach`; a top-down grasp reaches
        far less than the arm at any orientation)."""
        bases, arms, r = samples.matching(self.target, tcp_rot, SAMPLE_TILT, SAMPLE_DZ)
        if len(r) >= MIN_MATCHES:
            exact = approach_reach(self.s, tcp, self.target, tcp_rot, bases, arms, samples.names, r)
            self.r_hi = min(self.r_hi, float(r.max()) + REACH_MARGIN if exact is None else exact + EXACT_MARGIN)
        self.arm_pool = [dict(zip(samples.names, map(float, a))) for a in arms]
        near = r <= self.r_hi  # a sample farther out holds the approach only tilted
        bases, arms = bases[near], arms[near]
        n = len(SAMPLE_TURNS)
        turns = np.repeat(np.asarray(SAMPLE_TURNS), len(bases))
        c, s = np.cos(turns), np.sin(turns)
        rel = np.tile(bases[:, :2] - self.target[:2], (n, 1))
        cand = np.column_stack([self.target[0] + c * rel[:, 0] - s * rel[:, 1],
                                self.target[1] + s * rel[:, 0] + c * rel[:, 1],
                                (np.tile(bases[:, 2], n) + turns + math.pi) % (2 * math.pi) - math.pi])
        inside = np.ones(len(cand), bool)
        for i, name in enumerate(self.s.base_joints):
            if name in self.bounds:
                inside &= (self.bounds[name][0] <= cand[:, i]) & (cand[:, i] <= self.bounds[name][1])
        free = self.footprints.outside_all(cand[:, :2])
        self.stats.rejected["outside the seed box"] += int(np.sum(~inside))
        self.stats.rejected["base in an obstacle's footprint"] += int(np.sum(inside & ~free))
        rows = np.tile(np.arange(len(bases)), n)
        self.candidates = [(abs(float(turns[k])), cand[k], arms[rows[k]]) for k in np.flatnonzero(inside & free)]

    def outside_footprints(self, xy: np.ndarray) -> bool:
        """The base position ``xy`` is outside every padded footprint (:meth:`Footprints.outside
        <vkc_up.motion.footprints.Footprints.outside>`)."""
        return self.footprints.outside(xy)

    def push_out(self, xy: np.ndarray) -> np.ndarray:
        """``xy`` out of the footprints (:meth:`~vkc_up.motion.footprints.Footprints.push_out`)."""
        return self.footprints.push_out(xy)

    def exit_distance(self, phi: float, limit: float) -> float:
        """Where the ray from the target along ``phi`` leaves the footprints
        (:meth:`~vkc_up.motion.footprints.Footprints.exit_distance`)."""
        return self.footprints.exit_distance(self.target, phi, limit)

    def projection(self, names: Sequence[str]):
        """The IK projection (:func:`~vkc_up.motion.ik.solve_ik` ``project``) over ``names``: the
        base kept out of the padded footprints while iterating, so that the arm, not the base,
        makes up the last centimetres when the seed stands at a table's edge."""
        ix, iy = (list(names).index(n) for n in self.s.base_joints[:2])

        def project(q: np.ndarray) -> np.ndarray:
            xy = self.footprints.push_out(q[[ix, iy]])
            if xy[0] == q[ix] and xy[1] == q[iy]:
                return q
            out = q.copy()
            out[ix], out[iy] = xy
            return out

        return project

    def _in_bounds(self, base: Sequence[float]) -> bool:
        return all(n not in self.bounds or self.bounds[n][0] <= v <= self.bounds[n][1]
                   for n, v in zip(self.s.base_joints, base))

    def _draw_base(self, rng: np.random.Generator) -> np.ndarray | None:
        """A base on the reach ring outside the footprints, about facing the target: the bearing
        is drawn first, then the distance between where that bearing leaves the footprints and
        the ring's outer radius, so no draw is wasted inside a table. None when the bearing drawn
        has no room."""
        phi = rng.uniform(-math.pi, math.pi)
        r_min = max(self.r_lo, self.footprints.exit_distance(self.target, phi, self.r_hi + PUSH_EPS))
        if r_min > self.r_hi:
            return None
        r = rng.uniform(r_min, self.r_hi)
        xy = self.target[:2] + r * np.array([math.cos(phi), math.sin(phi)])
        yaw = math.atan2(-math.sin(phi), -math.cos(phi)) + rng.uniform(-FACING_SPREAD, FACING_SPREAD)
        return np.array([xy[0], xy[1], (yaw + math.pi) % (2 * math.pi) - math.pi])

    def _free(self, q: Mapping[str, float]) -> bool:
        """The posture ``q`` (the solved joints) is collision-free; the world is left as it was."""
        w, b = self.s.world, self.s.body
        saved = w.get_q(b, self.joints)
        try:
            w.set_q(b, q)
            return not w.in_collision()
        finally:
            w.set_q(b, saved)

    def _from_samples(self, rng: np.random.Generator, cur: Mapping[str, float]) -> dict[str, float] | None:
        """The next collision-free candidate (base and arm from a reach sample), nearest arm first
        (:meth:`_order`); None when every candidate is used up (until :meth:`restart`)."""
        if not self._shuffled:
            self._order(rng, cur)
        while self._next < len(self.candidates):
            _turn, base, arm = self.candidates[self._next]
            self._next += 1
            q = {**dict(zip(self.s.base_joints, map(float, base))),
                 **{n: float(v) for n, v in zip(self.arm_names, arm) if n in self.joints}}
            if self._free(q):
                self.stats.seeds += 1
                return {**cur, **q}
            self.stats.rejected["posture in collision"] += 1
        return None

    def _order(self, rng: np.random.Generator, cur: Mapping[str, float]) -> None:
        """Sort the candidates by their turn (untouched samples first: they converge fastest),
        then by how far their arm is from the current one (joint angles wrapped: goals near the
        current arm make short paths, and the first goals found are the ones the path producer
        gets), ties broken at random."""
        now = np.array([cur.get(n, 0.0) for n in self.arm_names])
        arm_gap = [float(np.abs((arm - now + math.pi) % (2 * math.pi) - math.pi).sum())
                   for _, _, arm in self.candidates]
        turns = [round(t, 6) for t, _, _ in self.candidates]
        order = np.lexsort((rng.permutation(len(turns)), arm_gap, turns))
        self.candidates = [self.candidates[i] for i in order]
        self._shuffled = True

    def restart(self, ring: bool = True) -> None:
        """Hand the reach samples' candidates out again from the first, then ring draws if
        ``ring``. A first solve that seeks well-posed goals only (away from limits and
        singularities) asks for ``ring=False``: the samples' postures are the arm's own, while a
        base on the ring's far side converges, if at all, with the arm stretched, which that test
        rejects, so those draws would only use its time. The second solve, accepting any goal,
        starts again from the best seeds."""
        self._next = 0
        self.ring = ring

    def __call__(self, rng: np.random.Generator, arm_seed: Mapping[str, float]) -> dict[str, float] | None:
        """A seed: a reach sample's base and arm that put the TCP near the target, outside the
        footprints and collision-free (:meth:`_from_samples`); once those are used up (and unless
        :meth:`restart` said otherwise), a base on the reach ring, outside the footprints, facing
        the target, the whole posture collision-free; None after :data:`SEED_TRIES` rejected
        candidates.

        A ring seed takes the arm where the solver's last iterations ended (the world is left
        there between seeds; every :data:`RESEED_EVERY` th seed a matching sample's arm), else
        the start posture, else ``arm_seed``: that arm reaches towards the target from a base
        nearby, and from it the DLS converges at a table's edge, where from a tucked arm it
        stalls with the base against the table and the elbow the wrong way.
        """
        q = self._from_samples(rng, self.start)
        if q is not None or not self.ring:
            return q
        last = self.s.world.get_q(self.s.body, self.joints)
        if self.arm_pool and self.stats.seeds % RESEED_EVERY == RESEED_EVERY - 1:
            last = self.arm_pool[int(rng.integers(len(self.arm_pool)))]
        for _ in range(SEED_TRIES):
            base = self._draw_base(rng)
            if base is None:
                self.stats.rejected["no room on the bearing drawn"] += 1
                continue
            if not self._in_bounds(base):
                self.stats.rejected["outside the seed box"] += 1
                continue
            bq = dict(zip(self.s.base_joints, map(float, base)))
            for arm in (last, self.start, arm_seed):
                q = {**{n: float(arm[n]) for n in self.joints if n in arm}, **bq}
                if self._free(q):
                    self.stats.seeds += 1
                    return {**self.start, **q}
            self.stats.rejected["posture in collision"] += 1
        return None

    def unreachable_reason(self, rng: np.random.Generator) -> str | None:
        """The one-line reason when no collision-free base lies within reach, else None."""
        def free(x: float, y: float, yaw: float) -> bool:  # the start's arm on that base
            return self._free({**self.start, **dict(zip(self.s.base_joints, (x, y, yaw)))})

        closest = closest_free(self.footprints, self.target, free, rng, self.r_hi + 1.5, enough=self.r_hi)
        self.stats.reach_m, self.stats.closest_m = self.r_hi, closest
        x, y, z = self.target
        where = f"({x:.2f}, {y:.2f}, {z:.2f})"
        if closest is None:
            return f"no collision-free base pose reaches {where}: none within {self.r_hi + 1.5:.2f} m"
        if closest > self.r_hi:
            return (f"no collision-free base pose reaches {where} within {self.r_hi:.2f} m: "
                    f"closest {closest:.2f} m")
        return None


def gives_base_poses(task) -> bool:
    """The task names base poses (a place's or a joint state's pre-sampled ``base``)."""
    return any(p.base is not None for p in task.places) or \
        any(st.base is not None for o in task.objects for st in o.states)


def make_seeder(session, joints: Sequence[str], target, rng: np.random.Generator,
                bounds: Mapping[str, tuple[float, float]] | None = None) -> tuple[BaseSeeder | None, str]:
    """``(seeder, "")``, or ``(seeder or None, reason)`` when the target is out of reach: its
    height is outside the reach model's (no seeder), or no collision-free base stands within the
    reach with the target's approach (the seeder's :attr:`~BaseSeeder.stats` hold both distances).
    Measured at once, so an unreachable target costs no IK iterations."""
    try:
        seeder = BaseSeeder(session, joints, target, bounds)
    except RobotError as err:
        return None, str(err)
    return seeder, seeder.unreachable_reason(rng) or ""
