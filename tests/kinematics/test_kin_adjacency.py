"""The shared ``rigid`` / ``adjacent`` rules: one function serves the world's matrix and the robot file."""

from vkc_up.kinematics.adjacency import ADJACENT, RIGID, kinematic_pairs, rigid_groups

#: base -fixed- plate -rev- l1 -fixed- cover, l1 -rev- l2 -fixed- tip; base -fixed- (no geometry) mast
TREE = {"plate": ("base", True), "l1": ("plate", False), "cover": ("l1", True),
        "l2": ("l1", False), "tip": ("l2", True), "mast": ("base", True)}


def test_rigid_groups_follow_fixed_joints_only():
    g = rigid_groups(TREE, ["lone"])
    assert g["base"] == {"base", "plate", "mast"} and g["l1"] == {"l1", "cover"} and g["tip"] == {"l2", "tip"}
    assert g["lone"] == {"lone"}


def test_pairs_are_within_groups_then_across_movable_joints_among_the_given_links():
    pairs = kinematic_pairs(TREE, ["base", "plate", "l1", "cover", "l2", "tip"])
    rigid = {frozenset(p[:2]) for p in pairs if p[2] == RIGID}
    adjacent = {frozenset(p[:2]) for p in pairs if p[2] == ADJACENT}
    assert rigid == {frozenset(p) for p in [("base", "plate"), ("l1", "cover"), ("l2", "tip")]}
    assert adjacent == {frozenset(p) for p in [("base", "l1"), ("base", "cover"), ("plate", "l1"),
                                               ("plate", "cover"), ("l1", "l2"), ("l1", "tip"),
                                               ("cover", "l2"), ("cover", "tip")]}
    assert [p[2] for p in pairs] == [RIGID] * 3 + [ADJACENT] * 8
    assert not any("mast" in p for p in pairs)  # left out of the links: in no pair, still in its group
