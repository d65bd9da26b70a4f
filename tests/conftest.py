"""Fixtures shared across test folders: task specs broken on purpose, written as YAML task files.

The pipeline tests (``tests/test_pipeline.py``) and the CLI tests (``tests/commands``) feed the same
bad inputs through :func:`vkc_up.pipeline.run_task` and ``vkc-up demo``; the specs live here once.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml


class TaskFiles:
    """Task specs as dicts, each a small edit of a shipped task, and a writer for YAML task files.

    Args:
        folder: where :meth:`write` puts the files (the test's ``tmp_path``).
    """

    def __init__(self, folder: Path) -> None:
        self.folder = folder

    def write(self, spec: dict, name: str = "t.yaml") -> str:
        """Write ``spec`` as a YAML task file; returns its path."""
        p = self.folder / name
        p.write_text(yaml.safe_dump(spec))
        return str(p)

    def missing_urdf(self) -> dict:
        """The drawer task whose drawer model is a URDF file that does not exist
        (``<folder>/nowhere/drawer.urdf``)."""
        from vkc_up.scene.generators import drawer

        d = drawer().to_dict()
        d["objects"][0]["model"] = str(self.folder / "nowhere" / "drawer.urdf")
        return d

    @staticmethod
    def unsolvable() -> dict:
        """Two balls on two tables that must swap places, with no third table: every model and pose
        is fine, but no task plan reaches the goal (a ball can only be put on a free table)."""
        from vkc_up.scene.generators import rearrange

        d = rearrange(2, seed=0).to_dict()
        d["places"] = d["places"][:2]
        d["initial"] = {"ball_1": "table_1", "ball_2": "table_2"}
        d["goal"] = {"ball_1": "table_2", "ball_2": "table_1"}
        return d

    @staticmethod
    def unreachable_place(height: float = 2.6) -> dict:
        """One ball to carry from ``table_1`` to ``table_2``, whose place pose is raised to ``height``
        m: the plan (pick, place) is found, the pick works, but no arm reaches 2.6 m above the floor,
        so the place fails in the motion stage whatever the budget."""
        from vkc_up.scene.generators import rearrange

        d = rearrange(1, seed=0).to_dict()
        d["initial"], d["goal"] = {"ball_1": "table_1"}, {"ball_1": "table_2"}
        (place,) = [p for p in d["places"] if p["name"] == "table_2"]
        place["pose"]["xyz"][2] = float(height)
        return d


@pytest.fixture
def task_files(tmp_path) -> TaskFiles:
    """:class:`TaskFiles` writing into the test's ``tmp_path``."""
    return TaskFiles(tmp_path)
