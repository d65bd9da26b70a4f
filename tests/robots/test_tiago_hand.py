"""TIAGo's Hey5 hand (``erd_tiago``) grasps the cubes and the drawer and door handles through
``vkc-up demo``: every action succeeds, every segment verifies, and the replay meets no contact but
the hand's with what it holds, from the approach to the end of the retreat (the replay counts any
other). Its fingers curl with its three motors (the robot file couples their segments). Its open
fingers reach 9.5 cm past the TCP, so a handle's pre-grasp backs off that much further (:func:`~vkc_up.motion.kinds.grasp_stages.approach_distances`); without it the fingers touch
the handle before the approach, and without the stages the run is not staged at all.
"""

from __future__ import annotations

import json

import pytest
from robot_texts import needs_erd

from vkc_up.cli import main


@needs_erd
@pytest.mark.slow
@pytest.mark.parametrize("task", [["--task", "drawer"], ["--task", "door"], ["--task", "rearrange", "--objects", "2"]],
                         ids=["drawer", "door", "rearrange"])
def test_the_hey5_hand_grasps_with_contact_only_while_it_holds(task, tmp_path, capfd):
    out = tmp_path / "out"
    assert main(["demo", *task, "--robot", "erd_tiago", "--out", str(out), "--no-render"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] is True and summary["n_succeeded"] == len(summary["actions"])
    assert all(a["replay_collisions"] == 0 and a["verified"] for a in summary["actions"])
    plan = json.loads((out / "trajectory.json").read_text())
    names = plan["joint_names"]
    assert any(n.startswith("hand_") for n in names)  # the Hey5's joints are columns
    # the fingers curl with the motors (the robot file's mimic couplings)
    closed = []  # (motor, one of its segments) wherever a finger has closed
    for seg in plan["segments"]:
        for motor, segment in (("hand_thumb_joint", "hand_thumb_flex_1_joint"),
                               ("hand_index_joint", "hand_index_flex_1_joint"),
                               ("hand_mrl_joint", "hand_ring_flex_2_joint")):
            i, j = seg["joint_names"].index(motor), seg["joint_names"].index(segment)
            closed += [(row[i], row[j]) for row in seg["q"] if row[i] > 0.05]
    assert all(b == pytest.approx(0.3 * a) for a, b in closed)
    assert closed


def _hold(out):
    """The joint values (name -> value) at the end of the first pick's finger closing (its segment
    that moves the hand's motors)."""
    plan = json.loads((out / "trajectory.json").read_text())
    for seg in (seg for seg in plan["segments"] if seg["action"] == plan["segments"][0]["action"]):
        i = seg["joint_names"].index("hand_index_joint")
        if seg["q"][-1][i] - seg["q"][0][i] > 0.05:
            return dict(zip(seg["joint_names"], seg["q"][-1]))
    raise AssertionError("no finger closed in the pick")


@needs_erd
@pytest.mark.parametrize("task,handle", [("drawer", "drawer0_handle_link"), ("door", "door_north_handle_link")])
def test_the_hey5_curls_its_fingers_round_the_handles_bar(task, handle, tmp_path):
    """The Hey5 takes a handle in a hook (:func:`~vkc_up.motion.grasp_candidates.hook_frame`): at the
    end of the grasp its index and middle-ring-little fingers have curled part way (stopped short of
    the closed state) and lie on the handle's bar, within the closing's tolerance of it. With the
    drawer's written grasp, which parallel grippers take, the fingertips rest on the drawer front and
    no finger closes at all (the door's lever, 10 cm off its pane, leaves the fingers room either way)."""
    from vkc_up.motion.kinds.fingers import CONTACT_TOL
    from vkc_up.motion.session import MotionSession
    from vkc_up.pipeline.robot_swap import with_robot
    from vkc_up.scene.generators import get_task

    out = tmp_path / "out"
    assert main(["demo", "--task", task, "--robot", "erd_tiago", "--out", str(out), "--no-render"]) == 0
    q = _hold(out)
    closed = {"hand_index_joint": 1.5, "hand_mrl_joint": 1.5}  # the SRDF's close state
    for motor, value in closed.items():
        assert 0.3 < q[motor] < value - 0.1, motor  # curled, and stopped by what it holds
    with MotionSession(with_robot(get_task(task, robot="erd_tiago"), "erd_tiago")) as s:
        s.set_q({n: v for n, v in q.items() if n in s.vkc.joint_names})
        near = {(c.a.link if c.a.owner == "robot" else c.b.link) for c in s.world.contacts(margin=2 * CONTACT_TOL)
                if {c.a.link, c.b.link} & {handle}}
    assert any(n.startswith("hand_index") for n in near) and any(n.startswith(("hand_middle", "hand_ring", "hand_little")) for n in near), near


@needs_erd
def test_the_arena_stick_held_from_above_clears_the_open_hand():
    """The Hey5's open fingers lie on the palm's plane: with the TCP on that plane a held 6 cm stick
    was 2.6 cm into them, and once the grasp allowance moved on to the cube the stick fetches, every
    IK candidate of that pick collided. Its TCP is in front of the palm, so the stick's box, where
    the arena's top grasp holds it, is clear of every contact link's box."""
    import numpy as np

    from vkc_up.kinematics import se3
    from vkc_up.robots import load_robot
    from vkc_up.robots.hand_geometry import geometry_points
    from vkc_up.robots.layout import arena_layout

    robot = load_robot("erd_tiago")
    layout = arena_layout(robot)
    half = layout.stick_thickness / 2.0
    # the stick's centre line lies stick_tcp along the approach (x) past the TCP, across the hand (z)
    lo, hi = np.array([layout.stick_tcp - half, -half, -1.0]), np.array([layout.stick_tcp + half, half, 1.0])
    poses = robot.tree.fk({**robot.home, **robot.held, **robot.hand.open})
    tool_T_world = se3.inverse(robot.tool.tool_pose(poses[robot.ee_link]))
    for name in robot.hand.contact_links:
        for c in robot.tree.links[name].collisions:
            pts = geometry_points(c.geometry)
            if not len(pts):
                continue
            T = tool_T_world @ poses[name] @ (np.eye(4) if c.origin is None else c.origin)
            p = pts @ T[:3, :3].T + T[:3, 3]
            assert np.any(p.max(axis=0) < lo) or np.any(p.min(axis=0) > hi), name


@needs_erd
@pytest.mark.slow
def test_the_hey5_hand_does_the_arena(tmp_path):
    """The whole tool-use task: the stick held clear of the fingers fetches the cube, and the cube
    picked from above off the floor goes into the cabinet turned so the palm is on top of it (the
    task's own orientation puts the palm under it, in the shelf: :mod:`vkc_up.motion.place_turns`)."""
    out = tmp_path / "out"
    assert main(["demo", "--task", "arena", "--robot", "erd_tiago", "--out", str(out), "--no-render"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] is True and summary["n_succeeded"] == 10
    assert all(a["replay_collisions"] == 0 and a["verified"] for a in summary["actions"])
