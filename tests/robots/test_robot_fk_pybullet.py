"""For each shipped robot, the exported VKC (virtual base + group, other joints held) puts every link
where PyBullet puts it on the robot's source URDF with the base at the virtual base pose and the held
joints at their values: 1,000 random joint vectors, PyBullet on the exported file and numpy FK alike.
The published robots of example-robot-data are checked on their files as published: PR2's mimic
joints set from their drivers in the source (PyBullet does not follow them), the UR5's world link the
source body's base.

PyBullet computes link states in single precision (about 1e-7 per metre from the origin), so the base
is sampled within +-3 m and poses are compared to 1e-6."""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest

from vkc_up.kinematics import se3
from vkc_up.kinematics.vkc import VIRTUAL_BASE_JOINTS
from vkc_up.robots import load_robot
from robot_texts import needs_erd

REPO = Path(__file__).resolve().parents[2]
#: The committed URDF of each built-in model (the file ``python -m vkc_up.kinematics.models`` writes).
BUILTIN_URDF = {"husky_ur5e": REPO / "urdf" / "husky_ur5e.urdf"}
N = 1000


@pytest.fixture(scope="module")
def bullet():
    import pybullet as p

    cid = p.connect(p.DIRECT)
    yield p, cid
    p.disconnect(cid)


def _source_urdf(robot) -> Path:
    if robot.urdf is not None:
        return robot.urdf
    return BUILTIN_URDF[robot.tree.name]  # a built-in model: its committed file


def _indices(p, cid, body):
    info = [p.getJointInfo(body, i, physicsClientId=cid) for i in range(p.getNumJoints(body, physicsClientId=cid))]
    return {i[1].decode(): i[0] for i in info}, {i[12].decode(): i[0] for i in info}


def _random_q(vkc, rng):
    limits = vkc.limits()
    Q = np.empty((N, len(vkc.joint_names)))
    for k, name in enumerate(vkc.joint_names):
        lo, hi, _ = limits[name]
        if name in VIRTUAL_BASE_JOINTS[:2]:
            lo, hi = -3.0, 3.0
        Q[:, k] = rng.uniform(-np.pi if lo is None else lo, np.pi if hi is None else hi, N)
    return Q


@functools.lru_cache(maxsize=None)
def _source_root_inertial(path: Path):
    from vkc_up.kinematics import load_urdf

    source = load_urdf(path, check_meshes=False)
    return source.links[source.root].inertial


def _source_base_pose(p, cid, body, robot, x, y, yaw):
    """Place the source body so that its root link frame sits at the virtual base pose (a dropped world
    root is joined to the robot's root by an identity joint in these files)."""
    T = se3.planar(x, y, yaw, robot.base.z)
    inertial = _source_root_inertial(_source_urdf(robot))
    if inertial is not None and inertial.origin is not None:
        T = T @ np.asarray(inertial.origin, dtype=float)  # PyBullet places a body's base by its inertial frame
    pos, quat = se3.matrix_to_pose(T)
    p.resetBasePositionAndOrientation(body, pos.tolist(), quat.tolist(), physicsClientId=cid)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["husky_ur5e", "husky_ur5e_box", "panda", "kuka_iiwa", "mini",
                                  *(pytest.param(n, marks=needs_erd)
                                    for n in ("erd_panda", "erd_tiago", "erd_pr2", "erd_ur5"))])
def test_exported_vkc_matches_pybullet_on_the_source_urdf(name, tmp_path, bullet, arm_urdf):
    """``mini``: links without inertials or visuals, a continuous wheel and a finger held."""
    p, cid = bullet
    if name == "mini":
        (tmp_path / "mini.yaml").write_text("urdf: mini.urdf\ngroup: [j1, j2]\nee_link: flange\n"
                                            "base: {z: 0.2, replaces: [wheel_joint]}\nstart: {finger_joint: 0.03}\n")
        name = str(tmp_path / "mini.yaml")
    robot = load_robot(name)
    vkc = robot.vkc()
    vkc.to_urdf(tmp_path / "out" / "vkc.urdf")
    exported = p.loadURDF(str(tmp_path / "out" / "vkc.urdf"), useFixedBase=True, physicsClientId=cid)
    source = p.loadURDF(str(_source_urdf(robot)), useFixedBase=True, physicsClientId=cid)
    ex_joint, ex_link = _indices(p, cid, exported)
    src_joint, src_link = _indices(p, cid, source)
    assert sorted(n for n in ex_joint if p.getJointInfo(exported, ex_joint[n], physicsClientId=cid)[2]
                  != p.JOINT_FIXED and n not in vkc.tree.mimic_joint_names) == sorted(vkc.joint_names)
    links = [n for n in robot.tree.links if n != robot.tree.root]
    assert set(links) <= set(src_link) and set(links) <= set(ex_link)
    for n, v in robot.held.items():
        p.resetJointState(source, src_joint[n], v, physicsClientId=cid)
    Q = _random_q(vkc, np.random.default_rng(7))
    P = vkc.fk_batch(Q)
    err_export = err_numpy = 0.0
    for k, row in enumerate(Q):
        q = dict(zip(vkc.joint_names, row))
        for n, v in q.items():
            p.resetJointState(exported, ex_joint[n], v, physicsClientId=cid)
            if n in src_joint:  # the arm group and the hand's joints; not the virtual base
                p.resetJointState(source, src_joint[n], v, physicsClientId=cid)
        for n, v in robot.tree.mimic_values({**robot.held, **q}).items():  # PyBullet does not follow them
            p.resetJointState(source, src_joint[n], v, physicsClientId=cid)
            if n in vkc.tree.mimic_joint_names:
                p.resetJointState(exported, ex_joint[n], v, physicsClientId=cid)
        _source_base_pose(p, cid, source, robot, *(q[n] for n in VIRTUAL_BASE_JOINTS))
        s_states = p.getLinkStates(source, [src_link[n] for n in links], physicsClientId=cid,
                                   computeForwardKinematics=True)
        e_states = p.getLinkStates(exported, [ex_link[n] for n in links], physicsClientId=cid,
                                   computeForwardKinematics=True)
        for n, s, e in zip(links, s_states, e_states):
            S = se3.pose_to_matrix(s[4], s[5])
            err_export = max(err_export, np.abs(se3.pose_to_matrix(e[4], e[5]) - S).max())
            err_numpy = max(err_numpy, np.abs(P[n][k] - S).max())
    print(f"{robot.name}: {len(links)} links, max pose error: exported {err_export:.1e}, numpy {err_numpy:.1e}")
    assert err_export < 1e-6 and err_numpy < 1e-6
    p.removeBody(exported, physicsClientId=cid)
    p.removeBody(source, physicsClientId=cid)
