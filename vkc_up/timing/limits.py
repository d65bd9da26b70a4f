"""Per-joint kinematic limits for time parameterisation.

A :class:`JointLimits` holds, for one joint *name*, the position interval and the velocity,
acceleration and jerk bounds (symmetric, SI units: m, m/s, m/s², m/s³ for prismatic joints; rad, rad/s,
rad/s², rad/s³ for revolute ones). :func:`build_limits` composes them for a virtual kinematic chain from
four sources, later sources overriding earlier ones field by field:

1. the URDF (``<limit lower upper velocity>`` of arm and object joints; URDF has no acceleration or jerk),
2. the virtual base settings (:class:`BaseLimitSettings`, for the planar base joints x, y, yaw),
3. object joint limits (an articulated object's joint may carry its own limits),
4. user overrides.

Acceleration and jerk missing after that are filled from :class:`LimitDefaults` when set. A limit that is
still missing, NaN, infinite or not positive raises :class:`~vkc_up.errors.TimingError` naming the joint.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vkc_up.errors import TimingError

_RATE_FIELDS = ("velocity", "acceleration", "jerk")
_ALL_FIELDS = ("lower", "upper", "velocity", "acceleration", "jerk")


@dataclass(frozen=True)
class JointLimits:
    """Kinematic limits of one joint.

    Attributes:
        name: Joint name (as in the VKC / URDF).
        lower: Lowest position (``-inf`` for a continuous joint).
        upper: Highest position (``+inf`` for a continuous joint).
        velocity: Largest absolute velocity, > 0.
        acceleration: Largest absolute acceleration, > 0.
        jerk: Largest absolute jerk, > 0 (used by the Ruckig backend and its verification).
    """

    name: str
    lower: float
    upper: float
    velocity: float
    acceleration: float
    jerk: float

    def __post_init__(self) -> None:
        for f in _RATE_FIELDS:
            value = getattr(self, f)
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise TimingError(f"joint '{self.name}': {f} limit {value!r} is not a number") from None
            if not math.isfinite(value) or value <= 0.0:
                raise TimingError(
                    f"joint '{self.name}': {f} limit must be finite and > 0, got {value!r}"
                )
            object.__setattr__(self, f, value)
        for f in ("lower", "upper"):
            value = getattr(self, f)
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise TimingError(
                    f"joint '{self.name}': {f} position limit {value!r} is not a number"
                ) from None
            if math.isnan(value):
                raise TimingError(f"joint '{self.name}': {f} position limit is NaN")
            object.__setattr__(self, f, value)
        if not self.lower < self.upper:
            raise TimingError(
                f"joint '{self.name}': lower position limit {self.lower} is not below upper {self.upper}"
            )

    def scaled(self, velocity: float = 1.0, acceleration: float = 1.0, jerk: float = 1.0) -> JointLimits:
        """A copy with the rate limits multiplied by the given factors (position limits unchanged)."""
        return JointLimits(
            self.name,
            self.lower,
            self.upper,
            self.velocity * velocity,
            self.acceleration * acceleration,
            self.jerk * jerk,
        )


@dataclass(frozen=True)
class BaseLimitSettings:
    """Limits of the virtual planar base joints (x, y prismatic, yaw revolute).

    The defaults are conservative values for a Husky-class base, not the authors' virtual-joint URDF
    (which declares velocity 5 for every virtual joint): 1 m/s, 1 m/s², 5 m/s³ linear; 1.5 rad/s,
    2 rad/s², 10 rad/s³ angular; x, y within ±10 m, yaw unbounded (the base turns freely).

    Attributes:
        linear_velocity: Base x / y velocity bound, m/s.
        linear_acceleration: Base x / y acceleration bound, m/s².
        linear_jerk: Base x / y jerk bound, m/s³.
        angular_velocity: Base yaw velocity bound, rad/s.
        angular_acceleration: Base yaw acceleration bound, rad/s².
        angular_jerk: Base yaw jerk bound, rad/s³.
        xy_bound: Base x and y lie in [-xy_bound, xy_bound], m.
        yaw_bounds: Base yaw interval, rad.
    """

    linear_velocity: float = 1.0
    linear_acceleration: float = 1.0
    linear_jerk: float = 5.0
    angular_velocity: float = 1.5
    angular_acceleration: float = 2.0
    angular_jerk: float = 10.0
    xy_bound: float = 10.0
    yaw_bounds: tuple[float, float] = (-math.inf, math.inf)

    def limits_for(self, x: str, y: str, yaw: str) -> dict[str, dict[str, float]]:
        """Field dictionaries for the three base joints, keyed by their names."""
        lin = {
            "lower": -self.xy_bound,
            "upper": self.xy_bound,
            "velocity": self.linear_velocity,
            "acceleration": self.linear_acceleration,
            "jerk": self.linear_jerk,
        }
        ang = {
            "lower": self.yaw_bounds[0],
            "upper": self.yaw_bounds[1],
            "velocity": self.angular_velocity,
            "acceleration": self.angular_acceleration,
            "jerk": self.angular_jerk,
        }
        return {x: dict(lin), y: dict(lin), yaw: dict(ang)}


@dataclass(frozen=True)
class LimitDefaults:
    """Fill-ins for limits the URDF cannot carry.

    URDF declares velocity but neither acceleration nor jerk. ``None`` means "no default": a joint
    without that limit from any source then raises :class:`TimingError`.

    Attributes:
        acceleration: Acceleration bound for joints that have none, or None.
        jerk: Jerk bound for joints that have none, or None.
        velocity: Velocity bound for joints that have none (URDF velocity 0 means "unset"), or None.
    """

    acceleration: float | None = None
    jerk: float | None = None
    velocity: float | None = None


def _fields_of(joint: str, source: Any, where: str) -> dict[str, float]:
    """Read limit fields from a mapping or an object (``.lower`` … or ``.limit.lower`` …)."""
    out: dict[str, float] = {}
    if source is None:
        return out
    if isinstance(source, JointLimits):
        return {f: getattr(source, f) for f in _ALL_FIELDS}
    if isinstance(source, (tuple, list)):  # (lower, upper[, velocity[, acceleration[, jerk]]])
        if not 2 <= len(source) <= 5:
            raise TimingError(
                f"joint '{joint}': limit tuple from {where} has {len(source)} entries, expected 2-5"
            )
        source = dict(zip(_ALL_FIELDS, source))
    holders = [source]
    limit_attr = source.get("limit") if isinstance(source, Mapping) else getattr(source, "limit", None)
    if limit_attr is not None:
        holders.append(limit_attr)
    for holder in holders:
        for f in _ALL_FIELDS:
            if isinstance(holder, Mapping):
                value = holder.get(f)
            else:
                value = getattr(holder, f, None)
            if value is None:
                continue
            try:
                out[f] = float(value)
            except (TypeError, ValueError):
                raise TimingError(
                    f"joint '{joint}': {f} limit {value!r} from {where} is not a number"
                ) from None
    return out


def build_limits(
    joint_names: Sequence[str],
    urdf: Mapping[str, Any] | None = None,
    *,
    base_joints: Sequence[str] | None = None,
    base: BaseLimitSettings | None = None,
    objects: Mapping[str, Any] | None = None,
    overrides: Mapping[str, Any] | None = None,
    defaults: LimitDefaults | None = None,
) -> dict[str, JointLimits]:
    """Compose the limits of every named joint.

    Args:
        joint_names: The joints that need limits (e.g. ``VirtualKinematicChain.joint_names``).
        urdf: Joint name -> URDF limits: a mapping with keys ``lower``, ``upper``, ``velocity`` (and
            optionally ``acceleration``, ``jerk``), an object with those attributes or a ``limit``
            attribute holding them (``KinematicTree.joints`` values), or a tuple ``(lower, upper,
            velocity)`` as ``VirtualKinematicChain.limits()`` returns. ``None`` entries count as absent;
            a URDF velocity of 0 means unset.
        base_joints: Names of the virtual base joints in the order (x, y, yaw), or None if the chain has
            no virtual base.
        base: Base settings applied to ``base_joints``; defaults to :class:`BaseLimitSettings()`.
        objects: Joint name -> limits of articulated-object joints (same forms as ``urdf``).
        overrides: Joint name -> user limits (same forms); override every other source.
        defaults: Fill-ins for missing acceleration / jerk / velocity.

    Returns:
        Joint name -> :class:`JointLimits`, in ``joint_names`` order.

    Raises:
        TimingError: A joint has a limit missing, NaN or ≤ 0, a base joint list is not 3 long, or an
            override names a joint that is not in ``joint_names``.
    """
    names = list(joint_names)
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise TimingError(f"joint names repeat: {dup}")
    merged: dict[str, dict[str, float]] = {n: {} for n in names}
    if urdf:
        for n in names:
            fields = _fields_of(n, urdf.get(n), "the URDF")
            if fields.get("velocity") == 0.0:  # URDF velocity 0 means "not given"
                fields.pop("velocity")
            merged[n].update(fields)
    if base_joints is not None:
        _merge_base(merged, base_joints, base if base is not None else BaseLimitSettings())
    for label, source in (("object limits", objects), ("overrides", overrides)):
        if source:
            _merge_named(merged, source, label)
    d = defaults if defaults is not None else LimitDefaults()
    return {n: _completed(n, merged[n], d) for n in names}


def _merge_base(merged: dict[str, dict[str, float]], base_joints: Sequence[str], settings: BaseLimitSettings) -> None:
    if len(base_joints) != 3:
        raise TimingError(f"base_joints must name (x, y, yaw), got {list(base_joints)}")
    for n, fields in settings.limits_for(*base_joints).items():
        if n not in merged:
            raise TimingError(f"base joint '{n}' is not one of the chain's joints {list(merged)}")
        merged[n].update(fields)


def _merge_named(merged: dict[str, dict[str, float]], source: Mapping[str, Any], label: str) -> None:
    """Object limits or overrides: every name must be one of the chain's joints."""
    for n, value in source.items():
        if n not in merged:
            raise TimingError(f"{label} name joint '{n}', which is not one of the chain's joints {list(merged)}")
        merged[n].update(_fields_of(n, value, label))


def _completed(n: str, fields: dict[str, float], d: LimitDefaults) -> JointLimits:
    """The limits of joint ``n``: ``fields`` with the defaults filled in, every rate present."""
    for f in _RATE_FIELDS:
        if f not in fields and getattr(d, f) is not None:
            fields[f] = float(getattr(d, f))
    missing = [f for f in _RATE_FIELDS if f not in fields]
    if missing:
        raise TimingError(
            f"joint '{n}': no {', '.join(missing)} limit from the URDF, base settings, object limits,"
            " overrides or defaults"
        )
    return JointLimits(
        n,
        fields.get("lower", -math.inf),
        fields.get("upper", math.inf),
        fields["velocity"],
        fields["acceleration"],
        fields["jerk"],
    )


def check_limits_cover(joint_names: Sequence[str], limits: Mapping[str, JointLimits]) -> list[JointLimits]:
    """The limits of ``joint_names`` in order; raise TimingError naming the first joint without one."""
    out = []
    for n in joint_names:
        lim = limits.get(n)
        if lim is None:
            raise TimingError(f"joint '{n}' has no limits (limits are given for {sorted(limits)})")
        if not isinstance(lim, JointLimits):
            fields = _fields_of(n, lim, "limits")
            missing = [f for f in _RATE_FIELDS if f not in fields]
            if missing:
                raise TimingError(f"joint '{n}': no {', '.join(missing)} limit")
            lim = JointLimits(
                n,
                fields.get("lower", -math.inf),
                fields.get("upper", math.inf),
                fields["velocity"],
                fields["acceleration"],
                fields["jerk"],
            )
        out.append(lim)
    return out


@dataclass(frozen=True)
class LimitArrays:
    """Limits of an ordered joint list as numpy arrays (internal convenience)."""

    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray = field(repr=False)

    @classmethod
    def of(cls, joint_names: Sequence[str], limits: Mapping[str, JointLimits]) -> LimitArrays:
        lims = check_limits_cover(joint_names, limits)
        return cls(
            tuple(joint_names),
            np.array([lim.lower for lim in lims]),
            np.array([lim.upper for lim in lims]),
            np.array([lim.velocity for lim in lims]),
            np.array([lim.acceleration for lim in lims]),
            np.array([lim.jerk for lim in lims]),
        )
