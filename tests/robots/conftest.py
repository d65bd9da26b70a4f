"""Fixtures of the robot tests: the mini arm (tests/robots/robot_texts.py) as files and a tree."""

from __future__ import annotations

import pytest
from robot_texts import ARM_URDF, MINI_SRDF


@pytest.fixture
def srdf_text():
    """The mini arm's SRDF (groups of every kind, a state, an end effector, disabled pairs)."""
    return MINI_SRDF


@pytest.fixture
def arm_urdf(tmp_path):
    """The mini arm's URDF file."""
    path = tmp_path / "mini.urdf"
    path.write_text(ARM_URDF)
    return path


@pytest.fixture
def arm_tree(arm_urdf):
    """The mini arm's kinematic tree."""
    from vkc_up.kinematics import load_urdf

    return load_urdf(arm_urdf)
