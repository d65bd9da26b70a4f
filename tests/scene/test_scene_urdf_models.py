"""Objects and obstacles from URDF files: PyBullet's own models and a hand-written drawer.

A user's scene names URDF files: ``pybullet_data``'s cube (whose ``<?xml version="0.0" ?>`` header
lxml refuses unless normalised), its table (meshes, as an obstacle), a box with a prismatic drawer
(an articulated object whose joint and handle the spec names as the file does). They load, their
names are namespaced per object, and the actions run on them through :class:`ActionRunner`.
"""

from __future__ import annotations

import math
from pathlib import Path

import pybullet_data
import pytest
from box_drawer_task import drawer_box

from vkc_up.scene import TaskSpec, load_task
from vkc_up.scene.model_checks import check_models

DATA = Path(pybullet_data.getDataPath())
TOP = {"xyz": [0.0, 0.0, 0.2], "quat": [0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5)]}


def cube_on_table(**robot) -> dict:
    """PyBullet's cube (5 cm) 0.2 m from the edge of PyBullet's table; no base pose anywhere."""
    return {
        "name": "pb_pick",
        "robot": {"base": [1.9, 0.0, 3.1], **robot},
        "objects": [{"name": "cube", "kind": "rigid", "model": str(DATA / "cube_small.urdf"),
                     "grasp": {"link": "baseLink", **TOP}}],
        "places": [{"name": "on_table", "pose": {"xyz": [0.55, 0.0, 0.65]}, "free_axes": ["yaw"]},
                   {"name": "spot", "pose": {"xyz": [0.3, 0.2, 0.65]}, "free_axes": ["yaw"]}],
        "obstacles": [{"name": "table", "model": str(DATA / "table" / "table.urdf"),
                       "pose": {"xyz": [0.0, 0.0, 0.0]}}],
        "initial": {"cube": "on_table"},
        "goal": {"cube": "spot"},
    }


def test_urdf_object_names_are_namespaced_and_checked():
    task = TaskSpec.from_dict(cube_on_table())
    assert task.object("cube").grasp.link == "cube_baseLink"
    check_models(task)  # the cube's 0.0 XML header and the table's meshes load
    again = TaskSpec.from_dict(task.to_dict())
    assert again.object("cube").grasp.link == "cube_baseLink"
    d = drawer_box()
    assert TaskSpec.from_dict(d).object("box").joint == "box_slide"


def test_two_objects_from_one_file_do_not_clash():
    from vkc_up.motion.session import MotionSession

    d = cube_on_table()
    d["objects"].append({**d["objects"][0], "name": "cube2"})
    d["initial"]["cube2"] = "spot"
    d["goal"] = {"cube": "on_table", "cube2": "spot"}
    with MotionSession(TaskSpec.from_dict(d)) as s:
        assert {"cube", "cube2", "table"} <= set(s.world.bodies)
        assert "cube2_baseLink" in s.world.body("cube2").link_index
        assert not s.world.in_collision()


def test_relative_model_paths_resolve_from_the_task_file(tmp_path):
    import shutil
    import yaml

    shutil.copytree(DATA / "table", tmp_path / "table")
    d = cube_on_table()
    d["obstacles"][0]["model"] = "table/table.urdf"
    (tmp_path / "t.yaml").write_text(yaml.safe_dump(d))
    task = load_task(tmp_path / "t.yaml")
    assert Path(task.obstacles[0].model) == (tmp_path / "table" / "table.urdf").resolve()
    check_models(task)


@pytest.mark.slow
def test_pick_pybullet_cube_from_pybullet_table():
    from vkc_up.motion.actions import ActionRunner
    from vkc_up.motion.session import MotionSession

    with MotionSession(TaskSpec.from_dict(cube_on_table())) as s:
        assert s.world.body("table").link_index  # the mesh table is in the world, static
        res = ActionRunner(s, seed=1).execute("(pick-vkc cube on_table vkc)", evaluations=360_000, strict=False)
        assert res.success, res.reason
        assert "cube" in s.vkc.attached


@pytest.mark.slow
def test_articulated_urdf_object_opens():
    from vkc_up.motion.actions import ActionRunner
    from vkc_up.motion.session import MotionSession

    with MotionSession(TaskSpec.from_dict(drawer_box())) as s:
        runner = ActionRunner(s, seed=0)
        pick = runner.execute("(pick-vkc box box_closed vkc)", evaluations=360_000, strict=False)
        assert pick.success, pick.reason
        place = runner.execute("(place-vkc box box_opened vkc)", evaluations=360_000, strict=False)
        assert place.success, place.reason
        assert abs(s.vkc.object_joint_values("box")["box_slide"] - 0.3) < 0.05
