"""A recording of a run's execution world: every visual shape's pose along one timeline.

:class:`RunRecorder` watches the PyBullet world of a :class:`~vkc_up.motion.session.MotionSession`
while the pipeline replays the timed trajectories in it. Each visual shape of each body (robot,
objects, obstacles, tables) becomes a *node* named by the link it belongs to (``owner:link``, so a
held object's links keep their node when the session rebuilds the chain around them), with its
geometry read once (box, cylinder, sphere, capsule, or the mesh file's bytes) and its world pose
sampled at a fixed rate of trajectory time. Beside the poses it keeps the robot's joint positions
and velocities with their limits, which action runs at each sample, and markers where the replay met
a contact or an action failed.

:meth:`Recording.write` stores all of it in one ``.npz`` file (NumPy arrays plus a JSON header, the
meshes embedded), so a recording can be moved and viewed offline: :mod:`vkc_up.viz.viewer` plays it.
The recorder only reads the world; it never depends on a viewer.
"""

from __future__ import annotations

import json
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping, Sequence

import numpy as np

from vkc_up.atomic_io import atomic_target
from vkc_up.errors import VkcError

if TYPE_CHECKING:
    from vkc_up.motion.session import MotionSession
    from vkc_up.timing import Trajectory

#: Format version written into every recording; :func:`read_recording` refuses other versions.
FORMAT = 1

#: PyBullet geometry type (``pybullet.GEOM_*``; not imported, so reading a recording needs no
#: PyBullet) -> the name a recording uses.
_SHAPES = {2: "sphere", 3: "box", 4: "cylinder", 5: "mesh", 7: "capsule"}


class RecordingError(VkcError):
    """A recording cannot be written or read."""


@dataclass
class Node:
    """One visual shape of a link: what it looks like (its pose is in :attr:`Recording.poses`).

    Attributes:
        name: ``owner:link#k`` (``k`` numbers the shapes of one link).
        owner: ``robot``, an object or an obstacle name.
        shape: ``box`` (``size`` = full extents), ``cylinder`` / ``capsule`` (``size`` = length,
            radius), ``sphere`` (``size`` = radius) or ``mesh`` (``size`` = scale, ``mesh`` = index
            into :attr:`Recording.meshes`).
        size: see ``shape``, m.
        rgba: colour, 0..1.
        mesh: index of the mesh in :attr:`Recording.meshes`, or -1.
    """

    name: str
    owner: str
    shape: str
    size: tuple[float, ...]
    rgba: tuple[float, ...]
    mesh: int = -1


@dataclass
class Marker:
    """A moment of the run worth finding: a replay contact or a failed action."""

    t: float
    kind: str  # "contact" | "failure"
    action: int
    text: str
    position: tuple[float, float, float]


@dataclass
class ActionSpan:
    """One plan action on the timeline (``t0 == t1`` when it never moved)."""

    index: int
    action: str
    t0: float
    t1: float
    status: str = ""
    reason: str = ""


@dataclass
class Recording:
    """A run's timeline (see the module docstring).

    Attributes:
        task: task name.
        success, reason: how the run ended.
        t: sample times (T,), s.
        poses: node poses (T, N, 7): position and quaternion (x, y, z, w); NaN where the node is
            absent (a body not in the world at that time).
        action: index of the action running at each sample (T,), 0 before the first.
        joint_names: the robot's joints (virtual base x, y, yaw first, then the arm).
        q, qd: their positions and velocities (T, J).
        lower, upper, velocity: their limits (J,).
        nodes, meshes, actions, markers: see :class:`Node`, :class:`ActionSpan`, :class:`Marker`;
            ``meshes`` are (file suffix, bytes).
    """

    task: str
    t: np.ndarray
    poses: np.ndarray
    action: np.ndarray
    joint_names: list[str]
    q: np.ndarray
    qd: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    nodes: list[Node] = field(default_factory=list)
    meshes: list[tuple[str, bytes]] = field(default_factory=list)
    actions: list[ActionSpan] = field(default_factory=list)
    markers: list[Marker] = field(default_factory=list)
    success: bool = False
    reason: str = ""

    @property
    def duration(self) -> float:
        return float(self.t[-1]) if len(self.t) else 0.0

    def sample_at(self, t: float) -> int:
        """Index of the last sample at or before ``t`` (clamped to the recording)."""
        return int(np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.t) - 1))

    def owner_mask(self, owner: str) -> np.ndarray:
        """Boolean mask (N,) of the nodes belonging to ``owner``."""
        return np.array([n.owner == owner for n in self.nodes], bool)

    def write(self, path: str | os.PathLike) -> Path:
        """Write the recording to ``path`` (``.npz``) atomically; returns the path."""
        path = Path(path)
        header = {"format": FORMAT, "task": self.task, "success": self.success, "reason": self.reason,
                  "joint_names": self.joint_names,
                  "nodes": [n.__dict__ for n in self.nodes],
                  "meshes": [suffix for suffix, _ in self.meshes],
                  "actions": [a.__dict__ for a in self.actions],
                  "markers": [m.__dict__ for m in self.markers]}
        arrays = {"header": np.frombuffer(json.dumps(header).encode(), np.uint8),
                  "t": self.t, "poses": self.poses.astype(np.float32), "action": self.action.astype(np.int16),
                  "q": self.q.astype(np.float32), "qd": self.qd.astype(np.float32),
                  "lower": self.lower, "upper": self.upper, "velocity": self.velocity}
        for k, (_, data) in enumerate(self.meshes):
            arrays[f"mesh_{k}"] = np.frombuffer(data, np.uint8)
        try:
            with atomic_target(path) as tmp:
                _write_npz(tmp, arrays)
        except OSError as err:
            raise RecordingError(f"cannot write recording {path}: {err.strerror or err}") from None
        return path


def _write_npz(path: str, arrays: Mapping[str, np.ndarray]) -> None:
    """An ``.npz`` that :func:`numpy.load` reads, deflated at level 1: meshes of a few MB compress
    about as well as at NumPy's default level, in a fraction of the time."""
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=1) as zf:
        for name, arr in arrays.items():
            with zf.open(f"{name}.npy", "w", force_zip64=True) as fh:
                np.lib.format.write_array(fh, np.asanyarray(arr), allow_pickle=False)


def read_recording(path: str | os.PathLike) -> Recording:
    """Read a recording written by :meth:`Recording.write`.

    Raises:
        RecordingError: not a recording (or of another format version).
    """
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        header = json.loads(arrays.pop("header").tobytes().decode())
    except OSError as err:
        raise RecordingError(f"cannot read recording {path}: {err.strerror or err}") from None
    except (ValueError, KeyError, zipfile.BadZipFile, UnicodeDecodeError):
        raise RecordingError(f"{path} is not a vkc_up recording (vkc-up demo writes them, as recording.npz)") from None
    if header.get("format") != FORMAT:
        raise RecordingError(f"{path}: recording format {header.get('format')!r}, this vkc_up reads {FORMAT}")
    meshes = [(s, arrays[f"mesh_{k}"].tobytes()) for k, s in enumerate(header["meshes"])]
    return Recording(
        task=header["task"], t=arrays["t"], poses=arrays["poses"], action=arrays["action"],
        joint_names=list(header["joint_names"]), q=arrays["q"], qd=arrays["qd"], lower=arrays["lower"],
        upper=arrays["upper"], velocity=arrays["velocity"],
        nodes=[Node(**{**n, "size": tuple(n["size"]), "rgba": tuple(n["rgba"])}) for n in header["nodes"]],
        meshes=meshes, actions=[ActionSpan(**a) for a in header["actions"]],
        markers=[Marker(**{**m, "position": tuple(m["position"])}) for m in header["markers"]],
        success=bool(header["success"]), reason=header["reason"])


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of quaternions (x, y, z, w), broadcasting over leading axes."""
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], axis=-1)


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors ``v`` by quaternions ``q`` (x, y, z, w), broadcasting."""
    u, w = q[..., :3], q[..., 3:4]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


@dataclass
class _BodyNodes:
    """The nodes of one loaded body: which link each is on and its frame in that link."""

    body: Any  # the world's Body, kept so its id() is not reused while it is cached
    nodes: np.ndarray  # (K,) node indices
    links: list[int]  # (K,) PyBullet link index of each
    local_p: np.ndarray  # (K, 3)
    local_q: np.ndarray  # (K, 4)
    poses: np.ndarray | None = None  # (K, 7) last sampled


class RunRecorder:
    """Samples the execution world of a run into a :class:`Recording`.

    Args:
        session: the execution session; its world's bodies are read at every sample (the session
            rebuilds its robot body when the chain changes, so nothing is cached across bodies).
        limits: joint name -> :class:`~vkc_up.timing.JointLimits` of the robot's joints.
        rate_hz: samples per second of trajectory time.
    """

    def __init__(self, session: MotionSession, limits: Mapping[str, Any], rate_hz: float = 20.0) -> None:
        if not rate_hz > 0:
            raise RecordingError(f"recording rate must be > 0, got {rate_hz}")
        self.session = session
        self.rate_hz = float(rate_hz)
        self.joint_names = list(session.robot_joints)
        self._limits = [limits[n] for n in self.joint_names]
        self.nodes: list[Node] = []
        self.meshes: list[tuple[str, bytes]] = []
        self._node_index: dict[str, int] = {}
        self._mesh_index: dict[str, int] = {}
        self._bodies: dict[int, _BodyNodes] = {}
        self._t: list[float] = []
        self._poses: list[dict[int, np.ndarray]] = []
        self._action: list[int] = []
        self._q: list[np.ndarray] = []
        self._qd: list[np.ndarray] = []
        self.spans: list[ActionSpan] = []
        self.markers: list[Marker] = []
        self.clock = 0.0

    # ------------------------------------------------------------------ geometry
    def _mesh(self, filename: str) -> int:
        if filename not in self._mesh_index:
            try:
                data = Path(filename).read_bytes()
            except OSError:
                return -1
            self._mesh_index[filename] = len(self.meshes)
            self.meshes.append((Path(filename).suffix.lower(), data))
        return self._mesh_index[filename]

    def _index_body(self, body) -> _BodyNodes:
        import pybullet as pb

        w = self.session.world
        shapes = pb.getVisualShapeData(body.uid, physicsClientId=w.cid)
        if not shapes:  # a collision-only body (a box obstacle): draw its collision shapes
            shapes = [(body.uid, link, *c[2:7], (0.7, 0.7, 0.7, 1.0))
                      for link in body.link_refs
                      for c in pb.getCollisionShapeData(body.uid, link, physicsClientId=w.cid)]
        seen: dict[str, int] = {}
        nodes, links, lp, lq = [], [], [], []
        for _, link, gtype, dims, fname, pos, orn, rgba in shapes:
            if gtype not in _SHAPES:
                continue
            ref = body.link_refs[link]
            base = f"{ref.owner}:{ref.link}"
            k = seen[base] = seen.get(base, -1) + 1
            name = f"{base}#{k}"
            if name not in self._node_index:
                mesh = self._mesh(fname.decode()) if _SHAPES[gtype] == "mesh" else -1
                if _SHAPES[gtype] == "mesh" and mesh < 0:
                    continue
                self._node_index[name] = len(self.nodes)
                self.nodes.append(Node(name, ref.owner, _SHAPES[gtype], tuple(float(d) for d in dims),
                                       tuple(float(c) for c in rgba), mesh))
            nodes.append(self._node_index[name])
            links.append(link)
            lp.append(pos)
            lq.append(orn)
        return _BodyNodes(body, np.asarray(nodes, int), links, np.asarray(lp, float).reshape(-1, 3),
                          np.asarray(lq, float).reshape(-1, 4))

    # ------------------------------------------------------------------ sampling
    def _link_frames(self, bn: _BodyNodes) -> tuple[np.ndarray, np.ndarray]:
        import pybullet as pb

        w = self.session.world
        uniq = sorted(set(bn.links))
        frames: dict[int, tuple] = {}
        if -1 in uniq:
            frames[-1] = w.link_pose(bn.body, -1)
        rest = [i for i in uniq if i != -1]
        if rest:
            states = pb.getLinkStates(bn.body.uid, rest, computeForwardKinematics=1, physicsClientId=w.cid)
            frames.update({i: (st[4], st[5]) for i, st in zip(rest, states)})
        p = np.asarray([frames[i][0] for i in bn.links], float).reshape(-1, 3)
        q = np.asarray([frames[i][1] for i in bn.links], float).reshape(-1, 4)
        return p, q

    def _sample_poses(self) -> dict[int, np.ndarray]:
        """Node poses now: every body's the first time it is seen, the robot body's always (the
        others move only when the session reloads them, which makes a new body)."""
        world, robot = self.session.world, self.session.body
        live = {id(b) for b in world.bodies.values()}
        self._bodies = {k: v for k, v in self._bodies.items() if k in live}
        out: dict[int, np.ndarray] = {}
        for body in world.bodies.values():
            bn = self._bodies.get(id(body))
            if bn is None:
                bn = self._bodies[id(body)] = self._index_body(body)
            if bn.poses is None or body is robot:
                lp, lq = self._link_frames(bn)
                bn.poses = np.concatenate([lp + _rotate(lq, bn.local_p), _quat_mul(lq, bn.local_q)], axis=1)
            for k, n in enumerate(bn.nodes):
                out[int(n)] = bn.poses[k]
        return out

    def capture(self, action: int, q: Mapping[str, float] | None = None,
                qd: Mapping[str, float] | None = None) -> None:
        """Sample the world as it is now at the recorder's clock; ``q`` / ``qd`` give the robot's
        joint positions and velocities (default: the session's values, at rest)."""
        vals = self.session.vkc.q if q is None else q
        last_q = self._q[-1] if self._q else np.zeros(len(self.joint_names))
        self._t.append(self.clock)
        self._poses.append(self._sample_poses())
        self._action.append(action)
        self._q.append(np.array([vals.get(n, last_q[j]) for j, n in enumerate(self.joint_names)], float))
        self._qd.append(np.array([(qd or {}).get(n, 0.0) for n in self.joint_names], float))

    def still(self, action: int) -> None:
        """One sample of the world as it is now, then the clock moves on by one sample period."""
        self.capture(action)
        self.clock += 1.0 / self.rate_hz

    def _ee_position(self) -> tuple[float, float, float]:
        s = self.session
        p, _ = s.world.link_pose(s.body, s.ee_link)
        return tuple(float(v) for v in p)

    def trajectory(self, traj: Trajectory, index: int, action: str,
                   contacts: Sequence[Any] = ()) -> None:
        """Sample a timed trajectory of the robot body (driving the world along it) as action
        ``index``; ``contacts`` are the replay's :class:`~vkc_up.timing.replay.ReplayCollision` of
        it (times relative to its start), each made a marker. Leaves the body at the last sample."""
        s = self.session
        names = list(traj.joint_names)
        n = max(2, int(np.ceil(traj.duration * self.rate_hz)) + 1)
        ts = np.linspace(0.0, traj.duration, n)
        q, qd, *_ = traj.evaluate(ts)
        t0 = self.clock
        for c in contacts:
            qc, *_ = traj.evaluate(np.array([float(c.t)]))
            s.world.set_q_array(s.body, names, qc[0])
            self.markers.append(Marker(t0 + float(c.t), "contact", index,
                                       f"contact at t={t0 + float(c.t):.2f} s: {', '.join(c.contacts[:3])}",
                                       self._ee_position()))
        for k in range(n):
            s.world.set_q_array(s.body, names, q[k])
            self.clock = t0 + float(ts[k])
            self.capture(index, dict(zip(names, q[k])), dict(zip(names, qd[k])))
        self.spans.append(ActionSpan(index, action, t0, self.clock))
        self.clock += 1.0 / self.rate_hz

    def finish(self, actions: Sequence[tuple[int, str, str, str]], success: bool, reason: str) -> Recording:
        """Close the timeline with the plan's actions ``(index, action, status, reason)`` and the
        run's outcome; an action that failed before it moved gets a zero-length span and a marker
        at the end of the timeline, one that failed while moving a marker at its end."""
        spans = {a.index: a for a in self.spans}
        end = self._t[-1] if self._t else 0.0
        out = []
        for index, action, status, why in actions:
            span = spans.get(index) or ActionSpan(index, action, end, end)
            span.status, span.reason = status, why
            out.append(span)
            if status == "failed":
                self.markers.append(Marker(span.t1, "failure", index, f"action {index} {action} failed: {why}",
                                           self._ee_position()))
        n_nodes = len(self.nodes)
        poses = np.full((len(self._t), n_nodes, 7), np.nan)
        for i, row in enumerate(self._poses):
            for k, p in row.items():
                poses[i, k] = p
        return Recording(task=self.session.task.name, t=np.asarray(self._t, float), poses=poses,
                         action=np.asarray(self._action, int), joint_names=self.joint_names,
                         q=np.asarray(self._q).reshape(-1, len(self.joint_names)),
                         qd=np.asarray(self._qd).reshape(-1, len(self.joint_names)),
                         lower=np.array([lim.lower for lim in self._limits], float),
                         upper=np.array([lim.upper for lim in self._limits], float),
                         velocity=np.array([lim.velocity for lim in self._limits], float),
                         nodes=list(self.nodes), meshes=list(self.meshes), actions=out,
                         markers=sorted(self.markers, key=lambda m: m.t), success=success, reason=reason)

