"""Recorded paths from the motion planner (drawer experiment: pick the handle, pull the drawer open).

The place path is a closed-chain continuation with IK jitter and sharp joint-space corners: the case
that needs simplification before splining and corner caps for Ruckig.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from vkc_up.timing import LimitDefaults, build_limits, parameterize
from vkc_up.kinematics.vkc import VIRTUAL_BASE_JOINTS

DATA = json.loads((Path(__file__).parent / "data" / "drawer_paths.json").read_text())


@pytest.mark.parametrize("method", ["toppra", "ruckig"])
@pytest.mark.parametrize("index", [0, 1])
def test_drawer_experiment_paths_pass_verification(index, method):
    rec = DATA["actions"][index]
    names = rec["joint_names"]
    urdf = {n: {"lower": lo, "upper": hi, "velocity": v}
            for n, (lo, hi, v) in zip(names, rec["limits_lower_upper_velocity"])}
    limits = build_limits(names, urdf, base_joints=VIRTUAL_BASE_JOINTS,
                          defaults=LimitDefaults(acceleration=2.0, jerk=20.0))
    path = np.array(rec["path"])
    traj = parameterize(path, names, limits, method=method)
    assert traj.report.ok
    assert traj.report.max_path_deviation <= 0.02
    np.testing.assert_allclose(traj.q[-1], path[-1], atol=1e-9)
