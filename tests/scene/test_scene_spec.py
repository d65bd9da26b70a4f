"""Task spec: construction, YAML round trip, and validation errors that name the offending entry."""

import math

import pytest

from vkc_up.scene.generators import arena, door, drawer, rearrange
from vkc_up.errors import TaskSpecError
from vkc_up.robots import load_robot
from vkc_up.scene import TaskSpec, dump_task, load_task

GENERATED = [rearrange(1), rearrange(5, seed=3), drawer(), door(), arena(), arena(seed=2)]


def swap_spec(**over):
    """Two balls, three tables (plain data, as a user would write it)."""
    d = {
        "name": "swap",
        "robot": {"base": [0.0, 0.0, 0.0]},
        "objects": [{"name": "a", "kind": "rigid"}, {"name": "b", "kind": "rigid"}],
        "places": [{"name": f"t{i}", "pose": {"xyz": [i, 0, 0.7]}, "base": [i, -0.8, 1.57]}
                   for i in (1, 2, 3)],
        "initial": {"a": "t1", "b": "t2"},
        "goal": {"a": "t2", "b": "t1"},
    }
    d.update(over)
    return d


@pytest.mark.parametrize("task", GENERATED, ids=lambda t: t.name)
def test_dict_and_yaml_round_trip(task, tmp_path):
    again = TaskSpec.from_dict(task.to_dict())
    assert again.to_dict() == task.to_dict()
    dump_task(task, tmp_path / "t.yaml")
    assert load_task(tmp_path / "t.yaml").to_dict() == task.to_dict()


def test_geometry_is_carried():
    t = arena()
    cab = t.object("cabinet0")
    assert cab.joint == "cabinet0_cabinet_door_joint"
    assert cab.state("opened").value == pytest.approx(-1.5) and cab.state("opened").opens
    assert cab.grasp.link == "cabinet0_handle_link"
    stick = t.place("loc_on_table1").pose
    assert stick.xyz == (2.5, 1.0, 0.8)
    # authors' (w,x,y,z) = (0.7071, 0, 0, -0.7071) is a yaw of -pi/2; ours is (x, y, z, w)
    assert stick.quat == pytest.approx((0.0, 0.0, -math.sqrt(0.5), math.sqrt(0.5)), abs=1e-4)
    assert all(p.base is not None for p in t.places)
    assert t.robot.arm == {}  # the arm starts at the robot file's home: the authors' "home" state
    assert load_robot(t.robot.model).home["ur_arm_elbow_joint"] == pytest.approx(-2.2043)


def test_rearrange_is_seeded_and_one_object_per_table():
    a, b, c = rearrange(8, seed=4), rearrange(8, seed=4), rearrange(8, seed=5)
    assert a.to_dict() == b.to_dict()
    assert a.to_dict() != c.to_dict()
    assert len(a.places) == 9 and len(a.objects) == 8 and len(a.obstacles) == 9
    assert len(set(a.initial.values())) == 8 and len(set(a.goal.values())) == 8
    # tables stand apart, robot starts inside the ring
    xy = [p.pose.xyz[:2] for p in a.places]
    gaps = [math.dist(p, q) for i, p in enumerate(xy) for q in xy[i + 1:]]
    assert min(gaps) > 1.0
    assert math.hypot(a.robot.base.x, a.robot.base.y) < math.hypot(*xy[0]) - 1.0


@pytest.mark.parametrize("m", [0, -2, 1.5, True])
def test_rearrange_rejects_bad_counts(m):
    with pytest.raises(TaskSpecError, match="number of objects"):
        rearrange(m)


@pytest.mark.parametrize("change, message", [
    ({"goal": {"a": "t2", "zz": "t1"}}, r"goal: unknown object 'zz'"),
    ({"initial": {"a": "t1", "b": "t1"}}, r"initial: state 't1' used twice \(a and b\)"),
    ({"goal": {"a": "t3", "b": "t3"}}, r"goal: state 't3' used twice"),
    ({"initial": {"a": "t1"}}, r"initial: no state for object\(s\) b"),
    ({"goal": {"a": "t9"}}, r"goal: a is put at unknown place 't9'"),
    ({"objects": [{"name": "a", "kind": "soft"}, {"name": "b"}]}, r"objects\[0\] \(a\): unknown kind 'soft'"),
    ({"objects": [{"name": "a"}, {"name": "a"}]}, r"name 'a' used twice"),
    ({"objects": [{"name": "2a"}, {"name": "b"}]}, r"objects\[0\]: invalid name '2a'"),
    ({"objects": [{"name": "vkc"}, {"name": "b"}]}, r"reserved"),
    ({"places": [{"name": "t1", "pose": {"xyz": [0, 0]}}]}, r"places\[0\].pose.xyz: expected a list of 3"),
    ({"places": [{"name": "t1", "pose": {"xyz": [0, 0, 0], "quat": [0, 0, 0, 0]}}]}, r"zero quaternion"),
    ({"places": [{"name": "t1"}]}, r"places\[0\] \(t1\): missing 'pose'"),
    ({"colour": "red"}, r"task: unknown key\(s\) 'colour'"),
    ({"goal": {}}, r"empty goal"),
])
def test_validation_names_the_entry(change, message):
    with pytest.raises(TaskSpecError, match=message):
        TaskSpec.from_dict(swap_spec(**change))


def cabinet_spec(**over):
    d = swap_spec(objects=[
        {"name": "a", "kind": "rigid"}, {"name": "b", "kind": "rigid"},
        {"name": "cab", "kind": "articulated", "joint": "cab_door_joint", "contains": ["t3"],
         "states": [{"name": "closed", "value": 0.0, "base": [0, 1, 0]},
                    {"name": "opened", "value": -1.5, "opens": True, "base": [0, 1, 0]}]}],
        initial={"a": "t1", "b": "t2", "cab": "closed"})
    d.update(over)
    return d


def test_articulated_object_spec_is_accepted():
    t = TaskSpec.from_dict(cabinet_spec())
    assert t.state_symbol("cab", "opened") == "cab_opened"
    assert "cab_closed" in t.state_symbols()
    assert t.container_of("t3").name == "cab"


@pytest.mark.parametrize("change, message", [
    ({"goal": {"cab": "t3"}}, r"articulated object cab given the pose 't3'"),
    ({"goal": {"cab": "ajar"}}, r"cab has no joint state 'ajar'"),
    ({"goal": {"a": "cab_opened"}}, r"unknown place 'cab_opened'"),
])
def test_articulated_misuse_is_rejected(change, message):
    with pytest.raises(TaskSpecError, match=message):
        TaskSpec.from_dict(cabinet_spec(**change))


def test_articulated_state_given_as_pose_is_rejected():
    d = cabinet_spec()
    d["objects"][2]["states"][1] = {"name": "opened", "pose": {"xyz": [0, 0, 0]}}
    with pytest.raises(TaskSpecError, match=r"states\[1\]: an articulated object's states are joint values"):
        TaskSpec.from_dict(d)


def test_rigid_object_with_joint_is_rejected():
    d = swap_spec(objects=[{"name": "a", "joint": "j"}, {"name": "b"}])
    with pytest.raises(TaskSpecError, match=r"only articulated objects have 'joint'"):
        TaskSpec.from_dict(d)


def test_malformed_yaml_gives_file_and_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nobjects: [a, b\nplaces: []\n")
    with pytest.raises(TaskSpecError, match=r"bad.yaml: malformed YAML at line \d+, column \d+"):
        load_task(bad)


def test_duplicate_yaml_keys_are_rejected(tmp_path):
    bad = tmp_path / "dup.yaml"
    bad.write_text("name: x\ngoal: {a: t1, a: t2}\n")
    with pytest.raises(TaskSpecError, match=r"duplicate key 'a'"):
        load_task(bad)


def test_missing_and_empty_files(tmp_path):
    with pytest.raises(TaskSpecError, match="no such task file"):
        load_task(tmp_path / "nope.yaml")
    (tmp_path / "e.yaml").write_text("")
    with pytest.raises(TaskSpecError, match="empty task file"):
        load_task(tmp_path / "e.yaml")


def test_errors_from_a_file_name_the_file(tmp_path):
    import yaml

    p = tmp_path / "g.yaml"
    p.write_text(yaml.safe_dump(swap_spec(goal={"zz": "t1"})))
    with pytest.raises(TaskSpecError, match=r"g.yaml: task 'swap': goal: unknown object 'zz'"):
        load_task(p)


def test_junk_anywhere_gives_a_task_spec_error():
    """Replace every entry of a generated spec by junk values: the result validates or raises
    TaskSpecError with a one-line message of bounded length, never another exception; most
    replacements are rejected and the untouched spec is accepted."""
    import copy

    base = arena().to_dict()
    junk = [None, -1, "x", [], {}, [1, 2], True, float("nan")]

    def paths(d, pre=()):
        items = d.items() if isinstance(d, dict) else enumerate(d) if isinstance(d, list) else []
        for k, v in items:
            yield pre + (k,)
            yield from paths(v, pre + (k,))

    TaskSpec.from_dict(copy.deepcopy(base))
    tried = rejected = 0
    for p in paths(base):
        for j in junk:
            d = copy.deepcopy(base)
            t = d
            for k in p[:-1]:
                t = t[k]
            t[p[-1]] = j
            tried += 1
            try:
                TaskSpec.from_dict(d)
            except TaskSpecError as err:
                rejected += 1
                assert "\n" not in str(err) and len(str(err)) < 600, str(err)[:200]
    assert rejected > tried // 2, (rejected, tried)


def test_pose_and_joint_value_lookups():
    t = arena()
    assert t.pose_of("marker0").xyz == (-1.0, 4.0, 0.1)
    assert t.pose_of("marker0", "loc_cabinet_room").xyz == (0.0, -2.05, 1.1)
    assert t.pose_of("cabinet0").xyz == (0.0, -2.3, 0.0)
    assert t.joint_value_of("cabinet0") == 0.0
    assert t.joint_value_of("cabinet0", "opened") == -1.5
    assert t.joint_value_of("stick0") is None
    with pytest.raises(TaskSpecError, match="no joint state 'ajar'"):
        t.joint_value_of("cabinet0", "ajar")


def test_robot_model_params_round_trip(tmp_path):
    """The door task's robot carries the box base collision as model parameters; dict and YAML keep
    them; a malformed params entry names robot.params."""
    t = door()
    assert dict(t.robot.params) == {"collision": "box"}
    assert not drawer().robot.params
    back = TaskSpec.from_dict(t.to_dict())
    assert dict(back.robot.params) == {"collision": "box"}
    path = tmp_path / "door.yaml"
    dump_task(t, path)
    assert dict(load_task(path).robot.params) == {"collision": "box"}
    d = t.to_dict()
    d["robot"]["params"] = ["box"]
    with pytest.raises(TaskSpecError, match="robot.params"):
        TaskSpec.from_dict(d)
