"""Bad URDF models in a task: each is one line and exit 2 from ``vkc-up demo`` at ``prepare()`` time,
with nothing written."""

from __future__ import annotations

import pytest
import yaml
from box_drawer_task import DRAWER, drawer_box

from vkc_up.cli import main

LOOP = """<?xml version="1.0"?>
<robot name="loop">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="ab" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="bc" type="fixed"><parent link="b"/><child link="c"/></joint>
  <joint name="ca" type="fixed"><parent link="c"/><child link="b"/></joint>
</robot>
"""


def _missing_mesh(tmp_path):
    text = DRAWER.read_text().replace('<geometry><box size="0.03 0.12 0.03"/></geometry>',
                                      '<geometry><mesh filename="meshes/handle.stl"/></geometry>')
    (tmp_path / "drawer.urdf").write_text(text)
    return {"model": str(tmp_path / "drawer.urdf")}, "meshes/handle.stl"


def _loop(tmp_path):
    (tmp_path / "loop.urdf").write_text(LOOP)
    return {"model": str(tmp_path / "loop.urdf"), "joint": "ab", "grasp": {"link": "b"}}, "loop.urdf"


@pytest.mark.parametrize("make", [
    _missing_mesh,
    _loop,
    lambda tmp: ({"joint": "hinge"}, "joint 'box_hinge' is not a joint of its model"),
    lambda tmp: ({"joint": "handle_fixed"}, "is fixed, not prismatic or revolute"),
], ids=["missing-mesh", "kinematic-loop", "unknown-joint", "fixed-joint"])
def test_bad_urdf_object_is_one_line_exit_2(tmp_path, capsys, make):
    over, needle = make(tmp_path)
    spec = drawer_box()
    spec["objects"][0].update(over)
    task = tmp_path / "bad.yaml"
    task.write_text(yaml.safe_dump(spec))
    out = tmp_path / "out"
    code = main(["demo", "--task", str(task), "--no-render", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("vkc-up demo: error:") and needle in lines[0], err
    assert not out.exists()
