"""The map from a VKC's joints and links to the robot / object joints and links they stand for.

Convention: ``q_vkc = sign * q_source + offset`` for every VKC joint. Owners:

* ``"virtual_base"``: the three virtual joints; sources ``"x"``, ``"y"``, ``"yaw"`` (the planar pose of the
  robot's root link in the world);
* ``"robot"``: the robot's own joints (sign +1);
* an object name: its joints (sign -1 on the inverted path, see :mod:`~vkc_up.kinematics.inversion`,
  +1 off the path);
* ``"attachment:<object>"``: a revolute / prismatic attachment joint (no source: its value is the
  grasp's own freedom, 0 at the grasp transform).

The JSON file (:meth:`JointMap.save`) holds ``{"version", "root_link", "ee_link", "tip_link",
"joint_names", "joints": {vkc joint: {"owner", "source", "sign", "offset", "type", "lower", "upper",
"velocity"}}, "links": {vkc link: {"owner", "source"}}, "attached": [objects, bottom first],
"mimic": {vkc joint: {"joint", "multiplier", "offset"}}}``; a mimic joint (a gripper's second finger)
is not in ``joint_names``: its value is ``multiplier * q[joint] + offset``.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path

from vkc_up import input_files
from vkc_up.errors import KinematicsError

VERSION = 1


@dataclass
class JointMapEntry:
    """One VKC joint.

    Attributes:
        owner: ``"virtual_base"``, ``"robot"``, an object name or ``"attachment:<object>"``.
        source: the joint (or base coordinate) it stands for, ``None`` for an attachment joint.
        sign, offset: ``q_vkc = sign * q_source + offset``.
        type: URDF joint type in the VKC.
        lower, upper, velocity: limits in the VKC convention (``None`` if unlimited / unknown).
    """

    owner: str
    source: str | None
    sign: int = 1
    offset: float = 0.0
    type: str = "revolute"
    lower: float | None = None
    upper: float | None = None
    velocity: float | None = None


@dataclass
class LinkMapEntry:
    """One VKC link: its owner and the source link (``None`` for links the VKC adds)."""

    owner: str
    source: str | None


@dataclass
class JointMap:
    """Joint and link map of one VKC (see the module docstring)."""

    joint_names: list[str]
    joints: dict[str, JointMapEntry]
    links: dict[str, LinkMapEntry]
    root_link: str = "world"
    ee_link: str = ""
    tip_link: str = ""
    attached: list[str] = field(default_factory=list)
    #: mimic joint -> ``{"joint": driver, "multiplier": m, "offset": c}``
    mimic: dict[str, dict] = field(default_factory=dict)

    # ------------------------------------------------------------- conversions
    def vkc_joint(self, owner: str, source: str) -> str:
        """The VKC joint standing for ``source`` of ``owner``.

        Raises:
            KinematicsError: no VKC joint stands for it.
        """
        for name, e in self.joints.items():
            if e.owner == owner and e.source == source:
                return name
        raise KinematicsError(f"no VKC joint stands for joint {source!r} of {owner!r}")

    def to_vkc(self, owner: str, source: str, value: float) -> tuple[str, float]:
        """``(vkc joint, vkc value)`` for a source joint value (e.g. a door's ``opened`` angle)."""
        name = self.vkc_joint(owner, source)
        e = self.joints[name]
        return name, e.sign * float(value) + e.offset

    def to_source(self, q_vkc: Mapping[str, float]) -> dict[str, dict[str, float]]:
        """``{owner: {source joint: value}}`` for VKC joint values (attachment joints are skipped)."""
        out: dict[str, dict[str, float]] = {}
        for name, value in q_vkc.items():
            e = self.joints.get(name)
            if e is None:
                raise KinematicsError(f"{name!r} is not a joint of this VKC")
            if e.source is None:
                continue
            out.setdefault(e.owner, {})[e.source] = (float(value) - e.offset) / e.sign
        return out

    # ------------------------------------------------------------- JSON
    def to_dict(self) -> dict:
        """Plain-JSON form."""
        return {
            "version": VERSION,
            "root_link": self.root_link,
            "ee_link": self.ee_link,
            "tip_link": self.tip_link,
            "attached": list(self.attached),
            "joint_names": list(self.joint_names),
            "joints": {k: asdict(v) for k, v in self.joints.items()},
            "links": {k: asdict(v) for k, v in self.links.items()},
            "mimic": {k: dict(v) for k, v in self.mimic.items()},
        }

    @classmethod
    def from_dict(cls, d: Mapping) -> "JointMap":
        """Inverse of :meth:`to_dict`."""
        try:
            return cls(
                joint_names=list(d["joint_names"]),
                joints={k: JointMapEntry(**v) for k, v in d["joints"].items()},
                links={k: LinkMapEntry(**v) for k, v in d["links"].items()},
                root_link=d.get("root_link", "world"),
                ee_link=d.get("ee_link", ""),
                tip_link=d.get("tip_link", ""),
                attached=list(d.get("attached", [])),
                mimic={k: dict(v) for k, v in d.get("mimic", {}).items()},
            )
        except (KeyError, TypeError) as err:
            raise KinematicsError(f"malformed joint map: {err}") from None

    def save(self, path: str | os.PathLike) -> Path:
        """Write the JSON file (whole or not at all)."""
        from vkc_up.atomic_io import write_text_atomic

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        return write_text_atomic(path, json.dumps(self.to_dict(), indent=2) + "\n")

    @classmethod
    def load(cls, path: str | os.PathLike) -> "JointMap":
        """Read a JSON file written by :meth:`save`."""
        try:
            data = json.loads(input_files.read_text(path, "joint map", input_files.MAX_ROBOT_FILE_BYTES,
                                                    KinematicsError))
        except json.JSONDecodeError as err:
            raise KinematicsError(f"{path}: cannot read joint map: {err}") from None
        return cls.from_dict(data)
