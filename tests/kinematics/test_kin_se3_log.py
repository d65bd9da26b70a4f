import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from vkc_up.kinematics.se3 import rotation_log


@pytest.mark.parametrize("regime", ["generic", "near_zero", "near_pi"])
def test_rotation_log_inverts_exp_to_1e_10_in_every_regime(regime):
    rng = np.random.default_rng(7)
    for _ in range(2000):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = {"generic": rng.uniform(0, np.pi),
                 "near_zero": 10 ** rng.uniform(-10, -2),
                 "near_pi": np.pi - 10 ** rng.uniform(-9, -2)}[regime]
        R = Rotation.from_rotvec(axis * angle).as_matrix()
        assert np.linalg.norm(rotation_log(R) - axis * angle) < 1e-10
