"""Objects and obstacles from any URDF file, namespaced like the generated models.

The generated models prefix every link and joint with the object's name, so two cubes built from
one generator do not clash in the VKC or the world. A URDF file's names are the file's own, so two
objects loaded from one file would; :func:`urdf_object_tree` gives them the same ``<object>_``
prefix. A name that already carries the prefix keeps it (:func:`namespaced`), so a task spec may
name a grasp link or joint either as the file does or as the scene sees it.
"""

from __future__ import annotations

import os

from vkc_up.kinematics.tree import KinematicTree


def namespaced(name: str, owner: str) -> str:
    """``name`` as object ``owner``'s scene sees it: ``<owner>_<name>`` unless already prefixed."""
    prefix = f"{owner}_"
    return name if name.startswith(prefix) else prefix + name


def namespaced_tree(tree: KinematicTree, owner: str) -> KinematicTree:
    """A copy of ``tree`` with every link and joint name :func:`namespaced` for ``owner``."""
    out = tree.copy()
    links = []
    for link in out.links.values():
        link.name = namespaced(link.name, owner)
        links.append(link)
    joints = []
    for j in out.joints.values():
        j.name, j.parent, j.child = (namespaced(j.name, owner), namespaced(j.parent, owner),
                                     namespaced(j.child, owner))
        joints.append(j)
    res = KinematicTree(links, joints, name=owner, source=tree.source)
    res.frame_links = {namespaced(n, owner) for n in out.frame_links}
    res.materials = out.materials
    return res


def urdf_object_tree(path: str | os.PathLike, owner: str) -> KinematicTree:
    """The URDF file at ``path`` as object (or obstacle) ``owner``'s namespaced tree.

    Raises:
        UrdfError: the file is missing or does not load (the message names the file and element).
    """
    from vkc_up.kinematics.urdf_io import load_urdf

    return namespaced_tree(load_urdf(path), owner)
