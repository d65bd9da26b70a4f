"""Replay timed trajectories in the motion helper's PyBullet world and report collisions.

The replay drives a body of a :class:`vkc_up.motion.world.World` along each segment's trajectory and
checks every state with :meth:`World.contacts` (the world's margin and allowed-collision rules).
Between consecutive control samples it inserts as many states as :meth:`World.motion_steps` asks for
at the workspace resolution (default: the world's ``motion_resolution``, 1 cm), evaluated on the
trajectory's own continuous representation when it has one (a :class:`~vkc_up.timing.Trajectory`),
linearly between samples otherwise (segments read back from ``trajectory.json``).

Attached objects: in a VKC the held object is part of the chain's URDF, so moving the chain moves it.
Objects loaded as separate bodies can be carried with :class:`Attachment` — the object keeps, for the
whole segment, the pose relative to a link of the driven body that it has at the segment's start.

The world's joint values and the attached bodies' poses are restored afterwards.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from vkc_up.errors import TimingError


@dataclass(frozen=True)
class Attachment:
    """A separately loaded body carried rigidly by a link of the driven body.

    Attributes:
        body: Name of the carried body in the world.
        link: Link of the driven body that carries it.
    """

    body: str
    link: str


@dataclass(frozen=True)
class ReplayOptions:
    """Options of :func:`replay`.

    Attributes:
        resolution: Largest workspace displacement between checked states (m); None: the world's.
        margin: Collision margin (m); None: the world's.
        stop_at_first: Stop at the first colliding state.
        max_reported: Most collisions kept in the report (all are counted).
    """

    resolution: float | None = None
    margin: float | None = None
    stop_at_first: bool = False
    max_reported: int = 50


@dataclass
class ReplayCollision:
    """A colliding state met during replay."""

    t: float
    segment: int
    action: str
    contacts: list[str]


@dataclass
class ReplayReport:
    """Outcome of :func:`replay`.

    Attributes:
        ok: No state collided.
        states_checked: Number of states set and checked.
        colliding_states: Number of colliding states (may exceed ``len(collisions)``).
        collisions: The first ``max_reported`` colliding states (time, segment, action, contact pairs).
    """

    ok: bool
    states_checked: int
    colliding_states: int = 0
    collisions: list[ReplayCollision] = field(default_factory=list)

    def summary(self) -> str:
        if self.ok:
            return f"replay: {self.states_checked} states, no collision"
        c = self.collisions[0]
        return (f"replay: {self.colliding_states} colliding state(s) of {self.states_checked}; first at"
                f" t={c.t:.3f}s in segment {c.segment} {c.action}: {', '.join(c.contacts[:3])}")


def _segments(item):
    """Normalise a Trajectory, a TimedSegment, or a list of either / loaded segments."""
    from vkc_up.timing.export import TimedSegment

    items = item if isinstance(item, (list, tuple)) else [item]
    out = []
    t0 = 0.0
    for k, it in enumerate(items):
        if isinstance(it, TimedSegment):
            traj, action, attached = it.trajectory, it.action, tuple(it.attached)
            local_t = np.asarray(traj.t, float)
        elif hasattr(it, "action") and hasattr(it, "t"):  # LoadedSegment: global times
            traj, action, attached = it, it.action, tuple(it.attached)
            local_t = np.asarray(it.t, float) - float(it.t[0])
        else:
            traj, action, attached = it, f"segment {k}", ()
            local_t = np.asarray(traj.t, float)
        out.append((k, traj, action, attached, local_t, t0))
        t0 += float(local_t[-1])
    return out


def replay(
    world,
    body: str,
    trajectories,
    *,
    joint_map: Mapping[str, str] | None = None,
    attachments: Sequence[Attachment] | Mapping[int, Sequence[Attachment]] = (),
    options: ReplayOptions | None = None,
) -> ReplayReport:
    """Drive ``body`` along the trajectories in ``world`` and report every colliding state.

    Args:
        world: A :class:`vkc_up.motion.world.World` holding the scene.
        body: Name of the driven body (the exported VKC or the robot).
        trajectories: A :class:`Trajectory`, a :class:`TimedSegment`, or a list of those or of segments
            read by :func:`vkc_up.timing.read_trajectory`, replayed one after another.
        joint_map: Trajectory joint name -> the body's joint name (identity for names not in it).
        attachments: Carried bodies for every segment, or segment index -> carried bodies.
        options: Replay options.

    Returns:
        A :class:`ReplayReport`.

    Raises:
        TimingError: A trajectory joint is not a movable joint of the body, or an attached body or link
            does not exist.
    """
    opts = options if options is not None else ReplayOptions()
    try:
        b = world.body(body)
    except Exception as exc:
        raise TimingError(f"replay: {exc}") from None
    run = _Replay(world, b, opts)
    try:
        run.all(body, _segments(trajectories), dict(joint_map or {}), attachments)
    finally:
        run.restore()
    return run.report


class _StopReplay(Exception):
    """The first colliding state was met and ``stop_at_first`` is set."""


class _Replay:
    """One :func:`replay` call: drives the body, carries attachments, collects collisions."""

    def __init__(self, world, b, opts: ReplayOptions):
        self.world, self.b, self.opts = world, b, opts
        self.report = ReplayReport(ok=True, states_checked=0)
        self.saved = world.save()
        self.carried_saved: dict = {}

    def all(self, body: str, segments, jmap: dict, attachments) -> None:
        try:
            for k, traj, action, attached, local_t, t0 in segments:
                names = [jmap.get(n, n) for n in traj.joint_names]
                missing = [n for n in names if n not in self.b.joints]
                if missing:
                    raise TimingError(
                        f"replay: segment {k} ({action}): body {body!r} has no movable joint(s) {missing}"
                    )
                atts = attachments.get(k, ()) if isinstance(attachments, Mapping) else attachments
                self.segment(k, traj, action, names, atts, local_t, t0)
        except _StopReplay:
            pass

    def segment(self, k, traj, action, names, atts, local_t, t0) -> None:
        world, b = self.world, self.b
        q = np.asarray(traj.q, float)
        world.set_q_array(b, names, q[0])
        carried = [self.carry(att) for att in atts]
        for times, states in self.states(traj, names, q, local_t):
            for t, qs in zip(times, states):
                self.check(names, qs, carried, float(t0 + t), k, action)

    def carry(self, att: Attachment):
        """(body uid, link, pose relative to the link) of an attachment, its start pose saved."""
        import pybullet as pb

        world = self.world
        try:
            ob = world.body(att.body)
            lp, lq = world.link_pose(self.b, att.link)
        except Exception as exc:
            raise TimingError(f"replay: attachment {att}: {exc}") from None
        op, oq = pb.getBasePositionAndOrientation(ob.uid, physicsClientId=world.cid)
        self.carried_saved.setdefault(att.body, (ob.uid, op, oq))
        ip, iq = pb.invertTransform(lp, lq)
        return ob.uid, att.link, pb.multiplyTransforms(ip, iq, op, oq)

    def states(self, traj, names, q, local_t):
        """Per control sample, the (local times, states) to check up to it, at the workspace resolution."""
        evaluate = getattr(traj, "evaluate", None)
        for i in range(len(q)):
            if i == 0:
                yield local_t[:1], q[:1]
                continue
            n = self.world.motion_steps(self.b, names, q[i - 1], q[i], self.opts.resolution)
            frac = np.arange(1, n + 1) / n
            times = local_t[i - 1] + frac * (local_t[i] - local_t[i - 1])
            if evaluate is not None:
                yield times, evaluate(times)[0]
            else:
                yield times, q[i - 1] + frac[:, None] * (q[i] - q[i - 1])

    def check(self, names, qs, carried, t: float, k: int, action: str) -> None:
        import pybullet as pb

        world, b, opts, report = self.world, self.b, self.opts, self.report
        world.set_q_array(b, names, qs)
        for uid, link, rel in carried:
            lp, lq = world.link_pose(b, link)
            p, o = pb.multiplyTransforms(lp, lq, rel[0], rel[1])
            pb.resetBasePositionAndOrientation(uid, p, o, physicsClientId=world.cid)
        report.states_checked += 1
        contacts = world.contacts(opts.margin)
        if contacts:
            report.ok = False
            report.colliding_states += 1
            if len(report.collisions) < opts.max_reported:
                report.collisions.append(ReplayCollision(t, k, action, [str(c) for c in contacts]))
            if opts.stop_at_first:
                raise _StopReplay

    def restore(self) -> None:
        import pybullet as pb

        self.world.restore(self.saved)
        for uid, p, o in self.carried_saved.values():
            pb.resetBasePositionAndOrientation(uid, p, o, physicsClientId=self.world.cid)


def grasp_error_hook(
    world,
    body: str,
    tip_link: str,
    tip_pose: tuple[Sequence[float], Sequence[float]] | None = None,
    *,
    position_tolerance: float = 0.005,
    angle_tolerance: float = 0.05,
    joint_map: Mapping[str, str] | None = None,
):
    """A closed-chain callable for :func:`vkc_up.timing.verify` / ``parameterize(closed_chain=...)``.

    For an articulated object held by the gripper, the VKC's tip (the object's fixed base after
    inversion) must stay at its pose. The callable sets the body to the given joint values (by name)
    and returns max(position error / position_tolerance, angle error / angle_tolerance), so use it
    with ``VerificationOptions(closed_chain_tolerance=1.0)``. The world's joint values are restored
    after each call.

    Args:
        world: The motion :class:`~vkc_up.motion.world.World`.
        body: The driven body (the exported VKC).
        tip_link: The link that must not move.
        tip_pose: Its required (position, quaternion xyzw); default: its pose now.
        position_tolerance: Position error (m) that counts as 1.
        angle_tolerance: Angle error (rad) that counts as 1.
        joint_map: Trajectory joint name -> body joint name.
    """
    from vkc_up.motion.ik import link_pose_error

    try:
        b = world.body(body)
        pose = tip_pose if tip_pose is not None else world.link_pose(b, tip_link)
    except Exception as exc:
        raise TimingError(f"grasp_error_hook: {exc}") from None
    if tip_link not in b.link_index:
        raise TimingError(f"grasp_error_hook: body {body!r} has no link {tip_link!r}")
    jmap = dict(joint_map or {})
    position, orientation = (tuple(map(float, pose[0])), tuple(map(float, pose[1])))

    def error(q: Mapping[str, float]) -> float:
        saved = world.get_q(b)
        try:
            world.set_q(b, {jmap.get(n, n): v for n, v in q.items()})
            pe, re = link_pose_error(world, b, tip_link, position, orientation)
        finally:
            world.set_q(b, saved)
        return max(pe / position_tolerance, re / angle_tolerance)

    return error
