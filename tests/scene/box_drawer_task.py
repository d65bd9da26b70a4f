"""The hand-written box with a prismatic drawer (``data/box_drawer.urdf``) and the task spec that
opens it, shared by the URDF-model tests and the bad-input tests that edit either."""

from __future__ import annotations

from pathlib import Path

DRAWER = Path(__file__).parent / "data" / "box_drawer.urdf"


def drawer_box() -> dict:
    """A task opening the box's drawer (joint ``slide``, 0.3 m) by its ``handle`` link."""
    return {
        "name": "box_drawer",
        "robot": {"base": [1.6, 0.0, 3.1]},
        "objects": [{"name": "box", "kind": "articulated", "model": str(DRAWER), "joint": "slide",
                     "pose": {"xyz": [0.0, 0.0, 0.3]},
                     "grasp": {"link": "handle", "xyz": [0.2, 0.0, 0.0], "quat": [0.0, 0.0, 1.0, 0.0]},
                     "states": [{"name": "closed", "value": 0.0}, {"name": "opened", "value": 0.3}]}],
        "places": [],
        "initial": {"box": "closed"},
        "goal": {"box": "opened"},
    }
