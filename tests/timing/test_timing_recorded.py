"""Recorded paths from the motion planner: the drawer experiment (pick the handle, pull the drawer
open) and all ten actions of the arena task (stick, marker, cabinet door).

They hold the cases synthetic paths miss: IK jitter along closed-chain continuations, sharp
joint-space corners, and arm joints the planner clamped to their limits (cabinet opening).
"""

import json
from pathlib import Path

import numpy as np
import pytest

from limit_oracle import assert_within_limits

from vkc_up.kinematics.vkc import VIRTUAL_BASE_JOINTS
from vkc_up.timing import LimitDefaults, build_limits, parameterize

DATA = Path(__file__).parent / "data"
RECORDS = [(name, k, rec) for name in ("drawer", "arena")
           for k, rec in enumerate(json.loads((DATA / f"{name}_paths.json").read_text())["actions"])]


@pytest.mark.parametrize("method", ["toppra", "ruckig"])
@pytest.mark.parametrize("task,index,rec", RECORDS, ids=[f"{t}-{k}" for t, k, _ in RECORDS])
def test_recorded_experiment_paths_pass_verification(task, index, rec, method):
    names = rec["joint_names"]
    urdf = {n: {"lower": lo, "upper": hi, "velocity": v}
            for n, (lo, hi, v) in zip(names, rec["limits_lower_upper_velocity"])}
    limits = build_limits(names, urdf, base_joints=VIRTUAL_BASE_JOINTS,
                          defaults=LimitDefaults(acceleration=2.0, jerk=20.0))
    path = np.array(rec["path"])
    traj = parameterize(path, names, limits, method=method)
    assert_within_limits(traj, limits, path)
    assert traj.report.max_path_deviation <= 0.02
    np.testing.assert_allclose(traj.q[-1], path[-1], atol=1e-9)
