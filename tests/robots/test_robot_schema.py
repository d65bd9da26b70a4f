"""The robot file's value checks (``vkc_up.robots.schema``): each accepts what it documents and refuses
the rest with one message naming the file and the key."""

from __future__ import annotations

import math

import pytest

from vkc_up.errors import RobotError
from vkc_up.robots import schema
from vkc_up.robots.schema import Where

TOP = Where("r.yaml")
TOOL = TOP / "tool"


def refuses(call, message: str) -> None:
    with pytest.raises(RobotError) as err:
        call()
    assert str(err.value) == message


def test_where_names_the_file_and_the_key_path():
    assert (TOP.source, TOP.path) == ("r.yaml", "")
    assert (TOOL / "xyz").path == "tool.xyz" and (TOP / 3).path == "3"
    assert str(TOP.error("bad")) == "r.yaml: bad" and str((TOOL / "xyz").error("bad")) == "r.yaml: tool.xyz: bad"


def test_mapping():
    assert schema.mapping(None, TOOL) == {} and schema.mapping({"xyz": 1}, TOOL, ("xyz",)) == {"xyz": 1}
    refuses(lambda: schema.mapping([1], TOOL), "r.yaml: tool: expected a mapping, got [1]")
    refuses(lambda: schema.mapping({1: 2}, TOOL), "r.yaml: tool: key 1 is not a string")
    refuses(lambda: schema.mapping({"x": 2}, TOOL, ("xyz", "rpy")), "r.yaml: tool: unknown key 'x' (known: xyz, rpy)")


def test_number():
    assert schema.number(2, TOOL) == 2.0 and isinstance(schema.number(2, TOOL), float)
    assert schema.number(-1.5, TOOL) == -1.5 and schema.number(1e-12, TOOL, positive=True) == 1e-12
    for bad in (True, "1", None, math.nan, math.inf):
        with pytest.raises(RobotError, match="^r.yaml: tool: expected a finite number, got "):
            schema.number(bad, TOOL)
    refuses(lambda: schema.number(0, TOOL, positive=True), "r.yaml: tool: must be > 0, got 0")
    refuses(lambda: schema.number(-2.0, TOOL, positive=True), "r.yaml: tool: must be > 0, got -2.0")


def test_vector_and_unit():
    assert schema.vector([1, 2, 3], TOOL) == (1.0, 2.0, 3.0) and schema.vector((1, 2), TOOL, n=2) == (1.0, 2.0)
    refuses(lambda: schema.vector([1, 2], TOOL), "r.yaml: tool: expected a list of 3 numbers, got [1, 2]")
    refuses(lambda: schema.vector("abc", TOOL), "r.yaml: tool: expected a list of 3 numbers, got 'abc'")
    refuses(lambda: schema.vector([1, "a", 3], TOOL), "r.yaml: tool: expected a finite number, got 'a'")
    assert schema.unit([3, 4, 0], TOOL) == pytest.approx((0.6, 0.8, 0.0))
    assert schema.unit([0, 0, -2], TOOL) == (0.0, 0.0, -1.0) and schema.unit([0, 5, 0], TOOL) == (0.0, 1.0, 0.0)
    refuses(lambda: schema.unit([0, 0, 0], TOOL), "r.yaml: tool: is a zero vector")
    refuses(lambda: schema.unit([1e-9, 0, 0], TOOL), "r.yaml: tool: is a zero vector")  # norm 1e-9: too short
    assert schema.unit([2e-9, 0, 0], TOOL) == (1.0, 0.0, 0.0)
    refuses(lambda: schema.unit([1, 2], TOOL / "approach"), "r.yaml: tool.approach: expected a list of 3 numbers, got [1, 2]")


def test_string_flag_and_names():
    assert schema.string("a", TOOL) == "a"
    refuses(lambda: schema.string("", TOOL), "r.yaml: tool: expected a non-empty string, got ''")
    refuses(lambda: schema.string(3, TOOL), "r.yaml: tool: expected a non-empty string, got 3")
    assert schema.flag(False, TOOL) is False
    refuses(lambda: schema.flag(1, TOOL), "r.yaml: tool: expected true or false, got 1")
    group = TOP / "group"
    assert schema.names(["a", "b"], group) == ("a", "b") and schema.names((), group) == ()
    refuses(lambda: schema.names("a", group), "r.yaml: group: expected a list of names, got 'a'")
    refuses(lambda: schema.names(["a", ""], group), "r.yaml: group: expected a non-empty string, got ''")
    refuses(lambda: schema.names(["b", "a", "b", "a", "a"], group), "r.yaml: group: 'a' is listed twice")
    refuses(lambda: schema.names(["c", "c"], group), "r.yaml: group: 'c' is listed twice")


def test_joint_values_and_layout_values_name_the_entry():
    home = TOP / "home"
    assert schema.joint_values({"j1": 1, "j2": -0.5}, home) == {"j1": 1.0, "j2": -0.5}
    assert schema.joint_values(None, home) == {}
    refuses(lambda: schema.joint_values({"j1": "x"}, home), "r.yaml: home.j1: expected a finite number, got 'x'")
    refuses(lambda: schema.joint_values([1], home), "r.yaml: home: expected a mapping, got [1]")
    layout = TOP / "layout"
    assert schema.layout_values({"standoff": 0.7, "seed_radius": 1}, layout) == {"standoff": 0.7, "seed_radius": 1.0}
    refuses(lambda: schema.layout_values({"standoff": 0}, layout), "r.yaml: layout.standoff: must be > 0, got 0")
    refuses(lambda: schema.layout_values({"standoff": "far"}, layout),
            "r.yaml: layout.standoff: expected a finite number, got 'far'")
    refuses(lambda: schema.layout_values({"height": 1}, layout),
            "r.yaml: layout: unknown key 'height' (known: table_height, standoff, seed_radius)")
    refuses(lambda: schema.layout_values(3, layout), "r.yaml: layout: expected a mapping, got 3")
