"""The task's model checks, one refusal at a time, with the exact message each gives.

:func:`check_generator_params` is exercised on a generator of its own (every kind of default a
generator parameter can have); :func:`check_models` on the shipped door task and on a task with an
articulated URDF object, each edited in one place.
"""

from __future__ import annotations

import math
import re

import pytest
from box_drawer_task import DRAWER, drawer_box

from vkc_up.errors import TaskSpecError
from vkc_up.scene import TaskSpec
from vkc_up.scene.generators import get_task
from vkc_up.scene.model_checks import MAX_MODEL_PARAMETER, check_generator_params, check_models


def _gen(name="g", size=0.1, count=2, wall_length=1.0, flag=False, side="left"):
    """A generator with a number, an integer, a may-be-zero number, a flag and a text parameter."""


def _refused(params) -> str:
    with pytest.raises(TaskSpecError) as info:
        check_generator_params(_gen, params, "here")
    return str(info.value)


@pytest.mark.parametrize("params", [
    {}, {"size": MAX_MODEL_PARAMETER}, {"size": 1e-9}, {"count": 3}, {"wall_length": 0},
    {"wall_length": 0.0, "size": 2}, {"flag": True}, {"side": "x" * 40}, {"side": ""},
])
def test_sensible_generator_parameters_pass(params):
    check_generator_params(_gen, params, "here")


@pytest.mark.parametrize("params,message", [
    ({"colour": "red"}, "here: unknown model parameter 'colour' (known: count, flag, side, size, wall_length)"),
    ({"name": "other"}, "here: unknown model parameter 'name' (known: count, flag, side, size, wall_length)"),
    ({"flag": 1}, "here.flag: expected true or false, got 1"),
    ({"flag": "yes"}, "here.flag: expected true or false, got 'yes'"),
    ({"size": True}, "here.size: expected a number, got True"),
    ({"count": "3"}, "here.count: expected a number, got '3'"),
    ({"size": None}, "here.size: expected a number, got None"),
    ({"size": 0}, "here.size: expected a finite number > 0 and <= 100, got 0"),
    ({"size": -0.2}, "here.size: expected a finite number > 0 and <= 100, got -0.2"),
    ({"size": MAX_MODEL_PARAMETER + 1e-9}, "here.size: expected a finite number > 0 and <= 100, "
                                           "got 100.000000001"),
    ({"count": math.inf}, "here.count: expected a finite number > 0 and <= 100, got inf"),
    ({"size": math.nan}, "here.size: expected a finite number > 0 and <= 100, got nan"),
    ({"wall_length": -1e-9}, "here.wall_length: expected a finite number >= 0 and <= 100, got -1e-09"),
    ({"wall_length": 101}, "here.wall_length: expected a finite number >= 0 and <= 100, got 101"),
    ({"side": 3}, "here.side: expected a short string, got 3"),
    ({"side": "x" * 41}, "here.side: expected a short string, got '" + "x" * 41 + "'"),
])
def test_each_bad_generator_parameter_is_named(params, message):
    assert _refused(params) == message


def test_a_long_unknown_name_is_quoted_short():
    message = _refused({"size": 0.2, "k" * 60: 1})
    head, tail = "here: unknown model parameter ", " (known: count, flag, side, size, wall_length)"
    assert message.startswith(head + "'k") and message.endswith(tail)
    assert "..." in message and len(message) - len(head) - len(tail) == 40


def test_a_number_too_large_for_a_float_is_out_of_range():
    assert re.fullmatch(r"here\.size: number 10+\.\.\.0+ is out of range", _refused({"size": 10 ** 400}))


def test_every_parameter_is_checked_not_only_the_first():
    assert _refused({"size": 0.5, "side": "up", "count": -1}) == \
        "here.count: expected a finite number > 0 and <= 100, got -1"


def _door(edit) -> str:
    """check_models' message for the shipped door task after ``edit(dict)``."""
    data = get_task("door").to_dict()
    edit(data)
    with pytest.raises(TaskSpecError) as info:
        check_models(TaskSpec.from_dict(data))
    return str(info.value)


def _crate(**over) -> dict:
    return {"name": "crate", "pose": {"xyz": [9, 9, 0]}, "model": "cube", **over}


def test_the_shipped_tasks_pass():
    for name in ("door", "arena", "drawer"):
        check_models(get_task(name))


def test_door_task_refusals_name_the_entry():
    assert _door(lambda d: d["objects"][0]["params"].update(side="up")) == \
        "task 'door': object 'door_north': model 'door': door side must be 'right' or 'left', got 'up'"
    assert _door(lambda d: d["objects"][0]["params"].update(width=0)) == \
        "task 'door': object 'door_north': params.width: expected a finite number > 0 and <= 100, got 0"
    assert _door(lambda d: d["robot"]["params"].update(collision="sphere")).startswith(
        "task 'door': robot: robot 'husky_ur5e': params {'collision': 'sphere'} select no shipped variant")
    # obstacles are checked as objects are, after them
    assert _door(lambda d: d["obstacles"].append(_crate(params={"size": -1}))) == \
        "task 'door': obstacle 'crate': params.size: expected a finite number > 0 and <= 100, got -1"
    assert _door(lambda d: d["obstacles"].append(_crate(model="/nowhere/crate.urdf"))) == \
        "task 'door': obstacle 'crate': model file /nowhere/crate.urdf does not exist"
    both = _door(lambda d: (d["obstacles"].append(_crate(params={"size": -1})),
                            d["objects"][0]["params"].update(side="up")))
    assert both.startswith("task 'door': object 'door_north'")


def test_obstacles_without_a_model_are_skipped_and_later_ones_checked():
    data = get_task("door").to_dict()
    assert data["obstacles"][0].get("model") is None
    data["obstacles"].append(_crate(params={"mass": math.nan}))
    with pytest.raises(TaskSpecError, match=r"^task 'door': obstacle 'crate': params\.mass: .* got nan$"):
        check_models(TaskSpec.from_dict(data))


def _box(tmp_path, edit=None, text=None) -> str:
    """check_models' message for the articulated URDF box after ``edit(object dict)``."""
    spec = drawer_box()
    if text is not None:
        (tmp_path / "box.urdf").write_text(text)
        spec["objects"][0]["model"] = str(tmp_path / "box.urdf")
    if edit is not None:
        edit(spec["objects"][0])
    task = TaskSpec.from_dict(spec)
    with pytest.raises(TaskSpecError) as info:
        check_models(task)
    return str(info.value)


def test_urdf_object_refusals_name_the_entry(tmp_path):
    check_models(TaskSpec.from_dict(drawer_box()))
    pre = "task 'box_drawer': object 'box': "
    assert _box(tmp_path, lambda o: o.update(params={"size": 1})) == \
        pre + f"model {str(DRAWER)!r} is a URDF file: generator parameters do not apply"
    assert _box(tmp_path, lambda o: o.update(joint="handle_fixed")) == \
        pre + "joint 'box_handle_fixed' of its model is fixed, not prismatic or revolute"
    assert _box(tmp_path, lambda o: o.update(joint="hinge")) == \
        pre + f"joint 'box_hinge' is not a joint of its model {str(DRAWER)!r}"
    assert _box(tmp_path, lambda o: o["grasp"].update(link="knob")) == \
        pre + f"grasp link 'box_knob' is not a link of its model {str(DRAWER)!r}"
    assert _box(tmp_path, lambda o: o.update(model=str(tmp_path / "gone.urdf"))) == \
        pre + f"model file {tmp_path / 'gone.urdf'} does not exist"
    broken = DRAWER.read_text().replace('<child link="handle"/>', '<child link="ghost"/>', 1)
    assert broken != DRAWER.read_text()
    message = _box(tmp_path, text=broken)
    assert message.startswith(pre + f"{tmp_path / 'box.urdf'}") and "ghost" in message



def test_an_object_without_a_model_is_skipped_and_later_ones_checked():
    data = get_task("arena").to_dict()
    first = data["objects"][0]
    first.pop("model"), first.pop("params")
    data["objects"][-1]["params"]["width"] = -1
    with pytest.raises(TaskSpecError, match=r"^task 'arena': object 'cabinet0': params\.width: .* got -1$"):
        check_models(TaskSpec.from_dict(data))


def test_long_quoted_values_are_cut_at_their_own_caps(tmp_path):
    side = "s" * 40  # the longest text a parameter takes: the generator's message quotes it whole
    assert _door(lambda d: d["objects"][0]["params"].update(side=side)) == \
        f"task 'door': object 'door_north': model 'door': door side must be 'right' or 'left', got '{side}'"
    pre = "task 'door': obstacle 'crate': model file "
    for length, cut in ((150, False), (198, False), (199, True)):  # a path is quoted up to 200 characters
        path = "/nowhere/" + "p" * (length - len("/nowhere/.urdf")) + ".urdf"
        message = _door(lambda d: d["obstacles"].append(_crate(model=path)))
        shown = message[len(pre):-len(" does not exist")]
        assert message.startswith(pre) and (shown == path) != cut and ("..." in shown) == cut
        assert len(shown) == (198 if cut else length)
