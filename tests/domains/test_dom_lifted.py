"""The UP-free task model: its PDDL (to_pddl) and its UP problem (to_up) say the same task, and
`vkc-up plan`, which solves that PDDL without UP, returns plans the independent check accepts."""

import json

import pytest

from vkc_up.cli import main
from vkc_up.scene.generators import get_task, rearrange
from vkc_up.domains.encodings import build_model
from vkc_up.domains.lifted_pddl import to_pddl, write_pddl
from vkc_up.errors import PlanningError
from vkc_up.planners import fd_ground
from vkc_up.planners.fd_route import fd_explore
from vkc_up.planners.pddl_check import check_plan
from vkc_up.planners.pddl_files import read_files
from vkc_up.scene import TaskSpec

TASKS = [("rearrange", {"objects": 2, "seed": 0}), ("rearrange", {"objects": 4, "seed": 3}),
         ("rearrange", {"objects": 9, "seed": 1}), ("rearrange", {"objects": 16, "seed": 0}),
         ("drawer", {}), ("door", {}), ("arena", {})]
CASES = [(name, kw, enc) for name, kw in TASKS for enc in ("vkc", "conventional")]
IDS = [f"{name}{''.join(f'-{k[0]}{v}' for k, v in kw.items())}-{enc}" for name, kw, enc in CASES]


def ground_view(domain_text: str, problem_text: str):
    """Fast Downward's ground task of the texts, by names: actions with their pre/add/del, init, goal."""
    task = fd_ground.ground_task(*fd_explore(domain_text.splitlines(), problem_text.splitlines()))

    def names(ids):
        return frozenset(task.atoms[i] for i in ids)

    actions = {}
    for a in task.actions:
        conds = frozenset((names(c.pos), names(c.neg), names(c.add), names(c.delete)) for c in a.cond)
        actions.setdefault(a.name, set()).add((names(a.pre), names(a.neg), names(a.add), names(a.delete), conds))
    return actions, names(task.init), (names(task.goal_pos), names(task.goal_neg))


def up_texts(model):
    from unified_planning.io import PDDLWriter

    from vkc_up.domains.lifted_up import to_up

    writer = PDDLWriter(to_up(model))
    return writer.get_domain(), writer.get_problem()


def with_configs() -> TaskSpec:
    d = rearrange(2, seed=0).to_dict()
    d["robot"]["configs"] = {"home": {"base": [0.0, 0.0, 0.0]}}
    d["goal_robot"] = "home"
    return TaskSpec.from_dict(d)


def oddly_named() -> TaskSpec:
    """Names unified-planning's writer changes: upper case, and PDDL keywords (``and`` -> ``and_``)."""
    d = rearrange(2, seed=0).to_dict()
    text = json.dumps(d).replace('"ball_2"', '"Ball_2"').replace('"table_2"', '"and"')
    return TaskSpec.from_dict(json.loads(text))


@pytest.mark.parametrize("name, kw, encoding", CASES, ids=IDS)
def test_up_writer_and_ours_give_the_same_ground_task(name, kw, encoding):
    model = build_model(get_task(name, **kw), encoding)
    ours, theirs = to_pddl(model), up_texts(model)
    actions, init, goal = ground_view(*ours)
    assert actions and init and goal[0]
    assert (actions, init, goal) == ground_view(*theirs)


@pytest.mark.parametrize("task, encoding", [(with_configs(), "vkc"), (oddly_named(), "vkc"),
                                            (oddly_named(), "conventional")], ids=["configs", "names-vkc",
                                                                                   "names-conventional"])
def test_our_text_is_up_writers_text(task, encoding):
    model = build_model(task, encoding)
    assert to_pddl(model) == up_texts(model)


def test_written_names_map_back_to_the_tasks():
    text = write_pddl(build_model(oddly_named(), "vkc"))
    assert "(objconf ball_2 " in text.problem and " and_ " in text.problem
    assert text.names.plan_in_model_names(["(PICK-VKC BALL_2 AND_ VKC)"]) == ["(pick-vkc Ball_2 and vkc)"]


@pytest.mark.parametrize("name, kw, encoding", CASES, ids=IDS)
def test_plan_command_plans_pass_the_independent_check(name, kw, encoding, tmp_path, capsys):
    argv = ["--task", name, "--domain", encoding] + [a for k, v in kw.items() for a in (f"--{k}", str(v))]
    assert main(["plan", *argv, "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["status"] == "solved" and result["domain"] == encoding and result["plan"]
    assert main(["export", *argv, "--out", str(tmp_path)]) == 0
    domain, problem = read_files(tmp_path / "domain.pddl", tmp_path / "problem.pddl")
    check_plan(domain, problem, result["plan"])
    with pytest.raises(PlanningError, match="does not reach the goal"):  # without its last step
        check_plan(domain, problem, result["plan"][:-1])


def test_plan_command_answers_in_the_tasks_names(tmp_path, capsys):
    from vkc_up.scene.spec import task_to_yaml

    path = tmp_path / "odd.yaml"
    path.write_text(task_to_yaml(oddly_named()))
    assert main(["plan", "--task", str(path), "--planner", "fd", "--json"]) == 0
    plan = json.loads(capsys.readouterr().out)["plan"]
    assert any(" Ball_2 " in step for step in plan) and not any(" ball_2 " in step for step in plan)
