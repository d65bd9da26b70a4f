"""One regression test per defect of the bad-input probe: each names the defect it pins down.

Every run goes through :class:`fuzzlib.Sandbox`, so each also checks the common invariants (exit
status, no traceback, short stderr, nothing written outside ``--out`` or left in it on exit 2, no
temporary file left).
"""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import tempfile

import pytest
import yaml

from cli_process import default_signal_actions
from fuzzlib import PDDL_DIR, REPO, URDF_DIR, Sandbox, check_invariants
from vkc_up.scene.generators import arena, drawer


@pytest.fixture
def box():
    sandbox = Sandbox()
    yield sandbox
    sandbox.close()


def _spec(box: Sandbox, data, name: str = "t.yaml", text: str | None = None) -> str:
    (box.work / name).write_text(text if text is not None else yaml.safe_dump(data, sort_keys=False))
    return name


def _bad(box: Sandbox, argv, out=None, needle: str = ""):
    o = box.run(argv, out=out)
    check_invariants(o, bad=True)
    lines = o.stderr.strip().splitlines()
    errors = [ln for ln in lines if not ln.startswith(("usage:", " "))]  # argparse prints its usage first
    assert len(errors) == 1, o.stderr
    assert needle in errors[0], o.stderr
    return o


# ---------------------------------------------------------------- tracebacks with exit 1
@pytest.mark.parametrize("command", ["plan", "export"])
def test_negative_seed_is_exit_2_not_a_numpy_traceback(box, command):
    argv = [command, "--task", "rearrange", "--objects", "4", "--seed", "-5"]
    _bad(box, argv + (["--out", "o"] if command == "export" else []), out="o", needle="--seed")


def test_negative_seed_in_the_python_api_is_a_task_spec_error():
    from vkc_up.scene.generators import get_task
    from vkc_up.errors import TaskSpecError

    with pytest.raises(TaskSpecError, match="seed must be a whole number >= 0"):
        get_task("rearrange", objects=4, seed=-5)
    with pytest.raises(TaskSpecError, match="seed"):
        arena(seed=-1)


def test_demo_with_a_negative_seed_leaves_no_out_folder(box):
    _bad(box, ["demo", "--task", "drawer", "--seed", "-5", "--out", "d"], out="d", needle="--seed")
    assert not (box.work / "d").exists()


def test_yaml_integer_key_is_one_line(box):
    data = drawer().to_dict()
    text = yaml.safe_dump(data) + "1: a\nzz: b\n"
    _bad(box, ["plan", "--task", _spec(box, None, text=text)], needle="unknown key(s) 1, 'zz'")


def test_yaml_list_as_a_key_is_one_line(box):
    text = yaml.safe_dump(drawer().to_dict()) + "? [a, b]\n: c\n"
    _bad(box, ["plan", "--task", _spec(box, None, text=text)], needle="a mapping key must be a name")


def test_400_digit_integer_in_robot_base_is_one_line(box):
    data = drawer().to_dict()
    data["robot"]["base"][0] = int("9" * 400)
    o = _bad(box, ["plan", "--task", _spec(box, data)], needle="robot.base[0]: number")
    assert "out of range" in o.stderr and len(o.stderr) < 300


def test_3000_deep_nested_list_is_one_line(box):
    text = yaml.safe_dump(drawer().to_dict()).replace("description:", "junk: " + "[" * 3000 + "]" * 3000 + "\nx:", 1)
    _bad(box, ["plan", "--task", _spec(box, None, text=text)], needle="nested too deeply")


def test_3000_deep_data_given_to_from_dict_is_a_task_spec_error():
    from vkc_up.errors import TaskSpecError
    from vkc_up.scene import TaskSpec

    deep: list = []
    for _ in range(100_000):
        deep = [deep]
    data = drawer().to_dict() | {"description": deep}
    with pytest.raises(TaskSpecError, match="'description' must be a string"):
        TaskSpec.from_dict(data)


def test_model_parameter_size_big_in_demo_is_exit_2_nothing_written(box):
    data = drawer().to_dict()
    data["obstacles"].append({"name": "crate", "pose": {"xyz": [9, 9, 0]}, "model": "cube",
                              "params": {"size": "big"}})
    _bad(box, ["demo", "--task", _spec(box, data), "--out", "d", "--no-render"], out="d",
         needle="obstacle 'crate': params.size: expected a number, got 'big'")
    assert not (box.work / "d").exists()


def test_chain_out_existing_dir_is_exit_2_and_leaves_no_tmp(box):
    (box.work / "EXISTING_DIR").mkdir()
    _bad(box, ["chain", "--out", "EXISTING_DIR"], out="EXISTING_DIR", needle="is a folder")
    assert sorted(p.name for p in box.work.iterdir()) == ["EXISTING_DIR"]


def _mount_small_tmpfs(disk) -> bool:
    return subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(disk)],
                          capture_output=True).returncode == 0


@pytest.mark.slow
def test_demo_on_a_full_disk_is_exit_2_and_leaves_nothing(tmp_path):
    """A 64 KiB tmpfs holds plan.json but not the trajectory: exit 2, one error line, no partial outputs.

    As root the tmpfs is mounted here and the run checked in the sandbox; otherwise the demo runs in a
    user and mount namespace of its own (``unshare -rm``), where mounting needs no privilege."""
    disk = tmp_path / "full"
    disk.mkdir()
    if _mount_small_tmpfs(disk):
        box = Sandbox(disk)
        try:
            o = box.run(["demo", "--task", "drawer", "--no-render", "--out", "d"], out="d")
            check_invariants(o, bad=True)
            assert "No space left on device" in o.stderr.strip().splitlines()[-1]
            assert not (box.work / "d").exists()
        finally:
            box.close()
            subprocess.run(["umount", str(disk)], check=False)
        return
    script = (f"mount -t tmpfs -o size=64k tmpfs {disk} && cd {disk} && "
              f"{sys.executable} -m vkc_up.cli demo --task drawer --no-render --out d; "
              f"echo \"exit $?\"; ls {disk}")
    run = subprocess.run(["unshare", "-rm", "sh", "-c", script], capture_output=True, text=True, timeout=300)
    assert "exit " in run.stdout, f"neither mount nor unshare -rm gives a small tmpfs here: {run.stderr[-300:]}"
    assert "exit 2" in run.stdout and "\nd\n" not in run.stdout + "\n", run.stdout
    assert "Traceback" not in run.stderr, run.stderr
    assert run.stderr.strip().splitlines()[-1] == "vkc-up demo: error: No space left on device", run.stderr


@pytest.mark.parametrize("argv", [["plan", "--task", "drawer", "--json"],
                                  ["solve", str(PDDL_DIR / "vkc/drawer/domain.pddl"),
                                   str(PDDL_DIR / "vkc/drawer/problem.pddl"), "--json"]])
def test_stdout_on_a_full_device_is_exit_2_with_one_line(argv):
    """``/dev/full`` refuses every write with ENOSPC: the result cannot be printed, so exit 2 and one
    line on stderr, not a traceback."""
    with open("/dev/full", "w") as full:
        run = subprocess.run([sys.executable, "-m", "vkc_up.cli", *argv], stdout=full, stderr=subprocess.PIPE,
                             text=True, timeout=120)
    assert run.returncode == 2, run.stderr
    assert run.stderr.strip().splitlines() == [f"vkc-up {argv[0]}: error: No space left on device"], run.stderr


def test_ctrl_c_during_start_up_exits_130_with_one_line():
    """SIGINT while ``main`` builds its parser (every sub-command module is imported then): the
    interruption is one line and exit 130, not a traceback. (A SIGINT during ``import vkc_up`` itself,
    before ``main`` runs, is outside the CLI's reach.)"""
    code = ("import os, signal, sys\n"
            "import vkc_up.cli as cli\n"
            "import vkc_up.commands._common as common\n"
            "real = cli.build_parser\n"
            "def build(argv=None):\n"
            "    os.kill(os.getpid(), signal.SIGINT)\n"
            "    return real(argv)\n"
            "cli.build_parser = build\n"
            "sys.exit(cli.main(['plan', '--task', 'drawer']))\n")
    env = dict(os.environ, PYTHONPATH=str(REPO))
    # a user's terminal gives SIGINT its default action, whatever runs the tests (cli_process)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300,
                       preexec_fn=default_signal_actions)
    assert p.returncode == 130, p.stderr
    assert p.stderr.strip() == "vkc-up: interrupted"


# ---------------------------------------------------------------- files overwritten or eaten
def test_chain_out_json_does_not_overwrite_the_urdf_with_the_joint_map(box):
    _bad(box, ["chain", "--out", "v.json"], out="v.json", needle="would overwrite the URDF")
    assert not (box.work / "v.json").exists()


def test_chain_map_equal_to_out_is_refused(box):
    _bad(box, ["chain", "--out", "v.urdf", "--map", "v.urdf"], out="v.urdf", needle="would overwrite the URDF")


def test_chain_map_onto_an_existing_file_that_is_not_a_map_is_refused(box):
    (box.work / "notes.json").write_text('{"mine": true}\n')
    _bad(box, ["chain", "--out", "v.urdf", "--map", "notes.json"], out="v.urdf", needle="not a joint map")
    assert (box.work / "notes.json").read_text() == '{"mine": true}\n'


def test_chain_map_onto_an_existing_joint_map_is_replaced(box):
    o = box.run(["chain", "--out", "v.urdf"], out=None)
    assert o.code == 0, o.stderr
    o = box.run(["chain", "--out", "v.urdf"], out=None)
    assert o.code == 0, o.stderr
    assert sorted(p.name for p in box.work.iterdir()) == ["v.json", "v.urdf"]


def test_write_urdf_stages_through_a_unique_file_not_out_tmp(tmp_path):
    from vkc_up.kinematics import load_urdf
    from vkc_up.kinematics.urdf_io import write_urdf

    tree = load_urdf(URDF_DIR / "cube.urdf")
    bystander = tmp_path / "cube.urdf.tmp"
    bystander.write_text("someone else's file")
    write_urdf(tree, tmp_path / "cube.urdf")
    assert bystander.read_text() == "someone else's file"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cube.urdf", "cube.urdf.tmp"]
    assert load_urdf(tmp_path / "cube.urdf").links.keys() == tree.links.keys()


# ---------------------------------------------------------------- output amplification
def test_alias_bomb_error_is_short(box):
    lines = ["a0: &a0 [1, 2, 3, 4, 5, 6, 7, 8, 9]"]
    for i in range(1, 9):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    data = drawer().to_dict()
    body = yaml.safe_dump(data).replace("xyz: [4.0, 2.5, 0.9]", "xyz: *a8")
    text = "\n".join(lines) + "\n" + body
    text = text.replace("a0:", "x-a0:", 1)
    o = box.run(["plan", "--task", _spec(box, None, text=text)])
    check_invariants(o, bad=True)
    assert len(o.stderr) < 400, o.stderr


def test_brief_quotes_at_most_80_characters():
    from vkc_up.errors import brief

    nested: list = [1] * 9
    for _ in range(12):
        nested = [nested] * 9
    for value in ("x" * 10_000, 10 ** 1000, nested, {str(i): i for i in range(1000)}):
        assert len(brief(value)) <= 80


# ---------------------------------------------------------------- bad input that got through to motion
@pytest.mark.parametrize("size", [float("nan"), -0.2, 0, 1e9, "big", True])
def test_generator_parameter_is_validated_before_any_output(box, size):
    data = drawer().to_dict()
    data["obstacles"].append({"name": "crate", "pose": {"xyz": [9, 9, 0]}, "model": "cube",
                              "params": {"size": size}})
    _bad(box, ["demo", "--task", _spec(box, data), "--out", "d"], out="d", needle="params.size")


def test_unknown_generator_parameter_is_named(box):
    data = arena().to_dict()
    data["objects"][0]["params"] = {"colour": "red"}
    _bad(box, ["demo", "--task", _spec(box, data), "--out", "d"], out="d",
         needle="unknown model parameter 'colour' (known: mass, size)")


def test_grasp_link_the_model_lacks_is_exit_2_before_motion(box):
    data = drawer().to_dict()
    data["objects"][0]["grasp"]["link"] = "drawer0_knob_link"
    _bad(box, ["demo", "--task", _spec(box, data), "--out", "d"], out="d",
         needle="grasp link 'drawer0_knob_link' is not a link of its model 'drawer'")


def test_joint_the_model_lacks_is_exit_2_before_motion(box):
    data = drawer().to_dict()
    data["objects"][0]["joint"] = "drawer0_hinge"
    _bad(box, ["demo", "--task", _spec(box, data), "--out", "d"], out="d", needle="joint 'drawer0_hinge'")


def test_unknown_support_is_exit_2(box):
    data = arena().to_dict()
    data["places"][1]["support"] = "nowhere"
    _bad(box, ["plan", "--task", _spec(box, data)], needle="'support' 'nowhere' is neither an obstacle nor an object")


def test_obstacle_named_like_an_object_is_exit_2(box):
    data = arena().to_dict()
    data["obstacles"][0]["name"] = data["objects"][0]["name"]
    _bad(box, ["plan", "--task", _spec(box, data)], needle="has the name of an object")


def test_motion_session_leaves_no_temp_folder_on_error(tmp_path, monkeypatch):
    from vkc_up.errors import MotionError
    from vkc_up.motion.session import MotionSession
    from vkc_up.scene import RobotSpec

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    bad_arm = drawer()
    bad_arm.robot = RobotSpec(base=bad_arm.robot.base, arm={"elbow": 1.0})
    with pytest.raises(MotionError, match="unknown arm joint"):
        MotionSession(bad_arm)
    bad_model = drawer()
    bad_model.obstacles = (bad_model.obstacles[0].__class__("crate", bad_model.obstacles[0].pose,
                                                            model=str(tmp_path / "none.urdf")),)
    with pytest.raises(MotionError):
        MotionSession(bad_model)
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- minor ones
def test_problem_for_another_domain_is_refused_not_solved(box):
    (box.work / "p.pddl").write_text(
        (PDDL_DIR / "vkc" / "drawer" / "problem.pddl").read_text().replace("(:domain drawer-vkc-domain)",
                                                                           "(:domain chain)"))
    _bad(box, ["solve", str(PDDL_DIR / "vkc" / "drawer" / "domain.pddl"), "p.pddl"],
         needle="the problem is for domain 'chain'")


def test_wrong_domain_problem_error_names_the_undeclared_symbol(box):
    (box.work / "p.pddl").write_text((PDDL_DIR / "vkc" / "drawer" / "problem.pddl").read_text().replace(
        "- chain", "- kette"))
    _bad(box, ["solve", str(PDDL_DIR / "vkc" / "drawer" / "domain.pddl"), "p.pddl"],
         needle="undefined type 'kette'")


def test_name_123_is_reported_as_not_a_string(box):
    data = drawer().to_dict() | {"name": 123}
    _bad(box, ["plan", "--task", _spec(box, data)], needle="'name' must be a string, got 123")


def test_yaml_merge_keys_get_a_clear_message(box):
    text = "base: &b {name: x}\n<<: *b\n"
    _bad(box, ["plan", "--task", _spec(box, None, text=text)], needle="merge keys ('<<') are not supported")


def test_yaml_1e_minus_3_reads_as_a_number(box):
    text = yaml.safe_dump(drawer().to_dict()).replace("value: 0.6", "value: 6e-1")
    o = box.run(["plan", "--task", _spec(box, None, text=text)])
    check_invariants(o)
    assert o.code == 0, o.stderr


def test_1e_minus_3_as_text_from_python_gets_a_hint():
    from vkc_up.errors import TaskSpecError
    from vkc_up.scene import TaskSpec

    data = drawer().to_dict()
    data["objects"][0]["states"][1]["value"] = "6e-1"
    with pytest.raises(TaskSpecError, match="write 1.0e-3"):
        TaskSpec.from_dict(data)


@pytest.mark.parametrize("argv, needle", [
    (["--object", str(URDF_DIR / "cabinet.urdf"), "--attach", "cabinet_handle_link",
      "--object-pose", "0", "0", "0", "0", "0", "0", "2"], "--object-pose: the quaternion QX QY QZ QW is not of unit"),
    (["--base", "nan", "0", "0"], "--base: every number must be finite"),
    (["--robot-q", "ur_arm_elbow_joint=inf"], "the value must be finite"),
])
def test_chain_refuses_non_unit_quaternion_and_nan_base(box, argv, needle):
    _bad(box, ["chain", *argv, "--out", "v.urdf"], out="v.urdf", needle=needle)


def test_output_folders_respect_the_umask(box):
    old = os.umask(0o022)
    try:
        o = box.run(["export", "--task", "drawer", "--out", "new/o"], out="new")
    finally:
        os.umask(old)
    check_invariants(o)
    assert o.code == 0, o.stderr
    assert stat.S_IMODE((box.work / "new" / "o").stat().st_mode) == 0o755
    assert stat.S_IMODE((box.work / "new" / "o" / "domain.pddl").stat().st_mode) == 0o644


def test_no_pybullet_banner_before_an_error_line(tmp_path):
    """``demo`` imports PyBullet up front with its C-level banner silenced; the only stderr line of a
    bad input is the error."""
    data = drawer().to_dict()
    data["objects"][0]["grasp"]["link"] = "nope"
    spec = tmp_path / "t.yaml"
    spec.write_text(yaml.safe_dump(data))
    env = dict(os.environ, PYTHONPATH=str(REPO))
    p = subprocess.run([sys.executable, "-m", "vkc_up.cli", "demo", "--task", str(spec), "--out",
                        str(tmp_path / "d")], capture_output=True, text=True, env=env, timeout=300)
    assert p.returncode == 2
    assert p.stderr.strip().splitlines() == [p.stderr.strip()] and "pybullet build time" not in p.stderr
    assert p.stderr.startswith("vkc-up demo: error:")


def test_too_many_objects_is_a_clear_error_not_a_7_gb_process(box):
    _bad(box, ["plan", "--task", "rearrange", "--objects", "10000"], needle="whole number in 1..256")



def test_too_many_places_is_a_clear_error():
    from vkc_up.errors import TaskSpecError
    from vkc_up.scene import TaskSpec
    from vkc_up.scene.spec import MAX_PLACES

    data = drawer().to_dict()
    data["places"] = [{"name": f"p{i}", "pose": {"xyz": [i, 0, 0]}} for i in range(MAX_PLACES + 1)]
    with pytest.raises(TaskSpecError, match=f"{MAX_PLACES + 1} places; at most {MAX_PLACES}"):
        TaskSpec.from_dict(data)


def test_oversized_pddl_file_is_refused_before_parsing(box):
    from vkc_up.planners.pddl_text import MAX_BYTES

    with open(box.work / "p.pddl", "wb") as fh:
        fh.truncate(MAX_BYTES + 1)
    _bad(box, ["solve", str(PDDL_DIR / "vkc" / "drawer" / "domain.pddl"), "p.pddl"], needle="MB cap on problem files")


def test_oversized_task_file_is_refused_before_parsing(box):
    from vkc_up.scene.spec import MAX_TASK_FILE_BYTES

    (box.work / "t.yaml").write_text("name: big\n" + "#" * MAX_TASK_FILE_BYTES + "\n")
    _bad(box, ["plan", "--task", "t.yaml"], needle="more than the 4 MB cap on task files")


def test_chain_map_path_that_is_the_urdf_folder_is_refused_and_leaves_nothing(box):
    """Found by the CLI fuzzer: ``--map o --out o/x`` made the folder ``o`` and then failed to write the
    map onto it."""
    _bad(box, ["chain", "--map", "o", "--out", "o/x"], out=["o", "o/x"], needle="a folder holding the other")
    assert list(box.work.iterdir()) == []


def test_chain_write_failure_removes_the_folders_it_made(box):
    _bad(box, ["chain", "--out", "new/deep/v.urdf", "--map", "/proc/vkc_up_no.json"], out="new",
         needle="vkc-up chain: error:")
    assert list(box.work.iterdir()) == []


@pytest.mark.slow
@pytest.mark.parametrize("argv", [
    ["plan", "--task", "rearrange", "--objects", "4", "--seed", "-5"],
    ["chain", "--out", "EXISTING_DIR"],
    ["solve", str(PDDL_DIR / "conventional" / "drawer" / "domain.pddl"),
     str(PDDL_DIR / "vkc" / "drawer" / "problem.pddl")],
])
def test_real_process_prints_one_error_line_and_no_traceback(tmp_path, argv):
    """The in-process checks of the fuzz suite, once through a real interpreter (C-level output and
    the interpreter's own traceback printing included)."""
    (tmp_path / "EXISTING_DIR").mkdir()
    env = dict(os.environ, PYTHONPATH=str(REPO))
    p = subprocess.run([sys.executable, "-m", "vkc_up.cli", *argv], capture_output=True, text=True, env=env,
                       cwd=tmp_path, timeout=300)
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr and "pybullet build time" not in p.stderr
    assert [ln for ln in p.stderr.splitlines() if not ln.startswith(("usage:", " "))] == \
        [p.stderr.strip().splitlines()[-1]]
    assert sorted(x.name for x in tmp_path.iterdir()) == ["EXISTING_DIR"]
