"""One regression test per row of issue 24's table of hostile input (special files, content in errors,
tracebacks, caps, late validation, ``chain --out``); rows 1, 2 and 4 (signals, concurrent runs) are in
``tests/commands/test_cli_signals.py``, as they need real child processes.

Every run goes through :class:`fuzzlib.Sandbox`, so each also checks the common invariants.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import textwrap

import pytest
import yaml

from fuzzlib import PDDL_DIR, URDF_DIR, Sandbox, check_invariants
from vkc_up.scene.generators import drawer

SHADOW_LINE = "root:$6$secret-hash:20228:0:99999:7:::"


@pytest.fixture
def box():
    sandbox = Sandbox()
    yield sandbox
    sandbox.close()


def _bad(box: Sandbox, argv, out=None, needle: str = ""):
    o = box.run(argv, out=out)
    check_invariants(o, bad=True)
    errors = [ln for ln in o.stderr.strip().splitlines() if not ln.startswith(("usage:", " "))]
    assert len(errors) == 1, o.stderr
    assert needle in errors[0], o.stderr
    return errors[0]


def _task(box: Sandbox, data, name="t.yaml") -> str:
    (box.work / name).write_text(yaml.safe_dump(data, sort_keys=False))
    return name


# ------------------------------------------------------------------------- row 3: special files
@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
def test_a_task_linked_to_a_device_is_refused_unread(box, device):
    os.symlink(device, box.work / "t.yaml")
    _bad(box, ["plan", "--task", "t.yaml"], needle="the task file is a device, not a regular file")


def test_a_fifo_is_refused_without_waiting_for_a_writer(box):
    os.mkfifo(box.work / "t.yaml")
    _bad(box, ["plan", "--task", "t.yaml", "--timeout", "5"], needle="FIFO")
    os.mkfifo(box.work / "d.pddl")
    _bad(box, ["solve", "d.pddl", str(PDDL_DIR / "vkc" / "drawer" / "problem.pddl")], needle="FIFO")


# ------------------------------------------------------------------- row 6: no content in errors
def _secret_file(box: Sandbox) -> str:
    (box.work / "shadow").write_text(SHADOW_LINE + "\ndaemon:*:20228:0:99999:7:::\n")
    return str(box.work / "shadow")


def test_errors_about_a_file_that_is_not_input_quote_none_of_it(box):
    secret = _secret_file(box)
    for argv in (["robot", "check", secret],
                 ["solve", str(PDDL_DIR / "vkc" / "drawer" / "domain.pddl"), secret],
                 ["solve", secret, str(PDDL_DIR / "vkc" / "drawer" / "problem.pddl")]):
        line = _bad(box, argv)
        assert "secret" not in line.replace(secret, "") and "root" not in line, line
    d = drawer().to_dict()
    d["robot"]["model"] = secret
    line = _bad(box, ["demo", "--task", _task(box, d), "--out", "o", "--no-render"], out="o",
                needle="not a robot file")
    assert "root" not in line.replace(secret, "")


# ------------------------------------------------------------------- row 7: tracebacks, limits
def test_a_robot_file_that_is_not_utf8_is_one_line(box):
    (box.work / "r.yaml").write_bytes(b"urdf: caf\xe9.urdf\n")
    _bad(box, ["robot", "check", "r.yaml"], needle="r.yaml:1: not UTF-8 text (byte 0xe9")


@pytest.mark.parametrize("timeout", ["1e7", "1e10"])
@pytest.mark.parametrize("planner", ["fd", "bfws"])
def test_a_timeout_the_clocks_cannot_arm_is_refused_up_front(box, timeout, planner):
    _bad(box, ["plan", "--task", "drawer", "--planner", planner, "--timeout", timeout], needle="at most")


def test_a_timeout_at_the_cap_is_honoured(box):
    o = box.run(["plan", "--task", "drawer", "--planner", "fd", "--timeout", "1e6"])
    check_invariants(o, timeout_s=1e6)
    assert o.code == 0 and "solved" in o.stdout


def _urdf_variant(box: Sandbox, pattern: str, repl: str, name: str) -> str:
    text = (URDF_DIR / "husky_ur5e.urdf").read_text()
    new = re.sub(pattern, repl, text, count=1)
    assert new != text
    (box.work / name).write_text(new)
    return name


def _chain_refuses(box: Sandbox, urdf: str, needle: str) -> None:
    """``chain`` on the husky URDF variant ``urdf`` exits 2 with ``needle`` and writes nothing."""
    _bad(box, ["chain", "--robot", urdf, "--ee", "ur_arm_ee_link", "--out", "v.urdf"], out=["v.urdf", "v.json"],
         needle=needle)


def test_infinite_joint_limits_are_refused_at_load(box):
    # half-bounded: no joint type allows it (a revolute joint on (-inf, inf) is read as continuous)
    urdf = _urdf_variant(box, r'upper="[^"]*"', 'upper="inf"', "inf.urdf")
    _chain_refuses(box, urdf, "needs finite limits")


def test_infinite_velocity_limit_is_refused_at_load(box):
    urdf = _urdf_variant(box, r'velocity="[^"]*"', 'velocity="inf"', "vinf.urdf")
    _chain_refuses(box, urdf, "must be one finite number")


def test_too_many_joints_for_pybullet_are_refused_at_load(box):
    links = "".join(f'<link name="l{i}"/>' for i in range(131))
    joints = "".join(f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
                     f'<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
                     for i in range(130))
    (box.work / "long.urdf").write_text(f'<robot name="r">{links}{joints}</robot>')
    _bad(box, ["chain", "--robot", "long.urdf", "--ee", "l130", "--out", "v.urdf"], out=["v.urdf", "v.json"],
         needle="more than the cap of")


# ------------------------------------------------------------------------------ row 9: caps
def test_reach_samples_are_capped(box):
    _bad(box, ["robot", "check", "husky_ur5e", "--samples", "100000000"], needle="more than the cap of")


def test_a_huge_sparse_mesh_is_refused_unread(box):
    text = (URDF_DIR / "drawer.urdf").read_text()
    mesh = box.work / "big.stl"
    with open(mesh, "wb") as fh:
        fh.truncate(1 << 30)  # 1 GB, sparse: costs no disk
    geometry = re.search(r"<collision>.*?<geometry>(.*?)</geometry>", text, re.S).group(1)
    (box.work / "m.urdf").write_text(text.replace(geometry, '<mesh filename="big.stl"/>', 1))
    _bad(box, ["chain", "--robot", "m.urdf", "--ee", "x", "--out", "v.urdf"], out=["v.urdf", "v.json"],
         needle="cap on mesh files")


def test_a_huge_urdf_is_refused_unread(box):
    with open(box.work / "big.urdf", "wb") as fh:
        fh.truncate(1 << 30)
    _bad(box, ["chain", "--robot", "big.urdf", "--ee", "x", "--out", "v.urdf"], out=["v.urdf", "v.json"],
         needle="cap on URDF files")


def test_a_tool_frame_far_away_is_refused(box):
    from vkc_up.robots.description import robot_file

    data = yaml.safe_load(robot_file("husky_ur5e").read_text())  # its URDF is a shipped name: no path to fix
    data["tool"]["xyz"] = [1e7, 0, 0]
    (box.work / "r.yaml").write_text(yaml.safe_dump(data))
    _bad(box, ["robot", "check", "r.yaml"], needle="more than the cap of 10 m")


# --------------------------------------------------------------------------- row 10: deadline
def test_a_task_with_ten_thousand_obstacles_is_bounded(box):
    d = drawer().to_dict()
    d["obstacles"] = [dict(d["obstacles"][0], name=f"ob{i}") for i in range(10_000)]
    o = box.run(["plan", "--task", _task(box, d), "--timeout", "3"])
    check_invariants(o, bad=True, timeout_s=3)
    assert "time limit" in o.stderr or "more than the cap of" in o.stderr


# --------------------------------------------------------------------- row 11: late validation
def test_duplicate_keys_in_a_robot_file_are_refused(box):
    (box.work / "r.yaml").write_text("urdf: a.urdf\nurdf: b.urdf\n")
    _bad(box, ["robot", "check", "r.yaml"], needle="duplicate key 'urdf' at line 2")


def test_an_origin_with_six_numbers_is_refused_not_cut(box):
    urdf = _urdf_variant(box, r'<origin xyz="([^"]*)"', r'<origin xyz="\1 1 2 3"', "six.urdf")
    _chain_refuses(box, urdf, "must be three finite numbers")


def test_a_negative_velocity_limit_is_refused_at_load(box):
    urdf = _urdf_variant(box, r'velocity="[^"]*"', 'velocity="-1"', "vel.urdf")
    _chain_refuses(box, urdf, "velocity and effort must be >= 0")


# ---------------------------------------------------------------------------- row 5: chain --out
def test_chain_does_not_replace_a_file_it_did_not_write(box):
    (box.work / "notes.txt").write_text("mine\n")
    _bad(box, ["chain", "--robot", "husky_ur5e", "--out", "notes.txt"], out=["notes.txt", "notes.json"],
         needle="not replacing it (--force replaces it)")
    assert (box.work / "notes.txt").read_text() == "mine\n"
    o = box.run(["chain", "--robot", "husky_ur5e", "--out", "v.urdf"], out=["v.urdf", "v.json"])
    assert o.code == 0, o.stderr
    o = box.run(["chain", "--robot", "husky_ur5e", "--out", "v.urdf"], out=["v.urdf", "v.json"])
    assert o.code == 0, o.stderr  # its own output it replaces
    o = box.run(["chain", "--robot", "husky_ur5e", "--out", "notes.txt", "--force"], out=["notes.txt", "notes.json"])
    assert o.code == 0 and (box.work / "notes.txt").read_text().startswith("<?xml")


# ------------------------------------------------------------------------------- row 8: --json
def test_json_stdout_is_one_document_even_when_c_code_prints(tmp_path):
    """PyBullet prints ``b3Warning`` lines from C on descriptor 1; under ``--json`` they go to stderr."""
    script = textwrap.dedent("""
        import os
        from vkc_up.cli import stdout_kept_for_json
        from vkc_up.commands._common import emit_json
        with stdout_kept_for_json():
            os.write(1, b"b3Warning[BulletUrdfImporter.cpp]: No inertial data for link\\n")
            emit_json({"ok": True})
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert json.loads(done.stdout) == {"ok": True}
    assert "b3Warning" in done.stderr


def test_robot_check_json_is_one_document(tmp_path):
    done = subprocess.run([sys.executable, "-m", "vkc_up.cli", "robot", "check", "husky_ur5e", "--json",
                           "--out", str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["robot"] == "husky_ur5e"


def test_a_mesh_in_a_folder_whose_name_is_not_utf8_is_one_line(box):
    folder = os.path.join(os.fsencode(box.work), b"caf\xe9")
    os.mkdir(folder)
    text = (URDF_DIR / "drawer.urdf").read_text()
    start = text.index("<collision>")
    g0, g1 = text.index("<geometry>", start), text.index("</geometry>", start)
    with open(os.path.join(folder, b"obj.urdf"), "w") as fh:
        fh.write(text[:g0] + '<geometry><mesh filename="m.stl"/>' + text[g1:])
    with open(os.path.join(folder, b"m.stl"), "w") as fh:
        fh.write("solid t\nendsolid t\n")
    # a real process: the in-process sandbox's checks take stderr as UTF-8, which this path is not
    done = subprocess.run([sys.executable, "-m", "vkc_up.cli", "chain", "--robot", "husky_ur5e", "--object",
                           os.path.join(folder, b"obj.urdf"), "--attach", "drawer_base_link", "--out", "v.urdf"],
                          cwd=box.work, capture_output=True, timeout=300)
    err = done.stderr.decode("utf-8", errors="replace")
    assert done.returncode == 2 and len(err.strip().splitlines()) == 1, err
    assert "is not UTF-8" in err and not (box.work / "v.urdf").exists()


def test_robot_check_prints_no_pybullet_banner(tmp_path):
    """Row 12: PyBullet's "pybullet build time" banner, printed from C, preceded robot check's output."""
    done = subprocess.run([sys.executable, "-m", "vkc_up.cli", "robot", "check", "husky_ur5e", "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "build time" not in done.stderr
