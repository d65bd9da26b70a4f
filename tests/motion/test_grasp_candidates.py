"""Grasp candidates (vkc_up.motion.grasp_candidates) and the open hand's extent they are built from."""

from __future__ import annotations

import numpy as np
import pytest

from vkc_up.motion.grasp_candidates import CLEARANCE, cube_tool_frames
from vkc_up.robots import task_robot
from vkc_up.robots.hand_geometry import HandExtent, hand_extent

#: A parallel gripper 2 cm past its TCP, 8 cm open, 4 cm thick.
SHORT = HandExtent((-0.1, -0.05, -0.02), (0.02, 0.05, 0.02))
#: Fingers 10 cm past the TCP and a palm 20 cm across (TIAGo's Hey5, about).
LONG = HandExtent((-0.13, -0.05, -0.1), (0.1, 0.01, 0.1))


def _lowest(T, extent):
    return float(np.min((extent.corners @ T[:3, :3].T + T[:3, 3])[:, 2]))


def test_a_short_hand_gets_four_top_turns_then_side_grasps_all_clear_of_the_support():
    frames = cube_tool_frames(np.eye(3), 0.06, SHORT, 0.08)
    tops = [T for T in frames if T[2, 0] < -0.5]
    assert len(tops) == 4  # quarter turns about the vertical symmetry axis
    assert {tuple(np.round(T[:3, 1], 6)) for T in tops} == {(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0)}
    assert frames[:4] == tops  # top grasps first
    assert all(abs(T[2, 0]) < 1e-9 for T in frames[4:])  # then the approach is horizontal
    for T in frames:
        assert _lowest(T, SHORT) >= -0.03 + CLEARANCE - 1e-9  # the support is at z = -0.03


def test_a_long_fingered_hand_grasps_from_above_with_the_tcp_raised():
    frames = cube_tool_frames(np.eye(3), 0.06, LONG, 0.08)
    tops = [T for T in frames if T[2, 0] < -0.5]
    assert len(tops) == 4
    for T in tops:  # raised until the fingertips stop 1 cm above the table
        assert T[2, 3] == pytest.approx(0.1 - 0.03 + CLEARANCE)
    for T in frames:  # from the side only where the 20 cm palm stays above the table
        assert _lowest(T, LONG) >= -0.03 + CLEARANCE - 1e-9
    assert len(frames) < len(cube_tool_frames(np.eye(3), 0.06, SHORT, 0.08))


def test_a_cube_wider_than_the_opening_has_no_candidate():
    assert cube_tool_frames(np.eye(3), 0.075, SHORT, 0.08) == []


def test_the_tasks_own_grasp_comes_first_and_its_turn_leads_the_top_grasps():
    first = np.eye(4)
    first[:3, 0], first[:3, 1], first[:3, 2] = (0, 0, -1), (0, -1, 0), (-1, 0, 0)
    frames = cube_tool_frames(np.eye(3), 0.06, SHORT, 0.08, first=first)
    assert np.allclose(frames[0][:3, :3], first[:3, :3])
    assert np.allclose(frames[1][:3, 1], (0, -1, 0))


def test_the_hey5_hand_reaches_far_past_its_tcp_and_the_pandas_does_not():
    tiago = hand_extent(task_robot("erd_tiago"))
    panda = hand_extent(task_robot("panda"))
    assert tiago.forward > 0.08  # the open fingers, 9.5 cm past hand_grasping_frame
    assert panda.forward < 0.02  # the fingertips at the TCP
    assert hand_extent(task_robot("husky_ur5e")) is None  # no hand described


def test_the_hey5_fingers_are_contact_links():
    contact = task_robot("erd_tiago").hand.contact_links
    assert "hand_palm_link" in contact and "hand_index_flex_3_link" in contact


def test_a_task_file_sets_grasp_stage_distances_over_the_defaults():
    import dataclasses

    from vkc_up.errors import TaskSpecError
    from vkc_up.motion.kinds.grasp_stages import DEFAULT_STAGES, GraspStageOptions, stage_options
    from vkc_up.scene.generators import rearrange
    from vkc_up.scene.spec import GRASP_STAGE_KEYS, TaskSpec

    assert set(GRASP_STAGE_KEYS) <= {f.name for f in dataclasses.fields(GraspStageOptions)}
    d = rearrange(1, seed=2).to_dict()
    task = TaskSpec.from_dict({**d, "grasp_stages": {"approach": 0.12, "retreat": 0.0}})
    assert stage_options(task) == dataclasses.replace(DEFAULT_STAGES, approach=0.12, retreat=0.0)
    assert TaskSpec.from_dict(task.to_dict()).grasp_stages == {"approach": 0.12, "retreat": 0.0}
    with pytest.raises(TaskSpecError, match=r"grasp_stages.*unknown key\(s\) 'pregrasp'"):
        TaskSpec.from_dict({**d, "grasp_stages": {"pregrasp": 0.1}})
    with pytest.raises(TaskSpecError, match=r"grasp_stages\.lift.*0\.\.0\.5 m"):
        TaskSpec.from_dict({**d, "grasp_stages": {"lift": -0.1}})


@pytest.mark.parametrize("robot,hooked", [("erd_tiago", True), ("panda", False)])
def test_a_hand_that_wraps_holds_the_drawer_handle_in_a_hook(robot, hooked):
    """The session's drawer grasp for the Hey5 (fingers 9.5 cm past the TCP, 8 cm open) is the
    written one turned a quarter about the bar: the approach up (the wrist below the handle), the
    closing axis into the drawer front, where the written grasp approached, the TCP on the bar still;
    the Panda's pads pinch the bar as written."""
    from vkc_up.kinematics import se3
    from vkc_up.motion.grasp_candidates import wraps
    from vkc_up.motion.session import MotionSession
    from vkc_up.pipeline.robot_swap import with_robot
    from vkc_up.scene.generators import get_task

    task = with_robot(get_task("drawer", robot=robot), robot)
    written = next(o for o in task.objects if o.name == "drawer0").grasp
    with MotionSession(task) as s:
        held = s.object_spec("drawer0").grasp
        assert wraps(hand_extent(s.robot), s.robot.hand.width) is hooked
        link = se3.pose_to_matrix(*s.world.link_pose(s.world.body("drawer0"), written.link))
        before, after = (link @ s.robot.tool.tool_pose(se3.pose_to_matrix(g.pose.xyz, g.pose.quat))
                         for g in (written, held))
    assert np.allclose(after[:3, 3], before[:3, 3], atol=1e-9)  # the TCP on the bar either way
    if hooked:
        assert after[2, 0] == pytest.approx(1.0)  # approaching from below
        assert np.allclose(after[:3, 1], before[:3, 0], atol=1e-9)  # closing where the written grasp approached
        assert abs(float(after[:3, 2] @ before[:3, 2])) == pytest.approx(1.0)  # turned about the bar
    else:
        assert held == written
