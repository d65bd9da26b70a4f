"""`vkc-up plan`: the README's main command, JSON output, and every bad input giving one line + exit 2."""

import json

import pytest
import yaml

from vkc_up.cli import main
from vkc_up.scene.generators import rearrange


def run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def test_readme_main_command(capsys):
    code, out, err = run(["plan", "--task", "rearrange", "--objects", "8"], capsys)
    assert code == 0, err
    assert "solved" in out.splitlines()[0]
    assert "(pick-vkc " in out and "nodes generated" in out
    assert "validated by an independent simulator of the files" in out


def test_json_result_schema(capsys):
    code, out, _ = run(["plan", "--task", "arena", "--domain", "vkc", "--planner", "fd:lazy-gbfs-ff",
                        "--json"], capsys)
    assert code == 0
    data = json.loads(out)
    assert data["status"] == "solved" and data["planner"] == "fd:lazy-gbfs-ff" and data["domain"] == "vkc"
    assert len(data["plan"]) == 10
    assert {a.split()[0] for a in data["plan"]} <= {"(pick-vkc", "(place-vkc"}
    st = data["stats"]
    assert st["plan_length"] == 10 and st["nodes_generated"] > 0 and st["nodes_expanded"] > 0
    assert st["time_total_s"] == pytest.approx(st["time_build_s"] + st["time_ground_s"] + st["time_search_s"])
    assert st["time_validate_s"] > 0


def test_conventional_with_raw_search_string(capsys):
    code, out, _ = run(["plan", "--task", "rearrange", "--objects", "3", "--seed", "2", "--domain",
                        "conventional", "--planner", "fd:'astar(lmcut())'", "--json"], capsys)
    assert code == 0
    data = json.loads(out)
    assert data["planner"] == "fd:'astar(lmcut())'" and data["domain"] == "conventional"
    assert any(a.startswith("(move ") for a in data["plan"])


def test_yaml_task(tmp_path, capsys):
    path = tmp_path / "t.yaml"
    path.write_text(yaml.safe_dump(rearrange(3, seed=1).to_dict()))
    code, out, _ = run(["plan", "--task", str(path)], capsys)
    assert code == 0 and "rearrange_m3_s1" in out


def test_unsolvable_is_a_status_not_a_crash(tmp_path, capsys):
    d = rearrange(2, seed=0).to_dict()
    d["places"] = d["places"][:2]
    d["initial"] = {"ball_1": "table_1", "ball_2": "table_2"}
    d["goal"] = {"ball_1": "table_2", "ball_2": "table_1"}
    path = tmp_path / "swap.yaml"
    path.write_text(yaml.safe_dump(d))
    # Fast Downward's complete search proves it; the default planner (staged BFWS, incomplete) only fails
    code, out, err = run(["plan", "--task", str(path), "--planner", "fd", "--json"], capsys)
    assert code == 1 and json.loads(out)["status"] == "unsolvable"
    code, out, err = run(["plan", "--task", str(path), "--planner", "fd"], capsys)
    assert code == 1 and "unsolvable" in out.splitlines()[0]
    code, out, err = run(["plan", "--task", str(path), "--json"], capsys)
    data = json.loads(out)
    assert code == 1 and data["status"] == "not_found" and "incomplete" in data["message"]


@pytest.mark.parametrize("argv, needle", [
    (["--task", "kitchen"], "unknown task 'kitchen'"),
    (["--task", "rearrange", "--planner", "fd:fastest"], "unknown Fast Downward preset 'fastest'"),
    (["--task", "rearrange", "--planner", "magic"], "unknown planner 'magic'"),
    (["--task", "rearrange", "--objects", "2", "--planner", "fd:'no_such_search()'"],
     "Fast Downward rejected the planner"),
    (["--task", "arena", "--objects", "3"], "fixed set of objects"),
])
def test_bad_input_one_line_exit_2(argv, needle, capsys):
    code, out, err = run(["plan"] + argv, capsys)
    assert code == 2
    assert needle in one_line_error(err)


@pytest.mark.parametrize("objects", ["0", "-3", "two"])
def test_bad_object_count_is_an_argparse_error(objects, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["plan", "--task", "rearrange", "--objects", objects])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--objects" in err.splitlines()[-1]


def test_malformed_yaml(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text("name: x\nobjects: [a, b\n")
    code, _, err = run(["plan", "--task", str(path)], capsys)
    assert code == 2 and "malformed YAML at line" in one_line_error(err)


def test_goal_two_objects_on_one_table(tmp_path, capsys):
    d = rearrange(3, seed=0).to_dict()
    d["goal"] = {"ball_1": "table_1", "ball_2": "table_1"}
    path = tmp_path / "g.yaml"
    path.write_text(yaml.safe_dump(d))
    code, _, err = run(["plan", "--task", str(path)], capsys)
    assert code == 2
    assert "state 'table_1' used twice (ball_1 and ball_2)" in one_line_error(err)


def test_timeout_is_a_status(capsys):
    code, out, _ = run(["plan", "--task", "rearrange", "--objects", "12", "--domain", "conventional",
                        "--planner", "fd:astar-blind", "--timeout", "0.3", "--json"], capsys)
    assert code == 1 and json.loads(out)["status"] == "timeout"
