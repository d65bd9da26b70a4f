"""Tests of vkc_up.motion.articulated on a small closed chain (3R planar arm + prismatic 'object')."""

from __future__ import annotations

import numpy as np
import pytest

from vkc_up.errors import MotionError
from vkc_up.motion.articulated import ContinuationOptions, closure_errors, follow_object_joint
from vkc_up.motion.world import World, dense_path_contacts

_LINK = """<link name="{n}"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
<collision><origin xyz="{cx} 0 0"/><geometry><box size="{lx} 0.04 0.04"/></geometry></collision></link>"""
_REV = """<joint name="{n}" type="revolute"><parent link="{p}"/><child link="{c}"/><origin xyz="{x} 0 0"/>
<axis xyz="0 0 1"/><limit lower="-3.1" upper="3.1" effort="1" velocity="1"/></joint>"""


def _urdf(tmp_path):
    parts = ['<?xml version="1.0"?><robot name="planar"><link name="root"/>']
    parts.append(_LINK.format(n="l1", cx=0.2, lx=0.36))
    parts.append(_LINK.format(n="l2", cx=0.2, lx=0.36))
    parts.append(_LINK.format(n="l3", cx=0.1, lx=0.16))
    parts.append(_LINK.format(n="slider", cx=0.1, lx=0.16))
    parts.append('<link name="tip"/>')
    parts.append(_REV.format(n="j1", p="root", c="l1", x=0.0).replace('<origin xyz="0.0 0 0"/>',
                                                                       '<origin xyz="0 0 0.3"/>'))
    parts.append(_REV.format(n="j2", p="l1", c="l2", x=0.4))
    parts.append(_REV.format(n="j3", p="l2", c="l3", x=0.4))
    parts.append("""<joint name="obj" type="prismatic"><parent link="l3"/><child link="slider"/>
<origin xyz="0.2 0 0"/><axis xyz="1 0 0"/><limit lower="-0.3" upper="0.3" effort="1" velocity="1"/></joint>""")
    parts.append("""<joint name="tipj" type="fixed"><parent link="slider"/><child link="tip"/>
<origin xyz="0.2 0 0"/></joint></robot>""")
    p = tmp_path / "planar.urdf"
    p.write_text("\n".join(parts))
    return str(p)


@pytest.fixture
def chain(tmp_path):
    w = World()
    b = w.add_urdf("vkc", _urdf(tmp_path), self_collision=True)
    w.derive_acm(robot="vkc")
    w.set_q(b, {"j1": 0.3, "j2": 0.9, "j3": -0.6, "obj": 0.0})
    yield w, b
    w.close()


def test_follow_keeps_tip_fixed_and_reaches_goal(chain):
    w, b = chain
    tip0 = w.link_pose(b, "tip")
    res = follow_object_joint(w, b, ["j1", "j2", "j3"], "obj", 0.2, "tip",
                              rng=np.random.default_rng(0))
    assert res.success, res.reason
    assert res.path[-1, -1] == pytest.approx(0.2)
    assert res.max_grasp_error[0] < 0.005 and res.max_grasp_error[1] < 0.05
    pe, re = closure_errors(w, b, res.joint_names, res.path, "tip", tip0)
    assert pe < 0.005 and re < 0.05
    assert dense_path_contacts(w, b, res.joint_names, res.path) == []
    assert w.link_pose(b, "tip")[0] == pytest.approx(tip0[0])  # world restored


def test_blocked_by_obstacle_reports_value_reached(chain):
    """As the slider extends, the closed chain (one degree of freedom: 3R arm + slider, tip fixed)
    swings link l2 towards (0.36, 0.37), where j3 passes at obj = 0.2: a post there stops it."""
    w, b = chain
    w.add_box("post", [0.02, 0.02, 0.3], [0.36, 0.37, 0.3])
    w.derive_acm(robot="vkc")
    assert not w.in_collision()  # the start is free: the post blocks the way, not the start
    res = follow_object_joint(w, b, ["j1", "j2", "j3"], "obj", 0.3, "tip",
                              rng=np.random.default_rng(0),
                              options=ContinuationOptions(max_evaluations=720_000, perturbations=3))
    assert not res.success
    assert "cannot advance obj" in res.reason and "post" in res.reason, res.reason
    assert 0.0 < res.reached < 0.2
    assert res.path[-1, -1] == pytest.approx(res.reached)
    assert dense_path_contacts(w, b, res.joint_names, res.path) == []


def test_goal_outside_limits_is_an_error(chain):
    w, b = chain
    with pytest.raises(MotionError, match="outside its limits"):
        follow_object_joint(w, b, ["j1", "j2", "j3"], "obj", 2.0, "tip", rng=np.random.default_rng(0))


def test_guide_naming_unsolved_or_mixed_joints_is_an_error(chain):
    w, b = chain
    bad = ContinuationOptions(guide={"no_such_joint": 0.0})
    with pytest.raises(MotionError, match="guide waypoint names joints"):
        follow_object_joint(w, b, ["j1", "j2", "j3"], "obj", 0.2, "tip", rng=np.random.default_rng(0),
                            options=bad)
    mixed = ContinuationOptions(guide_path=[(0.1, {"j1": 0.3}), (0.2, {"j2": 0.9})])
    with pytest.raises(MotionError, match="same solved joints"):
        follow_object_joint(w, b, ["j1", "j2", "j3"], "obj", 0.2, "tip", rng=np.random.default_rng(0),
                            options=mixed)


def test_guide_path_through_the_start_configuration_still_reaches_the_goal(chain):
    """A guide whose reference is where the joints already are changes nothing that matters: the
    continuation still reaches the goal with the chain closed."""
    w, b = chain
    q0 = w.get_q(b)
    g = ContinuationOptions(guide_path=[(0.1, {"j1": q0["j1"]}), (0.2, {"j1": q0["j1"]})])
    res = follow_object_joint(w, b, ["j1", "j2", "j3"], "obj", 0.2, "tip", rng=np.random.default_rng(0),
                              options=g)
    assert res.success, res.reason
    assert res.max_grasp_error[0] < 0.005
