"""``robot check`` predicts the demo: every posture (home, configurations, the hand open and closed) is
checked for self-collision against the allowed-collision matrix the motion session builds; a collision
exits 1 naming the pair and its depth; the disabled pairs are one summary line (listed with --verbose,
in --json); PyBullet prints nothing."""

from __future__ import annotations

import json

import pytest
from robot_texts import needs_erd

from vkc_up.cli import main

# a post on the base that the second link hits when j2 swings it horizontal (not at home)
BUMP = ("urdf: mini.urdf\ngroup: [j1, j2]\nee_link: flange\n"
        "collision: {base: {add: [{box: [0.1, 0.1, 0.1], xyz: [0.12, 0, 0.4]}]}}\n"
        "configurations: {bump: {j2: 1.5}, clear: {j2: -0.3}}\n")


def test_a_configuration_in_self_collision_exits_1_naming_the_pair(tmp_path, arm_urdf, capfd):
    (tmp_path / "bump.yaml").write_text(BUMP)
    assert main(["robot", "check", str(tmp_path / "bump.yaml"), "--samples", "300"]) == 1
    out, err = capfd.readouterr()
    assert err == ""  # no PyBullet chatter
    assert "self-collision at home: ok" in out and "self-collision at configuration clear: ok" in out
    line = next(x for x in out.splitlines() if x.startswith("problems: "))
    assert "configuration bump: IN SELF-COLLISION: base <-> l2 (-" in line and " mm)" in line
    assert "clear" not in line


def test_the_disabled_pairs_are_one_line_unless_verbose(tmp_path, arm_urdf, capsys):
    (tmp_path / "r.yaml").write_text("urdf: mini.urdf\ngroup: [j1, j2]\nee_link: flange\n")
    assert main(["robot", "check", str(tmp_path / "r.yaml"), "--samples", "300"]) == 0
    out = capsys.readouterr().out
    summary = [x for x in out.splitlines() if x.startswith("disabled collision pairs: ")]
    assert len(summary) == 1 and "--verbose lists them" in summary[0]
    assert " - " not in out.split(summary[0])[1].split("self-collision")[0]
    assert main(["robot", "check", str(tmp_path / "r.yaml"), "--samples", "300", "--verbose"]) == 0
    assert "  base - l1: adjacent" in capsys.readouterr().out


def test_json_has_the_pairs_and_every_posture(tmp_path, arm_urdf, capsys):
    (tmp_path / "bump.yaml").write_text(BUMP)
    assert main(["robot", "check", str(tmp_path / "bump.yaml"), "--samples", "300", "--json"]) == 1
    doc = json.loads(capsys.readouterr().out)
    assert doc["ok"] is False and set(doc["self_collision"]) == {"home", "configuration bump", "configuration clear"}
    (a, b, depth), *_ = doc["self_collision"]["configuration bump"]
    assert {a, b} == {"base", "l2"} and depth < 0
    assert ["base", "l1", "adjacent"] in doc["disabled_pairs"]


def test_the_hand_is_checked_open_and_closed(tmp_path, arm_urdf, capsys):
    # closed, the finger slides into a post on the base (not adjacent to it); open it is clear
    (tmp_path / "h.yaml").write_text(
        "urdf: mini.urdf\ngroup: [j1, j2]\nee_link: flange\nhand: {joints: [finger_joint]}\n"
        "collision: {base: {add: [{box: [0.02, 0.01, 0.02], xyz: [0, -0.012, 0.7]}]}}\n")
    assert main(["robot", "check", str(tmp_path / "h.yaml"), "--samples", "300"]) == 1
    out = capsys.readouterr().out
    assert "hand: open {finger_joint = 0.04}, closed {finger_joint = 0}" in out
    assert "self-collision at hand open: ok" in out
    assert "self-collision at hand closed: IN SELF-COLLISION: " in out


@needs_erd
def test_pal_tiago_home_exits_1_naming_hand_and_torso(tmp_path, capfd):
    from vkc_up.robots.description import SHIPPED_DIR

    (tmp_path / "tiago_pal_home.yaml").write_text(
        (SHIPPED_DIR / "erd_tiago.yaml").read_text().replace("srdf: tiago.srdf", f"srdf: {SHIPPED_DIR / 'tiago.srdf'}")
        .replace("home: ready", "home: {arm_1_joint: 0.20, arm_2_joint: -1.34, arm_3_joint: -0.20, arm_4_joint: 1.94,"
                 " arm_5_joint: -1.57, arm_6_joint: 1.37, arm_7_joint: 0.0}"))
    assert main(["robot", "check", str(tmp_path / "tiago_pal_home.yaml"), "--samples", "300"]) == 1
    out, err = capfd.readouterr()
    assert err == ""
    assert "self-collision at home: IN SELF-COLLISION: torso_lift_link <-> hand_little_flex_3_link (-2.9 mm)" in out


@needs_erd
@pytest.mark.parametrize("name", ["erd_tiago", "erd_pr2", "erd_ur5"])
def test_the_shipped_published_robots_pass_quietly(name, capfd):
    assert main(["robot", "check", name, "--samples", "300"]) == 0
    out, err = capfd.readouterr()
    assert err == "" and "b3Warning" not in out and "No inertial data" not in out
