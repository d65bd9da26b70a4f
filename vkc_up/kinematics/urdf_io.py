"""Reading and writing URDF with :mod:`yourdfpy` (its dataclasses and lxml writer), strict about errors.

yourdfpy's own loader silently falls back to a *recovering* XML parser and leaves structural problems to
an optional validation pass, so :func:`load_urdf` parses the XML strictly with lxml first, checks the
elements a kinematic tree needs, and only then lets yourdfpy turn elements into dataclasses. Every
problem becomes a :class:`~vkc_up.errors.UrdfError` naming the file and the link or joint.

Mesh file names are resolved relative to the URDF's directory (``file://`` prefixes are stripped,
``package://NAME/rest`` is looked up as :func:`~vkc_up.kinematics.urdf_source.package_candidates` says:
``package_dirs``, ``ROS_PACKAGE_PATH``, then the ancestors of the URDF's directory)
and stored as absolute paths; a mesh file that does not exist is an error. :func:`write_urdf` writes
them back relative to the output file's directory.

``<mimic>`` tags become :class:`~vkc_up.kinematics.tree.Mimic` relations (the joint follows its driver;
see :mod:`vkc_up.kinematics.tree`) and are written back on export; ``<transmission>`` and ``<gazebo>`` elements are dropped on export.
"""

from __future__ import annotations

import copy
import math
import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from vkc_up import input_files
from vkc_up.errors import UrdfError
from vkc_up.kinematics.tree import Joint, KinematicTree, Mimic
from vkc_up.kinematics.urdf_source import normalize_xml_declaration, package_candidates


def _read_source(path_or_string: str | os.PathLike) -> tuple[bytes, str, str | None]:
    """Return (xml bytes, description for messages, directory for relative paths or None)."""
    if isinstance(path_or_string, os.PathLike) or (
        isinstance(path_or_string, str) and not path_or_string.lstrip().startswith("<")
    ):
        path = Path(path_or_string)
        data = input_files.read_bytes(path, "URDF", input_files.MAX_URDF_BYTES, UrdfError)
        return data, str(path), str(path.resolve().parent)
    if isinstance(path_or_string, bytes):
        return path_or_string, "<urdf string>", None
    if isinstance(path_or_string, str):
        return path_or_string.encode(), "<urdf string>", None
    raise UrdfError(f"load_urdf expects a path or an XML string, got {type(path_or_string).__name__}")


def _resolve_mesh(filename: str, base_dir: str | None, package_dirs: Mapping[str, str], where: str) -> str:
    name = filename
    if name.startswith("file://"):
        name = name[len("file://") :]
    if name.startswith("package://"):
        pkg, _, rest = name[len("package://") :].partition("/")
        for c in package_candidates(pkg, rest, base_dir, package_dirs):
            if c.is_file():
                _check_mesh(c, where)
                return str(c.resolve())
        raise UrdfError(f"{where}: mesh file {filename!r} not found (package {pkg!r} not located)")
    p = Path(name)
    if not p.is_absolute():
        if base_dir is None:
            raise UrdfError(f"{where}: relative mesh file {filename!r} in a URDF string with no directory")
        p = Path(base_dir) / p
    if not p.is_file() and not os.path.lexists(p):
        raise UrdfError(f"{where}: mesh file {filename!r} does not exist (looked at {p})")
    _check_mesh(p, where)  # there: a regular file within the cap (a FIFO, a device, a folder are named)
    return str(p.resolve())


def _check_mesh(path: Path, where: str) -> None:
    """A mesh PyBullet will read itself: a regular file within the mesh cap (the message names the URDF)."""
    try:
        input_files.check_regular_file(path, "mesh", input_files.MAX_MESH_BYTES, UrdfError)
    except UrdfError as err:
        raise UrdfError(f"{where}: {err}") from None
    try:  # a URDF written from this tree (a chain, PyBullet's copy) is UTF-8 XML naming the mesh
        str(path.resolve()).encode("utf-8")
    except UnicodeEncodeError:
        raise UrdfError(f"{where}: the mesh's path {ascii(str(path))} is not UTF-8, so no URDF can name it "
                        f"(rename the folder)") from None


def _check_link(link, where: str) -> None:
    """Geometry sizes and origins must be finite numbers of the right count."""

    def bad(kind, what):
        raise UrdfError(f"{where}: link {link.name!r} {kind}: {what}")

    for kind, elems in (("visual", link.visuals), ("collision", link.collisions)):
        for el in elems:
            if el.origin is not None and not np.all(np.isfinite(el.origin)):
                bad(kind, "origin is not finite")
            if el.geometry is None:
                bad(kind, "no <geometry>")
            problem = _geometry_problem(el.geometry)
            if problem is not None:
                bad(kind, problem)
    inertial = link.inertial
    if inertial is not None:
        if inertial.origin is not None and not np.all(np.isfinite(inertial.origin)):
            bad("inertial", "origin is not finite")
        if inertial.mass is not None and (not np.isfinite(inertial.mass) or inertial.mass < 0):
            bad("inertial", f"mass {inertial.mass!r} is not a non-negative number")


def _geometry_problem(g) -> str | None:
    """What is wrong with a ``yourdfpy.Geometry``'s sizes, or None."""
    if g.box is not None:
        size = np.asarray(g.box.size, dtype=float).reshape(-1)
        if size.shape != (3,) or not np.all(np.isfinite(size)) or np.any(size < 0):
            return f"box size {size.tolist()} is not 3 non-negative numbers"
    for shape, fields in ((g.cylinder, ("radius", "length")), (g.sphere, ("radius",))):
        if shape is not None:
            for f in fields:
                v = getattr(shape, f)
                if v is None or not np.isfinite(v) or v < 0:
                    return f"{f} {v!r} is not a non-negative number"
    if g.mesh is not None:
        if not g.mesh.filename:
            return "mesh without a filename"
        if g.mesh.scale is not None:
            sc = np.asarray(g.mesh.scale, dtype=float).reshape(-1)
            if sc.shape not in ((1,), (3,)) or not np.all(np.isfinite(sc)):
                return f"mesh scale {sc.tolist()} is not 1 or 3 numbers"
    return None


def load_urdf(
    path_or_string: str | os.PathLike,
    *,
    package_dirs: Mapping[str, str] | None = None,
    check_meshes: bool = True,
) -> KinematicTree:
    """Parse a URDF file (or an XML string starting with ``<``) into a :class:`KinematicTree`.

    Args:
        path_or_string: a file path, or the URDF XML itself.
        package_dirs: ``{package name: directory}`` for ``package://`` mesh URIs.
        check_meshes: resolve mesh paths and fail on missing files (default True).

    Returns:
        The tree, with ``source`` set to the file path.

    Raises:
        UrdfError: the file is missing or not XML, the root is not ``<robot>``, a link or joint lacks a
            name / type / parent / child, a number does not parse, a geometry is unknown, a mesh file is
            missing, a joint type is unsupported (floating, planar), or the joints do not form one tree.
    """
    import yourdfpy

    data, where, base_dir = _read_source(path_or_string)
    data = normalize_xml_declaration(data)  # the nonstandard headers PyBullet accepts
    root = _strict_xml(data, where)
    _check_elements(root, where)
    try:
        # yourdfpy has no public parser for an element tree already checked: URDF.load re-parses the
        # text and falls back to a recovering parser, which would hide the errors found above.
        robot = yourdfpy.URDF._parse_robot(xml_element=root)
    except (ValueError, AttributeError, KeyError, TypeError, IndexError) as err:
        raise UrdfError(f"{where}: malformed URDF element: {err}") from None
    for link in robot.links:
        _check_link(link, where)
    if check_meshes:
        _resolve_meshes(robot.links, base_dir, dict(package_dirs or {}), where)
    joints = [_joint_from(j, where) for j in robot.joints]
    tree = KinematicTree(robot.links, joints, name=root.get("name") or "robot", source=where)
    tree.materials = robot.materials
    return tree


def read_mimic(path: str | os.PathLike) -> dict[str, Mimic]:
    """``{joint: Mimic}`` of a URDF file's mimic joints (for loaders such as PyBullet that drop them)."""
    data, where, _ = _read_source(path)
    out = {}
    for el in _strict_xml(normalize_xml_declaration(data), where).findall("joint"):
        m = el.find("mimic")
        if m is not None and el.get("type") not in (None, "fixed") and m.get("joint"):
            try:
                out[el.get("name")] = Mimic(m.get("joint"), float(m.get("multiplier", 1.0)),
                                            float(m.get("offset", 0.0)))
            except ValueError:
                raise UrdfError(f"{where}: joint {el.get('name')!r}: <mimic> numbers do not parse") from None
    return out


def _strict_xml(data: bytes, where: str):
    """The ``<robot>`` element of ``data``, parsed strictly, comments removed."""
    from lxml import etree

    try:
        root = etree.fromstring(data, parser=etree.XMLParser(remove_blank_text=True, resolve_entities=False))
    except etree.XMLSyntaxError as err:
        raise UrdfError(f"{where}: not valid XML: {err}") from None
    etree.strip_tags(root, etree.Comment)
    if root.tag != "robot":
        raise UrdfError(f"{where}: root element is <{root.tag}>, expected <robot>")
    return root


#: the most joints a URDF may have: PyBullet reports the state of at most 128 joints of one body
#: (``getJointState`` fails past them); a tree has one link more than joints
MAX_JOINTS = 128
MAX_LINKS = MAX_JOINTS + 1


def _check_counts(root, where: str) -> None:
    """At most :data:`MAX_LINKS` links and :data:`MAX_JOINTS` joints (counted before anything is built)."""
    for tag, cap in (("link", MAX_LINKS), ("joint", MAX_JOINTS)):
        n = sum(1 for _ in root.iterchildren(tag))
        if n > cap:
            raise UrdfError(f"{where}: {n} <{tag}> elements, more than the cap of {cap}")


def _numbers(text: str | None) -> list[float] | None:
    try:
        return None if text is None else [float(v) for v in text.split()]
    except ValueError:
        return None


def _check_numbers(root, where: str) -> None:
    """Every ``xyz`` / ``rpy`` three finite numbers; velocity and effort finite and >= 0, position
    limits numbers (infinite ones are judged by joint type later), lower <= upper (yourdfpy cuts a longer ``xyz`` to three and takes ``inf`` as a limit)."""
    for el in root.iter("origin", "axis"):
        for attr in ("xyz", "rpy"):
            text = el.get(attr)
            if text is None:
                continue
            values = _numbers(text)
            if values is None or len(values) != 3 or not all(math.isfinite(v) for v in values):
                owner = next((a for a in el.iterancestors("link", "joint")), None)
                of = f" of {owner.tag} {owner.get('name')!r}" if owner is not None else ""
                raise UrdfError(f"{where}: <{el.tag} {attr}=...>{of} must be three finite numbers")
    for joint in root.iterchildren("joint"):
        lim = joint.find("limit")
        if lim is None:
            continue
        values = {}
        for attr in ("lower", "upper", "velocity", "effort"):
            text = lim.get(attr)
            v = _numbers(text) if text is not None else [0.0]
            # an infinite position limit is left to the joint-type rule (_joint_from: a revolute joint
            # on (-inf, inf) is continuous, other unbounded limits are refused there, naming the type)
            finite = math.isfinite if attr in ("velocity", "effort") else (lambda x: not math.isnan(x))
            if v is None or len(v) != 1 or not finite(v[0]):
                raise UrdfError(f"{where}: joint {joint.get('name')!r}: <limit {attr}=...> must be one finite number")
            values[attr] = v[0]
        if values["velocity"] < 0 or values["effort"] < 0:
            raise UrdfError(f"{where}: joint {joint.get('name')!r}: <limit> velocity and effort must be >= 0")
        if "lower" in lim.attrib and "upper" in lim.attrib and values["lower"] > values["upper"]:
            raise UrdfError(f"{where}: joint {joint.get('name')!r}: <limit> lower is above upper")


def _check_elements(root, where: str) -> None:
    """Names, geometry children, joint types, parents and children that yourdfpy would not check."""
    _check_counts(root, where)
    _check_numbers(root, where)
    for i, el in enumerate(root.findall("link")):
        if not el.get("name"):
            raise UrdfError(f"{where}: <link> number {i} has no name")
        for kind in ("visual", "collision"):
            if any(v.find("geometry") is None for v in el.findall(kind)):  # yourdfpy fails on it, unnamed
                raise UrdfError(f"{where}: link {el.get('name')!r} {kind}: no <geometry>")
            for g in el.findall(f"{kind}/geometry"):
                if len(g) != 1 or g[0].tag not in ("box", "cylinder", "sphere", "mesh"):
                    tags = [c.tag for c in g]
                    raise UrdfError(f"{where}: link {el.get('name')!r} has a {kind} geometry with children {tags}")
    for i, el in enumerate(root.findall("joint")):
        jn = el.get("name")
        if not jn:
            raise UrdfError(f"{where}: <joint> number {i} has no name")
        if not el.get("type"):
            raise UrdfError(f"{where}: joint {jn!r} has no type")
        for tag in ("parent", "child"):
            sub = el.find(tag)
            if sub is None or not sub.get("link"):
                raise UrdfError(f"{where}: joint {jn!r} has no <{tag} link=...>")
    _check_mimic_elements(root, where)


def _check_mimic_elements(root, where: str) -> None:
    """A ``<mimic>`` names a joint of the file and its numbers parse (the line is in the message)."""
    names = {el.get("name") for el in root.findall("joint")}
    for el in root.findall("joint"):
        m = el.find("mimic")
        if m is None:
            continue
        at = f"{where}:{m.sourceline}: joint {el.get('name')!r}: <mimic>"
        if not m.get("joint"):
            raise UrdfError(f"{at} has no joint=...")
        if m.get("joint") not in names:
            raise UrdfError(f"{at} names joint {m.get('joint')!r}, which does not exist")
        for key in ("multiplier", "offset"):
            try:
                if not np.isfinite(float(m.get(key, 0.0))):
                    raise ValueError
            except ValueError:
                raise UrdfError(f"{at} {key} {m.get(key)!r} is not a finite number") from None


def _resolve_meshes(links, base_dir: str | None, pkg: Mapping[str, str], where: str) -> None:
    """Replace every mesh file name by its absolute path (see :func:`_resolve_mesh`)."""
    for link in links:
        for kind, elems in (("visual", link.visuals), ("collision", link.collisions)):
            for el in elems:
                if el.geometry is not None and el.geometry.mesh is not None:
                    el.geometry.mesh.filename = _resolve_mesh(
                        el.geometry.mesh.filename, base_dir, pkg, f"{where}: link {link.name!r} {kind}"
                    )


def _joint_from(j, where: str) -> Joint:
    """A :class:`Joint` from a ``yourdfpy.Joint``; revolute and prismatic joints need a ``<limit>``
    (a revolute one limited to ``-inf`` / ``inf`` is read as continuous)."""
    lim = j.limit
    lower = upper = vel = eff = None
    if lim is not None:
        lower, upper, vel, eff = lim.lower, lim.upper, lim.velocity, lim.effort
    if j.type == "continuous":
        lower = upper = None
    elif j.type in ("revolute", "prismatic") and lim is None:
        raise UrdfError(f"{where}: {j.type} joint {j.name!r} has no <limit>")
    elif j.type in ("revolute", "prismatic"):
        lower = 0.0 if lower is None else lower
        upper = 0.0 if upper is None else upper
    jtype = j.type
    if jtype in ("revolute", "prismatic") and not (np.isfinite(lower) and np.isfinite(upper)):
        # a revolute joint limited to (-inf, inf) is a continuous one; a slide or a half-bounded
        # revolute joint has no such reading, and samplers need finite ranges
        if jtype == "revolute" and lower == -np.inf and upper == np.inf:
            jtype, lower, upper = "continuous", None, None
        else:
            raise UrdfError(f"{where}: {jtype} joint {j.name!r} has limits [{lower}, {upper}]: a {jtype} joint "
                            "needs finite limits (only a revolute joint may be unbounded both ways: continuous)")
    return Joint(
        name=j.name,
        type=jtype,
        parent=j.parent,
        child=j.child,
        origin=np.eye(4) if j.origin is None else np.asarray(j.origin, dtype=float),
        axis=np.array([1.0, 0.0, 0.0]) if j.axis is None else np.asarray(j.axis, dtype=float),
        lower=lower,
        upper=upper,
        velocity=vel,
        effort=eff,
        damping=_dynamics(j, "damping", where),
        friction=_dynamics(j, "friction", where),
        mimic=_mimic_from(j),
    )


def _dynamics(j, attr: str, where: str) -> float | None:
    """``<dynamics damping / friction>`` as a number (yourdfpy keeps the attribute's text), or None."""
    text = None if j.dynamics is None else getattr(j.dynamics, attr)
    if text is None:
        return None
    try:
        value = float(text)
    except (TypeError, ValueError):
        value = math.nan
    if not math.isfinite(value):
        raise UrdfError(f"{where}: joint {j.name!r}: <dynamics {attr}=...> must be one finite number")
    return value


def _mimic_from(j) -> Mimic | None:
    """The :class:`Mimic` of a ``yourdfpy.Joint`` (URDF defaults: multiplier 1, offset 0)."""
    m = j.mimic
    if m is None:
        return None
    return Mimic(m.joint, 1.0 if m.multiplier is None else float(m.multiplier),
                 0.0 if m.offset is None else float(m.offset))


def _to_yourdfpy_robot(tree: KinematicTree, mesh_dir: str | None):
    import yourdfpy

    links = []
    for link in tree.links.values():
        link = copy.deepcopy(link)
        for el in [*link.visuals, *link.collisions]:
            if el.geometry is not None and el.geometry.mesh is not None and mesh_dir is not None:
                fn = el.geometry.mesh.filename
                if os.path.isabs(fn):
                    el.geometry.mesh.filename = os.path.relpath(fn, mesh_dir)
        links.append(link)
    joints = []
    for j in tree.joint_order:
        limit = None
        if j.type in ("revolute", "prismatic", "continuous"):
            limit = yourdfpy.Limit(
                effort=j.effort if j.effort is not None else 0.0,
                velocity=j.velocity if j.velocity is not None else 0.0,
                lower=j.lower if j.type != "continuous" else None,
                upper=j.upper if j.type != "continuous" else None,
            )
        dyn = None
        if j.damping is not None or j.friction is not None:
            dyn = yourdfpy.Dynamics(damping=j.damping, friction=j.friction)
        joints.append(
            yourdfpy.Joint(
                name=j.name,
                type=j.type,
                parent=j.parent,
                child=j.child,
                origin=np.asarray(j.origin, dtype=float),
                axis=np.asarray(j.axis, dtype=float) if j.movable else None,
                limit=limit,
                dynamics=dyn,
            )
        )
    return yourdfpy.Robot(name=tree.name, links=links, joints=joints, materials=list(tree.materials))


def to_urdf_string(tree: KinematicTree, mesh_dir: str | None = None) -> str:
    """The URDF XML of a tree (mesh paths made relative to ``mesh_dir`` if given, else kept absolute)."""
    import yourdfpy

    robot = _to_yourdfpy_robot(tree, mesh_dir)
    urdf = yourdfpy.URDF(robot=robot, build_scene_graph=False, load_meshes=False, filename_handler=lambda f: f)
    from lxml import etree

    xml = urdf.write_xml()
    for el in xml.findall("joint"):  # yourdfpy's writer drops <mimic> (it reads it)
        m = tree.joints[el.get("name")].mimic
        if m is not None:
            etree.SubElement(el, "mimic", attrib={"joint": m.joint, "multiplier": repr(float(m.multiplier)),
                                                  "offset": repr(float(m.offset))})
    return etree.tostring(xml, xml_declaration=True, encoding="utf-8", pretty_print=True).decode()


def write_urdf(tree: KinematicTree, path: str | os.PathLike) -> Path:
    """Write a tree as a URDF file; mesh paths are written relative to the file's directory.

    The file appears whole or not at all, staged through a unique temporary file beside it (two
    writers of one target never share a staging file, and no neighbouring file is consumed).

    Returns:
        The path written.
    """
    from vkc_up.atomic_io import write_text_atomic

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_text_atomic(path, to_urdf_string(tree, mesh_dir=str(path.resolve().parent)))
