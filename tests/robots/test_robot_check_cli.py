"""``vkc-up robot check``: what it prints (DoF, group, tool frame, reach, disabled pairs and why) and the
picture of each shipped robot at home."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vkc_up.cli import main
from robot_texts import needs_erd


def _robot_pixels(path) -> float:
    """Fraction of grey or dark pixels: the robots are grey, black or dark; floor tiles and sky are not."""
    from PIL import Image

    a = np.asarray(Image.open(path).convert("RGB")).astype(int)
    return float((((a.max(axis=2) - a.min(axis=2)) < 30) & (a.max(axis=2) < 215)).mean())


@pytest.mark.slow
@pytest.mark.parametrize("name, dof, pairs", [("husky_ur5e", 9, "rigid"), ("husky_ur5e_box", 9, "rigid"),
                                              ("panda", 10, "adjacent"), ("kuka_iiwa", 10, "adjacent"),
                                              pytest.param("erd_panda", 10, "srdf: Adjacent", marks=needs_erd)])
def test_robot_check_prints_the_robot_and_writes_its_picture(name, dof, pairs, tmp_path, capsys):
    assert main(["robot", "check", name, "--out", str(tmp_path), "--samples", "3000", "--verbose"]) == 0
    out = capsys.readouterr().out
    assert f"DoF: {dof} (virtual base x, y, yaw on " in out
    assert "group:\n" in out and "end-effector: " in out and "tool: TCP at (" in out
    assert f"reach of {name}: TCP up to " in out
    assert "disabled collision pairs: " in out and f": {pairs}\n" in out
    png = tmp_path / f"{name}_home.png"
    assert f"picture: {png}" in out
    assert _robot_pixels(png) > 0.02


def test_robot_check_shows_srdf_reasons_and_held_joints(tmp_path, arm_urdf, srdf_text, capsys):
    (tmp_path / "mini.srdf").write_text(srdf_text)
    (tmp_path / "mini.yaml").write_text("urdf: mini.urdf\nsrdf: mini.srdf\ngroup: arm\nee_link: flange\n"
                                        "base: {replaces: [wheel_joint]}\n")
    assert main(["robot", "check", str(tmp_path / "mini.yaml"), "--samples", "500", "--verbose"]) == 0
    out = capsys.readouterr().out
    assert "  base - l1: srdf: Adjacent\n" in out and "  l2 - finger: srdf: Never\n" in out
    assert "held fixed: wheel_joint = 0, finger_joint = 0" in out
    assert "replaced by the virtual base: wheel_joint" in out
    assert "configurations: home" in out
    assert "  j1 [-2.000, 2.000] home 0.5000 velocity 1" in out


def test_robot_check_json(tmp_path, arm_urdf, capsys):
    (tmp_path / "mini.yaml").write_text("urdf: mini.urdf\ngroup: [j1, j2]\nee_link: flange\ntool: {xyz: [0, 0, 0.05]}\n")
    assert main(["robot", "check", str(tmp_path / "mini.yaml"), "--samples", "500", "--json"]) == 0
    out = capsys.readouterr().out
    doc = json.loads(out[out.index("{"):])
    assert doc["dof"] == 5 and doc["group"] == ["j1", "j2"] and doc["tcp"] == [0.0, 0.0, 0.05]
    assert doc["picture"] is None and 0.3 < doc["max_reach"] < 0.7
