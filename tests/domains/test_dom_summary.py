"""Table I from the generated domains."""

from vkc_up.domains import build_problem
from vkc_up.scene.generators import arena, rearrange
from vkc_up.domains.summary import describe_problem


def test_table_one_counts_come_from_the_domains():
    vkc = describe_problem(build_problem(arena(), "vkc"))
    conv = describe_problem(build_problem(arena(), "conventional"))
    assert vkc.actions == {"pick-vkc": 3, "place-vkc": 3}
    assert conv.actions == {"move": 2, "pick": 3, "place": 3, "open": 4, "close": 4}
    for p in ("Graspable", "RigidObj", "ArtiObj", "ToolObj", "ContainSpace", "objConf", "free", "carry",
              "occupied", "Carried"):
        assert p in vkc.predicates
    for p in ("HasTool", "AbleToPick", "Reachable", "robotAt"):
        assert p in conv.predicates and p not in vkc.predicates
    assert "Graspable" in vkc.static and "objConf" in vkc.dynamic and "Reachable" in conv.static
    d = conv.to_dict()
    assert d["n_actions"] == 5 and d["n_predicates"] == len(conv.predicates)


def test_rearrange_vkc_has_fewer_objects_than_conventional():
    t = rearrange(8, seed=0)
    v, c = describe_problem(build_problem(t, "vkc")), describe_problem(build_problem(t, "conventional"))
    assert c.objects == v.objects + 9  # one base state per table plus base_start, minus the vkc object
