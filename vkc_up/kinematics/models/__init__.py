"""Parametric robot and object models, and the URDF files they write into ``urdf/``.

Regenerate every file with one command::

    python -m vkc_up.kinematics.models            # writes <repo>/urdf/*.urdf
    python -m vkc_up.kinematics.models --out DIR  # somewhere else

``tests/kinematics/test_kin_models.py`` fails when a written file is stale.

Robot (:mod:`vkc_up.kinematics.models.husky_ur5e`): ``urdf/husky_ur5e.urdf``, root
``base_footprint``, end-effector ``ur_arm_ee_link`` (x = approach axis), tool centre point
``gripper_tcp_link`` (0.2 m ahead); its link / joint names and the authors' home configuration are
that module's constants (``EE_LINK``, ``TCP_LINK``, ``ARM_JOINTS``, ``HOME``), and what the planner
uses is its robot file ``vkc_up/data/robots/husky_ur5e.yaml``. Base collision: the authors' cylinder (r 0.5 m)
by default; ``husky_ur5e(collision="box")`` (``urdf/husky_ur5e_box.urdf``; a task spec's
``robot.params: {collision: box}``) is the body + wheel envelope 0.9874 x 0.6851 m. **Departure**:
the door task uses the box, because the cylinder's 1.0 m diameter cannot follow the handle through
the 1.1 m doorway (numbers in :func:`vkc_up.scene.generators.door`); every other task keeps the
cylinder, so its results compare with the authors'.

Objects (:mod:`vkc_up.kinematics.models.objects`; each generator returns an :class:`ObjectModel`
with its tree, kind, attach link, grasp transform, joint and named states; all names are prefixed by
the object's name). Files written with the default names and sizes:

* ``cabinet.urdf``: attach ``cabinet_handle_link``, joint ``cabinet_cabinet_door_joint`` (opened -1.5),
  grasp (-0.2, 0, 0) identity;
* ``drawer.urdf``: attach ``drawer_handle_link``, joint ``drawer_base_drawer_joint`` (opened 0.6),
  grasp (0.2, 0, 0) with the EE x axis along -x;
* ``door.urdf``: attach ``door_handle_link``, joint ``door_door_joint`` (opened 1.5), grasp
  (-0.2, 0.05, 0) with the EE x axis along +x;
* ``stick.urdf`` (tool, L 0.5): attach ``stick_stick_link``, grasp (0, -0.6, 0), EE x along +y;
* ``cube.urdf`` (0.08 m, rigid): attach ``cube_cube_link``, grasp (0, 0, 0.2), EE x along -z;
* ``table.urdf`` (0.8 high, 3 x 1.6): static, one link ``table_base_link``.

Use :func:`object_model` to get the :class:`ObjectModel` by kind with other names / sizes, and
:func:`write_object` to write it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Mapping

from vkc_up.kinematics.models.husky_ur5e import husky_ur5e

from vkc_up.kinematics.models.objects import ObjectModel, cabinet, cube, door, drawer, stick, table
from vkc_up.kinematics.tree import KinematicTree

#: Object generators by model name.
OBJECT_GENERATORS = {
    "cabinet": cabinet,
    "drawer": drawer,
    "door": door,
    "stick": stick,
    "cube": cube,
    "table": table,
}

#: The repository's ``urdf/`` directory (the default output of :func:`write_models`).
URDF_DIR = Path(__file__).resolve().parents[3] / "urdf"


def object_model(model: str, name: str | None = None, **params) -> ObjectModel:
    """Build an object model by generator name (``cabinet``, ``drawer``, ``door``, ``stick``, ``cube``,
    ``table``), named ``name`` (default: the model name), with the generator's keyword parameters.

    Raises:
        UrdfError: unknown model name or parameter.
    """
    from vkc_up.errors import UrdfError

    gen = OBJECT_GENERATORS.get(model)
    if gen is None:
        raise UrdfError(f"unknown object model {model!r} (known: {', '.join(OBJECT_GENERATORS)})")
    try:
        return gen(name=model if name is None else name, **params)
    except TypeError as err:
        raise UrdfError(f"object model {model!r}: {err}") from None


def scene_tree(model: str | os.PathLike, name: str, params: Mapping[str, Any] | None = None) -> KinematicTree:
    """The tree of a task spec's object or obstacle ``name`` whose ``model`` is a generator name
    (built with ``params``) or a URDF path (its names prefixed with ``<name>_``, see
    :mod:`~vkc_up.kinematics.models.urdf_objects`): the one lookup the scene checks and the motion
    side share.

    Each model is built once per process (a URDF file again when it changes): the tree returned is
    shared, so callers read it or copy it (:class:`~vkc_up.kinematics.vkc.VirtualKinematicChain`
    copies what it is given).

    Raises:
        UrdfError: an unknown generator parameter or a bad value, generator parameters given with a
            URDF path, or a missing / unreadable URDF.
        TypeError, ValueError: a generator rejects its parameters.
    """
    from vkc_up.errors import UrdfError

    key = str(model)
    params = dict(params or {})
    if key in OBJECT_GENERATORS:
        return _generated_tree(key, name, repr(sorted(params.items())), params)
    if params:
        raise UrdfError(f"model {key!r} is a URDF file: generator parameters {sorted(params)} do not apply")
    path = Path(key)
    stat = path.stat() if path.is_file() else None
    return _file_tree(key, name, stat.st_mtime_ns if stat else None, stat.st_size if stat else None)


#: built trees by (source, model, name, parameters or file stamp); cleared when it grows past
#: :data:`_TREES_KEPT` (a generated task names its objects ``ball_1`` ... ``ball_m``)
_TREES: dict[tuple, KinematicTree] = {}
_TREES_KEPT = 256


def _keep(key: tuple, tree: KinematicTree) -> KinematicTree:
    if len(_TREES) >= _TREES_KEPT:
        _TREES.clear()
    _TREES[key] = tree
    return tree


def _generated_tree(model: str, name: str, key: str, params: dict) -> KinematicTree:
    k = ("gen", model, name, key)
    tree = _TREES.get(k)
    return tree if tree is not None else _keep(k, object_model(model, name, **params).tree)


def _file_tree(path: str, name: str, mtime_ns, size) -> KinematicTree:
    from vkc_up.kinematics.models.urdf_objects import urdf_object_tree

    k = ("file", path, name, mtime_ns, size)
    tree = _TREES.get(k)
    if tree is None:
        tree = urdf_object_tree(path, name)  # raises UrdfError for a missing file
        if mtime_ns is not None:
            _keep(k, tree)
    return tree


def robot_model(model: str = "husky_ur5e", name: str | None = None, params: dict | None = None):
    """The robot's :class:`~vkc_up.kinematics.tree.KinematicTree` from a task spec's robot ``model``
    (only ``husky_ur5e``) and generator ``params`` (e.g. ``{"collision": "box"}``).

    Raises:
        UrdfError: unknown model, unknown parameter or a bad parameter value.
    """
    from vkc_up.errors import UrdfError

    if model != "husky_ur5e":
        raise UrdfError(f"unknown robot model {model!r} (known: husky_ur5e)")
    try:
        return husky_ur5e(**({"name": name} if name else {}), **dict(params or {}))
    except (TypeError, ValueError) as err:
        raise UrdfError(f"robot model 'husky_ur5e': {err}") from None


def write_object(model: ObjectModel, out_dir: str | os.PathLike, stem: str | None = None) -> Path:
    """Write an object model as ``<out_dir>/<stem or model.name>.urdf``."""
    from vkc_up.kinematics.urdf_io import write_urdf

    return write_urdf(model.tree, Path(out_dir) / f"{stem or model.name}.urdf")


def default_models() -> dict:
    """``{file stem: KinematicTree}`` of every model written to ``urdf/``."""
    out = {"husky_ur5e": husky_ur5e(), "husky_ur5e_box": husky_ur5e(collision="box")}
    for name, gen in OBJECT_GENERATORS.items():
        out[name] = gen(name=name).tree
    return out


def write_models(out_dir: str | os.PathLike | None = None) -> dict[str, Path]:
    """Write every default model as ``<out_dir>/<stem>.urdf`` (default :data:`URDF_DIR`).

    Returns:
        ``{stem: path}``.
    """
    from vkc_up.kinematics.urdf_io import write_urdf

    out = Path(URDF_DIR if out_dir is None else out_dir)
    return {stem: write_urdf(tree, out / f"{stem}.urdf") for stem, tree in default_models().items()}


def model_path(stem: str) -> Path:
    """Path of a written model in :data:`URDF_DIR` (e.g. ``model_path("husky_ur5e")``)."""
    return URDF_DIR / f"{stem}.urdf"


__all__ = [
    "OBJECT_GENERATORS",
    "ObjectModel",
    "cabinet",
    "cube",
    "door",
    "drawer",
    "object_model",
    "stick",
    "table",
    "write_object",
    "URDF_DIR",
    "default_models",
    "husky_ur5e",
    "scene_tree",
    "model_path",
    "robot_model",
    "write_models",
]
