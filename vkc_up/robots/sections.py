"""Assembling a :class:`~vkc_up.robots.description.RobotDescription` from a robot file's parsed YAML.

Each section is read by one function that checks it against the URDF's tree and raises a one-line
:class:`~vkc_up.errors.RobotError` naming the file and key; :func:`description` calls them in the
order in which each needs the previous ones (tree, SRDF, group, EE, base, postures, limits).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from vkc_up.kinematics import se3
from vkc_up.kinematics.tree import KinematicTree
from vkc_up.robots import schema
from vkc_up.errors import RobotError, VkcError, brief
from vkc_up.robots.model import (
    DEFAULT_LIMITS,
    BaseSpec,
    CollisionOverride,
    Hand,
    RateLimits,
    RobotDescription,
    Shape,
    ToolFrame,
)
from vkc_up.robots.schema import Where
from vkc_up.robots.srdf import Srdf, group_joints, parse_srdf, usable_states, validate_srdf

#: Prefix of a built-in generated model (:func:`vkc_up.kinematics.models.robot_model`).
BUILTIN_PREFIX = "vkc_up:"
#: Root link names that mean "this URDF is bolted to the world".
WORLD_ROOTS = ("world", "map", "odom")

#: Colour of the visual override shapes (a dark grey part such as a pedestal).
OVERRIDE_RGBA = (0.25, 0.25, 0.28, 1.0)

#: Values a joint may take at most this far outside its limits (rounding in hand-written files).
LIMIT_TOLERANCE = 1e-9


def urdf_tree(ref: str, base_dir: Path, where: Where) -> tuple[KinematicTree, Path | None]:
    """Load the URDF a robot file names (forms of ``ref``: :mod:`vkc_up.robots.description`)."""
    from vkc_up.kinematics.urdf_io import load_urdf
    from vkc_up.kinematics.urdf_source import resolve_urdf_reference

    try:
        if ref.startswith(BUILTIN_PREFIX):
            from vkc_up.kinematics.models import robot_model

            return robot_model(ref[len(BUILTIN_PREFIX):]), None
        path, tried = resolve_urdf_reference(ref, base_dir)
        if not os.path.lexists(path):  # a special file is there: the reader names what it is
            raise _not_found("URDF", ref, tried, where)
        return free_root(load_urdf(path)), path
    except RobotError:
        raise
    except VkcError as err:
        raise where.error(str(err)) from None


def free_root(tree: KinematicTree) -> KinematicTree:
    """The tree without a ``world`` root: a geometry-less root of :data:`WORLD_ROOTS` joined by one
    fixed joint to the robot's base link (as ``ur_description`` ships 8 of its 9 URDFs) is dropped, and
    the virtual base takes the world joint's place (its origin gives way to the base pose and
    ``base.z``). Any other tree is returned as it is."""
    root = tree.links[tree.root]
    kids = tree.child_joints[tree.root]
    if (tree.root.lower() not in WORLD_ROOTS or len(kids) != 1 or kids[0].type != "fixed"
            or root.visuals or root.collisions):
        return tree
    world_joint = kids[0]
    out = KinematicTree([link for n, link in tree.links.items() if n != tree.root],
                        [j for j in tree.joints.values() if j.name != world_joint.name],
                        name=tree.name, source=tree.source)
    out.materials = tree.materials
    return out


def _not_found(what: str, ref: str, tried: list, where: Where) -> RobotError:
    """The one-line error for a file reference that resolves to no file; a ``package://`` URI whose
    package is found nowhere says how to get it instead of listing guesses."""
    from vkc_up.kinematics.urdf_source import PACKAGE_PREFIX, installed_share_dir, ros_package_dirs

    if ref.startswith(PACKAGE_PREFIX):
        pkg = ref[len(PACKAGE_PREFIX):].partition("/")[0]
        if installed_share_dir(pkg) is None and pkg not in ros_package_dirs():
            return where.error(f"{what} {brief(ref)}: package {pkg!r} is not installed (pip install {pkg}, "
                               f"or vkc_up[robots] for the shipped robots) nor on ROS_PACKAGE_PATH")
    return where.error(f"{what} {brief(ref)} not found (tried {', '.join(map(str, tried[:3]))})")


def load_srdf(ref: Any, base_dir: Path, where: Where) -> Srdf:
    """Parse the SRDF a robot file names (checked against the URDF by :func:`check_srdf`)."""
    from vkc_up.kinematics.urdf_source import resolve_urdf_reference

    path, tried = resolve_urdf_reference(schema.string(ref, where), base_dir)
    if not os.path.lexists(path):  # a special file is there: the reader names what it is
        raise _not_found("SRDF", ref, tried, where)
    return parse_srdf(path)


def check_srdf(srdf: Srdf | None, tree: KinematicTree, data: Mapping[str, Any]) -> tuple[str, ...]:
    """Check the SRDF against the URDF, strictly for the groups the robot file uses (its ``group``
    and the hand's end-effector group); the warnings of the rest and of the skipped elements."""
    if srdf is None:
        return ()
    used = tuple(v for v in (data.get("group"), _hand_group_name(srdf, data)) if isinstance(v, str))
    return (*srdf.warnings, *validate_srdf(srdf, tree, used))


def _hand_group_name(srdf: Srdf, data: Mapping[str, Any]) -> str | None:
    hand = data.get("hand")
    if isinstance(hand, Mapping) and isinstance(hand.get("end_effector"), str):
        return next((e.group for e in srdf.end_effectors if e.name == hand["end_effector"]), None)
    return None


def resolve_group(value: Any, srdf: Srdf | None, tree: KinematicTree, where: Where) -> tuple[str, ...]:
    """The group's movable joints from an SRDF group name or a joint list."""
    if isinstance(value, str):
        if srdf is None:
            raise where.error(f"names SRDF group {brief(value)} but the robot file has no srdf")
        joints = group_joints(srdf, value, tree)
    else:
        joints = schema.names(value, where)
        for j in joints:
            if j not in tree.joints:
                raise where.error(f"joint {brief(j)} is not a joint of the URDF")
            if not tree.joints[j].movable:
                raise where.error(f"joint {j!r} is a fixed joint")
    if not joints:
        raise where.error("the group has no movable joint")
    return joints


def _shape(value: Any, where: Where) -> Shape:
    m = schema.mapping(value, where, schema.SHAPE_KEYS)
    kinds = [k for k in ("box", "cylinder", "sphere") if k in m]
    if len(kinds) != 1:
        raise where.error("a shape needs exactly one of box: [x, y, z], cylinder: [radius, length], sphere: radius")
    kind = kinds[0]
    if kind == "sphere":
        size = (schema.number(m[kind], where / kind, positive=True),)
    else:
        size = schema.vector(m[kind], where / kind, 3 if kind == "box" else 2)
        if not all(s > 0 for s in size):
            raise (where / kind).error(f"sizes must be > 0, got {brief(list(size))}")
    origin = se3.xyz_rpy_to_matrix(schema.vector(m.get("xyz", (0, 0, 0)), where / "xyz"),
                                   schema.vector(m.get("rpy", (0, 0, 0)), where / "rpy"))
    return Shape(kind, size, origin, schema.flag(m.get("visual", False), where / "visual"))


def _collision_overrides(value: Any, tree: KinematicTree, where: Where) -> dict[str, CollisionOverride]:
    out = {}
    for link, spec in schema.mapping(value, where).items():
        w = where / link
        if link not in tree.links:
            raise w.error(f"link {brief(link)} is not a link of the URDF")
        if isinstance(spec, list):
            out[link] = CollisionOverride(tuple(_shape(s, w / str(i)) for i, s in enumerate(spec)), replace=True)
        else:
            m = schema.mapping(spec, w, ("add",))
            shapes = m.get("add")
            if not isinstance(shapes, list):
                raise (w / "add").error(f"expected a list of shapes, got {brief(shapes)}")
            out[link] = CollisionOverride(tuple(_shape(s, w / "add" / str(i)) for i, s in enumerate(shapes)),
                                          replace=False)
    return out


def _apply_mimic(value: Any, tree: KinematicTree, where: Where) -> KinematicTree:
    """The tree with the file's ``mimic`` couplings: ``{joint: {joint: driver, multiplier, offset}}``,
    the URDF's ``<mimic>`` for a joint the URDF leaves independent (example-robot-data's TIAGo has
    the Hey5's finger segments as free joints, where the hand's three motors drive them)."""
    from vkc_up.kinematics.tree import Mimic

    entries = schema.mapping(value, where)
    couplings = {}
    for name, spec in entries.items():
        w = where / name
        m = schema.mapping(spec, w, schema.MIMIC_KEYS)
        if "joint" not in m:
            raise w.error("needs 'joint': the joint it follows")
        driver = schema.string(m["joint"], w / "joint")
        for n, role in ((name, "coupled joint"), (driver, "driver")):
            j = tree.joints.get(n)
            if j is None or not j.movable:
                raise w.error(f"the {role} {brief(n)} is not a movable joint of the URDF")
            if j.mimic is not None:
                raise w.error(f"the {role} {brief(n)} already mimics {brief(j.mimic.joint)} in the URDF")
        if driver == name or driver in entries:
            raise w.error(f"the driver {brief(driver)} must be an independent joint, not itself coupled")
        couplings[name] = Mimic(driver, schema.number(m.get("multiplier", 1.0), w / "multiplier"),
                                schema.number(m.get("offset", 0.0), w / "offset"))
    if not couplings:
        return tree
    tree = tree.copy()
    for name, mimic in couplings.items():
        tree.joints[name].mimic = mimic
    # rebuilt, so the tree's lists of independent and mimic joints follow the couplings
    out = KinematicTree(tree.links.values(), tree.joints.values(), name=tree.name, source=tree.source)
    out.frame_links, out.materials = tree.frame_links, tree.materials
    return out


def _override_material():
    import yourdfpy

    # PyBullet rejects a <material> without a name
    return yourdfpy.Material(name="vkc_robot_override", color=yourdfpy.Color(rgba=np.asarray(OVERRIDE_RGBA)))


def _apply_collision(tree: KinematicTree, overrides: Mapping[str, CollisionOverride]) -> KinematicTree:
    import yourdfpy

    if not overrides:
        return tree
    tree = tree.copy()
    for link, ov in overrides.items():
        collisions = [] if ov.replace else list(tree.links[link].collisions)
        for s in ov.shapes:
            if s.kind == "box":
                geom = yourdfpy.Geometry(box=yourdfpy.Box(size=np.asarray(s.size, dtype=float)))
            elif s.kind == "cylinder":
                geom = yourdfpy.Geometry(cylinder=yourdfpy.Cylinder(radius=s.size[0], length=s.size[1]))
            else:
                geom = yourdfpy.Geometry(sphere=yourdfpy.Sphere(radius=s.size[0]))
            collisions.append(yourdfpy.Collision(name=None, origin=s.origin.copy(), geometry=geom))
            if s.visual:
                tree.links[link].visuals.append(yourdfpy.Visual(name=None, origin=s.origin.copy(), geometry=geom,
                                                                material=_override_material()))
        tree.links[link].collisions = collisions
    return tree


def _ee_link(value: Any, tree: KinematicTree, group: tuple[str, ...], where: Where) -> str:
    ee = schema.string(value, where)
    if ee not in tree.links:
        raise where.error(f"link {brief(ee)} is not a link of the URDF")
    on_path = set()
    link = ee
    while link in tree.parent_joint:
        j = tree.parent_joint[link]
        on_path.add(j.name)
        link = j.parent
    off = [j for j in group if j not in on_path]
    if off:
        raise where.error(f"end-effector {ee!r} is outside the group's chain: group joint {off[0]!r} "
                          f"does not move it ({len(off)} of {len(group)} group joints do not)")
    return ee


#: the farthest a tool frame may be from its link, m (a hand's tool point is centimetres away; reach and
#: layout computations scale with it)
MAX_TCP_OFFSET_M = 10.0


def _tool(value: Any, where: Where) -> ToolFrame:
    m = schema.mapping(value, where, schema.TOOL_KEYS)
    xyz = schema.vector(m.get("xyz", (0, 0, 0)), where / "xyz")
    if float(np.linalg.norm(xyz)) > MAX_TCP_OFFSET_M:
        raise (where / "xyz").error(f"the tool frame is {float(np.linalg.norm(xyz)):.3g} m from its link, "
                                    f"more than the cap of {MAX_TCP_OFFSET_M:g} m")
    tcp = se3.xyz_rpy_to_matrix(xyz, schema.vector(m.get("rpy", (0, 0, 0)), where / "rpy"))
    approach = schema.unit(m.get("approach", (1, 0, 0)), where / "approach")
    closing = schema.unit(m.get("closing", (0, 1, 0)), where / "closing")
    if abs(float(np.dot(approach, closing))) > 1e-6:
        raise where.error("approach and closing axes must be perpendicular")
    return ToolFrame(tcp, approach, closing)


def _base(value: Any, tree: KinematicTree, srdf: Srdf | None, group: tuple[str, ...], where: Where) -> BaseSpec:
    m = schema.mapping(value, where, schema.BASE_KEYS)
    link = schema.string(m.get("link", tree.root), where / "link")
    if link not in tree.links:
        raise (where / "link").error(f"link {brief(link)} is not a link of the URDF")
    if tree.root.lower() in WORLD_ROOTS:  # one free_root could not drop (geometry, a movable joint)
        j = tree.child_joints[tree.root][0] if tree.child_joints[tree.root] else None
        how = f" by {j.type} joint {j.name!r}" if j is not None else ""
        raise (where / "link").error(
            f"a planar base needs a free root, but the URDF's root {tree.root!r} holds the robot{how} "
            "(a geometry-less world link joined by one fixed joint is dropped; this one is not)")
    if link != tree.root:
        raise (where / "link").error(f"link {link!r} is not the URDF's root {tree.root!r}; the virtual base "
                                     "moves the root link")
    for v in (srdf.virtual_joints if srdf is not None else ()):
        # planar, floating or fixed: the virtual planar base takes its place, so it must hold the root
        if v.child_link != link:
            raise (where / "link").error(
                f"the SRDF's virtual_joint {v.name!r} (line {v.line}) holds link {v.child_link!r}, but the "
                f"virtual base moves the URDF's root {link!r}")
    replaces = schema.names(m.get("replaces", []), where / "replaces")
    for j in replaces:
        if j not in tree.joints:
            raise (where / "replaces").error(f"joint {brief(j)} is not a joint of the URDF")
        if j in group:
            raise (where / "replaces").error(f"joint {j!r} is in the planning group")
    return BaseSpec(link, schema.number(m.get("z", 0.0), where / "z"), replaces)


def _check_values(values: Mapping[str, float], tree: KinematicTree, allowed: tuple[str, ...], what: str,
                  where: Where) -> None:
    for name, v in values.items():
        if name not in allowed:
            raise (where / name).error(f"joint {brief(name)} is not {what}")
        j = tree.joints[name]
        lo = -np.inf if j.lower is None else j.lower
        hi = np.inf if j.upper is None else j.upper
        if not lo - LIMIT_TOLERANCE <= v <= hi + LIMIT_TOLERANCE:
            raise (where / name).error(f"value {v:g} is outside the joint limits [{lo:g}, {hi:g}]")


def _without_mimics(values: dict[str, float], tree: KinematicTree, where: Where) -> dict[str, float]:
    """``values`` without its mimic joints, each of which must agree with its driver's value there."""
    out = {n: v for n, v in values.items() if n not in tree.mimic_joint_names}
    for n in values:
        if n in tree.mimic_joint_names:
            m = tree.joints[n].mimic
            want = float(m.value(out.get(m.joint, _clip_zero(tree, m.joint))))
            if abs(values[n] - want) > 1e-6:
                raise (where / n).error(f"joint {n!r} mimics {m.joint!r} and follows it: its value there is "
                                        f"{want:g}, not {values[n]:g} (set {m.joint!r} instead)")
    return out


def _clip_zero(tree: KinematicTree, name: str) -> float:
    j = tree.joints[name]
    lo = -np.inf if j.lower is None else j.lower
    hi = np.inf if j.upper is None else j.upper
    return float(np.clip(0.0, lo, hi))


def _srdf_configurations(srdf: Srdf | None, tree: KinematicTree, group: tuple[str, ...]) -> dict[str, dict[str, float]]:
    """The SRDF group states as configurations of the planning group: a state of joints of the group,
    or the group's part of a state that sets every group joint (a state of a larger group such as
    arm + hand; its other joints keep their held values)."""
    configs: dict[str, dict[str, float]] = {}
    for s in (usable_states(srdf, tree) if srdf is not None else ()):
        values = s.as_dict()
        if values and all(n in group for n in values):
            configs[s.name] = values
        elif all(n in values for n in group):
            configs[s.name] = {n: values[n] for n in group}
    return configs


def _postures(data: Mapping[str, Any], tree: KinematicTree, srdf: Srdf | None, group: tuple[str, ...],
              hand: Hand | None, where: Where) -> tuple[dict, dict, dict]:
    """(home, held, configurations); the hand is held open unless ``start`` says otherwise."""
    others = tuple(n for n in tree.movable_joint_names if n not in group)
    start = schema.joint_values(data.get("start"), where / "start")
    start = _without_mimics(start, tree, where / "start")
    _check_values(start, tree, others, "a movable joint outside the group", where / "start")
    opened = dict(hand.open) if hand is not None else {}
    held = {n: start.get(n, opened.get(n, _clip_zero(tree, n))) for n in others}
    configs = _srdf_configurations(srdf, tree, group)
    w = where / "configurations"
    for name, values in schema.mapping(data.get("configurations"), w).items():
        configs[name] = schema.joint_values(values, w / name)
    for name, values in configs.items():
        _check_values(values, tree, group, "in the planning group", w / name)
    home_value = data.get("home")
    if isinstance(home_value, str):  # the name of a configuration (an SRDF group state, say)
        if home_value not in configs:
            raise (where / "home").error(f"names configuration {brief(home_value)}, which is none of "
                                         f"{', '.join(configs) or 'no configuration'}")
        home_given = configs[home_value]
    else:
        home_given = schema.joint_values(home_value, where / "home")
        _check_values(home_given, tree, group, "in the planning group", where / "home")
    base = configs.get("home", {})
    home = {n: home_given.get(n, base.get(n, _clip_zero(tree, n))) for n in group}
    return home, held, configs


def _limits(value: Any, group: tuple[str, ...], where: Where) -> dict[str, RateLimits]:
    out = {}
    for name, spec in schema.mapping(value, where).items():
        w = where / name
        if name != schema.DEFAULT_LIMITS and name not in group:
            raise w.error(f"joint {brief(name)} is not in the planning group")
        m = schema.mapping(spec, w, schema.LIMIT_KEYS)
        out[name] = RateLimits(**{k: schema.number(v, w / k, positive=True) for k, v in m.items()})
    return out


def srdf_disabled_pairs(srdf: Srdf | None, tree: KinematicTree) -> tuple[tuple[str, str, str], ...]:
    """``(link1, link2, reason)`` the SRDF disables: its ``disable_collisions`` pairs, every pair of a
    ``disable_default_collisions`` link with a link with collision geometry, less the
    ``enable_collisions`` pairs (MoveIt 2: enabling wins)."""
    if srdf is None:
        return ()
    enabled = {frozenset((e.link1, e.link2)) for e in srdf.enabled_collisions}
    out: dict[frozenset, tuple[str, str, str]] = {}
    for d in srdf.disabled_collisions:
        out.setdefault(frozenset((d.link1, d.link2)), (d.link1, d.link2, d.reason))
    solid = [n for n, link in tree.links.items() if link.collisions]
    for rule in srdf.default_disabled:
        for other in solid:
            if other != rule.name:
                out.setdefault(frozenset((rule.name, other)), (rule.name, other, rule.reason or "Default"))
    return tuple(v for k, v in out.items() if k not in enabled)


def _check_velocities(tree: KinematicTree, group: tuple[str, ...], limits, where: Where) -> None:
    """Every group joint needs a velocity limit > 0 for timing: refused here, not at the first timed path."""
    for name in group:
        lim = limits.get(name) or limits.get(DEFAULT_LIMITS)
        velocity = lim.velocity if lim is not None and lim.velocity is not None else tree.joints[name].velocity
        if velocity is not None and not velocity > 0:
            raise where.error(f"joint {name!r} of the group has velocity limit {velocity:g}; it must be > 0 "
                              f"(the URDF's <limit velocity=...> or the file's limits)")


def description(data: Mapping[str, Any], path: Path, where: Where) -> RobotDescription:
    """Build and check a description from a robot file's top-level mapping (keys already known)."""
    from vkc_up.robots.hand import read_hand

    base_dir = path.resolve().parent
    tree, urdf = urdf_tree(schema.string(data["urdf"], where / "urdf"), base_dir, where / "urdf")
    overrides = _collision_overrides(data.get("collision"), tree, where / "collision")
    tree = _apply_collision(tree, overrides)
    tree = _apply_mimic(data.get("mimic"), tree, where / "mimic")
    srdf = load_srdf(data["srdf"], base_dir, where / "srdf") if data.get("srdf") is not None else None
    warnings = check_srdf(srdf, tree, data)
    group = resolve_group(data["group"], srdf, tree, where / "group")
    ee = _ee_link(data["ee_link"], tree, group, where / "ee_link")
    tool = _tool(data.get("tool"), where / "tool")
    base = _base(data.get("base"), tree, srdf, group, where / "base")
    hand = read_hand(data.get("hand"), tree, srdf, group, ee, tool, where / "hand")
    home, held, configs = _postures(data, tree, srdf, group, hand, where)
    limits = _limits(data.get("limits"), group, where / "limits")
    name = schema.string(data.get("name", path.stem), where / "name")
    _check_velocities(tree, group, limits, where)
    return RobotDescription(name=name, source=str(path), urdf=urdf, tree=tree, srdf=srdf, group=group, ee_link=ee,
                            tool=tool, base=base, home=home, held=held, configurations=configs,
                            collision=overrides, limits=limits, disabled_collisions=srdf_disabled_pairs(srdf, tree),
                            layout=schema.layout_values(data.get("layout"), where / "layout"), hand=hand,
                            warnings=warnings)
