"""Tests of vkc_up.motion.world: loading, joint names, derived allowed collisions, continuous checks."""

from __future__ import annotations

import numpy as np
import pytest

from vkc_up.errors import MotionError
from vkc_up.motion.acm import LinkRef
from vkc_up.motion.world import World, dense_path_contacts, interpolate_path


def test_set_get_by_name_and_unknown_joint(slider_urdf):
    with World() as w:
        b = w.add_urdf("robot", slider_urdf, self_collision=True)
        assert list(b.joints) == ["slide", "turn"]
        w.set_q("robot", {"slide": 0.3, "turn": 0.5})
        assert w.get_q("robot")["slide"] == pytest.approx(0.3)
        pos, _ = w.link_pose("robot", "carriage")
        assert pos == pytest.approx([0.3, 0, 0.5])
        with pytest.raises(MotionError, match="no movable joint 'elbow'"):
            w.set_q("robot", {"elbow": 0.0})
        with pytest.raises(MotionError, match="already loaded"):
            w.add_box("robot", [0.1] * 3, [0, 0, 0])


def test_collision_with_box_and_margin(slider_urdf):
    with World() as w:
        b = w.add_urdf("robot", slider_urdf, self_collision=True)
        w.add_box("wall", [0.01, 0.3, 0.3], [1.0, 0, 0.5])
        w.derive_acm(robot="robot")
        w.set_q(b, {"slide": 0.0, "turn": 0.0})
        assert not w.in_collision()
        w.set_q(b, {"slide": 0.6})  # bar tip at 1.1 m: through the wall
        cs = w.contacts()
        assert cs and {cs[0].a, cs[0].b} == {LinkRef("robot", "arm"), LinkRef("wall", "wall")}
        w.set_q(b, {"slide": 0.485})  # 5 mm gap: free at margin 0, colliding at margin 1 cm
        assert not w.in_collision()
        assert w.in_collision(margin=0.01)
        pair = {LinkRef("robot", "arm"), LinkRef("wall", "wall")}
        d = min(c.distance for c in w.contacts(margin=0.01) if {c.a, c.b} == pair)
        assert d == pytest.approx(0.005, abs=1e-3)


def test_adjacent_pair_is_derived_not_typed(slider_urdf):
    with World() as w:
        w.add_urdf("robot", slider_urdf, self_collision=True)
        w.derive_acm(robot="robot")
        assert w.acm.is_disabled(LinkRef("robot", "carriage"), LinkRef("robot", "arm"))
        assert w.acm.is_disabled(LinkRef("robot", "root"), LinkRef("robot", "carriage"))


def test_touching_static_pair_gets_tolerance_not_a_free_pass(slider_urdf):
    with World() as w:
        w.add_urdf("robot", slider_urdf, self_collision=True)
        w.add_urdf("box2", slider_urdf, position=(0, 3, 0))  # fixed object far away
        w.add_box("table", [0.2, 0.2, 0.01], [0, 0, 0.0])
        w.add_box("crate", [0.05, 0.05, 0.05], [0, 0, 0.06])  # rests on the table top
        w.derive_acm(robot="robot")
        tol = w.acm.tolerance
        assert any({LinkRef("table", "table"), LinkRef("crate", "crate")} == set(k) for k in tol)
        assert not w.acm.is_disabled(LinkRef("table", "table"), LinkRef("crate", "crate"))


def test_continuous_check_cannot_step_through_2cm_obstacle(slider_urdf):
    with World() as w:
        b = w.add_urdf("robot", slider_urdf, self_collision=True)
        w.add_box("post", [0.01, 0.01, 0.3], [0.0, 0.4, 0.5])  # 2 cm post in the bar's sweep
        w.derive_acm(robot="robot")
        names = ["slide", "turn"]
        qa, qb = np.array([0.0, 0.0]), np.array([0.0, 3.0])  # one big rotation
        w.set_q_array(b, names, qa)
        assert not w.in_collision()
        w.set_q_array(b, names, qb)
        assert not w.in_collision()  # both ends are free ...
        assert not w.check_motion(b, names, qa, qb)  # ... but the sweep hits the post
        # a coarse 2-step discrete check would miss it
        w.set_q_array(b, names, (qa + qb) / 2)
        assert not w.in_collision()
        assert w.motion_steps(b, names, qa, qb) >= 3.0 * 0.5 / 0.01
        # a motion that stays clear passes
        assert w.check_motion(b, names, np.array([0.0, -0.5]), np.array([0.0, 0.5]))


def test_dense_recheck_and_interpolation(slider_urdf):
    with World() as w:
        b = w.add_urdf("robot", slider_urdf, self_collision=True)
        w.add_box("post", [0.01, 0.01, 0.3], [0.0, 0.4, 0.5])
        w.derive_acm(robot="robot")
        path = interpolate_path(np.array([[0.0, 0.0], [0.0, 3.0]]), 0.5)
        assert np.max(np.abs(np.diff(path, axis=0))) <= 0.5 + 1e-12
        bad = dense_path_contacts(w, b, ["slide", "turn"], path)
        assert bad and bad[0][1].b == LinkRef("post", "post") or bad[0][1].a == LinkRef("post", "post")
        ok = interpolate_path(np.array([[0.0, -0.5], [0.0, 0.5]]), 0.1)
        assert dense_path_contacts(w, b, ["slide", "turn"], ok) == []


def test_always_colliding_robot_pairs_are_derived(kuka_urdf):
    with World() as w:
        w.add_urdf("robot", kuka_urdf, self_collision=True)
        w.derive_acm(robot="robot")
        reasons = set(w.acm.disabled.values())
        assert "adjacent" in reasons
        # every link pair of the kuka that is not adjacent can be separated: not disabled
        assert not w.acm.is_disabled(LinkRef("robot", "lbr_iiwa_link_0"),
                                     LinkRef("robot", "lbr_iiwa_link_7"))
