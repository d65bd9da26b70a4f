"""The URDF reader's checks, each refusal with its exact one-line message.

Every case is a two-link URDF string (``a`` -> joint ``j`` -> ``b``) edited in one place, so the
message starts with ``<urdf string>:``; mesh cases use files in a temporary folder.
"""

from __future__ import annotations

import math
import os
import re

import pytest

from vkc_up.errors import UrdfError
from vkc_up.kinematics import load_urdf
from vkc_up.kinematics.urdf_io import MAX_JOINTS, MAX_LINKS, read_mimic

LIMIT = '<limit lower="-1" upper="1" velocity="1" effort="1"/>'


def _urdf(link_a="", joint="", *, jtype="revolute", limit=LIMIT, extra="", b="<link name=\"b\"/>") -> str:
    return (f'<robot name="r"><link name="a">{link_a}</link>{b}'
            f'<joint name="j" type="{jtype}"><parent link="a"/><child link="b"/>{joint}{limit}</joint>'
            f"{extra}</robot>")


def _refused(text, **kw) -> str:
    with pytest.raises(UrdfError) as info:
        load_urdf(text, **kw)
    return str(info.value)


def test_the_template_loads():
    tree = load_urdf(_urdf())
    assert (tree.joints["j"].type, tree.joints["j"].lower, tree.joints["j"].upper) == ("revolute", -1.0, 1.0)


@pytest.mark.parametrize("text, message", [
    ('<robot name="r"><link name="a"/><link/></robot>', "<link> number 1 has no name"),
    (_urdf('<collision><geometry><box size="1 1 1"/><sphere radius="1"/></geometry></collision>'),
     "link 'a' has a collision geometry with children ['box', 'sphere']"),
    (_urdf("<visual><geometry></geometry></visual>"), "link 'a' has a visual geometry with children []"),
    (_urdf('<visual><geometry><capsule radius="1"/></geometry></visual>'),
     "link 'a' has a visual geometry with children ['capsule']"),
    ('<robot name="r"><link name="a"/><link name="b"/><joint type="fixed"><parent link="a"/><child link="b"/>'
     "</joint></robot>", "<joint> number 0 has no name"),
    (_urdf(jtype=""), "joint 'j' has no type"),
    ('<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="fixed"><child link="b"/></joint></robot>',
     "joint 'j' has no <parent link=...>"),
    ('<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="fixed"><parent link="a"/>'
     '<child link=""/></joint></robot>', "joint 'j' has no <child link=...>"),
    (_urdf(joint='<origin xyz="1 2"/>'), "<origin xyz=...> of joint 'j' must be three finite numbers"),
    (_urdf(joint='<origin rpy="0 0 x"/>'), "<origin rpy=...> of joint 'j' must be three finite numbers"),
    (_urdf('<visual><origin rpy="0 0 nan"/><geometry><sphere radius="1"/></geometry></visual>'),
     "<origin rpy=...> of link 'a' must be three finite numbers"),
    (_urdf(joint='<axis xyz="0 0 1 0"/>'), "<axis xyz=...> of joint 'j' must be three finite numbers"),
    (_urdf(joint='<axis xyz="0 inf 1"/>'), "<axis xyz=...> of joint 'j' must be three finite numbers"),
    (_urdf(limit='<limit lower="x" upper="1" velocity="1" effort="1"/>'),
     "joint 'j': <limit lower=...> must be one finite number"),
    (_urdf(limit='<limit lower="0" upper="1 2" velocity="1" effort="1"/>'),
     "joint 'j': <limit upper=...> must be one finite number"),
    (_urdf(limit='<limit lower="nan" upper="1" velocity="1" effort="1"/>'),
     "joint 'j': <limit lower=...> must be one finite number"),
    (_urdf(limit='<limit lower="0" upper="1" velocity="inf" effort="1"/>'),
     "joint 'j': <limit velocity=...> must be one finite number"),
    (_urdf(limit='<limit lower="0" upper="1" velocity="1" effort="-inf"/>'),
     "joint 'j': <limit effort=...> must be one finite number"),
    (_urdf(limit='<limit lower="0" upper="1" velocity="-0.1" effort="1"/>'),
     "joint 'j': <limit> velocity and effort must be >= 0"),
    (_urdf(limit='<limit lower="0" upper="1" velocity="1" effort="-0.1"/>'),
     "joint 'j': <limit> velocity and effort must be >= 0"),
    (_urdf(limit='<limit lower="1" upper="0.5" velocity="1" effort="1"/>'), "joint 'j': <limit> lower is above upper"),
    (_urdf(jtype="prismatic", limit='<limit lower="-inf" upper="inf" velocity="1" effort="1"/>'),
     "prismatic joint 'j' has limits [-inf, inf]: a prismatic joint needs finite limits (only a revolute joint "
     "may be unbounded both ways: continuous)"),
    (_urdf(limit='<limit lower="-inf" upper="2" velocity="1" effort="1"/>'),
     "revolute joint 'j' has limits [-inf, 2.0]: a revolute joint needs finite limits (only a revolute joint "
     "may be unbounded both ways: continuous)"),
    (_urdf(limit='<limit lower="-2" upper="inf" velocity="1" effort="1"/>'),
     "revolute joint 'j' has limits [-2.0, inf]: a revolute joint needs finite limits (only a revolute joint "
     "may be unbounded both ways: continuous)"),
    (_urdf(jtype="prismatic", limit=""), "prismatic joint 'j' has no <limit>"),
    (_urdf("<visual><origin xyz=\"0 0 0\"/></visual>"), "link 'a' visual: no <geometry>"),
    (_urdf("<collision></collision>"), "link 'a' collision: no <geometry>"),
    (_urdf('<visual><geometry><mesh filename=""/></geometry></visual>'), "link 'a' visual: mesh without a filename"),
    (_urdf(joint='<dynamics damping="x"/>'), "joint 'j': <dynamics damping=...> must be one finite number"),
    (_urdf(joint='<dynamics friction="inf"/>'), "joint 'j': <dynamics friction=...> must be one finite number"),
    (_urdf('<collision><geometry><sphere radius="-1"/></geometry></collision>'),
     "link 'a' collision: radius -1.0 is not a non-negative number"),
    (_urdf('<visual><geometry><cylinder radius="0.1" length="-2"/></geometry></visual>'),
     "link 'a' visual: length -2.0 is not a non-negative number"),
    (_urdf('<visual><geometry><box size="1 -1 1"/></geometry></visual>'),
     "link 'a' visual: box size [1.0, -1.0, 1.0] is not 3 non-negative numbers"),
    (_urdf('<inertial><mass value="-1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>'),
     "link 'a' inertial: mass -1.0 is not a non-negative number"),
    (_urdf('<inertial><mass value="nan"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>'),
     "link 'a' inertial: mass nan is not a non-negative number"),
])
def test_each_malformed_element_is_one_exact_line(text, message):
    assert _refused(text) == f"<urdf string>: {message}"


@pytest.mark.parametrize("mimic, message", [
    ("<mimic/>", "has no joint=..."),
    ('<mimic joint="k"/>', "names joint 'k', which does not exist"),
    ('<mimic joint="j0" multiplier="x"/>', "multiplier 'x' is not a finite number"),
    ('<mimic joint="j0" offset="inf"/>', "offset 'inf' is not a finite number"),
    ('<mimic joint="j0" multiplier="nan"/>', "multiplier 'nan' is not a finite number"),
])
def test_a_bad_mimic_names_its_line(mimic, message):
    text = ('<robot name="r">\n<link name="z"/><link name="a"/><link name="b"/>\n'
            f'<joint name="j0" type="revolute"><parent link="z"/><child link="a"/>{LIMIT}</joint>\n'
            f'<joint name="j" type="revolute"><parent link="a"/><child link="b"/>{LIMIT}\n{mimic}</joint>\n</robot>')
    assert _refused(text) == f"<urdf string>:5: joint 'j': <mimic> {message}"


def test_limits_as_the_joint_type_reads_them():
    both = load_urdf(_urdf(limit='<limit lower="-inf" upper="inf" velocity="2" effort="3"/>')).joints["j"]
    assert (both.type, both.lower, both.upper, both.velocity, both.effort) == ("continuous", None, None, 2.0, 3.0)
    cont = load_urdf(_urdf(jtype="continuous")).joints["j"]
    assert (cont.type, cont.lower, cont.upper, cont.velocity) == ("continuous", None, None, 1.0)
    for jtype in ("prismatic", "revolute"):
        bare = load_urdf(_urdf(jtype=jtype, limit='<limit velocity="1" effort="1"/>')).joints["j"]
        assert (bare.lower, bare.upper) == (0.0, 0.0)  # URDF's defaults for a missing lower / upper
    no_rates = load_urdf(_urdf(limit='<limit lower="-1" upper="1"/>')).joints["j"]
    assert (no_rates.lower, no_rates.upper) == (-1.0, 1.0)
    equal = load_urdf(_urdf(limit='<limit lower="0.5" upper="0.5" velocity="0" effort="0"/>')).joints["j"]
    assert (equal.lower, equal.upper, equal.velocity, equal.effort) == (0.5, 0.5, 0.0, 0.0)
    fixed = load_urdf(_urdf(jtype="fixed", limit="")).joints["j"]
    assert (fixed.lower, fixed.upper, fixed.velocity) == (None, None, None)


def test_defaults_of_origin_axis_dynamics_and_mimic():
    j = load_urdf(_urdf()).joints["j"]
    assert j.origin.tolist() == [[1.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1.0]]
    assert j.axis.tolist() == [1.0, 0.0, 0.0] and (j.damping, j.friction, j.mimic) == (None, None, None)
    k = load_urdf(_urdf(joint='<origin xyz="1 2 3"/><axis xyz="0 0 1"/><dynamics damping="0.5" friction="0.25"/>'))
    k = k.joints["j"]
    assert k.origin[:3, 3].tolist() == [1.0, 2.0, 3.0] and k.axis.tolist() == [0.0, 0.0, 1.0]
    assert (k.damping, k.friction) == (0.5, 0.25)


def test_mimic_defaults_and_values():
    text = ('<robot name="r"><link name="z"/><link name="a"/><link name="b"/><link name="c"/>'
            f'<joint name="j0" type="revolute"><parent link="z"/><child link="a"/>{LIMIT}</joint>'
            f'<joint name="j" type="revolute"><parent link="a"/><child link="b"/>{LIMIT}<mimic joint="j0"/></joint>'
            f'<joint name="k" type="revolute"><parent link="b"/><child link="c"/>{LIMIT}'
            '<mimic joint="j0" multiplier="-2" offset="0.5"/></joint></robot>')
    tree = load_urdf(text)
    m, n = tree.joints["j"].mimic, tree.joints["k"].mimic
    assert (m.joint, m.multiplier, m.offset) == ("j0", 1.0, 0.0)
    assert (n.joint, n.multiplier, n.offset) == ("j0", -2.0, 0.5)


def test_read_mimic_reads_the_file_and_names_bad_numbers(tmp_path):
    text = ('<robot name="r"><link name="z"/><link name="a"/><link name="b"/><link name="c"/>'
            f'<joint name="j0" type="revolute"><parent link="z"/><child link="a"/>{LIMIT}</joint>'
            f'<joint name="j" type="revolute"><parent link="a"/><child link="b"/>{LIMIT}'
            '<mimic joint="j0" multiplier="3"/></joint>'
            '<joint name="f" type="fixed"><parent link="b"/><child link="c"/><mimic joint="j0"/></joint></robot>')
    path = tmp_path / "m.urdf"
    path.write_text(text)
    got = read_mimic(path)
    assert list(got) == ["j"] and (got["j"].joint, got["j"].multiplier, got["j"].offset) == ("j0", 3.0, 0.0)
    path.write_text(text.replace(' multiplier="3"', ''))
    assert (read_mimic(path)["j"].multiplier, read_mimic(path)["j"].offset) == (1.0, 0.0)
    path.write_text("<robot")
    with pytest.raises(UrdfError, match=rf"^{re.escape(str(path))}: not valid XML: "):
        read_mimic(path)
    path.write_text(text.replace('multiplier="3"', 'offset="x"'))
    with pytest.raises(UrdfError) as info:
        read_mimic(path)
    assert str(info.value) == f"{path}: joint 'j': <mimic> numbers do not parse"


def _chain(n_links: int, n_joints: int | None = None) -> str:
    links = "".join(f'<link name="l{i}"/>' for i in range(n_links))
    n_joints = n_links - 1 if n_joints is None else n_joints
    joints = "".join(f'<joint name="j{i}" type="fixed"><parent link="l{i % (n_links - 1)}"/>'
                     f'<child link="l{i % (n_links - 1) + 1}"/></joint>' for i in range(n_joints))
    return f'<robot name="r">{links}{joints}</robot>'


def test_link_and_joint_caps():
    assert len(load_urdf(_chain(MAX_LINKS)).links) == MAX_LINKS  # at the cap: loads
    assert _refused(_chain(MAX_LINKS + 1)) == \
        f"<urdf string>: {MAX_LINKS + 1} <link> elements, more than the cap of {MAX_LINKS}"
    assert _refused(_chain(3, MAX_JOINTS + 1)) == \
        f"<urdf string>: {MAX_JOINTS + 1} <joint> elements, more than the cap of {MAX_JOINTS}"


def test_sources_a_path_bytes_or_a_string():
    assert load_urdf(_urdf().encode()).source == "<urdf string>"
    assert load_urdf("\n  " + _urdf()).source == "<urdf string>"  # leading blanks: still XML
    with pytest.raises(UrdfError) as info:
        load_urdf(3.5)
    assert str(info.value) == "load_urdf expects a path or an XML string, got float"


def _mesh_urdf(filename: str, scale: str = "") -> str:
    attr = f' scale="{scale}"' if scale else ""
    return _urdf(f'<visual><geometry><mesh filename="{filename}"{attr}/></geometry></visual>')


def test_mesh_files_resolve_or_are_named(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "m.stl").write_bytes(b"solid m\nendsolid m\n")
    mesh = tmp_path / "meshes" / "m.stl"
    tree = load_urdf(_mesh_urdf(f"file://{mesh}"))
    assert tree.links["a"].visuals[0].geometry.mesh.filename == str(mesh.resolve())
    pkg = load_urdf(_mesh_urdf("package://kit/meshes/m.stl"), package_dirs={"kit": str(tmp_path)})
    assert pkg.links["a"].visuals[0].geometry.mesh.filename == str(mesh.resolve())
    (tmp_path / "r.urdf").write_text(_mesh_urdf("meshes/m.stl"))
    assert load_urdf(tmp_path / "r.urdf").links["a"].visuals[0].geometry.mesh.filename == str(mesh.resolve())
    assert _refused(_mesh_urdf("meshes/m.stl")) == \
        "<urdf string>: link 'a' visual: relative mesh file 'meshes/m.stl' in a URDF string with no directory"
    assert _refused(_mesh_urdf("package://nokit/m.stl"), package_dirs={"kit": str(tmp_path)}) == \
        "<urdf string>: link 'a' visual: mesh file 'package://nokit/m.stl' not found (package 'nokit' not located)"
    gone = tmp_path / "gone.stl"
    assert _refused(_mesh_urdf(str(gone))) == \
        f"<urdf string>: link 'a' visual: mesh file {str(gone)!r} does not exist (looked at {gone})"
    assert _refused(_mesh_urdf(str(tmp_path / "meshes"))) == \
        f"<urdf string>: link 'a' visual: {tmp_path / 'meshes'}: the mesh file is a folder, not a regular file"
    assert _refused(_mesh_urdf(str(mesh), scale="1 2")) == \
        "<urdf string>: link 'a' visual: mesh scale [1.0, 2.0] is not 1 or 3 numbers"
    assert load_urdf(_mesh_urdf("meshes/m.stl"), check_meshes=False).links["a"].visuals[0].geometry.mesh.filename \
        == "meshes/m.stl"


def test_a_mesh_under_a_folder_name_that_is_not_utf8_is_named(tmp_path):
    folder = os.fsdecode(os.fsencode(tmp_path) + b"/\xff")
    os.mkdir(folder)
    with open(os.path.join(folder, "m.stl"), "w") as f:
        f.write("solid m\nendsolid m\n")
    urdf = os.path.join(folder, "r.urdf")
    with open(urdf, "w") as f:
        f.write(_mesh_urdf("m.stl"))
    mesh = os.path.join(folder, "m.stl")
    assert _refused(urdf) == (f"{urdf}: link 'a' visual: the mesh's path {ascii(mesh)} is not UTF-8, so no URDF "
                              "can name it (rename the folder)")
    assert _refused(_mesh_urdf("package://kit/m.stl"), package_dirs={"kit": folder}) == (
        f"<urdf string>: link 'a' visual: the mesh's path {ascii(mesh)} is not UTF-8, so no URDF can name it "
        "(rename the folder)")


def test_external_entities_are_not_expanded(tmp_path):
    (tmp_path / "more.xml").write_text('<link name="c"/>')
    text = (f'<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY more SYSTEM "{(tmp_path / "more.xml").as_uri()}">]>\n'
            + _urdf(extra="&more;"))
    assert sorted(load_urdf(text).links) == ["a", "b"]


def test_a_model_of_finite_numbers_passes_every_check():
    tree = load_urdf(_urdf('<visual><origin xyz="0 0 1" rpy="0 0 0"/><geometry><cylinder radius="0.1" length="0.5"/>'
                           '</geometry></visual><inertial><mass value="0"/><inertia ixx="1" iyy="1" izz="1" ixy="0" '
                           'ixz="0" iyz="0"/></inertial>'))
    assert math.isclose(tree.links["a"].visuals[0].geometry.cylinder.length, 0.5)
    flat = load_urdf(_urdf('<collision><geometry><box size="0 1 1"/></geometry></collision>'
                           '<visual><geometry><sphere radius="0"/></geometry></visual>'))  # zero sizes: allowed
    assert flat.links["a"].collisions[0].geometry.box.size.tolist() == [0.0, 1.0, 1.0]


def test_names_messages_and_comments_the_reader_keeps(tmp_path):
    assert load_urdf(_urdf()).name == "r"
    assert _refused(_urdf("<visual><geometry><sphere/></geometry></visual>")) == \
        "<urdf string>: malformed URDF element: 'radius'"
    assert _refused(_urdf(extra='<origin xyz="1"/>')) == "<urdf string>: <origin xyz=...> must be three finite numbers"
    with pytest.raises(UrdfError, match=r"no such URDF file"):
        load_urdf(tmp_path / "none.urdf")
    commented = _urdf('<visual><geometry><!-- a unit box --><box size="1 1 1"/></geometry></visual>')
    assert load_urdf(commented).links["a"].visuals[0].geometry.box.size.tolist() == [1.0, 1.0, 1.0]
    # a joint without <limit> does not end the limit checks of the joints after it
    later = _urdf(jtype="fixed", limit="", extra='<link name="c"/><joint name="k" type="revolute"><parent link="b"/>'
                  '<child link="c"/><limit lower="2" upper="1" velocity="1" effort="1"/></joint>')
    assert _refused(later) == "<urdf string>: joint 'k': <limit> lower is above upper"
