"""Generated task specs agree with the kinematics models the motion side builds them from."""

import numpy as np
import pytest

from vkc_up.scene.generators import arena, door, drawer, rearrange
from vkc_up.kinematics.models import object_model

TASKS = [rearrange(3, seed=1), drawer(), door(), arena()]


def same_rotation(q1, q2):
    q1, q2 = np.asarray(q1) / np.linalg.norm(q1), np.asarray(q2) / np.linalg.norm(q2)
    return abs(abs(float(np.dot(q1, q2))) - 1.0) < 1e-6  # q and -q are the same rotation


@pytest.mark.parametrize("task", TASKS, ids=lambda t: t.name)
def test_objects_match_their_models(task):
    for obj in task.objects:
        model = object_model(obj.model, obj.name, **obj.params)
        assert model.kind == obj.kind, obj.name
        assert model.attach_link == obj.grasp.link, obj.name
        assert np.allclose(model.grasp_xyz, obj.grasp.pose.xyz, atol=1e-6), obj.name
        assert same_rotation(model.grasp_quat, obj.grasp.pose.quat), obj.name
        assert model.joint == obj.joint, obj.name
        for js in obj.states:
            assert model.states[js.name] == pytest.approx(js.value), (obj.name, js.name)


def test_model_obstacles_build():
    for obst in arena().obstacles:
        assert object_model(obst.model, obst.name, **obst.params).kind == "static"
