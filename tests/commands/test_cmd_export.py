"""`vkc-up export`: files Fast Downward and UP accept; nothing partial left behind on errors."""

import json

import pytest
from unified_planning.io import PDDLReader

from vkc_up.cli import main


def test_export_writes_both_files_and_the_spec(tmp_path, capsys):
    out = tmp_path / "r5"
    code = main(["export", "--task", "rearrange", "--objects", "5", "--seed", "1", "--domain", "vkc",
                 "--out", str(out), "--spec", "--json"])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data["files"]) == {"domain.pddl", "problem.pddl", "task.yaml"}
    assert sorted(p.name for p in out.iterdir()) == ["domain.pddl", "problem.pddl", "task.yaml"]
    problem = PDDLReader().parse_problem(str(out / "domain.pddl"), str(out / "problem.pddl"))
    assert {a.name for a in problem.actions} == {"pick-vkc", "place-vkc"}
    # the written spec plans again
    assert main(["plan", "--task", str(out / "task.yaml")]) == 0


def test_export_overwrites_in_place(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["export", "--task", "drawer", "--domain", "conventional", "--out", str(out)]) == 0
    assert main(["export", "--task", "door", "--domain", "conventional", "--out", str(out)]) == 0
    assert "door_north" in (out / "problem.pddl").read_text()
    assert sorted(p.name for p in out.iterdir()) == ["domain.pddl", "problem.pddl"]
    assert [p.name for p in tmp_path.iterdir()] == ["o"]  # no temporary folders left


@pytest.mark.parametrize("argv, needle", [
    (["--task", "kitchen"], "unknown task"),
    (["--task", "NOPE.yaml"], "no such task file"),
])
def test_errors_leave_no_files(argv, needle, tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["export", *argv, "--out", str(out)])
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


def test_conventional_export_of_a_spec_without_base_poses_fails_cleanly(tmp_path, capsys):
    spec = tmp_path / "nobase.yaml"
    spec.write_text("name: nobase\nobjects: [{name: a}]\nplaces:\n"
                    "  - {name: t1, pose: {xyz: [0, 0, 0.7]}}\n  - {name: t2, pose: {xyz: [1, 0, 0.7]}}\n"
                    "initial: {a: t1}\ngoal: {a: t2}\n")
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    code = main(["export", "--task", str(spec), "--domain", "conventional", "--out", str(out)])
    assert code == 2
    assert "needs a pre-sampled base pose" in capsys.readouterr().err
    assert [p.name for p in out.iterdir()] == ["keep.txt"]
    # the VKC encoding needs no base poses
    assert main(["export", "--task", str(spec), "--domain", "vkc", "--out", str(out)]) == 0


def test_out_is_a_file(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["export", "--task", "drawer", "--out", str(f)]) == 2
    assert "not a directory" in capsys.readouterr().err
    assert f.read_text() == "x"
