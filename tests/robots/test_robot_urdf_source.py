"""URDF text as PyBullet reads it: XML declarations of other versions, ROS_PACKAGE_PATH packages, and the
URDF references of robot files."""

from __future__ import annotations

from vkc_up.kinematics.urdf_source import normalize_xml_declaration, resolve_urdf_reference, ros_package_dirs


def test_declared_versions_other_than_1_become_1_0():
    assert normalize_xml_declaration(b'<?xml version="0.0" ?>\n<robot/>') == b'<?xml version="1.0" ?>\n<robot/>'
    assert normalize_xml_declaration(b"  <?xml version='2' encoding='utf-8'?><robot/>") == (
        b"  <?xml version='1.0' encoding='utf-8'?><robot/>")
    for kept in (b'<?xml version="1.0"?><robot/>', b'<?xml version="1.1"?><r/>', b"<robot version='0.0'/>"):
        assert normalize_xml_declaration(kept) == kept


def test_ros_package_path_lists_packages_and_their_parents(tmp_path):
    (tmp_path / "src" / "a_pkg").mkdir(parents=True)
    (tmp_path / "b_pkg").mkdir()
    dirs = ros_package_dirs({"ROS_PACKAGE_PATH": f"{tmp_path / 'src'}:{tmp_path / 'b_pkg'}:/does/not/exist"})
    assert dirs["a_pkg"] == str(tmp_path / "src" / "a_pkg") and dirs["b_pkg"] == str(tmp_path / "b_pkg")
    assert ros_package_dirs({}) == {}


def test_references_resolve_and_report_what_they_tried(tmp_path):
    import pybullet_data

    path, _ = resolve_urdf_reference("pybullet_data:kuka_iiwa/model.urdf", None)
    assert path.is_file() and str(path).startswith(str(pybullet_data.getDataPath()))
    path, tried = resolve_urdf_reference("package://nowhere_pkg/r.urdf", tmp_path / "x" / "y")
    assert not path.is_file() and tmp_path / "x" / "y" / "nowhere_pkg" / "r.urdf" in tried
    (tmp_path / "r.urdf").write_text("<robot/>")
    assert resolve_urdf_reference("r.urdf", tmp_path)[0] == (tmp_path / "r.urdf").resolve()
    assert resolve_urdf_reference(f"file://{tmp_path / 'r.urdf'}", None)[0] == (tmp_path / "r.urdf").resolve()
